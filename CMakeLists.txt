cmake_minimum_required(VERSION 3.25)
project(rampmerge VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Multi-agent DDPG self-play for taper-type on-ramp merging, with SUMO in the loop")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RAMPMERGE_NATIVE "Compile with -march=native (2x faster DDPG updates; binaries are not portable)" ON)
option(RAMPMERGE_BUILD_TESTS "Build the GoogleTest suite" ${PROJECT_IS_TOP_LEVEL})
option(RAMPMERGE_BUILD_PYTHON "Build the Python package rampmerge (pybind11; docs/python.md)" ON)
option(RAMPMERGE_BUILD_BENCH "Build the benchmarks in bench/ (libtorch baselines are optional)" OFF)
option(RAMPMERGE_WERROR "Treat warnings as errors" ${PROJECT_IS_TOP_LEVEL})
set(RAMPMERGE_SANITIZE "" CACHE STRING "Sanitizers to enable, e.g. address,undefined (empty: none)")

# Dependencies: all from Debian 12 packages (see tools/install.sh).
find_package(SUMO REQUIRED CONFIG PATHS /usr/share/sumo/cmake)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(EXPAT REQUIRED)  # Debian libexpat1-dev: SUMO's SSM output (src/sumo/ssm.cpp)
set(MPI_CXX_SKIP_MPICXX ON)  # the C API, from C++ (the MPI C++ bindings are deprecated)
find_package(MPI REQUIRED COMPONENTS CXX)  # Debian libopenmpi-dev; only src/dist/ calls it

# Warnings live in one interface target that every project target links.
add_library(rampmerge_warnings INTERFACE)
target_compile_options(rampmerge_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
  -Wunused -Woverloaded-virtual -Wdouble-promotion -Wimplicit-fallthrough
  $<$<BOOL:${RAMPMERGE_WERROR}>:-Werror>
  # GCC 12 reports false -Wrestrict on std::string code (GCC bug 105329), and its own AVX-512
  # intrinsics, reached through Eigen under -march=native, as uninitialized (GCC bug 105593);
  # both are fixed in GCC 13
  $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-restrict -Wno-uninitialized -Wno-maybe-uninitialized>)

# Optimisation and sanitizer flags shared by the project's own targets.
add_library(rampmerge_options INTERFACE)
if(RAMPMERGE_NATIVE)
  target_compile_options(rampmerge_options INTERFACE -march=native)
endif()
if(RAMPMERGE_SANITIZE)
  target_compile_options(rampmerge_options INTERFACE -fsanitize=${RAMPMERGE_SANITIZE} -fno-omit-frame-pointer)
  target_link_options(rampmerge_options INTERFACE -fsanitize=${RAMPMERGE_SANITIZE})
endif()
include(cmake/sanitize.cmake)  # fatal sanitizer reports; RAMPMERGE_FUZZ (libFuzzer)

# Version, git SHA and source root for run folders and tests.
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE RAMPMERGE_GIT_SHA OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT RAMPMERGE_GIT_SHA)
  set(RAMPMERGE_GIT_SHA "unknown")
endif()
# Re-run configure when HEAD moves (commit, checkout), so run folders never carry a stale SHA.
foreach(git_file HEAD logs/HEAD)
  execute_process(COMMAND git rev-parse --git-path ${git_file} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                  OUTPUT_VARIABLE git_path OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(git_path AND NOT IS_ABSOLUTE "${git_path}")
    set(git_path "${PROJECT_SOURCE_DIR}/${git_path}")
  endif()
  if(git_path AND EXISTS "${git_path}")
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${git_path}")
  endif()
endforeach()
configure_file(src/core/version.hpp.in ${PROJECT_BINARY_DIR}/generated/rampmerge/version.hpp @ONLY)

# Pipeline stages, upstream first. A stage folder joins the build once it has a CMakeLists.txt.
set(RAMPMERGE_MODULES core dist config scenario sumo observation agent policy safety reward env ideal
    training evaluation report replay app)
add_subdirectory(src)

if(RAMPMERGE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(RAMPMERGE_BUILD_BENCH)
  add_subdirectory(bench)
endif()

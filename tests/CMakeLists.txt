# Tests mirror src/: tests/<module>/<file>_test.cpp covers src/<module>/<file>.*
# Labels (ctest -L): unit, gradcheck, golden, sumo, smoke.
find_package(GTest REQUIRED)
include(GoogleTest)

# rampmerge_add_test(name SOURCES ... LIBS ... LABELS ... [NEEDS_BIN] [TIMEOUT s]) builds one test
# binary and registers each of its tests as its own CTest entry, so every SUMO test gets a
# process (libsumo is one simulation per process). NEEDS_BIN: the tests run the rampmerge binary
# (tests/run_command.hpp), which then builds first.
function(rampmerge_add_test name)
  cmake_parse_arguments(T "NEEDS_BIN" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 120)
  endif()
  # sanitizers make the SUMO tests several times slower (a background-traffic test passed 120 s)
  if(RAMPMERGE_SANITIZE)
    math(EXPR T_TIMEOUT "${T_TIMEOUT} * 5")
  endif()
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main GTest::gmock
                        rampmerge_warnings rampmerge_options)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
    RAMPMERGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" RAMPMERGE_BINARY_DIR="${PROJECT_BINARY_DIR}")
  set(env "SUMO_HOME=/usr/share/sumo")
  if(T_NEEDS_BIN)
    list(APPEND env "RAMPMERGE_BIN=$<TARGET_FILE:rampmerge>")
    add_dependencies(${name} rampmerge)
  endif()
  gtest_discover_tests(${name}
    PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT} ENVIRONMENT "${env}"
    DISCOVERY_TIMEOUT 60)
endfunction()

foreach(module IN LISTS RAMPMERGE_MODULES)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
add_subdirectory(structure)
add_subdirectory(python)  # the Python package (label python)
add_subdirectory(fault)
add_subdirectory(fuzz)

# One library per pipeline stage; each lists only upstream stages as dependencies, and
# tools/check_layers.py (a test) fails on an include that points the wrong way.
#   core -> config -> scenario -> sumo -> observation -> agent -> policy -> safety -> reward
#        -> env -> training -> evaluation (+ ideal) -> report ; replay ; app wires them.

include(GNUInstallDirs)
set(RAMPMERGE_INCLUDE_INSTALL_DIR ${CMAKE_INSTALL_INCLUDEDIR}/rampmerge)

# rampmerge_add_module(name SOURCES ... DEPS ... PRIVATE_DEPS ...) defines the library
# rampmerge_<name> (alias and exported name rampmerge::<name>), installed with the headers of
# its folder: #include "env/merge_env.hpp" works in the build tree and from an installed prefix.
function(rampmerge_add_module name)
  cmake_parse_arguments(M "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(rampmerge_${name} STATIC ${M_SOURCES})
  add_library(rampmerge::${name} ALIAS rampmerge_${name})
  set_target_properties(rampmerge_${name} PROPERTIES EXPORT_NAME ${name} POSITION_INDEPENDENT_CODE ON)
  target_include_directories(rampmerge_${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>
                                                      $<INSTALL_INTERFACE:${RAMPMERGE_INCLUDE_INSTALL_DIR}>)
  target_link_libraries(rampmerge_${name} PUBLIC ${M_DEPS} PRIVATE ${M_PRIVATE_DEPS} rampmerge_warnings rampmerge_options)
  install(TARGETS rampmerge_${name} EXPORT rampmergeTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  get_filename_component(folder ${CMAKE_CURRENT_SOURCE_DIR} NAME)
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ DESTINATION ${RAMPMERGE_INCLUDE_INSTALL_DIR}/${folder}
          FILES_MATCHING PATTERN "*.hpp")
endfunction()

foreach(module IN LISTS RAMPMERGE_MODULES)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

# The Python package (not a pipeline stage: it wires stages, as app/ does).
if(RAMPMERGE_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# The CMake package: find_package(rampmerge) gives rampmerge::<stage> for every stage.
include(CMakePackageConfigHelpers)
set(RAMPMERGE_CMAKE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/rampmerge)
install(TARGETS rampmerge_warnings rampmerge_options EXPORT rampmergeTargets)
install(EXPORT rampmergeTargets NAMESPACE rampmerge:: DESTINATION ${RAMPMERGE_CMAKE_INSTALL_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/rampmergeConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/rampmergeConfig.cmake
                              INSTALL_DESTINATION ${RAMPMERGE_CMAKE_INSTALL_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/rampmergeConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/rampmergeConfig.cmake ${PROJECT_BINARY_DIR}/rampmergeConfigVersion.cmake
        DESTINATION ${RAMPMERGE_CMAKE_INSTALL_DIR})

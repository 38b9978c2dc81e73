# One library per pipeline stage; each lists only upstream stages as dependencies,
# so an include that points the wrong way fails to build.
#   core -> config -> scenario -> sumo -> observation -> agent -> policy -> reward
#        -> env -> training -> evaluation (+ ideal) -> report ; replay ; app wires them.

# rampmerge_add_module(name SOURCES ... DEPS ...) defines the library rampmerge_<name>.
function(rampmerge_add_module name)
  cmake_parse_arguments(M "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(rampmerge_${name} STATIC ${M_SOURCES})
  target_include_directories(rampmerge_${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(rampmerge_${name} PUBLIC ${M_DEPS} PRIVATE ${M_PRIVATE_DEPS} rampmerge_warnings rampmerge_options)
endfunction()

foreach(module IN LISTS RAMPMERGE_MODULES)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

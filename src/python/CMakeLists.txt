# The Python package `rampmerge` (docs/python.md): the pybind11 module rampmerge._core and the
# pure-Python layer of rampmerge/*.py, assembled in build/python/rampmerge/ so that
#   PYTHONPATH=build/python /usr/bin/python3 -c "import rampmerge"
# works. Built for Debian's /usr/bin/python3 (SUMO's libsumo module and numpy live there).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the rampmerge package is built for")
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python3 COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG)
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(WARNING "rampmerge: the Python package is not built (needs pybind11-dev and python3-dev; "
                  "tools/install.sh installs them)")
  return()
endif()

set(RAMPMERGE_PYTHON_DIR ${PROJECT_BINARY_DIR}/python/rampmerge)
pybind11_add_module(rampmerge_python MODULE NO_EXTRAS
  module.cpp env_core.cpp policies.cpp test_shards.cpp vector_sync.cpp)
set_target_properties(rampmerge_python PROPERTIES
  OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${RAMPMERGE_PYTHON_DIR}
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(rampmerge_python PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(rampmerge_python PRIVATE RAMPMERGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(rampmerge_python PRIVATE rampmerge_env rampmerge_evaluation rampmerge_report
                      rampmerge_warnings rampmerge_options)

# the Python sources beside the module (copied again whenever one changes)
file(GLOB rampmerge_py_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/rampmerge/*.py)
foreach(f IN LISTS rampmerge_py_sources)
  get_filename_component(name ${f} NAME)
  configure_file(${f} ${RAMPMERGE_PYTHON_DIR}/${name} COPYONLY)
endforeach()

# cmake --install: where this Python looks for packages under the prefix
# (Debian: lib/python3.11/dist-packages, i.e. /usr/local/lib/python3.11/dist-packages)
execute_process(
  COMMAND ${Python3_EXECUTABLE} -c
          "import sysconfig; p = sysconfig.get_path('platlib'); print(p[p.index('/lib/') + 1:])"
  OUTPUT_VARIABLE rampmerge_site OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT rampmerge_site)
  set(rampmerge_site lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages)
endif()
set(RAMPMERGE_PYTHON_INSTALL_DIR ${rampmerge_site} CACHE STRING
    "Where cmake --install puts the rampmerge Python package, relative to the prefix")
install(TARGETS rampmerge_python LIBRARY DESTINATION ${RAMPMERGE_PYTHON_INSTALL_DIR}/rampmerge)
install(FILES ${rampmerge_py_sources} DESTINATION ${RAMPMERGE_PYTHON_INSTALL_DIR}/rampmerge)

# The Python package's tests: pytest (Debian's python3-pytest) on Debian's /usr/bin/python3, one
# CTest entry labelled `python` (ctest -L python). They import the package from build/python and
# compare against the rampmerge command of the same build.
if(TARGET rampmerge_python)
  add_test(NAME Python.Pytest
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(Python.Pytest PROPERTIES
    LABELS python TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;RAMPMERGE_BIN=$<TARGET_FILE:rampmerge>;SUMO_HOME=/usr/share/sumo;PYTHONDONTWRITEBYTECODE=1")
endif()

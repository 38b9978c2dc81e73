# Claims about the structure of the code and the docs, as tests.
if(EXISTS /usr/bin/python3)
  # every #include of src/ points down the pipeline, and the check fails on a wrong-way one
  add_test(NAME Structure.IncludesPointDownThePipeline
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/layers_test.py
                   ${PROJECT_SOURCE_DIR}/tools/check_layers.py ${PROJECT_SOURCE_DIR}/src)
  set_tests_properties(Structure.IncludesPointDownThePipeline PROPERTIES LABELS unit TIMEOUT 60)
endif()

rampmerge_add_test(training_test
  SOURCES trainer_test.cpp
  LIBS rampmerge_training
  LABELS sumo)
rampmerge_add_test(train_cli_test
  SOURCES train_cli_test.cpp
  LIBS rampmerge_training nlohmann_json::nlohmann_json
  LABELS smoke
  TIMEOUT 300
  NEEDS_BIN)
if(EXISTS /usr/bin/python3)
  # one run's training graph, several overlaid with a legend, and the refusals
  add_test(NAME PlotTraining.OneRunAndSeveralOverlaid
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/plot_training_test.py
                   ${PROJECT_SOURCE_DIR}/tools/plot_training.py)
  set_tests_properties(PlotTraining.OneRunAndSeveralOverlaid PROPERTIES LABELS unit TIMEOUT 120)
endif()
rampmerge_add_test(parallel_loop_test
  SOURCES parallel_loop_test.cpp
  LIBS rampmerge_training
  LABELS unit)

rampmerge_add_test(eval_table_test
  SOURCES eval_table_test.cpp
  LIBS rampmerge_eval_table
  LABELS unit)
rampmerge_add_test(standard_test_test
  SOURCES standard_test_test.cpp
  LIBS rampmerge_evaluation rampmerge_training
  LABELS sumo)
# The commands as a user runs them (the real binary).
rampmerge_add_test(test_cmd_test
  SOURCES test_cmd_test.cpp
  LIBS nlohmann_json::nlohmann_json
  LABELS sumo
  NEEDS_BIN)
rampmerge_add_test(selection_test
  SOURCES selection_test.cpp
  LIBS rampmerge_evaluation
  LABELS unit)
# No ego beats the best achievable, on the full grid of every scene (one process per scene and ego).
rampmerge_add_test(bound_test
  SOURCES bound_test.cpp
  LIBS rampmerge_evaluation rampmerge_report rampmerge_training nlohmann_json::nlohmann_json
  LABELS sumo
  TIMEOUT 300)
rampmerge_add_test(ssm_fold_test
  SOURCES ssm_fold_test.cpp
  LIBS rampmerge_evaluation
  LABELS unit)

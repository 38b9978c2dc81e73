rampmerge_add_test(training_test
  SOURCES trainer_test.cpp
  LIBS rampmerge_training
  LABELS sumo)
rampmerge_add_test(train_cli_test
  SOURCES train_cli_test.cpp
  LIBS rampmerge_training
  LABELS smoke
  TIMEOUT 300
  NEEDS_BIN)

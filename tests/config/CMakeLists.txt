rampmerge_add_test(config_test
  SOURCES config_test.cpp paper_config_test.cpp
  LIBS rampmerge_config
  LABELS unit)

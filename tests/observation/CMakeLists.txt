rampmerge_add_test(observation_test
  SOURCES observation_test.cpp
  LIBS rampmerge_observation
  LABELS unit)

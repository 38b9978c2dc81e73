rampmerge_add_test(ideal_test
  SOURCES oracle_test.cpp
  LIBS rampmerge_ideal
  LABELS unit)
# The end-to-end test of the oracle: the ideal ego in SUMO against constant traffic.
rampmerge_add_test(ideal_sumo_test
  SOURCES ideal_sumo_test.cpp
  LIBS rampmerge_ideal rampmerge_evaluation
  LABELS sumo)

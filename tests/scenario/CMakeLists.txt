rampmerge_add_test(scenario_test
  SOURCES scenario_test.cpp geometry_test.cpp
  LIBS rampmerge_scenario
  LABELS unit)
rampmerge_add_test(network_rebuild_test
  SOURCES network_rebuild_test.cpp
  LIBS rampmerge_scenario
  LABELS sumo)

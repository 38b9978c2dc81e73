rampmerge_add_test(scenario_test
  SOURCES scenario_test.cpp geometry_test.cpp
  LIBS rampmerge_scenario
  LABELS unit)
rampmerge_add_test(network_rebuild_test
  SOURCES network_rebuild_test.cpp
  LIBS rampmerge_scenario
  LABELS sumo)
# Road geometries: every shipped geometry.toml, and the metadata refusals that need no SUMO.
rampmerge_add_test(geometry_metadata_test
  SOURCES geometry_metadata_test.cpp
  LIBS rampmerge_scenario
  LABELS unit)
# tools/make_network with netconvert in the loop: shipped folders rebuild, bad parameters refused.
rampmerge_add_test(geometry_generator_test
  SOURCES geometry_generator_test.cpp
  LIBS rampmerge_scenario
  LABELS sumo
  TIMEOUT 180)

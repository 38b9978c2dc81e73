# MergeEnv, the episode runner and simulate() with real SUMO.
rampmerge_add_test(env_test
  SOURCES merge_env_test.cpp sumo_traffic_test.cpp
  LIBS rampmerge_env
  LABELS sumo)

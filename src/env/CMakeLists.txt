rampmerge_add_module(env
  SOURCES merge_env.cpp runner.cpp world.cpp simulation.cpp
  DEPS rampmerge_sumo rampmerge_observation rampmerge_reward rampmerge_policy rampmerge_safety)

# The ideal-table oracle: SUMO-free, so it may not depend on sumo, env or agent.
rampmerge_add_module(ideal
  SOURCES plan.cpp rollout.cpp oracle.cpp
  DEPS rampmerge_policy rampmerge_reward rampmerge_scenario)

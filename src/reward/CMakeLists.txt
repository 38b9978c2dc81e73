rampmerge_add_module(reward
  SOURCES events.cpp reward.cpp
  DEPS rampmerge_scenario)

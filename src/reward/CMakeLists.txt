rampmerge_add_module(reward
  SOURCES events.cpp reward.cpp step_rule.cpp
  DEPS rampmerge_scenario)

rampmerge_add_module(policy
  SOURCES policy.cpp
  DEPS rampmerge_observation)

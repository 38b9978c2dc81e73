rampmerge_add_module(observation
  SOURCES observation.cpp
  DEPS rampmerge_scenario)

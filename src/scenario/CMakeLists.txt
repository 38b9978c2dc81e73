rampmerge_add_module(scenario
  SOURCES geometry.cpp snapshot.cpp scenario.cpp
  DEPS rampmerge_config
  PRIVATE_DEPS tomlplusplus::tomlplusplus)

rampmerge_add_module(config
  SOURCES config.cpp
  DEPS rampmerge_core
  PRIVATE_DEPS tomlplusplus::tomlplusplus)

# The only module that includes libsumo.
rampmerge_add_module(sumo
  SOURCES session.cpp bridge.cpp gui.cpp
  DEPS rampmerge_scenario SUMO::libsumocpp)

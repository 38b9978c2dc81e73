# The only module that includes libsumo: linked PRIVATE, so no other stage sees its headers.
rampmerge_add_module(sumo
  SOURCES session.cpp bridge.cpp gui.cpp ssm.cpp
  DEPS rampmerge_scenario
  PRIVATE_DEPS SUMO::libsumocpp EXPAT::EXPAT)

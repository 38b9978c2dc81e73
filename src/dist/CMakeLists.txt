# The only stage that calls MPI (as src/sumo/ is the only one that calls libsumo).
rampmerge_add_module(dist
  SOURCES ranks.cpp
  DEPS rampmerge_core
  PRIVATE_DEPS MPI::MPI_CXX)

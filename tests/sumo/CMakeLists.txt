# Real SUMO in the loop; every test runs in its own process (libsumo: one simulation per process).
rampmerge_add_test(sumo_test
  SOURCES session_test.cpp bridge_test.cpp collisions_test.cpp
  LIBS rampmerge_env
  LABELS sumo)

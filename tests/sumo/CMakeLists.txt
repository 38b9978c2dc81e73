# Real SUMO in the loop; every test runs in its own process (libsumo: one simulation per process).
# (session_test calls libsumo itself, to check the bridge's guard: it links libsumo directly)
rampmerge_add_test(sumo_test
  SOURCES session_test.cpp bridge_test.cpp collisions_test.cpp
  LIBS rampmerge_env SUMO::libsumocpp
  LABELS sumo)
# Road geometries with real SUMO: x on every shipped and a generated geometry, background traffic,
# refusals of networks that do not fit, and results equal to the taper's where the problem is.
rampmerge_add_test(geometry_sumo_test
  SOURCES geometry_bridge_test.cpp geometry_refusal_test.cpp
  LIBS rampmerge_env rampmerge_policy
  LABELS sumo)
rampmerge_add_test(geometry_equivalence_test
  SOURCES geometry_equivalence_test.cpp
  LIBS rampmerge_env rampmerge_policy
  LABELS sumo
  TIMEOUT 600
  NEEDS_BIN)
# SUMO's SSM device output, read from text (no SUMO needed: the format as SUMO 1.15 writes it).
rampmerge_add_test(ssm_output_test
  SOURCES ssm_output_test.cpp
  LIBS rampmerge_sumo
  LABELS unit)

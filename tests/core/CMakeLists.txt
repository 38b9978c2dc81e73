rampmerge_add_test(core_test
  SOURCES rng_test.cpp kinematics_test.cpp atomic_file_test.cpp
  LIBS rampmerge_core
  LABELS unit)

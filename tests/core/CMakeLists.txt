rampmerge_add_test(core_test
  SOURCES rng_test.cpp kinematics_test.cpp atomic_file_test.cpp format_test.cpp names_test.cpp
  LIBS rampmerge_core rampmerge_reward
  LABELS unit)

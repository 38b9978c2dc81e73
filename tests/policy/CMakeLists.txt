rampmerge_add_test(policy_test
  SOURCES policy_test.cpp
  LIBS rampmerge_policy
  LABELS unit)

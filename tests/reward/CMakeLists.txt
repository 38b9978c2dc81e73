rampmerge_add_test(reward_test
  SOURCES events_test.cpp reward_test.cpp step_rule_test.cpp
  LIBS rampmerge_reward
  LABELS unit)

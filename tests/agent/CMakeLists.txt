# Tests of the DDPG learner (src/agent). Labels: unit, gradcheck.
rampmerge_add_test(agent_test
  SOURCES mlp_test.cpp adam_test.cpp replay_buffer_test.cpp gaussian_noise_test.cpp
          checkpoint_test.cpp ddpg_agent_test.cpp learning_test.cpp td3_test.cpp inspect_test.cpp
  LIBS rampmerge_agent
  LABELS unit)

rampmerge_add_test(agent_gradcheck_test
  SOURCES mlp_gradcheck_test.cpp ddpg_agent_gradcheck_test.cpp
  LIBS rampmerge_agent
  LABELS gradcheck)

# Its own binary: it replaces the global operator new to count allocations.
rampmerge_add_test(agent_no_alloc_test
  SOURCES no_alloc_test.cpp
  LIBS rampmerge_agent
  LABELS unit)

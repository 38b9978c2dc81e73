# The DDPG learner: networks, Adam, replay, exploration noise, checkpoints. Nothing SUMO.
rampmerge_add_module(agent
  SOURCES mlp.cpp adam.cpp replay_buffer.cpp gaussian_noise.cpp ddpg_agent.cpp checkpoint.cpp
          state_record.cpp inspect.cpp
  DEPS rampmerge_config Eigen3::Eigen)

# std::sqrt without errno, so that Adam's loop vectorises (IEEE results unchanged).
target_compile_options(rampmerge_agent PRIVATE -fno-math-errno)

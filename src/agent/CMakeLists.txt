# The DDPG learner: networks, Adam, replay, exploration noise, checkpoints. Nothing SUMO.
rampmerge_add_module(agent
  SOURCES mlp.cpp adam.cpp replay_buffer.cpp gaussian_noise.cpp ddpg_agent.cpp checkpoint.cpp
  DEPS rampmerge_core Eigen3::Eigen)

# GCC 12 reports its own AVX-512 intrinsics (_mm512_undefined_*, reached through Eigen's packet
# code under -march=native) as uninitialized: GCC bug 105593, fixed in GCC 13. Targets of this
# module that instantiate Eigen's AVX-512 code add this interface target.
add_library(rampmerge_agent_gcc12_workaround INTERFACE)
target_compile_options(rampmerge_agent_gcc12_workaround INTERFACE
  $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-uninitialized -Wno-maybe-uninitialized>)

# std::sqrt without errno, so that Adam's loop vectorises (IEEE results unchanged).
target_compile_options(rampmerge_agent PRIVATE -fno-math-errno)
target_link_libraries(rampmerge_agent PRIVATE rampmerge_agent_gcc12_workaround)

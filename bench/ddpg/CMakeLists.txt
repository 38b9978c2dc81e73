# DDPG update benchmark: rampmerge_agent against libtorch C++ doing the identical update.
# libtorch is optional and looked up here only; without it the benchmark still builds and says
# that the baseline is missing.
add_executable(bench_ddpg bench_ddpg.cpp)
target_link_libraries(bench_ddpg PRIVATE rampmerge_agent
                      rampmerge_warnings rampmerge_options)

find_package(Torch QUIET PATHS /usr/lib/x86_64-linux-gnu/cmake/Torch)
if(Torch_FOUND)
  # The one translation unit that includes torch/torch.h (~30 s to compile), kept apart so that
  # editing the benchmark does not rebuild it. It sees no project header.
  add_library(bench_ddpg_libtorch STATIC libtorch_ddpg.cpp)
  target_link_libraries(bench_ddpg_libtorch PUBLIC ${TORCH_LIBRARIES})
  target_compile_options(bench_ddpg_libtorch PRIVATE -w)
  target_compile_definitions(bench_ddpg PRIVATE RAMPMERGE_HAVE_LIBTORCH=1)
  target_link_libraries(bench_ddpg PRIVATE bench_ddpg_libtorch)
  message(STATUS "bench/ddpg: libtorch ${Torch_VERSION} found; the benchmark includes its baseline")
else()
  message(STATUS "bench/ddpg: libtorch not found; the benchmark reports its baseline as missing")
endif()

add_executable(bench_bridge bridge_bench.cpp ../machine.cpp)
target_link_libraries(bench_bridge PRIVATE rampmerge_env rampmerge_warnings rampmerge_options)
target_include_directories(bench_bridge PRIVATE ${PROJECT_SOURCE_DIR}/bench)
target_compile_definitions(bench_bridge PRIVATE RAMPMERGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench_bridge bridge_bench.cpp ../machine.cpp)
# the bare libsumo loop it compares with needs libsumo itself
target_link_libraries(bench_bridge PRIVATE rampmerge_env SUMO::libsumocpp rampmerge_warnings rampmerge_options)
target_include_directories(bench_bridge PRIVATE ${PROJECT_SOURCE_DIR}/bench)
target_compile_definitions(bench_bridge PRIVATE RAMPMERGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench_soak soak_bench.cpp ../machine.cpp)
target_link_libraries(bench_soak PRIVATE rampmerge_training rampmerge_warnings rampmerge_options)
target_include_directories(bench_soak PRIVATE ${PROJECT_SOURCE_DIR}/bench)
target_compile_definitions(bench_soak PRIVATE RAMPMERGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           RAMPMERGE_BIN="$<TARGET_FILE:rampmerge>")
add_dependencies(bench_soak rampmerge)  # the replays run the binary

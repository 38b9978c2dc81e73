# What the safety figures cost: the standard test with RSS evaluation on and off, and with SUMO's
# SSM device (`rampmerge test --ssm`).
add_executable(bench_safety safety_bench.cpp ../machine.cpp)
target_link_libraries(bench_safety PRIVATE rampmerge_warnings rampmerge_options)
target_include_directories(bench_safety PRIVATE ${PROJECT_SOURCE_DIR}/bench)
target_compile_definitions(bench_safety PRIVATE RAMPMERGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           RAMPMERGE_BIN="$<TARGET_FILE:rampmerge>")
add_dependencies(bench_safety rampmerge)

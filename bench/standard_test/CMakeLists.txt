# Wall time of the whole standard test (`rampmerge test`, the constant ego) at --jobs 1 and 2.
add_executable(bench_standard_test standard_test_bench.cpp ../machine.cpp)
target_link_libraries(bench_standard_test PRIVATE rampmerge_warnings rampmerge_options)
target_include_directories(bench_standard_test PRIVATE ${PROJECT_SOURCE_DIR}/bench)
target_compile_definitions(bench_standard_test PRIVATE RAMPMERGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           RAMPMERGE_BIN="$<TARGET_FILE:rampmerge>")
add_dependencies(bench_standard_test rampmerge)

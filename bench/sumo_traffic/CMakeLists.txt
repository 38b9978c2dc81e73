# What SUMO's own drivers cost (issue 18 item 6): the standard test with `sumo` traffic against
# constant traffic.
add_executable(bench_sumo_traffic sumo_traffic_bench.cpp ../machine.cpp)
target_link_libraries(bench_sumo_traffic PRIVATE rampmerge_warnings rampmerge_options)
target_include_directories(bench_sumo_traffic PRIVATE ${PROJECT_SOURCE_DIR}/bench)
target_compile_definitions(bench_sumo_traffic PRIVATE RAMPMERGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           RAMPMERGE_BIN="$<TARGET_FILE:rampmerge>")
add_dependencies(bench_sumo_traffic rampmerge)

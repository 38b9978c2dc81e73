# Fuzz harnesses, one per parser of outside input (issue 16 item 1; docs/testing.md#reliability).
# With -DRAMPMERGE_FUZZ=ON (clang, tools/fuzz.sh) each is a libFuzzer binary fuzz_<name>.
# Otherwise each is a program that replays the seed corpus and every past crash's input, a test
# with label fuzz.
set(fuzz_harnesses config geometry checkpoint capture cli)
set(fuzz_libs_config rampmerge_config)
set(fuzz_libs_geometry rampmerge_scenario)
set(fuzz_libs_checkpoint rampmerge_agent)
set(fuzz_libs_capture rampmerge_replay)
set(fuzz_libs_cli rampmerge_app_commands CLI11::CLI11)
foreach(h IN LISTS fuzz_harnesses)
  if(RAMPMERGE_FUZZ)
    set(target fuzz_${h})
    add_executable(${target} fuzz_${h}.cpp)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  else()
    set(target fuzz_${h}_replay)
    add_executable(${target} fuzz_${h}.cpp fuzz_main.cpp)
    add_test(NAME Fuzz.${h}.CorpusAndRegressions
             COMMAND ${target} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${h}
                     ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${h})
    set_tests_properties(Fuzz.${h}.CorpusAndRegressions PROPERTIES LABELS fuzz TIMEOUT 300
                         ENVIRONMENT "SUMO_HOME=/usr/share/sumo")
  endif()
  target_link_libraries(${target} PRIVATE ${fuzz_libs_${h}} rampmerge_warnings rampmerge_options)
  target_compile_definitions(${target} PRIVATE RAMPMERGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()

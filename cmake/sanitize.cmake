# Sanitizer and fuzzing flags (docs/testing.md#reliability), on top of RAMPMERGE_SANITIZE in the
# top-level CMakeLists.txt, which adds -fsanitize=<list> to every project target:
#   -DRAMPMERGE_SANITIZE=address,undefined   every undefined-behaviour report is fatal, so a test
#                                            that triggers one fails
#   -DRAMPMERGE_FUZZ=ON                      (clang) coverage for libFuzzer in the project's code;
#                                            tests/fuzz then builds the fuzz_<name> binaries
option(RAMPMERGE_FUZZ "Build the libFuzzer harnesses of tests/fuzz (clang; tools/fuzz.sh)" OFF)
if(RAMPMERGE_SANITIZE)
  target_compile_options(rampmerge_options INTERFACE -fno-sanitize-recover=all)
  target_link_options(rampmerge_options INTERFACE -fno-sanitize-recover=all)
endif()
if(RAMPMERGE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "RAMPMERGE_FUZZ needs clang (CXX=clang++-14; tools/fuzz.sh sets it)")
  endif()
  target_compile_options(rampmerge_options INTERFACE -fsanitize=fuzzer-no-link)
endif()

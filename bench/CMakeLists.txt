# Benchmarks (not tests): each subfolder is one benchmark program that ends its output with
#   RESULT name=<name> ratio=<value> key=value ...
# Optional baselines (libtorch) are looked up here only, never by the main build.
file(GLOB bench_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir IN LISTS bench_dirs)
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

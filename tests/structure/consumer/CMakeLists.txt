# A project of someone else's that uses an installed rampmerge (tests/structure/package_test.sh).
cmake_minimum_required(VERSION 3.25)
project(rampmerge_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(rampmerge 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE rampmerge::env)

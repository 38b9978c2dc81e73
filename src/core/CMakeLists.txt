rampmerge_add_module(core
  SOURCES atomic_file.cpp
  DEPS spdlog::spdlog)
target_include_directories(rampmerge_core PUBLIC ${PROJECT_BINARY_DIR}/generated)

rampmerge_add_module(core
  SOURCES atomic_file.cpp
  DEPS spdlog::spdlog fmt::fmt)
target_include_directories(rampmerge_core PUBLIC ${PROJECT_BINARY_DIR}/generated)

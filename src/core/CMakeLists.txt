rampmerge_add_module(core
  SOURCES atomic_file.cpp
  DEPS spdlog::spdlog fmt::fmt)
target_include_directories(rampmerge_core PUBLIC $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>)
install(FILES ${PROJECT_BINARY_DIR}/generated/rampmerge/version.hpp DESTINATION ${RAMPMERGE_INCLUDE_INSTALL_DIR}/rampmerge)

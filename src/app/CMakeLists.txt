# The app only wires stages; every command has its own file.
rampmerge_add_module(app_commands
  SOURCES common.cpp simulate.cpp config_cmd.cpp ideal_cmd.cpp test_cmd.cpp replay_cmd.cpp train_cmd.cpp
          select_cmd.cpp sweep_cmd.cpp inspect_cmd.cpp
  DEPS rampmerge_env rampmerge_training rampmerge_evaluation rampmerge_report rampmerge_replay CLI11::CLI11 nlohmann_json::nlohmann_json)
add_executable(rampmerge main.cpp)
target_link_libraries(rampmerge PRIVATE rampmerge_app_commands rampmerge_warnings rampmerge_options)
set_target_properties(rampmerge PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
install(TARGETS rampmerge RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

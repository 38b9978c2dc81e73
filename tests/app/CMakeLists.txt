# The command line, run as a user would (each test starts the real binary).
rampmerge_add_test(cli_test
  SOURCES cli_test.cpp
  LIBS nlohmann_json::nlohmann_json
  LABELS sumo
  NEEDS_BIN)
rampmerge_add_test(sweep_cmd_test
  SOURCES sweep_cmd_test.cpp
  LABELS smoke
  TIMEOUT 300
  NEEDS_BIN)

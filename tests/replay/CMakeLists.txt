# Tests of captures and replay (src/replay, src/app/replay_cmd.cpp).
rampmerge_add_test(replay_unit_test
  SOURCES capture_test.cpp
  LIBS rampmerge_replay
  LABELS unit)

# Real SUMO and the real `rampmerge replay`; sumo-gui under Xvfb for the frames.
rampmerge_add_test(replay_sumo_test
  SOURCES replay_test.cpp
  LIBS rampmerge_replay nlohmann_json::nlohmann_json
  LABELS sumo
  TIMEOUT 300
  NEEDS_BIN)

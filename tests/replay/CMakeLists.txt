# Tests of captures and replay (src/replay, src/app/replay_cmd.cpp).
rampmerge_add_test(replay_unit_test
  SOURCES capture_test.cpp
  LIBS rampmerge_replay
  LABELS unit)

# Real SUMO and the real `rampmerge replay`; sumo-gui under Xvfb for the frames (read with
# Debian's libpng-dev, to check their pixels).
find_package(PNG REQUIRED)
rampmerge_add_test(replay_sumo_test
  SOURCES replay_test.cpp
  LIBS rampmerge_replay rampmerge_safety nlohmann_json::nlohmann_json PNG::PNG
  LABELS sumo
  TIMEOUT 300
  NEEDS_BIN)

# Tests of captures and replay (src/replay, src/app/replay_cmd.cpp).
rampmerge_add_test(replay_unit_test
  SOURCES capture_test.cpp
  LIBS rampmerge_replay
  LABELS unit)

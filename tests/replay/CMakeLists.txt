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

# tools/collision_kinds.py on captures of a real full-scene test: its counts equal collisions.csv.
if(EXISTS /usr/bin/python3)
  add_test(NAME CollisionKinds.CountsEqualTheTestsOwn
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/collision_kinds_test.py
                   ${PROJECT_SOURCE_DIR}/tools/collision_kinds.py $<TARGET_FILE:rampmerge>
                   ${PROJECT_SOURCE_DIR}/sumo_networks/taper)
  set_tests_properties(CollisionKinds.CountsEqualTheTestsOwn PROPERTIES LABELS sumo TIMEOUT 300)
endif()

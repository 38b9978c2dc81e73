# Capture files, headless and sumo-gui replay, frames and videos. Knows nothing of the learner:
# it watches MergeEnv through env::StepObserver and replays through the bridge.
rampmerge_add_module(replay
  SOURCES capture.cpp capture_observer.cpp fcd_writer.cpp replayer.cpp video.cpp
  DEPS rampmerge_env nlohmann_json::nlohmann_json)

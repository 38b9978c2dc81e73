rampmerge_add_module(training
  SOURCES trainer.cpp run_folder.cpp training_loop.cpp parallel_loop.cpp
  DEPS rampmerge_env rampmerge_agent rampmerge_dist rampmerge_ideal)

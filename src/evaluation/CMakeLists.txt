# Two libraries: the plain result tables (no SUMO, so report can read them) and the runner.
rampmerge_add_module(eval_table
  SOURCES eval_table.cpp ego_spec.cpp
  DEPS rampmerge_scenario)
rampmerge_add_module(evaluation
  SOURCES network_policy.cpp standard_test.cpp workers.cpp selection.cpp run_selection.cpp test_run.cpp
  DEPS rampmerge_eval_table rampmerge_env rampmerge_ideal rampmerge_agent rampmerge_dist)

# Tables -> report files. Knows nothing of SUMO: it reads the oracle's results and the
# evaluation's plain tables (rampmerge_eval_table), never the runner.
rampmerge_add_module(report
  SOURCES format.cpp ideal_report.cpp test_report.cpp sweep_report.cpp
  DEPS rampmerge_ideal rampmerge_eval_table rampmerge_core nlohmann_json::nlohmann_json)

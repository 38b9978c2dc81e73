rampmerge_add_test(report_test
  SOURCES report_test.cpp
  LIBS rampmerge_report
  LABELS unit)

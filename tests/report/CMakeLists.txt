rampmerge_add_test(report_test
  SOURCES report_test.cpp sweep_report_test.cpp
  LIBS rampmerge_report
  LABELS unit)
# tools/plot_tables.py on small fixtures, with Debian's python3 (matplotlib, numpy).
if(EXISTS /usr/bin/python3)
  add_test(NAME PlotTables.DrawsEveryPlotFromFixtures
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/plot_tables_test.py
                   ${PROJECT_SOURCE_DIR}/tools/plot_tables.py ${CMAKE_CURRENT_SOURCE_DIR}/data)
  set_tests_properties(PlotTables.DrawsEveryPlotFromFixtures PROPERTIES LABELS unit TIMEOUT 120)
endif()
# tools/compare_tests.py on two small summaries.
if(EXISTS /usr/bin/python3)
  add_test(NAME CompareTests.TablesMatchTheSummaries
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/compare_tests_test.py
                   ${PROJECT_SOURCE_DIR}/tools/compare_tests.py ${CMAKE_CURRENT_SOURCE_DIR}/data)
  set_tests_properties(CompareTests.TablesMatchTheSummaries PROPERTIES LABELS unit TIMEOUT 60)
endif()

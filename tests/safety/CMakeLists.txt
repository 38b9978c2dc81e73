# RSS distances, margins, TTC and the shield on plain snapshots.
rampmerge_add_test(safety_test
  SOURCES rss_test.cpp
  LIBS rampmerge_safety
  LABELS unit)

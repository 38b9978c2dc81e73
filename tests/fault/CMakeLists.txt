# Faults and bad input (issue 16; docs/testing.md#reliability). Label: fault. Every test runs the
# real binary with real SUMO.
rampmerge_add_test(fault_cli_test
  SOURCES bad_cli_test.cpp
  LABELS fault
  NEEDS_BIN)

# Faults and bad input (issue 16; docs/testing.md#reliability). Label: fault. Every test runs the
# real binary with real SUMO.
rampmerge_add_test(fault_cli_test
  SOURCES bad_cli_test.cpp
  LABELS fault
  NEEDS_BIN)
# 4 x 1,000 runs of the binary: a checkpoint and a capture, cut and bit-flipped
rampmerge_add_test(fault_corruption_test
  SOURCES corruption_test.cpp
  LIBS rampmerge_agent rampmerge_replay
  LABELS fault
  TIMEOUT 600
  NEEDS_BIN)

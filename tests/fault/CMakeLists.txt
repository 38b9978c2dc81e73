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
# RLIMIT_FSIZE, a read-only folder, a full tmpfs (the last two need mount rights as root)
rampmerge_add_test(fault_disk_test
  SOURCES disk_test.cpp
  LIBS rampmerge_agent
  LABELS fault
  TIMEOUT 300
  NEEDS_BIN)
# SIGKILL at seeded random moments (a random time, a checkpoint write, a scoring run), then
# --resume: byte-identical to an uninterrupted run. The full run is --points 20 (docs/testing.md).
if(EXISTS /usr/bin/python3)
  add_test(NAME Fault.CrashResumeAtRandomPoints
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/crash_resume_test.py
                   $<TARGET_FILE:rampmerge> --points 6)
  set_tests_properties(Fault.CrashResumeAtRandomPoints PROPERTIES LABELS fault TIMEOUT 600
                       ENVIRONMENT "SUMO_HOME=/usr/share/sumo")
endif()
# a vehicle removed behind the bridge's back (its test hook), lanes that do not connect
rampmerge_add_test(fault_sumo_test
  SOURCES sumo_failure_test.cpp
  LIBS rampmerge_agent rampmerge_sumo
  LABELS fault
  TIMEOUT 300
  NEEDS_BIN)

rampmerge_add_test(ranks_test SOURCES ranks_test.cpp LIBS rampmerge_dist LABELS unit)

# The same tests as 3 ranks of an MPI job, and the MPI claims of train and test end to end.
set(mpirun ${MPIEXEC_EXECUTABLE} --allow-run-as-root --oversubscribe)
add_test(NAME Dist.RanksTestAsThreeMpiRanks COMMAND ${mpirun} -n 3 $<TARGET_FILE:ranks_test>)
set_tests_properties(Dist.RanksTestAsThreeMpiRanks PROPERTIES LABELS unit TIMEOUT 120)
add_test(NAME Dist.MpiTestAndTrainAreExactAndResume
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_cli_test.sh $<TARGET_FILE:rampmerge>
                 ${MPIEXEC_EXECUTABLE} ${PROJECT_SOURCE_DIR})
set_tests_properties(Dist.MpiTestAndTrainAreExactAndResume PROPERTIES
                     LABELS smoke TIMEOUT 300 ENVIRONMENT "SUMO_HOME=/usr/share/sumo")

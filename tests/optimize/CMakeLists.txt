# optimize: the NLopt wrapper on objectives with known minima across every
# algorithm offered, the tuning objective, its outputs, database tables and workflow
rc_add_test(optimize optim rc_optimize)
rc_add_test(optimize tune rc_optimize)
rc_add_test(optimize tune_out rc_optimize)
add_dependencies(test_optimize_tune_out railcal)
rc_add_test(optimize tune_run rc_optimize)
add_dependencies(test_optimize_tune_run railcal)
rc_add_test(optimize tune_db rc_optimize)
rc_add_test(optimize tune_sync rc_optimize)
rc_add_test(optimize tune_front rc_optimize)
rc_add_test(optimize tune_print rc_optimize)
rc_add_test(optimize tune_rare rc_optimize)
add_dependencies(test_optimize_tune_rare railcal)
add_dependencies(test_optimize_tune_db railcal)
# tuning on MPI ranks (when built with MPI): mpirun -n 3 and -n 2 against one
# process, byte for byte
if(MPI_C_FOUND AND MPIEXEC_EXECUTABLE)
  add_test(NAME optimize/tune_mpi
    COMMAND sh ${RC_TESTS_DIR}/optimize/test_tune_mpi.sh ${MPIEXEC_EXECUTABLE} $<TARGET_FILE:railcal> ${CMAKE_SOURCE_DIR}
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(optimize/tune_mpi PROPERTIES TIMEOUT 300)
  if(RAILCAL_SANITIZE)
    set_tests_properties(optimize/tune_mpi PROPERTIES ENVIRONMENT RC_TEST_LIGHT=1)
  endif()
endif()
# tuning over a drive cycle: the sample set the cycle's events, a `railcal cycle`
# study of the tuned overlay the same figures to the bit, the per-cycle constraint
rc_add_test(optimize tune_cycle rc_optimize)
add_dependencies(test_optimize_tune_cycle railcal)
# tune --resume: killed or stopped, resumed to the uninterrupted run's outputs and rows
rc_add_test(optimize tune_resume rc_optimize)
add_dependencies(test_optimize_tune_resume railcal)

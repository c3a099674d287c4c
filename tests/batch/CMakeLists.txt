rc_add_test(batch sampler rc_batch)
rc_add_test(batch stats rc_batch)
rc_add_test(batch batch rc_batch)
rc_add_test(batch batch_models rc_batch)
rc_add_test(batch sweep rc_batch)
rc_add_test(batch pages rc_batch)
rc_add_test(batch summary rc_batch)
rc_add_test(batch blocking rc_batch)
rc_add_test(batch sobol rc_batch)
rc_add_test(batch sobol_study rc_batch)
rc_add_test(batch strata rc_batch)
# MPI sweeps (when built with MPI): mpirun -n 3 against one process, byte for byte
if(MPI_C_FOUND AND MPIEXEC_EXECUTABLE)
  add_test(NAME batch/mpi
    COMMAND sh ${RC_TESTS_DIR}/batch/test_mpi.sh ${MPIEXEC_EXECUTABLE} $<TARGET_FILE:railcal> ${CMAKE_SOURCE_DIR}
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(batch/mpi PROPERTIES TIMEOUT 300)
  # railcal rare over ranks: mpirun -n 3 against one process, byte for byte
  add_test(NAME batch/mpi_rare
    COMMAND sh ${RC_TESTS_DIR}/batch/test_mpi_rare.sh ${MPIEXEC_EXECUTABLE} $<TARGET_FILE:railcal> ${CMAKE_SOURCE_DIR})
  set_tests_properties(batch/mpi_rare PROPERTIES TIMEOUT 300)
  # railcal cycle over ranks: mpirun -n 3 against one process, byte for byte
  add_test(NAME batch/mpi_cycle
    COMMAND sh ${RC_TESTS_DIR}/batch/test_mpi_cycle.sh ${MPIEXEC_EXECUTABLE} $<TARGET_FILE:railcal> ${CMAKE_SOURCE_DIR})
  set_tests_properties(batch/mpi_cycle PROPERTIES TIMEOUT 300)
  # faults: a worker rank killed mid-run and resumed; rank 0's disk full (a tmpfs:
  # skipped without mount permission)
  foreach(fault kill diskfull)
    add_test(NAME batch/mpi_${fault}
      COMMAND sh ${RC_TESTS_DIR}/batch/test_mpi_faults.sh ${fault} ${MPIEXEC_EXECUTABLE} $<TARGET_FILE:railcal> ${CMAKE_SOURCE_DIR}
      WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
    set_tests_properties(batch/mpi_${fault} PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
    if(RAILCAL_SANITIZE)
      set_tests_properties(batch/mpi_${fault} PROPERTIES ENVIRONMENT RC_TEST_LIGHT=1)
    endif()
  endforeach()
  # the example scripts of docs/cluster.md (Slurm stood in for, see the script)
  add_test(NAME batch/cluster_scripts
    COMMAND bash ${RC_TESTS_DIR}/batch/test_cluster_scripts.sh ${MPIEXEC_EXECUTABLE} $<TARGET_FILE:railcal> ${CMAKE_SOURCE_DIR}
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(batch/cluster_scripts PROPERTIES TIMEOUT 300)
  # the same scripts under a real single-node Slurm (scripts/slurm-local.sh);
  # skipped without slurm-wlm + munge or root, failed instead with RAILCAL_SLURM=require (CI)
  add_test(NAME batch/slurm
    COMMAND bash ${RC_TESTS_DIR}/batch/test_slurm.sh $<TARGET_FILE:railcal> ${CMAKE_SOURCE_DIR}
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(batch/slurm PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77)
endif()
# the exports of a saltelli sweep in OpenTURNS' and SALib's layouts (python3 only)
find_program(RC_PYTHON3 python3)
if(RC_PYTHON3)
  add_test(NAME batch/sobol_layout
    COMMAND ${RC_PYTHON3} ${RC_TESTS_DIR}/batch/test_sobol_layout.py $<TARGET_FILE:railcal>
            ${CMAKE_SOURCE_DIR}/params/scenarios/downshift_3_2_sweep.yaml
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
endif()
rc_add_test(batch subset rc_batch)
rc_add_test(batch rare_study rc_batch)
# the summary's peak heap against its stated bound: railcal's own allocations
# counted by wrapping malloc (SQLite and OpenMP are shared libraries, not counted)
rc_add_test(batch summary_memory rc_batch)
target_link_options(test_batch_summary_memory PRIVATE
  -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc -Wl,--wrap=free)

# cost.cmake - the COST (seconds) of the slowest tests, so that ctest -j starts them first.
# Measured in .ci/run on the 2-core machine (2026-12-24, ctest -j2: docs/testing.md);
# a build keeps its own measured costs in Testing/Temporary/CTestCostData.txt after its
# first run, so these matter for a fresh build (CI's). A test's properties can be set
# only in the directory that adds it: rc_apply_costs runs at the end of each directory
# of tests (deferred by rc_add_test, and by tests/CMakeLists.txt for its own).
if(RAILCAL_SANITIZE)
  set(RC_TEST_COSTS
    batch/mpi_cycle 34 app/cli_batch 33 app/cli_merge 26 core/lanes 25 app/railcal 22
    app/cli_tune 20 report/report 16 app/cli_cycle_shard 14 app/cli_rules 14
    batch/mpi_kill 14 app/cli_rare 12 batch/batch 11 optimize/tune_mpi 9 app/cli_params 9
    batch/sobol_study 8 batch/mpi_rare 8 app/cli_report 8 app/docs_cycle 8 app/cli_cycle 8)
else()
  set(RC_TEST_COSTS
    docs/examples 83 batch/slurm 45 scripts/shape 14 batch/mpi_cycle 12 batch/mpi_kill 10
    docs/validation 8 scripts/numpy_lockstep 8 report/report 6 optimize/tune_mpi 6
    core/lanes 4 app/cli_merge 4 batch/mpi 4 batch/mpi_rare 4 app/cli_cycle_shard 4
    golden/outputs 4)
endif()

# set the COST of each listed test added in the current directory
function(rc_apply_costs)
  set(costs ${RC_TEST_COSTS})
  while(costs)
    list(POP_FRONT costs name cost)
    if(TEST ${name})
      set_tests_properties(${name} PROPERTIES COST ${cost})
    endif()
  endwhile()
endfunction()

# at the end of the current directory, once
function(rc_defer_costs)
  get_directory_property(done RC_COSTS_DEFERRED)
  if(NOT done)
    set_directory_properties(PROPERTIES RC_COSTS_DEFERRED ON)
    cmake_language(DEFER CALL rc_apply_costs)
  endif()
endfunction()

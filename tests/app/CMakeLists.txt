# CLI tests: see test_railcal.c (runs the built railcal executable)
rc_add_test(app railcal rc_core)
add_dependencies(test_app_railcal railcal)
rc_add_test(app cli_batch rc_results)
add_dependencies(test_app_cli_batch railcal)
rc_add_test(app cli_report rc_results)
add_dependencies(test_app_cli_report railcal)
rc_add_test(app cli_sim rc_core)
add_dependencies(test_app_cli_sim railcal)
rc_add_test(app cli_tune rc_core)
add_dependencies(test_app_cli_tune railcal)
# the shared helpers of the commands, compiled into the test
rc_add_test(app cli rc_batch rc_results rc_core)
target_sources(test_app_cli PRIVATE ${CMAKE_SOURCE_DIR}/app/rc_cli.c)
target_link_libraries(test_app_cli PRIVATE OpenMP::OpenMP_C)
rc_add_test(app cli_merge rc_results)
add_dependencies(test_app_cli_merge railcal)
rc_add_test(app cli_params rc_core)
add_dependencies(test_app_cli_params railcal)
rc_add_test(app cli_rules rc_results)
add_dependencies(test_app_cli_rules railcal)
rc_add_test(app cli_write rc_results)
add_dependencies(test_app_cli_write railcal)
rc_add_test(app cli_cycle rc_results)
add_dependencies(test_app_cli_cycle railcal)
# every ```sh block of docs/cycle.md runs
add_test(NAME app/docs_cycle
  COMMAND sh ${CMAKE_SOURCE_DIR}/tests/app/test_docs_cycle.sh ${CMAKE_SOURCE_DIR} $<TARGET_FILE:railcal>)
# sanitizer builds (~14x slower): smaller fleets in test_cli_cycle
if(RAILCAL_SANITIZE)
  set_tests_properties(app/cli_cycle PROPERTIES
    ENVIRONMENT "CMOCKA_MESSAGE_OUTPUT=stdout;RC_TEST_LIGHT=1")
endif()
rc_add_test(app cli_rare rc_results)
add_dependencies(test_app_cli_rare railcal)
# railcal cycle --shard k/K and the merge of the shards
rc_add_test(app cli_cycle_shard rc_results)
add_dependencies(test_app_cli_cycle_shard railcal)
# railcal bench's per-kernel figures: the pricing and its print compiled in,
# and the command run
rc_add_test(app cli_bench rc_batch rc_results rc_core)
target_sources(test_app_cli_bench PRIVATE ${CMAKE_SOURCE_DIR}/app/rc_cli_bench.c
                                          ${CMAKE_SOURCE_DIR}/app/rc_cli.c)
target_link_libraries(test_app_cli_bench PRIVATE OpenMP::OpenMP_C)
add_dependencies(test_app_cli_bench railcal)
# the libraries come from the system, not from the working directory (RUNPATH)
add_test(NAME app/runpath
  COMMAND sh ${CMAKE_SOURCE_DIR}/tests/app/test_runpath.sh $<TARGET_FILE:railcal>)

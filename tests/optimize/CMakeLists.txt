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
add_dependencies(test_optimize_tune_db railcal)

# optimize/: `railcal tune`, NLopt calibration of the TCU gains (docs/tune.md).
# Included by the top-level CMakeLists.txt (the tune: section reader,
# params/rc_tune_spec.c, is part of rc_params).

pkg_check_modules(NLOPT REQUIRED IMPORTED_TARGET nlopt)

# the optimizer wrapper, the tuning objective, its outputs and database tables
add_library(rc_optimize STATIC
  optimize/rc_optim.c
  optimize/rc_tune.c
  optimize/rc_tune_out.c
  optimize/rc_tune_db.c
  optimize/rc_tune_run.c
  optimize/rc_tune_front.c
  optimize/rc_tune_print.c
  optimize/rc_tune_sync.c
  optimize/rc_tune_rare.c
  optimize/rc_tune_cycle.c)
target_include_directories(rc_optimize PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(rc_optimize PUBLIC rc_batch rc_results rc_core rc_params
                      PkgConfig::NLOPT PkgConfig::SQLITE OpenMP::OpenMP_C ${MATH_LIB})

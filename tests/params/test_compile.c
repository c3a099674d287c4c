/* test_compile.c - the compile step: SI copies of the table and the derived
 * constants of the model against hand-computed numbers. */
#include <math.h>

#include "params/rc_compile.h"
#include "util/rc_fixture.h"

static const double pi = 3.14159265358979323846;

/* rows marked SI arrive in SI: mm and deg rows converted, SI rows untouched */
static void test_si_copies(void **state) {
  (void)state;
  const char *sets[] = {"synchronizer.pitch=8.5", "synchronizer.clearance=0.25",
                        "controller.override.t_trig=3 ms", "synchronizer.x_ring=2.5 mm"};
  rc_model *m = rc_fixture_model(RC_THESIS, sets, RC_NSETS(sets));
  assert_true(m->pitch == 8.5e-3);
  assert_true(m->clearance == 0.25e-3);
  assert_true(m->t_trig == 3e-3);
  assert_true(m->x_ring == 2.5e-3);
  assert_true(m->dt == 1e-5);
  assert_int_equal(m->trace_every, 10);
  assert_int_equal(m->current_gear, RC_GEAR_3);
  assert_int_equal(m->target_gear, RC_GEAR_2);
  assert_true(m->enforce_blocking);
  assert_int_equal(m->mode, RC_MODE_SUPERVISOR);
  free(m);
}

/* angles in degrees: the detent and chamfer constants of 45 deg, the cone arm of 8 deg */
static void test_angles(void **state) {
  (void)state;
  rc_model *m = rc_fixture_model(RC_THESIS, NULL, 0);
  double s45 = sqrt(0.5);
  assert_close(m->tan_beta, 1.0, 1e-15);
  assert_close(m->c1, s45 - 0.08 * s45, 1e-15);
  assert_close(m->c2, s45 + 0.08 * s45, 1e-15);
  assert_close(m->index_k, 0.05 * (1 - 0.08) / (0.08 + 1), 1e-15);
  assert_close(m->btl_k, 3 * 80 * (0.08 + 1) / (1 + 0.08), 1e-12);
  assert_close(m->cone_arm, 0.041 / sin(8 * pi / 180), 1e-15);
  assert_close(m->z, 2e-3, 1e-18); /* scenario.z = 2 mm */
  free(m);
}

/* equivalent inertia (4.16): thesis 1/i^2 and kinematic i^2 reflections */
static void test_equivalent_inertia(void **state) {
  (void)state;
  rc_model *m = rc_fixture_model(RC_DOWNSHIFT, NULL, 0);
  assert_close(m->J_eq, 0.0009 + 0.105 / (2.23 * 2.23), 1e-15);
  assert_close(m->i_cg, 1.41, 0.0);
  assert_close(m->i_tg, 2.23, 0.0);
  free(m);
  const char *sets[] = {"gearbox.inertia_reflection=kinematic"};
  m = rc_fixture_model(RC_DOWNSHIFT, sets, 1);
  assert_close(m->J_eq, 0.0009 + 0.105 * 2.23 * 2.23, 1e-15);
  free(m);
  const char *up[] = {"gearbox.J_red.odd=0.2"};
  m = rc_fixture_model(RC_UPSHIFT, up, 1); /* target 3 on the odd shaft */
  assert_close(m->J_eq, 0.0023 + 0.2 / (1.41 * 1.41), 1e-15);
  free(m);
}

/* clutch drag coefficient: Liu simplified (4.33) and full (4.32) */
static void test_clutch_drag_coefficient(void **state) {
  (void)state;
  rc_model *m = rc_fixture_model(RC_THESIS, NULL, 0);
  double k = 8 * pi * 0.0315 * (0.106 * 0.106 - 0.0965 * 0.0965) * 0.10125 * 0.10125 / 4.1e-4;
  assert_close(m->k_cd, k, 1e-15);
  assert_close(m->k_cd, 0.038081, 1e-6);
  free(m);
  const char *full[] = {"clutch_drag.model=full"};
  m = rc_fixture_model(RC_THESIS, full, 1);
  double re = 0.106, r1 = 0.0965;
  assert_close(m->k_cd, 8 * pi * 0.0315 * (pow(re, 4) - pow(r1, 4)) / (2 * 4.1e-4), 1e-12);
  free(m);
  const char *none[] = {"clutch_drag.model=none"};
  m = rc_fixture_model(RC_THESIS, none, 1);
  assert_close(m->k_cd, 0.0, 0.0);
  free(m);
}

/* hydrodynamic cone constant K_CC 4 pi mu R^3 b with (4.9), (4.10) */
static void test_hydrodynamic_constant(void **state) {
  (void)state;
  rc_model *m = rc_fixture_model(RC_THESIS, NULL, 0);
  double b_i = 0.0695 - 3 * 1.5e-4 / 2, K_CC = 1 + (1 - 3) * 1.5e-4 / b_i;
  assert_close(K_CC, 0.995669, 1e-6);
  assert_close(m->hyd_k, K_CC * 4 * pi * 0.07221 * pow(0.041, 3) * 0.0695, 1e-15);
  free(m);
}

/* step counts: controller period and dead time rounded to whole plant steps */
static void test_step_counts(void **state) {
  (void)state;
  const char *sets[] = {"controller.ctrl_dt=1.04e-4", "actuator.t_dead=2.6e-5"};
  rc_model *m = rc_fixture_model(RC_THESIS, sets, RC_NSETS(sets));
  assert_int_equal(m->n_ctrl, 10);
  assert_close(m->ctrl_dt, 1e-4, 1e-18);
  assert_int_equal(m->n_dead, 3);
  free(m);
}

/* the dead time's limit is a validation error with file and line (test_params
 * test_step_rounding); the compile step only guards the delay line of a set that
 * skipped validation: 0.1 s of 1e-5 s steps is 10000 > RC_DEAD_MAX */
static void test_dead_time_guard(void **state) {
  (void)state;
  rc_param_set *set = calloc(1, sizeof *set);
  rc_model *m = calloc(1, sizeof *m);
  rc_diag diag = {{0}};
  assert_non_null(set);
  assert_non_null(m);
  assert_int_equal(rc_params_load(RC_THESIS, NULL, 0, set, &diag), RC_OK);
  set->p.t_dead = RC_DEAD_MAX * set->p.dt;
  assert_int_equal(rc_model_build(&set->p, m, &diag), RC_OK);
  assert_int_equal(m->n_dead, RC_DEAD_MAX);
  set->p.t_dead = 0.1;
  assert_int_not_equal(rc_params_validate(set, &diag), RC_OK);
  assert_int_equal(rc_model_build(&set->p, m, &diag), RC_ERR_INTERNAL);
  free(m);
  free(set);
}

/* timers in whole steps: multiples of the step count exactly (0.02 s is 2000
 * steps of 1e-5 s although 0.02/1e-5 is not 2000 in floating point); "at least"
 * times round up, the "longer than" t_block rounds down */
static void test_timer_steps(void **state) {
  (void)state;
  rc_model *m = rc_fixture_model(RC_DOWNSHIFT, NULL, 0);
  assert_int_equal(m->n_max, 100000);    /* t_max = 1 s */
  assert_int_equal(m->n_block, 10000);   /* t_block = 0.1 s */
  assert_int_equal(m->n_trig, 200);      /* t_trig = 2 ms */
  assert_int_equal(m->n_ramp, 2000);     /* t_ramp = 20 ms */
  assert_int_equal(m->n_request, 0);     /* t_cmd = 0 */
  free(m);
  const char *sets[] = {"solver.t_max=2.5e-5", "outcome.t_block=2.5e-5",
                        "controller.override.t_trig=2.4e-5", "scenario.t_cmd=0.223",
                        "controller.t_wait_max=0.002"};
  m = rc_fixture_model(RC_DOWNSHIFT, sets, RC_NSETS(sets));
  assert_int_equal(m->n_max, 3);
  assert_int_equal(m->n_block, 2);
  assert_int_equal(m->n_trig, 3);
  assert_int_equal(m->n_request, 22300);
  assert_int_equal(m->n_wait_end, 22500);
  free(m);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_si_copies),
      cmocka_unit_test(test_angles),
      cmocka_unit_test(test_equivalent_inertia),
      cmocka_unit_test(test_clutch_drag_coefficient),
      cmocka_unit_test(test_hydrodynamic_constant),
      cmocka_unit_test(test_step_counts),
      cmocka_unit_test(test_dead_time_guard),
      cmocka_unit_test(test_timer_steps),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

/* test_model.c - the engine side of the model: alignment wrap and signals (the
 * derived constants are tested with the compile step, tests/params/test_compile.c). */
#include "core/rc_model.h"
#include "util/rc_fixture.h"

static const double pi = 3.14159265358979323846;

/* z is periodic with the pitch and wrapped into [-pitch/2, pitch/2) */
static void test_z_wrap(void **state) {
  (void)state;
  rc_model *m = rc_fixture_model(RC_THESIS, NULL, 0);
  assert_close(rc_wrap_z(m, 2e-3), 2e-3, 1e-18);
  assert_close(rc_wrap_z(m, 7e-3), -3e-3, 1e-15);
  assert_close(rc_wrap_z(m, -6e-3), 4e-3, 1e-15);
  assert_close(rc_wrap_z(m, 5e-3), -5e-3, 1e-15);
  assert_close(rc_wrap_z(m, -5e-3), -5e-3, 1e-15);
  assert_close(m->z, 2e-3, 1e-18); /* scenario.z = 2 mm */
  free(m);
}

/* piecewise-linear driving signals, held outside their table */
static void test_signal(void **state) {
  (void)state;
  const char *sets[] = {"scenario.w_cc={t: [0.1, 0.3], v: [100, 200]}"};
  rc_model *m = rc_fixture_model(RC_THESIS, sets, 1);
  assert_int_equal(m->w_cc.n, 2);
  assert_close(rc_pwl_value(&m->w_cc, 0.0), 100.0, 0.0);
  assert_close(rc_pwl_value(&m->w_cc, 0.2), 150.0, 1e-12);
  assert_close(rc_pwl_value(&m->w_cc, 0.5), 200.0, 0.0);
  assert_close(rc_pwl_slope(&m->w_cc, 0.2), 500.0, 1e-9);
  assert_close(rc_pwl_slope(&m->w_cc, 0.05), 0.0, 0.0);
  free(m);
  m = rc_fixture_model(RC_THESIS, NULL, 0);
  assert_close(rc_pwl_value(&m->w_cc, 0.7), 2000 * 2 * pi / 60, 1e-12);
  free(m);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_z_wrap),
      cmocka_unit_test(test_signal),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

/* test_layering.c - core is the ground floor: this executable links every object
 * of rc_core (whole archive) and nothing else of railcal, so a call from core
 * into params or above fails the link. It also runs a model written by hand,
 * without a parameter set. */
#include <string.h>

#include "core/rc_enums.h"
#include "core/rc_model.h"
#include "core/rc_status.h"
#include "util/rc_test.h"

static void test_core_alone(void **state) {
  (void)state;
  assert_string_equal(rc_status_name(RC_OK), "ok");
  assert_int_equal(rc_status_exit_code(RC_ERR_KEY), 2);
  assert_int_equal(rc_enum_lookup(rc_phase_names, "P4"), RC_PHASE_P4);
  assert_int_equal(rc_gear_shaft(RC_GEAR_3), RC_SHAFT_ODD);
  rc_model m;
  memset(&m, 0, sizeof m);
  m.pitch = 0.01; /* [m] */
  assert_close(rc_wrap_z(&m, 7e-3), -3e-3, 1e-15);
  rc_pwl s = {.n = 2, .t = {0.0, 1.0}, .v = {10.0, 20.0}};
  assert_close(rc_pwl_value(&s, 0.25), 12.5, 1e-15);
}

int main(void) {
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_core_alone)};
  return cmocka_run_group_tests(tests, NULL, NULL);
}

/* test_enums.c - names generated from the enum lists, status codes. */
#include <string.h>

#include "core/rc_enums.h"
#include "core/rc_status.h"
#include "util/rc_test.h"

static void test_names_round_trip(void **state) {
  (void)state;
  for (int i = 0; i < RC_OUTCOME_COUNT_; i++)
    assert_int_equal(rc_enum_lookup(rc_outcome_names, rc_outcome_name(i)), i);
  assert_string_equal(rc_phase_name(RC_PHASE_FLY), "FLY");
  assert_string_equal(rc_ctrl_state_name(RC_CTRL_OVERRIDE), "OVERRIDE");
  assert_string_equal(rc_outcome_name(RC_OUTCOME_SYNC_FAIL), "SYNC_FAIL");
  /* the sampled set that is not run (SPEC 8), after the run outcomes: their codes
   * stay as they were */
  assert_string_equal(rc_outcome_name(RC_OUTCOME_INVALID), "INVALID");
  assert_int_equal(RC_OUTCOME_NEUTRAL, 8);
  assert_int_equal(RC_OUTCOME_INVALID, RC_OUTCOME_COUNT_ - 1);
  assert_int_equal(rc_enum_lookup(rc_drag_model_names, "none"), RC_DRAG_NONE);
  assert_int_equal(rc_enum_lookup(rc_drag_model_names, "off"), -1);
  assert_int_equal(rc_enum_lookup(rc_gear_names, "R"), RC_GEAR_R);
  assert_string_equal(rc_phase_name((rc_phase)99), "?");
}

/* odd gears on K1, even gears and reverse on K2 */
static void test_gear_shafts(void **state) {
  (void)state;
  assert_int_equal(rc_gear_shaft(RC_GEAR_1), RC_SHAFT_ODD);
  assert_int_equal(rc_gear_shaft(RC_GEAR_7), RC_SHAFT_ODD);
  assert_int_equal(rc_gear_shaft(RC_GEAR_2), RC_SHAFT_EVEN);
  assert_int_equal(rc_gear_shaft(RC_GEAR_R), RC_SHAFT_EVEN);
}

static void test_status(void **state) {
  (void)state;
  assert_string_equal(rc_status_name(RC_OK), "ok");
  assert_string_equal(rc_status_name(RC_ERR_UNIT), "unknown or incompatible unit");
  assert_int_equal(rc_status_exit_code(RC_OK), 0);
  assert_int_equal(rc_status_exit_code(RC_ERR_RANGE), 2);
  assert_int_equal(rc_status_exit_code(RC_ERR_KEY), 2);
  assert_int_equal(rc_status_exit_code(RC_ERR_NOMEM), 1);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_names_round_trip),
      cmocka_unit_test(test_gear_shafts),
      cmocka_unit_test(test_status),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

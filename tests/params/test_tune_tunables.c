/* test_tune_tunables.c - the tunables of the tune: section
 * (params/rc_tune_tunables.c): dotted and nested, bounds and starts. */
#include <math.h>
#include <string.h>

#include "rc_tune_fixture.h"

/* every SPEC 5 tunable is taken, nothing else of controller */
static void test_tunable_list(void **state) {
  (void)state;
  int n = 0;
  for (int i = 0; i < RC_PARAM_COUNT; i++) {
    bool t = rc_tune_is_tunable((rc_param_id)i);
    n += t;
    if (t) {
      assert_int_equal(rc_param_infos[i].type, RC_PT_REAL);
      assert_int_equal(strncmp(rc_param_infos[i].path, "controller.", 11), 0);
    }
  }
  assert_int_equal(n, 19);
  assert_true(rc_tune_is_tunable(RC_P_single_Ki));
  assert_true(rc_tune_is_tunable(RC_P_v_trig));
  assert_false(rc_tune_is_tunable(RC_P_dx_ref));
  assert_false(rc_tune_is_tunable(RC_P_I_hold));
  assert_false(rc_tune_is_tunable(RC_P_tau_v));
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_tunable_list, setup, teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

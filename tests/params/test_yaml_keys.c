/* test_yaml_keys.c - the keys of a parameter file (params/rc_yaml_keys.c):
 * unknown keys with their suggestions, and the sections of later layers skipped. */
#include <string.h>

#include "params/rc_params.h"
#include "params/rc_units.h"
#include "rc_test_files.h"

static void test_unknown_key(void **state) {
  rc_tmp *t = *state;
  thesis_fails(t, "synchronizer:\n  x_rng: 1\n", RC_ERR_KEY, 3, "synchronizer.x_rng",
               "unknown key; expected a key of synchronizer (did you mean x_ring");
  thesis_fails(t, "synchro:\n  x_ring: 1\n", RC_ERR_KEY, 2, "synchro", "did you mean synchronizer");
  thesis_fails(t, "controller:\n  presync:\n    kp: 1\n", RC_ERR_KEY, 4, "controller.presync.kp",
               "did you mean Kp");
  thesis_fails(t, "synchronizer:\n  r1: 0.1\n", RC_ERR_KEY, 3, "synchronizer.r1",
               "r1 is a key of clutch_drag");
  thesis_fails(t, "solver:\n  qqqqqqqq: 1\n", RC_ERR_KEY, 3, "solver.qqqqqqqq",
               "expected one of dt, t_max, trace_every");
  thesis_fails(t, "gearbox:\n  ratio: {2: 2.2, 9: 1}\n", RC_ERR_KEY, 3, "gearbox.ratio.9",
               "expected one of 1, 2, 3, 4, 5, 6, 7, R");
  thesis_fails(t, "scenario:\n  w_cc: {t: [0, 1], v: [1, 2], x: [1, 2]}\n", RC_ERR_KEY, 3,
               "scenario.w_cc.x", "expected t (times in s) and v");
}

/* spread and tune belong to the batch and tuning layers; sampling is a section */
static void test_later_sections_skipped(void **state) {
  rc_tmp *t = *state;
  rc_status st = rc_tmp_load_thesis(t, "x.yaml",
                                    "spread:\n  scenario.z: uniform(-5, 5)\n"
                                    "sampling: {samples: 10, plan: lhs}\n"
                                    "tune:\n  keys: [controller.presync.Kp]\n",
                                    NULL, 0);
  assert_int_equal(st, RC_OK);
  assert_int_equal(rc_tmp_load_thesis(t, "y.yaml", "sampling: {n: 10}\n", NULL, 0), RC_ERR_KEY);
}

static int setup(void **state) { return rc_tmp_setup(state); }
static int teardown(void **state) { return rc_tmp_teardown(state); }

#define T(f) cmocka_unit_test_setup_teardown(f, setup, teardown)

int main(void) {
  const struct CMUnitTest tests[] = {
      T(test_unknown_key),
      T(test_later_sections_skipped),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

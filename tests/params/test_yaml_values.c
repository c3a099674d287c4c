/* test_yaml_values.c - the value parsers of a load (params/rc_yaml_values.c):
 * duplicate keys, units, malformed values, model switches and booleans, each
 * error with its file:line: key message. */
#include <string.h>

#include "params/rc_params.h"
#include "params/rc_units.h"
#include "rc_test_files.h"

static void test_duplicate_key(void **state) {
  rc_tmp *t = *state;
  thesis_fails(t, "solver:\n  dt: 1e-5\n  dt: 2e-5\n", RC_ERR_KEY, 4, "solver.dt",
               "duplicate key (first given at line 3)");
  thesis_fails(t, "gearbox:\n  ratio: {2: 2.2,\n    2: 2.3}\n", RC_ERR_KEY, 4, "gearbox.ratio.2",
               "duplicate key");
  thesis_fails(t, "solver: {}\nsolver: {}\n", RC_ERR_KEY, 3, "solver", "duplicate key");
}

static void test_bad_unit(void **state) {
  rc_tmp *t = *state;
  thesis_fails(t, "synchronizer:\n  x_ring: 2.5 furlong\n", RC_ERR_UNIT, 3, "synchronizer.x_ring",
               "unknown unit \"furlong\"; expected a length");
  assert_has(t->diag.msg, "m, mm, um");
  thesis_fails(t, "synchronizer:\n  x_ring: 8 bar\n", RC_ERR_UNIT, 3, "synchronizer.x_ring",
               "\"bar\" is a pressure, not a length");
  thesis_fails(t, "synchronizer:\n  mu_sl: 0.08 mm\n", RC_ERR_UNIT, 3, "synchronizer.mu_sl",
               "without unit");
  thesis_fails(t, "actuator:\n  table_p: [0, 1 bar, 2 rpm]\n", RC_ERR_UNIT, 3,
               "actuator.table_p[2]", "an angular speed, not a pressure");
  thesis_fails(t, "scenario:\n  w_cc: {t: [0, 10 rpm], v: [1, 2]}\n", RC_ERR_UNIT, 3,
               "scenario.w_cc.t[1]", "not a time");
}

static void test_malformed_value(void **state) {
  rc_tmp *t = *state;
  thesis_fails(t, "synchronizer:\n  x_ring: abc\n", RC_ERR_VALUE, 3, "synchronizer.x_ring",
               "\"abc\" is not a number");
  thesis_fails(t, "synchronizer:\n  x_ring:\n", RC_ERR_VALUE, 3, "synchronizer.x_ring",
               "missing value");
  thesis_fails(t, "synchronizer:\n  x_ring: [1, 2]\n", RC_ERR_VALUE, 3, "synchronizer.x_ring",
               "not a number");
  thesis_fails(t, "synchronizer:\n  n_struts: 2.5\n", RC_ERR_VALUE, 3, "synchronizer.n_struts",
               "not a whole number");
  thesis_fails(t, "synchronizer:\n  n_struts: 3 mm\n", RC_ERR_VALUE, 3, "synchronizer.n_struts",
               "without unit");
  thesis_fails(t, "synchronizer:\n  fly_desync: maybe\n", RC_ERR_VALUE, 3,
               "synchronizer.fly_desync", "expected true or false");
  thesis_fails(t, "actuator:\n  table_I: 5\n", RC_ERR_VALUE, 3, "actuator.table_I", "not a list");
  thesis_fails(t, "actuator:\n  table_I: [1]\n", RC_ERR_VALUE, 3, "actuator.table_I",
               "expected a list of 2 to 32 numbers");
  thesis_fails(t, "gearbox:\n  ratio: 2\n", RC_ERR_VALUE, 3, "gearbox.ratio", "not a mapping");
  thesis_fails(t, "gearbox:\n  J_red: {odd: 1, left: 2}\n", RC_ERR_KEY, 3, "gearbox.J_red.left",
               "expected one of odd, even");
  thesis_fails(t, "scenario:\n  current_gear: 0\n", RC_ERR_VALUE, 3, "scenario.current_gear",
               "expected 1, 2, 3, 4, 5, 6, 7 or R");
  thesis_fails(t, "scenario:\n  command: go\n", RC_ERR_VALUE, 3, "scenario.command",
               "expected engage or neutral");
  thesis_fails(t, "scenario:\n  w_cc: {t: [0, 1]}\n", RC_ERR_VALUE, 3, "scenario.w_cc",
               "v is missing");
  thesis_fails(t, "scenario:\n  w_cc: {t: [0, 1], v: [1, 2, 3]}\n", RC_ERR_VALUE, 3,
               "scenario.w_cc", "t has 2 points but v has 3");
  thesis_fails(t, "scenario:\n  w_cc: [1, 2]\n", RC_ERR_VALUE, 3, "scenario.w_cc",
               "expected a number or {t: [...], v: [...]}");
  thesis_fails(t, "solver: 5\n", RC_ERR_VALUE, 2, "solver", "not a mapping");
}

/* model: off is a YAML 1.1 boolean: the message says to use none */
static void test_model_off(void **state) {
  rc_tmp *t = *state;
  thesis_fails(t, "clutch_drag:\n  model: off\n", RC_ERR_VALUE, 3, "clutch_drag.model",
               "write none");
  assert_has(t->diag.msg, "expected liu_simplified, full or none");
  thesis_fails(t, "clutch_drag:\n  model: \"off\"\n", RC_ERR_VALUE, 3, "clutch_drag.model",
               "write none");
  assert_int_equal(rc_tmp_load_thesis(t, "ok.yaml", "clutch_drag:\n  model: none\n", NULL, 0),
                   RC_OK);
  assert_int_equal(t->set->p.drag_model, RC_DRAG_NONE);
  /* a list without none gets no such hint */
  thesis_fails(t, "scenario:\n  command: off\n", RC_ERR_VALUE, 3, "scenario.command", "");
  assert_null(strstr(t->diag.msg, "none"));
}

/* booleans in the YAML 1.1 spellings */
static void test_bool_spellings(void **state) {
  rc_tmp *t = *state;
  assert_int_equal(rc_tmp_load_thesis(t, "b.yaml",
                                      "synchronizer:\n  fly_desync: yes\n  enforce_blocking: off\n"
                                      "  ring_turns_gear: False\n",
                                      NULL, 0),
                   RC_OK);
  assert_true(t->set->p.fly_desync);
  assert_false(t->set->p.enforce_blocking);
  assert_false(t->set->p.ring_turns_gear);
}

/* a bare angular speed above 10 000 rpm: the key, file:line, the value in rad/s
 * and rpm and how to write the unit; rpm-sized values with a unit load */
static void test_rpm_sized_bare_speed(void **state) {
  rc_tmp *t = *state;
  thesis_fails(t, "scenario:\n  w_cc: 2000\n", RC_ERR_UNIT, 3, "scenario.w_cc",
               "2000 without a unit is 2000 rad/s = 19098.6 rpm, faster than the 10000 rpm "
               "(1047.2 rad/s) a transmission shaft plausibly turns; write the unit: \"2000 "
               "rpm\" if rpm is meant, or \"2000 rad/s\" to keep rad/s");
  thesis_fails(t, "scenario:\n  w_oc:\n    t: [0, 1]\n    v: [146, 1400]\n", RC_ERR_UNIT, 5,
               "scenario.w_oc.v[1]", "1400 without a unit is 1400 rad/s = 13369 rpm");
  thesis_fails(t, "controller:\n  delta_abort: 1100\n", RC_ERR_UNIT, 3,
               "controller.delta_abort", "\"1100 rpm\" if rpm is meant");
  /* the same value from --set: the assignment and the key */
  rc_status st = rc_params_load(t->thesis, RC_OVERRIDES("scenario.w_cc=2000"), t->set, &t->diag);
  assert_int_equal(st, RC_ERR_UNIT);
  assert_starts(t->diag.msg, "--set scenario.w_cc=2000: scenario.w_cc: 2000 without a unit");
  /* with a unit, or bare below the limit, as written */
  const char *good[] = {"scenario:\n  w_cc: 2000 rpm\n", "scenario:\n  w_cc: 2000 rad/s\n",
                        "scenario:\n  w_cc: 1000\n", "scenario:\n  w_oc: -1047\n"};
  const double want[] = {2000 * 2 * RC_PI / 60, 2000, 1000, -1047};
  for (int i = 0; i < 4; i++) {
    st = rc_tmp_load_thesis(t, "good.yaml", good[i], NULL, 0);
    if (st != RC_OK) print_error("%s\n", t->diag.msg);
    assert_int_equal(st, RC_OK);
    assert_true((i == 3 ? t->set->p.w_oc.v[0] : t->set->p.w_cc.v[0]) == want[i]);
  }
}

/* "0,5": the message says the decimal separator is a point, not "unit" */
static void test_decimal_comma(void **state) {
  rc_tmp *t = *state;
  thesis_fails(t, "synchronizer:\n  mu_v: 0,5\n", RC_ERR_VALUE, 3, "synchronizer.mu_v",
               "\"0,5\" has a decimal comma; expected a point as the decimal separator, like 0.5");
  assert_null(strstr(t->diag.msg, "unit"));
  thesis_fails(t, "solver:\n  dt: 1,0e-5 s\n", RC_ERR_VALUE, 3, "solver.dt", "like 1.0e-5 s");
  thesis_fails(t, "gearbox:\n  J_red:\n    odd: 0,105\n", RC_ERR_VALUE, 4, "gearbox.J_red.odd",
               "like 0.105");
  rc_status st = rc_params_load(t->thesis, RC_OVERRIDES("clutch_drag.mu_cd=0,0315"), t->set,
                                &t->diag);
  assert_int_equal(st, RC_ERR_VALUE);
  assert_starts(t->diag.msg, "--set clutch_drag.mu_cd=0,0315: clutch_drag.mu_cd: \"0,0315\" has a "
                             "decimal comma");
}

static int setup(void **state) { return rc_tmp_setup(state); }
static int teardown(void **state) { return rc_tmp_teardown(state); }

#define T(f) cmocka_unit_test_setup_teardown(f, setup, teardown)

int main(void) {
  const struct CMUnitTest tests[] = {
      T(test_duplicate_key),
      T(test_bad_unit),
      T(test_malformed_value),
      T(test_model_off),
      T(test_bool_spellings),
      T(test_rpm_sized_bare_speed),
      T(test_decimal_comma),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

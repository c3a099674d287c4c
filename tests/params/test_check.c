/* test_check.c - rc_params_check_file (params/rc_check.c): a file is valid only
 * when everything it holds is: parameters, spread:, sampling: and tune:. Each
 * error names file, line and key; rc_params_load alone accepts these files. */
#include <stdlib.h>
#include <string.h>

#include "params/rc_check.h"
#include "rc_test_files.h"

typedef struct fx {
  rc_tmp *t;
  rc_file_check *fc;
} fx;

static int setup(void **state) {
  fx *f = calloc(1, sizeof *f);
  if (!f || rc_tmp_setup((void **)&f->t) != 0 || !(f->fc = calloc(1, sizeof *f->fc))) return -1;
  *state = f;
  return 0;
}

static int teardown(void **state) {
  fx *f = *state;
  rc_tmp_teardown((void **)&f->t);
  free(f->fc);
  free(f);
  return 0;
}

/* "base: thesis" + more as bad.yaml: the parameters load, the check fails with
 * status at bad.yaml:line: key and the needle in the message */
static void check_fails(fx *f, const char *more, rc_status want, int line, const char *key,
                        const char *needle) {
  char text[8192], where[PATH_MAX + 300];
  snprintf(text, sizeof text, "base: %s\n%s", f->t->thesis, more);
  const char *path = rc_tmp_write(f->t, "bad.yaml", text);
  assert_int_equal(rc_params_load(path, NULL, 0, f->t->set, &f->t->diag), RC_OK);
  rc_status st = rc_params_check_file(path, NULL, 0, f->fc, &f->t->diag);
  if (st != want) print_error("status %d (%s), wanted %d\n", st, f->t->diag.msg, want);
  assert_int_equal(st, want);
  assert_starts(f->t->diag.msg, rc_where(f->t, "bad.yaml", line, key, where, sizeof where));
  assert_has(f->t->diag.msg, needle);
}

/* the shipped files pass, and what they hold is filled in */
static void test_shipped_files(void **state) {
  fx *f = *state;
  rc_diag *d = &f->t->diag;
  assert_int_equal(rc_params_check_file(f->t->thesis, NULL, 0, f->fc, d), RC_OK);
  assert_false(f->fc->has_tune);
  assert_int_equal(f->fc->spread.n, 1); /* the z default */
  assert_true(f->fc->model.dt == 1e-5);
  static const char *const files[] = {"downshift_3_2_sweep", "upshift_2_3_sweep",
                                      "downshift_3_2_tune", "upshift_2_3_tune"};
  for (int i = 0; i < 4; i++) {
    char path[PATH_MAX];
    snprintf(path, sizeof path, "%s/params/scenarios/%s.yaml", RC_SOURCE_DIR, files[i]);
    rc_status st = rc_params_check_file(path, NULL, 0, f->fc, d);
    if (st != RC_OK) print_error("%s: %s\n", path, d->msg);
    assert_int_equal(st, RC_OK);
    assert_true(f->fc->spread.n > 1);
    assert_int_equal(f->fc->has_tune, i >= 2);
    if (i >= 2) assert_true(f->fc->tune.n >= 1);
  }
}

/* spread: an unknown distribution, a key that cannot be spread, geometry that
 * crosses at the worst corner of two spreads that pass alone */
static void test_spread(void **state) {
  fx *f = *state;
  check_fails(f, "spread:\n  clutch_drag.mu_cd: weird(1, 2)\n", RC_ERR_VALUE, 3,
              "spread.clutch_drag.mu_cd", "uniform(lo, hi)");
  check_fails(f, "spread:\n  scenario.current_gear: uniform(1, 3)\n", RC_ERR_KEY, 3,
              "spread.scenario.current_gear", "not a numeric key (a gear)");
  check_fails(f,
              "spread:\n  synchronizer.x_gear: uniform(4.0e-3, 4.06e-3)\n"
              "  synchronizer.pitch: uniform(10, 10.3)\n",
              RC_ERR_GEOMETRY, 3, "spread.synchronizer.x_gear",
              "worst corner of the spreads of pitch, x_gear");
  /* a spread.* override is checked as well */
  assert_int_not_equal(rc_params_check_file(f->t->thesis,
                                            RC_OVERRIDES("spread.clutch_drag.mu_cd=uniform(2, 1)"),
                                            f->fc, &f->t->diag),
                       RC_OK);
  assert_starts(f->t->diag.msg,
                "--set spread.clutch_drag.mu_cd=uniform(2, 1): spread.clutch_drag.mu_cd: lo = 2 "
                "Pa s is above hi = 1 Pa s");
}

/* sampling: a sobol plan holds fewer than 2^30 samples, as batch requires */
static void test_sampling(void **state) {
  fx *f = *state;
  check_fails(f, "sampling:\n  plan: sobol\n  samples: 1073741824\n", RC_ERR_RANGE, 4,
              "sampling.samples", "1073741824 samples with plan sobol; expected fewer than 2^30");
  char text[8192];
  snprintf(text, sizeof text, "base: %s\nsampling:\n  plan: sobol\n  samples: 1073741823\n",
           f->t->thesis);
  const char *path = rc_tmp_write(f->t, "good.yaml", text);
  assert_int_equal(rc_params_check_file(path, NULL, 0, f->fc, &f->t->diag), RC_OK);
}

/* tune: what rc_tune_spec_read refuses, and what only _resolve sees (the default
 * start 40 A/m of presync.Kp outside its bounds) */
static void test_tune(void **state) {
  fx *f = *state;
  check_fails(f, "tune:\n  objectiv: mean\n", RC_ERR_KEY, 3, "tune.objectiv", "unknown key");
  check_fails(f, "tune:\n  tunables:\n    controller.presync.Kp: {lower: 100, upper: 200}\n",
              RC_ERR_RANGE, 4, "tune.tunables.controller.presync.Kp",
              "the start, the file's value 40 A/m (the default), is outside [100, 200] A/m");
}

#define T(f) cmocka_unit_test_setup_teardown(f, setup, teardown)

int main(void) {
  const struct CMUnitTest tests[] = {
      T(test_shipped_files),
      T(test_spread),
      T(test_sampling),
      T(test_tune),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

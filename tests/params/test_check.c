/* test_check.c - rc_params_check_file (params/rc_check.c): a file is valid only
 * when everything it holds is: parameters, spread:, sampling: and tune:. Each
 * error names file, line and key; rc_params_load alone accepts these files. */
#include <dirent.h>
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

/* every shipped parameter file passes, the physics checks of model.md 3.2 and
 * 4.5 included (params/scenarios, its rare/ and params/validation) */
static void test_every_shipped_file(void **state) {
  fx *f = *state;
  static const char *const dirs[] = {"params/scenarios", "params/scenarios/rare",
                                     "params/validation"};
  int n = 0;
  for (int k = 0; k < 3; k++) {
    char dir[PATH_MAX];
    snprintf(dir, sizeof dir, "%s/%s", RC_SOURCE_DIR, dirs[k]);
    DIR *dp = opendir(dir);
    assert_non_null(dp);
    for (struct dirent *e; (e = readdir(dp));) {
      size_t len = strlen(e->d_name);
      if (len < 6 || strcmp(e->d_name + len - 5, ".yaml") != 0) continue;
      char path[2 * PATH_MAX];
      snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
      rc_status st = rc_params_check_file(path, NULL, 0, f->fc, &f->t->diag);
      if (st != RC_OK) print_error("%s: %s\n", path, f->t->diag.msg);
      assert_int_equal(st, RC_OK);
      n++;
    }
    closedir(dp);
  }
  assert_true(n >= 20);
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
                "--set spread.clutch_drag.mu_cd=uniform(2, 1): spread.clutch_drag.mu_cd: "
                "uniform(2, 1): lo = 2 Pa s is above hi = 1 Pa s");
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

/* "base: thesis" + more as good.yaml passes the check */
static void check_passes(fx *f, const char *more) {
  char text[8192];
  snprintf(text, sizeof text, "base: %s\n%s", f->t->thesis, more);
  const char *path = rc_tmp_write(f->t, "good.yaml", text);
  rc_status st = rc_params_check_file(path, NULL, 0, f->fc, &f->t->diag);
  if (st != RC_OK) print_error("%s\n", f->t->diag.msg);
  assert_int_equal(st, RC_OK);
}

/* the cone releases only if tan(alpha_c) > mu_solid (model.md 4.5): by hand,
 * atan(0.09) = 5.1428 deg, tan(5.14 deg) = 0.089951, tan(5.15 deg) = 0.090127,
 * tan(8 deg) = 0.140541, tan(0.14 deg) = 0.0024435, 0.14 rad = 8.0214 deg */
static void test_cone_release(void **state) {
  fx *f = *state;
  /* 8 deg written in radians, bare: read as 0.14 deg, the cone self-locks */
  check_fails(f, "synchronizer:\n  alpha_c: 0.14\n", RC_ERR_RANGE, 3, "synchronizer.alpha_c",
              "tan(alpha_c) = 0.002443 is not above mu_solid");
  check_fails(f, "synchronizer:\n  alpha_c: 0.14\n", RC_ERR_RANGE, 3, "synchronizer.alpha_c",
              "expected tan(alpha_c) > mu_solid, alpha_c > 5.143 deg");
  check_fails(f, "synchronizer:\n  alpha_c: 0.14\n", RC_ERR_RANGE, 3, "synchronizer.alpha_c",
              "0.14 rad is 8.021 deg: if you meant rad, write \"0.14 rad\"");
  check_passes(f, "synchronizer:\n  alpha_c: 0.14 rad\n");
  /* the bound, from both sides */
  check_fails(f, "synchronizer:\n  alpha_c: 5.14\n", RC_ERR_RANGE, 3, "synchronizer.alpha_c",
              "the cone self-locks");
  check_passes(f, "synchronizer:\n  alpha_c: 5.15\n");
  /* the friction given, the angle Table 2's: blamed on mu_solid (no radian
   * hint: 8 is no angle below pi/2 in rad) */
  check_fails(f, "synchronizer:\n  mu_solid: 0.15\n", RC_ERR_RANGE, 3, "synchronizer.mu_solid",
              "mu_solid is not below tan(alpha_c) = 0.1405");
  check_passes(f, "synchronizer:\n  mu_solid: 0.14\n");
  /* a --set names itself */
  assert_int_equal(rc_params_check_file(f->t->thesis, RC_OVERRIDES("synchronizer.alpha_c=0.14"),
                                        f->fc, &f->t->diag),
                   RC_ERR_RANGE);
  assert_starts(f->t->diag.msg,
                "--set synchronizer.alpha_c=...: synchronizer.alpha_c: cone angle 0.14 deg");
  /* a spread that reaches a self-locking cone, and two spreads that do only at
   * their worst corner together (6 deg with 0.11: tan 6 deg = 0.1051) */
  check_fails(f, "spread:\n  synchronizer.mu_solid: uniform(0.09, 0.15)\n", RC_ERR_RANGE, 3,
              "spread.synchronizer.mu_solid", "uniform(0.09, 0.15) reaches 0.15: cone friction");
  assert_int_equal(
      rc_params_check_file(f->t->thesis,
                           RC_OVERRIDES("spread.synchronizer.mu_solid=uniform(0.09, 0.15)"),
                           f->fc, &f->t->diag),
      RC_ERR_RANGE);
  assert_starts(f->t->diag.msg,
                "--set spread.synchronizer.mu_solid=uniform(0.09, 0.15): "
                "spread.synchronizer.mu_solid: uniform(0.09, 0.15) reaches 0.15: cone friction");
  check_passes(f, "spread:\n  synchronizer.alpha_c: uniform(6, 8)\n");
  check_passes(f, "spread:\n  synchronizer.mu_solid: uniform(0.09, 0.11)\n");
  check_fails(f,
              "spread:\n  synchronizer.alpha_c: uniform(6, 8)\n"
              "  synchronizer.mu_solid: uniform(0.09, 0.11)\n",
              RC_ERR_RANGE, 3, "spread.synchronizer.alpha_c", "(the spread at ");
  /* a normal is taken at mean - 6 sd: 8 - 6*0.5 = 5 deg < 5.143 */
  check_fails(f, "spread:\n  synchronizer.alpha_c: normal(8, 0.5)\n", RC_ERR_RANGE, 3,
              "spread.synchronizer.alpha_c", "normal(8, 0.5), taken at mean - 6 sd = 5 deg");
  check_passes(f, "spread:\n  synchronizer.alpha_c: normal(8, 0.4)\n");
}

/* the clutch oil gap is a thin film, h_cd < r2 - r1 (model.md 3.2): Table 2's
 * r2 - r1 = 0.106 - 0.0965 = 9.5 mm */
static void test_oil_film(void **state) {
  fx *f = *state;
  /* the 0.41 mm gap written as mm into the metre key */
  check_fails(f, "clutch_drag:\n  h_cd: 0.41\n", RC_ERR_RANGE, 3, "clutch_drag.h_cd",
              "oil gap 0.41 m is not thinner than the plates' friction ring is wide, r2 - r1 = "
              "0.0095 m");
  check_fails(f, "clutch_drag:\n  h_cd: 0.41\n", RC_ERR_RANGE, 3, "clutch_drag.h_cd",
              "if you meant 0.41 mm, write \"0.41 mm\" (0.00041 m)");
  check_passes(f, "clutch_drag:\n  h_cd: 0.41 mm\n");
  check_fails(f, "clutch_drag:\n  h_cd: 9.5 mm\n", RC_ERR_RANGE, 3, "clutch_drag.h_cd",
              "expected h_cd < r2 - r1");
  check_passes(f, "clutch_drag:\n  h_cd: 9.4 mm\n");
  /* the gap is not used without drag */
  check_passes(f, "clutch_drag:\n  model: none\n  h_cd: 0.41\n");
  /* the full model's ring ends at r_e: 0.0975 - 0.0965 = 1 mm */
  check_passes(f, "clutch_drag:\n  h_cd: 2 mm\n  r_e: 0.0975\n");
  check_fails(f, "clutch_drag:\n  model: full\n  h_cd: 2 mm\n  r_e: 0.0975\n", RC_ERR_RANGE,
              4, "clutch_drag.h_cd", "expected h_cd < r_e - r1");
  /* a spread that reaches a gap wider than the ring */
  check_fails(f, "spread:\n  clutch_drag.h_cd: uniform(0.3 mm, 10 mm)\n", RC_ERR_RANGE, 3,
              "spread.clutch_drag.h_cd", "reaches 0.01 m: oil gap");
}

/* the message of rc_params_check_file(thesis, one --set) contains every needle */
static void set_fails(fx *f, const char *set, rc_status want, const char *const *needles) {
  rc_status st = rc_params_check_file(f->t->thesis, RC_OVERRIDES(set), f->fc, &f->t->diag);
  if (st != want) print_error("status %d (%s), wanted %d\n", st, f->t->diag.msg, want);
  assert_int_equal(st, want);
  for (int i = 0; needles[i]; i++) assert_has(f->t->diag.msg, needles[i]);
}

/* review9b F-D: a normal spread whose mean + 6 sd crosses a model limit is refused
 * with the rule named, the probability it really crosses, and what to write
 * instead; each suggestion passes. By hand: tan 8 deg = 0.140541, P(normal(0.09,
 * 0.0085) > 0.140541) = Q(5.946) = 1.37e-9, sd < (0.140541 - 0.09)/6 = 0.00842347;
 * lognormal(0.41 mm, 3) above r2 - r1 = 9.5 mm: Q(ln(23.17)/ln 3) = 0.00211,
 * gsd < 23.17^(1/6) = 1.68846 */
static void test_normal_reach_advice(void **state) {
  fx *f = *state;
  set_fails(f, "spread.synchronizer.mu_solid=normal(0.09, 0.0085)", RC_ERR_RANGE,
            (const char *const[]){
                "--set spread.synchronizer.mu_solid=normal(0.09, 0.0085): "
                "spread.synchronizer.mu_solid: normal(0.09, 0.0085), taken at mean + 6 sd = 0.141",
                "the cone self-locks",
                "the load checks a normal at its reach, mean \xc2\xb1 6 sd",
                "lies above 0.140541 with probability 1.4e-09",
                "write truncnormal(0.09, 0.0085, 0.039, 0.14), a normal with sd < 0.00842347, or "
                "uniform(lo, hi) with hi <= 0.14",
                NULL});
  check_passes(f, "spread:\n  synchronizer.mu_solid: truncnormal(0.09, 0.0085, 0.039, 0.14)\n");
  check_passes(f, "spread:\n  synchronizer.mu_solid: normal(0.09, 0.0084)\n");
  check_passes(f, "spread:\n  synchronizer.mu_solid: uniform(0.06, 0.14)\n");
  /* the angle side: P(normal(8, 0.5) < 5.143 deg) = Q(5.714) = 5.5e-9 */
  check_fails(f, "spread:\n  synchronizer.alpha_c: normal(8, 0.5)\n", RC_ERR_RANGE, 3,
              "spread.synchronizer.alpha_c", "lies below 5.14276 with probability 5.5e-09");
  check_fails(f, "spread:\n  synchronizer.alpha_c: normal(8, 0.5)\n", RC_ERR_RANGE, 3,
              "spread.synchronizer.alpha_c", "write truncnormal(8, 0.5, 5.2, 11)");
  check_passes(f, "spread:\n  synchronizer.alpha_c: truncnormal(8, 0.5, 5.2, 11)\n");
  /* a lognormal: its rule, no truncnormal of the same shape, and no mm hint for
   * a value the user did not write */
  check_fails(f, "spread:\n  clutch_drag.h_cd: lognormal(0.41 mm, 3)\n", RC_ERR_RANGE, 3,
              "spread.clutch_drag.h_cd",
              "at its reach, median/gsd^6 .. median*gsd^6 (one sample in 1e9 lies beyond it): "
              "lognormal(0.41 mm, 3) lies above 0.0095 with probability 0.0021. To stay below "
              "0.0095 write a lognormal with gsd < 1.68846");
  assert_null(strstr(f->t->diag.msg, "if you meant"));
  check_passes(f, "spread:\n  clutch_drag.h_cd: lognormal(0.41 mm, 1.68)\n");
  /* a bounded spread reaches its bound: no 6-sd rule to name */
  check_fails(f, "spread:\n  synchronizer.mu_solid: truncnormal(0.09, 0.01, 0.05, 0.15)\n",
              RC_ERR_RANGE, 3, "spread.synchronizer.mu_solid",
              "truncnormal(0.09, 0.01, 0.05, 0.15) reaches 0.15: cone friction");
  assert_null(strstr(f->t->diag.msg, "6 sd"));
}

/* the cone's oil film is the gap the ring closes over P1: h0 - h_min <= x_ring
 * sin(alpha_c) = 2.5 mm * sin 8 deg = 0.347933 mm (model.md 3.2); Table 2's
 * film, 10 um at neutral, written in mm as a bare number is 10 mm */
static void test_cone_gap(void **state) {
  fx *f = *state;
  check_fails(f, "synchronizer:\n  h0: 0.01\n", RC_ERR_GEOMETRY, 3, "synchronizer.h0",
              "more than the ring's approach over P1 closes, x_ring sin(alpha_c) = 0.000347933 m");
  check_fails(f, "synchronizer:\n  h0: 0.01\n", RC_ERR_GEOMETRY, 3, "synchronizer.h0",
              "expected h0 - h_min <= x_ring sin(alpha_c)");
  check_fails(f, "synchronizer:\n  h0: 0.01\n", RC_ERR_GEOMETRY, 3, "synchronizer.h0",
              "if you meant 0.01 mm, write \"0.01 mm\" (1e-05 m)");
  check_passes(f, "synchronizer:\n  h0: 0.01 mm\n");
  /* the bound from both sides: 0.349 mm - 1 um > 0.3479 mm, 0.348 mm - 1 um below */
  check_fails(f, "synchronizer:\n  h0: 0.35 mm\n", RC_ERR_GEOMETRY, 3, "synchronizer.h0",
              "h0 - h_min = 0.000349 m");
  check_passes(f, "synchronizer:\n  h0: 0.348 mm\n");
  /* a steeper cone closes more: sin 10 deg * 2.5 mm = 0.434 mm */
  check_passes(f, "synchronizer:\n  h0: 0.35 mm\n  alpha_c: 10\n");
  /* a spread that reaches it, named with its rule (h0 normal(0.3 mm, 0.01 mm):
   * 0.36 mm; the limit 0.348933 mm is 4.893 sd above the mean, P = 4.96e-7) */
  check_fails(f, "spread:\n  synchronizer.h0: normal(0.3 mm, 0.01 mm)\n", RC_ERR_GEOMETRY, 3,
              "spread.synchronizer.h0", "taken at mean + 6 sd = 0.00036 m: cone oil film");
  assert_has(f->t->diag.msg, "with probability 5e-07");
}

/* the grooves must leave the film its torque: K_CC = 1 + (1 - n)*a/b_i > 0 with
 * b_i = b - n*a/2, i.e. a < b/(1.5 n - 1) = 69.5 mm/3.5 = 19.857 mm for 3
 * grooves; Table 2's 0.15 mm groove written bare in mm as 0.03 (30 um) is 30 mm */
static void test_grooves_film(void **state) {
  fx *f = *state;
  check_fails(f, "synchronizer:\n  a: 0.03\n", RC_ERR_GEOMETRY, 3, "synchronizer.a",
              "K_CC = 1 + (1 - n_grooves)*a/b_i = -1.44898 is not positive");
  check_fails(f, "synchronizer:\n  a: 0.03\n", RC_ERR_GEOMETRY, 3, "synchronizer.a",
              "expected K_CC > 0, a < b/(1.5 n_grooves - 1) = 0.0198571 m");
  check_fails(f, "synchronizer:\n  a: 0.03\n", RC_ERR_GEOMETRY, 3, "synchronizer.a",
              "if you meant 0.03 mm, write \"0.03 mm\"");
  check_fails(f, "synchronizer:\n  a: 0.0199\n", RC_ERR_GEOMETRY, 3, "synchronizer.a",
              "is not positive");
  check_passes(f, "synchronizer:\n  a: 0.0198\n");
  /* one or no groove takes nothing from the film */
  check_passes(f, "synchronizer:\n  a: 0.03\n  n_grooves: 1\n");
}

/* the actuator must push the sleeve past the detent to the ring: with the
 * thesis' detent, 3 struts x 80 N/m x (5 mm + 2.5 mm) x (0.08 + tan 45)/(1 +
 * 0.08 tan 45) = 1.8 N, on A_piston 7 cm^2 p_max > 2571.43 Pa; 8 bar written
 * bare (8 Pa, 0.0056 N) is refused with the bar hint, 0.5 bar (a weak actuator,
 * SYNC_FAIL) is a valid set */
static void test_actuator_force(void **state) {
  fx *f = *state;
  check_fails(f, "actuator:\n  p_max: 8\n", RC_ERR_RANGE, 3, "actuator.p_max",
              "gives at most 0.0056 N of shift force");
  check_fails(f, "actuator:\n  p_max: 8\n", RC_ERR_RANGE, 3, "actuator.p_max",
              "self-locking resistance, 1.8 N (");
  check_fails(f, "actuator:\n  p_max: 8\n", RC_ERR_RANGE, 3, "actuator.p_max",
              "8 Pa is 8e-05 bar: if you meant bar, write \"8 bar\"");
  check_passes(f, "actuator:\n  p_max: 8 bar\n");
  check_passes(f, "actuator:\n  p_max: 0.5 bar\n");
  /* the bound, from both sides */
  check_fails(f, "actuator:\n  p_max: 2571\n", RC_ERR_RANGE, 3, "actuator.p_max",
              "p_max > 2571.43 Pa");
  check_passes(f, "actuator:\n  p_max: 2572\n");
  /* the fork's self-locking resistance adds to the load: 1.8 + 100 N */
  check_fails(f, "actuator:\n  p_max: 1e5\nsynchronizer:\n  F_slr: 100\n", RC_ERR_RANGE, 3,
              "actuator.p_max", "self-locking resistance, 101.8 N (");
  /* no bar hint where 1e5 times the value would not move the sleeve either */
  check_fails(f, "actuator:\n  A_piston: 1.0e-9\n  p_max: 8\n", RC_ERR_RANGE, 4,
              "actuator.p_max", "the sleeve cannot reach the ring");
  assert_null(strstr(f->t->diag.msg, "if you meant bar"));
}

/* the position sensor against the stroke x_in = 8 mm: Table 2's 20 um of noise
 * written bare as 0.05 (50 mm, 6x the stroke) and a 10 mm resolution are
 * refused with the mm hint; just below the stroke passes; a spread of x_in is
 * taken at its shortest (7.9 mm against 7.95 mm of noise) */
static void test_sensor(void **state) {
  fx *f = *state;
  check_fails(f, "controller:\n  sigma_x: 0.05\n", RC_ERR_RANGE, 3, "controller.sigma_x",
              "position sensor noise sd 0.05 m is not below the whole stroke x_in = 0.008 m");
  check_fails(f, "controller:\n  sigma_x: 0.05\n", RC_ERR_RANGE, 3, "controller.sigma_x",
              "if you meant 0.05 mm, write \"0.05 mm\" (5e-05 m)");
  check_fails(f, "controller:\n  q_x: 0.01\n", RC_ERR_RANGE, 3, "controller.q_x",
              "position sensor resolution 0.01 m is not below the whole stroke");
  check_fails(f, "controller:\n  q_x: 8 mm\n", RC_ERR_RANGE, 3, "controller.q_x",
              "expected q_x < x_in");
  check_passes(f, "controller:\n  q_x: 7.99 mm\n  sigma_x: 7.99 mm\n");
  check_passes(f, "controller:\n  sigma_x: 0.05 mm\n");
  check_fails(f, "controller:\n  sigma_x: 7.95 mm\nspread:\n  synchronizer.x_in: uniform(7.9 mm, 8 mm)\n",
              RC_ERR_RANGE, 3, "controller.sigma_x", "x_in = 0.0079 m (the spread at ");
  assert_null(strstr(f->t->diag.msg, "if you meant")); /* 7.95 mm: no bare mm */
  /* a spread of the noise at its reach, the unit written: no mm hint */
  check_fails(f, "spread:\n  controller.sigma_x: uniform(0 mm, 9 mm)\n", RC_ERR_RANGE, 3,
              "spread.controller.sigma_x", "reaches 0.009 m: position sensor noise sd");
  assert_null(strstr(f->t->diag.msg, "if you meant"));
}

static void warns(fx *f, const char *more, int n, int k, int line, const char *key,
                  const char *needle);

/* the set point offsets against the stroke x_in = 8 mm: dx1 = 0.05 (0.05 mm
 * meant, read as 50 mm) warns with the hint; |dx| = 8 mm either way warns,
 * 7.9 mm does not; a spread is taken at both ends */
static void test_set_points(void **state) {
  fx *f = *state;
  /* a warning, not a refusal (review11b C3: tunables within the SPEC's +-0.1 m) */
  warns(f, "controller:\n  presync:\n    dx1: 0.05\n", 1, 0, 4, "controller.presync.dx1",
        "set point offset 50 mm is not shorter than the whole stroke x_in = 8 mm");
  warns(f, "controller:\n  presync:\n    dx1: 0.05\n", 1, 0, 4, "controller.presync.dx1",
        "if you meant 0.05 mm, write \"0.05 mm\"");
  warns(f, "controller:\n  unblock:\n    dx3: 8 mm\n", 1, 0, 4, "controller.unblock.dx3",
        "at or beyond an end of the sleeve's travel");
  warns(f, "controller:\n  index:\n    dx4: -8 mm\n", 1, 0, 4, "controller.index.dx4",
        "set point offset -8 mm");
  warns(f, "controller:\n  single_pi:\n    dx_ref: 0.1\n", 1, 0, 4, "controller.single_pi.dx_ref",
        "only saturates");
  warns(f, "controller:\n  presync:\n    dx1: 7.9 mm\n  index:\n    dx4: -7.9 mm\n", 0, 0, 0, NULL,
        NULL);
  warns(f, "spread:\n  controller.presync.dx1: uniform(-9 mm, 1 mm)\n", 1, 0, 3,
        "spread.controller.presync.dx1", "set point offset -9 mm (the spread's reach)");
  warns(f, "spread:\n  controller.presync.dx1: uniform(-7 mm, 7 mm)\n", 0, 0, 0, NULL, NULL);
}

/* the OVERRIDE trigger against the fastest sleeve: 560 N (8 bar, the table's
 * top, on 7 cm^2) over x_in = 8 mm on M = 0.3 + 0.2 kg from rest gives v_max =
 * sqrt(2 x 560 x 0.008 / 0.5) = sqrt(17.92) = 4.2332 m/s; 5 mm/s written bare
 * is refused with the mm/s hint; p_max above the table's top adds nothing */
static void test_override_trigger(void **state) {
  fx *f = *state;
  check_fails(f, "controller:\n  override:\n    v_trig: 5\n", RC_ERR_RANGE, 4,
              "controller.override.v_trig", "v_max = sqrt(2 F_max x_in / M) = 4.2332 m/s");
  check_fails(f, "controller:\n  override:\n    v_trig: 5\n", RC_ERR_RANGE, 4,
              "controller.override.v_trig", "if you meant 5 mm/s, write \"5 mm/s\" (0.005 m/s)");
  check_fails(f, "controller:\n  override:\n    v_trig: -4.24\n", RC_ERR_RANGE, 4,
              "controller.override.v_trig", "the trigger would never fire");
  check_passes(f, "controller:\n  override:\n    v_trig: 4.23\n");
  check_passes(f, "controller:\n  override:\n    v_trig: -4.23\n");
  /* 10 bar of line pressure: the valve's 8 bar top still gives 560 N */
  check_fails(f, "actuator:\n  p_max: 10 bar\ncontroller:\n  override:\n    v_trig: 4.3\n",
              RC_ERR_RANGE, 6, "controller.override.v_trig", "= 560 N pushing");
  /* a lighter fork: M = 0.2 + 0.2 kg gives sqrt(22.4) = 4.7329 m/s */
  check_passes(f, "synchronizer:\n  m_fork: 0.2\ncontroller:\n  override:\n    v_trig: 4.7\n");
  /* a spread at its reach; a spread of the mass counts at its lightest (v_max
   * is the fastest any sample can move), so a heavier fork refuses nothing */
  check_fails(f, "spread:\n  controller.override.v_trig: uniform(1 mm/s, 4.3)\n", RC_ERR_RANGE,
              3, "spread.controller.override.v_trig", "reaches 4.3 m/s");
  check_passes(f, "controller:\n  override:\n    v_trig: 4.2\nspread:\n  synchronizer.m_fork: "
               "uniform(0.3, 1)\n");
}

/* "base: thesis" + more as warn.yaml passes the check with n warnings; the
 * k-th names warn.yaml:line: key (line 0: the --set-free spread's line too)
 * and holds the needle */
static void warns(fx *f, const char *more, int n, int k, int line, const char *key,
                  const char *needle) {
  char text[8192], where[PATH_MAX + 300];
  snprintf(text, sizeof text, "base: %s\n%s", f->t->thesis, more);
  const char *path = rc_tmp_write(f->t, "warn.yaml", text);
  rc_params_warn_to(NULL);
  rc_status st = rc_params_check_file(path, NULL, 0, f->fc, &f->t->diag);
  if (st != RC_OK) print_error("%s\n", f->t->diag.msg);
  assert_int_equal(st, RC_OK);
  rc_param_warnings w;
  rc_params_warnings(&f->fc->set, &f->fc->spread, &w);
  if (w.n != n) print_error("%d warnings, wanted %d: %s\n", w.n, n, w.n ? w.w[0].text : "");
  assert_int_equal(w.n, n);
  if (n == 0) return;
  assert_starts(w.w[k].text, rc_where(f->t, "warn.yaml", line, key, where, sizeof where));
  assert_string_equal(w.w[k].key, key);
  assert_has(w.w[k].text, needle);
}

/* p_max above the valve table's top, 8 bar (thesis.yaml's table_p), changes
 * nothing: a warning, not a refusal (model.md 7: the table's pressure, capped
 * at p_max); the force stays 8 bar x 7 cm^2 = 560 N. A table scaled to 10 bar
 * takes p_max = 10 bar; above it, 12 bar, the force stays 10 bar x 7 cm^2 =
 * 700 N. A spread: its share above 8 bar, by hand: uniform(7.5, 9.5) (9.5 -
 * 8)/2 = 75 %; normal(7, 0.5) Q(2) = 2.28 %; truncnormal(8, 1, 6, 9) (Phi(1) -
 * Phi(0))/(Phi(1) - Phi(-2)) = 0.341345/0.818595 = 41.7 %; lognormal(7, 1.1)
 * Q(ln(8/7)/ln 1.1 = 1.40102) = 8.06 % */
static void test_warn_line_pressure(void **state) {
  fx *f = *state;
  warns(f, "actuator:\n  p_max: 10 bar\n", 1, 0, 3, "actuator.p_max",
        "10 bar is above the valve table's largest pressure, 8 bar (max of actuator.table_p, ");
  warns(f, "actuator:\n  p_max: 10 bar\n", 1, 0, 3, "actuator.p_max",
        "the force stays at 560 N (8 bar on A_piston 7 cm^2); to raise it scale "
        "actuator.table_p");
  warns(f, "actuator:\n  p_max: 8 bar\n", 0, 0, 0, NULL, NULL);
  warns(f, "actuator:\n  p_max: 7 bar\n", 0, 0, 0, NULL, NULL);
  const char *table = "actuator:\n  table_p: [0, 0, 0.9375e5, 3.4375e5, 5.9375e5, 8.4375e5, 10e5]\n";
  char more[512];
  snprintf(more, sizeof more, "%s  p_max: 10 bar\n", table);
  warns(f, more, 0, 0, 0, NULL, NULL);
  snprintf(more, sizeof more, "%s  p_max: 12 bar\n", table);
  warns(f, more, 1, 0, 4, "actuator.p_max", "largest pressure, 10 bar");
  warns(f, more, 1, 0, 4, "actuator.p_max", "the force stays at 700 N");
  static const struct {
    const char *dist, *share;
  } spreads[] = {{"uniform(7.5 bar, 9.5 bar)", ": 75 % of its samples lie above"},
                 {"normal(7 bar, 0.5 bar)", ": 2.28 % of its samples"},
                 {"truncnormal(8 bar, 1 bar, 6 bar, 9 bar)", ": 41.7 % of its samples"},
                 {"lognormal(7 bar, 1.1)", ": 8.06 % of its samples"}};
  for (size_t k = 0; k < sizeof spreads / sizeof spreads[0]; k++) {
    snprintf(more, sizeof more, "spread:\n  actuator.p_max: %s\n", spreads[k].dist);
    warns(f, more, 1, 0, 3, "spread.actuator.p_max", spreads[k].share);
    warns(f, more, 1, 0, 3, "spread.actuator.p_max",
          "the valve table's largest pressure, 8 bar (max of actuator.table_p, ");
  }
  warns(f, "spread:\n  actuator.p_max: uniform(6 bar, 8 bar)\n", 0, 0, 0, NULL, NULL);
}

/* a negative speed (model.md 1: positive in the running direction) is a
 * warning naming the key, the ranges stay [-1e5, 1e5] rad/s: -2000 rpm =
 * -209.44 rad/s against w_oc 1400 rpm = 146.608 rad/s is also of the opposite
 * sign at t = 0; both negative: two warnings, no opposite sign; a trace from
 * 100 to -50 rad/s (-477.465 rpm) crosses 0; a spread uniform(-100, 300) is
 * negative in 100/400 = 25 % of its samples */
static void test_warn_speed_signs(void **state) {
  fx *f = *state;
  warns(f, "", 0, 0, 0, NULL, NULL);
  warns(f, "scenario:\n  w_cc: -2000 rpm\n", 1, 0, 3, "scenario.w_cc",
        "-209.44 rad/s (-2000 rpm) is negative; at t = 0 it is of the opposite sign of "
        "scenario.w_oc = 146.608 rad/s (1400 rpm): the model's speeds are positive in the "
        "running direction (model.md 1): a negative one mirrors the shift");
  warns(f, "scenario:\n  w_oc: -1400 rpm\n", 1, 0, 3, "scenario.w_oc",
        "of the opposite sign of scenario.w_cc = 209.44 rad/s");
  warns(f, "scenario:\n  w_cc: -2000 rpm\n  w_oc: -1400 rpm\n", 2, 1, 4, "scenario.w_oc",
        "-146.608 rad/s (-1400 rpm) is negative: the model's");
  warns(f, "scenario:\n  w_oc: {t: [0, 0.1], v: [100, -50]}\n", 1, 0, 3, "scenario.w_oc",
        "the trace crosses 0: it is negative at t = 0.1 s (-50 rad/s, -477.465 rpm): ");
  warns(f, "spread:\n  scenario.w_cc: uniform(-100, 300)\n", 1, 0, 3, "spread.scenario.w_cc",
        "uniform(-100, 300): 25 % of its samples are negative: ");
}

/* rc_file_load_run writes the warnings, one line each, where it is told, and
 * the JSON list holds the same text */
/* the reference section of the checks and warnings (the end of `params keys`,
 * docs/parameters.md): each rule named with its keys */
static void test_write_reference(void **state) {
  (void)state;
  char *text = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&text, &len);
  assert_non_null(f);
  rc_check_write_reference(f);
  assert_int_equal(fclose(f), 0);
  assert_non_null(strstr(text, "\n## Checks across keys, and warnings\n"));
  assert_non_null(strstr(text, "`controller.sigma_x`, `controller.q_x` < `synchronizer.x_in`"));
  assert_non_null(strstr(text, "|`controller.override.v_trig`| < v_max"));
  assert_non_null(strstr(text, "- `actuator.p_max` above the valve table's largest pressure"));
  assert_non_null(strstr(text, "|`controller.single_pi.dx_ref`| not shorter than"));
  free(text);
}

static void test_warn_output(void **state) {
  fx *f = *state;
  char text[8192];
  snprintf(text, sizeof text, "base: %s\nactuator:\n  p_max: 10 bar\nscenario:\n  w_cc: -2000 rpm\n",
           f->t->thesis);
  const char *path = rc_tmp_write(f->t, "warn.yaml", text);
  char *buf = NULL;
  size_t len = 0;
  FILE *out = open_memstream(&buf, &len);
  assert_non_null(out);
  rc_params_warn_to(out);
  assert_int_equal(rc_file_load_run(path, NULL, 0, &f->fc->set, &f->fc->spread, &f->t->diag),
                   RC_OK);
  rc_params_warn_to(NULL);
  fclose(out);
  char where[PATH_MAX + 300], want[PATH_MAX + 400];
  snprintf(want, sizeof want, "railcal: warning: %s10 bar is above",
           rc_where(f->t, "warn.yaml", 3, "actuator.p_max", where, sizeof where));
  assert_starts(buf, want);
  snprintf(want, sizeof want, "\nrailcal: warning: %s-209.44 rad/s",
           rc_where(f->t, "warn.yaml", 5, "scenario.w_cc", where, sizeof where));
  assert_has(buf, want);
  free(buf);
  /* JSON: an object per warning */
  rc_param_warnings w;
  rc_params_warnings(&f->fc->set, &f->fc->spread, &w);
  snprintf(w.w[0].text, sizeof w.w[0].text, "a \"quoted\" \\ line");
  buf = NULL;
  out = open_memstream(&buf, &len);
  rc_params_warnings_json(out, &w);
  fclose(out);
  assert_starts(buf, "{\"kind\": \"parameter\", \"key\": \"actuator.p_max\", \"message\": "
                     "\"a \\\"quoted\\\" \\\\ line\"}, {\"kind\": \"parameter\", \"key\": "
                     "\"scenario.w_cc\", \"message\": \"");
  free(buf);
}

#define T(f) cmocka_unit_test_setup_teardown(f, setup, teardown)

int main(void) {
  const struct CMUnitTest tests[] = {
      T(test_shipped_files),
      T(test_sensor),
      T(test_set_points),
      T(test_override_trigger),
      T(test_warn_line_pressure),
      T(test_warn_speed_signs),
      T(test_warn_output),
      T(test_write_reference),
      T(test_every_shipped_file),
      T(test_spread),
      T(test_sampling),
      T(test_tune),
      T(test_cone_release),
      T(test_oil_film),
      T(test_normal_reach_advice),
      T(test_cone_gap),
      T(test_grooves_film),
      T(test_actuator_force),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

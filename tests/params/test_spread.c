/* test_spread.c - the spread: section (params/rc_spread.c): each distribution
 * parsed with and without units, ±r% against the effective nominal, the z
 * default, `none`, the base chain and overrides, every error class with its
 * file:line: key message, the SPEC 3.4 geometry corner and single-key
 * validation, quantiles and apply, and the shipped sweep files. All expected
 * numbers are worked out by hand in the comments. */
#include <math.h>
#include <string.h>

#include "params/rc_params.h"
#include "params/rc_spread.h"
#include "params/rc_units.h"
#include "rc_test_files.h"

/* one tolerance for numbers that are computed, not copied */
#define TOL 1e-12

/* the fixture: temp files, a parameter set and a spread set */
typedef struct fx {
  rc_tmp *t;
  rc_spread_set sp;
} fx;

static int setup(void **state) {
  fx *f = calloc(1, sizeof *f);
  void *t = NULL;
  if (!f || rc_tmp_setup(&t) != 0) {
    free(f);
    return -1;
  }
  f->t = t;
  *state = f;
  return 0;
}

static int teardown(void **state) {
  fx *f = *state;
  void *t = f->t;
  rc_tmp_teardown(&t);
  free(f);
  return 0;
}

/* write name, load it as parameters (which must succeed) and as spreads */
static rc_status load(fx *f, const char *name, const char *text, const char *const *ov, int n) {
  const char *path = rc_tmp_write(f->t, name, text);
  rc_status st = rc_params_load(path, ov, n, f->t->set, &f->t->diag);
  if (st != RC_OK) print_error("params: %s\n", f->t->diag.msg);
  assert_int_equal(st, RC_OK);
  return rc_spread_load(path, ov, n, f->t->set, &f->sp, &f->t->diag);
}

/* as load, for a file "base: thesis.yaml\nspread:\n<more>" (entries from line 3) */
static rc_status load_spread(fx *f, const char *name, const char *more, const char *const *ov,
                             int n) {
  char text[8192];
  snprintf(text, sizeof text, "base: %s\nspread:\n%s", f->t->thesis, more);
  return load(f, name, text, ov, n);
}

/* as load_spread, expecting status with "<file>:<line>: spread.<key>: " and needle */
static void spread_fails(fx *f, const char *more, rc_status want, int line, const char *key,
                         const char *needle) {
  char where[PATH_MAX + 300], label[160];
  rc_status st = load_spread(f, "bad.yaml", more, NULL, 0);
  if (st != want) print_error("status %d (%s), wanted %d\n", st, f->t->diag.msg, want);
  assert_int_equal(st, want);
  snprintf(label, sizeof label, "spread.%s", key);
  assert_starts(f->t->diag.msg, rc_where(f->t, "bad.yaml", line, label, where, sizeof where));
  assert_has(f->t->diag.msg, needle);
  assert_int_equal(f->sp.n, 0);
}

/* the spread of path in the set, or NULL */
static const rc_spread *find(const rc_spread_set *sp, const char *path) {
  for (int j = 0; j < sp->n; j++)
    if (!strcmp(sp->s[j].path, path)) return &sp->s[j];
  return NULL;
}

/* parse text for key with nominal; returns the status, the message in err */
static rc_status parse(const char *key, const char *text, double nominal, rc_spread *s,
                       char *err, size_t size) {
  int id = rc_param_find(key);
  assert_true(id >= 0);
  memset(s, 0, sizeof *s);
  s->id = (rc_param_id)id;
  return rc_spread_parse(text, &rc_param_infos[id], nominal, s, err, size);
}

/* parse must succeed */
static rc_spread parsed(const char *key, const char *text, double nominal) {
  rc_spread s;
  char err[1024];
  rc_status st = parse(key, text, nominal, &s, err, sizeof err);
  if (st != RC_OK) print_error("%s: %s\n", text, err);
  assert_int_equal(st, RC_OK);
  return s;
}

/* parse must fail with status and needle */
static void parse_fails(const char *key, const char *text, double nominal, rc_status want,
                        const char *needle) {
  rc_spread s;
  char err[1024];
  rc_status st = parse(key, text, nominal, &s, err, sizeof err);
  if (st != want) print_error("%s: status %d (%s), wanted %d\n", text, st, err, want);
  assert_int_equal(st, want);
  assert_has(err, needle);
}

/* ---- parsing ---- */

static void test_parse_each(void **state) {
  (void)state;
  /* uniform: bounds as written, in the key's unit (Pa s) */
  rc_spread s = parsed("clutch_drag.mu_cd", "uniform(0.025, 0.038)", 0.0315);
  assert_int_equal(s.kind, RC_DIST_UNIFORM);
  assert_true(s.lo == 0.025 && s.hi == 0.038);
  /* normal: mean and sd, truncated to the key's range [0, 100] kg m^2 */
  s = parsed("gearbox.J_red", "normal(0.105, 0.005)", 0.105);
  assert_int_equal(s.kind, RC_DIST_NORMAL);
  assert_true(s.mean == 0.105 && s.sd == 0.005 && s.lo == 0 && s.hi == 100);
  /* truncnormal: all four */
  s = parsed("synchronizer.mu_solid", "truncnormal(0.09, 0.01, 0.06, 0.1)", 0.09);
  assert_int_equal(s.kind, RC_DIST_TRUNCNORMAL);
  assert_true(s.mean == 0.09 && s.sd == 0.01 && s.lo == 0.06 && s.hi == 0.1);
  /* lognormal: median and gsd (in mean and sd), the key's range [0, 1e9] N/m */
  s = parsed("synchronizer.k_spring", "lognormal(80, 1.1)", 80);
  assert_int_equal(s.kind, RC_DIST_LOGNORMAL);
  assert_true(s.mean == 80 && s.sd == 1.1 && s.lo == 0 && s.hi == 1e9);
  /* white space is free */
  s = parsed("synchronizer.k_spring", "  normal ( 80 ,5 )  ", 80);
  assert_true(s.kind == RC_DIST_NORMAL && s.mean == 80 && s.sd == 5);
}

static void test_parse_units(void **state) {
  (void)state;
  /* rpm into rad/s: 1800*2pi/60 = 188.49555921538757, 2200*2pi/60 = 230.3834612632515 */
  rc_spread s = parsed("scenario.w_cc", "uniform(1800 rpm, 2200 rpm)", 209);
  assert_close(s.lo, 188.49555921538757, TOL);
  assert_close(s.hi, 230.3834612632515, TOL);
  /* a unit on one argument only; the bare one is in the key's unit */
  s = parsed("gearbox.J_red", "normal(0.105 kg m^2, 0.005)", 0.105);
  assert_true(s.mean == 0.105 && s.sd == 0.005);
  /* mm into m: 2.4 mm = 2.4e-3 m, exactly as rc_units converts a file value */
  s = parsed("synchronizer.x_ring", "uniform(2.4 mm, 2.6e-3)", 2.5e-3);
  assert_true(s.lo == 2.4e-3 && s.hi == 2.6e-3);
  /* cP into Pa s: 25 cP = 0.025 Pa s; sd in mPa s */
  s = parsed("clutch_drag.mu_cd", "truncnormal(31.5 cP, 3 mPa s, 25 cP, 0.038)", 0.0315);
  assert_close(s.mean, 0.0315, TOL);
  assert_close(s.sd, 0.003, TOL);
  assert_close(s.lo, 0.025, TOL);
  /* an angle key documented in deg: 0.75 rad = 42.97183463481174 deg */
  s = parsed("synchronizer.beta", "uniform(0.75 rad, 46)", 45);
  assert_close(s.lo, 0.75 * 180 / RC_PI, 1e-12);
  assert_true(s.hi == 46);
  /* a pitch in mm stays as written */
  s = parsed("synchronizer.pitch", "uniform(0.99 cm, 10.1)", 10);
  assert_close(s.lo, 9.9, TOL);
  /* gsd is a plain factor: a unit on it is an error */
  parse_fails("synchronizer.k_spring", "lognormal(80 N/m, 1.1 N/m)", 80, RC_ERR_UNIT,
              "argument 2 (gsd) of lognormal");
  /* a unit of another dimension */
  parse_fails("clutch_drag.mu_cd", "uniform(1 kg, 2)", 0.0315, RC_ERR_UNIT,
              "\"kg\" is a mass, not a dynamic viscosity");
}

static void test_parse_relative(void **state) {
  (void)state;
  /* ±20% of 0.0315: 0.0315*0.8 = 0.0252, 0.0315*1.2 = 0.0378 */
  rc_spread s = parsed("clutch_drag.mu_cd", "±20%", 0.0315);
  assert_int_equal(s.kind, RC_DIST_UNIFORM);
  assert_close(s.lo, 0.0252, TOL);
  assert_close(s.hi, 0.0378, TOL);
  s = parsed("clutch_drag.mu_cd", "+-20%", 0.0315);
  assert_close(s.lo, 0.0252, TOL);
  s = parsed("clutch_drag.mu_cd", "+/- 20 %", 0.0315);
  assert_close(s.hi, 0.0378, TOL);
  /* a negative nominal swaps the ends: -100 ± 10 % = [-110, -90] */
  s = parsed("scenario.w_cc", "±10%", -100);
  assert_close(s.lo, -110, TOL);
  assert_close(s.hi, -90, TOL);
  /* fractional percent: 80 ± 2.5 % = [78, 82] */
  s = parsed("synchronizer.k_spring", "±2.5%", 80);
  assert_close(s.lo, 78, TOL);
  assert_close(s.hi, 82, TOL);
  parse_fails("clutch_drag.mu_cd", "±20", 0.0315, RC_ERR_VALUE, "not a relative spread");
  parse_fails("clutch_drag.mu_cd", "±x%", 0.0315, RC_ERR_VALUE, "not a relative spread");
  parse_fails("clutch_drag.mu_cd", "±-5%", 0.0315, RC_ERR_VALUE, "expected");
  parse_fails("clutch_drag.T_d0", "±10%", 0, RC_ERR_VALUE, "of a nominal value of 0");
  /* ±150 % of a positive key reaches below its range */
  parse_fails("clutch_drag.mu_cd", "±150%", 0.0315, RC_ERR_RANGE, "lo = -0.01575");
}

static void test_parse_errors(void **state) {
  (void)state;
  const char *mu = "clutch_drag.mu_cd";
  parse_fails(mu, "gauss(1, 2)", 0.0315, RC_ERR_VALUE, "unknown distribution \"gauss\"");
  parse_fails(mu, "gauss(1, 2)", 0.0315, RC_ERR_VALUE,
              "expected uniform(lo, hi), normal(mean, sd), truncnormal(mean, sd, lo, hi), "
              "lognormal(median, gsd), ±r% or none");
  parse_fails(mu, "normal(1)", 0.0315, RC_ERR_VALUE,
              "normal takes 2 arguments (mean, sd) but 1 is given");
  parse_fails(mu, "uniform()", 0.0315, RC_ERR_VALUE, "but 0 are given");
  parse_fails(mu, "truncnormal(1, 2, 3, 4, 5, 6)", 0.0315, RC_ERR_VALUE, "more than 4");
  parse_fails(mu, "uniform(0.02, x)", 0.0315, RC_ERR_VALUE,
              "argument 2 (hi) of uniform: \"x\" is not a number");
  parse_fails(mu, "uniform(0.02, 0.03", 0.0315, RC_ERR_VALUE, "does not end with \")\"");
  parse_fails(mu, "uniform(0.02, 0.03) x", 0.0315, RC_ERR_VALUE, "does not end with");
  parse_fails(mu, "0.04", 0.0315, RC_ERR_VALUE, "a value, not a distribution");
  parse_fails(mu, "40 cP", 0.0315, RC_ERR_VALUE, "belongs to the key itself");
  parse_fails(mu, "wide", 0.0315, RC_ERR_VALUE, "not a distribution");
  parse_fails(mu, "", 0.0315, RC_ERR_VALUE, "missing distribution");
  /* lo > hi, sd < 0, gsd < 1, median <= 0 */
  parse_fails(mu, "uniform(0.04, 0.03)", 0.0315, RC_ERR_VALUE,
              "uniform(0.04, 0.03): lo = 0.04 Pa s is above hi = 0.03 Pa s; expected lo <= hi");
  /* in the unit the user wrote: the distribution as written, the bounds to 6 digits */
  parse_fails("scenario.w_cc", "uniform(2100 rpm, 1900 rpm)", 209.4, RC_ERR_VALUE,
              "uniform(2100 rpm, 1900 rpm): lo = 219.911 rad/s is above hi = 198.968 rad/s");
  parse_fails(mu, "truncnormal(0.03, 0.01, 0.04, 0.03)", 0.0315, RC_ERR_VALUE, "lo <= hi");
  parse_fails(mu, "normal(0.0315, -0.001)", 0.0315, RC_ERR_VALUE, "expected sd >= 0");
  parse_fails(mu, "truncnormal(0.0315, -0.001, 0, 1)", 0.0315, RC_ERR_VALUE, "sd >= 0");
  parse_fails("synchronizer.k_spring", "lognormal(80, 0.9)", 80, RC_ERR_VALUE,
              "gsd = 0.9 is below 1");
  parse_fails("synchronizer.k_spring", "lognormal(-80, 1.1)", 80, RC_ERR_VALUE, "median > 0");
  /* bounds outside the key's range: mu_cd in [0, 100], h_cd in (0, 1] */
  parse_fails(mu, "uniform(-0.01, 0.03)", 0.0315, RC_ERR_RANGE,
              "lo = -0.01 Pa s is outside the range of clutch_drag.mu_cd; expected lo >= 0 Pa s");
  parse_fails("clutch_drag.h_cd", "uniform(0, 1e-3)", 4.1e-4, RC_ERR_RANGE, "expected lo > 0 m");
  parse_fails("clutch_drag.h_cd", "truncnormal(0.5, 0.1, 0.4, 1.5)", 4.1e-4, RC_ERR_RANGE,
              "expected hi <= 1 m");
  /* alpha_c in (0, 90): the open upper end */
  parse_fails("synchronizer.alpha_c", "uniform(8, 90)", 8, RC_ERR_RANGE, "expected hi < 90 deg");
  /* normal: mean - 6 sd = 0.0315 - 0.06 < 0 */
  parse_fails(mu, "normal(0.0315, 0.01)", 0.0315, RC_ERR_RANGE,
              "mean - 6 sd = -0.0285 Pa s is outside the range");
  /* normal: mean + 6 sd = 95 + 6 > 100 */
  parse_fails(mu, "normal(95, 1)", 95, RC_ERR_RANGE, "mean + 6 sd = 101 Pa s");
  /* lognormal: 80*40^6 = 3.2768e11 > 1e9 N/m */
  parse_fails("synchronizer.k_spring", "lognormal(80, 40)", 80, RC_ERR_RANGE,
              "median*gsd^6 = 327680000000 N/m");
  /* lognormal below an open lower end never happens: 6 gsd powers of 4.1e-4 m */
  rc_spread s = parsed("clutch_drag.h_cd", "lognormal(4.1e-4, 3)", 4.1e-4);
  assert_true(s.lo == 0 && s.hi == 1);
}

/* ---- loading ---- */

/* scenario.z: uniform(-pitch/2, pitch/2), first, from "(default)" line 0 */
static void test_z_default(void **state) {
  fx *f = *state;
  assert_int_equal(load_spread(f, "a.yaml", "", NULL, 0), RC_OK);
  assert_int_equal(f->sp.n, 1);
  const rc_spread *z = &f->sp.s[0];
  assert_string_equal(z->path, "scenario.z");
  assert_string_equal(z->text, "uniform(-pitch/2, pitch/2)");
  assert_string_equal(z->file, "(default)");
  assert_int_equal(z->line, 0);
  assert_int_equal(z->id, RC_P_z);
  assert_int_equal(z->kind, RC_DIST_UNIFORM);
  /* pitch 10 mm: z in [-5, 5] mm */
  assert_true(z->lo == -5 && z->hi == 5);
  /* a file without spread: the default too; it follows the effective pitch */
  char text[8192];
  snprintf(text, sizeof text, "base: %s\n", f->t->thesis);
  assert_int_equal(load(f, "c.yaml", text, RC_OVERRIDES("synchronizer.pitch=9")), RC_OK);
  assert_int_equal(f->sp.n, 1);
  assert_true(f->sp.s[0].lo == -4.5 && f->sp.s[0].hi == 4.5);
  /* the default comes first when the section has other keys */
  assert_int_equal(load_spread(f, "d.yaml", "  clutch_drag.mu_cd: ±20%\n", NULL, 0), RC_OK);
  assert_int_equal(f->sp.n, 2);
  assert_string_equal(f->sp.s[0].path, "scenario.z");
  assert_string_equal(f->sp.s[1].path, "clutch_drag.mu_cd");
  assert_close(f->sp.s[1].lo, 0.0252, TOL);
  assert_close(f->sp.s[1].hi, 0.0378, TOL);
  assert_int_equal(f->sp.s[1].line, 3);
  assert_string_equal(f->sp.s[1].text, "±20%");
}

/* scenario.z: none removes the default; a z given later in the file is first */
static void test_z_none_and_order(void **state) {
  fx *f = *state;
  assert_int_equal(load_spread(f, "a.yaml", "  scenario.z: none\n", NULL, 0), RC_OK);
  assert_int_equal(f->sp.n, 0);
  assert_int_equal(load_spread(f, "b.yaml", "  clutch_drag.mu_cd: ±20%\n  scenario.z: None\n",
                               NULL, 0),
                   RC_OK);
  assert_int_equal(f->sp.n, 1);
  assert_string_equal(f->sp.s[0].path, "clutch_drag.mu_cd");
  /* from the command line */
  assert_int_equal(load_spread(f, "c.yaml", "", RC_OVERRIDES("spread.scenario.z=none")), RC_OK);
  assert_int_equal(f->sp.n, 0);
  /* z written in the middle goes first, with its own bounds and line */
  assert_int_equal(load_spread(f, "d.yaml",
                               "  clutch_drag.mu_cd: ±20%\n  scenario.z: uniform(-3, 3)\n"
                               "  clutch_drag.h_cd: ±10%\n",
                               NULL, 0),
                   RC_OK);
  assert_int_equal(f->sp.n, 3);
  assert_string_equal(f->sp.s[0].path, "scenario.z");
  assert_true(f->sp.s[0].lo == -3 && f->sp.s[0].hi == 3);
  assert_int_equal(f->sp.s[0].line, 4);
  assert_string_equal(f->sp.s[1].path, "clutch_drag.mu_cd");
  assert_string_equal(f->sp.s[2].path, "clutch_drag.h_cd");
  /* the default's text may be written out */
  assert_int_equal(load_spread(f, "e.yaml", "  scenario.z: uniform(-pitch/2,pitch/2)\n", NULL, 0),
                   RC_OK);
  assert_int_equal(f->sp.n, 1);
  assert_true(f->sp.s[0].lo == -5 && f->sp.s[0].hi == 5);
  assert_int_equal(f->sp.s[0].line, 3);
}

/* a nested mapping is the same as dotted keys */
static void test_nested_keys(void **state) {
  fx *f = *state;
  assert_int_equal(load_spread(f, "a.yaml",
                               "  clutch_drag:\n    mu_cd: ±20%\n"
                               "  gearbox: {J_gear: {R: \"normal(0.0009, 0.00003)\"}}\n",
                               NULL, 0),
                   RC_OK);
  assert_int_equal(f->sp.n, 3);
  assert_string_equal(f->sp.s[1].path, "clutch_drag.mu_cd");
  assert_int_equal(f->sp.s[1].line, 4);
  assert_string_equal(f->sp.s[2].path, "gearbox.J_gear.R");
  assert_int_equal(f->sp.s[2].id, RC_P_J_gear);
  assert_int_equal(f->sp.s[2].element, RC_GEAR_R);
}

/* base entries first, an outer file's entries replace them in place, then
 * overrides replace or append; ±r% uses the value after all overrides */
static void test_chain_and_overrides(void **state) {
  fx *f = *state;
  char base[8192];
  snprintf(base, sizeof base,
           "base: %s\n"                                    /* 1 */
           "spread:\n"                                     /* 2 */
           "  clutch_drag.mu_cd: ±20%%\n"                  /* 3 */
           "  clutch_drag.h_cd: ±10%%\n"                   /* 4 */
           "  synchronizer.k_spring: ±15%%\n"              /* 5 */
           "  gearbox.J_gear.2: normal(0.0009, 0.00003)\n" /* 6 */,
           f->t->thesis);
  rc_tmp_write(f->t, "sub/base.yaml", base);
  const char *outer =
      "base: sub/base.yaml\n"                                     /* 1 */
      "clutch_drag:\n"                                            /* 2 */
      "  mu_cd: 0.04\n"                                           /* 3 */
      "spread:\n"                                                 /* 4 */
      "  synchronizer.mu_solid: truncnormal(0.09, 0.01, 0.06, 0.1)\n" /* 5 */
      "  clutch_drag.h_cd: ±5%\n"                                 /* 6 */
      "  gearbox.J_gear.2: none\n";                               /* 7 */
  rc_status st = load(f, "outer.yaml", outer,
                      RC_OVERRIDES("spread.synchronizer.k_spring=uniform(70, 90)",
                                   "scenario.z=1.5", "clutch_drag.h_cd=5e-4",
                                   "spread.gearbox.J_red.odd = 'normal(0.105, 0.005)'"));
  if (st != RC_OK) print_error("%s\n", f->t->diag.msg);
  assert_int_equal(st, RC_OK);
  assert_int_equal(f->sp.n, 6);
  const char *order[] = {"scenario.z",         "clutch_drag.mu_cd",     "clutch_drag.h_cd",
                         "synchronizer.k_spring", "synchronizer.mu_solid", "gearbox.J_red.odd"};
  for (int j = 0; j < 6; j++) assert_string_equal(f->sp.s[j].path, order[j]);
  char path[PATH_MAX];
  /* mu_cd from the base, resolved against the outer file's 0.04: [0.032, 0.048] */
  snprintf(path, sizeof path, "%s/sub/base.yaml", f->t->dir);
  assert_string_equal(f->sp.s[1].file, path);
  assert_int_equal(f->sp.s[1].line, 3);
  assert_close(f->sp.s[1].lo, 0.032, TOL);
  assert_close(f->sp.s[1].hi, 0.048, TOL);
  /* h_cd from the outer file, against the --set 5e-4: [4.75e-4, 5.25e-4] */
  snprintf(path, sizeof path, "%s/outer.yaml", f->t->dir);
  assert_string_equal(f->sp.s[2].file, path);
  assert_int_equal(f->sp.s[2].line, 6);
  assert_close(f->sp.s[2].lo, 4.75e-4, TOL);
  assert_close(f->sp.s[2].hi, 5.25e-4, TOL);
  /* k_spring replaced by --set, in its place */
  assert_string_equal(f->sp.s[3].file, "--set");
  assert_int_equal(f->sp.s[3].line, 0);
  assert_string_equal(f->sp.s[3].text, "uniform(70, 90)");
  assert_true(f->sp.s[3].lo == 70 && f->sp.s[3].hi == 90);
  assert_int_equal(f->sp.s[4].line, 5);
  /* J_red.odd appended by --set, its quotes taken off */
  assert_string_equal(f->sp.s[5].text, "normal(0.105, 0.005)");
  assert_int_equal(f->sp.s[5].element, RC_SHAFT_ODD);
}

/* rc_params_load takes spread.* overrides (and ignores them), nothing else */
static void test_params_load_overrides(void **state) {
  fx *f = *state;
  rc_tmp *t = f->t;
  assert_int_equal(rc_params_load(t->thesis, RC_OVERRIDES("spread.clutch_drag.mu_cd=±20%"),
                                  t->set, &t->diag),
                   RC_OK);
  assert_int_equal(rc_params_load(t->thesis, RC_OVERRIDES("spread.nothing.at_all=±20%"), t->set,
                                  &t->diag),
                   RC_OK);
  assert_int_equal(rc_params_load(t->thesis, RC_OVERRIDES("sprad.clutch_drag.mu_cd=1"), t->set,
                                  &t->diag),
                   RC_ERR_KEY);
  assert_int_equal(rc_params_load(t->thesis, RC_OVERRIDES("spread=1"), t->set, &t->diag),
                   RC_ERR_KEY);
  assert_int_equal(rc_params_load(t->thesis, RC_OVERRIDES("spread.=1"), t->set, &t->diag),
                   RC_ERR_KEY);
  /* one override on a loaded set is a parameter, never a spread */
  assert_int_equal(rc_params_load(t->thesis, NULL, 0, t->set, &t->diag), RC_OK);
  assert_int_equal(rc_params_override(t->set, "spread.clutch_drag.mu_cd=±20%", &t->diag),
                   RC_ERR_USAGE);
  assert_has(t->diag.msg, "spread override");
  /* a spread: section with every form loads as parameters */
  assert_int_equal(rc_tmp_load_thesis(t, "x.yaml",
                                      "spread:\n  clutch_drag:\n    mu_cd: ±20%\n"
                                      "  bogus.key: whatever\n",
                                      NULL, 0),
                   RC_OK);
}

/* ---- errors: file:line: spread.key: what; expected ---- */

static void test_errors_keys(void **state) {
  fx *f = *state;
  spread_fails(f, "  clutch_drag.mu_c: ±20%\n", RC_ERR_KEY, 3, "clutch_drag.mu_c",
               "unknown key; expected a parameter path (did you mean clutch_drag.mu_cd");
  spread_fails(f, "  z: uniform(-1, 1)\n", RC_ERR_KEY, 3, "z", "did you mean scenario.z");
  spread_fails(f, "  gearbox.J_gear.9: ±5%\n", RC_ERR_KEY, 3, "gearbox.J_gear.9",
               "unknown element \"9\" of gearbox.J_gear; expected one of 1, 2, 3, 4, 5, 6, 7, R");
  spread_fails(f, "  gearbox.J_red: ±5%\n", RC_ERR_KEY, 3, "gearbox.J_red",
               "expected one element, like gearbox.J_red.odd");
  spread_fails(f, "  clutch_drag.model: uniform(0, 1)\n", RC_ERR_KEY, 3, "clutch_drag.model",
               "not a numeric key (a name)");
  spread_fails(f, "  synchronizer.enforce_blocking: uniform(0, 1)\n", RC_ERR_KEY, 3,
               "synchronizer.enforce_blocking", "not a numeric key (a boolean)");
  spread_fails(f, "  actuator.table_I: ±5%\n", RC_ERR_KEY, 3, "actuator.table_I",
               "not a numeric key (a list)");
  spread_fails(f, "  scenario.target_gear: uniform(1, 2)\n", RC_ERR_KEY, 3,
               "scenario.target_gear", "not a numeric key (a gear)");
  spread_fails(f, "  clutch_drag.N_plates: uniform(6, 10)\n", RC_ERR_KEY, 3,
               "clutch_drag.N_plates", "an integer count (8); expected a real-valued key");
  spread_fails(f, "  sampling.samples: ±10%\n", RC_ERR_KEY, 3, "sampling.samples",
               "integer count");
  /* the unknown key of a `none` is still an error; a none on a map element is fine */
  spread_fails(f, "  clutch_drag.mu_c: none\n", RC_ERR_KEY, 3, "clutch_drag.mu_c", "unknown key");
  /* duplicates: in one mapping, and across a nested and a dotted form */
  spread_fails(f, "  clutch_drag.mu_cd: ±20%\n  clutch_drag.mu_cd: ±10%\n", RC_ERR_KEY, 4,
               "clutch_drag.mu_cd", "duplicate key (first given at line 3)");
  spread_fails(f, "  clutch_drag.mu_cd: ±20%\n  clutch_drag:\n    mu_cd: ±10%\n", RC_ERR_KEY, 5,
               "clutch_drag.mu_cd", "duplicate key (first given at line 3)");
}

/* a spread on a trace signal is an error; on a constant signal it is fine */
static void test_errors_signal(void **state) {
  fx *f = *state;
  char text[8192], where[PATH_MAX + 200];
  snprintf(text, sizeof text,
           "base: %s\nscenario:\n  w_cc: {t: [0, 1], v: [2000 rpm, 2100 rpm]}\nspread:\n"
           "  scenario.w_cc: ±5%%\n",
           f->t->thesis);
  assert_int_equal(load(f, "trace.yaml", text, NULL, 0), RC_ERR_KEY);
  assert_starts(f->t->diag.msg,
                rc_where(f->t, "trace.yaml", 5, "spread.scenario.w_cc", where, sizeof where));
  assert_has(f->t->diag.msg, "a trace signal ({t, v} table of 2 points)");
  /* none removes it without complaint */
  snprintf(text, sizeof text,
           "base: %s\nscenario:\n  w_cc: {t: [0, 1], v: [2000 rpm, 2100 rpm]}\nspread:\n"
           "  scenario.w_cc: none\n",
           f->t->thesis);
  assert_int_equal(load(f, "trace2.yaml", text, NULL, 0), RC_OK);
  assert_int_equal(f->sp.n, 1);
  /* a constant: ±5 % of 2000 rpm = [1900, 2100] rpm in rad/s */
  assert_int_equal(load_spread(f, "c.yaml", "  scenario.w_cc: ±5%\n", NULL, 0), RC_OK);
  const rc_spread *w = find(&f->sp, "scenario.w_cc");
  assert_non_null(w);
  assert_close(w->lo, 1900 * 2 * RC_PI / 60, 1e-9);
  assert_close(w->hi, 2100 * 2 * RC_PI / 60, 1e-9);
}

static void test_errors_distributions(void **state) {
  fx *f = *state;
  spread_fails(f, "  clutch_drag.mu_cd: gauss(1, 2)\n", RC_ERR_VALUE, 3, "clutch_drag.mu_cd",
               "unknown distribution \"gauss\"");
  spread_fails(f, "  clutch_drag.mu_cd: normal(0.0315)\n", RC_ERR_VALUE, 3, "clutch_drag.mu_cd",
               "normal takes 2 arguments");
  spread_fails(f, "  clutch_drag.mu_cd: uniform(a, b)\n", RC_ERR_VALUE, 3, "clutch_drag.mu_cd",
               "\"a\" is not a number");
  spread_fails(f, "  clutch_drag.mu_cd: 0.04\n", RC_ERR_VALUE, 3, "clutch_drag.mu_cd",
               "a value, not a distribution");
  spread_fails(f, "  clutch_drag.mu_cd:\n", RC_ERR_VALUE, 3, "clutch_drag.mu_cd",
               "missing distribution");
  spread_fails(f, "  clutch_drag.mu_cd: [1, 2]\n", RC_ERR_VALUE, 3, "clutch_drag.mu_cd",
               "not a distribution (a list)");
  spread_fails(f, "  clutch_drag.mu_cd: uniform(0.04, 0.03)\n", RC_ERR_VALUE, 3,
               "clutch_drag.mu_cd", "expected lo <= hi");
  spread_fails(f, "  clutch_drag.mu_cd: normal(0.0315, -0.001)\n", RC_ERR_VALUE, 3,
               "clutch_drag.mu_cd", "expected sd >= 0");
  spread_fails(f, "  synchronizer.k_spring: lognormal(80, 0.5)\n", RC_ERR_VALUE, 3,
               "synchronizer.k_spring", "gsd = 0.5 is below 1");
  spread_fails(f, "  clutch_drag.h_cd: uniform(0, 5e-4)\n", RC_ERR_RANGE, 3, "clutch_drag.h_cd",
               "lo = 0 m is outside the range of clutch_drag.h_cd; expected lo > 0 m");
  spread_fails(f, "  clutch_drag.mu_cd: normal(0.0315, 0.01)\n", RC_ERR_RANGE, 3,
               "clutch_drag.mu_cd", "mean - 6 sd");
  spread_fails(f, "  clutch_drag.mu_cd: uniform(1 kg, 2)\n", RC_ERR_UNIT, 3, "clutch_drag.mu_cd",
               "not a dynamic viscosity");
  /* rpm-sized bare speeds and decimal commas in the arguments, as in values */
  spread_fails(f, "  scenario.w_cc: uniform(1900, 2100)\n", RC_ERR_UNIT, 3, "scenario.w_cc",
               "argument 1 (lo) of uniform: 1900 without a unit is 1900 rad/s = 18143.7 rpm, "
               "faster than the 10000 rpm");
  spread_fails(f, "  scenario.w_cc: normal(2000 rpm, 1500)\n", RC_ERR_UNIT, 3, "scenario.w_cc",
               "argument 2 (sd) of normal: 1500 without a unit");
  spread_fails(f, "  clutch_drag.mu_cd: uniform(0,03, 0.04)\n", RC_ERR_VALUE, 3,
               "clutch_drag.mu_cd",
               "uniform takes 2 arguments (lo, hi) but 3 are given; expected uniform(lo, hi) (a "
               "comma between digits: the decimal separator is a point, 0.5 not 0,5)");
  spread_fails(f, "  clutch_drag.mu_cd: uniform(0.03, 0.04, 1)\n", RC_ERR_VALUE, 3,
               "clutch_drag.mu_cd", "but 3 are given; expected uniform(lo, hi)");
  assert_null(strstr(f->t->diag.msg, "decimal"));
  /* a line further down: the entry's own line */
  spread_fails(f,
               "  clutch_drag.mu_cd: ±20%\n  clutch_drag.h_cd: ±10%\n"
               "  scenario.t_cmd: ±10%\n",
               RC_ERR_VALUE, 5, "scenario.t_cmd", "of a nominal value of 0");
  /* not a mapping */
  char where[PATH_MAX + 200], text[8192];
  snprintf(text, sizeof text, "base: %s\nspread: [1, 2]\n", f->t->thesis);
  assert_int_equal(load(f, "list.yaml", text, NULL, 0), RC_ERR_VALUE);
  snprintf(where, sizeof where, "%s/list.yaml:2: spread: not a mapping", f->t->dir);
  assert_starts(f->t->diag.msg, where);
}

/* errors of overrides name the assignment */
static void test_errors_overrides(void **state) {
  fx *f = *state;
  assert_int_equal(load_spread(f, "a.yaml", "", RC_OVERRIDES("spread.clutch_drag.mu_cd=gauss(1)")),
                   RC_ERR_VALUE);
  assert_starts(f->t->diag.msg,
                "--set spread.clutch_drag.mu_cd=gauss(1): spread.clutch_drag.mu_cd: unknown "
                "distribution");
  assert_int_equal(load_spread(f, "b.yaml", "", RC_OVERRIDES("spread.clutch_drag.mu=±20%")),
                   RC_ERR_KEY);
  assert_starts(f->t->diag.msg, "--set spread.clutch_drag.mu=±20%: spread.clutch_drag.mu: ");
  assert_has(f->t->diag.msg, "did you mean clutch_drag.mu_cd");
  assert_int_equal(load_spread(f, "c.yaml", "", RC_OVERRIDES("spread.clutch_drag.mu_cd=")),
                   RC_ERR_VALUE);
  assert_has(f->t->diag.msg, "missing distribution");
}

/* normal or lognormal on a geometry key is refused */
static void test_errors_unbounded_geometry(void **state) {
  fx *f = *state;
  static const char *const keys[] = {"synchronizer.pitch", "synchronizer.clearance",
                                     "synchronizer.beta", "synchronizer.x_in",
                                     "synchronizer.x_gear"};
  static const char *const dists[] = {"normal(10, 0.01)", "normal(1.3, 0.01)",
                                      "lognormal(45, 1.001)", "normal(8e-3, 1e-5)",
                                      "normal(4e-3, 1e-6)"};
  for (int i = 0; i < 5; i++) {
    char more[256];
    snprintf(more, sizeof more, "  %s: %s\n", keys[i], dists[i]);
    spread_fails(f, more, RC_ERR_GEOMETRY, 3, keys[i],
                 "an unbounded distribution on a geometry key; expected uniform, truncnormal");
  }
  /* a bounded one on the same key is fine */
  assert_int_equal(load_spread(f, "ok.yaml", "  synchronizer.beta: truncnormal(45, 0.5, 44, 46)\n",
                               NULL, 0),
                   RC_OK);
}

/* more than RC_SPREAD_MAX inputs: the first one too many is named */
static void test_errors_too_many(void **state) {
  fx *f = *state;
  static const char *const keys[] = {
      "clutch_drag.mu_cd",     "clutch_drag.h_cd",     "synchronizer.k_spring",
      "synchronizer.mu_solid", "synchronizer.mu_v",    "synchronizer.mu_sl",
      "synchronizer.mu_ch",    "synchronizer.m_fork",  "synchronizer.m_sleeve",
      "synchronizer.R_c",      "synchronizer.b",       "synchronizer.J_ring",
      "synchronizer.mu_oil",   "gearbox.J_red.odd",    "gearbox.J_red.even",
      "gearbox.J_gear.1",      "gearbox.J_gear.2",     "gearbox.J_gear.3",
      "gearbox.J_gear.4",      "gearbox.J_gear.5",     "gearbox.J_gear.6",
      "gearbox.J_gear.7",      "gearbox.J_gear.R",     "gearbox.ratio.1",
      "gearbox.ratio.4",       "gearbox.ratio.5",      "gearbox.ratio.6",
      "gearbox.ratio.7",       "gearbox.ratio.R",      "actuator.A_piston",
      "scenario.w_cc",         "scenario.w_oc",
  };
  enum { N = sizeof keys / sizeof keys[0] };
  char more[8192] = "";
  for (int i = 0; i < N; i++)
    snprintf(more + strlen(more), sizeof more - strlen(more), "  %s: ±1%%\n", keys[i]);
  /* z and 31 entries fit: the 32nd entry (line 2 + 32) is the 33rd input */
  assert_int_equal(N, RC_SPREAD_MAX);
  spread_fails(f, more, RC_ERR_VALUE, 2 + N, keys[N - 1], "more than 32 spread inputs");
  /* without z they fit */
  snprintf(more + strlen(more), sizeof more - strlen(more), "  scenario.z: none\n");
  assert_int_equal(load_spread(f, "ok.yaml", more, NULL, 0), RC_OK);
  assert_int_equal(f->sp.n, RC_SPREAD_MAX);
}

/* ---- SPEC 3.4 over the whole range ---- */

/* pitch 10 mm, beta 45 deg, x_in - x_gear = 4 mm: (5 - clearance)/1 <= 4 needs
 * clearance >= 1 mm (1.2 mm nominal) */
static void test_geometry_corner(void **state) {
  fx *f = *state;
  /* clearance down to 0.9 mm: (5 - 0.9)/tan 45 = 4.1 mm > 4 mm */
  spread_fails(f, "  synchronizer.clearance: uniform(0.9, 1.3)\n", RC_ERR_GEOMETRY, 3,
               "synchronizer.clearance", "the chamfers are deeper than the stroke");
  assert_has(f->t->diag.msg, "= 4.1 mm > x_in - x_gear = 4 mm");
  /* up from 1.2 mm passes, and so does exactly 1 mm (tan 45 deg is not 1 in doubles) */
  assert_int_equal(load_spread(f, "a.yaml", "  synchronizer.clearance: uniform(1.2, 1.5)\n", NULL,
                               0),
                   RC_OK);
  assert_int_equal(load_spread(f, "b.yaml", "  synchronizer.clearance: uniform(1.0, 1.5)\n", NULL,
                               0),
                   RC_OK);
  /* a relative spread: 1.2 ± 20 % = [0.96, 1.44] fails */
  spread_fails(f, "  synchronizer.clearance: ±20%\n", RC_ERR_GEOMETRY, 3,
               "synchronizer.clearance", "deeper than the stroke");
  /* each alone passes, together they fail: pitch up to 10.3 (5.15 - 1.2 = 3.95
   * mm) and x_gear up to 4.06 mm (stroke 3.94 mm) */
  assert_int_equal(load_spread(f, "c.yaml", "  synchronizer.pitch: uniform(10, 10.3)\n", NULL, 0),
                   RC_OK);
  assert_int_equal(load_spread(f, "d.yaml", "  synchronizer.x_gear: uniform(4.0e-3, 4.06e-3)\n",
                               NULL, 0),
                   RC_OK);
  spread_fails(f,
               "  synchronizer.x_gear: uniform(4.0e-3, 4.06e-3)\n"
               "  synchronizer.pitch: uniform(10, 10.3)\n",
               RC_ERR_GEOMETRY, 3, "synchronizer.x_gear",
               "worst corner of the spreads of pitch, x_gear");
  /* min beta is the worst: 44 deg makes (5 - 1.2)/tan 44 = 3.935 mm, still fine;
   * 43 deg: 4.075 mm fails */
  assert_int_equal(load_spread(f, "e.yaml", "  synchronizer.beta: uniform(44, 50)\n", NULL, 0),
                   RC_OK);
  spread_fails(f, "  synchronizer.beta: uniform(43, 50)\n", RC_ERR_GEOMETRY, 3,
               "synchronizer.beta", "deeper than the stroke");
  /* clearance must stay below pitch/2 at its largest with the smallest pitch */
  spread_fails(f,
               "  synchronizer.clearance: uniform(1.2, 4.6)\n"
               "  synchronizer.pitch: uniform(9, 10)\n",
               RC_ERR_GEOMETRY, 3, "synchronizer.clearance", "expected clearance < pitch/2");
}

/* each key alone at each end passes rc_params_validate */
static void test_single_key_extremes(void **state) {
  fx *f = *state;
  /* x_ring up to 3.6 mm passes x_ring_free = 3.5 mm */
  spread_fails(f, "  synchronizer.x_ring: uniform(2.4 mm, 3.6 mm)\n", RC_ERR_GEOMETRY, 3,
               "synchronizer.x_ring", "at its hi end (synchronizer.x_ring = 0.0036 m");
  assert_has(f->t->diag.msg, "x_ring_free");
  /* its lo end is checked too: x_ring_free down to 2.4 mm */
  spread_fails(f, "  synchronizer.x_ring_free: uniform(2.4e-3, 3.6e-3)\n", RC_ERR_GEOMETRY, 3,
               "synchronizer.x_ring_free", "at its lo end");
  /* within the travel order it passes */
  assert_int_equal(load_spread(f, "a.yaml", "  synchronizer.x_ring: uniform(2.4 mm, 3.4 mm)\n",
                               NULL, 0),
                   RC_OK);
  /* a normal's ends are mean -/+ 6 sd: 0.104 + 6*0.0005 = 0.107 m passes r2 = 0.106 m
   * (its lo end 0.101 m is fine) */
  spread_fails(f, "  clutch_drag.r_m: normal(0.104, 0.0005)\n", RC_ERR_GEOMETRY, 3,
               "clutch_drag.r_m", "at its hi end, mean + 6 sd (clutch_drag.r_m = 0.107 m");
  assert_has(f->t->diag.msg, "the parameter set is invalid: ");
  assert_has(f->t->diag.msg, "expected r1 < r2, r1 <= r_m <= r2");
  /* 0.10125 -/+ 6*0.0005 = [0.09825, 0.10425] m lies within [r1, r2] */
  assert_int_equal(load_spread(f, "b.yaml", "  clutch_drag.r_m: normal(0.10125, 0.0005)\n", NULL,
                               0),
                   RC_OK);
  /* h_min above h0 = 1e-5 m at its hi end */
  spread_fails(f, "  synchronizer.h_min: uniform(1e-6, 2e-5)\n", RC_ERR_GEOMETRY, 3,
               "synchronizer.h_min", "h_min <= h0");
}

/* ---- sampling ---- */

/* a spread on key, built by hand */
static rc_spread make(const char *key, rc_dist_kind kind, double mean, double sd, double lo,
                      double hi) {
  rc_spread s;
  memset(&s, 0, sizeof s);
  s.id = (rc_param_id)rc_param_find(key);
  s.kind = kind;
  s.mean = mean;
  s.sd = sd;
  s.lo = lo;
  s.hi = hi;
  return s;
}

/* the reach every check takes (rc_spread_reach): bounds, mean -/+ 6 sd,
 * median/gsd^6 .. median*gsd^6 (1.1^6 = 1.771561), within the key's range */
static void test_reach(void **state) {
  (void)state;
  double lo, hi;
  rc_spread s = make("synchronizer.mu_solid", RC_DIST_UNIFORM, 0, 0, 0.06, 0.1);
  rc_spread_reach(&s, &lo, &hi);
  assert_true(lo == 0.06 && hi == 0.1);
  s = make("synchronizer.mu_solid", RC_DIST_TRUNCNORMAL, 0.09, 0.01, 0.06, 0.1);
  rc_spread_reach(&s, &lo, &hi);
  assert_true(lo == 0.06 && hi == 0.1);
  assert_false(rc_spread_unbounded(&s));
  s = make("synchronizer.mu_solid", RC_DIST_NORMAL, 0.09, 0.0085, 0, 2);
  rc_spread_reach(&s, &lo, &hi);
  assert_true(fabs(lo - 0.039) < TOL && fabs(hi - 0.141) < TOL);
  assert_true(rc_spread_unbounded(&s));
  /* clipped to the key's range [0, 2] */
  s = make("synchronizer.mu_solid", RC_DIST_NORMAL, 0.09, 0.02, 0, 2);
  rc_spread_reach(&s, &lo, &hi);
  assert_true(lo == 0 && fabs(hi - 0.21) < TOL);
  s = make("synchronizer.k_spring", RC_DIST_LOGNORMAL, 80, 1.1, 0, 1e9);
  rc_spread_reach(&s, &lo, &hi);
  assert_true(fabs(lo - 80 / 1.771561) < 1e-9 && fabs(hi - 80 * 1.771561) < 1e-9);
  /* no advice for a bounded spread */
  char buf[600] = "x";
  s = make("synchronizer.mu_solid", RC_DIST_UNIFORM, 0, 0, 0.06, 0.15);
  rc_spread_reach_advice(&s, 0.14, true, buf, sizeof buf);
  assert_string_equal(buf, "");
}

/* an unbounded spread refused at its reach says the rule, the probability of
 * really crossing and what to write; each suggestion loads. By hand: P(normal(
 * 0.0315, 0.006) < 0) = Q(5.25) = 7.6e-8; P(normal(2.5, 0.2) mm > 3.5 mm) =
 * Q(5) = 2.87e-7, sd < 1 mm/6; P(lognormal(2.5 mm, 1.1) > 3.5 mm) =
 * Q(ln 1.4/ln 1.1) = 2.08e-4, gsd < 1.4^(1/6) = 1.05768 */
static void test_reach_advice(void **state) {
  fx *f = *state;
  /* mean - 6 sd below the key's range */
  spread_fails(f, "  clutch_drag.mu_cd: normal(0.0315, 0.006)\n", RC_ERR_RANGE, 3,
               "clutch_drag.mu_cd", "mean - 6 sd = -0.0045 Pa s is outside the range");
  assert_has(f->t->diag.msg, "the load checks a normal at its reach, mean \xc2\xb1 6 sd");
  assert_has(f->t->diag.msg, "normal(0.0315, 0.006) lies below 0 with probability 7.6e-08");
  assert_has(f->t->diag.msg, "write truncnormal(0.0315, 0.006, 0.001, 0.0675), a normal with sd "
                             "< 0.00525, or uniform(lo, hi) with lo >= 0.001");
  assert_int_equal(
      load_spread(f, "a.yaml", "  clutch_drag.mu_cd: truncnormal(0.0315, 0.006, 0.001, 0.0675)\n",
                  NULL, 0),
      RC_OK);
  /* mean + 6 sd past another key (x_ring < x_ring_free = 3.5 mm): the limit found */
  spread_fails(f, "  synchronizer.x_ring: normal(2.5 mm, 0.2 mm)\n", RC_ERR_GEOMETRY, 3,
               "synchronizer.x_ring", "at its hi end, mean + 6 sd (synchronizer.x_ring = 0.0037 m");
  assert_has(f->t->diag.msg, "lies above 0.0035 with probability 2.9e-07");
  assert_has(f->t->diag.msg, "write truncnormal(0.0025, 0.0002, 0.0013, 0.00349), a normal with "
                             "sd < 0.000166667");
  assert_int_equal(load_spread(f, "b.yaml",
                               "  synchronizer.x_ring: truncnormal(0.0025, 0.0002, 0.0013, 0.00349)\n",
                               NULL, 0),
                   RC_OK);
  assert_int_equal(load_spread(f, "c.yaml", "  synchronizer.x_ring: normal(2.5 mm, 0.166 mm)\n",
                               NULL, 0),
                   RC_OK);
  spread_fails(f, "  synchronizer.x_ring: lognormal(2.5 mm, 1.1)\n", RC_ERR_GEOMETRY, 3,
               "synchronizer.x_ring", "at its hi end, median*gsd^6");
  assert_has(f->t->diag.msg, "lies above 0.0035 with probability 0.00021");
  assert_has(f->t->diag.msg, "write a lognormal with gsd < 1.05768");
  assert_int_equal(load_spread(f, "d.yaml", "  synchronizer.x_ring: lognormal(2.5 mm, 1.057)\n",
                               NULL, 0),
                   RC_OK);
  /* a 6-sd reach is no value written in mm: no unit hint (h_min <= h0 = 10 um) */
  spread_fails(f, "  synchronizer.h_min: normal(8e-6, 0.5e-6)\n", RC_ERR_GEOMETRY, 3,
               "synchronizer.h_min", "h_min <= h0");
  assert_null(strstr(f->t->diag.msg, "if you meant"));
}

/* u over (0, 1): i/1000 and the far ends */
static double grid(int i) {
  if (i == 0) return 1e-300;
  if (i == 1000) return 1 - 1e-16;
  return i / 1000.0;
}

/* the quantile is non-decreasing in u and stays in [lo, hi] */
static void check_monotone(const rc_spread *s, double lo, double hi) {
  double prev = -INFINITY;
  for (int i = 0; i <= 1000; i++) {
    double x = rc_spread_quantile(s, grid(i));
    if (!(x >= prev && x >= lo && x <= hi))
      print_error("u = %.17g: x = %.17g (prev %.17g, [%g, %g])\n", grid(i), x, prev, lo, hi);
    assert_true(x >= prev && x >= lo && x <= hi);
    prev = x;
  }
}

static void test_quantile_uniform(void **state) {
  (void)state;
  rc_spread s = make("scenario.z", RC_DIST_UNIFORM, 0, 0, -5, 5);
  assert_true(rc_spread_quantile(&s, 0.5) == 0);
  assert_true(rc_spread_quantile(&s, 0.25) == -2.5);
  assert_true(rc_spread_quantile(&s, 0.75) == 2.5);
  s = make("clutch_drag.mu_cd", RC_DIST_UNIFORM, 0, 0, 0.0252, 0.0378);
  assert_close(rc_spread_quantile(&s, 0.5), 0.0315, TOL);
  check_monotone(&s, 0.0252, 0.0378);
}

static void test_quantile_normal(void **state) {
  (void)state;
  /* w_cc's range is [-1e5, 1e5] rad/s: the truncation is nothing at 100 +- 5 */
  rc_spread s = make("scenario.w_cc", RC_DIST_NORMAL, 100, 5, -1e5, 1e5);
  assert_close(rc_spread_quantile(&s, 0.5), 100, TOL);
  /* Phi^-1(0.975) = 1.959963984540054 */
  assert_close(rc_spread_quantile(&s, 0.975), 100 + 1.959963984540054 * 5, 1e-9);
  assert_close(rc_spread_quantile(&s, 0.025), 100 - 1.959963984540054 * 5, 1e-9);
  /* Phi(1) = 0.8413447460685429: one sd */
  assert_close(rc_spread_quantile(&s, 0.8413447460685429), 105, 1e-9);
  /* the far upper tail keeps its digits (the complement form): u = 1 - 1e-12
   * is Phi^-1 = 7.0344869100478356 */
  assert_close(rc_spread_quantile(&s, 1 - 1e-12), 100 + 5 * 7.0344869100478356, 1e-6);
  check_monotone(&s, -1e5, 1e5);
  /* Phi^-1(0.3) = -0.52440051270804067 */
  assert_close(rc_spread_quantile(&s, 0.3), 100 - 5 * 0.52440051270804067, 1e-9);
  /* sd = 0: the mean */
  s.sd = 0;
  assert_true(rc_spread_quantile(&s, 0.9) == 100);
}

static void test_quantile_truncnormal(void **state) {
  (void)state;
  /* standard normal on [-1, 1]: P(-1) = 0.15865525393145707, mass 0.6826894921370859;
   * u = 0.75: Phi^-1(0.15865525 + 0.75*0.68268949) = 0.4417705466865815
   * u = 0.9: 0.7490145989695701 */
  rc_spread s = make("scenario.z", RC_DIST_TRUNCNORMAL, 0, 1, -1, 1);
  assert_close(rc_spread_quantile(&s, 0.5), 0, 1e-15);
  assert_close(rc_spread_quantile(&s, 0.75), 0.4417705466865815, 1e-12);
  assert_close(rc_spread_quantile(&s, 0.9), 0.7490145989695701, 1e-12);
  check_monotone(&s, -1, 1);
  /* symmetric: q(u) = -q(1 - u) */
  for (int i = 1; i < 1000; i++) {
    double u = i / 1000.0;
    assert_close(rc_spread_quantile(&s, u), -rc_spread_quantile(&s, 1 - u), 1e-12);
  }
  /* the ends reach the bounds, never beyond */
  assert_close(rc_spread_quantile(&s, 1e-300), -1, 1e-9);
  assert_close(rc_spread_quantile(&s, 1 - 1e-16), 1, 1e-9);
  /* mu_solid truncnormal(0.09, 0.01, 0.06, 0.1): inside, and the median below
   * the mean (the upper side is cut harder) */
  s = make("synchronizer.mu_solid", RC_DIST_TRUNCNORMAL, 0.09, 0.01, 0.06, 0.1);
  check_monotone(&s, 0.06, 0.1);
  assert_true(rc_spread_quantile(&s, 0.5) < 0.09);
  /* both bounds far out in one tail: 10..12 sd above the mean */
  s = make("scenario.z", RC_DIST_TRUNCNORMAL, 0, 1, 10, 12);
  check_monotone(&s, 10, 12);
  assert_true(rc_spread_quantile(&s, 0.5) < 10.1);
  /* beyond the doubles' tail: uniform fallback */
  s = make("scenario.z", RC_DIST_TRUNCNORMAL, 0, 1, 50, 60);
  check_monotone(&s, 50, 60);
  assert_close(rc_spread_quantile(&s, 0.5), 55, 1e-9);
}

static void test_quantile_lognormal(void **state) {
  (void)state;
  /* median 80, gsd 1.1 on k_spring, range [0, 1e9] */
  rc_spread s = make("synchronizer.k_spring", RC_DIST_LOGNORMAL, 80, 1.1, 0, 1e9);
  assert_close(rc_spread_quantile(&s, 0.5), 80, 1e-12);
  /* one sd up is one factor gsd: 88 */
  assert_close(rc_spread_quantile(&s, 0.8413447460685429), 88, 1e-9);
  /* one down: 80/1.1 = 72.72727272727273 */
  assert_close(rc_spread_quantile(&s, 1 - 0.8413447460685429), 80 / 1.1, 1e-9);
  check_monotone(&s, 0, 1e9);
  assert_true(rc_spread_quantile(&s, 1e-300) > 0);
  /* gsd = 1: the median */
  s.sd = 1;
  assert_true(rc_spread_quantile(&s, 0.1) == 80);
}

/* an open end of the key's range is never returned */
static void test_quantile_open_end(void **state) {
  fx *f = *state;
  assert_int_equal(load_spread(f, "a.yaml", "  clutch_drag.h_cd: normal(4.1e-4, 1e-5)\n", NULL, 0),
                   RC_OK);
  const rc_spread *h = find(&f->sp, "clutch_drag.h_cd");
  assert_non_null(h);
  assert_true(h->lo == 0 && h->hi == 1);
  assert_true(rc_spread_quantile(h, 0) > 0);
  assert_true(rc_spread_quantile(h, 1) <= 1);
  check_monotone(h, 0, 1);
}

static void test_apply(void **state) {
  fx *f = *state;
  assert_int_equal(load_spread(f, "a.yaml",
                               "  clutch_drag.mu_cd: ±20%\n  gearbox.J_gear.2: ±5%\n"
                               "  gearbox.J_red.odd: ±5%\n  scenario.w_cc: ±5%\n",
                               NULL, 0),
                   RC_OK);
  rc_params *p = malloc(sizeof *p);
  assert_non_null(p);
  *p = f->t->set->p;
  for (int j = 0; j < f->sp.n; j++) {
    const rc_spread *s = &f->sp.s[j];
    double x = rc_spread_quantile(s, 0.25);
    rc_spread_apply(s, p, x);
    assert_true(rc_param_get(p, s->id, s->element) == x);
  }
  /* mu_cd 0.0252 + 0.25*0.0126 = 0.02835; the other gears untouched */
  assert_close(p->mu_cd, 0.02835, TOL);
  assert_close(p->J_gear[RC_GEAR_2], 0.0009 * (0.95 + 0.25 * 0.1), TOL);
  assert_true(p->J_gear[RC_GEAR_4] == 0.0009 && p->J_red[RC_SHAFT_EVEN] == 0.105);
  assert_close(p->J_red[RC_SHAFT_ODD], 0.105 * 0.975, TOL);
  assert_int_equal(p->w_cc.n, 1);
  assert_close(p->w_cc.v[0], 2000 * 2 * RC_PI / 60 * 0.975, 1e-9);
  /* z: -5 + 0.25*10 = -2.5 mm */
  assert_true(p->z == -2.5);
  free(p);
}


/* ---- the oil temperature: an affine unit, a key that may be none ---- */

static void test_oil_temperature(void **state) {
  fx *f = *state;
  /* absolute forms in degC and K; an sd is a difference: 10 K is 10 degC */
  rc_spread s = parsed("scenario.T_oil", "uniform(30 degC, 110 degC)", NAN);
  assert_int_equal(s.kind, RC_DIST_UNIFORM);
  assert_true(s.lo == 30 && s.hi == 110);
  s = parsed("scenario.T_oil", "uniform(30, 110)", NAN);
  assert_true(s.lo == 30 && s.hi == 110);
  s = parsed("scenario.T_oil", "uniform(303.15 K, 383.15 K)", NAN);
  assert_close(s.lo, 30, 1e-12);
  assert_close(s.hi, 110, 1e-12);
  s = parsed("scenario.T_oil", "normal(70 degC, 10 K)", NAN);
  assert_true(s.mean == 70 && s.sd == 10);
  assert_true(s.lo == -40 && s.hi == 150); /* truncated to the key's range */
  s = parsed("scenario.T_oil", "truncnormal(343.15 K, 5 degC, 30 degC, 110)", NAN);
  assert_close(s.mean, 70, 1e-12);
  assert_true(s.sd == 5 && s.lo == 30 && s.hi == 110);
  s = parsed("oil.T_ref", "uniform(35, 45)", 40);
  assert_true(s.lo == 35 && s.hi == 45);
  /* relative forms and lognormal depend on the scale's zero: refused */
  parse_fails("scenario.T_oil", "\xc2\xb1" "10%", 40, RC_ERR_VALUE,
              "a relative spread of a temperature depends on the zero of its scale");
  parse_fails("scenario.T_oil", "+-10%", NAN, RC_ERR_VALUE, "expected uniform, normal or");
  parse_fails("scenario.T_oil", "lognormal(70, 1.1)", 40, RC_ERR_VALUE,
              "a lognormal of a temperature");
  /* beyond the validity of the law */
  parse_fails("scenario.T_oil", "uniform(-50 degC, 20 degC)", NAN, RC_ERR_RANGE,
              "lo = -50 degC is outside the range of scenario.T_oil; expected lo >= -40 degC");
  parse_fails("scenario.T_oil", "normal(120, 10)", NAN, RC_ERR_RANGE, "mean + 6 sd = 180 degC");
  parse_fails("scenario.T_oil", "uniform(30 mm, 40 mm)", NAN, RC_ERR_UNIT,
              "\"mm\" is a length, not a temperature");
  /* ±r% of a key that is none has no nominal */
  parse_fails("clutch_drag.mu_cd", "\xc2\xb1" "10%", NAN, RC_ERR_VALUE, "of none");

  /* a sweep over the oil temperature of a set without T_oil, with mu_cd spread too */
  assert_int_equal(load_spread(f, "a.yaml",
                               "  scenario.T_oil: uniform(30 degC, 110 degC)\n"
                               "  clutch_drag.mu_cd: \xc2\xb1" "20%\n",
                               NULL, 0),
                   RC_OK);
  assert_false(f->t->set->p.T_oil.has);
  const rc_spread *t = find(&f->sp, "scenario.T_oil");
  assert_non_null(t);
  assert_true(t->lo == 30 && t->hi == 110);
  /* sample u = 0.25: 30 + 0.25*80 = 50 degC, mu_cd 0.0252 + 0.25*0.0126 = 0.02835 */
  rc_param_set *w = malloc(sizeof *w);
  assert_non_null(w);
  *w = *f->t->set;
  for (int j = 0; j < f->sp.n; j++)
    rc_spread_apply(&f->sp.s[j], &w->p, rc_spread_quantile(&f->sp.s[j], 0.25));
  assert_true(w->p.T_oil.has && w->p.T_oil.v == 50);
  assert_close(w->p.mu_cd, 0.02835, TOL);
  assert_int_equal(rc_params_validate(w, &f->t->diag), RC_OK);
  free(w);
  /* each end of the spread must pass the oil law: a thin oil fails at the hot end
   * (nu(150 degC) = 0.98 mm^2/s with nu100 = 2.5 mm^2/s) */
  const char *thin[] = {"oil.nu100=2.5"};
  assert_int_equal(load_spread(f, "b.yaml", "  scenario.T_oil: uniform(20, 150)\n", thin, 1),
                   RC_ERR_RANGE);
  assert_has(f->t->diag.msg, "b.yaml:3: spread.scenario.T_oil: at its hi end (scenario.T_oil = "
                             "150 degC, the rest nominal) the parameter set is invalid: ");
  assert_has(f->t->diag.msg, "Walther's equation gives nu = 0.981669 mm^2/s at T_oil = 150 degC");
  assert_int_equal(load_spread(f, "c.yaml", "  scenario.T_oil: uniform(20, 100)\n", thin, 1),
                   RC_OK);
}

/* ---- the shipped sweep files ---- */

static void check_sweep(fx *f, const char *file, const char *const *keys, int n_keys) {
  char path[PATH_MAX];
  snprintf(path, sizeof path, "%s/params/scenarios/%s", RC_SOURCE_DIR, file);
  rc_status st = rc_params_load(path, NULL, 0, f->t->set, &f->t->diag);
  if (st != RC_OK) print_error("%s\n", f->t->diag.msg);
  assert_int_equal(st, RC_OK);
  const rc_params *p = &f->t->set->p;
  assert_int_equal(p->plan, RC_PLAN_MC);
  assert_int_equal(p->samples, 10000);
  assert_int_equal(p->seed, 1);
  st = rc_spread_load(path, NULL, 0, f->t->set, &f->sp, &f->t->diag);
  if (st != RC_OK) print_error("%s\n", f->t->diag.msg);
  assert_int_equal(st, RC_OK);
  assert_string_equal(f->sp.s[0].path, "scenario.z");
  assert_true(f->sp.s[0].lo == -5 && f->sp.s[0].hi == 5);
  for (int i = 0; i < n_keys; i++) {
    if (!find(&f->sp, keys[i])) print_error("%s: no spread on %s\n", file, keys[i]);
    assert_non_null(find(&f->sp, keys[i]));
  }
  /* mu_cd ±20 % of the nominal 0.0315 Pa s */
  const rc_spread *mu = find(&f->sp, "clutch_drag.mu_cd");
  assert_close(mu->lo, 0.0252, TOL);
  assert_close(mu->hi, 0.0378, TOL);
}

static void test_sweep_files(void **state) {
  fx *f = *state;
  static const char *const down[] = {
      "clutch_drag.mu_cd",     "clutch_drag.h_cd",      "gearbox.J_red.even", "gearbox.J_gear.2",
      "synchronizer.k_spring", "synchronizer.mu_solid", "scenario.w_cc",      "scenario.w_oc"};
  static const char *const up[] = {
      "clutch_drag.mu_cd",     "clutch_drag.h_cd",      "gearbox.J_red.odd", "gearbox.J_gear.3",
      "synchronizer.k_spring", "synchronizer.mu_solid", "scenario.w_cc",     "scenario.w_oc"};
  check_sweep(f, "downshift_3_2_sweep.yaml", down, 8);
  check_sweep(f, "upshift_2_3_sweep.yaml", up, 8);
}

#define T(f) cmocka_unit_test_setup_teardown(f, setup, teardown)

int main(void) {
  const struct CMUnitTest tests[] = {
      T(test_parse_each),
      T(test_parse_units),
      T(test_parse_relative),
      T(test_parse_errors),
      T(test_z_default),
      T(test_z_none_and_order),
      T(test_nested_keys),
      T(test_chain_and_overrides),
      T(test_params_load_overrides),
      T(test_errors_keys),
      T(test_errors_signal),
      T(test_errors_distributions),
      T(test_errors_overrides),
      T(test_errors_unbounded_geometry),
      T(test_errors_too_many),
      T(test_geometry_corner),
      T(test_single_key_extremes),
      T(test_quantile_uniform),
      T(test_quantile_normal),
      T(test_quantile_truncnormal),
      T(test_reach),
      T(test_reach_advice),
      T(test_quantile_lognormal),
      T(test_quantile_open_end),
      T(test_apply),
      T(test_oil_temperature),
      T(test_sweep_files),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

/* test_tune_spec.c - the tune: section (params/rc_tune_spec.c): every option
 * with its default and with units, tunables dotted and nested, the base chain
 * (merged key by key, `none`), every error class with its FILE:LINE: tune.KEY
 * message, and the checks against the loaded parameter set and spreads. */
#include <math.h>
#include <string.h>

#include "params/rc_params.h"
#include "params/rc_spread.h"
#include "params/rc_tune_spec.h"
#include "rc_test_files.h"

typedef struct fx {
  rc_tmp *t;
  rc_spread_set sp;
  rc_tune_spec spec;
  char path[PATH_MAX];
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

/* write name in the fixture directory (registered once for teardown); returns its path */
static const char *wfile(fx *f, const char *name, const char *text) {
  char full[PATH_MAX];
  snprintf(full, sizeof full, "%s/%s", f->t->dir, name);
  bool known = false;
  for (int i = 0; i < f->t->n; i++) known |= !strcmp(f->t->paths[i], full);
  if (!known) return rc_tmp_write(f->t, name, text);
  FILE *out = fopen(full, "wb");
  assert_non_null(out);
  fputs(text, out);
  assert_int_equal(fclose(out), 0);
  snprintf(f->path, sizeof f->path, "%s", full);
  return f->path;
}

/* "base: thesis.yaml\ntune:\n<more>" (the section's keys from line 3), read */
static rc_status read_tune(fx *f, const char *name, const char *more) {
  char text[PATH_MAX + 4096];
  snprintf(text, sizeof text, "base: %s\ntune:\n%s", f->t->thesis, more);
  const char *path = wfile(f, name, text);
  return rc_tune_spec_read(path, &f->spec, &f->t->diag);
}

/* as read_tune, expecting status with "<file>:<line>: tune.<key>: " and needle */
static void tune_fails(fx *f, const char *more, rc_status want, int line, const char *key,
                       const char *needle) {
  char where[PATH_MAX + 300], label[200];
  rc_status st = read_tune(f, "bad.yaml", more);
  if (st != want) print_error("status %d (%s), wanted %d\n", st, f->t->diag.msg, want);
  assert_int_equal(st, want);
  snprintf(label, sizeof label, "tune.%s", key);
  assert_starts(f->t->diag.msg, rc_where(f->t, "bad.yaml", line, label, where, sizeof where));
  assert_has(f->t->diag.msg, needle);
  assert_int_equal(f->spec.n, 0);
}

/* load the parameters and spreads of path and resolve the spec read from it */
static rc_status resolve(fx *f, const char *path) {
  rc_status st = rc_params_load(path, NULL, 0, f->t->set, &f->t->diag);
  if (st != RC_OK) print_error("params: %s\n", f->t->diag.msg);
  assert_int_equal(st, RC_OK);
  st = rc_spread_load(path, NULL, 0, f->t->set, &f->sp, &f->t->diag);
  if (st != RC_OK) print_error("spread: %s\n", f->t->diag.msg);
  assert_int_equal(st, RC_OK);
  st = rc_tune_spec_read(path, &f->spec, &f->t->diag);
  if (st != RC_OK) print_error("tune: %s\n", f->t->diag.msg);
  assert_int_equal(st, RC_OK);
  return rc_tune_spec_resolve(&f->spec, f->t->set, &f->sp, &f->t->diag);
}

/* ---- reading ---- */

static void test_defaults(void **state) {
  fx *f = *state;
  assert_int_equal(read_tune(f, "a.yaml", "  tunables:\n    controller.presync.Kp: {lower: 10, "
                                          "upper: 200}\n"),
                   RC_OK);
  const rc_tune_spec *s = &f->spec;
  assert_int_equal(s->objective, RC_TUNE_MEAN);
  assert_true(isnan(s->t_penalty));
  assert_true(s->w_blockout == 1.0);
  assert_false(s->has_max_blockout);
  assert_string_equal(s->algorithm, "");
  assert_int_equal(s->maxeval, 200);
  assert_true(s->maxtime == 0 && s->xtol == 1e-4 && s->ftol_abs == 0 && s->global_share == 0.6);
  assert_int_equal(s->population, 0);
  assert_int_equal(s->samples, 400);
  assert_int_equal(s->seed, 1);
  assert_int_equal(s->plan, RC_PLAN_LHS);
  assert_int_equal(s->optimizer_seed, -1);
  assert_string_equal(s->front, "");
  assert_int_equal(s->front_size, 5);
  assert_int_equal(s->val_samples, 0);
  assert_int_equal(s->val_seed, -1);
  assert_int_equal(s->val_plan, RC_PLAN_MC);
  assert_int_equal(s->n, 1);
  assert_int_equal(s->t[0].id, RC_P_presync_Kp);
  assert_true(s->t[0].lower == 10 && s->t[0].upper == 200);
  assert_false(s->t[0].has_start);
  assert_true(isnan(s->t[0].start));
  assert_int_equal(s->t[0].line, 4);
}

static void test_every_option(void **state) {
  fx *f = *state;
  rc_status st = read_tune(f, "a.yaml",
                           "  objective: cvar95\n"
                           "  t_penalty: 500 ms\n"
                           "  w_blockout: 2.5\n"
                           "  max_blockout_rate: 0.01\n"
                           "  algorithm: ISRES+COBYLA\n"
                           "  maxeval: 150\n"
                           "  maxtime: 120000 ms\n"
                           "  xtol: 1e-3\n"
                           "  ftol_abs: 1 ms\n"
                           "  global_share: 0.5\n"
                           "  population: 40\n"
                           "  samples: 300\n"
                           "  seed: 7\n"
                           "  plan: sobol\n"
                           "  optimizer_seed: 11\n"
                           "  validation: {samples: 3000, seed: 8, plan: lhs}\n"
                           "  front: E_f:mean\n"
                           "  front_size: 7\n"
                           "  tunables:\n"
                           "    controller.index.Ki: {lower: 0, upper: 1.0e5, start: 20000}\n"
                           "    controller:\n"
                           "      presync:\n"
                           "        dx1: {lower: 0.2 mm, upper: 2 mm}\n"
                           "      sync: {t_ramp: {lower: 0, upper: 50 ms, start: 10 ms}}\n");
  if (st != RC_OK) print_error("%s\n", f->t->diag.msg);
  assert_int_equal(st, RC_OK);
  const rc_tune_spec *s = &f->spec;
  assert_int_equal(s->objective, RC_TUNE_CVAR95);
  assert_close(s->t_penalty, 0.5, 1e-15);
  assert_true(s->w_blockout == 2.5);
  assert_true(s->has_max_blockout && s->max_blockout_rate == 0.01);
  assert_string_equal(s->algorithm, "ISRES+COBYLA");
  assert_int_equal(s->maxeval, 150);
  assert_close(s->maxtime, 120, 1e-12);
  assert_true(s->xtol == 1e-3);
  assert_close(s->ftol_abs, 1e-3, 1e-18);
  assert_true(s->global_share == 0.5);
  assert_int_equal(s->population, 40);
  assert_int_equal(s->samples, 300);
  assert_int_equal(s->seed, 7);
  assert_int_equal(s->plan, RC_PLAN_SOBOL);
  assert_int_equal(s->optimizer_seed, 11);
  assert_int_equal(s->val_samples, 3000);
  assert_int_equal(s->val_seed, 8);
  assert_int_equal(s->val_plan, RC_PLAN_LHS);
  assert_int_equal(s->n, 3);
  assert_int_equal(s->t[0].id, RC_P_index_Ki);
  assert_true(s->t[0].has_start && s->t[0].start == 20000 && s->t[0].upper == 1e5);
  assert_int_equal(s->t[1].id, RC_P_dx1);
  assert_true(s->t[1].lower == 0.2e-3 && s->t[1].upper == 2e-3);
  assert_int_equal(s->t[2].id, RC_P_t_ramp);
  assert_true(s->t[2].start == 0.01 && s->t[2].upper == 0.05);
  assert_string_equal(s->front, "E_f:mean");
  assert_int_equal(s->front_size, 7);
  assert_int_equal(s->t[1].line, 25);
  /* where each option was given */
  char where[PATH_MAX + 32];
  snprintf(where, sizeof where, "%s/a.yaml:8", f->t->dir);
  assert_string_equal(s->where[RC_TK_MAXEVAL], where);
  snprintf(where, sizeof where, "%s/a.yaml:18", f->t->dir);
  assert_string_equal(s->where[RC_TK_VAL_SEED], where);
  assert_string_equal(s->where[RC_TK_POPULATION] + strlen(where) - 2, "13");
}

static void test_errors(void **state) {
  fx *f = *state;
  static const char tun[] = "  tunables:\n    controller.presync.Kp: {lower: 10, upper: 200}\n";
  char text[PATH_MAX + 4096];
  tune_fails(f, "  objectiv: mean\n", RC_ERR_KEY, 3, "objectiv", "unknown key; expected one of "
             "objective, t_penalty");
  tune_fails(f, "  front: v_ring\n", RC_ERR_VALUE, 3, "front",
             "\"v_ring\" is not METRIC:STAT of a metric and a statistic");
  tune_fails(f, "  front: v_rin:p99\n", RC_ERR_VALUE, 3, "front", "expected a constraint");
  tune_fails(f, "  front: v_ring:p98\n", RC_ERR_VALUE, 3, "front", "v_ring:p98");
  tune_fails(f, "  front_size: 1\n", RC_ERR_RANGE, 3, "front_size", "");
  tune_fails(f, "  objective: median\n", RC_ERR_VALUE, 3, "objective",
             "\"median\" is not a valid value; expected mean, p95 or cvar95");
  tune_fails(f, "  t_penalty: 5 kg\n", RC_ERR_UNIT, 3, "t_penalty", "kg");
  tune_fails(f, "  t_penalty: 0\n", RC_ERR_RANGE, 3, "t_penalty", "expected > 0");
  tune_fails(f, "  w_blockout: -1\n", RC_ERR_RANGE, 3, "w_blockout", "outside its range");
  tune_fails(f, "  max_blockout_rate: 1.5\n", RC_ERR_RANGE, 3, "max_blockout_rate",
             "outside its range");
  tune_fails(f, "  maxeval: 10.5\n", RC_ERR_VALUE, 3, "maxeval", "not a whole number");
  tune_fails(f, "  samples: 0\n", RC_ERR_RANGE, 3, "samples", "expected 1 ..");
  tune_fails(f, "  seed: -1\n", RC_ERR_RANGE, 3, "seed", "outside its range");
  tune_fails(f, "  plan: random\n", RC_ERR_VALUE, 3, "plan", "expected mc, lhs or sobol");
  tune_fails(f, "  global_share: 1\n", RC_ERR_RANGE, 3, "global_share", "exclusive");
  tune_fails(f, "  algorithm: {}\n", RC_ERR_VALUE, 3, "algorithm", "an empty mapping");
  tune_fails(f, "  validation: {plan: sobol}\n", RC_ERR_VALUE, 3, "validation.plan",
             "not an independent validation set");
  tune_fails(f, "  validation: {n: 10}\n", RC_ERR_KEY, 3, "validation.n",
             "expected validation.samples, validation.seed or validation.plan");
  tune_fails(f, "  validation: 100\n", RC_ERR_VALUE, 3, "validation", "not a mapping");
  tune_fails(f, "  samples: [1, 2]\n", RC_ERR_VALUE, 3, "samples", "a list");
  tune_fails(f, "  seed: 1\n  seed: 2\n", RC_ERR_KEY, 4, "seed", "duplicate key");
  /* tunables */
  tune_fails(f, "  tunables: [controller.presync.Kp]\n", RC_ERR_VALUE, 3, "tunables", "a list");
  tune_fails(f, "  tunables:\n    synchronizer.x_ring: {lower: 1, upper: 2}\n", RC_ERR_KEY, 4,
             "tunables.synchronizer.x_ring", "not a tunable");
  tune_fails(f, "  tunables:\n    controller.single_pi.dx_ref: {lower: 0, upper: 0.002}\n",
             RC_ERR_KEY, 4, "tunables.controller.single_pi.dx_ref", "controller.presync.Kp");
  tune_fails(f, "  tunables:\n    controller.presync.kp: {lower: 1, upper: 2}\n", RC_ERR_KEY, 4,
             "tunables.controller.presync.kp.lower", "did you mean controller.presync.Kp");
  tune_fails(f, "  tunables:\n    controller.presync.Kp: {lo: 1, upper: 2}\n", RC_ERR_KEY, 4,
             "tunables.controller.presync.Kp.lo", "expected lower, upper or start");
  tune_fails(f, "  tunables:\n    controller.presync.Kp: 40\n", RC_ERR_VALUE, 4,
             "tunables.controller.presync.Kp", "\"40\" is not a tunable's bounds");
  tune_fails(f, "  tunables:\n    controller.presync.Kp: {}\n", RC_ERR_VALUE, 4,
             "tunables.controller.presync.Kp", "an empty mapping");
  tune_fails(f, "  tunables:\n    controller.presync.Kp: {lower: 10}\n", RC_ERR_MISSING, 4,
             "tunables.controller.presync.Kp", "no upper bound");
  tune_fails(f, "  tunables:\n    controller.presync.Kp:\n      lower: 10\n      upper: 2e7\n",
             RC_ERR_RANGE, 6, "tunables.controller.presync.Kp.upper",
             "outside the range of controller.presync.Kp; expected 0 A/m .. 10000000 A/m");
  tune_fails(f, "  tunables:\n    controller.presync.Kp:\n      lower: 10\n      upper: 10\n",
             RC_ERR_VALUE, 6, "tunables.controller.presync.Kp", "expected lower < upper");
  tune_fails(f,
             "  tunables:\n    controller.presync.Kp:\n      lower: 10\n      upper: 20\n"
             "      start: 40\n",
             RC_ERR_RANGE, 7, "tunables.controller.presync.Kp", "start = 40 A/m is outside");
  tune_fails(f, "  tunables:\n    controller.presync.Kp: {lower: 1 mm, upper: 2}\n",
             RC_ERR_UNIT, 4, "tunables.controller.presync.Kp.lower", "mm");
  tune_fails(f, "  tunables:\n    controller.presync.Kp: {lower: 1, upper: 2}\n"
             "    controller: {presync: {Kp: none}}\n",
             RC_ERR_VALUE, 5, "tunables.controller.presync.Kp", "none and lower in the same file");
  tune_fails(f, "  maxeval: 10\n", RC_ERR_MISSING, 3, "tunables", "no tunables");
  /* an option after the tunables is still checked */
  snprintf(text, sizeof text, "%s  maxtime: soon\n", tun);
  tune_fails(f, text, RC_ERR_VALUE, 5, "maxtime", "soon");
  /* no section at all */
  char plain[PATH_MAX + 64];
  snprintf(plain, sizeof plain, "base: %s\n", f->t->thesis);
  const char *path = wfile(f, "plain.yaml", plain);
  assert_int_equal(rc_tune_spec_read(path, &f->spec, &f->t->diag), RC_ERR_MISSING);
  assert_has(f->t->diag.msg, "no tune: section");
  /* a section that is not a mapping */
  snprintf(plain, sizeof plain, "base: %s\ntune: 5\n", f->t->thesis);
  path = wfile(f, "plain.yaml", plain);
  assert_int_equal(rc_tune_spec_read(path, &f->spec, &f->t->diag), RC_ERR_VALUE);
  assert_has(f->t->diag.msg, "plain.yaml:2: tune: not a mapping");
}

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

/* the base chain: key by key, attribute by attribute, none removes */
static void test_base_chain(void **state) {
  fx *f = *state;
  char text[PATH_MAX + 4096];
  snprintf(text, sizeof text,
           "base: %s\n"
           "tune:\n"
           "  maxeval: 100\n"
           "  objective: p95\n"
           "  max_blockout_rate: 0.02\n"
           "  tunables:\n"
           "    controller.presync.Kp: {lower: 10, upper: 200, start: 50}\n"
           "    controller.index.Kp: {lower: 50, upper: 500}\n",
           f->t->thesis);
  wfile(f, "base.yaml", text);
  const char *path = wfile(f, "outer.yaml",
                           "base: base.yaml\n"
                           "tune:\n"
                           "  maxeval: 50\n"
                           "  max_blockout_rate: none\n"
                           "  tunables:\n"
                           "    controller.presync.Kp: {upper: 300}\n"
                           "    controller.index.Kp: none\n"
                           "    controller.override.I_override: {lower: 0.5, upper: 1}\n");
  rc_status st = rc_tune_spec_read(path, &f->spec, &f->t->diag);
  if (st != RC_OK) print_error("%s\n", f->t->diag.msg);
  assert_int_equal(st, RC_OK);
  const rc_tune_spec *s = &f->spec;
  assert_int_equal(s->maxeval, 50);
  assert_int_equal(s->objective, RC_TUNE_P95);
  assert_false(s->has_max_blockout);
  assert_int_equal(s->n, 2);
  assert_int_equal(s->t[0].id, RC_P_presync_Kp);
  assert_true(s->t[0].lower == 10 && s->t[0].upper == 300 && s->t[0].start == 50);
  assert_int_equal(s->t[1].id, RC_P_I_override);
  /* an error in the base names the base */
  snprintf(text, sizeof text, "base: %s\ntune:\n  maxeval: lots\n", f->t->thesis);
  wfile(f, "base.yaml", text);
  assert_int_equal(rc_tune_spec_read(path, &f->spec, &f->t->diag), RC_ERR_VALUE);
  char where[PATH_MAX + 64];
  snprintf(where, sizeof where, "%s/base.yaml:3: tune.maxeval: ", f->t->dir);
  assert_starts(f->t->diag.msg, where);
}

/* ---- resolving against the parameter set ---- */

static void test_resolve(void **state) {
  fx *f = *state;
  char text[PATH_MAX + 4096];
  snprintf(text, sizeof text,
           "base: %s\n"
           "controller:\n"
           "  presync: {Kp: 55}\n"
           "spread:\n"
           "  clutch_drag.mu_cd: ±10%%\n"
           "tune:\n"
           "  samples: 3000\n"
           "  seed: 5\n"
           "  tunables:\n"
           "    controller.presync.Kp: {lower: 10, upper: 200}\n"
           "    controller.sync.I_sync0: {lower: 0.2, upper: 1.0, start: 0.7}\n",
           f->t->thesis);
  const char *path = wfile(f, "r.yaml", text);
  rc_status st = resolve(f, path);
  if (st != RC_OK) print_error("%s\n", f->t->diag.msg);
  assert_int_equal(st, RC_OK);
  const rc_tune_spec *s = &f->spec;
  assert_true(s->t[0].start == 55);          /* the file's value */
  assert_true(s->t[1].start == 0.7);         /* as given */
  assert_true(s->t_penalty == f->t->set->p.t_max);
  assert_int_equal(s->optimizer_seed, 5);
  assert_int_equal(s->val_samples, 3000);    /* max(2000, samples) */
  assert_int_equal(s->val_seed, 6);
  /* apply */
  double x[2] = {123, 0.25};
  rc_params p = f->t->set->p;
  rc_tune_apply(s, x, &p);
  assert_true(p.presync_Kp == 123 && p.I_sync0 == 0.25);
}

static void resolve_fails(fx *f, const char *body, rc_status want, const char *needle) {
  char text[PATH_MAX + 4096];
  snprintf(text, sizeof text, "base: %s\n%s", f->t->thesis, body);
  const char *path = wfile(f, "rb.yaml", text);
  rc_status st = resolve(f, path);
  if (st != want) print_error("status %d (%s), wanted %d\n", st, f->t->diag.msg, want);
  assert_int_equal(st, want);
  assert_has(f->t->diag.msg, needle);
}

static void test_resolve_errors(void **state) {
  fx *f = *state;
  char where[PATH_MAX + 64];
  /* the file's value outside the bounds: names the tunable and the value's origin */
  resolve_fails(f,
                "controller: {presync: {Kp: 300}}\n"
                "tune:\n  tunables:\n    controller.presync.Kp: {lower: 10, upper: 200}\n",
                RC_ERR_RANGE, "the start, the file's value 300 A/m (");
  snprintf(where, sizeof where, "%s/rb.yaml:5: tune.tunables.controller.presync.Kp: ", f->t->dir);
  assert_starts(f->t->diag.msg, where);
  assert_has(f->t->diag.msg, "rb.yaml:2)");
  /* a bound that makes the set invalid */
  resolve_fails(f, "tune:\n  tunables:\n    controller.sync.I_sync0: {lower: 0.5, upper: 1.5}\n",
                RC_ERR_RANGE, "at its upper bound (1.5 A");
  assert_has(f->t->diag.msg, "I_max");
  snprintf(where, sizeof where, "%s/rb.yaml:4: tune.tunables.controller.sync.I_sync0: ",
           f->t->dir);
  assert_starts(f->t->diag.msg, where);
  /* a gain of the other controller mode */
  resolve_fails(f, "tune:\n  tunables:\n    controller.single_pi.Kp: {lower: 10, upper: 200}\n",
                RC_ERR_VALUE, "has no effect with controller.mode: supervisor");
  resolve_fails(f,
                "controller: {mode: single_pi}\n"
                "tune:\n  tunables:\n    controller.index.Kp: {lower: 10, upper: 200}\n",
                RC_ERR_VALUE, "has no effect with controller.mode: single_pi (");
  assert_has(f->t->diag.msg, "rb.yaml:2)");
  /* tuned and spread */
  resolve_fails(f,
                "spread:\n  controller.presync.Kp: ±10%\n"
                "tune:\n  tunables:\n    controller.presync.Kp: {lower: 10, upper: 200}\n",
                RC_ERR_VALUE, "also spread (spread.controller.presync.Kp at");
  /* the validation set */
  resolve_fails(f,
                "tune:\n  samples: 500\n  validation: {samples: 400}\n"
                "  tunables:\n    controller.presync.Kp: {lower: 10, upper: 200}\n",
                RC_ERR_VALUE, "400 validation samples are fewer than the 500");
  snprintf(where, sizeof where, "%s/rb.yaml:4: tune.validation.samples: ", f->t->dir);
  assert_starts(f->t->diag.msg, where);
  resolve_fails(f,
                "tune:\n  seed: 3\n  validation: {seed: 3}\n"
                "  tunables:\n    controller.presync.Kp: {lower: 10, upper: 200}\n",
                RC_ERR_VALUE, "not an independent set");
  /* a command-line origin is named as such */
  char text[PATH_MAX + 4096];
  snprintf(text, sizeof text, "base: %s\ntune:\n  samples: 100\n  tunables:\n"
           "    controller.presync.Kp: {lower: 10, upper: 200}\n", f->t->thesis);
  const char *path = wfile(f, "rc.yaml", text);
  assert_int_equal(rc_params_load(path, NULL, 0, f->t->set, &f->t->diag), RC_OK);
  assert_int_equal(rc_spread_load(path, NULL, 0, f->t->set, &f->sp, &f->t->diag), RC_OK);
  assert_int_equal(rc_tune_spec_read(path, &f->spec, &f->t->diag), RC_OK);
  f->spec.val_samples = 50;
  rc_tune_spec_set_origin(&f->spec, RC_TK_VAL_SAMPLES, "--validation-samples");
  assert_int_equal(rc_tune_spec_resolve(&f->spec, f->t->set, &f->sp, &f->t->diag), RC_ERR_VALUE);
  assert_starts(f->t->diag.msg, "--validation-samples: tune.validation.samples: 50 validation");
}

/* the parameter loader still skips the section: sim takes a tuning file */
static void test_loader_skips(void **state) {
  fx *f = *state;
  char text[PATH_MAX + 4096];
  snprintf(text, sizeof text,
           "base: %s\ntune:\n  tunables:\n    controller.presync.Kp: {lower: 10, upper: 200}\n",
           f->t->thesis);
  const char *path = wfile(f, "s.yaml", text);
  assert_int_equal(rc_params_load(path, NULL, 0, f->t->set, &f->t->diag), RC_OK);
}

/* the shipped tuning examples read and resolve */
static void test_shipped(void **state) {
  fx *f = *state;
  static const char *const files[] = {
      RC_SOURCE_DIR "/params/scenarios/downshift_3_2_tune.yaml",
      RC_SOURCE_DIR "/params/scenarios/upshift_2_3_tune.yaml",
  };
  for (int i = 0; i < 2; i++) {
    rc_status st = resolve(f, files[i]);
    if (st != RC_OK) print_error("%s: %s\n", files[i], f->t->diag.msg);
    assert_int_equal(st, RC_OK);
    assert_true(f->spec.n >= 3);
    /* z uniform, mu_cd and the target's J_red +-20 % */
    assert_int_equal(f->sp.n, 3);
    assert_int_equal(f->sp.s[0].id, RC_P_z);
    assert_int_equal(f->sp.s[2].id, RC_P_J_red);
    assert_int_equal(f->sp.s[2].element, i == 0 ? RC_SHAFT_EVEN : RC_SHAFT_ODD);
    assert_close(f->sp.s[2].hi / f->sp.s[2].lo, 1.2 / 0.8, 1e-12);
  }
  /* the block-out example: four constraints, two points, the cold one an overlay */
  rc_status st = resolve(f, RC_SOURCE_DIR "/params/scenarios/downshift_3_2_blockout_tune.yaml");
  if (st != RC_OK) print_error("%s\n", f->t->diag.msg);
  assert_int_equal(st, RC_OK);
  assert_int_equal(f->spec.n_con, 4);
  assert_int_equal(f->spec.con[0].metric, RC_TUNE_M_BLOCKOUT_RATE);
  assert_int_equal(f->spec.n_pts, 2);
  assert_has(f->spec.pts[1].path, "downshift_3_2_blockout_cold.yaml");
  assert_true(f->t->set->p.I_override == 0.25);
}

/* the reference (the table of docs/tune.md): a header, one row per option in the
 * order of rc_tune_key_names with its unit, and the tunables row */

/* ---- constraints ---- */

static void test_constraints(void **state) {
  fx *f = *state;
  static const char tun[] = "  tunables:\n    controller.presync.Kp: {lower: 10, upper: 200}\n";
  char more[2048];
  snprintf(more, sizeof more,
           "  constraints:\n"
           "    v_ring: {p99: 500 mm/s, max: 0.6 m/s}\n"
           "    E_f: {mean: 90 J}\n"
           "    P_f_peak: {p99: 1.2 kW}\n"
           "    F_peak: {max: 0.6 kN}\n"
           "    blocking_safety: {cvar95: 3}\n"
           "    constraints.t_engage.p50: 200 ms\n"
           "    blockout_rate: {upper95: 0.002}\n"
           "%s",
           tun);
  /* a dotted key inside the mapping is its own metric path: refused */
  assert_int_equal(read_tune(f, "c.yaml", more), RC_ERR_KEY);
  snprintf(more, sizeof more,
           "  constraints:\n"
           "    v_ring: {p99: 500 mm/s, max: 0.6 m/s}\n"
           "    E_f: {mean: 90 J}\n"
           "    P_f_peak: {p99: 1.2 kW}\n"
           "    F_peak: {max: 0.6 kN}\n"
           "    blocking_safety: {cvar95: 3}\n"
           "    t_engage: {p50: 200 ms}\n"
           "    blockout_rate: {upper95: 0.002, rate: 0}\n"
           "  constraints.E_f.p90: 0.1 kJ\n"
           "%s",
           tun);
  rc_status st = read_tune(f, "c.yaml", more);
  if (st != RC_OK) print_error("%s\n", f->t->diag.msg);
  assert_int_equal(st, RC_OK);
  const rc_tune_spec *s = &f->spec;
  assert_int_equal(s->n_con, 10);
  static const struct {
    rc_tune_metric m;
    rc_tune_cstat c;
    double bound;
    int line;
  } want[] = {{RC_TUNE_M_v_ring, RC_TUNE_CS_P99, 0.5, 4},
              {RC_TUNE_M_v_ring, RC_TUNE_CS_MAX, 0.6, 4},
              {RC_TUNE_M_E_f, RC_TUNE_CS_MEAN, 90, 5},
              {RC_TUNE_M_P_f_peak, RC_TUNE_CS_P99, 1200, 6},
              {RC_TUNE_M_F_peak, RC_TUNE_CS_MAX, 600, 7},
              {RC_TUNE_M_blocking_safety, RC_TUNE_CS_CVAR95, 3, 8},
              {RC_TUNE_M_t_engage, RC_TUNE_CS_P50, 0.2, 9},
              {RC_TUNE_M_BLOCKOUT_RATE, RC_TUNE_CS_UPPER95, 0.002, 10},
              {RC_TUNE_M_BLOCKOUT_RATE, RC_TUNE_CS_RATE, 0, 10},
              {RC_TUNE_M_E_f, RC_TUNE_CS_P90, 100, 11}};
  for (int k = 0; k < 10; k++) {
    assert_int_equal(s->con[k].metric, want[k].m);
    assert_int_equal(s->con[k].stat, want[k].c);
    assert_true(fabs(s->con[k].bound - want[k].bound) <= 1e-12 * want[k].bound);
    assert_int_equal(s->con[k].line, want[k].line);
  }
  assert_string_equal(s->con[3].text, "1.2 kW");

  /* the errors: file, line, key, what was expected */
  tune_fails(f, "  constraints:\n    v_rng: {p99: 0.5 m/s}\n", RC_ERR_KEY, 4,
             "constraints.v_rng.p99", "unknown metric \"v_rng\"; expected one of t_engage");
  tune_fails(f, "  constraints:\n    v_ring: {p98: 0.5 m/s}\n", RC_ERR_KEY, 4,
             "constraints.v_ring.p98",
             "unknown statistic \"p98\" of v_ring; expected mean, p50, p90, p95, p99, max or "
             "cvar95");
  tune_fails(f, "  constraints:\n    v_ring: {upper95: 0.5 m/s}\n", RC_ERR_KEY, 4,
             "constraints.v_ring.upper95", "unknown statistic");
  tune_fails(f, "  constraints:\n    blockout_rate: {p99: 0.1}\n", RC_ERR_KEY, 4,
             "constraints.blockout_rate.p99", "expected rate or upper95");
  tune_fails(f, "  constraints:\n    v_ring: {p99: 0.5}\n", RC_ERR_UNIT, 4,
             "constraints.v_ring.p99", "has no unit; expected a number with a unit of m/s");
  tune_fails(f, "  constraints:\n    v_ring: {p99: 0.5 N}\n", RC_ERR_UNIT, 4,
             "constraints.v_ring.p99", "N");
  tune_fails(f, "  constraints:\n    E_f: {mean: 90}\n", RC_ERR_UNIT, 4, "constraints.E_f.mean",
             "has no unit; expected a number with a unit of J (J, kJ, mJ)");
  tune_fails(f, "  constraints:\n    P_f_peak: {p99: 1.2 kN}\n", RC_ERR_UNIT, 4,
             "constraints.P_f_peak.p99", "\"kN\" is not a unit of W; expected W, kW or mW");
  tune_fails(f, "  constraints:\n    blockout_rate: {rate: 1.5}\n", RC_ERR_RANGE, 4,
             "constraints.blockout_rate.rate", "outside [0, 1]");
  tune_fails(f, "  constraints:\n    blockout_rate: {rate: 1 %}\n", RC_ERR_UNIT, 4,
             "constraints.blockout_rate.rate", "");
  tune_fails(f, "  constraints:\n    v_ring: 0.5 m/s\n", RC_ERR_VALUE, 4, "constraints.v_ring",
             "expected {p99: BOUND}");
  tune_fails(f, "  constraints: 3\n", RC_ERR_VALUE, 3, "constraints", "not a mapping");
  /* none removes a base file's constraint */
  snprintf(more, sizeof more, "  constraints:\n    E_f: {mean: none}\n%s", tun);
  assert_int_equal(read_tune(f, "c2.yaml", more), RC_OK);
  assert_int_equal(f->spec.n_con, 0);
}

/* an upper95 bound that no block-out-free set of that size can meet */
static void test_constraint_resolve(void **state) {
  fx *f = *state;
  char text[PATH_MAX + 4096];
  snprintf(text, sizeof text,
           "base: %s\n"
           "tune:\n"
           "  samples: 400\n"
           "  constraints:\n"
           "    blockout_rate: {upper95: 0.002}\n"
           "  tunables:\n"
           "    controller.presync.Kp: {lower: 10, upper: 200}\n",
           f->t->thesis);
  const char *path = wfile(f, "u.yaml", text);
  assert_int_equal(resolve(f, path), RC_ERR_VALUE);
  /* z^2 / (400 + z^2) = 0.0095 > 0.002; it needs ceil(z^2/0.002 - z^2) = 1917 samples */
  assert_has(f->t->diag.msg, "u.yaml:5: tune.constraints.blockout_rate.upper95: 0.002 cannot "
                             "hold with 400 samples");
  assert_has(f->t->diag.msg, "expected at least 1917 samples");
  snprintf(text, sizeof text,
           "base: %s\n"
           "tune:\n"
           "  samples: 1917\n"
           "  constraints:\n"
           "    blockout_rate: {upper95: 0.002}\n"
           "  tunables:\n"
           "    controller.presync.Kp: {lower: 10, upper: 200}\n",
           f->t->thesis);
  path = wfile(f, "u.yaml", text);
  rc_status st = resolve(f, path);
  if (st != RC_OK) print_error("%s\n", f->t->diag.msg);
  assert_int_equal(st, RC_OK);
}

/* ---- operating points ---- */

static void test_points(void **state) {
  fx *f = *state;
  static const char tun[] = "  tunables:\n    controller.presync.Kp: {lower: 10, upper: 200}\n";
  char more[2048], other[PATH_MAX + 512];
  snprintf(other, sizeof other, "base: %s\nclutch_drag: {mu_cd: 0.05}\n", f->t->thesis);
  wfile(f, "cold.yaml", other);
  int w = snprintf(more, sizeof more,
           "  points:\n"
           "    warm: {file: %s, weight: 1}\n"
           "    cold: {file: cold.yaml, weight: 2.5}\n"
           "    cold2: {file: cold.yaml}\n"
           "%s",
           f->t->thesis, tun);
  assert_true(w > 0 && (size_t)w < sizeof more);
  rc_status st = read_tune(f, "p.yaml", more);
  if (st != RC_OK) print_error("%s\n", f->t->diag.msg);
  assert_int_equal(st, RC_OK);
  assert_int_equal(f->spec.n_pts, 3);
  assert_string_equal(f->spec.pts[0].name, "warm");
  assert_string_equal(f->spec.pts[0].path, f->t->thesis);
  char want[PATH_MAX + 32];
  snprintf(want, sizeof want, "%s/cold.yaml", f->t->dir); /* next to the file naming it */
  assert_string_equal(f->spec.pts[1].path, want);
  assert_true(f->spec.pts[1].weight == 2.5 && f->spec.pts[2].weight == 1);
  assert_int_equal(f->spec.pts[1].line, 5);
  /* errors */
  tune_fails(f, "  points:\n    a: {file: cold.yaml, weight: 0}\n", RC_ERR_RANGE, 4,
             "points.a.weight", "0 is not positive; expected a weight > 0");
  tune_fails(f, "  points:\n    a: {file: cold.yaml, weight: -2}\n", RC_ERR_RANGE, 4,
             "points.a.weight", "expected a weight > 0");
  tune_fails(f, "  points:\n    a: {file: cold.yaml, wieght: 2}\n", RC_ERR_KEY, 4,
             "points.a.wieght", "expected file or weight");
  tune_fails(f, "  points:\n    a: {file: nowhere.yaml}\n", RC_ERR_IO, 4, "points.a.file",
             "cannot read");
  snprintf(more, sizeof more, "  points:\n    a: {weight: 2}\n%s", tun);
  tune_fails(f, more, RC_ERR_MISSING, 4, "points.a", "no file");
}

/* a point with another controller mode or other tunables */
static void test_point_check(void **state) {
  fx *f = *state;
  char text[3 * PATH_MAX];
  snprintf(text, sizeof text, "base: %s\ncontroller: {mode: single_pi}\n", f->t->thesis);
  const char *single = wfile(f, "single.yaml", text);
  snprintf(text, sizeof text,
           "base: %s\ntune:\n  tunables:\n    controller.presync.Kp: {lower: 10, upper: 300}\n",
           f->t->thesis);
  const char *wide = wfile(f, "wide.yaml", text);
  snprintf(text, sizeof text,
           "base: %s\ntune:\n  points:\n    a: {file: single.yaml}\n    b: {file: wide.yaml}\n"
           "    c: {file: %s}\n"
           "  tunables:\n    controller.presync.Kp: {lower: 10, upper: 200}\n",
           f->t->thesis, f->t->thesis);
  const char *path = wfile(f, "pc.yaml", text);
  assert_int_equal(resolve(f, path), RC_OK);
  rc_param_set *ps = malloc(sizeof *ps);
  assert_non_null(ps);
  assert_int_equal(rc_params_load(single, NULL, 0, ps, &f->t->diag), RC_OK);
  assert_int_equal(rc_tune_spec_check_point(&f->spec, 0, f->t->set, ps, &f->t->diag),
                   RC_ERR_VALUE);
  char where[PATH_MAX + 64];
  snprintf(where, sizeof where, "%s/pc.yaml:4: tune.points.a.file: ", f->t->dir);
  assert_starts(f->t->diag.msg, where);
  assert_has(f->t->diag.msg, "controller.mode: single_pi, the tuned file supervisor");
  assert_int_equal(rc_params_load(wide, NULL, 0, ps, &f->t->diag), RC_OK);
  assert_int_equal(rc_tune_spec_check_point(&f->spec, 1, f->t->set, ps, &f->t->diag),
                   RC_ERR_VALUE);
  /* the other bound is blamed on the point file's own line (issue 18 item 16),
   * with where the point is named */
  snprintf(where, sizeof where, "%s/wide.yaml:4: tune.tunables.controller.presync.Kp: [10, 300] "
           "in operating point b (named at %s/pc.yaml:5)", f->t->dir, f->t->dir);
  assert_starts(f->t->diag.msg, where);
  assert_has(f->t->diag.msg, "expected controller.presync.Kp in [10, 200]");
  assert_int_equal(rc_params_load(f->t->thesis, NULL, 0, ps, &f->t->diag), RC_OK);
  assert_int_equal(rc_tune_spec_check_point(&f->spec, 2, f->t->set, ps, &f->t->diag), RC_OK);
  free(ps);
}

static void test_reference(void **state) {
  (void)state;
  char *text = NULL;
  size_t size = 0;
  FILE *out = open_memstream(&text, &size);
  assert_non_null(out);
  rc_tune_spec_write_reference(out);
  fclose(out);
  const char *line = text;
  int rows = 0;
  assert_true(strncmp(line, "| key | unit | default | meaning |\n|---|---|---|---|\n", 52) == 0);
  line = strchr(strchr(line, '\n') + 1, '\n') + 1;
  /* the options, then the structured entries (tunables, constraints, points) */
  static const char *const groups[] = {
#define RC_GROUP_KEY_(key, unit, doc_default, help) key,
      RC_TUNE_GROUP_TABLE(RC_GROUP_KEY_)
#undef RC_GROUP_KEY_
  };
  const int n_groups = (int)(sizeof groups / sizeof groups[0]);
  for (; *line; line = strchr(line, '\n') + 1, rows++) {
    char want[64];
    assert_true(rows < RC_TK_COUNT + n_groups);
    const char *key = rows < RC_TK_COUNT ? rc_tune_key_names[rows] : groups[rows - RC_TK_COUNT];
    snprintf(want, sizeof want, "| `%s` | ", key);
    assert_true(strncmp(line, want, strlen(want)) == 0);
  }
  assert_int_equal(rows, RC_TK_COUNT + n_groups);
  /* every key the section reads has its row */
  static const char *const rows_wanted[] = {"| `front` | - | none |", "| `front_size` | - | 5 |",
                                            "| `constraints.METRIC.STAT` | the metric's |",
                                            "| `points.NAME.weight` | - | 1 |",
                                            "| `tunables.KEY.start` |"};
  for (size_t i = 0; i < sizeof rows_wanted / sizeof rows_wanted[0]; i++)
    assert_non_null(strstr(text, rows_wanted[i]));
  /* units as the readers take them: t_penalty in s, xtol a fraction */
  assert_non_null(strstr(text, "| `t_penalty` | s | `solver.t_max` |"));
  assert_non_null(strstr(text, "| `xtol` | - | 1e-4 |"));
  free(text);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_defaults, setup, teardown),
      cmocka_unit_test_setup_teardown(test_every_option, setup, teardown),
      cmocka_unit_test_setup_teardown(test_errors, setup, teardown),
      cmocka_unit_test_setup_teardown(test_tunable_list, setup, teardown),
      cmocka_unit_test_setup_teardown(test_base_chain, setup, teardown),
      cmocka_unit_test_setup_teardown(test_resolve, setup, teardown),
      cmocka_unit_test_setup_teardown(test_resolve_errors, setup, teardown),
      cmocka_unit_test_setup_teardown(test_loader_skips, setup, teardown),
      cmocka_unit_test_setup_teardown(test_shipped, setup, teardown),
      cmocka_unit_test_setup_teardown(test_constraints, setup, teardown),
      cmocka_unit_test_setup_teardown(test_constraint_resolve, setup, teardown),
      cmocka_unit_test_setup_teardown(test_points, setup, teardown),
      cmocka_unit_test_setup_teardown(test_point_check, setup, teardown),
      cmocka_unit_test(test_reference),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

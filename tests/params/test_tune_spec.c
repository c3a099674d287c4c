/* test_tune_spec.c - reading and resolving the tune: section
 * (params/rc_tune_spec.c): the errors of a read with their FILE:LINE: tune.KEY
 * message, the base chain (merged key by key, `none`), and the checks against
 * the loaded parameter set and spreads. */
#include <math.h>
#include <string.h>

#include "rc_tune_fixture.h"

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
  tune_fails(f, "  plan: random\n", RC_ERR_VALUE, 3, "plan", "expected mc, lhs, sobol or stratified");
  tune_fails(f, "  global_share: 1\n", RC_ERR_RANGE, 3, "global_share", "exclusive");
  tune_fails(f, "  algorithm: {}\n", RC_ERR_VALUE, 3, "algorithm", "an empty mapping");
  tune_fails(f, "  validation: {plan: sobol}\n", RC_ERR_VALUE, 3, "validation.plan",
             "not an independent validation set");
  tune_fails(f, "  validation: {n: 10}\n", RC_ERR_KEY, 3, "validation.n",
             "expected validation.samples, validation.seed, validation.plan or validation.rare");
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

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_errors, setup, teardown),
      cmocka_unit_test_setup_teardown(test_base_chain, setup, teardown),
      cmocka_unit_test_setup_teardown(test_resolve, setup, teardown),
      cmocka_unit_test_setup_teardown(test_resolve_errors, setup, teardown),
      cmocka_unit_test_setup_teardown(test_loader_skips, setup, teardown),
      cmocka_unit_test_setup_teardown(test_shipped, setup, teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

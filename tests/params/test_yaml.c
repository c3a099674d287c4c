/* test_yaml.c - reading parameter files (params/rc_yaml.c): thesis.yaml, every
 * error class with its file:line: key message, the base chain, --set overrides
 * and defaults. */
#include <string.h>

#include "params/rc_params.h"
#include "params/rc_units.h"
#include "rc_test_files.h"

/* load a file and expect status, with the file, line and key in the message */
static void load_fails(rc_tmp *t, const char *text, rc_status want, int line, const char *key,
                       const char *needle) {
  char where[PATH_MAX + 300];
  rc_status st = rc_tmp_load(t, "bad.yaml", text, NULL, 0);
  if (st != want) print_error("status %d (%s), wanted %d\n", st, t->diag.msg, want);
  assert_int_equal(st, want);
  assert_starts(t->diag.msg, rc_where(t, "bad.yaml", line, key, where, sizeof where));
  assert_has(t->diag.msg, needle);
}

/* as load_fails, for a file based on thesis.yaml (the base line is line 1) */
static void thesis_fails(rc_tmp *t, const char *more, rc_status want, int line, const char *key,
                         const char *needle) {
  char text[8192];
  snprintf(text, sizeof text, "base: %s\n%s", t->thesis, more);
  load_fails(t, text, want, line, key, needle);
}

/* ---- thesis.yaml ---- */

/* thesis.yaml loads and holds the Table 2 numbers */
static void test_thesis_values(void **state) {
  rc_tmp *t = *state;
  assert_int_equal(rc_params_load(t->thesis, NULL, 0, t->set, &t->diag), RC_OK);
  const rc_params *p = &t->set->p;
  assert_true(p->A_piston == 7.0e-4 && p->p_max == 8.0e5);
  assert_true(p->x_ring == 2.5e-3 && p->x_ring_free == 3.5e-3 && p->x_gear == 4.0e-3);
  assert_true(p->x_in == 8.0e-3 && p->m_fork == 0.3 && p->m_sleeve == 0.2);
  assert_true(p->alpha_c == 8 && p->beta == 45 && p->theta == 45);
  assert_true(p->R_c == 0.041 && p->R_sl == 0.05 && p->b == 0.0695 && p->a == 1.5e-4);
  assert_true(p->n_grooves == 3 && p->n_struts == 3 && p->k_spring == 80);
  assert_true(p->L_spring == 0.04 && p->L_spring0 == 0.045);
  assert_true(p->mu_sl == 0.08 && p->mu_ch == 0.08 && p->mu_solid == 0.09 && p->mu_v == 0.02);
  assert_true(p->S1 == 0.5 && p->S2 == 5 && p->mu_oil == 0.07221);
  assert_true(p->h0 == 1.0e-5 && p->h_min == 1.0e-6 && p->pitch == 10.0);
  assert_true(p->clearance == 1.2 && p->J_ring == 5.0e-5);
  assert_true(p->N_plates == 8 && p->mu_cd == 0.0315 && p->r1 == 0.0965 && p->r2 == 0.106);
  assert_true(p->r_m == 0.10125 && p->h_cd == 4.1e-4);
  assert_true(p->ratio[RC_GEAR_1] == 3.14 && p->ratio[RC_GEAR_2] == 2.23);
  assert_true(p->ratio[RC_GEAR_7] == 0.6 && p->ratio[RC_GEAR_R] == 4.04);
  assert_true(p->J_gear[RC_GEAR_3] == 0.0023 && p->J_gear[RC_GEAR_R] == 0.0009);
  assert_true(p->J_red[RC_SHAFT_ODD] == 0.105 && p->J_red[RC_SHAFT_EVEN] == 0.105);
  assert_int_equal(p->table_I.n, 7);
  assert_true(p->table_I.v[6] == 1.0 && p->table_p.v[2] == 0.75e5 && p->table_p.v[6] == 8.0e5);
  assert_int_equal(p->current_gear, RC_GEAR_3);
  assert_int_equal(p->target_gear, RC_GEAR_2);
  assert_int_equal(p->w_cc.n, 1);
  assert_true(p->w_cc.v[0] == 2000 * 2 * RC_PI / 60);
  assert_true(p->w_oc.v[0] == 1400 * 2 * RC_PI / 60);
  assert_true(p->dt == 1.0e-5 && p->t_max == 1.0 && p->trace_every == 10);
  /* defaults: r_e copies r2, controller gains from the table */
  assert_true(p->r_e == p->r2);
  for (int i = 0; i < RC_PARAM_COUNT; i++) {
    const rc_param_info *info = &rc_param_infos[i];
    double def = 0;
    if (t->set->origin.file[i] || info->type != RC_PT_REAL || !rc_units_number(info->def, &def))
      continue;
    if (rc_param_get(p, (rc_param_id)i, 0) != def) print_error("%s\n", info->path);
    assert_true(rc_param_get(p, (rc_param_id)i, 0) == def);
  }
  assert_int_equal(p->drag_model, RC_DRAG_LIU_SIMPLIFIED);
  assert_true(p->enforce_blocking && p->ring_turns_gear && !p->fly_desync);
}

/* every value carries its file and line */
static void test_thesis_origins(void **state) {
  rc_tmp *t = *state;
  assert_int_equal(rc_params_load(t->thesis, NULL, 0, t->set, &t->diag), RC_OK);
  assert_int_equal(t->set->n_files, 1);
  assert_string_equal(t->set->files[0], t->thesis);
  assert_string_equal(t->set->origin.file[RC_P_x_ring], t->thesis);
  assert_int_equal(t->set->origin.line[RC_P_x_ring], rc_line_of(t->thesis_text, "  x_ring:"));
  assert_int_equal(t->set->origin.line[RC_P_ratio], rc_line_of(t->thesis_text, "  ratio:"));
  assert_int_equal(t->set->origin.line[RC_P_dt], rc_line_of(t->thesis_text, "solver:"));
  assert_null(t->set->origin.file[RC_P_presync_Kp]);
  assert_null(t->set->origin.file[RC_P_r_e]);
}

/* values not in the thesis carry an "assumed" comment on their line */
static void test_thesis_assumed(void **state) {
  rc_tmp *t = *state;
  static const char *const keys[] = {
      "  I_max:",  "  table_I:",  "  table_p:", "  n_struts:",   "  y_max:", "  clearance:",
      "  J_ring:", "  F_fric_c:", "  c_visc:",  "  delta_sync:", NULL};
  for (int i = 0; keys[i]; i++) {
    const char *at = strstr(t->thesis_text, keys[i]);
    assert_non_null(at);
    const char *end = strchr(at, '\n');
    char line[300];
    snprintf(line, sizeof line, "%.*s", (int)(end - at), at);
    assert_has(line, "assumed");
  }
  assert_has(t->thesis_text, "Table 2 gives no ring inertia");
  assert_has(t->thesis_text, "no detent groove depth");
  assert_has(t->thesis_text, "no sleeve friction");
  assert_null(strstr(t->thesis_text, "\ncontroller:")); /* the gains are the table's */
}

/* the table's thesis value of every required key is what thesis.yaml gives */
static void test_thesis_matches_table(void **state) {
  rc_tmp *t = *state;
  const char *sets[RC_PARAM_COUNT];
  static char buf[RC_PARAM_COUNT][256];
  int n = 0;
  rc_params thesis;
  assert_int_equal(rc_params_load(t->thesis, NULL, 0, t->set, &t->diag), RC_OK);
  thesis = t->set->p;
  for (int i = 0; i < RC_PARAM_COUNT; i++) {
    if (!(rc_param_infos[i].flags & RC_REQ)) continue;
    snprintf(buf[n], sizeof buf[n], "%s=%s", rc_param_infos[i].path, rc_param_infos[i].def);
    sets[n] = buf[n];
    n++;
  }
  rc_status st = rc_tmp_load(t, "empty.yaml", "", sets, n);
  if (st != RC_OK) print_error("%s\n", t->diag.msg);
  assert_int_equal(st, RC_OK);
  for (int i = 0; i < RC_PARAM_COUNT; i++)
    for (int e = 0; e < RC_GEAR_COUNT_; e++) {
      double a = rc_param_get(&thesis, (rc_param_id)i, e),
             b = rc_param_get(&t->set->p, (rc_param_id)i, e);
      if (!(a == b || (isnan(a) && isnan(b))))
        print_error("%s[%d]: thesis.yaml %.17g, table %.17g\n", rc_param_infos[i].path, e, a, b);
      assert_true(a == b || (isnan(a) && isnan(b)));
    }
  assert_memory_equal(&thesis, &t->set->p, sizeof thesis);
}

/* two loads of the same content are identical bytes */
static void test_loads_compare_equal(void **state) {
  rc_tmp *t = *state;
  rc_param_set *other = calloc(1, sizeof *other);
  assert_non_null(other);
  memset(other, 0xa5, sizeof *other);
  assert_int_equal(rc_params_load(t->thesis, NULL, 0, t->set, &t->diag), RC_OK);
  assert_int_equal(rc_params_load(t->thesis, NULL, 0, other, &t->diag), RC_OK);
  assert_memory_equal(&t->set->p, &other->p, sizeof other->p);
  free(other);
}

/* ---- keys ---- */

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

static void test_duplicate_key(void **state) {
  rc_tmp *t = *state;
  thesis_fails(t, "solver:\n  dt: 1e-5\n  dt: 2e-5\n", RC_ERR_KEY, 4, "solver.dt",
               "duplicate key (first given at line 3)");
  thesis_fails(t, "gearbox:\n  ratio: {2: 2.2,\n    2: 2.3}\n", RC_ERR_KEY, 4, "gearbox.ratio.2",
               "duplicate key");
  thesis_fails(t, "solver: {}\nsolver: {}\n", RC_ERR_KEY, 3, "solver", "duplicate key");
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

/* ---- syntax and values ---- */

static void test_syntax_error(void **state) {
  rc_tmp *t = *state;
  char where[PATH_MAX + 64];
  assert_int_equal(rc_tmp_load(t, "bad.yaml", "solver:\n  dt: [1, 2\n  t_max: 1\n", NULL, 0),
                   RC_ERR_SYNTAX);
  snprintf(where, sizeof where, "%s/bad.yaml:3:", t->dir);
  assert_starts(t->diag.msg, where);
  assert_has(t->diag.msg, "YAML syntax error");
  assert_int_equal(rc_tmp_load(t, "bad2.yaml", "solver:\n  dt: 1\n   t_max: 2\n", NULL, 0),
                   RC_ERR_SYNTAX);
  snprintf(where, sizeof where, "%s/bad2.yaml:3:", t->dir);
  assert_starts(t->diag.msg, where);
  assert_int_equal(rc_tmp_load(t, "two.yaml", "solver: {}\n---\nsolver: {}\n", NULL, 0),
                   RC_ERR_SYNTAX);
  assert_has(t->diag.msg, "more than one YAML document");
  assert_int_equal(rc_tmp_load(t, "list.yaml", "- 1\n- 2\n", NULL, 0), RC_ERR_VALUE);
  snprintf(where, sizeof where, "%s/list.yaml:1: the file is not a mapping", t->dir);
  assert_starts(t->diag.msg, where);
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

/* ---- ranges ---- */

static void test_out_of_range(void **state) {
  rc_tmp *t = *state;
  /* open lower bound */
  thesis_fails(t, "synchronizer:\n  m_fork: -0.3 kg\n", RC_ERR_RANGE, 3, "synchronizer.m_fork",
               "-0.3 kg is out of range; expected > 0 kg");
  thesis_fails(t, "synchronizer:\n  m_fork: 0\n", RC_ERR_RANGE, 3, "synchronizer.m_fork",
               "0 kg is out of range; expected > 0 kg");
  /* closed lower bound: 0 is allowed */
  thesis_fails(t, "synchronizer:\n  a: -1e-4\n", RC_ERR_RANGE, 3, "synchronizer.a",
               "expected >= 0 m");
  assert_int_equal(rc_tmp_load_thesis(t, "ok.yaml", "synchronizer:\n  a: 0\n", NULL, 0), RC_OK);
  /* open upper bound */
  thesis_fails(t, "synchronizer:\n  alpha_c: 90\n", RC_ERR_RANGE, 3, "synchronizer.alpha_c",
               "90 deg is out of range; expected < 90 deg");
  assert_int_equal(rc_tmp_load_thesis(t, "ok2.yaml", "synchronizer:\n  theta: 0\n", NULL, 0),
                   RC_OK);
  /* closed upper bound: the bound itself is allowed */
  thesis_fails(t, "solver:\n  dt: 1.1 ms\n", RC_ERR_RANGE, 3, "solver.dt", "expected <= 0.001 s");
  assert_int_equal(rc_tmp_load_thesis(t, "ok3.yaml",
                                      "solver:\n  dt: 1e-3\n  t_max: 0.1\n"
                                      "controller:\n  ctrl_dt: 1e-3\n",
                                      NULL, 0),
                   RC_OK);
  /* dimensionless and integers */
  thesis_fails(t, "synchronizer:\n  n_struts: 0\n", RC_ERR_RANGE, 3, "synchronizer.n_struts",
               "0 is out of range; expected >= 1");
  /* elements of lists, maps and signals */
  thesis_fails(t, "actuator:\n  table_p: [0, -1, 2, 3, 4, 5, 6]\n", RC_ERR_RANGE, 3,
               "actuator.table_p[1]", "-1 Pa is out of range");
  thesis_fails(t, "gearbox:\n  ratio: {2: 0}\n", RC_ERR_RANGE, 3, "gearbox.ratio.2",
               "expected > 0");
  thesis_fails(t, "gearbox:\n  J_red: {even: -1}\n", RC_ERR_RANGE, 3, "gearbox.J_red.even",
               "expected >= 0 kg m^2");
  thesis_fails(t, "scenario:\n  w_cc: {t: [0, 1], v: [0, 2e5]}\n", RC_ERR_RANGE, 3,
               "scenario.w_cc.v[1]", "expected <= 100000 rad/s");
  thesis_fails(t, "scenario:\n  w_oc: -2e5\n", RC_ERR_RANGE, 3, "scenario.w_oc",
               "expected >= -100000 rad/s");
}

/* ---- missing keys ---- */

static void test_missing_required(void **state) {
  rc_tmp *t = *state;
  char where[PATH_MAX + 100];
  char *text = rc_replace_line(t->thesis_text, "  x_ring:", NULL);
  assert_int_equal(rc_tmp_load(t, "m.yaml", text, NULL, 0), RC_ERR_MISSING);
  assert_starts(t->diag.msg, rc_where(t, "m.yaml", rc_line_of(text, "synchronizer:"),
                                      "synchronizer.x_ring", where, sizeof where));
  assert_has(t->diag.msg, "missing required key synchronizer.x_ring (thesis value 2.5e-3 m)");
  free(text);
  /* part of a required map */
  text = rc_replace_line(t->thesis_text, "  ratio:", "  ratio: {1: 3.14, 2: 2.23}\n");
  assert_int_equal(rc_tmp_load(t, "m2.yaml", text, NULL, 0), RC_ERR_MISSING);
  assert_starts(t->diag.msg, rc_where(t, "m2.yaml", rc_line_of(text, "gearbox:"), "gearbox.ratio",
                                      where, sizeof where));
  assert_has(t->diag.msg, "missing required key gearbox.ratio.3");
  free(text);
  /* no section at all: line 1; the other missing keys are counted */
  assert_int_equal(rc_tmp_load(t, "m3.yaml", "solver: {dt: 1e-5}\n", NULL, 0), RC_ERR_MISSING);
  assert_starts(t->diag.msg, rc_where(t, "m3.yaml", 1, "actuator.A_piston", where, sizeof where));
  assert_has(t->diag.msg, "missing required key actuator.A_piston (thesis value 7.0e-4 m^2)");
  assert_has(t->diag.msg, "more: actuator.p_max, actuator.table_I");
  /* an override can give a required key */
  text = rc_replace_line(t->thesis_text, "  x_ring:", NULL);
  assert_int_equal(rc_tmp_load(t, "m4.yaml", text, RC_OVERRIDES("synchronizer.x_ring=2.5 mm")),
                   RC_OK);
  assert_true(t->set->p.x_ring == 2.5e-3);
  free(text);
}

/* ---- base chain and overrides ---- */

static void test_base_chain_order(void **state) {
  rc_tmp *t = *state;
  char text[PATH_MAX + 200];
  snprintf(text, sizeof text, "base: %s\nsynchronizer:\n  m_fork: 0.4\n  m_sleeve: 0.25\n",
           t->thesis);
  const char *grand = rc_tmp_write(t, "grand.yaml", text);
  rc_tmp_write(t, "sub/parent.yaml",
               "base: ../grand.yaml\nsynchronizer:\n  m_sleeve: 0.26\n  J_ring: 6e-5\n");
  const char *child = rc_tmp_write(t, "sub/child.yaml",
                                   "# the child\nbase: parent.yaml\nsynchronizer:\n  J_ring: 7e-5\n"
                                   "gearbox:\n  ratio: {2: 2.5}\n");
  rc_status st = rc_params_load(
      child, RC_OVERRIDES("synchronizer.k_spring=90", "synchronizer.k_spring=95 N/m"), t->set,
      &t->diag);
  if (st != RC_OK) print_error("%s\n", t->diag.msg);
  assert_int_equal(st, RC_OK);
  const rc_param_set *s = t->set;
  assert_int_equal(s->n_files, 4);
  assert_string_equal(s->files[0], child);
  assert_has(s->files[1], "sub/parent.yaml");
  assert_has(s->files[2], "sub/../grand.yaml");
  assert_string_equal(s->files[3], t->thesis);
  assert_true(s->p.m_fork == 0.4 && s->p.m_sleeve == 0.26 && s->p.J_ring == 7e-5);
  assert_true(s->p.k_spring == 95 && s->p.x_ring == 2.5e-3);
  /* a partial map on top of the base */
  assert_true(s->p.ratio[RC_GEAR_2] == 2.5 && s->p.ratio[RC_GEAR_3] == 1.41);
  assert_string_equal(s->origin.file[RC_P_J_ring], child);
  assert_int_equal(s->origin.line[RC_P_J_ring], 4);
  assert_string_equal(s->origin.file[RC_P_m_sleeve], s->files[1]);
  assert_string_equal(s->origin.file[RC_P_m_fork], s->files[2]);
  assert_string_equal(s->origin.file[RC_P_x_ring], t->thesis);
  assert_string_equal(s->origin.file[RC_P_k_spring], "--set");
  assert_int_equal(s->origin.line[RC_P_k_spring], 0);
  (void)grand;
}

static void test_base_errors(void **state) {
  rc_tmp *t = *state;
  char where[PATH_MAX + 100];
  /* a cycle */
  rc_tmp_write(t, "a.yaml", "base: b.yaml\n");
  rc_tmp_write(t, "b.yaml", "solver: {}\nbase: a.yaml\n");
  assert_int_equal(rc_params_load(t->paths[t->n - 2], NULL, 0, t->set, &t->diag), RC_ERR_VALUE);
  assert_starts(t->diag.msg, rc_where(t, "b.yaml", 2, "base", where, sizeof where));
  assert_has(t->diag.msg, "a cycle");
  /* a missing base */
  load_fails(t, "solver: {}\nbase: nowhere.yaml\n", RC_ERR_IO, 2, "base", "nowhere.yaml");
  /* a chain longer than 8 files */
  for (int i = 0; i < 9; i++) {
    char name[32], text[64];
    snprintf(name, sizeof name, "c%d.yaml", i);
    snprintf(text, sizeof text, "base: c%d.yaml\n", i + 1);
    rc_tmp_write(t, name, text);
  }
  rc_tmp_write(t, "c9.yaml", "solver: {}\n");
  char first[PATH_MAX];
  snprintf(first, sizeof first, "%s/c0.yaml", t->dir);
  assert_int_equal(rc_params_load(first, NULL, 0, t->set, &t->diag), RC_ERR_VALUE);
  assert_starts(t->diag.msg, rc_where(t, "c7.yaml", 1, "base", where, sizeof where));
  assert_has(t->diag.msg, "longer than 8 files");
  /* a chain of exactly 8 files is fine as far as the chain goes */
  snprintf(first, sizeof first, "%s/c2.yaml", t->dir);
  assert_int_equal(rc_params_load(first, NULL, 0, t->set, &t->diag), RC_ERR_MISSING);
  assert_int_equal(t->set->n_files, 8);
  /* a file that does not exist */
  assert_int_equal(rc_params_load("/nonexistent/x.yaml", NULL, 0, t->set, &t->diag), RC_ERR_IO);
  assert_starts(t->diag.msg, "/nonexistent/x.yaml: cannot open");
  /* base must name a file */
  load_fails(t, "base: [a, b]\n", RC_ERR_VALUE, 1, "base", "not a file name");
}

/* the limits checked before libyaml: nesting, file size, keys per mapping; a
 * directory as the file or as base: */
static void test_input_limits(void **state) {
  rc_tmp *t = *state;
  char text[8192], where[PATH_MAX + 100];
  size_t n = 0;
  /* 65 open flow collections below solver: (one block level) at line 2 */
  n = (size_t)snprintf(text, sizeof text, "# deep\nsolver: ");
  for (int i = 0; i < RC_NEST_MAX; i++) text[n++] = '[';
  text[n] = '\0';
  assert_int_equal(rc_tmp_load(t, "deep.yaml", text, NULL, 0), RC_ERR_SYNTAX);
  snprintf(where, sizeof where, "%s/deep.yaml:2: nested deeper than 64 levels; expected", t->dir);
  assert_starts(t->diag.msg, where);
  /* 64 levels in all are not refused for their depth (but are no solver values) */
  text[n - 1] = '\0';
  assert_int_not_equal(rc_tmp_load(t, "deep63.yaml", text, NULL, 0), RC_OK);
  assert_true(strstr(t->diag.msg, "nested deeper") == NULL);
  /* 65 block levels: a: under a: under a: ..., the 65th at line 65 */
  n = 0;
  for (int i = 0; i < RC_NEST_MAX + 1; i++)
    n += (size_t)snprintf(text + n, sizeof text - n, "%*sa:\n", i, "");
  assert_int_equal(rc_tmp_load(t, "block.yaml", text, NULL, 0), RC_ERR_SYNTAX);
  snprintf(where, sizeof where, "%s/block.yaml:65: nested deeper than 64", t->dir);
  assert_starts(t->diag.msg, where);
  /* "- " entries nest too: 65 of them on one line */
  n = (size_t)snprintf(text, sizeof text, "solver:\n  ");
  for (int i = 0; i < RC_NEST_MAX; i++) n += (size_t)snprintf(text + n, sizeof text - n, "- ");
  snprintf(text + n, sizeof text - n, "x\n");
  assert_int_equal(rc_tmp_load(t, "dash.yaml", text, NULL, 0), RC_ERR_SYNTAX);
  snprintf(where, sizeof where, "%s/dash.yaml:2: nested deeper", t->dir);
  assert_starts(t->diag.msg, where);
  /* brackets in comments, quoted strings and plain scalars do not count */
  n = (size_t)snprintf(text, sizeof text, "base: %s\n# ", t->thesis);
  for (int i = 0; i < 100; i++) text[n++] = '[';
  n += (size_t)snprintf(text + n, sizeof text - n, "\nsolver:\n  dt: 1.0e-5 # {{{{{{{{{{{{\n  \"");
  for (int i = 0; i < 100; i++) text[n++] = '{';
  snprintf(text + n, sizeof text - n, "\": 1\n");
  assert_int_equal(rc_tmp_load(t, "quoted.yaml", text, NULL, 0), RC_ERR_KEY);
  assert_has(t->diag.msg, "unknown key");
  assert_true(strstr(t->diag.msg, "nested deeper") == NULL);
  /* a file larger than 1 MiB: comments */
  char *big = malloc(RC_FILE_BYTES_MAX + 64);
  assert_non_null(big);
  n = (size_t)snprintf(big, 64, "solver: {}\n");
  while (n <= RC_FILE_BYTES_MAX) n += (size_t)snprintf(big + n, 64, "# padding padding\n");
  assert_int_equal(rc_tmp_load(t, "big.yaml", big, NULL, 0), RC_ERR_VALUE);
  snprintf(where, sizeof where, "%s/big.yaml: the file is larger than 1048576 bytes", t->dir);
  assert_starts(t->diag.msg, where);
  /* 1001 keys in one mapping, named at the mapping's first line */
  n = (size_t)snprintf(big, 64, "# wide\nsolver:\n");
  for (int i = 0; i <= RC_MAPPING_KEYS_MAX; i++)
    n += (size_t)snprintf(big + n, 64, "  k%d: 1\n", i);
  load_fails(t, big, RC_ERR_KEY, 3, "solver", "1001 keys in one mapping; expected at most 1000");
  /* a --set value: the same depth and size limits */
  n = (size_t)snprintf(big, 64, "solver.dt=");
  for (int i = 0; i < RC_NEST_MAX + 1; i++) big[n++] = '[';
  big[n] = '\0';
  assert_int_equal(rc_params_load(t->thesis, RC_OVERRIDES(big), t->set, &t->diag), RC_ERR_SYNTAX);
  assert_starts(t->diag.msg, "--set solver.dt=[[[");
  assert_has(t->diag.msg, ": solver.dt: nested deeper than 64 levels");
  n = (size_t)snprintf(big, 64, "solver.dt=");
  memset(big + n, ' ', RC_FILE_BYTES_MAX);
  snprintf(big + n + RC_FILE_BYTES_MAX, 8, "1e-5");
  assert_int_equal(rc_params_load(t->thesis, RC_OVERRIDES(big), t->set, &t->diag), RC_ERR_VALUE);
  assert_has(t->diag.msg, "solver.dt: the value is 1048580 bytes long; expected at most 1048576");
  free(big);
  /* a directory as the file, and as base: */
  assert_int_equal(rc_params_load(t->dir, NULL, 0, t->set, &t->diag), RC_ERR_IO);
  snprintf(where, sizeof where, "%s: is a directory; expected a parameter file", t->dir);
  assert_starts(t->diag.msg, where);
  load_fails(t, "solver: {}\nbase: .\n", RC_ERR_IO, 2, "base", "is a directory; expected a parameter file");
}

/* --set for a scalar, a map element, a list, a signal, unit strings */
static void test_overrides(void **state) {
  rc_tmp *t = *state;
  rc_status st = rc_params_load(
      t->thesis,
      RC_OVERRIDES("synchronizer.x_ring=2.4e-3", "gearbox.ratio.2=2.3",
                   "gearbox.J_red.odd=0.1 kg m^2", "actuator.table_I=[0, 0.5, 1]",
                   "actuator.table_p=[0, 4 bar, 8 bar]",
                   "scenario.w_cc={t: [0, 0.1], v: [200, 210]}", "synchronizer.pitch=10 mm",
                   " synchronizer.clearance = 1.2 mm", "scenario.target_gear=R",
                   "clutch_drag.model=full", "synchronizer.fly_desync=true"),
      t->set, &t->diag);
  if (st != RC_OK) print_error("%s\n", t->diag.msg);
  assert_int_equal(st, RC_OK);
  const rc_params *p = &t->set->p;
  assert_true(p->x_ring == 2.4e-3);
  assert_true(p->ratio[RC_GEAR_2] == 2.3 && p->ratio[RC_GEAR_3] == 1.41);
  assert_true(p->J_red[RC_SHAFT_ODD] == 0.1 && p->J_red[RC_SHAFT_EVEN] == 0.105);
  assert_int_equal(p->table_I.n, 3);
  assert_true(p->table_I.v[1] == 0.5 && p->table_p.v[1] == 4e5 && p->table_I.v[3] == 0);
  assert_int_equal(p->w_cc.n, 2);
  assert_true(p->w_cc.t[1] == 0.1 && p->w_cc.v[0] == 200 && p->w_cc.v[1] == 210);
  assert_true(p->pitch == 10.0 && p->clearance == 1.2);
  assert_int_equal(p->target_gear, RC_GEAR_R);
  assert_int_equal(p->drag_model, RC_DRAG_FULL);
  assert_true(p->fly_desync);
  assert_string_equal(t->set->origin.file[RC_P_ratio], "--set");
  /* the same on an already loaded set */
  assert_int_equal(rc_params_override(t->set, "synchronizer.pitch=1 cm", &t->diag), RC_OK);
  assert_true(t->set->p.pitch == 10.0);
  assert_int_equal(rc_params_override(t->set, "scenario.w_oc=1500 rpm", &t->diag), RC_OK);
  assert_true(t->set->p.w_oc.n == 1 && t->set->p.w_oc.v[0] == 1500 * 2 * RC_PI / 60);
  assert_int_equal(rc_params_validate(t->set, &t->diag), RC_OK);
}

static void test_override_errors(void **state) {
  rc_tmp *t = *state;
  rc_param_set *s = t->set;
  rc_diag *d = &t->diag;
  assert_int_equal(rc_params_load(t->thesis, RC_OVERRIDES("synchronizer.x_rng=1"), s, d),
                   RC_ERR_KEY);
  assert_starts(d->msg, "--set synchronizer.x_rng=1: synchronizer.x_rng: unknown key");
  assert_has(d->msg, "did you mean synchronizer.x_ring");
  /* a failed override leaves the loaded value as it was */
  assert_int_equal(rc_params_load(t->thesis, NULL, 0, s, d), RC_OK);
  rc_params before = s->p;
  assert_int_equal(rc_params_override(s, "scenario.w_cc={t: [0, 1]}", d), RC_ERR_VALUE);
  assert_int_equal(rc_params_override(s, "actuator.table_I=[0, 1, x]", d), RC_ERR_VALUE);
  assert_int_equal(rc_params_override(s, "synchronizer.fly_desync=maybe", d), RC_ERR_VALUE);
  assert_int_equal(rc_params_override(s, "gearbox.ratio.2=abc", d), RC_ERR_VALUE);
  assert_memory_equal(&before, &s->p, sizeof before);
  assert_int_equal(rc_params_override(s, "x_ring=1", d), RC_ERR_KEY);
  assert_has(d->msg, "did you mean synchronizer.x_ring");
  assert_int_equal(rc_params_override(s, "gearbox.ratio.9=1", d), RC_ERR_KEY);
  assert_int_equal(rc_params_override(s, "gearbox.ratio.0=1", d), RC_ERR_KEY);
  assert_int_equal(rc_params_override(s, "synchronizer.x_ring", d), RC_ERR_USAGE);
  assert_starts(d->msg, "--set synchronizer.x_ring: not an assignment");
  assert_int_equal(rc_params_override(s, "synchronizer.x_ring=", d), RC_ERR_VALUE);
  assert_has(d->msg, "missing value");
  assert_int_equal(rc_params_override(s, "synchronizer.x_ring=abc", d), RC_ERR_VALUE);
  assert_starts(d->msg,
                "--set synchronizer.x_ring=abc: synchronizer.x_ring: \"abc\" is not a number");
  assert_int_equal(rc_params_override(s, "synchronizer.x_ring=[1, 2", d), RC_ERR_SYNTAX);
  assert_starts(d->msg, "--set synchronizer.x_ring=[1, 2: synchronizer.x_ring: YAML syntax error");
  assert_int_equal(rc_params_override(s, "gearbox.ratio.2=2 bar", d), RC_ERR_UNIT);
  assert_starts(d->msg, "--set gearbox.ratio.2=2 bar: gearbox.ratio.2: a unit");
  /* a value out of range from --set */
  assert_int_equal(rc_params_load(t->thesis, RC_OVERRIDES("synchronizer.x_ring=-1 mm"), s, d),
                   RC_ERR_RANGE);
  assert_starts(d->msg,
                "--set synchronizer.x_ring=...: synchronizer.x_ring: -0.001 m is out of range; "
                "expected > 0 m");
}

/* a default "=clutch_drag.r2" follows the effective r2 */
static void test_default_copy(void **state) {
  rc_tmp *t = *state;
  assert_int_equal(rc_params_load(t->thesis, RC_OVERRIDES("clutch_drag.r2=0.11"), t->set, &t->diag),
                   RC_OK);
  assert_true(t->set->p.r_e == 0.11);
  assert_null(t->set->origin.file[RC_P_r_e]);
  assert_int_equal(
      rc_tmp_load_thesis(t, "re.yaml", "clutch_drag:\n  r2: 0.12\n  r_e: 0.1\n", NULL, 0), RC_OK);
  assert_true(t->set->p.r_e == 0.1 && t->set->p.r2 == 0.12);
  assert_int_equal(rc_tmp_load_thesis(t, "re2.yaml", "clutch_drag:\n  r2: 0.12\n", NULL, 0), RC_OK);
  assert_true(t->set->p.r_e == 0.12);
}

/* --set values in units, in a flow mapping with per-element units */
static void test_override_signal_units(void **state) {
  rc_tmp *t = *state;
  assert_int_equal(
      rc_params_load(
          t->thesis,
          RC_OVERRIDES("scenario.w_cc={t: [0, 10 ms, 0.1 s], v: [2000 rpm, 2100 rpm, 220]}"),
          t->set, &t->diag),
      RC_OK);
  const rc_signal *w = &t->set->p.w_cc;
  assert_int_equal(w->n, 3);
  assert_true(w->t[1] == 0.01 && w->t[2] == 0.1);
  assert_true(w->v[0] == 2000 * 2 * RC_PI / 60 && w->v[2] == 220);
}

static int setup(void **state) { return rc_tmp_setup(state); }
static int teardown(void **state) { return rc_tmp_teardown(state); }

#define T(f) cmocka_unit_test_setup_teardown(f, setup, teardown)

int main(void) {
  const struct CMUnitTest tests[] = {
      T(test_thesis_values),         T(test_thesis_assumed),
      T(test_thesis_origins),        T(test_thesis_matches_table),
      T(test_loads_compare_equal),   T(test_unknown_key),
      T(test_duplicate_key),         T(test_later_sections_skipped),
      T(test_syntax_error),          T(test_bad_unit),
      T(test_malformed_value),       T(test_model_off),
      T(test_bool_spellings),        T(test_out_of_range),
      T(test_missing_required),      T(test_base_chain_order),
      T(test_base_errors),           T(test_overrides),
      T(test_override_errors),       T(test_default_copy),
      T(test_override_signal_units), T(test_input_limits),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

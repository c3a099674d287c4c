/* test_yaml.c - loading a parameter set (params/rc_yaml.c): thesis.yaml, the
 * parameter origins, validation after the load, missing required keys, --set
 * overrides and defaults, each error with its file:line: key message. */
#include <string.h>

#include "params/rc_params.h"
#include "params/rc_units.h"
#include "rc_test_files.h"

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
  thesis_fails(t, "scenario:\n  w_cc: {t: [0, 1], v: [0, 2e5 rad/s]}\n", RC_ERR_RANGE, 3,
               "scenario.w_cc.v[1]", "expected <= 100000 rad/s");
  thesis_fails(t, "scenario:\n  w_oc: -2e5 rad/s\n", RC_ERR_RANGE, 3, "scenario.w_oc",
               "expected >= -100000 rad/s");
}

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
      T(test_thesis_values),
      T(test_thesis_assumed),
      T(test_thesis_origins),
      T(test_thesis_matches_table),
      T(test_loads_compare_equal),
      T(test_out_of_range),
      T(test_missing_required),
      T(test_overrides),
      T(test_override_errors),
      T(test_default_copy),
      T(test_override_signal_units),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

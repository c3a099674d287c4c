/* test_params.c - the parameter table as data (params/rc_params.c): lookup,
 * access, the cross-field checks with their file:line: key messages, the dump
 * round trip and the Markdown reference. */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "params/rc_params.h"
#include "params/rc_params_internal.h"
#include "params/rc_spread.h"
#include "params/rc_units.h"
#include "rc_test_files.h"

/* load "base: thesis.yaml" + more as bad.yaml, expect status with the message
 * starting at bad.yaml:line: key: and containing needle */
static void check_fails(rc_tmp *t, const char *more, rc_status want, int line, const char *key,
                        const char *needle) {
  char where[PATH_MAX + 300];
  rc_status st = rc_tmp_load_thesis(t, "bad.yaml", more, NULL, 0);
  if (st != want) print_error("status %d (%s), wanted %d\n", st, t->diag.msg, want);
  assert_int_equal(st, want);
  assert_starts(t->diag.msg, rc_where(t, "bad.yaml", line, key, where, sizeof where));
  assert_has(t->diag.msg, needle);
}

static void check_passes(rc_tmp *t, const char *more) {
  rc_status st = rc_tmp_load_thesis(t, "good.yaml", more, NULL, 0);
  if (st != RC_OK) print_error("%s\n", t->diag.msg);
  assert_int_equal(st, RC_OK);
}

/* ---- the table ---- */

static void test_find(void **state) {
  (void)state;
  assert_int_equal(rc_param_find("synchronizer.x_ring"), RC_P_x_ring);
  assert_int_equal(rc_param_find("controller.presync.Kp"), RC_P_presync_Kp);
  assert_int_equal(rc_param_find("controller.ret.Ki"), RC_P_ret_Ki);
  assert_int_equal(rc_param_find("gearbox.ratio"), RC_P_ratio);
  assert_int_equal(rc_param_find("outcome.t_block"), RC_P_t_block);
  assert_int_equal(rc_param_find("x_ring"), -1);
  assert_int_equal(rc_param_find("synchronizer"), -1);
  assert_int_equal(rc_param_find("controller.presync.kp"), -1);
  assert_int_equal(rc_param_find(""), -1);
  assert_int_equal(rc_param_find(NULL), -1);
  for (int i = 0; i < RC_PARAM_COUNT; i++)
    assert_int_equal(rc_param_find(rc_param_infos[i].path), i);
}

/* every row: a known unit, a default, a sane range, names for the enum types */
static void test_infos(void **state) {
  (void)state;
  for (int i = 0; i < RC_PARAM_COUNT; i++) {
    const rc_param_info *info = &rc_param_infos[i];
    char path[256];
    snprintf(path, sizeof path, "%s.%s", info->section, info->key);
    assert_string_equal(info->path, path);
    assert_true(rc_units_known(info->unit));
    assert_true(info->def && info->def[0]);
    assert_true(info->lo <= info->hi);
    assert_true(info->offset < sizeof(rc_params));
    assert_true(info->help && info->help[0]);
    bool named = info->type >= RC_PT_ENUM_DRAG && info->type <= RC_PT_GEAR;
    assert_int_equal(info->names != NULL, named);
  }
  assert_int_equal(rc_param_infos[RC_P_pitch].offset, offsetof(rc_params, pitch));
  assert_int_equal(rc_param_infos[RC_P_w_cc].offset, offsetof(rc_params, w_cc));
  assert_ptr_equal(rc_param_infos[RC_P_drag_model].names, rc_drag_model_names);
  assert_ptr_equal(rc_param_infos[RC_P_inertia_reflection].names, rc_reflection_names);
  assert_ptr_equal(rc_param_infos[RC_P_command].names, rc_command_names);
  assert_ptr_equal(rc_param_infos[RC_P_mode].names, rc_mode_names);
  assert_ptr_equal(rc_param_infos[RC_P_start].names, rc_start_names);
  assert_ptr_equal(rc_param_infos[RC_P_target_gear].names, rc_gear_names);
  assert_string_equal(rc_param_infos[RC_P_r_e].def, "=clutch_drag.r2");
}

/* the type interface: every type has every operation but the range check of a
 * bool; each field fits its type's size without overlapping the next one; the
 * map types name their elements and their complete mask is every element */
static void test_type_interface(void **state) {
  (void)state;
  for (int t = 0; t < RC_PT_COUNT; t++) {
    const rc_param_type_ops *ops = &rc_param_types[t];
    assert_non_null(ops->doc_name);
    assert_non_null(ops->noun);
    assert_true(ops->size > 0);
    assert_true(ops->get && ops->set && ops->range && ops->label && ops->dump && ops->comment);
    assert_true(ops->doc_range && ops->parse && ops->spreadable);
    assert_int_equal(ops->check == NULL, t == RC_PT_BOOL);
    assert_int_equal(ops->elements != NULL, t == RC_PT_GEARMAP || t == RC_PT_SHAFTMAP);
  }
  assert_ptr_equal(rc_param_types[RC_PT_GEARMAP].elements, rc_gear_names);
  assert_int_equal(rc_param_types[RC_PT_GEARMAP].first, 1);
  assert_int_equal(rc_param_types[RC_PT_GEARMAP].full_mask, 0x1FEu); /* 1..7 and R, not 0 */
  assert_int_equal(rc_param_types[RC_PT_SHAFTMAP].full_mask, 0x3u);
  assert_int_equal(rc_param_types[RC_PT_GEAR].first, 1);
  assert_int_equal(rc_param_types[RC_PT_REAL].size, sizeof(double));
  assert_int_equal(rc_param_types[RC_PT_SIGNAL].size, sizeof(rc_signal));
  /* fields in table order do not overlap (rc_params is generated in that order) */
  for (int i = 0; i < RC_PARAM_COUNT; i++) {
    size_t end = rc_param_infos[i].offset + rc_param_types[rc_param_infos[i].type].size;
    size_t next = i + 1 < RC_PARAM_COUNT ? rc_param_infos[i + 1].offset : sizeof(rc_params);
    assert_true(end <= next);
  }
}

static void test_get_set(void **state) {
  rc_tmp *t = *state;
  assert_int_equal(rc_params_load(t->thesis, NULL, 0, t->set, &t->diag), RC_OK);
  rc_params *p = &t->set->p;
  assert_true(rc_param_get(p, RC_P_x_ring, 0) == 2.5e-3);
  assert_true(rc_param_get(p, RC_P_ratio, RC_GEAR_R) == 4.04);
  assert_true(rc_param_get(p, RC_P_J_red, RC_SHAFT_EVEN) == 0.105);
  assert_true(rc_param_get(p, RC_P_table_p, 6) == 8e5);
  assert_true(rc_param_get(p, RC_P_w_cc, 0) == p->w_cc.v[0]);
  assert_true(rc_param_get(p, RC_P_n_struts, 0) == 3);
  assert_true(rc_param_get(p, RC_P_enforce_blocking, 0) == 1);
  assert_true(rc_param_get(p, RC_P_target_gear, 0) == RC_GEAR_2);
  assert_true(isnan(rc_param_get(p, RC_P_ratio, RC_GEAR_COUNT_)));
  assert_true(isnan(rc_param_get(p, RC_PARAM_COUNT, 0)));
  rc_param_set_value(p, RC_P_ratio, RC_GEAR_4, 1.1);
  rc_param_set_value(p, RC_P_J_red, RC_SHAFT_ODD, 0.2);
  rc_param_set_value(p, RC_P_n_struts, 0, 2.6);
  rc_param_set_value(p, RC_P_fly_desync, 0, 1);
  rc_param_set_value(p, RC_P_drag_model, 0, RC_DRAG_NONE);
  rc_param_set_value(p, RC_P_table_I, 3, 0.45);
  rc_param_set_value(p, RC_P_table_I, 7, 9.0); /* beyond n: ignored */
  assert_true(p->ratio[RC_GEAR_4] == 1.1 && p->J_red[RC_SHAFT_ODD] == 0.2);
  assert_int_equal(p->n_struts, 3);
  assert_true(p->fly_desync);
  assert_int_equal(p->drag_model, RC_DRAG_NONE);
  assert_true(p->table_I.v[3] == 0.45 && p->table_I.v[7] == 0 && p->table_I.n == 7);
  /* validation sees values set by hand */
  assert_int_equal(rc_params_validate(t->set, &t->diag), RC_OK);
  rc_param_set_value(p, RC_P_x_ring, 0, NAN);
  assert_int_equal(rc_params_validate(t->set, &t->diag), RC_ERR_RANGE);
  assert_has(t->diag.msg, "synchronizer.x_ring: nan m is out of range");
}

/* ---- cross-field checks ---- */

static void test_travel_order(void **state) {
  rc_tmp *t = *state;
  const char *rule = "expected x_ring < x_ring_free < x_gear < x_in";
  check_fails(t, "synchronizer:\n  x_ring_free: 2.0e-3\n", RC_ERR_GEOMETRY, 3,
              "synchronizer.x_ring_free",
              "x_ring_free = 0.002 m is not greater than x_ring = 0.0025 m");
  assert_has(t->diag.msg, rule);
  assert_has(t->diag.msg, t->thesis); /* where x_ring came from */
  check_fails(t, "synchronizer:\n  x_ring: 3.5e-3\n", RC_ERR_GEOMETRY, 3, "synchronizer.x_ring",
              "x_ring = 0.0035 m is not less than x_ring_free = 0.0035 m");
  check_fails(t, "synchronizer:\n  x_gear: 3.0e-3\n", RC_ERR_GEOMETRY, 3, "synchronizer.x_gear",
              "x_gear = 0.003 m is not greater than x_ring_free");
  check_fails(t, "synchronizer:\n  x_in: 4 mm\n", RC_ERR_GEOMETRY, 3, "synchronizer.x_in",
              "x_in = 0.004 m is not greater than x_gear = 0.004 m");
}

static void test_cone_checks(void **state) {
  rc_tmp *t = *state;
  check_fails(t, "synchronizer:\n  h_min: 2e-5\n", RC_ERR_GEOMETRY, 3, "synchronizer.h_min",
              "h_min = 2e-05 m is not less than or equal to h0 = 1e-05 m");
  assert_has(t->diag.msg, "expected h_min <= h0");
  check_passes(t, "synchronizer:\n  h_min: 1e-5\n");
  check_fails(t, "synchronizer:\n  S1: 5\n", RC_ERR_RANGE, 3, "synchronizer.S1",
              "S1 = 5 is not less than S2 = 5");
  assert_has(t->diag.msg, "expected S1 < S2");
  check_fails(t, "synchronizer:\n  y_max: 0.04\n", RC_ERR_GEOMETRY, 3, "synchronizer.y_max",
              "expected y_max < L_spring");
}

/* a length in m that breaks an order and is plausible only in mm asks for its
 * unit: Table 2's 1 um film (0.001 mm) written bare is 1 mm > h0 = 10 um; a
 * 0.5 mm detent travel is 0.5 m > L_spring = 40 mm; a 0.15 mm groove is 0.15 m,
 * 3 grooves wider than b = 69.5 mm; each is right as mm */
static void test_mm_hints(void **state) {
  rc_tmp *t = *state;
  check_fails(t, "synchronizer:\n  h_min: 0.001\n", RC_ERR_GEOMETRY, 3, "synchronizer.h_min",
              "h_min = 0.001 m is not less than or equal to h0 = 1e-05 m");
  assert_has(t->diag.msg, "expected h_min <= h0 (the film thins over P1); if you meant 0.001 "
                          "mm, write \"0.001 mm\" (1e-06 m)");
  check_passes(t, "synchronizer:\n  h_min: 0.001 mm\n");
  /* not when mm would not fix it (2 cm as mm is 20 um > 10 um) */
  check_fails(t, "synchronizer:\n  h_min: 0.02\n", RC_ERR_GEOMETRY, 3, "synchronizer.h_min",
              "expected h_min <= h0");
  assert_null(strstr(t->diag.msg, "if you meant"));
  /* nor for a value too small (h0 below the default h_min: no slip explains it) */
  check_fails(t, "synchronizer:\n  h0: 5e-7\n", RC_ERR_GEOMETRY, 3, "synchronizer.h0",
              "expected h_min <= h0");
  assert_null(strstr(t->diag.msg, "if you meant"));
  check_fails(t, "synchronizer:\n  y_max: 0.5\n", RC_ERR_GEOMETRY, 3, "synchronizer.y_max",
              "expected y_max < L_spring (the spring cannot be compressed to zero); if you "
              "meant 0.5 mm, write \"0.5 mm\" (0.0005 m)");
  check_passes(t, "synchronizer:\n  y_max: 0.5 mm\n");
  check_fails(t, "synchronizer:\n  a: 0.15\n", RC_ERR_GEOMETRY, 3, "synchronizer.a",
              "b - n_grooves*a/2 = 0.0695 m - 3*0.15 m/2 = -0.1555 m; expected b > "
              "n_grooves*a/2; if you meant 0.15 mm, write \"0.15 mm\" (0.00015 m)");
  check_passes(t, "synchronizer:\n  a: 0.15 mm\n");
}

static void test_clutch_radii(void **state) {
  rc_tmp *t = *state;
  const char *rule = "expected r1 < r2, r1 <= r_m <= r2 and r_e > r1";
  check_fails(t, "clutch_drag:\n  r1: 0.11\n", RC_ERR_GEOMETRY, 3, "clutch_drag.r1",
              "r1 = 0.11 m is not less than r2 = 0.106 m");
  assert_has(t->diag.msg, rule);
  check_fails(t, "clutch_drag:\n  r_m: 0.09\n", RC_ERR_GEOMETRY, 3, "clutch_drag.r_m",
              "r_m = 0.09 m is not greater than or equal to r1 = 0.0965 m");
  check_fails(t, "clutch_drag:\n  r_m: 0.2\n", RC_ERR_GEOMETRY, 3, "clutch_drag.r_m",
              "r_m = 0.2 m is not less than or equal to r2");
  check_passes(t, "clutch_drag:\n  r_m: 0.0965\n");
  check_fails(t, "clutch_drag:\n  r_e: 0.09\n", RC_ERR_GEOMETRY, 3, "clutch_drag.r_e",
              "r_e = 0.09 m is not greater than r1 = 0.0965 m");
}

static void test_valve_table(void **state) {
  rc_tmp *t = *state;
  check_fails(t, "actuator:\n  table_I: [0, 1]\n", RC_ERR_VALUE, 3, "actuator.table_I",
              "table_I has 2 points but table_p");
  assert_has(t->diag.msg, "has 7; expected one pressure for each current point");
  check_fails(t, "actuator:\n  table_I: [0, 0.2, 0.2, 0.4, 0.6, 0.8, 1.0]\n", RC_ERR_VALUE, 3,
              "actuator.table_I[2]", "expected strictly increasing currents");
  check_fails(t, "actuator:\n  table_I: [-0.1, 0.1, 0.2, 0.4, 0.6, 0.8, 1.0]\n", RC_ERR_RANGE, 3,
              "actuator.table_I[0]", "-0.1 A is out of range; expected >= 0 A");
  check_passes(t, "actuator:\n  table_I: [0, 1]\n  table_p: [0, 8 bar]\n");
}

static void test_current_limits(void **state) {
  rc_tmp *t = *state;
  check_fails(t, "controller:\n  sync:\n    I_sync0: 1.5\n", RC_ERR_RANGE, 4,
              "controller.sync.I_sync0",
              "I_sync0 = 1.5 A is not less than or equal to actuator.I_max = 1 A");
  check_fails(t, "controller:\n  sync: {I_sync: 1.01}\n", RC_ERR_RANGE, 3, "controller.sync.I_sync",
              "I_sync = 1.01 A");
  check_fails(t, "controller:\n  override: {I_override: 2 A}\n", RC_ERR_RANGE, 3,
              "controller.override.I_override", "I_override = 2 A");
  check_fails(t, "controller:\n  hold: {I_hold: -1.5}\n", RC_ERR_RANGE, 3, "controller.hold.I_hold",
              "|I_hold| = 1.5 A is above I_max = 1 A");
  /* a lower I_max from the file is blamed, naming the default it conflicts with */
  check_fails(t, "actuator:\n  I_max: 0.5\n", RC_ERR_RANGE, 3, "actuator.I_max",
              "I_max = 0.5 A is not greater than or equal to controller.sync.I_sync0");
  assert_has(t->diag.msg, "(default)");
}

/* SPEC 3.4: clearance below half a pitch and chamfers that fit the stroke */
static void test_spline_geometry(void **state) {
  rc_tmp *t = *state;
  check_fails(t, "synchronizer:\n  clearance: 5\n", RC_ERR_GEOMETRY, 3, "synchronizer.clearance",
              "clearance = 5 mm is not less than pitch/2 = 5 mm");
  /* Table 2 without clearance fails by 1 mm */
  check_fails(t, "synchronizer:\n  clearance: 0\n", RC_ERR_GEOMETRY, 3, "synchronizer.clearance",
              "the chamfers are deeper than the stroke");
  assert_has(t->diag.msg, "(pitch/2 - clearance)/tan(beta) = (10/2 - 0) mm / tan(45 deg) = 5 mm");
  assert_has(t->diag.msg, "> x_in - x_gear = (8 - 4) mm = 4 mm, 1 mm too deep");
  assert_has(t->diag.msg, "clearance >= 1 mm");
  /* 1.2 mm (thesis.yaml) passes; 1 mm passes within the 1e-9 tolerance only */
  check_passes(t, "synchronizer:\n  clearance: 1.2\n");
  check_passes(t, "synchronizer:\n  clearance: 1.0\n");
  check_fails(t, "synchronizer:\n  clearance: 0.999\n", RC_ERR_GEOMETRY, 3,
              "synchronizer.clearance", "0.001 mm too deep");
  /* in SI: pitch in m or mm, beta in rad or deg give the same */
  check_passes(t, "synchronizer:\n  clearance: 0\n  beta: 0.9075712110370514 rad\n");
  check_fails(t, "synchronizer:\n  clearance: 0\n  beta: 50\n", RC_ERR_GEOMETRY, 3,
              "synchronizer.clearance", "tan(50 deg)");
  check_passes(t, "synchronizer:\n  clearance: 0\n  pitch: 0.008 m\n");
  /* the key given most directly is blamed */
  check_fails(t, "synchronizer:\n  x_in: 7.5e-3\n", RC_ERR_GEOMETRY, 3, "synchronizer.x_in",
              "(10/2 - 1.2) mm / tan(45 deg) = 3.8 mm > x_in - x_gear = (7.5 - 4) mm");
}

static void test_step_rounding(void **state) {
  rc_tmp *t = *state;
  check_fails(t, "controller:\n  ctrl_dt: 4e-6\n", RC_ERR_RANGE, 3, "controller.ctrl_dt",
              "ctrl_dt = 4e-06 s rounds to 0 plant steps of dt = 1e-05 s");
  check_passes(t, "controller:\n  ctrl_dt: 6e-6\n");
  check_fails(t, "solver:\n  dt: 5e-6\nactuator:\n  t_dead: 0.05\n", RC_ERR_RANGE, 5,
              "actuator.t_dead", "10000 plant steps of dt = 5e-06 s; expected at most 8192 steps");
  check_passes(t, "solver:\n  dt: 5e-6\nactuator:\n  t_dead: 0.04096\n");
  check_passes(t, "actuator:\n  t_dead: 0.05\n");
}

/* the work of one run: (t_cmd [+ t_wait_max] + t_max)/dt plant steps at most
 * solver.max_steps (10^8 by default) */
static void test_work_bound(void **state) {
  rc_tmp *t = *state;
  check_fails(t, "solver:\n  dt: 1e-12\n", RC_ERR_RANGE, 3, "solver.dt",
              "(scenario.t_cmd + solver.t_max)/solver.dt = (0 + 1) s / 1e-12 s = 1e+12 plant "
              "steps is more than solver.max_steps = 100000000");
  check_fails(t, "scenario:\n  t_cmd: 10000\n", RC_ERR_RANGE, 3, "scenario.t_cmd",
              "= (10000 + 1) s / 1e-05 s = 1.0001e+09 plant steps");
  /* exactly 10^8 steps: dt = 2^-17 s, t_max = 10^8 dt (both exact in binary) */
  const char *exact = "solver:\n  dt: 7.62939453125e-06\n  t_max: 762.939453125\n";
  check_passes(t, exact);
  /* one step more than max_steps allows, blamed on the --set */
  rc_status st =
      rc_tmp_load_thesis(t, "bad.yaml", exact, RC_OVERRIDES("solver.max_steps=99999999"));
  assert_int_equal(st, RC_ERR_RANGE);
  assert_starts(t->diag.msg, "--set solver.max_steps=");
  assert_has(t->diag.msg, ": solver.max_steps: a run of up to");
  assert_has(t->diag.msg, "= 1e+08 plant steps is more than solver.max_steps = 99999999");
  /* a larger limit lets a long run through */
  check_passes(t, "solver:\n  max_steps: 2000000000\nscenario:\n  t_cmd: 10000\n");
  /* speed_crossing waits up to t_wait_max for the command: (0 + 100 + 1) s / 1 us */
  check_fails(t, "controller:\n  start: speed_crossing\n  t_wait_max: 100\nsolver:\n  dt: 1e-6\n",
              RC_ERR_RANGE, 6, "solver.dt",
              "(scenario.t_cmd + controller.t_wait_max + solver.t_max)/solver.dt = (0 + 100 + 1) "
              "s / 1e-06 s = 1.01e+08 plant steps");
  check_passes(t, "controller:\n  t_wait_max: 100\nsolver:\n  dt: 1e-6\n");
}

static void test_signal_times(void **state) {
  rc_tmp *t = *state;
  check_fails(t, "scenario:\n  w_oc: {t: [0, 0.1, 0.1], v: [1, 2, 3]}\n", RC_ERR_VALUE, 3,
              "scenario.w_oc.t[2]", "t = 0.1 s is not after t[1] = 0.1 s");
  check_fails(t, "scenario:\n  w_cc: {t: [0.2, 0.1], v: [1, 2]}\n", RC_ERR_VALUE, 3,
              "scenario.w_cc.t[1]", "expected strictly increasing times");
  check_passes(t, "scenario:\n  w_cc: {t: [-0.1, 0.1], v: [1, 2]}\n");
}

static void test_gear_pair(void **state) {
  rc_tmp *t = *state;
  check_fails(t, "scenario:\n  target_gear: 5\n", RC_ERR_GEAR, 3, "scenario.target_gear",
              "target gear 5 is on the same clutch (K1) as current gear 3; preselection needs a "
              "gear on the other shaft: 2, 4, 6 or R");
  check_fails(t, "scenario:\n  target_gear: 3\n", RC_ERR_GEAR, 3, "scenario.target_gear",
              "target gear 3 is the current gear; preselection needs a gear on the other shaft: "
              "2, 4, 6 or R");
  check_fails(t, "scenario:\n  current_gear: 2\n  target_gear: R\n", RC_ERR_GEAR, 4,
              "scenario.target_gear",
              "target gear R is on the same clutch (K2) as current gear 2; preselection needs a "
              "gear on the other shaft: 1, 3, 5 or 7");
  check_passes(t, "scenario:\n  current_gear: 7\n  target_gear: R\n");
  check_passes(t, "scenario:\n  current_gear: 6\n  target_gear: 1\n");
}

/* ---- dump ---- */

/* dump t->set to a file in the fixture, load it back and compare */
static void check_round_trip(rc_tmp *t) {
  char path[PATH_MAX];
  rc_param_set *back = calloc(1, sizeof *back);
  assert_non_null(back);
  snprintf(path, sizeof path, "%s/dump.yaml", t->dir);
  FILE *f = fopen(path, "w");
  assert_non_null(f);
  rc_params_dump(&t->set->p, f);
  assert_int_equal(fclose(f), 0);
  if (t->n == 0 || strcmp(t->paths[t->n - 1], path) != 0) {
    snprintf(t->paths[t->n], PATH_MAX, "%s", path);
    t->is_dir[t->n++] = false;
  }
  rc_status st = rc_params_load(path, NULL, 0, back, &t->diag);
  if (st != RC_OK) print_error("%s\n", t->diag.msg);
  assert_int_equal(st, RC_OK);
  for (int i = 0; i < RC_PARAM_COUNT; i++) {
    assert_string_equal(back->origin.file[i], path); /* the dump gives every key */
    for (int e = 0; e < RC_GEAR_COUNT_; e++) {
      double a = rc_param_get(&t->set->p, (rc_param_id)i, e),
             b = rc_param_get(&back->p, (rc_param_id)i, e);
      if (!(a == b || (isnan(a) && isnan(b))))
        print_error("%s[%d]: %.17g, back %.17g\n", rc_param_infos[i].path, e, a, b);
    }
  }
  assert_memory_equal(&t->set->p, &back->p, sizeof back->p);
  free(back);
}

static void test_dump_round_trip_thesis(void **state) {
  rc_tmp *t = *state;
  assert_int_equal(rc_params_load(t->thesis, NULL, 0, t->set, &t->diag), RC_OK);
  check_round_trip(t);
}

/* converted units, traces, other enum values and awkward numbers */
static void test_dump_round_trip_changed(void **state) {
  rc_tmp *t = *state;
  rc_status st = rc_params_load(
      t->thesis,
      RC_OVERRIDES("scenario.w_cc={t: [0, 10 ms, 0.1], v: [2000 rpm, 2100 rpm, 2200 rpm]}",
                   "scenario.w_oc={t: [0, 0.05], v: [1400 rpm, 1333.3333 rpm]}",
                   "synchronizer.alpha_c=0.1396263401595464 rad", "synchronizer.pitch=1.1 cm",
                   "synchronizer.clearance=1500 um", "gearbox.J_red.odd=0.1 kg*m^2",
                   "gearbox.ratio.R=3.3333333333333335", "actuator.table_I=[0, 0.3, 1]",
                   "actuator.table_p=[0, 1.234567 bar, 8 bar]", "controller.presync.Kp=0.1 A/mm",
                   "controller.index.Ki=0.333 A/(mm s)", "scenario.z=-0.0 mm",
                   "clutch_drag.model=full", "gearbox.inertia_reflection=kinematic",
                   "scenario.command=neutral", "controller.mode=single_pi",
                   "controller.start=speed_crossing", "synchronizer.fly_desync=true",
                   "synchronizer.enforce_blocking=false", "scenario.current_gear=7",
                   "scenario.target_gear=R", "solver.trace_every=7", "solver.t_max=1e-1"),
      t->set, &t->diag);
  if (st != RC_OK) print_error("%s\n", t->diag.msg);
  assert_int_equal(st, RC_OK);
  assert_true(signbit(t->set->p.z));
  check_round_trip(t);
}

/* a signal of RC_SIGNAL_MAX points survives the dump */
static void test_dump_round_trip_long_trace(void **state) {
  rc_tmp *t = *state;
  size_t size = (size_t)RC_SIGNAL_MAX * 60 + 64, n = 0;
  char *text = malloc(size);
  assert_non_null(text);
  n += (size_t)snprintf(text + n, size - n, "scenario.w_oc={t: [");
  for (int i = 0; i < RC_SIGNAL_MAX; i++)
    n += (size_t)snprintf(text + n, size - n, "%s%.17g", i ? ", " : "", i * 1.0e-4);
  n += (size_t)snprintf(text + n, size - n, "], v: [");
  for (int i = 0; i < RC_SIGNAL_MAX; i++)
    n += (size_t)snprintf(text + n, size - n, "%s%.17g", i ? ", " : "", 150.0 + i / 7.0);
  snprintf(text + n, size - n, "]}");
  const char *sets[1] = {text};
  rc_status st = rc_params_load(t->thesis, sets, 1, t->set, &t->diag);
  if (st != RC_OK) print_error("%s\n", t->diag.msg);
  assert_int_equal(st, RC_OK);
  assert_int_equal(t->set->p.w_oc.n, RC_SIGNAL_MAX);
  check_round_trip(t);
  free(text);
}

/* splitmix64: a seeded stream of 64-bit words */
static uint64_t next_word(uint64_t *state) {
  uint64_t z = (*state += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

/* seeded: every real of the thesis set moved by a few ulps (values that need
 * 16 or 17 digits), a few free keys at random points of their range, and w_cc
 * and w_oc above the bare limit (dumped with their unit): each dump loads back
 * bit for bit */
static void test_dump_round_trip_seeded(void **state) {
  rc_tmp *t = *state;
  uint64_t seed = 25122026;
  for (int round = 0; round < 20; round++) {
    assert_int_equal(rc_params_load(t->thesis, NULL, 0, t->set, &t->diag), RC_OK);
    rc_params *p = &t->set->p;
    /* one factor for every value of the round: equal values stay equal and the
     * order of the others is kept, so the cross-field checks still hold */
    double factor = 1 + (double)((int)(next_word(&seed) % 41) - 20) * 0x1p-52;
    for (int i = 0; i < RC_PARAM_COUNT; i++) {
      const rc_param_info *info = &rc_param_infos[i];
      if (info->type != RC_PT_REAL && info->type != RC_PT_GEARMAP) continue;
      for (int e = info->type == RC_PT_GEARMAP ? 1 : 0;
           e < (info->type == RC_PT_GEARMAP ? RC_GEAR_COUNT_ : 1); e++) {
        double v = rc_param_get(p, (rc_param_id)i, e) * factor;
        if (v >= info->lo && v <= info->hi) rc_param_set_value(p, (rc_param_id)i, e, v);
      }
    }
    /* uniform in [0, 1) of the range of keys no other check ties */
    double u = (double)(next_word(&seed) >> 11) / 9007199254740992.0;
    p->F_fric_c = u * 1e6;
    p->c_visc = u * u * 1e9;
    p->T_d0 = (1 - u) * 1e4;
    p->k_spring = u * 1e3;
    p->w_cc = (rc_signal){.n = 1, .v = {1047.1975511965977 + u * 5000}};
    p->w_oc = (rc_signal){.n = 2, .t = {0, u}, .v = {-(1100 + u), u * 1047}};
    rc_status st = rc_params_validate(t->set, &t->diag);
    if (st != RC_OK) print_error("round %d: %s\n", round, t->diag.msg);
    assert_int_equal(st, RC_OK);
    check_round_trip(t);
  }
}

/* the layout of SPEC Appendix A */
static void test_dump_layout(void **state) {
  rc_tmp *t = *state;
  char path[PATH_MAX];
  assert_int_equal(rc_params_load(t->thesis,
                                  RC_OVERRIDES("scenario.w_oc={t: [0, 1], v: [100, 90]}",
                                               "controller.delta_abort=12000 rpm"),
                                  t->set, &t->diag),
                   RC_OK);
  snprintf(path, sizeof path, "%s/layout.yaml", t->dir);
  FILE *f = fopen(path, "w");
  assert_non_null(f);
  snprintf(t->paths[t->n], PATH_MAX, "%s", path);
  t->is_dir[t->n++] = false;
  rc_params_dump(&t->set->p, f);
  assert_int_equal(fclose(f), 0);
  char *text = rc_read_text(path);
  assert_non_null(text);
  /* the shortest text that reads back: 1e-05, not 1.0000000000000001e-05 */
  assert_has(text, "\nsolver:\n  dt: 1e-05  # s\n");
  assert_has(text, "  trace_every: 10  # steps\n");
  assert_has(text, "\nsynchronizer:\n  x_ring: 0.0025  # m\n");
  assert_has(text, "  pitch: 10  # mm\n");
  assert_has(text, "  n_struts: 3\n");
  assert_has(text, "  enforce_blocking: true\n");
  assert_has(text, "  model: liu_simplified  # liu_simplified | full | none\n");
  assert_has(text, "  ratio: {1: 3.14, 2: 2.23, 3: 1.41, 4: 1, 5: 0.92, 6: 0.76, 7: 0.6, ");
  assert_has(text, "  table_p: [0, 0, 75000, 275000, 475000, 675000, 800000]  # Pa\n");
  assert_has(text, "  w_cc: 209.43951023931953  # rad/s\n"); /* 2000 rpm: 17 digits */
  assert_has(text, "R: 4.04}\n");
  assert_has(text, "  J_red: {odd: 0.105, even: 0.105}  # kg m^2\n");
  assert_has(text, "  current_gear: 3\n  target_gear: 2\n");
  assert_has(text, "  w_oc: {t: [0, 1], v: [100, 90]}  # rad/s (t in s)\n");
  assert_has(text, "\ncontroller:\n  mode: supervisor");
  assert_has(text, "\n  presync:\n    Kp: ");
  assert_has(text, "\n  hold:\n    I_hold: 0  # A\n  ret:\n");
  /* above the bare limit of 10000 rpm: the unit written out, as a file needs it */
  assert_has(text, "\n  delta_abort: 1256.6370614359173 rad/s  # rad/s\noutcome:\n  t_block: ");
  /* each section once */
  const char *first = strstr(text, "\ncontroller:\n");
  assert_null(strstr(first + 1, "\ncontroller:\n"));
  first = strstr(text, "\n  presync:\n");
  assert_null(strstr(first + 1, "\n  presync:\n"));
  free(text);
}

/* the stored form (results databases' run.params_dump, which resume compares
 * with the run's own): every number as earlier versions stored it, 17 digits
 * and bare, so a database made by one of them resumes with this one */
static void test_dump_stored(void **state) {
  rc_tmp *t = *state;
  assert_int_equal(rc_params_load(t->thesis, RC_OVERRIDES("controller.delta_abort=12000 rpm"),
                                  t->set, &t->diag),
                   RC_OK);
  char *text = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&text, &len);
  assert_non_null(f);
  rc_params_dump_stored(&t->set->p, f);
  assert_int_equal(fclose(f), 0);
  assert_has(text, "\nsolver:\n  dt: 1.0000000000000001e-05  # s\n");
  assert_has(text, "  ratio: {1: 3.1400000000000001, 2: 2.23, 3: 1.4099999999999999, ");
  assert_has(text, "\n  delta_abort: 1256.6370614359173  # rad/s\n");
  /* the same keys and comments as the shortest form, line for line */
  char *shortest = NULL;
  size_t len2 = 0;
  f = open_memstream(&shortest, &len2);
  assert_non_null(f);
  rc_params_dump(&t->set->p, f);
  assert_int_equal(fclose(f), 0);
  int lines_a = 0, lines_b = 0;
  for (const char *c = text; *c; c++) lines_a += *c == '\n';
  for (const char *c = shortest; *c; c++) lines_b += *c == '\n';
  assert_int_equal(lines_a, lines_b);
  free(text);
  free(shortest);
}

/* ---- reference ---- */

static void test_reference(void **state) {
  (void)state;
  FILE *f = tmpfile();
  assert_non_null(f);
  rc_params_write_reference(f);
  long n = ftell(f);
  assert_true(n > 0);
  char *text = calloc(1, (size_t)n + 1);
  assert_non_null(text);
  rewind(f);
  assert_int_equal(fread(text, 1, (size_t)n, f), (size_t)n);
  fclose(f);
  assert_has(text, "# Parameter reference\n");
  assert_has(text, "\n## synchronizer\n");
  assert_has(text,
             "| `synchronizer.x_ring` | real | m | required (thesis: `2.5e-3`) | (0, 0.1] | ");
  assert_has(text, "| `clutch_drag.r_e` | real | m | same as `clutch_drag.r2` | (0, 10] |");
  assert_has(text, "| `synchronizer.alpha_c` | real | deg | required (thesis: `8`) | (0, 90) |");
  assert_has(text, "| `solver.dt` | real | s | `1.0e-5` | (0, 0.001] |");
  assert_has(text, "`liu_simplified`, `full`, `none`");
  assert_has(text, "\\|z\\| below it passes"); /* '|' in a cell is escaped */
  assert_has(text, "| rad/s | an angular speed | rad/s, rpm, 1/min, rev/min, deg/s |");
  assert_has(text, "| - | a dimensionless number | no unit string |");
  /* the two rules a number of a file follows beyond its unit */
  assert_has(text, "The decimal separator is a point");
  assert_has(text, "A bare angular speed is in rad/s. One above 10 000 rpm (1047.2 rad/s)");
  for (int i = 0; i < RC_PARAM_COUNT; i++) {
    char cell[300];
    snprintf(cell, sizeof cell, "| `%s` |", rc_param_infos[i].path);
    assert_has(text, cell);
  }
  free(text);
}

/* ---- the reduced check of a sweep's sample ---- */

/* the full and the reduced check of w (changed: the ids that differ from the
 * valid base) agree on status and text; returns the status */
static rc_status check_same(const rc_param_set *w, const rc_param_id *changed, int n,
                            rc_diag *out) {
  rc_diag full, part;
  memset(&full, 'x', sizeof full);
  memset(&part, 'y', sizeof part);
  rc_status a = rc_params_validate(w, &full), b = rc_params_validate_changed(w, changed, n, &part);
  if (a != b || strcmp(full.msg, part.msg) != 0)
    print_error("full %d '%s'\nreduced %d '%s'\n", a, full.msg, b, part.msg);
  assert_int_equal(a, b);
  assert_string_equal(full.msg, part.msg);
  if (out) *out = full;
  return a;
}

/* a shipped sweep's base and spreads, loaded into set and sp */
static void load_sweep(const char *file, const char *set_arg, rc_param_set *set,
                       rc_spread_set *sp) {
  char path[PATH_MAX];
  rc_diag d;
  snprintf(path, sizeof path, "%s/params/scenarios/%s", RC_SOURCE_DIR, file);
  const char *sets[1] = {set_arg};
  rc_status st = rc_params_load(path, sets, set_arg ? 1 : 0, set, &d);
  if (st == RC_OK) st = rc_spread_load(path, sets, set_arg ? 1 : 0, set, sp, &d);
  if (st != RC_OK) print_error("%s\n", d.msg);
  assert_int_equal(st, RC_OK);
  assert_true(sp->n >= 2);
}

/* the values one spread key takes in the scan: its range's ends and beyond, NaN,
 * its spread's ends, and the value of every real parameter of the base (equal
 * values break the strict orders a key is in); their number */
static int scan_values(const rc_param_set *base, const rc_spread *s, double *v) {
  const rc_param_info *info = &rc_param_infos[s->id];
  int n = 0;
  double lo = info->lo, hi = info->hi;
  if (isfinite(lo)) v[n++] = lo, v[n++] = lo - fmax(1.0, fabs(lo)), v[n++] = nextafter(lo, -INFINITY);
  if (isfinite(hi)) v[n++] = hi, v[n++] = hi + fmax(1.0, fabs(hi)), v[n++] = nextafter(hi, INFINITY);
  v[n++] = NAN, v[n++] = -INFINITY, v[n++] = INFINITY, v[n++] = s->lo, v[n++] = s->hi;
  v[n++] = 1e6 * fmax(1.0, fabs(s->hi)), v[n++] = -1e6 * fmax(1.0, fabs(s->lo));
  for (int i = 0; i < RC_PARAM_COUNT; i++)
    if (rc_param_infos[i].type == RC_PT_REAL) v[n++] = rc_param_get(&base->p, (rc_param_id)i, 0);
  return n;
}

/* every spread key of every shipped sweep, alone at each scan value, then each
 * pair out of range together: the reduced check gives the full check's answer.
 * The cold sweep once more with a thin oil (nu100 3 mm^2/s: nu < 2 mm^2/s
 * before T_oil's upper end, 150 degC): hot T_oil values break the oil law */
static void test_validate_changed_spreads(void **state) {
  (void)state;
  static const char *const files[] = {"downshift_3_2_sweep.yaml", "downshift_3_2_cold_sweep.yaml",
                                      "upshift_2_3_sweep.yaml", "downshift_3_2_cold_sweep.yaml"};
  static const char *const sets[] = {NULL, NULL, NULL, "oil.nu100=3"};
  rc_param_set *base = malloc(sizeof *base), *w = malloc(sizeof *w);
  rc_spread_set *sp = malloc(sizeof *sp);
  double *v = malloc((RC_PARAM_COUNT + 16) * sizeof *v);
  assert_non_null(base && w && sp && v);
  int rejected = 0, cross = 0, total = 0;
  for (size_t f = 0; f < sizeof files / sizeof files[0]; f++) {
    load_sweep(files[f], sets[f], base, sp);
    rc_param_id ids[RC_SPREAD_MAX], rev[RC_SPREAD_MAX];
    for (int j = 0; j < sp->n; j++) ids[j] = sp->s[j].id, rev[sp->n - 1 - j] = sp->s[j].id;
    assert_int_equal(check_same(base, ids, sp->n, NULL), RC_OK);
    for (int j = 0; j < sp->n; j++) {
      const int nv = scan_values(base, &sp->s[j], v);
      for (int k = 0; k < nv; k++) {
        *w = *base;
        rc_spread_apply(&sp->s[j], &w->p, v[k]);
        rc_diag d;
        rc_status st = check_same(w, k % 2 ? ids : rev, sp->n, &d);
        total++;
        rejected += st != RC_OK;
        cross += st != RC_OK && !strstr(d.msg, "is out of range");
      }
    }
    /* two keys out of range together: the one first in the table is reported,
     * whatever the order of the list */
    for (int a = 0; a < sp->n; a++)
      for (int b = 0; b < sp->n; b++) {
        if (sp->s[a].id == sp->s[b].id) continue;
        *w = *base;
        rc_spread_apply(&sp->s[a], &w->p, NAN);
        rc_spread_apply(&sp->s[b], &w->p, NAN);
        assert_int_equal(check_same(w, ids, sp->n, NULL), RC_ERR_RANGE);
        assert_int_equal(check_same(w, rev, sp->n, NULL), RC_ERR_RANGE);
        rc_diag d;
        rc_params_validate(w, &d);
        rc_param_id first = sp->s[a].id < sp->s[b].id ? sp->s[a].id : sp->s[b].id;
        assert_has(d.msg, rc_param_infos[first].path);
      }
  }
  /* the scan reaches both kinds of breach: ranges, and the oil law of T_oil's
   * hot end (thin oil) */
  print_message("scan: %d sets, %d rejected, %d by a cross check\n", total, rejected, cross);
  assert_true(total > 1000);
  assert_true(rejected > 100);
  assert_true(cross > 0);
  free(base), free(w), free(sp), free(v);
}

/* an order or derived check broken by a changed key outside the shipped
 * spreads, with and without a spread key out of range at the same time; a key
 * that is not in the list is trusted (its range is not checked again) */
static void test_validate_changed_orders(void **state) {
  (void)state;
  rc_param_set *base = malloc(sizeof *base), *w = malloc(sizeof *w);
  rc_spread_set *sp = malloc(sizeof *sp);
  assert_non_null(base && w && sp);
  load_sweep("downshift_3_2_sweep.yaml", NULL, base, sp);
  rc_param_id ids[RC_SPREAD_MAX + 1];
  for (int j = 0; j < sp->n; j++) ids[j] = sp->s[j].id;
  const int n = sp->n + 1;
  /* each breach: the key, its new value (from another key of the base), the status */
  const struct {
    rc_param_id id;
    double value;
    rc_status want;
  } cases[] = {
      {RC_P_x_ring, base->p.x_ring_free, RC_ERR_GEOMETRY},     /* travel order */
      {RC_P_x_in, base->p.x_gear, RC_ERR_GEOMETRY},            /* travel order */
      {RC_P_r1, base->p.r2, RC_ERR_GEOMETRY},                  /* clutch radii */
      {RC_P_S1, base->p.S2, RC_ERR_RANGE},                     /* Stribeck order */
      {RC_P_clearance, base->p.pitch / 2, RC_ERR_GEOMETRY},    /* splines */
      {RC_P_a, 2 * base->p.b / base->p.n_grooves, RC_ERR_GEOMETRY}, /* grooves */
      {RC_P_I_sync, 2 * base->p.I_max, RC_ERR_RANGE},          /* currents */
      {RC_P_t_max, 1e9 * base->p.dt, RC_ERR_RANGE},            /* the work bound */
  };
  for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
    ids[n - 1] = cases[c].id;
    *w = *base;
    rc_param_set_value(&w->p, cases[c].id, 0, cases[c].value);
    rc_status st = check_same(w, ids, n, NULL);
    if (st != cases[c].want) print_error("case %zu: %d\n", c, st);
    assert_int_equal(st, cases[c].want);
    /* with mu_cd out of range too: the range breach comes first */
    rc_param_set_value(&w->p, RC_P_mu_cd, 0, -1.0);
    assert_int_equal(check_same(w, ids, n, NULL), RC_ERR_RANGE);
  }
  /* x_ring out of range but not in the list: trusted by the reduced check */
  *w = *base;
  rc_param_set_value(&w->p, RC_P_x_ring, 0, -1.0);
  rc_diag d;
  assert_int_equal(rc_params_validate(w, &d), RC_ERR_RANGE);
  assert_int_equal(rc_params_validate_changed(w, ids, sp->n, &d), RC_OK);
  assert_string_equal(d.msg, "");
  /* a list longer than RC_CHANGED_MAX: every range checked */
  rc_param_id many[RC_CHANGED_MAX + 1];
  for (int i = 0; i <= RC_CHANGED_MAX; i++) many[i] = RC_P_mu_cd;
  assert_int_equal(rc_params_validate_changed(w, many, RC_CHANGED_MAX + 1, &d), RC_ERR_RANGE);
  assert_has(d.msg, "synchronizer.x_ring: -1 m is out of range");
  free(base), free(w), free(sp);
}

static int setup(void **state) { return rc_tmp_setup(state); }
static int teardown(void **state) { return rc_tmp_teardown(state); }

#define T(f) cmocka_unit_test_setup_teardown(f, setup, teardown)

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_find),
      cmocka_unit_test(test_infos),
      cmocka_unit_test(test_type_interface),
      T(test_get_set),
      T(test_travel_order),
      T(test_cone_checks),
      T(test_mm_hints),
      T(test_clutch_radii),
      T(test_valve_table),
      T(test_current_limits),
      T(test_spline_geometry),
      T(test_step_rounding),
      T(test_work_bound),
      T(test_signal_times),
      T(test_gear_pair),
      T(test_dump_round_trip_thesis),
      T(test_dump_round_trip_changed),
      T(test_dump_round_trip_long_trace),
      T(test_dump_round_trip_seeded),
      T(test_dump_layout),
      T(test_dump_stored),
      cmocka_unit_test(test_reference),
      cmocka_unit_test(test_validate_changed_spreads),
      cmocka_unit_test(test_validate_changed_orders),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

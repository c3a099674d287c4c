/* test_cycle.c - the cycle: section and its events (params/rc_cycle.c): the
 * SPEC 10 check values of the WLTC class 3b trace, a constant-speed trace, a
 * repeat of 2, the oil warm-up by hand, per_gear, and every bad input with its
 * file:line message. Expected numbers are SPEC 10's or worked out by hand. */
#include <math.h>
#include <string.h>

#include "params/rc_check.h"
#include "params/rc_cycle.h"
#include "rc_test_files.h"

#define WLTC RC_SOURCE_DIR "/params/scenarios/wltc_cold_start_cycle.yaml"

typedef struct fx {
  rc_tmp *t;
  rc_file_check fc;
  rc_cycle_trace tr;
  rc_cycle_events ev;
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
  rc_cycle_events_free(&f->ev);
  rc_cycle_trace_free(&f->tr);
  rc_tmp_teardown(&t);
  free(f);
  return 0;
}

/* check the file at path and make its events; returns the first failure */
static rc_status events_of(fx *f, const char *path) {
  rc_cycle_events_free(&f->ev);
  rc_cycle_trace_free(&f->tr);
  rc_status st = rc_params_check_file(path, NULL, 0, &f->fc, &f->t->diag);
  if (st == RC_OK && !f->fc.has_cycle) return RC_ERR_MISSING;
  if (st == RC_OK) st = rc_cycle_trace_read(f->fc.cycle.speed, &f->tr, &f->t->diag);
  if (st == RC_OK) st = rc_cycle_events_make(&f->fc.cycle, &f->fc.set.p, &f->tr, &f->ev, &f->t->diag);
  return st;
}

/* a cycle file in the temporary directory over trace text csv, with more cycle:
 * keys (indented lines) and the rest of the file after them */
static const char *cycle_file(fx *f, const char *name, const char *csv, const char *keys,
                              const char *rest) {
  char text[8192], csvname[128];
  snprintf(csvname, sizeof csvname, "%s.csv", name);
  rc_tmp_write(f->t, csvname, csv);
  snprintf(text, sizeof text, "base: %s\ncycle:\n  speed: %s\n%s%s", f->t->thesis, csvname, keys,
           rest);
  return rc_tmp_write(f->t, name, text);
}

static void want_error(fx *f, rc_status st, const char *a, const char *b) {
  if (st == RC_OK) fail_msg("accepted; expected an error with '%s'", a);
  if (!strstr(f->t->diag.msg, a) || (b && !strstr(f->t->diag.msg, b)))
    fail_msg("message '%s' lacks '%s' / '%s'", f->t->diag.msg, a, b ? b : "");
}

static int count_pair(const rc_cycle_events *ev, int g, int p) {
  int n = 0;
  for (int k = 0; k < ev->n; k++) n += ev->e[k].gear == (rc_gear)g && ev->e[k].target == (rc_gear)p;
  return n;
}

/* SPEC 10's check values: 197 events in 23.266 km, the pairs, the first event */
static void test_wltc_check_values(void **state) {
  fx *f = *state;
  assert_int_equal(events_of(f, WLTC), RC_OK);
  /* "../cycles/wltc_class3b.csv" of params/scenarios/: normalized (lexically) */
  assert_string_equal(f->fc.cycle.speed, RC_SOURCE_DIR "/params/cycles/wltc_class3b.csv");
  assert_int_equal(f->ev.n, 197);
  assert_int_equal(f->fc.cycle_events, 197);
  assert_close(f->ev.km, 23.266, 5e-4);
  assert_close(f->ev.period, 1801.0, 0);
  static const int pairs[][3] = {{1, 2, 21}, {2, 1, 27}, {2, 3, 27}, {3, 2, 24},
                                 {3, 4, 24}, {4, 3, 18}, {4, 5, 17}, {5, 4, 7},
                                 {5, 6, 7},  {6, 5, 11}, {6, 7, 11}, {7, 6, 3}};
  int sum = 0;
  for (size_t i = 0; i < sizeof pairs / sizeof pairs[0]; i++) {
    assert_int_equal(count_pair(&f->ev, pairs[i][0], pairs[i][1]), pairs[i][2]);
    sum += pairs[i][2];
  }
  assert_int_equal(sum, 197);
  const rc_cycle_event *e = &f->ev.e[0];
  assert_close(e->t, 18.0, 0);
  assert_int_equal(e->gear, RC_GEAR_2);
  assert_int_equal(e->target, RC_GEAR_3);
  assert_close(e->w_cc, 177.7806, 5e-5);
  assert_close(e->w_oc, 124.4464, 5e-5);
  assert_close(e->T_oil, 21.386, 5e-4);
  assert_close(e->w_oc, 0.7 * e->w_cc, 0);
}

/* the warm-up by hand: T = 90 - 70 exp(-t/900) at 18 s, 41 s and 1792 s */
static void test_oil_by_hand(void **state) {
  fx *f = *state;
  assert_int_equal(events_of(f, WLTC), RC_OK);
  const double want[][2] = {{18, 21.38609286852713}, {41, 23.11734362631094},
                            {1792, 80.44194618083144}};
  for (int i = 0; i < 3; i++) {
    int k = 0;
    while (k < f->ev.n && f->ev.e[k].t != want[i][0]) k++;
    assert_true(k < f->ev.n);
    assert_close(f->ev.e[k].T_oil, want[i][1], 1e-12);
  }
  assert_close(f->ev.e[f->ev.n - 1].t, 1792, 0);
}

/* repeat: 2 doubles every count; the second cycle runs 1801 s later */
static void test_repeat_doubles(void **state) {
  fx *f = *state;
  char text[2048];
  snprintf(text, sizeof text, "base: %s\ncycle: {repeat: 2}\n", WLTC);
  const char *path = rc_tmp_write(f->t, "rep.yaml", text);
  assert_int_equal(events_of(f, path), RC_OK);
  assert_int_equal(f->ev.n, 394);
  assert_close(f->ev.km, 2 * 23.266, 1e-3);
  for (int g = 1; g <= 7; g++)
    for (int p = 1; p <= 7; p++) {
      int first = 0, n = 0;
      for (int k = 0; k < 197; k++)
        first += f->ev.e[k].gear == (rc_gear)g && f->ev.e[k].target == (rc_gear)p;
      n = count_pair(&f->ev, g, p);
      assert_int_equal(n, 2 * first);
    }
  for (int k = 0; k < 197; k++) {
    const rc_cycle_event *a = &f->ev.e[k], *b = &f->ev.e[197 + k];
    assert_close(b->t, a->t + 1801, 0);
    assert_int_equal(b->rep, 1);
    assert_int_equal(a->gear, b->gear);
    assert_close(b->w_cc, a->w_cc, 0);
    /* hand: the oil keeps warming over the second cycle */
    assert_close(b->T_oil, 90 - 70 * exp(-(a->t + 1801) / 900), 1e-12);
  }
}

/* a constant speed after the launch: the launch's up-shifts, then nothing. At
 * 50 km/h (13.89 m/s): w(1) = 13.89/0.31*4.1*3.14 = 576.8 rad/s > 209.4 -> 2;
 * w(2) = 409.6 -> 3; w(3) = 259.0 -> 4; w(4) = 183.7 lies in [125.7, 209.4] */
static void test_constant_speed(void **state) {
  fx *f = *state;
  char csv[8192] = "# constant 50 km/h\nt_s,v_kmh\n0,0\n";
  for (int t = 1; t <= 100; t++) snprintf(csv + strlen(csv), sizeof csv - strlen(csv), "%d,50\n", t);
  assert_int_equal(events_of(f, cycle_file(f, "const.yaml", csv, "", "")), RC_OK);
  assert_int_equal(f->ev.n, 3);
  const int want[3][2] = {{2, 3}, {3, 4}, {4, 5}};
  for (int k = 0; k < 3; k++) {
    assert_close(f->ev.e[k].t, k + 1, 0);
    assert_int_equal(f->ev.e[k].gear, want[k][0]);
    assert_int_equal(f->ev.e[k].target, want[k][1]);
  }
  assert_close(f->ev.e[2].w_cc, 50 / 3.6 / 0.31 * 4.1 * 1.00, 1e-12); /* w(4) */
}

/* review11 B2: the direction of the synchronization, by hand. 50 km/h, then 45
 * km/h from t = 11 s: the launch's 2->3, 3->4, 4->5 at t = 1, 2, 3 (as in
 * test_constant_speed), then at t = 10 a = (45 - 50)/3.6/2 = -0.69 m/s^2 < -a_pre
 * turns the preselection down in 4th (w(4) at 45 km/h = 165.3 rad/s stays in
 * [125.7, 209.4]): 4->3. The ratio steps of the thesis' gearbox: 2->3 1.41/2.23 =
 * 0.6323, 3->4 1/1.41 = 0.7092, 4->5 0.92, 4->3 1.41. At SPEC 10's w_oc = 0.7 w_cc
 * the gear is w_oc/i_target against the sleeve's w_cc/i_current: 3->4 and 4->5
 * have 0.7 below their step, so their gear turns slower than the sleeve and is
 * sped up (against an upshift's direction); 2->3 (0.6323 < 0.7) and the
 * downshift are right */
static const char *decel_csv(char *csv, size_t size) {
  snprintf(csv, size, "t_s,v_kmh\n0,0\n");
  for (int t = 1; t <= 20; t++)
    snprintf(csv + strlen(csv), size - strlen(csv), "%d,%d\n", t, t <= 10 ? 50 : 45);
  return csv;
}

static void test_direction_by_hand(void **state) {
  fx *f = *state;
  char csv[8192];
  assert_int_equal(events_of(f, cycle_file(f, "dir.yaml", decel_csv(csv, sizeof csv), "", "")),
                   RC_OK);
  assert_int_equal(f->ev.n, 4);
  const int want[4][4] = {{1, 2, 3, 0}, {2, 3, 4, 1}, {3, 4, 5, 1}, {10, 4, 3, 0}};
  const double step[4] = {1.41 / 2.23, 1.0 / 1.41, 0.92 / 1.0, 1.41 / 1.0};
  for (int k = 0; k < 4; k++) {
    const rc_cycle_event *e = &f->ev.e[k];
    assert_close(e->t, want[k][0], 0);
    assert_int_equal(e->gear, want[k][1]);
    assert_int_equal(e->target, want[k][2]);
    assert_int_equal(e->reversed, want[k][3]);
    assert_close(e->ratio_step, step[k], 1e-15);
    assert_close(e->w_oc_ratio, 0.7, 0);
    assert_close(e->w_oc, 0.7 * e->w_cc, 0);
  }
  /* w_oc_ratio 1.5, above the downshift's step 1.41: the 4->3 gear turns faster
   * than the sleeve (slowed, against a downshift); every upshift is right */
  assert_int_equal(events_of(f, cycle_file(f, "dir15.yaml", csv, "  w_oc_ratio: 1.5\n", "")),
                   RC_OK);
  for (int k = 0; k < 4; k++) assert_int_equal(f->ev.e[k].reversed, k == 3);
}

/* cycle.w_oc_ratio_up changes the upshift events' w_oc alone: w_oc = 1 * w_cc for
 * 2->3, 3->4, 4->5 (none reversed: every step is below 1), the 4->3 downshift keeps
 * 0.7 w_cc; every other field is the same bits as without the key */
static void test_w_oc_ratio_up(void **state) {
  fx *f = *state;
  char csv[8192];
  assert_int_equal(events_of(f, cycle_file(f, "d0.yaml", decel_csv(csv, sizeof csv), "", "")),
                   RC_OK);
  rc_cycle_event before[4];
  assert_int_equal(f->ev.n, 4);
  memcpy(before, f->ev.e, sizeof before);
  assert_true(isnan(f->fc.cycle.w_oc_ratio_up));
  assert_int_equal(events_of(f, cycle_file(f, "d1.yaml", csv, "  w_oc_ratio_up: 1\n", "")),
                   RC_OK);
  assert_int_equal(f->ev.n, 4);
  for (int k = 0; k < 4; k++) {
    const rc_cycle_event *a = &before[k], *b = &f->ev.e[k];
    const bool up = k < 3;
    assert_close(b->t, a->t, 0);
    assert_int_equal(b->gear, a->gear);
    assert_int_equal(b->target, a->target);
    assert_close(b->w_cc, a->w_cc, 0);
    assert_close(b->T_oil, a->T_oil, 0);
    assert_close(b->w_oc, up ? b->w_cc : 0.7 * b->w_cc, 0);
    assert_close(b->w_oc_ratio, up ? 1.0 : 0.7, 0);
    assert_false(b->reversed);
  }
  /* w(4) at 50 km/h by hand: 13.889/0.31*4.1*1.00 = 183.7 rad/s, the 4->5 w_oc */
  assert_close(f->ev.e[2].w_oc, 50 / 3.6 / 0.31 * 4.1, 1e-12);
  /* out of range, with the file's line */
  want_error(f, events_of(f, cycle_file(f, "d2.yaml", csv, "  w_oc_ratio_up: -1\n", "")),
             "d2.yaml:4: cycle.w_oc_ratio_up", "outside its range");
}

/* a speed that needs an eighth gear stays in 7th, preselecting 6th */
static void test_stays_in_seventh(void **state) {
  fx *f = *state;
  char csv[8192] = "t_s,v_kmh\n";
  for (int t = 0; t <= 20; t++) snprintf(csv + strlen(csv), sizeof csv - strlen(csv), "%d,250\n", t);
  assert_int_equal(events_of(f, cycle_file(f, "fast.yaml", csv, "", "")), RC_OK);
  for (int k = 0; k < f->ev.n; k++) assert_true(f->ev.e[k].gear <= RC_GEAR_7);
  const rc_cycle_event *last = &f->ev.e[f->ev.n - 1];
  assert_int_equal(last->gear, RC_GEAR_7);
  assert_int_equal(last->target, RC_GEAR_6);
  /* 1 -> 7 one gear per row: events at t = 0 .. 5, then none */
  assert_int_equal(f->ev.n, 6);
}

/* oil: none keeps scenario.T_oil (NaN in the event), which may then be spread */
static void test_oil_none(void **state) {
  fx *f = *state;
  const char *path = cycle_file(f, "none.yaml", "t_s,v_kmh\n0,0\n1,50\n2,50\n", "  oil: none\n",
                                "spread:\n  scenario.T_oil: uniform(20, 40)\n");
  assert_int_equal(events_of(f, path), RC_OK);
  assert_false(f->fc.cycle.has_oil);
  assert_true(isnan(f->ev.e[0].T_oil));
}

/* per_gear: the value goes into the events of that target gear only */
static void test_per_gear(void **state) {
  fx *f = *state;
  const char *path = cycle_file(f, "pg.yaml", "t_s,v_kmh\n0,0\n1,50\n2,50\n3,50\n",
                                "  per_gear: {3: {synchronizer.R_c: 45 mm}, 4: {gearbox.J_red.odd: 0.2}}\n", "");
  assert_int_equal(events_of(f, path), RC_OK);
  assert_int_equal(f->fc.cycle.n_per_gear, 2);
  rc_params *p = malloc(sizeof *p);
  *p = f->fc.set.p;
  rc_cycle_apply(&f->fc.cycle, &f->ev.e[0], p); /* 2 -> 3 */
  assert_close(p->R_c, 0.045, 0);
  assert_close(p->J_red[RC_SHAFT_ODD], 0.105, 0);
  assert_int_equal(p->current_gear, RC_GEAR_2);
  assert_int_equal(p->target_gear, RC_GEAR_3);
  assert_true(p->T_oil.has);
  free(p);
}

/* bad traces: each names the trace's file and line */
static void test_bad_traces(void **state) {
  fx *f = *state;
  want_error(f, events_of(f, cycle_file(f, "a.yaml", "t_s,v_kmh\n0,0\n1,5\n1,6\n", "", "")),
             "a.yaml.csv:4", "strictly increasing");
  want_error(f, events_of(f, cycle_file(f, "b.yaml", "# x\nt_s,v_kmh\n0,0\n1,-5\n", "", "")),
             "b.yaml.csv:4: v_kmh", "negative");
  want_error(f, events_of(f, cycle_file(f, "c.yaml", "t_s,speed\n0,0\n1,5\n", "", "")),
             "c.yaml.csv:1", "no column v_kmh");
  want_error(f, events_of(f, cycle_file(f, "d.yaml", "t_s,v_kmh\n0,0\n1,x\n", "", "")),
             "d.yaml.csv:3", "two numbers");
  want_error(f, events_of(f, cycle_file(f, "e.yaml", "t_s,v_kmh\n0,0\n", "", "")),
             "1 data rows", NULL);
  want_error(f, events_of(f, cycle_file(f, "f.yaml", "t_s,v_kmh\n", "  speed: nope.csv\n", "")),
             "cycle.speed", "duplicate");
}

/* bad keys: file:line: cycle.KEY and what was expected */
static void test_bad_keys(void **state) {
  fx *f = *state;
  const char *csv = "t_s,v_kmh\n0,0\n1,50\n";
  want_error(f, events_of(f, cycle_file(f, "k1.yaml", csv, "  speeed: 3\n", "")),
             "k1.yaml:4: cycle.speeed: unknown key", "vehicle.r_dyn");
  want_error(f, events_of(f, cycle_file(f, "k2.yaml", csv, "  shift: {n_up: 2000 mm}\n", "")),
             "k2.yaml:4: cycle.shift.n_up", "angular speed");
  want_error(f, events_of(f, cycle_file(f, "k3.yaml", csv, "  shift: {n_down: 2500 rpm}\n", "")),
             "cycle.shift.n_down", "n_down < n_up");
  want_error(f, events_of(f, cycle_file(f, "k4.yaml", csv, "  repeat: 0\n", "")),
             "k4.yaml:4: cycle.repeat", "outside its range");
  want_error(f, events_of(f, cycle_file(f, "k5.yaml", csv, "  per_gear: {9: {synchronizer.R_c: 0.04}}\n", "")),
             "cycle.per_gear.9.synchronizer.R_c", "1 to 7");
  want_error(f, events_of(f, cycle_file(f, "k6.yaml", csv, "  per_gear: {2: {scenario.w_cc: 100}}\n", "")),
             "cycle.per_gear.2.scenario.w_cc", "set by the cycle");
  want_error(f, events_of(f, cycle_file(f, "k7.yaml", csv, "  per_gear: {2: {synchronizer.x_ring: 0.009}}\n", "")),
             "k7.yaml:4: cycle.per_gear.2.synchronizer.x_ring: x_ring = 0.009 m is not less than "
             "x_ring_free", "(the model of target gear 2)");
  want_error(f, events_of(f, cycle_file(f, "k8.yaml", csv, "  oil: cold\n", "")),
             "k8.yaml:4: cycle.oil", "none");
  want_error(f, events_of(f, cycle_file(f, "k9.yaml", csv, "  vehicle: {r_dyn: 0}\n", "")),
             "cycle.vehicle.r_dyn", "> 0");
  /* no speed: the section's line */
  char text[4200];
  snprintf(text, sizeof text, "base: %s\ncycle:\n  repeat: 2\n", f->t->thesis);
  want_error(f, events_of(f, rc_tmp_write(f->t, "k10.yaml", text)), "cycle.speed",
             "missing required key");
  /* a trace that is not there: the key's line, the path as resolved against the
   * cycle file's directory, the system's reason */
  snprintf(text, sizeof text, "base: %s\ncycle:\n  speed: nothere.csv\n", f->t->thesis);
  const char *k11 = rc_tmp_write(f->t, "k11.yaml", text);
  want_error(f, events_of(f, k11), "k11.yaml:3: cycle.speed: cannot read the speed trace ",
             "/nothere.csv: No such file or directory");
  /* the directory joined to the name with one slash */
  assert_null(strstr(f->t->diag.msg, "//nothere.csv"));
  /* "dir/.." and "./" of the name collapse (lexically): the message names
   * DIR/nothere.csv */
  snprintf(text, sizeof text, "base: %s\ncycle:\n  speed: ./sub/../nothere.csv\n", f->t->thesis);
  const char *k12 = rc_tmp_write(f->t, "k12.yaml", text);
  char want[256];
  snprintf(want, sizeof want, "cannot read the speed trace %s/nothere.csv: ", f->t->dir);
  want_error(f, events_of(f, k12), "k12.yaml:3: cycle.speed: ", want);
}

/* review9b F-H: each gear's model with its per_gear values passes every check
 * the same keys get at top level, blamed on the per_gear entry's line and key:
 * 0.14 deg (8 deg written in rad, tan 0.14 deg = 0.00244 < mu_solid 0.09) self-
 * locks; a 0.41 mm clutch gap written bare is 0.41 m > r2 - r1 = 9.5 mm; 10 mm
 * of cone film is more than x_ring sin 8 deg = 0.348 mm closes; each passes
 * with its unit written */
static void test_per_gear_model_checks(void **state) {
  fx *f = *state;
  const char *csv = "t_s,v_kmh\n0,0\n1,50\n";
  want_error(f, events_of(f, cycle_file(f, "m1.yaml", csv,
                                        "  per_gear: {2: {synchronizer.alpha_c: 0.14}}\n", "")),
             "m1.yaml:4: cycle.per_gear.2.synchronizer.alpha_c: cone angle 0.14 deg",
             "the cone self-locks");
  assert_true(strstr(f->t->diag.msg, "if you meant rad, write \"0.14 rad\" (the model of target "
                                     "gear 2)") != NULL);
  assert_int_equal(rc_status_exit_code(events_of(f, cycle_file(f, "m1.yaml", csv,
                                        "  per_gear: {2: {synchronizer.alpha_c: 0.14}}\n", ""))),
                   2);
  assert_int_equal(events_of(f, cycle_file(f, "m2.yaml", csv,
                                           "  per_gear: {2: {synchronizer.alpha_c: 0.14 rad}}\n",
                                           "")),
                   RC_OK);
  want_error(f, events_of(f, cycle_file(f, "m3.yaml", csv,
                                        "  per_gear: {3: {clutch_drag.h_cd: 0.41}}\n", "")),
             "m3.yaml:4: cycle.per_gear.3.clutch_drag.h_cd: oil gap 0.41 m",
             "if you meant 0.41 mm, write \"0.41 mm\"");
  want_error(f, events_of(f, cycle_file(f, "m4.yaml", csv,
                                        "  per_gear: {4: {synchronizer.h0: 0.01}}\n", "")),
             "m4.yaml:4: cycle.per_gear.4.synchronizer.h0: cone oil film",
             "if you meant 0.01 mm");
  /* with the spreads: a per_gear angle that self-locks only at a spread's reach,
   * 0.09 + 6*0.0025 = 0.105 (tan 6.1 deg = 0.10687 releases, tan 5.9 deg =
   * 0.10334 does not), blamed on the spread with its 6-sd rule */
  assert_int_equal(events_of(f, cycle_file(f, "m5.yaml", csv,
                                           "  per_gear: {2: {synchronizer.alpha_c: 6.1}}\n",
                                           "spread:\n  synchronizer.mu_solid: normal(0.09, 0.0025)\n")),
                   RC_OK);
  want_error(f, events_of(f, cycle_file(f, "m6.yaml", csv,
                                        "  per_gear: {2: {synchronizer.alpha_c: 5.9}}\n",
                                        "spread:\n  synchronizer.mu_solid: normal(0.09, 0.0025)\n")),
             "cycle.per_gear.2: the model of target gear 2 with its per_gear values is not valid",
             "taken at mean + 6 sd = 0.105");
}

/* spreads on keys the cycle sets: one error naming them all */
static void test_spread_on_cycle_keys(void **state) {
  fx *f = *state;
  const char *csv = "t_s,v_kmh\n0,0\n1,50\n";
  want_error(f,
             events_of(f, cycle_file(f, "s1.yaml", csv, "",
                                     "spread:\n  scenario.w_cc: ±5%\n  scenario.T_oil: uniform(20, 30)\n")),
             "scenario.w_cc, scenario.T_oil", "the cycle sets these keys");
  want_error(f,
             events_of(f, cycle_file(f, "s2.yaml", csv, "  per_gear: {2: {synchronizer.R_c: 0.045}}\n",
                                     "spread:\n  synchronizer.R_c: ±5%\n")),
             "cycle.per_gear.2.synchronizer.R_c", "also spread");
}

/* the reference lists every key */
static void test_reference(void **state) {
  (void)state;
  char *buf = NULL;
  size_t len = 0;
  FILE *out = open_memstream(&buf, &len);
  rc_cycle_write_reference(out);
  fclose(out);
  const char *keys[] = {"cycle.speed", "cycle.vehicle.r_dyn", "cycle.shift.a_pre", "cycle.oil.tau",
                        "cycle.life_km", "cycle.per_gear.G.KEY", "cycle.oil`",
                        "| `cycle.w_oc_ratio_up` | - | absent: w_oc_ratio | beyond SPEC 10"};
  for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++) assert_non_null(strstr(buf, keys[i]));
  free(buf);
}

/* the text of one rc_cycle_print_set call */
static void printed_set(const char *path, rc_param_id id, double value, char *buf, size_t size) {
  FILE *f = tmpfile();
  assert_non_null(f);
  rc_cycle_print_set(f, path, id, value);
  rewind(f);
  size_t n = fread(buf, 1, size - 1, f);
  buf[n] = '\0';
  fclose(f);
}

/* an event's --set options carry the shortest text that reads back to the value,
 * with the unit of the key */
static void test_print_set(void **state) {
  (void)state;
  char text[256];
  printed_set("synchronizer.mu_solid", RC_P_mu_solid, 0.09, text, sizeof text);
  assert_string_equal(text, " --set synchronizer.mu_solid=0.09");
  printed_set("solver.dt", RC_P_dt, 1e-5, text, sizeof text);
  assert_string_equal(text, " --set 'solver.dt=1e-05 s'");
  /* 2000 rpm in rad/s needs all 17 digits */
  printed_set("scenario.w_cc", RC_P_w_cc, 2000 * 2 * 3.14159265358979323846 / 60, text,
              sizeof text);
  assert_string_equal(text, " --set 'scenario.w_cc=209.43951023931953 rad/s'");
  printed_set("scenario.T_oil", RC_P_T_oil, -7.5, text, sizeof text);
  assert_string_equal(text, " --set 'scenario.T_oil=-7.5 degC'");
}

#define T(f) cmocka_unit_test_setup_teardown(f, setup, teardown)

int main(void) {
  const struct CMUnitTest tests[] = {
      T(test_wltc_check_values), T(test_oil_by_hand),   T(test_repeat_doubles),
      T(test_constant_speed),    T(test_stays_in_seventh), T(test_oil_none),
      T(test_per_gear),          T(test_bad_traces),    T(test_bad_keys),
      T(test_spread_on_cycle_keys), T(test_reference), T(test_per_gear_model_checks),
      T(test_direction_by_hand), T(test_w_oc_ratio_up),
      cmocka_unit_test(test_print_set),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

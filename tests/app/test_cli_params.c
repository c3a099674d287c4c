/* test_cli_params.c - `railcal params check` run as a user would (issue 18
 * item 4): it runs exactly the checks `railcal tune` runs before its first
 * evaluation, so every file tune refuses, params check refuses with the same
 * exit code 2 and the same message (file:line:key); a file tune accepts, it
 * calls valid. The cases are the refusals of tune: a cyclic base: in a point
 * file, a directory as point file, another controller.mode in a point, a
 * spread key as tunable (in the file and at a point), inverted bounds, a start
 * outside them, constraints with an algorithm that cannot take them, a front:
 * that is no constraint, a validation seed equal to the sample seed, a bound
 * that can never hold, a point whose own tune: section has other bounds, more
 * points than a tune takes, no tunables left after `tunables: none`, and no
 * point the actuator can synchronize. */
#include "util/rc_cli_fixture.h"
#include "util/rc_tmpdir.h"

#define DOWNSHIFT RC_SOURCE_DIR "/params/scenarios/downshift_3_2_supervisor.yaml"
#define SINGLE_PI RC_SOURCE_DIR "/params/scenarios/downshift_3_2_single_pi.yaml"

static int teardown(void **state) {
  rc_fx *fx = *state;
  char dir[sizeof fx->dir];
  snprintf(dir, sizeof dir, "%s", fx->dir);
  int r = fx_teardown(state);
  rc_rm_tree(dir);
  return r;
}

/* a small tuning file named name; head goes below base:, extra into tune: */
static const char *tune_file(rc_fx *fx, const char *name, const char *head, const char *extra,
                             const char *tunables) {
  char text[4096];
  snprintf(text, sizeof text,
           "base: %s\n"
           "%s"
           "spread:\n"
           "  scenario.z: uniform(-pitch/2, pitch/2)\n"
           "tune:\n"
           "  samples: 8\n"
           "  maxeval: 4\n"
           "  validation: {samples: 10, seed: 77}\n"
           "%s"
           "  tunables:\n"
           "%s",
           DOWNSHIFT, head, extra,
           tunables ? tunables : "    controller.presync.Kp: {lower: 10, upper: 300}\n");
  return fx_write(fx, name, text);
}

/* stderr without "railcal: " or "railcal tune: " */
static const char *message(const rc_cmd *c) {
  const char *m = c->err;
  if (!strncmp(m, "railcal tune: ", 14)) return m + 14;
  if (!strncmp(m, "railcal: ", 9)) return m + 9;
  return m;
}

/* tune refuses file with exit 2 and a message holding want (and, when line > 0,
 * naming at:line); params check refuses it with the same exit code and message */
static void same_refusal(rc_fx *fx, const char *file, const char *at, int line, const char *want) {
  char out[PATH_MAX];
  snprintf(out, sizeof out, "%s/never_written.yaml", fx->dir);
  rc_cmd *t = RUN(fx, "tune", file, "--out", out, "--quiet");
  want_exit(t, 2);
  want_has(t->err, want);
  if (line > 0) {
    char where[PATH_MAX + 32];
    snprintf(where, sizeof where, "%s:%d: ", at, line);
    want_has(t->err, where);
  }
  rc_cmd *p = RUN(fx, "params", "check", file);
  want_exit(p, 2);
  assert_string_equal(message(p), message(t));
  assert_true(access(out, F_OK) != 0);
}

static void test_tune_refusals(void **state) {
  rc_fx *fx = *state;
  const char *t;
  /* operating points: a cyclic base chain, a directory, another mode, a spread tunable */
  fx_write(fx, "cyc1.yaml", "base: cyc2.yaml\n");
  fx_write(fx, "cyc2.yaml", "base: cyc1.yaml\n");
  t = tune_file(fx, "p_cyc.yaml", "", "  points:\n    a: {file: cyc1.yaml}\n", NULL);
  same_refusal(fx, t, NULL, 0, "is already in the base chain (a cycle)");
  want_has(fx->cmds[fx->n_cmds - 1].err, "operating point a, named at ");
  char dir[PATH_MAX];
  snprintf(dir, sizeof dir, "%s/adir", fx->dir);
  assert_int_equal(mkdir(dir, 0755), 0);
  t = tune_file(fx, "p_dir.yaml", "", "  points:\n    a: {file: adir}\n", NULL);
  same_refusal(fx, t, t, 9, "/adir is a directory; expected a parameter file");
  t = tune_file(fx, "p_mode.yaml", "", "  points:\n    a: {file: " SINGLE_PI "}\n", NULL);
  same_refusal(fx, t, t, 9, "has controller.mode: single_pi, the tuned file supervisor");
  tune_file(fx, "p_ok.yaml", "", "", NULL);
  fx_write(fx, "pt_spread.yaml", "base: p_ok.yaml\nspread:\n  controller.presync.Kp: ±10%\n");
  t = tune_file(fx, "p_sp.yaml", "", "  points:\n    a: {file: pt_spread.yaml}\n", NULL);
  same_refusal(fx, t, t, 9, "spreads the tunable controller.presync.Kp");
  /* a point whose own tune: section has other bounds: blamed on its own line */
  char text[1024];
  snprintf(text, sizeof text,
           "base: %s\ntune:\n  tunables:\n    controller.presync.Kp: {lower: 20, upper: 300}\n",
           DOWNSHIFT);
  const char *wide = fx_write(fx, "wide.yaml", text);
  t = tune_file(fx, "p_wide.yaml", "", "  points:\n    a: {file: wide.yaml}\n", NULL);
  same_refusal(fx, t, wide, 4, "tune.tunables.controller.presync.Kp: [20, 300] in operating point a");
  /* an error in a point's base chain: blamed on that file's line */
  snprintf(text, sizeof text, "base: %s\nsynchronizer: {mu_solidd: 0.1}\n", DOWNSHIFT);
  const char *bad_base = fx_write(fx, "bad_base.yaml", text);
  fx_write(fx, "pt_bad.yaml", "base: bad_base.yaml\n");
  t = tune_file(fx, "p_bad.yaml", "", "  points:\n    a: {file: pt_bad.yaml}\n", NULL);
  same_refusal(fx, t, bad_base, 2, "synchronizer.mu_solidd");
  want_has(fx->cmds[fx->n_cmds - 1].err, "(operating point a, named at ");
  assert_true(strncmp(message(&fx->cmds[fx->n_cmds - 1]), bad_base, strlen(bad_base)) == 0);
  /* a bound that can never hold in a point's own section: its file and line */
  snprintf(text, sizeof text,
           "base: %s\ntune:\n  constraints:\n    E_f: {mean: -5 J}\n"
           "  tunables:\n    controller.presync.Kp: {lower: 10, upper: 300}\n",
           DOWNSHIFT);
  const char *neg = fx_write(fx, "neg.yaml", text);
  t = tune_file(fx, "p_neg.yaml", "", "  points:\n    a: {file: neg.yaml}\n", NULL);
  same_refusal(fx, t, neg, 4, "tune.constraints.E_f.mean: -5 J can never hold");

  /* the file itself */
  t = tune_file(fx, "spread_tuned.yaml", "", "",
                "    controller.presync.Kp: {lower: 10, upper: 300}\n");
  fx_write(fx, "spread_tuned2.yaml", "base: spread_tuned.yaml\nspread:\n"
                                     "  controller.presync.Kp: ±10%\n");
  t = fx_path(fx, "spread_tuned2.yaml");
  same_refusal(fx, t, NULL, 0, "controller.presync.Kp");
  t = tune_file(fx, "inverted.yaml", "", "", "    controller.presync.Kp: {lower: 300, upper: 10}\n");
  same_refusal(fx, t, t, 9, "tune.tunables.controller.presync.Kp");
  t = tune_file(fx, "start.yaml", "", "",
                "    controller.presync.Kp: {lower: 10, upper: 30, start: 40}\n");
  same_refusal(fx, t, t, 9, "tune.tunables.controller.presync.Kp");
  t = tune_file(fx, "algo.yaml", "", "  algorithm: CRS2_LM+BOBYQA\n  constraints:\n"
                "    v_ring: {p99: 0.5 m/s}\n", NULL);
  same_refusal(fx, t, t, 8, "tune.algorithm: CRS2_LM does not take the inequality constraint");
  t = tune_file(fx, "front.yaml", "", "  front: E_f:mean\n  population: 5\n  constraints:\n"
                "    v_ring: {p99: 0.5 m/s}\n", NULL);
  same_refusal(fx, t, t, 8, "E_f:mean: not a constraint of");
  t = tune_file(fx, "seed.yaml", "", "  seed: 77\n", NULL);
  same_refusal(fx, t, NULL, 0, "validation");
  t = tune_file(fx, "never.yaml", "", "  population: 5\n  constraints:\n"
                "    blocking_safety: {max: -1}\n", NULL);
  same_refusal(fx, t, t, 10, "tune.constraints.blocking_safety.max: -1 can never hold");
  /* no point the actuator can synchronize: the bounds hold the sync current too low */
  t = tune_file(fx, "sync.yaml", "controller: {sync: {I_sync: 0.22, I_sync0: 0.2}}\n", "",
                "    controller.sync.I_sync: {lower: 0.2, upper: 0.25}\n");
  same_refusal(fx, t, NULL, 0, "exceeds the most cone torque the actuator can give");
  /* every tunable removed by an overlay */
  fx_write(fx, "none.yaml", "base: p_ok.yaml\ntune:\n  tunables: none\n");
  same_refusal(fx, fx_path(fx, "none.yaml"), NULL, 0, "no tunables");

  /* what tune accepts, params check calls valid */
  t = fx_path(fx, "p_ok.yaml");
  rc_cmd *c = RUN(fx, "params", "check", t);
  want_exit(c, 0);
  want_has(c->out, "is a valid parameter set");
}

/* `none` for every list-like key of an overlay (issue 18 item 5): constraints,
 * constraints.METRIC, points, points.NAME and tunables drop what the base gave,
 * seen in what tune then runs; `none` beside an entry below it in one file is
 * refused at that entry's line */
static void test_list_none(void **state) {
  rc_fx *fx = *state;
  char text[2048];
  snprintf(text, sizeof text, "base: %s\nspread:\n  scenario.z: uniform(-pitch/2, pitch/2)\n",
           DOWNSHIFT);
  fx_write(fx, "lb_pt.yaml", text);
  tune_file(fx, "lb.yaml", "",
            "  population: 5\n"
            "  constraints:\n    v_ring: {p99: 0.5 m/s}\n    E_f: {mean: 0.2 kJ}\n"
            "  points:\n    a: {file: lb_pt.yaml}\n    b: {file: lb_pt.yaml, weight: 2}\n",
            NULL);
  static const struct {
    const char *name, *tune;
    const char *algorithm;
    int n_con, n_pts;
  } cases[] = {
      {"o_base.yaml", "  population: 5\n", "ISRES+COBYLA", 2, 2},
      {"o_con.yaml", "  constraints: none\n", "CRS2_LM+BOBYQA", 0, 2},
      {"o_metric.yaml", "  constraints: {v_ring: none}\n", "ISRES+COBYLA", 1, 2},
      {"o_pts.yaml", "  points: none\n", "ISRES+COBYLA", 2, 0},
      {"o_pt.yaml", "  points: {a: none}\n", "ISRES+COBYLA", 2, 1},
  };
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    snprintf(text, sizeof text, "base: lb.yaml\ntune:\n%s", cases[i].tune);
    const char *o = fx_write(fx, cases[i].name, text);
    char out[PATH_MAX];
    snprintf(out, sizeof out, "%s/t%zu.yaml", fx->dir, i);
    want_exit(RUN(fx, "params", "check", o), 0);
    rc_cmd *c = RUN(fx, "tune", o, "--out", out, "--json", "--quiet");
    want_exit(c, 0);
    const rc_jvalue *j = fx_json(fx, c->out);
    assert_string_equal(jstr(j, "algorithm"), cases[i].algorithm);
    const rc_jvalue *con = rc_json_member(j, "constraints"), *pts = rc_json_member(j, "points");
    assert_int_equal(con ? con->n : 0, cases[i].n_con);
    assert_int_equal(pts ? pts->n : 0, cases[i].n_pts);
    if (cases[i].n_pts == 1) assert_string_equal(jstr(&pts->values[0], "name"), "b");
    if (cases[i].n_con == 1) assert_string_equal(jstr(&con->values[0], "metric"), "E_f");
  }
  const char *both = fx_write(fx, "o_both.yaml",
                              "base: lb.yaml\ntune:\n  constraints: none\n"
                              "  constraints.E_f: {mean: 90 J}\n");
  same_refusal(fx, both, both, 4, "constraints: none (line 3) and constraints.E_f.mean in the "
                                  "same file");
}

/* a bound that can never hold (issue 18 item 6): refused at load time at its
 * file:line:key, by tune and params check alike, before any evaluation */
static void test_impossible_bounds(void **state) {
  rc_fx *fx = *state;
  static const struct {
    const char *con, *want;
  } cases[] = {
      {"    E_f: {mean: -5 J}\n", "tune.constraints.E_f.mean: -5 J can never hold: E_f is never "
                                  "negative; expected a bound >= 0 J"},
      {"    blocking_safety: {max: -1}\n", "tune.constraints.blocking_safety.max: -1 can never "
                                          "hold"},
      {"    t_override: {p99: -1 ms}\n", "tune.constraints.t_override.p99: -1 ms can never hold"},
      {"    blockout_rate: {rate: 1.5}\n", "tune.constraints.blockout_rate.rate: 1.5 is outside "
                                           "[0, 1]"},
      {"    blockout_rate: {upper95: -0.1}\n", "is outside [0, 1]"},
  };
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    char extra[256], name[32];
    snprintf(extra, sizeof extra, "  population: 5\n  constraints:\n%s", cases[i].con);
    snprintf(name, sizeof name, "never%zu.yaml", i);
    const char *t = tune_file(fx, name, "", extra, NULL);
    same_refusal(fx, t, t, 10, cases[i].want);
  }
  /* a signed metric may take a negative bound */
  const char *ok = tune_file(fx, "signed.yaml", "",
                             "  population: 5\n  constraints:\n    w_lockin: {max: -1 rad/s}\n",
                             NULL);
  want_exit(RUN(fx, "params", "check", ok), 0);
}

/* the section's size (issue 18 item 17): the loader holds what its real limits
 * allow, so 8 points (RC_TUNE_PTS_MAX) with 16 constraints (RC_TUNE_CON_MAX)
 * restated by every file of a chain of 4 load (before: "more than 128 keys in
 * tune:"), and the 9th point or the 17th constraint is refused at its line
 * naming the limit */
static void test_section_limits(void **state) {
  rc_fx *fx = *state;
  char text[8192], pt[1024];
  snprintf(pt, sizeof pt, "base: %s\nspread:\n  scenario.z: uniform(-pitch/2, pitch/2)\n",
           DOWNSHIFT);
  fx_write(fx, "lim_pt.yaml", pt);
  static const char *const metrics[] = {"v_ring", "E_f", "P_f_peak"};
  static const char *const bounds[] = {"0.6 m/s", "0.3 kJ", "5 kW"};
  static const char *const stats[] = {"mean", "p50", "p90", "p95", "p99", "max", "cvar95"};
  /* the full section: 8 points, 16 constraints */
  char section[6144] = "  population: 5\n  points:\n";
  for (int k = 0; k < 8; k++)
    snprintf(section + strlen(section), sizeof section - strlen(section),
             "    p%d: {file: lim_pt.yaml, weight: %d}\n", k, k + 1);
  strcat(section, "  constraints:\n");
  int n_con = 0;
  for (int m = 0; m < 3; m++)
    for (int q = 0; q < 7 && n_con < 16; q++, n_con++)
      snprintf(section + strlen(section), sizeof section - strlen(section),
               "    %s.%s: %s\n", metrics[m], stats[q], bounds[m]);
  const char *base = tune_file(fx, "lim0.yaml", "", section, NULL);
  /* three overlays, each restating the whole section */
  for (int f = 1; f <= 3; f++) {
    char name[32];
    snprintf(text, sizeof text, "base: lim%d.yaml\ntune:\n%s  tunables:\n"
             "    controller.presync.Kp: {lower: 10, upper: 300}\n", f - 1, section);
    snprintf(name, sizeof name, "lim%d.yaml", f);
    base = fx_write(fx, name, text);
  }
  rc_cmd *c = RUN(fx, "params", "check", base);
  want_exit(c, 0);
  /* one point more: refused at the 9th point's line */
  snprintf(text, sizeof text, "base: lim3.yaml\ntune:\n  points:\n    p8: {file: lim_pt.yaml}\n");
  const char *nine = fx_write(fx, "lim_9pts.yaml", text);
  same_refusal(fx, nine, nine, 4, "tune.points.p8.file: more than 8 points; expected at most 8");
  snprintf(text, sizeof text, "base: lim3.yaml\ntune:\n  constraints:\n    P_f_peak.p99: 5 kW\n");
  const char *more = fx_write(fx, "lim_17con.yaml", text);
  same_refusal(fx, more, more, 4, "more than 16 constraints; expected at most 16");
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_tune_refusals, fx_setup, teardown),
      cmocka_unit_test_setup_teardown(test_list_none, fx_setup, teardown),
      cmocka_unit_test_setup_teardown(test_impossible_bounds, fx_setup, teardown),
      cmocka_unit_test_setup_teardown(test_section_limits, fx_setup, teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

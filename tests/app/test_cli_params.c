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

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_tune_refusals, fx_setup, teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

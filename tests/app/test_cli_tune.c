/* test_cli_tune.c - `railcal tune` run as a user would: the help, bad input
 * with its file:line:key message, a small tuning run with every output (the
 * JSON with validation before/after, the overlay that `sim` runs, the DCM file
 * that parses back to the JSON's numbers, the history CSV, the database), the
 * same trace again with the same seed, refusals of existing outputs, the
 * constraint, Ctrl-C writing the best so far, a second tune on a --db being
 * written refused, and a full disk (what is safe, no history left, --resume). Every run is small: a few evaluations of a few samples. */
#include "params/rc_params.h"
#include "util/rc_cli_fixture.h"
#include "util/rc_lock_probe.h"
#include "util/rc_small_fs.h"
#include "util/rc_tmpdir.h"

#include <dirent.h>

#define DOWNSHIFT RC_SOURCE_DIR "/params/scenarios/downshift_3_2_supervisor.yaml"

/* teardown that also removes what the listed files leave (a report directory) */
static int fx_teardown_tree(void **state) {
  rc_fx *fx = *state;
  char dir[sizeof fx->dir];
  snprintf(dir, sizeof dir, "%s", fx->dir);
  int r = fx_teardown(state);
  rc_rm_tree(dir);
  return r;
}

/* a small tuning file: 8 samples, a few evaluations; extra goes into tune: */
static const char *tune_file(rc_fx *fx, const char *name, const char *extra) {
  char text[4096];
  snprintf(text, sizeof text,
           "base: %s\n"
           "spread:\n"
           "  scenario.z: uniform(-pitch/2, pitch/2)\n"
           "  clutch_drag.mu_cd: ±20%%\n"
           "tune:\n"
           "  samples: 8\n"
           "  maxeval: 6\n"
           "  w_blockout: 10\n"
           "  validation: {samples: 10, seed: 77}\n"
           "%s"
           "  tunables:\n"
           "    controller.presync.Kp: {lower: 10, upper: 300}\n"
           "    controller.sync.I_sync0: {lower: 0.3, upper: 1.0}\n"
           "    controller.index.Ki: {lower: 0, upper: 100000}\n",
           DOWNSHIFT, extra);
  return fx_write(fx, name, text);
}

/* the figures object {n, objective, mean_t_engage, p95_t_engage, blockout_rate,
 * blockout_ci: [lo, hi]} */
static void want_figures(const rc_jvalue *o, double n) {
  assert_non_null(o);
  assert_true(jnum(o, "n") == n);
  assert_true(jnum(o, "objective") > 0);
  double mean = jnum(o, "mean_t_engage"), p95 = jnum(o, "p95_t_engage");
  assert_true(mean > 0.05 && mean < 1 && p95 >= mean * 0.5 && p95 < 1);
  double rate = jnum(o, "blockout_rate");
  const rc_jvalue *ci = rc_json_member(o, "blockout_ci");
  assert_non_null(ci);
  assert_int_equal(ci->type, RC_J_ARRAY);
  assert_int_equal(ci->n, 2);
  assert_true(ci->values[0].number <= rate && rate <= ci->values[1].number);
  assert_true(ci->values[1].number > 0);
}

/* FESTWERT values of a DCM file, by LANGNAME; NaN when the key is missing */
static double dcm_value(const char *text, const char *key) {
  char needle[256];
  snprintf(needle, sizeof needle, "LANGNAME \"%s\"\n", key);
  const char *at = strstr(text, needle);
  if (!at) return NAN;
  at = strstr(at, "WERT ");
  if (!at) return NAN;
  return strtod(at + 5, NULL);
}

static void test_help(void **state) {
  rc_fx *fx = *state;
  rc_cmd *c = RUN(fx, "tune", "--help");
  want_exit(c, 0);
  static const char *const options[] = {"--samples", "--algorithm", "--maxeval", "--maxtime",
                                        "--seed", "--out", "--dcm", "--db", "--history",
                                        "--validation-samples", "--validation-seed",
                                        "--threads", "--force", "--json", "--quiet",
                                        "--help", "130"};
  for (size_t i = 0; i < sizeof options / sizeof options[0]; i++) want_has(c->out, options[i]);
  c = RUN(fx, "--help");
  want_exit(c, 0);
  want_has(c->out, "tune FILE");
}

static void test_bad_input(void **state) {
  rc_fx *fx = *state;
  want_exit(RUN(fx, "tune"), 2);
  want_exit(RUN(fx, "tune", DOWNSHIFT, "--bogus"), 2);
  want_exit(RUN(fx, "tune", DOWNSHIFT, "--samples", "0"), 2);
  want_exit(RUN(fx, "tune", DOWNSHIFT, "--maxtime", "-1"), 2);
  rc_cmd *c = RUN(fx, "tune", DOWNSHIFT, "--set", "scenario.z=1");
  want_exit(c, 2);
  want_has(c->err, "write the overrides into a file");
  /* no tune: section */
  c = RUN(fx, "tune", DOWNSHIFT, "--out", fx_path(fx, "x.yaml"));
  want_exit(c, 2);
  want_has(c->err, "no tune: section");
  /* an error in the section names file, line and key */
  const char *bad = tune_file(fx, "bad.yaml", "  objective: fastest\n");
  c = RUN(fx, "tune", bad, "--out", fx_path(fx, "y.yaml"));
  want_exit(c, 2);
  assert_true(has_location(c->err, bad, 10));
  want_has(c->err, "tune.objective: \"fastest\" is not a valid value");
  const char *bad2 = fx_write(fx, "bad2.yaml",
                              "base: " DOWNSHIFT "\n"
                              "tune:\n"
                              "  tunables:\n"
                              "    synchronizer.mu_solid: {lower: 0.05, upper: 0.1}\n");
  c = RUN(fx, "tune", bad2, "--out", fx_path(fx, "y.yaml"));
  want_exit(c, 2);
  assert_true(has_location(c->err, bad2, 4));
  want_has(c->err, "tune.tunables.synchronizer.mu_solid: not a tunable");
  /* the algorithm from the command line is named as such */
  const char *ok = tune_file(fx, "ok.yaml", "");
  /* more threads than 4x the CPUs (and the fixed 1024) refused, naming the option */
  c = RUN(fx, "tune", ok, "--threads", "1025", "--out", fx_path(fx, "y.yaml"));
  want_exit(c, 2);
  want_has(c->err, "railcal tune: --threads 1025 is more than ");
  c = RUN(fx, "tune", ok, "--algorithm", "SIMPLEX", "--out", fx_path(fx, "y.yaml"));
  want_exit(c, 2);
  want_has(c->err, "--algorithm: tune.algorithm: unknown algorithm \"SIMPLEX\"");
  /* a global search with no limit: the limit is named, where it was given */
  c = RUN(fx, "tune", ok, "--maxeval", "0", "--out", fx_path(fx, "y.yaml"));
  want_exit(c, 2);
  want_has(c->err, "--maxeval: tune.maxeval: CRS2_LM is a global search and stops only on "
                   "maxeval or maxtime");
  const char *nolimit = tune_file(fx, "nolimit.yaml", "  maxtime: 0\n");
  c = RUN(fx, "tune", nolimit, "--maxeval", "0", "--out", fx_path(fx, "y.yaml"));
  want_exit(c, 2);
  want_has(c->err, "--maxeval: tune.maxeval: ");
  c = RUN(fx, "tune", ok, "--samples", "50", "--out", fx_path(fx, "y.yaml"));
  want_exit(c, 2);
  want_has(c->err, "10 validation samples are fewer than the 50 of the sample set (--samples)");
}

/* one small run: every output, and their numbers agree */
static void test_small_run(void **state) {
  rc_fx *fx = *state;
  const char *file = tune_file(fx, "t.yaml", "");
  const char *out = fx_path(fx, "tuned.yaml"), *dcm = fx_path(fx, "tuned.dcm");
  const char *hist = fx_path(fx, "tuned_history.csv"), *db = fx_path(fx, "t.db");
  fx_path(fx, "t.db-wal");
  fx_path(fx, "t.db-shm");
  rc_cmd *c = RUN(fx, "tune", file, "--out", out, "--db", db, "--json");
  want_exit(c, 0);
  const rc_jvalue *j = fx_json(fx, c->out);
  assert_string_equal(jstr(j, "algorithm"), "CRS2_LM+BOBYQA");
  assert_string_equal(jstr(j, "status"), "done");
  assert_string_equal(jstr(j, "objective_kind"), "mean");
  double evals = jnum(j, "evaluations");
  assert_true(evals >= 2 && evals <= 6);
  assert_true(jnum(j, "wall_time") > 0);
  want_figures(rc_json_member(rc_json_member(j, "validation"), "before"), 10);
  want_figures(rc_json_member(rc_json_member(j, "validation"), "after"), 10);
  want_figures(rc_json_member(rc_json_member(j, "in_sample"), "before"), 8);
  want_figures(rc_json_member(rc_json_member(j, "in_sample"), "after"), 8);
  /* the synchronization check: 10.34 N m of drag at sync against 14.85 N m of cone
   * torque at I_max (docs/model.md, Table 2) */
  const rc_jvalue *sc = rc_json_member(j, "sync_check");
  assert_non_null(sc);
  assert_int_equal(sc->type, RC_J_ARRAY);
  assert_int_equal(sc->n, 1);
  assert_int_equal(rc_json_member(&sc->values[0], "feasible")->type, RC_J_TRUE);
  want_jnull(&sc->values[0], "point");
  assert_close(jnum(&sc->values[0], "drag"), 10.3434, 1e-3);
  assert_close(jnum(&sc->values[0], "cone_max"), 14.8477, 1e-3);
  assert_string_equal(jstr(&sc->values[0], "current_from"), "actuator.I_max");
  assert_int_equal(rc_json_member(j, "all_points_feasible")->type, RC_J_TRUE);
  double before = jnum(rc_json_member(rc_json_member(j, "in_sample"), "before"), "objective");
  double after = jnum(rc_json_member(rc_json_member(j, "in_sample"), "after"), "objective");
  assert_true(after <= before);
  /* export reads the tuning database that report reads */
  rc_cmd *e = RUN(fx, "export", db, "--csv", "--table", "tune_gains");
  want_exit(e, 0);
  want_has(e->out, "key,unit,lower,upper,start,tuned,state,samples_in_state,at_bound\n");
  /* no --table: a tuning database has no samples; the error asks for a table
   * by name and lists them (an explicit --table samples: the plain refusal) */
  e = RUN(fx, "export", db, "--csv");
  want_exit(e, 2);
  want_empty(e->out);
  want_has(e->err, " has no samples table (the default: it holds no sweep); name the table "
                   "to export with --table, one of: tune_gains, tune_history, tune_replay, ");
  e = RUN(fx, "export", db, "--csv", "--table", "samples");
  want_exit(e, 2);
  want_has(e->err, "has no table \"samples\" to export; its tables: tune_gains, tune_history, ");
  /* the progress went to stderr */
  want_has(c->err, "tune: ");
  want_has(c->err, "evaluations  best ");
  /* tuned: the JSON, the overlay and the DCM file hold the same doubles */
  const rc_jvalue *tuned = rc_json_member(j, "tuned");
  assert_non_null(tuned);
  assert_int_equal(tuned->n, 3);
  rc_param_set *set = malloc(sizeof *set);
  assert_non_null(set);
  rc_diag diag = {{0}};
  rc_status st = rc_params_load(out, NULL, 0, set, &diag);
  if (st != RC_OK) print_error("%s\n", diag.msg);
  assert_int_equal(st, RC_OK);
  char *dcm_text = read_text(dcm);
  assert_non_null(dcm_text);
  assert_int_equal(strncmp(dcm_text, "KONSERVIERUNG_FORMAT 2.0\n", 25), 0);
  for (int i = 0; i < tuned->n; i++) {
    const char *key = tuned->keys[i];
    double v = tuned->values[i].number;
    int id = rc_param_find(key);
    assert_true(id >= 0);
    double in_overlay = rc_param_get(&set->p, (rc_param_id)id, 0);
    double in_dcm = dcm_value(dcm_text, key);
    assert_memory_equal(&in_overlay, &v, sizeof v);
    assert_memory_equal(&in_dcm, &v, sizeof v);
  }
  free(dcm_text);
  free(set);
  /* the history: a header and one row per evaluation */
  char *h = read_text(hist);
  assert_non_null(h);
  int lines = 0;
  for (const char *p = h; *p; p++) lines += *p == '\n';
  assert_int_equal(lines, (int)evals + 1);
  static const char head[] =
      "eval,stage,objective,mean_t_engage,p95_t_engage,blockout_rate,violation,"
      "controller.presync.Kp,controller.sync.I_sync0,controller.index.Ki\n"
      "1,start,";
  assert_int_equal(strncmp(h, head, strlen(head)), 0);
  /* sim runs the overlay: the same run, bit for bit, as the tune file with
   * each tuned value set on the command line, and (the tuned values moved off
   * the start point) another run than the untuned file's */
  c = RUN(fx, "sim", out, "--json");
  want_exit(c, 0);
  want_empty(c->err);
  {
    const char *argv[16] = {"sim", file};
    char sets[3][128];
    int argc = 2;
    for (int i = 0; i < tuned->n; i++) {
      snprintf(sets[i], sizeof sets[i], "%s=%.17g", tuned->keys[i], tuned->values[i].number);
      argv[argc++] = "--set";
      argv[argc++] = sets[i];
    }
    argv[argc++] = "--json";
    argv[argc] = NULL;
    rc_cmd *by_hand = fx_run(fx, argv);
    want_exit(by_hand, 0);
    want_same(c->out, by_hand->out, "sim of the overlay vs the tuned values by --set");
    rc_cmd *untuned = RUN(fx, "sim", file, "--json");
    want_exit(untuned, 0);
    if (after < before) assert_true(strcmp(untuned->out, c->out) != 0);
  }
  /* the same command again gives the same trace */
  const char *out2 = fx_path(fx, "again.yaml");
  fx_path(fx, "again.dcm");
  const char *hist2 = fx_path(fx, "again_history.csv");
  c = RUN(fx, "tune", file, "--out", out2, "--quiet", "--threads", "1");
  want_exit(c, 0);
  want_empty(c->err);
  want_has(c->out, "validation  after");
  char *h2 = read_text(hist2);
  want_same(h, h2, "history of the same run");
  free(h);
  free(h2);
  /* existing outputs are refused before any work, replaced with --force */
  c = RUN(fx, "tune", file, "--out", out, "--quiet");
  want_exit(c, 2);
  want_has(c->err, "exists");
  c = RUN(fx, "tune", file, "--out", out2, "--db", db, "--quiet", "--force");
  want_exit(c, 2);
  want_has(c->err, "already holds a tuning run");
  c = RUN(fx, "tune", file, "--out", out2, "--quiet", "--force", "--maxeval", "1");
  want_exit(c, 0);
  c = RUN(fx, "tune", file, "--out", file, "--quiet", "--force");
  want_exit(c, 2);
  want_has(c->err, "is the tuned parameter file, an input of this command");
}

/* the constraint: the default becomes ISRES+COBYLA; BOBYQA cannot take it */
static void test_constraint(void **state) {
  rc_fx *fx = *state;
  const char *file = tune_file(fx, "c.yaml", "  max_blockout_rate: 0\n  population: 5\n");
  const char *out = fx_path(fx, "c_tuned.yaml");
  fx_path(fx, "c_tuned.dcm");
  fx_path(fx, "c_tuned_history.csv");
  rc_cmd *c = RUN(fx, "tune", file, "--out", out, "--json", "--quiet");
  want_exit(c, 0);
  const rc_jvalue *j = fx_json(fx, c->out);
  assert_string_equal(jstr(j, "algorithm"), "ISRES+COBYLA");
  assert_true(jnum(j, "max_blockout_rate") == 0);
  assert_true(jnum(rc_json_member(rc_json_member(j, "in_sample"), "after"), "blockout_rate") == 0);
  c = RUN(fx, "tune", file, "--out", fx_path(fx, "c2.yaml"), "--algorithm", "BOBYQA");
  want_exit(c, 2);
  want_has(c->err, "BOBYQA does not take the inequality constraint");
}

/* the history's feasibility (issue 18 item 2): the violation column in the CSV
 * and the database, the tuned gains the best feasible evaluation, and the
 * report's convergence plot titled by it with the infeasible ones apart */
static void test_history_feasibility(void **state) {
  rc_fx *fx = *state;
  const char *file = tune_file(fx, "h.yaml",
                               "  population: 5\n"
                               "  constraints:\n    v_ring: {p99: 0.3 m/s}\n");
  const char *out = fx_path(fx, "h_tuned.yaml"), *hist = fx_path(fx, "h_tuned_history.csv");
  const char *db = fx_path(fx, "h.db");
  fx_path(fx, "h_tuned.dcm");
  fx_path(fx, "h.db-wal");
  fx_path(fx, "h.db-shm");
  rc_cmd *c = RUN(fx, "tune", file, "--out", out, "--db", db, "--maxeval", "12", "--json",
                  "--quiet");
  want_exit(c, 0);
  const rc_jvalue *j = fx_json(fx, c->out);
  int best = (int)jnum(j, "best_eval");
  char *csv = read_text(hist);
  assert_non_null(csv);
  want_has(csv, "eval,stage,objective,mean_t_engage,p95_t_engage,blockout_rate,violation,"
                "controller.presync.Kp,");
  /* every row: its violation; the best feasible one is the tuned gains' */
  int rows = 0, bad = 0, best_feasible = -1, best_any = -1;
  double fmin = INFINITY, amin = INFINITY;
  for (char *line = strchr(csv, '\n') + 1; *line; line = strchr(line, '\n') + 1) {
    int eval;
    char stage[32];
    double obj, mean, p95, rate, viol;
    assert_int_equal(sscanf(line, "%d,%31[^,],%lf,%lf,%lf,%lf,%lf,", &eval, stage, &obj, &mean,
                            &p95, &rate, &viol), 7);
    rows++;
    bad += viol > 0;
    if (viol <= 0 && obj < fmin) fmin = obj, best_feasible = eval;
    if (obj < amin) amin = obj, best_any = eval;
  }
  assert_int_equal(rows, 12);
  assert_true(bad > 0 && bad < rows);
  assert_int_equal(best, best_feasible);
  /* an infeasible evaluation beats it (what the plot's title named as "best" before) */
  assert_true(best_any != best_feasible && amin < fmin);
  /* the database holds the same column */
  c = RUN(fx, "export", db, "--csv", "--table", "tune_history");
  want_exit(c, 0);
  assert_string_equal(c->out, csv);
  /* the report: best feasible in the title, the infeasible ones drawn apart */
  const char *dir = fx_path(fx, "h_report");
  c = RUN(fx, "report", db, "--out", dir);
  want_exit(c, 0);
  char gp[PATH_MAX + 32], want[96];
  snprintf(gp, sizeof gp, "%s/tune_convergence.gp", dir);
  char *text = read_text(gp);
  assert_non_null(text);
  snprintf(want, sizeof want, "best feasible %.4g ms at evaluation %d of 12; %d infeasible",
           fmin * 1e3, best, bad);
  want_has(text, want);
  want_has(text, "title \"infeasible (a constraint broken)\"");
  want_has(text, "title \"best feasible so far\"");
  free(text);
  free(csv);
  /* without constraints the column is empty */
  const char *plain = tune_file(fx, "hp.yaml", "");
  out = fx_path(fx, "hp_tuned.yaml");
  hist = fx_path(fx, "hp_tuned_history.csv");
  fx_path(fx, "hp_tuned.dcm");
  want_exit(RUN(fx, "tune", plain, "--out", out, "--quiet"), 0);
  csv = read_text(hist);
  assert_non_null(csv);
  char *row = strchr(csv, '\n') + 1;
  int commas = 0;
  char *p = row;
  while (commas < 6 && *p) commas += *p++ == ',';
  assert_int_equal(*p, ','); /* the 7th field (violation) is empty */
  free(csv);
}


/* constraints: in the JSON with value and margin before and after on both sets,
 * the same for one thread and two, and bad input naming file, line and key */
static void test_constraints(void **state) {
  rc_fx *fx = *state;
  const char *file = tune_file(fx, "k.yaml",
                               "  population: 5\n"
                               "  constraints:\n"
                               "    v_ring: {p99: 0.5 m/s}\n"
                               "    E_f: {mean: 0.2 kJ}\n"
                               "    blockout_rate: {rate: 0}\n");
  char *json[2];
  for (int t = 0; t < 2; t++) {
    char out[64];
    snprintf(out, sizeof out, "k_tuned%d.yaml", t);
    const char *o = fx_path(fx, out);
    snprintf(out, sizeof out, "k_tuned%d.dcm", t);
    fx_path(fx, out);
    snprintf(out, sizeof out, "k_tuned%d_history.csv", t);
    fx_path(fx, out);
    rc_cmd *c = RUN(fx, "tune", file, "--out", o, "--json", "--quiet", "--threads",
                    t ? "2" : "1");
    want_exit(c, 0);
    const rc_jvalue *j = fx_json(fx, c->out);
    assert_string_equal(jstr(j, "algorithm"), "ISRES+COBYLA");
    const rc_jvalue *cons = rc_json_member(j, "constraints");
    assert_non_null(cons);
    assert_int_equal(cons->n, 3);
    assert_string_equal(jstr(&cons->values[0], "metric"), "v_ring");
    assert_string_equal(jstr(&cons->values[0], "stat"), "p99");
    assert_true(jnum(&cons->values[1], "bound") == 200);
    assert_non_null(rc_json_member(j, "validated"));
    const rc_jvalue *tun = rc_json_member(j, "tunables");
    assert_non_null(tun);
    assert_string_equal(jstr(&tun->values[0], "state"), "PRESYNC");
    assert_true(jnum(&tun->values[0], "samples_in_state") == 8); /* every sample ran it */
    assert_true(rc_json_member(&tun->values[0], "identified")->type == RC_J_TRUE);
    static const char *const sets[] = {"in_sample", "validation"};
    static const char *const gains[] = {"before", "after"};
    for (int a = 0; a < 2; a++)
      for (int b = 0; b < 2; b++) {
        const rc_jvalue *f = rc_json_member(rc_json_member(j, sets[a]), gains[b]);
        const rc_jvalue *v = rc_json_member(f, "constraints");
        assert_non_null(v);
        assert_int_equal(v->n, 3);
        for (int k = 0; k < 3; k++) {
          double val = jnum(&v->values[k], "value"), m = jnum(&v->values[k], "margin");
          double bound = jnum(&cons->values[k], "bound");
          assert_true(val + m == bound || fabs(val + m - bound) < 1e-12 * fabs(bound) + 1e-15);
        }
        /* the rate constraint is the block-out rate itself */
        assert_true(jnum(&v->values[2], "value") == jnum(f, "blockout_rate"));
      }
    json[t] = strdup(c->out);
  }
  /* the threads and timings apart, the same output */
  char *cut[2];
  for (int t = 0; t < 2; t++) {
    cut[t] = strstr(json[t], "\"tunables\"");
    assert_non_null(cut[t]);
    char *end = strstr(cut[t], "\"outputs\"");
    assert_non_null(end);
    *end = '\0';
  }
  assert_string_equal(cut[0], cut[1]);
  free(json[0]);
  free(json[1]);
  /* the text names each constraint once: the rate metric's statistic is not repeated */
  const char *o_text = fx_path(fx, "k_text.yaml");
  fx_path(fx, "k_text.dcm");
  fx_path(fx, "k_text_history.csv");
  rc_cmd *t = RUN(fx, "tune", file, "--out", o_text, "--quiet");
  want_exit(t, 0);
  /* the bound (0.5 m/s in the file) in mm/s, as railcal sim prints v_ring */
  want_has(t->out, "v_ring p99 <= 500 mm/s");
  want_has(t->out, "blockout_rate <= 0");
  assert_null(strstr(t->out, "rate rate"));
  /* bad input: exit 2 with file:line: tune.KEY */
  const char *bad = tune_file(fx, "kb.yaml", "  constraints:\n    v_ring: {p99: 0.5}\n");
  rc_cmd *c = RUN(fx, "tune", bad, "--out", fx_path(fx, "kb_t.yaml"));
  want_exit(c, 2);
  assert_true(has_location(c->err, bad, 11));
  want_has(c->err, "tune.constraints.v_ring.p99: \"0.5\" has no unit");
  bad = tune_file(fx, "kc.yaml", "  constraints:\n    v_ring: {p97: 0.5 m/s}\n");
  c = RUN(fx, "tune", bad, "--out", fx_path(fx, "kc_t.yaml"));
  want_exit(c, 2);
  want_has(c->err, "unknown statistic \"p97\"");
  c = RUN(fx, "tune", file, "--out", fx_path(fx, "kd_t.yaml"), "--algorithm", "CRS2_LM");
  want_exit(c, 2);
  want_has(c->err, "CRS2_LM does not take the inequality constraint");
}


/* operating points: per-point figures in the JSON, the objective their weighted
 * sum; a point in another controller mode or with a zero weight: exit 2 */
static void test_points(void **state) {
  rc_fx *fx = *state;
  const char *base = tune_file(fx, "pbase.yaml", "");
  char text[8192];
  snprintf(text, sizeof text, "base: %s\nclutch_drag: {mu_cd: 0.04}\n", base);
  fx_write(fx, "pthick.yaml", text);
  snprintf(text, sizeof text, "base: %s\ncontroller: {mode: single_pi}\n", DOWNSHIFT);
  fx_write(fx, "psingle.yaml", text);
  const char *file = tune_file(fx, "pts.yaml",
                               "  points:\n"
                               "    warm: {file: pbase.yaml, weight: 2}\n"
                               "    thick: {file: pthick.yaml, weight: 0.5}\n");
  const char *out = fx_path(fx, "pts_t.yaml");
  fx_path(fx, "pts_t.dcm");
  fx_path(fx, "pts_t_history.csv");
  const char *db = fx_path(fx, "pts.db");
  rc_cmd *c = RUN(fx, "tune", file, "--out", out, "--db", db, "--json", "--quiet");
  want_exit(c, 0);
  const rc_jvalue *j = fx_json(fx, c->out);
  const rc_jvalue *pts = rc_json_member(j, "points");
  assert_non_null(pts);
  assert_int_equal(pts->n, 2);
  assert_string_equal(jstr(&pts->values[0], "name"), "warm");
  assert_true(jnum(&pts->values[1], "weight") == 0.5);
  static const char *const sets[] = {"in_sample", "validation"};
  static const char *const gains[] = {"before", "after"};
  for (int a = 0; a < 2; a++)
    for (int b = 0; b < 2; b++) {
      const rc_jvalue *all = rc_json_member(rc_json_member(j, sets[a]), gains[b]);
      const rc_jvalue *p0 = rc_json_member(rc_json_member(&pts->values[0], sets[a]), gains[b]);
      const rc_jvalue *p1 = rc_json_member(rc_json_member(&pts->values[1], sets[a]), gains[b]);
      double want = 2 * jnum(p0, "objective") + 0.5 * jnum(p1, "objective");
      assert_true(fabs(jnum(all, "objective") - want) <= 1e-12 * want);
      assert_true(jnum(all, "n") == jnum(p0, "n") + jnum(p1, "n"));
      assert_true(jnum(all, "blockouts") == jnum(p0, "blockouts") + jnum(p1, "blockouts"));
    }
  /* the report shows the points */
  const char *rep = fx_path(fx, "pts_rep");
  c = RUN(fx, "report", db, "--out", rep);
  want_exit(c, 0);
  /* bad points */
  const char *bad = tune_file(fx, "pb.yaml", "  points:\n    s: {file: psingle.yaml}\n");
  c = RUN(fx, "tune", bad, "--out", fx_path(fx, "pb_t.yaml"));
  want_exit(c, 2);
  assert_true(has_location(c->err, bad, 11));
  want_has(c->err, "tune.points.s.file: ");
  want_has(c->err, "controller.mode: single_pi");
  bad = tune_file(fx, "pz.yaml", "  points:\n    s: {file: pbase.yaml, weight: 0}\n");
  c = RUN(fx, "tune", bad, "--out", fx_path(fx, "pz_t.yaml"));
  want_exit(c, 2);
  assert_true(has_location(c->err, bad, 11));
  want_has(c->err, "tune.points.s.weight: 0 is not positive");
}


/* the trade-off front on the one-tunable toy (PRESYNC Kp against v_ring max):
 * each bound tighter, each calibration within it, the objective never better
 * than the looser one's; an overlay per point; --front on a metric that is not
 * constrained: exit 2 */
static void test_front(void **state) {
  rc_fx *fx = *state;
  char text[4096];
  snprintf(text, sizeof text,
           "base: %s\n"
           "spread:\n"
           "  scenario.z: uniform(-pitch/2, pitch/2)\n"
           "tune:\n"
           "  samples: 6\n"
           "  maxeval: 25\n"
           "  algorithm: COBYLA\n"
           "  w_blockout: 0\n"
           "  validation: {samples: 8, seed: 9}\n"
           "  constraints:\n"
           "    v_ring: {max: 1.2 m/s}\n"
           "  tunables:\n"
           "    controller.presync.Kp: {lower: 40, upper: 200}\n",
           DOWNSHIFT);
  const char *file = fx_write(fx, "front.yaml", text);
  const char *out = fx_path(fx, "front_t.yaml");
  fx_path(fx, "front_t.dcm");
  fx_path(fx, "front_t_history.csv");
  for (int i = 1; i <= 4; i++) {
    char name[64];
    snprintf(name, sizeof name, "front_t_front%d.yaml", i);
    fx_path(fx, name);
    snprintf(name, sizeof name, "front_t_front%d.dcm", i);
    fx_path(fx, name);
  }
  rc_cmd *c = RUN(fx, "tune", file, "--out", out, "--json", "--quiet", "--front", "v_ring:max",
                  "--front-size", "4");
  want_exit(c, 0);
  const rc_jvalue *j = fx_json(fx, c->out);
  const rc_jvalue *front = rc_json_member(j, "front");
  assert_non_null(front);
  assert_string_equal(jstr(front, "metric"), "v_ring");
  const rc_jvalue *pts = rc_json_member(front, "points");
  assert_non_null(pts);
  assert_int_equal(pts->n, 4);
  double start_v = jnum(rc_json_member(front, "start"), "value");
  double prev_b = INFINITY, prev_obj = -INFINITY;
  for (int i = 0; i < 4; i++) {
    const rc_jvalue *p = &pts->values[i];
    double b = jnum(p, "bound"), v = jnum(p, "value"), obj = jnum(p, "objective");
    assert_true(b < prev_b && b > start_v); /* tighter each step, above the start's value */
    assert_true(v <= b);                    /* the calibration meets its bound */
    assert_true(obj >= prev_obj);           /* the front is monotone */
    prev_b = b;
    prev_obj = obj;
    /* the overlay of the point runs */
    rc_cmd *s = RUN(fx, "sim", jstr(p, "overlay"));
    want_exit(s, 0);
  }
  assert_true(jnum(&pts->values[0], "bound") == 1.2);
  /* not constrained */
  c = RUN(fx, "tune", file, "--out", out, "--force", "--front", "E_f:mean");
  want_exit(c, 2);
  want_has(c->err, "--front E_f:mean: not a constraint");
  want_has(c->err, "expected one of v_ring:max");
  c = RUN(fx, "tune", file, "--out", out, "--force", "--front", "v_ring:max", "--front-size", "1");
  want_exit(c, 2);
}

/* the history has grown past its first rows */
/* the shipped front example (issue 18 item 3): its constraint binds at the
 * first calibration, the points differ and trade time for impact speed; a front
 * against a constraint that does not bind is reported (a warning line in the
 * text and on stderr, binds: false and the warning in the JSON) */
static void test_front_binds(void **state) {
  rc_fx *fx = *state;
  const char *file = RC_SOURCE_DIR "/params/scenarios/downshift_3_2_front.yaml";
  const char *out = fx_path(fx, "fb.yaml");
  fx_path(fx, "fb.dcm");
  fx_path(fx, "fb_history.csv");
  for (int i = 1; i <= 3; i++) {
    char name[64];
    snprintf(name, sizeof name, "fb_front%d.yaml", i);
    fx_path(fx, name);
    snprintf(name, sizeof name, "fb_front%d.dcm", i);
    fx_path(fx, name);
  }
  rc_cmd *c = RUN(fx, "tune", file, "--out", out, "--json", "--quiet");
  want_exit(c, 0);
  want_empty(c->err);
  const rc_jvalue *front = rc_json_member(fx_json(fx, c->out), "front");
  assert_non_null(front);
  assert_string_equal(jstr(front, "metric"), "v_ring");
  assert_string_equal(jstr(front, "stat"), "p99");
  assert_int_equal(rc_json_member(front, "binds")->type, RC_J_TRUE);
  assert_int_equal(rc_json_member(front, "warning")->type, RC_J_NULL);
  const rc_jvalue *pts = rc_json_member(front, "points");
  assert_int_equal(pts->n, 3);
  /* the first calibration sits at its bound; each tighter bound costs time */
  const rc_jvalue *p0 = &pts->values[0];
  assert_true(jnum(p0, "value") <= jnum(p0, "bound"));
  assert_true(jnum(p0, "value") > 0.99 * jnum(p0, "bound"));
  for (int i = 1; i < 3; i++) {
    const rc_jvalue *a = &pts->values[i - 1], *b = &pts->values[i];
    assert_true(jnum(b, "value") < jnum(a, "value") - 0.01); /* m/s: another calibration */
    assert_true(jnum(b, "objective") > jnum(a, "objective"));
    assert_true(jnum(b, "val_objective") > jnum(a, "val_objective"));
    assert_int_equal(rc_json_member(b, "feasible")->type, RC_J_TRUE);
  }

  /* a constraint far from binding: E_f mean <= 200 J where the gains give ~76 J */
  const char *loose = tune_file(fx, "loose.yaml",
                                "  population: 5\n  constraints:\n    E_f: {mean: 200 J}\n");
  const char *lo = fx_path(fx, "lo.yaml");
  fx_path(fx, "lo.dcm");
  fx_path(fx, "lo_history.csv");
  for (int i = 1; i <= 2; i++) {
    char name[64];
    snprintf(name, sizeof name, "lo_front%d.yaml", i);
    fx_path(fx, name);
    snprintf(name, sizeof name, "lo_front%d.dcm", i);
    fx_path(fx, name);
  }
  c = RUN(fx, "tune", loose, "--out", lo, "--json", "--quiet", "--front", "E_f:mean",
          "--front-size", "2");
  want_exit(c, 0);
  want_has(c->err, "railcal tune: warning: --front E_f:mean: the constraint does not bind");
  front = rc_json_member(fx_json(fx, c->out), "front");
  assert_int_equal(rc_json_member(front, "binds")->type, RC_J_FALSE);
  want_has(jstr(front, "warning"), "the front is flat until the bound passes the value");
  /* the section's front: with --front-size alone (the option overrides front_size) */
  const char *loose_front = tune_file(
      fx, "loose_front.yaml",
      "  population: 5\n  front: E_f:mean\n  front_size: 7\n  constraints:\n    E_f: {mean: 200 J}\n");
  c = RUN(fx, "tune", loose_front, "--out", lo, "--force", "--quiet", "--front-size", "2");
  want_exit(c, 0);
  want_has(c->out, "tune.front E_f:mean: the constraint does not bind: the tuned gains give ");
  want_has(c->out, "lo_front2.yaml");
  assert_null(strstr(c->out, "lo_front3.yaml"));
  /* --front-size with no front anywhere */
  c = RUN(fx, "tune", loose, "--out", lo, "--force", "--quiet", "--front-size", "2");
  want_exit(c, 2);
  want_has(c->err, "--front-size is given without a front; expected --front METRIC:STAT or "
                   "tune.front in ");
}

/* the first n lines of text (a copy) */
static char *first_lines(const char *text, int n) {
  const char *p = text;
  for (int i = 0; i < n && p; i++) p = strchr(p, '\n'), p = p ? p + 1 : NULL;
  size_t len = p ? (size_t)(p - text) : strlen(text);
  char *c = malloc(len + 1);
  assert_non_null(c);
  memcpy(c, text, len);
  c[len] = '\0';
  return c;
}

/* the smallest objective (column 3) of the history rows after the header */
static double best_objective(const char *csv) {
  double best = INFINITY;
  for (const char *row = strchr(csv, '\n'); row && row[1]; row = strchr(row + 1, '\n')) {
    const char *f = strchr(strchr(row + 1, ',') + 1, ',') + 1;
    double v = strtod(f, NULL);
    if (v < best) best = v;
  }
  return best;
}

/* the files of dir whose name starts with prefix (a history, or its temporary) */
static int files_starting(const char *dir, const char *prefix) {
  DIR *d = opendir(dir);
  struct dirent *e;
  int n = 0;
  while (d && (e = readdir(d)))
    n += strncmp(e->d_name, prefix, strlen(prefix)) == 0;
  if (d) closedir(d);
  return n;
}

/* the lines of a command's stdout */
static unsigned count_lines(const char *text) {
  unsigned n = 0;
  for (const char *q = text; *q; q++) n += *q == '\n';
  return n;
}

/* the path of the first file of dir whose name starts with prefix into buf */
static bool file_starting(const char *dir, const char *prefix, char *buf, size_t size) {
  DIR *d = opendir(dir);
  struct dirent *e;
  bool found = false;
  while (d && !found && (e = readdir(d)))
    if (strncmp(e->d_name, prefix, strlen(prefix)) == 0) {
      snprintf(buf, size, "%s/%s", dir, e->d_name);
      found = true;
    }
  if (d) closedir(d);
  return found;
}

/* Ctrl-C (SIGINT) and kill -9 after evaluation 5 (RAILCAL_TEST_SIGNAL, at a known
 * evaluation, not a race with a timer): the 5 evaluations are in the history, the
 * same rows as the uninterrupted run's first 5; Ctrl-C validates and writes the
 * best of them (exit 130), kill -9 leaves no overlay and no history, its rows in
 * the history's temporary file */
static void test_ctrl_c(void **state) {
  rc_fx *fx = *state;
  const char *file = tune_file(fx, "i.yaml", "");
  const char *full = fx_path(fx, "f_tuned.yaml");
  fx_path(fx, "f_tuned.dcm");
  const char *full_hist = fx_path(fx, "f_tuned_history.csv");
  want_exit(RUN(fx, "tune", file, "--out", full, "--maxeval", "12", "--quiet"), 0);
  char *whole = read_text(full_hist);
  assert_non_null(whole);
  char *whole5 = first_lines(whole, 1 + 5);

  const char *out = fx_path(fx, "i_tuned.yaml"), *dcm = fx_path(fx, "i_tuned.dcm");
  const char *hist = fx_path(fx, "i_tuned_history.csv"), *db = fx_path(fx, "i.db");
  rc_cmd *c = fx_run_raise(fx,
                           (const char *const[]){"tune", file, "--out", out, "--maxeval", "12",
                                                 "--db", db, "--json", "--quiet", NULL},
                           SIGINT, 5);
  want_exit(c, 130);
  want_has(c->err, "interrupted");
  const rc_jvalue *j = fx_json(fx, c->out);
  assert_string_equal(jstr(j, "status"), "interrupted");
  assert_true(jnum(j, "evaluations") == 5);
  char *h = read_text(hist);
  assert_non_null(h);
  want_same(h, whole5, "the history of the interrupted run");
  /* the tuned gains are the best of the 5, validated and written */
  assert_true(jnum(rc_json_member(rc_json_member(j, "in_sample"), "after"), "objective") ==
              best_objective(h));
  want_figures(rc_json_member(rc_json_member(j, "validation"), "after"), 10);
  assert_int_equal(access(out, R_OK), 0);
  assert_int_equal(access(dcm, R_OK), 0);
  want_exit(RUN(fx, "sim", out), 0);
  rc_cmd *x = RUN(fx, "export", db, "--csv", "--table", "tune_history");
  want_exit(x, 0);
  int rows = -1;
  for (const char *p = x->out; (p = strchr(p, '\n')); p++) rows++;
  assert_int_equal(rows, 5);
  free(h);

  /* kill -9 after evaluation 5: the history holds the 5, no overlay is written */
  const char *kout = fx_path(fx, "k_tuned.yaml"), *khist = fx_path(fx, "k_tuned_history.csv");
  fx_path(fx, "k_tuned.dcm");
  c = fx_run_raise(fx,
                   (const char *const[]){"tune", file, "--out", kout, "--maxeval", "12",
                                         "--quiet", NULL},
                   SIGKILL, 5);
  want_exit(c, 128 + 9);
  /* the history under its temporary name (moved into place only when complete) */
  assert_int_not_equal(access(khist, F_OK), 0);
  char ktmp[PATH_MAX];
  assert_true(file_starting(fx->dir, "k_tuned_history.csv.tmp", ktmp, sizeof ktmp));
  h = read_text(ktmp);
  assert_non_null(h);
  want_same(h, whole5, "the history of the killed run");
  assert_int_not_equal(access(kout, F_OK), 0);
  free(h);
  /* the same command again: the killed run's temporary is gone (its pid is not
   * alive), the history in place */
  want_exit(RUN(fx, "tune", file, "--out", kout, "--maxeval", "12", "--quiet"), 0);
  assert_int_equal(access(khist, R_OK), 0);
  assert_false(file_starting(fx->dir, "k_tuned_history.csv.tmp", ktmp, sizeof ktmp));
  free(whole5);
  free(whole);
  /* the seam itself refuses what is not SIG@J */
  assert_int_equal(setenv("RAILCAL_TEST_SIGNAL", "9", 1), 0);
  c = RUN(fx, "tune", file, "--out", fx_path(fx, "n_tuned.yaml"), "--quiet");
  unsetenv("RAILCAL_TEST_SIGNAL");
  want_exit(c, 2);
  want_has(c->err, "RAILCAL_TEST_SIGNAL=9: expected SIG@JOB");
}

/* the command-line options override the tune: section: seeds, validation size,
 * maxtime; outputs derived from a .yml --out; the start line without --json;
 * usage errors for two files and clashing outputs */
static void test_options_override_file(void **state) {
  rc_fx *fx = *state;
  const char *file = tune_file(fx, "o.yaml", "");
  const char *out = fx_path(fx, "tuned.yml");
  const char *dcm = fx_path(fx, "tuned.dcm"), *hist = fx_path(fx, "tuned_history.csv");
  rc_cmd *c = RUN(fx, "tune", file, "--out", out, "--seed", "5", "--validation-samples", "12",
                  "--validation-seed", "9", "--maxtime", "600", "--maxeval", "3", "--json");
  want_exit(c, 0);
  const rc_jvalue *j = fx_json(fx, c->out);
  const rc_jvalue *in = rc_json_member(rc_json_member(j, "in_sample"), "before");
  const rc_jvalue *val = rc_json_member(rc_json_member(j, "validation"), "after");
  assert_true(jnum(in, "seed") == 5 && jnum(in, "n") == 8);
  assert_true(jnum(val, "seed") == 9 && jnum(val, "n") == 12);
  assert_true(jnum(j, "evaluations") <= 3);
  /* .yml is replaced like .yaml: tuned.dcm, tuned_history.csv */
  assert_int_equal(access(out, R_OK), 0);
  assert_int_equal(access(dcm, R_OK), 0);
  assert_int_equal(access(hist, R_OK), 0);
  /* without --json or --quiet the run starts with a line saying what it does */
  c = RUN(fx, "tune", file, "--out", out, "--force", "--seed", "5", "--maxeval", "2");
  want_exit(c, 0);
  want_has(c->err, "railcal tune ");
  want_has(c->err, ": 3 tunables, CRS2_LM+BOBYQA, mean of t_engage over 8 samples (");
  want_has(c->err, ", seed 5), ");
  /* usage */
  c = RUN(fx, "tune", file, file);
  want_exit(c, 2);
  want_has(c->err, "one parameter file only ('");
  c = RUN(fx, "tune", file, "--out", fx_path(fx, "x.yaml"), "--dcm", fx_path(fx, "x.yaml"));
  want_exit(c, 2);
  want_has(c->err, "--out, --dcm and --history must be three different files");
  assert_int_not_equal(access(fx_path(fx, "x.yaml"), F_OK), 0);
}

/* an output in a directory that does not exist (or a file that is no
 * directory, or one that is not writable) is refused before the first
 * evaluation: exit 2 naming the option, the path as given and the reason,
 * and no other output written */
static void test_output_directory(void **state) {
  rc_fx *fx = *state;
  const char *file = tune_file(fx, "d.yaml", "");
  const char *out = fx_path(fx, "d_tuned.yaml"), *dcm = fx_path(fx, "d_tuned.dcm");
  const char *hist = fx_path(fx, "d_tuned_history.csv");
  const char *missing = fx_path(fx, "nodir/x"), *under_file = fx_path(fx, "d.yaml/x");
  static const char *const options[] = {"--out", "--dcm", "--history", "--db"};
  for (int k = 0; k < 2; k++) {
    const char *dir = k ? under_file : missing;
    for (int i = 0; i < 4; i++) {
      char path[4200], want[4400];
      snprintf(path, sizeof path, "%s.out", dir);
      const char *o = i == 0 ? path : out;
      rc_cmd *c = i == 0 ? RUN(fx, "tune", file, "--out", o, "--maxeval", "3")
                         : RUN(fx, "tune", file, "--out", o, options[i], path, "--maxeval", "3");
      want_exit(c, 2);
      snprintf(want, sizeof want, "railcal tune: %s %s: %.*s: %s; expected a file in an existing, "
               "writable directory\n", options[i], path, (int)strlen(dir) - 2, dir,
               k ? "not a directory" : "no such directory");
      assert_string_equal(c->err, want);
      want_empty(c->out);
      /* nothing ran: no overlay, DCM or history beside it */
      assert_int_not_equal(access(out, F_OK), 0);
      assert_int_not_equal(access(dcm, F_OK), 0);
      assert_int_not_equal(access(hist, F_OK), 0);
    }
  }
  /* a directory without write permission (root writes anywhere: not tested as root) */
  if (geteuid() != 0) {
    const char *ro = fx_path(fx, "ro");
    assert_int_equal(mkdir(ro, 0500), 0);
    rc_cmd *c = RUN(fx, "tune", file, "--out", out, "--dcm", fx_path(fx, "ro/x.dcm"));
    want_exit(c, 2);
    want_has(c->err, "ro: the directory is not writable; expected a file in an existing");
    rmdir(ro);
  }
}

/* --force replaces tune's own outputs, never a results database (a sweep's
 * results.db given as --out, --dcm or --history by a slip) nor the tuned file's
 * base: file: exit 2 before any work, the message names the option, the path
 * and why, the file keeps every byte; an old overlay is still replaced */
static void test_force_spares_databases(void **state) {
  rc_fx *fx = *state;
  const char *file = tune_file(fx, "f.yaml", "");
  const char *db = fx_path(fx, "sweep.db"), *out = fx_path(fx, "f_tuned.yaml");
  fx_path(fx, "sweep.db-wal"), fx_path(fx, "sweep.db-shm");
  fx_path(fx, "f_tuned.dcm"), fx_path(fx, "f_tuned_history.csv");
  want_exit(RUN(fx, "batch", RC_SOURCE_DIR "/params/scenarios/downshift_3_2_sweep.yaml",
                "--samples", "20", "--out", db, "--quiet"),
            0);
  char *before = read_text(db);
  assert_non_null(before);
  size_t len = strlen(before); /* the bytes up to the header's NUL: "SQLite format 3" */
  assert_int_equal(len, 15);
  static const char *const options[] = {"--out", "--dcm", "--history"};
  for (int i = 0; i < 3; i++) {
    rc_cmd *c = i == 0 ? RUN(fx, "tune", file, "--out", db, "--force", "--quiet")
                       : RUN(fx, "tune", file, "--out", out, options[i], db, "--force", "--quiet");
    want_exit(c, 2);
    char want[PATH_MAX + 160];
    snprintf(want, sizeof want, "railcal tune: %s %s is an existing SQLite database, which is "
             "never overwritten; expected a new file name\n", options[i], db);
    assert_string_equal(c->err, want);
    /* also with --resume (which replaces its outputs) */
    if (i == 0) continue;
    c = RUN(fx, "tune", file, "--out", out, options[i], db, "--db", fx_path(fx, "t.db"),
            "--resume", "--quiet");
    want_exit(c, 2);
    want_has(c->err, "is an existing SQLite database");
  }
  /* the database as it was: a sweep's export still reads it */
  want_exit(RUN(fx, "export", db, "--csv"), 0);
  /* the tuned file's base: file, under --force */
  rc_cmd *c = RUN(fx, "tune", file, "--out", DOWNSHIFT, "--force", "--quiet");
  want_exit(c, 2);
  want_has(c->err, "is a base: file of the tuned parameter file, an input of this command");
  /* tune's own old overlay is replaced */
  fx_write(fx, "f_tuned.yaml", "# an older tune\n");
  want_exit(RUN(fx, "tune", file, "--out", out, "--force", "--quiet", "--maxeval", "1"), 0);
  char *t = read_text(out);
  assert_null(strstr(t, "an older tune"));
  free(t);
  free(before);
}

/* `tune --db X --resume` started while `tune --db X` runs: refused at once
 * (exit 2) naming the running tune's pid, as batch refuses; it replayed, ran
 * and failed with "UNIQUE constraint failed: tune_history.eval" */
static void test_second_writer(void **state) {
  rc_fx *fx = *state;
  const char *file = tune_file(fx, "w.yaml", "");
  const char *db = fx_path(fx, "w.db");
  fx_path(fx, "w.db-wal"), fx_path(fx, "w.db-shm");
  const char *out = fx_path(fx, "w_tuned.yaml");
  fx_path(fx, "w_tuned.dcm"), fx_path(fx, "w_tuned_history.csv");
  rc_probe_second second = {
      .fx = fx, .db = db,
      .args = (const char *const[]){"tune", file, "--out", out, "--maxeval", "400", "--db", db,
                                    "--resume", "--quiet", NULL}};
  rc_cmd *first = fx_run_signal(fx,
                                (const char *const[]){"tune", file, "--out", out, "--maxeval",
                                                      "400", "--db", db, "--quiet", NULL},
                                rc_probe_then_second, &second, SIGKILL);
  assert_non_null(second.cmd); /* the first held the lock */
  want_exit(second.cmd, 2);
  char want[96];
  snprintf(want, sizeof want, "is being written by another railcal process (pid %ld)",
           second.holder);
  want_has(second.cmd->err, want);
  assert_null(strstr(second.cmd->err, "UNIQUE"));
  assert_true(first->status == 128 + SIGKILL || first->status == 0);
}

/* a new --db over an old -wal is refused, and the refused tune removes nothing:
 * not the -wal the message names (it removed every DB, -wal and -shm of a --db
 * that was new when it started, a race winner's file too) */
static void test_db_leftover_kept(void **state) {
  rc_fx *fx = *state;
  const char *file = tune_file(fx, "lw.yaml", "");
  const char *db = fx_path(fx, "lw.db");
  const char *wal = fx_write(fx, "lw.db-wal", "an old log\n");
  fx_path(fx, "lw_tuned.yaml"), fx_path(fx, "lw_tuned.dcm"), fx_path(fx, "lw_tuned_history.csv");
  rc_cmd *c = RUN(fx, "tune", file, "--out", fx_path(fx, "lw_tuned.yaml"), "--maxeval", "4",
                  "--db", db, "--quiet");
  want_exit(c, 2);
  want_has(c->err, "-wal");
  assert_int_equal(access(wal, F_OK), 0);
  char *text = read_text(wal);
  assert_non_null(text);
  assert_string_equal(text, "an old log\n");
  free(text);
  assert_int_equal(access(db, F_OK), -1);
}

static int small_setup(void **state) { return rc_small_fs_setup(state, "128k"); }

/* the disk fills during a tune with --db: exit 1 naming what was being written,
 * then how many evaluations are committed and safe and to continue with the
 * same command and --resume; no history CSV is left (it was written under a
 * temporary name), so the plain command run again is refused for the database's
 * tune (pointing at --resume), not for the history (pointing at --force), and
 * --resume finishes with a history of every evaluation. Without --db, a history
 * that fills the disk: exit 1, no history left, and the same command runs once
 * there is room */
static void test_full_disk(void **state) {
  rc_small_fs *w = *state;
  rc_fx *fx = w->fx;
  if (!w->mounted) skip();
  const char *file = tune_file(fx, "full.yaml", "");
  char db[PATH_MAX], out[PATH_MAX], hist[PATH_MAX], note[PATH_MAX + 64];
  snprintf(db, sizeof db, "%s/w.db", w->mnt);
  snprintf(out, sizeof out, "%s/w_tuned.yaml", w->mnt);
  snprintf(hist, sizeof hist, "%s/w_tuned_history.csv", w->mnt);
  const char *const run[] = {"tune", file, "--out", out, "--maxeval", "40", "--db", db,
                             "--quiet", NULL};
  rc_cmd *c = fx_run(fx, run);
  want_exit(c, 1);
  want_has(c->err, "railcal tune: disk full while writing the history");
  want_has(c->err, "No space left on device");
  const char *at = strstr(c->err, "\nrailcal tune: ");
  assert_non_null(at);
  unsigned evals = 0;
  assert_int_equal(sscanf(at + 1, "railcal tune: %u evaluation", &evals), 1);
  assert_true(evals >= 1 && evals < 40);
  snprintf(note, sizeof note, " committed in %s and safe", db);
  want_has(at, note);
  want_has(at, "continue with the same command and --resume");
  /* no history (nor its temporary file), no overlay: nothing as if complete */
  assert_int_equal(files_starting(w->mnt, "w_tuned"), 0);
  /* the database holds those evaluations */
  rc_cmd *e = RUN(fx, "export", db, "--csv", "--table", "tune_history");
  want_exit(e, 0);
  assert_int_equal(count_lines(e->out), evals + 1); /* the header, a line an evaluation */
  /* room again: the plain command is refused for the tune in the database */
  assert_int_equal(mount("tmpfs", w->mnt, "tmpfs", MS_REMOUNT, "size=8m"), 0);
  c = fx_run(fx, run);
  want_exit(c, 2);
  want_has(c->err, "--resume to continue an interrupted tune");
  assert_null(strstr(c->err, "--force"));
  c = RUN(fx, "tune", file, "--out", out, "--maxeval", "40", "--db", db, "--quiet", "--resume");
  want_exit(c, 0);
  e = RUN(fx, "export", db, "--csv", "--table", "tune_history");
  want_exit(e, 0);
  char *csv = read_text(hist);
  assert_non_null(csv);
  assert_true(count_lines(e->out) > evals + 1);
  assert_int_equal(count_lines(csv), count_lines(e->out));
  free(csv);

  /* without --db: the disk full once the history has some rows */
  char filler[PATH_MAX], out2[PATH_MAX];
  snprintf(filler, sizeof filler, "%s/filler", w->mnt);
  snprintf(out2, sizeof out2, "%s/p_tuned.yaml", w->mnt);
  assert_int_equal(mount("tmpfs", w->mnt, "tmpfs", MS_REMOUNT, "size=512k"), 0);
  FILE *f = fopen(filler, "w");
  assert_non_null(f);
  static char block[4096];
  long written = 0;
  while (fwrite(block, 1, sizeof block, f) == sizeof block && fflush(f) == 0)
    written += (long)sizeof block;
  fclose(f);
  assert_true(written > 8192);
  assert_int_equal(truncate(filler, written - 8192), 0);
  const char *const plain[] = {"tune", file, "--out", out2, "--maxeval", "300", "--quiet", NULL};
  c = fx_run(fx, plain);
  want_exit(c, 1);
  want_has(c->err, "railcal tune: disk full while writing the history ");
  want_has(c->err, "p_tuned_history.csv: No space left on device");
  want_has(c->err, "without --db nothing was kept to resume from");
  want_has(c->err, "run the same command again");
  assert_int_equal(files_starting(w->mnt, "p_tuned"), 0);
  /* room again: the same command runs */
  assert_int_equal(unlink(filler), 0);
  c = fx_run(fx, plain);
  want_exit(c, 0);
  snprintf(hist, sizeof hist, "%s/p_tuned_history.csv", w->mnt);
  csv = read_text(hist);
  assert_non_null(csv);
  assert_true(count_lines(csv) > 1);
  free(csv);
}

/* blocking_safety's min and max over the rows of an exported sweep (CSV with a
 * header; empty fields skipped), and how many define it */
static long csv_range(const char *csv, const char *column, double *min, double *max) {
  const char *eol = strchr(csv, '\n');
  assert_non_null(eol);
  /* the column's place in the header */
  int col = -1, k = 0;
  size_t cn = strlen(column);
  for (const char *p = csv; p < eol; k++) {
    size_t n = strcspn(p, ",\n");
    if (n == cn && strncmp(p, column, cn) == 0) col = k;
    p += n + (p[n] == ',');
  }
  assert_true(col >= 0);
  long n_def = 0;
  *min = INFINITY, *max = -INFINITY;
  for (const char *row = eol + 1; *row; row = strchr(row, '\n') + 1) {
    const char *p = row;
    for (int i = 0; i < col; i++) p += strcspn(p, ",\n") + 1;
    if (*p != ',' && *p != '\n') {
      double v = strtod(p, NULL);
      n_def++;
      if (v < *min) *min = v;
      if (v > *max) *max = v;
    }
    if (!strchr(row, '\n')) break;
  }
  return n_def;
}

/* the blocking assumption in the validation of the tuned gains: the shipped tune
 * file (small sizes) enforces the blocking with Table 2's cone and chamfer, where
 * blocking_safety < 1 (docs/model.md). The warning names the range over the
 * validation set with the tuned gains, taken here from the rows of a sweep of the
 * tuned overlay over the same samples (validation: plan mc, seed 2, 24 samples);
 * with enforce_blocking false there is none */
static void test_blocking_warning(void **state) {
  rc_fx *fx = *state;
  const char *file = RC_SOURCE_DIR "/params/scenarios/downshift_3_2_tune.yaml";
  const char *out = fx_path(fx, "tuned.yaml");
  fx_path(fx, "tuned.dcm");
  fx_path(fx, "tuned_history.csv");
  const char *tdb = fx_path(fx, "tune.db");
  rc_cmd *c = RUN(fx, "tune", file, "--maxeval", "3", "--samples", "12", "--validation-samples",
                  "24", "--out", out, "--db", tdb, "--json", "--quiet", "--threads", "2");
  want_exit(c, 0);
  const rc_jvalue *j = fx_json(fx, c->out);
  /* the validation rows, independently: the overlay swept over the validation set */
  const char *db = fx_path(fx, "val.db");
  want_exit(RUN(fx, "batch", out, "--samples", "24", "--seed", "2", "--plan", "mc", "--out", db,
                "--quiet", "--threads", "1"), 0);
  rc_cmd *e = RUN(fx, "export", db, "--csv");
  want_exit(e, 0);
  double lo, hi;
  long n = csv_range(e->out, "blocking_safety", &lo, &hi);
  assert_int_equal(n, 24);
  assert_true(hi < 1.0); /* Table 2: 0.55 .. 0.69 (docs/model.md) */
  assert_true(lo > 0.5);
  /* the JSON: batch's object */
  const rc_jvalue *w = rc_json_member(j, "warnings");
  assert_non_null(w);
  assert_int_equal(w->type, RC_J_ARRAY);
  assert_int_equal(w->n, 1);
  assert_string_equal(jstr(&w->values[0], "kind"), "blocking_assumption");
  assert_string_equal(jstr(&w->values[0], "samples"), "all");
  assert_true(jnum(&w->values[0], "n") == 24);
  assert_true(jnum(&w->values[0], "samples_below_1") == 24);
  assert_close(jnum(&w->values[0], "min"), lo, 1e-12);
  assert_close(jnum(&w->values[0], "max"), hi, 1e-12);
  /* the text: the same line as batch's, with the range */
  const char *out2 = fx_path(fx, "t2.yaml");
  fx_path(fx, "t2.dcm");
  fx_path(fx, "t2_history.csv");
  c = RUN(fx, "tune", file, "--maxeval", "3", "--samples", "12", "--validation-samples", "24",
          "--out", out2, "--quiet", "--threads", "2");
  want_exit(c, 0);
  char want[256];
  snprintf(want, sizeof want, "\nwarning: blocking_safety T_c/T_I < 1 in all 24 samples (%.4g .. %.4g): "
           "there the ring cannot block", lo, hi);
  want_has(c->out, want);
  /* the overlay and the DCM: a comment line */
  char *y = read_text(out2), *d = read_text(fx_path(fx, "t2.dcm"));
  snprintf(want, sizeof want, "\n# validation of the tuned gains: warning: blocking_safety T_c/T_I "
           "< 1 in all 24 samples (%.4g .. %.4g)", lo, hi);
  want_has(y, want);
  want_has(d, "\n* validation of the tuned gains: warning: blocking_safety T_c/T_I < 1 in all 24 ");
  free(y), free(d);
  /* the database's tune_warnings row, and the report's line under the validation */
  rc_cmd *x = RUN(fx, "export", tdb, "--csv", "--table", "tune_warnings");
  want_exit(x, 0);
  want_has(x->out, "sample_set,gains,kind,n,min,max,message\n"
                   "validation,after,blocking_assumption,24,");
  const char *rep = fx_path(fx, "rep");
  want_exit(RUN(fx, "report", tdb, "--out", rep), 0);
  char page[PATH_MAX + 32];
  snprintf(page, sizeof page, "%s/report.html", rep);
  char *html = read_text(page);
  assert_non_null(html);
  snprintf(want, sizeof want, "<p class=\"note\">warning: blocking_safety T_c/T_I &lt; 1 in all "
           "24 samples (%.4g .. %.4g): there the ring cannot block", lo, hi);
  want_has(html, want);
  free(html);

  /* enforce_blocking false: the same tune without the warning */
  char text[512];
  snprintf(text, sizeof text, "base: %s\nsynchronizer: {enforce_blocking: false}\n", file);
  const char *off = fx_write(fx, "off.yaml", text);
  const char *out3 = fx_path(fx, "t3.yaml");
  fx_path(fx, "t3.dcm");
  fx_path(fx, "t3_history.csv");
  c = RUN(fx, "tune", off, "--maxeval", "3", "--samples", "12", "--validation-samples", "24",
          "--out", out3, "--json", "--quiet", "--threads", "2");
  want_exit(c, 0);
  j = fx_json(fx, c->out);
  w = rc_json_member(j, "warnings");
  assert_non_null(w);
  assert_int_equal(w->type, RC_J_ARRAY);
  assert_int_equal(w->n, 0);
  assert_null(strstr(c->out, "blocking_safety"));
  y = read_text(out3);
  assert_null(strstr(y, "blocking_safety"));
  free(y);
}

/* a gain near its bound, end to end: one evaluation (the start) leaves each gain
 * at its start, Kp 0.5 % of its range (200 A/m) above its lower bound, t_ramp 2 %
 * (0.6 ms of 30 ms): a note for Kp in the text, near_bound "lower" in the JSON
 * and a cell in the report, none for t_ramp; the verdict is untouched */
static void test_near_bound(void **state) {
  rc_fx *fx = *state;
  char text[1024];
  snprintf(text, sizeof text,
           "base: %s\n"
           "spread:\n"
           "  scenario.z: uniform(-pitch/2, pitch/2)\n"
           "tune:\n"
           "  samples: 6\n"
           "  maxeval: 1\n"
           "  algorithm: COBYLA\n"
           "  validation: {samples: 8}\n"
           "  tunables:\n"
           "    controller.presync.Kp: {lower: 40, upper: 240, start: 41}\n"
           "    controller.sync.t_ramp: {lower: 10 ms, upper: 40 ms, start: 10.6 ms}\n",
           DOWNSHIFT);
  const char *file = fx_write(fx, "nb.yaml", text);
  const char *out = fx_path(fx, "nb_t.yaml"), *db = fx_path(fx, "nb.db");
  fx_path(fx, "nb_t.dcm");
  fx_path(fx, "nb_t_history.csv");
  rc_cmd *c = RUN(fx, "tune", file, "--out", out, "--db", db, "--json", "--quiet");
  want_exit(c, 0);
  const rc_jvalue *t = rc_json_member(fx_json(fx, c->out), "tunables");
  assert_non_null(t);
  assert_int_equal(t->n, 2);
  assert_string_equal(jstr(&t->values[0], "near_bound"), "lower");
  want_jnull(&t->values[0], "at_bound");
  want_jnull(&t->values[1], "near_bound");
  want_jnull(&t->values[1], "at_bound");
  /* the overlay's verdict: no gain at a bound */
  char *y = read_text(out);
  want_has(y, "# validated: every constraint met on the sample set and the validation set, no "
              "gain at a bound\n");
  free(y);
  /* the text */
  const char *out2 = fx_path(fx, "nb2.yaml");
  fx_path(fx, "nb2.dcm");
  fx_path(fx, "nb2_history.csv");
  c = RUN(fx, "tune", file, "--out", out2, "--quiet");
  want_exit(c, 0);
  want_has(c->out, "\n  near its lower bound: controller.presync.Kp = 41 A/m, 0.5 % of its range "
                   "above it (6 of 6 samples ran PRESYNC); the optimum may lie past it");
  assert_null(strstr(c->out, "bound: controller.sync.t_ramp"));
  /* the report: one note, Kp's */
  const char *dir = fx_path(fx, "nb_report");
  want_exit(RUN(fx, "report", db, "--out", dir), 0);
  char page[PATH_MAX + 32];
  snprintf(page, sizeof page, "%s/report.html", dir);
  char *html = read_text(page);
  assert_non_null(html);
  const char *note = strstr(html, "near its lower bound (0.5 % of the range)");
  assert_non_null(note);
  assert_null(strstr(note + 1, "near its"));
  free(html);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_help, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_bad_input, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_small_run, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_blocking_warning, fx_setup, fx_teardown_tree),
      cmocka_unit_test_setup_teardown(test_near_bound, fx_setup, fx_teardown_tree),
      cmocka_unit_test_setup_teardown(test_constraint, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_constraints, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_history_feasibility, fx_setup, fx_teardown_tree),
      cmocka_unit_test_setup_teardown(test_points, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_front, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_front_binds, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_ctrl_c, fx_setup, fx_teardown_tree),
      cmocka_unit_test_setup_teardown(test_options_override_file, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_output_directory, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_force_spares_databases, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_second_writer, fx_setup, fx_teardown_tree),
      cmocka_unit_test_setup_teardown(test_db_leftover_kept, fx_setup, fx_teardown_tree),
      cmocka_unit_test_setup_teardown(test_full_disk, small_setup, rc_small_fs_teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

/* test_cli_cycle.c - `railcal cycle` run as a user would: the events of the
 * shipped WLTC example (SPEC 10's check values) as CSV and JSON, a fleet study
 * bit-identical over thread counts and engines, one event reproduced bit for bit
 * by its printed `railcal sim` command, a one-event trace whose per-event rate
 * equals a `batch` of that scenario with the same parts, and bad input. */
#include <sqlite3.h>

#include "util/rc_cli_fixture.h"

#define WLTC RC_SOURCE_DIR "/params/scenarios/wltc_cold_start_cycle.yaml"

/* a cycle file over trace csv: the thesis, cold oil at 20 degC throughout, parts
 * spread per vehicle (clutch-oil viscosity, cone friction), z per event */
static const char *cold_cycle(rc_fx *fx, const char *name, const char *csv, const char *z,
                              const char *mu_cd) {
  char body[4096], csvname[64];
  snprintf(csvname, sizeof csvname, "%s.csv", name);
  fx_write(fx, csvname, csv);
  snprintf(body, sizeof body,
           "cycle:\n  speed: %s\n  oil: {T_start: 20 degC, T_end: 20 degC, tau: 900 s}\n"
           "controller: {mode: supervisor}\n"
           "spread:\n  scenario.z: %s\n  clutch_drag.mu_cd: %s\n"
           "  synchronizer.mu_solid: truncnormal(0.09, 0.005, 0.08, 0.10)\n",
           csvname, z, mu_cd);
  return fx_write_thesis(fx, name, body);
}

/* launch to 50 km/h, then down to 10 km/h: up- and downshift events */
static const char kTrace[] = "t_s,v_kmh\n0,0\n1,50\n2,50\n3,50\n4,40\n5,30\n6,20\n7,10\n8,10\n";

/* the WLTC example's events: 197, the first one as SPEC 10 gives it */
static void test_events(void **state) {
  rc_fx *fx = *state;
  rc_cmd *c = RUN(fx, "cycle", WLTC, "--events", "--csv");
  want_exit_at(c, 0, __FILE__, __LINE__);
  int lines = 0;
  for (const char *p = c->out; (p = strchr(p, '\n')); p++) lines++;
  assert_int_equal(lines, 198);
  want_has_at("csv", c->out, "event,t,current_gear,target_gear,w_cc,w_oc,T_oil,v\n0,18,2,3,177.78055",
              __FILE__, __LINE__);
  c = RUN(fx, "cycle", WLTC, "--events", "--json");
  want_exit_at(c, 0, __FILE__, __LINE__);
  const rc_jvalue *j = fx_json_at(fx, c->out, __FILE__, __LINE__);
  assert_close(jnum(j, "events"), 197, 0);
  assert_close(jnum(j, "km"), 23.266, 5e-4);
  const rc_jvalue *pairs = rc_json_member(j, "pairs");
  assert_close(jnum(pairs, "3->2"), 24, 0);
  assert_close(jnum(pairs, "7->6"), 3, 0);
  const rc_jvalue *first = &rc_json_member(j, "list")->values[0];
  assert_close(jnum(first, "w_oc"), 124.4464, 5e-5);
  assert_close(jnum(first, "T_oil"), 21.386, 5e-4);
  c = RUN(fx, "cycle", WLTC, "--events");
  want_exit_at(c, 0, __FILE__, __LINE__);
  want_has_at("text", c->out, "197 events in 23.266 km", __FILE__, __LINE__);
  /* params check and keys know the section */
  c = RUN(fx, "params", "check", WLTC);
  want_has_at("check", c->out, "(197 events)", __FILE__, __LINE__);
  c = RUN(fx, "params", "keys", "cycle");
  want_has_at("keys", c->out, "`cycle.shift.n_up` | rad/s | 2000 rpm", __FILE__, __LINE__);
}

/* the events export of a study without its run-specific nothing: every row */
static char *study(rc_fx *fx, const char *file, const char *db, const char *threads,
                   const char *engine) {
  rc_cmd *c = RUN(fx, "cycle", file, "--vehicles", "3", "--seed", "7", "--threads", threads,
                  "--engine", engine, "--out", db, "--quiet", "--json");
  want_exit_at(c, 0, __FILE__, __LINE__);
  const rc_jvalue *j = fx_json_at(fx, c->out, __FILE__, __LINE__);
  assert_close(jnum(j, "vehicles"), 3, 0);
  c = RUN(fx, "export", db, "--csv");
  want_exit_at(c, 0, __FILE__, __LINE__);
  return c->out;
}

/* threads and engines give the same bits; the rows are the events of 3 vehicles */
static void test_study_identical(void **state) {
  rc_fx *fx = *state;
  const char *file = cold_cycle(fx, "s.yaml", kTrace, "uniform(-pitch/2, pitch/2)",
                                "uniform(0.02, 0.05)");
  rc_cmd *ev = RUN(fx, "cycle", file, "--events", "--json");
  want_exit_at(ev, 0, __FILE__, __LINE__);
  double E = jnum(fx_json_at(fx, ev->out, __FILE__, __LINE__), "events");
  assert_true(E >= 5);
  char *a = study(fx, file, fx_path(fx, "a.db"), "1", "lanes");
  char *b = study(fx, file, fx_path(fx, "b.db"), "2", "lanes");
  char *s = study(fx, file, fx_path(fx, "c.db"), "2", "scalar");
  want_same_at(a, b, "1 vs 2 threads", __FILE__, __LINE__);
  want_same_at(a, s, "lanes vs scalar", __FILE__, __LINE__);
  int rows = -1;
  for (const char *p = a; (p = strchr(p, '\n')); p++) rows++;
  assert_int_equal(rows, 3 * (int)E);
  /* an existing database is never overwritten */
  rc_cmd *c = RUN(fx, "cycle", file, "--vehicles", "3", "--seed", "7", "--out",
                  fx_path(fx, "a.db"), "--quiet");
  want_exit_at(c, 2, __FILE__, __LINE__);
}

/* field k of CSV line row */
static double csv_num(const char *row, int k) {
  for (int i = 0; i < k; i++) row = strchr(row, ',') + 1;
  return strtod(row, NULL);
}

/* event 2 of vehicle 1, from the database and from `railcal sim` of its command */
static void test_reproduce(void **state) {
  rc_fx *fx = *state;
  const char *file = cold_cycle(fx, "r.yaml", kTrace, "uniform(-pitch/2, pitch/2)",
                                "uniform(0.02, 0.05)");
  char *csv = study(fx, file, fx_path(fx, "r.db"), "2", "lanes");
  rc_cmd *ev = RUN(fx, "cycle", file, "--events", "--json");
  int E = (int)jnum(fx_json_at(fx, ev->out, __FILE__, __LINE__), "events");
  char key[32];
  snprintf(key, sizeof key, "\n%d,1,2,", E + 2); /* idx, vehicle 1, event 2 */
  const char *row = strstr(csv, key);
  assert_non_null(row);
  row++;
  rc_cmd *c = RUN(fx, "cycle", file, "--vehicles", "3", "--seed", "7", "--command", "1:2");
  want_exit_at(c, 0, __FILE__, __LINE__);
  /* split the command into arguments ('...' quoting: values with units) */
  static char buf[8192];
  snprintf(buf, sizeof buf, "%s", c->out);
  const char *args[FX_MAX_ARGS + 1] = {0};
  int n = fx_split_command(buf, args, FX_MAX_ARGS);
  assert_true(n > 3 && n < FX_MAX_ARGS && !strcmp(args[1], "sim"));
  /* every value with a unit carries it: w_cc, w_oc in rad/s, T_oil in degC */
  assert_non_null(strstr(c->out, "'scenario.w_cc="));
  assert_non_null(strstr(c->out, " rad/s' --set 'scenario.w_oc="));
  assert_non_null(strstr(c->out, " degC'"));
  args[n++] = "--json";
  args[n] = NULL;
  rc_cmd *sim = fx_run(fx, args + 1);
  want_exit_at(sim, 0, __FILE__, __LINE__);
  /* without sensor noise the command carries no noise stream (--seed/--sample
   * would change nothing), so sim draws no "has no effect" note */
  assert_null(strstr(c->out, " --seed "));
  assert_null(strstr(c->out, " --sample "));
  assert_null(strstr(sim->err, "has no effect"));
  /* with noise it does: the study's seed and the event's sample */
  rc_cmd *cn = RUN(fx, "cycle", file, "--vehicles", "3", "--seed", "7", "--command", "1:2",
                   "--set", "controller.sigma_x=0.00001 m");
  want_exit_at(cn, 0, __FILE__, __LINE__);
  want_has_at("stdout", cn->out, " --seed 7 --sample ", __FILE__, __LINE__);
  const rc_jvalue *j = fx_json_at(fx, sim->out, __FILE__, __LINE__);
  /* columns: idx, 8 cycle inputs, 3 spread inputs, outcome, t_engage, ... E_f at 14 + 13 */
  const char *outcome = jstr(j, "outcome");
  assert_non_null(strstr(row, outcome));
  const char *metrics[] = {"t_p1", "t_p2", "F_peak", "v_ring", "E_f", "P_f_peak"};
  const int cols[] = {14, 15, 21, 22, 26, 27};
  for (int k = 0; k < 6; k++) assert_close(jnum(j, metrics[k]), csv_num(row, cols[k]), 0);
}

/* RC_TEST_LIGHT=1 (sanitizer builds, ~14x slower): smaller fleets */
static const char *fleet(const char *full, const char *light) {
  const char *e = getenv("RC_TEST_LIGHT");
  return e && !strcmp(e, "1") ? light : full;
}

/* one event per vehicle: the per-event rate is a batch's over the same parts */
static void test_equals_batch(void **state) {
  rc_fx *fx = *state;
  const char *file =
      cold_cycle(fx, "one.yaml", "t_s,v_kmh\n0,0\n1,10\n2,20\n3,20\n4,20\n5,20\n", "none",
                 "uniform(0.02, 0.08)"); /* thick oil: some fail */
  rc_cmd *ev = RUN(fx, "cycle", file, "--events", "--csv");
  want_exit_at(ev, 0, __FILE__, __LINE__);
  const char *row = strchr(ev->out, '\n') + 1;
  assert_int_equal(strchr(row, '\n')[1], '\0'); /* exactly one event: 2 -> 3 */
  char w_cc[80], w_oc[80], T[80];
  const char *f4 = row;
  for (int i = 0; i < 4; i++) f4 = strchr(f4, ',') + 1;
  snprintf(w_cc, sizeof w_cc, "scenario.w_cc=%.*s", (int)strcspn(f4, ","), f4);
  f4 = strchr(f4, ',') + 1;
  snprintf(w_oc, sizeof w_oc, "scenario.w_oc=%.*s", (int)strcspn(f4, ","), f4);
  f4 = strchr(f4, ',') + 1;
  snprintf(T, sizeof T, "scenario.T_oil=%.*s", (int)strcspn(f4, ","), f4);
  const char *N = fleet("40", "16");
  rc_cmd *cy = RUN(fx, "cycle", file, "--vehicles", N, "--seed", "5", "--out",
                   fx_path(fx, "one.db"), "--quiet", "--json");
  want_exit_at(cy, 0, __FILE__, __LINE__);
  const rc_jvalue *jc = fx_json_at(fx, cy->out, __FILE__, __LINE__);
  const rc_jvalue *pe = rc_json_member(jc, "per_event");
  rc_cmd *ba = RUN(fx, "batch", file, "--samples", N, "--seed", "5", "--out",
                   fx_path(fx, "b.db"), "--quiet", "--json", "--set", "scenario.current_gear=2",
                   "--set", "scenario.target_gear=3", "--set", w_cc, "--set", w_oc, "--set", T);
  want_exit_at(ba, 0, __FILE__, __LINE__);
  const rc_jvalue *jb = fx_json_at(fx, ba->out, __FILE__, __LINE__);
  assert_close(jnum(pe, "rate"), jnum(jb, "failure_rate"), 0);
  assert_close(jnum(pe, "failed"), jnum(jb, "failures"), 0);
  assert_true(jnum(pe, "failed") > 0 && jnum(pe, "failed") < atoi(N)); /* the test can tell */
}

/* killed (-9) part way, then resumed: the rows and answers of the uninterrupted study */
static void test_kill_resume(void **state) {
  rc_fx *fx = *state;
  const char *N = fleet("60", "20");
  const char *file = cold_cycle(fx, "k.yaml", kTrace, "uniform(-pitch/2, pitch/2)",
                                "uniform(0.02, 0.05)");
  const char *full = fx_path(fx, "full.db"), *part = fx_path(fx, "part.db");
  fx_path(fx, "part.db-wal");
  fx_path(fx, "part.db-shm");
  rc_cmd *a = RUN(fx, "cycle", file, "--vehicles", N, "--batch-size", "8", "--out", full,
                  "--quiet", "--json");
  want_exit_at(a, 0, __FILE__, __LINE__);
  const char *args[] = {"cycle", file, "--vehicles", N, "--batch-size", "8", "--threads", "1",
                        "--out", part, "--quiet", "--json", NULL};
  rc_cmd *k = fx_run_raise(fx, args, SIGKILL, 96); /* killed at event 96 */
  want_exit_at(k, 128 + 9, __FILE__, __LINE__);
  rc_cmd *r = RUN(fx, "cycle", file, "--vehicles", N, "--batch-size", "8", "--out", part,
                  "--quiet", "--json", "--resume");
  want_exit_at(r, 0, __FILE__, __LINE__);
  want_same_at(a->out, r->out, "answers", __FILE__, __LINE__);
  rc_cmd *ea = RUN(fx, "export", full, "--csv"), *eb = RUN(fx, "export", part, "--csv");
  want_same_at(ea->out, eb->out, "resumed export", __FILE__, __LINE__);
  /* another fleet size is another study: refused */
  rc_cmd *x = RUN(fx, "cycle", file, "--vehicles", "61", "--out", part, "--quiet", "--resume");
  (void)N;
  want_exit_at(x, 2, __FILE__, __LINE__);
  /* and so is another cycle over the same model (a warmer start) */
  char body[512];
  snprintf(body, sizeof body, "base: %s\ncycle: {oil: {T_start: 25 degC}}\n", file);
  const char *warm = fx_write(fx, "warm.yaml", body);
  x = RUN(fx, "cycle", warm, "--vehicles", N, "--out", part, "--quiet", "--resume");
  want_exit_at(x, 2, __FILE__, __LINE__);
  want_has_at("stderr", x->err, "cycle.event", __FILE__, __LINE__);
}

/* a number of the answers, by path: "per_event.failed", "pairs.1.rate.k" */
static const rc_jvalue *jpath(const rc_jvalue *j, const char *a, int i, const char *b) {
  const rc_jvalue *x = rc_json_member(j, a);
  assert_non_null(x);
  if (i >= 0) x = &x->values[i];
  return b ? rc_json_member(x, b) : x;
}

/* --keep failures: only the failed events stored, and every count, rate, mean (and
 * its interval), peak and t_engage the --keep all study gives, bit for bit (the
 * p99 is not known); a study
 * stopped by SIGTERM resumes to the same answers, one killed outright is refused */
static void test_keep_failures(void **state) {
  rc_fx *fx = *state;
  const char *N = fleet("40", "16");
  const char *file = cold_cycle(fx, "f.yaml", kTrace, "uniform(-pitch/2, pitch/2)",
                                "uniform(0.02, 0.05)");
  const char *all = fx_path(fx, "all.db"), *kf = fx_path(fx, "kf.db");
  rc_cmd *a = RUN(fx, "cycle", file, "--vehicles", N, "--out", all, "--quiet", "--json");
  rc_cmd *f = RUN(fx, "cycle", file, "--vehicles", N, "--out", kf, "--quiet", "--json", "--keep",
                  "failures");
  want_exit_at(a, 0, __FILE__, __LINE__);
  want_exit_at(f, 0, __FILE__, __LINE__);
  const rc_jvalue *ja = fx_json_at(fx, a->out, __FILE__, __LINE__);
  const rc_jvalue *jf = fx_json_at(fx, f->out, __FILE__, __LINE__);
  const char *rates[] = {"per_event", "cycle_failed"};
  for (int r = 0; r < 2; r++)
    for (int k = 0; k < 5; k++) {
      const char *st[] = {"failed", "events", "rate", "lo95", "hi95"};
      assert_close(jnum(jpath(ja, rates[r], -1, NULL), st[k]),
                   jnum(jpath(jf, rates[r], -1, NULL), st[k]), 0);
    }
  assert_true(jnum(jpath(ja, "per_event", -1, NULL), "failed") > 0);
  assert_close(jnum(jpath(ja, "failures_per_1000km", -1, NULL), "value"),
               jnum(jpath(jf, "failures_per_1000km", -1, NULL), "value"), 0);
  const char *lists[] = {"pairs", "oil"};
  for (int l = 0; l < 2; l++) {
    assert_int_equal(jpath(ja, lists[l], -1, NULL)->n, jpath(jf, lists[l], -1, NULL)->n);
    for (int i = 0; i < (int)jpath(ja, lists[l], -1, NULL)->n; i++)
      for (int k = 0; k < 3; k++) {
        const char *st[] = {"failed", "events", "rate"};
        assert_close(jnum(jpath(ja, lists[l], i, "rate"), st[k]),
                     jnum(jpath(jf, lists[l], i, "rate"), st[k]), 0);
      }
  }
  const rc_jvalue *ga = jpath(ja, "gears", -1, NULL), *gf = jpath(jf, "gears", -1, NULL);
  assert_int_equal(ga->n, gf->n);
  for (int i = 0; i < (int)ga->n; i++) {
    const char *same[] = {"events",      "E_cycle_mean", "E_cycle_lo95",  "E_cycle_hi95",
                          "E_life_mean", "P_f_peak",     "t_engage_mean"};
    for (int k = 0; k < 7; k++)
      assert_close(jnum(&ga->values[i], same[k]), jnum(&gf->values[i], same[k]), 0);
    assert_int_equal(rc_json_member(&gf->values[i], "E_cycle_p99")->type, RC_J_NULL);
  }
  /* the blocking warning's range from the tallies: that of every row */
  const rc_jvalue *wa = jpath(ja, "warnings", 0, NULL), *wf = jpath(jf, "warnings", 0, NULL);
  const char *bk[] = {"n", "min", "max"};
  for (int k = 0; k < 3; k++) assert_close(jnum(wa, bk[k]), jnum(wf, bk[k]), 0);
  /* only the failed (and invalid) events are rows */
  rc_cmd *e = RUN(fx, "export", kf, "--csv");
  int rows = -1;
  for (const char *p = e->out; (p = strchr(p, '\n')); p++) rows++;
  assert_int_equal(rows, (int)(jnum(jpath(jf, "per_event", -1, NULL), "failed") +
                               jnum(jf, "invalid")));
  /* stopped by SIGTERM, resumed: the same answers */
  const char *part = fx_path(fx, "kp.db");
  fx_path(fx, "kp.db-wal");
  fx_path(fx, "kp.db-shm");
  const char *args[] = {"cycle", file, "--vehicles", N, "--batch-size", "8", "--threads", "1",
                        "--out", part, "--quiet", "--json", "--keep", "failures", NULL};
  rc_cmd *k = fx_run_raise(fx, args, SIGTERM, 32); /* stopped at event 32 */
  want_exit_at(k, 143, __FILE__, __LINE__);
  /* its stdout says it holds no answers, and why */
  want_has_at("stdout", k->out, "{\"status\": \"interrupted\", \"committed\": 32, \"planned\": ",
              __FILE__, __LINE__);
  assert_true(jnum_at(fx_json_at(fx, k->out, __FILE__, __LINE__), "planned", __FILE__, __LINE__) >
              32);
  {
    const char *text_db = fx_path(fx, "kt.db");
    fx_path(fx, "kt.db-wal");
    fx_path(fx, "kt.db-shm");
    const char *targs[] = {"cycle", file, "--vehicles", N, "--batch-size", "8", "--threads", "1",
                           "--out", text_db, "--quiet", NULL};
    rc_cmd *t = fx_run_raise(fx, targs, SIGINT, 32);
    want_exit_at(t, 130, __FILE__, __LINE__);
    want_has_at("stdout", t->out, ": INTERRUPTED: 32 of ", __FILE__, __LINE__);
    want_has_at("stdout", t->out, "continue with the same command and --resume\n", __FILE__,
                __LINE__);
  }
  rc_cmd *r = RUN(fx, "cycle", file, "--vehicles", N, "--batch-size", "8", "--out", part,
                  "--quiet", "--json", "--resume");
  want_exit_at(r, 0, __FILE__, __LINE__);
  want_same_at(f->out, r->out, "resumed answers", __FILE__, __LINE__);
  /* killed outright: its tallies were not saved, so it is refused */
  const char *dead = fx_path(fx, "kd.db");
  fx_path(fx, "kd.db-wal");
  fx_path(fx, "kd.db-shm");
  args[9] = dead;
  k = fx_run_raise(fx, args, SIGKILL, 64);
  want_exit_at(k, 128 + 9, __FILE__, __LINE__);
  r = RUN(fx, "cycle", file, "--vehicles", N, "--out", dead, "--quiet", "--resume");
  want_exit_at(r, 2, __FILE__, __LINE__);
  want_has_at("stderr", r->err, "running tallies", __FILE__, __LINE__);
  /* review11 B5: the refusal names the way out, with and without --resume (not
   * "continue with --resume"), and following it runs the study */
  char rm[4096];
  snprintf(rm, sizeof rm, "remove it with `rm -f %s %s-wal %s-shm` and run the same command "
           "without --resume", dead, dead, dead);
  want_has_at("stderr", r->err, rm, __FILE__, __LINE__);
  r = RUN(fx, "cycle", file, "--vehicles", N, "--out", dead, "--quiet", "--json", "--keep",
          "failures");
  want_exit_at(r, 2, __FILE__, __LINE__);
  snprintf(rm, sizeof rm, "cannot start a study in %s: its running tallies (--keep failures) "
           "cover 0 of its 64 committed events", dead);
  want_has_at("stderr", r->err, rm, __FILE__, __LINE__);
  snprintf(rm, sizeof rm, "`rm -f %s %s-wal %s-shm` and run the same command again", dead, dead,
           dead);
  want_has_at("stderr", r->err, rm, __FILE__, __LINE__);
  assert_null(strstr(r->err, "continue its run with --resume"));
  for (const char *suffix = ""; suffix; suffix = !*suffix ? "-wal" : !strcmp(suffix, "-wal") ? "-shm" : NULL) {
    char name[4096];
    snprintf(name, sizeof name, "%s%s", dead, suffix);
    unlink(name);
  }
  r = RUN(fx, "cycle", file, "--vehicles", N, "--batch-size", "8", "--out", dead, "--quiet",
          "--json", "--keep", "failures");
  want_exit_at(r, 0, __FILE__, __LINE__);
  want_same_at(f->out, r->out, "answers after the removal", __FILE__, __LINE__);
  /* stopped (its tallies saved at 32), the resumed run killed at 64: the tallies
   * are behind, and the command without --resume says so too (review11b C2: it
   * said "continue its run with --resume", which refused in turn) */
  const char *half = fx_path(fx, "kh.db");
  fx_path(fx, "kh.db-wal");
  fx_path(fx, "kh.db-shm");
  args[9] = half;
  want_exit_at(fx_run_raise(fx, args, SIGTERM, 32), 143, __FILE__, __LINE__);
  const char *rargs[] = {"cycle", file, "--vehicles", N, "--batch-size", "8", "--threads", "1",
                         "--out", half, "--quiet", "--json", "--resume", NULL};
  want_exit_at(fx_run_raise(fx, rargs, SIGKILL, 64), 128 + 9, __FILE__, __LINE__);
  r = RUN(fx, "cycle", file, "--vehicles", N, "--out", half, "--quiet", "--keep", "failures");
  want_exit_at(r, 2, __FILE__, __LINE__);
  snprintf(rm, sizeof rm, "cannot start a study in %s: its running tallies (--keep failures) "
           "cover 32 of its 64 committed events", half);
  want_has_at("stderr", r->err, rm, __FILE__, __LINE__);
  assert_null(strstr(r->err, "continue its run with --resume"));
}

/* review10 A6: the WLTC fleet's ring cannot block (blocking_safety about 0.62
 * with Table 2, docs/model.md "The blocking assumption"): under the failures per
 * 1000 km the text says so for the events, the JSON's "warnings" holds the
 * count, min and max of the events' stored blocking_safety; a merge of shards
 * says the same; with enforce_blocking false nothing is said */
static void test_blocking_warning(void **state) {
  rc_fx *fx = *state;
  const char *db = fx_path(fx, "bw.db");
  rc_cmd *c = RUN(fx, "cycle", WLTC, "--vehicles", "2", "--out", db, "--quiet", "--json");
  want_exit_at(c, 0, __FILE__, __LINE__);
  const rc_jvalue *j = fx_json_at(fx, c->out, __FILE__, __LINE__);
  const rc_jvalue *w = jpath(j, "warnings", 0, NULL);
  assert_string_equal(rc_json_member(w, "kind")->string, "blocking_assumption");
  assert_string_equal(rc_json_member(w, "samples")->string, "all");
  /* the database's events, counted by SQL */
  sqlite3 *q;
  assert_int_equal(sqlite3_open(db, &q), SQLITE_OK);
  sqlite3_stmt *st;
  assert_int_equal(sqlite3_prepare_v2(q, "select count(blocking_safety), min(blocking_safety), "
                                         "max(blocking_safety) from samples",
                                      -1, &st, NULL),
                   SQLITE_OK);
  assert_int_equal(sqlite3_step(st), SQLITE_ROW);
  assert_close(jnum(w, "n"), sqlite3_column_int(st, 0), 0);
  assert_close(jnum(w, "min"), sqlite3_column_double(st, 1), 0);
  assert_close(jnum(w, "max"), sqlite3_column_double(st, 2), 0);
  /* near Table 2's 0.62 (each vehicle's cone friction moves it), all below 1 */
  assert_true(fabs(sqlite3_column_double(st, 1) - 0.62) < 0.08 &&
              fabs(sqlite3_column_double(st, 2) - 0.62) < 0.08 && sqlite3_column_double(st, 2) < 1);
  sqlite3_finalize(st);
  sqlite3_close(q);
  c = RUN(fx, "cycle", WLTC, "--vehicles", "2", "--out", fx_path(fx, "bw2.db"));
  want_exit_at(c, 0, __FILE__, __LINE__);
  char want[128];
  snprintf(want, sizeof want, "]\nwarning: blocking_safety T_c/T_I < 1 in all %.0f events (",
           jnum(w, "n"));
  want_has_at("text", c->out, want, __FILE__, __LINE__);
  want_has_at("text", c->out, "the failures per event and per 1000 km above are those of a ring",
              __FILE__, __LINE__);
  /* the shards of the same fleet, merged */
  const char *s1 = fx_path(fx, "bw_1.db"), *s2 = fx_path(fx, "bw_2.db");
  c = RUN(fx, "cycle", WLTC, "--vehicles", "2", "--shard", "1/2", "--out", s1, "--quiet");
  want_exit_at(c, 0, __FILE__, __LINE__);
  c = RUN(fx, "cycle", WLTC, "--vehicles", "2", "--shard", "2/2", "--out", s2, "--quiet");
  want_exit_at(c, 0, __FILE__, __LINE__);
  c = RUN(fx, "merge", "--out", fx_path(fx, "bw_m.db"), s1, s2);
  want_exit_at(c, 0, __FILE__, __LINE__);
  want_has_at("merge", c->out, want + 2, __FILE__, __LINE__);
  c = RUN(fx, "cycle", WLTC, "--vehicles", "1", "--out", fx_path(fx, "bw_off.db"), "--set",
          "synchronizer.enforce_blocking=false", "--quiet", "--json");
  want_exit_at(c, 0, __FILE__, __LINE__);
  want_has_at("json", c->out, "\"warnings\": []}", __FILE__, __LINE__);
}

/* bad input: exit 2 with the file and key */
static void test_bad_input(void **state) {
  rc_fx *fx = *state;
  rc_cmd *c = RUN(fx, "cycle", fx->thesis, "--events");
  want_exit_at(c, 2, __FILE__, __LINE__);
  want_has_at("stderr", c->err, "no cycle: section", __FILE__, __LINE__);
  fx_write(fx, "w.csv", kTrace);
  const char *bad = fx_write_thesis(fx, "w.yaml",
                                    "cycle: {speed: w.csv}\nspread:\n  scenario.w_cc: ±5%\n");
  c = RUN(fx, "cycle", bad, "--vehicles", "2");
  want_exit_at(c, 2, __FILE__, __LINE__);
  want_has_at("stderr", c->err, "spread scenario.w_cc", __FILE__, __LINE__);
  c = RUN(fx, "cycle", WLTC);
  want_exit_at(c, 2, __FILE__, __LINE__);
  c = RUN(fx, "cycle", WLTC, "--vehicles", "2", "--command", "2:0");
  want_exit_at(c, 2, __FILE__, __LINE__);
  /* usage errors: a second file, an unknown option, a number out of range */
  c = RUN(fx, "cycle", WLTC, WLTC, "--events");
  want_exit_at(c, 2, __FILE__, __LINE__);
  want_has_at("stderr", c->err, "one cycle file only", __FILE__, __LINE__);
  c = RUN(fx, "cycle", WLTC, "--event");
  want_exit_at(c, 2, __FILE__, __LINE__);
  want_has_at("stderr", c->err, "unknown option '--event'", __FILE__, __LINE__);
  c = RUN(fx, "cycle", WLTC, "--vehicles", "0");
  want_exit_at(c, 2, __FILE__, __LINE__);
  want_has_at("stderr", c->err, "--vehicles needs a whole number from 1 to", __FILE__, __LINE__);
  c = RUN(fx, "cycle", WLTC, "--vehicles", "-2");
  want_exit_at(c, 2, __FILE__, __LINE__);
  want_has_at("stderr", c->err, "--vehicles needs a whole number from 1 to", __FILE__, __LINE__);
  /* the cycle: keys are file-only: said so, not "unknown key" (params keys cycle lists them) */
  c = RUN(fx, "cycle", WLTC, "--events", "--set", "cycle.shift.n_up=1800 rpm");
  want_exit_at(c, 2, __FILE__, __LINE__);
  want_has_at("stderr", c->err,
              "--set 'cycle.shift.n_up=1800 rpm': the keys of the cycle: section (railcal "
              "params keys cycle) are set in the file only",
              __FILE__, __LINE__);
  assert_null(strstr(c->err, "unknown key"));
  c = RUN(fx, "cycle", WLTC, "--vehicles", "2", "--threads", "1025");
  want_exit_at(c, 2, __FILE__, __LINE__);
  want_has_at("stderr", c->err, "--threads 1025 is more than ", __FILE__, __LINE__);
}

/* an option without the use it works with is refused, naming it and what it
 * needs (README: the rule of every command), and nothing is written: --out and
 * the fleet's options with --events, the run's options with --command */
static void test_option_needs(void **state) {
  rc_fx *fx = *state;
  const char *db = fx_path(fx, "never.db");
  static const char *const fleet[][2] = {{"--out", NULL}, {"--seed", "3"}, {"--threads", "1"},
                                         {"--resume", NULL}, {"--batch-size", "64"},
                                         {"--engine", "scalar"}, {"--keep", "failures"},
                                         {"--shard", "1/2"}, {"--quiet", NULL},
                                         {"--command", "0:0"}};
  for (size_t k = 0; k < sizeof fleet / sizeof fleet[0]; k++) {
    const char *v = strcmp(fleet[k][0], "--out") == 0 ? db : fleet[k][1];
    rc_cmd *c = v ? RUN(fx, "cycle", WLTC, "--events", fleet[k][0], v)
                  : RUN(fx, "cycle", WLTC, "--events", fleet[k][0]);
    want_exit_at(c, 2, __FILE__, __LINE__);
    char want[96];
    snprintf(want, sizeof want, "%s works with --vehicles N", fleet[k][0]);
    want_has_at("stderr", c->err, want, __FILE__, __LINE__);
    want_empty(c->out);
    /* with --command (but --seed, which picks the event, and --command itself) */
    if (k == 1 || k + 1 == sizeof fleet / sizeof fleet[0]) continue;
    c = v ? RUN(fx, "cycle", WLTC, "--vehicles", "2", "--command", "1:0", fleet[k][0], v)
          : RUN(fx, "cycle", WLTC, "--vehicles", "2", "--command", "1:0", fleet[k][0]);
    want_exit_at(c, 2, __FILE__, __LINE__);
    snprintf(want, sizeof want, "%s works with a fleet's run", fleet[k][0]);
    want_has_at("stderr", c->err, want, __FILE__, __LINE__);
  }
  rc_cmd *c = RUN(fx, "cycle", WLTC, "--vehicles", "2", "--command", "1:0", "--json");
  want_exit_at(c, 2, __FILE__, __LINE__);
  want_has_at("stderr", c->err, "--json works with", __FILE__, __LINE__);
  assert_int_equal(access(db, F_OK), -1);
  /* a value that looks like an option is a value: --set's here */
  c = RUN(fx, "cycle", WLTC, "--events", "--csv", "--set", "scenario.z=0.001");
  want_exit_at(c, 0, __FILE__, __LINE__);
}

/* review11 B2: the events synchronized against their shift's direction. With the
 * thesis' ratios {3.14, 2.23, 1.41, 1.00, 0.92, 0.76, 0.6} and SPEC 10's w_oc = 0.7
 * w_cc, the upshifts whose ratio step i_target/i_current is above 0.7: 1->2 (0.7102),
 * 3->4 (0.7092), 4->5 (0.92), 5->6 (0.8261), 6->7 (0.7895), with SPEC 10's counts
 * 21 + 24 + 17 + 7 + 11 = 80 of the 197 WLTC events; 2->3 (0.6323) and every
 * downshift (step > 1) are right. cycle.w_oc_ratio_up: 1 leaves none. The
 * --keep failures study and the text say the same */
static void test_direction(void **state) {
  rc_fx *fx = *state;
  rc_cmd *c = RUN(fx, "cycle", WLTC, "--vehicles", "1", "--out", fx_path(fx, "dir.db"),
                  "--quiet", "--json");
  want_exit_at(c, 0, __FILE__, __LINE__);
  const rc_jvalue *d = rc_json_member(fx_json_at(fx, c->out, __FILE__, __LINE__), "direction");
  assert_non_null(d);
  assert_close(jnum(d, "events"), 197, 0);
  assert_close(jnum(d, "reversed"), 80, 0);
  assert_close(jnum(d, "w_oc_ratio"), 0.7, 0);
  assert_int_equal(rc_json_member(d, "w_oc_ratio_up")->type, RC_J_NULL);
  static const struct {
    const char *current, *target;
    int n;
    double step;
  } want[] = {{"1", "2", 21, 2.23 / 3.14}, {"3", "4", 24, 1.00 / 1.41}, {"4", "5", 17, 0.92},
              {"5", "6", 7, 0.76 / 0.92},  {"6", "7", 11, 0.6 / 0.76}};
  const rc_jvalue *pairs = rc_json_member(d, "pairs");
  assert_int_equal(pairs->n, 5);
  for (int k = 0; k < 5; k++) {
    const rc_jvalue *q = &pairs->values[k];
    assert_string_equal(jstr(q, "current"), want[k].current);
    assert_string_equal(jstr(q, "target"), want[k].target);
    assert_close(jnum(q, "events"), want[k].n, 0);
    assert_close(jnum(q, "ratio_step"), want[k].step, 1e-15);
    assert_close(jnum(q, "w_oc_ratio"), 0.7, 0);
    /* the gear's speed against the sleeve's: 0.7 / step - 1 < 0, sped up */
    assert_close(jnum(q, "slip"), 0.7 / want[k].step - 1, 1e-15);
    assert_true(jnum(q, "slip") < 0);
  }
  /* the text: the count, a row per pair, what it means */
  c = RUN(fx, "cycle", WLTC, "--vehicles", "1", "--out", fx_path(fx, "dirt.db"), "--quiet",
          "--keep", "failures");
  want_exit_at(c, 0, __FILE__, __LINE__);
  want_has_at("stdout", c->out,
              "\nsynchronized against their shift's direction: 80 of 197 events per vehicle "
              "(SPEC 10: w_oc = 0.7 w_cc for every event)\n",
              __FILE__, __LINE__);
  want_has_at("stdout", c->out, "  4 -> 5              17                0.92        0.7  -23.9 %\n",
              __FILE__, __LINE__);
  want_has_at("stdout", c->out, "of target gears 2, 4, 5, 6, 7 above are this assumption's",
              __FILE__, __LINE__);
  /* cycle.w_oc_ratio_up: 1: no upshift against its direction */
  char text[1024];
  snprintf(text, sizeof text, "base: %s\ncycle:\n  w_oc_ratio_up: 1\n", WLTC);
  const char *up = fx_write(fx, "up1.yaml", text);
  c = RUN(fx, "cycle", up, "--vehicles", "1", "--out", fx_path(fx, "up1.db"), "--quiet",
          "--json", "--keep", "failures");
  want_exit_at(c, 0, __FILE__, __LINE__);
  d = rc_json_member(fx_json_at(fx, c->out, __FILE__, __LINE__), "direction");
  assert_close(jnum(d, "reversed"), 0, 0);
  assert_close(jnum(d, "w_oc_ratio_up"), 1, 0);
  assert_int_equal(rc_json_member(d, "pairs")->n, 0);
  c = RUN(fx, "cycle", up, "--vehicles", "1", "--out", fx_path(fx, "up1t.db"), "--quiet");
  want_has_at("stdout", c->out,
              "synchronized against their shift's direction: 0 of 197 events per vehicle "
              "(w_oc = 0.7 w_cc, upshifts 1 w_cc (cycle.w_oc_ratio_up, beyond SPEC 10))\n",
              __FILE__, __LINE__);
  assert_null(strstr(c->out, "this assumption's"));
}

#define T(f) cmocka_unit_test_setup_teardown(f, fx_setup, fx_teardown)

int main(void) {
  const struct CMUnitTest tests[] = {T(test_events), T(test_study_identical), T(test_reproduce),
                                     T(test_equals_batch), T(test_kill_resume), T(test_keep_failures),
                                     T(test_blocking_warning), T(test_bad_input),
                                     T(test_option_needs), T(test_direction)};
  return cmocka_run_group_tests(tests, NULL, NULL);
}

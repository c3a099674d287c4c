/* test_cli_cycle_shard.c - `railcal cycle --shard k/K` and `railcal merge` of the
 * shards, run as a user would: K = 3 shards of a 10-vehicle fleet hold the
 * vehicles of the split rule, and merged (in any order) they are the one-process
 * study byte for byte (events, summary table, printed answers, --json, the
 * report), with --keep all and --keep failures; shards stopped (SIGTERM, kill -9)
 * and resumed merge to the same; and every bad merge is refused with exit 2. */
#include <sqlite3.h>

#include "util/rc_cli_fixture.h"

#define SWEEP RC_SOURCE_DIR "/params/scenarios/downshift_3_2_sweep.yaml"

/* a cycle file over trace csv: the thesis, cold oil at 20 degC throughout (some
 * events fail), parts spread per vehicle, z per event */
static const char *cold_cycle(rc_fx *fx, const char *name) {
  static const char trace[] = "t_s,v_kmh\n0,0\n1,50\n2,50\n3,50\n4,40\n5,30\n6,20\n7,10\n8,10\n";
  char body[1024];
  fx_write(fx, "shard_trace.csv", trace);
  snprintf(body, sizeof body,
           "cycle:\n  speed: shard_trace.csv\n  oil: {T_start: 20 degC, T_end: 20 degC, tau: 900 s}\n"
           "controller: {mode: supervisor}\n"
           "spread:\n  scenario.z: uniform(-pitch/2, pitch/2)\n"
           "  clutch_drag.mu_cd: uniform(0.02, 0.05)\n"
           "  synchronizer.mu_solid: truncnormal(0.09, 0.005, 0.08, 0.10)\n");
  return fx_write_thesis(fx, name, body);
}

/* the text after the first two lines (the run's header and its database) */
static const char *after_header(const char *out) {
  const char *p = strchr(out, '\n');
  assert_non_null(p);
  p = strchr(p + 1, '\n');
  assert_non_null(p);
  return p + 1;
}

static char *export_table(rc_fx *fx, const char *db, const char *table) {
  rc_cmd *c = RUN(fx, "export", db, "--csv", "--table", table);
  want_exit_at(c, 0, __FILE__, __LINE__);
  return c->out;
}

/* the integers of the first row of sql on db */
static void sql_ints(const char *db, const char *sql, long *v, int n) {
  sqlite3 *h = NULL;
  sqlite3_stmt *q = NULL;
  assert_int_equal(sqlite3_open_v2(db, &h, SQLITE_OPEN_READONLY, NULL), SQLITE_OK);
  if (sqlite3_prepare_v2(h, sql, -1, &q, NULL) != SQLITE_OK) fail_msg("%s: %s", sql, sqlite3_errmsg(h));
  assert_int_equal(sqlite3_step(q), SQLITE_ROW);
  for (int i = 0; i < n; i++) v[i] = (long)sqlite3_column_int64(q, i);
  sqlite3_finalize(q);
  sqlite3_close(h);
}

/* shard k/3 of the 10-vehicle study (keep mode, extra argument or NULL) */
static rc_cmd *shard(rc_fx *fx, const char *file, const char *db, const char *k, const char *keep,
                     const char *extra) {
  rc_cmd *c = extra ? RUN(fx, "cycle", file, "--vehicles", "10", "--seed", "7", "--keep", keep,
                          "--shard", k, "--out", db, "--quiet", extra)
                    : RUN(fx, "cycle", file, "--vehicles", "10", "--seed", "7", "--keep", keep,
                          "--shard", k, "--out", db, "--quiet");
  want_exit_at(c, 0, __FILE__, __LINE__);
  return c;
}

/* the merge of a, b, c into out equals the one-process study one (its output
 * text one_out) in every table and in what it prints */
static void want_merge_equals(rc_fx *fx, const char *one, const char *one_out, const char *out,
                              const char *a, const char *b, const char *c, const char *keep) {
  rc_cmd *m = RUN(fx, "merge", a, b, c, "--out", out);
  want_exit_at(m, 0, __FILE__, __LINE__);
  want_empty_at("stderr", m->err, __FILE__, __LINE__);
  want_has_at("merge header", m->out, "3 shards of the drive-cycle study", __FILE__, __LINE__);
  want_same_at(export_table(fx, one, "samples"), export_table(fx, out, "samples"), keep,
               __FILE__, __LINE__);
  want_same_at(export_table(fx, one, "summary"), export_table(fx, out, "summary"), keep,
               __FILE__, __LINE__);
  want_same_at(after_header(one_out), after_header(m->out), keep, __FILE__, __LINE__);
  long run[3];
  sql_ints(out, "SELECT shard_k * 10 + shard_n, \"first\", \"end\" FROM run", run, 3);
  assert_int_equal(run[0], 11);
  assert_int_equal(run[1], 0);
  assert_int_equal(run[2], 60);
}

/* the vehicles of shard k/3 of 10: [floor((k-1) 10/3), floor(k 10/3)); merged in
 * any order, the study of one process, with either keep mode */
static void test_shards_merge(void **state) {
  rc_fx *fx = *state;
  const char *file = cold_cycle(fx, "c.yaml");
  const char *keeps[] = {"all", "failures"};
  for (int q = 0; q < 2; q++) {
    const char *keep = keeps[q];
    char name[5][32];
    for (int i = 0; i < 5; i++) snprintf(name[i], sizeof name[i], "%s_%d.db", keep, i);
    const char *one = fx_path(fx, name[0]), *p1 = fx_path(fx, name[1]), *p2 = fx_path(fx, name[2]),
               *p3 = fx_path(fx, name[3]), *out = fx_path(fx, name[4]);
    rc_cmd *o = RUN(fx, "cycle", file, "--vehicles", "10", "--seed", "7", "--keep", keep, "--out",
                    one, "--quiet");
    want_exit_at(o, 0, __FILE__, __LINE__);
    shard(fx, file, p1, "1/3", keep, NULL);
    rc_cmd *s2 = shard(fx, file, p2, "2/3", keep, "--json");
    shard(fx, file, p3, "3/3", keep, NULL);
    /* 6 events a vehicle; shard 2/3 holds vehicles 3, 4, 5 and answers for them */
    long v[3];
    sql_ints(p2, "SELECT \"first\", \"end\", shard_k FROM run", v, 3);
    assert_int_equal(v[0], 18);
    assert_int_equal(v[1], 36);
    assert_int_equal(v[2], 2);
    sql_ints(p3, "SELECT \"first\", \"end\", shard_n FROM run", v, 3);
    assert_int_equal(v[0], 36);
    assert_int_equal(v[1], 60);
    if (q == 0) {
      sql_ints(p2, "SELECT min(\"cycle.vehicle\"), max(\"cycle.vehicle\"), count(*) FROM samples", v, 3);
      assert_int_equal(v[0], 3);
      assert_int_equal(v[1], 5);
      assert_int_equal(v[2], 18);
    }
    const rc_jvalue *j = fx_json_at(fx, s2->out, __FILE__, __LINE__);
    assert_close(jnum(j, "vehicles"), 3, 0);
    assert_close(jnum(rc_json_member(j, "per_event"), "events"), 18, 0);
    want_merge_equals(fx, one, o->out, out, p3, p1, p2, keep);
    /* the fleet has failed events: the tallies and the commands are tested */
    want_has_at("merged answers", export_table(fx, out, "summary"), "cycle_failure,", __FILE__,
                __LINE__);
    /* --json of the merge is the study's */
    snprintf(name[4], sizeof name[4], "%s_j.db", keep);
    rc_cmd *mj = RUN(fx, "merge", p1, p2, p3, "--out", fx_path(fx, name[4]), "--json");
    want_exit_at(mj, 0, __FILE__, __LINE__);
    rc_cmd *oj = RUN(fx, "cycle", file, "--vehicles", "10", "--seed", "7", "--keep", keep,
                     "--out", fx_path(fx, name[0][0] == 'a' ? "all_oj.db" : "fail_oj.db"), "--quiet",
                     "--json");
    want_same_at(oj->out, mj->out, "--json", __FILE__, __LINE__);
    /* the report: the same page but for the database's name and the times */
    char cmd[4096];
    const char *r1 = fx_path(fx, q ? "rep_f1" : "rep_a1"), *r2 = fx_path(fx, q ? "rep_f2" : "rep_a2");
    want_exit_at(RUN(fx, "report", one, "--out", r1), 0, __FILE__, __LINE__);
    want_exit_at(RUN(fx, "report", out, "--out", r2), 0, __FILE__, __LINE__);
    snprintf(cmd, sizeof cmd, "diff -r -I '\\.db' -I '(UTC)' '%s' '%s' >&2", r1, r2);
    if (system(cmd) != 0) fail_msg("the reports of %s and %s differ", one, out);
  }
}

/* a shard killed outright (--keep all) or stopped by SIGTERM (--keep failures:
 * its tallies saved) part way and resumed merges to the one-process study */
static void test_shard_resume(void **state) {
  rc_fx *fx = *state;
  const char *file = cold_cycle(fx, "r.yaml");
  const char *keeps[] = {"all", "failures"}, *N = "60";
  const int sigs[] = {SIGKILL, SIGTERM};
  for (int q = 0; q < 2; q++) {
    const char *keep = keeps[q];
    char name[5][32];
    for (int i = 0; i < 5; i++) snprintf(name[i], sizeof name[i], "r%s_%d.db", keep, i);
    const char *one = fx_path(fx, name[0]), *p[3], *out = fx_path(fx, name[4]);
    for (int i = 0; i < 3; i++) p[i] = fx_path(fx, name[i + 1]);
    rc_cmd *o = RUN(fx, "cycle", file, "--vehicles", N, "--seed", "7", "--keep", keep, "--out",
                    one, "--quiet");
    want_exit_at(o, 0, __FILE__, __LINE__);
    want_exit_at(RUN(fx, "cycle", file, "--vehicles", N, "--seed", "7", "--keep", keep, "--shard",
                     "1/3", "--out", p[0], "--quiet"), 0, __FILE__, __LINE__);
    want_exit_at(RUN(fx, "cycle", file, "--vehicles", N, "--seed", "7", "--keep", keep, "--shard",
                     "3/3", "--out", p[2], "--quiet"), 0, __FILE__, __LINE__);
    /* shard 2/3 (vehicles 20-39, events [120, 240)) killed at event 220 or
     * stopped at event 128 (the events before it committed) */
    const char *args[] = {"cycle", file, "--vehicles", N, "--seed", "7", "--keep", keep,
                          "--shard", "2/3", "--batch-size", "4", "--threads", "1", "--out", p[1],
                          "--quiet", NULL};
    char wal[40], shm[40];
    snprintf(wal, sizeof wal, "%s-wal", name[2]);
    snprintf(shm, sizeof shm, "%s-shm", name[2]);
    fx_path(fx, wal);
    fx_path(fx, shm);
    rc_cmd *k = fx_run_raise(fx, args, sigs[q], q ? 128 : 220);
    want_exit_at(k, 128 + sigs[q], __FILE__, __LINE__);
    /* merging it now is refused: events are missing */
    rc_cmd *c = RUN(fx, "merge", p[0], p[1], p[2], "--out", out);
    want_exit_at(c, 2, __FILE__, __LINE__);
    want_has_at("stderr", c->err, "incomplete", __FILE__, __LINE__);
    rc_cmd *r = RUN(fx, "cycle", file, "--vehicles", N, "--seed", "7", "--keep", keep, "--shard",
                    "2/3", "--out", p[1], "--quiet", "--resume");
    want_exit_at(r, 0, __FILE__, __LINE__);
    rc_cmd *m = RUN(fx, "merge", p[2], p[1], p[0], "--out", out);
    want_exit_at(m, 0, __FILE__, __LINE__);
    want_same_at(export_table(fx, one, "samples"), export_table(fx, out, "samples"), keep,
                 __FILE__, __LINE__);
    want_same_at(export_table(fx, one, "summary"), export_table(fx, out, "summary"), keep,
                 __FILE__, __LINE__);
    want_same_at(after_header(o->out), after_header(m->out), keep, __FILE__, __LINE__);
  }
}

/* bad merges: exit 2, the message says why, nothing is written */
static void want_refused_at(rc_cmd *c, const char *out, const char *needle, const char *src,
                            int line) {
  want_exit_at(c, 2, src, line);
  want_has_at("stderr", c->err, needle, src, line);
  want_has_at("stderr", c->err, "nothing was written", src, line);
  if (access(out, F_OK) == 0) fail_msg("%s:%d: %s was written", src, line, out);
}
#define want_refused(c, out, needle) want_refused_at((c), (out), (needle), __FILE__, __LINE__)

static void test_bad_merges(void **state) {
  rc_fx *fx = *state;
  const char *file = cold_cycle(fx, "b.yaml");
  const char *p1 = fx_path(fx, "b1.db"), *p2 = fx_path(fx, "b2.db"), *p3 = fx_path(fx, "b3.db");
  const char *h1 = fx_path(fx, "h1.db"), *n1 = fx_path(fx, "n1.db"), *sw = fx_path(fx, "sw.db");
  const char *out = fx_path(fx, "bad.db");
  shard(fx, file, p1, "1/3", "all", NULL);
  shard(fx, file, p2, "2/3", "all", NULL);
  shard(fx, file, p3, "3/3", "all", NULL);
  /* a missing shard: the missing events named, no --partial offered */
  rc_cmd *c = RUN(fx, "merge", p1, p3, "--out", out);
  want_refused(c, out, "missing [18, 36)");
  if (strstr(c->err, "--partial")) fail_msg("--partial offered for a cycle study: %s", c->err);
  want_refused(RUN(fx, "merge", p1, p3, "--partial", "--out", out), out, "merges whole");
  /* overlapping shards: 1/2 holds vehicles 0-4, 2/3 vehicles 3-5 */
  want_exit_at(RUN(fx, "cycle", file, "--vehicles", "10", "--seed", "7", "--shard", "1/2", "--out",
                   h1, "--quiet"),
               0, __FILE__, __LINE__);
  want_refused(RUN(fx, "merge", h1, p2, p3, "--out", out), out, "in both");
  /* the same shard twice */
  want_refused(RUN(fx, "merge", p1, p1, p2, p3, "--out", out), out, "twice");
  /* another fleet size is another study */
  want_exit_at(RUN(fx, "cycle", file, "--vehicles", "11", "--seed", "7", "--shard", "1/3", "--out",
                   n1, "--quiet"),
               0, __FILE__, __LINE__);
  want_refused(RUN(fx, "merge", n1, p2, p3, "--out", out), out, "not from the same study");
  /* a sweep's database among a cycle study's */
  want_exit_at(RUN(fx, "batch", SWEEP, "--samples", "20", "--out", sw, "--quiet"), 0, __FILE__,
               __LINE__);
  want_refused(RUN(fx, "merge", p1, sw, "--out", out), out, "a drive-cycle study's database");
  want_refused(RUN(fx, "merge", sw, p1, "--out", out), out, "a sweep's");
  /* other keep modes do not mix */
  const char *f2 = fx_path(fx, "f2.db");
  shard(fx, file, f2, "2/3", "failures", NULL);
  want_refused(RUN(fx, "merge", p1, f2, p3, "--out", out), out, "keep mode differs");
  /* usage: a shard past K, K above N, --shard without a fleet */
  c = RUN(fx, "cycle", file, "--vehicles", "10", "--shard", "4/3", "--out", out);
  want_exit_at(c, 2, __FILE__, __LINE__);
  want_has_at("stderr", c->err, "--shard needs k/K", __FILE__, __LINE__);
  c = RUN(fx, "cycle", file, "--vehicles", "2", "--shard", "1/3", "--out", out);
  want_exit_at(c, 2, __FILE__, __LINE__);
  want_has_at("stderr", c->err, "more than the 2 vehicles", __FILE__, __LINE__);
  c = RUN(fx, "cycle", file, "--events", "--shard", "1/3");
  want_exit_at(c, 2, __FILE__, __LINE__);
  /* a resume of a shard as another shard is refused */
  c = RUN(fx, "cycle", file, "--vehicles", "10", "--seed", "7", "--shard", "1/3", "--out", p2,
          "--resume", "--quiet");
  want_exit_at(c, 2, __FILE__, __LINE__);
  want_has_at("stderr", c->err, "shard", __FILE__, __LINE__);
  if (access(out, F_OK) == 0) fail_msg("%s was written", out);
}

#define T(f) cmocka_unit_test_setup_teardown(f, fx_setup, fx_teardown)

int main(void) {
  const struct CMUnitTest tests[] = {T(test_shards_merge), T(test_shard_resume),
                                     T(test_bad_merges)};
  return cmocka_run_group_tests(tests, NULL, NULL);
}

/* test_tune_resume.c - `railcal tune --resume` (optimize/rc_tune_run.c with the
 * tune_replay rows of results/rc_tune_store.c): a tune killed (SIGKILL from the
 * test seam after evaluation k) or stopped with Ctrl-C and resumed gives the
 * uninterrupted run's overlay, DCM file, history CSV and tune rows byte for
 * byte, for a single-stage, a constrained two-stage (ISRES+COBYLA) and a
 * GLOBAL+LOCAL tune; and the refusals: other file contents, other --samples, a
 * finished tune, a database without tune tables, a stored point the optimizer
 * does not ask for again. Every run is a few evaluations of 6 samples. */
#include <dirent.h>
#include <sqlite3.h>
#include <sys/stat.h>

#include "util/rc_cli_fixture.h"

#define DOWNSHIFT RC_SOURCE_DIR "/params/scenarios/downshift_3_2_supervisor.yaml"

/* a small tuning file (6 samples); extra goes into tune: */
static const char *tune_file(rc_fx *fx, const char *name, const char *extra) {
  char text[4096];
  snprintf(text, sizeof text,
           "base: %s\n"
           "spread:\n"
           "  scenario.z: uniform(-pitch/2, pitch/2)\n"
           "  clutch_drag.mu_cd: ±20%%\n"
           "tune:\n"
           "  samples: 6\n"
           "  w_blockout: 10\n"
           "  validation: {samples: 8, seed: 77}\n"
           "%s"
           "  tunables:\n"
           "    controller.presync.Kp: {lower: 10, upper: 300}\n"
           "    controller.sync.I_sync0: {lower: 0.3, upper: 1.0}\n",
           DOWNSHIFT, extra);
  return fx_write(fx, name, text);
}

/* the rows of sql in db as "a|b;..." text (NULL as "NULL", blobs as hex) */
static char *db_rows(const char *db, const char *sql) {
  sqlite3 *h = NULL;
  sqlite3_stmt *q = NULL;
  size_t size = 1 << 16, n = 0;
  char *buf = calloc(1, size);
  assert_non_null(buf);
  assert_int_equal(sqlite3_open_v2(db, &h, SQLITE_OPEN_READONLY, NULL), SQLITE_OK);
  assert_int_equal(sqlite3_prepare_v2(h, sql, -1, &q, NULL), SQLITE_OK);
  while (sqlite3_step(q) == SQLITE_ROW && n + 64 < size)
    for (int c = 0; c < sqlite3_column_count(q) && n + 64 < size; c++) {
      const char *t = (const char *)sqlite3_column_text(q, c);
      n += (size_t)snprintf(buf + n, size - n, "%s%s", t ? t : "NULL",
                            c + 1 < sqlite3_column_count(q) ? "|" : ";\n");
    }
  sqlite3_finalize(q);
  sqlite3_close(h);
  return buf;
}

/* the rows of sql in db equal want (the text freed) */
static void want_rows(const char *db, const char *sql, const char *want) {
  char *got = db_rows(db, sql);
  assert_string_equal(got, want);
  free(got);
}

static void db_exec(const char *db, const char *sql) {
  sqlite3 *h = NULL;
  assert_int_equal(sqlite3_open(db, &h), SQLITE_OK);
  assert_int_equal(sqlite3_exec(h, sql, NULL, NULL, NULL), SQLITE_OK);
  sqlite3_close(h);
}

/* the tune rows a resume must reproduce (not the run row's times) */
static const char *const rc_rows_sql[] = {
    "SELECT algorithm, seed, samples, objective_kind, status FROM tune_run",
    "SELECT * FROM tune_gains ORDER BY rowid",
    "SELECT * FROM tune_history ORDER BY eval",
    "SELECT eval, hex(x), hex(f) FROM tune_replay ORDER BY eval",
    "SELECT * FROM tune_validation ORDER BY rowid",
    "SELECT * FROM tune_sync ORDER BY rowid",
};

/* text with every `from` replaced by `to` (same length) and the overlay's wall
 * time ("evaluations in 12.3 s,") cut out: what may differ between two runs */
static void normalize(char *text, const char *from, const char *to) {
  size_t n = strlen(from);
  for (char *p = text; (p = strstr(p, from)); p += n) memcpy(p, to, n);
  char *p = strstr(text, " evaluations in ");
  if (!p) return;
  p += strlen(" evaluations in ");
  size_t w = strcspn(p, " ");
  memmove(p, p + w, strlen(p + w) + 1);
}

/* the outputs of prefix (dir/prefix_tuned.*) and the rows of its database equal
 * those of the reference run ref (the names of the files and the wall time apart) */
static void want_same_run(rc_fx *fx, const char *ref, const char *run, bool constrained) {
  static const char *const ext[] = {"_tuned.yaml", "_tuned.dcm", "_tuned_history.csv"};
  char a[256], b[256];
  for (int k = 0; k < 3; k++) {
    snprintf(a, sizeof a, "%s%s", ref, ext[k]);
    snprintf(b, sizeof b, "%s%s", run, ext[k]);
    char *ta = read_text(fx_path(fx, a)), *tb = read_text(fx_path(fx, b));
    assert_non_null(ta);
    assert_non_null(tb);
    normalize(ta, ref, ref);
    normalize(tb, run, ref);
    want_same(tb, ta, ext[k]);
    free(ta);
    free(tb);
  }
  snprintf(a, sizeof a, "%s.db", ref);
  snprintf(b, sizeof b, "%s.db", run);
  char da[4200], dbp[4200];
  snprintf(da, sizeof da, "%s", fx_path(fx, a));
  snprintf(dbp, sizeof dbp, "%s", fx_path(fx, b));
  size_t n = sizeof rc_rows_sql / sizeof *rc_rows_sql;
  for (size_t k = 0; k <= n; k++) {
    const char *sql = k < n ? rc_rows_sql[k] : "SELECT * FROM tune_constraints ORDER BY rowid";
    if (k == n && !constrained) break;
    char *ra = db_rows(da, sql), *rb = db_rows(dbp, sql);
    want_same(rb, ra, sql);
    free(ra);
    free(rb);
  }
}

/* the history's rows (header excluded) */
static int history_rows(rc_fx *fx, const char *name) {
  char *t = read_text(fx_path(fx, name));
  assert_non_null(t);
  int rows = -1;
  for (const char *p = t; (p = strchr(p, '\n')); p++) rows++;
  free(t);
  return rows;
}

/* the name in fx's directory of the history's temporary file (name.tmpPID) that
 * a killed tune left, registered with fx (removed at the teardown) */
static const char *killed_history(rc_fx *fx, const char *name, char *buf, size_t size) {
  char prefix[96];
  snprintf(prefix, sizeof prefix, "%s.tmp", name);
  DIR *d = opendir(fx->dir);
  struct dirent *e;
  buf[0] = '\0';
  while (d && !buf[0] && (e = readdir(d)))
    if (strncmp(e->d_name, prefix, strlen(prefix)) == 0) snprintf(buf, size, "%s", e->d_name);
  if (d) closedir(d);
  assert_true(buf[0]);
  fx_path(fx, buf);
  return buf;
}

/* file tuned uninterrupted as ref, killed after evaluation k as run and then
 * resumed: the same outputs and rows; the resume replayed the k stored */
static void kill_and_resume(rc_fx *fx, const char *file, const char *ref, const char *run, int k,
                            bool constrained, const char *stage_k) {
  char out[64], db[64], hist[64], replay[64];
  snprintf(out, sizeof out, "%s_tuned.yaml", ref);
  snprintf(db, sizeof db, "%s.db", ref);
  want_exit(RUN(fx, "tune", file, "--out", fx_path(fx, out), "--db", fx_path(fx, db), "--quiet"),
            0);
  snprintf(hist, sizeof hist, "%s_tuned_history.csv", ref);
  assert_true(history_rows(fx, hist) > k + 1); /* the resume has evaluations to simulate */
  snprintf(out, sizeof out, "%s_tuned.yaml", run);
  snprintf(db, sizeof db, "%s.db", run);
  snprintf(hist, sizeof hist, "%s_tuned_history.csv", run);
  char pout[4200], pdb[4200];
  snprintf(pout, sizeof pout, "%s", fx_path(fx, out));
  snprintf(pdb, sizeof pdb, "%s", fx_path(fx, db));
  rc_cmd *c = fx_run_raise(
      fx, (const char *const[]){"tune", file, "--out", pout, "--db", pdb, "--quiet", NULL},
      SIGKILL, k);
  want_exit(c, 128 + 9);
  /* no history as if complete: its k rows under the temporary name */
  assert_int_not_equal(access(fx_path(fx, hist), F_OK), 0);
  char tmp[320];
  killed_history(fx, hist, tmp, sizeof tmp);
  assert_int_equal(history_rows(fx, tmp), k);
  assert_int_not_equal(access(pout, F_OK), 0);
  /* evaluation k (the last line) is in the stage asked for */
  char *h = read_text(fx_path(fx, tmp));
  const char *last = h + strlen(h) - 1;
  while (last > h && last[-1] != '\n') last--;
  want_has(last, stage_k);
  free(h);
  /* the same command with --resume (progress on: the replayed count) */
  c = RUN(fx, "tune", file, "--out", pout, "--db", pdb, "--resume");
  want_exit(c, 0);
  snprintf(replay, sizeof replay, "(replayed %d of %d stored)", k, k);
  want_has(c->err, replay);
  want_same_run(fx, ref, run, constrained);
}

/* one stage (BOBYQA), killed after evaluation 3 of 8 */
static void test_resume_single_stage(void **state) {
  rc_fx *fx = *state;
  const char *file = tune_file(fx, "s.yaml", "  algorithm: BOBYQA\n  maxeval: 8\n");
  kill_and_resume(fx, file, "s_ref", "s_run", 3, false, ",BOBYQA,");
}

/* GLOBAL+LOCAL: killed in the local stage (evaluation 8 of 10: the global stage
 * has 1 + floor(0.5 * 9) = 5) */
static void test_resume_two_stage(void **state) {
  rc_fx *fx = *state;
  const char *file = tune_file(fx, "g.yaml", "  algorithm: CRS2_LM+BOBYQA\n  maxeval: 10\n");
  kill_and_resume(fx, file, "g_ref", "g_run", 8, false, ",BOBYQA,");
  char *h = read_text(fx_path(fx, "g_run_tuned_history.csv"));
  want_has(h, ",BOBYQA,");
  want_has(h, ",CRS2_LM,");
  free(h);
}

/* a constrained tune (ISRES+COBYLA with max_blockout_rate and a constraint),
 * killed in the local stage (evaluation 6 of 9) */
static void test_resume_constrained(void **state) {
  rc_fx *fx = *state;
  const char *file = tune_file(fx, "c.yaml",
                               "  algorithm: ISRES+COBYLA\n  maxeval: 9\n"
                               "  max_blockout_rate: 0.5\n"
                               "  constraints: {v_ring: {p99: 5 m/s}}\n");
  kill_and_resume(fx, file, "c_ref", "c_run", 6, true, ",COBYLA,");
}

/* Ctrl-C after evaluation 3: exit 130 with the best so far and the exact resume
 * command, which continues to the uninterrupted result */
static void test_resume_ctrl_c(void **state) {
  rc_fx *fx = *state;
  const char *file = tune_file(fx, "i.yaml", "  algorithm: BOBYQA\n  maxeval: 7\n");
  want_exit(RUN(fx, "tune", file, "--out", fx_path(fx, "i_ref_tuned.yaml"), "--db",
                fx_path(fx, "i_ref.db"), "--quiet"),
            0);
  char pout[4200], pdb[4200];
  snprintf(pout, sizeof pout, "%s", fx_path(fx, "i_run_tuned.yaml"));
  snprintf(pdb, sizeof pdb, "%s", fx_path(fx, "i_run.db"));
  rc_cmd *c = fx_run_raise(
      fx, (const char *const[]){"tune", file, "--out", pout, "--db", pdb, "--quiet", NULL},
      SIGINT, 3);
  want_exit(c, 130);
  want_has(c->err, "interrupted after 3 evaluations");
  want_rows(pdb, "SELECT status FROM tune_run", "interrupted;\n");
  /* the printed command, run as given (its program name is the tested railcal) */
  const char *r = strstr(c->err, "resume: ");
  assert_non_null(r);
  char cmd[8192];
  snprintf(cmd, sizeof cmd, "%.*s", (int)strcspn(r + 8, "\n"), r + 8);
  want_has(cmd, " --resume");
  const char *argv[32];
  int argc = fx_split_command(cmd, argv, 31);
  assert_true(argc > 2);
  argv[argc] = NULL;
  c = fx_run(fx, argv + 1);
  want_exit(c, 0);
  want_same_run(fx, "i_ref", "i_run", false);
}

/* what a resume refuses, exit 2, the database left as it was */
static void test_resume_refusals(void **state) {
  rc_fx *fx = *state;
  const char *file = tune_file(fx, "r.yaml", "  algorithm: BOBYQA\n  maxeval: 6\n");
  char pout[4200], pdb[4200];
  snprintf(pout, sizeof pout, "%s", fx_path(fx, "r_tuned.yaml"));
  snprintf(pdb, sizeof pdb, "%s", fx_path(fx, "r.db"));
  rc_cmd *c = fx_run_raise(
      fx, (const char *const[]){"tune", file, "--out", pout, "--db", pdb, "--quiet", NULL},
      SIGKILL, 3);
  want_exit(c, 128 + 9);
  char tmp[320];
  killed_history(fx, "r_tuned_history.csv", tmp, sizeof tmp);
  char *before = db_rows(pdb, "SELECT eval, hex(x), hex(f) FROM tune_replay ORDER BY eval");
  /* without --db; without --resume the database is refused with the hint */
  c = RUN(fx, "tune", file, "--out", pout, "--resume");
  want_exit(c, 2);
  want_has(c->err, "--resume needs --db FILE");
  c = RUN(fx, "tune", file, "--out", pout, "--db", pdb, "--force", "--quiet");
  want_exit(c, 2);
  want_has(c->err, "or --resume to continue an interrupted tune");
  /* other --samples */
  c = RUN(fx, "tune", file, "--out", pout, "--db", pdb, "--resume", "--samples", "7", "--quiet");
  want_exit(c, 2);
  want_has(c->err, "the sample count differs (the database has 6, this run 7");
  /* other file contents: the line that differs */
  const char *other = tune_file(fx, "r.yaml", "  algorithm: BOBYQA\n  maxeval: 6\n"
                                              "  t_penalty: 0.9\n");
  c = RUN(fx, "tune", other, "--out", pout, "--db", pdb, "--resume", "--quiet");
  want_exit(c, 2);
  want_has(c->err, "the inputs differ");
  want_has(c->err, "\"tune.t_penalty 0.90000000000000002\" in this run");
  char *after = db_rows(pdb, "SELECT eval, hex(x), hex(f) FROM tune_replay ORDER BY eval");
  want_same(after, before, "the stored evaluations after the refusals");
  free(after);
  /* a stored point the optimizer does not ask for (another binary): refused, not mixed */
  file = tune_file(fx, "r.yaml", "  algorithm: BOBYQA\n  maxeval: 6\n");
  db_exec(pdb, "UPDATE tune_replay SET x = zeroblob(16) WHERE eval = 2");
  c = RUN(fx, "tune", file, "--out", pout, "--db", pdb, "--resume", "--quiet");
  want_exit(c, 2);
  want_has(c->err, "evaluation 2 of the database was at controller.presync.Kp = 0, this run");
  want_rows(pdb, "SELECT count(*) FROM tune_history", "3;\n");
  want_rows(pdb, "SELECT count(*) FROM tune_replay", "3;\n");
  free(before);
  /* a finished tune */
  want_exit(RUN(fx, "tune", file, "--out", fx_path(fx, "d_tuned.yaml"), "--db",
                fx_path(fx, "d.db"), "--quiet"),
            0);
  c = RUN(fx, "tune", file, "--out", fx_path(fx, "d_tuned.yaml"), "--db", fx_path(fx, "d.db"),
          "--resume", "--quiet");
  want_exit(c, 2);
  want_has(c->err, "its tune finished (status done): nothing to resume");
  /* a database without tune tables, and no database at all */
  const char *plain = fx_path(fx, "plain.db");
  db_exec(plain, "CREATE TABLE other(a INTEGER)");
  c = RUN(fx, "tune", file, "--out", pout, "--db", plain, "--resume", "--quiet");
  want_exit(c, 2);
  want_has(c->err, "it holds no tuning run");
  c = RUN(fx, "tune", file, "--out", pout, "--db", fx_path(fx, "none.db"), "--resume", "--quiet");
  want_exit(c, 2);
  want_has(c->err, "no such file");
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_resume_single_stage, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_resume_two_stage, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_resume_constrained, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_resume_ctrl_c, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_resume_refusals, fx_setup, fx_teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

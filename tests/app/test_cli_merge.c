/* test_cli_merge.c - `railcal merge` run as a user would: shards 1..3 merged equal
 * one run (samples, summary, the printed statistics, the run row, --resume), a
 * partial set (refused with the missing ranges, or --partial and then --resume),
 * and every refusal: other studies, a shard twice, overlapping samples, files
 * that are not railcal databases or are damaged, an existing --out; studies with
 * a failure set and stratified ones (proportional, Neyman) merged equal one run,
 * other failure sets or strata refused. */
#include <sqlite3.h>

#include "util/rc_cli_fixture.h"

#define SWEEP RC_SOURCE_DIR "/params/scenarios/downshift_3_2_sweep.yaml"
#define N_TEXT "300"

static char *export_table(rc_fx *fx, const char *db, const char *table) {
  rc_cmd *c = RUN(fx, "export", db, "--csv", "--table", table);
  want_exit_at(c, 0, __FILE__, __LINE__);
  return c->out;
}

/* the first text column of the first row of sql on db ("" when none) */
static void sql_text(const char *db, const char *sql, char *out, size_t size) {
  sqlite3 *h = NULL;
  sqlite3_stmt *q = NULL;
  out[0] = '\0';
  assert_int_equal(sqlite3_open_v2(db, &h, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, NULL), SQLITE_OK);
  int rc = sqlite3_prepare_v2(h, sql, -1, &q, NULL);
  if (rc != SQLITE_OK) fail_msg("%s: %s", sql, sqlite3_errmsg(h));
  rc = sqlite3_step(q);
  if (rc == SQLITE_ROW && sqlite3_column_text(q, 0))
    snprintf(out, size, "%s", (const char *)sqlite3_column_text(q, 0));
  else if (rc != SQLITE_ROW && rc != SQLITE_DONE)
    fail_msg("%s: %s", sql, sqlite3_errmsg(h));
  sqlite3_finalize(q);
  sqlite3_close(h);
}

static void copy_file(const char *from, const char *to) {
  char *cmd = NULL;
  size_t len = 0;
  FILE *m = open_memstream(&cmd, &len);
  fprintf(m, "cp '%s' '%s'", from, to);
  fclose(m);
  assert_int_equal(system(cmd), 0);
  free(cmd);
}

static bool exists(const char *path) { return access(path, F_OK) == 0; }

/* shard k/3 of the 300-sample sweep into name (extra args appended) */
static const char *run_shard(rc_fx *fx, const char *name, const char *shard, const char *threads) {
  const char *db = fx_path(fx, name);
  want_exit_at(RUN(fx, "batch", SWEEP, "--samples", N_TEXT, "--shard", shard, "--threads", threads,
                   "--out", db, "--quiet"),
               0, __FILE__, __LINE__);
  return db;
}

/* the printed summary without its first two lines (the run's header and file) */
static const char *after_header(const char *out) {
  const char *p = strchr(out, '\n');
  assert_non_null(p);
  p = strchr(p + 1, '\n');
  assert_non_null(p);
  return p + 1;
}

/* a refusal: exit 2, the message names needle and the file, nothing written */
static void want_refusal_at(rc_cmd *c, const char *out, const char *needle, const char *file,
                            const char *src, int line) {
  want_exit_at(c, 2, src, line);
  want_has_at("stderr", c->err, needle, src, line);
  if (file) want_has_at("stderr", c->err, file, src, line);
  want_has_at("stderr", c->err, "nothing was written", src, line);
  if (exists(out)) fail_msg("%s:%d: %s was written", src, line, out);
}
#define want_refusal(c, out, needle, file) \
  want_refusal_at((c), (out), (needle), (file), __FILE__, __LINE__)

/* shards 1..3 merged (in any order) are the one-process sweep */
static void test_merge_equals_one_run(void **state) {
  rc_fx *fx = *state;
  const char *s1 = run_shard(fx, "s1.db", "1/3", "1");
  const char *s2 = run_shard(fx, "s2.db", "2/3", "2");
  const char *s3 = run_shard(fx, "s3.db", "3/3", "1");
  const char *one = fx_path(fx, "one.db"), *merged = fx_path(fx, "m.db");
  rc_cmd *r1 = RUN(fx, "batch", SWEEP, "--samples", N_TEXT, "--threads", "2", "--out", one, "--quiet");
  want_exit(r1, 0);
  rc_cmd *m = RUN(fx, "merge", s3, s1, s2, "--out", merged);
  want_exit(m, 0);
  want_empty(m->err); /* a copy under 2 s draws no progress line */
  /* a long copy shows batch's progress line on stderr (here from the start:
   * RAILCAL_PROGRESS_AFTER=0), the last one with every row; --quiet none */
  assert_int_equal(setenv("RAILCAL_PROGRESS_AFTER", "0", 1), 0);
  rc_cmd *mp = RUN(fx, "merge", s3, s1, s2, "--out", fx_path(fx, "mp.db"));
  rc_cmd *mq = RUN(fx, "merge", s3, s1, s2, "--out", fx_path(fx, "mq.db"), "--quiet");
  unsetenv("RAILCAL_PROGRESS_AFTER");
  want_exit(mp, 0);
  want_has(mp->err, "merge: 300/300 rows (100.0%)  ");
  want_has(mp->err, " rows/s  elapsed ");
  want_exit(mq, 0);
  want_empty(mq->err);
  want_same(after_header(m->out), after_header(mp->out), "the summary beside a progress line");
  want_same(export_table(fx, one, "samples"), export_table(fx, merged, "samples"), "samples export");
  want_same(export_table(fx, one, "summary"), export_table(fx, merged, "summary"), "summary export");
  want_same(after_header(r1->out), after_header(m->out), "printed summary");
  /* the run row: the whole sweep, done, the shards' fingerprint */
  char a[256], b[256];
  sql_text(merged, "SELECT shard_k || '/' || shard_n || ' [' || \"first\" || ', ' || \"end\" || ') ' || status FROM run", a, sizeof a);
  assert_string_equal(a, "1/1 [0, 300) done");
  sql_text(merged, "SELECT fingerprint FROM run", a, sizeof a);
  sql_text(one, "SELECT fingerprint FROM run", b, sizeof b);
  assert_int_equal(strlen(a), 16);
  assert_string_equal(a, b);
  sql_text(s2, "SELECT fingerprint FROM run", b, sizeof b);
  assert_string_equal(a, b);
  /* --resume takes it as the finished one-process run */
  rc_cmd *res = RUN(fx, "batch", SWEEP, "--samples", N_TEXT, "--out", merged, "--resume", "--quiet");
  want_exit(res, 0);
  want_same(after_header(r1->out), after_header(res->out), "resumed summary");
  want_same(export_table(fx, one, "samples"), export_table(fx, merged, "samples"), "after resume");
  /* and the report reads it */
  rc_cmd *rep = RUN(fx, "report", merged, "--out", fx_path(fx, "rep"));
  if (rep->status != 0) fail_msg("report of the merged database: %s", rep->err);
  /* the merged file is a finished sweep for merging too: a shard on top overlaps */
  const char *again = fx_path(fx, "again.db");
  want_refusal(RUN(fx, "merge", merged, s2, "--out", again), again, "in both", s2);
}

/* a shard stopped short: refused with the missing range, merged with --partial,
 * and a merged prefix resumes to the one-process sweep */
static void test_merge_partial(void **state) {
  rc_fx *fx = *state;
  const char *s1 = run_shard(fx, "s1.db", "1/3", "1");
  const char *s2 = run_shard(fx, "s2.db", "2/3", "1");
  const char *s3 = run_shard(fx, "s3.db", "3/3", "1");
  char tmp[64];
  /* shard 2 killed after sample 149 was committed, shard 3 after 249 */
  sql_text(s2, "DELETE FROM samples WHERE idx >= 150", tmp, sizeof tmp);
  sql_text(s3, "DELETE FROM samples WHERE idx >= 250", tmp, sizeof tmp);
  const char *out = fx_path(fx, "m.db");
  rc_cmd *c = RUN(fx, "merge", s1, s2, s3, "--out", out);
  want_refusal(c, out, "[150, 200) (shard 2/3 in", s2);
  want_has(c->err, "[250, 300) (shard 3/3 in");
  want_has(c->err, "--partial");
  want_has(c->err, "200 of 300 samples");
  /* only shard 1: the rest is missing, no input covers it */
  c = RUN(fx, "merge", s1, "--out", out);
  want_refusal(c, out, "[100, 300) (no input covers it)", NULL);

  /* --partial: what is there, marked interrupted */
  const char *part = fx_path(fx, "part.db");
  c = RUN(fx, "merge", s1, s2, s3, "--out", part, "--partial", "--json");
  want_exit(c, 0);
  want_has(c->err, "partial");
  /* holes before the end: no --resume fills them, the missing shards do (merge,
   * export and report say so alike) */
  want_has(c->err, "run the missing shards, then merge every shard's own database again");
  rc_cmd *ex = RUN(fx, "export", part, "--csv", "--out", fx_path(fx, "part.csv"));
  want_exit(ex, 0);
  want_has(ex->err, "not a prefix of its range");
  want_has(ex->err, "run the missing shards");
  rc_cmd *rep = RUN(fx, "report", part, "--out", fx_path(fx, "part_report"));
  want_has(rep->out, "not a prefix of its range");
  assert_null(strstr(rep->out, "--resume"));
  /* the partial merge is no merge input: said so, not only "damaged" */
  rc_cmd *again = RUN(fx, "merge", part, s2, "--out", fx_path(fx, "again.db"));
  want_exit(again, 2);
  want_has(again->err, "a --partial merge with a gap is no merge input: merge the shards' own "
                       "databases");
  const rc_jvalue *j = fx_json(fx, c->out);
  assert_close(jnum(j, "n"), 200, 0);
  sql_text(part, "SELECT status FROM run", tmp, sizeof tmp);
  assert_string_equal(tmp, "interrupted");
  sql_text(part, "SELECT count(*) FROM samples", tmp, sizeof tmp);
  assert_string_equal(tmp, "200");

  /* a merged prefix continues with --resume to the rows of the one-process sweep */
  copy_file(s1, fx_path(fx, "s1b.db"));
  const char *pre = fx_path(fx, "pre.db");
  c = RUN(fx, "merge", s1, run_shard(fx, "s2full.db", "2/3", "2"), "--out", pre, "--partial");
  want_exit(c, 0);
  want_has(c->err, "the missing samples are at the end: --resume of the sweep on this database "
                   "continues it");
  const char *one = fx_path(fx, "one.db");
  want_exit(RUN(fx, "batch", SWEEP, "--samples", N_TEXT, "--out", one, "--quiet"), 0);
  want_exit(RUN(fx, "batch", SWEEP, "--samples", N_TEXT, "--out", pre, "--resume", "--quiet"), 0);
  want_same(export_table(fx, one, "samples"), export_table(fx, pre, "samples"), "resumed merge");
  want_same(export_table(fx, one, "summary"), export_table(fx, pre, "summary"), "resumed summary");
}

/* every refusal: exit 2, the file and what differs, nothing written */
static void test_merge_refusals(void **state) {
  rc_fx *fx = *state;
  const char *s1 = run_shard(fx, "s1.db", "1/3", "1");
  const char *s2 = run_shard(fx, "s2.db", "2/3", "1");
  const char *s3 = run_shard(fx, "s3.db", "3/3", "1");
  const char *out = fx_path(fx, "out.db");
  char tmp[64];

  /* other studies: seed, effective parameters, N, plan */
  const char *seed = fx_path(fx, "seed.db");
  want_exit(RUN(fx, "batch", SWEEP, "--samples", N_TEXT, "--shard", "2/3", "--seed", "7", "--out",
                seed, "--quiet"), 0);
  rc_cmd *c = RUN(fx, "merge", s1, seed, s3, "--out", out);
  want_refusal(c, out, "the seed differs", seed);
  want_has(c->err, "not from the same study");
  const char *par = fx_path(fx, "par.db");
  want_exit(RUN(fx, "batch", SWEEP, "--samples", N_TEXT, "--shard", "2/3", "--set",
                "synchronizer.mu_solid=0.085", "--out", par, "--quiet"), 0);
  want_refusal(RUN(fx, "merge", s1, par, s3, "--out", out), out, "effective parameters differ", par);
  const char *nn = fx_path(fx, "n.db");
  want_exit(RUN(fx, "batch", SWEEP, "--samples", "330", "--shard", "2/3", "--out", nn, "--quiet"), 0);
  want_refusal(RUN(fx, "merge", s1, nn, s3, "--out", out), out, "sample count N differs", nn);
  const char *sp = fx_path(fx, "sp.db");
  want_exit(RUN(fx, "batch", SWEEP, "--samples", N_TEXT, "--shard", "2/3", "--set",
                "spread.clutch_drag.mu_cd=±10%", "--out", sp, "--quiet"), 0);
  want_refusal(RUN(fx, "merge", s1, sp, s3, "--out", out), out, "the spread of clutch_drag.mu_cd differs", sp);

  /* the same shard twice, the same file twice, overlapping shards */
  const char *s2b = fx_path(fx, "s2b.db");
  copy_file(s2, s2b);
  want_refusal(RUN(fx, "merge", s1, s2, s2b, s3, "--out", out), out, "the same shard 2/3", s2b);
  want_refusal(RUN(fx, "merge", s1, s2, s2, s3, "--out", out), out, "given twice", s2);
  const char *h1 = fx_path(fx, "h1.db");
  want_exit(RUN(fx, "batch", SWEEP, "--samples", N_TEXT, "--shard", "1/2", "--out", h1, "--quiet"), 0);
  c = RUN(fx, "merge", h1, s2, s3, "--out", out);
  want_refusal(c, out, "samples [100, 150) are in both", h1);

  /* not railcal's: a text file, a foreign SQLite file, a tuning-like file */
  const char *txt = fx_write(fx, "notes.db", "these are not samples\n");
  want_refusal(RUN(fx, "merge", s1, txt, s3, "--out", out), out, "not a railcal results database", txt);
  const char *foreign = fx_path(fx, "foreign.db");
  sql_text(foreign, "CREATE TABLE t (x)", tmp, sizeof tmp);
  want_refusal(RUN(fx, "merge", s1, s2, foreign, "--out", out), out, "not a railcal results database", foreign);
  want_refusal(RUN(fx, "merge", s1, s2, fx_path(fx, "missing.db"), "--out", out), out,
               "No such file", "missing.db");

  /* damaged: a page overwritten, a run row edited behind its fingerprint */
  const char *bad = fx_path(fx, "bad.db");
  copy_file(s2, bad);
  FILE *f = fopen(bad, "r+b");
  assert_non_null(f);
  assert_int_equal(fseek(f, 0, SEEK_END), 0);
  long size = ftell(f);
  assert_true(size > 4 * 4096);
  char junk[4096];
  memset(junk, 0xA5, sizeof junk);
  assert_int_equal(fseek(f, size - 2 * 4096, SEEK_SET), 0);
  assert_int_equal(fwrite(junk, 1, sizeof junk, f), sizeof junk);
  assert_int_equal(fclose(f), 0);
  want_refusal(RUN(fx, "merge", s1, bad, s3, "--out", out), out, "is damaged", bad);
  const char *edited = fx_path(fx, "edited.db");
  copy_file(s2, edited);
  sql_text(edited, "UPDATE run SET seed = '7'", tmp, sizeof tmp);
  want_refusal(RUN(fx, "merge", s1, edited, s3, "--out", out), out, "does not match the fingerprint", edited);
  const char *holes = fx_path(fx, "holes.db");
  copy_file(s2, holes);
  sql_text(holes, "DELETE FROM samples WHERE idx = 120", tmp, sizeof tmp);
  want_refusal(RUN(fx, "merge", s1, holes, s3, "--out", out), out, "not a prefix", holes);

  /* an existing --out is never overwritten */
  const char *taken = fx_write(fx, "taken.db", "mine\n");
  c = RUN(fx, "merge", s1, s2, s3, "--out", taken);
  want_exit(c, 2);
  want_has(c->err, "already exists");
  char *kept = read_text(taken);
  assert_string_equal(kept, "mine\n");
  free(kept);
  /* usage */
  want_exit(RUN(fx, "merge", s1, s2, s3), 2);
  want_exit(RUN(fx, "merge", "--out", out), 2);
  assert_false(exists(out));
}

/* ---- --keep failures ---- */

#define COLD RC_SOURCE_DIR "/params/scenarios/downshift_3_2_cold_sweep.yaml"

/* the tally tables and the stored rows of a --keep failures database */
static void keep_content(const char *db, char *out, size_t size) {
  static const char *const sql[] = {
      "SELECT group_concat(\"first\" || ',' || \"end\", ';') FROM done",
      "SELECT group_concat(outcome || n, ';') FROM tally_outcome",
      "SELECT group_concat(metric || n || quote(min) || quote(max) || hex(sum) || hex(sum2), ';') "
      "FROM tally_metric",
      "SELECT group_concat(metric || bin || n, ';') FROM tally_hist",
      "SELECT group_concat(input || bin || outcome || n, ';') FROM tally_bin",
      "SELECT group_concat(idx || outcome, ';') FROM samples",
  };
  out[0] = '\0';
  for (size_t i = 0; i < sizeof sql / sizeof sql[0]; i++) {
    size_t used = strlen(out);
    sql_text(db, sql[i], out + used, size - used);
    used = strlen(out);
    if (used + 1 < size) strcat(out, "\n");
  }
}

/* --keep failures shards (other threads and batch sizes) merged: the tally and
 * rows of one --keep failures run bit for bit, its summary and fingerprint;
 * shards of the two modes do not merge */
static void test_merge_keep_failures(void **state) {
  rc_fx *fx = *state;
  const char *s[3];
  const char *names[3] = {"f1.db", "f2.db", "f3.db"}, *shards[3] = {"1/3", "2/3", "3/3"},
             *bs[3] = {"50", "2048", "33"};
  for (int k = 0; k < 3; k++) {
    s[k] = fx_path(fx, names[k]);
    want_exit(RUN(fx, "batch", COLD, "--samples", "300", "--shard", shards[k], "--threads",
                  k == 1 ? "2" : "1", "--batch-size", bs[k], "--keep", "failures", "--out", s[k],
                  "--quiet"),
              0);
  }
  const char *one = fx_path(fx, "fone.db"), *merged = fx_path(fx, "fm.db");
  rc_cmd *r1 = RUN(fx, "batch", COLD, "--samples", "300", "--keep", "failures", "--out", one, "--quiet");
  want_exit(r1, 0);
  rc_cmd *m = RUN(fx, "merge", s[2], s[0], s[1], "--out", merged);
  want_exit(m, 0);
  static char a[1 << 20], b[1 << 20];
  keep_content(one, a, sizeof a);
  keep_content(merged, b, sizeof b);
  assert_true(strlen(a) > 1000);
  want_same(a, b, "tally tables and rows");
  want_same(export_table(fx, one, "samples"), export_table(fx, merged, "samples"), "samples export");
  want_same(export_table(fx, one, "summary"), export_table(fx, merged, "summary"), "summary export");
  want_same(after_header(r1->out), after_header(m->out), "printed summary");
  char fa[64], fb[64];
  sql_text(merged, "SELECT fingerprint || ' ' || keep FROM run", fa, sizeof fa);
  sql_text(one, "SELECT fingerprint || ' ' || keep FROM run", fb, sizeof fb);
  assert_string_equal(fa, fb);
  /* a --keep all shard is another study */
  const char *all2 = fx_path(fx, "a2.db"), *out = fx_path(fx, "mixed.db");
  want_exit(RUN(fx, "batch", COLD, "--samples", "300", "--shard", "2/3", "--out", all2, "--quiet"), 0);
  want_refusal(RUN(fx, "merge", s[0], all2, s[2], "--out", out), out, "keep mode differs", all2);
  /* a merged prefix resumes to the one run; a merge with a hole does not */
  const char *part = fx_path(fx, "fpart.db"), *holes = fx_path(fx, "fholes.db");
  rc_cmd *pm = RUN(fx, "merge", s[0], s[1], "--partial", "--out", part);
  want_exit(pm, 0);
  want_has(pm->err, "--resume of the sweep on this database continues it");
  want_exit(RUN(fx, "batch", COLD, "--out", part, "--resume", "--quiet"), 0);
  keep_content(part, b, sizeof b);
  want_same(a, b, "merged prefix resumed");
  pm = RUN(fx, "merge", s[0], s[2], "--partial", "--out", holes);
  want_exit(pm, 0);
  want_has(pm->err, "run the missing shards, then merge every shard's own database again");
  sql_text(holes, "SELECT group_concat(\"first\" || '-' || \"end\") FROM done", fa, sizeof fa);
  assert_string_equal(fa, "0-100,200-300");
  rc_cmd *h = RUN(fx, "batch", COLD, "--out", holes, "--resume", "--quiet");
  want_exit(h, 2);
  want_has(h->err, "not one prefix");
}

/* options, and the parameter file the summary is rebuilt from: two shards of a
 * 20-sample sweep run with one plain and one spread override (both recorded in
 * the run row and applied again to the file) */
static void test_merge_options_and_params(void **state) {
  rc_fx *fx = *state;
  const char *a = fx_path(fx, "a.db"), *b = fx_path(fx, "b.db");
  const char *shard[2] = {"1/2", "2/2"}, *db[2] = {a, b};
  for (int k = 0; k < 2; k++)
    want_exit(RUN(fx, "batch", SWEEP, "--samples", "20", "--shard", shard[k], "--set",
                  "controller.presync.Kp=45", "--set", "spread.clutch_drag.mu_cd=±10%", "--out",
                  db[k], "--quiet"),
              0);
  /* --params naming the sweep's own file: merged, its summary over all 20 */
  const char *m = fx_path(fx, "m.db");
  rc_cmd *c = RUN(fx, "merge", a, b, "--out", m, "--params", SWEEP);
  want_exit(c, 0);
  want_has(c->out, "railcal merge: 2 databases of");
  want_has(c->out, "20 of 20 samples");
  char tmp[64];
  sql_text(m, "SELECT count(*) FROM samples", tmp, sizeof tmp);
  assert_string_equal(tmp, "20");
  /* another file: refused, it does not give the shards' parameters */
  const char *out = fx_path(fx, "out.db");
  c = RUN(fx, "merge", a, b, "--out", out, "--params", fx->thesis);
  want_refusal(c, out, "no longer gives the effective parameters and spreads", fx->thesis);
  /* a file that is not there */
  const char *gone = fx_path(fx, "gone.yaml");
  c = RUN(fx, "merge", a, b, "--out", out, "--params", gone);
  want_refusal(c, out, "the sweep's parameter file is needed for the summary", "gone.yaml");
  /* the recorded file gone (shards copied home without the YAML tree): the summary
   * is the stored study's, the same as with the file */
  const char *mv = fx_path(fx, "mv.db"), *mf = fx_path(fx, "mf.db");
  sql_text(a, "UPDATE run SET param_file = '/nonexistent/sweep.yaml'", tmp, sizeof tmp);
  sql_text(b, "UPDATE run SET param_file = '/nonexistent/sweep.yaml'", tmp, sizeof tmp);
  c = RUN(fx, "merge", a, b, "--out", mv);
  want_exit(c, 0);
  want_has(c->err, "railcal merge: /nonexistent/sweep.yaml cannot be loaded (moved, or not "
                   "copied with the shards): the summary is rebuilt from the effective "
                   "parameters and spreads the shards store");
  want_has(c->out, "20 of 20 samples");
  c = RUN(fx, "merge", a, b, "--out", mf, "--params", SWEEP);
  want_exit(c, 0);
  assert_null(strstr(c->err, "is rebuilt from the effective"));
  static char s1[1 << 17], s2[1 << 17];
  sql_text(mv, "SELECT group_concat(section || name || stat || quote(value) || "
               "coalesce(text, ''), '|') FROM summary",
           s1, sizeof s1);
  sql_text(mf, "SELECT group_concat(section || name || stat || quote(value) || "
               "coalesce(text, ''), '|') FROM summary",
           s2, sizeof s2);
  assert_true(strlen(s1) > 100);
  assert_string_equal(s1, s2);
  /* a run row without its parameter file: the same */
  sql_text(a, "UPDATE run SET param_file = NULL", tmp, sizeof tmp);
  sql_text(b, "UPDATE run SET param_file = NULL", tmp, sizeof tmp);
  c = RUN(fx, "merge", a, b, "--out", fx_path(fx, "np.db"));
  want_exit(c, 0);
  want_has(c->err, "railcal merge: the shards record no parameter file: the summary is rebuilt");
  /* options */
  c = RUN(fx, "merge", "--help");
  want_exit(c, 0);
  want_has(c->out, "usage: railcal merge SHARD.db... --out MERGED.db");
  c = RUN(fx, "merge", a, "--out");
  want_exit(c, 2);
  want_has(c->err, "railcal merge: --out needs a file name; see `" RC_RAILCAL_EXE " merge --help`");
  c = RUN(fx, "merge", a, "--out", out, "--params");
  want_exit(c, 2);
  want_has(c->err, "--params needs a parameter file");
  c = RUN(fx, "merge", a, "--bogus", "--out", out);
  want_exit(c, 2);
  want_has(c->err, "unknown option '--bogus'");
  assert_false(exists(out));
}

/* a study with a failure set (--failures) and stratified studies (proportional
 * and Neyman) merged from their shards equal their one-process sweeps byte for
 * byte: the samples with their margins, the summary table, the printed summary
 * (stratified estimate, interval, reproduce commands with --failures) and the
 * JSON; shards of other failure sets or strata are refused */
#define COLD_STUDY RC_SOURCE_DIR "/params/scenarios/downshift_3_2_blockout_cold.yaml"

/* batch COLD --samples 240 [extra...] into db; the printed summary (or JSON) */
static rc_cmd *cold(rc_fx *fx, const char *db, const char *shard, const char *a, const char *b,
                    const char *c, const char *d, const char *json) {
  rc_cmd *r = RUN(fx, "batch", COLD_STUDY, "--samples", "240", "--shard", shard, "--out", db, "--threads",
                  shard[0] == '2' ? "2" : "1", a, b, c, d, json);
  want_exit_at(r, 0, __FILE__, __LINE__);
  return r;
}

/* shards "1/K" .. "K/K" of one study merged (last first) equal the one-process run */
static void want_merge_equal(rc_fx *fx, const char *tag, int K, const char *a, const char *b,
                             const char *c, const char *d) {
  char name[64], shard[24];
  const char *part[3], *merged[2];
  for (int k = 0; k < K; k++) {
    snprintf(name, sizeof name, "%s_s%d.db", tag, k + 1);
    snprintf(shard, sizeof shard, "%d/%d", k + 1, K);
    part[k] = fx_path(fx, name);
    cold(fx, part[k], shard, a, b, c, d, "--quiet");
  }
  snprintf(name, sizeof name, "%s_one.db", tag);
  const char *one = fx_path(fx, name);
  rc_cmd *r1 = cold(fx, one, "1/1", a, b, c, d, "--quiet");
  snprintf(name, sizeof name, "%s_one_j.db", tag);
  rc_cmd *j1 = cold(fx, fx_path(fx, name), "1/1", a, b, c, d, "--json");
  for (int m = 0; m < 2; m++) {
    snprintf(name, sizeof name, "%s_m%d.db", tag, m);
    merged[m] = fx_path(fx, name);
  }
  rc_cmd *mt = K == 3 ? RUN(fx, "merge", part[2], part[0], part[1], "--out", merged[0])
                      : RUN(fx, "merge", part[1], part[0], "--out", merged[0]);
  want_exit(mt, 0);
  want_empty(mt->err);
  rc_cmd *mj = K == 3 ? RUN(fx, "merge", part[2], part[0], part[1], "--out", merged[1], "--json")
                      : RUN(fx, "merge", part[1], part[0], "--out", merged[1], "--json");
  want_exit(mj, 0);
  want_same(export_table(fx, one, "samples"), export_table(fx, merged[0], "samples"), "samples");
  want_same(export_table(fx, one, "summary"), export_table(fx, merged[0], "summary"), "summary");
  want_same(after_header(r1->out), after_header(mt->out), "printed summary");
  want_same(j1->out, mj->out, "--json");
}

static void test_merge_failures_and_strata(void **state) {
  rc_fx *fx = *state;
  /* the failure set: the margins of BLOCKOUT alone, reproduce commands with it */
  want_merge_equal(fx, "f", 3, "--failures", "BLOCKOUT", "--keep", "all");
  want_has(RUN(fx, "export", fx_path(fx, "f_m0.db"), "--csv", "--table", "run")->out,
           "failures: BLOCKOUT");
  rc_cmd *sf = RUN(fx, "batch", COLD_STUDY, "--samples", "240", "--out", fx_path(fx, "f_m0.db"),
                   "--resume", "--failures", "BLOCKOUT", "--quiet");
  want_exit(sf, 0);
  want_has(sf->out, "--failures BLOCKOUT");
  /* stratified on z, proportional: the estimate and its interval */
  want_merge_equal(fx, "s", 3, "--plan", "stratified", "--strata", "6");
  rc_cmd *ss = RUN(fx, "batch", COLD_STUDY, "--samples", "240", "--plan", "stratified", "--strata", "6",
                   "--out", fx_path(fx, "s_m0.db"), "--resume", "--quiet");
  want_exit(ss, 0);
  want_has(ss->out, "stratified on z (6 strata of equal probability, 240 simulated samples)");
  /* Neyman: the allocation from a pilot is part of the study */
  const char *pilot = fx_path(fx, "pilot.db");
  want_exit(RUN(fx, "batch", COLD_STUDY, "--samples", "80", "--seed", "2", "--out", pilot, "--quiet"), 0);
  want_merge_equal(fx, "n", 2, "--plan", "stratified", "--neyman", pilot);
  /* other failure sets, other strata: refused, nothing written */
  const char *out = fx_path(fx, "mix.db");
  const char *d2 = fx_path(fx, "d2.db"), *k2 = fx_path(fx, "k2.db");
  cold(fx, d2, "2/3", "--keep", "all", "--seed", "1", "--quiet");
  rc_cmd *c = RUN(fx, "merge", fx_path(fx, "f_s1.db"), d2, fx_path(fx, "f_s3.db"), "--out", out);
  want_refusal(c, out, "the failure set (--failures) differs", d2);
  want_has(c->err, "BLOCKOUT, ");
  want_has(c->err, "the default");
  cold(fx, k2, "2/3", "--plan", "stratified", "--strata", "4", "--quiet");
  c = RUN(fx, "merge", fx_path(fx, "s_s1.db"), k2, fx_path(fx, "s_s3.db"), "--out", out);
  want_refusal(c, out, "the strata (--strata, --neyman) differ", k2);
  want_has(c->err, ": 6, ");
  want_has(c->err, ": 4)");
  c = RUN(fx, "merge", fx_path(fx, "n_s1.db"), fx_path(fx, "s_s2.db"), "--out", out);
  want_refusal(c, out, "the strata (--strata, --neyman) differ", "neyman");
}

/* the recorded parameter file edited after the run (no --params): the summary
 * is rebuilt from the study the shards store, one line says so, and it equals
 * the summary merged with the file as it was; a file given with --params must
 * still give the study */
static void test_merge_edited_params(void **state) {
  rc_fx *fx = *state;
  char body[PATH_MAX + 16];
  snprintf(body, sizeof body, "base: %s\n", SWEEP);
  const char *file = fx_write(fx, "study.yaml", body);
  const char *a = fx_path(fx, "a.db"), *b = fx_path(fx, "b.db");
  const char *shard[2] = {"1/2", "2/2"}, *db[2] = {a, b};
  for (int k = 0; k < 2; k++)
    want_exit(RUN(fx, "batch", file, "--samples", "40", "--shard", shard[k], "--set",
                  "controller.presync.Kp=45", "--out", db[k], "--quiet"),
              0);
  const char *orig = fx_path(fx, "orig.db"), *edited = fx_path(fx, "edited.db");
  rc_cmd *c0 = RUN(fx, "merge", a, b, "--out", orig);
  want_exit(c0, 0);
  want_empty(c0->err);
  /* another viscosity: the file no longer gives the shards' parameters */
  snprintf(body, sizeof body, "base: %s\nclutch_drag:\n  mu_cd: 0.04\n", SWEEP);
  fx_write(fx, "study.yaml", body);
  rc_cmd *c = RUN(fx, "merge", a, b, "--out", edited);
  want_exit(c, 0);
  char want[PATH_MAX + 256];
  snprintf(want, sizeof want,
           "railcal merge: %s was edited after the run (it no longer gives the shards' "
           "effective parameters and spreads): the summary is rebuilt from those the shards "
           "store\n",
           file);
  assert_string_equal(c->err, want);
  want_same(after_header(c0->out), after_header(c->out), "printed summary, file edited");
  static char s1[1 << 17], s2[1 << 17];
  const char *sql = "SELECT group_concat(section || name || stat || quote(value) || "
                    "coalesce(text, ''), '|') FROM summary";
  sql_text(orig, sql, s1, sizeof s1);
  sql_text(edited, sql, s2, sizeof s2);
  assert_true(strlen(s1) > 100);
  assert_string_equal(s1, s2);
  want_same(export_table(fx, orig, "samples"), export_table(fx, edited, "samples"), "samples");
  /* the edited file named with --params: refused as before */
  const char *out = fx_path(fx, "out.db");
  c = RUN(fx, "merge", a, b, "--out", out, "--params", file);
  want_refusal(c, out, "no longer gives the effective parameters and spreads", file);
}

/* merge stopped by Ctrl-C or kill (RAILCAL_TEST_SIGNAL=SIG@ROWS: once 4096 of
 * the 5000 rows are copied, before the first, or after the last; a drive-cycle
 * study's shards after their rows): exit 130 (143), one line, nothing on stdout,
 * no --out (nor -wal, -shm) left in the directory */
static void test_merge_interrupted(void **state) {
  rc_fx *fx = *state;
  const char *a = fx_path(fx, "a.db"), *b = fx_path(fx, "b.db");
  const char *shard[2] = {"1/2", "2/2"}, *db[2] = {a, b};
  for (int k = 0; k < 2; k++)
    want_exit(RUN(fx, "batch", SWEEP, "--samples", "5000", "--shard", shard[k], "--out", db[k],
                  "--quiet"),
              0);
  char *before = fx_listing(fx->dir);
  assert_non_null(before);
  const char *out = fx_path(fx, "m.db");
  char want[PATH_MAX + 64];
  snprintf(want, sizeof want, "railcal merge: interrupted: nothing written to %s\n", out);
  static const struct {
    int sig, code;
    long rows;
  } at[3] = {{SIGINT, 130, 4096}, {SIGTERM, 143, 0}, {SIGINT, 130, 5000}};
  for (int k = 0; k < 3; k++) {
    rc_cmd *c = fx_run_raise(fx, (const char *const[]){"merge", a, b, "--out", out, NULL},
                             at[k].sig, at[k].rows);
    want_exit(c, at[k].code);
    assert_string_equal(c->out, "");
    assert_string_equal(c->err, want);
    char *left = fx_listing(fx->dir);
    assert_string_equal(left, before);
    free(left);
  }
  /* a drive-cycle study's shards: the same, before its answers are printed */
  static const char trace[] = "t_s,v_kmh\n0,0\n1,50\n2,50\n3,50\n4,40\n5,30\n6,20\n7,10\n";
  fx_write(fx, "stop_trace.csv", trace);
  const char *cyc = fx_write_thesis(fx, "stop_cycle.yaml",
                                    "cycle:\n  speed: stop_trace.csv\n"
                                    "controller: {mode: supervisor}\n"
                                    "spread:\n  scenario.z: uniform(-pitch/2, pitch/2)\n");
  const char *ca = fx_path(fx, "ca.db"), *cb = fx_path(fx, "cb.db");
  want_exit(RUN(fx, "cycle", cyc, "--vehicles", "4", "--seed", "7", "--shard", "1/2", "--out", ca,
                "--quiet"),
            0);
  want_exit(RUN(fx, "cycle", cyc, "--vehicles", "4", "--seed", "7", "--shard", "2/2", "--out", cb,
                "--quiet"),
            0);
  char *cycle_before = fx_listing(fx->dir);
  rc_cmd *cc = fx_run_raise(fx, (const char *const[]){"merge", ca, cb, "--out", out, NULL},
                            SIGTERM, 1);
  want_exit(cc, 143);
  assert_string_equal(cc->out, "");
  assert_string_equal(cc->err, want);
  char *cycle_left = fx_listing(fx->dir);
  assert_string_equal(cycle_left, cycle_before);
  free(cycle_left);
  free(cycle_before);
  /* past the last row the seam changes nothing: merged, 5000 rows */
  rc_cmd *c = fx_run_raise(fx, (const char *const[]){"merge", a, b, "--out", out, NULL}, SIGINT,
                           6000);
  want_exit(c, 0);
  char n[32];
  sql_text(out, "SELECT count(*) FROM samples", n, sizeof n);
  assert_string_equal(n, "5000");
  /* a seam that is no SIG@ROWS: bad input */
  assert_int_equal(setenv("RAILCAL_TEST_SIGNAL", "2", 1), 0);
  c = RUN(fx, "merge", a, b, "--out", fx_path(fx, "x.db"));
  unsetenv("RAILCAL_TEST_SIGNAL");
  want_exit(c, 2);
  want_has(c->err, "railcal merge: RAILCAL_TEST_SIGNAL=2: expected SIG@JOB");
  free(before);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_merge_equals_one_run, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_merge_partial, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_merge_refusals, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_merge_keep_failures, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_merge_options_and_params, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_merge_failures_and_strata, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_merge_edited_params, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_merge_interrupted, fx_setup, fx_teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

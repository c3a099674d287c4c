/* test_store.c - the results database: create, append, resume and its refusals,
 * NaN stored as NULL, the exact bytes of the CSV exports, shard exports that
 * concatenate to the one-process export, a full disk and a killed writer.
 *
 * Every database lives in a fresh directory from mkdtemp; every row is a pure
 * function of its index (no random numbers). */
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <sys/stat.h>
#include <signal.h>
#include <sqlite3.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "results/rc_store.h"
#include "util/rc_test.h"

#define RC_PATH 512

/* the message contains needle */
#define assert_has(msg, needle)                                           \
  do {                                                                    \
    const char *m_ = (msg), *n_ = (needle);                               \
    if (!strstr(m_, n_)) {                                                \
      print_error("message \"%s\"\n  does not contain \"%s\"\n", m_, n_); \
      fail();                                                             \
    }                                                                     \
  } while (0)

/* the metrics in output order, from the one list */
#define RC_T_NAME_(field, unit, text) #field,
static const char *const rc_t_metrics[] = {RC_RESULT_METRICS(RC_T_NAME_)};
#undef RC_T_NAME_
#define RC_T_N_METRICS ((int)(sizeof rc_t_metrics / sizeof rc_t_metrics[0]))

/* metric k of a result */
static double rc_t_metric(const rc_result *r, int k) {
  int i = 0;
#define RC_T_GET_(field, unit, text) \
  if (k == i++) return r->field;
  RC_RESULT_METRICS(RC_T_GET_)
#undef RC_T_GET_
  return NAN;
}

/* set every metric to NaN */
static void rc_t_clear(rc_result *r) {
#define RC_T_NAN_(field, unit, text) r->field = NAN;
  RC_RESULT_METRICS(RC_T_NAN_)
#undef RC_T_NAN_
}

/* set metric `name` */
static void rc_t_set(rc_result *r, const char *name, double v) {
#define RC_T_SET_(field, unit, text) \
  if (strcmp(name, #field) == 0) r->field = v;
  RC_RESULT_METRICS(RC_T_SET_)
#undef RC_T_SET_
}

/* ---- fixture: a temporary directory ---- */

typedef struct rc_tdb {
  char dir[64];
  rc_diag diag;
} rc_tdb;

static int rc_tdb_setup(void **state) {
  rc_tdb *t = calloc(1, sizeof *t);
  if (!t) return -1;
  snprintf(t->dir, sizeof t->dir, "/tmp/rc_store_XXXXXX");
  if (!mkdtemp(t->dir)) {
    free(t);
    return -1;
  }
  *state = t;
  return 0;
}

static int rc_tdb_teardown(void **state) {
  rc_tdb *t = *state;
  DIR *d = opendir(t->dir);
  struct dirent *e;
  char p[RC_PATH + 300];
  while (d && (e = readdir(d))) {
    if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0) continue;
    snprintf(p, sizeof p, "%s/%s", t->dir, e->d_name);
    unlink(p);
  }
  if (d) closedir(d);
  rmdir(t->dir);
  free(t);
  return 0;
}

static const char *rc_tpath(const rc_tdb *t, const char *name, char *buf) {
  snprintf(buf, RC_PATH, "%s/%s", t->dir, name);
  return buf;
}

/* ---- a run and its rows ---- */

static const char rc_t_dump[] =
    "sampling:\n"
    "  plan: lhs\n"
    "synchronizer:\n"
    "  k_spring: 80\n"
    "  mu_solid: 0.089999999999999997\n";

/* a run of N = 10 samples with two inputs; the seed needs all 64 bits */
static rc_run_meta rc_t_meta(void) {
  rc_run_meta m = {
      .version = "0.1.0",
      .build_flags = "Release -O2 -ffp-contract=off",
      .param_file = "params/thesis.yaml",
      .param_text = "base: thesis.yaml\n",
      .params_dump = rc_t_dump,
      .overrides = "scenario.z=1 mm\n",
      .seed = UINT64_MAX - 58,
      .plan = "lhs",
      .n_samples = 10,
      .shard_k = 1,
      .shard_n = 1,
      .first = 0,
      .end = 10,
      .n_inputs = 2,
      .input_key = {"scenario.z", "clutch_drag.mu_cd"},
      .input_dist = {"uniform(-5, 5)", "±20%"},
      .input_unit = {"mm", "-"},
  };
  return m;
}

/* sample i: inputs and metrics from i, every third a block-out without t_engage */
static void rc_t_row(uint64_t i, rc_sample_row *r) {
  memset(r, 0, sizeof *r);
  r->index = i;
  r->input[0] = 0.1 * (double)i - 0.35;
  r->input[1] = 1.0 / (double)(i + 3);
  r->res.outcome = i % 3 == 2 ? RC_OUTCOME_BLOCKOUT : RC_OUTCOME_ENGAGED;
  int k = 0;
#define RC_T_FILL_(field, unit, text) r->res.field = (double)i + (double)(k++) / 7.0;
  RC_RESULT_METRICS(RC_T_FILL_)
#undef RC_T_FILL_
  if (r->res.outcome != RC_OUTCOME_ENGAGED) r->res.t_engage = NAN;
}

/* append samples [from, to) in one batch */
static rc_status rc_t_append(rc_store *s, uint64_t from, uint64_t to, rc_diag *diag) {
  size_t n = (size_t)(to - from);
  rc_sample_row *rows = calloc(n ? n : 1, sizeof *rows);
  assert_non_null(rows);
  for (size_t i = 0; i < n; i++) rc_t_row(from + i, &rows[i]);
  rc_status st = rc_store_append(s, rows, n, diag);
  free(rows);
  return st;
}

static void rc_t_put(rc_store *s, uint64_t from, uint64_t to, rc_diag *diag) {
  rc_status st = rc_t_append(s, from, to, diag);
  if (st != RC_OK) print_error("append [%llu, %llu): %s\n", (unsigned long long)from,
                               (unsigned long long)to, diag->msg);
  assert_int_equal(st, RC_OK);
}

/* a and b are the same double, NaN included */
static bool rc_t_same(double a, double b) {
  return (isnan(a) && isnan(b)) || (a == b && signbit(a) == signbit(b));
}

/* the store holds exactly samples [first, first + n) as rc_t_row makes them */
static void rc_t_check_rows(rc_store *s, int n_inputs, uint64_t first, uint64_t n) {
  rc_diag diag = {{0}};
  double *v = NULL;
  size_t got = 0;
  uint64_t count = 0;
  rc_sample_row row;
  const char *keys[2] = {"scenario.z", "clutch_drag.mu_cd"};

  assert_int_equal(rc_store_count(s, &count, &diag), RC_OK);
  assert_int_equal(count, n);
  assert_int_equal(rc_store_read_column(s, "idx", &v, &got, &diag), RC_OK);
  assert_int_equal(got, n);
  for (uint64_t i = 0; i < n; i++) assert_true(v[i] == (double)(first + i));
  free(v);
  for (int j = 0; j < n_inputs; j++) {
    assert_int_equal(rc_store_read_column(s, keys[j], &v, &got, &diag), RC_OK);
    assert_int_equal(got, n);
    for (uint64_t i = 0; i < n; i++) {
      rc_t_row(first + i, &row);
      assert_true(rc_t_same(v[i], row.input[j]));
    }
    free(v);
  }
  for (int k = 0; k < RC_T_N_METRICS; k++) {
    assert_int_equal(rc_store_read_column(s, rc_t_metrics[k], &v, &got, &diag), RC_OK);
    assert_int_equal(got, n);
    for (uint64_t i = 0; i < n; i++) {
      rc_t_row(first + i, &row);
      if (!rc_t_same(v[i], rc_t_metric(&row.res, k))) {
        print_error("sample %llu, %s: %.17g, expected %.17g\n", (unsigned long long)(first + i),
                    rc_t_metrics[k], v[i], rc_t_metric(&row.res, k));
        fail();
      }
    }
    free(v);
  }
  rc_outcome *o = NULL;
  assert_int_equal(rc_store_read_outcomes(s, &o, &got, &diag), RC_OK);
  assert_int_equal(got, n);
  for (uint64_t i = 0; i < n; i++) {
    rc_t_row(first + i, &row);
    assert_int_equal(o[i], row.res.outcome);
  }
  free(o);
}

/* ---- raw SQLite, to look behind the store ---- */

/* the first column of the first row of sql as malloc'ed text (NULL for none) */
static char *rc_t_sql(const char *path, const char *sql) {
  sqlite3 *db = NULL;
  sqlite3_stmt *q = NULL;
  char *text = NULL;
  assert_int_equal(sqlite3_open_v2(path, &db, SQLITE_OPEN_READWRITE, NULL), SQLITE_OK);
  int rc = sqlite3_prepare_v2(db, sql, -1, &q, NULL);
  if (rc != SQLITE_OK) print_error("%s: %s\n", sql, sqlite3_errmsg(db));
  assert_int_equal(rc, SQLITE_OK);
  rc = sqlite3_step(q);
  assert_true(rc == SQLITE_ROW || rc == SQLITE_DONE);
  if (rc == SQLITE_ROW && sqlite3_column_type(q, 0) != SQLITE_NULL)
    text = strdup((const char *)sqlite3_column_text(q, 0));
  sqlite3_finalize(q);
  sqlite3_close(db);
  return text;
}

static void rc_t_exec(const char *path, const char *sql) {
  sqlite3 *db = NULL;
  assert_int_equal(sqlite3_open_v2(path, &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, NULL),
                   SQLITE_OK);
  assert_int_equal(sqlite3_exec(db, sql, NULL, NULL, NULL), SQLITE_OK);
  sqlite3_close(db);
}

/* the query's text equals expected (NULL: the value is NULL) */
static void rc_t_sql_is(const char *path, const char *sql, const char *expected) {
  char *got = rc_t_sql(path, sql);
  if (!expected) {
    assert_null(got);
  } else {
    assert_non_null(got);
    assert_string_equal(got, expected);
  }
  free(got);
}

/* ISO 8601 UTC, to the second: 2025-01-31T12:34:56Z */
static void rc_t_is_iso(const char *path, const char *sql) {
  char *t = rc_t_sql(path, sql);
  assert_non_null(t);
  assert_int_equal(strlen(t), 20);
  assert_true(t[4] == '-' && t[7] == '-' && t[10] == 'T' && t[13] == ':' && t[16] == ':' &&
              t[19] == 'Z');
  free(t);
}

/* an export into a string (malloc'ed) */
static char *rc_t_export(const char *path, const char *table, bool header, rc_status *st,
                         rc_diag *diag) {
  char *buf = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&buf, &len);
  assert_non_null(f);
  *st = rc_store_export_csv(path, table, header, f, diag);
  assert_int_equal(fclose(f), 0);
  return buf;
}

/* text appended to a fixed buffer */
static void rc_t_cat(char *buf, size_t size, const char *text) {
  size_t n = strlen(buf);
  assert_true(n + strlen(text) < size);
  memcpy(buf + n, text, strlen(text) + 1);
}

/* ---- tests ---- */

/* create, two batches, close; resume finds them and continues */
static void test_create_append_resume(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH];
  rc_tpath(t, "run.db", path);
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  uint64_t done = 99;

  assert_int_equal(rc_store_create(path, &m, &s, &t->diag), RC_OK);
  rc_t_put(s, 0, 3, &t->diag);
  rc_t_put(s, 3, 7, &t->diag);
  rc_t_check_rows(s, 2, 0, 7);
  assert_int_equal(rc_store_set_status(s, "interrupted", &t->diag), RC_OK);
  rc_store_close(s);

  /* the run row: provenance, exact seed, times, status; WAL mode */
  rc_t_sql_is(path, "PRAGMA journal_mode", "wal");
  rc_t_sql_is(path, "SELECT seed FROM run", "18446744073709551557");
  rc_t_sql_is(path, "SELECT status FROM run", "interrupted");
  rc_t_sql_is(path, "SELECT params_dump FROM run", rc_t_dump);
  rc_t_sql_is(path, "SELECT plan || ' ' || n_samples || ' ' || shard_k || '/' || shard_n || "
                    "' [' || \"first\" || ', ' || \"end\" || ')' FROM run",
              "lhs 10 1/1 [0, 10)");
  rc_t_sql_is(path, "SELECT version || '|' || build_flags || '|' || param_file FROM run",
              "0.1.0|Release -O2 -ffp-contract=off|params/thesis.yaml");
  rc_t_is_iso(path, "SELECT start_time FROM run");
  rc_t_is_iso(path, "SELECT end_time FROM run");
  rc_t_sql_is(path, "SELECT group_concat(j || ':' || key || ':' || dist || ':' || unit, ' ') "
                    "FROM inputs",
              "0:scenario.z:uniform(-5, 5):mm 1:clutch_drag.mu_cd:±20%:-");

  /* the samples columns: idx, the keys, outcome, the metrics */
  char want[2048] = "idx INTEGER 1,scenario.z REAL 0,clutch_drag.mu_cd REAL 0,outcome TEXT 0";
  for (int k = 0; k < RC_T_N_METRICS; k++) {
    rc_t_cat(want, sizeof want, ",");
    rc_t_cat(want, sizeof want, rc_t_metrics[k]);
    rc_t_cat(want, sizeof want, " REAL 0");
  }
  rc_t_sql_is(path, "SELECT group_concat(name || ' ' || type || ' ' || pk, ',') FROM "
                    "(SELECT * FROM pragma_table_info('samples') ORDER BY cid)",
              want);

  /* resume: the prefix, status running again, and the rest of the run */
  assert_int_equal(rc_store_resume(path, &m, &s, &done, &t->diag), RC_OK);
  assert_int_equal(done, 7);
  rc_t_sql_is(path, "SELECT status FROM run", "running");
  rc_t_sql_is(path, "SELECT end_time FROM run", NULL);
  rc_t_check_rows(s, 2, 0, 7);
  rc_t_put(s, 7, 10, &t->diag);
  rc_t_check_rows(s, 2, 0, 10);

  /* an export while the run is open sees the committed rows */
  rc_status st;
  char *csv = rc_t_export(path, "samples", true, &st, &t->diag);
  assert_int_equal(st, RC_OK);
  int lines = 0;
  for (const char *c = csv; *c; c++) lines += *c == '\n';
  assert_int_equal(lines, 11);
  free(csv);
  assert_int_equal(rc_store_set_status(s, "done", &t->diag), RC_OK);
  rc_store_close(s);
  rc_t_sql_is(path, "SELECT status FROM run", "done");
  rc_t_is_iso(path, "SELECT end_time FROM run");
}

/* a run status outside the four is refused */
static void test_status_values(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH];
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  assert_int_equal(rc_store_create(rc_tpath(t, "st.db", path), &m, &s, &t->diag), RC_OK);
  rc_t_is_iso(path, "SELECT start_time FROM run");
  rc_t_sql_is(path, "SELECT status FROM run", "running");
  assert_int_equal(rc_store_set_status(s, "finished", &t->diag), RC_ERR_VALUE);
  assert_has(t->diag.msg, "finished");
  assert_int_equal(rc_store_set_status(s, "failed", &t->diag), RC_OK);
  rc_store_close(s);
  rc_t_sql_is(path, "SELECT status FROM run", "failed");
}

/* resume refuses a run that differs, naming what differs, and leaves the file alone */
static void rc_mod_seed(rc_run_meta *m) {
  m->seed = 43;
}
static void rc_mod_dump(rc_run_meta *m) {
  m->params_dump =
      "sampling:\n  plan: lhs\nsynchronizer:\n  k_spring: 81\n  mu_solid: 0.089999999999999997\n";
}
static void rc_mod_dump_longer(rc_run_meta *m) {
  m->params_dump =
      "sampling:\n  plan: lhs\nsynchronizer:\n  k_spring: 80\n  mu_solid: 0.089999999999999997\n"
      "  mu_dyn: 0.07\n";
}
static void rc_mod_plan(rc_run_meta *m) {
  m->plan = "sobol";
}
static void rc_mod_n(rc_run_meta *m) {
  m->n_samples = 20;
}
static void rc_mod_shard(rc_run_meta *m) {
  m->shard_n = 2;
}
static void rc_mod_range(rc_run_meta *m) {
  m->end = 9;
}
static void rc_mod_n_inputs(rc_run_meta *m) {
  m->n_inputs = 1;
}
static void rc_mod_key(rc_run_meta *m) {
  m->input_key[1] = "clutch_drag.T_cd0";
}
static void rc_mod_order(rc_run_meta *m) {
  m->input_key[0] = "clutch_drag.mu_cd";
  m->input_key[1] = "scenario.z";
}
static void rc_mod_dist(rc_run_meta *m) {
  m->input_dist[1] = "±10%";
}

static void test_resume_refusals(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH];
  rc_tpath(t, "ref.db", path);
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  uint64_t done = 0;
  assert_int_equal(rc_store_create(path, &m, &s, &t->diag), RC_OK);
  rc_t_put(s, 0, 3, &t->diag);
  assert_int_equal(rc_store_set_status(s, "interrupted", &t->diag), RC_OK);
  rc_store_close(s);

  static const struct {
    void (*mod)(rc_run_meta *);
    const char *needle[2];
  } cases[] = {
      {rc_mod_seed, {"the seed differs", "(the database has 18446744073709551557, this run 43)"}},
      {rc_mod_dump,
       {"the effective parameters differ",
        "line 4: the database has \"  k_spring: 80\", this run \"  k_spring: 81\""}},
      {rc_mod_dump_longer,
       {"the effective parameters differ",
        "line 6: the database has \"(end of the dump)\", this run \"  mu_dyn: 0.07\""}},
      {rc_mod_plan, {"the plan differs", "(the database has lhs, this run sobol)"}},
      {rc_mod_n, {"the sample count N differs", "(the database has 10, this run 20)"}},
      {rc_mod_shard, {"the shard differs", "(the database has 1/1, this run 1/2)"}},
      {rc_mod_range, {"sample range differs", "(the database has [0, 10), this run [0, 9))"}},
      {rc_mod_n_inputs,
       {"the sampled inputs differ",
        "the database has 2: scenario.z, clutch_drag.mu_cd; this run 1: scenario.z"}},
      {rc_mod_key,
       {"the sampled inputs differ",
        "input 2 is clutch_drag.mu_cd in the database, clutch_drag.T_cd0 in this run"}},
      {rc_mod_order, {"the sampled inputs differ", "input 1 is scenario.z in the database"}},
      {rc_mod_dist,
       {"the distribution of input clutch_drag.mu_cd differs",
        "(the database has \"±20%\", this run \"±10%\")"}},
  };
  for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
    rc_run_meta other = rc_t_meta();
    cases[c].mod(&other);
    t->diag.msg[0] = '\0';
    s = (rc_store *)&t->diag; /* must be reset to NULL */
    assert_int_equal(rc_store_resume(path, &other, &s, &done, &t->diag), RC_ERR_VALUE);
    assert_null(s);
    assert_has(t->diag.msg, "cannot resume ");
    assert_has(t->diag.msg, path);
    assert_has(t->diag.msg, cases[c].needle[0]);
    assert_has(t->diag.msg, cases[c].needle[1]);
  }

  /* nothing was changed by the refusals */
  rc_t_sql_is(path, "SELECT status FROM run", "interrupted");
  assert_int_equal(rc_store_resume(path, &m, &s, &done, &t->diag), RC_OK);
  assert_int_equal(done, 3);
  rc_t_check_rows(s, 2, 0, 3);
  rc_store_close(s);
}

/* committed samples that are not [first, first + count) are refused */
static void test_resume_not_prefix(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH];
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  uint64_t done = 0;

  /* a hole */
  assert_int_equal(rc_store_create(rc_tpath(t, "hole.db", path), &m, &s, &t->diag), RC_OK);
  rc_t_put(s, 0, 5, &t->diag);
  rc_store_close(s);
  rc_t_exec(path, "DELETE FROM samples WHERE idx = 2");
  assert_int_equal(rc_store_resume(path, &m, &s, &done, &t->diag), RC_ERR_VALUE);
  assert_null(s);
  assert_has(t->diag.msg, "database is not a prefix");
  assert_has(t->diag.msg, "[0, 10): it holds 4 samples between 0 and 4");

  /* a shard [4, 7) missing its first sample */
  m.shard_k = 2;
  m.shard_n = 3;
  m.first = 4;
  m.end = 7;
  assert_int_equal(rc_store_create(rc_tpath(t, "shard.db", path), &m, &s, &t->diag), RC_OK);
  rc_t_put(s, 4, 6, &t->diag);
  rc_store_close(s);
  rc_t_exec(path, "DELETE FROM samples WHERE idx = 4");
  assert_int_equal(rc_store_resume(path, &m, &s, &done, &t->diag), RC_ERR_VALUE);
  assert_has(t->diag.msg, "database is not a prefix");
}

/* a -wal (or -shm) left by a killed run whose database was deleted: create
 * refuses it (SQLite would replay the old log into the new database) and leaves
 * the leftover as it was; once it is removed, create works */
static void test_create_leftover_wal(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH], side[RC_PATH + 8];
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  const char *suffix[2] = {"-wal", "-shm"};
  for (int k = 0; k < 2; k++) {
    rc_tpath(t, k == 0 ? "w.db" : "s.db", path);
    snprintf(side, sizeof side, "%s%s", path, suffix[k]);
    FILE *f = fopen(side, "w");
    assert_non_null(f);
    fputs("old log", f);
    fclose(f);
    assert_int_equal(rc_store_create(path, &m, &s, &t->diag), RC_ERR_IO);
    assert_null(s);
    assert_has(t->diag.msg, side);
    assert_has(t->diag.msg, "exists without its database");
    struct stat sb;
    assert_int_equal(stat(path, &sb), -1); /* no database made */
    assert_int_equal(stat(side, &sb), 0);
    assert_int_equal((int)sb.st_size, 7); /* the leftover untouched */
    assert_int_equal(unlink(side), 0);
    assert_int_equal(rc_store_create(path, &m, &s, &t->diag), RC_OK);
    rc_store_close(s);
  }
}

/* create never overwrites: not a database, not a file */
static void test_create_existing(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH], notes[RC_PATH];
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  uint64_t done = 0;

  assert_int_equal(rc_store_create(rc_tpath(t, "a.db", path), &m, &s, &t->diag), RC_OK);
  rc_t_put(s, 0, 2, &t->diag);
  rc_store_close(s);
  assert_int_equal(rc_store_create(path, &m, &s, &t->diag), RC_ERR_IO);
  assert_null(s);
  assert_has(t->diag.msg, path);
  assert_has(t->diag.msg, "already exists");
  assert_has(t->diag.msg, "--resume");
  assert_has(t->diag.msg, "--out");
  assert_int_equal(rc_store_resume(path, &m, &s, &done, &t->diag), RC_OK);
  assert_int_equal(done, 2);
  rc_store_close(s);

  /* some other file stays as it was */
  FILE *f = fopen(rc_tpath(t, "notes.txt", notes), "w");
  assert_non_null(f);
  fputs("keep me\n", f);
  fclose(f);
  assert_int_equal(rc_store_create(notes, &m, &s, &t->diag), RC_ERR_IO);
  assert_has(t->diag.msg, "already exists");
  char buf[32] = "";
  f = fopen(notes, "r");
  assert_non_null(f);
  assert_non_null(fgets(buf, sizeof buf, f));
  fclose(f);
  assert_string_equal(buf, "keep me\n");

  /* a directory that does not exist */
  assert_int_equal(rc_store_create(rc_tpath(t, "no/such.db", path), &m, &s, &t->diag),
                   RC_ERR_IO);
  assert_has(t->diag.msg, "cannot create results database");
}

/* files that are not railcal databases, missing files, unknown tables */
static void test_not_railcal(void **state) {
  rc_tdb *t = *state;
  char text[RC_PATH], other[RC_PATH], missing[RC_PATH];
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  uint64_t done = 0;
  rc_status st;

  FILE *f = fopen(rc_tpath(t, "params.yaml", text), "w");
  assert_non_null(f);
  fputs("synchronizer:\n  mu_solid: 0.09\n# not a database, but long enough to look at\n", f);
  for (int i = 0; i < 20; i++) fputs("# padding padding padding padding padding padding\n", f);
  fclose(f);
  assert_int_equal(rc_store_resume(text, &m, &s, &done, &t->diag), RC_ERR_IO);
  assert_null(s);
  assert_has(t->diag.msg, text);
  assert_has(t->diag.msg, "is not a railcal results database");
  char *csv = rc_t_export(text, "samples", true, &st, &t->diag);
  assert_int_equal(st, RC_ERR_IO);
  assert_has(t->diag.msg, "is not a railcal results database");
  assert_string_equal(csv, "");
  free(csv);

  /* an SQLite file of someone else */
  rc_tpath(t, "other.db", other);
  rc_t_exec(other, "CREATE TABLE samples (idx INTEGER PRIMARY KEY, x REAL)");
  assert_int_equal(rc_store_resume(other, &m, &s, &done, &t->diag), RC_ERR_IO);
  assert_has(t->diag.msg, "is not a railcal results database");
  free(rc_t_export(other, "samples", true, &st, &t->diag));
  assert_int_equal(st, RC_ERR_IO);
  assert_has(t->diag.msg, "is not a railcal results database");

  /* nothing there */
  rc_tpath(t, "missing.db", missing);
  assert_int_equal(rc_store_resume(missing, &m, &s, &done, &t->diag), RC_ERR_IO);
  assert_has(t->diag.msg, missing);
  assert_has(t->diag.msg, "no such file, so nothing was started");
  free(rc_t_export(missing, "samples", true, &st, &t->diag));
  assert_int_equal(st, RC_ERR_IO);
  assert_has(t->diag.msg, "No such file");
  assert_int_equal(access(missing, F_OK), -1);

  /* a table the database does not hold: its tables are named */
  char path[RC_PATH];
  assert_int_equal(rc_store_create(rc_tpath(t, "tables.db", path), &m, &s, &t->diag), RC_OK);
  rc_store_close(s);
  free(rc_t_export(path, "runs", true, &st, &t->diag));
  assert_int_equal(st, RC_ERR_VALUE);
  assert_has(t->diag.msg, "no table \"runs\"");
  assert_has(t->diag.msg, "inputs, run, samples, summary");
  /* a tuning database (no application id, tune_ tables) exports its tables */
  char tune[RC_PATH];
  rc_tpath(t, "tune.db", tune);
  rc_t_exec(tune, "CREATE TABLE tune_gains (key TEXT, tuned REAL); INSERT INTO tune_gains "
                  "VALUES ('controller.presync.Kp', 0.8), ('b,c', NULL)");
  csv = rc_t_export(tune, "tune_gains", true, &st, &t->diag);
  assert_int_equal(st, RC_OK);
  assert_string_equal(csv, "key,tuned\ncontroller.presync.Kp,0.80000000000000004\n\"b,c\",\n");
  free(csv);
}

/* rows that do not continue the prefix are refused and nothing is written */
static void test_append_out_of_order(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH];
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  rc_sample_row rows[2];
  uint64_t n = 0;

  assert_int_equal(rc_store_create(rc_tpath(t, "order.db", path), &m, &s, &t->diag), RC_OK);
  rc_t_put(s, 0, 3, &t->diag);

  /* a gap, a repeat, a batch with a hole, past the end */
  rc_t_row(4, &rows[0]);
  assert_int_equal(rc_store_append(s, rows, 1, &t->diag), RC_ERR_INTERNAL);
  assert_has(t->diag.msg, "is sample 4, expected 3");
  rc_t_row(2, &rows[0]);
  assert_int_equal(rc_store_append(s, rows, 1, &t->diag), RC_ERR_INTERNAL);
  rc_t_row(3, &rows[0]);
  rc_t_row(5, &rows[1]);
  assert_int_equal(rc_store_append(s, rows, 2, &t->diag), RC_ERR_INTERNAL);
  assert_has(t->diag.msg, "row 1 of a batch");
  assert_int_equal(rc_t_append(s, 3, 11, &t->diag), RC_ERR_INTERNAL);
  assert_has(t->diag.msg, "past the end 10");
  rc_t_row(3, &rows[0]);
  rows[0].res.outcome = RC_OUTCOME_COUNT_;
  assert_int_equal(rc_store_append(s, rows, 1, &t->diag), RC_ERR_INTERNAL);
  assert_has(t->diag.msg, "invalid outcome");
  assert_int_equal(rc_store_append(s, rows, 0, &t->diag), RC_OK);
  assert_int_equal(rc_store_count(s, &n, &t->diag), RC_OK);
  assert_int_equal(n, 3);

  /* the right rows still go in */
  rc_t_put(s, 3, 10, &t->diag);
  rc_t_check_rows(s, 2, 0, 10);
  rc_store_close(s);
}

/* NaN is stored as NULL and read back as NaN; column names are checked */
static void test_nan_null(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH];
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  rc_sample_row row;
  double *v = NULL;
  size_t n = 0;

  assert_int_equal(rc_store_create(rc_tpath(t, "nan.db", path), &m, &s, &t->diag), RC_OK);
  rc_t_row(0, &row);
  row.input[1] = NAN;
  row.res.t_engage = NAN;
  row.res.index_margin_min = -NAN;
  row.res.F_peak = INFINITY;
  assert_int_equal(rc_store_append(s, &row, 1, &t->diag), RC_OK);
  rc_t_sql_is(path, "SELECT typeof(t_engage) FROM samples", "null");
  rc_t_sql_is(path, "SELECT typeof(index_margin_min) FROM samples", "null");
  rc_t_sql_is(path, "SELECT typeof(\"clutch_drag.mu_cd\") FROM samples", "null");
  rc_t_sql_is(path, "SELECT typeof(\"scenario.z\") || typeof(t_p1) FROM samples", "realreal");
  rc_t_sql_is(path, "SELECT outcome FROM samples", "ENGAGED");

  assert_int_equal(rc_store_read_column(s, "t_engage", &v, &n, &t->diag), RC_OK);
  assert_int_equal(n, 1);
  assert_true(isnan(v[0]));
  free(v);
  assert_int_equal(rc_store_read_column(s, "clutch_drag.mu_cd", &v, &n, &t->diag), RC_OK);
  assert_true(isnan(v[0]));
  free(v);
  assert_int_equal(rc_store_read_column(s, "F_peak", &v, &n, &t->diag), RC_OK);
  assert_true(isinf(v[0]) && v[0] > 0);
  free(v);
  assert_int_equal(rc_store_read_column(s, "scenario.z", &v, &n, &t->diag), RC_OK);
  assert_true(v[0] == row.input[0]);
  free(v);

  /* names outside idx, the keys and the metrics never reach SQL */
  const char *bad[] = {"nope", "outcome", "T_ENGAGE", "idx\" FROM samples; DROP TABLE samples; --",
                       "t_engage FROM run --", ""};
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    v = &row.input[0]; /* must be reset to NULL */
    assert_int_equal(rc_store_read_column(s, bad[i], &v, &n, &t->diag), RC_ERR_VALUE);
    assert_null(v);
    assert_int_equal(n, 0);
    assert_has(t->diag.msg, "no numeric column");
  }
  uint64_t count = 0;
  assert_int_equal(rc_store_count(s, &count, &t->diag), RC_OK);
  assert_int_equal(count, 1);
  rc_store_close(s);
}

/* the samples export of a small hand-made set, byte for byte */
static void test_export_samples_exact(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH];
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  rc_sample_row rows[3];
  rc_status st;
  m.n_inputs = 1;
  m.n_samples = m.end = 3;

  memset(rows, 0, sizeof rows);
  for (int i = 0; i < 3; i++) {
    rows[i].index = (uint64_t)i;
    rc_t_clear(&rows[i].res);
  }
  rows[0].input[0] = 0.1;
  rows[0].res.outcome = RC_OUTCOME_ENGAGED;
  rc_t_set(&rows[0].res, "t_engage", 0.1);
  rc_t_set(&rows[0].res, "F_peak", 1234.5);
  rows[1].input[0] = -1e-300;
  rows[1].res.outcome = RC_OUTCOME_BLOCKOUT;
  rc_t_set(&rows[1].res, "t_p4", 1.0 / 3.0);
  rc_t_set(&rows[1].res, "t_wait", 1e21);
  rows[2].input[0] = 9007199254740993.0; /* rounds to 2^53 */
  rows[2].res.outcome = RC_OUTCOME_NUMERIC;
  rc_t_set(&rows[2].res, "t_engage", 3.0);
  rc_t_set(&rows[2].res, "v_ring", -2.5e-7);

  assert_int_equal(rc_store_create(rc_tpath(t, "exact.db", path), &m, &s, &t->diag), RC_OK);
  assert_int_equal(rc_store_append(s, rows, 2, &t->diag), RC_OK);
  assert_int_equal(rc_store_append(s, rows + 2, 1, &t->diag), RC_OK);
  rc_store_close(s);

  /* header from the metric list; each row: the listed fields, empty elsewhere */
  static const struct {
    const char *start;
    const char *field[3][2];
  } want_rows[3] = {
      {"0,0.10000000000000001,ENGAGED",
       {{"t_engage", "0.10000000000000001"}, {"F_peak", "1234.5"}, {NULL, NULL}}},
      {"1,-1e-300,BLOCKOUT",
       {{"t_p4", "0.33333333333333331"}, {"t_wait", "1e+21"}, {NULL, NULL}}},
      {"2,9007199254740992,NUMERIC",
       {{"t_engage", "3"}, {"v_ring", "-2.4999999999999999e-07"}, {NULL, NULL}}},
  };
  char want[4096] = "idx,scenario.z,outcome";
  for (int k = 0; k < RC_T_N_METRICS; k++) {
    rc_t_cat(want, sizeof want, ",");
    rc_t_cat(want, sizeof want, rc_t_metrics[k]);
  }
  rc_t_cat(want, sizeof want, "\n");
  size_t header_len = strlen(want);
  for (int i = 0; i < 3; i++) {
    rc_t_cat(want, sizeof want, want_rows[i].start);
    for (int k = 0; k < RC_T_N_METRICS; k++) {
      rc_t_cat(want, sizeof want, ",");
      for (int f = 0; want_rows[i].field[f][0]; f++)
        if (strcmp(want_rows[i].field[f][0], rc_t_metrics[k]) == 0)
          rc_t_cat(want, sizeof want, want_rows[i].field[f][1]);
    }
    rc_t_cat(want, sizeof want, "\n");
  }

  char *csv = rc_t_export(path, "samples", true, &st, &t->diag);
  assert_int_equal(st, RC_OK);
  assert_string_equal(csv, want);
  /* the start of it spelled out, independent of the list */
  assert_true(strncmp(csv, "idx,scenario.z,outcome,t_engage,t_p1,", 37) == 0);
  assert_non_null(strstr(csv, "\n0,0.10000000000000001,ENGAGED,0.10000000000000001,,"));
  free(csv);

  /* without the header; NULL table means samples */
  csv = rc_t_export(path, NULL, false, &st, &t->diag);
  assert_int_equal(st, RC_OK);
  assert_string_equal(csv, want + header_len);
  free(csv);

  /* exporting leaves no WAL files behind */
  char aside[RC_PATH + 8];
  snprintf(aside, sizeof aside, "%s-wal", path);
  assert_int_equal(access(aside, F_OK), -1);
  snprintf(aside, sizeof aside, "%s-shm", path);
  assert_int_equal(access(aside, F_OK), -1);
}

/* the summary export: CSV quoting of commas, quotes and line breaks; replacement */
static void test_export_summary(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH];
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  rc_status st;

  const rc_summary_row old[] = {{"outcome", "ENGAGED", "count", 99, NULL},
                                {"metric", "t_p1", "mean", 1.5, NULL}};
  const rc_summary_row rows[] = {
      {"outcome", "ENGAGED", "count", 7, NULL},
      {"blockout_rate", "all", "lo95", 0.1, NULL},
      {"worst", "1", "command", NAN, "railcal batch a.yaml --set \"x=1,2\" --seed 3"},
      {"input_bin", "[0.5, 1)", "rate", 0.25, "line one\nline two"},
      {"spearman", "clutch_drag.mu_cd", "rho", -0.5, "a\"b"},
      {"metric", "t_engage", "p95", 2.0 / 3.0, "plain"},
  };
  assert_int_equal(rc_store_create(rc_tpath(t, "sum.db", path), &m, &s, &t->diag), RC_OK);
  assert_int_equal(rc_store_put_summary(s, old, 2, &t->diag), RC_OK);
  assert_int_equal(rc_store_put_summary(s, rows, sizeof rows / sizeof rows[0], &t->diag), RC_OK);
  rc_store_close(s);

  const char *want =
      "section,name,stat,value,text\n"
      "outcome,ENGAGED,count,7,\n"
      "blockout_rate,all,lo95,0.10000000000000001,\n"
      "worst,1,command,,\"railcal batch a.yaml --set \"\"x=1,2\"\" --seed 3\"\n"
      "input_bin,\"[0.5, 1)\",rate,0.25,\"line one\nline two\"\n"
      "spearman,clutch_drag.mu_cd,rho,-0.5,\"a\"\"b\"\n"
      "metric,t_engage,p95,0.66666666666666663,plain\n";
  char *csv = rc_t_export(path, "summary", true, &st, &t->diag);
  assert_int_equal(st, RC_OK);
  assert_string_equal(csv, want);
  free(csv);
  csv = rc_t_export(path, "summary", false, &st, &t->diag);
  assert_int_equal(st, RC_OK);
  assert_string_equal(csv, strchr(want, '\n') + 1);
  free(csv);
}

/* shards [0,4), [4,7), [7,10): concatenated exports equal the one-process export */
static void test_shards_concatenate(void **state) {
  rc_tdb *t = *state;
  static const uint64_t range[3][2] = {{0, 4}, {4, 7}, {7, 10}};
  char path[RC_PATH], name[32];
  rc_store *s = NULL;
  rc_status st;
  char joined[16384] = "";

  rc_run_meta m = rc_t_meta();
  assert_int_equal(rc_store_create(rc_tpath(t, "all.db", path), &m, &s, &t->diag), RC_OK);
  rc_t_put(s, 0, 6, &t->diag);
  rc_t_put(s, 6, 10, &t->diag);
  rc_store_close(s);
  char *whole = rc_t_export(path, "samples", true, &st, &t->diag);
  assert_int_equal(st, RC_OK);

  for (int k = 0; k < 3; k++) {
    m = rc_t_meta();
    m.shard_k = k + 1;
    m.shard_n = 3;
    m.first = range[k][0];
    m.end = range[k][1];
    snprintf(name, sizeof name, "shard%d.db", k + 1);
    assert_int_equal(rc_store_create(rc_tpath(t, name, path), &m, &s, &t->diag), RC_OK);
    /* one row at a time in the middle shard, one batch elsewhere */
    if (k == 1) {
      for (uint64_t i = range[k][0]; i < range[k][1]; i++) rc_t_put(s, i, i + 1, &t->diag);
    } else {
      rc_t_put(s, range[k][0], range[k][1], &t->diag);
    }
    rc_store_close(s);
    char *part = rc_t_export(path, "samples", k == 0, &st, &t->diag);
    assert_int_equal(st, RC_OK);
    if (k > 0) assert_true(strncmp(part, "idx,", 4) != 0);
    rc_t_cat(joined, sizeof joined, part);
    free(part);
  }
  assert_string_equal(joined, whole);
  free(whole);
}

/* a full disk: the batch is rolled back, the file intact and resumable */
static void test_disk_full(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH], want[RC_PATH + 64];
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  uint64_t n = 0, done = 0;
  m.n_samples = m.end = 5000;

  assert_int_equal(rc_store_create(rc_tpath(t, "full.db", path), &m, &s, &t->diag), RC_OK);
  rc_t_put(s, 0, 4, &t->diag);
  /* no page more than the file has now */
  assert_int_equal(rc_store_set_max_pages(s, 1), RC_OK);
  assert_int_equal(rc_t_append(s, 4, 2004, &t->diag), RC_ERR_WRITE);
  snprintf(want, sizeof want, "disk full while writing results to %s: ", path);
  assert_has(t->diag.msg, want);
  assert_int_equal(rc_store_count(s, &n, &t->diag), RC_OK);
  assert_int_equal(n, 4);
  /* still full: a second try fails the same way and changes nothing */
  assert_int_equal(rc_t_append(s, 4, 2004, &t->diag), RC_ERR_WRITE);
  assert_has(t->diag.msg, "disk full");
  rc_t_check_rows(s, 2, 0, 4);
  assert_int_equal(rc_store_set_status(s, "failed", &t->diag), RC_OK);
  rc_store_close(s);

  /* the file: intact, the committed rows only, resumable */
  rc_t_sql_is(path, "PRAGMA integrity_check", "ok");
  rc_t_sql_is(path, "SELECT count(*) || ' ' || max(idx) FROM samples", "4 3");
  assert_int_equal(rc_store_resume(path, &m, &s, &done, &t->diag), RC_OK);
  assert_int_equal(done, 4);
  rc_t_check_rows(s, 2, 0, 4);
  rc_t_put(s, 4, 2004, &t->diag);
  rc_t_check_rows(s, 2, 0, 2004);
  rc_store_close(s);
  rc_t_sql_is(path, "PRAGMA integrity_check", "ok");
}

/* the child: resume and append batches of RC_T_KILL_BATCH forever, telling the
 * parent once the first one is committed */
#define RC_T_KILL_BATCH 50

static void rc_t_writer_child(const char *path, const rc_run_meta *m, int ready_fd) {
  rc_diag diag = {{0}};
  rc_store *s = NULL;
  uint64_t done = 0;
  rc_sample_row *rows = calloc(RC_T_KILL_BATCH, sizeof *rows);
  struct timespec pause = {0, 1000000}, t0, now;
  if (!rows || rc_store_resume(path, m, &s, &done, &diag) != RC_OK) _exit(2);
  clock_gettime(CLOCK_MONOTONIC, &t0);
  for (uint64_t next = done;; next += RC_T_KILL_BATCH) {
    for (int i = 0; i < RC_T_KILL_BATCH; i++) rc_t_row(next + (uint64_t)i, &rows[i]);
    if (rc_store_append(s, rows, RC_T_KILL_BATCH, &diag) != RC_OK) _exit(2);
    if (next == done && write(ready_fd, "x", 1) != 1) _exit(2);
    nanosleep(&pause, NULL);
    /* never outlive a parent that forgot us */
    clock_gettime(CLOCK_MONOTONIC, &now);
    if (now.tv_sec - t0.tv_sec > 30) _exit(3);
  }
}

/* a writer killed with SIGKILL between (or inside) transactions leaves a prefix */
static void test_killed_writer(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH];
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  uint64_t done = 0;
  int fds[2];
  char c;
  m.n_samples = m.end = 1000000000;

  assert_int_equal(rc_store_create(rc_tpath(t, "kill.db", path), &m, &s, &t->diag), RC_OK);
  rc_store_close(s);
  assert_int_equal(pipe(fds), 0);
  fflush(NULL);
  pid_t pid = fork();
  assert_true(pid >= 0);
  if (pid == 0) {
    close(fds[0]);
    rc_t_writer_child(path, &m, fds[1]);
    _exit(4);
  }
  close(fds[1]);
  /* the first batch is in; let it run ~200 ms more, then kill it */
  ssize_t got = read(fds[0], &c, 1);
  close(fds[0]);
  struct timespec wait = {0, 200000000};
  nanosleep(&wait, NULL);
  assert_int_equal(kill(pid, SIGKILL), 0);
  int status = 0;
  assert_int_equal(waitpid(pid, &status, 0), pid);
  assert_int_equal(got, 1);
  assert_true(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);

  /* intact, still marked running, and a prefix of whole batches */
  rc_t_sql_is(path, "PRAGMA integrity_check", "ok");
  rc_t_sql_is(path, "SELECT status FROM run", "running");
  assert_int_equal(rc_store_resume(path, &m, &s, &done, &t->diag), RC_OK);
  assert_true(done >= RC_T_KILL_BATCH);
  assert_int_equal(done % RC_T_KILL_BATCH, 0);
  rc_t_check_rows(s, 2, 0, done);
  rc_t_put(s, done, done + 10, &t->diag);
  rc_store_close(s);
  rc_t_sql_is(path, "PRAGMA integrity_check", "ok");
}

/* a process killed at any moment of rc_store_create leaves no file at the path
 * or a complete one that resumes with no samples */
static void test_killed_start(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH];
  rc_run_meta m = rc_t_meta();
  int seen_none = 0, seen_db = 0;
  rc_tpath(t, "start.db", path);
  for (int k = 0; k < 40; k++) {
    fflush(NULL);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
      rc_diag d = {{0}};
      rc_store *c = NULL;
      if (rc_store_create(path, &m, &c, &d) != RC_OK) _exit(2);
      pause();
      _exit(0);
    }
    /* 0 .. 100 ms into the start */
    struct timespec wait = {0, (long)k * 2500000L};
    nanosleep(&wait, NULL);
    assert_int_equal(kill(pid, SIGKILL), 0);
    int status = 0;
    assert_int_equal(waitpid(pid, &status, 0), pid);
    struct stat sb;
    if (stat(path, &sb) != 0) {
      assert_int_equal(errno, ENOENT);
      seen_none++;
    } else {
      rc_store *s = NULL;
      uint64_t done = 99;
      if (rc_store_resume(path, &m, &s, &done, &t->diag) != RC_OK) fail_msg("%s", t->diag.msg);
      assert_int_equal(done, 0);
      rc_store_close(s);
      seen_db++;
    }
    unlink(path);
  }
  print_message("killed starts: %d left nothing, %d a resumable database\n", seen_none, seen_db);
  assert_int_equal(seen_none + seen_db, 40);
}

/* a second writer is refused at once, naming the pid that holds the database;
 * the lock goes with the process */
static void test_concurrent_resume(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH];
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  uint64_t done = 0;
  int up[2], down[2];
  char c = 0;
  assert_int_equal(rc_store_create(rc_tpath(t, "busy.db", path), &m, &s, &t->diag), RC_OK);
  rc_t_put(s, 0, 3, &t->diag);
  rc_store_close(s);
  assert_int_equal(pipe(up), 0);
  assert_int_equal(pipe(down), 0);
  fflush(NULL);
  pid_t pid = fork();
  assert_true(pid >= 0);
  if (pid == 0) {
    rc_diag d = {{0}};
    rc_store *w = NULL;
    uint64_t n = 0;
    if (rc_store_resume(path, &m, &w, &n, &d) != RC_OK) _exit(2);
    if (write(up[1], "x", 1) != 1) _exit(2);
    if (read(down[0], &c, 1) < 0) _exit(2);
    rc_store_close(w);
    _exit(0);
  }
  assert_int_equal(read(up[0], &c, 1), 1);
  assert_int_equal(rc_store_resume(path, &m, &s, &done, &t->diag), RC_ERR_IO);
  assert_null(s);
  char want[64];
  snprintf(want, sizeof want, "pid %ld", (long)pid);
  assert_has(t->diag.msg, want);
  assert_has(t->diag.msg, "being written by another railcal process");
  /* a reader still reads */
  assert_int_equal(rc_store_open_read(path, false, &s, &t->diag), RC_OK);
  rc_store_close(s);
  assert_int_equal(write(down[1], "x", 1), 1);
  int status = 0;
  assert_int_equal(waitpid(pid, &status, 0), pid);
  assert_true(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  assert_int_equal(rc_store_resume(path, &m, &s, &done, &t->diag), RC_OK);
  assert_int_equal(done, 3);
  rc_store_close(s);
  close(up[0]);
  close(up[1]);
  close(down[0]);
  close(down[1]);
}

/* damage is refused when the database is opened to resume */
static void test_damaged(void **state) {
  rc_tdb *t = *state;
  char a[RC_PATH], b[RC_PATH];
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  uint64_t done = 0;
  assert_int_equal(rc_store_create(rc_tpath(t, "oc.db", a), &m, &s, &t->diag), RC_OK);
  rc_t_put(s, 0, 4, &t->diag);
  rc_store_close(s);
  rc_t_exec(a, "UPDATE samples SET outcome = 'SPLINTERED' WHERE idx = 2");
  assert_int_equal(rc_store_resume(a, &m, &s, &done, &t->diag), RC_ERR_IO);
  assert_has(t->diag.msg, "damaged");
  assert_has(t->diag.msg, "sample 2");
  assert_has(t->diag.msg, "\"SPLINTERED\"");

  assert_int_equal(rc_store_create(rc_tpath(t, "sum.db", b), &m, &s, &t->diag), RC_OK);
  rc_t_put(s, 0, 4, &t->diag);
  rc_store_close(s);
  rc_t_exec(b, "DROP TABLE summary");
  assert_int_equal(rc_store_resume(b, &m, &s, &done, &t->diag), RC_ERR_IO);
  assert_has(t->diag.msg, "damaged");
  assert_has(t->diag.msg, "summary table is missing");
}

/* a directory or a device as the database: say what is wrong */
static void test_out_not_a_file(void **state) {
  rc_tdb *t = *state;
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  uint64_t done = 0;
  assert_int_equal(rc_store_create(t->dir, &m, &s, &t->diag), RC_ERR_IO);
  assert_has(t->diag.msg, "is a directory");
  assert_false(strstr(t->diag.msg, "--resume"));
  if (access("/dev/full", F_OK) == 0) {
    assert_int_equal(rc_store_create("/dev/full", &m, &s, &t->diag), RC_ERR_IO);
    assert_has(t->diag.msg, "not a regular file");
    assert_false(strstr(t->diag.msg, "--resume"));
    assert_int_equal(rc_store_resume("/dev/full", &m, &s, &done, &t->diag), RC_ERR_IO);
    assert_has(t->diag.msg, "not a regular file");
  }
}

/* ---- --keep failures ---- */

/* the concatenated rows of a table, for comparing two databases */
static char *rc_t_table(const char *path, const char *table) {
  char sql[256];
  if (strcmp(table, "tally_metric") == 0)
    snprintf(sql, sizeof sql, "SELECT group_concat(metric || ',' || n || ',' || quote(min) || ',' || "
                              "quote(max) || ',' || hex(sum) || ',' || hex(sum2), ';') FROM tally_metric");
  else if (strcmp(table, "tally_hist") == 0)
    snprintf(sql, sizeof sql, "SELECT group_concat(metric || ',' || bin || ',' || n, ';') FROM tally_hist");
  else if (strcmp(table, "tally_bin") == 0)
    snprintf(sql, sizeof sql, "SELECT group_concat(input || ',' || bin || ',' || outcome || ',' || n, "
                              "';') FROM tally_bin");
  else if (strcmp(table, "tally_outcome") == 0)
    snprintf(sql, sizeof sql, "SELECT group_concat(outcome || ',' || n, ';') FROM tally_outcome");
  else if (strcmp(table, "done") == 0)
    snprintf(sql, sizeof sql, "SELECT group_concat(\"first\" || ',' || \"end\", ';') FROM done");
  else
    snprintf(sql, sizeof sql, "SELECT group_concat(idx || ',' || outcome, ';') FROM samples");
  return rc_t_sql(path, sql);
}

static rc_run_meta rc_t_meta_failures(void) {
  rc_run_meta m = rc_t_meta();
  m.keep = RC_KEEP_FAILURES;
  m.bin_lo[0] = -5.0;
  m.bin_hi[0] = 5.0;
  m.bin_lo[1] = 0.0;
  m.bin_hi[1] = 0.5;
  return m;
}

/* only the samples that did not succeed are rows; the tally counts all; resume
 * continues from the done range; batches do not change a bit of the tables */
static void test_keep_failures(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH], one[RC_PATH];
  rc_tpath(t, "fail.db", path);
  rc_tpath(t, "one.db", one);
  rc_run_meta m = rc_t_meta_failures();
  rc_store *s = NULL;
  uint64_t done = 99, count = 0;

  assert_int_equal(rc_store_create(path, &m, &s, &t->diag), RC_OK);
  assert_int_equal(rc_store_keep(s), RC_KEEP_FAILURES);
  rc_t_put(s, 0, 4, &t->diag);
  rc_t_put(s, 4, 7, &t->diag);
  assert_int_equal(rc_store_count(s, &count, &t->diag), RC_OK);
  assert_int_equal(count, 7);
  rc_store_close(s);
  rc_t_sql_is(path, "SELECT keep FROM run", "failures");
  rc_t_sql_is(path, "SELECT group_concat(idx) FROM samples", "2,5");
  rc_t_sql_is(path, "SELECT \"first\" || ',' || \"end\" FROM done", "0,7");
  rc_t_sql_is(path, "SELECT group_concat(outcome || '=' || n) FROM tally_outcome", "BLOCKOUT=2,ENGAGED=5");
  /* t_engage: the engaged samples 0 1 3 4 6, sum 14; t_p1 = i + 1/7 over all 7 */
  rc_t_sql_is(path, "SELECT n || ' ' || min || ' ' || max FROM tally_metric WHERE metric = 't_engage'",
              "5 0.0 6.0");
  rc_t_sql_is(path, "SELECT sum(n) FROM tally_hist WHERE metric = 't_p1'", "7");
  /* input 0 = 0.1 i - 0.35 over [-5, 5]: all in bins 4 and 5 */
  rc_t_sql_is(path, "SELECT group_concat(bin || outcome || n) FROM tally_bin WHERE input = 'scenario.z'",
              "4BLOCKOUT1,4ENGAGED3,5BLOCKOUT1,5ENGAGED2");
  char fp[RC_FINGERPRINT_SIZE], fp_all[RC_FINGERPRINT_SIZE];
  rc_run_fingerprint(&m, fp);
  rc_run_meta all = rc_t_meta();
  rc_run_fingerprint(&all, fp_all);
  assert_string_not_equal(fp, fp_all);
  rc_t_sql_is(path, "SELECT fingerprint FROM run", fp);

  /* the mode is part of the run: --keep all cannot continue it */
  assert_int_equal(rc_store_resume(path, &all, &s, &done, &t->diag), RC_ERR_VALUE);
  assert_has(t->diag.msg, "keep mode differs");
  assert_null(s);

  /* resume: the done range, not the stored rows, says where to go on */
  assert_int_equal(rc_store_resume(path, &m, &s, &done, &t->diag), RC_OK);
  assert_int_equal(done, 7);
  const rc_tally *ty = NULL;
  assert_int_equal(rc_store_tally(s, &ty, &t->diag), RC_OK);
  assert_int_equal(ty->outcome[RC_OUTCOME_ENGAGED], 5);
  rc_t_put(s, 7, 10, &t->diag);
  assert_int_equal(rc_store_tally(s, &ty, &t->diag), RC_OK);
  assert_int_equal(ty->outcome[RC_OUTCOME_BLOCKOUT], 3);
  assert_int_equal(ty->metric[0].n, 7);
  rc_store_close(s);

  /* the same samples in one batch: the same tables, bit for bit */
  assert_int_equal(rc_store_create(one, &m, &s, &t->diag), RC_OK);
  rc_t_put(s, 0, 10, &t->diag);
  rc_store_close(s);
  const char *tables[] = {"samples", "done", "tally_outcome", "tally_metric", "tally_hist", "tally_bin"};
  for (size_t i = 0; i < sizeof tables / sizeof tables[0]; i++) {
    char *a = rc_t_table(path, tables[i]), *b = rc_t_table(one, tables[i]);
    assert_non_null(a);
    assert_non_null(b);
    assert_string_equal(a, b);
    free(a);
    free(b);
  }

  /* a reader: the count of every sample, the rows of the failures */
  assert_int_equal(rc_store_open_read(path, false, &s, &t->diag), RC_OK);
  assert_int_equal(rc_store_keep(s), RC_KEEP_FAILURES);
  assert_int_equal(rc_store_count(s, &count, &t->diag), RC_OK);
  assert_int_equal(count, 10);
  double *v = NULL;
  size_t got = 0;
  assert_int_equal(rc_store_read_column(s, "idx", &v, &got, &t->diag), RC_OK);
  assert_int_equal(got, 3);
  assert_true(v[0] == 2 && v[1] == 5 && v[2] == 8);
  free(v);
  assert_int_equal(rc_store_tally(s, &ty, &t->diag), RC_OK);
  assert_int_equal(ty->outcome[RC_OUTCOME_ENGAGED], 7);
  /* exact sum of t_p1 = sum (i + 1/7) over 10 samples */
  double want = 0.0;
  for (int i = 0; i < 10; i++) want += (double)i + 1.0 / 7.0;
  assert_true(fabs(rc_xsum_value(&ty->metric[1].sum) - want) < 1e-13);
  rc_store_close(s);

  /* --keep all has no tally */
  rc_tpath(t, "all.db", one);
  assert_int_equal(rc_store_create(one, &all, &s, &t->diag), RC_OK);
  assert_int_equal(rc_store_tally(s, &ty, &t->diag), RC_ERR_VALUE);
  assert_int_equal(rc_store_keep(s), RC_KEEP_ALL);
  rc_store_close(s);
  rc_t_sql_is(one, "SELECT keep FROM run", "all");
  assert_int_equal(rc_keep_lookup("failures"), RC_KEEP_FAILURES);
  assert_int_equal(rc_keep_lookup("some"), -1);
  assert_true(rc_keep_stored(RC_OUTCOME_SYNC_FAIL) && rc_keep_stored(RC_OUTCOME_INVALID));
  assert_false(rc_keep_stored(RC_OUTCOME_ENGAGED) || rc_keep_stored(RC_OUTCOME_NEUTRAL));
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_create_append_resume, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_status_values, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_resume_refusals, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_resume_not_prefix, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_create_existing, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_create_leftover_wal, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_not_railcal, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_append_out_of_order, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_nan_null, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_export_samples_exact, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_export_summary, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_shards_concatenate, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_disk_full, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_killed_writer, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_killed_start, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_concurrent_resume, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_damaged, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_out_not_a_file, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_keep_failures, rc_tdb_setup, rc_tdb_teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

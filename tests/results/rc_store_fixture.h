/* rc_store_fixture.h - what the tests of the results database share: a fresh
 * directory per test (mkdtemp), a run of N = 10 samples with two inputs whose
 * rows are pure functions of their index (no random numbers), and SQL probes of
 * the file as stored. */
#ifndef RC_STORE_FIXTURE_H
#define RC_STORE_FIXTURE_H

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
#include "util/rc_tmpdir.h"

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
__attribute__((unused)) static const char *const rc_t_metrics[] = {RC_RESULT_METRICS(RC_T_NAME_)};
#undef RC_T_NAME_
#define RC_T_N_METRICS ((int)(sizeof rc_t_metrics / sizeof rc_t_metrics[0]))

/* metric k of a result */
static inline double rc_t_metric(const rc_result *r, int k) {
  int i = 0;
#define RC_T_GET_(field, unit, text) \
  if (k == i++) return r->field;
  RC_RESULT_METRICS(RC_T_GET_)
#undef RC_T_GET_
  return NAN;
}

/* set every metric to NaN */
static inline void rc_t_clear(rc_result *r) {
#define RC_T_NAN_(field, unit, text) r->field = NAN;
  RC_RESULT_METRICS(RC_T_NAN_)
#undef RC_T_NAN_
}

/* set metric `name` */
static inline void rc_t_set(rc_result *r, const char *name, double v) {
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

static inline int rc_tdb_setup(void **state) {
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

static inline int rc_tdb_teardown(void **state) {
  rc_tdb *t = *state;
  /* the whole tree (a test's own subdirectories too); a failure fails the test */
  int rc = rc_rm_tree(t->dir);
  free(t);
  return rc;
}

static const char *rc_tpath(const rc_tdb *t, const char *name, char *buf) {
  snprintf(buf, RC_PATH, "%s/%s", t->dir, name);
  return buf;
}

/* ---- a run and its rows ---- */

__attribute__((unused)) static const char rc_t_dump[] =
    "sampling:\n"
    "  plan: lhs\n"
    "synchronizer:\n"
    "  k_spring: 80\n"
    "  mu_solid: 0.089999999999999997\n";

/* a run of N = 10 samples with two inputs; the seed needs all 64 bits */
static inline rc_run_meta rc_t_meta(void) {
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
static inline void rc_t_row(uint64_t i, rc_sample_row *r) {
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
static inline rc_status rc_t_append(rc_store *s, uint64_t from, uint64_t to, rc_diag *diag) {
  size_t n = (size_t)(to - from);
  rc_sample_row *rows = calloc(n ? n : 1, sizeof *rows);
  assert_non_null(rows);
  for (size_t i = 0; i < n; i++) rc_t_row(from + i, &rows[i]);
  rc_status st = rc_store_append(s, rows, n, diag);
  free(rows);
  return st;
}

static inline void rc_t_put(rc_store *s, uint64_t from, uint64_t to, rc_diag *diag) {
  rc_status st = rc_t_append(s, from, to, diag);
  if (st != RC_OK) print_error("append [%llu, %llu): %s\n", (unsigned long long)from,
                               (unsigned long long)to, diag->msg);
  assert_int_equal(st, RC_OK);
}

/* a and b are the same double, NaN included */
static inline bool rc_t_same(double a, double b) {
  return (isnan(a) && isnan(b)) || (a == b && signbit(a) == signbit(b));
}

/* the store holds exactly samples [first, first + n) as rc_t_row makes them */
static inline void rc_t_check_rows(rc_store *s, int n_inputs, uint64_t first, uint64_t n) {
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
static inline char *rc_t_sql(const char *path, const char *sql) {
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

static inline void rc_t_exec(const char *path, const char *sql) {
  sqlite3 *db = NULL;
  assert_int_equal(sqlite3_open_v2(path, &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, NULL),
                   SQLITE_OK);
  assert_int_equal(sqlite3_exec(db, sql, NULL, NULL, NULL), SQLITE_OK);
  sqlite3_close(db);
}

/* the query's text equals expected (NULL: the value is NULL) */
static inline void rc_t_sql_is(const char *path, const char *sql, const char *expected) {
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
static inline void rc_t_is_iso(const char *path, const char *sql) {
  char *t = rc_t_sql(path, sql);
  assert_non_null(t);
  assert_int_equal(strlen(t), 20);
  assert_true(t[4] == '-' && t[7] == '-' && t[10] == 'T' && t[13] == ':' && t[16] == ':' &&
              t[19] == 'Z');
  free(t);
}

/* an export into a string (malloc'ed) */
static inline char *rc_t_export(const char *path, const char *table, bool header, rc_status *st,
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
static inline void rc_t_cat(char *buf, size_t size, const char *text) {
  size_t n = strlen(buf);
  assert_true(n + strlen(text) < size);
  memcpy(buf + n, text, strlen(text) + 1);
}

#endif

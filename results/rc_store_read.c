/* rc_store_read.c - reading a run's samples: a numeric column, several in one
 * scan, the outcomes, the count of committed samples and the tally of a --keep
 * failures run. */
#include "results/rc_store.h"
#include "results/rc_store_impl.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sqlite3.h>

/* the column is one of the samples table's numeric columns */
static bool rc_known_column(const rc_store *s, const char *column) {
  if (strcmp(column, "idx") == 0) return true;
  for (int j = 0; j < s->n_inputs; j++)
    if (strcmp(column, s->input_key[j]) == 0) return true;
  for (int k = 0; k < RC_N_METRICS; k++)
    if (strcmp(column, rc_store_metric_names[k]) == 0) return true;
  return false;
}

/* double the capacity of the array *v of elements of size bytes; false when out
 * of memory (*v is kept) */
static bool rc_grow(void **v, size_t *cap, size_t size) {
  void *grown = realloc(*v, 2 * *cap * size);
  if (!grown) return false;
  *v = grown;
  *cap *= 2;
  return true;
}

/* the rows a read expects: every committed sample is a row with --keep all;
 * with --keep failures only the failures are (grown from a small start, so that
 * no array of the committed count is taken) */
static size_t rc_read_cap(const rc_store *s) {
  return s->keep == RC_KEEP_FAILURES ? 1024 : (size_t)s->n_done + 1;
}

/* one result row into slot: RC_OK, or a refusal with diag set */
typedef rc_status (*rc_row_read_fn)(const rc_store *s, sqlite3_stmt *q, void *slot,
                                    rc_diag *diag);

/* every row of sql, each read by fn into the next element (size bytes) of a
 * malloc'ed array: *out, *n on success */
static rc_status rc_read_rows(rc_store *s, const char *sql, size_t size, rc_row_read_fn fn,
                              void **out, size_t *n, rc_diag *diag) {
  rc_status st = RC_OK;
  sqlite3_stmt *q = NULL;
  size_t count = 0, cap = rc_read_cap(s);
  unsigned char *v = NULL;
  int rc = sqlite3_prepare_v2(s->db, sql, -1, &q, NULL);
  if (rc == SQLITE_OK && !(v = malloc(cap * size))) rc = SQLITE_NOMEM;
  while (rc == SQLITE_OK && st == RC_OK && (rc = sqlite3_step(q)) == SQLITE_ROW) {
    rc = SQLITE_OK;
    if (count == cap && !rc_grow((void **)&v, &cap, size)) {
      rc = SQLITE_NOMEM;
      break;
    }
    st = fn(s, q, v + count * size, diag);
    count++;
  }
  if (rc == SQLITE_DONE) rc = SQLITE_OK;
  if (rc != SQLITE_OK) st = rc_sql_fail(diag, s->db, rc, "reading", s->path);
  if (st == RC_OK) {
    *out = v;
    *n = count;
    v = NULL;
  }
  free(v);
  sqlite3_finalize(q);
  return st;
}

/* a number, NaN for NULL */
static rc_status rc_read_real(const rc_store *s, sqlite3_stmt *q, void *slot, rc_diag *diag) {
  (void)s;
  (void)diag;
  *(double *)slot = rc_column_real(q, 0);
  return RC_OK;
}

/* an outcome by name; an unknown one is refused */
static rc_status rc_read_outcome(const rc_store *s, sqlite3_stmt *q, void *slot,
                                 rc_diag *diag) {
  const char *name = (const char *)sqlite3_column_text(q, 1);
  int o = name ? rc_enum_lookup(rc_outcome_names, name) : -1;
  if (o < 0)
    return rc_diag_fail(diag, RC_ERR_VALUE, "sample %lld of %s has an unknown outcome \"%s\"",
                        (long long)sqlite3_column_int64(q, 0), s->path, name ? name : "(null)");
  *(rc_outcome *)slot = (rc_outcome)o;
  return RC_OK;
}

rc_status rc_store_read_column(rc_store *s, const char *column, double **values, size_t *n,
                               rc_diag *diag) {
  *values = NULL;
  *n = 0;
  if (!s || !s->db) return rc_diag_fail(diag, RC_ERR_INTERNAL, "read from a closed store");
  /* only known names reach the SQL, and quoted */
  if (!column || !rc_known_column(s, column))
    return rc_diag_fail(diag, RC_ERR_VALUE,
                        "no numeric column \"%s\" in the samples of %s (expected idx, an input "
                        "key or a metric)",
                        column ? column : "(null)", s->path);
  char *sql = sqlite3_mprintf("SELECT \"%w\" FROM samples ORDER BY idx", column);
  if (!sql) return rc_sql_fail(diag, s->db, SQLITE_NOMEM, "reading", s->path);
  void *v = NULL;
  rc_status st = rc_read_rows(s, sql, sizeof **values, rc_read_real, &v, n, diag);
  sqlite3_free(sql);
  *values = v;
  return st;
}

/* the arrays of rc_store_read_columns as they grow */
typedef struct rc_columns_buf {
  int k;
  double **v;          /* k columns */
  rc_outcome *o;       /* NULL when not asked for */
  size_t cap;
} rc_columns_buf;

static bool rc_columns_grow(rc_columns_buf *b) {
  size_t cap = b->cap;
  for (int c = 0; c < b->k; c++) {
    cap = b->cap;
    void *v = b->v[c];
    if (!rc_grow(&v, &cap, sizeof *b->v[c])) return false;
    b->v[c] = v;
  }
  if (b->o) {
    cap = b->cap;
    void *v = b->o;
    if (!rc_grow(&v, &cap, sizeof *b->o)) return false;
    b->o = v;
  }
  b->cap *= 2;
  return true;
}

/* SELECT idx, outcome, "c0", ... FROM samples ORDER BY idx (NULL when out of memory) */
static char *rc_columns_sql(const char *const *columns, int k) {
  char *sql = sqlite3_mprintf("SELECT idx, outcome");
  for (int c = 0; sql && c < k; c++) {
    char *more = sqlite3_mprintf("%s, \"%w\"", sql, columns[c]);
    sqlite3_free(sql);
    sql = more;
  }
  char *all = sql ? sqlite3_mprintf("%s FROM samples ORDER BY idx", sql) : NULL;
  sqlite3_free(sql);
  return all;
}

/* the rows of q into b; *n rows */
static rc_status rc_columns_scan(rc_store *s, sqlite3_stmt *q, rc_columns_buf *b, size_t *n,
                                 rc_diag *diag) {
  size_t count = 0;
  rc_status st = RC_OK;
  int rc;
  while (st == RC_OK && (rc = sqlite3_step(q)) == SQLITE_ROW) {
    if (count == b->cap && !rc_columns_grow(b))
      return rc_sql_fail(diag, s->db, SQLITE_NOMEM, "reading", s->path);
    if (b->o) st = rc_read_outcome(s, q, b->o + count, diag);
    for (int c = 0; c < b->k; c++) b->v[c][count] = rc_column_real(q, 2 + c);
    count++;
  }
  if (st == RC_OK && rc != SQLITE_DONE) st = rc_sql_fail(diag, s->db, rc, "reading", s->path);
  *n = count;
  return st;
}

rc_status rc_store_read_columns(rc_store *s, const char *const *columns, int k, double **values,
                                rc_outcome **outcomes, size_t *n, rc_diag *diag) {
  for (int c = 0; c < k; c++) values[c] = NULL;
  if (outcomes) *outcomes = NULL;
  *n = 0;
  if (!s || !s->db) return rc_diag_fail(diag, RC_ERR_INTERNAL, "read from a closed store");
  for (int c = 0; c < k; c++)
    if (!columns[c] || !rc_known_column(s, columns[c]))
      return rc_diag_fail(diag, RC_ERR_VALUE,
                          "no numeric column \"%s\" in the samples of %s (expected idx, an "
                          "input key or a metric)",
                          columns[c] ? columns[c] : "(null)", s->path);
  rc_columns_buf b = {.k = k, .v = values, .cap = rc_read_cap(s)};
  bool ok = true;
  for (int c = 0; c < k; c++) ok = ok && (values[c] = malloc(b.cap * sizeof **values));
  if (outcomes) ok = ok && (b.o = malloc(b.cap * sizeof *b.o));
  char *sql = ok ? rc_columns_sql(columns, k) : NULL;
  sqlite3_stmt *q = NULL;
  int rc = sql ? sqlite3_prepare_v2(s->db, sql, -1, &q, NULL) : SQLITE_NOMEM;
  sqlite3_free(sql);
  /* the connection's mutex held over the scan: the two calls a value takes
   * then re-enter it instead of locking it (a third of the scan's time) */
  sqlite3_mutex *mx = sqlite3_db_mutex(s->db);
  if (mx) sqlite3_mutex_enter(mx);
  rc_status st = rc == SQLITE_OK ? rc_columns_scan(s, q, &b, n, diag)
                                 : rc_sql_fail(diag, s->db, rc, "reading", s->path);
  if (mx) sqlite3_mutex_leave(mx);
  sqlite3_finalize(q);
  if (outcomes) *outcomes = b.o;
  if (st == RC_OK) return RC_OK;
  for (int c = 0; c < k; c++) {
    free(values[c]);
    values[c] = NULL;
  }
  if (outcomes) {
    free(*outcomes);
    *outcomes = NULL;
  }
  *n = 0;
  return st;
}

rc_status rc_store_read_outcomes(rc_store *s, rc_outcome **outcomes, size_t *n, rc_diag *diag) {
  *outcomes = NULL;
  *n = 0;
  if (!s || !s->db) return rc_diag_fail(diag, RC_ERR_INTERNAL, "read from a closed store");
  void *v = NULL;
  rc_status st = rc_read_rows(s, "SELECT idx, outcome FROM samples ORDER BY idx",
                              sizeof **outcomes, rc_read_outcome, &v, n, diag);
  *outcomes = v;
  return st;
}

rc_status rc_store_count(rc_store *s, uint64_t *n, rc_diag *diag) {
  sqlite3_int64 count = 0;
  *n = 0;
  if (!s || !s->db) return rc_diag_fail(diag, RC_ERR_INTERNAL, "count of a closed store");
  int rc = rc_query_int(s->db,
                        s->keep == RC_KEEP_FAILURES
                            ? "SELECT coalesce(sum(\"end\" - \"first\"), 0) FROM done"
                            : "SELECT count(*) FROM samples",
                        &count, NULL);
  if (rc != SQLITE_OK) return rc_sql_fail(diag, s->db, rc, "reading", s->path);
  *n = (uint64_t)count;
  return RC_OK;
}

rc_status rc_store_is_prefix(rc_store *s, int64_t first, bool *prefix, rc_diag *diag) {
  *prefix = true;
  if (!s || !s->db) return rc_diag_fail(diag, RC_ERR_INTERNAL, "span of a closed store");
  /* the committed index ranges: the rows, or --keep failures' done ranges */
  const char *sql = s->keep == RC_KEEP_FAILURES
                        ? "SELECT coalesce(sum(\"end\" - \"first\"), 0), min(\"first\"), "
                          "max(\"end\") FROM done"
                        : "SELECT count(*), min(idx), max(idx) + 1 FROM samples";
  sqlite3_stmt *q = NULL;
  int rc = sqlite3_prepare_v2(s->db, sql, -1, &q, NULL);
  if (rc == SQLITE_OK && (rc = sqlite3_step(q)) == SQLITE_ROW) {
    rc = SQLITE_OK;
    sqlite3_int64 n = sqlite3_column_int64(q, 0), lo = sqlite3_column_int64(q, 1),
                  hi = sqlite3_column_int64(q, 2);
    *prefix = n == 0 || (lo == first && hi - lo == n);
  }
  sqlite3_finalize(q);
  if (rc != SQLITE_OK) return rc_sql_fail(diag, s->db, rc, "reading", s->path);
  return RC_OK;
}

rc_status rc_store_tally(rc_store *s, const rc_tally **t, rc_diag *diag) {
  *t = NULL;
  if (!s || s->keep != RC_KEEP_FAILURES)
    return rc_diag_fail(diag, RC_ERR_VALUE, "%s keeps every sample: it has no tally",
                        s ? s->path : "(closed store)");
  if (!s->tally) {
    rc_status st = rc_store_load_tally(s->db, s->path, &s->tally, diag);
    if (st != RC_OK) return st;
  }
  *t = s->tally;
  return RC_OK;
}

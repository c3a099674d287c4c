/* rc_store_report.c - what reports read of a database: the run row and its
 * inputs, any read-only query streamed row by row, and the summary table. */
#include "results/rc_store.h"
#include "results/rc_store_impl.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sqlite3.h>

/* a malloc'ed copy of column col of q, NULL for SQL NULL; *ok false when out of memory */
static char *rc_column_dup(sqlite3_stmt *q, int col, bool *ok) {
  const char *t = (const char *)sqlite3_column_text(q, col);
  if (!t) return NULL;
  char *d = strdup(t);
  if (!d) *ok = false;
  return d;
}

void rc_run_info_free(rc_run_info *r) {
  if (!r) return;
  char **strs[] = {&r->version, &r->build_flags, &r->param_file, &r->param_text,
                   &r->params_dump, &r->overrides, &r->seed, &r->plan,
                   &r->start_time, &r->end_time, &r->status};
  for (size_t i = 0; i < sizeof strs / sizeof strs[0]; i++) {
    free(*strs[i]);
    *strs[i] = NULL;
  }
  for (int j = 0; j < RC_SPREAD_MAX; j++) {
    free(r->input_key[j]);
    free(r->input_dist[j]);
    free(r->input_unit[j]);
    r->input_key[j] = r->input_dist[j] = r->input_unit[j] = NULL;
  }
  r->n_inputs = 0;
}

rc_status rc_store_read_run(rc_store *s, rc_run_info *r, rc_diag *diag) {
  rc_status st = RC_OK;
  sqlite3_stmt *q = NULL;
  bool ok = true;
  int rc = SQLITE_OK;

  memset(r, 0, sizeof *r);
  if (!s || !s->db) return rc_diag_fail(diag, RC_ERR_INTERNAL, "read from a closed store");
  if (!rc_store_has_table(s, "run"))
    return rc_diag_fail(diag, RC_ERR_IO, "%s holds no sweep (it has no run table)", s->path);
  rc = sqlite3_prepare_v2(s->db,
                          "SELECT version, build_flags, param_file, param_text, params_dump, "
                          "overrides, seed, plan, n_samples, shard_k, shard_n, \"first\", "
                          "\"end\", start_time, end_time, status FROM run WHERE id = 1",
                          -1, &q, NULL);
  if (rc != SQLITE_OK) goto cleanup;
  rc = sqlite3_step(q);
  if (rc == SQLITE_DONE) {
    rc = SQLITE_OK;
    st = rc_diag_fail(diag, RC_ERR_IO, "%s is damaged: it holds no run", s->path);
    goto cleanup;
  }
  if (rc != SQLITE_ROW) goto cleanup;
  rc = SQLITE_OK;
  r->version = rc_column_dup(q, 0, &ok);
  r->build_flags = rc_column_dup(q, 1, &ok);
  r->param_file = rc_column_dup(q, 2, &ok);
  r->param_text = rc_column_dup(q, 3, &ok);
  r->params_dump = rc_column_dup(q, 4, &ok);
  r->overrides = rc_column_dup(q, 5, &ok);
  r->seed = rc_column_dup(q, 6, &ok);
  r->plan = rc_column_dup(q, 7, &ok);
  r->n_samples = sqlite3_column_int64(q, 8);
  r->shard_k = sqlite3_column_int(q, 9);
  r->shard_n = sqlite3_column_int(q, 10);
  r->first = sqlite3_column_int64(q, 11);
  r->end = sqlite3_column_int64(q, 12);
  r->start_time = rc_column_dup(q, 13, &ok);
  r->end_time = rc_column_dup(q, 14, &ok);
  r->status = rc_column_dup(q, 15, &ok);
  sqlite3_finalize(q);
  q = NULL;
  if (!ok) {
    rc = SQLITE_NOMEM;
    goto cleanup;
  }
  /* the sensor noise: a column that files of railcal 0.1.0 before it lack */
  r->sigma_x = NAN;
  if (sqlite3_prepare_v2(s->db, "SELECT sigma_x FROM run WHERE id = 1", -1, &q, NULL) == SQLITE_OK &&
      sqlite3_step(q) == SQLITE_ROW && sqlite3_column_type(q, 0) != SQLITE_NULL)
    r->sigma_x = sqlite3_column_double(q, 0);
  sqlite3_finalize(q);
  q = NULL;

  if (rc_store_has_table(s, "inputs")) {
    rc = sqlite3_prepare_v2(s->db, "SELECT key, dist, unit FROM inputs ORDER BY j", -1, &q, NULL);
    if (rc != SQLITE_OK) goto cleanup;
    while ((rc = sqlite3_step(q)) == SQLITE_ROW && r->n_inputs < RC_SPREAD_MAX) {
      int j = r->n_inputs++;
      r->input_key[j] = rc_column_dup(q, 0, &ok);
      r->input_dist[j] = rc_column_dup(q, 1, &ok);
      r->input_unit[j] = rc_column_dup(q, 2, &ok);
      if (!ok) {
        rc = SQLITE_NOMEM;
        goto cleanup;
      }
    }
    if (rc != SQLITE_DONE && rc != SQLITE_ROW) goto cleanup;
    rc = SQLITE_OK;
  }
cleanup:
  if (rc != SQLITE_OK && st == RC_OK) st = rc_sql_fail(diag, s->db, rc, "reading", s->path);
  sqlite3_finalize(q);
  if (st != RC_OK) rc_run_info_free(r);
  return st;
}

/* at most this many result columns reach a row callback */
#define RC_STORE_QUERY_COLS 256

rc_status rc_store_query(rc_store *s, const char *sql, const double *args, int n_args,
                         rc_store_row_fn fn, void *user, rc_diag *diag) {
  rc_status st = RC_OK;
  sqlite3_stmt *q = NULL;
  int rc = SQLITE_OK;
  const char *names[RC_STORE_QUERY_COLS];
  rc_store_value vals[RC_STORE_QUERY_COLS];

  if (!s || !s->db) return rc_diag_fail(diag, RC_ERR_INTERNAL, "query on a closed store");
  rc = sqlite3_prepare_v2(s->db, sql, -1, &q, NULL);
  if (rc != SQLITE_OK) goto cleanup;
  if (!q || !sqlite3_stmt_readonly(q)) {
    st = rc_diag_fail(diag, RC_ERR_INTERNAL, "not a read-only query on %s: %.200s", s->path, sql);
    goto cleanup;
  }
  for (int i = 0; i < n_args && rc == SQLITE_OK; i++) rc = rc_bind_real(q, i + 1, args[i]);
  if (rc != SQLITE_OK) goto cleanup;
  int n = sqlite3_column_count(q);
  if (n > RC_STORE_QUERY_COLS) {
    st = rc_diag_fail(diag, RC_ERR_INTERNAL, "a query on %s returns %d columns, at most %d", s->path,
                 n, RC_STORE_QUERY_COLS);
    goto cleanup;
  }
  for (int c = 0; c < n; c++) names[c] = sqlite3_column_name(q, c);
  while ((rc = sqlite3_step(q)) == SQLITE_ROW) {
    for (int c = 0; c < n; c++) {
      int type = sqlite3_column_type(q, c);
      vals[c].null = type == SQLITE_NULL;
      /* the number first: reading the text afterwards converts nothing */
      if (type == SQLITE_INTEGER || type == SQLITE_FLOAT) vals[c].num = sqlite3_column_double(q, c);
      vals[c].text = (const char *)sqlite3_column_text(q, c);
      if (type == SQLITE_INTEGER || type == SQLITE_FLOAT) {
        /* done above */
      } else if (type == SQLITE_TEXT && vals[c].text) {
        char *end;
        double v = strtod(vals[c].text, &end);
        vals[c].num = end != vals[c].text && *end == '\0' ? v : NAN;
      } else {
        vals[c].num = NAN;
      }
    }
    if (fn && fn(user, n, names, vals) != 0) break;
  }
  if (rc != SQLITE_ROW && rc != SQLITE_DONE) goto cleanup;
  rc = SQLITE_OK;
cleanup:
  if (rc != SQLITE_OK && st == RC_OK) st = rc_sql_fail(diag, s->db, rc, "reading", s->path);
  sqlite3_finalize(q);
  return st;
}

rc_status rc_store_read_summary(rc_store *s, rc_summary_fn fn, void *user, rc_diag *diag) {
  rc_status st = RC_OK;
  sqlite3_stmt *q = NULL;
  int rc = SQLITE_OK;
  if (!s || !s->db) return rc_diag_fail(diag, RC_ERR_INTERNAL, "read from a closed store");
  if (!rc_store_has_table(s, "summary")) return RC_OK;
  rc = sqlite3_prepare_v2(s->db,
                          "SELECT section, name, stat, value, text FROM summary ORDER BY rowid",
                          -1, &q, NULL);
  if (rc != SQLITE_OK) goto cleanup;
  while ((rc = sqlite3_step(q)) == SQLITE_ROW) {
    rc_summary_row row = {
        .section = rc_or_empty((const char *)sqlite3_column_text(q, 0)),
        .name = rc_or_empty((const char *)sqlite3_column_text(q, 1)),
        .stat = rc_or_empty((const char *)sqlite3_column_text(q, 2)),
        .value = rc_column_real(q, 3),
        .text = (const char *)sqlite3_column_text(q, 4),
    };
    if (fn(user, &row) != 0) break;
  }
  if (rc != SQLITE_ROW && rc != SQLITE_DONE) goto cleanup;
  rc = SQLITE_OK;
cleanup:
  if (rc != SQLITE_OK) st = rc_sql_fail(diag, s->db, rc, "reading", s->path);
  sqlite3_finalize(q);
  return st;
}

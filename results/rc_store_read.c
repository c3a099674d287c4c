/* rc_store_read.c - reading a run's samples: a numeric column, the outcomes,
 * the count of committed samples and the tally of a --keep failures run. */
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

rc_status rc_store_read_column(rc_store *s, const char *column, double **values, size_t *n,
                               rc_diag *diag) {
  rc_status st = RC_OK;
  sqlite3_stmt *q = NULL;
  char *sql = NULL;
  double *v = NULL;
  size_t count = 0, cap = 0;
  int rc = SQLITE_OK;

  *values = NULL;
  *n = 0;
  if (!s || !s->db) return rc_diag_fail(diag, RC_ERR_INTERNAL, "read from a closed store");
  /* only known names reach the SQL, and quoted */
  if (!column || !rc_known_column(s, column)) {
    st = rc_diag_fail(diag, RC_ERR_VALUE,
                 "no numeric column \"%s\" in the samples of %s (expected idx, an input key or "
                 "a metric)",
                 column ? column : "(null)", s->path);
    goto cleanup;
  }
  sql = sqlite3_mprintf("SELECT \"%w\" FROM samples ORDER BY idx", column);
  if (!sql) {
    rc = SQLITE_NOMEM;
    goto cleanup;
  }
  rc = sqlite3_prepare_v2(s->db, sql, -1, &q, NULL);
  if (rc != SQLITE_OK) goto cleanup;
  cap = (size_t)s->n_done + 1;
  if (!(v = malloc(cap * sizeof *v))) {
    rc = SQLITE_NOMEM;
    goto cleanup;
  }
  while ((rc = sqlite3_step(q)) == SQLITE_ROW) {
    if (count == cap) {
      double *grown = realloc(v, 2 * cap * sizeof *v);
      if (!grown) {
        rc = SQLITE_NOMEM;
        goto cleanup;
      }
      v = grown;
      cap *= 2;
    }
    v[count++] = rc_column_real(q, 0);
  }
  if (rc != SQLITE_DONE) goto cleanup;
  rc = SQLITE_OK;
  *values = v;
  *n = count;
  v = NULL;
cleanup:
  if (rc != SQLITE_OK) st = rc_sql_fail(diag, s->db, rc, "reading", s->path);
  free(v);
  sqlite3_free(sql);
  sqlite3_finalize(q);
  return st;
}

rc_status rc_store_read_outcomes(rc_store *s, rc_outcome **outcomes, size_t *n, rc_diag *diag) {
  rc_status st = RC_OK;
  sqlite3_stmt *q = NULL;
  rc_outcome *v = NULL;
  size_t count = 0, cap = 0;
  int rc = SQLITE_OK;

  *outcomes = NULL;
  *n = 0;
  if (!s || !s->db) return rc_diag_fail(diag, RC_ERR_INTERNAL, "read from a closed store");
  rc = sqlite3_prepare_v2(s->db, "SELECT idx, outcome FROM samples ORDER BY idx", -1, &q, NULL);
  if (rc != SQLITE_OK) goto cleanup;
  cap = (size_t)s->n_done + 1;
  if (!(v = malloc(cap * sizeof *v))) {
    rc = SQLITE_NOMEM;
    goto cleanup;
  }
  while ((rc = sqlite3_step(q)) == SQLITE_ROW) {
    const char *name = (const char *)sqlite3_column_text(q, 1);
    int o = name ? rc_enum_lookup(rc_outcome_names, name) : -1;
    if (o < 0) {
      st = rc_diag_fail(diag, RC_ERR_VALUE, "sample %lld of %s has an unknown outcome \"%s\"",
                   (long long)sqlite3_column_int64(q, 0), s->path, name ? name : "(null)");
      rc = SQLITE_OK;
      goto cleanup;
    }
    if (count == cap) {
      rc_outcome *grown = realloc(v, 2 * cap * sizeof *v);
      if (!grown) {
        rc = SQLITE_NOMEM;
        goto cleanup;
      }
      v = grown;
      cap *= 2;
    }
    v[count++] = (rc_outcome)o;
  }
  if (rc != SQLITE_DONE) goto cleanup;
  rc = SQLITE_OK;
  *outcomes = v;
  *n = count;
  v = NULL;
cleanup:
  if (rc != SQLITE_OK) st = rc_sql_fail(diag, s->db, rc, "reading", s->path);
  free(v);
  sqlite3_finalize(q);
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

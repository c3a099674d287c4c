/* rc_store_append.c - writing a run: batches of sample rows (and with --keep
 * failures the tally tables) in one transaction each, the status, the summary
 * and the Sobol indices. */
#include "results/rc_store.h"
#include "results/rc_store_impl.h"

#include <inttypes.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sqlite3.h>

/* the values of run.status */
static const char *const rc_run_statuses[] = {"running", "interrupted", "done", "failed", NULL};

/* bind one sample row to the insert statement */
static int rc_bind_row(rc_store *s, const rc_sample_row *row) {
  sqlite3_stmt *q = s->insert;
  int col = 1;
  int rc = sqlite3_bind_int64(q, col++, (sqlite3_int64)row->index);
  for (int j = 0; j < s->n_inputs && rc == SQLITE_OK; j++)
    rc = rc_bind_real(q, col++, row->input[j]);
  if (rc == SQLITE_OK)
    rc = sqlite3_bind_text(q, col++, rc_outcome_name(row->res.outcome), -1, SQLITE_STATIC);
#define RC_BIND_METRIC_(field, unit, text) \
  if (rc == SQLITE_OK) rc = rc_bind_real(q, col++, row->res.field);
  RC_RESULT_METRICS(RC_BIND_METRIC_)
#undef RC_BIND_METRIC_
  return rc;
}

/* an exact sum as a blob: the normalized limbs, little-endian */
static void rc_xsum_pack(const rc_xsum *x, unsigned char *out) {
  rc_xsum u = *x;
  rc_xsum_normalize(&u);
  for (int i = 0; i < RC_XSUM_LIMBS; i++) {
    uint64_t v = (uint64_t)u.limb[i];
    for (int b = 0; b < 8; b++) out[8 * i + b] = (unsigned char)(v >> (8 * b));
  }
}

static bool rc_xsum_unpack(const void *blob, int len, rc_xsum *x) {
  const unsigned char *p = blob;
  memset(x, 0, sizeof *x);
  if (!p || len != 8 * RC_XSUM_LIMBS) return false;
  for (int i = 0; i < RC_XSUM_LIMBS; i++) {
    uint64_t v = 0;
    for (int b = 0; b < 8; b++) v |= (uint64_t)p[8 * i + b] << (8 * b);
    x->limb[i] = (int64_t)v;
  }
  return true;
}

/* step one insert and reset it for the next row (an SQLite code) */
static int rc_step_insert(sqlite3_stmt *q) {
  int rc = sqlite3_step(q);
  return rc == SQLITE_DONE ? sqlite3_reset(q) : rc;
}

/* the rows of one tally table that differ from before (NULL: the nonzero ones)
 * into its prepared insert q (an SQLite code) */
typedef int (*rc_tally_put_fn)(sqlite3_stmt *q, const char *const *keys, const rc_tally *now,
                               const rc_tally *before);

static int rc_put_outcomes(sqlite3_stmt *q, const char *const *keys, const rc_tally *now,
                           const rc_tally *before) {
  (void)keys;
  int rc = SQLITE_OK;
  for (int o = 0; o < RC_OUTCOME_COUNT_ && rc == SQLITE_OK; o++) {
    if (before ? now->outcome[o] == before->outcome[o] : now->outcome[o] == 0) continue;
    sqlite3_bind_text(q, 1, rc_outcome_names[o], -1, SQLITE_STATIC);
    sqlite3_bind_int64(q, 2, now->outcome[o]);
    rc = rc_step_insert(q);
  }
  return rc;
}

static int rc_put_metrics(sqlite3_stmt *q, const char *const *keys, const rc_tally *now,
                          const rc_tally *before) {
  (void)keys;
  unsigned char s1[8 * RC_XSUM_LIMBS], s2[8 * RC_XSUM_LIMBS];
  int rc = SQLITE_OK;
  for (int k = 0; k < RC_TALLY_METRICS && rc == SQLITE_OK; k++) {
    const rc_tally_metric *m = &now->metric[k];
    if (before ? m->n == before->metric[k].n : m->n == 0) continue;
    rc_xsum_pack(&m->sum, s1);
    rc_xsum_pack(&m->sum2, s2);
    sqlite3_bind_text(q, 1, rc_store_metric_names[k], -1, SQLITE_STATIC);
    sqlite3_bind_int64(q, 2, m->n);
    rc_bind_real(q, 3, m->min);
    rc_bind_real(q, 4, m->max);
    sqlite3_bind_blob(q, 5, s1, (int)sizeof s1, SQLITE_STATIC);
    sqlite3_bind_blob(q, 6, s2, (int)sizeof s2, SQLITE_STATIC);
    rc = rc_step_insert(q);
  }
  return rc;
}

static int rc_put_hist(sqlite3_stmt *q, const char *const *keys, const rc_tally *now,
                       const rc_tally *before) {
  (void)keys;
  int rc = SQLITE_OK;
  for (int k = 0; k < RC_TALLY_METRICS && rc == SQLITE_OK; k++) {
    if (before && now->metric[k].n == before->metric[k].n) continue;
    for (int b = 0; b < RC_TALLY_HBINS && rc == SQLITE_OK; b++) {
      int64_t v = now->hist[k][b];
      if (before ? v == before->hist[k][b] : v == 0) continue;
      double lo, hi;
      rc_tally_hbin_edges(b, &lo, &hi);
      sqlite3_bind_text(q, 1, rc_store_metric_names[k], -1, SQLITE_STATIC);
      sqlite3_bind_int(q, 2, b - RC_TALLY_ZERO);
      sqlite3_bind_double(q, 3, lo);
      sqlite3_bind_double(q, 4, hi);
      sqlite3_bind_int64(q, 5, v);
      rc = rc_step_insert(q);
    }
  }
  return rc;
}

static int rc_put_bins(sqlite3_stmt *q, const char *const *keys, const rc_tally *now,
                       const rc_tally *before) {
  int rc = SQLITE_OK;
  for (int j = 0; j < now->n_inputs && rc == SQLITE_OK; j++)
    for (int b = 0; b < RC_TALLY_BINS && rc == SQLITE_OK; b++)
      for (int o = 0; o < RC_OUTCOME_COUNT_ && rc == SQLITE_OK; o++) {
        int64_t v = now->bin[j][b][o];
        if (before ? v == before->bin[j][b][o] : v == 0) continue;
        sqlite3_bind_text(q, 1, keys[j], -1, SQLITE_STATIC);
        sqlite3_bind_int(q, 2, b);
        sqlite3_bind_text(q, 3, rc_outcome_names[o], -1, SQLITE_STATIC);
        sqlite3_bind_int64(q, 4, v);
        rc = rc_step_insert(q);
      }
  return rc;
}

int rc_store_write_tally(sqlite3 *db, const char *const *keys, const rc_tally *now,
                         const rc_tally *before) {
  static const struct {
    const char *sql;
    rc_tally_put_fn put;
  } tables[] = {
      {"INSERT OR REPLACE INTO tally_outcome (outcome, n) VALUES (?1, ?2)", rc_put_outcomes},
      {"INSERT OR REPLACE INTO tally_metric (metric, n, min, max, sum, sum2) "
       "VALUES (?1, ?2, ?3, ?4, ?5, ?6)",
       rc_put_metrics},
      {"INSERT OR REPLACE INTO tally_hist (metric, bin, lo, hi, n) VALUES (?1, ?2, ?3, ?4, ?5)",
       rc_put_hist},
      {"INSERT OR REPLACE INTO tally_bin (input, bin, outcome, n) VALUES (?1, ?2, ?3, ?4)",
       rc_put_bins},
  };
  int rc = SQLITE_OK;
  for (size_t k = 0; k < sizeof tables / sizeof tables[0] && rc == SQLITE_OK; k++) {
    sqlite3_stmt *q = NULL;
    rc = sqlite3_prepare_v2(db, tables[k].sql, -1, &q, NULL);
    if (rc == SQLITE_OK) rc = tables[k].put(q, keys, now, before);
    sqlite3_finalize(q);
  }
  return rc;
}

/* the index of an outcome / metric name, or -1 */
static int rc_outcome_index(const char *name) {
  for (int o = 0; o < RC_OUTCOME_COUNT_ && name; o++)
    if (strcmp(name, rc_outcome_names[o]) == 0) return o;
  return -1;
}

static int rc_metric_index(const char *name) {
  for (int k = 0; k < RC_N_METRICS && name; k++)
    if (strcmp(name, rc_store_metric_names[k]) == 0) return k;
  return -1;
}

/* the rows of sql, each through fn until it returns a nonzero damage code
 * (*bad); an SQLite code */
typedef int (*rc_tally_row_fn)(sqlite3_stmt *q, rc_tally *t, char *const *key);
static int rc_tally_rows(sqlite3 *db, const char *sql, rc_tally_row_fn fn, rc_tally *t,
                         char *const *key, int *bad) {
  sqlite3_stmt *q = NULL;
  int rc = sqlite3_prepare_v2(db, sql, -1, &q, NULL);
  while (rc == SQLITE_OK && !*bad && (rc = sqlite3_step(q)) == SQLITE_ROW) {
    *bad = fn(q, t, key);
    rc = SQLITE_OK;
  }
  if (rc == SQLITE_DONE) rc = SQLITE_OK;
  sqlite3_finalize(q);
  return rc;
}

/* one row of tally_outcome, tally_metric, tally_hist, tally_bin: 0, or the damage */
static int rc_tally_outcome_row(sqlite3_stmt *q, rc_tally *t, char *const *key) {
  (void)key;
  int o = rc_outcome_index((const char *)sqlite3_column_text(q, 0));
  if (o < 0) return 2;
  t->outcome[o] = sqlite3_column_int64(q, 1);
  return 0;
}

static int rc_tally_metric_row(sqlite3_stmt *q, rc_tally *t, char *const *key) {
  (void)key;
  int k = rc_metric_index((const char *)sqlite3_column_text(q, 0));
  if (k < 0) return 3;
  rc_tally_metric *m = &t->metric[k];
  m->n = sqlite3_column_int64(q, 1);
  m->min = rc_column_real(q, 2);
  m->max = rc_column_real(q, 3);
  if (!rc_xsum_unpack(sqlite3_column_blob(q, 4), sqlite3_column_bytes(q, 4), &m->sum) ||
      !rc_xsum_unpack(sqlite3_column_blob(q, 5), sqlite3_column_bytes(q, 5), &m->sum2))
    return 3;
  return 0;
}

static int rc_tally_hist_row(sqlite3_stmt *q, rc_tally *t, char *const *key) {
  (void)key;
  int k = rc_metric_index((const char *)sqlite3_column_text(q, 0));
  sqlite3_int64 b = sqlite3_column_int64(q, 1) + RC_TALLY_ZERO;
  if (k < 0 || b < 0 || b >= RC_TALLY_HBINS) return 4;
  t->hist[k][b] = sqlite3_column_int64(q, 2);
  return 0;
}

static int rc_tally_bin_row(sqlite3_stmt *q, rc_tally *t, char *const *key) {
  const char *in = (const char *)sqlite3_column_text(q, 0);
  int j = -1;
  for (int i = 0; i < t->n_inputs && in; i++)
    if (strcmp(key[i], in) == 0) j = i;
  sqlite3_int64 b = sqlite3_column_int64(q, 1);
  int o = rc_outcome_index((const char *)sqlite3_column_text(q, 2));
  if (j < 0 || b < 0 || b >= RC_TALLY_BINS || o < 0) return 5;
  t->bin[j][b][o] = sqlite3_column_int64(q, 3);
  return 0;
}

/* the tally's inputs: keys (strdup'ed) and bin edges; *bad 1 for too many */
static int rc_tally_inputs(sqlite3 *db, char **key, double *lo, double *hi, int *n, int *bad) {
  sqlite3_stmt *q = NULL;
  int rc = sqlite3_prepare_v2(db, "SELECT key, lo, hi FROM tally_input ORDER BY j", -1, &q, NULL);
  while ((rc == SQLITE_OK || rc == SQLITE_ROW) && (rc = sqlite3_step(q)) == SQLITE_ROW) {
    if (*n >= RC_SPREAD_MAX) {
      *bad = 1;
      break;
    }
    key[*n] = strdup(rc_or_empty((const char *)sqlite3_column_text(q, 0)));
    lo[*n] = sqlite3_column_double(q, 1);
    hi[*n] = sqlite3_column_double(q, 2);
    (*n)++;
  }
  if (rc == SQLITE_DONE || rc == SQLITE_ROW) rc = SQLITE_OK;
  sqlite3_finalize(q);
  return rc;
}

rc_status rc_store_load_tally(sqlite3 *db, const char *path, rc_tally **out, rc_diag *diag) {
  static const struct {
    const char *sql;
    rc_tally_row_fn fn;
  } tables[] = {
      {"SELECT outcome, n FROM tally_outcome", rc_tally_outcome_row},
      {"SELECT metric, n, min, max, sum, sum2 FROM tally_metric", rc_tally_metric_row},
      {"SELECT metric, bin, n FROM tally_hist", rc_tally_hist_row},
      {"SELECT input, bin, outcome, n FROM tally_bin", rc_tally_bin_row},
  };
  rc_tally *t = NULL;
  char *key[RC_SPREAD_MAX] = {NULL};
  double lo[RC_SPREAD_MAX], hi[RC_SPREAD_MAX];
  int n = 0, bad = 0;
  rc_status st = RC_OK;
  *out = NULL;
  int rc = rc_tally_inputs(db, key, lo, hi, &n, &bad);
  if (rc == SQLITE_OK && !(t = rc_tally_new(n, lo, hi))) rc = SQLITE_NOMEM;
  for (size_t k = 0; k < sizeof tables / sizeof tables[0] && rc == SQLITE_OK; k++)
    rc = rc_tally_rows(db, tables[k].sql, tables[k].fn, t, key, &bad);
  if (rc != SQLITE_OK) {
    st = rc_sql_fail(diag, db, rc, "reading the tally of", path);
  } else if (bad) {
    static const char *const what[] = {"", "more inputs than allowed", "an unknown outcome",
                                       "an unknown metric or a malformed sum", "a bin out of range",
                                       "an unknown input, bin or outcome"};
    st = rc_diag_fail(diag, RC_ERR_IO, "%s is damaged: its tally tables hold %s", path, what[bad]);
  }
  for (int j = 0; j < RC_SPREAD_MAX; j++) free(key[j]);
  if (st != RC_OK) {
    rc_tally_free(t);
    t = NULL;
  }
  *out = t;
  return st;
}

/* --keep failures: the batch's tally and its stored rows in one transaction */
static rc_status rc_append_failures(rc_store *s, const rc_sample_row *rows, size_t n,
                                    rc_store_put_fn each, void *user, rc_diag *diag) {
  rc_status st = RC_OK;
  sqlite3_stmt *q = NULL;
  uint64_t next = s->first + s->n_done;
  rc_tally_copy(s->next, s->tally);
  for (size_t i = 0; i < n; i++) {
    rc_tally_add_row(s->next, rows[i].input, &rows[i].res);
    if (each) each(user, &rows[i], i);
  }
  rc_tally_normalize(s->next);

  int rc = sqlite3_exec(s->db, "BEGIN IMMEDIATE", NULL, NULL, NULL);
  if (rc != SQLITE_OK) goto cleanup;
  /* nobody else appended to this run since */
  sqlite3_int64 end = -1;
  rc = sqlite3_prepare_v2(s->db, "SELECT \"end\" FROM done WHERE \"first\" = ?1", -1, &q, NULL);
  if (rc == SQLITE_OK) rc = sqlite3_bind_int64(q, 1, (sqlite3_int64)s->first);
  if (rc == SQLITE_OK) rc = sqlite3_step(q);
  if (rc == SQLITE_ROW) end = sqlite3_column_int64(q, 0);
  if (rc == SQLITE_ROW || rc == SQLITE_DONE) rc = SQLITE_OK;
  sqlite3_finalize(q);
  q = NULL;
  if (rc != SQLITE_OK) goto cleanup;
  if (end != (sqlite3_int64)next) {
    st = rc_diag_fail(diag, RC_ERR_IO,
                      "%s was changed by another process (it has committed samples up to %lld, "
                      "this run up to %lld): is a second railcal writing to it?",
                      s->path, (long long)end - 1, (long long)next - 1);
    goto cleanup;
  }
  for (size_t i = 0; i < n && rc == SQLITE_OK; i++) {
    if (!rc_keep_stored(rows[i].res.outcome)) continue;
    rc = rc_bind_row(s, &rows[i]);
    if (rc == SQLITE_OK) rc = sqlite3_step(s->insert);
    rc = rc == SQLITE_DONE ? SQLITE_OK : rc;
    sqlite3_reset(s->insert);
  }
  if (rc == SQLITE_OK) rc = rc_store_write_tally(s->db, (const char *const *)s->input_key, s->next, s->tally);
  if (rc == SQLITE_OK)
    rc = sqlite3_prepare_v2(s->db, "UPDATE done SET \"end\" = ?2 WHERE \"first\" = ?1", -1, &q,
                            NULL);
  if (rc == SQLITE_OK) rc = sqlite3_bind_int64(q, 1, (sqlite3_int64)s->first);
  if (rc == SQLITE_OK) rc = sqlite3_bind_int64(q, 2, (sqlite3_int64)(next + n));
  if (rc == SQLITE_OK) rc = sqlite3_step(q);
  rc = rc == SQLITE_DONE ? SQLITE_OK : rc;
  sqlite3_finalize(q);
  q = NULL;
  if (rc != SQLITE_OK) goto cleanup;
  rc = sqlite3_exec(s->db, "COMMIT", NULL, NULL, NULL);
  if (rc != SQLITE_OK) goto cleanup;
  s->n_done += n;
  rc_tally *t = s->tally; /* the new tally is the committed one */
  s->tally = s->next;
  s->next = t;
cleanup:
  if (rc != SQLITE_OK && st == RC_OK)
    st = rc_sql_fail(diag, s->db, rc, "writing results to", s->path);
  if (st == RC_ERR_NOMEM) st = RC_ERR_IO;
  sqlite3_finalize(q);
  sqlite3_reset(s->insert);
  if (st != RC_OK) rc_rollback(s->db);
  return st;
}

rc_status rc_store_append(rc_store *s, const rc_sample_row *rows, size_t n, rc_diag *diag) {
  return rc_store_append_each(s, rows, n, NULL, NULL, diag);
}

rc_status rc_store_append_each(rc_store *s, const rc_sample_row *rows, size_t n,
                               rc_store_put_fn each, void *user, rc_diag *diag) {
  rc_status st = RC_OK;
  int rc = SQLITE_OK;
  if (!s || !s->insert) return rc_diag_fail(diag, RC_ERR_INTERNAL, "append to a closed store");

  /* the rows continue the committed prefix, inside the run's range */
  uint64_t next = s->first + s->n_done;
  if (n > s->end - next)
    return rc_diag_fail(diag, RC_ERR_INTERNAL,
                   "%zu rows from sample %" PRIu64 " run past the end %" PRIu64 " of %s", n,
                   next, s->end, s->path);
  for (size_t i = 0; i < n; i++) {
    if (rows[i].index != next + i)
      return rc_diag_fail(diag, RC_ERR_INTERNAL,
                     "row %zu of a batch for %s is sample %" PRIu64 ", expected %" PRIu64
                     " (samples are appended in index order, continuing the committed prefix)",
                     i, s->path, rows[i].index, next + i);
    const char *name = rc_outcome_name(rows[i].res.outcome);
    if (!name || strcmp(name, "?") == 0)
      return rc_diag_fail(diag, RC_ERR_INTERNAL, "sample %" PRIu64 " has an invalid outcome %d",
                     rows[i].index, (int)rows[i].res.outcome);
  }
  if (n == 0) return RC_OK;
  if (s->keep == RC_KEEP_FAILURES) return rc_append_failures(s, rows, n, each, user, diag);

  /* one transaction for the whole batch */
  rc = sqlite3_exec(s->db, "BEGIN IMMEDIATE", NULL, NULL, NULL);
  if (rc != SQLITE_OK) goto cleanup;

  /* nobody else appended to this run since */
  rc = sqlite3_step(s->last);
  if (rc != SQLITE_ROW) goto cleanup;
  bool empty = sqlite3_column_type(s->last, 0) == SQLITE_NULL;
  sqlite3_int64 last = sqlite3_column_int64(s->last, 0);
  sqlite3_reset(s->last);
  rc = SQLITE_OK;
  if (empty != (s->n_done == 0) || (!empty && (uint64_t)last != next - 1)) {
    st = rc_diag_fail(diag, RC_ERR_IO,
                 "%s was changed by another process (it holds samples up to %lld, this run "
                 "committed up to %lld): is a second railcal writing to it?",
                 s->path, empty ? -1LL : (long long)last, (long long)next - 1);
    goto cleanup;
  }

  /* the whole batch in one statement (rc_store_batch.c) */
  s->pending = rows;
  s->n_pending = n;
  s->each = each;
  s->each_user = user;
  rc = sqlite3_step(s->insert_batch);
  s->pending = NULL;
  s->n_pending = 0;
  s->each = NULL;
  if (rc != SQLITE_DONE) goto cleanup;
  sqlite3_reset(s->insert_batch);
  rc = sqlite3_exec(s->db, "COMMIT", NULL, NULL, NULL);
  if (rc != SQLITE_OK) goto cleanup;
  s->n_done += n;
cleanup:
  /* the message first: a rollback resets SQLite's error text */
  if (rc != SQLITE_OK && st == RC_OK)
    st = rc_sql_fail(diag, s->db, rc, "writing results to", s->path);
  if (st == RC_ERR_NOMEM) st = RC_ERR_IO;
  sqlite3_reset(s->insert);
  sqlite3_reset(s->insert_batch);
  sqlite3_reset(s->last);
  if (st != RC_OK) rc_rollback(s->db);
  return st;
}

rc_status rc_store_set_status(rc_store *s, const char *status, rc_diag *diag) {
  rc_status st = RC_OK;
  sqlite3_stmt *q = NULL;
  int rc = SQLITE_OK;
  if (!s || !s->db) return rc_diag_fail(diag, RC_ERR_INTERNAL, "status of a closed store");
  if (!status || rc_enum_lookup(rc_run_statuses, status) < 0)
    return rc_diag_fail(diag, RC_ERR_VALUE,
                   "unknown run status \"%s\" (expected running, interrupted, done or failed)",
                   status ? status : "(null)");

  /* a finished run gets its end time, a running one none */
  rc = sqlite3_prepare_v2(s->db,
                          "UPDATE run SET status = ?1, end_time = CASE WHEN ?1 = 'running' "
                          "THEN NULL ELSE " RC_STORE_NOW " END WHERE id = 1",
                          -1, &q, NULL);
  if (rc != SQLITE_OK) goto cleanup;
  rc = sqlite3_bind_text(q, 1, status, -1, SQLITE_STATIC);
  if (rc != SQLITE_OK) goto cleanup;
  rc = sqlite3_step(q);
  if (rc != SQLITE_DONE) goto cleanup;
  rc = SQLITE_OK;
cleanup:
  if (rc != SQLITE_OK) st = rc_sql_fail(diag, s->db, rc, "writing the run status to", s->path);
  sqlite3_finalize(q);
  return st;
}

/* the rows of a table replaced in one transaction: begin (the old rows out),
 * then bind and insert each row, then commit; a failure rolls back */
typedef int (*rc_row_bind_fn)(sqlite3_stmt *q, const void *rows, size_t i);
static rc_status rc_replace_rows(rc_store *s, const char *begin, const char *insert,
                                 rc_row_bind_fn bind, const void *rows, size_t n,
                                 const char *doing, rc_diag *diag) {
  rc_status st = RC_OK;
  sqlite3_stmt *q = NULL;
  int rc = sqlite3_exec(s->db, begin, NULL, NULL, NULL);
  if (rc == SQLITE_OK) rc = sqlite3_prepare_v2(s->db, insert, -1, &q, NULL);
  for (size_t i = 0; i < n && rc == SQLITE_OK; i++) {
    rc = bind(q, rows, i);
    if (rc != SQLITE_OK) break;
    rc = sqlite3_step(q);
    if (rc != SQLITE_DONE) break;
    sqlite3_reset(q);
    rc = SQLITE_OK;
  }
  if (rc == SQLITE_OK) rc = sqlite3_exec(s->db, "COMMIT", NULL, NULL, NULL);
  if (rc != SQLITE_OK) st = rc_sql_fail(diag, s->db, rc, doing, s->path);
  sqlite3_finalize(q);
  if (st != RC_OK) rc_rollback(s->db);
  return st;
}

/* one summary row to the insert */
static int rc_bind_summary(sqlite3_stmt *q, const void *rows, size_t i) {
  const rc_summary_row *r = &((const rc_summary_row *)rows)[i];
  sqlite3_bind_text(q, 1, r->section, -1, SQLITE_STATIC);
  sqlite3_bind_text(q, 2, r->name, -1, SQLITE_STATIC);
  sqlite3_bind_text(q, 3, r->stat, -1, SQLITE_STATIC);
  rc_bind_real(q, 4, r->value);
  return sqlite3_bind_text(q, 5, r->text, -1, SQLITE_STATIC);
}

rc_status rc_store_put_summary(rc_store *s, const rc_summary_row *rows, size_t n,
                               rc_diag *diag) {
  if (!s || !s->db) return rc_diag_fail(diag, RC_ERR_INTERNAL, "summary of a closed store");
  /* the old rows out and the new ones in, all or nothing */
  return rc_replace_rows(s, "BEGIN IMMEDIATE; DELETE FROM summary",
                         "INSERT INTO summary (section, name, stat, value, text) "
                         "VALUES (?1, ?2, ?3, ?4, ?5)",
                         rc_bind_summary, rows, n, "writing the summary to", diag);
}

/* one row of the Sobol indices to the insert */
static int rc_bind_sobol(sqlite3_stmt *q, const void *rows, size_t i) {
  const rc_sobol_row *r = &((const rc_sobol_row *)rows)[i];
  const char *text[5] = {r->metric, r->unit, r->kind, r->input, r->spread};
  for (int c = 0; c < 5; c++) sqlite3_bind_text(q, 1 + c, text[c], -1, SQLITE_STATIC);
  sqlite3_bind_int64(q, 6, r->n);
  sqlite3_bind_int64(q, 7, r->used);
  const double v[8] = {r->mean, r->variance, r->S, r->S_lo, r->S_hi, r->ST, r->ST_lo, r->ST_hi};
  for (int c = 0; c < 8; c++) rc_bind_real(q, 8 + c, v[c]);
  return sqlite3_bind_text(q, 16, r->warning, -1, SQLITE_STATIC);
}

rc_status rc_store_put_sobol(rc_store *s, const rc_sobol_row *rows, size_t n, rc_diag *diag) {
  if (!s || !s->db) return rc_diag_fail(diag, RC_ERR_INTERNAL, "sobol indices of a closed store");
  return rc_replace_rows(
      s,
      "BEGIN IMMEDIATE; CREATE TABLE IF NOT EXISTS sobol_indices (\n"
      "  metric TEXT NOT NULL, unit TEXT, kind TEXT NOT NULL, input TEXT, spread TEXT,\n"
      "  n INTEGER, used INTEGER, mean REAL, variance REAL,\n"
      "  S REAL, S_lo REAL, S_hi REAL, ST REAL, ST_lo REAL, ST_hi REAL, warning TEXT);\n"
      "DELETE FROM sobol_indices",
      "INSERT INTO sobol_indices VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, "
      "?10, ?11, ?12, ?13, ?14, ?15, ?16)",
      rc_bind_sobol, rows, n, "writing the Sobol indices to", diag);
}

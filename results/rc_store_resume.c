/* rc_store_resume.c - resuming a run: the database is there, intact and of
 * this run (parameters, seed, plan, N, shard, inputs, columns, keep mode), and
 * its committed samples are a prefix of the run's range. */
#include "results/rc_store.h"
#include "results/rc_store_impl.h"

#include <errno.h>
#include <inttypes.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sqlite3.h>

/* lines of a mismatch message are clipped to this many characters */
#define RC_STORE_CLIP 160

/* a resume refusal: "cannot resume PATH: <why>; ..." */
static rc_status rc_differs(rc_diag *diag, const char *path, const char *fmt, ...)
    RC_PRINTF_(3, 4);

static rc_status rc_differs(rc_diag *diag, const char *path, const char *fmt, ...) {
  char why[sizeof diag->msg];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(why, sizeof why, fmt, ap);
  va_end(ap);
  return rc_diag_fail(diag, RC_ERR_VALUE,
                 "cannot resume %s: %s; resume with the run's own settings, or start a new run "
                 "with another --out",
                 path, why);
}

/* copy the line at t (up to its newline) into buf, clipped; "(end)" past the end */
static void rc_line_copy(const char *t, bool present, char *buf, size_t size) {
  if (!present) {
    snprintf(buf, size, "(end of the dump)");
    return;
  }
  size_t n = strcspn(t, "\n");
  snprintf(buf, size, "%.*s%s", (int)(n < RC_STORE_CLIP ? n : RC_STORE_CLIP), t,
           n > RC_STORE_CLIP ? "..." : "");
}

/* the first line where two dumps differ: its 1-based number and both lines */
static int rc_first_diff(const char *a, const char *b, char *la, char *lb, size_t size) {
  int line = 1;
  bool has_a = *a != '\0', has_b = *b != '\0';
  for (;;) {
    size_t na = strcspn(a, "\n"), nb = strcspn(b, "\n");
    if (has_a != has_b || na != nb || memcmp(a, b, na) != 0 || a[na] != b[na]) break;
    if (!a[na]) break;
    a += na + 1;
    b += nb + 1;
    has_a = *a != '\0';
    has_b = *b != '\0';
    line++;
  }
  rc_line_copy(a, has_a, la, size);
  rc_line_copy(b, has_b, lb, size);
  return line;
}

/* the run row matches meta: parameters, seed, plan, N, shard and its range */
static rc_status rc_compare_run(sqlite3 *db, const char *path, const rc_run_meta *m,
                                rc_diag *diag) {
  rc_status st = RC_OK;
  sqlite3_stmt *q = NULL;
  char seed[24];
  int rc = sqlite3_prepare_v2(db,
                              "SELECT params_dump, seed, plan, n_samples, shard_k, shard_n, "
                              "\"first\", \"end\" FROM run WHERE id = 1",
                              -1, &q, NULL);
  if (rc != SQLITE_OK) goto cleanup;
  rc = sqlite3_step(q);
  if (rc == SQLITE_DONE) {
    st = rc_diag_fail(diag, RC_ERR_IO, "%s is damaged: it holds no run", path);
    goto cleanup;
  }
  if (rc != SQLITE_ROW) goto cleanup;
  rc = SQLITE_OK;

  const char *dump = rc_or_empty((const char *)sqlite3_column_text(q, 0));
  const char *db_seed = rc_or_empty((const char *)sqlite3_column_text(q, 1));
  const char *plan = rc_or_empty((const char *)sqlite3_column_text(q, 2));
  sqlite3_int64 n = sqlite3_column_int64(q, 3);
  int k = sqlite3_column_int(q, 4), kn = sqlite3_column_int(q, 5);
  sqlite3_int64 first = sqlite3_column_int64(q, 6), end = sqlite3_column_int64(q, 7);
  snprintf(seed, sizeof seed, "%" PRIu64, m->seed);

  if (strcmp(dump, m->params_dump) != 0) {
    char la[RC_STORE_CLIP + 8], lb[RC_STORE_CLIP + 8];
    int line = rc_first_diff(dump, m->params_dump, la, lb, sizeof la);
    st = rc_differs(diag, path,
                    "the effective parameters differ (params dump line %d: the database has "
                    "\"%s\", this run \"%s\")",
                    line, la, lb);
  } else if (strcmp(db_seed, seed) != 0) {
    st = rc_differs(diag, path, "the seed differs (the database has %s, this run %s)", db_seed,
                    seed);
  } else if (strcmp(plan, m->plan) != 0) {
    st = rc_differs(diag, path, "the plan differs (the database has %s, this run %s)", plan,
                    m->plan);
  } else if ((uint64_t)n != m->n_samples) {
    st = rc_differs(diag, path,
                    "the sample count N differs (the database has %lld, this run %" PRIu64 ")",
                    (long long)n, m->n_samples);
  } else if (k != m->shard_k || kn != m->shard_n) {
    st = rc_differs(diag, path, "the shard differs (the database has %d/%d, this run %d/%d)", k,
                    kn, m->shard_k, m->shard_n);
  } else if ((uint64_t)first != m->first || (uint64_t)end != m->end) {
    st = rc_differs(diag, path,
                    "the shard's sample range differs (the database has [%lld, %lld), this run "
                    "[%" PRIu64 ", %" PRIu64 "))",
                    (long long)first, (long long)end, m->first, m->end);
  }
cleanup:
  if (rc != SQLITE_OK && st == RC_OK) st = rc_sql_fail(diag, db, rc, "reading", path);
  sqlite3_finalize(q);
  return st;
}

/* "a, b, c" of n keys into buf, clipped */
static void rc_join_keys(char *buf, size_t size, const char *const *keys, int n) {
  size_t used = 0;
  buf[0] = '\0';
  for (int j = 0; j < n && used < size; j++) {
    int w = snprintf(buf + used, size - used, "%s%s", j ? ", " : "", keys[j] ? keys[j] : "?");
    if (w < 0) break;
    used += (size_t)w;
  }
}

/* the inputs table matches meta: count, keys in order, distributions */
static rc_status rc_compare_inputs(sqlite3 *db, const char *path, const rc_run_meta *m,
                                   rc_diag *diag) {
  rc_status st = RC_OK;
  sqlite3_stmt *q = NULL;
  char *key[RC_SPREAD_MAX] = {NULL}, *dist[RC_SPREAD_MAX] = {NULL};
  int n = 0;
  int rc = sqlite3_prepare_v2(db, "SELECT key, dist FROM inputs ORDER BY j", -1, &q, NULL);
  if (rc != SQLITE_OK) goto cleanup;
  while ((rc = sqlite3_step(q)) == SQLITE_ROW) {
    if (n < RC_SPREAD_MAX) {
      const char *k = (const char *)sqlite3_column_text(q, 0);
      const char *d = (const char *)sqlite3_column_text(q, 1);
      key[n] = strdup(rc_or_empty(k));
      dist[n] = strdup(rc_or_empty(d));
      if (!key[n] || !dist[n]) {
        rc = SQLITE_NOMEM;
        goto cleanup;
      }
    }
    n++;
  }
  if (rc != SQLITE_DONE) goto cleanup;
  rc = SQLITE_OK;

  if (n != m->n_inputs) {
    char have[400], want[400];
    rc_join_keys(have, sizeof have, (const char *const *)key, n < RC_SPREAD_MAX ? n : RC_SPREAD_MAX);
    rc_join_keys(want, sizeof want, m->input_key, m->n_inputs);
    st = rc_differs(diag, path,
                    "the sampled inputs differ (the database has %d: %s; this run %d: %s)", n,
                    n ? have : "none", m->n_inputs, m->n_inputs ? want : "none");
    goto cleanup;
  }
  for (int j = 0; j < n; j++) {
    if (strcmp(key[j], m->input_key[j]) != 0) {
      st = rc_differs(diag, path,
                      "the sampled inputs differ (input %d is %s in the database, %s in this run)",
                      j + 1, key[j], m->input_key[j]);
      goto cleanup;
    }
    if (strcmp(dist[j], rc_or_empty(m->input_dist[j])) != 0) {
      st = rc_differs(diag, path,
                      "the distribution of input %s differs (the database has \"%s\", this run "
                      "\"%s\")",
                      key[j], dist[j], rc_or_empty(m->input_dist[j]));
      goto cleanup;
    }
  }
cleanup:
  if (rc != SQLITE_OK && st == RC_OK) st = rc_sql_fail(diag, db, rc, "reading", path);
  sqlite3_finalize(q);
  for (int j = 0; j < RC_SPREAD_MAX; j++) {
    free(key[j]);
    free(dist[j]);
  }
  return st;
}

/* the samples table has exactly the columns this railcal writes */
static rc_status rc_compare_columns(rc_store *s, rc_diag *diag) {
  rc_status st = RC_OK;
  sqlite3_stmt *q = NULL;
  int rc = sqlite3_prepare_v2(s->db, "SELECT * FROM samples", -1, &q, NULL);
  if (rc != SQLITE_OK) goto cleanup;
  int n = sqlite3_column_count(q), want_n = 2 + s->n_inputs + RC_N_METRICS;
  for (int c = 0; c < (n > want_n ? n : want_n); c++) {
    const char *want = c == 0                ? "idx"
                       : c <= s->n_inputs    ? s->input_key[c - 1]
                       : c == s->n_inputs + 1 ? "outcome"
                       : c < want_n          ? rc_store_metric_names[c - s->n_inputs - 2]
                                             : "(none)";
    const char *have = c < n ? sqlite3_column_name(q, c) : "(none)";
    if (!have || strcmp(have, want) != 0) {
      st = rc_diag_fail(diag, RC_ERR_VALUE,
                   "cannot resume %s: its samples table differs from what this railcal writes "
                   "(column %d is %s, expected %s): it was written by another railcal version",
                   s->path, c + 1, have ? have : "?", want);
      goto cleanup;
    }
  }
cleanup:
  if (rc != SQLITE_OK) st = rc_sql_fail(diag, s->db, rc, "reading", s->path);
  sqlite3_finalize(q);
  return st;
}

/* --keep failures: the done table is one range [first, end) of the run and the
 * stored samples lie in it: sets s->n_done */
static rc_status rc_check_done(rc_store *s, rc_diag *diag) {
  sqlite3_stmt *q = NULL;
  rc_status st = RC_OK;
  int rc = sqlite3_prepare_v2(s->db,
                              "SELECT count(*), min(\"first\"), max(\"end\"), (SELECT min(idx) "
                              "FROM samples), (SELECT max(idx) FROM samples) FROM done",
                              -1, &q, NULL);
  if (rc == SQLITE_OK) rc = sqlite3_step(q);
  if (rc != SQLITE_ROW) goto cleanup;
  rc = SQLITE_OK;
  sqlite3_int64 rows = sqlite3_column_int64(q, 0), lo = sqlite3_column_int64(q, 1),
                hi = sqlite3_column_int64(q, 2);
  bool any = sqlite3_column_type(q, 3) != SQLITE_NULL;
  sqlite3_int64 smin = sqlite3_column_int64(q, 3), smax = sqlite3_column_int64(q, 4);
  sqlite3_int64 first = (sqlite3_int64)s->first, end = (sqlite3_int64)s->end;
  if (rows != 1 || lo != first || hi < first || hi > end) {
    st = rc_diag_fail(diag, RC_ERR_VALUE,
                      "cannot resume %s: its committed samples are not one prefix of its run's "
                      "samples [%lld, %lld) (the done table has %lld ranges from %lld to %lld)",
                      s->path, (long long)first, (long long)end, (long long)rows, (long long)lo,
                      (long long)hi);
  } else if (any && (smin < first || smax >= hi)) {
    st = rc_diag_fail(diag, RC_ERR_VALUE,
                      "%s is damaged: it stores samples %lld .. %lld outside its committed "
                      "range [%lld, %lld)",
                      s->path, (long long)smin, (long long)smax, (long long)first, (long long)hi);
  } else {
    s->n_done = (uint64_t)(hi - first);
  }
cleanup:
  if (rc != SQLITE_OK) st = rc_sql_fail(diag, s->db, rc, "reading", s->path);
  sqlite3_finalize(q);
  return st;
}

/* the committed samples are exactly [first, first + count): sets s->n_done */
static rc_status rc_check_prefix(rc_store *s, rc_diag *diag) {
  if (s->keep == RC_KEEP_FAILURES) return rc_check_done(s, diag);
  rc_status st = RC_OK;
  sqlite3_stmt *q = NULL;
  int rc = sqlite3_prepare_v2(s->db, "SELECT count(*), min(idx), max(idx) FROM samples", -1, &q,
                              NULL);
  if (rc != SQLITE_OK) goto cleanup;
  rc = sqlite3_step(q);
  if (rc != SQLITE_ROW) goto cleanup;
  rc = SQLITE_OK;
  sqlite3_int64 count = sqlite3_column_int64(q, 0);
  sqlite3_int64 lo = sqlite3_column_int64(q, 1), hi = sqlite3_column_int64(q, 2);
  sqlite3_int64 first = (sqlite3_int64)s->first, end = (sqlite3_int64)s->end;
  if (count > 0 && (lo != first || hi != first + count - 1 || hi >= end)) {
    st = rc_diag_fail(diag, RC_ERR_VALUE,
                 "cannot resume %s: the database is not a prefix of its run's samples [%lld, "
                 "%lld): it holds %lld samples between %lld and %lld",
                 s->path, (long long)first, (long long)end, (long long)count, (long long)lo,
                 (long long)hi);
    goto cleanup;
  }
  s->n_done = (uint64_t)count;
cleanup:
  if (rc != SQLITE_OK) st = rc_sql_fail(diag, s->db, rc, "reading", s->path);
  sqlite3_finalize(q);
  return st;
}

/* the tables of a results database are all there and every outcome is known */
static rc_status rc_check_contents(sqlite3 *db, const char *path, rc_diag *diag) {
  static const char *const tables[] = {"run", "inputs", "samples", "summary"};
  sqlite3_stmt *q = NULL;
  rc_status st = RC_OK;
  int rc = sqlite3_prepare_v2(db, "SELECT count(*) FROM sqlite_master WHERE type = 'table' AND "
                              "name = ?1", -1, &q, NULL);
  for (size_t t = 0; rc == SQLITE_OK && t < sizeof tables / sizeof tables[0]; t++) {
    sqlite3_bind_text(q, 1, tables[t], -1, SQLITE_STATIC);
    rc = sqlite3_step(q);
    if (rc != SQLITE_ROW) break;
    rc = SQLITE_OK;
    if (sqlite3_column_int(q, 0) != 1) {
      st = rc_diag_fail(diag, RC_ERR_IO,
                   "%s is damaged: its %s table is missing; start the sweep again into a new "
                   "--out",
                   path, tables[t]);
      goto cleanup;
    }
    sqlite3_reset(q);
  }
  if (rc != SQLITE_OK) goto cleanup;
  sqlite3_finalize(q);
  q = NULL;
  /* SELECT idx, outcome FROM samples WHERE outcome NOT IN ('NONE', ...) LIMIT 1 */
  sqlite3_str *b = sqlite3_str_new(db);
  sqlite3_str_appendall(b, "SELECT idx, outcome FROM samples WHERE outcome IS NULL OR outcome "
                           "NOT IN (");
  for (int o = 1; o < RC_OUTCOME_COUNT_; o++)
    sqlite3_str_appendf(b, "%s%Q", o > 1 ? ", " : "", rc_outcome_names[o]);
  sqlite3_str_appendall(b, ") LIMIT 1");
  char *sql = sqlite3_str_finish(b);
  if (!sql) {
    rc = SQLITE_NOMEM;
    goto cleanup;
  }
  rc = sqlite3_prepare_v2(db, sql, -1, &q, NULL);
  sqlite3_free(sql);
  if (rc != SQLITE_OK) goto cleanup;
  rc = sqlite3_step(q);
  if (rc == SQLITE_ROW) {
    const char *oc = (const char *)sqlite3_column_text(q, 1);
    st = rc_diag_fail(diag, RC_ERR_IO,
                 "%s is damaged: sample %lld has the unknown outcome \"%s\"; start the sweep "
                 "again into a new --out",
                 path, (long long)sqlite3_column_int64(q, 0), oc ? oc : "NULL");
    rc = SQLITE_OK;
    goto cleanup;
  }
  if (rc == SQLITE_DONE) rc = SQLITE_OK;
cleanup:
  if (rc != SQLITE_OK && st == RC_OK) st = rc_sql_fail(diag, db, rc, "checking", path);
  sqlite3_finalize(q);
  return st;
}

rc_status rc_store_resume_exists(const char *path, rc_diag *diag) {
  struct stat sb;
  if (lstat(path, &sb) == 0 || errno != ENOENT) return RC_OK;
  return rc_diag_fail(diag, RC_ERR_IO,
                      "cannot resume %s: there is no such file, so nothing was started; the "
                      "same command without --resume starts it",
                      path);
}

rc_status rc_store_resume(const char *path, const rc_run_meta *meta, rc_store **out,
                          uint64_t *n_done, rc_diag *diag) {
  rc_status st = RC_OK;
  rc_store *s = NULL;
  int rc = SQLITE_OK;

  *out = NULL;
  if (n_done) *n_done = 0;
  st = rc_store_resume_exists(path, diag);
  if (st != RC_OK) return st;
  st = rc_meta_check(meta, diag);
  if (st != RC_OK) goto cleanup;
  st = rc_store_new(path, meta, &s, diag);
  if (st != RC_OK) goto cleanup;
  st = rc_store_open_db(path, false, true, false, &s->db, diag);
  if (st != RC_OK) goto cleanup;
  /* one writer at a time, refused at once with the holder's pid */
  st = rc_lock_take(path, &s->lock_fd, diag);
  if (st != RC_OK) goto cleanup;
  /* damage is refused now, not after the remaining samples are computed */
  st = rc_check_contents(s->db, path, diag);
  if (st != RC_OK) goto cleanup;

  /* compare and take over the run in one write transaction */
  rc = sqlite3_exec(s->db, "BEGIN IMMEDIATE", NULL, NULL, NULL);
  if (rc != SQLITE_OK) goto cleanup;
  st = rc_compare_run(s->db, path, meta, diag);
  if (st != RC_OK) goto cleanup;
  st = rc_compare_inputs(s->db, path, meta, diag);
  if (st != RC_OK) goto cleanup;
  st = rc_compare_columns(s, diag);
  if (st != RC_OK) goto cleanup;
  rc_keep_mode db_keep = rc_store_db_keep(s->db);
  if (db_keep != meta->keep) {
    st = rc_differs(diag, path, "the keep mode differs (the database has --keep %s, this run --keep %s)",
                    rc_keep_name(db_keep), rc_keep_name(meta->keep));
    goto cleanup;
  }
  st = rc_check_prefix(s, diag);
  if (st != RC_OK) goto cleanup;
  if (s->keep == RC_KEEP_FAILURES) {
    rc_tally *t = NULL;
    st = rc_store_load_tally(s->db, path, &t, diag);
    if (st != RC_OK) goto cleanup;
    rc_tally_free(s->tally);
    s->tally = t;
    rc_tally_copy(s->next, t);
  }
  rc = sqlite3_exec(s->db, "UPDATE run SET status = 'running', end_time = NULL WHERE id = 1",
                    NULL, NULL, NULL);
  if (rc != SQLITE_OK) goto cleanup;
  rc = sqlite3_exec(s->db, "COMMIT", NULL, NULL, NULL);
  if (rc != SQLITE_OK) goto cleanup;
  st = rc_prepare(s, diag);
  if (st != RC_OK) goto cleanup;
  if (n_done) *n_done = s->n_done;
cleanup:
  if (rc != SQLITE_OK && st == RC_OK)
    st = rc_sql_fail(diag, s ? s->db : NULL, rc, "resuming", path);
  if (st != RC_OK) {
    if (s) rc_rollback(s->db);
    rc_store_close(s);
    s = NULL;
  }
  *out = s;
  return st;
}

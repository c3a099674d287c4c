/* rc_merge.c - the merge of shard databases: reading and checking the inputs,
 * writing the merged database, and the study's parameters for its summary. */
#include "results/rc_merge.h"
#include "results/rc_run_study.h"
#include "results/rc_study_lines.h"
#include "results/rc_store_impl.h"

#include <errno.h>
#include <inttypes.h>
#include <limits.h>
#include <math.h>
#include <sqlite3.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* a write of the merged database that failed: a full disk or an I/O error is
 * exit 1 (RC_ERR_WRITE), with the system's error text */
static rc_status rc_merge_write_fail(rc_diag *diag, sqlite3 *db, int rc, const char *out_path) {
  int code = rc & 0xff;
  bool write = code == SQLITE_FULL || code == SQLITE_IOERR;
  const char *os = write ? rc_store_write_cause(db, out_path) : "";
  return rc_diag_fail(diag, write ? RC_ERR_WRITE : RC_ERR_IO,
                      "%s while writing the merged database %s: %s%s%s%s",
                      code == SQLITE_FULL ? "disk full" : "error", out_path, sqlite3_errmsg(db),
                      os[0] ? " (" : "", os, os[0] ? ")" : "");
}

/* rows copied per transaction of the merged file */
#define RC_MERGE_TX_ROWS 65536
/* a line of a differing parameter dump is clipped to this many characters */
#define RC_MERGE_CLIP 120

/* ---- the inputs ---- */

typedef struct rc_merge_in {
  char *path;
  sqlite3 *db;
  /* the run row */
  char *version, *build_flags, *param_file, *param_text, *params_dump, *overrides;
  char *seed, *plan, *status, *start_time, *fingerprint;
  bool has_sigma_x;
  double sigma_x;
  int64_t n_samples, first, end;
  int shard_k, shard_n;
  int n_inputs;
  char *key[RC_SPREAD_MAX], *dist[RC_SPREAD_MAX], *unit[RC_SPREAD_MAX];
  char *columns;            /* the samples table's column names, comma-separated */
  int n_columns;
  int64_t count;            /* committed samples: [first, first + count) */
  char fp[RC_FINGERPRINT_SIZE];
  rc_keep_mode keep;
  rc_tally *tally;          /* --keep failures */
} rc_merge_in;

struct rc_merge {
  int n;
  rc_merge_in *in;
  int *order;               /* inputs by first sample */
  bool partial;
  uint64_t n_present;
  int n_missing;
  char missing[768];        /* the missing ranges, as text */
  rc_rows_fn progress;      /* rc_merge_set_progress (NULL: none) */
  void *progress_user;
  uint64_t rows_done, rows_total; /* of the copy, for progress */
  const volatile sig_atomic_t *stop; /* rc_merge_set_stop (NULL: none) */
  /* the merged file from its creation until rc_merge_free or rc_merge_remove:
   * its connection holds the writer's lock for the whole merge (rows, then the
   * summary pass, which shares it), so no other writer, nor a reader without
   * write access, comes between */
  rc_store *out;
};

void rc_merge_set_progress(rc_merge *m, rc_rows_fn fn, void *user) {
  m->progress = fn;
  m->progress_user = user;
}

void rc_merge_set_stop(rc_merge *m, const volatile sig_atomic_t *stop) { m->stop = stop; }

/* a stop was asked for (Ctrl-C, kill) */
static bool rc_merge_stopped(const rc_merge *m) { return m->stop && *m->stop; }

/* an input's stored rows (for a progress line; 0 when they cannot be counted) */
static uint64_t rc_merge_rows(const rc_merge_in *in) {
  sqlite3_stmt *q = NULL;
  uint64_t n = 0;
  if (sqlite3_prepare_v2(in->db, "SELECT count(*) FROM samples", -1, &q, NULL) == SQLITE_OK &&
      sqlite3_step(q) == SQLITE_ROW)
    n = (uint64_t)sqlite3_column_int64(q, 0);
  sqlite3_finalize(q);
  return n;
}

static char *rc_mdup(const unsigned char *t) {
  return t ? strdup((const char *)t) : NULL;
}

static const char *rc_mstr(const char *t) {
  return t ? t : "";
}

static void rc_merge_in_free(rc_merge_in *in) {
  char **strs[] = {&in->path, &in->version, &in->build_flags, &in->param_file,
                   &in->param_text, &in->params_dump, &in->overrides, &in->seed,
                   &in->plan, &in->status, &in->start_time, &in->fingerprint, &in->columns};
  for (size_t i = 0; i < sizeof strs / sizeof strs[0]; i++) free(*strs[i]);
  for (int j = 0; j < RC_SPREAD_MAX; j++) {
    free(in->key[j]);
    free(in->dist[j]);
    free(in->unit[j]);
  }
  sqlite3_close(in->db);
  rc_tally_free(in->tally);
  memset(in, 0, sizeof *in);
}

void rc_merge_free(rc_merge *m) {
  if (!m) return;
  rc_store_close(m->out);
  for (int i = 0; i < m->n; i++) rc_merge_in_free(&m->in[i]);
  free(m->in);
  free(m->order);
  free(m);
}

/* an SQLite error while reading an input: a damaged file says so */
static rc_status rc_read_fail(rc_diag *diag, const rc_merge_in *in, int rc) {
  if ((rc & 0xff) == SQLITE_NOMEM) return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory reading %s", in->path);
  if ((rc & 0xff) == SQLITE_CORRUPT || (rc & 0xff) == SQLITE_NOTADB)
    return rc_diag_fail(diag, RC_ERR_IO, "%s is damaged (SQLite: %s); nothing was written", in->path,
                    sqlite3_errmsg(in->db));
  return rc_diag_fail(diag, RC_ERR_IO, "cannot read %s: %s; nothing was written", in->path,
                  sqlite3_errmsg(in->db));
}

/* the file is intact: PRAGMA quick_check says ok */
static rc_status rc_check_intact(rc_merge_in *in, rc_diag *diag) {
  sqlite3_stmt *q = NULL;
  int rc = sqlite3_prepare_v2(in->db, "PRAGMA quick_check(1)", -1, &q, NULL);
  if (rc == SQLITE_OK) rc = sqlite3_step(q);
  rc_status st = RC_OK;
  if (rc == SQLITE_ROW) {
    const char *r = (const char *)sqlite3_column_text(q, 0);
    if (!r || strcmp(r, "ok") != 0)
      st = rc_diag_fail(diag, RC_ERR_IO, "%s is damaged (SQLite quick_check: %.300s); nothing was written",
                    in->path, r ? r : "?");
  } else {
    st = rc_read_fail(diag, in, rc);
  }
  sqlite3_finalize(q);
  return st;
}

/* the run row, by column name (files without a fingerprint column have none) */
static rc_status rc_read_run_row(rc_merge_in *in, rc_diag *diag) {
  sqlite3_stmt *q = NULL;
  int rc = sqlite3_prepare_v2(in->db, "SELECT * FROM run WHERE id = 1", -1, &q, NULL);
  if (rc == SQLITE_OK) rc = sqlite3_step(q);
  if (rc == SQLITE_DONE) {
    sqlite3_finalize(q);
    return rc_diag_fail(diag, RC_ERR_IO, "%s is damaged: it holds no run; nothing was written",
                    in->path);
  }
  if (rc != SQLITE_ROW) {
    rc_status st = rc_read_fail(diag, in, rc);
    sqlite3_finalize(q);
    return st;
  }
  bool seen_n = false, seen_range = false;
  for (int c = 0; c < sqlite3_column_count(q); c++) {
    const char *name = sqlite3_column_name(q, c);
    const unsigned char *t = sqlite3_column_text(q, c);
    if (!strcmp(name, "version")) in->version = rc_mdup(t);
    else if (!strcmp(name, "build_flags")) in->build_flags = rc_mdup(t);
    else if (!strcmp(name, "param_file")) in->param_file = rc_mdup(t);
    else if (!strcmp(name, "param_text")) in->param_text = rc_mdup(t);
    else if (!strcmp(name, "params_dump")) in->params_dump = rc_mdup(t);
    else if (!strcmp(name, "overrides")) in->overrides = rc_mdup(t);
    else if (!strcmp(name, "seed")) in->seed = rc_mdup(t);
    else if (!strcmp(name, "plan")) in->plan = rc_mdup(t);
    else if (!strcmp(name, "status")) in->status = rc_mdup(t);
    else if (!strcmp(name, "start_time")) in->start_time = rc_mdup(t);
    else if (!strcmp(name, "fingerprint")) in->fingerprint = rc_mdup(t);
    else if (!strcmp(name, "n_samples")) { in->n_samples = sqlite3_column_int64(q, c); seen_n = true; }
    else if (!strcmp(name, "shard_k")) in->shard_k = sqlite3_column_int(q, c);
    else if (!strcmp(name, "shard_n")) in->shard_n = sqlite3_column_int(q, c);
    else if (!strcmp(name, "first")) in->first = sqlite3_column_int64(q, c);
    else if (!strcmp(name, "end")) { in->end = sqlite3_column_int64(q, c); seen_range = true; }
    else if (!strcmp(name, "sigma_x")) {
      in->has_sigma_x = sqlite3_column_type(q, c) != SQLITE_NULL;
      in->sigma_x = sqlite3_column_double(q, c);
    }
  }
  sqlite3_finalize(q);
  if (!in->params_dump || !in->seed || !in->plan || !seen_n || !seen_range)
    return rc_diag_fail(diag, RC_ERR_IO,
                    "%s is damaged: its run row lacks the effective parameters, seed, plan, N or "
                    "range; nothing was written",
                    in->path);
  if (in->n_samples < 0 || in->first < 0 || in->first > in->end || in->end > in->n_samples)
    return rc_diag_fail(diag, RC_ERR_IO,
                    "%s is damaged: its run row says samples [%" PRId64 ", %" PRId64
                    ") of N = %" PRId64 "; nothing was written",
                    in->path, in->first, in->end, in->n_samples);
  return RC_OK;
}

static rc_status rc_read_inputs(rc_merge_in *in, rc_diag *diag) {
  sqlite3_stmt *q = NULL;
  int rc = sqlite3_prepare_v2(in->db, "SELECT key, dist, unit FROM inputs ORDER BY j", -1, &q, NULL);
  if (rc != SQLITE_OK) return rc_read_fail(diag, in, rc);
  while ((rc = sqlite3_step(q)) == SQLITE_ROW) {
    if (in->n_inputs >= RC_SPREAD_MAX) {
      sqlite3_finalize(q);
      return rc_diag_fail(diag, RC_ERR_IO, "%s is damaged: more than %d sampled inputs", in->path,
                      RC_SPREAD_MAX);
    }
    int j = in->n_inputs++;
    in->key[j] = rc_mdup(sqlite3_column_text(q, 0));
    in->dist[j] = rc_mdup(sqlite3_column_text(q, 1));
    in->unit[j] = rc_mdup(sqlite3_column_text(q, 2));
    if (!in->key[j]) {
      sqlite3_finalize(q);
      return rc_diag_fail(diag, RC_ERR_IO, "%s is damaged: sampled input %d has no key", in->path, j + 1);
    }
  }
  rc_status st = rc == SQLITE_DONE ? RC_OK : rc_read_fail(diag, in, rc);
  sqlite3_finalize(q);
  return st;
}

/* the three integers of the one row of sql */
static rc_status rc_read_three(const rc_merge_in *in, const char *sql, int64_t v[3],
                               rc_diag *diag) {
  sqlite3_stmt *q = NULL;
  int rc = sqlite3_prepare_v2(in->db, sql, -1, &q, NULL);
  if (rc == SQLITE_OK) rc = sqlite3_step(q);
  rc_status st = rc == SQLITE_ROW ? RC_OK : rc_read_fail(diag, in, rc);
  for (int k = 0; k < 3 && st == RC_OK; k++) v[k] = sqlite3_column_int64(q, k);
  sqlite3_finalize(q);
  return st;
}

/* the samples table: its columns and its committed prefix of [first, end) */
static rc_status rc_read_samples(rc_merge_in *in, rc_diag *diag) {
  sqlite3_stmt *q = NULL;
  int rc = sqlite3_prepare_v2(in->db, "SELECT * FROM samples LIMIT 0", -1, &q, NULL);
  if (rc != SQLITE_OK) return rc_read_fail(diag, in, rc);
  sqlite3_str *b = sqlite3_str_new(NULL);
  in->n_columns = sqlite3_column_count(q);
  for (int c = 0; c < in->n_columns; c++)
    sqlite3_str_appendf(b, "%s%s", c ? "," : "", sqlite3_column_name(q, c));
  sqlite3_finalize(q);
  in->columns = strdup(rc_mstr(sqlite3_str_value(b)));
  sqlite3_free(sqlite3_str_finish(b));
  if (!in->columns) return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory reading %s", in->path);

  int64_t v[3];
  rc_status st = rc_read_three(in, "SELECT count(*), min(idx), max(idx) FROM samples", v, diag);
  if (st != RC_OK) return st;
  int64_t count = v[0], lo = v[1], hi = v[2];
  if (in->keep != RC_KEEP_FAILURES && count > 0 &&
      (lo != in->first || hi != in->first + count - 1 || hi >= in->end))
    return rc_diag_fail(diag, RC_ERR_IO,
                    "%s is damaged: it holds %" PRId64 " samples between %" PRId64 " and %" PRId64
                    ", not a prefix of its shard's samples [%" PRId64 ", %" PRId64
                    ") (a --partial merge with a gap is no merge input: merge the shards' own "
                    "databases); nothing was written",
                    in->path, count, lo, hi, in->first, in->end);
  in->count = count;
  if (in->keep != RC_KEEP_FAILURES) return RC_OK;
  /* --keep failures: the committed range is the done table's, the rows lie in it */
  st = rc_read_three(in, "SELECT count(*), min(\"first\"), max(\"end\") FROM done", v, diag);
  if (st != RC_OK) return st;
  int64_t rows = v[0], dlo = v[1], dhi = v[2];
  if (rows != 1 || dlo != in->first || dhi < dlo || dhi > in->end ||
      (count > 0 && (lo < dlo || hi >= dhi)))
    return rc_diag_fail(diag, RC_ERR_IO,
                        "%s is damaged: its committed samples (%" PRId64 " ranges in [%" PRId64
                        ", %" PRId64 ")) are not a prefix of its shard's samples [%" PRId64
                        ", %" PRId64 ") holding its %" PRId64 " stored rows (a --partial merge "
                        "with a gap is no merge input: merge the shards' own databases); "
                        "nothing was written",
                        in->path, rows, dlo, dhi, in->first, in->end, count);
  in->count = dhi - dlo;
  return rc_store_load_tally(in->db, in->path, &in->tally, diag);
}

/* open one input read-only and read all it says */
static rc_status rc_merge_read(rc_merge_in *in, const char *path, rc_diag *diag) {
  if (!(in->path = strdup(path))) return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory");
  rc_status st = rc_store_open_db(path, false, false, false, &in->db, diag);
  if (st != RC_OK) {
    /* the opener's message names the file; add that nothing happened */
    size_t len = strlen(diag->msg);
    snprintf(diag->msg + len, sizeof diag->msg - len, "; nothing was written");
    return st;
  }
  st = rc_check_intact(in, diag);
  if (st != RC_OK) return st;
  if (!rc_db_has_table(in->db, "run") || !rc_db_has_table(in->db, "inputs") ||
      !rc_db_has_table(in->db, "samples"))
    return rc_diag_fail(diag, RC_ERR_IO,
                    "%s is not a sweep's results database (it lacks the run, inputs or samples "
                    "table: a tuning database?); nothing was written",
                    path);
  st = rc_read_run_row(in, diag);
  in->keep = rc_store_db_keep(in->db);
  if (st == RC_OK) st = rc_read_inputs(in, diag);
  if (st == RC_OK) st = rc_read_samples(in, diag);
  if (st != RC_OK) return st;
  rc_fingerprint(in->params_dump, in->seed, in->plan, (uint64_t)in->n_samples, in->n_inputs,
                 (const char *const *)in->key, (const char *const *)in->dist, in->fp);
  rc_fingerprint_keep(in->fp, in->keep);
  if (in->fingerprint && strcmp(in->fingerprint, in->fp) != 0)
    return rc_diag_fail(diag, RC_ERR_IO,
                    "%s is damaged: its run row (fingerprint %s) does not match the fingerprint "
                    "stored with it (%s); nothing was written",
                    path, in->fp, in->fingerprint);
  return RC_OK;
}

/* the first line where two texts differ, both lines clipped */
static int rc_diff_line(const char *a, const char *b, char *la, char *lb, size_t size) {
  int line = 1;
  for (;;) {
    size_t na = strcspn(a, "\n"), nb = strcspn(b, "\n");
    if (na != nb || memcmp(a, b, na) != 0 || !a[na] || !b[nb]) {
      snprintf(la, size, "%.*s", (int)(na < RC_MERGE_CLIP ? na : RC_MERGE_CLIP), a);
      snprintf(lb, size, "%.*s", (int)(nb < RC_MERGE_CLIP ? nb : RC_MERGE_CLIP), b);
      if (!*a) snprintf(la, size, "(end)");
      if (!*b) snprintf(lb, size, "(end)");
      return line;
    }
    a += na + 1;
    b += nb + 1;
    line++;
  }
}

/* the input is a drive-cycle study's (`railcal cycle`: its first input is the vehicle) */
static bool rc_in_is_cycle(const rc_merge_in *in) {
  return in->n_inputs > 0 && !strcmp(in->key[0], RC_MERGE_CYCLE_KEY);
}

/* the failure sets or strata of a and b differ: why says how */
static bool rc_study_lines_differ(const rc_merge_in *a, const rc_merge_in *b, char *why,
                                  size_t size) {
  static const char *const what[RC_STUDY_KEYS] = {"failure set (--failures) differs",
                                                  "strata (--strata, --neyman) differ"};
  for (int i = 0; i < RC_STUDY_KEYS; i++) {
    char la[RC_MERGE_CLIP + 8], lb[RC_MERGE_CLIP + 8];
    rc_study_line(a->params_dump, (rc_study_key)i, la, sizeof la);
    rc_study_line(b->params_dump, (rc_study_key)i, lb, sizeof lb);
    if (strcmp(la, lb) == 0) continue;
    snprintf(why, size, "the %s (%s: %s, %s: %s)", what[i], a->path,
             la[0] ? la : "the default", b->path, lb[0] ? lb : "the default");
    return true;
  }
  return false;
}

/* input b is of the study of a, or the message says what differs */
static rc_status rc_same_study(const rc_merge_in *a, const rc_merge_in *b, rc_diag *diag) {
  char why[700];
  why[0] = '\0';
  if (rc_in_is_cycle(a) != rc_in_is_cycle(b)) {
    const rc_merge_in *c = rc_in_is_cycle(a) ? a : b, *w = c == a ? b : a;
    return rc_diag_fail(diag, RC_ERR_VALUE,
                        "%s is a drive-cycle study's database (railcal cycle) and %s a sweep's "
                        "(railcal batch): merge only the shards of one study; nothing was "
                        "written",
                        c->path, w->path);
  }
  if (rc_study_lines_differ(a, b, why, sizeof why)) {
  } else if (strcmp(a->params_dump, b->params_dump) != 0) {
    char la[RC_MERGE_CLIP + 8], lb[RC_MERGE_CLIP + 8];
    int line = rc_diff_line(a->params_dump, b->params_dump, la, lb, sizeof la);
    snprintf(why, sizeof why, "the effective parameters differ (params dump line %d: \"%s\" in %s, \"%s\" in %s)",
             line, la, a->path, lb, b->path);
  } else if (strcmp(a->seed, b->seed) != 0) {
    snprintf(why, sizeof why, "the seed differs (%s: %s, %s: %s)", a->path, a->seed, b->path, b->seed);
  } else if (strcmp(a->plan, b->plan) != 0) {
    snprintf(why, sizeof why, "the plan differs (%s: %s, %s: %s)", a->path, a->plan, b->path, b->plan);
  } else if (a->n_samples != b->n_samples) {
    snprintf(why, sizeof why, "the sample count N differs (%s: %" PRId64 ", %s: %" PRId64 ")",
             a->path, a->n_samples, b->path, b->n_samples);
  } else if (a->n_inputs != b->n_inputs) {
    snprintf(why, sizeof why, "the number of sampled inputs differs (%s: %d, %s: %d)", a->path,
             a->n_inputs, b->path, b->n_inputs);
  } else {
    for (int j = 0; j < a->n_inputs && !why[0]; j++) {
      if (strcmp(a->key[j], b->key[j]) != 0)
        snprintf(why, sizeof why, "sampled input %d differs (%s: %s, %s: %s)", j + 1, a->path,
                 a->key[j], b->path, b->key[j]);
      else if (strcmp(rc_mstr(a->dist[j]), rc_mstr(b->dist[j])) != 0)
        snprintf(why, sizeof why, "the spread of %s differs (%s: \"%s\", %s: \"%s\")", a->key[j],
                 a->path, rc_mstr(a->dist[j]), b->path, rc_mstr(b->dist[j]));
    }
  }
  if (!why[0] && a->keep != b->keep)
    snprintf(why, sizeof why, "the keep mode differs (%s: --keep %s, %s: --keep %s)", a->path,
             rc_keep_name(a->keep), b->path, rc_keep_name(b->keep));
  if (!why[0] && a->keep == RC_KEEP_FAILURES) {
    for (int j = 0; j < a->n_inputs && !why[0]; j++)
      if (a->tally->lo[j] != b->tally->lo[j] || a->tally->hi[j] != b->tally->hi[j])
        snprintf(why, sizeof why, "the tally bins of %s differ (%s: [%.17g, %.17g], %s: [%.17g, %.17g])",
                 a->key[j], a->path, a->tally->lo[j], a->tally->hi[j], b->path, b->tally->lo[j],
                 b->tally->hi[j]);
  }
  if (!why[0] && strcmp(a->columns, b->columns) != 0)
    snprintf(why, sizeof why, "the samples tables have other columns (written by other railcal "
             "versions: %s and %s)", rc_mstr(a->version), rc_mstr(b->version));
  if (!why[0]) return RC_OK;
  return rc_diag_fail(diag, RC_ERR_VALUE,
                  "%s is not from the same study as %s (fingerprints %s and %s): %s; merge only "
                  "the shards of one sweep; nothing was written",
                  b->path, a->path, b->fp, a->fp, why);
}

static const rc_merge *rc_sort_ctx;

static int rc_by_first(const void *pa, const void *pb) {
  const rc_merge_in *a = &rc_sort_ctx->in[*(const int *)pa], *b = &rc_sort_ctx->in[*(const int *)pb];
  if (a->first != b->first) return a->first < b->first ? -1 : 1;
  if (a->count != b->count) return a->count > b->count ? -1 : 1;
  return *(const int *)pa - *(const int *)pb;
}

/* append a missing range [lo, hi) to the text, naming the input that should hold it */
static void rc_note_missing(rc_merge *m, int64_t lo, int64_t hi) {
  size_t used = strlen(m->missing);
  m->n_missing++;
  if (used + 200 > sizeof m->missing) {
    if (!strstr(m->missing, ", ..."))
      snprintf(m->missing + used, sizeof m->missing - used, ", ...");
    return;
  }
  const rc_merge_in *owner = NULL;
  for (int i = 0; i < m->n; i++)
    if (m->in[i].first <= lo && lo < m->in[i].end) owner = &m->in[i];
  char who[160];
  if (owner)
    snprintf(who, sizeof who, " (shard %d/%d in %s stopped at %" PRId64 ", status %s)",
             owner->shard_k, owner->shard_n, owner->path, owner->first + owner->count,
             rc_mstr(owner->status));
  else
    snprintf(who, sizeof who, " (no input covers it)");
  snprintf(m->missing + used, sizeof m->missing - used, "%s[%" PRId64 ", %" PRId64 ")%s",
           m->n_missing > 1 ? ", " : "", lo, hi, who);
}

rc_status rc_merge_open(const char *const *paths, int n, bool partial, rc_merge **out,
                        rc_diag *diag) {
  rc_status st = RC_OK;
  *out = NULL;
  if (n < 1) return rc_diag_fail(diag, RC_ERR_USAGE, "no databases to merge");
  rc_merge *m = calloc(1, sizeof *m);
  if (!m || !(m->in = calloc((size_t)n, sizeof *m->in)) ||
      !(m->order = calloc((size_t)n, sizeof *m->order))) {
    rc_merge_free(m);
    return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory for %d databases", n);
  }
  m->n = n;
  m->partial = partial;
  for (int i = 0; i < n && st == RC_OK; i++) {
    st = rc_merge_read(&m->in[i], paths[i], diag);
    if (st != RC_OK) break;
    /* the same file twice */
    struct stat si, sj;
    for (int j = 0; j < i && st == RC_OK; j++)
      if (stat(paths[i], &si) == 0 && stat(paths[j], &sj) == 0 && si.st_dev == sj.st_dev &&
          si.st_ino == sj.st_ino)
        st = rc_diag_fail(diag, RC_ERR_VALUE,
                      "the same database is given twice (as %s and %s); nothing was written",
                      paths[j], paths[i]);
    if (st == RC_OK && i > 0) st = rc_same_study(&m->in[0], &m->in[i], diag);
    for (int j = 0; j < i && st == RC_OK; j++) {
      const rc_merge_in *a = &m->in[j], *b = &m->in[i];
      if (a->shard_k == b->shard_k && a->shard_n == b->shard_n && a->first == b->first &&
          a->end == b->end)
        st = rc_diag_fail(diag, RC_ERR_VALUE,
                      "%s and %s are the same shard %d/%d (samples [%" PRId64 ", %" PRId64
                      ")): each sample may come from one shard only; nothing was written",
                      a->path, b->path, a->shard_k, a->shard_n, a->first, a->end);
    }
  }
  if (st != RC_OK) goto done;

  /* no sample in two inputs; the gaps of [0, N) */
  for (int i = 0; i < n; i++) m->order[i] = i;
  rc_sort_ctx = m;
  qsort(m->order, (size_t)n, sizeof *m->order, rc_by_first);
  int64_t covered = 0, N = m->in[0].n_samples;
  const rc_merge_in *prev = NULL;
  for (int k = 0; k < n; k++) {
    const rc_merge_in *in = &m->in[m->order[k]];
    if (in->count == 0) continue;
    int64_t lo = in->first, hi = in->first + in->count;
    if (prev && lo < covered) {
      st = rc_diag_fail(diag, RC_ERR_VALUE,
                    "samples [%" PRId64 ", %" PRId64 ") are in both %s (shard %d/%d) and %s "
                    "(shard %d/%d): each sample may come from one shard only; nothing was written",
                    lo, covered < hi ? covered : hi, prev->path, prev->shard_k, prev->shard_n,
                    in->path, in->shard_k, in->shard_n);
      goto done;
    }
    if (lo > covered) rc_note_missing(m, covered, lo);
    covered = hi;
    prev = in;
    m->n_present += (uint64_t)in->count;
  }
  if (covered < N) rc_note_missing(m, covered, N);
  if (m->n_missing && !partial)
    st = rc_diag_fail(diag, RC_ERR_VALUE,
                  "the shards are incomplete: %" PRIu64 " of %" PRId64 " %s; missing %s; run "
                  "or resume the missing shards%s; nothing was written",
                  m->n_present, N, rc_in_is_cycle(&m->in[0]) ? "events" : "samples", m->missing,
                  rc_in_is_cycle(&m->in[0]) ? "" : ", or merge what is there with --partial");
done:
  if (st != RC_OK) {
    rc_merge_free(m);
    m = NULL;
  }
  *out = m;
  return st;
}

void rc_merge_get_info(const rc_merge *m, rc_merge_info *info) {
  const rc_merge_in *a = &m->in[0];
  memset(info, 0, sizeof *info);
  info->n_files = m->n;
  info->n_samples = (uint64_t)a->n_samples;
  info->n_present = m->n_present;
  info->n_missing = m->n_missing;
  info->param_file = a->param_file;
  info->overrides = a->overrides;
  info->params_dump = a->params_dump;
  info->seed = a->seed;
  info->plan = a->plan;
  info->n_inputs = a->n_inputs;
  for (int j = 0; j < a->n_inputs; j++) {
    info->input_key[j] = a->key[j];
    info->input_dist[j] = a->dist[j];
  }
  memcpy(info->fingerprint, a->fp, sizeof info->fingerprint);
  info->keep = a->keep;
}

void rc_merge_missing_text(const rc_merge *m, char *buf, size_t size) {
  snprintf(buf, size, "%s", m->missing);
}

/* ---- writing ---- */

/* copy every sample of one input into the merged file, in index order */
static rc_status rc_copy_samples(sqlite3 *db, const char *out_path, rc_merge *m,
                                 const rc_merge_in *in, rc_diag *diag) {
  rc_status st = RC_OK;
  sqlite3_stmt *sel = NULL, *ins = NULL;
  int rc = sqlite3_prepare_v2(in->db, "SELECT * FROM samples ORDER BY idx", -1, &sel, NULL);
  if (rc != SQLITE_OK) {
    st = rc_read_fail(diag, in, rc);
    goto cleanup;
  }
  sqlite3_str *b = sqlite3_str_new(db);
  sqlite3_str_appendall(b, "INSERT INTO samples VALUES (?");
  for (int c = 1; c < in->n_columns; c++) sqlite3_str_appendall(b, ", ?");
  sqlite3_str_appendall(b, ")");
  char *sql = sqlite3_str_finish(b);
  rc = sql ? sqlite3_prepare_v2(db, sql, -1, &ins, NULL) : SQLITE_NOMEM;
  sqlite3_free(sql);
  if (rc != SQLITE_OK) goto write_fail;
  long rows = 0;
  rc = sqlite3_exec(db, "BEGIN IMMEDIATE", NULL, NULL, NULL);
  /* a stop ends the copy at the next row (the file is removed after) */
  while (rc == SQLITE_OK && !rc_merge_stopped(m)) {
    int r = sqlite3_step(sel);
    if (r == SQLITE_DONE) break;
    if (r != SQLITE_ROW) {
      st = rc_read_fail(diag, in, r);
      goto cleanup;
    }
    /* the values as stored: bit for bit */
    for (int c = 0; c < in->n_columns && rc == SQLITE_OK; c++)
      rc = sqlite3_bind_value(ins, c + 1, sqlite3_column_value(sel, c));
    if (rc != SQLITE_OK) break;
    rc = sqlite3_step(ins);
    if (rc != SQLITE_DONE) break;
    rc = sqlite3_reset(ins);
    if (rc == SQLITE_OK && ++rows % RC_MERGE_TX_ROWS == 0)
      rc = sqlite3_exec(db, "COMMIT; BEGIN IMMEDIATE", NULL, NULL, NULL);
    if (m->progress && ++m->rows_done % 4096 == 0)
      m->progress(m->progress_user, m->rows_done,
                  m->rows_total > m->rows_done ? m->rows_total : m->rows_done);
  }
  if (rc == SQLITE_OK) rc = sqlite3_exec(db, "COMMIT", NULL, NULL, NULL);
write_fail:
  if (rc != SQLITE_OK)
    st = rc_merge_write_fail(diag, db, rc, out_path);
cleanup:
  if (!sqlite3_get_autocommit(db)) sqlite3_exec(db, "ROLLBACK", NULL, NULL, NULL);
  sqlite3_finalize(sel);
  sqlite3_finalize(ins);
  return st;
}

/* --keep failures: the sum of the inputs' tallies and their committed ranges,
 * joined where they touch (so that the merge of all shards is [0, N) like one run) */
static rc_status rc_merge_tally(rc_merge *m, sqlite3 *db, const char *out_path, rc_diag *diag) {
  const rc_merge_in *a = &m->in[0];
  rc_tally *sum = rc_tally_new(a->n_inputs, a->tally->lo, a->tally->hi);
  sqlite3_stmt *q = NULL;
  if (!sum) return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory merging into %s", out_path);
  for (int k = 0; k < m->n; k++) rc_tally_add(sum, m->in[m->order[k]].tally);
  rc_tally_normalize(sum);
  int rc = sqlite3_exec(db, "BEGIN IMMEDIATE; DELETE FROM done", NULL, NULL, NULL);
  if (rc == SQLITE_OK)
    rc = rc_store_write_tally(db, (const char *const *)a->key, sum, NULL);
  if (rc == SQLITE_OK)
    rc = sqlite3_prepare_v2(db, "INSERT INTO done (\"first\", \"end\") VALUES (?1, ?2)", -1, &q,
                            NULL);
  int64_t lo = -1, hi = -1;
  for (int k = 0; k <= m->n && rc == SQLITE_OK; k++) {
    const rc_merge_in *in = k < m->n ? &m->in[m->order[k]] : NULL;
    if (in && in->count == 0) continue;
    if (in && lo >= 0 && in->first == hi) {
      hi = in->first + in->count; /* touches the range before */
      continue;
    }
    if (lo >= 0) {
      sqlite3_bind_int64(q, 1, lo);
      sqlite3_bind_int64(q, 2, hi);
      rc = sqlite3_step(q);
      rc = rc == SQLITE_DONE ? sqlite3_reset(q) : rc;
    }
    if (in) {
      lo = in->first;
      hi = in->first + in->count;
    }
  }
  if (rc == SQLITE_OK && lo < 0) { /* nothing committed: the empty range at 0, like a new run */
    sqlite3_bind_int64(q, 1, 0);
    sqlite3_bind_int64(q, 2, 0);
    rc = sqlite3_step(q);
    rc = rc == SQLITE_DONE ? SQLITE_OK : rc;
  }
  sqlite3_finalize(q);
  if (rc == SQLITE_OK) rc = sqlite3_exec(db, "COMMIT", NULL, NULL, NULL);
  rc_tally_free(sum);
  if (rc == SQLITE_OK) return RC_OK;
  rc_status st = rc_merge_write_fail(diag, db, rc, out_path);
  if (!sqlite3_get_autocommit(db)) sqlite3_exec(db, "ROLLBACK", NULL, NULL, NULL);
  return st;
}

rc_status rc_merge_write(rc_merge *m, const char *out_path, rc_diag *diag) {
  const rc_merge_in *a = &m->in[0];
  rc_run_meta meta = {
      .version = a->version,
      .build_flags = a->build_flags,
      .param_file = a->param_file,
      .param_text = a->param_text,
      .params_dump = a->params_dump,
      .overrides = a->overrides,
      .plan = a->plan,
      .n_samples = (uint64_t)a->n_samples,
      .shard_k = 1,
      .shard_n = 1,
      .first = 0,
      .end = (uint64_t)a->n_samples,
      .n_inputs = a->n_inputs,
      .sigma_x = a->has_sigma_x ? a->sigma_x : NAN,
      .keep = a->keep,
  };
  char *end;
  errno = 0;
  meta.seed = strtoull(a->seed, &end, 10);
  if (errno || *end)
    return rc_diag_fail(diag, RC_ERR_IO, "%s is damaged: its seed \"%s\" is not a number", a->path,
                    a->seed);
  for (int j = 0; j < a->n_inputs; j++) {
    meta.input_key[j] = a->key[j];
    meta.input_dist[j] = a->dist[j];
    meta.input_unit[j] = a->unit[j];
    if (a->tally) {
      meta.bin_lo[j] = a->tally->lo[j];
      meta.bin_hi[j] = a->tally->hi[j];
    }
  }
  /* merge has no --resume: an existing database is never the place to merge into */
  struct stat sb;
  if (lstat(out_path, &sb) == 0 && S_ISREG(sb.st_mode))
    return rc_diag_fail(diag, RC_ERR_IO,
                        "%s already exists: merge never overwrites or adds to a database; "
                        "give another --out, or remove %s (and its -wal, -shm) first; nothing "
                        "was written",
                        out_path, out_path);
  /* the new file, locked from its creation on: its connection copies the rows */
  rc_store *store = NULL;
  rc_status st = rc_store_create(out_path, &meta, &store, diag);
  if (st != RC_OK) return st;
  sqlite3 *db = store->db;
  m->rows_done = m->rows_total = 0;
  for (int k = 0; k < m->n && m->progress; k++) m->rows_total += rc_merge_rows(&m->in[k]);
  for (int k = 0; k < m->n && st == RC_OK && !rc_merge_stopped(m); k++)
    st = rc_copy_samples(db, out_path, m, &m->in[m->order[k]], diag);
  if (st == RC_OK && rc_merge_stopped(m))
    st = rc_diag_fail(diag, RC_ERR_IO, "interrupted: nothing written to %s", out_path);
  if (st == RC_OK && m->progress)
    m->progress(m->progress_user, m->rows_done,
                m->rows_total > m->rows_done ? m->rows_total : m->rows_done);
  if (st == RC_OK && a->keep == RC_KEEP_FAILURES) st = rc_merge_tally(m, db, out_path, diag);
  if (st == RC_OK) {
    /* the earliest start, finished now; incomplete when ranges are missing */
    const char *start = a->start_time;
    for (int i = 1; i < m->n; i++)
      if (m->in[i].start_time && (!start || strcmp(m->in[i].start_time, start) < 0))
        start = m->in[i].start_time;
    sqlite3_stmt *q = NULL;
    int rc = sqlite3_prepare_v2(db,
                                "UPDATE run SET status = ?1, start_time = coalesce(?2, start_time), "
                                "end_time = strftime('%Y-%m-%dT%H:%M:%SZ', 'now') WHERE id = 1",
                                -1, &q, NULL);
    if (rc == SQLITE_OK) rc = sqlite3_bind_text(q, 1, m->n_missing ? "interrupted" : "done", -1, SQLITE_STATIC);
    if (rc == SQLITE_OK) rc = sqlite3_bind_text(q, 2, start, -1, SQLITE_STATIC);
    if (rc == SQLITE_OK) rc = sqlite3_step(q);
    if (rc != SQLITE_DONE)
      st = rc_diag_fail(diag, RC_ERR_IO, "cannot write the run of the merged database %s: %s",
                    out_path, sqlite3_errmsg(db));
    sqlite3_finalize(q);
  }
  sqlite3_wal_checkpoint_v2(db, NULL, SQLITE_CHECKPOINT_TRUNCATE, NULL, NULL);
  if (st != RC_OK) {
    rc_store_close(store);
    rc_unlink_db(out_path);
    return st;
  }
  /* kept open (and locked) for the summary pass */
  rc_store_close(m->out);
  m->out = store;
  return RC_OK;
}

/* ---- the study's parameters, for the summary ---- */

/* the --set overrides of the run row, one per line, as an argv (in place) */
static int rc_split_lines(char *text, const char **sets, int max) {
  int n = 0;
  for (char *p = text; p && *p && n < max;) {
    char *nl = strchr(p, '\n');
    if (nl) *nl = '\0';
    if (*p) sets[n++] = p;
    p = nl ? nl + 1 : NULL;
  }
  return n;
}

bool rc_merge_same_set(const rc_merge_info *info, const rc_params *p, const rc_spread_set *sp,
                       int first) {
  char *dump = NULL, line[sizeof ((rc_merge_study *)0)->strata];
  size_t len = 0;
  FILE *ds = open_memstream(&dump, &len);
  if (!ds) return false;
  rc_params_dump_stored(p, ds);
  /* the study's lines follow the parameters (batch/rc_sweep.c): its failure set, strata */
  for (int k = 0; k < RC_STUDY_KEYS; k++)
    if (rc_study_line(info->params_dump, (rc_study_key)k, line, sizeof line))
      fprintf(ds, "%s%s\n", rc_study_prefix[k], line);
  fclose(ds);
  bool same = strcmp(dump, info->params_dump) == 0 && first + sp->n == info->n_inputs;
  free(dump);
  for (int j = 0; same && j < sp->n; j++)
    same = strcmp(sp->s[j].path, info->input_key[first + j]) == 0 &&
           strcmp(sp->s[j].text, info->input_dist[first + j] ? info->input_dist[first + j] : "") == 0;
  return same;
}

/* the parameter file still gives the study's effective parameters and spreads */
static rc_status rc_check_params(rc_merge_study *s, const rc_merge_info *info,
                                 rc_diag *diag) {
  rc_study_line(info->params_dump, RC_STUDY_FAILURES, s->failures, sizeof s->failures);
  rc_study_line(info->params_dump, RC_STUDY_STRATA, s->strata, sizeof s->strata);
  if (rc_merge_same_set(info, &s->set.p, &s->spread, 0)) return RC_OK;
  return rc_diag_fail(diag, RC_ERR_VALUE,
                      "%s (with the sweep's overrides) no longer gives the effective parameters "
                      "and spreads of the shards, so the summary cannot be rebuilt; give the "
                      "sweep's parameter file with --params; nothing was written",
                      s->file);
}

rc_status rc_merge_study_sets(const rc_merge *m, const char *params, rc_merge_study *s,
                              rc_diag *diag) {
  rc_merge_info info;
  rc_merge_get_info(m, &info);
  s->file = params ? params : info.param_file;
  s->overrides = strdup(info.overrides ? info.overrides : "");
  s->n_sets = 0;
  if (!s->overrides || !s->file)
    return rc_diag_fail(diag, RC_ERR_VALUE, "%s records no parameter file: give it with --params",
                        m->in[0].path);
  s->n_sets = rc_split_lines(s->overrides, s->sets, RC_MERGE_MAX_SETS);
  return RC_OK;
}

/* the study the shards store (results/rc_run_study.h), every effective value
 * bit for bit, into s */
static rc_status rc_study_from_dump(rc_merge_study *s, const rc_merge_info *info) {
  char failures[sizeof s->failures];
  rc_diag d2 = {{0}};
  return rc_run_study(info->params_dump, info->n_inputs, info->input_key, info->input_dist,
                      &s->set, &s->spread, failures, sizeof failures, &d2);
}

rc_status rc_merge_load_study(const rc_merge *m, const char *params, rc_merge_study *s,
                              rc_diag *diag) {
  rc_merge_info info;
  rc_merge_get_info(m, &info);
  rc_status st = rc_merge_study_sets(m, params, s, diag);
  if (st == RC_OK) st = rc_params_load(s->file, s->sets, s->n_sets, &s->set, diag);
  if (st == RC_OK) st = rc_spread_load(s->file, s->sets, s->n_sets, &s->set, &s->spread, diag);
  /* the recorded file gone (shards copied without it) or none recorded, and no
   * --params: the study the shards store */
  s->from_dump = false;
  s->edited = false;
  if (st != RC_OK && !params && rc_study_from_dump(s, &info) == RC_OK) {
    s->from_dump = true;
    st = RC_OK;
    /* the reproduce commands name a file: the recorded one, or a placeholder */
    if (!s->file) s->file = "SWEEP.yaml";
  }
  if (st != RC_OK) {
    char why[sizeof diag->msg];
    snprintf(why, sizeof why, "%s", diag->msg);
    return rc_diag_fail(diag, RC_ERR_VALUE,
                        "the sweep's parameter file is needed for the summary (give it with "
                        "--params if it moved): %s; nothing was written",
                        why);
  }
  st = rc_check_params(s, &info, diag);
  /* the recorded file edited since the run (no --params): the stored study too;
   * a file given with --params must still give it */
  if (st == RC_ERR_VALUE && !params && !s->from_dump && rc_study_from_dump(s, &info) == RC_OK) {
    s->edited = true;
    st = rc_check_params(s, &info, diag);
  }
  return st;
}

void rc_merge_study_free(rc_merge_study *s) {
  if (!s) return;
  free(s->overrides);
  s->overrides = NULL;
}

void rc_merge_remove(rc_merge *m, const char *out_path) {
  rc_store_close(m->out);
  m->out = NULL;
  rc_unlink_db(out_path);
}

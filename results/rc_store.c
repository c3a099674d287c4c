/* rc_store.c - the results database of a sweep: SQLite in WAL mode, one
 * transaction per batch of samples.
 *
 * A file is marked as railcal's by the application id of its SQLite header and
 * carries its table layout in user_version. The input columns of the samples
 * table are named by the input keys, the metric columns come from
 * RC_RESULT_METRICS. Samples are appended in index order and each batch is one
 * transaction, so a crash leaves a prefix of the run's range and an intact file. */
#include "results/rc_store.h"


#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <math.h>
#include <sqlite3.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#if defined(__GNUC__)
#define RC_PRINTF_(f, a) __attribute__((format(printf, f, a)))
#else
#define RC_PRINTF_(f, a)
#endif

/* "rcal" in the SQLite header: the file is a railcal results database */
#define RC_STORE_APP_ID 0x7263616c
/* layout of the tables (user_version); change it whenever a table changes */
#define RC_STORE_SCHEMA 1
/* how long a statement waits for another connection's lock [ms] */
#define RC_STORE_BUSY_MS 10000
/* the current time as ISO 8601 UTC, in SQL */
#define RC_STORE_NOW "strftime('%Y-%m-%dT%H:%M:%SZ', 'now')"
/* lines of a mismatch message are clipped to this many characters */
#define RC_STORE_CLIP 160

/* the metric columns, in output order, from the one list */
#define RC_METRIC_NAME_(field, unit, text) #field,
static const char *const rc_metric_names[] = {RC_RESULT_METRICS(RC_METRIC_NAME_)};
#undef RC_METRIC_NAME_
#define RC_N_METRICS ((int)(sizeof rc_metric_names / sizeof rc_metric_names[0]))

/* the values of run.status */
static const char *const rc_run_statuses[] = {"running", "interrupted", "done", "failed", NULL};

struct rc_store {
  sqlite3 *db;
  char *path;
  sqlite3_stmt *insert;  /* one sample row, prepared once */
  sqlite3_stmt *last;    /* the highest committed index, prepared once */
  uint64_t first, end;   /* the run's samples [first, end) */
  uint64_t n_done;       /* committed samples: [first, first + n_done) */
  int n_inputs;
  char *input_key[RC_SPREAD_MAX];
  bool reader;           /* opened by rc_store_open_read: query_only, no checkpoint */
  int lock_fd;           /* holds the writer's lock (rc_lock_take), -1 for none */
  rc_keep_mode keep;
  rc_tally *tally;       /* --keep failures: the committed tally */
  rc_tally *next;        /* and the one being written */
};

/* ---- keep modes ---- */

const char *rc_keep_name(rc_keep_mode k) { return k == RC_KEEP_FAILURES ? "failures" : "all"; }

int rc_keep_lookup(const char *name) {
  if (name && strcmp(name, "all") == 0) return RC_KEEP_ALL;
  if (name && strcmp(name, "failures") == 0) return RC_KEEP_FAILURES;
  return -1;
}

bool rc_keep_stored(rc_outcome o) { return o != RC_OUTCOME_ENGAGED && o != RC_OUTCOME_NEUTRAL; }

/* ---- fingerprint ---- */

#define RC_FNV_OFFSET 0xcbf29ce484222325ULL
#define RC_FNV_PRIME 0x100000001b3ULL

/* one field into the hash, with its terminating NUL (so fields cannot run into each other) */
static uint64_t rc_fnv_field(uint64_t h, const char *t) {
  const unsigned char *p = (const unsigned char *)(t ? t : "");
  for (;; p++) {
    h ^= *p;
    h *= RC_FNV_PRIME;
    if (!*p) break;
  }
  return h;
}

void rc_fingerprint(const char *params_dump, const char *seed, const char *plan, uint64_t n,
                    int n_inputs, const char *const *keys, const char *const *dists,
                    char out[RC_FINGERPRINT_SIZE]) {
  char num[32];
  uint64_t h = rc_fnv_field(RC_FNV_OFFSET, "railcal study 1");
  h = rc_fnv_field(h, params_dump);
  h = rc_fnv_field(h, seed);
  h = rc_fnv_field(h, plan);
  snprintf(num, sizeof num, "%" PRIu64, n);
  h = rc_fnv_field(h, num);
  snprintf(num, sizeof num, "%d", n_inputs);
  h = rc_fnv_field(h, num);
  for (int j = 0; j < n_inputs; j++) {
    h = rc_fnv_field(h, keys[j]);
    h = rc_fnv_field(h, dists[j]);
  }
  snprintf(out, RC_FINGERPRINT_SIZE, "%016" PRIx64, h);
}

void rc_fingerprint_keep(char fp[RC_FINGERPRINT_SIZE], rc_keep_mode keep) {
  if (keep == RC_KEEP_ALL) return;
  uint64_t h = rc_fnv_field(RC_FNV_OFFSET, fp);
  h = rc_fnv_field(h, "keep failures");
  snprintf(fp, RC_FINGERPRINT_SIZE, "%016" PRIx64, h);
}

void rc_run_fingerprint(const rc_run_meta *m, char out[RC_FINGERPRINT_SIZE]) {
  char seed[24];
  snprintf(seed, sizeof seed, "%" PRIu64, m->seed);
  rc_fingerprint(m->params_dump, seed, m->plan, m->n_samples, m->n_inputs, m->input_key,
                 m->input_dist, out);
  rc_fingerprint_keep(out, m->keep);
}

/* ---- diagnostics ---- */

/* an SQLite failure while `doing` something to path; a full disk says so */
const char *rc_store_write_cause(void *db, const char *path) {
  int os = db ? sqlite3_system_errno((sqlite3 *)db) : 0;
  if (os) return strerror(os);
  char dir[4096];
  const char *slash = strrchr(path, '/');
  snprintf(dir, sizeof dir, "%.*s", slash ? (int)(slash - path) + 1 : 1, slash ? path : ".");
  struct statvfs fs;
  if (statvfs(dir, &fs) == 0 && (unsigned long long)fs.f_bavail * fs.f_frsize < 65536)
    return strerror(ENOSPC);
  return "";
}

static rc_status rc_sql_fail(rc_diag *diag, sqlite3 *db, int rc, const char *doing,
                             const char *path) {
  const char *msg = db ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
  switch (rc & 0xff) {
    case SQLITE_NOMEM:
      return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory while %s %s", doing, path);
    case SQLITE_FULL:
    case SQLITE_IOERR: /* a write that failed: exit 1, with the system's error */
    {
      const char *os = rc_store_write_cause(db, path);
      return rc_diag_fail(diag, RC_ERR_WRITE, "%s while %s %s: %s%s%s%s",
                          (rc & 0xff) == SQLITE_FULL ? "disk full" : "write error", doing, path,
                          msg, os[0] ? " (" : "", os, os[0] ? ")" : "");
    }
    case SQLITE_NOTADB:
      return rc_diag_fail(diag, RC_ERR_IO, "%s is not a railcal results database (not an SQLite file)",
                     path);
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      return rc_diag_fail(diag, RC_ERR_IO, "%s is locked by another process while %s it: %s", path,
                     doing, msg);
    default:
      return rc_diag_fail(diag, RC_ERR_IO, "error while %s %s: %s", doing, path, msg);
  }
}

/* ---- small SQLite helpers ---- */

/* roll back the open transaction, if any */
static void rc_rollback(sqlite3 *db) {
  if (db && !sqlite3_get_autocommit(db)) sqlite3_exec(db, "ROLLBACK", NULL, NULL, NULL);
}

/* NaN is stored as NULL */
static int rc_bind_real(sqlite3_stmt *q, int col, double v) {
  return isnan(v) ? sqlite3_bind_null(q, col) : sqlite3_bind_double(q, col, v);
}

/* NULL is read as NaN */
static double rc_column_real(sqlite3_stmt *q, int col) {
  return sqlite3_column_type(q, col) == SQLITE_NULL ? NAN : sqlite3_column_double(q, col);
}

/* the first column of the first row of sql; *is_null when it is NULL */
static int rc_query_int(sqlite3 *db, const char *sql, sqlite3_int64 *v, bool *is_null) {
  sqlite3_stmt *q = NULL;
  int rc = sqlite3_prepare_v2(db, sql, -1, &q, NULL);
  if (rc != SQLITE_OK) goto cleanup;
  rc = sqlite3_step(q);
  if (rc != SQLITE_ROW) goto cleanup;
  *v = sqlite3_column_int64(q, 0);
  if (is_null) *is_null = sqlite3_column_type(q, 0) == SQLITE_NULL;
  rc = SQLITE_OK;
cleanup:
  sqlite3_finalize(q);
  return rc;
}

/* text or "" for NULL, for comparisons */
static const char *rc_or_empty(const char *t) {
  return t ? t : "";
}

/* ---- run metadata ---- */

/* the key names a reserved column (idx, outcome, a metric), case-insensitively */
static bool rc_reserved_column(const char *key) {
  if (sqlite3_stricmp(key, "idx") == 0 || sqlite3_stricmp(key, "outcome") == 0) return true;
  for (int k = 0; k < RC_N_METRICS; k++)
    if (sqlite3_stricmp(key, rc_metric_names[k]) == 0) return true;
  return false;
}

/* what create and resume need of a run's metadata */
static rc_status rc_meta_check(const rc_run_meta *m, rc_diag *diag) {
  if (!m || !m->plan || !m->params_dump)
    return rc_diag_fail(diag, RC_ERR_INTERNAL, "run metadata without plan or effective parameters");
  if (m->n_inputs < 0 || m->n_inputs > RC_SPREAD_MAX)
    return rc_diag_fail(diag, RC_ERR_VALUE, "%d sampled inputs, at most %d are allowed", m->n_inputs,
                   RC_SPREAD_MAX);
  if (m->shard_n < 1 || m->shard_k < 1 || m->shard_k > m->shard_n)
    return rc_diag_fail(diag, RC_ERR_VALUE, "shard %d of %d: expected 1 <= k <= K", m->shard_k,
                   m->shard_n);
  if (m->n_samples > (uint64_t)INT64_MAX || m->first > m->end || m->end > m->n_samples)
    return rc_diag_fail(diag, RC_ERR_VALUE,
                   "sample range [%" PRIu64 ", %" PRIu64 ") of N = %" PRIu64
                   ": expected first <= end <= N < 2^63",
                   m->first, m->end, m->n_samples);
  for (int j = 0; j < m->n_inputs; j++) {
    const char *key = m->input_key[j];
    if (!key || !key[0]) return rc_diag_fail(diag, RC_ERR_VALUE, "sampled input %d has no key", j + 1);
    if (rc_reserved_column(key))
      return rc_diag_fail(diag, RC_ERR_VALUE,
                     "sampled input \"%s\" has the name of a samples column (idx, outcome or a "
                     "metric)",
                     key);
    for (int i = 0; i < j; i++)
      if (sqlite3_stricmp(key, m->input_key[i]) == 0)
        return rc_diag_fail(diag, RC_ERR_VALUE, "sampled input \"%s\" is listed twice", key);
  }
  return RC_OK;
}

/* a store object holding path and the run's range and keys, no connection yet */
static rc_status rc_store_new(const char *path, const rc_run_meta *m, rc_store **out,
                              rc_diag *diag) {
  rc_status st = RC_OK;
  rc_store *s = calloc(1, sizeof *s);
  if (s) s->lock_fd = -1;
  if (!s || !(s->path = strdup(path))) goto nomem;
  s->first = m->first;
  s->end = m->end;
  s->keep = m->keep;
  if (m->keep == RC_KEEP_FAILURES &&
      (!(s->tally = rc_tally_new(m->n_inputs, m->bin_lo, m->bin_hi)) ||
       !(s->next = rc_tally_new(m->n_inputs, m->bin_lo, m->bin_hi))))
    goto nomem;
  for (int j = 0; j < m->n_inputs; j++) {
    if (!(s->input_key[j] = strdup(m->input_key[j]))) goto nomem;
    s->n_inputs = j + 1;
  }
  goto cleanup;
nomem:
  st = rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory opening %s", path);
  rc_store_close(s);
  s = NULL;
cleanup:
  *out = s;
  return st;
}

/* ---- the writer's lock ----
 *
 * One process writes a database at a time: the writer holds a POSIX write lock
 * on one byte far beyond the bytes SQLite locks (so it never meets SQLite's own
 * locking), for as long as its store is open. The kernel drops it when the
 * process dies, so a killed sweep never blocks its --resume, and F_GETLK names
 * the holder's pid. POSIX locks belong to the process: the descriptor stays open
 * until after the SQLite connection is closed (closing any descriptor of the file
 * would drop it). */
#define RC_STORE_LOCK_BYTE ((off_t)1 << 40)

static rc_status rc_lock_take(const char *path, int *fd_out, rc_diag *diag) {
  *fd_out = -1;
  int fd = open(path, O_RDWR | O_CLOEXEC);
  if (fd < 0)
    return rc_diag_fail(diag, RC_ERR_IO, "cannot open results database %s: %s", path,
                   strerror(errno));
  struct flock fl = {.l_type = F_WRLCK, .l_whence = SEEK_SET, .l_start = RC_STORE_LOCK_BYTE,
                     .l_len = 1};
  if (fcntl(fd, F_SETLK, &fl) == 0) {
    *fd_out = fd;
    return RC_OK;
  }
  int err = errno;
  struct flock q = {.l_type = F_WRLCK, .l_whence = SEEK_SET, .l_start = RC_STORE_LOCK_BYTE,
                    .l_len = 1};
  long pid = fcntl(fd, F_GETLK, &q) == 0 && q.l_type != F_UNLCK ? (long)q.l_pid : 0;
  close(fd);
  if (err == EACCES || err == EAGAIN) {
    if (pid > 0)
      return rc_diag_fail(diag, RC_ERR_IO,
                     "%s is being written by another railcal process (pid %ld): wait for it "
                     "to finish or stop it, then --resume",
                     path, pid);
    return rc_diag_fail(diag, RC_ERR_IO, "%s is being written by another railcal process", path);
  }
  return rc_diag_fail(diag, RC_ERR_IO, "cannot lock results database %s: %s", path, strerror(err));
}

/* what is wrong with a path given for a new database that exists already */
static rc_status rc_exists_fail(const char *path, const struct stat *sb, rc_diag *diag);

/* ---- connections ---- */

/* an SQLite file is railcal's, of this layout; with foreign_ok also an SQLite
 * file without any application id (a database another tool wrote) */
static rc_status rc_check_railcal(sqlite3 *db, const char *path, bool foreign_ok,
                                  rc_diag *diag) {
  sqlite3_int64 app_id = 0, schema = 0;
  int rc = rc_query_int(db, "PRAGMA application_id", &app_id, NULL);
  if (rc != SQLITE_OK) goto cleanup;
  rc = rc_query_int(db, "PRAGMA user_version", &schema, NULL);
cleanup:
  if (rc != SQLITE_OK) return rc_sql_fail(diag, db, rc, "reading", path);
  if (foreign_ok && app_id == 0) return RC_OK;
  if (app_id != RC_STORE_APP_ID)
    return rc_diag_fail(diag, RC_ERR_IO,
                   "%s is not a railcal results database (an SQLite file without railcal's "
                   "application id)",
                   path);
  if (schema != RC_STORE_SCHEMA)
    return rc_diag_fail(diag, RC_ERR_IO,
                   "%s has results layout %lld, this railcal reads layout %d: use the railcal "
                   "version that wrote it",
                   path, (long long)schema, RC_STORE_SCHEMA);
  return RC_OK;
}

/* open path with railcal's settings: a busy timeout, and for writing WAL mode and
 * synchronous=NORMAL. A file that existed before must be a railcal database. */
rc_status rc_store_open_db(const char *path, bool fresh, bool writable, bool foreign_ok,
                           sqlite3 **out, rc_diag *diag) {
  rc_status st = RC_OK;
  sqlite3 *db = NULL;
  sqlite3_stmt *q = NULL;
  struct stat sb;
  int rc = SQLITE_OK;

  /* a clear word for a missing file or a directory */
  if (!fresh && stat(path, &sb) != 0) {
    st = rc_diag_fail(diag, RC_ERR_IO, "cannot open results database %s: %s", path, strerror(errno));
    goto cleanup;
  }
  if (!fresh && S_ISDIR(sb.st_mode)) {
    st = rc_diag_fail(diag, RC_ERR_IO, "cannot open results database %s: it is a directory", path);
    goto cleanup;
  }
  if (!fresh && !S_ISREG(sb.st_mode)) {
    st = rc_diag_fail(diag, RC_ERR_IO,
                 "cannot open results database %s: it is not a regular file (a device or a "
                 "pipe)",
                 path);
    goto cleanup;
  }
  /* a reader opens read-write when it may (query_only), so that it cleans up
   * the WAL files when it closes last; a read-only file is opened read-only */
  bool rw = writable || access(path, W_OK) == 0;
  rc = sqlite3_open_v2(path, &db, rw ? SQLITE_OPEN_READWRITE : SQLITE_OPEN_READONLY, NULL);
  if (rc != SQLITE_OK) goto cleanup;
  rc = sqlite3_busy_timeout(db, RC_STORE_BUSY_MS);
  if (rc != SQLITE_OK) goto cleanup;
  if (!writable) {
    rc = sqlite3_exec(db, "PRAGMA query_only = 1", NULL, NULL, NULL);
    if (rc != SQLITE_OK) goto cleanup;
  }
  if (!fresh) {
    st = rc_check_railcal(db, path, foreign_ok, diag);
    if (st != RC_OK) goto cleanup;
  }
  if (writable) {
    /* WAL: a crash loses at most the open transaction */
    rc = sqlite3_prepare_v2(db, "PRAGMA journal_mode=WAL", -1, &q, NULL);
    if (rc != SQLITE_OK) goto cleanup;
    rc = sqlite3_step(q);
    if (rc != SQLITE_ROW) goto cleanup;
    const char *mode = (const char *)sqlite3_column_text(q, 0);
    if (!mode || sqlite3_stricmp(mode, "wal") != 0) {
      st = rc_diag_fail(diag, RC_ERR_IO, "cannot put %s into WAL mode (journal mode is %s)", path,
                   mode ? mode : "unknown");
      goto cleanup;
    }
    sqlite3_finalize(q);
    q = NULL;
    rc = sqlite3_exec(db, "PRAGMA synchronous=NORMAL", NULL, NULL, NULL);
    if (rc != SQLITE_OK) goto cleanup;
  }
  rc = SQLITE_OK;
cleanup:
  if (rc != SQLITE_OK && st == RC_OK) st = rc_sql_fail(diag, db, rc, "opening", path);
  sqlite3_finalize(q);
  if (st != RC_OK) {
    sqlite3_close(db);
    db = NULL;
  }
  *out = db;
  return st;
}

/* remove a database file that create made, with its WAL and shared memory */
static void rc_unlink_db(const char *path) {
  static const char *const suffix[] = {"", "-wal", "-shm", "-journal"};
  size_t n = strlen(path) + 16;
  char *name = malloc(n);
  if (!name) {
    unlink(path);
    return;
  }
  for (size_t i = 0; i < sizeof suffix / sizeof suffix[0]; i++) {
    snprintf(name, n, "%s%s", path, suffix[i]);
    unlink(name);
  }
  free(name);
}

/* the statements an appending store reuses */
static rc_status rc_prepare(rc_store *s, rc_diag *diag) {
  rc_status st = RC_OK;
  char *sql = NULL;
  int rc = SQLITE_OK;
  sqlite3_str *b = sqlite3_str_new(s->db);

  /* INSERT INTO samples ("idx", "<key>"..., "outcome", "<metric>"...) VALUES (?, ...) */
  sqlite3_str_appendall(b, "INSERT INTO samples (\"idx\"");
  for (int j = 0; j < s->n_inputs; j++) sqlite3_str_appendf(b, ", \"%w\"", s->input_key[j]);
  sqlite3_str_appendall(b, ", \"outcome\"");
  for (int k = 0; k < RC_N_METRICS; k++) sqlite3_str_appendf(b, ", \"%w\"", rc_metric_names[k]);
  sqlite3_str_appendall(b, ") VALUES (?");
  for (int c = 1; c < 2 + s->n_inputs + RC_N_METRICS; c++) sqlite3_str_appendall(b, ", ?");
  sqlite3_str_appendall(b, ")");
  rc = sqlite3_str_errcode(b);
  sql = sqlite3_str_finish(b);
  if (rc != SQLITE_OK) goto cleanup;
  rc = sqlite3_prepare_v3(s->db, sql, -1, SQLITE_PREPARE_PERSISTENT, &s->insert, NULL);
  if (rc != SQLITE_OK) goto cleanup;
  rc = sqlite3_prepare_v3(s->db, "SELECT max(idx) FROM samples", -1, SQLITE_PREPARE_PERSISTENT,
                          &s->last, NULL);
cleanup:
  if (rc != SQLITE_OK) st = rc_sql_fail(diag, s->db, rc, "preparing", s->path);
  sqlite3_free(sql);
  return st;
}

/* ---- create ---- */

/* the tables of a --keep failures run (rc_store.h) */
static const char rc_tally_schema[] =
    "CREATE TABLE done (\n"
    "  \"first\" INTEGER PRIMARY KEY,\n"
    "  \"end\" INTEGER NOT NULL);\n"
    "CREATE TABLE tally_input (\n"
    "  j INTEGER PRIMARY KEY,\n"
    "  key TEXT NOT NULL UNIQUE,\n"
    "  lo REAL NOT NULL,\n"
    "  hi REAL NOT NULL);\n"
    "CREATE TABLE tally_outcome (\n"
    "  outcome TEXT PRIMARY KEY,\n"
    "  n INTEGER NOT NULL) WITHOUT ROWID;\n"
    "CREATE TABLE tally_metric (\n"
    "  metric TEXT PRIMARY KEY,\n"
    "  n INTEGER NOT NULL,\n"
    "  min REAL,\n"
    "  max REAL,\n"
    "  sum BLOB NOT NULL,\n"
    "  sum2 BLOB NOT NULL) WITHOUT ROWID;\n"
    "CREATE TABLE tally_hist (\n"
    "  metric TEXT NOT NULL,\n"
    "  bin INTEGER NOT NULL,\n"
    "  lo REAL NOT NULL,\n"
    "  hi REAL NOT NULL,\n"
    "  n INTEGER NOT NULL,\n"
    "  PRIMARY KEY (metric, bin)) WITHOUT ROWID;\n"
    "CREATE TABLE tally_bin (\n"
    "  input TEXT NOT NULL,\n"
    "  bin INTEGER NOT NULL,\n"
    "  outcome TEXT NOT NULL,\n"
    "  n INTEGER NOT NULL,\n"
    "  PRIMARY KEY (input, bin, outcome)) WITHOUT ROWID;\n";

/* a saltelli run: the views of its samples by block and row (rc_store.h) */
static void rc_sobol_views(sqlite3_str *b, const rc_run_meta *m) {
  if (!m->plan || strncmp(m->plan, "saltelli", 8) != 0 || m->n_inputs < 1) return;
  unsigned long long nb = m->n_samples / (uint64_t)(m->n_inputs + 2);
  if (nb == 0) return;
  const char *cols =
      "idx / %llu AS block_index, CASE idx / %llu WHEN 0 THEN 'A' WHEN 1 THEN 'B' ELSE 'E' || "
      "(idx / %llu - 1) END AS block, idx %% %llu AS \"row\", samples.* FROM samples";
  sqlite3_str_appendall(b, "CREATE VIEW sobol_design AS SELECT ");
  sqlite3_str_appendf(b, cols, nb, nb, nb, nb);
  sqlite3_str_appendall(b, " ORDER BY idx;\nCREATE VIEW sobol_salib AS SELECT ");
  sqlite3_str_appendf(b, cols, nb, nb, nb, nb);
  sqlite3_str_appendf(b, " ORDER BY idx %% %llu, CASE idx / %llu WHEN 0 THEN 0 WHEN 1 THEN %d ELSE "
                         "idx / %llu - 1 END;\n", nb, nb, m->n_inputs + 1, nb);
}

/* the CREATE TABLE statements of a run with these inputs (sqlite3_malloc'ed) */
static char *rc_schema_sql(sqlite3 *db, const rc_run_meta *m) {
  sqlite3_str *b = sqlite3_str_new(db);
  sqlite3_str_appendf(b, "PRAGMA application_id = %d; PRAGMA user_version = %d;\n",
                      RC_STORE_APP_ID, RC_STORE_SCHEMA);
  sqlite3_str_appendall(
      b,
      "CREATE TABLE run (\n"
      "  id INTEGER PRIMARY KEY CHECK (id = 1),\n"
      "  version TEXT,\n"
      "  build_flags TEXT,\n"
      "  param_file TEXT,\n"
      "  param_text TEXT,\n"
      "  params_dump TEXT NOT NULL,\n"
      "  overrides TEXT,\n"
      "  seed TEXT NOT NULL,\n"
      "  plan TEXT NOT NULL,\n"
      "  n_samples INTEGER NOT NULL,\n"
      "  shard_k INTEGER NOT NULL,\n"
      "  shard_n INTEGER NOT NULL,\n"
      "  \"first\" INTEGER NOT NULL,\n"
      "  \"end\" INTEGER NOT NULL,\n"
      "  start_time TEXT NOT NULL,\n"
      "  end_time TEXT,\n"
      "  status TEXT NOT NULL CHECK (status IN ('running', 'interrupted', 'done', 'failed')),\n"
      "  sigma_x REAL,\n"
      "  fingerprint TEXT,\n"
      "  keep TEXT NOT NULL DEFAULT 'all' CHECK (keep IN ('all', 'failures')));\n"
      "CREATE TABLE inputs (\n"
      "  j INTEGER PRIMARY KEY,\n"
      "  key TEXT NOT NULL UNIQUE,\n"
      "  dist TEXT,\n"
      "  unit TEXT);\n"
      "CREATE TABLE summary (\n"
      "  section TEXT,\n"
      "  name TEXT,\n"
      "  stat TEXT,\n"
      "  value REAL,\n"
      "  text TEXT);\n"
      "CREATE TABLE samples (\n"
      "  \"idx\" INTEGER PRIMARY KEY");
  for (int j = 0; j < m->n_inputs; j++) sqlite3_str_appendf(b, ",\n  \"%w\" REAL", m->input_key[j]);
  sqlite3_str_appendall(b, ",\n  \"outcome\" TEXT NOT NULL");
  for (int k = 0; k < RC_N_METRICS; k++)
    sqlite3_str_appendf(b, ",\n  \"%w\" REAL", rc_metric_names[k]);
  sqlite3_str_appendall(b, ");\n");
  if (m->keep == RC_KEEP_FAILURES) sqlite3_str_appendall(b, rc_tally_schema);
  rc_sobol_views(b, m);
  if (sqlite3_str_errcode(b) != SQLITE_OK) {
    sqlite3_free(sqlite3_str_finish(b));
    return NULL;
  }
  return sqlite3_str_finish(b);
}

/* the run row and the inputs rows */
static int rc_insert_run(sqlite3 *db, const rc_run_meta *m) {
  sqlite3_stmt *q = NULL;
  char seed[24];
  int rc = sqlite3_prepare_v2(
      db,
      "INSERT INTO run (id, version, build_flags, param_file, param_text, params_dump, "
      "overrides, seed, plan, n_samples, shard_k, shard_n, \"first\", \"end\", start_time, "
      "end_time, status, sigma_x, keep) VALUES (1, ?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, "
      "?13, " RC_STORE_NOW ", NULL, 'running', ?14, ?15)",
      -1, &q, NULL);
  if (rc != SQLITE_OK) goto cleanup;
  /* the seed is a full 64-bit unsigned number: exact as decimal text */
  snprintf(seed, sizeof seed, "%" PRIu64, m->seed);
  sqlite3_bind_text(q, 1, m->version, -1, SQLITE_STATIC);
  sqlite3_bind_text(q, 2, m->build_flags, -1, SQLITE_STATIC);
  sqlite3_bind_text(q, 3, m->param_file, -1, SQLITE_STATIC);
  sqlite3_bind_text(q, 4, m->param_text, -1, SQLITE_STATIC);
  sqlite3_bind_text(q, 5, m->params_dump, -1, SQLITE_STATIC);
  sqlite3_bind_text(q, 6, m->overrides, -1, SQLITE_STATIC);
  sqlite3_bind_text(q, 7, seed, -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(q, 8, m->plan, -1, SQLITE_STATIC);
  sqlite3_bind_int64(q, 9, (sqlite3_int64)m->n_samples);
  sqlite3_bind_int(q, 10, m->shard_k);
  sqlite3_bind_int(q, 11, m->shard_n);
  sqlite3_bind_int64(q, 12, (sqlite3_int64)m->first);
  sqlite3_bind_int64(q, 13, (sqlite3_int64)m->end);
  rc = sqlite3_bind_double(q, 14, m->sigma_x);
  if (rc == SQLITE_OK) rc = sqlite3_bind_text(q, 15, rc_keep_name(m->keep), -1, SQLITE_STATIC);
  if (rc != SQLITE_OK) goto cleanup;
  rc = sqlite3_step(q);
  if (rc != SQLITE_DONE) goto cleanup;
  sqlite3_finalize(q);
  q = NULL;

  rc = sqlite3_prepare_v2(db, "INSERT INTO inputs (j, key, dist, unit) VALUES (?1, ?2, ?3, ?4)",
                          -1, &q, NULL);
  if (rc != SQLITE_OK) goto cleanup;
  for (int j = 0; j < m->n_inputs; j++) {
    sqlite3_bind_int(q, 1, j);
    sqlite3_bind_text(q, 2, m->input_key[j], -1, SQLITE_STATIC);
    sqlite3_bind_text(q, 3, m->input_dist[j], -1, SQLITE_STATIC);
    rc = sqlite3_bind_text(q, 4, m->input_unit[j], -1, SQLITE_STATIC);
    if (rc != SQLITE_OK) goto cleanup;
    rc = sqlite3_step(q);
    if (rc != SQLITE_DONE) goto cleanup;
    sqlite3_reset(q);
  }
  rc = SQLITE_OK;
  if (m->keep != RC_KEEP_FAILURES) goto cleanup;
  /* the tally's input edges and the (empty) committed range */
  sqlite3_finalize(q);
  q = NULL;
  rc = sqlite3_prepare_v2(db, "INSERT INTO tally_input (j, key, lo, hi) VALUES (?1, ?2, ?3, ?4)",
                          -1, &q, NULL);
  for (int j = 0; j < m->n_inputs && rc == SQLITE_OK; j++) {
    sqlite3_bind_int(q, 1, j);
    sqlite3_bind_text(q, 2, m->input_key[j], -1, SQLITE_STATIC);
    sqlite3_bind_double(q, 3, m->bin_lo[j]);
    sqlite3_bind_double(q, 4, m->bin_hi[j]);
    rc = sqlite3_step(q);
    rc = rc == SQLITE_DONE ? sqlite3_reset(q) : rc;
  }
  if (rc != SQLITE_OK) goto cleanup;
  sqlite3_finalize(q);
  q = NULL;
  rc = sqlite3_prepare_v2(db, "INSERT INTO done (\"first\", \"end\") VALUES (?1, ?1)", -1, &q,
                          NULL);
  if (rc == SQLITE_OK) rc = sqlite3_bind_int64(q, 1, (sqlite3_int64)m->first);
  if (rc == SQLITE_OK) rc = sqlite3_step(q);
  rc = rc == SQLITE_DONE ? SQLITE_OK : rc;
cleanup:
  sqlite3_finalize(q);
  return rc;
}

static rc_status rc_exists_fail(const char *path, const struct stat *sb, rc_diag *diag) {
  if (S_ISDIR(sb->st_mode))
    return rc_diag_fail(diag, RC_ERR_IO,
                   "%s is a directory: --out needs the name of a results database file "
                   "(%s/results.db, say)",
                   path, path);
  if (!S_ISREG(sb->st_mode))
    return rc_diag_fail(diag, RC_ERR_IO,
                   "%s is not a regular file (a device or a pipe): --out needs the name of a "
                   "new results database file",
                   path);
  sqlite3 *db = NULL;
  rc_diag probe = {{0}};
  rc_status st = rc_store_open_db(path, false, false, false, &db, &probe);
  sqlite3_close(db);
  if (st != RC_OK)
    return rc_diag_fail(diag, RC_ERR_IO,
                   "%s already exists and is no railcal results database (%s): remove it or "
                   "write to another --out",
                   path, probe.msg);
  return rc_diag_fail(diag, RC_ERR_IO,
                 "%s already exists: continue its run with --resume, or write to another --out",
                 path);
}

/* the temporary name beside path that a new database is built under:
 * "<dir>/.<name>.tmp-<pid>" (malloc'ed) */
static char *rc_tmp_name(const char *path) {
  const char *slash = strrchr(path, '/');
  size_t dir = slash ? (size_t)(slash - path) + 1 : 0;
  size_t n = strlen(path) + 48;
  char *t = malloc(n);
  if (t) snprintf(t, n, "%.*s.%s.tmp-%ld", (int)dir, path, path + dir, (long)getpid());
  return t;
}

/* the study's fingerprint into the run row (results/rc_merge.h) */
static int rc_insert_fingerprint(sqlite3 *db, const rc_run_meta *m) {
  char fp[RC_FINGERPRINT_SIZE], sql[96];
  rc_run_fingerprint(m, fp);
  snprintf(sql, sizeof sql, "UPDATE run SET fingerprint = '%s' WHERE id = 1", fp);
  return sqlite3_exec(db, sql, NULL, NULL, NULL);
}

rc_status rc_store_create(const char *path, const rc_run_meta *meta, rc_store **out,
                          rc_diag *diag) {
  rc_status st = RC_OK;
  rc_store *s = NULL;
  sqlite3 *db = NULL;
  char *sql = NULL, *tmp = NULL;
  bool made_tmp = false;
  int rc = SQLITE_OK, lock_fd = -1;
  struct stat sb;

  *out = NULL;
  st = rc_meta_check(meta, diag);
  if (st != RC_OK) goto cleanup;
  if (lstat(path, &sb) == 0) {
    st = rc_exists_fail(path, &sb, diag);
    goto cleanup;
  }
  /* a -wal or -shm file without its database is what a killed run leaves when
   * its database was deleted: SQLite would replay that old log into the new
   * file, so refuse it instead of mixing two sweeps */
  for (int k = 0; k < 2; k++) {
    char side[4096];
    const char *suffix = k == 0 ? "-wal" : "-shm";
    int w = snprintf(side, sizeof side, "%s%s", path, suffix);
    if (w > 0 && (size_t)w < sizeof side && lstat(side, &sb) == 0) {
      st = rc_diag_fail(diag, RC_ERR_IO,
                        "%s exists without its database %s: the log of an earlier database "
                        "of that name (a killed run whose database was deleted); remove %s%s "
                        "(rm %s-wal %s-shm) or write to another --out",
                        side, path, path, suffix, path, path);
      goto cleanup;
    }
  }

  /* the database is built under a temporary name and linked into place only
   * once its tables and run row are committed: a kill at any moment leaves
   * either no file at path or a complete, resumable one */
  tmp = rc_tmp_name(path);
  if (!tmp) {
    st = rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory creating %s", path);
    goto cleanup;
  }
  rc_unlink_db(tmp); /* a leftover of a killed process with our pid */
  int fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) {
    st = rc_diag_fail(diag, RC_ERR_IO, "cannot create results database %s: %s", path,
                 strerror(errno));
    goto cleanup;
  }
  close(fd);
  made_tmp = true;
  st = rc_store_open_db(tmp, true, true, false, &db, diag);
  if (st != RC_OK) goto cleanup;

  /* the tables, the run and its inputs: all or nothing */
  sql = rc_schema_sql(db, meta);
  if (!sql) {
    rc = SQLITE_NOMEM;
    goto cleanup;
  }
  rc = sqlite3_exec(db, "BEGIN IMMEDIATE", NULL, NULL, NULL);
  if (rc != SQLITE_OK) goto cleanup;
  rc = sqlite3_exec(db, sql, NULL, NULL, NULL);
  if (rc != SQLITE_OK) goto cleanup;
  rc = rc_insert_run(db, meta);
  if (rc == SQLITE_OK) rc = rc_insert_fingerprint(db, meta);
  if (rc != SQLITE_OK) goto cleanup;
  rc = sqlite3_exec(db, "COMMIT", NULL, NULL, NULL);
  if (rc != SQLITE_OK) goto cleanup;
  /* fold the WAL into the file: the file alone is the database */
  rc = sqlite3_wal_checkpoint_v2(db, NULL, SQLITE_CHECKPOINT_TRUNCATE, NULL, NULL);
  if (rc != SQLITE_OK) goto cleanup;
  rc = sqlite3_close(db);
  db = NULL;
  if (rc != SQLITE_OK) goto cleanup;

  /* lock the new file before it has its name; link fails if path appeared */
  st = rc_lock_take(tmp, &lock_fd, diag);
  if (st != RC_OK) goto cleanup;
  if (link(tmp, path) != 0) {
    int err = errno;
    if (err == EEXIST && lstat(path, &sb) == 0)
      st = rc_exists_fail(path, &sb, diag);
    else
      st = rc_diag_fail(diag, RC_ERR_IO, "cannot create results database %s: %s", path,
                   strerror(err));
    goto cleanup;
  }
  rc_unlink_db(tmp);
  made_tmp = false;

  st = rc_store_new(path, meta, &s, diag);
  if (st != RC_OK) goto cleanup;
  s->lock_fd = lock_fd;
  lock_fd = -1;
  st = rc_store_open_db(path, false, true, false, &s->db, diag);
  if (st != RC_OK) goto cleanup;
  st = rc_prepare(s, diag);
cleanup:
  if (rc != SQLITE_OK && st == RC_OK) st = rc_sql_fail(diag, db, rc, "creating", path);
  if (db) {
    rc_rollback(db);
    sqlite3_close(db);
  }
  if (lock_fd >= 0) close(lock_fd);
  if (made_tmp) rc_unlink_db(tmp);
  if (st != RC_OK && s) {
    /* the complete database stays: --resume continues it */
    rc_store_close(s);
    s = NULL;
  }
  sqlite3_free(sql);
  free(tmp);
  *out = s;
  return st;
}

/* ---- resume ---- */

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
                       : c < want_n          ? rc_metric_names[c - s->n_inputs - 2]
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

/* ---- writing ---- */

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

/* ---- the tally tables ---- */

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

int rc_store_write_tally(sqlite3 *db, const char *const *keys, const rc_tally *now,
                         const rc_tally *before) {
  sqlite3_stmt *q = NULL;
  unsigned char s1[8 * RC_XSUM_LIMBS], s2[8 * RC_XSUM_LIMBS];
  int rc = sqlite3_prepare_v2(db, "INSERT OR REPLACE INTO tally_outcome (outcome, n) VALUES (?1, ?2)",
                              -1, &q, NULL);
  for (int o = 0; o < RC_OUTCOME_COUNT_ && rc == SQLITE_OK; o++) {
    if (before ? now->outcome[o] == before->outcome[o] : now->outcome[o] == 0) continue;
    sqlite3_bind_text(q, 1, rc_outcome_names[o], -1, SQLITE_STATIC);
    sqlite3_bind_int64(q, 2, now->outcome[o]);
    rc = sqlite3_step(q);
    rc = rc == SQLITE_DONE ? sqlite3_reset(q) : rc;
  }
  sqlite3_finalize(q);
  q = NULL;
  if (rc != SQLITE_OK) return rc;
  rc = sqlite3_prepare_v2(db,
                          "INSERT OR REPLACE INTO tally_metric (metric, n, min, max, sum, sum2) "
                          "VALUES (?1, ?2, ?3, ?4, ?5, ?6)",
                          -1, &q, NULL);
  for (int k = 0; k < RC_TALLY_METRICS && rc == SQLITE_OK; k++) {
    const rc_tally_metric *m = &now->metric[k];
    if (before ? m->n == before->metric[k].n : m->n == 0) continue;
    rc_xsum_pack(&m->sum, s1);
    rc_xsum_pack(&m->sum2, s2);
    sqlite3_bind_text(q, 1, rc_metric_names[k], -1, SQLITE_STATIC);
    sqlite3_bind_int64(q, 2, m->n);
    rc_bind_real(q, 3, m->min);
    rc_bind_real(q, 4, m->max);
    sqlite3_bind_blob(q, 5, s1, (int)sizeof s1, SQLITE_STATIC);
    sqlite3_bind_blob(q, 6, s2, (int)sizeof s2, SQLITE_STATIC);
    rc = sqlite3_step(q);
    rc = rc == SQLITE_DONE ? sqlite3_reset(q) : rc;
  }
  sqlite3_finalize(q);
  q = NULL;
  if (rc != SQLITE_OK) return rc;
  rc = sqlite3_prepare_v2(db,
                          "INSERT OR REPLACE INTO tally_hist (metric, bin, lo, hi, n) "
                          "VALUES (?1, ?2, ?3, ?4, ?5)",
                          -1, &q, NULL);
  for (int k = 0; k < RC_TALLY_METRICS && rc == SQLITE_OK; k++) {
    if (before && now->metric[k].n == before->metric[k].n) continue;
    for (int b = 0; b < RC_TALLY_HBINS && rc == SQLITE_OK; b++) {
      int64_t v = now->hist[k][b];
      if (before ? v == before->hist[k][b] : v == 0) continue;
      double lo, hi;
      rc_tally_hbin_edges(b, &lo, &hi);
      sqlite3_bind_text(q, 1, rc_metric_names[k], -1, SQLITE_STATIC);
      sqlite3_bind_int(q, 2, b - RC_TALLY_ZERO);
      sqlite3_bind_double(q, 3, lo);
      sqlite3_bind_double(q, 4, hi);
      sqlite3_bind_int64(q, 5, v);
      rc = sqlite3_step(q);
      rc = rc == SQLITE_DONE ? sqlite3_reset(q) : rc;
    }
  }
  sqlite3_finalize(q);
  q = NULL;
  if (rc != SQLITE_OK) return rc;
  rc = sqlite3_prepare_v2(db,
                          "INSERT OR REPLACE INTO tally_bin (input, bin, outcome, n) "
                          "VALUES (?1, ?2, ?3, ?4)",
                          -1, &q, NULL);
  for (int j = 0; j < now->n_inputs && rc == SQLITE_OK; j++)
    for (int b = 0; b < RC_TALLY_BINS && rc == SQLITE_OK; b++)
      for (int o = 0; o < RC_OUTCOME_COUNT_ && rc == SQLITE_OK; o++) {
        int64_t v = now->bin[j][b][o];
        if (before ? v == before->bin[j][b][o] : v == 0) continue;
        sqlite3_bind_text(q, 1, keys[j], -1, SQLITE_STATIC);
        sqlite3_bind_int(q, 2, b);
        sqlite3_bind_text(q, 3, rc_outcome_names[o], -1, SQLITE_STATIC);
        sqlite3_bind_int64(q, 4, v);
        rc = sqlite3_step(q);
        rc = rc == SQLITE_DONE ? sqlite3_reset(q) : rc;
      }
  sqlite3_finalize(q);
  return rc;
}

rc_keep_mode rc_store_db_keep(sqlite3 *db) {
  sqlite3_stmt *q = NULL;
  rc_keep_mode k = RC_KEEP_ALL;
  if (sqlite3_prepare_v2(db, "SELECT keep FROM run WHERE id = 1", -1, &q, NULL) == SQLITE_OK &&
      sqlite3_step(q) == SQLITE_ROW && rc_keep_lookup((const char *)sqlite3_column_text(q, 0)) ==
                                           RC_KEEP_FAILURES)
    k = RC_KEEP_FAILURES;
  sqlite3_finalize(q);
  return k;
}

/* the index of an outcome / metric name, or -1 */
static int rc_outcome_index(const char *name) {
  for (int o = 0; o < RC_OUTCOME_COUNT_ && name; o++)
    if (strcmp(name, rc_outcome_names[o]) == 0) return o;
  return -1;
}

static int rc_metric_index(const char *name) {
  for (int k = 0; k < RC_N_METRICS && name; k++)
    if (strcmp(name, rc_metric_names[k]) == 0) return k;
  return -1;
}

rc_status rc_store_load_tally(sqlite3 *db, const char *path, rc_tally **out, rc_diag *diag) {
  sqlite3_stmt *q = NULL;
  rc_tally *t = NULL;
  char *key[RC_SPREAD_MAX] = {NULL};
  double lo[RC_SPREAD_MAX], hi[RC_SPREAD_MAX];
  int n = 0, bad = 0;
  rc_status st = RC_OK;
  *out = NULL;
  int rc = sqlite3_prepare_v2(db, "SELECT key, lo, hi FROM tally_input ORDER BY j", -1, &q, NULL);
  while ((rc == SQLITE_OK || rc == SQLITE_ROW) && (rc = sqlite3_step(q)) == SQLITE_ROW) {
    if (n >= RC_SPREAD_MAX) {
      bad = 1;
      break;
    }
    key[n] = strdup(rc_or_empty((const char *)sqlite3_column_text(q, 0)));
    lo[n] = sqlite3_column_double(q, 1);
    hi[n] = sqlite3_column_double(q, 2);
    n++;
  }
  if (rc == SQLITE_DONE || rc == SQLITE_ROW) rc = SQLITE_OK;
  sqlite3_finalize(q);
  q = NULL;
  if (rc != SQLITE_OK) goto cleanup;
  if (!(t = rc_tally_new(n, lo, hi))) {
    rc = SQLITE_NOMEM;
    goto cleanup;
  }
  rc = sqlite3_prepare_v2(db, "SELECT outcome, n FROM tally_outcome", -1, &q, NULL);
  while ((rc == SQLITE_OK || rc == SQLITE_ROW) && !bad && (rc = sqlite3_step(q)) == SQLITE_ROW) {
    int o = rc_outcome_index((const char *)sqlite3_column_text(q, 0));
    if (o < 0) bad = 2;
    else t->outcome[o] = sqlite3_column_int64(q, 1);
  }
  if (rc == SQLITE_DONE || rc == SQLITE_ROW) rc = SQLITE_OK;
  sqlite3_finalize(q);
  q = NULL;
  if (rc == SQLITE_OK)
    rc = sqlite3_prepare_v2(db, "SELECT metric, n, min, max, sum, sum2 FROM tally_metric", -1, &q,
                            NULL);
  while ((rc == SQLITE_OK || rc == SQLITE_ROW) && !bad && (rc = sqlite3_step(q)) == SQLITE_ROW) {
    int k = rc_metric_index((const char *)sqlite3_column_text(q, 0));
    if (k < 0) {
      bad = 3;
      break;
    }
    rc_tally_metric *m = &t->metric[k];
    m->n = sqlite3_column_int64(q, 1);
    m->min = rc_column_real(q, 2);
    m->max = rc_column_real(q, 3);
    if (!rc_xsum_unpack(sqlite3_column_blob(q, 4), sqlite3_column_bytes(q, 4), &m->sum) ||
        !rc_xsum_unpack(sqlite3_column_blob(q, 5), sqlite3_column_bytes(q, 5), &m->sum2))
      bad = 3;
  }
  if (rc == SQLITE_DONE || rc == SQLITE_ROW) rc = SQLITE_OK;
  sqlite3_finalize(q);
  q = NULL;
  if (rc == SQLITE_OK)
    rc = sqlite3_prepare_v2(db, "SELECT metric, bin, n FROM tally_hist", -1, &q, NULL);
  while ((rc == SQLITE_OK || rc == SQLITE_ROW) && !bad && (rc = sqlite3_step(q)) == SQLITE_ROW) {
    int k = rc_metric_index((const char *)sqlite3_column_text(q, 0));
    sqlite3_int64 b = sqlite3_column_int64(q, 1) + RC_TALLY_ZERO;
    if (k < 0 || b < 0 || b >= RC_TALLY_HBINS) bad = 4;
    else t->hist[k][b] = sqlite3_column_int64(q, 2);
  }
  if (rc == SQLITE_DONE || rc == SQLITE_ROW) rc = SQLITE_OK;
  sqlite3_finalize(q);
  q = NULL;
  if (rc == SQLITE_OK)
    rc = sqlite3_prepare_v2(db, "SELECT input, bin, outcome, n FROM tally_bin", -1, &q, NULL);
  while ((rc == SQLITE_OK || rc == SQLITE_ROW) && !bad && (rc = sqlite3_step(q)) == SQLITE_ROW) {
    const char *in = (const char *)sqlite3_column_text(q, 0);
    int j = -1;
    for (int i = 0; i < n && in; i++)
      if (strcmp(key[i], in) == 0) j = i;
    sqlite3_int64 b = sqlite3_column_int64(q, 1);
    int o = rc_outcome_index((const char *)sqlite3_column_text(q, 2));
    if (j < 0 || b < 0 || b >= RC_TALLY_BINS || o < 0) bad = 5;
    else t->bin[j][b][o] = sqlite3_column_int64(q, 3);
  }
  if (rc == SQLITE_DONE || rc == SQLITE_ROW) rc = SQLITE_OK;
  sqlite3_finalize(q);
  q = NULL;
cleanup:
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
                                    rc_diag *diag) {
  rc_status st = RC_OK;
  sqlite3_stmt *q = NULL;
  uint64_t next = s->first + s->n_done;
  rc_tally_copy(s->next, s->tally);
  for (size_t i = 0; i < n; i++) rc_tally_add_row(s->next, rows[i].input, &rows[i].res);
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
  if (s->keep == RC_KEEP_FAILURES) return rc_append_failures(s, rows, n, diag);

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

  for (size_t i = 0; i < n; i++) {
    rc = rc_bind_row(s, &rows[i]);
    if (rc != SQLITE_OK) goto cleanup;
    rc = sqlite3_step(s->insert);
    if (rc != SQLITE_DONE) goto cleanup;
    sqlite3_reset(s->insert);
    rc = SQLITE_OK;
  }
  rc = sqlite3_exec(s->db, "COMMIT", NULL, NULL, NULL);
  if (rc != SQLITE_OK) goto cleanup;
  s->n_done += n;
cleanup:
  /* the message first: a rollback resets SQLite's error text */
  if (rc != SQLITE_OK && st == RC_OK)
    st = rc_sql_fail(diag, s->db, rc, "writing results to", s->path);
  if (st == RC_ERR_NOMEM) st = RC_ERR_IO;
  sqlite3_reset(s->insert);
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

rc_status rc_store_put_summary(rc_store *s, const rc_summary_row *rows, size_t n,
                               rc_diag *diag) {
  rc_status st = RC_OK;
  sqlite3_stmt *q = NULL;
  int rc = SQLITE_OK;
  if (!s || !s->db) return rc_diag_fail(diag, RC_ERR_INTERNAL, "summary of a closed store");

  /* the old rows out and the new ones in, all or nothing */
  rc = sqlite3_exec(s->db, "BEGIN IMMEDIATE; DELETE FROM summary", NULL, NULL, NULL);
  if (rc != SQLITE_OK) goto cleanup;
  rc = sqlite3_prepare_v2(s->db,
                          "INSERT INTO summary (section, name, stat, value, text) "
                          "VALUES (?1, ?2, ?3, ?4, ?5)",
                          -1, &q, NULL);
  if (rc != SQLITE_OK) goto cleanup;
  for (size_t i = 0; i < n; i++) {
    sqlite3_bind_text(q, 1, rows[i].section, -1, SQLITE_STATIC);
    sqlite3_bind_text(q, 2, rows[i].name, -1, SQLITE_STATIC);
    sqlite3_bind_text(q, 3, rows[i].stat, -1, SQLITE_STATIC);
    rc_bind_real(q, 4, rows[i].value);
    rc = sqlite3_bind_text(q, 5, rows[i].text, -1, SQLITE_STATIC);
    if (rc != SQLITE_OK) goto cleanup;
    rc = sqlite3_step(q);
    if (rc != SQLITE_DONE) goto cleanup;
    sqlite3_reset(q);
    rc = SQLITE_OK;
  }
  rc = sqlite3_exec(s->db, "COMMIT", NULL, NULL, NULL);
cleanup:
  if (rc != SQLITE_OK) st = rc_sql_fail(diag, s->db, rc, "writing the summary to", s->path);
  sqlite3_finalize(q);
  if (st != RC_OK) rc_rollback(s->db);
  return st;
}

rc_status rc_store_put_sobol(rc_store *s, const rc_sobol_row *rows, size_t n, rc_diag *diag) {
  rc_status st = RC_OK;
  sqlite3_stmt *q = NULL;
  int rc = SQLITE_OK;
  if (!s || !s->db) return rc_diag_fail(diag, RC_ERR_INTERNAL, "sobol indices of a closed store");
  rc = sqlite3_exec(s->db,
                    "BEGIN IMMEDIATE; CREATE TABLE IF NOT EXISTS sobol_indices (\n"
                    "  metric TEXT NOT NULL, unit TEXT, kind TEXT NOT NULL, input TEXT, spread TEXT,\n"
                    "  n INTEGER, used INTEGER, mean REAL, variance REAL,\n"
                    "  S REAL, S_lo REAL, S_hi REAL, ST REAL, ST_lo REAL, ST_hi REAL, warning TEXT);\n"
                    "DELETE FROM sobol_indices",
                    NULL, NULL, NULL);
  if (rc != SQLITE_OK) goto cleanup;
  rc = sqlite3_prepare_v2(s->db,
                          "INSERT INTO sobol_indices VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, "
                          "?10, ?11, ?12, ?13, ?14, ?15, ?16)",
                          -1, &q, NULL);
  if (rc != SQLITE_OK) goto cleanup;
  for (size_t i = 0; i < n; i++) {
    const rc_sobol_row *r = &rows[i];
    const char *text[5] = {r->metric, r->unit, r->kind, r->input, r->spread};
    for (int c = 0; c < 5; c++) sqlite3_bind_text(q, 1 + c, text[c], -1, SQLITE_STATIC);
    sqlite3_bind_int64(q, 6, r->n);
    sqlite3_bind_int64(q, 7, r->used);
    const double v[8] = {r->mean, r->variance, r->S, r->S_lo, r->S_hi, r->ST, r->ST_lo, r->ST_hi};
    for (int c = 0; c < 8; c++) rc_bind_real(q, 8 + c, v[c]);
    rc = sqlite3_bind_text(q, 16, r->warning, -1, SQLITE_STATIC);
    if (rc != SQLITE_OK) goto cleanup;
    rc = sqlite3_step(q);
    if (rc != SQLITE_DONE) goto cleanup;
    sqlite3_reset(q);
    rc = SQLITE_OK;
  }
  rc = sqlite3_exec(s->db, "COMMIT", NULL, NULL, NULL);
cleanup:
  if (rc != SQLITE_OK) st = rc_sql_fail(diag, s->db, rc, "writing the Sobol indices to", s->path);
  sqlite3_finalize(q);
  if (st != RC_OK) rc_rollback(s->db);
  return st;
}

rc_status rc_store_set_max_pages(rc_store *s, int max_pages) {
  char sql[64];
  if (!s || !s->db || max_pages < 1) return RC_ERR_INTERNAL;
  snprintf(sql, sizeof sql, "PRAGMA max_page_count = %d", max_pages);
  return sqlite3_exec(s->db, sql, NULL, NULL, NULL) == SQLITE_OK ? RC_OK : RC_ERR_IO;
}

/* ---- reading ---- */

/* the column is one of the samples table's numeric columns */
static bool rc_known_column(const rc_store *s, const char *column) {
  if (strcmp(column, "idx") == 0) return true;
  for (int j = 0; j < s->n_inputs; j++)
    if (strcmp(column, s->input_key[j]) == 0) return true;
  for (int k = 0; k < RC_N_METRICS; k++)
    if (strcmp(column, rc_metric_names[k]) == 0) return true;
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

rc_keep_mode rc_store_keep(const rc_store *s) { return s ? s->keep : RC_KEEP_ALL; }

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

void rc_store_close(rc_store *s) {
  if (!s) return;
  sqlite3_finalize(s->insert);
  sqlite3_finalize(s->last);
  if (s->db && s->reader) {
    /* a reader leaves the WAL to the writer (it may still be running) */
    sqlite3_close(s->db);
  } else if (s->db) {
    /* fold the WAL into the database file, then close */
    rc_rollback(s->db);
    sqlite3_wal_checkpoint_v2(s->db, NULL, SQLITE_CHECKPOINT_TRUNCATE, NULL, NULL);
    sqlite3_close(s->db);
  }
  /* the lock goes last: closing its descriptor drops every lock of this process
   * on the file, SQLite's too */
  if (s->lock_fd >= 0) close(s->lock_fd);
  for (int j = 0; j < s->n_inputs; j++) free(s->input_key[j]);
  rc_tally_free(s->tally);
  rc_tally_free(s->next);
  free(s->path);
  free(s);
}

/* ---- CSV export ---- */

/* one text field (RFC 4180): quoted when it holds a comma, a quote or a line break */
static void rc_csv_text(FILE *out, const char *t) {
  if (!t) return;
  if (!strpbrk(t, ",\"\r\n")) {
    fputs(t, out);
    return;
  }
  fputc('"', out);
  for (; *t; t++) {
    if (*t == '"') fputc('"', out);
    fputc(*t, out);
  }
  fputc('"', out);
}

/* one field of a result row: integers as such, reals with %.17g, NULL empty */
static void rc_csv_value(FILE *out, sqlite3_stmt *q, int col) {
  switch (sqlite3_column_type(q, col)) {
    case SQLITE_NULL:
      break;
    case SQLITE_INTEGER:
      fprintf(out, "%lld", (long long)sqlite3_column_int64(q, col));
      break;
    case SQLITE_FLOAT: {
      double v = sqlite3_column_double(q, col);
      if (!isnan(v)) fprintf(out, "%.17g", v);
      break;
    }
    case SQLITE_BLOB: { /* the tally's exact sums: hex, as SQL's hex() */
      const unsigned char *b = sqlite3_column_blob(q, col);
      int n = sqlite3_column_bytes(q, col);
      for (int i = 0; i < n && b; i++) fprintf(out, "%02X", b[i]);
      break;
    }
    default:
      rc_csv_text(out, (const char *)sqlite3_column_text(q, col));
      break;
  }
}

/* "SELECT * FROM table ORDER BY <its primary key columns>" (sqlite3_mprintf'ed) */
static int rc_pk_order_sql(sqlite3 *db, const char *table, char **sql) {
  sqlite3_stmt *q = NULL;
  *sql = NULL;
  int rc = sqlite3_prepare_v2(db, "SELECT name FROM pragma_table_info(?1) WHERE pk > 0 ORDER BY pk",
                              -1, &q, NULL);
  if (rc == SQLITE_OK) rc = sqlite3_bind_text(q, 1, table, -1, SQLITE_STATIC);
  char *s = rc == SQLITE_OK ? sqlite3_mprintf("SELECT * FROM \"%w\"", table) : NULL;
  int k = 0;
  while (rc == SQLITE_OK && s && (rc = sqlite3_step(q)) == SQLITE_ROW) {
    char *t = sqlite3_mprintf("%s%s\"%w\"", s, k++ ? ", " : " ORDER BY ",
                              (const char *)sqlite3_column_text(q, 0));
    sqlite3_free(s);
    s = t;
    rc = SQLITE_OK;
  }
  if (rc == SQLITE_DONE) rc = SQLITE_OK;
  sqlite3_finalize(q);
  if (rc == SQLITE_OK && !s) rc = SQLITE_NOMEM;
  if (rc != SQLITE_OK) sqlite3_free(s);
  else *sql = s;
  return rc;
}

rc_status rc_store_export_csv(const char *path, const char *table, bool header, FILE *out,
                              rc_diag *diag) {
  rc_status st = RC_OK;
  sqlite3 *db = NULL;
  sqlite3_stmt *q = NULL;
  const char *sql = NULL;
  int rc = SQLITE_OK;

  /* a sweep's database, or a tuning's (no application id, tune_ tables: see
   * optimize/rc_tune_db.h): any table it holds */
  st = rc_store_open_db(path, false, false, false, &db, diag);
  if (st == RC_ERR_IO && db == NULL) {
    rc_diag first = *diag;
    st = rc_store_open_db(path, false, false, true, &db, diag);
    sqlite3_int64 tune = 0;
    if (st == RC_OK &&
        (rc_query_int(db, "SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name "
                          "LIKE 'tune\\_%' ESCAPE '\\'",
                      &tune, NULL) != SQLITE_OK ||
         tune == 0)) {
      *diag = first;
      st = RC_ERR_IO;
    } else if (st != RC_OK) {
      *diag = first;
    }
  }
  if (st != RC_OK) goto cleanup;
  if (!table) table = "samples";
  /* the names of the tables in the file, for the check and the message */
  char names[1024] = "";
  bool found = false;
  bool view = false;
  rc = sqlite3_prepare_v2(db, "SELECT name, type FROM sqlite_master WHERE type IN ('table', "
                          "'view') AND name NOT LIKE 'sqlite_%' ORDER BY name", -1, &q, NULL);
  if (rc != SQLITE_OK) goto cleanup;
  while ((rc = sqlite3_step(q)) == SQLITE_ROW) {
    const char *nm = (const char *)sqlite3_column_text(q, 0);
    const char *ty = (const char *)sqlite3_column_text(q, 1);
    if (!nm) continue;
    if (strcmp(nm, table) == 0) {
      found = true;
      view = ty && strcmp(ty, "view") == 0; /* in its own order */
    }
    size_t len = strlen(names);
    snprintf(names + len, sizeof names - len, "%s%s", len ? ", " : "", nm);
  }
  if (rc != SQLITE_DONE) goto cleanup;
  rc = SQLITE_OK;
  sqlite3_finalize(q);
  q = NULL;
  if (!found) {
    st = rc_diag_fail(diag, RC_ERR_VALUE, "%s has no table \"%s\" to export; its tables: %s", path,
                 table, names[0] ? names : "none");
    goto cleanup;
  }
  /* the table's columns as stored, in their order (the samples table holds only
   * what a sample is: idx, inputs, outcome, metrics); rows in sample order or
   * as written */
  char *own = NULL;
  if (strcmp(table, "samples") == 0)
    sql = "SELECT * FROM samples ORDER BY idx";
  else if (strcmp(table, "summary") == 0)
    sql = "SELECT section, name, stat, value, text FROM summary ORDER BY rowid";
  else if (view)
    sql = own = sqlite3_mprintf("SELECT * FROM \"%w\"", table);
  else
    sql = own = sqlite3_mprintf("SELECT * FROM \"%w\" ORDER BY rowid", table);
  if (!sql) {
    rc = SQLITE_NOMEM;
    goto cleanup;
  }
  rc = sqlite3_prepare_v2(db, sql, -1, &q, NULL);
  sqlite3_free(own);
  own = NULL;
  if (rc != SQLITE_OK && strcmp(table, "samples") != 0 && strcmp(table, "summary") != 0) {
    /* a WITHOUT ROWID table (the tally_* of --keep failures): its primary key order */
    rc = rc_pk_order_sql(db, table, &own);
    if (rc == SQLITE_OK) rc = sqlite3_prepare_v2(db, own, -1, &q, NULL);
    sqlite3_free(own);
  }
  if (rc != SQLITE_OK) goto cleanup;

  int n = sqlite3_column_count(q);
  if (header) {
    for (int c = 0; c < n; c++) {
      if (c) fputc(',', out);
      rc_csv_text(out, sqlite3_column_name(q, c));
    }
    fputc('\n', out);
  }
  /* stream the rows: a sweep's table does not fit in memory */
  errno = 0;
  while ((rc = sqlite3_step(q)) == SQLITE_ROW) {
    for (int c = 0; c < n; c++) {
      if (c) fputc(',', out);
      rc_csv_value(out, q, c);
    }
    if (fputc('\n', out) == EOF || ferror(out)) break;
  }
  if (ferror(out)) {
    rc = SQLITE_OK;
    st = rc_diag_fail(diag, RC_ERR_IO, "cannot write the CSV export of %s: %s", path,
                 errno ? strerror(errno) : "write error");
    goto cleanup;
  }
  if (rc != SQLITE_DONE) goto cleanup;
  rc = SQLITE_OK;
cleanup:
  if (rc != SQLITE_OK && st == RC_OK) st = rc_sql_fail(diag, db, rc, "exporting", path);
  sqlite3_finalize(q);
  sqlite3_close(db);
  return st;
}

/* ---- reading a database: reports ---- */

rc_status rc_store_open_read(const char *path, bool foreign_ok, rc_store **out, rc_diag *diag) {
  rc_status st = RC_OK;
  sqlite3_stmt *q = NULL;
  rc_store *s = NULL;
  int rc = SQLITE_OK;

  *out = NULL;
  s = calloc(1, sizeof *s);
  if (s) s->lock_fd = -1;
  if (!s || !(s->path = strdup(path))) {
    free(s);
    return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory opening %s", path);
  }
  s->reader = true;
  st = rc_store_open_db(path, false, false, foreign_ok, &s->db, diag);
  if (st != RC_OK) goto cleanup;

  /* the inputs name the samples table's input columns */
  if (rc_store_has_table(s, "inputs")) {
    rc = sqlite3_prepare_v2(s->db, "SELECT key FROM inputs ORDER BY j", -1, &q, NULL);
    if (rc != SQLITE_OK) goto cleanup;
    while ((rc = sqlite3_step(q)) == SQLITE_ROW) {
      if (s->n_inputs >= RC_SPREAD_MAX) {
        st = rc_diag_fail(diag, RC_ERR_VALUE, "%s has more than %d sampled inputs", path,
                     RC_SPREAD_MAX);
        rc = SQLITE_OK;
        goto cleanup;
      }
      const char *key = (const char *)sqlite3_column_text(q, 0);
      if (!(s->input_key[s->n_inputs] = strdup(rc_or_empty(key)))) {
        rc = SQLITE_NOMEM;
        goto cleanup;
      }
      s->n_inputs++;
    }
    if (rc != SQLITE_DONE) goto cleanup;
    rc = SQLITE_OK;
  }
  if (rc_store_has_table(s, "run")) s->keep = rc_store_db_keep(s->db);
  if (rc_store_has_table(s, "samples")) {
    sqlite3_int64 count = 0;
    rc = rc_query_int(s->db,
                      s->keep == RC_KEEP_FAILURES
                          ? "SELECT coalesce(sum(\"end\" - \"first\"), 0) FROM done"
                          : "SELECT count(*) FROM samples",
                      &count, NULL);
    if (rc != SQLITE_OK) goto cleanup;
    s->n_done = (uint64_t)count;
  }
cleanup:
  if (rc != SQLITE_OK && st == RC_OK) st = rc_sql_fail(diag, s->db, rc, "reading", path);
  sqlite3_finalize(q);
  if (st != RC_OK) {
    rc_store_close(s);
    s = NULL;
  }
  *out = s;
  return st;
}

rc_status rc_store_open_write(const char *path, rc_store **out, rc_diag *diag) {
  rc_status st = rc_store_open_read(path, false, out, diag);
  if (st != RC_OK) return st;
  if (access(path, W_OK) != 0 ||
      sqlite3_exec((*out)->db, "PRAGMA query_only = 0", NULL, NULL, NULL) != SQLITE_OK) {
    rc_store_close(*out);
    *out = NULL;
    return rc_diag_fail(diag, RC_ERR_IO, "cannot write to results database %s", path);
  }
  (*out)->reader = false;
  return RC_OK;
}

bool rc_store_has_table(rc_store *s, const char *table) {
  sqlite3_stmt *q = NULL;
  bool found = false;
  if (!s || !s->db || !table) return false;
  if (sqlite3_prepare_v2(s->db,
                         "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = ?1", -1,
                         &q, NULL) == SQLITE_OK &&
      sqlite3_bind_text(q, 1, table, -1, SQLITE_STATIC) == SQLITE_OK)
    found = sqlite3_step(q) == SQLITE_ROW;
  sqlite3_finalize(q);
  return found;
}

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

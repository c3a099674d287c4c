/* rc_store_create.c - a new results database: the study fingerprint, the
 * checks of a run's metadata, the schema (tables, tally tables, Sobol views), the
 * run row, and the build-under-a-private-name-then-link that every new
 * database file of railcal shares (the sweep's, a tune's --db, a rare estimate's). */
#include "results/rc_store.h"
#include "results/rc_store_impl.h"

#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <sqlite3.h>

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

/* the key names a reserved column (idx, outcome, a metric), case-insensitively */
static bool rc_reserved_column(const char *key) {
  if (sqlite3_stricmp(key, "idx") == 0 || sqlite3_stricmp(key, "outcome") == 0) return true;
  for (int k = 0; k < RC_N_METRICS; k++)
    if (sqlite3_stricmp(key, rc_store_metric_names[k]) == 0) return true;
  return false;
}

/* what create and resume need of a run's metadata */
rc_status rc_meta_check(const rc_run_meta *m, rc_diag *diag) {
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

/* the statements an appending store reuses */
rc_status rc_prepare(rc_store *s, rc_diag *diag) {
  rc_status st = RC_OK;
  char *sql = NULL;
  int rc = SQLITE_OK;
  sqlite3_str *b = sqlite3_str_new(s->db);

  /* INSERT INTO samples ("idx", "<key>"..., "outcome", "<metric>"...) VALUES (?, ...) */
  sqlite3_str_appendall(b, "INSERT INTO samples (\"idx\"");
  for (int j = 0; j < s->n_inputs; j++) sqlite3_str_appendf(b, ", \"%w\"", s->input_key[j]);
  sqlite3_str_appendall(b, ", \"outcome\"");
  for (int k = 0; k < RC_N_METRICS; k++) sqlite3_str_appendf(b, ", \"%w\"", rc_store_metric_names[k]);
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
  if (rc != SQLITE_OK) goto cleanup;
  /* the same columns from the pending batch, a whole batch a statement */
  rc = rc_store_batch_register(s);
  if (rc != SQLITE_OK) goto cleanup;
  sqlite3_free(sql);
  b = sqlite3_str_new(s->db);
  sqlite3_str_appendall(b, "INSERT INTO samples (\"idx\"");
  for (int j = 0; j < s->n_inputs; j++) sqlite3_str_appendf(b, ", \"%w\"", s->input_key[j]);
  sqlite3_str_appendall(b, ", \"outcome\"");
  for (int k = 0; k < RC_N_METRICS; k++) sqlite3_str_appendf(b, ", \"%w\"", rc_store_metric_names[k]);
  sqlite3_str_appendall(b, ") SELECT * FROM " RC_BATCH_TABLE);
  rc = sqlite3_str_errcode(b);
  sql = sqlite3_str_finish(b);
  if (rc != SQLITE_OK) goto cleanup;
  rc = sqlite3_prepare_v3(s->db, sql, -1, SQLITE_PREPARE_PERSISTENT, &s->insert_batch, NULL);
cleanup:
  if (rc != SQLITE_OK) st = rc_sql_fail(diag, s->db, rc, "preparing", s->path);
  sqlite3_free(sql);
  return st;
}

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
    sqlite3_str_appendf(b, ",\n  \"%w\" REAL", rc_store_metric_names[k]);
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

/* what is wrong with a path given for a new database that exists already */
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
                   "%s already exists: %s; it is never overwritten: write to another --out",
                   path, probe.msg);
  return rc_diag_fail(diag, RC_ERR_IO,
                 "%s already exists: continue its run with --resume, or write to another --out",
                 path);
}

char *rc_tmp_name(const char *path, const char *tag) {
  const char *slash = strrchr(path, '/');
  size_t dir = slash ? (size_t)(slash - path) + 1 : 0;
  size_t n = strlen(path) + strlen(tag) + 48;
  char *t = malloc(n);
  if (t) snprintf(t, n, "%.*s.%s.%s-%ld", (int)dir, path, path + dir, tag, (long)getpid());
  return t;
}

/* the study's fingerprint into the run row (results/rc_merge.h) */
static int rc_insert_fingerprint(sqlite3 *db, const rc_run_meta *m) {
  char fp[RC_FINGERPRINT_SIZE], sql[96];
  rc_run_fingerprint(m, fp);
  snprintf(sql, sizeof sql, "UPDATE run SET fingerprint = '%s' WHERE id = 1", fp);
  return sqlite3_exec(db, sql, NULL, NULL, NULL);
}

/* a -wal or -shm file without its database is what a killed run leaves when
 * its database was deleted: SQLite would replay that old log into the new
 * file, so refuse it instead of mixing two runs */
rc_status rc_check_leftover_log(const char *path, const char *option, rc_diag *diag) {
  struct stat sb;
  for (int k = 0; k < 2; k++) {
    char side[4096];
    const char *suffix = k == 0 ? "-wal" : "-shm";
    int w = snprintf(side, sizeof side, "%s%s", path, suffix);
    if (w > 0 && (size_t)w < sizeof side && lstat(side, &sb) == 0)
      return rc_diag_fail(diag, RC_ERR_IO,
                          "%s exists without its database %s: the log of an earlier database "
                          "of that name (a killed run whose database was deleted); remove %s%s "
                          "(rm %s-wal %s-shm) or write to another %s",
                          side, path, path, suffix, path, path, option);
  }
  return RC_OK;
}

rc_status rc_tmp_make(const char *path, const char *tag, const char *what, char **tmp,
                      rc_diag *diag) {
  *tmp = rc_tmp_name(path, tag);
  if (!*tmp) return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory creating %s", path);
  rc_unlink_db(*tmp); /* a leftover of a killed process with our pid */
  int fd = open(*tmp, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd >= 0) {
    close(fd);
    return RC_OK;
  }
  rc_status st = rc_diag_fail(diag, RC_ERR_IO, "cannot create %s%s: %s", what, path,
                              strerror(errno));
  free(*tmp);
  *tmp = NULL;
  return st;
}

rc_status rc_tmp_link(const char *tmp, const char *path, const char *what, int *lock_fd,
                      bool *lost, rc_diag *diag) {
  *lost = false;
  /* locked before it is at path: no other process ever finds it unlocked */
  rc_status st = rc_lock_take(tmp, lock_fd, diag);
  if (st != RC_OK) return st;
  if (link(tmp, path) == 0) return RC_OK;
  int err = errno;
  rc_lock_drop(*lock_fd);
  *lock_fd = -1;
  if (err == EEXIST) {
    *lost = true;
    return RC_OK;
  }
  return rc_diag_fail(diag, RC_ERR_IO, "cannot create %s%s: %s", what, path, strerror(err));
}

/* the whole file at path on the disk (fsync); false when that fails */
static bool rc_sync_file(const char *path) {
  int fd = open(path, O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  bool ok = fsync(fd) == 0;
  return close(fd) == 0 && ok;
}

/* the journal mode a PRAGMA journal_mode answers, into user (char[8]) */
static int rc_mode_row(void *user, int n, char **value, char **name) {
  (void)name;
  snprintf(user, 8, "%s", n > 0 && value[0] ? value[0] : "");
  return 0;
}

/* the new, empty, private file tmp opened for its build: no syncs, its page
 * size (RC_STORE_PAGE_SIZE), then WAL (the journal mode stays in the file);
 * errors name path */
static rc_status rc_open_tmp(const char *tmp, const char *path, sqlite3 **db, rc_diag *diag) {
  char mode[8] = "", page[32];
  int rc = sqlite3_open_v2(tmp, db, SQLITE_OPEN_READWRITE, NULL);
  if (rc == SQLITE_OK) rc = sqlite3_exec(*db, "PRAGMA synchronous=OFF", NULL, NULL, NULL);
  /* the page size first: it is fixed once the file is in WAL mode */
  snprintf(page, sizeof page, "PRAGMA page_size=%d", RC_STORE_PAGE_SIZE);
  if (rc == SQLITE_OK) rc = sqlite3_exec(*db, page, NULL, NULL, NULL);
  if (rc == SQLITE_OK) rc = sqlite3_exec(*db, "PRAGMA journal_mode=WAL", rc_mode_row, mode, NULL);
  rc_status st = RC_OK;
  if (rc != SQLITE_OK)
    st = rc_sql_fail(diag, *db, rc, "creating", path);
  else if (sqlite3_stricmp(mode, "wal") != 0)
    st = rc_diag_fail(diag, RC_ERR_IO, "cannot put %s into WAL mode (journal mode is %s)", path,
                      mode);
  if (st != RC_OK) {
    sqlite3_close(*db);
    *db = NULL;
  }
  return st;
}

/* the tables, the run and its inputs in the new file tmp, all or nothing, with
 * the WAL folded into the file (the file alone is the database), synced once
 * as a whole; errors name path. The file is private until it is linked into
 * place, so its build syncs nothing (synchronous=OFF: the switch to WAL, the
 * commit and the checkpoint would sync it 8 times, about 20 ms on a busy disk) */
static rc_status rc_build_tmp(const char *tmp, const char *path, const rc_run_meta *meta,
                              rc_diag *diag) {
  sqlite3 *db = NULL;
  int rc = SQLITE_OK;
  rc_status st = rc_open_tmp(tmp, path, &db, diag);
  if (st != RC_OK) return st;
  char *sql = rc_schema_sql(db, meta);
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
  rc = sqlite3_wal_checkpoint_v2(db, NULL, SQLITE_CHECKPOINT_TRUNCATE, NULL, NULL);
  if (rc != SQLITE_OK) goto cleanup;
  rc = sqlite3_close(db);
  db = NULL;
  if (rc == SQLITE_OK && !rc_sync_file(tmp)) {
    sqlite3_free(sql);
    return rc_diag_fail(diag, RC_ERR_IO, "cannot create results database %s: %s", path,
                        strerror(errno));
  }
cleanup:
  if (rc != SQLITE_OK) st = rc_sql_fail(diag, db, rc, "creating", path);
  if (db) {
    rc_rollback(db);
    sqlite3_close(db);
  }
  sqlite3_free(sql);
  return st;
}

/* the new file, locked, linked to path: link fails if path appeared meanwhile */
static rc_status rc_link_new(const char *tmp, const char *path, int *lock_fd, rc_diag *diag) {
  struct stat sb;
  bool lost = false;
  rc_status st = rc_tmp_link(tmp, path, "results database ", lock_fd, &lost, diag);
  if (st == RC_OK && lost) {
    if (lstat(path, &sb) == 0) return rc_exists_fail(path, &sb, diag);
    return rc_diag_fail(diag, RC_ERR_IO, "cannot create results database %s: %s", path,
                        strerror(EEXIST));
  }
  return st;
}

rc_status rc_store_create(const char *path, const rc_run_meta *meta, rc_store **out,
                          rc_diag *diag) {
  rc_status st = RC_OK;
  rc_store *s = NULL;
  char *tmp = NULL;
  bool made_tmp = false;
  int lock_fd = -1;
  struct stat sb;

  *out = NULL;
  st = rc_meta_check(meta, diag);
  if (st != RC_OK) goto cleanup;
  if (lstat(path, &sb) == 0) {
    st = rc_exists_fail(path, &sb, diag);
    goto cleanup;
  }
  st = rc_check_leftover_log(path, "--out", diag);
  if (st != RC_OK) goto cleanup;

  /* the database is built under a temporary name and linked into place only
   * once its tables and run row are committed: a kill at any moment leaves
   * either no file at path or a complete, resumable one */
  st = rc_tmp_make(path, "tmp", "results database ", &tmp, diag);
  if (st != RC_OK) goto cleanup;
  made_tmp = true;
  st = rc_build_tmp(tmp, path, meta, diag);
  if (st == RC_OK) st = rc_link_new(tmp, path, &lock_fd, diag);
  if (st != RC_OK) goto cleanup;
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
  rc_lock_drop(lock_fd);
  if (made_tmp) rc_unlink_db(tmp);
  if (st != RC_OK && s) {
    /* the complete database stays: --resume continues it */
    rc_store_close(s);
    s = NULL;
  }
  free(tmp);
  *out = s;
  return st;
}

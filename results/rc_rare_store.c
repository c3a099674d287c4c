/* rc_rare_store.c - the SQLite tables of a subset simulation. */
#include "results/rc_rare_store.h"

#include <errno.h>
#include <fcntl.h>
#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/rc_enums.h"
#include "results/rc_store_impl.h"

struct rc_rare_store {
  sqlite3 *db;
  bool borrowed; /* db is a report's open store's connection: not closed here */
  int lock_fd;   /* a writer's lock (rc_lock_take), -1 for a reader */
  int d;
  char *key[RC_RARE_MAX_INPUTS];
};

static const char *const rc_rare_end_names[] = {"going", "reached", "max_levels", "stalled"};

static rc_status rc_rare_sql_fail(rc_rare_store *s, rc_diag *diag, const char *what) {
  return rc_diag_fail(diag, RC_ERR_IO, "rare database: %s: %s", what,
                      s && s->db ? sqlite3_errmsg(s->db) : "cannot open");
}

static rc_status rc_exec(rc_rare_store *s, const char *sql, rc_diag *diag) {
  char *err = NULL;
  if (sqlite3_exec(s->db, sql, NULL, NULL, &err) == SQLITE_OK) return RC_OK;
  rc_status st = rc_diag_fail(diag, RC_ERR_IO, "rare database: %s", err ? err : "error");
  sqlite3_free(err);
  return st;
}

/* a double-quoted SQL identifier */
static void rc_ident(char *buf, size_t size, const char *name) {
  size_t o = 0;
  if (o + 1 < size) buf[o++] = '"';
  for (const char *p = name; *p && o + 3 < size; p++) {
    if (*p == '"') buf[o++] = '"';
    buf[o++] = *p;
  }
  if (o + 1 < size) buf[o++] = '"';
  buf[o] = '\0';
}

/* a writer's connection, after the writer's lock: one writer at a time (a
 * second, or a file a reader without write access holds, is refused naming
 * the other's pid), the lock shared with a store of this process that holds it
 * already (a tune's --db) */
static rc_status rc_open_db(const char *path, int flags, rc_rare_store **out, rc_diag *diag) {
  rc_rare_store *s = calloc(1, sizeof *s);
  if (!s) return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory");
  s->lock_fd = -1;
  rc_status lk = rc_lock_take(path, &s->lock_fd, diag);
  if (lk != RC_OK) {
    free(s);
    return lk;
  }
  if (sqlite3_open_v2(path, &s->db, flags, NULL) != SQLITE_OK) {
    rc_status st = rc_diag_fail(diag, RC_ERR_IO, "cannot open the rare database %s: %s", path,
                                s->db ? sqlite3_errmsg(s->db) : "out of memory");
    rc_rare_store_close(s);
    return st;
  }
  sqlite3_busy_timeout(s->db, 5000);
  /* the lock again once the file is in WAL mode (a new file's connection
   * unlocked the whole file on the way) */
  if ((rc_exec(s, "PRAGMA journal_mode=WAL", diag) != RC_OK ||
       rc_exec(s, "PRAGMA synchronous=NORMAL", diag) != RC_OK ||
       rc_lock_renew(s->lock_fd, path, diag) != RC_OK)) {
    rc_rare_store_close(s);
    return RC_ERR_IO;
  }
  *out = s;
  return RC_OK;
}

/* a reader's connection: the open store's of the same file in this process
 * (a report's), else the one read-only open of railcal's files (no file made
 * beside it, read permission is enough: results/rc_store_open.c) */
static rc_status rc_open_reader(const char *path, rc_rare_store **out, rc_diag *diag) {
  rc_rare_store *s = calloc(1, sizeof *s);
  if (!s) return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory");
  s->lock_fd = -1;
  s->db = rc_store_reader_db(path);
  s->borrowed = s->db != NULL;
  rc_status st = s->db ? RC_OK : rc_store_open_db(path, false, false, true, &s->db, diag);
  if (st != RC_OK) {
    free(s);
    return st;
  }
  *out = s;
  return RC_OK;
}

static rc_status rc_put_meta(rc_rare_store *s, const char *key, const char *value, rc_diag *diag) {
  sqlite3_stmt *q = NULL;
  if (sqlite3_prepare_v2(s->db, "INSERT OR REPLACE INTO rare_meta(key, value) VALUES (?, ?)", -1,
                         &q, NULL) != SQLITE_OK)
    return rc_rare_sql_fail(s, diag, "meta");
  sqlite3_bind_text(q, 1, key, -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(q, 2, value ? value : "", -1, SQLITE_TRANSIENT);
  int rc = sqlite3_step(q);
  sqlite3_finalize(q);
  return rc == SQLITE_DONE ? RC_OK : rc_rare_sql_fail(s, diag, "meta");
}

/* the tables: meta, inputs, levels, samples with a column per input */
static rc_status rc_create_tables(rc_rare_store *s, const rc_rare_meta *m, rc_diag *diag) {
  rc_status st = rc_exec(
      s,
      "CREATE TABLE rare_meta(key TEXT PRIMARY KEY, value TEXT);"
      "CREATE TABLE rare_inputs(j INTEGER PRIMARY KEY, key TEXT, unit TEXT, dist TEXT);"
      "CREATE TABLE rare_levels(run INTEGER, level INTEGER, threshold REAL, p_cond REAL,"
      " n INTEGER, chains INTEGER, runs INTEGER, proposed INTEGER, moved INTEGER, accept REAL,"
      " failures INTEGER, gamma REAL, delta REAL, g_min REAL, g_max REAL, end_ TEXT,"
      " cov_lineage REAL, dof REAL, lineages INTEGER, PRIMARY KEY(run, level));",
      diag);
  char sql[16384], id[256];
  int o = snprintf(sql, sizeof sql,
                   "CREATE TABLE rare_samples(run INTEGER, level INTEGER, k INTEGER, chain INTEGER,"
                   " step INTEGER, fresh INTEGER, eval_id INTEGER, g REAL, outcome TEXT, x BLOB");
  for (int j = 0; j < m->d && o < (int)sizeof sql - 300; j++) {
    rc_ident(id, sizeof id, m->key[j]);
    o += snprintf(sql + o, sizeof sql - (size_t)o, ", %s REAL", id);
  }
  snprintf(sql + o, sizeof sql - (size_t)o, ", lineage INTEGER, PRIMARY KEY(run, level, k))");
  if (st == RC_OK) st = rc_exec(s, sql, diag);
  const char *kv[][2] = {{"version", m->version},       {"param_file", m->param_file},
                         {"param_text", m->param_text}, {"fingerprint", m->fingerprint},
                         {"build_flags", m->build_flags}, {"options", m->options},
                         {"seed", m->seed},             {"n_level", m->n_level},
                         {"failures", m->failures},     {"overrides", m->overrides},
                         {"status", "running"}};
  for (size_t k = 0; k < sizeof kv / sizeof kv[0] && st == RC_OK; k++)
    st = rc_put_meta(s, kv[k][0], kv[k][1], diag);
  for (int j = 0; j < m->d && st == RC_OK; j++) {
    sqlite3_stmt *q = NULL;
    if (sqlite3_prepare_v2(s->db, "INSERT INTO rare_inputs VALUES (?, ?, ?, ?)", -1, &q, NULL) !=
        SQLITE_OK)
      return rc_rare_sql_fail(s, diag, "inputs");
    sqlite3_bind_int(q, 1, j);
    sqlite3_bind_text(q, 2, m->key[j], -1, SQLITE_STATIC);
    sqlite3_bind_text(q, 3, m->unit[j] ? m->unit[j] : "-", -1, SQLITE_STATIC);
    sqlite3_bind_text(q, 4, m->dist[j] ? m->dist[j] : "", -1, SQLITE_STATIC);
    if (sqlite3_step(q) != SQLITE_DONE) st = rc_rare_sql_fail(s, diag, "inputs");
    sqlite3_finalize(q);
  }
  return st;
}

/* "cannot read": what SQLite said (a locked, damaged or unreadable file is no
 * wrong kind of database) */
static rc_status rc_read_fail(rc_rare_store *s, const char *path, rc_diag *diag) {
  return rc_diag_fail(diag, RC_ERR_IO, "cannot read the rare database %s: %s", path,
                      sqlite3_errmsg(s->db));
}

/* the inputs' keys into s; a file without rare_inputs is not a rare database */
static rc_status rc_read_inputs(rc_rare_store *s, const char *path, rc_diag *diag) {
  sqlite3_stmt *q = NULL;
  int rc = sqlite3_prepare_v2(s->db,
                              "SELECT count(*) FROM sqlite_master WHERE type = 'table' AND "
                              "name = 'rare_inputs'",
                              -1, &q, NULL);
  sqlite3_int64 has = 0;
  if (rc == SQLITE_OK && (rc = sqlite3_step(q)) == SQLITE_ROW) {
    has = sqlite3_column_int64(q, 0);
    rc = SQLITE_OK;
  }
  sqlite3_finalize(q);
  q = NULL;
  if (rc != SQLITE_OK) return rc_read_fail(s, path, diag);
  if (!has) {
    /* a sweep's database (railcal batch) has samples */
    bool sweep = rc_db_has_table(s->db, "samples");
    return rc_diag_fail(diag, RC_ERR_IO, "%s is not a railcal rare database (no rare_inputs "
                        "table)%s",
                        path,
                        sweep ? ": it is a sweep's (railcal batch); continue that with "
                                "railcal batch ... --resume"
                              : "");
  }
  if (sqlite3_prepare_v2(s->db, "SELECT key FROM rare_inputs ORDER BY j", -1, &q, NULL) !=
      SQLITE_OK)
    return rc_read_fail(s, path, diag);
  while ((rc = sqlite3_step(q)) == SQLITE_ROW && s->d < RC_RARE_MAX_INPUTS) {
    const char *k = (const char *)sqlite3_column_text(q, 0);
    if (!(s->key[s->d] = strdup(k ? k : ""))) {
      sqlite3_finalize(q);
      return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory reading %s", path);
    }
    s->d++;
  }
  rc_status st = rc == SQLITE_DONE || rc == SQLITE_ROW ? RC_OK : rc_read_fail(s, path, diag);
  sqlite3_finalize(q);
  return st;
}

void (*rc_rare_store_create_seam)(const char *point);

/* the test seam's pause at point, when a test set it */
static void rc_rare_seam(const char *point) {
  if (rc_rare_store_create_seam) rc_rare_store_create_seam(point);
}

/* the whole new file built at tmp: WAL mode, the tables and meta rows in one
 * transaction, the WAL folded into the file (which the checkpoint syncs) and
 * closed; errors name path */
static rc_status rc_rare_build(const char *tmp, const char *path, const rc_rare_meta *meta,
                               rc_diag *diag) {
  rc_rare_store b = {.lock_fd = -1};
  rc_status st = RC_OK;
  if (sqlite3_open_v2(tmp, &b.db, SQLITE_OPEN_READWRITE, NULL) != SQLITE_OK)
    st = rc_diag_fail(diag, RC_ERR_IO, "cannot create the rare database %s: %s", path,
                      b.db ? sqlite3_errmsg(b.db) : "out of memory");
  if (st == RC_OK) st = rc_exec(&b, "PRAGMA journal_mode=WAL; PRAGMA synchronous=NORMAL", diag);
  if (st == RC_OK) st = rc_exec(&b, "BEGIN", diag);
  if (st == RC_OK) st = rc_create_tables(&b, meta, diag);
  if (st == RC_OK) st = rc_exec(&b, "COMMIT", diag);
  if (st == RC_OK &&
      sqlite3_wal_checkpoint_v2(b.db, NULL, SQLITE_CHECKPOINT_TRUNCATE, NULL, NULL) != SQLITE_OK)
    st = rc_rare_sql_fail(&b, diag, "checkpoint");
  if (st != RC_OK && b.db) rc_rollback(b.db);
  if (sqlite3_close(b.db) != SQLITE_OK && st == RC_OK)
    st = rc_rare_sql_fail(&b, diag, "close");
  return st;
}

/* a new database at path, all or nothing: built whole under a private name
 * beside it (".NAME.rare-PID"), locked, and linked into place only if nothing
 * is at path (a link never replaces), so that of two estimates creating the
 * same new file one gets it and the other removes only its own private file;
 * a kill leaves no file at path. *lost: something appeared at path meanwhile
 * (the caller treats it as an existing file, *out NULL); else *out is the store
 * on the new file, which holds its lock from before it was at path */
static rc_status rc_rare_create(const char *path, const rc_rare_meta *meta, rc_rare_store **out,
                                bool *lost, rc_diag *diag) {
  char *tmp = NULL;
  int fd = -1;
  *lost = false;
  *out = NULL;
  /* not over the log of a deleted database, as batch */
  rc_status st = rc_check_leftover_log(path, "--out", diag);
  if (st == RC_OK) st = rc_tmp_make(path, "rare", "the rare database ", &tmp, diag);
  if (st != RC_OK) return st;
  st = rc_rare_build(tmp, path, meta, diag);
  if (st == RC_OK) rc_rare_seam("built");
  if (st == RC_OK) st = rc_tmp_link(tmp, path, "the rare database ", &fd, lost, diag);
  rc_unlink_db(tmp);
  free(tmp);
  if (st != RC_OK || *lost) return st;
  rc_rare_seam("linked");
  /* the connection, sharing the lock taken on the private file */
  rc_rare_store *s = NULL;
  st = rc_open_db(path, SQLITE_OPEN_READWRITE, &s, diag);
  if (st == RC_OK) st = rc_read_inputs(s, path, diag);
  if (st != RC_OK) {
    rc_rare_store_close(s);
    s = NULL;
    /* the new file this process linked and still holds goes (it holds no
     * level); one another process took meanwhile, never */
    if (rc_lock_renew(fd, path, NULL) == RC_OK) rc_unlink_db(path);
  }
  rc_lock_drop(fd);
  *out = s;
  return st;
}

/* path exists, so no new estimate goes there: a file another railcal process
 * writes is refused naming it (it may be an estimate being created), any other
 * as existing */
static rc_status rc_rare_exists(const char *path, rc_diag *diag) {
  struct stat sb;
  if (stat(path, &sb) == 0 && S_ISREG(sb.st_mode) && access(path, W_OK) == 0) {
    int fd = -1;
    rc_status st = rc_lock_take(path, &fd, diag);
    rc_lock_drop(fd);
    if (st != RC_OK) return st;
  }
  return rc_diag_fail(diag, RC_ERR_IO, "%s exists: give --resume to continue its estimate, "
                      "or another --out", path);
}

rc_status rc_rare_store_create(const char *path, const rc_rare_meta *meta, rc_rare_store **out,
                               rc_diag *diag) {
  struct stat sb;
  *out = NULL;
  if (stat(path, &sb) == 0) return rc_rare_exists(path, diag);
  if (meta->d < 1 || meta->d > RC_RARE_MAX_INPUTS)
    return rc_diag_fail(diag, RC_ERR_RANGE, "%d inputs: expected 1 .. %d", meta->d,
                        RC_RARE_MAX_INPUTS);
  bool lost = false;
  rc_status st = rc_rare_create(path, meta, out, &lost, diag);
  /* another estimate made path meanwhile: an existing file */
  return st != RC_OK || !lost ? st : rc_rare_exists(path, diag);
}

rc_status rc_rare_store_add(const char *path, const rc_rare_meta *meta, rc_rare_store **out,
                            rc_diag *diag) {
  struct stat sb;
  *out = NULL;
  if (meta->d < 1 || meta->d > RC_RARE_MAX_INPUTS)
    return rc_diag_fail(diag, RC_ERR_RANGE, "%d inputs: expected 1 .. %d", meta->d,
                        RC_RARE_MAX_INPUTS);
  /* a missing file is made new; one another process made meanwhile is an
   * existing file */
  if (stat(path, &sb) != 0) {
    bool lost = false;
    rc_status made = rc_rare_create(path, meta, out, &lost, diag);
    if (made != RC_OK || !lost) return made;
  }
  rc_rare_store *s = NULL;
  rc_status st = rc_open_db(path, SQLITE_OPEN_READWRITE, &s, diag);
  if (st != RC_OK) return st;
  sqlite3_stmt *q = NULL;
  bool has = false;
  if (sqlite3_prepare_v2(s->db, "SELECT 1 FROM sqlite_master WHERE name = 'rare_meta'", -1, &q,
                         NULL) == SQLITE_OK)
    has = sqlite3_step(q) == SQLITE_ROW;
  sqlite3_finalize(q);
  if (has) st = rc_diag_fail(diag, RC_ERR_IO, "%s already holds a rare-event estimate: resume "
                             "it, or another file", path);
  /* the tables in one transaction: a failure leaves the file as it was */
  if (st == RC_OK) st = rc_exec(s, "BEGIN", diag);
  if (st == RC_OK) st = rc_create_tables(s, meta, diag);
  if (st == RC_OK) st = rc_exec(s, "COMMIT", diag);
  else if (!has) sqlite3_exec(s->db, "ROLLBACK", NULL, NULL, NULL);
  if (st == RC_OK) st = rc_read_inputs(s, path, diag);
  if (st != RC_OK) {
    rc_rare_store_close(s);
    return st;
  }
  *out = s;
  return RC_OK;
}

rc_status rc_rare_store_open(const char *path, const rc_rare_meta *meta, rc_rare_store **out,
                             rc_diag *diag) {
  struct stat sb;
  if (stat(path, &sb) != 0)
    return rc_diag_fail(diag, RC_ERR_IO, "%s: no such rare database", path);
  rc_rare_store *s = NULL;
  rc_status st = meta ? rc_open_db(path, SQLITE_OPEN_READWRITE, &s, diag)
                      : rc_open_reader(path, &s, diag);
  if (st == RC_OK) st = rc_read_inputs(s, path, diag);
  if (st == RC_OK && meta) {
    char *fp = rc_rare_store_get(s, "fingerprint");
    bool same = fp && strcmp(fp, meta->fingerprint) == 0 && s->d == meta->d;
    for (int j = 0; same && j < s->d; j++) same = strcmp(s->key[j], meta->key[j]) == 0;
    if (!same)
      st = rc_diag_fail(diag, RC_ERR_USAGE, "%s holds another estimate (%s), not this one (%s): "
                        "resume with the same file, options and overrides", path,
                        fp ? fp : "no fingerprint", meta->fingerprint);
    free(fp);
  }
  if (st != RC_OK) {
    rc_rare_store_close(s);
    return st;
  }
  *out = s;
  return RC_OK;
}

void rc_rare_store_close(rc_rare_store *s) {
  if (!s) return;
  if (s->db && !s->borrowed) sqlite3_close(s->db);
  /* the lock after the connection (closing its descriptor drops SQLite's locks) */
  rc_lock_drop(s->lock_fd);
  for (int j = 0; j < s->d; j++) free(s->key[j]);
  free(s);
}

int rc_rare_store_inputs(const rc_rare_store *s, const char *const **key) {
  *key = (const char *const *)s->key;
  return s->d;
}

rc_status rc_rare_store_set(rc_rare_store *s, const char *key, const char *value, rc_diag *diag) {
  return rc_put_meta(s, key, value, diag);
}

char *rc_rare_store_get(rc_rare_store *s, const char *key) {
  sqlite3_stmt *q = NULL;
  char *v = NULL;
  if (sqlite3_prepare_v2(s->db, "SELECT value FROM rare_meta WHERE key = ?", -1, &q, NULL) !=
      SQLITE_OK)
    return NULL;
  sqlite3_bind_text(q, 1, key, -1, SQLITE_STATIC);
  if (sqlite3_step(q) == SQLITE_ROW && sqlite3_column_text(q, 0))
    v = strdup((const char *)sqlite3_column_text(q, 0));
  sqlite3_finalize(q);
  return v;
}

/* the level row's insert */
static rc_status rc_put_level_row(rc_rare_store *s, const rc_rare_level_row *r, rc_diag *diag) {
  sqlite3_stmt *q = NULL;
  if (sqlite3_prepare_v2(s->db, "INSERT INTO rare_levels VALUES "
                         "(?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)", -1, &q, NULL) !=
      SQLITE_OK)
    return rc_rare_sql_fail(s, diag, "levels");
  const double reals[] = {r->threshold, r->p_cond, r->accept, r->gamma, r->delta, r->g_min,
                          r->g_max, r->cov_lineage, r->dof};
  const int real_at[] = {3, 4, 10, 12, 13, 14, 15, 17, 18};
  const int64_t ints[] = {r->n, r->chains, r->runs, r->proposed, r->moved, r->failures,
                          r->lineages};
  const int int_at[] = {5, 6, 7, 8, 9, 11, 19};
  sqlite3_bind_int(q, 1, r->run);
  sqlite3_bind_int(q, 2, r->level);
  for (int k = 0; k < 9; k++) {
    if (reals[k] == reals[k] && reals[k] - reals[k] == 0) sqlite3_bind_double(q, real_at[k], reals[k]);
    else sqlite3_bind_null(q, real_at[k]); /* NaN, inf: NULL */
  }
  for (int k = 0; k < 7; k++) sqlite3_bind_int64(q, int_at[k], ints[k]);
  sqlite3_bind_text(q, 16, r->end, -1, SQLITE_STATIC);
  int rc = sqlite3_step(q);
  sqlite3_finalize(q);
  return rc == SQLITE_DONE ? RC_OK : rc_rare_sql_fail(s, diag, "levels");
}

/* the states of a level */
static rc_status rc_put_states(rc_rare_store *s, const rc_rare_level_row *r,
                               const rc_rare_states *st, rc_diag *diag) {
  char sql[16384];
  int o = snprintf(sql, sizeof sql, "INSERT INTO rare_samples VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?");
  for (int j = 0; j < st->d && o < (int)sizeof sql - 12; j++)
    o += snprintf(sql + o, sizeof sql - (size_t)o, ", ?");
  snprintf(sql + o, sizeof sql - (size_t)o, ", ?)");
  sqlite3_stmt *q = NULL;
  if (sqlite3_prepare_v2(s->db, sql, -1, &q, NULL) != SQLITE_OK)
    return rc_rare_sql_fail(s, diag, "samples");
  rc_status res = RC_OK;
  for (uint64_t k = 0; k < st->n && res == RC_OK; k++) {
    sqlite3_reset(q);
    sqlite3_bind_int(q, 1, r->run);
    sqlite3_bind_int(q, 2, r->level);
    sqlite3_bind_int64(q, 3, (int64_t)k);
    sqlite3_bind_int64(q, 4, st->chain[k]);
    sqlite3_bind_int64(q, 5, st->step[k]);
    sqlite3_bind_int(q, 6, st->fresh[k]);
    sqlite3_bind_int64(q, 7, (int64_t)st->eval_id[k]);
    if (st->g[k] == st->g[k]) sqlite3_bind_double(q, 8, st->g[k]);
    else sqlite3_bind_null(q, 8);
    sqlite3_bind_text(q, 9, rc_outcome_name((rc_outcome)st->outcome[k]), -1, SQLITE_STATIC);
    sqlite3_bind_blob(q, 10, st->x + k * (uint64_t)st->d, (int)(st->d * (int)sizeof(double)),
                      SQLITE_STATIC);
    for (int j = 0; j < st->d; j++) sqlite3_bind_double(q, 11 + j, st->input[k * (uint64_t)st->d + (uint64_t)j]);
    sqlite3_bind_int64(q, 11 + st->d, st->lineage[k]);
    if (sqlite3_step(q) != SQLITE_DONE) res = rc_rare_sql_fail(s, diag, "samples");
  }
  sqlite3_finalize(q);
  return res;
}

rc_status rc_rare_store_put_level(rc_rare_store *s, const rc_rare_level_row *row,
                                  const rc_rare_states *st, rc_diag *diag) {
  rc_status res = rc_exec(s, "BEGIN IMMEDIATE", diag);
  if (res != RC_OK) return res;
  res = rc_put_level_row(s, row, diag);
  if (res == RC_OK) res = rc_put_states(s, row, st, diag);
  if (res == RC_OK) res = rc_exec(s, "COMMIT", diag);
  if (res != RC_OK) sqlite3_exec(s->db, "ROLLBACK", NULL, NULL, NULL);
  return res;
}

static double rc_col_real(sqlite3_stmt *q, int c) {
  return sqlite3_column_type(q, c) == SQLITE_NULL ? 0.0 / 0.0 : sqlite3_column_double(q, c);
}

rc_status rc_rare_store_levels(rc_rare_store *s, rc_rare_level_row **rows, int *n, rc_diag *diag) {
  *rows = NULL;
  *n = 0;
  sqlite3_stmt *q = NULL;
  if (sqlite3_prepare_v2(s->db, "SELECT * FROM rare_levels ORDER BY run, level", -1, &q, NULL) !=
      SQLITE_OK)
    return rc_rare_sql_fail(s, diag, "levels");
  int cap = 0;
  rc_status st = RC_OK;
  while (sqlite3_step(q) == SQLITE_ROW) {
    if (*n == cap) {
      cap = cap ? 2 * cap : 16;
      rc_rare_level_row *nr = realloc(*rows, (size_t)cap * sizeof *nr);
      if (!nr) {
        st = rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory");
        break;
      }
      *rows = nr;
    }
    rc_rare_level_row *r = &(*rows)[(*n)++];
    r->run = sqlite3_column_int(q, 0);
    r->level = sqlite3_column_int(q, 1);
    r->threshold = rc_col_real(q, 2);
    r->p_cond = rc_col_real(q, 3);
    r->n = sqlite3_column_int64(q, 4);
    r->chains = sqlite3_column_int64(q, 5);
    r->runs = sqlite3_column_int64(q, 6);
    r->proposed = sqlite3_column_int64(q, 7);
    r->moved = sqlite3_column_int64(q, 8);
    r->accept = rc_col_real(q, 9);
    r->failures = sqlite3_column_int64(q, 10);
    r->gamma = rc_col_real(q, 11);
    r->delta = rc_col_real(q, 12);
    r->g_min = rc_col_real(q, 13);
    r->g_max = rc_col_real(q, 14);
    const char *e = (const char *)sqlite3_column_text(q, 15);
    r->end = rc_rare_end_names[0];
    for (int k = 0; k < 4; k++)
      if (e && strcmp(e, rc_rare_end_names[k]) == 0) r->end = rc_rare_end_names[k];
    r->cov_lineage = rc_col_real(q, 16);
    r->dof = rc_col_real(q, 17);
    r->lineages = sqlite3_column_int64(q, 18);
  }
  sqlite3_finalize(q);
  return st;
}

bool rc_rare_states_alloc(rc_rare_states *st, uint64_t n, int d) {
  memset(st, 0, sizeof *st);
  st->n = n;
  st->d = d;
  size_t nd = (size_t)n * (size_t)d + 1;
  st->x = malloc(nd * sizeof *st->x);
  st->input = malloc(nd * sizeof *st->input);
  st->g = malloc((n + 1) * sizeof *st->g);
  st->outcome = malloc((n + 1) * sizeof *st->outcome);
  st->eval_id = malloc((n + 1) * sizeof *st->eval_id);
  st->chain = malloc((n + 1) * sizeof *st->chain);
  st->step = malloc((n + 1) * sizeof *st->step);
  st->lineage = malloc((n + 1) * sizeof *st->lineage);
  st->fresh = malloc(n + 1);
  if (st->x && st->input && st->g && st->outcome && st->eval_id && st->chain && st->step &&
      st->lineage && st->fresh)
    return true;
  rc_rare_states_free(st);
  return false;
}

void rc_rare_states_free(rc_rare_states *st) {
  free(st->x);
  free(st->input);
  free(st->g);
  free(st->outcome);
  free(st->eval_id);
  free(st->chain);
  free(st->step);
  free(st->lineage);
  free(st->fresh);
  memset(st, 0, sizeof *st);
}

/* an outcome name's code (-1: unknown) */
static int32_t rc_outcome_code(const char *name) {
  return name ? rc_enum_lookup(rc_outcome_names, name) : -1;
}

rc_status rc_rare_store_states(rc_rare_store *s, int run, int level, bool with_inputs,
                               rc_rare_states *st, rc_diag *diag) {
  sqlite3_stmt *q = NULL;
  uint64_t n = 0;
  if (sqlite3_prepare_v2(s->db, "SELECT count(*) FROM rare_samples WHERE run = ? AND level = ?",
                         -1, &q, NULL) != SQLITE_OK)
    return rc_rare_sql_fail(s, diag, "samples");
  sqlite3_bind_int(q, 1, run);
  sqlite3_bind_int(q, 2, level);
  if (sqlite3_step(q) == SQLITE_ROW) n = (uint64_t)sqlite3_column_int64(q, 0);
  sqlite3_finalize(q);
  if (!rc_rare_states_alloc(st, n, s->d)) return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory");
  if (sqlite3_prepare_v2(s->db, "SELECT * FROM rare_samples WHERE run = ? AND level = ? ORDER BY k",
                         -1, &q, NULL) != SQLITE_OK)
    return rc_rare_sql_fail(s, diag, "samples");
  sqlite3_bind_int(q, 1, run);
  sqlite3_bind_int(q, 2, level);
  uint64_t k = 0;
  rc_status res = RC_OK;
  const size_t d = (size_t)s->d;
  while (k < n && sqlite3_step(q) == SQLITE_ROW) {
    st->chain[k] = (uint32_t)sqlite3_column_int64(q, 3);
    st->step[k] = (uint32_t)sqlite3_column_int64(q, 4);
    st->fresh[k] = (uint8_t)sqlite3_column_int(q, 5);
    st->eval_id[k] = (uint64_t)sqlite3_column_int64(q, 6);
    st->g[k] = rc_col_real(q, 7);
    st->outcome[k] = rc_outcome_code((const char *)sqlite3_column_text(q, 8));
    if (sqlite3_column_bytes(q, 9) != (int)(d * sizeof(double))) {
      res = rc_diag_fail(diag, RC_ERR_IO, "rare database: state %llu of level %d has no x",
                         (unsigned long long)k, level);
      break;
    }
    memcpy(st->x + k * d, sqlite3_column_blob(q, 9), d * sizeof(double));
    for (size_t j = 0; j < d; j++)
      st->input[k * d + j] = with_inputs ? rc_col_real(q, 10 + (int)j) : 0.0 / 0.0;
    st->lineage[k] = (uint32_t)sqlite3_column_int64(q, 10 + (int)d);
    k++;
  }
  sqlite3_finalize(q);
  if (res == RC_OK && k != n) res = rc_rare_sql_fail(s, diag, "samples");
  if (res != RC_OK) rc_rare_states_free(st);
  return res;
}

/* rc_tune_store.c - the tune_ tables of a tuning run (rc_tune_store.h): their
 * CREATEs, inserts and updates, each write one transaction. */
#include "results/rc_tune_store.h"
#include "results/rc_store_impl.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <sqlite3.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "params/rc_params.h"

struct rc_tune_store {
  sqlite3 *db;
  int lock_fd;               /* the writer's lock (rc_lock_take), -1 before it is taken */
  char path[1024];
  int n;                     /* tunables */
  const char *key[RC_TUNE_MAX];
  sqlite3_stmt *ins_history; /* one history row, prepared once */
  sqlite3_stmt *ins_replay;  /* its tune_replay row */
  int n_con;                 /* constraints */
  rc_tune_constraint con[RC_TUNE_CON_MAX];
};

static const char *const rc_tune_tables[] = {RC_TUNE_RUN_TABLE, RC_TUNE_GAINS_TABLE,
                                             RC_TUNE_HISTORY_TABLE, RC_TUNE_VALIDATION_TABLE,
                                             RC_TUNE_CONSTRAINTS_TABLE, RC_TUNE_POINTS_TABLE,
                                             RC_TUNE_FRONT_TABLE, RC_TUNE_SYNC_TABLE,
                                             RC_TUNE_RARE_TABLE, RC_TUNE_WARNINGS_TABLE,
                                             RC_TUNE_RESUME_TABLE,
                                             RC_TUNE_REPLAY_TABLE, NULL};

/* the four validation rows: sample set and gains */
static const char *const rc_tune_sets[4][2] = {
    {"in_sample", "before"}, {"in_sample", "after"}, {"validation", "before"},
    {"validation", "after"}};

/* diag = "what path: sqlite's message"; RC_ERR_WRITE (exit 1) for a full disk or
 * an I/O error, with the system's error text; else RC_ERR_IO */
static rc_status rc_tune_sql_fail(rc_diag *d, sqlite3 *db, int rc, const char *what,
                                  const char *path) {
  rc_status st;
  if (rc_sql_write_fail(d, db, rc, what, path, &st)) return st;
  if ((rc & 0xff) == SQLITE_NOTADB)
    return rc_diag_fail(d, RC_ERR_IO,
                        "%s is not an SQLite database; expected a new --db file or a results "
                        "database",
                        path);
  return rc_diag_fail(d, RC_ERR_IO, "%s %s: %s", what, path,
                      db ? sqlite3_errmsg(db) : sqlite3_errstr(rc));
}

/* a finite number, else NULL */
static void rc_bind_finite(sqlite3_stmt *q, int i, double v) {
  if (isfinite(v))
    sqlite3_bind_double(q, i, v);
  else
    sqlite3_bind_null(q, i);
}

/* ---- create ---- */

/* the first tune_ table the database has, or NULL (an SQLite code) */
static int rc_existing_table(sqlite3 *db, const char **name) {
  sqlite3_stmt *q = NULL;
  *name = NULL;
  int rc = sqlite3_prepare_v2(db, "SELECT 1 FROM sqlite_master WHERE type IN ('table', 'view') "
                              "AND name = ?1", -1, &q, NULL);
  for (int i = 0; rc == SQLITE_OK && rc_tune_tables[i] && !*name; i++) {
    sqlite3_reset(q);
    sqlite3_bind_text(q, 1, rc_tune_tables[i], -1, SQLITE_STATIC);
    int s = sqlite3_step(q);
    if (s == SQLITE_ROW)
      *name = rc_tune_tables[i];
    else if (s != SQLITE_DONE)
      rc = s;
  }
  sqlite3_finalize(q);
  return rc;
}

/* a store for path with the spec's tunables and constraints, no connection yet */
static rc_status rc_tune_store_new(const char *path, const rc_tune_spec *spec,
                                   const struct stat *sb, bool fresh, rc_tune_store **out,
                                   rc_diag *diag) {
  *out = NULL;
  if (strlen(path) >= sizeof((rc_tune_store *)0)->path) {
    snprintf(diag->msg, sizeof diag->msg, "%.600s...: path too long", path);
    return RC_ERR_IO;
  }
  if (!fresh && S_ISDIR(sb->st_mode)) {
    snprintf(diag->msg, sizeof diag->msg, "cannot use %.600s as --db: it is a directory", path);
    return RC_ERR_IO;
  }
  rc_tune_store *t = calloc(1, sizeof *t);
  if (!t) {
    snprintf(diag->msg, sizeof diag->msg, "out of memory");
    return RC_ERR_NOMEM;
  }
  snprintf(t->path, sizeof t->path, "%s", path);
  t->lock_fd = -1;
  t->n = spec->n;
  for (int i = 0; i < spec->n; i++) t->key[i] = rc_param_infos[spec->t[i].id].path;
  t->n_con = spec->n_con;
  memcpy(t->con, spec->con, sizeof t->con);
  *out = t;
  return RC_OK;
}

/* the CREATEs of the tables every tuning has, in a transaction left open
 * (sqlite3_malloc'ed; NULL when out of memory) */
static char *rc_tune_schema_sql(sqlite3 *db, const rc_tune_spec *spec) {
  sqlite3_str *b = sqlite3_str_new(db);
  sqlite3_str_appendall(b,
                        "BEGIN IMMEDIATE;\n"
                        "CREATE TABLE tune_run(id INTEGER PRIMARY KEY, param_file TEXT, "
                        "algorithm TEXT, seed INTEGER, samples INTEGER, objective_kind TEXT, "
                        "started TEXT, finished TEXT, status TEXT, vehicles INTEGER);\n"
                        "CREATE TABLE tune_gains(key TEXT, unit TEXT, lower REAL, upper REAL, "
                        "start REAL, tuned REAL, state TEXT, samples_in_state INTEGER, "
                        "at_bound TEXT);\n"
                        "CREATE TABLE tune_validation(sample_set TEXT, gains TEXT, n INTEGER, "
                        "objective REAL, mean_t_engage REAL, p95_t_engage REAL, blockout_rate "
                        "REAL, blockout_lo REAL, blockout_hi REAL);\n"
                        "CREATE TABLE tune_history(eval INTEGER PRIMARY KEY, stage TEXT, "
                        "objective REAL, mean_t_engage REAL, p95_t_engage REAL, blockout_rate "
                        "REAL, violation REAL");
  for (int i = 0; i < spec->n; i++)
    sqlite3_str_appendf(b, ", \"%w\" REAL", rc_param_infos[spec->t[i].id].path);
  sqlite3_str_appendall(b, ");\n"
                           "CREATE TABLE " RC_TUNE_RESUME_TABLE "(key TEXT PRIMARY KEY, value TEXT);\n"
                           "CREATE TABLE " RC_TUNE_REPLAY_TABLE "(eval INTEGER PRIMARY KEY, x BLOB, "
                           "f BLOB);\n");
  return sqlite3_str_finish(b);
}

/* what a resume compares: the format and the inputs (an SQLite code) */
static int rc_tune_insert_resume(rc_tune_store *t, const char *inputs) {
  sqlite3_stmt *q = NULL;
  int rc = sqlite3_prepare_v2(t->db, "INSERT INTO " RC_TUNE_RESUME_TABLE " VALUES ('format', ?1), "
                              "('inputs', ?2)", -1, &q, NULL);
  if (rc == SQLITE_OK) {
    sqlite3_bind_text(q, 1, RC_TUNE_STORE_FORMAT, -1, SQLITE_STATIC);
    sqlite3_bind_text(q, 2, inputs ? inputs : "", -1, SQLITE_STATIC);
    rc = sqlite3_step(q);
    rc = rc == SQLITE_DONE ? SQLITE_OK : rc;
  }
  sqlite3_finalize(q);
  return rc;
}

/* the run row and the gains rows (an SQLite code) */
static int rc_tune_insert_run(rc_tune_store *t, const char *param_file, const char *algorithm,
                              const rc_tune_spec *spec, const char *const *state) {
  sqlite3_stmt *q = NULL;
  int rc = sqlite3_prepare_v2(t->db,
                              "INSERT INTO tune_run(id, param_file, algorithm, seed, samples, "
                              "objective_kind, started, finished, status, vehicles) VALUES (1, "
                              "?1, ?2, ?3, ?4, ?5, " RC_STORE_NOW ", NULL, 'running', ?6)",
                              -1, &q, NULL);
  if (rc != SQLITE_OK) goto cleanup;
  sqlite3_bind_text(q, 1, param_file, -1, SQLITE_STATIC);
  sqlite3_bind_text(q, 2, algorithm, -1, SQLITE_STATIC);
  sqlite3_bind_int64(q, 3, spec->seed);
  sqlite3_bind_int64(q, 4, spec->samples);
  sqlite3_bind_text(q, 5, rc_tune_stat_names[spec->objective], -1, SQLITE_STATIC);
  if (spec->vehicles > 0) sqlite3_bind_int64(q, 6, spec->vehicles); /* a drive-cycle tune */
  rc = sqlite3_step(q);
  if (rc != SQLITE_DONE) goto cleanup;
  sqlite3_finalize(q);
  q = NULL;
  rc = sqlite3_prepare_v2(t->db,
                          "INSERT INTO tune_gains(key, unit, lower, upper, start, tuned, state) "
                          "VALUES (?1, ?2, ?3, ?4, ?5, NULL, ?6)",
                          -1, &q, NULL);
  if (rc != SQLITE_OK) goto cleanup;
  for (int i = 0; i < spec->n; i++) {
    const rc_param_info *info = &rc_param_infos[spec->t[i].id];
    sqlite3_reset(q);
    sqlite3_bind_text(q, 1, info->path, -1, SQLITE_STATIC);
    sqlite3_bind_text(q, 2, info->unit, -1, SQLITE_STATIC);
    rc_bind_finite(q, 3, spec->t[i].lower);
    rc_bind_finite(q, 4, spec->t[i].upper);
    rc_bind_finite(q, 5, spec->t[i].start);
    sqlite3_bind_text(q, 6, state[i], -1, SQLITE_STATIC);
    rc = sqlite3_step(q);
    if (rc != SQLITE_DONE) goto cleanup;
  }
  rc = SQLITE_OK;
cleanup:
  sqlite3_finalize(q);
  return rc;
}

/* the history and replay inserts, reused per evaluation (an SQLite code) */
static int rc_tune_prepare_history(rc_tune_store *t) {
  int rc = sqlite3_prepare_v2(t->db, "INSERT INTO " RC_TUNE_REPLAY_TABLE " VALUES (?1, ?2, ?3)", -1,
                              &t->ins_replay, NULL);
  if (rc != SQLITE_OK) return rc;
  sqlite3_str *b = sqlite3_str_new(t->db);
  sqlite3_str_appendall(b, "INSERT INTO tune_history VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7");
  for (int i = 0; i < t->n; i++) sqlite3_str_appendf(b, ", ?%d", 8 + i);
  sqlite3_str_appendall(b, ")");
  char *sql = sqlite3_str_finish(b);
  if (!sql) return SQLITE_NOMEM;
  rc = sqlite3_prepare_v2(t->db, sql, -1, &t->ins_history, NULL);
  sqlite3_free(sql);
  return rc;
}

/* the tune_ tables, the run and gains rows and tune_resume into t->db, one
 * transaction; refused when the file holds a tuning run already. Errors name
 * t->path, also while the file is built under its private name */
static rc_status rc_tune_fill(rc_tune_store *t, const char *param_file, const char *algorithm,
                              const rc_tune_spec *spec, const char *const *state,
                              const char *inputs, const char *doing, rc_diag *diag) {
  const char *table = NULL;
  int rc = rc_existing_table(t->db, &table);
  if (rc == SQLITE_OK && table)
    return rc_diag_fail(diag, RC_ERR_IO,
                        "%s already holds a tuning run (table %s); expected a new --db file or "
                        "a results database without tune_ tables (it is never overwritten), or "
                        "--resume to continue an interrupted tune",
                        t->path, table);
  char *sql = rc == SQLITE_OK ? rc_tune_schema_sql(t->db, spec) : NULL;
  if (rc == SQLITE_OK) rc = sql ? sqlite3_exec(t->db, sql, NULL, NULL, NULL) : SQLITE_NOMEM;
  sqlite3_free(sql);
  if (rc == SQLITE_OK) rc = rc_tune_insert_run(t, param_file, algorithm, spec, state);
  if (rc == SQLITE_OK) rc = rc_tune_insert_resume(t, inputs);
  if (rc == SQLITE_OK) rc = sqlite3_exec(t->db, "COMMIT", NULL, NULL, NULL);
  if (rc == SQLITE_OK) return RC_OK;
  rc_status st = rc_tune_sql_fail(diag, t->db, rc, doing, t->path);
  rc_rollback(t->db);
  return st;
}

void (*rc_tune_store_create_seam)(const char *point);

/* the test seam's pause at point, when a test set it */
static void rc_tune_seam(const char *point) {
  if (rc_tune_store_create_seam) rc_tune_store_create_seam(point);
}

/* the whole new file built at tmp: opened in WAL mode, filled, the WAL folded
 * into the file (which the checkpoint syncs) and closed; errors name t->path */
static rc_status rc_tune_build(rc_tune_store *t, const char *tmp, const char *param_file,
                               const char *algorithm, const rc_tune_spec *spec,
                               const char *const *state, const char *inputs, rc_diag *diag) {
  char mode[8] = "";
  sqlite3_stmt *q = NULL;
  rc_status st = RC_OK;
  int rc = sqlite3_open_v2(tmp, &t->db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOMUTEX, NULL);
  if (rc == SQLITE_OK) rc = sqlite3_prepare_v2(t->db, "PRAGMA journal_mode=WAL", -1, &q, NULL);
  if (rc == SQLITE_OK && (rc = sqlite3_step(q)) == SQLITE_ROW) {
    snprintf(mode, sizeof mode, "%s", (const char *)sqlite3_column_text(q, 0));
    rc = SQLITE_OK;
  }
  sqlite3_finalize(q);
  if (rc == SQLITE_OK && sqlite3_stricmp(mode, "wal") != 0)
    st = rc_diag_fail(diag, RC_ERR_IO, "cannot put %s into WAL mode (journal mode is %s)",
                      t->path, mode);
  if (rc == SQLITE_OK && st == RC_OK)
    rc = sqlite3_exec(t->db, "PRAGMA synchronous=NORMAL", NULL, NULL, NULL);
  if (rc == SQLITE_OK && st == RC_OK)
    st = rc_tune_fill(t, param_file, algorithm, spec, state, inputs, "creating", diag);
  if (rc == SQLITE_OK && st == RC_OK)
    rc = sqlite3_wal_checkpoint_v2(t->db, NULL, SQLITE_CHECKPOINT_TRUNCATE, NULL, NULL);
  if (rc == SQLITE_OK && st == RC_OK) {
    rc = sqlite3_close(t->db);
    t->db = NULL;
  }
  if (rc != SQLITE_OK) st = rc_tune_sql_fail(diag, t->db, rc, "creating", t->path);
  sqlite3_close(t->db);
  t->db = NULL;
  return st;
}

/* a new file at path, all or nothing: built under a private name beside it,
 * locked, and linked into place only if nothing is at path (link never
 * replaces), so that two tunes creating the same new file cannot both take it
 * and the loser removes only its own private file. *lost: something appeared
 * at path meanwhile (the caller treats it as an existing file); else the store
 * holds the lock on the linked file, its connection not yet open */
static rc_status rc_tune_create_new(rc_tune_store *t, const char *param_file,
                                    const char *algorithm, const rc_tune_spec *spec,
                                    const char *const *state, const char *inputs, bool *lost,
                                    rc_diag *diag) {
  char *tmp = NULL;
  *lost = false;
  rc_status st = rc_tmp_make(t->path, "tune", "", &tmp, diag);
  if (st != RC_OK) return st;
  st = rc_tune_build(t, tmp, param_file, algorithm, spec, state, inputs, diag);
  if (st == RC_OK) rc_tune_seam("built");
  if (st == RC_OK) st = rc_tmp_link(tmp, t->path, "", &t->lock_fd, lost, diag);
  rc_unlink_db(tmp);
  free(tmp);
  if (st == RC_OK && !*lost) rc_tune_seam("linked");
  return st;
}

/* the file this process last linked into place as a new tuning database (its
 * device and inode; none: st_ino 0), for rc_tune_store_made */
static struct stat rc_tune_made;

bool rc_tune_store_made(const char *path) {
  struct stat sb;
  return rc_tune_made.st_ino != 0 && lstat(path, &sb) == 0 && sb.st_dev == rc_tune_made.st_dev &&
         sb.st_ino == rc_tune_made.st_ino;
}

rc_status rc_tune_store_create(const char *path, const char *param_file, const char *algorithm,
                               const rc_tune_spec *spec, const char *const *state,
                               const char *inputs, rc_tune_store **out, rc_diag *diag) {
  struct stat sb;
  bool fresh = stat(path, &sb) != 0, lost = false;
  rc_tune_store *t = NULL;
  rc_status st = rc_tune_store_new(path, spec, &sb, fresh, &t, diag);
  *out = NULL;
  if (st != RC_OK) return st;
  /* a new file: not over the log of a deleted one, as batch */
  if (fresh) st = rc_check_leftover_log(path, "--db", diag);
  if (fresh && st == RC_OK)
    st = rc_tune_create_new(t, param_file, algorithm, spec, state, inputs, &lost, diag);
  if (st != RC_OK) goto cleanup;
  /* another process made path meanwhile: what it made is an existing file */
  fresh = fresh && !lost;
  if (fresh && lstat(path, &rc_tune_made) != 0) rc_tune_made.st_ino = 0;
  /* one writer at a time, as batch: refused naming the other's pid (a new
   * file's lock is held already) */
  if (!fresh) st = rc_lock_take(path, &t->lock_fd, diag);
  if (st == RC_OK) st = rc_store_open_db(path, false, true, true, &t->db, diag);
  /* again, now in WAL mode: an existing file's switch to WAL unlocked it */
  if (st == RC_OK) st = rc_lock_renew(t->lock_fd, path, diag);
  /* an existing file: refuse a second tuning run, else the tables are added */
  if (st == RC_OK && !fresh)
    st = rc_tune_fill(t, param_file, algorithm, spec, state, inputs,
                      "adding the tune tables to", diag);
  int rc = st == RC_OK ? rc_tune_prepare_history(t) : SQLITE_OK;
  if (rc != SQLITE_OK) st = rc_tune_sql_fail(diag, t->db, rc, "creating", path);
  if (st == RC_OK) {
    *out = t;
    return RC_OK;
  }
cleanup:
  sqlite3_finalize(t->ins_history);
  sqlite3_finalize(t->ins_replay);
  sqlite3_close(t->db);
  /* a new file this process linked and still holds is removed (it holds no
   * evaluation); a file another process took, or an existing one, never */
  if (fresh && t->lock_fd >= 0 && rc_lock_renew(t->lock_fd, path, NULL) == RC_OK)
    rc_unlink_db(path);
  rc_lock_drop(t->lock_fd);
  free(t);
  return st;
}

/* ---- rows ---- */

/* n doubles as their IEEE 754 bits, 8 bytes each, little-endian, and back */
static void rc_tune_pack(const double *v, int n, unsigned char *b) {
  for (int i = 0; i < n; i++) {
    uint64_t u;
    memcpy(&u, &v[i], sizeof u);
    for (int k = 0; k < 8; k++) b[8 * i + k] = (unsigned char)(u >> (8 * k));
  }
}

static void rc_tune_unpack(const unsigned char *b, int n, double *v) {
  for (int i = 0; i < n; i++) {
    uint64_t u = 0;
    for (int k = 0; k < 8; k++) u |= (uint64_t)b[8 * i + k] << (8 * k);
    memcpy(&v[i], &u, sizeof u);
  }
}

/* the replay row of an evaluation (an SQLite code) */
static int rc_tune_put_replay(rc_tune_store *t, int eval, const double *x, const double *f,
                              int n_f) {
  unsigned char bx[8 * RC_TUNE_MAX], bf[8 * 16];
  if (n_f > 16) return SQLITE_MISUSE;
  rc_tune_pack(x, t->n, bx);
  rc_tune_pack(f, n_f, bf);
  sqlite3_stmt *q = t->ins_replay;
  sqlite3_reset(q);
  sqlite3_bind_int64(q, 1, eval);
  sqlite3_bind_blob(q, 2, bx, 8 * t->n, SQLITE_TRANSIENT);
  sqlite3_bind_blob(q, 3, bf, 8 * n_f, SQLITE_TRANSIENT);
  int rc = sqlite3_step(q);
  sqlite3_reset(q);
  return rc == SQLITE_DONE ? SQLITE_OK : rc;
}

rc_status rc_tune_store_history(rc_tune_store *t, int eval, const char *stage, double objective,
                                const double aux[3], double violation, const double *x,
                                const double *f, int n_f, rc_diag *diag) {
  sqlite3_stmt *q = t->ins_history;
  /* with the replay row: both in one transaction */
  int rc = f ? sqlite3_exec(t->db, "BEGIN IMMEDIATE", NULL, NULL, NULL) : SQLITE_OK;
  if (rc != SQLITE_OK) return rc_tune_sql_fail(diag, t->db, rc, "writing the history to", t->path);
  sqlite3_reset(q);
  sqlite3_bind_int64(q, 1, eval);
  sqlite3_bind_text(q, 2, stage, -1, SQLITE_TRANSIENT);
  rc_bind_finite(q, 3, objective);
  for (int k = 0; k < 3; k++) rc_bind_finite(q, 4 + k, aux[k]);
  rc_bind_finite(q, 7, violation);
  for (int i = 0; i < t->n; i++) rc_bind_finite(q, 8 + i, x[i]);
  rc = sqlite3_step(q);
  sqlite3_reset(q);
  rc = rc == SQLITE_DONE ? SQLITE_OK : rc;
  if (rc == SQLITE_OK && f) rc = rc_tune_put_replay(t, eval, x, f, n_f);
  if (rc == SQLITE_OK && f) rc = sqlite3_exec(t->db, "COMMIT", NULL, NULL, NULL);
  if (rc == SQLITE_OK) return RC_OK;
  rc_status st = rc_tune_sql_fail(diag, t->db, rc, "writing the history to", t->path);
  if (!sqlite3_get_autocommit(t->db)) sqlite3_exec(t->db, "ROLLBACK", NULL, NULL, NULL);
  return st;
}

/* the end of one write transaction: finalize q, then commit (rc == SQLITE_DONE)
 * or roll back and report rc as a failure of `doing` */
static rc_status rc_tune_end(rc_tune_store *t, sqlite3_stmt *q, int rc, const char *doing,
                             rc_diag *diag) {
  sqlite3_finalize(q);
  if (rc == SQLITE_DONE) rc = sqlite3_exec(t->db, "COMMIT", NULL, NULL, NULL);
  if (rc == SQLITE_OK) return RC_OK;
  rc_status st = rc_tune_sql_fail(diag, t->db, rc, doing, t->path);
  if (!sqlite3_get_autocommit(t->db)) sqlite3_exec(t->db, "ROLLBACK", NULL, NULL, NULL);
  return st;
}

/* a table made and its insert prepared inside a new transaction (an SQLite code);
 * begin: "BEGIN IMMEDIATE; CREATE TABLE ..." or just "BEGIN IMMEDIATE" */
static int rc_tune_begin(rc_tune_store *t, const char *begin, const char *insert,
                         sqlite3_stmt **q) {
  *q = NULL;
  int rc = sqlite3_exec(t->db, begin, NULL, NULL, NULL);
  if (rc == SQLITE_OK) rc = sqlite3_prepare_v2(t->db, insert, -1, q, NULL);
  return rc;
}

/* the tuned gains: value, samples that ran their state, at_bound */
static int rc_tune_put_gains(rc_tune_store *t, const double *tuned, const int64_t *in_state,
                             const int *at_bound) {
  sqlite3_stmt *q = NULL;
  int rc = sqlite3_prepare_v2(t->db,
                              "UPDATE tune_gains SET tuned = ?1, samples_in_state = ?3, "
                              "at_bound = ?4 WHERE key = ?2",
                              -1, &q, NULL);
  for (int i = 0; i < t->n && rc == SQLITE_OK; i++) {
    sqlite3_reset(q);
    rc_bind_finite(q, 1, tuned[i]);
    sqlite3_bind_text(q, 2, t->key[i], -1, SQLITE_STATIC);
    sqlite3_bind_int64(q, 3, in_state[i]);
    if (at_bound[i] != 0)
      sqlite3_bind_text(q, 4, at_bound[i] < 0 ? "lower" : "upper", -1, SQLITE_STATIC);
    else
      sqlite3_bind_null(q, 4);
    rc = sqlite3_step(q);
    rc = rc == SQLITE_DONE ? SQLITE_OK : rc;
  }
  sqlite3_finalize(q);
  return rc;
}

/* the figures of a validation or points row from column `col` on: n, objective,
 * mean and p95 t_engage, block-out rate and its interval */
static void rc_tune_bind_figs(sqlite3_stmt *q, int col, const rc_tune_store_figs *f) {
  sqlite3_bind_int64(q, col, f->n);
  const double v[6] = {f->objective,     f->mean_t_engage, f->p95_t_engage,
                       f->blockout_rate, f->blockout_lo,   f->blockout_hi};
  for (int c = 0; c < 6; c++) rc_bind_finite(q, col + 1 + c, v[c]);
}

/* the four validation rows */
static int rc_tune_put_validation(rc_tune_store *t, const rc_tune_store_figs f[4]) {
  sqlite3_stmt *q = NULL;
  int rc = sqlite3_prepare_v2(t->db,
                              "INSERT INTO tune_validation(sample_set, gains, n, objective, "
                              "mean_t_engage, p95_t_engage, blockout_rate, blockout_lo, "
                              "blockout_hi) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)",
                              -1, &q, NULL);
  for (int i = 0; i < 4 && rc == SQLITE_OK; i++) {
    sqlite3_reset(q);
    sqlite3_bind_text(q, 1, rc_tune_sets[i][0], -1, SQLITE_STATIC);
    sqlite3_bind_text(q, 2, rc_tune_sets[i][1], -1, SQLITE_STATIC);
    rc_tune_bind_figs(q, 3, &f[i]);
    rc = sqlite3_step(q);
    rc = rc == SQLITE_DONE ? SQLITE_OK : rc;
  }
  sqlite3_finalize(q);
  return rc;
}

/* with constraints: four rows per constraint */
static int rc_tune_put_constraints(rc_tune_store *t, const rc_tune_store_figs f[4]) {
  if (t->n_con == 0) return SQLITE_OK;
  sqlite3_stmt *q = NULL;
  int rc = sqlite3_exec(t->db,
                        "CREATE TABLE " RC_TUNE_CONSTRAINTS_TABLE "(idx INTEGER, metric TEXT, stat "
                        "TEXT, unit TEXT, bound REAL, bound_text TEXT, sample_set TEXT, gains TEXT, "
                        "value REAL, margin REAL, ok INTEGER)",
                        NULL, NULL, NULL);
  if (rc == SQLITE_OK)
    rc = sqlite3_prepare_v2(t->db,
                            "INSERT INTO " RC_TUNE_CONSTRAINTS_TABLE
                            " VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11)",
                            -1, &q, NULL);
  for (int k = 0; k < t->n_con && rc == SQLITE_OK; k++) {
    const rc_tune_constraint *c = &t->con[k];
    for (int i = 0; i < 4 && rc == SQLITE_OK; i++) {
      sqlite3_reset(q);
      sqlite3_bind_int(q, 1, k);
      sqlite3_bind_text(q, 2, rc_tune_metric_names[c->metric], -1, SQLITE_STATIC);
      sqlite3_bind_text(q, 3, rc_tune_cstat_names[c->stat], -1, SQLITE_STATIC);
      sqlite3_bind_text(q, 4, rc_tune_metric_units[c->metric], -1, SQLITE_STATIC);
      rc_bind_finite(q, 5, c->bound);
      sqlite3_bind_text(q, 6, c->text, -1, SQLITE_STATIC);
      sqlite3_bind_text(q, 7, rc_tune_sets[i][0], -1, SQLITE_STATIC);
      sqlite3_bind_text(q, 8, rc_tune_sets[i][1], -1, SQLITE_STATIC);
      rc_bind_finite(q, 9, f[i].con_value[k]);
      rc_bind_finite(q, 10, f[i].con_margin[k]);
      sqlite3_bind_int(q, 11, f[i].con_ok[k]);
      rc = sqlite3_step(q);
      rc = rc == SQLITE_DONE ? SQLITE_OK : rc;
    }
  }
  sqlite3_finalize(q);
  return rc;
}

/* the status and end time of the run row */
static int rc_tune_put_status(rc_tune_store *t, const char *status) {
  sqlite3_stmt *q = NULL;
  int rc = sqlite3_prepare_v2(t->db,
                              "UPDATE tune_run SET status = ?1, finished = " RC_STORE_NOW
                              " WHERE id = 1",
                              -1, &q, NULL);
  if (rc == SQLITE_OK) {
    sqlite3_bind_text(q, 1, status, -1, SQLITE_STATIC);
    rc = sqlite3_step(q);
    if (rc == SQLITE_DONE) rc = SQLITE_OK;
  }
  sqlite3_finalize(q);
  return rc;
}

rc_status rc_tune_store_finish(rc_tune_store *t, const double *tuned, const int64_t *in_state,
                               const int *at_bound, const rc_tune_store_figs f[4],
                               const char *status, rc_diag *diag) {
  int rc = sqlite3_exec(t->db, "BEGIN IMMEDIATE", NULL, NULL, NULL);
  if (rc == SQLITE_OK) rc = rc_tune_put_gains(t, tuned, in_state, at_bound);
  if (rc == SQLITE_OK) rc = rc_tune_put_validation(t, f);
  if (rc == SQLITE_OK) rc = rc_tune_put_constraints(t, f);
  if (rc == SQLITE_OK) rc = rc_tune_put_status(t, status);
  return rc_tune_end(t, NULL, rc == SQLITE_OK ? SQLITE_DONE : rc, "writing the result to", diag);
}

rc_status rc_tune_store_points(rc_tune_store *t, const rc_tune_spec *spec,
                               const rc_tune_store_figs f[4][RC_TUNE_PTS_MAX], rc_diag *diag) {
  sqlite3_stmt *q = NULL;
  int rc = rc_tune_begin(t,
                         "BEGIN IMMEDIATE; CREATE TABLE " RC_TUNE_POINTS_TABLE
                         "(point TEXT, file TEXT, weight REAL, sample_set TEXT, gains TEXT, n "
                         "INTEGER, objective REAL, mean_t_engage REAL, p95_t_engage REAL, "
                         "blockout_rate REAL, blockout_lo REAL, blockout_hi REAL, constraints_ok "
                         "INTEGER)",
                         "INSERT INTO " RC_TUNE_POINTS_TABLE
                         " VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13)",
                         &q);
  for (int k = 0; k < spec->n_pts && rc == SQLITE_OK; k++)
    for (int i = 0; i < 4 && rc == SQLITE_OK; i++) {
      sqlite3_reset(q);
      sqlite3_bind_text(q, 1, spec->pts[k].name, -1, SQLITE_STATIC);
      sqlite3_bind_text(q, 2, spec->pts[k].path, -1, SQLITE_STATIC);
      rc_bind_finite(q, 3, spec->pts[k].weight);
      sqlite3_bind_text(q, 4, rc_tune_sets[i][0], -1, SQLITE_STATIC);
      sqlite3_bind_text(q, 5, rc_tune_sets[i][1], -1, SQLITE_STATIC);
      rc_tune_bind_figs(q, 6, &f[i][k]);
      sqlite3_bind_int(q, 13, f[i][k].con_all_ok);
      rc = sqlite3_step(q);
      rc = rc == SQLITE_DONE ? SQLITE_OK : rc;
    }
  return rc_tune_end(t, q, rc == SQLITE_OK ? SQLITE_DONE : rc, "writing the points to", diag);
}

rc_status rc_tune_store_sync(rc_tune_store *t, const rc_tune_spec *spec, const char *file,
                             int n, const rc_tune_store_sync_row *rows, rc_diag *diag) {
  sqlite3_stmt *q = NULL;
  int rc = rc_tune_begin(t,
                         "BEGIN IMMEDIATE; CREATE TABLE " RC_TUNE_SYNC_TABLE
                         "(point TEXT, file TEXT, feasible INTEGER, drag REAL, clutch_drag REAL, "
                         "other_drag REAL, cone_max REAL, current REAL, current_from TEXT, "
                         "pressure REAL, force REAL, mu_c REAL, w_sync REAL, reason TEXT)",
                         "INSERT INTO " RC_TUNE_SYNC_TABLE " VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, "
                         "?8, ?9, ?10, ?11, ?12, ?13, ?14)",
                         &q);
  for (int k = 0; k < n && rc == SQLITE_OK; k++) {
    const rc_tune_store_sync_row *c = &rows[k];
    sqlite3_reset(q);
    if (spec->n_pts > 0) {
      sqlite3_bind_text(q, 1, spec->pts[k].name, -1, SQLITE_STATIC);
      sqlite3_bind_text(q, 2, spec->pts[k].path, -1, SQLITE_STATIC);
    } else {
      sqlite3_bind_null(q, 1);
      sqlite3_bind_text(q, 2, file, -1, SQLITE_STATIC);
    }
    sqlite3_bind_int(q, 3, c->feasible);
    const double torque[5] = {c->drag, c->clutch_drag, c->other_drag, c->cone_max, c->current};
    for (int i = 0; i < 5; i++) rc_bind_finite(q, 4 + i, torque[i]);
    sqlite3_bind_text(q, 9, c->current_from ? c->current_from : "", -1, SQLITE_STATIC);
    const double rest[4] = {c->pressure, c->force, c->mu_c, c->w_sync};
    for (int i = 0; i < 4; i++) rc_bind_finite(q, 10 + i, rest[i]);
    sqlite3_bind_text(q, 14, c->reason, -1, SQLITE_STATIC);
    rc = sqlite3_step(q);
    rc = rc == SQLITE_DONE ? SQLITE_OK : rc;
  }
  return rc_tune_end(t, q, rc == SQLITE_OK ? SQLITE_DONE : rc,
                     "writing the synchronization check to", diag);
}

rc_status rc_tune_store_rare(rc_tune_store *t, const rc_tune_store_rare_row *r, rc_diag *diag) {
  sqlite3_stmt *q = NULL;
  int rc = rc_tune_begin(t,
                         "BEGIN IMMEDIATE; CREATE TABLE IF NOT EXISTS " RC_TUNE_RARE_TABLE
                         "(file TEXT, failures TEXT, n_level INTEGER, p0 REAL, proposal REAL, "
                         "max_levels INTEGER, target_cov REAL, seed INTEGER, complete INTEGER, "
                         "reached INTEGER, end_ TEXT, p REAL, lo REAL, hi REAL, cov REAL, cov_max "
                         "REAL, cov_lineage REAL, dof REAL, model_runs INTEGER, runs INTEGER, "
                         "levels INTEGER, wall REAL, command TEXT); DELETE FROM " RC_TUNE_RARE_TABLE,
                         "INSERT INTO " RC_TUNE_RARE_TABLE " VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, "
                         "?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18, ?19, ?20, ?21, ?22, "
                         "?23)",
                         &q);
  if (rc == SQLITE_OK) {
    sqlite3_bind_text(q, 1, r->file, -1, SQLITE_STATIC);
    sqlite3_bind_text(q, 2, r->failures, -1, SQLITE_STATIC);
    sqlite3_bind_int64(q, 3, r->n_level);
    rc_bind_finite(q, 4, r->p0);
    rc_bind_finite(q, 5, r->proposal);
    sqlite3_bind_int(q, 6, r->max_levels);
    rc_bind_finite(q, 7, r->target_cov);
    sqlite3_bind_int64(q, 8, r->seed);
    sqlite3_bind_int(q, 9, r->complete);
    sqlite3_bind_int(q, 10, r->reached);
    sqlite3_bind_text(q, 11, r->end, -1, SQLITE_STATIC);
    const double v[7] = {r->p, r->lo, r->hi, r->cov, r->cov_max, r->cov_lineage, r->dof};
    for (int i = 0; i < 7; i++) rc_bind_finite(q, 12 + i, v[i]);
    sqlite3_bind_int64(q, 19, r->model_runs);
    sqlite3_bind_int(q, 20, r->runs);
    sqlite3_bind_int(q, 21, r->levels);
    rc_bind_finite(q, 22, r->wall);
    sqlite3_bind_text(q, 23, r->command, -1, SQLITE_STATIC);
    rc = sqlite3_step(q);
  }
  return rc_tune_end(t, q, rc == SQLITE_OK ? SQLITE_DONE : rc,
                     "writing the rare-event estimate to", diag);
}

rc_status rc_tune_store_warning(rc_tune_store *t, const char *sample_set, const char *gains,
                                const char *kind, int64_t n, double min, double max,
                                const char *message, rc_diag *diag) {
  sqlite3_stmt *q = NULL;
  int rc = rc_tune_begin(t,
                         "BEGIN IMMEDIATE; CREATE TABLE IF NOT EXISTS " RC_TUNE_WARNINGS_TABLE
                         "(sample_set TEXT, gains TEXT, kind TEXT, n INTEGER, min REAL, max REAL, "
                         "message TEXT)",
                         "INSERT INTO " RC_TUNE_WARNINGS_TABLE " VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)",
                         &q);
  if (rc == SQLITE_OK) {
    sqlite3_bind_text(q, 1, sample_set, -1, SQLITE_STATIC);
    sqlite3_bind_text(q, 2, gains, -1, SQLITE_STATIC);
    sqlite3_bind_text(q, 3, kind, -1, SQLITE_STATIC);
    sqlite3_bind_int64(q, 4, n);
    rc_bind_finite(q, 5, min);
    rc_bind_finite(q, 6, max);
    sqlite3_bind_text(q, 7, message, -1, SQLITE_STATIC);
    rc = sqlite3_step(q);
  }
  return rc_tune_end(t, q, rc == SQLITE_OK ? SQLITE_DONE : rc, "writing a warning to", diag);
}

rc_status rc_tune_store_front(rc_tune_store *t, const rc_tune_spec *spec, int con,
                              const rc_tune_store_front_row *rows, int n, rc_diag *diag) {
  const rc_tune_constraint *c = &spec->con[con];
  sqlite3_stmt *q = NULL;
  int rc = rc_tune_begin(t,
                         "BEGIN IMMEDIATE; CREATE TABLE " RC_TUNE_FRONT_TABLE
                         "(i INTEGER, metric TEXT, stat TEXT, unit TEXT, bound REAL, objective "
                         "REAL, value REAL, val_objective REAL, val_value REAL, feasible INTEGER, "
                         "overlay TEXT)",
                         "INSERT INTO " RC_TUNE_FRONT_TABLE
                         " VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11)",
                         &q);
  for (int i = 0; i < n && rc == SQLITE_OK; i++) {
    const rc_tune_store_front_row *r = &rows[i];
    sqlite3_reset(q);
    sqlite3_bind_int(q, 1, i);
    sqlite3_bind_text(q, 2, rc_tune_metric_names[c->metric], -1, SQLITE_STATIC);
    sqlite3_bind_text(q, 3, rc_tune_cstat_names[c->stat], -1, SQLITE_STATIC);
    sqlite3_bind_text(q, 4, rc_tune_metric_units[c->metric], -1, SQLITE_STATIC);
    const double v[5] = {r->bound, r->objective, r->value, r->val_objective, r->val_value};
    for (int k = 0; k < 5; k++) rc_bind_finite(q, 5 + k, v[k]);
    sqlite3_bind_int(q, 10, r->feasible);
    if (r->overlay)
      sqlite3_bind_text(q, 11, r->overlay, -1, SQLITE_STATIC);
    else
      sqlite3_bind_null(q, 11);
    rc = sqlite3_step(q);
    rc = rc == SQLITE_DONE ? SQLITE_OK : rc;
  }
  return rc_tune_end(t, q, rc == SQLITE_OK ? SQLITE_DONE : rc, "writing the front to", diag);
}

rc_status rc_tune_store_set_status(rc_tune_store *t, const char *status, rc_diag *diag) {
  int rc = rc_tune_put_status(t, status);
  if (rc != SQLITE_OK) return rc_tune_sql_fail(diag, t->db, rc, "writing the status to", t->path);
  return RC_OK;
}

void rc_tune_store_close(rc_tune_store *t) {
  if (!t) return;
  sqlite3_finalize(t->ins_history);
  sqlite3_finalize(t->ins_replay);
  sqlite3_close(t->db);
  /* the lock after the connection (closing its descriptor drops SQLite's locks) */
  rc_lock_drop(t->lock_fd);
  free(t);
}

/* ---- resume ---- */

/* a resume refusal: "cannot resume PATH: <why>; ..." (exit 2) */
static rc_status rc_tune_refuse(rc_diag *diag, const char *path, const char *why) {
  return rc_diag_fail(diag, RC_ERR_VALUE,
                      "cannot resume %.600s: %.1500s; resume with the tune's own file and "
                      "options, or start a new tune with another --db",
                      path, why);
}

/* where two texts of lines first differ: the line number, both lines clipped */
static int rc_tune_first_diff(const char *a, const char *b, char *la, char *lb, size_t size) {
  int line = 1;
  size_t i = 0, start = 0;
  for (; a[i] && a[i] == b[i]; i++)
    if (a[i] == '\n') {
      line++;
      start = i + 1;
    }
  snprintf(la, size, "%.*s", (int)strcspn(a + start, "\n"), a + start);
  snprintf(lb, size, "%.*s", (int)strcspn(b + start, "\n"), b + start);
  return line;
}

/* the value of key in tune_resume (NULL when none: no table, an older railcal) */
static char *rc_tune_resume_get(sqlite3 *db, const char *key) {
  sqlite3_stmt *q = NULL;
  char *v = NULL;
  if (sqlite3_prepare_v2(db, "SELECT value FROM " RC_TUNE_RESUME_TABLE " WHERE key = ?1", -1, &q,
                         NULL) == SQLITE_OK) {
    sqlite3_bind_text(q, 1, key, -1, SQLITE_STATIC);
    if (sqlite3_step(q) == SQLITE_ROW && sqlite3_column_text(q, 0))
      v = strdup((const char *)sqlite3_column_text(q, 0));
  }
  sqlite3_finalize(q);
  return v;
}

/* the run row against this run: status, sample set, algorithm, objective */
static rc_status rc_tune_compare_run(rc_tune_store *t, const rc_tune_spec *spec,
                                     const char *algorithm, rc_diag *diag) {
  sqlite3_stmt *q = NULL;
  char why[1024] = "";
  rc_status st = RC_OK;
  if (sqlite3_prepare_v2(t->db, "SELECT status, seed, samples, algorithm, objective_kind FROM "
                         RC_TUNE_RUN_TABLE " WHERE id = 1", -1, &q, NULL) != SQLITE_OK ||
      sqlite3_step(q) != SQLITE_ROW) {
    sqlite3_finalize(q);
    return rc_tune_refuse(diag, t->path, "it holds no tuning run (no table tune_run or no run "
                          "row): expected the --db of an interrupted railcal tune");
  }
  const char *status = rc_or_empty((const char *)sqlite3_column_text(q, 0));
  int64_t seed = sqlite3_column_int64(q, 1), samples = sqlite3_column_int64(q, 2);
  const char *alg = rc_or_empty((const char *)sqlite3_column_text(q, 3));
  const char *kind = rc_or_empty((const char *)sqlite3_column_text(q, 4));
  if (!strcmp(status, "done"))
    snprintf(why, sizeof why, "its tune finished (status done): nothing to resume (its tuned "
             "gains are in tune_gains)");
  else if (samples != spec->samples)
    snprintf(why, sizeof why, "the sample count differs (the database has %lld, this run %lld: "
             "--samples or tune.samples)", (long long)samples, (long long)spec->samples);
  else if (seed != spec->seed)
    snprintf(why, sizeof why, "the seed differs (the database has %lld, this run %lld: --seed "
             "or tune.seed)", (long long)seed, (long long)spec->seed);
  else if (strcmp(alg, algorithm) != 0)
    snprintf(why, sizeof why, "the algorithm differs (the database has %s, this run %s: "
             "--algorithm or tune.algorithm)", alg, algorithm);
  else if (strcmp(kind, rc_tune_stat_names[spec->objective]) != 0)
    snprintf(why, sizeof why, "the objective differs (the database has %s, this run %s: "
             "tune.objective)", kind, rc_tune_stat_names[spec->objective]);
  sqlite3_finalize(q);
  if (why[0]) st = rc_tune_refuse(diag, t->path, why);
  return st;
}

/* the format and the inputs text against this run's */
static rc_status rc_tune_compare_inputs(rc_tune_store *t, const char *inputs, rc_diag *diag) {
  char *format = rc_tune_resume_get(t->db, "format");
  char *have = rc_tune_resume_get(t->db, "inputs");
  char why[1024] = "", la[200], lb[200];
  if (!format || !have)
    snprintf(why, sizeof why, "it was written by a railcal without tune --resume (no table "
             RC_TUNE_RESUME_TABLE ")");
  else if (strcmp(format, RC_TUNE_STORE_FORMAT) != 0)
    snprintf(why, sizeof why, "it is in railcal's tune format %s, this railcal writes format %s",
             format, RC_TUNE_STORE_FORMAT);
  else if (strcmp(have, inputs) != 0) {
    int line = rc_tune_first_diff(have, inputs, la, lb, sizeof la);
    snprintf(why, sizeof why, "the inputs differ (the file's parameters, spreads or tune: "
             "section, or an option: line %d of the inputs is \"%s\" in the database, \"%s\" in "
             "this run)", line, la, lb);
  }
  free(format);
  free(have);
  return why[0] ? rc_tune_refuse(diag, t->path, why) : RC_OK;
}

void rc_tune_store_replay_free(rc_tune_store_replay *r) {
  if (!r) return;
  free(r->x);
  free(r->f);
  memset(r, 0, sizeof *r);
}

/* the stored evaluations 1 .. n into rep (n_x gains, n_f figures each) */
static rc_status rc_tune_read_replay(rc_tune_store *t, int n_f, rc_tune_store_replay *rep,
                                     rc_diag *diag) {
  sqlite3_stmt *q = NULL;
  int64_t n_hist = -1;
  if (sqlite3_prepare_v2(t->db, "SELECT (SELECT count(*) FROM " RC_TUNE_HISTORY_TABLE
                         "), count(*) FROM " RC_TUNE_REPLAY_TABLE, -1, &q, NULL) == SQLITE_OK &&
      sqlite3_step(q) == SQLITE_ROW) {
    n_hist = sqlite3_column_int64(q, 0);
    rep->n = sqlite3_column_int(q, 1);
  }
  sqlite3_finalize(q);
  if (n_hist < 0 || n_hist != rep->n)
    return rc_tune_refuse(diag, t->path, "it is damaged: tune_history and tune_replay do not "
                          "hold the same evaluations");
  rep->n_x = t->n;
  rep->n_f = n_f;
  rep->x = malloc(sizeof *rep->x * (size_t)(rep->n * t->n + 1));
  rep->f = malloc(sizeof *rep->f * (size_t)(rep->n * n_f + 1));
  if (!rep->x || !rep->f) return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory");
  int i = 0;
  bool ok = sqlite3_prepare_v2(t->db, "SELECT eval, x, f FROM " RC_TUNE_REPLAY_TABLE
                               " ORDER BY eval", -1, &q, NULL) == SQLITE_OK;
  while (ok && sqlite3_step(q) == SQLITE_ROW && i < rep->n) {
    ok = sqlite3_column_int64(q, 0) == i + 1 && sqlite3_column_bytes(q, 1) == 8 * t->n &&
         sqlite3_column_bytes(q, 2) == 8 * n_f;
    if (ok) rc_tune_unpack(sqlite3_column_blob(q, 1), t->n, rep->x + (size_t)i * (size_t)t->n);
    if (ok) rc_tune_unpack(sqlite3_column_blob(q, 2), n_f, rep->f + (size_t)i * (size_t)n_f);
    i++;
  }
  sqlite3_finalize(q);
  if (!ok || i != rep->n)
    return rc_tune_refuse(diag, t->path, "it is damaged: its tune_replay rows are not the "
                          "evaluations 1 .. n of this tune's tunables");
  return RC_OK;
}

/* the rows of the end removed, the status running again (an SQLite code) */
static int rc_tune_rewind(rc_tune_store *t, int n) {
  char sql[1024];
  snprintf(sql, sizeof sql,
           "BEGIN IMMEDIATE; DELETE FROM " RC_TUNE_VALIDATION_TABLE "; "
           "DROP TABLE IF EXISTS " RC_TUNE_CONSTRAINTS_TABLE "; DROP TABLE IF EXISTS "
           RC_TUNE_POINTS_TABLE "; DROP TABLE IF EXISTS " RC_TUNE_FRONT_TABLE "; DROP TABLE IF "
           "EXISTS " RC_TUNE_SYNC_TABLE "; DROP TABLE IF EXISTS " RC_TUNE_RARE_TABLE "; "
           "DROP TABLE IF EXISTS " RC_TUNE_WARNINGS_TABLE "; "
           "DELETE FROM " RC_TUNE_HISTORY_TABLE " WHERE eval > %d; "
           "UPDATE " RC_TUNE_GAINS_TABLE " SET tuned = NULL, samples_in_state = NULL, at_bound = "
           "NULL; UPDATE " RC_TUNE_RUN_TABLE " SET status = 'running', finished = NULL WHERE id = "
           "1; COMMIT",
           n);
  int rc = sqlite3_exec(t->db, sql, NULL, NULL, NULL);
  if (rc != SQLITE_OK && !sqlite3_get_autocommit(t->db))
    sqlite3_exec(t->db, "ROLLBACK", NULL, NULL, NULL);
  return rc;
}

rc_status rc_tune_store_reopen(const char *path, const rc_tune_spec *spec, const char *algorithm,
                               const char *inputs, int n_f, rc_tune_store **out,
                               rc_tune_store_replay *rep, rc_diag *diag) {
  struct stat sb;
  rc_tune_store *t = NULL;
  *out = NULL;
  memset(rep, 0, sizeof *rep);
  if (stat(path, &sb) != 0)
    return rc_tune_refuse(diag, path, "no such file: expected the --db of an interrupted tune");
  rc_status st = rc_tune_store_new(path, spec, &sb, false, &t, diag);
  if (st != RC_OK) return st;
  /* one writer at a time: the rewind below changes the file */
  st = rc_lock_take(path, &t->lock_fd, diag);
  if (st == RC_OK) st = rc_store_open_db(path, false, true, true, &t->db, diag);
  if (st == RC_OK) st = rc_tune_compare_run(t, spec, algorithm, diag);
  if (st == RC_OK) st = rc_tune_compare_inputs(t, inputs, diag);
  if (st == RC_OK) st = rc_tune_read_replay(t, n_f, rep, diag);
  int rc = SQLITE_OK;
  if (st == RC_OK) rc = rc_tune_rewind(t, rep->n);
  if (st == RC_OK && rc == SQLITE_OK) rc = rc_tune_prepare_history(t);
  if (st == RC_OK && rc != SQLITE_OK) st = rc_tune_sql_fail(diag, t->db, rc, "resuming", path);
  if (st != RC_OK) {
    rc_tune_store_replay_free(rep);
    rc_tune_store_close(t);
    return st;
  }
  *out = t;
  return RC_OK;
}

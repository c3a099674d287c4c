/* rc_tune_db.c - the tune_ tables (see rc_tune_db.h), SQLite directly. */
#include "optimize/rc_tune_db.h"
#include "optimize/rc_tune_run.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <sqlite3.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "results/rc_store.h"

#define RC_TUNE_DB_NOW "strftime('%Y-%m-%dT%H:%M:%SZ', 'now')"

struct rc_tune_db {
  sqlite3 *db;
  char path[1024];
  int n;                     /* tunables */
  bool has_con;              /* constraints: the history's violation column is filled */
  const char *key[RC_TUNE_MAX];
  double lower[RC_TUNE_MAX], upper[RC_TUNE_MAX];
  rc_tune_state state[RC_TUNE_MAX];  /* the controller state of each tunable */
  sqlite3_stmt *ins_history;
  int n_con;                 /* constraints */
  rc_tune_constraint con[RC_TUNE_CON_MAX];
};

static const char *const rc_tune_tables[] = {RC_TUNE_RUN_TABLE, RC_TUNE_GAINS_TABLE,
                                             RC_TUNE_HISTORY_TABLE, RC_TUNE_VALIDATION_TABLE,
                                             RC_TUNE_CONSTRAINTS_TABLE, RC_TUNE_POINTS_TABLE, RC_TUNE_FRONT_TABLE,
                                             RC_TUNE_SYNC_TABLE, NULL};

/* diag = "what path: sqlite's message"; RC_ERR_WRITE (exit 1) for a full disk or
 * an I/O error, with the system's error text; else RC_ERR_IO */
static rc_status rc_sql_fail(rc_diag *d, sqlite3 *db, int rc, const char *what, const char *path) {
  const char *msg = db ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
  int code = rc & 0xff;
  if (code == SQLITE_FULL || code == SQLITE_IOERR) {
    const char *os = rc_store_write_cause(db, path);
    return rc_diag_fail(d, RC_ERR_WRITE, "%s while %s %s: %s%s%s%s",
                        code == SQLITE_FULL ? "disk full" : "write error", what, path, msg,
                        os[0] ? " (" : "", os, os[0] ? ")" : "");
  }
  if (code == SQLITE_NOTADB)
    return rc_diag_fail(d, RC_ERR_IO,
                        "%s is not an SQLite database; expected a new --db file or a results "
                        "database",
                        path);
  return rc_diag_fail(d, RC_ERR_IO, "%s %s: %s", what, path, msg);
}

static void rc_bind_real(sqlite3_stmt *q, int i, double v) {
  if (isfinite(v))
    sqlite3_bind_double(q, i, v);
  else
    sqlite3_bind_null(q, i);
}

/* "key" as an SQL identifier: double quotes, inner quotes doubled */
static void rc_sql_ident(sqlite3_str *b, const char *name) {
  sqlite3_str_appendchar(b, 1, '"');
  for (const char *c = name; *c; c++) {
    if (*c == '"') sqlite3_str_appendchar(b, 1, '"');
    sqlite3_str_appendchar(b, 1, *c);
  }
  sqlite3_str_appendchar(b, 1, '"');
}

/* the first tune_ table the database has, or NULL */
static rc_status rc_existing_table(sqlite3 *db, const char **name, int *rc_out) {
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
  *rc_out = rc;
  return rc == SQLITE_OK ? RC_OK : RC_ERR_IO;
}

static void rc_unlink_db(const char *path) {
  static const char *const suffix[] = {"", "-wal", "-shm", "-journal"};
  char name[1100];
  for (size_t i = 0; i < sizeof suffix / sizeof suffix[0]; i++) {
    snprintf(name, sizeof name, "%s%s", path, suffix[i]);
    unlink(name);
  }
}

rc_status rc_tune_db_create(const char *path, const char *param_file, const char *algorithm,
                            const rc_tune_spec *spec, rc_tune_db **out, rc_diag *diag) {
  struct stat sb;
  bool fresh = stat(path, &sb) != 0;
  rc_status st = RC_OK;
  sqlite3_stmt *q = NULL;
  sqlite3_str *b = NULL;
  char *sql = NULL;
  const char *table = NULL;
  int rc = SQLITE_OK;
  *out = NULL;
  if (strlen(path) >= sizeof((rc_tune_db *)0)->path) {
    snprintf(diag->msg, sizeof diag->msg, "%.600s...: path too long", path);
    return RC_ERR_IO;
  }
  if (!fresh && S_ISDIR(sb.st_mode)) {
    snprintf(diag->msg, sizeof diag->msg, "cannot use %.600s as --db: it is a directory", path);
    return RC_ERR_IO;
  }
  rc_tune_db *t = calloc(1, sizeof *t);
  if (!t) {
    snprintf(diag->msg, sizeof diag->msg, "out of memory");
    return RC_ERR_NOMEM;
  }
  snprintf(t->path, sizeof t->path, "%s", path);
  t->n = spec->n;
  t->has_con = spec->has_max_blockout || spec->n_con > 0;
  for (int i = 0; i < spec->n; i++) {
    t->key[i] = rc_param_infos[spec->t[i].id].path;
    t->lower[i] = spec->t[i].lower;
    t->upper[i] = spec->t[i].upper;
    t->state[i] = rc_tune_state_of(spec->t[i].id);
  }
  t->n_con = spec->n_con;
  memcpy(t->con, spec->con, sizeof t->con);
  /* a new file is claimed atomically, then opened like every railcal database */
  if (fresh) {
    int fd = open(path, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0) {
      snprintf(diag->msg, sizeof diag->msg, "cannot create %.600s: %.200s", path, strerror(errno));
      free(t);
      return RC_ERR_IO;
    }
    close(fd);
  }
  st = rc_store_open_db(path, fresh, true, true, &t->db, diag);
  if (st != RC_OK) goto cleanup;
  /* an existing file: refuse a second tuning run */
  st = rc_existing_table(t->db, &table, &rc);
  if (st != RC_OK) goto sql_fail;
  if (table) {
    snprintf(diag->msg, sizeof diag->msg,
             "%.600s already holds a tuning run (table %s); expected a new --db file or a "
             "results database without tune_ tables (it is never overwritten)",
             path, table);
    st = RC_ERR_IO;
    goto cleanup;
  }

  /* the tables, the run row and the gains: one transaction */
  b = sqlite3_str_new(t->db);
  sqlite3_str_appendall(b,
                        "BEGIN IMMEDIATE;\n"
                        "CREATE TABLE tune_run(id INTEGER PRIMARY KEY, param_file TEXT, "
                        "algorithm TEXT, seed INTEGER, samples INTEGER, objective_kind TEXT, "
                        "started TEXT, finished TEXT, status TEXT);\n"
                        "CREATE TABLE tune_gains(key TEXT, unit TEXT, lower REAL, upper REAL, "
                        "start REAL, tuned REAL, state TEXT, samples_in_state INTEGER, "
                        "at_bound TEXT);\n"
                        "CREATE TABLE tune_validation(sample_set TEXT, gains TEXT, n INTEGER, "
                        "objective REAL, mean_t_engage REAL, p95_t_engage REAL, blockout_rate "
                        "REAL, blockout_lo REAL, blockout_hi REAL);\n"
                        "CREATE TABLE tune_history(eval INTEGER PRIMARY KEY, stage TEXT, "
                        "objective REAL, mean_t_engage REAL, p95_t_engage REAL, blockout_rate "
                        "REAL, violation REAL");
  for (int i = 0; i < spec->n; i++) {
    sqlite3_str_appendall(b, ", ");
    rc_sql_ident(b, rc_param_infos[spec->t[i].id].path);
    sqlite3_str_appendall(b, " REAL");
  }
  sqlite3_str_appendall(b, ");\n");
  sql = sqlite3_str_finish(b);
  b = NULL;
  if (!sql) {
    rc = SQLITE_NOMEM;
    goto sql_fail;
  }
  rc = sqlite3_exec(t->db, sql, NULL, NULL, NULL);
  sqlite3_free(sql);
  sql = NULL;
  if (rc != SQLITE_OK) goto sql_fail;
  rc = sqlite3_prepare_v2(t->db,
                          "INSERT INTO tune_run(id, param_file, algorithm, seed, samples, "
                          "objective_kind, started, finished, status) VALUES (1, ?1, ?2, ?3, ?4, "
                          "?5, " RC_TUNE_DB_NOW ", NULL, 'running')",
                          -1, &q, NULL);
  if (rc != SQLITE_OK) goto sql_fail;
  sqlite3_bind_text(q, 1, param_file, -1, SQLITE_STATIC);
  sqlite3_bind_text(q, 2, algorithm, -1, SQLITE_STATIC);
  sqlite3_bind_int64(q, 3, spec->seed);
  sqlite3_bind_int64(q, 4, spec->samples);
  sqlite3_bind_text(q, 5, rc_tune_stat_names[spec->objective], -1, SQLITE_STATIC);
  rc = sqlite3_step(q);
  if (rc != SQLITE_DONE) goto sql_fail;
  sqlite3_finalize(q);
  q = NULL;
  rc = sqlite3_prepare_v2(t->db,
                          "INSERT INTO tune_gains(key, unit, lower, upper, start, tuned, state) "
                          "VALUES (?1, ?2, ?3, ?4, ?5, NULL, ?6)",
                          -1, &q, NULL);
  if (rc != SQLITE_OK) goto sql_fail;
  for (int i = 0; i < spec->n; i++) {
    const rc_param_info *info = &rc_param_infos[spec->t[i].id];
    sqlite3_reset(q);
    sqlite3_bind_text(q, 1, info->path, -1, SQLITE_STATIC);
    sqlite3_bind_text(q, 2, info->unit, -1, SQLITE_STATIC);
    rc_bind_real(q, 3, spec->t[i].lower);
    rc_bind_real(q, 4, spec->t[i].upper);
    rc_bind_real(q, 5, spec->t[i].start);
    sqlite3_bind_text(q, 6, rc_tune_state_names[t->state[i]], -1, SQLITE_STATIC);
    rc = sqlite3_step(q);
    if (rc != SQLITE_DONE) goto sql_fail;
  }
  sqlite3_finalize(q);
  q = NULL;
  rc = sqlite3_exec(t->db, "COMMIT", NULL, NULL, NULL);
  if (rc != SQLITE_OK) goto sql_fail;

  /* the history insert, reused per evaluation */
  b = sqlite3_str_new(t->db);
  sqlite3_str_appendall(b, "INSERT INTO tune_history VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7");
  for (int i = 0; i < spec->n; i++) sqlite3_str_appendf(b, ", ?%d", 8 + i);
  sqlite3_str_appendall(b, ")");
  sql = sqlite3_str_finish(b);
  b = NULL;
  if (!sql) {
    rc = SQLITE_NOMEM;
    goto sql_fail;
  }
  rc = sqlite3_prepare_v2(t->db, sql, -1, &t->ins_history, NULL);
  sqlite3_free(sql);
  sql = NULL;
  if (rc != SQLITE_OK) goto sql_fail;
  *out = t;
  return RC_OK;

sql_fail:
  st = rc_sql_fail(diag, t->db, rc, fresh ? "creating" : "adding the tune tables to", path);
cleanup:
  if (b) sqlite3_free(sqlite3_str_finish(b));
  sqlite3_finalize(q);
  if (t->db && !sqlite3_get_autocommit(t->db)) sqlite3_exec(t->db, "ROLLBACK", NULL, NULL, NULL);
  sqlite3_finalize(t->ins_history);
  sqlite3_close(t->db);
  if (fresh) rc_unlink_db(path);
  free(t);
  return st;
}

rc_status rc_tune_db_history(rc_tune_db *t, const rc_optim_point *p, const char *stage,
                             rc_diag *diag) {
  if (!t) return RC_OK;
  sqlite3_stmt *q = t->ins_history;
  sqlite3_reset(q);
  sqlite3_bind_int64(q, 1, p->eval);
  sqlite3_bind_text(q, 2, stage, -1, SQLITE_TRANSIENT);
  rc_bind_real(q, 3, p->f.objective);
  for (int k = 0; k < 3; k++) rc_bind_real(q, 4 + k, p->f.aux[k]);
  if (t->has_con)
    rc_bind_real(q, 7, p->f.constraint);
  else
    sqlite3_bind_null(q, 7);
  for (int i = 0; i < t->n; i++) rc_bind_real(q, 8 + i, p->x[i]);
  int rc = sqlite3_step(q);
  sqlite3_reset(q);
  if (rc != SQLITE_DONE) return rc_sql_fail(diag, t->db, rc, "writing the history to", t->path);
  return RC_OK;
}

/* the end of one write transaction: finalize q, then commit (rc == SQLITE_DONE)
 * or roll back and report rc as a failure of `doing` */
static rc_status rc_tune_db_end(rc_tune_db *t, sqlite3_stmt *q, int rc, const char *doing,
                                rc_diag *diag) {
  sqlite3_finalize(q);
  if (rc == SQLITE_DONE) rc = sqlite3_exec(t->db, "COMMIT", NULL, NULL, NULL);
  if (rc == SQLITE_OK) return RC_OK;
  rc_status st = rc_sql_fail(diag, t->db, rc, doing, t->path);
  if (!sqlite3_get_autocommit(t->db)) sqlite3_exec(t->db, "ROLLBACK", NULL, NULL, NULL);
  return st;
}

rc_status rc_tune_db_finish(rc_tune_db *t, const double *tuned, const rc_tune_figures *in_before,
                            const rc_tune_figures *in_after, const rc_tune_figures *val_before,
                            const rc_tune_figures *val_after, const char *status,
                            rc_diag *diag) {
  if (!t) return RC_OK;
  sqlite3_stmt *q = NULL;
  int rc = sqlite3_exec(t->db, "BEGIN IMMEDIATE", NULL, NULL, NULL);
  if (rc != SQLITE_OK) goto fail;
  rc = sqlite3_prepare_v2(t->db,
                          "UPDATE tune_gains SET tuned = ?1, samples_in_state = ?3, at_bound = ?4 "
                          "WHERE key = ?2",
                          -1, &q, NULL);
  if (rc != SQLITE_OK) goto fail;
  for (int i = 0; i < t->n; i++) {
    int ab = rc_tune_at_bound(tuned[i], t->lower[i], t->upper[i]);
    sqlite3_reset(q);
    rc_bind_real(q, 1, tuned[i]);
    sqlite3_bind_text(q, 2, t->key[i], -1, SQLITE_STATIC);
    sqlite3_bind_int64(q, 3, in_after->visits[t->state[i]]);
    if (ab != 0)
      sqlite3_bind_text(q, 4, ab < 0 ? "lower" : "upper", -1, SQLITE_STATIC);
    else
      sqlite3_bind_null(q, 4);
    rc = sqlite3_step(q);
    if (rc != SQLITE_DONE) goto fail;
  }
  sqlite3_finalize(q);
  q = NULL;
  rc = sqlite3_prepare_v2(t->db,
                          "INSERT INTO tune_validation(sample_set, gains, n, objective, "
                          "mean_t_engage, p95_t_engage, blockout_rate, blockout_lo, blockout_hi) "
                          "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)",
                          -1, &q, NULL);
  if (rc != SQLITE_OK) goto fail;
  const struct {
    const char *set, *gains;
    const rc_tune_figures *f;
  } rows[4] = {{"in_sample", "before", in_before},
               {"in_sample", "after", in_after},
               {"validation", "before", val_before},
               {"validation", "after", val_after}};
  for (int i = 0; i < 4; i++) {
    const rc_tune_figures *f = rows[i].f;
    sqlite3_reset(q);
    sqlite3_bind_text(q, 1, rows[i].set, -1, SQLITE_STATIC);
    sqlite3_bind_text(q, 2, rows[i].gains, -1, SQLITE_STATIC);
    sqlite3_bind_int64(q, 3, f->n);
    rc_bind_real(q, 4, f->objective);
    rc_bind_real(q, 5, f->mean_t_engage);
    rc_bind_real(q, 6, f->p95_t_engage);
    rc_bind_real(q, 7, f->blockout_rate);
    rc_bind_real(q, 8, f->blockout_lo);
    rc_bind_real(q, 9, f->blockout_hi);
    rc = sqlite3_step(q);
    if (rc != SQLITE_DONE) goto fail;
  }
  sqlite3_finalize(q);
  q = NULL;
  if (t->n_con > 0) {
    rc = sqlite3_exec(t->db,
                      "CREATE TABLE " RC_TUNE_CONSTRAINTS_TABLE "(idx INTEGER, metric TEXT, stat "
                      "TEXT, unit TEXT, bound REAL, bound_text TEXT, sample_set TEXT, gains TEXT, "
                      "value REAL, margin REAL, ok INTEGER)",
                      NULL, NULL, NULL);
    if (rc != SQLITE_OK) goto fail;
    rc = sqlite3_prepare_v2(t->db,
                            "INSERT INTO " RC_TUNE_CONSTRAINTS_TABLE
                            " VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11)",
                            -1, &q, NULL);
    if (rc != SQLITE_OK) goto fail;
    for (int k = 0; k < t->n_con; k++) {
      const rc_tune_constraint *c = &t->con[k];
      for (int i = 0; i < 4; i++) {
        const rc_tune_figures *f = rows[i].f;
        sqlite3_reset(q);
        sqlite3_bind_int(q, 1, k);
        sqlite3_bind_text(q, 2, rc_tune_metric_names[c->metric], -1, SQLITE_STATIC);
        sqlite3_bind_text(q, 3, rc_tune_cstat_names[c->stat], -1, SQLITE_STATIC);
        sqlite3_bind_text(q, 4, rc_tune_metric_units[c->metric], -1, SQLITE_STATIC);
        rc_bind_real(q, 5, c->bound);
        sqlite3_bind_text(q, 6, c->text, -1, SQLITE_STATIC);
        sqlite3_bind_text(q, 7, rows[i].set, -1, SQLITE_STATIC);
        sqlite3_bind_text(q, 8, rows[i].gains, -1, SQLITE_STATIC);
        rc_bind_real(q, 9, f->con_value[k]);
        rc_bind_real(q, 10, f->con_margin[k]);
        sqlite3_bind_int(q, 11, f->con_ok[k]);
        rc = sqlite3_step(q);
        if (rc != SQLITE_DONE) goto fail;
      }
    }
    sqlite3_finalize(q);
    q = NULL;
  }
  rc = sqlite3_prepare_v2(t->db,
                          "UPDATE tune_run SET status = ?1, finished = " RC_TUNE_DB_NOW
                          " WHERE id = 1",
                          -1, &q, NULL);
  if (rc != SQLITE_OK) goto fail;
  sqlite3_bind_text(q, 1, status, -1, SQLITE_STATIC);
  rc = sqlite3_step(q);
  if (rc != SQLITE_DONE) goto fail;
  return rc_tune_db_end(t, q, SQLITE_DONE, "writing the result to", diag);
fail:
  return rc_tune_db_end(t, q, rc, "writing the result to", diag);
}

rc_status rc_tune_db_points(rc_tune_db *t, const rc_tune_spec *spec,
                            rc_tune_figures f[4][RC_TUNE_PTS_MAX], rc_diag *diag) {
  if (!t) return RC_OK;
  static const char *const sets[4][2] = {
      {"in_sample", "before"}, {"in_sample", "after"}, {"validation", "before"},
      {"validation", "after"}};
  sqlite3_stmt *q = NULL;
  int rc = sqlite3_exec(t->db,
                        "BEGIN IMMEDIATE; CREATE TABLE " RC_TUNE_POINTS_TABLE
                        "(point TEXT, file TEXT, weight REAL, sample_set TEXT, gains TEXT, n "
                        "INTEGER, objective REAL, mean_t_engage REAL, p95_t_engage REAL, "
                        "blockout_rate REAL, blockout_lo REAL, blockout_hi REAL, constraints_ok "
                        "INTEGER)",
                        NULL, NULL, NULL);
  if (rc != SQLITE_OK) goto fail;
  rc = sqlite3_prepare_v2(t->db,
                          "INSERT INTO " RC_TUNE_POINTS_TABLE
                          " VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13)",
                          -1, &q, NULL);
  if (rc != SQLITE_OK) goto fail;
  for (int k = 0; k < spec->n_pts; k++)
    for (int i = 0; i < 4; i++) {
      const rc_tune_figures *g = &f[i][k];
      sqlite3_reset(q);
      sqlite3_bind_text(q, 1, spec->pts[k].name, -1, SQLITE_STATIC);
      sqlite3_bind_text(q, 2, spec->pts[k].path, -1, SQLITE_STATIC);
      rc_bind_real(q, 3, spec->pts[k].weight);
      sqlite3_bind_text(q, 4, sets[i][0], -1, SQLITE_STATIC);
      sqlite3_bind_text(q, 5, sets[i][1], -1, SQLITE_STATIC);
      sqlite3_bind_int64(q, 6, g->n);
      rc_bind_real(q, 7, g->objective);
      rc_bind_real(q, 8, g->mean_t_engage);
      rc_bind_real(q, 9, g->p95_t_engage);
      rc_bind_real(q, 10, g->blockout_rate);
      rc_bind_real(q, 11, g->blockout_lo);
      rc_bind_real(q, 12, g->blockout_hi);
      sqlite3_bind_int(q, 13, g->con_all_ok);
      rc = sqlite3_step(q);
      if (rc != SQLITE_DONE) goto fail;
    }
  return rc_tune_db_end(t, q, SQLITE_DONE, "writing the points to", diag);
fail:
  return rc_tune_db_end(t, q, rc, "writing the points to", diag);
}

rc_status rc_tune_db_sync(rc_tune_db *t, const rc_tune_spec *spec, const char *file, int n,
                         const rc_tune_sync *sync, rc_diag *diag) {
  if (!t) return RC_OK;
  sqlite3_stmt *q = NULL;
  int rc = sqlite3_exec(t->db,
                        "BEGIN IMMEDIATE; CREATE TABLE " RC_TUNE_SYNC_TABLE
                        "(point TEXT, file TEXT, feasible INTEGER, drag REAL, clutch_drag REAL, "
                        "other_drag REAL, cone_max REAL, current REAL, current_from TEXT, "
                        "pressure REAL, force REAL, mu_c REAL, w_sync REAL, reason TEXT)",
                        NULL, NULL, NULL);
  if (rc != SQLITE_OK) goto fail;
  rc = sqlite3_prepare_v2(t->db,
                          "INSERT INTO " RC_TUNE_SYNC_TABLE " VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, "
                          "?8, ?9, ?10, ?11, ?12, ?13, ?14)",
                          -1, &q, NULL);
  if (rc != SQLITE_OK) goto fail;
  for (int k = 0; k < n; k++) {
    const rc_tune_sync *c = &sync[k];
    sqlite3_reset(q);
    if (spec->n_pts > 0) {
      sqlite3_bind_text(q, 1, spec->pts[k].name, -1, SQLITE_STATIC);
      sqlite3_bind_text(q, 2, spec->pts[k].path, -1, SQLITE_STATIC);
    } else {
      sqlite3_bind_null(q, 1);
      sqlite3_bind_text(q, 2, file, -1, SQLITE_STATIC);
    }
    sqlite3_bind_int(q, 3, c->feasible);
    rc_bind_real(q, 4, c->T_drag);
    rc_bind_real(q, 5, c->T_clutch);
    rc_bind_real(q, 6, c->T_other);
    rc_bind_real(q, 7, c->T_cone);
    rc_bind_real(q, 8, c->I_most);
    sqlite3_bind_text(q, 9, c->I_from ? c->I_from : "", -1, SQLITE_STATIC);
    rc_bind_real(q, 10, c->p);
    rc_bind_real(q, 11, c->F);
    rc_bind_real(q, 12, c->mu_c);
    rc_bind_real(q, 13, c->w_sync);
    sqlite3_bind_text(q, 14, c->reason, -1, SQLITE_STATIC);
    rc = sqlite3_step(q);
    if (rc != SQLITE_DONE) goto fail;
  }
  return rc_tune_db_end(t, q, SQLITE_DONE, "writing the synchronization check to", diag);
fail:
  return rc_tune_db_end(t, q, rc, "writing the synchronization check to", diag);
}

rc_status rc_tune_db_front(rc_tune_db *t, const rc_tune_spec *spec, int con,
                           const rc_tune_figures *start_in, const rc_tune_figures *start_val,
                           const struct rc_tune_front_point *pts, int k, rc_diag *diag) {
  if (!t) return RC_OK;
  const rc_tune_constraint *c = &spec->con[con];
  sqlite3_stmt *q = NULL;
  int rc = sqlite3_exec(t->db,
                        "BEGIN IMMEDIATE; CREATE TABLE " RC_TUNE_FRONT_TABLE
                        "(i INTEGER, metric TEXT, stat TEXT, unit TEXT, bound REAL, objective "
                        "REAL, value REAL, val_objective REAL, val_value REAL, feasible INTEGER, "
                        "overlay TEXT)",
                        NULL, NULL, NULL);
  if (rc != SQLITE_OK) goto fail;
  rc = sqlite3_prepare_v2(t->db,
                          "INSERT INTO " RC_TUNE_FRONT_TABLE
                          " VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11)",
                          -1, &q, NULL);
  if (rc != SQLITE_OK) goto fail;
  for (int i = 0; i <= k; i++) {
    const rc_tune_figures *in = i ? &pts[i - 1].in : start_in;
    const rc_tune_figures *val = i ? &pts[i - 1].val : start_val;
    sqlite3_reset(q);
    sqlite3_bind_int(q, 1, i);
    sqlite3_bind_text(q, 2, rc_tune_metric_names[c->metric], -1, SQLITE_STATIC);
    sqlite3_bind_text(q, 3, rc_tune_cstat_names[c->stat], -1, SQLITE_STATIC);
    sqlite3_bind_text(q, 4, rc_tune_metric_units[c->metric], -1, SQLITE_STATIC);
    rc_bind_real(q, 5, i ? pts[i - 1].bound : NAN);
    rc_bind_real(q, 6, in->objective);
    rc_bind_real(q, 7, in->con_value[con]);
    rc_bind_real(q, 8, val->objective);
    rc_bind_real(q, 9, val->con_value[con]);
    sqlite3_bind_int(q, 10, in->con_all_ok);
    if (i)
      sqlite3_bind_text(q, 11, pts[i - 1].overlay, -1, SQLITE_STATIC);
    else
      sqlite3_bind_null(q, 11);
    rc = sqlite3_step(q);
    if (rc != SQLITE_DONE) goto fail;
  }
  return rc_tune_db_end(t, q, SQLITE_DONE, "writing the front to", diag);
fail:
  return rc_tune_db_end(t, q, rc, "writing the front to", diag);
}

rc_status rc_tune_db_set_status(rc_tune_db *t, const char *status, rc_diag *diag) {
  if (!t) return RC_OK;
  sqlite3_stmt *q = NULL;
  int rc = sqlite3_prepare_v2(t->db,
                              "UPDATE tune_run SET status = ?1, finished = " RC_TUNE_DB_NOW
                              " WHERE id = 1",
                              -1, &q, NULL);
  if (rc == SQLITE_OK) {
    sqlite3_bind_text(q, 1, status, -1, SQLITE_STATIC);
    rc = sqlite3_step(q);
    if (rc == SQLITE_DONE) rc = SQLITE_OK;
  }
  sqlite3_finalize(q);
  if (rc != SQLITE_OK) return rc_sql_fail(diag, t->db, rc, "writing the status to", t->path);
  return RC_OK;
}

void rc_tune_db_close(rc_tune_db *t) {
  if (!t) return;
  sqlite3_finalize(t->ins_history);
  sqlite3_close(t->db);
  free(t);
}

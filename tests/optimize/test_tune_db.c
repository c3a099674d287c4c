/* test_tune_db.c - the tables of a tuning run (optimize/rc_tune_db.c), the
 * contract with the report: a new file with exactly the documented columns and
 * rows (tuned values bit for bit, NULL for undefined figures), the tables next
 * to a sweep's (which still exports), and the refusals: a second tuning run,
 * a file that is not SQLite (left as it was), a directory. */
#include <sqlite3.h>
#include <sys/stat.h>

#include "optimize/rc_tune_db.h"
#include "optimize/rc_tune_run.h"
#include "util/rc_cli_fixture.h"
#include "util/rc_tune_problem.h"

/* ---- the database ---- */

/* the first column of the first row of sql as text ("" for NULL), into buf */
static const char *rc_sql_text(sqlite3 *db, const char *sql, char *buf, size_t size) {
  sqlite3_stmt *q = NULL;
  buf[0] = '\0';
  assert_int_equal(sqlite3_prepare_v2(db, sql, -1, &q, NULL), SQLITE_OK);
  if (sqlite3_step(q) == SQLITE_ROW && sqlite3_column_type(q, 0) != SQLITE_NULL)
    snprintf(buf, size, "%s", (const char *)sqlite3_column_text(q, 0));
  sqlite3_finalize(q);
  return buf;
}

/* "name type, name type, ..." of a table */
static const char *rc_sql_columns(sqlite3 *db, const char *table, char *buf, size_t size) {
  char sql[128];
  sqlite3_stmt *q = NULL;
  size_t n = 0;
  snprintf(sql, sizeof sql, "PRAGMA table_info(%s)", table);
  assert_int_equal(sqlite3_prepare_v2(db, sql, -1, &q, NULL), SQLITE_OK);
  buf[0] = '\0';
  while (sqlite3_step(q) == SQLITE_ROW && n < size)
    n += (size_t)snprintf(buf + n, size - n, "%s%s %s%s", n ? ", " : "",
                          (const char *)sqlite3_column_text(q, 1),
                          (const char *)sqlite3_column_text(q, 2),
                          sqlite3_column_int(q, 5) ? " PK" : "");
  sqlite3_finalize(q);
  return buf;
}

static void rc_db_fill(rc_problem *pb, rc_tune_db *db) {
  double x[4] = {50, 1000, 0.01, 1e-3};
  rc_optim_point p = {.eval = 1, .stage = 0, .x = x};
  p.f.objective = 0.21;
  p.f.aux[0] = 0.2;
  p.f.aux[1] = 0.25;
  p.f.aux[2] = 0;
  assert_int_equal(rc_tune_db_history(db, &p, "start", &pb->diag), RC_OK);
  p.eval = 2;
  p.f.aux[1] = NAN;
  assert_int_equal(rc_tune_db_history(db, &p, "CRS2_LM", &pb->diag), RC_OK);
  rc_tune_figures f[4];
  for (int i = 0; i < 4; i++) {
    memset(&f[i], 0, sizeof f[i]);
    f[i].n = i < 2 ? 6 : 8;
    f[i].objective = 0.2 - 0.01 * i;
    f[i].mean_t_engage = 0.19;
    f[i].p95_t_engage = 0.24;
    f[i].blockout_rate = 0.125 * (i == 2);
    f[i].blockout_lo = 0;
    f[i].blockout_hi = 0.4;
  }
  /* the tuned gains' runs through the states on the tuning set */
  f[1].visits[RC_TS_PRESYNC] = 6;
  f[1].visits[RC_TS_SYNC] = 5;
  f[1].visits[RC_TS_INDEX] = 4;
  assert_int_equal(rc_tune_db_finish(db, rc_tuned, &f[0], &f[1], &f[2], &f[3], "done", &pb->diag),
                   RC_OK);
}

static void test_db_new(void **state) {
  rc_fx *fx = *state;
  rc_problem *pb = rc_problem_load(fx);
  const char *path = fx_path(fx, "t.db");
  fx_path(fx, "t.db-wal");
  fx_path(fx, "t.db-shm");
  rc_tune_db *db = NULL;
  rc_status st = rc_tune_db_create(path, pb->path, "CRS2_LM+BOBYQA", &pb->spec, &db, &pb->diag);
  if (st != RC_OK) print_error("%s\n", pb->diag.msg);
  assert_int_equal(st, RC_OK);
  sqlite3 *s = NULL;
  char buf[2048];
  assert_int_equal(sqlite3_open_v2(path, &s, SQLITE_OPEN_READONLY, NULL), SQLITE_OK);
  assert_string_equal(rc_sql_text(s, "SELECT status FROM tune_run", buf, sizeof buf), "running");
  assert_string_equal(rc_sql_text(s, "SELECT finished FROM tune_run", buf, sizeof buf), "");
  rc_db_fill(pb, db);
  rc_tune_db_close(db);
  /* the contract's tables, exactly */
  assert_string_equal(rc_sql_columns(s, "tune_run", buf, sizeof buf),
                      "id INTEGER PK, param_file TEXT, algorithm TEXT, seed INTEGER, samples "
                      "INTEGER, objective_kind TEXT, started TEXT, finished TEXT, status TEXT, "
                      "vehicles INTEGER");
  assert_string_equal(rc_sql_columns(s, "tune_gains", buf, sizeof buf),
                      "key TEXT, unit TEXT, lower REAL, upper REAL, start REAL, tuned REAL, "
                      "state TEXT, samples_in_state INTEGER, at_bound TEXT");
  assert_string_equal(rc_sql_columns(s, "tune_history", buf, sizeof buf),
                      "eval INTEGER PK, stage TEXT, objective REAL, mean_t_engage REAL, "
                      "p95_t_engage REAL, blockout_rate REAL, violation REAL, "
                      "controller.presync.Kp REAL, "
                      "controller.index.Ki REAL, controller.sync.t_ramp REAL, "
                      "controller.presync.dx1 REAL");
  assert_string_equal(rc_sql_columns(s, "tune_validation", buf, sizeof buf),
                      "sample_set TEXT, gains TEXT, n INTEGER, objective REAL, mean_t_engage "
                      "REAL, p95_t_engage REAL, blockout_rate REAL, blockout_lo REAL, "
                      "blockout_hi REAL");
  assert_string_equal(rc_sql_text(s, "PRAGMA journal_mode", buf, sizeof buf), "wal");
  assert_string_equal(rc_sql_text(s, "PRAGMA application_id", buf, sizeof buf), "0");
  /* the rows */
  assert_string_equal(rc_sql_text(s, "SELECT param_file || ' ' || algorithm || ' ' || seed || ' "
                                     "' || samples || ' ' || objective_kind || ' ' || status "
                                     "FROM tune_run WHERE id = 1",
                                  buf, sizeof buf),
                      strcat(strcpy((char[PATH_MAX + 64]){0}, pb->path),
                             " CRS2_LM+BOBYQA 1 6 mean done"));
  assert_true(strlen(rc_sql_text(s, "SELECT finished FROM tune_run", buf, sizeof buf)) == 20);
  assert_string_equal(rc_sql_text(s, "SELECT group_concat(key || ':' || unit || ':' || lower || "
                                     "':' || upper || ':' || start, ' ') FROM tune_gains",
                                  buf, sizeof buf),
                      "controller.presync.Kp:A/m:10.0:300.0:40.0 "
                      "controller.index.Ki:A/(m s):0.0:100000.0:20000.0 "
                      "controller.sync.t_ramp:s:0.0:0.05:0.02 "
                      "controller.presync.dx1:m:0.0001:0.002:0.001");
  /* each tunable's state, the samples that ran it with the tuned gains, none at a bound */
  assert_string_equal(rc_sql_text(s, "SELECT group_concat(state || ':' || samples_in_state || ':' "
                                     "|| ifnull(at_bound, '-'), ' ') FROM tune_gains",
                                  buf, sizeof buf),
                      "PRESYNC:6:- INDEX:4:- SYNC:5:- PRESYNC:6:-");
  sqlite3_stmt *q = NULL;
  assert_int_equal(sqlite3_prepare_v2(s, "SELECT tuned FROM tune_gains ORDER BY rowid", -1, &q,
                                      NULL),
                   SQLITE_OK);
  for (int i = 0; i < 4; i++) {
    assert_int_equal(sqlite3_step(q), SQLITE_ROW);
    double v = sqlite3_column_double(q, 0);
    assert_memory_equal(&v, &rc_tuned[i], sizeof v);
  }
  sqlite3_finalize(q);
  assert_string_equal(rc_sql_text(s, "SELECT count(*) || ' ' || sum(p95_t_engage IS NULL) FROM "
                                     "tune_history",
                                  buf, sizeof buf),
                      "2 1");
  assert_string_equal(rc_sql_text(s, "SELECT \"controller.sync.t_ramp\" FROM tune_history "
                                     "WHERE eval = 2",
                                  buf, sizeof buf),
                      "0.01");
  assert_string_equal(rc_sql_text(s, "SELECT group_concat(sample_set || '/' || gains || '/' || n "
                                     "|| '/' || blockout_rate, ' ') FROM tune_validation",
                                  buf, sizeof buf),
                      "in_sample/before/6/0.0 in_sample/after/6/0.0 validation/before/8/0.125 "
                      "validation/after/8/0.0");
  sqlite3_close(s);
  /* a second tuning run into the same file is refused, the file kept */
  st = rc_tune_db_create(path, pb->path, "BOBYQA", &pb->spec, &db, &pb->diag);
  assert_int_equal(st, RC_ERR_IO);
  assert_null(db);
  assert_non_null(strstr(pb->diag.msg, "already holds a tuning run (table tune_run)"));
  assert_int_equal(sqlite3_open_v2(path, &s, SQLITE_OPEN_READONLY, NULL), SQLITE_OK);
  assert_string_equal(rc_sql_text(s, "SELECT count(*) FROM tune_history", buf, sizeof buf), "2");
  sqlite3_close(s);
  rc_problem_free(pb);
}

/* the tables are added next to a sweep's; other files are refused */
static void test_db_next_to_sweep(void **state) {
  rc_fx *fx = *state;
  rc_problem *pb = rc_problem_load(fx);
  const char *path = fx_path(fx, "sweep.db");
  fx_path(fx, "sweep.db-wal");
  fx_path(fx, "sweep.db-shm");
  rc_cmd *c = RUN(fx, "batch", pb->path, "--samples", "5", "--out", path, "--quiet");
  want_exit(c, 0);
  rc_tune_db *db = NULL;
  rc_status st = rc_tune_db_create(path, pb->path, "SBPLX", &pb->spec, &db, &pb->diag);
  if (st != RC_OK) print_error("%s\n", pb->diag.msg);
  assert_int_equal(st, RC_OK);
  rc_db_fill(pb, db);
  rc_tune_db_close(db);
  sqlite3 *s = NULL;
  char buf[256];
  assert_int_equal(sqlite3_open_v2(path, &s, SQLITE_OPEN_READONLY, NULL), SQLITE_OK);
  assert_string_equal(rc_sql_text(s, "SELECT count(*) FROM samples", buf, sizeof buf), "5");
  assert_string_equal(rc_sql_text(s, "SELECT count(*) FROM tune_validation", buf, sizeof buf),
                      "4");
  sqlite3_close(s);
  /* the sweep still exports */
  c = RUN(fx, "export", path, "--csv");
  want_exit(c, 0);
  /* not SQLite: refused and left as it was */
  const char *junk = fx_write(fx, "junk.db", "this is not a database, not at all\n");
  st = rc_tune_db_create(junk, pb->path, "SBPLX", &pb->spec, &db, &pb->diag);
  assert_int_equal(st, RC_ERR_IO);
  assert_non_null(strstr(pb->diag.msg, "(not an SQLite file)"));
  char *text = read_text(junk);
  assert_string_equal(text, "this is not a database, not at all\n");
  free(text);
  /* a directory */
  st = rc_tune_db_create(fx->dir, pb->path, "SBPLX", &pb->spec, &db, &pb->diag);
  assert_int_equal(st, RC_ERR_IO);
  assert_non_null(strstr(pb->diag.msg, "directory"));
  rc_problem_free(pb);
}

/* ---- constraints, the front, a failed run's status, refusals at create ---- */

/* the problem of rc_tune_problem.h with one constraint, v_ring p99 <= 0.5 m/s */
static rc_problem *rc_problem_con(rc_fx *fx) {
  rc_problem *pb = calloc(1, sizeof *pb);
  assert_non_null(pb);
  pb->set = malloc(sizeof *pb->set);
  assert_non_null(pb->set);
  char text[4096];
  snprintf(text, sizeof text,
           "base: %s\n"
           "spread:\n"
           "  scenario.z: uniform(-pitch/2, pitch/2)\n"
           "tune:\n"
           "  samples: 6\n"
           "  validation: {samples: 8}\n"
           "  constraints:\n"
           "    v_ring: {p99: 500 mm/s}\n"
           "  tunables:\n"
           "    controller.presync.Kp: {lower: 10, upper: 300}\n",
           RC_DOWNSHIFT_FILE);
  snprintf(pb->path, sizeof pb->path, "%s", fx_write(fx, "con.yaml", text));
  rc_status st = rc_params_load(pb->path, NULL, 0, pb->set, &pb->diag);
  if (st == RC_OK) st = rc_spread_load(pb->path, NULL, 0, pb->set, &pb->sp, &pb->diag);
  if (st == RC_OK) st = rc_tune_spec_read(pb->path, &pb->spec, &pb->diag);
  if (st == RC_OK) st = rc_tune_spec_resolve(&pb->spec, pb->set, &pb->sp, &pb->diag);
  if (st != RC_OK) print_error("%s\n", pb->diag.msg);
  assert_int_equal(st, RC_OK);
  assert_int_equal(pb->spec.n_con, 1);
  return pb;
}

/* figures with constraint value v (bound 0.5 m/s: margin 0.5 - v, ok v <= 0.5) */
static rc_tune_figures rc_con_figures(int n, double objective, double v) {
  rc_tune_figures f;
  memset(&f, 0, sizeof f);
  f.n = n;
  f.objective = objective;
  f.mean_t_engage = f.p95_t_engage = 0.2;
  f.n_con = 1;
  f.con_value[0] = v;
  f.con_margin[0] = 0.5 - v;
  f.con_ok[0] = v <= 0.5;
  f.con_all_ok = f.con_ok[0];
  return f;
}

static void test_db_constraints_front_status(void **state) {
  rc_fx *fx = *state;
  rc_problem *pb = rc_problem_con(fx);
  const char *path = fx_path(fx, "c.db");
  fx_path(fx, "c.db-wal");
  fx_path(fx, "c.db-shm");
  rc_tune_db *db = NULL;
  assert_int_equal(rc_tune_db_create(path, pb->path, "ISRES+COBYLA", &pb->spec, &db, &pb->diag),
                   RC_OK);
  rc_tune_figures f[4] = {rc_con_figures(6, 0.3, 0.625), rc_con_figures(6, 0.25, 0.375),
                          rc_con_figures(8, 0.3, 0.75), rc_con_figures(8, 0.25, NAN)};
  double tuned = 120.0;
  assert_int_equal(rc_tune_db_finish(db, &tuned, &f[0], &f[1], &f[2], &f[3], "done", &pb->diag),
                   RC_OK);
  /* the front: the start (no bound, no overlay) and two tightened bounds */
  rc_tune_front_point pts[2];
  memset(pts, 0, sizeof pts);
  pts[0].bound = 0.4;
  pts[0].in = rc_con_figures(6, 0.26, 0.375);
  pts[0].val = rc_con_figures(8, 0.27, 0.5);
  snprintf(pts[0].overlay, sizeof pts[0].overlay, "front_1.yaml");
  pts[1].bound = 0.25;
  pts[1].in = rc_con_figures(6, 0.28, 0.25);
  pts[1].in.con_all_ok = false;
  pts[1].val = rc_con_figures(8, 0.29, 0.125);
  snprintf(pts[1].overlay, sizeof pts[1].overlay, "front_2.yaml");
  assert_int_equal(rc_tune_db_front(db, &pb->spec, 0, &f[0], &f[2], pts, 2, &pb->diag), RC_OK);
  /* a later failure sets the status alone */
  assert_int_equal(rc_tune_db_set_status(db, "failed", &pb->diag), RC_OK);
  rc_tune_db_close(db);
  /* without --db there is nothing to write */
  assert_int_equal(rc_tune_db_set_status(NULL, "failed", &pb->diag), RC_OK);
  assert_int_equal(rc_tune_db_front(NULL, &pb->spec, 0, &f[0], &f[2], pts, 2, &pb->diag), RC_OK);

  sqlite3 *s = NULL;
  char buf[2048];
  assert_int_equal(sqlite3_open_v2(path, &s, SQLITE_OPEN_READONLY, NULL), SQLITE_OK);
  assert_string_equal(rc_sql_columns(s, "tune_constraints", buf, sizeof buf),
                      "idx INTEGER, metric TEXT, stat TEXT, unit TEXT, bound REAL, bound_text "
                      "TEXT, sample_set TEXT, gains TEXT, value REAL, margin REAL, ok INTEGER");
  /* four rows of constraint 0, in SI (500 mm/s is 0.5 m/s); NaN is NULL */
  assert_string_equal(rc_sql_text(s, "SELECT group_concat(idx || ':' || metric || ':' || stat || "
                                     "':' || unit || ':' || bound || ':' || bound_text || ':' || "
                                     "sample_set || '/' || gains || ':' || ifnull(value, 'null') "
                                     "|| ':' || ifnull(margin, 'null') || ':' || ok, ' ') FROM "
                                     "tune_constraints",
                                  buf, sizeof buf),
                      "0:v_ring:p99:m/s:0.5:500 mm/s:in_sample/before:0.625:-0.125:0 "
                      "0:v_ring:p99:m/s:0.5:500 mm/s:in_sample/after:0.375:0.125:1 "
                      "0:v_ring:p99:m/s:0.5:500 mm/s:validation/before:0.75:-0.25:0 "
                      "0:v_ring:p99:m/s:0.5:500 mm/s:validation/after:null:null:0");
  assert_string_equal(rc_sql_text(s, "SELECT group_concat(ifnull(bound, 'null') || '/' || "
                                     "objective || '/' || value || '/' || val_objective || '/' || "
                                     "val_value || '/' || feasible || '/' || ifnull(overlay, "
                                     "'null'), ' ') FROM tune_front ORDER BY i",
                                  buf, sizeof buf),
                      "null/0.3/0.625/0.3/0.75/0/null 0.4/0.26/0.375/0.27/0.5/1/front_1.yaml "
                      "0.25/0.28/0.25/0.29/0.125/0/front_2.yaml");
  assert_string_equal(rc_sql_text(s, "SELECT status FROM tune_run", buf, sizeof buf), "failed");
  assert_true(strlen(rc_sql_text(s, "SELECT finished FROM tune_run", buf, sizeof buf)) == 20);
  sqlite3_close(s);

  /* refusals before anything is created: a path too long, a missing folder */
  char lng[1200];
  memset(lng, 'a', sizeof lng - 1);
  lng[sizeof lng - 1] = '\0';
  assert_int_equal(rc_tune_db_create(lng, pb->path, "BOBYQA", &pb->spec, &db, &pb->diag),
                   RC_ERR_IO);
  assert_null(db);
  assert_non_null(strstr(pb->diag.msg, "path too long"));
  const char *nodir = fx_path(fx, "no/such/dir.db");
  assert_int_equal(rc_tune_db_create(nodir, pb->path, "BOBYQA", &pb->spec, &db, &pb->diag),
                   RC_ERR_IO);
  assert_null(db);
  assert_non_null(strstr(pb->diag.msg, "cannot create"));
  assert_non_null(strstr(pb->diag.msg, "no/such/dir.db: No such file or directory"));
  rc_problem_free(pb);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_db_new, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_db_next_to_sweep, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_db_constraints_front_status, fx_setup, fx_teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

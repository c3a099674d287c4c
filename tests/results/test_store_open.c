/* test_store_open.c - the one opener of railcal database files
 * (results/rc_store_open.c): files that are no railcal results database, the
 * writer's lock held by a live process and dropped by a killed one, and reading
 * with read permission only (a read-only directory or file, a live writer),
 * the summary pass's open for writing (merge) under the writer's lock. */
#define _DEFAULT_SOURCE /* setgroups (util/rc_lock_child.h) */
#include "results/rc_store_fixture.h"
#include "util/rc_lock_child.h"

/* files that are not railcal databases, missing files, unknown tables */
static void test_not_railcal(void **state) {
  rc_tdb *t = *state;
  char text[RC_PATH], other[RC_PATH], missing[RC_PATH];
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  uint64_t done = 0;
  rc_status st;

  FILE *f = fopen(rc_tpath(t, "params.yaml", text), "w");
  assert_non_null(f);
  fputs("synchronizer:\n  mu_solid: 0.09\n# not a database, but long enough to look at\n", f);
  for (int i = 0; i < 20; i++) fputs("# padding padding padding padding padding padding\n", f);
  fclose(f);
  assert_int_equal(rc_store_resume(text, &m, &s, &done, &t->diag), RC_ERR_IO);
  assert_null(s);
  assert_has(t->diag.msg, text);
  assert_has(t->diag.msg, "is not a railcal results database");
  char *csv = rc_t_export(text, "samples", true, &st, &t->diag);
  assert_int_equal(st, RC_ERR_IO);
  assert_has(t->diag.msg, "is not a railcal results database");
  assert_string_equal(csv, "");
  free(csv);

  /* an SQLite file of someone else */
  rc_tpath(t, "other.db", other);
  rc_t_exec(other, "CREATE TABLE samples (idx INTEGER PRIMARY KEY, x REAL)");
  assert_int_equal(rc_store_resume(other, &m, &s, &done, &t->diag), RC_ERR_IO);
  assert_has(t->diag.msg, "is not a railcal results database");
  free(rc_t_export(other, "samples", true, &st, &t->diag));
  assert_int_equal(st, RC_ERR_IO);
  assert_has(t->diag.msg, "is not a railcal results database");

  /* railcal's own tune database (tune --db: tune_run, no application id): named
   * as what it is, with the command that continues it */
  char tune_db[RC_PATH];
  rc_tpath(t, "tuning.db", tune_db);
  rc_t_exec(tune_db, "CREATE TABLE tune_run(id INTEGER PRIMARY KEY, param_file TEXT)");
  assert_int_equal(rc_store_resume(tune_db, &m, &s, &done, &t->diag), RC_ERR_IO);
  assert_has(t->diag.msg, tune_db);
  assert_has(t->diag.msg, "is a railcal tune database (tune --db), not a sweep's results");
  assert_has(t->diag.msg, "railcal tune");

  /* nothing there */
  rc_tpath(t, "missing.db", missing);
  assert_int_equal(rc_store_resume(missing, &m, &s, &done, &t->diag), RC_ERR_IO);
  assert_has(t->diag.msg, missing);
  assert_has(t->diag.msg, "no such file, so nothing was started");
  free(rc_t_export(missing, "samples", true, &st, &t->diag));
  assert_int_equal(st, RC_ERR_IO);
  assert_has(t->diag.msg, "No such file");
  assert_int_equal(access(missing, F_OK), -1);

  /* a table the database does not hold: its tables are named */
  char path[RC_PATH];
  assert_int_equal(rc_store_create(rc_tpath(t, "tables.db", path), &m, &s, &t->diag), RC_OK);
  rc_store_close(s);
  free(rc_t_export(path, "runs", true, &st, &t->diag));
  assert_int_equal(st, RC_ERR_VALUE);
  assert_has(t->diag.msg, "no table \"runs\"");
  assert_has(t->diag.msg, "inputs, run, samples, summary");
  /* a tuning database (no application id, tune_ tables) exports its tables */
  char tune[RC_PATH];
  rc_tpath(t, "tune.db", tune);
  rc_t_exec(tune, "CREATE TABLE tune_gains (key TEXT, tuned REAL); INSERT INTO tune_gains "
                  "VALUES ('controller.presync.Kp', 0.8), ('b,c', NULL)");
  csv = rc_t_export(tune, "tune_gains", true, &st, &t->diag);
  assert_int_equal(st, RC_OK);
  assert_string_equal(csv, "key,tuned\ncontroller.presync.Kp,0.80000000000000004\n\"b,c\",\n");
  free(csv);
}

/* a sweep's database and its run, for a child */
typedef struct rc_t_run {
  const char *path;
  const rc_run_meta *m;
} rc_t_run;

/* the child: resume and append batches of RC_T_KILL_BATCH forever, telling the
 * parent once the first one is committed */
#define RC_T_KILL_BATCH 50

static int rc_t_writer_child(rc_child *c, void *arg) {
  const rc_t_run *run = arg;
  rc_diag diag = {{0}};
  rc_store *s = NULL;
  uint64_t done = 0;
  rc_sample_row *rows = calloc(RC_T_KILL_BATCH, sizeof *rows);
  struct timespec pause = {0, 1000000}, t0, now;
  if (!rows || rc_store_resume(run->path, run->m, &s, &done, &diag) != RC_OK) return 2;
  clock_gettime(CLOCK_MONOTONIC, &t0);
  for (uint64_t next = done;; next += RC_T_KILL_BATCH) {
    for (int i = 0; i < RC_T_KILL_BATCH; i++) rc_t_row(next + (uint64_t)i, &rows[i]);
    if (rc_store_append(s, rows, RC_T_KILL_BATCH, &diag) != RC_OK) return 2;
    if (next == done && !rc_child_tell(c, "x", 1)) return 2;
    nanosleep(&pause, NULL);
    /* never outlive a parent that forgot us */
    clock_gettime(CLOCK_MONOTONIC, &now);
    if (now.tv_sec - t0.tv_sec > 30) return 3;
  }
}

/* a writer killed with SIGKILL between (or inside) transactions leaves a prefix */
static void test_killed_writer(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH];
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  uint64_t done = 0;
  rc_child c;
  char x;
  m.n_samples = m.end = 1000000000;

  assert_int_equal(rc_store_create(rc_tpath(t, "kill.db", path), &m, &s, &t->diag), RC_OK);
  rc_store_close(s);
  rc_t_run run = {path, &m};
  rc_child_start(&c, rc_t_writer_child, &run);
  /* the first batch is in; let it run ~200 ms more, then kill it */
  bool heard = rc_child_hear(&c, &x, 1);
  struct timespec wait = {0, 200000000};
  nanosleep(&wait, NULL);
  assert_int_equal(kill(c.pid, SIGKILL), 0);
  assert_int_equal(rc_child_end(&c), 128 + SIGKILL);
  assert_true(heard);

  /* intact, still marked running, and a prefix of whole batches */
  rc_t_sql_is(path, "PRAGMA integrity_check", "ok");
  rc_t_sql_is(path, "SELECT status FROM run", "running");
  assert_int_equal(rc_store_resume(path, &m, &s, &done, &t->diag), RC_OK);
  assert_true(done >= RC_T_KILL_BATCH);
  assert_int_equal(done % RC_T_KILL_BATCH, 0);
  rc_t_check_rows(s, 2, 0, done);
  rc_t_put(s, done, done + 10, &t->diag);
  rc_store_close(s);
  rc_t_sql_is(path, "PRAGMA integrity_check", "ok");
}

/* ---- reading with read permission only ----
 *
 * The reader runs in a child process (util/rc_lock_child.h). Under root, where
 * permissions do not bite, the child drops to user nobody, for whom the
 * fixture's directory (root's) and files (root's, 0644) are read-only. The
 * child reports what it saw; the parent asserts, after it restored the
 * directory's mode for the teardown. */

typedef struct rc_t_seen {
  int dropped;          /* 1: the reader cannot write the directory, -1: cannot be arranged */
  int file_writable;    /* the reader may write the database file */
  rc_status st_read;    /* rc_store_open_read of db */
  uint64_t n_done;      /* its samples */
  rc_status st_export;  /* export of db's samples */
  int csv_lines;        /* lines of that export */
  rc_status st_write;   /* rc_store_open_write of db */
  rc_status st_missing; /* export of a file that is not there */
  rc_status st_notdb;   /* export of a text file */
  int left_wal, left_shm; /* db-wal, db-shm beside db after the reader closed */
  rc_status st_hot;     /* export of hot.db, whose -wal is beside it and no -shm */
  char msg_read[1024], msg_write[1024], msg_missing[1024], msg_notdb[1024], msg_hot[1024];
} rc_t_seen;

/* the reader's files: the database, a missing one, a text file; hold: it
 * keeps the database open until the parent says go */
typedef struct rc_t_reader {
  const char *dir, *db, *missing, *notdb;
  bool hold;
} rc_t_reader;

/* the reader's side: every read-only use of db (and of missing, notdb) */
static int rc_t_read_child(rc_child *c, void *arg) {
  const rc_t_reader *r = arg;
  const char *dir = r->dir, *db = r->db;
  rc_t_seen seen = {0};
  rc_diag diag = {{0}};
  rc_store *s = NULL;
  char name[RC_PATH + 8];
  seen.dropped = rc_child_drop_root() ? 1 : -1;
  seen.file_writable = access(db, W_OK) == 0;
  if (seen.dropped == 1 && !r->hold && access(dir, W_OK) == 0 && !seen.file_writable)
    seen.dropped = 2; /* only the file is read-only */
  if (seen.dropped == 1 && access(dir, W_OK) == 0) seen.dropped = 0;

  seen.st_read = rc_store_open_read(db, false, &s, &diag);
  snprintf(seen.msg_read, sizeof seen.msg_read, "%s", diag.msg);
  if (s && rc_store_count(s, &seen.n_done, &diag) != RC_OK) seen.n_done = UINT64_MAX;
  if (r->hold) {
    /* the parent tries to resume db while this store is open */
    if (!rc_child_tell(c, &seen, sizeof seen)) return 5;
    rc_child_wait(c);
    rc_store_close(s);
    return 0;
  }
  rc_store_close(s);
  s = NULL;

  char *csv = rc_t_export(db, "samples", true, &seen.st_export, &diag);
  for (const char *p = csv; p && *p; p++) seen.csv_lines += *p == '\n';
  free(csv);
  seen.st_write = rc_store_open_write(db, &s, &diag);
  snprintf(seen.msg_write, sizeof seen.msg_write, "%s", diag.msg);
  rc_store_close(s);
  free(rc_t_export(r->missing, "samples", true, &seen.st_missing, &diag));
  snprintf(seen.msg_missing, sizeof seen.msg_missing, "%s", diag.msg);
  free(rc_t_export(r->notdb, "samples", true, &seen.st_notdb, &diag));
  snprintf(seen.msg_notdb, sizeof seen.msg_notdb, "%s", diag.msg);
  snprintf(name, sizeof name, "%s/hot.db", dir);
  if (access(name, F_OK) == 0) {
    free(rc_t_export(name, "samples", true, &seen.st_hot, &diag));
    snprintf(seen.msg_hot, sizeof seen.msg_hot, "%s", diag.msg);
  }
  snprintf(name, sizeof name, "%s-wal", db);
  seen.left_wal = access(name, F_OK) == 0;
  snprintf(name, sizeof name, "%s-shm", db);
  seen.left_shm = access(name, F_OK) == 0;
  return rc_child_tell(c, &seen, sizeof seen) ? 0 : 5;
}

/* a database of n samples (closed: WAL mode, no -wal beside it), a text file */
static void rc_t_ro_files(rc_tdb *t, uint64_t n, char *db, char *missing, char *notdb) {
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  assert_int_equal(rc_store_create(rc_tpath(t, "ro.db", db), &m, &s, &t->diag), RC_OK);
  rc_t_put(s, 0, n, &t->diag);
  rc_store_close(s);
  rc_t_sql_is(db, "PRAGMA journal_mode", "wal");
  rc_tpath(t, "gone.db", missing);
  FILE *f = fopen(rc_tpath(t, "notes.txt", notdb), "w");
  assert_non_null(f);
  for (int i = 0; i < 40; i++) fputs("# not a database, but long enough to look at\n", f);
  assert_int_equal(fclose(f), 0);
}

/* run the reader on db with the directory in dir_mode and db in db_mode */
static rc_t_seen rc_t_read_as_other(rc_tdb *t, const char *db, const char *missing,
                                    const char *notdb, mode_t dir_mode, mode_t db_mode) {
  rc_t_seen seen = {0};
  rc_t_reader r = {t->dir, db, missing, notdb, false};
  rc_child c;
  assert_int_equal(chmod(db, db_mode), 0);
  assert_int_equal(chmod(t->dir, dir_mode), 0);
  rc_child_start(&c, rc_t_read_child, &r);
  bool heard = rc_child_hear(&c, &seen, sizeof seen);
  int status = rc_child_end(&c);
  chmod(t->dir, 0700);
  chmod(db, 0644);
  assert_true(heard);
  assert_int_equal(status, 0);
  if (seen.dropped < 0) skip(); /* root without CAP_SETUID: no other user to read as */
  return seen;
}

/* what every read-only use of a finished sweep's database must give */
static void rc_t_read_all(const rc_t_seen *seen, uint64_t n, const char *db,
                          const char *missing) {
  assert_int_equal(seen->st_read, RC_OK);
  assert_int_equal(seen->n_done, n);
  assert_int_equal(seen->st_export, RC_OK);
  assert_int_equal(seen->csv_lines, (int)n + 1);
  /* nothing left beside someone else's file */
  assert_false(seen->left_wal);
  assert_false(seen->left_shm);
  /* writing is refused, saying why */
  assert_int_equal(seen->st_write, RC_ERR_IO);
  assert_has(seen->msg_write, "cannot write to results database");
  assert_has(seen->msg_write, db);
  /* the messages of a missing file and of a text file are the usual ones */
  assert_int_equal(seen->st_missing, RC_ERR_IO);
  assert_has(seen->msg_missing, missing);
  assert_has(seen->msg_missing, "No such file");
  assert_int_equal(seen->st_notdb, RC_ERR_IO);
  assert_has(seen->msg_notdb, "is not a railcal results database");
}

/* a finished sweep's database in a directory the reader may not write */
static void test_read_only_directory(void **state) {
  rc_tdb *t = *state;
  char db[RC_PATH], missing[RC_PATH], notdb[RC_PATH];
  char hot[RC_PATH], hot_wal[RC_PATH + 8];
  rc_t_ro_files(t, 7, db, missing, notdb);
  /* a copy with a -wal beside it and no -shm (a sweep killed, its -shm removed):
   * SQLite needs the -shm, which cannot be made here */
  char *sql = sqlite3_mprintf("VACUUM INTO %Q", rc_tpath(t, "hot.db", hot));
  rc_t_exec(db, sql);
  sqlite3_free(sql);
  rc_t_exec(hot, "PRAGMA journal_mode = WAL");
  snprintf(hot_wal, sizeof hot_wal, "%s-wal", hot);
  FILE *f = fopen(hot_wal, "w");
  assert_non_null(f);
  assert_int_equal(fclose(f), 0);
  rc_t_seen seen = rc_t_read_as_other(t, db, missing, notdb, 0555, 0644);
  assert_int_equal(seen.dropped, 1); /* the reader really cannot write the directory */
  rc_t_read_all(&seen, 7, db, missing);
  assert_has(seen.msg_write, seen.file_writable ? "not writable" : "Permission denied");
  assert_int_equal(seen.st_hot, RC_ERR_IO);
  assert_has(seen.msg_hot, hot);
  assert_has(seen.msg_hot, "with read permission only");
  assert_has(seen.msg_hot, "a -wal file is beside it");
  assert_has(seen.msg_hot, "its directory is not writable");
  /* the file is as it was: still WAL, the same rows */
  rc_t_sql_is(db, "SELECT count(*) FROM samples", "7");
}

/* someone else's database in a directory the reader may write: read, and no
 * -wal or -shm of the reader's left beside it */
static void test_read_only_file(void **state) {
  rc_tdb *t = *state;
  char db[RC_PATH], missing[RC_PATH], notdb[RC_PATH];
  rc_t_ro_files(t, 5, db, missing, notdb);
  rc_t_seen seen = rc_t_read_as_other(t, db, missing, notdb, 0777, 0444);
  assert_int_equal(seen.dropped, 2); /* the directory is writable, the file is not */
  rc_t_read_all(&seen, 5, db, missing);
  assert_has(seen.msg_write, "Permission denied");
}

/* a sweep still writing: the reader (read-only directory) sees its committed
 * rows, which are still in the -wal only (an immutable open would miss them) */
static void test_read_live_writer(void **state) {
  rc_tdb *t = *state;
  char db[RC_PATH], missing[RC_PATH], notdb[RC_PATH];
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  rc_t_ro_files(t, 0, db, missing, notdb);
  uint64_t done = 0;
  assert_int_equal(rc_store_resume(db, &m, &s, &done, &t->diag), RC_OK);
  assert_int_equal(done, 0);
  rc_t_put(s, 0, 4, &t->diag);
  /* the rows are committed to the -wal, not yet to the file */
  char wal[RC_PATH + 8];
  snprintf(wal, sizeof wal, "%s-wal", db);
  assert_int_equal(access(wal, F_OK), 0);
  rc_t_seen seen = rc_t_read_as_other(t, db, missing, notdb, 0555, 0644);
  rc_store_close(s);
  assert_int_equal(seen.dropped, 1);
  assert_int_equal(seen.st_read, RC_OK);
  assert_int_equal(seen.n_done, 4);
  assert_int_equal(seen.st_export, RC_OK);
  assert_int_equal(seen.csv_lines, 5);
}

/* a child that commits rows 0 .. 3 to run's database and ends without closing it */
static int rc_t_dying_writer(rc_child *c, void *arg) {
  (void)c;
  const rc_t_run *run = arg;
  rc_store *s = NULL;
  uint64_t done = 0;
  rc_diag d;
  if (rc_store_resume(run->path, run->m, &s, &done, &d) != RC_OK) return 3;
  return rc_t_append(s, 0, 4, &d) == RC_OK ? 0 : 4;
}

/* a killed sweep's database read through a symlink in another directory: its
 * -wal (with the rows not yet checkpointed) is beside the real file, where
 * SQLite keeps it, so the reader must look there: looking beside the link, it
 * opened the file as immutable and silently skipped those rows */
static void test_read_killed_through_symlink(void **state) {
  rc_tdb *t = *state;
  char db[RC_PATH], missing[RC_PATH], notdb[RC_PATH], links[RC_PATH], link[RC_PATH + 16];
  rc_t_ro_files(t, 0, db, missing, notdb);
  /* a writer that commits 4 rows and dies without closing (its -wal stays) */
  rc_run_meta m = rc_t_meta();
  rc_t_run run = {db, &m};
  rc_child c;
  rc_child_start(&c, rc_t_dying_writer, &run);
  assert_int_equal(rc_child_end(&c), 0);
  char wal[RC_PATH + 8];
  snprintf(wal, sizeof wal, "%s-wal", db);
  assert_int_equal(access(wal, F_OK), 0);
  rc_tpath(t, "links", links);
  assert_int_equal(mkdir(links, 0755), 0);
  snprintf(link, sizeof link, "%s/l.db", links);
  assert_int_equal(symlink(db, link), 0);
  rc_t_seen seen = rc_t_read_as_other(t, link, missing, notdb, 0555, 0644);
  if (seen.dropped < 0) skip(); /* root without CAP_SETUID: no other user to read as */
  assert_int_equal(seen.st_read, RC_OK);
  assert_int_equal(seen.n_done, 4);
  assert_int_equal(seen.csv_lines, 5);
}

/* a sweep resumed while a reader without write access reads the file (no -wal,
 * so the reader opened it as immutable) is refused, naming the reader */
static void test_resume_while_read(void **state) {
  rc_tdb *t = *state;
  char db[RC_PATH], missing[RC_PATH], notdb[RC_PATH];
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  uint64_t done = 0;
  rc_t_seen seen = {0};
  rc_t_reader r = {t->dir, db, missing, notdb, true};
  rc_child c;
  rc_t_ro_files(t, 3, db, missing, notdb);
  assert_int_equal(chmod(t->dir, 0555), 0);
  rc_child_start(&c, rc_t_read_child, &r);
  bool heard = rc_child_hear(&c, &seen, sizeof seen);
  /* the writer, in a directory it may write */
  chmod(t->dir, 0700);
  rc_status st = heard && seen.dropped == 1 ? rc_store_resume(db, &m, &s, &done, &t->diag)
                                            : RC_ERR_INTERNAL;
  rc_store_close(s);
  s = NULL;
  int status = rc_child_end(&c);
  assert_true(heard);
  assert_int_equal(status, 0);
  if (seen.dropped < 0) skip();
  assert_int_equal(seen.dropped, 1);
  assert_int_equal(seen.st_read, RC_OK);
  assert_int_equal(seen.n_done, 3);
  rc_assert_refused(st, t->diag.msg, RC_READ_BY, c.pid);
  /* the reader gone, the sweep resumes */
  assert_int_equal(rc_store_resume(db, &m, &s, &done, &t->diag), RC_OK);
  assert_int_equal(done, 3);
  rc_store_close(s);
}

/* a resume of run's database, closed again */
static rc_status rc_t_try_resume(void *arg, rc_diag *d) {
  const rc_t_run *run = arg;
  rc_store *r = NULL;
  uint64_t n = 0;
  rc_status st = rc_store_resume(run->path, run->m, &r, &n, d);
  rc_store_close(r);
  return st;
}

/* a child that holds run's database open for resume until go */
static int rc_t_hold_child(rc_child *c, void *arg) {
  const rc_t_run *run = arg;
  rc_diag d = {{0}};
  rc_store *r = NULL;
  uint64_t n = 0;
  if (rc_store_resume(run->path, run->m, &r, &n, &d) != RC_OK) return 2;
  bool held = rc_child_holding(c);
  rc_store_close(r);
  return held ? 0 : 3;
}

/* merge's summary pass opens the merged file with rc_store_open_write: it
 * takes the writer's lock, so a sweep resumed meanwhile is refused naming it,
 * and it is refused while a sweep writes the file (it took no lock) */
static void test_write_takes_lock(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH];
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL, *w = NULL;
  uint64_t done = 0;
  assert_int_equal(rc_store_create(rc_tpath(t, "sum.db", path), &m, &s, &t->diag), RC_OK);
  rc_t_put(s, 0, 3, &t->diag);
  rc_store_close(s);
  s = NULL;
  rc_t_run run = {path, &m};
  /* this process writes the summary: another's resume is refused */
  assert_int_equal(rc_store_open_write(path, &w, &t->diag), RC_OK);
  rc_tried other = rc_child_try(rc_t_try_resume, &run);
  rc_store_close(w);
  rc_assert_refused(other.st, other.diag.msg, RC_WRITTEN_BY, getpid());
  /* a sweep writes it: the summary pass is refused with its pid */
  rc_child c;
  rc_child_hold(&c, rc_t_hold_child, &run);
  rc_status st = rc_store_open_write(path, &w, &t->diag);
  rc_store_close(w);
  assert_int_equal(rc_child_end(&c), 0);
  rc_assert_refused(st, t->diag.msg, RC_WRITTEN_BY, c.pid);
  /* the sweep gone, the summary pass writes */
  assert_int_equal(rc_store_open_write(path, &w, &t->diag), RC_OK);
  rc_store_close(w);
  assert_int_equal(rc_store_resume(path, &m, &s, &done, &t->diag), RC_OK);
  assert_int_equal(done, 3);
  rc_store_close(s);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_not_railcal, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_killed_writer, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_read_only_directory, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_read_only_file, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_read_live_writer, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_read_killed_through_symlink, rc_tdb_setup,
                                      rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_resume_while_read, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_write_takes_lock, rc_tdb_setup, rc_tdb_teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

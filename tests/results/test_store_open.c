/* test_store_open.c - the one opener of railcal database files
 * (results/rc_store_open.c): files that are no railcal results database, and the
 * writer's lock held by a live process and dropped by a killed one. */
#include "results/rc_store_fixture.h"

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

/* the child: resume and append batches of RC_T_KILL_BATCH forever, telling the
 * parent once the first one is committed */
#define RC_T_KILL_BATCH 50

static void rc_t_writer_child(const char *path, const rc_run_meta *m, int ready_fd) {
  rc_diag diag = {{0}};
  rc_store *s = NULL;
  uint64_t done = 0;
  rc_sample_row *rows = calloc(RC_T_KILL_BATCH, sizeof *rows);
  struct timespec pause = {0, 1000000}, t0, now;
  if (!rows || rc_store_resume(path, m, &s, &done, &diag) != RC_OK) _exit(2);
  clock_gettime(CLOCK_MONOTONIC, &t0);
  for (uint64_t next = done;; next += RC_T_KILL_BATCH) {
    for (int i = 0; i < RC_T_KILL_BATCH; i++) rc_t_row(next + (uint64_t)i, &rows[i]);
    if (rc_store_append(s, rows, RC_T_KILL_BATCH, &diag) != RC_OK) _exit(2);
    if (next == done && write(ready_fd, "x", 1) != 1) _exit(2);
    nanosleep(&pause, NULL);
    /* never outlive a parent that forgot us */
    clock_gettime(CLOCK_MONOTONIC, &now);
    if (now.tv_sec - t0.tv_sec > 30) _exit(3);
  }
}

/* a writer killed with SIGKILL between (or inside) transactions leaves a prefix */
static void test_killed_writer(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH];
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  uint64_t done = 0;
  int fds[2];
  char c;
  m.n_samples = m.end = 1000000000;

  assert_int_equal(rc_store_create(rc_tpath(t, "kill.db", path), &m, &s, &t->diag), RC_OK);
  rc_store_close(s);
  assert_int_equal(pipe(fds), 0);
  fflush(NULL);
  pid_t pid = fork();
  assert_true(pid >= 0);
  if (pid == 0) {
    close(fds[0]);
    rc_t_writer_child(path, &m, fds[1]);
    _exit(4);
  }
  close(fds[1]);
  /* the first batch is in; let it run ~200 ms more, then kill it */
  ssize_t got = read(fds[0], &c, 1);
  close(fds[0]);
  struct timespec wait = {0, 200000000};
  nanosleep(&wait, NULL);
  assert_int_equal(kill(pid, SIGKILL), 0);
  int status = 0;
  assert_int_equal(waitpid(pid, &status, 0), pid);
  assert_int_equal(got, 1);
  assert_true(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);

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

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_not_railcal, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_killed_writer, rc_tdb_setup, rc_tdb_teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

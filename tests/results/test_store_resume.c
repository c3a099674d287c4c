/* test_store_resume.c - resuming a run (results/rc_store_resume.c): create, append,
 * resume; every refusal says what differs; a database that is not a prefix, a
 * second writer, a damaged file. */
#include "results/rc_store_fixture.h"

/* create, two batches, close; resume finds them and continues */
static void test_create_append_resume(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH];
  rc_tpath(t, "run.db", path);
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  uint64_t done = 99;

  assert_int_equal(rc_store_create(path, &m, &s, &t->diag), RC_OK);
  rc_t_put(s, 0, 3, &t->diag);
  rc_t_put(s, 3, 7, &t->diag);
  rc_t_check_rows(s, 2, 0, 7);
  assert_int_equal(rc_store_set_status(s, "interrupted", &t->diag), RC_OK);
  rc_store_close(s);

  /* the run row: provenance, exact seed, times, status; WAL mode */
  rc_t_sql_is(path, "PRAGMA journal_mode", "wal");
  rc_t_sql_is(path, "SELECT seed FROM run", "18446744073709551557");
  rc_t_sql_is(path, "SELECT status FROM run", "interrupted");
  rc_t_sql_is(path, "SELECT params_dump FROM run", rc_t_dump);
  rc_t_sql_is(path, "SELECT plan || ' ' || n_samples || ' ' || shard_k || '/' || shard_n || "
                    "' [' || \"first\" || ', ' || \"end\" || ')' FROM run",
              "lhs 10 1/1 [0, 10)");
  rc_t_sql_is(path, "SELECT version || '|' || build_flags || '|' || param_file FROM run",
              "0.1.0|Release -O2 -ffp-contract=off|params/thesis.yaml");
  rc_t_is_iso(path, "SELECT start_time FROM run");
  rc_t_is_iso(path, "SELECT end_time FROM run");
  rc_t_sql_is(path, "SELECT group_concat(j || ':' || key || ':' || dist || ':' || unit, ' ') "
                    "FROM inputs",
              "0:scenario.z:uniform(-5, 5):mm 1:clutch_drag.mu_cd:±20%:-");

  /* the samples columns: idx, the keys, outcome, the metrics */
  char want[2048] = "idx INTEGER 1,scenario.z REAL 0,clutch_drag.mu_cd REAL 0,outcome TEXT 0";
  for (int k = 0; k < RC_T_N_METRICS; k++) {
    rc_t_cat(want, sizeof want, ",");
    rc_t_cat(want, sizeof want, rc_t_metrics[k]);
    rc_t_cat(want, sizeof want, " REAL 0");
  }
  rc_t_sql_is(path, "SELECT group_concat(name || ' ' || type || ' ' || pk, ',') FROM "
                    "(SELECT * FROM pragma_table_info('samples') ORDER BY cid)",
              want);

  /* resume: the prefix, status running again, and the rest of the run */
  assert_int_equal(rc_store_resume(path, &m, &s, &done, &t->diag), RC_OK);
  assert_int_equal(done, 7);
  rc_t_sql_is(path, "SELECT status FROM run", "running");
  rc_t_sql_is(path, "SELECT end_time FROM run", NULL);
  rc_t_check_rows(s, 2, 0, 7);
  rc_t_put(s, 7, 10, &t->diag);
  rc_t_check_rows(s, 2, 0, 10);

  /* an export while the run is open sees the committed rows */
  rc_status st;
  char *csv = rc_t_export(path, "samples", true, &st, &t->diag);
  assert_int_equal(st, RC_OK);
  int lines = 0;
  for (const char *c = csv; *c; c++) lines += *c == '\n';
  assert_int_equal(lines, 11);
  free(csv);
  assert_int_equal(rc_store_set_status(s, "done", &t->diag), RC_OK);
  rc_store_close(s);
  rc_t_sql_is(path, "SELECT status FROM run", "done");
  rc_t_is_iso(path, "SELECT end_time FROM run");
}

/* resume refuses a run that differs, naming what differs, and leaves the file alone */
static void rc_mod_seed(rc_run_meta *m) {
  m->seed = 43;
}

static void rc_mod_dump(rc_run_meta *m) {
  m->params_dump =
      "sampling:\n  plan: lhs\nsynchronizer:\n  k_spring: 81\n  mu_solid: 0.089999999999999997\n";
}

static void rc_mod_dump_longer(rc_run_meta *m) {
  m->params_dump =
      "sampling:\n  plan: lhs\nsynchronizer:\n  k_spring: 80\n  mu_solid: 0.089999999999999997\n"
      "  mu_dyn: 0.07\n";
}

static void rc_mod_plan(rc_run_meta *m) {
  m->plan = "sobol";
}

static void rc_mod_n(rc_run_meta *m) {
  m->n_samples = 20;
}

static void rc_mod_shard(rc_run_meta *m) {
  m->shard_n = 2;
}

static void rc_mod_range(rc_run_meta *m) {
  m->end = 9;
}

static void rc_mod_n_inputs(rc_run_meta *m) {
  m->n_inputs = 1;
}

static void rc_mod_key(rc_run_meta *m) {
  m->input_key[1] = "clutch_drag.T_cd0";
}

static void rc_mod_order(rc_run_meta *m) {
  m->input_key[0] = "clutch_drag.mu_cd";
  m->input_key[1] = "scenario.z";
}

static void rc_mod_dist(rc_run_meta *m) {
  m->input_dist[1] = "±10%";
}

static void test_resume_refusals(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH];
  rc_tpath(t, "ref.db", path);
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  uint64_t done = 0;
  assert_int_equal(rc_store_create(path, &m, &s, &t->diag), RC_OK);
  rc_t_put(s, 0, 3, &t->diag);
  assert_int_equal(rc_store_set_status(s, "interrupted", &t->diag), RC_OK);
  rc_store_close(s);

  static const struct {
    void (*mod)(rc_run_meta *);
    const char *needle[2];
  } cases[] = {
      {rc_mod_seed, {"the seed differs", "(the database has 18446744073709551557, this run 43)"}},
      {rc_mod_dump,
       {"the effective parameters differ",
        "line 4: the database has \"  k_spring: 80\", this run \"  k_spring: 81\""}},
      {rc_mod_dump_longer,
       {"the effective parameters differ",
        "line 6: the database has \"(end of the dump)\", this run \"  mu_dyn: 0.07\""}},
      {rc_mod_plan, {"the plan differs", "(the database has lhs, this run sobol)"}},
      {rc_mod_n, {"the sample count N differs", "(the database has 10, this run 20)"}},
      {rc_mod_shard, {"the shard differs", "(the database has 1/1, this run 1/2)"}},
      {rc_mod_range, {"sample range differs", "(the database has [0, 10), this run [0, 9))"}},
      {rc_mod_n_inputs,
       {"the sampled inputs differ",
        "the database has 2: scenario.z, clutch_drag.mu_cd; this run 1: scenario.z"}},
      {rc_mod_key,
       {"the sampled inputs differ",
        "input 2 is clutch_drag.mu_cd in the database, clutch_drag.T_cd0 in this run"}},
      {rc_mod_order, {"the sampled inputs differ", "input 1 is scenario.z in the database"}},
      {rc_mod_dist,
       {"the distribution of input clutch_drag.mu_cd differs",
        "(the database has \"±20%\", this run \"±10%\")"}},
  };
  for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
    rc_run_meta other = rc_t_meta();
    cases[c].mod(&other);
    t->diag.msg[0] = '\0';
    s = (rc_store *)&t->diag; /* must be reset to NULL */
    assert_int_equal(rc_store_resume(path, &other, &s, &done, &t->diag), RC_ERR_VALUE);
    assert_null(s);
    assert_has(t->diag.msg, "cannot resume ");
    assert_has(t->diag.msg, path);
    assert_has(t->diag.msg, cases[c].needle[0]);
    assert_has(t->diag.msg, cases[c].needle[1]);
  }

  /* nothing was changed by the refusals */
  rc_t_sql_is(path, "SELECT status FROM run", "interrupted");
  assert_int_equal(rc_store_resume(path, &m, &s, &done, &t->diag), RC_OK);
  assert_int_equal(done, 3);
  rc_t_check_rows(s, 2, 0, 3);
  rc_store_close(s);
}

/* committed samples that are not [first, first + count) are refused */
static void test_resume_not_prefix(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH];
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  uint64_t done = 0;

  /* a hole */
  assert_int_equal(rc_store_create(rc_tpath(t, "hole.db", path), &m, &s, &t->diag), RC_OK);
  rc_t_put(s, 0, 5, &t->diag);
  rc_store_close(s);
  rc_t_exec(path, "DELETE FROM samples WHERE idx = 2");
  assert_int_equal(rc_store_resume(path, &m, &s, &done, &t->diag), RC_ERR_VALUE);
  assert_null(s);
  assert_has(t->diag.msg, "database is not a prefix");
  assert_has(t->diag.msg, "[0, 10): it holds 4 samples between 0 and 4");

  /* a shard [4, 7) missing its first sample */
  m.shard_k = 2;
  m.shard_n = 3;
  m.first = 4;
  m.end = 7;
  assert_int_equal(rc_store_create(rc_tpath(t, "shard.db", path), &m, &s, &t->diag), RC_OK);
  rc_t_put(s, 4, 6, &t->diag);
  rc_store_close(s);
  rc_t_exec(path, "DELETE FROM samples WHERE idx = 4");
  assert_int_equal(rc_store_resume(path, &m, &s, &done, &t->diag), RC_ERR_VALUE);
  assert_has(t->diag.msg, "database is not a prefix");
}

/* a second writer is refused at once, naming the pid that holds the database;
 * the lock goes with the process */
static void test_concurrent_resume(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH];
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  uint64_t done = 0;
  int up[2], down[2];
  char c = 0;
  assert_int_equal(rc_store_create(rc_tpath(t, "busy.db", path), &m, &s, &t->diag), RC_OK);
  rc_t_put(s, 0, 3, &t->diag);
  rc_store_close(s);
  assert_int_equal(pipe(up), 0);
  assert_int_equal(pipe(down), 0);
  fflush(NULL);
  pid_t pid = fork();
  assert_true(pid >= 0);
  if (pid == 0) {
    rc_diag d = {{0}};
    rc_store *w = NULL;
    uint64_t n = 0;
    if (rc_store_resume(path, &m, &w, &n, &d) != RC_OK) _exit(2);
    if (write(up[1], "x", 1) != 1) _exit(2);
    if (read(down[0], &c, 1) < 0) _exit(2);
    rc_store_close(w);
    _exit(0);
  }
  assert_int_equal(read(up[0], &c, 1), 1);
  assert_int_equal(rc_store_resume(path, &m, &s, &done, &t->diag), RC_ERR_IO);
  assert_null(s);
  char want[64];
  snprintf(want, sizeof want, "pid %ld", (long)pid);
  assert_has(t->diag.msg, want);
  assert_has(t->diag.msg, "being written by another railcal process");
  /* a reader still reads */
  assert_int_equal(rc_store_open_read(path, false, &s, &t->diag), RC_OK);
  rc_store_close(s);
  assert_int_equal(write(down[1], "x", 1), 1);
  int status = 0;
  assert_int_equal(waitpid(pid, &status, 0), pid);
  assert_true(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  assert_int_equal(rc_store_resume(path, &m, &s, &done, &t->diag), RC_OK);
  assert_int_equal(done, 3);
  rc_store_close(s);
  close(up[0]);
  close(up[1]);
  close(down[0]);
  close(down[1]);
}

/* damage is refused when the database is opened to resume */
static void test_damaged(void **state) {
  rc_tdb *t = *state;
  char a[RC_PATH], b[RC_PATH];
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  uint64_t done = 0;
  assert_int_equal(rc_store_create(rc_tpath(t, "oc.db", a), &m, &s, &t->diag), RC_OK);
  rc_t_put(s, 0, 4, &t->diag);
  rc_store_close(s);
  rc_t_exec(a, "UPDATE samples SET outcome = 'SPLINTERED' WHERE idx = 2");
  assert_int_equal(rc_store_resume(a, &m, &s, &done, &t->diag), RC_ERR_IO);
  assert_has(t->diag.msg, "damaged");
  assert_has(t->diag.msg, "sample 2");
  assert_has(t->diag.msg, "\"SPLINTERED\"");

  assert_int_equal(rc_store_create(rc_tpath(t, "sum.db", b), &m, &s, &t->diag), RC_OK);
  rc_t_put(s, 0, 4, &t->diag);
  rc_store_close(s);
  rc_t_exec(b, "DROP TABLE summary");
  assert_int_equal(rc_store_resume(b, &m, &s, &done, &t->diag), RC_ERR_IO);
  assert_has(t->diag.msg, "damaged");
  assert_has(t->diag.msg, "summary table is missing");
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_create_append_resume, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_resume_refusals, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_resume_not_prefix, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_concurrent_resume, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_damaged, rc_tdb_setup, rc_tdb_teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

/* test_store_append.c - writing a run (results/rc_store_append.c): the status
 * values, rows out of order refused, a full disk, and --keep failures with its
 * tally tables. */
#include "results/rc_store_fixture.h"

/* a run status outside the four is refused */
static void test_status_values(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH];
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  assert_int_equal(rc_store_create(rc_tpath(t, "st.db", path), &m, &s, &t->diag), RC_OK);
  rc_t_is_iso(path, "SELECT start_time FROM run");
  rc_t_sql_is(path, "SELECT status FROM run", "running");
  assert_int_equal(rc_store_set_status(s, "finished", &t->diag), RC_ERR_VALUE);
  assert_has(t->diag.msg, "finished");
  assert_int_equal(rc_store_set_status(s, "failed", &t->diag), RC_OK);
  rc_store_close(s);
  rc_t_sql_is(path, "SELECT status FROM run", "failed");
}

/* rows that do not continue the prefix are refused and nothing is written */
static void test_append_out_of_order(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH];
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  rc_sample_row rows[2];
  uint64_t n = 0;

  assert_int_equal(rc_store_create(rc_tpath(t, "order.db", path), &m, &s, &t->diag), RC_OK);
  rc_t_put(s, 0, 3, &t->diag);

  /* a gap, a repeat, a batch with a hole, past the end */
  rc_t_row(4, &rows[0]);
  assert_int_equal(rc_store_append(s, rows, 1, &t->diag), RC_ERR_INTERNAL);
  assert_has(t->diag.msg, "is sample 4, expected 3");
  rc_t_row(2, &rows[0]);
  assert_int_equal(rc_store_append(s, rows, 1, &t->diag), RC_ERR_INTERNAL);
  rc_t_row(3, &rows[0]);
  rc_t_row(5, &rows[1]);
  assert_int_equal(rc_store_append(s, rows, 2, &t->diag), RC_ERR_INTERNAL);
  assert_has(t->diag.msg, "row 1 of a batch");
  assert_int_equal(rc_t_append(s, 3, 11, &t->diag), RC_ERR_INTERNAL);
  assert_has(t->diag.msg, "past the end 10");
  rc_t_row(3, &rows[0]);
  rows[0].res.outcome = RC_OUTCOME_COUNT_;
  assert_int_equal(rc_store_append(s, rows, 1, &t->diag), RC_ERR_INTERNAL);
  assert_has(t->diag.msg, "invalid outcome");
  assert_int_equal(rc_store_append(s, rows, 0, &t->diag), RC_OK);
  assert_int_equal(rc_store_count(s, &n, &t->diag), RC_OK);
  assert_int_equal(n, 3);

  /* the right rows still go in */
  rc_t_put(s, 3, 10, &t->diag);
  rc_t_check_rows(s, 2, 0, 10);
  rc_store_close(s);
}

/* a full disk: the batch is rolled back, the file intact and resumable */
static void test_disk_full(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH], want[RC_PATH + 64];
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  uint64_t n = 0, done = 0;
  m.n_samples = m.end = 5000;

  assert_int_equal(rc_store_create(rc_tpath(t, "full.db", path), &m, &s, &t->diag), RC_OK);
  rc_t_put(s, 0, 4, &t->diag);
  /* no page more than the file has now */
  assert_int_equal(rc_store_set_max_pages(s, 1), RC_OK);
  assert_int_equal(rc_t_append(s, 4, 2004, &t->diag), RC_ERR_WRITE);
  snprintf(want, sizeof want, "disk full while writing results to %s: ", path);
  assert_has(t->diag.msg, want);
  assert_int_equal(rc_store_count(s, &n, &t->diag), RC_OK);
  assert_int_equal(n, 4);
  /* still full: a second try fails the same way and changes nothing */
  assert_int_equal(rc_t_append(s, 4, 2004, &t->diag), RC_ERR_WRITE);
  assert_has(t->diag.msg, "disk full");
  rc_t_check_rows(s, 2, 0, 4);
  assert_int_equal(rc_store_set_status(s, "failed", &t->diag), RC_OK);
  rc_store_close(s);

  /* the file: intact, the committed rows only, resumable */
  rc_t_sql_is(path, "PRAGMA integrity_check", "ok");
  rc_t_sql_is(path, "SELECT count(*) || ' ' || max(idx) FROM samples", "4 3");
  assert_int_equal(rc_store_resume(path, &m, &s, &done, &t->diag), RC_OK);
  assert_int_equal(done, 4);
  rc_t_check_rows(s, 2, 0, 4);
  rc_t_put(s, 4, 2004, &t->diag);
  rc_t_check_rows(s, 2, 0, 2004);
  rc_store_close(s);
  rc_t_sql_is(path, "PRAGMA integrity_check", "ok");
}

/* the concatenated rows of a table, for comparing two databases */
static char *rc_t_table(const char *path, const char *table) {
  char sql[256];
  if (strcmp(table, "tally_metric") == 0)
    snprintf(sql, sizeof sql, "SELECT group_concat(metric || ',' || n || ',' || quote(min) || ',' || "
                              "quote(max) || ',' || hex(sum) || ',' || hex(sum2), ';') FROM tally_metric");
  else if (strcmp(table, "tally_hist") == 0)
    snprintf(sql, sizeof sql, "SELECT group_concat(metric || ',' || bin || ',' || n, ';') FROM tally_hist");
  else if (strcmp(table, "tally_bin") == 0)
    snprintf(sql, sizeof sql, "SELECT group_concat(input || ',' || bin || ',' || outcome || ',' || n, "
                              "';') FROM tally_bin");
  else if (strcmp(table, "tally_outcome") == 0)
    snprintf(sql, sizeof sql, "SELECT group_concat(outcome || ',' || n, ';') FROM tally_outcome");
  else if (strcmp(table, "done") == 0)
    snprintf(sql, sizeof sql, "SELECT group_concat(\"first\" || ',' || \"end\", ';') FROM done");
  else
    snprintf(sql, sizeof sql, "SELECT group_concat(idx || ',' || outcome, ';') FROM samples");
  return rc_t_sql(path, sql);
}

static rc_run_meta rc_t_meta_failures(void) {
  rc_run_meta m = rc_t_meta();
  m.keep = RC_KEEP_FAILURES;
  m.bin_lo[0] = -5.0;
  m.bin_hi[0] = 5.0;
  m.bin_lo[1] = 0.0;
  m.bin_hi[1] = 0.5;
  return m;
}

/* only the samples that did not succeed are rows; the tally counts all; resume
 * continues from the done range; batches do not change a bit of the tables */
static void test_keep_failures(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH], one[RC_PATH];
  rc_tpath(t, "fail.db", path);
  rc_tpath(t, "one.db", one);
  rc_run_meta m = rc_t_meta_failures();
  rc_store *s = NULL;
  uint64_t done = 99, count = 0;

  assert_int_equal(rc_store_create(path, &m, &s, &t->diag), RC_OK);
  assert_int_equal(rc_store_keep(s), RC_KEEP_FAILURES);
  rc_t_put(s, 0, 4, &t->diag);
  rc_t_put(s, 4, 7, &t->diag);
  assert_int_equal(rc_store_count(s, &count, &t->diag), RC_OK);
  assert_int_equal(count, 7);
  rc_store_close(s);
  rc_t_sql_is(path, "SELECT keep FROM run", "failures");
  rc_t_sql_is(path, "SELECT group_concat(idx) FROM samples", "2,5");
  rc_t_sql_is(path, "SELECT \"first\" || ',' || \"end\" FROM done", "0,7");
  rc_t_sql_is(path, "SELECT group_concat(outcome || '=' || n) FROM tally_outcome", "BLOCKOUT=2,ENGAGED=5");
  /* t_engage: the engaged samples 0 1 3 4 6, sum 14; t_p1 = i + 1/7 over all 7 */
  rc_t_sql_is(path, "SELECT n || ' ' || min || ' ' || max FROM tally_metric WHERE metric = 't_engage'",
              "5 0.0 6.0");
  rc_t_sql_is(path, "SELECT sum(n) FROM tally_hist WHERE metric = 't_p1'", "7");
  /* input 0 = 0.1 i - 0.35 over [-5, 5]: all in bins 4 and 5 */
  rc_t_sql_is(path, "SELECT group_concat(bin || outcome || n) FROM tally_bin WHERE input = 'scenario.z'",
              "4BLOCKOUT1,4ENGAGED3,5BLOCKOUT1,5ENGAGED2");
  char fp[RC_FINGERPRINT_SIZE], fp_all[RC_FINGERPRINT_SIZE];
  rc_run_fingerprint(&m, fp);
  rc_run_meta all = rc_t_meta();
  rc_run_fingerprint(&all, fp_all);
  assert_string_not_equal(fp, fp_all);
  rc_t_sql_is(path, "SELECT fingerprint FROM run", fp);

  /* the mode is part of the run: --keep all cannot continue it */
  assert_int_equal(rc_store_resume(path, &all, &s, &done, &t->diag), RC_ERR_VALUE);
  assert_has(t->diag.msg, "keep mode differs");
  assert_null(s);

  /* resume: the done range, not the stored rows, says where to go on */
  assert_int_equal(rc_store_resume(path, &m, &s, &done, &t->diag), RC_OK);
  assert_int_equal(done, 7);
  const rc_tally *ty = NULL;
  assert_int_equal(rc_store_tally(s, &ty, &t->diag), RC_OK);
  assert_int_equal(ty->outcome[RC_OUTCOME_ENGAGED], 5);
  rc_t_put(s, 7, 10, &t->diag);
  assert_int_equal(rc_store_tally(s, &ty, &t->diag), RC_OK);
  assert_int_equal(ty->outcome[RC_OUTCOME_BLOCKOUT], 3);
  assert_int_equal(ty->metric[0].n, 7);
  rc_store_close(s);

  /* the same samples in one batch: the same tables, bit for bit */
  assert_int_equal(rc_store_create(one, &m, &s, &t->diag), RC_OK);
  rc_t_put(s, 0, 10, &t->diag);
  rc_store_close(s);
  const char *tables[] = {"samples", "done", "tally_outcome", "tally_metric", "tally_hist", "tally_bin"};
  for (size_t i = 0; i < sizeof tables / sizeof tables[0]; i++) {
    char *a = rc_t_table(path, tables[i]), *b = rc_t_table(one, tables[i]);
    assert_non_null(a);
    assert_non_null(b);
    assert_string_equal(a, b);
    free(a);
    free(b);
  }

  /* a reader: the count of every sample, the rows of the failures */
  assert_int_equal(rc_store_open_read(path, false, &s, &t->diag), RC_OK);
  assert_int_equal(rc_store_keep(s), RC_KEEP_FAILURES);
  assert_int_equal(rc_store_count(s, &count, &t->diag), RC_OK);
  assert_int_equal(count, 10);
  double *v = NULL;
  size_t got = 0;
  assert_int_equal(rc_store_read_column(s, "idx", &v, &got, &t->diag), RC_OK);
  assert_int_equal(got, 3);
  assert_true(v[0] == 2 && v[1] == 5 && v[2] == 8);
  free(v);
  assert_int_equal(rc_store_tally(s, &ty, &t->diag), RC_OK);
  assert_int_equal(ty->outcome[RC_OUTCOME_ENGAGED], 7);
  /* exact sum of t_p1 = sum (i + 1/7) over 10 samples */
  double want = 0.0;
  for (int i = 0; i < 10; i++) want += (double)i + 1.0 / 7.0;
  assert_true(fabs(rc_xsum_value(&ty->metric[1].sum) - want) < 1e-13);
  rc_store_close(s);

  /* --keep all has no tally */
  rc_tpath(t, "all.db", one);
  assert_int_equal(rc_store_create(one, &all, &s, &t->diag), RC_OK);
  assert_int_equal(rc_store_tally(s, &ty, &t->diag), RC_ERR_VALUE);
  assert_int_equal(rc_store_keep(s), RC_KEEP_ALL);
  rc_store_close(s);
  rc_t_sql_is(one, "SELECT keep FROM run", "all");
  assert_int_equal(rc_keep_lookup("failures"), RC_KEEP_FAILURES);
  assert_int_equal(rc_keep_lookup("some"), -1);
  assert_true(rc_keep_stored(RC_OUTCOME_SYNC_FAIL) && rc_keep_stored(RC_OUTCOME_INVALID));
  assert_false(rc_keep_stored(RC_OUTCOME_ENGAGED) || rc_keep_stored(RC_OUTCOME_NEUTRAL));
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_status_values, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_append_out_of_order, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_disk_full, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_keep_failures, rc_tdb_setup, rc_tdb_teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

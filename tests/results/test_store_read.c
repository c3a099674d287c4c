/* test_store_read.c - reading a run's samples (results/rc_store_read.c): NaN stored
 * as NULL and read back as NaN, unknown columns refused; whether the committed
 * samples are a prefix of the run (what --resume can continue). */
#include "results/rc_store_fixture.h"

/* NaN is stored as NULL and read back as NaN; column names are checked */
static void test_nan_null(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH];
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  rc_sample_row row;
  double *v = NULL;
  size_t n = 0;

  assert_int_equal(rc_store_create(rc_tpath(t, "nan.db", path), &m, &s, &t->diag), RC_OK);
  rc_t_row(0, &row);
  row.input[1] = NAN;
  row.res.t_engage = NAN;
  row.res.index_margin_min = -NAN;
  row.res.F_peak = INFINITY;
  assert_int_equal(rc_store_append(s, &row, 1, &t->diag), RC_OK);
  rc_t_sql_is(path, "SELECT typeof(t_engage) FROM samples", "null");
  rc_t_sql_is(path, "SELECT typeof(index_margin_min) FROM samples", "null");
  rc_t_sql_is(path, "SELECT typeof(\"clutch_drag.mu_cd\") FROM samples", "null");
  rc_t_sql_is(path, "SELECT typeof(\"scenario.z\") || typeof(t_p1) FROM samples", "realreal");
  rc_t_sql_is(path, "SELECT outcome FROM samples", "ENGAGED");

  assert_int_equal(rc_store_read_column(s, "t_engage", &v, &n, &t->diag), RC_OK);
  assert_int_equal(n, 1);
  assert_true(isnan(v[0]));
  free(v);
  assert_int_equal(rc_store_read_column(s, "clutch_drag.mu_cd", &v, &n, &t->diag), RC_OK);
  assert_true(isnan(v[0]));
  free(v);
  assert_int_equal(rc_store_read_column(s, "F_peak", &v, &n, &t->diag), RC_OK);
  assert_true(isinf(v[0]) && v[0] > 0);
  free(v);
  assert_int_equal(rc_store_read_column(s, "scenario.z", &v, &n, &t->diag), RC_OK);
  assert_true(v[0] == row.input[0]);
  free(v);

  /* names outside idx, the keys and the metrics never reach SQL */
  const char *bad[] = {"nope", "outcome", "T_ENGAGE", "idx\" FROM samples; DROP TABLE samples; --",
                       "t_engage FROM run --", ""};
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    v = &row.input[0]; /* must be reset to NULL */
    assert_int_equal(rc_store_read_column(s, bad[i], &v, &n, &t->diag), RC_ERR_VALUE);
    assert_null(v);
    assert_int_equal(n, 0);
    assert_has(t->diag.msg, "no numeric column");
  }
  uint64_t count = 0;
  assert_int_equal(rc_store_count(s, &count, &t->diag), RC_OK);
  assert_int_equal(count, 1);
  rc_store_close(s);
}

/* none, [0, 10) and [0, 10) without sample 5: a prefix from 0, not from 1; a hole
 * is no prefix */
static void test_is_prefix(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH];
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  bool prefix = false;
  assert_int_equal(rc_store_create(rc_tpath(t, "prefix.db", path), &m, &s, &t->diag), RC_OK);
  assert_int_equal(rc_store_is_prefix(s, 0, &prefix, &t->diag), RC_OK);
  assert_true(prefix);
  rc_t_put(s, 0, 10, &t->diag);
  assert_int_equal(rc_store_is_prefix(s, 0, &prefix, &t->diag), RC_OK);
  assert_true(prefix);
  assert_int_equal(rc_store_is_prefix(s, 1, &prefix, &t->diag), RC_OK);
  assert_false(prefix);
  rc_store_close(s);
  rc_t_exec(path, "DELETE FROM samples WHERE idx = 5");
  assert_int_equal(rc_store_open_read(path, false, &s, &t->diag), RC_OK);
  assert_int_equal(rc_store_is_prefix(s, 0, &prefix, &t->diag), RC_OK);
  assert_false(prefix);
  rc_store_close(s);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_nan_null, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_is_prefix, rc_tdb_setup, rc_tdb_teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

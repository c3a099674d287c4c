/* test_store_batch.c - a batch written through the pending-rows virtual table
 * (results/rc_store_batch.c): every value stored as a bound row would store it,
 * the caller's each called once a row, in order, and only for batches written. */
#include "results/rc_store_fixture.h"

/* the doubles a result can hold, the awkward ones first */
static const double rc_t_odd[] = {
    NAN,  -0.0, 0.0,     3.0,   -2.0,    1e308, -1e308,  5e-324, 2.2250738585072014e-308,
    0.1,  1.0 / 3.0, 9007199254740993.0, 4503599627370497.5, 1e-300, INFINITY, -INFINITY};
#define RC_T_N_ODD ((int)(sizeof rc_t_odd / sizeof rc_t_odd[0]))

/* row i with the odd values spread over its inputs and metrics */
static void rc_t_odd_row(uint64_t i, rc_sample_row *r) {
  memset(r, 0, sizeof *r);
  r->index = i;
  r->input[0] = rc_t_odd[i % RC_T_N_ODD];
  r->input[1] = rc_t_odd[(i + 5) % RC_T_N_ODD];
  r->res.outcome = (rc_outcome)(i % (uint64_t)RC_OUTCOME_COUNT_);
  int k = 0;
#define RC_T_ODD_(field, unit, text) r->res.field = rc_t_odd[(i + 3 * (uint64_t)(k++)) % RC_T_N_ODD];
  RC_RESULT_METRICS(RC_T_ODD_)
#undef RC_T_ODD_
}

/* what each saw */
typedef struct rc_t_seen {
  const rc_sample_row *rows;
  size_t calls;
  bool in_order; /* call c was for row c, at &rows[c] */
} rc_t_seen;

static void rc_t_each(void *user, const rc_sample_row *row, size_t i) {
  rc_t_seen *seen = user;
  if (i != seen->calls || row != &seen->rows[i]) seen->in_order = false;
  seen->calls++;
}

/* the batch stores each value exactly as binding it in a plain INSERT does:
 * same quote() of every column (NaN as NULL, -0 and integral doubles by
 * SQLite's REAL affinity, the extremes) */
static void test_batch_stores_what_binding_stores(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH];
  rc_run_meta m = rc_t_meta();
  m.n_samples = m.end = 3 * RC_T_N_ODD;
  rc_store *s = NULL;
  const size_t n = (size_t)m.end;
  rc_sample_row *rows = calloc(n, sizeof *rows);
  assert_non_null(rows);
  for (size_t i = 0; i < n; i++) rc_t_odd_row(i, &rows[i]);
  assert_int_equal(rc_store_create(rc_tpath(t, "odd.db", path), &m, &s, &t->diag), RC_OK);
  assert_int_equal(rc_store_append(s, rows, n, &t->diag), RC_OK);
  rc_store_close(s);

  /* the reference: the same rows bound one by one into a copy of the table
   * (CREATE TABLE AS keeps each column's REAL/TEXT affinity) */
  sqlite3 *db = NULL;
  sqlite3_stmt *q = NULL;
  assert_int_equal(sqlite3_open_v2(path, &db, SQLITE_OPEN_READWRITE, NULL), SQLITE_OK);
  assert_int_equal(sqlite3_exec(db, "CREATE TABLE ref AS SELECT * FROM samples WHERE 0", NULL,
                                NULL, NULL),
                   SQLITE_OK);
  char sql[4096] = "INSERT INTO ref VALUES (?";
  const int cols = 2 + m.n_inputs + RC_T_N_METRICS;
  for (int c = 1; c < cols; c++) rc_t_cat(sql, sizeof sql, ", ?");
  rc_t_cat(sql, sizeof sql, ")");
  assert_int_equal(sqlite3_prepare_v2(db, sql, -1, &q, NULL), SQLITE_OK);
  for (size_t i = 0; i < n; i++) {
    int c = 1;
    sqlite3_bind_int64(q, c++, (sqlite3_int64)rows[i].index);
    for (int j = 0; j < m.n_inputs; j++) {
      double v = rows[i].input[j];
      isnan(v) ? sqlite3_bind_null(q, c++) : sqlite3_bind_double(q, c++, v);
    }
    sqlite3_bind_text(q, c++, rc_outcome_name(rows[i].res.outcome), -1, SQLITE_STATIC);
    for (int k = 0; k < RC_T_N_METRICS; k++) {
      double v = rc_t_metric(&rows[i].res, k);
      isnan(v) ? sqlite3_bind_null(q, c++) : sqlite3_bind_double(q, c++, v);
    }
    assert_int_equal(sqlite3_step(q), SQLITE_DONE);
    sqlite3_reset(q);
  }
  sqlite3_finalize(q);
  sqlite3_close(db);

  /* column by column, every row: the stored value and its type */
  assert_int_equal(sqlite3_open_v2(path, &db, SQLITE_OPEN_READONLY, NULL), SQLITE_OK);
  assert_int_equal(sqlite3_prepare_v2(db, "SELECT * FROM samples ORDER BY idx", -1, &q, NULL),
                   SQLITE_OK);
  size_t r = 0;
  for (; sqlite3_step(q) == SQLITE_ROW; r++) {
    const rc_sample_row *row = &rows[r];
    assert_int_equal(sqlite3_column_type(q, 0), SQLITE_INTEGER);
    assert_int_equal(sqlite3_column_int64(q, 0), (sqlite3_int64)row->index);
    for (int j = 0; j < m.n_inputs; j++) {
      double v = row->input[j];
      if (isnan(v)) {
        assert_int_equal(sqlite3_column_type(q, 1 + j), SQLITE_NULL);
      } else {
        assert_int_equal(sqlite3_column_type(q, 1 + j), SQLITE_FLOAT);
        /* -0 reads back as +0 (stored as the integer 0), every other value exactly */
        assert_true(sqlite3_column_double(q, 1 + j) == v);
      }
    }
    assert_string_equal((const char *)sqlite3_column_text(q, 1 + m.n_inputs),
                        rc_outcome_name(row->res.outcome));
    for (int k = 0; k < RC_T_N_METRICS; k++) {
      const int c = 2 + m.n_inputs + k;
      double v = rc_t_metric(&row->res, k);
      if (isnan(v))
        assert_int_equal(sqlite3_column_type(q, c), SQLITE_NULL);
      else
        assert_true(sqlite3_column_type(q, c) == SQLITE_FLOAT && sqlite3_column_double(q, c) == v);
    }
  }
  assert_int_equal(r, n);
  sqlite3_finalize(q);

  /* and the same as the bound rows, byte for byte in SQL's own text */
  char cmp[8192] = "SELECT count(*) FROM samples s JOIN ref r ON r.idx = s.idx WHERE ";
  assert_int_equal(sqlite3_prepare_v2(db, "SELECT name FROM pragma_table_info('samples')", -1, &q,
                                      NULL),
                   SQLITE_OK);
  int named = 0;
  while (sqlite3_step(q) == SQLITE_ROW) {
    char one[256];
    const char *name = (const char *)sqlite3_column_text(q, 0);
    snprintf(one, sizeof one, "%squote(s.\"%s\") IS quote(r.\"%s\")", named++ ? " AND " : "",
             name, name);
    rc_t_cat(cmp, sizeof cmp, one);
  }
  sqlite3_finalize(q);
  assert_int_equal(named, cols);
  sqlite3_close(db);
  char *same = rc_t_sql(path, cmp);
  char want[32];
  snprintf(want, sizeof want, "%zu", n);
  assert_string_equal(same, want);
  free(same);
  free(rows);
}

/* each: once a row, in order, for a written batch (both keep modes); never for
 * a refused one; for the rows of a failing one read before it failed (a full
 * disk), and then nothing is stored */
static void test_each_once_a_row(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH];
  const size_t n = 3000; /* more than the plan's estimate of a batch */
  rc_sample_row *rows = calloc(n, sizeof *rows);
  assert_non_null(rows);
  for (int keep = 0; keep < 2; keep++) {
    rc_run_meta m = rc_t_meta();
    m.n_samples = m.end = 2 * n;
    m.keep = keep ? RC_KEEP_FAILURES : RC_KEEP_ALL;
    m.bin_lo[0] = -1, m.bin_hi[0] = 1, m.bin_lo[1] = 0, m.bin_hi[1] = 1;
    rc_store *s = NULL;
    uint64_t count = 0;
    assert_int_equal(rc_store_create(rc_tpath(t, keep ? "f.db" : "a.db", path), &m, &s, &t->diag),
                     RC_OK);
    for (size_t i = 0; i < n; i++) rc_t_row(i, &rows[i]);
    rc_t_seen seen = {rows, 0, true};
    assert_int_equal(rc_store_append_each(s, rows, n, rc_t_each, &seen, &t->diag), RC_OK);
    assert_int_equal(seen.calls, n);
    assert_true(seen.in_order);
    if (!keep) rc_t_check_rows(s, 2, 0, n);

    /* refused (not the next samples): not called */
    seen = (rc_t_seen){rows, 0, true};
    assert_int_equal(rc_store_append_each(s, rows, 10, rc_t_each, &seen, &t->diag),
                     RC_ERR_INTERNAL);
    assert_int_equal(seen.calls, 0);

    /* a full disk: called, nothing committed */
    for (size_t i = 0; i < n; i++) rc_t_row(n + i, &rows[i]);
    assert_int_equal(rc_store_set_max_pages(s, 1), RC_OK);
    seen = (rc_t_seen){rows, 0, true};
    assert_int_equal(rc_store_append_each(s, rows, n, rc_t_each, &seen, &t->diag), RC_ERR_WRITE);
    assert_has(t->diag.msg, "disk full");
    if (!keep) {
      /* the rows read before the write failed */
      assert_true(seen.calls >= 1 && seen.calls <= n);
      assert_true(seen.in_order);
      assert_int_equal(rc_store_count(s, &count, &t->diag), RC_OK);
      assert_int_equal(count, n);
    }
    rc_store_close(s);
  }
  free(rows);
}

/* two batches through the table, then one row: the prefix grows, the values
 * are the rows' (the statement is reused after a reset) */
static void test_batches_in_turn(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH];
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  assert_int_equal(rc_store_create(rc_tpath(t, "turn.db", path), &m, &s, &t->diag), RC_OK);
  rc_t_put(s, 0, 4, &t->diag);
  rc_t_put(s, 4, 9, &t->diag);
  rc_t_put(s, 9, 10, &t->diag);
  rc_t_check_rows(s, 2, 0, 10);
  rc_store_close(s);
  rc_t_sql_is(path, "SELECT count(*) FROM samples WHERE outcome = 'BLOCKOUT'", "3");
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_batch_stores_what_binding_stores, rc_tdb_setup,
                                      rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_each_once_a_row, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_batches_in_turn, rc_tdb_setup, rc_tdb_teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

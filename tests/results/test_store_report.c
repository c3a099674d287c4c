/* test_store_report.c - what reports read of a database (results/rc_store_report.c):
 * the run row and inputs as written, a read-only query streamed row by row with
 * its bound numbers, writes refused, and the summary table in stored order. */
#include "results/rc_store_fixture.h"

/* a database of samples [0, 4) and a summary of two rows, closed */
static void rc_t_report_db(rc_tdb *t, const char *path) {
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  assert_int_equal(rc_store_create(path, &m, &s, &t->diag), RC_OK);
  rc_t_put(s, 0, 4, &t->diag);
  const rc_summary_row rows[] = {
      {.section = "samples", .name = "all", .stat = "count", .value = 4.0, .text = NULL},
      {.section = "worst", .name = "t_engage", .stat = "command", .value = NAN,
       .text = "railcal sim x.yaml"},
  };
  assert_int_equal(rc_store_put_summary(s, rows, 2, &t->diag), RC_OK);
  rc_store_close(s);
}

/* the run row and inputs as rc_t_meta wrote them */
static void test_read_run(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH];
  rc_t_report_db(t, rc_tpath(t, "r.db", path));
  rc_store *s = NULL;
  rc_run_info r;
  assert_int_equal(rc_store_open_read(path, false, &s, &t->diag), RC_OK);
  assert_int_equal(rc_store_read_run(s, &r, &t->diag), RC_OK);
  assert_string_equal(r.version, "0.1.0");
  assert_string_equal(r.param_file, "params/thesis.yaml");
  assert_string_equal(r.params_dump, rc_t_dump);
  assert_string_equal(r.seed, "18446744073709551557"); /* 2^64 - 1 - 58, all 64 bits */
  assert_string_equal(r.plan, "lhs");
  assert_string_equal(r.status, "running");
  assert_null(r.end_time);
  assert_int_equal(r.n_samples, 10);
  assert_int_equal(r.shard_k, 1);
  assert_int_equal(r.shard_n, 1);
  assert_int_equal(r.first, 0);
  assert_int_equal(r.end, 10);
  assert_int_equal(r.n_inputs, 2);
  assert_string_equal(r.input_key[1], "clutch_drag.mu_cd");
  assert_string_equal(r.input_dist[1], "±20%");
  assert_string_equal(r.input_unit[0], "mm");
  rc_run_info_free(&r);
  assert_null(r.version);
  assert_int_equal(r.n_inputs, 0);
  assert_true(rc_store_has_table(s, "summary"));
  assert_false(rc_store_has_table(s, "tune_run"));
  rc_store_close(s);
}

/* what a query's callback sees */
typedef struct rc_t_seen {
  int rows;
  double idx[8];
  bool null;
  double text_num, num_text;
  char text[16];
} rc_t_seen;

static int rc_t_on_idx(void *user, int n, const char *const *names, const rc_store_value *v) {
  rc_t_seen *seen = user;
  assert_int_equal(n, 2);
  assert_string_equal(names[0], "idx");
  if (seen->rows < 8) seen->idx[seen->rows] = v[0].num;
  seen->rows++;
  return 0;
}

static int rc_t_on_kinds(void *user, int n, const char *const *names, const rc_store_value *v) {
  rc_t_seen *seen = user;
  (void)names;
  assert_int_equal(n, 3);
  seen->null = v[0].null;
  snprintf(seen->text, sizeof seen->text, "%s", v[1].text ? v[1].text : "");
  seen->text_num = v[1].num;
  seen->num_text = v[2].num;
  seen->rows++;
  return 1; /* stop after the first row */
}

/* numbers bound to ?1, NULL, texts with and without a number, writes refused */
static void test_query(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH];
  rc_t_report_db(t, rc_tpath(t, "q.db", path));
  rc_store *s = NULL;
  assert_int_equal(rc_store_open_read(path, false, &s, &t->diag), RC_OK);
  rc_t_seen seen = {0};
  const double from = 2.0;
  assert_int_equal(rc_store_query(s, "SELECT idx, outcome FROM samples WHERE idx >= ?1 ORDER BY idx",
                                  &from, 1, rc_t_on_idx, &seen, &t->diag),
                   RC_OK);
  assert_int_equal(seen.rows, 2);
  assert_true(seen.idx[0] == 2.0 && seen.idx[1] == 3.0);
  memset(&seen, 0, sizeof seen);
  assert_int_equal(rc_store_query(s, "SELECT NULL, 'x', '1.5' UNION ALL SELECT 1, 2, 3", NULL, 0,
                                  rc_t_on_kinds, &seen, &t->diag),
                   RC_OK);
  assert_int_equal(seen.rows, 1);
  assert_true(seen.null);
  assert_string_equal(seen.text, "x");
  assert_true(isnan(seen.text_num));
  assert_true(seen.num_text == 1.5);
  assert_int_equal(rc_store_query(s, "DELETE FROM samples", NULL, 0, NULL, NULL, &t->diag),
                   RC_ERR_INTERNAL);
  assert_has(t->diag.msg, "not a read-only query");
  rc_store_close(s);
}

/* the summary rows in stored order, NULL value as NaN, the text kept */
typedef struct rc_t_rows {
  int n;
  char line[4][128];
} rc_t_rows;

static int rc_t_on_summary(void *user, const rc_summary_row *row) {
  rc_t_rows *r = user;
  if (r->n < 4)
    snprintf(r->line[r->n], sizeof r->line[0], "%s,%s,%s,%g,%s", row->section, row->name,
             row->stat, row->value, row->text ? row->text : "(null)");
  r->n++;
  return 0;
}

static void test_read_summary(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH];
  rc_t_report_db(t, rc_tpath(t, "s.db", path));
  rc_store *s = NULL;
  assert_int_equal(rc_store_open_write(path, &s, &t->diag), RC_OK);
  assert_int_equal(rc_store_set_status(s, "done", &t->diag), RC_OK);
  rc_t_rows rows = {0};
  assert_int_equal(rc_store_read_summary(s, rc_t_on_summary, &rows, &t->diag), RC_OK);
  assert_int_equal(rows.n, 2);
  assert_string_equal(rows.line[0], "samples,all,count,4,(null)");
  assert_string_equal(rows.line[1], "worst,t_engage,command,nan,railcal sim x.yaml");
  rc_run_info r;
  assert_int_equal(rc_store_read_run(s, &r, &t->diag), RC_OK);
  assert_string_equal(r.status, "done");
  assert_non_null(r.end_time);
  rc_run_info_free(&r);
  rc_store_close(s);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_read_run, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_query, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_read_summary, rc_tdb_setup, rc_tdb_teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

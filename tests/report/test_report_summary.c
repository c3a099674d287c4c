/* test_report_summary.c - the statistics of a sweep's report come from the one
 * engine, batch/rc_summary: a stale summary table (samples deleted after it was
 * written) gives way to a summary built afresh, whose numbers equal those that
 * `railcal batch` stores for the same samples; sample i depends only on (seed,
 * i) under the mc plan, so a 90-sample sweep holds exactly the rows left of a
 * 120-sample one cut to 90. Also: --keep failures without its summary table,
 * and a run row whose study cannot be rebuilt. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "report/rc_report_data.h"
#include "report_sweep.h"

/* the sweep part of a report of db, loaded */
static rc_rep_sweep *load(const char *db, rc_store **store) {
  rc_diag diag = {{0}};
  rc_status st = rc_store_open_read(db, true, store, &diag);
  if (st != RC_OK) print_error("%s: %s\n", db, diag.msg);
  assert_int_equal(st, RC_OK);
  rc_rep_sweep *w = calloc(1, sizeof *w);
  assert_non_null(w);
  w->db = db;
  rc_report_opts o = {0};
  st = rc_rep_sweep_load(*store, w, &o, &diag);
  if (st != RC_OK) print_error("%s: %s\n", db, diag.msg);
  assert_int_equal(st, RC_OK);
  return w;
}

/* a == b, NaN equal to NaN */
static void same(double a, double b) {
  if (isnan(a) && isnan(b)) return;
  if (a != b) print_error("%.17g != %.17g\n", a, b);
  assert_true(a == b);
}

/* every statistic of a equals b's */
static void same_stats(const rc_rep_sweep *a, const rc_rep_sweep *b) {
  for (int k = 0; k < RC_REP_N_METRICS; k++) {
    const rc_rep_stat *x = &a->metric[k], *y = &b->metric[k];
    assert_int_equal(x->n, y->n);
    double xs[7] = {x->mean, x->sd, x->p50, x->p90, x->p95, x->p99, x->max};
    double ys[7] = {y->mean, y->sd, y->p50, y->p90, y->p95, y->p99, y->max};
    for (int q = 0; q < 7; q++) same(xs[q], ys[q]);
  }
  assert_int_equal(a->n_in, b->n_in);
  for (int j = 0; j < a->n_in; j++) {
    same(a->in[j].rho, b->in[j].rho);
    same(a->in[j].s_lo, b->in[j].s_lo);
    same(a->in[j].s_hi, b->in[j].s_hi);
  }
  assert_int_equal(a->top, b->top);
  assert_int_equal(a->n_worst, b->n_worst);
  for (int i = 0; i < a->n_worst; i++) {
    const rc_rep_worst *x = &a->worst[i], *y = &b->worst[i];
    assert_true(x->idx == y->idx);
    assert_string_equal(x->outcome, y->outcome);
    same(x->t_engage, y->t_engage);
    for (int j = 0; j < a->n_in; j++) same(x->input[j], y->input[j]);
    assert_non_null(x->command);
    assert_non_null(y->command);
    assert_string_equal(x->command, y->command);
  }
}

/* one number by SQL */
static double sql_double(const char *db, const char *sql) {
  sqlite3 *h = NULL;
  sqlite3_stmt *q = NULL;
  assert_int_equal(sqlite3_open_v2(db, &h, SQLITE_OPEN_READONLY, NULL), SQLITE_OK);
  assert_int_equal(sqlite3_prepare_v2(h, sql, -1, &q, NULL), SQLITE_OK);
  assert_int_equal(sqlite3_step(q), SQLITE_ROW);
  double v = sqlite3_column_double(q, 0);
  sqlite3_finalize(q);
  sqlite3_close(h);
  return v;
}

/* the rows' own t_engage: its mean and its median (Hyndman-Fan type 7) by SQL */
static void want_t_engage(const char *db, const rc_rep_stat *m) {
  long n = sql_long(db, "SELECT count(t_engage) FROM samples");
  assert_int_equal(m->n, n);
  assert_close(m->mean, sql_double(db, "SELECT avg(t_engage) FROM samples"), 1e-12);
  char sql[256];
  long lo = (n - 1) / 2;
  double v[2];
  for (int i = 0; i < 2; i++) {
    snprintf(sql, sizeof sql,
             "SELECT t_engage FROM samples WHERE t_engage IS NOT NULL ORDER BY t_engage "
             "LIMIT 1 OFFSET %ld",
             lo + (i && n > 1));
    v[i] = sql_double(db, sql);
  }
  double h = 0.5 * (double)(n - 1) - (double)lo;
  assert_close(m->p50, v[0] + h * (v[1] - v[0]), 1e-12);
}

/* a summary that no longer matches the samples: the report's statistics are
 * those railcal batch stored for a sweep of just those samples */
static void test_stale_summary_rebuilt(void **state) {
  fixture *f = *state;
  char full[RC_P], part[RC_P];
  sweep(f, "full.db", rc_weak_index, 3, 120);
  sweep(f, "part.db", rc_weak_index, 3, 90);
  fpath(f, "full.db", full);
  fpath(f, "part.db", part);
  sql_exec(full, "DELETE FROM samples WHERE idx >= 90");
  rc_store *sa = NULL, *sb = NULL;
  rc_rep_sweep *a = load(full, &sa), *b = load(part, &sb);
  assert_true(a->sum_present && !a->sum_ok && a->sum_fresh);
  assert_true(b->sum_ok && !b->sum_fresh);
  assert_int_equal(a->n, 90);
  assert_true(a->failures > 0 && a->failures < 90);
  same_stats(a, b);
  want_t_engage(full, &a->metric[0]);
  /* Spearman, not Pearson: every input has a rank correlation in [-1, 1] */
  for (int j = 0; j < a->n_in; j++) assert_true(a->in[j].has_rho && fabs(a->in[j].rho) <= 1.0);
  rc_rep_sweep_free(a);
  rc_rep_sweep_free(b);
  rc_store_close(sa);
  rc_store_close(sb);
}

/* --keep failures without its summary table: the summary built afresh from the
 * tally equals the one the sweep stored */
static void test_keep_failures_rebuilt(void **state) {
  fixture *f = *state;
  char db[RC_P];
  rc_t_keep = RC_KEEP_FAILURES;
  sweep(f, "kf.db", rc_weak_index, 3, 120);
  rc_t_keep = RC_KEEP_ALL;
  fpath(f, "kf.db", db);
  rc_store *sa = NULL, *sb = NULL;
  rc_rep_sweep *stored = load(db, &sa);
  rc_store_close(sa);
  sql_exec(db, "DELETE FROM summary");
  rc_rep_sweep *fresh = load(db, &sb);
  assert_true(stored->sum_ok && !stored->sum_fresh);
  assert_true(!fresh->sum_present && fresh->sum_fresh);
  assert_true(fresh->failures > 0);
  same_stats(fresh, stored);
  rc_rep_sweep_free(stored);
  rc_rep_sweep_free(fresh);
  rc_store_close(sb);
}

/* a run row whose parameters no longer load: no statistics, the reason kept,
 * and the page says so instead of failing */
static void test_study_not_rebuilt(void **state) {
  fixture *f = *state;
  char db[RC_P], dir[RC_P];
  sweep(f, "old.db", rc_weak_index, 3, 60);
  fpath(f, "old.db", db);
  sql_exec(db, "DELETE FROM summary; UPDATE run SET params_dump = 'solver: {dt: fast}'");
  rc_store *s = NULL;
  rc_rep_sweep *w = load(db, &s);
  assert_true(!w->sum_ok && !w->sum_fresh);
  assert_has(w->sum_why, "dt");
  assert_int_equal(w->n, 60);
  assert_int_equal(w->n_worst, 0);
  assert_true(isnan(w->metric[0].mean) && w->metric[0].n == 0);
  rc_rep_sweep_free(w);
  rc_store_close(s);
  rc_report_result res;
  rc_diag diag = {{0}};
  rc_status st = rc_report_write(db, fpath(f, "old_report", dir), NULL, &res, &diag);
  if (st != RC_OK) print_error("%s\n", diag.msg);
  assert_int_equal(st, RC_OK);
  assert_true(!res.summary_used && !res.summary_fresh && res.n == 60);
  char *html = read_all(res.html);
  assert_non_null(html);
  assert_has(html, "cannot be rebuilt from its run row");
  free(html);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_stale_summary_rebuilt, setup, teardown),
      cmocka_unit_test_setup_teardown(test_keep_failures_rebuilt, setup, teardown),
      cmocka_unit_test_setup_teardown(test_study_not_rebuilt, setup, teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

/* test_report_data.c - the numbers of a sweep's report page that are figured in
 * report/rc_report_data.c rather than read from the summary: the test that one
 * failure rate holds over all bins (asymptotic chi-square with large expected
 * counts, a seeded Monte-Carlo permutation test with small ones: against exact
 * enumeration, its level over many seeded null cases, its power on a strong
 * dependence), "which spread moves it most" when several inputs tie at the
 * test's floor, and the failure outcomes that occur; the aggregate pass read in
 * chunks of idx against SQL over the whole table, and the progress of the reads. The page
 * as a whole is tested through rc_report_write in test_report.c. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "report/rc_report_data.h"
#include "util/rc_test.h"

#include "report_sweep.h"

/* two bins of 100 samples, 10 and 30 failures: the pooled rate is 0.2, so the
 * expected counts are 20 / 80 in each bin and chi2 = 2 (10^2/20 + 10^2/80) =
 * 12.5 on 1 degree of freedom: p = erfc(sqrt(12.5 / 2)) = erfc(2.5) */
static void test_chi2_two_bins(void **state) {
  (void)state;
  rc_rep_bins b;
  memset(&b, 0, sizeof b);
  b.nb = 2;
  b.n[0] = b.n[1] = 100;
  long cnt[RC_REP_MAX_BINS] = {10, 30};
  assert_close(rc_rep_chi2_counts(&b, cnt), erfc(2.5), 1e-12);
  /* the same rate in every bin: chi2 = 0, p = 1 */
  cnt[1] = 10;
  assert_close(rc_rep_chi2_counts(&b, cnt), 1.0, 1e-12);
}

/* no failure, all failures or one bin with samples: nothing to test, p = 1 */
static void test_chi2_degenerate(void **state) {
  (void)state;
  rc_rep_bins b;
  memset(&b, 0, sizeof b);
  b.nb = 3;
  b.n[0] = 50;
  b.n[2] = 50;
  long none[RC_REP_MAX_BINS] = {0}, all[RC_REP_MAX_BINS] = {50, 0, 50};
  assert_true(rc_rep_chi2_counts(&b, none) == 1.0);
  assert_true(rc_rep_chi2_counts(&b, all) == 1.0);
  b.n[2] = 0;
  long some[RC_REP_MAX_BINS] = {5};
  assert_true(rc_rep_chi2_counts(&b, some) == 1.0);
}

/* Pearson's chi-square of a 2 x nb table (the test's own, for enumeration) */
static double t_chi2(const long *n, const long *x, int nb) {
  long N = 0, k = 0;
  for (int i = 0; i < nb; i++) N += n[i], k += x[i];
  double p = (double)k / (double)N, c = 0.0;
  for (int i = 0; i < nb; i++) {
    double e = (double)n[i] * p;
    c += ((double)x[i] - e) * ((double)x[i] - e) / (e * (1.0 - p));
  }
  return c;
}

static double t_lchoose(long a, long b) { return lgamma(a + 1.0) - lgamma(b + 1.0) - lgamma(a - b + 1.0); }

/* the exact conditional p: the sum over every table with the same margins of its
 * multivariate hypergeometric probability where chi2 >= the observed one */
static double t_exact(const long *n, int nb, long *x, int i, long left, double obs, double lnorm) {
  if (i == nb - 1) {
    if (left > n[i]) return 0.0;
    x[i] = left;
    if (t_chi2(n, x, nb) < obs - 1e-9) return 0.0;
    double l = -lnorm;
    for (int j = 0; j < nb; j++) l += t_lchoose(n[j], x[j]);
    return exp(l);
  }
  double s = 0.0;
  for (long v = 0; v <= left && v <= n[i]; v++) {
    x[i] = v;
    s += t_exact(n, nb, x, i + 1, left - v, obs, lnorm);
  }
  return s;
}

/* one failure in a bin of 2 samples out of 400 with 4 failures: expected 0.02
 * there, so chi2 ~ 50 and the chi-square distribution says p ~ 1e-9 (red);
 * the exact probability of a table at least as far out is ~ 0.02 (the chance
 * that one of 4 failures lands among those 2 samples): not significant. The
 * Monte-Carlo p agrees with exact enumeration within 4 standard errors */
static void test_small_counts_exact(void **state) {
  (void)state;
  rc_rep_bins b;
  memset(&b, 0, sizeof b);
  b.nb = 5;
  long n[5] = {2, 100, 100, 100, 98}, cnt[RC_REP_MAX_BINS] = {1, 1, 1, 1, 0}, x[5];
  memcpy(b.n, n, sizeof n);
  double exact = t_exact(n, 5, x, 0, 4, t_chi2(n, cnt, 5), t_lchoose(400, 4));
  assert_true(exact > 0.015 && exact < 0.03);
  double p = rc_rep_chi2_counts(&b, cnt);
  double se = sqrt(exact * (1.0 - exact) / (double)RC_REP_PERM_DRAWS);
  assert_true(fabs(p - exact) < 4.0 * se + 1.0 / RC_REP_PERM_DRAWS);
  assert_false(p < RC_REP_ALPHA);
  /* reproducible: the same table, the same p */
  assert_true(rc_rep_chi2_counts(&b, cnt) == p);
  /* a 3-bin table with every failure in one bin: enumeration again */
  memset(&b, 0, sizeof b);
  b.nb = 3;
  long n3[3] = {10, 10, 10}, c3[RC_REP_MAX_BINS] = {4, 1, 0};
  memcpy(b.n, n3, sizeof n3);
  exact = t_exact(n3, 3, x, 0, 5, t_chi2(n3, c3, 3), t_lchoose(30, 5));
  p = rc_rep_chi2_counts(&b, c3);
  se = sqrt(exact * (1.0 - exact) / (double)RC_REP_PERM_DRAWS);
  assert_true(fabs(p - exact) < 4.0 * se + 1.0 / RC_REP_PERM_DRAWS);
}

static uint64_t t_splitmix(uint64_t *s) {
  uint64_t z = (*s += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

/* no dependence: 200 seeded sweeps of 342 samples in 10 bins shaped as a
 * normal input's (4 samples at the edges), each failing with probability 0.05
 * (~17 failures, expected counts 0.2 .. 3.5). A valid test rejects at most at
 * its nominal rate: p < 0.05 in ~10 of 200 (binomial sd 3.1), p < 0.01 in ~2;
 * p-values spread over (0, 1]: about half below 0.5 */
static void test_uniform_level(void **state) {
  (void)state;
  static const long n[10] = {4, 12, 30, 55, 70, 70, 55, 30, 12, 4};
  uint64_t seed = 20261224;
  int below05 = 0, below01 = 0, below50 = 0, cases = 200;
  for (int c = 0; c < cases; c++) {
    rc_rep_bins b;
    memset(&b, 0, sizeof b);
    b.nb = 10;
    long cnt[RC_REP_MAX_BINS] = {0};
    for (int i = 0; i < 10; i++) {
      b.n[i] = n[i];
      for (long s = 0; s < n[i]; s++) cnt[i] += (t_splitmix(&seed) >> 11) * 0x1.0p-53 < 0.05;
    }
    double p = rc_rep_chi2_counts(&b, cnt);
    assert_true(p > 0.0 && p <= 1.0);
    below05 += p < 0.05;
    below01 += p < 0.01;
    below50 += p < 0.5;
  }
  assert_in_range(below05, 2, 18);
  assert_in_range(below01, 0, 6);
  assert_in_range(below50, 70, 130);
}

/* a strong dependence with small counts: 16 failures, all in the first 2 of 10
 * bins of 40 samples (rate 0.2 there, 0 elsewhere): the test fires */
static void test_strong_dependence(void **state) {
  (void)state;
  rc_rep_bins b;
  memset(&b, 0, sizeof b);
  b.nb = 10;
  for (int i = 0; i < 10; i++) b.n[i] = 40;
  long cnt[RC_REP_MAX_BINS] = {8, 8};
  double p = rc_rep_chi2_counts(&b, cnt);
  assert_true(p < RC_REP_ALPHA);
  /* no draw of the 9999 is as far out: p is the smallest a Monte-Carlo p can be */
  assert_close(p, 1.0 / (1.0 + RC_REP_PERM_DRAWS), 1e-15);
}

/* "which spread moves it most" with three inputs at the permutation test's floor
 * (8 failures in one of 10 bins of 40: no draw is as far out) and one without
 * effect: the card's input is the one of the largest Mann-Whitney |z| (the
 * terminal's "points at"), the other two are named as tied, strongest first,
 * and the key order of the file changes none of it */
static void t_floor_input(rc_rep_input *in, const char *key, double mw_z, int hot) {
  memset(in, 0, sizeof *in);
  in->key = key;
  in->mw_z = mw_z;
  in->bins.nb = 10;
  for (int i = 0; i < 10; i++) in->bins.n[i] = 40;
  if (hot >= 0) in->bins.bo[hot] = 8;
  else in->bins.bo[3] = in->bins.bo[7] = 1;
}

static void test_which_ties(void **state) {
  (void)state;
  static const char *const key[4] = {"a.flat", "b.weak", "c.strong", "d.middle"};
  static const double z[4] = {0.4, 5.1, 7.8, 6.0};
  static const int hot[4] = {-1, 0, 9, 4};
  static const int order[2][4] = {{0, 1, 2, 3}, {3, 2, 1, 0}};
  for (int o = 0; o < 2; o++) {
    rc_rep_sweep *w = calloc(1, sizeof *w);
    assert_non_null(w);
    w->z = -1;
    w->n_in = 4;
    w->failures = 26;
    w->n = 400;
    for (int j = 0; j < 4; j++) t_floor_input(&w->in[j], key[order[o][j]], z[order[o][j]], hot[order[o][j]]);
    rc_rep_where(w);
    assert_true(w->which >= 0);
    assert_string_equal(w->in[w->which].key, "c.strong");
    assert_true(w->in[w->which].perm);
    assert_close(w->in[w->which].chi2_p, 1.0 / (1.0 + RC_REP_PERM_DRAWS), 1e-15);
    assert_int_equal(w->n_tied, 2);
    assert_string_equal(w->in[w->tied[0]].key, "d.middle");
    assert_string_equal(w->in[w->tied[1]].key, "b.weak");
    free(w);
  }
}

/* the failure outcomes that occur, in enum order; ENGAGED and INVALID are none */
static void test_failing(void **state) {
  (void)state;
  rc_rep_sweep *w = calloc(1, sizeof *w);
  assert_non_null(w);
  int list[RC_OUTCOME_COUNT_];
  assert_int_equal(rc_rep_failing(w, list), 0);
  w->oc[RC_OUTCOME_ENGAGED].count = 90;
  w->oc[RC_OUTCOME_INVALID].count = 3;
  w->oc[RC_OUTCOME_TIMEOUT].count = 2;
  w->oc[RC_OUTCOME_BLOCKOUT].count = 5;
  int m = rc_rep_failing(w, list);
  assert_int_equal(m, 2);
  assert_true(list[0] < list[1]);
  assert_true((list[0] == RC_OUTCOME_BLOCKOUT && list[1] == RC_OUTCOME_TIMEOUT) ||
              (list[0] == RC_OUTCOME_TIMEOUT && list[1] == RC_OUTCOME_BLOCKOUT));
  free(w);
}

/* one real number of a query */
static double sql_real(const char *db, const char *sql) {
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

/* the progress calls of one load and pass */
typedef struct rc_calls {
  int n;
  uint64_t last, total;
  bool monotone;
} rc_calls;

static void rc_on_rows(void *user, uint64_t done, uint64_t total) {
  rc_calls *c = user;
  c->monotone &= done >= c->last && (c->n == 0 || total == c->total);
  c->n++;
  c->last = done;
  c->total = total;
}

/* a sweep whose idx spread over 0 .. 399 000 (every 1000th): the aggregate pass
 * reads it in 7 chunks of 65 536 idx values, most of them sparse, and gives the
 * counts, phase means and "reached" counts of one query over the whole table;
 * the progress runs from the first chunk to 2 x 400 row reads */
static void test_aggregate_chunks(void **state) {
  fixture *f = *state;
  static const char *const sets[] = {"spread.clutch_drag.mu_cd=±60%"};
  char db[RC_P];
  sweep(f, "chunks.db", sets, 1, 400);
  fpath(f, "chunks.db", db);
  sql_exec(db, "UPDATE samples SET idx = idx * 1000");
  rc_store *s = NULL;
  rc_diag d = {{0}};
  assert_int_equal(rc_store_open_read(db, false, &s, &d), RC_OK);
  rc_rep_sweep *w = calloc(1, sizeof *w);
  assert_non_null(w);
  w->db = db;
  rc_calls calls = {.monotone = true};
  rc_report_opts o = {.exe = "railcal", .progress = rc_on_rows, .progress_user = &calls};
  rc_status st = rc_rep_sweep_load(s, w, &o, &d);
  if (st != RC_OK) print_error("%s\n", d.msg);
  assert_int_equal(st, RC_OK);
  /* one call per chunk with rows: 7 chunks of idx, 0 .. 399 000 */
  assert_int_equal(calls.n, 7);
  assert_int_equal(calls.last, 400);
  assert_int_equal(calls.total, 800);
  long sync_fail = sql_long(db, "SELECT count(*) FROM samples WHERE outcome = 'SYNC_FAIL'");
  assert_true(sync_fail > 0); /* a failure outcome that never reaches P3 */
  for (int o_ = 1; o_ < RC_OUTCOME_COUNT_; o_++) {
    char sql[512];
    snprintf(sql, sizeof sql, "SELECT count(*) FROM samples WHERE outcome = '%s'",
             rc_outcome_names[o_]);
    assert_int_equal(w->oc[o_].count, sql_long(db, sql));
    if (w->oc[o_].count == 0) continue;
    for (int k = 0; k < RC_REP_PHASES; k++) {
      snprintf(sql, sizeof sql, "SELECT avg(coalesce(\"%s\", 0)) FROM samples WHERE outcome = '%s'",
               rc_rep_phase_col[k], rc_outcome_names[o_]);
      double mean = sql_real(db, sql);
      assert_close(w->oc[o_].phase[k], mean, 1e-12 * fabs(mean) + 1e-18);
      snprintf(sql, sizeof sql, "SELECT count(*) FROM samples WHERE outcome = '%s' AND \"%s\" > 0",
               rc_outcome_names[o_], rc_rep_phase_col[k]);
      assert_int_equal(w->oc[o_].reached[k], sql_long(db, sql));
    }
  }
  int sf = rc_enum_lookup(rc_outcome_names, "SYNC_FAIL");
  assert_int_equal(w->oc[sf].reached[0], sync_fail); /* every one ran P1 ... */
  assert_int_equal(w->oc[sf].reached[2], 0);         /* ... none P3 */
  /* the streaming pass: every 4096th row and once at its end, 800 of 800 */
  assert_int_equal(rc_rep_stream(s, w, &d), RC_OK);
  assert_int_equal(calls.n, 8);
  assert_int_equal(calls.last, 800);
  assert_true(calls.monotone);
  rc_rep_sweep_free(w);
  rc_store_close(s);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_chi2_two_bins),
      cmocka_unit_test(test_chi2_degenerate),
      cmocka_unit_test(test_small_counts_exact),
      cmocka_unit_test(test_uniform_level),
      cmocka_unit_test(test_strong_dependence),
      cmocka_unit_test(test_which_ties),
      cmocka_unit_test(test_failing),
      cmocka_unit_test_setup_teardown(test_aggregate_chunks, setup, teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

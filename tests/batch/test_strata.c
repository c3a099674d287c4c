/* test_strata.c - stratified Monte-Carlo on z: the stratified plan's points,
 * the estimate and its variance by hand, the Neyman allocation by hand, and the
 * interval's coverage over 200 seeds on strata of known failure rates. */
#include <stdio.h>
#include <string.h>

#include "batch/rc_sampler.h"
#include "batch/rc_stats.h"
#include "batch/rc_strata.h"
#include "core/rc_rng.h"
#include "util/rc_test.h"

/* proportional strata: stratum k holds [floor(k n/K), floor((k+1) n/K)), its
 * u[0] lies in [k/K, (k+1)/K), the other coordinates are the mc plan's */
static void test_plan_proportional(void **state) {
  (void)state;
  rc_sampler st, mc;
  assert_int_equal(rc_sampler_init(&st, RC_PLAN_STRATIFIED, 7, 103, 3, NULL), RC_OK);
  assert_int_equal(st.strata, 10); /* the default */
  assert_int_equal(rc_sampler_stratify(&st, 4, NULL, NULL), RC_OK);
  assert_int_equal(rc_sampler_init(&mc, RC_PLAN_MC, 7, 103, 3, NULL), RC_OK);
  const uint64_t end[4] = {25, 51, 77, 103}; /* floor(103 k/4) */
  for (int k = 0; k < 4; k++) assert_int_equal(st.strata_end[k], end[k]);
  for (uint64_t i = 0; i < 103; i++) {
    int k = rc_sampler_stratum(&st, i);
    assert_int_equal(k, i < 25 ? 0 : i < 51 ? 1 : i < 77 ? 2 : 3);
    double u[3], v[3];
    rc_sampler_point(&st, i, u);
    rc_sampler_point(&mc, i, v);
    assert_true(u[0] >= k / 4.0 && u[0] < (k + 1) / 4.0);
    assert_close(u[0], (k + v[0]) / 4.0, 1e-15);
    assert_true(u[1] == v[1] && u[2] == v[2]);
  }
  assert_int_equal(rc_sampler_stratum(&st, 103), -1);
  assert_int_equal(rc_sampler_stratum(&mc, 3), -1);
}

/* a given allocation, and the ones refused */
static void test_plan_allocation(void **state) {
  (void)state;
  rc_sampler st;
  rc_diag d;
  assert_int_equal(rc_sampler_init(&st, RC_PLAN_STRATIFIED, 1, 20, 1, NULL), RC_OK);
  const uint64_t n_k[3] = {7, 3, 10};
  assert_int_equal(rc_sampler_stratify(&st, 3, n_k, &d), RC_OK);
  assert_int_equal(rc_sampler_stratum(&st, 6), 0);
  assert_int_equal(rc_sampler_stratum(&st, 7), 1);
  assert_int_equal(rc_sampler_stratum(&st, 9), 1);
  assert_int_equal(rc_sampler_stratum(&st, 10), 2);
  const uint64_t short_k[3] = {7, 3, 9}, empty[3] = {10, 0, 10};
  assert_int_equal(rc_sampler_stratify(&st, 3, short_k, &d), RC_ERR_RANGE);
  assert_non_null(strstr(d.msg, "does not add up"));
  assert_int_equal(rc_sampler_stratify(&st, 3, empty, &d), RC_ERR_RANGE);
  assert_int_equal(rc_sampler_stratify(&st, 21, NULL, &d), RC_ERR_RANGE);
  assert_int_equal(rc_sampler_stratify(&st, 0, NULL, &d), RC_ERR_RANGE);
}

/* K = 2, n = (10, 10), failures (1, 5), block-outs (0, 5):
 * p = (0.1 + 0.5)/2 = 0.3, Var = (0.09/10 + 0.25/10)/4 = 0.0085,
 * plain 0.3 * 0.7/20 = 0.0105; block-outs p = 0.25, Var = 0.25/10/4 = 0.00625 */
static void test_estimate_by_hand(void **state) {
  (void)state;
  rc_sampler st;
  assert_int_equal(rc_sampler_init(&st, RC_PLAN_STRATIFIED, 1, 21, 1, NULL), RC_OK);
  const uint64_t n_k[2] = {10, 11};
  assert_int_equal(rc_sampler_stratify(&st, 2, n_k, NULL), RC_OK);
  double idx[21];
  rc_outcome o[21];
  for (int i = 0; i < 21; i++) {
    idx[i] = (double)(20 - i); /* any order */
    o[i] = RC_OUTCOME_ENGAGED;
  }
  /* indexes 0..9 stratum 0: one SYNC_FAIL; 10..20 stratum 1: five BLOCKOUT and
   * one INVALID (not simulated: not counted) */
  o[20 - 3] = RC_OUTCOME_SYNC_FAIL;
  for (int j = 11; j < 16; j++) o[20 - j] = RC_OUTCOME_BLOCKOUT;
  o[20 - 20] = RC_OUTCOME_INVALID;
  rc_strata_est e;
  rc_strata_estimate(&st, idx, o, 21, &e);
  assert_true(e.complete);
  assert_int_equal(e.n[0], 10);
  assert_int_equal(e.n[1], 10);
  assert_int_equal(e.total, 20);
  assert_close(e.failure.p, 0.3, 1e-15);
  assert_close(e.failure.var, 0.0085, 1e-15);
  assert_close(e.failure.var_plain, 0.0105, 1e-15);
  assert_close(e.failure.lo, 0.3 - 1.959963984540054 * sqrt(0.0085), 1e-15);
  assert_close(e.blockout.p, 0.25, 1e-15);
  assert_close(e.blockout.var, 0.00625, 1e-15);
  /* a stratum without samples: no estimate */
  rc_strata_estimate(&st, idx + 11, o + 11, 10, &e); /* indexes 0..9 only */
  assert_false(e.complete);
  assert_true(isnan(e.failure.p));
}

/* pilot n = (9, 9), failures (0, 4): q = (0.05, 0.45), sd = (0.21794, 0.49749);
 * N = 20: 2 each, the other 16 as 4.874 and 11.126: floors 4 and 11, the one
 * left to the larger remainder (stratum 0): (7, 13) */
static void test_neyman_by_hand(void **state) {
  (void)state;
  const long n_p[2] = {9, 9}, f_p[2] = {0, 4};
  uint64_t n_k[2];
  rc_diag d;
  assert_int_equal(rc_strata_neyman(2, n_p, f_p, 20, n_k, &d), RC_OK);
  assert_int_equal(n_k[0], 7);
  assert_int_equal(n_k[1], 13);
  assert_int_equal(rc_strata_neyman(2, n_p, f_p, 3, n_k, &d), RC_ERR_RANGE);
  /* the pilot's strata from u */
  const double u[5] = {0.0, 0.49, 0.5, 0.99, 1.0};
  const rc_outcome o[5] = {RC_OUTCOME_BLOCKOUT, RC_OUTCOME_ENGAGED, RC_OUTCOME_ENGAGED,
                           RC_OUTCOME_TIMEOUT, RC_OUTCOME_INVALID};
  long pn[2], pf[2];
  rc_strata_pilot(2, u, o, 5, pn, pf);
  assert_int_equal(pn[0], 2);
  assert_int_equal(pf[0], 1);
  assert_int_equal(pn[1], 2);
  assert_int_equal(pf[1], 1);
}

/* the 95 % interval covers the true rate in 90-98 % of 200 seeds, and the mean
 * of the estimates lies within 3 standard errors: 5 strata of known rates,
 * failures drawn from Philox, proportional and Neyman allocation */
static void test_coverage(void **state) {
  (void)state;
  const double pk[5] = {0.01, 0.05, 0.2, 0.02, 0.1};
  const double p_true = (0.01 + 0.05 + 0.2 + 0.02 + 0.1) / 5;
  enum { N = 1000, K = 5, SEEDS = 200 };
  static double idx[N];
  static rc_outcome o[N];
  for (int neyman = 0; neyman < 2; neyman++) {
    int cover = 0;
    double sum = 0.0, sum_var = 0.0;
    for (uint64_t seed = 1; seed <= SEEDS; seed++) {
      rc_sampler st;
      assert_int_equal(rc_sampler_init(&st, RC_PLAN_STRATIFIED, seed, N, 1, NULL), RC_OK);
      uint64_t n_k[K];
      if (neyman) {
        /* the allocation of a pilot that saw the true rates */
        long n_p[K], f_p[K];
        for (int k = 0; k < K; k++) n_p[k] = 1000, f_p[k] = (long)(pk[k] * 1000);
        assert_int_equal(rc_strata_neyman(K, n_p, f_p, N, n_k, NULL), RC_OK);
      }
      assert_int_equal(rc_sampler_stratify(&st, K, neyman ? n_k : NULL, NULL), RC_OK);
      for (uint64_t i = 0; i < N; i++) {
        double u[1];
        rc_sampler_point(&st, i, u);
        int k = rc_sampler_stratum(&st, i);
        double v = rc_u01(rc_philox2(seed, i, 77).v[0]);
        idx[i] = (double)i;
        o[i] = v < pk[k] ? RC_OUTCOME_BLOCKOUT : RC_OUTCOME_ENGAGED;
      }
      rc_strata_est e;
      rc_strata_estimate(&st, idx, o, N, &e);
      cover += e.failure.lo <= p_true && p_true <= e.failure.hi;
      sum += e.failure.p;
      sum_var += e.failure.var;
    }
    double mean = sum / SEEDS, se = sqrt(sum_var / SEEDS / SEEDS);
    print_message("stratified (%s): interval covers p in %d of %d seeds, mean %.5f (p %.5f, "
                  "se %.2g)\n", neyman ? "Neyman" : "proportional", cover, SEEDS, mean, p_true,
                  se);
    assert_true(cover >= 180 && cover <= 196);
    assert_true(fabs(mean - p_true) < 3 * se);
  }
}

/* a malformed stored strata line is refused before the store is read, naming it */
static void test_line_refused(void **state) {
  (void)state;
  const char *bad[] = {"", "x", "0", "257", "3 ", "3 neyman 1,2", "3 neyman 1,2,3,4",
                       "3 neyman 1,,2", "3 proportional"};
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    rc_diag d = {{0}};
    rc_strata_est e;
    assert_int_equal(rc_strata_from_line(NULL, bad[i], 1, 100, 2, &e, &d), RC_ERR_VALUE);
    assert_non_null(strstr(d.msg, "strata: "));
    assert_non_null(strstr(d.msg, "K neyman n_1,...,n_K"));
  }
}

/* the text and JSON of an estimate into buf */
static void strata_text(const rc_strata_est *e, char *buf, size_t size, bool json) {
  FILE *f = fmemopen(buf, size, "w");
  assert_non_null(f);
  if (json)
    rc_strata_json(e, f);
  else
    rc_strata_print(e, f);
  fclose(f);
}

/* 0 failures in 400 samples of 8 strata: the plug-in variance is 0, so the
 * interval is the Wilson interval of 0 of 400, [0, z^2/(400 + z^2)] (0.9512 %),
 * not [0, 0]; no share of the variance removed (no "nan" printed, JSON null).
 * Stratum 0 all failures, stratum 1 none (10 each): Var = 0 too, Wilson of
 * 10 of 20. One stratum: "1 stratum". */
static void test_no_variance_wilson(void **state) {
  (void)state;
  rc_sampler st;
  assert_int_equal(rc_sampler_init(&st, RC_PLAN_STRATIFIED, 1, 400, 1, NULL), RC_OK);
  assert_int_equal(rc_sampler_stratify(&st, 8, NULL, NULL), RC_OK);
  static double idx[400];
  static rc_outcome o[400];
  for (int i = 0; i < 400; i++) {
    idx[i] = i;
    o[i] = RC_OUTCOME_ENGAGED;
  }
  rc_strata_est e;
  rc_strata_estimate(&st, idx, o, 400, &e);
  const double z2 = 1.959963984540054 * 1.959963984540054;
  assert_true(e.failure.wilson);
  assert_int_equal(e.failure.k, 0);
  assert_close(e.failure.p, 0.0, 0.0);
  assert_close(e.failure.lo, 0.0, 0.0);
  assert_close(e.failure.hi, z2 / (400 + z2), 1e-15);
  char buf[4096];
  strata_text(&e, buf, sizeof buf, false);
  assert_non_null(strstr(buf, "8 strata of equal"));
  /* 0 prints 0, the bound by itself to 3 significant digits (docs/batch.md) */
  assert_non_null(strstr(buf, "95 % Wilson interval of 0 of 400: 0 % .. 0.951 %"));
  assert_non_null(strstr(buf, "every stratum has no failure"));
  assert_null(strstr(buf, "nan"));
  assert_null(strstr(buf, "removed 100"));
  strata_text(&e, buf, sizeof buf, true);
  assert_non_null(strstr(buf, "\"interval\": \"wilson\""));
  assert_non_null(strstr(buf, "\"variance_removed\": null"));
  assert_null(strstr(buf, "\"interval\": \"normal\""));

  rc_sampler two;
  assert_int_equal(rc_sampler_init(&two, RC_PLAN_STRATIFIED, 1, 20, 1, NULL), RC_OK);
  assert_int_equal(rc_sampler_stratify(&two, 2, NULL, NULL), RC_OK);
  for (int i = 0; i < 10; i++) o[i] = RC_OUTCOME_SYNC_FAIL;
  rc_strata_estimate(&two, idx, o, 20, &e);
  assert_true(e.failure.wilson);
  assert_close(e.failure.p, 0.5, 1e-15);
  double lo, hi;
  rc_wilson(10, 20, 1.959963984540054, &lo, &hi);
  assert_close(e.failure.lo, lo, 0.0);
  assert_close(e.failure.hi, hi, 0.0);
  assert_true(e.failure.lo > 0.25 && e.failure.hi < 0.75);
  strata_text(&e, buf, sizeof buf, false);
  assert_non_null(strstr(buf, "Wilson interval of 10 of 20"));
  assert_non_null(strstr(buf, "every stratum has 0 or all failures"));

  rc_sampler one;
  assert_int_equal(rc_sampler_init(&one, RC_PLAN_STRATIFIED, 1, 20, 1, NULL), RC_OK);
  assert_int_equal(rc_sampler_stratify(&one, 1, NULL, NULL), RC_OK);
  o[0] = RC_OUTCOME_BLOCKOUT; /* 10 of 20 fail: a normal interval */
  rc_strata_estimate(&one, idx, o, 20, &e);
  assert_false(e.failure.wilson);
  assert_close(e.failure.hi, 0.5 + 1.959963984540054 * sqrt(0.25 / 20), 1e-15);
  strata_text(&e, buf, sizeof buf, false);
  assert_non_null(strstr(buf, "(1 stratum of equal"));
  assert_non_null(strstr(buf, "(95 % interval"));
  strata_text(&e, buf, sizeof buf, true);
  assert_non_null(strstr(buf, "\"interval\": \"normal\""));
  assert_non_null(strstr(buf, "\"variance_removed\": 0}"));
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_plan_proportional), cmocka_unit_test(test_plan_allocation),
      cmocka_unit_test(test_estimate_by_hand),  cmocka_unit_test(test_neyman_by_hand),
      cmocka_unit_test(test_coverage),          cmocka_unit_test(test_line_refused),
      cmocka_unit_test(test_no_variance_wilson),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

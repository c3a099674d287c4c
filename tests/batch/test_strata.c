/* test_strata.c - stratified Monte-Carlo on z: the stratified plan's points,
 * the estimate and its variance by hand, the Neyman allocation by hand, and the
 * interval's coverage over 200 and 2000 seeds on strata of known failure rates,
 * with strata of 0 or all failures among them. */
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
 * p = (0.1 + 0.5)/2 = 0.3, plug-in Var = (0.09/10 + 0.25/10)/4 = 0.0085,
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
  /* Agresti-Coull counts shared over the 2 strata, c = z^2/2 = 1.9207294: p~ =
   * (1 + 0.9603647)/11.9207294 = 0.1644501 and (5 + 0.9603647)/11.9207294 = 0.5;
   * Var = (0.1644501 * 0.8355499 + 0.25)/11.9207294/4 = 0.0081246 */
  const double z = 1.959963984540054, z2 = z * z, c = z2 / 2, nt = 10 + c;
  const double p0 = (1 + c / 2) / nt, var = (p0 * (1 - p0) / nt + 0.25 / nt) / 4;
  assert_close(p0, 0.1644501, 1e-7);
  assert_close(e.failure.var, var, 1e-15);
  assert_close(e.failure.var, 0.0081246, 1e-7);
  /* plain: 6 of 20, p~ = 7.9207294/23.8414588 = 0.3322251 */
  const double pp = (6 + z2 / 2) / (20 + z2);
  assert_close(e.failure.var_plain, pp * (1 - pp) / (20 + z2), 1e-15);
  assert_close(e.failure.var_plain, 0.3322251 * 0.6677749 / 23.8414588, 1e-8);
  /* the score interval with n_eff = 20 var_plain/Var = 22.906 (p = 0.3 is the
   * plain 6 of 20, so plain sampling's variance at p is var_plain): centre
   * (0.3 + z^2/2n)/(1 + z^2/n), half z sqrt(0.21/n + z^2/4n^2)/(1 + z^2/n):
   * 0.15270 .. 0.50475, inside the plain Wilson 0.14548 .. 0.51897 */
  const double ne = 20 * e.failure.var_plain / var, d = 1 + z2 / ne;
  assert_close(e.failure.n_eff, 22.906349, 1e-6);
  assert_close(e.failure.lo, (0.3 + z2 / (2 * ne)) / d - z * sqrt(0.21 / ne + z2 / (4 * ne * ne)) / d,
               1e-15);
  assert_close(e.failure.lo, 0.15270, 1e-5);
  assert_close(e.failure.hi, 0.50475, 1e-5);
  assert_close(e.failure.plain_lo, 0.14548, 1e-5);
  assert_close(e.failure.plain_hi, 0.51897, 1e-5);
  assert_close(e.blockout.p, 0.25, 1e-15);
  /* block-outs (0, 5): p~ = 0.9603647/11.9207294 = 0.0805627 and 0.5 */
  const double b0 = (c / 2) / nt;
  assert_close(e.blockout.var, (b0 * (1 - b0) / nt + 0.25 / nt) / 4, 1e-15);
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

/* 0 failures in 400 samples of 8 strata: no stratum is known exactly, each of
 * 0 of 50 adds p~ (1 - p~)/50.48 with the shared pseudo-count c = z^2/8, p~ =
 * (c/2)/(50 + c) = 0.0047561: Var = 8 x 9.3770e-5/64 = 1.1721e-5, not 0 (the
 * plug-in variance), and exactly the plain Monte-Carlo counts' 1.9207/403.84 =
 * 0.004756, var_plain 1.1721e-5: equal strata of 0 failures are plain sampling
 * (the strata removed 0.0 %), n_eff = n = 400 and the upper end the plain
 * Wilson z^2/(n + z^2) = 0.9512 %. Stratum 0 all failures, stratum 1 none (10
 * each): the same counts mirrored, so the interval is symmetric around 1/2.
 * One stratum: "1 stratum", and Var = var_plain (nothing removed). */
static void test_degenerate_strata(void **state) {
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
  assert_int_equal(e.failure.k, 0);
  assert_close(e.failure.p, 0.0, 0.0);
  assert_close(e.failure.lo, 0.0, 0.0);
  assert_close(e.failure.var, 1.1721e-5, 1e-9);
  assert_close(e.failure.var, e.failure.var_plain, 1e-18);
  assert_close(e.failure.n_eff, 400, 1e-9);
  assert_close(e.failure.hi, 3.841458820694124 / (400 + 3.841458820694124), 1e-12);
  assert_close(e.failure.var_plain, 1.1721e-5, 1e-9);
  char buf[4096];
  strata_text(&e, buf, sizeof buf, false);
  assert_non_null(strstr(buf, "8 strata of equal"));
  /* 0 prints 0, the bound by itself to 3 significant digits (docs/batch.md) */
  assert_non_null(strstr(buf, "(95 % score interval 0 % .. 0.951 %; sd 0.342 %"));
  assert_non_null(strstr(buf, "the strata removed 0.0 % of the variance"));
  assert_null(strstr(buf, "wider than the plain"));
  assert_null(strstr(buf, "nan"));
  strata_text(&e, buf, sizeof buf, true);
  assert_non_null(strstr(buf, "\"interval\": \"score_deff\""));
  assert_non_null(strstr(buf, "\"wider_than_plain\": false"));
  assert_null(strstr(buf, "null"));

  rc_sampler two;
  assert_int_equal(rc_sampler_init(&two, RC_PLAN_STRATIFIED, 1, 20, 1, NULL), RC_OK);
  assert_int_equal(rc_sampler_stratify(&two, 2, NULL, NULL), RC_OK);
  for (int i = 0; i < 10; i++) o[i] = RC_OUTCOME_SYNC_FAIL;
  rc_strata_estimate(&two, idx, o, 20, &e);
  assert_close(e.failure.p, 0.5, 1e-15);
  assert_close(e.failure.p - e.failure.lo, e.failure.hi - e.failure.p, 1e-15);
  assert_true(e.failure.lo > 0.25 && e.failure.lo < 0.5);
  assert_true(e.failure.var_plain > e.failure.var); /* the strata did remove some */

  rc_sampler one;
  assert_int_equal(rc_sampler_init(&one, RC_PLAN_STRATIFIED, 1, 20, 1, NULL), RC_OK);
  assert_int_equal(rc_sampler_stratify(&one, 1, NULL, NULL), RC_OK);
  o[0] = RC_OUTCOME_BLOCKOUT; /* 10 of 20 fail */
  rc_strata_estimate(&one, idx, o, 20, &e);
  /* one stratum: n_eff = n = 20, the plain Wilson interval of 10 of 20 */
  const double z = 1.959963984540054, d = 1 + z * z / 20;
  assert_close(e.failure.n_eff, 20, 1e-12);
  assert_close(e.failure.hi, 0.5 + z * sqrt(0.25 / 20 + z * z / 1600) / d, 1e-15);
  assert_close(e.failure.hi, e.failure.plain_hi, 1e-15);
  assert_close(e.failure.var, e.failure.var_plain, 0.0);
  strata_text(&e, buf, sizeof buf, false);
  assert_non_null(strstr(buf, "(1 stratum of equal"));
  assert_non_null(strstr(buf, "the strata removed 0.0 % of the variance"));
  strata_text(&e, buf, sizeof buf, true);
  assert_non_null(strstr(buf, "\"variance_removed\": 0}"));
}

/* review10 A10: 10 failures in 20 000 samples of 10 strata (5 each in the last
 * two): the interval excludes 0 (the normal one of the 9th session read
 * "0 % .. 0.1028 %"); equal strata of few failures remove no variance, so it is
 * the plain Wilson interval of 10 of 20 000 (0.0272 % .. 0.0920 %). When it is
 * wider than that one the line says to read the plain one, unless the
 * allocation was Neyman's (then the plain rate is no estimate) */
static void test_few_failures_many_strata(void **state) {
  (void)state;
  rc_sampler st;
  assert_int_equal(rc_sampler_init(&st, RC_PLAN_STRATIFIED, 1, 20000, 1, NULL), RC_OK);
  assert_int_equal(rc_sampler_stratify(&st, 10, NULL, NULL), RC_OK);
  static double idx[20000];
  static rc_outcome o[20000];
  for (int i = 0; i < 20000; i++) {
    idx[i] = i;
    o[i] = RC_OUTCOME_ENGAGED;
  }
  int seen[10] = {0};
  for (int i = 0; i < 20000; i++) {
    int k = rc_sampler_stratum(&st, (uint64_t)i);
    if (k >= 8 && seen[k] < 5) seen[k]++, o[i] = RC_OUTCOME_SYNC_FAIL;
  }
  rc_strata_est e;
  rc_strata_estimate(&st, idx, o, 20000, &e);
  assert_int_equal(e.failure.k, 10);
  assert_close(e.failure.p, 5e-4, 1e-15);
  assert_close(e.failure.plain_lo, 0.000272, 1e-6);
  assert_close(e.failure.plain_hi, 0.000920, 1e-6);
  /* at least the lower end of what 10 failures support by themselves: the
   * Wilson lower end of 10 of n_eff, n_eff = p (1 - p)/Var */
  assert_true(e.failure.lo > 0.0001);
  assert_true(e.failure.hi > e.failure.p);
  /* equal strata of few failures: plain sampling's interval (within 0.1 %), not a
   * wider one */
  assert_close(e.failure.lo, e.failure.plain_lo, 1e-6);
  assert_close(e.failure.hi, e.failure.plain_hi, 1e-6);
  char buf[4096];
  strata_text(&e, buf, sizeof buf, false);
  assert_non_null(strstr(buf, "(95 % score interval 0.0272 % .. 0.0920 %"));
  assert_null(strstr(buf, "wider than the plain"));
  strata_text(&e, buf, sizeof buf, true);
  assert_non_null(strstr(buf, "\"wider_than_plain\": false"));

  /* a stratum of 2 samples with its 1 failure weighs 1/2: p = 0.25 from 1 of
   * 200, an interval far wider than the plain Wilson of 1 of 200; read as
   * proportional the line says to read the plain one, as Neyman's it does not */
  rc_sampler two;
  const uint64_t n_k[2] = {2, 198};
  assert_int_equal(rc_sampler_init(&two, RC_PLAN_STRATIFIED, 1, 200, 1, NULL), RC_OK);
  assert_int_equal(rc_sampler_stratify(&two, 2, n_k, NULL), RC_OK);
  for (int i = 0; i < 200; i++) o[i] = RC_OUTCOME_ENGAGED;
  for (int i = 0; i < 200; i++)
    if (rc_sampler_stratum(&two, (uint64_t)i) == 0) {
      o[i] = RC_OUTCOME_SYNC_FAIL;
      break;
    }
  rc_strata_estimate(&two, idx, o, 200, &e);
  assert_close(e.failure.p, 0.25, 1e-15);
  assert_true(e.failure.lo > 0);
  assert_true(e.failure.hi - e.failure.lo > e.failure.plain_hi - e.failure.plain_lo);
  strata_text(&e, buf, sizeof buf, false);
  assert_non_null(strstr(buf, "(wider than the plain Wilson interval above: with proportional "
                              "strata read that one)"));
  strata_text(&e, buf, sizeof buf, true);
  assert_non_null(strstr(buf, "\"wider_than_plain\": true"));
  e.neyman = true;
  strata_text(&e, buf, sizeof buf, false);
  assert_null(strstr(buf, "wider than the plain"));
}

/* one known stratified Bernoulli problem: K strata of equal probability with
 * true failure rates pk[], n_k samples each (NULL: proportional), over `seeds`
 * seeded repetitions (Philox); the share of repetitions whose 95 % interval
 * covers p = mean pk, and how many had a stratum of 0 or all failures */
static double coverage_of(int K, const double *pk, const uint64_t *n_k, uint64_t N, int seeds,
                          const char *name) {
  static double idx[20000];
  static rc_outcome o[20000];
  assert_true(N <= 20000);
  double p_true = 0;
  for (int k = 0; k < K; k++) p_true += pk[k] / K;
  int cover = 0, degenerate = 0, at_zero = 0, wider = 0;
  double width = 0;
  for (int seed = 1; seed <= seeds; seed++) {
    rc_sampler st;
    assert_int_equal(rc_sampler_init(&st, RC_PLAN_STRATIFIED, (uint64_t)seed, N, 1, NULL), RC_OK);
    assert_int_equal(rc_sampler_stratify(&st, K, n_k, NULL), RC_OK);
    for (uint64_t i = 0; i < N; i++) {
      int k = rc_sampler_stratum(&st, i);
      idx[i] = (double)i;
      o[i] = rc_u01(rc_philox2((uint64_t)seed, i, 1010).v[0]) < pk[k] ? RC_OUTCOME_BLOCKOUT
                                                                      : RC_OUTCOME_ENGAGED;
    }
    rc_strata_est e;
    rc_strata_estimate(&st, idx, o, N, &e);
    bool deg = false;
    for (int k = 0; k < K; k++) deg = deg || e.fail[k] == 0 || e.fail[k] == e.n[k];
    degenerate += deg;
    cover += e.failure.lo <= p_true && p_true <= e.failure.hi;
    width += (e.failure.hi - e.failure.lo) / seeds;
    /* failures seen: the interval must exclude p = 0 */
    at_zero += e.failure.k > 0 && !(e.failure.lo > 0);
    wider += e.failure.hi - e.failure.lo > e.failure.plain_hi - e.failure.plain_lo;
  }
  print_message("%-34s p %.5f: covered in %4d of %d (%5.1f %%), %4d with a stratum of 0 or "
                "all failures, mean width %.4g, %d wider than plain Wilson\n",
                name, p_true, cover, seeds, 100.0 * cover / seeds, degenerate, width, wider);
  assert_int_equal(at_zero, 0);
  return (double)cover / seeds;
}

/* the interval's coverage over 2000 seeds on stratified problems of known p,
 * most with strata of 0 or all failures (the plug-in variance called those
 * known exactly: it covered 85.5 % with two strata at 3 %, 90.6 % in the rare
 * region, measured on the code before this test). Where part of the strata are sharp
 * (p_k near 0 or 1) the truth varies less than any interval that does not
 * vanish at 0 or n_k can know from 50 samples, so the coverage is above 95 %;
 * where no stratum is sharp it is 95 % within a few % */
static void test_coverage_degenerate(void **state) {
  (void)state;
  enum { SEEDS = 2000 };
  /* z decides it: the review's cold block-out scenario, strata of 50 */
  const double sharp[8] = {0, 0, 0, 0.01, 0.04, 0.97, 0.99, 1};
  assert_true(coverage_of(8, sharp, NULL, 400, SEEDS, "sharp edge, 8 x 50") >= 0.95);
  /* rare: 0.5 % everywhere, most strata without a failure */
  const double rare[8] = {0.005, 0.005, 0.005, 0.005, 0.005, 0.005, 0.005, 0.005};
  assert_true(coverage_of(8, rare, NULL, 400, SEEDS, "rare 0.5 %, 8 x 50") >= 0.93);
  /* a failure region in two strata of few samples each */
  const double region[10] = {0, 0, 0, 0, 0, 0, 0, 0.03, 0.08, 0.02};
  assert_true(coverage_of(10, region, NULL, 300, SEEDS, "rare region, 10 x 30") >= 0.93);
  /* two strata of a few failures each, the rest sharp: a 0 of 50 beside a 1 of
   * 50 is the plug-in variance's worst case (85 % with it) */
  const double two[8] = {0, 0, 0, 0.03, 0.03, 1, 1, 1};
  assert_true(coverage_of(8, two, NULL, 400, SEEDS, "two strata at 3 %, 8 x 50") >= 0.93);
  /* few strata, few failures: 1.6 expected in all (a smaller pseudo-count, the
   * Jeffreys (f + 1/2)/(n + 1), covers 79 % in the first: its upper end at 0
   * of N is 1.39/N) */
  const double few1[1] = {0.004}, few2[2] = {0.002, 0.006};
  assert_true(coverage_of(1, few1, NULL, 400, SEEDS, "one stratum, 1.6 expected") >= 0.93);
  assert_true(coverage_of(2, few2, NULL, 400, SEEDS, "two strata, 1.6 expected") >= 0.93);
  /* Neyman-like allocation: unequal n_k */
  const double ramp[8] = {0, 0.005, 0.02, 0.05, 0.5, 0.95, 0.99, 1};
  const uint64_t n_k[8] = {20, 20, 30, 40, 120, 90, 50, 30};
  assert_true(coverage_of(8, ramp, n_k, 400, SEEDS, "ramp, unequal n_k") >= 0.93);
  /* no stratum sharp: 95 % within a few % (the standard error of 2000 is 0.5 %) */
  const double smooth[8] = {0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7};
  double c = coverage_of(8, smooth, NULL, 400, SEEDS, "smooth, 8 x 50");
  assert_true(c >= 0.93 && c <= 0.975);
  const double smallp[4] = {0.02, 0.05, 0.1, 0.2};
  c = coverage_of(4, smallp, NULL, 800, SEEDS, "small p, 4 x 200");
  assert_true(c >= 0.93 && c <= 0.975);
  /* the review's case (review10 A10): about 10 failures in 20 000 over 10 strata,
   * the failures where z decides them (two strata) or anywhere (all strata) */
  const double tail[10] = {0, 0, 0, 0, 0, 0, 0, 0, 0.001, 0.004};
  assert_true(coverage_of(10, tail, NULL, 20000, 500, "10 in 20000, two strata") >= 0.93);
  const double flat[10] = {5e-4, 5e-4, 5e-4, 5e-4, 5e-4, 5e-4, 5e-4, 5e-4, 5e-4, 5e-4};
  assert_true(coverage_of(10, flat, NULL, 20000, 500, "10 in 20000, every stratum") >= 0.93);
  const double one10[10] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0.005};
  assert_true(coverage_of(10, one10, NULL, 20000, 500, "10 in 20000, one stratum") >= 0.93);
}

/* coverage where a thin stratum holds the failures (review10b 11, a python
 * check of the same formulas: 83.1 %, 90.2 %, 90.0 %, 97.0 %, 93.2 % over 4000
 * seeds): the share of `seeds` whose interval covers p = mean pk, overall, among
 * the seeds the interval does not flag as untrustworthy (thin >= 0: a stratum
 * of under half its proportional samples holds most of p with few failures),
 * and how many were flagged */
typedef struct thin_cov {
  double all, trusted;
  int flagged;
} thin_cov;

static thin_cov coverage_thin(int K, const double *pk, const uint64_t *n_k, uint64_t N, int seeds,
                              const char *name) {
  static double idx[2000];
  static rc_outcome o[2000];
  assert_true(N <= 2000);
  double p_true = 0;
  for (int k = 0; k < K; k++) p_true += pk[k] / K;
  int cover = 0, cover_trusted = 0, flagged = 0;
  for (int seed = 1; seed <= seeds; seed++) {
    rc_sampler st;
    assert_int_equal(rc_sampler_init(&st, RC_PLAN_STRATIFIED, (uint64_t)seed, N, 1, NULL), RC_OK);
    assert_int_equal(rc_sampler_stratify(&st, K, n_k, NULL), RC_OK);
    for (uint64_t i = 0; i < N; i++) {
      idx[i] = (double)i;
      o[i] = rc_u01(rc_philox2((uint64_t)seed, i, 1011).v[0]) < pk[rc_sampler_stratum(&st, i)]
                 ? RC_OUTCOME_BLOCKOUT
                 : RC_OUTCOME_ENGAGED;
    }
    rc_strata_est e;
    rc_strata_estimate(&st, idx, o, N, &e);
    bool in = e.failure.lo <= p_true && p_true <= e.failure.hi;
    cover += in;
    if (e.failure.thin >= 0) flagged++;
    else cover_trusted += in;
  }
  thin_cov c = {(double)cover / seeds,
                seeds > flagged ? (double)cover_trusted / (seeds - flagged) : NAN, flagged};
  print_message("%-40s p %.5f: covered %5.1f %%, %4d of %d flagged thin, %5.1f %% of the rest\n",
                name, p_true, 100 * c.all, flagged, seeds, 100 * c.trusted);
  return c;
}

/* the review's cases over 2000 seeds: a failure in a stratum of 9 or 2 samples
 * makes p-hat 5 to 10 times the truth and the Kish n_eff, taken at p-hat, puts
 * the Wilson interval above the truth. The interval flags those (thin >= 0) and
 * covers 93 % or more of the rest; well-allocated Neyman and proportional
 * strata are not flagged */
static void test_coverage_thin(void **state) {
  (void)state;
  enum { SEEDS = 2000 };
  const double a[4] = {0.02, 0, 0, 0}, b[4] = {0.05, 0, 0, 0}, c[4] = {0.3, .01, .01, .01};
  const double d[4] = {0.02, 0, 0, 0.1};
  const uint64_t na[4] = {9, 164, 164, 163}, nb[4] = {2, 166, 166, 166}, nd[4] = {82, 82, 82, 254};
  thin_cov r = coverage_thin(4, a, na, 500, SEEDS, "0.02 in a stratum of 9");
  assert_true(r.all < 0.90);          /* the under-coverage measured */
  assert_true(r.flagged >= 0.9 * (1 - r.all) * SEEDS && r.trusted >= 0.93);
  r = coverage_thin(4, b, nb, 500, SEEDS, "0.05 in a stratum of 2");
  assert_true(r.all < 0.93 && r.trusted >= 0.93);
  r = coverage_thin(4, c, nb, 500, SEEDS, "0.3 in a stratum of 2, 0.01 beside");
  assert_true(r.all < 0.93 && r.trusted >= 0.93);
  /* the note and the JSON of a flagged estimate: one failure in stratum 1 of 9 */
  {
    rc_sampler st;
    static double idx[500];
    static rc_outcome o[500];
    assert_int_equal(rc_sampler_init(&st, RC_PLAN_STRATIFIED, 1, 500, 1, NULL), RC_OK);
    assert_int_equal(rc_sampler_stratify(&st, 4, na, NULL), RC_OK);
    for (int i = 0; i < 500; i++) {
      idx[i] = i;
      o[i] = i == 3 ? RC_OUTCOME_BLOCKOUT : RC_OUTCOME_ENGAGED;
    }
    rc_strata_est e;
    rc_strata_estimate(&st, idx, o, 500, &e);
    assert_int_equal(e.failure.thin, 0);
    assert_close(e.failure.p, 0.25 / 9, 1e-15);
    assert_close(e.outcome[RC_OUTCOME_BLOCKOUT].p, 0.25 / 9, 1e-15);
    assert_int_equal(e.outcome[RC_OUTCOME_BLOCKOUT].thin, 0);
    char buf[8192];
    strata_text(&e, buf, sizeof buf, false);
    assert_non_null(strstr(buf, "(do not trust this interval: 1 of its 1 events sit in the 9 "
                                "samples of stratum 1, under half"));
    strata_text(&e, buf, sizeof buf, true);
    assert_non_null(strstr(buf, "\"trusted\": false, \"thin_stratum\": 1"));
    assert_non_null(strstr(buf, "\"by_outcome\": {\"BLOCKOUT\": {\"rate\": "));
  }
  r = coverage_thin(4, d, nd, 500, SEEDS, "Neyman-like 82, 82, 82, 254");
  assert_true(r.all >= 0.93 && r.flagged == 0);
  const double e[10] = {0, 0, 0, 0, 0, 0, 0, 0, .005, .01};
  r = coverage_thin(10, e, NULL, 1000, SEEDS, "proportional 10 x 100, 0.5 % and 1 %");
  assert_true(r.all >= 0.90 && r.flagged == 0);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_plan_proportional), cmocka_unit_test(test_plan_allocation),
      cmocka_unit_test(test_estimate_by_hand),  cmocka_unit_test(test_neyman_by_hand),
      cmocka_unit_test(test_coverage),          cmocka_unit_test(test_line_refused),
      cmocka_unit_test(test_degenerate_strata), cmocka_unit_test(test_coverage_degenerate),
      cmocka_unit_test(test_few_failures_many_strata), cmocka_unit_test(test_coverage_thin),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

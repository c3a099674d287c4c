/* test_stats.c - Wilson interval, quantiles, summaries, Spearman (batch/rc_stats.c). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "batch/rc_stats.h"
#include "util/rc_test.h"

/* one tolerance for values computed in floating point from exact data */
#define RC_STATS_TOL 1e-12

#define RC_Z95 1.959963984540054

static void test_wilson_hand(void **state) {
  (void)state;
  /* k = 12, n = 1000, z = 1.959963984540054, by hand:
   *   p = 0.012, z^2 = 3.8414588206941254, z^2/n = 0.0038414588206941
   *   centre = (p + z^2/2n) / (1 + z^2/n) = 0.0139207294103471 / 1.0038414588206941
   *          = 0.0138674581409509
   *   half   = z sqrt(p(1-p)/n + z^2/4n^2) / (1 + z^2/n)
   *          = 1.959963984540054 * sqrt(1.1856e-5 + 9.6036470517e-7) / 1.0038414588206941
   *          = 1.959963984540054 * 0.0035799950705516 / 1.0038414588206941
   *          = 0.0069898103345474
   *   lo = 0.0068776478064035, hi = 0.0208572684754983
   * (same from (k + z^2/2 -+ z sqrt(k(n-k)/n + z^2/4)) / (n + z^2)
   *  = (13.9207294103 -+ 7.0166613847) / 1003.8414588207) */
  double lo, hi;
  rc_wilson(12, 1000, RC_Z95, &lo, &hi);
  assert_close(lo, 0.0068776478064035, 1e-15);
  assert_close(hi, 0.0208572684754983, 1e-15);

  /* the ends are exact */
  rc_wilson(0, 50, RC_Z95, &lo, &hi);
  assert_true(lo == 0.0);
  /* k = 0: hi = z^2 / (n + z^2) = 3.8414588206941254 / 53.8414588206941254 */
  assert_close(hi, 3.8414588206941254 / 53.8414588206941254, RC_STATS_TOL);
  rc_wilson(50, 50, RC_Z95, &lo, &hi);
  assert_true(hi == 1.0);
  assert_close(lo, 50.0 / 53.8414588206941254, RC_STATS_TOL);
  rc_wilson(0, 0, RC_Z95, &lo, &hi);
  assert_true(lo == 0.0 && hi == 1.0);

  /* symmetric: k and n - k mirror */
  double lo2, hi2;
  rc_wilson(30, 100, RC_Z95, &lo, &hi);
  rc_wilson(70, 100, RC_Z95, &lo2, &hi2);
  assert_close(lo, 1.0 - hi2, RC_STATS_TOL);
  assert_close(hi, 1.0 - lo2, RC_STATS_TOL);
  assert_true(lo < 0.3 && 0.3 < hi);
}

static void test_quantile_type7(void **state) {
  (void)state;
  const double x[] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  /* h = 9 p: p50 -> h = 4.5 -> 5.5; p90 -> h = 8.1 -> 9.1; p99 -> h = 8.91 -> 9.91 */
  assert_close(rc_quantile_sorted(x, 10, 0.5), 5.5, RC_STATS_TOL);
  assert_close(rc_quantile_sorted(x, 10, 0.9), 9.1, RC_STATS_TOL);
  assert_close(rc_quantile_sorted(x, 10, 0.95), 9.55, RC_STATS_TOL);
  assert_close(rc_quantile_sorted(x, 10, 0.99), 9.91, RC_STATS_TOL);
  assert_true(rc_quantile_sorted(x, 10, 0.0) == 1.0);
  assert_true(rc_quantile_sorted(x, 10, 1.0) == 10.0);
  /* {1, 3, 7} at p = 0.25: h = 0.5, halfway between 1 and 3 */
  const double y[] = {1, 3, 7};
  assert_close(rc_quantile_sorted(y, 3, 0.25), 2.0, RC_STATS_TOL);
  assert_true(rc_quantile_sorted(y, 1, 0.7) == 1.0);
  assert_true(isnan(rc_quantile_sorted(y, 0, 0.5)));
}

/* the one comparator of doubles: ascending with -inf first and +inf last, NaNs
 * after every number; antisymmetric, so qsort sees a total order */
static void test_cmp_double_order(void **state) {
  (void)state;
  double v[] = {3.0, NAN, -INFINITY, 0.5, INFINITY, -2.0, NAN, 0.5, 1e-300};
  const double want[] = {-INFINITY, -2.0, 1e-300, 0.5, 0.5, 3.0, INFINITY};
  const size_t n = sizeof v / sizeof v[0];
  qsort(v, n, sizeof v[0], rc_cmp_double);
  for (size_t i = 0; i < 7; i++) assert_true(v[i] == want[i]);
  assert_true(isnan(v[7]) && isnan(v[8]));
  const double one = 1.0, two = 2.0, nan = NAN, inf = INFINITY;
  assert_int_equal(rc_cmp_double(&one, &two), -1);
  assert_int_equal(rc_cmp_double(&two, &one), 1);
  assert_int_equal(rc_cmp_double(&one, &one), 0);
  assert_int_equal(rc_cmp_double(&inf, &nan), -1);
  assert_int_equal(rc_cmp_double(&nan, &inf), 1);
  assert_int_equal(rc_cmp_double(&nan, &nan), 0);
}

static void test_describe_known(void **state) {
  (void)state;
  /* {1..10} shuffled, with NaNs and infinities mixed in */
  double v[] = {7, NAN, 3, 10, 1, INFINITY, 5, 9, NAN, 2, 8, -INFINITY, 4, 6};
  rc_describe d;
  rc_describe_values(v, sizeof v / sizeof v[0], &d);
  assert_int_equal(d.n, 10);
  for (int i = 0; i < 10; i++) assert_true(v[i] == i + 1);
  assert_close(d.mean, 5.5, RC_STATS_TOL);
  /* sd = sqrt(sum (i - 5.5)^2 / 9) = sqrt(82.5 / 9) = 3.0276503540974917 */
  assert_close(d.sd, 3.0276503540974917, RC_STATS_TOL);
  assert_close(d.p50, 5.5, RC_STATS_TOL);
  assert_close(d.p90, 9.1, RC_STATS_TOL);
  assert_close(d.p95, 9.55, RC_STATS_TOL);
  assert_close(d.p99, 9.91, RC_STATS_TOL);
  assert_true(d.min == 1.0 && d.max == 10.0);
}

static void test_describe_edges(void **state) {
  (void)state;
  rc_describe d;
  /* n = 0, and only NaNs: everything NaN */
  rc_describe_values(NULL, 0, &d);
  assert_int_equal(d.n, 0);
  assert_true(isnan(d.mean) && isnan(d.sd) && isnan(d.p50) && isnan(d.p99));
  assert_true(isnan(d.min) && isnan(d.max));
  double nans[] = {NAN, NAN};
  rc_describe_values(nans, 2, &d);
  assert_int_equal(d.n, 0);
  assert_true(isnan(d.mean));

  /* n = 1: every statistic is the value; the sample sd is undefined */
  double one[] = {NAN, 0.125};
  rc_describe_values(one, 2, &d);
  assert_int_equal(d.n, 1);
  assert_true(d.mean == 0.125 && d.p50 == 0.125 && d.p90 == 0.125 && d.p99 == 0.125);
  assert_true(d.min == 0.125 && d.max == 0.125);
  assert_true(isnan(d.sd));

  /* constant values: sd = 0 */
  double c[] = {2.5, 2.5, 2.5, 2.5};
  rc_describe_values(c, 4, &d);
  assert_true(d.sd == 0.0 && d.mean == 2.5 && d.p95 == 2.5);
  /* ... also where the sum rounds: 2000 x 0.1 sums to 200.0000000000x, whose
   * mean is not 0.1 and whose centred squares are not 0 (review11 B6 printed
   * such a sd as 6.6e-13 ms) */
  static double tenth[2000];
  for (int i = 0; i < 2000; i++) tenth[i] = 0.1;
  double sum = 0.0;
  for (int i = 0; i < 2000; i++) sum += tenth[i];
  assert_true(sum / 2000.0 != 0.1); /* the case rounds */
  rc_describe_values(tenth, 2000, &d);
  assert_true(d.sd == 0.0 && d.mean == 0.1 && d.min == 0.1 && d.max == 0.1);
}

/* a fixed pseudo-random sequence (no unseeded values) */
static uint64_t rc_test_lcg(uint64_t *s) {
  *s = *s * UINT64_C(6364136223846793005) + UINT64_C(1442695040888963407);
  return *s >> 11;
}

/* sorting larger arrays: random, sorted, reversed, few distinct values, all equal */
static void test_describe_sorts_large(void **state) {
  (void)state;
  const size_t n = 200000;
  double *v = malloc(n * sizeof *v);
  assert_non_null(v);
  for (int pattern = 0; pattern < 5; pattern++) {
    uint64_t s = 12345;
    double sum = 0;
    for (size_t i = 0; i < n; i++) {
      double x;
      switch (pattern) {
        case 0: x = (double)rc_test_lcg(&s); break;
        case 1: x = (double)i; break;
        case 2: x = (double)(n - i); break;
        case 3: x = (double)(rc_test_lcg(&s) % 3); break;
        default: x = 1.0; break;
      }
      v[i] = x;
      sum += x;
    }
    rc_describe d;
    rc_describe_values(v, n, &d);
    assert_int_equal(d.n, (long)n);
    for (size_t i = 1; i < n; i++) assert_true(v[i - 1] <= v[i]);
    assert_close(d.mean, sum / (double)n, 1e-9 * fabs(sum / (double)n));
  }
  free(v);
}

/* rho with a scratch buffer of exactly rc_spearman_scratch(n) bytes */
static double spearman(const double *x, const double *y, size_t n) {
  void *scratch = malloc(rc_spearman_scratch(n) ? rc_spearman_scratch(n) : 1);
  assert_non_null(scratch);
  double rho = rc_spearman(x, y, n, scratch);
  free(scratch);
  return rho;
}

static void test_spearman_known(void **state) {
  (void)state;
  assert_int_equal(rc_spearman_scratch(10), 30 * sizeof(double) + 10 * sizeof(size_t));

  /* x = {1,2,3,4,5}, y = {5,6,7,8,7}: ranks y = {1, 2, 3.5, 5, 3.5} (the two 7s
   * share ranks 3 and 4). Centred on 3: dx = {-2,-1,0,1,2}, dy = {-2,-1,0.5,2,0.5};
   * sxy = 4 + 1 + 0 + 2 + 1 = 8, sxx = 10, syy = 4 + 1 + 0.25 + 4 + 0.25 = 9.5;
   * rho = 8 / sqrt(95) = 0.8207826816681233 */
  const double x[] = {1, 2, 3, 4, 5};
  const double y[] = {5, 6, 7, 8, 7};
  assert_close(spearman(x, y, 5), 0.8207826816681233, RC_STATS_TOL);

  /* perfect monotone (not linear) -> 1, reversed -> -1 */
  const double mono[] = {0.001, 0.1, 2.0, 30.0, 1e6};
  const double rev[] = {9, 7, 5, 3, 1};
  assert_close(spearman(x, mono, 5), 1.0, RC_STATS_TOL);
  assert_close(spearman(x, rev, 5), -1.0, RC_STATS_TOL);

  /* ties on both sides: x = {1,1,2,2}, y = {1,2,3,3}: rx = {1.5,1.5,3.5,3.5},
   * ry = {1,2,3.5,3.5}; centred on 2.5: dx = {-1,-1,1,1}, dy = {-1.5,-0.5,1,1};
   * sxy = 1.5 + 0.5 + 1 + 1 = 4, sxx = 4, syy = 2.25 + 0.25 + 1 + 1 = 4.5;
   * rho = 4 / sqrt(18) = 0.9428090415820634 */
  const double tx[] = {1, 1, 2, 2};
  const double ty[] = {1, 2, 3, 3};
  assert_close(spearman(tx, ty, 4), 4.0 / sqrt(18.0), RC_STATS_TOL);
}

static void test_spearman_nan_and_degenerate(void **state) {
  (void)state;
  /* the NaN pairs are skipped: the same rho as the 5 clean pairs above */
  const double x[] = {1, NAN, 2, 3, 100, 4, 5};
  const double y[] = {5, 1, 6, 7, NAN, 8, 7};
  assert_close(spearman(x, y, 7), 0.8207826816681233, RC_STATS_TOL);

  /* a constant variable, or fewer than 3 pairs: NaN */
  const double c[] = {3, 3, 3, 3, 3};
  const double z[] = {1, 2, 3, 4, 5};
  assert_true(isnan(spearman(z, c, 5)));
  assert_true(isnan(spearman(c, z, 5)));
  assert_true(isnan(spearman(z, z, 2)));
  assert_true(isnan(spearman(z, z, 0)));
  const double a[] = {1, NAN, 3, 4};
  const double b[] = {1, 2, NAN, 4};
  assert_true(isnan(spearman(a, b, 4)));
}

/* a large case against the closed form: y = -x^3 is perfectly anti-monotone,
 * and ranks of a permutation against its inverse order */
static void test_spearman_large(void **state) {
  (void)state;
  const size_t n = 100000;
  double *x = malloc(n * sizeof *x), *y = malloc(n * sizeof *y);
  assert_non_null(x);
  assert_non_null(y);
  uint64_t s = 99;
  for (size_t i = 0; i < n; i++) {
    x[i] = (double)(rc_test_lcg(&s) % 1000) - 500.0; /* many ties */
    y[i] = -x[i] * x[i] * x[i];
  }
  assert_close(spearman(x, y, n), -1.0, 1e-12);
  free(x);
  free(y);
}

/* SPEC 8: the failure set is every simulated outcome but ENGAGED (and NEUTRAL,
 * the end of a return); INVALID sets are not simulated and not failures */
static void test_outcome_classes(void **state) {
  (void)state;
  const rc_outcome failures[] = {RC_OUTCOME_BLOCKOUT, RC_OUTCOME_SYNC_FAIL,
                                 RC_OUTCOME_EARLY_UNBLOCK, RC_OUTCOME_DESYNC_ABORT,
                                 RC_OUTCOME_TIMEOUT, RC_OUTCOME_NUMERIC};
  int n_fail = 0;
  for (int o = RC_OUTCOME_NONE + 1; o < RC_OUTCOME_COUNT_; o++) n_fail += rc_outcome_is_failure(o);
  assert_int_equal(n_fail, 6);
  for (size_t i = 0; i < sizeof failures / sizeof failures[0]; i++) {
    assert_true(rc_outcome_is_failure(failures[i]));
    assert_true(rc_outcome_is_simulated(failures[i]));
  }
  assert_false(rc_outcome_is_failure(RC_OUTCOME_ENGAGED));
  assert_true(rc_outcome_is_simulated(RC_OUTCOME_ENGAGED));
  assert_false(rc_outcome_is_failure(RC_OUTCOME_INVALID));
  assert_false(rc_outcome_is_simulated(RC_OUTCOME_INVALID));
  assert_false(rc_outcome_is_simulated(RC_OUTCOME_NONE));
}

/* the low quantiles of the summary (SPEC 8.1): 1 .. 1001 has p0.1 = 2, p1 = 11,
 * p5 = 51 (type 7: h = 1000 p), min 1 */
static void test_describe_low_quantiles(void **state) {
  (void)state;
  double v[1001];
  for (int i = 0; i < 1001; i++) v[i] = (double)(1001 - i);
  rc_describe d;
  rc_describe_values(v, 1001, &d);
  assert_close(d.min, 1.0, 0.0);
  assert_close(d.p0_1, 2.0, 1e-12);
  assert_close(d.p1, 11.0, 1e-12);
  assert_close(d.p5, 51.0, 1e-12);
}

/* a study's failure set from its names; anything else is refused by name */
static void test_failure_set_parse(void **state) {
  (void)state;
  unsigned set;
  char err[256], buf[128];
  assert_true(rc_failure_set_parse("SYNC_FAIL,BLOCKOUT", &set, err, sizeof err));
  assert_int_equal(set, (1u << RC_OUTCOME_BLOCKOUT) | (1u << RC_OUTCOME_SYNC_FAIL));
  rc_failure_set_format(set, buf, sizeof buf);
  assert_string_equal(buf, "BLOCKOUT,SYNC_FAIL");
  assert_false(rc_failure_set_parse("BLOCKOUT,NEUTRAL", &set, err, sizeof err));
  assert_non_null(strstr(err, "'NEUTRAL' is no failure outcome"));
  assert_false(rc_failure_set_parse("BLOCK", &set, err, sizeof err));
  assert_false(rc_failure_set_parse("", &set, err, sizeof err));
  assert_true(rc_failure_set_parse("TIMEOUT", &set, err, sizeof err));
  assert_int_equal(set, 1u << RC_OUTCOME_TIMEOUT);
  /* core's failure outcomes (its parse accepts these) are the one definition here */
  for (int o = 0; o < RC_OUTCOME_COUNT_; o++)
    assert_int_equal(rc_outcome_is_failure((rc_outcome)o), (RC_OUTCOME_FAILURE_BITS >> o) & 1u);
}

/* a rate and its interval: k / n with the 95 % Wilson interval (the hand
 * figures of test_wilson_hand), NaN without samples */
static void test_rate_ci(void **state) {
  (void)state;
  double r, lo, hi;
  rc_rate_ci(12, 1000, &r, &lo, &hi);
  assert_true(r == 0.012);
  assert_close(lo, 0.0068776478064035, 1e-15);
  assert_close(hi, 0.0208572684754983, 1e-15);
  rc_rate_ci(0, 0, &r, &lo, &hi);
  assert_true(isnan(r));
  assert_true(lo == 0.0 && hi == 1.0);
}

/* the quantile list: p0.1 .. p99 asked of the given quantile function, each once */
static double quantile_echo(const void *ctx, double p) {
  (*(int *)ctx)++;
  return 100.0 * p;
}

static void test_describe_quantiles(void **state) {
  (void)state;
  rc_describe d = {0};
  int calls = 0;
  rc_describe_quantiles(&d, quantile_echo, &calls);
  assert_int_equal(calls, 7);
  assert_close(d.p0_1, 0.1, 1e-12);
  assert_close(d.p1, 1.0, 1e-12);
  assert_close(d.p5, 5.0, 1e-12);
  assert_close(d.p50, 50.0, 1e-12);
  assert_close(d.p90, 90.0, 1e-12);
  assert_close(d.p95, 95.0, 1e-12);
  assert_close(d.p99, 99.0, 1e-12);
}

/* the radix path (64 .. 2^21 values): 0 .. 999 three times each in scrambled
 * order (7919 is prime to 1000), one zero as -0, with a NaN and both infinities
 * (dropped): sorted k -> floor(k / 3), type-7 quantiles, mean and sd by hand */
static void test_describe_radix_ties(void **state) {
  (void)state;
  enum { N = 3000 };
  static double v[N + 3];
  for (int i = 0; i < N; i++) v[i] = (double)((i * 7919) % 1000);
  v[0] = -0.0;
  v[N] = NAN;
  v[N + 1] = INFINITY;
  v[N + 2] = -INFINITY;
  rc_describe d;
  rc_describe_values(v, N + 3, &d);
  assert_int_equal(d.n, N);
  for (int k = 0; k < N; k++) assert_true(v[k] == (double)(k / 3));
  assert_true(d.min == 0.0 && d.max == 999.0);
  assert_true(d.p50 == 499.5);                  /* h = 1499.5: (499 + 500) / 2 */
  assert_close(d.p90, 899.1, 1e-9);             /* h = 2699.1 */
  assert_close(d.p0_1, 0.999, 1e-9);            /* h = 2.999: 0 + 0.999 (1 - 0) */
  assert_true(d.mean == 499.5);                 /* 3 * 499500 / 3000, exact */
  /* sum (x - 499.5)^2 = 3 * 1000 (1000^2 - 1) / 12 */
  assert_close(d.sd, sqrt(249999750.0 / 2999.0), 1e-9);
}

/* average ranks on the radix path: x = i mod 10 over 200 values, each value 20
 * times: value v has ranks 20 v + 1 .. 20 v + 20, their mean 20 v + 10.5 */
static void test_ranks_radix_ties(void **state) {
  (void)state;
  enum { N = 200 };
  double x[N], rank[N];
  void *scratch = malloc(rc_spearman_scratch(N));
  for (int i = 0; i < N; i++) x[i] = (double)((i * 7) % 10);
  rc_ranks(x, N, rank, scratch);
  for (int i = 0; i < N; i++) assert_true(rank[i] == 20.0 * x[i] + 10.5);
  free(scratch);
}

/* Spearman with y's ranks figured once is bit for bit rc_spearman: ties, NaN
 * in y (pairs skipped), NaN in x (falls back), n = 1 and 2 (NaN) */
static void test_spearman_ranked_same(void **state) {
  (void)state;
  enum { N = 500 };
  static double x[N], x2[N], y[N], yrank[N];
  void *scratch = malloc(rc_spearman_scratch(N));
  for (int i = 0; i < N; i++) {
    x[i] = (double)((i * 31) % 97);
    x2[i] = i % 50 == 3 ? NAN : (double)(i % 13);
    y[i] = i % 7 == 0 ? NAN : (double)((i * 17) % 89) + 0.25 * (double)(i % 3);
  }
  size_t m = rc_spearman_y_ranks(y, N, yrank, scratch);
  assert_int_equal(m, N - (N + 6) / 7);
  double a = rc_spearman(x, y, N, scratch), b = rc_spearman_ranked(x, y, N, yrank, m, scratch);
  assert_memory_equal(&a, &b, sizeof a);
  a = rc_spearman(x2, y, N, scratch);
  b = rc_spearman_ranked(x2, y, N, yrank, m, scratch);
  assert_memory_equal(&a, &b, sizeof a);
  /* y = x: rho 1 exactly (identical rank lists) */
  m = rc_spearman_y_ranks(x, N, yrank, scratch);
  assert_true(rc_spearman_ranked(x, x, N, yrank, m, scratch) == 1.0);
  /* fewer than 3 pairs */
  m = rc_spearman_y_ranks(y + 1, 2, yrank, scratch);
  assert_true(isnan(rc_spearman_ranked(x, y + 1, 2, yrank, m, scratch)));
  m = rc_spearman_y_ranks(y + 1, 1, yrank, scratch);
  assert_int_equal(m, 1);
  assert_true(yrank[0] == 1.0);
  free(scratch);
}

/* weighted statistics by hand: values 1, 2, 3, 4 of weights 1, 1, 1, 3 (over 6):
 * mean (1 + 2 + 3 + 12)/6 = 3, sum w (x - 3)^2 / sum w = (4 + 1 + 0 + 3)/6 = 4/3,
 * n_eff = 6^2/(1 + 1 + 1 + 9) = 3, sd = sqrt(4/3 * 3/2) = sqrt 2; each value
 * at the midpoint of its weight's share, 0.5/6, 1.5/6, 2.5/6, 4.5/6 = 1/12, 1/4,
 * 5/12, 3/4: p50 = 3 + (1/2 - 5/12)/(1/3) = 3.25, p90 = p99 = 4 (half the mass is
 * at 4: review11b C1, the rescaled positions gave 3.8 and 3.98), p5 = 1 (below
 * the first position); a NaN and a value of weight 0 are left out */
static void test_describe_weighted_hand(void **state) {
  (void)state;
  double v[6] = {4, NAN, 2, 100, 1, 3};
  const double w[6] = {3, 1, 1, 0, 1, 1};
  rc_describe d;
  assert_true(rc_describe_weighted(v, w, 6, &d));
  assert_int_equal(d.n, 4);
  assert_close(d.mean, 3.0, 1e-15);
  assert_close(d.sd, sqrt(2.0), 1e-15);
  assert_close(d.p50, 3.25, 1e-15);
  assert_close(d.p90, 4.0, 0.0);
  assert_close(d.p5, 1.0, 0.0);
  assert_close(d.p99, 4.0, 0.0);
  assert_close(d.min, 1.0, 0.0);
  assert_close(d.max, 4.0, 0.0);
  assert_true(v[0] == 1 && v[1] == 2 && v[2] == 3 && v[3] == 4); /* the values kept, sorted */
  /* equal weights: the plain statistics (type 7 quantiles, the sample sd) */
  double x[9] = {0.3, -1, 7, 2.5, 2.5, 11, 0.01, 4, 6}, one[9], y[9];
  for (int i = 0; i < 9; i++) one[i] = 0.25;
  memcpy(y, x, sizeof x);
  rc_describe a, b;
  assert_true(rc_describe_weighted(x, one, 9, &a));
  rc_describe_values(y, 9, &b);
  const double fa[] = {a.mean, a.sd, a.max, a.min};
  const double fb[] = {b.mean, b.sd, b.max, b.min};
  for (size_t k = 0; k < sizeof fa / sizeof fa[0]; k++) assert_close(fa[k], fb[k], 1e-12);
  assert_int_equal(a.n, b.n);
  /* ... and the quantiles Hazen's (type 5): h = n p + 1/2 among the sorted values
   * (1-based), clamped to [1, n], linear between (y is sorted by the plain call) */
  const double ps[] = {0.001, 0.01, 0.05, 0.5, 0.9, 0.95, 0.99};
  const double qa[] = {a.p0_1, a.p1, a.p5, a.p50, a.p90, a.p95, a.p99};
  for (size_t k = 0; k < sizeof ps / sizeof ps[0]; k++) {
    double h = 9 * ps[k] + 0.5;
    if (h < 1) h = 1;
    if (h > 9) h = 9;
    const int lo = (int)floor(h);
    const double want = lo >= 9 ? y[8] : y[lo - 1] + (h - lo) * (y[lo] - y[lo - 1]);
    assert_close(qa[k], want, 1e-12);
  }
  /* equal values: their value, sd exactly 0 (not the weighted sums' rounding) */
  double c[3] = {0.1, 0.1, 0.1};
  const double wc[3] = {1.0 / 3, 1.0 / 7, 1.0 / 11};
  assert_true(rc_describe_weighted(c, wc, 3, &a));
  assert_true(a.mean == 0.1 && a.sd == 0.0 && a.p50 == 0.1);
  /* one value: sd undefined */
  assert_true(rc_describe_weighted(c, wc, 1, &a));
  assert_true(a.n == 1 && a.mean == 0.1 && isnan(a.sd));
}

/* the weighted rate: 4/24 of 9/24 fail, squared weights 2/64 + 3/576:
 * rate 4/9, n_eff = (9/24)^2 / (2/64 + 3/576) = 54/14 = 3.857..., and the Wilson
 * interval of 4/9 with that many samples; equal weights give rc_rate_ci's */
static void test_rate_ci_weighted(void **state) {
  (void)state;
  double r, lo, hi, r2, lo2, hi2;
  rc_rate_ci_weighted(4.0 / 24, 9.0 / 24, 2.0 / 64 + 3.0 / 576, &r, &lo, &hi);
  assert_close(r, 4.0 / 9, 1e-15);
  const double n = 54.0 / 14, z = 1.959963984540054, z2 = z * z, p = 4.0 / 9;
  const double c = (p + z2 / (2 * n)) / (1 + z2 / n);
  const double h = z * sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / (1 + z2 / n);
  assert_close(lo, c - h, 1e-12);
  assert_close(hi, c + h, 1e-12);
  rc_rate_ci_weighted(3 * 0.1, 20 * 0.1, 20 * 0.01, &r, &lo, &hi);
  rc_rate_ci(3, 20, &r2, &lo2, &hi2);
  assert_close(r, r2, 1e-15);
  assert_close(lo, lo2, 1e-12);
  assert_close(hi, hi2, 1e-12);
  rc_rate_ci_weighted(0, 0, 0, &r, &lo, &hi);
  assert_true(isnan(r) && lo == 0 && hi == 1);
  rc_rate_ci_weighted(0, 0.5, 0.01, &r, &lo, &hi);
  assert_true(r == 0 && lo == 0 && hi > 0);
}

/* weighted percentiles and the weighted Mann-Whitney z by hand: x = 10, 20, 20,
 * 30 of weights 1, 2, 1, 4 (W = 8): 10 at 0.5/8, the tie 20 at (1 + 1.5)/8,
 * 30 at (4 + 2)/8. Class {10, 30}: mean (1 * 1/16 + 4 * 3/4)/5 = 0.6125,
 * k_eff = 25/17, z = 0.1125 sqrt(12 * 25/17); equal weights: the plain
 * rc_class_percentile of the average ranks */
static void test_class_percentile_weighted(void **state) {
  (void)state;
  const double x[4] = {30, 20, 10, 20}, w[4] = {4, 2, 1, 1};
  void *scratch = malloc(rc_spearman_scratch(4));
  double pct[4], mean, z, k_eff;
  long k;
  rc_weighted_percentiles(x, w, 4, pct, scratch);
  assert_close(pct[0], 0.75, 1e-15);
  assert_close(pct[1], 2.5 / 8, 1e-15);
  assert_close(pct[2], 1.0 / 16, 1e-15);
  assert_close(pct[3], 2.5 / 8, 1e-15);
  const bool in[4] = {true, false, true, false};
  rc_class_percentile_weighted(pct, w, in, 4, &mean, &z, &k, &k_eff);
  assert_int_equal(k, 2);
  assert_close(mean, 0.6125, 1e-15);
  assert_close(k_eff, 25.0 / 17, 1e-15);
  assert_close(z, 0.1125 * sqrt(12.0 * 25 / 17), 1e-14);
  const double one[4] = {1, 1, 1, 1};
  double rank[4], m2, z2;
  rc_weighted_percentiles(x, one, 4, pct, scratch);
  rc_ranks(x, 4, rank, scratch);
  rc_class_percentile_weighted(pct, one, in, 4, &mean, &z, &k, &k_eff);
  rc_class_percentile(rank, in, 4, &m2, &z2, &k);
  assert_close(mean, m2, 1e-15);
  assert_close(z, z2, 1e-14);
  const bool none[4] = {false, false, false, false};
  rc_class_percentile_weighted(pct, one, none, 4, &mean, &z, &k, &k_eff);
  assert_true(k == 0 && isnan(mean) && isnan(z));
  free(scratch);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_wilson_hand),
      cmocka_unit_test(test_describe_weighted_hand),
      cmocka_unit_test(test_rate_ci_weighted),
      cmocka_unit_test(test_class_percentile_weighted),
      cmocka_unit_test(test_rate_ci),
      cmocka_unit_test(test_describe_quantiles),
      cmocka_unit_test(test_describe_radix_ties),
      cmocka_unit_test(test_ranks_radix_ties),
      cmocka_unit_test(test_spearman_ranked_same),
      cmocka_unit_test(test_outcome_classes),
      cmocka_unit_test(test_quantile_type7),
      cmocka_unit_test(test_cmp_double_order),
      cmocka_unit_test(test_describe_known),
      cmocka_unit_test(test_describe_edges),
      cmocka_unit_test(test_describe_sorts_large),
      cmocka_unit_test(test_spearman_known),
      cmocka_unit_test(test_spearman_nan_and_degenerate),
      cmocka_unit_test(test_spearman_large),
      cmocka_unit_test(test_describe_low_quantiles),
      cmocka_unit_test(test_failure_set_parse),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

/* test_tally.c - the mergeable summary of --keep failures: exact sums whatever
 * the order, exact squares, the binary histogram bins and their bound, quantiles
 * within the stated bound of the exact (type 7) quantile, moments against closed
 * forms, and a tally of a split equal bit for bit to the tally of the whole. */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "results/rc_tally.h"
#include "util/rc_test.h"

/* a result with every metric NaN, then metric k = v */
static void rc_t_result(rc_result *r, rc_outcome o) {
  memset(r, 0, sizeof *r);
  r->outcome = o;
#define RC_T_NAN_(field, unit, text) r->field = NAN;
  RC_RESULT_METRICS(RC_T_NAN_)
#undef RC_T_NAN_
}

/* exact where a double sum is not: 1e16 + 1 - 1e16 = 1, in any order */
static void test_xsum_exact(void **state) {
  (void)state;
  rc_xsum a, b;
  memset(&a, 0, sizeof a);
  memset(&b, 0, sizeof b);
  rc_xsum_add(&a, 1e16);
  rc_xsum_add(&a, 1.0);
  rc_xsum_add(&a, -1e16);
  assert_true(rc_xsum_value(&a) == 1.0);
  rc_xsum_add(&b, -1e16);
  rc_xsum_add(&b, 1e16);
  rc_xsum_add(&b, 1.0);
  rc_xsum_normalize(&a);
  rc_xsum_normalize(&b);
  assert_memory_equal(a.limb, b.limb, sizeof a.limb);
  /* the extremes of the double range and a negative total */
  rc_xsum c;
  memset(&c, 0, sizeof c);
  rc_xsum_add(&c, DBL_MAX);
  rc_xsum_add(&c, 4.9406564584124654e-324); /* the least subnormal */
  rc_xsum_add(&c, -DBL_MAX);
  assert_true(rc_xsum_value(&c) == 4.9406564584124654e-324);
  rc_xsum d;
  memset(&d, 0, sizeof d);
  rc_xsum_add(&d, -2.5);
  rc_xsum_add(&d, 0.25);
  assert_true(rc_xsum_value(&d) == -2.25);
  /* ten 0.1: the exact sum is 1 + 5.55e-17, which rounds to 1 (a loop gives 0.9999999999999999) */
  rc_xsum e;
  memset(&e, 0, sizeof e);
  double loop = 0.0;
  for (int i = 0; i < 10; i++) {
    rc_xsum_add(&e, 0.1);
    loop += 0.1;
  }
  assert_true(loop != 1.0);
  assert_true(rc_xsum_value(&e) == 1.0);
}

/* the order of 10 000 additions and a split into two sums do not change a bit */
static void test_xsum_order(void **state) {
  (void)state;
  rc_xsum fwd, back, lo, hi;
  memset(&fwd, 0, sizeof fwd);
  memset(&back, 0, sizeof back);
  memset(&lo, 0, sizeof lo);
  memset(&hi, 0, sizeof hi);
  for (int i = 0; i < 10000; i++) {
    double x = sin((double)i) * pow(10.0, (double)(i % 13) - 6.0);
    rc_xsum_add(&fwd, x);
    rc_xsum_add(i < 3777 ? &lo : &hi, x);
  }
  for (int i = 9999; i >= 0; i--) rc_xsum_add(&back, sin((double)i) * pow(10.0, (double)(i % 13) - 6.0));
  rc_xsum_add_xsum(&hi, &lo);
  rc_xsum_normalize(&fwd);
  rc_xsum_normalize(&back);
  assert_memory_equal(fwd.limb, back.limb, sizeof fwd.limb);
  assert_memory_equal(fwd.limb, hi.limb, sizeof fwd.limb);
}

/* x^2 enters exactly: (1 + 2^-30)^2 - 1 - 2^-29 = 2^-60 */
static void test_square_exact(void **state) {
  (void)state;
  rc_tally *t = rc_tally_new(0, NULL, NULL);
  assert_non_null(t);
  rc_result r;
  rc_t_result(&r, RC_OUTCOME_ENGAGED);
  r.t_engage = 1.0 + ldexp(1.0, -30);
  rc_tally_add_row(t, NULL, &r);
  rc_xsum s2 = t->metric[0].sum2;
  rc_xsum_add(&s2, -1.0);
  rc_xsum_add(&s2, -ldexp(1.0, -29));
  assert_true(rc_xsum_value(&s2) == ldexp(1.0, -60));
  rc_tally_free(t);
}

/* every x lies in its bin; bins are at most 1/128 of |x| wide; the ends */
static void test_hbin(void **state) {
  (void)state;
  const double xs[] = {1.0, 0.2118, 1e-3, 7.5, -7.5, -1e-9, 1e-9, 560.0, 3.0e6, 2.3e-10, -0.5};
  for (size_t i = 0; i < sizeof xs / sizeof xs[0]; i++) {
    int b = rc_tally_hbin(xs[i]);
    double lo, hi;
    rc_tally_hbin_edges(b, &lo, &hi);
    if (!(lo <= xs[i] && xs[i] < hi) && !(xs[i] < 0 && lo < xs[i] && xs[i] <= hi)) {
      print_error("%.17g in bin %d [%.17g, %.17g)\n", xs[i], b, lo, hi);
      fail();
    }
    if (b != RC_TALLY_ZERO) assert_true(hi - lo <= fabs(xs[i]) / RC_TALLY_SUB * (1 + 1e-15));
    else assert_true(fabs(xs[i]) < ldexp(1.0, RC_TALLY_EXP_LO));
  }
  assert_int_equal(rc_tally_hbin(0.0), RC_TALLY_ZERO);
  assert_int_equal(rc_tally_hbin(ldexp(1.0, RC_TALLY_EXP_LO - 1)), RC_TALLY_ZERO);
  assert_int_equal(rc_tally_hbin(1e300), RC_TALLY_HBINS - 1);
  assert_int_equal(rc_tally_hbin(-1e300), 0);
  /* octave [1, 2): 128 bins of 1/128 */
  assert_int_equal(rc_tally_hbin(1.0 + 1.0 / 128) - rc_tally_hbin(1.0), 1);
  assert_int_equal(rc_tally_hbin(1.99999) - rc_tally_hbin(1.0), 127);
}

/* the summary's input-bin rule: floor((x - lo) / w), ends clamped */
static void test_ibin(void **state) {
  (void)state;
  assert_int_equal(rc_tally_ibin(-5.0, -5.0, 5.0), 0);
  assert_int_equal(rc_tally_ibin(-4.0, -5.0, 5.0), 1);
  assert_int_equal(rc_tally_ibin(4.99, -5.0, 5.0), 9);
  assert_int_equal(rc_tally_ibin(5.0, -5.0, 5.0), 9);
  assert_int_equal(rc_tally_ibin(-7.0, -5.0, 5.0), 0);
  assert_int_equal(rc_tally_ibin(3.0, 2.0, 2.0), 0);
}

/* the exact type 7 quantile of sorted v */
static double rc_t_q7(const double *v, size_t n, double p) {
  double h = (double)(n - 1) * p;
  size_t lo = (size_t)floor(h);
  if (lo + 1 >= n) return v[n - 1];
  return v[lo] + (h - (double)lo) * (v[lo + 1] - v[lo]);
}

static int rc_t_cmp(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

/* quantiles within RC_TALLY_REL_ERR of the magnitude of the order statistics
 * they interpolate, min and max exact; moments against the exact ones */
static void test_quantile_bound(void **state) {
  (void)state;
  enum { N = 5001 };
  static double v[N];
  rc_tally *t = rc_tally_new(0, NULL, NULL);
  assert_non_null(t);
  rc_result r;
  double sum = 0.0;
  for (int i = 0; i < N; i++) {
    /* a skewed positive sample around 0.2 s with a long tail, and a few negatives */
    double u = (i * 0.6180339887498949) - floor(i * 0.6180339887498949);
    v[i] = i % 97 == 0 ? -0.01 * u : 0.2 - 0.03 * log(1.0 - 0.999 * u);
    rc_t_result(&r, RC_OUTCOME_ENGAGED);
    r.t_engage = v[i];
    rc_tally_add_row(t, NULL, &r);
    sum += v[i];
  }
  qsort(v, N, sizeof v[0], rc_t_cmp);
  const double ps[] = {0.0, 0.01, 0.5, 0.9, 0.95, 0.99, 0.999, 1.0};
  for (size_t i = 0; i < sizeof ps / sizeof ps[0]; i++) {
    double exact = rc_t_q7(v, N, ps[i]), got = rc_tally_quantile(t, 0, ps[i]);
    size_t lo = (size_t)floor((double)(N - 1) * ps[i]);
    double mag = fmax(fabs(v[lo]), fabs(v[lo + 1 < N ? lo + 1 : lo]));
    if (!(fabs(got - exact) <= RC_TALLY_REL_ERR * mag + ldexp(1.0, RC_TALLY_EXP_LO))) {
      print_error("p %g: %.17g, exact %.17g, bound %.3g\n", ps[i], got, exact,
                  RC_TALLY_REL_ERR * mag);
      fail();
    }
  }
  assert_true(rc_tally_quantile(t, 0, 0.0) == v[0]);
  assert_true(rc_tally_quantile(t, 0, 1.0) == v[N - 1]);
  double mean, sd, ss = 0.0, m = sum / N;
  for (int i = 0; i < N; i++) ss += (v[i] - m) * (v[i] - m);
  rc_tally_moments(t, 0, &mean, &sd);
  assert_true(fabs(mean - m) <= 1e-14 * fabs(m));
  assert_true(fabs(sd - sqrt(ss / (N - 1))) <= 1e-11 * sd);
  /* a metric without values */
  assert_true(isnan(rc_tally_quantile(t, 1, 0.5)));
  rc_tally_moments(t, 1, &mean, &sd);
  assert_true(isnan(mean) && isnan(sd));
  rc_tally_free(t);
}

/* 1, 2, 3, 4: mean 5/2, sd sqrt(5/3); one value: sd NaN */
static void test_moments(void **state) {
  (void)state;
  rc_tally *t = rc_tally_new(0, NULL, NULL);
  rc_result r;
  for (int i = 1; i <= 4; i++) {
    rc_t_result(&r, RC_OUTCOME_ENGAGED);
    r.t_engage = i;
    r.t_p1 = i == 1 ? 3.0 : NAN;
    rc_tally_add_row(t, NULL, &r);
  }
  double mean, sd;
  rc_tally_moments(t, 0, &mean, &sd);
  assert_true(mean == 2.5);
  assert_true(fabs(sd - sqrt(5.0 / 3.0)) < 1e-15);
  rc_tally_moments(t, 1, &mean, &sd);
  assert_true(mean == 3.0 && isnan(sd));
  assert_int_equal(t->metric[1].n, 1);
  assert_int_equal(t->outcome[RC_OUTCOME_ENGAGED], 4);
  /* a spread of 1e-9 on 1000 (sd / mean = 1e-12): nothing cancels */
  rc_tally_clear(t);
  double x[4];
  long double lm = 0.0L, lss = 0.0L;
  for (int i = 0; i < 4; i++) {
    x[i] = 1000.0 + 1e-9 * i;
    rc_t_result(&r, RC_OUTCOME_ENGAGED);
    r.t_engage = x[i];
    rc_tally_add_row(t, NULL, &r);
    lm += x[i];
  }
  lm /= 4;
  for (int i = 0; i < 4; i++) lss += (x[i] - lm) * (x[i] - lm);
  rc_tally_moments(t, 0, &mean, &sd);
  double want = (double)sqrtl(lss / 3);
  assert_true(fabs(sd - want) <= 1e-6 * want);
  /* a constant: sd 0 exactly */
  rc_tally_clear(t);
  for (int i = 0; i < 5; i++) {
    rc_t_result(&r, RC_OUTCOME_ENGAGED);
    r.t_engage = 0.1;
    rc_tally_add_row(t, NULL, &r);
  }
  rc_tally_moments(t, 0, &mean, &sd);
  assert_true(sd == 0.0);
  rc_tally_free(t);
}

/* samples counted in input bins only when simulated; the tally of two halves
 * added is bit for bit the tally of the whole */
static void test_split_equals_whole(void **state) {
  (void)state;
  double lo[2] = {-5.0, 0.0}, hi[2] = {5.0, 1.0};
  rc_tally *whole = rc_tally_new(2, lo, hi), *a = rc_tally_new(2, lo, hi),
           *b = rc_tally_new(2, lo, hi);
  assert_true(whole && a && b);
  for (int i = 0; i < 3000; i++) {
    rc_result r;
    rc_outcome o = i % 11 == 0 ? RC_OUTCOME_BLOCKOUT
                   : i % 101 == 0 ? RC_OUTCOME_INVALID
                                  : RC_OUTCOME_ENGAGED;
    rc_t_result(&r, o);
    int k = 0;
#define RC_T_FILL_(field, unit, text) \
  r.field = sin(i * 0.37 + k) * (1 + k);        \
  k++;
    RC_RESULT_METRICS(RC_T_FILL_)
#undef RC_T_FILL_
    if (o != RC_OUTCOME_ENGAGED) r.t_engage = NAN;
    double in[2] = {10.0 * (i % 1000) / 1000.0 - 5.0, (i % 7) / 7.0};
    rc_tally_add_row(whole, in, &r);
    rc_tally_add_row(i < 1234 ? a : b, in, &r);
  }
  rc_tally_add(b, a);
  rc_tally_normalize(b);
  rc_tally_normalize(whole);
  assert_memory_equal(whole, b, sizeof *whole);
  /* INVALID is counted as an outcome, not in the input bins */
  long binned = 0;
  for (int k = 0; k < RC_TALLY_BINS; k++) binned += (long)whole->bin[0][k][RC_OUTCOME_INVALID];
  assert_int_equal(binned, 0);
  assert_int_equal(whole->outcome[RC_OUTCOME_INVALID], 27);
  assert_int_equal(whole->bin[0][0][RC_OUTCOME_BLOCKOUT] + whole->bin[0][0][RC_OUTCOME_ENGAGED],
                   300 - 2);
  rc_tally_free(whole);
  rc_tally_free(a);
  rc_tally_free(b);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_xsum_exact),     cmocka_unit_test(test_xsum_order),
      cmocka_unit_test(test_square_exact),   cmocka_unit_test(test_hbin),
      cmocka_unit_test(test_ibin),           cmocka_unit_test(test_quantile_bound),
      cmocka_unit_test(test_moments),        cmocka_unit_test(test_split_equals_whole),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

/* test_percent.c - the one rate formatter (results/rc_percent.c) on hand-chosen
 * rates: 0, 1 of 40 000, 0.05 %, 12.5 %, 100 %, 3e-9, rounding edges, intervals. */
#include <math.h>
#include <string.h>

#include "results/rc_percent.h"
#include "util/rc_test.h"

static void expect_pct(double rate, const char *want) {
  char b[64];
  rc_pct_format(rate, b, sizeof b);
  assert_string_equal(b, want);
}

/* 3 significant digits of 100 * rate, decimals from 50 % down to 0.001 % */
static void test_estimates(void **state) {
  (void)state;
  expect_pct(0.0, "0 %");
  expect_pct(1.0 / 40000.0, "0.00250 %");
  expect_pct(0.0005, "0.0500 %");
  expect_pct(28.0 / 40000.0, "0.0700 %");
  expect_pct(0.125, "12.5 %");
  expect_pct(0.5, "50.0 %");
  expect_pct(0.3875, "38.8 %");
  expect_pct(1.0, "100 %");
  expect_pct(0.012, "1.20 %");
  expect_pct(1e-5, "0.00100 %");
  expect_pct(NAN, "\xe2\x80\x93");
  expect_pct(INFINITY, "\xe2\x80\x93");
}

/* below 0.001 % (after rounding) the exponent form, 3 significant digits */
static void test_rare(void **state) {
  (void)state;
  expect_pct(3e-9, "3.00e-7 %");
  expect_pct(9.99e-6, "9.99e-4 %");
  expect_pct(1.234e-12, "1.23e-10 %");
  /* 9.99996e-6 rounds to 1.00e-3 %: the decimal form, 5 places */
  expect_pct(9.99996e-6, "0.00100 %");
}

/* the places follow the rounded estimate: 0.099951 % is 0.100 (3 places), not
 * 0.1000; 0.099949 % stays 0.0999 */
static void test_rounding_edges(void **state) {
  (void)state;
  expect_pct(0.00099951, "0.100 %");
  expect_pct(0.00099949, "0.0999 %");
  /* 100 * 0.0009995 is the double just below 0.09995: it rounds down */
  expect_pct(0.0009995, "0.0999 %");
  char b[64];
  rc_pct_number(0.0007, b, sizeof b);
  assert_string_equal(b, "0.0700");
}

/* above 50 % the places of the complement: 3999 of 4000 engaged is 99.9750 %
 * beside the 0.0250 % that failed, not a rounded 100 % */
static void test_above_half(void **state) {
  (void)state;
  expect_pct(3999.0 / 4000.0, "99.9750 %");
  expect_pct(1.0 / 4000.0, "0.0250 %");
  expect_pct(0.625, "62.5 %");
  expect_pct(0.95, "95.00 %");
  expect_pct(0.99951, "99.9510 %");
  /* 1 - 3e-9: the complement 3.00e-7 % needs 9 places (0.000000300), the most
   * there are: beyond, the rate reads 100 with 9 zeros */
  expect_pct(1.0 - 3e-9, "99.999999700 %");
  expect_pct(1.0 - 1e-13, "100.000000000 %");
}

static void expect_ci(double rate, double lo, double hi, const char *e, const char *l,
                      const char *h) {
  rc_pct_text t = rc_pct_interval(rate, lo, hi);
  assert_string_equal(t.est, e);
  assert_string_equal(t.lo, l);
  assert_string_equal(t.hi, h);
}

/* the bounds at the estimate's decimal place */
static void test_intervals(void **state) {
  (void)state;
  /* 28 of 40 000: Wilson 0.048437 % .. 0.101152 % (z = 1.959964, by hand) */
  expect_ci(28.0 / 40000.0, 0.0004843731, 0.0010115197, "0.0700", "0.0484", "0.1012");
  /* 0 of 40 000: the estimate and the lower bound 0, the upper bound z^2 / (n + z^2)
   * = 0.0096027 % by itself */
  expect_ci(0.0, 0.0, 0.0000960272, "0", "0", "0.00960");
  /* a 0 lower bound under a nonzero estimate */
  expect_ci(1.0 / 40000.0, 0.0, 0.000141, "0.00250", "0", "0.01410");
  /* 12.5 %: one place, but a lower bound of 0.03 % does not read as 0.0 */
  expect_ci(0.125, 0.0003, 0.401, "12.5", "0.03", "40.1");
  /* 40 000 of 40 000: the lower bound 99.9904 % does not read as 100 */
  expect_ci(1.0, 0.999904, 1.0, "100", "99.99", "100");
  /* rare events: each number in exponent form by itself */
  expect_ci(3e-9, 1.2e-9, 2e-8, "3.00e-7", "1.20e-7", "2.00e-6");
  /* the rounding edge: 0.100 has 3 places, the bounds too */
  expect_ci(0.00099951, 0.0009, 0.00111, "0.100", "0.090", "0.111");
  /* not finite: dashes */
  expect_ci(NAN, NAN, NAN, "\xe2\x80\x93", "\xe2\x80\x93", "\xe2\x80\x93");
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_estimates),
      cmocka_unit_test(test_rare),
      cmocka_unit_test(test_rounding_edges),
      cmocka_unit_test(test_above_half),
      cmocka_unit_test(test_intervals),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

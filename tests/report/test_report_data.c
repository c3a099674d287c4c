/* test_report_data.c - the numbers of a sweep's report page that are figured in
 * report/rc_report_data.c rather than read from the summary: the chi-square test
 * of one failure rate over bins, and the failure outcomes that occur. The page
 * as a whole is tested through rc_report_write in test_report.c. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "report/rc_report_data.h"
#include "util/rc_test.h"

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

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_chi2_two_bins),
      cmocka_unit_test(test_chi2_degenerate),
      cmocka_unit_test(test_failing),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

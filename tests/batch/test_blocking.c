/* test_blocking.c - the blocking-assumption warning (batch/rc_blocking.c), its
 * line in the text summary (rc_summary_print) and its object in the JSON
 * summary's "warnings" (rc_summary_json) */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "batch/rc_blocking.h"
#include "batch/rc_summary.h"
#include "util/rc_test.h"

/* Table 2's ring: T_c = mu_c F R_c / sin(alpha_c) against T_I: the factor is < 1
 * for every sample (max < 1), for a part (min < 1 <= max), or for none */
static void test_classify(void **state) {
  (void)state;
  assert_int_equal(rc_blocking_classify(4000, 0.5534, 0.6916), RC_BLOCKING_ALL);
  assert_int_equal(rc_blocking_classify(10, 0.8, 1.2), RC_BLOCKING_SOME);
  assert_int_equal(rc_blocking_classify(10, 1.0, 1.2), RC_BLOCKING_OK);
  assert_int_equal(rc_blocking_classify(10, 0.99, 1.0), RC_BLOCKING_SOME);
  /* undefined everywhere (no P2 step with F > 0): nothing to say */
  assert_int_equal(rc_blocking_classify(0, NAN, NAN), RC_BLOCKING_OK);
  assert_int_equal(rc_blocking_classify(5, NAN, NAN), RC_BLOCKING_OK);
}

/* the warning only when blocking is assumed (enforce_blocking: true) */
static void test_warning(void **state) {
  (void)state;
  char buf[400];
  /* T_c = 0.09 * 560 N * 0.041 m / sin 8 deg = 14.85 N m against T_I = 23.85 N m */
  double bs = 0.09 * 560.0 * 0.041 / sin(8.0 * acos(-1.0) / 180.0) / 23.85;
  assert_close(bs, 0.6225, 5e-4);
  const char *w = rc_blocking_warning(true, 1, bs, bs, buf, sizeof buf);
  assert_non_null(w);
  assert_non_null(strstr(w, "T_c/T_I = 0.6225 < 1 in this run:"));
  assert_non_null(strstr(w, "enforce_blocking: true"));
  assert_non_null(strstr(w, "EARLY_UNBLOCK"));
  assert_non_null(strstr(w, "docs/model.md"));
  assert_null(strchr(w, '\n'));
  w = rc_blocking_warning(true, 20, 0.8, 1.3, buf, sizeof buf);
  assert_non_null(w);
  assert_non_null(strstr(w, "in some of 20 samples (0.8 .. 1.3)"));
  /* not assumed: a sample that could not block ends EARLY_UNBLOCK, no warning */
  assert_null(rc_blocking_warning(false, 20, 0.8, 1.3, buf, sizeof buf));
  /* the ring blocks everywhere */
  assert_null(rc_blocking_warning(true, 20, 1.1, 1.3, buf, sizeof buf));
}

/* rare and cycle: the same builder, worded for what each reports; the sweep's
 * text unchanged by it; a study of one run says "the one run of the levels",
 * not sim's "in this run" */
static void test_warning_of(void **state) {
  (void)state;
  char a[512], b[512];
  assert_string_equal(rc_blocking_warning(true, 4000, 0.5534, 0.6916, a, sizeof a),
                      rc_blocking_warning_of(RC_BLOCKING_SWEEP, true, 4000, 0.5534, 0.6916, b,
                                             sizeof b));
  assert_null(strstr(a, "ring that holds"));
  const char *w = rc_blocking_warning_of(RC_BLOCKING_RARE, true, 2800, 0.5534, 0.6904, a, sizeof a);
  assert_non_null(w);
  assert_non_null(strstr(w, "warning: blocking_safety T_c/T_I < 1 in all 2800 runs of the levels "
                            "(0.5534 .. 0.6904): there the ring cannot block"));
  assert_non_null(strstr(w, "; p above is the failure probability of a ring that holds"));
  assert_non_null(strstr(w, "docs/model.md"));
  w = rc_blocking_warning_of(RC_BLOCKING_CYCLE, true, 38383, 0.5598, 1.2, a, sizeof a);
  assert_non_null(strstr(w, "< 1 in some of 38383 events (0.5598 .. 1.2)"));
  assert_non_null(strstr(w, "failures per event and per 1000 km above"));
  w = rc_blocking_warning_of(RC_BLOCKING_RARE, true, 1, 0.6, 0.6, a, sizeof a);
  assert_non_null(strstr(w, "T_c/T_I = 0.6 < 1 in the one run of the levels: "));
  assert_null(rc_blocking_warning_of(RC_BLOCKING_CYCLE, false, 10, 0.6, 0.7, a, sizeof a));
  assert_null(rc_blocking_warning_of(RC_BLOCKING_RARE, true, 0, NAN, NAN, a, sizeof a));
  /* the JSON object: kind, all, n, and the message without "warning: " */
  char json[1024];
  FILE *f = fmemopen(json, sizeof json, "w");
  assert_non_null(f);
  assert_true(rc_blocking_json_of(RC_BLOCKING_CYCLE, true, 5, 0.5, 0.75, f));
  fclose(f);
  assert_non_null(strstr(json, "{\"kind\": \"blocking_assumption\", \"samples\": \"all\", "
                               "\"n\": 5, \"samples_below_1\": 5, \"min\": 0.5, \"max\": 0.75, "));
  assert_non_null(strstr(json, "\"message\": \"blocking_safety T_c/T_I < 1 in all 5 events"));
}

/* the range: NaN skipped, min and max, joins of disjoint parts equal the whole */
static void test_range(void **state) {
  (void)state;
  const double v[6] = {0.62, NAN, 0.58, 0.69, 1.3, 0.6};
  rc_blocking_range all = rc_blocking_range_empty(), p = rc_blocking_range_empty(),
                    q = rc_blocking_range_empty(), none = rc_blocking_range_empty();
  assert_int_equal(all.n, 0);
  assert_true(isnan(all.min) && isnan(all.max));
  for (int i = 0; i < 6; i++) rc_blocking_range_add(&all, v[i]);
  for (int i = 0; i < 3; i++) rc_blocking_range_add(&p, v[i]);
  for (int i = 3; i < 6; i++) rc_blocking_range_add(&q, v[i]);
  assert_int_equal(all.n, 5);
  assert_true(all.min == 0.58 && all.max == 1.3);
  rc_blocking_range_join(&p, &none);
  rc_blocking_range_join(&none, &p);
  assert_true(none.n == p.n && none.min == p.min && none.max == p.max);
  rc_blocking_range_join(&p, &q);
  assert_true(p.n == all.n && p.min == all.min && p.max == all.max);
  /* a stored dump's key, not a longer one that begins with it */
  assert_true(rc_blocking_enforced("synchronizer:\n  enforce_blocking: true\n"));
  assert_false(rc_blocking_enforced("synchronizer:\n  enforce_blocking: false\n"));
  assert_false(rc_blocking_enforced("  enforce_blocking_x: true\n"));
  assert_false(rc_blocking_enforced(NULL));
}

/* a summary of 4 engaged samples whose blocking_safety statistics are set
 * by the test; *k is that metric's index */
static rc_summary *four_engaged(int *k) {
  rc_summary *s = calloc(1, sizeof *s);
  assert_non_null(s);
  s->n = s->simulated = 4;
  s->count[RC_OUTCOME_ENGAGED] = 4;
  *k = -1;
  for (int i = 0; i < RC_METRIC_COUNT; i++)
    if (strcmp(rc_metric_names[i], "blocking_safety") == 0) *k = i;
  assert_true(*k >= 0);
  s->metric[*k].n = 4;
  return s;
}

/* the summary prints the warning right under the block-out rate, once */
static void test_summary_line(void **state) {
  (void)state;
  int k;
  rc_summary *s = four_engaged(&k);
  s->metric[k].min = 0.61;
  s->metric[k].max = 0.63;
  for (int pass = 0; pass < 2; pass++) {
    s->enforce_blocking = pass == 0;
    char *text = NULL;
    size_t len = 0;
    FILE *m = open_memstream(&text, &len);
    assert_non_null(m);
    rc_summary_print(s, m);
    assert_int_equal(fclose(m), 0);
    const char *line = strstr(text, "warning: blocking_safety");
    if (pass == 0) {
      assert_non_null(line);
      assert_null(strstr(line + 1, "warning: blocking_safety"));
      const char *bo = strstr(text, "block-out rate");
      assert_non_null(bo);
      assert_true(strchr(bo, '\n') + 1 == line);
    } else {
      assert_null(line);
    }
    free(text);
  }
  free(s);
}

/* the JSON summary carries the same warning as an object of "warnings"; none
 * when blocking is not assumed or the ring blocks everywhere ([]) */
static void test_summary_json(void **state) {
  (void)state;
  int k;
  rc_summary *s = four_engaged(&k);
  const struct {
    bool enforce;
    double min, max;
    const char *want;
  } cases[] = {
      {true, 0.625, 0.6875,
       "\"warnings\": [{\"kind\": \"blocking_assumption\", \"samples\": \"all\", \"n\": 4, "
       "\"samples_below_1\": 4, \"min\": 0.625, \"max\": 0.6875, \"message\": \"blocking_safety "
       "T_c/T_I < 1 in all 4 samples (0.625 .. 0.6875): there the ring cannot block"},
      {true, 0.75, 1.25,
       "\"warnings\": [{\"kind\": \"blocking_assumption\", \"samples\": \"some\", \"n\": 4, "
       "\"min\": 0.75, \"max\": 1.25, \"message\": \"blocking_safety T_c/T_I < 1 in some of 4"},
      {false, 0.625, 0.6875, "\"warnings\": [], "},
      {true, 1.1, 1.3, "\"warnings\": [], "},
  };
  for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
    s->enforce_blocking = cases[c].enforce;
    s->metric[k].min = cases[c].min;
    s->metric[k].max = cases[c].max;
    char *text = NULL;
    size_t len = 0;
    FILE *m = open_memstream(&text, &len);
    assert_non_null(m);
    rc_summary_json(s, m);
    assert_int_equal(fclose(m), 0);
    const char *w = strstr(text, "\"warnings\": [");
    assert_non_null(w);
    if (strncmp(w, cases[c].want, strlen(cases[c].want)) != 0)
      fail_msg("case %zu: %.300s", c, w);
    /* right after the block-out interval, and once */
    assert_non_null(strstr(text, "\"blockout_ci\": ["));
    assert_true(strstr(text, "\"blockout_ci\": [") < w);
    assert_null(strstr(w + 1, "\"warnings\""));
    assert_null(strstr(text, "warning: "));
    free(text);
  }
  free(s);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_classify),
      cmocka_unit_test(test_warning),
      cmocka_unit_test(test_warning_of), cmocka_unit_test(test_range),
      cmocka_unit_test(test_summary_line),
      cmocka_unit_test(test_summary_json),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

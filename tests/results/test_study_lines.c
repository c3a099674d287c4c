/* test_study_lines.c - the study lines of a stored parameter dump
 * (results/rc_study_lines.c): each line's value as written, "" when missing,
 * the parameters' length up to the first study line (by hand-counted bytes),
 * and a parameter line whose value holds a prefix is no study line. */
#include <string.h>

#include "results/rc_study_lines.h"
#include "util/rc_test.h"

/* a dump as batch/rc_sweep.c stores one: two parameters, then both study lines */
static const char dump[] = "a.b: 1\n"              /* 7 bytes */
                           "c.d: failures: x\n"    /* 17 bytes: a value, no study line */
                           "failures: BLOCKOUT,SYNC_FAIL\n"
                           "strata: 4 neyman 10,20,30,40\n";

static void test_values(void **state) {
  (void)state;
  char out[64];
  assert_true(rc_study_line(dump, RC_STUDY_FAILURES, out, sizeof out));
  assert_string_equal(out, "BLOCKOUT,SYNC_FAIL");
  assert_true(rc_study_line(dump, RC_STUDY_STRATA, out, sizeof out));
  assert_string_equal(out, "4 neyman 10,20,30,40");
  /* clipped to the buffer */
  char small[5];
  assert_true(rc_study_line(dump, RC_STUDY_STRATA, small, sizeof small));
  assert_string_equal(small, "4 ne");
  /* missing: "" and false; a prefix without a value is no line */
  strcpy(out, "junk");
  assert_false(rc_study_line("a.b: 1\nstrata: \n", RC_STUDY_STRATA, out, sizeof out));
  assert_string_equal(out, "");
  assert_false(rc_study_line("a.b: 1\n", RC_STUDY_FAILURES, out, sizeof out));
  assert_false(rc_study_line(NULL, RC_STUDY_FAILURES, out, sizeof out));
  assert_string_equal(out, "");
  /* the last line without its newline */
  assert_true(rc_study_line("a.b: 1\nstrata: 3", RC_STUDY_STRATA, out, sizeof out));
  assert_string_equal(out, "3");
}

static void test_params_len(void **state) {
  (void)state;
  /* 7 + 17 bytes of parameters: the value "failures: x" is a parameter's */
  assert_int_equal(rc_study_params_len(dump), 24);
  assert_int_equal(rc_study_params_len("a.b: 1\nc.d: 2\n"), 14);
  assert_int_equal(rc_study_params_len("strata: 2\n"), 0);
  assert_int_equal(rc_study_params_len("a.b: 1\nstrata: 2\nfailures: BLOCKOUT\n"), 7);
  assert_int_equal(rc_study_params_len(""), 0);
  assert_int_equal(rc_study_params_len(NULL), 0);
}

static void test_line_key(void **state) {
  (void)state;
  assert_int_equal(rc_study_line_key("failures: A", 11), RC_STUDY_FAILURES);
  assert_int_equal(rc_study_line_key("strata: 8", 9), RC_STUDY_STRATA);
  assert_int_equal(rc_study_line_key("strata: ", 8), -1);
  assert_int_equal(rc_study_line_key("stratax: 8", 10), -1);
  /* only len characters are the line */
  assert_int_equal(rc_study_line_key("strata: 8", 7), -1);
  assert_string_equal(rc_study_prefix[RC_STUDY_FAILURES], "failures: ");
  assert_string_equal(rc_study_prefix[RC_STUDY_STRATA], "strata: ");
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_values),
      cmocka_unit_test(test_params_len),
      cmocka_unit_test(test_line_key),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

/* test_status.c - status names, exit codes and the one diagnostic setter. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>

#include <cmocka.h>

#include "core/rc_status.h"

/* every status of the list has its own text; an unknown code says so */
static void test_status_names(void **state) {
  (void)state;
#define RC_NAME_CHECK_(name, value, text) assert_string_equal(rc_status_name(RC_##name), text);
  RC_STATUS_LIST(RC_NAME_CHECK_)
#undef RC_NAME_CHECK_
  assert_string_equal(rc_status_name((rc_status)-99), "unknown status");
}

/* 0 ok, 1 internal failures (memory, internal), 2 every input error */
static void test_exit_codes(void **state) {
  (void)state;
  assert_int_equal(rc_status_exit_code(RC_OK), 0);
  assert_int_equal(rc_status_exit_code(RC_ERR_NOMEM), 1);
  assert_int_equal(rc_status_exit_code(RC_ERR_INTERNAL), 1);
  const rc_status input[] = {RC_ERR_IO,    RC_ERR_SYNTAX,   RC_ERR_KEY,      RC_ERR_MISSING,
                             RC_ERR_VALUE, RC_ERR_UNIT,     RC_ERR_RANGE,    RC_ERR_GEOMETRY,
                             RC_ERR_GEAR,  RC_ERR_USAGE};
  for (size_t i = 0; i < sizeof input / sizeof input[0]; i++)
    assert_int_equal(rc_status_exit_code(input[i]), 2);
}

/* the message is formatted into the diagnostic, truncated to its size, and a
 * NULL diagnostic only passes the status through */
static void test_diag_fail(void **state) {
  (void)state;
  rc_diag d = {{0}};
  assert_int_equal(rc_diag_fail(&d, RC_ERR_RANGE, "%s: %d out of range", "solver.dt", 7),
                   RC_ERR_RANGE);
  assert_string_equal(d.msg, "solver.dt: 7 out of range");
  char long_text[2000];
  memset(long_text, 'x', sizeof long_text - 1);
  long_text[sizeof long_text - 1] = '\0';
  assert_int_equal(rc_diag_fail(&d, RC_ERR_IO, "%s", long_text), RC_ERR_IO);
  assert_int_equal(strlen(d.msg), sizeof d.msg - 1);
  assert_int_equal(rc_diag_fail(NULL, RC_ERR_KEY, "ignored %d", 1), RC_ERR_KEY);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_status_names),
      cmocka_unit_test(test_exit_codes),
      cmocka_unit_test(test_diag_fail),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

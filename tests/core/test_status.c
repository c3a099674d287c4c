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
  assert_int_equal(rc_status_exit_code(RC_ERR_WRITE), 1);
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

/* a message too long for the diagnostic (a 4 kB path) keeps its cause whole:
 * the path is shortened in the middle, its start and end kept */
static void test_diag_long_path(void **state) {
  (void)state;
  static char path[4001];
  for (int i = 0; i < 4000; i++) path[i] = i % 50 == 0 ? '/' : (char)('a' + i % 26);
  path[4000] = '\0';
  rc_diag d = {{0}};
  rc_diag_fail(&d, RC_ERR_WRITE, "cannot write %s: %s (and %s again)", path,
               "No space left on device", path);
  size_t n = strlen(d.msg);
  assert_true(n < sizeof d.msg);
  assert_true(n > sizeof d.msg - 64); /* shortened no more than needed */
  assert_non_null(strstr(d.msg, ": No space left on device (and "));
  assert_int_equal(d.msg[n - 1], ')');
  assert_int_equal(strncmp(d.msg, "cannot write /bcdefghij", 23), 0);
  assert_non_null(strstr(d.msg, "..."));
  /* both copies keep the path's end */
  const char *end = path + 4000 - 6;
  const char *first = strstr(d.msg, end);
  assert_non_null(first);
  assert_non_null(strstr(first + 1, end));
  /* one long word is shortened to just the size */
  static char word[3000];
  memset(word, 'x', sizeof word - 1);
  rc_diag_fail(&d, RC_ERR_IO, "%s", word);
  assert_int_equal(strlen(d.msg), sizeof d.msg - 1);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_status_names),
      cmocka_unit_test(test_exit_codes),
      cmocka_unit_test(test_diag_fail),
      cmocka_unit_test(test_diag_long_path),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

/* test_json.c - the one JSON writer (results/rc_json.c): numbers that read back
 * exactly, null for what is not finite, escaped strings, one run's result with
 * the SPEC keys in order. */
#include <stdlib.h>
#include <string.h>

#include "results/rc_json.h"
#include "util/rc_test.h"

#define RC_COUNT_(name, unit, help) +1
static const int rc_n_metrics = 0 RC_RESULT_METRICS(RC_COUNT_);
#undef RC_COUNT_

static char *buf;
static size_t len;

static FILE *open_buf(void) {
  FILE *f = open_memstream(&buf, &len);
  assert_non_null(f);
  return f;
}

static void test_number(void **state) {
  (void)state;
  FILE *f = open_buf();
  rc_json_number(f, 0.1);
  fputc(' ', f);
  rc_json_number(f, 40.0);
  fputc(' ', f);
  rc_json_number(f, -1.5e-300);
  fputc(' ', f);
  rc_json_number(f, NAN);
  fputc(' ', f);
  rc_json_number(f, INFINITY);
  fclose(f);
  assert_string_equal(buf, "0.10000000000000001 40 -1.5000000000000001e-300 null null");
  /* the first number reads back as the same double */
  assert_true(strtod(buf, NULL) == 0.1);
  free(buf);
}

static void test_string(void **state) {
  (void)state;
  FILE *f = open_buf();
  rc_json_string(f, "a\"b\\c\n\x01 \xc2\xb1");
  fclose(f);
  assert_string_equal(buf, "\"a\\\"b\\\\c\\u000a\\u0001 \xc2\xb1\"");
  free(buf);
}

static void test_result(void **state) {
  (void)state;
  rc_result r;
  memset(&r, 0, sizeof r);
  r.outcome = RC_OUTCOME_BLOCKOUT;
  r.t_engage = NAN;
  FILE *f = open_buf();
  rc_json_result(f, &r);
  fclose(f);
  assert_true(strncmp(buf, "{\"outcome\": \"BLOCKOUT\", ", 24) == 0);
  assert_non_null(strstr(buf, "\"t_engage\": null"));
  assert_string_equal(buf + strlen(buf) - 2, "}\n");
  /* one key per metric */
  int keys = 0;
  for (const char *c = buf; (c = strstr(c, "\": ")); c++) keys++;
  assert_int_equal(keys, 1 + rc_n_metrics);
  free(buf);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_number),
      cmocka_unit_test(test_string),
      cmocka_unit_test(test_result),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

/* test_json.c - the one JSON writer (results/rc_json.c): numbers that read back
 * exactly, null for what is not finite, escaped strings, one run's result with
 * the SPEC keys in order. */
#include <math.h>
#include <stdbool.h>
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

/* the shortest decimal that reads back to the same double */
static void test_fmt_shortest(void **state) {
  (void)state;
  char b[40];
  rc_fmt_shortest(b, sizeof b, 0.8);
  assert_string_equal(b, "0.8");
  rc_fmt_shortest(b, sizeof b, 0.1 + 0.2); /* not 0.3: the next double up */
  assert_string_equal(b, "0.30000000000000004");
  rc_fmt_shortest(b, sizeof b, 250.0);
  assert_string_equal(b, "250");
  rc_fmt_shortest(b, sizeof b, -1.5e-7);
  assert_string_equal(b, "-1.5e-07");
  rc_fmt_shortest(b, sizeof b, 0.00025);
  assert_string_equal(b, "0.00025");
  rc_fmt_shortest(b, sizeof b, 1.0 / 3);
  assert_string_equal(b, "0.3333333333333333"); /* 16 digits suffice */
  const double vals[] = {5e-324, 1.7976931348623157e308, 12345.678901234567, 1.0 / 1024 / 3,
                         -0.0123456789, 100.0 + 290.0 / 3};
  for (size_t i = 0; i < sizeof vals / sizeof vals[0]; i++) {
    rc_fmt_shortest(b, sizeof b, vals[i]);
    double back = strtod(b, NULL);
    assert_memory_equal(&back, &vals[i], sizeof back);
    /* one digit less does not read back */
    char shorter[400];
    int digits = 0;
    bool lead = true; /* significant digits: leading zeros do not count */
    for (const char *c = b; *c && *c != 'e'; c++) {
      if (*c >= '1' && *c <= '9') lead = false;
      digits += !lead && *c >= '0' && *c <= '9';
    }
    snprintf(shorter, sizeof shorter, "%.*g", digits - 1 > 0 ? digits - 1 : 1, vals[i]);
    if (digits > 1) assert_true(strtod(shorter, NULL) != vals[i]);
  }
  rc_fmt_shortest(b, sizeof b, NAN);
  assert_string_equal(b, "nan");
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_fmt_shortest),
      cmocka_unit_test(test_number),
      cmocka_unit_test(test_string),
      cmocka_unit_test(test_result),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

/* test_path.c - file names relative to the naming file, lexically normalized
 * (params/rc_path.c): "dir/..", "./" and "//" collapse, leading ".." stay. */
#include <string.h>

#include "params/rc_path.h"
#include "util/rc_test.h"

/* a name beside a file without a directory: the name alone, normalized */
static void expect_norm(const char *in, const char *want) {
  char b[256];
  assert_true(rc_path_relative("x.yaml", in, b, sizeof b));
  assert_string_equal(b, want);
}

static void test_normalize(void **state) {
  (void)state;
  expect_norm("params/scenarios/../cycles/wltc.csv", "params/cycles/wltc.csv");
  expect_norm("./params/./cycles//wltc.csv", "params/cycles/wltc.csv");
  expect_norm("a/b/../../c", "c");
  expect_norm("a/../..", "..");
  expect_norm("../../x/../y", "../../y");
  expect_norm("a/..", ".");
  expect_norm("./", ".");
  expect_norm("/..", "/");
  expect_norm("/a/../../b", "/b");
  expect_norm("/", "/");
  expect_norm("dir/", "dir");
  /* lexical: a name like "..x" is an ordinary component */
  expect_norm("a/..x/../b", "a/b");
}

static void test_relative(void **state) {
  (void)state;
  char b[256];
  assert_true(rc_path_relative("params/scenarios/wltc.yaml", "../cycles/wltc.csv", b, sizeof b));
  assert_string_equal(b, "params/cycles/wltc.csv");
  assert_true(rc_path_relative("./params/thesis.yaml", "./scenarios/x.yaml", b, sizeof b));
  assert_string_equal(b, "params/scenarios/x.yaml");
  /* an absolute name alone; a file without a directory: the name alone */
  assert_true(rc_path_relative("params/x.yaml", "/tmp/../srv/y.csv", b, sizeof b));
  assert_string_equal(b, "/srv/y.csv");
  assert_true(rc_path_relative("x.yaml", "../y.yaml", b, sizeof b));
  assert_string_equal(b, "../y.yaml");
  /* too long: false, out still a terminated string */
  char small[8];
  assert_false(rc_path_relative("params/scenarios/x.yaml", "../cycles/wltc.csv", small,
                                sizeof small));
  assert_true(strlen(small) < sizeof small);
  char exact[7];
  assert_true(rc_path_relative("x.yaml", "a/../abcdef", exact, sizeof exact));
  assert_string_equal(exact, "abcdef");
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_normalize),
      cmocka_unit_test(test_relative),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

/* test_html.c - the report page's small helpers (report/rc_html.c): escaped
 * text, display units and their scales, four-digit numbers (and the tables' four
 * significant digits), a section's figure,
 * the page frame. */
#include <stdlib.h>
#include <string.h>

#include "report/rc_html.h"
#include "util/rc_test.h"

/* what fn writes, as a string (malloc'ed) */
static char *written(void (*fn)(FILE *, const char *), const char *arg) {
  char *buf = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&buf, &len);
  assert_non_null(f);
  fn(f, arg);
  fclose(f);
  return buf;
}

static void test_text(void **state) {
  (void)state;
  char *t = written(rc_html_text, "a<b & \"c\" 'd'>\n\te\x01\x1f!");
  assert_string_equal(t, "a&lt;b &amp; &quot;c&quot; &#39;d&#39;&gt;\n\te!");
  free(t);
  t = written(rc_html_text, NULL);
  assert_string_equal(t, "");
  free(t);
}

static void printf_of(FILE *f, const char *arg) { rc_html_printf(f, "%s = %d <%s>", arg, 42, "mm"); }

static void test_printf(void **state) {
  (void)state;
  char *t = written(printf_of, "x&y");
  assert_string_equal(t, "x&amp;y = 42 &lt;mm&gt;");
  free(t);
}

static void figure_of(FILE *f, const char *arg) { rc_html_figure(f, "cycle_pairs", arg); }

/* a section's plot: the PNG with the caption escaped as alt text and caption, and
 * the links to its SVG, data and script under the same name */
static void test_figure(void **state) {
  (void)state;
  char *t = written(figure_of, "rate & <interval>");
  assert_string_equal(t, "<figure><img src=\"cycle_pairs.png\" alt=\"rate &amp; &lt;interval&gt;\">"
                         "<figcaption>rate &amp; &lt;interval&gt; (<a href=\"cycle_pairs.svg\">svg</a>, "
                         "<a href=\"cycle_pairs.dat\">data</a>, <a href=\"cycle_pairs.gp\">script</a>)"
                         "</figcaption></figure>\n");
  free(t);
}

static void test_units(void **state) {
  (void)state;
  double k;
  assert_string_equal(rc_unit_shown("s", 0, &k), "ms");
  assert_true(k == 1e3);
  assert_string_equal(rc_unit_shown("m/s", 0, &k), "mm/s");
  assert_true(k == 1e3);
  /* metrics keep m; inputs show mm, rpm, bar */
  assert_string_equal(rc_unit_shown("m", 0, &k), "m");
  assert_true(k == 1.0);
  assert_string_equal(rc_unit_shown("m", 1, &k), "mm");
  assert_true(k == 1e3);
  assert_string_equal(rc_unit_shown("rad/s", 1, &k), "rpm");
  assert_close(k * 2 * 3.14159265358979323846, 60.0, 1e-12); /* 1 rev/s = 60 rpm */
  assert_string_equal(rc_unit_shown("Pa", 1, &k), "bar");
  assert_true(k == 1e-5);
  assert_string_equal(rc_unit_shown("kg m^2", 0, &k), "kg m\xc2\xb2");
  assert_string_equal(rc_unit_shown("N", 1, &k), "N");
  assert_true(k == 1.0);
  assert_string_equal(rc_unit_shown(NULL, 0, &k), "");
}

static void test_numbers(void **state) {
  (void)state;
  char b[48];
  rc_fmt_num(b, sizeof b, 0.123456);
  assert_string_equal(b, "0.1235");
  rc_fmt_num(b, sizeof b, 123456.0);
  assert_string_equal(b, "1.235e+05");
  rc_fmt_num(b, sizeof b, -0.0);
  assert_string_equal(b, "0");
  rc_fmt_num(b, sizeof b, NAN);
  assert_string_equal(b, "\xe2\x80\x93");
  rc_fmt_num(b, sizeof b, -INFINITY);
  assert_string_equal(b, "\xe2\x80\x93");
}

/* the tables' numbers: four significant digits with their trailing zeros, fixed
 * notation from 0.001 to 10^6, rounding noise below `zero` and -0 as "0" */
static void test_sig(void **state) {
  (void)state;
  static const struct {
    double v, zero;
    const char *want;
  } c[] = {
      {8.0, 0, "8.000"},        {284.0, 0, "284.0"},     {0.792345, 0, "0.7923"},
      {16.37, 0, "16.37"},      {13800.4, 0, "13800"},   {83580.0, 0, "83580"},
      {9.99996, 0, "10.00"},    {999.96, 0, "1000"},     {-3.14159, 0, "-3.142"},
      {0.001, 0, "0.001000"},   {1e-5, 0, "1.000e-05"},  {2.5e6, 0, "2.500e+06"},
      {-0.0, 0, "0"},           {0.0, 0, "0"},           {6.594e-13, 1.637e-8, "0"},
      {-6.594e-13, 1.637e-8, "0"}, {0.5, 1e-9, "0.5000"},
  };
  char b[48];
  for (size_t k = 0; k < sizeof c / sizeof c[0]; k++) {
    rc_fmt_sig(b, sizeof b, c[k].v, c[k].zero);
    if (strcmp(b, c[k].want) != 0) fail_msg("%.17g: \"%s\", want \"%s\"", c[k].v, b, c[k].want);
  }
  rc_fmt_sig(b, sizeof b, NAN, 0);
  assert_string_equal(b, "\xe2\x80\x93");
  rc_fmt_sig(b, sizeof b, INFINITY, 0);
  assert_string_equal(b, "\xe2\x80\x93");
}

static void frame_of(FILE *f, const char *title) {
  rc_html_begin(f, title);
  fputs("<p>body</p>\n", f);
  rc_html_end(f);
}

/* a whole page: doctype, escaped title, inline style, no script or remote resource */
static void test_frame(void **state) {
  (void)state;
  char *t = written(frame_of, "Block-out <report>");
  assert_true(strncmp(t, "<!DOCTYPE html>\n", 16) == 0);
  assert_non_null(strstr(t, "<title>Block-out &lt;report&gt;</title>"));
  assert_non_null(strstr(t, "<style>"));
  assert_null(strstr(t, "<script"));
  assert_null(strstr(t, "http"));
  const char *body = strstr(t, "<p>body</p>");
  assert_non_null(body);
  assert_string_equal(body, "<p>body</p>\n</main>\n</body>\n</html>\n");
  free(t);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_text),   cmocka_unit_test(test_printf), cmocka_unit_test(test_figure), cmocka_unit_test(test_units),
      cmocka_unit_test(test_numbers),
      cmocka_unit_test(test_sig), cmocka_unit_test(test_frame),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

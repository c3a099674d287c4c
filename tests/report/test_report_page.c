/* test_report_page.c - the parts of the report page that the sweep and tune
 * sections share (report/rc_report_page.c): rates as the page prints them,
 * exact short numbers, table cells, and figures only for plots made. */
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "report/rc_report_page.h"
#include "util/rc_test.h"

static void test_format_rate(void **state) {
  (void)state;
  char b[64], lo[64], hi[64];
  /* the page prints rates as every command does: 3 significant digits */
  rc_report_format_rate(0.3875, b, sizeof b);
  assert_string_equal(b, "38.8 %");
  rc_report_format_rate(0.0, b, sizeof b);
  assert_string_equal(b, "0 %");
  rc_report_format_rate(1.0, b, sizeof b);
  assert_string_equal(b, "100 %");
  rc_report_format_rate(0.000123, b, sizeof b);
  assert_string_equal(b, "0.0123 %");
  rc_report_format_rate(0.005, b, sizeof b);
  assert_string_equal(b, "0.500 %");
  rc_report_format_rate(NAN, b, sizeof b);
  assert_string_equal(b, "\xe2\x80\x93");
  /* the bounds at the rate's decimal place, each with its unit; a dash alone */
  rc_report_format_ci(0.0007, 0.0004843731, 0.0010115197, lo, hi, sizeof lo);
  assert_string_equal(lo, "0.0484 %");
  assert_string_equal(hi, "0.1012 %");
  rc_report_format_ci(0.0, 0.0, 0.0000960272, lo, hi, sizeof lo);
  assert_string_equal(lo, "0 %");
  assert_string_equal(hi, "0.00960 %");
  rc_report_format_ci(0.1, NAN, 0.2, lo, hi, sizeof lo);
  assert_string_equal(lo, "\xe2\x80\x93");
  assert_string_equal(hi, "20.0 %");
}

/* the shortest of %.15g .. %.17g that reads back exactly */
static void test_exact(void **state) {
  (void)state;
  char b[64];
  rc_rep_exact(b, sizeof b, 0.1);
  assert_string_equal(b, "0.1");
  rc_rep_exact(b, sizeof b, 1.0 / 3.0);
  assert_string_equal(b, "0.3333333333333333");
  rc_rep_exact(b, sizeof b, 0.1 + 0.2);
  assert_string_equal(b, "0.30000000000000004");
  double v = 12345.678901234567;
  rc_rep_exact(b, sizeof b, v);
  assert_true(strtod(b, NULL) == v);
}

/* a page section into a string */
static char *capture(void (*fn)(FILE *, void *), void *user) {
  char *buf = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&buf, &len);
  assert_non_null(f);
  fn(f, user);
  fclose(f);
  return buf;
}

static void cell_of(FILE *f, void *user) { rc_rep_cell(f, *(double *)user); }

static void test_cell(void **state) {
  (void)state;
  double v = 123.456;
  char *t = capture(cell_of, &v);
  assert_string_equal(t, "<td class=\"n\">123.5</td>");
  free(t);
  v = NAN;
  t = capture(cell_of, &v);
  assert_string_equal(t, "<td class=\"n\">\xe2\x80\x93</td>");
  free(t);
}

static void figure_of(FILE *f, void *user) {
  rc_rep_ctx *c = user;
  rc_rep_figure(f, c, "blockout_vs_z", "rate <by> z", true);
  rc_rep_figure(f, c, "not_made", "nothing", false);
}

/* a figure links the plot's four files and escapes its caption; a plot not made
 * gives nothing; the list keeps at most RC_PLOT_LIST_MAX names */
static void test_figure(void **state) {
  (void)state;
  rc_plot_list l = {0};
  rc_rep_ctx c = {.plots = &l};
  assert_false(rc_rep_has_plot(&c, "blockout_vs_z"));
  rc_rep_add_plot(&c, "blockout_vs_z");
  assert_true(rc_rep_has_plot(&c, "blockout_vs_z"));
  char *t = capture(figure_of, &c);
  assert_non_null(strstr(t, "<figure class=\"wide\" id=\"fig-blockout_vs_z\">"));
  assert_non_null(strstr(t, "src=\"blockout_vs_z.png\""));
  assert_non_null(strstr(t, "href=\"blockout_vs_z.svg\""));
  assert_non_null(strstr(t, "href=\"blockout_vs_z.dat\""));
  assert_non_null(strstr(t, "href=\"blockout_vs_z.gp\""));
  assert_non_null(strstr(t, "rate &lt;by&gt; z"));
  assert_null(strstr(t, "not_made"));
  free(t);
  /* with the PNG in the report's directory, the page carries it as a data URI */
  char dir[] = "/tmp/rc_test_page_XXXXXX", png[64];
  assert_non_null(mkdtemp(dir));
  snprintf(png, sizeof png, "%s/blockout_vs_z.png", dir);
  FILE *pf = fopen(png, "wb");
  assert_non_null(pf);
  fwrite("\x89PNG\r\n\x1a\nab", 1, 10, pf); /* base64: iVBORw0KGgphYg== */
  fclose(pf);
  c.dir = dir;
  t = capture(figure_of, &c);
  assert_non_null(strstr(t, "src=\"data:image/png;base64,iVBORw0KGgphYg==\""));
  assert_non_null(strstr(t, "data-file=\"blockout_vs_z.png\""));
  free(t);
  unlink(png);
  rmdir(dir);
  for (int i = 0; i < RC_PLOT_LIST_MAX + 5; i++) rc_rep_add_plot(&c, "p");
  assert_int_equal(l.n, RC_PLOT_LIST_MAX);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_format_rate),
      cmocka_unit_test(test_exact),
      cmocka_unit_test(test_cell),
      cmocka_unit_test(test_figure),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

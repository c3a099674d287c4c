/* test_report_sobol.c - the Sobol section of `railcal report`
 * (report/rc_report_sobol.c): a saltelli sweep's report has the bar chart and
 * one table per metric, inputs sorted by ST_i; another sweep's has neither. The
 * rate cards of a saltelli sweep are of its 2N base rows (A and B) and a design
 * of N below 256 carries its warning. */
#include <stdlib.h>
#include <string.h>

#include "report/rc_plot.h"
#include "report/rc_report.h"
#include "util/rc_test.h"
#include "util/rc_shell.h"
#include "util/rc_tmpdir.h"

#define SWEEP RC_SOURCE_DIR "/params/scenarios/downshift_3_2_sweep.yaml"

static char dir[64];

#define sh(...) rc_sh(dir, __VA_ARGS__)
#define slurp(name) rc_slurp(dir, name)

static void test_saltelli_report(void **state) {
  (void)state;
  char gp[4096];
  if (!rc_gnuplot_find(gp, sizeof gp)) skip();
  assert_int_equal(sh(RC_RAILCAL_EXE " batch " SWEEP " --plan saltelli --samples 32 --quiet "
                                     "--out s.db > /dev/null"),
                   0);
  char db[128], out[128];
  snprintf(db, sizeof db, "%s/s.db", dir);
  snprintf(out, sizeof out, "%s/rep", dir);
  rc_report_result res;
  rc_diag diag = {""};
  assert_int_equal(rc_report_write(db, out, NULL, &res, &diag), RC_OK);
  char png[160];
  snprintf(png, sizeof png, "%s/rep/sobol_indices.png", dir);
  assert_true(rc_png_valid(png, NULL, NULL));
  char *html = slurp("rep/report.html");
  assert_non_null(html);
  assert_non_null(strstr(html, "<h2 id=\"sobol\">Which tolerance drives it: Sobol indices</h2>"));
  assert_non_null(strstr(html, "<h3>t_engage</h3>"));
  assert_non_null(strstr(html, "<h3>failure indicator</h3>"));
  /* v_ring moves with the detent spring alone: it heads its table */
  const char *v = strstr(html, "<h3>v_ring</h3>");
  assert_non_null(v);
  const char *first = strstr(v, "<tr><td>");
  assert_non_null(first);
  assert_true(strncmp(first, "<tr><td>synchronizer.k_spring</td><td>±15%</td>", 48) == 0);
  /* its cells are markup, not text: S_i and its interval in cells of their own (the
   * page once printed "&lt;td&gt;1.000&lt;/td&gt;..." inside the spread's row) */
  assert_non_null(strstr(first, "</td><td>±15%</td><td>1.0"));
  assert_null(strstr(html, "&lt;td"));
  assert_null(strstr(html, "&lt;p"));
  assert_null(strstr(html, "&amp;sup2;"));
  assert_null(strstr(html, "&amp;Sigma;"));
  assert_non_null(strstr(html, "&sup2; over 32 of 32 row tuples; &Sigma;S<sub>i</sub> = "));
  /* no failure among the 352 runs: the indicator does not vary */
  const char *fi = strstr(html, "<h3>failure indicator</h3>");
  assert_non_null(fi);
  assert_non_null(strstr(fi, "<p class=\"note\">No indices: the metric does not vary."));
  /* the data file: one block per metric with indices, sorted by ST (column 5) */
  char *dat = slurp("rep/sobol_indices.dat");
  assert_non_null(strstr(dat, "# t_engage: input position, S, S_lo, S_hi, ST"));
  /* the ticks name the input only (the spread is the second string: the table
   * beside the figure shows it), so the margins hold the rotated labels (20 degrees,
   * font 10: the first reaches ~0.5 of its length in characters left of its tick,
   * the longest ~0.18 of it in lines down) and every panel keeps a plot area */
  assert_non_null(strstr(dat, "\"synchronizer.k_spring\" \"±15%\"\n"));
  size_t first_len = 0, longest = 0;
  for (char *line = dat; line && *line; line = strchr(line, '\n') ? strchr(line, '\n') + 1 : NULL) {
    if (*line == '#' || *line == '\n') continue;
    char *q0 = strchr(line, '"'), *end = strchr(line, '\n');
    if (!q0 || (end && q0 > end)) continue;
    char *q1 = strchr(q0 + 1, '"');
    assert_non_null(q1);
    size_t len = (size_t)(q1 - q0 - 1);
    if (atoi(line) == 0 && len > first_len) first_len = len;
    if (len > longest) longest = len;
  }
  assert_true(first_len >= 13 && longest <= 24); /* scenario.w_cc .. synchronizer.mu_solid */
  char *script = slurp("rep/sobol_indices.gp");
  assert_non_null(script);
  const char *lm = strstr(script, "set lmargin "), *bm = strstr(script, "set bmargin ");
  const char *sz = strstr(script, "pngcairo size "), *lay = strstr(script, "layout ");
  assert_non_null(lm);
  assert_non_null(bm);
  assert_non_null(sz);
  assert_non_null(lay);
  assert_true(2 * atoi(lm + 12) >= (int)first_len);
  assert_true(100 * atoi(bm + 12) >= 18 * (int)longest);
  /* a panel's height less its bottom margin and title/top (3 lines of ~20 px at
   * font 12) leaves at least 150 px of plot */
  const int height = atoi(strchr(sz, ',') + 1), panels = atoi(lay + 7);
  assert_true(panels >= 4);
  assert_true(height / panels - 20 * (atoi(bm + 12) + 3) >= 150);
  /* the key stands outside the plot, where it covers no bar */
  assert_non_null(strstr(script, "set key outside right top"));
  free(script);
  free(dat);
  free(html);
  /* an mc sweep: no section */
  assert_int_equal(sh(RC_RAILCAL_EXE " batch " SWEEP " --samples 20 --quiet --out m.db > "
                                     "/dev/null && " RC_RAILCAL_EXE " report m.db --out mrep > "
                                     "/dev/null"),
                   0);
  html = slurp("mrep/report.html");
  assert_null(strstr(html, "id=\"sobol\""));
  assert_non_null(strstr(html, " of 20 samples did not engage; 95 % Wilson interval"));
  free(html);
}

/* the rates of a design with failures (solver.t_max = 0.2 s) are k of its
 * 2N = 32 base rows, k counted in the exported design's blocks A and B */
/* N = 1024 of the shipped sweep: 2 of the 11 264 runs fail, so the failure
 * indicator varies in 2 tuples, too few for indices: the page says so (where
 * the bootstrap once gave "0.000 (0.000 .. 0.000)" for the inputs that cause them) */
static void test_sparse_indicator(void **state) {
  (void)state;
  assert_int_equal(sh(RC_RAILCAL_EXE " batch " SWEEP " --plan saltelli --samples 1024 --quiet "
                                     "--out sp.db > /dev/null"),
                   0);
  assert_int_equal(sh(RC_RAILCAL_EXE " report sp.db --out sprep > /dev/null"), 0);
  char *html = slurp("sprep/report.html");
  assert_non_null(html);
  const char *fi = strstr(html, "<h3>failure indicator</h3>");
  assert_non_null(fi);
  assert_true(strncmp(strchr(fi, '\n') + 1,
                      "<p class=\"note\">No indices: the metric varies in only 2 of its 1024 "
                      "tuples, fewer than 20 (there the bootstrap intervals do not cover)",
                      134) == 0);
  free(html);
}

static void test_saltelli_rates(void **state) {
  (void)state;
  char gp[4096];
  if (!rc_gnuplot_find(gp, sizeof gp)) skip();
  assert_int_equal(sh(RC_RAILCAL_EXE " batch " SWEEP " --plan saltelli --samples 16 --quiet "
                                     "--set solver.t_max=0.2 --out f.db > /dev/null 2>&1"),
                   0);
  assert_int_equal(sh(RC_RAILCAL_EXE " export f.db --csv --table sobol_design | awk -F, "
                      "'NR > 1 && ($2 == \"A\" || $2 == \"B\") && $14 != \"ENGAGED\" && "
                      "$14 != \"NEUTRAL\" && $14 != \"INVALID\" {k++} $14 == \"BLOCKOUT\" "
                      "&& ($2 == \"A\" || $2 == \"B\") {b++} NR > 1 && $14 != \"ENGAGED\" "
                      "{all++} END {print k + 0, b + 0, all + 0}' > k.txt"),
                   0);
  char *kt = slurp("k.txt");
  long k = -1, b = -1, all = -1;
  assert_int_equal(sscanf(kt, "%ld %ld %ld", &k, &b, &all), 3);
  free(kt);
  assert_true(k > 0 && k < 32 && all > k);
  char db[128], out[128];
  snprintf(db, sizeof db, "%s/f.db", dir);
  snprintf(out, sizeof out, "%s/frep", dir);
  rc_report_result res;
  rc_diag diag = {""};
  assert_int_equal(rc_report_write(db, out, NULL, &res, &diag), RC_OK);
  assert_non_null(res.rate_of);
  assert_string_equal(res.rate_of, "base samples (rows of A and B)");
  assert_int_equal(res.n, 32);
  assert_int_equal(res.failures, k);
  assert_int_equal(res.blockouts, b);
  assert_close(res.failure_rate, (double)k / 32, 1e-15);
  char *html = slurp("frep/report.html");
  char want[160];
  snprintf(want, sizeof want, "%ld of the 32 base samples (rows of A and B) did not engage; 95 %% "
           "Wilson interval", k);
  assert_non_null(strstr(html, want));
  snprintf(want, sizeof want, "Failure rate of the design: %ld of the 32 base samples", k);
  assert_non_null(strstr(html, want));
  assert_non_null(strstr(html, "<p class=\"note\">Warning: N = 16 row tuples is below 256"));
  free(html);
}

int main(void) {
  snprintf(dir, sizeof dir, "/tmp/rc_report_sobol_XXXXXX");
  if (!mkdtemp(dir)) return 1;
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_saltelli_report),
                                     cmocka_unit_test(test_sparse_indicator),
                                     cmocka_unit_test(test_saltelli_rates)};
  int rc = cmocka_run_group_tests(tests, NULL, NULL);
  rc_rm_tree(dir);
  return rc;
}

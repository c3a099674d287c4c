/* test_report_rare.c - the rare-event section (report/rc_report_rare.c): from a
 * database written by hand (two levels, a known estimate) the three plots are
 * valid PNG/SVG, their data holds the thresholds, the per-level histograms (each
 * level's counts add up to its states) and the failures; the HTML names the
 * estimate, every level and the estimate's provenance (parameter file and its
 * text, overrides, failure set, seed, N, version); a database without levels
 * is refused; the whole page's footer speaks of the estimate's interval. */
#include <stdlib.h>
#include <string.h>

#include "core/rc_enums.h"
#include "report/rc_report.h"
#include "report/rc_report_rare.h"
#include "results/rc_rare_store.h"
#include "util/rc_shell.h"
#include "util/rc_test.h"
#include "util/rc_tmpdir.h"

#include "svg_layout.h"

static char dir[64];

static int rc_setup(void **state) {
  (void)state;
  snprintf(dir, sizeof dir, "/tmp/rc_report_rare_XXXXXX");
  return mkdtemp(dir) ? 0 : -1;
}

static int rc_teardown(void **state) {
  (void)state;
  rc_rm_tree(dir);
  return 0;
}

/* level l of 10 states: g = (l ? 0.3 : 1) * (k - 2) / 10, so level 1 has two failures */
static void rc_write_db_est(const char *path, int levels, const char *p, const char *hi,
                            const char *end, const char *bound_threshold) {
  rc_rare_meta m = {.version = "t", .param_file = "f.yaml", .param_text = "base: x.yaml\n",
                    .fingerprint = "fp", .d = 2, .build_flags = "Release -O2",
                    .options = "n_level 10 p0 0.10000000000000001 proposal 1.5 max_levels 8 "
                               "target_cov 0.050000000000000003 seed 18446744073709551615 "
                               "failures SYNC_FAIL --set gearbox.i=3", .seed = "42",
                    .n_level = "10", .failures = "SYNC_FAIL", .overrides = "gearbox.i=3\n"};
  m.key[0] = "scenario.z";
  m.key[1] = "clutch_drag.mu_cd";
  rc_rare_store *s;
  rc_diag d;
  assert_int_equal(rc_rare_store_create(path, &m, &s, &d), RC_OK);
  for (int l = 0; l < levels; l++) {
    rc_rare_states st;
    assert_true(rc_rare_states_alloc(&st, 10, 2));
    for (uint64_t k = 0; k < 10; k++) {
      st.x[2 * k] = st.x[2 * k + 1] = 0;
      st.input[2 * k] = 1e-3 * (double)k;
      st.input[2 * k + 1] = 0.03 + 1e-3 * (double)l;
      st.g[k] = (l ? 0.3 : 1.0) * ((double)k - 2) / 10 + (l ? 0 : 0.25);
      st.outcome[k] = st.g[k] <= 0 ? RC_OUTCOME_SYNC_FAIL : RC_OUTCOME_ENGAGED;
      st.eval_id[k] = (uint64_t)l * 10 + k;
      st.chain[k] = (uint32_t)k;
      st.step[k] = 0;
      st.fresh[k] = 1;
    }
    rc_rare_level_row row = {.run = 0, .level = l, .threshold = l ? 0 : 0.125, .p_cond = 0.2,
                             .n = 10, .runs = 10, .accept = l ? 0.5 : NAN,
                             .delta = l ? NAN : 0.4, /* the level that ended: none */
                             .failures = l ? 2 : 0, .g_min = -0.06, .g_max = 1,
                             .end = l ? "reached" : "going"};
    assert_int_equal(rc_rare_store_put_level(s, &row, &st, &d), RC_OK);
    rc_rare_states_free(&st);
  }
  if (levels == 2) {
    rc_rare_store_set(s, "p", p, &d);
    rc_rare_store_set(s, "lo95", strcmp(p, "0") == 0 ? "0" : "0.01", &d);
    rc_rare_store_set(s, "hi95", hi, &d);
    rc_rare_store_set(s, "end", end, &d);
    if (bound_threshold) rc_rare_store_set(s, "bound_threshold", bound_threshold, &d);
    /* the levels' blocking_safety range, below 1 everywhere (Table 2's 0.62) */
    rc_rare_store_set(s, "enforce_blocking", "true", &d);
    rc_rare_store_set(s, "blocking_n", "20", &d);
    rc_rare_store_set(s, "blocking_min", "0.55", &d);
    rc_rare_store_set(s, "blocking_max", "0.69", &d);
  }
  rc_rare_store_close(s);
}

/* the estimate p = 4 % (1 % .. 16 %), reached */
static void rc_write_db(const char *path, int levels) {
  rc_write_db_est(path, levels, "0.04", "0.16", "reached", NULL);
}

static void test_section(void **state) {
  (void)state;
  char gp[4096];
  if (!rc_gnuplot_find(gp, sizeof gp)) skip();
  char db[128], html_path[128];
  snprintf(db, sizeof db, "%s/r.db", dir);
  snprintf(html_path, sizeof html_path, "%s/section.html", dir);
  rc_write_db(db, 2);
  FILE *f = fopen(html_path, "w");
  rc_plot_list plots = {0};
  rc_diag d;
  rc_status st = rc_report_rare(f, dir, gp, db, &plots, &d);
  fclose(f);
  if (st != RC_OK) print_error("%s\n", d.msg);
  assert_int_equal(st, RC_OK);
  assert_int_equal(plots.n, 3);
  const char *names[3] = {"rare_threshold", "rare_g_hist", "rare_failures"};
  for (int k = 0; k < 3; k++) {
    char png[160], svg[160];
    snprintf(png, sizeof png, "%s/%s.png", dir, names[k]);
    snprintf(svg, sizeof svg, "%s/%s.svg", dir, names[k]);
    assert_string_equal(plots.name[k], names[k]);
    assert_true(rc_png_valid(png, NULL, NULL));
    assert_true(rc_svg_valid(svg));
    /* every plot has a title, as every other plot of the report */
    char gpn[64];
    snprintf(gpn, sizeof gpn, "%s.gp", names[k]);
    char *script = rc_slurp(dir, gpn);
    assert_non_null(script);
    const char *ml = strstr(script, "set multiplot layout ");
    if (!strstr(script, "set title ") && !(ml && strstr(ml, " title \"")))
      fail_msg("%s has no title", gpn);
    free(script);
  }
  char *html = rc_slurp(dir, "section.html");
  assert_non_null(strstr(html, "<section id=\"rare\">"));
  /* p as a percentage, the bounds at its decimal place (docs/batch.md) */
  assert_non_null(strstr(html, "p = 4.00 %</b> (95 % interval 1.00 % .. 16.00 %)"));
  assert_non_null(strstr(html, "reached g &lt;= 0"));
  /* the blocking assumption, as the terminal words it for a rare study */
  assert_non_null(strstr(html, "<p class=\"note\">warning: blocking_safety T_c/T_I &lt; 1 in "
                               "all 20 runs of the levels (0.55 .. 0.69): there the ring cannot "
                               "block"));
  assert_non_null(strstr(html, "; p above is the failure probability of a ring that holds"));
  assert_non_null(strstr(html, "<tr><td>0</td><td>1</td><td>0</td><td>0.2000</td><td>0.5</td>"));
  /* the level that ended has no delta: "inf", the word the terminal prints */
  assert_non_null(strstr(html, "<td>2</td><td>inf</td></tr>"));
  assert_non_null(strstr(html, "<td>0</td><td>0.400</td></tr>"));
  const char *levels = strstr(html, "<th>run</th><th>level</th>");
  assert_non_null(levels);
  const char *levels_end = strstr(levels, "</table>");
  const char *nan = strstr(levels, "nan");
  assert_true(levels_end && (!nan || nan > levels_end));
  /* the options as the user wrote them: shortest exact numbers, the seed's digits kept */
  assert_non_null(strstr(html, "<th>options</th><td style=\"white-space:pre-line\">n_level 10 "
                               "p0 0.1 proposal 1.5 max_levels 8 target_cov 0.05 seed "
                               "18446744073709551615 failures SYNC_FAIL --set gearbox.i=3</td>"));
  assert_non_null(strstr(html, "rare_failures.png"));
  /* the provenance: what was estimated, how, by which railcal */
  assert_non_null(strstr(html, "Estimate provenance"));
  assert_non_null(strstr(html, "<th>parameter file</th><td style=\"white-space:pre-line\">f.yaml"));
  assert_non_null(strstr(html, "<th>seed</th><td style=\"white-space:pre-line\">42</td>"));
  assert_non_null(strstr(html, "<th>N per level (--n-level)</th><td style=\"white-space:pre-line\">10</td>"));
  assert_non_null(strstr(html, "<th>failure set (--failures)</th><td style=\"white-space:pre-line\">SYNC_FAIL"));
  assert_non_null(strstr(html, "gearbox.i=3"));
  assert_non_null(strstr(html, "<th>railcal version</th><td style=\"white-space:pre-line\">t</td>"));
  assert_non_null(strstr(html, "Release -O2"));
  assert_non_null(strstr(html, "<pre>base: x.yaml"));
  free(html);
  /* the thresholds, and level 1's histogram adds up to its 10 states */
  char *thr = rc_slurp(dir, "rare_threshold.dat"), *hist = rc_slurp(dir, "rare_g_hist.dat");
  assert_non_null(strstr(thr, "0 0.125 -0.06\n1 0 -0.06\n"));
  char *lv1 = strstr(hist, "# level 1");
  assert_non_null(lv1);
  long sum = 0;
  for (char *p = strchr(lv1, '\n') + 1; *p; p = strchr(p, '\n') + 1) {
    double c, n;
    if (sscanf(p, "%lf %lf", &c, &n) == 2) sum += (long)n;
    if (!strchr(p, '\n')) break;
  }
  assert_int_equal(sum, 10);
  free(thr);
  free(hist);
  /* the failures' block: the two states with g <= 0 of level 1 (g -0.06, -0.03) and
   * the state of g = 0 */
  char *fail = rc_slurp(dir, "rare_failures.dat");
  char *b1 = strstr(fail, "# failures");
  assert_non_null(b1);
  int rows = 0;
  for (char *p = strchr(b1, '\n') + 1; p && *p; p = strchr(p, '\n') ? strchr(p, '\n') + 1 : NULL)
    rows += *p != '\n' && *p != '#';
  assert_int_equal(rows, 3);
  free(fail);
  /* the panels: a title with the failures' count, each input with its unit, no
   * empty legend */
  char *gpt = rc_slurp(dir, "rare_failures.gp");
  assert_non_null(strstr(gpt, "the 3 failures g <= 0 (red)"));
  assert_non_null(strstr(gpt, "set xlabel \"scenario.z [mm]\""));
  assert_non_null(strstr(gpt, "set xlabel \"clutch_drag.mu_cd [Pa s]\""));
  assert_non_null(strstr(gpt, "unset key"));
  free(gpt);
  /* the keys below the plots (inside, the threshold's covered the level-0 point), no
   * text over another */
  static const char *const thr_key[] = {"threshold, run 0", "g = 0: failure"};
  static const char *const hist_key[] = {"level 0", "level 1"};
  char svg[256];
  snprintf(svg, sizeof svg, "%s/rare_threshold.svg", dir);
  want_key_outside(svg, thr_key, 2);
  want_no_text_overlap(svg);
  snprintf(svg, sizeof svg, "%s/rare_g_hist.svg", dir);
  want_key_outside(svg, hist_key, 2);
  want_no_text_overlap(svg);
}

/* a database stopped before its first level: the section says so, no plot */
/* an estimate that never reached g <= 0 (p stored 0, hi95 the levels' bound): the
 * page says p is not estimated and gives the bound, not "p = 0 %" */
static void test_not_reached(void **state) {
  (void)state;
  char gp[4096];
  if (!rc_gnuplot_find(gp, sizeof gp)) skip();
  char db[128], html_path[128];
  snprintf(db, sizeof db, "%s/nr.db", dir);
  snprintf(html_path, sizeof html_path, "%s/nr.html", dir);
  rc_write_db_est(db, 2, "0", "0.0018954", "max_levels", NULL);
  rc_diag d;
  /* an older railcal's database: no bound_threshold, its hi95 the rule of three */
  FILE *f = fopen(html_path, "w");
  rc_plot_list plots = {0};
  assert_int_equal(rc_report_rare(f, dir, gp, db, &plots, &d), RC_OK);
  fclose(f);
  char *html = rc_slurp(dir, "nr.html");
  assert_non_null(html);
  assert_non_null(strstr(html, "<b>p not estimated</b>"));
  assert_non_null(strstr(html, "written by an older railcal"));
  assert_non_null(strstr(html, "the rule of three"));
  assert_null(strstr(html, "the run supports p"));
  assert_null(strstr(html, "p = 0 %"));
  free(html);
  /* this railcal's: the bound P(g <= b) of the last level gone below */
  snprintf(db, sizeof db, "%s/nr2.db", dir);
  rc_write_db_est(db, 2, "0", "0.0018954", "max_levels", "0.1046");
  f = fopen(html_path, "w");
  rc_plot_list plots2 = {0};
  assert_int_equal(rc_report_rare(f, dir, gp, db, &plots2, &d), RC_OK);
  fclose(f);
  html = rc_slurp(dir, "nr.html");
  assert_non_null(strstr(html, "the run supports p &lt;= 0.190 %, the upper end of P(g &lt;= "
                               "0.1046)"));
  free(html);
}

static void test_no_levels(void **state) {
  (void)state;
  char db[128], page[160];
  snprintf(db, sizeof db, "%s/e.db", dir);
  snprintf(page, sizeof page, "%s/e.html", dir);
  rc_write_db(db, 0);
  rc_diag d = {{0}};
  rc_plot_list plots = {0};
  FILE *f = fopen(page, "w");
  assert_non_null(f);
  assert_int_equal(rc_report_rare(f, dir, "gnuplot", db, &plots, &d), RC_OK);
  fclose(f);
  assert_int_equal(plots.n, 0);
  char *html = rc_slurp(dir, "e.html");
  assert_non_null(strstr(html, "no committed level yet"));
  assert_non_null(strstr(html, "--resume"));
  assert_null(strstr(html, "<img"));
  free(html);
}

/* the whole page of a rare database: its footer speaks of no block-out interval
 * (the page shows none), only of the estimate's */
static void test_page_footer(void **state) {
  (void)state;
  char db[128], out[160];
  snprintf(db, sizeof db, "%s/page.db", dir);
  snprintf(out, sizeof out, "%s/page", dir);
  rc_write_db(db, 2);
  rc_report_result res;
  rc_diag d = {{0}};
  rc_status st = rc_report_write(db, out, NULL, &res, &d);
  if (st != RC_OK) print_error("%s\n", d.msg);
  assert_int_equal(st, RC_OK);
  assert_true(res.has_rare);
  char *html = rc_slurp(out, "report.html");
  assert_non_null(html);
  const char *foot = strstr(html, "<footer>");
  assert_non_null(foot);
  assert_null(strstr(foot, "Block-out"));
  assert_non_null(strstr(foot, "The estimate's 95 % interval"));
  assert_non_null(strstr(html, "Estimate provenance"));
  free(html);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_section, rc_setup, rc_teardown),
      cmocka_unit_test_setup_teardown(test_not_reached, rc_setup, rc_teardown),
      cmocka_unit_test_setup_teardown(test_no_levels, rc_setup, rc_teardown),
      cmocka_unit_test_setup_teardown(test_page_footer, rc_setup, rc_teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

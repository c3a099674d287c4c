/* test_report_tune_plots.c - the plots of a tuning run
 * (report/rc_report_tune_plots.c): with gnuplot, convergence, before/after and
 * the gains' path are made as valid PNG and SVG with data and script beside
 * them, and the page then embeds them; a run without history draws no
 * convergence plot. Skipped without gnuplot. */
#include "report_tune_db.h"
#include "report/rc_report_tune_data.h"
#include "util/rc_shell.h"

#include "svg_layout.h"

static void test_tune_plots(void **state) {
  fixture *fx = *state;
  char path[RC_P], gnuplot[RC_P];
  if (!rc_gnuplot_find(gnuplot, sizeof gnuplot)) skip();
  int n_gains = 0;
  write_tune_db(fpath(fx, "tune.db", path), &n_gains, false);
  rc_store *s = NULL;
  rc_diag diag = {{0}};
  assert_int_equal(rc_store_open_read(path, true, &s, &diag), RC_OK);
  rc_rep_tune *t = NULL;
  assert_int_equal(rc_rep_tune_load(s, &t, &diag), RC_OK);
  rc_plot_list l = {0};
  rc_rep_ctx c = {.store = s, .dir = fx->dir, .gnuplot = gnuplot, .plots = &l, .diag = &diag};
  rc_status st = rc_rep_tune_plots(&c, t);
  if (st != RC_OK) print_error("%s\n", diag.msg);
  assert_int_equal(st, RC_OK);
  assert_true(made(&l, "tune_convergence"));
  assert_true(made(&l, "tune_before_after"));
  assert_true(made(&l, "tune_gains"));
  assert_false(made(&l, "tune_front")); /* no tune_front table */
  want_plot(fx->dir, "tune_convergence");
  want_plot(fx->dir, "tune_gains");
  char *html = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&html, &len);
  assert_non_null(f);
  rc_rep_tune_html(f, &c, t);
  fclose(f);
  assert_has(html, "data-file=\"tune_convergence.png\""); /* embedded, the file beside */
  free(html);
  /* each stage its own colour; no y range of its own while nothing lies far */
  char *gp = rc_slurp(fx->dir, "tune_convergence.gp");
  assert_non_null(gp);
  assert_has(gp, "lc rgb \"#1f77b4\" title \"objective (start)\"");
  assert_has(gp, "lc rgb \"#2ca02c\" title \"objective (CRS2_LM)\"");
  assert_null(strstr(gp, "set yrange"));
  free(gp);
  /* the convergence key below the plot (inside, at the top right, it covered the
   * evaluations that lie high), clear of the x label; no text over another */
  static const char *const conv_key[] = {"objective (start)", "best feasible so far",
                                         "block-out rate (right axis)"};
  char svg[RC_P];
  want_key_outside(fpath(fx, "tune_convergence.svg", svg), conv_key, 3);
  for (int i = 0; i < l.n; i++) {
    snprintf(svg, sizeof svg, "%s/%s.svg", fx->dir, l.name[i]);
    want_no_text_overlap(svg);
  }
  /* the gains' key stands beside the plot: gains converge at any height, a key
   * inside (it was at the bottom right) hid those near 0 */
  gp = rc_slurp(fx->dir, "tune_gains.gp");
  assert_non_null(gp);
  assert_has(gp, "set key outside right top");
  assert_null(strstr(gp, "set key bottom"));
  free(gp);
  /* a far evaluation (900 ms against 200 and 150) stays off the y range: its top is
   * 1.1 x the larger of the first objective (200 ms) and the 90th percentile (the
   * smaller of two: 200 ms), and the title counts it */
  assert_int_equal(t->n_hist, 2);
  t->obj[1] = 0.9;
  rc_plot_list l2 = {0};
  c.plots = &l2;
  assert_int_equal(rc_rep_tune_plots(&c, t), RC_OK);
  gp = rc_slurp(fx->dir, "tune_convergence.gp");
  assert_has(gp, "set yrange [*:220]");
  assert_has(gp, "; 1 above the plotted range");
  free(gp);
  rc_rep_tune_free(t);
  rc_store_close(s);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_tune_plots, setup, teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

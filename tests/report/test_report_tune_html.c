/* test_report_tune_html.c - a tuning run's part of the page
 * (report/rc_report_tune_html.c) on a database written with hand-picked
 * numbers: the cards show the objective in ms and the block-out rates as the
 * page formats them, the section lists the tuned gains exactly as --set
 * options, and the constraints' table gives value and margin per set with the
 * plain warning when the validation set breaks what the tuning set met; then
 * the headline leads with a red NOT VALIDATED card in the terminal's words, and
 * a gain the set does not identify gets no advice to widen its bound. */
#include "report_tune_db.h"
#include "report/rc_report_tune_data.h"

static char *section(const rc_rep_tune *t, const rc_rep_ctx *c, bool cards) {
  char *buf = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&buf, &len);
  assert_non_null(f);
  if (cards)
    rc_rep_tune_cards(f, t);
  else
    rc_rep_tune_html(f, c, t);
  fclose(f);
  return buf;
}

static rc_rep_tune *load(const char *path, rc_store **s) {
  rc_diag diag = {{0}};
  assert_int_equal(rc_store_open_read(path, true, s, &diag), RC_OK);
  rc_rep_tune *t = NULL;
  assert_int_equal(rc_rep_tune_load(*s, &t, &diag), RC_OK);
  assert_non_null(t);
  return t;
}

/* the line of text from the first s on, into out (not inlined: gcc 12 -Wdangling-pointer
 * takes a pointer into the memstream buffer for one to a local) */
__attribute__((noinline)) static void line_from(const char *text, const char *s, char *out, size_t size) {
  const char *at = strstr(text, s);
  if (!at) fail_msg("no \"%s\"", s);
  snprintf(out, size, "%.*s", (int)strcspn(at, "\n"), at);
}

static void test_tune_section(void **state) {
  fixture *fx = *state;
  char path[RC_P];
  int n_gains = 0;
  write_tune_db(fpath(fx, "tune.db", path), &n_gains, false);
  rc_store *s = NULL;
  rc_rep_tune *t = load(path, &s);

  /* the cards: the validation set's objective 210 -> 160 ms, 25 % -> 12.5 % */
  char *cards = section(t, NULL, true);
  assert_has(cards, "210 → 160 ms");
  assert_has(cards, "on the validation set (n = 16)");
  assert_has(cards, "25.0 % → 12.5 %");
  /* no constraint broken: no verdict card, the objective's card is green */
  assert_has(cards, "<div class=\"card good\"><div class=\"k\">Tuning: objective");
  assert_null(strstr(cards, "NOT VALIDATED"));
  free(cards);

  /* the section: the tuned gains exactly, as --set options */
  rc_diag diag = {{0}};
  rc_plot_list l = {0};
  rc_rep_ctx c = {.store = s, .dir = fx->dir, .plots = &l, .diag = &diag};
  char *html = section(t, &c, false);
  assert_has(html, "<h2 id=\"tuning\">Tuning run</h2>");
  /* the run's provenance and the sets in words, not the tables' column names */
  assert_has(html, "<tr><th>parameter file</th><td>");
  assert_has(html, "<tr><th>objective</th><td>");
  assert_has(html, "<td>tuning set</td>");
  assert_has(html, "<td>validation set</td>");
  assert_null(strstr(html, "param_file"));
  assert_null(strstr(html, "objective_kind"));
  assert_null(strstr(html, "in_sample"));
  assert_has(html, "railcal batch " RC_TUNE_FILE);
  assert_has(html, "--set controller.presync.Kp=40.333333333333336");
  /* and says where to check them: the production sweep, not only the tuning spread */
  assert_has(html, "put the same <code class=\"k\">--set</code> options on the production sweep");
  /* every gain but I_override, which no sample ran: tune leaves it out of the
   * overlay and the DCM, the command leaves it out too (the file's value stays) */
  int sets = 0;
  for (const char *at = html; (at = strstr(at, " --set ")); at++) sets++;
  assert_int_equal(sets, n_gains - 1);
  assert_null(strstr(html, "--set controller.override.I_override="));
  /* no plot made: no figure */
  assert_null(strstr(html, "<figure"));
  free(html);

  /* a rare validation that never reached g <= 0: no p, the bound it supports */
  t->n_ra = 1;
  t->ra = (rc_tune_ra){.complete = 1, .reached = 0, .p = 0.0, .lo = 0.0, .hi = 1.8954e-3,
                       .n_level = 300, .levels = 6, .end = "max_levels"};
  html = section(t, &c, false);
  assert_has(html, "<td>not estimated</td><td class=\"n\">p ≤ 0.001895</td>");
  assert_has(html, "p is not estimated; the run supports only the bound shown");
  assert_null(strstr(html, "rule-of-three"));
  free(html);
  t->n_ra = 0;

  /* a program path with a space stays one shell word in the command */
  c.exe = "/opt/rail cal/railcal";
  html = section(t, &c, false);
  assert_has(html, "<code>&#39;/opt/rail cal/railcal&#39; batch " RC_TUNE_FILE);
  free(html);
  rc_rep_tune_free(t);
  rc_store_close(s);
}

/* the constraints' table: value and margin of each set, and the plain warning
 * when the validation set breaks what the tuning set met */
static void test_tune_constraints(void **state) {
  fixture *fx = *state;
  char path[RC_P];
  int n_gains = 0;
  write_tune_db(fpath(fx, "tunec.db", path), &n_gains, true);
  rc_store *s = NULL;
  rc_rep_tune *t = load(path, &s);
  rc_diag diag = {{0}};
  rc_plot_list l = {0};
  rc_rep_ctx c = {.store = s, .dir = fx->dir, .plots = &l, .diag = &diag};
  char *html = section(t, &c, false);
  assert_has(html, "<h3>Constraints</h3>");
  /* in mm/s as railcal sim prints v_ring (the database holds SI: 0.5 m/s, 0.25 m/s) */
  assert_has(html, "v_ring p99 ≤ 500 mm/s");
  assert_has(html, "<td>mm/s</td>");
  assert_has(html, "<td class=\"n\">250 (+250)</td><td class=\"n\">375 (+125)</td>"
                   "<td class=\"n\">250 (+250)</td><td class=\"n\">625 (-125) ✗</td>");
  assert_null(strstr(html, ">m/s<"));
  assert_null(strstr(html, " m/s"));
  assert_has(html, "<b>Not validated:</b> the tuned gains meet 1 constraint on the tuning set");
  /* a gain no sample of the set ran (samples in state 0) gets no bound advice:
   * any value gives the same figures, as the terminal says */
  assert_has(html, "<b>0: not identified</b>");
  char row[1024];
  line_from(html, "controller.override.I_override</code>", row, sizeof row);
  assert_has(row, "<td>no advice: not identified (left out of the overlay and the DCM)</td>");
  assert_null(strstr(row, "widen it"));
  free(html);

  /* the headline: the verdict first, red, in the terminal's words (v_ring p99
   * 0.375 m/s on the tuning set, 0.625 m/s on the validation set, bound 0.5 m/s),
   * and no green card beside it */
  char *cards = section(t, NULL, true);
  assert_has(cards, "<div class=\"card main bad\"><div class=\"k\">Validation</div>"
                    "<div class=\"v\">NOT VALIDATED</div><div class=\"d\">NOT VALIDATED: the "
                    "tuned gains meet v_ring p99 &lt;= 500 mm/s on the sample set (375 mm/s) but "
                    "break it on the validation set (625 mm/s)</div></div>");
  assert_true(strstr(cards, "NOT VALIDATED") < strstr(cards, "Tuning: objective"));
  assert_null(strstr(cards, "card good"));
  free(cards);
  rc_rep_tune_free(t);
  rc_store_close(s);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_tune_section, setup, teardown),
      cmocka_unit_test_setup_teardown(test_tune_constraints, setup, teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

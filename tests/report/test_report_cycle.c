/* test_report_cycle.c - the drive-cycle section (report/rc_report_cycle.c): for a
 * small fleet run by `railcal cycle`, the HTML holds the numbers of its JSON
 * output (counts, rates and intervals per event, per cycle, per gear pair and
 * per oil bin, per-gear friction work), the three plots are valid PNG/SVG, the
 * trace plot's failures per event add up to the fleet's failures; without its
 * cycle file the section says why and leaves out the trace plot; a sweep is no
 * cycle study. */
#include <math.h>
#include <sqlite3.h>

#include "report/rc_report_cycle.h"
#include "results/rc_percent.h"
#include "util/rc_cli_fixture.h"
#include "util/rc_tmpdir.h"

#include "svg_layout.h"

/* launch to 50 km/h, then down to 10 km/h, cold oil: up- and downshifts that fail */
static const char kTrace[] = "t_s,v_kmh\n0,0\n1,50\n2,50\n3,50\n4,40\n5,30\n6,20\n7,10\n8,10\n";

static const char *cycle_file(rc_fx *fx) {
  fx_write(fx, "r.csv", kTrace);
  return fx_write_thesis(fx, "r.yaml",
                         "cycle:\n  speed: r.csv\n  oil: {T_start: 20 degC, T_end: 60 degC, "
                         "tau: 4 s}\ncontroller: {mode: supervisor}\nspread:\n"
                         "  scenario.z: uniform(-pitch/2, pitch/2)\n"
                         "  clutch_drag.mu_cd: uniform(0.02, 0.05)\n");
}

/* the section of db into a string, plots into dir */
static char *section(const char *db, const char *dir, rc_plot_list *plots, rc_status want) {
  char gp[PATH_MAX];
  assert_true(rc_gnuplot_find(gp, sizeof gp));
  rc_store *s = NULL;
  rc_diag d = {{0}};
  assert_int_equal(rc_store_open_read(db, false, &s, &d), RC_OK);
  assert_true(rc_report_is_cycle(s));
  char *html = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&html, &len);
  rc_status st = rc_report_cycle(f, dir, gp, s, plots, &d);
  fclose(f);
  if (st != want) fail_msg("rc_report_cycle: %s (%s)", rc_status_name(st), d.msg);
  rc_store_close(s);
  return html;
}

/* the failed events of a trace plot's data (block 2): each label (when it has one)
 * centred above its point; the number of failed events */
static int want_label_heights(const char *text) {
  const char *b2 = strstr(text, "# block 2");
  assert_non_null(b2);
  int failed = 0;
  for (const char *p = strchr(b2, '\n') + 1; p && *p && *p != '\n';
       p = strchr(p, '\n') ? strchr(p, '\n') + 1 : NULL) {
    if (!strncmp(p, "NaN", 3)) continue; /* no failed event */
    double t, v;
    long n;
    assert_int_equal(sscanf(p, "%lf %lf %ld", &t, &v, &n), 3);
    assert_true(n > 0);
    const char *nl = strchr(p, '\n'), *q = NULL;
    for (const char *r = p; *r && r != nl; r++)
      if (*r == '"') q = r; /* the label's closing quote: its centre follows */
    assert_non_null(q);
    if (q[-1] != '"') assert_true(atof(q + 1) > v);
    failed++;
  }
  return failed;
}

/* labels of failed events close in time (the WLTC cold start: a shift every few
 * seconds at 20-45 km/h) are placed so that no two boxes meet, each above its
 * speed, inside the plot area; a lone far label sits on the lowest row */
static void test_label_place(void **state) {
  (void)state;
  enum { N = 9 };
  const double t[N] = {41, 44, 47, 55, 62, 70, 78, 91, 1500};
  const double v[N] = {22, 33, 38, 40, 25, 30, 45, 20, 80};
  const char *const text[N] = {"3->2 3/3", "2->1 2/3", "3->2 1/3", "2->1 3/3", "3->2 3/3",
                               "2->1 2/3", "3->2 3/3", "2->1 3/3", "7->6 3/3"};
  /* 1800 s over 946 px: 0.53 px a second, a label of 8 characters 45 px = 85 s wide */
  const rc_cycle_label_frame fr = {0, 1800, 180, 946, 190, 8};
  double h[N];
  assert_int_equal(rc_cycle_label_place(t, v, text, N, &fr, h), N);
  const double sx = 946.0 / 1800.0, sy = 190.0 / 180.0, hh = RC_CYCLE_LABEL_LINE * 8;
  double box[N][4];
  for (int i = 0; i < N; i++) {
    assert_false(isnan(h[i]));
    double w = (double)strlen(text[i]) * RC_CYCLE_LABEL_EM * 8, x0 = t[i] * sx - w / 2;
    if (x0 < 0) x0 = 0;
    box[i][0] = x0, box[i][1] = x0 + w;
    box[i][2] = h[i] * sy - hh / 2, box[i][3] = h[i] * sy + hh / 2;
    assert_true(box[i][2] >= v[i] * sy);    /* above the speed under it */
    assert_true(box[i][3] <= 190.0 + 1e-9); /* under the top */
    for (int q = 0; q < i; q++)
      if (box[i][0] < box[q][1] && box[q][0] < box[i][1])
        assert_true(box[i][2] >= box[q][3] - 1e-9 || box[q][2] >= box[i][3] - 1e-9);
  }
  /* the lone one: its lowest row, just above its point (0.4 font of lift) */
  assert_true(fabs(h[N - 1] * sy - (80 * sy + 0.4 * 8 + hh / 2)) < 1e-9);
  /* a panel too low for a second row: the crowded ones beyond the first are left out */
  const rc_cycle_label_frame flat = {0, 1800, 50, 946, 30, 8};
  assert_int_equal(rc_cycle_label_place(t, v, text, 3, &flat, h), 1);
  assert_false(isnan(h[0]));
  assert_true(isnan(h[1]) && isnan(h[2]));
}

/* v with four significant digits and its trailing zeros, as the tables print it
 * from 0.001 to 10^6: the decimals from the exponent of v rounded to 4 digits */
static void sig4(char *buf, size_t size, double v) {
  char e[32];
  snprintf(e, sizeof e, "%.3e", fabs(v));
  int x = atoi(strchr(e, 'e') + 1);
  snprintf(buf, size, "%.*f", x >= 3 ? 0 : 3 - x, v);
}

/* the table row of a rate as the section prints it */
static void want_rate_row(const char *html, const char *label, const rc_jvalue *r) {
  char row[256];
  /* the JSON's numbers as every command prints a rate (results/rc_percent.h) */
  rc_pct_text t = rc_pct_interval(jnum(r, "rate"), jnum(r, "lo95"), jnum(r, "hi95"));
  snprintf(row, sizeof row, "<tr><td>%s</td><td>%.0f</td><td>%.0f</td><td>%s %%</td>"
           "<td>[%s, %s] %%</td></tr>", label, jnum(r, "failed"), jnum(r, "events"), t.est, t.lo,
           t.hi);
  want_has_at("html", html, row, __FILE__, __LINE__);
}

static void test_section_numbers(void **state) {
  rc_fx *fx = *state;
  const char *file = cycle_file(fx), *db = fx_path(fx, "r.db");
  rc_cmd *c = RUN(fx, "cycle", file, "--vehicles", "4", "--seed", "3", "--out", db, "--quiet",
                  "--json");
  want_exit_at(c, 0, __FILE__, __LINE__);
  const rc_jvalue *j = fx_json_at(fx, c->out, __FILE__, __LINE__);
  char dir[64] = "/tmp/rc_report_cycle_XXXXXX";
  assert_non_null(mkdtemp(dir));
  rc_plot_list plots = {0};
  char *html = section(db, dir, &plots, RC_OK);
  want_rate_row(html, "per event", rc_json_member(j, "per_event"));
  want_rate_row(html, "cycles failed", rc_json_member(j, "cycle_failed"));
  /* some failure, so that the red marks are tested */
  assert_true(jnum(rc_json_member(j, "per_event"), "failed") > 0);
  const rc_jvalue *pairs = rc_json_member(j, "pairs");
  assert_true(pairs->n >= 2);
  for (int k = 0; k < pairs->n; k++) {
    char label[32];
    snprintf(label, sizeof label, "%s -&gt; %s", jstr(&pairs->values[k], "current"),
             jstr(&pairs->values[k], "target"));
    want_rate_row(html, label, rc_json_member(&pairs->values[k], "rate"));
  }
  const rc_jvalue *oil = rc_json_member(j, "oil");
  for (int k = 0; k < oil->n; k++) {
    char label[64];
    snprintf(label, sizeof label, "%g..%g", jnum(&oil->values[k], "T_lo"),
             jnum(&oil->values[k], "T_hi"));
    if (jnum(rc_json_member(&oil->values[k], "rate"), "events") > 0)
      want_rate_row(html, label, rc_json_member(&oil->values[k], "rate"));
  }
  const rc_jvalue *gears = rc_json_member(j, "gears");
  for (int k = 0; k < gears->n; k++) {
    char row[128];
    snprintf(row, sizeof row, "<tr><td>%s</td><td>%.0f</td><td>", jstr(&gears->values[k], "gear"),
             jnum(&gears->values[k], "events"));
    want_has_at("html", html, row, __FILE__, __LINE__);
    /* every number with four significant digits, trailing zeros kept, no exponent */
    char lo[32], hi[32], p[32], t[32];
    sig4(lo, sizeof lo, jnum(&gears->values[k], "E_cycle_lo95"));
    sig4(hi, sizeof hi, jnum(&gears->values[k], "E_cycle_hi95"));
    snprintf(row, sizeof row, " [%s, %s]</td>", lo, hi);
    want_has_at("html", html, row, __FILE__, __LINE__);
    /* P_f_peak in W as railcal sim and the batch summary print it (JSON: SI), then
     * the mean t_engage in ms */
    sig4(p, sizeof p, jnum(&gears->values[k], "P_f_peak"));
    sig4(t, sizeof t, 1e3 * jnum(&gears->values[k], "t_engage_mean"));
    snprintf(row, sizeof row, "<td>%s</td><td>%s</td></tr>", p, t);
    want_has_at("html", html, row, __FILE__, __LINE__);
  }
  /* review11 B2: the synchronization direction, the JSON's row for row */
  const rc_jvalue *d = rc_json_member(j, "direction");
  char head[160];
  snprintf(head, sizeof head, "<p>%.0f of %.0f events per vehicle are synchronized against their "
           "shift&#39;s direction with SPEC 10&#39;s open shaft w_oc = 0.7 w_cc",
           jnum(d, "reversed"), jnum(d, "events"));
  want_has_at("html", html, head, __FILE__, __LINE__);
  const rc_jvalue *dp = rc_json_member(d, "pairs");
  assert_true(dp->n >= 1);
  for (int k = 0; k < dp->n; k++) {
    const rc_jvalue *q = &dp->values[k];
    char row[200];
    snprintf(row, sizeof row, "<tr><td>%s &rarr; %s</td><td>%.0f</td><td>%.4g</td><td>%.4g</td>"
             "<td>%+.1f %%</td></tr>", jstr(q, "current"), jstr(q, "target"), jnum(q, "events"),
             jnum(q, "ratio_step"), jnum(q, "w_oc_ratio"), 100 * jnum(q, "slip"));
    want_has_at("html", html, row, __FILE__, __LINE__);
  }
  want_has_at("html", html, "<code>cycle.w_oc_ratio_up</code> sets the open shaft of upshifts",
              __FILE__, __LINE__);
  want_has_at("html", html, "<th>P_f_peak max [W]</th><th>t_engage mean [ms]</th>", __FILE__,
              __LINE__);
  want_has_at("html", html, "<th>life mean [MJ]</th><th>life p99 [MJ]</th>", __FILE__, __LINE__);
  want_has_at("html", html, "<th>T_oil [degC]</th>", __FILE__, __LINE__);
  /* the tables hold no exponent and no 17-digit number (the commands below them may) */
  const char *tables = strstr(html, "<h3>Failures</h3>"), *end = strstr(html, "<p class=\"note\">life:");
  assert_true(tables && end && tables < end);
  for (const char *e = strstr(tables, "e+"); e && e < end; e = strstr(e + 1, "e+"))
    fail_msg("an exponent in the cycle tables: %.40s", e - 10);
  /* the images exist and are valid; three plots named */
  assert_int_equal(plots.n, 3);
  for (int k = 0; k < 3; k++) {
    char png[PATH_MAX], svg[PATH_MAX];
    snprintf(png, sizeof png, "%s/%s.png", dir, plots.name[k]);
    snprintf(svg, sizeof svg, "%s/%s.svg", dir, plots.name[k]);
    assert_true(rc_png_valid(png, NULL, NULL));
    assert_true(rc_svg_valid(svg));
    char img[128];
    snprintf(img, sizeof img, "<img src=\"%s.png\"", plots.name[k]);
    want_has_at("html", html, img, __FILE__, __LINE__);
  }
  /* the trace plot's failures per event (block 1, column 5) sum to the fleet's */
  char dat[PATH_MAX];
  snprintf(dat, sizeof dat, "%s/cycle_trace.dat", dir);
  char *text = read_text(dat);
  assert_non_null(text);
  const char *b1 = strstr(text, "# block 1");
  const char *b2 = strstr(text, "# block 2");
  assert_non_null(b1);
  assert_non_null(b2);
  double sum = 0;
  int events = 0, failed_events = 0;
  for (const char *p = strchr(b1, '\n') + 1; p < b2 && *p != '\n'; p = strchr(p, '\n') + 1) {
    double t, v;
    int g, tg;
    long n;
    assert_int_equal(sscanf(p, "%lf %lf %d %d %ld", &t, &v, &g, &tg, &n), 5);
    sum += (double)n;
    failed_events += n > 0;
    events++;
  }
  assert_int_equal(events, (int)jnum(j, "events_per_vehicle"));
  assert_close(sum, jnum(rc_json_member(j, "per_event"), "failed"), 0);
  assert_int_equal(want_label_heights(text), failed_events);
  free(text);
  free(html);
  /* without the cycle file: no trace plot, and the section says why */
  rc_rm_tree(dir);
  assert_non_null(mkdtemp(strcpy(dir, "/tmp/rc_report_cycle_XXXXXX")));
  assert_int_equal(rename(file, fx_path(fx, "moved.yaml")), 0);
  plots.n = 0;
  html = section(db, dir, &plots, RC_OK);
  want_has_at("html", html, "No plot of the cycle", __FILE__, __LINE__);
  assert_int_equal(plots.n, 2);
  assert_null(strstr(html, "cycle_trace.png"));
  want_rate_row(html, "per event", rc_json_member(j, "per_event"));
  free(html);
  rc_rm_tree(dir);
}

/* the WLTC cold start: many failed events close together, their labels staggered */
static void test_trace_labels(void **state) {
  rc_fx *fx = *state;
  const char *db = fx_path(fx, "w.db");
  rc_cmd *c = RUN(fx, "cycle", RC_SOURCE_DIR "/params/scenarios/wltc_cold_start_cycle.yaml",
                  "--vehicles", "2", "--out", db, "--quiet");
  want_exit_at(c, 0, __FILE__, __LINE__);
  char dir[64] = "/tmp/rc_report_cycle_XXXXXX";
  assert_non_null(mkdtemp(dir));
  rc_plot_list plots = {0};
  free(section(db, dir, &plots, RC_OK));
  char dat[PATH_MAX];
  snprintf(dat, sizeof dat, "%s/cycle_trace.dat", dir);
  char *text = read_text(dat);
  assert_non_null(text);
  assert_true(want_label_heights(text) >= 3);
  free(text);
  /* in the picture: no label over another (they did at t = 41-91 s), the keys above
   * the panels, clear of the cold start's events */
  char svg[PATH_MAX];
  snprintf(svg, sizeof svg, "%s/cycle_trace.svg", dir);
  want_no_text_overlap(svg);
  static const char *const key[] = {"speed", "preselection", "current gear (at the events)",
                                    "failed preselection"};
  want_key_outside(svg, key, 4);
  static const char *const pairs_key[] = {"failure rate", "95 % Wilson interval"};
  snprintf(svg, sizeof svg, "%s/cycle_pairs.svg", dir);
  want_key_outside(svg, pairs_key, 2);
  want_no_text_overlap(svg);
  static const char *const work_key[] = {"mean over the vehicles", "p99 over the vehicles"};
  snprintf(svg, sizeof svg, "%s/cycle_work.svg", dir);
  want_key_outside(svg, work_key, 2);
  want_no_text_overlap(svg);
  rc_rm_tree(dir);

}

/* `railcal cycle FILE --vehicles 2 --out db`, then `railcal report db` into a new
 * directory dir (64 bytes): its page (malloc'ed); *report, when given, the report
 * command's run */
static char *cycle_report(rc_fx *fx, const char *file, const char *db, char *dir,
                          rc_cmd **report) {
  rc_cmd *c = RUN(fx, "cycle", file, "--vehicles", "2", "--out", db, "--quiet");
  want_exit_at(c, 0, __FILE__, __LINE__);
  snprintf(dir, 64, "/tmp/rc_report_cycle_XXXXXX");
  assert_non_null(mkdtemp(dir));
  c = RUN(fx, "report", db, "--out", dir);
  want_exit_at(c, 0, __FILE__, __LINE__);
  if (report) *report = c;
  char page[PATH_MAX];
  snprintf(page, sizeof page, "%s/report.html", dir);
  char *html = read_text(page);
  assert_non_null(html);
  return html;
}

/* `railcal report` of a cycle database shows the section; a sweep's does not */
static void test_report_command(void **state) {
  rc_fx *fx = *state;
  const char *file = cycle_file(fx), *db = fx_path(fx, "c.db");
  char dir[64];
  rc_cmd *c = NULL;
  char *html = cycle_report(fx, file, db, dir, &c);
  want_has_at("html", html, "<section id=\"cycle\">", __FILE__, __LINE__);
  /* the sweep part says what the summary of a cycle study is, and tries no rebuild */
  want_has_at("html", html, "A drive-cycle study: its summary table holds the cycle", __FILE__,
              __LINE__);
  assert_null(strstr(html, "cannot be rebuilt"));
  /* and shows no statistics table (its rows read "0 samples" for metrics the
   * database holds for every event) */
  const char *st = strstr(html, "<h2 id=\"statistics\">");
  assert_non_null(st);
  const char *next = strstr(st + 1, "<h2");
  const char *table = strstr(st, "<table>");
  assert_true(!table || (next && table > next));
  want_has_at("stdout", c->out, "the report covers the drive-cycle study\n", __FILE__, __LINE__);
  assert_null(strstr(c->out, "does not match"));
  /* the blocking assumption (Table 2's geometry: below 1 in every event), as the
   * terminal words it for a cycle */
  want_has_at("html", html, "<p class=\"note\">warning: blocking_safety T_c/T_I &lt; 1 in all ",
              __FILE__, __LINE__);
  want_has_at("html", html, "the failures per event and per 1000 km above are those of a ring",
              __FILE__, __LINE__);
  free(html);
  rc_rm_tree(dir);
  /* a plain sweep is no cycle study */
  const char *sweep = fx_path(fx, "s.db");
  c = RUN(fx, "batch", file, "--samples", "4", "--out", sweep, "--quiet");
  want_exit_at(c, 0, __FILE__, __LINE__);
  rc_store *s = NULL;
  rc_diag d = {{0}};
  assert_int_equal(rc_store_open_read(sweep, false, &s, &d), RC_OK);
  assert_false(rc_report_is_cycle(s));
  rc_store_close(s);
}

/* the sweep part of a cycle database's report: the cycle's conditions (gears,
 * speeds, oil, vehicle, event, time) are not spreads, so no card or inputs row
 * treats them as one; t_engage and the failed events point to the cycle's
 * section, where they are (the WLTC cold start: its 7 -> 6 events always fail) */
static void test_report_sweep_part(void **state) {
  rc_fx *fx = *state;
  const char *db = fx_path(fx, "w.db");
  char dir[64];
  char *html = cycle_report(fx, RC_SOURCE_DIR "/params/scenarios/wltc_cold_start_cycle.yaml", db,
                            dir, NULL);
  assert_null(strstr(html, "never engaged"));
  want_has_at("html", html, "<div class=\"v\">per target gear</div>", __FILE__, __LINE__);
  /* the card names a spread input or none, never a condition of the cycle */
  const char *card = strstr(html, "Which spread moves it most</div><div class=\"v\">");
  assert_non_null(card);
  card += strlen("Which spread moves it most</div><div class=\"v\">");
  assert_true(strncmp(card, "scenario.", 9) != 0 || strncmp(card, "scenario.z<", 11) == 0);
  assert_true(strncmp(card, "cycle.", 6) != 0);
  /* the inputs table lists the spreads, not the cycle's conditions */
  const char *inputs = strstr(html, "<h2 id=\"inputs\">");
  assert_non_null(inputs);
  const char *end = strstr(inputs, "<h2 id=\"worst\">");
  assert_non_null(end);
  const char *z = strstr(inputs, "<code class=\"k\">scenario.z</code>");
  assert_true(z && z < end);
  static const char *const conditions[] = {"cycle.vehicle", "cycle.event", "cycle.t",
                                           "scenario.current_gear", "scenario.target_gear",
                                           "scenario.w_cc", "scenario.w_oc", "scenario.T_oil"};
  for (size_t k = 0; k < sizeof conditions / sizeof conditions[0]; k++) {
    char cell[96];
    snprintf(cell, sizeof cell, "<code class=\"k\">%s</code>", conditions[k]);
    const char *at = strstr(inputs, cell);
    if (at && at < end) fail_msg("the inputs table lists the cycle's %s", conditions[k]);
  }
  want_has_at("html", end, "its first failed events, each with the command", __FILE__, __LINE__);
  assert_null(strstr(end, "<p>No samples.</p>"));
  /* nor does the failure-rate plot by input have a panel for them */
  char gp[PATH_MAX];
  snprintf(gp, sizeof gp, "%s/blockout_by_input.dat", dir);
  char *text = read_text(gp);
  assert_non_null(text);
  assert_null(strstr(text, "scenario.T_oil"));
  assert_null(strstr(text, "cycle.event"));
  free(text);
  free(html);
  rc_rm_tree(dir);
}

#define T(f) cmocka_unit_test_setup_teardown(f, fx_setup, fx_teardown)

int main(void) {
  const struct CMUnitTest tests[] = {T(test_section_numbers), cmocka_unit_test(test_label_place),
                                     T(test_trace_labels),
                                     T(test_report_command), T(test_report_sweep_part)};
  return cmocka_run_group_tests(tests, NULL, NULL);
}

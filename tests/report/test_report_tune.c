/* test_report_tune.c - the tuning-run section of the report
 * (report/rc_report_tune.c) on a database whose tune_* tables are written
 * here by optimize's writer (rc_tune_db) with hand-picked numbers: the run is
 * read back (file, gains, history, validation), the cards show the objective
 * in ms and the block-out rates as the page formats them, the section lists
 * the tuned gains exactly as --set options, and the plots are made when
 * gnuplot is there. A database without tune tables has no tuning run. */
#include <stdlib.h>
#include <string.h>

#include "optimize/rc_tune_db.h"
#include "optimize/rc_tune_run.h"
#include "report/rc_report_tune.h"
#include "util/rc_report_fixture.h"

#define RC_TUNE_FILE RC_SOURCE_DIR "/params/scenarios/upshift_2_3_tune.yaml"

/* the tuned gains: values no short decimal reproduces */
static double rc_tuned_of(int i) { return 40.0 + (i + 1) / 3.0; }

/* a tuning database of the shipped upshift tune file: two evaluations, the
 * four validation rows */
static void write_tune_db(const char *path, int *n_gains, bool with_con) {
  rc_tune_job *job = NULL;
  rc_diag diag = {{0}};
  rc_status st = rc_tune_job_load(&job, RC_TUNE_FILE, &diag);
  if (st == RC_OK) st = rc_tune_job_prepare(job, &diag);
  if (st != RC_OK) print_error("%s\n", diag.msg);
  assert_int_equal(st, RC_OK);
  rc_tune_spec *spec = job->spec;
  if (with_con) {
    /* v_ring p99 <= 0.5 m/s: met on the tuning set, broken on the validation set */
    spec->n_con = 1;
    spec->con[0] = (rc_tune_constraint){.metric = RC_TUNE_M_v_ring, .stat = RC_TUNE_CS_P99,
                                        .bound = 0.5, .text = "0.5 m/s"};
  }
  rc_tune_db *db = NULL;
  st = rc_tune_db_create(path, RC_TUNE_FILE, "CRS2_LM+BOBYQA", spec, &db, &diag);
  if (st != RC_OK) print_error("%s\n", diag.msg);
  assert_int_equal(st, RC_OK);
  double x[RC_TUNE_MAX], tuned[RC_TUNE_MAX];
  for (int i = 0; i < spec->n; i++) {
    x[i] = spec->t[i].start;
    tuned[i] = rc_tuned_of(i);
  }
  rc_optim_point p = {.eval = 1, .stage = 0, .x = x};
  p.f.objective = 0.2;
  p.f.aux[RC_TUNE_AUX_MEAN] = 0.19;
  p.f.aux[RC_TUNE_AUX_P95] = 0.24;
  p.f.aux[RC_TUNE_AUX_BLOCKOUT] = 0.25;
  assert_int_equal(rc_tune_db_history(db, &p, "start", &diag), RC_OK);
  p.eval = 2;
  p.x = tuned;
  p.f.objective = 0.15;
  assert_int_equal(rc_tune_db_history(db, &p, "CRS2_LM", &diag), RC_OK);
  rc_tune_figures f[4];
  for (int i = 0; i < 4; i++) {
    memset(&f[i], 0, sizeof f[i]);
    f[i].n = i < 2 ? 8 : 16;
    f[i].objective = (i % 2 ? 0.15 : 0.2) + (i >= 2 ? 0.01 : 0);
    f[i].mean_t_engage = 0.19;
    f[i].p95_t_engage = 0.24;
    f[i].blockout_rate = i % 2 ? 0.125 : 0.25;
    f[i].blockout_lo = 0.0;
    f[i].blockout_hi = 0.5;
    if (with_con) {
      static const double v[4] = {0.25, 0.375, 0.25, 0.625};
      f[i].n_con = 1;
      f[i].con_value[0] = v[i];
      f[i].con_margin[0] = 0.5 - v[i];
      f[i].con_ok[0] = v[i] <= 0.5;
    }
  }
  assert_int_equal(rc_tune_db_finish(db, tuned, &f[0], &f[1], &f[2], &f[3], "done", &diag), RC_OK);
  rc_tune_db_close(db);
  *n_gains = spec->n;
  rc_tune_job_free(job);
}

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

static void test_tune_section(void **state) {
  fixture *fx = *state;
  char path[RC_P];
  int n_gains = 0;
  write_tune_db(fpath(fx, "tune.db", path), &n_gains, false);
  rc_store *s = NULL;
  rc_diag diag = {{0}};
  assert_int_equal(rc_store_open_read(path, true, &s, &diag), RC_OK);
  rc_rep_tune *t = NULL;
  rc_status st = rc_rep_tune_load(s, &t, &diag);
  if (st != RC_OK) print_error("%s\n", diag.msg);
  assert_int_equal(st, RC_OK);
  assert_non_null(t);
  assert_string_equal(rc_rep_tune_param_file(t), RC_TUNE_FILE);

  /* the cards: the validation set's objective 210 -> 160 ms, 25 % -> 12.5 % */
  char *cards = section(t, NULL, true);
  assert_has(cards, "210 → 160 ms");
  assert_has(cards, "validation sample set (n = 16)");
  assert_has(cards, "25.00 % → 12.50 %");
  free(cards);

  /* the section: the tuned gains exactly, as --set options */
  rc_plot_list l = {0};
  rc_rep_ctx c = {.store = s, .dir = fx->dir, .plots = &l, .diag = &diag};
  char *html = section(t, &c, false);
  assert_has(html, "<h2 id=\"tuning\">Tuning run</h2>");
  assert_has(html, "railcal batch " RC_TUNE_FILE);
  assert_has(html, "--set controller.presync.Kp=40.333333333333336");
  int sets = 0;
  for (const char *at = html; (at = strstr(at, " --set ")); at++) sets++;
  assert_int_equal(sets, n_gains);
  /* no plot made: no figure */
  assert_null(strstr(html, "<figure"));
  free(html);

  /* the plots, with gnuplot */
  char gnuplot[RC_P];
  if (rc_gnuplot_find(gnuplot, sizeof gnuplot)) {
    c.gnuplot = gnuplot;
    st = rc_rep_tune_plots(&c, t);
    if (st != RC_OK) print_error("%s\n", diag.msg);
    assert_int_equal(st, RC_OK);
    assert_true(made(&l, "tune_convergence"));
    assert_true(made(&l, "tune_before_after"));
    assert_true(made(&l, "tune_gains"));
    want_plot(fx->dir, "tune_convergence");
    html = section(t, &c, false);
    assert_has(html, "data-file=\"tune_convergence.png\""); /* embedded, the file beside */
    free(html);
  }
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
  rc_diag diag = {{0}};
  assert_int_equal(rc_store_open_read(path, true, &s, &diag), RC_OK);
  rc_rep_tune *t = NULL;
  assert_int_equal(rc_rep_tune_load(s, &t, &diag), RC_OK);
  rc_plot_list l = {0};
  rc_rep_ctx c = {.store = s, .dir = fx->dir, .plots = &l, .diag = &diag};
  char *html = section(t, &c, false);
  assert_has(html, "<h3>Constraints</h3>");
  assert_has(html, "v_ring p99 ≤ 0.5 m/s");
  assert_has(html, "<td class=\"n\">0.25 (+0.25)</td><td class=\"n\">0.375 (+0.125)</td>"
                   "<td class=\"n\">0.25 (+0.25)</td><td class=\"n\">0.625 (-0.125) ✗</td>");
  assert_has(html, "<b>Not validated:</b> the tuned gains meet 1 constraint on the tuning set");
  free(html);
  rc_rep_tune_free(t);
  rc_store_close(s);
}

/* a file without tune tables: no tuning run, no error */
static void test_no_tune_tables(void **state) {
  fixture *fx = *state;
  char path[RC_P];
  fpath(fx, "empty.db", path);
  FILE *f = fopen(path, "wb");
  assert_non_null(f);
  fclose(f);
  rc_store *s = NULL;
  rc_diag diag = {{0}};
  assert_int_equal(rc_store_open_read(path, true, &s, &diag), RC_OK);
  rc_rep_tune *t = (rc_rep_tune *)&diag;
  assert_int_equal(rc_rep_tune_load(s, &t, &diag), RC_OK);
  assert_null(t);
  rc_store_close(s);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_tune_section, setup, teardown),
      cmocka_unit_test_setup_teardown(test_no_tune_tables, setup, teardown),
      cmocka_unit_test_setup_teardown(test_tune_constraints, setup, teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

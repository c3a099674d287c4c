/* test_trace_plot.c - the trace plots of `railcal sim --trace` files
 * (report/rc_trace_plot.c): two engagements of the downshift simulated here
 * and overlaid in every figure (valid PNG and SVG, data and script beside
 * them, legends and phase boundaries), and the errors (a missing file, a bad
 * phase on a named line, a file that is not a trace). */
#include <stdlib.h>
#include <string.h>

#include "core/rc_sim.h"
#include "report/rc_trace_plot.h"
#include "util/rc_fixture.h"
#include "util/rc_report_fixture.h"

#include "svg_layout.h"

/* ---- traces ---- */

static void trace_csv(void *user, const rc_trace_row *r) {
  fprintf(user, "%.9g,%s,%s,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", r->t,
          rc_phase_name(r->phase), rc_ctrl_state_name(r->ctrl), r->I, r->p, r->F, r->x, r->v,
          r->w_sl, r->w_tg, r->T_cone, r->T_cd, r->N);
}

/* one engagement of the downshift at z [mm] into path, as railcal sim --trace writes it */
static void write_trace(const char *path, const char *z) {
  char set[64];
  snprintf(set, sizeof set, "scenario.z=%s", z);
  const char *sets[] = {set};
  rc_model *m = rc_fixture_model(RC_DOWNSHIFT, sets, 1);
  rc_data *d = calloc(1, sizeof *d);
  assert_non_null(d);
  FILE *f = fopen(path, "w");
  assert_non_null(f);
  fputs("t,phase,ctrl,I,p,F,x,v,w_sl,w_tg,T_cone,T_cd,N\n", f);
  rc_trace tr = {trace_csv, f};
  rc_inputs in = rc_inputs_nominal(m);
  rc_run(m, &in, d, &tr);
  assert_int_equal(fclose(f), 0);
  free(d);
  free(m);
}

static void test_trace_plot_overlaid(void **state) {
  fixture *f = *state;
  char a[RC_P], b[RC_P], dir[RC_P], p[RC_P + 64];
  write_trace(fpath(f, "zm3.csv", a), "-3");
  write_trace(fpath(f, "z2.csv", b), "2");
  fpath(f, "plots", dir);
  const char *files[] = {a, b}, *labels[] = {"z = -3 mm", NULL};
  rc_plot_list l;
  rc_diag diag = {{0}};
  rc_status st = rc_trace_plot(files, 2, labels, NULL, dir, &l, &diag);
  if (st != RC_OK) print_error("%s\n", diag.msg);
  assert_int_equal(st, RC_OK);
  static const char *const want[] = {"trace_force", "trace_position", "trace_speed",
                                     "trace_overview"};
  assert_int_equal(l.n, 4);
  for (int i = 0; i < 4; i++) {
    assert_true(made(&l, want[i]));
    want_plot(dir, want[i]);
  }
  /* both traces in every data file, the labels (the second one from its file name) in
   * the legends, the phase boundaries marked */
  snprintf(p, sizeof p, "%s/trace_position.dat", dir);
  char *dat = read_all(p);
  assert_has(dat, "# trace 1: z = -3 mm");
  assert_has(dat, "# trace 2: z2");
  free(dat);
  snprintf(p, sizeof p, "%s/trace_position.gp", dir);
  char *gp = read_all(p);
  assert_has(gp, "index 1 using 1:2");
  assert_has(gp, "set arrow from");
  assert_has(gp, "\"P2\"");
  assert_has(gp, "\"P4\"");
  free(gp);
  snprintf(p, sizeof p, "%s/trace_speed.gp", dir);
  gp = read_all(p);
  assert_has(gp, "w_tg gear");
  free(gp);
  /* the keys stand outside the plot areas (the force key sat over P4, where the
   * traces differ, and below the plot over the x label), no text over another */
  static const char *const key[] = {"z = -3 mm", "z2"};
  static const char *const speed_key[] = {"z = -3 mm: w_sl sleeve", "z2: w_tg gear"};
  static const char *const overview_key[] = {"z = -3 mm", "z2", "z = -3 mm: w_sl", "z2: w_tg"};
  snprintf(p, sizeof p, "%s/trace_force.svg", dir);
  want_key_outside(p, key, 2);
  snprintf(p, sizeof p, "%s/trace_position.svg", dir);
  want_key_outside(p, key, 2);
  snprintf(p, sizeof p, "%s/trace_speed.svg", dir);
  want_key_outside(p, speed_key, 2);
  snprintf(p, sizeof p, "%s/trace_overview.svg", dir);
  want_key_outside(p, overview_key, 4);
  for (int i = 0; i < 4; i++) {
    snprintf(p, sizeof p, "%s/%s.svg", dir, want[i]);
    want_no_text_overlap(p);
  }
}

static void test_trace_plot_errors(void **state) {
  fixture *f = *state;
  char bad[RC_P], dir[RC_P];
  rc_plot_list l;
  rc_diag diag = {{0}};
  fpath(f, "tplots", dir);
  const char *missing[] = {fpath(f, "nope.csv", bad)};
  assert_int_equal(rc_trace_plot(missing, 1, NULL, NULL, dir, &l, &diag), RC_ERR_IO);

  FILE *t = fopen(fpath(f, "bad.csv", bad), "w");
  fputs(
      "t,phase,ctrl,I,p,F,x,v,w_sl,w_tg,T_cone,T_cd,N\n0,P1,PRESYNC,0,0,0,0,0,0,0,0,0,0\n"
      "0.1,P7,PRESYNC,0,0,0,0,0,0,0,0,0,0\n",
      t);
  fclose(t);
  const char *files[] = {bad};
  assert_int_equal(rc_trace_plot(files, 1, NULL, NULL, dir, &l, &diag), RC_ERR_VALUE);
  assert_has(diag.msg, "bad.csv:3");
  assert_has(diag.msg, "P7");

  t = fopen(bad, "w");
  fputs("a,b,c\n1,2,3\n", t);
  fclose(t);
  assert_int_equal(rc_trace_plot(files, 1, NULL, NULL, dir, &l, &diag), RC_ERR_VALUE);
  assert_has(diag.msg, "bad.csv:1");
  assert_has(diag.msg, "not a trace");
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_trace_plot_overlaid, setup, teardown),
      cmocka_unit_test_setup_teardown(test_trace_plot_errors, setup, teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

/* test_tune_print.c - a tune's banner, text report and JSON object
 * (optimize/rc_tune_print.c) of one small run in this process: the JSON parses
 * and carries the outcome's own numbers (evaluations, gains, figures, outputs),
 * the front only when one is given (its points with their bounds and files), and
 * the text report names the same gains, the front table and the files written. */
#include <stdlib.h>
#include <string.h>

#include "optimize/rc_tune_print.h"
#include "util/rc_cli_fixture.h"

#define RC_DOWNSHIFT_FILE RC_SOURCE_DIR "/params/scenarios/downshift_3_2_supervisor.yaml"

/* a run of 6 fixed samples, 8 validation samples, three evaluations, with one constraint */
static rc_status run(rc_fx *fx, rc_tune_job **job, rc_tune_outcome *r, rc_diag *diag) {
  char text[4096];
  snprintf(text, sizeof text,
           "base: %s\n"
           "spread:\n"
           "  scenario.z: uniform(-pitch/2, pitch/2)\n"
           "tune:\n"
           "  samples: 6\n"
           "  maxeval: 3\n"
           "  algorithm: COBYLA\n"
           "  validation: {samples: 8}\n"
           "  constraints:\n"
           "    v_ring: {max: 1.2 m/s}\n"
           "  tunables:\n"
           "    controller.presync.Kp: {lower: 40, upper: 200}\n",
           RC_DOWNSHIFT_FILE);
  rc_status st = rc_tune_job_load(job, fx_write(fx, "print.yaml", text), diag);
  if (st == RC_OK) st = rc_tune_job_prepare(*job, diag);
  if (st != RC_OK) return st;
  (*job)->out = fx_path(fx, "print_t.yaml");
  (*job)->dcm = fx_path(fx, "print_t.dcm");
  (*job)->history = fx_path(fx, "print_t_history.csv");
  return rc_tune_job_run(*job, r, diag);
}

/* what a printer writes, as text (owned by the caller) */
typedef void (*printer)(FILE *, const rc_tune_job *, const rc_tune_outcome *,
                        const rc_tune_front *);
static char *printed(printer p, const rc_tune_job *job, const rc_tune_outcome *r,
                     const rc_tune_front *f) {
  char *text = NULL;
  size_t len = 0;
  FILE *m = open_memstream(&text, &len);
  assert_non_null(m);
  p(m, job, r, f);
  assert_int_equal(fclose(m), 0);
  return text;
}

/* a two-point front made by hand from the run's gains */
static void fake_front(const rc_tune_outcome *r, rc_tune_front *f) {
  memset(f, 0, sizeof *f);
  f->name = "v_ring:max";
  f->con = 0;
  f->k = 2;
  for (int i = 0; i < 2; i++) {
    f->pts[i].bound = 1.2 - 0.25 * i;
    f->pts[i].x[0] = r->tuned[0];
    f->pts[i].evaluations = 3 + i;
    f->pts[i].in = r->sum.in_after;
    f->pts[i].val = r->sum.val_after;
    snprintf(f->pts[i].overlay, sizeof f->pts[i].overlay, "t_front%d.yaml", i + 1);
    snprintf(f->pts[i].dcm, sizeof f->pts[i].dcm, "t_front%d.dcm", i + 1);
  }
}

static void test_json(void **state) {
  rc_fx *fx = *state;
  rc_tune_job *job = NULL;
  rc_tune_outcome r;
  rc_diag diag = {{0}};
  rc_status st = run(fx, &job, &r, &diag);
  if (st != RC_OK) print_error("%s\n", diag.msg);
  assert_int_equal(st, RC_OK);
  char *text = printed(rc_tune_print_json, job, &r, NULL);
  assert_true(strlen(text) > 0 && text[strlen(text) - 1] == '\n');
  const rc_jvalue *j = fx_json(fx, text);
  assert_string_equal(jstr(j, "file"), job->file);
  assert_string_equal(jstr(j, "algorithm"), "COBYLA");
  assert_string_equal(jstr(j, "status"), "done");
  assert_true(jnum(j, "evaluations") == r.res.evaluations);
  assert_true(jnum(j, "best_eval") == r.best_eval);
  /* the gains as the outcome holds them */
  const rc_jvalue *t = rc_json_member(j, "tunables");
  assert_non_null(t);
  assert_int_equal(t->n, 1);
  assert_string_equal(jstr(&t->values[0], "key"), "controller.presync.Kp");
  assert_true(jnum(&t->values[0], "tuned") == r.tuned[0]);
  assert_true(jnum(rc_json_member(j, "start"), "controller.presync.Kp") == r.start[0]);
  /* the figures on both sets, the constraint's value */
  const rc_jvalue *in = rc_json_member(rc_json_member(j, "in_sample"), "after");
  assert_true(jnum(in, "n") == 6);
  assert_true(jnum(in, "objective") == r.sum.in_after.objective);
  assert_true(jnum(rc_json_member(rc_json_member(j, "validation"), "before"), "n") == 8);
  const rc_jvalue *c = rc_json_member(j, "constraints");
  assert_non_null(c);
  /* the label in the unit railcal sim prints v_ring in (the file said 1.2 m/s);
   * the numbers stay SI */
  assert_string_equal(jstr(&c->values[0], "label"), "v_ring max <= 1200 mm/s");
  assert_string_equal(jstr(&c->values[0], "unit"), "m/s");
  assert_close(jnum(&c->values[0], "bound"), 1.2, 1e-15);
  assert_string_equal(jstr(rc_json_member(j, "outputs"), "overlay"), job->out);
  /* no front given: no "front" member */
  assert_null(rc_json_member(j, "front"));
  free(text);

  /* a front: its points with bounds, files and gains */
  rc_tune_front *f = malloc(sizeof *f);
  assert_non_null(f);
  fake_front(&r, f);
  text = printed(rc_tune_print_json, job, &r, f);
  j = fx_json(fx, text);
  const rc_jvalue *front = rc_json_member(j, "front");
  assert_non_null(front);
  assert_string_equal(jstr(front, "metric"), "v_ring");
  assert_string_equal(jstr(front, "stat"), "max");
  const rc_jvalue *pts = rc_json_member(front, "points");
  assert_int_equal(pts->n, 2);
  assert_close(jnum(&pts->values[1], "bound"), 0.95, 1e-12);
  assert_true(jnum(&pts->values[1], "evaluations") == 4);
  assert_string_equal(jstr(&pts->values[1], "dcm"), "t_front2.dcm");
  assert_true(jnum(rc_json_member(&pts->values[0], "tuned"), "controller.presync.Kp") ==
              r.tuned[0]);
  free(text);
  free(f);
  rc_tune_job_free(job);
}

static void test_text(void **state) {
  rc_fx *fx = *state;
  rc_tune_job *job = NULL;
  rc_tune_outcome r;
  rc_diag diag = {{0}};
  assert_int_equal(run(fx, &job, &r, &diag), RC_OK);
  char *text = printed(rc_tune_print_text, job, &r, NULL);
  /* the first line, the tunable's row with its bounds, the sets, the constraint */
  char want[512];
  snprintf(want, sizeof want, "railcal tune %s: COBYLA, %d evaluations in ", job->file,
           r.res.evaluations);
  assert_non_null(strstr(text, want));
  assert_non_null(line_starting(text, "  controller.presync.Kp"));
  /* the objective, a time, in ms as t_engage: 1000 x the SI value */
  const char *in_after = line_starting(text, "  in-sample   after ");
  assert_non_null(in_after);
  snprintf(want, sizeof want, " %.6g ms ", 1e3 * r.sum.in_after.objective);
  assert_non_null(strstr(in_after, want));
  assert_non_null(line_starting(text, "  validation  before"));
  /* the constraint in mm/s, as railcal sim and the batch summary print v_ring:
   * its bound (1.2 m/s in the file), unit and the values 1000 x SI */
  const char *con = line_starting(text, "  v_ring max <= 1200 mm/s");
  assert_non_null(con);
  snprintf(want, sizeof want, " mm/s  ");
  assert_non_null(strstr(con, want));
  snprintf(want, sizeof want, " %.5g (", 1e3 * r.sum.in_after.con_value[0]);
  assert_non_null(strstr(con, want));
  assert_null(strstr(text, " m/s"));
  assert_null(strstr(text, "trade-off front"));
  snprintf(want, sizeof want, "\nwrote %s (railcal sim %s), %s, %s\n", job->out, job->out,
           job->dcm, job->history);
  assert_non_null(strstr(text, want));
  /* constraints met: no line about gains that break them */
  assert_true(r.sum.in_after.con_all_ok);
  assert_null(strstr(text, "break a constraint on the sample set"));
  free(text);
  /* gains that break one: it says how many were evaluated and how the optimizer
   * stopped (3 evaluations of maxeval 3 prove nothing about the bounds) */
  r.sum.in_after.con_all_ok = false;
  text = printed(rc_tune_print_text, job, &r, NULL);
  snprintf(want, sizeof want,
           "  the tuned gains break a constraint on the sample set (marked !): none of the %d "
           "evaluated gains met them all (the optimizer: %s); more evaluations",
           r.sum.evaluations, r.sum.reason);
  assert_non_null(strstr(text, want));
  assert_non_null(strstr(r.sum.reason, "maxeval"));
  assert_null(strstr(text, "no gains within the bounds"));
  r.sum.in_after.con_all_ok = true;
  free(text);
  /* with a front: its table, a row per point with its overlay */
  rc_tune_front *f = malloc(sizeof *f);
  assert_non_null(f);
  fake_front(&r, f);
  text = printed(rc_tune_print_text, job, &r, f);
  assert_non_null(
      strstr(text, "\n  trade-off front: objective [ms] against v_ring max [mm/s]\n"));
  assert_non_null(line_starting(text, "  start "));
  const char *row = line_starting(text, "  2 ");
  assert_non_null(row);
  assert_non_null(strstr(row, "t_front2.yaml"));
  /* its bound 0.95 m/s as 950 mm/s, its objective in ms */
  assert_non_null(strstr(row, " 950 "));
  snprintf(want, sizeof want, " %.6g ", 1e3 * f->pts[1].in.objective);
  assert_non_null(strstr(row, want));
  free(text);
  free(f);
  /* the banner: the file, the tunables, the algorithm and the sample set */
  char *banner = NULL;
  size_t len = 0;
  FILE *m = open_memstream(&banner, &len);
  assert_non_null(m);
  rc_tune_print_banner(m, job);
  fclose(m);
  snprintf(want, sizeof want, "railcal tune %s: 1 tunables, COBYLA, mean of t_engage over 6 "
           "samples (", job->file);
  assert_non_null(strstr(banner, want));
  free(banner);
  rc_tune_job_free(job);
}

/* a gain near its bound: a note in the text and "near_bound" in the JSON, not a
 * verdict (at_bound stays null). Kp in [40, 200] A/m (range 160): 40.8 A/m is
 * 0.5 % of the range above the lower bound, 43.2 A/m 2 %; 199.2 A/m 0.5 % below
 * the upper */
static void test_near_bound(void **state) {
  rc_fx *fx = *state;
  rc_tune_job *job = NULL;
  rc_tune_outcome r;
  rc_diag diag = {{0}};
  assert_int_equal(run(fx, &job, &r, &diag), RC_OK);
  assert_true(r.sum.in_after.visits[RC_TS_PRESYNC] > 0);
  const struct {
    double kp;
    const char *near, *line;
  } cases[] = {
      {40.8, "lower", "\n  near its lower bound: controller.presync.Kp = 40.8 A/m, 0.5 % of its "
                      "range above it (6 of 6 samples ran PRESYNC); the optimum may lie past it"},
      {199.2, "upper", "\n  near its upper bound: controller.presync.Kp = 199.2 A/m, 0.5 % of its "
                       "range below it (6 of 6 samples ran PRESYNC)"},
      {43.2, NULL, NULL}};
  for (int k = 0; k < 3; k++) {
    r.tuned[0] = cases[k].kp;
    char *text = printed(rc_tune_print_text, job, &r, NULL);
    if (cases[k].line)
      assert_non_null(strstr(text, cases[k].line));
    else
      assert_null(strstr(text, "near its"));
    assert_null(strstr(text, "at its lower bound"));
    assert_null(strstr(text, "at its upper bound"));
    free(text);
    text = printed(rc_tune_print_json, job, &r, NULL);
    const rc_jvalue *t = rc_json_member(fx_json(fx, text), "tunables");
    assert_non_null(t);
    const rc_jvalue *nb = rc_json_member(&t->values[0], "near_bound");
    assert_non_null(nb);
    if (cases[k].near) {
      assert_int_equal(nb->type, RC_J_STRING);
      assert_string_equal(nb->string, cases[k].near);
    } else {
      assert_int_equal(nb->type, RC_J_NULL);
    }
    want_jnull(&t->values[0], "at_bound");
    free(text);
  }
  rc_tune_job_free(job);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_json, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_text, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_near_bound, fx_setup, fx_teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

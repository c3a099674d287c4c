/* test_tune_run.c - the tuning workflow (optimize/rc_tune_run.c) through its
 * three steps on a small problem (6 fixed samples, 8 validation samples, four
 * evaluations at most): the caller's change to the spec is used, the best gains are at
 * least as good as the start on the fixed set (the start is evaluated first),
 * the in-sample figures are the history's numbers, the outputs are written,
 * the run is bit-identical with one and with three threads, and a stop
 * requested before the start ends it without gains. */
#include <sys/stat.h>

#include "optimize/rc_tune_run.h"
#include "util/rc_cli_fixture.h"

#define RC_DOWNSHIFT_FILE RC_SOURCE_DIR "/params/scenarios/downshift_3_2_supervisor.yaml"

static const char *tune_file(rc_fx *fx) {
  char text[4096];
  snprintf(text, sizeof text,
           "base: %s\n"
           "spread:\n"
           "  scenario.z: uniform(-pitch/2, pitch/2)\n"
           "  clutch_drag.mu_cd: ±20%%\n"
           "tune:\n"
           "  samples: 6\n"
           "  maxeval: 50\n"
           "  validation: {samples: 8}\n"
           "  tunables:\n"
           "    controller.presync.Kp: {lower: 10, upper: 300}\n"
           "    controller.index.Ki: {lower: 0, upper: 1.0e5}\n",
           RC_DOWNSHIFT_FILE);
  return fx_write(fx, "tune.yaml", text);
}

/* one run with threads threads into files prefix.* of the fixture */
static rc_status run(rc_fx *fx, const char *prefix, int threads, volatile sig_atomic_t *stop,
                     rc_tune_job **job, rc_tune_outcome *r, rc_diag *diag) {
  char name[64];
  rc_status st = rc_tune_job_load(job, tune_file(fx), diag);
  if (st != RC_OK) return st;
  /* the caller's change: four evaluations instead of the section's 50 */
  (*job)->spec->maxeval = 4;
  st = rc_tune_job_prepare(*job, diag);
  if (st != RC_OK) return st;
  snprintf(name, sizeof name, "%s.yaml", prefix);
  (*job)->out = fx_path(fx, name);
  snprintf(name, sizeof name, "%s.dcm", prefix);
  (*job)->dcm = fx_path(fx, name);
  snprintf(name, sizeof name, "%s_history.csv", prefix);
  (*job)->history = fx_path(fx, name);
  (*job)->threads = threads;
  (*job)->stop = stop;
  return rc_tune_job_run(*job, r, diag);
}

static bool exists(const char *path) {
  struct stat sb;
  return stat(path, &sb) == 0 && sb.st_size > 0;
}

static void test_run(void **state) {
  rc_fx *fx = *state;
  rc_tune_job *job = NULL;
  rc_tune_outcome r;
  rc_diag diag = {{0}};
  rc_status st = run(fx, "a", 1, NULL, &job, &r, &diag);
  if (st != RC_OK) print_error("%s\n", diag.msg);
  assert_int_equal(st, RC_OK);
  assert_string_equal(r.status, "done");
  assert_false(r.stopped);
  /* at most maxeval (split between the global and the local stage), the start
   * and at least one more */
  assert_true(r.res.evaluations >= 2 && r.res.evaluations <= 4);
  assert_true(r.best_eval >= 1 && r.best_eval <= r.res.evaluations);
  assert_string_equal(rc_tune_job_algorithm(job), "CRS2_LM+BOBYQA");
  /* the start as given, the best no worse than it on the fixed set */
  assert_true(r.start[0] == job->spec->t[0].start);
  assert_true(r.start[1] == job->spec->t[1].start);
  assert_true(r.sum.in_after.objective <= r.sum.in_before.objective);
  for (int i = 0; i < 2; i++)
    assert_true(r.tuned[i] >= job->spec->t[i].lower && r.tuned[i] <= job->spec->t[i].upper);
  assert_int_equal(r.sum.in_before.n, 6);
  assert_int_equal(r.sum.val_after.n, 8);
  assert_true(exists(job->out));
  assert_true(exists(job->dcm));
  assert_true(exists(job->history));
  /* the history: a header and one row per evaluation */
  char *h = read_text(job->history);
  assert_non_null(h);
  int rows = 0;
  for (const char *c = h; *c; c++) rows += *c == '\n';
  free(h);
  assert_true(rows >= r.res.evaluations + 1);

  /* three threads: the same gains and figures, bit for bit */
  rc_tune_job *job3 = NULL;
  rc_tune_outcome r3;
  st = run(fx, "b", 3, NULL, &job3, &r3, &diag);
  assert_int_equal(st, RC_OK);
  assert_memory_equal(r3.tuned, r.tuned, 2 * sizeof(double));
  assert_int_equal(r3.best_eval, r.best_eval);
  assert_memory_equal(&r3.sum.in_after.objective, &r.sum.in_after.objective, sizeof(double));
  assert_memory_equal(&r3.sum.val_after.objective, &r.sum.val_after.objective, sizeof(double));
  assert_memory_equal(&r3.sum.val_before.blockout_hi, &r.sum.val_before.blockout_hi,
                      sizeof(double));
  rc_tune_job_free(job3);
  rc_tune_job_free(job);
}

/* a stop requested before the first evaluation: no gains, nothing written */
static void test_stopped_at_once(void **state) {
  rc_fx *fx = *state;
  rc_tune_job *job = NULL;
  rc_tune_outcome r;
  rc_diag diag = {{0}};
  volatile sig_atomic_t stop = 1;
  rc_status st = run(fx, "c", 1, &stop, &job, &r, &diag);
  if (st == RC_OK) {
    /* the start was evaluated before the flag was seen: the run is interrupted */
    assert_true(r.stopped);
    assert_string_equal(r.status, "interrupted");
    assert_int_equal(r.res.evaluations, 1);
  } else {
    assert_int_equal(r.failed_at, RC_TUNE_AT_OPTIMIZER);
    assert_string_equal(r.status, "interrupted");
    assert_int_equal(r.res.evaluations, 0);
    assert_false(exists(job->out));
  }
  rc_tune_job_free(job);
}

/* a bad file: the load names it; nothing to run */
static void test_bad_file(void **state) {
  rc_fx *fx = *state;
  rc_tune_job *job = NULL;
  rc_diag diag = {{0}};
  const char *bad = fx_write(fx, "bad.yaml", "base: /nonexistent/base.yaml\n");
  rc_status st = rc_tune_job_load(&job, bad, &diag);
  assert_true(st != RC_OK);
  assert_non_null(strstr(diag.msg, "/nonexistent/base.yaml"));
  rc_tune_job_free(job);
}

/* the shipped block-out example: its start calibration blocks out at both
 * points (a small set here), and the gains of docs/tune.md remove them */
static void test_blockout_example(void **state) {
  (void)state;
  rc_tune_job *job = NULL;
  rc_diag diag = {{0}};
  rc_status st = rc_tune_job_load(
      &job, RC_SOURCE_DIR "/params/scenarios/downshift_3_2_blockout_tune.yaml", &diag);
  if (st == RC_OK) st = rc_tune_job_prepare(job, &diag);
  if (st != RC_OK) print_error("%s\n", diag.msg);
  assert_int_equal(st, RC_OK);
  assert_int_equal(job->n_pts, 2);
  double w[2] = {1, 1};
  rc_tune_eval *e = NULL;
  st = rc_tune_eval_new_points(2, (const rc_param_set *const *)job->pt_set,
                               (const rc_spread_set *const *)job->pt_spread, w, job->spec,
                               job->spec->plan, 1, 24, 2, &e, &diag);
  assert_int_equal(st, RC_OK);
  double x[RC_TUNE_MAX];
  for (int i = 0; i < job->spec->n; i++) x[i] = job->spec->t[i].start;
  rc_tune_figures f;
  rc_tune_eval_run(e, x, &f);
  assert_true(rc_tune_eval_point(e, 0)->blockouts > 0);
  assert_true(rc_tune_eval_point(e, 1)->blockouts > 0);
  assert_false(f.con_all_ok);
  /* the tuned gains of docs/tune.md: no block-out, every constraint holds */
  const double tuned[4] = {48.4092, 208.795, 33976.6, 0.367486};
  rc_tune_eval_run(e, tuned, &f);
  assert_int_equal(f.blockouts, 0);
  assert_true(f.con_all_ok);
  assert_int_equal(f.visits[RC_TS_OVERRIDE], 0); /* I_override not identified */
  rc_tune_eval_free(e);
  rc_tune_job_free(job);
}

/* the fingerprint the ranks of an MPI job compare: the same for the same job,
 * another for another option, tunable bound, parameter or operating point */
static void test_fingerprint(void **state) {
  (void)state;
  const char *file = RC_SOURCE_DIR "/params/scenarios/downshift_3_2_blockout_tune.yaml";
  char fp[6][32];
  for (int k = 0; k < 6; k++) {
    rc_tune_job *job = NULL;
    rc_diag diag = {{0}};
    rc_status st = rc_tune_job_load(&job, file, &diag);
    if (st == RC_OK) {
      if (k == 2) job->spec->maxeval++;
      st = rc_tune_job_prepare(job, &diag);
    }
    if (st != RC_OK) print_error("%s\n", diag.msg);
    assert_int_equal(st, RC_OK);
    /* after prepare: the point check would refuse another bound */
    if (k == 3) job->spec->t[1].upper *= 1 + 1e-15;
    if (k == 4) job->set->p.k_spring *= 1.001;
    if (k == 5) job->pt_set[1]->p.k_spring *= 1.001;
    rc_tune_job_fingerprint(job, fp[k], sizeof fp[k]);
    assert_int_equal(strlen(fp[k]), 16);
    rc_tune_job_free(job);
  }
  assert_string_equal(fp[0], fp[1]);
  for (int k = 2; k < 6; k++)
    for (int m = 0; m < k; m++) assert_string_not_equal(fp[k], fp[m]);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_run, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_stopped_at_once, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_bad_file, fx_setup, fx_teardown),
      cmocka_unit_test(test_blockout_example),
      cmocka_unit_test(test_fingerprint),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

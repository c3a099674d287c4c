/* test_batch_models.c - the models a worker rebuilds per sample (batch/rc_batch.c
 * over params/rc_compile.c rc_model_rebuild) are byte for byte full compiles,
 * on every path that builds them: the shipped sweeps, the tuner's pattern, the
 * rare-event study and a drive-cycle study. */
#include <stdlib.h>
#include <string.h>

#include "batch/rc_batch.h"
#include "batch/rc_cycle_study.h"
#include "batch/rc_rare_study.h"
#include "params/rc_check.h"
#include "params/rc_cycle.h"
#include "util/rc_test.h"
#include "util/rc_tmpdir.h"

/* the counts of the seam, checked: n models compared, none different */
static void expect_models(uint64_t at_least) {
  uint64_t compared = 0, differ = 0;
  rc_batch_model_counts(&compared, &differ);
  if (differ) print_error("%llu of %llu models differ\n", (unsigned long long)differ,
                          (unsigned long long)compared);
  assert_true(differ == 0);
  assert_true(compared >= at_least);
}

static void ignore_row(void *user, uint64_t j, const rc_sample_row *row) {
  (void)user, (void)j, (void)row;
}

/* a file's set and spread, and the workers of a context over them */
typedef struct loaded {
  rc_param_set set;
  rc_spread_set spread;
} loaded;

static loaded *load(const char *name) {
  loaded *l = malloc(sizeof *l);
  assert_non_null(l);
  char path[512];
  snprintf(path, sizeof path, "%s/params/scenarios/%s", RC_SOURCE_DIR, name);
  rc_diag d = {{0}};
  rc_status st = rc_file_load_run(path, NULL, 0, &l->set, &l->spread, &d);
  if (st != RC_OK) print_error("%s: %s\n", path, d.msg);
  assert_int_equal(st, RC_OK);
  return l;
}

/* every shipped sweep and rare-event file through the lanes (2 threads, 64
 * lanes: each lane's model rebuilt over the last one) and the scalar engine,
 * mc and lhs */
static void test_shipped_sweeps(void **state) {
  (void)state;
  static const char *const files[] = {"downshift_3_2_sweep.yaml", "downshift_3_2_cold_sweep.yaml",
                                      "upshift_2_3_sweep.yaml", "rare/downshift_3_2_rare.yaml",
                                      "rare/downshift_3_2_ppm.yaml"};
  for (size_t f = 0; f < sizeof files / sizeof files[0]; f++) {
    loaded *l = load(files[f]);
    for (int e = 0; e < 2; e++) {
      rc_batch_ctx ctx;
      rc_diag d = {{0}};
      assert_int_equal(rc_batch_ctx_init(&ctx, &l->set, &l->spread, e ? RC_PLAN_LHS : RC_PLAN_MC,
                                         7, 400, &d),
                       RC_OK);
      ctx.engine = e ? RC_ENGINE_SCALAR : RC_ENGINE_LANES;
      rc_worker *w[2] = {rc_worker_new(&ctx), rc_worker_new(&ctx)};
      assert_true(w[0] && w[1]);
      rc_batch_check_models(true);
      rc_batch_map(&ctx, w, 2, 0, e ? 40 : 400, ignore_row, NULL);
      expect_models(e ? 40 : 400);
      rc_batch_check_models(false);
      rc_worker_free(w[0]);
      rc_worker_free(w[1]);
    }
    free(l);
  }
}

/* the tuner's pattern (optimize/rc_tune.c): one context and its workers, the
 * nominal changed under them between calls (each candidate's gains), the
 * workers' sets assigned afresh: the base the workers compiled is stale, the
 * models must not be */
static void test_tuner_pattern(void **state) {
  (void)state;
  loaded *l = load("downshift_3_2_tune.yaml");
  rc_param_set *cand = malloc(sizeof *cand);
  assert_non_null(cand);
  *cand = l->set;
  rc_batch_ctx ctx;
  rc_diag d = {{0}};
  assert_int_equal(rc_batch_ctx_init(&ctx, cand, &l->spread, RC_PLAN_MC, 3, 100, &d), RC_OK);
  rc_worker *w[2] = {rc_worker_new(&ctx), rc_worker_new(&ctx)};
  assert_true(w[0] && w[1]);
  rc_batch_check_models(true);
  for (int k = 0; k < 4; k++) {
    *cand = l->set;
    cand->p.presync_Kp *= 1.0 + 0.1 * k;
    cand->p.I_sync *= 1.0 - 0.05 * k;
    cand->p.t_ramp *= 1.0 + 0.2 * k;
    cand->p.dx1 *= 1.0 + 0.1 * k; /* a length: converted */
    assert_int_equal(rc_params_validate(cand, &d), RC_OK);
    for (int t = 0; t < 2; t++) w[t]->set = *cand;
    rc_batch_map(&ctx, w, 2, 0, 100, ignore_row, NULL);
  }
  expect_models(400);
  rc_batch_check_models(false);
  rc_worker_free(w[0]);
  rc_worker_free(w[1]);
  free(cand);
  free(l);
}

/* the rare-event study (batch/rc_rare_study.c): its levels as job lists */
static void test_rare_study(void **state) {
  (void)state;
  loaded *l = load("rare/downshift_3_2_rare.yaml");
  char dir[64];
  snprintf(dir, sizeof dir, "/tmp/rc_batch_models_XXXXXX");
  assert_non_null(mkdtemp(dir));
  char path[128];
  snprintf(path, sizeof path, "%s/rare.db", dir);
  rc_rare_config c = {.set = &l->set, .spread = &l->spread, .opts = rc_subset_default_opts(),
                      .failure_set = RC_OUTCOME_BIT(RC_OUTCOME_SYNC_FAIL), .threads = 2,
                      .engine = RC_ENGINE_LANES, .out_path = path,
                      .param_file = RC_SOURCE_DIR "/params/scenarios/rare/downshift_3_2_rare.yaml",
                      .exe = "railcal", .version = "test"};
  c.opts.n_level = 100;
  c.opts.max_levels = 3;
  rc_rare_study s;
  rc_diag d = {{0}};
  rc_batch_check_models(true);
  rc_status st = rc_rare_run(&c, &s, &d);
  if (st != RC_OK) print_error("%s\n", d.msg);
  assert_int_equal(st, RC_OK);
  expect_models(100);
  rc_batch_check_models(false);
  rc_rare_study_free(&s);
  rc_rm_tree(dir);
  free(l);
}

/* a drive-cycle study (batch/rc_cycle_study.c): each job sets gears, speeds,
 * oil temperature and the per-gear values over the last job's set */
static void test_cycle_study(void **state) {
  (void)state;
  static const char name[] = "wltc_cold_start_cycle.yaml";
  loaded *l = load(name);
  char path[512];
  snprintf(path, sizeof path, "%s/params/scenarios/%s", RC_SOURCE_DIR, name);
  rc_cycle_spec *spec = malloc(sizeof *spec);
  assert_non_null(spec);
  rc_cycle_trace tr = {0};
  rc_cycle_events ev = {0};
  rc_diag d = {{0}};
  rc_status st = rc_cycle_read(path, spec, &d);
  if (st == RC_OK) st = rc_check_cycle_models(spec, &l->set, &l->spread, &d);
  if (st == RC_OK) st = rc_cycle_trace_read(spec->speed, &tr, &d);
  if (st == RC_OK) st = rc_cycle_events_make(spec, &l->set.p, &tr, &ev, &d);
  rc_cycle_jobs jobs;
  if (st == RC_OK) st = rc_cycle_jobs_init(&jobs, &l->set, &l->spread, spec, &ev, 5, 4, &d);
  if (st != RC_OK) print_error("%s\n", d.msg);
  assert_int_equal(st, RC_OK);
  uint64_t n = (uint64_t)ev.n * 4;
  if (n > 600) n = 600;
  rc_batch_ctx ctx;
  assert_int_equal(rc_batch_ctx_init(&ctx, &l->set, &l->spread, RC_PLAN_MC, 5, n, &d), RC_OK);
  rc_worker *w[2] = {rc_worker_new(&ctx), rc_worker_new(&ctx)};
  assert_true(w[0] && w[1]);
  rc_batch_check_models(true);
  rc_batch_eval(&ctx, w, 2, 0, n, rc_cycle_job, &jobs, ignore_row, NULL);
  expect_models(n / 2);
  rc_batch_check_models(false);
  rc_worker_free(w[0]);
  rc_worker_free(w[1]);
  rc_cycle_events_free(&ev);
  rc_cycle_trace_free(&tr);
  free(spec);
  free(l);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_shipped_sweeps),
      cmocka_unit_test(test_tuner_pattern),
      cmocka_unit_test(test_rare_study),
      cmocka_unit_test(test_cycle_study),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

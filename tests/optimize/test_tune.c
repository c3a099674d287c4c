/* test_tune.c - railcal's tuning objective (optimize/rc_tune.c): the figures
 * of a gain set over a fixed sample set are bit-identical for any thread count
 * and equal the samples run one by one; the statistics and penalties on
 * numbers worked out by hand; infeasible gains; the optimizer configured from
 * the spec; a short real tuning run that never leaves its bounds and repeats
 * its trace with the same seed. */
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "batch/rc_batch.h"
#include "optimize/rc_tune.h"
#include "params/rc_spread.h"
#include "params/rc_tune_spec.h"
#include "util/rc_test.h"

/* one tolerance for numbers that are computed, not copied */
#define TOL 1e-12

#define RC_DOWNSHIFT RC_SOURCE_DIR "/params/scenarios/downshift_3_2_supervisor.yaml"

/* a tuning file next to the shipped scenarios, written for the test */
typedef struct fx {
  char dir[64];
  char path[PATH_MAX];
  rc_param_set *set;
  rc_spread_set sp;
  rc_tune_spec spec;
  rc_diag diag;
} fx;

static const char rc_body[] =
    "spread:\n"
    "  scenario.z: uniform(-pitch/2, pitch/2)\n"
    "  clutch_drag.mu_cd: ±20%%\n"
    "tune:\n"
    "  samples: 24\n"
    "  maxeval: 10\n"
    "  algorithm: %s\n"
    "  w_blockout: 3\n"
    "  t_penalty: 0.8\n"
    "  validation: {samples: 30, seed: 9}\n"
    "  tunables:\n"
    "    controller.presync.Kp: {lower: 10, upper: 300}\n"
    "    controller.sync.I_sync0: {lower: 0.3, upper: 1.0}\n"
    "    controller.index.Kp: {lower: 50, upper: 1000}\n";

static void fx_load(fx *f, const char *algorithm) {
  char text[4096];
  int w = snprintf(text, sizeof text, "base: %s\n", RC_DOWNSHIFT);
  snprintf(text + w, sizeof text - (size_t)w, rc_body, algorithm);
  FILE *out = fopen(f->path, "wb");
  assert_non_null(out);
  fputs(text, out);
  assert_int_equal(fclose(out), 0);
  rc_status st = rc_params_load(f->path, NULL, 0, f->set, &f->diag);
  if (st == RC_OK) st = rc_spread_load(f->path, NULL, 0, f->set, &f->sp, &f->diag);
  if (st == RC_OK) st = rc_tune_spec_read(f->path, &f->spec, &f->diag);
  if (st == RC_OK) st = rc_tune_spec_resolve(&f->spec, f->set, &f->sp, &f->diag);
  if (st != RC_OK) print_error("%s\n", f->diag.msg);
  assert_int_equal(st, RC_OK);
}

static int setup(void **state) {
  fx *f = calloc(1, sizeof *f);
  if (!f) return -1;
  snprintf(f->dir, sizeof f->dir, "/tmp/rc_tune_XXXXXX");
  f->set = malloc(sizeof *f->set);
  if (!f->set || !mkdtemp(f->dir)) return -1;
  snprintf(f->path, sizeof f->path, "%s/tune.yaml", f->dir);
  *state = f;
  return 0;
}

static int teardown(void **state) {
  fx *f = *state;
  unlink(f->path);
  rmdir(f->dir);
  free(f->set);
  free(f);
  return 0;
}

static rc_tune_eval *rc_new_eval(fx *f, int64_t n, int threads, uint64_t seed) {
  rc_tune_eval *e = NULL;
  rc_status st = rc_tune_eval_new(f->set, &f->sp, &f->spec, f->spec.plan, seed, n, threads, &e,
                                  &f->diag);
  if (st != RC_OK) print_error("%s\n", f->diag.msg);
  assert_int_equal(st, RC_OK);
  return e;
}

/* ---- the evaluation ---- */

/* 1, 2 and 3 threads, and the samples one by one through rc_batch_sample */
static void test_threads_and_samples(void **state) {
  fx *f = *state;
  fx_load(f, "SBPLX");
  const int64_t n = 24;
  double x[3] = {123.456, 0.8, 321.0};
  rc_tune_figures fig[3];
  rc_tune_eval *e[3];
  for (int k = 0; k < 3; k++) {
    e[k] = rc_new_eval(f, n, k + 1, (uint64_t)f->spec.seed);
    rc_tune_eval_run(e[k], x, &fig[k]);
  }
  for (int k = 1; k < 3; k++) {
    assert_memory_equal(&fig[0].objective, &fig[k].objective, sizeof(double));
    assert_memory_equal(&fig[0].mean_t_engage, &fig[k].mean_t_engage, sizeof(double));
    assert_memory_equal(&fig[0].p95_t_engage, &fig[k].p95_t_engage, sizeof(double));
    for (int64_t i = 0; i < n; i++) {
      double a = rc_tune_eval_t_engage(e[0], i), b = rc_tune_eval_t_engage(e[k], i);
      assert_memory_equal(&a, &b, sizeof a);
    }
  }
  /* again: the same numbers (common random numbers) */
  rc_tune_figures again;
  rc_tune_eval_run(e[1], x, &again);
  assert_memory_equal(&again.objective, &fig[0].objective, sizeof(double));
  /* each sample alone, on the nominal set with the gains put in */
  rc_param_set *cand = malloc(sizeof *cand);
  assert_non_null(cand);
  *cand = *f->set;
  rc_tune_apply(&f->spec, x, &cand->p);
  rc_batch_ctx ctx;
  assert_int_equal(rc_batch_ctx_init(&ctx, cand, &f->sp, f->spec.plan, (uint64_t)f->spec.seed,
                                     (uint64_t)n, &f->diag),
                   RC_OK);
  rc_worker *w = rc_worker_new(&ctx);
  assert_non_null(w);
  double sum = 0;
  int64_t engaged = 0;
  for (int64_t i = 0; i < n; i++) {
    rc_sample_row row;
    rc_batch_sample(&ctx, w, (uint64_t)i, &row);
    assert_int_equal(row.res.outcome, rc_tune_eval_outcome(e[0], i));
    if (row.res.outcome == RC_OUTCOME_ENGAGED) {
      double t = rc_tune_eval_t_engage(e[0], i);
      assert_memory_equal(&row.res.t_engage, &t, sizeof t);
      sum += t;
      engaged++;
    }
  }
  assert_int_equal(engaged, fig[0].engaged);
  assert_true(engaged > 0);
  assert_close(sum / (double)engaged, fig[0].mean_t_engage, TOL);
  /* the objective: mean t (penalty for the others) + w_blockout * rate */
  double t_sum = sum + (double)(n - engaged) * f->spec.t_penalty;
  assert_close(fig[0].objective, t_sum / (double)n + 3.0 * fig[0].blockout_rate, TOL);
  rc_worker_free(w);
  free(cand);
  for (int k = 0; k < 3; k++) rc_tune_eval_free(e[k]);
}

/* gains that fail the parameter checks are not simulated */
static void test_infeasible(void **state) {
  fx *f = *state;
  fx_load(f, "SBPLX");
  rc_tune_eval *e = rc_new_eval(f, 8, 2, 1);
  double x[3] = {40, 1.5, 150}; /* I_sync0 above I_max = 1 A */
  rc_tune_figures fig;
  rc_tune_eval_run(e, x, &fig);
  assert_true(fig.infeasible);
  assert_true(fig.objective == 2 * 0.8 + 3);
  assert_true(fig.constraint == 0);
  assert_true(isnan(fig.mean_t_engage) && isnan(fig.blockout_rate));
  assert_non_null(strstr(fig.why, "I_max"));
  /* its samples are INVALID (not simulated, as batch's), none NUMERIC */
  for (int64_t i = 0; i < 8; i++) {
    assert_int_equal(rc_tune_eval_outcome(e, i), RC_OUTCOME_INVALID);
    assert_true(isnan(rc_tune_eval_t_engage(e, i)));
  }
  /* with a constraint, the worst constraint value */
  f->spec.has_max_blockout = true;
  f->spec.max_blockout_rate = 0.01;
  rc_tune_eval_free(e);
  e = rc_new_eval(f, 8, 1, 1);
  rc_tune_eval_run(e, x, &fig);
  assert_true(fig.constraint == 1);
  /* the optimizer's view */
  rc_optim_eval oe = {0};
  rc_tune_objective(e, x, &oe);
  assert_true(oe.objective == 2 * 0.8 + 3);
  assert_true(isnan(oe.aux[RC_TUNE_AUX_MEAN]));
  rc_tune_eval_free(e);
}

/* ---- the statistics, by hand ---- */

static void test_reduce(void **state) {
  (void)state;
  rc_tune_spec spec;
  memset(&spec, 0, sizeof spec);
  spec.t_penalty = 1.0;
  spec.w_blockout = 2.0;
  /* 40 samples: 0.100, 0.101, ... engaged, except 36 (BLOCKOUT) and 39 (SYNC_FAIL) */
  enum { N = 40 };
  double t[N], scratch[N];
  rc_outcome oc[N];
  for (int i = 0; i < N; i++) {
    t[i] = 0.1 + 0.001 * i;
    oc[i] = RC_OUTCOME_ENGAGED;
  }
  oc[36] = RC_OUTCOME_BLOCKOUT;
  t[36] = NAN;
  oc[39] = RC_OUTCOME_SYNC_FAIL;
  t[39] = NAN;
  rc_tune_figures fig;
  spec.objective = RC_TUNE_MEAN;
  rc_tune_reduce(&spec, t, oc, N, scratch, &fig);
  assert_int_equal(fig.n, N);
  assert_int_equal(fig.engaged, 38);
  assert_int_equal(fig.blockouts, 1);
  /* engaged: sum over i != 36, 39 of 0.1 + 0.001 i = 3.8 + 0.001 (780 - 75) = 4.505 */
  assert_close(fig.mean_t_engage, 4.505 / 38, TOL);
  /* t_i: the 38 plus two penalties of 1 s */
  assert_close(fig.statistic, (4.505 + 2) / 40, TOL);
  assert_close(fig.blockout_rate, 1.0 / 40, 0);
  assert_close(fig.objective, (4.505 + 2) / 40 + 2.0 / 40, TOL);
  assert_true(fig.constraint == 0);
  /* Wilson 95 % of 1 in 40 */
  assert_close(fig.blockout_lo, 0.00442683150268, TOL);
  assert_close(fig.blockout_hi, 0.12881368963474, TOL);
  /* p95 of the 38 engaged (type 7): h = 37 * 0.95 = 35.15 between the sorted
   * 35th and 36th (0-based), i.e. t = 0.135 and 0.137 (36 is missing) */
  assert_close(fig.p95_t_engage, 0.135 + 0.15 * 0.002, TOL);
  /* p95 of the t_i: 40 values, the two penalties last; h = 39 * 0.95 = 37.05
   * between sorted[37] = 0.138 and sorted[38] = 1.0 */
  spec.objective = RC_TUNE_P95;
  rc_tune_reduce(&spec, t, oc, N, scratch, &fig);
  assert_close(fig.statistic, 0.138 + 0.05 * (1.0 - 0.138), TOL);
  /* cvar95: the ceil(40/20) = 2 largest, both penalties */
  spec.objective = RC_TUNE_CVAR95;
  rc_tune_reduce(&spec, t, oc, N, scratch, &fig);
  assert_close(fig.statistic, 1.0, 0);
  /* the constraint */
  spec.has_max_blockout = true;
  spec.max_blockout_rate = 0.01;
  rc_tune_reduce(&spec, t, oc, N, scratch, &fig);
  assert_close(fig.constraint, 1.0 / 40 - 0.01, TOL);
  /* cvar95 of 21 values: the 2 largest */
  double v[21];
  for (int i = 0; i < 21; i++) v[i] = 20 - i;
  assert_close(rc_tune_statistic(RC_TUNE_CVAR95, v, 21), 19.5, 0);
  for (int i = 0; i < 19; i++) v[i] = i;
  assert_close(rc_tune_statistic(RC_TUNE_CVAR95, v, 19), 18, 0);
  assert_close(rc_tune_statistic(RC_TUNE_MEAN, v, 19), 9, 0);
}

/* ---- the optimizer from the spec ---- */

static void test_optimizer_from_spec(void **state) {
  fx *f = *state;
  fx_load(f, "BOBYQA");
  rc_optim *o = NULL;
  assert_int_equal(rc_tune_optimizer_new(&f->spec, &o, &f->diag), RC_OK);
  assert_string_equal(rc_optim_algorithm(o), "BOBYQA");
  rc_optim_free(o);
  /* BOBYQA does not take the constraint: the message names the algorithm's line */
  f->spec.has_max_blockout = true;
  assert_int_equal(rc_tune_optimizer_new(&f->spec, &o, &f->diag), RC_ERR_VALUE);
  assert_null(o);
  char where[PATH_MAX + 64];
  snprintf(where, sizeof where, "%s:8: tune.algorithm: BOBYQA does not take", f->path);
  if (strncmp(f->diag.msg, where, strlen(where)) != 0) {
    print_error("%s\ndoes not start with\n%s\n", f->diag.msg, where);
    fail();
  }
  /* the default with a constraint */
  f->spec.algorithm[0] = '\0';
  assert_int_equal(rc_tune_optimizer_new(&f->spec, &o, &f->diag), RC_OK);
  assert_string_equal(rc_optim_algorithm(o), "ISRES+COBYLA");
  rc_optim_free(o);
  f->spec.population = 3;
  assert_int_equal(rc_tune_optimizer_new(&f->spec, &o, &f->diag), RC_ERR_VALUE);
  assert_non_null(strstr(f->diag.msg, "tune.population: 3 is below"));
}

/* a short real run: bounds, history and the same trace again */
static void test_short_run(void **state) {
  fx *f = *state;
  fx_load(f, "CRS2_LM+BOBYQA");
  double obj[2][16];
  double xs[2][16][3];
  int count[2] = {0, 0};
  for (int r = 0; r < 2; r++) {
    rc_tune_eval *e = rc_new_eval(f, f->spec.samples, r + 1, (uint64_t)f->spec.seed);
    rc_optim *o = NULL;
    assert_int_equal(rc_tune_optimizer_new(&f->spec, &o, &f->diag), RC_OK);
    rc_optim_result res;
    assert_int_equal(rc_optim_run(o, rc_tune_objective, e, &res, &f->diag), RC_OK);
    assert_true(res.evaluations <= 10);
    count[r] = res.evaluations;
    rc_optim_point best = rc_optim_history(o, res.best);
    rc_optim_point first = rc_optim_history(o, 0);
    assert_true(best.f.objective <= first.f.objective);
    /* the start is the file's values */
    assert_true(first.x[0] == 40 && first.x[1] == 0.6 && first.x[2] == 150);
    for (int i = 0; i < res.evaluations; i++) {
      rc_optim_point p = rc_optim_history(o, i);
      for (int j = 0; j < 3; j++) {
        assert_true(p.x[j] >= f->spec.t[j].lower && p.x[j] <= f->spec.t[j].upper);
        xs[r][i][j] = p.x[j];
      }
      obj[r][i] = p.f.objective;
      assert_true(p.f.aux[RC_TUNE_AUX_BLOCKOUT] >= 0);
    }
    rc_optim_free(o);
    rc_tune_eval_free(e);
  }
  /* one thread or two, the same evaluation trace */
  assert_int_equal(count[0], count[1]);
  assert_memory_equal(obj[0], obj[1], sizeof(double) * (size_t)count[0]);
  assert_memory_equal(xs[0], xs[1], sizeof(double) * 3 * (size_t)count[0]);
}


/* ---- constraints ---- */

/* the statistics of a constraint on a small fixed set, by hand */
static void test_con_statistics(void **state) {
  (void)state;
  /* finite values sorted: 1 1 2 3 4 5 6 9 (m = 8; the NaN and inf dropped) */
  const double v0[] = {3, NAN, 1, 4, 1, 5, INFINITY, 9, 2, 6};
  double v[10];
  const struct {
    rc_tune_cstat c;
    double want;
  } rows[] = {{RC_TUNE_CS_MEAN, 31.0 / 8},
              {RC_TUNE_CS_P50, 3.5},          /* h = 7 * 0.5 = 3.5: 3 + 0.5 (4 - 3) */
              {RC_TUNE_CS_P90, 6 + 0.3 * 3},  /* h = 6.3: 6 + 0.3 (9 - 6) */
              {RC_TUNE_CS_P95, 6 + 0.65 * 3}, /* h = 6.65 */
              {RC_TUNE_CS_P99, 6 + 0.93 * 3}, /* h = 6.93 */
              {RC_TUNE_CS_MAX, 9},
              {RC_TUNE_CS_CVAR95, 9}};        /* ceil(8/20) = 1 largest */
  for (size_t k = 0; k < sizeof rows / sizeof rows[0]; k++) {
    memcpy(v, v0, sizeof v);
    assert_close(rc_tune_con_statistic(rows[k].c, v, 10), rows[k].want, TOL);
  }
  /* cvar95 of 1 .. 21 and two NaNs: ceil(21/20) = 2 largest, (20 + 21) / 2 */
  double w[23];
  for (int i = 0; i < 21; i++) w[i] = 21 - i;
  w[21] = w[22] = NAN;
  assert_close(rc_tune_con_statistic(RC_TUNE_CS_CVAR95, w, 23), 20.5, 0);
  /* nothing finite: NaN */
  double none[2] = {NAN, NAN};
  assert_true(isnan(rc_tune_con_statistic(RC_TUNE_CS_P99, none, 2)));
}

/* the constraints of figures: values, margins, the combined inequality */
static void test_con_reduce(void **state) {
  (void)state;
  rc_tune_spec spec;
  memset(&spec, 0, sizeof spec);
  spec.n_con = 4;
  spec.con[0] = (rc_tune_constraint){.metric = RC_TUNE_M_v_ring, .stat = RC_TUNE_CS_MAX, .bound = 0.5};
  spec.con[1] = (rc_tune_constraint){.metric = RC_TUNE_M_E_f, .stat = RC_TUNE_CS_MEAN, .bound = 80};
  spec.con[2] = (rc_tune_constraint){.metric = RC_TUNE_M_BLOCKOUT_RATE,
                                     .stat = RC_TUNE_CS_UPPER95, .bound = 0.2};
  spec.con[3] = (rc_tune_constraint){.metric = RC_TUNE_M_BLOCKOUT_RATE, .stat = RC_TUNE_CS_RATE,
                                     .bound = 0};
  enum { N = 4 };
  double c0[N] = {0.1, 0.4, NAN, 0.2}, c1[N] = {70, 90, 100, 80}, scratch[N];
  const double *cols[4] = {c0, c1, NULL, NULL};
  rc_tune_figures fig;
  memset(&fig, 0, sizeof fig);
  fig.blockout_rate = 0.25;
  fig.blockout_hi = 0.6;
  rc_tune_reduce_constraints(&spec, cols, N, scratch, &fig);
  assert_int_equal(fig.n_con, 4);
  assert_close(fig.con_value[0], 0.4, 0);
  assert_close(fig.con_margin[0], 0.1, TOL);
  assert_close(fig.con_value[1], 85, 0);
  assert_close(fig.con_margin[1], -5, 0);
  assert_close(fig.con_value[2], 0.6, 0);
  assert_close(fig.con_value[3], 0.25, 0);
  assert_true(fig.con_ok[0] && !fig.con_ok[1] && !fig.con_ok[2] && !fig.con_ok[3]);
  assert_false(fig.con_all_ok);
  /* max of (0.4-0.5)/0.5, (85-80)/80, (0.6-0.2)/0.2 = 2, (0.25-0)/1 */
  assert_close(fig.constraint, 2.0, TOL);
  /* all met: the largest (negative) normalized margin; with max_blockout_rate
   * its raw difference counts too */
  spec.n_con = 2;
  spec.con[1].bound = 100;
  memset(&fig, 0, sizeof fig);
  rc_tune_reduce_constraints(&spec, cols, N, scratch, &fig);
  assert_true(fig.con_all_ok);
  assert_close(fig.constraint, -0.15, TOL); /* (85 - 100) / 100 against -0.2 */
  spec.has_max_blockout = true;
  memset(&fig, 0, sizeof fig);
  fig.constraint = -0.01;                   /* blockout_rate - max_blockout_rate */
  rc_tune_reduce_constraints(&spec, cols, N, scratch, &fig);
  assert_close(fig.constraint, -0.01, 0);
  /* a metric no sample defines: NaN, broken, counts 1 */
  double nan4[N] = {NAN, NAN, NAN, NAN};
  cols[0] = nan4;
  spec.has_max_blockout = false;
  memset(&fig, 0, sizeof fig);
  rc_tune_reduce_constraints(&spec, cols, N, scratch, &fig);
  assert_true(isnan(fig.con_value[0]) && !fig.con_ok[0] && !fig.con_all_ok);
  assert_close(fig.constraint, 1.0, 0);
}

/* the low statistics are lower bounds (SPEC 8.1: a margin to keep): margin of
 * 0.3 0.1 -0.2 0.5 (NaN dropped) has min -0.2, p5 = -0.2 + 0.15 * 0.3 = -0.155
 * (h = 3 * 0.05); {min: 0} and {p5: -0.5} give values -0.2 and -0.155, margins
 * -0.2 (broken) and 0.345 (met), the inequality (0 - -0.2)/1 = 0.2 */
static void test_con_lower_bounds(void **state) {
  (void)state;
  rc_tune_spec spec;
  memset(&spec, 0, sizeof spec);
  spec.n_con = 2;
  spec.con[0] = (rc_tune_constraint){.metric = RC_TUNE_M_margin, .stat = RC_TUNE_CS_MIN, .bound = 0};
  spec.con[1] = (rc_tune_constraint){.metric = RC_TUNE_M_margin, .stat = RC_TUNE_CS_P5, .bound = -0.5};
  enum { N = 5 };
  double c0[N] = {0.3, 0.1, NAN, -0.2, 0.5}, scratch[N];
  const double *cols[2] = {c0, c0};
  rc_tune_figures fig;
  memset(&fig, 0, sizeof fig);
  rc_tune_reduce_constraints(&spec, cols, N, scratch, &fig);
  assert_close(fig.con_value[0], -0.2, 0);
  assert_close(fig.con_margin[0], -0.2, 0);
  assert_close(fig.con_value[1], -0.155, TOL);
  assert_close(fig.con_margin[1], 0.345, TOL);
  assert_true(!fig.con_ok[0] && fig.con_ok[1] && !fig.con_all_ok);
  assert_close(fig.constraint, 0.2, TOL); /* max(0.2/1, (-0.5 + 0.155)/0.5) */
  /* p0.1 and p1 of 1 .. 1001: 2 and 11 */
  double v[1001];
  for (int i = 0; i < 1001; i++) v[i] = i + 1;
  assert_close(rc_tune_con_statistic(RC_TUNE_CS_P0_1, v, 1001), 2, TOL);
  assert_close(rc_tune_con_statistic(RC_TUNE_CS_P1, v, 1001), 11, TOL);
  assert_true(rc_tune_cstat_lower(RC_TUNE_CS_P0_1) && !rc_tune_cstat_lower(RC_TUNE_CS_P99));
}

/* a toy case whose optimum a grid finds: one tunable (PRESYNC Kp), one
 * constraint (v_ring max <= 0.8 m/s). More Kp is faster and hits the ring
 * harder, so the constrained optimum is where v_ring max reaches the bound; the
 * tune must land there (on the grid's best feasible point or better, feasible) */
static void test_con_toy(void **state) {
  fx *f = *state;
  static const char body[] = "base: %s\n"
                             "spread:\n"
                             "  scenario.z: uniform(-pitch/2, pitch/2)\n"
                             "tune:\n"
                             "  samples: 6\n"
                             "  maxeval: 40\n"
                             "  algorithm: COBYLA\n"
                             "  w_blockout: 0\n"
                             "  xtol: 1e-6\n"
                             "  validation: {samples: 6, seed: 9}\n"
                             "  constraints:\n"
                             "    v_ring: {max: 0.8 m/s}\n"
                             "  tunables:\n"
                             "    controller.presync.Kp: {lower: 40, upper: 200}\n";
  char text[4096];
  snprintf(text, sizeof text, body, RC_DOWNSHIFT);
  FILE *out = fopen(f->path, "wb");
  assert_non_null(out);
  fputs(text, out);
  assert_int_equal(fclose(out), 0);
  rc_status st = rc_params_load(f->path, NULL, 0, f->set, &f->diag);
  if (st == RC_OK) st = rc_spread_load(f->path, NULL, 0, f->set, &f->sp, &f->diag);
  if (st == RC_OK) st = rc_tune_spec_read(f->path, &f->spec, &f->diag);
  if (st == RC_OK) st = rc_tune_spec_resolve(&f->spec, f->set, &f->sp, &f->diag);
  if (st != RC_OK) print_error("%s\n", f->diag.msg);
  assert_int_equal(st, RC_OK);
  assert_int_equal(f->spec.n_con, 1);
  rc_tune_eval *e = rc_new_eval(f, f->spec.samples, 2, (uint64_t)f->spec.seed);
  /* the grid: Kp 40, 41, ... 200 */
  double best_grid = INFINITY, kp_edge = NAN, prev_v = -1;
  rc_tune_figures fig;
  for (int k = 40; k <= 200; k++) {
    double x = k;
    rc_tune_eval_run(e, &x, &fig);
    assert_true(fig.con_value[0] >= prev_v); /* v_ring max grows with Kp */
    prev_v = fig.con_value[0];
    if (fig.con_ok[0] && fig.objective < best_grid) best_grid = fig.objective;
    if (fig.con_ok[0]) kp_edge = k;
  }
  assert_true(kp_edge > 60 && kp_edge < 180); /* the bound is inside the range */
  rc_optim *o = NULL;
  assert_int_equal(rc_tune_optimizer_new(&f->spec, &o, &f->diag), RC_OK);
  rc_optim_result res;
  assert_int_equal(rc_optim_run(o, rc_tune_objective, e, &res, &f->diag), RC_OK);
  rc_optim_point best = rc_optim_history(o, res.best);
  double x = best.x[0];
  rc_tune_eval_run(e, &x, &fig);
  if (!(fig.con_ok[0] && fig.objective <= best_grid && x >= kp_edge && x < kp_edge + 1))
    print_error("tuned Kp %.9g (v_ring max %.9g, objective %.9g); grid edge %g, best %.9g\n", x,
                fig.con_value[0], fig.objective, kp_edge, best_grid);
  assert_true(fig.con_ok[0]);
  assert_true(fig.objective <= best_grid);
  assert_true(x >= kp_edge && x < kp_edge + 1);
  rc_optim_free(o);
  rc_tune_eval_free(e);
}

/* ---- operating points ---- */

/* two points (the file and a copy with other oil and inertia): the figures are
 * the weighted sums of the points' own evaluators, the same for 1 and 2 threads */
static void test_points(void **state) {
  fx *f = *state;
  fx_load(f, "COBYLA");
  f->spec.n_con = 1;
  f->spec.con[0] = (rc_tune_constraint){.metric = RC_TUNE_M_v_ring, .stat = RC_TUNE_CS_P99,
                                        .bound = 0.3};
  rc_param_set *b = malloc(sizeof *b);
  assert_non_null(b);
  *b = *f->set;
  b->p.mu_cd *= 1.5;
  const rc_param_set *sets[2] = {f->set, b};
  const rc_spread_set *sps[2] = {&f->sp, &f->sp};
  const double w[2] = {1.5, 0.25};
  const int64_t n = 12;
  double x[3] = {55, 0.7, 300};
  rc_tune_figures one[2], all[2];
  for (int k = 0; k < 2; k++) {
    rc_tune_eval *e = NULL;
    assert_int_equal(rc_tune_eval_new(sets[k], sps[k], &f->spec, f->spec.plan, 3, n, 1, &e,
                                      &f->diag),
                     RC_OK);
    rc_tune_eval_run(e, x, &one[k]);
    rc_tune_eval_free(e);
  }
  for (int t = 0; t < 2; t++) {
    rc_tune_eval *e = NULL;
    assert_int_equal(rc_tune_eval_new_points(2, sets, sps, w, &f->spec, f->spec.plan, 3, n, t + 1,
                                             &e, &f->diag),
                     RC_OK);
    assert_int_equal(rc_tune_eval_points(e), 2);
    rc_tune_eval_run(e, x, &all[t]);
    for (int k = 0; k < 2; k++)
      assert_memory_equal(&rc_tune_eval_point(e, k)->objective, &one[k].objective, sizeof(double));
    rc_tune_eval_free(e);
  }
  const rc_tune_figures *a = &all[0];
  assert_true(a->n == 2 * n);
  assert_true(a->engaged == one[0].engaged + one[1].engaged);
  assert_true(a->blockouts == one[0].blockouts + one[1].blockouts);
  assert_close(a->objective, 1.5 * one[0].objective + 0.25 * one[1].objective, TOL);
  /* the combined constraint is the worse point's, each value the worse one */
  double g = one[0].constraint > one[1].constraint ? one[0].constraint : one[1].constraint;
  assert_close(a->constraint, g, 0);
  double v = one[0].con_value[0] > one[1].con_value[0] ? one[0].con_value[0] : one[1].con_value[0];
  assert_close(a->con_value[0], v, 0);
  assert_true(a->con_ok[0] == (one[0].con_ok[0] && one[1].con_ok[0]));
  /* mean t_engage over all engaged samples */
  double want = (one[0].mean_t_engage * (double)one[0].engaged +
                 one[1].mean_t_engage * (double)one[1].engaged) /
                (double)(one[0].engaged + one[1].engaged);
  assert_close(a->mean_t_engage, want, 1e-12);
  /* one thread or two: the same bits */
  assert_memory_equal(&all[0].objective, &all[1].objective, sizeof(double));
  assert_memory_equal(&all[0].constraint, &all[1].constraint, sizeof(double));
  assert_memory_equal(&all[0].p95_t_engage, &all[1].p95_t_engage, sizeof(double));
  free(b);
}

/* ---- diagnostics ---- */

/* write a tuning file of the downshift with extra parameters and load it */
static void fx_load_text(fx *f, const char *params, const char *tunables) {
  char text[4096];
  snprintf(text, sizeof text,
           "base: %s\n%s"
           "spread:\n"
           "  scenario.z: uniform(-pitch/2, pitch/2)\n"
           "tune:\n"
           "  samples: 10\n"
           "  maxeval: 5\n"
           "  validation: {samples: 10, seed: 9}\n"
           "  tunables:\n%s",
           RC_DOWNSHIFT, params, tunables);
  FILE *out = fopen(f->path, "wb");
  assert_non_null(out);
  fputs(text, out);
  assert_int_equal(fclose(out), 0);
  rc_status st = rc_params_load(f->path, NULL, 0, f->set, &f->diag);
  if (st == RC_OK) st = rc_spread_load(f->path, NULL, 0, f->set, &f->sp, &f->diag);
  if (st == RC_OK) st = rc_tune_spec_read(f->path, &f->spec, &f->diag);
  if (st == RC_OK) st = rc_tune_spec_resolve(&f->spec, f->set, &f->sp, &f->diag);
  if (st != RC_OK) print_error("%s\n", f->diag.msg);
  assert_int_equal(st, RC_OK);
}

/* samples that ran each state: no OVERRIDE with the shipped trigger (its gain
 * not identified), every sample with a trigger that fires in INDEX; the counts
 * as the samples one by one give them */
static void test_visits(void **state) {
  fx *f = *state;
  static const char tun[] =
      "    controller.presync.Kp: {lower: 40, upper: 60}\n"
      "    controller.override.I_override: {lower: 0.6, upper: 1.0}\n";
  assert_int_equal(rc_tune_state_of(RC_P_presync_Kp), RC_TS_PRESYNC);
  assert_int_equal(rc_tune_state_of(RC_P_I_override), RC_TS_OVERRIDE);
  assert_int_equal(rc_tune_state_of(RC_P_I_sync0), RC_TS_SYNC);
  assert_int_equal(rc_tune_state_of(RC_P_index_Ki), RC_TS_INDEX);
  for (int trig = 0; trig < 2; trig++) {
    fx_load_text(f, trig ? "controller:\n  override: {v_trig: 2, t_trig: 1 ms}\n" : "", tun);
    rc_tune_eval *e = rc_new_eval(f, 10, 2, (uint64_t)f->spec.seed);
    double x[2] = {50, 0.8};
    rc_tune_figures fig;
    rc_tune_eval_run(e, x, &fig);
    /* by hand: each sample alone */
    rc_param_set *cand = malloc(sizeof *cand);
    assert_non_null(cand);
    *cand = *f->set;
    rc_tune_apply(&f->spec, x, &cand->p);
    rc_batch_ctx ctx;
    assert_int_equal(rc_batch_ctx_init(&ctx, cand, &f->sp, f->spec.plan, (uint64_t)f->spec.seed,
                                       10, &f->diag),
                     RC_OK);
    rc_worker *w = rc_worker_new(&ctx);
    int64_t ov = 0, p1 = 0, p4 = 0;
    for (int64_t i = 0; i < 10; i++) {
      rc_sample_row row;
      rc_batch_sample(&ctx, w, (uint64_t)i, &row);
      ov += row.res.t_override > 0;
      p1 += row.res.t_p1 > 0;
      p4 += row.res.t_p4 > 0;
    }
    assert_int_equal(fig.visits[RC_TS_OVERRIDE], ov);
    assert_int_equal(fig.visits[RC_TS_PRESYNC], p1);
    assert_int_equal(fig.visits[RC_TS_INDEX], p4);
    assert_int_equal(fig.visits[RC_TS_PRESYNC], 10);
    assert_int_equal(fig.visits[RC_TS_OVERRIDE], trig ? 10 : 0);
    assert_int_equal(fig.visits[RC_TS_RETURN], 0);
    rc_worker_free(w);
    free(cand);
    rc_tune_eval_free(e);
  }
}

/* at a bound: within 1e-6 of the range */
static void test_at_bound(void **state) {
  (void)state;
  assert_int_equal(rc_tune_at_bound(40, 40, 60), -1);
  assert_int_equal(rc_tune_at_bound(40 + 1e-5, 40, 60), -1);
  assert_int_equal(rc_tune_at_bound(40 + 1e-4, 40, 60), 0);
  assert_int_equal(rc_tune_at_bound(50, 40, 60), 0);
  assert_int_equal(rc_tune_at_bound(60 - 1e-5, 40, 60), 1);
  assert_int_equal(rc_tune_at_bound(60, 40, 60), 1);
}

/* near a bound: within 1 % of the range, not at it; a note that leaves
 * at_bound as it was. t_ramp in [10, 40] ms (range 30 ms): 0.5 % of the range
 * is 0.15 ms, 2 % is 0.6 ms */
static void test_near_bound(void **state) {
  (void)state;
  const double lo = 10e-3, hi = 40e-3;
  assert_int_equal(rc_tune_near_bound(10.15e-3, lo, hi), -1);
  assert_int_equal(rc_tune_at_bound(10.15e-3, lo, hi), 0);
  assert_int_equal(rc_tune_near_bound(10.6e-3, lo, hi), 0);
  assert_int_equal(rc_tune_at_bound(10.6e-3, lo, hi), 0);
  assert_int_equal(rc_tune_near_bound(39.85e-3, lo, hi), 1);
  assert_int_equal(rc_tune_at_bound(39.85e-3, lo, hi), 0);
  assert_int_equal(rc_tune_near_bound(39.4e-3, lo, hi), 0);
  assert_int_equal(rc_tune_near_bound(25e-3, lo, hi), 0);
  /* at the bound it is at_bound's, not near_bound's */
  assert_int_equal(rc_tune_near_bound(lo, lo, hi), 0);
  assert_int_equal(rc_tune_at_bound(lo, lo, hi), -1);
  assert_int_equal(rc_tune_near_bound(hi, lo, hi), 0);
  /* the shipped tune's t_ramp: 0.5 % above its 10 ms lower bound */
  assert_int_equal(rc_tune_near_bound(10.15073e-3, lo, hi), -1);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_threads_and_samples, setup, teardown),
      cmocka_unit_test_setup_teardown(test_infeasible, setup, teardown),
      cmocka_unit_test(test_reduce),
      cmocka_unit_test(test_con_statistics),
      cmocka_unit_test(test_con_lower_bounds),
      cmocka_unit_test(test_con_reduce),
      cmocka_unit_test_setup_teardown(test_con_toy, setup, teardown),
      cmocka_unit_test_setup_teardown(test_points, setup, teardown),
      cmocka_unit_test_setup_teardown(test_visits, setup, teardown),
      cmocka_unit_test(test_at_bound),
      cmocka_unit_test(test_near_bound),
      cmocka_unit_test_setup_teardown(test_optimizer_from_spec, setup, teardown),
      cmocka_unit_test_setup_teardown(test_short_run, setup, teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

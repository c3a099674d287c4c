/* test_subset.c - subset simulation on limit states whose p is known exactly:
 * the linear g = beta - sum(x)/sqrt(d) (d = 2, 10; p = 1e-3, 1e-4, 1e-6), the
 * periodic window (z ~ U(0, 1) fails when |z - 1/2| < w/2 and u > c, p = w Phi(-c),
 * in the middle and across the wrap of z) and a series system (min of two
 * linear ones); over 200 seeds the 95 % interval (from the level-0 lineages)
 * covers p in 90-98 % of the runs, the window's too (it covered 84-86 % when
 * the normal components' step shrank to the seeds' spread: docs/rare.md), and
 * the mean of p-hat lies within 3 standard errors of p. Besides: the
 * options refused, bit-identity for any evaluation order, a level by hand,
 * resume from a level, a flat margin stalls, a failure never reached gives no
 * estimate but a bound, the runs for target_cov. */
#include <gsl/gsl_cdf.h>
#include <stdlib.h>
#include <string.h>

#include "batch/rc_subset.h"
#include "util/rc_test.h"

/* the analytic limit states */
typedef enum { LS_LINEAR, LS_WINDOW, LS_WINDOW_WRAP, LS_SERIES, LS_FLAT } rc_ls_kind;

typedef struct rc_ls {
  rc_ls_kind kind;
  int d;
  double beta;     /* linear, series */
  double w, c;     /* window: width in z, threshold in u */
  uint64_t calls;  /* model runs asked for */
  bool reverse;    /* evaluate the batch back to front (order independence) */
} rc_ls;

static double rc_ls_one(const rc_ls *ls, const double *x) {
  switch (ls->kind) {
  case LS_LINEAR: {
    double s = 0;
    for (int j = 0; j < ls->d; j++) s += x[j];
    return ls->beta - s / sqrt((double)ls->d);
  }
  case LS_WINDOW:
  case LS_WINDOW_WRAP: {
    double z = gsl_cdf_ugaussian_P(x[0]);
    if (ls->kind == LS_WINDOW_WRAP) z = z < 0.5 ? z + 0.5 : z - 0.5; /* window at 0 == 1 */
    return fmax(fabs(z - 0.5) - ls->w / 2, (ls->c - x[1]) / 10);
  }
  case LS_SERIES: {
    double g1 = ls->beta - (x[0] + x[1]) / sqrt(2.0), g2 = ls->beta - (x[0] - x[1]) / sqrt(2.0);
    return fmin(g1, g2);
  }
  case LS_FLAT:
    return x[0] > 1 ? 0.5 : 1.0 + 0.01 * x[0]; /* 16 % share g = 0.5 */
  }
  return NAN;
}

static void rc_ls_eval(void *user, const double *x, const uint64_t *id, uint64_t n, double *g,
                       int32_t *aux) {
  rc_ls *ls = user;
  for (uint64_t i = 0; i < n; i++) {
    uint64_t k = ls->reverse ? n - 1 - i : i;
    g[k] = rc_ls_one(ls, x + k * (uint64_t)ls->d);
    aux[k] = (int32_t)(id[k] % 1000); /* carried with the state */
  }
  ls->calls += n;
}

static double rc_ls_p(const rc_ls *ls) {
  double q = gsl_cdf_ugaussian_Q(ls->beta);
  switch (ls->kind) {
  case LS_LINEAR: return q;
  case LS_WINDOW:
  case LS_WINDOW_WRAP: return ls->w * gsl_cdf_ugaussian_Q(ls->c);
  case LS_SERIES: return 1 - (1 - q) * (1 - q);
  default: return NAN;
  }
}

static rc_subset_opts rc_opts(const rc_ls *ls, uint64_t n, uint64_t seed) {
  rc_subset_opts o = rc_subset_default_opts();
  o.n_level = n;
  o.seed = seed;
  o.d = ls->d;
  o.periodic = ls->kind == LS_WINDOW || ls->kind == LS_WINDOW_WRAP ? 1 : 0;
  return o;
}

/* one estimate */
static void rc_estimate(rc_ls *ls, const rc_subset_opts *o, rc_subset_result *r) {
  rc_subset *s = rc_subset_new(o);
  assert_non_null(s);
  assert_true(rc_subset_run(s, rc_ls_eval, ls, NULL, NULL));
  rc_subset_estimate(s, r);
  rc_subset_free(s);
}

/* coverage and bias over 200 seeds; the interval covers p in 180 .. 196 of
 * them (90-98 %) */
static void rc_coverage(rc_ls ls, uint64_t n, const char *what) {
  const int lo_cover = 180;
  /* the benchmark (scripts/bench_subset_coverage.sh): RC_SUBSET_SEEDS other
   * seeds from 5000, printed, not asserted */
  const char *bench = getenv("RC_SUBSET_SEEDS");
  const int seeds = bench ? atoi(bench) : 200;
  const uint64_t first = bench ? 5000 : 1000;
  if (bench && seeds < 2) fail_msg("RC_SUBSET_SEEDS=%s: expected a count >= 2", bench);
  const double p = rc_ls_p(&ls);
  int covered = 0, reached = 0;
  double sum = 0, sum2 = 0, cov_sum = 0, cov_max_sum = 0, runs = 0, s_sum = 0, dof_sum = 0;
  double ln_sum = 0, ln_sum2 = 0;
  for (int k = 0; k < seeds; k++) {
    rc_subset_opts o = rc_opts(&ls, n, first + (uint64_t)k);
    rc_subset_result r;
    rc_estimate(&ls, &o, &r);
    covered += r.lo <= p && p <= r.hi;
    reached += r.reached;
    sum += r.p;
    sum2 += r.p * r.p;
    cov_sum += r.cov;
    cov_max_sum += r.cov_max;
    s_sum += sqrt(log1p(r.cov_lineage * r.cov_lineage));
    dof_sum += r.dof;
    ln_sum += log(r.p / p);
    ln_sum2 += log(r.p / p) * log(r.p / p);
    runs += (double)r.model_runs;
  }
  double mean = sum / seeds, sd = sqrt(fmax(0, sum2 / seeds - mean * mean));
  double se = sd / sqrt((double)seeds);
  double ln_mean = ln_sum / seeds, ln_sd = sqrt(fmax(0, ln_sum2 / seeds - ln_mean * ln_mean));
  printf("%-24s p %.3g: covered %d/%d, mean p-hat %.4g (%+.2f se, %+.1f %%), sd/p %.3f, mean "
         "delta %.3f, bound %.3f; ln p-hat: mean %+.3f sd %.3f, lineage s %.3f dof %.1f; %.0f runs\n",
         what, p, covered, seeds, mean, (mean - p) / se, 100 * (mean - p) / p, sd / p,
         cov_sum / seeds, cov_max_sum / seeds, ln_mean, ln_sd, s_sum / seeds, dof_sum / seeds,
         runs / seeds);
  if (bench) return;
  assert_int_equal(reached, seeds);
  assert_true(covered >= lo_cover && covered <= 196);
  /* delta (uncorrelated levels, independent chains) is no more than the spread;
   * the lineage s follows the spread of ln p-hat */
  assert_true(cov_sum / seeds <= 1.1 * sd / p);
  assert_true(s_sum / seeds >= 0.6 * ln_sd && s_sum / seeds <= 1.25 * ln_sd);
  assert_true(fabs(mean - p) <= 3 * se);
}

static rc_ls rc_linear(int d, double p) {
  return (rc_ls){.kind = LS_LINEAR, .d = d, .beta = gsl_cdf_ugaussian_Qinv(p)};
}

static void test_linear_d2(void **state) {
  (void)state;
  rc_coverage(rc_linear(2, 1e-3), 1000, "linear d=2");
  rc_coverage(rc_linear(2, 1e-4), 1000, "linear d=2");
  rc_coverage(rc_linear(2, 1e-6), 1000, "linear d=2");
}

static void test_linear_d10(void **state) {
  (void)state;
  rc_coverage(rc_linear(10, 1e-3), 1000, "linear d=10");
  rc_coverage(rc_linear(10, 1e-4), 1000, "linear d=10");
  rc_coverage(rc_linear(10, 1e-6), 1000, "linear d=10");
}

/* z periodic: the window in the middle of z and across its wrap give the same p */
static void test_window(void **state) {
  (void)state;
  rc_ls mid = {.kind = LS_WINDOW, .d = 2, .w = 0.05, .c = 3.0};
  rc_coverage(mid, 1000, "window |z-1/2| < w/2");
  rc_ls wrap = mid;
  wrap.kind = LS_WINDOW_WRAP;
  rc_coverage(wrap, 1000, "window across the wrap");
}

static void test_series(void **state) {
  (void)state;
  rc_ls ls = {.kind = LS_SERIES, .d = 2, .beta = gsl_cdf_ugaussian_Qinv(5e-5)};
  rc_coverage(ls, 1000, "series min(g1, g2)");
}

/* the estimate is a pure function of the options: evaluating a batch back to
 * front changes nothing, another seed changes it */
static void test_order_independent(void **state) {
  (void)state;
  rc_ls a = rc_linear(3, 1e-4), b = a;
  b.reverse = true;
  rc_subset_opts o = rc_opts(&a, 200, 7);
  rc_subset_result ra, rb, rc;
  rc_estimate(&a, &o, &ra);
  rc_estimate(&b, &o, &rb);
  assert_true(ra.p == rb.p && ra.cov == rb.cov && ra.model_runs == rb.model_runs);
  assert_int_equal(a.calls, ra.model_runs);
  o.seed = 8;
  rc_estimate(&a, &o, &rc);
  assert_true(rc.p != ra.p);
}

/* level 0 by hand: p0 N = 10 of N = 100; the threshold is the 10th smallest g,
 * P_0 = 10/100, delta_0 = sqrt(0.9/(100 0.1)) = 0.3; level 1 holds the seeds at
 * the chain starts, every state below b(0), chains of 10 */
static void test_level_by_hand(void **state) {
  (void)state;
  rc_ls ls = rc_linear(2, 1e-4);
  rc_subset_opts o = rc_opts(&ls, 100, 3);
  rc_subset *s = rc_subset_new(&o);
  assert_true(rc_subset_step(s, rc_ls_eval, &ls));
  double sorted[100];
  memcpy(sorted, s->g, sizeof sorted);
  for (int i = 1; i < 100; i++)
    for (int k = i; k > 0 && sorted[k] < sorted[k - 1]; k--) {
      double t = sorted[k];
      sorted[k] = sorted[k - 1];
      sorted[k - 1] = t;
    }
  const rc_subset_level *L0 = &s->lv[0];
  assert_true(L0->threshold == sorted[9]);
  assert_close(L0->p_cond, 0.1, 1e-15);
  assert_close(L0->delta, 0.3, 1e-12);
  assert_close(L0->cov_lineage, 0.3, 1e-12); /* level 0: each state its own lineage */
  assert_int_equal(L0->lineages, 100);
  double g0[100];
  memcpy(g0, s->g, sizeof g0);
  assert_int_equal(L0->runs, 100);
  assert_int_equal(L0->end, RC_SUBSET_GOING);
  double seeds[100];
  int ns = 0;
  for (int k = 0; k < 100; k++)
    if (s->g[k] <= sorted[9]) seeds[ns++] = s->g[k];
  assert_int_equal(ns, 10);
  assert_true(rc_subset_step(s, rc_ls_eval, &ls));
  const rc_subset_level *L1 = &s->lv[1];
  assert_int_equal(L1->chains, 10);
  assert_int_equal(L1->proposed, 90);
  assert_true(L1->runs <= 90 && L1->moved <= L1->runs);
  for (int c = 0; c < 10; c++) {
    assert_true(s->g[c * 10] == seeds[c]); /* the seeds in index order */
    assert_int_equal(s->step[c * 10], 0);
    assert_int_equal(s->chain[c * 10 + 9], c);
  }
  for (int k = 0; k < 100; k++) {
    assert_true(s->g[k] <= L0->threshold);
    assert_int_equal(s->aux[k], (int32_t)(s->id[k] % 1000)); /* the code follows its state */
    assert_true(s->fresh[k] == (s->id[k] == rc_subset_eval_id(&o, 0, 1, (uint64_t)k)));
  }
  assert_true(L1->threshold < L0->threshold);
  /* the lineage CoV by hand: T_a over both levels, a the level-0 state */
  double T[100] = {0}, s2 = 0, s4 = 0;
  int seen[100] = {0}, lineages = 0;
  for (int k = 0; k < 100; k++) T[k] += ((g0[k] <= L0->threshold) - 0.1) / (100 * 0.1);
  for (int k = 0; k < 100; k++) {
    int a = (int)s->lineage[k];
    assert_true(s->lineage[k] == s->lineage[(k / 10) * 10]); /* a chain keeps its seed's */
    assert_true(g0[a] <= L0->threshold);                      /* which was a seed */
    T[a] += ((s->g[k] <= L1->threshold) - L1->p_cond) / (100 * L1->p_cond);
    lineages += !seen[a];
    seen[a] = 1;
  }
  for (int a = 0; a < 100; a++) s2 += T[a] * T[a], s4 += T[a] * T[a] * T[a] * T[a];
  assert_close(L1->cov_lineage, sqrt(s2), 1e-12);
  assert_int_equal(L1->lineages, lineages);
  assert_close(L1->dof, fmin(3 * s2 * s2 / s4, lineages - 1), 1e-9);
  rc_subset_free(s);
}

/* killed after level 1, resumed from what a store would hold: the same estimate */
/* a commit that asks to stop after every level (Ctrl-C in each): the run is
 * not complete after a level that leaves work, and complete after the level
 * that reached g <= 0 although the stop came there too */
static bool rc_stop_always(void *user, const rc_subset *s) {
  (void)s;
  (*(int *)user)++;
  return false;
}

static void test_stop_after_last_level(void **state) {
  (void)state;
  rc_ls ls = rc_linear(2, 1e-5);
  rc_subset_opts o = rc_opts(&ls, 200, 11);
  rc_subset_result full, stopped;
  rc_estimate(&ls, &o, &full);
  rc_subset *s = rc_subset_new(&o);
  assert_non_null(s);
  int commits = 0, runs = 0;
  bool complete = false;
  while (!complete && runs < 100) {
    complete = rc_subset_run(s, rc_ls_eval, &ls, rc_stop_always, &commits);
    runs++;
  }
  /* one level a call; the last call's level is the last level, which ended */
  assert_true(complete);
  assert_int_equal(commits, s->n_levels);
  assert_int_equal(runs, s->n_levels);
  assert_true(s->n_levels >= 3); /* p = 1e-5 with p0 = 0.1: 5 levels or so */
  assert_int_equal(s->lv[s->n_levels - 1].end, RC_SUBSET_REACHED);
  /* nothing left to do: another call steps no level */
  assert_true(rc_subset_run(s, rc_ls_eval, &ls, rc_stop_always, &commits));
  assert_int_equal(commits, s->n_levels);
  rc_subset_estimate(s, &stopped);
  rc_subset_free(s);
  assert_true(stopped.p == full.p && stopped.model_runs == full.model_runs);
}

static void test_resume(void **state) {
  (void)state;
  rc_ls ls = rc_linear(2, 1e-5);
  rc_subset_opts o = rc_opts(&ls, 200, 11);
  rc_subset_result full, again;
  rc_estimate(&ls, &o, &full);
  rc_subset *s = rc_subset_new(&o), *t = rc_subset_new(&o);
  double g0[200];
  uint32_t lin0[200];
  assert_true(rc_subset_step(s, rc_ls_eval, &ls));
  memcpy(g0, s->g, sizeof g0);
  memcpy(lin0, s->lineage, sizeof lin0);
  for (int k = 0; k < 200; k++) assert_int_equal(lin0[k], k); /* level 0: its own lineage */
  assert_true(rc_subset_step(s, rc_ls_eval, &ls));
  /* the new estimator gets the levels, replays the run's lineages, and gets the
   * last level's states */
  memcpy(t->lv, s->lv, sizeof t->lv);
  rc_subset_replay_lineage(t, &t->lv[0], g0, lin0);
  rc_subset_replay_lineage(t, &t->lv[1], s->g, s->lineage);
  memcpy(t->lineage, s->lineage, 200 * sizeof *t->lineage);
  memcpy(t->x, s->x, 200 * 2 * sizeof *t->x);
  memcpy(t->g, s->g, 200 * sizeof *t->g);
  memcpy(t->id, s->id, 200 * sizeof *t->id);
  memcpy(t->aux, s->aux, 200 * sizeof *t->aux);
  rc_subset_restore(t, 2);
  rc_subset_free(s);
  assert_true(rc_subset_run(t, rc_ls_eval, &ls, NULL, NULL));
  rc_subset_estimate(t, &again);
  rc_subset_free(t);
  assert_true(again.p == full.p && again.cov == full.cov && again.model_runs == full.model_runs);
  assert_true(again.cov_lineage == full.cov_lineage && again.lo == full.lo && again.hi == full.hi);
}

/* a margin that is flat at 0.5 for 16 % of the states: the threshold stops there */
static void test_flat_stalls(void **state) {
  (void)state;
  rc_ls ls = {.kind = LS_FLAT, .d = 1};
  rc_subset_opts o = rc_opts(&ls, 200, 1);
  rc_subset_result r;
  rc_estimate(&ls, &o, &r);
  assert_int_equal(r.end, RC_SUBSET_STALLED);
  assert_false(r.reached);
  /* no failure: not estimated, only the bound P(g <= b) of the levels before */
  assert_false(r.estimated);
  assert_true(r.p == 0 && r.lo == 0 && r.hi == r.bound_hi && r.bound_hi > 0);
}

/* a failure the levels never reach (p = Q(6) = 9.9e-10, 3 levels of p0 = 0.1):
 * no estimate and no interval from the chains (the last level's 300 states
 * descend from a few lineages: a rule of three over them, 3/N x 0.01 = 1e-4,
 * claimed what they cannot show), but the bound the run supports: p <= P(g <=
 * b) with b the threshold of the last level it went below, P(g <= b) = Q(6 -
 * b) known in closed form for the linear limit state, and that estimate's
 * interval covers it in 90-99 % of 200 seeds; its upper end bounds p */
static void test_not_reached_bound(void **state) {
  (void)state;
  rc_ls ls = rc_linear(2, 9.8658765e-10); /* beta 6 */
  int cover = 0, seeds = 200;
  for (int seed = 1; seed <= seeds; seed++) {
    rc_subset_opts o = rc_opts(&ls, 300, (uint64_t)seed);
    o.max_levels = 3;
    rc_subset_result r;
    rc_estimate(&ls, &o, &r);
    assert_int_equal(r.end, RC_SUBSET_MAXED);
    assert_false(r.reached);
    assert_false(r.estimated);
    assert_true(r.p == 0);
    assert_int_equal(r.runs, 1);
    /* two levels of p0 = 0.1 below (a level's share is at least p0, more
     * with ties at the quantile): the product, at b of level 1 */
    assert_true(r.bound >= 0.01 && r.bound < 0.02);
    assert_true(r.bound_threshold > 0 && isfinite(r.bound_threshold));
    assert_true(r.bound_lo < r.bound && r.bound < r.bound_hi && r.bound_hi <= 1);
    assert_true(isfinite(r.bound_cov) && r.bound_cov > 0 && r.bound_dof >= 1);
    assert_true(r.lo == 0 && r.hi == r.bound_hi);
    assert_true(r.hi > 10 * 3.0 / 300 * r.bound); /* not the rule of three */
    assert_true(rc_ls_p(&ls) <= r.hi);
    double truth = gsl_cdf_ugaussian_Q(ls.beta - r.bound_threshold);
    cover += r.bound_lo <= truth && truth <= r.bound_hi;
  }
  print_message("not reached: the bound's interval covers P(g <= b) in %d of %d seeds\n", cover,
                seeds);
  assert_true(cover >= 180 && cover <= 198);
}

/* target_cov: independent runs until the CoV is below it, averaged */
static void test_target_cov(void **state) {
  (void)state;
  rc_ls ls = rc_linear(2, 1e-3);
  rc_subset_opts o = rc_opts(&ls, 200, 5);
  rc_subset_result one, many;
  rc_estimate(&ls, &o, &one);
  o.target_cov = one.cov_lineage / 2;
  rc_estimate(&ls, &o, &many);
  assert_true(many.runs >= 3 && many.cov_lineage <= o.target_cov);
  assert_true(many.p_run[0] == one.p); /* run 0 is the single run */
  double sum = 0;
  for (int r = 0; r < many.runs; r++) sum += many.p_run[r];
  assert_close(many.p, sum / many.runs, 1e-18);
}

static void test_options_refused(void **state) {
  (void)state;
  rc_diag d;
  rc_subset_opts o = rc_subset_default_opts();
  assert_int_equal(rc_subset_check(&o, &d), RC_OK);
  o.n_level = 5;
  assert_int_equal(rc_subset_check(&o, &d), RC_ERR_RANGE);
  assert_non_null(strstr(d.msg, "--n-level"));
  o = rc_subset_default_opts();
  o.p0 = 0.7;
  assert_int_equal(rc_subset_check(&o, &d), RC_ERR_RANGE);
  assert_non_null(strstr(d.msg, "--p0"));
  o = rc_subset_default_opts();
  o.proposal = 0;
  assert_int_equal(rc_subset_check(&o, &d), RC_ERR_RANGE);
  assert_non_null(strstr(d.msg, "--proposal"));
  o = rc_subset_default_opts();
  o.max_levels = 0;
  assert_int_equal(rc_subset_check(&o, &d), RC_ERR_RANGE);
  assert_non_null(strstr(d.msg, "--max-levels"));
  o = rc_subset_default_opts();
  o.target_cov = -1;
  assert_int_equal(rc_subset_check(&o, &d), RC_ERR_RANGE);
  assert_non_null(strstr(d.msg, "--target-cov"));
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_options_refused), cmocka_unit_test(test_level_by_hand),
      cmocka_unit_test(test_order_independent), cmocka_unit_test(test_resume),
      cmocka_unit_test(test_stop_after_last_level),
      cmocka_unit_test(test_flat_stalls),     cmocka_unit_test(test_target_cov),
      cmocka_unit_test(test_not_reached_bound),
      cmocka_unit_test(test_linear_d2),       cmocka_unit_test(test_linear_d10),
      cmocka_unit_test(test_window),          cmocka_unit_test(test_series),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

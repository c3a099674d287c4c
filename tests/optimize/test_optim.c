/* test_optim.c - the NLopt wrapper (optimize/rc_optim.c) on objectives with
 * known minima, crossed with every algorithm offered (as NLopt's own tests
 * do): scaling, bounds never left, the history, the best point, the
 * constraint, budgets, the stop flag, reproducibility and an agreed clock. */
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "optimize/rc_optim.h"
#include "util/rc_test.h"

/* ---- test problems with known minima ---- */

typedef struct rc_problem {
  const char *name;
  int n;
  double lower[3], upper[3], start[3];
  double xopt[3], fopt;
  bool constrained;
  void (*fn)(void *, const double *, rc_optim_eval *);
} rc_problem;

/* a shifted, differently scaled quadratic: the scaling to [0, 1] must not care */
static void rc_quadratic(void *user, const double *x, rc_optim_eval *out) {
  (void)user;
  double a = x[0] - 1.5, b = (x[1] - 2.5) / 2, c = (x[2] - 170) / 50;
  out->objective = 1 + a * a + b * b + c * c;
  out->aux[0] = x[0];
}

/* Rosenbrock in 2-D */
static void rc_rosenbrock(void *user, const double *x, rc_optim_eval *out) {
  (void)user;
  double a = 1 - x[0], b = x[1] - x[0] * x[0];
  out->objective = a * a + 100 * b * b;
}

/* the unconstrained optimum (-1, 3) lies outside: the optimum is the corner (0, 2) */
static void rc_at_bound(void *user, const double *x, rc_optim_eval *out) {
  (void)user;
  double a = x[0] + 1, b = x[1] - 3;
  out->objective = a * a + b * b;
}

/* one dimension */
static void rc_one_d(void *user, const double *x, rc_optim_eval *out) {
  (void)user;
  double a = x[0] - 0.7;
  out->objective = 3 + a * a;
}

/* (x-2)^2 + (y-2)^2 subject to x + y <= 2: the optimum is (1, 1) */
static void rc_disk(void *user, const double *x, rc_optim_eval *out) {
  (void)user;
  double a = x[0] - 2, b = x[1] - 2;
  out->objective = a * a + b * b;
  out->constraint = x[0] + x[1] - 2;
}

static const rc_problem rc_problems[] = {
    {"quadratic", 3, {-5, 0, 100}, {5, 10, 300}, {4, 9, 290}, {1.5, 2.5, 170}, 1, false,
     rc_quadratic},
    {"rosenbrock", 2, {-2, -2, 0}, {2, 2, 0}, {-1.2, 1, 0}, {1, 1, 0}, 0, false, rc_rosenbrock},
    {"at_bound", 2, {0, 0, 0}, {2, 2, 0}, {1.5, 0.5, 0}, {0, 2, 0}, 2, false, rc_at_bound},
    {"one_d", 1, {0, 0, 0}, {3, 0, 0}, {2.5, 0, 0}, {0.7, 0, 0}, 3, false, rc_one_d},
    {"disk", 2, {0, 0, 0}, {3, 3, 0}, {2.5, 2.5, 0}, {1, 1, 0}, 2, true, rc_disk},
};
#define RC_N_PROBLEMS ((int)(sizeof rc_problems / sizeof rc_problems[0]))

/* ---- the algorithms offered, with the budget and accuracy each reaches ---- */

typedef struct rc_algo_case {
  const char *algorithm;
  int maxeval;
  bool constraint;  /* takes the constraint */
  double ftol;      /* f_best - f_opt must be below this on the smooth problems */
  double ftol_rosen; /* ... and on Rosenbrock */
  int min_dim;
} rc_algo_case;

static const rc_algo_case rc_cases[] = {
    {"CRS2_LM", 3000, false, 1e-6, 1e-3, 1},
    {"ISRES", 6000, true, 5e-3, 0.2, 1},
    {"DIRECT_L", 3000, false, 1e-6, 1e-3, 1},
    {"BOBYQA", 2000, false, 1e-8, 1e-6, 1},
    {"SBPLX", 3000, false, 1e-8, 1e-6, 1},
    {"NELDERMEAD", 3000, false, 1e-8, 1e-6, 1},
    {"NEWUOA_BOUND", 2000, false, 1e-8, 1e-6, 2},
    {"COBYLA", 3000, true, 1e-7, 1e-2, 1},
    {"AUGLAG(BOBYQA)", 4000, true, 1e-6, 1e-5, 1},
    {"AUGLAG(SBPLX)", 6000, true, 1e-6, 1e-5, 1},
    {"AUGLAG(COBYLA)", 4000, true, 1e-6, 1e-2, 1},
    {"CRS2_LM+BOBYQA", 1000, false, 1e-8, 1e-6, 1},
    {"CRS2_LM+SBPLX", 1000, false, 1e-8, 1e-6, 1},
    {"DIRECT_L+BOBYQA", 1000, false, 1e-8, 1e-6, 1},
    {"ISRES+COBYLA", 3000, true, 1e-7, 1e-3, 1},
    {"ISRES+AUGLAG(BOBYQA)", 3000, true, 1e-6, 1e-4, 1},
};
#define RC_N_CASES ((int)(sizeof rc_cases / sizeof rc_cases[0]))

/* every evaluation the objective saw, to compare with the history */
typedef struct rc_seen {
  const rc_problem *pb;
  int count;
  double x[8192][3];
  int stop_at;                  /* set the stop flag at this evaluation (0: never) */
  volatile sig_atomic_t *flag;
} rc_seen;

static void rc_recording(void *user, const double *x, rc_optim_eval *out) {
  rc_seen *s = user;
  if (s->count < 8192) memcpy(s->x[s->count], x, sizeof(double) * (size_t)s->pb->n);
  s->count++;
  s->pb->fn(NULL, x, out);
  if (s->stop_at && s->count == s->stop_at) *s->flag = 1;
}

static rc_optim *rc_make(const rc_problem *pb, const char *algorithm, int maxeval, bool con) {
  rc_optim *o = NULL;
  rc_diag d = {{0}};
  assert_int_equal(rc_optim_new(pb->n, pb->lower, pb->upper, &o, &d), RC_OK);
  assert_int_equal(rc_optim_set_constraint(o, con), RC_OK);
  rc_status st = rc_optim_set_algorithm(o, algorithm, &d);
  if (st != RC_OK) print_error("%s: %s\n", algorithm, d.msg);
  assert_int_equal(st, RC_OK);
  assert_int_equal(rc_optim_set_maxeval(o, maxeval), RC_OK);
  /* a global search alone runs its budget (CRS2's population can collapse
   * onto a point of the Rosenbrock valley and meet a tiny xtol early) */
  bool global_only = !strchr(algorithm, '+') && (strstr(algorithm, "CRS2") ||
                                                 strstr(algorithm, "ISRES") ||
                                                 strstr(algorithm, "DIRECT"));
  assert_int_equal(rc_optim_set_xtol(o, global_only ? 0 : 1e-9), RC_OK);
  assert_int_equal(rc_optim_set_seed(o, 12345), RC_OK);
  assert_int_equal(rc_optim_set_start(o, pb->start), RC_OK);
  return o;
}

/* the history: within the bounds, what the objective saw, the best its minimum */
static void rc_check_history(const rc_optim *o, const rc_problem *pb, const rc_seen *seen,
                             const rc_optim_result *res, int maxeval) {
  int n = rc_optim_history_count(o);
  assert_int_equal(n, res->evaluations);
  assert_int_equal(n, seen->count);
  if (maxeval > 0) assert_true(n <= maxeval);
  assert_true(res->best >= 0 && res->best < n);
  rc_optim_point first = rc_optim_history(o, 0);
  assert_int_equal(first.stage, 0);
  assert_int_equal(first.eval, 1);
  for (int j = 0; j < pb->n; j++) assert_true(first.x[j] == pb->start[j]);
  rc_optim_point best = rc_optim_history(o, res->best);
  int prev_stage = 0;
  for (int i = 0; i < n; i++) {
    rc_optim_point p = rc_optim_history(o, i);
    assert_int_equal(p.eval, i + 1);
    assert_true(p.stage >= prev_stage);
    prev_stage = p.stage;
    for (int j = 0; j < pb->n; j++) {
      /* bounds are never left, and the history holds what the objective saw */
      if (!(p.x[j] >= pb->lower[j] && p.x[j] <= pb->upper[j])) {
        print_error("%s eval %d: x[%d] = %.17g outside [%g, %g]\n", pb->name, i + 1, j, p.x[j],
                    pb->lower[j], pb->upper[j]);
        fail();
      }
      if (i < 8192) assert_true(p.x[j] == seen->x[i][j]);
    }
    /* no point better than the best (feasible first with a constraint) */
    if (pb->constrained) {
      if (p.f.constraint <= 0) {
        assert_true(best.f.constraint <= 0);
        assert_true(best.f.objective <= p.f.objective);
      }
    } else {
      assert_true(best.f.objective <= p.f.objective);
    }
  }
}

/* ---- every algorithm on every problem it takes ---- */

static void test_known_minima(void **state) {
  (void)state;
  rc_seen *seen = calloc(1, sizeof *seen);
  int failures = 0;
  assert_non_null(seen);
  for (int a = 0; a < RC_N_CASES; a++) {
    const rc_algo_case *c = &rc_cases[a];
    for (int k = 0; k < RC_N_PROBLEMS; k++) {
      const rc_problem *pb = &rc_problems[k];
      if (pb->constrained && !c->constraint) continue;
      if (pb->n < c->min_dim) continue;
      memset(seen, 0, sizeof *seen);
      seen->pb = pb;
      rc_optim *o = rc_make(pb, c->algorithm, c->maxeval, pb->constrained);
      rc_optim_result res;
      rc_diag d = {{0}};
      rc_status st = rc_optim_run(o, rc_recording, seen, &res, &d);
      if (st != RC_OK) print_error("%s on %s: %s\n", c->algorithm, pb->name, d.msg);
      assert_int_equal(st, RC_OK);
      assert_false(res.stopped);
      rc_check_history(o, pb, seen, &res, c->maxeval);
      rc_optim_point best = rc_optim_history(o, res.best);
      double tol = !strcmp(pb->name, "rosenbrock") ? c->ftol_rosen : c->ftol;
      if (!(best.f.objective - pb->fopt <= tol) || (pb->constrained && best.f.constraint > 0)) {
        print_error("%s on %s: best f = %.12g at (%.9g, %.9g, %.9g), g = %.3g; optimum %.12g "
                    "at (%g, %g, %g) within %g (%d evaluations, %s)\n",
                    c->algorithm, pb->name, best.f.objective, best.x[0],
                    pb->n > 1 ? best.x[1] : 0.0, pb->n > 2 ? best.x[2] : 0.0, best.f.constraint,
                    pb->fopt, pb->xopt[0], pb->xopt[1], pb->xopt[2], tol, res.evaluations,
                    res.reason);
        failures++;
      }
      rc_optim_free(o);
    }
  }
  free(seen);
  /* every miss is printed above */
  assert_int_equal(failures, 0);
}

/* the history's x are the caller's units and the aux figures are kept */
static void test_scaling_and_aux(void **state) {
  (void)state;
  const rc_problem *pb = &rc_problems[0];
  rc_optim *o = rc_make(pb, "BOBYQA", 200, false);
  rc_optim_result res;
  rc_diag d = {{0}};
  assert_int_equal(rc_optim_run(o, pb->fn, NULL, &res, &d), RC_OK);
  for (int i = 0; i < res.evaluations; i++) {
    rc_optim_point p = rc_optim_history(o, i);
    assert_true(p.f.aux[0] == p.x[0]);
  }
  rc_optim_point best = rc_optim_history(o, res.best);
  assert_close(best.x[0], 1.5, 1e-4);
  assert_close(best.x[1], 2.5, 1e-4);
  assert_close(best.x[2], 170, 1e-3);
  assert_string_equal(rc_optim_algorithm(o), "BOBYQA");
  assert_int_equal(rc_optim_stage_count(o), 1);
  assert_string_equal(rc_optim_stage_name(o, 0), "start");
  assert_string_equal(rc_optim_stage_name(o, 1), "BOBYQA");
  rc_optim_free(o);
}

/* GLOBAL+LOCAL: the stages in order, the budget split and never exceeded */
static void test_stages_and_budget(void **state) {
  (void)state;
  const rc_problem *pb = &rc_problems[1];
  for (int maxeval = 2; maxeval <= 200; maxeval += 37) {
    rc_optim *o = rc_make(pb, "crs2_lm + LN_BOBYQA", maxeval, false);
    assert_int_equal(rc_optim_set_global_share(o, 0.5), RC_OK);
    rc_optim_result res;
    rc_diag d = {{0}};
    assert_int_equal(rc_optim_run(o, pb->fn, NULL, &res, &d), RC_OK);
    assert_string_equal(rc_optim_algorithm(o), "CRS2_LM+BOBYQA");
    assert_true(res.evaluations <= maxeval);
    int n1 = 0, n2 = 0;
    for (int i = 0; i < res.evaluations; i++) {
      int s = rc_optim_history(o, i).stage;
      n1 += s == 1;
      n2 += s == 2;
    }
    /* the global stage gets at most its share of the evaluations after the start */
    assert_true(n1 <= (maxeval - 1) / 2);
    if (maxeval >= 100) assert_true(n2 > 0);
    rc_optim_free(o);
  }
  /* the start only */
  rc_optim *o = rc_make(pb, "", 1, false);
  rc_optim_result res;
  rc_diag d = {{0}};
  assert_int_equal(rc_optim_run(o, pb->fn, NULL, &res, &d), RC_OK);
  assert_int_equal(res.evaluations, 1);
  assert_int_equal(res.best, 0);
  rc_optim_free(o);
}

/* the counts of the reason: a stage's new evaluations (history rows it added)
 * and NLopt's repeats of the point just evaluated, which cost nothing but use
 * NLopt's budget. maxeval 2 with one local stage: the start (1 evaluation),
 * then BOBYQA's budget of 1 is its call at the start again: 0 new, 1 repeat */
static void test_reason_counts(void **state) {
  (void)state;
  const rc_problem *pb = &rc_problems[1];
  rc_optim *o = rc_make(pb, "LN_BOBYQA", 2, false);
  rc_optim_result res;
  rc_diag d = {{0}};
  assert_int_equal(rc_optim_run(o, pb->fn, NULL, &res, &d), RC_OK);
  assert_int_equal(res.evaluations, 1);
  assert_int_equal(rc_optim_history_count(o), 1);
  assert_string_equal(res.reason, "BOBYQA: maxeval reached (0 new evaluations; NLopt also "
                                  "counted 1 repeat of the point just evaluated)");
  rc_optim_free(o);
  /* with room, the new evaluations of the stage and the start add up to the total */
  o = rc_make(pb, "LN_BOBYQA", 12, false);
  assert_int_equal(rc_optim_run(o, pb->fn, NULL, &res, &d), RC_OK);
  char want[128];
  snprintf(want, sizeof want, "(%d new evaluation%s", res.evaluations - 1,
           res.evaluations == 2 ? "" : "s");
  assert_non_null(strstr(res.reason, want));
  rc_optim_free(o);
}

/* the same seed gives the same evaluation trace, another seed another one */
static void test_reproducible(void **state) {
  (void)state;
  static const char *const algos[] = {"CRS2_LM+BOBYQA", "ISRES", "ISRES+COBYLA", "DIRECT_L",
                                      "AUGLAG(SBPLX)"};
  for (size_t a = 0; a < sizeof algos / sizeof algos[0]; a++) {
    const rc_problem *pb = &rc_problems[strstr(algos[a], "ISRES") || strstr(algos[a], "AUGLAG")
                                            ? 4
                                            : 1];
    rc_optim *o[3];
    rc_optim_result res[3];
    for (int r = 0; r < 3; r++) {
      o[r] = rc_make(pb, algos[a], 300, pb->constrained);
      if (r == 2) assert_int_equal(rc_optim_set_seed(o[r], 999), RC_OK);
      rc_diag d = {{0}};
      assert_int_equal(rc_optim_run(o[r], pb->fn, NULL, &res[r], &d), RC_OK);
    }
    assert_int_equal(res[0].evaluations, res[1].evaluations);
    assert_int_equal(res[0].best, res[1].best);
    bool differs = res[0].evaluations != res[2].evaluations;
    for (int i = 0; i < res[0].evaluations; i++) {
      rc_optim_point p = rc_optim_history(o[0], i), q = rc_optim_history(o[1], i);
      assert_int_equal(p.stage, q.stage);
      assert_memory_equal(p.x, q.x, sizeof(double) * (size_t)pb->n);
      assert_memory_equal(&p.f.objective, &q.f.objective, sizeof(double));
      if (!differs && i < res[2].evaluations) {
        rc_optim_point s = rc_optim_history(o[2], i);
        differs = memcmp(p.x, s.x, sizeof(double) * (size_t)pb->n) != 0;
      }
    }
    /* the deterministic ones do not depend on the seed */
    if (strstr(algos[a], "CRS2") || strstr(algos[a], "ISRES")) assert_true(differs);
    if (!strcmp(algos[a], "DIRECT_L")) assert_false(differs);
    for (int r = 0; r < 3; r++) rc_optim_free(o[r]);
  }
}

/* Ctrl-C: the flag set during evaluation k stops before evaluation k + 1, and
 * the best of the k is the result; for every algorithm */
static void test_stop_flag(void **state) {
  (void)state;
  rc_seen *seen = calloc(1, sizeof *seen);
  assert_non_null(seen);
  for (int a = 0; a < RC_N_CASES; a++) {
    const rc_algo_case *c = &rc_cases[a];
    const rc_problem *pb = &rc_problems[c->constraint ? 4 : 1];
    for (int stop_at = 1; stop_at <= 40; stop_at += 13) {
      volatile sig_atomic_t flag = 0;
      memset(seen, 0, sizeof *seen);
      seen->pb = pb;
      seen->stop_at = stop_at;
      seen->flag = &flag;
      rc_optim *o = rc_make(pb, c->algorithm, c->maxeval, pb->constrained);
      rc_optim_set_stop_flag(o, &flag);
      rc_optim_result res;
      rc_diag d = {{0}};
      assert_int_equal(rc_optim_run(o, rc_recording, seen, &res, &d), RC_OK);
      if (res.evaluations != stop_at || !res.stopped) {
        print_error("%s: stop at %d: %d evaluations, stopped %d (%s)\n", c->algorithm, stop_at,
                    res.evaluations, res.stopped, res.reason);
        fail();
      }
      rc_check_history(o, pb, seen, &res, 0);
      assert_non_null(strstr(res.reason, "stopped"));
      rc_optim_free(o);
    }
  }
  free(seen);
}

/* an observer that refuses stops the run like the flag */
static bool rc_refuse_at_5(void *user, const rc_optim *o, const rc_optim_point *p, int best) {
  (void)o;
  int *calls = user;
  (*calls)++;
  assert_true(best >= 0 && best < p->eval);
  return p->eval < 5;
}

static void test_observer(void **state) {
  (void)state;
  const rc_problem *pb = &rc_problems[0];
  rc_optim *o = rc_make(pb, "SBPLX", 500, false);
  int calls = 0;
  rc_optim_set_observer(o, rc_refuse_at_5, &calls);
  rc_optim_result res;
  rc_diag d = {{0}};
  assert_int_equal(rc_optim_run(o, pb->fn, NULL, &res, &d), RC_OK);
  assert_int_equal(calls, 5);
  assert_int_equal(res.evaluations, 5);
  assert_true(res.stopped);
  rc_optim_free(o);
}

/* a slow objective meets maxtime */
static void rc_slow(void *user, const double *x, rc_optim_eval *out) {
  struct timespec ts = {0, 2000000L};
  nanosleep(&ts, NULL);
  rc_rosenbrock(user, x, out);
}

static void test_maxtime(void **state) {
  (void)state;
  const rc_problem *pb = &rc_problems[1];
  rc_optim *o = rc_make(pb, "CRS2_LM+SBPLX", 0, false);
  assert_int_equal(rc_optim_set_maxtime(o, 0.2), RC_OK);
  rc_optim_result res;
  rc_diag d = {{0}};
  assert_int_equal(rc_optim_run(o, rc_slow, NULL, &res, &d), RC_OK);
  assert_true(res.evaluations >= 2);
  assert_true(res.evaluations < 1000);
  assert_true(res.wall < 2.0);
  assert_non_null(strstr(res.reason, "maxtime"));
  assert_false(res.stopped);
  rc_optim_free(o);
}

/* an agreed clock (MPI ranks): 10 ms a call, and the stop flag raised at a call */
typedef struct rc_fake_clock {
  int calls, stop_at;
  volatile sig_atomic_t *flag;
} rc_fake_clock;

static double rc_fake_now(void *user) {
  rc_fake_clock *c = user;
  c->calls++;
  if (c->stop_at > 0 && c->calls >= c->stop_at) *c->flag = 1;
  return 100.0 + 0.01 * c->calls;
}

/* maxtime and a stage's share of it on the agreed clock alone: the same steps
 * whatever the real time, every point within its stage's limit */
static void test_clock(void **state) {
  (void)state;
  const rc_problem *pb = &rc_problems[1];
  rc_optim *o[2];
  rc_optim_result res[2];
  for (int r = 0; r < 2; r++) {
    rc_fake_clock clock = {0};
    o[r] = rc_make(pb, "CRS2_LM+SBPLX", 0, false);
    assert_int_equal(rc_optim_set_maxtime(o[r], 1.0), RC_OK);
    rc_optim_set_clock(o[r], rc_fake_now, &clock);
    rc_diag d = {{0}};
    assert_int_equal(rc_optim_run(o[r], r ? rc_slow : pb->fn, NULL, &res[r], &d), RC_OK);
    assert_true(clock.calls > 2 * res[r].evaluations);
    /* the global stage ends at 0.6 s, the polish at 1 s, both on this clock */
    const char *g = strstr(res[r].reason, "CRS2_LM: maxtime reached");
    assert_non_null(g);
    assert_non_null(strstr(g, "SBPLX: maxtime reached"));
    assert_close(res[r].wall, 1.0, 0.025);
    int in_polish = 0;
    for (int i = 0; i < res[r].evaluations; i++) {
      rc_optim_point p = rc_optim_history(o[r], i);
      /* an evaluation starts before the limit and takes one tick */
      assert_true(p.elapsed <= (p.stage == 2 ? 1.0 : 0.6) + 0.0101);
      in_polish += p.stage == 2;
    }
    assert_true(in_polish > 0);
  }
  /* the second run's objective sleeps: the same history all the same */
  assert_int_equal(res[0].evaluations, res[1].evaluations);
  for (int i = 0; i < res[0].evaluations; i++) {
    rc_optim_point p = rc_optim_history(o[0], i), q = rc_optim_history(o[1], i);
    assert_memory_equal(p.x, q.x, sizeof(double) * (size_t)pb->n);
    assert_memory_equal(&p.elapsed, &q.elapsed, sizeof(double));
  }
  for (int r = 0; r < 2; r++) rc_optim_free(o[r]);

  /* the clock raises the stop flag (a stop agreed among ranks): the next
   * evaluation is not done */
  volatile sig_atomic_t flag = 0;
  rc_fake_clock clock = {.stop_at = 21, .flag = &flag};
  rc_optim *s = rc_make(pb, "SBPLX", 500, false);
  rc_optim_set_stop_flag(s, &flag);
  rc_optim_set_clock(s, rc_fake_now, &clock);
  rc_optim_result rs;
  rc_diag d = {{0}};
  assert_int_equal(rc_optim_run(s, pb->fn, NULL, &rs, &d), RC_OK);
  /* t0, the start's two calls, the stage's, then two an evaluation: call 21
   * begins evaluation 10 */
  assert_int_equal(rs.evaluations, 9);
  assert_true(rs.stopped);
  assert_non_null(strstr(rs.reason, "stopped"));
  rc_optim_free(s);
}

/* ---- bad configurations ---- */

static void want_bad(rc_status st, const rc_diag *d, const char *needle) {
  assert_int_not_equal(st, RC_OK);
  if (!strstr(d->msg, needle)) {
    print_error("message \"%s\" does not contain \"%s\"\n", d->msg, needle);
    fail();
  }
}

static void test_bad_config(void **state) {
  (void)state;
  rc_optim *o = NULL;
  rc_diag d = {{0}};
  double lo[2] = {0, 1}, hi[2] = {1, 1};
  want_bad(rc_optim_new(2, lo, hi, &o, &d), &d, "expected finite lower < upper");
  assert_null(o);
  want_bad(rc_optim_new(0, lo, hi, &o, &d), &d, "dimensions");
  hi[1] = 2;
  assert_int_equal(rc_optim_new(2, lo, hi, &o, &d), RC_OK);
  want_bad(rc_optim_set_algorithm(o, "FOO", &d), &d, "unknown algorithm \"FOO\"");
  want_bad(rc_optim_set_algorithm(o, "AUGLAG", &d), &d, "AUGLAG(BOBYQA)");
  want_bad(rc_optim_set_algorithm(o, "AUGLAG(XYZ)", &d), &d, "inside AUGLAG");
  want_bad(rc_optim_set_algorithm(o, "BOBYQA+CRS2_LM", &d), &d, "GLOBAL+LOCAL");
  want_bad(rc_optim_set_algorithm(o, "CRS2_LM+ISRES", &d), &d, "GLOBAL+LOCAL");
  want_bad(rc_optim_set_algorithm(o, "CRS2_LM+BOBYQA+SBPLX", &d), &d, "more than two");
  /* NLopt spellings are accepted */
  assert_int_equal(rc_optim_set_algorithm(o, "NLOPT_GN_CRS2_LM+nlopt_ln_sbplx", &d), RC_OK);
  assert_string_equal(rc_optim_algorithm(o), "CRS2_LM+SBPLX");
  /* the constraint needs a stage that takes it */
  assert_int_equal(rc_optim_set_constraint(o, true), RC_OK);
  want_bad(rc_optim_check(o, &d), &d, "does not take the inequality constraint");
  assert_int_equal(rc_optim_set_algorithm(o, "AUGLAG(SBPLX)", &d), RC_OK);
  assert_int_equal(rc_optim_check(o, &d), RC_OK);
  /* the default follows the constraint */
  assert_int_equal(rc_optim_set_algorithm(o, "", &d), RC_OK);
  assert_string_equal(rc_optim_algorithm(o), "ISRES+COBYLA");
  assert_int_equal(rc_optim_set_constraint(o, false), RC_OK);
  assert_string_equal(rc_optim_algorithm(o), "CRS2_LM+BOBYQA");
  /* a global search without a limit never stops */
  assert_false(rc_optim_unlimited(o)); /* maxeval still set */
  assert_int_equal(rc_optim_set_maxeval(o, 0), RC_OK);
  want_bad(rc_optim_check(o, &d), &d, "stops only on maxeval or maxtime");
  assert_true(rc_optim_unlimited(o)); /* the limits' fault, for the caller to name */
  assert_int_equal(rc_optim_set_maxtime(o, 1), RC_OK);
  assert_false(rc_optim_unlimited(o));
  assert_int_equal(rc_optim_check(o, &d), RC_OK);
  assert_int_equal(rc_optim_set_population(o, 2), RC_OK);
  want_bad(rc_optim_check(o, &d), &d, "population 2 is below n + 1");
  assert_int_equal(rc_optim_set_population(o, 0), RC_OK);
  /* setters refuse what they cannot take */
  double x0[2] = {0.5, 2.5};
  assert_int_equal(rc_optim_set_start(o, x0), RC_ERR_RANGE);
  assert_int_equal(rc_optim_set_maxeval(o, -1), RC_ERR_VALUE);
  assert_int_equal(rc_optim_set_maxtime(o, -1), RC_ERR_VALUE);
  assert_int_equal(rc_optim_set_xtol(o, 1), RC_ERR_VALUE);
  assert_int_equal(rc_optim_set_ftol_abs(o, NAN), RC_ERR_VALUE);
  assert_int_equal(rc_optim_set_global_share(o, 1), RC_ERR_VALUE);
  assert_int_equal(rc_optim_set_global_share(o, 0), RC_ERR_VALUE);
  assert_int_equal(rc_optim_set_maxtime(o, INFINITY), RC_ERR_VALUE);
  assert_int_equal(rc_optim_set_ftol_abs(o, -1e-9), RC_ERR_VALUE);
  assert_int_equal(rc_optim_set_xtol(o, -1e-9), RC_ERR_VALUE);
  assert_int_equal(rc_optim_set_population(o, -1), RC_ERR_VALUE);
  /* a refused value leaves the setting as it was: still no population, a limit */
  assert_int_equal(rc_optim_check(o, &d), RC_OK);
  rc_optim_free(o);
  /* NEWUOA needs two dimensions */
  double l1 = 0, h1 = 1;
  assert_int_equal(rc_optim_new(1, &l1, &h1, &o, &d), RC_OK);
  assert_int_equal(rc_optim_set_algorithm(o, "NEWUOA_BOUND", &d), RC_OK);
  want_bad(rc_optim_check(o, &d), &d, "at least 2 dimensions");
  rc_optim_result res;
  want_bad(rc_optim_run(o, rc_one_d, NULL, &res, &d), &d, "at least 2 dimensions");
  assert_int_equal(rc_optim_history_count(o), 0);
  rc_optim_free(o);
  assert_non_null(strstr(rc_optim_algorithm_list(), "AUGLAG"));
}

/* an objective that is not a number somewhere is never the best */
static void rc_nan_left(void *user, const double *x, rc_optim_eval *out) {
  rc_one_d(user, x, out);
  if (x[0] < 1) out->objective = NAN;
}

static void test_nan_never_best(void **state) {
  (void)state;
  double lo = 0, hi = 3, x0 = 2.9;
  rc_optim *o = NULL;
  rc_diag d = {{0}};
  assert_int_equal(rc_optim_new(1, &lo, &hi, &o, &d), RC_OK);
  assert_int_equal(rc_optim_set_algorithm(o, "DIRECT_L", &d), RC_OK);
  assert_int_equal(rc_optim_set_start(o, &x0), RC_OK);
  assert_int_equal(rc_optim_set_maxeval(o, 100), RC_OK);
  rc_optim_result res;
  assert_int_equal(rc_optim_run(o, rc_nan_left, NULL, &res, &d), RC_OK);
  rc_optim_point best = rc_optim_history(o, res.best);
  assert_true(best.x[0] >= 1);
  assert_close(best.x[0], 1, 1e-2);
  rc_optim_free(o);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_known_minima),     cmocka_unit_test(test_scaling_and_aux),
      cmocka_unit_test(test_stages_and_budget), cmocka_unit_test(test_reproducible),
      cmocka_unit_test(test_reason_counts),
      cmocka_unit_test(test_stop_flag),        cmocka_unit_test(test_observer),
      cmocka_unit_test(test_maxtime),          cmocka_unit_test(test_bad_config),
      cmocka_unit_test(test_nan_never_best),   cmocka_unit_test(test_clock),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

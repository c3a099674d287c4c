/* rc_optim.h - a bounded, derivative-free minimizer around NLopt, for any plain
 * C objective (railcal's tuning objective is one: optimize/rc_tune.h).
 *
 * Like NLopt's own API: an opaque object created with the immutable choices
 * (dimension and bounds), then rc_optim_set_* calls that each return a status,
 * then rc_optim_run. What it adds to NLopt:
 * - scaling: the optimizer sees u in [0, 1]^n, the objective x = lower + u
 *   (upper - lower) in the caller's units; u is clamped to [0, 1] and x to
 *   [lower, upper] before every evaluation, so the objective never sees a point
 *   outside the bounds, whatever an algorithm does;
 * - stages: the start point is evaluated first (stage 0, "start"), then one or
 *   two NLopt runs: "GLOBAL+LOCAL" is a global search followed by a local polish
 *   from the best point so far; the global stage gets global_share of maxeval
 *   and maxtime, the local one what is left;
 * - a history of every evaluation (x, objective, constraint, the caller's aux
 *   figures, the stage), and the best point over all of them: the feasible point
 *   (constraint <= 0) with the lowest objective, else the least infeasible; the
 *   first one wins a tie, so the start is kept unless something is better;
 * - one inequality constraint g(x) <= 0 computed by the same call as the
 *   objective: NLopt asks for the objective and then the constraint at the same
 *   point, the constraint comes from a cache of the last evaluation (a point
 *   not in the cache is evaluated and recorded);
 * - a stop flag (set from a signal handler): the next evaluation is not done,
 *   nlopt_force_stop ends the stage, and the best point so far is the result;
 * - reproducibility: nlopt_srand(seed + stage) before each stage, so a run with
 *   the same seed evaluates the same points in the same order;
 * - a point NLopt asks for again right after it was evaluated (the start in a
 *   first population, the best point a polish starts from) is answered from the
 *   cache: not evaluated, not recorded; an objective or constraint that is NaN
 *   is kept in the history as NaN, NLopt sees +inf, and it is never the best.
 *
 * Algorithms (names as NLopt's without the NLOPT_ and GN_/LN_ prefixes, which
 * may be given; any case):
 *   global  CRS2_LM, ISRES (takes the constraint), DIRECT_L
 *   local   BOBYQA, SBPLX, NELDERMEAD, NEWUOA_BOUND (n >= 2), COBYLA (takes the
 *           constraint), AUGLAG(L) with L one of the others (takes the
 *           constraint through an augmented Lagrangian around L)
 * An algorithm is one name, or GLOBAL+LOCAL. The default is CRS2_LM+BOBYQA, and
 * with a constraint ISRES+COBYLA; with a constraint every stage must take it. */
#ifndef RC_OPTIM_H
#define RC_OPTIM_H

#include <signal.h>
#include <stdbool.h>
#include <stdint.h>

#include "core/rc_status.h"
#include "params/rc_params.h"

/* most dimensions */
#define RC_OPTIM_MAX_DIM 64
/* figures of the caller's kept per evaluation */
#define RC_OPTIM_AUX 4
/* stages: start, then up to two NLopt runs */
#define RC_OPTIM_STAGES 3

typedef struct rc_optim rc_optim;

/* what one evaluation gives */
typedef struct rc_optim_eval {
  double objective;          /* to be minimized */
  double constraint;         /* g(x): feasible when <= 0 (read only with a constraint) */
  double aux[RC_OPTIM_AUX];  /* anything the caller wants kept in the history */
} rc_optim_eval;

/* the objective at x (n values within the bounds, the caller's units); out is
 * zeroed before the call */
typedef void (*rc_optim_fn)(void *user, const double *x, rc_optim_eval *out);

/* one evaluation of the history */
typedef struct rc_optim_point {
  int eval;                  /* 1-based number of the evaluation */
  int stage;                 /* 0: the start; 1, 2: the NLopt stages */
  const double *x;           /* n values (valid until the next evaluation or free) */
  rc_optim_eval f;
  double elapsed;            /* s since the run started, after this evaluation */
} rc_optim_point;

/* called after every evaluation with the new point and the index of the best
 * one so far; returning false stops the run like the stop flag (a failed write
 * of the history, say) */
typedef bool (*rc_optim_observer)(void *user, const rc_optim *o, const rc_optim_point *p,
                                  int best);

/* how a run ended */
typedef struct rc_optim_result {
  int evaluations;           /* history length */
  int best;                  /* index of the best point in the history */
  bool stopped;              /* by the stop flag or the observer */
  int last_code;             /* nlopt_result of the last stage that ran */
  char reason[256];          /* per stage how it ended and its new evaluations:
                                "COBYLA: xtol reached (12 new evaluations)"; or
                                "maxeval reached", "stopped", ... */
  double wall;               /* s */
} rc_optim_result;

/* a minimizer over [lower, upper] (n values each, lower < upper, finite) */
rc_status rc_optim_new(int n, const double *lower, const double *upper, rc_optim **out,
                       rc_diag *diag);
void rc_optim_free(rc_optim *o);

/* the algorithm as text ("" or NULL: the default); checked against the
 * constraint setting and the dimension by rc_optim_run and rc_optim_check */
rc_status rc_optim_set_algorithm(rc_optim *o, const char *text, rc_diag *diag);
/* with an inequality constraint (rc_optim_eval.constraint <= 0) */
rc_status rc_optim_set_constraint(rc_optim *o, bool on);
/* at most this many evaluations in all, the start included (0: no limit) */
rc_status rc_optim_set_maxeval(rc_optim *o, int maxeval);
/* at most this much wall time [s] (0: no limit) */
rc_status rc_optim_set_maxtime(rc_optim *o, double maxtime);
/* stop a stage when a step changes every u by less than xtol (0: off) */
rc_status rc_optim_set_xtol(rc_optim *o, double xtol);
/* stop a stage when the objective changes by less than ftol (0: off) */
rc_status rc_optim_set_ftol_abs(rc_optim *o, double ftol);
/* share of maxeval and maxtime for the global stage of GLOBAL+LOCAL, in (0, 1) */
rc_status rc_optim_set_global_share(rc_optim *o, double share);
/* population of a global stage (0: NLopt's default) */
rc_status rc_optim_set_population(rc_optim *o, int population);
/* seed of NLopt's random numbers */
rc_status rc_optim_set_seed(rc_optim *o, uint64_t seed);
/* the start point (n values within the bounds; default: the middle) */
rc_status rc_optim_set_start(rc_optim *o, const double *x0);
/* a flag set asynchronously to stop (Ctrl-C) */
void rc_optim_set_stop_flag(rc_optim *o, volatile sig_atomic_t *flag);
void rc_optim_set_observer(rc_optim *o, rc_optim_observer fn, void *user);

/* the elapsed time [s, from any origin] that every process of a job running the
 * same minimization agrees on (MPI ranks: rank 0's clock); it is called at the
 * same points on every process (before and after each evaluation, before each
 * stage, at the end) and may also update the stop flag to the agreed one. With a
 * clock, maxtime and a stage's share of it are checked before each evaluation
 * only (NLopt's own time limit is not used), so every process takes the same
 * steps. */
typedef double (*rc_optim_clock)(void *user);
void rc_optim_set_clock(rc_optim *o, rc_optim_clock fn, void *user);

/* check the configuration without running (algorithm, constraint, dimension,
 * a global stage without maxeval or maxtime) */
rc_status rc_optim_check(const rc_optim *o, rc_diag *diag);

/* true when a stage is a global search and neither maxeval nor maxtime stops it
 * (the one check of rc_optim_check that is about the limits, not the algorithm) */
bool rc_optim_unlimited(const rc_optim *o);

/* minimize fn; the history and result stay in o until the next run or free.
 * Fails only on a bad configuration or when NLopt refuses it (no evaluation
 * then, or the start only); an NLopt stage that ends with an error after some
 * evaluations still leaves the best point (reason says what happened) */
rc_status rc_optim_run(rc_optim *o, rc_optim_fn fn, void *user, rc_optim_result *res,
                       rc_diag *diag);

/* the history: count, and point i (0-based; x valid until the next evaluation) */
int rc_optim_history_count(const rc_optim *o);
rc_optim_point rc_optim_history(const rc_optim *o, int i);

/* the normalized algorithm ("CRS2_LM+BOBYQA"), its number of NLopt stages and
 * each stage's name ("start" for 0, "CRS2_LM", "AUGLAG(BOBYQA)") */
const char *rc_optim_algorithm(const rc_optim *o);
int rc_optim_stage_count(const rc_optim *o);
const char *rc_optim_stage_name(const rc_optim *o, int stage);

/* the names offered, for help texts: "CRS2_LM, ISRES, ..." */
const char *rc_optim_algorithm_list(void);

#endif

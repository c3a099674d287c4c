/* rc_tune.h - railcal's tuning objective (SPEC 8): a candidate set of gains
 * evaluated over one fixed sample set.
 *
 * An evaluator holds the nominal parameter set, the spreads, the sample set
 * (plan, seed, N: common random numbers, the same every evaluation, so the
 * objective is a deterministic function of the gains) and one batch worker per
 * thread, allocated once. An evaluation puts the gains into a copy of the
 * nominal set; gains that fail the parameter checks (I_sync0 above I_max, say)
 * are not simulated and get the infeasible figures below. Otherwise every
 * sample is run by rc_batch_map (the sweep's map, OpenMP dynamic schedule;
 * under MPI rc_mpi_map, each rank its block, every row gathered to every rank),
 * each sample's t and outcome stored by its index, and the figures are reduced
 * in sample order afterwards: bit-identical for any thread and rank count.
 *
 *   t_i        t_engage of sample i when ENGAGED, else t_penalty
 *   statistic  mean, p95 (type-7 quantile) or cvar95 (mean of the ceil(N/20)
 *              largest t_i) of the t_i
 *   objective  statistic + w_blockout * blockout_rate
 *   constraint blockout_rate - max_blockout_rate (feasible <= 0); with
 *              constraints: (spec->con) the largest of that and of every
 *              (value_k - bound_k) / |bound_k| (bound 0: / 1), a NaN value
 *              (no sample defines the metric) counting 1: one inequality for
 *              NLopt that holds when every constraint does
 *   infeasible gains: objective 2 t_penalty + w_blockout and constraint 1,
 *              worse than any gains that can be simulated
 * The figures reported with them: the mean and p95 of t_engage over the
 * engaged samples, the block-out rate (BLOCKOUT outcomes / N) with its 95 %
 * Wilson interval. */
#ifndef RC_TUNE_H
#define RC_TUNE_H

#include <stdbool.h>
#include <stdint.h>

#include "batch/rc_blocking.h"
#include "batch/rc_sweep.h"
#include "core/rc_enums.h"
#include "optimize/rc_optim.h"
#include "params/rc_params.h"
#include "params/rc_spread.h"
#include "params/rc_tune_spec.h"

/* the history's aux figures of rc_optim_eval */
enum { RC_TUNE_AUX_MEAN = 0, RC_TUNE_AUX_P95 = 1, RC_TUNE_AUX_BLOCKOUT = 2 };

/* the controller states a tunable belongs to, for "how many samples ran it":
 * a sample ran PRESYNC when t_p1 > 0, SYNC when t_p2 > 0, UNBLOCK when t_p3 >
 * 0, INDEX when t_p4 > 0, OVERRIDE when t_override > 0 (the plant phases the
 * supervisor's states drive, from rc_result); SINGLE: every sample under
 * single_pi; RETURN never in an engagement (the neutral direction: every
 * sample) */
typedef enum rc_tune_state {
  RC_TS_PRESYNC,
  RC_TS_SYNC,
  RC_TS_UNBLOCK,
  RC_TS_INDEX,
  RC_TS_OVERRIDE,
  RC_TS_RETURN,
  RC_TS_SINGLE,
  RC_TS_COUNT
} rc_tune_state;

/* "PRESYNC", ... */
extern const char *const rc_tune_state_names[RC_TS_COUNT];

/* the state that uses tunable id */
rc_tune_state rc_tune_state_of(rc_param_id id);

/* forward: the figures of one gain set */
struct rc_tune_figures;

/* true when a sample of the set whose figures are in ran the state that uses
 * tunable id: else the set does not identify it (any value gives the same
 * figures), and tune leaves it out of the overlay and the DCM */
bool rc_tune_identified(const struct rc_tune_figures *in, rc_param_id id);

/* a tuned value at (within 1e-6 of the range from) a bound: -1 lower, 1 upper,
 * 0 inside */
int rc_tune_at_bound(double value, double lower, double upper);

/* a tuned value near a bound: within 1 % of the range from it but not at it
 * (rc_tune_at_bound 0): -1 lower, 1 upper, 0 neither. A note only: it changes
 * neither at_bound nor the verdict */
int rc_tune_near_bound(double value, double lower, double upper);

/* one gain set over one sample set; times in s */
typedef struct rc_tune_figures {
  int64_t n;               /* samples */
  int64_t engaged;         /* ENGAGED samples */
  int64_t blockouts;       /* BLOCKOUT samples */
  double statistic;        /* of t_i */
  double objective;        /* statistic + w_blockout * blockout_rate */
  double constraint;       /* blockout_rate - max_blockout_rate (0 without one) */
  double mean_t_engage;    /* over the engaged samples (NaN when none) */
  double p95_t_engage;
  double blockout_rate;
  double blockout_lo, blockout_hi;  /* 95 % Wilson interval */
  bool infeasible;         /* the gains fail the parameter checks: nothing simulated */
  int n_con;               /* the spec's constraints (spec->con) */
  double con_value[RC_TUNE_CON_MAX];   /* the statistic of the metric (SI; NaN: no sample
                                        * defines it, or infeasible gains) */
  double con_margin[RC_TUNE_CON_MAX];  /* bound - value (>= 0: it holds) */
  bool con_ok[RC_TUNE_CON_MAX];        /* value <= bound */
  bool con_all_ok;                     /* every constraint (and max_blockout_rate) holds */
  int64_t visits[RC_TS_COUNT];         /* samples that ran each state (rc_tune_state) */
  int64_t simulated, failures;         /* simulated samples; those that did not engage */
  double failure_rate, failure_lo, failure_hi; /* failures / simulated, 95 % Wilson */
  bool cycle;                          /* a cycle tune (optimize/rc_tune_cycle.h): */
  int64_t cycles, cycles_failed;       /* cycles (vehicles x repeat), those with a failure */
  double cycle_failure_rate, cycle_lo, cycle_hi; /* cycles_failed / cycles, 95 % Wilson */
  /* blocking_safety T_c/T_I over the simulated samples that define it, and
   * whether their parameters enforce the blocking (synchronizer.enforce_blocking;
   * over points: the range of the points that do, any of them); what the warning
   * of batch/rc_blocking.h is built from */
  rc_blocking_range blocking;
  bool enforce_blocking;
  char why[1024];          /* the check that failed */
} rc_tune_figures;

typedef struct rc_tune_eval rc_tune_eval;

/* an evaluator of the spec's objective over the sample set (plan, seed, n) of
 * the spreads, with threads OpenMP threads (>= 1) */
rc_status rc_tune_eval_new(const rc_param_set *nominal, const rc_spread_set *spread,
                           const rc_tune_spec *spec, rc_plan plan, uint64_t seed, int64_t n,
                           int threads, rc_tune_eval **out, rc_diag *diag);
void rc_tune_eval_free(rc_tune_eval *e);

/* an evaluator over several operating points (spec->n_pts of them, or any n_pts
 * >= 1): point k's nominal set and spreads, each with its own sample set of the
 * same plan, seed and n. The figures of a run: objective = sum of weight_k *
 * objective_k, statistic likewise; counts, block-out rate (with its Wilson
 * interval) and the t_engage figures over all samples of all points; the
 * combined constraint the largest of the points' (every constraint must hold
 * at every point); each constraint's value the worst over the points (NaN when
 * one is NaN), ok when it holds at all. Evaluated point by point, each
 * bit-identical for any thread count. */
rc_status rc_tune_eval_new_points(int n_pts, const rc_param_set *const *nominal,
                                  const rc_spread_set *const *spread, const double *weight,
                                  const rc_tune_spec *spec, rc_plan plan, uint64_t seed,
                                  int64_t n, int threads, rc_tune_eval **out, rc_diag *diag);

/* operating points of an evaluator (0: a plain one) and point k's figures in
 * the last run */
int rc_tune_eval_points(const rc_tune_eval *e);
const rc_tune_figures *rc_tune_eval_point(const rc_tune_eval *e, int k);

/* replace the evaluator's spec (the same tunables and constraints, other
 * bounds: a front's step); for every point of a multi-point one too */
void rc_tune_eval_set_spec(rc_tune_eval *e, const rc_tune_spec *spec);

/* the figures of gains x (spec->n values, documented units) */
void rc_tune_eval_run(rc_tune_eval *e, const double *x, rc_tune_figures *out);

/* a job list instead of the plan's samples (the events of a drive cycle,
 * optimize/rc_tune_cycle.h): sample k of [0, n) is job(job_user, k, ...) over
 * the candidate set (rc_tune_eval_candidate), run with rc_mpi_eval; after the
 * figures are reduced, reduce(job_user, outcomes, n, figures) adds its own
 * (before the constraints are). Not for a multi-point evaluator. */
typedef void (*rc_tune_reduce_fn)(void *user, const rc_outcome *outcome, int64_t n,
                                  rc_tune_figures *out);
void rc_tune_eval_set_jobs(rc_tune_eval *e, rc_sweep_job_fn job, void *job_user,
                           rc_tune_reduce_fn reduce);
/* the nominal set with the candidate gains of the run in progress */
const rc_param_set *rc_tune_eval_candidate(const rc_tune_eval *e);

/* sample i's t_engage (NaN when not engaged) and outcome in the last run */
double rc_tune_eval_t_engage(const rc_tune_eval *e, int64_t i);
rc_outcome rc_tune_eval_outcome(const rc_tune_eval *e, int64_t i);

/* an rc_optim_fn over an evaluator (user: the rc_tune_eval): objective,
 * constraint, aux = {mean_t_engage, p95_t_engage, blockout_rate} */
void rc_tune_objective(void *user, const double *x, rc_optim_eval *out);

/* the statistic of n values t (t is reordered) */
double rc_tune_statistic(rc_tune_stat stat, double *t, size_t n);

/* figures from per-sample t_engage (NaN unless engaged) and outcomes: what
 * rc_tune_eval_run reduces to (exposed for tests); scratch holds n doubles */
void rc_tune_reduce(const rc_tune_spec *spec, const double *t_engage, const rc_outcome *outcome,
                    int64_t n, double *scratch, rc_tune_figures *out);

/* the statistic stat of the finite values among v[0 .. n) (v is reordered; NaN
 * when none) */
double rc_tune_con_statistic(rc_tune_cstat stat, double *v, size_t n);

/* the constraints of the spec into out (after rc_tune_reduce): cols[k] holds
 * n per-sample values of constraint k's metric (unused for blockout_rate);
 * scratch n doubles; out->constraint becomes the combined one */
void rc_tune_reduce_constraints(const rc_tune_spec *spec, const double *const *cols, int64_t n,
                                double *scratch, rc_tune_figures *out);

/* a minimizer over the spec's tunables, configured from the spec (algorithm,
 * constraint, limits, tolerances, seed, start) */
rc_status rc_tune_optimizer_new(const rc_tune_spec *spec, rc_optim **out, rc_diag *diag);

#endif

/* rc_subset.h - subset simulation (SPEC 8.2, Au & Beck 2001) over a limit state g(x).
 *
 * The estimator knows nothing of railcal's model: it works in standard normal
 * space, x in R^d with independent N(0, 1) components, over a callback that
 * evaluates g for a batch of states (railcal's model: batch/rc_rare_study.h;
 * the analytic limit states of the tests). The failure probability is
 * p = P(g(x) <= 0).
 *
 * Run r, level 0: N independent states. Level l >= 1: the states of level l-1
 * with g <= b(l-1) (b the p0-quantile of g among them) seed chains that grow by
 * modified (component-wise) Metropolis: component j of the candidate is
 * x_j + proposal * e (e standard normal) accepted with min(1, phi(cand)/phi(x_j)),
 * else x_j; a periodic component (z, a uniform on a circle) moves as
 * u = Phi(x_j) + proposal * sd_z * e wrapped into (0, 1), sd_z the seeds' circular
 * standard deviation of u (at most 1/sqrt(12)), always accepted (the uniform is
 * invariant under a symmetric step on the circle, so z's two ends are
 * neighbours, not the far tails); the candidate is the chain's next state when
 * g(candidate) <= b(l-1), else the chain repeats its state. A run stops at the
 * first level where at least p0 N states have g <= 0:
 *   p_r = prod_l P_l,  P_l = #{g <= b(l)}/N,  P_last = #{g <= 0}/N
 * with the coefficient of variation delta_r^2 = sum_l (1 - P_l)/(N P_l) (1 + gamma_l),
 * gamma_l from the chains' correlation of the indicator (Au & Beck eq. 29; 0 at
 * level 0): SPEC 8.2's CoV. It takes the levels as uncorrelated and the chains of
 * a level as independent; both are not (a level's seeds are states of the
 * previous level's chains, repeated states seed several chains), so the
 * interval uses the lineage estimate instead (Chan & Lai 2013, Lee & Whiteley
 * 2018, for particle methods of which subset simulation is one): every state
 * carries its level-0 ancestor a, and
 *   ln p_r - ln p ~ sum_l sum_k (I_lk - P_l)/(N P_l) = sum_a T_a,
 *   Var(ln p_r) ~ c^2 = sum_a T_a^2
 * (T_a summed over the states of every level that descend from a): the
 * correlation within chains, between chains of shared ancestry and between the
 * levels in one sum. Its degrees of freedom (Satterthwaite, T_a ~ normal)
 * nu = 3 (sum T_a^2)^2 / sum T_a^4, at most the last level's lineages - 1; the
 * 95 % interval: ln p in ln p_r + s^2/2 -+ t_nu s, s^2 = ln(1 + c^2) (p_r
 * log-normal with mean p: the median lies s^2/2 below it). Several
 * independent runs (target_cov) are averaged.
 *
 * Every random number is Philox4x64-10 under key (seed, "SUBSET") at counter
 * (run << 32 | level, chain, step, component): the estimate is a pure function
 * of the options and g, whatever the order g is evaluated in. */
#ifndef RC_SUBSET_H
#define RC_SUBSET_H

#include <stdbool.h>
#include <stdint.h>

#include "core/rc_status.h"

#define RC_SUBSET_MAX_DIMS 64
#define RC_SUBSET_MAX_LEVELS 40
#define RC_SUBSET_MAX_RUNS 64

typedef struct rc_subset_opts {
  uint64_t n_level;  /* N: states per level (>= 10) */
  double p0;         /* conditional probability of a level, (0, 0.5] (default 0.1) */
  double proposal;   /* sd of a normal component's proposal step, standard normal units;
                        z's: proposal x the seeds' circular sd (1) */
  int max_levels;    /* levels of a run at most, 1 .. RC_SUBSET_MAX_LEVELS (20) */
  double target_cov; /* 0: one run; else further independent runs until the
                        estimate's CoV <= target_cov (at most RC_SUBSET_MAX_RUNS) */
  uint64_t seed;
  int d;             /* dimensions, 1 .. RC_SUBSET_MAX_DIMS */
  uint64_t periodic; /* bit j: component j is periodic (z) */
} rc_subset_opts;

/* how a run ended */
typedef enum rc_subset_end {
  RC_SUBSET_GOING,    /* not ended yet */
  RC_SUBSET_REACHED,  /* a level reached g <= 0 with >= p0 N states: the estimate */
  RC_SUBSET_MAXED,    /* max_levels without reaching it: p_r counts the last level's failures */
  RC_SUBSET_STALLED   /* the threshold did not drop (a flat margin: >= p0 N states share g) */
} rc_subset_end;

extern const char *const rc_subset_end_names[4];

/* one level of one run */
typedef struct rc_subset_level {
  int run, level;
  double threshold;   /* b(l): the p0-quantile of g of this level (0 at the last) */
  double p_cond;      /* P_l: share of this level's states with g <= threshold */
  uint64_t n;         /* states (N) */
  uint64_t chains;    /* chains grown from the previous level's seeds (0 at level 0) */
  uint64_t runs;      /* model runs it took (a candidate equal to its state takes none) */
  uint64_t proposed;  /* chain steps (N - chains) */
  uint64_t moved;     /* chain steps that moved to the candidate */
  double accept;      /* moved / proposed (NaN at level 0) */
  uint64_t failures;  /* states with g <= 0 */
  double gamma;       /* chain correlation factor of P_l */
  double delta;       /* CoV of P_l */
  double cov_lineage; /* the run's CoV of p_r up to this level, from the lineages */
  double dof;         /* its degrees of freedom */
  uint64_t lineages;  /* level-0 ancestors among this level's states */
  double g_min, g_max;
  int end;            /* rc_subset_end after this level */
} rc_subset_level;

/* the estimate */
typedef struct rc_subset_result {
  double p;           /* p-hat (mean over the runs) */
  double cov;         /* its coefficient of variation: Au & Beck's delta, the levels
                         taken as uncorrelated, sqrt(sum delta_l^2) (SPEC 8.2) */
  double cov_max;     /* Au & Beck's bound for fully correlated levels, sum delta_l */
  double cov_lineage; /* the CoV from the lineages (the interval's) */
  double dof;         /* its degrees of freedom (Satterthwaite over the runs) */
  double lo, hi;      /* 95 % interval p exp(s^2/2 -+ t_dof s), s^2 = ln(1 + cov_lineage^2);
                         not estimated: [0, bound_hi] */
  bool estimated;     /* p > 0: some state of the last level reached g <= 0. Else p is
                         not estimated (p = 0 is no estimate: the chains' last states
                         may be copies of one lineage, no rule of three holds over
                         them) and the run supports only the bound below */
  double bound;       /* not estimated: P(g <= bound_threshold), the product of the
                         levels' P_l before the last: p <= bound (NaN when estimated) */
  double bound_threshold; /* b of the last level the run went below (+inf: none) */
  double bound_cov, bound_dof; /* the bound's lineage CoV and degrees of freedom */
  double bound_lo, bound_hi;   /* its 95 % interval (as lo, hi); bound_hi bounds p */
  uint64_t model_runs;
  int runs;           /* independent runs averaged */
  int levels;         /* levels of all runs */
  bool reached;       /* every run reached g <= 0 */
  int end;            /* the last run's rc_subset_end */
  double p_run[RC_SUBSET_MAX_RUNS], cov_run[RC_SUBSET_MAX_RUNS], cov_max_run[RC_SUBSET_MAX_RUNS];
  double cov_lineage_run[RC_SUBSET_MAX_RUNS];
} rc_subset_result;

/* g of states x[k*d .. k*d + d) for k < n into g[k], and a code the estimator
 * carries along with the state into aux[k] (railcal: the outcome); id[k] is the
 * evaluation's unique id (the model's sample / noise stream); up to N states.
 * A NaN g (not simulated) never seeds a chain and is no failure */
typedef void (*rc_subset_g_fn)(void *user, const double *x, const uint64_t *id, uint64_t n,
                               double *g, int32_t *aux);

/* the estimator's state: the current level's states and every level so far */
typedef struct rc_subset {
  rc_subset_opts o;
  int run, level;      /* the level the arrays hold (level -1: none yet) */
  double *x;           /* N x d states of the level */
  double *g;           /* their g */
  int32_t *aux;        /* their code from the callback */
  uint64_t *id;        /* the evaluation each state came from */
  uint32_t *chain, *step; /* chain (level 0: the sample) and step in it */
  uint8_t *fresh;      /* 1: the state is this level's new model run */
  uint32_t *lineage;   /* the level-0 state (its k) each state descends from */
  double *lin_sum;     /* T_a of the current run, a < N (see the top) */
  int n_levels;
  rc_subset_level lv[RC_SUBSET_MAX_RUNS * RC_SUBSET_MAX_LEVELS];
  /* the next level while it grows, and the scratch of a chain step */
  double *xn, *gn;
  int32_t *auxn, *auxc;
  uint64_t *idn;
  uint32_t *chn, *stn, *linn;
  uint8_t *frn;
  double *xc, *gc;
  uint64_t *idc, *who, *seed_pos;
} rc_subset;

/* the defaults: N 1000, p0 0.1, proposal 1, max_levels 20, one run, seed 1 */
rc_subset_opts rc_subset_default_opts(void);

/* check the options; the message names the option */
rc_status rc_subset_check(const rc_subset_opts *o, rc_diag *diag);

/* a new estimator (NULL: out of memory); the options must pass rc_subset_check */
rc_subset *rc_subset_new(const rc_subset_opts *o);
void rc_subset_free(rc_subset *s);

/* the evaluation id of state k of level l of run r: unique per model run */
uint64_t rc_subset_eval_id(const rc_subset_opts *o, int run, int level, uint64_t k);

/* Phi(x) kept inside (0, 1), from the tail it is precise in: the quantile
 * argument of a state's component */
double rc_subset_u(double x);

/* compute the next level (level 0 of the next run after an ended one); false
 * when the estimate is complete (nothing done) */
bool rc_subset_step(rc_subset *s, rc_subset_g_fn g, void *user);

/* the estimate over the levels so far */
void rc_subset_estimate(const rc_subset *s, rc_subset_result *r);

/* resume: after the caller put levels lv[0 .. n) (every run, in order) into s->lv
 * and the last one's states into the arrays, set the position; before it, the
 * caller replays every level of the last run in order with its states' g and
 * lineage (the lineage sums of the run, bit for bit as computed) */
void rc_subset_replay_lineage(rc_subset *s, const rc_subset_level *L, const double *g,
                              const uint32_t *lineage);
void rc_subset_restore(rc_subset *s, int n_levels);

/* the whole estimate: steps until complete, after each level commit(user, s)
 * (false: stop, e.g. a write failed or a stop was asked); true when complete */
bool rc_subset_run(rc_subset *s, rc_subset_g_fn g, void *g_user,
                   bool (*commit)(void *user, const rc_subset *s), void *commit_user);

#endif

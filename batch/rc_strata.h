/* rc_strata.h - stratified Monte-Carlo on z (SPEC 8.2): the estimate of the
 * failure rate and of the block-out rate from K strata of equal probability,
 * and the Neyman allocation of a sweep's samples from a pilot.
 *
 * With w_k = 1/K and n_k simulated samples of which f_k fail in stratum k:
 *   p = sum w_k p_k,  p_k = f_k/n_k,
 *   Var = sum w_k^2 p~_k (1 - p~_k)/(n_k + c),  p~_k = (f_k + c/2)/(n_k + c),  c = z^2/K,
 * the plug-in variance with each stratum's share taken from Agresti-Coull counts
 * shared over the strata: z^2/2 events and z^2/2 non-events added in all, as
 * plain Agresti-Coull adds them to one sample (Agresti & Coull 1998), so a
 * stratum of 0 or all failures still adds its uncertainty (the plug-in
 * p_k (1 - p_k)/n_k would count it as known exactly) and few failures over many
 * strata do not add K times the pseudo-events. The 95 % interval is the Wilson
 * score interval of p with the effective sample size (Kish) n_eff = p (1 - p)/Var
 * (n Var_plain/Var when p is 0 or 1), z = 1.96: its lower end is above 0 whenever
 * a failure was seen (the normal p +- z sqrt(Var) of the 9th session reached 0
 * with 10 failures over 10 strata, review10 A10). Beside it the variance plain
 * Monte-Carlo would have with the same samples, of the same counts,
 * p~ (1 - p~)/(n + z^2) over all strata: the share of it the strata removed is
 * 1 - Var/Var_plain (negative when they added variance), and the plain Wilson
 * interval of those counts: the text says when the stratified interval is the
 * wider one. The coverage is checked on known stratified problems
 * (tests/batch/test_strata.c, docs/rare.md). It under-covers (84-91 % measured)
 * when a stratum drawn at under half its proportional share holds most of p
 * with a few events: such an estimate is flagged (rc_strata_rate.thin, a note
 * in the text, "trusted": false in JSON), not widened. */
#ifndef RC_STRATA_H
#define RC_STRATA_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "batch/rc_sampler.h"
#include "core/rc_enums.h"
#include "core/rc_status.h"

/* one stratified estimate of a rate */
typedef struct rc_strata_rate {
  double p;            /* sum w_k p_k */
  double var;          /* sum w_k^2 p~_k (1 - p~_k)/(n_k + z^2/K), shared Agresti-Coull */
  double lo, hi;       /* 95 % score interval: Wilson's of p with n_eff samples */
  double var_plain;    /* p~ (1 - p~)/(n + z^2) of all strata's k of n: plain
                          Monte-Carlo with the same samples and the same counts */
  double n_eff;        /* p (1 - p)/var (n var_plain/var at p = 0 or 1): the samples
                          plain Monte-Carlo would need for the same variance */
  double plain_lo, plain_hi; /* the plain Wilson interval of k of n (the summary's) */
  long k;              /* the events (failures or block-outs) over all strata */
  int thin;            /* a stratum of under half its proportional share of the
                          samples (n_k K < n/2) whose 1 .. RC_STRATA_FEW - 1 events
                          make more than half of p: the interval may under-cover
                          (docs/rare.md); -1 none */
  long thin_events, thin_n;  /* that stratum's events and samples */
} rc_strata_rate;

/* fewer events than this in a thin stratum make its interval untrustworthy */
#define RC_STRATA_FEW 10

typedef struct rc_strata_est {
  int K;                           /* strata */
  long n[RC_STRATA_MAX];           /* simulated samples per stratum */
  long fail[RC_STRATA_MAX];        /* failures (rc_outcome_is_failure) */
  long block[RC_STRATA_MAX];       /* block-outs */
  long total;                      /* simulated samples */
  bool complete;                   /* every stratum has a simulated sample (else NaN) */
  bool neyman;                     /* the allocation was not proportional (set by the
                                      caller: the plain rates are then biased) */
  rc_strata_rate failure, blockout;
  long outcome_count[RC_OUTCOME_COUNT_][RC_STRATA_MAX];  /* simulated samples per
                                                            outcome and stratum */
  rc_strata_rate outcome[RC_OUTCOME_COUNT_];  /* each outcome's stratified rate */
} rc_strata_est;

/* the estimate from the committed samples idx[0 .. n) with outcomes o[] of a
 * stratified plan p (the sample's stratum from its index) */
void rc_strata_estimate(const rc_sampler *p, const double *idx, const rc_outcome *o, size_t n,
                        rc_strata_est *e);

/* Neyman allocation of N samples to K strata from a pilot with n_pilot[k]
 * samples and f_pilot[k] failures in stratum k: 2 samples each, the rest in
 * proportion to sd_k = sqrt(q_k (1 - q_k)), q_k = (f_k + 1/2)/(n_k + 1) (so a
 * stratum without pilot failures keeps a share), by largest remainder (ties to
 * the lower stratum); RC_ERR_RANGE when N < 2K */
rc_status rc_strata_neyman(int K, const long *n_pilot, const long *f_pilot, uint64_t N,
                           uint64_t *n_k, rc_diag *diag);

/* the strata of a pilot's samples from their u of z in [0, 1) (the z
 * distribution's CDF at the stored z): stratum floor(u K); counts and failures
 * into n_pilot[K], f_pilot[K] (zeroed first) */
void rc_strata_pilot(int K, const double *u, const rc_outcome *o, size_t n, long *n_pilot,
                     long *f_pilot);

struct rc_store;

/* the estimate of a stratified sweep's committed samples (every row stored:
 * --keep all) */
rc_status rc_strata_from_store(struct rc_store *store, const rc_sampler *p, rc_strata_est *e,
                               rc_diag *diag);

/* the estimate of a finished stratified sweep of n samples (seed, dims sampled
 * inputs) from its stored study line, "K" or "K neyman n_1,...,n_K" (what
 * `railcal batch` writes after "strata: " in the params dump): what `railcal
 * merge` rebuilds the summary with. RC_ERR_VALUE when the line is malformed */
rc_status rc_strata_from_line(struct rc_store *store, const char *line, uint64_t seed, uint64_t n,
                              int dims, rc_strata_est *e, rc_diag *diag);

/* the stratified sampler of a stored study line (as rc_strata_from_line reads
 * it) into sp, and whether it is a Neyman allocation */
rc_status rc_strata_sampler_from_line(const char *line, uint64_t seed, uint64_t n, int dims,
                                      rc_sampler *sp, bool *neyman, rc_diag *diag);

/* the estimates as lines of the text summary, and as JSON members
 * ("stratified": {...}, with a trailing comma and space) */
void rc_strata_print(const rc_strata_est *e, FILE *out);
void rc_strata_json(const rc_strata_est *e, FILE *out);

#endif

/* rc_sobol_study.h - the Sobol indices of a saltelli sweep (SPEC 8.3), from its
 * results database: the estimator of batch/rc_sobol.h over the committed
 * samples, for the default metrics (RC_SOBOL_METRICS that the results X-list
 * RC_RESULT_METRICS holds, so a metric added there under one of these names
 * joins by itself) and the failure indicator (1 for a sample that did not
 * engage, rc_outcome_is_failure; 0 for a success; an INVALID sample is
 * undefined). Printed as a table sorted by ST_i, as JSON, and stored in the
 * sobol_indices table. The bootstrap key is the sweep's seed, so the indices
 * are a pure function of the study: the same for any thread count, shard split
 * and merge. */
#ifndef RC_SOBOL_STUDY_H
#define RC_SOBOL_STUDY_H

#include <stdio.h>

#include "batch/rc_sobol.h"
#include "params/rc_spread.h"
#include "results/rc_store.h"

/* the base rows of a design: A and B, rows [0, 2N) */
#define RC_SOBOL_BASE_BLOCKS 2
/* the smallest N of a design over Sobol points that the docs trust */
#define RC_SOBOL_MIN_N 256

/* the default metrics, by name ("failure" is the indicator) */
#define RC_SOBOL_METRICS {"t_engage", "E_f", "v_ring", "margin", "failure"}
#define RC_SOBOL_MAX_METRICS 8

typedef struct rc_sobol_study {
  bool saltelli;            /* the run is a saltelli sweep */
  bool complete;            /* every run of the design is committed (else no indices) */
  char why[256];            /* why there are no indices (saltelli && !complete) */
  const char *plan;         /* "saltelli" | "saltelli_mc" */
  uint64_t n;               /* row tuples N */
  int d;                    /* spread inputs */
  uint64_t runs, committed; /* N (d + 2), committed samples */
  rc_sobol_opts opts;       /* seed = the sweep's, resamples */
  const char *key[RC_SOBOL_MAX_INPUTS];   /* input keys */
  const char *dist[RC_SOBOL_MAX_INPUTS];  /* their spreads as written */
  int m;                    /* metrics */
  const char *metric[RC_SOBOL_MAX_METRICS];
  const char *unit[RC_SOBOL_MAX_METRICS]; /* SI ("-" for the indicator) */
  rc_sobol_result r[RC_SOBOL_MAX_METRICS];
  double seconds;           /* the estimate's wall time (reading the columns included) */
  /* the rates' basis: the committed rows of A and B (the rows of E_i repeat A's
   * coordinates but one, so they are no independent samples of the spread) */
  uint64_t base_rows;       /* committed rows of A and B */
  long base_count[RC_OUTCOME_COUNT_];  /* their outcomes */
  char rate_of[96];         /* "base samples (rows of A and B)" */
  char rate_note[256];      /* what the rows of E_i held */
  char warning[320];        /* the design's warning (rc_sobol_design_warning), "" none */
} rc_sobol_study;

/* the warning of a design whose N the docs advise against, into buf ("" for
 * none; true when there is one): over Sobol points (plan saltelli) N below
 * RC_SOBOL_MIN_N or not a power of two */
bool rc_sobol_design_warning(rc_plan plan, uint64_t n, char *buf, size_t size);

/* the outcomes of the base rows (idx < RC_SOBOL_BASE_BLOCKS n) among rows
 * [0, rows) of a design of n row tuples: count[] (zeroed first); their number */
uint64_t rc_sobol_base_counts(const rc_outcome *oc, const double *idx, size_t rows, uint64_t n,
                              long *count);

/* a saltelli sweep's rates into sum: failures, block-outs and each outcome with
 * their 95 % Wilson intervals of the base rows alone, sum->rate_of and
 * rate_note saying so (nothing for another plan) */
struct rc_summary;
void rc_sobol_study_rates(const rc_sobol_study *s, struct rc_summary *sum);

/* the plan and seed of a sweep's headline ("mc, seed 1"; "sobol, seed unused"
 * when nothing uses it: a Sobol sequence without sensor noise; "sobol, seed 1:
 * sensor noise only") into buf */
void rc_plan_seed_text(rc_plan plan, uint64_t seed, bool noise, char *buf, size_t size);

/* the indices of the sweep in store (spread: its inputs); out->saltelli false
 * for another plan (nothing else is filled in). threads: of the bootstrap */
rc_status rc_sobol_study_build(rc_store *store, const rc_spread_set *spread, int threads,
                               rc_sobol_study *out, rc_diag *diag);

/* a readable table per metric, sorted by ST_i (nothing for another plan) */
void rc_sobol_study_print(const rc_sobol_study *s, FILE *out);

/* one JSON object (inputs in spread order) */
void rc_sobol_study_json(const rc_sobol_study *s, FILE *out);

/* the sobol_indices table (nothing for another plan or an incomplete sweep) */
rc_status rc_sobol_study_store(rc_store *store, const rc_sobol_study *s, rc_diag *diag);

#endif

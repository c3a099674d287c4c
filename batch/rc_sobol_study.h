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
} rc_sobol_study;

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

/* rc_summary.h - the statistics of a sweep (SPEC 8), from its results database.
 *
 * First the failure rate (every simulated sample that did not engage, see
 * rc_outcome_is_failure) with its 95 % Wilson interval, broken down by outcome,
 * the block-out rate beside it; counts per outcome, mean / sd / p50 / p90 / p95 /
 * p99 / max of every metric (exact quantiles), the failure rate and the count of
 * every outcome by z-bin and by bins of each spread input, where each failure
 * class sits in each input (mean percentile and its z score: which spread
 * matters), the Spearman rank correlation of each input with t_engage, and the
 * worst samples (every failure class that occurs among them), each with the
 * `railcal sim` command line that reproduces it alone. Printed as a table, as JSON, and stored
 * in the database's summary table. Memory stays bounded by a few columns of the
 * sweep (8 bytes a sample each). A stratified sweep (every stratum sampled)
 * weights the input bins' rates, the failure positions and the metric
 * statistics by the strata (rc_summary.weighted; one more column, the weights,
 * and 8 bytes a sample per thread for the weighted statistics). */
#ifndef RC_SUMMARY_H
#define RC_SUMMARY_H

#include <stdio.h>

#include "batch/rc_stats.h"
#include "batch/rc_strata.h"
#include "core/rc_sim.h"
#include "params/rc_spread.h"
#include "results/rc_store.h"

#define RC_SUMMARY_BINS 10
#define RC_SUMMARY_WORST 10
/* Spearman correlations use the first this many samples (exact below it) */
#define RC_SPEARMAN_MAX 1000000

/* one bin of a failure breakdown */
typedef struct rc_bin {
  double lo, hi;        /* bin edges, input's documented unit */
  long n;               /* simulated samples in the bin */
  long failures, blockouts;
  long count[RC_OUTCOME_COUNT_];  /* per outcome */
  double rate, ci_lo, ci_hi;      /* failure rate and its 95 % Wilson interval */
  double blockout_rate;
} rc_bin;

/* where one failure class sits in one input (rc_class_percentile) */
typedef struct rc_class_pos {
  double pct;           /* mean percentile of the class's samples, 0..1 (1/2: anywhere) */
  double z;             /* its z score; |z| > 3: the input matters for this class */
} rc_class_pos;

/* the failure breakdown over one input */
typedef struct rc_input_bins {
  const char *key;      /* input key */
  const char *unit;     /* documented unit */
  rc_bin bin[RC_SUMMARY_BINS];
  double rho;           /* Spearman with t_engage over engaged samples */
  rc_class_pos pos[RC_OUTCOME_COUNT_];  /* per failure outcome that occurs */
} rc_input_bins;

typedef struct rc_worst {
  uint64_t index;
  rc_outcome outcome;
  double t_engage;
  double input[RC_SPREAD_MAX];
  char command[2048];   /* railcal sim ... that reproduces the sample */
} rc_worst;

#define RC_METRIC_COUNT_(name, unit, help) +1
enum { RC_METRIC_COUNT = 0 RC_RESULT_METRICS(RC_METRIC_COUNT_) };
#undef RC_METRIC_COUNT_

typedef struct rc_summary {
  long n;                                   /* samples */
  long count[RC_OUTCOME_COUNT_];            /* per outcome */
  long simulated, failures;                 /* rc_outcome_is_simulated / _is_failure */
  double failure_rate, failure_lo, failure_hi;  /* failures / simulated, 95 % Wilson */
  double rate[RC_OUTCOME_COUNT_], rate_lo[RC_OUTCOME_COUNT_], rate_hi[RC_OUTCOME_COUNT_];
  double blockout_rate, blockout_lo, blockout_hi;
  /* BLOCKOUT samples with no stalled step (t_stall 0): still indexing when t_max
   * struck (SPEC 6's second rule), not stalled on a chamfer */
  long blockouts_unstalled;
  rc_describe metric[RC_METRIC_COUNT];      /* in RC_RESULT_METRICS order */
  int n_inputs;
  rc_input_bins input[RC_SPREAD_MAX];       /* z (when sampled) first */
  int z_input;                              /* index of scenario.z in input[], or -1 */
  int n_worst;
  rc_worst worst[RC_SUMMARY_WORST];
  /* --keep failures: the figures come from the tally (results/rc_tally.h); the
   * quantiles are approximate (within quantile_rel_err of the magnitude of the
   * order statistics), the failure positions use each failure's point of the
   * plan as its percentile (approximate), Spearman is not available (NaN), the
   * worst samples are the stored failures only */
  rc_keep_mode keep;
  double quantile_rel_err;                  /* 0 when exact */
  /* a saltelli sweep's Sobol indices (batch/rc_sobol_study.h), set by the
   * caller after rc_summary_build: printed after the summary, "sobol" in JSON */
  const struct rc_sobol_study *sobol;
  /* the loaded parameters' warnings (params/rc_check.h rc_params_warnings), set
   * by the caller: in JSON's "warnings" after the blocking assumption's (NULL:
   * none) */
  const struct rc_param_warnings *param_warnings;
  /* a saltelli sweep (rc_sobol_study_rates): the rates above and simulated,
   * failures are of its independent base rows, rate_count[] their outcomes;
   * rate_of names them, rate_note what the other rows held (NULL: every
   * simulated sample) */
  const char *rate_of, *rate_note;
  long rate_count[RC_OUTCOME_COUNT_];
  /* plan stratified: the stratified estimates on z (set by rc_summary_build;
   * the callers set them again after it, from rc_strata_from_store) */
  bool stratified;
  rc_strata_est strata;
  /* a stratified sweep whose every stratum has samples (set by rc_summary_build
   * from the run's plan and stored strata line, which also fills stratified and
   * strata): the input bins' rates, the failure positions and the metric
   * statistics weight each sample by its stratum's probability over the
   * samples drawn in it (batch/rc_stats.h, docs/batch.md); the counts, the
   * Spearman correlations and the worst samples stay plain */
  bool weighted;
  /* the run it summarizes (set by the caller; run_status NULL: not a run's, no
   * "status" in JSON): "done" or "interrupted", and the samples it was to run
   * (its shard's), of which n are committed */
  const char *run_status;
  long run_planned;
  /* synchronizer.enforce_blocking of the study (set by the caller): the text
   * summary warns when blocking_safety < 1 says the ring could not block
   * (batch/rc_blocking.h) */
  bool enforce_blocking;
} rc_summary;

/* how to write the reproduction commands */
typedef struct rc_repro {
  const char *exe;            /* the program as the user invoked it ("railcal",
                                 "build/railcal") */
  const char *param_file;
  const char *const *sets;    /* the sweep's --set overrides */
  int n_sets;
  bool noise;                 /* sensor noise on: add --seed and --sample */
  uint64_t seed;
  const char *failures;       /* the study's --failures list, NULL: the default */
} rc_repro;

/* compute the summary of the committed samples of a store (from its tally with
 * --keep failures) */
rc_status rc_summary_build(rc_store *store, const rc_spread_set *spread, const rc_repro *repro,
                           rc_summary *out, rc_diag *diag);

/* rc_summary_build on `threads` OpenMP threads (0: OpenMP's default), from
 * the sweep's own columns of its rows when kept is not NULL (cfg->keep_columns,
 * batch/rc_sweep.h): the columns they hold are moved out (freed by the
 * summary) instead of read from the store, when they are all of the store's
 * rows; otherwise the columns are read as many a scan as 64 MB hold. Their
 * statistics are computed in parallel; the summary is the same, bit for bit,
 * whatever the thread count and wherever the columns came from */
struct rc_sweep_columns;
rc_status rc_summary_build_from(rc_store *store, struct rc_sweep_columns *kept,
                                const rc_spread_set *spread, const rc_repro *repro, int threads,
                                rc_summary *out, rc_diag *diag);

/* rc_summary_build_from reading the store */
static inline rc_status rc_summary_build_on(rc_store *store, const rc_spread_set *spread,
                                            const rc_repro *repro, int threads, rc_summary *out,
                                            rc_diag *diag) {
  return rc_summary_build_from(store, NULL, spread, repro, threads, out, diag);
}

/* a readable report on out */
void rc_summary_print(const rc_summary *s, FILE *out);

/* one JSON object on out */
void rc_summary_json(const rc_summary *s, FILE *out);

/* the summary as rows of the database's summary table */
rc_status rc_summary_store(rc_store *store, const rc_summary *s, rc_diag *diag);

/* metric names, units and descriptions, in RC_RESULT_METRICS order */
extern const char *const rc_metric_names[RC_METRIC_COUNT];
extern const char *const rc_metric_units[RC_METRIC_COUNT];

/* append w to buf (NUL-terminated, size bytes) as one POSIX shell word: as is
 * when made of safe characters only (letters, digits, ._-+=/:,), else in single
 * quotes with each ' written '\'' (truncated to fit, like snprintf) */
void rc_shell_word(char *buf, size_t size, const char *w);

#endif

/* rc_batch.h - the Monte-Carlo sweep engine (SPEC 8).
 *
 * Sample i of a sweep is a pure function of (parameters, spreads, plan, seed, N,
 * i): its point in the unit cube comes from the sampler, each spread input is the
 * inverse CDF of its distribution at that point, and the run uses the sensor
 * noise stream (seed, i). So the rows are bit-identical whatever the thread
 * count, shard or resume point.
 *
 * The engine runs the samples of its shard in batches: the OpenMP threads fill
 * one batch (dynamic schedule, one worker state per thread, nothing shared but
 * the read-only context) while a single writer thread commits the previous one
 * to the results database in one transaction. A stop request (Ctrl-C, SIGTERM)
 * lets the batch in flight finish, commits it and returns. */
#ifndef RC_BATCH_H
#define RC_BATCH_H

#include <signal.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "batch/rc_sampler.h"
#include "core/rc_lanes.h"
#include "core/rc_sim.h"
#include "params/rc_spread.h"
#include "results/rc_store.h"

struct rc_batch_config;

/* the read-only context every worker shares */
typedef struct rc_batch_ctx {
  const rc_param_set *nominal;  /* the validated parameter set */
  const rc_spread_set *spread;  /* the sampled inputs */
  rc_sampler sampler;           /* plan, seed, N, dims */
  rc_engine engine;             /* how rc_batch_map runs them (default lanes) */
  int lanes;                    /* lanes of the lane engine (default RC_LANES_W) */
  unsigned failure_set;         /* the study's failure outcomes for the margin
                                   (RC_OUTCOME_BIT; 0: every failure outcome) */
} rc_batch_ctx;

/* one worker's state (one per thread; heap: it holds models and run states),
 * a model, run state and row per lane; rc_batch_sample uses lane 0 */
typedef struct rc_worker {
  rc_param_set set;  /* nominal with this sample's inputs (origins: the nominal's files) */
  rc_model m[RC_LANES_MAX];
  rc_data d[RC_LANES_MAX];
  rc_sample_row row[RC_LANES_MAX];  /* the inputs of each lane's sample */
} rc_worker;

/* set up the context (sampler over the spread's dimensions) */
rc_status rc_batch_ctx_init(rc_batch_ctx *ctx, const rc_param_set *nominal,
                            const rc_spread_set *spread, rc_plan plan, uint64_t seed,
                            uint64_t n, rc_diag *diag);

/* what a sweep's config adds to its context: the failure set, the strata */
rc_status rc_batch_ctx_config(rc_batch_ctx *ctx, const struct rc_batch_config *cfg,
                              rc_diag *diag);

/* a worker ready for rc_batch_sample */
rc_worker *rc_worker_new(const rc_batch_ctx *ctx);
void rc_worker_free(rc_worker *w);

/* evaluate sample i into row: sampled inputs (documented units) and the run's
 * outcome and metrics. A sampled set that fails the parameter checks (two spread
 * keys crossing, say x_ring past x_ring_free) is not simulated: it is recorded
 * as NUMERIC, like a run whose state goes non-finite */
void rc_batch_sample(const rc_batch_ctx *ctx, rc_worker *w, uint64_t i, rc_sample_row *row);

/* called for sample first + j of rc_batch_map with its row, on the thread that
 * computed it (the row is that thread's scratch: copy what is kept) */
typedef void (*rc_batch_fn)(void *user, uint64_t j, const rc_sample_row *row);

/* samples [first, first + count) on one thread with the lane engine
 * (ctx->lanes lanes, refilled in index order): fn(user, i - base, row) for
 * each, in the order they end; every row equals rc_batch_sample's */
void rc_batch_range(const rc_batch_ctx *ctx, rc_worker *w, uint64_t first, uint64_t count,
                    uint64_t base, rc_batch_fn fn, void *user);

/* the one map over samples of the sweep and the tuning objective: samples
 * [first, first + count) on threads OpenMP threads (dynamic schedule), thread t
 * using workers[t], with ctx->engine; fn(user, j, row) for each. Whatever the thread count, each
 * sample's row is the same (it depends on its index only) */
void rc_batch_map(const rc_batch_ctx *ctx, rc_worker *const *workers, int threads,
                  uint64_t first, uint64_t count, rc_batch_fn fn, void *user);

/* job j of rc_batch_eval: put its parameters into p (the worker's copy of the
 * nominal: whatever an earlier job changed is still there, so a job sets every
 * key that any job changes), its sensor-noise stream index into *sample (preset
 * to j) and what the row should record into row->input; false when the job is
 * not to be simulated (recorded INVALID). Called on the worker's thread. */
typedef bool (*rc_batch_job_fn)(void *user, uint64_t j, rc_params *p, uint64_t *sample,
                                rc_sample_row *row);

/* evaluate a list of jobs [first, first + count), each a (sample id, model
 * overlay) given by job(), on threads OpenMP threads with ctx->engine (lanes or
 * scalar), thread t using workers[t]: job(job_user, ...) fills it, the job's set is validated and built
 * (INVALID when it fails), run with the noise stream (ctx->sampler.seed,
 * *sample) and z = its scenario.z, and fn(user, j - first, row) called with the
 * result. Each row depends only on its job, whatever the thread count. The
 * sweep-independent sibling of rc_batch_map (drive cycles use it). */
void rc_batch_eval(const rc_batch_ctx *ctx, rc_worker *const *workers, int threads,
                   uint64_t first, uint64_t count, rc_batch_job_fn job, void *job_user,
                   rc_batch_fn fn, void *user);

/* a sweep */
typedef struct rc_batch_config {
  const rc_param_set *set;      /* nominal parameters */
  const rc_spread_set *spread;
  rc_plan plan;
  uint64_t seed;
  uint64_t n;                   /* samples of the whole sweep */
  int shard_k, shard_n;         /* this process runs shard k of K (1-based) */
  int threads;                  /* OpenMP threads (>= 1) */
  rc_engine engine;             /* lanes (default, 0) or scalar */
  size_t batch_size;            /* samples per transaction */
  const char *out_path;         /* results database */
  bool resume;                  /* continue the database's run */
  rc_keep_mode keep;            /* every row (default) or the failures and the tally */
  unsigned failure_set;         /* --failures: the margin's failure outcomes (0: all);
                                   a line of the params dump (compared on resume) */
  int strata;                   /* plan stratified: strata (0: the sampler's default) */
  const uint64_t *strata_n;     /* their samples (NULL: proportional); with strata,
                                   a line of the params dump */
  rc_batch_job_fn job;          /* NULL: sample i of the sampler; else job i of rc_batch_eval
                                 * (a drive cycle's events: batch/rc_cycle_study.h), with
                                 * meta's inputs and keep mode as the caller set them */
  void *job_user;
  rc_run_meta meta;             /* provenance; plan/seed/n/shard/inputs are filled in */
  volatile sig_atomic_t *stop;  /* set asynchronously to stop after the batch in flight */
  uint64_t stop_after;          /* stop once this call computed this many (0: no limit; tests) */
  FILE *progress;               /* progress line (NULL: none) */
  const char *progress_what;    /* "events" (a drive cycle); NULL: "batch: ... samples" */
  bool progress_tty;            /* redraw one line (terminal) or a line every few seconds */
} rc_batch_config;

typedef struct rc_batch_report {
  uint64_t first, end;          /* this shard's samples [first, end) */
  uint64_t done_before;         /* committed before this call (resume) */
  uint64_t done;                /* committed after this call */
  uint64_t blockouts;           /* BLOCKOUT samples computed in this call */
  uint64_t failures;            /* samples that did not engage (rc_outcome_is_failure) */
  double wall;                  /* seconds spent in this call */
  bool interrupted;             /* stopped before the end */
} rc_batch_report;

/* a monotonic clock [s], for wall times and progress lines */
double rc_clock(void);

/* a duration [s] as a progress line shows it: "42s", "3m07s", "2h05m" ("?" when
 * negative or not finite) */
void rc_duration(double s, char *buf, size_t size);

/* a monotonic clock [s], for wall times and progress lines */
double rc_clock(void);

/* a duration [s] as a progress line shows it: "42s", "3m07s", "2h05m" ("?" when
 * negative or not finite) */
void rc_duration(double s, char *buf, size_t size);

/* the provenance strings a sweep's run row holds (owned, malloc'ed) */
typedef struct rc_batch_prov {
  char *param_text;   /* the parameter file's text */
  char *params_dump;  /* the effective parameters (`params dump`) */
  char *overrides;    /* the --set assignments, one per line */
} rc_batch_prov;

/* fill cfg->meta (from cfg->set and cfg->spread) with the provenance of a sweep
 * of param_file with the overrides sets[0 .. n_sets): the file's text, the
 * effective parameters, the overrides, the sampled inputs; the strings go into
 * prov (free with rc_batch_prov_free). RC_ERR_IO when the file cannot be read */
rc_status rc_batch_provenance(rc_batch_config *cfg, const char *version, const char *build_flags,
                              const char *param_file, const char *const *sets, int n_sets,
                              rc_batch_prov *prov, rc_diag *diag);
void rc_batch_prov_free(rc_batch_prov *prov);

/* the most samples a sweep can index: 2^62 (the Latin hypercube's Feistel
 * permutation runs over the smallest power of four >= N in 64 bits; the sample
 * index is an SQLite int64); sobol allows fewer (2^30) */
#define RC_BATCH_MAX_SAMPLES (UINT64_C(1) << 62)

/* samples per database transaction when --batch-size is not given */
#define RC_BATCH_SIZE_DEFAULT 2048

/* this shard's samples of a sweep of n: [floor((k-1) n / K), floor(k n / K)),
 * exact for any n */
void rc_shard_range(uint64_t n, int k, int K, uint64_t *first, uint64_t *end);

/* the keep mode of cfg into meta, with the tally's input bin edges: a uniform or
 * truncated normal input's bounds (the summary's bins), a normal or lognormal
 * input's quantiles at Phi(-4) and Phi(4) (0.003 % and 99.997 %) */
void rc_batch_keep_meta(const rc_batch_config *cfg, rc_run_meta *meta);

/* run (or resume) a sweep into cfg->out_path; the store is left open in *store
 * for the summary (close it with rc_store_close) */
rc_status rc_batch_run(const rc_batch_config *cfg, rc_store **store, rc_batch_report *rep,
                       rc_diag *diag);

#endif

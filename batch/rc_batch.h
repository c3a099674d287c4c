/* rc_batch.h - the Monte-Carlo sweep engine on one process (SPEC 8): the
 * per-sample function, the OpenMP map over samples, and the OpenMP feeder of the
 * sweep driver (batch/rc_sweep.h).
 *
 * Sample i of a sweep is a pure function of (parameters, spreads, plan, seed, N,
 * i): its point in the unit cube comes from the sampler, each spread input is the
 * inverse CDF of its distribution at that point, and the run uses the sensor
 * noise stream (seed, i). So the rows are bit-identical whatever the thread
 * count, shard or resume point.
 *
 * rc_batch_run computes the jobs of its shard in one OpenMP region: each thread
 * (one worker state, nothing shared but the read-only context) keeps its lanes
 * full with the next job of one counter and puts each row in its place in the
 * driver's ring of batches; the driver's writer thread commits each batch, once
 * complete, in index order, one transaction each. A stop request (Ctrl-C,
 * SIGTERM) starts no new batch: the batches begun finish, are committed, and it
 * returns.
 *
 * Lists of (sample id, model overlay) jobs: rc_batch_job_fn (the driver's
 * rc_sweep_job_fn) is one job; rc_batch_eval evaluates a range of them without a
 * database (drive cycles, subset-simulation levels), rc_batch_run with cfg->job
 * set commits them as a sweep. */
#ifndef RC_BATCH_H
#define RC_BATCH_H

#include <signal.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "batch/rc_sampler.h"
#include "batch/rc_sweep.h"
#include "core/rc_lanes.h"
#include "core/rc_sim.h"
#include "params/rc_compile.h"
#include "params/rc_spread.h"
#include "results/rc_store.h"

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
  /* each sample's model is rebuilt over its lane's last one from the compiled
   * nominal (params/rc_compile.h), not cleared and compiled afresh */
  rc_model_base base;             /* the nominal at rc_worker_new and its model */
  bool base_ok;                   /* the base built (else every build is a full one) */
  bool nominal_ok;                /* the nominal passed rc_params_validate (then a sample
                                   * checks its spread keys' ranges and the cross checks) */
  bool built[RC_LANES_MAX];       /* m[lane] holds a model written by a build */
} rc_worker;

/* set up the context (sampler over the spread's dimensions) */
rc_status rc_batch_ctx_init(rc_batch_ctx *ctx, const rc_param_set *nominal,
                            const rc_spread_set *spread, rc_plan plan, uint64_t seed,
                            uint64_t n, rc_diag *diag);

/* a worker ready for rc_batch_sample */
rc_worker *rc_worker_new(const rc_batch_ctx *ctx);
void rc_worker_free(rc_worker *w);

/* test seam: with on, every model a worker builds for a sample is compared
 * byte for byte with rc_model_build of the same set (counted in *compared, the
 * differing ones in *differ: both since the last call with on) */
void rc_batch_check_models(bool on);
void rc_batch_model_counts(uint64_t *compared, uint64_t *differ);

/* evaluate sample i into row: sampled inputs (documented units) and the run's
 * outcome and metrics. A sampled set that fails the parameter checks (two spread
 * keys crossing, say x_ring past x_ring_free) is not simulated: it is recorded
 * as NUMERIC, like a run whose state goes non-finite */
void rc_batch_sample(const rc_batch_ctx *ctx, rc_worker *w, uint64_t i, rc_sample_row *row);

/* called for sample first + j of rc_batch_map with its row, on the thread that
 * computed it (the row is that thread's scratch: copy what is kept) */
typedef void (*rc_batch_fn)(void *user, uint64_t j, const rc_sample_row *row);

/* the one map over samples of the sweep and the tuning objective: samples
 * [first, first + count) on threads OpenMP threads (dynamic schedule), thread t
 * using workers[t], with ctx->engine; fn(user, j, row) for each. Whatever the thread count, each
 * sample's row is the same (it depends on its index only) */
void rc_batch_map(const rc_batch_ctx *ctx, rc_worker *const *workers, int threads,
                  uint64_t first, uint64_t count, rc_batch_fn fn, void *user);

/* job j of rc_batch_eval: the driver's list entry (batch/rc_sweep.h), by the
 * name its first callers know */
typedef rc_sweep_job_fn rc_batch_job_fn;

/* evaluate a list of jobs [first, first + count), each a (sample id, model
 * overlay) given by job(), on threads OpenMP threads with ctx->engine (lanes or
 * scalar), thread t using workers[t]: job(job_user, ...) fills it, the job's set
 * is validated and built (INVALID when it fails), run with the noise stream
 * (ctx->sampler.seed, *sample) and z = its scenario.z, and fn(user, j - first,
 * row) called with the result. Each row depends only on its job, whatever the
 * thread count. The database-free sibling of rc_batch_map: the entry point of
 * estimators that build their own lists (drive-cycle events, the levels of a
 * subset simulation); the same job function in cfg->job makes it a sweep. */
void rc_batch_eval(const rc_batch_ctx *ctx, rc_worker *const *workers, int threads,
                   uint64_t first, uint64_t count, rc_batch_job_fn job, void *job_user,
                   rc_batch_fn fn, void *user);

/* the compute side of a sweep on one process: its context and a worker per
 * thread, and the list it runs (cfg->job, or the plan's samples) */
typedef struct rc_batch_pool {
  rc_batch_ctx ctx;
  rc_worker **workers;      /* threads of them */
  int threads;
  rc_batch_job_fn job;      /* NULL: the plan's samples */
  void *job_user;
} rc_batch_pool;

/* the pool of cfg (its threads, engine, failure set, strata); RC_ERR_NOMEM, or the
 * sampler's error */
rc_status rc_batch_pool_init(rc_batch_pool *pool, const rc_batch_config *cfg, rc_diag *diag);
void rc_batch_pool_free(rc_batch_pool *pool);

/* jobs [first, first + count) of the pool's list into rows[0 .. count) on its
 * threads (rc_batch_map, or rc_batch_eval for a job list) */
void rc_batch_pool_rows(const rc_batch_pool *pool, uint64_t first, uint64_t count,
                        rc_sample_row *rows);

/* run (or resume) a sweep into cfg->out_path on this process's threads; the
 * store is left open in *store for the summary (close it with rc_store_close) */
rc_status rc_batch_run(const rc_batch_config *cfg, rc_store **store, rc_batch_report *rep,
                       rc_diag *diag);

/* test seam: rc_batch_run that stops (as if asked to) once this call computed
 * stop_after jobs (0: no limit), for the resume tests */
rc_status rc_batch_run_part(const rc_batch_config *cfg, uint64_t stop_after, rc_store **store,
                            rc_batch_report *rep, rc_diag *diag);

#endif

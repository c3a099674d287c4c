/* rc_batch.c - the sweep engine on one process: the per-sample function, the
 * OpenMP map over samples and job lists, and the OpenMP feeder of rc_sweep. */
#include "batch/rc_batch.h"

#include "batch/rc_pages.h"
#include "batch/rc_stats.h"

#include <math.h>
#include <omp.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "params/rc_compile.h"

rc_status rc_batch_ctx_init(rc_batch_ctx *ctx, const rc_param_set *nominal,
                            const rc_spread_set *spread, rc_plan plan, uint64_t seed,
                            uint64_t n, rc_diag *diag) {
  ctx->nominal = nominal;
  ctx->spread = spread;
  ctx->engine = RC_ENGINE_LANES;
  ctx->lanes = RC_LANES_W;
  int dims = spread->n > 0 ? spread->n : 1;
  return rc_sampler_init(&ctx->sampler, plan, seed, n, dims, diag);
}

rc_worker *rc_worker_new(const rc_batch_ctx *ctx) {
  rc_worker *w = malloc(sizeof *w);
  if (!w) return NULL;
  w->set = *ctx->nominal;
  rc_diag diag;
  w->nominal_ok = rc_params_validate(ctx->nominal, &diag) == RC_OK;
  w->base_ok = rc_model_base_init(&w->base, &ctx->nominal->p, &diag) == RC_OK;
  memset(w->built, 0, sizeof w->built);
  return w;
}

/* the test seam's switch and counts */
static atomic_bool rc_check_on;
static _Atomic uint64_t rc_check_compared, rc_check_differ;

void rc_batch_check_models(bool on) {
  atomic_store(&rc_check_compared, 0);
  atomic_store(&rc_check_differ, 0);
  atomic_store(&rc_check_on, on);
}

void rc_batch_model_counts(uint64_t *compared, uint64_t *differ) {
  *compared = atomic_load(&rc_check_compared);
  *differ = atomic_load(&rc_check_differ);
}

/* the model of the worker's set into lane's model: rebuilt over the lane's last
 * one (a full build the first time); with the seam on, checked against a full
 * build */
static rc_status rc_worker_build(rc_worker *w, int lane, rc_diag *diag) {
  rc_model *m = &w->m[lane];
  rc_status st = w->built[lane] && w->base_ok ? rc_model_rebuild(&w->base, &w->set.p, m, diag)
                                              : rc_model_build(&w->set.p, m, diag);
  w->built[lane] = true;
  if (atomic_load_explicit(&rc_check_on, memory_order_relaxed)) {
    rc_model *full = malloc(sizeof *full);
    rc_diag d2;
    if (full && rc_model_build(&w->set.p, full, &d2) == st) {
      atomic_fetch_add(&rc_check_compared, 1);
      if (st == RC_OK && memcmp(full, m, sizeof *m) != 0) atomic_fetch_add(&rc_check_differ, 1);
    } else {
      atomic_fetch_add(&rc_check_differ, 1);
    }
    free(full);
  }
  return st;
}

void rc_worker_free(rc_worker *w) { free(w); }

/* what a sweep's config adds to its context: the failure set, the strata */
static rc_status rc_batch_ctx_config(rc_batch_ctx *ctx, const rc_batch_config *cfg,
                                     rc_diag *diag) {
  ctx->failure_set = cfg->failure_set;
  if (cfg->plan == RC_PLAN_STRATIFIED && cfg->strata > 0)
    return rc_sampler_stratify(&ctx->sampler, cfg->strata, cfg->strata_n, diag);
  return RC_OK;
}

/* a sampled set that was not simulated: INVALID, and no metric (every one
 * NaN, NULL in the store: a 0 would count in the statistics as a measured
 * value, an F_peak of 0 N) */
static void rc_row_invalid(rc_sample_row *row) {
  memset(&row->res, 0, sizeof row->res);
  row->res.outcome = RC_OUTCOME_INVALID;
#define RC_BATCH_NAN_(field, unit, text) row->res.field = NAN;
  RC_RESULT_METRICS(RC_BATCH_NAN_)
#undef RC_BATCH_NAN_
}

/* draw sample i's inputs into row and build its model into *m; false when the
 * sampled set is invalid (row->res is then the NUMERIC record) */
static bool rc_batch_prepare(const rc_batch_ctx *ctx, rc_worker *w, uint64_t i, int lane,
                             rc_sample_row *row) {
  const rc_spread_set *sp = ctx->spread;
  double u[RC_PLAN_MAX_DIMS];
  rc_param_id changed[RC_SPREAD_MAX];
  rc_sampler_point(&ctx->sampler, i, u);
  /* every spread key is overwritten each sample: the rest stays nominal */
  for (int j = 0; j < sp->n; j++) {
    double value = rc_spread_quantile(&sp->s[j], u[j]);
    rc_spread_apply(&sp->s[j], &w->set.p, value);
    row->input[j] = value;
    changed[j] = sp->s[j].id;
  }
  row->index = i;
  /* spreads are checked one key at a time at load; two of them together may still
   * cross a consistency check: such a sample is kept as INVALID, not simulated.
   * Only the spread keys differ from the nominal: with a valid nominal their
   * range checks and the cross-field checks decide as the full check would */
  rc_diag diag;
  if ((sp->n > 1 && (w->nominal_ok ? rc_params_validate_changed(&w->set, changed, sp->n, &diag)
                                   : rc_params_validate(&w->set, &diag)) != RC_OK) ||
      rc_worker_build(w, lane, &diag) != RC_OK) {
    rc_row_invalid(row);
    return false;
  }
  w->m[lane].failure_set = ctx->failure_set;
  return true;
}

void rc_batch_sample(const rc_batch_ctx *ctx, rc_worker *w, uint64_t i, rc_sample_row *row) {
  if (!rc_batch_prepare(ctx, w, i, 0, row)) return;
  rc_inputs in = {.z = w->m[0].z, .seed = ctx->sampler.seed, .sample = i};
  rc_run(&w->m[0], &in, &w->d[0], NULL);
  row->res = w->d[0].res;
}

/* the lane engine's view of a range: samples handed out in index order */
typedef struct rc_range {
  const rc_batch_ctx *ctx;
  rc_worker *w;
  uint64_t next, end, base;
  rc_batch_fn fn;
  void *user;
  _Atomic uint64_t *shared; /* the next index of all threads (NULL: next) */
  rc_batch_job_fn job;      /* rc_batch_eval: the job's parameters (NULL: the sampler) */
  void *job_user;
  rc_sweep *sw;             /* a sweep's rows: each job claimed first (NULL: none) */
  bool held;                /* job `pending` was taken but must wait for its place */
  uint64_t pending;
} rc_range;

/* job j of rc_batch_eval into the worker's set and *m; false when its set is
 * invalid (row->res is then the INVALID record) */
static bool rc_batch_prepare_job(const rc_range *r, uint64_t j, int lane, rc_sample_row *row,
                                 uint64_t *sample) {
  row->index = j;
  *sample = j;
  rc_diag diag;
  if (!r->job(r->job_user, j, &r->w->set.p, sample, row) ||
      rc_params_validate(&r->w->set, &diag) != RC_OK ||
      rc_worker_build(r->w, lane, &diag) != RC_OK) {
    rc_row_invalid(row);
    return false;
  }
  return true;
}

static bool rc_range_next(void *user, int lane, const rc_model **m, rc_inputs *in,
                          uint64_t *tag) {
  rc_range *r = user;
  rc_sample_row *row = &r->w->row[lane];
  for (;;) {
    uint64_t i = r->held ? r->pending : r->shared ? atomic_fetch_add(r->shared, 1) : r->next++;
    uint64_t sample = i;
    r->held = false;
    if (i >= r->end) break;
    if (r->sw) {
      /* a sweep's job: stop, or wait (with the lanes drained) for its place */
      rc_sweep_claim_result c = rc_sweep_claim(r->sw, i);
      if (c == RC_SWEEP_STOP) break;
      if (c == RC_SWEEP_WAIT) {
        r->held = true, r->pending = i;
        break;
      }
    }
    bool ok = r->job ? rc_batch_prepare_job(r, i, lane, row, &sample)
                     : rc_batch_prepare(r->ctx, r->w, i, lane, row);
    if (!ok) {
      r->fn(r->user, i - r->base, row); /* not simulated */
      continue;
    }
    *m = &r->w->m[lane];
    *in = (rc_inputs){.z = r->w->m[lane].z, .seed = r->ctx->sampler.seed, .sample = sample};
    *tag = i;
    return true;
  }
  return false;
}

static void rc_range_done(void *user, int lane, uint64_t tag, const rc_data *d) {
  rc_range *r = user;
  rc_sample_row *row = &r->w->row[lane];
  row->res = d->res;
  r->fn(r->user, tag - r->base, row);
}

/* the samples of r on the lanes of its worker */
static void rc_range_run(rc_range *r) {
  rc_data *d[RC_LANES_MAX];
  for (int l = 0; l < RC_LANES_MAX; l++) d[l] = &r->w->d[l];
  const int n = r->ctx->lanes;
  rc_lanes_run(n < 1 ? 1 : (n > RC_LANES_MAX ? RC_LANES_MAX : n), d, rc_range_next,
               rc_range_done, r);
}

void rc_batch_map(const rc_batch_ctx *ctx, rc_worker *const *workers, int threads,
                  uint64_t first, uint64_t count, rc_batch_fn fn, void *user) {
  const int64_t n = (int64_t)count;
  if (ctx->engine == RC_ENGINE_LANES) {
    /* each thread keeps its lanes in flight over the whole range and takes the
     * next sample from one shared counter: the lanes of a thread run with
     * fewer samples than lanes only at the end of the range */
    _Atomic uint64_t next = first;
#pragma omp parallel num_threads(threads)
    {
      rc_range r = {.ctx = ctx, .w = workers[omp_get_thread_num()], .end = first + count,
                    .base = first, .fn = fn, .user = user, .shared = &next};
      rc_range_run(&r);
    }
    return;
  }
#pragma omp parallel num_threads(threads)
  {
    rc_worker *w = workers[omp_get_thread_num()];
    rc_sample_row row;
#pragma omp for schedule(dynamic, 4)
    for (int64_t j = 0; j < n; j++) {
      rc_batch_sample(ctx, w, first + (uint64_t)j, &row);
      fn(user, (uint64_t)j, &row);
    }
  }
}

/* job i of r on the scalar reference engine into row */
static void rc_range_scalar(rc_range *r, uint64_t i, rc_sample_row *row) {
  if (!r->job) {
    rc_batch_sample(r->ctx, r->w, i, row);
    return;
  }
  uint64_t sample = i;
  if (rc_batch_prepare_job(r, i, 0, row, &sample)) {
    rc_inputs in = {.z = r->w->m[0].z, .seed = r->ctx->sampler.seed, .sample = sample};
    rc_run(&r->w->m[0], &in, &r->w->d[0], NULL);
    row->res = r->w->d[0].res;
  }
}

void rc_batch_eval(const rc_batch_ctx *ctx, rc_worker *const *workers, int threads,
                   uint64_t first, uint64_t count, rc_batch_job_fn job, void *job_user,
                   rc_batch_fn fn, void *user) {
  _Atomic uint64_t next = first;
#pragma omp parallel num_threads(threads)
  {
    rc_range r = {.ctx = ctx, .w = workers[omp_get_thread_num()], .end = first + count,
                  .base = first, .fn = fn, .user = user, .shared = &next, .job = job,
                  .job_user = job_user};
    if (ctx->engine == RC_ENGINE_LANES) {
      rc_range_run(&r);
    } else {
      /* the scalar reference: one job at a time, in the same hand-out order */
      for (;;) {
        uint64_t i = atomic_fetch_add(&next, 1);
        if (i >= r.end) break;
        rc_range_scalar(&r, i, &r.w->row[0]);
        fn(user, i - first, &r.w->row[0]);
      }
    }
  }
}

/* ---- the sweep on this process's threads ---- */

rc_status rc_batch_pool_init(rc_batch_pool *pool, const rc_batch_config *cfg, rc_diag *diag) {
  memset(pool, 0, sizeof *pool);
  pool->threads = cfg->threads > 0 ? cfg->threads : 1;
  pool->job = cfg->job;
  pool->job_user = cfg->job_user;
  rc_status st = rc_batch_ctx_init(&pool->ctx, cfg->set, cfg->spread, cfg->plan, cfg->seed,
                                   cfg->n, diag);
  if (st != RC_OK) return st;
  pool->ctx.engine = cfg->engine;
  st = rc_batch_ctx_config(&pool->ctx, cfg, diag);
  if (st != RC_OK) return st;
  /* one worker state per thread, before any parallel region */
  pool->workers = calloc((size_t)pool->threads, sizeof *pool->workers);
  bool ok = pool->workers != NULL;
  for (int t = 0; ok && t < pool->threads; t++)
    ok = (pool->workers[t] = rc_worker_new(&pool->ctx)) != NULL;
  if (ok) return RC_OK;
  rc_batch_pool_free(pool);
  return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory for %d threads", cfg->threads);
}

void rc_batch_pool_free(rc_batch_pool *pool) {
  if (pool->workers)
    for (int t = 0; t < pool->threads; t++) rc_worker_free(pool->workers[t]);
  free(pool->workers);
  pool->workers = NULL;
}

/* a sample's row into the rows of its range */
static void rc_keep_row(void *user, uint64_t j, const rc_sample_row *row) {
  rc_sample_row *rows = user;
  rows[j] = *row;
}

void rc_batch_pool_rows(const rc_batch_pool *pool, uint64_t first, uint64_t count,
                        rc_sample_row *rows) {
  if (pool->job)
    rc_batch_eval(&pool->ctx, pool->workers, pool->threads, first, count, pool->job,
                  pool->job_user, rc_keep_row, rows);
  else
    rc_batch_map(&pool->ctx, pool->workers, pool->threads, first, count, rc_keep_row, rows);
}

/* a sweep's row into its place (the range's base is 0: j is the job) */
static void rc_sweep_row(void *user, uint64_t j, const rc_sample_row *row) {
  rc_sweep *sw = user;
  *rc_sweep_slot(sw, j) = *row;
  rc_sweep_put(sw, j);
}

/* one thread's share of a sweep: jobs from the shared counter until the end or
 * a stop, its lanes kept full across the batches (they drain only when a job
 * must wait for its place in the ring, or at the end) */
static void rc_sweep_thread(const rc_batch_pool *pool, rc_sweep *sw, _Atomic uint64_t *next,
                            uint64_t end) {
  rc_range r = {.ctx = &pool->ctx, .w = pool->workers[omp_get_thread_num()], .end = end,
                .fn = rc_sweep_row, .user = sw, .shared = next, .job = pool->job,
                .job_user = pool->job_user, .sw = sw};
  if (pool->ctx.engine == RC_ENGINE_LANES) {
    for (;;) {
      rc_range_run(&r);
      if (!r.held || !rc_sweep_wait(sw, r.pending)) return;
    }
  }
  /* the scalar reference: one job at a time */
  for (;;) {
    uint64_t i = r.held ? r.pending : atomic_fetch_add(next, 1);
    r.held = false;
    if (i >= end) return;
    rc_sweep_claim_result c = rc_sweep_claim(sw, i);
    if (c == RC_SWEEP_STOP) return;
    if (c == RC_SWEEP_WAIT) {
      if (!rc_sweep_wait(sw, i)) return;
      r.held = true, r.pending = i;
      continue;
    }
    rc_range_scalar(&r, i, &r.w->row[0]);
    rc_sweep_row(sw, i, &r.w->row[0]);
  }
}

rc_status rc_batch_run_part(const rc_batch_config *cfg, uint64_t stop_after, rc_store **store,
                            rc_batch_report *rep, rc_diag *diag) {
  rc_batch_pool pool;
  rc_sweep *sw = NULL;
  *store = NULL;
  memset(rep, 0, sizeof *rep);
  rc_status st = rc_batch_pool_init(&pool, cfg, diag);
  if (st == RC_OK) st = rc_sweep_open(cfg, 1, &sw, rep, diag);
  if (st != RC_OK) {
    rc_batch_pool_free(&pool);
    return st;
  }
  /* every thread takes the next job from one counter over the whole range; the
   * writer commits each batch once its rows are all in */
  const uint64_t first = rc_sweep_next(sw);
  if (stop_after) rc_sweep_limit(sw, first + stop_after);
  _Atomic uint64_t next = first;
  rc_pages_heap_huge(); /* the workers' lane states, past the ring and columns */
#pragma omp parallel num_threads(pool.threads)
  rc_sweep_thread(&pool, sw, &next, rep->end);
  rc_batch_pool_free(&pool);
  return rc_sweep_close(sw, st, 0.0, store, diag);
}

rc_status rc_batch_run(const rc_batch_config *cfg, rc_store **store, rc_batch_report *rep,
                       rc_diag *diag) {
  return rc_batch_run_part(cfg, 0, store, rep, diag);
}

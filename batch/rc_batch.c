/* rc_batch.c - sweep engine: OpenMP workers, one writer thread, progress. */
#include "batch/rc_batch.h"

#include "batch/rc_stats.h"

#include <math.h>
#include <omp.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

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
  if (w) w->set = *ctx->nominal;
  return w;
}

void rc_worker_free(rc_worker *w) { free(w); }

rc_status rc_batch_ctx_config(rc_batch_ctx *ctx, const rc_batch_config *cfg, rc_diag *diag) {
  ctx->failure_set = cfg->failure_set;
  if (cfg->plan == RC_PLAN_STRATIFIED && cfg->strata > 0)
    return rc_sampler_stratify(&ctx->sampler, cfg->strata, cfg->strata_n, diag);
  return RC_OK;
}

/* draw sample i's inputs into row and build its model into *m; false when the
 * sampled set is invalid (row->res is then the NUMERIC record) */
static bool rc_batch_prepare(const rc_batch_ctx *ctx, rc_worker *w, uint64_t i, rc_model *m,
                             rc_sample_row *row) {
  const rc_spread_set *sp = ctx->spread;
  double u[RC_PLAN_MAX_DIMS];
  rc_sampler_point(&ctx->sampler, i, u);
  /* every spread key is overwritten each sample: the rest stays nominal */
  for (int j = 0; j < sp->n; j++) {
    double value = rc_spread_quantile(&sp->s[j], u[j]);
    rc_spread_apply(&sp->s[j], &w->set.p, value);
    row->input[j] = value;
  }
  row->index = i;
  /* spreads are checked one key at a time at load; two of them together may still
   * cross a consistency check: such a sample is kept as INVALID, not simulated */
  rc_diag diag;
  if ((sp->n > 1 && rc_params_validate(&w->set, &diag) != RC_OK) ||
      rc_model_build(&w->set.p, m, &diag) != RC_OK) {
    memset(&row->res, 0, sizeof row->res);
    row->res.outcome = RC_OUTCOME_INVALID;
    row->res.t_engage = NAN;
    row->res.margin = NAN; /* not simulated: no margin */
    return false;
  }
  m->failure_set = ctx->failure_set;
  return true;
}

void rc_batch_sample(const rc_batch_ctx *ctx, rc_worker *w, uint64_t i, rc_sample_row *row) {
  if (!rc_batch_prepare(ctx, w, i, &w->m[0], row)) return;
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
} rc_range;

/* job j of rc_batch_eval into the worker's set and *m; false when its set is
 * invalid (row->res is then the INVALID record) */
static bool rc_batch_prepare_job(const rc_range *r, uint64_t j, rc_model *m, rc_sample_row *row,
                                 uint64_t *sample) {
  row->index = j;
  *sample = j;
  rc_diag diag;
  if (!r->job(r->job_user, j, &r->w->set.p, sample, row) ||
      rc_params_validate(&r->w->set, &diag) != RC_OK ||
      rc_model_build(&r->w->set.p, m, &diag) != RC_OK) {
    memset(&row->res, 0, sizeof row->res);
    row->res.outcome = RC_OUTCOME_INVALID;
    row->res.t_engage = NAN;
    return false;
  }
  return true;
}

static bool rc_range_next(void *user, int lane, const rc_model **m, rc_inputs *in,
                          uint64_t *tag) {
  rc_range *r = user;
  rc_sample_row *row = &r->w->row[lane];
  for (;;) {
    uint64_t i = r->shared ? atomic_fetch_add(r->shared, 1) : r->next++, sample = i;
    if (i >= r->end) break;
    bool ok = r->job ? rc_batch_prepare_job(r, i, &r->w->m[lane], row, &sample)
                     : rc_batch_prepare(r->ctx, r->w, i, &r->w->m[lane], row);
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

void rc_batch_range(const rc_batch_ctx *ctx, rc_worker *w, uint64_t first, uint64_t count,
                    uint64_t base, rc_batch_fn fn, void *user) {
  rc_range r = {ctx, w, first, first + count, base, fn, user, NULL, NULL, NULL};
  rc_range_run(&r);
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
      rc_range r = {ctx,  workers[omp_get_thread_num()], 0, first + count, first, fn, user, &next,
                    NULL, NULL};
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

void rc_batch_eval(const rc_batch_ctx *ctx, rc_worker *const *workers, int threads,
                   uint64_t first, uint64_t count, rc_batch_job_fn job, void *job_user,
                   rc_batch_fn fn, void *user) {
  _Atomic uint64_t next = first;
#pragma omp parallel num_threads(threads)
  {
    rc_range r = {ctx, workers[omp_get_thread_num()], 0, first + count, first, fn, user, &next,
                  job, job_user};
    if (ctx->engine == RC_ENGINE_LANES) {
      rc_range_run(&r);
    } else {
      /* the scalar reference: one job at a time, in the same hand-out order */
      rc_data *d = &r.w->d[0];
      for (;;) {
        uint64_t i = atomic_fetch_add(&next, 1), sample = i;
        if (i >= r.end) break;
        rc_sample_row *row = &r.w->row[0];
        if (rc_batch_prepare_job(&r, i, &r.w->m[0], row, &sample)) {
          rc_inputs in = {.z = r.w->m[0].z, .seed = ctx->sampler.seed, .sample = sample};
          rc_run(&r.w->m[0], &in, d, NULL);
          row->res = d->res;
        }
        fn(user, i - first, row);
      }
    }
  }
}

void rc_shard_range(uint64_t n, int k, int K, uint64_t *first, uint64_t *end) {
  /* floor(k n / K) without overflow for any n: n = q K + r, so k n / K =
   * k q + floor(k r / K), and k r < K^2 < 2^62 */
  uint64_t q = n / (uint64_t)K, r = n % (uint64_t)K;
  *first = (uint64_t)(k - 1) * q + (uint64_t)(k - 1) * r / (uint64_t)K;
  *end = (uint64_t)k * q + (uint64_t)k * r / (uint64_t)K;
}

/* ---- provenance ---- */

/* the whole text of a file (malloc'ed), or NULL */
static char *rc_read_text(const char *path) {
  FILE *f = fopen(path, "rb");
  if (!f) return NULL;
  char *buf = NULL;
  size_t len = 0, cap = 0;
  for (;;) {
    if (len + 4096 + 1 > cap) {
      cap = (cap + 4096) * 2;
      char *nb = realloc(buf, cap);
      if (!nb) {
        free(buf);
        fclose(f);
        return NULL;
      }
      buf = nb;
    }
    size_t got = fread(buf + len, 1, 4096, f);
    len += got;
    if (got < 4096) break;
  }
  fclose(f);
  buf[len] = '\0';
  return buf;
}

rc_status rc_batch_provenance(rc_batch_config *cfg, const char *version, const char *build_flags,
                              const char *param_file, const char *const *sets, int n_sets,
                              rc_batch_prov *prov, rc_diag *diag) {
  memset(prov, 0, sizeof *prov);
  prov->param_text = rc_read_text(param_file);
  if (!prov->param_text) {
    snprintf(diag->msg, sizeof diag->msg, "cannot read '%s' for the run's provenance",
             param_file);
    return RC_ERR_IO;
  }
  size_t dump_len = 0;
  FILE *ds = open_memstream(&prov->params_dump, &dump_len);
  if (!ds) goto nomem;
  rc_params_dump(&cfg->set->p, ds);
  if (cfg->failure_set) {
    /* a study of a failure subset: its margins differ, so does its study */
    char list[256];
    rc_failure_set_format(cfg->failure_set, list, sizeof list);
    fprintf(ds, "failures: %s\n", list);
  }
  if (cfg->plan == RC_PLAN_STRATIFIED && cfg->strata > 0) {
    /* the strata and their allocation define the samples */
    fprintf(ds, "strata: %d", cfg->strata);
    for (int k = 0; cfg->strata_n && k < cfg->strata; k++)
      fprintf(ds, "%s%llu", k ? "," : " neyman ", (unsigned long long)cfg->strata_n[k]);
    fputc('\n', ds);
  }
  fclose(ds);
  size_t olen = 1;
  for (int i = 0; i < n_sets; i++) olen += strlen(sets[i]) + 1;
  prov->overrides = calloc(olen, 1);
  if (!prov->overrides) goto nomem;
  for (int i = 0; i < n_sets; i++) {
    strcat(prov->overrides, sets[i]);
    strcat(prov->overrides, "\n");
  }
  const rc_spread_set *spread = cfg->spread;
  cfg->meta = (rc_run_meta){
      .version = version,
      .build_flags = build_flags,
      .param_file = param_file,
      .param_text = prov->param_text,
      .params_dump = prov->params_dump,
      .overrides = prov->overrides,
      .n_inputs = spread->n,
      .sigma_x = cfg->set->p.sigma_x,
  };
  for (int j = 0; j < spread->n; j++) {
    cfg->meta.input_key[j] = spread->s[j].path;
    cfg->meta.input_dist[j] = spread->s[j].text;
    cfg->meta.input_unit[j] = rc_param_infos[spread->s[j].id].unit;
  }
  return RC_OK;
nomem:
  rc_batch_prov_free(prov);
  snprintf(diag->msg, sizeof diag->msg, "out of memory for the run's provenance");
  return RC_ERR_NOMEM;
}

void rc_batch_prov_free(rc_batch_prov *prov) {
  free(prov->param_text);
  free(prov->params_dump);
  free(prov->overrides);
  memset(prov, 0, sizeof *prov);
}

/* ---- keep mode ---- */

/* Phi(-4): the tail left out of an unbounded input's bins */
#define RC_KEEP_TAIL 3.1671241833119863e-05

void rc_batch_keep_meta(const rc_batch_config *cfg, rc_run_meta *meta) {
  const rc_spread_set *sp = cfg->spread;
  meta->keep = cfg->keep;
  for (int j = 0; j < sp->n && j < RC_SPREAD_MAX; j++) {
    const rc_spread *s = &sp->s[j];
    double lo = s->lo, hi = s->hi;
    if (s->kind != RC_DIST_UNIFORM && s->kind != RC_DIST_TRUNCNORMAL) {
      lo = rc_spread_quantile(s, RC_KEEP_TAIL);
      hi = rc_spread_quantile(s, 1.0 - RC_KEEP_TAIL);
    }
    if (!isfinite(lo) || !isfinite(hi)) lo = hi = 0.0;
    meta->bin_lo[j] = lo;
    meta->bin_hi[j] = hi;
  }
}

/* ---- the single writer ---- */

typedef struct rc_writer {
  pthread_t thread;
  pthread_mutex_t lock;
  pthread_cond_t cond;
  rc_store *store;
  const rc_sample_row *rows;  /* batch handed over, NULL when idle */
  size_t n_rows;
  bool quit;
  rc_status status;           /* first failure */
  rc_diag diag;
} rc_writer;

static void *rc_writer_main(void *arg) {
  rc_writer *w = arg;
  pthread_mutex_lock(&w->lock);
  for (;;) {
    while (!w->rows && !w->quit) pthread_cond_wait(&w->cond, &w->lock);
    if (!w->rows && w->quit) break;
    const rc_sample_row *rows = w->rows;
    size_t n = w->n_rows;
    pthread_mutex_unlock(&w->lock);
    rc_diag diag = {{0}};
    rc_status st = w->status == RC_OK ? rc_store_append(w->store, rows, n, &diag) : w->status;
    pthread_mutex_lock(&w->lock);
    if (st != RC_OK && w->status == RC_OK) {
      w->status = st;
      w->diag = diag;
    }
    w->rows = NULL;
    pthread_cond_broadcast(&w->cond);
  }
  pthread_mutex_unlock(&w->lock);
  return NULL;
}

/* wait until the writer is idle; returns its status */
static rc_status rc_writer_wait(rc_writer *w) {
  pthread_mutex_lock(&w->lock);
  while (w->rows) pthread_cond_wait(&w->cond, &w->lock);
  rc_status st = w->status;
  pthread_mutex_unlock(&w->lock);
  return st;
}

static void rc_writer_submit(rc_writer *w, const rc_sample_row *rows, size_t n) {
  pthread_mutex_lock(&w->lock);
  w->rows = rows;
  w->n_rows = n;
  pthread_cond_broadcast(&w->cond);
  pthread_mutex_unlock(&w->lock);
}

/* ---- progress ---- */

double rc_clock(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void rc_duration(double s, char *buf, size_t size) {
  if (!isfinite(s) || s < 0) {
    snprintf(buf, size, "?");
  } else if (s < 60) {
    snprintf(buf, size, "%.0fs", s);
  } else if (s < 3600) {
    snprintf(buf, size, "%.0fm%02.0fs", floor(s / 60), fmod(s, 60));
  } else {
    snprintf(buf, size, "%.0fh%02.0fm", floor(s / 3600), floor(fmod(s, 3600) / 60));
  }
}

typedef struct rc_progress {
  FILE *out;
  const char *what;  /* "samples" or the config's word */
  const char *cmd;   /* "batch" or "cycle" */
  bool tty;
  double t0, t_last;
  uint64_t total, done0;
} rc_progress;

static void rc_progress_show(rc_progress *pg, uint64_t done, uint64_t failures, uint64_t computed,
                             bool final) {
  if (!pg->out) return;
  double now = rc_clock();
  if (!final && now - pg->t_last < (pg->tty ? 0.25 : 10.0)) return;
  pg->t_last = now;
  double rate = (double)(done - pg->done0) / (now - pg->t0 > 1e-9 ? now - pg->t0 : 1e-9);
  char eta[32], el[32];
  rc_duration((double)(pg->total - done) / rate, eta, sizeof eta);
  rc_duration(now - pg->t0, el, sizeof el);
  double bo = computed ? 100.0 * (double)failures / (double)computed : 0.0;
  fprintf(pg->out, "%s%s: %llu/%llu %s (%.1f%%)  %.0f %s/s  failures %llu (%.2f%%)  %s %s%s",
          pg->tty ? "\r\033[K" : "", pg->cmd, (unsigned long long)done,
          (unsigned long long)pg->total, pg->what,
          pg->total ? 100.0 * (double)done / (double)pg->total : 100.0, rate, pg->what,
          (unsigned long long)failures, bo, final ? "elapsed" : "ETA", final ? el : eta,
          pg->tty && !final ? "" : "\n");
  fflush(pg->out);
}

/* ---- the sweep ---- */

/* a sample's row into the batch buffer */
static void rc_keep_row(void *user, uint64_t j, const rc_sample_row *row) {
  rc_sample_row *buf = user;
  buf[j] = *row;
}

rc_status rc_batch_run(const rc_batch_config *cfg, rc_store **store_out, rc_batch_report *rep,
                       rc_diag *diag) {
  rc_status st = RC_OK;
  rc_batch_ctx ctx;
  rc_store *store = NULL;
  rc_sample_row *bufs[2] = {NULL, NULL};
  rc_worker **workers = NULL;
  rc_writer wr = {.status = RC_OK};
  bool writer_started = false;
  int threads = cfg->threads > 0 ? cfg->threads : 1;
  size_t B = cfg->batch_size > 0 ? cfg->batch_size : 2048;

  memset(rep, 0, sizeof *rep);
  *store_out = NULL;
  rc_shard_range(cfg->n, cfg->shard_k, cfg->shard_n, &rep->first, &rep->end);
  st = rc_batch_ctx_init(&ctx, cfg->set, cfg->spread, cfg->plan, cfg->seed, cfg->n, diag);
  if (st != RC_OK) goto cleanup;
  ctx.engine = cfg->engine;
  st = rc_batch_ctx_config(&ctx, cfg, diag);
  if (st != RC_OK) goto cleanup;

  /* the database: a new one, or the run to continue */
  rc_run_meta meta = cfg->meta;
  meta.seed = cfg->seed;
  meta.plan = rc_plan_names[cfg->plan];
  meta.n_samples = cfg->n;
  meta.shard_k = cfg->shard_k;
  meta.shard_n = cfg->shard_n;
  meta.first = rep->first;
  meta.end = rep->end;
  if (!cfg->job) rc_batch_keep_meta(cfg, &meta); /* jobs: the caller's meta says */
  if (cfg->resume) {
    st = rc_store_resume(cfg->out_path, &meta, &store, &rep->done_before, diag);
  } else {
    st = rc_store_create(cfg->out_path, &meta, &store, diag);
  }
  if (st != RC_OK) goto cleanup;
  rep->done = rep->done_before;

  /* buffers and one worker state per thread, before the parallel region */
  bufs[0] = malloc(B * sizeof *bufs[0]);
  bufs[1] = malloc(B * sizeof *bufs[1]);
  workers = calloc((size_t)threads, sizeof *workers);
  if (!bufs[0] || !bufs[1] || !workers) goto nomem;
  for (int t = 0; t < threads; t++)
    if (!(workers[t] = rc_worker_new(&ctx))) goto nomem;

  wr.store = store;
  pthread_mutex_init(&wr.lock, NULL);
  pthread_cond_init(&wr.cond, NULL);
  if (pthread_create(&wr.thread, NULL, rc_writer_main, &wr) != 0) {
    st = RC_ERR_INTERNAL;
    snprintf(diag->msg, sizeof diag->msg, "cannot start the writer thread");
    pthread_mutex_destroy(&wr.lock);
    pthread_cond_destroy(&wr.cond);
    goto cleanup;
  }
  writer_started = true;

  rc_progress pg = {.out = cfg->progress, .tty = cfg->progress_tty, .t0 = rc_clock(),
                    .what = cfg->progress_what ? cfg->progress_what : "samples",
                    .cmd = cfg->progress_what ? "cycle" : "batch",
                    .total = rep->end - rep->first, .done0 = rep->done_before};
  pg.t_last = pg.t0;
  uint64_t next = rep->first + rep->done_before, computed = 0;
  int k = 0;
  while (next < rep->end) {
    if ((cfg->stop && *cfg->stop) || (cfg->stop_after && computed >= cfg->stop_after)) {
      rep->interrupted = true;
      break;
    }
    rc_sample_row *buf = bufs[k & 1];
    size_t cnt = rep->end - next < B ? (size_t)(rep->end - next) : B;
    /* compute one batch on all threads while the writer commits the last */
    if (cfg->job)
      rc_batch_eval(&ctx, workers, threads, next, cnt, cfg->job, cfg->job_user, rc_keep_row, buf);
    else
      rc_batch_map(&ctx, workers, threads, next, cnt, rc_keep_row, buf);
    for (size_t j = 0; j < cnt; j++) {
      rep->blockouts += buf[j].res.outcome == RC_OUTCOME_BLOCKOUT;
      rep->failures += rc_outcome_is_failure(buf[j].res.outcome);
    }
    computed += cnt;
    st = rc_writer_wait(&wr);
    if (st != RC_OK) break;
    rc_writer_submit(&wr, buf, cnt);
    rep->done += cnt; /* committed once the writer is idle again */
    next += cnt;
    k++;
    rc_progress_show(&pg, rep->done - cnt, rep->failures, computed, false);
  }
  rc_status wst = rc_writer_wait(&wr);
  if (st == RC_OK) st = wst;
  if (wst != RC_OK) {
    *diag = wr.diag;
    /* the failed batch was rolled back: count what is really committed */
    uint64_t n_db = 0;
    rc_diag d2;
    if (rc_store_count(store, &n_db, &d2) == RC_OK) rep->done = n_db;
  }
  if (next >= rep->end && st == RC_OK) rep->interrupted = false;
  rc_progress_show(&pg, rep->done, rep->failures, computed, true);
  rep->wall = rc_clock() - pg.t0;
  {
    rc_diag d2;
    const char *status = st != RC_OK ? "failed" : rep->interrupted ? "interrupted" : "done";
    rc_status s2 = rc_store_set_status(store, status, &d2);
    if (st == RC_OK && s2 != RC_OK) {
      st = s2;
      *diag = d2;
    }
  }
  goto cleanup;

nomem:
  st = RC_ERR_NOMEM;
  snprintf(diag->msg, sizeof diag->msg, "out of memory for %d threads and batches of %zu",
           threads, B);
cleanup:
  if (writer_started) {
    pthread_mutex_lock(&wr.lock);
    wr.quit = true;
    pthread_cond_broadcast(&wr.cond);
    pthread_mutex_unlock(&wr.lock);
    pthread_join(wr.thread, NULL);
    pthread_mutex_destroy(&wr.lock);
    pthread_cond_destroy(&wr.cond);
  }
  if (workers)
    for (int t = 0; t < threads; t++) rc_worker_free(workers[t]);
  free(workers);
  free(bufs[0]);
  free(bufs[1]);
  if (st == RC_OK || st == RC_ERR_IO) {
    *store_out = store; /* the committed samples stay readable for a summary */
  } else {
    rc_store_close(store);
  }
  return st;
}

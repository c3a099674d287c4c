/* rc_sweep.c - the one sweep driver: run metadata, store open/resume, the writer
 * thread that commits batches, progress and status (see rc_sweep.h). */
#include "batch/rc_sweep.h"

#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "batch/rc_stats.h"
#include "params/rc_compile.h"

void rc_shard_range(uint64_t n, int k, int K, uint64_t *first, uint64_t *end) {
  /* floor(k n / K) without overflow for any n: n = q K + r, so k n / K =
   * k q + floor(k r / K), and k r < K^2 < 2^62 */
  uint64_t q = n / (uint64_t)K, r = n % (uint64_t)K;
  *first = (uint64_t)(k - 1) * q + (uint64_t)(k - 1) * r / (uint64_t)K;
  *end = (uint64_t)k * q + (uint64_t)k * r / (uint64_t)K;
}

void rc_sweep_range(const rc_batch_config *cfg, uint64_t *first, uint64_t *end) {
  const uint64_t u = cfg->shard_unit > 1 ? cfg->shard_unit : 1;
  rc_shard_range(cfg->n / u, cfg->shard_k, cfg->shard_n, first, end);
  *first *= u;
  *end = cfg->shard_k == cfg->shard_n ? cfg->n : *end * u;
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

/* the effective parameters as `params dump` prints them, and the lines that
 * make the study another one: its failure set, its strata */
static void rc_prov_dump(const rc_batch_config *cfg, FILE *ds) {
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
  rc_prov_dump(cfg, ds);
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

/* ---- the run row ---- */

/* Phi(-4): the tail left out of an unbounded input's bins */
#define RC_KEEP_TAIL 3.1671241833119863e-05

/* the keep mode of cfg into meta, with the tally's input bin edges */
static void rc_sweep_keep_meta(const rc_batch_config *cfg, rc_run_meta *meta) {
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

void rc_sweep_meta(const rc_batch_config *cfg, uint64_t first, uint64_t end, rc_run_meta *meta) {
  *meta = cfg->meta;
  meta->seed = cfg->seed;
  meta->plan = rc_plan_names[cfg->plan];
  meta->n_samples = cfg->n;
  meta->shard_k = cfg->shard_k;
  meta->shard_n = cfg->shard_n;
  meta->first = first;
  meta->end = end;
  if (!cfg->job) rc_sweep_keep_meta(cfg, meta); /* a job list: the caller's meta says */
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
  double cpu;                 /* its CPU time in the store's appends [s] */
} rc_writer;

/* this thread's CPU time [s] */
static double rc_thread_cpu(void) {
  struct timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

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
    double c0 = rc_thread_cpu();
    rc_status st = w->status == RC_OK ? rc_store_append(w->store, rows, n, &diag) : w->status;
    double c1 = rc_thread_cpu();
    pthread_mutex_lock(&w->lock);
    w->cpu += c1 - c0;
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

/* start the writer of store; false when no thread can be started */
static bool rc_writer_start(rc_writer *w, rc_store *store) {
  *w = (rc_writer){.store = store, .status = RC_OK};
  pthread_mutex_init(&w->lock, NULL);
  pthread_cond_init(&w->cond, NULL);
  if (pthread_create(&w->thread, NULL, rc_writer_main, w) == 0) return true;
  pthread_mutex_destroy(&w->lock);
  pthread_cond_destroy(&w->cond);
  return false;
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

/* let the writer finish what it holds and end */
static void rc_writer_stop(rc_writer *w) {
  pthread_mutex_lock(&w->lock);
  w->quit = true;
  pthread_cond_broadcast(&w->cond);
  pthread_mutex_unlock(&w->lock);
  pthread_join(w->thread, NULL);
  pthread_mutex_destroy(&w->lock);
  pthread_cond_destroy(&w->cond);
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

/* a line may be drawn now (a terminal's every 0.25 s, a log's every 10 s) */
static bool rc_progress_due(rc_progress *pg, double now) {
  if (now - pg->t_last < (pg->tty ? 0.25 : 10.0)) return false;
  pg->t_last = now;
  return true;
}

/* one process: done of total, rate, failures of the computed rows, ETA */
static void rc_progress_show(rc_progress *pg, uint64_t done, uint64_t failures, uint64_t computed,
                             bool final) {
  if (!pg->out) return;
  double now = rc_clock();
  if (!final && !rc_progress_due(pg, now)) return;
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

/* ---- the driver ---- */

struct rc_sweep {
  const rc_batch_config *cfg;
  rc_batch_report *rep;
  int ranks;
  rc_store *store;
  size_t B;                  /* rows per batch */
  rc_sample_row *buf[2];     /* the batch being filled and the one the writer holds */
  int k;                     /* buf[k] is being filled */
  size_t fill;               /* rows in buf[k] */
  uint64_t added;            /* rows added in this call */
  rc_writer wr;
  rc_progress pg;
};

/* the store of cfg: a new one, or the run to continue */
static rc_status rc_sweep_store(const rc_batch_config *cfg, rc_batch_report *rep,
                                rc_store **store, rc_diag *diag) {
  rc_run_meta meta;
  rc_sweep_meta(cfg, rep->first, rep->end, &meta);
  if (cfg->resume) return rc_store_resume(cfg->out_path, &meta, store, &rep->done_before, diag);
  return rc_store_create(cfg->out_path, &meta, store, diag);
}

/* the sweep's state before its store opens; NULL when there is no memory */
static rc_sweep *rc_sweep_new(const rc_batch_config *cfg, int ranks, rc_batch_report *rep) {
  rc_sweep *sw = calloc(1, sizeof *sw);
  if (!sw) return NULL;
  sw->cfg = cfg;
  sw->rep = rep;
  sw->ranks = ranks;
  sw->B = cfg->batch_size > 0 ? cfg->batch_size : RC_BATCH_SIZE_DEFAULT;
  sw->buf[0] = malloc(sw->B * sizeof *sw->buf[0]);
  sw->buf[1] = malloc(sw->B * sizeof *sw->buf[1]);
  if (sw->buf[0] && sw->buf[1]) return sw;
  free(sw->buf[0]);
  free(sw->buf[1]);
  free(sw);
  return NULL;
}

rc_status rc_sweep_open(const rc_batch_config *cfg, int ranks, rc_sweep **out,
                        rc_batch_report *rep, rc_diag *diag) {
  memset(rep, 0, sizeof *rep);
  *out = NULL;
  rc_sweep_range(cfg, &rep->first, &rep->end);
  rc_sweep *sw = rc_sweep_new(cfg, ranks, rep);
  if (!sw)
    return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory for batches of %zu",
                        cfg->batch_size > 0 ? cfg->batch_size : (size_t)RC_BATCH_SIZE_DEFAULT);
  rc_status st = rc_sweep_store(cfg, rep, &sw->store, diag);
  if (st == RC_OK && !rc_writer_start(&sw->wr, sw->store)) {
    st = rc_diag_fail(diag, RC_ERR_INTERNAL, "cannot start the writer thread");
    rc_store_close(sw->store);
  }
  if (st != RC_OK) {
    free(sw->buf[0]);
    free(sw->buf[1]);
    free(sw);
    return st;
  }
  rep->done = rep->done_before;
  sw->pg = (rc_progress){.out = cfg->progress, .tty = cfg->progress_tty, .t0 = rc_clock(),
                         .what = cfg->progress_what ? cfg->progress_what : "samples",
                         .cmd = cfg->progress_what ? "cycle" : "batch",
                         .total = rep->end - rep->first, .done0 = rep->done_before};
  sw->pg.t_last = sw->pg.t0;
  *out = sw;
  return RC_OK;
}

uint64_t rc_sweep_next(const rc_sweep *sw) {
  return sw->rep->first + sw->rep->done_before + sw->added;
}

size_t rc_sweep_batch(const rc_sweep *sw) { return sw->B; }

bool rc_sweep_stopping(const rc_sweep *sw) { return sw->cfg->stop && *sw->cfg->stop; }

rc_sample_row *rc_sweep_rows(rc_sweep *sw, size_t *room) {
  *room = sw->B - sw->fill;
  return sw->buf[sw->k] + sw->fill;
}

/* hand the batch being filled to the writer once its previous commit is done */
static rc_status rc_sweep_flush(rc_sweep *sw, rc_diag *diag) {
  size_t n = sw->fill;
  if (n == 0) return RC_OK;
  rc_status st = rc_writer_wait(&sw->wr);
  if (st != RC_OK) {
    *diag = sw->wr.diag;
    return st;
  }
  rc_writer_submit(&sw->wr, sw->buf[sw->k], n);
  sw->rep->done += n; /* committed once the writer is idle again */
  sw->k ^= 1;
  sw->fill = 0;
  if (sw->ranks <= 1)
    rc_progress_show(&sw->pg, sw->rep->done - n, sw->rep->failures, sw->added, false);
  return RC_OK;
}

rc_status rc_sweep_add(rc_sweep *sw, size_t n, rc_diag *diag) {
  const rc_sample_row *rows = sw->buf[sw->k] + sw->fill;
  if (sw->cfg->rows_seen) sw->cfg->rows_seen(sw->cfg->rows_user, rows, n);
  for (size_t j = 0; j < n; j++) {
    sw->rep->blockouts += rows[j].res.outcome == RC_OUTCOME_BLOCKOUT;
    sw->rep->failures += rc_outcome_is_failure(rows[j].res.outcome);
  }
  sw->fill += n;
  sw->added += n;
  return sw->fill == sw->B ? rc_sweep_flush(sw, diag) : RC_OK;
}

void rc_sweep_show_ranks(rc_sweep *sw, uint64_t computed) {
  rc_progress *pg = &sw->pg;
  double now = rc_clock();
  if (!pg->out || !rc_progress_due(pg, now)) return;
  const rc_batch_report *rep = sw->rep;
  uint64_t have = rep->done_before + sw->added;
  fprintf(pg->out, "%sbatch: %llu/%llu samples (%.1f%%) on %d ranks  %.0f samples/s%s",
          pg->tty ? "\r\033[K" : "", (unsigned long long)have, (unsigned long long)pg->total,
          pg->total ? 100.0 * (double)have / (double)pg->total : 100.0, sw->ranks,
          (double)computed / (now - pg->t0 > 1e-9 ? now - pg->t0 : 1e-9), pg->tty ? "" : "\n");
  fflush(pg->out);
}

/* the last line: one process's elapsed time, or rank 0's load over the ranks
 * (busy: its MPI loop's CPU time, to which the writer's is added) */
static void rc_sweep_final_line(rc_sweep *sw, double busy) {
  const rc_batch_report *rep = sw->rep;
  if (sw->ranks <= 1) {
    rc_progress_show(&sw->pg, rep->done, rep->failures, sw->added, true);
    return;
  }
  FILE *out = sw->pg.out;
  if (!out) return;
  if (sw->pg.tty) fputs("\r\033[K", out);
  uint64_t rows = rep->done - rep->done_before;
  busy += sw->wr.cpu; /* the SQLite inserts run on the writer thread */
  fprintf(out,
          "batch: %llu/%llu samples on %d ranks, %.1f s; rank 0 busy %.3f s CPU, %.2f us a row "
          "(saturates near %.0f rows/s)\n",
          (unsigned long long)rep->done, (unsigned long long)(rep->end - rep->first), sw->ranks,
          rep->wall, busy, rows ? 1e6 * busy / (double)rows : 0.0,
          busy > 0 ? (double)rows / busy : 0.0);
}

rc_status rc_sweep_close(rc_sweep *sw, rc_status st, double busy, rc_store **store_out,
                         rc_diag *diag) {
  rc_batch_report *rep = sw->rep;
  /* the rows of a last, partial batch (they are in order whatever else failed),
   * then the writer's verdict */
  rc_diag fd;
  rc_status fst = rc_sweep_flush(sw, &fd);
  if (st == RC_OK && fst != RC_OK) {
    st = fst;
    *diag = fd;
  }
  rc_status wst = rc_writer_wait(&sw->wr);
  if (st == RC_OK && wst != RC_OK) {
    st = wst;
    *diag = sw->wr.diag;
  }
  rc_writer_stop(&sw->wr); /* joined: its cpu is final */
  if (st != RC_OK) {
    /* a failed batch was rolled back: count what is really committed */
    uint64_t n_db = 0;
    rc_diag d2;
    if (rc_store_count(sw->store, &n_db, &d2) == RC_OK) rep->done = n_db;
  }
  rep->interrupted = rep->first + rep->done < rep->end;
  rep->wall = rc_clock() - sw->pg.t0;
  rc_sweep_final_line(sw, busy);
  /* the run's status row */
  rc_diag d2;
  const char *status = st != RC_OK ? "failed" : rep->interrupted ? "interrupted" : "done";
  rc_status s2 = rc_store_set_status(sw->store, status, &d2);
  if (st == RC_OK && s2 != RC_OK) {
    st = s2;
    *diag = d2;
  }
  if (st == RC_OK || st == RC_ERR_IO) {
    *store_out = sw->store; /* the committed rows stay readable for a summary */
  } else {
    rc_store_close(sw->store);
  }
  free(sw->buf[0]);
  free(sw->buf[1]);
  free(sw);
  return st;
}

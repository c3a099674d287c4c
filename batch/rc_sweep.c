/* rc_sweep.c - the one sweep driver: run metadata, store open/resume, the writer
 * thread that commits batches, progress and status (see rc_sweep.h). */
#include "batch/rc_sweep.h"

#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "batch/rc_pages.h"
#include "batch/rc_stats.h"
#include "params/rc_compile.h"
#include "results/rc_percent.h"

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

/* the effective parameters as a database stores them (rc_params_dump_stored: the
 * form of every version, which resume compares), and the lines that
 * make the study another one: its failure set, its strata */
static void rc_prov_dump(const rc_batch_config *cfg, FILE *ds) {
  rc_params_dump_stored(&cfg->set->p, ds);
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

/* ---- RAILCAL_TIMING ---- */

bool rc_timing_on(void) {
  static int on = -1; /* read once: the first call is on the main thread */
  if (on < 0) {
    const char *v = getenv("RAILCAL_TIMING");
    on = v && *v && strcmp(v, "0") != 0;
  }
  return on > 0;
}

/* the first mark's time [s] */
static double rc_timing_t0 = -1.0;

/* a line at time t [s, rc_clock] */
static void rc_timing_vat(double t, const char *fmt, va_list ap) {
  if (rc_timing_t0 < 0) rc_timing_t0 = t;
  struct timespec cpu;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &cpu);
  fprintf(stderr, "timing: %9.3f ms (process CPU %9.3f ms)  ", 1e3 * (t - rc_timing_t0),
          1e3 * (double)cpu.tv_sec + 1e-6 * (double)cpu.tv_nsec);
  vfprintf(stderr, fmt, ap);
  fputc('\n', stderr);
}

static void rc_timing_at(double t, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void rc_timing_at(double t, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  rc_timing_vat(t, fmt, ap);
  va_end(ap);
}

void rc_timing_mark(const char *fmt, ...) {
  if (!rc_timing_on()) return;
  va_list ap;
  va_start(ap, fmt);
  rc_timing_vat(rc_clock(), fmt, ap);
  va_end(ap);
}

/* a worker thread's figures (RAILCAL_TIMING) */
#define RC_SWEEP_TIMED 16
typedef struct rc_sweep_thread_time {
  double first, last;            /* its first claim, its last row put [s, rc_clock] */
  double cpu0, cpu1;             /* its CPU time at those [s] */
  uint64_t rows;
} rc_sweep_thread_time;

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
  char bo[RC_PCT_LEN + 2];
  rc_pct_format(computed ? (double)failures / (double)computed : 0.0, bo, sizeof bo);
  /* the failures are of the rows computed by this call (a few batches ahead
   * of the committed count; after a resume, of the rows run since): said so */
  fprintf(pg->out,
          "%s%s: %llu/%llu %s (%.1f%%)  %.0f %s/s  failures %llu of %llu computed%s (%s)  %s %s%s",
          pg->tty ? "\r\033[K" : "", pg->cmd, (unsigned long long)done,
          (unsigned long long)pg->total, pg->what,
          pg->total ? 100.0 * (double)done / (double)pg->total : 100.0, rate, pg->what,
          (unsigned long long)failures, (unsigned long long)computed,
          pg->done0 > 0 ? " since the resume" : "", bo, final ? "elapsed" : "ETA",
          final ? el : eta, pg->tty && !final ? "" : "\n");
  fflush(pg->out);
}
void rc_progress_rows(rc_progress *pg, uint64_t done, bool final) {
  if (!pg->out) return;
  double now = rc_clock();
  if (!final && !rc_progress_due(pg, now)) return;
  pg->t_last = now;
  double rate = (double)(done - pg->done0) / (now - pg->t0 > 1e-9 ? now - pg->t0 : 1e-9);
  char t[32];
  rc_duration(final ? now - pg->t0 : (double)(pg->total - done) / rate, t, sizeof t);
  fprintf(pg->out, "%s%s: %llu/%llu %s (%.1f%%)  %.0f %s/s  %s %s%s",
          pg->tty ? "\r\033[K" : "", pg->cmd, (unsigned long long)done,
          (unsigned long long)pg->total, pg->what,
          pg->total ? 100.0 * (double)done / (double)pg->total : 100.0, rate, pg->what,
          final ? "elapsed" : "ETA", t, pg->tty && !final ? "" : "\n");
  fflush(pg->out);
}

/* ---- the driver: a ring of batches and the single writer ---- */

/* The jobs [base, end) of this call fall into batches k = 0, 1, ... of B rows
 * (batch k starts at base + k B; the last may be shorter). A ring of R
 * buffers holds the batches being filled and the ones the writer has not yet
 * committed: slot s holds batch s, then s + R once the writer committed s, and
 * so on, so a row's place is known without a lock. Rows are written by any
 * thread in any order; a batch whose rows are all written is complete, and the
 * complete batches go to the writer in index order, one transaction each. */
typedef struct rc_sweep_ring {
  _Atomic uint64_t batch;        /* the batch the buffer holds now */
  _Atomic size_t rows;           /* its rows written */
  size_t n;                      /* rows the writer commits of it (under lock) */
  bool ready;                    /* complete, not yet handed over (under lock) */
} rc_sweep_ring;

struct rc_sweep {
  const rc_batch_config *cfg;
  rc_batch_report *rep;
  int ranks;
  rc_store *store;
  size_t B;                      /* rows per batch */
  int R;                         /* buffers in the ring */
  uint64_t base;                 /* the first job of batch 0 (the next at open) */
  uint64_t n_batches;            /* batches of [base, rep->end) */
  rc_sample_row *rows;           /* the ring: R buffers of B rows */
  rc_sweep_ring *slot;           /* the state of each */
  rc_sweep_columns *cols;        /* cfg->keep_columns: the committed rows (the writer's) */
  _Atomic uint64_t closed;       /* jobs from here are not started (a batch start) */
  _Atomic uint64_t begun;        /* the last batch start that passed the stop check (+1; 0
                                  * none): its claim again, after waiting for its place, is
                                  * of a batch begun, which a stop lets finish */
  uint64_t stop_at;              /* batches starting here or later are not started */
  _Atomic bool failed;           /* a commit failed */
  _Atomic bool raised;           /* the test seam's signal was raised (rc_batch_config) */
  uint64_t seq;                  /* rows added in order (rc_sweep_rows / rc_sweep_add) */
  /* under lock: */
  pthread_mutex_t lock;
  pthread_cond_t cond;           /* a batch handed over, committed, or quit */
  uint64_t handed;               /* batches handed to the writer, in order */
  uint64_t committed;            /* of them, those the writer finished */
  uint64_t added;                /* rows handed over in this call */
  bool quit;
  rc_status wst;                 /* the writer's first failure */
  rc_diag wdiag;
  double wcpu;                   /* its CPU time in the store's appends [s] */
  pthread_t writer;
  rc_progress pg;
  /* RAILCAL_TIMING: the worker threads' figures, the last job's claim */
  bool timing;
  _Atomic int timed;
  rc_sweep_thread_time th[RC_SWEEP_TIMED];
  double t_last_claim;
  uint64_t serial;               /* tells the threads' places of two sweeps apart */
};

/* ---- RAILCAL_TIMING: the worker threads ---- */

static _Atomic uint64_t rc_sweep_serial;
static _Thread_local uint64_t rc_timed_serial; /* the sweep this thread has a place in */
static _Thread_local int rc_timed_id;

static double rc_thread_cpu(void);

/* this thread's figures in sw (its first call gives it a place); NULL: none */
static rc_sweep_thread_time *rc_sweep_timed(rc_sweep *sw) {
  if (rc_timed_serial != sw->serial) {
    rc_timed_serial = sw->serial;
    int id = atomic_fetch_add(&sw->timed, 1);
    rc_timed_id = id < RC_SWEEP_TIMED ? id : -1;
    if (rc_timed_id >= 0) {
      rc_sweep_thread_time *t = &sw->th[rc_timed_id];
      t->first = t->last = rc_clock();
      t->cpu0 = t->cpu1 = rc_thread_cpu();
    }
  }
  return rc_timed_id >= 0 ? &sw->th[rc_timed_id] : NULL;
}

/* a timed sweep's end: each thread's span, busy and idle time, the drain after
 * the last job's claim (t_joined: the workers' region ended) */
static void rc_sweep_time_report(const rc_sweep *sw, double t_joined) {
  int n = atomic_load(&sw->timed);
  if (n > RC_SWEEP_TIMED) n = RC_SWEEP_TIMED;
  double first = INFINITY, last = -INFINITY, busy = 0.0;
  for (int k = 0; k < n; k++) {
    const rc_sweep_thread_time *t = &sw->th[k];
    rc_timing_at(t->last, "sweep: worker %d: claims from %.3f ms, last row here; %llu rows, "
                 "busy %.1f ms CPU of %.1f ms", k, 1e3 * (t->first - rc_timing_t0),
                 (unsigned long long)t->rows, 1e3 * (t->cpu1 - t->cpu0),
                 1e3 * (t->last - t->first));
    if (t->first < first) first = t->first;
    if (t->last > last) last = t->last;
    busy += t->cpu1 - t->cpu0;
  }
  if (n == 0) return;
  if (sw->t_last_claim > 0) rc_timing_at(sw->t_last_claim, "sweep: the last job claimed");
  rc_timing_at(t_joined, "sweep: workers joined; %d workers busy %.1f ms CPU of %d x %.1f ms "
               "(idle %.1f ms of core time)", n, 1e3 * busy, n, 1e3 * (last - first),
               1e3 * ((double)n * (last - first) - busy));
}

/* a timed sweep: job i claimed on this thread */
static void rc_sweep_time_claim(rc_sweep *sw, uint64_t i) {
  rc_sweep_timed(sw);
  if (i + 1 == sw->rep->end) sw->t_last_claim = rc_clock();
}

/* a timed sweep: a row put on this thread */
static void rc_sweep_time_put(rc_sweep *sw) {
  rc_sweep_thread_time *t = rc_sweep_timed(sw);
  if (!t) return;
  t->last = rc_clock();
  t->cpu1 = rc_thread_cpu();
  t->rows++;
}

/* ---- the committed rows as columns ---- */

void rc_sweep_columns_free(rc_sweep_columns *c) {
  if (!c) return;
  free(c->idx);
  free(c->outcome);
  for (int j = 0; j < c->n_inputs; j++) free(c->input[j]);
  for (int k = 0; k < RC_SWEEP_METRICS; k++) free(c->metric[k]);
  free(c);
}

/* where column `name` is kept (NULL: not one of them) */
static double **rc_kept_column(rc_sweep_columns *c, const char *name) {
#define RC_SWEEP_NAME_(name, unit, help) #name,
  static const char *const metric[RC_SWEEP_METRICS] = {RC_RESULT_METRICS(RC_SWEEP_NAME_)};
#undef RC_SWEEP_NAME_
  if (strcmp(name, "idx") == 0) return &c->idx;
  for (int k = 0; k < RC_SWEEP_METRICS; k++)
    if (strcmp(name, metric[k]) == 0) return &c->metric[k];
  for (int j = 0; j < c->n_inputs; j++)
    if (strcmp(name, c->input_key[j]) == 0) return &c->input[j];
  return NULL;
}

bool rc_sweep_columns_take(rc_sweep_columns *c, const char *const *names, int k, double **values,
                           rc_outcome **outcomes, size_t *n) {
  bool have = c && (!outcomes || c->outcome);
  for (int q = 0; have && q < k; q++) {
    double **col = rc_kept_column(c, names[q]);
    have = col && *col;
  }
  if (!have) return false;
  for (int q = 0; q < k; q++) {
    double **col = rc_kept_column(c, names[q]);
    values[q] = *col;
    *col = NULL;
  }
  if (outcomes) {
    *outcomes = c->outcome;
    c->outcome = NULL;
  }
  *n = c->n;
  return true;
}

/* columns for the rows [first, end) of a new database of the plan's samples,
 * within RC_SWEEP_COLUMNS_BYTES; NULL when not asked for, too large or out of
 * memory (the summary then reads the database) */
static rc_sweep_columns *rc_sweep_columns_new(const rc_batch_config *cfg, uint64_t rows) {
  const int ni = cfg->spread ? cfg->spread->n : 0;
  const size_t per_row = (size_t)(2 + ni + RC_SWEEP_METRICS) * sizeof(double);
  if (!cfg->keep_columns || cfg->job || cfg->keep != RC_KEEP_ALL || rows == 0 ||
      rows > RC_SWEEP_COLUMNS_BYTES / per_row)
    return NULL;
  rc_sweep_columns *c = calloc(1, sizeof *c);
  if (!c) return NULL;
  c->cap = (size_t)rows;
  c->n_inputs = ni;
  bool ok = (c->idx = malloc(c->cap * sizeof *c->idx)) &&
            (c->outcome = malloc(c->cap * sizeof *c->outcome));
  for (int j = 0; ok && j < ni; j++) {
    c->input_key[j] = cfg->spread->s[j].path;
    ok = (c->input[j] = malloc(c->cap * sizeof **c->input)) != NULL;
  }
  for (int k = 0; ok && k < RC_SWEEP_METRICS; k++)
    ok = (c->metric[k] = malloc(c->cap * sizeof **c->metric)) != NULL;
  if (ok) return c;
  rc_sweep_columns_free(c);
  return NULL;
}

/* a value as the store gives it back: NULL (NaN) read as NAN, -0 as +0 */
static double rc_stored_real(double v) { return isnan(v) ? NAN : v == 0.0 ? 0.0 : v; }

/* rows [0, m) of a batch into the columns at [at, at + m), column by column
 * (the columns start at the same offset in their pages: a row written across
 * them puts its 31 lines into one set of the 8-way L1 cache) */
static void rc_sweep_columns_write(rc_sweep_columns *c, const rc_sample_row *rows, size_t at,
                                   size_t m) {
  if (at >= c->cap) return;
  if (m > c->cap - at) m = c->cap - at;
  for (size_t r = 0; r < m; r++) c->idx[at + r] = (double)rows[r].index;
  for (size_t r = 0; r < m; r++) c->outcome[at + r] = rows[r].res.outcome;
  for (int j = 0; j < c->n_inputs; j++)
    for (size_t r = 0; r < m; r++) c->input[j][at + r] = rc_stored_real(rows[r].input[j]);
  int k = 0;
#define RC_SWEEP_COLUMN_(name, unit, help)                                            \
  for (size_t r = 0; r < m; r++) c->metric[k][at + r] = rc_stored_real(rows[r].res.name); \
  k++;
  RC_RESULT_METRICS(RC_SWEEP_COLUMN_)
#undef RC_SWEEP_COLUMN_
}

/* the rows a group of the writer's copy (a line of each column) */
#define RC_SWEEP_GROUP 8

/* row i of the batch the writer is appending (rc_store_append_each calls it
 * while the row is in the cache, rows in order): every RC_SWEEP_GROUP rows,
 * the group into the columns after the committed ones; the rows count once
 * their batch is committed (rc_sweep_columns_commit writes the last ones) */
static void rc_sweep_column_put(void *user, const rc_sample_row *row, size_t i) {
  rc_sweep_columns *c = user;
  if (i % RC_SWEEP_GROUP == RC_SWEEP_GROUP - 1)
    rc_sweep_columns_write(c, row - (RC_SWEEP_GROUP - 1), c->n + i - (RC_SWEEP_GROUP - 1),
                           RC_SWEEP_GROUP);
}

/* the batch of n rows is committed: the rows not yet in a group, then they count */
static void rc_sweep_columns_commit(rc_sweep_columns *c, const rc_sample_row *rows, size_t n) {
  const size_t tail = n % RC_SWEEP_GROUP;
  rc_sweep_columns_write(c, rows + (n - tail), c->n + (n - tail), tail);
  c->n += n > c->cap - c->n ? c->cap - c->n : n;
}

/* this thread's CPU time [s] */
static double rc_thread_cpu(void) {
  struct timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* rows of batch k */
static size_t rc_sweep_len(const rc_sweep *sw, uint64_t k) {
  uint64_t start = sw->base + k * sw->B, end = sw->rep->end;
  return start >= end ? 0 : (end - start < sw->B ? (size_t)(end - start) : sw->B);
}

/* the writer: commit the handed batches in order; a failure is kept and the
 * later batches are passed over (their slots still move on) */
static void *rc_writer_main(void *arg) {
  rc_sweep *sw = arg;
  /* while the first batch is computed: the ring and the columns faulted in
   * (the workers may be writing the ring's first rows: no byte changes) */
  rc_pages_populate(sw->rows, (size_t)sw->R * sw->B * sizeof *sw->rows);
  rc_sweep_columns *c = sw->cols;
  if (c) {
    rc_pages_populate(c->idx, c->cap * sizeof *c->idx);
    rc_pages_populate(c->outcome, c->cap * sizeof *c->outcome);
    for (int j = 0; j < c->n_inputs; j++) rc_pages_populate(c->input[j], c->cap * sizeof **c->input);
    for (int k = 0; k < RC_SWEEP_METRICS; k++)
      rc_pages_populate(c->metric[k], c->cap * sizeof **c->metric);
  }
  pthread_mutex_lock(&sw->lock);
  for (;;) {
    while (sw->committed == sw->handed && !sw->quit) pthread_cond_wait(&sw->cond, &sw->lock);
    if (sw->committed == sw->handed) break;
    const uint64_t k = sw->committed;
    const int s = (int)(k % (uint64_t)sw->R);
    const size_t n = sw->slot[s].n;
    rc_status st = sw->wst;
    pthread_mutex_unlock(&sw->lock);
    rc_diag diag = {{0}};
    double c0 = rc_thread_cpu();
    if (st == RC_OK)
      st = rc_store_append_each(sw->store, sw->rows + (size_t)s * sw->B, n,
                                sw->cols ? rc_sweep_column_put : NULL, sw->cols, &diag);
    if (st == RC_OK && sw->cols) rc_sweep_columns_commit(sw->cols, sw->rows + (size_t)s * sw->B, n);
    double c1 = rc_thread_cpu();
    pthread_mutex_lock(&sw->lock);
    sw->wcpu += c1 - c0;
    if (st != RC_OK && sw->wst == RC_OK) {
      sw->wst = st;
      sw->wdiag = diag;
      atomic_store(&sw->failed, true);
    }
    /* the slot takes the batch R on */
    sw->slot[s].ready = false;
    atomic_store(&sw->slot[s].rows, 0);
    atomic_store(&sw->slot[s].batch, k + (uint64_t)sw->R);
    sw->committed++;
    /* the test seam's SIGKILL: once the rows before raise_at are committed */
    if (sw->cfg->raise_signal == SIGKILL && st == RC_OK &&
        sw->base + sw->committed * sw->B >= sw->cfg->raise_at &&
        !atomic_exchange(&sw->raised, true))
      raise(SIGKILL);
    pthread_cond_broadcast(&sw->cond);
  }
  pthread_mutex_unlock(&sw->lock);
  return NULL;
}

/* batch `handed` to the writer (its first n rows), counted (under lock) */
static void rc_sweep_hand(rc_sweep *sw, size_t n) {
  const int s = (int)(sw->handed % (uint64_t)sw->R);
  const rc_sample_row *rows = sw->rows + (size_t)s * sw->B;
  if (sw->cfg->rows_seen) sw->cfg->rows_seen(sw->cfg->rows_user, rows, n);
  for (size_t j = 0; j < n; j++) {
    sw->rep->blockouts += rows[j].res.outcome == RC_OUTCOME_BLOCKOUT;
    sw->rep->failures += rc_outcome_is_failure(rows[j].res.outcome);
  }
  sw->slot[s].n = n;
  sw->slot[s].ready = false;
  sw->handed++;
  sw->added += n;
  sw->rep->done += n; /* committed once the writer is idle again */
  if (sw->ranks <= 1)
    rc_progress_show(&sw->pg, sw->rep->done - n, sw->rep->failures, sw->added, false);
  pthread_cond_broadcast(&sw->cond);
}

/* batch k is complete: it and the complete ones after it go to the writer in
 * order */
static void rc_sweep_ready(rc_sweep *sw, uint64_t k) {
  pthread_mutex_lock(&sw->lock);
  sw->slot[k % (uint64_t)sw->R].ready = true;
  for (;;) {
    const uint64_t h = sw->handed;
    const int s = (int)(h % (uint64_t)sw->R);
    if (h >= sw->n_batches || !sw->slot[s].ready || atomic_load(&sw->slot[s].batch) != h) break;
    rc_sweep_hand(sw, rc_sweep_len(sw, h));
  }
  pthread_mutex_unlock(&sw->lock);
}

/* the store of cfg: a new one, or the run to continue */
static rc_status rc_sweep_store(const rc_batch_config *cfg, rc_batch_report *rep,
                                rc_store **store, rc_diag *diag) {
  rc_run_meta meta;
  rc_sweep_meta(cfg, rep->first, rep->end, &meta);
  if (cfg->resume) return rc_store_resume(cfg->out_path, &meta, store, &rep->done_before, diag);
  return rc_store_create(cfg->out_path, &meta, store, diag);
}

static void rc_sweep_free(rc_sweep *sw) {
  rc_sweep_columns_free(sw->cols);
  free(sw->rows);
  free(sw->slot);
  free(sw);
}

/* the sweep's state before its store opens; NULL when there is no memory. The
 * ring holds the rows in flight of every thread's lanes twice over (a row may
 * finish long after the rows handed out after it) and three batches more: the
 * one the writer commits, and room to go on. Not more: the jobs computed
 * ahead of the commits are what a stop still waits for */
static rc_sweep *rc_sweep_new(const rc_batch_config *cfg, int ranks, rc_batch_report *rep) {
  rc_sweep *sw = calloc(1, sizeof *sw);
  if (!sw) return NULL;
  sw->cfg = cfg;
  sw->rep = rep;
  sw->ranks = ranks;
  sw->B = cfg->batch_size > 0 ? cfg->batch_size : RC_BATCH_SIZE_DEFAULT;
  const size_t threads = cfg->threads > 0 ? (size_t)cfg->threads : 1;
  const size_t window = 2 * threads * RC_LANES_W;
  sw->R = cfg->ring >= 2 ? cfg->ring : 3 + (int)((window + sw->B - 1) / sw->B);
  const size_t R = (size_t)sw->R;
  sw->rows = R <= SIZE_MAX / sizeof *sw->rows / sw->B ? malloc(R * sw->B * sizeof *sw->rows)
                                                        : NULL;
  sw->slot = calloc(R, sizeof *sw->slot);
  if (sw->rows && sw->slot) {
    for (size_t s = 0; s < R; s++) {
      atomic_init(&sw->slot[s].batch, (uint64_t)s);
      atomic_init(&sw->slot[s].rows, 0);
    }
    atomic_init(&sw->closed, UINT64_MAX);
    atomic_init(&sw->begun, 0);
    atomic_init(&sw->failed, false);
    sw->stop_at = UINT64_MAX;
    sw->timing = rc_timing_on();
    atomic_init(&sw->timed, 0);
    sw->serial = atomic_fetch_add(&rc_sweep_serial, 1) + 1;
    return sw;
  }
  rc_sweep_free(sw);
  return NULL;
}

rc_status rc_sweep_open(const rc_batch_config *cfg, int ranks, rc_sweep **out,
                        rc_batch_report *rep, rc_diag *diag) {
  rc_timing_mark("sweep: open");
  memset(rep, 0, sizeof *rep);
  *out = NULL;
  rc_sweep_range(cfg, &rep->first, &rep->end);
  /* the blocks from here on (ring, columns, the workers' lanes, the summary)
   * on 2 MB pages where the heap was set up for it */
  rc_pages_heap_huge();
  rc_sweep *sw = rc_sweep_new(cfg, ranks, rep);
  if (!sw)
    return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory for batches of %zu",
                        cfg->batch_size > 0 ? cfg->batch_size : (size_t)RC_BATCH_SIZE_DEFAULT);
  rc_status st = rc_sweep_store(cfg, rep, &sw->store, diag);
  rc_timing_mark("sweep: store %s", cfg->resume ? "resumed" : "created");
  if (st == RC_OK) {
    /* a new database: its rows kept as columns too, for the summary */
    if (rep->done_before == 0) sw->cols = rc_sweep_columns_new(cfg, rep->end - rep->first);
    sw->wst = RC_OK;
    pthread_mutex_init(&sw->lock, NULL);
    pthread_cond_init(&sw->cond, NULL);
    if (pthread_create(&sw->writer, NULL, rc_writer_main, sw) != 0) {
      st = rc_diag_fail(diag, RC_ERR_INTERNAL, "cannot start the writer thread");
      pthread_mutex_destroy(&sw->lock);
      pthread_cond_destroy(&sw->cond);
      rc_store_close(sw->store);
    }
  }
  if (st != RC_OK) {
    rc_sweep_free(sw);
    return st;
  }
  rep->done = rep->done_before;
  sw->base = rep->first + rep->done_before;
  sw->n_batches = sw->base < rep->end ? (rep->end - sw->base + sw->B - 1) / sw->B : 0;
  sw->pg = (rc_progress){.out = cfg->progress, .tty = cfg->progress_tty, .t0 = rc_clock(),
                         .what = cfg->progress_what ? cfg->progress_what : "samples",
                         .cmd = cfg->progress_what ? "cycle" : "batch",
                         .total = rep->end - rep->first, .done0 = rep->done_before};
  sw->pg.t_last = sw->pg.t0;
  *out = sw;
  return RC_OK;
}

uint64_t rc_sweep_next(const rc_sweep *sw) {
  return sw->base + (sw->seq > sw->added ? sw->seq : sw->added);
}

size_t rc_sweep_batch(const rc_sweep *sw) { return sw->B; }

bool rc_sweep_stopping(const rc_sweep *sw) { return sw->cfg->stop && *sw->cfg->stop; }

/* ---- the feeder in order ---- */

rc_sample_row *rc_sweep_rows(rc_sweep *sw, size_t *room) {
  const uint64_t k = sw->seq / sw->B;
  const int s = (int)(k % (uint64_t)sw->R);
  if (k < sw->n_batches) {
    /* the writer frees the slot (it still moves on after a failure) */
    pthread_mutex_lock(&sw->lock);
    while (atomic_load(&sw->slot[s].batch) != k) pthread_cond_wait(&sw->cond, &sw->lock);
    pthread_mutex_unlock(&sw->lock);
  }
  const size_t fill = (size_t)(sw->seq % sw->B);
  *room = sw->B - fill;
  return sw->rows + (size_t)s * sw->B + fill;
}

/* the writer's failure into diag (RC_OK: none) */
static rc_status rc_sweep_failure(rc_sweep *sw, rc_diag *diag) {
  if (!atomic_load(&sw->failed)) return RC_OK;
  pthread_mutex_lock(&sw->lock);
  rc_status st = sw->wst;
  *diag = sw->wdiag;
  pthread_mutex_unlock(&sw->lock);
  return st;
}

rc_status rc_sweep_add(rc_sweep *sw, size_t n, rc_diag *diag) {
  if (n == 0) return rc_sweep_failure(sw, diag);
  const uint64_t k = sw->seq / sw->B;
  sw->seq += n;
  const size_t have = atomic_fetch_add(&sw->slot[k % (uint64_t)sw->R].rows, n) + n;
  if (have == rc_sweep_len(sw, k)) rc_sweep_ready(sw, k);
  return rc_sweep_failure(sw, diag);
}

/* ---- the feeders out of order ---- */

void rc_sweep_limit(rc_sweep *sw, uint64_t end) { sw->stop_at = end; }

/* jobs from batch start i on are not started (the smallest such i wins) */
static void rc_sweep_close_from(rc_sweep *sw, uint64_t i) {
  uint64_t c = atomic_load(&sw->closed);
  while (i < c && !atomic_compare_exchange_weak(&sw->closed, &c, i)) {
  }
  /* a thread waiting with a job past it gives the job up */
  pthread_mutex_lock(&sw->lock);
  pthread_cond_broadcast(&sw->cond);
  pthread_mutex_unlock(&sw->lock);
}

rc_sweep_claim_result rc_sweep_claim(rc_sweep *sw, uint64_t i) {
  if (sw->timing) rc_sweep_time_claim(sw, i);
  if (i >= atomic_load_explicit(&sw->closed, memory_order_relaxed)) return RC_SWEEP_STOP;
  const uint64_t off = i - sw->base, k = off / sw->B;
  if (off % sw->B == 0 && sw->cfg->raise_signal && sw->cfg->raise_signal != SIGKILL &&
      i == sw->cfg->raise_at && !atomic_exchange(&sw->raised, true))
    raise(sw->cfg->raise_signal); /* a SIGTERM's handler has set the stop on return */
  /* a batch start claimed again after it waited for its place (a full ring: the
   * writer behind) is of a batch begun before the stop came */
  const bool again = off % sw->B == 0 && i + 1 <= atomic_load(&sw->begun);
  if (off % sw->B == 0 && (atomic_load(&sw->failed) ||
                           (!again && (rc_sweep_stopping(sw) || i >= sw->stop_at)))) {
    /* a stop starts no new batch: the ones begun finish */
    rc_sweep_close_from(sw, i);
    return RC_SWEEP_STOP;
  }
  if (off % sw->B == 0 && !again) {
    /* a max: feeders out of order may pass batch starts in any order */
    uint64_t b = atomic_load(&sw->begun);
    while (b < i + 1 && !atomic_compare_exchange_weak(&sw->begun, &b, i + 1)) {
    }
  }
  const _Atomic uint64_t *slot = &sw->slot[k % (uint64_t)sw->R].batch;
  return atomic_load_explicit(slot, memory_order_acquire) == k ? RC_SWEEP_GO : RC_SWEEP_WAIT;
}

bool rc_sweep_wait(rc_sweep *sw, uint64_t i) {
  const uint64_t k = (i - sw->base) / sw->B;
  const int s = (int)(k % (uint64_t)sw->R);
  /* a job at or past a stop's boundary is given up: its batch is never
   * complete, and the one its place holds may be one that never completes */
  pthread_mutex_lock(&sw->lock);
  while (atomic_load(&sw->slot[s].batch) != k && !atomic_load(&sw->failed) &&
         i < atomic_load(&sw->closed))
    pthread_cond_wait(&sw->cond, &sw->lock);
  pthread_mutex_unlock(&sw->lock);
  return !atomic_load(&sw->failed) && i < atomic_load(&sw->closed);
}

rc_sample_row *rc_sweep_slot(rc_sweep *sw, uint64_t i) {
  const uint64_t off = i - sw->base, k = off / sw->B;
  return sw->rows + (size_t)(k % (uint64_t)sw->R) * sw->B + (size_t)(off - k * sw->B);
}

void rc_sweep_put(rc_sweep *sw, uint64_t i) {
  if (sw->timing) rc_sweep_time_put(sw);
  const uint64_t k = (i - sw->base) / sw->B;
  const size_t have = atomic_fetch_add(&sw->slot[k % (uint64_t)sw->R].rows, 1) + 1;
  if (have == rc_sweep_len(sw, k)) rc_sweep_ready(sw, k);
}

/* ---- progress over ranks, the end ---- */

void rc_sweep_show_ranks(rc_sweep *sw, uint64_t computed) {
  rc_progress *pg = &sw->pg;
  double now = rc_clock();
  if (!pg->out || !rc_progress_due(pg, now)) return;
  const rc_batch_report *rep = sw->rep;
  uint64_t have = rep->done_before + (sw->seq > sw->added ? sw->seq : sw->added);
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
  busy += sw->wcpu; /* the SQLite inserts run on the writer thread */
  fprintf(out,
          "batch: %llu/%llu samples on %d ranks, %.1f s; rank 0 busy %.3f s CPU, %.2f us a row "
          "(saturates near %.0f rows/s)\n",
          (unsigned long long)rep->done, (unsigned long long)(rep->end - rep->first), sw->ranks,
          rep->wall, busy, rows ? 1e6 * busy / (double)rows : 0.0,
          busy > 0 ? (double)rows / busy : 0.0);
}

/* the writer done with every handed batch, then ended; its status */
static rc_status rc_sweep_writer_end(rc_sweep *sw, rc_diag *diag) {
  pthread_mutex_lock(&sw->lock);
  /* an in-order feeder's last, partial batch (its rows are a prefix whatever
   * else failed); a batch the out-of-order feeders left incomplete is dropped */
  const size_t fill = (size_t)(sw->seq % sw->B);
  if (fill > 0 && sw->handed == sw->seq / sw->B) rc_sweep_hand(sw, fill);
  while (sw->committed < sw->handed) pthread_cond_wait(&sw->cond, &sw->lock);
  sw->quit = true;
  pthread_cond_broadcast(&sw->cond);
  rc_status st = sw->wst;
  if (st != RC_OK) *diag = sw->wdiag;
  pthread_mutex_unlock(&sw->lock);
  pthread_join(sw->writer, NULL); /* joined: its cpu is final */
  pthread_mutex_destroy(&sw->lock);
  pthread_cond_destroy(&sw->cond);
  return st;
}

rc_status rc_sweep_close(rc_sweep *sw, rc_status st, double busy, rc_store **store_out,
                         rc_diag *diag) {
  rc_batch_report *rep = sw->rep;
  rc_diag wd;
  if (sw->timing) rc_sweep_time_report(sw, rc_clock());
  rc_status wst = rc_sweep_writer_end(sw, &wd);
  rc_timing_mark("sweep: the writer done (its CPU in the store's appends %.1f ms)",
                 1e3 * sw->wcpu);
  if (st == RC_OK && wst != RC_OK) {
    st = wst;
    *diag = wd;
  }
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
  rc_timing_mark("sweep: status \"%s\" stored", status);
  if (st == RC_OK && s2 != RC_OK) {
    st = s2;
    *diag = d2;
  }
  if (st == RC_OK || st == RC_ERR_IO) {
    *store_out = sw->store; /* the committed rows stay readable for a summary */
    rep->columns = sw->cols;
    sw->cols = NULL;
  } else {
    rc_store_close(sw->store);
  }
  rc_sweep_free(sw);
  return st;
}

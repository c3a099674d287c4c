/* rc_sweep.h - the one sweep driver: a run's metadata, the results database
 * (created or resumed), batched commits on a writer thread, progress and status.
 *
 * A sweep is a list of jobs j = 0 .. n-1, each a (sample id, model overlay)
 * pair: the overlay changes the nominal parameters, the sample id picks the
 * sensor-noise stream (seed, id). The driver does not compute: a feeder hands it
 * the rows of the list in index order and it commits them. Two feeders exist:
 *   - batch/rc_batch.c (rc_batch_run): one process, OpenMP threads keep their
 *     lanes full over the whole range and put each row in its place (the
 *     writer commits each batch once complete, in order);
 *   - batch/rc_mpi.c (rc_mpi_batch_run): rank 0 hands chunks to the ranks, puts
 *     the rows that come back in index order and gives them to the driver.
 * Which list a sweep runs is cfg->job:
 *   - NULL: the plan's samples (mc, lhs, sobol, stratified, and the Saltelli
 *     designs of batch/rc_sobol_study.h): job i is point i of the sampler over
 *     the spread, sample id i;
 *   - a rc_sweep_job_fn: any other list, such as the events of a drive cycle
 *     (batch/rc_cycle_study.h: rc_cycle_job) or the levels of a subset
 *     simulation; its run metadata's inputs and keep mode are the caller's.
 * The same job function runs outside a sweep, without a database, through
 * rc_batch_eval (batch/rc_batch.h).
 *
 * Use: rc_sweep_open, then while rc_sweep_next(sw) < rep->end and not
 * rc_sweep_stopping(sw): write the next rows at rc_sweep_rows(sw, &room) and
 * rc_sweep_add them; finally rc_sweep_close (always, whatever failed).
 * Or, from any number of threads at once, rows in any order: take job i
 * (from rc_sweep_next(sw) on, each once) if rc_sweep_claim says so, write its
 * row at rc_sweep_slot and rc_sweep_put it. The rows are committed in index
 * order, a batch of them a transaction, as soon as a batch is complete, so the
 * threads never wait for a batch's last row or for a commit. */
#ifndef RC_SWEEP_H
#define RC_SWEEP_H

#include <signal.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "batch/rc_sampler.h"
#include "core/rc_lanes.h"
#include "core/rc_sim.h"
#include "params/rc_spread.h"
#include "results/rc_store.h"

/* job j of a list: put its parameters into p (the worker's copy of the nominal:
 * whatever an earlier job changed is still there, so a job sets every key that
 * any job changes), its sensor-noise stream index into *sample (preset to j) and
 * what the row should record into row->input; false when the job is not to be
 * simulated (recorded INVALID). Called on the worker's thread. */
typedef bool (*rc_sweep_job_fn)(void *user, uint64_t j, rc_params *p, uint64_t *sample,
                                rc_sample_row *row);

/* the metric columns of a row (RC_RESULT_METRICS) */
#define RC_SWEEP_METRIC_(name, unit, help) +1
enum { RC_SWEEP_METRICS = 0 RC_RESULT_METRICS(RC_SWEEP_METRIC_) };
#undef RC_SWEEP_METRIC_

/* a sweep's committed rows as columns, in index order, each value as the store
 * reads it back (NaN for NULL; +0 for -0, which SQLite keeps as the integer 0):
 * what the summary would read from the database, without the scan
 * (rc_summary_build_from). Kept by the writer thread after each commit */
typedef struct rc_sweep_columns {
  size_t n;                                 /* rows committed (from the shard's first) */
  size_t cap;                               /* rows the columns hold */
  int n_inputs;
  const char *input_key[RC_SPREAD_MAX];     /* the spread's paths */
  double *idx;                              /* sample index */
  rc_outcome *outcome;
  double *input[RC_SPREAD_MAX];             /* documented units, as stored */
  double *metric[RC_SWEEP_METRICS];         /* SI, RC_RESULT_METRICS order */
} rc_sweep_columns;

/* the columns are kept only up to this many bytes (the summary reads as much
 * in one scan) */
#define RC_SWEEP_COLUMNS_BYTES ((size_t)64 << 20)

/* free the columns (NULL: nothing); the ones moved out are NULL already */
void rc_sweep_columns_free(rc_sweep_columns *c);

/* columns names[0 .. k) ("idx", a metric or an input key) and the outcomes
 * (when outcomes is not NULL) as rc_store_read_columns gives them, moved out
 * of c (the caller frees them) with *n its rows; false, nothing moved, when c
 * is NULL or does not hold them all */
bool rc_sweep_columns_take(rc_sweep_columns *c, const char *const *names, int k, double **values,
                           rc_outcome **outcomes, size_t *n);

/* a sweep (`railcal batch`, `railcal cycle`, and every caller of rc_batch_run) */
typedef struct rc_batch_config {
  const rc_param_set *set;      /* nominal parameters */
  const rc_spread_set *spread;
  rc_plan plan;
  uint64_t seed;
  uint64_t n;                   /* jobs of the whole sweep */
  int shard_k, shard_n;         /* this process runs shard k of K (1-based) */
  uint64_t shard_unit;          /* the shards split whole units of this many jobs (0, 1:
                                 * single jobs; a drive cycle: the events of a vehicle) */
  int threads;                  /* OpenMP threads (>= 1) */
  rc_engine engine;             /* lanes (default, 0) or scalar */
  size_t batch_size;            /* rows per transaction (0: RC_BATCH_SIZE_DEFAULT) */
  int ring;                     /* batches held at once, being filled or waiting for
                                   the writer (0: every thread's lanes twice over
                                   and 3 batches; else >= 2) */
  const char *out_path;         /* results database */
  bool resume;                  /* continue the database's run */
  rc_keep_mode keep;            /* every row (default) or the failures and the tally */
  unsigned failure_set;         /* --failures: the margin's failure outcomes (0: all);
                                   a line of the params dump (compared on resume) */
  int strata;                   /* plan stratified: strata (0: the sampler's default) */
  const uint64_t *strata_n;     /* their samples (NULL: proportional); with strata,
                                   a line of the params dump */
  rc_sweep_job_fn job;          /* the list: NULL, the plan's samples; else its jobs,
                                 * with meta's inputs and keep mode as the caller set them */
  void *job_user;
  /* rows_seen(rows_user, rows, n): each row of this call, in index order, as it is
   * handed to the writer (NULL: none); a drive-cycle study's running tallies */
  void (*rows_seen)(void *user, const rc_sample_row *rows, size_t n);
  void *rows_user;
  rc_run_meta meta;             /* provenance; plan/seed/n/shard/inputs are filled in */
  volatile sig_atomic_t *stop;  /* set asynchronously to stop after the batch in flight */
  int raise_signal;             /* a test seam (RAILCAL_TEST_SIGNAL, docs/testing.md): this
                                 * signal raised once on the process as job raise_at, the
                                 * first of a batch, is claimed; SIGKILL once the jobs
                                 * before raise_at are committed (0: none) */
  uint64_t raise_at;
  FILE *progress;               /* progress line (NULL: none) */
  const char *progress_what;    /* "events" (a drive cycle); NULL: "batch: ... samples" */
  bool progress_tty;            /* redraw one line (terminal) or a line every few seconds */
  bool keep_columns;            /* keep the committed rows as columns (rep->columns) for
                                   the summary: the plan's samples, --keep all, a new
                                   database, within RC_SWEEP_COLUMNS_BYTES; else none */
} rc_batch_config;

typedef struct rc_batch_report {
  uint64_t first, end;          /* this shard's jobs [first, end) */
  uint64_t done_before;         /* committed before this call (resume) */
  uint64_t done;                /* committed after this call */
  uint64_t blockouts;           /* BLOCKOUT rows computed in this call */
  uint64_t failures;            /* rows that did not engage (rc_outcome_is_failure) */
  double wall;                  /* seconds spent in this call */
  bool interrupted;             /* stopped before the end */
  rc_sweep_columns *columns;    /* cfg->keep_columns: the committed rows (NULL: not
                                   kept); the caller frees them (rc_sweep_columns_free) */
} rc_batch_report;

/* samples per database transaction when --batch-size is not given (and as text,
 * for the usage lines) */
#define RC_BATCH_SIZE_DEFAULT 2048
#define RC_BATCH_SIZE_DEFAULT_TEXT RC_SWEEP_TEXT_(RC_BATCH_SIZE_DEFAULT)
#define RC_SWEEP_TEXT_(x) RC_SWEEP_TEXT__(x)
#define RC_SWEEP_TEXT__(x) #x

/* the most samples a sweep can index: 2^62 (the Latin hypercube's Feistel
 * permutation runs over the smallest power of four >= N in 64 bits; the sample
 * index is an SQLite int64); sobol allows fewer (2^30) */
#define RC_BATCH_MAX_SAMPLES (UINT64_C(1) << 62)

/* a monotonic clock [s], for wall times and progress lines */
double rc_clock(void);

/* a duration [s] as a progress line shows it: "42s", "3m07s", "2h05m" ("?" when
 * negative or not finite) */
void rc_duration(double s, char *buf, size_t size);

/* the progress line of a sweep, and of a long read (railcal export, merge): on a
 * terminal (tty) one line redrawn at most every 0.25 s, otherwise a line every
 * 10 s; the last line (final) always */
typedef struct rc_progress {
  FILE *out;         /* NULL: no line */
  const char *what;  /* "samples" or the config's word */
  const char *cmd;   /* "batch", "cycle", "export", "merge" */
  bool tty;
  double t0, t_last; /* the start and the last line [s, rc_clock] */
  uint64_t total, done0;
} rc_progress;

/* a read's line: "export: done/total what (pct)  rate what/s  ETA t" (final:
 * "elapsed t" and a newline) */
void rc_progress_rows(rc_progress *pg, uint64_t done, bool final);

/* this shard's jobs of a sweep of n: [floor((k-1) n / K), floor(k n / K)),
 * exact for any n */
void rc_shard_range(uint64_t n, int k, int K, uint64_t *first, uint64_t *end);
/* cfg's shard of its jobs: rc_shard_range over the units of cfg->shard_unit jobs */
void rc_sweep_range(const rc_batch_config *cfg, uint64_t *first, uint64_t *end);

/* ---- where a command's wall time goes (a debug seam) ---- */

/* RAILCAL_TIMING=1 in the environment (docs/performance.md): each
 * rc_timing_mark(what) prints "timing: <ms since the first mark> ms  <what>" on
 * stderr, and a sweep prints each worker thread's busy and idle time at its end;
 * otherwise nothing is printed or measured */
bool rc_timing_on(void);
void rc_timing_mark(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

/* ---- the run's metadata ---- */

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

/* the run row a sweep of cfg writes: cfg->meta with the seed, plan, N, shard and
 * its range [first, end); for the plan's samples also the keep mode with the
 * tally's input bin edges (a uniform or truncated normal input's bounds, a
 * normal or lognormal input's quantiles at Phi(-4) and Phi(4)) */
void rc_sweep_meta(const rc_batch_config *cfg, uint64_t first, uint64_t end, rc_run_meta *meta);

/* ---- the driver ---- */

typedef struct rc_sweep rc_sweep;

/* start a sweep of cfg on `ranks` ranks (1: one process): rep zeroed and its
 * range, the database created (or resumed: rep->done_before), the writer thread
 * started. On failure nothing is left open (*out NULL) */
rc_status rc_sweep_open(const rc_batch_config *cfg, int ranks, rc_sweep **out,
                        rc_batch_report *rep, rc_diag *diag);

/* the next job whose row the driver expects */
uint64_t rc_sweep_next(const rc_sweep *sw);

/* rows per batch (cfg->batch_size or the default) */
size_t rc_sweep_batch(const rc_sweep *sw);

/* a stop was asked for (cfg->stop) */
bool rc_sweep_stopping(const rc_sweep *sw);

/* where the next rows go; *room: how many fit before the batch is full */
rc_sample_row *rc_sweep_rows(rc_sweep *sw, size_t *room);

/* the n rows written at rc_sweep_rows are the next jobs of the list: counted,
 * and a full batch handed to the writer (rc_sweep_rows waits while the ring of
 * batches is full of uncommitted ones). A failed commit is returned (with its
 * diag) and stops the sweep */
rc_status rc_sweep_add(rc_sweep *sw, size_t n, rc_diag *diag);

/* ---- rows from many threads, in any order ---- */

/* what a thread may do with job i */
typedef enum rc_sweep_claim_result {
  RC_SWEEP_GO,    /* compute it: its row's place is free */
  RC_SWEEP_WAIT,  /* its place still holds a batch the writer has not committed:
                     rc_sweep_wait (with no rows of its own in flight), then claim again */
  RC_SWEEP_STOP   /* start no more jobs: a stop (cfg->stop, the limit, a failed
                     commit) came at a batch boundary; the batches begun finish */
} rc_sweep_claim_result;

/* job i (i >= rc_sweep_next at open, below rep->end; handed out once each, in
 * increasing order across threads, as an atomic counter does). A stop is
 * applied at the first job of a batch, so everything committed is whole batches
 * and the jobs after the stop's batch boundary are not computed */
rc_sweep_claim_result rc_sweep_claim(rc_sweep *sw, uint64_t i);

/* wait until job i's place is free; false when a commit failed (stop) */
bool rc_sweep_wait(rc_sweep *sw, uint64_t i);

/* where job i's row goes (after RC_SWEEP_GO), and: its row is written there */
rc_sample_row *rc_sweep_slot(rc_sweep *sw, uint64_t i);
void rc_sweep_put(rc_sweep *sw, uint64_t i);

/* no batch that starts at job `end` or later is started (rc_batch_run_part's
 * test seam) */
void rc_sweep_limit(rc_sweep *sw, uint64_t end);

/* the progress line of a sweep over ranks (ranks > 1), at most every few seconds:
 * the rows in order so far and the rate of the `computed` rows received */
void rc_sweep_show_ranks(rc_sweep *sw, uint64_t computed);

/* end the sweep: the last rows committed, the writer stopped, rep->done the
 * committed count, the final progress line (with ranks > 1: rank 0's `busy` CPU
 * seconds in its MPI loop, to which the writer thread's are added), the run's
 * status ("done", "interrupted" or "failed" when st or a commit failed).
 * Returns st or the first failure (diag: a commit's when st was RC_OK); the
 * store goes into *store (for the summary) when the result is RC_OK or
 * RC_ERR_IO, otherwise it is closed. sw is freed */
rc_status rc_sweep_close(rc_sweep *sw, rc_status st, double busy, rc_store **store,
                         rc_diag *diag);

#endif

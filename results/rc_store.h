/* rc_store.h - the results database of a sweep: one SQLite file per run (or shard).
 *
 * Tables:
 *   run      one row: railcal version and build flags, parameter file name and
 *            text, the effective parameters (`params dump`), the overrides, seed,
 *            plan, N, shard k/K and its sample range [first, end), start and end
 *            time, status (running | interrupted | done | failed), the sensor
 *            noise controller.sigma_x [m] (for the reproduction commands), the
 *            study's fingerprint (results/rc_merge.h)
 *   inputs   one row per sampled input j: key path, distribution, unit
 *   samples  one row per sample: idx, one column per input named by its key
 *            ("scenario.z", documented unit), outcome (text), one column per
 *            metric of RC_RESULT_METRICS (SI; NULL where undefined)
 *   summary  the statistics of the run as rows (section, name, stat, value, text)
 *
 * A run made with --keep failures (run.keep = 'failures') stores in samples only
 * the samples that did not succeed (every outcome but ENGAGED and NEUTRAL) and
 * keeps the mergeable summary of every committed sample (results/rc_tally.h):
 *   done          committed sample ranges [first, end) (one row for a run)
 *   tally_input   each input's bin edges lo, hi
 *   tally_outcome outcome, n
 *   tally_metric  metric, n, min, max, sum, sum2 (exact sums as 68 little-endian
 *                 int64 limbs of 32 bits, value = sum limb[i] 2^(32 i - 1088))
 *   tally_hist    metric, bin, lo, hi, n (nonzero bins only)
 *   tally_bin     input, bin, outcome, n (nonzero only)
 * The rows and the tally of a batch are written in one transaction.
 *
 * The database is in WAL mode; rc_store_append writes a batch of rows in one
 * transaction, so a crash or kill loses at most the batch being written and the
 * database stays intact. Samples are appended in index order, so the committed
 * samples of a run are always a prefix of its range: resuming continues after it. */
#ifndef RC_STORE_H
#define RC_STORE_H

#include <signal.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "core/rc_sim.h"
#include "core/rc_status.h"
#include "params/rc_params.h"
#include "params/rc_spread.h"
#include "results/rc_tally.h"

/* a store is used by one thread at a time (its connection has no mutex of
 * its own): a sweep hands it to its writer thread and back after the join */
typedef struct rc_store rc_store;

/* what a sweep stores of its samples */
typedef enum rc_keep_mode {
  RC_KEEP_ALL,       /* every sample's row */
  RC_KEEP_FAILURES   /* rows of the samples that did not succeed, and the tally */
} rc_keep_mode;

/* "all" | "failures" */
const char *rc_keep_name(rc_keep_mode k);
/* the mode of a name, or -1 */
int rc_keep_lookup(const char *name);
/* a sample's row is stored with --keep failures: every outcome but ENGAGED and
 * NEUTRAL (the success of a neutral command) */
bool rc_keep_stored(rc_outcome o);

/* what a run is: everything resume compares, plus provenance */
typedef struct rc_run_meta {
  const char *version;        /* railcal version */
  const char *build_flags;    /* compiler flags */
  const char *param_file;     /* path as given on the command line */
  const char *param_text;     /* the file's text */
  const char *params_dump;    /* effective parameters: compared on resume */
  const char *overrides;      /* --set assignments, one per line */
  uint64_t seed;              /* compared on resume */
  const char *plan;           /* "mc" | "lhs" | "sobol": compared on resume */
  uint64_t n_samples;         /* N of the whole sweep: compared on resume */
  int shard_k, shard_n;       /* shard k of K, 1-based: compared on resume */
  uint64_t first, end;        /* this shard's samples [first, end) */
  int n_inputs;               /* sampled inputs: compared on resume */
  const char *input_key[RC_SPREAD_MAX];   /* "clutch_drag.mu_cd" */
  const char *input_dist[RC_SPREAD_MAX];  /* "±20%" as written */
  const char *input_unit[RC_SPREAD_MAX];  /* documented unit */
  double sigma_x;             /* the nominal sensor noise, controller.sigma_x [m] */
  rc_keep_mode keep;               /* compared on resume; part of the fingerprint */
  double bin_lo[RC_SPREAD_MAX], bin_hi[RC_SPREAD_MAX];  /* the tally's input bin edges
                                                           (RC_KEEP_FAILURES) */
} rc_run_meta;

/* one sample's row */
typedef struct rc_sample_row {
  uint64_t index;                 /* sample index in the whole sweep */
  double input[RC_SPREAD_MAX];    /* sampled inputs, documented units */
  rc_result res;                  /* outcome and metrics (SI) */
} rc_sample_row;

/* one statistic of the summary table */
typedef struct rc_summary_row {
  const char *section;  /* "samples", "outcome", "blockout_rate", "metric", "input_bin" (z too: "scenario.z[b]"), "spearman", "worst" */
  const char *name;     /* outcome name, metric name, bin label, input key, ... */
  const char *stat;     /* "count", "rate", "lo95", "hi95", "mean", "p95", "rho", "command", ... */
  double value;         /* NaN when the row carries text only */
  const char *text;     /* NULL or a text value (a reproduction command line, say) */
} rc_summary_row;

/* create a new results database; an existing file is an error (RC_ERR_IO with a
 * hint to use --resume or another --out), never overwritten */
rc_status rc_store_create(const char *path, const rc_run_meta *meta, rc_store **out,
                          rc_diag *diag);

/* a database to resume is there: else RC_ERR_IO "cannot resume PATH: there is
 * no such file, so nothing was started; the same command without --resume
 * starts it" */
rc_status rc_store_resume_exists(const char *path, rc_diag *diag);

/* open an existing database to continue its run: refuses (RC_ERR_VALUE, saying
 * what differs) unless params_dump, seed, plan, n_samples, shard and inputs equal
 * meta's; *n_done = committed samples (a prefix of [first, end)); status -> running */
rc_status rc_store_resume(const char *path, const rc_run_meta *meta, rc_store **out,
                          uint64_t *n_done, rc_diag *diag);

/* append rows (in index order, continuing the prefix) in one transaction; rows
 * that do not continue the prefix are refused with RC_ERR_INTERNAL before anything
 * is written; a full disk or any write error rolls the transaction back and
 * returns RC_ERR_IO with a clear message ("disk full while writing results to
 * PATH: ...") */
rc_status rc_store_append(rc_store *s, const rc_sample_row *rows, size_t n, rc_diag *diag);

/* what rc_store_append_each calls for row i of a batch while it writes it */
typedef void (*rc_store_put_fn)(void *user, const rc_sample_row *row, size_t i);
/* rc_store_append, calling each(user, &rows[i], i) for every row of the batch
 * while the row is being written (so that a caller copying the rows reads each
 * once, while it is in the cache). each is called before the commit: of a
 * batch that fails to be written (a full disk) the rows before the failure
 * have been passed to it; a batch refused as out of order is not */
rc_status rc_store_append_each(rc_store *s, const rc_sample_row *rows, size_t n,
                               rc_store_put_fn each, void *user, rc_diag *diag);

/* set the run's status ("running", "interrupted", "done", "failed") and end time */
rc_status rc_store_set_status(rc_store *s, const char *status, rc_diag *diag);

/* replace the summary table with these rows, in one transaction */
rc_status rc_store_put_summary(rc_store *s, const rc_summary_row *rows, size_t n,
                               rc_diag *diag);

/* every committed sample's value of a column ("idx", an input key, a metric), in
 * index order, NaN for NULL; *values is malloc'ed, the caller frees it */
rc_status rc_store_read_column(rc_store *s, const char *column, double **values, size_t *n,
                               rc_diag *diag);

/* columns[0 .. k) (as rc_store_read_column) and, when outcomes is not NULL, the
 * outcomes, all in one scan of the samples: values[c] malloc'ed, *n rows each
 * (on failure every array is NULL) */
rc_status rc_store_read_columns(rc_store *s, const char *const *columns, int k, double **values,
                                rc_outcome **outcomes, size_t *n, rc_diag *diag);

/* every committed sample's outcome, in index order (malloc'ed) */
rc_status rc_store_read_outcomes(rc_store *s, rc_outcome **outcomes, size_t *n, rc_diag *diag);

/* the number of committed samples (stored or not) */
rc_status rc_store_count(rc_store *s, uint64_t *n, rc_diag *diag);

/* whether the committed samples are [first, first + n) (none: true), so that
 * --resume continues the run; false for a --partial merge with a range missing
 * before its last sample (then only the missing shards and a merge complete it) */
rc_status rc_store_is_prefix(rc_store *s, int64_t first, bool *prefix, rc_diag *diag);

/* the store's keep mode */
rc_keep_mode rc_store_keep(const rc_store *s);

/* the tally of the committed samples of a --keep failures store (read once, then
 * kept; owned by the store); RC_ERR_VALUE for a --keep all store */
rc_status rc_store_tally(rc_store *s, const rc_tally **t, rc_diag *diag);

/* close (checkpointing the WAL); NULL is allowed */
void rc_store_close(rc_store *s);

/* write a table of a results database as CSV to out. "samples": header idx, the
 * input keys, outcome, the metrics; one row per sample in index order; numbers
 * with %.17g, NULL as an empty field; no run ids or times, so that two sweeps'
 * exports compare with diff and shard exports concatenate (without their headers)
 * to the one-process export. "summary": section,name,stat,value,text. Any other
 * table of the file (the tune_ tables of a tuning database, which has no
 * application id) as stored, in row order; a table the file does not hold is
 * RC_ERR_VALUE naming the tables it has; blobs (the tally's exact sums) as hex.
 * NULL table: "samples", and a file without one is RC_ERR_VALUE asking for a
 * table by name (naming its tables). A --keep failures database exports its stored rows. */
rc_status rc_store_export_csv(const char *path, const char *table, bool header, FILE *out,
                              rc_diag *diag);

/* the progress of a long read (export, merge): done of total rows, called every
 * few thousand rows and once at the end (the caller draws the line) */
typedef void (*rc_rows_fn)(void *user, uint64_t done, uint64_t total);

/* rc_store_export_csv calling fn (NULL: none) as its rows are written; total is
 * the table's row count when the export began. stop (NULL: none; a Ctrl-C flag)
 * is read before each row: once it is set the export ends there, RC_OK with
 * only the rows before it written (the caller, who owns the flag, knows) */
rc_status rc_store_export_csv_each(const char *path, const char *table, bool header, FILE *out,
                                   rc_rows_fn fn, void *user,
                                   const volatile sig_atomic_t *stop, rc_diag *diag);

/* ---- Sobol indices of a saltelli sweep (batch/rc_sobol_study.h) ---- */

/* one row of the sobol_indices table: a metric's row (kind "metric": n, used,
 * mean, variance and the sum of its S_i in S, S_lo, S_hi) or an input's indices
 * (kind "index") */
typedef struct rc_sobol_row {
  const char *metric, *unit, *kind, *input, *spread;
  int64_t n, used;             /* row tuples of the design, those with finite values */
  double mean, variance;       /* metric unit, its square (metric rows) */
  double S, S_lo, S_hi, ST, ST_lo, ST_hi;
  const char *warning;         /* NULL or the warnings, comma-separated */
} rc_sobol_row;

/* replace the sobol_indices table (created when missing) with these rows, in
 * one transaction. A saltelli run's database also has two views of its samples
 * (made with the schema): sobol_design (block_index 0 A, 1 B, 2 + k E_k; block
 * "A", "B", "E1" ..; row; then every samples column, in idx order: the layout
 * of OpenTURNS' SobolIndicesExperiment) and sobol_salib (the same, in SALib's
 * order: per row A, E1 .. Ed, B) */
rc_status rc_store_put_sobol(rc_store *s, const rc_sobol_row *rows, size_t n, rc_diag *diag);

/* for tests: limit the database to max_pages pages (PRAGMA max_page_count, this
 * connection only; SQLite keeps it at least the current size), so that appends
 * meet a "full disk" */
rc_status rc_store_set_max_pages(rc_store *s, int max_pages);

/* ---- reading a database: reports (additions for report/rc_report) ---- */

/* open an existing database to read only (PRAGMA query_only: nothing is ever
 * written, and closing leaves the WAL to a writer that may still be running).
 * It must be a railcal results database, or with foreign_ok any SQLite file
 * without an application id (a tuning database, say: check its tables with
 * rc_store_has_table). The inputs come from its inputs table (none when it has
 * none); rc_store_read_column, _read_outcomes, _count and the functions below
 * work on it, rc_store_append and the other writers are refused. Read permission
 * is enough: a file the caller may not write, or in a directory it may not write,
 * is opened without making any file beside it (rc_store_open.c says how). */
rc_status rc_store_open_read(const char *path, bool foreign_ok, rc_store **out, rc_diag *diag);

/* open an existing database like rc_store_open_read, but to write its summary
 * and status (railcal merge); appending is refused */
rc_status rc_store_open_write(const char *path, rc_store **out, rc_diag *diag);

/* the database has a table of this name */
bool rc_store_has_table(rc_store *s, const char *table);

/* the run row and the inputs (strings malloc'ed, NULL for SQL NULL; free with
 * rc_run_info_free) */
typedef struct rc_run_info {
  char *version, *build_flags, *param_file, *param_text, *params_dump, *overrides;
  char *seed;                     /* decimal text: all 64 bits */
  char *plan;
  int64_t n_samples;              /* N of the whole sweep */
  int shard_k, shard_n;
  int64_t first, end;             /* this shard's range */
  char *start_time, *end_time;    /* ISO 8601 UTC */
  char *status;                   /* running | interrupted | done | failed */
  double sigma_x;                 /* sensor noise [m]; NaN when the file does not say */
  int n_inputs;
  char *input_key[RC_SPREAD_MAX], *input_dist[RC_SPREAD_MAX], *input_unit[RC_SPREAD_MAX];
} rc_run_info;

/* read the run row (RC_ERR_IO when the database holds no run) and its inputs */
rc_status rc_store_read_run(rc_store *s, rc_run_info *info, rc_diag *diag);
void rc_run_info_free(rc_run_info *info);

/* one value of a query's result row: NULL, a number or a text (integers and
 * reals give num and their text; a text gives num = NaN unless it is numeric) */
typedef struct rc_store_value {
  bool null;
  double num;
  const char *text;   /* valid during the callback only */
} rc_store_value;

/* called per result row; a non-zero return stops the query early */
typedef int (*rc_store_row_fn)(void *user, int n, const char *const *names,
                               const rc_store_value *v);

/* run one read-only statement (a SELECT or PRAGMA; anything that would write is
 * refused with RC_ERR_INTERNAL) with the numbers args[0 .. n_args) bound to ?1..,
 * streaming each result row to fn: memory stays bounded whatever the table's size */
rc_status rc_store_query(rc_store *s, const char *sql, const double *args, int n_args,
                         rc_store_row_fn fn, void *user, rc_diag *diag);

/* every row of the summary table in stored order (value NaN for NULL); a non-zero
 * return of fn stops early. A database without a summary table has no rows. */
typedef int (*rc_summary_fn)(void *user, const rc_summary_row *row);
rc_status rc_store_read_summary(rc_store *s, rc_summary_fn fn, void *user, rc_diag *diag);

/* ---- the study fingerprint (kept in the run row; railcal merge compares it) ---- */

/* 16 hex digits and the NUL */
#define RC_FINGERPRINT_SIZE 17

/* the fingerprint of a study from its fields (seed as decimal text) */
void rc_fingerprint(const char *params_dump, const char *seed, const char *plan, uint64_t n,
                    int n_inputs, const char *const *keys, const char *const *dists,
                    char out[RC_FINGERPRINT_SIZE]);

/* a fingerprint of the study with this keep mode (all: unchanged) */
void rc_fingerprint_keep(char fp[RC_FINGERPRINT_SIZE], rc_keep_mode keep);

/* the fingerprint of the study of a run's metadata (with its keep mode) */
void rc_run_fingerprint(const rc_run_meta *m, char out[RC_FINGERPRINT_SIZE]);

#endif

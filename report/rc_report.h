/* rc_report.h - what a calibration engineer hands on: the block-out statistics
 * report of a sweep (and of a tuning run) as one HTML page with its plots, and
 * the trace plots of single engagements (thesis Figures 53-69).
 *
 * Everything is computed from the results database with bounded memory: SQL
 * aggregation plus one streaming pass over the samples, so a 10^7-sample sweep
 * reports like a small one. Every statistic (exact quantiles, Spearman
 * correlations, the worst samples and their reproduction commands) comes from
 * the one statistics engine, batch/rc_summary: the stored summary table when it
 * matches the committed samples, otherwise a summary built afresh over them with
 * rc_summary_build (the page says so).
 *
 * Plots are drawn with gnuplot (report/rc_plot.h): every plot is NAME.png,
 * NAME.svg, NAME.dat and NAME.gp in the output directory. */
#ifndef RC_REPORT_H
#define RC_REPORT_H

#include <limits.h>
#include <signal.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "core/rc_status.h"
#include "params/rc_params.h"
#include "report/rc_plot.h"

/* choices of a report; zero values take the defaults */
typedef struct rc_report_opts {
  const char *title; /* page title (default: "Preselection report: <parameter file>") */
  int z_bins;        /* bins over z (default: N/50, from 5 to 48) */
  int input_bins;    /* bins over each other input (default: the summary's 10) */
  long max_points;   /* points of the scatter plot at most (default 20000) */
  const char *exe;   /* the executable in reproduction commands ("railcal") */
  /* the progress of the reads of the samples (an rc_rows_fn of results/rc_store.h:
   * rows read of total, both passes over them counted; NULL: none), called every
   * few thousand rows and once at the end */
  void (*progress)(void *user, uint64_t done, uint64_t total);
  void *progress_user;
  /* set by Ctrl-C or kill (NULL: never): the report stops at its next stage (the
   * reads, each group of plots, the page) and DIR is left as it was */
  const volatile sig_atomic_t *stop;
} rc_report_opts;

/* what a report found and wrote */
typedef struct rc_report_result {
  char html[PATH_MAX + 16]; /* DIR/report.html */
  rc_plot_list plots;
  bool has_sweep;                  /* the database holds a sweep with samples */
  bool has_tune;                   /* ... and/or a tuning run */
  bool has_rare;                   /* a subset simulation (railcal rare) */
  bool summary_used;               /* the stored summary table matched the samples */
  bool summary_fresh;              /* ... it did not: a summary was built afresh */
  bool has_cycle;                  /* a drive-cycle study (railcal cycle) */
  char status[16];                 /* the sweep's run status: done, interrupted, running, failed */
  long planned;                    /* the samples (runs) the sweep was to run */
  long committed;                  /* ... and has committed */
  bool prefix;                     /* ... as a prefix of its range (--resume continues it) */
  long n;                          /* committed samples */
  const char *rate_of;             /* NULL, or the rows the rates are of (a saltelli
                                      design: "base samples (rows of A and B)", n of them) */
  long failures;                   /* samples that did not engage (rc_outcome_is_failure) */
  double failure_rate;             /* failures / simulated samples (NaN without samples) */
  double failure_lo, failure_hi;   /* its 95 % Wilson interval */
  /* a stratified sweep's estimates (strata > 0), [0] failure, [1] block-out; with
   * a Neyman allocation (neyman) the rates above are no estimate */
  int strata;
  bool neyman;
  double strat_rate[2], strat_lo[2], strat_hi[2];
  long blockouts;                  /* BLOCKOUT samples */
  double blockout_rate;            /* blockouts / n (NaN without samples) */
  double blockout_lo, blockout_hi; /* its 95 % Wilson interval */
  /* the block-outs with t_stall 0 (never stalled: still indexing when t_max
   * struck) among the unstalled_of block-outs of every committed sample (a
   * saltelli design's every row, not only its base rows) */
  long unstalled, unstalled_of;
  /* "Where in z": the chi-square p of one failure rate over the z bins (NaN
   * without z or failures) and the highlighted window (NaN when z does not
   * matter, p >= 0.01), in z's documented unit (mm) */
  double z_p, z_lo, z_hi;
} rc_report_result;

/* write dir/report.html and its plots from the results database db (a sweep, a
 * tuning run or both). Errors: RC_ERR_IO for a missing, unreadable or foreign
 * file or an unwritable dir, RC_ERR_VALUE for a database with neither a sweep nor
 * a tuning run, RC_ERR_INTERNAL when gnuplot is missing (RC_GNUPLOT_MISSING) or
 * fails (its stderr in the message). The page and plots are written into a
 * directory of their own in dir (.report-XXXXXX) and moved into dir once all are
 * whole: a failed or stopped report (opts->stop set before then) leaves dir as it
 * was, an earlier report in it untouched (RC_ERR_IO, "interrupted: ..." when
 * stopped). */
rc_status rc_report_write(const char *db, const char *dir, const rc_report_opts *opts,
                          rc_report_result *res, rc_diag *diag);

/* a rate (0..1) as every command prints it (results/rc_percent.h, docs/batch.md
 * "How rates are printed"): "38.8 %", "0.0123 %", "0 %", "3.00e-7 %" */
void rc_report_format_rate(double rate, char *buf, size_t size);

/* the bounds of a rate's interval the same way, at the rate's decimal place, each
 * with its " %" ("0.0484 %", "0.1012 %"): lo_buf and hi_buf of size bytes */
void rc_report_format_ci(double rate, double lo, double hi, char *lo_buf, char *hi_buf,
                         size_t size);

#endif

/* rc_report_data.h - the numbers of a sweep's report page: loading them from the
 * results database (report/rc_report_data.c), drawing them (report/rc_report_plots.c)
 * and writing them as HTML (report/rc_report_html.c); report/rc_report.c puts the
 * three together. Not a public interface. */
#ifndef RC_REPORT_DATA_H
#define RC_REPORT_DATA_H

#include <stdbool.h>
#include <stdio.h>

#include "report/rc_plot.h"
#include "report/rc_report.h"
#include "report/rc_report_page.h"
#include "report/rc_report_tune.h"
#include "results/rc_store.h"

#define RC_REP_MAX_BINS 64
#define RC_REP_HIST_MAX 80
#define RC_REP_WORST 10
#define RC_REP_PHASES 7
#define RC_REP_MAX_POINTS 20000L
/* a bin takes part in "where" only with at least this many samples */
#define RC_REP_MIN_BIN 5
/* an input "moves" the failure rate when its bins differ at this significance */
#define RC_REP_ALPHA 0.01
/* "bins differ" (rc_rep_chi2_counts): the chi-square distribution only when every
 * expected count is at least this, else a Monte-Carlo permutation p-value of
 * RC_REP_PERM_DRAWS draws (fewer, at least RC_REP_PERM_MIN_DRAWS, when a draw
 * costs so much that they would take more than RC_REP_PERM_BUDGET steps) */
#define RC_REP_MIN_EXPECTED 5.0
#define RC_REP_PERM_DRAWS 9999L
/* "which spread moves it most": p-values at or below this are one tie (the
 * permutation test's floor, 1 / (1 + RC_REP_PERM_DRAWS), and what the page
 * prints as "< 0.0001"); a tie is broken by the terminal's Mann-Whitney |z| */
#define RC_REP_P_TIE 1e-4
#define RC_REP_PERM_MIN_DRAWS 999L
#define RC_REP_PERM_BUDGET 4e8
#define RC_REP_PERM_KEY 0x72637065u /* "rcpe": the draws' fixed Philox key */

/* the phase columns of the breakdown, their names and colours */
extern const char *const rc_rep_phase_col[RC_REP_PHASES];
extern const char *const rc_rep_phase_name[RC_REP_PHASES];
extern const char *const rc_rep_phase_color[RC_REP_PHASES];

/* the metrics, from the one list */
typedef struct rc_rep_metric_info {
  const char *name, *unit, *help;
} rc_rep_metric_info;
#define RC_REP_METRIC_COUNT_(name, unit, help) +1
enum { RC_REP_N_METRICS = 0 RC_RESULT_METRICS(RC_REP_METRIC_COUNT_) };
#undef RC_REP_METRIC_COUNT_
extern const rc_rep_metric_info rc_rep_metric[RC_REP_N_METRICS];

/* the index of a metric by name, or -1 */
int rc_rep_metric_index(const char *name);

/* ---- the data of a sweep ---- */

/* one metric's statistics, from the summary (batch/rc_summary) */
typedef struct rc_rep_stat {
  long n;
  double mean, sd, p50, p90, p95, p99, max;
  double min; /* NaN when the summary does not hold it */
} rc_rep_stat;

typedef struct rc_rep_bins {
  int nb;
  double lo, hi, w; /* documented unit */
  long n[RC_REP_MAX_BINS], tn[RC_REP_MAX_BINS];
  long bo[RC_REP_MAX_BINS];                   /* failures (rc_outcome_is_failure) */
  long oc[RC_OUTCOME_COUNT_][RC_REP_MAX_BINS]; /* per outcome */
  double tsum[RC_REP_MAX_BINS]; /* t_engage of the engaged samples in the bin [s] */
} rc_rep_bins;

typedef struct rc_rep_input {
  const char *key, *dist, *unit; /* into the run info */
  bool cycle; /* set by a drive cycle (vehicle, event, time, gears, speeds, oil), not a spread */
  const char *shown;             /* display unit */
  double scale;                  /* documented unit -> display unit */
  char col[192];                 /* the quoted column name */
  double min, max;               /* over the samples */
  bool s_range;                  /* the summary's bins give the range */
  double s_lo, s_hi;
  bool has_rho; /* Spearman with t_engage from the summary */
  double rho;
  long np;      /* samples with this input and t_engage (the scatter plot's points) */
  rc_rep_bins bins;
  double bo_min, bo_max; /* lowest and highest bin failure rate */
  int bo_min_bin, bo_max_bin;
  double chi2_p; /* chi-square test that all bins share one rate: p-value */
  bool perm;     /* chi2_p is the permutation test's (too few failures per bin) */
  /* the largest |Mann-Whitney z| of a failure outcome in this input, the
   * terminal's "points at" measure (batch/rc_summary); NaN when unknown */
  double mw_z;
} rc_rep_input;

typedef struct rc_rep_outcome {
  long count, n_t;
  double t_min, t_max;
  double phase[RC_REP_PHASES]; /* mean per sample, NULL counted as 0 [s] */
  long reached[RC_REP_PHASES]; /* stored rows with a time > 0 in the phase */
  long unstalled;              /* stored rows with t_stall 0 (no stalled step) */
} rc_rep_outcome;

typedef struct rc_rep_worst {
  long long idx;
  char outcome[24];
  double t_engage;
  double input[RC_SPREAD_MAX];
  char *command;
} rc_rep_worst;

typedef struct rc_rep_sweep {
  rc_run_info run;
  bool prefix;              /* the committed samples are [first, first + n): --resume continues */
  const char *db;
  long n, engaged, blockouts;
  double rate, lo, hi;      /* block-out rate */
  long simulated;           /* samples simulated (all but INVALID) */
  long failures;            /* every simulated sample that did not engage */
  double frate, flo, fhi;   /* failure rate and its 95 % Wilson interval */
  /* a stratified sweep's estimates from its summary table (SPEC 8.2): [0] the
   * failure rate, [1] the block-out rate; with a Neyman allocation the plain
   * rates above weight the strata by their sample counts and are no estimate */
  bool strat, neyman;
  int strata;
  /* the summary's statistics weight the strata (its "stratified weighted" row,
   * or a summary built afresh of a stratified sweep): the metric table says so */
  bool sum_weighted;
  double s_rate[2], s_lo[2], s_hi[2];
  /* each failure outcome's stratified rate and 95 % interval (the summary's rows
   * stratified/<OUTCOME>/rate, lo95, hi95); NaN when the table holds none */
  double s_oc_rate[RC_OUTCOME_COUNT_], s_oc_lo[RC_OUTCOME_COUNT_], s_oc_hi[RC_OUTCOME_COUNT_];
  /* the BLOCKOUT rows that never stalled (t_stall 0): still indexing when t_max
   * struck after a long synchronization, a block-out by the t_max rule (SPEC 6),
   * not a stall on the chamfers; counted over the stored rows (every block-out
   * is stored, with --keep failures too), as the summary's blockout_rate/unstalled */
  long blockouts_unstalled;
  rc_rep_outcome oc[RC_OUTCOME_COUNT_];
  rc_rep_stat metric[RC_REP_N_METRICS];
  /* the summary table; sum_ok: it matches the committed samples, else sum_fresh:
   * the statistics are of a summary built afresh (report/rc_report_summary.c),
   * else sum_why says why there are none */
  bool sum_present, sum_ok, sum_fresh;
  bool sum_cycle; /* a drive-cycle study: its summary table holds the cycle's answers */
  char sum_why[1024];
  long sum_n, sum_count[RC_OUTCOME_COUNT_];
  /* synchronizer.enforce_blocking: true in the run's effective parameters (the
   * page warns when blocking_safety < 1, batch/rc_blocking.h) */
  bool enforce_blocking;
  rc_rep_stat sum_metric[RC_REP_N_METRICS];
  bool sum_metric_has[RC_REP_N_METRICS];
  int sum_worst;
  rc_rep_worst worst[RC_REP_WORST];
  int n_worst;
  /* inputs */
  int n_in, z, top; /* z: index of scenario.z or -1; top: largest |Spearman| with t_engage */
  rc_rep_input in[RC_SPREAD_MAX];
  int which;        /* the non-z input whose bins vary the failure rate most, or -1 */
  /* the other spreads tied with it at p <= RC_REP_P_TIE, strongest first */
  int n_tied, tied[RC_SPREAD_MAX];
  /* "Where in z": the failures over z in the summary's RC_TALLY_BINS bins,
   * counted from the rows or taken from the tally (one computation for both) */
  rc_rep_bins zt;
  double z_p;       /* chi-square p that every z bin has the same failure rate */
  bool z_window;    /* z matters (z_p < RC_REP_ALPHA): zr_lo .. zr_hi is highlighted */
  int zr_lo, zr_hi; /* the z bins around the highest rate with at least half of it */
  int zr_more;      /* further such regions of z */
  /* t_engage histogram of the engaged samples */
  int h_nb;
  double h_lo, h_w; /* [s] */
  long h_n[RC_REP_HIST_MAX];
  /* the scatter plot, filled during the streaming pass */
  rc_plot scatter;
  bool scatter_open;
  long stride, seen, shown, extra; /* extra: extremes drawn beyond the one in stride */
  /* each bin's (of the top input's bins) lowest [0] and highest [1] t_engage:
   * drawn whatever the thinning (ext_i: the sample's place in the pass, -1 none) */
  long ext_i[2][RC_REP_MAX_BINS];
  double ext_x[2][RC_REP_MAX_BINS], ext_t[2][RC_REP_MAX_BINS]; /* display unit, [ms] */
  bool ext_drawn[2][RC_REP_MAX_BINS];
  char bad_outcome[64];
  /* the reads of the samples: the aggregate pass in chunks of idx, then the
   * streaming pass; rows read of 2 x rows, to progress (rc_report_opts) */
  long rows;
  uint64_t rows_read;
  void (*progress)(void *user, uint64_t done, uint64_t total);
  void *progress_user;
  /* --keep failures: the tally of every committed sample (owned by the store) */
  const rc_tally *tally;
  /* a saltelli design (rc_rep_sobol_rates): the rate cards show the figures of
   * `rates` (its base rows: n, simulated, failures, blockouts, oc[].count and
   * the rates), which rate_of names; NULL: every sample's, this one's */
  const struct rc_rep_sweep *rates;
  const char *rate_of;
} rc_rep_sweep;

/* ---- the statistics (report/rc_report_summary.c) ---- */

/* the stored summary table's rows into w (before the counts are known) */
rc_status rc_rep_summary_read(rc_store *s, rc_rep_sweep *w, rc_diag *diag);

/* after the counts: the stored summary when it matches them (w->sum_ok) and has
 * every metric, else one built afresh over the committed samples with
 * rc_summary_build for the study of the run row (w->sum_fresh); exe names the
 * program in the worst samples' commands. A study that cannot be rebuilt
 * leaves the statistics empty with the reason in w->sum_why */
rc_status rc_rep_summary_use(rc_store *s, rc_rep_sweep *w, const char *exe, rc_diag *diag);

/* ---- loading (report/rc_report_data.c) ---- */

/* the run, the aggregate query, the statistics (rc_rep_summary_use); the bins
 * are set up for the streaming pass */
rc_status rc_rep_sweep_load(rc_store *s, rc_rep_sweep *w, const rc_report_opts *o,
                            rc_diag *diag);

/* the streaming pass over the samples: bins, histogram, scatter points */
rc_status rc_rep_stream(rc_store *s, rc_rep_sweep *w, rc_diag *diag);

/* --keep failures, after the streaming pass: bins and histogram from the tally */
void rc_rep_tally_bins(rc_rep_sweep *w);

/* after the streaming pass: where in z the failures sit, which input moves them */
void rc_rep_where(rc_rep_sweep *w);

void rc_rep_sweep_free(rc_rep_sweep *w);

/* the failure outcomes that occur, in enum order, into list; their count */
int rc_rep_failing(const rc_rep_sweep *w, int *list);

/* the p-value that every bin of b has the same rate of cnt (per bin): the
 * chi-square distribution when every expected count is >= RC_REP_MIN_EXPECTED,
 * else a seeded Monte-Carlo permutation test (reproducible: the same table gives
 * the same p) */
double rc_rep_chi2_counts(const rc_rep_bins *b, const long *cnt);

/* ---- plots (report/rc_report_plots.c) ---- */

/* open the scatter plot before the streaming pass writes its points */
rc_status rc_rep_scatter_open(rc_rep_ctx *c, rc_rep_sweep *w, const rc_report_opts *o);

/* after the pass: each bin's lowest and highest t_engage the thinning left out,
 * into the scatter's data (report/rc_report_data.c) */
void rc_rep_scatter_extremes(rc_rep_sweep *w);

/* finish it after the pass */
rc_status rc_rep_scatter_finish(rc_rep_ctx *c, rc_rep_sweep *w);

/* the failure rate over z, the t_engage histogram, the phase times and the
 * failure rate over every other input */
rc_status rc_rep_sweep_plots(rc_rep_ctx *c, const rc_rep_sweep *w);

/* ---- the page (report/rc_report_html.c) ---- */

/* the default title: the parameter file's name (w, t may be NULL) */
void rc_rep_title(char *buf, size_t size, const rc_report_opts *o, const rc_rep_sweep *w,
                  const rc_rep_tune *t, const char *db);

/* the headline cards of a sweep */
void rc_rep_cards(FILE *f, const rc_rep_sweep *w);

/* plots, outcomes, statistics, inputs and worst samples of a sweep */
void rc_rep_html_sweep(FILE *f, const rc_rep_ctx *c, const rc_rep_sweep *w);

/* the title, the line under it with the section links, the note of a sweep
 * that is not done (w NULL: no sweep on the page) */
void rc_rep_page_head(FILE *f, const char *title, const char *db, const rc_rep_sweep *w,
                      bool sobol, bool tune, const char *exe);

/* the footer and the end of the page */
void rc_rep_page_foot(FILE *f, bool rates);

/* the run's provenance table and parameter files */
void rc_rep_html_run(FILE *f, const rc_rep_sweep *w);

#endif

/* rc_report.c - the block-out report of a sweep: statistics from the results
 * database (one aggregate query and one streaming pass over the samples), the
 * plots, and the page.
 *
 * Memory stays bounded whatever the sweep's size: the aggregate query lets
 * SQLite sum per outcome, the streaming pass only fills fixed-size bins and
 * writes the (thinned) scatter points straight into their data file. */
#include "report/rc_report.h"

#include <errno.h>
#include <gsl/gsl_cdf.h>
#include <inttypes.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "batch/rc_stats.h"
#include "batch/rc_summary.h"
#include "core/rc_sim.h"
#include "report/rc_html.h"
#include "report/rc_plot.h"
#include "report/rc_report_page.h"
#include "report/rc_report_tune.h"
#include "report/rc_report_sobol.h"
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

static const double rc_rep_z95 = 1.959963984540054;

/* the phase columns of the breakdown, their names and colours */
static const char *const rc_rep_phase_col[RC_REP_PHASES] = {"t_p1", "t_p2",    "t_p3",      "t_fly",
                                                            "t_p4", "t_stall", "t_override"};
static const char *const rc_rep_phase_name[RC_REP_PHASES] = {"P1 pre-sync",
                                                             "P2 speed sync",
                                                             "P3 ring unblock",
                                                             "free fly",
                                                             "P4 indexing",
                                                             "stalled on a chamfer (within P4)",
                                                             "in OVERRIDE (within P4)"};
static const char *const rc_rep_phase_color[RC_REP_PHASES] = {
    "#9ecae1", "#4292c6", "#fdae6b", "#bcbddc", "#74c476", "#d62728", "#7b4173"};

/* the metrics, from the one list */
#define RC_REP_METRIC_(name, unit, help) {#name, unit, help},
static const struct {
  const char *name, *unit, *help;
} rc_rep_metric[] = {RC_RESULT_METRICS(RC_REP_METRIC_)};
#undef RC_REP_METRIC_
#define RC_REP_N_METRICS ((int)(sizeof rc_rep_metric / sizeof rc_rep_metric[0]))

/* bins with fewer samples do not set the y range of the rate plots */
#define RC_REP_YRANGE_MIN 30

/* ---- the data of a sweep ---- */

typedef struct rc_rep_stat {
  long n;
  double mean, sd, p50, p90, p95, p99, max;
  double sum, sq, min; /* SQL aggregation */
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
  const char *shown;             /* display unit */
  double scale;                  /* documented unit -> display unit */
  char col[192];                 /* the quoted column name */
  double min, max;               /* over the samples */
  bool s_range;                  /* the summary's bins give the range */
  double s_lo, s_hi;
  bool has_rho; /* Spearman with t_engage from the summary */
  double rho;
  double sx, sxx, sxt, st, stt; /* Pearson sums over the engaged samples */
  long np;
  double pearson;
  rc_rep_bins bins;
  double bo_min, bo_max; /* lowest and highest bin failure rate */
  int bo_min_bin, bo_max_bin;
  double chi2_p; /* chi-square test that all bins share one rate: p-value */
} rc_rep_input;

typedef struct rc_rep_outcome {
  long count, n_t;
  double t_min, t_max;
  double phase[RC_REP_PHASES]; /* mean per sample, NULL counted as 0 [s] */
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
  const char *db;
  long n, engaged, blockouts;
  double rate, lo, hi;      /* block-out rate */
  long simulated;           /* samples simulated (all but INVALID) */
  long failures;            /* every simulated sample that did not engage */
  double frate, flo, fhi;   /* failure rate and its 95 % Wilson interval */
  rc_rep_outcome oc[RC_OUTCOME_COUNT_];
  rc_rep_stat metric[RC_REP_N_METRICS];
  /* the summary table */
  bool sum_present, sum_ok;
  long sum_n, sum_count[RC_OUTCOME_COUNT_];
  rc_rep_stat sum_metric[RC_REP_N_METRICS];
  bool sum_metric_has[RC_REP_N_METRICS];
  int sum_worst;
  rc_rep_worst worst[RC_REP_WORST];
  int n_worst;
  /* inputs */
  int n_in, z, top; /* z: index of scenario.z or -1; top: most correlated with t_engage */
  bool top_spearman;
  rc_rep_input in[RC_SPREAD_MAX];
  int which;        /* the non-z input whose bins vary the failure rate most, or -1 */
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
  long stride, seen, shown;
  char bad_outcome[64];
  /* --keep failures: the tally of every committed sample (owned by the store) */
  const rc_tally *tally;
} rc_rep_sweep;

/* ---- small helpers ---- */

/* a percentage for text, like the rate */
static const char *rc_rep_pct(double rate, char *buf, size_t size) {
  rc_report_format_rate(rate, buf, size);
  return buf;
}

/* a p-value: two significant digits, "< 0.0001" below (with_op: "= 0.03", "< 0.0001") */
static const char *rc_rep_pvalue(double p, bool with_op, char *buf, size_t size) {
  if (!isfinite(p))
    snprintf(buf, size, "\xe2\x80\x93");
  else if (p < 1e-4)
    snprintf(buf, size, "< 0.0001");
  else
    snprintf(buf, size, "%s%.2g", with_op ? "= " : "", p);
  return buf;
}

/* v in its display unit */
static const char *rc_rep_num(double v, double scale, char *buf, size_t size) {
  rc_fmt_num(buf, size, isfinite(v) ? v * scale : NAN);
  return buf;
}

/* a quoted SQL identifier */
static void rc_rep_quote(char *buf, size_t size, const char *name) {
  size_t o = 0;
  if (size < 3) return;
  buf[o++] = '"';
  for (const char *c = name; *c && o + 3 < size; c++) {
    if (*c == '"') buf[o++] = '"';
    buf[o++] = *c;
  }
  buf[o++] = '"';
  buf[o] = '\0';
}

/* a round tick step that gives about `ticks` ticks over range */
static double rc_rep_nice_step(double range, int ticks) {
  if (!(range > 0.0) || ticks < 1) return 1.0;
  double raw = range / ticks, mag = pow(10.0, floor(log10(raw))), f = raw / mag;
  return (f < 1.5 ? 1.0 : f < 3.0 ? 2.0 : f < 7.0 ? 5.0 : 10.0) * mag;
}

/* "set xtics START, STEP, END" over [lo, hi] */
static void rc_rep_gp_xtics_step(FILE *g, double lo, double hi, double step) {
  double start = ceil(lo / step - 1e-9) * step;
  fprintf(g, "  set xtics %.10g, %.10g, %.10g\n", start, step, hi + 1e-9 * step);
}

/* the same with about `ticks` ticks */
static void rc_rep_gp_xtics(FILE *g, double lo, double hi, int ticks) {
  rc_rep_gp_xtics_step(g, lo, hi, rc_rep_nice_step(hi - lo, ticks));
}

static int rc_rep_clamp(long v, int lo, int hi) { return v < lo ? lo : v > hi ? hi : (int)v; }

/* the bin of x, clamped into the range */
static int rc_rep_bin_of(const rc_rep_bins *b, double x) {
  if (!(b->w > 0.0)) return 0;
  double f = (x - b->lo) / b->w;
  if (!(f > 0.0)) return 0;
  if (f >= (double)b->nb) return b->nb - 1;
  return (int)f;
}

static void rc_rep_bins_init(rc_rep_bins *b, double lo, double hi, int nb) {
  memset(b, 0, sizeof *b);
  if (!isfinite(lo) || !isfinite(hi)) lo = hi = 0.0;
  if (!(hi > lo)) nb = 1;
  b->nb = nb;
  b->lo = lo;
  b->hi = hi;
  b->w = hi > lo ? (hi - lo) / nb : 0.0;
}

/* ---- the summary table ---- */

static int rc_rep_metric_index(const char *name) {
  for (int k = 0; k < RC_REP_N_METRICS; k++)
    if (strcmp(rc_rep_metric[k].name, name) == 0) return k;
  return -1;
}

static int rc_rep_input_index(const rc_rep_sweep *w, const char *key) {
  for (int j = 0; j < w->n_in; j++)
    if (strcmp(w->in[j].key, key) == 0) return j;
  return -1;
}

static int rc_rep_on_summary(void *user, const rc_summary_row *r) {
  rc_rep_sweep *w = user;
  w->sum_present = true;
  if (strcmp(r->section, "samples") == 0 && strcmp(r->stat, "count") == 0) {
    w->sum_n = isfinite(r->value) ? (long)r->value : -1;
  } else if (strcmp(r->section, "outcome") == 0 && strcmp(r->stat, "count") == 0) {
    int o = rc_enum_lookup(rc_outcome_names, r->name);
    if (o > 0 && isfinite(r->value)) w->sum_count[o] = (long)r->value;
  } else if (strcmp(r->section, "metric") == 0) {
    int k = rc_rep_metric_index(r->name);
    if (k < 0) return 0;
    rc_rep_stat *m = &w->sum_metric[k];
    w->sum_metric_has[k] = true;
    double v = r->value;
    if (strcmp(r->stat, "n") == 0)
      m->n = isfinite(v) ? (long)v : 0;
    else if (strcmp(r->stat, "mean") == 0)
      m->mean = v;
    else if (strcmp(r->stat, "sd") == 0)
      m->sd = v;
    else if (strcmp(r->stat, "p50") == 0)
      m->p50 = v;
    else if (strcmp(r->stat, "p90") == 0)
      m->p90 = v;
    else if (strcmp(r->stat, "p95") == 0)
      m->p95 = v;
    else if (strcmp(r->stat, "p99") == 0)
      m->p99 = v;
    else if (strcmp(r->stat, "max") == 0)
      m->max = v;
  } else if (strcmp(r->section, "input_bin") == 0) {
    /* "key[b]": the range of the summary's bins (distribution bounds or data range) */
    const char *br = strrchr(r->name, '[');
    if (!br) return 0;
    char key[160];
    snprintf(key, sizeof key, "%.*s", (int)(br - r->name), r->name);
    int j = rc_rep_input_index(w, key);
    if (j < 0 || !isfinite(r->value)) return 0;
    int b = atoi(br + 1);
    rc_rep_input *in = &w->in[j];
    if (strcmp(r->stat, "lo") == 0 && b == 0) {
      in->s_lo = r->value;
      in->s_range = true;
    } else if (strcmp(r->stat, "hi") == 0) {
      if (!in->s_range || r->value > in->s_hi) in->s_hi = r->value;
    }
  } else if (strcmp(r->section, "spearman") == 0 && strcmp(r->stat, "rho") == 0) {
    int j = rc_rep_input_index(w, r->name);
    if (j >= 0) {
      w->in[j].rho = r->value;
      w->in[j].has_rho = true;
    }
  } else if (strcmp(r->section, "worst") == 0) {
    int rank = atoi(r->name);
    if (rank < 1 || rank > RC_REP_WORST) return 0;
    rc_rep_worst *ws = &w->worst[rank - 1];
    if (rank > w->sum_worst) {
      for (int q = w->sum_worst; q < rank; q++) {
        w->worst[q].t_engage = NAN;
        for (int j = 0; j < RC_SPREAD_MAX; j++) w->worst[q].input[j] = NAN;
      }
      w->sum_worst = rank;
    }
    if (strcmp(r->stat, "index") == 0) {
      ws->idx = isfinite(r->value) ? (long long)r->value : -1;
      snprintf(ws->outcome, sizeof ws->outcome, "%s", r->text ? r->text : "?");
    } else if (strcmp(r->stat, "t_engage") == 0) {
      ws->t_engage = r->value;
    } else if (strcmp(r->stat, "command") == 0) {
      free(ws->command);
      ws->command = r->text ? strdup(r->text) : NULL;
    } else {
      int j = rc_rep_input_index(w, r->stat);
      if (j >= 0) ws->input[j] = r->value;
    }
  }
  return 0;
}

/* ---- the aggregate query: per outcome counts, phase means, metric sums, ranges ---- */

typedef struct rc_rep_agg {
  rc_rep_sweep *w;
} rc_rep_agg;

static int rc_rep_on_agg(void *user, int n, const char *const *names, const rc_store_value *v) {
  rc_rep_sweep *w = ((rc_rep_agg *)user)->w;
  (void)names;
  int o = v[0].text ? rc_enum_lookup(rc_outcome_names, v[0].text) : -1;
  if (o <= 0) {
    snprintf(w->bad_outcome, sizeof w->bad_outcome, "%s", v[0].text ? v[0].text : "(null)");
    return 1;
  }
  int c = 1;
  rc_rep_outcome *oc = &w->oc[o];
  oc->count = (long)v[c++].num;
  oc->n_t = (long)v[c++].num;
  oc->t_min = v[c++].num;
  oc->t_max = v[c++].num;
  for (int k = 0; k < RC_REP_PHASES; k++) {
    double x = v[c++].num;
    oc->phase[k] = isfinite(x) ? x : 0.0;
  }
  for (int k = 0; k < RC_REP_N_METRICS; k++) {
    rc_rep_stat *m = &w->metric[k];
    long cnt = (long)v[c].num;
    double sum = v[c + 1].num, sq = v[c + 2].num, mn = v[c + 3].num, mx = v[c + 4].num;
    c += 5;
    if (cnt <= 0) continue;
    if (m->n == 0 || mn < m->min) m->min = mn;
    if (m->n == 0 || mx > m->max) m->max = mx;
    m->n += cnt;
    m->sum += sum;
    m->sq += sq;
  }
  for (int j = 0; j < w->n_in; j++) {
    rc_rep_input *in = &w->in[j];
    double mn = v[c].num, mx = v[c + 1].num;
    if (isfinite(mn) && (!isfinite(in->min) || mn < in->min)) in->min = mn;
    if (isfinite(mx) && (!isfinite(in->max) || mx > in->max)) in->max = mx;
    long np = (long)v[c + 7].num;
    if (np > 0) {
      in->sx += v[c + 2].num;
      in->sxx += v[c + 3].num;
      in->sxt += v[c + 4].num;
      in->st += v[c + 5].num;
      in->stt += v[c + 6].num;
      in->np += np;
    }
    c += 8;
  }
  (void)n;
  return 0;
}

static rc_status rc_rep_aggregate(rc_store *s, rc_rep_sweep *w, rc_diag *diag) {
  char *sql = NULL;
  size_t len = 0;
  FILE *q = open_memstream(&sql, &len);
  if (!q) return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory for the report's query");
  fputs("SELECT outcome, count(*), count(t_engage), min(t_engage), max(t_engage)", q);
  for (int k = 0; k < RC_REP_PHASES; k++)
    fprintf(q, ", avg(coalesce(\"%s\", 0))", rc_rep_phase_col[k]);
  for (int k = 0; k < RC_REP_N_METRICS; k++) {
    const char *m = rc_rep_metric[k].name;
    fprintf(q, ", count(\"%s\"), sum(\"%s\"), sum(\"%s\" * \"%s\"), min(\"%s\"), max(\"%s\")", m, m,
            m, m, m, m);
  }
  for (int j = 0; j < w->n_in; j++) {
    const char *x = w->in[j].col;
    fprintf(q,
            ", min(%s), max(%s), sum(CASE WHEN t_engage IS NOT NULL THEN %s END)"
            ", sum(CASE WHEN t_engage IS NOT NULL THEN %s * %s END), sum(%s * t_engage)"
            ", sum(CASE WHEN %s IS NOT NULL THEN t_engage END)"
            ", sum(CASE WHEN %s IS NOT NULL THEN t_engage * t_engage END), count(%s * t_engage)",
            x, x, x, x, x, x, x, x, x);
  }
  fputs(" FROM samples GROUP BY outcome", q);
  if (fclose(q) != 0 || !sql) {
    free(sql);
    return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory for the report's query");
  }
  rc_rep_agg a = {w};
  rc_status st = rc_store_query(s, sql, NULL, 0, rc_rep_on_agg, &a, diag);
  free(sql);
  if (st == RC_OK && w->bad_outcome[0])
    st = rc_diag_fail(diag, RC_ERR_VALUE, "%s has samples with an unknown outcome \"%s\"", w->db,
                     w->bad_outcome);
  return st;
}

/* ---- the streaming pass: bins, histogram, scatter points ---- */

static int rc_rep_on_sample(void *user, int n, const char *const *names, const rc_store_value *v) {
  rc_rep_sweep *w = user;
  (void)names;
  (void)n;
  const char *oc = v[0].text ? v[0].text : "";
  bool engaged = strcmp(oc, "ENGAGED") == 0;
  int oi = rc_enum_lookup(rc_outcome_names, oc);
  bool bo = oi > 0 && rc_outcome_is_failure((rc_outcome)oi);
  double t = v[1].null ? NAN : v[1].num;
  bool has_t = isfinite(t);
  if (engaged && has_t && w->h_nb > 0) {
    int b = w->h_w > 0 ? (int)((t - w->h_lo) / w->h_w) : 0;
    if (b < 0) b = 0;
    if (b >= w->h_nb) b = w->h_nb - 1;
    w->h_n[b]++;
  }
  for (int j = 0; j < w->n_in; j++) {
    if (v[2 + j].null) continue;
    double x = v[2 + j].num;
    if (j == w->z && oi > 0 && rc_outcome_is_simulated((rc_outcome)oi)) {
      /* the tally's rule, so that rows and tally give the same bins */
      int k = w->zt.nb == RC_TALLY_BINS ? rc_tally_ibin(x, w->zt.lo, w->zt.hi) : 0;
      w->zt.n[k]++;
      w->zt.bo[k] += bo;
      w->zt.oc[oi][k]++;
    }
    rc_rep_bins *b = &w->in[j].bins;
    int k = rc_rep_bin_of(b, x);
    b->n[k]++;
    b->bo[k] += bo;
    if (oi > 0) b->oc[oi][k]++;
    if (has_t) {
      b->tsum[k] += t;
      b->tn[k]++;
    }
    if (j == w->top && w->scatter_open && has_t) {
      if (w->seen++ % w->stride == 0) {
        fprintf(w->scatter.dat, "%.7g %.7g\n", x * w->in[j].scale, t * 1e3);
        w->shown++;
      }
    }
  }
  return 0;
}

static rc_status rc_rep_stream(rc_store *s, rc_rep_sweep *w, rc_diag *diag) {
  char *sql = NULL;
  size_t len = 0;
  FILE *q = open_memstream(&sql, &len);
  if (!q) return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory for the report's query");
  fputs("SELECT outcome, t_engage", q);
  for (int j = 0; j < w->n_in; j++) fprintf(q, ", %s", w->in[j].col);
  fputs(" FROM samples ORDER BY idx", q);
  if (fclose(q) != 0 || !sql) {
    free(sql);
    return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory for the report's query");
  }
  rc_status st = rc_store_query(s, sql, NULL, 0, rc_rep_on_sample, w, diag);
  free(sql);
  return st;
}

/* ---- fallbacks when the summary table does not match the samples ---- */

typedef struct rc_rep_pick {
  double v[2];
  int n;
} rc_rep_pick;

static int rc_rep_on_pick(void *user, int n, const char *const *names, const rc_store_value *v) {
  rc_rep_pick *p = user;
  (void)names;
  if (n >= 1 && p->n < 2) p->v[p->n++] = v[0].num;
  return 0;
}

/* exact quantiles of t_engage (Hyndman-Fan type 7, as the summary), one sort each */
static rc_status rc_rep_t_quantiles(rc_store *s, rc_rep_stat *m, rc_diag *diag) {
  const double ps[4] = {0.50, 0.90, 0.95, 0.99};
  double *out[4] = {&m->p50, &m->p90, &m->p95, &m->p99};
  for (int i = 0; i < 4; i++) {
    *out[i] = NAN;
    if (m->n <= 0) continue;
    double h = (double)(m->n - 1) * ps[i];
    double lo = floor(h);
    rc_rep_pick p = {{NAN, NAN}, 0};
    double args[1] = {lo};
    rc_status st = rc_store_query(s,
                                  "SELECT t_engage FROM samples WHERE t_engage IS NOT NULL "
                                  "ORDER BY t_engage LIMIT 2 OFFSET ?1",
                                  args, 1, rc_rep_on_pick, &p, diag);
    if (st != RC_OK) return st;
    if (p.n == 0) continue;
    *out[i] = p.n == 1 ? p.v[0] : p.v[0] + (h - lo) * (p.v[1] - p.v[0]);
  }
  return RC_OK;
}

/* a shell word, quoted as the summary quotes it */
static void rc_rep_shell_word(FILE *f, const char *w) {
  char b[8192] = "";
  rc_shell_word(b, sizeof b, w);
  fputs(b, f);
}

/* the sensor noise is on (controller.sigma_x > 0 as stored in the run row; when
 * the file does not say, the command names the seed and sample anyway) */
static bool rc_rep_noise(const rc_run_info *run) { return !(run->sigma_x == 0.0); }

typedef struct rc_rep_wfill {
  rc_rep_sweep *w;
  const char *exe;
} rc_rep_wfill;

static int rc_rep_on_worst(void *user, int n, const char *const *names, const rc_store_value *v) {
  rc_rep_wfill *f = user;
  rc_rep_sweep *w = f->w;
  (void)names;
  (void)n;
  if (w->n_worst >= RC_REP_WORST) return 1;
  rc_rep_worst *ws = &w->worst[w->n_worst++];
  ws->idx = (long long)v[0].num;
  snprintf(ws->outcome, sizeof ws->outcome, "%s", v[1].text ? v[1].text : "?");
  ws->t_engage = v[2].null ? NAN : v[2].num;
  char *cmd = NULL;
  size_t len = 0;
  FILE *c = open_memstream(&cmd, &len);
  if (!c) return 1;
  rc_rep_shell_word(c, f->exe);
  fputs(" sim ", c);
  rc_rep_shell_word(c, w->run.param_file ? w->run.param_file : "?");
  /* the sweep's own overrides except its spreads, then the sample's inputs */
  const char *o = w->run.overrides ? w->run.overrides : "";
  while (*o) {
    size_t l = strcspn(o, "\n");
    if (l > 0 && strncmp(o, "spread.", 7) != 0) {
      char set[1024];
      snprintf(set, sizeof set, "%.*s", (int)l, o);
      fputs(" --set ", c);
      rc_rep_shell_word(c, set);
    }
    o += l + (o[l] == '\n');
  }
  for (int j = 0; j < w->n_in; j++) {
    ws->input[j] = v[3 + j].null ? NAN : v[3 + j].num;
    /* in the documented unit, written out (as the summary writes it) */
    char set[256];
    const char *u = w->in[j].unit;
    bool bare = !u[0] || strcmp(u, "-") == 0 || strcmp(u, "steps") == 0;
    snprintf(set, sizeof set, "%s=%.17g%s%s", w->in[j].key, ws->input[j], bare ? "" : " ",
             bare ? "" : u);
    fputs(" --set ", c);
    rc_rep_shell_word(c, set);
  }
  if (rc_rep_noise(&w->run))
    fprintf(c, " --seed %s --sample %lld", w->run.seed ? w->run.seed : "0", ws->idx);
  fclose(c);
  ws->command = cmd;
  return 0;
}

/* the worst samples as the summary orders them: failures first, the k-th of each
 * failure outcome before the (k+1)-th of any (then by outcome, index), then the
 * other samples that did not engage, then the longest t_engage */
static rc_status rc_rep_worst_sql(rc_store *s, rc_rep_sweep *w, const char *exe, rc_diag *diag) {
  char *sql = NULL;
  size_t len = 0;
  FILE *q = open_memstream(&sql, &len);
  if (!q) return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory for the report's query");
  fputs("SELECT idx, outcome, t_engage", q);
  for (int j = 0; j < w->n_in; j++) fprintf(q, ", %s", w->in[j].col);
  fputs(" FROM (SELECT *, CASE outcome", q);
  for (int o = 1; o < RC_OUTCOME_COUNT_; o++)
    if (rc_outcome_is_failure((rc_outcome)o)) fprintf(q, " WHEN '%s' THEN 1", rc_outcome_names[o]);
  fputs(" ELSE 0 END AS rc_fail, ROW_NUMBER() OVER (PARTITION BY outcome ORDER BY idx) AS rc_nth "
        "FROM samples) ORDER BY rc_fail DESC, CASE WHEN rc_fail THEN rc_nth ELSE 0 END, "
        "outcome = 'ENGAGED', CASE outcome", q);
  for (int o = 1; o < RC_OUTCOME_COUNT_; o++)
    fprintf(q, " WHEN '%s' THEN %d", rc_outcome_names[o], o);
  fprintf(q, " ELSE %d END, CASE WHEN outcome = 'ENGAGED' THEN -t_engage ELSE 0 END, idx LIMIT %d",
          RC_OUTCOME_COUNT_, RC_REP_WORST);
  if (fclose(q) != 0 || !sql) {
    free(sql);
    return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory for the report's query");
  }
  for (int i = 0; i < RC_REP_WORST; i++) {
    free(w->worst[i].command);
    memset(&w->worst[i], 0, sizeof w->worst[i]);
  }
  w->n_worst = 0;
  rc_rep_wfill f = {w, exe};
  rc_status st = rc_store_query(s, sql, NULL, 0, rc_rep_on_worst, &f, diag);
  free(sql);
  return st;
}

/* ---- a --keep failures sweep: what the stored failures do not say ---- */

/* counts and metric sums of every sample from the tally; the engaged samples'
 * t_engage range and phase means are the tally's minus the stored rows' */
static void rc_rep_from_tally(rc_rep_sweep *w) {
  const rc_tally *t = w->tally;
  rc_rep_outcome *e = &w->oc[RC_OUTCOME_ENGAGED];
  long stored_t = 0;
  double stored_phase[RC_REP_PHASES] = {0};
  for (int o = 1; o < RC_OUTCOME_COUNT_; o++) {
    if (o == RC_OUTCOME_ENGAGED) continue;
    stored_t += w->oc[o].n_t;
    for (int k = 0; k < RC_REP_PHASES; k++)
      stored_phase[k] += w->oc[o].phase[k] * (double)w->oc[o].count;
  }
  for (int o = 1; o < RC_OUTCOME_COUNT_; o++) w->oc[o].count = (long)t->outcome[o];
  e->n_t = (long)t->metric[0].n - stored_t;
  e->t_min = t->metric[0].min;
  e->t_max = t->metric[0].max;
  for (int k = 0; k < RC_REP_PHASES; k++) {
    int m = rc_rep_metric_index(rc_rep_phase_col[k]);
    double total = m >= 0 ? rc_xsum_value(&t->metric[m].sum) : NAN;
    e->phase[k] = e->count > 0 ? (total - stored_phase[k]) / (double)e->count : 0.0;
  }
  for (int k = 0; k < RC_REP_N_METRICS; k++) {
    rc_rep_stat *m = &w->metric[k];
    m->n = (long)t->metric[k].n;
    m->sum = rc_xsum_value(&t->metric[k].sum);
    m->sq = rc_xsum_value(&t->metric[k].sum2);
    m->min = t->metric[k].min;
    m->max = t->metric[k].max;
  }
}

/* after the streaming pass: the input bins' counts and the t_engage histogram
 * from the tally (the histogram from its 0.39 % bins: approximate) */
static void rc_rep_tally_bins(rc_rep_sweep *w) {
  const rc_tally *t = w->tally;
  for (int j = 0; j < w->n_in; j++) {
    rc_rep_bins *b = &w->in[j].bins;
    for (int k = 0; k < b->nb && k < RC_TALLY_BINS; k++) {
      b->n[k] = b->bo[k] = 0;
      for (int o = 0; o < RC_OUTCOME_COUNT_; o++) {
        b->oc[o][k] = (long)t->bin[j][k][o];
        b->n[k] += b->oc[o][k];
        if (rc_outcome_is_failure((rc_outcome)o)) b->bo[k] += b->oc[o][k];
      }
    }
  }
  if (w->z >= 0) w->zt = w->in[w->z].bins;
  if (w->h_nb <= 0) return;
  memset(w->h_n, 0, sizeof w->h_n);
  for (int hb = 0; hb < RC_TALLY_HBINS; hb++) {
    long c = (long)t->hist[0][hb];
    if (!c) continue;
    double lo, hi;
    rc_tally_hbin_edges(hb, &lo, &hi);
    double x = 0.5 * (lo + hi);
    int b = w->h_w > 0 ? (int)((x - w->h_lo) / w->h_w) : 0;
    if (b < 0) b = 0;
    if (b >= w->h_nb) b = w->h_nb - 1;
    w->h_n[b] += c;
  }
  /* the failures' t_engage (rare) are no engaged samples */
  for (int o = 1; o < RC_OUTCOME_COUNT_; o++)
    if (o != RC_OUTCOME_ENGAGED && w->oc[o].n_t > 0) {
      long rest = w->oc[o].n_t;
      for (int b = w->h_nb - 1; b >= 0 && rest > 0; b--) {
        long d = w->h_n[b] < rest ? w->h_n[b] : rest;
        w->h_n[b] -= d;
        rest -= d;
      }
    }
}

/* ---- loading a sweep ---- */

static rc_status rc_rep_load(rc_store *s, rc_rep_sweep *w, const rc_report_opts *o, rc_diag *diag) {
  rc_status st = rc_store_read_run(s, &w->run, diag);
  if (st != RC_OK) return st;
  w->z = -1;
  w->top = -1;
  w->which = -1;
  w->n_in = w->run.n_inputs;
  for (int j = 0; j < w->n_in; j++) {
    rc_rep_input *in = &w->in[j];
    in->key = w->run.input_key[j] ? w->run.input_key[j] : "?";
    in->dist = w->run.input_dist[j] ? w->run.input_dist[j] : "";
    in->unit = w->run.input_unit[j] ? w->run.input_unit[j] : "";
    /* inputs in their key's documented unit, as the terminal summary, the CSV
     * export and the reproduction commands write them */
    in->shown = in->unit;
    in->scale = 1.0;
    in->min = in->max = NAN;
    in->rho = in->pearson = NAN;
    rc_rep_quote(in->col, sizeof in->col, in->key);
    if (strcmp(in->key, "scenario.z") == 0) w->z = j;
  }

  /* the summary table, when it matches the committed samples */
  w->sum_n = -1;
  st = rc_store_read_summary(s, rc_rep_on_summary, w, diag);
  if (st != RC_OK) return st;

  /* counts, phase means, metric sums and input ranges in one aggregate query */
  st = rc_rep_aggregate(s, w, diag);
  if (st != RC_OK) return st;
  if (rc_store_keep(s) == RC_KEEP_FAILURES) {
    st = rc_store_tally(s, &w->tally, diag);
    if (st != RC_OK) return st;
    rc_rep_from_tally(w);
  }
  for (int k = 1; k < RC_OUTCOME_COUNT_; k++) w->n += w->oc[k].count;
  w->engaged = w->oc[RC_OUTCOME_ENGAGED].count;
  w->blockouts = w->oc[RC_OUTCOME_BLOCKOUT].count;
  /* rates are over the simulated samples (INVALID sets are not simulated) */
  for (int k = 1; k < RC_OUTCOME_COUNT_; k++) {
    if (rc_outcome_is_simulated((rc_outcome)k)) w->simulated += w->oc[k].count;
    if (rc_outcome_is_failure((rc_outcome)k)) w->failures += w->oc[k].count;
  }
  w->rate = w->simulated ? (double)w->blockouts / (double)w->simulated : NAN;
  rc_wilson(w->blockouts, w->simulated, rc_rep_z95, &w->lo, &w->hi);
  w->frate = w->simulated ? (double)w->failures / (double)w->simulated : NAN;
  rc_wilson(w->failures, w->simulated, rc_rep_z95, &w->flo, &w->fhi);
  w->sum_ok = w->sum_present && w->sum_n == w->n;
  for (int k = 1; k < RC_OUTCOME_COUNT_ && w->sum_ok; k++)
    if (w->sum_count[k] != w->oc[k].count) w->sum_ok = false;

  /* metric statistics: the summary's exact ones, or the aggregate's */
  for (int k = 0; k < RC_REP_N_METRICS; k++) {
    rc_rep_stat *m = &w->metric[k];
    if (w->sum_ok && w->sum_metric_has[k]) {
      double mn = m->min;
      *m = w->sum_metric[k];
      m->min = mn;
      continue;
    }
    double nn = (double)m->n;
    m->mean = m->n ? m->sum / nn : NAN;
    m->sd = m->n > 1 ? sqrt(fmax(0.0, (m->sq - m->sum * m->sum / nn) / (nn - 1.0))) : NAN;
    if (!m->n) m->max = NAN;
    m->p50 = m->p90 = m->p95 = m->p99 = NAN;
  }
  if (!w->sum_ok && w->tally) {
    for (int k = 0; k < RC_REP_N_METRICS; k++) {
      rc_rep_stat *m = &w->metric[k];
      m->p50 = rc_tally_quantile(w->tally, k, 0.50);
      m->p90 = rc_tally_quantile(w->tally, k, 0.90);
      m->p95 = rc_tally_quantile(w->tally, k, 0.95);
      m->p99 = rc_tally_quantile(w->tally, k, 0.99);
    }
  } else if (!w->sum_ok) {
    st = rc_rep_t_quantiles(s, &w->metric[0], diag);
    if (st != RC_OK) return st;
  }

  /* worst samples: the summary's (with its exact commands), or by SQL */
  if (w->sum_ok && w->sum_worst > 0) {
    w->n_worst = w->sum_worst;
  } else {
    st = rc_rep_worst_sql(s, w, o->exe ? o->exe : "railcal", diag);
    if (st != RC_OK) return st;
  }

  /* correlations: Spearman from the summary, else Pearson from the sums */
  double best = -1.0;
  for (int j = 0; j < w->n_in; j++) {
    rc_rep_input *in = &w->in[j];
    double np = (double)in->np;
    double den = (np * in->sxx - in->sx * in->sx) * (np * in->stt - in->st * in->st);
    in->pearson = in->np >= 3 && den > 0 ? (np * in->sxt - in->sx * in->st) / sqrt(den) : NAN;
    if (!w->sum_ok) in->has_rho = false;
  }
  w->top_spearman = false;
  for (int j = 0; j < w->n_in; j++) {
    rc_rep_input *in = &w->in[j];
    if (w->sum_ok && in->has_rho && isfinite(in->rho) && fabs(in->rho) > best) {
      best = fabs(in->rho);
      w->top = j;
      w->top_spearman = true;
    }
  }
  if (w->top < 0)
    for (int j = 0; j < w->n_in; j++)
      if (isfinite(w->in[j].pearson) && fabs(w->in[j].pearson) > best) {
        best = fabs(w->in[j].pearson);
        w->top = j;
      }

  /* the bins of every input and of the t_engage histogram */
  int zb = o->z_bins > 0 ? o->z_bins : rc_rep_clamp(w->n / 50, 5, 48);
  int ib = o->input_bins > 0 ? o->input_bins : rc_rep_clamp(w->n / 100, 4, 16);
  if (zb > RC_REP_MAX_BINS) zb = RC_REP_MAX_BINS;
  if (ib > RC_REP_MAX_BINS) ib = RC_REP_MAX_BINS;
  for (int j = 0; j < w->n_in; j++) {
    rc_rep_input *in = &w->in[j];
    double lo = in->s_range ? in->s_lo : in->min, hi = in->s_range ? in->s_hi : in->max;
    /* a range that misses samples (a stale summary) falls back to the data's */
    if (!(lo <= in->min) || !(hi >= in->max)) {
      lo = in->min;
      hi = in->max;
    }
    if (w->tally) { /* the tally's bins, filled after the streaming pass */
      lo = w->tally->lo[j];
      hi = w->tally->hi[j];
    }
    rc_rep_bins_init(&in->bins, lo, hi, w->tally ? RC_TALLY_BINS : j == w->z ? zb : ib);
    if (j == w->z) rc_rep_bins_init(&w->zt, lo, hi, RC_TALLY_BINS);
  }
  const rc_rep_outcome *e = &w->oc[RC_OUTCOME_ENGAGED];
  if (e->n_t > 0) {
    w->h_nb = rc_rep_clamp((long)ceil(2.0 * cbrt((double)e->n_t)), 8, RC_REP_HIST_MAX);
    w->h_lo = e->t_min;
    w->h_w = (e->t_max - e->t_min) / w->h_nb;
    if (!(w->h_w > 0.0)) {
      w->h_nb = 1;
      w->h_w = 1e-4;
      w->h_lo = e->t_min - 0.5e-4;
    }
  }
  return RC_OK;
}

/* the p-value of the chi-square test that every bin has the same failure rate
 * (homogeneity of a 2 x bins table); 1 when the rate is 0 or 1 everywhere */
static double rc_rep_chi2_counts(const rc_rep_bins *b, const long *cnt) {
  long n = 0, k = 0;
  int used = 0;
  for (int i = 0; i < b->nb; i++) {
    n += b->n[i];
    k += cnt[i];
    used += b->n[i] > 0;
  }
  if (n == 0 || k == 0 || k == n || used < 2) return 1.0;
  double p = (double)k / (double)n, chi2 = 0.0;
  for (int i = 0; i < b->nb; i++) {
    if (!b->n[i]) continue;
    double e1 = (double)b->n[i] * p, e0 = (double)b->n[i] * (1.0 - p);
    double d1 = (double)cnt[i] - e1, d0 = (double)(b->n[i] - cnt[i]) - e0;
    chi2 += d1 * d1 / e1 + d0 * d0 / e0;
  }
  return gsl_cdf_chisq_Q(chi2, (double)(used - 1));
}

/* all failures together */
static double rc_rep_chi2_p(const rc_rep_bins *b) { return rc_rep_chi2_counts(b, b->bo); }

/* "Where in z", from the z bins of the summary's rule (w->zt, the same from the
 * rows and from the tally): the chi-square test that every bin fails equally
 * often; only when it rejects (p < RC_REP_ALPHA) the contiguous region around
 * the worst bin (of those with at least RC_REP_MIN_BIN samples) where the rate
 * is at least half of it, and how many other such regions there are */
static void rc_rep_z_where(rc_rep_sweep *w) {
  const rc_rep_bins *b = &w->zt;
  w->z_p = rc_rep_chi2_p(b);
  w->z_window = false;
  int top = -1;
  double top_rate = 0.0;
  for (int k = 0; k < b->nb; k++) {
    if (b->n[k] < RC_REP_MIN_BIN) continue;
    double r = (double)b->bo[k] / (double)b->n[k];
    if (r > top_rate) {
      top_rate = r;
      top = k;
    }
  }
  if (top < 0 || !(w->z_p < RC_REP_ALPHA)) return;
  double thr = 0.5 * top_rate;
#define RC_REP_HIGH_(k) (b->n[k] > 0 && (double)b->bo[k] / (double)b->n[k] >= thr)
  w->zr_lo = w->zr_hi = top;
  while (w->zr_lo > 0 && RC_REP_HIGH_(w->zr_lo - 1)) w->zr_lo--;
  while (w->zr_hi + 1 < b->nb && RC_REP_HIGH_(w->zr_hi + 1)) w->zr_hi++;
  w->zr_more = 0;
  for (int k = 0; k < b->nb; k++)
    if (RC_REP_HIGH_(k) && (k == 0 || !RC_REP_HIGH_(k - 1)) && (k < w->zr_lo || k > w->zr_hi))
      w->zr_more++;
#undef RC_REP_HIGH_
  w->z_window = true;
}

/* after the streaming pass: where the failure rate is highest, and which input
 * moves it most (the smallest chi-square p-value below RC_REP_ALPHA) */
static void rc_rep_where(rc_rep_sweep *w) {
  w->z_p = NAN;
  if (w->z >= 0) rc_rep_z_where(w);
  double best = RC_REP_ALPHA;
  for (int j = 0; j < w->n_in; j++) {
    rc_rep_input *in = &w->in[j];
    in->bo_min = INFINITY;
    in->bo_max = -INFINITY;
    in->bo_min_bin = in->bo_max_bin = -1;
    /* z's row of the inputs table is the card's test, over the card's bins */
    const rc_rep_bins *bins = j == w->z ? &w->zt : &in->bins;
    for (int b = 0; b < bins->nb; b++) {
      if (bins->n[b] < RC_REP_MIN_BIN) continue;
      double r = (double)bins->bo[b] / (double)bins->n[b];
      if (r < in->bo_min) {
        in->bo_min = r;
        in->bo_min_bin = b;
      }
      if (r > in->bo_max) {
        in->bo_max = r;
        in->bo_max_bin = b;
      }
    }
    in->chi2_p = j == w->z ? w->z_p : rc_rep_chi2_p(&in->bins);
    if (j != w->z && in->bo_max_bin >= 0 && in->chi2_p < best) {
      best = in->chi2_p;
      w->which = j;
    }
  }
}

static void rc_rep_sweep_free(rc_rep_sweep *w) {
  if (!w) return;
  for (int i = 0; i < RC_REP_WORST; i++) free(w->worst[i].command);
  rc_plot_abort(&w->scatter);
  rc_run_info_free(&w->run);
  free(w);
}

/* ---- the plots of a sweep ---- */

/* "[a, b) unit" of a bin in display units */
static void rc_rep_bin_range(const rc_rep_input *in, int b, char *buf, size_t size) {
  char lo[32], hi[32];
  const rc_rep_bins *bn = &in->bins;
  rc_rep_num(bn->lo + b * bn->w, in->scale, lo, sizeof lo);
  rc_rep_num(b + 1 == bn->nb ? bn->hi : bn->lo + (b + 1) * bn->w, in->scale, hi, sizeof hi);
  snprintf(buf, size, "[%s, %s%s %s", lo, hi, b + 1 == bn->nb ? "]" : ")", in->shown);
}

/* the failure outcomes that occur, in enum order */
static int rc_rep_failing(const rc_rep_sweep *w, int *list) {
  int m = 0;
  for (int o = 1; o < RC_OUTCOME_COUNT_; o++)
    if (rc_outcome_is_failure((rc_outcome)o) && w->oc[o].count) list[m++] = o;
  return m;
}

/* the failure rate per bin: x (display), samples, rate, lo, hi [%], failures,
 * bin edges, then the rate [%] of each failure outcome that occurs */
static double rc_rep_write_bins(FILE *dat, const rc_rep_sweep *w, const rc_rep_input *in) {
  const rc_rep_bins *b = &in->bins;
  int fl[RC_OUTCOME_COUNT_], nf = rc_rep_failing(w, fl);
  double ymax = 0.0;
  fprintf(dat,
          "# %s: bin centre [%s], samples, failure rate [%%], 95 %% Wilson lo [%%], "
          "hi [%%], failures, bin from, bin to [%s]",
          in->key, in->shown, in->shown);
  for (int f = 0; f < nf; f++) fprintf(dat, ", %s rate [%%]", rc_outcome_names[fl[f]]);
  fputc('\n', dat);
  for (int k = 0; k < b->nb; k++) {
    if (b->n[k] == 0) continue;
    double lo, hi, x0 = b->lo + k * b->w, x1 = k + 1 == b->nb ? b->hi : x0 + b->w;
    rc_wilson(b->bo[k], b->n[k], rc_rep_z95, &lo, &hi);
    double r = (double)b->bo[k] / (double)b->n[k];
    fprintf(dat, "%.7g %ld %.7g %.7g %.7g %ld %.7g %.7g", 0.5 * (x0 + x1) * in->scale, b->n[k],
            100 * r, 100 * lo, 100 * hi, b->bo[k], x0 * in->scale, x1 * in->scale);
    for (int f = 0; f < nf; f++)
      fprintf(dat, " %.7g", 100.0 * (double)b->oc[fl[f]][k] / (double)b->n[k]);
    fputc('\n', dat);
    /* the y range follows the bins with enough samples: the wide band of a thin
     * tail bin would flatten every trend (it is clipped at the top instead) */
    double top = b->n[k] >= RC_REP_YRANGE_MIN ? 100 * hi : 100 * r;
    if (top > ymax) ymax = top;
  }
  return ymax;
}

/* a y range that shows the band: [0, a bit above the highest interval end] */
static double rc_rep_ymax(double ymax) {
  if (!(ymax > 0.0)) return 1.0;
  double y = ymax * 1.08;
  return y > 100.0 ? 104.0 : y;
}

static rc_status rc_rep_plot_hist(rc_rep_ctx *c, const rc_rep_sweep *w) {
  rc_plot p;
  rc_diag *diag = c->diag;
  rc_status st = rc_plot_begin(&p, c->dir, "t_engage_hist", 900, 500,
                               "histogram of t_engage by outcome", diag);
  if (st != RC_OK) return st;
  const rc_rep_outcome *e = &w->oc[RC_OUTCOME_ENGAGED];
  bool has_e = w->h_nb > 0;
  double wms = has_e ? w->h_w * 1e3 : 1.0;
  double x0 = has_e ? w->h_lo * 1e3 : 0.0, x1 = has_e ? x0 + w->h_nb * wms : 0.0;
  /* the not-engaged bar stands apart at the right, whatever the bin width */
  double span = x1 - x0 > 4.0 * wms ? x1 - x0 : 4.0 * wms;
  double xpen = has_e ? x1 + 0.16 * span : 0.0, xsep = has_e ? x1 + 0.07 * span : 0.0;
  double pw = has_e ? 0.08 * span : 1.0;
  long ymax = 0;
  fprintf(p.dat, "# engaged samples: bin centre [ms], samples, bin width [ms]\n");
  for (int b = 0; b < w->h_nb; b++) {
    fprintf(p.dat, "%.7g %ld %.7g\n", x0 + (b + 0.5) * wms, w->h_n[b], wms);
    if (w->h_n[b] > ymax) ymax = w->h_n[b];
  }
  if (!has_e) fprintf(p.dat, "NaN 0 1\n");
  /* not engaged: one stacked bar at the right, one block per outcome */
  int blocks = 0;
  long stack = 0;
  char legend[512] = "";
  for (int o = 1; o < RC_OUTCOME_COUNT_; o++) {
    if (o == RC_OUTCOME_ENGAGED || w->oc[o].count == 0) continue;
    long k = w->oc[o].count;
    fprintf(p.dat, "\n\n# not engaged, %s: x [ms], y, x from, x to, y from, y to (stacked)\n",
            rc_outcome_names[o]);
    fprintf(p.dat, "%.7g %.7g %.7g %.7g %ld %ld\n", xpen, stack + 0.5 * k, xpen - 0.5 * pw,
            xpen + 0.5 * pw, stack, stack + k);
    stack += k;
    blocks++;
    size_t l = strlen(legend);
    snprintf(legend + l, sizeof legend - l, "%s%s %ld", l ? ", " : "", rc_outcome_names[o], k);
  }
  if (stack > ymax) ymax = stack;

  FILE *g = p.gp;
  char mean[32], p95[32], title[800];
  rc_fmt_num(mean, sizeof mean, w->metric[0].mean * 1e3);
  rc_fmt_num(p95, sizeof p95, w->metric[0].p95 * 1e3);
  if (has_e)
    snprintf(title, sizeof title,
             "t_engage of %ld samples: %ld engaged (mean %s ms, p95 %s ms)%s%s", w->n, e->count,
             mean, p95, blocks ? "\nnot engaged (no t_engage): " : "", legend);
  else
    snprintf(title, sizeof title, "t_engage of %ld samples: none engaged\nnot engaged: %s", w->n,
             legend);
  fputs("  set title ", g);
  rc_gp_str(g, title);
  fputs("\n  set ylabel \"samples\"\n", g);
  fprintf(g, "  set yrange [0:%ld]\n", ymax + ymax / 3 + 1);
  fputs("  set key inside top center horizontal\n", g);
  if (has_e) {
    fputs("  set xlabel \"t_engage [ms] (command -> engaged)\"\n", g);
    fprintf(g, "  set xrange [%.7g:%.7g]\n", x0 - wms, blocks ? xpen + 0.08 * span : x1 + wms);
    /* numeric tics over the engaged range only, clear of the not-engaged label */
    double step = rc_rep_nice_step(x1 - x0 + wms, 7);
    rc_rep_gp_xtics_step(g, x0 - wms, blocks ? x1 - 0.45 * step : x1 + wms, step);
    if (blocks) {
      fprintf(g, "  set xtics add (\"not engaged\" %.7g)\n", xpen);
      fprintf(g, "  set arrow from %.7g, graph 0 to %.7g, graph 1 nohead dt 2 lc rgb \"#888888\"\n",
              xsep, xsep);
    }
    if (isfinite(w->metric[0].mean))
      fprintf(
          g,
          "  set arrow from %.7g, graph 0 to %.7g, graph 0.78 nohead lw 1.5 lc rgb \"#222222\"\n"
          "  set label \"mean\" at %.7g, graph 0.81 center\n",
          w->metric[0].mean * 1e3, w->metric[0].mean * 1e3, w->metric[0].mean * 1e3);
    if (isfinite(w->metric[0].p95))
      fprintf(g,
              "  set arrow from %.7g, graph 0 to %.7g, graph 0.71 nohead lw 1.5 dt 2 lc rgb "
              "\"#222222\"\n"
              "  set label \"p95\" at %.7g, graph 0.74 center\n",
              w->metric[0].p95 * 1e3, w->metric[0].p95 * 1e3, w->metric[0].p95 * 1e3);
  } else {
    fputs("  set xlabel \"no sample engaged: no t_engage\"\n", g);
    fputs("  set xrange [-1.5:1.5]\n  set xtics (\"not engaged\" 0)\n", g);
  }
  /* the count of each not-engaged outcome written above its block: a few
   * failures among many engagements are a block too thin to see */
  if (has_e && blocks) {
    int li = 0;
    for (int o = 1; o < RC_OUTCOME_COUNT_; o++) {
      if (o == RC_OUTCOME_ENGAGED || w->oc[o].count == 0) continue;
      char lab[64];
      snprintf(lab, sizeof lab, "%s %ld", rc_outcome_names[o], w->oc[o].count);
      fprintf(g, "  set label %d ", 10 + li);
      rc_gp_str(g, lab);
      fprintf(g, " at %.7g, graph %.3f center front tc rgb \"%s\" font \",9\"\n", xpen,
              0.05 + 0.05 * li, rc_plot_outcome_color(rc_outcome_names[o]));
      li++;
    }
  }
  fputs("  set style fill solid 0.85 border lc rgb \"#ffffff\"\n", g);
  fputs("  plot ", g);
  if (has_e)
    fprintf(g,
            "\"t_engage_hist.dat\" index 0 using 1:2:3 with boxes lc rgb \"%s\" title "
            "\"ENGAGED (%ld)\"",
            rc_plot_outcome_color("ENGAGED"), e->count);
  int bi = 1;
  for (int o = 1; o < RC_OUTCOME_COUNT_; o++) {
    if (o == RC_OUTCOME_ENGAGED || w->oc[o].count == 0) continue;
    fprintf(g,
            "%s\"t_engage_hist.dat\" index %d using 1:2:3:4:5:6 with boxxyerror lc rgb \"%s\" "
            "title \"%s (%ld)\"",
            has_e || bi > 1 ? ", \\\n       " : "", bi, rc_plot_outcome_color(rc_outcome_names[o]),
            rc_outcome_names[o], w->oc[o].count);
    bi++;
  }
  fputs("\n", g);
  st = rc_plot_finish(&p, c->gnuplot, diag);
  if (st == RC_OK) rc_rep_add_plot(c, "t_engage_hist");
  return st;
}

/* the band, the points and the overall rate of one input's bins (inside a plot) */
static void rc_rep_gp_rate(FILE *g, const rc_rep_sweep *w, const char *dat, int index,
                           double rate, bool legend, const char *bin_text) {
  fprintf(g,
          "  plot \"%s\" index %d using 1:4:5 with filledcurves fc rgb \"#f3a5a5\" fs transparent "
          "solid 0.45 %s, \\\n"
          "       \"\" index %d using 1:3 with linespoints lw 2 pt 7 ps 0.8 lc rgb \"#d62728\" %s",
          dat, index, legend ? "title \"95 % interval\"" : "notitle", index,
          legend ? "" : "notitle");
  if (legend) {
    fputs("title ", g);
    rc_gp_str(g, bin_text);
  }
  /* one series per failure outcome, when more than one occurs */
  int fl[RC_OUTCOME_COUNT_], nf = rc_rep_failing(w, fl);
  for (int f = 0; nf > 1 && f < nf; f++) {
    fprintf(g, ", \\\n       \"\" index %d using 1:%d with linespoints lw 1.5 pt 5 ps 0.6 lc rgb \"%s\" ",
            index, 9 + f, rc_plot_outcome_color(rc_outcome_names[fl[f]]));
    if (legend) {
      fputs("title ", g);
      rc_gp_str(g, rc_outcome_names[fl[f]]);
    } else {
      fputs("notitle", g);
    }
  }
  if (isfinite(rate)) {
    char r[48], t[96];
    rc_report_format_rate(rate, r, sizeof r);
    snprintf(t, sizeof t, "overall %s", r);
    fprintf(g, ", \\\n       %.7g with lines dt 2 lw 1.5 lc rgb \"#444444\" ", 100 * rate);
    if (legend) {
      fputs("title ", g);
      rc_gp_str(g, t);
    } else {
      fputs("notitle", g);
    }
  }
  fputs("\n", g);
}

static rc_status rc_rep_plot_z(rc_rep_ctx *c, const rc_rep_sweep *w) {
  if (w->z < 0) return RC_OK;
  const rc_rep_input *in = &w->in[w->z];
  rc_plot p;
  rc_status st =
      rc_plot_begin(&p, c->dir, "blockout_vs_z", 900, 500,
                    "failure rate (every outcome but ENGAGED) vs the spline alignment z with its "
                    "95 % interval, one line per failure outcome", c->diag);
  if (st != RC_OK) return st;
  double ymax = rc_rep_write_bins(p.dat, w, in);
  FILE *g = p.gp;
  char r[48], title[600], bins[160], wd[32], classes[300] = "";
  int fl[RC_OUTCOME_COUNT_], nf = rc_rep_failing(w, fl);
  for (int f = 0; f < nf; f++) {
    size_t l = strlen(classes);
    snprintf(classes + l, sizeof classes - l, "%s%s %ld", f ? ", " : ": ", rc_outcome_names[fl[f]],
             w->oc[fl[f]].count);
  }
  rc_report_format_rate(w->frate, r, sizeof r);
  snprintf(title, sizeof title,
           "Failure rate vs spline alignment z: %ld of %ld samples fail (%s)%s%s", w->failures,
           w->n, r, classes,
           w->failures ? "" : "\nno failure: the band is the 95 % upper bound");
  rc_fmt_num(wd, sizeof wd, in->bins.w * in->scale);
  snprintf(bins, sizeof bins, "rate per bin (%d bins of %s %s)", in->bins.nb, wd, in->shown);
  fputs("  set title ", g);
  rc_gp_str(g, title);
  fprintf(g, "\n  set xlabel \"z [%s] (spline alignment at x_gear)\"\n", in->shown);
  fputs("  set ylabel \"failure rate [%]\"\n", g);
  fprintf(g, "  set yrange [0:%.5g]\n", rc_rep_ymax(ymax));
  fprintf(g, "  set xrange [%.7g:%.7g]\n", in->bins.lo * in->scale, in->bins.hi * in->scale);
  fputs("  set key below horizontal maxrows 1 noopaque nobox\n", g);
  rc_rep_gp_rate(g, w, "blockout_vs_z.dat", 0, w->frate, true, bins);
  st = rc_plot_finish(&p, c->gnuplot, c->diag);
  if (st == RC_OK) rc_rep_add_plot(c, "blockout_vs_z");
  return st;
}

static rc_status rc_rep_plot_inputs(rc_rep_ctx *c, const rc_rep_sweep *w) {
  int list[RC_SPREAD_MAX], n = 0;
  for (int j = 0; j < w->n_in; j++)
    if (j != w->z) list[n++] = j;
  if (n == 0) return RC_OK;
  int cols = n >= 3 ? 3 : n, rows = (n + cols - 1) / cols;
  rc_plot p;
  rc_status st =
      rc_plot_begin(&p, c->dir, "blockout_by_input", 420 * cols, 320 * rows + 50,
                    "failure rate vs each spread input with its 95 % interval, one line per "
                    "failure outcome", c->diag);
  if (st != RC_OK) return st;
  double ymax = 0.0;
  for (int i = 0; i < n; i++) {
    if (i) fputs("\n\n", p.dat);
    double y = rc_rep_write_bins(p.dat, w, &w->in[list[i]]);
    if (y > ymax) ymax = y;
  }
  FILE *g = p.gp;
  char r[48], title[300];
  rc_report_format_rate(w->frate, r, sizeof r);
  snprintf(title, sizeof title,
           "Failure rate vs each spread input (overall %s, dashed; red band: 95 %% Wilson "
           "interval per bin; a line per failure outcome)",
           r);
  fprintf(g, "  set multiplot layout %d,%d title ", rows, cols);
  rc_gp_str(g, title);
  fputs("\n  set ylabel \"failure rate [%]\"\n", g);
  fprintf(g, "  set yrange [0:%.5g]\n  unset key\n  set xtics font \",9\"\n", rc_rep_ymax(ymax));
  for (int i = 0; i < n; i++) {
    const rc_rep_input *in = &w->in[list[i]];
    char t[300], xl[96];
    snprintf(t, sizeof t, "%s\n%s", in->key, in->dist);
    snprintf(xl, sizeof xl, "[%s]", in->shown);
    fputs("  set title ", g);
    rc_gp_str(g, t);
    fputs("\n  set xlabel ", g);
    rc_gp_str(g, xl);
    double xa = in->bins.lo * in->scale, xb = in->bins.hi * in->scale;
    if (!(xb > xa)) xb = xa + (xa != 0.0 ? 1e-6 * fabs(xa) : 1e-9);
    fprintf(g, "\n  set xrange [%.10g:%.10g]\n", xa, xb);
    rc_rep_gp_xtics(g, xa, xb, 4);
    /* the first panel carries the legend of the outcome lines */
    int fl[RC_OUTCOME_COUNT_];
    bool key = i == 0 && rc_rep_failing(w, fl) > 1;
    if (key) fputs("  set key top left font \",8\" noopaque nobox\n", g);
    rc_rep_gp_rate(g, w, "blockout_by_input.dat", i, w->frate, key, "all failures");
    if (key) fputs("  unset key\n", g);
  }
  fputs("  unset multiplot\n", g);
  st = rc_plot_finish(&p, c->gnuplot, c->diag);
  if (st == RC_OK) rc_rep_add_plot(c, "blockout_by_input");
  return st;
}

static rc_status rc_rep_plot_phases(rc_rep_ctx *c, const rc_rep_sweep *w) {
  int rows[RC_OUTCOME_COUNT_], n = 0;
  if (w->oc[RC_OUTCOME_ENGAGED].count) rows[n++] = RC_OUTCOME_ENGAGED;
  for (int o = 1; o < RC_OUTCOME_COUNT_; o++)
    if (o != RC_OUTCOME_ENGAGED && w->oc[o].count) rows[n++] = o;
  if (n == 0) return RC_OK;
  rc_plot p;
  rc_status st = rc_plot_begin(&p, c->dir, "phase_times", 900, 250 + 80 * n,
                               "mean time per phase (phase-time breakdown) per outcome", c->diag);
  if (st != RC_OK) return st;
  double xmax = 0.0;
  for (int r = 0; r < n; r++) {
    const double *ph = w->oc[rows[r]].phase;
    double total = 0.0;
    for (int k = 0; k < 5; k++) total += ph[k] * 1e3;
    if (total > xmax) xmax = total;
  }
  if (!(xmax > 0.0)) xmax = 1.0;
  /* blocks 0..6: one per phase; rectangles x, y, x from, x to, y from, y to [ms] */
  for (int k = 0; k < RC_REP_PHASES; k++) {
    fprintf(p.dat, "%s# %s: x centre, row, x from, x to [ms], y from, y to\n", k ? "\n\n" : "",
            rc_rep_phase_name[k]);
    bool any = false;
    for (int r = 0; r < n; r++) {
      const double *ph = w->oc[rows[r]].phase;
      double start = 0.0;
      int upto = k < 5 ? k : 4;
      for (int q = 0; q < upto; q++) start += ph[q] * 1e3;
      double len = ph[k] * 1e3;
      double y0 = r - 0.25, y1 = r + 0.25;
      if (k == 5) y0 = r + 0.30, y1 = r + 0.38;
      if (k == 6) y0 = r + 0.41, y1 = r + 0.49;
      if (!(len > 0.0)) continue;
      fprintf(p.dat, "%.7g %.7g %.7g %.7g %.7g %.7g\n", start + 0.5 * len, 0.5 * (y0 + y1), start,
              start + len, y0, y1);
      any = true;
    }
    if (!any) fprintf(p.dat, "NaN NaN NaN NaN NaN NaN\n");
  }
  /* block 7: the values inside the segments wide enough; block 8: the totals */
  fputs("\n\n# labels: x [ms], row, text\n", p.dat);
  for (int r = 0; r < n; r++) {
    const double *ph = w->oc[rows[r]].phase;
    double start = 0.0;
    for (int k = 0; k < 5; k++) {
      double len = ph[k] * 1e3;
      if (len > 0.075 * xmax) fprintf(p.dat, "%.7g %d \"%.3g\"\n", start + 0.5 * len, r, len);
      start += len;
    }
  }
  fputs("\n\n# totals: x [ms], row, text\n", p.dat);
  for (int r = 0; r < n; r++) {
    const double *ph = w->oc[rows[r]].phase;
    double total = 0.0;
    for (int k = 0; k < 5; k++) total += ph[k] * 1e3;
    fprintf(p.dat, "%.7g %d \"%.4g ms\"\n", total, r, total);
  }
  FILE *g = p.gp;
  fputs(
      "  set title \"Where the time goes: mean time per phase, per outcome [ms]\\n"
      "(thin bars: time stalled on a chamfer and in OVERRIDE, both within P4)\"\n",
      g);
  fputs("  set xlabel \"mean time per sample from the command [ms]\"\n", g);
  fprintf(g, "  set xrange [0:%.5g]\n", xmax * 1.16);
  fprintf(g, "  set yrange [%.2f:-0.7]\n", n - 0.4);
  fputs("  set ytics (", g);
  for (int r = 0; r < n; r++) {
    char t[64];
    snprintf(t, sizeof t, "%s (%ld)", rc_outcome_names[rows[r]], w->oc[rows[r]].count);
    fprintf(g, "%s", r ? ", " : "");
    rc_gp_str(g, t);
    fprintf(g, " %d", r);
  }
  fputs(")\n  set grid noytics\n  set key below horizontal noopaque nobox maxrows 3\n", g);
  fputs("  set style fill solid 1.0 noborder\n", g);
  fputs("  plot ", g);
  for (int k = 0; k < RC_REP_PHASES; k++) {
    fprintf(g,
            "%s\"phase_times.dat\" index %d using 1:2:3:4:5:6 with boxxyerror lc rgb \"%s\" title ",
            k ? ", \\\n       " : "", k, rc_rep_phase_color[k]);
    rc_gp_str(g, rc_rep_phase_name[k]);
  }
  fputs(
      ", \\\n       \"\" index 7 using 1:2:3 with labels font \",9\" notitle"
      ", \\\n       \"\" index 8 using 1:2:3 with labels left offset 0.6,0 notitle\n",
      g);
  st = rc_plot_finish(&p, c->gnuplot, c->diag);
  if (st == RC_OK) rc_rep_add_plot(c, "phase_times");
  return st;
}

/* open the scatter plot before the streaming pass writes its points */
static rc_status rc_rep_scatter_open(rc_rep_ctx *c, rc_rep_sweep *w, const rc_report_opts *o) {
  if (w->top < 0 || w->oc[RC_OUTCOME_ENGAGED].n_t < 3) return RC_OK;
  long maxp = o->max_points > 0 ? o->max_points : RC_REP_MAX_POINTS;
  long e = w->in[w->top].np > 0 ? w->in[w->top].np : w->oc[RC_OUTCOME_ENGAGED].n_t;
  w->stride = (e + maxp - 1) / maxp;
  if (w->stride < 1) w->stride = 1;
  rc_status st = rc_plot_begin(&w->scatter, c->dir, "t_engage_vs_input", 900, 500,
                               "t_engage vs the input most correlated with it", c->diag);
  if (st != RC_OK) return st;
  w->scatter_open = true;
  fprintf(w->scatter.dat, "# engaged samples (one in %ld): %s [%s], t_engage [ms]\n", w->stride,
          w->in[w->top].key, w->in[w->top].shown);
  return RC_OK;
}

static rc_status rc_rep_scatter_finish(rc_rep_ctx *c, rc_rep_sweep *w) {
  if (!w->scatter_open) return RC_OK;
  const rc_rep_input *in = &w->in[w->top];
  rc_plot *p = &w->scatter;
  if (w->shown == 0) fputs("NaN NaN\n", p->dat);
  fprintf(p->dat, "\n\n# mean t_engage per bin: %s bin centre [%s], t_engage [ms], samples\n",
          in->key, in->shown);
  bool any = false;
  for (int b = 0; b < in->bins.nb; b++) {
    if (in->bins.tn[b] == 0) continue;
    double x0 = in->bins.lo + b * in->bins.w,
           x1 = b + 1 == in->bins.nb ? in->bins.hi : x0 + in->bins.w;
    fprintf(p->dat, "%.7g %.7g %ld\n", 0.5 * (x0 + x1) * in->scale,
            in->bins.tsum[b] / (double)in->bins.tn[b] * 1e3, in->bins.tn[b]);
    any = true;
  }
  if (!any) fputs("NaN NaN 0\n", p->dat);
  FILE *g = p->gp;
  char title[400], rho[32];
  double r = w->top_spearman ? in->rho : in->pearson;
  snprintf(rho, sizeof rho, "%+.3f", r);
  if (w->stride > 1)
    snprintf(title, sizeof title,
             "t_engage vs %s: %s = %s, the strongest of %d inputs\n%ld engaged samples, one "
             "in %ld shown (%ld points)",
             in->key, w->top_spearman ? "Spearman rho" : "Pearson r", rho, w->n_in, w->seen,
             w->stride, w->shown);
  else
    snprintf(title, sizeof title,
             "t_engage vs %s: %s = %s, the strongest of %d inputs\n%ld engaged samples", in->key,
             w->top_spearman ? "Spearman rho" : "Pearson r", rho, w->n_in, w->seen);
  fputs("  set title ", g);
  rc_gp_str(g, title);
  char xl[256];
  snprintf(xl, sizeof xl, "%s [%s] (%s)", in->key, in->shown, in->dist);
  fputs("\n  set xlabel ", g);
  rc_gp_str(g, xl);
  fputs("\n  set ylabel \"t_engage [ms]\"\n  set key below horizontal maxrows 1 noopaque nobox\n",
        g);
  fprintf(g,
          "  plot \"t_engage_vs_input.dat\" index 0 using 1:2 with points pt 7 ps 0.45 lc rgb "
          "\"#601f77b4\" title \"engaged sample\", \\\n"
          "       \"\" index 1 using 1:2 with linespoints lw 2.5 pt 5 ps 0.8 lc rgb \"#d62728\" "
          "title \"mean per bin\"\n");
  w->scatter_open = false;
  rc_status st = rc_plot_finish(p, c->gnuplot, c->diag);
  if (st == RC_OK) rc_rep_add_plot(c, "t_engage_vs_input");
  return st;
}

/* ---- the page ---- */

static void rc_rep_card(FILE *f, const char *cls, const char *k, const char *v, const char *d) {
  fprintf(f, "<div class=\"card%s%s\"><div class=\"k\">", cls ? " " : "", cls ? cls : "");
  rc_html_text(f, k);
  fputs("</div><div class=\"v\">", f);
  rc_html_text(f, v);
  fputs("</div><div class=\"d\">", f);
  rc_html_text(f, d);
  fputs("</div></div>\n", f);
}

static void rc_rep_cards(FILE *f, const rc_rep_sweep *w) {
  char r[48], lo[48], hi[48], d[600], v[160];
  /* how often: every sample that did not engage, by outcome */
  rc_report_format_rate(w->frate, r, sizeof r);
  fprintf(f,
          "<div class=\"card main%s\"><div class=\"k\">How often: failure rate</div>"
          "<div class=\"v\" id=\"failure-rate\" data-value=\"%.17g\">",
          w->failures ? "" : " good", w->frate);
  rc_html_text(f, r);
  fprintf(f, "</div><div class=\"d\">");
  rc_html_printf(f, "%ld of %ld samples did not engage; 95 %% Wilson interval %s – %s",
                 w->failures, w->n, rc_rep_pct(w->flo, lo, sizeof lo),
                 rc_rep_pct(w->fhi, hi, sizeof hi));
  int fl[RC_OUTCOME_COUNT_], nf = rc_rep_failing(w, fl);
  for (int q = 0; q < nf; q++) {
    char rr[48];
    rc_report_format_rate(w->n ? (double)w->oc[fl[q]].count / (double)w->n : NAN, rr, sizeof rr);
    rc_html_printf(f, "%s%s %ld (%s)", q ? ", " : ": ", rc_outcome_names[fl[q]],
                   w->oc[fl[q]].count, rr);
  }
  fputs("</div></div>\n", f);

  rc_report_format_rate(w->rate, r, sizeof r);
  fprintf(f,
          "<div class=\"card main%s\"><div class=\"k\">Of them: block-out rate</div>"
          "<div class=\"v\" id=\"blockout-rate\" data-value=\"%.17g\">",
          w->blockouts ? "" : " good", w->rate);
  rc_html_text(f, r);
  fprintf(f, "</div><div class=\"d\">");
  rc_html_printf(f, "%ld of %ld simulated samples block out; 95 %% Wilson interval %s – %s",
                 w->blockouts, w->simulated, rc_rep_pct(w->lo, lo, sizeof lo),
                 rc_rep_pct(w->hi, hi, sizeof hi));
  fputs("</div></div>\n", f);

  /* outcomes */
  size_t used = 0;
  d[0] = '\0';
  for (int o = 1; o < RC_OUTCOME_COUNT_; o++) {
    if (!w->oc[o].count) continue;
    used += (size_t)snprintf(d + used, used < sizeof d ? sizeof d - used : 0, "%s%s %ld",
                             used ? ", " : "", rc_outcome_names[o], w->oc[o].count);
    if (used >= sizeof d) break;
  }
  snprintf(v, sizeof v, "%ld", w->n);
  rc_rep_card(f, NULL, "Samples (N)", v, d);

  /* how long */
  char mean[32], p95[32];
  rc_fmt_num(mean, sizeof mean, w->metric[0].mean * 1e3);
  rc_fmt_num(p95, sizeof p95, w->metric[0].p95 * 1e3);
  if (w->metric[0].n > 0) {
    snprintf(v, sizeof v, "%s ms", mean);
    snprintf(d, sizeof d, "mean t_engage over %ld engaged samples; p95 %s ms", w->metric[0].n, p95);
    rc_rep_card(f, NULL, "How long: t_engage", v, d);
  } else {
    rc_rep_card(f, NULL, "How long: t_engage", "never engaged",
                "no sample engaged, so there is no t_engage");
  }

  /* where in z: a window only when the test says z matters, its p beside it */
  if (w->z >= 0) {
    const rc_rep_input *z = &w->in[w->z];
    const rc_rep_bins *b = &w->zt;
    char pv[32], test[200];
    snprintf(test, sizeof test, "chi-square test of one failure rate over %d z bins: p %s", b->nb,
             rc_rep_pvalue(w->z_p, true, pv, sizeof pv));
    if (w->failures == 0) {
      rc_rep_card(f, "good", "Where in z", "nowhere", "no failure at any z");
    } else if (w->z_window) {
      char zlo[32], zhi[32], top[48];
      long n = 0, k = 0;
      for (int q = w->zr_lo; q <= w->zr_hi; q++) {
        n += b->n[q];
        k += b->bo[q];
      }
      rc_rep_num(b->lo + w->zr_lo * b->w, z->scale, zlo, sizeof zlo);
      rc_rep_num(w->zr_hi + 1 == b->nb ? b->hi : b->lo + (w->zr_hi + 1) * b->w, z->scale, zhi,
                 sizeof zhi);
      snprintf(v, sizeof v, "%s … %s %s", zlo, zhi, z->shown);
      rc_report_format_rate(n ? (double)k / (double)n : NAN, top, sizeof top);
      snprintf(d, sizeof d,
               "%ld of the %ld samples in this z range fail (%s): the bins around the worst one "
               "with at least half its rate%s; z matters: %s, below 0.01",
               k, n, top, w->zr_more ? "; more failures at other z, see the plot" : "", test);
      rc_rep_card(f, NULL, "Where in z", v, d);
    } else {
      snprintf(d, sizeof d,
               "the failures are spread over z: no z window stands out beyond chance (%s, not "
               "below 0.01)",
               test);
      rc_rep_card(f, NULL, "Where in z", "not in z", d);
    }
  }
  /* which spread */
  if (w->which >= 0 && w->failures > 0) {
    const rc_rep_input *in = &w->in[w->which];
    char a[48], b[48], ra[96], rb[96];
    rc_rep_bin_range(in, in->bo_min_bin, ra, sizeof ra);
    rc_rep_bin_range(in, in->bo_max_bin, rb, sizeof rb);
    char pv[32];
    snprintf(d, sizeof d, "failure rate from %s in %s to %s in %s (chi-square test p %s)",
             rc_rep_pct(in->bo_min, a, sizeof a), ra, rc_rep_pct(in->bo_max, b, sizeof b), rb,
             rc_rep_pvalue(in->chi2_p, true, pv, sizeof pv));
    rc_rep_card(f, "key", "Which spread moves it most", in->key, d);
  } else if (w->failures > 0 && w->failures < w->n && w->n_in > (w->z >= 0)) {
    rc_rep_card(f, "key", "Which spread moves it most", "none beyond chance",
                "no spread input other than z changes the failure rate significantly "
                "(chi-square test over its bins: every p >= 0.01)");
  }
  if (w->top >= 0) {
    const rc_rep_input *in = &w->in[w->top];
    snprintf(d, sizeof d, "%s %+.3f with t_engage (the strongest of %d inputs)",
             w->top_spearman ? "Spearman rho" : "Pearson r",
             w->top_spearman ? in->rho : in->pearson, w->n_in);
    rc_rep_card(f, "key", "What drives t_engage", in->key, d);
  }
  if (w->n_worst > 0) {
    const rc_rep_worst *ws = &w->worst[0];
    char t[32];
    rc_fmt_num(t, sizeof t, ws->t_engage * 1e3);
    snprintf(v, sizeof v, "sample %lld", ws->idx);
    if (isfinite(ws->t_engage))
      snprintf(d, sizeof d,
               "%s, t_engage %s ms: reproduce it with the command in the "
               "worst-samples table",
               ws->outcome, t);
    else
      snprintf(d, sizeof d, "%s: reproduce it with the command in the worst-samples table",
               ws->outcome);
    fputs("<a href=\"#worst\" style=\"text-decoration:none;color:inherit;flex:1;display:flex\">",
          f);
    rc_rep_card(f, NULL, "Worst case", v, d);
    fputs("</a>\n", f);
  }
}

static void rc_rep_html_outcomes(FILE *f, const rc_rep_sweep *w) {
  fputs(
      "<h2 id=\"outcomes\">Outcomes</h2>\n<table><tr><th>outcome</th><th>samples</th>"
      "<th>share</th><th>95 % Wilson interval</th><th>mean time to the end [ms]</th></tr>\n",
      f);
  for (int o = 1; o < RC_OUTCOME_COUNT_; o++) {
    const rc_rep_outcome *oc = &w->oc[o];
    if (!oc->count) continue;
    double lo, hi, sum = 0.0;
    char a[48], b[48], c[48];
    rc_wilson(oc->count, w->n, rc_rep_z95, &lo, &hi);
    for (int k = 0; k < 5; k++) sum += oc->phase[k];
    fprintf(f,
            "<tr%s><td>%s</td><td class=\"n\">%ld</td><td class=\"n\">%s</td>"
            "<td class=\"n\">%s – %s</td>",
            o == RC_OUTCOME_ENGAGED ? "" : " class=\"bad\"", rc_outcome_names[o], oc->count,
            rc_rep_pct((double)oc->count / (double)w->n, a, sizeof a), rc_rep_pct(lo, b, sizeof b),
            rc_rep_pct(hi, c, sizeof c));
    rc_rep_cell(f, sum * 1e3);
    fputs("</tr>\n", f);
  }
  fprintf(
      f,
      "<tr><th>all</th><td class=\"n\"><b>%ld</b></td><td></td><td></td><td></td></tr>\n</table>\n",
      w->n);
}

static void rc_rep_html_stats(FILE *f, const rc_rep_sweep *w) {
  fputs("<h2 id=\"statistics\">Statistics of every metric</h2>\n", f);
  if (w->tally) {
    fputs("<p class=\"note\">", f);
    rc_html_printf(f,
                   "This sweep was run with --keep failures: only the samples "
                   "that did not succeed are stored. Counts, rates, means, sd and max are exact "
                   "(from the stored tally); the quantiles p50 .. p99 and the t_engage histogram "
                   "are approximate, within %.2f %% of the value; the scatter plot and the mean "
                   "t_engage per bin need every sample's row and stay empty.",
                   100.0 * RC_TALLY_REL_ERR);
    fputs("</p>\n", f);
  }
  if (!w->sum_ok)
    fputs(
        "<p class=\"note\">The summary table does not match the committed samples (an "
        "unfinished, interrupted or killed sweep): means and spreads are computed from the "
        "samples, "
        "quantiles only for t_engage.</p>\n",
        f);
  fputs(
      "<table><tr><th>metric</th><th>unit</th><th>samples</th><th>mean</th><th>sd</th>"
      "<th>p50</th><th>p90</th><th>p95</th><th>p99</th><th>max</th><th>what</th></tr>\n",
      f);
  for (int k = 0; k < RC_REP_N_METRICS; k++) {
    const rc_rep_stat *m = &w->metric[k];
    double sc;
    const char *u = rc_unit_shown(rc_rep_metric[k].unit, 0, &sc);
    fprintf(f, "<tr><td><code class=\"k\">%s</code></td><td>", rc_rep_metric[k].name);
    rc_html_text(f, u);
    fprintf(f, "</td><td class=\"n\">%ld</td>", m->n);
    double vals[7] = {m->mean, m->sd, m->p50, m->p90, m->p95, m->p99, m->max};
    for (int q = 0; q < 7; q++) rc_rep_cell(f, m->n ? vals[q] * sc : NAN);
    fputs("<td>", f);
    rc_html_text(f, rc_rep_metric[k].help);
    fputs("</td></tr>\n", f);
  }
  fputs("</table>\n", f);
}

static void rc_rep_html_inputs(FILE *f, const rc_rep_sweep *w) {
  if (w->n_in == 0) return;
  fputs(
      "<h2 id=\"inputs\">Spread inputs</h2>\n<p>The failure rate (every sample that did "
      "not engage) per bin of each input (the lowest and highest of the bins with at least 5 "
      "samples), the p-value of a chi-square test that all its bins share one failure rate, "
      "and the same test for each failure outcome alone (below 0.01, in red: the input "
      "matters for it), and the correlation of each input with t_engage over the engaged "
      "samples.</p>\n",
      f);
  int fl[RC_OUTCOME_COUNT_], nf = rc_rep_failing(w, fl);
  fprintf(f,
          "<table><tr><th>input</th><th>distribution</th><th>unit</th><th>sampled range</th>"
          "<th>bins</th><th>lowest bin rate</th><th>highest bin rate</th><th>bins differ: "
          "chi-square p</th>");
  for (int q = 0; nf > 1 && q < nf; q++) {
    fputs("<th>", f);
    rc_html_printf(f, "%s alone: p", rc_outcome_names[fl[q]]);
    fputs("</th>", f);
  }
  fprintf(f, "<th>%s with t_engage</th></tr>\n", w->sum_ok ? "Spearman rho" : "Pearson r");
  for (int j = 0; j < w->n_in; j++) {
    const rc_rep_input *in = &w->in[j];
    char a[40], b[40], lo[48], hi[48];
    fprintf(f, "<tr><td><code class=\"k\">");
    rc_html_text(f, in->key);
    fputs("</code></td><td>", f);
    rc_html_text(f, in->dist);
    fputs("</td><td>", f);
    rc_html_text(f, in->shown);
    fputs("</td><td class=\"n\">", f);
    rc_html_printf(f, "%s – %s", rc_rep_num(in->min, in->scale, a, sizeof a),
                   rc_rep_num(in->max, in->scale, b, sizeof b));
    const rc_rep_bins *bins = j == w->z ? &w->zt : &in->bins;
    fprintf(f, "</td><td class=\"n\">%d</td>", bins->nb);
    if (in->bo_max_bin >= 0)
      fprintf(f, "<td class=\"n\">%s</td><td class=\"n\">%s</td>",
              rc_rep_pct(in->bo_min, lo, sizeof lo), rc_rep_pct(in->bo_max, hi, sizeof hi));
    else
      fputs("<td class=\"n\">–</td><td class=\"n\">–</td>", f);
    char pv[32];
    fprintf(f, "<td class=\"n\"%s>",
            in->chi2_p < RC_REP_ALPHA ? " style=\"font-weight:bold;color:#b31b1b\"" : "");
    rc_html_text(f, rc_rep_pvalue(in->chi2_p, false, pv, sizeof pv));
    fputs("</td>", f);
    for (int q = 0; nf > 1 && q < nf; q++) {
      double pq = rc_rep_chi2_counts(bins, bins->oc[fl[q]]);
      fprintf(f, "<td class=\"n\"%s>",
              pq < RC_REP_ALPHA ? " style=\"font-weight:bold;color:#b31b1b\"" : "");
      rc_html_text(f, rc_rep_pvalue(pq, false, pv, sizeof pv));
      fputs("</td>", f);
    }
    double r = w->sum_ok && in->has_rho ? in->rho : in->pearson;
    if (isfinite(r))
      fprintf(f, "<td class=\"n\">%+.3f <span class=\"bar%s\" style=\"width:%dpx\"></span></td>", r,
              r < 0 ? " neg" : "", (int)(fabs(r) * 80.0 + 0.5));
    else
      fputs("<td class=\"n\">–</td>", f);
    fputs("</tr>\n", f);
  }
  fputs("</table>\n", f);
}

static void rc_rep_html_worst(FILE *f, const rc_rep_sweep *w) {
  fputs(
      "<h2 id=\"worst\">Worst samples</h2>\n<p>Failures first, the first of every failure "
      "outcome before the second of any, then the longest t_engage. Each command reproduces its sample alone with <code "
      "style=\"display:inline\">railcal sim</code> (run it where the sweep was run: the "
      "parameter file is named as it was given; add <code class=\"k\">--trace "
      "t.csv</code> or <code class=\"k\">--plot DIR</code> to see it).</p>\n",
      f);
  if (w->n_worst == 0) fputs("<p>No samples.</p>\n", f);
}

static void rc_rep_html_worst_table(FILE *f, const rc_rep_sweep *w) {
  if (w->n_worst == 0) return;
  bool z = w->z >= 0, top = w->top >= 0 && w->top != w->z;
  int cols = 4 + z + top;
  fputs("<table><tr><th>#</th><th>sample</th><th>outcome</th><th>t_engage [ms]</th>", f);
  if (z) fprintf(f, "<th>z [%s]</th>", w->in[w->z].shown);
  if (top) {
    fputs("<th>", f);
    rc_html_printf(f, "%s [%s]", w->in[w->top].key, w->in[w->top].shown);
    fputs("</th>", f);
  }
  fputs("</tr>\n", f);
  for (int i = 0; i < w->n_worst; i++) {
    const rc_rep_worst *ws = &w->worst[i];
    fprintf(f, "<tr%s><td class=\"n\">%d</td><td class=\"n\">%lld</td><td>",
            strcmp(ws->outcome, "ENGAGED") ? " class=\"bad\"" : "", i + 1, ws->idx);
    rc_html_text(f, ws->outcome);
    fputs("</td>", f);
    rc_rep_cell(f, ws->t_engage * 1e3);
    if (z) rc_rep_cell(f, ws->input[w->z] * w->in[w->z].scale);
    if (top) rc_rep_cell(f, ws->input[w->top] * w->in[w->top].scale);
    fprintf(f, "</tr>\n<tr><td></td><td colspan=\"%d\"><code>", cols - 1);
    rc_html_text(f, ws->command ? ws->command : "(no command stored)");
    fputs("</code></td></tr>\n", f);
  }
  fputs("</table>\n", f);
}

static void rc_rep_prov_row(FILE *f, const char *k, const char *v) {
  fputs("<tr><th>", f);
  rc_html_text(f, k);
  fputs("</th><td style=\"white-space:pre-line\">", f);
  rc_html_text(f, v && v[0] ? v : "–");
  fputs("</td></tr>\n", f);
}

static void rc_rep_html_run(FILE *f, const rc_rep_sweep *w) {
  const rc_run_info *r = &w->run;
  char b[256];
  fputs("<h2 id=\"provenance\">Run provenance</h2>\n<table>\n", f);
  rc_rep_prov_row(f, "results database", w->db);
  rc_rep_prov_row(f, "parameter file", r->param_file);
  rc_rep_prov_row(f, "overrides (--set)", r->overrides);
  rc_rep_prov_row(f, "seed", r->seed);
  rc_rep_prov_row(f, "sampling plan", r->plan);
  snprintf(b, sizeof b, "%" PRId64, r->n_samples);
  rc_rep_prov_row(f, "N of the sweep", b);
  snprintf(b, sizeof b, "%d of %d: samples [%" PRId64 ", %" PRId64 "), %ld committed", r->shard_k,
           r->shard_n, r->first, r->end, w->n);
  rc_rep_prov_row(f, "shard", b);
  rc_rep_prov_row(f, "status", r->status);
  rc_rep_prov_row(f, "started (UTC)", r->start_time);
  rc_rep_prov_row(f, "finished (UTC)", r->end_time);
  rc_rep_prov_row(f, "railcal version", r->version);
  rc_rep_prov_row(f, "build flags", r->build_flags);
  fputs("</table>\n", f);
  if (r->param_text && r->param_text[0]) {
    fputs("<details><summary>the parameter file as it was</summary><pre>", f);
    rc_html_text(f, r->param_text);
    fputs("</pre></details>\n", f);
  }
  if (r->params_dump && r->params_dump[0]) {
    fputs(
        "<details><summary>the effective parameters (railcal params dump: a parameter "
        "file that reproduces the nominal run)</summary><pre>",
        f);
    rc_html_text(f, r->params_dump);
    fputs("</pre></details>\n", f);
  }
}

static void rc_rep_html_sweep(FILE *f, const rc_rep_ctx *c, const rc_rep_sweep *w) {
  char cap[600], r[48];
  rc_report_format_rate(w->frate, r, sizeof r);
  fputs("<h2 id=\"plots\">Plots</h2>\n<div class=\"figs\">\n", f);
  snprintf(cap, sizeof cap,
           "Failure rate (every sample that did not engage) over the spline alignment z "
           "(points per bin, band: 95 %% Wilson interval, dashed: the overall %s; one line "
           "per failure outcome when there are several).",
           r);
  rc_rep_figure(f, c, "blockout_vs_z", cap, false);
  rc_rep_figure(f, c, "t_engage_hist",
                w->engaged == w->n ? "How long the engagement takes: t_engage of every sample "
                                     "(all engaged), with its mean and p95."
                : w->engaged ? "How long the engagement takes: t_engage of the engaged samples "
                               "with its mean and p95; the samples that did not engage as one "
                               "stacked bar at the right."
                             : "No sample engaged: the bar counts the outcomes instead.",
                false);
  rc_rep_figure(f, c, "phase_times",
                "Where the time goes: mean time per phase for each outcome (phases that a "
                "sample never reached count as zero).",
                false);
  if (w->top >= 0) {
    snprintf(cap, sizeof cap,
             "t_engage against %s, the input with the strongest rank correlation, with the "
             "mean per bin.",
             w->in[w->top].key);
    rc_rep_figure(f, c, "t_engage_vs_input", cap, false);
  }
  rc_rep_figure(f, c, "blockout_by_input",
                "Failure rate against each spread input (one line per failure outcome when "
                "there are several): a trend says the spread matters, a flat line inside the "
                "band says it does not.",
                true);
  fputs("</div>\n", f);
  rc_rep_html_outcomes(f, w);
  rc_rep_html_stats(f, w);
  rc_rep_html_inputs(f, w);
  rc_rep_html_worst(f, w);
  rc_rep_html_worst_table(f, w);
}

/* ---- the report ---- */

/* the default title: the parameter file's name */
static void rc_rep_title(char *buf, size_t size, const rc_report_opts *o, const rc_rep_sweep *w,
                         const rc_rep_tune *t, const char *db) {
  if (o->title && o->title[0]) {
    snprintf(buf, size, "%s", o->title);
    return;
  }
  const char *pf = w && w->run.param_file ? w->run.param_file : NULL;
  const char *tf = t ? rc_rep_tune_param_file(t) : NULL;
  if (pf) {
    const char *slash = strrchr(pf, '/');
    snprintf(buf, size, "Block-out report: %s", slash ? slash + 1 : pf);
  } else if (tf && tf[0]) {
    const char *slash = strrchr(tf, '/');
    snprintf(buf, size, "Tuning report: %s", slash ? slash + 1 : tf);
  } else {
    const char *slash = strrchr(db, '/');
    snprintf(buf, size, "railcal report: %s", slash ? slash + 1 : db);
  }
}

rc_status rc_report_write(const char *db, const char *dir, const rc_report_opts *opts,
                          rc_report_result *res, rc_diag *diag) {
  rc_status st = RC_OK;
  rc_store *s = NULL;
  rc_rep_sweep *w = NULL;
  rc_rep_tune *tune = NULL;
  rc_rep_sobol *sobol = NULL;
  FILE *f = NULL;
  char gnuplot[PATH_MAX], tmp[PATH_MAX + 32];
  rc_report_opts defaults = {0};
  const rc_report_opts *o = opts ? opts : &defaults;

  memset(res, 0, sizeof *res);
  res->blockout_rate = res->blockout_lo = res->blockout_hi = NAN;
  res->failure_rate = res->failure_lo = res->failure_hi = NAN;
  res->z_p = res->z_lo = res->z_hi = NAN;
  diag->msg[0] = '\0';

  /* the database: a sweep, a tuning run or both */
  st = rc_store_open_read(db, true, &s, diag);
  if (st != RC_OK) goto cleanup;
  bool sweep = rc_store_has_table(s, "run") && rc_store_has_table(s, "samples");
  st = rc_rep_tune_load(s, &tune, diag);
  if (st == RC_OK) st = rc_rep_sobol_load(s, &sobol, diag);
  if (st != RC_OK) goto cleanup;
  if (!sweep && !tune) {
    st = rc_diag_fail(diag, RC_ERR_VALUE,
                     "%s holds neither a sweep (tables run and samples) nor a tuning run "
                     "(table tune_run): is it a railcal results database?",
                     db);
    goto cleanup;
  }
  if (sweep) {
    w = calloc(1, sizeof *w);
    if (!w) {
      st = rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory for the report of %s", db);
      goto cleanup;
    }
    w->db = db;
    st = rc_rep_load(s, w, o, diag);
    if (st != RC_OK) goto cleanup;
    if (w->n == 0 && tune) sweep = false;
  }

  /* gnuplot, then the directory */
  if (!rc_gnuplot_find(gnuplot, sizeof gnuplot)) {
    st = rc_diag_fail(diag, RC_ERR_INTERNAL, "%s", RC_GNUPLOT_MISSING);
    goto cleanup;
  }
  st = rc_mkdir_p(dir, diag);
  if (st != RC_OK) goto cleanup;
  rc_rep_ctx c = {s, dir, gnuplot, &res->plots, diag,
                  opts && opts->exe ? opts->exe : "railcal"};

  if (sweep && w->n > 0) {
    st = rc_rep_scatter_open(&c, w, o);
    if (st == RC_OK) st = rc_rep_stream(s, w, diag);
    if (st == RC_OK && w->tally) rc_rep_tally_bins(w);
    if (st == RC_OK) st = rc_rep_scatter_finish(&c, w);
    if (st != RC_OK) goto cleanup;
    rc_rep_where(w);
    st = rc_rep_plot_z(&c, w);
    if (st == RC_OK) st = rc_rep_plot_hist(&c, w);
    if (st == RC_OK) st = rc_rep_plot_phases(&c, w);
    if (st == RC_OK) st = rc_rep_plot_inputs(&c, w);
    if (st == RC_OK && sobol) st = rc_rep_sobol_plots(&c, sobol);
    if (st != RC_OK) goto cleanup;
  }
  if (tune) {
    st = rc_rep_tune_plots(&c, tune);
    if (st != RC_OK) goto cleanup;
  }

  /* the page, written beside and renamed into place */
  snprintf(res->html, sizeof res->html, "%s/report.html", dir);
  snprintf(tmp, sizeof tmp, "%s/.report.html.tmp", dir);
  f = fopen(tmp, "w");
  if (!f) {
    st = rc_diag_fail(diag, RC_ERR_IO, "cannot write %s: %s", tmp, strerror(errno));
    goto cleanup;
  }
  char title[512], now[32];
  rc_rep_title(title, sizeof title, o, sweep ? w : NULL, tune, db);
  time_t t = time(NULL);
  struct tm tm;
  gmtime_r(&t, &tm);
  strftime(now, sizeof now, "%Y-%m-%d %H:%M UTC", &tm);
  rc_html_begin(f, title);
  fputs("<h1>", f);
  rc_html_text(f, title);
  fputs("</h1>\n<p class=\"sub\">", f);
  rc_html_printf(f, "%s · report made %s by railcal", db, now);
  if (sweep && w->run.version) rc_html_printf(f, " · sweep by railcal %s", w->run.version);
  if (sweep && w->n > 0)
    fputs(
        " · <a href=\"#plots\">plots</a> · <a href=\"#outcomes\">outcomes</a> · <a "
        "href=\"#statistics\">statistics</a> · <a href=\"#inputs\">inputs</a> · <a "
        "href=\"#worst\">worst samples</a>",
        f);
  if (sweep && w->n > 0 && sobol) fputs(" · <a href=\"#sobol\">Sobol indices</a>", f);
  if (tune) fputs(" · <a href=\"#tuning\">tuning</a>", f);
  if (sweep) fputs(" · <a href=\"#provenance\">provenance</a>", f);
  fputs("</p>\n", f);
  if (sweep) {
    if (w->run.status && strcmp(w->run.status, "done") != 0) {
      fputs("<p class=\"note\">", f);
      bool running = strcmp(w->run.status, "running") == 0;
      rc_html_printf(
          f, "The sweep is %s: %ld of its %" PRId64 " samples are committed and reported here%s%s",
          running ? "still running (or was killed)" : w->run.status, w->n,
          w->run.end - w->run.first,
          running ? "; report again when it is done, or continue a killed one with `"
                  : " (continue it with `",
          c.exe);
      rc_html_printf(f, "%s", running ? " batch ... --resume`." : " batch ... --resume`).");
      fputs("</p>\n", f);
    }
    if (w->n > 0) {
      fputs("<div class=\"cards\">\n", f);
      rc_rep_cards(f, w);
      fputs("</div>\n", f);
    }
  }
  if (tune) {
    fputs("<div class=\"cards\">\n", f);
    rc_rep_tune_cards(f, tune);
    fputs("</div>\n", f);
  }
  if (sweep && w->n > 0) {
    rc_rep_html_sweep(f, &c, w);
    if (sobol) rc_rep_sobol_html(f, &c, sobol);
  } else if (sweep) {
    fputs("<p class=\"note\">The sweep has no committed samples yet.</p>\n", f);
  }
  if (tune) rc_rep_tune_html(f, &c, tune);
  if (sweep) rc_rep_html_run(f, w);
  fputs(
      "<footer><p>Every plot is NAME.png and NAME.svg with its data NAME.dat and its gnuplot "
      "script NAME.gp beside this page: edit the script and run <code "
      "style=\"display:inline\">gnuplot NAME.gp</code> in this directory to restyle it. "
      "Block-out intervals are 95 % Wilson score intervals.</p></footer>\n",
      f);
  rc_html_end(f);
  errno = 0;
  bool bad = fflush(f) != 0 || ferror(f) != 0;
  bad |= fclose(f) != 0;
  f = NULL;
  if (bad || rename(tmp, res->html) != 0) {
    /* a write that failed (a full disk): exit 1, nothing left as if complete */
    st = rc_diag_fail(diag, RC_ERR_WRITE, "cannot write %s: %s", res->html,
                      errno ? strerror(errno) : "write error");
    unlink(tmp);
    goto cleanup;
  }

  res->has_sweep = sweep && w->n > 0;
  res->has_tune = tune != NULL;
  if (w) {
    res->summary_used = w->sum_ok;
    res->n = w->n;
    res->failures = w->failures;
    res->failure_rate = w->frate;
    res->failure_lo = w->flo;
    res->failure_hi = w->fhi;
    res->blockouts = w->blockouts;
    res->blockout_rate = w->rate;
    res->blockout_lo = w->lo;
    res->blockout_hi = w->hi;
    if (w->z >= 0 && w->failures > 0) res->z_p = w->z_p;
    if (w->z >= 0 && w->failures > 0 && w->z_window) {
      const rc_rep_bins *b = &w->zt;
      res->z_lo = b->lo + w->zr_lo * b->w;
      res->z_hi = w->zr_hi + 1 == b->nb ? b->hi : b->lo + (w->zr_hi + 1) * b->w;
    }
  }
cleanup:
  if (f) {
    fclose(f);
    unlink(tmp);
  }
  rc_rep_sweep_free(w);
  rc_rep_tune_free(tune);
  rc_rep_sobol_free(sobol);
  rc_store_close(s);
  return st;
}

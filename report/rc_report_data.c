/* rc_report_data.c - the numbers of a sweep's report, from its results database:
 * the run, one aggregate query and one streaming pass over the samples, "where
 * in z" and which input moves the failure rate. Every statistic (quantiles,
 * Spearman, worst samples) comes from the summary (report/rc_report_summary.c).
 *
 * Memory stays bounded whatever the sweep's size: the aggregate query lets
 * SQLite count per outcome, the streaming pass only fills fixed-size bins and
 * writes the (thinned) scatter points straight into their data file. */
#include "report/rc_report_data.h"

#include <Random123/philox.h>
#include <gsl/gsl_cdf.h>
#include <stdint.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "batch/rc_stats.h"
#include "batch/rc_summary.h"
#include "core/rc_sim.h"

/* the phase columns of the breakdown, their names and colours */
const char *const rc_rep_phase_col[RC_REP_PHASES] = {"t_p1", "t_p2",    "t_p3",      "t_fly",
                                                            "t_p4", "t_stall", "t_override"};
const char *const rc_rep_phase_name[RC_REP_PHASES] = {"P1 pre-sync",
                                                             "P2 speed sync",
                                                             "P3 ring unblock",
                                                             "free fly",
                                                             "P4 indexing",
                                                             "stalled on a chamfer (within P4)",
                                                             "in OVERRIDE (within P4)"};
const char *const rc_rep_phase_color[RC_REP_PHASES] = {
    "#9ecae1", "#4292c6", "#fdae6b", "#bcbddc", "#74c476", "#d62728", "#7b4173"};

/* the metrics, from the one list */
#define RC_REP_METRIC_(name, unit, help) {#name, unit, help},
const rc_rep_metric_info rc_rep_metric[RC_REP_N_METRICS] = {RC_RESULT_METRICS(RC_REP_METRIC_)};
#undef RC_REP_METRIC_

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

int rc_rep_metric_index(const char *name) {
  for (int k = 0; k < RC_REP_N_METRICS; k++)
    if (strcmp(rc_rep_metric[k].name, name) == 0) return k;
  return -1;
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

/* ---- the aggregate query: per outcome counts, phase means, input ranges ---- */

/* one chunk's rows per outcome, added to the sums of the chunks before: counts,
 * t_engage range, phase sums (means at the end, rc_rep_aggregate), reached
 * phases, input ranges */
static int rc_rep_on_agg(void *user, int n, const char *const *names, const rc_store_value *v) {
  rc_rep_sweep *w = user;
  (void)names;
  (void)n;
  int o = v[0].text ? rc_enum_lookup(rc_outcome_names, v[0].text) : -1;
  if (o <= 0) {
    snprintf(w->bad_outcome, sizeof w->bad_outcome, "%s", v[0].text ? v[0].text : "(null)");
    return 1;
  }
  int c = 1;
  rc_rep_outcome *oc = &w->oc[o];
  const bool first = oc->count == 0;
  long count = (long)v[c++].num;
  oc->count += count;
  w->rows_read += (uint64_t)count;
  oc->n_t += (long)v[c++].num;
  double t_min = v[c++].num, t_max = v[c++].num;
  oc->t_min = first ? t_min : fmin(oc->t_min, t_min);
  oc->t_max = first ? t_max : fmax(oc->t_max, t_max);
  for (int k = 0; k < RC_REP_PHASES; k++) {
    double x = v[c++].num;
    oc->phase[k] += isfinite(x) ? x : 0.0;
    oc->reached[k] += (long)v[c++].num;
  }
  oc->unstalled += (long)v[c++].num;
  for (int j = 0; j < w->n_in; j++, c += 3) {
    rc_rep_input *in = &w->in[j];
    double mn = v[c].num, mx = v[c + 1].num;
    if (isfinite(mn) && (!isfinite(in->min) || mn < in->min)) in->min = mn;
    if (isfinite(mx) && (!isfinite(in->max) || mx > in->max)) in->max = mx;
    long np = (long)v[c + 2].num;
    if (np > 0) in->np += np;
  }
  return 0;
}

/* the progress of the reads (every RC_REP_PROGRESS_ROWS rows of the streaming pass) */
#define RC_REP_PROGRESS_ROWS 4096
static void rc_rep_progress(const rc_rep_sweep *w) {
  if (w->progress) w->progress(w->progress_user, w->rows_read, 2 * (uint64_t)w->rows);
}

/* the columns a query takes of each input */
typedef void rc_rep_cols_fn(FILE *q, const char *col);

/* "SELECT head, <cols of each input> FROM samples tail", each row to fn */
static rc_status rc_rep_samples_query(rc_store *s, const rc_rep_sweep *w, const char *head,
                                      rc_rep_cols_fn *cols, const char *tail,
                                      rc_store_row_fn fn, void *user, rc_diag *diag) {
  char *sql = NULL;
  size_t len = 0;
  FILE *q = open_memstream(&sql, &len);
  if (!q) return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory for the report's query");
  fprintf(q, "SELECT %s", head);
  for (int j = 0; j < w->n_in; j++) cols(q, w->in[j].col);
  fprintf(q, " FROM samples %s", tail);
  if (fclose(q) != 0 || !sql) {
    free(sql);
    return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory for the report's query");
  }
  rc_status st = rc_store_query(s, sql, NULL, 0, fn, user, diag);
  free(sql);
  return st;
}

static void rc_rep_cols_agg(FILE *q, const char *x) {
  fprintf(q, ", min(%s), max(%s), count(%s * t_engage)", x, x, x);
}

/* the rows of the samples table and its range of idx */
static int rc_rep_on_range(void *user, int n, const char *const *names, const rc_store_value *v) {
  (void)n;
  (void)names;
  double *r = user;
  for (int k = 0; k < 3; k++) r[k] = v[k].null ? NAN : v[k].num;
  return 0;
}

/* the aggregate query, in chunks of RC_REP_AGG_CHUNK idx values (so that a big
 * database shows its progress): per outcome counts, t_engage range, phase means
 * (a NULL phase time counted as 0), the rows with a time in each phase, the rows
 * with t_stall 0, input ranges */
#define RC_REP_AGG_CHUNK 65536.0
static rc_status rc_rep_aggregate(rc_store *s, rc_rep_sweep *w, rc_diag *diag) {
  double range[3] = {0.0, NAN, NAN};
  rc_status st = rc_store_query(s, "SELECT count(*), min(idx), max(idx) FROM samples", NULL, 0,
                                rc_rep_on_range, range, diag);
  if (st != RC_OK) return st;
  w->rows = isfinite(range[0]) ? (long)range[0] : 0;
  char head[2048];
  size_t o = (size_t)snprintf(head, sizeof head,
                              "outcome, count(*), count(t_engage), min(t_engage), max(t_engage)");
  for (int k = 0; k < RC_REP_PHASES && o < sizeof head; k++)
    o += (size_t)snprintf(head + o, sizeof head - o,
                          ", sum(coalesce(\"%s\", 0)), count(nullif(\"%s\" > 0, 0))",
                          rc_rep_phase_col[k], rc_rep_phase_col[k]);
  /* the rows that never stalled (a block-out among them ran out of time indexing) */
  if (o < sizeof head) snprintf(head + o, sizeof head - o, ", count(nullif(t_stall = 0, 0))");
  for (double a = range[1]; st == RC_OK && w->rows > 0 && a <= range[2]; a += RC_REP_AGG_CHUNK) {
    char tail[160];
    /* up to the last idx at the start: rows a live sweep commits meanwhile wait
     * for the next report, as they did with one query */
    double b = a + RC_REP_AGG_CHUNK - 1.0 < range[2] ? a + RC_REP_AGG_CHUNK - 1.0 : range[2];
    snprintf(tail, sizeof tail, "WHERE idx >= %.0f AND idx <= %.0f GROUP BY outcome", a, b);
    st = rc_rep_samples_query(s, w, head, rc_rep_cols_agg, tail, rc_rep_on_agg, w, diag);
    if (st == RC_OK && w->bad_outcome[0])
      st = rc_diag_fail(diag, RC_ERR_VALUE, "%s has samples with an unknown outcome \"%s\"",
                        w->db, w->bad_outcome);
    if (st == RC_OK) rc_rep_progress(w);
  }
  /* the block-outs that never stalled, of the stored rows (before a tally's counts) */
  w->blockouts_unstalled = w->oc[RC_OUTCOME_BLOCKOUT].unstalled;
  /* the phase sums into means per sample */
  for (int oi = 0; oi < RC_OUTCOME_COUNT_; oi++)
    for (int k = 0; k < RC_REP_PHASES; k++)
      w->oc[oi].phase[k] = w->oc[oi].count ? w->oc[oi].phase[k] / (double)w->oc[oi].count : 0.0;
  return st;
}

/* ---- the streaming pass: bins, histogram, scatter points ---- */

/* one scatter point of bin k: one in stride is drawn, and every failed sample;
 * the bin's extremes of t_engage are remembered to be drawn at the end */
static void rc_rep_scatter_point(rc_rep_sweep *w, int k, double x, double t, bool failed) {
  long i = w->seen++;
  double xs = x * w->in[w->top].scale, tm = t * 1e3;
  bool drawn = failed || i % w->stride == 0;
  if (drawn) {
    fprintf(w->scatter.dat, "%.7g %.7g\n", xs, tm);
    w->shown++;
  }
  for (int e = 0; e < 2; e++) {
    long c = w->ext_i[e][k];
    if (c >= 0 && (e == 0 ? !(tm < w->ext_t[e][k]) : !(tm > w->ext_t[e][k]))) continue;
    w->ext_i[e][k] = i;
    w->ext_x[e][k] = xs;
    w->ext_t[e][k] = tm;
    w->ext_drawn[e][k] = drawn;
  }
}

/* the bins' extremes the thinning left out, into the scatter's data */
void rc_rep_scatter_extremes(rc_rep_sweep *w) {
  for (int k = 0; k < RC_REP_MAX_BINS; k++)
    for (int e = 0; e < 2; e++) {
      if (w->ext_i[e][k] < 0 || w->ext_drawn[e][k]) continue;
      if (e == 1 && w->ext_i[1][k] == w->ext_i[0][k]) continue; /* one sample, written once */
      fprintf(w->scatter.dat, "%.7g %.7g\n", w->ext_x[e][k], w->ext_t[e][k]);
      w->shown++;
      w->extra++;
    }
}

static int rc_rep_on_sample(void *user, int n, const char *const *names, const rc_store_value *v) {
  rc_rep_sweep *w = user;
  (void)names;
  (void)n;
  if (++w->rows_read % RC_REP_PROGRESS_ROWS == 0) rc_rep_progress(w);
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
    if (j == w->top && w->scatter_open && has_t) rc_rep_scatter_point(w, k, x, t, bo);
  }
  return 0;
}

static void rc_rep_cols_plain(FILE *q, const char *x) { fprintf(q, ", %s", x); }

rc_status rc_rep_stream(rc_store *s, rc_rep_sweep *w, rc_diag *diag) {
  rc_status st = rc_rep_samples_query(s, w, "outcome, t_engage", rc_rep_cols_plain,
                                      "ORDER BY idx", rc_rep_on_sample, w, diag);
  if (st == RC_OK) rc_rep_progress(w);
  return st;
}

/* ---- a --keep failures sweep: what the stored failures do not say ---- */

/* the counts of every sample from the tally; the engaged samples'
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
}

/* after the streaming pass: the input bins' counts and the t_engage histogram
 * from the tally (the histogram from its 0.39 % bins: approximate) */
void rc_rep_tally_bins(rc_rep_sweep *w) {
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

/* the inputs of the run, in their key's documented unit (as the terminal
 * summary, the CSV export and the reproduction commands write them) */
static void rc_rep_inputs_init(rc_rep_sweep *w) {
  w->z = -1;
  w->top = -1;
  w->which = -1;
  w->n_in = w->run.n_inputs;
  for (int j = 0; j < w->n_in; j++) {
    rc_rep_input *in = &w->in[j];
    in->key = w->run.input_key[j] ? w->run.input_key[j] : "?";
    in->dist = w->run.input_dist[j] ? w->run.input_dist[j] : "";
    in->unit = w->run.input_unit[j] ? w->run.input_unit[j] : "";
    in->shown = in->unit;
    in->scale = 1.0;
    in->min = in->max = NAN;
    in->rho = NAN;
    in->mw_z = NAN;
    rc_rep_quote(in->col, sizeof in->col, in->key);
    in->cycle = strncmp(in->key, "cycle.", 6) == 0 || strcmp(in->dist, "cycle") == 0;
    if (strcmp(in->key, "scenario.z") == 0) w->z = j;
  }
}

/* counts and rates over the simulated samples (INVALID sets are not simulated),
 * and whether the summary table matches them */
static void rc_rep_rates(rc_rep_sweep *w) {
  for (int k = 1; k < RC_OUTCOME_COUNT_; k++) w->n += w->oc[k].count;
  w->engaged = w->oc[RC_OUTCOME_ENGAGED].count;
  w->blockouts = w->oc[RC_OUTCOME_BLOCKOUT].count;
  for (int k = 1; k < RC_OUTCOME_COUNT_; k++) {
    if (rc_outcome_is_simulated((rc_outcome)k)) w->simulated += w->oc[k].count;
    if (rc_outcome_is_failure((rc_outcome)k)) w->failures += w->oc[k].count;
  }
  rc_rate_ci(w->blockouts, w->simulated, &w->rate, &w->lo, &w->hi);
  rc_rate_ci(w->failures, w->simulated, &w->frate, &w->flo, &w->fhi);
  w->sum_ok = w->sum_present && w->sum_n == w->n;
  for (int k = 1; k < RC_OUTCOME_COUNT_ && w->sum_ok; k++)
    if (w->sum_count[k] != w->oc[k].count) w->sum_ok = false;
}

/* the input with the largest |Spearman rho| with t_engage: the scatter plot's */
static void rc_rep_correlations(rc_rep_sweep *w) {
  double best = -1.0;
  for (int j = 0; j < w->n_in; j++) {
    const rc_rep_input *in = &w->in[j];
    if (in->has_rho && isfinite(in->rho) && fabs(in->rho) > best) {
      best = fabs(in->rho);
      w->top = j;
    }
  }
}

/* the bins of every input and of the t_engage histogram */
static void rc_rep_bins_setup(rc_rep_sweep *w, const rc_report_opts *o) {
  int zb = o->z_bins > 0 ? o->z_bins : rc_rep_clamp(w->n / 50, 5, 48);
  int ib = o->input_bins > 0 ? o->input_bins : RC_SUMMARY_BINS; /* the terminal's */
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
}

/* a boolean key of a parameter dump (its lines "  key: true"): false when the
 * dump does not hold it (a run row of an older railcal, or none) */
static bool rc_rep_dump_true(const char *dump, const char *key) {
  size_t kn = strlen(key);
  for (const char *l = dump; l && *l;) {
    size_t n = strcspn(l, "\n"), i = strspn(l, " ");
    if (i < n && n - i > kn && strncmp(l + i, key, kn) == 0 && l[i + kn] == ':')
      return strncmp(l + i + kn + 1, " true", 5) == 0;
    l += n + (l[n] == '\n');
  }
  return false;
}

rc_status rc_rep_sweep_load(rc_store *s, rc_rep_sweep *w, const rc_report_opts *o,
                            rc_diag *diag) {
  rc_status st = rc_store_read_run(s, &w->run, diag);
  if (st == RC_OK) st = rc_store_is_prefix(s, w->run.first, &w->prefix, diag);
  if (st != RC_OK) return st;
  w->enforce_blocking = rc_rep_dump_true(w->run.params_dump, "enforce_blocking");
  w->progress = o->progress;
  w->progress_user = o->progress_user;
  rc_rep_inputs_init(w);

  /* the summary table, used when it matches the committed samples */
  st = rc_rep_summary_read(s, w, diag);
  if (st != RC_OK) return st;

  /* counts, phase means and input ranges in one aggregate query */
  st = rc_rep_aggregate(s, w, diag);
  if (st != RC_OK) return st;
  if (rc_store_keep(s) == RC_KEEP_FAILURES) {
    st = rc_store_tally(s, &w->tally, diag);
    if (st != RC_OK) return st;
    rc_rep_from_tally(w);
  }
  rc_rep_rates(w);

  /* every statistic from the summary: the stored one, or one built afresh */
  st = rc_rep_summary_use(s, w, o->exe ? o->exe : "railcal", diag);
  if (st != RC_OK) return st;
  rc_rep_correlations(w);
  rc_rep_bins_setup(w, o);
  return RC_OK;
}

/* Pearson's chi-square of a 2 x bins table (the bins with samples), rate p */
static double rc_rep_chi2_stat(const long *n, const long *cnt, int nb, double p) {
  double chi2 = 0.0;
  for (int i = 0; i < nb; i++) {
    if (!n[i]) continue;
    double e1 = (double)n[i] * p, e0 = (double)n[i] * (1.0 - p);
    double d1 = (double)cnt[i] - e1, d0 = (double)(n[i] - cnt[i]) - e0;
    chi2 += d1 * d1 / e1 + d0 * d0 / e0;
  }
  return chi2;
}

/* the Monte-Carlo permutation p-value of chi2_obs: each draw deals the m samples
 * of the rarer class (failures or successes) to the bins without replacement,
 * every remaining sample equally likely (the table's margins fixed, as Fisher's
 * exact test), from Philox counters of a fixed key: reproducible, no state.
 * p = (1 + draws with chi2 >= chi2_obs) / (1 + draws) */
static double rc_rep_perm_p(const long *n, int nb, long total, long k, double chi2_obs) {
  long m = k <= total - k ? k : total - k;
  bool rare_fail = k <= total - k;
  /* the draws: RC_REP_PERM_DRAWS unless a draw is dear (m x bins steps) */
  double cost = (double)m * (double)nb;
  long draws = RC_REP_PERM_DRAWS;
  if (cost * (double)draws > RC_REP_PERM_BUDGET) draws = (long)(RC_REP_PERM_BUDGET / cost);
  if (draws < RC_REP_PERM_MIN_DRAWS) draws = RC_REP_PERM_MIN_DRAWS;
  double p = (double)k / (double)total, tol = 1e-9 * (chi2_obs > 1.0 ? chi2_obs : 1.0);
  long ge = 0;
  for (long d = 0; d < draws; d++) {
    long rem[RC_REP_MAX_BINS], got[RC_REP_MAX_BINS] = {0}, left = total;
    for (int i = 0; i < nb; i++) rem[i] = n[i];
    philox4x32_ctr_t c = {{0u, (uint32_t)d, (uint32_t)((uint64_t)d >> 32), 0u}};
    philox4x32_key_t key = {{RC_REP_PERM_KEY, 0u}};
    philox4x32_ctr_t r = {{0u}};
    for (long j = 0; j < m; j++) {
      if ((j & 3) == 0) {
        c.v[0] = (uint32_t)(j >> 2);
        r = philox4x32(c, key);
      }
      /* a uniform slot of the left ones (Lemire's multiply: bias < left / 2^32) */
      long s = (long)(((uint64_t)r.v[j & 3] * (uint64_t)left) >> 32), b = 0;
      while (s >= rem[b]) s -= rem[b++];
      rem[b]--;
      got[b]++;
      left--;
    }
    if (!rare_fail)
      for (int i = 0; i < nb; i++) got[i] = n[i] - got[i];
    ge += rc_rep_chi2_stat(n, got, nb, p) >= chi2_obs - tol;
  }
  return (double)(1 + ge) / (double)(1 + draws);
}

/* the p-value of the test that every bin has the same failure rate (homogeneity
 * of a 2 x bins table, Pearson's chi-square statistic): the asymptotic
 * chi-square p when every expected count (failures and successes of every bin
 * with samples) is at least RC_REP_MIN_EXPECTED, else the Monte-Carlo
 * permutation p-value (rc_rep_perm_p), valid for any counts; 1 when the rate is
 * 0 or 1 everywhere or only one bin has samples; *perm: the p is the permutation
 * test's */
static double rc_rep_chi2_test(const rc_rep_bins *b, const long *cnt, bool *perm) {
  long n = 0, k = 0, n_min = 0;
  *perm = false;
  int used = 0;
  for (int i = 0; i < b->nb; i++) {
    n += b->n[i];
    k += cnt[i];
    used += b->n[i] > 0;
    if (b->n[i] > 0 && (n_min == 0 || b->n[i] < n_min)) n_min = b->n[i];
  }
  if (n == 0 || k == 0 || k == n || used < 2) return 1.0;
  double p = (double)k / (double)n;
  double chi2 = rc_rep_chi2_stat(b->n, cnt, b->nb, p);
  double e_min = (double)n_min * (p < 0.5 ? p : 1.0 - p);
  if (e_min >= RC_REP_MIN_EXPECTED) return gsl_cdf_chisq_Q(chi2, (double)(used - 1));
  *perm = true;
  return rc_rep_perm_p(b->n, b->nb, n, k, chi2);
}

double rc_rep_chi2_counts(const rc_rep_bins *b, const long *cnt) {
  bool perm;
  return rc_rep_chi2_test(b, cnt, &perm);
}

/* all failures together */
static double rc_rep_chi2_p(const rc_rep_bins *b) { return rc_rep_chi2_counts(b, b->bo); }

/* a ranks before b for "which spread moves it most": the smaller p, and among
 * p-values at or below RC_REP_P_TIE (one tie: beyond what the test resolves)
 * the larger Mann-Whitney |z| (the terminal's "points at"), then the wider
 * range of bin rates, then the key's order */
static bool rc_rep_moves_more(const rc_rep_input *a, const rc_rep_input *b) {
  bool ta = a->chi2_p <= RC_REP_P_TIE, tb = b->chi2_p <= RC_REP_P_TIE;
  if (!(ta && tb)) return a->chi2_p < b->chi2_p;
  double za = isfinite(a->mw_z) ? a->mw_z : -1.0, zb = isfinite(b->mw_z) ? b->mw_z : -1.0;
  if (za != zb) return za > zb;
  return a->bo_max - a->bo_min > b->bo_max - b->bo_min;
}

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

/* after the streaming pass: where the failure rate is highest, and which spread
 * input moves it most (the smallest chi-square p-value below RC_REP_ALPHA, ties
 * at the test's floor broken as rc_rep_moves_more says; a drive
 * cycle's conditions are not spreads: its own section rates them) */
void rc_rep_where(rc_rep_sweep *w) {
  w->z_p = NAN;
  if (w->z >= 0) rc_rep_z_where(w);
  w->which = -1;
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
    in->chi2_p = j == w->z ? w->z_p : rc_rep_chi2_test(&in->bins, in->bins.bo, &in->perm);
    if (j != w->z && !in->cycle && in->bo_max_bin >= 0 && in->chi2_p < RC_REP_ALPHA &&
        (w->which < 0 || rc_rep_moves_more(in, &w->in[w->which])))
      w->which = j;
  }
  /* the spreads tied with it (p <= RC_REP_P_TIE too), strongest first: the card
   * names them, so the key order of the file decides nothing */
  w->n_tied = 0;
  if (w->which < 0 || !(w->in[w->which].chi2_p <= RC_REP_P_TIE)) return;
  for (int j = 0; j < w->n_in; j++) {
    const rc_rep_input *in = &w->in[j];
    if (j == w->which || j == w->z || in->cycle || in->bo_max_bin < 0 ||
        !(in->chi2_p <= RC_REP_P_TIE))
      continue;
    int at = w->n_tied++;
    while (at > 0 && rc_rep_moves_more(in, &w->in[w->tied[at - 1]])) {
      w->tied[at] = w->tied[at - 1];
      at--;
    }
    w->tied[at] = j;
  }
}

void rc_rep_sweep_free(rc_rep_sweep *w) {
  if (!w) return;
  for (int i = 0; i < RC_REP_WORST; i++) free(w->worst[i].command);
  rc_plot_abort(&w->scatter);
  rc_run_info_free(&w->run);
  free(w);
}

/* the failure outcomes that occur, in enum order */
int rc_rep_failing(const rc_rep_sweep *w, int *list) {
  int m = 0;
  for (int o = 1; o < RC_OUTCOME_COUNT_; o++)
    if (rc_outcome_is_failure((rc_outcome)o) && w->oc[o].count) list[m++] = o;
  return m;
}

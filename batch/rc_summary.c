/* rc_summary.c - sweep statistics from the results database (the text and JSON
 * output: rc_summary_print.c). */
#include "batch/rc_summary.h"
#include "params/rc_units.h"

#include "batch/rc_pages.h"
#include "batch/rc_sampler.h"
#include "batch/rc_sweep.h"

#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

_Static_assert(RC_TALLY_BINS == RC_SUMMARY_BINS, "the tally's input bins are the summary's");
_Static_assert(RC_OUTCOME_COUNT_ <= 256, "an outcome is held in one byte (rc_outcome_byte)");

/* an outcome as the statistics hold it after the first scan: one byte a
 * sample instead of the enum's four (30 MB less for 10^7 samples) */
typedef unsigned char rc_outcome_byte;

#define RC_METRIC_NAME_(name, unit, help) #name,
#define RC_METRIC_UNIT_(name, unit, help) unit,
const char *const rc_metric_names[RC_METRIC_COUNT] = {RC_RESULT_METRICS(RC_METRIC_NAME_)};
const char *const rc_metric_units[RC_METRIC_COUNT] = {RC_RESULT_METRICS(RC_METRIC_UNIT_)};
#undef RC_METRIC_NAME_
#undef RC_METRIC_UNIT_

void rc_shell_word(char *buf, size_t size, const char *w) {
  bool safe = *w != '\0';
  for (const char *c = w; *c; c++)
    if (!strchr("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789._-+=/:,", *c))
      safe = false;
  size_t len = strlen(buf);
  if (safe) {
    snprintf(buf + len, size - len, "%s", w);
    return;
  }
  snprintf(buf + len, size - len, "'");
  for (const char *c = w; *c; c++) {
    len = strlen(buf);
    if (*c == '\'')
      snprintf(buf + len, size - len, "'\\''");
    else
      snprintf(buf + len, size - len, "%c", *c);
  }
  len = strlen(buf);
  snprintf(buf + len, size - len, "'");
}

static void rc_append(char *buf, size_t size, const char *text) {
  size_t len = strlen(buf);
  snprintf(buf + len, size - len, "%s", text);
}

/* the command that reproduces one sample alone */
static void rc_repro_command(const rc_repro *r, const rc_spread_set *sp, const rc_worst *w,
                             char *buf, size_t size) {
  buf[0] = '\0';
  rc_shell_word(buf, size, r->exe ? r->exe : "railcal");
  rc_append(buf, size, " sim ");
  rc_shell_word(buf, size, r->param_file);
  for (int i = 0; i < r->n_sets; i++) {
    rc_append(buf, size, " --set ");
    rc_shell_word(buf, size, r->sets[i]);
  }
  for (int j = 0; j < sp->n; j++) {
    /* the value in the key's documented unit, and that unit written out: the
     * parser leaves a number in its documented unit untouched */
    char set[256];
    const char *u = rc_param_infos[sp->s[j].id].unit;
    bool bare = strcmp(u, "-") == 0 || strcmp(u, "steps") == 0;
    snprintf(set, sizeof set, "%s=%.17g%s%s", sp->s[j].path, w->input[j], bare ? "" : " ",
             bare ? "" : u);
    rc_append(buf, size, " --set ");
    rc_shell_word(buf, size, set);
  }
  if (r->failures) {
    rc_append(buf, size, " --failures ");
    rc_shell_word(buf, size, r->failures);
  }
  if (r->noise) {
    char tail[96];
    snprintf(tail, sizeof tail, " --seed %llu --sample %llu", (unsigned long long)r->seed,
             (unsigned long long)w->index);
    rc_append(buf, size, tail);
  }
}

/* outcome counts in equal bins over [lo, hi] */
static void rc_bins(const double *x, const rc_outcome_byte *o, size_t n, double lo, double hi,
                    rc_bin *bins) {
  double w = (hi - lo) / RC_SUMMARY_BINS;
  for (int b = 0; b < RC_SUMMARY_BINS; b++) {
    bins[b] = (rc_bin){.lo = lo + b * w, .hi = b + 1 == RC_SUMMARY_BINS ? hi : lo + (b + 1) * w};
  }
  for (size_t i = 0; i < n; i++) {
    if (!isfinite(x[i]) || !rc_outcome_is_simulated(o[i])) continue;
    int b = w > 0 ? (int)floor((x[i] - lo) / w) : 0;
    if (b < 0) b = 0;
    if (b >= RC_SUMMARY_BINS) b = RC_SUMMARY_BINS - 1;
    bins[b].n++;
    bins[b].count[o[i]]++;
    bins[b].failures += rc_outcome_is_failure(o[i]);
    bins[b].blockouts += o[i] == RC_OUTCOME_BLOCKOUT;
  }
  for (int b = 0; b < RC_SUMMARY_BINS; b++) {
    rc_rate_ci(bins[b].failures, bins[b].n, &bins[b].rate, &bins[b].ci_lo, &bins[b].ci_hi);
    bins[b].blockout_rate = bins[b].n ? (double)bins[b].blockouts / (double)bins[b].n : NAN;
  }
}

/* rc_bins with the strata weights w[] of a stratified sweep: n, failures and the
 * counts stay counts, the rates are weighted (rc_rate_ci_weighted: Wilson with
 * Kish's effective sample size of the bin) */
static void rc_bins_weighted(const double *x, const rc_outcome_byte *o, const double *w, size_t n,
                             double lo, double hi, rc_bin *bins) {
  double wn[RC_SUMMARY_BINS] = {0}, wsq[RC_SUMMARY_BINS] = {0}, wf[RC_SUMMARY_BINS] = {0},
         wb[RC_SUMMARY_BINS] = {0};
  double bw = (hi - lo) / RC_SUMMARY_BINS;
  rc_bins(x, o, n, lo, hi, bins);
  for (size_t i = 0; i < n; i++) {
    if (!isfinite(x[i]) || !rc_outcome_is_simulated(o[i])) continue;
    int b = bw > 0 ? (int)floor((x[i] - lo) / bw) : 0;
    if (b < 0) b = 0;
    if (b >= RC_SUMMARY_BINS) b = RC_SUMMARY_BINS - 1;
    wn[b] += w[i];
    wsq[b] += w[i] * w[i];
    if (rc_outcome_is_failure(o[i])) wf[b] += w[i];
    if (o[i] == RC_OUTCOME_BLOCKOUT) wb[b] += w[i];
  }
  for (int b = 0; b < RC_SUMMARY_BINS; b++) {
    rc_rate_ci_weighted(wf[b], wn[b], wsq[b], &bins[b].rate, &bins[b].ci_lo, &bins[b].ci_hi);
    bins[b].blockout_rate = wn[b] > 0 ? wb[b] / wn[b] : NAN;
  }
}

/* the bins of input j from a tally: its fixed edges and exact counts */
static void rc_tally_bins(const rc_tally *t, int j, rc_bin *bins) {
  double lo = t->lo[j], hi = t->hi[j], w = (hi - lo) / RC_SUMMARY_BINS;
  for (int b = 0; b < RC_SUMMARY_BINS; b++) {
    rc_bin *bn = &bins[b];
    *bn = (rc_bin){.lo = lo + b * w, .hi = b + 1 == RC_SUMMARY_BINS ? hi : lo + (b + 1) * w};
    for (int o = 0; o < RC_OUTCOME_COUNT_; o++) {
      long c = (long)t->bin[j][b][o];
      bn->count[o] = c;
      bn->n += c;
      if (rc_outcome_is_failure((rc_outcome)o)) bn->failures += c;
      if (o == RC_OUTCOME_BLOCKOUT) bn->blockouts += c;
    }
    rc_rate_ci(bn->failures, bn->n, &bn->rate, &bn->ci_lo, &bn->ci_hi);
    bn->blockout_rate = bn->n ? (double)bn->blockouts / (double)bn->n : NAN;
  }
}

/* --keep failures: where each failure class sits in each input, from the stored
 * failures alone. A sample's percentile among all samples is estimated by its
 * point u in the unit cube (the input is the inverse CDF at u, so u = F(x), the
 * population percentile) instead of its rank among the samples; z as usual */
static rc_status rc_tally_positions(rc_store *store, const rc_spread_set *spread,
                                    const rc_outcome *oc, const double *idx, size_t n,
                                    rc_summary *out, rc_diag *diag) {
  rc_run_info run = {0};
  rc_sampler smp;
  rc_status st = rc_store_read_run(store, &run, diag);
  int plan = st == RC_OK && run.plan ? rc_enum_lookup(rc_plan_names, run.plan) : -1;
  uint64_t seed = run.seed ? strtoull(run.seed, NULL, 10) : 0;
  if (st == RC_OK && plan < 0) st = rc_diag_fail(diag, RC_ERR_IO, "the run's plan \"%s\" is unknown", run.plan ? run.plan : "");
  if (st == RC_OK)
    st = rc_sampler_init(&smp, (rc_plan)plan, seed, (uint64_t)run.n_samples,
                         spread->n > 0 ? spread->n : 1, diag);
  rc_run_info_free(&run);
  if (st != RC_OK) return st;
  double sum[RC_OUTCOME_COUNT_][RC_SPREAD_MAX] = {{0}};
  long k[RC_OUTCOME_COUNT_] = {0};
  double u[RC_PLAN_MAX_DIMS];
  for (size_t i = 0; i < n; i++) {
    if (!rc_outcome_is_failure(oc[i])) continue;
    rc_sampler_point(&smp, (uint64_t)idx[i], u);
    k[oc[i]]++;
    for (int j = 0; j < spread->n; j++) sum[oc[i]][j] += u[j];
  }
  for (int o = 0; o < RC_OUTCOME_COUNT_; o++) {
    if (!k[o]) continue;
    for (int j = 0; j < spread->n; j++) {
      double pct = sum[o][j] / (double)k[o];
      out->input[j].pos[o] = (rc_class_pos){pct, (pct - 0.5) * sqrt(12.0 * (double)k[o])};
    }
  }
  return RC_OK;
}

/* worse first: failures before the rest; among failures the k-th of each class
 * before the (k+1)-th of any (so that every class that occurs is among the worst),
 * then by outcome and index; the rest by the longest t_engage, then index */
typedef struct rc_rank_key {
  bool fail;
  long nth;          /* rank within its outcome (failures) */
  rc_outcome o;
  double t;
  uint64_t i;
} rc_rank_key;

static bool rc_worse(const rc_rank_key *a, const rc_rank_key *b) {
  if (a->fail != b->fail) return a->fail;
  if (a->fail) {
    if (a->nth != b->nth) return a->nth < b->nth;
    if (a->o != b->o) return a->o < b->o;
    return a->i < b->i;
  }
  bool ea = a->o == RC_OUTCOME_ENGAGED, eb = b->o == RC_OUTCOME_ENGAGED;
  if (ea != eb) return !ea;
  if (!ea) return a->o != b->o ? a->o < b->o : a->i < b->i;
  if (a->t != b->t) return a->t > b->t;
  return a->i < b->i;
}

/* counts per outcome (from the tally with --keep failures: the stored rows are
 * the failures) and the rates over the simulated samples */
static rc_status rc_summary_counts(rc_store *store, const rc_outcome *oc, size_t n,
                                   const rc_tally **tally, rc_summary *out, rc_diag *diag) {
  out->n = (long)n;
  out->keep = rc_store_keep(store);
  if (out->keep == RC_KEEP_FAILURES) {
    rc_status st = rc_store_tally(store, tally, diag);
    if (st != RC_OK) return st;
    out->quantile_rel_err = RC_TALLY_REL_ERR;
    out->n = 0;
    for (int o = 0; o < RC_OUTCOME_COUNT_; o++) {
      out->count[o] = (long)(*tally)->outcome[o];
      out->n += out->count[o];
    }
  } else {
    for (size_t i = 0; i < n; i++) out->count[oc[i]]++;
  }
  for (int o = 0; o < RC_OUTCOME_COUNT_; o++) {
    if (rc_outcome_is_simulated((rc_outcome)o)) out->simulated += out->count[o];
    if (rc_outcome_is_failure((rc_outcome)o)) out->failures += out->count[o];
  }
  for (int o = 0; o < RC_OUTCOME_COUNT_; o++)
    rc_rate_ci(out->count[o], out->simulated, &out->rate[o], &out->rate_lo[o], &out->rate_hi[o]);
  rc_rate_ci(out->failures, out->simulated, &out->failure_rate, &out->failure_lo,
             &out->failure_hi);
  out->blockout_rate = out->rate[RC_OUTCOME_BLOCKOUT];
  out->blockout_lo = out->rate_lo[RC_OUTCOME_BLOCKOUT];
  out->blockout_hi = out->rate_hi[RC_OUTCOME_BLOCKOUT];
  return RC_OK;
}

/* the rows of the worst samples (rc_worse order) into pick; their count */
static int rc_summary_pick_worst(const rc_outcome *oc, const double *t_engage, size_t n,
                                 size_t *pick) {
  int nw = 0;
  rc_rank_key key[RC_SUMMARY_WORST];
  long seen[RC_OUTCOME_COUNT_] = {0};
  for (size_t i = 0; i < n; i++) {
    rc_rank_key k = {.fail = rc_outcome_is_failure(oc[i]), .nth = seen[oc[i]]++, .o = oc[i],
                     .t = t_engage[i], .i = i};
    int pos = nw;
    while (pos > 0 && rc_worse(&k, &key[pos - 1])) pos--;
    if (pos >= RC_SUMMARY_WORST) continue;
    int last = nw < RC_SUMMARY_WORST ? nw : RC_SUMMARY_WORST - 1;
    for (int q = last; q > pos; q--) {
      pick[q] = pick[q - 1];
      key[q] = key[q - 1];
    }
    pick[pos] = i;
    key[pos] = k;
    if (nw < RC_SUMMARY_WORST) nw++;
  }
  return nw;
}

/* what every column's statistics share: the first scan's columns, the
 * worst samples, t_engage's ranks for Spearman, a scratch per thread */
typedef struct rc_input_work {
  const rc_spread_set *spread;
  const rc_tally *tally;    /* --keep failures */
  const rc_outcome_byte *oc;
  const double *t_engage;   /* t_engage of the first ns rows (Spearman's, the ranks') */
  double *te_metric;        /* the whole t_engage column until its metric's scan takes it */
  size_t n;                 /* rows */
  size_t ns;                /* samples of Spearman and the ranks */
  double *yrank;            /* t_engage's ranks over its numbers among the ns */
  size_t ny;
  bool ranks_due;           /* yrank still to compute (in the first columns' region) */
  const size_t *pick;       /* the worst samples' rows */
  const double *weight;     /* a stratified sweep's weight of each row (stratum
                               probability / simulated samples in it, 0: not
                               simulated); NULL: plain statistics */
  bool nomem;               /* a weighted statistic ran out of memory */
  int threads;
  void **scratch;           /* per thread: rc_spearman_scratch(ns) */
  double **rank;            /* per thread: ns, when a failure occurs */
  bool **in_class;          /* per thread: ns, when a failure occurs */
} rc_input_work;

/* the worst samples' values of input j (true) */
static bool rc_summary_worst_inputs(const rc_input_work *iw, int j, const double *v,
                                    rc_summary *out) {
  for (int w = 0; w < out->n_worst; w++) out->worst[w].input[j] = v[iw->pick[w]];
  return true;
}

/* input j from its column v: its bins, Spearman with t_engage, where each
 * failure class sits in it, the worst samples' values (thread t's scratch) */
static bool rc_summary_input(const rc_input_work *iw, int t, int j, const double *v,
                             rc_summary *out) {
  const rc_spread *sp = &iw->spread->s[j];
  rc_input_bins *ib = &out->input[j];
  size_t nv = iw->n;
  double lo = INFINITY, hi = -INFINITY;
  for (size_t i = 0; i < nv; i++) {
    if (v[i] < lo) lo = v[i];
    if (v[i] > hi) hi = v[i];
  }
  /* z over its whole pitch, other inputs over their distribution's bounds */
  if (sp->kind == RC_DIST_UNIFORM || sp->kind == RC_DIST_TRUNCNORMAL) {
    lo = sp->lo;
    hi = sp->hi;
  }
  if (nv == 0) lo = hi = 0.0;
  size_t nr = iw->ns < nv ? iw->ns : nv;
  if (iw->tally) {
    rc_tally_bins(iw->tally, j, ib->bin);
    ib->rho = NAN;
  } else {
    if (iw->weight) rc_bins_weighted(v, iw->oc, iw->weight, nv, lo, hi, ib->bin);
    else rc_bins(v, iw->oc, nv, lo, hi, ib->bin);
    /* Spearman stays plain (unweighted: a rank correlation over the samples drawn) */
    ib->rho = rc_spearman_ranked(v, iw->t_engage, nr, iw->yrank, iw->ny, iw->scratch[t]);
  }
  if (iw->tally) return rc_summary_worst_inputs(iw, j, v, out); /* positions: the tally's */
  if (iw->rank && nr > 0) {
    double *rank = iw->rank[t];
    bool *in_class = iw->in_class[t];
    /* weighted: each sample's weighted mid-percentile (rank holds them) */
    if (iw->weight) rc_weighted_percentiles(v, iw->weight, nr, rank, iw->scratch[t]);
    else rc_ranks(v, nr, rank, iw->scratch[t]);
    for (int o = 0; o < RC_OUTCOME_COUNT_; o++) {
      if (!rc_outcome_is_failure((rc_outcome)o) || !out->count[o]) continue;
      for (size_t i = 0; i < nr; i++) in_class[i] = iw->oc[i] == (rc_outcome)o;
      long k;
      double k_eff;
      if (iw->weight)
        rc_class_percentile_weighted(rank, iw->weight, in_class, nr, &ib->pos[o].pct,
                                     &ib->pos[o].z, &k, &k_eff);
      else
        rc_class_percentile(rank, in_class, nr, &ib->pos[o].pct, &ib->pos[o].z, &k);
    }
  }
  return rc_summary_worst_inputs(iw, j, v, out);
}

/* the column data a scan may hold (idx counted in the first): N samples are
 * read max(1, this / 8N) columns a scan besides outcomes and t_engage */
#define RC_SUMMARY_SCAN_BYTES ((size_t)64 << 20)

/* the columns of the statistics in the order read: every metric (none with a
 * tally; metric 0, t_engage, a copy of the first scan's), then every input */
typedef struct rc_column_plan {
  const char *name[RC_METRIC_COUNT + RC_SPREAD_MAX];
  int n, n_metric;
  int per_scan, first;      /* columns a scan; in the first one (beside idx) */
} rc_column_plan;

static void rc_column_plan_init(rc_column_plan *cp, const rc_spread_set *spread, bool tally,
                                size_t rows) {
  cp->n = 0;
  for (int k = 0; k < RC_METRIC_COUNT && !tally; k++) cp->name[cp->n++] = rc_metric_names[k];
  cp->n_metric = cp->n;
  for (int j = 0; j < spread->n; j++) cp->name[cp->n++] = spread->s[j].path;
  size_t per = RC_SUMMARY_SCAN_BYTES / (8 * (rows ? rows : 1));
  cp->per_scan = per < 1 ? 1 : per > (size_t)cp->n ? cp->n : (int)per;
  cp->first = per < 1 ? 0 : per - 1 > (size_t)cp->n ? cp->n : (int)(per - 1);
}

/* the names of columns [c0, c0 + k) that a scan reads (t_engage's metric is
 * copied); their count */
static int rc_plan_sql_names(const rc_column_plan *cp, int c0, int k, const char **names) {
  int m = 0;
  for (int c = c0; c < c0 + k; c++)
    if (c != 0 || cp->n_metric == 0) names[m++] = cp->name[c];
  return m;
}

/* the values of columns [c0, c0 + k) into v[0 .. k): read[] in order, t_engage's
 * metric the first scan's column, moved out of *te (no copy: Spearman keeps
 * its own first rows); false when it is gone */
static bool rc_plan_place(const rc_column_plan *cp, int c0, int k, double *const *read,
                          double **te, double **v) {
  int m = 0;
  bool ok = true;
  for (int c = c0; c < c0 + k; c++) {
    if (c != 0 || cp->n_metric == 0) {
      v[c - c0] = read[m++];
      continue;
    }
    v[c - c0] = *te;
    *te = NULL;
    ok = ok && v[c - c0];
  }
  return ok;
}

/* the statistics of columns [c0, c0 + k) of the plan (v[c] the values of column
 * c0 + c; a metric's are sorted in place), in parallel on the work's threads:
 * t_engage's ranks (when due) on one thread while the others start on the
 * metrics, then the inputs, which need the ranks */
/* the block-outs among n rows whose t_stall is 0 (never stalled) */
static long rc_unstalled_blockouts(const rc_outcome_byte *oc, const rc_outcome *o4,
                                   const double *t_stall, size_t n) {
  long c = 0;
  for (size_t i = 0; i < n; i++)
    c += (oc ? oc[i] : (rc_outcome_byte)o4[i]) == RC_OUTCOME_BLOCKOUT && t_stall[i] == 0.0;
  return c;
}

/* where t_stall is among the metrics */
static int rc_t_stall_metric(void) {
  for (int k = 0; k < RC_METRIC_COUNT; k++)
    if (strcmp(rc_metric_names[k], "t_stall") == 0) return k;
  return -1;
}

static void rc_summary_columns(const rc_column_plan *cp, rc_input_work *iw, int c0, int k,
                               double *const *v, rc_summary *out) {
  const int metrics = c0 >= cp->n_metric ? 0 : cp->n_metric - c0 < k ? cp->n_metric - c0 : k;
  /* before the statistics sort the column: the block-outs that never stalled */
  const int ts = rc_t_stall_metric();
  if (iw->oc && out->count[RC_OUTCOME_BLOCKOUT] > 0 && ts >= c0 && ts < c0 + metrics)
    out->blockouts_unstalled = rc_unstalled_blockouts(iw->oc, NULL, v[ts - c0], iw->n);
  const bool ranks = iw->ranks_due;
  iw->ranks_due = false;
#pragma omp parallel num_threads(iw->threads)
  {
    if (ranks) {
#pragma omp single nowait
      iw->ny = rc_spearman_y_ranks(iw->t_engage, iw->ns, iw->yrank,
                                   iw->scratch[omp_get_thread_num()]);
    }
#pragma omp for schedule(dynamic, 1) nowait
    for (int c = 0; c < metrics; c++) {
      if (!iw->weight) rc_describe_values(v[c], iw->n, &out->metric[c0 + c]);
      else if (!rc_describe_weighted(v[c], iw->weight, iw->n, &out->metric[c0 + c])) {
#pragma omp atomic write
        iw->nomem = true;
      }
    }
#pragma omp barrier
#pragma omp for schedule(dynamic, 1)
    for (int c = metrics; c < k; c++)
      rc_summary_input(iw, omp_get_thread_num(), c0 + c - cp->n_metric, v[c], out);
  }
}

/* the per-thread scratch of the inputs' statistics; false when out of memory */
static bool rc_work_alloc(rc_input_work *iw, bool failures) {
  int T = iw->threads;
  iw->scratch = calloc((size_t)T, sizeof *iw->scratch);
  iw->rank = failures ? calloc((size_t)T, sizeof *iw->rank) : NULL;
  iw->in_class = failures ? calloc((size_t)T, sizeof *iw->in_class) : NULL;
  bool ok = iw->scratch && (!failures || (iw->rank && iw->in_class));
  for (int t = 0; ok && t < T; t++) {
    ok = (iw->scratch[t] = malloc(rc_spearman_scratch(iw->ns) + 1)) != NULL;
    if (ok && failures)
      ok = (iw->rank[t] = malloc(iw->ns * sizeof **iw->rank + 1)) &&
           (iw->in_class[t] = malloc(iw->ns * sizeof **iw->in_class + 1));
  }
  return ok;
}

static void rc_work_free(rc_input_work *iw) {
  for (int t = 0; t < iw->threads; t++) {
    free(iw->scratch ? iw->scratch[t] : NULL);
    free(iw->rank ? iw->rank[t] : NULL);
    free(iw->in_class ? iw->in_class[t] : NULL);
  }
  free(iw->scratch);
  free(iw->rank);
  free(iw->in_class);
  free((void *)iw->yrank);
}

/* what the first scan's outcomes and t_engage become for the rest: the outcomes
 * a byte each (packed in place, the block shrunk), t_engage whole only for its
 * metric (sorted in place there, freed at once with a tally) and its first ns
 * rows apart for Spearman and the ranks (RC_SPEARMAN_MAX caps ns): 11 bytes a
 * sample less than the enums and a copy of the column; false when out of memory */
static bool rc_summary_shrink(const rc_column_plan *cp, rc_input_work *iw, rc_outcome *oc4,
                              rc_outcome_byte **oc, double **te) {
  const size_t n = iw->n;
  rc_outcome_byte *ob = (rc_outcome_byte *)oc4;
  for (size_t i = 0; i < n; i++) ob[i] = (rc_outcome_byte)oc4[i]; /* byte i <= 4 i: in place */
  rc_outcome_byte *shrunk = realloc(ob, n + 1);
  *oc = shrunk ? shrunk : ob;
  iw->ns = n < RC_SPEARMAN_MAX ? n : RC_SPEARMAN_MAX;
  double *head = malloc(iw->ns * sizeof *head + 1);
  if (head) memcpy(head, *te, iw->ns * sizeof *head);
  iw->te_metric = *te;
  *te = head;
  if (cp->n_metric == 0) {
    free(iw->te_metric);
    iw->te_metric = NULL;
  }
  return head != NULL;
}

/* a stratified sweep (the run's plan and its stored "strata: " study line, every
 * row kept): its estimate into out->strata and each row's weight, stratum
 * probability 1/K over the simulated samples of its stratum (0 for a sample
 * not simulated) into *weight; *weight stays NULL for another plan, or when a
 * stratum has no simulated sample yet (an interrupted sweep: plain statistics) */
static rc_status rc_summary_strata(rc_store *store, const rc_spread_set *spread, const double *idx,
                                   const rc_outcome *o, size_t n, double **weight,
                                   rc_summary *out, rc_diag *diag) {
  *weight = NULL;
  if (rc_store_keep(store) != RC_KEEP_ALL) return RC_OK;
  rc_run_info run = {0};
  rc_diag none = {{0}};
  /* a store without a run row says nothing of strata: plain statistics */
  if (rc_store_read_run(store, &run, &none) != RC_OK) {
    rc_run_info_free(&run);
    return RC_OK;
  }
  rc_status st = RC_OK;
  const char *dump = run.params_dump, *at = NULL;
  if (run.plan && strcmp(run.plan, "stratified") == 0 && dump)
    at = strncmp(dump, "strata: ", 8) == 0 ? dump : strstr(dump, "\nstrata: ");
  if (at) {
    at += at == dump ? 8 : 9;
    char line[sizeof out->strata.n / sizeof out->strata.n[0] * 24 + 32];
    size_t len = strcspn(at, "\n");
    if (len >= sizeof line) len = sizeof line - 1;
    memcpy(line, at, len);
    line[len] = '\0';
    rc_sampler sp;
    bool neyman = false;
    uint64_t seed = run.seed ? strtoull(run.seed, NULL, 10) : 0;
    st = rc_strata_sampler_from_line(line, seed, (uint64_t)run.n_samples,
                                     spread->n > 0 ? spread->n : 1, &sp, &neyman, diag);
    if (st == RC_OK) {
      rc_strata_estimate(&sp, idx, o, n, &out->strata);
      out->strata.neyman = neyman;
      out->stratified = true;
    }
    if (st == RC_OK && out->strata.complete) {
      double *w = malloc(n * sizeof *w + 1);
      if (!w) st = rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory for the weights of %zu samples", n);
      for (size_t i = 0; w && i < n; i++) {
        int k = rc_sampler_stratum(&sp, (uint64_t)idx[i]);
        w[i] = k >= 0 && rc_outcome_is_simulated(o[i])
                   ? 1.0 / (double)out->strata.K / (double)out->strata.n[k]
                   : 0.0;
      }
      *weight = w;
      out->weighted = w != NULL;
    }
  }
  rc_run_info_free(&run);
  return st;
}

/* the first scan (the sweep's kept columns when they are the store's rows): outcomes,
 * idx, t_engage, the plan's first columns (into v); counts, worst, a tally's positions */
static rc_status rc_summary_first(rc_store *store, rc_sweep_columns **kept,
                                  const rc_spread_set *spread, rc_column_plan *cp,
                                  rc_input_work *iw, size_t *pick, rc_outcome_byte **oc,
                                  double **te, double **v, rc_summary *out, rc_diag *diag) {
  uint64_t rows = 0;
  rc_status st = rc_store_count(store, &rows, diag);
  if (st != RC_OK) return st;
  if (*kept && ((*kept)->n != rows || rc_store_keep(store) != RC_KEEP_ALL)) *kept = NULL;
  rc_column_plan_init(cp, spread, rc_store_keep(store) == RC_KEEP_FAILURES, (size_t)rows);
  const char *names[2 + RC_METRIC_COUNT + RC_SPREAD_MAX] = {"idx", "t_engage"};
  double *col[2 + RC_METRIC_COUNT + RC_SPREAD_MAX];
  int m = rc_plan_sql_names(cp, 0, cp->first, names + 2);
  size_t n = 0;
  rc_outcome *o4 = NULL;
  if (!rc_sweep_columns_take(*kept, names, 2 + m, col, &o4, &n))
    st = rc_store_read_columns(store, names, 2 + m, col, &o4, &n, diag);
  if (st != RC_OK) return st;
  double *idx = col[0];
  *te = col[1];
  iw->n = n;
  st = rc_summary_counts(store, o4, n, &iw->tally, out, diag);
  if (st == RC_OK) {
    out->n_worst = rc_summary_pick_worst(o4, *te, n, pick);
    for (int w = 0; w < out->n_worst; w++) {
      out->worst[w].index = (uint64_t)idx[pick[w]];
      out->worst[w].outcome = o4[pick[w]];
      out->worst[w].t_engage = (*te)[pick[w]];
    }
  }
  if (st == RC_OK && iw->tally && out->failures > 0)
    st = rc_tally_positions(store, spread, o4, idx, n, out, diag);
  double *weight = NULL;
  if (st == RC_OK) st = rc_summary_strata(store, spread, idx, o4, n, &weight, out, diag);
  iw->weight = weight;
  free(idx);
  if (!rc_summary_shrink(cp, iw, o4, oc, te) && st == RC_OK)
    st = rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory for the summary of %zu samples", n);
  if (!rc_plan_place(cp, 0, cp->first, col + 2, &iw->te_metric, v) && st == RC_OK)
    st = rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory for the summary of %zu samples", n);
  return st;
}

/* the statistics of every column of the plan, the first scan's (in v) first, then
 * as many a scan as fit (moved out of the kept columns, or read) */
static rc_status rc_summary_scans(rc_store *store, rc_sweep_columns *kept,
                                  const rc_column_plan *cp, rc_input_work *iw, double **v,
                                  rc_summary *out, rc_diag *diag) {
  rc_status st = RC_OK;
  for (int c0 = 0, k = cp->first; st == RC_OK && c0 < cp->n; c0 += k) {
    if (c0 > 0 || k == 0) {
      k = cp->n - c0 < cp->per_scan ? cp->n - c0 : cp->per_scan;
      const char *names[RC_METRIC_COUNT + RC_SPREAD_MAX];
      double *read[RC_METRIC_COUNT + RC_SPREAD_MAX];
      int m = rc_plan_sql_names(cp, c0, k, names);
      size_t nv = iw->n;
      if (m > 0 && !rc_sweep_columns_take(kept, names, m, read, NULL, &nv))
        st = rc_store_read_columns(store, names, m, read, NULL, &nv, diag);
      if (st != RC_OK) break;
      bool placed = rc_plan_place(cp, c0, k, read, &iw->te_metric, v);
      if (nv != iw->n)
        st = rc_diag_fail(diag, RC_ERR_IO, "the samples changed while their summary was read");
      else if (!placed)
        st = rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory for the summary of %zu samples",
                          iw->n);
    }
    if (st == RC_OK) rc_summary_columns(cp, iw, c0, k, v, out);
    for (int c = 0; c < k; c++) {
      free(v[c]);
      v[c] = NULL;
    }
  }
  return st;
}

rc_status rc_summary_build_from(rc_store *store, rc_sweep_columns *kept,
                                const rc_spread_set *spread, const rc_repro *repro, int threads,
                                rc_summary *out, rc_diag *diag) {
  rc_outcome_byte *oc = NULL;
  double *te = NULL, *v[RC_METRIC_COUNT + RC_SPREAD_MAX] = {NULL};
  size_t pick[RC_SUMMARY_WORST];
  rc_column_plan cp = {.n = 0};
  rc_input_work iw = {.spread = spread, .threads = threads > 0 ? threads : omp_get_max_threads(),
                      .pick = pick};
  memset(out, 0, sizeof *out);
  rc_pages_heap_huge(); /* the scans' columns and scratch on 2 MB pages */
  out->z_input = -1;
  out->n_inputs = spread->n;
  for (int j = 0; j < spread->n; j++) {
    out->input[j].key = spread->s[j].path;
    out->input[j].unit = rc_param_infos[spread->s[j].id].unit;
    if (strcmp(spread->s[j].path, "scenario.z") == 0) out->z_input = j;
    for (int o = 0; o < RC_OUTCOME_COUNT_; o++) out->input[j].pos[o] = (rc_class_pos){NAN, NAN};
  }
  rc_status st = rc_summary_first(store, &kept, spread, &cp, &iw, pick, &oc, &te, v, out, diag);
  rc_timing_mark("summary: columns, counts, worst");
  /* every metric from the tally (--keep failures); the block-outs that never
   * stalled from the stored rows (every failure is stored) */
  for (int k = 0; st == RC_OK && iw.tally && k < RC_METRIC_COUNT; k++)
    rc_describe_tally(iw.tally, k, &out->metric[k]);
  if (st == RC_OK && iw.tally && out->count[RC_OUTCOME_BLOCKOUT] > 0) {
    const char *name[1] = {"t_stall"};
    double *col[1] = {NULL};
    rc_outcome *o4 = NULL;
    size_t n = 0;
    st = rc_store_read_columns(store, name, 1, col, &o4, &n, diag);
    if (st == RC_OK) out->blockouts_unstalled = rc_unstalled_blockouts(NULL, o4, col[0], n);
    free(col[0]);
    free(o4);
  }
  /* one column a scan (a large sweep): nothing to share among threads, and a
   * scratch per thread would only add memory (the numbers do not depend on it) */
  if (cp.per_scan <= 1) iw.threads = 1;
  /* Spearman and the ranks: t_engage's ranks once (beside the first columns'
   * statistics), a scratch per thread */
  if (st == RC_OK) {
    iw.oc = oc;
    iw.t_engage = te;
    if (!rc_work_alloc(&iw, out->failures > 0))
      st = rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory for the summary of %zu samples", iw.n);
  }
  if (st == RC_OK && !iw.tally && spread->n > 0) {
    double *yr = malloc(iw.ns * sizeof *yr + 1);
    iw.yrank = yr;
    iw.ranks_due = yr != NULL;
    if (!yr) st = rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory for the ranks of %zu samples", iw.ns);
  }
  rc_timing_mark("summary: scratch");
  if (st == RC_OK) st = rc_summary_scans(store, kept, &cp, &iw, v, out, diag);
  rc_timing_mark("summary: the columns' statistics");
  for (int w = 0; st == RC_OK && w < out->n_worst; w++)
    rc_repro_command(repro, spread, &out->worst[w], out->worst[w].command,
                     sizeof out->worst[w].command);
  for (int c = 0; c < cp.first; c++) free(v[c]);
  free(oc);
  free(te);
  free(iw.te_metric);
  free((void *)iw.weight);
  rc_work_free(&iw);
  if (st == RC_OK && iw.nomem)
    st = rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory for the weighted statistics of %zu samples", iw.n);
  return st;
}

rc_status rc_summary_build(rc_store *store, const rc_spread_set *spread, const rc_repro *repro,
                           rc_summary *out, rc_diag *diag) {
  return rc_summary_build_from(store, NULL, spread, repro, 0, out, diag);
}

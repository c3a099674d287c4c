/* rc_sobol_study.c - Sobol indices of a saltelli sweep from its database. */
#include "batch/rc_sobol_study.h"
#include "params/rc_units.h"

#include "batch/rc_batch.h"
#include "batch/rc_sampler.h"
#include "batch/rc_stats.h"
#include "batch/rc_summary.h"
#include "results/rc_json.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* why a metric has no indices, as text ("" when it has them) */
static void rc_sobol_none_text(const rc_sobol_result *r, char *buf, size_t size) {
  buf[0] = '\0';
  if (r->constant)
    snprintf(buf, size, "the metric does not vary");
  else if (r->sparse)
    snprintf(buf, size,
             "the metric varies in only %llu of its %llu tuples, fewer than %d (there the "
             "bootstrap intervals do not cover): more samples, or a metric that varies in every "
             "run (margin, E_f, t_engage)",
             (unsigned long long)r->varying, (unsigned long long)r->used, RC_SOBOL_MIN_VARYING);
}

/* the warnings of an index as text ("" for none): "S interval wider than S",
 * "ST interval wider than ST", "ST < S beyond the intervals" */
static void rc_sobol_warn_text(int warn, char *buf, size_t size) {
  buf[0] = '\0';
  static const char *const text[4] = {"S interval wider than S", "ST interval wider than ST",
                                      "ST < S beyond the intervals",
                                      "S interval unreliable: few tuples vary"};
  for (int k = 0; k < 4; k++) {
    if (!(warn & (1 << k))) continue;
    size_t len = strlen(buf);
    snprintf(buf + len, size - len, "%s%s", len ? ", " : "", text[k]);
  }
}

bool rc_sobol_design_warning(rc_plan plan, uint64_t n, char *buf, size_t size) {
  buf[0] = '\0';
  if (plan != RC_PLAN_SALTELLI || n == 0) return false;
  const bool small = n < RC_SOBOL_MIN_N, pow2 = (n & (n - 1)) == 0;
  if (!small && pow2) return false;
  /* the advice: the next power of two, at least RC_SOBOL_MIN_N */
  uint64_t want = RC_SOBOL_MIN_N;
  while (want < n && want < (UINT64_C(1) << 62)) want *= 2;
  snprintf(buf, size,
           "N = %llu row tuples %s%s%s: the indices of a Sobol design need N >= %d (the first "
           "points of two coordinates of a Sobol sequence can be far from independent) and a "
           "power of two (then the N points are a scrambled net); use --samples %llu",
           (unsigned long long)n, small ? "is below " : "", small ? "256" : "",
           small && !pow2 ? " and not a power of two" : small ? "" : "is not a power of two",
           RC_SOBOL_MIN_N, (unsigned long long)want);
  return true;
}

uint64_t rc_sobol_base_counts(const rc_outcome *oc, const double *idx, size_t rows, uint64_t n,
                              long *count) {
  memset(count, 0, RC_OUTCOME_COUNT_ * sizeof *count);
  const double end = (double)n * RC_SOBOL_BASE_BLOCKS;
  uint64_t base = 0;
  for (size_t i = 0; i < rows; i++) {
    if (!(idx[i] < end) || (unsigned)oc[i] >= RC_OUTCOME_COUNT_) continue;
    count[oc[i]]++;
    base++;
  }
  return base;
}

void rc_sobol_study_rates(const rc_sobol_study *s, rc_summary *sum) {
  if (!s->saltelli || sum->keep == RC_KEEP_FAILURES) return;
  sum->rate_of = s->rate_of;
  sum->rate_note = s->rate_note;
  sum->simulated = sum->failures = 0;
  for (int o = 0; o < RC_OUTCOME_COUNT_; o++) {
    sum->rate_count[o] = s->base_count[o];
    if (rc_outcome_is_simulated((rc_outcome)o)) sum->simulated += s->base_count[o];
    if (rc_outcome_is_failure((rc_outcome)o)) sum->failures += s->base_count[o];
  }
  for (int o = 0; o < RC_OUTCOME_COUNT_; o++)
    rc_rate_ci(s->base_count[o], sum->simulated, &sum->rate[o], &sum->rate_lo[o],
               &sum->rate_hi[o]);
  rc_rate_ci(sum->failures, sum->simulated, &sum->failure_rate, &sum->failure_lo,
             &sum->failure_hi);
  sum->blockout_rate = sum->rate[RC_OUTCOME_BLOCKOUT];
  sum->blockout_lo = sum->rate_lo[RC_OUTCOME_BLOCKOUT];
  sum->blockout_hi = sum->rate_hi[RC_OUTCOME_BLOCKOUT];
}

void rc_plan_seed_text(rc_plan plan, uint64_t seed, bool noise, char *buf, size_t size) {
  const char *name = (unsigned)plan < RC_PLAN_COUNT_ ? rc_plan_names[plan] : "?";
  /* GSL's Sobol sequence is not scrambled: the seed keys the sensor noise alone */
  if (plan == RC_PLAN_SOBOL && !noise)
    snprintf(buf, size, "%s, seed unused", name);
  else if (plan == RC_PLAN_SOBOL)
    snprintf(buf, size, "%s, seed %llu: sensor noise only", name, (unsigned long long)seed);
  else
    snprintf(buf, size, "%s, seed %llu", name, (unsigned long long)seed);
}

/* the metrics of the study: the defaults the X-list holds, and the indicator */
static void rc_study_metrics(rc_sobol_study *s) {
  static const char *const names[] = RC_SOBOL_METRICS;
  s->m = 0;
  for (size_t k = 0; k < sizeof names / sizeof names[0] && s->m < RC_SOBOL_MAX_METRICS; k++) {
    if (strcmp(names[k], "failure") == 0) {
      s->metric[s->m] = "failure";
      s->unit[s->m++] = "-";
      continue;
    }
    for (int j = 0; j < RC_METRIC_COUNT; j++)
      if (strcmp(rc_metric_names[j], names[k]) == 0) {
        s->metric[s->m] = rc_metric_names[j];
        s->unit[s->m++] = rc_metric_units[j];
      }
  }
}

/* the run row's plan, seed, N and the committed count; false when no indices */
static rc_status rc_study_check(rc_store *store, const rc_spread_set *spread, rc_sobol_study *s,
                                rc_diag *diag) {
  rc_run_info run = {0};
  rc_status st = rc_store_read_run(store, &run, diag);
  if (st != RC_OK) return st;
  int plan = run.plan ? rc_enum_lookup(rc_plan_names, run.plan) : -1;
  s->saltelli = plan >= 0 && rc_plan_is_saltelli((rc_plan)plan);
  if (s->saltelli) {
    s->plan = rc_plan_names[plan];
    s->d = spread->n;
    s->runs = (uint64_t)run.n_samples;
    s->n = s->d > 0 ? s->runs / (uint64_t)(s->d + 2) : 0;
    s->opts.seed = run.seed ? strtoull(run.seed, NULL, 10) : 0;
  }
  rc_run_info_free(&run);
  if (!s->saltelli) return RC_OK;
  rc_sobol_design_warning((rc_plan)plan, s->n, s->warning, sizeof s->warning);
  st = rc_store_count(store, &s->committed, diag);
  if (st != RC_OK) return st;
  s->complete = true;
  if (rc_store_keep(store) == RC_KEEP_FAILURES) {
    s->complete = false;
    snprintf(s->why, sizeof s->why, "--keep failures stores no successes: no Sobol indices");
  } else if (s->committed < s->runs || s->n == 0 || s->d < 1 || s->d > RC_SOBOL_MAX_INPUTS) {
    s->complete = false;
    snprintf(s->why, sizeof s->why,
             "%llu of the design's %llu runs are committed (a shard or an interrupted sweep): "
             "the indices need them all (resume, or merge the shards)",
             (unsigned long long)s->committed, (unsigned long long)s->runs);
  }
  return RC_OK;
}

/* the design's independent base rows (A and B) and what the rows of E_i held:
 * the rates of a saltelli sweep are of those alone */
static void rc_study_base(rc_sobol_study *s, const rc_outcome *oc, const double *idx, size_t nv) {
  s->base_rows = rc_sobol_base_counts(oc, idx, nv, s->n, s->base_count);
  long all = 0, base = 0;
  for (size_t i = 0; i < nv; i++) all += rc_outcome_is_failure(oc[i]);
  for (int o = 0; o < RC_OUTCOME_COUNT_; o++)
    if (rc_outcome_is_failure((rc_outcome)o)) base += s->base_count[o];
  snprintf(s->rate_of, sizeof s->rate_of, "base samples (rows of A and B)");
  snprintf(s->rate_note, sizeof s->rate_note,
           "of all %zu runs %ld did not engage; the %zu rows of E_1 .. E_%d (%ld failures) repeat "
           "A's inputs but one: no independent samples, not in the rates",
           nv, all, nv - (size_t)s->base_rows, s->d, all - base);
}

rc_status rc_sobol_study_build(rc_store *store, const rc_spread_set *spread, int threads,
                               rc_sobol_study *out, rc_diag *diag) {
  memset(out, 0, sizeof *out);
  double t0 = rc_clock();
  out->opts = rc_sobol_default_opts();
  out->opts.threads = threads > 0 ? threads : 1;
  rc_status st = rc_study_check(store, spread, out, diag);
  if (st != RC_OK || !out->saltelli || rc_store_keep(store) == RC_KEEP_FAILURES) return st;
  /* the outcomes and their rows, once: the base rates and the failure indicator */
  static const char *const idx_col[1] = {"idx"};
  double *idx = NULL;
  rc_outcome *oc = NULL;
  size_t nv = 0;
  st = rc_store_read_columns(store, idx_col, 1, &idx, &oc, &nv, diag);
  if (st == RC_OK) rc_study_base(out, oc, idx, nv);
  free(idx);
  if (st != RC_OK || !out->complete) {
    free(oc);
    return st;
  }
  for (int j = 0; j < out->d; j++) {
    out->key[j] = spread->s[j].path;
    out->dist[j] = spread->s[j].text;
  }
  rc_study_metrics(out);
  double *y[RC_SOBOL_MAX_METRICS] = {NULL};
  for (int k = 0; k < out->m && st == RC_OK; k++) {
    size_t ny = nv;
    if (strcmp(out->metric[k], "failure") != 0) {
      st = rc_store_read_column(store, out->metric[k], &y[k], &ny, diag);
    } else if ((y[k] = malloc((nv + 1) * sizeof *y[k])) == NULL) {
      st = rc_diag_fail(diag, RC_ERR_NOMEM, "cannot read the outcomes of the %llu runs",
                        (unsigned long long)out->runs);
    } else {
      for (size_t i = 0; i < nv; i++)
        y[k][i] = !rc_outcome_is_simulated(oc[i]) ? NAN : rc_outcome_is_failure(oc[i]) ? 1.0 : 0.0;
    }
    if (st == RC_OK && ny != out->runs)
      st = rc_diag_fail(diag, RC_ERR_IO, "the samples table holds %zu rows, not the %llu runs of "
                        "the design", ny, (unsigned long long)out->runs);
  }
  if (st == RC_OK)
    st = rc_sobol_estimate((const double *const *)y, out->m, out->n, out->d, &out->opts, out->r,
                           diag);
  for (int k = 0; k < out->m; k++) free(y[k]);
  free(oc);
  out->seconds = rc_clock() - t0;
  return st;
}


/* input order by ST_i, largest first (NaN last), then by index */
static void rc_study_order(const rc_sobol_result *r, int *order) {
  for (int i = 0; i < r->d; i++) order[i] = i;
  for (int i = 1; i < r->d; i++)
    for (int k = i; k > 0; k--) {
      double a = r->in[order[k]].ST, b = r->in[order[k - 1]].ST;
      bool before = isfinite(a) && (!isfinite(b) || a > b);
      if (!before) break;
      int t = order[k];
      order[k] = order[k - 1];
      order[k - 1] = t;
    }
}

/* the characters of a UTF-8 string (its bytes but continuation bytes) */
static int rc_study_chars(const char *t) {
  int n = 0;
  for (; *t; t++) n += ((unsigned char)*t & 0xC0) != 0x80;
  return n;
}

/* t and spaces up to width characters (a text column of the table) */
static void rc_study_cell(FILE *out, const char *t, int width) {
  fputs(t, out);
  for (int n = rc_study_chars(t); n < width; n++) fputc(' ', out);
}

/* the widths of the input and spread columns: their longest entry */
static void rc_study_widths(const rc_sobol_study *s, int *wk, int *wd) {
  *wk = rc_study_chars("input");
  *wd = rc_study_chars("spread");
  for (int j = 0; j < s->d; j++) {
    int a = rc_study_chars(s->key[j]), b = rc_study_chars(s->dist[j]);
    if (a > *wk) *wk = a;
    if (b > *wd) *wd = b;
  }
}

void rc_sobol_study_print(const rc_sobol_study *s, FILE *out) {
  if (!s->saltelli) return;
  fprintf(out, "\nSobol indices (%s design: N = %llu row tuples x %d blocks = %llu runs)\n",
          s->plan, (unsigned long long)s->n, s->d + 2, (unsigned long long)s->runs);
  if (s->warning[0]) fprintf(out, "  ! warning: %s\n", s->warning);
  if (!s->complete) {
    fprintf(out, "  none: %s\n", s->why);
    return;
  }
  fprintf(out, "S_i first order (Saltelli 2010), ST_i total (Jansen); 95 %% bootstrap percentile "
               "intervals, %d resamples of the row tuples; %.2f s\n",
          s->opts.resamples, s->seconds);
  for (int k = 0; k < s->m; k++) {
    const rc_sobol_result *r = &s->r[k];
    double f;
    const char *unit = rc_units_display(s->unit[k], &f);
    /* the variance in the square of the printed unit: ms^2, (mm/s)^2 */
    const bool bare = strcmp(unit, "-") == 0, compound = strpbrk(unit, "/ ^") != NULL;
    fprintf(out, "\n%s [%s]: mean %.4g, sd %.4g, variance %.4g%s%s%s%s%s over %llu of %llu tuples",
            s->metric[k], unit, r->mean * f, sqrt(r->var) * f, r->var * f * f, bare ? "" : " ",
            compound ? "(" : "", bare ? "" : unit, compound ? ")" : "", bare ? "" : "^2",
            (unsigned long long)r->used, (unsigned long long)r->n);
    if (r->constant || r->sparse) {
      char why[256];
      rc_sobol_none_text(r, why, sizeof why);
      fprintf(out, "\n  no indices: %s\n", why);
      continue;
    }
    fprintf(out, "\n  sum S_i %.3f (%.3f .. %.3f): %.0f %% of the variance is in interactions\n",
            r->sum_S, r->sum_lo, r->sum_hi, 100 * fmin(1.0, fmax(0.0, 1 - r->sum_S)));
    int wk, wd;
    rc_study_widths(s, &wk, &wd);
    fputs("  ", out);
    rc_study_cell(out, "input", wk + 1);
    rc_study_cell(out, "spread", wd + 1);
    fprintf(out, "%7s %-17s %7s %-17s\n", "S_i", "95 % interval", "ST_i", "95 % interval");
    int order[RC_SOBOL_MAX_INPUTS];
    rc_study_order(r, order);
    for (int q = 0; q < r->d; q++) {
      const rc_sobol_index *x = &r->in[order[q]];
      char a[40], b[40], w[128];
      snprintf(a, sizeof a, "%.3f .. %.3f", x->S_lo, x->S_hi);
      snprintf(b, sizeof b, "%.3f .. %.3f", x->ST_lo, x->ST_hi);
      rc_sobol_warn_text(x->warn, w, sizeof w);
      fputs("  ", out);
      rc_study_cell(out, s->key[order[q]], wk + 1);
      rc_study_cell(out, s->dist[order[q]], wd + 1);
      fprintf(out, "%7.3f %-17s %7.3f %-17s%s%s\n", x->S, a, x->ST, b, w[0] ? "  ! " : "", w);
    }
    if (r->warn & RC_SOBOL_ST_BELOW)
      fprintf(out, "  ! ST_i < S_i beyond the intervals: too few samples for this metric\n");
    if (r->warn & RC_SOBOL_FEW_S)
      fprintf(out,
              "  ! the metric varies in only %llu of %llu tuples: below %d the S_i intervals "
              "cover less than about 90 %% (the ST_i ones hold from %d)\n",
              (unsigned long long)r->varying, (unsigned long long)r->used, RC_SOBOL_S_VARYING,
              RC_SOBOL_MIN_VARYING);
    if (r->used < r->n)
      fprintf(out, "  (%llu tuples left out: the metric is undefined in one of their runs)\n",
              (unsigned long long)(r->n - r->used));
  }
}

static void rc_jpair(FILE *out, const char *name, double lo, double hi) {
  fprintf(out, ", \"%s\": [", name);
  rc_json_number(out, lo);
  fputs(", ", out);
  rc_json_number(out, hi);
  fputc(']', out);
}

static void rc_study_json_metric(const rc_sobol_study *s, int k, FILE *out) {
  const rc_sobol_result *r = &s->r[k];
  char why[256];
  rc_sobol_none_text(r, why, sizeof why);
  fprintf(out, "{\"unit\": \"%s\", \"tuples_used\": %llu, \"tuples_varying\": %llu, ",
          s->unit[k], (unsigned long long)r->used, (unsigned long long)r->varying);
  fputs("\"no_indices\": ", out);
  if (why[0])
    rc_json_string(out, why);
  else
    fputs("null", out);
  fputs(", \"mean\": ", out);
  rc_json_number(out, r->mean);
  fputs(", \"variance\": ", out);
  rc_json_number(out, r->var);
  fputs(", \"sum_S\": ", out);
  rc_json_number(out, r->sum_S);
  rc_jpair(out, "sum_S_ci", r->sum_lo, r->sum_hi);
  fputs(", \"indices\": [", out);
  for (int i = 0; i < r->d; i++) {
    const rc_sobol_index *x = &r->in[i];
    fprintf(out, "%s{\"input\": ", i ? ", " : "");
    rc_json_string(out, s->key[i]);
    fputs(", \"spread\": ", out);
    rc_json_string(out, s->dist[i]);
    fputs(", \"S\": ", out);
    rc_json_number(out, x->S);
    rc_jpair(out, "S_ci", x->S_lo, x->S_hi);
    fputs(", \"ST\": ", out);
    rc_json_number(out, x->ST);
    rc_jpair(out, "ST_ci", x->ST_lo, x->ST_hi);
    char w[128];
    rc_sobol_warn_text(x->warn, w, sizeof w);
    fputs(", \"warning\": ", out);
    rc_json_string(out, w);
    fputc('}', out);
  }
  fputs("]}", out);
}

void rc_sobol_study_json(const rc_sobol_study *s, FILE *out) {
  fprintf(out, "{\"design\": \"%s\", \"N\": %llu, \"d\": %d, \"runs\": %llu, \"complete\": %s",
          s->plan ? s->plan : "", (unsigned long long)s->n, s->d, (unsigned long long)s->runs,
          s->complete ? "true" : "false");
  fputs(", \"warnings\": [", out);
  if (s->warning[0]) rc_json_string(out, s->warning);
  fputs("], \"rates_of\": ", out);
  rc_json_string(out, s->rate_of);
  fprintf(out, ", \"base_rows\": %llu", (unsigned long long)s->base_rows);
  if (!s->complete) {
    fputs(", \"why\": ", out);
    rc_json_string(out, s->why);
    fputs("}", out);
    return;
  }
  fprintf(out, ", \"resamples\": %d, \"confidence\": 0.95, \"metrics\": {", s->opts.resamples);
  for (int k = 0; k < s->m; k++) {
    fprintf(out, "%s\"%s\": ", k ? ", " : "", s->metric[k]);
    rc_study_json_metric(s, k, out);
  }
  fputs("}}", out);
}

rc_status rc_sobol_study_store(rc_store *store, const rc_sobol_study *s, rc_diag *diag) {
  if (!s->saltelli || !s->complete) return RC_OK;
  size_t cap = (size_t)s->m * (size_t)(s->d + 1);
  rc_sobol_row *rows = calloc(cap + 1, sizeof *rows);
  char(*warn)[256] = calloc(cap + 1, sizeof *warn);
  if (!rows || !warn) {
    free(rows);
    free(warn);
    return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory for the Sobol table");
  }
  size_t n = 0;
  for (int k = 0; k < s->m; k++) {
    const rc_sobol_result *r = &s->r[k];
    /* the metric's row: why it has no indices in its warning */
    rc_sobol_none_text(r, warn[n], sizeof warn[n]);
    rows[n] = (rc_sobol_row){.metric = s->metric[k], .unit = s->unit[k], .kind = "metric",
                             .n = (int64_t)r->n, .used = (int64_t)r->used, .mean = r->mean,
                             .variance = r->var, .S = r->sum_S, .S_lo = r->sum_lo,
                             .S_hi = r->sum_hi, .ST = NAN, .ST_lo = NAN, .ST_hi = NAN,
                             .warning = warn[n][0] ? warn[n] : NULL};
    n++;
    for (int i = 0; i < r->d; i++) {
      const rc_sobol_index *x = &r->in[i];
      rc_sobol_warn_text(x->warn, warn[n], sizeof warn[n]);
      rows[n] = (rc_sobol_row){.metric = s->metric[k], .unit = s->unit[k], .kind = "index",
                               .input = s->key[i], .spread = s->dist[i], .n = (int64_t)r->n,
                               .used = (int64_t)r->used, .mean = r->mean, .variance = r->var,
                               .S = x->S, .S_lo = x->S_lo, .S_hi = x->S_hi, .ST = x->ST,
                               .ST_lo = x->ST_lo, .ST_hi = x->ST_hi,
                               .warning = warn[n][0] ? warn[n] : NULL};
      n++;
    }
  }
  rc_status st = rc_store_put_sobol(store, rows, n, diag);
  free(rows);
  free(warn);
  return st;
}

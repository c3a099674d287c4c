/* rc_summary_print.c - a sweep's summary as text and as JSON (rc_summary_print,
 * rc_summary_json; batch/rc_summary.h). */
#include "batch/rc_summary.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "batch/rc_blocking.h"
#include "batch/rc_sobol_study.h"
#include "params/rc_check.h"
#include "params/rc_units.h"
#include "results/rc_json.h"
#include "results/rc_percent.h"

/* ---- output ---- */

/* the outcomes that occur among the failures, in enum order */
static int rc_failing(const rc_summary *s, rc_outcome *list) {
  int m = 0;
  for (int o = 0; o < RC_OUTCOME_COUNT_; o++)
    if (rc_outcome_is_failure((rc_outcome)o) && s->count[o]) list[m++] = (rc_outcome)o;
  return m;
}

static void rc_print_bins(FILE *out, const rc_summary *s, const rc_input_bins *ib) {
  rc_outcome fl[RC_OUTCOME_COUNT_];
  int nf = rc_failing(s, fl);
  fprintf(out, "  %-24s %8s %9s %9s  %-23s", ib->unit, "samples", "failures", "rate",
          "95 % interval");
  for (int f = 0; f < nf; f++) fprintf(out, " %13s", rc_outcome_name(fl[f]));
  fputc('\n', out);
  for (int b = 0; b < RC_SUMMARY_BINS; b++) {
    const rc_bin *bn = &ib->bin[b];
    char range[64], ci[2 * RC_PCT_LEN + 12];
    snprintf(range, sizeof range, "[%.4g, %.4g%s", bn->lo, bn->hi, b + 1 == RC_SUMMARY_BINS ? "]" : ")");
    if (bn->n) {
      rc_pct_text t = rc_pct_interval(bn->rate, bn->ci_lo, bn->ci_hi);
      snprintf(ci, sizeof ci, "%s %% .. %s %%", t.lo, t.hi);
      fprintf(out, "  %-24s %8ld %9ld %7s %%  %-23s", range, bn->n, bn->failures, t.est, ci);
    } else {
      fprintf(out, "  %-24s %8ld %9ld %9s  %-23s", range, bn->n, bn->failures, "-", "");
    }
    for (int f = 0; f < nf; f++) fprintf(out, " %13ld", bn->count[fl[f]]);
    fputc('\n', out);
  }
}

/* the metric table: n, mean, sd, min, the quantiles and max of every metric */
static void rc_print_metrics(const rc_summary *s, FILE *out) {
  if (s->keep == RC_KEEP_FAILURES)
    fprintf(out,
            "\n%-18s %-6s %9s %10s %10s %10s %12s %12s %12s %12s %12s %12s %12s %10s\n",
            "metric", "unit", "n", "mean", "sd", "min", "\u2248p0.1", "\u2248p1", "\u2248p5",
            "\u2248p50", "\u2248p90", "\u2248p95", "\u2248p99", "max");
  else
    fprintf(out,
            "\n%-18s %-6s %9s %10s %10s %10s %10s %10s %10s %10s %10s %10s %10s %10s\n",
            "metric", "unit", "n", "mean", "sd", "min", "p0.1", "p1", "p5", "p50", "p90", "p95",
            "p99", "max");
  for (int k = 0; k < RC_METRIC_COUNT; k++) {
    const rc_describe *d = &s->metric[k];
    double f;
    const char *unit = rc_units_display(rc_metric_units[k], &f);
    if (d->n == 0) {
      fprintf(out, "%-18s %-6s %9ld\n", rc_metric_names[k], unit, d->n);
      continue;
    }
    fprintf(out,
            "%-18s %-6s %9ld %10.4g %10.4g %10.4g %10.4g %10.4g %10.4g %10.4g %10.4g %10.4g "
            "%10.4g %10.4g\n",
            rc_metric_names[k], unit, d->n, d->mean * f, d->sd * f, d->min * f, d->p0_1 * f,
            d->p1 * f, d->p5 * f, d->p50 * f, d->p90 * f, d->p95 * f, d->p99 * f, d->max * f);
  }
  if (s->keep == RC_KEEP_FAILURES)
    fprintf(out, "(--keep failures: \u2248 quantiles from the histograms, within %.2f %% of the "
                 "value; n, mean, sd, max and all counts exact)\n",
            100 * s->quantile_rel_err);
  if (s->weighted)
    fputs("(weighted by the strata: each sample by its stratum's probability over the samples "
          "drawn in it; quantiles of the weighted distribution, docs/batch.md; n, min and max "
          "of the samples)\n", out);
}

/* which spread matters: where each failure class sits in each input, and the
 * inputs each class points at (|z| > 3, strongest first) */
static void rc_print_positions(const rc_summary *s, const rc_outcome *fl, int nf, FILE *out) {
  if (s->keep == RC_KEEP_FAILURES)
    fprintf(out, "\n(--keep failures: \u2248 percentiles from each sample's point of the plan, "
                 "its distribution's CDF, instead of its rank among all samples)");
  fprintf(out, "\nwhich spread matters: mean percentile of each failure class in each input\n"
               "(50 anywhere; |z| > 3 the input matters; Mann-Whitney%s)\n",
          s->weighted ? ", weighted by the strata: weighted percentiles, z of Kish's effective "
                        "class size" : "");
  fprintf(out, "  %-32s", "input");
  for (int f = 0; f < nf; f++) fprintf(out, " %20s", rc_outcome_name(fl[f]));
  fputc('\n', out);
  for (int j = 0; j < s->n_inputs; j++) {
    fprintf(out, "  %-32s", s->input[j].key);
    for (int f = 0; f < nf; f++) {
      char cell[40];
      snprintf(cell, sizeof cell, "%.0f (z %+.1f)", 100 * s->input[j].pos[fl[f]].pct,
               s->input[j].pos[fl[f]].z);
      fprintf(out, " %20s", cell);
    }
    fputc('\n', out);
  }
  for (int f = 0; f < nf; f++) {
    /* the inputs with |z| > 3, strongest first */
    bool used[RC_SPREAD_MAX] = {false};
    int shown = 0;
    fprintf(out, "  %s points at", rc_outcome_name(fl[f]));
    for (;;) {
      int best = -1;
      for (int j = 0; j < s->n_inputs; j++) {
        double z = fabs(s->input[j].pos[fl[f]].z);
        if (!used[j] && isfinite(z) && z > 3 &&
            (best < 0 || z > fabs(s->input[best].pos[fl[f]].z)))
          best = j;
      }
      if (best < 0) break;
      used[best] = true;
      fprintf(out, "%s %s (percentile %.0f)", shown++ ? "," : "", s->input[best].key,
              100 * s->input[best].pos[fl[f]].pct);
    }
    fputs(shown ? "\n" : " no single input\n", out);
  }
}

/* the worst samples, each with the command that reproduces it */
static void rc_print_worst(const rc_summary *s, FILE *out) {
  fprintf(out, "\nworst samples, every failure class first (reproduce one alone with the "
               "command below it)\n");
  for (int w = 0; w < s->n_worst; w++) {
    const rc_worst *ws = &s->worst[w];
    fprintf(out, "  #%llu %s", (unsigned long long)ws->index, rc_outcome_name(ws->outcome));
    if (isfinite(ws->t_engage)) fprintf(out, "  t_engage %.2f ms", ws->t_engage * 1e3);
    for (int j = 0; j < s->n_inputs; j++) {
      const char *u = s->input[j].unit;
      bool bare = strcmp(u, "-") == 0 || strcmp(u, "steps") == 0;
      fprintf(out, "  %s=%.6g%s%s", s->input[j].key, ws->input[j], bare ? "" : " ",
              bare ? "" : u);
    }
    fprintf(out, "\n    %s\n", ws->command);
  }
}

/* the ring assumed to block where blocking_safety says it could not: one line */
static void rc_print_blocking(const rc_summary *s, FILE *out) {
  for (int k = 0; k < RC_METRIC_COUNT; k++) {
    const rc_describe *d = &s->metric[k];
    char warn[400];
    if (strcmp(rc_metric_names[k], "blocking_safety") == 0 &&
        rc_blocking_warning(s->enforce_blocking, d->n, d->min, d->max, warn, sizeof warn))
      fprintf(out, "%s\n", warn);
  }
}

/* a Neyman-allocated stratified sweep: its plain rates weight the strata by
 * their sample counts and are no estimate; the headline is the stratified one */
static bool rc_summary_neyman(const rc_summary *s) {
  /* every stratum sampled (an interrupted sweep's later strata are empty: no
   * estimate, and the plain counts stand, as before) */
  return s->stratified && s->strata.neyman && isfinite(s->strata.failure.p);
}

void rc_summary_print(const rc_summary *s, FILE *out) {
  rc_outcome fl[RC_OUTCOME_COUNT_];
  int nf = rc_failing(s, fl);
  rc_pct_text t;
  if (rc_summary_neyman(s)) {
    const rc_strata_rate *sf = &s->strata.failure;
    t = rc_pct_interval(sf->p, sf->lo, sf->hi);
    fprintf(out, "failure rate    %s %%  (stratified estimate over %d strata of z, Neyman "
                 "allocation; 95 %% interval %s %% .. %s %%; the plain %ld of %ld simulated "
                 "samples that did not engage weight the strata by their sample counts and are no "
                 "estimate)\n",
            t.est, s->strata.K, t.lo, t.hi, s->failures, s->simulated);
    if (sf->thin >= 0)
      fputs("  (do not trust this interval: a thinly sampled stratum holds most of the "
            "estimate, see the stratified lines below)\n", out);
  } else {
    t = rc_pct_interval(s->failure_rate, s->failure_lo, s->failure_hi);
    fprintf(out, "failure rate    %s %%  (%ld of %s%ld %s did not engage; 95 %% "
                 "Wilson interval %s %% .. %s %%)\n",
            t.est, s->failures, s->rate_of ? "the " : "", s->simulated,
            s->rate_of ? s->rate_of : "simulated samples", t.lo, t.hi);
  }
  if (s->rate_note) fprintf(out, "  (%s)\n", s->rate_note);
  for (int f = 0; f < nf; f++) {
    const long count = s->rate_of ? s->rate_count[fl[f]] : s->count[fl[f]];
    /* a Neyman allocation's plain rate per outcome is no estimate: its count */
    if (rc_summary_neyman(s)) {
      const rc_strata_rate *so = &s->strata.outcome[fl[f]];
      t = rc_pct_interval(so->p, so->lo, so->hi);
      fprintf(out, "  %-14s %10ld  %s %%  (%s %% .. %s %%; stratified; the count as allocated)\n",
              rc_outcome_name(fl[f]), count, t.est, t.lo, t.hi);
      continue;
    }
    t = rc_pct_interval(s->rate[fl[f]], s->rate_lo[fl[f]], s->rate_hi[fl[f]]);
    fprintf(out, "  %-14s %10ld  %s %%  (%s %% .. %s %%)\n", rc_outcome_name(fl[f]), count,
            t.est, t.lo, t.hi);
  }
  if (rc_summary_neyman(s)) {
    const rc_strata_rate *sb = &s->strata.blockout;
    t = rc_pct_interval(sb->p, sb->lo, sb->hi);
    fprintf(out, "block-out rate  %s %%  (stratified estimate, 95 %% interval %s %% .. %s %%)\n",
            t.est, t.lo, t.hi);
  } else {
    t = rc_pct_interval(s->blockout_rate, s->blockout_lo, s->blockout_hi);
    fprintf(out, "block-out rate  %s %%  (95 %% Wilson interval %s %% .. %s %%)\n", t.est, t.lo,
            t.hi);
  }
  if (s->blockouts_unstalled > 0)
    fprintf(out, "  (%ld of the %ld block-outs never stalled, t_stall 0: still indexing when "
                 "t_max struck after a long synchronization, a block-out by the t_max rule, "
                 "not a stall on the chamfers; docs/model.md)\n",
            s->blockouts_unstalled, s->count[RC_OUTCOME_BLOCKOUT]);
  rc_print_blocking(s, out);
  if (s->stratified) rc_strata_print(&s->strata, out);
  fprintf(out, "\noutcomes of %ld samples\n", s->n);
  for (int o = 1; o < RC_OUTCOME_COUNT_; o++) {
    if (!s->count[o]) continue;
    char share[RC_PCT_LEN];
    rc_pct_number(s->n ? (double)s->count[o] / (double)s->n : 0.0, share, sizeof share);
    fprintf(out, "  %-14s %10ld  %7s %%\n", rc_outcome_name(o), s->count[o], share);
  }
  rc_print_metrics(s, out);
  for (int j = 0; j < s->n_inputs; j++) {
    fprintf(out, "\nfailure rate by %s%s\n", s->input[j].key,
            s->weighted ? " (rates weighted by the strata, Wilson of Kish's effective samples; "
                          "samples and failures are counts)" : "");
    rc_print_bins(out, s, &s->input[j]);
  }
  if (s->n_inputs && nf) rc_print_positions(s, fl, nf, out);
  if (s->n_inputs && s->keep == RC_KEEP_FAILURES)
    fprintf(out, "\nrank correlation with t_engage: not available with --keep failures (the "
                 "engaged samples are not stored)\n");
  if (s->n_inputs && s->keep != RC_KEEP_FAILURES) {
    fprintf(out, "\nrank correlation with t_engage (Spearman, engaged samples%s)\n",
            s->weighted ? "; plain: not weighted by the strata" : "");
    for (int j = 0; j < s->n_inputs; j++)
      fprintf(out, "  %-32s %+.3f\n", s->input[j].key, s->input[j].rho);
  }
  rc_print_worst(s, out);
  if (s->sobol) rc_sobol_study_print(s->sobol, out);
}

static void rc_jbins(FILE *out, const rc_summary *s, const rc_bin *bins) {
  fputc('[', out);
  for (int b = 0; b < RC_SUMMARY_BINS; b++) {
    const rc_bin *bn = &bins[b];
    fprintf(out, "%s{\"lo\": ", b ? ", " : "");
    rc_json_number(out, bn->lo);
    fputs(", \"hi\": ", out);
    rc_json_number(out, bn->hi);
    fprintf(out, ", \"n\": %ld, \"failures\": %ld, \"failure_rate\": ", bn->n, bn->failures);
    rc_json_number(out, bn->rate);
    fputs(", \"failure_ci\": [", out);
    rc_json_number(out, bn->ci_lo);
    fputs(", ", out);
    rc_json_number(out, bn->ci_hi);
    fprintf(out, "], \"blockouts\": %ld, \"blockout_rate\": ", bn->blockouts);
    rc_json_number(out, bn->blockout_rate);
    fputs(", \"outcomes\": {", out);
    bool first = true;
    for (int o = 1; o < RC_OUTCOME_COUNT_; o++) {
      if (!s->count[o]) continue;
      fprintf(out, "%s\"%s\": %ld", first ? "" : ", ", rc_outcome_name(o), bn->count[o]);
      first = false;
    }
    fputs("}}", out);
  }
  fputc(']', out);
}

/* "metrics": n, mean, sd, quantiles, max and min of every metric */
static void rc_json_metrics(const rc_summary *s, FILE *out) {
  for (int k = 0; k < RC_METRIC_COUNT; k++) {
    const rc_describe *d = &s->metric[k];
    fprintf(out, "%s\"%s\": {\"n\": %ld, \"mean\": ", k ? ", " : "", rc_metric_names[k], d->n);
    double vals[] = {d->sd, d->p50, d->p90, d->p95, d->p99, d->max,
                     d->min, d->p0_1, d->p1, d->p5};
    const char *names[] = {"sd", "p50", "p90", "p95", "p99", "max", "min", "p0.1", "p1", "p5"};
    rc_json_number(out, d->n ? d->mean : NAN);
    for (int q = 0; q < 10; q++) {
      fprintf(out, ", \"%s\": ", names[q]);
      rc_json_number(out, d->n ? vals[q] : NAN);
    }
    if (s->keep == RC_KEEP_FAILURES) {
      fputs(", \"approximate\": true, \"approximate_stats\": [\"p50\", \"p90\", \"p95\", "
            "\"p99\", \"p0.1\", \"p1\", \"p5\"], \"quantile_rel_err\": ", out);
      rc_json_number(out, s->quantile_rel_err);
    }
    fputc('}', out);
  }
}

/* "failure_position": where each failure class sits in each input */
static void rc_json_positions(const rc_summary *s, FILE *out) {
  fputs("}, \"failure_position\": {", out);
  for (int j = 0; j < s->n_inputs; j++) {
    fprintf(out, "%s", j ? ", " : "");
    rc_json_string(out, s->input[j].key);
    fputs(": {", out);
    bool first = true;
    for (int o = 0; o < RC_OUTCOME_COUNT_; o++) {
      if (!rc_outcome_is_failure((rc_outcome)o) || !s->count[o]) continue;
      fprintf(out, "%s\"%s\": {\"percentile\": ", first ? "" : ", ", rc_outcome_name(o));
      rc_json_number(out, s->input[j].pos[o].pct);
      fputs(", \"z\": ", out);
      rc_json_number(out, s->input[j].pos[o].z);
      fputc('}', out);
      first = false;
    }
    fputc('}', out);
  }
}

/* the elements of "worst" */
static void rc_json_worst(const rc_summary *s, FILE *out) {
  for (int w = 0; w < s->n_worst; w++) {
    const rc_worst *ws = &s->worst[w];
    fprintf(out, "%s{\"index\": %llu, \"outcome\": \"%s\", \"t_engage\": ", w ? ", " : "",
            (unsigned long long)ws->index, rc_outcome_name(ws->outcome));
    rc_json_number(out, ws->t_engage);
    fputs(", \"inputs\": {", out);
    for (int j = 0; j < s->n_inputs; j++) {
      fprintf(out, "%s", j ? ", " : "");
      rc_json_string(out, s->input[j].key);
      fputs(": ", out);
      rc_json_number(out, ws->input[j]);
    }
    fputs("}, \"command\": ", out);
    rc_json_string(out, ws->command);
    fputc('}', out);
  }
}

/* the warnings of the JSON summary, "warnings": [...] (empty when none): the
 * ring assumed to block where blocking_safety says it could not */
static void rc_json_warnings(const rc_summary *s, FILE *out) {
  fputs("\"warnings\": [", out);
  bool any = false;
  for (int k = 0; k < RC_METRIC_COUNT; k++) {
    const rc_describe *d = &s->metric[k];
    if (strcmp(rc_metric_names[k], "blocking_safety") == 0)
      any |= rc_blocking_json(s->enforce_blocking, d->n, d->min, d->max, out);
  }
  /* the parameters' (a p_max above the valve table, a negative speed) */
  if (s->param_warnings && s->param_warnings->n > 0) {
    if (any) fputs(", ", out);
    rc_params_warnings_json(out, s->param_warnings);
  }
  fputs("], ", out);
}

/* "failure_by_outcome": each failure outcome's count, rate and interval (a
 * Neyman allocation's: the stratified rate, the plain one beside) */
static void rc_json_by_outcome(const rc_summary *s, bool ney, FILE *out) {
  fputs("\"failure_by_outcome\": {", out);
  bool first = true;
  for (int o = 0; o < RC_OUTCOME_COUNT_; o++) {
    if (!rc_outcome_is_failure((rc_outcome)o) || !s->count[o]) continue;
    fprintf(out, "%s\"%s\": {\"count\": %ld, \"rate\": ", first ? "" : ", ",
            rc_outcome_name(o), s->rate_of ? s->rate_count[o] : s->count[o]);
    /* a Neyman allocation's: the stratified rate, the plain one beside */
    const rc_strata_rate *so = &s->strata.outcome[o];
    rc_json_number(out, ney ? so->p : s->rate[o]);
    fputs(", \"ci\": [", out);
    rc_json_number(out, ney ? so->lo : s->rate_lo[o]);
    fputs(", ", out);
    rc_json_number(out, ney ? so->hi : s->rate_hi[o]);
    fputc(']', out);
    if (ney) {
      fputs(", \"rate_plain\": ", out);
      rc_json_number(out, s->rate[o]);
      fputs(", \"ci_plain\": [", out);
      rc_json_number(out, s->rate_lo[o]);
      fputs(", ", out);
      rc_json_number(out, s->rate_hi[o]);
      fputc(']', out);
    }
    fputc('}', out);
    first = false;
  }
}

void rc_summary_json(const rc_summary *s, FILE *out) {
  fputc('{', out);
  /* an interrupted run says so first: its figures are of the committed samples */
  if (s->run_status)
    fprintf(out, "\"status\": \"%s\", \"committed\": %ld, \"planned\": %ld, ", s->run_status,
            s->n, s->run_planned);
  /* the headline rates: a Neyman allocation's stratified estimates (the plain
   * ones beside them, named as such) */
  const bool ney = rc_summary_neyman(s);
  const rc_strata_rate *sf = &s->strata.failure, *sb = &s->strata.blockout;
  fputs("\"failure_rate\": ", out);
  rc_json_number(out, ney ? sf->p : s->failure_rate);
  fputs(", \"failure_ci\": [", out);
  rc_json_number(out, ney ? sf->lo : s->failure_lo);
  fputs(", ", out);
  rc_json_number(out, ney ? sf->hi : s->failure_hi);
  fprintf(out, "], \"failures\": %ld, \"simulated\": %ld, ", s->failures, s->simulated);
  if (ney) {
    fputs("\"rates_are\": \"stratified (Neyman allocation: failures / simulated weight the "
          "strata by their sample counts and are no estimate)\", \"failure_rate_plain\": ",
          out);
    rc_json_number(out, s->failure_rate);
    fputs(", \"blockout_rate_plain\": ", out);
    rc_json_number(out, s->blockout_rate);
    fputs(", ", out);
  }
  if (s->rate_of) {
    fputs("\"rate_of\": ", out);
    rc_json_string(out, s->rate_of);
    fputs(", ", out);
  }
  rc_json_by_outcome(s, ney, out);
  fputs("}, \"blockout_rate\": ", out);
  rc_json_number(out, ney ? sb->p : s->blockout_rate);
  fputs(", \"blockout_ci\": [", out);
  rc_json_number(out, ney ? sb->lo : s->blockout_lo);
  fputs(", ", out);
  rc_json_number(out, ney ? sb->hi : s->blockout_hi);
  fprintf(out, "], \"blockouts_unstalled\": %ld, ", s->blockouts_unstalled);
  rc_json_warnings(s, out);
  if (s->stratified) {
    rc_strata_json(&s->strata, out);
    /* which statistics weight the strata (none while a stratum is empty) */
    fputs(s->weighted ? "\"weighted\": true, \"weighted_stats\": [\"metrics\", \"z_bins\", "
                        "\"input_bins\", \"failure_position\"], \"weights\": \"stratum "
                        "probability / simulated samples in it\", "
                      : "\"weighted\": false, ", out);
  }
  fprintf(out, "\"n\": %ld, ", s->n);
  if (s->keep == RC_KEEP_FAILURES) fputs("\"keep\": \"failures\", ", out);
  fputs("\"outcomes\": {", out);
  bool first = true;
  for (int o = 1; o < RC_OUTCOME_COUNT_; o++) {
    fprintf(out, "%s\"%s\": %ld", first ? "" : ", ", rc_outcome_name(o), s->count[o]);
    first = false;
  }
  fputs("}, \"metrics\": {", out);
  rc_json_metrics(s, out);
  fputs("}, \"z_bins\": ", out);
  if (s->z_input >= 0)
    rc_jbins(out, s, s->input[s->z_input].bin);
  else
    fputs("[]", out);
  fputs(", \"input_bins\": {", out);
  for (int j = 0; j < s->n_inputs; j++) {
    fprintf(out, "%s", j ? ", " : "");
    rc_json_string(out, s->input[j].key);
    fputs(": ", out);
    rc_jbins(out, s, s->input[j].bin);
  }
  fputs("}, \"spearman\": {", out);
  for (int j = 0; j < s->n_inputs; j++) {
    fprintf(out, "%s", j ? ", " : "");
    rc_json_string(out, s->input[j].key);
    fputs(": ", out);
    rc_json_number(out, s->input[j].rho);
  }
  rc_json_positions(s, out);
  if (s->keep == RC_KEEP_FAILURES) fputs("}, \"failure_position_approximate\": true, \"worst\": [", out);
  else fputs("}, \"worst\": [", out);
  rc_json_worst(s, out);
  fputc(']', out);
  if (s->sobol && s->sobol->saltelli) {
    fputs(", \"sobol\": ", out);
    rc_sobol_study_json(s->sobol, out);
  }
  fputs("}\n", out);
}

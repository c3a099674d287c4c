/* rc_summary_store.c - a sweep's summary as rows of its database's summary table. */
#include "batch/rc_summary.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- the summary table ---- */

/* the rows of the summary table as they are filled: labels hold the names made
 * up for a row (an input bin "key[b]", a worst sample's rank) */
typedef struct rc_rows {
  rc_summary_row *rows;
  char (*labels)[96];
  size_t n;
} rc_rows;

#define RC_ROW(sec, nm, st, val, txt)                                                     \
  rw->rows[rw->n++] =                                                                       \
      (rc_summary_row){.section = (sec), .name = (nm), .stat = (st), .value = (val), .text = (txt)}

/* failure, per-outcome and block-out rates, counts, the stratified estimates */
static void rc_rows_rates(rc_rows *rw, const rc_summary *s) {
  RC_ROW("failure_rate", "", "rate", s->failure_rate, NULL);
  RC_ROW("failure_rate", "", "lo95", s->failure_lo, NULL);
  RC_ROW("failure_rate", "", "hi95", s->failure_hi, NULL);
  RC_ROW("failure_rate", "", "failures", (double)s->failures, NULL);
  RC_ROW("failure_rate", "", "simulated", (double)s->simulated, NULL);
  if (s->rate_of) RC_ROW("failure_rate", "", "of", NAN, s->rate_of);
  for (int o = 0; o < RC_OUTCOME_COUNT_; o++) {
    if (!rc_outcome_is_failure((rc_outcome)o) || !s->count[o]) continue;
    RC_ROW("failure_rate", rc_outcome_name(o), "rate", s->rate[o], NULL);
    RC_ROW("failure_rate", rc_outcome_name(o), "lo95", s->rate_lo[o], NULL);
    RC_ROW("failure_rate", rc_outcome_name(o), "hi95", s->rate_hi[o], NULL);
  }
  RC_ROW("samples", "", "count", (double)s->n, NULL);
  if (s->keep == RC_KEEP_FAILURES) RC_ROW("samples", "", "keep", NAN, "failures");
  for (int o = 1; o < RC_OUTCOME_COUNT_; o++)
    RC_ROW("outcome", rc_outcome_name(o), "count", (double)s->count[o], NULL);
  RC_ROW("blockout_rate", "", "rate", s->blockout_rate, NULL);
  RC_ROW("blockout_rate", "", "lo95", s->blockout_lo, NULL);
  RC_ROW("blockout_rate", "", "hi95", s->blockout_hi, NULL);
  RC_ROW("blockout_rate", "", "unstalled", (double)s->blockouts_unstalled, NULL);
  if (s->stratified) {
    /* stratified on z (SPEC 8.2): estimate, variance, interval, plain variance */
    const rc_strata_rate *sr[2] = {&s->strata.failure, &s->strata.blockout};
    const char *nm[2] = {"failure_rate", "blockout_rate"};
    for (int r = 0; r < 2; r++) {
      RC_ROW("stratified", nm[r], "rate", sr[r]->p, NULL);
      RC_ROW("stratified", nm[r], "var", sr[r]->var, NULL);
      RC_ROW("stratified", nm[r], "lo95", sr[r]->lo, NULL);
      RC_ROW("stratified", nm[r], "hi95", sr[r]->hi, NULL);
      RC_ROW("stratified", nm[r], "var_plain", sr[r]->var_plain, NULL);
      RC_ROW("stratified", nm[r], "trusted", sr[r]->thin >= 0 ? 0.0 : 1.0, NULL);
    }
    RC_ROW("stratified", "", "strata", (double)s->strata.K, NULL);
    /* each failure outcome's stratified rate; whether the statistics are weighted */
    for (int o = 0; o < RC_OUTCOME_COUNT_; o++) {
      if (!rc_outcome_is_failure((rc_outcome)o) || !s->count[o]) continue;
      RC_ROW("stratified", rc_outcome_name(o), "rate", s->strata.outcome[o].p, NULL);
      RC_ROW("stratified", rc_outcome_name(o), "lo95", s->strata.outcome[o].lo, NULL);
      RC_ROW("stratified", rc_outcome_name(o), "hi95", s->strata.outcome[o].hi, NULL);
    }
    RC_ROW("stratified", "", "weighted", s->weighted ? 1.0 : 0.0,
           s->weighted ? "metrics, input bins, failure positions" : NULL);
  }
}

/* every metric's n, mean, sd, quantiles, max and min */
static void rc_rows_metrics(rc_rows *rw, const rc_summary *s) {
  for (int k = 0; k < RC_METRIC_COUNT; k++) {
    const rc_describe *d = &s->metric[k];
    const char *nm = rc_metric_names[k];
    RC_ROW("metric", nm, "n", (double)d->n, rc_metric_units[k]);
    RC_ROW("metric", nm, "mean", d->n ? d->mean : NAN, rc_metric_units[k]);
    RC_ROW("metric", nm, "sd", d->n ? d->sd : NAN, rc_metric_units[k]);
    RC_ROW("metric", nm, "p50", d->n ? d->p50 : NAN, rc_metric_units[k]);
    RC_ROW("metric", nm, "p90", d->n ? d->p90 : NAN, rc_metric_units[k]);
    RC_ROW("metric", nm, "p95", d->n ? d->p95 : NAN, rc_metric_units[k]);
    RC_ROW("metric", nm, "p99", d->n ? d->p99 : NAN, rc_metric_units[k]);
    RC_ROW("metric", nm, "max", d->n ? d->max : NAN, rc_metric_units[k]);
    RC_ROW("metric", nm, "min", d->n ? d->min : NAN, rc_metric_units[k]);
    RC_ROW("metric", nm, "p0.1", d->n ? d->p0_1 : NAN, rc_metric_units[k]);
    RC_ROW("metric", nm, "p1", d->n ? d->p1 : NAN, rc_metric_units[k]);
    RC_ROW("metric", nm, "p5", d->n ? d->p5 : NAN, rc_metric_units[k]);
    if (s->keep == RC_KEEP_FAILURES)
      RC_ROW("metric", nm, "quantile_rel_err", s->quantile_rel_err,
             "approximate: p50 p90 p95 p99 p0.1 p1 p5");
  }
}

/* per input: its bins, Spearman, where each failure class sits */
static void rc_rows_inputs(rc_rows *rw, const rc_summary *s) {
  for (int j = 0; j < s->n_inputs; j++) {
    const rc_input_bins *ib = &s->input[j];
    for (int b = 0; b < RC_SUMMARY_BINS; b++) {
      const rc_bin *bn = &ib->bin[b];
      snprintf(rw->labels[rw->n], sizeof rw->labels[rw->n], "%s[%d]", ib->key, b);
      const char *lb = rw->labels[rw->n];
      RC_ROW("input_bin", lb, "lo", bn->lo, ib->unit);
      RC_ROW("input_bin", lb, "hi", bn->hi, ib->unit);
      RC_ROW("input_bin", lb, "n", (double)bn->n, NULL);
      RC_ROW("input_bin", lb, "failures", (double)bn->failures, NULL);
      RC_ROW("input_bin", lb, "rate", bn->rate, NULL);
      RC_ROW("input_bin", lb, "lo95", bn->ci_lo, NULL);
      RC_ROW("input_bin", lb, "hi95", bn->ci_hi, NULL);
      RC_ROW("input_bin", lb, "blockouts", (double)bn->blockouts, NULL);
      for (int o = 1; o < RC_OUTCOME_COUNT_; o++)
        if (s->count[o]) RC_ROW("input_bin", lb, rc_outcome_name(o), (double)bn->count[o], NULL);
    }
    RC_ROW("spearman", ib->key, "rho", ib->rho, "t_engage");
    for (int o = 0; o < RC_OUTCOME_COUNT_; o++) {
      if (!rc_outcome_is_failure((rc_outcome)o) || !s->count[o]) continue;
      RC_ROW("failure_position", ib->key, rc_outcome_name(o), ib->pos[o].pct, "percentile");
      RC_ROW("failure_position", ib->key, rc_outcome_name(o), ib->pos[o].z, "z");
    }
  }
}

/* the worst samples, their inputs and commands */
static void rc_rows_worst(rc_rows *rw, const rc_summary *s) {
  for (int w = 0; w < s->n_worst; w++) {
    const rc_worst *ws = &s->worst[w];
    snprintf(rw->labels[rw->n], sizeof rw->labels[rw->n], "%d", w + 1);
    const char *lb = rw->labels[rw->n];
    RC_ROW("worst", lb, "index", (double)ws->index, rc_outcome_name(ws->outcome));
    RC_ROW("worst", lb, "t_engage", ws->t_engage, NULL);
    RC_ROW("worst", lb, "command", NAN, ws->command);
    for (int j = 0; j < s->n_inputs; j++) RC_ROW("worst", lb, s->input[j].key, ws->input[j], NULL);
  }
}
#undef RC_ROW

rc_status rc_summary_store(rc_store *store, const rc_summary *s, rc_diag *diag) {
  size_t cap = 64 + 18 + 7 * RC_OUTCOME_COUNT_ + RC_METRIC_COUNT * 14 +
               (size_t)s->n_inputs * (RC_SUMMARY_BINS * (7 + RC_OUTCOME_COUNT_) + 1 +
                                      2 * RC_OUTCOME_COUNT_) +
               RC_SUMMARY_WORST * (3 + RC_SPREAD_MAX);
  rc_rows r = {calloc(cap, sizeof *r.rows), calloc(cap, sizeof *r.labels), 0};
  if (!r.rows || !r.labels) {
    free(r.rows);
    free(r.labels);
    snprintf(diag->msg, sizeof diag->msg, "out of memory for the summary table");
    return RC_ERR_NOMEM;
  }
  rc_rows_rates(&r, s);
  rc_rows_metrics(&r, s);
  rc_rows_inputs(&r, s);
  rc_rows_worst(&r, s);
  rc_status st = rc_store_put_summary(store, r.rows, r.n, diag);
  free(r.rows);
  free(r.labels);
  return st;
}

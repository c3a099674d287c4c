/* rc_report_summary.c - the statistics of a sweep's report, from the one engine
 * (batch/rc_summary): the stored summary table when it matches the committed
 * samples, else a summary built afresh over them with rc_summary_build, for the
 * study rebuilt from the run row (its effective parameters and its inputs). */
#include "report/rc_report_cycle.h"
#include "report/rc_report_data.h"
#include "results/rc_run_study.h"

#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "batch/rc_stats.h"
#include "batch/rc_summary.h"
#include "params/rc_spread.h"

/* ---- the stored summary table ---- */

static int rc_rep_input_index(const rc_rep_sweep *w, const char *key) {
  for (int j = 0; j < w->n_in; j++)
    if (strcmp(w->in[j].key, key) == 0) return j;
  return -1;
}

/* the statistics of a metric row, by name */
static const struct {
  const char *stat;
  size_t offset;
} rc_rep_stats[] = {
    {"mean", offsetof(rc_rep_stat, mean)}, {"sd", offsetof(rc_rep_stat, sd)},
    {"p50", offsetof(rc_rep_stat, p50)},   {"p90", offsetof(rc_rep_stat, p90)},
    {"p95", offsetof(rc_rep_stat, p95)},   {"p99", offsetof(rc_rep_stat, p99)},
    {"max", offsetof(rc_rep_stat, max)},   {"min", offsetof(rc_rep_stat, min)},
};

/* a metric row of the table */
static void rc_rep_on_metric(rc_rep_sweep *w, const rc_summary_row *r) {
  int k = rc_rep_metric_index(r->name);
  if (k < 0) return;
  rc_rep_stat *m = &w->sum_metric[k];
  if (!w->sum_metric_has[k]) m->min = NAN; /* a summary of an older railcal has no min */
  w->sum_metric_has[k] = true;
  if (strcmp(r->stat, "n") == 0) m->n = isfinite(r->value) ? (long)r->value : 0;
  for (size_t q = 0; q < sizeof rc_rep_stats / sizeof rc_rep_stats[0]; q++)
    if (strcmp(r->stat, rc_rep_stats[q].stat) == 0)
      *(double *)((char *)m + rc_rep_stats[q].offset) = r->value;
}

/* "key[b]": the range of the summary's bins (distribution bounds or data range) */
static void rc_rep_on_input_bin(rc_rep_sweep *w, const rc_summary_row *r) {
  const char *br = strrchr(r->name, '[');
  if (!br) return;
  char key[160];
  snprintf(key, sizeof key, "%.*s", (int)(br - r->name), r->name);
  int j = rc_rep_input_index(w, key);
  if (j < 0 || !isfinite(r->value)) return;
  int b = atoi(br + 1);
  rc_rep_input *in = &w->in[j];
  if (strcmp(r->stat, "lo") == 0 && b == 0) {
    in->s_lo = r->value;
    in->s_range = true;
  } else if (strcmp(r->stat, "hi") == 0) {
    if (!in->s_range || r->value > in->s_hi) in->s_hi = r->value;
  }
}

/* a row of one of the worst samples */
static void rc_rep_on_worst_row(rc_rep_sweep *w, const rc_summary_row *r) {
  int rank = atoi(r->name);
  if (rank < 1 || rank > RC_REP_WORST) return;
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

/* a row of the stratified estimates: the rates, their intervals, the strata */
static void rc_rep_on_strata_row(rc_rep_sweep *w, const rc_summary_row *r) {
  const int k = strcmp(r->name, "failure_rate") == 0 ? 0
                : strcmp(r->name, "blockout_rate") == 0 ? 1 : -1;
  if (k < 0) {
    if (strcmp(r->stat, "strata") == 0 && isfinite(r->value)) w->strata = (int)r->value;
    if (strcmp(r->stat, "weighted") == 0) w->sum_weighted = r->value == 1.0;
    /* a failure outcome's own stratified rate and interval */
    const int o = r->name[0] ? rc_enum_lookup(rc_outcome_names, r->name) : -1;
    if (o > 0 && rc_outcome_is_failure((rc_outcome)o)) {
      if (strcmp(r->stat, "rate") == 0) w->s_oc_rate[o] = r->value;
      else if (strcmp(r->stat, "lo95") == 0) w->s_oc_lo[o] = r->value;
      else if (strcmp(r->stat, "hi95") == 0) w->s_oc_hi[o] = r->value;
    }
    return;
  }
  w->strat = true;
  if (strcmp(r->stat, "rate") == 0) w->s_rate[k] = r->value;
  else if (strcmp(r->stat, "lo95") == 0) w->s_lo[k] = r->value;
  else if (strcmp(r->stat, "hi95") == 0) w->s_hi[k] = r->value;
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
    rc_rep_on_metric(w, r);
  } else if (strcmp(r->section, "input_bin") == 0) {
    rc_rep_on_input_bin(w, r);
  } else if (strcmp(r->section, "spearman") == 0 && strcmp(r->stat, "rho") == 0) {
    int j = rc_rep_input_index(w, r->name);
    if (j >= 0) {
      w->in[j].rho = r->value;
      w->in[j].has_rho = true;
    }
  } else if (strcmp(r->section, "failure_position") == 0 && r->text &&
             strcmp(r->text, "z") == 0) {
    /* the terminal's "points at" measure: the largest |z| of a failure outcome */
    int j = rc_rep_input_index(w, r->name);
    if (j >= 0 && isfinite(r->value) && !(fabs(r->value) <= w->in[j].mw_z))
      w->in[j].mw_z = fabs(r->value);
  } else if (strcmp(r->section, "worst") == 0) {
    rc_rep_on_worst_row(w, r);
  } else if (strcmp(r->section, "stratified") == 0) {
    rc_rep_on_strata_row(w, r);
  }
  return 0;
}

rc_status rc_rep_summary_read(rc_store *s, rc_rep_sweep *w, rc_diag *diag) {
  w->sum_n = -1;
  w->strat = false;
  w->sum_weighted = false;
  for (int k = 0; k < 2; k++) w->s_rate[k] = w->s_lo[k] = w->s_hi[k] = NAN;
  for (int o = 0; o < RC_OUTCOME_COUNT_; o++) w->s_oc_rate[o] = w->s_oc_lo[o] = w->s_oc_hi[o] = NAN;
  /* the allocation: the dump's "strata: K neyman n_1,...,n_K" line */
  const char *sl = w->run.params_dump ? strstr(w->run.params_dump, "\nstrata: ") : NULL;
  w->neyman = sl && strncmp(sl + strcspn(sl + 9, " \n") + 9, " neyman ", 8) == 0;
  return rc_store_read_summary(s, rc_rep_on_summary, w, diag);
}

/* ---- the study of the run row ---- */

/* the sweep's parameter set and spreads, from its run row alone: the dump gives
 * every effective value (bit for bit), the inputs table each spread as written,
 * resolved against those values as `railcal batch` resolved it */
static rc_status rc_rep_study(const rc_rep_sweep *w, rc_param_set *set, rc_spread_set *spread,
                              char *failures, size_t fsize, rc_diag *diag) {
  const char *key[RC_SPREAD_MAX], *dist[RC_SPREAD_MAX];
  for (int j = 0; j < w->n_in && j < RC_SPREAD_MAX; j++) {
    key[j] = w->in[j].key;
    dist[j] = w->in[j].dist;
  }
  return rc_run_study(w->run.params_dump, w->n_in, key, dist, set, spread, failures, fsize,
                      diag);
}

/* ---- a summary into the report ---- */

static void rc_rep_stat_of(rc_rep_stat *m, const rc_describe *d) {
  *m = (rc_rep_stat){.n = d->n};
  m->mean = d->n ? d->mean : NAN;
  m->sd = d->n ? d->sd : NAN;
  m->p50 = d->n ? d->p50 : NAN;
  m->p90 = d->n ? d->p90 : NAN;
  m->p95 = d->n ? d->p95 : NAN;
  m->p99 = d->n ? d->p99 : NAN;
  m->max = d->n ? d->max : NAN;
  m->min = d->n ? d->min : NAN;
}

/* every statistic of the report from s: metrics, bin ranges, Spearman, worst samples */
static rc_status rc_rep_take(rc_rep_sweep *w, const rc_summary *s, rc_diag *diag) {
  w->sum_weighted = s->weighted;
  for (int k = 0; k < RC_REP_N_METRICS; k++) rc_rep_stat_of(&w->metric[k], &s->metric[k]);
  for (int j = 0; j < w->n_in; j++) {
    rc_rep_input *in = &w->in[j];
    const rc_input_bins *ib = &s->input[j];
    in->s_range = isfinite(ib->bin[0].lo) && isfinite(ib->bin[RC_SUMMARY_BINS - 1].hi);
    in->s_lo = ib->bin[0].lo;
    in->s_hi = ib->bin[RC_SUMMARY_BINS - 1].hi;
    in->rho = ib->rho;
    in->has_rho = true;
    in->mw_z = NAN;
    for (int o = 0; o < RC_OUTCOME_COUNT_; o++)
      if (rc_outcome_is_failure((rc_outcome)o) && s->count[o] && isfinite(ib->pos[o].z) &&
          !(fabs(ib->pos[o].z) <= in->mw_z))
        in->mw_z = fabs(ib->pos[o].z);
  }
  for (int i = 0; i < RC_REP_WORST; i++) {
    free(w->worst[i].command);
    memset(&w->worst[i], 0, sizeof w->worst[i]);
  }
  w->n_worst = s->n_worst < RC_REP_WORST ? s->n_worst : RC_REP_WORST;
  for (int i = 0; i < w->n_worst; i++) {
    rc_rep_worst *ws = &w->worst[i];
    ws->idx = (long long)s->worst[i].index;
    snprintf(ws->outcome, sizeof ws->outcome, "%s", rc_outcome_name(s->worst[i].outcome));
    ws->t_engage = s->worst[i].t_engage;
    for (int j = 0; j < RC_SPREAD_MAX; j++) ws->input[j] = j < w->n_in ? s->worst[i].input[j] : NAN;
    ws->command = strdup(s->worst[i].command);
    if (!ws->command) return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory for the report");
  }
  return RC_OK;
}

/* the sweep's own --set overrides except its spreads, as batch passes them on */
static int rc_rep_plain_sets(char *overrides, const char **sets, int max) {
  int n = 0;
  for (char *o = overrides; o && *o && n < max;) {
    size_t l = strcspn(o, "\n");
    bool end = o[l] == '\0';
    o[l] = '\0';
    if (l > 0 && strncmp(o, "spread.", 7) != 0) sets[n++] = o;
    o += l + !end;
  }
  return n;
}

/* the summary of the committed samples, as `railcal batch` would build it now */
static rc_status rc_rep_fresh(rc_store *s, rc_rep_sweep *w, const char *exe, rc_diag *diag) {
  rc_param_set *set = malloc(sizeof *set);
  rc_spread_set *spread = malloc(sizeof *spread);
  rc_summary *sum = malloc(sizeof *sum);
  char *overrides = strdup(w->run.overrides ? w->run.overrides : "");
  char failures[256];
  rc_status st = RC_OK;
  if (!set || !spread || !sum || !overrides)
    st = rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory for the summary of %s", w->db);
  if (st == RC_OK) st = rc_rep_study(w, set, spread, failures, sizeof failures, diag);
  if (st == RC_OK) {
    const char *sets[256];
    rc_repro repro = {.exe = exe,
                      .param_file = w->run.param_file ? w->run.param_file : "?",
                      .sets = sets,
                      .n_sets = rc_rep_plain_sets(overrides, sets, 256),
                      .noise = set->p.sigma_x > 0.0,
                      .seed = w->run.seed ? strtoull(w->run.seed, NULL, 10) : 0,
                      .failures = failures[0] ? failures : NULL};
    st = rc_summary_build(s, spread, &repro, sum, diag);
  }
  if (st == RC_OK) st = rc_rep_take(w, sum, diag);
  free(set);
  free(spread);
  free(sum);
  free(overrides);
  return st;
}

rc_status rc_rep_summary_use(rc_store *s, rc_rep_sweep *w, const char *exe, rc_diag *diag) {
  bool all = w->sum_ok;
  for (int k = 0; k < RC_REP_N_METRICS && all; k++) all = w->sum_metric_has[k];
  if (all) {
    for (int k = 0; k < RC_REP_N_METRICS; k++) w->metric[k] = w->sum_metric[k];
    w->n_worst = w->sum_worst;
    return RC_OK;
  }
  /* a drive-cycle study's summary holds the cycle's answers (the cycle section),
   * and its inputs (vehicle, event) are no spreads to rebuild a sweep from */
  if (rc_report_is_cycle(s)) {
    w->sum_cycle = true;
    w->sum_ok = false;
  }
  rc_diag why = {{0}};
  rc_status st = w->sum_cycle ? rc_diag_fail(&why, RC_ERR_VALUE, "a drive-cycle study")
                              : rc_rep_fresh(s, w, exe, &why);
  if (st == RC_ERR_NOMEM) return rc_diag_fail(diag, st, "%s", why.msg);
  w->sum_fresh = st == RC_OK;
  if (st != RC_OK) {
    /* the page says why it shows no statistics (an old or damaged run row) */
    snprintf(w->sum_why, sizeof w->sum_why, "%s", why.msg);
    for (int k = 0; k < RC_REP_N_METRICS; k++)
      w->metric[k] = (rc_rep_stat){0, NAN, NAN, NAN, NAN, NAN, NAN, NAN, NAN};
    for (int j = 0; j < w->n_in; j++) {
      w->in[j].has_rho = w->in[j].s_range = false;
      w->in[j].rho = w->in[j].mw_z = NAN;
    }
    w->n_worst = 0;
  }
  return RC_OK;
}

/* rc_cycle_study_summary.c - a drive-cycle study's answers read back from the
 * summary table that rc_cycle_answers_store wrote (railcal report, merge). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "batch/rc_cycle_study.h"

/* the reader's state: the answers and where the oil bins stand */
typedef struct rc_cs_read {
  rc_cycle_answers *a;
  rc_cycle_failed_list *failed;
  bool found;
} rc_cs_read;

/* a gear by name ("1" .. "7", "R"), or -1 */
static int rc_cs_gear(const char *name, size_t len) {
  for (int g = 1; g < RC_GEAR_COUNT_; g++)
    if (strlen(rc_gear_names[g]) == len && !strncmp(rc_gear_names[g], name, len)) return g;
  return -1;
}

/* one stat of a rate's five rows */
static void rc_cs_rate(rc_cycle_rate *r, const char *stat, double v) {
  if (!strcmp(stat, "failed")) r->k = (long)v;
  else if (!strcmp(stat, "events")) r->n = (long)v;
  else if (!strcmp(stat, "rate")) r->rate = v;
  else if (!strcmp(stat, "lo95")) r->lo = v;
  else if (!strcmp(stat, "hi95")) r->hi = v;
}

/* the rows of section cycle */
static void rc_cs_cycle(rc_cycle_answers *a, const rc_summary_row *r) {
  const char *n = r->name, *s = r->stat;
  double v = r->value;
  if (!strcmp(n, "per_event")) rc_cs_rate(&a->per_event, s, v);
  else if (!strcmp(n, "cycle_failed")) rc_cs_rate(&a->cycle_fail, s, v);
  else if (!strcmp(n, "failures_per_1000km"))
    *(strcmp(s, "value") == 0 ? &a->per_1000km
      : strcmp(s, "lo95") == 0 ? &a->per_1000km_lo : &a->per_1000km_hi) = v;
  else if (!strcmp(s, "vehicles")) a->vehicles = (uint64_t)v;
  else if (!strcmp(s, "events_per_vehicle")) a->events = (long)v;
  else if (!strcmp(s, "km_per_vehicle")) a->km = v;
  else if (!strcmp(s, "simulated")) a->simulated = (long)v;
  else if (!strcmp(s, "invalid")) a->invalid = (long)v;
  else if (!strcmp(s, "cycle_km")) a->cycle_km = v;
  else if (!strcmp(s, "life_km")) a->life_km = v;
}

/* the rows of section cycle_gear */
static void rc_cs_gear_row(rc_cycle_answers *a, const rc_summary_row *r) {
  int g = rc_cs_gear(r->name, strlen(r->name));
  if (g < 0) return;
  rc_cycle_gear *x = &a->gear[g];
  static const char *const stats[] = {"events",      "E_cycle_mean", "E_cycle_lo95",
                                      "E_cycle_hi95", "E_cycle_p99", "E_life_mean",
                                      "E_life_p99",  "P_f_peak",     "t_engage_mean"};
  double *f[] = {NULL,           &x->E_cycle_mean, &x->E_cycle_lo, &x->E_cycle_hi,
                 &x->E_cycle_p99, &x->E_life_mean, &x->E_life_p99, &x->P_f_peak,
                 &x->t_engage_mean};
  for (int k = 0; k < 9; k++)
    if (!strcmp(r->stat, stats[k])) {
      if (k == 0) x->events = (long)r->value;
      else *f[k] = r->value;
    }
}

static int rc_cs_on_row(void *user, const rc_summary_row *r) {
  rc_cs_read *c = user;
  rc_cycle_answers *a = c->a;
  if (!strcmp(r->section, "cycle")) {
    c->found = true;
    rc_cs_cycle(a, r);
  } else if (!strcmp(r->section, "cycle_pair")) {
    const char *arrow = strstr(r->name, "->");
    int cg = arrow ? rc_cs_gear(r->name, (size_t)(arrow - r->name)) : -1;
    int tg = arrow ? rc_cs_gear(arrow + 2, strlen(arrow + 2)) : -1;
    if (cg > 0 && tg > 0) rc_cs_rate(&a->pair[cg][tg], r->stat, r->value);
  } else if (!strcmp(r->section, "cycle_oil")) {
    /* the bins come in order, five rows each, starting with "failed" */
    if (!strcmp(r->stat, "failed") && a->n_oil < RC_CYCLE_OIL_BINS)
      a->oil_lo[a->n_oil++] = atof(r->name);
    if (a->n_oil > 0) rc_cs_rate(&a->oil[a->n_oil - 1], r->stat, r->value);
  } else if (!strcmp(r->section, "cycle_gear")) {
    rc_cs_gear_row(a, r);
  } else if (!strcmp(r->section, "cycle_outcome")) {
    int o = rc_enum_lookup(rc_outcome_names, r->name);
    if (o >= 0) a->outcome[o] = (long)r->value;
  } else if (!strcmp(r->section, "cycle_failure") && c->failed && r->text &&
             c->failed->n < RC_CYCLE_FAILED_SHOWN) {
    rc_cycle_failed_list *f = c->failed;
    snprintf(f->id[f->n], sizeof f->id[0], "%s", r->name);
    snprintf(f->command[f->n], sizeof f->command[0], "%s", r->text);
    f->n++;
  }
  return 0;
}

rc_status rc_cycle_answers_from_summary(rc_store *s, rc_cycle_answers *a,
                                        rc_cycle_failed_list *failed, bool *found,
                                        rc_diag *diag) {
  memset(a, 0, sizeof *a);
  if (failed) memset(failed, 0, sizeof *failed);
  for (int g = 0; g < RC_GEAR_COUNT_; g++) {
    rc_cycle_gear *x = &a->gear[g];
    x->E_cycle_mean = x->E_cycle_lo = x->E_cycle_hi = x->E_cycle_p99 = NAN;
    x->E_life_mean = x->E_life_p99 = x->P_f_peak = x->t_engage_mean = NAN;
  }
  rc_cs_read c = {a, failed, false};
  rc_status st = rc_store_read_summary(s, rc_cs_on_row, &c, diag);
  *found = st == RC_OK && c.found;
  return st;
}

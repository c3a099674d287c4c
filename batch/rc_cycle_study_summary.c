/* rc_cycle_study_summary.c - a drive-cycle study's summary table: the answers with
 * the commands of the first failed events written (railcal cycle, merge), and read
 * back (railcal report). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "batch/rc_cycle_study.h"
#include "batch/rc_stats.h"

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
  if (!strcmp(n, "blocking_safety")) {
    if (!strcmp(s, "n")) a->blocking.n = (long)v;
    else if (!strcmp(s, "min")) a->blocking.min = v;
    else if (!strcmp(s, "max")) a->blocking.max = v;
  } else if (!strcmp(n, "per_event")) rc_cs_rate(&a->per_event, s, v);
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
  else if (!strcmp(s, "enforce_blocking")) a->enforce_blocking = v != 0;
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

/* ---- the finished study's summary ---- */

/* the first failed events of a store: their job index and outcome */
typedef struct rc_cs_first {
  int n;
  uint64_t k[RC_CYCLE_FAILED_SHOWN];
  rc_outcome o[RC_CYCLE_FAILED_SHOWN];
} rc_cs_first;

/* one stored row (idx, outcome), in index order; stops after the tenth failure */
static int rc_cs_on_failed(void *user, int n, const char *const *names,
                           const rc_store_value *v) {
  (void)names;
  rc_cs_first *f = user;
  int o = n >= 2 && v[1].text ? rc_enum_lookup(rc_outcome_names, v[1].text) : -1;
  if (o >= 0 && rc_outcome_is_failure((rc_outcome)o)) {
    f->k[f->n] = (uint64_t)v[0].num;
    f->o[f->n++] = (rc_outcome)o;
  }
  return f->n >= RC_CYCLE_FAILED_SHOWN;
}

/* the command of job k into a malloc'ed text without its newline (NULL: no memory) */
static char *rc_cs_command(const rc_cycle_repro *r, const rc_cycle_jobs *jobs, uint64_t k) {
  char *text = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&text, &len);
  if (!f) return NULL;
  rc_cycle_print_command(f, r->exe, r->file, r->sets, r->n_sets, jobs, k);
  if (fclose(f) != 0) {
    free(text);
    return NULL;
  }
  if (len && text[len - 1] == '\n') text[len - 1] = 0;
  return text;
}

rc_status rc_cycle_summary_write(rc_store *st, const rc_cycle_jobs *jobs, const rc_cycle_repro *r,
                                 const rc_cycle_answers *a, const rc_cycle_tally *tally,
                                 FILE *show, rc_diag *diag) {
  enum { SHOWN = RC_CYCLE_FAILED_SHOWN };
  /* streamed: memory does not grow with the stored rows */
  rc_cs_first first = {0};
  rc_status s = rc_store_query(st, "SELECT idx, outcome FROM samples ORDER BY idx", NULL, 0,
                               rc_cs_on_failed, &first, diag);
  if (s != RC_OK) return s;
  rc_summary_row *rows = malloc((SHOWN + RC_CYCLE_TALLY_ROWS) * sizeof *rows);
  char(*tnames)[RC_CYCLE_TALLY_NAME] = malloc(RC_CYCLE_TALLY_ROWS * sizeof *tnames);
  char *texts[SHOWN] = {NULL}, names[SHOWN][48];
  int m = 0;
  const uint64_t E = (uint64_t)jobs->ev->n;
  for (int j = 0; rows && tnames && j < first.n; j++) {
    const uint64_t k = first.k[j];
    if (!(texts[m] = rc_cs_command(r, jobs, k))) break;
    snprintf(names[m], sizeof names[m], "%llu:%llu", (unsigned long long)(k / E),
             (unsigned long long)(k % E));
    if (show) {
      const rc_cycle_event *e = &jobs->ev->e[k % E];
      fprintf(show, "%s  vehicle:event %s  t = %.0f s  %s -> %s  T_oil %.1f degC  %s\n  %s\n",
              m ? "" : "\nfirst failed events (each reproduced by its command)\n", names[m],
              e->t, rc_gear_names[e->gear], rc_gear_names[e->target], e->T_oil,
              rc_outcome_name(first.o[j]), texts[m]);
    }
    rows[m] = (rc_summary_row){"cycle_failure", names[m], "command", NAN, texts[m]};
    m++;
  }
  size_t extra = (size_t)m;
  if (rows && tnames && tally) extra += rc_cycle_tally_put(tally, rows + m, tnames);
  s = rows && tnames && m == first.n ? rc_cycle_answers_store(st, a, rows, extra, diag)
                                     : rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory");
  for (int i = 0; i < m; i++) free(texts[i]);
  free(rows);
  free(tnames);
  return s;
}

/* rc_cycle_study_tally.c - the running tallies of a --keep failures drive-cycle
 * study: its answers without storing every event (see rc_cycle_study.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "batch/rc_stats.h"
#include "batch/rc_cycle_study.h"
#include "core/rc_limits.h"

/* the oil bins of the answers over [lo, hi] (the --keep all rule) */
static void rc_ct_oil_bins(rc_cycle_tally *t, double lo, double hi) {
  t->n_oil = 0;
  if (!(lo <= hi)) return;
  double b0 = floor(lo / RC_CYCLE_OIL_BIN) * RC_CYCLE_OIL_BIN;
  int nb = (int)floor((hi - b0) / RC_CYCLE_OIL_BIN) + 1;
  t->n_oil = nb < RC_CYCLE_OIL_BINS ? nb : RC_CYCLE_OIL_BINS;
  for (int b = 0; b < t->n_oil; b++) t->oil_lo[b] = b0 + b * RC_CYCLE_OIL_BIN;
}

void rc_cycle_tally_init(rc_cycle_tally *t, const rc_cycle_jobs *jobs) {
  memset(t, 0, sizeof *t);
  t->spec = jobs->spec;
  t->ev = jobs->ev;
  t->vehicles = jobs->vehicles;
  for (int g = 0; g < RC_GEAR_COUNT_; g++) t->gear[g].P_max = NAN;
  t->blocking = rc_blocking_range_empty();
  t->enforce_blocking = jobs->nominal->p.enforce_blocking;
  double lo = INFINITY, hi = -INFINITY;
  if (jobs->spec->has_oil) {
    for (int k = 0; k < jobs->ev->n; k++) {
      lo = fmin(lo, jobs->ev->e[k].T_oil);
      hi = fmax(hi, jobs->ev->e[k].T_oil);
    }
  } else {
    const rc_params *p = &jobs->nominal->p;
    if (p->T_oil.has) lo = hi = p->T_oil.v;
    for (int j = 0; j < jobs->spread->n; j++)
      if (jobs->spread->s[j].id == RC_P_T_oil) {
        /* a spread T_oil: its bounds, or the key's range (-40 .. 150 degC) */
        const rc_spread *s = &jobs->spread->s[j];
        lo = isfinite(s->lo) ? fmax(s->lo, -40.0) : -40.0;
        hi = isfinite(s->hi) ? fmin(s->hi, 150.0) : 150.0;
      }
  }
  rc_ct_oil_bins(t, lo, hi);
}

/* the vehicle in progress is complete: its work into the exact sums */
static void rc_ct_close_vehicle(rc_cycle_tally *t) {
  t->closed++;
  for (int g = RC_GEAR_1; g <= RC_GEAR_7; g++) {
    rc_cycle_tally_gear *x = &t->gear[g];
    rc_xsum_add(&x->W_sum, x->W_cur);
    rc_xsum_add_square(&x->W_sum2, x->W_cur);
    x->W_cur = 0;
  }
  for (int r = 0; r < t->spec->repeat; r++) {
    t->cycle_fail.n++;
    t->cycle_fail.k += t->cur_fail[r];
    t->cur_fail[r] = false;
  }
}

/* one row, job k = i E + e: the --keep all answers' rules, in their order */
static void rc_ct_row(rc_cycle_tally *t, const rc_sample_row *row) {
  const uint64_t E = (uint64_t)t->ev->n, e = row->index % E;
  const rc_cycle_event *x = &t->ev->e[e];
  const rc_result *res = &row->res;
  const rc_outcome o = res->outcome;
  const double T = row->input[RC_CYCLE_INPUTS - 1];
  t->outcome[o]++;
  if (rc_outcome_is_simulated(o)) {
    const bool fail = rc_outcome_is_failure(o);
    t->simulated++;
    t->per_event.n++, t->per_event.k += fail;
    t->pair[x->gear][x->target].n++, t->pair[x->gear][x->target].k += fail;
    if (t->n_oil > 0 && isfinite(T)) {
      int b = (int)floor((T - t->oil_lo[0]) / RC_CYCLE_OIL_BIN);
      b = b < 0 ? 0 : b >= t->n_oil ? t->n_oil - 1 : b;
      t->oil[b].n++, t->oil[b].k += fail;
    }
    if (fail) t->cur_fail[x->rep] = true;
    rc_blocking_range_add(&t->blocking, res->blocking_safety);
    rc_cycle_tally_gear *g = &t->gear[x->target];
    g->events++;
    if (isfinite(res->E_f)) g->W_cur += res->E_f / t->spec->repeat;
    if (isfinite(res->P_f_peak) && !(res->P_f_peak <= g->P_max)) g->P_max = res->P_f_peak;
    if (o == RC_OUTCOME_ENGAGED && isfinite(res->t_engage)) {
      rc_xsum_add(&g->t_sum, res->t_engage);
      g->t_n++;
    }
  } else {
    t->invalid++;
  }
  t->next = row->index + 1;
  if (e == E - 1) rc_ct_close_vehicle(t);
}

void rc_cycle_tally_rows(void *user, const rc_sample_row *rows, size_t n) {
  rc_cycle_tally *t = user;
  for (size_t j = 0; j < n; j++) rc_ct_row(t, &rows[j]);
}

static void rc_ct_rate(rc_cycle_rate *r) {
  r->rate = r->n > 0 ? (double)r->k / (double)r->n : NAN;
  rc_wilson(r->k, r->n, RC_Z95, &r->lo, &r->hi);
}

void rc_cycle_tally_answers(const rc_cycle_tally *t, rc_cycle_answers *a) {
  const rc_cycle_events *ev = t->ev;
  const uint64_t N = t->vehicles;
  memset(a, 0, sizeof *a);
  a->vehicles = N;
  a->events = ev->n;
  a->km = ev->km;
  a->cycle_km = ev->cycle_km;
  a->life_km = t->spec->life_km;
  memcpy(a->outcome, t->outcome, sizeof a->outcome);
  a->simulated = t->simulated;
  a->invalid = t->invalid;
  a->per_event = t->per_event;
  a->cycle_fail = t->cycle_fail;
  memcpy(a->pair, t->pair, sizeof a->pair);
  a->n_oil = t->n_oil;
  memcpy(a->oil_lo, t->oil_lo, sizeof a->oil_lo);
  memcpy(a->oil, t->oil, sizeof a->oil);
  a->blocking = t->blocking;
  a->enforce_blocking = t->enforce_blocking;
  a->has_direction = true;
  rc_cycle_direction_of(t->spec, ev, &a->dir);
  rc_ct_rate(&a->per_event);
  rc_ct_rate(&a->cycle_fail);
  for (int c = 0; c < RC_GEAR_COUNT_; c++)
    for (int g = 0; g < RC_GEAR_COUNT_; g++) rc_ct_rate(&a->pair[c][g]);
  for (int b = 0; b < a->n_oil; b++) rc_ct_rate(&a->oil[b]);
  const double per = 1000.0 * (double)ev->n / ev->km;
  a->per_1000km = (double)a->per_event.k / ((double)N * ev->km) * 1000.0;
  a->per_1000km_lo = a->per_event.lo * per;
  a->per_1000km_hi = a->per_event.hi * per;
  for (int g = 0; g < RC_GEAR_COUNT_; g++) {
    const rc_cycle_tally_gear *x = &t->gear[g];
    rc_cycle_gear *y = &a->gear[g];
    y->events = x->events;
    y->P_f_peak = x->P_max;
    if (g < RC_GEAR_1 || g > RC_GEAR_7) continue;
    rc_cycle_gear_moments(y, N, &x->W_sum, &x->W_sum2, &x->t_sum, x->t_n, a->life_km,
                          a->cycle_km);
    y->E_cycle_p99 = NAN; /* needs every vehicle's work: --keep all */
    y->E_life_p99 = NAN;
  }
}

void rc_cycle_tally_add(rc_cycle_tally *t, const rc_cycle_tally *u) {
  t->next = u->next > t->next ? u->next : t->next;
  t->closed += u->closed;
  for (int o = 0; o < RC_OUTCOME_COUNT_; o++) t->outcome[o] += u->outcome[o];
  t->simulated += u->simulated;
  t->invalid += u->invalid;
  t->per_event.n += u->per_event.n, t->per_event.k += u->per_event.k;
  t->cycle_fail.n += u->cycle_fail.n, t->cycle_fail.k += u->cycle_fail.k;
  for (int c = 0; c < RC_GEAR_COUNT_; c++)
    for (int g = 0; g < RC_GEAR_COUNT_; g++)
      t->pair[c][g].n += u->pair[c][g].n, t->pair[c][g].k += u->pair[c][g].k;
  for (int b = 0; b < t->n_oil && b < u->n_oil; b++)
    t->oil[b].n += u->oil[b].n, t->oil[b].k += u->oil[b].k;
  for (int g = 0; g < RC_GEAR_COUNT_; g++) {
    rc_cycle_tally_gear *x = &t->gear[g];
    const rc_cycle_tally_gear *y = &u->gear[g];
    x->events += y->events;
    rc_xsum_add_xsum(&x->W_sum, &y->W_sum);
    rc_xsum_add_xsum(&x->W_sum2, &y->W_sum2);
    rc_xsum_add_xsum(&x->t_sum, &y->t_sum);
    x->t_n += y->t_n;
    if (!isnan(y->P_max) && !(y->P_max <= x->P_max)) x->P_max = y->P_max;
    x->W_cur += y->W_cur;
  }
  for (int r = 0; r < t->spec->repeat && r < RC_CYCLE_REPEAT_MAX; r++)
    t->cur_fail[r] = t->cur_fail[r] || u->cur_fail[r];
  rc_blocking_range_join(&t->blocking, &u->blocking);
}

/* ---- the tally in the summary table (section cycle_tally) ---- */

#define RC_CT_SECTION "cycle_tally"
/* the layout of the rows (2: exact sums as limbs); another one is not read */
#define RC_CT_LAYOUT 2

size_t rc_cycle_tally_put(const rc_cycle_tally *t, rc_summary_row *rows,
                          char (*names)[RC_CYCLE_TALLY_NAME]) {
  size_t n = 0;
  int nn = 0;
#define RC_CT_ROW(name_, stat_, v_) \
  (rows[n++] = (rc_summary_row){RC_CT_SECTION, (name_), (stat_), (double)(v_), NULL})
  RC_CT_ROW("", "layout", RC_CT_LAYOUT);
  RC_CT_ROW("", "next", t->next);
  RC_CT_ROW("", "closed", t->closed);
  RC_CT_ROW("", "simulated", t->simulated);
  RC_CT_ROW("", "invalid", t->invalid);
  RC_CT_ROW("", "failed", t->per_event.k);
  RC_CT_ROW("", "cycles", t->cycle_fail.n);
  RC_CT_ROW("", "cycles_failed", t->cycle_fail.k);
  if (t->blocking.n) {
    RC_CT_ROW("", "blocking_n", t->blocking.n);
    RC_CT_ROW("", "blocking_min", t->blocking.min);
    RC_CT_ROW("", "blocking_max", t->blocking.max);
  }
  for (int o = 0; o < RC_OUTCOME_COUNT_; o++)
    if (t->outcome[o]) RC_CT_ROW(rc_outcome_name((rc_outcome)o), "outcome", t->outcome[o]);
  for (int c = 0; c < RC_GEAR_COUNT_; c++)
    for (int g = 0; g < RC_GEAR_COUNT_; g++)
      if (t->pair[c][g].n) {
        snprintf(names[nn], sizeof names[nn], "%d", c * RC_GEAR_COUNT_ + g);
        RC_CT_ROW(names[nn], "pair_n", t->pair[c][g].n);
        RC_CT_ROW(names[nn++], "pair_k", t->pair[c][g].k);
      }
  for (int b = 0; b < t->n_oil; b++)
    if (t->oil[b].n) {
      snprintf(names[nn], sizeof names[nn], "%d", b);
      RC_CT_ROW(names[nn], "oil_n", t->oil[b].n);
      RC_CT_ROW(names[nn++], "oil_k", t->oil[b].k);
    }
  for (int g = 0; g < RC_GEAR_COUNT_; g++) {
    const rc_cycle_tally_gear *x = &t->gear[g];
    if (!x->events && x->W_cur == 0 && t->closed == 0) continue;
    snprintf(names[nn], sizeof names[nn], "%d", g);
    const char *nm = names[nn++];
    RC_CT_ROW(nm, "events", x->events);
    RC_CT_ROW(nm, "P_max", x->P_max);
    RC_CT_ROW(nm, "t_n", x->t_n);
    RC_CT_ROW(nm, "W_cur", x->W_cur);
    /* the exact sums: a row per nonzero limb of the canonical form, named gear.limb */
    const rc_xsum *sums[] = {&x->W_sum, &x->W_sum2, &x->t_sum};
    const char *stats[] = {"W_sum", "W_sum2", "t_sum"};
    for (int q = 0; q < 3; q++) {
      rc_xsum u = *sums[q];
      rc_xsum_normalize(&u);
      for (int l = 0; l < RC_XSUM_LIMBS; l++)
        if (u.limb[l]) {
          snprintf(names[nn], sizeof names[nn], "%d.%d", g, l);
          RC_CT_ROW(names[nn++], stats[q], u.limb[l]);
        }
    }
  }
  for (int r = 0; r < t->spec->repeat; r++)
    if (t->cur_fail[r]) {
      snprintf(names[nn], sizeof names[nn], "%d", r);
      RC_CT_ROW(names[nn++], "cur_fail", 1);
    }
#undef RC_CT_ROW
  return n;
}

/* one row of section cycle_tally back into the tally */
static int rc_ct_on_row(void *user, const rc_summary_row *r) {
  void **u = user;
  rc_cycle_tally *t = u[0];
  if (strcmp(r->section, RC_CT_SECTION)) return 0;
  *(bool *)u[1] = true;
  const char *s = r->stat;
  const double v = r->value;
  const int i = atoi(r->name);
  if (!strcmp(s, "next")) t->next = (uint64_t)v;
  else if (!strcmp(s, "closed")) t->closed = (uint64_t)v;
  else if (!strcmp(s, "simulated")) t->simulated = t->per_event.n = (long)v;
  else if (!strcmp(s, "invalid")) t->invalid = (long)v;
  else if (!strcmp(s, "failed")) t->per_event.k = (long)v;
  else if (!strcmp(s, "cycles")) t->cycle_fail.n = (long)v;
  else if (!strcmp(s, "cycles_failed")) t->cycle_fail.k = (long)v;
  else if (!strcmp(s, "blocking_n")) t->blocking.n = (long)v;
  else if (!strcmp(s, "blocking_min")) t->blocking.min = v;
  else if (!strcmp(s, "blocking_max")) t->blocking.max = v;
  else if (!strcmp(s, "outcome")) {
    int o = rc_enum_lookup(rc_outcome_names, r->name);
    if (o >= 0) t->outcome[o] = (long)v;
  } else if (!strncmp(s, "pair_", 5) && i >= 0 && i < RC_GEAR_COUNT_ * RC_GEAR_COUNT_) {
    rc_cycle_rate *p = &t->pair[i / RC_GEAR_COUNT_][i % RC_GEAR_COUNT_];
    *(s[5] == 'n' ? &p->n : &p->k) = (long)v;
  } else if (!strncmp(s, "oil_", 4) && i >= 0 && i < t->n_oil) {
    *(s[4] == 'n' ? &t->oil[i].n : &t->oil[i].k) = (long)v;
  } else if (!strcmp(s, "cur_fail") && i >= 0 && i < RC_CYCLE_REPEAT_MAX) {
    t->cur_fail[i] = true;
  } else if (!strcmp(s, "layout")) {
    *(bool *)u[2] = v == RC_CT_LAYOUT;
  } else if (i >= 0 && i < RC_GEAR_COUNT_) {
    rc_cycle_tally_gear *x = &t->gear[i];
    const char *dot = strchr(r->name, '.');
    const int l = dot ? atoi(dot + 1) : -1;
    rc_xsum *sum = !strcmp(s, "W_sum") ? &x->W_sum : !strcmp(s, "W_sum2") ? &x->W_sum2
                   : !strcmp(s, "t_sum") ? &x->t_sum : NULL;
    if (sum && l >= 0 && l < RC_XSUM_LIMBS) sum->limb[l] = (int64_t)v;
    else if (!strcmp(s, "events")) x->events = (long)v;
    else if (!strcmp(s, "P_max")) x->P_max = v;
    else if (!strcmp(s, "t_n")) x->t_n = (long)v;
    else if (!strcmp(s, "W_cur")) x->W_cur = v;
  }
  return 0;
}

rc_status rc_cycle_tally_get(rc_store *s, rc_cycle_tally *t, bool *found, rc_diag *diag) {
  bool layout = false;
  *found = false;
  void *u[3] = {t, found, &layout};
  rc_status st = rc_store_read_summary(s, rc_ct_on_row, u, diag);
  *found = *found && layout;
  return st;
}

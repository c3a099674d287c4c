/* rc_cycle_study.c - the jobs and the answers of a drive-cycle study (SPEC 10). */
#include "batch/rc_cycle_study.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "batch/rc_stats.h"
#include "core/rc_limits.h"
#include "results/rc_percent.h"

/* the normal quantile of a 95 % interval */

static const char *const rc_cycle_input_keys[RC_CYCLE_INPUTS] = {
    "cycle.vehicle",        "cycle.event",          "cycle.t",      "scenario.current_gear",
    "scenario.target_gear", "scenario.w_cc",        "scenario.w_oc", "scenario.T_oil"};
static const char *const rc_cycle_input_units[RC_CYCLE_INPUTS] = {"-",     "-",     "s",
                                                                  "-",     "-",     "rad/s",
                                                                  "rad/s", "degC"};

/* the sample id (noise stream, z) of event e of vehicle i */
static uint64_t rc_cycle_sample_id(uint64_t i, uint64_t e) { return i << 32 | e; }

rc_status rc_cycle_jobs_init(rc_cycle_jobs *jobs, const rc_param_set *nominal,
                             const rc_spread_set *spread, const rc_cycle_spec *spec,
                             const rc_cycle_events *ev, uint64_t seed, uint64_t vehicles,
                             rc_diag *diag) {
  memset(jobs, 0, sizeof *jobs);
  *jobs = (rc_cycle_jobs){nominal, spread, spec, ev, {0}, -1, vehicles, ""};
  if (spread->n > RC_CYCLE_SPREAD_MAX)
    return rc_diag_fail(diag, RC_ERR_VALUE,
                        "%d spread inputs; expected at most %d in a cycle study", spread->n,
                        RC_CYCLE_SPREAD_MAX);
  if (ev->n < 1 || ev->n > RC_CYCLE_EVENTS_MAX)
    return rc_diag_fail(diag, RC_ERR_VALUE, "%d events per vehicle; expected 1 to %d", ev->n,
                        RC_CYCLE_EVENTS_MAX);
  if (vehicles < 1 || vehicles >= (UINT64_C(1) << 31))
    return rc_diag_fail(diag, RC_ERR_RANGE, "%llu vehicles; expected 1 to 2^31 - 1",
                        (unsigned long long)vehicles);
  for (int j = 0; j < spread->n; j++)
    if (spread->s[j].id == RC_P_z) jobs->z_input = j;
  /* FNV-1a over what makes the events: their scenarios and the per_gear values */
  uint64_t h = 1469598103934665603u;
  for (int k = 0; k < ev->n; k++) {
    const rc_cycle_event *e = &ev->e[k];
    const double v[] = {e->t, (double)e->gear, (double)e->target, e->w_cc, e->w_oc, e->T_oil};
    const unsigned char *b = (const unsigned char *)v;
    for (size_t i = 0; i < sizeof v; i++) h = (h ^ b[i]) * 1099511628211u;
  }
  for (int k = 0; k < spec->n_per_gear; k++) {
    const rc_cycle_override *o = &spec->per_gear[k];
    const double v[] = {(double)o->gear, (double)o->id, (double)o->element, o->value};
    const unsigned char *b = (const unsigned char *)v;
    for (size_t i = 0; i < sizeof v; i++) h = (h ^ b[i]) * 1099511628211u;
  }
  snprintf(jobs->fingerprint, sizeof jobs->fingerprint, "%d events %016llx", ev->n,
           (unsigned long long)h);
  /* mc points of any index: vehicles (parts) and sample ids (z) */
  return rc_sampler_init(&jobs->sampler, RC_PLAN_MC, seed, UINT64_MAX, spread->n, diag);
}

bool rc_cycle_job(void *user, uint64_t k, rc_params *p, uint64_t *sample, rc_sample_row *row) {
  const rc_cycle_jobs *J = user;
  const rc_spread_set *sp = J->spread;
  const uint64_t E = (uint64_t)J->ev->n, i = k / E, e = k % E;
  const rc_cycle_event *ev = &J->ev->e[e];
  double u[RC_PLAN_MAX_DIMS], uz[RC_PLAN_MAX_DIMS];
  *sample = rc_cycle_sample_id(i, e);
  rc_sampler_point(&J->sampler, i, u);
  if (J->z_input >= 0) rc_sampler_point(&J->sampler, *sample, uz);
  for (int j = 0; j < sp->n; j++) {
    double value = rc_spread_quantile(&sp->s[j], j == J->z_input ? uz[j] : u[j]);
    rc_spread_apply(&sp->s[j], p, value);
    row->input[RC_CYCLE_INPUTS + j] = value;
  }
  /* per_gear values of the other gears back to nominal, then the event's */
  for (int g = 0; g < J->spec->n_per_gear; g++) {
    const rc_cycle_override *o = &J->spec->per_gear[g];
    rc_param_set_value(p, o->id, o->element, rc_param_get(&J->nominal->p, o->id, o->element));
  }
  rc_cycle_apply(J->spec, ev, p);
  row->index = k;
  const double in[RC_CYCLE_INPUTS] = {(double)i,         (double)e,     ev->t,
                                      (double)ev->gear,  (double)ev->target,
                                      ev->w_cc,          ev->w_oc,
                                      p->T_oil.has ? p->T_oil.v : NAN};
  memcpy(row->input, in, sizeof in);
  return true;
}

void rc_cycle_meta(const rc_cycle_jobs *jobs, rc_run_meta *meta) {
  const rc_spread_set *sp = jobs->spread;
  meta->n_inputs = RC_CYCLE_INPUTS + sp->n;
  for (int j = 0; j < RC_CYCLE_INPUTS; j++) {
    meta->input_key[j] = rc_cycle_input_keys[j];
    meta->input_dist[j] = j == 1 ? jobs->fingerprint : "cycle";
    meta->input_unit[j] = rc_cycle_input_units[j];
  }
  for (int j = 0; j < sp->n; j++) {
    meta->input_key[RC_CYCLE_INPUTS + j] = sp->s[j].path;
    meta->input_dist[RC_CYCLE_INPUTS + j] = sp->s[j].text;
    meta->input_unit[RC_CYCLE_INPUTS + j] = rc_param_infos[sp->s[j].id].unit;
  }
  meta->keep = RC_KEEP_ALL;
}

void rc_cycle_meta_keep(const rc_cycle_jobs *jobs, rc_keep_mode keep, rc_run_meta *meta) {
  meta->keep = keep;
  /* the store's own tally bins: one bin for the cycle's inputs, a spread input's
   * bounds (the answers come from the study's own tallies) */
  for (int j = 0; j < meta->n_inputs && j < RC_SPREAD_MAX; j++) {
    const rc_spread *s = j >= RC_CYCLE_INPUTS ? &jobs->spread->s[j - RC_CYCLE_INPUTS] : NULL;
    bool ok = s && isfinite(s->lo) && isfinite(s->hi) && s->hi > s->lo;
    meta->bin_lo[j] = ok ? s->lo : 0.0;
    meta->bin_hi[j] = ok ? s->hi : 0.0;
  }
}

void rc_cycle_print_command(FILE *out, const char *exe, const char *file,
                            const char *const *sets, int n_sets, const rc_cycle_jobs *jobs,
                            uint64_t k) {
  rc_params *p = malloc(sizeof *p);
  rc_sample_row *row = malloc(sizeof *row);
  if (!p || !row) {
    free(p);
    free(row);
    fprintf(out, "(out of memory)\n");
    return;
  }
  *p = jobs->nominal->p;
  uint64_t sample = 0;
  rc_cycle_job((void *)jobs, k, p, &sample, row);
  fprintf(out, "%s sim %s", exe, file);
  for (int i = 0; i < n_sets; i++)
    if (strncmp(sets[i], "spread.", 7)) fprintf(out, " --set '%s'", sets[i]);
  for (int j = 0; j < jobs->spread->n; j++)
    rc_cycle_print_set(out, jobs->spread->s[j].path, jobs->spread->s[j].id,
                       row->input[RC_CYCLE_INPUTS + j]);
  rc_cycle_print_sets(out, jobs->spec, &jobs->ev->e[k % (uint64_t)jobs->ev->n]);
  /* the noise stream only when there is noise (as batch's worst-sample commands):
   * without it --seed/--sample change nothing and sim notes that they do not */
  if (p->sigma_x > 0.0)
    fprintf(out, " --seed %llu --sample %llu", (unsigned long long)jobs->sampler.seed,
            (unsigned long long)sample);
  fputc('\n', out);
  free(p);
  free(row);
}

/* ---- the answers ---- */

static void rc_rate_set(rc_cycle_rate *r) {
  r->rate = r->n > 0 ? (double)r->k / (double)r->n : NAN;
  rc_wilson(r->k, r->n, RC_Z95, &r->lo, &r->hi);
}

/* the oil bins over the events' temperatures */
static void rc_oil_bins(const double *T, size_t n, rc_cycle_answers *a) {
  double lo = INFINITY, hi = -INFINITY;
  for (size_t k = 0; k < n; k++)
    if (isfinite(T[k])) {
      lo = fmin(lo, T[k]);
      hi = fmax(hi, T[k]);
    }
  a->n_oil = 0;
  if (!(lo <= hi)) return;
  double b0 = floor(lo / RC_CYCLE_OIL_BIN) * RC_CYCLE_OIL_BIN;
  int nb = (int)floor((hi - b0) / RC_CYCLE_OIL_BIN) + 1;
  a->n_oil = nb < RC_CYCLE_OIL_BINS ? nb : RC_CYCLE_OIL_BINS;
  for (int b = 0; b < a->n_oil; b++) a->oil_lo[b] = b0 + b * RC_CYCLE_OIL_BIN;
}

void rc_cycle_gear_moments(rc_cycle_gear *g, uint64_t N, const rc_xsum *W, const rc_xsum *W2,
                           const rc_xsum *t_engage, long t_n, double life_km, double cycle_km) {
  double mean, sd;
  rc_xsum_moments((int64_t)N, W, W2, &mean, &sd);
  if (N < 2) sd = 0.0;
  g->E_cycle_mean = mean;
  g->E_cycle_lo = mean - RC_Z95 * sd / sqrt((double)N);
  g->E_cycle_hi = mean + RC_Z95 * sd / sqrt((double)N);
  g->E_life_mean = mean * life_km / cycle_km;
  g->t_engage_mean = t_n ? rc_xsum_value(t_engage) / (double)t_n : NAN;
}

/* per gear: friction work per cycle over the vehicles (W[i] for vehicle i) */
static void rc_gear_work(double *W, uint64_t N, const rc_xsum *t_sum, long t_n,
                         const rc_cycle_answers *a, rc_cycle_gear *g) {
  rc_xsum s[2];
  memset(s, 0, sizeof s);
  for (uint64_t i = 0; i < N; i++) {
    rc_xsum_add(&s[0], W[i]);
    rc_xsum_add_square(&s[1], W[i]);
  }
  rc_cycle_gear_moments(g, N, &s[0], &s[1], t_sum, t_n, a->life_km, a->cycle_km);
  qsort(W, N, sizeof *W, rc_cmp_double);
  g->E_cycle_p99 = rc_quantile_sorted(W, N, 0.99);
  g->E_life_p99 = g->E_cycle_p99 * a->life_km / a->cycle_km;
}

/* the answers from the rows of a study, job k = i E + e: outcome, T_oil [degC,
 * NaN: none], E_f [J], P_f_peak [W], t_engage [s]. RC_ERR_NOMEM */
static rc_status rc_cycle_answers_compute(const rc_cycle_spec *spec, const rc_cycle_events *ev,
                                          uint64_t N, const rc_outcome *outcome, const double *T,
                                          const double *E_f, const double *P_f,
                                          const double *t_eng, rc_cycle_answers *a,
                                          rc_diag *diag) {
  const uint64_t E = (uint64_t)ev->n;
  const size_t n = (size_t)(N * E);
  memset(a, 0, sizeof *a);
  a->vehicles = N;
  a->events = ev->n;
  a->km = ev->km;
  a->cycle_km = ev->cycle_km;
  a->life_km = spec->life_km;
  double *W = calloc((size_t)N * RC_GEAR_COUNT_, sizeof *W);
  long *t_n = calloc(RC_GEAR_COUNT_, sizeof *t_n);
  rc_xsum *t_sum = calloc(RC_GEAR_COUNT_, sizeof *t_sum);
  bool *cyc = calloc((size_t)spec->repeat, sizeof *cyc);
  if (!W || !t_n || !t_sum || !cyc) {
    free(W), free(t_n), free(t_sum), free(cyc);
    return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory for the answers of %llu vehicles",
                        (unsigned long long)N);
  }
  rc_oil_bins(T, n, a);
  for (int g = 0; g < RC_GEAR_COUNT_; g++) a->gear[g].P_f_peak = NAN;
  for (uint64_t i = 0; i < N; i++) {
    memset(cyc, 0, (size_t)spec->repeat * sizeof *cyc);
    for (uint64_t e = 0; e < E; e++) {
      const size_t k = (size_t)(i * E + e);
      const rc_cycle_event *x = &ev->e[e];
      const rc_outcome o = outcome[k];
      a->outcome[o]++;
      if (!rc_outcome_is_simulated(o)) {
        a->invalid++;
        continue;
      }
      const bool fail = rc_outcome_is_failure(o);
      a->simulated++;
      a->per_event.n++, a->per_event.k += fail;
      a->pair[x->gear][x->target].n++, a->pair[x->gear][x->target].k += fail;
      if (a->n_oil > 0 && isfinite(T[k])) {
        int b = (int)floor((T[k] - a->oil_lo[0]) / RC_CYCLE_OIL_BIN);
        b = b < 0 ? 0 : b >= a->n_oil ? a->n_oil - 1 : b;
        a->oil[b].n++, a->oil[b].k += fail;
      }
      if (fail) cyc[x->rep] = true;
      rc_cycle_gear *g = &a->gear[x->target];
      g->events++;
      if (isfinite(E_f[k])) W[i * RC_GEAR_COUNT_ + x->target] += E_f[k] / spec->repeat;
      if (isfinite(P_f[k]) && !(P_f[k] <= g->P_f_peak)) g->P_f_peak = P_f[k];
      if (o == RC_OUTCOME_ENGAGED && isfinite(t_eng[k])) {
        rc_xsum_add(&t_sum[x->target], t_eng[k]);
        t_n[x->target]++;
      }
    }
    for (int r = 0; r < spec->repeat; r++) a->cycle_fail.n++, a->cycle_fail.k += cyc[r];
  }
  rc_rate_set(&a->per_event);
  rc_rate_set(&a->cycle_fail);
  for (int c = 0; c < RC_GEAR_COUNT_; c++)
    for (int t = 0; t < RC_GEAR_COUNT_; t++) rc_rate_set(&a->pair[c][t]);
  for (int b = 0; b < a->n_oil; b++) rc_rate_set(&a->oil[b]);
  /* failures per 1000 km: the per-event rate times the events per 1000 km */
  const double per = 1000.0 * (double)E / ev->km;
  a->per_1000km = (double)a->per_event.k / ((double)N * ev->km) * 1000.0;
  a->per_1000km_lo = a->per_event.lo * per;
  a->per_1000km_hi = a->per_event.hi * per;
  double *col = malloc((size_t)N * sizeof *col);
  for (int g = RC_GEAR_1; col && g <= RC_GEAR_7; g++) {
    for (uint64_t i = 0; i < N; i++) col[i] = W[i * RC_GEAR_COUNT_ + g];
    rc_gear_work(col, N, &t_sum[g], t_n[g], a, &a->gear[g]);
  }
  rc_status st = col ? RC_OK : rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory");
  free(col), free(W), free(t_n), free(t_sum), free(cyc);
  return st;
}

rc_status rc_cycle_answers_read(rc_store *s, const rc_cycle_spec *spec, const rc_cycle_events *ev,
                                uint64_t N, rc_cycle_answers *a, rc_diag *diag) {
  rc_outcome *o = NULL;
  double *T = NULL, *E = NULL, *P = NULL, *t = NULL, *B = NULL;
  size_t n = 0, n2 = 0, nb = 0;
  rc_status st = rc_store_read_outcomes(s, &o, &n, diag);
  if (st == RC_OK) st = rc_store_read_column(s, "scenario.T_oil", &T, &n2, diag);
  if (st == RC_OK) st = rc_store_read_column(s, "E_f", &E, &n2, diag);
  if (st == RC_OK) st = rc_store_read_column(s, "P_f_peak", &P, &n2, diag);
  if (st == RC_OK) st = rc_store_read_column(s, "t_engage", &t, &n2, diag);
  if (st == RC_OK && n != (size_t)(N * (uint64_t)ev->n))
    st = rc_diag_fail(diag, RC_ERR_INTERNAL, "the database holds %zu events; expected %llu", n,
                      (unsigned long long)(N * (uint64_t)ev->n));
  if (st == RC_OK) st = rc_store_read_column(s, "blocking_safety", &B, &nb, diag);
  if (st == RC_OK) st = rc_cycle_answers_compute(spec, ev, N, o, T, E, P, t, a, diag);
  if (st == RC_OK) {
    a->has_direction = true;
    rc_cycle_direction_of(spec, ev, &a->dir);
  }
  /* blocking_safety of the simulated events, and whether the study assumed blocking */
  if (st == RC_OK) {
    a->blocking = rc_blocking_range_empty();
    for (size_t k = 0; k < nb && k < n; k++)
      if (rc_outcome_is_simulated(o[k])) rc_blocking_range_add(&a->blocking, B[k]);
    rc_run_info info = {0};
    st = rc_store_read_run(s, &info, diag);
    if (st == RC_OK) a->enforce_blocking = rc_blocking_enforced(info.params_dump);
    rc_run_info_free(&info);
  }
  free(o), free(T), free(E), free(P), free(t), free(B);
  return st;
}

/* ---- output ---- */

static void rc_rate_text(FILE *out, const char *label, const rc_cycle_rate *r) {
  rc_pct_text t = rc_pct_interval(r->rate, r->lo, r->hi);
  fprintf(out, "  %-22s %7ld / %-8ld %9s %%  [%s, %s] %%\n", label, r->k, r->n, t.est, t.lo, t.hi);
}

static void rc_cycle_direction_text(FILE *out, const rc_cycle_direction *d);
static void rc_cycle_direction_json(FILE *out, const rc_cycle_direction *d);

void rc_cycle_answers_text(FILE *out, const rc_cycle_answers *a) {
  char label[64];
  fprintf(out, "%llu vehicles x %ld events (%.3f km each, %ld simulated, %ld invalid)\n\n",
          (unsigned long long)a->vehicles, a->events, a->km, a->simulated, a->invalid);
  fprintf(out, "failures                 failed / events       rate   (95 %% Wilson)\n");
  rc_rate_text(out, "per event", &a->per_event);
  rc_rate_text(out, "cycles failed", &a->cycle_fail);
  fprintf(out, "  %-22s %9.4g  [%.4g, %.4g]\n", "failures per 1000 km", a->per_1000km,
          a->per_1000km_lo, a->per_1000km_hi);
  char warn[512];
  if (rc_blocking_warning_of(RC_BLOCKING_CYCLE, a->enforce_blocking, a->blocking.n,
                             a->blocking.min, a->blocking.max, warn, sizeof warn))
    fprintf(out, "%s\n", warn);
  fprintf(out, "\noutcomes\n");
  for (int o = 0; o < RC_OUTCOME_COUNT_; o++)
    if (a->outcome[o]) fprintf(out, "  %-22s %7ld\n", rc_outcome_name((rc_outcome)o), a->outcome[o]);
  fprintf(out, "\nfailure rate per gear pair (current -> target)\n");
  for (int c = 1; c < RC_GEAR_COUNT_; c++)
    for (int t = 1; t < RC_GEAR_COUNT_; t++)
      if (a->pair[c][t].n) {
        snprintf(label, sizeof label, "%s -> %s", rc_gear_names[c], rc_gear_names[t]);
        rc_rate_text(out, label, &a->pair[c][t]);
      }
  if (a->n_oil) fprintf(out, "\nfailure rate per oil temperature\n");
  for (int b = 0; b < a->n_oil; b++)
    if (a->oil[b].n) {
      snprintf(label, sizeof label, "T_oil %g..%g degC", a->oil_lo[b],
               a->oil_lo[b] + RC_CYCLE_OIL_BIN);
      rc_rate_text(out, label, &a->oil[b]);
    }
  fprintf(out, "\nper target gear   events  E_f/cycle mean [J] (95 %%)   p99 [J]   "
               "life mean [kJ]  life p99 [kJ]   P_f_peak [W]  t_engage [ms]\n");
  for (int g = RC_GEAR_1; g <= RC_GEAR_7; g++) {
    const rc_cycle_gear *x = &a->gear[g];
    if (!x->events) continue;
    fprintf(out, "  %-14s %7ld  %9.4g [%.4g, %.4g]  %9.4g  %14.4g  %13.4g  %13.4g  %13.4g\n",
            rc_gear_names[g], x->events, x->E_cycle_mean, x->E_cycle_lo, x->E_cycle_hi,
            x->E_cycle_p99, x->E_life_mean / 1e3, x->E_life_p99 / 1e3, x->P_f_peak,
            x->t_engage_mean * 1e3);
  }
  fprintf(out, "(life: x %.6g km / %.5g km per cycle)\n", a->life_km, a->cycle_km);
  bool p99 = true;
  for (int g = RC_GEAR_1; g <= RC_GEAR_7; g++) p99 &= !a->gear[g].events || !isnan(a->gear[g].E_cycle_p99);
  if (!p99)
    fprintf(out, "(p99 nan: a --keep failures study keeps no vehicle's work; the p99 over the "
                 "vehicles needs --keep all)\n");
  if (a->has_direction) rc_cycle_direction_text(out, &a->dir);
}

/* a number or null */
static void rc_jnum(FILE *out, double v) {
  if (isfinite(v))
    fprintf(out, "%.17g", v);
  else
    fputs("null", out);
}

static void rc_jrate(FILE *out, const rc_cycle_rate *r) {
  fprintf(out, "{\"failed\": %ld, \"events\": %ld, \"rate\": ", r->k, r->n);
  rc_jnum(out, r->rate);
  fputs(", \"lo95\": ", out);
  rc_jnum(out, r->lo);
  fputs(", \"hi95\": ", out);
  rc_jnum(out, r->hi);
  fputs("}", out);
}

/* ---- the events against their shift's direction ---- */

void rc_cycle_direction_of(const rc_cycle_spec *spec, const rc_cycle_events *ev,
                           rc_cycle_direction *d) {
  memset(d, 0, sizeof *d);
  d->w_oc_ratio = spec->w_oc_ratio;
  d->w_oc_ratio_up = spec->w_oc_ratio_up;
  d->events = ev->n;
  for (int k = 0; k < ev->n; k++) {
    const rc_cycle_event *e = &ev->e[k];
    d->pair_events[e->gear][e->target]++;
    d->step[e->gear][e->target] = e->ratio_step;
    d->ratio[e->gear][e->target] = e->w_oc_ratio;
    if (!e->reversed) continue;
    d->reversed++;
    d->pair_reversed[e->gear][e->target]++;
  }
}

/* the open shaft's rule of the study: "w_oc = 0.7 w_cc ..." */
static void rc_direction_rule(char *buf, size_t size, const rc_cycle_direction *d) {
  if (isnan(d->w_oc_ratio_up))
    snprintf(buf, size, "SPEC 10: w_oc = %.6g w_cc for every event", d->w_oc_ratio);
  else
    snprintf(buf, size, "w_oc = %.6g w_cc, upshifts %.6g w_cc (cycle.w_oc_ratio_up, beyond "
             "SPEC 10)", d->w_oc_ratio, d->w_oc_ratio_up);
}

/* the direction lines of the text summary: a headline; with reversed events a
 * table per gear pair and what it means */
static void rc_cycle_direction_text(FILE *out, const rc_cycle_direction *d) {
  char rule[160], gears[64] = "";
  rc_direction_rule(rule, sizeof rule, d);
  fprintf(out, "\nsynchronized against their shift's direction: %ld of %ld events per vehicle "
          "(%s)\n", d->reversed, d->events, rule);
  if (!d->reversed) return;
  fprintf(out, "  %-14s %7s  %18s  %9s  %s\n", "pair", "events", "i_target/i_current",
          "w_oc/w_cc", "gear - sleeve speed at the command");
  bool target[RC_GEAR_COUNT_] = {false}, up = false, down = false;
  for (int c = 1; c < RC_GEAR_COUNT_; c++)
    for (int t = 1; t < RC_GEAR_COUNT_; t++) {
      if (!d->pair_reversed[c][t]) continue;
      char label[32];
      snprintf(label, sizeof label, "%s -> %s", rc_gear_names[c], rc_gear_names[t]);
      /* gear w_oc / i_t against sleeve w_cc / i_c, relative to the sleeve */
      fprintf(out, "  %-14s %7ld  %18.4g  %9.4g  %+.1f %%\n", label, d->pair_reversed[c][t],
              d->step[c][t], d->ratio[c][t], 100.0 * (d->ratio[c][t] / d->step[c][t] - 1.0));
      target[t] = true;
      up |= t > c;
      down |= t < c;
    }
  size_t n = 0;
  for (int g = 1; g < RC_GEAR_COUNT_; g++)
    if (target[g] && n < sizeof gears) {
      int w = snprintf(gears + n, sizeof gears - n, "%s%s", n ? ", " : "", rc_gear_names[g]);
      if (w > 0) n += (size_t)w;
    }
  if (up)
    fprintf(out, "(the cone speeds the gear of these upshifts up, as in a downshift, or hardly "
                 "at all near the step:\n the E_f, life and t_engage of target gears %s above "
                 "are this assumption's, not a real\n upshift's, whose open shaft turns faster; "
                 "cycle.w_oc_ratio_up sets the open shaft of upshifts\n (about 1 under the "
                 "model's drag: docs/cycle.md, Limits))\n", gears);
  if (down)
    fprintf(out, "(the cone slows the gear of these downshifts down, as in an upshift: "
                 "cycle.w_oc_ratio is above\n their ratio step i_target/i_current)\n");
}

/* the direction as a JSON object */
static void rc_cycle_direction_json(FILE *out, const rc_cycle_direction *d) {
  fprintf(out, "{\"w_oc_ratio\": %.17g, \"w_oc_ratio_up\": ", d->w_oc_ratio);
  if (isnan(d->w_oc_ratio_up))
    fputs("null", out);
  else
    fprintf(out, "%.17g", d->w_oc_ratio_up);
  fprintf(out, ", \"events\": %ld, \"reversed\": %ld, \"pairs\": [", d->events, d->reversed);
  bool first = true;
  for (int c = 1; c < RC_GEAR_COUNT_; c++)
    for (int t = 1; t < RC_GEAR_COUNT_; t++) {
      if (!d->pair_reversed[c][t]) continue;
      fprintf(out, "%s{\"current\": \"%s\", \"target\": \"%s\", \"events\": %ld, "
              "\"ratio_step\": %.17g, \"w_oc_ratio\": %.17g, \"slip\": %.17g}",
              first ? "" : ", ", rc_gear_names[c], rc_gear_names[t], d->pair_reversed[c][t],
              d->step[c][t], d->ratio[c][t], d->ratio[c][t] / d->step[c][t] - 1.0);
      first = false;
    }
  fputs("]}", out);
}

void rc_cycle_answers_json(FILE *out, const rc_cycle_answers *a) {
  fprintf(out, "{\"vehicles\": %llu, \"events_per_vehicle\": %ld, \"km_per_vehicle\": ",
          (unsigned long long)a->vehicles, a->events);
  rc_jnum(out, a->km);
  fprintf(out, ", \"simulated\": %ld, \"invalid\": %ld, \"outcomes\": {", a->simulated,
          a->invalid);
  bool first = true;
  for (int o = 0; o < RC_OUTCOME_COUNT_; o++)
    if (a->outcome[o]) {
      fprintf(out, "%s\"%s\": %ld", first ? "" : ", ", rc_outcome_name((rc_outcome)o),
              a->outcome[o]);
      first = false;
    }
  fputs("}, \"per_event\": ", out);
  rc_jrate(out, &a->per_event);
  fputs(", \"cycle_failed\": ", out);
  rc_jrate(out, &a->cycle_fail);
  fputs(", \"failures_per_1000km\": {\"value\": ", out);
  rc_jnum(out, a->per_1000km);
  fputs(", \"lo95\": ", out);
  rc_jnum(out, a->per_1000km_lo);
  fputs(", \"hi95\": ", out);
  rc_jnum(out, a->per_1000km_hi);
  fputs("}, \"pairs\": [", out);
  first = true;
  for (int c = 1; c < RC_GEAR_COUNT_; c++)
    for (int t = 1; t < RC_GEAR_COUNT_; t++)
      if (a->pair[c][t].n) {
        fprintf(out, "%s{\"current\": \"%s\", \"target\": \"%s\", \"rate\": ", first ? "" : ", ",
                rc_gear_names[c], rc_gear_names[t]);
        rc_jrate(out, &a->pair[c][t]);
        fputs("}", out);
        first = false;
      }
  fputs("], \"oil\": [", out);
  for (int b = 0; b < a->n_oil; b++) {
    fprintf(out, "%s{\"T_lo\": %.17g, \"T_hi\": %.17g, \"rate\": ", b ? ", " : "", a->oil_lo[b],
            a->oil_lo[b] + RC_CYCLE_OIL_BIN);
    rc_jrate(out, &a->oil[b]);
    fputs("}", out);
  }
  fputs("], \"gears\": [", out);
  first = true;
  for (int g = RC_GEAR_1; g <= RC_GEAR_7; g++) {
    const rc_cycle_gear *x = &a->gear[g];
    if (!x->events) continue;
    fprintf(out, "%s{\"gear\": \"%s\", \"events\": %ld", first ? "" : ", ", rc_gear_names[g],
            x->events);
    const char *names[] = {"E_cycle_mean", "E_cycle_lo95", "E_cycle_hi95", "E_cycle_p99",
                           "E_life_mean",  "E_life_p99",   "P_f_peak",     "t_engage_mean"};
    const double v[] = {x->E_cycle_mean, x->E_cycle_lo, x->E_cycle_hi, x->E_cycle_p99,
                        x->E_life_mean,  x->E_life_p99, x->P_f_peak,   x->t_engage_mean};
    for (int k = 0; k < 8; k++) {
      fprintf(out, ", \"%s\": ", names[k]);
      rc_jnum(out, v[k]);
    }
    fputs("}", out);
    first = false;
  }
  fputs("], ", out);
  if (a->has_direction) {
    fputs("\"direction\": ", out);
    rc_cycle_direction_json(out, &a->dir);
    fputs(", ", out);
  }
  fputs("\"warnings\": [", out);
  rc_blocking_json_of(RC_BLOCKING_CYCLE, a->enforce_blocking, a->blocking.n, a->blocking.min,
                      a->blocking.max, out);
  fputs("]}\n", out);
}

/* summary rows of a rate */
static size_t rc_rate_rows(rc_summary_row *r, const char *section, const char *name,
                           const rc_cycle_rate *x) {
  const char *stats[] = {"failed", "events", "rate", "lo95", "hi95"};
  const double v[] = {(double)x->k, (double)x->n, x->rate, x->lo, x->hi};
  for (int i = 0; i < 5; i++) r[i] = (rc_summary_row){section, name, stats[i], v[i], NULL};
  return 5;
}

rc_status rc_cycle_answers_store(rc_store *s, const rc_cycle_answers *a,
                                 const rc_summary_row *extra, size_t n_extra, rc_diag *diag) {
  enum { MAX = 5 * 64 + 5 * RC_CYCLE_OIL_BINS + 10 * 8 + 64 + 4 + RC_OUTCOME_COUNT_ };
  rc_summary_row *rows = malloc((MAX + n_extra) * sizeof *rows);
  char (*names)[32] = malloc(80 * sizeof *names);
  if (!rows || !names) {
    free(rows), free(names);
    return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory for the summary");
  }
  size_t n = 0;
  int nn = 0;
  rows[n++] = (rc_summary_row){"cycle", "", "vehicles", (double)a->vehicles, NULL};
  rows[n++] = (rc_summary_row){"cycle", "", "events_per_vehicle", (double)a->events, NULL};
  rows[n++] = (rc_summary_row){"cycle", "", "km_per_vehicle", a->km, NULL};
  n += rc_rate_rows(&rows[n], "cycle", "per_event", &a->per_event);
  n += rc_rate_rows(&rows[n], "cycle", "cycle_failed", &a->cycle_fail);
  rows[n++] = (rc_summary_row){"cycle", "failures_per_1000km", "value", a->per_1000km, NULL};
  rows[n++] = (rc_summary_row){"cycle", "failures_per_1000km", "lo95", a->per_1000km_lo, NULL};
  rows[n++] = (rc_summary_row){"cycle", "failures_per_1000km", "hi95", a->per_1000km_hi, NULL};
  for (int c = 1; c < RC_GEAR_COUNT_; c++)
    for (int t = 1; t < RC_GEAR_COUNT_; t++)
      if (a->pair[c][t].n) {
        snprintf(names[nn], 32, "%s->%s", rc_gear_names[c], rc_gear_names[t]);
        n += rc_rate_rows(&rows[n], "cycle_pair", names[nn++], &a->pair[c][t]);
      }
  for (int b = 0; b < a->n_oil; b++) {
    snprintf(names[nn], 32, "%g..%g degC", a->oil_lo[b], a->oil_lo[b] + RC_CYCLE_OIL_BIN);
    n += rc_rate_rows(&rows[n], "cycle_oil", names[nn++], &a->oil[b]);
  }
  for (int g = RC_GEAR_1; g <= RC_GEAR_7; g++) {
    const rc_cycle_gear *x = &a->gear[g];
    const char *stats[] = {"events",      "E_cycle_mean", "E_cycle_lo95", "E_cycle_hi95",
                           "E_cycle_p99", "E_life_mean",  "E_life_p99",   "P_f_peak",
                           "t_engage_mean"};
    const double v[] = {(double)x->events, x->E_cycle_mean, x->E_cycle_lo,
                        x->E_cycle_hi,     x->E_cycle_p99,  x->E_life_mean,
                        x->E_life_p99,     x->P_f_peak,     x->t_engage_mean};
    for (int k = 0; k < 9; k++)
      rows[n++] = (rc_summary_row){"cycle_gear", rc_gear_names[g], stats[k], v[k], NULL};
  }
  /* what a report needs to show the text output's tables again */
  rows[n++] = (rc_summary_row){"cycle", "", "simulated", (double)a->simulated, NULL};
  rows[n++] = (rc_summary_row){"cycle", "", "invalid", (double)a->invalid, NULL};
  rows[n++] = (rc_summary_row){"cycle", "", "cycle_km", a->cycle_km, NULL};
  rows[n++] = (rc_summary_row){"cycle", "", "life_km", a->life_km, NULL};
  /* the blocking warning's data (docs/model.md "The blocking assumption") */
  rows[n++] = (rc_summary_row){"cycle", "", "enforce_blocking", a->enforce_blocking, NULL};
  if (a->blocking.n) {
    rows[n++] = (rc_summary_row){"cycle", "blocking_safety", "n", (double)a->blocking.n, NULL};
    rows[n++] = (rc_summary_row){"cycle", "blocking_safety", "min", a->blocking.min, NULL};
    rows[n++] = (rc_summary_row){"cycle", "blocking_safety", "max", a->blocking.max, NULL};
  }
  for (int o = 0; o < RC_OUTCOME_COUNT_; o++)
    if (a->outcome[o])
      rows[n++] = (rc_summary_row){"cycle_outcome", rc_outcome_name((rc_outcome)o), "count",
                                   (double)a->outcome[o], NULL};
  for (size_t i = 0; i < n_extra; i++) rows[n++] = extra[i];
  rc_status st = rc_store_put_summary(s, rows, n, diag);
  free(rows), free(names);
  return st;
}

/* rc_tune_cycle.c - a tune's sample set from a drive cycle: the events of N
 * vehicles as `railcal cycle` draws them, and the per-cycle figures. */
#include "optimize/rc_tune_cycle.h"

#include "params/rc_check.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "batch/rc_cycle_study.h"
#include "batch/rc_stats.h"
#include "core/rc_limits.h"

/* the jobs of one sample set (first: rc_cycle_job takes it as its rc_cycle_jobs)
 * and the cycles of the vehicle being counted */
typedef struct rc_tune_cycle_set {
  rc_cycle_jobs jobs;
  bool cyc[RC_CYCLE_REPEAT_MAX];
} rc_tune_cycle_set;

struct rc_tune_cycle {
  rc_cycle_spec spec;
  rc_cycle_trace trace;
  rc_cycle_events ev;
  rc_tune_cycle_set set[2];  /* the tuning set, the validation set */
};

/* "file:line" (or the option) where option k was given, "" for a default */
static const char *rc_given(const rc_tune_spec *s, rc_tune_key k) { return s->where[k]; }

/* the keys of a tune without a cycle: no per-cycle constraint, no validation.vehicles */
static rc_status rc_check_no_cycle(const rc_tune_spec *s, rc_diag *diag) {
  for (int k = 0; k < s->n_con; k++) {
    const rc_tune_constraint *c = &s->con[k];
    if (c->metric != RC_TUNE_M_CYCLE_FAILURE_RATE) continue;
    return rc_diag_fail(diag, RC_ERR_VALUE,
                        "%s:%d: tune.constraints.cycle_failure_rate.%s: a per-cycle figure "
                        "without a drive cycle; expected tune.vehicles: N over the file's cycle: "
                        "section (docs/tune.md, tuning over a drive cycle)",
                        c->file, c->line, rc_tune_cstat_names[c->stat]);
  }
  if (rc_given(s, RC_TK_VAL_VEHICLES)[0])
    return rc_diag_fail(diag, RC_ERR_VALUE,
                        "%s: tune.validation.vehicles: given without tune.vehicles; expected "
                        "both (a cycle tune) or neither",
                        rc_given(s, RC_TK_VAL_VEHICLES));
  return RC_OK;
}

/* the keys a cycle's events replace: points, samples, plan and their validation twins */
static rc_status rc_check_cycle_keys(const rc_tune_spec *s, rc_diag *diag) {
  const char *wv = rc_given(s, RC_TK_VEHICLES);
  if (s->n_pts > 0)
    return rc_diag_fail(diag, RC_ERR_VALUE,
                        "%s: tune.vehicles: a drive-cycle tune with operating points (tune.points."
                        "%s at %s:%d); expected one sample source: the cycle's events or the "
                        "points",
                        wv, s->pts[0].name, s->pts[0].file, s->pts[0].line);
  static const struct {
    rc_tune_key k;
    const char *key;
  } replaced[] = {{RC_TK_SAMPLES, "samples"},
                  {RC_TK_PLAN, "plan"},
                  {RC_TK_VAL_SAMPLES, "validation.samples"},
                  {RC_TK_VAL_PLAN, "validation.plan"}};
  for (size_t i = 0; i < sizeof replaced / sizeof replaced[0]; i++)
    if (rc_given(s, replaced[i].k)[0])
      return rc_diag_fail(diag, RC_ERR_VALUE,
                          "%s: tune.%s: the sample set of a drive-cycle tune is the events of its "
                          "vehicles (tune.vehicles at %s); expected no %s (the size is %s)",
                          rc_given(s, replaced[i].k), replaced[i].key, wv, replaced[i].key,
                          strstr(replaced[i].key, "validation") ? "validation.vehicles"
                                                                 : "vehicles");
  int64_t vv = s->val_vehicles > 0 ? s->val_vehicles : s->vehicles;
  if (vv < s->vehicles)
    return rc_diag_fail(diag, RC_ERR_VALUE,
                        "%s: tune.validation.vehicles: %lld are fewer than the %lld vehicles of "
                        "the sample set (%s); expected at least as many",
                        rc_given(s, RC_TK_VAL_VEHICLES), (long long)vv, (long long)s->vehicles,
                        wv);
  return RC_OK;
}

/* a tunable that per_gear also sets would be tuned for the other gears only */
static rc_status rc_check_per_gear(const rc_tune_spec *s, const rc_cycle_spec *cs,
                                   rc_diag *diag) {
  for (int i = 0; i < s->n; i++)
    for (int g = 0; g < cs->n_per_gear; g++)
      if (cs->per_gear[g].id == s->t[i].id)
        return rc_diag_fail(diag, RC_ERR_VALUE,
                            "%s:%d: tune.tunables.%s: also set per gear (cycle.per_gear.%s.%s at "
                            "%s); expected a key that is either tuned or set per gear",
                            s->t[i].file, s->t[i].line, rc_param_infos[s->t[i].id].path,
                            rc_gear_names[cs->per_gear[g].gear], cs->per_gear[g].path,
                            cs->per_gear[g].where);
  return RC_OK;
}

/* an upper95 bound on the per-cycle rate that even no failed cycle cannot meet */
static rc_status rc_check_cycle_upper95(const rc_tune_spec *s, int repeat, rc_diag *diag) {
  const double z2 = RC_Z95 * RC_Z95;
  const double cycles = (double)s->vehicles * repeat;
  for (int k = 0; k < s->n_con; k++) {
    const rc_tune_constraint *c = &s->con[k];
    if (c->metric != RC_TUNE_M_CYCLE_FAILURE_RATE || c->stat != RC_TUNE_CS_UPPER95) continue;
    double hi0 = z2 / (cycles + z2);
    if (hi0 <= c->bound) continue;
    return rc_diag_fail(diag, RC_ERR_VALUE,
                        "%s:%d: tune.constraints.cycle_failure_rate.upper95: %.6g cannot hold "
                        "with %.0f cycles (%lld vehicles x repeat %d): even no failed cycle has a "
                        "95 %% Wilson upper bound of %.6g; expected at least %.0f cycles or a "
                        "bound of at least %.6g",
                        c->file, c->line, c->bound, cycles, (long long)s->vehicles, repeat, hi0,
                        ceil(z2 / c->bound - z2), hi0);
  }
  return RC_OK;
}

/* the cycle: section, its trace and events of file into c */
static rc_status rc_load_cycle(const char *file, const rc_tune_spec *s, const rc_param_set *set,
                               const rc_spread_set *spread, rc_tune_cycle *c, rc_diag *diag) {
  bool has = false;
  rc_status st = rc_cycle_has(file, &has, diag);
  if (st == RC_OK && !has)
    return rc_diag_fail(diag, RC_ERR_MISSING,
                        "%s: tune.vehicles: %s has no cycle: section (nor its base chain); "
                        "expected a cycle file (docs/cycle.md) or no tune.vehicles",
                        rc_given(s, RC_TK_VEHICLES), file);
  if (st == RC_OK) st = rc_cycle_read(file, &c->spec, diag);
  if (st == RC_OK) st = rc_check_cycle_models(&c->spec, set, spread, diag);
  if (st == RC_OK) st = rc_cycle_trace_read(c->spec.speed, &c->trace, diag);
  if (st == RC_OK) st = rc_cycle_events_make(&c->spec, &set->p, &c->trace, &c->ev, diag);
  if (st == RC_OK && c->ev.n < 1)
    st = rc_diag_fail(diag, RC_ERR_VALUE,
                      "%s: tune.vehicles: the cycle of %s has no event (no gear or preselection "
                      "change above cycle.shift.v_min); expected a trace with preselections",
                      rc_given(s, RC_TK_VEHICLES), file);
  return st;
}

rc_status rc_tune_cycle_prepare(const char *file, rc_tune_spec *s, const rc_param_set *set,
                                const rc_spread_set *spread, rc_tune_cycle **out,
                                rc_diag *diag) {
  *out = NULL;
  if (s->vehicles == 0) return rc_check_no_cycle(s, diag);
  rc_status st = rc_check_cycle_keys(s, diag);
  if (st != RC_OK) return st;
  rc_tune_cycle *c = calloc(1, sizeof *c);
  if (!c) return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory for the drive cycle");
  st = rc_load_cycle(file, s, set, spread, c, diag);
  if (st == RC_OK) st = rc_check_per_gear(s, &c->spec, diag);
  if (st == RC_OK) st = rc_check_cycle_upper95(s, c->spec.repeat, diag);
  if (st != RC_OK) {
    rc_tune_cycle_free(c);
    return st;
  }
  /* the events are the sample sets: their sizes for every figure and check */
  if (s->val_vehicles == 0) s->val_vehicles = s->vehicles;
  s->samples = s->vehicles * c->ev.n;
  s->val_samples = s->val_vehicles * c->ev.n;
  s->plan = s->val_plan = RC_PLAN_MC;
  *out = c;
  return RC_OK;
}

/* the per-cycle figures of a run: the cycles (vehicle x repeat) with a failed event */
static void rc_cycle_reduce(void *user, const rc_outcome *o, int64_t n, rc_tune_figures *f) {
  rc_tune_cycle_set *cs = user;
  const rc_cycle_jobs *J = &cs->jobs;
  const int64_t E = J->ev->n;
  const int R = J->spec->repeat;
  f->cycle = true;
  f->cycles = (int64_t)J->vehicles * R;
  f->cycles_failed = 0;
  for (int64_t i = 0; (i + 1) * E <= n; i++) {
    memset(cs->cyc, 0, sizeof cs->cyc[0] * (size_t)R);
    for (int64_t e = 0; e < E; e++) {
      rc_outcome x = o[i * E + e];
      if (rc_outcome_is_simulated(x) && rc_outcome_is_failure(x)) cs->cyc[J->ev->e[e].rep] = true;
    }
    for (int r = 0; r < R; r++) f->cycles_failed += cs->cyc[r];
  }
  if (f->infeasible) {
    f->cycle_failure_rate = f->cycle_lo = f->cycle_hi = NAN;
    return;
  }
  f->cycle_failure_rate = (double)f->cycles_failed / (double)f->cycles;
  rc_wilson((long)f->cycles_failed, (long)f->cycles, RC_Z95, &f->cycle_lo, &f->cycle_hi);
}

rc_status rc_tune_cycle_eval_new(rc_tune_cycle *c, bool val, const rc_param_set *nominal,
                                 const rc_spread_set *spread, const rc_tune_spec *spec,
                                 int threads, rc_tune_eval **out, rc_diag *diag) {
  const uint64_t seed = (uint64_t)(val ? spec->val_seed : spec->seed);
  const uint64_t N = (uint64_t)(val ? spec->val_vehicles : spec->vehicles);
  const int64_t n = (int64_t)N * c->ev.n;
  rc_tune_cycle_set *cs = &c->set[val];
  rc_status st = rc_tune_eval_new(nominal, spread, spec, RC_PLAN_MC, seed, n, threads, out, diag);
  /* the jobs over the evaluator's candidate set: the gains of each run, and
   * per_gear's keys back to its values between gears */
  if (st == RC_OK)
    st = rc_cycle_jobs_init(&cs->jobs, rc_tune_eval_candidate(*out), spread, &c->spec, &c->ev,
                            seed, N, diag);
  if (st != RC_OK) {
    rc_tune_eval_free(*out);
    *out = NULL;
    return st;
  }
  rc_tune_eval_set_jobs(*out, rc_cycle_job, cs, rc_cycle_reduce);
  return RC_OK;
}

void rc_tune_cycle_free(rc_tune_cycle *c) {
  if (!c) return;
  rc_cycle_events_free(&c->ev);
  rc_cycle_trace_free(&c->trace);
  free(c);
}

rc_status rc_tune_cycle_sync(const rc_tune_cycle *c, const rc_tune_spec *spec,
                             const rc_param_set *set, rc_tune_sync_events *out, rc_diag *diag) {
  rc_tune_sync_events_init(out, (long long)spec->vehicles);
  rc_param_set *ev_set = malloc(sizeof *ev_set);
  if (!ev_set) return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory");
  rc_status st = RC_OK;
  for (int e = 0; e < c->ev.n && st == RC_OK; e++) {
    const rc_cycle_event *ev = &c->ev.e[e];
    *ev_set = *set;
    rc_cycle_apply(&c->spec, ev, &ev_set->p);
    char name[64];
    snprintf(name, sizeof name, "event %d", e);
    rc_tune_sync one;
    st = rc_tune_sync_check(spec, ev_set, name, &one, diag);
    if (st == RC_OK)
      rc_tune_sync_events_add(out, e, ev->gear, ev->target, c->spec.has_oil ? ev->T_oil : NAN,
                              &one);
  }
  free(ev_set);
  if (st == RC_OK) rc_tune_sync_events_finish(out);
  return st;
}

const char *rc_tune_set_unit(const rc_tune_spec *spec) {
  return spec->vehicles > 0 ? "event" : "sample";
}

void rc_tune_set_words(const rc_tune_spec *spec, bool val, char *buf, size_t size) {
  const long long n = (long long)(val ? spec->val_samples : spec->samples);
  const long long seed = (long long)(val ? spec->val_seed : spec->seed);
  if (spec->vehicles > 0)
    snprintf(buf, size, "%lld events of %lld vehicles (drive cycle, seed %lld)", n,
             (long long)(val ? spec->val_vehicles : spec->vehicles), seed);
  else
    snprintf(buf, size, "%lld samples (%s, seed %lld)", n,
             rc_plan_names[val ? spec->val_plan : spec->plan], seed);
}

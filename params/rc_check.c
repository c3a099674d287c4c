/* rc_check.c - load and check everything a parameter file holds (rc_check.h). */
#include <stdlib.h>
#include <string.h>

#include "params/rc_check.h"
#include "params/rc_compile.h"
#include "params/rc_params_internal.h"
#include "params/rc_yaml_internal.h"

/* the sampling: section as batch reads it without command-line options */
static rc_status rc_check_sampling(const rc_param_set *s, rc_diag *d) {
  if (s->p.plan != RC_PLAN_SOBOL || (unsigned)s->p.samples < RC_SOBOL_SAMPLES_MAX) return RC_OK;
  char where[604];
  return rc_fail(d, RC_ERR_RANGE, rc_param_where(s, RC_P_samples, where, sizeof where), NULL,
                 rc_param_infos[RC_P_samples].path,
                 "%d samples with plan sobol; expected fewer than 2^30 = %u (GSL's Sobol "
                 "sequence has 30 bits), or plan mc or lhs",
                 s->p.samples, RC_SOBOL_SAMPLES_MAX);
}

/* true when the file or its base chain has a non-empty tune: section */
static rc_status rc_has_tune(const char *path, bool *has, rc_diag *diag) {
  rc_section *sec = calloc(1, sizeof *sec);
  *has = false;
  if (!sec) {
    snprintf(diag->msg, sizeof diag->msg, "%s: out of memory reading the tune section", path);
    return RC_ERR_NOMEM;
  }
  rc_status st = rc_yaml_read_section(path, "tune", sec, diag);
  *has = st == RC_OK && sec->n > 0;
  free(sec);
  return st;
}

/* the cycle: section, its trace and its events, as railcal cycle reads them */
static rc_status rc_check_cycle(const char *path, rc_file_check *out, rc_diag *diag) {
  rc_status st = rc_cycle_read(path, &out->cycle, diag);
  if (st == RC_OK) st = rc_cycle_check(&out->cycle, &out->set, &out->spread, diag);
  rc_cycle_trace tr = {0};
  rc_cycle_events ev = {0};
  if (st == RC_OK) st = rc_cycle_trace_read(out->cycle.speed, &tr, diag);
  if (st == RC_OK) st = rc_cycle_events_make(&out->cycle, &out->set.p, &tr, &ev, diag);
  out->cycle_events = ev.n;
  rc_cycle_events_free(&ev);
  rc_cycle_trace_free(&tr);
  return st;
}

rc_status rc_file_load_run(const char *path, const char *const *overrides, int n_overrides,
                           rc_param_set *set, rc_spread_set *spread, rc_diag *diag) {
  rc_status st = rc_params_load(path, overrides, n_overrides, set, diag);
  if (st == RC_OK) st = rc_spread_load(path, overrides, n_overrides, set, spread, diag);
  return st;
}

/* (rc_tune_spec.h) the point's mode, and its own tune: section valid with the
 * tuned file's tunables and bounds; what is wrong in it names its own line */
rc_status rc_tune_spec_check_point(const rc_tune_spec *spec, int k, const rc_param_set *set,
                                   const rc_param_set *pset, rc_diag *diag) {
  const rc_tune_point *p = &spec->pts[k];
  char where[600], key[160];
  snprintf(where, sizeof where, "%s:%d", p->file, p->line);
  snprintf(key, sizeof key, "points.%s.file", p->name);
  if (pset->p.mode != set->p.mode)
    return rc_fail(diag, RC_ERR_VALUE, where, "tune.", key,
                   "%s has controller.mode: %s, the tuned file %s; expected one controller mode "
                   "for one calibration",
                   p->path, rc_mode_names[pset->p.mode], rc_mode_names[set->p.mode]);
  /* its own tune: section, if any, must be valid and tune the same keys within
   * the same bounds; what is wrong in it is blamed on its own line */
  rc_tune_spec *other = malloc(sizeof *other);
  if (!other) return RC_ERR_NOMEM;
  rc_diag od = {{0}};
  rc_status st = rc_tune_spec_read(p->path, other, &od);
  if (st == RC_ERR_MISSING && other->section_where[0] == '\0') {
    st = RC_OK; /* no tune: section: nothing to compare */
  } else if (st != RC_OK) {
    /* the one diagnostic writer: a message too long for diag keeps its end,
     * its longest words (paths) shortened in the middle */
    rc_diag_fail(diag, st, "%s (operating point %s, named at %s)", od.msg, p->name, where);
  } else {
    int i = 0;
    while (i < spec->n && i < other->n && other->t[i].id == spec->t[i].id &&
           other->t[i].lower == spec->t[i].lower && other->t[i].upper == spec->t[i].upper)
      i++;
    if (i < spec->n || i < other->n) {
      char at[600], okey[200];
      const rc_tunable *t = i < other->n ? &other->t[i] : NULL;
      if (t) {
        snprintf(at, sizeof at, "%s:%d", t->file, t->line);
        snprintf(okey, sizeof okey, "tunables.%s", rc_param_infos[t->id].path);
      } else {
        snprintf(at, sizeof at, "%s", other->section_where);
        snprintf(okey, sizeof okey, "tunables");
      }
      const rc_tunable *u = i < spec->n ? &spec->t[i] : NULL;
      char want[700] = "no more tunables";
      if (u)
        snprintf(want, sizeof want, "%s in [%.15g, %.15g] as %s:%d", rc_param_infos[u->id].path,
                 u->lower, u->upper, u->file, u->line);
      if (t)
        st = rc_fail(diag, RC_ERR_VALUE, at, "tune.", okey,
                     "[%.15g, %.15g] in operating point %s (named at %s), another tunable or "
                     "bound than the tuned file's; expected %s (one shared calibration) or no "
                     "tune: section",
                     t->lower, t->upper, p->name, where, want);
      else
        st = rc_fail(diag, RC_ERR_VALUE, at, "tune.", okey,
                     "operating point %s (named at %s) tunes fewer keys than the tuned file; "
                     "expected %s (one shared calibration) or no tune: section",
                     p->name, where, want);
    }
  }
  free(other);
  return st;
}

/* true when a message starts with a location "FILE:LINE: " */
static bool rc_has_location(const char *msg) {
  const char *c = strchr(msg, ':');
  while (c && c[1] >= '0' && c[1] <= '9') {
    const char *d = c + 1;
    while (*d >= '0' && *d <= '9') d++;
    if (d[0] == ':' && d[1] == ' ') return c > msg;
    c = strchr(c + 1, ':');
  }
  return false;
}

/* diag's message about a point's files with the point named after it: "<msg>
 * (operating point NAME, named at FILE:LINE: tune.points.NAME.file)", blamed on
 * the line in the point's files it names; a message without a location (a read
 * error) gets the including file's location in front */
static void rc_point_blame(const rc_tune_point *p, rc_diag *diag) {
  char msg[sizeof diag->msg];
  memcpy(msg, diag->msg, sizeof msg);
  msg[sizeof msg - 1] = '\0';
  /* rc_diag_fail: what does not fit is shortened in its longest words (paths),
   * never cut off at the end */
  if (rc_has_location(msg))
    rc_diag_fail(diag, RC_OK, "%s (operating point %s, named at %s:%d: tune.points.%s.file)", msg,
                 p->name, p->file, p->line, p->name);
  else
    rc_diag_fail(diag, RC_OK, "%s:%d: tune.points.%s.file: %s: %s", p->file, p->line, p->name,
                 p->path, msg);
}

rc_status rc_tune_point_load(const rc_tune_spec *spec, int k, const rc_param_set *set,
                             rc_param_set *pset, rc_spread_set *pspread, rc_diag *diag) {
  const rc_tune_point *p = &spec->pts[k];
  rc_status st = rc_file_load_run(p->path, NULL, 0, pset, pspread, diag);
  if (st != RC_OK) {
    rc_point_blame(p, diag);
    return st;
  }
  if (st == RC_OK) st = rc_tune_spec_check_point(spec, k, set, pset, diag);
  if (st != RC_OK) return st;
  /* a tunable also spread at a point would not be the shared calibration */
  for (int i = 0; i < spec->n; i++)
    for (int s = 0; s < pspread->n; s++)
      if (pspread->s[s].id == spec->t[i].id) {
        int w = snprintf(diag->msg, sizeof diag->msg,
                         "%s:%d: tune.points.%s.file: %s spreads the tunable %s (%s:%d); "
                         "expected a key that is either tuned or spread",
                         p->file, p->line, p->name, p->path, rc_param_infos[spec->t[i].id].path,
                         pspread->s[s].file, pspread->s[s].line);
        (void)w;
        return RC_ERR_VALUE;
      }
  return RC_OK;
}

rc_status rc_params_check_file(const char *path, const char *const *overrides, int n_overrides,
                               rc_file_check *out, rc_diag *diag) {
  memset(out, 0, sizeof *out);
  diag->msg[0] = '\0';
  rc_status st = rc_file_load_run(path, overrides, n_overrides, &out->set, &out->spread, diag);
  if (st == RC_OK) st = rc_model_build(&out->set.p, &out->model, diag);
  if (st == RC_OK) st = rc_check_sampling(&out->set, diag);
  if (st == RC_OK) st = rc_has_tune(path, &out->has_tune, diag);
  if (st == RC_OK && out->has_tune) st = rc_tune_spec_read(path, &out->tune, diag);
  if (st == RC_OK && out->has_tune)
    st = rc_tune_spec_resolve(&out->tune, &out->set, &out->spread, diag);
  if (st == RC_OK) st = rc_cycle_has(path, &out->has_cycle, diag);
  if (st == RC_OK && out->has_cycle) st = rc_check_cycle(path, out, diag);
  if (st == RC_OK) diag->msg[0] = '\0';
  return st;
}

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

rc_status rc_params_check_file(const char *path, const char *const *overrides, int n_overrides,
                               rc_file_check *out, rc_diag *diag) {
  memset(out, 0, sizeof *out);
  diag->msg[0] = '\0';
  rc_status st = rc_params_load(path, overrides, n_overrides, &out->set, diag);
  if (st == RC_OK) st = rc_model_build(&out->set.p, &out->model, diag);
  if (st == RC_OK) st = rc_spread_load(path, overrides, n_overrides, &out->set, &out->spread, diag);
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

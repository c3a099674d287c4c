/* rc_tune_front.c - the trade-off front's choice, bounds, files and whether its
 * constraint binds (the points themselves: rc_tune_job_front). */
#include "optimize/rc_tune_front.h"

#include "params/rc_units.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* the constraint named front ("METRIC:STAT", given by src) of file's spec into
 * *con: one of the section's with a bound other than 0 */
static rc_status rc_front_constraint(const rc_tune_spec *spec, const char *file,
                                     const char *front, const char *src, int *con,
                                     rc_diag *diag) {
  char list[1024] = "";
  *con = -1;
  for (int k = 0; k < spec->n_con; k++) {
    const rc_tune_constraint *c = &spec->con[k];
    char name[96];
    snprintf(name, sizeof name, "%s:%s", rc_tune_metric_names[c->metric],
             rc_tune_cstat_names[c->stat]);
    if (!strcmp(name, front) && *con < 0) *con = k;
    snprintf(list + strlen(list), sizeof list - strlen(list), "%s%s", k ? ", " : "", name);
  }
  if (*con < 0) {
    return rc_diag_fail(diag, RC_ERR_VALUE,
                        "%s %s: not a constraint of %s's tune: section (%s); expected %s%s", src,
                        front, file, spec->section_where,
                        list[0] ? "one of "
                                : "a constraints: entry for it first, e.g. constraints: "
                                  "{E_f: {mean: 90 J}}",
                        list);
  }
  if (spec->con[*con].bound == 0) {
    snprintf(diag->msg, sizeof diag->msg,
             "%s %s: the bound is 0 (%s:%d), it cannot be tightened; expected a constraint "
             "with a bound above its best value",
             src, front, spec->con[*con].file, spec->con[*con].line);
    return RC_ERR_VALUE;
  }
  return RC_OK;
}

rc_status rc_tune_front_resolve(const rc_tune_spec *spec, const char *file, const char *opt,
                                int opt_k, rc_tune_front *f, rc_diag *diag) {
  f->name = opt;
  f->con = -1;
  f->warning[0] = '\0';
  snprintf(f->src, sizeof f->src, "--front");
  /* the option first, else the section's front: */
  if (!opt && spec->front[0]) {
    f->name = spec->front;
    snprintf(f->src, sizeof f->src, "%s: tune.front", spec->where[RC_TK_FRONT]);
  }
  f->k = opt_k > 0 ? opt_k : spec->front_size;
  if (!f->name && opt_k > 0)
    return rc_diag_fail(diag, RC_ERR_VALUE,
                        "--front-size is given without a front; expected --front METRIC:STAT "
                        "or tune.front in %s",
                        file);
  if (!f->name) return RC_OK;
  return rc_front_constraint(spec, file, f->name, f->src, &f->con, diag);
}

/* where the front's bounds end: the start's value when below the bound, else half of it */
static double rc_front_end(const rc_tune_spec *spec, const rc_tune_summary *first, int con) {
  const double b1 = spec->con[con].bound;
  double s0 = first->in_before.con_value[con];
  /* an upper bound tightens downwards; a lower bound (min, p0.1, p1, p5) upwards */
  if (rc_tune_cstat_lower(spec->con[con].stat))
    return isfinite(s0) && s0 > b1 ? s0 : b1 + 0.5 * fabs(b1);
  return isfinite(s0) && s0 < b1 ? s0 : 0.5 * b1;
}

double rc_tune_front_bound(const rc_tune_spec *spec, const rc_tune_summary *first,
                           const rc_tune_front *f, int i) {
  const double b1 = spec->con[f->con].bound;
  return b1 + (rc_front_end(spec, first, f->con) - b1) * (double)i / (double)f->k;
}

bool rc_tune_front_judge(const rc_tune_spec *spec, const rc_tune_summary *first,
                         rc_tune_front *f) {
  const rc_tune_constraint *c = &spec->con[f->con];
  double next = rc_tune_front_bound(spec, first, f, 1);
  double v = first->in_after.con_value[f->con];
  /* a value that no sample defines counts as broken: it binds */
  bool binds = rc_tune_cstat_lower(c->stat) ? !isfinite(v) || v <= next
                                            : !isfinite(v) || v >= next;
  f->warning[0] = '\0';
  if (binds) return true;
  double k;
  const char *unit = rc_units_display(rc_tune_metric_units[c->metric], &k);
  snprintf(f->warning, sizeof f->warning,
           "%s %s: the constraint does not bind: the tuned gains give %.6g %s, below its "
           "bound %.6g %s and below the next bound of the front %.6g %s, so the front is "
           "flat until the bound passes the value; expected a constraint that binds (its "
           "margin near 0 in the constraint table)",
           f->src, f->name, k * v, unit, k * c->bound, unit, k * next, unit);
  return false;
}

void rc_tune_front_path(const char *path, int i, char *buf, size_t size) {
  const char *dot = strrchr(path, '.'), *slash = strrchr(path, '/');
  if (!dot || (slash && dot < slash)) dot = path + strlen(path);
  snprintf(buf, size, "%.*s_front%d%s", (int)(dot - path), path, i, dot);
}

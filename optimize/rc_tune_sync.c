/* rc_tune_sync.c - the synchronization check of an operating point: the most
 * cone torque the actuator can give within the bounds against the drag at sync. */
#include "optimize/rc_tune_sync.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "core/rc_actuator.h"
#include "core/rc_plant.h"
#include "params/rc_compile.h"

/* the drag against a synchronization in direction d at the sync speed for
 * closed-clutch speed w_cc (clutch and other parts) */
static double rc_drag_at_sync(const rc_model *m, double w_cc, int d, double *clutch,
                              double *other, double *w_sync) {
  double w_sl = w_cc / m->i_cg;
  *clutch = -d * rc_clutch_drag(m, w_cc, w_sl);
  *other = -d * rc_other_drag(m, w_sl);
  *w_sync = w_sl;
  return *clutch + *other;
}

/* the most current while synchronizing, what limits it, and the steady force
 * and cone torque it gives */
static void rc_sync_current(const rc_model *m, rc_tune_sync *out) {
  if (m->mode == RC_MODE_SINGLE_PI) {
    out->I_most = m->I_max;
    out->I_from = "actuator.I_max";
  } else {
    bool ramp_from = m->I_sync0 > m->I_sync;
    out->I_most = ramp_from ? m->I_sync0 : m->I_sync;
    out->I_from = ramp_from ? "controller.sync.I_sync0" : "controller.sync.I_sync";
    if (out->I_most >= m->I_max) {
      out->I_most = m->I_max;
      out->I_from = "actuator.I_max";
    }
  }
  out->p = rc_valve_pressure(m, fabs(out->I_most));
  out->F = out->p * m->A_piston;
  out->mu_c = rc_mu_cone(m, 0.0, out->F - m->F_fric_c > 0.0 ? out->F - m->F_fric_c : 0.0);
  out->T_cone = rc_cone_torque(m, 0.0, out->F);
}

/* the least drag against a synchronization in direction d at the sync speed
 * over the run (w_cc at the command, at the end and at its table points within) */
static void rc_sync_least_drag(const rc_model *m, int d, rc_tune_sync *out) {
  double t0 = m->t_cmd, t1 = m->t_cmd + m->t_max;
  double best = rc_drag_at_sync(m, rc_pwl_value(&m->w_cc, t0), d, &out->T_clutch,
                                &out->T_other, &out->w_sync);
  for (int k = -1; k < m->w_cc.n; k++) {
    double t = k < 0 ? t1 : m->w_cc.t[k];
    if (m->w_cc.n < 2 || t < t0 || t > t1) continue;
    double c, o, w;
    double T = rc_drag_at_sync(m, rc_pwl_value(&m->w_cc, t), d, &c, &o, &w);
    if (T < best) {
      best = T;
      out->T_clutch = c;
      out->T_other = o;
      out->w_sync = w;
    }
  }
  out->T_drag = best;
}

/* the least synchronization time from the gear's speed w0 to the sync speed
 * w_sl under the most cone torque (force F) against the drag, direction d;
 * INFINITY when the net torque is not positive somewhere on the way */
static double rc_sync_least_time(const rc_model *m, double w_cc, double w0, int d, double F) {
  double w_sl = w_cc / m->i_cg;
  double h = (w_sl - w0) / RC_TUNE_SYNC_STEPS, t = 0.0;
  for (int k = 0; k < RC_TUNE_SYNC_STEPS; k++) {
    double w = w0 + (k + 0.5) * h;
    double net = rc_cone_torque(m, fabs(w_sl - w), F) +
                 d * (rc_clutch_drag(m, w_cc, w) + rc_other_drag(m, w));
    if (!(net > 0.0)) return INFINITY;
    t += m->J_eq * fabs(h) / net;
  }
  return t;
}

/* the verdict and its one line for the user */
static void rc_sync_verdict(const char *name, rc_tune_sync *out) {
  out->feasible = !(out->T_drag >= out->T_cone);
  out->by_time = out->feasible && out->t_sync_min >= out->t_max;
  char parts[96] = "";
  if (out->by_time) {
    out->feasible = false;
    snprintf(out->reason, sizeof out->reason,
             "%s infeasible: with the most cone torque the actuator can give (%.4g N m at "
             "sync, I %.3g A from %s) from the command on, the gear needs at least %.4g ms to "
             "synchronize against the drag (%.3g N m at sync), not less than solver.t_max "
             "%.4g ms: no gains within the bounds synchronize it in time",
             name, out->T_cone, out->I_most, out->I_from, out->t_sync_min * 1e3, out->T_drag,
             out->t_max * 1e3);
    return;
  }
  if (out->T_other != 0.0)
    snprintf(parts, sizeof parts, " (clutch %.3g N m, other %.3g N m)", out->T_clutch,
             out->T_other);
  if (out->feasible)
    snprintf(out->reason, sizeof out->reason,
             "%s: drag %.3g N m at sync%s, below the most cone torque the actuator can give, "
             "%.4g N m (margin %.3g N m)",
             name, out->T_drag, parts, out->T_cone, out->T_cone - out->T_drag);
  else
    snprintf(out->reason, sizeof out->reason,
             "%s infeasible: %s %.3g N m at sync%s exceeds the most cone torque the actuator can "
             "give, %.4g N m (I %.3g A from %s, %.3g bar, F_max %.4g N, mu_c %.3g): no gains "
             "within the bounds synchronize it",
             name, out->T_other != 0.0 ? "drag" : "clutch drag", out->T_drag, parts, out->T_cone,
             out->I_most, out->I_from, out->p * 1e-5, out->F, out->mu_c);
}

rc_status rc_tune_sync_check(const rc_tune_spec *spec, const rc_param_set *set, const char *name,
                             rc_tune_sync *out, rc_diag *diag) {
  *out = (rc_tune_sync){.feasible = true, .t_sync_min = NAN, .t_max = NAN};
  rc_params *p = malloc(sizeof *p);
  rc_model *m = malloc(sizeof *m);
  if (!p || !m) {
    free(p);
    free(m);
    return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory");
  }
  /* the tunables at their starts, the SYNC currents at their upper bounds */
  *p = set->p;
  double x[RC_TUNE_MAX];
  for (int i = 0; i < spec->n; i++) {
    x[i] = spec->t[i].start;
    if (spec->t[i].id == RC_P_I_sync0 || spec->t[i].id == RC_P_I_sync) x[i] = spec->t[i].upper;
  }
  rc_tune_apply(spec, x, p);
  rc_status st = rc_model_build(p, m, diag);
  if (st == RC_OK) {
    out->t_max = m->t_max;
    rc_sync_current(m, out);
    /* the direction the gear must turn at the command, then the least drag against it */
    double w_sl0 = rc_pwl_value(&m->w_cc, m->t_cmd) / m->i_cg;
    double w_tg0 = rc_pwl_value(&m->w_oc, m->t_cmd) / m->i_tg;
    int d = w_sl0 > w_tg0 ? 1 : w_sl0 < w_tg0 ? -1 : 0;
    if (d == 0) {
      snprintf(out->reason, sizeof out->reason,
               "%s: the gear already turns at the sleeve speed: no synchronization needed", name);
    } else {
      rc_sync_least_drag(m, d, out);
      /* a constant w_cc: the least time from the gear's speed at the command */
      if (m->w_cc.n < 2 && !(out->T_drag >= out->T_cone))
        out->t_sync_min = rc_sync_least_time(m, rc_pwl_value(&m->w_cc, m->t_cmd), w_tg0, d,
                                             out->F);
      rc_sync_verdict(name, out);
    }
  }
  free(p);
  free(m);
  return st;
}

/* ---- the events of a drive-cycle tune ---- */

void rc_tune_sync_events_init(rc_tune_sync_events *s, long long vehicles) {
  *s = (rc_tune_sync_events){.vehicles = vehicles, .worst = -1};
  s->check.feasible = true;
}

void rc_tune_sync_events_add(rc_tune_sync_events *s, int e, rc_gear gear, rc_gear target,
                             double T_oil, const rc_tune_sync *c) {
  s->events++;
  /* the least margin (the most infeasible) is the worst */
  double margin = c->T_cone - c->T_drag;
  if (s->worst < 0 || margin < s->check.T_cone - s->check.T_drag) {
    s->worst = e;
    s->check = *c;
  }
  /* its gear pair: found, or a new one */
  int k = 0;
  while (k < s->n_pairs && !(s->pair[k].gear == gear && s->pair[k].target == target)) k++;
  if (k == s->n_pairs) {
    if (k >= (int)(sizeof s->pair / sizeof s->pair[0])) return;
    s->pair[s->n_pairs++] = (rc_tune_sync_pair){.gear = gear, .target = target,
                                                .T_oil_lo = NAN, .T_oil_hi = NAN};
  }
  rc_tune_sync_pair *p = &s->pair[k];
  p->events++;
  if (c->feasible) return;
  s->infeasible++;
  p->infeasible++;
  s->by_time += c->by_time;
  p->by_time += c->by_time;
  if (!(T_oil >= p->T_oil_lo)) p->T_oil_lo = T_oil;
  if (!(T_oil <= p->T_oil_hi)) p->T_oil_hi = T_oil;
}

void rc_tune_sync_events_finish(rc_tune_sync_events *s) {
  rc_tune_sync *c = &s->check;
  char *r = c->reason;
  const size_t size = sizeof c->reason;
  const long long V = s->vehicles, E = s->events;
  c->feasible = s->infeasible == 0;
  int w;
  if (s->infeasible == 0) {
    w = snprintf(r, size,
                 "the cycle's events: all %lld (the cycle's %lld in each of %lld vehicle%s) can "
                 "synchronize at nominal parts; least margin %.3g N m (event %d: drag %.3g N m "
                 "at sync, most cone torque %.4g N m)",
                 V * E, E, V, V == 1 ? "" : "s", c->T_cone - c->T_drag, s->worst, c->T_drag,
                 c->T_cone);
    return;
  }
  w = snprintf(r, size,
               "the cycle's events: %lld of %lld infeasible (%d of the cycle's %lld in each of "
               "%lld vehicle%s) at nominal parts (drag: at sync above the most cone torque; "
               "time: the least synchronization time not below solver.t_max):",
               V * s->infeasible, V * E, s->infeasible, E, V, V == 1 ? "" : "s");
  /* each gear pair with an infeasible event, with the oil range of those */
  bool first = true;
  for (int k = 0; k < s->n_pairs && w >= 0 && (size_t)w < size; k++) {
    const rc_tune_sync_pair *p = &s->pair[k];
    if (p->infeasible == 0) continue;
    char oil[64] = "";
    if (isfinite(p->T_oil_lo))
      snprintf(oil, sizeof oil, p->T_oil_lo == p->T_oil_hi ? ", T_oil %.1f degC"
                                                           : ", T_oil %.1f to %.1f degC",
               p->T_oil_lo, p->T_oil_hi);
    char count[64];
    int n = p->infeasible == p->events
                ? snprintf(count, sizeof count, "all %d", p->events)
                : snprintf(count, sizeof count, "%d of %d", p->infeasible, p->events);
    const char *why = p->by_time == 0 ? ", drag" : p->by_time == p->infeasible ? ", time" : "";
    if (why[0])
      snprintf(count + n, sizeof count - (size_t)n, "%s", why);
    else
      snprintf(count + n, sizeof count - (size_t)n, ", %d drag, %d time",
               p->infeasible - p->by_time, p->by_time);
    w += snprintf(r + w, size - (size_t)w, "%s %s->%s (%s%s)", first ? "" : ",",
                  rc_gear_names[p->gear], rc_gear_names[p->target], count, oil);
    first = false;
  }
  if (w >= 0 && (size_t)w < size)
    snprintf(r + w, size - (size_t)w,
             "; least drag margin: event %d, drag %.3g N m against %.4g N m; kept in the "
             "objective (no gains engage them: the same t_penalty whatever the gains)",
             s->worst, c->T_drag, c->T_cone);
}

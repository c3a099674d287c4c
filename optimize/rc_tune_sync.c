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

/* the verdict and its one line for the user */
static void rc_sync_verdict(const char *name, rc_tune_sync *out) {
  out->feasible = !(out->T_drag >= out->T_cone);
  char parts[96] = "";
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
  *out = (rc_tune_sync){.feasible = true};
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
      rc_sync_verdict(name, out);
    }
  }
  free(p);
  free(m);
  return st;
}

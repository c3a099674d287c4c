/* rc_tune_sync.h - can an operating point synchronize with any gains within the
 * bounds (docs/tune.md, "Infeasible operating points")?
 *
 * In P2 the cone must beat the drag on the gear (SPEC 4.3, (4.19)): while
 * T_c <= |T_drag_cl + T_d| against the needed direction the gear never reaches
 * the sleeve speed, whatever the gains. The check takes, at the point's nominal
 * parameters (the compiled model, oil temperature included):
 *
 *   I_most   the most current the controller can command while synchronizing:
 *            supervisor: max(I_sync0, I_sync), each at its upper bound when it
 *            is tuned; single_pi: actuator.I_max; clamped to I_max
 *   p, F     rc_valve_pressure(I_most) (the valve table, capped at p_max) and
 *            F = p A_piston, the steady force (a pressure lag only delays it)
 *   T_cone   rc_cone_torque(|dw| = 0, F): mu_c at sync (S = 0: mu_solid)
 *   T_drag   the drag against the synchronization at the sync speed w_tg =
 *            w_sl = w_cc/i_cg: -d (rc_clutch_drag + rc_other_drag), d the
 *            direction the gear must turn (sgn(w_sl - w_oc/i_tg) at t_cmd);
 *            with a w_cc table the least over its points within [t_cmd,
 *            t_cmd + t_max] (the drag is linear in w_cc between them)
 *
 * and calls the point infeasible when T_drag >= T_cone. The figures are those
 * of the core's functions (core/rc_plant.h, core/rc_actuator.h); nothing is
 * computed twice. */
#ifndef RC_TUNE_SYNC_H
#define RC_TUNE_SYNC_H

#include <stdbool.h>

#include "params/rc_params.h"
#include "params/rc_tune_spec.h"

typedef struct rc_tune_sync {
  bool feasible;       /* T_drag < T_cone, or no synchronization needed */
  double I_most;       /* A, the most current while synchronizing */
  const char *I_from;  /* what limits it: "actuator.I_max", "controller.sync.I_sync", ... */
  double p;            /* Pa, the valve pressure at I_most */
  double F;            /* N, the piston force p A_piston */
  double mu_c;         /* -, the cone friction coefficient at sync */
  double T_cone;       /* N m, the most cone torque */
  double T_drag;       /* N m, the drag against the synchronization at sync (clutch + other) */
  double T_clutch;     /* N m, its clutch drag part */
  double T_other;      /* N m, its other drag part */
  double w_sync;       /* rad/s, the sync speed (the sleeve's) where T_drag holds */
  char reason[512];    /* one line for the user */
} rc_tune_sync;

/* the check of an operating point (set: its validated parameters) with the
 * spec's tunables at their starts and I_sync0, I_sync at their upper bounds;
 * name names the point in the reason ("point cold", or the file) */
rc_status rc_tune_sync_check(const rc_tune_spec *spec, const rc_param_set *set, const char *name,
                             rc_tune_sync *out, rc_diag *diag);

#endif

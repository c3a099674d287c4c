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
 * and calls the point infeasible when T_drag >= T_cone. With a constant w_cc
 * it also bounds the time: from the gear's speed at t_cmd to the sync speed
 * under the most cone torque at each slip (rc_cone_torque(|dw|, F), Stribeck)
 * against the drag at each speed, from the command on (no pre-synchronization,
 * no pressure lag: a lower bound),
 *
 *   t_sync_min = J_eq * integral |dw| / (T_cone(|w_sl - w|) + d T_drag(w))
 *
 * (midpoint rule, RC_TUNE_SYNC_STEPS steps), and calls the point infeasible
 * when t_sync_min >= solver.t_max (the run ends SYNC_FAIL at t_max). The figures are those
 * of the core's functions (core/rc_plant.h, core/rc_actuator.h); nothing is
 * computed twice. */
#ifndef RC_TUNE_SYNC_H
#define RC_TUNE_SYNC_H

#include <stdbool.h>

#include "params/rc_params.h"
#include "params/rc_tune_spec.h"

/* midpoint steps of the least synchronization time */
#define RC_TUNE_SYNC_STEPS 400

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
  double t_sync_min;   /* s, the least synchronization time (NaN: not bounded: a w_cc
                        * table, or no synchronization needed) */
  double t_max;        /* s, solver.t_max */
  bool by_time;        /* infeasible by t_sync_min >= t_max (the drag alone is below) */
  char reason[1024];   /* one line for the user */
} rc_tune_sync;

/* the check of an operating point (set: its validated parameters) with the
 * spec's tunables at their starts and I_sync0, I_sync at their upper bounds;
 * name names the point in the reason ("point cold", or the file) */
rc_status rc_tune_sync_check(const rc_tune_spec *spec, const rc_param_set *set, const char *name,
                             rc_tune_sync *out, rc_diag *diag);

/* the check of a drive-cycle tune's events (tune.vehicles, docs/tune.md): each
 * event of the cycle checked as above at its own gears, w_cc, w_oc, T_oil and
 * per_gear values, at the nominal parts (a vehicle's spread parts are not
 * checked); every vehicle runs the same events, so an infeasible event is
 * infeasible in each vehicle's copy. The events stay in the objective (an
 * event no gains synchronize ends the same failure whatever the gains: a fixed
 * t_penalty, which moves no optimum of a mean; and a vehicle does run it). */
typedef struct rc_tune_sync_pair {
  rc_gear gear, target;  /* current (closed-clutch) and preselected gear */
  int events;            /* of this pair in one cycle pass (all repeats) */
  int infeasible;        /* ... that no gains synchronize */
  int by_time;           /* ... of them by the time bound (the others by drag) */
  double T_oil_lo, T_oil_hi; /* degC, the range of the infeasible ones (NaN: no oil) */
} rc_tune_sync_pair;

typedef struct rc_tune_sync_events {
  int events;            /* events per vehicle */
  int infeasible;        /* ... that no gains synchronize */
  int by_time;           /* ... of them by the time bound (the others by drag) */
  long long vehicles;    /* of the tuning set */
  int n_pairs;           /* gear pairs with an infeasible event, in first-seen order */
  rc_tune_sync_pair pair[RC_GEAR_COUNT_ * RC_GEAR_COUNT_];
  int worst;             /* the event with the least margin T_cone - T_drag (-1: none) */
  rc_tune_sync check;    /* its check; reason: the summary line for the user */
} rc_tune_sync_events;

/* start a summary of `vehicles` vehicles' events */
void rc_tune_sync_events_init(rc_tune_sync_events *s, long long vehicles);
/* add event e (gears, T_oil degC or NaN) with its check c */
void rc_tune_sync_events_add(rc_tune_sync_events *s, int e, rc_gear gear, rc_gear target,
                             double T_oil, const rc_tune_sync *c);
/* the summary line into s->check.reason: "12 of 394 events infeasible (6 of the
 * cycle's 197 in each of 2 vehicles) ...: 3->2 (6 of 20, drag, T_oil 21.0 to
 * 29.6 degC), 7->6 (all 3, time, ...) ..." or "all 394 ... can synchronize ...",
 * with the worst event's figures (the least margin by drag) */
void rc_tune_sync_events_finish(rc_tune_sync_events *s);

#endif

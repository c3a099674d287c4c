/* rc_plant.h - the synchronizer plant: sleeve, ring and target gear (SPEC 2-3).
 *
 * rc_plant_step() advances the plant one step as a pipeline of named stages:
 *   mode (the shift force returns the sleeve or leaves neutral)
 *   -> forces + integration of the current phase (one function per phase)
 *   -> transitions (phase boundaries located inside the step, x clamped there).
 * The plant keeps only its physical state; what the metrics need of a step is
 * reported in rc_plant_events, which the metrics stage (core/rc_metrics.h) reads. */
#ifndef RC_PLANT_H
#define RC_PLANT_H

#include <stdbool.h>
#include <stdint.h>

#include "core/rc_model.h"

typedef struct rc_plant {
  rc_phase phase;
  double x;              /* sleeve position [m] */
  double v;              /* sleeve velocity [m/s] */
  double w_tg;           /* target-gear speed [rad/s] */
  double w_ring;         /* ring speed in P3 when the ring turns alone [rad/s] */
  double q;              /* relative spline arc of the current chamfer contact [m] */
  double x_start;        /* sleeve position where that contact started [m] */
  double s_req;          /* arc the body must turn in that contact [m] */
  int d;                 /* direction the body must turn relative to the sleeve (+1/-1) */
  bool contact;          /* chamfer contact closed */
  bool aligned;          /* P4: splines aligned, gear locked to the sleeve */
  bool gear_follows_trace; /* w_tg follows the measured w_oc trace (until P2) */
  bool synced;           /* the gear has been synchronized (P3 on) */
  bool gear_locked;      /* RETURN: the gear turns with the sleeve */
  int d_sync;            /* sgn(w_sl - w_tg) at the start of P2, 0 -> +1 */
  double x_ret_max;      /* RETURN: furthest forward position [m] */

  /* diagnostics of the last step, for traces */
  double T_cone;         /* cone torque applied to the gear [N m] */
  double T_cd;           /* clutch drag at the gear [N m] */
  double N;              /* chamfer normal force [N] */
  double t_event;        /* time of the terminal event of the step [s] */
} rc_plant;

/* the inputs of one plant step */
typedef struct rc_plant_input {
  double t;      /* start of the step [s] */
  double F;      /* shift force [N] */
  double w_cc;   /* closed-clutch speed [rad/s] */
  double dw_cc;  /* its slope [rad/s^2] */
  double z;      /* spline alignment of this run [m] */
} rc_plant_input;

/* most phase changes in one step (return or leave neutral, P1 -> P2 -> P3) */
#define RC_SWITCH_MAX 4

/* what happened in one plant step, for the metrics stage. The flags tell which
 * values were observed in this step; a value without its flag is stale. The
 * step clears n_switch and the flags, by group: `often` (most steps set one)
 * and `rare` (once per run), so the metrics skip a group in one test. */
typedef struct rc_plant_events {
  union {
    struct {
      bool fric;                      /* cone friction segment (P1, P2) */
      bool blocking;                  /* P2 with F > 0 */
      bool stalled;                   /* stuck on a chamfer (P3, P4) */
      bool p4_contact;                /* an indexing step (P4, not aligned) */
      bool margin;                    /* closed P4 contact */
    };
    uint64_t often;
  };
  union {
    struct {
      bool ring;                      /* reached x_ring */
      bool gear;                      /* reached x_gear */
      bool lockin;                    /* splines aligned */
    };
    uint32_t rare;
  };
  int n_switch;                       /* phase changes, in order */
  rc_phase from[RC_SWITCH_MAX];       /* phase left */
  double t_switch[RC_SWITCH_MAX];     /* when [s] */
  double dw_p4;                       /* p4_contact, gear: |w_sl - w_tg| [rad/s] */
  double fric_T;                      /* fric: torque [N m] */
  double fric_dw0, fric_dw1;          /* fric: slip at its start and end [rad/s] */
  double fric_h;                      /* fric: length [s] */
  double T_c, T_I;                    /* blocking: cone and index torque [N m] */
  double index_margin;                /* margin: T_I/|T_ext| [-] */
  double v_ring;                      /* ring: sleeve speed at x_ring [m/s] */
  double v_gear;                      /* gear: sleeve speed at x_gear, before the
                                       * impact [m/s] (both interpolated in the step) */
  double w_lockin;                    /* lockin: gear minus sleeve speed [rad/s] */
} rc_plant_events;

/* put the plant in NEUTRAL at rest (or ENGAGED for command: neutral), the gear
 * at the open-clutch speed at t = 0 */
void rc_plant_reset(const rc_model *m, rc_plant *s);

/* one plant step; reports it in ev. Returns a terminal outcome of the
 * plant (ENGAGED, NEUTRAL, EARLY_UNBLOCK) or RC_OUTCOME_NONE, with s->t_event
 * its time. BLOCKOUT, a matter of the stall history, is the metrics' verdict. */
rc_outcome rc_plant_step(const rc_model *m, rc_plant *s, const rc_plant_input *in,
                         rc_plant_events *ev);

/* detent break-through load at sleeve position x (4.2)-(4.5) [N] */
double rc_btl(const rc_model *m, double x);

/* Stribeck cone friction coefficient for slip |dw| [rad/s] and axial force F_ax [N] */
double rc_mu_cone(const rc_model *m, double dw_abs, double F_ax);

/* cone friction torque of P2 (4.6)-(4.8) for shift force F [N] and slip |dw|
 * [rad/s]: mu_c(|dw|, F_ax)*F_ax*R_c/sin(alpha_c), F_ax = max(F - F_fric_c, 0)
 * the force on the blocked ring [N m] */
double rc_cone_torque(const rc_model *m, double dw_abs, double F);

/* clutch drag torque at the gear, signed in the sense of w_sl [N m] */
double rc_clutch_drag(const rc_model *m, double w_cc, double w_tg);

/* other drag (bearings, churning), signed, opposing w_tg [N m] */
double rc_other_drag(const rc_model *m, double w_tg);

#endif

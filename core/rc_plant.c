/* rc_plant.c - forces, torques, phase equations and transitions of the plant. */
#include "core/rc_plant.h"

#include <math.h>

#include "core/rc_phys.h"

static double rc_sgn(double v) { return rc_phys_sgn(v); }

/* ---- forces and torques (SPEC 3.1, 3.2) ---- */

double rc_btl(const rc_model *m, double x) {
  return rc_phys_btl(x, m->x_ring, m->btl_k, m->btl_dL0, m->y_max);
}

double rc_mu_cone(const rc_model *m, double dw_abs, double F_ax) {
  return rc_phys_mu_cone(dw_abs, F_ax, m->stribeck_k, m->S1, m->S2, m->S2 - m->S1, m->mu_solid,
                         m->mu_v, m->mu_solid - m->mu_v);
}

double rc_cone_torque(const rc_model *m, double dw_abs, double F) {
  double F_ax = rc_phys_cone_axial(F, m->F_fric_c);
  return rc_mu_cone(m, dw_abs, F_ax) * F_ax * m->cone_arm;
}

double rc_clutch_drag(const rc_model *m, double w_cc, double w_tg) {
  return rc_phys_clutch_drag(w_cc, w_tg, m->k_cd, m->i_tg);
}

double rc_other_drag(const rc_model *m, double w_tg) {
  return rc_phys_other_drag(w_tg, m->T_d0, m->c_d);
}

/* residual cone torque once the ring is free, signed towards w_sl [N m] */
static double rc_residual_cone(const rc_model *m, double w_sl, double w_tg) {
  if (m->F_res <= 0.0) return 0.0;
  double dw = w_sl - w_tg;
  return rc_sgn(dw) * rc_mu_cone(m, fabs(dw), m->F_res) * m->F_res * m->cone_arm;
}

/* ---- sleeve motion with the stick rule for Coulomb forces (SPEC 3.1) ---- */

/* velocity after one step under F_drive (all but the Coulomb forces) and
 * Coulomb forces of magnitude Fc: they can stop the sleeve, never reverse it */
static double rc_coulomb_v(double v, double F_drive, double Fc, double M, double dt) {
  return rc_phys_coulomb_v(v, F_drive, Fc, M, dt);
}

/* driving force after sliding friction: at rest the Coulomb part cancels at
 * most the applied force (stick), in motion it opposes v */
static double rc_net_drive(const rc_model *m, double F, double v) {
  return rc_phys_net_drive(F, v, m->F_fric_c, m->c_visc);
}

/* ---- phase bookkeeping ---- */

static void rc_switch(rc_plant *s, rc_plant_events *ev, rc_phase next, double t) {
  if (ev->n_switch < RC_SWITCH_MAX) {
    ev->from[ev->n_switch] = s->phase;
    ev->t_switch[ev->n_switch] = t;
    ev->n_switch++;
  }
  s->phase = next;
  s->contact = false;
}

void rc_plant_reset(const rc_model *m, rc_plant *s) {
  *s = (rc_plant){0};
  s->phase = RC_PHASE_NEUTRAL;
  s->d = 1;
  s->d_sync = 1;
  s->gear_follows_trace = m->w_oc_trace;
  s->w_tg = m->w_oc.v[0] / m->i_tg;
  if (m->command == RC_CMD_NEUTRAL) {
    /* start engaged, gear locked to the sleeve */
    s->phase = RC_PHASE_ENGAGED;
    s->x = m->x_in;
    s->synced = true;
    s->aligned = true;
    s->gear_follows_trace = false;
    s->w_tg = rc_pwl_value(&m->w_cc, 0.0) / m->i_cg;
  }
}

/* fraction of the step at which a linearly moving quantity crosses a level */
static double rc_frac(double from, double to, double level) {
  double f = (level - from) / (to - from);
  return f < 0.0 ? 0.0 : (f > 1.0 ? 1.0 : f);
}

/* ---- chamfer contact (SPEC 3.4), shared by P3 and P4 ---- */

typedef struct rc_body {
  double *w;     /* speed of the body [rad/s] */
  double J;      /* inertia [kg m^2] */
  double T_ext;  /* drag torques on it, signed in the sense of w_sl [N m] */
} rc_body;

/* plastic impact along the constraint when the contact starts or closes */
static void rc_contact_impact(const rc_model *m, rc_plant *s, rc_body *b, double w_sl) {
  double AB = rc_phys_chamfer_ab(m->R_sl, m->c1, b->J, m->tan_beta, m->c2, m->M);
  double u = s->v * m->tan_beta - s->d * (*b->w - w_sl) * m->R_sl;
  if (u > 0.0) {
    double P = u / AB;
    s->v -= P * m->c2 / m->M;
    *b->w += s->d * P * m->c1 * m->R_sl / b->J;
  }
  s->contact = true;
}

/* one step in chamfer contact (closed or open); returns true while stalled */
static bool rc_chamfer_step(const rc_model *m, rc_plant *s, rc_body *b, double F, double w_sl,
                            double dw_sl, double dt) {
  double AB = rc_phys_chamfer_ab(m->R_sl, m->c1, b->J, m->tan_beta, m->c2, m->M);
  double Fn = rc_net_drive(m, F, s->v);
  double d = s->d;
  s->N = 0.0;
  if (s->contact) {
    /* normal force from the rigid constraint ddq = ddx*tan(beta) */
    double N = rc_phys_chamfer_normal(Fn, b->T_ext, dw_sl, d, m->tan_beta, m->R_sl, m->M, b->J, AB);
    if (N > 0.0) {
      double a = rc_phys_chamfer_accel(Fn, N, m->c2, m->M);
      s->N = N;
      if (s->v <= 0.0 && a <= 0.0) {
        /* stall: sleeve and body held */
        s->v = 0.0;
        *b->w = w_sl;
        return true;
      }
      double v_new = s->v + a * dt;
      if (v_new < 0.0) {
        /* the sleeve stops within the step: x and so q stay, the body ends
         * the step at the sleeve's speed (not stall time) */
        s->v = 0.0;
        *b->w = w_sl;
        return false;
      }
      *b->w = rc_phys_chamfer_spin(*b->w, N, b->T_ext, d, m->c1, m->R_sl, b->J, dt);
      s->v = v_new;
      s->x += s->v * dt;
      s->q = (s->x - s->x_start) * m->tan_beta;
      return false;
    }
    s->contact = false; /* the body runs ahead: contact opens */
  }
  /* open contact: sleeve free, body under its drags alone */
  s->v = rc_coulomb_v(s->v, F - m->c_visc * s->v, m->F_fric_c, m->M, dt);
  s->x += s->v * dt;
  *b->w = rc_phys_spin(*b->w, b->T_ext, b->J, dt);
  s->q += d * (*b->w - w_sl) * m->R_sl * dt;
  double q_sleeve = (s->x - s->x_start) * m->tan_beta;
  if (s->q <= q_sleeve && s->q < s->s_req) {
    s->q = q_sleeve;
    rc_contact_impact(m, s, b, w_sl);
  }
  return false;
}

/* ---- phase entries ---- */

/* synchronized at time tb: the sleeve chamfers start turning the ring out of
 * blocking (closed contact from rest) */
static void rc_enter_p3(const rc_model *m, rc_plant *s, rc_plant_events *ev, double tb,
                        double w_sl) {
  s->w_tg = w_sl;
  s->synced = true;
  rc_switch(s, ev, RC_PHASE_P3, tb);
  s->x_start = m->x_ring;
  s->q = 0.0;
  s->s_req = (m->x_ring_free - m->x_ring) * m->tan_beta;
  s->d = s->d_sync;
  s->w_ring = w_sl;
  s->contact = true;
}

/* P1 -> P2 (or straight to P3 when already synchronized) at time tb, the
 * sleeve hitting the ring at v_hit */
static void rc_enter_p2(const rc_model *m, rc_plant *s, rc_plant_events *ev, double tb,
                        double w_sl, double v_hit) {
  rc_switch(s, ev, RC_PHASE_P2, tb);
  ev->ring = true;
  ev->v_ring = v_hit;
  s->v = 0.0;
  s->x = m->x_ring;
  if (s->gear_follows_trace) {
    s->gear_follows_trace = false;
    s->w_tg = rc_pwl_value(&m->w_oc, tb) / m->i_tg;
  }
  double dw = w_sl - s->w_tg;
  s->d_sync = dw < 0.0 ? -1 : 1;
  if (fabs(dw) <= m->delta_sync) {
    rc_enter_p3(m, s, ev, tb, w_sl);
  }
}

static void rc_enter_fly(const rc_model *m, rc_plant *s, rc_plant_events *ev, double tb,
                         double w_sl) {
  rc_switch(s, ev, RC_PHASE_FLY, tb);
  /* default: the relative speed P3 gave ring and gear is discarded */
  if (!m->fly_desync || !m->ring_turns_gear) s->w_tg = w_sl;
}

/* FLY -> P4 at time tb, the sleeve reaching the gear splines at v_hit */
static void rc_enter_p4(const rc_model *m, rc_plant *s, rc_plant_events *ev, double tb,
                        double w_sl, double z, double v_hit) {
  rc_switch(s, ev, RC_PHASE_P4, tb);
  ev->gear = true;
  ev->v_gear = v_hit;
  s->x_start = m->x_gear;
  s->q = 0.0;
  double az = fabs(z);
  if (az <= m->clearance) {
    /* perfect alignment: no contact */
    s->aligned = true;
    ev->lockin = true;
    ev->w_lockin = s->w_tg - w_sl;
    s->w_tg = w_sl;
    return;
  }
  s->d = z > 0.0 ? 1 : -1;
  s->s_req = az - m->clearance;
}

static void rc_enter_return(rc_plant *s, rc_plant_events *ev, double t) {
  bool locked = s->synced && (s->phase != RC_PHASE_P4 || s->aligned);
  rc_switch(s, ev, RC_PHASE_RETURN, t);
  s->gear_locked = locked;
  s->x_ret_max = s->x;
}

/* ---- stage 1: the shift force sets the mode ---- */

static void rc_stage_mode(const rc_model *m, rc_plant *s, rc_plant_events *ev, double t,
                          double F) {
  /* a negative force anywhere but in neutral returns the sleeve */
  if (F < 0.0 && s->phase != RC_PHASE_NEUTRAL && s->phase != RC_PHASE_RETURN)
    rc_enter_return(s, ev, t);
  /* a positive force again below x_ring goes back to pre-sync */
  if (s->phase == RC_PHASE_RETURN && F > 0.0 && s->x < m->x_ring)
    rc_switch(s, ev, RC_PHASE_P1, t);
  /* leave neutral once the force beats the static hold */
  if (s->phase == RC_PHASE_NEUTRAL && F > rc_btl(m, 0.0) + m->F_slr + m->F_fric_c)
    rc_switch(s, ev, RC_PHASE_P1, t);
}

/* ---- stage 2: forces and integration, one function per phase ---- */

/* what the transition stage needs of the integration */
typedef struct rc_step_state {
  rc_phase phase;    /* phase that was integrated */
  double x0, q0;     /* sleeve position and contact arc at the start [m] */
  double v0;         /* sleeve velocity at the start [m/s] */
  double dw0, dw1;   /* P2: slip at start and end [rad/s] */
  bool was_closed;   /* P3, P4: contact closed at the start */
  bool aligned;      /* P4: integrated as aligned */
  bool unblocked;    /* P2: the ring gave way (EARLY_UNBLOCK) */
} rc_step_state;

/* free-running gear under drag (neutral, return) */
static void rc_gear_free(const rc_model *m, rc_plant *s, double t, double w_cc, double dt) {
  if (s->gear_follows_trace) {
    s->w_tg = rc_pwl_value(&m->w_oc, t + dt) / m->i_tg;
    return;
  }
  double T = rc_clutch_drag(m, w_cc, s->w_tg) + rc_other_drag(m, s->w_tg);
  s->w_tg = rc_phys_spin(s->w_tg, T, m->J_eq, dt);
}

static void rc_fric(rc_plant_events *ev, double T, double dw0, double dw1, double h) {
  ev->fric = true;
  ev->fric_T = T;
  ev->fric_dw0 = dw0;
  ev->fric_dw1 = dw1;
  ev->fric_h = h;
}

/* P1: sleeve against detent and self-locking (4.14); gear under the
 * hydrodynamic cone torque, capped by the strut load, plus drag (4.15) */
static void rc_p1_forces(const rc_model *m, rc_plant *s, const rc_plant_input *in, double w_sl,
                         rc_plant_events *ev) {
  const double dt = m->dt, F = in->F;
  double x0 = s->x, F_btl = rc_btl(m, x0);
  s->v = rc_coulomb_v(s->v, F - F_btl - m->c_visc * s->v, m->F_fric_c + m->F_slr, m->M, dt);
  s->x += s->v * dt;
  double dw0 = w_sl - s->w_tg;
  if (!s->gear_follows_trace) {
    double cap = rc_mu_cone(m, fabs(dw0), F_btl) * F_btl * m->cone_arm;
    double T_hyd = rc_phys_oil_film(dw0, x0, m->x_ring, m->h0, m->h0 - m->h_min, m->hyd_k, cap);
    s->T_cone = T_hyd;
    s->w_tg = rc_phys_spin(s->w_tg, T_hyd + s->T_cd + rc_other_drag(m, s->w_tg), m->J_eq, dt);
    rc_fric(ev, T_hyd, dw0, w_sl - s->w_tg, dt);
  } else {
    s->w_tg = rc_pwl_value(&m->w_oc, in->t + dt) / m->i_tg;
  }
}

/* P2: the ring blocks the sleeve; cone friction synchronizes the gear (4.17), (4.18) */
static void rc_p2_forces(const rc_model *m, rc_plant *s, const rc_plant_input *in, double w_sl,
                         rc_plant_events *ev, rc_step_state *st) {
  const double F = in->F;
  double dw0 = w_sl - s->w_tg;
  double T_c = rc_cone_torque(m, fabs(dw0), F);
  double T_I = F * m->index_k;
  if (F > 0.0) {
    ev->blocking = true;
    ev->T_c = T_c;
    ev->T_I = T_I;
  }
  if (!m->enforce_blocking && F > 0.0 && T_I > T_c) {
    st->unblocked = true;
    return;
  }
  s->T_cone = rc_sgn(dw0) * T_c;
  s->w_tg = rc_phys_spin(s->w_tg, s->T_cone + s->T_cd + rc_other_drag(m, s->w_tg), m->J_eq, m->dt);
  st->dw0 = dw0;
  st->dw1 = w_sl - s->w_tg;
  rc_fric(ev, T_c, dw0, st->dw1, m->dt);
}

/* P3: the sleeve chamfers turn the ring (and the gear stuck to it) out of blocking */
static void rc_p3_forces(const rc_model *m, rc_plant *s, const rc_plant_input *in, double w_sl,
                         double dw_sl, rc_plant_events *ev) {
  rc_body b;
  if (m->ring_turns_gear) {
    b = (rc_body){&s->w_tg, m->J_eq + m->J_ring, s->T_cd + rc_other_drag(m, s->w_tg)};
  } else {
    b = (rc_body){&s->w_ring, m->J_ring, 0.0};
    s->w_tg = w_sl;
  }
  ev->stalled = rc_chamfer_step(m, s, &b, in->F, w_sl, dw_sl, m->dt);
}

/* FLY: the sleeve slides freely towards the gear splines */
static void rc_fly_forces(const rc_model *m, rc_plant *s, const rc_plant_input *in, double w_sl) {
  const double dt = m->dt;
  s->v = rc_coulomb_v(s->v, in->F - m->c_visc * s->v, m->F_fric_c, m->M, dt);
  s->x += s->v * dt;
  if (m->fly_desync) {
    double T = s->T_cd + rc_other_drag(m, s->w_tg) + rc_residual_cone(m, w_sl, s->w_tg);
    s->w_tg = rc_phys_spin(s->w_tg, T, m->J_eq, dt);
  } else {
    s->w_tg = w_sl;
  }
}

/* P4: indexing (the sleeve chamfers turn the gear against its drags), then,
 * once aligned, the sleeve slides into the gaps */
static void rc_p4_forces(const rc_model *m, rc_plant *s, const rc_plant_input *in, double w_sl,
                         double dw_sl, rc_plant_events *ev) {
  const double dt = m->dt, F = in->F;
  if (s->aligned) {
    s->w_tg = w_sl;
    s->v = rc_coulomb_v(s->v, F - m->c_visc * s->v, m->F_fric_c, m->M, dt);
    s->x += s->v * dt;
    return;
  }
  double T_ext = s->T_cd + rc_other_drag(m, s->w_tg) + rc_residual_cone(m, w_sl, s->w_tg);
  rc_body b = {&s->w_tg, m->J_eq, T_ext};
  if (s->contact) {
    double T_I = F * m->index_k;
    ev->margin = true;
    ev->index_margin = T_ext != 0.0 ? T_I / fabs(T_ext) : INFINITY;
  }
  ev->stalled = rc_chamfer_step(m, s, &b, F, w_sl, dw_sl, dt);
  ev->p4_contact = true;
  ev->dw_p4 = fabs(w_sl - s->w_tg);
}

/* RETURN: back towards neutral over the detent; the gear turns with the
 * sleeve while locked, else runs free */
static void rc_return_forces(const rc_model *m, rc_plant *s, const rc_plant_input *in,
                             double w_sl) {
  const double dt = m->dt;
  double x0 = s->x;
  double F_det = x0 < m->x_ring ? rc_btl(m, x0) : 0.0;
  s->v = rc_coulomb_v(s->v, in->F - F_det - m->c_visc * s->v, m->F_fric_c, m->M, dt);
  s->x += s->v * dt;
  if (s->x > s->x_ret_max) {
    s->x = s->x_ret_max;
    s->v = 0.0;
  }
  if (s->gear_locked && (s->x > m->x_gear || !m->fly_desync))
    s->w_tg = w_sl;
  else
    rc_gear_free(m, s, in->t, in->w_cc, dt);
}

static void rc_stage_forces(const rc_model *m, rc_plant *s, const rc_plant_input *in,
                            double w_sl, double dw_sl, rc_plant_events *ev, rc_step_state *st) {
  st->phase = s->phase;
  st->x0 = s->x;
  st->v0 = s->v;
  st->q0 = s->q;
  st->was_closed = s->contact;
  st->aligned = s->aligned;
  switch (s->phase) {
    case RC_PHASE_NEUTRAL:
      rc_gear_free(m, s, in->t, in->w_cc, m->dt);
      break;
    case RC_PHASE_P1:
      rc_p1_forces(m, s, in, w_sl, ev);
      break;
    case RC_PHASE_P2:
      rc_p2_forces(m, s, in, w_sl, ev, st);
      break;
    case RC_PHASE_P3:
      rc_p3_forces(m, s, in, w_sl, dw_sl, ev);
      break;
    case RC_PHASE_FLY:
      rc_fly_forces(m, s, in, w_sl);
      break;
    case RC_PHASE_P4:
      rc_p4_forces(m, s, in, w_sl, dw_sl, ev);
      break;
    case RC_PHASE_ENGAGED:
      s->w_tg = w_sl;
      s->v = 0.0;
      break;
    case RC_PHASE_RETURN:
      rc_return_forces(m, s, in, w_sl);
      break;
    default:
      break;
  }
}

/* ---- stage 3: transitions, located inside the step ---- */

/* P2: the ring gives way, or the gear synchronizes inside the step */
static rc_outcome rc_p2_transitions(const rc_model *m, rc_plant *s, const rc_plant_input *in,
                                    double w_sl, rc_plant_events *ev, const rc_step_state *st) {
  const double t = in->t, dt = m->dt;
  if (st->unblocked) {
    s->t_event = t;
    return RC_OUTCOME_EARLY_UNBLOCK;
  }
  double dw0 = st->dw0, dw1 = st->dw1;
  bool crossed = (dw0 > 0.0 && dw1 < 0.0) || (dw0 < 0.0 && dw1 > 0.0);
  if (crossed || fabs(dw1) <= m->delta_sync) {
    /* sync: time interpolated linearly in |w_sl - w_tg|; the friction
     * segment ends there */
    double f = crossed ? fabs(dw0) / (fabs(dw0) + fabs(dw1))
                       : rc_frac(fabs(dw0), fabs(dw1), m->delta_sync);
    double dwf = crossed ? 0.0 : m->delta_sync;
    if (fabs(dw0) <= m->delta_sync) dwf = fabs(dw0);
    rc_fric(ev, ev->fric_T, fabs(dw0), dwf, f * dt);
    rc_enter_p3(m, s, ev, t + f * dt, w_sl);
  }
  return RC_OUTCOME_NONE;
}

static rc_outcome rc_stage_transitions(const rc_model *m, rc_plant *s, const rc_plant_input *in,
                                       double w_sl, rc_plant_events *ev,
                                       const rc_step_state *st) {
  const double t = in->t, dt = m->dt, x0 = st->x0;
  switch (st->phase) {
    case RC_PHASE_P1:
      if (s->x >= m->x_ring) {
        /* impact speed at x_ring, interpolated like the time */
        double f = rc_frac(x0, s->x, m->x_ring);
        rc_enter_p2(m, s, ev, t + f * dt, w_sl, st->v0 + f * (s->v - st->v0));
      } else if (s->x <= 0.0) {
        /* the detent pushed the sleeve back to neutral */
        double tb = t + rc_frac(x0, s->x, 0.0) * dt;
        s->x = 0.0;
        s->v = 0.0;
        rc_switch(s, ev, RC_PHASE_NEUTRAL, tb);
      }
      return RC_OUTCOME_NONE;

    case RC_PHASE_P2:
      return rc_p2_transitions(m, s, in, w_sl, ev, st);

    case RC_PHASE_P3:
      if (s->q >= s->s_req) {
        double f = st->was_closed && s->contact ? rc_frac(x0, s->x, m->x_ring_free)
                                                : rc_frac(st->q0, s->q, s->s_req);
        if (s->contact) s->x = m->x_ring_free;
        rc_enter_fly(m, s, ev, t + f * dt, w_sl);
        if (!m->ring_turns_gear) s->w_tg = w_sl;
      }
      return RC_OUTCOME_NONE;

    case RC_PHASE_FLY:
      if (s->x >= m->x_gear) {
        /* time and speed at x_gear interpolated within the step */
        double f = rc_frac(x0, s->x, m->x_gear);
        double tb = t + f * dt;
        s->x = m->x_gear;
        rc_enter_p4(m, s, ev, tb, w_sl, in->z, st->v0 + f * (s->v - st->v0));
        if (!s->aligned) {
          /* first contact with the gear splines: clash impact */
          rc_body b = {&s->w_tg, m->J_eq, 0.0};
          rc_contact_impact(m, s, &b, w_sl);
        }
        ev->dw_p4 = fabs(w_sl - s->w_tg);
      }
      return RC_OUTCOME_NONE;

    case RC_PHASE_P4:
      if (!st->aligned) {
        if (s->q >= s->s_req) {
          /* aligned: the gear locks to the sleeve */
          if (st->was_closed && s->contact) s->x = m->x_gear + s->s_req / m->tan_beta;
          s->aligned = true;
          s->contact = false;
          ev->lockin = true;
          ev->w_lockin = s->w_tg - w_sl;
          s->w_tg = w_sl;
        }
        return RC_OUTCOME_NONE;
      }
      if (s->x >= m->x_in) {
        double tb = t + rc_frac(x0, s->x, m->x_in) * dt;
        s->x = m->x_in;
        s->v = 0.0;
        rc_switch(s, ev, RC_PHASE_ENGAGED, tb);
        s->t_event = tb;
        return RC_OUTCOME_ENGAGED;
      }
      return RC_OUTCOME_NONE;

    case RC_PHASE_RETURN:
      if (s->x <= 0.0) {
        double tb = t + rc_frac(x0, s->x, 0.0) * dt;
        s->x = 0.0;
        s->v = 0.0;
        s->aligned = false;
        s->synced = false;
        rc_switch(s, ev, RC_PHASE_NEUTRAL, tb);
        if (m->command == RC_CMD_NEUTRAL) {
          s->t_event = tb;
          return RC_OUTCOME_NEUTRAL;
        }
      }
      return RC_OUTCOME_NONE;

    default:
      return RC_OUTCOME_NONE;
  }
}

rc_outcome rc_plant_step(const rc_model *m, rc_plant *s, const rc_plant_input *in,
                         rc_plant_events *ev) {
  const double w_sl = in->w_cc / m->i_cg, dw_sl = in->dw_cc / m->i_cg;
  ev->often = 0;
  ev->rare = 0;
  ev->n_switch = 0;
  s->t_event = in->t + m->dt;
  s->T_cone = 0.0;
  s->N = 0.0;
  if (s->gear_follows_trace) s->w_tg = rc_pwl_value(&m->w_oc, in->t) / m->i_tg;
  s->T_cd = rc_clutch_drag(m, in->w_cc, s->w_tg);

  rc_stage_mode(m, s, ev, in->t, in->F);
  rc_step_state st = {0};
  rc_stage_forces(m, s, in, w_sl, dw_sl, ev, &st);
  return rc_stage_transitions(m, s, in, w_sl, ev, &st);
}

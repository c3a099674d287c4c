/* rc_lanes_p2.c - the lane kernels of speed synchronization (P2): the P2
 * kernel (between controller samples, the SYNC ramp) and the steady kernel
 * (past the ramp, at the actuator's fixed point). */
#include <limits.h>
#include <math.h>

#include "core/rc_lanes_kernels.h"

/* ---- the P2 kernel: speed synchronization between controller samples ----
 *
 * A lane in P2 with its current held (no valve lookup due), no controller sample
 * due and no n_max timer running out has a step of pure arithmetic: actuator lag,
 * cone friction, clutch and other drag on the gear, one Euler step, the friction
 * work and the peaks. That step is written below once more on vectors of lanes,
 * operation for operation in the scalar step's order (rc_actuator_step,
 * rc_plant_step's P2 path, rc_metrics_step), selects where the scalar code
 * branches, so that each lane gets the scalar step's bits. The kernel computes a
 * step for every lane first and checks, per lane, whether anything the scalar
 * step would do differently happened (the phase ends, the ring gives way, the
 * first blocking record, a negative force, a non-finite state, the signal table
 * moves to its next segment); if so no lane takes the step, and the lanes that
 * failed go back to the scalar step (rc_sim_step on their own rc_data) with the
 * state they had before it. Bit-identity is thus by construction for the scalar
 * steps and by identical arithmetic for the vector ones. */

#if RC_LANES_VECTOR
/* the cone under axial force F_ax over one step: rc_cone_torque without the
 * Stribeck number's division where its side is sure (rc_vstribeck_bounds on
 * a = stribeck_k*|dw|: a lane that is sure takes the branch the scalar select
 * takes) */
typedef struct rc_p2_cone {
  rc_vd F_ax, lo, hi; /* axial force [N]; the sure bounds of a */
  rc_vd T_solid, T_v; /* the cone torque with mu_solid and with mu_v [N m] */
  rc_vm some;         /* F_ax > 0 or NaN: rc_vmu's Stribeck branches */
  bool divide;        /* no sure side: rc_vmu every step (F_ax alone is set) */
} rc_p2_cone;

static RC_AI_ rc_p2_cone rc_p2_cone_of(const RC_GROUP *restrict g, rc_vd F_ax) {
  const rc_vd arm = rc_ld(g->cone_arm);
  rc_p2_cone c = {.F_ax = F_ax, .divide = false};
  rc_vstribeck_bounds(rc_ld(g->S1), rc_ld(g->S2), F_ax, &c.lo, &c.hi);
  c.T_solid = rc_ld(g->mu_solid) * F_ax * arm;
  c.T_v = rc_ld(g->mu_v) * F_ax * arm;
  c.some = ~(F_ax <= 0.0);
  return c;
}

/* the cone torque for slip |dw0| = dw_abs: the sure side's, or, when an
 * active lane is not sure, rc_vmu's for all lanes (rc_cone_torque's bits) */
static RC_AI_ rc_vd rc_p2_cone_torque(const RC_GROUP *restrict g, rc_vm act, const rc_p2_cone *c,
                                      rc_vd dw_abs) {
  if (c->divide) return rc_vmu(g, act, dw_abs, c->F_ax) * c->F_ax * rc_ld(g->cone_arm);
  const rc_vd a = rc_ld(g->stribeck_k) * dw_abs;
  const rc_vm lo = a <= c->lo;
  if (rc_any(act & c->some & ~lo & ~(a >= c->hi)))
    return rc_vmu(g, act, dw_abs, c->F_ax) * c->F_ax * rc_ld(g->cone_arm);
  return rc_sel(lo, c->T_solid, c->T_v);
}

/* the gear in P2 over one step (rc_p2_forces): clutch drag, cone torque from
 * the Stribeck friction, other drag, the Euler step */
typedef struct rc_p2_gear {
  rc_vd T_cd, T_c, T_cone, w_tg; /* drag, cone torque and its signed one, speed after */
  rc_vd dw0, dw1;                /* slip at the start and the end of the step */
} rc_p2_gear;

/* ... from w_tg under the cone c; a step that synchronizes fails (the
 * transition is the scalar step's) */
static RC_AI_ rc_p2_gear rc_p2_gear_step(const RC_GROUP *restrict g, rc_vm act, rc_vd w_cc,
                                         rc_vd w_sl, rc_vd w_tg, const rc_p2_cone *c,
                                         rc_vm *fail) {
  rc_p2_gear r;
  r.T_cd = rc_vclutch(g, w_cc, w_tg);
  r.dw0 = w_sl - w_tg;
  r.T_c = rc_p2_cone_torque(g, act, c, rc_vabs(r.dw0));
  r.T_cone = rc_vphys_sgn(r.dw0) * r.T_c;
  r.w_tg = rc_vphys_spin(w_tg, r.T_cone + r.T_cd + rc_vdrag(g, w_tg), rc_ld(g->J_eq), rc_ld(g->dt));
  r.dw1 = w_sl - r.w_tg;
  *fail |= ((r.dw0 > 0.0) & (r.dw1 < 0.0)) | ((r.dw0 < 0.0) & (r.dw1 > 0.0));
  *fail |= rc_vabs(r.dw1) <= rc_ld(g->delta_sync);
  return r;
}

/* the lanes of `due` whose measured slip w_sl - w_tg*i_tg/i_tg (the
 * controller's w_oc/i_tg) is within delta_sync (SYNC -> UNBLOCK), exact; the
 * division only when a lane is not far for sure (rc_vslip_far; near0 =
 * rc_vslip_near0(delta_sync, w_sl)) */
static RC_AI_ rc_vm rc_p2_synced(const RC_GROUP *restrict g, rc_vm due, rc_vd w_sl, rc_vd w_tg,
                                 rc_vd dw0, rc_vd near0) {
  if (!rc_any(due & ~rc_vslip_far(dw0, w_tg, near0))) return (rc_vm){0}; /* none */
  const rc_vd i_tg = rc_ld(g->i_tg);
  return due & (rc_vabs(w_sl - w_tg * i_tg / i_tg) <= rc_ld(g->delta_sync));
}

/* the SYNC current at time t (rc_output's ramp; its fraction only while some
 * active lane is on the ramp) */
static RC_AI_ rc_vd rc_p2_ramp_current(const RC_GROUP *restrict g, rc_vm act, rc_vd t,
                                       rc_vm ramp_done) {
  const rc_vd one = (rc_vd){0} + 1.0;
  rc_vd f = one;
  if (rc_any(~ramp_done & act)) {
    f = (t - rc_ld(g->t_state)) / rc_ld(g->t_ramp);
    f = rc_sel(ramp_done, one, f);
    f = rc_sel(f > one, one, f);
  }
  return rc_vphys_sync_ramp(rc_ld(g->I_sync0), rc_ld(g->dI_sync), f, rc_ld(g->I_max));
}

/* the P2 kernel's state in registers */
typedef struct rc_p2_regs {
  rc_vd kd, budget, w_tg, p, F, T_cone, T_cd, I, I_last, p_last;
  rc_vd ctrl_due, n_samples, v_est, x_m_prev, dw_m, F_peak, E_f, P_f_peak, t_ov;
} rc_p2_regs;

static RC_AI_ void rc_p2_load(const RC_GROUP *restrict g, rc_p2_regs *r) {
  r->kd = rc_ld(g->kd), r->budget = rc_ld(g->budget), r->w_tg = rc_ld(g->w_tg);
  r->p = rc_ld(g->p), r->F = rc_ld(g->F), r->T_cone = rc_ld(g->T_cone);
  r->T_cd = rc_ld(g->T_cd), r->I = rc_ld(g->I), r->I_last = rc_ld(g->I_last);
  r->p_last = rc_ld(g->p_last), r->ctrl_due = rc_ld(g->ctrl_due);
  r->n_samples = rc_ld(g->n_samples), r->v_est = rc_ld(g->v_est);
  r->x_m_prev = rc_ld(g->x_m_prev), r->dw_m = rc_ld(g->dw_m), r->F_peak = rc_ld(g->F_peak);
  r->E_f = rc_ld(g->E_f), r->P_f_peak = rc_ld(g->P_f_peak), r->t_ov = rc_ld(g->t_override);
}

static RC_AI_ void rc_p2_store(RC_GROUP *restrict g, const rc_p2_regs *r, rc_vm act) {
  rc_st(g->kd, r->kd), rc_st(g->budget, r->budget), rc_st(g->w_tg, r->w_tg);
  rc_st(g->p, r->p), rc_st(g->F, r->F), rc_st(g->T_cone, r->T_cone);
  rc_st(g->T_cd, r->T_cd), rc_st(g->I, r->I), rc_st(g->I_last, r->I_last);
  rc_st(g->p_last, r->p_last), rc_st(g->ctrl_due, r->ctrl_due);
  rc_st(g->n_samples, r->n_samples), rc_st(g->v_est, r->v_est);
  rc_st(g->x_m_prev, r->x_m_prev), rc_st(g->dw_m, r->dw_m), rc_st(g->F_peak, r->F_peak);
  rc_st(g->E_f, r->E_f), rc_st(g->P_f_peak, r->P_f_peak), rc_st(g->t_override, r->t_ov);
}

/* one P2 step of every lane from r into n; returns the active lanes that
 * cannot take it (their n is not to be used) */
static RC_AI_ rc_vm rc_p2_step(const RC_GROUP *restrict g, rc_vm act, bool const_w,
                        const rc_p2_regs *r, rc_p2_regs *n) {
  const rc_vd zero = {0.0}, one = zero + 1.0;
  const rc_vd w_tg = r->w_tg, p = r->p;
  const rc_vd dt = rc_ld(g->dt);
  const rc_vd t = r->kd * dt;
  /* signals: w_cc (rc_pwl_value on the lane's segment); a constant one (every
   * lane's, the common case) with its w_sl from the entry */
  rc_vd w_cc, w_sl;
  if (const_w) {
    w_cc = rc_ld(g->seg_vc), w_sl = rc_ld(g->w_sl_c);
  } else {
    w_cc = rc_vw_cc(g, t);
    w_sl = w_cc / rc_ld(g->i_cg);
  }
  rc_vm fail = rc_step_fail0(g, t, r->budget);
  const rc_vd i_tg = rc_ld(g->i_tg);

  /* sense + control (SYNC) on the lanes whose sample is due */
  const rc_vm due = r->ctrl_due == zero;
  fail |= due & ~rc_ldm(g->ctrl_ok);
  n->ctrl_due = rc_sel(due, rc_ld(g->n_ctrl), r->ctrl_due) - one;
  const rc_vd x_m = rc_ld(g->x_m);
  const rc_vd v_est1 =
      rc_vphys_speed_filter(r->v_est, x_m, r->x_m_prev, rc_ld(g->ctrl_dt), rc_ld(g->v_alpha));
  const rc_vd dw_m1 = w_sl - w_tg * i_tg / i_tg;
  fail |= due & (rc_vabs(dw_m1) <= rc_ld(g->delta_sync)); /* SYNC -> UNBLOCK */
  /* the ramp, while some lane is on it */
  const rc_vm ramp_done = r->n_samples >= rc_ld(g->j_ramp_end);
  const rc_vd I_u = rc_p2_ramp_current(g, act, t, ramp_done);
  const rc_vd I1 = rc_sel(due, I_u, r->I);

  /* actuate: the valve table when the current changed, then the lag */
  const rc_vact ac = rc_actuate(g, act, I1, r->I_last, r->p_last, p, &fail);
  const rc_vm change = ac.change;
  fail |= rc_ldm(g->dead) & change;
  const rc_vd p_last1 = ac.p_last, p1 = ac.p, F1 = ac.F;
  /* past the ramp, with the current held and the pressure at its fixed point
   * (bit for bit) and the last sample's rail measurement: the lane takes this
   * step as a scalar step and leaves for the steady kernel (rc_p2_steady) */
  const rc_vm lag_on = rc_ldm(g->lag_on);
  const rc_vm p_held = ~lag_on | ((rc_vm)p1 == (rc_vm)p);
  fail |= rc_ldm(g->may_steady) & due & ramp_done & ~change & p_held &
          ((rc_vm)x_m == (rc_vm)r->x_m_prev);

  /* plant: mode (a negative force returns: scalar), the cone torque and the
   * gear (rc_p2_gear) */
  fail |= F1 < zero;
  const rc_vd F_ax = rc_vphys_cone_axial(F1, rc_ld(g->F_fric_c));
  const rc_p2_cone cone = rc_p2_cone_of(g, F_ax);
  const rc_p2_gear gr = rc_p2_gear_step(g, act, w_cc, w_sl, w_tg, &cone, &fail);
  const rc_vd T_I = F1 * rc_ld(g->index_k);
  const rc_vm pushing = F1 > zero;
  fail |= (pushing & ~rc_ldm(g->blocking_known)) |
          (rc_ldm(g->no_enforce) & pushing & (T_I > gr.T_c));
  /* terminal: a non-finite state (scalar) */
  fail |= ~(((F1 - F1) + (gr.w_tg - gr.w_tg)) == zero);

  /* metrics: friction work and power, force peak, time in OVERRIDE */
  rc_friction(gr.T_c, gr.dw0, gr.dw1, dt, r->E_f, r->P_f_peak, &n->E_f, &n->P_f_peak);
  const rc_vd aF = rc_vabs(F1);
  n->F_peak = rc_sel(aF > r->F_peak, aF, r->F_peak);
  n->t_ov = rc_sel(rc_ldm(g->override_on), r->t_ov + dt, r->t_ov);
  /* the next state */
  n->v_est = rc_sel(due, v_est1, r->v_est);
  n->x_m_prev = rc_sel(due, x_m, r->x_m_prev);
  n->dw_m = rc_sel(due, dw_m1, r->dw_m);
  n->n_samples = rc_sel(due, r->n_samples + one, r->n_samples);
  n->I = I1;
  n->I_last = rc_sel(change, I1, r->I_last);
  n->p_last = p_last1;
  n->w_tg = gr.w_tg, n->p = p1, n->F = F1, n->T_cone = gr.T_cone, n->T_cd = gr.T_cd;
  n->kd = r->kd + one;
  n->budget = r->budget - one;
  return fail & act;
}

/* ---- the P2 kernel where every lane samples every step ----
 *
 * The lanes that may go on to the steady kernel (may_steady: SYNC, ctrl_dt =
 * dt, a constant w_cc) and are not in OVERRIDE take a sample at every step:
 * rc_p2_step with `due` all true. Their step carries less: the sample's
 * counters follow from the plant step (n_samples - n_samples0 = kd - kd0, so
 * the ramp ends at a step kd_ramp and the n_max timer at kd_end, both exact
 * integers), the rail measurement is the entry's (its speed quotient q is the
 * entry's at the first sample, (x_m - x_m)/ctrl_dt after it), the measured
 * slip is decided without its division where its side is sure
 * (rc_p2_synced), and what the step does not read (the force, the cone and
 * clutch torques, the last sample's slip, the rail's last measurement) is
 * computed once when the lanes leave, by the same expressions, from the gear
 * speed a step before (w_prev). */

/* what is the same every step of one run, per group */
typedef struct rc_p2e_run {
  rc_vd kd_end, kd_ramp, q1, near0; /* timer, end of the ramp, later quotient */
  bool no_enforce, dead;             /* some active lane has them */
} rc_p2e_run;

/* what moves */
typedef struct rc_p2e_regs {
  rc_vd kd, w_tg, w_prev, p, I, I_last, p_last, v_est, q, F_peak, E_f, P_f_peak;
  rc_vm x_same; /* the rail measurement equals the last sample's */
} rc_p2e_regs;

/* can the active lanes of g take the every-step kernel? If so, its run
 * constants and registers */
static RC_AI_ bool rc_p2e_init(const RC_GROUP *restrict g, rc_vm act, rc_p2e_run *u,
                               rc_p2e_regs *r) {
  const rc_vd zero = {0.0}, big = zero + 0x1p52;
  const rc_vd kd = rc_ld(g->kd), budget = rc_ld(g->budget), n0 = rc_ld(g->n_samples);
  const rc_vd j_end = rc_ld(g->j_ramp_end);
  rc_vm ok = rc_ldm(g->may_steady) & ~rc_ldm(g->override_on) & (rc_ld(g->ctrl_due) == zero);
  /* integers below 2^52: their sums are exact */
  ok &= (rc_vabs(kd) < big) & (rc_vabs(n0) < big) & (rc_vabs(j_end) < big);
  ok &= (budget == __builtin_inf()) | ((budget >= zero) & (budget < big));
  if (rc_any(act & ~ok)) return false;
  u->kd_end = kd + budget;
  u->kd_ramp = kd + (j_end - n0);
  const rc_vd x_m = rc_ld(g->x_m), ctrl_dt = rc_ld(g->ctrl_dt);
  u->q1 = (x_m - x_m) / ctrl_dt;
  u->near0 = rc_vslip_near0(rc_ld(g->delta_sync), rc_ld(g->w_sl_c));
  u->no_enforce = rc_any(act & rc_ldm(g->no_enforce));
  u->dead = rc_any(act & rc_ldm(g->dead));
  r->kd = kd, r->w_tg = rc_ld(g->w_tg), r->w_prev = r->w_tg, r->p = rc_ld(g->p);
  r->I = rc_ld(g->I), r->I_last = rc_ld(g->I_last), r->p_last = rc_ld(g->p_last);
  r->v_est = rc_ld(g->v_est);
  r->q = (x_m - rc_ld(g->x_m_prev)) / ctrl_dt;
  r->x_same = (rc_vm)x_m == (rc_vm)rc_ld(g->x_m_prev);
  r->F_peak = rc_ld(g->F_peak), r->E_f = rc_ld(g->E_f), r->P_f_peak = rc_ld(g->P_f_peak);
  return true;
}

/* one every-step P2 step (rc_p2_step with due all true) from r into n;
 * returns the active lanes that cannot take it */
static RC_AI_ rc_vm rc_p2e_step(const RC_GROUP *restrict g, rc_vm act, const rc_p2e_run *u,
                                const rc_p2e_regs *r, rc_p2e_regs *n) {
  const rc_vd zero = {0.0}, one = zero + 1.0;
  const rc_vd w_tg = r->w_tg, p = r->p, dt = rc_ld(g->dt);
  const rc_vd t = r->kd * dt;
  /* w_cc is constant (one segment: t is always on it) */
  const rc_vd w_cc = rc_ld(g->seg_vc), w_sl = rc_ld(g->w_sl_c);
  rc_vm fail = r->kd >= u->kd_end; /* the n_max timer: budget <= 0 */
  /* sense + control (SYNC): the speed filter, the ramp */
  n->v_est = r->v_est + rc_ld(g->v_alpha) * (r->q - r->v_est);
  const rc_vm ramp_done = r->kd >= u->kd_ramp;
  const rc_vd I1 = rc_p2_ramp_current(g, act, t, ramp_done);
  /* actuate; at the fixed point the lane leaves for the steady kernel */
  const rc_vact ac = rc_actuate(g, act, I1, r->I_last, r->p_last, p, &fail);
  if (u->dead) fail |= rc_ldm(g->dead) & ac.change;
  const rc_vm p_held = ~rc_ldm(g->lag_on) | ((rc_vm)ac.p == (rc_vm)p);
  fail |= ramp_done & ~ac.change & p_held & r->x_same;
  /* plant */
  fail |= ac.F < zero;
  const rc_p2_cone cone = {.F_ax = rc_vphys_cone_axial(ac.F, rc_ld(g->F_fric_c)), .divide = true};
  const rc_p2_gear gr = rc_p2_gear_step(g, act, w_cc, w_sl, w_tg, &cone, &fail);
  fail |= rc_p2_synced(g, act, w_sl, w_tg, gr.dw0, u->near0); /* SYNC -> UNBLOCK */
  const rc_vm pushing = ac.F > zero;
  fail |= pushing & ~rc_ldm(g->blocking_known);
  if (u->no_enforce)
    fail |= rc_ldm(g->no_enforce) & pushing & (ac.F * rc_ld(g->index_k) > gr.T_c);
  fail |= ~(((ac.F - ac.F) + (gr.w_tg - gr.w_tg)) == zero);
  /* metrics: friction work and power, force peak */
  rc_friction(gr.T_c, gr.dw0, gr.dw1, dt, r->E_f, r->P_f_peak, &n->E_f, &n->P_f_peak);
  const rc_vd aF = rc_vabs(ac.F);
  n->F_peak = rc_sel(aF > r->F_peak, aF, r->F_peak);
  /* the next state */
  n->q = u->q1, n->x_same = (rc_vm){0} - 1;
  n->I = I1, n->I_last = rc_sel(ac.change, I1, r->I_last), n->p_last = ac.p_last;
  n->p = ac.p, n->w_prev = w_tg, n->w_tg = gr.w_tg;
  n->kd = r->kd + one;
  return fail & act;
}

/* group g after its every-step run, r its state then */
static RC_AI_ void rc_p2e_store(RC_GROUP *restrict g, rc_vm act, const rc_p2e_regs *r) {
  const rc_vd kv = r->kd - rc_ld(g->kd); /* steps taken */
  if (kv[0] == 0.0) return;
  const rc_vd one = (rc_vd){0} + 1.0;
  rc_st(g->budget, rc_ld(g->budget) - kv), rc_st(g->n_samples, rc_ld(g->n_samples) + kv);
  rc_st(g->kd, r->kd), rc_st(g->w_tg, r->w_tg), rc_st(g->p, r->p);
  rc_st(g->I, r->I), rc_st(g->I_last, r->I_last), rc_st(g->p_last, r->p_last);
  rc_st(g->v_est, r->v_est), rc_st(g->x_m_prev, rc_ld(g->x_m));
  rc_st(g->ctrl_due, rc_ld(g->n_ctrl) - one);
  rc_st(g->F_peak, r->F_peak), rc_st(g->E_f, r->E_f), rc_st(g->P_f_peak, r->P_f_peak);
  /* the last step's force, torques and sample's slip, from the gear speed before it */
  const rc_vd F = r->p * rc_ld(g->A_piston), w_sl = rc_ld(g->w_sl_c), i_tg = rc_ld(g->i_tg);
  const rc_p2_cone cone = {.F_ax = rc_vphys_cone_axial(F, rc_ld(g->F_fric_c)), .divide = true};
  rc_vm none = {0};
  const rc_p2_gear gr = rc_p2_gear_step(g, act, rc_ld(g->seg_vc), w_sl, r->w_prev, &cone, &none);
  rc_st(g->F, F), rc_st(g->T_cone, gr.T_cone), rc_st(g->T_cd, gr.T_cd);
  rc_st(g->dw_m, w_sl - r->w_prev * i_tg / i_tg);
}

/* the every-step kernel on one group, or two at once (as rc_p2_run1, rc_p2_run2) */
static RC_AI_ unsigned rc_p2e_run1(RC_GROUP *restrict g, rc_vm act, const rc_p2e_run *u,
                                   rc_p2e_regs r) {
  rc_p2e_regs n;
  for (;;) {
    rc_vm fail = rc_p2e_step(g, act, u, &r, &n);
    if (rc_any(fail)) {
      rc_p2e_store(g, act, &r);
      return rc_bits(fail);
    }
    r = n;
  }
}

static RC_AI_ void rc_p2e_run2(RC_GROUP *restrict g0, RC_GROUP *restrict g1, rc_vm act0,
                               rc_vm act1, const rc_p2e_run *u, rc_p2e_regs r0, rc_p2e_regs r1,
                               unsigned *out) {
  rc_p2e_regs n0, n1;
  for (;;) {
    rc_vm fail0 = rc_p2e_step(g0, act0, &u[0], &r0, &n0);
    rc_vm fail1 = rc_p2e_step(g1, act1, &u[1], &r1, &n1);
    if (rc_any(fail0 | fail1)) {
      rc_p2e_store(g0, act0, &r0);
      rc_p2e_store(g1, act1, &r1);
      out[0] = rc_bits(fail0), out[1] = rc_bits(fail1);
      return;
    }
    r0 = n0, r1 = n1;
  }
}


/* run P2 kernel steps on the lanes of `active` (bit j: lane j) until one of
 * them cannot take the next step; returns those lanes (the step is not taken) */
RC_KERNEL_CLONES
static unsigned rc_p2_run1(RC_GROUP *restrict g, unsigned active) {
  const rc_vm act = rc_active(active);
  rc_p2e_run u;
  rc_p2e_regs e;
  if (rc_p2e_init(g, act, &u, &e)) return rc_p2e_run1(g, act, &u, e);
  const bool const_w = !rc_any(act & ~rc_ldm(g->seg_const));
  rc_p2_regs r, n;
  rc_p2_load(g, &r);
  for (;;) {
    rc_vm fail = rc_p2_step(g, act, const_w, &r, &n);
    if (rc_any(fail)) {
      rc_p2_store(g, &r, act);
      return rc_bits(fail);
    }
    r = n;
  }
}

/* the same on two groups at once: two independent chains in one loop, which
 * the CPU overlaps; out[0], out[1] get each group's failed lanes */
RC_KERNEL_CLONES
static void rc_p2_run2(RC_GROUP *restrict g0, RC_GROUP *restrict g1, unsigned active0,
                       unsigned active1, unsigned *out) {
  const rc_vm act0 = rc_active(active0), act1 = rc_active(active1);
  rc_p2e_run u[2];
  rc_p2e_regs e[2];
  if (rc_p2e_init(g0, act0, &u[0], &e[0]) && rc_p2e_init(g1, act1, &u[1], &e[1])) {
    rc_p2e_run2(g0, g1, act0, act1, u, e[0], e[1], out);
    return;
  }
  const bool const_w0 = !rc_any(act0 & ~rc_ldm(g0->seg_const));
  const bool const_w1 = !rc_any(act1 & ~rc_ldm(g1->seg_const));
  rc_p2_regs r0, n0, r1, n1;
  rc_p2_load(g0, &r0);
  rc_p2_load(g1, &r1);
  for (;;) {
    rc_vm fail0 = rc_p2_step(g0, act0, const_w0, &r0, &n0);
    rc_vm fail1 = rc_p2_step(g1, act1, const_w1, &r1, &n1);
    if (rc_any(fail0 | fail1)) {
      rc_p2_store(g0, &r0, act0);
      rc_p2_store(g1, &r1, act1);
      out[0] = rc_bits(fail0), out[1] = rc_bits(fail1);
      return;
    }
    r0 = n0, r1 = n1;
  }
}


/* ---- P2 at the fixed point of the actuator: the steady kernel ----
 *
 * For lanes that rc_p2_steady admits, rc_p2_step's current, pressure, force,
 * axial cone force, index torque and rail-speed quotient are the same every
 * step: they are computed once, by the same expressions, and the step keeps
 * what still moves (the gear speed, the speed filter, the torques, the
 * friction work and peak power). Several groups run in one loop: their chains
 * are independent, so the CPU overlaps them. */

/* what is the same every step, per group */
typedef struct rc_p2s_const {
  rc_vd q, T_I, ff, I_u, p1, F1, aF;
  rc_vd near0;     /* rc_vslip_near0 of the constant w_sl */
  rc_p2_cone cone; /* the cone under the constant axial force */
  rc_vm chk; /* pushing without the blocking enforced: T_I > T_c leaves */
} rc_p2s_const;

/* what moves, per group; w_prev: the gear speed a step before (the measured
 * slip of the last sample, rc_p2s_store) */
typedef struct rc_p2s_regs {
  rc_vd w_tg, w_prev, v_est, T_cone, T_cd, E_f, P_f_peak;
} rc_p2s_regs;

static RC_AI_ void rc_p2s_init(const RC_GROUP *restrict g, rc_p2s_const *c, rc_p2s_regs *r) {
  const rc_vd zero = {0.0}, one = zero + 1.0;
  c->I_u = rc_vphys_sync_ramp(rc_ld(g->I_sync0), rc_ld(g->dI_sync), one, rc_ld(g->I_max));
  const rc_vd p = rc_ld(g->p), p_last = rc_ld(g->p_last);
  c->p1 = rc_vphys_pressure_lag(rc_ldm(g->lag_on), p, p_last, rc_ld(g->lag));
  c->F1 = c->p1 * rc_ld(g->A_piston);
  c->cone = rc_p2_cone_of(g, rc_vphys_cone_axial(c->F1, rc_ld(g->F_fric_c)));
  c->T_I = c->F1 * rc_ld(g->index_k);
  c->chk = rc_ldm(g->no_enforce) & (c->F1 > zero);
  c->ff = c->F1 - c->F1;
  c->q = (rc_ld(g->x_m) - rc_ld(g->x_m_prev)) / rc_ld(g->ctrl_dt);
  c->aF = rc_vabs(c->F1);
  c->near0 = rc_vslip_near0(rc_ld(g->delta_sync), rc_ld(g->w_sl_c));
  r->w_tg = rc_ld(g->w_tg), r->w_prev = r->w_tg, r->v_est = rc_ld(g->v_est);
  r->T_cone = rc_ld(g->T_cone), r->T_cd = rc_ld(g->T_cd), r->E_f = rc_ld(g->E_f);
  r->P_f_peak = rc_ld(g->P_f_peak);
}

/* one steady step of every lane of g from r into n; the lanes that cannot
 * take it (rc_p2_step's tests that can still fire) */
static RC_AI_ rc_vm rc_p2s_step(const RC_GROUP *restrict g, rc_vm act, const rc_p2s_const *c,
                                const rc_p2s_regs *r, rc_p2s_regs *n) {
  const rc_vd zero = {0.0};
  const rc_vd w_tg = r->w_tg, dt = rc_ld(g->dt);
  const rc_vd w_cc = rc_ld(g->seg_vc), w_sl = rc_ld(g->w_sl_c);
  /* sense + control (SYNC, every step): the rail's speed quotient is c->q */
  n->v_est = r->v_est + rc_ld(g->v_alpha) * (c->q - r->v_est);
  n->w_prev = w_tg;
  /* plant: the cone torque and the gear */
  rc_vm fail = {0};
  const rc_p2_gear gr = rc_p2_gear_step(g, act, w_cc, w_sl, w_tg, &c->cone, &fail);
  fail |= rc_p2_synced(g, act, w_sl, w_tg, gr.dw0, c->near0); /* SYNC -> UNBLOCK */
  fail |= c->chk & (c->T_I > gr.T_c);
  fail |= ~((c->ff + (gr.w_tg - gr.w_tg)) == zero);
  /* metrics: friction work and power */
  rc_friction(gr.T_c, gr.dw0, gr.dw1, dt, r->E_f, r->P_f_peak, &n->E_f, &n->P_f_peak);
  n->w_tg = gr.w_tg, n->T_cone = gr.T_cone, n->T_cd = gr.T_cd;
  return fail;
}

/* group g after k steady steps, r its state then */
static RC_AI_ void rc_p2s_store(RC_GROUP *restrict g, const rc_p2s_const *c, const rc_p2s_regs *r,
                         rc_vm act, long k) {
  if (k == 0) return;
  const rc_vd zero = {0.0}, one = zero + 1.0, kv = one * (double)k;
  const rc_vd i_tg = rc_ld(g->i_tg); /* the last sample's measured slip */
  rc_st(g->w_tg, r->w_tg), rc_st(g->v_est, r->v_est);
  rc_st(g->dw_m, rc_ld(g->w_sl_c) - r->w_prev * i_tg / i_tg);
  rc_st(g->T_cone, r->T_cone), rc_st(g->T_cd, r->T_cd), rc_st(g->E_f, r->E_f);
  rc_st(g->P_f_peak, r->P_f_peak);
  rc_st(g->p, c->p1), rc_st(g->F, c->F1), rc_st(g->I, c->I_u), rc_st(g->x_m_prev, rc_ld(g->x_m));
  const rc_vd F_peak = rc_ld(g->F_peak);
  rc_st(g->F_peak, rc_sel(c->aF > F_peak, c->aF, F_peak));
  rc_st(g->ctrl_due, rc_ld(g->n_ctrl) - one);
  rc_st(g->n_samples, rc_ld(g->n_samples) + kv);
  rc_st(g->kd, rc_ld(g->kd) + kv);
  rc_st(g->budget, rc_ld(g->budget) - kv);
}

/* the steps the budgets of ng groups leave: the n_max timer */
static long rc_p2s_bound(RC_GROUP *const *gs, const unsigned *active, int ng) {
  double b = INFINITY;
  for (int i = 0; i < ng; i++)
    for (int j = 0; j < RC_VW; j++)
      if (active[i] >> j & 1u && gs[i]->budget[j] < b) b = gs[i]->budget[j];
  return b > (double)LONG_MAX / 2 ? LONG_MAX / 2 : (long)b;
}

/* run ng (1 to RC_KERNEL_CHAINS) groups of steady lanes together until a lane
 * cannot take the next step or the n_max timer needs the scalar step; out[i]
 * gets group i's lanes that leave */
static RC_AI_ void rc_p2s_loop(RC_GROUP *const *gs, const unsigned *active, unsigned *out,
                        const int ng) {
  rc_p2s_const c[RC_KERNEL_CHAINS];
  rc_p2s_regs r[RC_KERNEL_CHAINS], n[RC_KERNEL_CHAINS];
  rc_vm act[RC_KERNEL_CHAINS];
  for (int i = 0; i < ng; i++) {
    act[i] = rc_active(active[i]);
    rc_p2s_init(gs[i], &c[i], &r[i]);
  }
  const long bound = rc_p2s_bound(gs, active, ng);
  long k = 0;
  for (;;) {
    rc_vm fail[RC_KERNEL_CHAINS], any = {0};
    for (int i = 0; i < ng; i++) {
      fail[i] = rc_p2s_step(gs[i], act[i], &c[i], &r[i], &n[i]) & act[i];
      any |= fail[i];
    }
    if (k >= bound || rc_any(any)) {
      for (int i = 0; i < ng; i++) {
        rc_p2s_store(gs[i], &c[i], &r[i], act[i], k);
        out[i] = k >= bound ? active[i] : rc_bits(fail[i]);
      }
      return;
    }
    for (int i = 0; i < ng; i++) r[i] = n[i];
    k++;
  }
}

RC_KERNEL_CLONES
RC_KENTRY(rc_kernel_p2_steady_run)(RC_GROUP *const *gs, const unsigned *active, unsigned *out,
                             int ng) {
  switch (ng) {
    case 1: rc_p2s_loop(gs, active, out, 1); break;
    case 2: rc_p2s_loop(gs, active, out, 2); break;
    case 3: rc_p2s_loop(gs, active, out, 3); break;
    default: rc_p2s_loop(gs, active, out, 4); break;
  }
}


/* the P2 kernel on one group, or two at once */
RC_KENTRY(rc_kernel_p2_run)(RC_GROUP *const *gs, const unsigned *active, unsigned *out, int ng) {
  if (ng == 2)
    rc_p2_run2(gs[0], gs[1], active[0], active[1], out);
  else
    out[0] = rc_p2_run1(gs[0], active[0]);
}

#else
/* no vector extensions: no lane enters a kernel (rc_lanes_run_stats checks
 * RC_LANES_VECTOR); these keep the engine's code one */
void rc_kernel_p2_run(rc_lane_group *const *gs, const unsigned *active, unsigned *out, int ng) {
  (void)gs;
  for (int i = 0; i < ng; i++) out[i] = active[i];
}
void rc_kernel_p2_steady_run(rc_lane_group *const *gs, const unsigned *active, unsigned *out,
                             int ng) {
  (void)gs;
  for (int i = 0; i < ng; i++) out[i] = active[i];
}
#endif

/* rc_lanes_contact.c - the lane kernels of the phases under a PI controller:
 * pre-synchronization (P1, PRESYNC), ring unblocking in closed chamfer contact
 * (P3, UNBLOCK), the free fly to the gear splines (FLY, UNBLOCK) and indexing
 * or sliding in (P4, INDEX). Each repeats the
 * scalar step's arithmetic on a group (the expressions of core/rc_phys_expr.h)
 * and hands a lane back to the scalar step where that would branch otherwise:
 * a controller state change, a phase boundary, a new valve-table segment, a
 * non-finite state, the n_max timer. */
#include <math.h>

#include "core/rc_lanes_kernels.h"

#if RC_LANES_VECTOR

/* the kernels of this file, for what each loads and stores */
typedef enum rc_ckind { RC_CK_P1, RC_CK_P3, RC_CK_P4, RC_CK_FLY } rc_ckind;

/* a group's moving state in registers (P1 uses no contact, P3 no friction
 * records, only P4 the margin and stall records, FLY neither contact nor
 * friction records) */
typedef struct rc_cstate {
  rc_vd kd, budget, w_tg, p, x, v, F, T_cd, I, I_last, p_last;
  rc_vd ctrl_due, n_samples, v_est, x_m, x_m_prev, dw_m, Iacc, F_peak, t_ov;
  rc_vd T_cone, E_f, P_f_peak;                           /* P1 */
  rc_vd q, N, t_st;                                      /* P3, P4 */
  rc_vd im_min, dw_peak, st_open, n_stall, t_st0, n_stall_max; /* P4 */
  rc_vm aligned; rc_vd w_lockin;                                 /* P4 */
  rc_vd miss_I; /* the |I| of a failed step off its valve segment (0: none) */
} rc_cstate;

static RC_AI_ void rc_cstate_load(const RC_GROUP *restrict g, rc_cstate *s, rc_ckind k) {
  s->kd = rc_ld(g->kd), s->budget = rc_ld(g->budget), s->w_tg = rc_ld(g->w_tg);
  s->p = rc_ld(g->p), s->x = rc_ld(g->x), s->v = rc_ld(g->v), s->F = rc_ld(g->F);
  s->T_cd = rc_ld(g->T_cd), s->I = rc_ld(g->I), s->I_last = rc_ld(g->I_last);
  s->p_last = rc_ld(g->p_last), s->ctrl_due = rc_ld(g->ctrl_due);
  s->n_samples = rc_ld(g->n_samples), s->v_est = rc_ld(g->v_est), s->x_m = rc_ld(g->x_m);
  s->x_m_prev = rc_ld(g->x_m_prev), s->dw_m = rc_ld(g->dw_m), s->Iacc = rc_ld(g->Iacc);
  s->F_peak = rc_ld(g->F_peak), s->t_ov = rc_ld(g->t_override);
  s->miss_I = (rc_vd){0};
  if (k == RC_CK_P1) {
    s->T_cone = rc_ld(g->T_cone), s->E_f = rc_ld(g->E_f), s->P_f_peak = rc_ld(g->P_f_peak);
  } else if (k != RC_CK_FLY) {
    s->q = rc_ld(g->q), s->N = rc_ld(g->N), s->t_st = rc_ld(g->t_stall);
  }
  if (k == RC_CK_P4) {
    s->im_min = rc_ld(g->im_min), s->dw_peak = rc_ld(g->dw_peak);
    s->st_open = rc_ld(g->st_open), s->n_stall = rc_ld(g->n_stall);
    s->t_st0 = rc_ld(g->t_st0), s->n_stall_max = rc_ld(g->n_stall_max);
    s->aligned = rc_ldm(g->aligned), s->w_lockin = rc_ld(g->w_lockin);
  }
}

/* the active lanes' state back into the group */
static RC_AI_ void rc_cstate_store(RC_GROUP *restrict g, const rc_cstate *s, rc_vm act,
                            rc_ckind k) {
  rc_st(g->kd, s->kd), rc_st(g->budget, s->budget), rc_st(g->w_tg, s->w_tg);
  rc_st(g->p, s->p), rc_st(g->x, s->x), rc_st(g->v, s->v), rc_st(g->F, s->F);
  rc_st(g->T_cd, s->T_cd), rc_st(g->I, s->I), rc_st(g->I_last, s->I_last);
  rc_st(g->p_last, s->p_last), rc_st(g->ctrl_due, s->ctrl_due);
  rc_st(g->n_samples, s->n_samples), rc_st(g->v_est, s->v_est), rc_st(g->x_m, s->x_m);
  rc_st(g->x_m_prev, s->x_m_prev), rc_st(g->dw_m, s->dw_m), rc_st(g->Iacc, s->Iacc);
  rc_st(g->F_peak, s->F_peak), rc_st(g->t_override, s->t_ov);
  rc_st(g->val_miss, s->miss_I);
  if (k == RC_CK_P1) {
    rc_st(g->T_cone, s->T_cone), rc_st(g->E_f, s->E_f), rc_st(g->P_f_peak, s->P_f_peak);
  } else if (k != RC_CK_FLY) {
    rc_st(g->q, s->q), rc_st(g->N, s->N), rc_st(g->t_stall, s->t_st);
  }
  if (k == RC_CK_P4) {
    rc_st(g->im_min, s->im_min), rc_st(g->dw_peak, s->dw_peak);
    rc_st(g->st_open, s->st_open), rc_st(g->n_stall, s->n_stall);
    rc_st(g->t_st0, s->t_st0), rc_st(g->n_stall_max, s->n_stall_max);
    rc_st((double *)g->aligned, (rc_vd)s->aligned), rc_st(g->w_lockin, s->w_lockin);
  }
}

/* sense + control of one step: on the lanes whose sample is due, the rail
 * measured exactly, the speed filter and the PI of the kernel's state */
typedef struct rc_vsample {
  rc_vm due;                           /* a controller sample in this step */
  rc_vd ctrl_due, v_est, dw_m, Iacc;   /* the controller after it */
  rc_vd I;                             /* the current of the step [A] */
} rc_vsample;

static RC_AI_ rc_vsample rc_pi_sample(const RC_GROUP *restrict g, rc_vm act,
                                      const rc_cstate *s, rc_vd w_sl, rc_vm *fail) {
  rc_vsample c;
  const rc_vd i_tg = rc_ld(g->i_tg), ctrl_dt = rc_ld(g->ctrl_dt);
  c.due = s->ctrl_due == 0.0;
  *fail |= c.due & ~rc_ldm(g->ctrl_ok);
  c.ctrl_due = rc_sel(c.due, rc_ld(g->n_ctrl), s->ctrl_due) - 1.0;
  if (!rc_any(c.due & act)) { /* no sample in this step: nothing to compute */
    c.v_est = s->v_est, c.dw_m = s->dw_m, c.Iacc = s->Iacc, c.I = s->I;
    return c;
  }
  c.v_est = rc_vphys_speed_filter(s->v_est, s->x, s->x_m_prev, ctrl_dt, rc_ld(g->v_alpha));
  c.dw_m = w_sl - s->w_tg * i_tg / i_tg;
  const rc_vd u = rc_vphys_pi_step(s->Iacc, rc_ld(g->e0) - s->x, rc_ld(g->Kp), rc_ld(g->Ki),
                                   ctrl_dt, rc_ld(g->I_max), &c.Iacc);
  c.I = rc_sel(c.due, u, s->I);
  return c;
}

/* a step taken: the controller, the actuator, the force metrics (before the
 * plant state moves: the sample measured the rail where the step began) */
static RC_AI_ void rc_commit_control(const RC_GROUP *restrict g, rc_cstate *s,
                              const rc_vsample *c, const rc_vact *a, rc_vd dt) {
  const rc_vd aF = rc_vabs(a->F);
  s->F_peak = rc_sel(aF > s->F_peak, aF, s->F_peak);
  s->t_ov = rc_sel(rc_ldm(g->override_on), s->t_ov + dt, s->t_ov);
  s->v_est = rc_sel(c->due, c->v_est, s->v_est);
  s->x_m_prev = rc_sel(c->due, s->x, s->x_m_prev);
  s->x_m = rc_sel(c->due, s->x, s->x_m);
  s->dw_m = rc_sel(c->due, c->dw_m, s->dw_m);
  s->Iacc = rc_sel(c->due, c->Iacc, s->Iacc);
  s->n_samples = rc_sel(c->due, s->n_samples + 1.0, s->n_samples);
  s->ctrl_due = c->ctrl_due;
  s->I_last = rc_sel(a->change, c->I, s->I_last);
  s->I = c->I;
  s->p_last = a->p_last, s->p = a->p, s->F = a->F;
  s->kd = s->kd + 1.0;
  s->budget = s->budget - 1.0;
}

/* the start of every step: the time, the n_max timer and w_cc's segment, the
 * controller sample, the actuator, the clutch drag */
typedef struct rc_vstep {
  rc_vd t, dt;      /* the step's start and length [s] */
  rc_vsample c;     /* the controller */
  rc_vact a;        /* the actuator */
  rc_vd T_cd;       /* clutch drag at the gear [N m] */
  rc_vm fail;       /* lanes that cannot take the step so far */
} rc_vstep;

static RC_AI_ rc_vstep rc_step_begin(const RC_GROUP *restrict g, rc_vm act, const rc_cstate *s,
                              rc_vd w_cc, rc_vd w_sl) {
  rc_vstep st;
  st.dt = rc_ld(g->dt);
  st.t = s->kd * st.dt;
  st.fail = rc_step_fail0(g, st.t, s->budget);
  st.c = rc_pi_sample(g, act, s, w_sl, &st.fail);
  st.a = rc_actuate(g, act, st.c.I, s->I_last, s->p_last, s->p, &st.fail);
  st.T_cd = rc_vclutch(g, w_cc, s->w_tg);
  st.fail |= st.a.F < 0.0; /* a negative force returns the sleeve: scalar */
  return st;
}

/* a step not taken: the lanes whose new current missed its valve segment
 * (rc_valve's test) keep that |I| for the scheduler, which loads the segment
 * and runs the lane on (rc_group_revalve) */
static RC_AI_ rc_vm rc_step_failed(const RC_GROUP *restrict g, rc_cstate *s,
                                   const rc_vstep *st) {
  const rc_vd I1 = st->c.I, I_abs = rc_sel(I1 < 0.0, -I1, I1);
  const rc_vm in = (I_abs > rc_ld(g->val_lo)) & (I_abs < rc_ld(g->val_hi));
  s->miss_I = rc_sel(st->a.change & ~in, I_abs, (rc_vd){0});
  return st->fail;
}

/* rc_chamfer_step's closed branch: the normal force, the stall, the Euler
 * step of sleeve and body (the body at w_sl when the sleeve stops) */
typedef struct rc_vchamfer {
  rc_vd N;        /* normal force [N] (not positive: the contact opens) */
  rc_vm stall;    /* sleeve and body held */
  rc_vd v, w, x, q; /* sleeve speed, body speed, sleeve position, contact arc */
} rc_vchamfer;

static RC_AI_ rc_vchamfer rc_chamfer_closed(const RC_GROUP *restrict g, const rc_cstate *s,
                                     rc_vd F, rc_vd T_ext, rc_vd w_sl, rc_vd dw_sl, rc_vd dt) {
  rc_vchamfer r;
  const rc_vd J = rc_ld(g->J_b), M = rc_ld(g->M), tan_beta = rc_ld(g->tan_beta);
  const rc_vd R_sl = rc_ld(g->R_sl), d = rc_ld(g->d_c), v = s->v;
  const rc_vd Fn = rc_vphys_net_drive(F, v, rc_ld(g->F_fric_c), rc_ld(g->c_visc));
  r.N = rc_vphys_chamfer_normal(Fn, T_ext, dw_sl, d, tan_beta, R_sl, M, J, rc_ld(g->AB));
  const rc_vd a = rc_vphys_chamfer_accel(Fn, r.N, rc_ld(g->c2), M);
  r.stall = (v <= 0.0) & (a <= 0.0);
  rc_vd v_new = v + a * dt;
  const rc_vm stop = v_new < 0.0; /* stops in the step: body at w_sl */
  v_new = rc_sel(stop, (rc_vd){0}, v_new);
  const rc_vd w_move = rc_vphys_chamfer_spin(s->w_tg, r.N, T_ext, d, rc_ld(g->c1), R_sl, J, dt);
  r.v = rc_sel(r.stall, (rc_vd){0}, v_new);
  r.w = rc_sel(r.stall | stop, w_sl, w_move);
  const rc_vd x_move = s->x + r.v * dt;
  r.x = rc_sel(r.stall, s->x, x_move);
  r.q = rc_sel(r.stall, s->q, (x_move - rc_ld(g->x_start)) * tan_beta);
  return r;
}

/* ---- P1: pre-synchronization ---- */

/* one P1 step of every lane from s into n: the detent and self-locking
 * (rc_p1_forces), the oil-film cone torque; the lanes that cannot take it */
static RC_AI_ rc_vm rc_p1_step(const RC_GROUP *restrict g, rc_vm act, bool const_w,
                        rc_cstate *s) {
  const rc_vd x = s->x, v = s->v, w_tg = s->w_tg, x_ring = rc_ld(g->x_ring);
  rc_vd w_cc = rc_ld(g->seg_vc), w_sl = rc_ld(g->w_sl_c);
  if (!const_w) {
    w_cc = rc_vw_cc(g, s->kd * rc_ld(g->dt));
    w_sl = w_cc / rc_ld(g->i_cg);
  }
  rc_vstep st = rc_step_begin(g, act, s, w_cc, w_sl);
  const rc_vd dt = st.dt, F1 = st.a.F;
  st.fail |= st.c.due & (x >= x_ring); /* PRESYNC -> SYNC or UNBLOCK */

  /* plant: the sleeve against the detent, the gear under the oil film */
  const rc_vd F_btl =
      rc_vphys_btl(x, x_ring, rc_ld(g->btl_k), rc_ld(g->btl_dL0), rc_ld(g->y_max));
  const rc_vd F_drive = F1 - F_btl - rc_ld(g->c_visc) * v;
  const rc_vd v1 = rc_vcoulomb(act, v, F_drive, rc_ld(g->F_c1), rc_ld(g->M), dt);
  const rc_vd x1 = x + v1 * dt;
  const rc_vd dw0 = w_sl - w_tg;
  const rc_vd cap = rc_vmu(g, act, rc_vabs(dw0), F_btl) * F_btl * rc_ld(g->cone_arm);
  const rc_vd T_hyd = rc_vphys_oil_film(dw0, x, x_ring, rc_ld(g->h0), rc_ld(g->h_d),
                                        rc_ld(g->hyd_k), cap);
  const rc_vd w_tg1 =
      rc_vphys_spin(w_tg, T_hyd + st.T_cd + rc_vdrag(g, w_tg), rc_ld(g->J_eq), dt);
  /* transitions: the ring reached, or back to neutral (scalar) */
  st.fail |= (x1 >= x_ring) | (x1 <= 0.0);
  st.fail |= ~(((x1 - x1) + (v1 - v1)) + ((w_tg1 - w_tg1) + (F1 - F1)) == 0.0);

  st.fail &= act;
  if (rc_any(st.fail)) return rc_step_failed(g, s, &st);

  /* the step taken: metrics, controller, plant */
  rc_friction(T_hyd, dw0, w_sl - w_tg1, dt, s->E_f, s->P_f_peak, &s->E_f, &s->P_f_peak);
  rc_commit_control(g, s, &st.c, &st.a, dt);
  s->x = x1, s->v = v1, s->w_tg = w_tg1, s->T_cone = T_hyd, s->T_cd = st.T_cd;
  return st.fail;
}

/* ---- P3: ring unblocking in closed chamfer contact ---- */

/* one P3 step: rc_chamfer_step's closed branch with the ring turning the
 * gear (rc_p3_forces); the lanes that cannot take it */
static RC_AI_ rc_vm rc_p3_step(const RC_GROUP *restrict g, rc_vm act, rc_vd dw_sl,
                               rc_cstate *s) {
  /* a constant w_cc (its slope, rc_pwl_slope's 0, over i_cg: dw_sl) */
  const rc_vd w_cc = rc_ld(g->seg_vc), w_sl = rc_ld(g->w_sl_c);
  rc_vstep st = rc_step_begin(g, act, s, w_cc, w_sl);
  const rc_vd dt = st.dt, F1 = st.a.F;
  st.fail |= st.c.due & (s->x >= rc_ld(g->x_gear)); /* UNBLOCK -> INDEX */

  /* plant: the chamfers turn ring and gear against their drags */
  const rc_vd T_ext = st.T_cd + rc_vdrag(g, s->w_tg);
  const rc_vchamfer ch = rc_chamfer_closed(g, s, F1, T_ext, w_sl, dw_sl, dt);
  st.fail |= ~(ch.N > 0.0); /* the contact opens: scalar */
  /* transitions: the ring turned free (scalar) */
  st.fail |= ch.q >= rc_ld(g->s_req);
  st.fail |=
      ~(((ch.x - ch.x) + (ch.v - ch.v)) + ((ch.w - ch.w) + (ch.q - ch.q)) + (F1 - F1) == 0.0);

  st.fail &= act;
  if (rc_any(st.fail)) return rc_step_failed(g, s, &st);

  /* the step taken: metrics (the stalled time), controller, plant */
  s->t_st = rc_sel(ch.stall, s->t_st + dt, s->t_st);
  rc_commit_control(g, s, &st.c, &st.a, dt);
  s->x = ch.x, s->v = ch.v, s->q = ch.q, s->N = ch.N, s->w_tg = ch.w, s->T_cd = st.T_cd;
  return st.fail;
}

/* ---- FLY: the sleeve slides freely towards the gear splines ---- */

/* one FLY step (rc_fly_forces without fly_desync: the gear at w_sl, the
 * sleeve under its Coulomb and viscous friction); the lanes that cannot take
 * it. Contact arc, ring speed, cone torque and normal force do not move (the
 * cone torque and normal force are 0 from the first step: the group's rows) */
static RC_AI_ rc_vm rc_fly_step(const RC_GROUP *restrict g, rc_vm act, bool const_w,
                                rc_cstate *s) {
  const rc_vd x = s->x, v = s->v, x_gear = rc_ld(g->x_gear);
  rc_vd w_cc = rc_ld(g->seg_vc), w_sl = rc_ld(g->w_sl_c);
  if (!const_w) {
    w_cc = rc_vw_cc(g, s->kd * rc_ld(g->dt));
    w_sl = w_cc / rc_ld(g->i_cg);
  }
  rc_vstep st = rc_step_begin(g, act, s, w_cc, w_sl);
  const rc_vd dt = st.dt, F1 = st.a.F;
  st.fail |= st.c.due & (x >= x_gear); /* UNBLOCK -> INDEX */

  /* plant: the sleeve free, the gear locked to w_sl */
  const rc_vd v1 =
      rc_vcoulomb(act, v, F1 - rc_ld(g->c_visc) * v, rc_ld(g->F_fric_c), rc_ld(g->M), dt);
  const rc_vd x1 = x + v1 * dt;
  /* transitions: the gear splines reached (scalar) */
  st.fail |= x1 >= x_gear;
  st.fail |= ~(((x1 - x1) + (v1 - v1)) + ((w_sl - w_sl) + (F1 - F1)) == 0.0);

  st.fail &= act;
  if (rc_any(st.fail)) return rc_step_failed(g, s, &st);

  /* the step taken: controller, plant */
  rc_commit_control(g, s, &st.c, &st.a, dt);
  s->x = x1, s->v = v1, s->w_tg = w_sl, s->T_cd = st.T_cd;
  return st.fail;
}

/* ---- P4: indexing in closed chamfer contact, or sliding in once aligned ---- */

/* the records of an indexing step: margin minimum, slip peak, stall clock */
static RC_AI_ void rc_p4_records(const RC_GROUP *restrict g, rc_cstate *s, rc_vm indexing,
                                 rc_vm stall, rc_vd margin, rc_vd dw_p4, rc_vd n_stall1,
                                 rc_vd t) {
  const rc_vm open = s->st_open != 0.0;
  s->t_st = rc_sel(stall, s->t_st + rc_ld(g->dt), s->t_st);
  s->im_min = rc_sel(indexing & ~stall & (margin < s->im_min), margin, s->im_min);
  s->dw_peak = rc_sel(indexing & (dw_p4 > s->dw_peak), dw_p4, s->dw_peak);
  s->t_st0 = rc_sel(stall & ~open, t, s->t_st0);
  s->st_open = rc_sel(indexing, rc_sel(stall, (rc_vd){0} + 1.0, (rc_vd){0}), s->st_open);
  s->n_stall = n_stall1;
  s->n_stall_max = rc_sel(n_stall1 > s->n_stall_max, n_stall1, s->n_stall_max);
}

/* one P4 step (rc_p4_forces without the residual cone); the lanes that
 * cannot take it */
static RC_AI_ rc_vm rc_p4_step(const RC_GROUP *restrict g, rc_vm act, rc_vd dw_sl,
                               rc_cstate *s) {
  const rc_vd zero = {0.0}, one = zero + 1.0;
  const rc_vd w_cc = rc_ld(g->seg_vc), w_sl = rc_ld(g->w_sl_c);
  const rc_vm aligned = s->aligned;
  const rc_vd x = s->x, v = s->v, x_in = rc_ld(g->x_in);
  rc_vstep st = rc_step_begin(g, act, s, w_cc, w_sl);
  const rc_vd dt = st.dt, F1 = st.a.F;
  /* INDEX -> ENGAGED, or the OVERRIDE trigger's clock (scalar) */
  st.fail |= st.c.due & ((x >= x_in) | (st.c.v_est <= rc_ld(g->v_trig)));

  /* aligned: the sleeve slides into the gaps, the gear locked to it (only
   * when an active lane is aligned) */
  rc_vd v_al = zero, x_al = zero;
  if (rc_any(act & aligned)) {
    v_al = rc_vcoulomb(act & aligned, v, F1 - rc_ld(g->c_visc) * v, rc_ld(g->F_fric_c),
                       rc_ld(g->M), dt);
    x_al = x + v_al * dt;
  }
  /* indexing: drags (and the residual cone's + 0.0), the margin, the contact
   * (only when an active lane is indexing) */
  rc_vd margin = zero;
  rc_vchamfer ch = {zero, (rc_vm){0}, zero, zero, zero, zero};
  if (rc_any(act & ~aligned)) {
    const rc_vd T_ext = st.T_cd + rc_vdrag(g, s->w_tg) + zero;
    const rc_vd T_I = F1 * rc_ld(g->index_k);
    margin = rc_sel(T_ext != zero, T_I / rc_vabs(T_ext), zero + INFINITY);
    ch = rc_chamfer_closed(g, s, F1, T_ext, w_sl, dw_sl, dt);
  }
  st.fail |= ~aligned & ~(ch.N > zero); /* the contact opens: scalar */
  const rc_vm stall = ~aligned & ch.stall;
  /* the splines align in this step (rc_stage_transitions): the sleeve at
   * x_gear + s_req/tan_beta, the gear locked to it, the lock-in recorded */
  const rc_vm lock = ~aligned & (ch.q >= rc_ld(g->s_req));
  const rc_vd w_ch = rc_sel(aligned, w_sl, ch.w); /* the gear before the lock */
  const rc_vd v1 = rc_sel(aligned, v_al, ch.v);
  const rc_vd x1 = rc_sel(aligned, x_al, rc_sel(lock, rc_ld(g->x_lock), ch.x));
  const rc_vd w_tg1 = rc_sel(lock, w_sl, w_ch), q1 = rc_sel(aligned, s->q, ch.q);
  /* transitions: engaged (scalar) */
  st.fail |= aligned & (x1 >= x_in);
  st.fail |= ~(((x1 - x1) + (v1 - v1)) + ((w_tg1 - w_tg1) + (q1 - q1)) + (F1 - F1) == zero);
  /* the stall clock: BLOCKOUT is the scalar step's */
  const rc_vm open = s->st_open != zero;
  const rc_vd n_stall1 = rc_sel(stall, rc_sel(open, s->n_stall, zero) + one, s->n_stall);
  st.fail |= stall & (n_stall1 > rc_ld(g->n_block));

  st.fail &= act;
  if (rc_any(st.fail)) return rc_step_failed(g, s, &st);

  /* the step taken: metrics, controller, plant */
  rc_p4_records(g, s, ~aligned, stall, margin, rc_vabs(w_sl - w_ch), n_stall1, st.t);
  rc_commit_control(g, s, &st.c, &st.a, dt);
  s->x = x1, s->v = v1, s->q = q1, s->N = rc_sel(aligned, zero, ch.N);
  s->w_tg = w_tg1, s->T_cd = st.T_cd;
  s->w_lockin = rc_sel(lock, ch.w - w_sl, s->w_lockin);
  s->aligned = aligned | lock;
  return st.fail;
}

/* ---- the runs ---- */

/* one step of kernel k on a group's state s */
static RC_AI_ rc_vm rc_contact_step(const RC_GROUP *restrict g, rc_vm act, bool const_w,
                                    rc_vd dw_sl, rc_cstate *s, const rc_ckind k) {
  return k == RC_CK_P1    ? rc_p1_step(g, act, const_w, s)
         : k == RC_CK_P3  ? rc_p3_step(g, act, dw_sl, s)
         : k == RC_CK_FLY ? rc_fly_step(g, act, const_w, s)
                          : rc_p4_step(g, act, dw_sl, s);
}

/* kernel k's steps on the lanes of `active` (bit j: slot j) until one of them
 * cannot take the next step; returns those lanes (the step is not taken: a
 * step function changes s only when every lane takes it) */
static RC_AI_ unsigned rc_contact_loop(RC_GROUP *restrict g, unsigned active, const rc_ckind k) {
  const rc_vm act = rc_active(active);
  const bool const_w = !rc_any(act & ~rc_ldm(g->seg_const));
  /* a constant w_cc's slope (rc_pwl_slope's 0) over i_cg, once a run */
  const rc_vd dw_sl = (rc_vd){0} / rc_ld(g->i_cg);
  rc_cstate s;
  rc_cstate_load(g, &s, k);
  for (;;) {
    const rc_vm fail = rc_contact_step(g, act, const_w, dw_sl, &s, k);
    if (rc_any(fail)) {
      rc_cstate_store(g, &s, act, k);
      return rc_bits(fail);
    }
  }
}

/* rc_contact_loop on two groups at once, two independent chains the CPU
 * overlaps: both step until a lane of either cannot take its next step. A
 * step function moves a group's state only when all its lanes take the step,
 * so where one group stops the other may be a step further: each lane's state
 * is that of its own step count (kd), as in one group's loop. */
static RC_AI_ void rc_contact_loop2(RC_GROUP *restrict g0, RC_GROUP *restrict g1,
                                    unsigned active0, unsigned active1, unsigned *out,
                                    const rc_ckind k) {
  const rc_vm act0 = rc_active(active0), act1 = rc_active(active1);
  const bool const_w0 = !rc_any(act0 & ~rc_ldm(g0->seg_const));
  const bool const_w1 = !rc_any(act1 & ~rc_ldm(g1->seg_const));
  const rc_vd dw_sl0 = (rc_vd){0} / rc_ld(g0->i_cg), dw_sl1 = (rc_vd){0} / rc_ld(g1->i_cg);
  rc_cstate s0, s1;
  rc_cstate_load(g0, &s0, k);
  rc_cstate_load(g1, &s1, k);
  for (;;) {
    const rc_vm fail0 = rc_contact_step(g0, act0, const_w0, dw_sl0, &s0, k);
    const rc_vm fail1 = rc_contact_step(g1, act1, const_w1, dw_sl1, &s1, k);
    if (rc_any(fail0 | fail1)) {
      rc_cstate_store(g0, &s0, act0, k);
      rc_cstate_store(g1, &s1, act1, k);
      out[0] = rc_bits(fail0), out[1] = rc_bits(fail1);
      return;
    }
  }
}

/* kernel k on one group, or two at once */
static RC_AI_ void rc_contact_run(RC_GROUP *const *gs, const unsigned *active, unsigned *out,
                                  int ng, const rc_ckind k) {
  if (ng >= 2)
    rc_contact_loop2(gs[0], gs[1], active[0], active[1], out, k);
  else
    out[0] = rc_contact_loop(gs[0], active[0], k);
}

RC_KERNEL_CLONES
RC_KENTRY(rc_kernel_p1_run)(RC_GROUP *const *gs, const unsigned *active, unsigned *out, int ng) {
  rc_contact_run(gs, active, out, ng, RC_CK_P1);
}

RC_KERNEL_CLONES
RC_KENTRY(rc_kernel_p3_run)(RC_GROUP *const *gs, const unsigned *active, unsigned *out, int ng) {
  rc_contact_run(gs, active, out, ng, RC_CK_P3);
}

RC_KERNEL_CLONES
RC_KENTRY(rc_kernel_p4_run)(RC_GROUP *const *gs, const unsigned *active, unsigned *out, int ng) {
  rc_contact_run(gs, active, out, ng, RC_CK_P4);
}

RC_KERNEL_CLONES
RC_KENTRY(rc_kernel_fly_run)(RC_GROUP *const *gs, const unsigned *active, unsigned *out, int ng) {
  rc_contact_run(gs, active, out, ng, RC_CK_FLY);
}

#else
/* no vector extensions: no lane enters a kernel (rc_lanes_run_stats checks
 * RC_LANES_VECTOR); these keep the engine's code one */
void rc_kernel_p1_run(rc_lane_group *const *gs, const unsigned *active, unsigned *out, int ng) {
  (void)gs, (void)ng;
  out[0] = active[0];
}
void rc_kernel_p3_run(rc_lane_group *const *gs, const unsigned *active, unsigned *out, int ng) {
  (void)gs, (void)ng;
  out[0] = active[0];
}
void rc_kernel_p4_run(rc_lane_group *const *gs, const unsigned *active, unsigned *out, int ng) {
  (void)gs, (void)ng;
  out[0] = active[0];
}
void rc_kernel_fly_run(rc_lane_group *const *gs, const unsigned *active, unsigned *out, int ng) {
  (void)gs, (void)ng;
  out[0] = active[0];
}
#endif

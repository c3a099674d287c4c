/* rc_lanes_group.h - a kernel group of the lane engine: up to RC_VW lanes of
 * one kernel as a structure of arrays (state and model constants), how a lane
 * enters one (the kernel's admission test and load) and leaves it (its state
 * back into its rc_data), and the group-reading vector helpers the kernels
 * share (core/rc_lanes_p2.c, core/rc_lanes_contact.c). */
#ifndef RC_LANES_GROUP_H
#define RC_LANES_GROUP_H

#include <stdbool.h>

#include "core/rc_sim.h"
#include "core/rc_vec.h"

/* one group's lanes, structure of arrays: what the kernel reads and writes */
typedef struct rc_lane_group {
  /* state: plant, actuator, controller, metrics */
  _Alignas(32) double kd[RC_VW];     /* plant step, as a double (exact) */
  _Alignas(32) double budget[RC_VW]; /* steps before the n_max timer needs the scalar step */
  _Alignas(32) double w_tg[RC_VW], p[RC_VW], F[RC_VW], T_cone[RC_VW], T_cd[RC_VW];
  _Alignas(32) double I[RC_VW], I_last[RC_VW], p_last[RC_VW];
  _Alignas(32) double ctrl_due[RC_VW], n_samples[RC_VW], v_est[RC_VW], x_m_prev[RC_VW];
  _Alignas(32) double dw_m[RC_VW], x[RC_VW], v[RC_VW], Iacc[RC_VW];
  _Alignas(32) double q[RC_VW], N[RC_VW], t_stall[RC_VW];
  /* P4: the margin and slip records, the stall clock (open: 1.0) */
  _Alignas(32) double im_min[RC_VW], dw_peak[RC_VW];
  _Alignas(32) double st_open[RC_VW], n_stall[RC_VW], t_st0[RC_VW];
  _Alignas(32) double n_stall_max[RC_VW]; /* the longest stall [steps] (the margin) */
  _Alignas(32) double F_peak[RC_VW], E_f[RC_VW], P_f_peak[RC_VW], t_override[RC_VW];
  /* the lane's model: the constants of the step */
  _Alignas(32) double dt[RC_VW], i_cg[RC_VW], i_tg[RC_VW], k_cd[RC_VW];
  _Alignas(32) double F_fric_c[RC_VW], stribeck_k[RC_VW], S1[RC_VW], S2[RC_VW];
  _Alignas(32) double S21[RC_VW], mu_solid[RC_VW], mu_v[RC_VW], mu_d[RC_VW];
  _Alignas(32) double cone_arm[RC_VW], index_k[RC_VW], T_d0[RC_VW], c_d[RC_VW];
  _Alignas(32) double J_eq[RC_VW], delta_sync[RC_VW], A_piston[RC_VW], lag[RC_VW];
  _Alignas(32) double p_max[RC_VW];
  /* controller in SYNC: sensing and the current ramp */
  _Alignas(32) double n_ctrl[RC_VW], ctrl_dt[RC_VW], v_alpha[RC_VW], x_m[RC_VW];
  _Alignas(32) double t_state[RC_VW], t_ramp[RC_VW], j_ramp_end[RC_VW];
  _Alignas(32) double I_sync0[RC_VW], dI_sync[RC_VW], I_max[RC_VW];
  /* P1: detent, sliding friction, oil film; the controller in PRESYNC */
  _Alignas(32) double btl_k[RC_VW], btl_dL0[RC_VW], y_max[RC_VW], x_ring[RC_VW];
  _Alignas(32) double c_visc[RC_VW], M[RC_VW], F_c1[RC_VW], h0[RC_VW], h_d[RC_VW];
  _Alignas(32) double hyd_k[RC_VW], e0[RC_VW], Kp[RC_VW], Ki[RC_VW];
  /* P3: the chamfer contact turning ring and gear; the controller in UNBLOCK
   * (e0, Kp, Ki above) */
  _Alignas(32) double tan_beta[RC_VW], c1[RC_VW], c2[RC_VW], R_sl[RC_VW], J_b[RC_VW];
  _Alignas(32) double AB[RC_VW], d_c[RC_VW], x_start[RC_VW], s_req[RC_VW], x_gear[RC_VW];
  _Alignas(32) double x_in[RC_VW], v_trig[RC_VW], n_block[RC_VW];
  _Alignas(32) long long aligned[RC_VW];
  /* w_cc on the segment of its table holding the lane's time, valid for t in
   * [seg_a, seg_b): v0 + (t - t0)/den*dv, or the constant vc */
  _Alignas(32) double seg_a[RC_VW], seg_b[RC_VW], seg_t0[RC_VW], seg_den[RC_VW];
  _Alignas(32) double seg_v0[RC_VW], seg_dv[RC_VW], seg_vc[RC_VW];
  _Alignas(32) double w_sl_c[RC_VW]; /* vc / i_cg on a constant segment */
  /* the valve table on the segment holding |I|, valid for lo < |I| < hi:
   * p0 + (|I| - I0)*dp/dI, or the constant pc */
  _Alignas(32) double val_lo[RC_VW], val_hi[RC_VW], val_I0[RC_VW], val_p0[RC_VW];
  _Alignas(32) double val_dp[RC_VW], val_dI[RC_VW], val_pc[RC_VW];
  /* masks, all bits set for true */
  _Alignas(32) long long seg_const[RC_VW], val_const[RC_VW], lag_on[RC_VW];
  _Alignas(32) long long no_enforce[RC_VW], blocking_known[RC_VW], override_on[RC_VW];
  _Alignas(32) long long ctrl_ok[RC_VW], dead[RC_VW];
  _Alignas(32) long long may_steady[RC_VW]; /* P2: the steady kernel can take the lane */
  /* bookkeeping of the scalar side, per lane */
  long step0[RC_VW];      /* d->step when the lane entered */
  long n_samples0[RC_VW]; /* its controller samples then */
  bool p4[RC_VW];         /* in the P4 kernel */
} rc_lane_group;

/* can lane d take steps of the P2, P1, P3 or P4 kernel from here? If so, load
 * it into slot j of g */
bool rc_group_enter_p2(const rc_model *m, const rc_data *d, rc_lane_group *g, int j);
bool rc_group_enter_p1(const rc_model *m, const rc_data *d, rc_lane_group *g, int j);
bool rc_group_enter_p3(const rc_model *m, const rc_data *d, rc_lane_group *g, int j);
bool rc_group_enter_p4(const rc_model *m, const rc_data *d, rc_lane_group *g, int j);

/* is lane d, in P2, at the fixed point of its actuator (the steady kernel's
 * admission, see core/rc_lanes_p2.c)? */
bool rc_group_p2_steady(const rc_model *m, const rc_data *d);

/* lane d leaves slot j of g: its state back into its rc_data */
void rc_group_leave(const rc_model *m, rc_data *d, const rc_lane_group *g, int j);

#if RC_LANES_VECTOR
/* ---- the model-level expressions on a group's constants ---- */

/* rc_actuator_step's table lookup on the lanes whose current changed: the
 * signed valve pressure (p_last); a magnitude off the lane's segment fails */
static RC_AI_ rc_vd rc_valve(const rc_lane_group *restrict g, rc_vm act, rc_vm change, rc_vd I1,
                      rc_vd p_last, rc_vm *fail) {
  if (!rc_any(change & act)) return p_last;
  const rc_vd I_abs = rc_sel(I1 < 0.0, -I1, I1);
  *fail |= change & ~((I_abs > rc_ld(g->val_lo)) & (I_abs < rc_ld(g->val_hi)));
  rc_vd p_abs = rc_vphys_valve_segment(I_abs, rc_ld(g->val_I0), rc_ld(g->val_p0),
                                       rc_ld(g->val_dp), rc_ld(g->val_dI));
  p_abs = rc_sel(rc_ldm(g->val_const), rc_ld(g->val_pc), p_abs);
  p_abs = rc_vphys_valve_cap(p_abs, rc_ld(g->p_max));
  return rc_sel(change, rc_vphys_valve_signed(I1, p_abs), p_last);
}

/* rc_mu_cone on the active lanes act: rc_vphys_mu_cone's selects, the
 * falling branch's division only when an active lane takes it (NaN S
 * included, as in the scalar select) */
static RC_AI_ rc_vd rc_vmu(const rc_lane_group *restrict g, rc_vm act, rc_vd dw_abs, rc_vd F_ax) {
  const rc_vd S1 = rc_ld(g->S1), S2 = rc_ld(g->S2), mu_solid = rc_ld(g->mu_solid);
  const rc_vd mu_v = rc_ld(g->mu_v);
  const rc_vd S = rc_ld(g->stribeck_k) * dw_abs / F_ax;
  const rc_vm lo = S <= S1, hi = S >= S2, none = F_ax <= 0.0;
  rc_vd mid = mu_solid;
  if (rc_any(act & ~none & ~lo & ~hi))
    mid = rc_vphys_mu_stribeck_mid(S, S1, rc_ld(g->S21), mu_solid, rc_ld(g->mu_d));
  return rc_sel(none, mu_v, rc_sel(lo, mu_solid, rc_sel(hi, mu_v, mid)));
}

/* rc_other_drag */
static RC_AI_ rc_vd rc_vdrag(const rc_lane_group *restrict g, rc_vd w_tg) {
  return rc_vphys_other_drag(w_tg, rc_ld(g->T_d0), rc_ld(g->c_d));
}

/* rc_clutch_drag */
static RC_AI_ rc_vd rc_vclutch(const rc_lane_group *restrict g, rc_vd w_cc, rc_vd w_tg) {
  return rc_vphys_clutch_drag(w_cc, w_tg, rc_ld(g->k_cd), rc_ld(g->i_tg));
}

/* the signal w_cc on the lane's segment (rc_pwl_value) */
static RC_AI_ rc_vd rc_vw_cc(const rc_lane_group *restrict g, rc_vd t) {
  const rc_vd w_cc = rc_vphys_pwl_lerp(t, rc_ld(g->seg_t0), rc_ld(g->seg_den), rc_ld(g->seg_v0),
                                       rc_ld(g->seg_dv));
  return rc_sel(rc_ldm(g->seg_const), rc_ld(g->seg_vc), w_cc);
}

/* the lane's time and the fail mask it starts a step with: the n_max timer,
 * w_cc off the lane's segment */
static RC_AI_ rc_vm rc_step_fail0(const rc_lane_group *restrict g, rc_vd t, rc_vd budget) {
  return (budget <= 0.0) | ~((t >= rc_ld(g->seg_a)) & (t < rc_ld(g->seg_b)));
}
#endif /* RC_LANES_VECTOR */

#endif

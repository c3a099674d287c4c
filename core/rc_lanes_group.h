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

/* the rows of a group, structure of arrays (W lanes, aligned to A bytes): what
 * the kernels read and write; every row is one vector */
#define RC_LANE_ROWS(W, A) \
  /* state: plant, actuator, controller, metrics */                                      \
  _Alignas(A) double kd[W];     /* plant step, as a double (exact) */                    \
  _Alignas(A) double budget[W]; /* steps before the n_max timer needs the scalar step */ \
  _Alignas(A) double w_tg[W], p[W], F[W], T_cone[W], T_cd[W];                            \
  _Alignas(A) double I[W], I_last[W], p_last[W];                                         \
  _Alignas(A) double ctrl_due[W], n_samples[W], v_est[W], x_m_prev[W];                   \
  _Alignas(A) double dw_m[W], x[W], v[W], Iacc[W];                                       \
  _Alignas(A) double q[W], N[W], t_stall[W];                                             \
  /* P4: the margin and slip records, the stall clock (open: 1.0) */                     \
  _Alignas(A) double im_min[W], dw_peak[W];                                              \
  _Alignas(A) double st_open[W], n_stall[W], t_st0[W];                                   \
  _Alignas(A) double n_stall_max[W]; /* the longest stall [steps] (the margin) */        \
  _Alignas(A) double F_peak[W], E_f[W], P_f_peak[W], t_override[W];                      \
  /* the lane's model: the constants of the step */                                      \
  _Alignas(A) double dt[W], i_cg[W], i_tg[W], k_cd[W];                                   \
  _Alignas(A) double F_fric_c[W], stribeck_k[W], S1[W], S2[W];                           \
  _Alignas(A) double S21[W], mu_solid[W], mu_v[W], mu_d[W];                              \
  _Alignas(A) double cone_arm[W], index_k[W], T_d0[W], c_d[W];                           \
  _Alignas(A) double J_eq[W], delta_sync[W], A_piston[W], lag[W];                        \
  _Alignas(A) double p_max[W];                                                           \
  /* controller in SYNC: sensing and the current ramp */                                 \
  _Alignas(A) double n_ctrl[W], ctrl_dt[W], v_alpha[W], x_m[W];                          \
  _Alignas(A) double t_state[W], t_ramp[W], j_ramp_end[W];                               \
  _Alignas(A) double I_sync0[W], dI_sync[W], I_max[W];                                   \
  /* P1: detent, sliding friction, oil film; the controller in PRESYNC */                \
  _Alignas(A) double btl_k[W], btl_dL0[W], y_max[W], x_ring[W];                          \
  _Alignas(A) double c_visc[W], M[W], F_c1[W], h0[W], h_d[W];                            \
  _Alignas(A) double hyd_k[W], e0[W], Kp[W], Ki[W];                                      \
  /* P3: the chamfer contact turning ring and gear; the controller in UNBLOCK            \
   * (e0, Kp, Ki above) */                                                               \
  _Alignas(A) double tan_beta[W], c1[W], c2[W], R_sl[W], J_b[W];                         \
  _Alignas(A) double AB[W], d_c[W], x_start[W], s_req[W], x_gear[W];                     \
  _Alignas(A) double x_in[W], v_trig[W], n_block[W];                                     \
  _Alignas(A) long long aligned[W];                                                      \
  /* P4: the sleeve where the splines align (x_gear + s_req/tan_beta), and the           \
   * gear minus sleeve speed then (rc_result's w_lockin) */                              \
  _Alignas(A) double x_lock[W], w_lockin[W];                                             \
  /* w_cc on the segment of its table holding the lane's time, valid for t in            \
   * [seg_a, seg_b): v0 + (t - t0)/den*dv, or the constant vc */                         \
  _Alignas(A) double seg_a[W], seg_b[W], seg_t0[W], seg_den[W];                          \
  _Alignas(A) double seg_v0[W], seg_dv[W], seg_vc[W];                                    \
  _Alignas(A) double w_sl_c[W]; /* vc / i_cg on a constant segment */                    \
  /* the valve table on the segment holding |I|, valid for lo < |I| < hi:                \
   * p0 + (|I| - I0)*dp/dI, or the constant pc */                                        \
  _Alignas(A) double val_lo[W], val_hi[W], val_I0[W], val_p0[W];                         \
  _Alignas(A) double val_dp[W], val_dI[W], val_pc[W];                                    \
  /* the |I| of a contact kernel's step that missed the segment (0: none) */              \
  _Alignas(A) double val_miss[W];                                                         \
  /* masks, all bits set for true */                                                     \
  _Alignas(A) long long seg_const[W], val_const[W], lag_on[W];                           \
  _Alignas(A) long long no_enforce[W], blocking_known[W], override_on[W];                \
  _Alignas(A) long long ctrl_ok[W], dead[W];                                             \
  _Alignas(A) long long may_steady[W]; /* P2: the steady kernel can take the lane */

/* one group's lanes: its rows and the scalar side's bookkeeping */
typedef struct rc_lane_group {
  RC_LANE_ROWS(4, 32)
  /* bookkeeping of the scalar side, per lane */
  long step0[4];      /* d->step when the lane entered */
  long n_samples0[4]; /* its controller samples then */
  bool p4[4];         /* in the P4 kernel */
} rc_lane_group;

/* two groups' rows side by side, lanes 0-3 of the first and 4-7 of the
 * second: what the 8-wide kernels run on (core/rc_lanes8.c) */
typedef struct rc_lane_group8 {
  RC_LANE_ROWS(8, 64)
} rc_lane_group8;

/* the group type of this file's vectors */
#if RC_VW == 8
#define RC_GROUP rc_lane_group8
#else
#define RC_GROUP rc_lane_group
#endif

/* can lane d take steps of the P2, P1, P3, P4 or FLY kernel from here? If so, load
 * it into slot j of g */
bool rc_group_enter_p2(const rc_model *m, const rc_data *d, rc_lane_group *g, int j);
bool rc_group_enter_p1(const rc_model *m, const rc_data *d, rc_lane_group *g, int j);
bool rc_group_enter_p3(const rc_model *m, const rc_data *d, rc_lane_group *g, int j);
bool rc_group_enter_p4(const rc_model *m, const rc_data *d, rc_lane_group *g, int j);
bool rc_group_enter_fly(const rc_model *m, const rc_data *d, rc_lane_group *g, int j);

/* is lane d, in P2, at the fixed point of its actuator (the steady kernel's
 * admission, see core/rc_lanes_p2.c)? */
bool rc_group_p2_steady(const rc_model *m, const rc_data *d);

/* lane d, out of a contact kernel's run at the step whose current |I| missed
 * its valve-table segment: that segment loaded into slot j; false when there
 * was no such miss (the lane leaves) */
bool rc_group_revalve(const rc_model *m, rc_lane_group *g, int j);

/* lane d leaves slot j of g: its state back into its rc_data */
void rc_group_leave(const rc_model *m, rc_data *d, const rc_lane_group *g, int j);

#if RC_LANES_VECTOR
/* ---- the model-level expressions on a group's constants ---- */

/* rc_actuator_step's table lookup on the lanes whose current changed: the
 * signed valve pressure (p_last); a magnitude off the lane's segment fails */
static RC_AI_ rc_vd rc_valve(const RC_GROUP *restrict g, rc_vm act, rc_vm change, rc_vd I1,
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
static RC_AI_ rc_vd rc_vmu(const RC_GROUP *restrict g, rc_vm act, rc_vd dw_abs, rc_vd F_ax) {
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
static RC_AI_ rc_vd rc_vdrag(const RC_GROUP *restrict g, rc_vd w_tg) {
  return rc_vphys_other_drag(w_tg, rc_ld(g->T_d0), rc_ld(g->c_d));
}

/* rc_clutch_drag */
static RC_AI_ rc_vd rc_vclutch(const RC_GROUP *restrict g, rc_vd w_cc, rc_vd w_tg) {
  return rc_vphys_clutch_drag(w_cc, w_tg, rc_ld(g->k_cd), rc_ld(g->i_tg));
}

/* the signal w_cc on the lane's segment (rc_pwl_value) */
static RC_AI_ rc_vd rc_vw_cc(const RC_GROUP *restrict g, rc_vd t) {
  const rc_vd w_cc = rc_vphys_pwl_lerp(t, rc_ld(g->seg_t0), rc_ld(g->seg_den), rc_ld(g->seg_v0),
                                       rc_ld(g->seg_dv));
  return rc_sel(rc_ldm(g->seg_const), rc_ld(g->seg_vc), w_cc);
}

/* the lane's time and the fail mask it starts a step with: the n_max timer,
 * w_cc off the lane's segment */
static RC_AI_ rc_vm rc_step_fail0(const RC_GROUP *restrict g, rc_vd t, rc_vd budget) {
  return (budget <= 0.0) | ~((t >= rc_ld(g->seg_a)) & (t < rc_ld(g->seg_b)));
}
#endif /* RC_LANES_VECTOR */

#endif

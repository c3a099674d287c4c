/* rc_phys_expr.h - the per-sample expressions of plant, actuator and
 * controller, written once over a value type.
 *
 * This file is a template, included without a guard once per value type: by
 * core/rc_phys.h for the scalar `double` (names rc_phys_*) and by core/rc_vec.h
 * for the lane vector rc_vd (names rc_vphys_*). The includer defines
 *   RC_T          the value type (double, or a vector of doubles)
 *   RC_F(name)    the name of an expression for this type
 *   RC_K(c)       a constant c as an RC_T
 *   RC_SEL(m,a,b) m ? a : b, lane by lane (the scalar one evaluates only the
 *                 arm it takes: divisions in the other arm cost nothing)
 *   RC_AND, RC_OR, RC_NOT  mask logic (the scalar ones short-circuit)
 *   RC_ABS, RC_COPYSIGN    fabs and copysign
 * and this file undefines them at its end. Comparisons (<, ==, ...) are C's
 * own on both types. Every expression keeps the scalar model's operation
 * order, so a lane computes the scalar step's bits (-ffp-contract=off: no
 * fused multiply-add either way). A model change is made here once and
 * reaches the scalar core and the lane kernels alike. */

#define RC_PHYS_ static inline __attribute__((always_inline))

/* ---- helpers ---- */

/* sign: 1, -1 or 0 (NaN included) */
RC_PHYS_ RC_T RC_F(sgn)(RC_T v) {
  return RC_SEL(v > 0.0, RC_K(1.0), RC_SEL(v < 0.0, RC_K(-1.0), RC_K(0.0)));
}

/* v clamped to [-lim, lim] */
RC_PHYS_ RC_T RC_F(clamp)(RC_T v, RC_T lim) {
  return RC_SEL(v > lim, lim, RC_SEL(v < -lim, -lim, v));
}

/* ---- signals ---- */

/* a piecewise-linear signal at time t on its segment from (t0, v0), length
 * den, rise dv */
RC_PHYS_ RC_T RC_F(pwl_lerp)(RC_T t, RC_T t0, RC_T den, RC_T v0, RC_T dv) {
  return v0 + (t - t0) / den * dv;
}

/* ---- plant: drags and the gear's Euler step (SPEC 3.2) ---- */

/* clutch drag at the gear, signed in the sense of w_sl [N m]:
 * sgn(w_cc - w_oc)*T_cd*i_tg with T_cd = k_cd*|w_cc - w_oc|, w_oc = w_tg*i_tg */
RC_PHYS_ RC_T RC_F(clutch_drag)(RC_T w_cc, RC_T w_tg, RC_T k_cd, RC_T i_tg) {
  return k_cd * (w_cc - w_tg * i_tg) * i_tg;
}

/* other drag (bearings, churning), opposing w_tg [N m] */
RC_PHYS_ RC_T RC_F(other_drag)(RC_T w_tg, RC_T T_d0, RC_T c_d) {
  return RC_SEL(w_tg == 0.0, RC_K(0.0), -RC_F(sgn)(w_tg) * (T_d0 + c_d * RC_ABS(w_tg)));
}

/* a body's speed after one Euler step under torque T [rad/s] */
RC_PHYS_ RC_T RC_F(spin)(RC_T w, RC_T T, RC_T J, RC_T dt) { return w + T / J * dt; }

/* ---- plant: detent and cone friction (SPEC 3.1, 4.2-4.8) ---- */

/* detent break-through load at sleeve position x [N] */
RC_PHYS_ RC_T RC_F(btl)(RC_T x, RC_T x_ring, RC_T btl_k, RC_T btl_dL0, RC_T y_max) {
  RC_T xr = RC_SEL(x < x_ring, x, x_ring);
  xr = RC_SEL(xr < 0.0, RC_K(0.0), xr);
  return btl_k * (btl_dL0 + y_max * xr / x_ring);
}

/* the Stribeck coefficient between S1 and S2 (the falling branch) */
RC_PHYS_ RC_T RC_F(mu_stribeck_mid)(RC_T S, RC_T S1, RC_T S21, RC_T mu_solid, RC_T mu_d) {
  return mu_solid + mu_d * (S1 - S) / S21;
}

/* Stribeck coefficient over the Stribeck number S */
RC_PHYS_ RC_T RC_F(mu_stribeck)(RC_T S, RC_T S1, RC_T S2, RC_T S21, RC_T mu_solid, RC_T mu_v,
                                RC_T mu_d) {
  return RC_SEL(S <= S1, mu_solid,
                RC_SEL(S >= S2, mu_v, RC_F(mu_stribeck_mid)(S, S1, S21, mu_solid, mu_d)));
}

/* cone friction coefficient for slip dw_abs [rad/s] and axial force F_ax [N]
 * (S2 - S1 as S21, mu_solid - mu_v as mu_d); no axial force: S = +inf */
RC_PHYS_ RC_T RC_F(mu_cone)(RC_T dw_abs, RC_T F_ax, RC_T stribeck_k, RC_T S1, RC_T S2, RC_T S21,
                            RC_T mu_solid, RC_T mu_v, RC_T mu_d) {
  return RC_SEL(F_ax <= 0.0, mu_v,
                RC_F(mu_stribeck)(stribeck_k * dw_abs / F_ax, S1, S2, S21, mu_solid, mu_v, mu_d));
}

/* axial force on the blocked ring: the shift force past sliding friction [N] */
RC_PHYS_ RC_T RC_F(cone_axial)(RC_T F, RC_T F_fric_c) {
  return RC_SEL(F - F_fric_c > 0.0, F - F_fric_c, RC_K(0.0));
}

/* P1: hydrodynamic torque of the oil film at sleeve position x, capped by the
 * cone's friction torque under the strut load (cap) [N m] */
RC_PHYS_ RC_T RC_F(oil_film)(RC_T dw0, RC_T x, RC_T x_ring, RC_T h0, RC_T h_d, RC_T hyd_k,
                             RC_T cap) {
  const RC_T xr = RC_SEL(x < x_ring, RC_SEL(x > 0.0, x, RC_K(0.0)), x_ring);
  const RC_T h = h0 - h_d * xr / x_ring;
  const RC_T T_hyd = hyd_k * dw0 / h;
  return RC_SEL(RC_ABS(T_hyd) > cap, RC_COPYSIGN(cap, T_hyd), T_hyd);
}

/* ---- plant: sleeve motion with Coulomb friction (SPEC 3.1) ---- */

/* from rest: the Coulomb forces Fc hold the sleeve unless F_drive beats them */
RC_PHYS_ RC_T RC_F(coulomb_from_rest)(RC_T F_drive, RC_T Fc, RC_T M, RC_T dt) {
  return RC_SEL(RC_ABS(F_drive) <= Fc, RC_K(0.0), (F_drive - RC_COPYSIGN(Fc, F_drive)) / M * dt);
}

/* did the free motion (v_free) keep v's direction or stop? */
RC_PHYS_ RC_M RC_F(coulomb_reversed)(RC_T v, RC_T v_free) {
  return RC_OR(RC_AND(v > 0.0, v_free >= 0.0), RC_AND(v < 0.0, v_free <= 0.0));
}

/* in motion: the velocity under the drive and the Coulomb forces opposing v */
RC_PHYS_ RC_T RC_F(coulomb_v_new)(RC_T v, RC_T F_drive, RC_T Fc, RC_T M, RC_T dt) {
  return v + (F_drive - RC_COPYSIGN(Fc, v)) / M * dt;
}

/* ... did it cross zero (where the Coulomb forces may stop the sleeve)? */
RC_PHYS_ RC_M RC_F(coulomb_crossed)(RC_T v, RC_T v_new, RC_T Fc) {
  return RC_AND(Fc > 0.0, RC_OR(RC_AND(v > 0.0, v_new < 0.0), RC_AND(v < 0.0, v_new > 0.0)));
}

/* ... where it crossed: does it stop (the drive alone would not carry it on)? */
RC_PHYS_ RC_M RC_F(coulomb_stops)(RC_M crossed, RC_T v, RC_T F_drive, RC_T Fc, RC_T M, RC_T dt) {
  return RC_AND(crossed,
                RC_OR(RC_F(coulomb_reversed)(v, v + F_drive / M * dt), RC_ABS(F_drive) <= Fc));
}

/* in motion: the Coulomb forces can stop the sleeve, never reverse it */
RC_PHYS_ RC_T RC_F(coulomb_moving)(RC_T v, RC_T F_drive, RC_T Fc, RC_T M, RC_T dt) {
  const RC_T v_new = RC_F(coulomb_v_new)(v, F_drive, Fc, M, dt);
  const RC_M crossed = RC_F(coulomb_crossed)(v, v_new, Fc);
  const RC_M stops = RC_F(coulomb_stops)(crossed, v, F_drive, Fc, M, dt);
  return RC_SEL(stops, RC_K(0.0), v_new);
}

/* sleeve velocity after one step under F_drive (all but the Coulomb forces)
 * and Coulomb forces of magnitude Fc [m/s] */
RC_PHYS_ RC_T RC_F(coulomb_v)(RC_T v, RC_T F_drive, RC_T Fc, RC_T M, RC_T dt) {
  return RC_SEL(v == 0.0, RC_F(coulomb_from_rest)(F_drive, Fc, M, dt),
                RC_F(coulomb_moving)(v, F_drive, Fc, M, dt));
}

/* driving force after sliding friction: at rest the Coulomb part cancels at
 * most the applied force (stick), in motion it opposes v [N] */
RC_PHYS_ RC_T RC_F(net_drive)(RC_T F, RC_T v, RC_T F_fric_c, RC_T c_visc) {
  return RC_SEL(v != 0.0, F - F_fric_c * RC_F(sgn)(v) - c_visc * v,
                RC_SEL(F > F_fric_c, F - F_fric_c,
                       RC_SEL(F < -F_fric_c, F + F_fric_c, RC_K(0.0))));
}

/* ---- plant: the closed chamfer contact (SPEC 3.4) ---- */

/* A + B of the contact: the body's and the sleeve's share of the impulse */
RC_PHYS_ RC_T RC_F(chamfer_ab)(RC_T R_sl, RC_T c1, RC_T J, RC_T tan_beta, RC_T c2, RC_T M) {
  return R_sl * R_sl * c1 / J + tan_beta * c2 / M;
}

/* normal force of the rigid constraint ddq = ddx*tan(beta) [N]: net drive Fn,
 * drags T_ext on the body, the sleeve's angular acceleration dw_sl */
RC_PHYS_ RC_T RC_F(chamfer_normal)(RC_T Fn, RC_T T_ext, RC_T dw_sl, RC_T d, RC_T tan_beta,
                                   RC_T R_sl, RC_T M, RC_T J, RC_T AB) {
  return (tan_beta * Fn / M - R_sl * d * T_ext / J + R_sl * d * dw_sl) / AB;
}

/* the sleeve's acceleration against the normal force N [m/s^2] */
RC_PHYS_ RC_T RC_F(chamfer_accel)(RC_T Fn, RC_T N, RC_T c2, RC_T M) { return (Fn - N * c2) / M; }

/* the body's speed after a step pushed by the normal force N [rad/s] */
RC_PHYS_ RC_T RC_F(chamfer_spin)(RC_T w, RC_T N, RC_T T_ext, RC_T d, RC_T c1, RC_T R_sl, RC_T J,
                                 RC_T dt) {
  return w + (d * N * c1 * R_sl + T_ext) / J * dt;
}

/* ---- actuator: valve table, pressure lag (SPEC 4) ---- */

/* the valve table on its segment from (I0, p0), slope dp/dI [Pa] */
RC_PHYS_ RC_T RC_F(valve_segment)(RC_T I_abs, RC_T I0, RC_T p0, RC_T dp, RC_T dI) {
  return p0 + (I_abs - I0) * dp / dI;
}

/* the valve pressure capped at p_max [Pa] */
RC_PHYS_ RC_T RC_F(valve_cap)(RC_T p, RC_T p_max) { return RC_SEL(p < p_max, p, p_max); }

/* the signed valve pressure of current I from its magnitude's p_abs [Pa] */
RC_PHYS_ RC_T RC_F(valve_signed)(RC_T I, RC_T p_abs) {
  return RC_SEL(I < 0.0, -p_abs, RC_SEL(I > 0.0, p_abs, RC_K(0.0)));
}

/* first-order pressure lag, integrated exactly per step (lag_on: lag < 1) */
RC_PHYS_ RC_T RC_F(pressure_lag)(RC_M lag_on, RC_T p, RC_T p_cmd, RC_T lag) {
  return RC_SEL(lag_on, p + (p_cmd - p) * lag, p_cmd);
}

/* ---- controller: sensing and control laws (SPEC 5) ---- */

/* the filtered rail speed after a sample at measured position x_m [m/s] */
RC_PHYS_ RC_T RC_F(speed_filter)(RC_T v_est, RC_T x_m, RC_T x_m_prev, RC_T ctrl_dt,
                                 RC_T v_alpha) {
  return v_est + v_alpha * ((x_m - x_m_prev) / ctrl_dt - v_est);
}

/* one PI step with clamping anti-windup: error e [m], integral Iacc [m s],
 * sample time h [s]; returns the current clamped to I_max [A], the next
 * integral in *Iacc_next (the old one while the output saturates and the
 * error pushes further into saturation) */
RC_PHYS_ RC_T RC_F(pi_step)(RC_T Iacc, RC_T e, RC_T Kp, RC_T Ki, RC_T h, RC_T I_max,
                            RC_T *Iacc_next) {
  const RC_T Iacc_n = Iacc + e * h; /* backward Euler integral */
  const RC_T u = Kp * e + Ki * Iacc_n;
  const RC_M wind = RC_AND(RC_ABS(u) > I_max,
                           RC_OR(RC_AND(e > 0.0, u > 0.0), RC_AND(e < 0.0, u < 0.0)));
  *Iacc_next = RC_SEL(wind, Iacc, Iacc_n);
  return RC_F(clamp)(RC_SEL(wind, Kp * e + Ki * Iacc, u), I_max);
}

/* SYNC: the current ramp at fraction f of t_ramp [A] */
RC_PHYS_ RC_T RC_F(sync_ramp)(RC_T I_sync0, RC_T dI_sync, RC_T f, RC_T I_max) {
  return RC_F(clamp)(I_sync0 + dI_sync * f, I_max);
}

/* ---- metrics ---- */

/* friction work after a segment of length h with powers P0, P1 at its ends
 * (trapezoid) [J] */
RC_PHYS_ RC_T RC_F(friction_work)(RC_T E_f, RC_T P0, RC_T P1, RC_T h) {
  return E_f + 0.5 * (P0 + P1) * h;
}

#undef RC_PHYS_

/* the parameters of this instance, ready for the next */
#undef RC_T
#undef RC_M
#undef RC_F
#undef RC_K
#undef RC_SEL
#undef RC_AND
#undef RC_OR
#undef RC_NOT
#undef RC_ABS
#undef RC_COPYSIGN

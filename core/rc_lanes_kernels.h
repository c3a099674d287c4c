/* rc_lanes_kernels.h - the lane kernels' entries and the vector blocks they
 * share. A kernel runs one group (or, for the P2 kernels, up to
 * RC_KERNEL_CHAINS groups at once as independent chains) until a lane cannot
 * take the next step as the scalar step would; it returns those lanes per group
 * in out[] (bit j: slot j), their state as before that step. */
#ifndef RC_LANES_KERNELS_H
#define RC_LANES_KERNELS_H

#include "core/rc_lanes_group.h"

/* most groups one kernel run takes */
#define RC_KERNEL_CHAINS 4

/* a kernel's entry: the exported one of the 4-wide kernels, a static one of
 * the 8-wide copy (core/rc_lanes8.c, on rc_lane_group8) */
#if RC_VW == 8
#define RC_KENTRY(name) static void name##_8
#else
#define RC_KENTRY(name) void name
#endif

/* the kernels: ng groups gs[0 .. ng) with the occupied slots active[i] */
typedef void rc_kernel_run_fn(rc_lane_group *const *gs, const unsigned *active, unsigned *out,
                              int ng);
rc_kernel_run_fn rc_kernel_p2_run;        /* P2, SYNC (core/rc_lanes_p2.c), ng <= 2 */
rc_kernel_run_fn rc_kernel_p2_steady_run; /* P2 at the actuator's fixed point */
rc_kernel_run_fn rc_kernel_p1_run;        /* P1, PRESYNC (core/rc_lanes_contact.c), ng <= 2 */
rc_kernel_run_fn rc_kernel_p3_run;        /* P3 closed contact, UNBLOCK, ng <= 2 */
rc_kernel_run_fn rc_kernel_p4_run;        /* P4 indexing or sliding in, INDEX, ng <= 2 */
rc_kernel_run_fn rc_kernel_fly_run;       /* FLY, UNBLOCK (rc_lanes_contact.c), ng <= 2 */

/* the same 8 lanes a vector (core/rc_lanes8.c): groups 2i and 2i+1 side by
 * side in one vector, ng up to RC_KERNEL_CHAINS (two pairs as two chains;
 * the engine gives the P2 kernels two pairs, the contact kernels one); one
 * group runs the 4-wide kernel. Only where rc_lanes8_cpu(). */
rc_kernel_run_fn rc_kernel8_p2_run, rc_kernel8_p2_steady_run, rc_kernel8_p1_run;
rc_kernel_run_fn rc_kernel8_p3_run, rc_kernel8_p4_run, rc_kernel8_fly_run;

/* true when the 8-wide kernels are compiled in and the CPU runs them
 * (AVX-512 F, DQ, VL, BW) */
bool rc_lanes8_cpu(void);

#if RC_LANES_VECTOR
/* the actuator of one step (rc_actuator_step without dead time): the valve
 * table where the current I1 changed, the pressure lag, the force */
typedef struct rc_vact {
  rc_vm change;  /* the current changed: a table lookup */
  rc_vd p_last;  /* signed valve pressure [Pa] */
  rc_vd p, F;    /* piston pressure [Pa] and shift force [N] after the step */
} rc_vact;

static RC_AI_ rc_vact rc_actuate(const RC_GROUP *restrict g, rc_vm act, rc_vd I1, rc_vd I_last,
                          rc_vd p_last, rc_vd p, rc_vm *fail) {
  rc_vact a;
  a.change = I1 != I_last;
  a.p_last = rc_valve(g, act, a.change, I1, p_last, fail);
  a.p = rc_vphys_pressure_lag(rc_ldm(g->lag_on), p, a.p_last, rc_ld(g->lag));
  a.F = a.p * rc_ld(g->A_piston);
  return a;
}

/* rc_vphys_coulomb_v on the active lanes act: its selects, each branch
 * computed only when an active lane takes it (from rest, moving, crossing
 * zero) */
static RC_AI_ rc_vd rc_vcoulomb(rc_vm act, rc_vd v, rc_vd F_drive, rc_vd Fc, rc_vd M, rc_vd dt) {
  const rc_vd zero = {0.0};
  const rc_vm rest = v == 0.0;
  rc_vd v_rest = zero, v_move = zero;
  if (rc_any(act & rest)) v_rest = rc_vphys_coulomb_from_rest(F_drive, Fc, M, dt);
  if (rc_any(act & ~rest)) {
    v_move = rc_vphys_coulomb_v_new(v, F_drive, Fc, M, dt);
    const rc_vm crossed = rc_vphys_coulomb_crossed(v, v_move, Fc) & act & ~rest;
    if (rc_any(crossed))
      v_move = rc_sel(rc_vphys_coulomb_stops(crossed, v, F_drive, Fc, M, dt), zero, v_move);
  }
  return rc_sel(rest, v_rest, v_move);
}

/* the friction metrics of a step under cone torque T with slip dw0 -> dw1:
 * the work (trapezoid) and the peak power */
static RC_AI_ void rc_friction(rc_vd T, rc_vd dw0, rc_vd dw1, rc_vd dt, rc_vd E_f, rc_vd P_f_peak,
                        rc_vd *E_f1, rc_vd *P_f_peak1) {
  const rc_vd P0 = rc_vabs(T * dw0), P1 = rc_vabs(T * dw1);
  *E_f1 = rc_vphys_friction_work(E_f, P0, P1, dt);
  const rc_vd peak = rc_sel(P0 > P_f_peak, P0, P_f_peak);
  *P_f_peak1 = rc_sel(P1 > peak, P1, peak);
}
#endif

#endif

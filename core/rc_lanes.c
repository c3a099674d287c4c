/* rc_lanes.c - W runs in lock step, refilled as they end; the hot phase as
 * vector arithmetic over the lanes. */
#include "core/rc_lanes.h"

#include <limits.h>
#include <math.h>
#include <stddef.h>
#include <string.h>

#define RC_ENGINE_NAME_(id, name) name,
static const char *const rc_engine_names[RC_ENGINE_COUNT_] = {RC_ENGINES(RC_ENGINE_NAME_)};
#undef RC_ENGINE_NAME_

const char *rc_engine_name(rc_engine e) {
  return (unsigned)e < RC_ENGINE_COUNT_ ? rc_engine_names[e] : "?";
}

int rc_engine_parse(const char *name) {
  for (int e = 0; e < RC_ENGINE_COUNT_; e++) {
    const char *a = rc_engine_names[e], *b = name;
    while (*a && *a == *b) a++, b++;
    if (!*a && !*b) return e;
  }
  return -1;
}

/* ---- the vector kernel: speed synchronization (P2) between controller samples ----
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

#if defined(__GNUC__) && !defined(RC_LANES_NO_VECTOR)
#define RC_LANES_VECTOR 1
#else
#define RC_LANES_VECTOR 0
#endif

/* lanes per kernel group (one vector of doubles) */
#define RC_VW 4
/* the kernels in copies for AVX-512, AVX2 and SSE2, one chosen at run time
 * (GCC on x86-64 ELF, optimized builds: an unoptimized build, for coverage or
 * the sanitizers, has the one generic copy) */
#if defined(__x86_64__) && defined(__ELF__) && !defined(__clang__) && \
    !defined(__SANITIZE_ADDRESS__) && defined(__OPTIMIZE__)
#define RC_KERNEL_CLONES __attribute__((target_clones("arch=x86-64-v4", "avx2", "default")))
#else
#define RC_KERNEL_CLONES
#endif

/* kernel groups of one engine: a vector of lanes for every RC_VW lanes, and
 * one more for each kernel (part-filled) */
#define RC_LANES_GROUPS ((RC_LANES_MAX + RC_VW - 1) / RC_VW + 5)

/* one group's lanes, structure of arrays: what the kernel reads and writes */
typedef struct rc_p2_group {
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
} rc_p2_group;

static const long long rc_true = -1;

/* the segment of signal s holding time t, as the kernel evaluates it: the
 * interval of t over which rc_pwl_value takes the same branch and segment */
static void rc_p2_segment(const rc_pwl *s, double t, rc_p2_group *g, int j) {
  g->seg_const[j] = rc_true;
  g->seg_t0[j] = 0.0, g->seg_den[j] = 1.0, g->seg_v0[j] = 0.0, g->seg_dv[j] = 0.0;
  if (s->n == 1) {
    g->seg_a[j] = -INFINITY, g->seg_b[j] = INFINITY, g->seg_vc[j] = s->v[0];
    return;
  }
  const int n = s->n;
  const double past_t0 = nextafter(s->t[0], INFINITY); /* the first t > t[0] */
  if (t <= s->t[0]) {
    g->seg_a[j] = -INFINITY, g->seg_b[j] = past_t0, g->seg_vc[j] = s->v[0];
    return;
  }
  if (t >= s->t[n - 1]) {
    g->seg_a[j] = s->t[n - 1] > s->t[0] ? s->t[n - 1] : past_t0;
    g->seg_b[j] = INFINITY, g->seg_vc[j] = s->v[n - 1];
    return;
  }
  /* the segment rc_pwl_value's search finds for t; valid while the search
   * would find it again (t[i] <= t < t[i+1], t > t[0] for the first) */
  int lo = 0, hi = n - 1;
  while (hi - lo > 1) {
    int mid = (lo + hi) / 2;
    if (s->t[mid] <= t)
      lo = mid;
    else
      hi = mid;
  }
  const int i = lo;
  for (int k = 0; k < n - 1; k++)
    if (!(s->t[k] <= s->t[k + 1])) { /* not sorted: no segment, the step stays scalar */
      g->seg_a[j] = INFINITY, g->seg_b[j] = -INFINITY, g->seg_vc[j] = 0.0;
      return;
    }
  g->seg_const[j] = 0;
  g->seg_a[j] = i == 0 ? past_t0 : s->t[i];
  g->seg_b[j] = s->t[i + 1];
  g->seg_t0[j] = s->t[i];
  g->seg_den[j] = s->t[i + 1] - s->t[i];
  g->seg_v0[j] = s->v[i];
  g->seg_dv[j] = s->v[i + 1] - s->v[i];
  g->seg_vc[j] = 0.0;
}

/* the valve table's segment for a current magnitude I_abs, as rc_valve_pressure
 * evaluates it: the open interval (lo, hi) of magnitudes that take its branch */
static void rc_p2_valve(const rc_model *m, double I_abs, rc_p2_group *g, int j) {
  const double *tI = m->table_I, *tp = m->table_p;
  const int n = m->n_table;
  g->val_const[j] = rc_true;
  g->val_I0[j] = 0.0, g->val_p0[j] = 0.0, g->val_dp[j] = 0.0, g->val_dI[j] = 1.0;
  if (I_abs <= tI[0]) {
    g->val_lo[j] = -INFINITY, g->val_hi[j] = nextafter(tI[0], INFINITY), g->val_pc[j] = tp[0];
    return;
  }
  if (I_abs >= tI[n - 1]) {
    double lo = nextafter(tI[n - 1], -INFINITY);
    g->val_lo[j] = lo > tI[0] ? lo : tI[0], g->val_hi[j] = INFINITY, g->val_pc[j] = tp[n - 1];
    return;
  }
  int i = 0;
  while (I_abs > tI[i + 1]) i++;
  /* the search ends at i for every magnitude above tI[0..i] and at most tI[i+1] */
  double lo = tI[0];
  for (int k = 1; k <= i; k++) lo = tI[k] > lo ? tI[k] : lo;
  g->val_const[j] = 0;
  g->val_lo[j] = lo;
  g->val_hi[j] = i + 1 == n - 1 ? tI[n - 1] : nextafter(tI[i + 1], INFINITY);
  g->val_I0[j] = tI[i], g->val_p0[j] = tp[i];
  g->val_dp[j] = tp[i + 1] - tp[i], g->val_dI[j] = tI[i + 1] - tI[i];
  g->val_pc[j] = 0.0;
}

/* rc_controller.c's clamp */
static double rc_p2_clamp(double v, double lim) {
  return v > lim ? lim : (v < -lim ? -lim : v);
}

/* the state and constants both kernels read, into slot j; false when the
 * n_max timer leaves no step */
static bool rc_k_load(const rc_model *m, const rc_data *d, rc_p2_group *g, int j,
                      bool ctrl_ok) {
  const rc_plant *s = &d->plant;
  const rc_actuator *a = &d->act;
  const rc_controller *c = &d->ctrl;
  if (!ctrl_ok && d->ctrl_due <= 0) return false;
  long budget = -1;
  if (c->commanded) {
    /* the step from k runs while k + 1 - k_command < n_max */
    budget = m->n_max + d->k_command - d->step - 1;
    if (budget <= 0) return false;
  }
  g->kd[j] = (double)d->step;
  g->budget[j] = budget < 0 ? INFINITY : (double)budget;
  g->step0[j] = d->step;
  g->n_samples0[j] = c->n_samples;
  g->w_tg[j] = s->w_tg, g->p[j] = a->p, g->F[j] = d->F;
  g->x[j] = s->x, g->v[j] = s->v;
  g->q[j] = s->q, g->N[j] = 0.0, g->t_stall[j] = d->res.t_stall;
  g->im_min[j] = d->res.index_margin_min, g->dw_peak[j] = d->res.dw_peak_p4;
  g->st_open[j] = d->metrics.stall_open ? 1.0 : 0.0, g->n_stall[j] = (double)d->metrics.n_stall;
  g->t_st0[j] = d->metrics.t_stall_start;
  g->p4[j] = false;
  g->T_cone[j] = s->T_cone, g->T_cd[j] = s->T_cd;
  g->I[j] = d->I, g->I_last[j] = a->I_last, g->p_last[j] = a->p_last;
  g->ctrl_due[j] = d->ctrl_due, g->n_samples[j] = (double)c->n_samples;
  g->v_est[j] = c->v_est, g->x_m[j] = c->x_m, g->x_m_prev[j] = c->x_m_prev;
  g->dw_m[j] = c->dw_m, g->Iacc[j] = c->pi.Iacc;
  g->F_peak[j] = d->res.F_peak, g->E_f[j] = d->res.E_f, g->P_f_peak[j] = d->res.P_f_peak;
  g->t_override[j] = d->res.t_override;
  g->dt[j] = m->dt, g->i_cg[j] = m->i_cg, g->i_tg[j] = m->i_tg, g->k_cd[j] = m->k_cd;
  g->F_fric_c[j] = m->F_fric_c, g->stribeck_k[j] = m->stribeck_k;
  g->S1[j] = m->S1, g->S2[j] = m->S2, g->S21[j] = m->S2 - m->S1;
  g->mu_solid[j] = m->mu_solid, g->mu_v[j] = m->mu_v, g->mu_d[j] = m->mu_solid - m->mu_v;
  g->cone_arm[j] = m->cone_arm, g->index_k[j] = m->index_k;
  g->T_d0[j] = m->T_d0, g->c_d[j] = m->c_d, g->J_eq[j] = m->J_eq;
  g->delta_sync[j] = m->delta_sync, g->A_piston[j] = m->A_piston, g->lag[j] = m->lag;
  g->p_max[j] = m->p_max;
  g->n_ctrl[j] = m->n_ctrl, g->ctrl_dt[j] = m->ctrl_dt, g->v_alpha[j] = m->v_alpha;
  g->I_max[j] = m->I_max;
  g->lag_on[j] = m->lag < 1.0 ? rc_true : 0;
  g->no_enforce[j] = m->enforce_blocking ? 0 : rc_true;
  g->blocking_known[j] = d->metrics.blocking_known ? rc_true : 0;
  g->override_on[j] = c->state == RC_CTRL_OVERRIDE ? rc_true : 0;
  g->ctrl_ok[j] = ctrl_ok ? rc_true : 0;
  g->dead[j] = m->n_dead > 0 ? rc_true : 0;
  rc_p2_segment(&m->w_cc, g->kd[j] * m->dt, g, j);
  g->w_sl_c[j] = g->seg_vc[j] / m->i_cg;
  return true;
}

/* can lane d take P2 kernel steps from here? If so, load it into slot j */
static bool rc_p2_enter(const rc_model *m, const rc_data *d, rc_p2_group *g, int j) {
  const rc_plant *s = &d->plant;
  const rc_actuator *a = &d->act;
  const rc_controller *c = &d->ctrl;
  if (s->phase != RC_PHASE_P2 || s->gear_follows_trace) return false;
  /* the controller: SYNC once commanded, without sensor noise; a sample in any
   * other state leaves the kernel */
  bool ctrl_ok = c->state == RC_CTRL_SYNC && c->commanded && !(m->sigma_x > 0.0);
  /* dead time: only while the current stays what the line holds */
  if (m->n_dead > 0) {
    if (!(d->I == a->I_last)) return false;
    for (int i = 0; i < m->n_dead; i++)
      if (!(a->I_delay[i] == a->I_last)) return false;
  }
  double j_ramp_end = (double)c->j_state + (double)m->n_ramp;
  if (!(j_ramp_end - (double)c->j_state == (double)m->n_ramp)) ctrl_ok = false;
  if (!rc_k_load(m, d, g, j, ctrl_ok)) return false;
  /* the rail stands at x_ring in P2: one measurement (rc_measure_x, no noise) */
  double x_m = s->x;
  if (m->q_x > 0.0) x_m = m->q_x * nearbyint(x_m / m->q_x);
  g->x_m[j] = x_m;
  g->t_state[j] = c->t_state, g->t_ramp[j] = m->t_ramp;
  g->j_ramp_end[j] = j_ramp_end;
  g->I_sync0[j] = m->I_sync0, g->dI_sync[j] = m->I_sync - m->I_sync0;
  g->may_steady[j] = ctrl_ok && m->n_ctrl == 1 && m->w_cc.n == 1 ? rc_true : 0;
  /* the valve segment around the current's magnitude now (the ramp moves it
   * slowly: a new segment is a scalar step and a new entry) */
  double I = rc_p2_clamp(m->I_sync0 + (m->I_sync - m->I_sync0) * 1.0, m->I_max);
  if (!(c->n_samples - c->j_state >= m->n_ramp)) I = d->I;
  rc_p2_valve(m, I < 0.0 ? -I : I, g, j);
  return true;
}

/* can lane d take P1 kernel steps from here? If so, load it into slot j */
static bool rc_p1_enter(const rc_model *m, const rc_data *d, rc_p2_group *g, int j) {
  const rc_plant *s = &d->plant;
  const rc_controller *c = &d->ctrl;
  if (s->phase != RC_PHASE_P1 || s->gear_follows_trace || m->n_dead > 0) return false;
  /* the controller: PRESYNC once commanded, the rail measured exactly */
  bool ctrl_ok = c->state == RC_CTRL_PRESYNC && c->commanded && !(m->sigma_x > 0.0) &&
                 !(m->q_x > 0.0);
  if (!rc_k_load(m, d, g, j, ctrl_ok)) return false;
  g->btl_k[j] = m->btl_k, g->btl_dL0[j] = m->btl_dL0, g->y_max[j] = m->y_max;
  g->x_ring[j] = m->x_ring, g->c_visc[j] = m->c_visc, g->M[j] = m->M;
  g->F_c1[j] = m->F_fric_c + m->F_slr, g->h0[j] = m->h0, g->h_d[j] = m->h0 - m->h_min;
  g->hyd_k[j] = m->hyd_k, g->e0[j] = m->x_ring + m->dx1;
  g->Kp[j] = m->presync_Kp, g->Ki[j] = m->presync_Ki;
  rc_p2_valve(m, d->I < 0.0 ? -d->I : d->I, g, j);
  return true;
}

/* can lane d take P3 kernel steps from here (closed contact, the ring turning
 * the gear, a constant w_cc)? If so, load it into slot j */
static bool rc_p3_enter(const rc_model *m, const rc_data *d, rc_p2_group *g, int j) {
  const rc_plant *s = &d->plant;
  const rc_controller *c = &d->ctrl;
  if (s->phase != RC_PHASE_P3 || !s->contact || !m->ring_turns_gear || m->w_cc.n != 1 ||
      m->n_dead > 0)
    return false;
  /* the controller: UNBLOCK once commanded, the rail measured exactly, the
   * fly_desync check done or not asked for */
  bool ctrl_ok = c->state == RC_CTRL_UNBLOCK && c->commanded && !(m->sigma_x > 0.0) &&
                 !(m->q_x > 0.0) && (!m->fly_desync || c->abort_checked);
  if (!rc_k_load(m, d, g, j, ctrl_ok)) return false;
  g->c_visc[j] = m->c_visc, g->M[j] = m->M, g->x_gear[j] = m->x_gear;
  g->e0[j] = m->x_gear + m->dx3;
  g->Kp[j] = m->unblock_Kp, g->Ki[j] = m->unblock_Ki;
  /* the body of rc_p3_forces and the constants of rc_chamfer_step */
  const double J = m->J_eq + m->J_ring;
  g->J_b[j] = J;
  g->tan_beta[j] = m->tan_beta, g->c1[j] = m->c1, g->c2[j] = m->c2, g->R_sl[j] = m->R_sl;
  double A = m->R_sl * m->R_sl * m->c1 / J, B = m->tan_beta * m->c2 / m->M;
  g->AB[j] = A + B;
  g->d_c[j] = s->d;
  g->x_start[j] = s->x_start, g->s_req[j] = s->s_req;
  g->T_cone[j] = 0.0; /* no cone torque in P3 */
  rc_p2_valve(m, d->I < 0.0 ? -d->I : d->I, g, j);
  return true;
}

/* can lane d take P4 kernel steps from here (indexing in closed contact, or
 * sliding in once aligned; no residual cone torque, a constant w_cc)? If so,
 * load it into slot j */
static bool rc_p4_enter(const rc_model *m, const rc_data *d, rc_p2_group *g, int j) {
  const rc_plant *s = &d->plant;
  const rc_controller *c = &d->ctrl;
  if (s->phase != RC_PHASE_P4 || !(s->aligned || s->contact) || m->F_res > 0.0 ||
      m->w_cc.n != 1 || m->n_dead > 0 || (!s->aligned && !d->metrics.index_known))
    return false;
  /* the controller: INDEX once commanded, the rail measured exactly */
  bool ctrl_ok = c->state == RC_CTRL_INDEX && c->commanded && !(m->sigma_x > 0.0) &&
                 !(m->q_x > 0.0);
  if (!rc_k_load(m, d, g, j, ctrl_ok)) return false;
  g->p4[j] = true;
  g->c_visc[j] = m->c_visc, g->M[j] = m->M, g->x_in[j] = m->x_in, g->v_trig[j] = m->v_trig;
  g->n_block[j] = (double)m->n_block;
  g->e0[j] = m->x_in + m->dx4;
  g->Kp[j] = m->index_Kp, g->Ki[j] = m->index_Ki;
  g->J_b[j] = m->J_eq;
  g->tan_beta[j] = m->tan_beta, g->c1[j] = m->c1, g->c2[j] = m->c2, g->R_sl[j] = m->R_sl;
  double A = m->R_sl * m->R_sl * m->c1 / m->J_eq, B = m->tan_beta * m->c2 / m->M;
  g->AB[j] = A + B;
  g->d_c[j] = s->d;
  g->x_start[j] = s->x_start, g->s_req[j] = s->s_req;
  g->aligned[j] = s->aligned ? rc_true : 0;
  g->T_cone[j] = 0.0; /* no cone torque in P4 */
  rc_p2_valve(m, d->I < 0.0 ? -d->I : d->I, g, j);
  return true;
}

/* is lane d, in P2, past the current ramp and at the fixed point of its
 * actuator: every step a controller sample (ctrl_dt = dt), the ramp done, the
 * current what the line holds, the pressure not moving, the rail measurement
 * what the last sample saw, a constant w_cc? Then its P2 steps change only the
 * gear speed, the speed filter and the friction records (rc_p2s_run) */
static bool rc_p2_steady(const rc_model *m, const rc_data *d) {
  const rc_plant *s = &d->plant;
  const rc_actuator *a = &d->act;
  const rc_controller *c = &d->ctrl;
  if (s->phase != RC_PHASE_P2 || s->gear_follows_trace || m->w_cc.n != 1) return false;
  if (!(c->state == RC_CTRL_SYNC && c->commanded && !(m->sigma_x > 0.0))) return false;
  if (m->n_ctrl != 1 || d->ctrl_due != 0) return false;
  const double j_ramp_end = (double)c->j_state + (double)m->n_ramp;
  if (!(j_ramp_end - (double)c->j_state == (double)m->n_ramp)) return false;
  if (!((double)c->n_samples >= j_ramp_end)) return false;
  /* the current of every sample from here (rc_p2_step with the ramp done) */
  const double I_u = rc_p2_clamp(m->I_sync0 + (m->I_sync - m->I_sync0) * 1.0, m->I_max);
  if (!(I_u == a->I_last)) return false;
  if (m->n_dead > 0) {
    if (!(d->I == a->I_last)) return false;
    for (int i = 0; i < m->n_dead; i++)
      if (!(a->I_delay[i] == a->I_last)) return false;
  }
  /* the pressure of every step from here */
  const double p1 = m->lag < 1.0 ? a->p + (a->p_last - a->p) * m->lag : a->p_last;
  if (m->lag < 1.0 && memcmp(&p1, &a->p, sizeof p1) != 0) return false;
  const double F1 = p1 * m->A_piston;
  if (!(F1 - F1 == 0.0) || F1 < 0.0) return false;
  if (F1 > 0.0 && !d->metrics.blocking_known) return false;
  /* the rail measurement (rc_p2_enter's) is the last sample's */
  double x_m = s->x;
  if (m->q_x > 0.0) x_m = m->q_x * nearbyint(x_m / m->q_x);
  return memcmp(&x_m, &c->x_m_prev, sizeof x_m) == 0;
}

/* lane d leaves the kernel: its state back into its rc_data */
static void rc_p2_leave(const rc_model *m, rc_data *d, const rc_p2_group *g, int j) {
  long n = (long)g->kd[j] - g->step0[j]; /* kernel steps taken */
  if (n == 0) return;
  rc_plant *s = &d->plant;
  rc_actuator *a = &d->act;
  rc_controller *c = &d->ctrl;
  d->step += n;
  d->ctrl_due = (int)g->ctrl_due[j];
  long n_samples = (long)g->n_samples[j];
  if (n_samples > g->n_samples0[j]) {
    c->n_samples = n_samples;
    c->j = n_samples - 1;
    c->x_m = g->x_m[j];
    c->x_m_prev = g->x_m_prev[j];
    c->v_est = g->v_est[j];
    c->dw_m = g->dw_m[j];
    c->dw_prev = g->dw_m[j];
    c->I = g->I[j];
    c->pi.Iacc = g->Iacc[j];
    if (g->p4[j]) c->trig_on = false; /* every INDEX sample of the kernel was above v_trig */
  }
  d->I = g->I[j];
  if (m->n_dead > 0) a->head = (int)((a->head + n) % m->n_dead);
  a->I_last = g->I_last[j];
  a->p_last = g->p_last[j];
  a->p = g->p[j];
  d->F = g->F[j];
  s->w_tg = g->w_tg[j];
  s->x = g->x[j];
  s->v = g->v[j];
  s->T_cone = g->T_cone[j];
  s->T_cd = g->T_cd[j];
  s->q = g->q[j];
  s->N = g->N[j];
  s->t_event = (double)(d->step - 1) * m->dt + m->dt;
  d->res.F_peak = g->F_peak[j];
  d->res.E_f = g->E_f[j];
  d->res.P_f_peak = g->P_f_peak[j];
  d->res.t_override = g->t_override[j];
  d->res.t_stall = g->t_stall[j];
  d->res.index_margin_min = g->im_min[j];
  d->res.dw_peak_p4 = g->dw_peak[j];
  d->metrics.stall_open = g->st_open[j] != 0.0;
  d->metrics.n_stall = (long)g->n_stall[j];
  d->metrics.t_stall_start = g->t_st0[j];
}

#if RC_LANES_VECTOR
/* the vector helpers below always inline: their vector return never crosses a
 * call, whatever the target's vector ABI */
#pragma GCC diagnostic ignored "-Wpsabi"

typedef double rc_vd __attribute__((vector_size(RC_VW * sizeof(double))));
typedef long long rc_vm __attribute__((vector_size(RC_VW * sizeof(double))));

#define RC_AI_ static inline __attribute__((always_inline))
RC_AI_ rc_vd rc_ld(const double *p) {
  rc_vd v;
  memcpy(&v, p, sizeof v);
  return v;
}
RC_AI_ rc_vm rc_ldm(const long long *p) {
  rc_vm v;
  memcpy(&v, p, sizeof v);
  return v;
}
/* store the active lanes of v; the others belong to the other kernel */
#define rc_st(p, v) rc_st_((p), (v), act) /* act: the active lanes in scope */
RC_AI_ rc_vd rc_sel(rc_vm m, rc_vd a, rc_vd b);
RC_AI_ void rc_st_(double *p, rc_vd v, rc_vm act) {
  v = rc_sel(act, v, rc_ld(p));
  memcpy(p, &v, sizeof v);
}
/* m ? a : b, lane by lane */
RC_AI_ rc_vd rc_sel(rc_vm m, rc_vd a, rc_vd b) {
  return (rc_vd)((m & (rc_vm)a) | (~m & (rc_vm)b));
}
/* fabs: the sign bit cleared */
RC_AI_ rc_vd rc_vabs(rc_vd a) { return (rc_vd)((rc_vm)a & 0x7fffffffffffffffLL); }
/* rc_sgn: 1, -1 or 0 (NaN included) */
RC_AI_ rc_vd rc_vsgn(rc_vd v, rc_vd one, rc_vd zero) {
  return rc_sel(v > zero, one, rc_sel(v < zero, -one, zero));
}
/* the lane helpers below are written out for the 4 lanes, without a loop or a
 * branch: they inline at dozens of sites, and a loop there is a branch per site */
_Static_assert(RC_VW == 4, "the lane helpers are written out for 4 lanes");
RC_AI_ bool rc_any(rc_vm m) { return ((m[0] | m[1]) | (m[2] | m[3])) != 0; }

/* rc_actuator_step's table lookup on the lanes whose current changed: the
 * signed valve pressure (p_last); a magnitude off the lane's segment fails */
RC_AI_ rc_vd rc_valve(const rc_p2_group *restrict g, rc_vm act, rc_vm change, rc_vd I1,
                      rc_vd p_last, rc_vd zero, rc_vm *fail) {
  if (!rc_any(change & act)) return p_last;
  const rc_vd I_abs = rc_sel(I1 < zero, -I1, I1);
  *fail |= change & ~((I_abs > rc_ld(g->val_lo)) & (I_abs < rc_ld(g->val_hi)));
  rc_vd p_abs = rc_ld(g->val_p0) + (I_abs - rc_ld(g->val_I0)) * rc_ld(g->val_dp) / rc_ld(g->val_dI);
  p_abs = rc_sel(rc_ldm(g->val_const), rc_ld(g->val_pc), p_abs);
  const rc_vd p_max = rc_ld(g->p_max);
  p_abs = rc_sel(p_abs < p_max, p_abs, p_max);
  return rc_sel(change, rc_sel(I1 < zero, -p_abs, rc_sel(I1 > zero, p_abs, zero)), p_last);
}

/* copysign(a, b) */
RC_AI_ rc_vd rc_vcopysign(rc_vd a, rc_vd b) {
  const long long sign = (long long)0x8000000000000000ULL;
  return (rc_vd)(((rc_vm)a & ~sign) | ((rc_vm)b & sign));
}

/* rc_coulomb_v, every branch computed and selected */
RC_AI_ rc_vd rc_vcoulomb(rc_vd v, rc_vd F_drive, rc_vd Fc, rc_vd M, rc_vd dt, rc_vd zero) {
  const rc_vm held = rc_vabs(F_drive) <= Fc;
  const rc_vd from_rest = rc_sel(held, zero, (F_drive - rc_vcopysign(Fc, F_drive)) / M * dt);
  const rc_vd v_new = v + (F_drive - rc_vcopysign(Fc, v)) / M * dt;
  const rc_vd v_free = v + F_drive / M * dt;
  const rc_vm pos = v > zero, neg = v < zero;
  const rc_vm crossed = (Fc > zero) & ((pos & (v_new < zero)) | (neg & (v_new > zero)));
  const rc_vm reversed = (pos & (v_free >= zero)) | (neg & (v_free <= zero));
  const rc_vd moving = rc_sel(crossed & (reversed | held), zero, v_new);
  return rc_sel(v == zero, from_rest, moving);
}

/* rc_mu_cone */
RC_AI_ rc_vd rc_vmu(const rc_p2_group *restrict g, rc_vd dw_abs, rc_vd F_ax, rc_vd zero) {
  const rc_vd S = rc_ld(g->stribeck_k) * dw_abs / F_ax;
  const rc_vd mu_solid = rc_ld(g->mu_solid), mu_v = rc_ld(g->mu_v);
  rc_vd mu = mu_solid + rc_ld(g->mu_d) * (rc_ld(g->S1) - S) / rc_ld(g->S21);
  mu = rc_sel(S >= rc_ld(g->S2), mu_v, mu);
  mu = rc_sel(S <= rc_ld(g->S1), mu_solid, mu);
  return rc_sel(F_ax <= zero, mu_v, mu);
}

/* rc_other_drag */
RC_AI_ rc_vd rc_vdrag(const rc_p2_group *restrict g, rc_vd w_tg, rc_vd one, rc_vd zero) {
  return rc_sel(w_tg == zero, zero,
                -rc_vsgn(w_tg, one, zero) * (rc_ld(g->T_d0) + rc_ld(g->c_d) * rc_vabs(w_tg)));
}

/* the P2 kernel's state in registers */
typedef struct rc_p2_regs {
  rc_vd kd, budget, w_tg, p, F, T_cone, T_cd, I, I_last, p_last;
  rc_vd ctrl_due, n_samples, v_est, x_m_prev, dw_m, F_peak, E_f, P_f_peak, t_ov;
} rc_p2_regs;

RC_AI_ rc_vm rc_active(unsigned active) {
  /* bit j of active -> all ones (rc_true) or 0 in lane j */
  rc_vm act = {-(long long)(active & 1u), -(long long)((active >> 1) & 1u),
               -(long long)((active >> 2) & 1u), -(long long)((active >> 3) & 1u)};
  return act;
}

RC_AI_ unsigned rc_bits(rc_vm fail) {
  /* a lane's mask is all ones or 0: its lowest bit says which */
  return ((unsigned)(fail[0] & 1) | (unsigned)(fail[1] & 1) << 1) |
         ((unsigned)(fail[2] & 1) << 2 | (unsigned)(fail[3] & 1) << 3);
}

RC_AI_ void rc_p2_load(const rc_p2_group *restrict g, rc_p2_regs *r) {
  r->kd = rc_ld(g->kd), r->budget = rc_ld(g->budget), r->w_tg = rc_ld(g->w_tg);
  r->p = rc_ld(g->p), r->F = rc_ld(g->F), r->T_cone = rc_ld(g->T_cone);
  r->T_cd = rc_ld(g->T_cd), r->I = rc_ld(g->I), r->I_last = rc_ld(g->I_last);
  r->p_last = rc_ld(g->p_last), r->ctrl_due = rc_ld(g->ctrl_due);
  r->n_samples = rc_ld(g->n_samples), r->v_est = rc_ld(g->v_est);
  r->x_m_prev = rc_ld(g->x_m_prev), r->dw_m = rc_ld(g->dw_m), r->F_peak = rc_ld(g->F_peak);
  r->E_f = rc_ld(g->E_f), r->P_f_peak = rc_ld(g->P_f_peak), r->t_ov = rc_ld(g->t_override);
}

RC_AI_ void rc_p2_store(rc_p2_group *restrict g, const rc_p2_regs *r, rc_vm act) {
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
RC_AI_ rc_vm rc_p2_step(const rc_p2_group *restrict g, rc_vm act, bool const_w,
                        const rc_p2_regs *r, rc_p2_regs *n) {
  const rc_vd zero = {0.0}, one = zero + 1.0, half = zero + 0.5;
  const rc_vd w_tg = r->w_tg, p = r->p;
  const rc_vd dt = rc_ld(g->dt);
  const rc_vd t = r->kd * dt;
  /* signals: w_cc (rc_pwl_value on the lane's segment); a constant one (every
   * lane's, the common case) with its w_sl from the entry */
  rc_vd w_cc, w_sl;
  if (const_w) {
    w_cc = rc_ld(g->seg_vc), w_sl = rc_ld(g->w_sl_c);
  } else {
    w_cc = rc_ld(g->seg_v0) + (t - rc_ld(g->seg_t0)) / rc_ld(g->seg_den) * rc_ld(g->seg_dv);
    w_cc = rc_sel(rc_ldm(g->seg_const), rc_ld(g->seg_vc), w_cc);
    w_sl = w_cc / rc_ld(g->i_cg);
  }
  rc_vm fail = (r->budget <= zero) | ~((t >= rc_ld(g->seg_a)) & (t < rc_ld(g->seg_b)));
  const rc_vd i_tg = rc_ld(g->i_tg);

  /* sense + control (SYNC) on the lanes whose sample is due */
  const rc_vm due = r->ctrl_due == zero;
  fail |= due & ~rc_ldm(g->ctrl_ok);
  n->ctrl_due = rc_sel(due, rc_ld(g->n_ctrl), r->ctrl_due) - one;
  const rc_vd x_m = rc_ld(g->x_m);
  const rc_vd v_est1 =
      r->v_est + rc_ld(g->v_alpha) * ((x_m - r->x_m_prev) / rc_ld(g->ctrl_dt) - r->v_est);
  const rc_vd dw_m1 = w_sl - w_tg * i_tg / i_tg;
  fail |= due & (rc_vabs(dw_m1) <= rc_ld(g->delta_sync)); /* SYNC -> UNBLOCK */
  /* the ramp, while some lane is on it */
  const rc_vm ramp_done = r->n_samples >= rc_ld(g->j_ramp_end);
  rc_vd f = one;
  if (rc_any(~ramp_done & act)) {
    f = (t - rc_ld(g->t_state)) / rc_ld(g->t_ramp);
    f = rc_sel(ramp_done, one, f);
    f = rc_sel(f > one, one, f);
  }
  const rc_vd I_max = rc_ld(g->I_max);
  rc_vd I_u = rc_ld(g->I_sync0) + rc_ld(g->dI_sync) * f;
  I_u = rc_sel(I_u > I_max, I_max, rc_sel(I_u < -I_max, -I_max, I_u));
  const rc_vd I1 = rc_sel(due, I_u, r->I);

  /* actuate: the valve table when the current changed, then the lag */
  const rc_vm change = I1 != r->I_last;
  fail |= rc_ldm(g->dead) & change;
  const rc_vd p_last1 = rc_valve(g, act, change, I1, r->p_last, zero, &fail);
  const rc_vd p1 = rc_sel(rc_ldm(g->lag_on), p + (p_last1 - p) * rc_ld(g->lag), p_last1);
  const rc_vd F1 = p1 * rc_ld(g->A_piston);
  /* past the ramp, with the current held and the pressure at its fixed point
   * (bit for bit) and the last sample's rail measurement: the lane takes this
   * step as a scalar step and leaves for the steady kernel (rc_p2_steady) */
  const rc_vm lag_on = rc_ldm(g->lag_on);
  const rc_vm p_held = ~lag_on | ((rc_vm)p1 == (rc_vm)p);
  fail |= rc_ldm(g->may_steady) & due & ramp_done & ~change & p_held &
          ((rc_vm)x_m == (rc_vm)r->x_m_prev);

  /* plant: clutch drag, mode (a negative force returns: scalar) */
  const rc_vd T_cd1 = rc_ld(g->k_cd) * (w_cc - w_tg * i_tg) * i_tg;
  fail |= F1 < zero;
  /* P2: cone torque from the Stribeck friction (rc_mu_cone) */
  const rc_vd F_fc = F1 - rc_ld(g->F_fric_c);
  const rc_vd F_ax = rc_sel(F_fc > zero, F_fc, zero);
  const rc_vd dw0 = w_sl - w_tg;
  const rc_vd T_c = rc_vmu(g, rc_vabs(dw0), F_ax, zero) * F_ax * rc_ld(g->cone_arm);
  const rc_vd T_I = F1 * rc_ld(g->index_k);
  const rc_vm pushing = F1 > zero;
  fail |= (pushing & ~rc_ldm(g->blocking_known)) |
          (rc_ldm(g->no_enforce) & pushing & (T_I > T_c));
  const rc_vd T_cone1 = rc_vsgn(dw0, one, zero) * T_c;
  const rc_vd T_d = rc_vdrag(g, w_tg, one, zero);
  const rc_vd w_tg1 = w_tg + (T_cone1 + T_cd1 + T_d) / rc_ld(g->J_eq) * dt;
  const rc_vd dw1 = w_sl - w_tg1;
  /* transitions: synchronized (scalar) */
  fail |= ((dw0 > zero) & (dw1 < zero)) | ((dw0 < zero) & (dw1 > zero));
  fail |= rc_vabs(dw1) <= rc_ld(g->delta_sync);
  /* terminal: a non-finite state (scalar) */
  fail |= ~(((F1 - F1) + (w_tg1 - w_tg1)) == zero);

  /* metrics: friction work and power, force peak, time in OVERRIDE */
  const rc_vd P0 = rc_vabs(T_c * dw0), P1 = rc_vabs(T_c * dw1);
  n->E_f = r->E_f + half * (P0 + P1) * dt;
  rc_vd P_f_peak = rc_sel(P0 > r->P_f_peak, P0, r->P_f_peak);
  n->P_f_peak = rc_sel(P1 > P_f_peak, P1, P_f_peak);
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
  n->w_tg = w_tg1, n->p = p1, n->F = F1, n->T_cone = T_cone1, n->T_cd = T_cd1;
  n->kd = r->kd + one;
  n->budget = r->budget - one;
  return fail & act;
}

/* run P2 kernel steps on the lanes of `active` (bit j: lane j) until one of
 * them cannot take the next step; returns those lanes (the step is not taken) */
RC_KERNEL_CLONES
static unsigned rc_p2_run(rc_p2_group *restrict g, unsigned active) {
  const rc_vm act = rc_active(active);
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
static void rc_p2_run2(rc_p2_group *restrict g0, rc_p2_group *restrict g1, unsigned active0,
                       unsigned active1, unsigned *out) {
  const rc_vm act0 = rc_active(active0), act1 = rc_active(active1);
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
  rc_vd q, F_ax, T_I, ff, I_u, p1, F1, aF;
  rc_vm chk; /* pushing without the blocking enforced: T_I > T_c leaves */
} rc_p2s_const;

/* what moves, per group */
typedef struct rc_p2s_regs {
  rc_vd w_tg, v_est, dw_m, T_cone, T_cd, E_f, P_f_peak;
} rc_p2s_regs;

RC_AI_ void rc_p2s_init(const rc_p2_group *restrict g, rc_p2s_const *c, rc_p2s_regs *r) {
  const rc_vd zero = {0.0}, one = zero + 1.0;
  const rc_vd I_max = rc_ld(g->I_max);
  rc_vd I_u = rc_ld(g->I_sync0) + rc_ld(g->dI_sync) * one;
  c->I_u = rc_sel(I_u > I_max, I_max, rc_sel(I_u < -I_max, -I_max, I_u));
  const rc_vd p = rc_ld(g->p), p_last = rc_ld(g->p_last);
  c->p1 = rc_sel(rc_ldm(g->lag_on), p + (p_last - p) * rc_ld(g->lag), p_last);
  c->F1 = c->p1 * rc_ld(g->A_piston);
  const rc_vd F_fc = c->F1 - rc_ld(g->F_fric_c);
  c->F_ax = rc_sel(F_fc > zero, F_fc, zero);
  c->T_I = c->F1 * rc_ld(g->index_k);
  c->chk = rc_ldm(g->no_enforce) & (c->F1 > zero);
  c->ff = c->F1 - c->F1;
  c->q = (rc_ld(g->x_m) - rc_ld(g->x_m_prev)) / rc_ld(g->ctrl_dt);
  c->aF = rc_vabs(c->F1);
  r->w_tg = rc_ld(g->w_tg), r->v_est = rc_ld(g->v_est), r->dw_m = rc_ld(g->dw_m);
  r->T_cone = rc_ld(g->T_cone), r->T_cd = rc_ld(g->T_cd), r->E_f = rc_ld(g->E_f);
  r->P_f_peak = rc_ld(g->P_f_peak);
}

/* one steady step of every lane of g from r into n; the lanes that cannot
 * take it (rc_p2_step's tests that can still fire) */
RC_AI_ rc_vm rc_p2s_step(const rc_p2_group *restrict g, const rc_p2s_const *c,
                         const rc_p2s_regs *r, rc_p2s_regs *n) {
  const rc_vd zero = {0.0}, one = zero + 1.0, half = zero + 0.5;
  const rc_vd w_tg = r->w_tg, dt = rc_ld(g->dt), i_tg = rc_ld(g->i_tg);
  const rc_vd w_cc = rc_ld(g->seg_vc), w_sl = rc_ld(g->w_sl_c);
  const rc_vd delta_sync = rc_ld(g->delta_sync);
  /* sense + control (SYNC, every step) */
  n->v_est = r->v_est + rc_ld(g->v_alpha) * (c->q - r->v_est);
  const rc_vd dw_m1 = w_sl - w_tg * i_tg / i_tg;
  rc_vm fail = rc_vabs(dw_m1) <= delta_sync;
  n->dw_m = dw_m1;
  /* plant: clutch drag, cone torque, other drag, the Euler step */
  const rc_vd T_cd1 = rc_ld(g->k_cd) * (w_cc - w_tg * i_tg) * i_tg;
  const rc_vd dw0 = w_sl - w_tg;
  const rc_vd T_c = rc_vmu(g, rc_vabs(dw0), c->F_ax, zero) * c->F_ax * rc_ld(g->cone_arm);
  fail |= c->chk & (c->T_I > T_c);
  const rc_vd T_cone1 = rc_vsgn(dw0, one, zero) * T_c;
  const rc_vd T_d = rc_vdrag(g, w_tg, one, zero);
  const rc_vd w_tg1 = w_tg + (T_cone1 + T_cd1 + T_d) / rc_ld(g->J_eq) * dt;
  const rc_vd dw1 = w_sl - w_tg1;
  fail |= ((dw0 > zero) & (dw1 < zero)) | ((dw0 < zero) & (dw1 > zero));
  fail |= rc_vabs(dw1) <= delta_sync;
  fail |= ~((c->ff + (w_tg1 - w_tg1)) == zero);
  /* metrics: friction work and power */
  const rc_vd P0 = rc_vabs(T_c * dw0), P1 = rc_vabs(T_c * dw1);
  n->E_f = r->E_f + half * (P0 + P1) * dt;
  const rc_vd P_f_peak = rc_sel(P0 > r->P_f_peak, P0, r->P_f_peak);
  n->P_f_peak = rc_sel(P1 > P_f_peak, P1, P_f_peak);
  n->w_tg = w_tg1, n->T_cone = T_cone1, n->T_cd = T_cd1;
  return fail;
}

/* group g after k steady steps, r its state then */
RC_AI_ void rc_p2s_store(rc_p2_group *restrict g, const rc_p2s_const *c, const rc_p2s_regs *r,
                         rc_vm act, long k) {
  if (k == 0) return;
  const rc_vd zero = {0.0}, one = zero + 1.0, kv = one * (double)k;
  rc_st(g->w_tg, r->w_tg), rc_st(g->v_est, r->v_est), rc_st(g->dw_m, r->dw_m);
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
static long rc_p2s_bound(rc_p2_group *const *gs, const unsigned *active, int ng) {
  double b = INFINITY;
  for (int i = 0; i < ng; i++)
    for (int j = 0; j < RC_VW; j++)
      if (active[i] >> j & 1u && gs[i]->budget[j] < b) b = gs[i]->budget[j];
  return b > (double)LONG_MAX / 2 ? LONG_MAX / 2 : (long)b;
}

/* run ng (1 to RC_P2S_CHAINS) groups of steady lanes together until a lane
 * cannot take the next step or the n_max timer needs the scalar step; out[i]
 * gets group i's lanes that leave */
#define RC_P2S_CHAINS 4
RC_AI_ void rc_p2s_loop(rc_p2_group *const *gs, const unsigned *active, unsigned *out,
                        const int ng) {
  rc_p2s_const c[RC_P2S_CHAINS];
  rc_p2s_regs r[RC_P2S_CHAINS], n[RC_P2S_CHAINS];
  rc_vm act[RC_P2S_CHAINS];
  for (int i = 0; i < ng; i++) {
    act[i] = rc_active(active[i]);
    rc_p2s_init(gs[i], &c[i], &r[i]);
  }
  const long bound = rc_p2s_bound(gs, active, ng);
  long k = 0;
  for (;;) {
    rc_vm fail[RC_P2S_CHAINS], any = {0};
    for (int i = 0; i < ng; i++) {
      fail[i] = rc_p2s_step(gs[i], &c[i], &r[i], &n[i]) & act[i];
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
static void rc_p2s_run(rc_p2_group *const *gs, const unsigned *active, unsigned *out, int ng) {
  switch (ng) {
    case 1: rc_p2s_loop(gs, active, out, 1); break;
    case 2: rc_p2s_loop(gs, active, out, 2); break;
    case 3: rc_p2s_loop(gs, active, out, 3); break;
    default: rc_p2s_loop(gs, active, out, 4); break;
  }
}

/* the P1 kernel: pre-synchronization with the PRESYNC controller (rc_pi_update),
 * the detent and self-locking (rc_p1_forces), the oil-film cone torque; same
 * contract as rc_p2_run */
RC_KERNEL_CLONES
static unsigned rc_p1_run(rc_p2_group *restrict g, unsigned active) {
  rc_vm act;
  for (int j = 0; j < RC_VW; j++) act[j] = (active >> j) & 1u ? rc_true : 0;
  const rc_vd zero = {0.0}, one = zero + 1.0, half = zero + 0.5;
  rc_vd kd = rc_ld(g->kd), budget = rc_ld(g->budget), w_tg = rc_ld(g->w_tg), p = rc_ld(g->p);
  rc_vd x = rc_ld(g->x), v = rc_ld(g->v);
  rc_vd F = rc_ld(g->F), T_cone = rc_ld(g->T_cone), T_cd = rc_ld(g->T_cd);
  rc_vd I = rc_ld(g->I), I_last = rc_ld(g->I_last), p_last = rc_ld(g->p_last);
  rc_vd ctrl_due = rc_ld(g->ctrl_due), n_samples = rc_ld(g->n_samples);
  rc_vd v_est = rc_ld(g->v_est), x_m = rc_ld(g->x_m), x_m_prev = rc_ld(g->x_m_prev);
  rc_vd dw_m = rc_ld(g->dw_m), Iacc = rc_ld(g->Iacc);
  rc_vd F_peak = rc_ld(g->F_peak), E_f = rc_ld(g->E_f), P_f_peak = rc_ld(g->P_f_peak);
  rc_vd t_ov = rc_ld(g->t_override);
  const rc_vm seg_const = rc_ldm(g->seg_const), lag_on = rc_ldm(g->lag_on);
  const rc_vm ovr = rc_ldm(g->override_on), ctrl_ok = rc_ldm(g->ctrl_ok);
  const bool const_w = !rc_any(act & ~seg_const);
  for (;;) {
    const rc_vd dt = rc_ld(g->dt);
    const rc_vd t = kd * dt;
    rc_vd w_cc, w_sl;
    if (const_w) {
      w_cc = rc_ld(g->seg_vc), w_sl = rc_ld(g->w_sl_c);
    } else {
      w_cc = rc_ld(g->seg_v0) + (t - rc_ld(g->seg_t0)) / rc_ld(g->seg_den) * rc_ld(g->seg_dv);
      w_cc = rc_sel(seg_const, rc_ld(g->seg_vc), w_cc);
      w_sl = w_cc / rc_ld(g->i_cg);
    }
    rc_vm fail = (budget <= zero) | ~((t >= rc_ld(g->seg_a)) & (t < rc_ld(g->seg_b)));
    const rc_vd i_tg = rc_ld(g->i_tg), x_ring = rc_ld(g->x_ring);

    /* sense + control (PRESYNC) on the lanes whose sample is due */
    const rc_vm due = ctrl_due == zero;
    fail |= due & ~ctrl_ok;
    const rc_vd ctrl_due1 = rc_sel(due, rc_ld(g->n_ctrl), ctrl_due) - one;
    const rc_vd ctrl_dt = rc_ld(g->ctrl_dt);
    const rc_vd v_est1 = v_est + rc_ld(g->v_alpha) * ((x - x_m_prev) / ctrl_dt - v_est);
    const rc_vd dw_m1 = w_sl - w_tg * i_tg / i_tg;
    fail |= due & (x >= x_ring); /* PRESYNC -> SYNC or UNBLOCK */
    const rc_vd e = rc_ld(g->e0) - x, Kp = rc_ld(g->Kp), Ki = rc_ld(g->Ki);
    const rc_vd I_max = rc_ld(g->I_max);
    const rc_vd Iacc_n = Iacc + e * ctrl_dt;
    rc_vd u = Kp * e + Ki * Iacc_n;
    const rc_vm wind = (rc_vabs(u) > I_max) & (((e > zero) & (u > zero)) | ((e < zero) & (u < zero)));
    u = rc_sel(wind, Kp * e + Ki * Iacc, u);
    const rc_vd Iacc1 = rc_sel(wind, Iacc, Iacc_n);
    u = rc_sel(u > I_max, I_max, rc_sel(u < -I_max, -I_max, u));
    const rc_vd I1 = rc_sel(due, u, I);

    /* actuate */
    const rc_vm change = I1 != I_last;
    const rc_vd p_last1 = rc_valve(g, act, change, I1, p_last, zero, &fail);
    const rc_vd p1 = rc_sel(lag_on, p + (p_last1 - p) * rc_ld(g->lag), p_last1);
    const rc_vd F1 = p1 * rc_ld(g->A_piston);

    /* plant */
    const rc_vd T_cd1 = rc_ld(g->k_cd) * (w_cc - w_tg * i_tg) * i_tg;
    fail |= F1 < zero;
    rc_vd xr = rc_sel(x < x_ring, x, x_ring);
    xr = rc_sel(xr < zero, zero, xr);
    const rc_vd F_btl = rc_ld(g->btl_k) * (rc_ld(g->btl_dL0) + rc_ld(g->y_max) * xr / x_ring);
    const rc_vd F_drive = F1 - F_btl - rc_ld(g->c_visc) * v;
    const rc_vd v1 = rc_vcoulomb(v, F_drive, rc_ld(g->F_c1), rc_ld(g->M), dt, zero);
    const rc_vd x1 = x + v1 * dt;
    const rc_vd dw0 = w_sl - w_tg;
    const rc_vd xh = rc_sel(x < x_ring, rc_sel(x > zero, x, zero), x_ring);
    const rc_vd h = rc_ld(g->h0) - rc_ld(g->h_d) * xh / x_ring;
    rc_vd T_hyd = rc_ld(g->hyd_k) * dw0 / h;
    const rc_vd cap = rc_vmu(g, rc_vabs(dw0), F_btl, zero) * F_btl * rc_ld(g->cone_arm);
    T_hyd = rc_sel(rc_vabs(T_hyd) > cap, rc_vcopysign(cap, T_hyd), T_hyd);
    const rc_vd w_tg1 = w_tg + (T_hyd + T_cd1 + rc_vdrag(g, w_tg, one, zero)) / rc_ld(g->J_eq) * dt;
    const rc_vd dw1 = w_sl - w_tg1;
    /* transitions: the ring reached, or back to neutral (scalar) */
    fail |= (x1 >= x_ring) | (x1 <= zero);
    fail |= ~(((x1 - x1) + (v1 - v1)) + ((w_tg1 - w_tg1) + (F1 - F1)) == zero);
    fail &= act;
    if (rc_any(fail)) {
      unsigned out = rc_bits(fail);
      rc_st(g->kd, kd), rc_st(g->budget, budget), rc_st(g->w_tg, w_tg), rc_st(g->p, p);
      rc_st(g->x, x), rc_st(g->v, v);
      rc_st(g->F, F), rc_st(g->T_cone, T_cone), rc_st(g->T_cd, T_cd);
      rc_st(g->I, I), rc_st(g->I_last, I_last), rc_st(g->p_last, p_last);
      rc_st(g->ctrl_due, ctrl_due), rc_st(g->n_samples, n_samples);
      rc_st(g->v_est, v_est), rc_st(g->x_m, x_m), rc_st(g->x_m_prev, x_m_prev);
      rc_st(g->dw_m, dw_m), rc_st(g->Iacc, Iacc);
      rc_st(g->F_peak, F_peak), rc_st(g->E_f, E_f), rc_st(g->P_f_peak, P_f_peak);
      rc_st(g->t_override, t_ov);
      return out;
    }
    /* metrics */
    const rc_vd P0 = rc_vabs(T_hyd * dw0), P1 = rc_vabs(T_hyd * dw1);
    E_f = E_f + half * (P0 + P1) * dt;
    P_f_peak = rc_sel(P0 > P_f_peak, P0, P_f_peak);
    P_f_peak = rc_sel(P1 > P_f_peak, P1, P_f_peak);
    const rc_vd aF = rc_vabs(F1);
    F_peak = rc_sel(aF > F_peak, aF, F_peak);
    t_ov = rc_sel(ovr, t_ov + dt, t_ov);
    /* commit */
    v_est = rc_sel(due, v_est1, v_est);
    x_m_prev = rc_sel(due, x, x_m_prev);
    x_m = rc_sel(due, x, x_m);
    dw_m = rc_sel(due, dw_m1, dw_m);
    Iacc = rc_sel(due, Iacc1, Iacc);
    n_samples = rc_sel(due, n_samples + one, n_samples);
    ctrl_due = ctrl_due1;
    I = I1;
    I_last = rc_sel(change, I1, I_last);
    p_last = p_last1;
    x = x1, v = v1;
    w_tg = w_tg1, p = p1, F = F1, T_cone = T_hyd, T_cd = T_cd1;
    kd = kd + one;
    budget = budget - one;
  }
}
/* the P3 kernel: ring unblocking in closed chamfer contact (rc_chamfer_step's
 * closed branch: normal force, stall, Euler step) with the UNBLOCK PI; same
 * contract as rc_p2_run */
RC_KERNEL_CLONES
static unsigned rc_p3_run(rc_p2_group *restrict g, unsigned active) {
  const rc_vm act = rc_active(active);
  const rc_vd zero = {0.0}, one = zero + 1.0;
  rc_vd kd = rc_ld(g->kd), budget = rc_ld(g->budget), w_tg = rc_ld(g->w_tg), p = rc_ld(g->p);
  rc_vd x = rc_ld(g->x), v = rc_ld(g->v), q = rc_ld(g->q), N = rc_ld(g->N);
  rc_vd F = rc_ld(g->F), T_cd = rc_ld(g->T_cd);
  rc_vd I = rc_ld(g->I), I_last = rc_ld(g->I_last), p_last = rc_ld(g->p_last);
  rc_vd ctrl_due = rc_ld(g->ctrl_due), n_samples = rc_ld(g->n_samples);
  rc_vd v_est = rc_ld(g->v_est), x_m = rc_ld(g->x_m), x_m_prev = rc_ld(g->x_m_prev);
  rc_vd dw_m = rc_ld(g->dw_m), Iacc = rc_ld(g->Iacc);
  rc_vd F_peak = rc_ld(g->F_peak), t_ov = rc_ld(g->t_override), t_st = rc_ld(g->t_stall);
  const rc_vm lag_on = rc_ldm(g->lag_on);
  const rc_vm ovr = rc_ldm(g->override_on), ctrl_ok = rc_ldm(g->ctrl_ok);
  /* a constant w_cc: its slope, rc_pwl_slope's 0, over i_cg */
  const rc_vd w_cc = rc_ld(g->seg_vc), w_sl = rc_ld(g->w_sl_c), dw_sl = zero / rc_ld(g->i_cg);
  for (;;) {
    const rc_vd dt = rc_ld(g->dt);
    const rc_vd t = kd * dt;
    rc_vm fail = (budget <= zero) | ~((t >= rc_ld(g->seg_a)) & (t < rc_ld(g->seg_b)));
    const rc_vd i_tg = rc_ld(g->i_tg);

    /* sense + control (UNBLOCK) on the lanes whose sample is due */
    const rc_vm due = ctrl_due == zero;
    fail |= due & ~ctrl_ok;
    const rc_vd ctrl_due1 = rc_sel(due, rc_ld(g->n_ctrl), ctrl_due) - one;
    const rc_vd ctrl_dt = rc_ld(g->ctrl_dt);
    const rc_vd v_est1 = v_est + rc_ld(g->v_alpha) * ((x - x_m_prev) / ctrl_dt - v_est);
    const rc_vd dw_m1 = w_sl - w_tg * i_tg / i_tg;
    fail |= due & (x >= rc_ld(g->x_gear)); /* UNBLOCK -> INDEX */
    const rc_vd e = rc_ld(g->e0) - x, Kp = rc_ld(g->Kp), Ki = rc_ld(g->Ki);
    const rc_vd I_max = rc_ld(g->I_max);
    const rc_vd Iacc_n = Iacc + e * ctrl_dt;
    rc_vd u = Kp * e + Ki * Iacc_n;
    const rc_vm wind = (rc_vabs(u) > I_max) & (((e > zero) & (u > zero)) | ((e < zero) & (u < zero)));
    u = rc_sel(wind, Kp * e + Ki * Iacc, u);
    const rc_vd Iacc1 = rc_sel(wind, Iacc, Iacc_n);
    u = rc_sel(u > I_max, I_max, rc_sel(u < -I_max, -I_max, u));
    const rc_vd I1 = rc_sel(due, u, I);

    /* actuate */
    const rc_vm change = I1 != I_last;
    const rc_vd p_last1 = rc_valve(g, act, change, I1, p_last, zero, &fail);
    const rc_vd p1 = rc_sel(lag_on, p + (p_last1 - p) * rc_ld(g->lag), p_last1);
    const rc_vd F1 = p1 * rc_ld(g->A_piston);

    /* plant */
    const rc_vd T_cd1 = rc_ld(g->k_cd) * (w_cc - w_tg * i_tg) * i_tg;
    fail |= F1 < zero;
    const rc_vd T_ext = T_cd1 + rc_vdrag(g, w_tg, one, zero);
    const rc_vd J = rc_ld(g->J_b), M = rc_ld(g->M), tan_beta = rc_ld(g->tan_beta);
    const rc_vd R_sl = rc_ld(g->R_sl), c2 = rc_ld(g->c2), d = rc_ld(g->d_c);
    /* rc_net_drive */
    const rc_vd Fc = rc_ld(g->F_fric_c);
    const rc_vd F_rest = rc_sel(F1 > Fc, F1 - Fc, rc_sel(F1 < -Fc, F1 + Fc, zero));
    const rc_vd F_move = F1 - Fc * rc_vsgn(v, one, zero) - rc_ld(g->c_visc) * v;
    const rc_vd Fn = rc_sel(v != zero, F_move, F_rest);
    /* closed contact: the normal force of the rigid constraint */
    const rc_vd N1 =
        (tan_beta * Fn / M - R_sl * d * T_ext / J + R_sl * d * dw_sl) / rc_ld(g->AB);
    fail |= ~(N1 > zero); /* the contact opens: scalar */
    const rc_vd a = (Fn - N1 * c2) / M;
    const rc_vm stall = (v <= zero) & (a <= zero);
    rc_vd v_new = v + a * dt;
    const rc_vm stop = v_new < zero; /* stops in the step: body at w_sl */
    v_new = rc_sel(stop, zero, v_new);
    const rc_vd w_move = w_tg + (d * N1 * rc_ld(g->c1) * R_sl + T_ext) / J * dt;
    const rc_vd v1 = rc_sel(stall, zero, v_new);
    const rc_vd w_tg1 = rc_sel(stall | stop, w_sl, w_move);
    const rc_vd x_move = x + v1 * dt;
    const rc_vd x1 = rc_sel(stall, x, x_move);
    const rc_vd q1 = rc_sel(stall, q, (x_move - rc_ld(g->x_start)) * tan_beta);
    /* transitions: the ring turned free (scalar) */
    fail |= q1 >= rc_ld(g->s_req);
    fail |= ~(((x1 - x1) + (v1 - v1)) + ((w_tg1 - w_tg1) + (q1 - q1)) + (F1 - F1) == zero);
    fail &= act;
    if (rc_any(fail)) {
      rc_st(g->kd, kd), rc_st(g->budget, budget), rc_st(g->w_tg, w_tg), rc_st(g->p, p);
      rc_st(g->x, x), rc_st(g->v, v), rc_st(g->q, q), rc_st(g->N, N);
      rc_st(g->F, F), rc_st(g->T_cd, T_cd);
      rc_st(g->I, I), rc_st(g->I_last, I_last), rc_st(g->p_last, p_last);
      rc_st(g->ctrl_due, ctrl_due), rc_st(g->n_samples, n_samples);
      rc_st(g->v_est, v_est), rc_st(g->x_m, x_m), rc_st(g->x_m_prev, x_m_prev);
      rc_st(g->dw_m, dw_m), rc_st(g->Iacc, Iacc);
      rc_st(g->F_peak, F_peak), rc_st(g->t_override, t_ov), rc_st(g->t_stall, t_st);
      return rc_bits(fail);
    }
    /* metrics: force peak, time in OVERRIDE, stalled time */
    const rc_vd aF = rc_vabs(F1);
    F_peak = rc_sel(aF > F_peak, aF, F_peak);
    t_ov = rc_sel(ovr, t_ov + dt, t_ov);
    t_st = rc_sel(stall, t_st + dt, t_st);
    /* commit */
    v_est = rc_sel(due, v_est1, v_est);
    x_m_prev = rc_sel(due, x, x_m_prev);
    x_m = rc_sel(due, x, x_m);
    dw_m = rc_sel(due, dw_m1, dw_m);
    Iacc = rc_sel(due, Iacc1, Iacc);
    n_samples = rc_sel(due, n_samples + one, n_samples);
    ctrl_due = ctrl_due1;
    I = I1;
    I_last = rc_sel(change, I1, I_last);
    p_last = p_last1;
    x = x1, v = v1, q = q1, N = N1;
    w_tg = w_tg1, p = p1, F = F1, T_cd = T_cd1;
    kd = kd + one;
    budget = budget - one;
  }
}
/* the P4 kernel: indexing in closed chamfer contact (margin, slip peak, stall
 * clock) or sliding in once aligned, with the INDEX PI; same contract as
 * rc_p2_run */
RC_KERNEL_CLONES
static unsigned rc_p4_run(rc_p2_group *restrict g, unsigned active) {
  const rc_vm act = rc_active(active);
  const rc_vd zero = {0.0}, one = zero + 1.0;
  rc_vd kd = rc_ld(g->kd), budget = rc_ld(g->budget), w_tg = rc_ld(g->w_tg), p = rc_ld(g->p);
  rc_vd x = rc_ld(g->x), v = rc_ld(g->v), q = rc_ld(g->q), N = rc_ld(g->N);
  rc_vd F = rc_ld(g->F), T_cd = rc_ld(g->T_cd);
  rc_vd I = rc_ld(g->I), I_last = rc_ld(g->I_last), p_last = rc_ld(g->p_last);
  rc_vd ctrl_due = rc_ld(g->ctrl_due), n_samples = rc_ld(g->n_samples);
  rc_vd v_est = rc_ld(g->v_est), x_m = rc_ld(g->x_m), x_m_prev = rc_ld(g->x_m_prev);
  rc_vd dw_m = rc_ld(g->dw_m), Iacc = rc_ld(g->Iacc);
  rc_vd F_peak = rc_ld(g->F_peak), t_ov = rc_ld(g->t_override), t_st = rc_ld(g->t_stall);
  rc_vd im_min = rc_ld(g->im_min), dw_peak = rc_ld(g->dw_peak);
  rc_vd st_open = rc_ld(g->st_open), n_stall = rc_ld(g->n_stall), t_st0 = rc_ld(g->t_st0);
  const rc_vm lag_on = rc_ldm(g->lag_on), aligned = rc_ldm(g->aligned);
  const rc_vm ovr = rc_ldm(g->override_on), ctrl_ok = rc_ldm(g->ctrl_ok);
  const rc_vd w_cc = rc_ld(g->seg_vc), w_sl = rc_ld(g->w_sl_c), dw_sl = zero / rc_ld(g->i_cg);
  for (;;) {
    const rc_vd dt = rc_ld(g->dt);
    const rc_vd t = kd * dt;
    rc_vm fail = (budget <= zero) | ~((t >= rc_ld(g->seg_a)) & (t < rc_ld(g->seg_b)));
    const rc_vd i_tg = rc_ld(g->i_tg), x_in = rc_ld(g->x_in);

    /* sense + control (INDEX) on the lanes whose sample is due */
    const rc_vm due = ctrl_due == zero;
    fail |= due & ~ctrl_ok;
    const rc_vd ctrl_due1 = rc_sel(due, rc_ld(g->n_ctrl), ctrl_due) - one;
    const rc_vd ctrl_dt = rc_ld(g->ctrl_dt);
    const rc_vd v_est1 = v_est + rc_ld(g->v_alpha) * ((x - x_m_prev) / ctrl_dt - v_est);
    const rc_vd dw_m1 = w_sl - w_tg * i_tg / i_tg;
    /* INDEX -> ENGAGED, or the OVERRIDE trigger's clock (scalar) */
    fail |= due & ((x >= x_in) | (v_est1 <= rc_ld(g->v_trig)));
    const rc_vd e = rc_ld(g->e0) - x, Kp = rc_ld(g->Kp), Ki = rc_ld(g->Ki);
    const rc_vd I_max = rc_ld(g->I_max);
    const rc_vd Iacc_n = Iacc + e * ctrl_dt;
    rc_vd u = Kp * e + Ki * Iacc_n;
    const rc_vm wind = (rc_vabs(u) > I_max) & (((e > zero) & (u > zero)) | ((e < zero) & (u < zero)));
    u = rc_sel(wind, Kp * e + Ki * Iacc, u);
    const rc_vd Iacc1 = rc_sel(wind, Iacc, Iacc_n);
    u = rc_sel(u > I_max, I_max, rc_sel(u < -I_max, -I_max, u));
    const rc_vd I1 = rc_sel(due, u, I);

    /* actuate */
    const rc_vm change = I1 != I_last;
    const rc_vd p_last1 = rc_valve(g, act, change, I1, p_last, zero, &fail);
    const rc_vd p1 = rc_sel(lag_on, p + (p_last1 - p) * rc_ld(g->lag), p_last1);
    const rc_vd F1 = p1 * rc_ld(g->A_piston);

    /* plant */
    const rc_vd T_cd1 = rc_ld(g->k_cd) * (w_cc - w_tg * i_tg) * i_tg;
    fail |= F1 < zero;
    const rc_vd M = rc_ld(g->M), Fc = rc_ld(g->F_fric_c), c_visc = rc_ld(g->c_visc);
    /* aligned: the sleeve slides into the gaps, the gear locked to it */
    const rc_vd v_al = rc_vcoulomb(v, F1 - c_visc * v, Fc, M, dt, zero);
    const rc_vd x_al = x + v_al * dt;
    /* indexing: drags (and the residual cone's + 0.0), the margin, the contact */
    const rc_vd T_ext = T_cd1 + rc_vdrag(g, w_tg, one, zero) + zero;
    const rc_vd T_I = F1 * rc_ld(g->index_k);
    const rc_vd margin = rc_sel(T_ext != zero, T_I / rc_vabs(T_ext), zero + INFINITY);
    const rc_vd J = rc_ld(g->J_b), tan_beta = rc_ld(g->tan_beta);
    const rc_vd R_sl = rc_ld(g->R_sl), c2 = rc_ld(g->c2), d = rc_ld(g->d_c);
    const rc_vd F_rest = rc_sel(F1 > Fc, F1 - Fc, rc_sel(F1 < -Fc, F1 + Fc, zero));
    const rc_vd F_move = F1 - Fc * rc_vsgn(v, one, zero) - c_visc * v;
    const rc_vd Fn = rc_sel(v != zero, F_move, F_rest);
    const rc_vd N_c =
        (tan_beta * Fn / M - R_sl * d * T_ext / J + R_sl * d * dw_sl) / rc_ld(g->AB);
    fail |= ~aligned & ~(N_c > zero); /* the contact opens: scalar */
    const rc_vd a = (Fn - N_c * c2) / M;
    const rc_vm stall = ~aligned & (v <= zero) & (a <= zero);
    rc_vd v_new = v + a * dt;
    const rc_vm stop = v_new < zero; /* stops in the step: gear at w_sl */
    v_new = rc_sel(stop, zero, v_new);
    const rc_vd w_move = w_tg + (d * N_c * rc_ld(g->c1) * R_sl + T_ext) / J * dt;
    const rc_vd v_c = rc_sel(stall, zero, v_new);
    const rc_vd w_c = rc_sel(stall | stop, w_sl, w_move);
    const rc_vd x_move = x + v_c * dt;
    const rc_vd x_c = rc_sel(stall, x, x_move);
    const rc_vd q_c = rc_sel(stall, q, (x_move - rc_ld(g->x_start)) * tan_beta);
    const rc_vd v1 = rc_sel(aligned, v_al, v_c), x1 = rc_sel(aligned, x_al, x_c);
    const rc_vd w_tg1 = rc_sel(aligned, w_sl, w_c), q1 = rc_sel(aligned, q, q_c);
    const rc_vd N1 = rc_sel(aligned, zero, N_c);
    /* transitions: lock-in, engaged (scalar) */
    fail |= (aligned & (x1 >= x_in)) | (~aligned & (q1 >= rc_ld(g->s_req)));
    fail |= ~(((x1 - x1) + (v1 - v1)) + ((w_tg1 - w_tg1) + (q1 - q1)) + (F1 - F1) == zero);
    /* metrics of an indexing step: margin minimum, slip peak, stall clock */
    const rc_vd dw_p4 = rc_vabs(w_sl - w_tg1);
    const rc_vm open = st_open != zero;
    const rc_vd n_stall1 =
        rc_sel(stall, rc_sel(open, n_stall, zero) + one, n_stall);
    fail |= stall & (n_stall1 > rc_ld(g->n_block)); /* BLOCKOUT: scalar */
    fail &= act;
    if (rc_any(fail)) {
      rc_st(g->kd, kd), rc_st(g->budget, budget), rc_st(g->w_tg, w_tg), rc_st(g->p, p);
      rc_st(g->x, x), rc_st(g->v, v), rc_st(g->q, q), rc_st(g->N, N);
      rc_st(g->F, F), rc_st(g->T_cd, T_cd);
      rc_st(g->I, I), rc_st(g->I_last, I_last), rc_st(g->p_last, p_last);
      rc_st(g->ctrl_due, ctrl_due), rc_st(g->n_samples, n_samples);
      rc_st(g->v_est, v_est), rc_st(g->x_m, x_m), rc_st(g->x_m_prev, x_m_prev);
      rc_st(g->dw_m, dw_m), rc_st(g->Iacc, Iacc);
      rc_st(g->F_peak, F_peak), rc_st(g->t_override, t_ov), rc_st(g->t_stall, t_st);
      rc_st(g->im_min, im_min), rc_st(g->dw_peak, dw_peak);
      rc_st(g->st_open, st_open), rc_st(g->n_stall, n_stall), rc_st(g->t_st0, t_st0);
      return rc_bits(fail);
    }
    const rc_vd aF = rc_vabs(F1);
    F_peak = rc_sel(aF > F_peak, aF, F_peak);
    t_ov = rc_sel(ovr, t_ov + dt, t_ov);
    t_st = rc_sel(stall, t_st + dt, t_st);
    const rc_vm indexing = ~aligned;
    im_min = rc_sel(indexing & ~stall & (margin < im_min), margin, im_min);
    dw_peak = rc_sel(indexing & (dw_p4 > dw_peak), dw_p4, dw_peak);
    t_st0 = rc_sel(stall & ~open, t, t_st0);
    st_open = rc_sel(indexing, rc_sel(stall, one, zero), st_open);
    n_stall = n_stall1;
    /* commit */
    v_est = rc_sel(due, v_est1, v_est);
    x_m_prev = rc_sel(due, x, x_m_prev);
    x_m = rc_sel(due, x, x_m);
    dw_m = rc_sel(due, dw_m1, dw_m);
    Iacc = rc_sel(due, Iacc1, Iacc);
    n_samples = rc_sel(due, n_samples + one, n_samples);
    ctrl_due = ctrl_due1;
    I = I1;
    I_last = rc_sel(change, I1, I_last);
    p_last = p_last1;
    x = x1, v = v1, q = q1, N = N1;
    w_tg = w_tg1, p = p1, F = F1, T_cd = T_cd1;
    kd = kd + one;
    budget = budget - one;
  }
}
#else
/* no vector extensions: no lane enters a kernel (rc_lanes_run_stats checks
 * RC_LANES_VECTOR), these only keep the engine's code one */
static unsigned rc_p2_run(rc_p2_group *g, unsigned active) {
  (void)g;
  return active;
}
static unsigned rc_p1_run(rc_p2_group *g, unsigned active) {
  (void)g;
  return active;
}
static unsigned rc_p3_run(rc_p2_group *g, unsigned active) {
  (void)g;
  return active;
}
static unsigned rc_p4_run(rc_p2_group *g, unsigned active) {
  (void)g;
  return active;
}
static void rc_p2_run2(rc_p2_group *g0, rc_p2_group *g1, unsigned active0, unsigned active1,
                       unsigned *out) {
  (void)g0, (void)g1;
  out[0] = active0, out[1] = active1;
}
#define RC_P2S_CHAINS 4
static void rc_p2s_run(rc_p2_group *const *gs, const unsigned *active, unsigned *out, int ng) {
  (void)gs;
  for (int i = 0; i < ng; i++) out[i] = active[i];
}
#endif

/* ---- the engine ---- */

bool rc_lanes_vectorized(void) { return RC_LANES_VECTOR; }

long rc_lanes_run(int w, rc_data *const *d, rc_lanes_next_fn next, rc_lanes_done_fn done,
                  void *user) {
  return rc_lanes_run_stats(w, d, next, done, user, NULL);
}

/* the kernels by index: 0 P2, 1 P1, 2 P3, 3 P4 (rc_lanes_stats' order), 4 P2
 * at the actuator's fixed point */
#define RC_KERNELS 5
#define RC_K_STEADY 4

/* the kernel of a lane's phase (-1: none covers it) */
static int rc_kernel_of(const rc_model *m, const rc_data *d) {
  switch (d->plant.phase) {
    case RC_PHASE_P2: return RC_LANES_VECTOR && rc_p2_steady(m, d) ? RC_K_STEADY : 0;
    case RC_PHASE_P1: return 1;
    case RC_PHASE_P3: return 2;
    case RC_PHASE_P4: return 3;
    default: return -1;
  }
}

/* can lane d take steps of kernel k from here? If so, load it into slot j */
static bool rc_kernel_enter(int k, const rc_model *m, const rc_data *d, rc_p2_group *g, int j) {
  switch (k) {
    case 0:
    case RC_K_STEADY: return rc_p2_enter(m, d, g, j);
    case 1: return rc_p1_enter(m, d, g, j);
    case 2: return rc_p3_enter(m, d, g, j);
    default: return rc_p4_enter(m, d, g, j);
  }
}

static unsigned rc_kernel_run(int k, rc_p2_group *g, unsigned active) {
  switch (k) { /* the steady kernel: rc_flight_run */
    case 0: return rc_p2_run(g, active);
    case 1: return rc_p1_run(g, active);
    case 2: return rc_p3_run(g, active);
    default: return rc_p4_run(g, active);
  }
}

/* the lanes in flight and the kernel groups they sit in. A group holds up to
 * RC_VW lanes of one kernel (slot j of its vectors: lane lane_at[j]); a lane
 * outside every group takes scalar steps. Groups run only when full while
 * enough lanes are in flight, so the short phases share vector steps too. */
typedef struct rc_flight {
  int w;                                   /* lanes */
  int n_groups;                            /* groups in use or free */
  const rc_model *m[RC_LANES_MAX];
  rc_data *const *d;
  signed char grp[RC_LANES_MAX];           /* group of lane l, -1 outside */
  signed char slot[RC_LANES_MAX];          /* its slot there */
  signed char kind[RC_LANES_GROUPS];       /* kernel of group G, -1 free */
  unsigned act[RC_LANES_GROUPS];           /* its occupied slots, bit j */
  signed char lane_at[RC_LANES_GROUPS][RC_VW];
  long kernel_steps[RC_KERNELS];           /* lane-steps each kernel took */
  long vector_steps[RC_KERNELS];           /* its vector steps */
  rc_p2_group g[RC_LANES_GROUPS];
} rc_flight;

static int rc_count(unsigned a) { return __builtin_popcount(a); }

/* lane l leaves its group: its state back into its rc_data */
static void rc_flight_leave(rc_flight *f, int l) {
  const int G = f->grp[l], j = f->slot[l];
  rc_p2_group *g = &f->g[G];
  f->kernel_steps[f->kind[G]] += (long)g->kd[j] - g->step0[j];
  rc_p2_leave(f->m[l], f->d[l], g, j);
  f->act[G] &= ~(1u << j);
  if (!f->act[G]) f->kind[G] = -1;
  f->grp[l] = -1;
}

/* lane l (outside) into group G of kernel k, a free slot; false when the
 * kernel cannot take its next step */
static bool rc_flight_put(rc_flight *f, int l, int k, int G) {
  int j = 0;
  while (f->act[G] >> j & 1u) j++;
  if (!rc_kernel_enter(k, f->m[l], f->d[l], &f->g[G], j)) return false;
  f->kind[G] = (signed char)k;
  f->act[G] |= 1u << j;
  f->lane_at[G][j] = (signed char)l;
  f->grp[l] = (signed char)G, f->slot[l] = (signed char)j;
  return true;
}

/* the fullest group of kernel k with a free slot (-1: none) */
static int rc_flight_open(const rc_flight *f, int k, int skip) {
  int best = -1;
  for (int G = 0; G < f->n_groups; G++)
    if (G != skip && f->kind[G] == k && rc_count(f->act[G]) < RC_VW &&
        (best < 0 || rc_count(f->act[G]) > rc_count(f->act[best])))
      best = G;
  return best;
}

/* the lanes of kernel k's part-filled groups moved together: every group of k
 * full but one */
static void rc_flight_pack(rc_flight *f, int k) {
  for (;;) {
    int into = rc_flight_open(f, k, -1);
    if (into < 0) return;
    int from = -1; /* the emptiest other open group */
    for (int G = 0; G < f->n_groups; G++)
      if (G != into && f->kind[G] == k && rc_count(f->act[G]) < RC_VW &&
          (from < 0 || rc_count(f->act[G]) < rc_count(f->act[from])))
        from = G;
    if (from < 0) return;
    const int l = f->lane_at[from][__builtin_ctz(f->act[from])];
    rc_flight_leave(f, l);
    rc_flight_put(f, l, k, into); /* when it cannot enter, it steps outside */
  }
}

/* lane l (outside) into a group of its phase's kernel; false when none takes it */
static bool rc_flight_join(rc_flight *f, int l) {
  const int k = rc_kernel_of(f->m[l], f->d[l]);
  if (k < 0) return false;
  int G = rc_flight_open(f, k, -1);
  if (G < 0) {
    for (int pass = 0; pass < 2 && G < 0; pass++) {
      for (int H = 0; H < f->n_groups && G < 0; H++)
        if (f->kind[H] < 0) G = H;
      /* no free group: with every kernel's lanes packed one is free */
      for (int q = 0; q < RC_KERNELS && G < 0 && pass == 0; q++) rc_flight_pack(f, q);
    }
    if (G < 0) return false;
  }
  return rc_flight_put(f, l, k, G);
}

/* the group to run next: a full one (the short phases first), else, with lanes
 * still to come, the kernel with a vector's worth of lanes packed, else the
 * fullest group; -1 when no lane is in a group */
static int rc_flight_pick(rc_flight *f, bool draining) {
  static const int order[RC_KERNELS] = {3, 2, 1, 0, RC_K_STEADY};
  for (int o = 0; o < RC_KERNELS; o++)
    for (int G = 0; G < f->n_groups; G++)
      if (f->kind[G] == order[o] && rc_count(f->act[G]) == RC_VW) return G;
  int lanes[RC_KERNELS] = {0};
  for (int G = 0; G < f->n_groups; G++)
    if (f->kind[G] >= 0) lanes[f->kind[G]] += rc_count(f->act[G]);
  if (!draining)
    for (int o = 0; o < RC_KERNELS; o++)
      if (lanes[order[o]] >= RC_VW) {
        rc_flight_pack(f, order[o]);
        for (int G = 0; G < f->n_groups; G++)
          if (f->kind[G] == order[o] && rc_count(f->act[G]) == RC_VW) return G;
      }
  int best = -1;
  for (int G = 0; G < f->n_groups; G++)
    if (f->kind[G] >= 0 && (best < 0 || rc_count(f->act[G]) > rc_count(f->act[best]))) best = G;
  return best;
}

/* full groups of kernel k other than G, into gs[1 ..] (at most n - 1); their
 * number plus one */
static int rc_flight_more(const rc_flight *f, int k, int G, int *gs, int n) {
  int ng = 1;
  gs[0] = G;
  if (rc_count(f->act[G]) < RC_VW) return ng;
  for (int H = 0; H < f->n_groups && ng < n; H++)
    if (H != G && f->kind[H] == k && rc_count(f->act[H]) == RC_VW) gs[ng++] = H;
  return ng;
}

/* run group G (with other full groups of its kernel, for the two P2 kernels)
 * until a lane cannot take the next step; those lanes leave */
static void rc_flight_run(rc_flight *f, int G) {
  const int k = f->kind[G];
  int gi[RC_P2S_CHAINS];
  unsigned out[RC_P2S_CHAINS], act[RC_P2S_CHAINS];
  rc_p2_group *gs[RC_P2S_CHAINS];
  const int ng = k == RC_K_STEADY ? rc_flight_more(f, k, G, gi, RC_P2S_CHAINS)
                 : k == 0         ? rc_flight_more(f, k, G, gi, 2)
                                  : rc_flight_more(f, k, G, gi, 1);
  for (int i = 0; i < ng; i++) gs[i] = &f->g[gi[i]], act[i] = f->act[gi[i]];
  const double kd0 = gs[0]->kd[__builtin_ctz(act[0])];
  if (k == RC_K_STEADY)
    rc_p2s_run(gs, act, out, ng);
  else if (ng == 2)
    rc_p2_run2(gs[0], gs[1], act[0], act[1], out);
  else
    out[0] = rc_kernel_run(k, gs[0], act[0]);
  f->vector_steps[k] += ng * (long)(gs[0]->kd[__builtin_ctz(act[0])] - kd0);
  for (int i = 0; i < ng; i++)
    for (int j = 0; j < RC_VW; j++)
      if (out[i] >> j & 1u) rc_flight_leave(f, f->lane_at[gi[i]][j]);
}

long rc_lanes_run_stats(int w, rc_data *const *d, rc_lanes_next_fn next, rc_lanes_done_fn done,
                        void *user, rc_lanes_stats *stats) {
  if (w > RC_LANES_MAX) w = RC_LANES_MAX;
  if (w < 1) w = 1;
  rc_flight f_, *f = &f_;
  f->w = w;
  f->d = d;
  f->n_groups = (w + RC_VW - 1) / RC_VW + RC_KERNELS;
  if (f->n_groups > RC_LANES_GROUPS) f->n_groups = RC_LANES_GROUPS;
  memset(f->g, 0, (size_t)f->n_groups * sizeof f->g[0]); /* idle slots compute on zeros */
  for (int G = 0; G < f->n_groups; G++) f->kind[G] = -1, f->act[G] = 0;
  for (int k = 0; k < RC_KERNELS; k++) f->kernel_steps[k] = 0, f->vector_steps[k] = 0;
  uint64_t tag[RC_LANES_MAX];
  bool live[RC_LANES_MAX] = {false};
  int n_live = 0;
  bool draining = false; /* next() has run out */
  long steps = 0;
  for (int l = 0; l < w; l++) {
    f->grp[l] = -1;
    rc_inputs in;
    if (draining || !next(user, l, &f->m[l], &in, &tag[l])) {
      draining = true;
      continue;
    }
    rc_sim_reset(f->m[l], &in, d[l]);
    live[l] = true;
    n_live++;
  }
  while (n_live > 0) {
    /* the lanes outside the groups: scalar steps until the lane joins one (or
     * runs out of samples) */
    for (int l = 0; l < w; l++) {
      if (!live[l] || f->grp[l] >= 0) continue;
      for (;;) {
        if (rc_sim_step(f->m[l], d[l], NULL) != RC_OUTCOME_NONE) {
          steps += d[l]->res.steps;
          done(user, l, tag[l], d[l]);
          rc_inputs in;
          if (draining || !next(user, l, &f->m[l], &in, &tag[l])) {
            draining = true;
            live[l] = false;
            n_live--;
            break;
          }
          rc_sim_reset(f->m[l], &in, d[l]);
          continue;
        }
        if (RC_LANES_VECTOR && rc_flight_join(f, l)) break;
      }
    }
    const int G = rc_flight_pick(f, draining);
    if (G < 0) continue;
    rc_flight_run(f, G);
  }
  if (stats) {
    const long *ks = f->kernel_steps, *vs = f->vector_steps;
    *stats = (rc_lanes_stats){steps,
                              ks[0] + ks[RC_K_STEADY],
                              ks[1],
                              ks[2],
                              ks[3],
                              ks[RC_K_STEADY],
                              {vs[0] + vs[RC_K_STEADY], vs[1], vs[2], vs[3]}};
  }
  return steps;
}

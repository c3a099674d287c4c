/* rc_lanes_group.c - lane groups: which lane a kernel can take (its
 * admission test), loading its state and constants into a group slot, and
 * writing them back when it leaves. */
#include "core/rc_lanes_group.h"

#include <math.h>
#include <string.h>

#include "core/rc_phys.h"

/* the segment of signal s holding time t, as the kernel evaluates it: the
 * interval of t over which rc_pwl_value takes the same branch and segment */
static void rc_group_segment(const rc_pwl *s, double t, rc_lane_group *g, int j) {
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
  const int i = rc_pwl_segment(s, t);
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
static void rc_group_valve(const rc_model *m, double I_abs, rc_lane_group *g, int j) {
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

/* the state and constants both kernels read, into slot j; false when the
 * n_max timer leaves no step */
static bool rc_group_load(const rc_model *m, const rc_data *d, rc_lane_group *g, int j,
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
  g->n_stall_max[j] = (double)d->metrics.n_stall_max;
  g->p4[j] = false;
  g->T_cone[j] = s->T_cone, g->T_cd[j] = s->T_cd;
  g->I[j] = d->I, g->I_last[j] = a->I_last, g->p_last[j] = a->p_last;
  g->val_miss[j] = 0.0;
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
  rc_group_segment(&m->w_cc, g->kd[j] * m->dt, g, j);
  g->w_sl_c[j] = g->seg_vc[j] / m->i_cg;
  return true;
}

/* can lane d take P2 kernel steps from here? If so, load it into slot j */
bool rc_group_enter_p2(const rc_model *m, const rc_data *d, rc_lane_group *g, int j) {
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
  if (!rc_group_load(m, d, g, j, ctrl_ok)) return false;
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
  double I = rc_phys_clamp(m->I_sync0 + (m->I_sync - m->I_sync0) * 1.0, m->I_max);
  if (!(c->n_samples - c->j_state >= m->n_ramp)) I = d->I;
  rc_group_valve(m, I < 0.0 ? -I : I, g, j);
  return true;
}

/* can lane d take P1 kernel steps from here? If so, load it into slot j */
bool rc_group_enter_p1(const rc_model *m, const rc_data *d, rc_lane_group *g, int j) {
  const rc_plant *s = &d->plant;
  const rc_controller *c = &d->ctrl;
  if (s->phase != RC_PHASE_P1 || s->gear_follows_trace || m->n_dead > 0) return false;
  /* the controller: PRESYNC once commanded, the rail measured exactly */
  bool ctrl_ok = c->state == RC_CTRL_PRESYNC && c->commanded && !(m->sigma_x > 0.0) &&
                 !(m->q_x > 0.0);
  if (!rc_group_load(m, d, g, j, ctrl_ok)) return false;
  g->btl_k[j] = m->btl_k, g->btl_dL0[j] = m->btl_dL0, g->y_max[j] = m->y_max;
  g->x_ring[j] = m->x_ring, g->c_visc[j] = m->c_visc, g->M[j] = m->M;
  g->F_c1[j] = m->F_fric_c + m->F_slr, g->h0[j] = m->h0, g->h_d[j] = m->h0 - m->h_min;
  g->hyd_k[j] = m->hyd_k, g->e0[j] = m->x_ring + m->dx1;
  g->Kp[j] = m->presync_Kp, g->Ki[j] = m->presync_Ki;
  rc_group_valve(m, d->I < 0.0 ? -d->I : d->I, g, j);
  return true;
}

/* the chamfer contact's constants (rc_chamfer_step's) for a body of inertia J */
static void rc_group_chamfer(const rc_model *m, const rc_plant *s, double J, rc_lane_group *g,
                             int j) {
  g->J_b[j] = J;
  g->tan_beta[j] = m->tan_beta, g->c1[j] = m->c1, g->c2[j] = m->c2, g->R_sl[j] = m->R_sl;
  g->AB[j] = rc_phys_chamfer_ab(m->R_sl, m->c1, J, m->tan_beta, m->c2, m->M);
  g->d_c[j] = s->d;
  g->x_start[j] = s->x_start, g->s_req[j] = s->s_req;
}

/* can lane d take P3 kernel steps from here (closed contact, the ring turning
 * the gear, a constant w_cc)? If so, load it into slot j */
bool rc_group_enter_p3(const rc_model *m, const rc_data *d, rc_lane_group *g, int j) {
  const rc_plant *s = &d->plant;
  const rc_controller *c = &d->ctrl;
  if (s->phase != RC_PHASE_P3 || !s->contact || !m->ring_turns_gear || m->w_cc.n != 1 ||
      m->n_dead > 0)
    return false;
  /* the controller: UNBLOCK once commanded, the rail measured exactly, the
   * fly_desync check done or not asked for */
  bool ctrl_ok = c->state == RC_CTRL_UNBLOCK && c->commanded && !(m->sigma_x > 0.0) &&
                 !(m->q_x > 0.0) && (!m->fly_desync || c->abort_checked);
  if (!rc_group_load(m, d, g, j, ctrl_ok)) return false;
  g->c_visc[j] = m->c_visc, g->M[j] = m->M, g->x_gear[j] = m->x_gear;
  g->e0[j] = m->x_gear + m->dx3;
  g->Kp[j] = m->unblock_Kp, g->Ki[j] = m->unblock_Ki;
  /* the body of rc_p3_forces and the constants of rc_chamfer_step */
  const double J = m->J_eq + m->J_ring;
  rc_group_chamfer(m, s, J, g, j);
  g->T_cone[j] = 0.0; /* no cone torque in P3 */
  rc_group_valve(m, d->I < 0.0 ? -d->I : d->I, g, j);
  return true;
}

bool rc_group_revalve(const rc_model *m, rc_lane_group *g, int j) {
  const double I_abs = g->val_miss[j];
  g->val_miss[j] = 0.0;
  if (!(I_abs > 0.0)) return false;
  rc_group_valve(m, I_abs, g, j);
  return g->val_lo[j] < I_abs && I_abs < g->val_hi[j];
}

/* can lane d take FLY kernel steps from here (the sleeve sliding free to the
 * gear splines, the gear at w_sl: no fly_desync)? If so, load it into slot j */
bool rc_group_enter_fly(const rc_model *m, const rc_data *d, rc_lane_group *g, int j) {
  const rc_plant *s = &d->plant;
  const rc_controller *c = &d->ctrl;
  if (s->phase != RC_PHASE_FLY || s->gear_follows_trace || m->fly_desync || m->n_dead > 0)
    return false;
  /* the controller: UNBLOCK once commanded (towards x_gear), the rail measured
   * exactly */
  bool ctrl_ok = c->state == RC_CTRL_UNBLOCK && c->commanded && !(m->sigma_x > 0.0) &&
                 !(m->q_x > 0.0);
  if (!rc_group_load(m, d, g, j, ctrl_ok)) return false;
  g->c_visc[j] = m->c_visc, g->M[j] = m->M, g->x_gear[j] = m->x_gear;
  g->e0[j] = m->x_gear + m->dx3;
  g->Kp[j] = m->unblock_Kp, g->Ki[j] = m->unblock_Ki;
  g->T_cone[j] = 0.0; /* no cone torque in FLY (nor a normal force: rc_group_load's N) */
  rc_group_valve(m, d->I < 0.0 ? -d->I : d->I, g, j);
  return true;
}

/* can lane d take P4 kernel steps from here (indexing in closed contact, or
 * sliding in once aligned; no residual cone torque, a constant w_cc)? If so,
 * load it into slot j */
bool rc_group_enter_p4(const rc_model *m, const rc_data *d, rc_lane_group *g, int j) {
  const rc_plant *s = &d->plant;
  const rc_controller *c = &d->ctrl;
  if (s->phase != RC_PHASE_P4 || !(s->aligned || s->contact) || m->F_res > 0.0 ||
      m->w_cc.n != 1 || m->n_dead > 0 ||
      (!s->aligned && !(d->metrics.index_known && d->metrics.index_min_known)))
    return false; /* the kernel keeps a minimum margin, it cannot take the first one */
  /* the controller: INDEX once commanded, the rail measured exactly */
  bool ctrl_ok = c->state == RC_CTRL_INDEX && c->commanded && !(m->sigma_x > 0.0) &&
                 !(m->q_x > 0.0);
  if (!rc_group_load(m, d, g, j, ctrl_ok)) return false;
  g->p4[j] = true;
  g->c_visc[j] = m->c_visc, g->M[j] = m->M, g->x_in[j] = m->x_in, g->v_trig[j] = m->v_trig;
  g->n_block[j] = (double)m->n_block;
  g->e0[j] = m->x_in + m->dx4;
  g->Kp[j] = m->index_Kp, g->Ki[j] = m->index_Ki;
  rc_group_chamfer(m, s, m->J_eq, g, j);
  g->aligned[j] = s->aligned ? rc_true : 0;
  g->x_lock[j] = m->x_gear + s->s_req / m->tan_beta; /* rc_stage_transitions' lock-in */
  g->w_lockin[j] = d->res.w_lockin;
  g->T_cone[j] = 0.0; /* no cone torque in P4 */
  rc_group_valve(m, d->I < 0.0 ? -d->I : d->I, g, j);
  return true;
}

/* is lane d, in P2, past the current ramp and at the fixed point of its
 * actuator: every step a controller sample (ctrl_dt = dt), the ramp done, the
 * current what the line holds, the pressure not moving, the rail measurement
 * what the last sample saw, a constant w_cc? Then its P2 steps change only the
 * gear speed, the speed filter and the friction records (rc_p2s_run) */
bool rc_group_p2_steady(const rc_model *m, const rc_data *d) {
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
  const double I_u = rc_phys_clamp(m->I_sync0 + (m->I_sync - m->I_sync0) * 1.0, m->I_max);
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
void rc_group_leave(const rc_model *m, rc_data *d, const rc_lane_group *g, int j) {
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
  d->metrics.n_stall_max = (long)g->n_stall_max[j];
  if (g->p4[j] && g->aligned[j]) {
    /* aligned in the kernel or before: the gear locked to the sleeve */
    s->aligned = true;
    s->contact = false;
    d->res.w_lockin = g->w_lockin[j];
  }
}


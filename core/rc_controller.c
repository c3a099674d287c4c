/* rc_controller.c - TCU: sensing, state machine, per-state control laws. */
#include "core/rc_controller.h"

#include <math.h>
#include <string.h>

#include "core/rc_phys.h"
#include "core/rc_rng.h"

static double rc_fabs(double v) { return v < 0.0 ? -v : v; }

static double rc_clamp(double v, double lim) { return rc_phys_clamp(v, lim); }

double rc_gauss(uint64_t seed, uint64_t sample, uint64_t counter) {
  philox2x64_ctr_t r = rc_philox2(seed, sample, counter);
  /* Box-Muller, first of the pair */
  double u1 = rc_u01(r.v[0]), u2 = rc_u01(r.v[1]);
  return sqrt(-2.0 * log(u1)) * cos(6.283185307179586476925 * u2);
}

double rc_pi_update(rc_pi *pi, double e, double Kp, double Ki, double h, double I_max) {
  return rc_phys_pi_step(pi->Iacc, e, Kp, Ki, h, I_max, &pi->Iacc);
}

void rc_controller_reset(const rc_model *m, rc_controller *c, uint64_t seed, uint64_t sample) {
  (void)m;
  c->state = RC_CTRL_IDLE;
  c->I = 0.0;
  c->n_samples = 0;
  c->seed = seed;
  c->sample = sample;
  c->commanded = false;
  c->t_request = m->t_cmd;
  c->t_command = 0.0;
  c->x_m = c->x_m_prev = 0.0;
  c->v_est = 0.0;
  c->dw_m = 0.0;
  c->pi.Iacc = 0.0;
  c->j = 0;
  c->t_state = 0.0;
  c->j_state = 0;
  c->trig_on = false;
  c->j_trig_start = 0;
  c->I_override_entry = 0.0;
  c->abort_checked = false;
  c->hist_n = 0;
  c->hist_head = 0;
  c->dw_prev = 0.0;
}

static void rc_enter(rc_controller *c, rc_ctrl_state next, double t) {
  if (next == RC_CTRL_OVERRIDE) c->I_override_entry = c->I;
  c->state = next;
  c->t_state = t;
  c->j_state = c->j;
  c->pi.Iacc = 0.0;
  c->trig_on = false;
}

/* measured position: noise from the run's own stream, then quantization */
static double rc_measure_x(const rc_model *m, rc_controller *c, double x) {
  if (m->sigma_x > 0.0) x += m->sigma_x * rc_gauss(c->seed, c->sample, (uint64_t)c->n_samples);
  if (m->q_x > 0.0) x = m->q_x * nearbyint(x / m->q_x);
  return x;
}

/* speed_crossing: should the command be issued at this sample? */
static bool rc_crossing_due(const rc_model *m, rc_controller *c, double t, double w_sl, double w_tg) {
  double dw = w_sl - w_tg;
  bool have_prev = c->hist_n > 1;
  if (rc_fabs(dw) <= m->delta_cross) return true;
  if (have_prev && ((dw > 0.0 && c->dw_prev < 0.0) || (dw < 0.0 && c->dw_prev > 0.0))) return true;
  if (c->j >= m->n_wait_end) return true;
  if (!have_prev) return false;
  /* slopes over the last t_slope (or what history there is) */
  int back = c->hist_n - 1 < m->n_slope ? c->hist_n - 1 : m->n_slope;
  int old = (c->hist_head - 1 - back + 2 * RC_SLOPE_MAX) % RC_SLOPE_MAX;
  double span = back * m->ctrl_dt;
  double dw_sl = (w_sl - c->hist_w_sl[old]) / span;
  double dw_tg = (w_tg - c->hist_w_tg[old]) / span;
  double ddw = dw_sl - dw_tg; /* rate of change of w_sl - w_tg */
  if (ddw == 0.0) return false;
  if ((dw > 0.0) == (ddw > 0.0)) return true; /* growing: the crossing has passed */
  double t_x = t + (w_tg - w_sl) / (dw_sl - dw_tg);
  return t_x - t <= m->t_lead;
}

static void rc_record_speeds(rc_controller *c, double w_sl, double w_tg) {
  c->hist_w_sl[c->hist_head] = w_sl;
  c->hist_w_tg[c->hist_head] = w_tg;
  c->hist_head = (c->hist_head + 1) & (RC_SLOPE_MAX - 1);
  if (c->hist_n < RC_SLOPE_MAX) c->hist_n++;
}

/* state transitions of the supervisor; several may chain in one sample */
static void rc_transitions(const rc_model *m, rc_controller *c, double t) {
  double x = c->x_m, adw = rc_fabs(c->dw_m);
  for (int guard = 0; guard < 16; guard++) {
    rc_ctrl_state s = c->state;
    switch (s) {
      case RC_CTRL_PRESYNC:
        if (x >= m->x_ring) rc_enter(c, adw > m->delta_sync ? RC_CTRL_SYNC : RC_CTRL_UNBLOCK, t);
        break;
      case RC_CTRL_SYNC:
        if (adw <= m->delta_sync) rc_enter(c, RC_CTRL_UNBLOCK, t);
        break;
      case RC_CTRL_UNBLOCK:
        /* fly_desync: one check once the ring has been turned, unless indexing began */
        if (m->fly_desync && !c->abort_checked && x >= m->x_ring_free) {
          c->abort_checked = true;
          if (x < m->x_gear && adw > m->delta_abort) {
            rc_enter(c, RC_CTRL_ABORT, t);
            break;
          }
        }
        if (x >= m->x_gear) rc_enter(c, RC_CTRL_INDEX, t);
        break;
      case RC_CTRL_INDEX:
        if (x >= m->x_in) {
          rc_enter(c, RC_CTRL_ENGAGED, t);
        } else if (c->v_est <= m->v_trig) {
          if (!c->trig_on) {
            c->trig_on = true;
            c->j_trig_start = c->j;
          }
          if (c->j - c->j_trig_start >= m->n_trig) rc_enter(c, RC_CTRL_OVERRIDE, t);
        } else {
          c->trig_on = false;
        }
        break;
      case RC_CTRL_OVERRIDE:
      case RC_CTRL_SINGLE:
        if (x >= m->x_in) rc_enter(c, RC_CTRL_ENGAGED, t);
        break;
      default:
        break;
    }
    if (c->state == s) break;
  }
}

/* control law of the current state */
static double rc_output(const rc_model *m, rc_controller *c, double t) {
  double x = c->x_m, h = m->ctrl_dt;
  switch (c->state) {
    case RC_CTRL_SINGLE:
      return rc_pi_update(&c->pi, m->x_in + m->dx_ref - x, m->single_Kp, m->single_Ki, h, m->I_max);
    case RC_CTRL_PRESYNC:
      return rc_pi_update(&c->pi, m->x_ring + m->dx1 - x, m->presync_Kp, m->presync_Ki, h, m->I_max);
    case RC_CTRL_SYNC: {
      /* the ramp ends at its n_ramp-th sample */
      double f = c->j - c->j_state >= m->n_ramp ? 1.0 : (t - c->t_state) / m->t_ramp;
      if (f > 1.0) f = 1.0;
      return rc_phys_sync_ramp(m->I_sync0, m->I_sync - m->I_sync0, f, m->I_max);
    }
    case RC_CTRL_UNBLOCK:
      return rc_pi_update(&c->pi, m->x_gear + m->dx3 - x, m->unblock_Kp, m->unblock_Ki, h, m->I_max);
    case RC_CTRL_INDEX:
      return rc_pi_update(&c->pi, m->x_in + m->dx4 - x, m->index_Kp, m->index_Ki, h, m->I_max);
    case RC_CTRL_OVERRIDE: {
      double I = m->I_override > c->I_override_entry ? m->I_override : c->I_override_entry;
      return rc_clamp(I, m->I_max);
    }
    case RC_CTRL_ENGAGED:
      return rc_clamp(m->I_hold, m->I_max);
    case RC_CTRL_RETURN:
      return rc_pi_update(&c->pi, 0.0 - x, m->ret_Kp, m->ret_Ki, h, m->I_max);
    default:
      return 0.0;
  }
}

double rc_controller_sample(const rc_model *m, rc_controller *c, const rc_sensors *s) {
  double t = s->t;
  c->j = c->n_samples;

  /* sense */
  c->x_m = rc_measure_x(m, c, s->x);
  if (c->n_samples == 0) c->x_m_prev = c->x_m;
  c->v_est = rc_phys_speed_filter(c->v_est, c->x_m, c->x_m_prev, m->ctrl_dt, m->v_alpha);
  c->x_m_prev = c->x_m;
  double w_sl = s->w_cc / m->i_cg, w_tg = s->w_oc / m->i_tg;
  c->dw_m = w_sl - w_tg;
  if (!c->commanded && m->start == RC_START_SPEED_CROSSING) rc_record_speeds(c, w_sl, w_tg);
  c->n_samples++;

  /* command: at the request, or at the predicted speed crossing */
  if (!c->commanded && c->j >= m->n_request) {
    bool now = m->start == RC_START_COMMAND || m->command == RC_CMD_NEUTRAL ||
               rc_crossing_due(m, c, t, w_sl, w_tg);
    if (now) {
      c->commanded = true;
      c->t_command = t;
      rc_ctrl_state first = m->command == RC_CMD_NEUTRAL ? RC_CTRL_RETURN
                            : m->mode == RC_MODE_SINGLE_PI ? RC_CTRL_SINGLE
                                                           : RC_CTRL_PRESYNC;
      rc_enter(c, first, t);
    } else if (c->state == RC_CTRL_IDLE) {
      rc_enter(c, RC_CTRL_WAIT, t);
    }
  }
  c->dw_prev = c->dw_m;

  /* state machine, then the control law of the resulting state */
  if (c->commanded) rc_transitions(m, c, t);
  c->I = rc_output(m, c, t);
  return c->I;
}

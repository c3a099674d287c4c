/* rc_metrics.c - the metrics stage: rc_result written from one place. */
#include "core/rc_metrics.h"

#include <math.h>

#include "core/rc_phys.h"
#include "core/rc_sim.h"

void rc_metrics_reset(rc_metrics *mx, rc_result *r, double z) {
  *mx = (rc_metrics){0};
  *r = (rc_result){.outcome = RC_OUTCOME_NONE, .t_command = NAN, .t_end = NAN, .z = z};
  /* a metric is undefined (NaN) until its event writes it ... */
#define RC_METRIC_UNDEFINED_(field, unit, text) r->field = NAN;
  RC_RESULT_METRICS(RC_METRIC_UNDEFINED_)
#undef RC_METRIC_UNDEFINED_
  /* ... but the phase times, the peaks and the work are sums and maxima from 0 */
  r->t_p1 = r->t_p2 = r->t_p3 = r->t_fly = r->t_p4 = r->t_stall = r->t_override = 0.0;
  r->F_peak = r->dw_peak_p4 = r->E_f = r->P_f_peak = 0.0;
}

/* phase times: a switch at t closes the phase left */
static void rc_metrics_switch(rc_metrics *mx, rc_phase from, double t) {
  if (mx->commanded) mx->t_in[from] += t - mx->t_phase;
  mx->t_phase = t;
}

/* cone friction work and power over a segment (trapezoid in |dw|) */
static void rc_metrics_friction(rc_result *r, const rc_plant_events *ev) {
  double P0 = fabs(ev->fric_T * ev->fric_dw0), P1 = fabs(ev->fric_T * ev->fric_dw1);
  r->E_f = rc_phys_friction_work(r->E_f, P0, P1, ev->fric_h);
  if (P0 > r->P_f_peak) r->P_f_peak = P0;
  if (P1 > r->P_f_peak) r->P_f_peak = P1;
}

/* the events of a run's few special steps: phase changes, the ring, the gear
 * splines, the lock-in */
static void rc_metrics_rare(rc_metrics *restrict mx, rc_result *restrict r,
                            const rc_plant_events *restrict ev) {
  for (int i = 0; i < ev->n_switch; i++) rc_metrics_switch(mx, ev->from[i], ev->t_switch[i]);
  if (ev->ring) r->v_ring = ev->v_ring;
  if (ev->gear) {
    r->v_gear = ev->v_gear;
    if (ev->dw_p4 > r->dw_peak_p4) r->dw_peak_p4 = ev->dw_p4;
  }
  if (ev->lockin) r->w_lockin = ev->w_lockin;
}

static rc_outcome rc_metrics_plant(const rc_model *m, rc_metrics *restrict mx,
                                   rc_result *restrict r, double t,
                                   const rc_plant_events *restrict ev) {
  if (ev->n_switch | ev->rare) rc_metrics_rare(mx, r, ev);
  if (!ev->often) return RC_OUTCOME_NONE;
  if (ev->fric) rc_metrics_friction(r, ev);
  if (ev->blocking && !mx->blocking_known) {
    r->blocking_safety = ev->T_c / ev->T_I;
    mx->blocking_known = true;
  }
  if (ev->stalled) r->t_stall += m->dt;
  if (!ev->p4_contact) return RC_OUTCOME_NONE;
  /* indexing: margin records, peak slip and the stall clock (a continuous
   * stall longer than t_block is a BLOCKOUT) */
  if (ev->margin) {
    if (!mx->index_known) {
      r->index_margin = ev->index_margin;
      mx->index_known = true;
    }
    /* the minimum counts only the steps that move (a stalled step, the onset
     * included, is not a margin the indexing had) */
    if (!ev->stalled && (!mx->index_min_known || ev->index_margin < r->index_margin_min)) {
      r->index_margin_min = ev->index_margin;
      mx->index_min_known = true;
    }
  }
  if (ev->dw_p4 > r->dw_peak_p4) r->dw_peak_p4 = ev->dw_p4;
  if (!ev->stalled) {
    mx->stall_open = false;
    return RC_OUTCOME_NONE;
  }
  if (!mx->stall_open) {
    mx->t_stall_start = t;
    mx->stall_open = true;
    mx->n_stall = 0;
  }
  if (++mx->n_stall > mx->n_stall_max) mx->n_stall_max = mx->n_stall;
  if (mx->n_stall > m->n_block) return RC_OUTCOME_BLOCKOUT;
  return RC_OUTCOME_NONE;
}

rc_outcome rc_metrics_step(const rc_model *m, rc_metrics *mx, rc_result *r,
                           const rc_metrics_input *in) {
  if (in->command) {
    mx->commanded = true;
    mx->t_phase = in->t;
    r->t_command = in->t;
    r->t_wait = in->t - m->t_cmd;
  }
  if (fabs(in->F) > r->F_peak) r->F_peak = fabs(in->F);
  if (!in->plant) return RC_OUTCOME_NONE;
  if (in->ctrl == RC_CTRL_OVERRIDE) r->t_override += m->dt;
  return rc_metrics_plant(m, mx, r, in->t, in->plant);
}

double rc_margin(const rc_margin_end *e) {
  unsigned set = e->failure_set ? e->failure_set : RC_FAILURE_ALL;
  switch (e->outcome) {
    case RC_OUTCOME_NONE:
    case RC_OUTCOME_INVALID:
      return NAN;
    case RC_OUTCOME_ENGAGED:
    case RC_OUTCOME_NEUTRAL: {
      /* success: the share of t_max left, and of t_block the longest stall left */
      double g_time = (double)(e->n_max - e->n_engage) / (double)e->n_max;
      double g_stall = 1.0 - (double)e->n_stall_max / (double)(e->n_block + 1);
      return g_time < g_stall ? g_time : g_stall;
    }
    default:
      break;
  }
  if (!(set & RC_OUTCOME_BIT(e->outcome))) return 1.0;
  if (e->outcome == RC_OUTCOME_SYNC_FAIL) {
    /* the share of the slip at the start of P2 still left (1 when it grew or
     * there was none to start with) */
    double share = e->dw_end / e->dw_p2;
    return -(share < 1.0 ? share : 1.0);
  }
  /* the share of the stroke not made */
  if (e->outcome == RC_OUTCOME_BLOCKOUT) return -(e->x_in - e->x_end) / e->x_in;
  return -1.0;
}

void rc_metrics_finish(rc_metrics *mx, rc_result *r, rc_phase phase, rc_outcome o, double t_end,
                       long steps, rc_margin_end *e) {
  rc_metrics_switch(mx, phase, t_end);
  r->outcome = o;
  r->t_end = t_end;
  r->steps = steps;
  r->t_p1 = mx->t_in[RC_PHASE_NEUTRAL] + mx->t_in[RC_PHASE_P1];
  r->t_p2 = mx->t_in[RC_PHASE_P2];
  r->t_p3 = mx->t_in[RC_PHASE_P3];
  r->t_fly = mx->t_in[RC_PHASE_FLY];
  r->t_p4 = mx->t_in[RC_PHASE_P4];
  if (o == RC_OUTCOME_ENGAGED || o == RC_OUTCOME_NEUTRAL) r->t_engage = t_end - r->t_command;
  e->outcome = o;
  e->n_stall_max = r->n_stall_max = mx->n_stall_max;
  e->dw_p2 = mx->dw_p2;
  r->margin = rc_margin(e);
}

/* rc_sim.c - the run loop: sense -> control -> actuate -> plant -> metrics. */
#include "core/rc_sim.h"

#include <math.h>

#define RC_TRACE_NAME_STR_(name, kind, unit, text) #name,
const char *const rc_trace_column_names[RC_TRACE_COLUMN_COUNT] = {
    RC_TRACE_COLUMNS(RC_TRACE_NAME_STR_, RC_TRACE_NAME_STR_)};
#undef RC_TRACE_NAME_STR_

rc_inputs rc_inputs_nominal(const rc_model *m) {
  return (rc_inputs){.z = m->z, .seed = 0, .sample = 0};
}

void rc_sim_reset(const rc_model *m, const rc_inputs *in, rc_data *d) {
  d->step = 0;
  rc_plant_reset(m, &d->plant);
  rc_actuator_reset(m, &d->act);
  rc_controller_reset(m, &d->ctrl, in->seed, in->sample);
  d->I = 0.0;
  d->F = 0.0;
  d->k_command = 0;
  d->ctrl_due = 0;
  rc_metrics_reset(&d->metrics, &d->res, rc_wrap_z(m, in->z));
}

static void rc_emit(const rc_model *m, const rc_data *d, const rc_trace *trace, double t) {
  const rc_plant *s = &d->plant;
  double w_cc = rc_pwl_value(&m->w_cc, t);
  rc_trace_row row = {
      .t = t,
      .phase = s->phase,
      .ctrl = d->ctrl.state,
      .I = d->I,
      .p = d->act.p,
      .F = d->F,
      .x = s->x,
      .v = s->v,
      .w_sl = w_cc / m->i_cg,
      .w_tg = s->w_tg,
      .T_cone = s->T_cone,
      .T_cd = s->T_cd,
      .N = s->N,
  };
  trace->fn(trace->user, &row);
}

/* close the run: outcome, phase times, engagement time */
static rc_outcome rc_finish(const rc_model *m, rc_data *d, rc_outcome o, double t_end,
                            const rc_trace *trace) {
  /* the end state the margin needs, at the end of the last step */
  const double t_last = (double)d->step * m->dt;
  rc_margin_end e = {
      .failure_set = m->failure_set,
      .n_engage = d->step - d->k_command,
      .n_max = m->n_max,
      .n_block = m->n_block,
      .dw_end = fabs(rc_pwl_value(&m->w_cc, t_last) / m->i_cg - d->plant.w_tg),
      .x_in = m->x_in,
      .x_end = d->plant.x,
  };
  rc_metrics_finish(&d->metrics, &d->res, d->plant.phase, o, t_end, d->step, &e);
  if (trace && trace->fn) rc_emit(m, d, trace, t_end);
  return o;
}

/* all six finite: v - v is +0 for a finite v and NaN for an infinite or NaN one,
 * and a sum of +0 stays +0 while a NaN stays NaN; one test, no branch per value */
static bool rc_finite_state(const rc_data *d) {
  const rc_plant *s = &d->plant;
  double z = ((s->x - s->x) + (s->v - s->v)) + ((s->w_tg - s->w_tg) + (s->q - s->q)) +
             ((d->F - d->F) + (s->w_ring - s->w_ring));
  return z == 0.0;
}

/* the whole step in one body: with link-time optimization the stages (in other
 * files) inline here, which drops the calls and the passing of their structs */
#if defined(__GNUC__)
__attribute__((flatten))
#endif
rc_outcome rc_sim_step(const rc_model *m, rc_data *d, const rc_trace *trace) {
  const long k = d->step;
  const double t = (double)k * m->dt;
  rc_plant *s = &d->plant;
  rc_result *r = &d->res;

  /* signals */
  double w_cc = rc_pwl_value(&m->w_cc, t);
  double dw_cc = rc_pwl_slope(&m->w_cc, t);
  if (k == 0 && trace && trace->fn) rc_emit(m, d, trace, t);

  /* sense + control, every n_ctrl steps, before the plant step */
  rc_metrics_input mi = {.t = t};
  if (d->ctrl_due == 0) {
    d->ctrl_due = m->n_ctrl; /* k % n_ctrl == 0, without a division per step */
    double w_tg = s->gear_follows_trace ? rc_pwl_value(&m->w_oc, t) / m->i_tg : s->w_tg;
    rc_sensors sens = {.t = t, .x = s->x, .w_cc = w_cc, .w_oc = w_tg * m->i_tg};
    bool was_commanded = d->ctrl.commanded;
    d->I = rc_controller_sample(m, &d->ctrl, &sens);
    mi.command = !was_commanded && d->ctrl.commanded;
    if (mi.command) d->k_command = k;
    if (d->ctrl.state == RC_CTRL_ABORT) {
      mi.F = d->F;
      mi.ctrl = d->ctrl.state;
      rc_metrics_step(m, &d->metrics, r, &mi);
      return rc_finish(m, d, RC_OUTCOME_DESYNC_ABORT, t, trace);
    }
  }

  d->ctrl_due--;

  /* actuate */
  d->F = rc_actuator_step(m, &d->act, d->I);

  /* plant */
  rc_plant_input pin = {.t = t, .F = d->F, .w_cc = w_cc, .dw_cc = dw_cc, .z = r->z};
  rc_plant_events ev;
  rc_outcome o = rc_plant_step(m, s, &pin, &ev);
  d->step = k + 1;
  const double t_end = (double)(k + 1) * m->dt;

  /* metrics */
  mi.F = d->F;
  mi.ctrl = d->ctrl.state;
  mi.plant = &ev;
  rc_outcome verdict = rc_metrics_step(m, &d->metrics, r, &mi);
  if (o == RC_OUTCOME_NONE) o = verdict;
  /* the slip at the start of P2, for the margin of a SYNC_FAIL */
  if (ev.n_switch && s->phase == RC_PHASE_P2)
    d->metrics.dw_p2 = fabs(rc_pwl_value(&m->w_cc, t_end) / m->i_cg - s->w_tg);

  /* terminal events */
  if (!rc_finite_state(d)) return rc_finish(m, d, RC_OUTCOME_NUMERIC, t_end, trace);
  if (o != RC_OUTCOME_NONE) return rc_finish(m, d, o, s->t_event, trace);
  if (d->ctrl.commanded && k + 1 - d->k_command >= m->n_max) {
    rc_outcome late = s->phase == RC_PHASE_P4   ? RC_OUTCOME_BLOCKOUT
                      : s->phase == RC_PHASE_P2 ? RC_OUTCOME_SYNC_FAIL
                                                : RC_OUTCOME_TIMEOUT;
    return rc_finish(m, d, late, t_end, trace);
  }
  if (trace && trace->fn && (k + 1) % m->trace_every == 0) rc_emit(m, d, trace, t_end);
  return RC_OUTCOME_NONE;
}

rc_outcome rc_run(const rc_model *m, const rc_inputs *in, rc_data *d, const rc_trace *trace) {
  rc_sim_reset(m, in, d);
  rc_outcome o;
  do {
    o = rc_sim_step(m, d, trace);
  } while (o == RC_OUTCOME_NONE);
  return o;
}

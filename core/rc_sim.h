/* rc_sim.h - one preselection run: plant, actuator and TCU stepped together.
 *
 * A run is a pure function of (model, inputs): rc_run() allocates nothing,
 * prints nothing, takes no lock and reads no globals. The caller owns the run
 * state (rc_data, one per thread in a sweep) and an optional trace sink.
 *
 * Each plant step is a short pipeline of named stages (SPEC 3.7, 5), in
 * rc_sim_step():
 *   signals -> sense + control (every n_ctrl steps) -> actuate
 *   -> plant: mode -> forces + integration -> transitions (core/rc_plant.c)
 *   -> metrics (core/rc_metrics.c, the only writer of rc_result)
 *   -> terminal check. */
#ifndef RC_SIM_H
#define RC_SIM_H

#include <stdbool.h>
#include <stdint.h>

#include "core/rc_actuator.h"
#include "core/rc_controller.h"
#include "core/rc_metrics.h"
#include "core/rc_model.h"
#include "core/rc_plant.h"

/* per-sample inputs of a run */
typedef struct rc_inputs {
  double z;        /* spline alignment at x_gear [m], wrapped into one pitch */
  uint64_t seed;   /* sensor-noise stream key */
  uint64_t sample; /* sensor-noise stream: sample index */
} rc_inputs;

/* the inputs of the model's own scenario (z from scenario.z, seed 0, sample 0) */
rc_inputs rc_inputs_nominal(const rc_model *m);

/* the metrics of one run, in output order: X(field, unit, description). JSON,
 * the results database, CSV export and summaries are generated from this list. */
#define RC_RESULT_METRICS(X)                                                   \
  X(t_engage, "s", "command -> engaged")                                       \
  X(t_p1, "s", "pre-synchronization, command -> x_ring")                       \
  X(t_p2, "s", "speed synchronization")                                        \
  X(t_p3, "s", "ring unblocking")                                              \
  X(t_fly, "s", "free fly")                                                    \
  X(t_p4, "s", "indexing and engagement")                                      \
  X(t_stall, "s", "stalled on a chamfer")                                      \
  X(t_override, "s", "in the OVERRIDE state")                                  \
  X(F_peak, "N", "peak shift force")                                           \
  X(v_ring, "m/s", "sleeve speed at the ring (impact)")                        \
  X(v_gear, "m/s", "sleeve speed at the gear splines, before the impact")      \
  X(w_lockin, "rad/s", "gear minus sleeve speed when the splines align")       \
  X(dw_peak_p4, "rad/s", "peak |w_sl - w_tg| in P4")                           \
  X(E_f, "J", "cone friction work over P1-P2")                                 \
  X(P_f_peak, "W", "peak cone friction power")                                 \
  X(blocking_safety, "-", "T_c/T_I at the first P2 step with F > 0")           \
  X(index_margin, "-", "T_I/|T_ext| at the onset of P4 contact")               \
  X(index_margin_min, "-", "its minimum over non-stalled contact steps")       \
  X(t_wait, "s", "request -> command")

/* outcome and metrics of one run (SPEC 6), SI units; NaN where undefined */
typedef struct rc_result {
  rc_outcome outcome;
  double t_engage;          /* command -> x >= x_in [s] */
  double t_p1;              /* pre-sync, from the command to x_ring [s] */
  double t_p2;              /* synchronization [s] */
  double t_p3;              /* ring unblocking [s] */
  double t_fly;             /* free fly [s] */
  double t_p4;              /* indexing and engagement [s] */
  double t_stall;           /* total time stalled on a chamfer [s] */
  double t_override;        /* time in the OVERRIDE state [s] */
  double F_peak;            /* peak shift force [N] */
  double v_ring;            /* sleeve speed at the ring (impact) [m/s] */
  double v_gear;            /* sleeve speed at x_gear, before the contact impact [m/s] */
  double w_lockin;          /* gear minus sleeve speed when the splines align [rad/s] */
  double dw_peak_p4;        /* peak |w_sl - w_tg| in P4 [rad/s] */
  double E_f;               /* cone friction work over P1-P2 [J] */
  double P_f_peak;          /* peak cone friction power [W] */
  double blocking_safety;   /* T_c/T_I at the first P2 step with F > 0 [-] */
  double index_margin;      /* T_I/|T_ext| at the onset of P4 contact [-] */
  double index_margin_min;  /* its minimum over non-stalled contact steps [-] */
  double t_wait;            /* request -> command [s] */
  double t_command;         /* time of the command [s] */
  double t_end;             /* time of the terminal event [s] */
  double z;                 /* wrapped alignment used [m] */
  long steps;               /* plant steps run */
} rc_result;

/* one trace row (SPEC 6) */
typedef struct rc_trace_row {
  double t;           /* [s] */
  rc_phase phase;
  rc_ctrl_state ctrl;
  double I;           /* commanded current [A] */
  double p;           /* piston pressure [Pa] */
  double F;           /* shift force [N] */
  double x;           /* [m] */
  double v;           /* [m/s] */
  double w_sl;        /* [rad/s] */
  double w_tg;        /* [rad/s] */
  double T_cone;      /* T_c in P2, T_hyd in P1, else 0 [N m] */
  double T_cd;        /* clutch drag at the gear [N m] */
  double N;           /* chamfer normal force [N] */
} rc_trace_row;

/* a trace sink: called every model->trace_every steps, and at the end */
typedef void (*rc_trace_fn)(void *user, const rc_trace_row *row);
typedef struct rc_trace {
  rc_trace_fn fn;
  void *user;
} rc_trace;

/* the state of one run, owned by the caller (one per thread in a sweep) */
typedef struct rc_data {
  long step;            /* plant steps done */
  rc_plant plant;
  rc_metrics metrics;   /* bookkeeping of the metrics stage */
  rc_actuator act;
  rc_controller ctrl;
  double I;             /* held controller output [A] */
  double F;             /* shift force of the last step [N] */
  rc_result res;
} rc_data;

/* reset a run state for the given inputs */
void rc_sim_reset(const rc_model *m, const rc_inputs *in, rc_data *d);

/* advance one plant step; returns the outcome (RC_OUTCOME_NONE while running) */
rc_outcome rc_sim_step(const rc_model *m, rc_data *d, const rc_trace *trace);

/* run to the first terminal event; trace may be NULL; result in d->res */
rc_outcome rc_run(const rc_model *m, const rc_inputs *in, rc_data *d, const rc_trace *trace);

#endif

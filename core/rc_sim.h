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
  X(t_wait, "s", "request -> command")                                        \
  X(margin, "-", "failure margin g: > 0 success, <= 0 failure (SPEC 8.1)")

/* outcome and metrics of one run (SPEC 6), SI units; NaN where undefined. The
 * metric fields are generated from RC_RESULT_METRICS, in its order. */
typedef struct rc_result {
  rc_outcome outcome;
#define RC_RESULT_FIELD_(field, unit, text) double field;
  RC_RESULT_METRICS(RC_RESULT_FIELD_)
#undef RC_RESULT_FIELD_
  double t_command;         /* time of the command [s] */
  double t_end;             /* time of the terminal event [s] */
  double z;                 /* wrapped alignment used [m] */
  long steps;               /* plant steps run */
  long n_stall_max;         /* longest continuous P4 stall [plant steps] (margin) */
} rc_result;

/* the columns of a trace row (SPEC 6), in CSV order: X(name, kind, unit, text),
 * kind REAL (a double), PHASE or CTRL (written by name). The list takes two
 * macros: X0 for the first column, X for the others, so that a separated list
 * is a single string literal. The row struct, the CSV header, format and
 * arguments below, the CSV reader's column names and the usage texts are
 * generated from it. */
#define RC_TRACE_COLUMNS(X0, X)                          \
  X0(t, REAL, "s", "time")                               \
  X(phase, PHASE, "-", "plant phase")                    \
  X(ctrl, CTRL, "-", "controller state")                 \
  X(I, REAL, "A", "commanded current")                   \
  X(p, REAL, "Pa", "piston pressure")                    \
  X(F, REAL, "N", "shift force")                         \
  X(x, REAL, "m", "sleeve position")                     \
  X(v, REAL, "m/s", "sleeve speed")                      \
  X(w_sl, REAL, "rad/s", "sleeve speed")                 \
  X(w_tg, REAL, "rad/s", "target-gear speed")            \
  X(T_cone, REAL, "N m", "T_c in P2, T_hyd in P1, else 0") \
  X(T_cd, REAL, "N m", "clutch drag at the gear")        \
  X(N, REAL, "N", "chamfer normal force")

/* one trace row */
#define RC_TRACE_TYPE_REAL double
#define RC_TRACE_TYPE_PHASE rc_phase
#define RC_TRACE_TYPE_CTRL rc_ctrl_state
#define RC_TRACE_FIELD_(name, kind, unit, text) RC_TRACE_TYPE_##kind name;
typedef struct rc_trace_row {
  RC_TRACE_COLUMNS(RC_TRACE_FIELD_, RC_TRACE_FIELD_)
} rc_trace_row;
#undef RC_TRACE_FIELD_

/* index of each column, RC_TRACE_COL_<name>, and their number */
#define RC_TRACE_COL_(name, kind, unit, text) RC_TRACE_COL_##name,
enum { RC_TRACE_COLUMNS(RC_TRACE_COL_, RC_TRACE_COL_) RC_TRACE_COLUMN_COUNT };
#undef RC_TRACE_COL_

/* column names in order */
extern const char *const rc_trace_column_names[RC_TRACE_COLUMN_COUNT];

/* CSV: "t,phase,...,N" as one literal, the printf format of a row (no newline)
 * and its arguments for a row pointer r */
#define RC_TRACE_NAME0_(name, kind, unit, text) #name
#define RC_TRACE_NAME_(name, kind, unit, text) "," #name
#define RC_TRACE_CSV_NAMES RC_TRACE_COLUMNS(RC_TRACE_NAME0_, RC_TRACE_NAME_)
#define RC_TRACE_FMT_REAL "%.9g"
#define RC_TRACE_FMT_PHASE "%s"
#define RC_TRACE_FMT_CTRL "%s"
#define RC_TRACE_FMT0_(name, kind, unit, text) RC_TRACE_FMT_##kind
#define RC_TRACE_FMT_(name, kind, unit, text) "," RC_TRACE_FMT_##kind
#define RC_TRACE_CSV_FORMAT RC_TRACE_COLUMNS(RC_TRACE_FMT0_, RC_TRACE_FMT_)
#define RC_TRACE_ARG_REAL(v) (v)
#define RC_TRACE_ARG_PHASE(v) rc_phase_name(v)
#define RC_TRACE_ARG_CTRL(v) rc_ctrl_state_name(v)
#define RC_TRACE_ARG0_(name, kind, unit, text) RC_TRACE_ARG_##kind(rc_trace_r_->name)
#define RC_TRACE_ARG_(name, kind, unit, text) , RC_TRACE_ARG_##kind(rc_trace_r_->name)
/* the arguments of RC_TRACE_CSV_FORMAT; expects `const rc_trace_row *rc_trace_r_` */
#define RC_TRACE_CSV_ARGS RC_TRACE_COLUMNS(RC_TRACE_ARG0_, RC_TRACE_ARG_)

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
  long k_command;       /* plant step of the command */
  int ctrl_due;         /* plant steps to the next controller sample */
  rc_result res;
} rc_data;

/* reset a run state for the given inputs */
void rc_sim_reset(const rc_model *m, const rc_inputs *in, rc_data *d);

/* advance one plant step; returns the outcome (RC_OUTCOME_NONE while running) */
rc_outcome rc_sim_step(const rc_model *m, rc_data *d, const rc_trace *trace);

/* run to the first terminal event; trace may be NULL; result in d->res */
rc_outcome rc_run(const rc_model *m, const rc_inputs *in, rc_data *d, const rc_trace *trace);

#endif

/* rc_cycle.h - drive cycles (SPEC 10): the cycle: section of a parameter file,
 * its speed trace and the sequence of preselections (events) it gives.
 *
 *   base: ../thesis.yaml
 *   cycle:
 *     speed: ../cycles/wltc_class3b.csv   # CSV t_s, v_kmh (relative to this file)
 *     vehicle: {r_dyn: 0.31 m, i_final: 4.1}
 *     shift: {n_up: 2000 rpm, n_down: 1200 rpm, v_min: 5 km/h, a_pre: 0.1 m/s^2}
 *     w_oc_ratio: 0.7
 *     oil: {T_start: 20 degC, T_end: 90 degC, tau: 900 s}   # or none
 *     repeat: 1
 *     life_km: 250000
 *     per_gear: {1: {synchronizer.R_c: 45 mm}}
 *
 * The keys, units, defaults and ranges are the rows of rc_cycle_table.h
 * (`railcal params keys cycle`). A cycle file is a parameter file: `railcal sim`
 * and `batch` read its other sections and skip cycle:. Every error names
 * FILE:LINE: cycle.KEY (or the trace file's FILE:LINE and column).
 *
 * The rules (SPEC 10), row k of the trace (t_k, v_k in m/s):
 *   w(g) = v_k / r_dyn * i_final * ratio[g]; the gear starts in 1: below v_min it
 *   is 1, else above n_up (g < 7) one up, else below n_down (g > 1) one down;
 *   the direction is up when the central-difference acceleration a_k > a_pre,
 *   down when a_k < -a_pre, else as before (up at the start); the preselected
 *   gear p = g + 1 (up) or g - 1 (down), 2 in 1st, 6 in 7th; an event when p or
 *   g differs from row k - 1 (gear 2 counts as preselected at standstill) and
 *   v_k >= v_min, with current_gear g, target_gear p, w_cc = w(g),
 *   w_oc = w_oc_ratio w_cc (beyond the SPEC: w_oc_ratio_up for an upshift when
 *   given), T_oil = T_end - (T_end - T_start) exp(-t/tau),
 *   command engage at t_cmd 0. Repeats r = 1, 2, ... shift the times by
 *   r (t_last - t_first + dt_first) and start again in 1st, direction up. */
#ifndef RC_CYCLE_H
#define RC_CYCLE_H

#include <math.h>
#include <stdbool.h>
#include <stdio.h>

#include "params/rc_params.h"
#include "params/rc_spread.h"

/* 2 pi / 60: rpm in rad/s, for the defaults of the table */
#define RC_CYCLE_RPM (3.14159265358979323846 / 30.0)

#include "params/rc_cycle_table.h"

/* most per_gear entries of a cycle */
#define RC_CYCLE_PER_GEAR_MAX 32
/* most rows of a speed trace (a day at 10 Hz) */
#define RC_CYCLE_ROWS_MAX 1000000

/* the keys of the table: RC_CK_<id> */
typedef enum rc_cycle_key {
#define RC_CYCLE_ID_(id, key, field, type, unit, def, lo, hi, flags, doc_default, help) \
  RC_CK_##id,
  RC_CYCLE_TABLE(RC_CYCLE_ID_)
#undef RC_CYCLE_ID_
  RC_CK_COUNT
} rc_cycle_key;

/* one per_gear entry: parameter id (element for a map) set to value (the key's
 * documented unit) for the preselections of target gear `gear` */
typedef struct rc_cycle_override {
  rc_gear gear;
  rc_param_id id;
  int element;
  double value;
  char path[128];  /* "synchronizer.R_c" */
  char where[600]; /* "file:line" */
} rc_cycle_override;

#define RC_CYCLE_DECL_PATH(f) char f[1024];
#define RC_CYCLE_DECL_REAL(f) double f;
#define RC_CYCLE_DECL_INT(f) int f;

/* the cycle: section, read and checked (see rc_cycle_table.h for each field's
 * key, unit and meaning; speed is resolved against its file's directory) */
typedef struct rc_cycle_spec {
#define RC_CYCLE_FIELD_(id, key, field, type, unit, def, lo, hi, flags, doc_default, help) \
  RC_CYCLE_DECL_##type(field)
  RC_CYCLE_TABLE(RC_CYCLE_FIELD_)
#undef RC_CYCLE_FIELD_
  bool has_oil;       /* false: oil: none, every event at scenario.T_oil */
  int n_per_gear;
  rc_cycle_override per_gear[RC_CYCLE_PER_GEAR_MAX];
  char where[RC_CK_COUNT][600]; /* where each key was given ("" default) */
  char oil_where[600];          /* where oil: none was given */
  char section_where[600];      /* file:line of the first cycle: key */
} rc_cycle_spec;

/* a speed trace: times [s] and speeds [m/s] (malloc'ed; rc_cycle_trace_free) */
typedef struct rc_cycle_trace {
  int n;
  double *t, *v;
  char path[1024];
} rc_cycle_trace;

/* one preselection of a cycle */
typedef struct rc_cycle_event {
  double t;           /* time from the start of the first cycle [s] */
  int row;            /* trace row */
  int rep;            /* cycle r = 0, 1, ... */
  rc_gear gear;       /* current (closed-clutch) gear */
  rc_gear target;     /* preselected gear */
  double w_cc, w_oc;  /* [rad/s] */
  double T_oil;       /* [degC]; NAN with oil: none (scenario.T_oil holds) */
  double v;           /* vehicle speed [m/s] */
  double w_oc_ratio;  /* w_oc / w_cc of the event [-]: cycle.w_oc_ratio, or
                       * cycle.w_oc_ratio_up for an upshift when given */
  double ratio_step;  /* i_target / i_current [-]: w_oc / w_cc at which the gear
                       * is already synchronous */
  bool reversed;      /* synchronized against its shift's direction: an upshift
                       * whose gear turns slower than the sleeve (w_oc_ratio below
                       * the ratio step: sped up, as in a downshift), or a
                       * downshift whose gear turns faster */
} rc_cycle_event;

/* the events of a cycle (malloc'ed; rc_cycle_events_free) */
typedef struct rc_cycle_events {
  int n;
  rc_cycle_event *e;
  double cycle_km;    /* distance of one cycle (trapezoidal) [km] */
  double km;          /* of all repeats [km] */
  double period;      /* t_last - t_first + dt_first [s] */
} rc_cycle_events;

/* true when the file or its base chain has a cycle: section */
rc_status rc_cycle_has(const char *path, bool *has, rc_diag *diag);

/* read and check the cycle: section of the file at path (and its base chain, an
 * outer file's key replacing the base's): unknown keys, values, units, ranges,
 * n_down < n_up, per_gear gears and keys (numeric, known, not set by the cycle),
 * their values in the key's range. A file without the section is an error. */
rc_status rc_cycle_read(const char *path, rc_cycle_spec *out, rc_diag *diag);

/* check the spec against the loaded parameter set's spreads: no spread on a
 * key the cycle sets (the gears, w_cc, w_oc, t_cmd, and T_oil with a warm-up; the
 * error names them all), no spread on a per_gear key. Each target gear's model
 * with its per_gear values is checked by rc_check_cycle_models (params/rc_check.h),
 * which runs this first */
rc_status rc_cycle_check(const rc_cycle_spec *spec, const rc_spread_set *spread,
                         rc_diag *diag);

/* read a speed trace CSV: '#' lines are comments, the first other line the
 * header naming t_s and v_kmh (any order, other columns ignored); t strictly
 * increasing, v finite and >= 0, at least 2 rows; errors name file:line */
rc_status rc_cycle_trace_read(const char *path, rc_cycle_trace *out, rc_diag *diag);
void rc_cycle_trace_free(rc_cycle_trace *t);

/* the events of the trace under spec with the gear ratios of p (SPEC 10) */
rc_status rc_cycle_events_make(const rc_cycle_spec *spec, const rc_params *p,
                               const rc_cycle_trace *trace, rc_cycle_events *out,
                               rc_diag *diag);
void rc_cycle_events_free(rc_cycle_events *ev);

/* put event ev into p: its scenario (gears, w_cc, w_oc, T_oil when it has one,
 * t_cmd 0, engage) and the per_gear values of its target gear */
void rc_cycle_apply(const rc_cycle_spec *spec, const rc_cycle_event *ev, rc_params *p);

/* print one ` --set 'path=value unit'` option: the value (the shortest text that
 * reads back to it, rc_units_exact) in parameter id's documented unit, the unit
 * written out (none for "-" and "steps") */
void rc_cycle_print_set(FILE *out, const char *path, rc_param_id id, double value);

/* print the `--set key=value` options (with a leading space each) that make a
 * `railcal sim` of the cycle file run event ev: its per_gear values and scenario,
 * every number exact (rc_units_exact) with its unit */
void rc_cycle_print_sets(FILE *out, const rc_cycle_spec *spec, const rc_cycle_event *ev);

/* the Markdown table of the keys of the section (docs/cycle.md) */
void rc_cycle_write_reference(FILE *out);

#endif

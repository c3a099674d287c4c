/* rc_controller.h - the transmission control unit (SPEC 5).
 *
 * The controller sees only its sensors (rc_sensors): time, rail position, closed
 * and open clutch speeds. It has no access to the plant state: its own state
 * machine runs from those signals alone (thesis Figure 51). It is sampled every
 * n_ctrl plant steps and its output current is held in between. */
#ifndef RC_CONTROLLER_H
#define RC_CONTROLLER_H

#include <stdbool.h>
#include <stdint.h>

#include "core/rc_model.h"

/* longest speed history of the speed_crossing start [controller samples] */
#define RC_SLOPE_MAX RC_SLOPE_WINDOW_MAX

/* what the TCU measures at one sample (all it ever sees of the plant) */
typedef struct rc_sensors {
  double t;     /* time [s] */
  double x;     /* true rail position before sensor noise [m] */
  double w_cc;  /* closed-clutch speed [rad/s] */
  double w_oc;  /* open-clutch speed [rad/s] */
} rc_sensors;

/* PI controller state */
typedef struct rc_pi {
  double Iacc;  /* integral of the error [m s] */
} rc_pi;

typedef struct rc_controller {
  rc_ctrl_state state;      /* current TCU state */
  double I;                 /* output current, held between samples [A] */
  long n_samples;           /* controller samples so far (noise counter) */
  uint64_t seed;            /* noise stream key */
  uint64_t sample;          /* noise stream: Monte-Carlo sample index */

  /* command */
  bool commanded;           /* the preselection command has been issued */
  double t_request;         /* request time t_cmd [s] */
  double t_command;         /* command time [s] */

  /* measurement */
  double x_m;               /* measured position [m] */
  double x_m_prev;          /* previous measured position [m] */
  double v_est;             /* filtered rail speed [m/s] */
  double dw_m;              /* measured w_sl - w_tg [rad/s] */

  /* state bookkeeping */
  rc_pi pi;                 /* integrator of the active PI */
  long j;                   /* index of the current sample, from 0 at reset */
  double t_state;           /* entry time of the current state [s] */
  long j_state;             /* its sample */
  bool trig_on;             /* override trigger condition holding */
  long j_trig_start;        /* since this sample */
  double I_override_entry;  /* INDEX output when OVERRIDE was entered [A] */
  bool abort_checked;       /* the fly_desync abort check has run */

  /* speed_crossing: measured speed history, one entry per sample */
  int hist_n, hist_head;
  double hist_w_sl[RC_SLOPE_MAX];  /* [rad/s] */
  double hist_w_tg[RC_SLOPE_MAX];  /* [rad/s] */
  double dw_prev;           /* w_sl - w_tg at the previous sample [rad/s] */
} rc_controller;

/* reset for a run; seed and sample key the position noise stream */
void rc_controller_reset(const rc_model *m, rc_controller *c, uint64_t seed, uint64_t sample);

/* one controller sample: measure, run the state machine, return the current [A] */
double rc_controller_sample(const rc_model *m, rc_controller *c, const rc_sensors *s);

/* one PI update with clamping anti-windup (exposed for tests): error e [m],
 * gains Kp [A/m], Ki [A/(m s)], sample time h [s], limit I_max [A] */
double rc_pi_update(rc_pi *pi, double e, double Kp, double Ki, double h, double I_max);

/* standard normal number number `counter` of stream (seed, sample) */
double rc_gauss(uint64_t seed, uint64_t sample, uint64_t counter);

#endif

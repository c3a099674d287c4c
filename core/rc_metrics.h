/* rc_metrics.h - the metrics stage of a run: the one writer of rc_result.
 *
 * The plant reports what happened in a step (rc_plant_events), the run loop adds
 * the force, the controller state and the command; rc_metrics_step() turns
 * that into the metrics of SPEC 6 and keeps the bookkeeping they need (phase
 * times, first-only records, the stall clock). */
#ifndef RC_METRICS_H
#define RC_METRICS_H

#include <stdbool.h>

#include "core/rc_model.h"
#include "core/rc_plant.h"

struct rc_result;

typedef struct rc_metrics {
  bool commanded;        /* phase times count from the command */
  double t_phase;        /* entry time of the current phase [s] */
  double t_in[RC_PHASE_COUNT_]; /* time spent in each phase after the command [s] */
  bool blocking_known;   /* blocking safety recorded */
  bool index_known;      /* index margin at contact onset recorded */
  bool index_min_known;  /* a non-stalled contact step's margin recorded */
  bool stall_open;       /* a P4 stall is going on since t_stall_start */
  double t_stall_start;  /* start of that stall [s] */
  long n_stall;          /* its steps so far */
  long n_stall_max;      /* the longest continuous P4 stall so far [plant steps] */
  double dw_p2;          /* |w_sl - w_tg| at the start of P2 (latest entry) [rad/s] */
} rc_metrics;

/* the failure outcomes (SPEC 8: every simulated sample that did not engage), as
 * a set of outcome bits (1u << outcome): the default failure set of a study */
#define RC_OUTCOME_BIT(o) (1u << (unsigned)(o))
#define RC_FAILURE_ALL                                                               \
  (RC_OUTCOME_BIT(RC_OUTCOME_BLOCKOUT) | RC_OUTCOME_BIT(RC_OUTCOME_SYNC_FAIL) |     \
   RC_OUTCOME_BIT(RC_OUTCOME_EARLY_UNBLOCK) | RC_OUTCOME_BIT(RC_OUTCOME_DESYNC_ABORT) | \
   RC_OUTCOME_BIT(RC_OUTCOME_TIMEOUT) | RC_OUTCOME_BIT(RC_OUTCOME_NUMERIC))

/* how a run ended, for the failure margin (SPEC 8.1), in step counts */
typedef struct rc_margin_end {
  rc_outcome outcome;
  unsigned failure_set;  /* failure outcomes of the study (RC_OUTCOME_BIT); 0: RC_FAILURE_ALL */
  long n_engage;         /* plant steps from the command to the end */
  long n_max, n_block;   /* t_max, t_block [plant steps] */
  long n_stall_max;      /* longest continuous P4 stall [plant steps] */
  double dw_p2;          /* |w_sl - w_tg| at the start of P2 [rad/s] */
  double dw_end;         /* |w_sl - w_tg| at the end [rad/s] */
  double x_in, x_end;    /* engaged and final sleeve position [m] */
} rc_margin_end;

/* the failure margin g of SPEC 8.1: > 0 for a success, <= 0 for a failure of
 * the study's set (a failure outside it is a success with g = 1); NaN for a run
 * that did not end (NONE) or was not simulated (INVALID) */
double rc_margin(const rc_margin_end *e);

/* what the metrics stage sees of one step */
typedef struct rc_metrics_input {
  double t;                     /* start of the step [s] */
  bool command;                 /* the command was issued at t */
  double F;                     /* shift force of the step [N] */
  rc_ctrl_state ctrl;           /* controller state after its sample */
  const rc_plant_events *plant; /* the plant step, NULL when it did not run */
} rc_metrics_input;

/* reset the bookkeeping and the result: every metric 0, or NaN until defined;
 * z is the wrapped alignment of the run [m] */
void rc_metrics_reset(rc_metrics *mx, struct rc_result *r, double z);

/* the metrics of one step; returns RC_OUTCOME_BLOCKOUT when an indexing stall
 * has lasted longer than t_block, else RC_OUTCOME_NONE */
rc_outcome rc_metrics_step(const rc_model *m, rc_metrics *mx, struct rc_result *r,
                           const rc_metrics_input *in);

/* close the run at t_end [s] in phase `phase` with outcome o after `steps`
 * plant steps: phase times, engagement time, end; the margin from e (its
 * outcome, n_stall_max and dw_p2 are filled in here) */
void rc_metrics_finish(rc_metrics *mx, struct rc_result *r, rc_phase phase, rc_outcome o,
                       double t_end, long steps, rc_margin_end *e);

#endif

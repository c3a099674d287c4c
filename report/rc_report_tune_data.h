/* rc_report_tune_data.h - the rows of a tuning run's tune_* tables as the report
 * holds them: read by report/rc_report_tune.c, drawn by
 * report/rc_report_tune_plots.c, written as HTML by report/rc_report_tune_html.c.
 * Not a public interface (that is report/rc_report_tune.h). */
#ifndef RC_REPORT_TUNE_DATA_H
#define RC_REPORT_TUNE_DATA_H

#include <stdbool.h>

#include "report/rc_report_tune.h"

#define RC_TUNE_MAX_GAINS 64
#define RC_TUNE_MAX_STAGES 8
#define RC_TUNE_MAX_VAL 8
#define RC_TUNE_MAX_CON 64
#define RC_TUNE_MAX_FRONT 40

typedef struct rc_tune_gain {
  char *key, *unit;
  char state[16];  /* the controller state that uses it ("" in an older database) */
  double lower, upper, start, tuned;
  double samples;  /* samples of the tuning set that ran its state (NaN: not recorded) */
  int hist_col; /* its column in tune_history, or -1 */
} rc_tune_gain;

typedef struct rc_tune_val {
  char set[24], gains[16];
  long n;
  double objective, mean, p95, bo, lo, hi;
} rc_tune_val;

/* a row of tune_constraints */
typedef struct rc_tune_con {
  int idx;
  char metric[32], stat[16], unit[16], bound_text[64], set[24], gains[16];
  double bound, value, margin;
  int ok;
} rc_tune_con;

/* a row of tune_points */
typedef struct rc_tune_pt {
  char point[64], set[24], gains[16];
  double weight, objective, mean, p95, bo, hi;
  long n;
  int ok;
} rc_tune_pt;
#define RC_TUNE_MAX_PT_ROWS 64

/* a row of tune_sync: can the point synchronize at all */
typedef struct rc_tune_sy {
  char point[64], file[256], from[48], reason[1024];
  int feasible;
  double drag, cone, current, pressure, force;
} rc_tune_sy;

/* a row of tune_front (i 0: the start gains) */
typedef struct rc_tune_fr {
  int i, feasible;
  char metric[32], stat[16], unit[16];
  double bound, objective, value, val_objective, val_value;
} rc_tune_fr;

/* the row of tune_rare: validation.rare's estimate of the tuned gains */
typedef struct rc_tune_ra {
  char file[512], failures[128], end[32], command[4096];
  long n_level, seed, model_runs, levels, complete, reached;
  double p0, p, lo, hi, cov, cov_lineage, dof, wall;
} rc_tune_ra;

struct rc_rep_tune {
  /* tune_run's columns by name: text */
  int n_run;
  char *run_name[16], *run_text[16];
  int n_gains;
  rc_tune_gain gain[RC_TUNE_MAX_GAINS];
  long n_hist, cap_hist;
  double *eval, *obj, *mean, *p95, *bo, *g; /* g: n_hist x n_gains */
  double *viol; /* the largest normalized constraint violation (> 0: infeasible; NaN: none) */
  int *stage;
  int n_stages;
  char stage_name[RC_TUNE_MAX_STAGES][32];
  int n_val;
  rc_tune_val val[RC_TUNE_MAX_VAL];
  int n_con_rows;
  rc_tune_con con[RC_TUNE_MAX_CON];
  int n_pt_rows;
  rc_tune_pt pt[RC_TUNE_MAX_PT_ROWS];
  int n_fr;
  rc_tune_fr fr[RC_TUNE_MAX_FRONT];
  int n_sy;
  rc_tune_sy sy[RC_TUNE_MAX_VAL];
  int n_ra;                         /* 1 with validation.rare */
  rc_tune_ra ra;
  int n_warn;                       /* rows of tune_warnings (the messages, without
                                     * "warning: "; an older database has none) */
  char warn[RC_TUNE_MAX_VAL][512];
  bool oom;
};

/* a text column of tune_run ("param_file", "status"), NULL when absent */
const char *rc_tune_run(const rc_rep_tune *t, const char *name);

/* the vehicles of a drive-cycle tune's tuning set (tune_run.vehicles): its
 * sample sets are the events of vehicles; 0 for any other tune (or an older
 * database without the column) */
long rc_tune_vehicles(const rc_rep_tune *t);

/* the validation row of a sample set and gains, or NULL */
const rc_tune_val *rc_tune_val_of(const rc_rep_tune *t, const char *set, const char *gains);

/* the constraint row of idx, set and gains, or NULL */
const rc_tune_con *rc_tune_con_of(const rc_rep_tune *t, int idx, const char *set,
                                  const char *gains);

/* an evaluation that met every constraint (an older history without the
 * violation column, or a run without constraints: every one) */
bool rc_tune_feasible(const rc_rep_tune *t, long i);

/* the best feasible evaluation (the optimizer's choice), -1 when none is */
long rc_tune_best_feasible(const rc_rep_tune *t);

#endif

/* rc_tune_run.h - the tuning workflow (docs/tune.md): load the parameter file
 * with its spread: and tune: sections, build the fixed sample set and the
 * independent validation set, run the optimizer over the first, evaluate the
 * starting and the tuned gains on both, and write the overlay, the DCM file,
 * the history CSV and (optionally) the tune tables of a database.
 *
 * Any front end calls it in three steps, so that it can put its own options
 * into the spec between reading and resolving it:
 *
 *   rc_tune_job_load     read the files (parameters, spreads, tune: section)
 *   ... the caller changes job->spec (rc_tune_spec_set_origin names the source)
 *   rc_tune_job_prepare  resolve the spec and configure the optimizer
 *   rc_tune_job_run      the run and its outputs, into an rc_tune_outcome
 *
 * The job prints nothing but its progress line (to job->progress). A stop
 * request (*job->stop set, from a signal handler say) ends the optimization
 * with the best gains so far, which are then validated and written.
 *
 * Every evaluation is committed to the database (tune_history and its exact
 * tune_replay row) before the next one starts. With job->resume the database
 * of an interrupted or killed tune is reopened (refused unless it is the same
 * job: the text that rc_tune_job_fingerprint hashes): the same optimizer runs from the start with the same
 * seed, each evaluation whose number and gains (bit for bit) are stored is
 * answered from the database, the first one not stored is simulated and
 * appended: the result is the uninterrupted run's. A requested point that is
 * not the stored one (another railcal binary) stops the run, exit 2. */
#ifndef RC_TUNE_RUN_H
#define RC_TUNE_RUN_H

#include <signal.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "optimize/rc_optim.h"
#include "optimize/rc_tune.h"
#include "optimize/rc_tune_front.h"
#include "optimize/rc_tune_out.h"
#include "optimize/rc_tune_sync.h"
#include "params/rc_params.h"
#include "params/rc_spread.h"
#include "params/rc_tune_spec.h"

typedef struct rc_tune_job rc_tune_job;

/* called once the sample sets are built and the outputs open, before the first
 * evaluation (a front end prints its banner) */
typedef void (*rc_tune_start_fn)(void *user, const rc_tune_job *job);

struct rc_tune_job {
  /* set by rc_tune_job_load (owned by the job) */
  const char *file;             /* the tuned parameter file */
  rc_param_set *set;            /* its parameters */
  rc_spread_set *spread;        /* its spreads */
  rc_tune_spec *spec;           /* its tune: section (the caller may change it) */
  rc_optim *opt;                /* set by rc_tune_job_prepare */
  int n_pts;                    /* operating points (spec->n_pts), loaded by prepare */
  rc_param_set *pt_set[RC_TUNE_PTS_MAX];
  rc_spread_set *pt_spread[RC_TUNE_PTS_MAX];
  /* set by rc_tune_job_prepare: the synchronization check of each point ([0]
   * the file itself without points); an infeasible point is not tuned (its
   * figures are evaluated for the record), all of them infeasible is an error */
  int n_sync;
  rc_tune_sync sync[RC_TUNE_PTS_MAX];
  int n_infeasible;
  /* with tune.vehicles, [0] is the file's own scenario, which the cycle does not
   * run: it refuses nothing and counts in no n_infeasible; the cycle's events
   * are checked here, each at its gears, speeds and T_oil (optimize/rc_tune_sync.h),
   * and only all of them infeasible refuses the run */
  bool has_cycle_sync;
  rc_tune_sync_events cycle_sync;
  /* set by rc_tune_job_prepare with tune.vehicles: the drive cycle whose events
   * are the sample sets (optimize/rc_tune_cycle.h; NULL: none) */
  struct rc_tune_cycle *cycle;
  /* set by the caller before rc_tune_job_run */
  const char *out;              /* the tuned overlay */
  const char *dcm;              /* the DCM file */
  const char *history;          /* the convergence history CSV */
  const char *db;               /* the database for the tune tables (NULL: none) */
  bool force;                   /* replace existing out, dcm and history files */
  bool resume;                  /* continue the interrupted tune in db (rewrites out, dcm,
                                 * history from the start) */
  int threads;                  /* OpenMP threads (>= 1) */
  volatile sig_atomic_t *stop;  /* set asynchronously to stop the optimizer (NULL: none) */
  int raise_signal;             /* a test seam (RAILCAL_TEST_SIGNAL, docs/testing.md): this
                                 * signal raised once on the process as soon as evaluation
                                 * raise_at (1-based) is in the history (0: none) */
  uint64_t raise_at;
  FILE *progress;               /* progress line (NULL: none) */
  bool progress_tty;            /* redraw one line (terminal) or a line every few seconds */
  rc_tune_start_fn on_start;    /* NULL: none */
  void *user;
  const char *exe, *version;    /* the program name of reproduce commands, railcal's
                                   version (NULL: "railcal", "") */
};

/* where a run failed: the front end tells bad input from a failure while running */
typedef enum rc_tune_stage {
  RC_TUNE_AT_SETUP = 0,    /* building the sample sets or opening the outputs */
  RC_TUNE_AT_OPTIMIZER,    /* the optimizer failed or stopped before any evaluation */
  RC_TUNE_AT_RUN           /* writing the history, validating or writing the outputs */
} rc_tune_stage;

/* what a run did */
typedef struct rc_tune_outcome {
  rc_tune_stage failed_at;      /* when rc_tune_job_run did not return RC_OK */
  const char *status;           /* done | interrupted | failed (as in the database) */
  bool stopped;                 /* ended by the stop request */
  rc_optim_result res;          /* evaluations, wall time, reason, best */
  int best_eval;                /* the best evaluation (1-based) */
  int replayed;                 /* evaluations answered from the database (--resume) */
  int committed;                /* evaluations committed in the database (--db; 0: none) */
  double *start, *tuned;        /* spec->n gains each (owned by the job) */
  rc_tune_summary sum;          /* before and after on both sample sets */
  /* with operating points: each one's figures, [in_before, in_after,
   * val_before, val_after][point] */
  rc_tune_figures pt[4][RC_TUNE_PTS_MAX];
  double t_val;                 /* s, the validation */
  /* validation.rare: the subset simulation of the tuned gains (owned by the job;
   * NULL: not asked for, or not run because a stop ended the optimization) */
  const struct rc_tune_rare *rare;
} rc_tune_outcome;

/* a new job (zeroed) that reads file: parameters, spreads, tune: section; every
 * error names file, line and key */
rc_status rc_tune_job_load(rc_tune_job **out, const char *file, rc_diag *diag);

/* resolve the (possibly changed) spec and configure its optimizer */
rc_status rc_tune_job_prepare(rc_tune_job *job, rc_diag *diag);

/* the tuning run and its outputs */
rc_status rc_tune_job_run(rc_tune_job *job, rc_tune_outcome *res, rc_diag *diag);

/* the trade-off front of the objective against the constraint of f (chosen by
 * rc_tune_front_resolve) after a successful rc_tune_job_run (first), which is
 * the front's first point, at the bound as given: f->k - 1 more calibrations at
 * the bounds of rc_tune_front_bound, each warm-started from the last tuned gains
 * with the spec's algorithm and budget, into f->pts. Each point is written as an
 * overlay and a DCM file (rc_tune_front_path of out and dcm); with a database
 * the rows go to tune_front. */
rc_status rc_tune_job_front(rc_tune_job *job, const rc_tune_outcome *first, rc_tune_front *f,
                            rc_diag *diag);

/* the fingerprint of a prepared job (16 hex digits into out, size >= 17): the
 * effective parameters and spreads of the file and of every operating point,
 * every option of the tune: section, the tunables, constraints and weights. The
 * ranks of an MPI job compare it before the run (a different file on a node). */
void rc_tune_job_fingerprint(const rc_tune_job *job, char *out, size_t size);

/* the optimizer's algorithm, normalized ("CRS2_LM+BOBYQA"), after prepare */
const char *rc_tune_job_algorithm(const rc_tune_job *job);

void rc_tune_job_free(rc_tune_job *job);

#endif

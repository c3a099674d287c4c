/* rc_tune_store.h - the tables of a tuning run in an SQLite file (`tune --db`):
 * their names, layout and SQL, the contract between the tuner (optimize/rc_tune_db,
 * which turns its figures into these rows) and the report (report/rc_report_tune):
 *
 *   tune_run(id INTEGER PRIMARY KEY, param_file TEXT, algorithm TEXT,
 *            seed INTEGER, samples INTEGER, objective_kind TEXT, started TEXT,
 *            finished TEXT, status TEXT)
 *       one row (id 1): the tuned file as given, the normalized algorithm
 *       ("CRS2_LM+BOBYQA"), the seed and size of the fixed sample set, mean |
 *       p95 | cvar95, start and end time (ISO 8601 UTC, finished NULL while
 *       running), status running | done | interrupted | failed
 *   tune_gains(key TEXT, unit TEXT, lower REAL, upper REAL, start REAL, tuned REAL,
 *              state TEXT, samples_in_state INTEGER, at_bound TEXT)
 *       one row per tunable in the spec's order, values in the key's documented
 *       unit (SI for every tunable); tuned NULL until the run ends; state the
 *       controller state that uses it, samples_in_state how many samples of the
 *       tuning set ran it with the tuned gains and at_bound lower | upper | NULL,
 *       both set at the end
 *   tune_history(eval INTEGER PRIMARY KEY, stage TEXT, objective REAL,
 *                mean_t_engage REAL, p95_t_engage REAL, blockout_rate REAL,
 *                violation REAL, "<key>" REAL ...)
 *       one row per evaluation as it happens (eval 1-based; stage "start" or the
 *       optimizer stage's algorithm, e.g. "CRS2_LM"); objective and times in s;
 *       NULL for undefined figures (no engaged sample, infeasible gains); one
 *       column per tunable named by its key ("controller.presync.Kp")
 *   tune_validation(sample_set TEXT, gains TEXT, n INTEGER, objective REAL,
 *                   mean_t_engage REAL, p95_t_engage REAL, blockout_rate REAL,
 *                   blockout_lo REAL, blockout_hi REAL)
 *       four rows: sample_set in_sample | validation, gains before | after
 *   tune_constraints(idx INTEGER, metric TEXT, stat TEXT, unit TEXT, bound REAL,
 *                    bound_text TEXT, sample_set TEXT, gains TEXT, value REAL,
 *                    margin REAL, ok INTEGER)
 *       only with constraints: (written at the end): four rows per constraint
 *       (idx its place in the spec), value the statistic (SI, NULL when no
 *       sample defines it), margin bound - value, ok 1 when it holds
 *   tune_points, tune_front, tune_sync: see their writers below
 *   tune_resume(key TEXT PRIMARY KEY, value TEXT)
 *       written with the run row: format (RC_TUNE_STORE_FORMAT) and inputs (the
 *       job's inputs as text, optimize/rc_tune_run.h): what `tune --resume` compares
 *   tune_replay(eval INTEGER PRIMARY KEY, x BLOB, f BLOB)
 *       one row per evaluation, committed with its history row: the gains and
 *       what the evaluation returned, each double as its 8 bytes (little-endian
 *       IEEE 754 bits: -0.0 and NaN kept), so a resumed tune answers it bit for bit
 *
 * The file is opened like every railcal database (busy timeout, WAL mode); each
 * write is one transaction. An existing file is refused when it already has any
 * tune_ table (a second tuning run: never overwritten), otherwise the tables are
 * added (a tuning next to a sweep's tables). A new file gets no application id;
 * it is built whole (tables, run, gains and resume rows) under a private name
 * beside path (".NAME.tune-PID"), locked, and linked into place only if nothing
 * is there yet: of two tunes creating the same new file at once one gets it,
 * the other finds it existing (refused naming the first's pid while that one
 * runs, else as holding a tuning run) and removes only its private file; a
 * kill leaves no file at path or a complete one that --resume continues.
 * Numbers that are not finite are stored as NULL. */
#ifndef RC_TUNE_STORE_H
#define RC_TUNE_STORE_H

#include <stdbool.h>
#include <stdint.h>

#include "core/rc_status.h"
#include "params/rc_tune_spec.h"

/* the tables' names, for the writer and the reader (report/rc_report_tune.c) */
#define RC_TUNE_RUN_TABLE "tune_run"
#define RC_TUNE_GAINS_TABLE "tune_gains"
#define RC_TUNE_HISTORY_TABLE "tune_history"
#define RC_TUNE_VALIDATION_TABLE "tune_validation"
#define RC_TUNE_CONSTRAINTS_TABLE "tune_constraints"
#define RC_TUNE_POINTS_TABLE "tune_points"
#define RC_TUNE_FRONT_TABLE "tune_front"
#define RC_TUNE_SYNC_TABLE "tune_sync"
#define RC_TUNE_RARE_TABLE "tune_rare"
#define RC_TUNE_WARNINGS_TABLE "tune_warnings"
#define RC_TUNE_RESUME_TABLE "tune_resume"
#define RC_TUNE_REPLAY_TABLE "tune_replay"

/* the layout of tune_resume and tune_replay (a resume compares it) */
#define RC_TUNE_STORE_FORMAT "1"

typedef struct rc_tune_store rc_tune_store;

/* the figures of one set of gains on one sample set, as the tables hold them */
typedef struct rc_tune_store_figs {
  int64_t n;                               /* samples */
  double objective;                        /* s */
  double mean_t_engage, p95_t_engage;      /* s */
  double blockout_rate;                    /* - */
  double blockout_lo, blockout_hi;         /* 95 % Wilson interval, - */
  double con_value[RC_TUNE_CON_MAX];       /* each constraint's statistic (SI) */
  double con_margin[RC_TUNE_CON_MAX];      /* bound - value (SI) */
  bool con_ok[RC_TUNE_CON_MAX];            /* value <= bound */
  bool con_all_ok;                         /* every constraint holds */
} rc_tune_store_figs;

/* create the tables in path (a new file, or one without tune tables), the run
 * row (status running), the gains rows (tuned NULL) and tune_resume (inputs:
 * the job's inputs as text, NULL: ""); state[i] names the controller state that
 * uses tunable i. Create and reopen take the writer's lock of batch
 * (results/rc_store_impl.h) until rc_tune_store_close: a file another railcal
 * process writes, or reads without write access, is refused (RC_ERR_IO, its
 * pid named) */
rc_status rc_tune_store_create(const char *path, const char *param_file, const char *algorithm,
                               const rc_tune_spec *spec, const char *const *state,
                               const char *inputs, rc_tune_store **out, rc_diag *diag);

/* path is the file this process linked into place as a new database (the same
 * device and inode): what the caller may remove again when the run could not
 * be set up; never a file another process made (a lost race) */
bool rc_tune_store_made(const char *path);

/* test seam: NULL, or called while rc_tune_store_create makes a new file, at
 * "built" (the private file complete and closed, nothing linked to path yet)
 * and "linked" (the file at path, locked, its connection not yet open): a test
 * pauses a process there while another creates or opens the same path */
extern void (*rc_tune_store_create_seam)(const char *point);

/* the evaluations of an interrupted tune: n of them, 1 .. n */
typedef struct rc_tune_store_replay {
  int n;
  int n_x, n_f;      /* gains and figures per evaluation */
  double *x;         /* n * n_x gains, documented units */
  double *f;         /* n * n_f figures as the evaluation returned them */
} rc_tune_store_replay;
void rc_tune_store_replay_free(rc_tune_store_replay *r);

/* reopen the database of an interrupted tune (`tune --resume`): refused (the
 * message says what differs: "cannot resume PATH: ...") unless it holds a tune
 * that did not finish (status running, interrupted or failed) of the same
 * format, sample set (spec->samples, spec->seed), algorithm, objective and
 * inputs text. Its stored evaluations into *rep (n_f figures each); the rows
 * of the end (validation, constraints, points, front, sync, rare, the tuned
 * gains) removed and the status running again, in one transaction: the run
 * goes on as if it had never stopped */
rc_status rc_tune_store_reopen(const char *path, const rc_tune_spec *spec, const char *algorithm,
                               const char *inputs, int n_f, rc_tune_store **out,
                               rc_tune_store_replay *rep, rc_diag *diag);

/* one history row: eval, stage, objective, aux = mean and p95 t_engage [s] and
 * the block-out rate, the violation (NaN: none), the n gains x; with f (n_f
 * figures as the evaluation returned them) its tune_replay row in the same
 * transaction */
rc_status rc_tune_store_history(rc_tune_store *t, int eval, const char *stage, double objective,
                                const double aux[3], double violation, const double *x,
                                const double *f, int n_f, rc_diag *diag);

/* the end, in one transaction: per tunable the tuned value, the samples that ran
 * its state and at_bound (< 0 lower, > 0 upper, 0 none); the four validation rows
 * (in_sample before, after, validation before, after) and with constraints the
 * tune_constraints rows; status and end time */
rc_status rc_tune_store_finish(rc_tune_store *t, const double *tuned, const int64_t *in_state,
                               const int *at_bound, const rc_tune_store_figs f[4],
                               const char *status, rc_diag *diag);

/* with operating points: tune_points(point TEXT, file TEXT, weight REAL,
 * sample_set TEXT, gains TEXT, n INTEGER, objective REAL, mean_t_engage REAL,
 * p95_t_engage REAL, blockout_rate REAL, blockout_lo REAL, blockout_hi REAL,
 * constraints_ok INTEGER), four rows per point: f[set][point] */
rc_status rc_tune_store_points(rc_tune_store *t, const rc_tune_spec *spec,
                               const rc_tune_store_figs f[4][RC_TUNE_PTS_MAX], rc_diag *diag);

/* one point of a trade-off front */
typedef struct rc_tune_store_front_row {
  double bound;                /* the constraint's bound (SI; NaN: the start gains) */
  double objective, value;     /* on the sample set: objective [s], constraint value (SI) */
  double val_objective, val_value;  /* the same on the validation set */
  bool feasible;               /* every constraint holds on the sample set */
  const char *overlay;         /* the tuned overlay file, NULL for the start */
} rc_tune_store_front_row;

/* a trade-off front against constraint con: tune_front(i INTEGER, metric TEXT,
 * stat TEXT, unit TEXT, bound REAL, objective REAL, value REAL, val_objective
 * REAL, val_value REAL, feasible INTEGER, overlay TEXT), rows[i] as row i (the
 * start gains as i = 0) */
rc_status rc_tune_store_front(rc_tune_store *t, const rc_tune_spec *spec, int con,
                              const rc_tune_store_front_row *rows, int n, rc_diag *diag);

/* the synchronization check of one operating point */
typedef struct rc_tune_store_sync_row {
  bool feasible;
  double drag, clutch_drag, other_drag, cone_max;  /* N m */
  double current;                                  /* A */
  const char *current_from;                        /* what limits it */
  double pressure;                                 /* Pa */
  double force;                                    /* N */
  double mu_c;                                     /* - */
  double w_sync;                                   /* rad/s */
  const char *reason;
} rc_tune_store_sync_row;

/* tune_sync(point TEXT, file TEXT, feasible INTEGER, drag REAL, clutch_drag REAL,
 * other_drag REAL, cone_max REAL, current REAL, current_from TEXT, pressure REAL,
 * force REAL, mu_c REAL, w_sync REAL, reason TEXT), one row per operating point
 * (n of them; without points one, point NULL, file the tuned file) */
rc_status rc_tune_store_sync(rc_tune_store *t, const rc_tune_spec *spec, const char *file,
                             int n, const rc_tune_store_sync_row *rows, rc_diag *diag);

/* the rare-event estimate after the tune (validation.rare, optimize/rc_tune_rare.h):
 * tune_rare(file TEXT, failures TEXT, n_level INTEGER, p0 REAL, proposal REAL,
 * max_levels INTEGER, target_cov REAL, seed INTEGER, complete INTEGER, reached
 * INTEGER, end_ TEXT, p REAL, lo REAL, hi REAL, cov REAL, cov_max REAL, cov_lineage
 * REAL, dof REAL, model_runs INTEGER, runs INTEGER, levels INTEGER, wall REAL,
 * command TEXT), one row: the tuned overlay it ran on, the options, the estimate
 * with its 95 % interval and the `railcal rare` command that reproduces it; its
 * levels and states are the rare_ tables of the same file (results/rc_rare_store.h) */
typedef struct rc_tune_store_rare_row {
  const char *file, *failures;      /* the overlay; "" every failure outcome */
  int64_t n_level, seed;
  double p0, proposal, target_cov;
  int max_levels;
  bool complete, reached;
  const char *end;                  /* reached | max_levels | stalled | going */
  double p, lo, hi, cov, cov_max, cov_lineage, dof;
  int64_t model_runs;
  int runs, levels;
  double wall;                      /* s */
  const char *command;
} rc_tune_store_rare_row;
rc_status rc_tune_store_rare(rc_tune_store *t, const rc_tune_store_rare_row *r, rc_diag *diag);

/* a warning on one set of figures (written at the end, after finish):
 * tune_warnings(sample_set TEXT, gains TEXT, kind TEXT, n INTEGER, min REAL, max
 * REAL, message TEXT), one row per warning; kind "blocking_assumption" (the
 * validation of the tuned gains assumes a ring that could not block:
 * batch/rc_blocking.h), n the samples that define the figure, min and max its
 * range, message the line as the terminal prints it (without "warning: ") */
rc_status rc_tune_store_warning(rc_tune_store *t, const char *sample_set, const char *gains,
                                const char *kind, int64_t n, double min, double max,
                                const char *message, rc_diag *diag);

/* set only the status and end time (a failed run) */
rc_status rc_tune_store_set_status(rc_tune_store *t, const char *status, rc_diag *diag);

void rc_tune_store_close(rc_tune_store *t);

#endif

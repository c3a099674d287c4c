/* rc_tune_db.h - a tuning run's record in its SQLite file (`--db`): the tuner's
 * figures (optimize/rc_tune.h) turned into the rows of the tune_ tables, whose
 * names, layout and SQL are results/rc_tune_store.h. Every writer accepts a NULL
 * db (no --db given) and then does nothing. */
#ifndef RC_TUNE_DB_H
#define RC_TUNE_DB_H

#include "optimize/rc_optim.h"
#include "optimize/rc_tune.h"
#include "optimize/rc_tune_sync.h"
#include "params/rc_tune_spec.h"
#include "results/rc_tune_store.h"

typedef struct rc_tune_db rc_tune_db;

/* create the tables in path (a new file, or one without tune tables) and the
 * run row (status running) and gains rows (tuned NULL) */
rc_status rc_tune_db_create(const char *path, const char *param_file, const char *algorithm,
                            const rc_tune_spec *spec, rc_tune_db **out, rc_diag *diag);

/* the figures of an evaluation kept for a resume: objective, constraint, aux */
#define RC_TUNE_DB_REPLAY_F (2 + RC_OPTIM_AUX)

/* create the tables as rc_tune_db_create, with the job's inputs text (what a
 * resume compares); or with resume, reopen the database of an interrupted tune
 * (results/rc_tune_store.h: rc_tune_store_reopen) and its stored evaluations
 * into *rep (NULL-safe to free with rc_tune_store_replay_free) */
rc_status rc_tune_db_open(const char *path, const char *param_file, const char *algorithm,
                          const rc_tune_spec *spec, const char *inputs, bool resume,
                          rc_tune_db **out, rc_tune_store_replay *rep, rc_diag *diag);

/* one history row, and its tune_replay row (the point's rc_optim_eval) in the
 * same transaction */
rc_status rc_tune_db_history(rc_tune_db *db, const rc_optim_point *p, const char *stage,
                             rc_diag *diag);

/* the end: tuned values, the four validation rows (in_sample before, after,
 * validation before, after), status and end time, in one transaction */
rc_status rc_tune_db_finish(rc_tune_db *db, const double *tuned,
                            const rc_tune_figures *in_before, const rc_tune_figures *in_after,
                            const rc_tune_figures *val_before, const rc_tune_figures *val_after,
                            const char *status, rc_diag *diag);

/* with operating points: the table tune_points(point TEXT, file TEXT, weight
 * REAL, sample_set TEXT, gains TEXT, n INTEGER, objective REAL, mean_t_engage
 * REAL, p95_t_engage REAL, blockout_rate REAL, blockout_lo REAL, blockout_hi
 * REAL, constraints_ok INTEGER), four rows per point; f[set][point] as
 * rc_tune_outcome.pt (four rows of sets; a pointer, not f[4][..]: gcc 12 under
 * ASan misjudged the array parameter's size) */
rc_status rc_tune_db_points(rc_tune_db *db, const rc_tune_spec *spec,
                            rc_tune_figures (*f)[RC_TUNE_PTS_MAX], rc_diag *diag);

/* a trade-off front: tune_front(i INTEGER, metric TEXT, stat TEXT, unit TEXT,
 * bound REAL, objective REAL, value REAL, val_objective REAL, val_value REAL,
 * feasible INTEGER, overlay TEXT), one row per point (i 1-based), and the start
 * gains as i = 0 (bound NULL) */
struct rc_tune_front_point;
rc_status rc_tune_db_front(rc_tune_db *db, const rc_tune_spec *spec, int con,
                           const rc_tune_figures *start_in, const rc_tune_figures *start_val,
                           const struct rc_tune_front_point *pts, int k, rc_diag *diag);

/* the synchronization check (optimize/rc_tune_sync.h): tune_sync(point TEXT,
 * file TEXT, feasible INTEGER, drag REAL, clutch_drag REAL, other_drag REAL,
 * cone_max REAL, current REAL, current_from TEXT, pressure REAL, force REAL,
 * mu_c REAL, w_sync REAL, reason TEXT), one row per operating point (n of
 * them; without points one, point NULL, file the tuned file); with events (a
 * drive-cycle tune: the summary of its events' check, the worst event's
 * figures) one more row after them, point NULL; torques in N m, current A,
 * pressure Pa, force N, w_sync rad/s */
rc_status rc_tune_db_sync(rc_tune_db *db, const rc_tune_spec *spec, const char *file, int n,
                         const rc_tune_sync *sync, const rc_tune_sync *events, rc_diag *diag);

/* the rare-event estimate after the tune: its row of tune_rare */
rc_status rc_tune_db_rare(rc_tune_db *db, const rc_tune_store_rare_row *row, rc_diag *diag);

/* a warning on the figures of sample_set ("validation") and gains ("after"): its
 * row of tune_warnings (kind "blocking_assumption", the range r, the message
 * without "warning: ") */
rc_status rc_tune_db_warning(rc_tune_db *db, const char *sample_set, const char *gains,
                             const char *kind, const rc_blocking_range *r, const char *message,
                             rc_diag *diag);

/* set only the status and end time (a failed run) */
rc_status rc_tune_db_set_status(rc_tune_db *db, const char *status, rc_diag *diag);

void rc_tune_db_close(rc_tune_db *db);

#endif

/* rc_tune_db.h - the tables of a tuning run in an SQLite file (`--db`), the
 * contract with the report layer:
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
 *       controller state that uses it (rc_tune_state_names), samples_in_state
 *       how many samples of the tuning set ran it with the tuned gains and
 *       at_bound lower | upper | NULL (rc_tune_at_bound), both set at the end
 *   tune_history(eval INTEGER PRIMARY KEY, stage TEXT, objective REAL,
 *                mean_t_engage REAL, p95_t_engage REAL, blockout_rate REAL,
 *                "<key>" REAL ...)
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
 *
 * The file is opened like every railcal database (rc_store_open_db: busy
 * timeout, WAL mode); each write is one transaction. An existing file is
 * refused when it already has any tune_ table (a second tuning run: never
 * overwritten), otherwise the tables are added (a tuning next to a sweep's
 * tables). A new file gets no application id. */
#ifndef RC_TUNE_DB_H
#define RC_TUNE_DB_H

#include "optimize/rc_optim.h"
#include "optimize/rc_tune.h"
#include "optimize/rc_tune_sync.h"
#include "params/rc_tune_spec.h"

/* the tables' names, for the writer here and the reader (report/rc_report_tune.c) */
#define RC_TUNE_RUN_TABLE "tune_run"
#define RC_TUNE_GAINS_TABLE "tune_gains"
#define RC_TUNE_HISTORY_TABLE "tune_history"
#define RC_TUNE_VALIDATION_TABLE "tune_validation"
#define RC_TUNE_CONSTRAINTS_TABLE "tune_constraints"
#define RC_TUNE_POINTS_TABLE "tune_points"
#define RC_TUNE_FRONT_TABLE "tune_front"
#define RC_TUNE_SYNC_TABLE "tune_sync"

typedef struct rc_tune_db rc_tune_db;

/* create the tables in path (a new file, or one without tune tables) and the
 * run row (status running) and gains rows (tuned NULL) */
rc_status rc_tune_db_create(const char *path, const char *param_file, const char *algorithm,
                            const rc_tune_spec *spec, rc_tune_db **out, rc_diag *diag);

/* one history row */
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
 * rc_tune_outcome.pt */
rc_status rc_tune_db_points(rc_tune_db *db, const rc_tune_spec *spec,
                            rc_tune_figures f[4][RC_TUNE_PTS_MAX], rc_diag *diag);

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
 * them; without points one, point NULL, file the tuned file); torques in N m,
 * current A, pressure Pa, force N, w_sync rad/s */
rc_status rc_tune_db_sync(rc_tune_db *db, const rc_tune_spec *spec, const char *file, int n,
                         const rc_tune_sync *sync, rc_diag *diag);

/* set only the status and end time (a failed run) */
rc_status rc_tune_db_set_status(rc_tune_db *db, const char *status, rc_diag *diag);

void rc_tune_db_close(rc_tune_db *db);

#endif

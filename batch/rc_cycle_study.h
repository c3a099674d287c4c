/* rc_cycle_study.h - drive-cycle studies (SPEC 10): N vehicles, each driving the
 * events of a cycle, run on the batch engine (rc_batch_run with a job list) into
 * a results database, and the fleet's answers.
 *
 * Job k of a study of N vehicles and E events per vehicle is event e = k mod E of
 * vehicle i = k / E. Vehicle i's parts (every spread input but scenario.z) are
 * the Monte-Carlo point of index i (Philox key seed, counter (i, 2^63 + input
 * j)); event e of vehicle i has the sample id s = i 2^32 + e: its z is the
 * Monte-Carlo point of index s (input 0) and its sensor noise the stream (seed,
 * s). So a job depends only on (seed, i, e): bit-identical over thread counts,
 * resume points and the engine (lanes or scalar), and `railcal sim FILE --set
 * ... --seed S --sample s` reproduces it.
 *
 * The database is a sweep's (results/rc_store.h) with these inputs per row:
 * cycle.vehicle, cycle.event, cycle.t [s], scenario.current_gear,
 * scenario.target_gear, scenario.w_cc [rad/s], scenario.w_oc [rad/s],
 * scenario.T_oil [degC], then the spread inputs (documented units); the fleet
 * answers go into its summary table (sections cycle, cycle_pair, cycle_oil,
 * cycle_gear, cycle_vehicle, cycle_failure). */
#ifndef RC_CYCLE_STUDY_H
#define RC_CYCLE_STUDY_H

#include <stdint.h>
#include <stdio.h>

#include "batch/rc_batch.h"
#include "batch/rc_blocking.h"
#include "batch/rc_sampler.h"
#include "params/rc_cycle.h"
#include "results/rc_tally.h"

/* inputs a row records before the spread's */
#define RC_CYCLE_INPUTS 8
/* most spread inputs of a cycle study */
#define RC_CYCLE_SPREAD_MAX (RC_SPREAD_MAX - RC_CYCLE_INPUTS)
/* most events per vehicle (the sample id holds e in 32 bits) */
#define RC_CYCLE_EVENTS_MAX 100000000
/* oil-temperature bins of the answers [degC wide] and their most */
#define RC_CYCLE_OIL_BIN 5.0
#define RC_CYCLE_OIL_BINS 40

/* the jobs of a study (read-only while it runs) */
typedef struct rc_cycle_jobs {
  const rc_param_set *nominal;
  const rc_spread_set *spread;
  const rc_cycle_spec *spec;
  const rc_cycle_events *ev;
  rc_sampler sampler;   /* mc over the spread's inputs, key seed */
  int z_input;          /* index of scenario.z in the spread, -1 when not spread */
  uint64_t vehicles;
  char fingerprint[64]; /* "events <hash>": the events and per_gear values (FNV-1a),
                         * the dist of cycle.event, so that --resume refuses a study
                         * whose cycle: section changed */
} rc_cycle_jobs;

/* set up the jobs of N vehicles; errors: too many spread inputs or events */
rc_status rc_cycle_jobs_init(rc_cycle_jobs *jobs, const rc_param_set *nominal,
                             const rc_spread_set *spread, const rc_cycle_spec *spec,
                             const rc_cycle_events *ev, uint64_t seed, uint64_t vehicles,
                             rc_diag *diag);

/* the rc_batch_job_fn of a study (user: the rc_cycle_jobs) */
bool rc_cycle_job(void *user, uint64_t k, rc_params *p, uint64_t *sample, rc_sample_row *row);

/* the study's inputs into meta (keys, units; the distributions of the spread) */
void rc_cycle_meta(const rc_cycle_jobs *jobs, rc_run_meta *meta);
/* the keep mode into meta (after rc_cycle_meta), with the store's tally bins */
void rc_cycle_meta_keep(const rc_cycle_jobs *jobs, rc_keep_mode keep, rc_run_meta *meta);

/* print the `railcal sim` command that reproduces job k bit for bit: exe, the
 * cycle file, the command line's --set overrides, the vehicle's parts, the
 * event's z and scenario, --seed and --sample */
void rc_cycle_print_command(FILE *out, const char *exe, const char *file,
                            const char *const *sets, int n_sets, const rc_cycle_jobs *jobs,
                            uint64_t k);

/* a count with its rate and 95 % Wilson interval */
typedef struct rc_cycle_rate {
  long k, n;
  double rate, lo, hi;
} rc_cycle_rate;

/* per target gear over the fleet */
typedef struct rc_cycle_gear {
  long events;               /* of all vehicles */
  double E_cycle_mean;       /* friction work per cycle, mean over vehicles [J] */
  double E_cycle_lo, E_cycle_hi; /* its 95 % interval (normal, over vehicles) [J] */
  double E_cycle_p99;        /* p99 over vehicles [J] */
  double E_life_mean, E_life_p99; /* x life_km / cycle_km [J] */
  double P_f_peak;           /* largest peak friction power [W] */
  double t_engage_mean;      /* over the engaged events [s] */
} rc_cycle_gear;

/* the events synchronized against their shift's direction (rc_cycle_event
 * reversed: with SPEC 10's one w_oc_ratio, the upshifts whose ratio step
 * i_target/i_current is above it), per vehicle: their E_f, life and t_engage
 * figures are this assumption's, not a real upshift's */
typedef struct rc_cycle_direction {
  long events, reversed;                          /* per vehicle */
  long pair_events[RC_GEAR_COUNT_][RC_GEAR_COUNT_]; /* [current][target] */
  long pair_reversed[RC_GEAR_COUNT_][RC_GEAR_COUNT_];
  double step[RC_GEAR_COUNT_][RC_GEAR_COUNT_];    /* i_target / i_current [-] */
  double ratio[RC_GEAR_COUNT_][RC_GEAR_COUNT_];   /* w_oc / w_cc of the pair [-] */
  double w_oc_ratio, w_oc_ratio_up;               /* the cycle's (up NaN: absent) */
} rc_cycle_direction;

/* the direction counts of the events of spec */
void rc_cycle_direction_of(const rc_cycle_spec *spec, const rc_cycle_events *ev,
                           rc_cycle_direction *d);

/* the fleet's answers */
typedef struct rc_cycle_answers {
  uint64_t vehicles;
  long events;                  /* per vehicle */
  long simulated, invalid;      /* over the fleet */
  long outcome[RC_OUTCOME_COUNT_];
  rc_cycle_rate per_event;      /* failures / simulated events */
  rc_cycle_rate pair[RC_GEAR_COUNT_][RC_GEAR_COUNT_]; /* [current][target] */
  int n_oil;                    /* oil bins (0: no T_oil) */
  double oil_lo[RC_CYCLE_OIL_BINS];
  rc_cycle_rate oil[RC_CYCLE_OIL_BINS]; /* [oil_lo, oil_lo + RC_CYCLE_OIL_BIN) */
  rc_cycle_rate cycle_fail;     /* cycles (vehicle x repeat) with a failed event */
  double per_1000km, per_1000km_lo, per_1000km_hi; /* failures per 1000 km */
  double km;                    /* per vehicle (all repeats) */
  double cycle_km, life_km;
  rc_cycle_gear gear[RC_GEAR_COUNT_];
  rc_blocking_range blocking;   /* blocking_safety over the simulated events */
  bool enforce_blocking;        /* synchronizer.enforce_blocking of the study: with
                                   blocking < 1 the text and JSON warn (rc_blocking.h) */
  bool has_direction;           /* dir is known (not in a summary read back): the text
                                   prints a line (and with reversed events a table per
                                   gear pair), the JSON "direction" */
  rc_cycle_direction dir;       /* the events against their shift's direction */
} rc_cycle_answers;

/* the answers as text, as JSON (one object), as summary rows into a store */
void rc_cycle_answers_text(FILE *out, const rc_cycle_answers *a);
void rc_cycle_answers_json(FILE *out, const rc_cycle_answers *a);
/* the summary rows of the answers and then extra[0 .. n_extra) (the reproduction
 * commands of failed events, say) replace the store's summary table */
rc_status rc_cycle_answers_store(rc_store *s, const rc_cycle_answers *a,
                                 const rc_summary_row *extra, size_t n_extra, rc_diag *diag);

/* the reproduction commands of the first failed events (summary section
 * cycle_failure): "vehicle:event" and the `railcal sim` command of each */
#define RC_CYCLE_FAILED_SHOWN 10
typedef struct rc_cycle_failed_list {
  int n;
  char id[RC_CYCLE_FAILED_SHOWN][48];
  char command[RC_CYCLE_FAILED_SHOWN][4096];
} rc_cycle_failed_list;

/* the answers (and, failed not NULL, the failed events' commands) that
 * rc_cycle_answers_store wrote, read back from the store's summary table;
 * *found false when it holds no cycle answers (a sweep, an unfinished study) */
rc_status rc_cycle_answers_from_summary(rc_store *s, rc_cycle_answers *a,
                                        rc_cycle_failed_list *failed, bool *found,
                                        rc_diag *diag);

/* per target gear from the exact sums over the N vehicles of their work per cycle W
 * [J] and W^2 [J^2] and over the t_n engaged events of t_engage [s]: the mean work
 * with its 95 % interval and over life_km, the mean t_engage (the p99 and P_f_peak
 * are the caller's). The same bits for any order or split of the vehicles, so
 * --keep all, --keep failures and a merge of shards agree (shared by the study's
 * files) */
void rc_cycle_gear_moments(rc_cycle_gear *g, uint64_t N, const rc_xsum *W, const rc_xsum *W2,
                           const rc_xsum *t_engage, long t_n, double life_km, double cycle_km);

/* ---- --keep failures: the running tallies (batch/rc_cycle_study_tally.c) ----
 * Every answer but the p99 over vehicles from counts and sums kept while the rows
 * go by in index order (cfg->rows_seen), so that memory does not grow with the
 * fleet: per outcome, gear pair and oil bin the counts, per target gear the exact
 * sums (results/rc_tally.h: rc_xsum) of the vehicles' friction work per cycle and
 * its square, the largest P_f_peak, the exact sum of t_engage; the vehicle in
 * progress. The --keep all answers use the same exact sums, so every answer but
 * the p99 is the same bits; the p99 is not known (NaN: it needs every vehicle's
 * work, --keep all). Tallies of disjoint sets of whole vehicles add
 * (rc_cycle_tally_add) to the tally of their union, bit for bit: the merge of
 * the shards of a study. */
#define RC_CYCLE_REPEAT_MAX 1000
typedef struct rc_cycle_tally_gear {
  long events;            /* simulated events of the gear */
  rc_xsum W_sum, W_sum2;  /* exact sums over the closed vehicles of their work per
                           * cycle [J] and of its square [J^2] */
  double P_max;           /* largest P_f_peak [W] (NaN: none) */
  rc_xsum t_sum;          /* exact sum of t_engage of the engaged events [s] */
  long t_n;
  double W_cur;           /* the vehicle in progress [J] */
} rc_cycle_tally_gear;

typedef struct rc_cycle_tally {
  const rc_cycle_spec *spec;
  const rc_cycle_events *ev;
  uint64_t vehicles;
  uint64_t next;          /* rows seen: jobs [0, next) */
  uint64_t closed;        /* vehicles whose events are all seen */
  long outcome[RC_OUTCOME_COUNT_];
  long simulated, invalid;
  rc_cycle_rate per_event, cycle_fail;
  rc_cycle_rate pair[RC_GEAR_COUNT_][RC_GEAR_COUNT_];
  int n_oil;
  double oil_lo[RC_CYCLE_OIL_BINS];
  rc_cycle_rate oil[RC_CYCLE_OIL_BINS];
  rc_cycle_tally_gear gear[RC_GEAR_COUNT_];
  bool cur_fail[RC_CYCLE_REPEAT_MAX]; /* cycles of the vehicle in progress that failed */
  rc_blocking_range blocking;         /* blocking_safety of the simulated events */
  bool enforce_blocking;              /* the nominal set's (from the jobs) */
} rc_cycle_tally;

/* an empty tally of the study (oil bins from the events' temperatures, or with
 * oil: none from scenario.T_oil or its spread's bounds) */
void rc_cycle_tally_init(rc_cycle_tally *t, const rc_cycle_jobs *jobs);
/* count rows (cfg->rows_seen; user: the tally); they continue jobs [0, next) */
void rc_cycle_tally_rows(void *user, const rc_sample_row *rows, size_t n);
/* the answers of a tally that has seen every row */
void rc_cycle_tally_answers(const rc_cycle_tally *t, rc_cycle_answers *a);
/* t += u: u a tally of the same study over other whole vehicles (a shard) */
void rc_cycle_tally_add(rc_cycle_tally *t, const rc_cycle_tally *u);
/* the tally as summary rows (section cycle_tally) into rows[0 ..), at most
 * RC_CYCLE_TALLY_ROWS (an exact sum a row per nonzero limb); and read back from a
 * store's summary (*found false when it holds none, or one of an older layout;
 * the tally t was initialized for the same study) */
#define RC_CYCLE_TALLY_ROWS (19 + RC_OUTCOME_COUNT_ + 2 * RC_GEAR_COUNT_ * RC_GEAR_COUNT_ + \
                             2 * RC_CYCLE_OIL_BINS + RC_GEAR_COUNT_ * (4 + 3 * RC_XSUM_LIMBS) + \
                             RC_CYCLE_REPEAT_MAX)
/* a row's name: "gear.limb" or a number (room for two ints) */
#define RC_CYCLE_TALLY_NAME 24
size_t rc_cycle_tally_put(const rc_cycle_tally *t, rc_summary_row *rows,
                          char (*names)[RC_CYCLE_TALLY_NAME]);
rc_status rc_cycle_tally_get(rc_store *s, rc_cycle_tally *t, bool *found, rc_diag *diag);

/* what the reproduction commands of a study name: the railcal executable, the
 * cycle file and the command line's --set overrides */
typedef struct rc_cycle_repro {
  const char *exe, *file;
  const char *const *sets;
  int n_sets;
} rc_cycle_repro;

/* the summary table of a finished study (or shard, or merge of shards): the
 * answers a, the `railcal sim` commands of the first RC_CYCLE_FAILED_SHOWN failed
 * events of the store (also printed on show, when not NULL) and, with --keep
 * failures, the tally */
rc_status rc_cycle_summary_write(rc_store *st, const rc_cycle_jobs *jobs, const rc_cycle_repro *r,
                                 const rc_cycle_answers *a, const rc_cycle_tally *tally,
                                 FILE *show, rc_diag *diag);

/* read the rows of a finished study from its store and compute the answers
 * (enforce_blocking from the store's effective parameters) */
rc_status rc_cycle_answers_read(rc_store *s, const rc_cycle_spec *spec, const rc_cycle_events *ev,
                                uint64_t vehicles, rc_cycle_answers *a, rc_diag *diag);

#endif

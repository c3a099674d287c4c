/* rc_tune_spec.h - the `tune:` section of a parameter file (SPEC 5, 8): which
 * controller keys `railcal tune` may change and within which bounds, the
 * objective, the optimizer and its stopping criteria, the fixed sample set and
 * the validation set.
 *
 *   tune:
 *     objective: mean            # mean | p95 | cvar95 of t (t_engage, or t_penalty
 *                                #   for a sample that did not engage)
 *     t_penalty: 1.0             # s (default solver.t_max)
 *     w_blockout: 1.0            # s per unit block-out rate, added to the objective
 *     max_blockout_rate: 0.0     # optional: the constraint blockout_rate <= this
 *     algorithm: CRS2_LM+BOBYQA  # GLOBAL+LOCAL or one name (see optimize/rc_optim.h)
 *     maxeval: 200               # evaluations of the objective (0: no limit)
 *     maxtime: 0                 # s of wall time (0: no limit)
 *     xtol: 1.0e-4               # stop when a step moves less than this fraction of
 *                                #   every tunable's range (0: off)
 *     ftol_abs: 0                # s: stop when the objective improves less (0: off)
 *     global_share: 0.6          # share of maxeval and maxtime for the global stage
 *     population: 0              # population of the global stage (0: NLopt's default)
 *     samples: 400               # the fixed sample set (common random numbers) ...
 *     seed: 1                    # ... its seed
 *     plan: lhs                  # ... and plan: mc | lhs | sobol
 *     optimizer_seed: 1          # nlopt_srand seed (default: seed)
 *     validation: {samples: 2000, seed: 2, plan: mc}
 *     tunables:
 *       controller.presync.Kp: {lower: 10, upper: 200}     # start: the file's value
 *       controller.index.Ki: {lower: 0, upper: 1.0e5, start: 20000}
 *
 * The options, their units, defaults and ranges are the rows of rc_tune_table.h
 * (`railcal params keys tune` prints them). Every key is optional except
 * tunables (at least one). Numbers are in the key's
 * documented unit unless they carry a unit ("500 ms", "2 mm"). Tunables are the
 * real-valued controller keys of SPEC 5 only: Kp and Ki of presync, unblock,
 * index, ret and single_pi; sync I_sync0, I_sync, t_ramp; override I_override,
 * v_trig, t_trig; presync dx1, unblock dx3, index dx4. A tunable may be written
 * dotted (controller.presync.Kp: {...}) or nested (controller: {presync: {Kp:
 * {...}}}); `none` removes a tunable given by a base file.
 *
 * Over a base chain the entries merge key by key: an outer file replaces the
 * value of the same key (tunables attribute by attribute: an outer
 * `controller.presync.Kp: {upper: 300}` keeps the base's lower and start).
 *
 * rc_tune_spec_read checks everything that does not need the parameter values:
 * unknown keys, malformed values, a key that is not a tunable, a bound outside
 * the key's range, lower >= upper, a given start outside its bounds, integer
 * ranges. rc_tune_spec_resolve then completes and checks the spec against the
 * loaded parameter set and spreads: the default starts (the file's effective
 * value, which must lie within the bounds), the default t_penalty, a tunable
 * that is also spread, each tunable at each bound (the rest at its start) must
 * give a valid parameter set, the validation set must be independent (another
 * seed, not sobol) and at least as large as the sample set. Every error names
 * FILE:LINE: tune.KEY (or the command-line option that set the value). */
#ifndef RC_TUNE_SPEC_H
#define RC_TUNE_SPEC_H

#include <stdbool.h>
#include <stdint.h>

#include "core/rc_sim.h"
#include "params/rc_params.h"
#include "params/rc_spread.h"
#include "params/rc_tune_table.h"

/* size of a TEXT option (the algorithm name) with its terminating zero */
#define RC_TUNE_TEXT_MAX 64

/* most tunables of one tuning run (the SPEC 5 list has 19) */
#define RC_TUNE_MAX 19

/* the statistic of t over the sample set */
typedef enum rc_tune_stat {
  RC_TUNE_MEAN,   /* mean */
  RC_TUNE_P95,    /* 95 % quantile (rc_quantile_sorted, type 7) */
  RC_TUNE_CVAR95  /* mean of the ceil(N/20) largest values */
} rc_tune_stat;

/* "mean", "p95", "cvar95", NULL */
extern const char *const rc_tune_stat_names[];

/* most constraints of one tuning run */
#define RC_TUNE_CON_MAX 16

/* the metrics a constraint may bound: the RC_RESULT_METRICS of a sample
 * (RC_TUNE_M_<field>), then the block-out rate of the set */
typedef enum rc_tune_metric {
#define RC_TUNE_METRIC_ID_(field, unit, text) RC_TUNE_M_##field,
  RC_RESULT_METRICS(RC_TUNE_METRIC_ID_)
#undef RC_TUNE_METRIC_ID_
  RC_TUNE_M_BLOCKOUT_RATE,
  RC_TUNE_M_FAILURE_RATE,        /* failures (not engaged) / simulated samples */
  RC_TUNE_M_CYCLE_FAILURE_RATE,  /* a cycle tune: cycles with a failed event / cycles */
  RC_TUNE_M_COUNT
} rc_tune_metric;

/* "t_engage", ..., "blockout_rate", "failure_rate", "cycle_failure_rate" and their
 * SI units; the last three are rates of the set (rate, upper95) */
extern const char *const rc_tune_metric_names[RC_TUNE_M_COUNT + 1];
extern const char *const rc_tune_metric_units[RC_TUNE_M_COUNT];

/* the statistic of a constraint: over the samples where the metric is finite
 * (mean, p50 .. p99 type-7 quantiles as batch's summary, max, cvar95 the mean of
 * the ceil(m/20) largest of the m finite values; the lower bounds min, p0.1, p1,
 * p5, see rc_tune_cstat_lower); for blockout_rate only rate
 * (the share of BLOCKOUT outcomes) and upper95 (the upper end of its 95 % Wilson
 * interval) */
#define RC_TUNE_CSTAT_LIST(X) \
  X(MEAN, "mean")            \
  X(P50, "p50")              \
  X(P90, "p90")              \
  X(P95, "p95")              \
  X(P99, "p99")              \
  X(MAX, "max")              \
  X(CVAR95, "cvar95")        \
  X(RATE, "rate")            \
  X(UPPER95, "upper95")      \
  X(MIN, "min")              \
  X(P0_1, "p0.1")            \
  X(P1, "p1")                \
  X(P5, "p5")
typedef enum rc_tune_cstat {
#define RC_TUNE_CSTAT_ID_(id, name) RC_TUNE_CS_##id,
  RC_TUNE_CSTAT_LIST(RC_TUNE_CSTAT_ID_)
#undef RC_TUNE_CSTAT_ID_
  RC_TUNE_CS_COUNT
} rc_tune_cstat;
extern const char *const rc_tune_cstat_names[RC_TUNE_CS_COUNT + 1];

/* the low statistics (min, p0.1, p1, p5) are lower bounds: the constraint is
 * statistic >= bound (a margin to keep, `margin: {p0.1: 0.05}`); the others
 * are upper bounds, statistic <= bound */
static inline bool rc_tune_cstat_lower(rc_tune_cstat s) {
  return s == RC_TUNE_CS_MIN || s == RC_TUNE_CS_P0_1 || s == RC_TUNE_CS_P1 || s == RC_TUNE_CS_P5;
}

/* one constraint statistic(metric) <= bound (SI, the metric's unit) */
typedef struct rc_tune_constraint {
  rc_tune_metric metric;
  rc_tune_cstat stat;
  double bound;
  char text[256];      /* the bound as written ("0.5 m/s") */
  char file[512];      /* where it was given */
  int line;
} rc_tune_constraint;

/* most operating points of one tuning run */
#define RC_TUNE_PTS_MAX 8

/* one operating point: a parameter file (with its spread: section) the shared
 * tunables are evaluated at, and its weight in the objective */
typedef struct rc_tune_point {
  char name[64];       /* its key below points: */
  char path[1024];     /* the file, resolved against the directory of the file that named it */
  double weight;       /* > 0 */
  char file[512];      /* where it was given */
  int line;
} rc_tune_point;

/* the options of the section (rc_tune_table.h), for where[]: RC_TK_<id> */
typedef enum rc_tune_key {
#define RC_TUNE_ID_(id, key, field, type, has, unit, def, lo, hi, flags, doc_default, help) \
  RC_TK_##id,
  RC_TUNE_TABLE(RC_TUNE_ID_)
#undef RC_TUNE_ID_
  RC_TK_COUNT
} rc_tune_key;

/* "objective", ..., "validation.plan": the key of each option below tune: */
extern const char *const rc_tune_key_names[RC_TK_COUNT];

/* one tunable; numbers in the key's documented unit (rc_param_infos[id].unit) */
typedef struct rc_tunable {
  rc_param_id id;
  double lower, upper;
  double start;        /* given, or the file's effective value once resolved */
  bool has_start;      /* start was given in the section */
  char file[512];      /* where the tunable was given (its first attribute) */
  int line;
} rc_tunable;

/* C type of each option type of the tune table (OPTREAL: the flag first) */
#define RC_TUNE_DECL_STAT(f, has) rc_tune_stat f;
#define RC_TUNE_DECL_REAL(f, has) double f;
#define RC_TUNE_DECL_OPTREAL(f, has) bool has; double f;
#define RC_TUNE_DECL_TEXT(f, has) char f[RC_TUNE_TEXT_MAX];
#define RC_TUNE_DECL_INT(f, has) int f;
#define RC_TUNE_DECL_I64(f, has) int64_t f;
#define RC_TUNE_DECL_PLAN(f, has) rc_plan f;
#define RC_TUNE_DECL_VALPLAN(f, has) rc_plan f;
#define RC_TUNE_DECL_FRONT(f, has) char f[RC_TUNE_TEXT_MAX];
#define RC_TUNE_DECL_FAILS(f, has) char f[RC_TUNE_TEXT_MAX];

/* the complete tuning specification: one field per option of the tune table
 * (see rc_tune_table.h for each one's key, unit, default and meaning; t_penalty
 * is NaN, optimizer_seed and val_seed -1 and val_samples 0 until resolved when
 * not given; algorithm "" is the default of rc_optim.h), then the tunables */
typedef struct rc_tune_spec {
#define RC_TUNE_FIELD_(id, key, field, type, has, unit, def, lo, hi, flags, doc_default, help) \
  RC_TUNE_DECL_##type(field, has)
  RC_TUNE_TABLE(RC_TUNE_FIELD_)
#undef RC_TUNE_FIELD_
  int n;                      /* tunables, in the order they first appear */
  rc_tunable t[RC_TUNE_MAX];
  int n_con;                  /* constraints: (constraints: and max_blockout_rate apart) */
  rc_tune_constraint con[RC_TUNE_CON_MAX];
  int n_pts;                  /* operating points (0: the file itself is the one point) */
  rc_tune_point pts[RC_TUNE_PTS_MAX];
  /* where each option was given: "file:line", "--samples", or "" (default) */
  char where[RC_TK_COUNT][600];
  char section_where[600];    /* "file:line" of the first tune: key, or the file */
  /* validation.rare given (`{}` or a key below it, not removed by `none`): a
   * subset-simulation estimate of the tuned gains' failure probability after
   * the tune (optimize/rc_tune_rare.h); rare_where: "file:line" where */
  bool rare;
  char rare_where[600];
} rc_tune_spec;

/* read and check the tune: section of the file at path and its base chain (see
 * the header comment). The defaults are set; the starts that are not given, the
 * default t_penalty, optimizer_seed, val_samples and val_seed wait for
 * rc_tune_spec_resolve. A file without a tune: section is an error. */
rc_status rc_tune_spec_read(const char *path, rc_tune_spec *out, rc_diag *diag);

/* record that a command-line option (e.g. "--maxeval") set option key: later
 * messages about it name the option */
void rc_tune_spec_set_origin(rc_tune_spec *spec, rc_tune_key key, const char *option);

/* complete and check the spec against the loaded parameter set (validated) and
 * its spreads: see the header comment */
rc_status rc_tune_spec_resolve(rc_tune_spec *spec, const rc_param_set *set,
                               const rc_spread_set *spread, rc_diag *diag);

/* print the Markdown table of the options of the section (key, unit, default,
 * meaning): the table in docs/tune.md */
void rc_tune_spec_write_reference(FILE *out);

/* check that an operating point's parameter file suits the spec: the same
 * controller mode as the tuned file (set; an error names the point's line), and
 * a tune: section in it, if any, valid and with the same tunables and bounds
 * (an error names the point file's own line, then the point and where it is
 * named). Defined in rc_check.c, beside the rest of a point's checks. */
rc_status rc_tune_spec_check_point(const rc_tune_spec *spec, int k, const rc_param_set *set,
                                   const rc_param_set *point_set, rc_diag *diag);

/* true when id is one of the SPEC 5 tunables */
bool rc_tune_is_tunable(rc_param_id id);

/* put the values x[0 .. spec->n) (documented units) into p */
void rc_tune_apply(const rc_tune_spec *spec, const double *x, rc_params *p);

#endif

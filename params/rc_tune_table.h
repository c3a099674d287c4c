/* rc_tune_table.h - the one list of the options of the tune: section (SPEC 5, 8).
 *
 * Each row declares an option once:
 *   X(id, key, field, type, has, unit, def, lo, hi, flags, doc_default, help)
 * id           RC_TK_<id>, the option's index (where[] of rc_tune_spec)
 * key          key below tune: ("validation.seed" is seed: under validation:)
 * field        member of struct rc_tune_spec that holds the value
 * type         STAT (mean | p95 | cvar95), REAL (a real with an optional unit),
 *              OPTREAL (a real, or none for no value: has says which), TEXT (a
 *              non-empty name), INT and I64 (whole numbers into int and int64_t),
 *              PLAN (mc | lhs | sobol), VALPLAN (mc | lhs: an independent set),
 *              FRONT (METRIC:STAT of a constraint, or none: ""), FAILS (a
 *              comma-separated list of failure outcomes: "" for every one)
 * has          OPTREAL: the bool member that is true when a value was given;
 *              empty for the other types
 * unit         the unit of a bare number ("-" dimensionless)
 * def          the default, a C expression stored before the section is read
 *              (NAN, -1, 0: resolved by rc_tune_spec_resolve, see the header)
 * lo, hi       range of a number (inclusive unless flags say RC_LO_OPEN /
 *              RC_HI_OPEN)
 * doc_default  the default column of the reference (Markdown)
 * help         the meaning column of the reference (Markdown)
 *
 * Everything else comes from this list: the enum, the key names, the fields of
 * rc_tune_spec, their defaults, the reader of each key and the table of
 * docs/tune.md (`railcal params keys tune`). */
#ifndef RC_TUNE_TABLE_H
#define RC_TUNE_TABLE_H

/* the largest seed: every whole number up to it is exact in a double */
#define RC_TUNE_SEED_MAX 9007199254740991.0

#define RC_TUNE_TABLE(X)                                                                   \
  X(OBJECTIVE, "objective", objective, STAT, , "-", RC_TUNE_MEAN, 0, 0, 0, "`mean`",       \
    "the statistic of t over the sample set: `mean`, `p95` (type-7 quantile, as "          \
    "`batch`), `cvar95` (mean of the ceil(N/20) largest)")                                 \
  X(T_PENALTY, "t_penalty", t_penalty, REAL, , "s", NAN, 0, 1e6, RC_LO_OPEN,               \
    "`solver.t_max`",                                                                      \
    "t of a sample that did not engage (block-out, sync failure, time-out, ...)")          \
  X(W_BLOCKOUT, "w_blockout", w_blockout, REAL, , "s", 1.0, 0, 1e6, 0, "1",                \
    "weight of the block-out rate in the objective")                                       \
  X(MAX_BLOCKOUT_RATE, "max_blockout_rate", max_blockout_rate, OPTREAL, has_max_blockout,  \
    "-", 0.0, 0, 1, 0, "none",                                                             \
    "the inequality constraint blockout_rate ≤ this, in [0, 1]; `none` removes a base "    \
    "file's")                                                                              \
  X(ALGORITHM, "algorithm", algorithm, TEXT, , "-", "", 0, 0, 0,                           \
    "`CRS2_LM+BOBYQA`; with the constraint `ISRES+COBYLA`", "see below")                   \
  X(MAXEVAL, "maxeval", maxeval, INT, , "-", 200, 0, 1e9, 0, "200",                        \
    "most evaluations, the start included; 0: no limit")                                   \
  X(MAXTIME, "maxtime", maxtime, REAL, , "s", 0.0, 0, 1e9, 0, "0",                         \
    "most wall time of the optimization; 0: no limit")                                     \
  X(XTOL, "xtol", xtol, REAL, , "-", 1e-4, 0, 1, RC_HI_OPEN, "1e-4",                       \
    "NLopt's `xtol_abs` on the scaled tunables")                                           \
  X(FTOL_ABS, "ftol_abs", ftol_abs, REAL, , "s", 0.0, 0, 1e6, 0, "0",                      \
    "NLopt's `ftol_abs` on the objective")                                                 \
  X(GLOBAL_SHARE, "global_share", global_share, REAL, , "-", 0.6, 0, 1,                    \
    RC_LO_OPEN | RC_HI_OPEN, "0.6",                                                        \
    "of GLOBAL+LOCAL: the global stage gets this share of maxeval and maxtime, the local " \
    "polish the rest")                                                                     \
  X(POPULATION, "population", population, INT, , "-", 0, 0, 1e6, 0, "0",                  \
    "population of CRS2_LM or ISRES (0: NLopt's default, 10(n+1) and 20(n+1)); at least "  \
    "n + 1")                                                                               \
  X(SAMPLES, "samples", samples, I64, , "-", 400, 1, 1e9, 0, "400",                        \
    "size of the fixed sample set")                                                        \
  X(SEED, "seed", seed, I64, , "-", 1, 0, RC_TUNE_SEED_MAX, 0, "1",                        \
    "seed of the fixed sample set")                                                        \
  X(PLAN, "plan", plan, PLAN, , "-", RC_PLAN_LHS, 0, 0, 0, "`lhs`",                        \
    "plan of the fixed sample set: `mc`, `lhs` or `sobol` (`railcal batch`'s plans)")      \
  X(OPTIMIZER_SEED, "optimizer_seed", optimizer_seed, I64, , "-", -1, 0, RC_TUNE_SEED_MAX, \
    0, "`seed`", "the seed of NLopt's random numbers")                                     \
  X(VAL_SAMPLES, "validation.samples", val_samples, I64, , "-", 0, 1, 1e9, 0,              \
    "max(2000, samples)", "at least `samples`")                                            \
  X(VAL_SEED, "validation.seed", val_seed, I64, , "-", -1, 0, RC_TUNE_SEED_MAX, 0,         \
    "seed + 1", "must differ from `seed`")                                                 \
  X(VAL_PLAN, "validation.plan", val_plan, VALPLAN, , "-", RC_PLAN_MC, 0, 0, 0, "`mc`",    \
    "`mc` or `lhs` (a Sobol set is the same whatever the seed: not independent)")          \
  X(FRONT, "front", front, FRONT, , "-", "", 0, 0, 0, "none",                              \
    "`METRIC:STAT` of a constraint (`v_ring:p99`): also tune the trade-off front against " \
    "it, as `--front` (which overrides it); `none` removes a base file's")                 \
  X(FRONT_SIZE, "front_size", front_size, INT, , "-", 5, 2, 32, 0, "5",                    \
    "calibrations on the front, 2 to 32, as `--front-size`")                               \
  X(RARE_N_LEVEL, "validation.rare.n_level", rare_n_level, I64, , "-", 1000, 10, 16777216, \
    0, "1000", "states per level of the subset simulation after the tune, as `railcal "     \
    "rare --n-level`")                                                                     \
  X(RARE_P0, "validation.rare.p0", rare_p0, REAL, , "-", 0.1, 0, 0.5, RC_LO_OPEN, "0.1",  \
    "conditional probability of a level, in (0, 0.5], as `--p0`")                         \
  X(RARE_PROPOSAL, "validation.rare.proposal", rare_proposal, REAL, , "-", 1.0, 0, 10,     \
    RC_LO_OPEN, "1", "the chains' step in standard normal units, in (0, 10], as "          \
    "`--proposal`")                                                                        \
  X(RARE_MAX_LEVELS, "validation.rare.max_levels", rare_max_levels, INT, , "-", 20, 1, 40, \
    0, "20", "levels of one run at most, 1 to 40, as `--max-levels`")                      \
  X(RARE_TARGET_COV, "validation.rare.target_cov", rare_target_cov, REAL, , "-", 0.0, 0,   \
    9.99, 0, "0", "independent runs until the CoV is at most this (0: one run), as "       \
    "`--target-cov`")                                                                      \
  X(RARE_SEED, "validation.rare.seed", rare_seed, I64, , "-", -1, 0, RC_TUNE_SEED_MAX, 0,  \
    "`validation.seed`", "seed of the chains and the sensor noise, as `--seed`")           \
  X(RARE_FAILURES, "validation.rare.failures", rare_failures, FAILS, , "-", "", 0, 0, 0,   \
    "every failure outcome", "the failure set of the margin, a comma-separated list of "   \
    "BLOCKOUT, SYNC_FAIL, EARLY_UNBLOCK, DESYNC_ABORT, TIMEOUT, NUMERIC, as `--failures`")  \
  X(VEHICLES, "vehicles", vehicles, I64, , "-", 0, 1, 2147483647.0, 0, "none",             \
    "tune over the file's drive cycle (its `cycle:` section): the fixed sample set is the " \
    "events of this many vehicles (seed `seed`), drawn as `railcal cycle --vehicles N`; "   \
    "not with `points`, `samples` or `plan`")                                              \
  X(VAL_VEHICLES, "validation.vehicles", val_vehicles, I64, , "-", 0, 1, 2147483647.0, 0,  \
    "`vehicles`", "of a cycle tune: the vehicles of the validation set, at least `vehicles`")

/* the structured entries of the section, read by their own code in
 * params/rc_tune_options.c; rows of the reference after the options:
 *   X(key, unit, doc_default, help) */
#define RC_TUNE_GROUP_TABLE(X)                                                             \
  X("tunables.KEY", "the key's", "(required)",                                            \
    "a SPEC 5 controller key to tune: `{lower: .., upper: .., start: ..}` (start: the "    \
    "file's value); at least one")                                                         \
  X("tunables.KEY.lower", "the key's", "(required)", "its lower bound, a number with an "  \
    "optional unit (`10 ms`)")                                                             \
  X("tunables.KEY.upper", "the key's", "(required)", "its upper bound, above `lower`")     \
  X("tunables.KEY.start", "the key's", "the file's value", "where the optimizer starts, "  \
    "within the bounds")                                                                   \
  X("constraints.METRIC.STAT", "the metric's", "none",                                    \
    "the constraint STAT(METRIC) ≤ this over each point's sample set: METRIC a metric "    \
    "of the result list, STAT `mean`, `p50`, `p90`, `p95`, `p99`, `max` or `cvar95`; a "   \
    "bound with the metric's unit (`0.5 m/s`, `90 J`); `none` removes a base file's. "     \
    "STAT `min`, `p0.1`, `p1` or `p5`: the constraint STAT(METRIC) ≥ this "                \
    "(`margin: {p0.1: 0.05}`, docs/rare.md)")                                             \
  X("constraints.blockout_rate.rate", "-", "none",                                        \
    "the constraint blockout_rate ≤ this, in [0, 1]")                                      \
  X("constraints.blockout_rate.upper95", "-", "none",                                     \
    "the upper end of the block-out rate's 95 % Wilson interval ≤ this (the sample set "   \
    "must be able to show it)")                                                            \
  X("points.NAME.file", "-", "(the file itself)",                                         \
    "an operating point: a parameter file (resolved against this file's directory) with " \
    "its spreads, the same `controller.mode` and tunables; tuned together, constraints at " \
    "every point")                                                                         \
  X("points.NAME.weight", "-", "1", "the point's weight in the objective, > 0")          \
  X("validation.rare", "-", "none",                                                        \
    "`{}` or any `validation.rare.*` key: after the tune, a subset-simulation estimate "  \
    "(`railcal rare`) of the tuned file's failure probability with the tuned gains; "     \
    "`none` removes a base file's")                                                         \
  X("constraints.failure_rate.rate", "-", "none",                                         \
    "the constraint failure_rate ≤ this: samples (events) that did not engage / simulated " \
    "ones; or `upper95`, its 95 % Wilson upper end")                                       \
  X("constraints.cycle_failure_rate.rate", "-", "none",                                   \
    "of a cycle tune: the share of cycles (vehicles x repeat) with a failed event ≤ this; " \
    "or `upper95`")

#endif

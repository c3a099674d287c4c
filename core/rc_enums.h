/* rc_enums.h - every enumeration of railcal and its names, from one list each.
 *
 * Each list is an X-macro: X(ENUM_SUFFIX, "name"). The enum, the name table and
 * the name lookup are generated from it, so a name can never drift from its value.
 * Names are the ones used in parameter files, JSON output and traces. */
#ifndef RC_ENUMS_H
#define RC_ENUMS_H

#include <stdbool.h>
#include <stddef.h>

/* plant phases (SPEC section 2) */
#define RC_PHASE_LIST(X) \
  X(NEUTRAL, "NEUTRAL")  \
  X(P1, "P1")            \
  X(P2, "P2")            \
  X(P3, "P3")            \
  X(FLY, "FLY")          \
  X(P4, "P4")            \
  X(ENGAGED, "ENGAGED")  \
  X(RETURN, "RETURN")

/* controller (TCU) states (SPEC section 5); IDLE waits for the request, WAIT for
 * the speed crossing of the sync-free start, SINGLE is the single_pi mode */
#define RC_CTRL_LIST(X)    \
  X(IDLE, "IDLE")          \
  X(WAIT, "WAIT")          \
  X(SINGLE, "SINGLE")      \
  X(PRESYNC, "PRESYNC")    \
  X(SYNC, "SYNC")          \
  X(UNBLOCK, "UNBLOCK")    \
  X(INDEX, "INDEX")        \
  X(OVERRIDE, "OVERRIDE")  \
  X(ENGAGED, "ENGAGED")    \
  X(RETURN, "RETURN")      \
  X(ABORT, "ABORT")

/* outcome of one run (SPEC section 6); NONE while the run is still going.
 * INVALID is no run: a sampled set that fails the parameter checks is not
 * simulated and is counted apart (SPEC section 8), neither engaged nor failed */
#define RC_OUTCOME_LIST(X)          \
  X(NONE, "NONE")                   \
  X(ENGAGED, "ENGAGED")             \
  X(BLOCKOUT, "BLOCKOUT")           \
  X(SYNC_FAIL, "SYNC_FAIL")         \
  X(EARLY_UNBLOCK, "EARLY_UNBLOCK") \
  X(DESYNC_ABORT, "DESYNC_ABORT")   \
  X(TIMEOUT, "TIMEOUT")             \
  X(NUMERIC, "NUMERIC")             \
  X(NEUTRAL, "NEUTRAL")             \
  X(INVALID, "INVALID")

/* clutch_drag.model */
#define RC_DRAG_MODEL_LIST(X)           \
  X(LIU_SIMPLIFIED, "liu_simplified")   \
  X(FULL, "full")                       \
  X(NONE, "none")

/* gearbox.inertia_reflection */
#define RC_REFLECTION_LIST(X) \
  X(THESIS, "thesis")         \
  X(KINEMATIC, "kinematic")

/* scenario.command */
#define RC_COMMAND_LIST(X) \
  X(ENGAGE, "engage")      \
  X(NEUTRAL, "neutral")

/* controller.mode */
#define RC_MODE_LIST(X)          \
  X(SUPERVISOR, "supervisor")    \
  X(SINGLE_PI, "single_pi")

/* controller.start */
#define RC_START_LIST(X)                 \
  X(COMMAND, "command")                  \
  X(SPEED_CROSSING, "speed_crossing")

/* sampling.plan: plain Monte-Carlo, Latin hypercube, Sobol; the Saltelli design
 * of Sobol indices (SPEC 8.3) from a scrambled Sobol or a Monte-Carlo point set;
 * stratified on z (SPEC 8.2) */
#define RC_PLAN_LIST(X)         \
  X(MC, "mc")                   \
  X(LHS, "lhs")                 \
  X(SOBOL, "sobol")             \
  X(SALTELLI, "saltelli")       \
  X(SALTELLI_MC, "saltelli_mc") \
  X(STRATIFIED, "stratified")

/* gears of the thesis' gearbox: odd on clutch K1, even and R on K2 */
#define RC_GEAR_LIST(X) \
  X(NONE, "0")          \
  X(1, "1")             \
  X(2, "2")             \
  X(3, "3")             \
  X(4, "4")             \
  X(5, "5")             \
  X(6, "6")             \
  X(7, "7")             \
  X(R, "R")

/* input shafts, for J_red */
#define RC_SHAFT_LIST(X) \
  X(ODD, "odd")          \
  X(EVEN, "even")

#define RC_ENUM_VALUE_(prefix, suffix, name) prefix##suffix,

#define RC_DECLARE_ENUM(type, prefix, LIST)                       \
  typedef enum type {                                             \
    LIST(RC_ENUM_X_##prefix)                                      \
    prefix##COUNT_                                                \
  } type;

#define RC_ENUM_X_RC_PHASE_(s, n) RC_PHASE_##s,
#define RC_ENUM_X_RC_CTRL_(s, n) RC_CTRL_##s,
#define RC_ENUM_X_RC_OUTCOME_(s, n) RC_OUTCOME_##s,
#define RC_ENUM_X_RC_DRAG_(s, n) RC_DRAG_##s,
#define RC_ENUM_X_RC_REFLECT_(s, n) RC_REFLECT_##s,
#define RC_ENUM_X_RC_CMD_(s, n) RC_CMD_##s,
#define RC_ENUM_X_RC_MODE_(s, n) RC_MODE_##s,
#define RC_ENUM_X_RC_START_(s, n) RC_START_##s,
#define RC_ENUM_X_RC_PLAN_(s, n) RC_PLAN_##s,
#define RC_ENUM_X_RC_GEAR_(s, n) RC_GEAR_##s,
#define RC_ENUM_X_RC_SHAFT_(s, n) RC_SHAFT_##s,

RC_DECLARE_ENUM(rc_phase, RC_PHASE_, RC_PHASE_LIST)
RC_DECLARE_ENUM(rc_ctrl_state, RC_CTRL_, RC_CTRL_LIST)
RC_DECLARE_ENUM(rc_outcome, RC_OUTCOME_, RC_OUTCOME_LIST)
RC_DECLARE_ENUM(rc_drag_model, RC_DRAG_, RC_DRAG_MODEL_LIST)
RC_DECLARE_ENUM(rc_reflection, RC_REFLECT_, RC_REFLECTION_LIST)
RC_DECLARE_ENUM(rc_command, RC_CMD_, RC_COMMAND_LIST)
RC_DECLARE_ENUM(rc_mode, RC_MODE_, RC_MODE_LIST)
RC_DECLARE_ENUM(rc_start, RC_START_, RC_START_LIST)
RC_DECLARE_ENUM(rc_plan, RC_PLAN_, RC_PLAN_LIST)
RC_DECLARE_ENUM(rc_gear, RC_GEAR_, RC_GEAR_LIST)
RC_DECLARE_ENUM(rc_shaft, RC_SHAFT_, RC_SHAFT_LIST)

/* an enumeration's names, for the parameter table: a NULL-terminated list */
extern const char *const rc_phase_names[];
extern const char *const rc_ctrl_state_names[];
extern const char *const rc_outcome_names[];
extern const char *const rc_drag_model_names[];
extern const char *const rc_reflection_names[];
extern const char *const rc_command_names[];
extern const char *const rc_mode_names[];
extern const char *const rc_start_names[];
extern const char *const rc_plan_names[];
extern const char *const rc_gear_names[];
extern const char *const rc_shaft_names[];

/* name of a value ("?" when out of range) */
const char *rc_phase_name(rc_phase v);
const char *rc_ctrl_state_name(rc_ctrl_state v);
const char *rc_outcome_name(rc_outcome v);

/* index of a name in a NULL-terminated list, or -1 */
int rc_enum_lookup(const char *const *names, const char *name);

/* the failure outcomes (SPEC 8.1: a simulated run that did not engage) as bits
 * 1 << outcome: BLOCKOUT, SYNC_FAIL, EARLY_UNBLOCK, DESYNC_ABORT, TIMEOUT,
 * NUMERIC (batch/rc_stats.h's rc_outcome_is_failure is this set) */
#define RC_OUTCOME_FAILURE_BITS                                                   \
  ((1u << RC_OUTCOME_BLOCKOUT) | (1u << RC_OUTCOME_SYNC_FAIL) |                   \
   (1u << RC_OUTCOME_EARLY_UNBLOCK) | (1u << RC_OUTCOME_DESYNC_ABORT) |           \
   (1u << RC_OUTCOME_TIMEOUT) | (1u << RC_OUTCOME_NUMERIC))

/* the one parse of a failure set (`--failures`, validation.rare.failures): a
 * comma-separated list of failure outcome names ("BLOCKOUT,SYNC_FAIL"; blanks
 * around a name are allowed) into bits 1 << outcome. false, with what is wrong
 * and what was expected in err, for a name that is no failure outcome, an
 * empty item (",,", a leading or trailing comma), a name given twice, or an
 * empty list */
bool rc_outcome_set_parse(const char *list, unsigned *set, char *err, size_t err_size);

/* the names of a set of outcomes, comma-separated, in outcome order ("" when empty) */
void rc_outcome_set_format(unsigned set, char *buf, size_t size);

/* shaft that carries a gear (odd gears on K1, even and R on K2) */
rc_shaft rc_gear_shaft(rc_gear g);

#endif

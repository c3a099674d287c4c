/* rc_check.h - everything a parameter file holds, loaded and checked at once:
 * what `railcal params check` runs, so that a file it calls valid is one that
 * sim, batch and tune accept too. */
#ifndef RC_CHECK_H
#define RC_CHECK_H

#include <stdbool.h>
#include <stdio.h>

#include "core/rc_model.h"
#include "params/rc_cycle.h"
#include "params/rc_params.h"
#include "params/rc_spread.h"
#include "params/rc_tune_spec.h"

/* largest Sobol sweep: GSL's sequence has 30 bits (batch/rc_sampler.c) */
#define RC_SOBOL_SAMPLES_MAX (1u << 30)

/* what a file holds, once checked (large: allocate it on the heap) */
typedef struct rc_file_check {
  rc_param_set set;    /* the parameters with the overrides (rc_params_load) */
  rc_model model;      /* its model (rc_model_build) */
  rc_spread_set spread; /* the spread: section (rc_spread_load) */
  bool has_tune;       /* the file or its base chain has a tune: section */
  rc_tune_spec tune;   /* then: read and resolved (rc_tune_spec_read, _resolve) */
  bool has_cycle;      /* the file or its base chain has a cycle: section */
  rc_cycle_spec cycle; /* then: read and checked (rc_cycle_read, _check), its speed
                        * trace read and its events made */
  int cycle_events;    /* the events of the cycle (all repeats) */
} rc_file_check;

/* a drive cycle's checks: rc_cycle_check (its keys and spreads), then each target
 * gear's model with its per_gear values through every check the same keys get at
 * top level (rc_params_validate, rc_check_physics nominal and at the spreads'
 * reach), a per_gear value blamed first, on its entry's line: "FILE:LINE:
 * cycle.per_gear.G.KEY: what (the model of target gear G)" */
rc_status rc_check_cycle_models(const rc_cycle_spec *spec, const rc_param_set *set,
                                const rc_spread_set *spread, rc_diag *diag);

/* the parameters and the spreads of the file at path with the overrides, as
 * sim, batch and tune read them (rc_params_load, then rc_spread_load): the one
 * load that batch, tune and `params check` share; errors name file, line, key.
 * Both the nominal set and the worst reach of the spreads must pass the physics
 * the ranges of single keys cannot say: a cone that releases, tan(alpha_c) >
 * mu_solid (model.md 4.5), a thin clutch oil film, h_cd < r2 - r1 (r_e - r1
 * for the full drag model), a cone film the ring's approach closes, h0 - h_min <=
 * x_ring sin(alpha_c), and grooves that leave the film its torque, K_CC > 0
 * (model.md 3.2); the spreads at their reach (rc_spread_reach), a normal's or
 * lognormal's refusal naming the 6-sd rule, its real probability and what to
 * write instead (rc_spread_reach_advice); then the warnings of the set and its
 * spreads (rc_params_warnings) go to rc_params_warn_to's file */
rc_status rc_file_load_run(const char *path, const char *const *overrides, int n_overrides,
                           rc_param_set *set, rc_spread_set *spread, rc_diag *diag);

/* operating point k of a resolved spec (spec->pts[k]) of the tuned file's set:
 * its parameters and spreads (rc_file_load_run), the same controller.mode, its
 * own tune: section (if any) valid and with the same tunables and bounds, and
 * none of the tunables spread. An error in the point's files names their
 * file:line:key (with the point and where it is named); one about the point as
 * a whole names the including file's line, tune.points.NAME.file. */
rc_status rc_tune_point_load(const rc_tune_spec *spec, int k, const rc_param_set *set,
                             rc_param_set *pset, rc_spread_set *pspread, rc_diag *diag);

/* load the file at path with the "key.path=value" (and "spread.key=dist")
 * overrides and check everything any command reads from it: the parameters
 * (rc_params_load: ranges, geometry, gears, steps), the model, the spread:
 * section (each distribution, each spread at both ends of its range and the
 * chamfer geometry over the whole ranges of the spreads together, as batch
 * does), the sampling: section as batch uses it (a sobol plan holds fewer than
 * 2^30 samples), when there is one, the tune: section (as tune reads and
 * resolves it) and, when there is one, the cycle: section (as cycle reads it,
 * with its speed trace and events). The first error goes to diag, naming file, line and key. */
rc_status rc_params_check_file(const char *path, const char *const *overrides, int n_overrides,
                               rc_file_check *out, rc_diag *diag);

/* ---- warnings: values the SPEC allows that do not do what they seem to ---- */

/* most warnings of one load */
#define RC_PARAM_WARNINGS_MAX 8

/* one warning: the key it is about and its line, "FILE:LINE: KEY: what" */
typedef struct rc_param_warning {
  char key[128];   /* "actuator.p_max", "spread.actuator.p_max", "scenario.w_cc" */
  char text[1400]; /* the whole line, without "railcal: warning: " and newline */
} rc_param_warning;

typedef struct rc_param_warnings {
  int n;
  rc_param_warning w[RC_PARAM_WARNINGS_MAX];
} rc_param_warnings;

/* the warnings of a loaded, valid set and its spreads (sp NULL: none):
 * - actuator.p_max above the valve table's largest pressure (max of
 *   actuator.table_p): the pressure is the table's, capped at p_max (model.md
 *   7), so p_max can only lower the force; above the top it changes nothing.
 *   A spread of p_max that reaches above the top: the share of it there (exact
 *   for uniform, from the cdf for normal, truncnormal and lognormal)
 * - scenario.w_cc or w_oc negative (a constant, a {t, v} point, or a spread's
 *   reach): the model's speeds are positive in the running direction (model.md
 *   1); a negative one mirrors the shift (a sign slip gives plausible numbers);
 *   w_cc and w_oc of opposite signs at t = 0 are said in the negative one's line */
void rc_params_warnings(const rc_param_set *set, const rc_spread_set *sp, rc_param_warnings *out);

/* the warnings as JSON objects separated by ", " (nothing when none), for a
 * "warnings": [...] list: {"kind": "parameter", "key": KEY, "message": TEXT} */
void rc_params_warnings_json(FILE *out, const rc_param_warnings *w);

/* where rc_file_load_run writes the warnings of what it loaded, one line each,
 * "railcal: warning: TEXT" (default stderr; NULL: nowhere) */
void rc_params_warn_to(FILE *f);

/* the section of docs/parameters.md on the checks across keys and the warnings,
 * after rc_params_write_reference's (`railcal params keys` writes both) */
void rc_check_write_reference(FILE *out);

#endif

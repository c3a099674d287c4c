/* rc_compile.h - the compile step: a parameter set (documented units) to the
 * constant SI model of core/rc_model.h.
 *
 * Like MuJoCo's compiler, which turns the spec into mjModel, this is the only
 * place that knows both sides: the engine (core/) never sees rc_params. Rows of
 * params/rc_param_table.h marked SI are copied into the rc_model field of the
 * same name, converted with the row's own unit; the derived constants (tan beta,
 * K_CC, J_eq, the drag coefficient, step counts, ...) are written out by hand. */
#ifndef RC_COMPILE_H
#define RC_COMPILE_H

#include "core/rc_model.h"
#include "core/rc_status.h"
#include "params/rc_params.h"

/* the oil law of SPEC 3.8. Kinematic viscosity [mm^2/s] at T [degC] by
 * Walther's equation (ASTM D341), log10(log10(nu + 0.7)) = A - B*log10(T_K),
 * through (40 degC, oil.nu40) and (100 degC, oil.nu100); valid for nu >= 2 */
double rc_oil_nu(const rc_params *p, double T);

/* the factor on mu_cd and mu_oil at T [degC]: s = nu(T) r(T) / (nu(T_ref) r(T_ref))
 * with the relative density r(T) = 1 - alpha_rho*(T - 15); numerator and
 * denominator are one expression, so s(T_ref) is exactly 1 */
double rc_oil_factor(const rc_params *p, double T);

/* build the model from a validated parameter set (rc_params_load validates);
 * every user-facing check is in rc_params_validate: a set that did not pass it
 * may fail with RC_ERR_INTERNAL */
rc_status rc_model_build(const rc_params *p, rc_model *m, rc_diag *diag);

/* a compiled base for per-sample builds: a parameter set and its model */
typedef struct rc_model_base {
  rc_params p;  /* the base set (documented units) */
  rc_model m;   /* rc_model_build of p */
} rc_model_base;

/* copy p into the base and build its model (rc_model_build's status) */
rc_status rc_model_base_init(rc_model_base *b, const rc_params *p, rc_diag *diag);

/* the model of p into m, byte for byte what rc_model_build(p) writes, without
 * clearing the 66.8 kB model: m must hold a model that rc_model_build or
 * rc_model_rebuild wrote before (of any parameter set, even a failed one), or a
 * copy of b->m. Each row marked SI is converted only where p differs from the
 * base (bit for bit; the rows come from the table), every derived constant is
 * computed again, and the valve table and the signals are copied only where
 * they differ from what m holds, with zeros over the rest (what a cleared model
 * holds). The base may be any valid set: a base far from p costs conversions,
 * never bits. Same failures as rc_model_build. */
rc_status rc_model_rebuild(const rc_model_base *b, const rc_params *p, rc_model *m,
                           rc_diag *diag);

#endif

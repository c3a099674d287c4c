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

/* build the model from a validated parameter set (rc_params_load validates);
 * every user-facing check is in rc_params_validate: a set that did not pass it
 * may fail with RC_ERR_INTERNAL */
rc_status rc_model_build(const rc_params *p, rc_model *m, rc_diag *diag);

#endif

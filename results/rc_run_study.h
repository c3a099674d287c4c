/* rc_run_study.h - a sweep's study (its parameter set and spreads) rebuilt from
 * what its database stores, without the parameter file: the run row's effective
 * parameters (`params dump`, every value bit for bit) and the inputs table (each
 * spread as written, resolved against those values as `railcal batch` resolved
 * it). `railcal report` and `railcal merge` use it when the file is gone (shards
 * copied home from a cluster without the submit directory's YAML tree). */
#ifndef RC_RUN_STUDY_H
#define RC_RUN_STUDY_H

#include <stddef.h>

#include "core/rc_status.h"
#include "params/rc_params.h"
#include "params/rc_spread.h"

/* the study of params_dump and the n_inputs spreads input_key[j] = input_dist[j]
 * (scenario.z kept at its value when it is none of them, as the sweep had it)
 * into set and spread; the dump's "failures: " list into failures ("" none; its
 * "strata: " line is no parameter and is left out). RC_ERR_VALUE when the dump is
 * missing or the inputs do not come back as the sweep's spreads, RC_ERR_IO when
 * the temporary file cannot be written */
rc_status rc_run_study(const char *params_dump, int n_inputs, const char *const *input_key,
                       const char *const *input_dist, rc_param_set *set, rc_spread_set *spread,
                       char *failures, size_t fsize, rc_diag *diag);

#endif

/* rc_fixture.h - build a model for a test from a shipped parameter file plus
 * "key.path=value" overrides, the way `railcal sim FILE --set ...` does. */
#ifndef RC_FIXTURE_H
#define RC_FIXTURE_H

#include <stdlib.h>

#include "core/rc_model.h"
#include "params/rc_compile.h"
#include "params/rc_params.h"
#include "util/rc_test.h"

#define RC_THESIS RC_SOURCE_DIR "/params/thesis.yaml"
#define RC_DOWNSHIFT RC_SOURCE_DIR "/params/scenarios/downshift_3_2_supervisor.yaml"
#define RC_UPSHIFT RC_SOURCE_DIR "/params/scenarios/upshift_2_3_supervisor.yaml"

/* a heap model (rc_model holds the signal tables) from FILE and the overrides;
 * fails the test with the loader's message on any error */
static inline rc_model *rc_fixture_model(const char *file, const char *const *sets, int n_sets) {
  rc_param_set *set = calloc(1, sizeof *set);
  rc_model *m = calloc(1, sizeof *m);
  rc_diag diag = {{0}};
  assert_non_null(set);
  assert_non_null(m);
  rc_status st = rc_params_load(file, sets, n_sets, set, &diag);
  if (st == RC_OK) st = rc_model_build(&set->p, m, &diag);
  if (st != RC_OK) {
    print_error("fixture %s: %s\n", file, diag.msg);
    fail();
  }
  free(set);
  return m;
}

#define RC_NSETS(a) ((int)(sizeof(a) / sizeof((a)[0])))

#endif

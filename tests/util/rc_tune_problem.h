/* rc_tune_problem.h - a small tuning problem for the tests of optimize/: a
 * tune file written into the fixture directory (three spreads, six fixed and
 * eight validation samples, four tunables) and tuned values no short decimal
 * reproduces. */
#ifndef RC_TUNE_PROBLEM_H
#define RC_TUNE_PROBLEM_H

#include "params/rc_spread.h"
#include "params/rc_tune_spec.h"
#include "util/rc_cli_fixture.h"

#define RC_DOWNSHIFT_FILE RC_SOURCE_DIR "/params/scenarios/downshift_3_2_supervisor.yaml"

/* a tuning problem loaded from a file in the fixture directory */
typedef struct rc_problem {
  char path[PATH_MAX];
  rc_param_set *set;
  rc_spread_set sp;
  rc_tune_spec spec;
  rc_diag diag;
} rc_problem;

static inline rc_problem *rc_problem_load(rc_fx *fx) {
  rc_problem *pb = calloc(1, sizeof *pb);
  assert_non_null(pb);
  pb->set = malloc(sizeof *pb->set);
  assert_non_null(pb->set);
  char text[4096];
  snprintf(text, sizeof text,
           "base: %s\n"
           "spread:\n"
           "  scenario.z: uniform(-pitch/2, pitch/2)\n"
           "  clutch_drag.mu_cd: ±20%%\n"
           "  gearbox.J_red.even: ±20%%\n"
           "tune:\n"
           "  samples: 6\n"
           "  validation: {samples: 8}\n"
           "  tunables:\n"
           "    controller.presync.Kp: {lower: 10, upper: 300}\n"
           "    controller.index.Ki: {lower: 0, upper: 1.0e5}\n"
           "    controller.sync.t_ramp: {lower: 0, upper: 0.05}\n"
           "    controller.presync.dx1: {lower: 0.1 mm, upper: 2 mm}\n",
           RC_DOWNSHIFT_FILE);
  snprintf(pb->path, sizeof pb->path, "%s", fx_write(fx, "tune.yaml", text));
  rc_status st = rc_params_load(pb->path, NULL, 0, pb->set, &pb->diag);
  if (st == RC_OK) st = rc_spread_load(pb->path, NULL, 0, pb->set, &pb->sp, &pb->diag);
  if (st == RC_OK) st = rc_tune_spec_read(pb->path, &pb->spec, &pb->diag);
  if (st == RC_OK) st = rc_tune_spec_resolve(&pb->spec, pb->set, &pb->sp, &pb->diag);
  if (st != RC_OK) print_error("%s\n", pb->diag.msg);
  assert_int_equal(st, RC_OK);
  return pb;
}

static inline void rc_problem_free(rc_problem *pb) {
  free(pb->set);
  free(pb);
}

/* tuned values no short decimal reproduces */
static const double rc_tuned[4] = {10 + 290.0 / 3, 12345.678901234567, 0.0123456789,
                                   1.0 / 1024 / 3};

#endif

/* rc_sweep_fixture.h - the fixture of the sweep tests (tests/batch/test_batch.c,
 * test_sweep.c): the shipped downshift sweep loaded with its spread, and a
 * scratch folder removed afterwards. Include after <cmocka.h> (util/rc_fixture.h)
 * and define RC_SWEEP_FIXTURE_DIR, the folder's mkdtemp template, first. */
#ifndef RC_SWEEP_FIXTURE_H
#define RC_SWEEP_FIXTURE_H

#include <stdio.h>
#include <stdlib.h>

#include "params/rc_params.h"
#include "params/rc_spread.h"
#include "util/rc_tmpdir.h"

#define RC_SWEEP RC_SOURCE_DIR "/params/scenarios/downshift_3_2_sweep.yaml"

typedef struct fixture {
  char dir[256];
  rc_param_set *set;
  rc_spread_set *spread;
} fixture;

static int setup(void **state) {
  fixture *f = calloc(1, sizeof *f);
  snprintf(f->dir, sizeof f->dir, "%s", RC_SWEEP_FIXTURE_DIR);
  if (!mkdtemp(f->dir)) return -1;
  f->set = calloc(1, sizeof *f->set);
  f->spread = calloc(1, sizeof *f->spread);
  rc_diag diag = {{0}};
  if (rc_params_load(RC_SWEEP, NULL, 0, f->set, &diag) != RC_OK ||
      rc_spread_load(RC_SWEEP, NULL, 0, f->set, f->spread, &diag) != RC_OK) {
    fprintf(stderr, "%s\n", diag.msg);
    return -1;
  }
  *state = f;
  return 0;
}

static int teardown(void **state) {
  fixture *f = *state;
  if (rc_rm_tree(f->dir) != 0) return -1;
  free(f->set);
  free(f->spread);
  free(f);
  return 0;
}

#endif

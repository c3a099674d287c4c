/* report_tune_db.h - what the tests of the tuning report share: a tuning
 * database of the shipped upshift tune file, written by optimize's writer
 * (rc_tune_db) with hand-picked numbers: two evaluations, the four validation
 * rows and, when asked, one constraint; no sample ran OVERRIDE. */
#ifndef RC_TEST_REPORT_TUNE_DB_H
#define RC_TEST_REPORT_TUNE_DB_H

#include <stdlib.h>
#include <string.h>

#include "optimize/rc_tune_db.h"
#include "optimize/rc_tune_run.h"
#include "report/rc_report_tune.h"
#include "util/rc_report_fixture.h"

#define RC_TUNE_FILE RC_SOURCE_DIR "/params/scenarios/upshift_2_3_tune.yaml"

/* the tuned gains: values no short decimal reproduces */
static inline double rc_tuned_of(int i) { return 40.0 + (i + 1) / 3.0; }

/* a tuning database of the shipped upshift tune file: two evaluations, the
 * four validation rows */
static inline void write_tune_db(const char *path, int *n_gains, bool with_con) {
  rc_tune_job *job = NULL;
  rc_diag diag = {{0}};
  rc_status st = rc_tune_job_load(&job, RC_TUNE_FILE, &diag);
  if (st == RC_OK) st = rc_tune_job_prepare(job, &diag);
  if (st != RC_OK) print_error("%s\n", diag.msg);
  assert_int_equal(st, RC_OK);
  rc_tune_spec *spec = job->spec;
  if (with_con) {
    /* v_ring p99 <= 0.5 m/s: met on the tuning set, broken on the validation set */
    spec->n_con = 1;
    spec->con[0] = (rc_tune_constraint){.metric = RC_TUNE_M_v_ring, .stat = RC_TUNE_CS_P99,
                                        .bound = 0.5, .text = "0.5 m/s"};
  }
  rc_tune_db *db = NULL;
  st = rc_tune_db_create(path, RC_TUNE_FILE, "CRS2_LM+BOBYQA", spec, &db, &diag);
  if (st != RC_OK) print_error("%s\n", diag.msg);
  assert_int_equal(st, RC_OK);
  double x[RC_TUNE_MAX], tuned[RC_TUNE_MAX];
  for (int i = 0; i < spec->n; i++) {
    x[i] = spec->t[i].start;
    tuned[i] = rc_tuned_of(i);
  }
  rc_optim_point p = {.eval = 1, .stage = 0, .x = x};
  p.f.objective = 0.2;
  p.f.aux[RC_TUNE_AUX_MEAN] = 0.19;
  p.f.aux[RC_TUNE_AUX_P95] = 0.24;
  p.f.aux[RC_TUNE_AUX_BLOCKOUT] = 0.25;
  assert_int_equal(rc_tune_db_history(db, &p, "start", &diag), RC_OK);
  p.eval = 2;
  p.x = tuned;
  p.f.objective = 0.15;
  assert_int_equal(rc_tune_db_history(db, &p, "CRS2_LM", &diag), RC_OK);
  rc_tune_figures f[4];
  for (int i = 0; i < 4; i++) {
    memset(&f[i], 0, sizeof f[i]);
    f[i].n = i < 2 ? 8 : 16;
    f[i].objective = (i % 2 ? 0.15 : 0.2) + (i >= 2 ? 0.01 : 0);
    f[i].mean_t_engage = 0.19;
    f[i].p95_t_engage = 0.24;
    f[i].blockout_rate = i % 2 ? 0.125 : 0.25;
    f[i].blockout_lo = 0.0;
    f[i].blockout_hi = 0.5;
    /* every sample ran every state but OVERRIDE: I_override is not identified */
    for (int k = 0; k < RC_TS_COUNT; k++) f[i].visits[k] = k == RC_TS_OVERRIDE ? 0 : f[i].n;
    /* the shipped file's own constraints: met on every set, at their bound */
    f[i].n_con = spec->n_con;
    for (int k = 0; k < spec->n_con; k++) {
      f[i].con_value[k] = spec->con[k].bound;
      f[i].con_ok[k] = true;
    }
    f[i].con_all_ok = true;
    if (with_con) {
      static const double v[4] = {0.25, 0.375, 0.25, 0.625};
      f[i].n_con = 1;
      f[i].con_value[0] = v[i];
      f[i].con_margin[0] = 0.5 - v[i];
      f[i].con_ok[0] = v[i] <= 0.5;
    }
  }
  assert_int_equal(rc_tune_db_finish(db, tuned, &f[0], &f[1], &f[2], &f[3], "done", &diag), RC_OK);
  rc_tune_db_close(db);
  *n_gains = spec->n;
  rc_tune_job_free(job);
}

#endif

/* report_sweep.h - what the tests of report/ that need a sweep share: small
 * sweeps through the batch library into a temporary database, with their
 * summary table as railcal batch writes it, and direct SQL on a database. */
#ifndef RC_TEST_REPORT_SWEEP_H
#define RC_TEST_REPORT_SWEEP_H

#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "batch/rc_batch.h"
#include "batch/rc_summary.h"
#include "util/rc_report_fixture.h"

#define RC_SWEEP RC_SOURCE_DIR "/params/scenarios/downshift_3_2_sweep.yaml"

/* the settings under which the downshift blocks out at some z (brief of the issue) */
static const char *const rc_weak_index[] = {"controller.index.Kp=0", "controller.index.Ki=0",
                                            "controller.override.I_override=0.3"};

/* ---- sweeps through the library, with their summary table as railcal batch writes it ---- */

/* the keep mode of the next sweep() */
static rc_keep_mode rc_t_keep = RC_KEEP_ALL;

static inline void sweep(fixture *f, const char *name, const char *const *sets, int n_sets, uint64_t n) {
  char path[RC_P];
  rc_param_set *set = calloc(1, sizeof *set);
  rc_spread_set *spread = calloc(1, sizeof *spread);
  rc_summary *sum = calloc(1, sizeof *sum);
  assert_non_null(set);
  assert_non_null(spread);
  assert_non_null(sum);
  rc_diag diag = {{0}};
  rc_status st = rc_params_load(RC_SWEEP, sets, n_sets, set, &diag);
  if (st == RC_OK) st = rc_spread_load(RC_SWEEP, sets, n_sets, set, spread, &diag);
  if (st != RC_OK) print_error("%s\n", diag.msg);
  assert_int_equal(st, RC_OK);

  char overrides[1024] = "";
  const char *plain[16];
  int n_plain = 0;
  for (int i = 0; i < n_sets; i++) {
    strcat(overrides, sets[i]);
    strcat(overrides, "\n");
    if (strncmp(sets[i], "spread.", 7) != 0) plain[n_plain++] = sets[i];
  }
  /* the effective parameters as railcal batch stores them: the report rebuilds
   * the study from them when the summary table does not match */
  char *dump = NULL;
  size_t dump_len = 0;
  FILE *ds = open_memstream(&dump, &dump_len);
  assert_non_null(ds);
  rc_params_dump(&set->p, ds);
  assert_int_equal(fclose(ds), 0);
  rc_batch_config cfg = {
      .set = set,
      .spread = spread,
      .plan = RC_PLAN_MC,
      .seed = 11,
      .n = n,
      .shard_k = 1,
      .shard_n = 1,
      .threads = 2,
      .batch_size = 64,
      .out_path = fpath(f, name, path),
      .keep = rc_t_keep,
  };
  cfg.meta = (rc_run_meta){.version = "test",
                           .build_flags = "-O2",
                           .param_file = RC_SWEEP,
                           .param_text = "base: downshift_3_2_supervisor.yaml\n",
                           .params_dump = dump,
                           .overrides = overrides,
                           .n_inputs = spread->n};
  for (int j = 0; j < spread->n; j++) {
    cfg.meta.input_key[j] = spread->s[j].path;
    cfg.meta.input_dist[j] = spread->s[j].text;
    cfg.meta.input_unit[j] = rc_param_infos[spread->s[j].id].unit;
  }
  rc_store *store = NULL;
  rc_batch_report rep;
  st = rc_batch_run(&cfg, &store, &rep, &diag);
  if (st != RC_OK) print_error("%s: %s\n", name, diag.msg);
  assert_int_equal(st, RC_OK);
  rc_repro repro = {.exe = "railcal",
                    .param_file = RC_SWEEP,
                    .sets = plain,
                    .n_sets = n_plain,
                    .noise = false,
                    .seed = 11};
  st = rc_summary_build(store, spread, &repro, sum, &diag);
  if (st == RC_OK) st = rc_summary_store(store, sum, &diag);
  if (st != RC_OK) print_error("%s: summary: %s\n", name, diag.msg);
  assert_int_equal(st, RC_OK);
  rc_store_set_status(store, "done", &diag);
  rc_store_close(store);
  free(sum);
  free(spread);
  free(set);
  free(dump);
}

/* ---- direct SQL on a database (the test's own view of it) ---- */

static inline long sql_long(const char *db, const char *sql) {
  sqlite3 *h = NULL;
  sqlite3_stmt *q = NULL;
  assert_int_equal(sqlite3_open_v2(db, &h, SQLITE_OPEN_READONLY, NULL), SQLITE_OK);
  assert_int_equal(sqlite3_prepare_v2(h, sql, -1, &q, NULL), SQLITE_OK);
  assert_int_equal(sqlite3_step(q), SQLITE_ROW);
  long v = (long)sqlite3_column_int64(q, 0);
  sqlite3_finalize(q);
  sqlite3_close(h);
  return v;
}

static inline void sql_exec(const char *db, const char *sql) {
  sqlite3 *h = NULL;
  char *err = NULL;
  assert_int_equal(sqlite3_open(db, &h), SQLITE_OK);
  if (sqlite3_exec(h, sql, NULL, NULL, &err) != SQLITE_OK) {
    print_error("%s: %s\n", sql, err ? err : "?");
    sqlite3_free(err);
    sqlite3_close(h);
    fail();
  }
  sqlite3_close(h);
}

#endif

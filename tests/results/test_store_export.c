/* test_store_export.c - the CSV export (results/rc_store_export.c): the exact bytes
 * of the samples and summary exports, and shard exports that concatenate to the
 * one-process export. */
#include "results/rc_store_fixture.h"

/* the samples export of a small hand-made set, byte for byte */
static void test_export_samples_exact(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH];
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  rc_sample_row rows[3];
  rc_status st;
  m.n_inputs = 1;
  m.n_samples = m.end = 3;

  memset(rows, 0, sizeof rows);
  for (int i = 0; i < 3; i++) {
    rows[i].index = (uint64_t)i;
    rc_t_clear(&rows[i].res);
  }
  rows[0].input[0] = 0.1;
  rows[0].res.outcome = RC_OUTCOME_ENGAGED;
  rc_t_set(&rows[0].res, "t_engage", 0.1);
  rc_t_set(&rows[0].res, "F_peak", 1234.5);
  rows[1].input[0] = -1e-300;
  rows[1].res.outcome = RC_OUTCOME_BLOCKOUT;
  rc_t_set(&rows[1].res, "t_p4", 1.0 / 3.0);
  rc_t_set(&rows[1].res, "t_wait", 1e21);
  rows[2].input[0] = 9007199254740993.0; /* rounds to 2^53 */
  rows[2].res.outcome = RC_OUTCOME_NUMERIC;
  rc_t_set(&rows[2].res, "t_engage", 3.0);
  rc_t_set(&rows[2].res, "v_ring", -2.5e-7);

  assert_int_equal(rc_store_create(rc_tpath(t, "exact.db", path), &m, &s, &t->diag), RC_OK);
  assert_int_equal(rc_store_append(s, rows, 2, &t->diag), RC_OK);
  assert_int_equal(rc_store_append(s, rows + 2, 1, &t->diag), RC_OK);
  rc_store_close(s);

  /* header from the metric list; each row: the listed fields, empty elsewhere */
  static const struct {
    const char *start;
    const char *field[3][2];
  } want_rows[3] = {
      {"0,0.10000000000000001,ENGAGED",
       {{"t_engage", "0.10000000000000001"}, {"F_peak", "1234.5"}, {NULL, NULL}}},
      {"1,-1e-300,BLOCKOUT",
       {{"t_p4", "0.33333333333333331"}, {"t_wait", "1e+21"}, {NULL, NULL}}},
      {"2,9007199254740992,NUMERIC",
       {{"t_engage", "3"}, {"v_ring", "-2.4999999999999999e-07"}, {NULL, NULL}}},
  };
  char want[4096] = "idx,scenario.z,outcome";
  for (int k = 0; k < RC_T_N_METRICS; k++) {
    rc_t_cat(want, sizeof want, ",");
    rc_t_cat(want, sizeof want, rc_t_metrics[k]);
  }
  rc_t_cat(want, sizeof want, "\n");
  size_t header_len = strlen(want);
  for (int i = 0; i < 3; i++) {
    rc_t_cat(want, sizeof want, want_rows[i].start);
    for (int k = 0; k < RC_T_N_METRICS; k++) {
      rc_t_cat(want, sizeof want, ",");
      for (int f = 0; want_rows[i].field[f][0]; f++)
        if (strcmp(want_rows[i].field[f][0], rc_t_metrics[k]) == 0)
          rc_t_cat(want, sizeof want, want_rows[i].field[f][1]);
    }
    rc_t_cat(want, sizeof want, "\n");
  }

  char *csv = rc_t_export(path, "samples", true, &st, &t->diag);
  assert_int_equal(st, RC_OK);
  assert_string_equal(csv, want);
  /* the start of it spelled out, independent of the list */
  assert_true(strncmp(csv, "idx,scenario.z,outcome,t_engage,t_p1,", 37) == 0);
  assert_non_null(strstr(csv, "\n0,0.10000000000000001,ENGAGED,0.10000000000000001,,"));
  free(csv);

  /* without the header; NULL table means samples */
  csv = rc_t_export(path, NULL, false, &st, &t->diag);
  assert_int_equal(st, RC_OK);
  assert_string_equal(csv, want + header_len);
  free(csv);

  /* exporting leaves no WAL files behind */
  char aside[RC_PATH + 8];
  snprintf(aside, sizeof aside, "%s-wal", path);
  assert_int_equal(access(aside, F_OK), -1);
  snprintf(aside, sizeof aside, "%s-shm", path);
  assert_int_equal(access(aside, F_OK), -1);
}

/* the summary export: CSV quoting of commas, quotes and line breaks; replacement */
static void test_export_summary(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH];
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  rc_status st;

  const rc_summary_row old[] = {{"outcome", "ENGAGED", "count", 99, NULL},
                                {"metric", "t_p1", "mean", 1.5, NULL}};
  const rc_summary_row rows[] = {
      {"outcome", "ENGAGED", "count", 7, NULL},
      {"blockout_rate", "all", "lo95", 0.1, NULL},
      {"worst", "1", "command", NAN, "railcal batch a.yaml --set \"x=1,2\" --seed 3"},
      {"input_bin", "[0.5, 1)", "rate", 0.25, "line one\nline two"},
      {"spearman", "clutch_drag.mu_cd", "rho", -0.5, "a\"b"},
      {"metric", "t_engage", "p95", 2.0 / 3.0, "plain"},
  };
  assert_int_equal(rc_store_create(rc_tpath(t, "sum.db", path), &m, &s, &t->diag), RC_OK);
  assert_int_equal(rc_store_put_summary(s, old, 2, &t->diag), RC_OK);
  assert_int_equal(rc_store_put_summary(s, rows, sizeof rows / sizeof rows[0], &t->diag), RC_OK);
  rc_store_close(s);

  const char *want =
      "section,name,stat,value,text\n"
      "outcome,ENGAGED,count,7,\n"
      "blockout_rate,all,lo95,0.10000000000000001,\n"
      "worst,1,command,,\"railcal batch a.yaml --set \"\"x=1,2\"\" --seed 3\"\n"
      "input_bin,\"[0.5, 1)\",rate,0.25,\"line one\nline two\"\n"
      "spearman,clutch_drag.mu_cd,rho,-0.5,\"a\"\"b\"\n"
      "metric,t_engage,p95,0.66666666666666663,plain\n";
  char *csv = rc_t_export(path, "summary", true, &st, &t->diag);
  assert_int_equal(st, RC_OK);
  assert_string_equal(csv, want);
  free(csv);
  csv = rc_t_export(path, "summary", false, &st, &t->diag);
  assert_int_equal(st, RC_OK);
  assert_string_equal(csv, strchr(want, '\n') + 1);
  free(csv);
}

/* shards [0,4), [4,7), [7,10): concatenated exports equal the one-process export */
static void test_shards_concatenate(void **state) {
  rc_tdb *t = *state;
  static const uint64_t range[3][2] = {{0, 4}, {4, 7}, {7, 10}};
  char path[RC_PATH], name[32];
  rc_store *s = NULL;
  rc_status st;
  char joined[16384] = "";

  rc_run_meta m = rc_t_meta();
  assert_int_equal(rc_store_create(rc_tpath(t, "all.db", path), &m, &s, &t->diag), RC_OK);
  rc_t_put(s, 0, 6, &t->diag);
  rc_t_put(s, 6, 10, &t->diag);
  rc_store_close(s);
  char *whole = rc_t_export(path, "samples", true, &st, &t->diag);
  assert_int_equal(st, RC_OK);

  for (int k = 0; k < 3; k++) {
    m = rc_t_meta();
    m.shard_k = k + 1;
    m.shard_n = 3;
    m.first = range[k][0];
    m.end = range[k][1];
    snprintf(name, sizeof name, "shard%d.db", k + 1);
    assert_int_equal(rc_store_create(rc_tpath(t, name, path), &m, &s, &t->diag), RC_OK);
    /* one row at a time in the middle shard, one batch elsewhere */
    if (k == 1) {
      for (uint64_t i = range[k][0]; i < range[k][1]; i++) rc_t_put(s, i, i + 1, &t->diag);
    } else {
      rc_t_put(s, range[k][0], range[k][1], &t->diag);
    }
    rc_store_close(s);
    char *part = rc_t_export(path, "samples", k == 0, &st, &t->diag);
    assert_int_equal(st, RC_OK);
    if (k > 0) assert_true(strncmp(part, "idx,", 4) != 0);
    rc_t_cat(joined, sizeof joined, part);
    free(part);
  }
  assert_string_equal(joined, whole);
  free(whole);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_export_samples_exact, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_export_summary, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_shards_concatenate, rc_tdb_setup, rc_tdb_teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

/* test_report_tune.c - the data of the tuning-run section of the report
 * (report/rc_report_tune.c): a database whose tune_* tables are written by
 * optimize's writer with hand-picked numbers is read back (file, gains,
 * history, validation, constraints) by column name; the best feasible
 * evaluation is the lowest objective among those without violation. A database
 * without tune tables has no tuning run. */
#include <math.h>

#include "report/rc_report_tune_data.h"
#include "report_tune_db.h"

static rc_rep_tune *load(const char *path, rc_store **s) {
  rc_diag diag = {{0}};
  assert_int_equal(rc_store_open_read(path, true, s, &diag), RC_OK);
  rc_rep_tune *t = NULL;
  rc_status st = rc_rep_tune_load(*s, &t, &diag);
  if (st != RC_OK) print_error("%s\n", diag.msg);
  assert_int_equal(st, RC_OK);
  assert_non_null(t);
  return t;
}

static void test_tune_rows(void **state) {
  fixture *fx = *state;
  char path[RC_P];
  int n_gains = 0;
  write_tune_db(fpath(fx, "tune.db", path), &n_gains, false);
  rc_store *s = NULL;
  rc_rep_tune *t = load(path, &s);
  assert_string_equal(rc_rep_tune_param_file(t), RC_TUNE_FILE);
  assert_string_equal(rc_tune_run(t, "algorithm"), "CRS2_LM+BOBYQA");
  assert_null(rc_tune_run(t, "no such column"));
  /* the gains: each tuned value as written, its column in the history found */
  assert_int_equal(t->n_gains, n_gains);
  for (int k = 0; k < t->n_gains; k++) {
    assert_true(t->gain[k].tuned == rc_tuned_of(k));
    assert_true(t->gain[k].hist_col >= 0);
    assert_true(t->g[1 * t->n_gains + k] == rc_tuned_of(k));
  }
  assert_string_equal(t->gain[0].key, "controller.presync.Kp");
  /* the history: two evaluations in two stages, both feasible (no constraint) */
  assert_int_equal(t->n_hist, 2);
  assert_true(t->obj[0] == 0.2 && t->obj[1] == 0.15);
  assert_int_equal(t->n_stages, 2);
  assert_true(rc_tune_feasible(t, 0) && rc_tune_feasible(t, 1));
  assert_int_equal(rc_tune_best_feasible(t), 1);
  /* the validation rows by sample set and gains */
  const rc_tune_val *a = rc_tune_val_of(t, "validation", "after");
  assert_non_null(a);
  assert_int_equal(a->n, 16);
  assert_close(a->objective, 0.16, 1e-15);
  assert_true(a->bo == 0.125 && a->hi == 0.5);
  assert_non_null(rc_tune_val_of(t, "in_sample", "before"));
  assert_null(rc_tune_val_of(t, "validation", "sideways"));
  rc_rep_tune_free(t);
  rc_store_close(s);
}

/* the constraint rows: value and margin of each sample set and gains */
static void test_tune_constraint_rows(void **state) {
  fixture *fx = *state;
  char path[RC_P];
  int n_gains = 0;
  write_tune_db(fpath(fx, "tunec.db", path), &n_gains, true);
  rc_store *s = NULL;
  rc_rep_tune *t = load(path, &s);
  const rc_tune_con *c = rc_tune_con_of(t, 0, "validation", "after");
  assert_non_null(c);
  assert_string_equal(c->metric, "v_ring");
  assert_true(c->value == 0.625 && c->margin == -0.125 && c->ok == 0);
  c = rc_tune_con_of(t, 0, "in_sample", "after");
  assert_non_null(c);
  assert_true(c->value == 0.375 && c->ok == 1);
  assert_null(rc_tune_con_of(t, 1, "in_sample", "after"));
  rc_rep_tune_free(t);
  rc_store_close(s);
}

/* a file without tune tables: no tuning run, no error */
static void test_no_tune_tables(void **state) {
  fixture *fx = *state;
  char path[RC_P];
  fpath(fx, "empty.db", path);
  FILE *f = fopen(path, "wb");
  assert_non_null(f);
  fclose(f);
  rc_store *s = NULL;
  rc_diag diag = {{0}};
  assert_int_equal(rc_store_open_read(path, true, &s, &diag), RC_OK);
  rc_rep_tune *t = (rc_rep_tune *)&diag;
  assert_int_equal(rc_rep_tune_load(s, &t, &diag), RC_OK);
  assert_null(t);
  rc_store_close(s);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_tune_rows, setup, teardown),
      cmocka_unit_test_setup_teardown(test_tune_constraint_rows, setup, teardown),
      cmocka_unit_test_setup_teardown(test_no_tune_tables, setup, teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

/* test_rare_store.c - the subset simulation's database: create refuses an
 * existing file, a level's row and states read back exactly (x, g, ids,
 * chain/step/fresh, outcome, the input columns by key), resume refuses another
 * fingerprint, the meta values, NaN thresholds stored as NULL. */
#include <sqlite3.h>
#include <stdlib.h>
#include <string.h>

#include "core/rc_enums.h"
#include "results/rc_rare_store.h"
#include "util/rc_test.h"
#include "util/rc_tmpdir.h"

static char rc_dir[64];

static int rc_setup(void **state) {
  (void)state;
  snprintf(rc_dir, sizeof rc_dir, "/tmp/rc_rare_store_XXXXXX");
  return mkdtemp(rc_dir) ? 0 : -1;
}

static int rc_teardown(void **state) {
  (void)state;
  rc_rm_tree(rc_dir);
  return 0;
}

static rc_rare_meta rc_meta(const char *fp) {
  rc_rare_meta m = {.version = "test", .param_file = "f.yaml", .param_text = "x: 1",
                    .fingerprint = fp, .d = 2};
  m.key[0] = "scenario.z";
  m.key[1] = "clutch_drag.mu_cd";
  m.unit[0] = "m";
  m.unit[1] = "Pa s";
  m.dist[0] = "uniform(-pitch/2, pitch/2)";
  m.dist[1] = "±20%";
  return m;
}

/* three states of a level */
static void rc_fill(rc_rare_states *st) {
  assert_true(rc_rare_states_alloc(st, 3, 2));
  for (uint64_t k = 0; k < 3; k++) {
    st->x[2 * k] = -1.5 + (double)k / 3;
    st->x[2 * k + 1] = 0.1 * (double)k + 1e-17;
    st->input[2 * k] = 1e-3 * (double)k;
    st->input[2 * k + 1] = 0.0315 + 1e-5 * (double)k;
    st->g[k] = k == 2 ? -0.25 : 0.5 / (double)(k + 1);
    st->outcome[k] = k == 2 ? RC_OUTCOME_SYNC_FAIL : RC_OUTCOME_ENGAGED;
    st->eval_id[k] = 1000 + k;
    st->chain[k] = (uint32_t)k / 2;
    st->step[k] = (uint32_t)k % 2;
    st->fresh[k] = k != 0;
  }
}

static void test_roundtrip(void **state) {
  (void)state;
  char path[128];
  snprintf(path, sizeof path, "%s/a.db", rc_dir);
  rc_rare_meta m = rc_meta("n_level 3 seed 1");
  rc_rare_store *s = NULL;
  rc_diag d;
  assert_int_equal(rc_rare_store_create(path, &m, &s, &d), RC_OK);
  rc_rare_states st;
  rc_fill(&st);
  rc_rare_level_row row = {.run = 0, .level = 1, .threshold = 0.125, .p_cond = 1.0 / 3,
                           .n = 3, .chains = 2, .runs = 1, .proposed = 1, .moved = 1,
                           .failures = 1, .accept = 1.0, .gamma = 0.5, .delta = NAN,
                           .g_min = -0.25, .g_max = 0.5, .end = "reached"};
  assert_int_equal(rc_rare_store_put_level(s, &row, &st, &d), RC_OK);
  assert_int_equal(rc_rare_store_set(s, "p", "1e-3", &d), RC_OK);
  rc_rare_store_close(s);
  /* read back */
  assert_int_equal(rc_rare_store_open(path, NULL, &s, &d), RC_OK);
  const char *const *key;
  assert_int_equal(rc_rare_store_inputs(s, &key), 2);
  assert_string_equal(key[1], "clutch_drag.mu_cd");
  char *p = rc_rare_store_get(s, "p"), *status = rc_rare_store_get(s, "status");
  assert_string_equal(p, "1e-3");
  assert_string_equal(status, "running");
  assert_null(rc_rare_store_get(s, "nothing"));
  free(p);
  free(status);
  rc_rare_level_row *rows;
  int n;
  assert_int_equal(rc_rare_store_levels(s, &rows, &n, &d), RC_OK);
  assert_int_equal(n, 1);
  assert_true(rows[0].threshold == 0.125 && rows[0].p_cond == 1.0 / 3 && rows[0].chains == 2);
  assert_true(isnan(rows[0].delta)); /* NULL */
  assert_string_equal(rows[0].end, "reached");
  free(rows);
  rc_rare_states back;
  assert_int_equal(rc_rare_store_states(s, 0, 1, true, &back, &d), RC_OK);
  assert_int_equal(back.n, 3);
  assert_memory_equal(back.x, st.x, 6 * sizeof(double)); /* bit for bit: resume needs it */
  assert_memory_equal(back.input, st.input, 6 * sizeof(double));
  assert_memory_equal(back.g, st.g, 3 * sizeof(double));
  assert_memory_equal(back.eval_id, st.eval_id, 3 * sizeof(uint64_t));
  assert_memory_equal(back.outcome, st.outcome, 3 * sizeof(int32_t));
  assert_memory_equal(back.chain, st.chain, 3 * sizeof(uint32_t));
  assert_memory_equal(back.step, st.step, 3 * sizeof(uint32_t));
  assert_memory_equal(back.fresh, st.fresh, 3);
  rc_rare_states_free(&back);
  /* another level is empty */
  assert_int_equal(rc_rare_store_states(s, 0, 2, false, &back, &d), RC_OK);
  assert_int_equal(back.n, 0);
  rc_rare_states_free(&back);
  rc_rare_store_close(s);
  rc_rare_states_free(&st);
}

static void test_refusals(void **state) {
  (void)state;
  char path[128];
  snprintf(path, sizeof path, "%s/b.db", rc_dir);
  rc_rare_meta m = rc_meta("n_level 3 seed 1");
  rc_rare_store *s = NULL;
  rc_diag d;
  assert_int_equal(rc_rare_store_create(path, &m, &s, &d), RC_OK);
  rc_rare_store_close(s);
  /* never overwritten */
  assert_int_equal(rc_rare_store_create(path, &m, &s, &d), RC_ERR_IO);
  assert_non_null(strstr(d.msg, "--resume"));
  /* resume: the same estimate only */
  assert_int_equal(rc_rare_store_open(path, &m, &s, &d), RC_OK);
  rc_rare_store_close(s);
  rc_rare_meta other = rc_meta("n_level 3 seed 2");
  assert_int_equal(rc_rare_store_open(path, &other, &s, &d), RC_ERR_USAGE);
  assert_non_null(strstr(d.msg, "seed 2"));
  other = rc_meta("n_level 3 seed 1");
  other.key[1] = "clutch_drag.h_cd";
  assert_int_equal(rc_rare_store_open(path, &other, &s, &d), RC_ERR_USAGE);
  snprintf(path, sizeof path, "%s/none.db", rc_dir);
  assert_int_equal(rc_rare_store_open(path, NULL, &s, &d), RC_ERR_IO);
  /* a sweep's database (samples, no rare_inputs): its name, and what it is */
  snprintf(path, sizeof path, "%s/sweep.db", rc_dir);
  sqlite3 *db = NULL;
  assert_int_equal(sqlite3_open(path, &db), SQLITE_OK);
  assert_int_equal(sqlite3_exec(db, "CREATE TABLE samples (idx INTEGER PRIMARY KEY)", NULL, NULL,
                                NULL),
                   SQLITE_OK);
  sqlite3_close(db);
  assert_int_equal(rc_rare_store_open(path, NULL, &s, &d), RC_ERR_IO);
  assert_non_null(strstr(d.msg, path));
  assert_non_null(strstr(d.msg, "is not a railcal rare database"));
  assert_non_null(strstr(d.msg, "it is a sweep's (railcal batch)"));
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_roundtrip, rc_setup, rc_teardown),
      cmocka_unit_test_setup_teardown(test_refusals, rc_setup, rc_teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

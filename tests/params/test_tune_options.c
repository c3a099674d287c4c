/* test_tune_options.c - the options of the tune: section
 * (params/rc_tune_options.c): every option with its default and with units, and
 * the reference table. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "rc_tune_fixture.h"

static void test_defaults(void **state) {
  fx *f = *state;
  assert_int_equal(read_tune(f, "a.yaml", "  tunables:\n    controller.presync.Kp: {lower: 10, "
                                          "upper: 200}\n"),
                   RC_OK);
  const rc_tune_spec *s = &f->spec;
  assert_int_equal(s->objective, RC_TUNE_MEAN);
  assert_true(isnan(s->t_penalty));
  assert_true(s->w_blockout == 1.0);
  assert_false(s->has_max_blockout);
  assert_string_equal(s->algorithm, "");
  assert_int_equal(s->maxeval, 200);
  assert_true(s->maxtime == 0 && s->xtol == 1e-4 && s->ftol_abs == 0 && s->global_share == 0.6);
  assert_int_equal(s->population, 0);
  assert_int_equal(s->samples, 400);
  assert_int_equal(s->seed, 1);
  assert_int_equal(s->plan, RC_PLAN_LHS);
  assert_int_equal(s->optimizer_seed, -1);
  assert_string_equal(s->front, "");
  assert_int_equal(s->front_size, 5);
  assert_int_equal(s->val_samples, 0);
  assert_int_equal(s->val_seed, -1);
  assert_int_equal(s->val_plan, RC_PLAN_MC);
  assert_int_equal(s->n, 1);
  assert_int_equal(s->t[0].id, RC_P_presync_Kp);
  assert_true(s->t[0].lower == 10 && s->t[0].upper == 200);
  assert_false(s->t[0].has_start);
  assert_true(isnan(s->t[0].start));
  assert_int_equal(s->t[0].line, 4);
}

static void test_every_option(void **state) {
  fx *f = *state;
  rc_status st = read_tune(f, "a.yaml",
                           "  objective: cvar95\n"
                           "  t_penalty: 500 ms\n"
                           "  w_blockout: 2.5\n"
                           "  max_blockout_rate: 0.01\n"
                           "  algorithm: ISRES+COBYLA\n"
                           "  maxeval: 150\n"
                           "  maxtime: 120000 ms\n"
                           "  xtol: 1e-3\n"
                           "  ftol_abs: 1 ms\n"
                           "  global_share: 0.5\n"
                           "  population: 40\n"
                           "  samples: 300\n"
                           "  seed: 7\n"
                           "  plan: sobol\n"
                           "  optimizer_seed: 11\n"
                           "  validation: {samples: 3000, seed: 8, plan: lhs}\n"
                           "  front: E_f:mean\n"
                           "  front_size: 7\n"
                           "  tunables:\n"
                           "    controller.index.Ki: {lower: 0, upper: 1.0e5, start: 20000}\n"
                           "    controller:\n"
                           "      presync:\n"
                           "        dx1: {lower: 0.2 mm, upper: 2 mm}\n"
                           "      sync: {t_ramp: {lower: 0, upper: 50 ms, start: 10 ms}}\n");
  if (st != RC_OK) print_error("%s\n", f->t->diag.msg);
  assert_int_equal(st, RC_OK);
  const rc_tune_spec *s = &f->spec;
  assert_int_equal(s->objective, RC_TUNE_CVAR95);
  assert_close(s->t_penalty, 0.5, 1e-15);
  assert_true(s->w_blockout == 2.5);
  assert_true(s->has_max_blockout && s->max_blockout_rate == 0.01);
  assert_string_equal(s->algorithm, "ISRES+COBYLA");
  assert_int_equal(s->maxeval, 150);
  assert_close(s->maxtime, 120, 1e-12);
  assert_true(s->xtol == 1e-3);
  assert_close(s->ftol_abs, 1e-3, 1e-18);
  assert_true(s->global_share == 0.5);
  assert_int_equal(s->population, 40);
  assert_int_equal(s->samples, 300);
  assert_int_equal(s->seed, 7);
  assert_int_equal(s->plan, RC_PLAN_SOBOL);
  assert_int_equal(s->optimizer_seed, 11);
  assert_int_equal(s->val_samples, 3000);
  assert_int_equal(s->val_seed, 8);
  assert_int_equal(s->val_plan, RC_PLAN_LHS);
  assert_int_equal(s->n, 3);
  assert_int_equal(s->t[0].id, RC_P_index_Ki);
  assert_true(s->t[0].has_start && s->t[0].start == 20000 && s->t[0].upper == 1e5);
  assert_int_equal(s->t[1].id, RC_P_dx1);
  assert_true(s->t[1].lower == 0.2e-3 && s->t[1].upper == 2e-3);
  assert_int_equal(s->t[2].id, RC_P_t_ramp);
  assert_true(s->t[2].start == 0.01 && s->t[2].upper == 0.05);
  assert_string_equal(s->front, "E_f:mean");
  assert_int_equal(s->front_size, 7);
  assert_int_equal(s->t[1].line, 25);
  /* where each option was given */
  char where[PATH_MAX + 32];
  snprintf(where, sizeof where, "%s/a.yaml:8", f->t->dir);
  assert_string_equal(s->where[RC_TK_MAXEVAL], where);
  snprintf(where, sizeof where, "%s/a.yaml:18", f->t->dir);
  assert_string_equal(s->where[RC_TK_VAL_SEED], where);
  assert_string_equal(s->where[RC_TK_POPULATION] + strlen(where) - 2, "13");
}

static void test_reference(void **state) {
  (void)state;
  char *text = NULL;
  size_t size = 0;
  FILE *out = open_memstream(&text, &size);
  assert_non_null(out);
  rc_tune_spec_write_reference(out);
  fclose(out);
  const char *line = text;
  int rows = 0;
  assert_true(strncmp(line, "| key | unit | default | meaning |\n|---|---|---|---|\n", 52) == 0);
  line = strchr(strchr(line, '\n') + 1, '\n') + 1;
  /* the options, then the structured entries (tunables, constraints, points) */
  static const char *const groups[] = {
#define RC_GROUP_KEY_(key, unit, doc_default, help) key,
      RC_TUNE_GROUP_TABLE(RC_GROUP_KEY_)
#undef RC_GROUP_KEY_
  };
  const int n_groups = (int)(sizeof groups / sizeof groups[0]);
  for (; *line; line = strchr(line, '\n') + 1, rows++) {
    char want[64];
    assert_true(rows < RC_TK_COUNT + n_groups);
    const char *key = rows < RC_TK_COUNT ? rc_tune_key_names[rows] : groups[rows - RC_TK_COUNT];
    snprintf(want, sizeof want, "| `%s` | ", key);
    assert_true(strncmp(line, want, strlen(want)) == 0);
  }
  assert_int_equal(rows, RC_TK_COUNT + n_groups);
  /* every key the section reads has its row */
  static const char *const rows_wanted[] = {"| `front` | - | none |", "| `front_size` | - | 5 |",
                                            "| `constraints.METRIC.STAT` | the metric's |",
                                            "| `points.NAME.weight` | - | 1 |",
                                            "| `tunables.KEY.start` |"};
  for (size_t i = 0; i < sizeof rows_wanted / sizeof rows_wanted[0]; i++)
    assert_non_null(strstr(text, rows_wanted[i]));
  /* units as the readers take them: t_penalty in s, xtol a fraction */
  assert_non_null(strstr(text, "| `t_penalty` | s | `solver.t_max` |"));
  assert_non_null(strstr(text, "| `xtol` | - | 1e-4 |"));
  free(text);
}

/* validation.rare.failures: core's one parse of a failure set, stored in
 * outcome order; a bad list is refused at its line with the key and what was
 * expected */
static void test_rare_failures(void **state) {
  fx *f = *state;
  static const char tun[] = "  tunables:\n    controller.presync.Kp: {lower: 10, upper: 200}\n";
  char more[512];
  snprintf(more, sizeof more, "  validation:\n    rare: {failures: ' SYNC_FAIL, BLOCKOUT'}\n%s",
           tun);
  assert_int_equal(read_tune(f, "a.yaml", more), RC_OK);
  assert_string_equal(f->spec.rare_failures, "BLOCKOUT,SYNC_FAIL");
  static const struct {
    const char *list, *needle;
  } bad[] = {{"'BLOCKOUT,,TIMEOUT'", "an empty item in the failure set 'BLOCKOUT,,TIMEOUT'"},
             {"'BLOCKOUT,'", "an empty item in the failure set"},
             {"'TIMEOUT, TIMEOUT'", "'TIMEOUT' is named twice; expected a comma-separated list"},
             {"ENGAGED", "'ENGAGED' is no failure outcome; expected a comma-separated list of "
                         "BLOCKOUT, SYNC_FAIL, EARLY_UNBLOCK, DESYNC_ABORT, TIMEOUT, NUMERIC"},
             {"' '", "an empty failure set; expected e.g. BLOCKOUT,SYNC_FAIL"}};
  for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
    snprintf(more, sizeof more, "  validation:\n    rare: {failures: %s}\n%s", bad[k].list, tun);
    tune_fails(f, more, RC_ERR_VALUE, 4, "validation.rare.failures", bad[k].needle);
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_defaults, setup, teardown),
      cmocka_unit_test_setup_teardown(test_every_option, setup, teardown),
      cmocka_unit_test(test_reference),
      cmocka_unit_test_setup_teardown(test_rare_failures, setup, teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

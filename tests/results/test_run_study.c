/* test_run_study.c - a sweep's study rebuilt from its stored parameters and
 * inputs (results/rc_run_study.c): the parameter set equals the file's value for
 * value (its dump is the same text), the spreads come back with their keys and
 * texts, the failure list is read and the strata line left out, z stays at its
 * value when the sweep had no z input, and a dump missing or inputs that do not
 * come back are refused. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "params/rc_params.h"
#include "params/rc_spread.h"
#include "results/rc_run_study.h"
#include "util/rc_test.h"

#define THESIS RC_SOURCE_DIR "/params/thesis.yaml"

/* the stored dump of a parameter set (as a database keeps it) */
static char *dump_of(const rc_param_set *set) {
  char *text = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&text, &len);
  assert_non_null(f);
  rc_params_dump_stored(&set->p, f);
  fclose(f);
  return text;
}

static void test_round_trip(void **state) {
  (void)state;
  static rc_param_set set, back;
  static rc_spread_set sp, back_sp;
  rc_diag d = {{0}};
  const char *sets[2] = {"clutch_drag.mu_cd=0.04", "spread.synchronizer.k_spring=±15%"};
  assert_int_equal(rc_params_load(THESIS, sets, 2, &set, &d), RC_OK);
  assert_int_equal(rc_spread_load(THESIS, sets, 2, &set, &sp, &d), RC_OK);
  char *dump = dump_of(&set);
  /* the study lines a database adds after the parameters */
  size_t n = strlen(dump);
  char *stored = malloc(n + 64);
  assert_non_null(stored);
  snprintf(stored, n + 64, "%sfailures: SYNC_FAIL,BLOCKOUT\nstrata: 4\n", dump);
  const char *key[RC_SPREAD_MAX], *dist[RC_SPREAD_MAX];
  for (int j = 0; j < sp.n; j++) key[j] = sp.s[j].path, dist[j] = sp.s[j].text;
  char failures[64];
  assert_int_equal(rc_run_study(stored, sp.n, key, dist, &back, &back_sp, failures,
                                sizeof failures, &d),
                   RC_OK);
  assert_string_equal(failures, "SYNC_FAIL,BLOCKOUT");
  char *again = dump_of(&back);
  assert_string_equal(again, dump);
  assert_true(back.p.mu_cd == 0.04);
  assert_int_equal(back_sp.n, sp.n);
  for (int j = 0; j < sp.n; j++) {
    assert_string_equal(back_sp.s[j].path, sp.s[j].path);
    assert_string_equal(back_sp.s[j].text, sp.s[j].text);
  }
  free(again);
  /* no z among the inputs: z stays at its value (no z spread is added) */
  const char *k1[1] = {"synchronizer.k_spring"}, *d1[1] = {"±15%"};
  assert_int_equal(rc_run_study(dump, 1, k1, d1, &back, &back_sp, failures, sizeof failures, &d),
                   RC_OK);
  assert_int_equal(back_sp.n, 1);
  assert_string_equal(back_sp.s[0].path, "synchronizer.k_spring");
  assert_string_equal(failures, "");
  /* refusals */
  assert_int_equal(rc_run_study("", 1, k1, d1, &back, &back_sp, failures, sizeof failures, &d),
                   RC_ERR_VALUE);
  assert_non_null(strstr(d.msg, "no effective parameters"));
  const char *bad[1] = {"no_such.key"};
  assert_int_not_equal(
      rc_run_study(dump, 1, bad, d1, &back, &back_sp, failures, sizeof failures, &d), RC_OK);
  free(stored);
  free(dump);
}

int main(void) {
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_round_trip)};
  return cmocka_run_group_tests(tests, NULL, NULL);
}

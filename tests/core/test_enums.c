/* test_enums.c - names generated from the enum lists, status codes. */
#include <stdio.h>
#include <string.h>

#include "core/rc_enums.h"
#include "core/rc_status.h"
#include "util/rc_test.h"

static void test_names_round_trip(void **state) {
  (void)state;
  for (int i = 0; i < RC_OUTCOME_COUNT_; i++)
    assert_int_equal(rc_enum_lookup(rc_outcome_names, rc_outcome_name(i)), i);
  assert_string_equal(rc_phase_name(RC_PHASE_FLY), "FLY");
  assert_string_equal(rc_ctrl_state_name(RC_CTRL_OVERRIDE), "OVERRIDE");
  assert_string_equal(rc_outcome_name(RC_OUTCOME_SYNC_FAIL), "SYNC_FAIL");
  /* the sampled set that is not run (SPEC 8), after the run outcomes: their codes
   * stay as they were */
  assert_string_equal(rc_outcome_name(RC_OUTCOME_INVALID), "INVALID");
  assert_int_equal(RC_OUTCOME_NEUTRAL, 8);
  assert_int_equal(RC_OUTCOME_INVALID, RC_OUTCOME_COUNT_ - 1);
  assert_int_equal(rc_enum_lookup(rc_drag_model_names, "none"), RC_DRAG_NONE);
  assert_int_equal(rc_enum_lookup(rc_drag_model_names, "off"), -1);
  assert_int_equal(rc_enum_lookup(rc_gear_names, "R"), RC_GEAR_R);
  assert_string_equal(rc_phase_name((rc_phase)99), "?");
}

/* odd gears on K1, even gears and reverse on K2 */
static void test_gear_shafts(void **state) {
  (void)state;
  assert_int_equal(rc_gear_shaft(RC_GEAR_1), RC_SHAFT_ODD);
  assert_int_equal(rc_gear_shaft(RC_GEAR_7), RC_SHAFT_ODD);
  assert_int_equal(rc_gear_shaft(RC_GEAR_2), RC_SHAFT_EVEN);
  assert_int_equal(rc_gear_shaft(RC_GEAR_R), RC_SHAFT_EVEN);
}

static void test_status(void **state) {
  (void)state;
  assert_string_equal(rc_status_name(RC_OK), "ok");
  assert_string_equal(rc_status_name(RC_ERR_UNIT), "unknown or incompatible unit");
  assert_int_equal(rc_status_exit_code(RC_OK), 0);
  assert_int_equal(rc_status_exit_code(RC_ERR_RANGE), 2);
  assert_int_equal(rc_status_exit_code(RC_ERR_KEY), 2);
  assert_int_equal(rc_status_exit_code(RC_ERR_NOMEM), 1);
}

/* the one parse of a failure set: names of failure outcomes only, each once,
 * blanks around a name allowed, no empty item; the set in outcome order */
static void test_outcome_set_parse(void **state) {
  (void)state;
  unsigned set = 99;
  char err[512], buf[128];
  const unsigned bo = 1u << RC_OUTCOME_BLOCKOUT, sf = 1u << RC_OUTCOME_SYNC_FAIL;
  assert_true(rc_outcome_set_parse("SYNC_FAIL,BLOCKOUT", &set, err, sizeof err));
  assert_int_equal(set, bo | sf);
  rc_outcome_set_format(set, buf, sizeof buf);
  assert_string_equal(buf, "BLOCKOUT,SYNC_FAIL"); /* outcome order, not the list's */
  /* blanks around the names, as a YAML flow list or a quoted option gives them */
  assert_true(rc_outcome_set_parse(" BLOCKOUT ,\tSYNC_FAIL ", &set, err, sizeof err));
  assert_int_equal(set, bo | sf);
  /* every failure outcome, and exactly those (SPEC 8.1) */
  assert_true(rc_outcome_set_parse("NUMERIC,TIMEOUT,DESYNC_ABORT,EARLY_UNBLOCK,SYNC_FAIL,BLOCKOUT",
                                   &set, err, sizeof err));
  assert_int_equal(set, RC_OUTCOME_FAILURE_BITS);
  rc_outcome_set_format(set, buf, sizeof buf);
  assert_string_equal(buf, "BLOCKOUT,SYNC_FAIL,EARLY_UNBLOCK,DESYNC_ABORT,TIMEOUT,NUMERIC");
  /* names that are no failure outcome: what was given and what is expected */
  const char *not_failures[] = {"ENGAGED", "NEUTRAL", "NONE", "INVALID", "blockout", "BLOCK",
                                "BLOCKOUT_", "BLOCKOUT SYNC_FAIL"};
  for (size_t k = 0; k < sizeof not_failures / sizeof not_failures[0]; k++) {
    char list[64], want[160];
    snprintf(list, sizeof list, "TIMEOUT,%s", not_failures[k]);
    assert_false(rc_outcome_set_parse(list, &set, err, sizeof err));
    snprintf(want, sizeof want, "'%s' is no failure outcome; expected a comma-separated list of "
             "BLOCKOUT, SYNC_FAIL", not_failures[k]);
    if (!strstr(err, want)) fail_msg("%s: %s", list, err);
  }
  /* empty items: doubled, leading and trailing commas, a blank item */
  const char *empties[] = {"BLOCKOUT,,SYNC_FAIL", ",BLOCKOUT", "BLOCKOUT,", "BLOCKOUT, ,TIMEOUT",
                           ","};
  for (size_t k = 0; k < sizeof empties / sizeof empties[0]; k++) {
    assert_false(rc_outcome_set_parse(empties[k], &set, err, sizeof err));
    if (!strstr(err, "an empty item in the failure set") || !strstr(err, "expected a comma"))
      fail_msg("%s: %s", empties[k], err);
  }
  /* a name twice */
  assert_false(rc_outcome_set_parse("BLOCKOUT,TIMEOUT, BLOCKOUT", &set, err, sizeof err));
  assert_non_null(strstr(err, "'BLOCKOUT' is named twice; expected"));
  assert_non_null(strstr(err, "each once"));
  /* nothing at all */
  const char *nothing[] = {"", "  ", "\t"};
  for (size_t k = 0; k < 3; k++) {
    assert_false(rc_outcome_set_parse(nothing[k], &set, err, sizeof err));
    assert_string_equal(err, "an empty failure set; expected e.g. BLOCKOUT,SYNC_FAIL");
  }
  /* a long bad name is cut in the message, never overruns it */
  char longname[300];
  memset(longname, 'X', sizeof longname - 1);
  longname[sizeof longname - 1] = '\0';
  char small[40];
  assert_false(rc_outcome_set_parse(longname, &set, small, sizeof small));
  assert_int_equal(strlen(small), sizeof small - 1);
  /* the format into a short buffer stays terminated */
  rc_outcome_set_format(bo | sf, small, 12);
  assert_string_equal(small, "BLOCKOUT,SY");
  rc_outcome_set_format(0, buf, sizeof buf);
  assert_string_equal(buf, "");
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_names_round_trip),
      cmocka_unit_test(test_gear_shafts),
      cmocka_unit_test(test_status),
      cmocka_unit_test(test_outcome_set_parse),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

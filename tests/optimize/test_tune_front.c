/* test_tune_front.c - the trade-off front's choice, bounds, files and whether
 * its constraint binds (optimize/rc_tune_front.c), on hand-made specs with
 * hand-computed bounds: the option wins over the section's front:, an unknown
 * constraint or a bound of 0 is refused naming where it was given, the bounds
 * step from the given one toward the start's value (or half of it), a lower
 * bound tightens upwards, and a constraint that does not bind says so. */
#include <stdlib.h>
#include <string.h>

#include "optimize/rc_tune_front.h"
#include "util/rc_test.h"

/* a spec with two constraints: v_ring max <= 1.2 m/s and E_f mean <= 0 J */
static rc_tune_spec *two_constraints(void) {
  rc_tune_spec *s = calloc(1, sizeof *s);
  assert_non_null(s);
  s->n_con = 2;
  s->con[0] = (rc_tune_constraint){.metric = RC_TUNE_M_v_ring, .stat = RC_TUNE_CS_MAX,
                                   .bound = 1.2, .text = "1.2 m/s", .file = "f.yaml", .line = 7};
  s->con[1] = (rc_tune_constraint){.metric = RC_TUNE_M_E_f, .stat = RC_TUNE_CS_MEAN,
                                   .bound = 0, .text = "0 J", .file = "f.yaml", .line = 8};
  s->front_size = 5;
  snprintf(s->section_where, sizeof s->section_where, "f.yaml:3");
  return s;
}

static void test_path(void **state) {
  (void)state;
  char buf[128];
  rc_tune_front_path("tuned.yaml", 1, buf, sizeof buf);
  assert_string_equal(buf, "tuned_front1.yaml");
  rc_tune_front_path("out/a.b/tuned.dcm", 12, buf, sizeof buf);
  assert_string_equal(buf, "out/a.b/tuned_front12.dcm");
  /* a dot in a folder name is not an extension */
  rc_tune_front_path("out/a.b/tuned", 3, buf, sizeof buf);
  assert_string_equal(buf, "out/a.b/tuned_front3");
}

static void test_resolve(void **state) {
  (void)state;
  rc_tune_spec *s = two_constraints();
  rc_tune_front *f = malloc(sizeof *f);
  assert_non_null(f);
  rc_diag diag = {{0}};
  /* neither the option nor the section: no front, the section's size */
  assert_int_equal(rc_tune_front_resolve(s, "f.yaml", NULL, 0, f, &diag), RC_OK);
  assert_null(f->name);
  assert_int_equal(f->k, 5);
  /* the option, with its size */
  assert_int_equal(rc_tune_front_resolve(s, "f.yaml", "v_ring:max", 3, f, &diag), RC_OK);
  assert_string_equal(f->name, "v_ring:max");
  assert_string_equal(f->src, "--front");
  assert_int_equal(f->con, 0);
  assert_int_equal(f->k, 3);
  /* the section's front:, named by its place */
  snprintf(s->front, sizeof s->front, "v_ring:max");
  snprintf(s->where[RC_TK_FRONT], sizeof s->where[RC_TK_FRONT], "f.yaml:9");
  assert_int_equal(rc_tune_front_resolve(s, "f.yaml", NULL, 0, f, &diag), RC_OK);
  assert_string_equal(f->src, "f.yaml:9: tune.front");
  assert_int_equal(f->con, 0);
  /* not a constraint: the ones there are */
  assert_int_equal(rc_tune_front_resolve(s, "f.yaml", "P_f_peak:p99", 0, f, &diag),
                   RC_ERR_VALUE);
  assert_non_null(strstr(diag.msg, "--front P_f_peak:p99: not a constraint of f.yaml's tune: "
                                   "section (f.yaml:3)"));
  assert_non_null(strstr(diag.msg, "expected one of v_ring:max, E_f:mean"));
  /* a bound of 0 cannot be tightened: where it was given */
  assert_int_equal(rc_tune_front_resolve(s, "f.yaml", "E_f:mean", 0, f, &diag), RC_ERR_VALUE);
  assert_non_null(strstr(diag.msg, "--front E_f:mean: the bound is 0 (f.yaml:8)"));
  /* no constraints at all: how to write one */
  s->n_con = 0;
  assert_int_equal(rc_tune_front_resolve(s, "f.yaml", "v_ring:max", 0, f, &diag), RC_ERR_VALUE);
  assert_non_null(strstr(diag.msg, "expected a constraints: entry for it first"));
  free(f);
  free(s);
}

static void test_bounds(void **state) {
  (void)state;
  rc_tune_spec *s = two_constraints();
  rc_tune_front f = {.name = "v_ring:max", .con = 0, .k = 4};
  rc_tune_summary first = {0};
  /* the start below the bound: k steps from 1.2 toward 0.6, the last one above it */
  first.in_before.con_value[0] = 0.6;
  const double want[4] = {1.2, 1.05, 0.9, 0.75};
  for (int i = 0; i < 4; i++) assert_close(rc_tune_front_bound(s, &first, &f, i), want[i], 1e-12);
  /* the start above the bound (or undefined): toward half the bound */
  first.in_before.con_value[0] = 1.5;
  assert_close(rc_tune_front_bound(s, &first, &f, 2), 0.9, 1e-12);
  first.in_before.con_value[0] = NAN;
  assert_close(rc_tune_front_bound(s, &first, &f, 4), 0.6, 1e-12);
  /* a lower bound (index_margin min >= 1) tightens upwards: toward 2, or 1.5 */
  s->con[0] = (rc_tune_constraint){.metric = RC_TUNE_M_index_margin, .stat = RC_TUNE_CS_MIN,
                                   .bound = 1.0};
  first.in_before.con_value[0] = 2.0;
  assert_close(rc_tune_front_bound(s, &first, &f, 1), 1.25, 1e-12);
  first.in_before.con_value[0] = 0.5;
  assert_close(rc_tune_front_bound(s, &first, &f, 2), 1.25, 1e-12);
  free(s);
}

static void test_judge(void **state) {
  (void)state;
  rc_tune_spec *s = two_constraints();
  rc_tune_front *f = calloc(1, sizeof *f);
  assert_non_null(f);
  *f = (rc_tune_front){.name = "v_ring:max", .con = 0, .k = 4};
  snprintf(f->src, sizeof f->src, "--front");
  rc_tune_summary first = {0};
  first.in_before.con_value[0] = 0.6; /* the second bound: 1.05 */
  /* the tuned gains at 1.1 reach the second bound: it binds */
  first.in_after.con_value[0] = 1.1;
  assert_true(rc_tune_front_judge(s, &first, f));
  assert_string_equal(f->warning, "");
  /* no sample defines the value: counted as broken, it binds */
  first.in_after.con_value[0] = NAN;
  assert_true(rc_tune_front_judge(s, &first, f));
  /* at 0.8 the first two calibrations are the same: a flat front, said */
  first.in_after.con_value[0] = 0.8;
  assert_false(rc_tune_front_judge(s, &first, f));
  assert_non_null(strstr(f->warning, "--front v_ring:max: the constraint does not bind: the tuned "
                                     "gains give 800 mm/s, below its bound 1200 mm/s and below the "
                                     "next bound of the front 1050 mm/s"));
  free(f);
  free(s);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_path),
      cmocka_unit_test(test_resolve),
      cmocka_unit_test(test_bounds),
      cmocka_unit_test(test_judge),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

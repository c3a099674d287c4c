/* test_tune_points.c - the operating points of the tune: section
 * (params/rc_tune_points.c): files and weights, and their checks. */
#include <math.h>
#include <string.h>

#include "rc_tune_fixture.h"

static void test_points(void **state) {
  fx *f = *state;
  static const char tun[] = "  tunables:\n    controller.presync.Kp: {lower: 10, upper: 200}\n";
  char more[2048], other[PATH_MAX + 512];
  snprintf(other, sizeof other, "base: %s\nclutch_drag: {mu_cd: 0.05}\n", f->t->thesis);
  wfile(f, "cold.yaml", other);
  int w = snprintf(more, sizeof more,
           "  points:\n"
           "    warm: {file: %s, weight: 1}\n"
           "    cold: {file: cold.yaml, weight: 2.5}\n"
           "    cold2: {file: cold.yaml}\n"
           "%s",
           f->t->thesis, tun);
  assert_true(w > 0 && (size_t)w < sizeof more);
  rc_status st = read_tune(f, "p.yaml", more);
  if (st != RC_OK) print_error("%s\n", f->t->diag.msg);
  assert_int_equal(st, RC_OK);
  assert_int_equal(f->spec.n_pts, 3);
  assert_string_equal(f->spec.pts[0].name, "warm");
  assert_string_equal(f->spec.pts[0].path, f->t->thesis);
  char want[PATH_MAX + 32];
  snprintf(want, sizeof want, "%s/cold.yaml", f->t->dir); /* next to the file naming it */
  assert_string_equal(f->spec.pts[1].path, want);
  assert_true(f->spec.pts[1].weight == 2.5 && f->spec.pts[2].weight == 1);
  assert_int_equal(f->spec.pts[1].line, 5);
  /* errors */
  tune_fails(f, "  points:\n    a: {file: cold.yaml, weight: 0}\n", RC_ERR_RANGE, 4,
             "points.a.weight", "0 is not positive; expected a weight > 0");
  tune_fails(f, "  points:\n    a: {file: cold.yaml, weight: -2}\n", RC_ERR_RANGE, 4,
             "points.a.weight", "expected a weight > 0");
  tune_fails(f, "  points:\n    a: {file: cold.yaml, wieght: 2}\n", RC_ERR_KEY, 4,
             "points.a.wieght", "expected file or weight");
  tune_fails(f, "  points:\n    a: {file: nowhere.yaml}\n", RC_ERR_IO, 4, "points.a.file",
             "cannot read");
  snprintf(more, sizeof more, "  points:\n    a: {weight: 2}\n%s", tun);
  tune_fails(f, more, RC_ERR_MISSING, 4, "points.a", "no file");
}

/* a point with another controller mode or other tunables */
static void test_point_check(void **state) {
  fx *f = *state;
  char text[3 * PATH_MAX];
  snprintf(text, sizeof text, "base: %s\ncontroller: {mode: single_pi}\n", f->t->thesis);
  const char *single = wfile(f, "single.yaml", text);
  snprintf(text, sizeof text,
           "base: %s\ntune:\n  tunables:\n    controller.presync.Kp: {lower: 10, upper: 300}\n",
           f->t->thesis);
  const char *wide = wfile(f, "wide.yaml", text);
  snprintf(text, sizeof text,
           "base: %s\ntune:\n  points:\n    a: {file: single.yaml}\n    b: {file: wide.yaml}\n"
           "    c: {file: %s}\n"
           "  tunables:\n    controller.presync.Kp: {lower: 10, upper: 200}\n",
           f->t->thesis, f->t->thesis);
  const char *path = wfile(f, "pc.yaml", text);
  assert_int_equal(resolve(f, path), RC_OK);
  rc_param_set *ps = malloc(sizeof *ps);
  assert_non_null(ps);
  assert_int_equal(rc_params_load(single, NULL, 0, ps, &f->t->diag), RC_OK);
  assert_int_equal(rc_tune_spec_check_point(&f->spec, 0, f->t->set, ps, &f->t->diag),
                   RC_ERR_VALUE);
  char where[PATH_MAX + 64];
  snprintf(where, sizeof where, "%s/pc.yaml:4: tune.points.a.file: ", f->t->dir);
  assert_starts(f->t->diag.msg, where);
  assert_has(f->t->diag.msg, "controller.mode: single_pi, the tuned file supervisor");
  assert_int_equal(rc_params_load(wide, NULL, 0, ps, &f->t->diag), RC_OK);
  assert_int_equal(rc_tune_spec_check_point(&f->spec, 1, f->t->set, ps, &f->t->diag),
                   RC_ERR_VALUE);
  /* the other bound is blamed on the point file's own line (issue 18 item 16),
   * with where the point is named */
  snprintf(where, sizeof where, "%s/wide.yaml:4: tune.tunables.controller.presync.Kp: [10, 300] "
           "in operating point b (named at %s/pc.yaml:5)", f->t->dir, f->t->dir);
  assert_starts(f->t->diag.msg, where);
  assert_has(f->t->diag.msg, "expected controller.presync.Kp in [10, 200]");
  assert_int_equal(rc_params_load(f->t->thesis, NULL, 0, ps, &f->t->diag), RC_OK);
  assert_int_equal(rc_tune_spec_check_point(&f->spec, 2, f->t->set, ps, &f->t->diag), RC_OK);
  free(ps);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_points, setup, teardown),
      cmocka_unit_test_setup_teardown(test_point_check, setup, teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

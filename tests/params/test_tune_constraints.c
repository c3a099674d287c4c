/* test_tune_constraints.c - the constraints of the tune: section
 * (params/rc_tune_constraints.c): metrics, statistics, bounds with units, and
 * the Wilson bound a sample set allows. */
#include <math.h>
#include <string.h>

#include "rc_tune_fixture.h"

static void test_constraints(void **state) {
  fx *f = *state;
  static const char tun[] = "  tunables:\n    controller.presync.Kp: {lower: 10, upper: 200}\n";
  char more[2048];
  snprintf(more, sizeof more,
           "  constraints:\n"
           "    v_ring: {p99: 500 mm/s, max: 0.6 m/s}\n"
           "    E_f: {mean: 90 J}\n"
           "    P_f_peak: {p99: 1.2 kW}\n"
           "    F_peak: {max: 0.6 kN}\n"
           "    blocking_safety: {cvar95: 3}\n"
           "    constraints.t_engage.p50: 200 ms\n"
           "    blockout_rate: {upper95: 0.002}\n"
           "%s",
           tun);
  /* a dotted key inside the mapping is its own metric path: refused */
  assert_int_equal(read_tune(f, "c.yaml", more), RC_ERR_KEY);
  snprintf(more, sizeof more,
           "  constraints:\n"
           "    v_ring: {p99: 500 mm/s, max: 0.6 m/s}\n"
           "    E_f: {mean: 90 J}\n"
           "    P_f_peak: {p99: 1.2 kW}\n"
           "    F_peak: {max: 0.6 kN}\n"
           "    blocking_safety: {cvar95: 3}\n"
           "    t_engage: {p50: 200 ms}\n"
           "    blockout_rate: {upper95: 0.002, rate: 0}\n"
           "  constraints.E_f.p90: 0.1 kJ\n"
           "%s",
           tun);
  rc_status st = read_tune(f, "c.yaml", more);
  if (st != RC_OK) print_error("%s\n", f->t->diag.msg);
  assert_int_equal(st, RC_OK);
  const rc_tune_spec *s = &f->spec;
  assert_int_equal(s->n_con, 10);
  static const struct {
    rc_tune_metric m;
    rc_tune_cstat c;
    double bound;
    int line;
  } want[] = {{RC_TUNE_M_v_ring, RC_TUNE_CS_P99, 0.5, 4},
              {RC_TUNE_M_v_ring, RC_TUNE_CS_MAX, 0.6, 4},
              {RC_TUNE_M_E_f, RC_TUNE_CS_MEAN, 90, 5},
              {RC_TUNE_M_P_f_peak, RC_TUNE_CS_P99, 1200, 6},
              {RC_TUNE_M_F_peak, RC_TUNE_CS_MAX, 600, 7},
              {RC_TUNE_M_blocking_safety, RC_TUNE_CS_CVAR95, 3, 8},
              {RC_TUNE_M_t_engage, RC_TUNE_CS_P50, 0.2, 9},
              {RC_TUNE_M_BLOCKOUT_RATE, RC_TUNE_CS_UPPER95, 0.002, 10},
              {RC_TUNE_M_BLOCKOUT_RATE, RC_TUNE_CS_RATE, 0, 10},
              {RC_TUNE_M_E_f, RC_TUNE_CS_P90, 100, 11}};
  for (int k = 0; k < 10; k++) {
    assert_int_equal(s->con[k].metric, want[k].m);
    assert_int_equal(s->con[k].stat, want[k].c);
    assert_true(fabs(s->con[k].bound - want[k].bound) <= 1e-12 * want[k].bound);
    assert_int_equal(s->con[k].line, want[k].line);
  }
  assert_string_equal(s->con[3].text, "1.2 kW");

  /* the errors: file, line, key, what was expected */
  tune_fails(f, "  constraints:\n    v_rng: {p99: 0.5 m/s}\n", RC_ERR_KEY, 4,
             "constraints.v_rng.p99", "unknown metric \"v_rng\"; expected one of t_engage");
  tune_fails(f, "  constraints:\n    v_ring: {p98: 0.5 m/s}\n", RC_ERR_KEY, 4,
             "constraints.v_ring.p98",
             "unknown statistic \"p98\" of v_ring; expected mean, p50, p90, p95, p99, max or "
             "cvar95");
  tune_fails(f, "  constraints:\n    v_ring: {upper95: 0.5 m/s}\n", RC_ERR_KEY, 4,
             "constraints.v_ring.upper95", "unknown statistic");
  tune_fails(f, "  constraints:\n    blockout_rate: {p99: 0.1}\n", RC_ERR_KEY, 4,
             "constraints.blockout_rate.p99", "expected rate or upper95");
  tune_fails(f, "  constraints:\n    v_ring: {p99: 0.5}\n", RC_ERR_UNIT, 4,
             "constraints.v_ring.p99", "has no unit; expected a number with a unit of m/s");
  /* every unit message of a bound says the same: a number with a unit (never
   * the parameters' "a bare number in m/s", which the bound refuses) */
  tune_fails(f, "  constraints:\n    v_ring: {p99: 0.5 N}\n", RC_ERR_UNIT, 4,
             "constraints.v_ring.p99",
             "\"N\" is a force, not a speed; expected a number with a unit of m/s (m/s, mm/s, "
             "km/h)");
  tune_fails(f, "  constraints:\n    v_ring: {p99: 300 ms}\n", RC_ERR_UNIT, 4,
             "constraints.v_ring.p99",
             "\"ms\" is a time, not a speed; expected a number with a unit of m/s (m/s, mm/s, "
             "km/h)");
  tune_fails(f, "  constraints:\n    E_f: {mean: 90}\n", RC_ERR_UNIT, 4, "constraints.E_f.mean",
             "has no unit; expected a number with a unit of J (J, kJ, mJ)");
  tune_fails(f, "  constraints:\n    P_f_peak: {p99: 1.2 kN}\n", RC_ERR_UNIT, 4,
             "constraints.P_f_peak.p99", "\"kN\" is not a unit of W; expected a number with a unit of W (W, kW, mW)");
  tune_fails(f, "  constraints:\n    blockout_rate: {rate: 1.5}\n", RC_ERR_RANGE, 4,
             "constraints.blockout_rate.rate", "outside [0, 1]");
  tune_fails(f, "  constraints:\n    blockout_rate: {rate: 1 %}\n", RC_ERR_UNIT, 4,
             "constraints.blockout_rate.rate", "");
  tune_fails(f, "  constraints:\n    v_ring: 0.5 m/s\n", RC_ERR_VALUE, 4, "constraints.v_ring",
             "expected {p99: BOUND}");
  tune_fails(f, "  constraints: 3\n", RC_ERR_VALUE, 3, "constraints", "not a mapping");
  /* none removes a base file's constraint */
  snprintf(more, sizeof more, "  constraints:\n    E_f: {mean: none}\n%s", tun);
  assert_int_equal(read_tune(f, "c2.yaml", more), RC_OK);
  assert_int_equal(f->spec.n_con, 0);
}

/* an upper95 bound that no block-out-free set of that size can meet */
static void test_constraint_resolve(void **state) {
  fx *f = *state;
  char text[PATH_MAX + 4096];
  snprintf(text, sizeof text,
           "base: %s\n"
           "tune:\n"
           "  samples: 400\n"
           "  constraints:\n"
           "    blockout_rate: {upper95: 0.002}\n"
           "  tunables:\n"
           "    controller.presync.Kp: {lower: 10, upper: 200}\n",
           f->t->thesis);
  const char *path = wfile(f, "u.yaml", text);
  assert_int_equal(resolve(f, path), RC_ERR_VALUE);
  /* z^2 / (400 + z^2) = 0.0095 > 0.002; it needs ceil(z^2/0.002 - z^2) = 1917 samples */
  assert_has(f->t->diag.msg, "u.yaml:5: tune.constraints.blockout_rate.upper95: 0.002 cannot "
                             "hold with 400 samples");
  assert_has(f->t->diag.msg, "expected at least 1917 samples");
  snprintf(text, sizeof text,
           "base: %s\n"
           "tune:\n"
           "  samples: 1917\n"
           "  constraints:\n"
           "    blockout_rate: {upper95: 0.002}\n"
           "  tunables:\n"
           "    controller.presync.Kp: {lower: 10, upper: 200}\n",
           f->t->thesis);
  path = wfile(f, "u.yaml", text);
  rc_status st = resolve(f, path);
  if (st != RC_OK) print_error("%s\n", f->t->diag.msg);
  assert_int_equal(st, RC_OK);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_constraints, setup, teardown),
      cmocka_unit_test_setup_teardown(test_constraint_resolve, setup, teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

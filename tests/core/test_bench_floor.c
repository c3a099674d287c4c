/* test_bench_floor.c - the latency floor of `railcal bench`: the bare P2 step
 * against the closed forms of Stribeck's three regimes, the drags by hand, the
 * chain count clamp, and the plant's own P2 step (it must be that step). */
#include "core/rc_bench_floor.h"
#include "core/rc_plant.h"
#include "util/rc_fixture.h"

static const double pi = 3.14159265358979323846;
static const double dt = 1e-5;
/* Table 2 by hand: gear 2 with the thesis reflection, cone arm R_c/sin(alpha_c),
 * Stribeck S = k |dw|/F_ax with k = mu_oil 4 pi R_c b sin(alpha_c) */
static const double J = 0.0009 + 0.105 / (2.23 * 2.23);
static double arm(void) { return 0.041 / sin(8.0 * pi / 180.0); }
static double k_S(void) { return 0.07221 * 4 * pi * 0.041 * 0.0695 * sin(8.0 * pi / 180.0); }

/* drags off, mu_solid (S far below S1): the gear gains 0.09 F_ax arm/J per
 * second; chain c starts at c rad/s, the sum adds 0 + 1 + ... */
static void test_floor_solid_friction(void **state) {
  (void)state;
  const char *sets[] = {"clutch_drag.model=none"};
  rc_model *m = rc_fixture_model(RC_THESIS, sets, RC_NSETS(sets));
  const double F_ax = 100.0, w_sl = 50.0;
  assert_true(k_S() * w_sl / F_ax < 0.01);
  double gain = 1000 * 0.09 * F_ax * arm() / J * dt; /* 1.2 rad/s: far from w_sl */
  assert_close(rc_bench_floor(m, F_ax, w_sl, 1000, 1), gain, 1e-12 * gain);
  assert_close(rc_bench_floor(m, F_ax, w_sl, 1000, 3), 3 * gain + 3.0, 1e-12 * gain);
  /* the chain count is clamped to 1 .. RC_FLOOR_CHAINS_MAX */
  assert_close(rc_bench_floor(m, F_ax, w_sl, 1000, 0), gain, 1e-12 * gain);
  const int n = RC_FLOOR_CHAINS_MAX;
  assert_close(rc_bench_floor(m, F_ax, w_sl, 1000, 1000), n * gain + n * (n - 1) / 2.0,
               1e-12 * n * gain);
  /* a gear faster than the sleeve is slowed down */
  assert_close(rc_bench_floor(m, F_ax, -w_sl, 1000, 1), -gain, 1e-12 * gain);
  free(m);
}

/* one step from rest in the other two Stribeck regimes: S = 10 >= S2 gives
 * mu_v = 0.02; S = 2 gives mu = 0.09 + 0.07 (0.5 - 2)/4.5 = 0.0667 */
static void test_floor_stribeck_regimes(void **state) {
  (void)state;
  const char *sets[] = {"clutch_drag.model=none"};
  rc_model *m = rc_fixture_model(RC_THESIS, sets, RC_NSETS(sets));
  const double w_sl = 50.0;
  double F_v = k_S() * w_sl / 10.0, F_mid = k_S() * w_sl / 2.0;
  double w_v = 0.02 * F_v * arm() / J * dt;
  assert_close(rc_bench_floor(m, F_v, w_sl, 1, 1), w_v, 1e-9 * w_v);
  double mu_mid = 0.09 + 0.07 * (0.5 - 2.0) / 4.5;
  assert_close(mu_mid, 0.2 / 3.0, 1e-15);
  double w_mid = mu_mid * F_mid * arm() / J * dt;
  assert_close(rc_bench_floor(m, F_mid, w_sl, 1, 1), w_mid, 1e-9 * w_mid);
  free(m);
}

/* one step with Liu's drag k_cd i (w_cc - i w) and the other drag
 * -(T_d0 + c_d |w|) (none at w = 0): chains at w = 0 and w = 1 rad/s */
static void test_floor_drags(void **state) {
  (void)state;
  const char *sets[] = {"clutch_drag.T_d0=0.5", "clutch_drag.c_d=0.01"};
  rc_model *m = rc_fixture_model(RC_THESIS, sets, RC_NSETS(sets));
  const double F_ax = 100.0, w_sl = 50.0, i = 2.23, w_cc = w_sl * 1.41;
  double k_cd = 8 * pi * 0.0315 * (0.106 * 0.106 - 0.0965 * 0.0965) * 0.10125 * 0.10125 / 4.1e-4;
  double T_c = 0.09 * F_ax * arm();
  double w0 = (T_c + k_cd * i * w_cc) / J * dt;
  double w1 = 1.0 + (T_c + k_cd * i * (w_cc - i * 1.0) - (0.5 + 0.01 * 1.0)) / J * dt;
  assert_close(rc_bench_floor(m, F_ax, w_sl, 1, 1), w0, 1e-12 * w0);
  assert_close(rc_bench_floor(m, F_ax, w_sl, 1, 2), w0 + w1, 1e-12 * w1);
  free(m);
}

/* the floor is the plant's P2 step: 2000 steps of both from w_tg = 0 agree
 * (drags on: Liu, T_d0, c_d; F_fric_c = 0, so F_ax = F) */
static void test_floor_is_the_p2_step(void **state) {
  (void)state;
  const char *sets[] = {"clutch_drag.T_d0=0.5", "clutch_drag.c_d=0.01"};
  rc_model *m = rc_fixture_model(RC_THESIS, sets, RC_NSETS(sets));
  const double F = 100.0, w_sl = 50.0;
  rc_plant s;
  rc_plant_events ev;
  rc_plant_reset(m, &s);
  s.phase = RC_PHASE_P2;
  s.x = 2.5e-3;
  s.w_tg = 0.0;
  for (long k = 0; k < 2000; k++) {
    rc_plant_input in = {k * dt, F, w_sl * m->i_cg, 0.0, 0.0};
    assert_int_equal(rc_plant_step(m, &s, &in, &ev), RC_OUTCOME_NONE);
  }
  assert_int_equal(s.phase, RC_PHASE_P2);
  assert_true(s.w_tg > 1.0);
  assert_close(rc_bench_floor(m, F, w_sl, 2000, 1), s.w_tg, 1e-12 * s.w_tg);
  free(m);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_floor_solid_friction),
      cmocka_unit_test(test_floor_stribeck_regimes),
      cmocka_unit_test(test_floor_drags),
      cmocka_unit_test(test_floor_is_the_p2_step),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

/* test_controller.c - the TCU driven by synthetic sensor signals alone.
 *
 * No plant exists in these tests: the controller's only input is rc_sensors
 * (time, rail position, clutch speeds), which shows that its state machine runs
 * from sensor signals and never from the plant's phase. */
#include <string.h>

#include "core/rc_controller.h"
#include "core/rc_rng.h"
#include "util/rc_fixture.h"

static const double h = 1e-5; /* ctrl_dt = dt by default */

typedef struct feed {
  const rc_model *m;
  rc_controller *c;
  long k;
} feed;

/* one sample at time k*h with position x and measured w_sl - w_tg = dw */
static double sample(feed *f, double x, double dw) {
  const rc_model *m = f->m;
  double w_cc = m->w_cc.v[0], w_sl = w_cc / m->i_cg;
  rc_sensors s = {.t = f->k * h, .x = x, .w_cc = w_cc, .w_oc = (w_sl - dw) * m->i_tg};
  f->k++;
  return rc_controller_sample(m, f->c, &s);
}

static rc_controller *new_controller(const rc_model *m) {
  rc_controller *c = calloc(1, sizeof *c);
  assert_non_null(c);
  rc_controller_reset(m, c, 7, 0);
  return c;
}

/* the supervisor walks PRESYNC -> SYNC -> UNBLOCK -> INDEX -> OVERRIDE -> ENGAGED */
static void test_supervisor_sequence(void **state) {
  (void)state;
  rc_model *m = rc_fixture_model(RC_DOWNSHIFT, NULL, 0);
  rc_controller *c = new_controller(m);
  feed f = {m, c, 0};

  /* PRESYNC: PI towards x_ring + dx1, a pure P law at Ki = 0 */
  double I = sample(&f, 0.0, 80.0);
  assert_int_equal(c->state, RC_CTRL_PRESYNC);
  assert_true(c->commanded);
  assert_close(I, m->presync_Kp * (m->x_ring + m->dx1) + m->presync_Ki * (m->x_ring + m->dx1) * h,
               1e-12);
  for (int i = 0; i < 100; i++) sample(&f, 1e-3, 80.0);
  assert_int_equal(c->state, RC_CTRL_PRESYNC);

  /* at the ring with a speed difference: SYNC, open-loop ramp I_sync0 -> I_sync */
  I = sample(&f, m->x_ring, 80.0);
  assert_int_equal(c->state, RC_CTRL_SYNC);
  assert_close(I, m->I_sync0, 1e-12);
  long n_half = (long)(m->t_ramp / 2 / h + 0.5);
  for (long i = 1; i < n_half; i++) sample(&f, m->x_ring, 60.0);
  I = sample(&f, m->x_ring, 40.0);
  assert_close(I, 0.5 * (m->I_sync0 + m->I_sync), 1e-9);
  for (long i = 0; i < 3 * n_half; i++) I = sample(&f, m->x_ring, 20.0);
  assert_close(I, m->I_sync, 0.0);

  /* synchronized: UNBLOCK, PI towards x_gear + dx3 (integrator reset) */
  I = sample(&f, m->x_ring, 0.3);
  assert_int_equal(c->state, RC_CTRL_UNBLOCK);
  double e = m->x_gear + m->dx3 - m->x_ring;
  assert_close(I, fmin(m->unblock_Kp * e + m->unblock_Ki * e * h, m->I_max), 1e-12);
  /* a relative speed while the ring is turned does not send it back to SYNC */
  sample(&f, m->x_ring_free, 5.0);
  assert_int_equal(c->state, RC_CTRL_UNBLOCK);

  /* the gear splines: INDEX */
  sample(&f, m->x_gear + 1e-4, 0.0);
  assert_int_equal(c->state, RC_CTRL_INDEX);

  /* the rail stops: once v_est <= v_trig for t_trig, OVERRIDE */
  double x_stuck = m->x_gear + 1e-4;
  long n_trig = (long)(m->t_trig / h + 0.5);
  long k_below = -1;
  double I_index = 0.0;
  for (long i = 0; i < 100000 && c->state == RC_CTRL_INDEX; i++) {
    I_index = c->I;
    sample(&f, x_stuck, 0.0);
    if (k_below < 0 && c->v_est <= m->v_trig) k_below = f.k - 1;
  }
  assert_int_equal(c->state, RC_CTRL_OVERRIDE);
  assert_true(k_below >= 0);
  assert_int_equal(f.k - 1 - k_below, n_trig);
  assert_close(c->I, fmin(fmax(m->I_override, I_index), m->I_max), 0.0);

  /* engaged: holding current */
  I = sample(&f, m->x_in, 0.0);
  assert_int_equal(c->state, RC_CTRL_ENGAGED);
  assert_close(I, m->I_hold, 0.0);
  free(c);
  free(m);
}

/* several transitions chain within one sample */
static void test_transitions_chain(void **state) {
  (void)state;
  rc_model *m = rc_fixture_model(RC_DOWNSHIFT, NULL, 0);
  rc_controller *c = new_controller(m);
  feed f = {m, c, 0};
  sample(&f, m->x_gear + 1e-4, 0.0);
  assert_int_equal(c->state, RC_CTRL_INDEX);
  free(c);
  free(m);
}

/* timers count samples: a trigger that holds for exactly n_trig samples fires at
 * its n_trig-th sample after the start, whatever the start time (a difference
 * of sample times, 22500*h - 22300*h < 200*h, must not delay it) */
static void test_trigger_exact_samples(void **state) {
  (void)state;
  rc_model *m = rc_fixture_model(RC_DOWNSHIFT, NULL, 0);
  rc_controller *c = new_controller(m);
  long n_trig = (long)(m->t_trig / h + 0.5);
  assert_int_equal(n_trig, 200);
  double x_stuck = m->x_gear + 1e-4;
  long late = 0;
  for (long k0 = 0; k0 < 40000; k0++) {
    rc_controller_reset(m, c, 7, 0);
    feed f = {m, c, k0};
    /* the first sample commands, chains to INDEX and starts the trigger: the rail
     * stands still, v_est = 0 <= v_trig */
    sample(&f, x_stuck, 0.0);
    assert_int_equal(c->state, RC_CTRL_INDEX);
    long n = 0;
    while (c->state == RC_CTRL_INDEX && n < 1000) {
      sample(&f, x_stuck, 0.0);
      n++;
    }
    assert_int_equal(c->state, RC_CTRL_OVERRIDE);
    if (n != n_trig) late++;
  }
  assert_int_equal(late, 0);
  free(c);
  free(m);
}

/* PI: backward-Euler integral, clamping anti-windup, output limit */
static void test_pi_antiwindup(void **state) {
  (void)state;
  rc_pi pi = {0};
  double u = rc_pi_update(&pi, 1e-3, 100.0, 1000.0, 1e-3, 1.0);
  assert_close(pi.Iacc, 1e-6, 1e-18);
  assert_close(u, 0.1 + 1000.0 * 1e-6, 1e-15);
  /* saturated with the error pushing further: the integral is held */
  pi.Iacc = 0.0;
  u = rc_pi_update(&pi, 0.02, 100.0, 1000.0, 1e-3, 1.0);
  assert_close(u, 1.0, 0.0);
  assert_close(pi.Iacc, 0.0, 0.0);
  /* saturated but the error pulls back: it integrates */
  pi.Iacc = 2e-3;
  u = rc_pi_update(&pi, -1e-3, 100.0, 1000.0, 1e-3, 1.0);
  assert_close(pi.Iacc, 2e-3 - 1e-6, 1e-18);
  assert_close(u, 1.0, 0.0); /* -0.1 + 1.999 A, clamped */
  /* negative saturation */
  pi.Iacc = 0.0;
  u = rc_pi_update(&pi, -0.05, 100.0, 0.0, 1e-3, 1.0);
  assert_close(u, -1.0, 0.0);
}

/* rail speed estimate: first-order filter of the position difference */
static void test_speed_estimate(void **state) {
  (void)state;
  rc_model *m = rc_fixture_model(RC_DOWNSHIFT, NULL, 0);
  rc_controller *c = new_controller(m);
  feed f = {m, c, 0};
  double v0 = 0.2, alpha = h / (m->tau_v + h);
  assert_close(m->v_alpha, alpha, 1e-18);
  sample(&f, 0.0, 80.0);
  assert_close(c->v_est, 0.0, 0.0); /* x_m_prev = x_m at the first sample */
  for (int n = 1; n <= 200; n++) {
    sample(&f, v0 * n * h, 80.0);
    assert_close(c->v_est, v0 * (1.0 - pow(1.0 - alpha, n)), 1e-12);
  }
  free(c);
  free(m);
}

/* sensor model: seeded Gaussian noise, then quantization */
static void test_sensor_noise(void **state) {
  (void)state;
  const char *sets[] = {"controller.sigma_x=1e-5", "controller.q_x=1e-6"};
  rc_model *m = rc_fixture_model(RC_DOWNSHIFT, sets, RC_NSETS(sets));
  rc_controller *c = new_controller(m);
  feed f = {m, c, 0};
  double sum = 0, sum2 = 0;
  int n = 20000;
  for (int i = 0; i < n; i++) {
    sample(&f, 1e-3, 80.0);
    double q = c->x_m / 1e-6;
    assert_close(q, nearbyint(q), 1e-6); /* on the 1 um grid */
    double e = c->x_m - 1e-3;
    sum += e;
    sum2 += e * e;
  }
  assert_close(sum / n, 0.0, 5 * 1e-5 / sqrt(n));
  assert_rel(sqrt(sum2 / n), sqrt(1e-10 + 1e-12 / 12), 0.03);
  /* the stream is Random123's Philox2x64-10 (known answer for counter 0, key 0:
   * ca00a0459843d731 66c24222c9a845b5), Box-Muller on the two words mapped to
   * the odd multiples of 2^-53 */
  philox2x64_ctr_t kat = rc_philox2(0, 0, 0);
  assert_true(kat.v[0] == 0xca00a0459843d731ULL && kat.v[1] == 0x66c24222c9a845b5ULL);
  double u1 = ((double)(0xca00a0459843d731ULL >> 12) + 0.5) / 4503599627370496.0;
  double u2 = ((double)(0x66c24222c9a845b5ULL >> 12) + 0.5) / 4503599627370496.0;
  assert_close(rc_gauss(0, 0, 0), sqrt(-2.0 * log(u1)) * cos(2.0 * 3.14159265358979323846 * u2),
               1e-15);
  /* the stream depends on (seed, sample, counter) only */
  assert_true(rc_gauss(7, 3, 11) != rc_gauss(7, 4, 11));
  assert_true(rc_gauss(7, 3, 11) != rc_gauss(8, 3, 11));
  free(c);
  free(m);
}

/* speed_crossing: command t_lead before the predicted crossing */
static void test_speed_crossing_lead(void **state) {
  (void)state;
  const char *sets[] = {"controller.start=speed_crossing"};
  rc_model *m = rc_fixture_model(RC_DOWNSHIFT, sets, RC_NSETS(sets));
  rc_controller *c = new_controller(m);
  feed f = {m, c, 0};
  /* w_sl - w_tg closes linearly at 100 rad/s^2 and crosses at t = 0.2 s */
  while (!c->commanded && f.k < 100000) sample(&f, 0.0, 100.0 * (0.2 - f.k * h));
  assert_true(c->commanded);
  assert_close(c->t_command, 0.2 - m->t_lead, 1.01 * h);
  assert_int_equal(c->state, RC_CTRL_PRESYNC);
  free(c);
  free(m);
}

/* speed_crossing: a growing difference commands at once; no slope waits t_wait_max */
static void test_speed_crossing_growing_and_timeout(void **state) {
  (void)state;
  const char *sets[] = {"controller.start=speed_crossing"};
  rc_model *m = rc_fixture_model(RC_DOWNSHIFT, sets, RC_NSETS(sets));
  rc_controller *c = new_controller(m);
  feed f = {m, c, 0};
  while (!c->commanded && f.k < 100000) sample(&f, 0.0, 10.0 + 50.0 * f.k * h);
  assert_close(c->t_command, h, 0.0); /* the second sample has a slope */
  rc_controller_reset(m, c, 7, 0);
  f.k = 0;
  while (!c->commanded && f.k < 100000) {
    sample(&f, 0.0, 10.0);
    if (!c->commanded) assert_int_equal(c->state, RC_CTRL_WAIT);
  }
  assert_close(c->t_command, m->t_wait_max, 1.01 * h);
  rc_controller_reset(m, c, 7, 0);
  f.k = 0;
  sample(&f, 0.0, 0.4); /* within delta_cross: at once */
  assert_true(c->commanded);
  free(c);
  free(m);
}

/* single_pi: one PI towards x_in + dx_ref until engaged */
static void test_single_pi(void **state) {
  (void)state;
  const char *sets[] = {"controller.mode=single_pi"};
  rc_model *m = rc_fixture_model(RC_DOWNSHIFT, sets, RC_NSETS(sets));
  rc_controller *c = new_controller(m);
  feed f = {m, c, 0};
  double I = sample(&f, 0.0, 80.0);
  assert_int_equal(c->state, RC_CTRL_SINGLE);
  double e = m->x_in + m->dx_ref;
  assert_close(I, fmin(m->single_Kp * e + m->single_Ki * e * h, m->I_max), 1e-12);
  sample(&f, m->x_ring, 80.0);
  assert_int_equal(c->state, RC_CTRL_SINGLE); /* no per-phase states */
  sample(&f, m->x_in, 0.0);
  assert_int_equal(c->state, RC_CTRL_ENGAGED);
  free(c);
  free(m);
}

/* command: neutral: RETURN at once, a PI towards x = 0 (Kp 150 A/m, Ki set to
 * 1000 A/(m s) here): at 2 mm I = -150*2e-3 - 1000*2e-3*h = -0.30002 A; at
 * x_in the P part alone is -1.2 A, clamped to -I_max */
static void test_return_state(void **state) {
  (void)state;
  const char *sets[] = {"scenario.command=neutral", "controller.ret.Kp=150",
                        "controller.ret.Ki=1000"};
  rc_model *m = rc_fixture_model(RC_DOWNSHIFT, sets, RC_NSETS(sets));
  rc_controller *c = new_controller(m);
  feed f = {m, c, 0};
  double I = sample(&f, 2e-3, 0.0);
  assert_true(c->commanded);
  assert_int_equal(c->state, RC_CTRL_RETURN);
  assert_close(I, -150 * 2e-3 - 1000 * 2e-3 * h, 1e-15);
  I = sample(&f, 2e-3, 0.0);
  assert_close(I, -150 * 2e-3 - 1000 * 4e-3 * h, 1e-15);
  I = sample(&f, 8e-3, 0.0);
  assert_close(I, -1.0, 0.0);
  free(c);
  free(m);
}

/* walk a supervisor to UNBLOCK (synchronized at the ring) */
static void to_unblock(feed *f) {
  const rc_model *m = f->m;
  sample(f, 0.0, 80.0);
  sample(f, m->x_ring, 80.0);
  sample(f, m->x_ring, 0.3);
  assert_int_equal(f->c->state, RC_CTRL_UNBLOCK);
}

/* fly_desync: the abort check (SPEC 3.5) runs once, on the first sample with
 * x_m >= x_ring_free, aborts when |w_sl - w_tg| > delta_abort (1 rad/s), and is
 * skipped when that sample already lies at or past x_gear */
static void test_abort_check(void **state) {
  (void)state;
  const char *sets[] = {"synchronizer.fly_desync=true"};
  rc_model *m = rc_fixture_model(RC_DOWNSHIFT, sets, RC_NSETS(sets));
  rc_controller *c = new_controller(m);
  feed f = {m, c, 0};
  /* below x_ring_free: no check yet, whatever the slip */
  to_unblock(&f);
  sample(&f, m->x_ring_free - 1e-6, 5.0);
  assert_int_equal(c->state, RC_CTRL_UNBLOCK);
  sample(&f, m->x_ring_free, 1.01);
  assert_int_equal(c->state, RC_CTRL_ABORT);
  /* a slip within delta_abort passes, and the check is not repeated */
  rc_controller_reset(m, c, 7, 0);
  f.k = 0;
  to_unblock(&f);
  sample(&f, m->x_ring_free, 0.99);
  assert_int_equal(c->state, RC_CTRL_UNBLOCK);
  sample(&f, m->x_ring_free + 1e-5, 5.0);
  assert_int_equal(c->state, RC_CTRL_UNBLOCK);
  /* first seen at x_gear: indexing has begun, no abort */
  rc_controller_reset(m, c, 7, 0);
  f.k = 0;
  to_unblock(&f);
  sample(&f, m->x_gear, 5.0);
  assert_int_equal(c->state, RC_CTRL_INDEX);
  free(c);
  free(m);
  /* without fly_desync there is no check */
  m = rc_fixture_model(RC_DOWNSHIFT, NULL, 0);
  c = new_controller(m);
  f = (feed){m, c, 0};
  to_unblock(&f);
  sample(&f, m->x_ring_free, 5.0);
  assert_int_equal(c->state, RC_CTRL_UNBLOCK);
  free(c);
  free(m);
}

/* the OVERRIDE condition must hold on consecutive samples for t_trig: a move
 * of the rail (v_est above v_trig) restarts the count */
static void test_override_trigger_restarts(void **state) {
  (void)state;
  rc_model *m = rc_fixture_model(RC_DOWNSHIFT, NULL, 0);
  rc_controller *c = new_controller(m);
  feed f = {m, c, 0};
  to_unblock(&f);
  double x = m->x_gear + 1e-4;
  sample(&f, x, 0.0);
  assert_int_equal(c->state, RC_CTRL_INDEX);
  long n_trig = (long)(m->t_trig / h + 0.5);
  /* stuck until the estimate is below v_trig, then half of t_trig */
  while (c->v_est > m->v_trig) sample(&f, x, 0.0);
  for (long i = 0; i < n_trig / 2; i++) sample(&f, x, 0.0);
  assert_int_equal(c->state, RC_CTRL_INDEX);
  /* a 0.1 mm step: v_est += alpha*(10 m/s - v_est) = 0.196 m/s > v_trig */
  x += 1e-4;
  sample(&f, x, 0.0);
  assert_true(c->v_est > m->v_trig);
  long k_below = -1;
  while (c->state == RC_CTRL_INDEX && f.k < 100000) {
    sample(&f, x, 0.0);
    if (k_below < 0 && c->v_est <= m->v_trig) k_below = f.k - 1;
  }
  assert_int_equal(c->state, RC_CTRL_OVERRIDE);
  assert_int_equal(f.k - 1 - k_below, n_trig);
  free(c);
  free(m);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_supervisor_sequence),
      cmocka_unit_test(test_transitions_chain),
      cmocka_unit_test(test_trigger_exact_samples),
      cmocka_unit_test(test_pi_antiwindup),
      cmocka_unit_test(test_speed_estimate),
      cmocka_unit_test(test_sensor_noise),
      cmocka_unit_test(test_speed_crossing_lead),
      cmocka_unit_test(test_speed_crossing_growing_and_timeout),
      cmocka_unit_test(test_single_pi),
      cmocka_unit_test(test_return_state),
      cmocka_unit_test(test_abort_check),
      cmocka_unit_test(test_override_trigger_restarts),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

/* test_plant.c - plant physics against closed forms and hand-computed numbers.
 *
 * The plant is driven with a constant shift force (no controller) so that each
 * phase can be compared with its textbook solution. */
#include <string.h>

#include "core/rc_metrics.h"
#include "core/rc_plant.h"
#include "core/rc_sim.h"
#include "util/rc_fixture.h"

static const double pi = 3.14159265358979323846;
static const double dt = 1e-5; /* thesis step, the default solver.dt */

/* hand values of Table 2 */
static const double M = 0.3 + 0.2;                 /* kg */
static const double J_eq_2 = 0.0009 + 0.105 / (2.23 * 2.23); /* gear 2, thesis reflection */
static double w_rpm(double rpm) { return rpm * 2.0 * pi / 60.0; }
static double cone_arm(void) { return 0.041 / sin(8.0 * pi / 180.0); }

/* one plant step and its metrics (no controller: the force is given) */
static rc_outcome step(const rc_model *m, rc_plant *s, rc_metrics *mx, rc_result *r,
                       rc_plant_input in) {
  rc_plant_events ev;
  rc_outcome o = rc_plant_step(m, s, &in, &ev);
  rc_metrics_input mi = {.t = in.t, .F = in.F, .ctrl = RC_CTRL_IDLE, .plant = &ev};
  rc_outcome verdict = rc_metrics_step(m, mx, r, &mi);
  return o != RC_OUTCOME_NONE ? o : verdict;
}

/* step the plant with constant force F until it reaches phase `until` */
static long run_until(const rc_model *m, rc_plant *s, rc_metrics *mx, rc_result *r, long k,
                      double F, rc_phase until, long max_steps) {
  for (; k < max_steps && s->phase != until; k++) {
    double t = k * m->dt;
    step(m, s, mx, r, (rc_plant_input){t, F, rc_pwl_value(&m->w_cc, t), 0.0, 0.003});
  }
  return k;
}

/* plant at rest, commanded at t = 0, metrics all zero */
static void start(const rc_model *m, rc_plant *s, rc_metrics *mx, rc_result *r) {
  rc_plant_reset(m, s);
  *mx = (rc_metrics){.commanded = true, .t_phase = 0.0};
  memset(r, 0, sizeof *r);
}

/* synchronized, in free fly just before the gear splines, at speed v */
static void start_fly(const rc_model *m, rc_plant *s, rc_metrics *mx, rc_result *r, double v) {
  start(m, s, mx, r);
  s->phase = RC_PHASE_FLY;
  s->synced = true;
  s->x = 4.0e-3 - 1e-7;
  s->v = v;
  s->w_tg = rc_pwl_value(&m->w_cc, 0.0) / m->i_cg;
}

/* P1 under a constant net force: x = a t^2/2 (semi-implicit Euler: a dt^2 n(n+1)/2) */
static void test_p1_constant_force(void **state) {
  (void)state;
  const char *sets[] = {"synchronizer.y_max=0", "synchronizer.F_fric_c=10 N",
                        "clutch_drag.model=none"};
  rc_model *m = rc_fixture_model(RC_THESIS, sets, RC_NSETS(sets));
  rc_plant s;
  rc_result r;
  rc_metrics mx;
  start(m, &s, &mx, &r);
  /* detent with y_max = 0: F_BTL = 3*80*(0.045-0.04)*(0.08+1)/(1+0.08) = 1.2 N */
  assert_close(rc_btl(m, 0.0), 1.2, 1e-12);
  const double F = 100.0, a = (F - 1.2 - 10.0) / M;
  long n = 500;
  for (long k = 0; k < n; k++)
    step(m, &s, &mx, &r, (rc_plant_input){k * dt, F, 200.0, 0.0, 0.003});
  assert_int_equal(s.phase, RC_PHASE_P1);
  double t = n * dt;
  assert_close(s.x, a * dt * dt * n * (n + 1) / 2.0, 1e-15);
  assert_close(s.x, 0.5 * a * t * t, a * t * dt);
  assert_close(s.v, a * t, 1e-12);
  /* the ring is reached at t = sqrt(2 x_ring / a), located inside the step */
  run_until(m, &s, &mx, &r, n, F, RC_PHASE_P2, 100000);
  assert_close(mx.t_in[RC_PHASE_P1], sqrt(2.0 * 2.5e-3 / a), dt);
  assert_close(s.x, 2.5e-3, 0.0);
  assert_close(r.v_ring, sqrt(2.0 * a * 2.5e-3), a * dt);
  assert_close(s.v, 0.0, 0.0);
  free(m);
}

/* the static hold in neutral is F_BTL(0) + F_slr + F_fric_c */
static void test_neutral_hold(void **state) {
  (void)state;
  const char *sets[] = {"synchronizer.F_slr=2 N", "synchronizer.F_fric_c=0.5 N"};
  rc_model *m = rc_fixture_model(RC_THESIS, sets, RC_NSETS(sets));
  rc_plant s;
  rc_result r;
  rc_metrics mx;
  start(m, &s, &mx, &r);
  double hold = 1.2 + 2.0 + 0.5;
  for (long k = 0; k < 1000; k++)
    step(m, &s, &mx, &r, (rc_plant_input){k * dt, hold - 1e-6, 200, 0, 0});
  assert_int_equal(s.phase, RC_PHASE_NEUTRAL);
  assert_close(s.x, 0.0, 0.0);
  step(m, &s, &mx, &r, (rc_plant_input){0.01, hold + 0.01, 200, 0, 0});
  assert_int_equal(s.phase, RC_PHASE_P1);
  assert_true(s.x > 0.0);
  free(m);
}

/* break-through load (4.2)-(4.5) with theta = 30 deg, by hand */
static void test_break_through_load(void **state) {
  (void)state;
  const char *sets[] = {"synchronizer.theta=30"};
  rc_model *m = rc_fixture_model(RC_THESIS, sets, RC_NSETS(sets));
  double tt = tan(30.0 * pi / 180.0), fac = (0.08 + tt) / (1.0 + 0.08 * tt);
  /* spring length falls from L_spring = 40 mm by y_max = 2.5 mm over P1 */
  assert_close(rc_btl(m, 0.0), 3 * 80 * (0.045 - 0.040) * fac, 1e-12);
  assert_close(rc_btl(m, 1.25e-3), 3 * 80 * (0.045 - 0.03875) * fac, 1e-12);
  assert_close(rc_btl(m, 2.5e-3), 3 * 80 * (0.045 - 0.0375) * fac, 1e-12);
  assert_close(rc_btl(m, 3.0e-3), 3 * 80 * (0.045 - 0.0375) * fac, 1e-12);
  assert_close(rc_btl(m, 0.0), 0.753995, 1e-6);
  free(m);
}

/* blocking / indexing torque (4.12) and the blocking safety T_c/T_I */
static void test_blocking_torque(void **state) {
  (void)state;
  rc_model *m = rc_fixture_model(RC_THESIS, NULL, 0);
  double F = 100.0, tb = tan(45.0 * pi / 180.0);
  double T_I = F * 0.05 * (1 - 0.08 * tb) / (0.08 + tb);
  assert_close(F * m->index_k, T_I, 1e-12);
  assert_close(T_I, 4.259259, 1e-6);
  /* Table 2: T_c/T_I = mu_solid R_c/sin(alpha_c) / index_k = 0.6225 < 1 (SPEC 9) */
  double safety = 0.09 * cone_arm() / (0.05 * (1 - 0.08 * tb) / (0.08 + tb));
  assert_close(safety, 0.6225, 5e-4);
  rc_plant s;
  rc_result r;
  rc_metrics mx;
  start(m, &s, &mx, &r);
  r.blocking_safety = NAN;
  long k = run_until(m, &s, &mx, &r, 0, 300.0, RC_PHASE_P2, 100000);
  run_until(m, &s, &mx, &r, k, 300.0, RC_PHASE_P3, k + 3);
  assert_close(r.blocking_safety, safety, 1e-9);
  free(m);
}

/* Stribeck coefficient: mu_solid up to S1, mu_v from S2, linear in between */
static void test_stribeck(void **state) {
  (void)state;
  rc_model *m = rc_fixture_model(RC_THESIS, NULL, 0);
  double sa = sin(8.0 * pi / 180.0);
  double k = 0.07221 * 4 * pi * 0.041 * 0.0695 * sa; /* S = k |dw| / F_ax */
  double F = 10.0;
  double dw_S1 = 0.5 * F / k, dw_S2 = 5.0 * F / k;
  assert_close(rc_mu_cone(m, dw_S1 * 0.5, F), 0.09, 1e-15);
  assert_close(rc_mu_cone(m, dw_S1, F), 0.09, 1e-12);
  assert_close(rc_mu_cone(m, 0.5 * (dw_S1 + dw_S2), F), 0.5 * (0.09 + 0.02), 1e-12);
  assert_close(rc_mu_cone(m, dw_S2, F), 0.02, 1e-12);
  assert_close(rc_mu_cone(m, dw_S2 * 3, F), 0.02, 1e-15);
  /* F_ax = 0: S = +inf */
  assert_close(rc_mu_cone(m, 1.0, 0.0), 0.02, 0.0);
  free(m);
}

/* P2 without drag: t_sync = J (dw0 - delta) / T_c; friction work = J (dw0^2 - delta^2)/2 */
static void test_p2_sync_no_drag(void **state) {
  (void)state;
  const char *sets[] = {"clutch_drag.model=none"};
  rc_model *m = rc_fixture_model(RC_DOWNSHIFT, sets, RC_NSETS(sets));
  assert_close(m->J_eq, J_eq_2, 1e-15);
  rc_plant s;
  rc_result r;
  rc_metrics mx;
  start(m, &s, &mx, &r);
  double F = 500.0, w_sl = w_rpm(2000) / 1.41, w0 = w_rpm(1400) / 2.23;
  long k = run_until(m, &s, &mx, &r, 0, F, RC_PHASE_P2, 100000);
  double dw_p2 = w_sl - s.w_tg;
  double E_p1 = r.E_f;
  run_until(m, &s, &mx, &r, k, F, RC_PHASE_P3, 10000000);
  double T_c = 0.09 * F * cone_arm();
  assert_close(mx.t_in[RC_PHASE_P2], J_eq_2 * (dw_p2 - 0.5) / T_c, 2 * dt);
  /* P1's hydrodynamic torque is tiny: about the whole slip is left for P2 */
  assert_close(dw_p2, w_sl - w0, 0.05);
  assert_close(s.w_tg, w_sl, 0.0);
  /* with drag off the cone's work is the kinetic energy it removed from the slip */
  assert_rel(r.E_f - E_p1, 0.5 * J_eq_2 * (dw_p2 * dw_p2 - 0.25), 1e-9);
  assert_rel(r.E_f, 0.5 * J_eq_2 * ((w_sl - w0) * (w_sl - w0) - 0.25), 1e-9);
  free(m);
}

/* P2 against Liu's linear drag: exponential approach, closed-form sync time */
static void check_p2_liu(const char *file, double F) {
  rc_model *m = rc_fixture_model(file, NULL, 0);
  rc_plant s;
  rc_result r;
  rc_metrics mx;
  start(m, &s, &mx, &r);
  double w_cc = m->w_cc.v[0], w_sl = w_cc / m->i_cg, i = m->i_tg, J = m->J_eq;
  long k = run_until(m, &s, &mx, &r, 0, F, RC_PHASE_P2, 100000);
  double w0 = s.w_tg, sg = w_sl > w0 ? 1.0 : -1.0;
  /* J w' = sg T_c + k_cd i (w_cc - i w): w -> w_inf with rate lambda */
  double k_cd = 8 * pi * 0.0315 * (0.106 * 0.106 - 0.0965 * 0.0965) * 0.10125 * 0.10125 / 4.1e-4;
  assert_close(m->k_cd, k_cd, 1e-15);
  double T_c = 0.09 * F * cone_arm();
  double lambda = k_cd * i * i / J, w_inf = (sg * T_c + k_cd * i * w_cc) / (k_cd * i * i);
  double w_end = w_sl - sg * 0.5;
  double t_sync = log((w0 - w_inf) / (w_end - w_inf)) / lambda;
  run_until(m, &s, &mx, &r, k, F, RC_PHASE_P3, 10000000);
  assert_close(mx.t_in[RC_PHASE_P2], t_sync, 3 * dt + 1e-4 * t_sync);
  free(m);
}

static void test_p2_sync_liu_drag(void **state) {
  (void)state;
  check_p2_liu(RC_DOWNSHIFT, 500.0); /* drag helps, then opposes */
  check_p2_liu(RC_UPSHIFT, 500.0);   /* drag opposes all through */
}

/* the clash at x_gear: plastic impact along the chamfer constraint */
static void test_contact_impact(void **state) {
  (void)state;
  rc_model *m = rc_fixture_model(RC_DOWNSHIFT, NULL, 0);
  rc_plant s;
  rc_result r;
  rc_metrics mx;
  double w_sl = w_rpm(2000) / 1.41;
  start_fly(m, &s, &mx, &r, 0.5);
  step(m, &s, &mx, &r, (rc_plant_input){0.1, 0.0, w_rpm(2000), 0.0, 3.0e-3});
  assert_int_equal(s.phase, RC_PHASE_P4);
  assert_close(r.v_gear, 0.5, 0.0);
  double c45 = cos(pi / 4), c1 = c45 - 0.08 * c45, c2 = c45 + 0.08 * c45;
  double A = 0.05 * 0.05 * c1 / J_eq_2, B = 1.0 * c2 / M;
  /* the sleeve keeps A/(A+B) of its speed: about 5 % with gear 2 (SPEC 3.4) */
  assert_close(s.v, 0.5 * A / (A + B), 1e-12);
  assert_close(s.v / 0.5, 0.0461, 1e-3);
  /* plastic: no relative speed along the constraint afterwards */
  double u = s.v * m->tan_beta - (s.w_tg - w_sl) * 0.05;
  assert_close(u, 0.0, 1e-12);
  assert_true(s.contact);
  free(m);
}

/* indexing against drag: stall when T_I < |T_ext|, BLOCKOUT after t_block */
static void test_index_stall_blockout(void **state) {
  (void)state;
  rc_model *m = rc_fixture_model(RC_DOWNSHIFT, NULL, 0);
  double w_sl = w_rpm(2000) / 1.41;
  /* drag on the synchronized gear 2 (decelerating: works against z > 0) */
  double T_ext = m->k_cd * (w_rpm(2000) - 2.23 * w_sl) * 2.23;
  assert_true(T_ext < 0.0);
  double F_stall = 0.9 * fabs(T_ext) / m->index_k, F_move = 1.1 * fabs(T_ext) / m->index_k;
  for (int pass = 0; pass < 2; pass++) {
    double F = pass == 0 ? F_stall : F_move;
    rc_plant s;
    rc_result r;
    rc_metrics mx;
    start_fly(m, &s, &mx, &r, 0.2);
    rc_outcome o = RC_OUTCOME_NONE;
    long k = 0;
    for (; k < 200000 && o == RC_OUTCOME_NONE; k++)
      o = step(m, &s, &mx, &r, (rc_plant_input){k * dt, F, w_rpm(2000), 0.0, 3.0e-3});
    if (pass == 0) {
      assert_int_equal(o, RC_OUTCOME_BLOCKOUT);
      assert_close(s.t_event - mx.t_stall_start, 0.1, dt);
      assert_true(s.x < 4.0e-3 + 1.8e-3);
    } else {
      assert_int_equal(o, RC_OUTCOME_ENGAGED);
      assert_close(s.x, 8.0e-3, 0.0);
      assert_true(r.w_lockin > 0.0); /* the gear was pushed forward, z > 0 */
    }
  }
  free(m);
}

/* P4 geometry: the whole stroke suffices for the worst alignment */
static void test_alignment_extremes(void **state) {
  (void)state;
  rc_model *m = rc_fixture_model(RC_DOWNSHIFT, NULL, 0);
  double zs[] = {-4.999e-3, -1.2e-3, 0.0, 1.2e-3, 4.999e-3};
  for (int i = 0; i < 5; i++) {
    rc_plant s;
    rc_result r;
    rc_metrics mx;
    start_fly(m, &s, &mx, &r, 0.2);
    rc_outcome o = RC_OUTCOME_NONE;
    for (long k = 0; k < 200000 && o == RC_OUTCOME_NONE; k++)
      o = step(m, &s, &mx, &r, (rc_plant_input){k * dt, 500.0, w_rpm(2000), 0.0, zs[i]});
    assert_int_equal(o, RC_OUTCOME_ENGAGED);
    /* within the clearance no contact: no gear speed change at all */
    if (fabs(zs[i]) <= 1.2e-3) assert_close(r.dw_peak_p4, 0.0, 0.0);
  }
  free(m);
}

/* Coulomb friction stops the sleeve but never reverses it */
static void test_coulomb_stick(void **state) {
  (void)state;
  const char *sets[] = {"synchronizer.F_fric_c=50 N", "synchronizer.y_max=0"};
  rc_model *m = rc_fixture_model(RC_THESIS, sets, RC_NSETS(sets));
  rc_plant s;
  rc_result r;
  rc_metrics mx;
  start(m, &s, &mx, &r);
  s.phase = RC_PHASE_FLY;
  s.x = 3.6e-3;
  s.v = 0.01;
  s.synced = true;
  /* deceleration 50/0.5 = 100 m/s^2 stops 0.01 m/s in 1e-4 s = 10 steps */
  for (int k = 0; k < 30; k++) {
    step(m, &s, &mx, &r, (rc_plant_input){k * dt, 0.0, 200.0, 0.0, 0.0});
    assert_true(s.v >= 0.0);
  }
  assert_close(s.v, 0.0, 0.0);
  double x_stop = s.x;
  /* a driving force below the Coulomb force leaves it standing */
  for (int k = 0; k < 30; k++)
    step(m, &s, &mx, &r, (rc_plant_input){k * dt, 49.0, 200.0, 0.0, 0.0});
  assert_close(s.x, x_stop, 0.0);
  free(m);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_p1_constant_force),
      cmocka_unit_test(test_neutral_hold),
      cmocka_unit_test(test_break_through_load),
      cmocka_unit_test(test_blocking_torque),
      cmocka_unit_test(test_stribeck),
      cmocka_unit_test(test_p2_sync_no_drag),
      cmocka_unit_test(test_p2_sync_liu_drag),
      cmocka_unit_test(test_contact_impact),
      cmocka_unit_test(test_index_stall_blockout),
      cmocka_unit_test(test_alignment_extremes),
      cmocka_unit_test(test_coulomb_stick),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

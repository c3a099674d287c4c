/* test_plant.c - plant physics against closed forms and hand-computed numbers.
 *
 * The plant is driven with a constant shift force (no controller) so that each
 * phase can be compared with its textbook solution. */
#include <string.h>

#include "core/rc_metrics.h"
#include "core/rc_plant.h"
#include "core/rc_sim.h"
#include "util/rc_fixture.h"
#include "util/rc_trace_rows.h"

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

/* the P2 cone torque: mu_c(|dw|, F_ax) F_ax R_c/sin(alpha_c), F_ax = F - F_fric_c;
 * 14.85 N m at 8 bar (560 N, SPEC 3.2) */
static void test_cone_torque(void **state) {
  (void)state;
  rc_model *m = rc_fixture_model(RC_THESIS, NULL, 0);
  assert_close(rc_cone_torque(m, 0.0, 560.0), 0.09 * 560.0 * cone_arm(), 1e-12);
  assert_close(rc_cone_torque(m, 0.0, 560.0), 14.85, 5e-3);
  assert_close(rc_cone_torque(m, 0.0, 0.0), 0.0, 0.0);
  assert_close(rc_cone_torque(m, 0.0, -10.0), 0.0, 0.0);
  free(m);
  /* the sliding friction takes its share of the force first */
  const char *sets[] = {"synchronizer.F_fric_c=20"};
  m = rc_fixture_model(RC_THESIS, sets, RC_NSETS(sets));
  assert_close(rc_cone_torque(m, 0.0, 560.0), 0.09 * 540.0 * cone_arm(), 1e-12);
  assert_close(rc_cone_torque(m, 0.0, 15.0), 0.0, 0.0);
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
  /* P1: the film torque (35 N m at h0) is capped all along at the strut load's
   * cone torque mu_solid F_BTL(x) R_c/sin(alpha_c), F_BTL = 240 (0.005 + x) N;
   * with x = a t^2/2 over T = t_P1 the integral of (0.005 + x) is
   * T (0.005 + x_ring/3), so P1 takes J^-1 0.09 arm 240 T (0.005 + 0.0025/3)
   * = 3.8e-3 rad/s off the slip (5 %: a from F - F_BTL taken as constant) */
  double T1 = mx.t_in[RC_PHASE_P1];
  double dw_p1 = 0.09 * cone_arm() * 240.0 * T1 * (0.005 + 2.5e-3 / 3.0) / J_eq_2;
  assert_close(w_sl - w0 - dw_p2, dw_p1, 0.05 * dw_p1);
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

/* ---- whole runs through the public API (rc_run with a per-step trace) ----
 *
 * The plant paths below are isolated with a constant shift force: single_pi
 * with a flat valve table (any I > 0 gives the same pressure, so F is the same
 * from the first step to the end) and the drags off unless a test turns one on.
 * Expected numbers are closed forms of the continuous equations or of the
 * semi-implicit Euler scheme itself (x_n = a dt^2 n(n+1)/2 from rest). */

/* tolerance of a phase time against the closed form of the discrete scheme:
 * rounding only; a dropped term or wrong constant moves these times by far
 * more than 1e-9 s (each case below states by how much) */
static const double T_EXACT = 1e-9;  /* s */
/* tolerance of a phase time against a continuous closed form: the phase
 * starts on the first step after its interpolated entry time, so up to one
 * step plus the O(dt) Euler error */
static const double T_GRID = 2e-5;   /* s, two steps */

#define RC_SINGLE_PI RC_SOURCE_DIR "/params/scenarios/downshift_3_2_single_pi.yaml"

/* constant force F = p*A_piston from t = 0: flat valve table, saturated P law
 * aimed 1 mm past x_in, clutch drag off */
#define FLAT_FORCE(p_pa)                                                          \
  "actuator.table_I=[0, 1]", "actuator.table_p=[" p_pa ", " p_pa "]",             \
      "controller.single_pi.Kp=1000", "controller.single_pi.Ki=0",                \
      "controller.single_pi.dx_ref=1 mm", "clutch_drag.model=none", "solver.trace_every=1"

typedef rc_rows rows;

/* run FILE with the overrides at alignment z, every step traced */
static rc_result run_traced(const char *file, const char *const *sets, int n_sets, double z,
                            rows *t) {
  rc_model *m = rc_fixture_model(file, sets, n_sets);
  rc_result r = rc_rows_run(m, z, 0, 0, t);
  free(m);
  return r;
}

static long first_row(const rows *t, rc_phase ph) { return rc_rows_first(t, ph); }

/* time from an interpolated phase entry at tb to the start of the next step */
static double to_grid(double tb) { return (floor(tb / dt + 1e-9) + 1.0) * dt - tb; }

/* discrete travel over L from speed v0 under constant acceleration a
 * (v += a dt; x += v dt), the crossing step interpolated linearly in x */
static double euler_time(double v0, double a, double L) {
  double x = 0.0, v = v0;
  for (long n = 0; n < 100000000; n++) {
    double x0 = x;
    v += a * dt;
    x += v * dt;
    if (x >= L) return (n + (L - x0) / (x - x0)) * dt;
  }
  fail_msg("no crossing");
  return 0.0;
}

/* chamfer constants of Table 2 (beta 45 deg, mu_ch 0.08) */
static double c1_45(void) { return cos(pi / 4) - 0.08 * sin(pi / 4); }
static double c2_45(void) { return sin(pi / 4) + 0.08 * cos(pi / 4); }
/* sleeve acceleration in closed chamfer contact with a body of inertia J, no
 * drag on the body, F on the sleeve and sleeve-frame acceleration dw_sl (3.4):
 * N = (tan(beta) F/M + R_sl dw_sl)/(R_sl^2 c1/J + tan(beta) c2/M), a = (F - N c2)/M */
static double chamfer_accel(double F, double J, double dw_sl) {
  double A = 0.05 * 0.05 * c1_45() / J, B = c2_45() / M;
  double N = (F / M + 0.05 * dw_sl) / (A + B);
  return (F - N * c2_45()) / M;
}

/* P1 squeeze film: T_hyd = K_CC 4 pi mu_oil R_c^3 b dw / h(x), h falling
 * linearly from h0 to h_min over P1, capped at mu_c F_BTL(x) R_c/sin(alpha_c).
 * Thin oil (mu_oil/14) and a stiff detent (k_spring 8000 N/m: F_BTL 120..180 N,
 * cap 3.2..4.8 N m) make the film torque start below the cap (2.5 N m at h0)
 * and reach it during P1, so both branches are checked step by step against
 * the state of the previous trace row. A constant h = h0 would stay near
 * 2.5 N m where the film reaches the cap (3.2-4.8 N m, 20-50 % off); an
 * uncapped film would exceed the cap by up to 5x. */
static void test_p1_squeeze_film(void **state) {
  (void)state;
  const char *sets[] = {FLAT_FORCE("4e5"), "synchronizer.mu_oil=0.005",
                        "synchronizer.k_spring=8000"};
  rows t;
  rc_result r = run_traced(RC_SINGLE_PI, sets, RC_NSETS(sets), 2e-3, &t);
  assert_int_equal(r.outcome, RC_OUTCOME_ENGAGED);
  double b_i = 0.0695 - 3 * 1.5e-4 / 2, K_CC = 1 + (1 - 3) * 1.5e-4 / b_i;
  double hyd_k = K_CC * 4 * pi * 0.005 * pow(0.041, 3) * 0.0695;
  double w_sl = w_rpm(2000) / 1.41;
  int n_film = 0, n_cap = 0;
  for (long k = 1; k < t.n && t.r[k].phase == RC_PHASE_P1; k++) {
    const rc_trace_row *p = &t.r[k - 1], *c = &t.r[k];
    double xr = fmin(p->x, 2.5e-3);
    double h = 1e-5 - (1e-5 - 1e-6) * xr / 2.5e-3;
    double T = hyd_k * (w_sl - p->w_tg) / h;
    double F_btl = 3 * 8000 * (0.005 + 2.5e-3 * xr / 2.5e-3);
    /* Stribeck number far below S1: mu_c = mu_solid */
    double S = 0.005 * (w_sl - p->w_tg) * 4 * pi * 0.041 * 0.0695 * sin(8 * pi / 180) / F_btl;
    assert_true(S < 0.5);
    double cap = 0.09 * F_btl * cone_arm();
    if (T < cap) n_film++; else n_cap++;
    assert_rel(c->T_cone, fmin(T, cap), 1e-9);
    /* and the gear follows J_eq dw = T_hyd (no drag) */
    assert_rel(c->w_tg - p->w_tg, fmin(T, cap) / J_eq_2 * dt, 1e-6);
  }
  assert_true(n_film > 20);
  assert_true(n_cap > 20);
  free(t.r);
}

/* expected P2 time from the trace: the gear speed w_e at P2 entry, then
 * J dw/dt = T_c - T_d0 - c_d w (downshift: w < w_sl all through) until
 * w = w_sl - delta_sync; linear for c_d = 0, else exponential towards
 * w_inf = (T_c - T_d0)/c_d */
static double p2_expected(const rows *t, const rc_result *r, double J, double T_c, double T_d0,
                          double c_d) {
  long e = first_row(t, RC_PHASE_P2);
  assert_true(e > 0);
  double w_e = t->r[e].w_tg, w_end = w_rpm(2000) / 1.41 - 0.5;
  double head = t->r[e].t - r->t_p1; /* interpolated entry -> first P2 step */
  assert_true(head >= 0.0 && head <= dt);
  if (c_d == 0.0) return head + J * (w_end - w_e) / (T_c - T_d0);
  double w_inf = (T_c - T_d0) / c_d;
  return head + J / c_d * log((w_inf - w_e) / (w_inf - w_end));
}

/* other drag T_d = T_d0 + c_d |w_tg| opposing w_tg, clutch drag off.
 * F = 140 N: T_c = 0.09*140*R_c/sin(8 deg) = 3.712 N m. With T_d0 = 1 N m the
 * sync takes J dw/(T_c - T_d0) = 0.67 s instead of 0.49 s; a drag of the wrong
 * sign (helping) would take 0.39 s. */
static void test_other_drag_sync_time(void **state) {
  (void)state;
  const char *sets0[] = {FLAT_FORCE("2e5"), "clutch_drag.T_d0=1", "clutch_drag.c_d=0"};
  rc_model *m = rc_fixture_model(RC_SINGLE_PI, sets0, RC_NSETS(sets0));
  assert_close(rc_other_drag(m, 100.0), -1.0, 1e-15);
  assert_close(rc_other_drag(m, -100.0), 1.0, 1e-15);
  free(m);
  double T_c = 0.09 * 140.0 * cone_arm();
  rows t;
  rc_result r = run_traced(RC_SINGLE_PI, sets0, RC_NSETS(sets0), 2e-3, &t);
  assert_int_equal(r.outcome, RC_OUTCOME_ENGAGED);
  assert_close(r.t_p2, p2_expected(&t, &r, J_eq_2, T_c, 1.0, 0.0), 1e-7);
  free(t.r);
  /* speed-proportional part: c_d = 0.01 N m s (1.5 N m at sync), T_d0 = 0.5 N m */
  const char *sets1[] = {FLAT_FORCE("2e5"), "clutch_drag.T_d0=0.5", "clutch_drag.c_d=0.01"};
  m = rc_fixture_model(RC_SINGLE_PI, sets1, RC_NSETS(sets1));
  assert_close(rc_other_drag(m, 100.0), -(0.5 + 0.01 * 100.0), 1e-15);
  assert_close(rc_other_drag(m, -100.0), 0.5 + 0.01 * 100.0, 1e-15);
  assert_close(rc_other_drag(m, 0.0), 0.0, 0.0);
  free(m);
  r = run_traced(RC_SINGLE_PI, sets1, RC_NSETS(sets1), 2e-3, &t);
  assert_int_equal(r.outcome, RC_OUTCOME_ENGAGED);
  double t_p2 = p2_expected(&t, &r, J_eq_2, T_c, 0.5, 0.01);
  /* Euler on the exponential: relative error ~ lambda dt = 5e-6 */
  assert_close(r.t_p2, t_p2, 1e-5 * t_p2);
  free(t.r);
}

/* F_ax = F - F_fric_c on the ring while the sleeve is blocked: with
 * F_fric_c = 70 N of F = 140 N the cone torque halves and the sync time
 * doubles (0.98 s instead of 0.49 s without the friction term) */
static void test_p2_axial_force_minus_friction(void **state) {
  (void)state;
  const char *sets[] = {FLAT_FORCE("2e5"), "synchronizer.F_fric_c=70 N", "solver.t_max=3"};
  rows t;
  rc_result r = run_traced(RC_SINGLE_PI, sets, RC_NSETS(sets), 2e-3, &t);
  assert_int_equal(r.outcome, RC_OUTCOME_ENGAGED);
  double T_c = 0.09 * (140.0 - 70.0) * cone_arm();
  assert_close(r.t_p2, p2_expected(&t, &r, J_eq_2, T_c, 0.0, 0.0), 1e-7);
  free(t.r);
}

/* inertia reflection `kinematic`: J_eq = J_gear + J_red i^2 = 0.5231 kg m^2,
 * 24x the thesis' form; sync time J dw/T_c with F = 560 N */
static void test_p2_kinematic_reflection(void **state) {
  (void)state;
  const char *sets[] = {FLAT_FORCE("8e5"), "gearbox.inertia_reflection=kinematic",
                        "solver.t_max=5"};
  rows t;
  rc_result r = run_traced(RC_SINGLE_PI, sets, RC_NSETS(sets), 2e-3, &t);
  assert_int_equal(r.outcome, RC_OUTCOME_ENGAGED);
  double J = 0.0009 + 0.105 * 2.23 * 2.23;
  double T_c = 0.09 * 560.0 * cone_arm();
  assert_close(r.t_p2, p2_expected(&t, &r, J, T_c, 0.0, 0.0), 1e-7);
  assert_true(r.t_p2 > 2.0); /* thesis form: 0.1 s */
  free(t.r);
}

/* Liu's full drag model (4.32): T_cd = N pi mu_cd (r_e^4 - r1^4)/(2 h_cd) |w_cc - w_oc|
 * (k_cd = 0.0497 N m s against 0.0381 simplified), checked through the P2 time
 * of the exponential approach J w' = T_c + k_cd i (w_cc - i w) */
static void test_p2_full_liu_drag(void **state) {
  (void)state;
  const char *sets[] = {"actuator.table_I=[0, 1]", "actuator.table_p=[8e5, 8e5]",
                        "controller.single_pi.Kp=1000", "controller.single_pi.Ki=0",
                        "controller.single_pi.dx_ref=1 mm", "clutch_drag.model=full",
                        "solver.trace_every=1"};
  rows t;
  rc_result r = run_traced(RC_SINGLE_PI, sets, RC_NSETS(sets), 2e-3, &t);
  assert_int_equal(r.outcome, RC_OUTCOME_ENGAGED);
  double k_cd = 8 * pi * 0.0315 * (pow(0.106, 4) - pow(0.0965, 4)) / (2 * 4.1e-4);
  double i = 2.23, w_cc = w_rpm(2000), T_c = 0.09 * 560.0 * cone_arm();
  long e = first_row(&t, RC_PHASE_P2);
  double w_e = t.r[e].w_tg, w_end = w_cc / 1.41 - 0.5;
  double lambda = k_cd * i * i / J_eq_2, w_inf = (T_c + k_cd * i * w_cc) / (k_cd * i * i);
  double t_p2 = (t.r[e].t - r.t_p1) + log((w_e - w_inf) / (w_end - w_inf)) / lambda;
  /* Euler on an exponential with lambda = 11 1/s: O(lambda dt) of a step */
  const double tol = T_GRID + 1e-4 * t_p2;
  assert_close(r.t_p2, t_p2, tol);
  /* the simplified model's k_cd (0.0381) would give a clearly different time */
  double k_s = 8 * pi * 0.0315 * (0.106 * 0.106 - 0.0965 * 0.0965) * 0.10125 * 0.10125 / 4.1e-4;
  double l_s = k_s * i * i / J_eq_2, wi_s = (T_c + k_s * i * w_cc) / (k_s * i * i);
  double t_s = log((w_e - wi_s) / (w_end - wi_s)) / l_s;
  assert_true(fabs(t_s - t_p2) > 5 * tol);
  /* step by step: J (w_k - w_k-1)/dt = T_c + k_cd i (w_cc - i w_k-1), the drag
   * part 30 % off with the simplified k_cd */
  int n = 0;
  for (long k = e + 2; k < t.n && t.r[k].phase == RC_PHASE_P2; k++, n++) {
    double w0 = t.r[k - 1].w_tg, T = T_c + k_cd * i * (w_cc - i * w0);
    assert_rel(t.r[k].w_tg - w0, T / J_eq_2 * dt, 1e-6);
    assert_rel(t.r[k].T_cd, k_cd * i * (w_cc - i * w0), 1e-9);
  }
  assert_true(n > 1000);
  free(t.r);
}

/* P3 and FLY from rest at x_ring under F = 140 N with the drags off: constant
 * accelerations, so the phase times are those of the Euler scheme for
 * a_P3 = chamfer_accel(F, J_b, 0) over 1 mm, then a_FLY = F/M over 0.5 mm.
 * ring_turns_gear: J_b = J_eq + J_ring (J_ring raised to 0.02 kg m^2 so that
 * leaving it out shortens P3 by 30 %); false: J_b = J_ring alone (2.7 ms). */
static void check_p3_fly(const char *const *sets, int n, double J_b, double dw_sl) {
  rows t;
  rc_result r = run_traced(RC_SINGLE_PI, sets, n, 2e-3, &t);
  assert_int_equal(r.outcome, RC_OUTCOME_ENGAGED);
  double F = 140.0, a3 = chamfer_accel(F, J_b, dw_sl), a_f = F / M;
  double tb3 = r.t_p1 + r.t_p2, tb_fly = tb3 + r.t_p3;
  double t_p3 = to_grid(tb3) + euler_time(0.0, a3, 1e-3);
  assert_close(r.t_p3, t_p3, T_EXACT);
  assert_close(r.t_p3, sqrt(2 * 1e-3 / a3), T_GRID); /* continuous closed form */
  /* FLY from the P3 end speed (v_n = n a dt) */
  long e = first_row(&t, RC_PHASE_FLY);
  assert_true(e > 0);
  double v3 = t.r[e].v;
  assert_close(v3, a3 * sqrt(2 * 1e-3 / a3), a3 * T_GRID);
  double t_fly = to_grid(tb_fly) + euler_time(v3, a_f, 0.5e-3);
  assert_close(r.t_fly, t_fly, T_EXACT);
  assert_close(r.t_fly, (sqrt(v3 * v3 + 2 * a_f * 0.5e-3) - v3) / a_f, T_GRID);
  assert_close(r.v_gear, sqrt(v3 * v3 + 2 * a_f * 0.5e-3), a_f * T_GRID);
  free(t.r);
}

static void test_p3_fly_constant_force(void **state) {
  (void)state;
  const char *with_gear[] = {FLAT_FORCE("2e5"), "synchronizer.J_ring=0.02"};
  check_p3_fly(with_gear, RC_NSETS(with_gear), J_eq_2 + 0.02, 0.0);
  const char *ring_only[] = {FLAT_FORCE("2e5"), "synchronizer.ring_turns_gear=false"};
  check_p3_fly(ring_only, RC_NSETS(ring_only), 5e-5, 0.0);
}

/* a ramping w_cc (2000 -> 4000 rpm over 2 s: dw_sl = 74.3 rad/s^2) adds
 * R_sl dw_sl to the chamfer constraint: the sleeve frame runs away from the
 * ring, N rises by 1.3 % and a_P3 drops from 12.9 to 9.35 m/s^2 (P3 14.6 ms);
 * the opposite sign would give 16.4 m/s^2 (11.0 ms) */
static void test_p3_ramping_w_cc(void **state) {
  (void)state;
  const char *sets[] = {FLAT_FORCE("2e5"), "scenario.w_cc={t: [0, 2], v: [2000 rpm, 4000 rpm]}",
                        "solver.t_max=2"};
  double dw_sl = w_rpm(2000) / 2.0 / 1.41;
  check_p3_fly(sets, RC_NSETS(sets), J_eq_2 + 5e-5, dw_sl);
  assert_close(chamfer_accel(140.0, J_eq_2 + 5e-5, dw_sl), 9.35, 0.01);
}

/* fly_desync with a residual ring force F_res = 20 N: the gear enters FLY
 * with the relative speed P3 gave it, v_P3 tan(beta)/R_sl (the rigid
 * constraint), and the residual cone torque mu_solid F_res R_c/sin(alpha_c)
 * = 0.53 N m pulls it back at 24.1 rad/s^2 (no drag) */
static void test_fly_residual_cone(void **state) {
  (void)state;
  const char *sets[] = {FLAT_FORCE("2e5"), "synchronizer.fly_desync=true",
                        "synchronizer.F_res=20 N"};
  rows t;
  rc_result r = run_traced(RC_SINGLE_PI, sets, RC_NSETS(sets), 2e-3, &t);
  assert_int_equal(r.outcome, RC_OUTCOME_ENGAGED);
  double w_sl = w_rpm(2000) / 1.41;
  long e = first_row(&t, RC_PHASE_FLY);
  assert_true(e > 0);
  assert_rel(t.r[e].w_tg - w_sl, t.r[e].v * 1.0 / 0.05, 1e-6);
  double dw_step = -0.09 * 20.0 * cone_arm() / J_eq_2 * dt;
  int n = 0;
  for (long k = e + 1; k < t.n && t.r[k].phase == RC_PHASE_FLY; k++, n++)
    assert_rel(t.r[k].w_tg - t.r[k - 1].w_tg, dw_step, 1e-6);
  assert_true(n > 100);
  /* in P4 the residual torque is the only one on the gear: the indexing
   * margin at contact is T_I/T_res = 140 R_sl (1 - mu_ch)/(mu_ch + 1)/0.53 = 11.2 */
  double T_I = 140.0 * 0.05 * (1 - 0.08) / (0.08 + 1.0);
  assert_rel(r.index_margin, T_I / (0.09 * 20.0 * cone_arm()), 1e-9);
  free(t.r);
}

/* command: neutral under a constant -3 N: the sleeve leaves x_in from rest at
 * -6 m/s^2; below x_ring the detent adds F_BTL(x) = 240 (0.005 + x) N towards
 * neutral, M x'' = -3 - 240 (0.005 + x): harmonic about x_e = -17.5 mm with
 * w = sqrt(480) 1/s. Without the detent the last 2.5 mm would take 0.33 ms
 * longer (33 steps). */
static void test_return_with_detent(void **state) {
  (void)state;
  const char *sets[] = {"actuator.table_I=[0, 1]", "actuator.table_p=[4285.714285714286, "
                        "4285.714285714286]", "scenario.command=neutral",
                        "controller.ret.Kp=1000", "controller.ret.Ki=0", "clutch_drag.model=none",
                        "solver.trace_every=1"};
  rows t;
  rc_result r = run_traced(RC_SINGLE_PI, sets, RC_NSETS(sets), 2e-3, &t);
  assert_int_equal(r.outcome, RC_OUTCOME_NEUTRAL);
  double a1 = -3.0 / M, t1 = sqrt(2 * 5.5e-3 / -a1), v1 = a1 * t1;
  double w = sqrt(480.0), x_e = -0.0175;
  /* x(tau) = x_e + (x_ring - x_e) cos(w tau) + v1/w sin(w tau) = 0, by bisection */
  double lo = 0.0, hi = 0.05;
  for (int i = 0; i < 100; i++) {
    double mid = 0.5 * (lo + hi);
    double x = x_e + (2.5e-3 - x_e) * cos(w * mid) + v1 / w * sin(w * mid);
    if (x > 0.0) lo = mid; else hi = mid;
  }
  assert_close(r.t_engage, t1 + lo, T_GRID);
  /* no detent: 2.5e-3 = -v1 tau + 3 tau^2 */
  double tau0 = (v1 + sqrt(v1 * v1 + 4 * 3.0 * 2.5e-3)) / (2 * 3.0);
  assert_true(tau0 - lo > 10 * T_GRID);
  /* the gear, locked while the splines are in mesh, stays at w_sl */
  for (long k = 0; k < t.n; k++) assert_close(t.r[k].w_tg, t.r[k].w_sl, 0.0);
  free(t.r);
}

/* P4 contact opening and re-closing. A 0.3 ms dip of w_cc during indexing
 * (dw_sl = -8000 rad/s^2: R_sl dw_sl = -400 m/s^2 beats tan(beta) F/M = 280)
 * makes the sleeve frame run away from the gear: N <= 0, the contact opens;
 * the gear keeps its speed (no drag) while the free sleeve gains F/M. When q
 * falls back onto the sleeve, the plastic impact of 3.4 acts again, from the
 * state after the open step: u = v tan(beta) - (w_tg - w_sl) R_sl,
 * v -= u/(A+B) c2/M, w_tg += u/(A+B) c1 R_sl/J_eq. */
static void test_p4_contact_recloses(void **state) {
  (void)state;
  const char *base[] = {FLAT_FORCE("2e5")};
  rows t;
  rc_result r0 = run_traced(RC_SINGLE_PI, base, RC_NSETS(base), 2e-3, &t);
  free(t.r);
  double tb4 = r0.t_p1 + r0.t_p2 + r0.t_p3 + r0.t_fly;
  double t1 = tb4 + 1e-3, t2 = t1 + 3e-4, w1 = 2000.0 - 8000.0 * 1.41 * 3e-4 * 60.0 / (2 * pi);
  char w_cc[160];
  snprintf(w_cc, sizeof w_cc, "scenario.w_cc={t: [0, %.17g, %.17g, 5], v: [2000 rpm, 2000 rpm, "
           "%.17g rpm, %.17g rpm]}", t1, t2, w1, w1);
  const char *sets[] = {FLAT_FORCE("2e5"), w_cc};
  rc_result r = run_traced(RC_SINGLE_PI, sets, RC_NSETS(sets), 2e-3, &t);
  assert_int_equal(r.outcome, RC_OUTCOME_ENGAGED);
  long k = first_row(&t, RC_PHASE_P4);
  assert_true(k > 0);
  while (k < t.n && !(t.r[k].N > 0.0)) k++;  /* closed after the first impact */
  while (k < t.n && t.r[k].N > 0.0) k++;     /* opens in the dip */
  long k_open = k;
  assert_true(t.r[k_open].t > t1 && t.r[k_open].t <= t2 + dt);
  while (k < t.n && !(t.r[k].N > 0.0) && t.r[k].phase == RC_PHASE_P4) k++;
  assert_true(k < t.n && t.r[k].phase == RC_PHASE_P4); /* closed again */
  long i = k - 1; /* the step that closed it, after the dip */
  assert_true(t.r[i].t > t2);
  const double A = 0.05 * 0.05 * c1_45() / J_eq_2, B = c2_45() / M;
  /* open steps: gear speed held, sleeve free */
  for (long j = k_open + 1; j < i; j++) {
    assert_close(t.r[j].w_tg, t.r[j - 1].w_tg, 0.0);
    assert_close(t.r[j].v - t.r[j - 1].v, 140.0 / M * dt, 1e-12);
  }
  const rc_trace_row *p = &t.r[i - 1], *c = &t.r[i];
  double v_pre = p->v + 140.0 / M * dt, w_pre = p->w_tg;
  double u = v_pre * 1.0 - (w_pre - c->w_sl) * 0.05;
  assert_true(u > 0.0);
  double P = u / (A + B);
  assert_rel(c->v, v_pre - P * c2_45() / M, 1e-9);
  assert_rel(c->w_tg, w_pre + P * c1_45() * 0.05 / J_eq_2, 1e-12);
  assert_true(c->v < p->v); /* the clash slows the sleeve */
  free(t.r);
}

/* RETURN never moves the sleeve forward past where it started. single_pi
 * aimed 3 mm short of x_in (5 mm) under a bang-bang +-140 N: the sleeve
 * passes 5 mm in P4, the negative force starts RETURN with the sleeve still
 * moving forward (0.5 m/s, 280 m/s^2 back): clamped at once (x held, v = 0);
 * it then swings about 5 mm, each forward swing clamped at the same point.
 * The gear stays locked to the sleeve (x > x_gear); at t_max: TIMEOUT. */
static void test_return_clamp(void **state) {
  (void)state;
  const char *sets[] = {"actuator.table_I=[0, 1]", "actuator.table_p=[2e5, 2e5]",
                        "controller.single_pi.Kp=1000", "controller.single_pi.Ki=0",
                        "controller.single_pi.dx_ref=-3 mm", "clutch_drag.model=none",
                        "solver.trace_every=1", "solver.t_max=0.6"};
  rows t;
  rc_result r = run_traced(RC_SINGLE_PI, sets, RC_NSETS(sets), 2e-3, &t);
  assert_int_equal(r.outcome, RC_OUTCOME_TIMEOUT);
  long e = first_row(&t, RC_PHASE_RETURN);
  assert_true(e > 0);
  double x_ret = t.r[e - 1].x; /* where RETURN started (the step's start) */
  assert_true(x_ret > 5e-3 && t.r[e - 1].v > 0.1);
  assert_close(t.r[e].x, x_ret, 0.0);
  assert_close(t.r[e].v, 0.0, 0.0);
  int clamps = 0;
  for (long k = e; k < t.n; k++) {
    assert_int_equal(t.r[k].phase, RC_PHASE_RETURN);
    assert_true(t.r[k].x <= x_ret);
    assert_close(t.r[k].w_tg, t.r[k].w_sl, 0.0);
    if (k > e && t.r[k].x == x_ret && t.r[k - 1].x < x_ret) clamps++;
  }
  assert_true(clamps >= 2);
  free(t.r);
}

/* RETURN with fly_desync: once the sleeve is back below x_gear the gear is
 * free and runs under Liu's drag alone, J_eq dw = k_cd i (w_cc - i w) */
static void test_return_gear_free_run(void **state) {
  (void)state;
  const char *sets[] = {"scenario.command=neutral", "synchronizer.fly_desync=true",
                        "solver.trace_every=1"};
  rows t;
  rc_result r = run_traced(RC_DOWNSHIFT, sets, RC_NSETS(sets), 2e-3, &t);
  assert_int_equal(r.outcome, RC_OUTCOME_NEUTRAL);
  double k_cd = 8 * pi * 0.0315 * (0.106 * 0.106 - 0.0965 * 0.0965) * 0.10125 * 0.10125 / 4.1e-4;
  double w_cc = w_rpm(2000), i = 2.23;
  int locked = 0, free_run = 0;
  for (long k = 1; k + 1 < t.n; k++) {
    const rc_trace_row *p = &t.r[k - 1], *c = &t.r[k];
    if (c->phase != RC_PHASE_RETURN) continue;
    if (c->x > 4e-3) {
      assert_close(c->w_tg, c->w_sl, 0.0);
      locked++;
    } else {
      assert_rel(c->w_tg - p->w_tg, k_cd * i * (w_cc - i * p->w_tg) / J_eq_2 * dt, 1e-6);
      free_run++;
    }
  }
  assert_true(locked > 50 && free_run > 50);
  free(t.r);
}

/* the detent pushes the sleeve back to NEUTRAL: PRESYNC aimed at 0.1 mm
 * (dx1 = -2.4 mm, P law 10000 A/m), a valve giving 1.5 N above 0.6 A and none
 * below 0.5 A, and a 1 ms dead time: the sleeve leaves neutral (1.5 N > 1.2 N
 * hold), the force drops, and with F = 0 the detent alone decelerates it,
 * M dv = -F_BTL(x) = -240 (0.005 + x) N, back to x = 0 (phase NEUTRAL, at
 * rest); 1.5 N then starts P1 again */
static void test_p1_detent_back_to_neutral(void **state) {
  (void)state;
  const char *sets[] = {"actuator.table_I=[0, 0.5, 0.6, 1]",
                        "actuator.table_p=[0, 0, 2142.857142857143, 2142.857142857143]",
                        "controller.presync.Kp=10000", "controller.presync.Ki=0",
                        "controller.presync.dx1=-2.4 mm", "actuator.t_dead=1e-3",
                        "solver.t_max=0.06", "solver.trace_every=1"};
  rows t;
  rc_result r = run_traced(RC_DOWNSHIFT, sets, RC_NSETS(sets), 2e-3, &t);
  assert_int_equal(r.outcome, RC_OUTCOME_TIMEOUT);
  long k = first_row(&t, RC_PHASE_P1);
  assert_true(k > 0);
  int n_free = 0;
  for (; k < t.n && t.r[k].phase == RC_PHASE_P1; k++) {
    const rc_trace_row *p = &t.r[k - 1], *c = &t.r[k];
    if (c->F != 0.0) continue;
    assert_close(c->v - p->v, -240.0 * (0.005 + p->x) / M * dt, 1e-15);
    n_free++;
  }
  assert_true(n_free > 100);
  assert_true(k < t.n);
  assert_int_equal(t.r[k].phase, RC_PHASE_NEUTRAL);
  assert_close(t.r[k].x, 0.0, 0.0);
  assert_close(t.r[k].v, 0.0, 0.0);
  assert_true(t.r[k - 1].v < 0.0);
  /* left again only by a force above the hold F_BTL(0) = 1.2 N */
  while (k < t.n && t.r[k].phase == RC_PHASE_NEUTRAL) k++;
  assert_true(k < t.n && t.r[k].phase == RC_PHASE_P1);
  assert_close(t.r[k].F, 1.5, 1e-9);
  free(t.r);
}

/* the engagement time is located inside the step: aligned in P4 at constant
 * speed v (no force, no friction), x_in - x = f v dt is reached at t + f dt */
static void test_p4_engage_interpolated(void **state) {
  (void)state;
  const char *sets[] = {"synchronizer.F_fric_c=0", "synchronizer.c_visc=0"};
  rc_model *m = rc_fixture_model(RC_DOWNSHIFT, sets, RC_NSETS(sets));
  const double v = 0.4, fs[] = {0.25, 0.5, 0.9};
  for (int i = 0; i < 3; i++) {
    rc_plant s;
    rc_result r;
    rc_metrics mx;
    start_fly(m, &s, &mx, &r, v);
    s.phase = RC_PHASE_P4;
    s.aligned = true;
    s.x = 8.0e-3 - fs[i] * v * dt;
    const double t = 0.1;
    rc_outcome o = step(m, &s, &mx, &r, (rc_plant_input){t, 0.0, w_rpm(2000), 0.0, 3.0e-3});
    assert_int_equal(o, RC_OUTCOME_ENGAGED);
    assert_int_equal(s.phase, RC_PHASE_ENGAGED);
    assert_close(s.x, 8.0e-3, 0.0);
    assert_close(s.t_event, t + fs[i] * dt, 1e-6 * dt);
  }
  free(m);
}

/* ---- rare arms of the stick rule, the contacts, RETURN and the sync ---- */

/* one bare plant step (events returned) */
static rc_outcome pstep(const rc_model *m, rc_plant *s, rc_plant_events *ev, double t, double F,
                        double w_cc, double z) {
  rc_plant_input in = {t, F, w_cc, 0.0, z};
  return rc_plant_step(m, s, &in, ev);
}

/* below neutral the detent force is that of neutral (L(x) uses max(x, 0)) */
static void test_btl_below_neutral(void **state) {
  (void)state;
  rc_model *m = rc_fixture_model(RC_THESIS, NULL, 0);
  assert_close(rc_btl(m, -1e-3), 1.2, 1e-12);
  assert_close(rc_btl(m, -1e-3), rc_btl(m, 0.0), 0.0);
  free(m);
}

/* the stick rule of SPEC 3.1 in each direction, in RETURN above x_ring (no
 * detent there, any force sign allowed): F_fric_c = 50 N, M = 0.5 kg, so
 * Coulomb alone changes v by 0.001 m/s per step */
static void test_coulomb_reversal_arms(void **state) {
  (void)state;
  const char *sets[] = {"synchronizer.F_fric_c=50 N", "clutch_drag.model=none"};
  rc_model *m = rc_fixture_model(RC_THESIS, sets, RC_NSETS(sets));
  rc_plant s;
  rc_plant_events ev;
  const double sg[2] = {1.0, -1.0};
  for (int i = 0; i < 2; i++) {
    /* (a) moving at +-0.0105 m/s, no force: 10 steps of -+0.001, then the
     * 11th would reverse it by Coulomb alone: v = 0 exactly, and it stays */
    rc_plant_reset(m, &s);
    s.phase = RC_PHASE_RETURN;
    s.x = 3.0e-3;
    s.x_ret_max = 1.0;
    s.v = sg[i] * 0.0105;
    for (int k = 0; k < 30; k++) {
      double v0 = s.v;
      pstep(m, &s, &ev, k * dt, 0.0, 200.0, 0.0);
      assert_int_equal(s.phase, RC_PHASE_RETURN);
      assert_true(sg[i] * s.v >= 0.0); /* never reversed */
      if (k < 10) assert_close(s.v, v0 - sg[i] * 0.001, 1e-15);
      if (k >= 10) assert_close(s.v, 0.0, 0.0);
    }
    /* sum of the ten speeds: 10 * 0.0105 - 0.001 * 55 = 0.05 m/s over dt */
    assert_close(s.x, 3.0e-3 + sg[i] * 0.05 * dt, 1e-15);
  }
  /* (b) v = +2e-4 m/s against F = -30 N: the force alone would reverse it
   * within the step (v_free < 0) but cannot beat the 50 N of static friction:
   * v = 0, and it stays put */
  rc_plant_reset(m, &s);
  s.phase = RC_PHASE_RETURN;
  s.x = 3.0e-3;
  s.x_ret_max = 1.0;
  s.v = 2e-4;
  for (int k = 0; k < 5; k++) {
    pstep(m, &s, &ev, k * dt, -30.0, 200.0, 0.0);
    assert_close(s.v, 0.0, 0.0);
  }
  assert_close(s.x, 3.0e-3, 0.0);
  /* (c) the same against F = -80 N > 50 N: it reverses, the first step with
   * Coulomb against the old direction, v + (F - F_c)/M dt = -2.4e-3 m/s, then
   * kinetic friction against the new one, (F + F_c)/M = -60 m/s^2 */
  s.v = 2e-4;
  pstep(m, &s, &ev, 0.0, -80.0, 200.0, 0.0);
  assert_close(s.v, 2e-4 + (-80.0 - 50.0) / M * dt, 1e-15);
  for (int k = 1; k < 5; k++) {
    double v0 = s.v;
    pstep(m, &s, &ev, k * dt, -80.0, 200.0, 0.0);
    assert_close(s.v - v0, (-80.0 + 50.0) / M * dt, 1e-15);
  }
  /* (c') the mirror, moving back at -2e-4 m/s: +30 N leaves it stopped, +80 N
   * reverses it to +2.4e-3 m/s, then +60 m/s^2 */
  s.v = -2e-4;
  pstep(m, &s, &ev, 0.0, 30.0, 200.0, 0.0);
  assert_close(s.v, 0.0, 0.0);
  s.v = -2e-4;
  pstep(m, &s, &ev, 0.0, 80.0, 200.0, 0.0);
  assert_close(s.v, -2e-4 + (80.0 + 50.0) / M * dt, 1e-15);
  double v1 = s.v;
  pstep(m, &s, &ev, dt, 80.0, 200.0, 0.0);
  assert_close(s.v - v1, (80.0 - 50.0) / M * dt, 1e-15);
  assert_int_equal(s.phase, RC_PHASE_RETURN);
  /* (d) a positive force in RETURN above x_ring keeps RETURN (P1 only below
   * x_ring) and pushes the sleeve forward up to x_ret_max, where it is held */
  rc_plant_reset(m, &s);
  s.phase = RC_PHASE_RETURN;
  s.x = 3.0e-3;
  s.x_ret_max = 3.0e-3 + 1e-7;
  for (int k = 0; k < 20; k++) {
    pstep(m, &s, &ev, k * dt, 100.0, 200.0, 0.0);
    assert_int_equal(s.phase, RC_PHASE_RETURN);
    assert_true(s.x <= s.x_ret_max);
  }
  /* (100 - 50)/M = 100 m/s^2: x_n - x_0 = 100 dt^2 n(n+1)/2 reaches 1e-7 m at n = 4;
   * from there every step is clamped back (v = 0) */
  assert_close(s.x, 3.0e-3 + 1e-7, 0.0);
  assert_close(s.v, 0.0, 0.0);
  free(m);
}

/* a negative force in NEUTRAL does nothing: the sleeve is at its stop */
static void test_neutral_negative_force(void **state) {
  (void)state;
  rc_model *m = rc_fixture_model(RC_THESIS, NULL, 0);
  rc_plant s;
  rc_plant_events ev;
  rc_plant_reset(m, &s);
  for (int k = 0; k < 10; k++) {
    assert_int_equal(pstep(m, &s, &ev, k * dt, -50.0, 200.0, 0.0), RC_OUTCOME_NONE);
    assert_int_equal(ev.n_switch, 0);
  }
  assert_int_equal(s.phase, RC_PHASE_NEUTRAL);
  assert_close(s.x, 0.0, 0.0);
  assert_close(s.v, 0.0, 0.0);
  free(m);
}

/* ENGAGED (command: neutral starts there) holds the sleeve at x_in and the
 * gear locked to it, whatever non-negative force and w_cc */
static void test_engaged_holds(void **state) {
  (void)state;
  const char *sets[] = {"scenario.command=neutral"};
  rc_model *m = rc_fixture_model(RC_THESIS, sets, RC_NSETS(sets));
  rc_plant s;
  rc_plant_events ev;
  rc_plant_reset(m, &s);
  assert_int_equal(s.phase, RC_PHASE_ENGAGED);
  const double Fs[] = {0.0, 50.0}, w_cc[] = {w_rpm(2000), w_rpm(2100)};
  for (int k = 0; k < 4; k++) {
    assert_int_equal(pstep(m, &s, &ev, k * dt, Fs[k % 2], w_cc[k / 2], 0.0), RC_OUTCOME_NONE);
    assert_int_equal(s.phase, RC_PHASE_ENGAGED);
    assert_close(s.x, 8.0e-3, 0.0);
    assert_close(s.v, 0.0, 0.0);
    assert_close(s.w_tg, w_cc[k / 2] / 1.41, 1e-12);
  }
  free(m);
}

/* P2 without force (enforce_blocking off): no axial force, no cone torque, no
 * early unblocking; with the drags off the gear keeps its speed */
static void test_p2_no_force(void **state) {
  (void)state;
  const char *sets[] = {"synchronizer.enforce_blocking=false", "clutch_drag.model=none"};
  rc_model *m = rc_fixture_model(RC_THESIS, sets, RC_NSETS(sets));
  rc_plant s;
  rc_plant_events ev;
  rc_plant_reset(m, &s);
  s.phase = RC_PHASE_P2;
  s.x = 2.5e-3;
  double w0 = s.w_tg;
  assert_close(w0, w_rpm(1400) / 2.23, 1e-12);
  for (int k = 0; k < 100; k++) {
    assert_int_equal(pstep(m, &s, &ev, k * dt, 0.0, w_rpm(2000), 0.0), RC_OUTCOME_NONE);
    assert_false(ev.blocking);
    assert_close(s.T_cone, 0.0, 0.0);
  }
  assert_int_equal(s.phase, RC_PHASE_P2);
  assert_close(s.w_tg, w0, 0.0);
  /* and 100 N unblocks at once: T_I = 4.26 N m > T_c = 0.09 100 R_c/sin = 2.65 N m */
  assert_int_equal(pstep(m, &s, &ev, 0.001, 100.0, w_rpm(2000), 0.0), RC_OUTCOME_EARLY_UNBLOCK);
  free(m);
}

/* P2 with a tiny delta_sync (1e-9 rad/s): the sync is found where the slip
 * changes sign, located inside the step. Drags off, F = 140 N: the slip falls
 * linearly, so t_P2 = head + J |dw_e|/T_c exactly (T_c = 0.09 140 R_c/sin(8 deg)),
 * in the downshift (slip > 0, the gear is sped up) and the upshift (slip < 0).
 * The default band of 0.5 rad/s ends P2 J 0.5/T_c (3 ms) earlier. */
#define RC_UP_SINGLE_PI RC_SOURCE_DIR "/params/scenarios/upshift_2_3_single_pi.yaml"
static void check_p2_crossing(const char *file, double J, double w_sl) {
  const char *sets[] = {FLAT_FORCE("2e5"), "synchronizer.delta_sync=1e-9"};
  rows t;
  rc_result r = run_traced(file, sets, RC_NSETS(sets), 2e-3, &t);
  assert_int_equal(r.outcome, RC_OUTCOME_ENGAGED);
  double T_c = 0.09 * 140.0 * cone_arm();
  long e = first_row(&t, RC_PHASE_P2);
  assert_true(e > 0);
  double head = t.r[e].t - r.t_p1, dw_e = w_sl - t.r[e].w_tg;
  assert_true(head >= 0.0 && head <= dt);
  assert_close(r.t_p2, head + J * fabs(dw_e) / T_c, 1e-9);
  /* at the switch the gear is at the sleeve's speed */
  long p3 = first_row(&t, RC_PHASE_P3);
  assert_true(p3 > e);
  assert_close(t.r[p3].w_tg, w_sl, 1e-9);
  free(t.r);
  /* the band: 0.5 rad/s before the crossing */
  const char *band[] = {FLAT_FORCE("2e5")};
  rc_result r5 = run_traced(file, band, RC_NSETS(band), 2e-3, &t);
  free(t.r);
  assert_close(r.t_p2 - r5.t_p2, J * 0.5 / T_c, 2 * dt);
}

static void test_p2_sync_at_crossing(void **state) {
  (void)state;
  check_p2_crossing(RC_SINGLE_PI, J_eq_2, w_rpm(2000) / 1.41);
  double J_eq_3 = 0.0023 + 0.105 / (1.41 * 1.41);
  check_p2_crossing(RC_UP_SINGLE_PI, J_eq_3, w_rpm(3000) / 2.23);
}

/* fly_desync with the ring turning alone (ring_turns_gear false): the gear is
 * at w_sl when FLY starts and the residual cone torque, signed by the slip,
 * is zero at zero slip: the gear stays exactly at w_sl through FLY (a torque
 * of mu F_res R_c/sin = 0.53 N m would move it 0.24 mrad/s per step) */
static void test_fly_desync_ring_alone(void **state) {
  (void)state;
  const char *sets[] = {FLAT_FORCE("2e5"), "synchronizer.fly_desync=true",
                        "synchronizer.ring_turns_gear=false", "synchronizer.F_res=20 N"};
  rows t;
  rc_result r = run_traced(RC_SINGLE_PI, sets, RC_NSETS(sets), 2e-3, &t);
  assert_int_equal(r.outcome, RC_OUTCOME_ENGAGED);
  int n = 0;
  for (long k = 0; k < t.n; k++)
    if (t.r[k].phase == RC_PHASE_FLY) {
      assert_close(t.r[k].w_tg, t.r[k].w_sl, 0.0);
      n++;
    }
  assert_true(n > 10);
  free(t.r);
}

/* a gear running ahead (fly_desync: 20 rad/s faster than the sleeve, z = 3 mm,
 * the direction it must turn) needs no push: at x_gear u = v tan(beta) -
 * (w_tg - w_sl) R_sl = 0.2 - 1.0 < 0, no impact; the contact opens, the gear
 * turns the arc s_req = z - clearance = 1.8 mm on its own at 1 m/s, 1.8 ms,
 * and locks in with w_lockin = 20 rad/s; no normal force at any step; the
 * sleeve keeps 0.2 m/s (no force, no friction) and engages 4 mm / 0.2 m/s
 * = 20 ms after reaching x_gear (plus the rest of that step: P4 starts from
 * x_gear at the next step) */
static void test_p4_gear_runs_ahead(void **state) {
  (void)state;
  const char *sets[] = {"synchronizer.fly_desync=true", "clutch_drag.model=none"};
  rc_model *m = rc_fixture_model(RC_THESIS, sets, RC_NSETS(sets));
  rc_plant s;
  rc_plant_events ev;
  rc_result r;
  rc_metrics mx;
  double w_sl = w_rpm(2000) / 1.41;
  start_fly(m, &s, &mx, &r, 0.2);
  s.w_tg = w_sl + 20.0;
  /* x_gear - x = 1e-7 m of 2e-6 m per step: crossed at 0.05 dt */
  pstep(m, &s, &ev, 0.0, 0.0, w_rpm(2000), 3e-3);
  assert_int_equal(s.phase, RC_PHASE_P4);
  double tb = ev.t_switch[0];
  assert_close(tb, 0.05 * dt, 1e-12 * dt);
  assert_close(s.v, 0.2, 0.0);
  assert_close(s.w_tg, w_sl + 20.0, 0.0);
  long k = 1, k_align = 0;
  rc_outcome o = RC_OUTCOME_NONE;
  for (; k < 100000 && o == RC_OUTCOME_NONE; k++) {
    o = pstep(m, &s, &ev, k * dt, 0.0, w_rpm(2000), 3e-3);
    assert_close(s.N, 0.0, 0.0);
    if (o == RC_OUTCOME_NONE) assert_close(s.v, 0.2, 1e-15);
    if (ev.lockin) {
      k_align = k;
      assert_close(ev.w_lockin, 20.0, 1e-12);
      /* the sleeve is where it got to (x_gear + 0.2 m/s k dt: P4 starts from
       * x_gear at the next step), not put on the chamfer tip */
      assert_close(s.x, 4e-3 + 0.2 * k * dt, 1e-15);
    }
  }
  assert_int_equal(o, RC_OUTCOME_ENGAGED);
  /* q grows 1.0 m/s * dt = 1e-5 m per step: 180 steps for 1.8 mm */
  assert_true(labs(k_align - 180) <= 1);
  assert_close(s.t_event, tb + to_grid(tb) + 4e-3 / 0.2, 1e-12);
  assert_close(s.t_event, tb + 4e-3 / 0.2, T_GRID);
  free(m);
}

/* P3 with the contact open (the ring, turning alone, runs 10 rad/s ahead of
 * the sleeve, no force): the ring turns the arc s_req = (x_ring_free - x_ring)
 * tan(beta) = 1 mm by itself at 0.5 m/s, so FLY starts at 2 ms, located by the
 * arc (not by x), with the sleeve still at x_ring */
static void test_p3_open_ring_runs_ahead(void **state) {
  (void)state;
  const char *sets[] = {"synchronizer.ring_turns_gear=false", "clutch_drag.model=none"};
  rc_model *m = rc_fixture_model(RC_THESIS, sets, RC_NSETS(sets));
  rc_plant s;
  rc_plant_events ev;
  double w_sl = w_rpm(2000) / 1.41;
  rc_plant_reset(m, &s);
  s.phase = RC_PHASE_P3;
  s.synced = true;
  s.x = s.x_start = 2.5e-3;
  s.s_req = 1e-3;
  s.q = 0.0;
  s.d = 1;
  s.contact = false;
  s.w_ring = w_sl + 10.0;
  s.w_tg = w_sl;
  long k = 0;
  for (; k < 1000 && s.phase == RC_PHASE_P3; k++) pstep(m, &s, &ev, k * dt, 0.0, w_rpm(2000), 0.0);
  assert_int_equal(s.phase, RC_PHASE_FLY);
  assert_int_equal(ev.n_switch, 1);
  assert_int_equal(ev.from[0], RC_PHASE_P3);
  assert_close(ev.t_switch[0], 1e-3 / 0.5, 1e-9 * dt);
  assert_close(s.x, 2.5e-3, 0.0);
  assert_close(s.w_tg, w_sl, 0.0);
  free(m);
}

/* a negative force in P1 (not synchronized) returns the sleeve with the gear
 * free: it runs under its drag alone (T_d0 = 0.01 N m: -T_d0/J_eq per second),
 * and the sleeve, under -10 N and the detent (y_max = 0: 1.2 N), reaches
 * neutral by the Euler scheme at -22.4 m/s^2 from 1 mm; back in NEUTRAL the
 * run goes on (command engage: no outcome) */
static void test_return_from_p1(void **state) {
  (void)state;
  const char *sets[] = {"synchronizer.y_max=0", "clutch_drag.model=none", "clutch_drag.T_d0=0.01"};
  rc_model *m = rc_fixture_model(RC_THESIS, sets, RC_NSETS(sets));
  rc_plant s;
  rc_plant_events ev;
  rc_plant_reset(m, &s);
  s.phase = RC_PHASE_P1;
  s.x = 1e-3;
  const double t0 = 0.01;
  assert_int_equal(pstep(m, &s, &ev, t0, -10.0, w_rpm(2000), 0.0), RC_OUTCOME_NONE);
  assert_int_equal(s.phase, RC_PHASE_RETURN);
  assert_false(s.gear_locked);
  long k = 1;
  rc_outcome o = RC_OUTCOME_NONE;
  for (; k < 10000 && s.phase == RC_PHASE_RETURN; k++) {
    double w0 = s.w_tg;
    o = pstep(m, &s, &ev, t0 + k * dt, -10.0, w_rpm(2000), 0.0);
    if (s.phase == RC_PHASE_RETURN) assert_close(s.w_tg - w0, -0.01 / J_eq_2 * dt, 1e-13);
  }
  assert_int_equal(o, RC_OUTCOME_NONE);
  assert_int_equal(s.phase, RC_PHASE_NEUTRAL);
  assert_close(s.x, 0.0, 0.0);
  assert_close(s.v, 0.0, 0.0);
  assert_false(s.synced);
  double a = (10.0 + 1.2) / M;
  assert_close(ev.t_switch[0], t0 + euler_time(0.0, a, 1e-3), 1e-12);
  assert_close(ev.t_switch[0], t0 + sqrt(2 * 1e-3 / a), T_GRID);
  free(m);
}

/* a negative force while indexing (P4, not aligned) returns with the gear
 * free: it keeps the speed the clash gave it (drags off), not w_sl */
static void test_return_from_indexing(void **state) {
  (void)state;
  const char *sets[] = {"clutch_drag.model=none"};
  rc_model *m = rc_fixture_model(RC_THESIS, sets, RC_NSETS(sets));
  rc_plant s;
  rc_plant_events ev;
  rc_result r;
  rc_metrics mx;
  double w_sl = w_rpm(2000) / 1.41;
  start_fly(m, &s, &mx, &r, 0.5);
  pstep(m, &s, &ev, 0.0, 0.0, w_rpm(2000), 3e-3);
  assert_int_equal(s.phase, RC_PHASE_P4);
  assert_false(s.aligned);
  double w_clash = s.w_tg;
  assert_true(w_clash - w_sl > 0.1); /* the clash pushed the gear on, z > 0 */
  pstep(m, &s, &ev, dt, -10.0, w_rpm(2000), 3e-3);
  assert_int_equal(s.phase, RC_PHASE_RETURN);
  assert_false(s.gear_locked);
  for (int k = 2; k < 20; k++) pstep(m, &s, &ev, k * dt, -10.0, w_rpm(2000), 3e-3);
  assert_close(s.w_tg, w_clash, 0.0);
  free(m);
}

/* a P2 step that starts inside the sync band (a w_cc ramp can carry the
 * sleeve into it between two steps: |dw0| = 0.4 rad/s < delta_sync = 0.5):
 * synchronized at the start of the step, the friction segment ending at the
 * slip it had, 0.4 rad/s, after no time */
static void test_p2_starts_in_band(void **state) {
  (void)state;
  const char *sets[] = {"clutch_drag.model=none"};
  rc_model *m = rc_fixture_model(RC_THESIS, sets, RC_NSETS(sets));
  rc_plant s;
  rc_plant_events ev;
  double w_sl = w_rpm(2000) / 1.41;
  rc_plant_reset(m, &s);
  s.phase = RC_PHASE_P2;
  s.x = 2.5e-3;
  s.w_tg = w_sl - 0.4;
  const double t = 0.05;
  assert_int_equal(pstep(m, &s, &ev, t, 100.0, w_rpm(2000), 0.0), RC_OUTCOME_NONE);
  assert_int_equal(s.phase, RC_PHASE_P3);
  assert_int_equal(ev.n_switch, 1);
  assert_int_equal(ev.from[0], RC_PHASE_P2);
  assert_close(ev.t_switch[0], t, 0.0);
  assert_true(ev.fric);
  assert_close(ev.fric_dw0, 0.4, 1e-12);
  assert_close(ev.fric_dw1, 0.4, 1e-12);
  assert_close(ev.fric_h, 0.0, 0.0);
  assert_close(s.w_tg, w_sl, 0.0);
  free(m);
}

/* ---- SPEC 2026-12-23: the stop step, impact speeds at their station ---- */

/* v_ring: the sleeve crosses x_ring a quarter into a step that accelerates it
 * from 0.1 m/s by (F - F_BTL)/M dt ~ 6 mm/s: the recorded speed is the one at
 * x_ring, v0 + f (v1 - v0), not the end-of-step v1 */
static void test_v_ring_interpolated(void **state) {
  (void)state;
  rc_model *m = rc_fixture_model(RC_DOWNSHIFT, NULL, 0);
  const double v0 = 0.1, F = 300.0, fr = 0.25;
  rc_plant s;
  rc_plant_events ev;
  rc_result r;
  rc_metrics mx;
  start(m, &s, &mx, &r);
  s.phase = RC_PHASE_P1;
  s.v = v0;
  /* by hand: no sleeve friction in thesis.yaml, so a = (F - F_BTL(x0))/M */
  double v1 = v0 + (F - rc_btl(m, m->x_ring)) / M * dt; /* F_BTL flat at x_ring */
  double x0 = m->x_ring - fr * v1 * dt;
  v1 = v0 + (F - rc_btl(m, x0)) / M * dt;
  s.x = x0;
  double x1 = x0 + v1 * dt, f = (m->x_ring - x0) / (x1 - x0);
  assert_close(f, fr, 1e-6);
  step(m, &s, &mx, &r, (rc_plant_input){0.05, F, w_rpm(2000), 0.0, 3e-3});
  assert_int_equal(s.phase, RC_PHASE_P2);
  assert_close(r.v_ring, v0 + f * (v1 - v0), 1e-15);
  assert_close(r.v_ring, 0.1 + 0.25 * (v1 - 0.1), 1e-9);
  assert_true(v1 - r.v_ring > 4e-3); /* 3/4 of the step's gain in speed */
  assert_close(s.v, 0.0, 0.0);
  assert_close(s.x, m->x_ring, 0.0);
  /* the bare plant reports the same through its events */
  start(m, &s, &mx, &r);
  s.phase = RC_PHASE_P1, s.v = v0, s.x = x0;
  pstep(m, &s, &ev, 0.05, F, w_rpm(2000), 3e-3);
  assert_true(ev.ring);
  assert_close(ev.v_ring, v0 + f * (v1 - v0), 1e-15);
  free(m);
}

/* v_gear: 0.1 um before x_gear at 20 mm/s under 200 N (a = 400 m/s^2, no
 * friction): v1 = 24 mm/s, f = 1e-7/(v1 dt) = 5/12, v_gear = 20 + 5/12*4 mm/s;
 * the contact impact then acts on v1: the sleeve keeps A/(A+B) of it */
static void test_v_gear_interpolated(void **state) {
  (void)state;
  const char *sets[] = {"synchronizer.F_fric_c=0", "synchronizer.c_visc=0"};
  rc_model *m = rc_fixture_model(RC_DOWNSHIFT, sets, RC_NSETS(sets));
  rc_plant s;
  rc_result r;
  rc_metrics mx;
  const double v0 = 0.02, F = 200.0;
  start_fly(m, &s, &mx, &r, v0);
  double x0 = s.x, v1 = v0 + F / M * dt, x1 = x0 + v1 * dt;
  double f = (4.0e-3 - x0) / (x1 - x0);
  assert_close(f, 5.0 / 12.0, 1e-6);
  step(m, &s, &mx, &r, (rc_plant_input){0.1, F, w_rpm(2000), 0.0, 3.0e-3});
  assert_int_equal(s.phase, RC_PHASE_P4);
  assert_close(r.v_gear, v0 + f * (v1 - v0), 1e-15);
  assert_close(r.v_gear, 0.02 + 5.0 / 12.0 * 0.004, 1e-8);
  double c45 = cos(pi / 4), c1 = c45 - 0.08 * c45, c2 = c45 + 0.08 * c45;
  double A = 0.05 * 0.05 * c1 / J_eq_2, B = 1.0 * c2 / M;
  assert_close(s.v, v1 * A / (A + B), 1e-12);
  free(m);
}

/* closed chamfer contact, the sleeve creeping at 1 um/s with no force against
 * the clutch drag: N > 0 decelerates it by ~20 m/s^2, so v + a dt < 0 within
 * the step: v = 0, x and q stay, the body ends the step at w_sl (not at its
 * integrated speed), and the step is no stall; the next one (v = 0, a < 0)
 * stalls. P3 (ring + gear, d = d_sync = +1) and P4 (gear, z > 0 against the
 * decelerating drag of the downshift) */
static void check_stop_step(rc_phase phase) {
  rc_model *m = rc_fixture_model(RC_DOWNSHIFT, NULL, 0);
  rc_plant s;
  rc_plant_events ev;
  rc_result r;
  rc_metrics mx;
  const double w_cc = w_rpm(2000), w_sl = w_cc / 1.41, w_tg0 = w_sl - 0.5;
  start_fly(m, &s, &mx, &r, 1e-6);
  bool p3 = phase == RC_PHASE_P3;
  double x_start = p3 ? m->x_ring : m->x_gear, J_b = p3 ? m->J_eq + m->J_ring : m->J_eq;
  s.phase = phase;
  s.contact = true;
  s.x_start = x_start;
  s.x = x_start + 1e-4;
  s.q = 1e-4 * m->tan_beta;
  s.s_req = p3 ? (m->x_ring_free - m->x_ring) * m->tan_beta : 1.8e-3;
  s.d = 1;
  s.w_tg = w_tg0;
  const double x0 = s.x, q0 = s.q;
  /* by hand: the normal force of the constraint with F = 0 (no friction) */
  double T_ext = rc_clutch_drag(m, w_cc, w_tg0) + rc_other_drag(m, w_tg0);
  assert_true(T_ext < 0.0);
  double c45 = cos(pi / 4), c1 = c45 - 0.08 * c45, c2 = c45 + 0.08 * c45;
  double A = 0.05 * 0.05 * c1 / J_b, B = 1.0 * c2 / M;
  double N = -0.05 * T_ext / J_b / (A + B), a = -N * c2 / M;
  assert_true(1e-6 + a * dt < 0.0);
  /* what the body would have reached, integrated (the old step) */
  double w_int = w_tg0 + (N * c1 * 0.05 + T_ext) / J_b * dt;
  assert_true(fabs(w_int - w_sl) > 0.4);
  pstep(m, &s, &ev, 0.1, 0.0, w_cc, 3e-3);
  assert_int_equal(s.phase, phase);
  assert_close(s.N, N, 1e-9 * N);
  assert_close(s.v, 0.0, 0.0);
  assert_close(s.x, x0, 0.0);
  assert_close(s.q, q0, 0.0);
  assert_close(s.w_tg, w_sl, 0.0);
  assert_true(s.contact);
  assert_false(ev.stalled);
  if (!p3) assert_close(ev.dw_p4, 0.0, 0.0);
  /* the next step: at rest, pushed back: a stall, body held at w_sl */
  pstep(m, &s, &ev, 0.1 + dt, 0.0, w_cc, 3e-3);
  assert_true(ev.stalled);
  assert_close(s.w_tg, w_sl, 0.0);
  assert_close(s.x, x0, 0.0);
  free(m);
}

static void test_stop_step_p3(void **state) {
  (void)state;
  check_stop_step(RC_PHASE_P3);
}

static void test_stop_step_p4(void **state) {
  (void)state;
  check_stop_step(RC_PHASE_P4);
}

/* the stop step through the metrics: not stall time; the margin of that step
 * (closed P4 contact, moving) counts into index_margin_min */
static void test_stop_step_not_stall_time(void **state) {
  (void)state;
  rc_model *m = rc_fixture_model(RC_DOWNSHIFT, NULL, 0);
  rc_plant s;
  rc_result r;
  rc_metrics mx;
  const double w_cc = w_rpm(2000), w_sl = w_cc / 1.41;
  start_fly(m, &s, &mx, &r, 1e-6);
  s.phase = RC_PHASE_P4;
  s.contact = true;
  s.x_start = m->x_gear;
  s.x = m->x_gear + 1e-4;
  s.q = 1e-4 * m->tan_beta;
  s.s_req = 1.8e-3;
  s.d = 1;
  const double F = 10.0; /* T_I = F index_k, below the drag: the sleeve stops */
  double T_ext = rc_clutch_drag(m, w_cc, w_sl) + rc_other_drag(m, w_sl);
  step(m, &s, &mx, &r, (rc_plant_input){0.1, F, w_cc, 0.0, 3e-3});
  assert_close(s.v, 0.0, 0.0);
  assert_close(s.w_tg, w_sl, 0.0);
  assert_close(r.t_stall, 0.0, 0.0);
  assert_close(r.index_margin_min, F * m->index_k / fabs(T_ext), 1e-12);
  step(m, &s, &mx, &r, (rc_plant_input){0.1 + dt, F, w_cc, 0.0, 3e-3});
  assert_close(r.t_stall, dt, 0.0);
  free(m);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_p1_constant_force),
      cmocka_unit_test(test_neutral_hold),
      cmocka_unit_test(test_break_through_load),
      cmocka_unit_test(test_blocking_torque),
      cmocka_unit_test(test_stribeck),
      cmocka_unit_test(test_cone_torque),
      cmocka_unit_test(test_p2_sync_no_drag),
      cmocka_unit_test(test_p2_sync_liu_drag),
      cmocka_unit_test(test_contact_impact),
      cmocka_unit_test(test_index_stall_blockout),
      cmocka_unit_test(test_alignment_extremes),
      cmocka_unit_test(test_coulomb_stick),
      cmocka_unit_test(test_p1_squeeze_film),
      cmocka_unit_test(test_other_drag_sync_time),
      cmocka_unit_test(test_p2_axial_force_minus_friction),
      cmocka_unit_test(test_p2_kinematic_reflection),
      cmocka_unit_test(test_p2_full_liu_drag),
      cmocka_unit_test(test_p3_fly_constant_force),
      cmocka_unit_test(test_p3_ramping_w_cc),
      cmocka_unit_test(test_fly_residual_cone),
      cmocka_unit_test(test_return_with_detent),
      cmocka_unit_test(test_p4_contact_recloses),
      cmocka_unit_test(test_return_clamp),
      cmocka_unit_test(test_return_gear_free_run),
      cmocka_unit_test(test_p1_detent_back_to_neutral),
      cmocka_unit_test(test_p4_engage_interpolated),
      cmocka_unit_test(test_btl_below_neutral),
      cmocka_unit_test(test_coulomb_reversal_arms),
      cmocka_unit_test(test_neutral_negative_force),
      cmocka_unit_test(test_engaged_holds),
      cmocka_unit_test(test_p2_no_force),
      cmocka_unit_test(test_p2_sync_at_crossing),
      cmocka_unit_test(test_fly_desync_ring_alone),
      cmocka_unit_test(test_p4_gear_runs_ahead),
      cmocka_unit_test(test_p3_open_ring_runs_ahead),
      cmocka_unit_test(test_return_from_p1),
      cmocka_unit_test(test_return_from_indexing),
      cmocka_unit_test(test_p2_starts_in_band),
      cmocka_unit_test(test_v_ring_interpolated),
      cmocka_unit_test(test_v_gear_interpolated),
      cmocka_unit_test(test_stop_step_p3),
      cmocka_unit_test(test_stop_step_p4),
      cmocka_unit_test(test_stop_step_not_stall_time),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

/* test_sim.c - whole runs: outcomes, convergence, determinism, every gear pair. */
#include <stdio.h>
#include <string.h>

#include "core/rc_sim.h"
#include "util/rc_fixture.h"
#include "util/rc_trace_rows.h"

static const double pi = 3.14159265358979323846;

static rc_data *new_data(void) {
  rc_data *d = calloc(1, sizeof *d);
  assert_non_null(d);
  return d;
}

static rc_result run_z(const rc_model *m, double z_mm) {
  rc_data *d = new_data();
  rc_inputs in = {.z = z_mm * 1e-3, .seed = 1, .sample = 0};
  rc_run(m, &in, d, NULL);
  rc_result r = d->res;
  free(d);
  return r;
}

static rc_result run_file(const char *file, const char *const *sets, int n, double z_mm) {
  rc_model *m = rc_fixture_model(file, sets, n);
  rc_result r = run_z(m, z_mm);
  free(m);
  return r;
}

static const double dt = 1e-5; /* solver.dt */
/* tolerance of a P2 time against the exact per-step solution of its ODE:
 * the phase starts on the step after its interpolated entry, and Euler on
 * Liu's exponential drifts by O(lambda dt) (lambda = k_cd i^2/J_eq = 8 1/s) */
static double p2_tol(double t_p2) { return 3 * dt + 1e-4 * t_p2; }

static double w_rpm(double rpm) { return rpm * 2.0 * pi / 60.0; }
static double cone_arm(void) { return 0.041 / sin(8.0 * pi / 180.0); }

/* the valve table of thesis.yaml by hand [Pa] */
static double valve_p(double I) {
  static const double tI[] = {0.0, 0.1, 0.2, 0.4, 0.6, 0.8, 1.0};
  static const double tp[] = {0.0, 0.0, 0.75e5, 2.75e5, 4.75e5, 6.75e5, 8.0e5};
  I = fabs(I);
  if (I >= 1.0) return 8.0e5;
  int i = 0;
  while (I > tI[i + 1]) i++;
  return tp[i] + (I - tI[i]) * (tp[i + 1] - tp[i]) / (tI[i + 1] - tI[i]);
}

typedef rc_rows rows;

/* run a model at alignment z with every step traced */
static rc_result run_traced(const rc_model *m, double z_mm, rows *t) {
  return rc_rows_run(m, z_mm * 1e-3, 1, 0, t);
}

static long first_row(const rows *t, rc_phase ph) { return rc_rows_first(t, ph); }

/* P2 time from the trace's shift force: from the gear speed at P2 entry,
 * J_eq w' = s 0.09 F R_c/sin(alpha_c) + k_cd i (w_cc - i w) solved exactly over
 * each step (F held), until |w_sl - w| <= delta_sync (interpolated) */
static double p2_from_trace(const rows *t, const rc_result *r, double J, double i_tg,
                            double w_cc) {
  long e = first_row(t, RC_PHASE_P2);
  assert_true(e > 0);
  double k_cd = 8 * pi * 0.0315 * (0.106 * 0.106 - 0.0965 * 0.0965) * 0.10125 * 0.10125 / 4.1e-4;
  double w = t->r[e].w_tg, w_sl = t->r[e].w_sl, s = w_sl > w ? 1.0 : -1.0;
  double lambda = k_cd * i_tg * i_tg / J;
  for (long k = e + 1; k < t->n; k++) {
    double T_c = 0.09 * t->r[k].F * cone_arm();
    double w_inf = (s * T_c + k_cd * i_tg * w_cc) / (k_cd * i_tg * i_tg);
    double w1 = w_inf + (w - w_inf) * exp(-lambda * dt);
    double d0 = fabs(w_sl - w), d1 = fabs(w_sl - w1);
    if (d1 <= 0.5 || (w_sl - w1) * s < 0.0) {
      double f = (w_sl - w1) * s < 0.0 ? d0 / (d0 + fabs(w_sl - w1)) : (d0 - 0.5) / (d0 - d1);
      return t->r[k - 1].t + f * dt - (r->t_command + r->t_p1);
    }
    w = w1;
  }
  fail_msg("no sync in the trace");
  return 0.0;
}

/* the shipped scenarios engage with thesis-like phase times */
static void test_default_scenarios_engage(void **state) {
  (void)state;
  const char *files[] = {RC_DOWNSHIFT, RC_UPSHIFT,
                         RC_SOURCE_DIR "/params/scenarios/downshift_3_2_single_pi.yaml",
                         RC_SOURCE_DIR "/params/scenarios/upshift_2_3_single_pi.yaml"};
  for (int f = 0; f < 4; f++) {
    for (double z = -4.5; z <= 4.6; z += 1.5) {
      rc_result r = run_file(files[f], NULL, 0, z);
      if (r.outcome != RC_OUTCOME_ENGAGED) print_error("%s z=%g: %s\n", files[f], z,
                                                        rc_outcome_name(r.outcome));
      assert_int_equal(r.outcome, RC_OUTCOME_ENGAGED);
      /* synchronization of the order of 100 ms, as in the thesis */
      assert_true(r.t_p2 > 0.03 && r.t_p2 < 0.3);
      /* the phases add up to the engagement time */
      assert_close(r.t_p1 + r.t_p2 + r.t_p3 + r.t_fly + r.t_p4, r.t_engage, 1e-9);
      assert_true(r.t_engage < 0.5);
    }
  }
}

/* the shipped scenarios' P2 times against Liu's ODE under the traced force,
 * and the supervisor's SYNC force against its open-loop ramp by hand:
 * I = I_sync0 + (I_sync - I_sync0) min(1, (t - t_SYNC)/t_ramp), F = A_piston p(I) */
static void test_default_scenarios_p2(void **state) {
  (void)state;
  const char *files[] = {RC_DOWNSHIFT, RC_UPSHIFT,
                         RC_SOURCE_DIR "/params/scenarios/downshift_3_2_single_pi.yaml",
                         RC_SOURCE_DIR "/params/scenarios/upshift_2_3_single_pi.yaml"};
  const char *sets[] = {"solver.trace_every=1"};
  for (int f = 0; f < 4; f++) {
    rc_model *m = rc_fixture_model(files[f], sets, 1);
    bool down = f % 2 == 0;
    double i_tg = down ? 2.23 : 1.41, J = down ? 0.0009 + 0.105 / (2.23 * 2.23)
                                               : 0.0023 + 0.105 / (1.41 * 1.41);
    rows t;
    rc_result r = run_traced(m, 2.0, &t);
    assert_int_equal(r.outcome, RC_OUTCOME_ENGAGED);
    /* downshift 3-2 at 2000 rpm, upshift 2-3 at 3000 rpm */
    double t_p2 = p2_from_trace(&t, &r, J, i_tg, w_rpm(down ? 2000 : 3000));
    assert_close(r.t_p2, t_p2, p2_tol(t_p2));
    if (f < 2) {
      /* supervisor (I_sync0 0.6 A, I_sync 1 A, t_ramp 20 ms in thesis.yaml) */
      long k_s = -1;
      int n = 0;
      for (long k = 1; k < t.n; k++) {
        if (t.r[k].ctrl != RC_CTRL_SYNC) continue;
        if (k_s < 0) k_s = k;
        double ts = t.r[k].t - dt - (t.r[k_s].t - dt);
        double I = 0.6 + 0.4 * fmin(1.0, ts / 0.02);
        assert_close(t.r[k].I, I, 1e-12);
        assert_rel(t.r[k].F, 7.0e-4 * valve_p(I), 1e-12);
        n++;
      }
      assert_true(n > 2000); /* the ramp and some of the plateau */
    }
    free(t.r);
    free(m);
  }
}

/* halving dt twice moves t_engage by less than 0.1 ms */
static void test_dt_convergence(void **state) {
  (void)state;
  const char *fine[] = {"solver.dt=2.5e-6", "controller.ctrl_dt=1e-5"};
  const char *files[] = {RC_DOWNSHIFT, RC_UPSHIFT};
  for (int f = 0; f < 2; f++) {
    for (double z = -4.0; z <= 4.1; z += 2.0) {
      rc_result a = run_file(files[f], NULL, 0, z);
      rc_result b = run_file(files[f], fine, 2, z);
      assert_int_equal(a.outcome, RC_OUTCOME_ENGAGED);
      assert_int_equal(b.outcome, RC_OUTCOME_ENGAGED);
      if (fabs(a.t_engage - b.t_engage) >= 1e-4)
        print_error("%s z=%g: %.6f vs %.6f\n", files[f], z, a.t_engage, b.t_engage);
      assert_true(fabs(a.t_engage - b.t_engage) < 1e-4);
    }
  }
}

/* drag above the cone torque: no sync; the gear settles where they balance */
static void test_sync_fail(void **state) {
  (void)state;
  const char *sets[] = {"controller.sync.I_sync0=0.25", "controller.sync.I_sync=0.25"};
  rc_model *m = rc_fixture_model(RC_DOWNSHIFT, sets, 2);
  rc_data *d = new_data();
  rc_inputs in = rc_inputs_nominal(m);
  assert_int_equal(rc_run(m, &in, d, NULL), RC_OUTCOME_SYNC_FAIL);
  /* 0.25 A -> 1.25 bar -> 87.5 N; T_c = 0.09*87.5*R_c/sin(alpha_c) */
  double T_c = 0.09 * 87.5 * 0.041 / sin(8 * pi / 180);
  double w_cc = 2000 * 2 * pi / 60, i = 2.23;
  double w_eq = (T_c / (m->k_cd * i) + w_cc) / i; /* T_c = k_cd i (i w - w_cc) */
  assert_true(w_eq < w_cc / 1.41);
  assert_close(d->plant.w_tg, w_eq, 0.05);
  assert_close(d->res.t_end - d->res.t_command, 1.0, 2e-5);
  free(d);
  free(m);
}

/* indexing torque below the drag stalls; more override current engages */
static void test_blockout_and_override(void **state) {
  (void)state;
  /* INDEX pushes nothing, OVERRIDE too little: T_I(0.3 A) = 122.5 N * 0.0426 m = 5.2 N m
   * against about 10 N m of drag on the synchronized gear 2 at z > 0 */
  const char *weak[] = {"controller.index.Kp=0", "controller.index.Ki=0",
                        "controller.override.I_override=0.3"};
  rc_result r = run_file(RC_DOWNSHIFT, weak, 3, 3.0);
  assert_int_equal(r.outcome, RC_OUTCOME_BLOCKOUT);
  assert_true(r.t_stall >= 0.1);
  assert_true(r.t_override > 0.0);
  assert_true(r.index_margin < 1.0);
  const char *strong[] = {"controller.index.Kp=0", "controller.index.Ki=0",
                          "controller.override.I_override=1.0"};
  r = run_file(RC_DOWNSHIFT, strong, 3, 3.0);
  assert_int_equal(r.outcome, RC_OUTCOME_ENGAGED);
  assert_true(r.t_override > 0.0);
}

/* the ring may pass before sync when T_I > T_c (Table 2: T_c/T_I = 0.62): the
 * run ends on the first P2 step with F > 0, with the safety factor by hand
 * mu_solid R_c/sin(alpha_c) (mu_ch + tan beta)/(R_sl (1 - mu_ch tan beta));
 * a cone that beats the chamfers (mu_solid 0.15: 1.04) blocks and engages */
static void test_early_unblock(void **state) {
  (void)state;
  const char *sets[] = {"synchronizer.enforce_blocking=false"};
  rc_result r = run_file(RC_DOWNSHIFT, sets, 1, 2.0);
  assert_int_equal(r.outcome, RC_OUTCOME_EARLY_UNBLOCK);
  double idx = 0.05 * (1 - 0.08) / (0.08 + 1.0);
  assert_close(r.blocking_safety, 0.09 * cone_arm() / idx, 1e-9);
  /* when: the step after the ring is reached (P2 lasted less than one step) */
  assert_true(isfinite(r.v_ring) && r.v_ring > 0.0);
  assert_true(r.t_p2 >= 0.0 && r.t_p2 < dt);
  assert_close(r.t_end - r.t_command, r.t_p1 + r.t_p2, 1e-12);
  assert_close(r.t_end / dt, nearbyint(r.t_end / dt), 1e-6);
  /* the same run with blocking enforced reaches the ring at the same time */
  rc_result b = run_file(RC_DOWNSHIFT, NULL, 0, 2.0);
  assert_close(b.t_p1, r.t_p1, 0.0);
  const char *strong[] = {"synchronizer.enforce_blocking=false", "synchronizer.mu_solid=0.15"};
  rc_result s = run_file(RC_DOWNSHIFT, strong, 2, 2.0);
  assert_int_equal(s.outcome, RC_OUTCOME_ENGAGED);
  assert_close(s.blocking_safety, 0.15 * cone_arm() / idx, 1e-9);
  assert_true(s.blocking_safety > 1.0);
}

/* fly_desync: the P3 relative speed survives FLY and the supervisor aborts.
 * Why: the rigid chamfer constraint leaves the gear d v_P3 tan(beta)/R_sl ahead
 * of the sleeve when P3 ends (about 9 rad/s here), more than delta_abort.
 * When: at the first controller sample with x_m >= x_ring_free, the step
 * right after P3 ended; a threshold just above that slip lets it engage. */
static void test_desync_abort(void **state) {
  (void)state;
  const char *sets[] = {"synchronizer.fly_desync=true", "solver.trace_every=1"};
  rc_model *m = rc_fixture_model(RC_DOWNSHIFT, sets, 2);
  rows t;
  rc_result r = run_traced(m, 2.0, &t);
  free(m);
  assert_int_equal(r.outcome, RC_OUTCOME_DESYNC_ABORT);
  long e = first_row(&t, RC_PHASE_FLY);
  assert_true(e > 0);
  const rc_trace_row *fly = &t.r[e], *last = &t.r[t.n - 1];
  /* downshift: d = +1; tan(45 deg) = 1 */
  double slip = fly->w_tg - fly->w_sl;
  assert_rel(slip, fly->v / 0.05, 1e-6);
  assert_true(slip > 1.0);
  /* the abort sample is the row right after P3 ended, at x_ring_free */
  assert_close(last->t, fly->t, 1e-12);
  assert_close(r.t_end, fly->t, 1e-12);
  assert_close(last->x, 3.5e-3, 1e-15);
  assert_true(r.t_end - (r.t_command + r.t_p1 + r.t_p2 + r.t_p3) < dt);
  free(t.r);
  /* the threshold is what aborts: just above the slip it engages, just below not */
  char lax[64], tight[64];
  snprintf(lax, sizeof lax, "controller.delta_abort=%.17g", slip + 0.01);
  snprintf(tight, sizeof tight, "controller.delta_abort=%.17g", slip - 0.01);
  const char *s_lax[] = {"synchronizer.fly_desync=true", lax};
  const char *s_tight[] = {"synchronizer.fly_desync=true", tight};
  assert_int_equal(run_file(RC_DOWNSHIFT, s_lax, 2, 2.0).outcome, RC_OUTCOME_ENGAGED);
  assert_int_equal(run_file(RC_DOWNSHIFT, s_tight, 2, 2.0).outcome, RC_OUTCOME_DESYNC_ABORT);
}

/* command: neutral takes the engaged gear out. Step by step from the trace:
 * M dv = F - F_det(x), F_det = F_BTL(x) = 240 (0.005 + x) N below x_ring, 0
 * above; the time is bounded below by the full -560 N from x_in (3.78 ms) and
 * the RETURN PI (Kp 150 A/m) saturates until x < 6.7 mm, so the return cannot
 * take more than 10 % longer */
static void test_neutral_command(void **state) {
  (void)state;
  const char *sets[] = {"scenario.command=neutral", "solver.trace_every=1"};
  rc_model *m = rc_fixture_model(RC_DOWNSHIFT, sets, 2);
  rows t;
  rc_result r = run_traced(m, 2.0, &t);
  free(m);
  assert_int_equal(r.outcome, RC_OUTCOME_NEUTRAL);
  const double M = 0.5;
  int n = 0;
  for (long k = 1; k + 1 < t.n; k++) {
    const rc_trace_row *p = &t.r[k - 1], *c = &t.r[k];
    if (c->phase != RC_PHASE_RETURN) continue;
    double F_det = p->x < 2.5e-3 ? 240.0 * (0.005 + p->x) : 0.0;
    assert_close(c->v - p->v, (c->F - F_det) / M * dt, 1e-12);
    assert_close(c->x - p->x, c->v * dt, 1e-15);
    assert_close(c->w_tg, c->w_sl, 0.0); /* splines in mesh: the gear turns with the sleeve */
    n++;
  }
  assert_true(n > 300);
  assert_close(t.r[t.n - 1].x, 0.0, 0.0);
  double t_min = sqrt(2 * 8e-3 / (560.0 / M));
  assert_true(r.t_engage > t_min - dt);
  assert_true(r.t_engage < 1.1 * t_min);
  free(t.r);
}

/* a state that goes non-finite ends the run as NUMERIC, no crash */
static void test_numeric(void **state) {
  (void)state;
  rc_model *m = rc_fixture_model(RC_DOWNSHIFT, NULL, 0);
  m->J_eq = 0.0; /* impossible via parameters: forced here */
  rc_data *d = new_data();
  rc_inputs in = rc_inputs_nominal(m);
  assert_int_equal(rc_run(m, &in, d, NULL), RC_OUTCOME_NUMERIC);
  free(d);
  free(m);
}

/* every valid (current, target) pair, with that gear's ratio and inertia */
static void test_all_gear_pairs(void **state) {
  (void)state;
  const char *gears[] = {"1", "2", "3", "4", "5", "6", "7", "R"};
  const double ratio[] = {3.14, 2.23, 1.41, 1.00, 0.92, 0.76, 0.6, 4.04};
  int pairs = 0;
  for (int c = 0; c < 8; c++) {
    for (int t = 0; t < 8; t++) {
      bool c_odd = c % 2 == 0 && c < 7, t_odd = t % 2 == 0 && t < 7;
      if (c_odd == t_odd) continue;
      /* the clutch drag on the synchronized gear is k_cd w_cc |1 - i_t/i_c| i_t:
       * drive slowly enough that it stays at 5 N m, a third of the cone torque
       * (preselecting R at speed would need the cone to beat 60 N m) */
      double k_cd = 0.038081, slip = fabs(1.0 - ratio[t] / ratio[c]) * ratio[t];
      double w_cc_rpm = fmin(2000.0, 5.0 / (k_cd * slip) * 60.0 / (2 * pi));
      double w_sync_rpm = w_cc_rpm / ratio[c] * ratio[t];
      char s_cur[64], s_tg[64], s_oc[64], s_cc[64];
      snprintf(s_cc, sizeof s_cc, "scenario.w_cc=%.6f rpm", w_cc_rpm);
      snprintf(s_cur, sizeof s_cur, "scenario.current_gear=%s", gears[c]);
      snprintf(s_tg, sizeof s_tg, "scenario.target_gear=%s", gears[t]);
      snprintf(s_oc, sizeof s_oc, "scenario.w_oc=%.6f rpm", 0.85 * w_sync_rpm);
      const char *sets[] = {s_cur, s_tg, s_cc, s_oc};
      rc_model *m = rc_fixture_model(RC_THESIS, sets, 4);
      assert_close(m->i_tg, ratio[t], 0.0);
      assert_close(m->i_cg, ratio[c], 0.0);
      double J_gear = t_odd ? 0.0023 : 0.0009;
      assert_close(m->J_eq, J_gear + 0.105 / (ratio[t] * ratio[t]), 1e-15);
      rc_result r = run_z(m, -1.0);
      if (r.outcome != RC_OUTCOME_ENGAGED)
        print_error("%s -> %s: %s\n", gears[c], gears[t], rc_outcome_name(r.outcome));
      assert_int_equal(r.outcome, RC_OUTCOME_ENGAGED);
      free(m);
      pairs++;
    }
  }
  assert_int_equal(pairs, 32); /* 4 odd x 4 even, both ways */
}

/* one run is a pure function of (model, inputs) */
static void test_deterministic(void **state) {
  (void)state;
  const char *sets[] = {"controller.sigma_x=2e-6"};
  rc_model *m = rc_fixture_model(RC_DOWNSHIFT, sets, 1);
  rc_data *d1 = new_data(), *d2 = new_data();
  rc_inputs in = {.z = 1.7e-3, .seed = 42, .sample = 5};
  rc_run(m, &in, d1, NULL);
  rc_run(m, &in, d1, NULL); /* reuse of a dirty state */
  rc_run(m, &in, d2, NULL);
  assert_memory_equal(&d1->res, &d2->res, sizeof d1->res);
  in.sample = 6;
  rc_run(m, &in, d2, NULL);
  assert_true(d1->res.t_engage != d2->res.t_engage);
  free(d1);
  free(d2);
  free(m);
}

/* sync-free upshift: the command waits for the speed crossing */
static void test_sync_free(void **state) {
  (void)state;
  rc_result r = run_file(RC_SOURCE_DIR "/params/scenarios/upshift_2_3_sync_free.yaml", NULL, 0,
                         -2.0);
  assert_int_equal(r.outcome, RC_OUTCOME_ENGAGED);
  /* The trace is piecewise linear: in [0.15, 0.20] s w_oc falls 1994 -> 1904 rpm
   * (-1800 rpm/s), the slope over t_slope = 10 ms is exact there, and the speeds
   * cross at w_oc = w_cc i_tg/i_cg = 3000*1.41/2.23 = 1896.86 rpm (t = 0.2049 s).
   * The command is due once (w_oc - 1896.86)/1800 <= t_lead = 15 ms, i.e. at
   * w_oc = 1923.86 rpm, t = 0.15 + (1994 - 1923.86)/1800 = 0.188966 s, on the next
   * 10 us sample. (t_lead = 0: 0.2049 s; 2 t_lead: 0.1740 s.) */
  double w_x = 3000.0 * 1.41 / 2.23, t_due = 0.15 + (1994.0 - (w_x + 1800.0 * 0.015)) / 1800.0;
  assert_true(r.t_wait >= t_due - 1e-9 && r.t_wait < t_due + 1e-5 + 1e-9);
  assert_close(r.t_command, r.t_wait, 1e-12); /* t_cmd = 0 */
  assert_true(r.t_p2 < 0.02); /* thesis: main sync < 20 ms */
  rc_result c = run_file(RC_UPSHIFT, NULL, 0, -2.0);
  assert_true(r.E_f < 0.2 * c.E_f);
}

static int trace_rows;
static void count_rows(void *user, const rc_trace_row *row) {
  (void)user;
  assert_true(row->x >= 0.0);
  trace_rows++;
}

/* the trace sink sees every trace_every-th step and the final row */
static void test_trace(void **state) {
  (void)state;
  rc_model *m = rc_fixture_model(RC_DOWNSHIFT, NULL, 0);
  rc_data *d = new_data();
  rc_trace tr = {count_rows, NULL};
  rc_inputs in = rc_inputs_nominal(m);
  trace_rows = 0;
  rc_run(m, &in, d, &tr);
  assert_int_equal(trace_rows, 1 + (d->res.steps - 1) / m->trace_every + 1);
  free(d);
  free(m);
}

/* the trace columns of SPEC 6, in order, and a row formatted from the list */
static void test_trace_columns(void **state) {
  (void)state;
  assert_string_equal(RC_TRACE_CSV_NAMES, "t,phase,ctrl,I,p,F,x,v,w_sl,w_tg,T_cone,T_cd,N");
  assert_int_equal(RC_TRACE_COLUMN_COUNT, 13);
  assert_string_equal(rc_trace_column_names[RC_TRACE_COL_w_tg], "w_tg");
  rc_trace_row row = {.t = 0.5, .phase = RC_PHASE_P4, .ctrl = RC_CTRL_OVERRIDE, .I = 1.0,
                      .p = 8e5, .F = -2.5, .x = 4e-3, .v = 0.125, .w_sl = 100.0,
                      .w_tg = 99.5, .T_cone = 0.0, .T_cd = 0.25, .N = 3.0};
  const rc_trace_row *rc_trace_r_ = &row;
  char buf[256];
  snprintf(buf, sizeof buf, RC_TRACE_CSV_FORMAT, RC_TRACE_CSV_ARGS);
  assert_string_equal(buf, "0.5,P4,OVERRIDE,1,800000,-2.5,0.004,0.125,100,99.5,0,0.25,3");
}

/* t_max counts from the command, not from t = 0: commanded at t_cmd = 0.1 s
 * with t_max = 0.05 s (far shorter than a shift), the run ends 0.05 s after
 * the command, at 0.15 s, without engaging */
static void test_t_max_from_command(void **state) {
  (void)state;
  const char *sets[] = {"scenario.t_cmd=0.1", "solver.t_max=0.05"};
  rc_result r = run_file(RC_DOWNSHIFT, sets, RC_NSETS(sets), 2.0);
  assert_true(r.outcome != RC_OUTCOME_ENGAGED);
  assert_close(r.t_command, 0.1, 1e-9);
  assert_close(r.t_end - r.t_command, 0.05, 1e-9);
  assert_close(r.t_end, 0.15, 1e-9);
}

/* still in P4 when t_max passes: BLOCKOUT (SPEC 7), at t_cmd + t_max. The
 * nominal downshift at z = 2 mm reaches x_gear at tb4 and indexes for t_p4 >
 * 1 ms; with t_max 0.5 ms past tb4 the run ends in P4 */
static void test_t_max_in_p4_is_blockout(void **state) {
  (void)state;
  rc_result r0 = run_file(RC_DOWNSHIFT, NULL, 0, 2.0);
  assert_int_equal(r0.outcome, RC_OUTCOME_ENGAGED);
  assert_true(r0.t_p4 > 1e-3);
  double tb4 = r0.t_p1 + r0.t_p2 + r0.t_p3 + r0.t_fly; /* from the command */
  char t_max[64];
  snprintf(t_max, sizeof t_max, "solver.t_max=%.17g", tb4 + 0.5e-3);
  const char *sets[] = {t_max};
  rc_result r = run_file(RC_DOWNSHIFT, sets, RC_NSETS(sets), 2.0);
  assert_int_equal(r.outcome, RC_OUTCOME_BLOCKOUT);
  assert_close(r.t_end - r.t_command, tb4 + 0.5e-3, dt);
}

/* a trace without a row function writes nothing and changes nothing */
static void test_trace_without_function(void **state) {
  (void)state;
  rc_model *m = rc_fixture_model(RC_DOWNSHIFT, NULL, 0);
  rc_data *d = new_data();
  rc_inputs in = rc_inputs_nominal(m);
  rc_trace tr = {NULL, NULL};
  trace_rows = 0;
  assert_int_equal(rc_run(m, &in, d, &tr), RC_OUTCOME_ENGAGED);
  rc_result a = d->res;
  rc_run(m, &in, d, NULL);
  assert_int_equal(trace_rows, 0);
  assert_true(a.t_engage == d->res.t_engage && a.steps == d->res.steps);
  free(d);
  free(m);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_default_scenarios_engage),
      cmocka_unit_test(test_default_scenarios_p2),
      cmocka_unit_test(test_dt_convergence),
      cmocka_unit_test(test_sync_fail),
      cmocka_unit_test(test_blockout_and_override),
      cmocka_unit_test(test_early_unblock),
      cmocka_unit_test(test_desync_abort),
      cmocka_unit_test(test_neutral_command),
      cmocka_unit_test(test_numeric),
      cmocka_unit_test(test_all_gear_pairs),
      cmocka_unit_test(test_deterministic),
      cmocka_unit_test(test_sync_free),
      cmocka_unit_test(test_trace),
      cmocka_unit_test(test_trace_columns),
      cmocka_unit_test(test_t_max_from_command),
      cmocka_unit_test(test_t_max_in_p4_is_blockout),
      cmocka_unit_test(test_trace_without_function),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

/* test_sim.c - whole runs: outcomes, convergence, determinism, every gear pair. */
#include <stdio.h>
#include <string.h>

#include "core/rc_sim.h"
#include "util/rc_fixture.h"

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

/* the ring may pass before sync when T_I > T_c (Table 2: T_c/T_I = 0.62) */
static void test_early_unblock(void **state) {
  (void)state;
  const char *sets[] = {"synchronizer.enforce_blocking=false"};
  rc_result r = run_file(RC_DOWNSHIFT, sets, 1, 2.0);
  assert_int_equal(r.outcome, RC_OUTCOME_EARLY_UNBLOCK);
  assert_true(r.blocking_safety < 1.0);
}

/* fly_desync: the P3 relative speed survives FLY and the supervisor aborts */
static void test_desync_abort(void **state) {
  (void)state;
  const char *sets[] = {"synchronizer.fly_desync=true"};
  rc_result r = run_file(RC_DOWNSHIFT, sets, 1, 2.0);
  assert_int_equal(r.outcome, RC_OUTCOME_DESYNC_ABORT);
  const char *lax[] = {"synchronizer.fly_desync=true", "controller.delta_abort=1000"};
  r = run_file(RC_DOWNSHIFT, lax, 2, 2.0);
  assert_int_equal(r.outcome, RC_OUTCOME_ENGAGED);
}

/* command: neutral takes the engaged gear out */
static void test_neutral_command(void **state) {
  (void)state;
  const char *sets[] = {"scenario.command=neutral"};
  rc_model *m = rc_fixture_model(RC_DOWNSHIFT, sets, 1);
  rc_data *d = new_data();
  rc_inputs in = rc_inputs_nominal(m);
  assert_int_equal(rc_run(m, &in, d, NULL), RC_OUTCOME_NEUTRAL);
  assert_close(d->plant.x, 0.0, 0.0);
  assert_true(d->res.t_engage > 0.0 && d->res.t_engage < 0.2);
  free(d);
  free(m);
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
  /* crossing at 0.25 ln(900/397) = 0.204 s, commanded about t_lead before */
  assert_true(r.t_wait > 0.15 && r.t_wait < 0.204);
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

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_default_scenarios_engage),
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
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

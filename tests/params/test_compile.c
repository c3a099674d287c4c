/* test_compile.c - the compile step: SI copies of the table and the derived
 * constants of the model against hand-computed numbers. */
#include <math.h>
#include <string.h>

#include "core/rc_sim.h"
#include "params/rc_compile.h"
#include "params/rc_spread.h"
#include "util/rc_fixture.h"

static const double pi = 3.14159265358979323846;

/* rows marked SI arrive in SI: mm and deg rows converted, SI rows untouched */
static void test_si_copies(void **state) {
  (void)state;
  const char *sets[] = {"synchronizer.pitch=8.5", "synchronizer.clearance=0.25",
                        "controller.override.t_trig=3 ms", "synchronizer.x_ring=2.5 mm"};
  rc_model *m = rc_fixture_model(RC_THESIS, sets, RC_NSETS(sets));
  assert_true(m->pitch == 8.5e-3);
  assert_true(m->clearance == 0.25e-3);
  assert_true(m->t_trig == 3e-3);
  assert_true(m->x_ring == 2.5e-3);
  assert_true(m->dt == 1e-5);
  assert_int_equal(m->trace_every, 10);
  assert_int_equal(m->current_gear, RC_GEAR_3);
  assert_int_equal(m->target_gear, RC_GEAR_2);
  assert_true(m->enforce_blocking);
  assert_int_equal(m->mode, RC_MODE_SUPERVISOR);
  free(m);
}

/* angles in degrees: the detent and chamfer constants of 45 deg, the cone arm of 8 deg */
static void test_angles(void **state) {
  (void)state;
  rc_model *m = rc_fixture_model(RC_THESIS, NULL, 0);
  double s45 = sqrt(0.5);
  assert_close(m->tan_beta, 1.0, 1e-15);
  assert_close(m->c1, s45 - 0.08 * s45, 1e-15);
  assert_close(m->c2, s45 + 0.08 * s45, 1e-15);
  assert_close(m->index_k, 0.05 * (1 - 0.08) / (0.08 + 1), 1e-15);
  assert_close(m->btl_k, 3 * 80 * (0.08 + 1) / (1 + 0.08), 1e-12);
  assert_close(m->cone_arm, 0.041 / sin(8 * pi / 180), 1e-15);
  assert_close(m->z, 2e-3, 1e-18); /* scenario.z = 2 mm */
  free(m);
}

/* equivalent inertia (4.16): thesis 1/i^2 and kinematic i^2 reflections */
static void test_equivalent_inertia(void **state) {
  (void)state;
  rc_model *m = rc_fixture_model(RC_DOWNSHIFT, NULL, 0);
  assert_close(m->J_eq, 0.0009 + 0.105 / (2.23 * 2.23), 1e-15);
  assert_close(m->i_cg, 1.41, 0.0);
  assert_close(m->i_tg, 2.23, 0.0);
  free(m);
  const char *sets[] = {"gearbox.inertia_reflection=kinematic"};
  m = rc_fixture_model(RC_DOWNSHIFT, sets, 1);
  assert_close(m->J_eq, 0.0009 + 0.105 * 2.23 * 2.23, 1e-15);
  free(m);
  const char *up[] = {"gearbox.J_red.odd=0.2"};
  m = rc_fixture_model(RC_UPSHIFT, up, 1); /* target 3 on the odd shaft */
  assert_close(m->J_eq, 0.0023 + 0.2 / (1.41 * 1.41), 1e-15);
  free(m);
}

/* clutch drag coefficient: Liu simplified (4.33) and full (4.32) */
static void test_clutch_drag_coefficient(void **state) {
  (void)state;
  rc_model *m = rc_fixture_model(RC_THESIS, NULL, 0);
  double k = 8 * pi * 0.0315 * (0.106 * 0.106 - 0.0965 * 0.0965) * 0.10125 * 0.10125 / 4.1e-4;
  assert_close(m->k_cd, k, 1e-15);
  assert_close(m->k_cd, 0.038081, 1e-6);
  free(m);
  const char *full[] = {"clutch_drag.model=full"};
  m = rc_fixture_model(RC_THESIS, full, 1);
  double re = 0.106, r1 = 0.0965;
  assert_close(m->k_cd, 8 * pi * 0.0315 * (pow(re, 4) - pow(r1, 4)) / (2 * 4.1e-4), 1e-12);
  free(m);
  const char *none[] = {"clutch_drag.model=none"};
  m = rc_fixture_model(RC_THESIS, none, 1);
  assert_close(m->k_cd, 0.0, 0.0);
  free(m);
}

/* hydrodynamic cone constant K_CC 4 pi mu R^3 b with (4.9), (4.10) */
static void test_hydrodynamic_constant(void **state) {
  (void)state;
  rc_model *m = rc_fixture_model(RC_THESIS, NULL, 0);
  double b_i = 0.0695 - 3 * 1.5e-4 / 2, K_CC = 1 + (1 - 3) * 1.5e-4 / b_i;
  assert_close(K_CC, 0.995669, 1e-6);
  assert_close(m->hyd_k, K_CC * 4 * pi * 0.07221 * pow(0.041, 3) * 0.0695, 1e-15);
  free(m);
}

/* step counts: controller period and dead time rounded to whole plant steps */
static void test_step_counts(void **state) {
  (void)state;
  const char *sets[] = {"controller.ctrl_dt=1.04e-4", "actuator.t_dead=2.6e-5"};
  rc_model *m = rc_fixture_model(RC_THESIS, sets, RC_NSETS(sets));
  assert_int_equal(m->n_ctrl, 10);
  assert_close(m->ctrl_dt, 1e-4, 1e-18);
  assert_int_equal(m->n_dead, 3);
  free(m);
}

/* the dead time's limit is a validation error with file and line (test_params
 * test_step_rounding); the compile step only guards the delay line of a set that
 * skipped validation: 0.1 s of 1e-5 s steps is 10000 > RC_DEAD_MAX */
static void test_dead_time_guard(void **state) {
  (void)state;
  rc_param_set *set = calloc(1, sizeof *set);
  rc_model *m = calloc(1, sizeof *m);
  rc_diag diag = {{0}};
  assert_non_null(set);
  assert_non_null(m);
  assert_int_equal(rc_params_load(RC_THESIS, NULL, 0, set, &diag), RC_OK);
  set->p.t_dead = RC_DEAD_MAX * set->p.dt;
  assert_int_equal(rc_model_build(&set->p, m, &diag), RC_OK);
  assert_int_equal(m->n_dead, RC_DEAD_MAX);
  set->p.t_dead = 0.1;
  assert_int_not_equal(rc_params_validate(set, &diag), RC_OK);
  assert_int_equal(rc_model_build(&set->p, m, &diag), RC_ERR_INTERNAL);
  free(m);
  free(set);
}

/* timers in whole steps: multiples of the step count exactly (0.02 s is 2000
 * steps of 1e-5 s although 0.02/1e-5 is not 2000 in floating point); "at least"
 * times round up, the "longer than" t_block rounds down */
static void test_timer_steps(void **state) {
  (void)state;
  rc_model *m = rc_fixture_model(RC_DOWNSHIFT, NULL, 0);
  assert_int_equal(m->n_max, 100000);    /* t_max = 1 s */
  assert_int_equal(m->n_block, 10000);   /* t_block = 0.1 s */
  assert_int_equal(m->n_trig, 200);      /* t_trig = 2 ms */
  assert_int_equal(m->n_ramp, 2000);     /* t_ramp = 20 ms */
  assert_int_equal(m->n_request, 0);     /* t_cmd = 0 */
  free(m);
  const char *sets[] = {"solver.t_max=2.5e-5", "outcome.t_block=2.5e-5",
                        "controller.override.t_trig=2.4e-5", "scenario.t_cmd=0.223",
                        "controller.t_wait_max=0.002"};
  m = rc_fixture_model(RC_DOWNSHIFT, sets, RC_NSETS(sets));
  assert_int_equal(m->n_max, 3);
  assert_int_equal(m->n_block, 2);
  assert_int_equal(m->n_trig, 3);
  assert_int_equal(m->n_request, 22300);
  assert_int_equal(m->n_wait_end, 22500);
  free(m);
}


/* ---- oil temperature (SPEC 3.8) ---- */

/* the thesis set with overrides, loaded and validated; status, message in diag */
static rc_status load_oil(const char *const *sets, int n, rc_param_set *set, rc_diag *diag) {
  memset(set, 0, sizeof *set);
  return rc_params_load(RC_THESIS, sets, n, set, diag);
}

/* Walther's equation by hand, from the two reference points (defaults):
 *   Z(nu) = log10(log10(nu + 0.7)), x(T) = log10(T + 273.15)
 *   Z(35) = log10(log10(35.7)) = log10(1.552668216) = 0.191078663
 *   Z(7)  = log10(log10(7.7))  = log10(0.886490725) = -0.052325804
 *   x(40) = log10(313.15) = 2.495752416, x(100) = log10(373.15) = 2.571883446
 *   B = (Z(35) - Z(7)) / (x(100) - x(40)) = 0.243404467 / 0.076131030 = 3.197178167
 *   A = Z(35) + B x(40) = 0.191078663 + 7.979365134 = 8.170443797
 *   20 degC: x = 2.467089899, A - B x = 0.282717838, 10^ = 1.917422583,
 *            nu = 10^1.917422583 - 0.7 = 81.984210 mm^2/s
 *   80 degC: A - B x = 0.024164239, nu = 10^1.057217246 - 0.7 = 10.708203
 *  120 degC: A - B x = -0.124821288, nu = 10^0.750202854 - 0.7 = 4.926040
 * relative density r(T) = 1 - 6.5e-4 (T - 15): r(20) = 0.99675, r(40) = 0.98375,
 * r(80) = 0.95775; s(20) = 81.984210*0.99675 / (35*0.98375) = 2.37336 */
static double walther_hand(double nu40, double nu100, double T) {
  double z40 = log10(log10(nu40 + 0.7)), z100 = log10(log10(nu100 + 0.7));
  double x40 = log10(40 + 273.15), x100 = log10(100 + 273.15);
  double B = (z40 - z100) / (x100 - x40), A = z40 + B * x40;
  return pow(10, pow(10, A - B * log10(T + 273.15))) - 0.7;
}

/* the law against SPEC 3.8's check values and the formula by hand */
static void test_oil_law(void **state) {
  (void)state;
  rc_param_set *set = calloc(1, sizeof *set);
  rc_diag diag = {{0}};
  assert_non_null(set);
  assert_int_equal(load_oil(NULL, 0, set, &diag), RC_OK);
  const rc_params *p = &set->p;
  assert_false(p->T_oil.has); /* default none */
  assert_true(p->T_ref == 40 && p->nu40 == 35 && p->nu100 == 7 && p->alpha_rho == 6.5e-4);
  /* the reference points themselves */
  assert_close(rc_oil_nu(p, 40), 35.0, 1e-12);
  assert_close(rc_oil_nu(p, 100), 7.0, 1e-12);
  /* SPEC 3.8 check values, to the digits given */
  assert_close(rc_oil_nu(p, 20), 81.98, 0.005);
  assert_close(rc_oil_nu(p, 80), 10.708, 0.0005);
  assert_close(rc_oil_nu(p, 120), 4.926, 0.0005);
  assert_close(rc_oil_factor(p, 20), 2.3734, 0.00005);
  assert_close(rc_oil_factor(p, 80), 0.29786, 0.000005);
  /* the hand computation above, to its printed digits */
  assert_close(rc_oil_nu(p, 20), 81.984210, 1e-6);
  assert_close(rc_oil_nu(p, 80), 10.708203, 1e-6);
  assert_close(rc_oil_nu(p, 120), 4.926040, 1e-6);
  assert_close(rc_oil_factor(p, 20), 81.984210 * 0.99675 / (35 * 0.98375), 1e-6);
  /* the formula written out, over the whole range and for another oil */
  for (double T = -40; T <= 150; T += 9.5) {
    assert_close(rc_oil_nu(p, T), walther_hand(35, 7, T), 1e-12 * walther_hand(35, 7, T));
    double r = (1 - 6.5e-4 * (T - 15)) / (1 - 6.5e-4 * (40 - 15));
    assert_close(rc_oil_factor(p, T), walther_hand(35, 7, T) / 35 * r,
                 1e-12 * rc_oil_factor(p, T));
  }
  /* colder is thicker: s falls strictly with T */
  for (double T = -40; T < 150; T += 1) assert_true(rc_oil_factor(p, T + 1) < rc_oil_factor(p, T));
  const char *other[] = {"oil.nu40=68", "oil.nu100=9.5", "oil.alpha_rho=7e-4", "oil.T_ref=60"};
  assert_int_equal(load_oil(other, RC_NSETS(other), set, &diag), RC_OK);
  assert_close(rc_oil_nu(p, 0), walther_hand(68, 9.5, 0), 1e-12 * walther_hand(68, 9.5, 0));
  double s0 = walther_hand(68, 9.5, 0) * (1 - 7e-4 * (0 - 15)) /
              (walther_hand(68, 9.5, 60) * (1 - 7e-4 * (60 - 15)));
  assert_close(rc_oil_factor(p, 0), s0, 1e-12 * s0);
  free(set);
}

/* s(T_ref) is exactly 1, whatever T_ref, so a run at T_ref is the run without T_oil */
static void test_oil_at_t_ref_is_identity(void **state) {
  (void)state;
  rc_param_set *set = calloc(1, sizeof *set);
  rc_diag diag = {{0}};
  assert_non_null(set);
  static const double refs[] = {40, 63.7, -12.25, 149.9};
  for (size_t i = 0; i < sizeof refs / sizeof refs[0]; i++) {
    char ref[64];
    snprintf(ref, sizeof ref, "oil.T_ref=%.17g", refs[i]);
    const char *sets[] = {ref};
    assert_int_equal(load_oil(sets, 1, set, &diag), RC_OK);
    assert_true(rc_oil_factor(&set->p, refs[i]) == 1.0);
  }
  free(set);
  /* the model and a whole run, bit for bit: none, T_ref in degC, T_ref in K */
  const char *at_ref[] = {"scenario.T_oil=40"};
  const char *at_ref_k[] = {"scenario.T_oil=313.15 K"};
  const char *moved[] = {"oil.T_ref=55.5", "scenario.T_oil=55.5 degC"};
  const char *files[] = {RC_DOWNSHIFT, RC_UPSHIFT};
  for (int f = 0; f < 2; f++) {
    rc_model *m0 = rc_fixture_model(files[f], NULL, 0);
    rc_model *ms[3] = {rc_fixture_model(files[f], at_ref, 1),
                       rc_fixture_model(files[f], at_ref_k, 1),
                       rc_fixture_model(files[f], moved, 2)};
    rc_data *d0 = calloc(1, sizeof *d0), *d1 = calloc(1, sizeof *d1);
    assert_non_null(d0);
    assert_non_null(d1);
    rc_inputs in = rc_inputs_nominal(m0);
    rc_outcome o0 = rc_run(m0, &in, d0, NULL);
    assert_int_equal(o0, RC_OUTCOME_ENGAGED);
    for (int k = 0; k < 3; k++) {
      assert_memory_equal(m0, ms[k], sizeof *m0);
      memset(d1, 0, sizeof *d1);
      assert_int_equal(rc_run(ms[k], &in, d1, NULL), o0);
      assert_memory_equal(&d0->res, &d1->res, sizeof d0->res);
      assert_int_equal(d0->step, d1->step);
      free(ms[k]);
    }
    free(d0);
    free(d1);
    free(m0);
  }
}

/* the factor reaches both viscosities and nothing else */
static void test_oil_scales_viscosities(void **state) {
  (void)state;
  rc_param_set *set = calloc(1, sizeof *set);
  rc_diag diag = {{0}};
  assert_non_null(set);
  assert_int_equal(load_oil(NULL, 0, set, &diag), RC_OK);
  double s20 = rc_oil_factor(&set->p, 20);
  free(set);
  rc_model *m0 = rc_fixture_model(RC_THESIS, NULL, 0);
  const char *cold[] = {"scenario.T_oil=20"};
  rc_model *m = rc_fixture_model(RC_THESIS, cold, 1);
  assert_close(m->k_cd, m0->k_cd * s20, 1e-15 * m->k_cd);
  assert_close(m->hyd_k, m0->hyd_k * s20, 1e-15 * m->hyd_k);
  assert_close(m->stribeck_k, m0->stribeck_k * s20, 1e-15 * m->stribeck_k);
  /* by hand: Liu's coefficient with mu_cd*s(20) */
  double k = 8 * pi * 0.0315 * 2.37336 * (0.106 * 0.106 - 0.0965 * 0.0965) * 0.10125 * 0.10125 /
             4.1e-4;
  assert_close(m->k_cd, k, 1e-5 * k);
  /* everything else as without T_oil */
  rc_model copy = *m;
  copy.k_cd = m0->k_cd;
  copy.hyd_k = m0->hyd_k;
  copy.stribeck_k = m0->stribeck_k;
  assert_memory_equal(&copy, m0, sizeof copy);
  free(m);
  free(m0);
  /* the full drag model is scaled the same way */
  const char *full0[] = {"clutch_drag.model=full"};
  const char *full[] = {"clutch_drag.model=full", "scenario.T_oil=80"};
  m0 = rc_fixture_model(RC_THESIS, full0, 1);
  m = rc_fixture_model(RC_THESIS, full, 2);
  assert_close(m->k_cd, m0->k_cd * 0.297862598, 1e-8 * m->k_cd);
  free(m);
  free(m0);
}

/* validity: -40..150 degC, nu40 > nu100 > 2, nu >= 2 at T_oil and T_ref; units */
static void test_oil_validation(void **state) {
  (void)state;
  rc_param_set *set = calloc(1, sizeof *set);
  rc_diag diag = {{0}};
  assert_non_null(set);
  static const struct {
    const char *sets[3];
    rc_status st;
    const char *msg;
  } cases[] = {
      {{"scenario.T_oil=-41"}, RC_ERR_RANGE, "scenario.T_oil: -41 degC is out of range"},
      {{"scenario.T_oil=150.5"}, RC_ERR_RANGE, "scenario.T_oil: 150.5 degC is out of range"},
      {{"scenario.T_oil=500 K"}, RC_ERR_RANGE, "226.85 degC is out of range; expected <= 150"},
      {{"scenario.T_oil=40 deg"}, RC_ERR_UNIT, "\"deg\" is an angle, not a temperature"},
      {{"scenario.T_oil=warm"}, RC_ERR_VALUE, "with unit one of degC, \xc2\xb0" "C, K, or none"},
      {{"oil.T_ref=-50"}, RC_ERR_RANGE, "oil.T_ref: -50 degC is out of range"},
      {{"oil.nu100=2"}, RC_ERR_RANGE, "oil.nu100: 2 mm^2/s is out of range; expected > 2"},
      {{"oil.nu100=40"}, RC_ERR_RANGE, "nu100 = 40 mm^2/s is not less than nu40 = 35"},
      {{"oil.nu40=7"}, RC_ERR_RANGE, "oil.nu40: nu40 = 7 mm^2/s is not greater than nu100"},
      {{"oil.alpha_rho=0.01"}, RC_ERR_RANGE, "oil.alpha_rho: 0.01 1/K is out of range"},
      /* a thin oil: nu(150) = 0.98 mm^2/s with nu100 = 2.5, outside Walther's validity */
      {{"oil.nu100=2.5", "scenario.T_oil=150"}, RC_ERR_RANGE,
       "scenario.T_oil: Walther's equation gives nu = 0.981669 mm^2/s at T_oil = 150 degC"},
      {{"oil.nu100=2.5", "oil.T_ref=150", "scenario.T_oil=20"}, RC_ERR_RANGE,
       "scenario.T_oil: Walther's equation gives nu = 0.981669 mm^2/s at oil.T_ref (--set"},
  };
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    int n = 0;
    while (n < 3 && cases[i].sets[n]) n++;
    rc_status st = load_oil(cases[i].sets, n, set, &diag);
    if (st != cases[i].st || !strstr(diag.msg, cases[i].msg))
      print_error("case %zu: %d \"%s\"; wanted %d with \"%s\"\n", i, st, diag.msg, cases[i].st,
                  cases[i].msg);
    assert_int_equal(st, cases[i].st);
    assert_non_null(strstr(diag.msg, cases[i].msg));
  }
  /* the same thin oil is fine while T_oil is none (the law is not used), and at
   * the ends of the range with the default oil */
  const char *thin[] = {"oil.nu100=2.5"};
  assert_int_equal(load_oil(thin, 1, set, &diag), RC_OK);
  const char *ends[][1] = {{"scenario.T_oil=-40"}, {"scenario.T_oil=150"}, {"scenario.T_oil=none"}};
  for (int i = 0; i < 3; i++) assert_int_equal(load_oil(ends[i], 1, set, &diag), RC_OK);
  assert_false(set->p.T_oil.has);
  const char *unit[] = {"scenario.T_oil=353.15 K"};
  assert_int_equal(load_oil(unit, 1, set, &diag), RC_OK);
  assert_true(set->p.T_oil.has);
  assert_close(set->p.T_oil.v, 80.0, 1e-12);
  free(set);
}

/* ---- the per-sample build over an earlier model (rc_model_rebuild) ---- */

/* every shipped parameter file that is a whole set */
static const char *const shipped[] = {
    "thesis.yaml",
    "scenarios/downshift_3_2_blockout_cold.yaml",
    "scenarios/downshift_3_2_blockout_tune.yaml",
    "scenarios/downshift_3_2_cold_sweep.yaml",
    "scenarios/downshift_3_2_front.yaml",
    "scenarios/downshift_3_2_single_pi.yaml",
    "scenarios/downshift_3_2_supervisor.yaml",
    "scenarios/downshift_3_2_sweep.yaml",
    "scenarios/downshift_3_2_tune.yaml",
    "scenarios/upshift_2_3_single_pi.yaml",
    "scenarios/upshift_2_3_supervisor.yaml",
    "scenarios/upshift_2_3_sweep.yaml",
    "scenarios/upshift_2_3_sync_free.yaml",
    "scenarios/upshift_2_3_tune.yaml",
    "scenarios/wltc_cold_start_cycle.yaml",
    "scenarios/rare/downshift_3_2_ppm.yaml",
    "scenarios/rare/downshift_3_2_rare.yaml",
    "scenarios/rare/downshift_3_2_rare_tune.yaml",
};

/* one spread of each kind on keys of every sort: SI rows in mm, deg and rpm,
 * rows only derived constants read, a map element, a signal, an optional real */
static const struct {
  const char *key, *dist;
} spreads[] = {
    {"scenario.z", "uniform(-4, 4)"},
    {"synchronizer.beta", "truncnormal(45, 3, 40, 50)"},
    {"synchronizer.alpha_c", "normal(8, 0.2)"},
    {"synchronizer.theta", "\xc2\xb1" "10%"},
    {"synchronizer.k_spring", "lognormal(80, 1.05)"},
    {"synchronizer.mu_solid", "truncnormal(0.09, 0.005, 0.08, 0.1)"},
    {"synchronizer.x_ring", "uniform(2.4 mm, 2.6 mm)"},
    {"clutch_drag.mu_cd", "\xc2\xb1" "20%"},
    {"clutch_drag.h_cd", "\xc2\xb1" "10%"},
    {"gearbox.J_red", "normal(0.105, 0.003)"},
    {"gearbox.J_gear", "normal(0.0009, 0.00003)"},
    {"scenario.w_cc", "uniform(1900 rpm, 2100 rpm)"},
    {"scenario.w_oc", "uniform(1350 rpm, 1450 rpm)"},
    {"scenario.T_oil", "uniform(-10, 90)"},
    {"actuator.tau_p", "uniform(0, 0.01)"},
    {"controller.presync.Kp", "\xc2\xb1" "30%"},
    {"scenario.t_cmd", "uniform(0, 0.02)"},
};
#define N_SPREADS ((int)(sizeof spreads / sizeof spreads[0]))

/* a sample k of the sequence: every spread at a point of its own, and every
 * few samples a change of shape the spreads cannot make (a w_oc trace of k
 * points, a shorter valve table, no oil temperature, another drag law or
 * reflection, a dead time the compile refuses) */
static void sample_set(const rc_params *nominal, const rc_spread *sp, int k, rc_params *p) {
  *p = *nominal;
  for (int j = 0; j < N_SPREADS; j++) {
    if ((k + j) % 3 == 0) continue; /* some keys stay nominal */
    double u = fmod(0.5 + 0.618033988749895 * (k + 1) * (j + 1), 1.0);
    rc_spread_apply(&sp[j], p, rc_spread_quantile(&sp[j], u));
  }
  if (k % 4 == 1) {
    p->w_oc.n = 2 + k % 5;
    for (int i = 0; i < p->w_oc.n; i++) {
      p->w_oc.t[i] = 0.01 * i;
      p->w_oc.v[i] = 140.0 + i + 0.1 * k;
    }
  }
  if (k % 5 == 2) p->table_I.n = p->table_p.n = 5;
  if (k % 6 == 3) p->T_oil.has = false;
  if (k % 7 == 4) p->drag_model = (rc_drag_model)((p->drag_model + 1 + k % 2) % RC_DRAG_COUNT_);
  if (k % 8 == 5)
    p->inertia_reflection = p->inertia_reflection == RC_REFLECT_KINEMATIC
                                ? RC_REFLECT_THESIS
                                : RC_REFLECT_KINEMATIC;
  if (k == 17) p->t_dead = 1e3 * p->dt * RC_DEAD_MAX; /* refused: RC_ERR_INTERNAL */
}

/* a model rebuilt sample after sample over the last one is, byte for byte,
 * what a full compile of the same set writes: every shipped file, one spread of
 * each kind, shapes that grow and shrink, a refused set in the middle; from
 * the file's own base and from another file's */
static void test_rebuild_is_full_build(void **state) {
  (void)state;
  rc_param_set *set = malloc(sizeof *set), *other = malloc(sizeof *other);
  rc_params *p = malloc(sizeof *p);
  rc_model_base *base = malloc(sizeof *base), *far = malloc(sizeof *far);
  rc_model *m = malloc(sizeof *m), *m2 = malloc(sizeof *m2), *full = malloc(sizeof *full);
  assert_true(set && other && p && base && far && m && m2 && full);
  rc_diag diag = {{0}};
  assert_int_equal(rc_params_load(RC_THESIS, NULL, 0, other, &diag), RC_OK);
  assert_int_equal(rc_model_base_init(far, &other->p, &diag), RC_OK);
  int compared = 0, refused = 0;
  for (size_t f = 0; f < sizeof shipped / sizeof shipped[0]; f++) {
    char path[512];
    snprintf(path, sizeof path, "%s/params/%s", RC_SOURCE_DIR, shipped[f]);
    rc_status st = rc_params_load(path, NULL, 0, set, &diag);
    if (st != RC_OK) print_error("%s: %s\n", path, diag.msg);
    assert_int_equal(st, RC_OK);
    rc_spread sp[N_SPREADS];
    for (int j = 0; j < N_SPREADS; j++) {
      int id = rc_param_find(spreads[j].key);
      if (id < 0) print_error("no key %s\n", spreads[j].key);
      assert_true(id >= 0);
      char err[256];
      const rc_param_info *info = &rc_param_infos[id];
      memset(&sp[j], 0, sizeof sp[j]);
      sp[j].id = (rc_param_id)id;
      sp[j].element = !strcmp(spreads[j].key, "gearbox.J_gear") ? RC_GEAR_2
                      : !strcmp(spreads[j].key, "gearbox.J_red") ? RC_SHAFT_EVEN
                                                                  : 0;
      double nominal = rc_param_get(&set->p, sp[j].id, sp[j].element);
      if (!isfinite(nominal)) nominal = 40.0; /* T_oil none */
      rc_status ps = rc_spread_parse(spreads[j].dist, info, nominal, &sp[j], err, sizeof err);
      if (ps != RC_OK) print_error("%s %s: %s\n", shipped[f], spreads[j].key, err);
      assert_int_equal(ps, RC_OK);
    }
    assert_int_equal(rc_model_base_init(base, &set->p, &diag), RC_OK);
    /* the lanes' models start as full builds of another set */
    assert_int_equal(rc_model_build(&other->p, m, &diag), RC_OK);
    memcpy(m2, &far->m, sizeof *m2);
    double z_first = NAN;
    for (int k = 0; k < 24; k++) {
      sample_set(&set->p, sp, k, p);
      rc_diag d1, d2, d3;
      rc_status s_full = rc_model_build(p, full, &d1);
      assert_int_equal(rc_model_rebuild(base, p, m, &d2), s_full);
      assert_int_equal(rc_model_rebuild(far, p, m2, &d3), s_full);
      if (s_full != RC_OK) {
        refused++;
        continue;
      }
      assert_memory_equal(m, full, sizeof *m);
      assert_memory_equal(m2, full, sizeof *m2);
      compared++;
      if (k == 0) z_first = m->z;
      if (k == 1) assert_true(m->z != z_first); /* the samples do differ */
    }
  }
  assert_int_equal(refused, (int)(sizeof shipped / sizeof shipped[0]));
  assert_int_equal(compared, 23 * (int)(sizeof shipped / sizeof shipped[0]));
  free(set), free(other), free(p), free(base), free(far), free(m), free(m2), free(full);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_si_copies),
      cmocka_unit_test(test_angles),
      cmocka_unit_test(test_equivalent_inertia),
      cmocka_unit_test(test_clutch_drag_coefficient),
      cmocka_unit_test(test_hydrodynamic_constant),
      cmocka_unit_test(test_step_counts),
      cmocka_unit_test(test_dead_time_guard),
      cmocka_unit_test(test_timer_steps),
      cmocka_unit_test(test_oil_law),
      cmocka_unit_test(test_oil_at_t_ref_is_identity),
      cmocka_unit_test(test_oil_scales_viscosities),
      cmocka_unit_test(test_oil_validation),
      cmocka_unit_test(test_rebuild_is_full_build),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

/* test_lanes_contact.c - the contact kernels (P1, P3, P4) and the free fly
 * (FLY) leave a lane in the
 * scalar core's state, bit for bit, after every kernel run: controller (the
 * measured slip, the speed filter, the PI), actuator, plant and records, on
 * 4 and 8 lanes a vector. */
#include <string.h>

#include "core/rc_lanes.h"
#include "core/rc_lanes_kernels.h"
#include "util/rc_fixture.h"

typedef bool rc_enter_fn(const rc_model *m, const rc_data *d, rc_lane_group *g, int j);

/* a and b hold the same bits in the fields a kernel run writes back */
static bool same_state(const rc_data *a, const rc_data *b) {
#define RC_SAME_(f) (memcmp(&a->f, &b->f, sizeof a->f) == 0)
  return a->step == b->step && RC_SAME_(ctrl.dw_m) && RC_SAME_(ctrl.dw_prev) &&
         RC_SAME_(ctrl.v_est) && RC_SAME_(ctrl.x_m) && RC_SAME_(ctrl.x_m_prev) &&
         RC_SAME_(ctrl.pi.Iacc) && RC_SAME_(ctrl.I) && RC_SAME_(ctrl.n_samples) && RC_SAME_(I) &&
         RC_SAME_(F) && RC_SAME_(act.p) && RC_SAME_(act.p_last) && RC_SAME_(act.I_last) &&
         RC_SAME_(plant.x) && RC_SAME_(plant.v) && RC_SAME_(plant.w_tg) && RC_SAME_(plant.q) &&
         RC_SAME_(plant.N) && RC_SAME_(plant.T_cone) && RC_SAME_(plant.T_cd) &&
         RC_SAME_(plant.t_event) && RC_SAME_(res.F_peak) && RC_SAME_(res.E_f) &&
         RC_SAME_(res.P_f_peak) && RC_SAME_(res.t_stall) && RC_SAME_(res.index_margin_min) &&
         RC_SAME_(res.dw_peak_p4);
#undef RC_SAME_
}

/* one sample of m at alignment z: where the lane is in `phase` and `enter`
 * admits it, a run of `run` on ng groups (one lane in slot 0 of each, copies
 * of the lane), each copy against the scalar steps of the same count; the
 * kernel runs taken (and in *sampled those whose lane took a controller
 * sample) */
static int check_runs(const rc_model *m, double z, rc_phase phase, rc_enter_fn *enter,
                      rc_kernel_run_fn *run, int ng, int *sampled) {
  rc_data *d = calloc(3, sizeof *d), *ref = d + 2;
  rc_lane_group *g = calloc(2, sizeof *g);
  assert_non_null(d);
  assert_non_null(g);
  const rc_inputs in = {.z = z, .seed = 1, .sample = 0};
  rc_sim_reset(m, &in, d);
  int runs = 0;
  for (long guard = 0; guard < m->n_max + 10; guard++) {
    if (d->plant.phase == phase) {
      memset(g, 0, 2 * sizeof *g);
      bool ok = true;
      for (int i = 0; i < ng && ok; i++) {
        if (i > 0) d[i] = d[0];
        ok = enter(m, &d[i], &g[i], 0);
      }
      if (ok) {
        rc_lane_group *gs[2] = {&g[0], &g[1]};
        const unsigned act[2] = {1u, 1u};
        unsigned out[2] = {0, 0};
        *ref = d[0];
        const long n_samples0 = d->ctrl.n_samples;
        run(gs, act, out, ng);
        for (int i = 0; i < ng; i++) {
          assert_int_equal(out[i], 1u); /* the lane cannot take its next step */
          rc_group_leave(m, &d[i], &g[i], 0);
        }
        const long n = d->step - ref->step;
        for (long k = 0; k < n; k++) assert_int_equal(rc_sim_step(m, ref, NULL), RC_OUTCOME_NONE);
        for (int i = 0; i < ng; i++) {
          if (!same_state(&d[i], ref)) {
            print_error("z %g phase %d run %d (copy %d of %d): state differs after %ld steps\n",
                        z, (int)phase, runs, i, ng, n);
            fail();
          }
        }
        runs++;
        *sampled += d->ctrl.n_samples > n_samples0;
      }
    }
    if (rc_sim_step(m, d, NULL) != RC_OUTCOME_NONE) break;
  }
  free(d);
  free(g);
  return runs;
}

/* every contact kernel and FLY on the default downshift, a controller slower
 * than the plant (10 steps a sample: runs without a sample) and a w_cc table
 * (P1's and FLY's time-varying w_sl), 4 lanes a vector and 8 where the CPU
 * has them */
static void test_contact_state_equals_scalar(void **state) {
  (void)state;
  static const char *const sets[][1] = {{NULL}, {"controller.ctrl_dt=1e-4"},
      {"scenario.w_cc={t: [0, 0.05, 0.1, 0.3], v: [2000 rpm, 2050 rpm, 1980 rpm, 2010 rpm]}"}};
  const rc_phase phases[4] = {RC_PHASE_P1, RC_PHASE_P3, RC_PHASE_P4, RC_PHASE_FLY};
  rc_enter_fn *const enter[4] = {rc_group_enter_p1, rc_group_enter_p3, rc_group_enter_p4,
                                 rc_group_enter_fly};
  rc_kernel_run_fn *const run4[4] = {rc_kernel_p1_run, rc_kernel_p3_run, rc_kernel_p4_run,
                                     rc_kernel_fly_run};
  rc_kernel_run_fn *const run8[4] = {rc_kernel8_p1_run, rc_kernel8_p3_run, rc_kernel8_p4_run,
                                     rc_kernel8_fly_run};
  if (!rc_lanes_vectorized()) skip();
  for (int c = 0; c < 3; c++) {
    rc_model *m = rc_fixture_model(RC_DOWNSHIFT, sets[c], sets[c][0] ? 1 : 0);
    for (int k = 0; k < 4; k++) {
      int runs = 0, sampled = 0;
      for (int iz = 0; iz < 4; iz++) {
        const double z = m->pitch * (-0.5 + (iz + 0.5) / 4.0);
        runs += check_runs(m, z, phases[k], enter[k], run4[k], 1, &sampled);
        if (rc_lanes8_cpu()) runs += check_runs(m, z, phases[k], enter[k], run8[k], 2, &sampled);
      }
      /* each kernel ran, and took samples (the measured slip written back);
       * P3 and P4 take no w_cc table */
      if (c == 2 && (k == 1 || k == 2)) {
        assert_int_equal(runs, 0);
      } else if (runs < 4 || sampled < 4) {
        print_error("case %d kernel %d: %d runs, %d with a sample\n", c, k, runs, sampled);
        fail();
      }
    }
    free(m);
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_contact_state_equals_scalar),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

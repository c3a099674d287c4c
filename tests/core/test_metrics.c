/* test_metrics.c - the metrics stage on hand-made step events: phase times,
 * first-only records, friction work and the stall clock. */
#include <string.h>

#include "core/rc_metrics.h"
#include "core/rc_sim.h"
#include "util/rc_test.h"

/* a model with only what the metrics read: dt and t_block in binary-exact steps */
static rc_model hand_model(void) {
  rc_model m;
  memset(&m, 0, sizeof m);
  m.dt = 0.25;     /* [s] */
  m.t_block = 1.0; /* [s] */
  m.n_block = 4;   /* t_block/dt [steps] */
  m.t_cmd = 0.5;   /* [s] */
  return m;
}

static rc_outcome feed(const rc_model *m, rc_metrics *mx, rc_result *r, double t,
                       const rc_plant_events *ev) {
  rc_metrics_input in = {.t = t, .F = 0.0, .ctrl = RC_CTRL_INDEX, .plant = ev};
  return rc_metrics_step(m, mx, r, &in);
}

/* a reset run: the sums and peaks at 0, every other metric undefined (NaN),
 * named one by one (SPEC 6: NaN where undefined) */
static void test_reset(void **state) {
  (void)state;
  rc_metrics mx;
  rc_result r;
  memset(&r, 0x55, sizeof r);
  rc_metrics_reset(&mx, &r, -0.002);
  static const char *const zero[] = {"t_p1",    "t_p2",   "t_p3",       "t_fly",
                                     "t_p4",    "t_stall", "t_override", "F_peak",
                                     "dw_peak_p4", "E_f", "P_f_peak"};
  int n_zero = 0;
#define CHECK_(field, unit, text)                                               \
  do {                                                                          \
    bool is_zero = false;                                                       \
    for (size_t k = 0; k < sizeof zero / sizeof zero[0]; k++)                   \
      if (strcmp(zero[k], #field) == 0) is_zero = true;                         \
    if (is_zero) assert_true(r.field == 0.0);                                   \
    else assert_true(isnan(r.field));                                           \
    n_zero += is_zero;                                                          \
  } while (0);
  RC_RESULT_METRICS(CHECK_)
#undef CHECK_
  assert_int_equal(n_zero, 11);
  assert_int_equal(r.outcome, RC_OUTCOME_NONE);
  assert_true(isnan(r.t_command) && isnan(r.t_end));
  assert_true(r.z == -0.002);
  assert_int_equal(r.steps, 0);
  assert_int_equal(r.n_stall_max, 0);
}

/* phase times count from the command; each switch closes the phase left */
static void test_phase_times(void **state) {
  (void)state;
  rc_model m = hand_model();
  rc_metrics mx;
  rc_result r;
  rc_metrics_reset(&mx, &r, 0.0);
  assert_true(isnan(r.t_engage) && isnan(r.v_ring) && r.t_stall == 0.0);
  rc_plant_events ev = {0};
  feed(&m, &mx, &r, 0.0, &ev); /* before the command: not counted */
  rc_metrics_input cmd = {.t = 0.75, .command = true, .F = -30.0};
  rc_metrics_step(&m, &mx, &r, &cmd);
  assert_close(r.t_command, 0.75, 0.0);
  assert_close(r.t_wait, 0.25, 0.0);
  assert_close(r.F_peak, 30.0, 0.0);
  ev = (rc_plant_events){.n_switch = 2, .from = {RC_PHASE_NEUTRAL, RC_PHASE_P1},
                         .t_switch = {1.0, 1.5}};
  feed(&m, &mx, &r, 1.25, &ev);
  ev = (rc_plant_events){.n_switch = 1, .from = {RC_PHASE_P2}, .t_switch = {2.5}};
  feed(&m, &mx, &r, 2.25, &ev);
  rc_margin_end e = {.n_engage = 10, .n_max = 40, .n_block = 4};
  rc_metrics_finish(&mx, &r, RC_PHASE_P3, RC_OUTCOME_ENGAGED, 3.0, 12, &e);
  assert_close(r.margin, 30.0 / 40.0, 0.0); /* no stall: the time term */
  assert_close(r.t_p1, 0.25 + 0.5, 0.0);
  assert_close(r.t_p2, 1.0, 0.0);
  assert_close(r.t_p3, 0.5, 0.0);
  assert_close(r.t_engage, 3.0 - 0.75, 0.0);
  assert_int_equal(r.steps, 12);
  assert_close(r.t_override, 0.0, 0.0); /* never in OVERRIDE */
}

/* blocking safety: the first record only; index margin: first and minimum over
 * the non-stalled contact steps; friction: trapezoid in |T dw| */
static void test_records(void **state) {
  (void)state;
  rc_model m = hand_model();
  rc_metrics mx;
  rc_result r;
  rc_metrics_reset(&mx, &r, 0.0);
  rc_plant_events ev = {.blocking = true, .T_c = 3.0, .T_I = 5.0,
                        .fric = true, .fric_T = 2.0, .fric_dw0 = -3.0, .fric_dw1 = 1.0,
                        .fric_h = 0.5};
  feed(&m, &mx, &r, 0.0, &ev);
  ev.T_c = 2.0; /* a later step: not recorded */
  feed(&m, &mx, &r, 0.25, &ev);
  assert_close(r.blocking_safety, 0.6, 0.0);
  assert_close(r.E_f, 2 * 0.5 * (6.0 + 2.0) * 0.5, 1e-15);
  assert_close(r.P_f_peak, 6.0, 0.0);
  double margins[] = {3.0, 2.0, 0.5, 2.5};
  bool stalled[] = {false, false, true, false};
  for (int i = 0; i < 4; i++) {
    ev = (rc_plant_events){.p4_contact = true, .margin = true, .index_margin = margins[i],
                           .stalled = stalled[i]};
    feed(&m, &mx, &r, 1.0 + 0.25 * i, &ev);
  }
  assert_close(r.index_margin, 3.0, 0.0);
  assert_close(r.index_margin_min, 2.0, 0.0); /* 0.5 was a stalled step */
  assert_close(r.t_stall, 0.25, 0.0);
}

/* a stalled onset step gives index_margin but not the minimum (the minimum is
 * over the non-stalled contact steps only); a contact that only stalls has none */
static void test_margin_stalled_onset(void **state) {
  (void)state;
  rc_model m = hand_model();
  rc_metrics mx;
  rc_result r;
  rc_metrics_reset(&mx, &r, 0.0);
  double margins[] = {0.4, 1.5, 0.3, 1.2};
  bool stalled[] = {true, false, true, false};
  for (int i = 0; i < 4; i++) {
    rc_plant_events ev = {.p4_contact = true, .margin = true, .index_margin = margins[i],
                          .stalled = stalled[i]};
    feed(&m, &mx, &r, 1.0 + 0.25 * i, &ev);
  }
  assert_close(r.index_margin, 0.4, 0.0);
  assert_close(r.index_margin_min, 1.2, 0.0);

  rc_metrics_reset(&mx, &r, 0.0);
  for (int i = 0; i < 3; i++) {
    rc_plant_events ev = {.p4_contact = true, .margin = true, .index_margin = 0.7,
                          .stalled = true};
    feed(&m, &mx, &r, 1.0 + 0.25 * i, &ev);
  }
  assert_close(r.index_margin, 0.7, 0.0);
  assert_true(isnan(r.index_margin_min));
}

/* the stall clock: BLOCKOUT once a continuous indexing stall exceeds t_block;
 * a moving step in between restarts it */
static void test_stall_clock(void **state) {
  (void)state;
  rc_model m = hand_model();
  rc_metrics mx;
  rc_result r;
  rc_metrics_reset(&mx, &r, 0.0);
  rc_plant_events stall = {.p4_contact = true, .stalled = true};
  rc_plant_events move = {.p4_contact = true, .stalled = false};
  double t = 0.0;
  for (int k = 0; k < 3; k++, t += m.dt) assert_int_equal(feed(&m, &mx, &r, t, &stall), 0);
  assert_int_equal(feed(&m, &mx, &r, t, &move), RC_OUTCOME_NONE);
  t += m.dt;
  /* 4 stalled steps = 1.0 s is not longer than t_block, the 5th is */
  for (int k = 0; k < 4; k++, t += m.dt)
    assert_int_equal(feed(&m, &mx, &r, t, &stall), RC_OUTCOME_NONE);
  assert_int_equal(feed(&m, &mx, &r, t, &stall), RC_OUTCOME_BLOCKOUT);
  assert_close(r.t_stall, 8 * 0.25, 0.0);
}

/* the longest continuous stall is what the margin of a success sees: stalls
 * of 3 then 2 steps with n_block = 4 give 1 - 3/5 when it is below the time
 * term */
static void test_margin_longest_stall(void **state) {
  (void)state;
  rc_model m = hand_model();
  rc_metrics mx;
  rc_result r;
  rc_metrics_reset(&mx, &r, 0.0);
  assert_true(isnan(r.margin));
  rc_plant_events stall = {.p4_contact = true, .stalled = true};
  rc_plant_events move = {.p4_contact = true, .stalled = false};
  double t = 0.0;
  for (int k = 0; k < 3; k++, t += m.dt) feed(&m, &mx, &r, t, &stall);
  feed(&m, &mx, &r, t, &move);
  for (int k = 0; k < 2; k++, t += m.dt) feed(&m, &mx, &r, t, &stall);
  assert_int_equal(mx.n_stall_max, 3);
  rc_margin_end e = {.n_engage = 10, .n_max = 100, .n_block = 4};
  rc_metrics_finish(&mx, &r, RC_PHASE_P4, RC_OUTCOME_ENGAGED, 3.0, 12, &e);
  assert_close(r.margin, 1.0 - 3.0 / 5.0, 0.0); /* 0.4 < 90/100 */
}

/* every branch of SPEC 8.1 on hand-made end states */
static void test_margin_branches(void **state) {
  (void)state;
  rc_margin_end e = {.n_engage = 300, .n_max = 1000, .n_block = 99, .n_stall_max = 10,
                     .dw_p2 = 40.0, .dw_end = 10.0, .x_in = 0.008, .x_end = 0.006};
  /* success: min(700/1000, 1 - 10/100) */
  e.outcome = RC_OUTCOME_ENGAGED;
  assert_close(rc_margin(&e), 0.7, 0.0);
  e.n_stall_max = 50;
  assert_close(rc_margin(&e), 0.5, 0.0);
  e.outcome = RC_OUTCOME_NEUTRAL;
  assert_close(rc_margin(&e), 0.5, 0.0);
  /* SYNC_FAIL: the share of the slip left, at most 1 */
  e.outcome = RC_OUTCOME_SYNC_FAIL;
  assert_close(rc_margin(&e), -0.25, 0.0);
  e.dw_end = 80.0;
  assert_close(rc_margin(&e), -1.0, 0.0);
  e.dw_p2 = 0.0;
  assert_close(rc_margin(&e), -1.0, 0.0); /* no slip at the start: 1 */
  /* BLOCKOUT: the share of the stroke not made */
  e.outcome = RC_OUTCOME_BLOCKOUT;
  assert_close(rc_margin(&e), -0.25, 1e-15);
  const rc_outcome minus_one[] = {RC_OUTCOME_EARLY_UNBLOCK, RC_OUTCOME_DESYNC_ABORT,
                                  RC_OUTCOME_TIMEOUT, RC_OUTCOME_NUMERIC};
  for (int i = 0; i < 4; i++) {
    e.outcome = minus_one[i];
    assert_close(rc_margin(&e), -1.0, 0.0);
  }
  /* a failure outside the study's set is a success with g = 1 */
  e.failure_set = RC_OUTCOME_BIT(RC_OUTCOME_SYNC_FAIL);
  e.outcome = RC_OUTCOME_BLOCKOUT;
  assert_close(rc_margin(&e), 1.0, 0.0);
  e.outcome = RC_OUTCOME_TIMEOUT;
  assert_close(rc_margin(&e), 1.0, 0.0);
  e.outcome = RC_OUTCOME_SYNC_FAIL;
  assert_close(rc_margin(&e), -1.0, 0.0);
  /* not run: no margin */
  e.outcome = RC_OUTCOME_INVALID;
  assert_true(isnan(rc_margin(&e)));
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_reset),
      cmocka_unit_test(test_phase_times),
      cmocka_unit_test(test_records),
      cmocka_unit_test(test_margin_stalled_onset),
      cmocka_unit_test(test_stall_clock),
      cmocka_unit_test(test_margin_longest_stall),
      cmocka_unit_test(test_margin_branches),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

/* test_lanes.c - the lane engine gives the scalar core's bits for every sample:
 * every shipped scenario over a z grid of one pitch, and samples built to end
 * in every outcome and to pass through OVERRIDE, the stall and the sync-free
 * wait; for W from 1 to 32 lanes in flight, with the lanes holding different
 * models at once. */
#include <stdio.h>
#include <string.h>

#include "lanes_check.h"
#include "core/rc_lanes.h"
#include "util/rc_fixture.h"

#define SCN RC_SOURCE_DIR "/params/scenarios/"

/* one group of samples: a model and alignments [mm] (NAN: a z grid of N_GRID
 * points over one pitch, Z_SHORT: of N_SHORT points, Z_FEW: of N_FEW) */
#define Z_SHORT INFINITY
#define Z_FEW (-INFINITY)
/* what a case changes in the compiled model, past what the loader accepts */
enum {
  TW_NONE,
  TW_ZERO_J,        /* J_eq = 0: a state that goes non-finite (NUMERIC) */
  TW_WCC_UNSORTED,  /* w_cc's times out of order: no kernel segment */
  TW_WCC_ONE_TIME,  /* w_cc's two points at one time */
  TW_VALVE_UNSORTED, /* the valve table's currents out of order */
  TW_I_MAX_LOW       /* I_max 0.8 A below I_sync 1 A: the controller clamps */
};
typedef struct rc_case {
  const char *file;
  const char *sets[4];
  double z_mm;
  int tweak; /* TW_* */
} rc_case;

static const rc_case cases[] = {
    {RC_THESIS, {0}, NAN, false},
    {SCN "downshift_3_2_single_pi.yaml", {0}, NAN, false},
    {SCN "downshift_3_2_supervisor.yaml", {0}, NAN, false},
    {SCN "downshift_3_2_sweep.yaml", {0}, NAN, false},
    {SCN "downshift_3_2_tune.yaml", {0}, NAN, false},
    {SCN "upshift_2_3_single_pi.yaml", {0}, NAN, false},
    {SCN "upshift_2_3_supervisor.yaml", {0}, NAN, false},
    {SCN "upshift_2_3_sweep.yaml", {0}, NAN, false},
    {SCN "upshift_2_3_sync_free.yaml", {0}, NAN, false},
    {SCN "upshift_2_3_tune.yaml", {0}, NAN, false},
    {SCN "downshift_3_2_blockout_cold.yaml", {0}, NAN, false},
    {SCN "downshift_3_2_blockout_tune.yaml", {0}, NAN, false},
    {SCN "downshift_3_2_cold_sweep.yaml", {0}, NAN, false},
    /* what the vector kernels evaluate other than in the default scenario: a
     * w_cc table (segments), a measured w_oc trace, pressure lag, valve dead
     * time, a controller slower than the plant (1e-4: 10 steps, 3e-5: 3),
     * position quantization, sensor noise, oil temperatures (the viscosity of
     * drag and oil film), the ring giving way, the desync check */
    {RC_DOWNSHIFT,
     {"scenario.w_cc={t: [0, 0.05, 0.1, 0.3], v: [2000 rpm, 2050 rpm, 1980 rpm, 2010 rpm]}"},
     Z_SHORT, false},
    {RC_DOWNSHIFT, {"scenario.w_oc={t: [0, 0.01, 0.3], v: [1400 rpm, 1420 rpm, 1390 rpm]}"},
     Z_SHORT, false},
    {RC_DOWNSHIFT, {"actuator.tau_p=0.003"}, Z_SHORT, false},
    {RC_DOWNSHIFT, {"actuator.t_dead=0.002", "actuator.tau_p=0.001"}, Z_SHORT, false},
    {RC_DOWNSHIFT, {"controller.ctrl_dt=1e-4"}, Z_SHORT, false},
    {RC_DOWNSHIFT, {"controller.ctrl_dt=3e-5", "actuator.tau_p=0.002"}, Z_SHORT, false},
    {RC_DOWNSHIFT, {"controller.q_x=1e-5"}, Z_SHORT, false},
    {RC_DOWNSHIFT, {"controller.sigma_x=2e-5"}, Z_SHORT, false},
    {RC_DOWNSHIFT, {"scenario.T_oil=30 degC", "solver.t_max=0.3"}, Z_SHORT, false},
    {RC_DOWNSHIFT, {"scenario.T_oil=70 degC"}, Z_SHORT, false},
    {RC_DOWNSHIFT, {"scenario.T_oil=110 degC"}, Z_SHORT, false},
    {RC_DOWNSHIFT, {"synchronizer.enforce_blocking=false"}, Z_SHORT, false},
    {RC_DOWNSHIFT, {"synchronizer.fly_desync=true", "controller.ctrl_dt=2e-5"}, Z_SHORT, false},
    /* a stall in P3 that the UNBLOCK integrator ends, and one it never ends */
    {RC_DOWNSHIFT, {"controller.unblock.Kp=0", "controller.unblock.Ki=5000"}, Z_SHORT, false},
    {RC_DOWNSHIFT, {"controller.unblock.Kp=0", "controller.unblock.Ki=0", "solver.t_max=0.3"},
     2.0, false},
    /* sync failure: drag above the cone torque */
    {RC_DOWNSHIFT, {"controller.sync.I_sync0=0.25", "controller.sync.I_sync=0.25"}, 2.0, false},
    /* block-out after OVERRIDE, and OVERRIDE strong enough to engage */
    {RC_DOWNSHIFT,
     {"controller.index.Kp=0", "controller.index.Ki=0", "controller.override.I_override=0.3"},
     3.0, false},
    {RC_DOWNSHIFT,
     {"controller.index.Kp=0", "controller.index.Ki=0", "controller.override.I_override=1.0"},
     3.0, false},
    /* early unblock, desync abort, command neutral, timeout, numeric */
    {RC_DOWNSHIFT, {"synchronizer.enforce_blocking=false"}, 2.0, false},
    {RC_DOWNSHIFT, {"synchronizer.fly_desync=true"}, 2.0, false},
    {RC_DOWNSHIFT, {"scenario.command=neutral"}, 2.0, false},
    {RC_DOWNSHIFT, {"solver.t_max=0.002"}, 2.0, false},
    /* what makes a lane leave (or never enter) a kernel: the ring running alone
     * in P3, a residual cone force in P4, a w_cc table that starts after the
     * command and ends before the run does (its value held at both ends), a
     * valve table that ends below I_max (the current saturates the table) */
    {RC_DOWNSHIFT, {"synchronizer.ring_turns_gear=false"}, Z_SHORT, false},
    {RC_DOWNSHIFT, {"synchronizer.F_res=5"}, Z_SHORT, false},
    {RC_DOWNSHIFT, {"scenario.w_cc={t: [0.05, 0.08], v: [2000 rpm, 2040 rpm]}"}, Z_SHORT, false},
    {RC_DOWNSHIFT,
     {"actuator.table_I=[0.0, 0.1, 0.2, 0.4, 0.6]", "actuator.table_p=[0.0, 0.0, 1.0e5, 4.0e5, 8.0e5]"},
     Z_SHORT, false},
    {RC_UPSHIFT, {"synchronizer.ring_turns_gear=false", "synchronizer.F_res=5"}, Z_SHORT, false},
    {RC_DOWNSHIFT, {0}, 2.0, TW_ZERO_J},
    /* the steady kernel's admission and exits (test_steady_kernel_admission):
     * a pressure lag that settles during a flat current ramp and one that
     * does not, dead time alone, no pressure at all (no current in SYNC: the
     * sleeve stays put until the timer ends P2), a timeout inside the steady
     * kernel (test_timeout_in_steady_kernel) */
    {RC_DOWNSHIFT, {"actuator.tau_p=0.0003", "controller.sync.I_sync0=1.0"}, Z_FEW, TW_NONE},
    {RC_DOWNSHIFT, {"actuator.tau_p=0.05", "controller.sync.I_sync0=1.0"}, Z_FEW, TW_NONE},
    {RC_DOWNSHIFT, {"actuator.t_dead=0.002", "controller.sync.I_sync0=1.0"}, Z_FEW, TW_NONE},
    {RC_DOWNSHIFT, {"controller.sync.I_sync0=0", "controller.sync.I_sync=0", "solver.t_max=0.05"},
     Z_FEW, TW_NONE},
    {RC_DOWNSHIFT, {"solver.t_max=0.06"}, Z_SHORT, TW_NONE},
    /* the n_max timer at a step where a lane outside would join: sensor noise
     * and a controller sample every 10 steps (the P2 kernel refuses a lane at
     * its sample), t_max 60.02 ms: the timer's last step follows a sample
     * taken outside, the lane's entry finds no step left; and OVERRIDE
     * between the samples of a slower controller */
    {RC_DOWNSHIFT, {"controller.sigma_x=2e-5", "controller.ctrl_dt=1e-4", "solver.t_max=0.06002"},
     Z_FEW, TW_NONE},
    {RC_DOWNSHIFT,
     {"controller.index.Kp=0", "controller.index.Ki=0", "controller.override.I_override=1.0",
      "controller.ctrl_dt=1e-4"},
     3.0, TW_NONE},
    /* what the loader refuses, set in the model: w_cc out of order, w_cc
     * with both points at one time, the valve currents out of order, I_max
     * below I_sync (the controller's clamp holds the current) */
    {RC_DOWNSHIFT,
     {"scenario.w_cc={t: [0, 0.05, 0.1, 0.3], v: [2000 rpm, 2050 rpm, 1980 rpm, 2010 rpm]}"},
     Z_FEW, TW_WCC_UNSORTED},
    {RC_DOWNSHIFT, {"scenario.w_cc={t: [0, 0.05], v: [2000 rpm, 2030 rpm]}"}, Z_FEW,
     TW_WCC_ONE_TIME},
    {RC_DOWNSHIFT, {"solver.t_max=0.3"}, Z_FEW, TW_VALVE_UNSORTED},
    {RC_DOWNSHIFT, {0}, Z_FEW, TW_I_MAX_LOW},
};
#define N_CASES ((int)(sizeof cases / sizeof cases[0]))
#define N_GRID 12 /* z points over one pitch per shipped scenario */
#define N_SHORT 6 /* z points over one pitch per variant (sanitizer time) */
#define N_FEW 3   /* the same for the variants of one kernel arm */
#define N_MAX (N_CASES * N_GRID)

typedef struct pool {
  rc_model *m[N_CASES];
  int n;
  int model[N_MAX];    /* sample -> case */
  rc_inputs in[N_MAX];
  rc_result ref[N_MAX]; /* the scalar core's result */
  /* the lane engine's pass */
  int next;
  int seen[N_MAX];
  int mismatches;
  int w;
} pool;

static int n_sets(const rc_case *c) {
  int n = 0;
  while (n < 4 && c->sets[n]) n++;
  return n;
}

static pool *make_pool(void) {
  pool *p = calloc(1, sizeof *p);
  assert_non_null(p);
  rc_data *d = calloc(1, sizeof *d);
  assert_non_null(d);
  for (int c = 0; c < N_CASES; c++) {
    p->m[c] = rc_fixture_model(cases[c].file, cases[c].sets, n_sets(&cases[c]));
    rc_model *mt = p->m[c];
    switch (cases[c].tweak) {
      case TW_ZERO_J: mt->J_eq = 0.0; break;
      case TW_WCC_UNSORTED: mt->w_cc.t[1] = 0.1, mt->w_cc.t[2] = 0.05; break;
      case TW_WCC_ONE_TIME: mt->w_cc.t[1] = mt->w_cc.t[0]; break;
      case TW_VALVE_UNSORTED: mt->table_I[3] = 0.15; break; /* 0, 0.1, 0.2, 0.15, 0.6, ... */
      case TW_I_MAX_LOW: mt->I_max = 0.8; break;
      default: break;
    }
    bool grid = isnan(cases[c].z_mm) || isinf(cases[c].z_mm);
    int k_n = isnan(cases[c].z_mm)   ? N_GRID
              : isinf(cases[c].z_mm) ? (cases[c].z_mm > 0 ? N_SHORT : N_FEW)
                                     : 2;
    for (int k = 0; k < k_n; k++) {
      const rc_model *m = p->m[c];
      double z = grid ? -m->pitch / 2 + m->pitch * (k + 0.5) / k_n : cases[c].z_mm * 1e-3;
      int i = p->n++;
      p->model[i] = c;
      p->in[i] = (rc_inputs){.z = z, .seed = 7, .sample = (uint64_t)(i * 31 + k)};
      rc_run(m, &p->in[i], d, NULL);
      p->ref[i] = d->res;
    }
  }
  free(d);
  return p;
}

static bool next(void *user, int lane, const rc_model **m, rc_inputs *in, uint64_t *tag) {
  pool *p = user;
  assert_true(lane >= 0 && lane < p->w);
  if (p->next >= p->n) return false;
  int i = p->next++;
  *m = p->m[p->model[i]];
  *in = p->in[i];
  *tag = (uint64_t)i;
  return true;
}

static void done(void *user, int lane, uint64_t tag, const rc_data *d) {
  pool *p = user;
  assert_true(lane >= 0 && lane < p->w);
  assert_true(tag < (uint64_t)p->n);
  p->seen[tag]++;
  if (!rc_lanes_same_bits(&d->res, &p->ref[tag])) {
    if (p->mismatches++ < 5)
      print_error("W=%d sample %d (%s): outcome %s vs %s\n", p->w, (int)tag,
                  cases[p->model[tag]].file, rc_outcome_name(d->res.outcome),
                  rc_outcome_name(p->ref[tag].outcome));
  }
}

/* the reference pass itself covers what the comparison must include */
static void test_cases_cover(void **state) {
  pool *p = *state;
  int outcomes[RC_OUTCOME_COUNT_] = {0};
  bool override = false, stall = false, sync_free = false, p3_stall = false;
  for (int i = 0; i < p->n; i++) {
    outcomes[p->ref[i].outcome]++;
    override |= p->ref[i].t_override > 0.0;
    stall |= p->ref[i].t_stall > 0.0;
    p3_stall |= p->ref[i].t_stall > 0.0 && p->ref[i].t_p4 == 0.0;
    sync_free |= strstr(cases[p->model[i]].file, "sync_free") && p->ref[i].t_wait > 0.0;
  }
  const rc_outcome need[] = {RC_OUTCOME_ENGAGED,       RC_OUTCOME_BLOCKOUT,
                             RC_OUTCOME_SYNC_FAIL,     RC_OUTCOME_EARLY_UNBLOCK,
                             RC_OUTCOME_DESYNC_ABORT,  RC_OUTCOME_TIMEOUT,
                             RC_OUTCOME_NUMERIC,       RC_OUTCOME_NEUTRAL};
  for (size_t k = 0; k < sizeof need / sizeof need[0]; k++) {
    if (!outcomes[need[k]]) print_error("no sample ends %s\n", rc_outcome_name(need[k]));
    assert_true(outcomes[need[k]] > 0);
  }
  assert_true(override);
  assert_true(stall);
  assert_true(p3_stall);
  assert_true(sync_free);
}

/* the vector width of the lane pass (4, or 8 where the CPU runs it) */
static void run_lanes_width(pool *p, int w, int width, rc_lanes_stats *st) {
  rc_data *d[RC_LANES_MAX] = {NULL};
  for (int l = 0; l < w; l++) assert_non_null(d[l] = calloc(1, sizeof *d[l]));
  p->next = 0;
  p->w = w;
  p->mismatches = 0;
  memset(p->seen, 0, sizeof p->seen);
  const rc_lanes_opts o = {.width = width};
  long steps = rc_lanes_run_opts(w, d, next, done, p, st, &o);
  long ref_steps = 0;
  for (int i = 0; i < p->n; i++) {
    assert_int_equal(p->seen[i], 1); /* every sample once, none lost in a refill */
    ref_steps += p->ref[i].steps;
  }
  assert_int_equal(p->mismatches, 0);
  assert_int_equal(steps, ref_steps);
  for (int l = 0; l < w; l++) free(d[l]);
}

/* the samples of q on w lanes with the engine's figures in *st: every sample
 * once, each with the scalar core's bits, the steps those of the scalar runs;
 * returns the steps */
static long run_pool_clocked(pool *q, int w, rc_lanes_stats *st, rc_lanes_clock_fn clock) {
  rc_data *d[RC_LANES_MAX] = {NULL};
  for (int l = 0; l < w; l++) assert_non_null(d[l] = calloc(1, sizeof *d[l]));
  q->w = w;
  long steps = clock ? rc_lanes_run_clocked(w, d, next, done, q, st, clock)
                     : rc_lanes_run_stats(w, d, next, done, q, st);
  assert_int_equal(q->mismatches, 0);
  assert_int_equal(st->steps, steps);
  long ref = 0;
  for (int i = 0; i < q->n; i++) {
    assert_int_equal(q->seen[i], 1);
    ref += q->ref[i].steps;
  }
  assert_int_equal(steps, ref);
  for (int l = 0; l < w; l++) free(d[l]);
  return steps;
}

static long run_pool_stats(pool *q, int w, rc_lanes_stats *st) {
  return run_pool_clocked(q, w, st, NULL);
}

static void run_lanes(pool *p, int w) {
  rc_lanes_stats st;
  run_lanes_width(p, w, 0, &st);
}

static void test_lanes_equal_scalar(void **state) {
  /* fewer lanes than a vector, one vector, several with part-filled groups
   * (9: 8 groups for 9 lanes of five kernels, packed to free one), enough for
   * every kernel to fill one (13), the default, the most */
  static const int ws[] = {1, 2, 3, 4, 5, 7, 8, 9, 13, 16, RC_LANES_W, RC_LANES_MAX};
  for (size_t k = 0; k < sizeof ws / sizeof ws[0]; k++) run_lanes(*state, ws[k]);
}

/* the 4-wide kernels and, where the CPU has AVX-512, the 8-wide ones (two
 * groups a vector, core/rc_lanes8.c) on the same samples, every result field
 * against the scalar core's bits (run_lanes_width); the 8-wide pass runs every
 * kernel on pairs of groups, the contact kernels one pair a run */
static void test_widths_equal_scalar(void **state) {
  static const int ws[] = {3, 8, 13, RC_LANES_W, RC_LANES_MAX};
  for (size_t k = 0; k < sizeof ws / sizeof ws[0]; k++) {
    rc_lanes_stats st;
    run_lanes_width(*state, ws[k], 4, &st);
    assert_int_equal(st.width, 4);
    for (int q = 0; q < 6; q++) assert_int_equal(st.wide_runs[q], 0);
    /* the contact kernels (P1, P3, P4, FLY) ran two groups as two chains */
    if (rc_lanes_vectorized() && ws[k] >= RC_LANES_W) {
      for (int q = 1; q < 4; q++) assert_true(st.chain_runs[q] > 0);
      assert_true(st.chain_runs[5] > 0);
    }
    run_lanes_width(*state, ws[k], 8, &st);
    assert_int_equal(st.width, rc_lanes_width());
    if (st.width == 8 && ws[k] >= RC_LANES_W)
      for (int q = 0; q < 6; q++) {
        if (st.wide_runs[q] == 0) print_error("W=%d: kernel %d ran no pair\n", ws[k], q);
        assert_true(st.wide_runs[q] > 0);
        /* the contact kernels (P1, P3, P4) and FLY one pair a run (two pairs
         * as two chains spill their state: slower) */
        const bool contact = (q >= 1 && q <= 3) || q == 5;
        if (contact && st.chain_runs[q] != 0)
          print_error("W=%d: kernel %d ran two pairs\n", ws[k], q);
        assert_true(!contact || st.chain_runs[q] == 0);
      }
  }
  if (rc_lanes_width() != 8) {
    print_message("this CPU runs no 8-wide kernels: the 4-wide pass only\n");
    skip();
  }
}

/* the vector kernels take most steps of the default downshift (each phase they
 * cover), and none is lost: their steps are part of the total */
static void test_kernels_take_the_hot_phases(void **state) {
  pool *p = *state;
  if (!rc_lanes_vectorized()) skip();
  int n = 0;
  for (int i = 0; i < p->n && n == 0; i++)
    if (p->model[i] == 2) n = i; /* the first sample of downshift_3_2_supervisor */
  pool *q = calloc(1, sizeof *q);
  assert_non_null(q);
  q->m[0] = p->m[2];
  for (int k = 0; k < N_GRID; k++, q->n++) {
    q->model[k] = 0;
    q->in[k] = p->in[n + k];
    q->ref[k] = p->ref[n + k];
  }
  rc_lanes_stats st;
  long steps = run_pool_stats(q, 4, &st);
  /* P2 is about 83 % of a run, P1 8 %, P3 4.6 %, P4 4.5 % (the controller
   * samples every step); the steps at phase boundaries are scalar */
  assert_true(st.p2_steps > 0.75 * (double)steps);
  assert_true(st.p1_steps > 0.05 * (double)steps);
  assert_true(st.p3_steps > 0.03 * (double)steps);
  assert_true(st.p4_steps > 0.02 * (double)steps);
  /* FLY is 0.4 % of a run (about 80 steps of the sleeve's free fly): the
   * kernel takes all but the steps at its two ends and a sample's UNBLOCK ->
   * INDEX (at least 60 a run) */
  assert_true(st.fly_steps >= 60 * N_GRID);
  assert_true(st.fly_steps < 0.01 * (double)steps);
  assert_true(st.p1_steps + st.p2_steps + st.p3_steps + st.p4_steps + st.fly_steps < steps);
  /* the current ramp is 20 ms of P2's 170 ms or so: past it the current and
   * the pressure hold, and the steady kernel takes the P2 steps */
  assert_true(st.p2_steady_steps > 0.8 * (double)st.p2_steps);
  assert_true(st.p2_steady_steps < 0.95 * (double)st.p2_steps);
  free(q);
}

/* a clock that ticks once a read: the engine reads it twice around each
 * kernel run and once at each end of the whole run */
static uint64_t clock_reads;
static uint64_t counting_clock(void) { return clock_reads++; }

/* the clocked run (bench only) gives every sample the scalar core's bits, as
 * the unclocked one does, brackets each kernel run by exactly two reads, and
 * no clock is read without one */
static void test_clocked_run(void **state) {
  pool *p = *state;
  if (!rc_lanes_vectorized()) skip();
  pool *q = calloc(1, sizeof *q);
  assert_non_null(q);
  for (int c = 0; c < N_CASES; c++) q->m[c] = p->m[c];
  for (int i = 0; i < p->n && q->n < 96; i += 2, q->n++)
    q->model[q->n] = p->model[i], q->in[q->n] = p->in[i], q->ref[q->n] = p->ref[i];
  rc_lanes_stats st;
  clock_reads = 0;
  run_pool_clocked(q, 16, &st, counting_clock);
  long runs = 0;
  for (int k = 0; k < 6; k++) {
    assert_true(st.kernel_runs[k] > 0);
    assert_int_equal(st.kernel_ticks[k], st.kernel_runs[k]); /* t1 - t0 = 1 a run */
    runs += st.kernel_runs[k];
  }
  assert_int_equal(clock_reads, 2 * runs + 2);
  assert_int_equal(st.ticks, 2 * runs + 1);
  /* the same samples unclocked: the same runs, no read */
  memset(q->seen, 0, sizeof q->seen);
  q->next = 0;
  rc_lanes_stats st0;
  run_pool_stats(q, 16, &st0);
  assert_int_equal(clock_reads, 2 * runs + 2);
  assert_int_equal(st0.ticks, 0);
  for (int k = 0; k < 6; k++) {
    assert_int_equal(st0.kernel_ticks[k], 0);
    assert_int_equal(st0.kernel_runs[k], st.kernel_runs[k]);
  }
  free(q);
}

/* samples that do not run in step (four models whose phases last differently,
 * interleaved, each over a z grid): with 16 lanes in flight the lanes of each
 * short phase wait for each other, so every kernel's vector steps carry nearly
 * 4 lanes, not the 1 or 2 of lanes that each run their own short phase */
static void test_short_phases_share_vector_steps(void **state) {
  pool *p = *state;
  if (!rc_lanes_vectorized()) skip();
  int pick[4] = {2, 3, -1, -1}; /* the supervisor, the sweep's nominal, warm and hot oil */
  for (int c = 0; c < N_CASES; c++) {
    if (cases[c].sets[0] && strstr(cases[c].sets[0], "T_oil=70")) pick[2] = c;
    if (cases[c].sets[0] && strstr(cases[c].sets[0], "T_oil=110")) pick[3] = c;
  }
  assert_true(pick[2] >= 0 && pick[3] >= 0);
  pool *q = calloc(1, sizeof *q);
  assert_non_null(q);
  int first[4], count[4] = {0};
  for (int k = 0; k < 4; k++) {
    q->m[k] = p->m[pick[k]];
    first[k] = -1;
    for (int i = 0; i < p->n; i++)
      if (p->model[i] == pick[k]) {
        if (first[k] < 0) first[k] = i;
        count[k]++;
      }
  }
  for (int r = 0; r < 24; r++) /* 96 samples: the idle tail of the last 16 is small */
    for (int k = 0; k < 4; k++, q->n++) {
      int i = first[k] + (r * 5) % count[k];
      q->model[q->n] = k;
      q->in[q->n] = p->in[i];
      q->ref[q->n] = p->ref[i];
    }
  rc_lanes_stats st;
  long steps = run_pool_stats(q, 16, &st);
  const long k_steps[4] = {st.p2_steps, st.p1_steps, st.p3_steps, st.p4_steps};
  for (int k = 0; k < 4; k++) {
    assert_true(st.vector_steps[k] > 0);
    double per = (double)k_steps[k] / (double)st.vector_steps[k];
    print_message("kernel %d: %.2f lanes per vector step\n", k, per);
    assert_true(per > 3.0);
    assert_true(per <= 4.0);
  }
  assert_true(steps > 0);
  free(q);
}

/* does case c override `key` (NULL: yes)? */
static bool has_set(int c, const char *key) {
  if (!key) return true;
  for (int k = 0; k < n_sets(&cases[c]); k++)
    if (!strcmp(cases[c].sets[k], key)) return true;
  return false;
}

/* the first case of this tweak with both overrides, -1: none */
static int find_case(const char *key, const char *key2, int tweak) {
  for (int c = 0; c < N_CASES; c++)
    if (cases[c].tweak == tweak && has_set(c, key) && has_set(c, key2)) return c;
  return -1;
}

/* the samples of case c alone through w lanes: the scalar core's bits, the
 * engine's stats into st; the outcomes counted into outcomes */
static void run_case(const pool *p, int c, int w, rc_lanes_stats *st, int *outcomes) {
  pool *q = calloc(1, sizeof *q);
  assert_non_null(q);
  q->m[0] = p->m[c];
  for (int i = 0; i < p->n; i++)
    if (p->model[i] == c) {
      q->model[q->n] = 0;
      q->in[q->n] = p->in[i];
      q->ref[q->n] = p->ref[i];
      if (outcomes) outcomes[p->ref[i].outcome]++;
      q->n++;
    }
  assert_true(q->n > 0);
  run_pool_stats(q, w, st);
  free(q);
}

/* which P2 lanes the steady kernel takes: those whose current, pressure and
 * rail measurement stand still past the ramp, with a controller sample every
 * step and a constant w_cc; the others keep to the P2 kernel */
static void test_steady_kernel_admission(void **state) {
  pool *p = *state;
  if (!rc_lanes_vectorized()) skip();
  static const char *const flat = "controller.sync.I_sync0=1.0";
  static const struct {
    const char *key, *key2;
    int tweak;
    bool steady; /* the steady kernel takes steps */
  } want[] = {
      /* the pressure lag reaches its fixed point during a flat ramp (lag 0.03
       * per step, the ramp 2000 steps), or it moves all through P2 (lag 2e-4);
       * after a ramp that moves the current (lag 3e-3) the P2 kernel hands the
       * lane over once the pressure has settled to the bit, some 35 time
       * constants after the ramp */
      {"actuator.tau_p=0.0003", flat, TW_NONE, true},
      {"actuator.tau_p=0.05", flat, TW_NONE, false},
      {"actuator.tau_p=0.003", NULL, TW_NONE, true},
      /* dead time: once the line holds I_sync only (a flat ramp) */
      {"actuator.t_dead=0.002", flat, TW_NONE, true},
      {NULL, NULL, TW_I_MAX_LOW, true},
      /* no pressure: nothing pushes, no blocking record needed */
      {"controller.sync.I_sync=0", "controller.sync.I_sync0=0", TW_NONE, true},
      {"controller.q_x=1e-5", NULL, TW_NONE, true},
      /* a sample every 10 or 3 steps, sensor noise (no P2 kernel either), a
       * w_cc table: never */
      {"controller.ctrl_dt=1e-4", NULL, TW_NONE, false},
      {"controller.ctrl_dt=3e-5", "actuator.tau_p=0.002", TW_NONE, false},
      {"controller.sigma_x=2e-5", NULL, TW_NONE, false},
      {"scenario.w_cc={t: [0, 0.05, 0.1, 0.3], v: [2000 rpm, 2050 rpm, 1980 rpm, 2010 rpm]}",
       NULL, TW_NONE, false},
      /* a measured w_oc trace: the gear is free of it in P2 */
      {"scenario.w_oc={t: [0, 0.01, 0.3], v: [1400 rpm, 1420 rpm, 1390 rpm]}", NULL, TW_NONE,
       true},
  };
  for (size_t k = 0; k < sizeof want / sizeof want[0]; k++) {
    int c = find_case(want[k].key, want[k].key2, want[k].tweak);
    const char *key = want[k].key ? want[k].key : "(tweak)";
    if (c < 0) print_error("no case %s\n", key);
    assert_true(c >= 0);
    rc_lanes_stats st;
    run_case(p, c, 4, &st, NULL);
    print_message("%-40.40s P2 %ld steps, steady %ld\n", key, st.p2_steps,
                  st.p2_steady_steps);
    if (want[k].steady) /* most of P2: all but the ramp */
      assert_true(st.p2_steady_steps > 0.3 * (double)st.p2_steps);
    else
      assert_int_equal(st.p2_steady_steps, 0);
  }
}

/* the n_max timer inside the steady kernel: samples whose timer runs out in
 * P2 (t_max 60 ms, P2 from 16 ms on and lasting well past it) end SYNC_FAIL
 * at t_max after the command, with the scalar core's bits, the steady kernel
 * having taken most of their P2 steps; with 4, 5 and 8 lanes (one full
 * group, a part-filled one beside it, all 6 in flight at once) */
static void test_timeout_in_steady_kernel(void **state) {
  pool *p = *state;
  if (!rc_lanes_vectorized()) skip();
  int c = find_case("solver.t_max=0.06", NULL, TW_NONE);
  assert_true(c >= 0);
  for (int i = 0; i < p->n; i++)
    if (p->model[i] == c) {
      assert_int_equal(p->ref[i].outcome, RC_OUTCOME_SYNC_FAIL);
      assert_true(p->ref[i].t_p2 > 0.0 && p->ref[i].t_p3 == 0.0);
      assert_true(fabs(p->ref[i].t_end - p->ref[i].t_command - 0.06) < 1e-9);
    }
  static const int ws[] = {4, 5, 8};
  for (size_t k = 0; k < sizeof ws / sizeof ws[0]; k++) {
    int outcomes[RC_OUTCOME_COUNT_] = {0};
    rc_lanes_stats st;
    run_case(p, c, ws[k], &st, outcomes);
    assert_int_equal(outcomes[RC_OUTCOME_SYNC_FAIL], N_SHORT);
    assert_true(st.p2_steady_steps > 0.5 * (double)st.p2_steps);
  }
}

/* lanes out of range: 0 runs as 1, more than RC_LANES_MAX as RC_LANES_MAX */
static void test_lane_count_clamped(void **state) {
  pool *p = *state;
  int c = find_case("actuator.tau_p=0.0003", "controller.sync.I_sync0=1.0", TW_NONE);
  assert_true(c >= 0);
  pool *q = calloc(1, sizeof *q);
  assert_non_null(q);
  q->m[0] = p->m[c];
  for (int i = 0; i < p->n; i++)
    if (p->model[i] == c && q->n < 2) {
      q->in[q->n] = p->in[i];
      q->ref[q->n++] = p->ref[i];
    }
  rc_data *d[RC_LANES_MAX + 1] = {NULL};
  for (int l = 0; l < RC_LANES_MAX; l++) assert_non_null(d[l] = calloc(1, sizeof *d[l]));
  static const int ws[] = {0, -3, RC_LANES_MAX + 1};
  for (size_t k = 0; k < sizeof ws / sizeof ws[0]; k++) {
    q->next = 0;
    q->mismatches = 0;
    memset(q->seen, 0, sizeof q->seen);
    q->w = ws[k] < 1 ? 1 : RC_LANES_MAX; /* the lanes next() and done() may see */
    rc_lanes_run(ws[k], d, next, done, q);
    assert_int_equal(q->mismatches, 0);
    for (int i = 0; i < q->n; i++) assert_int_equal(q->seen[i], 1);
  }
  for (int l = 0; l < RC_LANES_MAX; l++) free(d[l]);
  free(q);
}

/* a dirty state: lanes reused from a previous pass give the same bits */
static void test_refill_reuses_state(void **state) {
  pool *p = *state;
  rc_data *d[2];
  for (int l = 0; l < 2; l++) assert_non_null(d[l] = calloc(1, sizeof *d[l]));
  for (int pass = 0; pass < 2; pass++) {
    p->next = 0;
    p->w = 2;
    p->mismatches = 0;
    memset(p->seen, 0, sizeof p->seen);
    rc_lanes_run(2, d, next, done, p);
    assert_int_equal(p->mismatches, 0);
  }
  for (int l = 0; l < 2; l++) free(d[l]);
}

/* no sample: nothing runs, nothing is reported */
static bool none(void *user, int lane, const rc_model **m, rc_inputs *in, uint64_t *tag) {
  (void)user, (void)lane, (void)m, (void)in, (void)tag;
  return false;
}
static void never(void *user, int lane, uint64_t tag, const rc_data *d) {
  (void)user, (void)lane, (void)tag, (void)d;
  fail();
}
static void test_empty(void **state) {
  (void)state;
  rc_data *d[1] = {NULL};
  assert_int_equal(rc_lanes_run(1, d, none, never, NULL), 0);
}

/* samples handed out in order, and how many were handed out after each one
 * before it came back (its wait, in samples) */
typedef struct fair_run {
  const rc_model *m;
  uint64_t handed, n;
  uint64_t max_wait, sum_wait, back;
} fair_run;

static bool fair_next(void *user, int lane, const rc_model **m, rc_inputs *in, uint64_t *tag) {
  fair_run *f = user;
  (void)lane;
  if (f->handed >= f->n) return false;
  const uint64_t i = f->handed++;
  *m = f->m;
  /* alignments spread over one pitch, as a sweep draws them */
  *in = (rc_inputs){.z = f->m->pitch * ((double)((i * 0x9E3779B97F4A7C15ull) >> 11) * 0x1p-53 - 0.5),
                    .seed = 11,
                    .sample = i};
  *tag = i;
  return true;
}

static void fair_done(void *user, int lane, uint64_t tag, const rc_data *d) {
  fair_run *f = user;
  (void)lane, (void)d;
  const uint64_t wait = f->handed - 1 - tag;
  if (wait > f->max_wait) f->max_wait = wait;
  f->sum_wait += wait;
  f->back++;
}

/* no lane waits for the end of the range: groups of a kernel take turns and a
 * kernel keeps at most one part-filled group, so a sample comes back within a
 * few times the lanes' worth of later samples (a lane left in a full group
 * that never ran came back only when next() ran out: a sweep's batch waited
 * for it, and the ring of batches filled) */
static void test_no_lane_waits_for_the_end(void **state) {
  (void)state;
  const int widths[] = {4, 8};
  rc_model *m = rc_fixture_model(SCN "downshift_3_2_sweep.yaml", NULL, 0);
  rc_data *d[RC_LANES_MAX] = {NULL};
  for (int l = 0; l < RC_LANES_MAX; l++) assert_non_null(d[l] = calloc(1, sizeof *d[l]));
  for (int k = 0; k < 2; k++) {
    if (widths[k] == 8 && rc_lanes_width() != 8) continue;
    fair_run f = {.m = m, .n = 3000};
    const rc_lanes_opts o = {.width = widths[k]};
    rc_lanes_run_opts(RC_LANES_MAX, d, fair_next, fair_done, &f, NULL, &o);
    assert_int_equal(f.back, f.n);
    const double mean = (double)f.sum_wait / (double)f.n;
    print_message("width %d: a sample waits %.1f later samples on average, %llu at most\n",
                  widths[k], mean, (unsigned long long)f.max_wait);
    /* 64 lanes: each sample waits about the 63 others' turn */
    assert_true(mean < 2.0 * RC_LANES_MAX);
    assert_true(f.max_wait < 8 * RC_LANES_MAX);
  }
  for (int l = 0; l < RC_LANES_MAX; l++) free(d[l]);
  free(m);
}

static void test_engine_names(void **state) {
  (void)state;
  assert_int_equal(rc_engine_parse("lanes"), RC_ENGINE_LANES);
  assert_int_equal(rc_engine_parse("scalar"), RC_ENGINE_SCALAR);
  assert_int_equal(rc_engine_parse("lane"), -1);
  assert_int_equal(rc_engine_parse("scalars"), -1);
  assert_int_equal(RC_ENGINE_LANES, 0); /* a zeroed config runs lanes */
  assert_string_equal(rc_engine_name(RC_ENGINE_SCALAR), "scalar");
  assert_string_equal(rc_engine_name(RC_ENGINE_LANES), "lanes");
  assert_string_equal(rc_engine_name(RC_ENGINE_COUNT_), "?");
  assert_string_equal(rc_engine_name((rc_engine)-1), "?");
}

static int setup(void **state) {
  *state = make_pool();
  return 0;
}

static int teardown(void **state) {
  pool *p = *state;
  for (int c = 0; c < N_CASES; c++) free(p->m[c]);
  free(p);
  return 0;
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_cases_cover),
      cmocka_unit_test(test_lanes_equal_scalar),
      cmocka_unit_test(test_widths_equal_scalar),
      cmocka_unit_test(test_kernels_take_the_hot_phases),
      cmocka_unit_test(test_short_phases_share_vector_steps),
      cmocka_unit_test(test_clocked_run),
      cmocka_unit_test(test_steady_kernel_admission),
      cmocka_unit_test(test_timeout_in_steady_kernel),
      cmocka_unit_test(test_lane_count_clamped),
      cmocka_unit_test(test_refill_reuses_state),
      cmocka_unit_test(test_empty),
      cmocka_unit_test(test_no_lane_waits_for_the_end),
      cmocka_unit_test(test_engine_names),
  };
  return cmocka_run_group_tests(tests, setup, teardown);
}

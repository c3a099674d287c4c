/* test_lanes_p2.c - the P2 kernels' sure sides (core/rc_vec.h: rc_vslip_far,
 * rc_vstribeck_bounds) against the exact quotients on inputs at their
 * boundaries, and the P2 kernels against the scalar core where the Stribeck
 * number passes through all three branches (the divided path). */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/rc_lanes.h"
#include "core/rc_vec.h"
#include "lanes_check.h"
#include "util/rc_fixture.h"

#if RC_LANES_VECTOR
/* a fixed-seed generator: uniform in [0, 1) */
static uint64_t lcg = 0x9e3779b97f4a7c15ULL;
static double uni(void) {
  lcg = lcg * 6364136223846793005ULL + 1442695040888963407ULL;
  return (double)(lcg >> 11) * 0x1p-53;
}

/* x moved by k ulps (k may be negative) */
static double ulps(double x, int k) {
  for (; k > 0; k--) x = nextafter(x, INFINITY);
  for (; k < 0; k++) x = nextafter(x, -INFINITY);
  return x;
}

/* the controller's exact test: |w_sl - (w_tg*i)/i| <= d */
static bool slip_within(double w_sl, double w_tg, double i, double d) {
  volatile double q = w_tg * i;
  q = q / i;
  return fabs(w_sl - q) <= d;
}

/* x moved by about k ulps: k ulps for small k, else k*2^-52 relative (up
 * to 2^-38 for k = 16384: beyond the 2^-40 margins) */
static double near_x(double x, int k) {
  return k >= -40 && k <= 40 ? ulps(x, k) : x + x * ldexp((double)k, -52);
}

/* a random offset in ulps: within 40 half the time, else within 16384 */
static int offset(void) {
  return uni() < 0.5 ? (int)(uni() * 81.0) - 40 : (int)(uni() * 32769.0) - 16384;
}

/* lane 0 of a mask */
static bool lane0(rc_vm m) { return m[0] != 0; }

static bool far1(double w_sl, double w_tg, double d) {
  const rc_vd z = {0.0};
  return lane0(rc_vslip_far((z + w_sl) - (z + w_tg), z + w_tg, rc_vslip_near0(z + d, z + w_sl)));
}
#endif

/* "far for sure" never holds where the exact test fires: slips around d by a
 * few ulps of w_tg, over speeds and ratios, and the infinite/NaN cases */
static void test_slip_far_is_sure(void **state) {
  (void)state;
#if RC_LANES_VECTOR
  const double ds[] = {0.0, 1e-300, 1e-3, 0.05, 0.5, 3.0};
  long far_n = 0, exact_in = 0;
  for (int n = 0; n < 20000; n++) {
    const double d = ds[n % 6], w_sl = (uni() - 0.5) * 2000.0, i = 0.5 + 4.0 * uni();
    const double sgn = uni() < 0.5 ? -1.0 : 1.0;
    /* w_tg with w_sl - w_tg at d, give or take a few ulps of w_tg */
    const double w_tg = near_x(w_sl - sgn * d, offset());
    const bool far = far1(w_sl, w_tg, d);
    if (far) assert_false(slip_within(w_sl, w_tg, i, d));
    far_n += far;
    exact_in += slip_within(w_sl, w_tg, i, d);
    /* well outside: far for sure */
    assert_true(far1(w_sl, w_sl - sgn * (2.0 * d + 1e-6 * fabs(w_sl) + 1e-9), d));
  }
  /* the boundary inputs hit both sides of the exact test, and the sure test is
   * not simply "never" on them */
  assert_true(exact_in > 1000);
  assert_true(far_n > 1000);
  /* no sure side for infinite or NaN speeds */
  assert_false(far1(INFINITY, 0.0, 0.05));
  assert_false(far1(0.0, INFINITY, 0.05));
  assert_false(far1(0.0, -INFINITY, 0.05));
  assert_false(far1(NAN, 1.0, 0.05));
  assert_false(far1(1.0, NAN, 0.05));
  /* a huge gear speed (its product with i overflows): far, and the exact test
   * does not fire either */
  assert_true(far1(0.0, 1e308, 0.05));
  assert_false(slip_within(0.0, 1e308, 2.23, 0.05));
#else
  skip();
#endif
}

#if RC_LANES_VECTOR
/* lane 0 of rc_vstribeck_bounds */
static void bounds1(double S1, double S2, double F, double *lo, double *hi) {
  const rc_vd z = {0.0};
  rc_vd l, h;
  rc_vstribeck_bounds(z + S1, z + S2, z + F, &l, &h);
  *lo = l[0], *hi = h[0];
}

/* a sure side implies the branch of the exact S = a/F (rc_mu_stribeck's
 * selects: S <= S1 first, then S >= S2) */
static void check_sure(double a, double F, double S1, double S2, long *n_lo, long *n_hi) {
  double lo, hi;
  bounds1(S1, S2, F, &lo, &hi);
  volatile double S = a;
  S = S / F;
  if (a <= lo) {
    assert_true(S <= S1);
    ++*n_lo;
  }
  if (a >= hi) {
    assert_false(S <= S1);
    assert_true(S >= S2);
    ++*n_hi;
  }
}
#endif

/* the sure sides of the Stribeck number at S1*F and S2*F within a few ulps,
 * over forces and thresholds, and the cases with no sure side */
static void test_stribeck_bounds_are_sure(void **state) {
  (void)state;
#if RC_LANES_VECTOR
  long n_lo = 0, n_hi = 0, lo_far = 0, hi_far = 0;
  for (int n = 0; n < 20000; n++) {
    const double F = ldexp(0.5 + uni(), (int)(uni() * 40.0) - 10);
    const double S1 = ldexp(0.5 + uni(), -(int)(uni() * 30.0));
    const double S2 = S1 * (1.01 + 20.0 * uni());
    check_sure(near_x(S1 * F, offset()), F, S1, S2, &n_lo, &n_hi);
    check_sure(near_x(S2 * F, offset()), F, S1, S2, &n_lo, &n_hi);
    /* well inside either side: sure */
    double lo, hi;
    bounds1(S1, S2, F, &lo, &hi);
    lo_far += 0.5 * S1 * F <= lo;
    hi_far += 2.0 * S2 * F >= hi;
  }
  assert_true(n_lo > 1000 && n_hi > 1000);
  assert_int_equal(lo_far, 20000);
  assert_int_equal(hi_far, 20000);
  /* no sure side: no force, a negative or NaN one, an infinite or subnormal
   * bound, a threshold 0, S1 not below S2 */
  const double none[][3] = {{0.5, 5.0, 0.0},      {0.5, 5.0, -100.0}, {0.5, 5.0, NAN},
                            {0.5, 5.0, INFINITY}, {0.5, 5.0, 1e-310}, {0.0, 5.0, 100.0},
                            {5.0, 5.0, 100.0},    {NAN, 5.0, 100.0},  {0.5, 1e308, 1e10}};
  for (size_t c = 0; c < sizeof none / sizeof none[0]; c++) {
    double lo, hi;
    bounds1(none[c][0], none[c][1], none[c][2], &lo, &hi);
    const bool lo_none = c != 6 && c != 8; /* S1 = S2 and a huge S2 keep lo */
    if (lo_none) assert_true(isnan(lo));
    if (c != 5) assert_true(isnan(hi)); /* S1 = 0 keeps hi */
  }
  /* NaN and infinite a: never lo; infinite a is hi (S = inf >= S2) */
  double lo, hi;
  bounds1(0.5, 5.0, 100.0, &lo, &hi);
  assert_false(NAN <= lo || NAN >= hi);
  assert_false(INFINITY <= lo);
  assert_true(INFINITY >= hi);
#else
  skip();
#endif
}

/* ---- the kernels against the scalar core ---- */

#define N_Z 8

typedef struct src {
  const rc_model *m;
  int next, mismatches;
  rc_result ref[N_Z];
} src;

static rc_inputs input(const rc_model *m, int k) {
  return (rc_inputs){.z = -m->pitch / 2 + m->pitch * (k + 0.5) / N_Z, .seed = 3,
                     .sample = (uint64_t)k};
}

static bool next(void *user, int lane, const rc_model **m, rc_inputs *in, uint64_t *tag) {
  src *s = user;
  (void)lane;
  if (s->next >= N_Z) return false;
  *m = s->m;
  *in = input(s->m, s->next);
  *tag = (uint64_t)s->next++;
  return true;
}

static void done(void *user, int lane, uint64_t tag, const rc_data *d) {
  src *s = user;
  (void)lane;
  if (!rc_lanes_same_bits(&d->res, &s->ref[tag])) s->mismatches++;
}

/* the P2 steps of one scalar run in each Stribeck branch (S <= S1, between,
 * S >= S2), from the plant state before each step */
static void stribeck_branches(const rc_model *m, long n[3]) {
  rc_data *d = calloc(1, sizeof *d);
  assert_non_null(d);
  rc_inputs in = input(m, 0);
  rc_sim_reset(m, &in, d);
  while (true) {
    if (d->plant.phase == RC_PHASE_P2 && d->F > m->F_fric_c) {
      const double w_sl = rc_pwl_value(&m->w_cc, (double)d->step * m->dt) / m->i_cg;
      const double S = m->stribeck_k * fabs(w_sl - d->plant.w_tg) / (d->F - m->F_fric_c);
      n[S <= m->S1 ? 0 : S >= m->S2 ? 2 : 1]++;
    }
    if (rc_sim_step(m, d, NULL) != RC_OUTCOME_NONE) break;
  }
  free(d);
}

/* with S1, S2 low enough that the cone's Stribeck number crosses both during
 * P2, the ramp and the steady kernels take the divided path: every result
 * field equals the scalar core's bit for bit, 4 and 8 lanes a vector */
static void test_kernels_on_every_stribeck_branch(void **state) {
  (void)state;
  const char *sets[] = {"synchronizer.S1=1e-5", "synchronizer.S2=5e-5"};
  src *s = calloc(1, sizeof *s);
  assert_non_null(s);
  rc_model *m = rc_fixture_model(RC_DOWNSHIFT, sets, RC_NSETS(sets));
  s->m = m;
  long n[3] = {0, 0, 0};
  stribeck_branches(m, n);
  assert_true(n[0] > 100 && n[1] > 100 && n[2] > 100);
  rc_data *d = calloc(1, sizeof *d);
  assert_non_null(d);
  for (int k = 0; k < N_Z; k++) {
    rc_inputs in = input(m, k);
    rc_run(m, &in, d, NULL);
    s->ref[k] = d->res;
  }
  free(d);
  rc_data *ld[RC_LANES_MAX] = {NULL};
  for (int l = 0; l < RC_LANES_MAX; l++) assert_non_null(ld[l] = calloc(1, sizeof *ld[l]));
  const int widths[] = {4, 0}, lanes[] = {8, 64};
  for (int wi = 0; wi < 2; wi++)
    for (int li = 0; li < 2; li++) {
      s->next = 0, s->mismatches = 0;
      rc_lanes_stats st;
      const rc_lanes_opts o = {.width = widths[wi]};
      rc_lanes_run_opts(lanes[li], ld, next, done, s, &st, &o);
      assert_int_equal(s->mismatches, 0);
      if (RC_LANES_VECTOR) {
        assert_true(st.p2_steady_steps > 1000);
        assert_true(st.p2_steps - st.p2_steady_steps > 1000);
      }
    }
  for (int l = 0; l < RC_LANES_MAX; l++) free(ld[l]);
  free(m);
  free(s);
}

/* ---- the ramp's end inside the every-step ramp kernel ----
 *
 * In the shipped scenarios the SYNC ramp ends at I_sync = 1 A, the valve
 * table's last point: the kernel's valve segment (0.8, 1) A is open at 1 A, so
 * the ramp's end sample is always a scalar step, and a ramp end the kernel
 * takes early is a table lookup off the segment (a scalar step again). Here
 * I_sync = 0.9 A lies inside the segment of the ramp's last samples, so the
 * kernel takes the end sample itself, and each plant step around it is
 * compared with the scalar core. Two ramp timings:
 *   t_ramp = 0.02 s + 1e-12 s: n_ramp = 2000 samples (rc_steps rounds within
 *     1e-9), and the ramp's fraction (t - t_state)/t_ramp at the 2000th sample
 *     is 1 - 5e-11: a ramp end taken late gives a current 1.5e-11 A low there;
 *   t_ramp = 0.02 s (the default): the fraction there is 1 within an ulp, a
 *     late end changes no current, only which kernel takes the steps after it
 *     (the ramp kernel hands a lane on at the first step past its end that
 *     keeps the current: one sample late that is the same step, 2 or more
 *     late it is later);
 * and the command after 0 .. 21 steps, so that the lanes of one vector reach
 * the end at different steps. An end taken early is a current jump to
 * I_sync inside the segment, in both timings. */

#define N_LAG 8  /* command delays */
#define N_CUT 13 /* runs cut after the steps s_e - 6 .. s_e + 6 */
#define N_RAMP_RUNS (2 * N_LAG * (N_CUT + 1))

typedef struct ramp_src {
  int next, n;
  int mismatches[2];      /* runs unlike the scalar core's, of each timing */
  rc_model *m[N_RAMP_RUNS];
  rc_inputs in[N_RAMP_RUNS];
  rc_data *ref;           /* the scalar core's end state of each run */
  int timing[N_RAMP_RUNS]; /* 0: t_ramp 0.02 s + 1e-12 s, 1: 0.02 s */
  long s_e[N_RAMP_RUNS];  /* the step of the ramp's end sample */
  int delta[N_RAMP_RUNS]; /* the run cut after step s_e + delta (N_CUT: not cut) */
} ramp_src;

static bool ramp_next(void *user, int lane, const rc_model **m, rc_inputs *in, uint64_t *tag) {
  ramp_src *s = user;
  (void)lane;
  if (s->next >= s->n) return false;
  *m = s->m[s->next];
  *in = s->in[s->next];
  *tag = (uint64_t)s->next++;
  return true;
}

/* the end state against the scalar core's: the result and the run state */
static void ramp_done(void *user, int lane, uint64_t tag, const rc_data *d) {
  ramp_src *s = user;
  (void)lane;
  const rc_data *r = &s->ref[tag];
  const char *diff = rc_lanes_state_diff(d, r);
  if (!rc_lanes_same_bits(&d->res, &r->res)) diff = diff ? diff : "res";
  if (!diff) return;
  if (s->mismatches[0] + s->mismatches[1] < 4)
    print_message("run %d (t_ramp %s, ramp end at step %ld, cut after s_e%+d): %s differs\n",
                  (int)tag, s->timing[tag] ? "0.02" : "0.02+1e-12", s->s_e[tag], s->delta[tag],
                  diff);
  s->mismatches[s->timing[tag]]++;
}

/* the scalar run of m: the step s_e of the ramp's end sample (SYNC, sample
 * j_state + n_ramp), the ramp fraction's formula there, and the first step
 * s_x after which the lane is not in P2 with SYNC; checks what makes the ramp
 * end the kernel's: the current jumps to I_sync at s_e from inside the valve
 * segment (0.8, 1) A that holds I_sync too, and P2 lasts long past it */
static void ramp_end_of(const rc_model *m, long *s_e, long *s_x, double *f_end) {
  rc_data *d = calloc(1, sizeof *d);
  assert_non_null(d);
  rc_inputs in = {.z = 0.0};
  rc_sim_reset(m, &in, d);
  *s_e = -1, *s_x = -1;
  double I_before = NAN;
  for (;;) {
    const long k = d->step;
    const bool end = d->ctrl.state == RC_CTRL_SYNC && d->ctrl_due == 0 &&
                     d->ctrl.n_samples - d->ctrl.j_state == m->n_ramp;
    if (end) {
      *s_e = k;
      *f_end = ((double)k * m->dt - d->ctrl.t_state) / m->t_ramp;
      I_before = d->I;
    }
    assert_int_equal(rc_sim_step(m, d, NULL), RC_OUTCOME_NONE);
    if (end) {
      assert_true(d->I == m->I_sync && I_before < m->I_sync);
      assert_true(I_before > m->table_I[5] && m->I_sync < m->table_I[6]);
    }
    if (*s_e >= 0 && !(d->plant.phase == RC_PHASE_P2 && d->ctrl.state == RC_CTRL_SYNC)) {
      *s_x = k;
      break;
    }
  }
  free(d);
  assert_true(*s_e > 0 && *s_x - *s_e > 1000);
}

/* the runs: every (timing, delay) cut after each step of s_e - 6 .. s_e + 6
 * and not cut; s->ref the scalar core's end states; the steps from the second
 * past the ramp's end to the one that leaves P2, of the uncut runs, in *steady */
static void ramp_runs(ramp_src *s, long *steady) {
  static const char *const t_ramps[] = {"controller.sync.t_ramp=0.020000000001",
                                        "controller.sync.t_ramp=0.02"};
  static const int lags[N_LAG] = {0, 1, 2, 3, 5, 8, 13, 21};
  s->n = 0;
  *steady = 0;
  rc_data *d = calloc(1, sizeof *d);
  assert_non_null(d);
  for (int a = 0; a < 2; a++)
    for (int l = 0; l < N_LAG; l++) {
      char t_cmd[64];
      snprintf(t_cmd, sizeof t_cmd, "scenario.t_cmd=%.17g", lags[l] * 1e-5);
      const char *sets[] = {"controller.sync.I_sync=0.9", t_ramps[a], t_cmd};
      rc_model *m = rc_fixture_model(RC_DOWNSHIFT, sets, RC_NSETS(sets));
      assert_int_equal(m->n_ramp, 2000);
      long s_e, s_x;
      double f_end;
      ramp_end_of(m, &s_e, &s_x, &f_end);
      if (a == 0) assert_true(f_end < 1.0 - 4e-11 && f_end > 1.0 - 6e-11);
      if (a == 1) assert_true(fabs(f_end - 1.0) <= 4 * DBL_EPSILON);
      *steady += s_x - (s_e + 2);
      for (int c = 0; c <= N_CUT; c++) {
        const int i = s->n++;
        s->m[i] = malloc(sizeof *m);
        assert_non_null(s->m[i]);
        *s->m[i] = *m;
        s->timing[i] = a, s->s_e[i] = s_e, s->delta[i] = N_CUT;
        if (c < N_CUT) {
          /* the n_max timer ends the run after step s_e + delta (the
           * command at step n_request) */
          s->delta[i] = c - N_CUT / 2;
          s->m[i]->n_max = s_e + s->delta[i] + 1 - m->n_request;
        }
        s->in[i] = (rc_inputs){.z = 0.5e-3 * i, .seed = 5, .sample = (uint64_t)i};
        rc_run(s->m[i], &s->in[i], d, NULL);
        if (c < N_CUT) assert_int_equal(d->step, s_e + s->delta[i] + 1);
        s->ref[i] = *d;
      }
      free(m);
    }
  free(d);
}

/* the uncut runs of s into u (the models shared) */
static void ramp_whole(const ramp_src *s, ramp_src *u) {
  u->n = 0;
  for (int i = 0; i < s->n; i++)
    if (s->delta[i] == N_CUT) {
      const int k = u->n++;
      u->m[k] = s->m[i], u->in[k] = s->in[i], u->ref[k] = s->ref[i];
      u->timing[k] = s->timing[i], u->s_e[k] = s->s_e[i], u->delta[k] = N_CUT;
    }
}

/* the ramp's end sample, and the steps around it, inside the every-step ramp
 * kernel: each run cut after each step from 6 before the end to 6 after it
 * (its end state: the plant, actuator and controller state after that step)
 * and each whole run equal the scalar core bit for bit, 4 and 8 lanes a
 * vector, 8 and 64 lanes in flight; and the steady kernel takes over at the
 * second step past the ramp's end at the latest (the first is the ramp
 * kernel's exit, a scalar step), not before the first, and keeps every P2
 * step up to the one that synchronizes */
static void test_ramp_end_inside_kernel(void **state) {
  (void)state;
  ramp_src *s = calloc(1, sizeof *s), *u = calloc(1, sizeof *u);
  assert_true(s && u);
  s->ref = calloc(N_RAMP_RUNS, sizeof *s->ref);
  u->ref = calloc(2 * N_LAG, sizeof *u->ref);
  assert_true(s->ref && u->ref);
  long steady = 0;
  ramp_runs(s, &steady);
  assert_int_equal(s->n, N_RAMP_RUNS);
  ramp_whole(s, u);
  assert_int_equal(u->n, 2 * N_LAG);
  rc_data *ld[RC_LANES_MAX] = {NULL};
  for (int l = 0; l < RC_LANES_MAX; l++) assert_non_null(ld[l] = calloc(1, sizeof *ld[l]));
  const int widths[] = {4, 0}, lanes[] = {8, 64};
  int bad[2] = {0, 0};
  long steady_run[2] = {0, 0};
  for (int wi = 0; wi < 2; wi++) {
    const rc_lanes_opts o = {.width = widths[wi]};
    rc_lanes_stats st;
    for (int li = 0; li < 2; li++) {
      s->next = 0, s->mismatches[0] = s->mismatches[1] = 0;
      rc_lanes_run_opts(lanes[li], ld, ramp_next, ramp_done, s, &st, &o);
      bad[0] += s->mismatches[0], bad[1] += s->mismatches[1];
    }
    /* the whole runs alone: the steady kernel's steps */
    u->next = 0;
    rc_lanes_run_opts(8, ld, ramp_next, ramp_done, u, &st, &o);
    steady_run[wi] = st.p2_steady_steps;
    print_message("steady kernel, %d lanes a vector: %ld steps; from the second step past the "
                  "ramp's end: %ld\n", st.width, st.p2_steady_steps, steady);
  }
  print_message("runs unlike the scalar core's: t_ramp 0.02 s + 1e-12 s %d, 0.02 s %d (of %d "
                "each); whole runs alone %d, %d\n", bad[0], bad[1], 2 * N_RAMP_RUNS,
                u->mismatches[0], u->mismatches[1]);
  assert_int_equal(bad[0] + bad[1] + u->mismatches[0] + u->mismatches[1], 0);
  if (RC_LANES_VECTOR)
    for (int wi = 0; wi < 2; wi++) {
      assert_true(steady_run[wi] >= steady);
      assert_true(steady_run[wi] <= steady + u->n);
    }
  for (int l = 0; l < RC_LANES_MAX; l++) free(ld[l]);
  for (int i = 0; i < s->n; i++) free(s->m[i]);
  free(u->ref), free(u), free(s->ref), free(s);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_slip_far_is_sure),
      cmocka_unit_test(test_stribeck_bounds_are_sure),
      cmocka_unit_test(test_kernels_on_every_stribeck_branch),
      cmocka_unit_test(test_ramp_end_inside_kernel),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

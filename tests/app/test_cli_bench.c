/* test_cli_bench.c - `railcal bench`'s per-kernel figures (app/rc_cli_bench.c): the costs from hand-counted ticks, the shares adding up to 100 %, the sum beside the CPU time, the busy warning. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "app/rc_cli_bench.h"
#include "util/rc_cli_fixture.h"

/* a clocked run counted by hand (in rc_lanes_stats' kernel order P2 ramp, P1,
 * P3, P4, steady; FLY none): lane-steps 400k, 200k, 100k, 100k, 600k of 2 000k plant
 * steps (so 600k scalar steps), ticks 4.0M, 3.0M, 2.0M, 3.0M, 1.2M in the
 * kernels and 19.2M in all (6.0M outside them). At 0.5 ns a tick: 5, 7.5,
 * 10, 15, 1 ns a lane-step in the kernels, 5 ns a scalar step, 9.6 ms in all */
static rc_lanes_stats hand_run(void) {
  rc_lanes_stats st = {0};
  st.steps = 2000000;
  st.p2_steps = 1000000, st.p2_steady_steps = 600000;
  st.p1_steps = 200000, st.p3_steps = 100000, st.p4_steps = 100000;
  const uint64_t ticks[5] = {4000000, 3000000, 2000000, 3000000, 1200000};
  for (int k = 0; k < 5; k++) st.kernel_ticks[k] = ticks[k];
  st.ticks = 19200000;
  return st;
}

/* what rc_bench_print_kernels prints (malloc'd) */
static char *printed(const rc_bench_kernels *k, double unclocked_s, long round, long rounds,
                     long busy) {
  FILE *f = tmpfile();
  assert_non_null(f);
  rc_bench_print_kernels(f, k, unclocked_s, round, rounds, busy);
  long n = ftell(f);
  assert_true(n > 0);
  rewind(f);
  char *text = calloc((size_t)n + 1, 1);
  assert_non_null(text);
  assert_int_equal(fread(text, 1, (size_t)n, f), (size_t)n);
  fclose(f);
  return text;
}

/* the line of text that starts with prefix (a static copy), NULL when none */
static const char *bench_line(const char *text, const char *prefix) {
  static char line[4096];
  for (const char *p = text; p && *p; p = strchr(p, '\n') ? strchr(p, '\n') + 1 : NULL) {
    if (strncmp(p, prefix, strlen(prefix)) == 0) {
      const char *e = strchr(p, '\n');
      size_t n = e ? (size_t)(e - p) : strlen(p);
      if (n >= sizeof line) n = sizeof line - 1;
      memcpy(line, p, n);
      line[n] = '\0';
      return line;
    }
  }
  return NULL;
}

/* the shares of the "lanes time per kernel:" line: their count and sum, each
 * into share[] in print order (P1, P2, steady, P3, FLY, P4, scalar) */
static int shares_of(const char *text, double share[RC_BENCH_PARTS], double *sum) {
  const char *line = bench_line(text, "lanes time per kernel:");
  assert_non_null(line);
  int n = 0;
  *sum = 0.0;
  for (const char *p = line; (p = strstr(p, " %")) != NULL; p += 2) {
    const char *q = p;
    while (q > line && (q[-1] == '.' || (q[-1] >= '0' && q[-1] <= '9'))) q--;
    assert_true(q < p);
    assert_true(n < RC_BENCH_PARTS);
    share[n] = strtod(q, NULL);
    *sum += share[n++];
  }
  return n;
}

/* each part's ns a lane-step is its ticks x ns a tick over its lane-steps;
 * the sum is every tick of the run, the kernels' and the scalar steps' */
static void test_costs_by_hand(void **state) {
  (void)state;
  const rc_lanes_stats st = hand_run();
  const rc_bench_kernels k = rc_bench_kernel_costs(&st, 0.5, 9.6e-3, 9.6e-3);
  const double want[RC_BENCH_PARTS] = {5.0, 7.5, 10.0, 15.0, 1.0, NAN, 5.0};
  const long steps[RC_BENCH_PARTS] = {400000, 200000, 100000, 100000, 600000, 0, 600000};
  for (int p = 0; p < RC_BENCH_PARTS; p++) {
    assert_int_equal(k.lane_steps[p], steps[p]);
    if (isnan(want[p]))
      assert_true(isnan(k.ns[p]));
    else
      assert_close(k.ns[p], want[p], 1e-12);
  }
  assert_close(k.sum_s, 9.6e-3, 1e-15);
  assert_int_equal(k.steps, 2000000);
  /* a kernel that took no step has no cost (printed "-"), not 0/0 */
  rc_lanes_stats none = st;
  none.p3_steps = 0, none.kernel_ticks[2] = 0, none.ticks -= 2000000;
  const rc_bench_kernels kn = rc_bench_kernel_costs(&none, 0.5, 8.6e-3, 8.6e-3);
  assert_true(isnan(kn.ns[2]));
  assert_close(kn.ns[6], 3.0e6 / 700000, 1e-12); /* 6.0M ticks over 700k steps */
  char *text = printed(&kn, 8.6e-3, 1, 1, 0);
  want_has(text, "P3 -,");
  want_has(text, "P3 0.0 %");
  want_has(text, "FLY -,");
  free(text);
  /* FLY steps: 100k lane-steps in 1.6M ticks (0.8 ms: 8 ns each) taken from
   * the scalar part, which keeps 500k steps in its 6.0M ticks (6 ns each) */
  rc_lanes_stats fly = st;
  fly.fly_steps = 100000, fly.kernel_ticks[5] = 1600000, fly.ticks += 1600000;
  const rc_bench_kernels kf = rc_bench_kernel_costs(&fly, 0.5, 10.4e-3, 10.4e-3);
  assert_int_equal(kf.lane_steps[5], 100000);
  assert_close(kf.ns[5], 8.0, 1e-12);
  assert_int_equal(kf.lane_steps[6], 500000);
  assert_close(kf.ns[6], 6.0, 1e-12);
  assert_close(kf.sum_s, 10.4e-3, 1e-15);
  text = printed(&kf, 10.4e-3, 1, 1, 0);
  want_has(text, "P3 10.00, FLY 8.00, P4 15.00; scalar steps and scheduling 6.00");
  free(text);
}

/* the printed lines: ns a lane-step as computed, the shares exact to their
 * tenth and adding up to 100.0, the sum beside the CPU time, the wall time
 * and the lanes row; no warning on a run that had its core */
static void test_printed_costs_add_up(void **state) {
  (void)state;
  const rc_lanes_stats st = hand_run();
  const rc_bench_kernels k = rc_bench_kernel_costs(&st, 0.5, 9.6e-3, 9.65e-3);
  char *text = printed(&k, 9.5e-3, 2, 3, 1);
  want_has(text, "lanes ns per lane-step: P1 7.50, P2 5.00, steady 1.00, P3 10.00, FLY -, "
                 "P4 15.00; scalar steps and scheduling 5.00 (the clocked run of round 2 of 3");
  /* shares of 9.6 ms: P1 1.5, P2 2.0, steady 0.6, P3 1.0, FLY 0, P4 1.5, scalar 3.0 ms */
  const double exact[RC_BENCH_PARTS] = {15.625, 20.8333, 6.25, 10.4167, 0.0, 15.625, 31.25};
  double share[RC_BENCH_PARTS], sum;
  assert_int_equal(shares_of(text, share, &sum), RC_BENCH_PARTS);
  assert_close(sum, 100.0, 1e-9);
  for (int p = 0; p < RC_BENCH_PARTS; p++) assert_true(fabs(share[p] - exact[p]) <= 0.1);
  /* 9.6 ms over 2M steps = 4.80 ns; the lanes row 9.5 ms = 4.75 ns; CPU
   * 9.6 of 9.65 ms wall = 99.5 % of a core; +1.1 % over the unclocked */
  want_has(text, "ns x lane-steps 9.600 ms = 4.80 ns a sample-step; the clocked run's CPU time "
                 "9.600 ms (wall 9.650 ms, a core 99.5 % of it; 1 of 3 rounds busy); the lanes "
                 "row 4.75 ns (the clocked run +1.1 % CPU time over it)");
  assert_null(strstr(text, "warning"));
  free(text);
}

/* shares of uneven parts still add up to 100.0 as printed: ticks from a fixed
 * recurrence, 200 cases */
static void test_shares_always_100(void **state) {
  (void)state;
  uint64_t x = 12345;
  for (int c = 0; c < 200; c++) {
    rc_lanes_stats st = hand_run();
    st.ticks = 0;
    for (int k = 0; k < 5; k++) {
      x = x * 6364136223846793005u + 1442695040888963407u;
      st.kernel_ticks[k] = (x >> 40) % 1000003 + (c % 7 == k ? 0 : 1);
      st.ticks += st.kernel_ticks[k];
    }
    st.ticks += (x >> 20) % 99991;
    const rc_bench_kernels k = rc_bench_kernel_costs(&st, 0.37, 1.0, 1.0);
    char *text = printed(&k, 1.0, 1, 1, 0);
    double share[RC_BENCH_PARTS], sum;
    assert_int_equal(shares_of(text, share, &sum), RC_BENCH_PARTS);
    assert_close(sum, 100.0, 1e-9);
    free(text);
  }
}

/* the busy warning: the run had a core for less than 97 % of its wall time
 * (CPU and wall given, not measured); at 97 % and above there is none */
static void test_busy_warning(void **state) {
  (void)state;
  const rc_lanes_stats st = hand_run();
  const struct {
    double cpu_over_wall;
    bool warns;
  } cases[] = {{0.50, true}, {0.90, true}, {0.969, true}, {0.971, false}, {0.999, false},
               {1.0, false}};
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    /* the sum is the wall time (ticks run on while the thread waits) */
    const double wall = 9.6e-3, cpu = cases[i].cpu_over_wall * wall;
    const rc_bench_kernels k = rc_bench_kernel_costs(&st, 0.5, cpu, wall);
    char *text = printed(&k, cpu, 1, 3, 0);
    const char *w = bench_line(text, "lanes warning: the machine was busy");
    if (cases[i].warns) {
      assert_non_null(w);
      assert_non_null(strstr(w, "not reliable"));
      char share[32];
      snprintf(share, sizeof share, "for %.1f %% of its wall time", 100.0 * cases[i].cpu_over_wall);
      want_has(w, share);
    } else {
      assert_null(strstr(text, "warning"));
    }
    free(text);
  }
}

/* a run that had its core but whose ticks do not add up to its CPU time (a
 * tick clock off pace): its own warning, not the busy one */
static void test_sum_off_warning(void **state) {
  (void)state;
  const rc_lanes_stats st = hand_run();
  /* 9.6 ms of ticks against 10.4 ms of CPU in 10.5 ms wall: 7.7 % short */
  const rc_bench_kernels k = rc_bench_kernel_costs(&st, 0.5, 10.4e-3, 10.5e-3);
  char *text = printed(&k, 10.4e-3, 1, 1, 0);
  const char *w = bench_line(text, "lanes warning:");
  assert_non_null(w);
  assert_null(strstr(w, "busy"));
  want_has(w, "add up to 9.600 ms, -7.7 % off the clocked run's CPU time 10.400 ms");
  want_has(w, "not reliable");
  free(text);
  /* 2 % off: within the tolerance */
  const rc_bench_kernels ok = rc_bench_kernel_costs(&st, 0.5, 9.8e-3, 9.8e-3);
  text = printed(&ok, 9.8e-3, 1, 1, 0);
  assert_null(strstr(text, "warning"));
  free(text);
}

/* the real command: the lines are there, from one of its rounds, the shares
 * add up to 100.0 */
static void test_bench_command(void **state) {
  rc_fx *fx = *state;
  rc_cmd *c = RUN(fx, "bench", "--runs", "6", "--rounds", "2", "--lanes", "8");
  want_exit(c, 0);
  want_has(c->out, "lanes ns per lane-step: P1 ");
  const char *line = bench_line(c->out, "lanes ns per lane-step:");
  assert_true(strstr(line, "round 1 of 2") || strstr(line, "round 2 of 2"));
  double share[RC_BENCH_PARTS], sum;
  assert_int_equal(shares_of(c->out, share, &sum), RC_BENCH_PARTS);
  assert_close(sum, 100.0, 1e-9);
  want_has(c->out, "lanes sum: ns x lane-steps ");
  want_has(c->out, " of 2 rounds busy");
}

static int teardown(void **state) { return fx_teardown(state); }

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_costs_by_hand),
      cmocka_unit_test(test_printed_costs_add_up),
      cmocka_unit_test(test_shares_always_100),
      cmocka_unit_test(test_busy_warning),
      cmocka_unit_test(test_sum_off_warning),
      cmocka_unit_test_setup_teardown(test_bench_command, fx_setup, teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

/* rc_cli_bench.c - `railcal bench`: both engines and the latency floor on one thread. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <limits.h>
#include <time.h>
#include <unistd.h>
#if defined(__x86_64__)
#include <x86intrin.h>
#endif

#include "app/rc_cli.h"
#include "core/rc_bench_floor.h"
#include "core/rc_lanes.h"

static const rc_cli_opt rc_bench_cli_opts[] = {
    RC_CLI_VALUE("--runs", "N"),
    RC_CLI_VALUE("--rounds", "R"),
    RC_CLI_VALUE("--lanes", "W"),
    RC_CLI_MANY("--set", "k=v"),
};
static const rc_cli_spec rc_bench_cli_spec = RC_CLI_SPEC("bench", "[FILE]", rc_bench_cli_opts);

static const char rc_bench_usage[] =
    "\n"
    "Runs N simulations (default 200) of FILE (default\n"
    "params/scenarios/downshift_3_2_supervisor.yaml, or where railcal is installed\n"
    "BIN/../share/railcal/params/scenarios/...) on one thread, trace off,\n"
    "with z spread evenly over one pitch, with each engine: scalar (one run at a\n"
    "time, the reference) and lanes (W runs in flight, stepped 4 at a time by\n"
    "vector kernels for the hot phases, 8 at a time where the CPU has AVX-512).\n"
    "Prints, per engine,\n"
    "samples per second and sample-steps per second (plant steps, controller and\n"
    "metrics included), and beside them the rate of the minimal loop: the bare\n"
    "arithmetic of one speed-synchronization step on one dependent chain (the\n"
    "latency floor of a step) and on 32 independent chains (as many as the lanes\n"
    "hold: the throughput bound). The engines and the loop take\n"
    "turns R times (default 3); each figure is the best of its R rounds, in CPU\n"
    "time of the thread (the time it waits for a core on a busy machine is not\n"
    "counted). Last, the share of the steps the lane engine ran in its vector\n"
    "kernels (the rest are scalar steps), and how many lanes each kernel's vector\n"
    "steps carried on average (of 4), and what a lane-step costs in each kernel\n"
    "(ns, best of the R rounds of one more lane run that reads the time-stamp\n"
    "counter around every kernel run, its ticks scaled to the run's CPU time;\n"
    "the scalar steps' figure holds the scheduling too). Sweeps read no clock.\n"
    "\n"
    "options:\n"
    "  --runs N              number of simulations (default 200)\n"
    "  --rounds R            rounds of the comparison (default 3)\n"
    "  --lanes W             lanes in flight of the lane engine, 1 to 64 (default 32)\n"
    "  --set key.path=value  override one parameter (repeatable)\n"
    "  -h, --help            this text\n";

/* the thread's CPU time: on a shared machine the time the bench waits for a
 * core is not the engines' */
static double rc_now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* the per-kernel clock of the lane engine's clocked round: the time-stamp
 * counter where there is one (a few ns a read), else the monotonic clock in ns */
static uint64_t rc_bench_ticks(void) {
#if defined(__x86_64__)
  return __rdtsc();
#else
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
#endif
}

/* the lane engine's cost per lane-step in each kernel (P2 ramp, P1, P3, P4,
 * P2 steady) and per scalar step (the steps outside the kernels, with the
 * scheduling) from one clocked run, in ns: the best of the rounds in best[] */
typedef struct rc_bench_kernel_ns {
  double ns[6];
  double overhead; /* the clocked run's CPU time over the unclocked best */
} rc_bench_kernel_ns;

static void rc_bench_kernel_cost(const rc_lanes_stats *st, double ns_per_tick, double *best) {
  const long lane_steps[5] = {st->p2_steps - st->p2_steady_steps, st->p1_steps, st->p3_steps,
                              st->p4_steps, st->p2_steady_steps};
  long in_kernels = 0;
  uint64_t ticks_in = 0;
  for (int k = 0; k < 5; k++) {
    in_kernels += lane_steps[k], ticks_in += st->kernel_ticks[k];
    const double ns = (double)st->kernel_ticks[k] * ns_per_tick / (double)lane_steps[k];
    if (lane_steps[k] > 0 && ns < best[k]) best[k] = ns;
  }
  const long scalar_steps = st->steps - in_kernels;
  const double ns = (double)(st->ticks - ticks_in) * ns_per_tick / (double)scalar_steps;
  if (scalar_steps > 0 && ns < best[5]) best[5] = ns;
}

/* the bench's samples: z evenly over one pitch, so the mix of alignments is a
 * sweep's */
typedef struct rc_bench_src {
  const rc_model *m;
  long runs, next, engaged;
} rc_bench_src;

static rc_inputs rc_bench_input(const rc_model *m, long k, long runs) {
  return (rc_inputs){.z = -m->pitch / 2 + m->pitch * ((double)k + 0.5) / (double)runs,
                     .seed = 1, .sample = (uint64_t)k};
}

static bool rc_bench_next(void *user, int lane, const rc_model **m, rc_inputs *in,
                          uint64_t *tag) {
  rc_bench_src *s = user;
  (void)lane;
  if (s->next >= s->runs) return false;
  *m = s->m;
  *in = rc_bench_input(s->m, s->next, s->runs);
  *tag = (uint64_t)s->next++;
  return true;
}

static void rc_bench_done(void *user, int lane, uint64_t tag, const rc_data *d) {
  rc_bench_src *s = user;
  (void)lane, (void)tag;
  s->engaged += d->res.outcome == RC_OUTCOME_ENGAGED;
}

/* one clocked lane run of the bench's samples: the cost per kernel into kn
 * (the best so far), its CPU time into *best (the best so far) */
static void rc_bench_clocked(const rc_model *m, long runs, long w, rc_data *const *lane_d,
                             rc_bench_kernel_ns *kn, double *best) {
  rc_bench_src src = {.m = m, .runs = runs};
  rc_lanes_stats st;
  const double c0 = rc_now();
  rc_lanes_run_clocked((int)w, lane_d, rc_bench_next, rc_bench_done, &src, &st, rc_bench_ticks);
  const double c1 = rc_now();
  if (c1 - c0 < *best) *best = c1 - c0;
  /* ticks to ns by the run's CPU time: the ticks a busy machine's other
   * threads take are spread over the kernels as their time is */
  if (st.ticks > 0) rc_bench_kernel_cost(&st, 1e9 * (c1 - c0) / (double)st.ticks, kn->ns);
}

#ifndef RAILCAL_BIN_TO_PARAMS
#define RAILCAL_BIN_TO_PARAMS "../share/railcal/params"
#endif

/* the default scenario: params/scenarios/... from a clone, else the installed
 * share/railcal/params beside the executable (bin/../share/railcal/params);
 * false with the error printed when neither is there */
static bool rc_bench_default(char *buf, size_t size, const char *rel) {
  if (access(rel, R_OK) == 0) {
    snprintf(buf, size, "%s", rel);
    return true;
  }
  char exe[PATH_MAX];
  ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n > 0) {
    exe[n] = '\0';
    char *slash = strrchr(exe, '/');
    if (slash) *slash = '\0';
    snprintf(buf, size, "%s/" RAILCAL_BIN_TO_PARAMS "/%s", exe, rel + strlen("params/"));
    if (access(buf, R_OK) == 0) return true;
  }
  fprintf(stderr,
          "railcal bench: no FILE given, and the default scenario is neither %s (from a "
          "clone) nor %s (installed): give a parameter file\n",
          rel, n > 0 ? buf : "share/railcal/params/... beside the executable");
  return false;
}

/* the table: each engine's rates beside the floor, the kernels' shares */
static void rc_bench_print(const char *file, long runs, long rounds, long w, long engaged,
                           long steps, long floor_steps, const double best[4],
                           const rc_lanes_stats *st, const rc_bench_kernel_ns *kn) {
  double floor1 = (double)floor_steps / best[2];
  double floor4 = (double)(floor_steps / RC_LANES_W * RC_LANES_W) / best[3];
  printf("bench %s: %ld runs, %ld engaged, %ld steps, best of %ld rounds, one thread\n", file,
         runs, engaged, steps, rounds);
  printf("%-16s %12s %16s %10s %14s\n", "engine", "samples/s", "M sample-steps/s", "ns/step",
         "of floor (1)");
  char lanes_name[32];
  snprintf(lanes_name, sizeof lanes_name, "lanes (W=%ld)", w);
  const char *names[2] = {"scalar", lanes_name};
  for (int e = 0; e < 2; e++) {
    double rate = (double)steps / best[e];
    printf("%-16s %12.1f %16.2f %10.2f %13.3fx\n", names[e], (double)runs / best[e], rate / 1e6,
           1e9 / rate, rate / floor1);
  }
  printf("%-16s %12s %16.2f %10.2f %13.3fx\n", "floor, 1 chain", "-", floor1 / 1e6, 1e9 / floor1,
         1.0);
  char floor_w[32];
  snprintf(floor_w, sizeof floor_w, "floor, %d chains", RC_LANES_W);
  printf("%-16s %12s %16.2f %10.2f %13.3fx\n", floor_w, "-", floor4 / 1e6,
         1e9 / floor4, floor4 / floor1);
  printf("lanes/scalar %.2fx\n", best[0] / best[1]);
  if (steps > 0)
    printf("lanes: %.1f %% of the steps in the vector kernels (P1 %.1f %%, P2 %.1f %%, P3 %.1f %%, "
           "P4 %.1f %%)%s\n",
           100.0 * (double)(st->p2_steps + st->p1_steps + st->p3_steps + st->p4_steps) /
               (double)steps,
           100.0 * (double)st->p1_steps / (double)steps,
           100.0 * (double)st->p2_steps / (double)steps,
           100.0 * (double)st->p3_steps / (double)steps,
           100.0 * (double)st->p4_steps / (double)steps,
           rc_lanes_vectorized() ? "" : ", built without vector extensions");
  if (rc_lanes_vectorized()) {
    const long k_steps[4] = {st->p2_steps, st->p1_steps, st->p3_steps, st->p4_steps};
    double per[4];
    for (int k = 0; k < 4; k++)
      per[k] = st->vector_steps[k] > 0 ? (double)k_steps[k] / (double)st->vector_steps[k] : 0.0;
    printf("lanes per vector step (of 4): P1 %.2f, P2 %.2f, P3 %.2f, P4 %.2f\n", per[1], per[0],
           per[2], per[3]);
    long k_runs = 0, wide = 0;
    for (int k = 0; k < 5; k++) k_runs += st->kernel_runs[k], wide += st->wide_runs[k];
    printf("lanes: kernels %d lanes a vector%s; %.1f %% of the kernel runs on two groups or more "
           "at once\n",
           st->width, st->width == 8 ? " (AVX-512: two groups of 4 side by side)" : "",
           k_runs > 0 ? 100.0 * (double)wide / (double)k_runs : 0.0);
    /* per kernel: its runs, the share of them on two groups or more (8-wide),
     * and its vector steps a run (a run ends where a lane leaves) */
    static const char *const k_names[5] = {"P2 ramp", "P1", "P3", "P4", "steady"};
    const long k_vsteps[5] = {st->vector_steps[0], st->vector_steps[1], st->vector_steps[2],
                              st->vector_steps[3], 0};
    printf("lanes runs:");
    for (int k = 0; k < 5; k++) {
      const long r = st->kernel_runs[k];
      const long gs = st->group_steps[k];
      printf("%s %s %ld (%.0f %% wide, %.0f %% of its group-steps; %.0f %% in chains", k ? "," : "",
             k_names[k], r, r > 0 ? 100.0 * (double)st->wide_runs[k] / (double)r : 0.0,
             gs > 0 ? 100.0 * (double)st->wide_steps[k] / (double)gs : 0.0,
             r > 0 ? 100.0 * (double)st->chain_runs[k] / (double)r : 0.0);
      if (k > 0 && k < 4 && r > 0) printf(", %.1f vector steps a run", (double)k_vsteps[k] / (double)r);
      printf(")");
    }
    printf("\n");
    printf("lanes: %.1f %% of the P2 steps at the actuator's fixed point (steady kernel)\n",
           st->p2_steps > 0 ? 100.0 * (double)st->p2_steady_steps / (double)st->p2_steps
                              : 0.0);
    char f[6][16];
    for (int k = 0; k < 6; k++)
      snprintf(f[k], sizeof f[k], isfinite(kn->ns[k]) ? "%.2f" : "-", kn->ns[k]);
    printf("lanes ns per lane-step: P1 %s, P2 %s, steady %s, P3 %s, P4 %s; scalar steps and "
           "scheduling %s "
           "(a clocked run, %+.1f %% CPU time over the unclocked)\n",
           f[1], f[0], f[4], f[2], f[3], f[5], 100.0 * kn->overhead);
  }
}

int rc_cmd_bench(int argc, char **argv) {
  rc_cli_common c = {.file = "params/scenarios/downshift_3_2_supervisor.yaml"};
  long runs = 200, rounds = 3, w = RC_LANES_W;
  bool file_given = false;
  if (rc_cli_check(&rc_bench_cli_spec, argc, argv, 1)) return 2;
  for (int i = 1; i < argc; i++) {
    int taken = rc_cli_take_set("bench", &c, argc, argv, &i);
    if (taken < 0) return 2;
    if (taken) continue;
    if (strcmp(argv[i], "-h") == 0 || strcmp(argv[i], "--help") == 0) {
      rc_cli_synopsis(&rc_bench_cli_spec, "usage: ", stdout);
      fputs(rc_bench_usage, stdout);
      return 0;
    } else if (strcmp(argv[i], "--runs") == 0 || strcmp(argv[i], "--rounds") == 0 ||
               strcmp(argv[i], "--lanes") == 0) {
      long *dst = argv[i][3] == 'u' ? &runs : argv[i][2] == 'l' ? &w : &rounds;
      if (i + 1 >= argc) return rc_cli_usage_error("bench", "%s needs a number", argv[i]);
      char *end;
      long v = strtol(argv[i + 1], &end, 10);
      if (*end || v < 1)
        return rc_cli_usage_error("bench", "%s needs a positive number", argv[i]);
      if (dst == &w && v > RC_LANES_MAX)
        return rc_cli_usage_error("bench", "--lanes needs a number from 1 to %d", RC_LANES_MAX);
      *dst = v;
      i++;
    } else if (argv[i][0] != '-' && !file_given) {
      c.file = argv[i];
      file_given = true;
    } else {
      return rc_cli_usage_error("bench", "unexpected argument '%s'", argv[i]);
    }
  }
  char default_file[PATH_MAX + 64];
  if (!file_given && !rc_bench_default(default_file, sizeof default_file, c.file)) return 2;
  if (!file_given) c.file = default_file;
  rc_param_set *set = malloc(sizeof *set);
  rc_model *m = malloc(sizeof *m);
  rc_data *d = malloc(RC_LANES_MAX * sizeof *d);
  int code = 1;
  if (!set || !m || !d) goto cleanup;
  code = rc_cli_load(&c, set, m);
  if (code) goto cleanup;

  rc_data *lane_d[RC_LANES_MAX];
  for (int l = 0; l < RC_LANES_MAX; l++) lane_d[l] = &d[l];
  /* the floor: a P2 step at the nominal sync force, as long as a run's steps */
  const double F_ax = 400.0, w_sl = rc_pwl_value(&m->w_cc, 0.0) / m->i_cg;
  double best[4] = {INFINITY, INFINITY, INFINITY, INFINITY}, sink = 0.0;
  long steps = 0, engaged = 0, floor_steps = 0;
  rc_lanes_stats stats = {0};
  rc_bench_kernel_ns kn = {{INFINITY, INFINITY, INFINITY, INFINITY, INFINITY, INFINITY}, 0.0};
  double best_clocked = INFINITY;
  for (long r = 0; r < rounds; r++) {
    /* scalar */
    double t0 = rc_now();
    steps = 0, engaged = 0;
    for (long k = 0; k < runs; k++) {
      rc_inputs in = rc_bench_input(m, k, runs);
      if (rc_run(m, &in, d, NULL) == RC_OUTCOME_ENGAGED) engaged++;
      steps += d->res.steps;
    }
    double t1 = rc_now();
    /* lanes */
    rc_bench_src src = {.m = m, .runs = runs};
    long lane_steps =
        rc_lanes_run_stats((int)w, lane_d, rc_bench_next, rc_bench_done, &src, &stats);
    double t2 = rc_now();
    if (lane_steps != steps || src.engaged != engaged) {
      fprintf(stderr, "railcal bench: the engines disagree (%ld vs %ld steps)\n", lane_steps,
              steps);
      code = 1;
      goto cleanup;
    }
    /* lanes again, each kernel run clocked: the cost per kernel */
    if (rc_lanes_vectorized()) rc_bench_clocked(m, runs, w, lane_d, &kn, &best_clocked);
    /* the floor, on one chain and on RC_LANES_W chains (timed from here: the
     * clocked run above is not the floor's) */
    floor_steps = steps;
    double t2f = rc_now();
    sink += rc_bench_floor(m, F_ax, w_sl, floor_steps, 1);
    double t3 = rc_now();
    sink += rc_bench_floor(m, F_ax, w_sl, floor_steps / RC_LANES_W, RC_LANES_W);
    double t4 = rc_now();
    double t[4] = {t1 - t0, t2 - t1, t3 - t2f, t4 - t3};
    for (int e = 0; e < 4; e++)
      if (t[e] < best[e]) best[e] = t[e];
  }
  kn.overhead = best_clocked / best[1] - 1.0;
  rc_bench_print(c.file, runs, rounds, w, engaged, steps, floor_steps, best, &stats, &kn);
  if (sink == 12345.678) printf(" "); /* keep the floor's result alive */
  code = 0;
cleanup:
  free(d);
  free(m);
  free(set);
  return code;
}

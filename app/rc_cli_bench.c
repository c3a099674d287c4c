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

#include "app/rc_cli_bench.h"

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

/* a number macro as a string literal, for the help text */
#define RC_BENCH_STR_(x) #x
#define RC_BENCH_STR(x) RC_BENCH_STR_(x)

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
    "latency floor of a step) and on W independent chains (as many as the lanes\n"
    "hold: the throughput bound). The engines and the loop take\n"
    "turns R times (default 3); each figure is the best of its R rounds, in CPU\n"
    "time of the thread (the time it waits for a core on a busy machine is not\n"
    "counted). Last, the share of the steps the lane engine ran in its vector\n"
    "kernels (the rest are scalar steps), and how many lanes each kernel's vector\n"
    "steps carried on average (of 4), and what a lane-step costs in each kernel\n"
    "(ns: each round runs the lanes once more, reading the time-stamp counter\n"
    "around every kernel run; all the figures come from the round whose clocked\n"
    "run took the least wall time; the scalar steps' figure holds the scheduling\n"
    "too), each kernel's share of that run's time (they add up to 100 %), and\n"
    "the check: the costs x their lane-steps summed beside the run's CPU time\n"
    "and wall time and the lanes row. When the clocked run had a core for less\n"
    "than 97 % of its wall time (a busy machine) or the sum is more than 3 % off\n"
    "its CPU time, a warning line says the per-kernel figures are not reliable.\n"
    "Sweeps read no clock.\n"
    "\n"
    "options:\n"
    "  --runs N              number of simulations (default 200)\n"
    "  --rounds R            rounds of the comparison (default 3)\n"
    "  --lanes W             lanes in flight of the lane engine, 1 to " RC_BENCH_STR(RC_LANES_MAX)
    " (default " RC_BENCH_STR(RC_LANES_W) ")\n"
    "  --set key.path=value  override one parameter (repeatable)\n"
    "  -h, --help            this text\n";

/* the thread's CPU time: on a shared machine the time the bench waits for a
 * core is not the engines' */
static double rc_now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* the wall time, the waits for a core included */
static double rc_wall(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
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

rc_bench_kernels rc_bench_kernel_costs(const rc_lanes_stats *st, double ns_per_tick, double cpu_s,
                                       double wall_s) {
  rc_bench_kernels k = {.lane_steps = {st->p2_steps - st->p2_steady_steps, st->p1_steps,
                                       st->p3_steps, st->p4_steps, st->p2_steady_steps,
                                       st->fly_steps},
                        .steps = st->steps, .cpu_s = cpu_s, .wall_s = wall_s};
  long in_kernels = 0;
  uint64_t ticks_in = 0;
  double ticks[RC_BENCH_PARTS];
  for (int p = 0; p < RC_BENCH_PARTS - 1; p++) {
    in_kernels += k.lane_steps[p], ticks_in += st->kernel_ticks[p];
    ticks[p] = (double)st->kernel_ticks[p];
  }
  k.lane_steps[RC_BENCH_PARTS - 1] = st->steps - in_kernels;
  ticks[RC_BENCH_PARTS - 1] = st->ticks >= ticks_in ? (double)(st->ticks - ticks_in) : 0.0;
  for (int p = 0; p < RC_BENCH_PARTS; p++) {
    k.ns[p] = k.lane_steps[p] > 0 ? ticks[p] * ns_per_tick / (double)k.lane_steps[p] : NAN;
    k.sum_s += 1e-9 * ticks[p] * ns_per_tick;
  }
  return k;
}

/* each part's share of the sum in tenths of a per cent, rounded so that they
 * add up to 1000 (largest remainders get the tenths the rounding down left) */
static void rc_bench_shares(const rc_bench_kernels *k, int tenths[RC_BENCH_PARTS]) {
  double part[RC_BENCH_PARTS], sum = 0.0, rest[RC_BENCH_PARTS];
  for (int p = 0; p < RC_BENCH_PARTS; p++) {
    part[p] = isfinite(k->ns[p]) ? k->ns[p] * (double)k->lane_steps[p] : 0.0;
    sum += part[p];
  }
  /* each floor loses less than a tenth: at most 5 tenths to hand out */
  int total = 0;
  for (int p = 0; p < RC_BENCH_PARTS; p++) {
    const double exact = sum > 0.0 ? 1000.0 * part[p] / sum : 0.0;
    tenths[p] = (int)floor(exact);
    rest[p] = exact - tenths[p];
    total += tenths[p];
  }
  while (total > 0 && total < 1000) {
    int top = 0;
    for (int p = 1; p < RC_BENCH_PARTS; p++)
      if (rest[p] > rest[top]) top = p;
    tenths[top]++, rest[top] = -1.0, total++;
  }
}

/* the warning line when the priced run is not to be trusted: the machine was
 * busy (the thread had a core for less than RC_BENCH_BUSY_CPU_SHARE of the
 * run's wall time), or the sum of the costs is off the run's CPU time */
static void rc_bench_warn(FILE *out, const rc_bench_kernels *k) {
  const double share = k->wall_s > 0.0 ? k->cpu_s / k->wall_s : 1.0;
  const double off = k->cpu_s > 0.0 ? k->sum_s / k->cpu_s - 1.0 : 0.0;
  if (share < RC_BENCH_BUSY_CPU_SHARE)
    fprintf(out,
            "lanes warning: the machine was busy: the clocked run had a core for %.1f %% of its "
            "wall time (CPU %.3f ms of %.3f ms; trusted from %.0f %%): the ns per lane-step "
            "above hold time the thread waited for a core and are not reliable; rerun on a "
            "quiet machine or with more --rounds\n",
            100.0 * share, 1e3 * k->cpu_s, 1e3 * k->wall_s, 100.0 * RC_BENCH_BUSY_CPU_SHARE);
  else if (fabs(off) > 1.0 - RC_BENCH_BUSY_CPU_SHARE)
    fprintf(out,
            "lanes warning: the costs x lane-steps add up to %.3f ms, %+.1f %% off the clocked "
            "run's CPU time %.3f ms (more than %.0f %%): the tick clock did not keep pace with "
            "the run; the ns per lane-step above are not reliable\n",
            1e3 * k->sum_s, 100.0 * off, 1e3 * k->cpu_s, 100.0 * (1.0 - RC_BENCH_BUSY_CPU_SHARE));
}

void rc_bench_print_kernels(FILE *out, const rc_bench_kernels *k, double unclocked_s, long round,
                            long rounds, long busy_rounds) {
  /* print order: P1, P2 (ramp), steady, P3, FLY, P4, scalar steps */
  static const int order[RC_BENCH_PARTS] = {1, 0, 4, 2, 5, 3, 6};
  static const char *const names[RC_BENCH_PARTS] = {"P2", "P1", "P3", "P4", "steady", "FLY",
                                                    "scalar steps and scheduling"};
  char f[RC_BENCH_PARTS][32];
  for (int p = 0; p < RC_BENCH_PARTS; p++)
    snprintf(f[p], sizeof f[p], isfinite(k->ns[p]) ? "%.2f" : "-", k->ns[p]);
  fprintf(out,
          "lanes ns per lane-step: P1 %s, P2 %s, steady %s, P3 %s, FLY %s, P4 %s; scalar steps "
          "and scheduling %s (the clocked run of round %ld of %ld, the least wall time)\n",
          f[1], f[0], f[4], f[2], f[5], f[3], f[6], round, rounds);
  int tenths[RC_BENCH_PARTS];
  rc_bench_shares(k, tenths);
  fputs("lanes time per kernel:", out);
  for (int i = 0; i < RC_BENCH_PARTS; i++)
    fprintf(out, "%s %s %d.%d %%", i ? "," : "", names[order[i]], tenths[order[i]] / 10,
            tenths[order[i]] % 10);
  fputs(" (of the sum below)\n", out);
  const double steps = k->steps > 0 ? (double)k->steps : 1.0;
  fprintf(out,
          "lanes sum: ns x lane-steps %.3f ms = %.2f ns a sample-step; the clocked run's CPU "
          "time %.3f ms (wall %.3f ms, a core %.1f %% of it; %ld of %ld rounds busy); the lanes "
          "row %.2f ns (the clocked run %+.1f %% CPU time over it)\n",
          1e3 * k->sum_s, 1e9 * k->sum_s / steps, 1e3 * k->cpu_s, 1e3 * k->wall_s,
          k->wall_s > 0.0 ? 100.0 * k->cpu_s / k->wall_s : 100.0, busy_rounds, rounds,
          1e9 * unclocked_s / steps, unclocked_s > 0.0 ? 100.0 * (k->cpu_s / unclocked_s - 1.0) : 0.0);
  rc_bench_warn(out, k);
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

/* the clocked lane runs of the rounds: the one of the least wall time (the
 * least disturbed; its kernels priced from its own ticks, never mixed with
 * another round's), how many were busy, and the tick clock against the
 * monotonic clock from the first round's start to the last clocked run's end */
typedef struct rc_bench_clocked_best {
  rc_lanes_stats st;
  double cpu_s, wall_s;     /* the best run's CPU and wall time, s */
  long round, busy_rounds;  /* the best run's round (1-based); rounds busy */
  double wall0, wall1;      /* s, the monotonic clock at the calibration's ends */
  uint64_t tick0, tick1;    /* the tick clock there */
} rc_bench_clocked_best;

/* one clocked lane run of the bench's samples in round r (0-based) into b */
static void rc_bench_clocked(const rc_model *m, long runs, long w, rc_data *const *lane_d, long r,
                             rc_bench_clocked_best *b) {
  rc_bench_src src = {.m = m, .runs = runs};
  rc_lanes_stats st;
  /* the wall clock inside the CPU clock: the CPU clock's reads are system
   * calls, where a busy machine's scheduler likes to take the core; a wait
   * there is not the run's */
  const double c0 = rc_now(), w0 = rc_wall();
  rc_lanes_run_clocked((int)w, lane_d, rc_bench_next, rc_bench_done, &src, &st, rc_bench_ticks);
  const double w1 = rc_wall(), c1 = rc_now();
  b->tick1 = rc_bench_ticks(), b->wall1 = rc_wall();
  if (c1 - c0 < RC_BENCH_BUSY_CPU_SHARE * (w1 - w0)) b->busy_rounds++;
  if (b->round == 0 || w1 - w0 < b->wall_s)
    b->st = st, b->cpu_s = c1 - c0, b->wall_s = w1 - w0, b->round = r + 1;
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
                           long steps, const double best[4],
                           const rc_lanes_stats *st, const rc_bench_clocked_best *cb) {
  /* the floor ran as many steps as the engines (on RC_LANES_W chains, rounded
   * down to a multiple) */
  double floor1 = (double)steps / best[2];
  double floor4 = (double)(steps / RC_LANES_W * RC_LANES_W) / best[3];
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
           "FLY %.1f %%, P4 %.1f %%)%s\n",
           100.0 *
               (double)(st->p2_steps + st->p1_steps + st->p3_steps + st->fly_steps +
                        st->p4_steps) /
               (double)steps,
           100.0 * (double)st->p1_steps / (double)steps,
           100.0 * (double)st->p2_steps / (double)steps,
           100.0 * (double)st->p3_steps / (double)steps,
           100.0 * (double)st->fly_steps / (double)steps,
           100.0 * (double)st->p4_steps / (double)steps,
           rc_lanes_vectorized() ? "" : ", built without vector extensions");
  if (rc_lanes_vectorized()) {
    const long k_steps[5] = {st->p2_steps, st->p1_steps, st->p3_steps, st->p4_steps,
                             st->fly_steps};
    double per[5];
    for (int k = 0; k < 5; k++)
      per[k] = st->vector_steps[k] > 0 ? (double)k_steps[k] / (double)st->vector_steps[k] : 0.0;
    printf("lanes per vector step (of 4): P1 %.2f, P2 %.2f, P3 %.2f, P4 %.2f, FLY %.2f\n",
           per[1], per[0], per[2], per[3], per[4]);
    long k_runs = 0, wide = 0;
    for (int k = 0; k < 6; k++) k_runs += st->kernel_runs[k], wide += st->wide_runs[k];
    printf("lanes: kernels %d lanes a vector%s; %.1f %% of the kernel runs on two groups or more "
           "at once\n",
           st->width, st->width == 8 ? " (AVX-512: two groups of 4 side by side)" : "",
           k_runs > 0 ? 100.0 * (double)wide / (double)k_runs : 0.0);
    /* per kernel: its runs, the share of them on two groups or more (8-wide),
     * and its vector steps a run (a run ends where a lane leaves) */
    static const char *const k_names[6] = {"P2 ramp", "P1", "P3", "P4", "steady", "FLY"};
    const long k_vsteps[6] = {st->vector_steps[0], st->vector_steps[1], st->vector_steps[2],
                              st->vector_steps[3], 0, st->vector_steps[4]};
    printf("lanes runs:");
    for (int k = 0; k < 6; k++) {
      const long r = st->kernel_runs[k];
      const long gs = st->group_steps[k];
      printf("%s %s %ld (%.0f %% wide, %.0f %% of its group-steps; %.0f %% in chains", k ? "," : "",
             k_names[k], r, r > 0 ? 100.0 * (double)st->wide_runs[k] / (double)r : 0.0,
             gs > 0 ? 100.0 * (double)st->wide_steps[k] / (double)gs : 0.0,
             r > 0 ? 100.0 * (double)st->chain_runs[k] / (double)r : 0.0);
      if (k != 0 && k != 4 && r > 0)
        printf(", %.1f vector steps a run", (double)k_vsteps[k] / (double)r);
      printf(")");
    }
    printf("\n");
    printf("lanes: %.1f %% of the P2 steps at the actuator's fixed point (steady kernel)\n",
           st->p2_steps > 0 ? 100.0 * (double)st->p2_steady_steps / (double)st->p2_steps
                              : 0.0);
    /* the tick clock's ns a tick, over the whole bench (the time-stamp
     * counter keeps a constant rate; the fallback clock counts ns) */
    const double ns_per_tick = cb->tick1 > cb->tick0
                                   ? 1e9 * (cb->wall1 - cb->wall0) / (double)(cb->tick1 - cb->tick0)
                                   : 1.0;
    const rc_bench_kernels k = rc_bench_kernel_costs(&cb->st, ns_per_tick, cb->cpu_s, cb->wall_s);
    rc_bench_print_kernels(stdout, &k, best[1], cb->round, rounds, cb->busy_rounds);
  }
}

/* the rounds: scalar, lanes, the clocked lanes (into *cb) and the floor take
 * turns; the best CPU time of each of scalar, lanes, floor on 1 chain and on
 * RC_LANES_W chains into best[]; false with the error printed when the engines
 * disagree */
static bool rc_bench_rounds(const rc_model *m, long runs, long rounds, long w,
                            rc_data *const *lane_d, double best[4], long *steps, long *engaged,
                            rc_lanes_stats *stats, rc_bench_clocked_best *cb) {
  /* the floor: a P2 step at the nominal sync force, as long as a run's steps */
  const double F_ax = 400.0, w_sl = rc_pwl_value(&m->w_cc, 0.0) / m->i_cg;
  double sink = 0.0;
  cb->wall0 = rc_wall(), cb->tick0 = rc_bench_ticks();
  for (long r = 0; r < rounds; r++) {
    /* scalar */
    double t0 = rc_now();
    *steps = 0, *engaged = 0;
    for (long k = 0; k < runs; k++) {
      rc_inputs in = rc_bench_input(m, k, runs);
      if (rc_run(m, &in, lane_d[0], NULL) == RC_OUTCOME_ENGAGED) ++*engaged;
      *steps += lane_d[0]->res.steps;
    }
    double t1 = rc_now();
    /* lanes */
    rc_bench_src src = {.m = m, .runs = runs};
    long lane_steps = rc_lanes_run_stats((int)w, lane_d, rc_bench_next, rc_bench_done, &src, stats);
    double t2 = rc_now();
    if (lane_steps != *steps || src.engaged != *engaged) {
      fprintf(stderr, "railcal bench: the engines disagree (%ld vs %ld steps)\n", lane_steps,
              *steps);
      return false;
    }
    /* lanes again, each kernel run clocked: the cost per kernel */
    if (rc_lanes_vectorized()) rc_bench_clocked(m, runs, w, lane_d, r, cb);
    /* the floor, on one chain and on RC_LANES_W chains (timed from here: the
     * clocked run above is not the floor's) */
    double t2f = rc_now();
    sink += rc_bench_floor(m, F_ax, w_sl, *steps, 1);
    double t3 = rc_now();
    sink += rc_bench_floor(m, F_ax, w_sl, *steps / RC_LANES_W, RC_LANES_W);
    double t4 = rc_now();
    double t[4] = {t1 - t0, t2 - t1, t3 - t2f, t4 - t3};
    for (int e = 0; e < 4; e++)
      if (t[e] < best[e]) best[e] = t[e];
  }
  if (sink == 12345.678) printf(" "); /* keep the floor's result alive */
  return true;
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
  double best[4] = {INFINITY, INFINITY, INFINITY, INFINITY};
  long steps = 0, engaged = 0;
  rc_lanes_stats stats = {0};
  rc_bench_clocked_best cb = {.tick0 = 0};
  if (!rc_bench_rounds(m, runs, rounds, w, lane_d, best, &steps, &engaged, &stats, &cb)) {
    code = 1;
    goto cleanup;
  }
  rc_bench_print(c.file, runs, rounds, w, engaged, steps, best, &stats, &cb);
  code = 0;
cleanup:
  free(d);
  free(m);
  free(set);
  return code;
}

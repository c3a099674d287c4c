/* rc_cli_bench.c - `railcal bench`: plant steps per second on one thread. */
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "app/rc_cli.h"
#include "bench/rc_min_loop.h"

static const char rc_bench_usage[] =
    "usage: railcal bench [FILE] [--runs N] [--set key.path=value]...\n"
    "\n"
    "Runs N simulations (default 200) of FILE (default\n"
    "params/scenarios/downshift_3_2_supervisor.yaml) on one thread, trace off,\n"
    "with z spread evenly over one pitch, and prints simulations per second and\n"
    "plant steps per second, the latter as 'N M steps/s' (controller and metrics\n"
    "included). Then it times a minimal step loop of the speed synchronization's\n"
    "arithmetic (one dependent chain, compiled with the same flags) for as many\n"
    "steps and prints the ratio of the two times per step: absolute figures depend\n"
    "on the machine and its load, the ratio travels between machines.\n"
    "\n"
    "options:\n"
    "  --runs N              number of simulations (default 200)\n"
    "  --set key.path=value  override one parameter (repeatable)\n"
    "  -h, --help            this text\n";

static double rc_now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int rc_cmd_bench(int argc, char **argv) {
  rc_cli_common c = {.file = "params/scenarios/downshift_3_2_supervisor.yaml"};
  long runs = 200;
  bool file_given = false;
  for (int i = 1; i < argc; i++) {
    int taken = rc_cli_take_set("bench", &c, argc, argv, &i);
    if (taken < 0) return 2;
    if (taken) continue;
    if (strcmp(argv[i], "-h") == 0 || strcmp(argv[i], "--help") == 0) {
      fputs(rc_bench_usage, stdout);
      return 0;
    } else if (strcmp(argv[i], "--runs") == 0) {
      if (i + 1 >= argc) return rc_cli_usage_error("bench", "--runs needs a number");
      char *end;
      runs = strtol(argv[++i], &end, 10);
      if (*end || runs < 1) return rc_cli_usage_error("bench", "--runs needs a positive number");
    } else if (argv[i][0] != '-' && !file_given) {
      c.file = argv[i];
      file_given = true;
    } else {
      return rc_cli_usage_error("bench", "unexpected argument '%s'", argv[i]);
    }
  }
  rc_param_set *set = malloc(sizeof *set);
  rc_model *m = malloc(sizeof *m);
  rc_data *d = malloc(sizeof *d);
  int code = 1;
  if (!set || !m || !d) goto cleanup;
  code = rc_cli_load(&c, set, m);
  if (code) goto cleanup;

  /* z evenly over one pitch, so the mix of alignments is that of a sweep */
  long steps = 0, engaged = 0;
  double t0 = rc_now();
  for (long k = 0; k < runs; k++) {
    rc_inputs in = {.z = -m->pitch / 2 + m->pitch * ((double)k + 0.5) / (double)runs,
                    .seed = 1, .sample = (uint64_t)k};
    if (rc_run(m, &in, d, NULL) == RC_OUTCOME_ENGAGED) engaged++;
    steps += d->res.steps;
  }
  double wall = rc_now() - t0;
  printf("bench %s: %ld runs, %ld engaged, %.3f s\n", c.file, runs, engaged, wall);
  printf("%.1f simulations/s\n", (double)runs / wall);
  printf("%.2f ns/step\n", 1e9 * wall / (double)steps);
  printf("%.1f M steps/s\n", (double)steps / wall / 1e6);
  /* the yardstick: as many steps of the minimal loop */
  double m0 = rc_now();
  volatile double sink = rc_min_loop(steps);
  (void)sink;
  double mwall = rc_now() - m0;
  printf("%.2f ns/step of a minimal sync-phase step loop (bench/rc_min_loop.c)\n",
         1e9 * mwall / (double)steps);
  printf("ratio %.2f: a railcal step costs %.2f minimal loop steps\n",
         mwall > 0 ? wall / mwall : 0.0, mwall > 0 ? wall / mwall : 0.0);
  code = 0;
cleanup:
  free(d);
  free(m);
  free(set);
  return code;
}

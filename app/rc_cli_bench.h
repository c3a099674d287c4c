/* rc_cli_bench.h - `railcal bench`'s clocked lane run priced: ns a lane-step per kernel, its check, the busy warning. */
#ifndef RC_CLI_BENCH_H
#define RC_CLI_BENCH_H

#include <stdio.h>

#include "core/rc_lanes.h"

/* the parts of a lane run bench prices: the kernels in rc_lanes_stats'
 * order (P2 during the ramp, P1, P3, P4, P2 steady, FLY), then the scalar
 * steps with the scheduling around the kernels */
enum { RC_BENCH_PARTS = 7 };

/* below this share of its wall time on a core, a clocked run was not alone
 * on the machine: its per-kernel figures are not reliable (the tick clock
 * runs on while the thread waits); also the most the costs' sum may differ
 * from the run's CPU time */
#define RC_BENCH_BUSY_CPU_SHARE 0.97

/* one clocked lane run, priced */
typedef struct rc_bench_kernels {
  long lane_steps[RC_BENCH_PARTS]; /* lane-steps of each part (scalar: plant steps) */
  double ns[RC_BENCH_PARTS];       /* ns a lane-step in each part; NAN where none ran */
  long steps;                      /* plant steps of the run */
  double sum_s;   /* s, the parts' ns x their lane-steps, summed (the ticks of the whole run) */
  double cpu_s;   /* s, the run's CPU time of the thread */
  double wall_s;  /* s, the run's wall time (monotonic clock) */
} rc_bench_kernels;

/* prices the clocked run st (rc_lanes_run_clocked) whose ticks last
 * ns_per_tick ns each (measured against the monotonic clock, not the run's
 * CPU time: a wait for a core stays visible), cpu_s and wall_s the run's CPU
 * and wall time */
rc_bench_kernels rc_bench_kernel_costs(const rc_lanes_stats *st, double ns_per_tick, double cpu_s,
                                       double wall_s);

/* prints the priced run k to out: the ns a lane-step per kernel, each part's
 * share of the sum (the shares add up to 100.0), the sum beside the run's CPU
 * and wall time and beside the unclocked lanes run's CPU time unclocked_s
 * (the lanes row), and a warning line when the run had a core for less than
 * RC_BENCH_BUSY_CPU_SHARE of its wall time or the sum is more than 3 % off
 * its CPU time. round (1-based) is the round k is from, busy_rounds how many
 * of the rounds were busy */
void rc_bench_print_kernels(FILE *out, const rc_bench_kernels *k, double unclocked_s, long round,
                            long rounds, long busy_rounds);

#endif

/* rc_bench_floor.h - the latency floor of a step, for `railcal bench`.
 *
 * rc_bench_floor() runs the bare arithmetic of one speed-synchronization step
 * (P2: Stribeck friction, cone torque, clutch and other drag, Euler update of
 * w_tg), a single dependent chain per lane and nothing else: no controller, no
 * actuator, no events. Its steps per second bound what a whole step can reach
 * on one core; the bench prints each engine's rate beside it. */
#ifndef RC_BENCH_FLOOR_H
#define RC_BENCH_FLOOR_H

#include "core/rc_model.h"

/* most independent chains */
#define RC_FLOOR_CHAINS_MAX 8

/* `steps` P2 steps on each of `chains` independent chains (1 ..
 * RC_FLOOR_CHAINS_MAX) at axial force F_ax [N] and sleeve speed w_sl [rad/s],
 * from w_tg = 0 (chain c starts at c rad/s); returns the sum of the final
 * gear speeds [rad/s] (so the loop is not optimized away) */
double rc_bench_floor(const rc_model *m, double F_ax, double w_sl, long steps, int chains);

#endif

/* rc_min_loop.h - the yardstick of `railcal bench`: the arithmetic of one plant
 * step of the speed synchronization (cone friction against clutch drag on the
 * reduced inertia, explicit Euler) as one dependent chain, nothing else. It is
 * compiled with railcal's flags, so the ratio of railcal's time per step to its
 * time per step travels between machines where absolute figures do not. */
#ifndef RC_MIN_LOOP_H
#define RC_MIN_LOOP_H

/* run n steps; returns the final slip speed [rad/s] (so the chain is not
 * optimized away) */
double rc_min_loop(long n);

#endif

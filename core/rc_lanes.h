/* rc_lanes.h - the lane engine: W independent runs in flight, stepped 4 at a
 * time by vector kernels.
 *
 * One run's step is a chain of dependent floating-point operations with many
 * data-dependent branches. rc_lanes_run() keeps W runs (lanes) in flight; a
 * lane whose run ended takes the next sample at once (refill). Lanes in the hot
 * phases (P1 with the PRESYNC controller, P2 with SYNC, P3 in closed chamfer
 * contact with UNBLOCK, FLY with UNBLOCK, P4 with INDEX) join a group of 4 lanes of their phase's
 * kernel (core/rc_lanes.c: GCC/Clang vector extensions, 4 doubles, AVX-512 or
 * AVX2 chosen at run time), which repeats the scalar step's arithmetic operation
 * for operation; a group runs when it is full (while enough lanes are in
 * flight), so the lanes of the short phases share vector steps too. P2 past
 * the current ramp, with the actuator settled, has a kernel of its own that
 * computes what no longer changes once. Any step a kernel does not cover (a
 * controller state change, a phase boundary, a new valve-table segment, the
 * first blocking record, a non-finite state, the n_max timer) is the scalar
 * step (rc_sim_step) on the lane's own rc_data. So each result is bit-identical
 * to rc_run() of the same sample, whatever W and whatever the order in which
 * samples are handed out.
 *
 * The caller owns every state (W rc_data, the models); the engine allocates
 * nothing (its groups of lanes live on the stack, about 80 kB), prints nothing and reads
 * no globals. */
#ifndef RC_LANES_H
#define RC_LANES_H

#include <stdbool.h>
#include <stdint.h>

#include "core/rc_sim.h"

/* most lanes in flight of one engine, and the default (enough that every
 * kernel fills its groups while some lanes wait in part-filled ones, and that
 * the 8-wide kernels find two full groups of a kernel: 32 lanes ran them at
 * 0.74 of 64's rate, docs/performance.md) */
#define RC_LANES_MAX 64
#define RC_LANES_W 64

/* the engines of a sweep: lanes (the default, 0) or the scalar reference (one
 * run at a time) */
#define RC_ENGINES(X) \
  X(LANES, "lanes")   \
  X(SCALAR, "scalar")
typedef enum rc_engine {
#define RC_ENGINE_ENUM_(id, name) RC_ENGINE_##id,
  RC_ENGINES(RC_ENGINE_ENUM_)
#undef RC_ENGINE_ENUM_
  RC_ENGINE_COUNT_
} rc_engine;

/* name of an engine, and the engine of a name (-1 when unknown) */
const char *rc_engine_name(rc_engine e);
int rc_engine_parse(const char *name);

/* the next sample for lane `lane`: set *m (a model that stays valid until the
 * lane's run is done: typically one per lane), *in and *tag (handed back to
 * done) and return true, or return false when there is none left */
typedef bool (*rc_lanes_next_fn)(void *user, int lane, const rc_model **m, rc_inputs *in,
                                 uint64_t *tag);

/* lane `lane` finished the sample `tag`; its result is d[lane]->res (with the
 * outcome also returned by rc_run) */
typedef void (*rc_lanes_done_fn)(void *user, int lane, uint64_t tag, const rc_data *d);

/* run samples from next() on w lanes (1 <= w <= RC_LANES_MAX) with the run
 * states d[0 .. w) until next() has none left and every lane is done; returns
 * the number of plant steps run. Once next() returned false it is not called
 * again. */
long rc_lanes_run(int w, rc_data *const *d, rc_lanes_next_fn next, rc_lanes_done_fn done,
                  void *user);

/* what one rc_lanes_run did: plant steps in all, and those the vector kernels
 * took (the rest ran as scalar steps) */
typedef struct rc_lanes_stats {
  long steps;     /* plant steps of the finished samples */
  long p2_steps;  /* steps of the speed-synchronization kernel */
  long p1_steps;  /* steps of the pre-synchronization kernel */
  long p3_steps;  /* steps of the ring-unblocking kernel */
  long p4_steps;  /* steps of the indexing and engagement kernel */
  long p2_steady_steps; /* of p2_steps, those at the actuator's fixed point
                         * (the current ramp done, the pressure settled) */
  long vector_steps[5]; /* vector steps of each kernel (P2, P1, P3, P4, FLY):
                         * its steps over these are its lanes per vector step */
  /* per kernel in the order P2 during the ramp, P1, P3, P4, P2 steady, FLY: */
  long kernel_runs[6];  /* its runs (a run: vector steps until a lane leaves) */
  uint64_t kernel_ticks[6]; /* with a clock (rc_lanes_run_clocked), the ticks
                             * spent in its runs; 0 without one */
  uint64_t ticks;       /* with a clock, the ticks of the whole run */
  int width;            /* lanes a vector of the kernels that ran: 4 or 8 */
  long wide_runs[6];    /* of kernel_runs, those of the 8-wide kernels on two
                         * groups or more */
  long group_steps[6];  /* its group-steps (a vector step of one group of 4) */
  long wide_steps[6];   /* of group_steps, those in the runs of wide_runs */
  long chain_runs[6];   /* of kernel_runs, those on more groups than one vector
                         * holds (independent chains in one loop) */
  long fly_steps;       /* steps of the free-fly kernel (FLY, UNBLOCK) */
} rc_lanes_stats;

/* a clock for rc_lanes_run_clocked: ticks of any unit that grow with time
 * (the caller converts them) */
typedef uint64_t (*rc_lanes_clock_fn)(void);

/* true when the vector kernels are compiled in (GCC or Clang vector
 * extensions); without them every step is the scalar step */
bool rc_lanes_vectorized(void);

/* rc_lanes_run, reporting into *stats (may be NULL) */
long rc_lanes_run_stats(int w, rc_data *const *d, rc_lanes_next_fn next, rc_lanes_done_fn done,
                        void *user, rc_lanes_stats *stats);

/* how rc_lanes_run_opts runs: a clock as rc_lanes_run_clocked's (NULL: none),
 * the vector width (0: rc_lanes_width(); 4: the 4-wide kernels on any CPU) */
typedef struct rc_lanes_opts {
  rc_lanes_clock_fn clock;
  int width;
} rc_lanes_opts;

/* the kernels' lanes a vector on this CPU: 8 where it has AVX-512 (F, DQ, VL,
 * BW) and the build the 8-wide copy (GCC, optimized, x86-64), else 4 */
int rc_lanes_width(void);

/* rc_lanes_run_stats with the options o (NULL: the defaults); every width
 * gives the same bits */
long rc_lanes_run_opts(int w, rc_data *const *d, rc_lanes_next_fn next, rc_lanes_done_fn done,
                       void *user, rc_lanes_stats *stats, const rc_lanes_opts *o);

/* rc_lanes_run_stats, reading clock() before and after each kernel run and
 * around the whole run (bench only: NULL reads no clock, as the sweeps do);
 * the results are the same bits either way */
long rc_lanes_run_clocked(int w, rc_data *const *d, rc_lanes_next_fn next, rc_lanes_done_fn done,
                          void *user, rc_lanes_stats *stats, rc_lanes_clock_fn clock);

#endif

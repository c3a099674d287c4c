/* rc_lanes.c - the lane engine's scheduler: W runs in flight, refilled as
 * they end; a lane in a hot phase joins a group of its kernel (the table
 * rc_kernels: kernel -> enter, run), the others take scalar steps. The kernels
 * are core/rc_lanes_p2.c and core/rc_lanes_contact.c, the groups
 * core/rc_lanes_group.c, the vector type core/rc_vec.h. */
#include "core/rc_lanes.h"

#include <stddef.h>
#include <string.h>

#include "core/rc_lanes_kernels.h"

#define RC_ENGINE_NAME_(id, name) name,
static const char *const rc_engine_names[RC_ENGINE_COUNT_] = {RC_ENGINES(RC_ENGINE_NAME_)};
#undef RC_ENGINE_NAME_

const char *rc_engine_name(rc_engine e) {
  return (unsigned)e < RC_ENGINE_COUNT_ ? rc_engine_names[e] : "?";
}

int rc_engine_parse(const char *name) {
  for (int e = 0; e < RC_ENGINE_COUNT_; e++) {
    const char *a = rc_engine_names[e], *b = name;
    while (*a && *a == *b) a++, b++;
    if (!*a && !*b) return e;
  }
  return -1;
}

/* ---- the engine ---- */

bool rc_lanes_vectorized(void) { return RC_LANES_VECTOR; }

long rc_lanes_run(int w, rc_data *const *d, rc_lanes_next_fn next, rc_lanes_done_fn done,
                  void *user) {
  return rc_lanes_run_stats(w, d, next, done, user, NULL);
}

/* the kernels, in rc_lanes_stats' order: P2 at the actuator's fixed point
 * after P4, FLY last */
typedef enum rc_kernel {
  RC_K_P2, RC_K_P1, RC_K_P3, RC_K_P4, RC_K_STEADY, RC_K_FLY, RC_KERNELS
} rc_kernel;

/* what the engine knows of a kernel: how a lane enters its group (the
 * admission test and load, core/rc_lanes_group.c), its run, and how many full
 * groups one run takes (independent chains the CPU overlaps). 8 lanes a
 * vector, the contact kernels (P1, P3, P4, FLY) take one pair a run: two
 * pairs as two chains ran 6 % slower in all (our reading: twice the state
 * vectors, more than the 32 registers, through the stack;
 * docs/performance.md, sixth session) */
typedef struct rc_kernel_entry {
  bool (*enter)(const rc_model *m, const rc_data *d, rc_lane_group *g, int j);
  rc_kernel_run_fn *run;  /* 4 lanes a vector */
  int chains;
  rc_kernel_run_fn *run8; /* 8 lanes a vector: groups in pairs (core/rc_lanes8.c) */
  int chains8;
} rc_kernel_entry;

static const rc_kernel_entry rc_kernels[RC_KERNELS] = {
    [RC_K_P2] = {rc_group_enter_p2, rc_kernel_p2_run, 2, rc_kernel8_p2_run, 4},
    [RC_K_P1] = {rc_group_enter_p1, rc_kernel_p1_run, 2, rc_kernel8_p1_run, 2},
    [RC_K_P3] = {rc_group_enter_p3, rc_kernel_p3_run, 2, rc_kernel8_p3_run, 2},
    [RC_K_P4] = {rc_group_enter_p4, rc_kernel_p4_run, 2, rc_kernel8_p4_run, 2},
    [RC_K_STEADY] = {rc_group_enter_p2, rc_kernel_p2_steady_run, RC_KERNEL_CHAINS,
                     rc_kernel8_p2_steady_run, RC_KERNEL_CHAINS},
    [RC_K_FLY] = {rc_group_enter_fly, rc_kernel_fly_run, 2, rc_kernel8_fly_run, 2},
};

/* the kernel of a lane's phase (-1: none covers it) */
static int rc_kernel_of(const rc_model *m, const rc_data *d) {
  switch (d->plant.phase) {
    case RC_PHASE_P2: return RC_LANES_VECTOR && rc_group_p2_steady(m, d) ? RC_K_STEADY : RC_K_P2;
    case RC_PHASE_P1: return RC_K_P1;
    case RC_PHASE_P3: return RC_K_P3;
    case RC_PHASE_P4: return RC_K_P4;
    case RC_PHASE_FLY: return RC_K_FLY;
    default: return -1;
  }
}

/* kernel groups of one engine: a vector of lanes for every RC_VW lanes, and
 * one more for each kernel (part-filled) */
#define RC_LANES_GROUPS ((RC_LANES_MAX + RC_VW - 1) / RC_VW + 6)

/* the lanes in flight and the kernel groups they sit in. A group holds up to
 * RC_VW lanes of one kernel (slot j of its vectors: lane lane_at[j]); a lane
 * outside every group takes scalar steps. Groups run only when full while
 * enough lanes are in flight, so the short phases share vector steps too. */
typedef struct rc_flight {
  int w;                                   /* lanes */
  int n_groups;                            /* groups in use or free */
  const rc_model *m[RC_LANES_MAX];
  rc_data *const *d;
  signed char grp[RC_LANES_MAX];           /* group of lane l, -1 outside */
  signed char slot[RC_LANES_MAX];          /* its slot there */
  signed char kind[RC_LANES_GROUPS];       /* kernel of group G, -1 free */
  unsigned act[RC_LANES_GROUPS];           /* its occupied slots, bit j */
  signed char lane_at[RC_LANES_GROUPS][RC_VW];
  long kernel_steps[RC_KERNELS];           /* lane-steps each kernel took */
  long vector_steps[RC_KERNELS];           /* its vector steps */
  long kernel_runs[RC_KERNELS];            /* its runs */
  uint64_t kernel_ticks[RC_KERNELS];       /* its clock ticks (with a clock) */
  rc_lanes_clock_fn clock;                 /* NULL: no clock read */
  bool wide;                               /* the 8-wide kernels */
  long wide_runs[RC_KERNELS];              /* runs of two groups or more in them */
  long group_steps[RC_KERNELS];            /* group-steps in its runs */
  long wide_steps[RC_KERNELS];             /* of those, in runs of wide_runs */
  long chain_runs[RC_KERNELS];             /* runs of more groups than a vector holds */
  rc_lane_group g[RC_LANES_GROUPS];
  unsigned long ran[RC_LANES_GROUPS];      /* the run count when group G last ran */
  unsigned long runs;                      /* group runs so far */
} rc_flight;

/* the lanes in a group's mask: 4 bits, each count a nibble of one constant
 * (__builtin_popcount without -mpopcnt is a call into libgcc; 0.5 % of a sweep) */
_Static_assert(RC_VW <= 4, "rc_count counts masks of up to 4 bits");
static int rc_count(unsigned a) { return (int)(0x4332322132212110ull >> (4 * (a & 15u)) & 15u); }

/* lane l leaves its group: its state back into its rc_data */
static void rc_flight_leave(rc_flight *f, int l) {
  const int G = f->grp[l], j = f->slot[l];
  rc_lane_group *g = &f->g[G];
  f->kernel_steps[f->kind[G]] += (long)g->kd[j] - g->step0[j];
  rc_group_leave(f->m[l], f->d[l], g, j);
  f->act[G] &= ~(1u << j);
  if (!f->act[G]) f->kind[G] = -1;
  f->grp[l] = -1;
}

/* lane l (outside) into group G of kernel k, a free slot; false when the
 * kernel cannot take its next step */
static bool rc_flight_put(rc_flight *f, int l, int k, int G) {
  int j = 0;
  while (f->act[G] >> j & 1u) j++;
  if (!rc_kernels[k].enter(f->m[l], f->d[l], &f->g[G], j)) return false;
  f->kind[G] = (signed char)k;
  f->act[G] |= 1u << j;
  f->lane_at[G][j] = (signed char)l;
  f->grp[l] = (signed char)G, f->slot[l] = (signed char)j;
  return true;
}

/* the fullest group of kernel k with a free slot (-1: none) */
static int rc_flight_open(const rc_flight *f, int k, int skip) {
  int best = -1;
  for (int G = 0; G < f->n_groups; G++)
    if (G != skip && f->kind[G] == k && rc_count(f->act[G]) < RC_VW &&
        (best < 0 || rc_count(f->act[G]) > rc_count(f->act[best])))
      best = G;
  return best;
}

/* the lanes of kernel k's part-filled groups moved together: every group of k
 * full but one */
static void rc_flight_pack(rc_flight *f, int k) {
  for (;;) {
    int into = rc_flight_open(f, k, -1);
    if (into < 0) return;
    int from = -1; /* the emptiest other open group */
    for (int G = 0; G < f->n_groups; G++)
      if (G != into && f->kind[G] == k && rc_count(f->act[G]) < RC_VW &&
          (from < 0 || rc_count(f->act[G]) < rc_count(f->act[from])))
        from = G;
    if (from < 0) return;
    const int l = f->lane_at[from][__builtin_ctz(f->act[from])];
    rc_flight_leave(f, l);
    rc_flight_put(f, l, k, into); /* when it cannot enter, it steps outside */
  }
}

/* lane l (outside) into a group of its phase's kernel; false when none takes it */
static bool rc_flight_join(rc_flight *f, int l) {
  const int k = rc_kernel_of(f->m[l], f->d[l]);
  if (k < 0) return false;
  int G = rc_flight_open(f, k, -1);
  if (G < 0) {
    for (int pass = 0; pass < 2 && G < 0; pass++) {
      for (int H = 0; H < f->n_groups && G < 0; H++)
        if (f->kind[H] < 0) G = H;
      /* no free group: with every kernel's lanes packed one is free */
      for (int q = 0; q < RC_KERNELS && G < 0 && pass == 0; q++) rc_flight_pack(f, q);
    }
    if (G < 0) return false;
  }
  return rc_flight_put(f, l, k, G);
}

/* the full group of kernel k that ran longest ago, other than the n in
 * skip (-1: none): groups of a kernel take turns, so that no lane waits in a
 * full group while the others of its kernel run (it would hold its batch of a
 * sweep back from the writer until the range drains) */
static int rc_flight_oldest(const rc_flight *f, int k, const int *skip, int n) {
  int best = -1;
  for (int G = 0; G < f->n_groups; G++) {
    if (f->kind[G] != k || rc_count(f->act[G]) != RC_VW) continue;
    bool taken = false;
    for (int i = 0; i < n && !taken; i++) taken = skip[i] == G;
    if (!taken && (best < 0 || f->ran[G] < f->ran[best])) best = G;
  }
  return best;
}

/* the full groups of kernel k */
static int rc_flight_fulls(const rc_flight *f, int k) {
  int n = 0;
  for (int G = 0; G < f->n_groups; G++) n += f->kind[G] == k && rc_count(f->act[G]) == RC_VW;
  return n;
}

/* the group to run next: a full one (the short phases first), else, with lanes
 * still to come, the kernel with a vector's worth of lanes packed, else the
 * fullest group; -1 when no lane is in a group */
static int rc_flight_pick(rc_flight *f, bool draining) {
  static const int order[RC_KERNELS] = {RC_K_FLY, RC_K_P4, RC_K_P3, RC_K_P1, RC_K_P2, RC_K_STEADY};
  /* a whole vector first: two full groups where a vector holds two */
  for (int need = f->wide ? 2 : 1; need >= 1; need--)
    for (int o = 0; o < RC_KERNELS; o++)
      if (rc_flight_fulls(f, order[o]) >= need) return rc_flight_oldest(f, order[o], NULL, 0);
  int lanes[RC_KERNELS] = {0};
  for (int G = 0; G < f->n_groups; G++)
    if (f->kind[G] >= 0) lanes[f->kind[G]] += rc_count(f->act[G]);
  if (!draining)
    for (int o = 0; o < RC_KERNELS; o++)
      if (lanes[order[o]] >= RC_VW) {
        rc_flight_pack(f, order[o]);
        const int G = rc_flight_oldest(f, order[o], NULL, 0);
        if (G >= 0) return G;
      }
  int best = -1;
  for (int G = 0; G < f->n_groups; G++)
    if (f->kind[G] >= 0 && (best < 0 || rc_count(f->act[G]) > rc_count(f->act[best]))) best = G;
  return best;
}

/* full groups of kernel k other than G, the ones that ran longest ago, into
 * gs[1 ..] (at most n - 1); their number plus one */
static int rc_flight_more(const rc_flight *f, int k, int G, int *gs, int n) {
  int ng = 1;
  gs[0] = G;
  if (rc_count(f->act[G]) < RC_VW) return ng;
  while (ng < n) {
    const int H = rc_flight_oldest(f, k, gs, ng);
    if (H < 0) break;
    gs[ng++] = H;
  }
  return ng;
}

/* run group G (with other full groups of its kernel, as many as the kernel
 * takes) until a lane cannot take the next step; those lanes leave */
static void rc_flight_run(rc_flight *f, int G) {
  const int k = f->kind[G];
  int gi[RC_KERNEL_CHAINS];
  unsigned out[RC_KERNEL_CHAINS], act[RC_KERNEL_CHAINS];
  rc_lane_group *gs[RC_KERNEL_CHAINS];
  const rc_kernel_entry *ke = &rc_kernels[k];
  const int ng = rc_flight_more(f, k, G, gi, f->wide ? ke->chains8 : ke->chains);
  rc_kernel_run_fn *run = f->wide ? ke->run8 : ke->run;
  for (int i = 0; i < ng; i++) gs[i] = &f->g[gi[i]], act[i] = f->act[gi[i]];
  const double kd0 = gs[0]->kd[__builtin_ctz(act[0])];
  f->runs++;
  for (int i = 0; i < ng; i++) f->ran[gi[i]] = f->runs;
  f->kernel_runs[k]++;
  f->wide_runs[k] += f->wide && ng > 1;
  f->chain_runs[k] += ng > (f->wide ? 2 : 1);
  if (f->clock) {
    const uint64_t t0 = f->clock();
    run(gs, act, out, ng);
    f->kernel_ticks[k] += f->clock() - t0;
  } else {
    run(gs, act, out, ng);
  }
  const long gsteps = ng * (long)(gs[0]->kd[__builtin_ctz(act[0])] - kd0);
  f->vector_steps[k] += gsteps;
  f->group_steps[k] += gsteps;
  if (f->wide && ng > 1) f->wide_steps[k] += gsteps;
  bool left = false;
  for (int i = 0; i < ng; i++)
    for (int j = 0; j < RC_VW; j++)
      if (out[i] >> j & 1u) {
        /* a contact kernel's lane off its valve segment runs on with the next */
        const int l = f->lane_at[gi[i]][j];
        if (k == RC_K_STEADY || k == RC_K_P2 || !rc_group_revalve(f->m[l], gs[i], j)) {
          rc_flight_leave(f, l);
          left = true;
        }
      }
  /* every group of k full but one: lanes join the fullest group, so a second
   * part-filled one would wait until the range drains */
  if (left) rc_flight_pack(f, k);
}

long rc_lanes_run_stats(int w, rc_data *const *d, rc_lanes_next_fn next, rc_lanes_done_fn done,
                        void *user, rc_lanes_stats *stats) {
  return rc_lanes_run_opts(w, d, next, done, user, stats, NULL);
}

long rc_lanes_run_clocked(int w, rc_data *const *d, rc_lanes_next_fn next, rc_lanes_done_fn done,
                          void *user, rc_lanes_stats *stats, rc_lanes_clock_fn clock) {
  const rc_lanes_opts o = {.clock = clock};
  return rc_lanes_run_opts(w, d, next, done, user, stats, &o);
}

int rc_lanes_width(void) { return RC_LANES_VECTOR && rc_lanes8_cpu() ? 8 : 4; }

long rc_lanes_run_opts(int w, rc_data *const *d, rc_lanes_next_fn next, rc_lanes_done_fn done,
                       void *user, rc_lanes_stats *stats, const rc_lanes_opts *opts) {
  const rc_lanes_clock_fn clock = opts ? opts->clock : NULL;
  const int width = opts && opts->width == 4 ? 4 : rc_lanes_width();
  const uint64_t t_start = clock ? clock() : 0;
  if (w > RC_LANES_MAX) w = RC_LANES_MAX;
  if (w < 1) w = 1;
  rc_flight f_, *f = &f_;
  f->w = w;
  f->d = d;
  f->n_groups = (w + RC_VW - 1) / RC_VW + RC_KERNELS;
  if (f->n_groups > RC_LANES_GROUPS) f->n_groups = RC_LANES_GROUPS;
  memset(f->g, 0, (size_t)f->n_groups * sizeof f->g[0]); /* idle slots compute on zeros */
  memset(f->ran, 0, sizeof f->ran);
  f->runs = 0;
  for (int G = 0; G < f->n_groups; G++) f->kind[G] = -1, f->act[G] = 0;
  for (int k = 0; k < RC_KERNELS; k++)
    f->kernel_steps[k] = 0, f->vector_steps[k] = 0, f->kernel_runs[k] = 0, f->kernel_ticks[k] = 0;
  f->clock = clock;
  f->wide = width == 8;
  for (int k = 0; k < RC_KERNELS; k++) f->wide_runs[k] = 0, f->group_steps[k] = 0, f->wide_steps[k] = 0,
                                    f->chain_runs[k] = 0;
  uint64_t tag[RC_LANES_MAX];
  bool live[RC_LANES_MAX] = {false};
  int n_live = 0;
  bool draining = false; /* next() has run out */
  long steps = 0;
  for (int l = 0; l < w; l++) {
    f->grp[l] = -1;
    rc_inputs in;
    if (draining || !next(user, l, &f->m[l], &in, &tag[l])) {
      draining = true;
      continue;
    }
    rc_sim_reset(f->m[l], &in, d[l]);
    live[l] = true;
    n_live++;
  }
  while (n_live > 0) {
    /* the lanes outside the groups: scalar steps until the lane joins one (or
     * runs out of samples) */
    for (int l = 0; l < w; l++) {
      if (!live[l] || f->grp[l] >= 0) continue;
      for (;;) {
        if (rc_sim_step(f->m[l], d[l], NULL) != RC_OUTCOME_NONE) {
          steps += d[l]->res.steps;
          done(user, l, tag[l], d[l]);
          rc_inputs in;
          if (draining || !next(user, l, &f->m[l], &in, &tag[l])) {
            draining = true;
            live[l] = false;
            n_live--;
            break;
          }
          rc_sim_reset(f->m[l], &in, d[l]);
          continue;
        }
        if (RC_LANES_VECTOR && rc_flight_join(f, l)) break;
      }
    }
    const int G = rc_flight_pick(f, draining);
    if (G < 0) continue;
    rc_flight_run(f, G);
  }
  if (stats) {
    const long *ks = f->kernel_steps, *vs = f->vector_steps;
    *stats = (rc_lanes_stats){steps,
                              ks[RC_K_P2] + ks[RC_K_STEADY],
                              ks[RC_K_P1],
                              ks[RC_K_P3],
                              ks[RC_K_P4],
                              ks[RC_K_STEADY],
                              {vs[RC_K_P2] + vs[RC_K_STEADY], vs[RC_K_P1], vs[RC_K_P3],
                               vs[RC_K_P4], vs[RC_K_FLY]},
                              {0},
                              {0},
                              clock ? clock() - t_start : 0,
                              width,
                              {0},
                              {0},
                              {0},
                              {0},
                              ks[RC_K_FLY]};
    _Static_assert(RC_KERNELS == 6, "rc_lanes_stats holds the kernels in rc_kernel's order");
    for (int k = 0; k < RC_KERNELS; k++)
      stats->kernel_runs[k] = f->kernel_runs[k], stats->kernel_ticks[k] = f->kernel_ticks[k],
      stats->wide_runs[k] = f->wide_runs[k], stats->group_steps[k] = f->group_steps[k],
      stats->wide_steps[k] = f->wide_steps[k], stats->chain_runs[k] = f->chain_runs[k];
  }
  return steps;
}


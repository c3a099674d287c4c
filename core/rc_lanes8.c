/* rc_lanes8.c - the lane kernels 8 lanes a vector, for CPUs with AVX-512: the
 * kernels of core/rc_lanes_p2.c and core/rc_lanes_contact.c compiled once more
 * for x86-64-v4 with RC_VW 8 (the same text, so the same operations in the
 * same order: the scalar core's bits), run on two groups of 4 side by side.
 *
 * The scheduler keeps its groups of 4; an 8-wide run copies the rows of two
 * groups into one rc_lane_group8 (lanes 0-3 and 4-7), runs the kernel on it
 * and copies the rows back. Only this file is compiled for AVX-512, and the
 * engine calls it only where rc_lanes8_cpu() says the CPU has it. */
#if defined(__x86_64__) && defined(__ELF__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(__SANITIZE_ADDRESS__) && defined(__OPTIMIZE__) && !defined(RC_LANES_NO_VECTOR)
#define RC_LANES8 1
#pragma GCC target("arch=x86-64-v4")
#define RC_VW 8
#include "core/rc_lanes_p2.c"
#include "core/rc_lanes_contact.c"
#else
#define RC_LANES8 0
#include "core/rc_lanes_kernels.h"
#endif

#include <stddef.h>
#include <string.h>

bool rc_lanes8_cpu(void) {
#if RC_LANES8
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
         __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bw");
#else
  return false;
#endif
}

#if RC_LANES8
/* the rows of a group: 32 bytes each in rc_lane_group, 64 in rc_lane_group8 */
#define RC_ROWS (sizeof(rc_lane_group8) / 64)
_Static_assert(offsetof(rc_lane_group, step0) == RC_ROWS * 32 && sizeof(rc_lane_group8) % 64 == 0,
               "rc_lane_group8 holds two groups' rows side by side");

/* groups a and b (NULL: an empty half, zeros) into g8 */
static void rc_pair_load(rc_lane_group8 *g8, const rc_lane_group *a, const rc_lane_group *b) {
  char *p = (char *)g8;
  const char *pa = (const char *)a, *pb = (const char *)b;
  for (size_t r = 0; r < RC_ROWS; r++) {
    memcpy(p + 64 * r, pa + 32 * r, 32);
    if (b)
      memcpy(p + 64 * r + 32, pb + 32 * r, 32);
    else
      memset(p + 64 * r + 32, 0, 32);
  }
}

/* g8's rows back into groups a and b (NULL: none) */
static void rc_pair_store(const rc_lane_group8 *g8, rc_lane_group *a, rc_lane_group *b) {
  const char *p = (const char *)g8;
  char *pa = (char *)a, *pb = (char *)b;
  for (size_t r = 0; r < RC_ROWS; r++) {
    memcpy(pa + 32 * r, p + 64 * r, 32);
    if (b) memcpy(pb + 32 * r, p + 64 * r + 32, 32);
  }
}

typedef void rc_kernel8_fn(rc_lane_group8 *const *gs, const unsigned *active, unsigned *out,
                           int ng);

/* ng groups as (ng + 1)/2 pairs through the 8-wide kernel k8 */
static void rc_pairs_run(rc_kernel8_fn *k8, rc_lane_group *const *gs, const unsigned *active,
                         unsigned *out, int ng) {
  rc_lane_group8 g8[(RC_KERNEL_CHAINS + 1) / 2];
  /* (zeroed: gcc cannot see that ng >= 1 fills them) */
  rc_lane_group8 *p8[(RC_KERNEL_CHAINS + 1) / 2] = {NULL};
  unsigned a8[(RC_KERNEL_CHAINS + 1) / 2] = {0}, o8[(RC_KERNEL_CHAINS + 1) / 2];
  const int n8 = (ng + 1) / 2;
  for (int i = 0; i < n8; i++) {
    const bool two = 2 * i + 1 < ng;
    p8[i] = &g8[i];
    rc_pair_load(&g8[i], gs[2 * i], two ? gs[2 * i + 1] : NULL);
    a8[i] = active[2 * i] | (two ? active[2 * i + 1] << 4 : 0u);
  }
  k8(p8, a8, o8, n8);
  for (int i = 0; i < n8; i++) {
    const bool two = 2 * i + 1 < ng;
    rc_pair_store(&g8[i], gs[2 * i], two ? gs[2 * i + 1] : NULL);
    out[2 * i] = o8[i] & 15u;
    if (two) out[2 * i + 1] = o8[i] >> 4;
  }
}

#define RC_KERNEL8_(name, run4, run8)                                                     \
  void name(rc_lane_group *const *gs, const unsigned *active, unsigned *out, int ng) {    \
    if (ng == 1)                                                                          \
      run4(gs, active, out, ng);                                                          \
    else                                                                                  \
      rc_pairs_run(run8, gs, active, out, ng);                                            \
  }
RC_KERNEL8_(rc_kernel8_p2_run, rc_kernel_p2_run, rc_kernel_p2_run_8)
RC_KERNEL8_(rc_kernel8_p2_steady_run, rc_kernel_p2_steady_run, rc_kernel_p2_steady_run_8)
RC_KERNEL8_(rc_kernel8_p1_run, rc_kernel_p1_run, rc_kernel_p1_run_8)
RC_KERNEL8_(rc_kernel8_p3_run, rc_kernel_p3_run, rc_kernel_p3_run_8)
RC_KERNEL8_(rc_kernel8_p4_run, rc_kernel_p4_run, rc_kernel_p4_run_8)
RC_KERNEL8_(rc_kernel8_fly_run, rc_kernel_fly_run, rc_kernel_fly_run_8)
#undef RC_KERNEL8_

#else
/* no 8-wide copy: the 4-wide kernels (rc_lanes8_cpu() is false, the engine
 * never calls these) */
void rc_kernel8_p2_run(rc_lane_group *const *gs, const unsigned *a, unsigned *o, int ng) {
  rc_kernel_p2_run(gs, a, o, ng);
}
void rc_kernel8_p2_steady_run(rc_lane_group *const *gs, const unsigned *a, unsigned *o, int ng) {
  rc_kernel_p2_steady_run(gs, a, o, ng);
}
void rc_kernel8_p1_run(rc_lane_group *const *gs, const unsigned *a, unsigned *o, int ng) {
  rc_kernel_p1_run(gs, a, o, ng);
}
void rc_kernel8_p3_run(rc_lane_group *const *gs, const unsigned *a, unsigned *o, int ng) {
  rc_kernel_p3_run(gs, a, o, ng);
}
void rc_kernel8_p4_run(rc_lane_group *const *gs, const unsigned *a, unsigned *o, int ng) {
  rc_kernel_p4_run(gs, a, o, ng);
}
void rc_kernel8_fly_run(rc_lane_group *const *gs, const unsigned *a, unsigned *o, int ng) {
  rc_kernel_fly_run(gs, a, o, ng);
}
#endif

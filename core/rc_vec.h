/* rc_vec.h - the lane vector: RC_VW doubles in one GCC/Clang vector, its masks,
 * loads, stores, selects, and the physics of core/rc_phys_expr.h on it
 * (rc_vphys_*), the same text the scalar core runs (core/rc_phys.h).
 *
 * A mask has all bits set in a lane for true, none for false (the vector
 * extension's comparisons give that). The helpers always inline: their vector
 * return never crosses a call, whatever the target's vector ABI. */
#ifndef RC_VEC_H
#define RC_VEC_H

#include <float.h>
#include <stdbool.h>
#include <string.h>

#if defined(__GNUC__) && !defined(RC_LANES_NO_VECTOR)
#define RC_LANES_VECTOR 1
#else
#define RC_LANES_VECTOR 0
#endif

/* lanes of one vector of doubles: 4 (a kernel group), or 8 in the file that
 * defines RC_VW 8 before it includes this one (core/rc_lanes8.c: two groups
 * side by side, AVX-512) */
#ifndef RC_VW
#define RC_VW 4
#endif
_Static_assert(RC_VW == 4 || RC_VW == 8, "the lane helpers are written out for 4 or 8 lanes");

/* the 4-wide kernels in copies for AVX-512, AVX2 and SSE2, one chosen at run
 * time (GCC on x86-64 ELF, optimized builds: an unoptimized build, for
 * coverage or the sanitizers, has the one generic copy); the 8-wide file is
 * compiled for x86-64-v4 as a whole */
#if defined(__x86_64__) && defined(__ELF__) && !defined(__clang__) && \
    !defined(__SANITIZE_ADDRESS__) && defined(__OPTIMIZE__) && RC_VW == 4
#define RC_KERNEL_CLONES __attribute__((target_clones("arch=x86-64-v4", "avx2", "default")))
#else
#define RC_KERNEL_CLONES
#endif

/* a mask word of one lane: all bits set for true */
static const long long rc_true = -1;

#if RC_LANES_VECTOR
#pragma GCC diagnostic ignored "-Wpsabi"

typedef double rc_vd __attribute__((vector_size(RC_VW * sizeof(double))));
typedef long long rc_vm __attribute__((vector_size(RC_VW * sizeof(double))));

#define RC_AI_ inline __attribute__((always_inline)) /* after static */

/* ---- loads, stores, selects ---- */

static RC_AI_ rc_vd rc_ld(const double *p) {
  rc_vd v;
  memcpy(&v, p, sizeof v);
  return v;
}
static RC_AI_ rc_vm rc_ldm(const long long *p) {
  rc_vm v;
  memcpy(&v, p, sizeof v);
  return v;
}
/* m ? a : b, lane by lane */
static RC_AI_ rc_vd rc_sel(rc_vm m, rc_vd a, rc_vd b) {
  return (rc_vd)((m & (rc_vm)a) | (~m & (rc_vm)b));
}
/* store the active lanes of v; the others belong to another kernel */
static RC_AI_ void rc_st_(double *p, rc_vd v, rc_vm act) {
  v = rc_sel(act, v, rc_ld(p));
  memcpy(p, &v, sizeof v);
}
#define rc_st(p, v) rc_st_((p), (v), act) /* act: the active lanes in scope */

/* fabs: the sign bit cleared */
static RC_AI_ rc_vd rc_vabs(rc_vd a) { return (rc_vd)((rc_vm)a & 0x7fffffffffffffffLL); }
/* copysign(a, b) */
static RC_AI_ rc_vd rc_vcopysign(rc_vd a, rc_vd b) {
  const long long sign = (long long)0x8000000000000000ULL;
  return (rc_vd)(((rc_vm)a & ~sign) | ((rc_vm)b & sign));
}

/* ---- masks and lane bits ---- */

/* the lane helpers below are written out for the lanes, without a loop or a
 * branch: they inline at dozens of sites, and a loop there is a branch per site.
 * With AVX-512 (the 8-wide file) a mask is one instruction from and to a mask
 * register. */
#if RC_VW == 8 && defined(__AVX512DQ__)
#include <immintrin.h>
static RC_AI_ bool rc_any(rc_vm m) { return _mm512_movepi64_mask((__m512i)m) != 0; }
static RC_AI_ rc_vm rc_active(unsigned active) { return (rc_vm)_mm512_movm_epi64((__mmask8)active); }
static RC_AI_ unsigned rc_bits(rc_vm fail) { return _mm512_movepi64_mask((__m512i)fail); }
#elif RC_VW == 8
static RC_AI_ bool rc_any(rc_vm m) {
  return (((m[0] | m[1]) | (m[2] | m[3])) | ((m[4] | m[5]) | (m[6] | m[7]))) != 0;
}
static RC_AI_ rc_vm rc_active(unsigned a) {
  rc_vm act = {-(long long)(a & 1u),        -(long long)((a >> 1) & 1u),
               -(long long)((a >> 2) & 1u), -(long long)((a >> 3) & 1u),
               -(long long)((a >> 4) & 1u), -(long long)((a >> 5) & 1u),
               -(long long)((a >> 6) & 1u), -(long long)((a >> 7) & 1u)};
  return act;
}
static RC_AI_ unsigned rc_bits(rc_vm f) {
  return (((unsigned)(f[0] & 1) | (unsigned)(f[1] & 1) << 1) |
          ((unsigned)(f[2] & 1) << 2 | (unsigned)(f[3] & 1) << 3)) |
         (((unsigned)(f[4] & 1) << 4 | (unsigned)(f[5] & 1) << 5) |
          ((unsigned)(f[6] & 1) << 6 | (unsigned)(f[7] & 1) << 7));
}
#else
static RC_AI_ bool rc_any(rc_vm m) { return ((m[0] | m[1]) | (m[2] | m[3])) != 0; }

/* bit j of active -> all ones (rc_true) or 0 in lane j */
static RC_AI_ rc_vm rc_active(unsigned active) {
  rc_vm act = {-(long long)(active & 1u), -(long long)((active >> 1) & 1u),
               -(long long)((active >> 2) & 1u), -(long long)((active >> 3) & 1u)};
  return act;
}

/* a lane's mask is all ones or 0: its lowest bit says which */
static RC_AI_ unsigned rc_bits(rc_vm fail) {
  return ((unsigned)(fail[0] & 1) | (unsigned)(fail[1] & 1) << 1) |
         ((unsigned)(fail[2] & 1) << 2 | (unsigned)(fail[3] & 1) << 3);
}
#endif

/* ---- the physics on vectors ---- */

#define RC_T rc_vd
#define RC_M rc_vm
#define RC_F(name) rc_vphys_##name
#define RC_K(c) ((c) - (rc_vd){0}) /* c - (+0) is c, -0 included */
#define RC_SEL(m, a, b) rc_sel((m), (a), (b))
#define RC_AND(a, b) ((a) & (b))
#define RC_OR(a, b) ((a) | (b))
#define RC_NOT(a) (~(a))
#define RC_ABS(a) rc_vabs(a)
#define RC_COPYSIGN(a, b) rc_vcopysign((a), (b))
#include "core/rc_phys_expr.h"

/* ---- sure sides: a comparison of a quotient decided without its division ----
 *
 * A lane where the helper says "sure" takes the branch the exact quotient
 * would; elsewhere (and for infinite or NaN values, never sure) the caller
 * divides. The margins (2^-40 relative, 2^-900 absolute) are far above the
 * rounding of the few operations involved (2^-53 relative each) and below any
 * physical resolution. */

/* the measured slip w_sl - (w_tg*i)/i (the controller's w_oc/i_tg) is above d
 * for sure where dw0 = w_sl - w_tg is: the quotient is w_tg within 3 ulps, so
 * |dw0| > d + (d + |w_sl| + |w_tg|)*2^-40 + 2^-900 is enough; near0 is the
 * part without w_tg (rc_vslip_near0) */
static RC_AI_ rc_vd rc_vslip_near0(rc_vd d, rc_vd w_sl) {
  return d + (d + rc_vabs(w_sl)) * 0x1p-40 + 0x1p-900;
}
static RC_AI_ rc_vm rc_vslip_far(rc_vd dw0, rc_vd w_tg, rc_vd near0) {
  return rc_vabs(dw0) > near0 + rc_vabs(w_tg) * 0x1p-40;
}

/* the Stribeck number S = a/F (F > 0) is at most S1 for sure where a <= *lo
 * and at least S2 (and above S1) where a >= *hi: lo = S1*(1 - 2^-40)*F and hi
 * = S2*(1 + 2^-40)*F where they, S1 and S2 are normal and finite, S1 < S2;
 * else NaN (no a is sure) */
static RC_AI_ void rc_vstribeck_bounds(rc_vd S1, rc_vd S2, rc_vd F, rc_vd *lo, rc_vd *hi) {
  const rc_vd nan = (rc_vd){0} + __builtin_nan("");
  const rc_vm pos = F > 0.0;
  const rc_vd l = S1 * (1.0 - 0x1p-40) * F, h = S2 * (1.0 + 0x1p-40) * F;
  const rc_vm ok_l = pos & (S1 >= 0x1p-1000) & (l >= 0x1p-1000) & (l <= DBL_MAX);
  const rc_vm ok_h = pos & (S1 < S2) & (S2 >= 0x1p-1000) & (h >= 0x1p-1000) & (h <= DBL_MAX);
  *lo = rc_sel(ok_l, l, nan);
  *hi = rc_sel(ok_h, h, nan);
}

#endif /* RC_LANES_VECTOR */
#endif

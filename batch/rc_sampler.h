/* rc_sampler.h - sampling plans: the unit-cube point of sample i (SPEC 8).
 *
 * A plan maps (seed, plan, N, i) to a point u in (0, 1)^dims and nothing else:
 * the same sample gets the same point whatever the thread count, shard or resume
 * point, and a point is computed in O(dims) without state, so workers can take
 * samples in any order.
 *   mc     Random123 Philox2x64-10, key = seed, counter = (i, RC_PLAN_STREAM | j)
 *          for dimension j (the sensor-noise stream uses counters below 2^63)
 *   lhs    Latin hypercube: stratum perm_j(i) of N in dimension j, with perm_j a
 *          keyed pseudo-random permutation of [0, N) (a Philox Feistel network
 *          with cycle walking: no table, so memory does not grow with N), and a
 *          Philox jitter inside the stratum
 *   sobol  the Sobol sequence of GSL (gsl_qrng_sobol, Antonov-Saleev Gray-code
 *          order, up to 40 dimensions): sample i is GSL's point i+1 (the
 *          all-zero point is skipped), computed directly from the direction
 *          numbers read off GSL at init; seed-independent, as a Sobol sequence is
 *   saltelli the design of Sobol indices (SPEC 8.3, batch/rc_sobol.h): n = N (d + 2)
 *          runs of d = dims inputs; sample i is row r = i mod N of block
 *          b = i / N (0 A, 1 B, 2 + k E_k = A with column k from B). A and B are
 *          the first and last d coordinates of point r of a 2d-dimensional
 *          point set: GSL's Sobol sequence (point r, from 0, Gray-code order)
 *          scrambled by a random linear matrix scramble (Matousek) and a random
 *          digital shift, both drawn from Philox under key = seed (so the design
 *          depends on the seed; the first N points are a scrambled (t, m, 2d)-net
 *          when N is a power of two), u = (integer + 1/2) 2^-30
 *   saltelli_mc the same design over Philox points: coordinate c of row r is
 *          the draw (r, RC_PLAN_STREAM | 4 << 56 | c) */
#ifndef RC_SAMPLER_H
#define RC_SAMPLER_H

#include <stdbool.h>
#include <stdint.h>

#include "core/rc_enums.h"
#include "core/rc_status.h"
#include "params/rc_params.h"

#define RC_PLAN_STREAM (UINT64_C(1) << 63)
#define RC_PLAN_MAX_DIMS 40
#define RC_SOBOL_BITS 30

typedef struct rc_sampler {
  rc_plan kind;
  uint64_t seed;
  uint64_t n;        /* samples of the whole sweep */
  int dims;
  /* lhs: Feistel network over the smallest power of four >= n */
  int feistel_half_bits;
  /* sobol: direction numbers v[j][bit], scaled to RC_SOBOL_BITS bits */
  uint32_t sobol_v[RC_PLAN_MAX_DIMS][RC_SOBOL_BITS];
  /* saltelli: row tuples N, the digital shift of each of the 2 dims coordinates
   * (sobol_v holds the scrambled direction numbers of the 2 dims coordinates) */
  uint64_t base_n;
  uint32_t sobol_shift[RC_PLAN_MAX_DIMS];
} rc_sampler;

/* set up a plan; fails on dims outside [0, RC_PLAN_MAX_DIMS], n = 0, or (sobol)
 * n >= 2^30. diag may be NULL. sobol ignores the seed and reads its direction
 * numbers off GSL's first 2^(L-1) <= n points, L the bit length of n: O(n dims) once
 * (about 0.7 s for n = 10^7 and 40 dims), then nothing that grows with n */
rc_status rc_sampler_init(rc_sampler *p, rc_plan kind, uint64_t seed, uint64_t n, int dims,
                       rc_diag *diag);

/* a Saltelli design: the block (0 A, 1 B, 2 + k E_k) and row of sample i */
void rc_sampler_saltelli_row(const rc_sampler *p, uint64_t i, int *block, uint64_t *row);

/* a plan of the Saltelli design (saltelli, saltelli_mc) */
bool rc_plan_is_saltelli(rc_plan kind);

/* point of sample i (0 <= i < n): u[j] in (0, 1) for j < dims; NaN for i >= n */
void rc_sampler_point(const rc_sampler *p, uint64_t i, double *u);

/* the LHS permutation: stratum of sample i in dimension j (exposed for tests);
 * UINT64_MAX for i >= n */
uint64_t rc_sampler_lhs_stratum(const rc_sampler *p, uint64_t i, int j);

#endif

/* rc_sampler.c - sampling plans: the unit-cube point of sample i (SPEC 8).
 *
 * Every point is a pure function of (seed, plan, n, i): no state is touched in
 * rc_sampler_point, so one const sampler serves all threads. Counter streams of
 * Philox2x64-10 (key = seed), second counter word (all above 2^63, the
 * sensor-noise stream of the core stays below):
 *   mc            RC_PLAN_STREAM | j                                 (word 0 = i)
 *   lhs Feistel   RC_PLAN_STREAM | RC_TAG_FEISTEL | (j << 8) | round (word 0 = half)
 *   lhs jitter    RC_PLAN_STREAM | RC_TAG_JITTER | j                 (word 0 = i) */
#include "batch/rc_sampler.h"

#include "core/rc_rng.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include <Random123/philox.h>
#include <gsl/gsl_qrng.h>

/* stream tags in bits 56..62 of the second counter word (mc uses tag 0) */
#define RC_TAG_FEISTEL (UINT64_C(1) << 56)
#define RC_TAG_JITTER (UINT64_C(2) << 56)
/* saltelli: the linear scramble (word 0 = coordinate * 32 + digit), the digital
 * shift (word 0 = coordinate); saltelli_mc: the points (word 0 = row) */
#define RC_TAG_SCRAMBLE (UINT64_C(3) << 56)
#define RC_TAG_SALTELLI_MC (UINT64_C(4) << 56)
#define RC_TAG_SHIFT (UINT64_C(5) << 56)

/* rounds of the LHS Feistel network (Luby-Rackoff: 4 give a strong permutation) */
#define RC_FEISTEL_ROUNDS 4

/* 2^-RC_SOBOL_BITS, the scale of GSL's Sobol numerators */
#define RC_SOBOL_SCALE (1.0 / (double)(UINT32_C(1) << RC_SOBOL_BITS))

static void rc_sampler_fail(rc_diag *diag, const char *what) {
  if (diag) snprintf(diag->msg, sizeof diag->msg, "sampling: %s", what);
}

/* number of significant bits of x (0 for 0) */
static int rc_bit_length(uint64_t x) {
  int b = 0;
  while (x) {
    b++;
    x >>= 1;
  }
  return b;
}

/* one Philox2x64-10 draw: first output word of counter (c0, c1) under key seed */
static uint64_t rc_philox(uint64_t seed, uint64_t c0, uint64_t c1) {
  return rc_philox2(seed, c0, c1).v[0];
}

/* one pass of the Feistel network over 2h bits: a bijection of [0, 4^h) */
static uint64_t rc_feistel(const rc_sampler *p, uint64_t x, int j) {
  const int h = p->feistel_half_bits;
  const uint64_t mask = (UINT64_C(1) << h) - 1; /* h <= 32 */
  uint64_t left = (x >> h) & mask;
  uint64_t right = x & mask;
  for (uint64_t r = 0; r < RC_FEISTEL_ROUNDS; r++) {
    uint64_t f =
        rc_philox(p->seed, right, RC_PLAN_STREAM | RC_TAG_FEISTEL | ((uint64_t)j << 8) | r) & mask;
    uint64_t next = left ^ f;
    left = right;
    right = next;
  }
  return (left << h) | right;
}

uint64_t rc_sampler_lhs_stratum(const rc_sampler *p, uint64_t i, int j) {
  /* cycle walking: apply the permutation of [0, 4^h) until the value falls back
   * into [0, n); it ends because the cycle through i < n holds a value < n, and
   * takes fewer than 4 passes on average since 4^h < 4 n */
  if (i >= p->n) return UINT64_MAX;
  uint64_t x = i;
  do {
    x = rc_feistel(p, x, j);
  } while (x >= p->n);
  return x;
}

/* Sobol direction numbers v_b of every dimension, read off GSL's own output:
 * GSL's k-th output (k = 1, 2, ...) is x_k = x_{k-1} XOR v_{c(k-1)}, c(m) the
 * lowest zero bit of m, x_0 = 0, so v_b = x_{2^b} XOR x_{2^b - 1}. Samples i < n
 * use x_{i+1} = XOR of v_b over the bits of gray(i+1) < 2^L, L = bit length of n,
 * so v_0 .. v_{L-1} are needed: 2^(L-1) <= n sequential points, once. Every
 * output read is checked to be an integer multiple of 2^-RC_SOBOL_BITS and to
 * follow the Gray-code recurrence with the numbers recovered so far. */
static rc_status rc_sobol_read_gsl(rc_sampler *p, rc_diag *diag) {
  const int dims = p->dims;
  const int bits = rc_bit_length(p->n);
  const uint64_t last = UINT64_C(1) << (bits - 1);
  const double scale = (double)(UINT32_C(1) << RC_SOBOL_BITS);
  gsl_qrng *q = gsl_qrng_alloc(gsl_qrng_sobol, (unsigned)dims);
  double x[RC_PLAN_MAX_DIMS];
  uint32_t prev[RC_PLAN_MAX_DIMS] = {0};
  rc_status rc = RC_OK;

  if (!q) {
    rc_sampler_fail(diag, "cannot allocate GSL's Sobol generator");
    return RC_ERR_NOMEM;
  }
  for (uint64_t k = 1; k <= last; k++) {
    /* c(k-1): the bit that flips from point k-1 to point k */
    int c = 0;
    while (((k - 1) >> c) & 1) c++;
    if (gsl_qrng_get(q, x) != 0) {
      rc_sampler_fail(diag, "GSL's Sobol generator stopped early");
      rc = RC_ERR_INTERNAL;
      goto cleanup;
    }
    for (int j = 0; j < dims; j++) {
      double t = x[j] * scale;
      if (!(t >= 0 && t < scale) || t != floor(t)) {
        rc_sampler_fail(diag, "GSL's Sobol output is not a multiple of 2^-30");
        rc = RC_ERR_INTERNAL;
        goto cleanup;
      }
      uint32_t num = (uint32_t)t;
      uint32_t step = num ^ prev[j];
      if ((k & (k - 1)) == 0) {
        p->sobol_v[j][c] = step;
      } else if (step != p->sobol_v[j][c]) {
        rc_sampler_fail(diag, "GSL's Sobol output does not follow the Gray-code order");
        rc = RC_ERR_INTERNAL;
        goto cleanup;
      }
      prev[j] = num;
    }
  }

cleanup:
  gsl_qrng_free(q);
  return rc;
}

static rc_status rc_saltelli_init(rc_sampler *p, rc_plan kind, uint64_t seed, uint64_t n,
                                  int dims, rc_diag *diag);

rc_status rc_sampler_init(rc_sampler *p, rc_plan kind, uint64_t seed, uint64_t n, int dims,
                          rc_diag *diag) {
  memset(p, 0, sizeof *p);
  if ((int)kind < 0 || kind >= RC_PLAN_COUNT_) {
    rc_sampler_fail(diag, "unknown sampling plan");
    return RC_ERR_VALUE;
  }
  if (dims < 0 || dims > RC_PLAN_MAX_DIMS) {
    rc_sampler_fail(diag, "the number of sampled inputs must lie in [0, 40]");
    return RC_ERR_RANGE;
  }
  if (n == 0) {
    rc_sampler_fail(diag, "a sweep needs at least one sample");
    return RC_ERR_RANGE;
  }
  if (rc_plan_is_saltelli(kind)) return rc_saltelli_init(p, kind, seed, n, dims, diag);
  if (kind == RC_PLAN_SOBOL && n >= (UINT64_C(1) << RC_SOBOL_BITS)) {
    rc_sampler_fail(diag, "a Sobol sweep holds fewer than 2^30 samples (GSL's 30 bits)");
    return RC_ERR_RANGE;
  }
  p->kind = kind;
  p->seed = seed;
  p->n = n;
  p->dims = dims;

  /* lhs: half of the bits of the smallest power of four >= n */
  if (kind == RC_PLAN_LHS) p->feistel_half_bits = (rc_bit_length(n - 1) + 1) / 2;

  /* sobol: the seed is not used (GSL's sequence is unscrambled) */
  if (kind == RC_PLAN_SOBOL && dims > 0) {
    rc_status rc = rc_sobol_read_gsl(p, diag);
    if (rc != RC_OK) return rc;
  }
  return RC_OK;
}

bool rc_plan_is_saltelli(rc_plan kind) {
  return kind == RC_PLAN_SALTELLI || kind == RC_PLAN_SALTELLI_MC;
}

/* parity of the set bits of x */
static uint32_t rc_parity(uint32_t x) {
  x ^= x >> 16;
  x ^= x >> 8;
  x ^= x >> 4;
  x ^= x >> 2;
  x ^= x >> 1;
  return x & 1;
}

/* Matousek's linear matrix scramble of coordinate c: output digit k (k = 0 the
 * most significant, bit RC_SOBOL_BITS - 1) is input digit k XOR a random subset
 * of the more significant input digits; applied to the direction numbers (it
 * is linear over GF(2)), then a random digital shift */
static void rc_saltelli_scramble(rc_sampler *p, int c) {
  const uint32_t all = (UINT32_C(1) << RC_SOBOL_BITS) - 1;
  uint32_t row[RC_SOBOL_BITS];
  for (int k = 0; k < RC_SOBOL_BITS; k++) {
    uint32_t own = UINT32_C(1) << (RC_SOBOL_BITS - 1 - k);
    uint32_t above = all & ~((own << 1) - 1);
    uint32_t r = (uint32_t)rc_philox(p->seed, (uint64_t)c * 32 + (uint64_t)k,
                                     RC_PLAN_STREAM | RC_TAG_SCRAMBLE);
    row[k] = own | (r & above);
  }
  for (int b = 0; b < RC_SOBOL_BITS; b++) {
    uint32_t v = p->sobol_v[c][b], out = 0;
    for (int k = 0; k < RC_SOBOL_BITS; k++)
      out |= rc_parity(row[k] & v) << (RC_SOBOL_BITS - 1 - k);
    p->sobol_v[c][b] = out;
  }
  p->sobol_shift[c] = (uint32_t)rc_philox(p->seed, (uint64_t)c, RC_PLAN_STREAM | RC_TAG_SHIFT) & all;
}

static rc_status rc_saltelli_init(rc_sampler *p, rc_plan kind, uint64_t seed, uint64_t n,
                                  int dims, rc_diag *diag) {
  if (dims < 1 || 2 * dims > RC_PLAN_MAX_DIMS) {
    rc_sampler_fail(diag, "a Saltelli design takes 1 to 20 spread inputs (A and B use 2d "
                          "dimensions of at most 40)");
    return RC_ERR_RANGE;
  }
  if (n % (uint64_t)(dims + 2) != 0) {
    if (diag)
      snprintf(diag->msg, sizeof diag->msg,
               "sampling: a Saltelli design of %d inputs has N (d + 2) runs: %llu is not a "
               "multiple of %d",
               dims, (unsigned long long)n, dims + 2);
    return RC_ERR_RANGE;
  }
  p->kind = kind;
  p->seed = seed;
  p->n = n;
  p->dims = dims;
  p->base_n = n / (uint64_t)(dims + 2);
  if (kind == RC_PLAN_SALTELLI_MC) return RC_OK;
  if (p->base_n >= (UINT64_C(1) << RC_SOBOL_BITS)) {
    rc_sampler_fail(diag, "a Saltelli design over Sobol points holds fewer than 2^30 rows");
    return RC_ERR_RANGE;
  }
  /* the direction numbers of 2d coordinates for points 0 .. N - 1 */
  p->n = p->base_n;
  p->dims = 2 * dims;
  rc_status rc = rc_sobol_read_gsl(p, diag);
  p->n = n;
  p->dims = dims;
  if (rc != RC_OK) return rc;
  for (int c = 0; c < 2 * dims; c++) rc_saltelli_scramble(p, c);
  return RC_OK;
}

void rc_sampler_saltelli_row(const rc_sampler *p, uint64_t i, int *block, uint64_t *row) {
  uint64_t nb = p->base_n ? p->base_n : 1;
  *block = (int)(i / nb);
  *row = i % nb;
}

/* coordinate c of row r of the 2d-dimensional point set */
static double rc_saltelli_coord(const rc_sampler *p, uint64_t r, int c) {
  if (p->kind == RC_PLAN_SALTELLI_MC)
    return rc_u01(rc_philox(p->seed, r, RC_PLAN_STREAM | RC_TAG_SALTELLI_MC | (uint64_t)c));
  const uint64_t g = r ^ (r >> 1);
  uint32_t num = p->sobol_shift[c];
  for (int b = 0; (g >> b) != 0; b++)
    if ((g >> b) & 1) num ^= p->sobol_v[c][b];
  return ((double)num + 0.5) * RC_SOBOL_SCALE;
}

static void rc_saltelli_point(const rc_sampler *p, uint64_t i, double *u) {
  int block;
  uint64_t r;
  rc_sampler_saltelli_row(p, i, &block, &r);
  for (int j = 0; j < p->dims; j++) {
    /* A: the first d coordinates; B: the last d; E_k: A with column k from B */
    bool from_b = block == 1 || (block >= 2 && j == block - 2);
    u[j] = rc_saltelli_coord(p, r, from_b ? p->dims + j : j);
  }
}

/* (s + jitter) / n, kept below 1 and inside stratum s where rounding allows */
static double rc_lhs_coordinate(uint64_t s, uint64_t n, double jitter) {
  double t = (double)s + jitter;
  double top = (double)(s + 1);
  if (t >= top) t = nextafter(top, 0.0);
  double u = t / (double)n;
  if (u >= 1.0) u = nextafter(1.0, 0.0);
  return u;
}

void rc_sampler_point(const rc_sampler *p, uint64_t i, double *u) {
  /* outside the sweep: NaN, never a point of another sample */
  if (i >= p->n) {
    for (int j = 0; j < p->dims; j++) u[j] = NAN;
    return;
  }
  switch (p->kind) {
    case RC_PLAN_MC:
      for (int j = 0; j < p->dims; j++)
        u[j] = rc_u01(rc_philox(p->seed, i, RC_PLAN_STREAM | (uint64_t)j));
      break;
    case RC_PLAN_LHS:
      for (int j = 0; j < p->dims; j++) {
        uint64_t s = rc_sampler_lhs_stratum(p, i, j);
        double jitter =
            rc_u01(rc_philox(p->seed, i, RC_PLAN_STREAM | RC_TAG_JITTER | (uint64_t)j));
        u[j] = rc_lhs_coordinate(s, p->n, jitter);
      }
      break;
    case RC_PLAN_SOBOL: {
      /* GSL's point i+1: XOR of the direction numbers over the bits of its Gray code */
      const uint64_t g = (i + 1) ^ ((i + 1) >> 1);
      for (int j = 0; j < p->dims; j++) {
        uint32_t num = 0;
        for (int b = 0; (g >> b) != 0; b++)
          if ((g >> b) & 1) num ^= p->sobol_v[j][b];
        u[j] = (double)num * RC_SOBOL_SCALE;
      }
      break;
    }
    case RC_PLAN_SALTELLI:
    case RC_PLAN_SALTELLI_MC:
      rc_saltelli_point(p, i, u);
      break;
    default:
      for (int j = 0; j < p->dims; j++) u[j] = NAN;
      break;
  }
}

/* rc_sobol.h - Sobol sensitivity indices from a Saltelli design (SPEC 8.3).
 *
 * The design has N row tuples and d inputs: the outputs Y of the blocks A, B,
 * E_1 .. E_d (E_i = A with column i taken from B), block-major as they are
 * stored: y[b * N + r] is row r of block b (b = 0 A, 1 B, 2 + i E_i).
 *   V    = Var(Y) over the 2N rows of A and B (divided by 2N, as SALib)
 *   S_i  = mean(Y_B (Y_Ei - Y_A)) / V          (Saltelli 2010)
 *   ST_i = mean((Y_A - Y_Ei)^2) / (2 V)        (Jansen 1999)
 * Y is first centred on its mean over every usable row of the design, as
 * OpenTURNS and SALib do: S_i's estimator is not shift-invariant, and on raw
 * values its variance grows with (mean / sd)^2 (t_engage: about 20^2). V and
 * ST_i do not change. So the indices equal SALib's sobol.analyze up to
 * rounding, and OpenTURNS' MauntzKucherenkoSensitivityAlgorithm (first order)
 * and JansenSensitivityAlgorithm (total) up to O(1/N) (they divide by N - 1 and
 * take V from block A alone).
 *
 * 95 % intervals: bootstrap percentile intervals over the N row tuples (a
 * tuple is resampled whole, with its d + 2 rows), the same resamples for every
 * index and every metric. Resample b, draw k picks tuple
 * floor(w N / 2^32), w a 32-bit half of Philox2x64-10 under key = seed at
 * counter (k / 4, RC_SOBOL_BOOT_STREAM | b) (bias below N / 2^32). A tuple with
 * a non-finite value of a metric (t_engage of a run that did not engage, say)
 * is left out for that metric, in the estimate and in every resample; the
 * count is reported. The result is a pure function of (y, N, d, seed,
 * resamples): bit-identical for any thread count. */
#ifndef RC_SOBOL_H
#define RC_SOBOL_H

#include <stdbool.h>
#include <stdint.h>

#include "core/rc_status.h"

/* inputs of a design (RC_PLAN_MAX_DIMS / 2: A and B take 2d dimensions) */
#define RC_SOBOL_MAX_INPUTS 20
#define RC_SOBOL_RESAMPLES 500
/* the bootstrap's counter stream (second counter word) */
#define RC_SOBOL_BOOT_STREAM ((UINT64_C(1) << 63) | (UINT64_C(6) << 56))

/* a metric that varies (not every value of the tuple equal) in fewer tuples than
 * this gets no indices: there the bootstrap intervals stop covering. Measured on
 * the indicator 1{U1 < a} 1{U2 < a} (300 seeds a case, docs/sensitivity.md):
 * ST_1's interval held the true value in 23-29 % of the seeds with fewer than 3
 * varying tuples, 65-73 % with 3-5, 79-86 % with 6-9, 89-94 % with 10-19 and
 * 95-97 % from 20 on */
#define RC_SOBOL_MIN_VARYING 20
/* below this many varying tuples S_i's intervals are not to be trusted (S_1
 * held in 39-85 % of the seeds at 37-75 varying tuples, 91-96 % at 65-131): a
 * warning on every index */
#define RC_SOBOL_S_VARYING 100

/* an index whose 95 % interval ends below this is negligible, resolved as such:
 * its interval may be wider than the index without a warning */
#define RC_SOBOL_NEGLIGIBLE 0.05

/* warnings of one index (bits) */
enum {
  RC_SOBOL_WIDE_S = 1,    /* S_i's interval is wider than |S_i| and reaches RC_SOBOL_NEGLIGIBLE */
  RC_SOBOL_WIDE_ST = 2,   /* the same of ST_i */
  RC_SOBOL_ST_BELOW = 4,  /* ST_i < S_i beyond the intervals: too few samples */
  RC_SOBOL_FEW_S = 8      /* the metric varies in fewer than RC_SOBOL_S_VARYING tuples:
                           * S_i's interval is not to be trusted */
};

/* one input's indices */
typedef struct rc_sobol_index {
  double S, S_lo, S_hi;     /* first order and its 95 % interval [-] */
  double ST, ST_lo, ST_hi;  /* total and its 95 % interval [-] */
  int warn;                 /* RC_SOBOL_* bits */
} rc_sobol_index;

/* the indices of one metric */
typedef struct rc_sobol_result {
  int d;                    /* inputs */
  uint64_t n;               /* row tuples of the design */
  uint64_t used;            /* tuples whose d + 2 values are finite */
  double mean;              /* mean of Y over the used rows of A and B [metric unit] */
  double var;               /* V [metric unit^2] */
  double sum_S, sum_lo, sum_hi;  /* sum of the S_i and its 95 % interval [-] */
  rc_sobol_index in[RC_SOBOL_MAX_INPUTS];
  uint64_t varying;         /* used tuples whose d + 2 values are not all equal */
  int warn;                 /* the union of the inputs' warnings */
  bool constant;            /* V = 0 (or fewer than 2 tuples): no indices (NaN) */
  bool sparse;              /* varies, in fewer than RC_SOBOL_MIN_VARYING tuples: no
                             * indices (NaN) */
} rc_sobol_result;

/* the choices of an estimate */
typedef struct rc_sobol_opts {
  uint64_t seed;            /* bootstrap key */
  int resamples;            /* bootstrap resamples (0: none, the intervals are NaN) */
  int threads;              /* OpenMP threads of the bootstrap (>= 1) */
  uint64_t min_varying;     /* a metric varying in fewer tuples gets no indices (sparse;
                             * 0: every metric that varies gets them) */
} rc_sobol_opts;

/* defaults: seed 1, RC_SOBOL_RESAMPLES, one thread, RC_SOBOL_MIN_VARYING */
rc_sobol_opts rc_sobol_default_opts(void);

/* the indices of m metrics over the same design: y[k] holds metric k's
 * N (d + 2) values block-major (see above); out[k] its result. RC_ERR_RANGE
 * for d outside [1, RC_SOBOL_MAX_INPUTS] or n = 0, RC_ERR_NOMEM */
rc_status rc_sobol_estimate(const double *const *y, int m, uint64_t n, int d,
                            const rc_sobol_opts *opts, rc_sobol_result *out, rc_diag *diag);

/* the tuple of draw k of resample b (exposed for tests) */
uint64_t rc_sobol_draw(uint64_t seed, int b, uint64_t k, uint64_t n);

#endif

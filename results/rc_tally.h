/* rc_tally.h - the mergeable summary of a sweep stored with `--keep failures`.
 *
 * A tally holds, over every committed sample (stored or not): the count of each
 * outcome; per metric the count of finite values, their exact sum and exact sum
 * of squares, min and max, and a fixed-bin histogram; per sampled input the
 * outcome counts in RC_TALLY_BINS equal bins between fixed edges.
 *
 * Everything is exact and order-free: counts are integers, sums are kept in a
 * fixed-point superaccumulator (every double is an integer multiple of 2^-1074,
 * so their sum is exact in enough 32-bit limbs), x^2 enters as the exact pair
 * x*x + fma(x, x, -x*x). Adding two tallies therefore gives bit for bit the
 * tally of the union, whatever the batch size, thread count, shard split or
 * resume point.
 *
 * Histogram bins are exact binary ones (frexp, no log): each octave
 * [2^e, 2^(e+1)) of |x| in [2^RC_TALLY_EXP_LO, 2^RC_TALLY_EXP_HI) is split into
 * RC_TALLY_SUB equal bins, mirrored for negative values; |x| below the range
 * falls in the zero bin, above it in the outermost bins. A quantile read from
 * the histogram (rc_tally_quantile) is within 1/(2 RC_TALLY_SUB) = 0.39 % of
 * the magnitude of the order statistics it interpolates (2^-32 absolute in the
 * zero bin), and inside [min, max]. */
#ifndef RC_TALLY_H
#define RC_TALLY_H

#include <stdbool.h>
#include <stdint.h>

#include "core/rc_sim.h"
#include "params/rc_spread.h"

/* linear bins per octave of a metric histogram */
#define RC_TALLY_SUB 128
/* octaves [2^EXP_LO, 2^EXP_HI) of |x| */
#define RC_TALLY_EXP_LO (-32)
#define RC_TALLY_EXP_HI 32
#define RC_TALLY_OCT (RC_TALLY_EXP_HI - RC_TALLY_EXP_LO)
/* bins of one metric histogram: negative, zero, positive */
#define RC_TALLY_HBINS (2 * RC_TALLY_OCT * RC_TALLY_SUB + 1)
/* the zero bin's index */
#define RC_TALLY_ZERO (RC_TALLY_OCT * RC_TALLY_SUB)
/* the relative bound of a histogram quantile */
#define RC_TALLY_REL_ERR (1.0 / (2.0 * RC_TALLY_SUB))
/* equal bins per input (the summary's RC_SUMMARY_BINS) */
#define RC_TALLY_BINS 10

#define RC_TALLY_METRIC_(field, unit, text) +1
enum { RC_TALLY_METRICS = 0 RC_RESULT_METRICS(RC_TALLY_METRIC_) };
#undef RC_TALLY_METRIC_

/* an exact sum of doubles: value = sum limb[i] 2^(32 i + RC_XSUM_LOW) */
#define RC_XSUM_LIMBS 68
#define RC_XSUM_LOW (-1088)
typedef struct rc_xsum {
  int64_t limb[RC_XSUM_LIMBS];
  int64_t adds;     /* additions since the last normalization */
} rc_xsum;

void rc_xsum_add(rc_xsum *s, double x);       /* x finite */
void rc_xsum_add_xsum(rc_xsum *s, const rc_xsum *t);
/* the canonical form (limbs 0 .. L-2 in [0, 2^32)): equal sums, equal limbs */
void rc_xsum_normalize(rc_xsum *s);
/* the sum as a double (within a few ulp; the same limbs give the same double) */
double rc_xsum_value(const rc_xsum *s);

/* x^2 into s exactly (the pair x*x + fma(x, x, -x*x)); x finite */
void rc_xsum_add_square(rc_xsum *s, double x);
/* mean and sample standard deviation of n values from their exact sums of x and
 * x^2 (the sum of squared deviations about the mean in the exact sum, rounded
 * once): the same bits for any order or split of the values; sd NaN when n < 2,
 * both NaN when n = 0 */
void rc_xsum_moments(int64_t n, const rc_xsum *sum, const rc_xsum *sum2, double *mean,
                     double *sd);

/* one metric's moments */
typedef struct rc_tally_metric {
  int64_t n;                  /* finite values */
  rc_xsum sum, sum2;          /* of x and of x^2 */
  double min, max;            /* NaN while n = 0 */
} rc_tally_metric;

typedef struct rc_tally {
  int n_inputs;
  double lo[RC_SPREAD_MAX], hi[RC_SPREAD_MAX];  /* each input's bin edges (its unit) */
  int64_t outcome[RC_OUTCOME_COUNT_];
  rc_tally_metric metric[RC_TALLY_METRICS];
  int64_t hist[RC_TALLY_METRICS][RC_TALLY_HBINS];
  int64_t bin[RC_SPREAD_MAX][RC_TALLY_BINS][RC_OUTCOME_COUNT_];
} rc_tally;

/* an empty tally (heap: a few MB) with these input edges; NULL when out of memory */
rc_tally *rc_tally_new(int n_inputs, const double *lo, const double *hi);
void rc_tally_free(rc_tally *t);
/* empty t, keeping its edges */
void rc_tally_clear(rc_tally *t);
void rc_tally_copy(rc_tally *dst, const rc_tally *src);

/* count one sample: its outcome, its finite metrics, its inputs' bins (only
 * simulated samples: not NONE nor INVALID, like the summary's bins) */
void rc_tally_add_row(rc_tally *t, const double *input, const rc_result *res);
/* t += u (same edges) */
void rc_tally_add(rc_tally *t, const rc_tally *u);
/* normalize every sum (before comparing or storing) */
void rc_tally_normalize(rc_tally *t);

/* the histogram bin of x (finite) and a bin's edges [lo, hi) */
int rc_tally_hbin(double x);
void rc_tally_hbin_edges(int b, double *lo, double *hi);
/* the input bin of x between lo and hi (the summary's rule) */
int rc_tally_ibin(double x, double lo, double hi);

/* the quantile p of metric k (Hyndman-Fan type 7 on the bin centres of the
 * order statistics, clamped to [min, max]); NaN when n = 0 */
double rc_tally_quantile(const rc_tally *t, int k, double p);
/* mean and sample standard deviation of metric k from its exact sums */
void rc_tally_moments(const rc_tally *t, int k, double *mean, double *sd);

#endif

/* rc_stats.h - statistics of a sweep (SPEC 8): interval, quantiles, ranks. */
#ifndef RC_STATS_H
#define RC_STATS_H

#include <stdbool.h>
#include <stddef.h>

#include "core/rc_enums.h"
#include "results/rc_tally.h"

/* the one definition of a failure: a simulated sample that did not engage
 * (BLOCKOUT, SYNC_FAIL, EARLY_UNBLOCK, DESYNC_ABORT, TIMEOUT, NUMERIC). Outcomes
 * that were not simulated (NONE; a sample refused as invalid) are no failure */
bool rc_outcome_is_failure(rc_outcome o);

/* a study's failure set (SPEC 8.1) from a comma-separated list of failure
 * outcomes ("BLOCKOUT,SYNC_FAIL") as RC_OUTCOME_BIT bits; false (with the
 * offending name in err) for an empty list or a name that is no failure outcome */
bool rc_failure_set_parse(const char *list, unsigned *set, char *err, size_t err_size);

/* the names of a failure set, comma-separated, in outcome order */
void rc_failure_set_format(unsigned set, char *buf, size_t size);

/* the sample was simulated (counts in the failure rate's denominator) */
bool rc_outcome_is_simulated(rc_outcome o);

/* Wilson score interval of k successes in n trials at normal quantile z
 * (RC_Z95 of core/rc_limits.h for 95 %); n = 0 gives [0, 1] */
void rc_wilson(long k, long n, double z, double *lo, double *hi);

/* a rate k / n (NaN for n = 0) with its 95 % Wilson interval (z = RC_Z95): the
 * one way every rate of a sweep is figured (summary, bins, report) */
void rc_rate_ci(long k, long n, double *rate, double *lo, double *hi);

/* summary of a metric over the samples where it is defined */
typedef struct rc_describe {
  long n;                       /* finite values */
  double mean, sd;              /* sd: sample standard deviation (n - 1) */
  double p0_1, p1, p5;          /* the low quantiles p0.1, p1, p5 (exact) */
  double p50, p90, p95, p99;    /* exact quantiles (see rc_quantile_sorted) */
  double max, min;
} rc_describe;

/* the one qsort comparator of doubles: ascending, -inf first, a NaN after every
 * number (NaNs equal), so the order is total even when a NaN slips in */
int rc_cmp_double(const void *a, const void *b);

/* quantile p of n sorted values: linear interpolation between order statistics,
 * h = (n - 1) p (Hyndman-Fan type 7, numpy's default); NaN for n = 0 */
double rc_quantile_sorted(const double *sorted, size_t n, double p);

/* the quantiles p0.1 .. p99 of d from quantile(ctx, p): the one list of them */
void rc_describe_quantiles(rc_describe *d, double (*quantile)(const void *ctx, double p),
                           const void *ctx);

/* metric k of a tally (--keep failures): n, mean, sd, min and max exact, the
 * quantiles from its histogram (rc_tally_quantile) */
void rc_describe_tally(const rc_tally *t, int k, rc_describe *d);

/* describe the finite values of v (v is reordered: its first out->n entries are
 * the finite values sorted, NaNs and infinities dropped). n = 0 gives NaN
 * statistics; sd is NaN below 2 values. Sorts by radix up to 2^21 values (a
 * buffer of 24 bytes a value), above in place (O(n log n), no allocation) */
void rc_describe_values(double *v, size_t n, rc_describe *out);

/* Spearman rank correlation of pairs (x[i], y[i]) with average ranks for ties;
 * pairs where either is NaN are skipped; NaN when fewer than 3 pairs remain or a
 * variable is constant. scratch holds 3*n doubles + n size_t (rc_spearman_scratch) */
size_t rc_spearman_scratch(size_t n);
double rc_spearman(const double *x, const double *y, size_t n, void *scratch);

/* Spearman of many x against one y, y's ranks figured once: rc_spearman_y_ranks
 * puts into yrank[0 .. m) the average ranks of the m values of y[0 .. n) that
 * are numbers (in sample order) and returns m; rc_spearman_ranked(x, y, n,
 * yrank, m, scratch) is then bit for bit rc_spearman(x, y, n, scratch) (a NaN
 * of x among those pairs falls back to it). scratch: rc_spearman_scratch(n) */
size_t rc_spearman_y_ranks(const double *y, size_t n, double *yrank, void *scratch);
double rc_spearman_ranked(const double *x, const double *y, size_t n, const double *yrank,
                          size_t m, void *scratch);

/* average ranks (1-based, ties share their mean rank) of the n values x (no NaN)
 * into rank[]; scratch as for rc_spearman (rc_spearman_scratch(n)) */
void rc_ranks(const double *x, size_t n, double *rank, void *scratch);

/* where a class of samples sits in an input: the mean of their percentiles
 * (rank - 1/2) / n, and its z score against samples picked at random (a
 * uniform percentile has variance 1/12: z = (mean - 1/2) sqrt(12 k)); the
 * Mann-Whitney test of the class against the rest, for large n. rank from
 * rc_ranks; in_class[i] marks the class; k its size. NaN when k = 0 */
void rc_class_percentile(const double *rank, const bool *in_class, size_t n, double *mean,
                         double *z, long *k);

#endif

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

/* Wilson score interval of a share p of n samples at normal quantile z, n need
 * not be whole (an effective sample size): centre (p + z^2/2n)/(1 + z^2/n),
 * half-width z sqrt(p(1-p)/n + z^2/4n^2)/(1 + z^2/n); its lower end is above 0
 * whenever p > 0. rc_wilson(k, n) is this at p = k/n up to rounding */
void rc_wilson_share(double p, double n, double z, double *lo, double *hi);

/* a weighted rate (the strata weights of a stratified sweep): wk the weight of
 * the events, wn of all the samples, wsq the sum of their squared weights. The
 * rate wk/wn (NaN for wn = 0, interval [0, 1]) with the 95 % Wilson interval of
 * Kish's effective sample size n_eff = wn^2/wsq (the ratio estimator's variance
 * p(1-p) wsq/wn^2 when every sample has the same variance p(1-p)); with equal
 * weights n_eff = n and the interval is rc_rate_ci's */
void rc_rate_ci_weighted(double wk, double wn, double wsq, double *rate, double *lo, double *hi);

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

/* describe the finite values of v with weights w (a stratified sweep's: stratum
 * probability / samples drawn in it; rows of weight 0 are left out). n, min and
 * max are of the values; mean = sum w x / sum w; sd = sqrt(sum w (x - mean)^2 /
 * sum w * n_eff/(n_eff - 1)), n_eff = (sum w)^2 / sum w^2 (Kish: the sample sd
 * at equal weights; NaN when n_eff <= 1); quantiles of the weighted
 * distribution: the i-th smallest value x_i at the midpoint of its weight's
 * share, p_i = (w_1 + .. + w_(i-1) + w_i/2) / sum w, linear between, x_1 below
 * p_1 and x_n above p_n (equal weights: p_i = (i - 1/2)/n, Hyndman-Fan type 5,
 * within one spacing of rc_quantile_sorted's type 7). v is reordered (its first out->n entries are
 * the values kept, sorted), w is not; false when out of memory (8 bytes a
 * value) */
bool rc_describe_weighted(double *v, const double *w, size_t n, rc_describe *out);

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

/* the weighted mid-percentile of every value: pct[i] = (W(x < x_i) + W(x = x_i)/2) / W
 * with W the weights' sum (equal weights: (rank - 1/2)/n, the percentile
 * rc_class_percentile takes from the average ranks). x without NaN; scratch
 * as for rc_ranks (rc_spearman_scratch(n)) */
void rc_weighted_percentiles(const double *x, const double *w, size_t n, double *pct,
                             void *scratch);

/* rc_class_percentile with weights: the class's weighted mean of pct[] (from
 * rc_weighted_percentiles), sum w pct / sum w over the class, and its z score
 * (mean - 1/2) sqrt(12 k_eff) with Kish's effective class size
 * k_eff = (sum w)^2 / sum w^2: the variance of a weighted mean of independent
 * uniform percentiles (1/12 each) under "the class sits anywhere". A weighted
 * Mann-Whitney statistic for large n; at equal weights it is the plain one.
 * NaN when the class is empty; k its size (samples), k_eff into *k_eff */
void rc_class_percentile_weighted(const double *pct, const double *w, const bool *in_class,
                                  size_t n, double *mean, double *z, long *k, double *k_eff);

#endif

/* rc_stats.c - statistics of a sweep (SPEC 8): interval, quantiles, ranks.
 *
 * Sorting: a stable least-significant-digit radix sort on the doubles' ordered
 * bit patterns (8 passes of one byte, a pass skipped when every key shares its
 * byte: O(n), a buffer of 2n keys and n indices) from RC_RADIX_MIN to
 * RC_RADIX_MAX values; below, and above (where the buffer would cost more memory
 * than a sweep's summary may take) or when there is no memory, an in-place
 * introsort (quicksort with Hoare partitions, heapsort below a depth limit,
 * insertion sort for short ranges): O(n log n) in the worst case, stack depth
 * O(log n), no allocation. Both give the same sorted keys (equal keys may sit in
 * another order, which no statistic here can see: -0 and +0 aside, equal doubles
 * are the same bits). */
#include "batch/rc_stats.h"

#include "core/rc_limits.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ranges at most this long are finished by insertion sort */
#define RC_SORT_SMALL 16

/* ---- sorting doubles (no NaN), optionally carrying a payload of indices ---- */

static void rc_swap(double *key, size_t *pay, size_t a, size_t b) {
  double t = key[a];
  key[a] = key[b];
  key[b] = t;
  if (pay) {
    size_t s = pay[a];
    pay[a] = pay[b];
    pay[b] = s;
  }
}

static void rc_insertion_sort(double *key, size_t *pay, size_t lo, size_t hi) {
  for (size_t i = lo + 1; i < hi; i++) {
    double k = key[i];
    size_t s = pay ? pay[i] : 0;
    size_t j = i;
    while (j > lo && key[j - 1] > k) {
      key[j] = key[j - 1];
      if (pay) pay[j] = pay[j - 1];
      j--;
    }
    key[j] = k;
    if (pay) pay[j] = s;
  }
}

/* sift element root down the max-heap key[0 .. n) */
static void rc_sift_down(double *key, size_t *pay, size_t root, size_t n) {
  for (;;) {
    size_t child = 2 * root + 1;
    if (child >= n) return;
    if (child + 1 < n && key[child + 1] > key[child]) child++;
    if (!(key[child] > key[root])) return;
    rc_swap(key, pay, root, child);
    root = child;
  }
}

static void rc_heap_sort(double *key, size_t *pay, size_t n) {
  for (size_t i = n / 2; i-- > 0;) rc_sift_down(key, pay, i, n);
  for (size_t end = n; end-- > 1;) {
    rc_swap(key, pay, 0, end);
    rc_sift_down(key, pay, 0, end);
  }
}

static void rc_intro_sort(double *key, size_t *pay, size_t lo, size_t hi, int depth) {
  while (hi - lo > RC_SORT_SMALL) {
    if (depth-- <= 0) {
      rc_heap_sort(key + lo, pay ? pay + lo : NULL, hi - lo);
      return;
    }
    /* median of three into key[lo] <= key[mid] <= key[hi - 1] */
    size_t mid = lo + (hi - lo) / 2;
    if (key[mid] < key[lo]) rc_swap(key, pay, mid, lo);
    if (key[hi - 1] < key[mid]) {
      rc_swap(key, pay, hi - 1, mid);
      if (key[mid] < key[lo]) rc_swap(key, pay, mid, lo);
    }
    const double pivot = key[mid];

    /* Hoare partition: [lo, j] <= pivot <= [j + 1, hi); equal keys split evenly */
    size_t i = lo, j = hi - 1;
    for (;;) {
      while (key[i] < pivot) i++;
      while (key[j] > pivot) j--;
      if (i >= j) break;
      rc_swap(key, pay, i, j);
      i++;
      j--;
    }
    /* recurse into the shorter side, loop on the longer */
    if (j + 1 - lo < hi - (j + 1)) {
      rc_intro_sort(key, pay, lo, j + 1, depth);
      lo = j + 1;
    } else {
      rc_intro_sort(key, pay, j + 1, hi, depth);
      hi = j + 1;
    }
  }
  rc_insertion_sort(key, pay, lo, hi);
}

/* ---- radix sort ---- */

/* the radix sort from this many values (below, the introsort is as fast) up to
 * this many (its buffer: 24 bytes a value, 48 MB at the most) */
#define RC_RADIX_MIN 64
#define RC_RADIX_MAX ((size_t)1 << 21)

/* a double as an unsigned key of the same order (-0 just below +0) */
static uint64_t rc_order_key(double x) {
  uint64_t u;
  memcpy(&u, &x, sizeof u);
  return u >> 63 ? ~u : u | (UINT64_C(1) << 63);
}

static double rc_order_value(uint64_t k) {
  uint64_t u = k >> 63 ? k & ~(UINT64_C(1) << 63) : ~k;
  double x;
  memcpy(&x, &u, sizeof x);
  return x;
}

/* key[0 .. n) ascending (no NaN) by bytes, pay[] (may be NULL) moved along;
 * false when there is no memory for the buffers (nothing moved) */
static bool rc_radix_sort(double *key, size_t *pay, size_t n) {
  uint64_t *a = malloc(2 * n * sizeof *a);
  size_t *pa = pay ? malloc(n * sizeof *pa) : NULL;
  if (!a || (pay && !pa)) {
    free(a);
    free(pa);
    return false;
  }
  uint64_t *b = a + n;
  size_t *pb = pay;
  size_t count[8][256] = {{0}};
  for (size_t i = 0; i < n; i++) {
    uint64_t k = rc_order_key(key[i]);
    a[i] = k;
    for (int d = 0; d < 8; d++) count[d][(k >> (8 * d)) & 255]++;
  }
  if (pay) memcpy(pa, pay, n * sizeof *pa);
  for (int d = 0; d < 8; d++) {
    size_t *c = count[d];
    if (c[(a[0] >> (8 * d)) & 255] == n) continue; /* every key has this byte */
    size_t off = 0;
    for (int v = 0; v < 256; v++) {
      size_t m = c[v];
      c[v] = off;
      off += m;
    }
    for (size_t i = 0; i < n; i++) {
      size_t to = c[(a[i] >> (8 * d)) & 255]++;
      b[to] = a[i];
      if (pay) pb[to] = pa[i];
    }
    uint64_t *t = a;
    a = b;
    b = t;
    size_t *tp = pa;
    pa = pb;
    pb = tp;
  }
  for (size_t i = 0; i < n; i++) key[i] = rc_order_value(a[i]);
  if (pay && pa != pay) memcpy(pay, pa, n * sizeof *pay);
  /* the blocks allocated are the lower of a/b and whichever of pa/pb is not pay */
  free(a < b ? a : b);
  free(pa != pay ? pa : pb);
  return true;
}

/* sort key[0 .. n) ascending (no NaN), moving pay[] (may be NULL) along */
static void rc_sort(double *key, size_t *pay, size_t n) {
  if (n >= RC_RADIX_MIN && n <= RC_RADIX_MAX && rc_radix_sort(key, pay, n)) return;
  int depth = 0;
  for (size_t m = n; m > 1; m >>= 1) depth += 2;
  if (n > 1) rc_intro_sort(key, pay, 0, n, depth);
}

/* ---- outcomes ---- */

bool rc_failure_set_parse(const char *list, unsigned *set, char *err, size_t err_size) {
  return rc_outcome_set_parse(list, set, err, err_size); /* the one parse, in core */
}

void rc_failure_set_format(unsigned set, char *buf, size_t size) {
  rc_outcome_set_format(set, buf, size);
}

bool rc_outcome_is_failure(rc_outcome o) {
  switch (o) {
    case RC_OUTCOME_BLOCKOUT:
    case RC_OUTCOME_SYNC_FAIL:
    case RC_OUTCOME_EARLY_UNBLOCK:
    case RC_OUTCOME_DESYNC_ABORT:
    case RC_OUTCOME_TIMEOUT:
    case RC_OUTCOME_NUMERIC:
      return true;
    default:
      return false;
  }
}

bool rc_outcome_is_simulated(rc_outcome o) {
  return o > RC_OUTCOME_NONE && o < RC_OUTCOME_COUNT_ && o != RC_OUTCOME_INVALID;
}

/* ---- Wilson interval ---- */

void rc_wilson(long k, long n, double z, double *lo, double *hi) {
  if (n <= 0) {
    *lo = 0.0;
    *hi = 1.0;
    return;
  }
  if (k < 0) k = 0;
  if (k > n) k = n;
  /* centre (p + z^2/2n) / (1 + z^2/n), half-width z sqrt(p(1-p)/n + z^2/4n^2) / (1 + z^2/n) */
  const double nn = (double)n, p = (double)k / nn, z2 = z * z;
  const double denom = 1.0 + z2 / nn;
  const double centre = (p + z2 / (2.0 * nn)) / denom;
  const double half = z * sqrt(p * (1.0 - p) / nn + z2 / (4.0 * nn * nn)) / denom;
  *lo = k == 0 ? 0.0 : fmax(0.0, centre - half);
  *hi = k == n ? 1.0 : fmin(1.0, centre + half);
}

void rc_rate_ci(long k, long n, double *rate, double *lo, double *hi) {
  *rate = n ? (double)k / (double)n : NAN;
  rc_wilson(k, n, RC_Z95, lo, hi);
}

void rc_wilson_share(double p, double n, double z, double *lo, double *hi) {
  const double z2 = z * z, denom = 1.0 + z2 / n;
  const double centre = (p + z2 / (2.0 * n)) / denom;
  const double half = z * sqrt(p * (1.0 - p) / n + z2 / (4.0 * n * n)) / denom;
  *lo = p <= 0.0 ? 0.0 : fmax(0.0, centre - half);
  *hi = p >= 1.0 ? 1.0 : fmin(1.0, centre + half);
}

void rc_rate_ci_weighted(double wk, double wn, double wsq, double *rate, double *lo,
                         double *hi) {
  if (!(wn > 0.0) || !(wsq > 0.0)) {
    *rate = NAN;
    *lo = 0.0;
    *hi = 1.0;
    return;
  }
  *rate = wk / wn;
  rc_wilson_share(*rate, wn * wn / wsq, RC_Z95, lo, hi);
}

/* ---- quantiles and summaries ---- */

int rc_cmp_double(const void *a, const void *b) {
  const double x = *(const double *)a, y = *(const double *)b;
  if (isnan(x) || isnan(y)) return isnan(x) - isnan(y);
  return (x > y) - (x < y);
}

double rc_quantile_sorted(const double *sorted, size_t n, double p) {
  if (n == 0 || isnan(p)) return NAN;
  if (p <= 0.0) return sorted[0];
  if (p >= 1.0) return sorted[n - 1];
  const double h = (double)(n - 1) * p;
  const size_t lo = (size_t)floor(h);
  if (lo + 1 >= n) return sorted[n - 1];
  const double frac = h - (double)lo;
  return sorted[lo] + frac * (sorted[lo + 1] - sorted[lo]);
}

/* the quantiles of rc_describe: p and the field each fills */
static const double rc_describe_p[7] = {0.001, 0.01, 0.05, 0.50, 0.90, 0.95, 0.99};

static double *rc_describe_field(rc_describe *d, int q) {
  double *const field[7] = {&d->p0_1, &d->p1, &d->p5, &d->p50, &d->p90, &d->p95, &d->p99};
  return field[q];
}

void rc_describe_quantiles(rc_describe *d, double (*quantile)(const void *ctx, double p),
                           const void *ctx) {
  for (int q = 0; q < 7; q++) *rc_describe_field(d, q) = quantile(ctx, rc_describe_p[q]);
}

/* a tally's quantile as rc_describe_quantiles asks for it */
typedef struct rc_tally_column {
  const rc_tally *tally;
  int k;
} rc_tally_column;

static double rc_tally_metric_quantile(const void *ctx, double p) {
  const rc_tally_column *m = ctx;
  return rc_tally_quantile(m->tally, m->k, p);
}

void rc_describe_tally(const rc_tally *t, int k, rc_describe *d) {
  d->n = (long)t->metric[k].n;
  rc_tally_moments(t, k, &d->mean, &d->sd);
  rc_tally_column m = {t, k};
  rc_describe_quantiles(d, rc_tally_metric_quantile, &m);
  d->min = t->metric[k].n ? t->metric[k].min : NAN;
  d->max = t->metric[k].n ? t->metric[k].max : NAN;
  /* equal values: as rc_describe_values */
  if (d->n > 0 && d->min == d->max) {
    d->mean = d->min;
    if (d->n > 1) d->sd = 0.0;
  }
}

void rc_describe_values(double *v, size_t n, rc_describe *out) {
  /* keep the finite values, in order, at the front */
  size_t m = 0;
  for (size_t i = 0; i < n; i++)
    if (isfinite(v[i])) v[m++] = v[i];
  rc_sort(v, NULL, m);

  out->n = (long)m;
  for (int q = 0; q < 7; q++) *rc_describe_field(out, q) = rc_quantile_sorted(v, m, rc_describe_p[q]);
  out->min = m ? v[0] : NAN;
  out->max = m ? v[m - 1] : NAN;

  /* two passes: mean, then the centred sum of squares (sd undefined below 2) */
  double sum = 0.0;
  for (size_t i = 0; i < m; i++) sum += v[i];
  out->mean = m ? sum / (double)m : NAN;
  double ss = 0.0;
  for (size_t i = 0; i < m; i++) {
    double d = v[i] - out->mean;
    ss += d * d;
  }
  out->sd = m > 1 ? sqrt(ss / (double)(m - 1)) : NAN;
  /* equal values: their value and sd 0, not the rounding of the sums (a sd of
   * 6.6e-13 ms printed for 2000 equal t_p1) */
  if (m && v[0] == v[m - 1]) {
    out->mean = v[0];
    if (m > 1) out->sd = 0.0;
  }
}

/* the weighted quantile of sorted values x[0 .. m) at positions pos[]
 * (ascending in (0, 1): each value at the midpoint of its weight): the first
 * value below the first position, the last above the last, linear between */
static double rc_quantile_positions(const double *x, const double *pos, size_t m, double p) {
  if (m == 0 || isnan(p)) return NAN;
  if (p <= pos[0] || m == 1) return x[0];
  if (p >= pos[m - 1]) return x[m - 1];
  /* the first position above p, by bisection */
  size_t a = 0, b = m - 1;
  while (b - a > 1) {
    size_t c = a + (b - a) / 2;
    if (pos[c] <= p) a = c;
    else b = c;
  }
  const double span = pos[b] - pos[a];
  const double frac = span > 0.0 ? (p - pos[a]) / span : 0.0;
  return x[a] + frac * (x[b] - x[a]);
}

bool rc_describe_weighted(double *v, const double *w, size_t n, rc_describe *out) {
  size_t *idx = malloc(n * sizeof *idx + 1);
  if (!idx) return false;
  /* the finite values of positive weight at the front of v, their rows in idx */
  double *x = v;
  size_t m = 0;
  for (size_t i = 0; i < n; i++)
    if (isfinite(v[i]) && w[i] > 0.0) {
      x[m] = v[i];
      idx[m++] = i;
    }
  rc_sort(x, idx, m);
  /* sums of the weights, mean, then the centred sum of squares */
  double sw = 0.0, sw2 = 0.0, swx = 0.0;
  for (size_t i = 0; i < m; i++) {
    const double wi = w[idx[i]];
    sw += wi;
    sw2 += wi * wi;
    swx += wi * x[i];
  }
  out->n = (long)m;
  out->mean = m ? swx / sw : NAN;
  double ss = 0.0;
  for (size_t i = 0; i < m; i++) {
    const double d = x[i] - out->mean;
    ss += w[idx[i]] * d * d;
  }
  const double n_eff = m ? sw * sw / sw2 : 0.0;
  out->sd = n_eff > 1.0 ? sqrt(ss / sw * n_eff / (n_eff - 1.0)) : NAN;
  /* equal values: their value and sd 0, not the rounding of the weighted sums */
  if (m && x[0] == x[m - 1]) {
    out->mean = x[0];
    if (n_eff > 1.0) out->sd = 0.0;
  }
  out->min = m ? x[0] : NAN;
  out->max = m ? x[m - 1] : NAN;
  /* each value at the midpoint of its weight's share, (w_1 + .. + w_(i-1) +
   * w_i/2) / sum w: the weighted distribution's own quantiles (not rescaled to
   * put the extremes at 0 and 1, which moved a heavy last value's mass: review11b
   * C1); the positions replace the indices: every weight has been read */
  double *pos = (double *)idx;
  _Static_assert(sizeof(double) == sizeof(size_t), "positions overwrite the indices");
  double c = 0.0;
  for (size_t i = 0; i < m; i++) {
    const double wi = w[idx[i]];
    pos[i] = (c + 0.5 * wi) / sw;
    c += wi;
  }
  for (int q = 0; q < 7; q++)
    *rc_describe_field(out, q) = rc_quantile_positions(x, pos, m, rc_describe_p[q]);
  free(idx);
  return true;
}

/* ---- Spearman rank correlation ---- */

size_t rc_spearman_scratch(size_t n) { return 3 * n * sizeof(double) + n * sizeof(size_t); }

/* average ranks (1-based) of val[0 .. m) into rank[]; work and idx are scratch */
static void rc_average_ranks(const double *val, size_t m, double *rank, double *work,
                             size_t *idx) {
  for (size_t i = 0; i < m; i++) {
    work[i] = val[i];
    idx[i] = i;
  }
  rc_sort(work, idx, m);
  /* a run of equal values [a, b) shares the mean of ranks a+1 .. b */
  for (size_t a = 0; a < m;) {
    size_t b = a + 1;
    while (b < m && work[b] == work[a]) b++;
    const double r = 0.5 * (double)(a + 1 + b);
    for (size_t k = a; k < b; k++) rank[idx[k]] = r;
    a = b;
  }
}

/* the Pearson correlation of two rank lists of m (both of mean (m + 1) / 2) */
static double rc_rank_pearson(const double *xs, const double *ys, size_t m) {
  const double mean = 0.5 * ((double)m + 1.0);
  double sxy = 0.0, sxx = 0.0, syy = 0.0;
  for (size_t i = 0; i < m; i++) {
    double dx = xs[i] - mean, dy = ys[i] - mean;
    sxy += dx * dy;
    sxx += dx * dx;
    syy += dy * dy;
  }
  if (sxx == 0.0 || syy == 0.0) return NAN;
  double rho = sxy / sqrt(sxx * syy);
  if (rho > 1.0) rho = 1.0;
  if (rho < -1.0) rho = -1.0;
  return rho;
}

double rc_spearman(const double *x, const double *y, size_t n, void *scratch) {
  if (n < 3 || !scratch) return NAN;
  double *xs = scratch;
  double *ys = xs + n;
  double *work = ys + n;
  size_t *idx = (size_t *)(work + n);

  /* the pairs where both are numbers */
  size_t m = 0;
  for (size_t i = 0; i < n; i++) {
    if (isnan(x[i]) || isnan(y[i])) continue;
    xs[m] = x[i];
    ys[m] = y[i];
    m++;
  }
  if (m < 3) return NAN;

  /* ranks replace the values (each value array is copied to work before) */
  rc_average_ranks(xs, m, xs, work, idx);
  rc_average_ranks(ys, m, ys, work, idx);
  return rc_rank_pearson(xs, ys, m);
}

size_t rc_spearman_y_ranks(const double *y, size_t n, double *yrank, void *scratch) {
  double *ys = scratch;
  double *work = ys + n;
  size_t *idx = (size_t *)(work + 2 * n);
  size_t m = 0;
  for (size_t i = 0; i < n; i++)
    if (!isnan(y[i])) ys[m++] = y[i];
  rc_average_ranks(ys, m, yrank, work, idx);
  return m;
}

double rc_spearman_ranked(const double *x, const double *y, size_t n, const double *yrank,
                          size_t m, void *scratch) {
  if (n < 3 || !scratch) return NAN;
  double *xs = scratch;
  double *work = xs + n;
  size_t *idx = (size_t *)(work + 2 * n);
  /* x over the pairs where y is a number; a NaN there changes the pairs */
  size_t k = 0;
  for (size_t i = 0; i < n; i++) {
    if (isnan(y[i])) continue;
    if (isnan(x[i])) return rc_spearman(x, y, n, scratch);
    xs[k++] = x[i];
  }
  if (k != m || m < 3) return NAN;
  rc_average_ranks(xs, m, xs, work, idx);
  return rc_rank_pearson(xs, yrank, m);
}

void rc_ranks(const double *x, size_t n, double *rank, void *scratch) {
  double *work = scratch;
  size_t *idx = (size_t *)(work + 3 * n);
  rc_average_ranks(x, n, rank, work, idx);
}

void rc_class_percentile(const double *rank, const bool *in_class, size_t n, double *mean,
                         double *z, long *k) {
  double sum = 0.0;
  long m = 0;
  for (size_t i = 0; i < n; i++)
    if (in_class[i]) {
      sum += (rank[i] - 0.5) / (double)n;
      m++;
    }
  *k = m;
  *mean = m ? sum / (double)m : NAN;
  *z = m ? (*mean - 0.5) * sqrt(12.0 * (double)m) : NAN;
}

void rc_weighted_percentiles(const double *x, const double *w, size_t n, double *pct,
                             void *scratch) {
  double *work = scratch;
  size_t *idx = (size_t *)(work + 3 * n);
  double W = 0.0;
  for (size_t i = 0; i < n; i++) {
    work[i] = x[i];
    idx[i] = i;
    W += w[i];
  }
  rc_sort(work, idx, n);
  /* a run of equal values [a, b): the weight below it plus half its own */
  double below = 0.0;
  for (size_t a = 0; a < n;) {
    size_t b = a + 1;
    double g = w[idx[a]];
    while (b < n && work[b] == work[a]) g += w[idx[b++]];
    const double f = W > 0.0 ? (below + 0.5 * g) / W : NAN;
    for (size_t k = a; k < b; k++) pct[idx[k]] = f;
    below += g;
    a = b;
  }
}

void rc_class_percentile_weighted(const double *pct, const double *w, const bool *in_class,
                                  size_t n, double *mean, double *z, long *k, double *k_eff) {
  double sw = 0.0, sw2 = 0.0, swp = 0.0;
  long m = 0;
  for (size_t i = 0; i < n; i++)
    if (in_class[i] && w[i] > 0.0) {
      sw += w[i];
      sw2 += w[i] * w[i];
      swp += w[i] * pct[i];
      m++;
    }
  *k = m;
  *k_eff = m ? sw * sw / sw2 : NAN;
  *mean = m ? swp / sw : NAN;
  *z = m ? (*mean - 0.5) * sqrt(12.0 * *k_eff) : NAN;
}

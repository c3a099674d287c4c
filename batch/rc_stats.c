/* rc_stats.c - statistics of a sweep (SPEC 8): interval, quantiles, ranks.
 *
 * Sorting is an in-place introsort (quicksort with Hoare partitions, heapsort
 * below a depth limit, insertion sort for short ranges): O(n log n) in the worst
 * case, no allocation, and stack depth O(log n). glibc's qsort may allocate a
 * copy of the array, which a 10^7-sample sweep should not pay for. */
#include "batch/rc_stats.h"

#include "core/rc_limits.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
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

/* sort key[0 .. n) ascending (no NaN), moving pay[] (may be NULL) along */
static void rc_sort(double *key, size_t *pay, size_t n) {
  int depth = 0;
  for (size_t m = n; m > 1; m >>= 1) depth += 2;
  if (n > 1) rc_intro_sort(key, pay, 0, n, depth);
}

/* ---- outcomes ---- */

bool rc_failure_set_parse(const char *list, unsigned *set, char *err, size_t err_size) {
  *set = 0;
  const char *p = list;
  while (*p) {
    const char *end = strchr(p, ',');
    size_t len = end ? (size_t)(end - p) : strlen(p);
    int found = -1;
    for (int o = 0; o < RC_OUTCOME_COUNT_; o++) {
      const char *nm = rc_outcome_name((rc_outcome)o);
      if (rc_outcome_is_failure((rc_outcome)o) && strlen(nm) == len && !strncmp(nm, p, len))
        found = o;
    }
    if (found < 0) {
      snprintf(err, err_size,
               "'%.*s' is no failure outcome; expected a comma-separated list of BLOCKOUT, "
               "SYNC_FAIL, EARLY_UNBLOCK, DESYNC_ABORT, TIMEOUT, NUMERIC",
               (int)(len > 64 ? 64 : len), p);
      return false;
    }
    *set |= 1u << (unsigned)found;
    p += len;
    if (*p == ',') p++;
  }
  if (!*set) {
    snprintf(err, err_size, "an empty failure set; expected e.g. BLOCKOUT,SYNC_FAIL");
    return false;
  }
  return true;
}

void rc_failure_set_format(unsigned set, char *buf, size_t size) {
  size_t n = 0;
  buf[0] = '\0';
  for (int o = 0; o < RC_OUTCOME_COUNT_; o++) {
    if (!(set & (1u << (unsigned)o))) continue;
    int k = snprintf(buf + n, n < size ? size - n : 0, "%s%s", n ? "," : "",
                     rc_outcome_name((rc_outcome)o));
    if (k > 0) n += (size_t)k;
  }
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

/* ---- quantiles and summaries ---- */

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

void rc_describe_quantiles(rc_describe *d, double (*quantile)(const void *ctx, double p),
                           const void *ctx) {
  d->p0_1 = quantile(ctx, 0.001);
  d->p1 = quantile(ctx, 0.01);
  d->p5 = quantile(ctx, 0.05);
  d->p50 = quantile(ctx, 0.50);
  d->p90 = quantile(ctx, 0.90);
  d->p95 = quantile(ctx, 0.95);
  d->p99 = quantile(ctx, 0.99);
}

/* sorted values as rc_describe_quantiles asks for them */
typedef struct rc_sorted_values {
  const double *v;
  size_t n;
} rc_sorted_values;

static double rc_sorted_quantile(const void *ctx, double p) {
  const rc_sorted_values *s = ctx;
  return rc_quantile_sorted(s->v, s->n, p);
}

void rc_describe_values(double *v, size_t n, rc_describe *out) {
  /* keep the finite values, in order, at the front */
  size_t m = 0;
  for (size_t i = 0; i < n; i++)
    if (isfinite(v[i])) v[m++] = v[i];
  rc_sort(v, NULL, m);

  out->n = (long)m;
  rc_sorted_values sv = {v, m};
  rc_describe_quantiles(out, rc_sorted_quantile, &sv);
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

  /* Pearson correlation of the ranks; both have mean (m + 1) / 2 */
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

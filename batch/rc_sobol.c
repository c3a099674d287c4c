/* rc_sobol.c - Saltelli 2010 / Jansen Sobol indices with bootstrap intervals. */
#include "batch/rc_sobol.h"

#include "batch/rc_stats.h"

#include "core/rc_rng.h"

#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

rc_sobol_opts rc_sobol_default_opts(void) {
  return (rc_sobol_opts){.seed = 1, .resamples = RC_SOBOL_RESAMPLES, .threads = 1,
                         .min_varying = RC_SOBOL_MIN_VARYING};
}

uint64_t rc_sobol_draw(uint64_t seed, int b, uint64_t k, uint64_t n) {
  philox2x64_ctr_t r = rc_philox2(seed, k / 4, RC_SOBOL_BOOT_STREAM | (uint64_t)b);
  uint64_t word = r.v[(k / 2) % 2];
  uint64_t w = (k % 2) ? word >> 32 : word & 0xffffffffu;
  return (w * n) >> 32; /* n < 2^32 */
}

/* the design transposed to tuples: t[(r m + k)(d + 2) + b] = metric k's value
 * in block b of tuple r, centred; ok[r m + k] when all d + 2 are finite */
typedef struct rc_design {
  uint64_t n;
  int d, m;
  double *t;
  unsigned char *ok;
  double *c;  /* each metric's centring constant */
  uint64_t *varying; /* each metric's usable tuples whose values are not all equal */
} rc_design;

/* the sums of one metric over the tuples draw[0 .. n) (NULL: every tuple once) */
typedef struct rc_sums {
  double cnt, sA, sB, sAA, sBB;
  double s1[RC_SOBOL_MAX_INPUTS], s2[RC_SOBOL_MAX_INPUTS];
} rc_sums;

/* V, S_i, ST_i and their sum from the sums; false when V is not positive */
static bool rc_sobol_ratios(const rc_sums *s, int d, double *var, double *S, double *ST,
                            double *sum) {
  if (s->cnt < 2) return false;
  double mean = (s->sA + s->sB) / (2 * s->cnt);
  double v = (s->sAA + s->sBB) / (2 * s->cnt) - mean * mean;
  *var = v;
  if (!(v > 0)) return false;
  *sum = 0;
  for (int i = 0; i < d; i++) {
    S[i] = s->s1[i] / s->cnt / v;
    ST[i] = s->s2[i] / (2 * s->cnt) / v;
    *sum += S[i];
  }
  return true;
}

/* the sums of every metric over the drawn tuples */
static void rc_sobol_sums(const rc_design *g, const uint64_t *draw, rc_sums *sums) {
  const int w = g->d + 2;
  memset(sums, 0, (size_t)g->m * sizeof *sums);
  for (uint64_t k = 0; k < g->n; k++) {
    uint64_t r = draw ? draw[k] : k;
    for (int q = 0; q < g->m; q++) {
      if (!g->ok[r * (uint64_t)g->m + (uint64_t)q]) continue;
      const double *y = &g->t[(r * (uint64_t)g->m + (uint64_t)q) * (uint64_t)w];
      rc_sums *s = &sums[q];
      double a = y[0], bb = y[1];
      s->cnt += 1;
      s->sA += a;
      s->sB += bb;
      s->sAA += a * a;
      s->sBB += bb * bb;
      for (int i = 0; i < g->d; i++) {
        double e = y[2 + i];
        s->s1[i] += bb * (e - a);
        s->s2[i] += (a - e) * (a - e);
      }
    }
  }
}

/* fill the transposed, centred design; the centring constant is the mean over
 * every row of the usable tuples (as OpenTURNS and SALib centre) */
static void rc_design_fill(rc_design *g, const double *const *y) {
  const uint64_t n = g->n;
  const int w = g->d + 2;
  for (int q = 0; q < g->m; q++) {
    double sum = 0;
    uint64_t cnt = 0, varying = 0;
    for (uint64_t r = 0; r < n; r++) {
      bool ok = true, same = true;
      for (int b = 0; b < w; b++) {
        ok = ok && isfinite(y[q][(uint64_t)b * n + r]);
        same = same && y[q][(uint64_t)b * n + r] == y[q][r];
      }
      g->ok[r * (uint64_t)g->m + (uint64_t)q] = ok;
      if (!ok) continue;
      varying += !same;
      for (int b = 0; b < w; b++) sum += y[q][(uint64_t)b * n + r];
      cnt += (uint64_t)w;
    }
    g->varying[q] = varying;
    double c = cnt ? sum / (double)cnt : 0.0;
    g->c[q] = c;
    for (uint64_t r = 0; r < n; r++) {
      double *t = &g->t[(r * (uint64_t)g->m + (uint64_t)q) * (uint64_t)w];
      for (int b = 0; b < w; b++) t[b] = y[q][(uint64_t)b * n + r] - c;
    }
  }
}

/* the type-7 quantile p of the finite values of v[0 .. n) (sorted in place) */
static double rc_quantile(double *v, int n, double p) {
  int k = 0;
  for (int i = 0; i < n; i++)
    if (isfinite(v[i])) v[k++] = v[i];
  if (k == 0) return NAN;
  qsort(v, (size_t)k, sizeof *v, rc_cmp_double);
  return rc_quantile_sorted(v, (size_t)k, p);
}

/* the bootstrap: bs[(q B + b)(2d + 1) + j] = S_j, ST_j, sum S of resample b
 * (NaN where V of the resample is not positive) */
static rc_status rc_sobol_bootstrap(const rc_design *g, const rc_sobol_opts *o, double *bs) {
  const int B = o->resamples, d = g->d, m = g->m, w = 2 * d + 1;
  int threads = o->threads > 0 ? o->threads : 1;
  rc_status st = RC_OK;
#pragma omp parallel num_threads(threads)
  {
    uint64_t *draw = malloc(g->n * sizeof *draw);
    rc_sums *sums = malloc((size_t)m * sizeof *sums);
    if (!draw || !sums) {
#pragma omp critical(rc_sobol_nomem)
      st = RC_ERR_NOMEM;
    }
#pragma omp for schedule(static)
    for (int b = 0; b < B; b++) {
      if (!draw || !sums) continue;
      for (uint64_t k = 0; k < g->n; k++) draw[k] = rc_sobol_draw(o->seed, b, k, g->n);
      rc_sobol_sums(g, draw, sums);
      for (int q = 0; q < m; q++) {
        double *row = &bs[((size_t)q * (size_t)B + (size_t)b) * (size_t)w];
        double var;
        if (!rc_sobol_ratios(&sums[q], d, &var, row, row + d, row + 2 * d))
          for (int j = 0; j < w; j++) row[j] = NAN;
      }
    }
    free(draw);
    free(sums);
  }
  return st;
}

/* the percentile intervals and the warnings of metric q */
static void rc_sobol_intervals(rc_sobol_result *r, const double *bs, int B, double *col) {
  const int d = r->d, w = 2 * d + 1;
  for (int j = 0; j < w; j++) {
    for (int b = 0; b < B; b++) col[b] = bs[(size_t)b * (size_t)w + (size_t)j];
    double lo = B ? rc_quantile(col, B, 0.025) : NAN;
    double hi = B ? rc_quantile(col, B, 0.975) : NAN;
    if (j < d) {
      r->in[j].S_lo = lo;
      r->in[j].S_hi = hi;
    } else if (j < 2 * d) {
      r->in[j - d].ST_lo = lo;
      r->in[j - d].ST_hi = hi;
    } else {
      r->sum_lo = lo;
      r->sum_hi = hi;
    }
  }
  for (int i = 0; i < d; i++) {
    rc_sobol_index *x = &r->in[i];
    /* unresolved: an interval wider than the index that does not rule out an
     * index that matters (one wholly below RC_SOBOL_NEGLIGIBLE says "negligible") */
    if (x->S_hi - x->S_lo > fabs(x->S) && !(x->S_hi < RC_SOBOL_NEGLIGIBLE)) x->warn |= RC_SOBOL_WIDE_S;
    if (x->ST_hi - x->ST_lo > fabs(x->ST) && !(x->ST_hi < RC_SOBOL_NEGLIGIBLE))
      x->warn |= RC_SOBOL_WIDE_ST;
    if (x->ST_hi < x->S_lo) x->warn |= RC_SOBOL_ST_BELOW;
    if (r->varying < RC_SOBOL_S_VARYING) x->warn |= RC_SOBOL_FEW_S;
    r->warn |= x->warn;
  }
}

rc_status rc_sobol_estimate(const double *const *y, int m, uint64_t n, int d,
                            const rc_sobol_opts *opts, rc_sobol_result *out, rc_diag *diag) {
  if (d < 1 || d > RC_SOBOL_MAX_INPUTS || n == 0 || n >= (UINT64_C(1) << 32) || m < 1)
    return rc_diag_fail(diag, RC_ERR_RANGE,
                        "sobol: a design needs 1 to %d inputs, 1 to 2^32 - 1 row tuples and a "
                        "metric (got d = %d, N = %llu)",
                        RC_SOBOL_MAX_INPUTS, d, (unsigned long long)n);
  rc_sobol_opts o = opts ? *opts : rc_sobol_default_opts();
  if (o.resamples < 0) o.resamples = 0;
  const int B = o.resamples, w = 2 * d + 1;
  rc_design g = {.n = n, .d = d, .m = m};
  g.t = malloc(n * (uint64_t)m * (uint64_t)(d + 2) * sizeof *g.t);
  g.ok = malloc(n * (uint64_t)m);
  g.c = malloc((size_t)m * sizeof *g.c);
  g.varying = malloc((size_t)m * sizeof *g.varying);
  double *bs = malloc(((size_t)m * (size_t)B * (size_t)w + 1) * sizeof *bs);
  double *col = malloc(((size_t)B + 1) * sizeof *col);
  rc_sums *sums = malloc((size_t)m * sizeof *sums);
  rc_status st = RC_OK;
  if (!g.t || !g.ok || !g.c || !g.varying || !bs || !col || !sums) {
    st = rc_diag_fail(diag, RC_ERR_NOMEM, "sobol: out of memory for %llu row tuples",
                      (unsigned long long)n);
    goto cleanup;
  }
  rc_design_fill(&g, y);

  /* the estimates: every tuple once */
  rc_sobol_sums(&g, NULL, sums);
  for (int q = 0; q < m; q++) {
    rc_sobol_result *r = &out[q];
    memset(r, 0, sizeof *r);
    r->d = d;
    r->n = n;
    r->used = (uint64_t)sums[q].cnt;
    double S[RC_SOBOL_MAX_INPUTS], ST[RC_SOBOL_MAX_INPUTS];
    r->var = NAN;
    r->constant = !rc_sobol_ratios(&sums[q], d, &r->var, S, ST, &r->sum_S);
    r->varying = g.varying[q];
    /* too few tuples vary for the intervals to cover: no indices */
    r->sparse = !r->constant && r->varying < o.min_varying;
    const bool none = r->constant || r->sparse;
    r->mean = r->used ? g.c[q] + (sums[q].sA + sums[q].sB) / (2 * sums[q].cnt) : NAN;
    for (int i = 0; i < d; i++)
      r->in[i] = (rc_sobol_index){.S = none ? NAN : S[i], .ST = none ? NAN : ST[i],
                                  .S_lo = NAN, .S_hi = NAN, .ST_lo = NAN, .ST_hi = NAN};
    if (none) r->sum_S = NAN;
    r->sum_lo = r->sum_hi = NAN;
  }

  /* the intervals: the same resamples for every metric and index */
  if (B > 0) {
    st = rc_sobol_bootstrap(&g, &o, bs);
    if (st != RC_OK) {
      rc_diag_fail(diag, st, "sobol: out of memory for the bootstrap");
      goto cleanup;
    }
    for (int q = 0; q < m; q++)
      if (!out[q].constant && !out[q].sparse) rc_sobol_intervals(&out[q], &bs[(size_t)q * (size_t)B * (size_t)w], B, col);
  }
cleanup:
  free(g.t);
  free(g.ok);
  free(g.c);
  free(g.varying);
  free(bs);
  free(col);
  free(sums);
  return st;
}

/* rc_tally.c - exact, mergeable summaries of a sweep (--keep failures). */
#include "results/rc_tally.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define RC_LIMB_MASK 0xffffffffULL
/* normalize before a limb could overflow: each addition adds < 2^32 */
#define RC_XSUM_MAX_ADDS (1LL << 28)

/* ---- the superaccumulator ---- */

void rc_xsum_normalize(rc_xsum *s) {
  int64_t carry = 0;
  for (int i = 0; i < RC_XSUM_LIMBS - 1; i++) {
    int64_t v = s->limb[i] + carry;
    int64_t low = (int64_t)((uint64_t)v & RC_LIMB_MASK);
    carry = (v - low) / 4294967296LL; /* exact: v - low is a multiple of 2^32 */
    s->limb[i] = low;
  }
  s->limb[RC_XSUM_LIMBS - 1] += carry;
  s->adds = 0;
}

/* add sign * m 2^q (m < 2^53, q >= 0 the bit position above RC_XSUM_LOW) */
static void rc_xsum_put(rc_xsum *s, int sign, uint64_t m, int q) {
  int i = q / 32, r = q % 32;
  uint64_t lo = (m & RC_LIMB_MASK) << r, hi = (m >> 32) << r;
  int64_t p0 = (int64_t)(lo & RC_LIMB_MASK), p1 = (int64_t)(lo >> 32) + (int64_t)(hi & RC_LIMB_MASK),
          p2 = (int64_t)(hi >> 32);
  s->limb[i] += sign * p0;
  s->limb[i + 1] += sign * p1;
  s->limb[i + 2] += sign * p2;
  if (++s->adds >= RC_XSUM_MAX_ADDS) rc_xsum_normalize(s);
}

void rc_xsum_add(rc_xsum *s, double x) {
  if (x == 0.0 || !isfinite(x)) return;
  int e;
  double m = frexp(fabs(x), &e); /* |x| = m 2^e, m in [0.5, 1) */
  uint64_t M = (uint64_t)ldexp(m, 53);
  int ex = e - 53;
  if (ex < -1074) { /* subnormal: the low bits are zero */
    M >>= -1074 - ex;
    ex = -1074;
  }
  rc_xsum_put(s, x < 0 ? -1 : 1, M, ex - RC_XSUM_LOW);
}

void rc_xsum_add_xsum(rc_xsum *s, const rc_xsum *t) {
  rc_xsum u = *t;
  rc_xsum_normalize(&u);
  rc_xsum_normalize(s);
  for (int i = 0; i < RC_XSUM_LIMBS; i++) s->limb[i] += u.limb[i];
  rc_xsum_normalize(s);
}

double rc_xsum_value(const rc_xsum *s) {
  rc_xsum u = *s;
  rc_xsum_normalize(&u);
  double sign = 1.0;
  if (u.limb[RC_XSUM_LIMBS - 1] < 0) { /* magnitude first: no cancellation */
    for (int i = 0; i < RC_XSUM_LIMBS; i++) u.limb[i] = -u.limb[i];
    rc_xsum_normalize(&u);
    sign = -1.0;
  }
  double r = 0.0;
  for (int i = RC_XSUM_LIMBS - 1; i >= 0; i--)
    if (u.limb[i]) r += ldexp((double)u.limb[i], 32 * i + RC_XSUM_LOW);
  return sign * r;
}

/* ---- bins ---- */

int rc_tally_hbin(double x) {
  double a = fabs(x);
  if (!(a >= ldexp(1.0, RC_TALLY_EXP_LO))) return RC_TALLY_ZERO;
  int e;
  double m = frexp(a, &e); /* a in [2^(e-1), 2^e) */
  int oct = e - 1 - RC_TALLY_EXP_LO, sub;
  if (oct >= RC_TALLY_OCT) {
    oct = RC_TALLY_OCT - 1;
    sub = RC_TALLY_SUB - 1;
  } else {
    sub = (int)((2.0 * m - 1.0) * RC_TALLY_SUB); /* exact: a power-of-two scale */
  }
  int k = oct * RC_TALLY_SUB + sub;
  return x < 0 ? RC_TALLY_ZERO - 1 - k : RC_TALLY_ZERO + 1 + k;
}

void rc_tally_hbin_edges(int b, double *lo, double *hi) {
  if (b == RC_TALLY_ZERO) {
    *hi = ldexp(1.0, RC_TALLY_EXP_LO);
    *lo = -*hi;
    return;
  }
  int k = b > RC_TALLY_ZERO ? b - RC_TALLY_ZERO - 1 : RC_TALLY_ZERO - 1 - b;
  int oct = k / RC_TALLY_SUB, sub = k % RC_TALLY_SUB;
  double base = ldexp(1.0, oct + RC_TALLY_EXP_LO);
  double a = base * (1.0 + (double)sub / RC_TALLY_SUB);
  double c = base * (1.0 + (double)(sub + 1) / RC_TALLY_SUB);
  if (b > RC_TALLY_ZERO) {
    *lo = a;
    *hi = c;
  } else {
    *lo = -c;
    *hi = -a;
  }
}

int rc_tally_ibin(double x, double lo, double hi) {
  double w = (hi - lo) / RC_TALLY_BINS;
  int b = w > 0 ? (int)floor((x - lo) / w) : 0;
  if (b < 0) b = 0;
  if (b >= RC_TALLY_BINS) b = RC_TALLY_BINS - 1;
  return b;
}

/* ---- tallies ---- */

rc_tally *rc_tally_new(int n_inputs, const double *lo, const double *hi) {
  rc_tally *t = malloc(sizeof *t);
  if (!t) return NULL;
  memset(t, 0, sizeof *t);
  t->n_inputs = n_inputs;
  for (int j = 0; j < n_inputs && j < RC_SPREAD_MAX; j++) {
    t->lo[j] = lo[j];
    t->hi[j] = hi[j];
  }
  rc_tally_clear(t);
  return t;
}

void rc_tally_free(rc_tally *t) { free(t); }

void rc_tally_clear(rc_tally *t) {
  memset(t->outcome, 0, sizeof t->outcome);
  memset(t->metric, 0, sizeof t->metric);
  memset(t->hist, 0, sizeof t->hist);
  memset(t->bin, 0, sizeof t->bin);
  for (int k = 0; k < RC_TALLY_METRICS; k++) t->metric[k].min = t->metric[k].max = NAN;
}

void rc_tally_copy(rc_tally *dst, const rc_tally *src) { memcpy(dst, src, sizeof *dst); }

static void rc_metric_add(rc_tally *t, int k, double x) {
  if (!isfinite(x)) return;
  rc_tally_metric *m = &t->metric[k];
  if (m->n == 0 || x < m->min) m->min = x;
  if (m->n == 0 || x > m->max) m->max = x;
  m->n++;
  rc_xsum_add(&m->sum, x);
  rc_xsum_add_square(&m->sum2, x);
  t->hist[k][rc_tally_hbin(x)]++;
}

void rc_tally_add_row(rc_tally *t, const double *input, const rc_result *res) {
  rc_outcome o = res->outcome;
  if ((int)o < 0 || (int)o >= RC_OUTCOME_COUNT_) return;
  t->outcome[o]++;
  int k = 0;
#define RC_ADD_METRIC_(field, unit, text) rc_metric_add(t, k++, res->field);
  RC_RESULT_METRICS(RC_ADD_METRIC_)
#undef RC_ADD_METRIC_
  if (o == RC_OUTCOME_NONE || o == RC_OUTCOME_INVALID) return; /* not simulated */
  for (int j = 0; j < t->n_inputs; j++)
    if (isfinite(input[j])) t->bin[j][rc_tally_ibin(input[j], t->lo[j], t->hi[j])][o]++;
}

void rc_tally_add(rc_tally *t, const rc_tally *u) {
  for (int o = 0; o < RC_OUTCOME_COUNT_; o++) t->outcome[o] += u->outcome[o];
  for (int k = 0; k < RC_TALLY_METRICS; k++) {
    rc_tally_metric *a = &t->metric[k];
    const rc_tally_metric *b = &u->metric[k];
    if (b->n > 0) {
      if (a->n == 0 || b->min < a->min) a->min = b->min;
      if (a->n == 0 || b->max > a->max) a->max = b->max;
      a->n += b->n;
      rc_xsum_add_xsum(&a->sum, &b->sum);
      rc_xsum_add_xsum(&a->sum2, &b->sum2);
    }
    for (int b2 = 0; b2 < RC_TALLY_HBINS; b2++) t->hist[k][b2] += u->hist[k][b2];
  }
  for (int j = 0; j < t->n_inputs; j++)
    for (int b = 0; b < RC_TALLY_BINS; b++)
      for (int o = 0; o < RC_OUTCOME_COUNT_; o++) t->bin[j][b][o] += u->bin[j][b][o];
}

void rc_tally_normalize(rc_tally *t) {
  for (int k = 0; k < RC_TALLY_METRICS; k++) {
    rc_xsum_normalize(&t->metric[k].sum);
    rc_xsum_normalize(&t->metric[k].sum2);
  }
}

/* the value of the order statistic r (0-based) of metric k: its bin's centre */
static double rc_order_stat(const rc_tally *t, int k, int64_t r) {
  const rc_tally_metric *m = &t->metric[k];
  if (r <= 0) return m->min;
  if (r >= m->n - 1) return m->max;
  int64_t cum = 0;
  for (int b = 0; b < RC_TALLY_HBINS; b++) {
    cum += t->hist[k][b];
    if (cum > r) {
      double lo, hi;
      rc_tally_hbin_edges(b, &lo, &hi);
      double c = b == RC_TALLY_ZERO ? 0.0 : 0.5 * (lo + hi);
      if (c < m->min) c = m->min;
      if (c > m->max) c = m->max;
      return c;
    }
  }
  return m->max;
}

double rc_tally_quantile(const rc_tally *t, int k, double p) {
  const rc_tally_metric *m = &t->metric[k];
  if (m->n == 0 || isnan(p)) return NAN;
  if (p <= 0.0) return m->min;
  if (p >= 1.0) return m->max;
  const double h = (double)(m->n - 1) * p;
  const int64_t lo = (int64_t)floor(h);
  if (lo + 1 >= m->n) return m->max;
  const double frac = h - (double)lo;
  double a = rc_order_stat(t, k, lo), b = rc_order_stat(t, k, lo + 1);
  return a + frac * (b - a);
}

void rc_xsum_add_square(rc_xsum *s, double x) {
  const double p = x * x;
  rc_xsum_add(s, p);
  rc_xsum_add(s, fma(x, x, -p)); /* x^2 = p + this, exactly */
}

void rc_xsum_moments(int64_t count, const rc_xsum *sum, const rc_xsum *sum2, double *mean,
                     double *sd) {
  if (count == 0) {
    *mean = *sd = NAN;
    return;
  }
  double n = (double)count, s1 = rc_xsum_value(sum);
  *mean = s1 / n;
  if (count < 2) {
    *sd = NAN;
    return;
  }
  /* sum (x - c)^2 = S2 - 2 c S1 + n c^2 about c = the mean, in the exact sum:
   * products as exact pairs (fma), so that nothing cancels in double */
  double c = *mean, c2 = -2.0 * c;
  rc_xsum acc = *sum2, r1 = *sum;
  rc_xsum_add(&r1, -s1);
  double res1 = rc_xsum_value(&r1); /* S1 = s1 + res1 */
  double p = c2 * s1;
  rc_xsum_add(&acc, p);
  rc_xsum_add(&acc, fma(c2, s1, -p));
  rc_xsum_add(&acc, c2 * res1);
  double q = c * c, qe = fma(c, c, -q), nq = n * q;
  rc_xsum_add(&acc, nq);
  rc_xsum_add(&acc, fma(n, q, -nq));
  rc_xsum_add(&acc, n * qe);
  double ss = rc_xsum_value(&acc);
  if (ss < 0) ss = 0;
  *sd = sqrt(ss / (n - 1));
}

void rc_tally_moments(const rc_tally *t, int k, double *mean, double *sd) {
  const rc_tally_metric *m = &t->metric[k];
  rc_xsum_moments(m->n, &m->sum, &m->sum2, mean, sd);
}

/* rc_strata.c - stratified Monte-Carlo on z: estimate and Neyman allocation. */
#include "batch/rc_strata.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "batch/rc_stats.h"
#include "core/rc_limits.h"
#include "results/rc_json.h"
#include "results/rc_percent.h"
#include "results/rc_store.h"

/* the Agresti-Coull counts of k events in n, one of K strata sharing the
 * pseudo-counts: c = z^2/K, p~ = (k + c/2)/(n + c), and the variance
 * p~ (1 - p~)/(n + c) of that share; never 0, also at k = 0 or n (Agresti &
 * Coull 1998; K = 1: their plain counts) */
static double rc_strata_ac_var(long k, long n, int K) {
  double z2 = RC_Z95 * RC_Z95 / K, nt = (double)n + z2, pt = ((double)k + 0.5 * z2) / nt;
  return pt * (1.0 - pt) / nt;
}

/* the estimate of one rate from the counts k[s] of n[s] (every n[s] > 0) of K
 * strata of equal probability: the score interval of p with the effective
 * sample size n / deff, deff = var / var_plain (the strata's design effect,
 * both variances of Agresti-Coull counts) */
static void rc_strata_rate_from(int K, const long *n, const long *k, rc_strata_rate *r) {
  double w = 1.0 / (double)K, p = 0.0, var = 0.0;
  long k_all = 0, total = 0;
  for (int s = 0; s < K; s++) {
    p += w * (double)k[s] / (double)n[s];
    var += w * w * rc_strata_ac_var(k[s], n[s], K);
    k_all += k[s];
    total += n[s];
  }
  r->p = p;
  r->var = var;
  r->var_plain = rc_strata_ac_var(k_all, total, 1);
  /* plain sampling's variance at p of the same Agresti-Coull counts: n_eff = n
   * var_ref/Var is the samples plain sampling would need (Kish's design effect) */
  const double z2 = RC_Z95 * RC_Z95, nt = (double)total + z2, pt = (p * (double)total + 0.5 * z2) / nt;
  r->n_eff = (double)total * (pt * (1.0 - pt) / nt) / var;
  rc_wilson_share(p, r->n_eff, RC_Z95, &r->lo, &r->hi);
  /* a thin stratum that holds most of the estimate with few events: the
   * interval is not to be trusted (docs/rare.md, tests/batch/test_strata.c) */
  r->thin = -1;
  for (int s = 0; s < K && k_all > 0; s++) {
    const bool thin = (double)n[s] * K < 0.5 * (double)total;
    const bool few = k[s] > 0 && k[s] < RC_STRATA_FEW;
    if (thin && few && w * (double)k[s] / (double)n[s] > 0.5 * p) {
      r->thin = s;
      r->thin_events = k[s];
      r->thin_n = n[s];
    }
  }
  rc_wilson(k_all, total, RC_Z95, &r->plain_lo, &r->plain_hi);
  r->k = k_all;
}

void rc_strata_estimate(const rc_sampler *p, const double *idx, const rc_outcome *o, size_t n,
                        rc_strata_est *e) {
  memset(e, 0, sizeof *e);
  e->K = p->strata;
  long (*count)[RC_STRATA_MAX] = e->outcome_count;
  for (size_t i = 0; i < n; i++) {
    int s = rc_sampler_stratum(p, (uint64_t)idx[i]);
    if (s < 0 || !rc_outcome_is_simulated(o[i])) continue;
    e->n[s]++;
    e->total++;
    e->fail[s] += rc_outcome_is_failure(o[i]);
    e->block[s] += o[i] == RC_OUTCOME_BLOCKOUT;
    count[o[i]][s]++;
  }
  e->complete = e->K > 0;
  for (int s = 0; s < e->K; s++) e->complete = e->complete && e->n[s] > 0;
  if (!e->complete) {
    rc_strata_rate none = {NAN, NAN, NAN, NAN, NAN, NAN, NAN, NAN, 0, -1, 0, 0};
    e->failure = e->blockout = none;
    for (int c = 0; c < RC_OUTCOME_COUNT_; c++) e->outcome[c] = none;
    return;
  }
  rc_strata_rate_from(e->K, e->n, e->fail, &e->failure);
  rc_strata_rate_from(e->K, e->n, e->block, &e->blockout);
  /* every failure outcome's own stratified rate (failure_by_outcome) */
  for (int c = 0; c < RC_OUTCOME_COUNT_; c++) rc_strata_rate_from(e->K, e->n, count[c], &e->outcome[c]);
}

rc_status rc_strata_neyman(int K, const long *n_pilot, const long *f_pilot, uint64_t N,
                           uint64_t *n_k, rc_diag *diag) {
  if (K < 1 || K > RC_STRATA_MAX || N < 2 * (uint64_t)K) {
    snprintf(diag->msg, sizeof diag->msg,
             "Neyman allocation: %llu samples cannot give each of %d strata 2",
             (unsigned long long)N, K);
    return RC_ERR_RANGE;
  }
  double sd[RC_STRATA_MAX], sum = 0.0, rem[RC_STRATA_MAX];
  for (int k = 0; k < K; k++) {
    double q = ((double)f_pilot[k] + 0.5) / ((double)n_pilot[k] + 1.0);
    sd[k] = sqrt(q * (1.0 - q));
    sum += sd[k];
  }
  uint64_t rest = N - 2 * (uint64_t)K, given = 0;
  for (int k = 0; k < K; k++) {
    double share = (double)rest * sd[k] / sum;
    uint64_t whole = (uint64_t)floor(share);
    if (whole > rest - given) whole = rest - given;
    n_k[k] = 2 + whole;
    given += whole;
    rem[k] = share - (double)whole;
  }
  /* the samples left by the floors go to the largest remainders */
  while (given < rest) {
    int best = 0;
    for (int k = 1; k < K; k++)
      if (rem[k] > rem[best]) best = k;
    n_k[best]++;
    rem[best] = -1.0;
    given++;
  }
  return RC_OK;
}

void rc_strata_pilot(int K, const double *u, const rc_outcome *o, size_t n, long *n_pilot,
                     long *f_pilot) {
  for (int k = 0; k < K; k++) n_pilot[k] = f_pilot[k] = 0;
  for (size_t i = 0; i < n; i++) {
    if (!rc_outcome_is_simulated(o[i]) || !(u[i] >= 0.0 && u[i] <= 1.0)) continue;
    int k = (int)floor(u[i] * K);
    if (k >= K) k = K - 1;
    n_pilot[k]++;
    f_pilot[k] += rc_outcome_is_failure(o[i]);
  }
}

rc_status rc_strata_from_store(rc_store *store, const rc_sampler *p, rc_strata_est *e,
                               rc_diag *diag) {
  double *idx = NULL;
  rc_outcome *o = NULL;
  size_t ni = 0, no = 0;
  rc_status st = rc_store_read_column(store, "idx", &idx, &ni, diag);
  if (st == RC_OK) st = rc_store_read_outcomes(store, &o, &no, diag);
  if (st == RC_OK && ni != no) {
    snprintf(diag->msg, sizeof diag->msg,
             "stratified estimate: %zu stored rows for %zu committed samples (every row must "
             "be stored: --keep all)",
             ni, no);
    st = RC_ERR_VALUE;
  }
  if (st == RC_OK) rc_strata_estimate(p, idx, o, ni, e);
  free(idx);
  free(o);
  return st;
}

rc_status rc_strata_sampler_from_line(const char *line, uint64_t seed, uint64_t n, int dims,
                                      rc_sampler *sp, bool *neyman_out, rc_diag *diag) {
  uint64_t n_k[RC_STRATA_MAX];
  char *end = NULL;
  errno = 0;
  long K = strtol(line, &end, 10);
  bool ok = errno == 0 && end != line && K >= 1 && K <= RC_STRATA_MAX;
  bool neyman = ok && strncmp(end, " neyman ", 8) == 0;
  if (ok && neyman) {
    const char *q = end + 8;
    for (long k = 0; ok && k < K; k++) {
      n_k[k] = strtoull(q, &end, 10);
      ok = end != q && *end == (k + 1 < K ? ',' : '\0');
      q = end + 1;
    }
  } else if (ok) {
    ok = *end == '\0';
  }
  if (!ok)
    return rc_diag_fail(diag, RC_ERR_VALUE,
                        "the stored study line \"strata: %s\": expected K (1 .. %d) or "
                        "\"K neyman n_1,...,n_K\"",
                        line, RC_STRATA_MAX);
  *neyman_out = neyman;
  rc_status st = rc_sampler_init(sp, RC_PLAN_STRATIFIED, seed, n, dims, diag);
  if (st == RC_OK) st = rc_sampler_stratify(sp, (int)K, neyman ? n_k : NULL, diag);
  return st;
}

rc_status rc_strata_from_line(rc_store *store, const char *line, uint64_t seed, uint64_t n,
                              int dims, rc_strata_est *e, rc_diag *diag) {
  rc_sampler sp;
  bool neyman = false;
  rc_status st = rc_strata_sampler_from_line(line, seed, n, dims, &sp, &neyman, diag);
  if (st == RC_OK) st = rc_strata_from_store(store, &sp, e, diag);
  e->neyman = neyman;
  return st;
}

/* the share of the plain variance the strata removed (negative: added), both
 * of Agresti-Coull counts */
static double rc_strata_removed(const rc_strata_rate *r) {
  return 1.0 - r->var / r->var_plain;
}

/* the stratified interval is wider than the plain Wilson one of the same counts */
static bool rc_strata_wider(const rc_strata_rate *r) {
  const double plain = r->plain_hi - r->plain_lo;
  return r->hi - r->lo > plain * (1.0 + 1e-9) + 1e-15; /* beyond rounding */
}

/* one rate's line: estimate, interval, and the variance the strata removed; when
 * proportional strata gave a wider interval than the plain one, which to read */
static void rc_strata_line(const char *name, const rc_strata_rate *r, bool neyman, FILE *out) {
  rc_pct_text t = rc_pct_interval(r->p, r->lo, r->hi);
  char sd[RC_PCT_LEN], sd_plain[RC_PCT_LEN];
  rc_pct_number(sqrt(r->var), sd, sizeof sd);
  rc_pct_number(sqrt(r->var_plain), sd_plain, sizeof sd_plain);
  double removed = rc_strata_removed(r);
  fprintf(out, "  %-14s %s %%  (95 %% score interval %s %% .. %s %%; sd %s %%, plain MC "
               "sd %s %%, both of Agresti-Coull counts: the strata %s %.1f %% %s the variance)%s\n",
          name, t.est, t.lo, t.hi, sd, sd_plain, removed > -5e-4 ? "removed" : "added",
          100 * fabs(removed), removed > -5e-4 ? "of" : "to",
          !neyman && rc_strata_wider(r)
              ? "\n                 (wider than the plain Wilson interval above: with "
                "proportional strata read that one)"
              : "");
  if (r->thin >= 0)
    fprintf(out, "                 (do not trust this interval: %ld of its %ld events sit in "
                 "the %ld samples of stratum %d, under half that stratum's proportional share, "
                 "and make most of the estimate; it may cover the true rate far less than 95 %% "
                 "of the time: sample that stratum more, docs/rare.md)\n",
            r->thin_events, r->k, r->thin_n, r->thin + 1);
}

void rc_strata_print(const rc_strata_est *e, FILE *out) {
  fprintf(out, "stratified on z (%d %s of equal probability, %ld simulated samples):\n", e->K,
          e->K == 1 ? "stratum" : "strata", e->total);
  if (!e->complete) {
    fputs("  (a stratum has no simulated sample yet: no stratified estimate)\n", out);
    return;
  }
  rc_strata_line("failure rate", &e->failure, e->neyman, out);
  rc_strata_line("block-out rate", &e->blockout, e->neyman, out);
  if (e->neyman)
    fputs("  (Neyman allocation: the plain rates above weight the strata by their sample "
          "counts and are no estimate; use these)\n", out);
}

void rc_strata_json(const rc_strata_est *e, FILE *out) {
  const rc_strata_rate *r[2] = {&e->failure, &e->blockout};
  const char *nm[2] = {"failure_rate", "blockout_rate"};
  fprintf(out, "\"stratified\": {\"strata\": %d, \"simulated\": %ld", e->K, e->total);
  for (int k = 0; k < 2; k++) {
    fprintf(out, ", \"%s\": {\"rate\": ", nm[k]);
    rc_json_number(out, r[k]->p);
    fputs(", \"var\": ", out);
    rc_json_number(out, r[k]->var);
    fputs(", \"ci\": [", out);
    rc_json_number(out, r[k]->lo);
    fputs(", ", out);
    rc_json_number(out, r[k]->hi);
    fputs("], \"interval\": \"score_deff\", \"n_eff\": ", out);
    rc_json_number(out, r[k]->n_eff);
    fprintf(out, ", \"wider_than_plain\": %s", rc_strata_wider(r[k]) ? "true" : "false");
    /* a thin stratum holds most of the estimate: the interval may under-cover */
    fprintf(out, ", \"trusted\": %s", r[k]->thin >= 0 ? "false" : "true");
    if (r[k]->thin >= 0) fprintf(out, ", \"thin_stratum\": %d", r[k]->thin + 1);
    fputs(", \"var_plain\": ", out);
    rc_json_number(out, r[k]->var_plain);
    fputs(", \"variance_removed\": ", out);
    rc_json_number(out, rc_strata_removed(r[k]));
    fputc('}', out);
  }
  /* each failure outcome that occurs: its stratified rate and interval */
  fputs(", \"by_outcome\": {", out);
  bool first = true;
  for (int c = 0; c < RC_OUTCOME_COUNT_; c++) {
    if (!rc_outcome_is_failure((rc_outcome)c) || !e->outcome[c].k) continue;
    fprintf(out, "%s\"%s\": {\"rate\": ", first ? "" : ", ", rc_outcome_name((rc_outcome)c));
    rc_json_number(out, e->outcome[c].p);
    fputs(", \"ci\": [", out);
    rc_json_number(out, e->outcome[c].lo);
    fputs(", ", out);
    rc_json_number(out, e->outcome[c].hi);
    fprintf(out, "], \"trusted\": %s}", e->outcome[c].thin >= 0 ? "false" : "true");
    first = false;
  }
  fputc('}', out);
  fputs(", \"n\": [", out);
  for (int k = 0; k < e->K; k++) fprintf(out, "%s%ld", k ? ", " : "", e->n[k]);
  fputs("], \"failures\": [", out);
  for (int k = 0; k < e->K; k++) fprintf(out, "%s%ld", k ? ", " : "", e->fail[k]);
  fputs("]}, ", out);
}

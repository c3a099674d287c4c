/* rc_subset.c - subset simulation over a limit-state callback (SPEC 8.2). */
#include "batch/rc_subset.h"

#include <gsl/gsl_cdf.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <Random123/philox.h>

#include "batch/rc_stats.h"
#include "core/rc_rng.h"

const char *const rc_subset_end_names[4] = {"going", "reached", "max_levels", "stalled"};

/* the key's second word: "SUBSET" */
#define RC_SUBSET_TAG UINT64_C(0x5355425345540000)

rc_subset_opts rc_subset_default_opts(void) {
  return (rc_subset_opts){.n_level = 1000, .p0 = 0.1, .proposal = 1.0, .max_levels = 20,
                          .target_cov = 0.0, .seed = 1, .d = 1, .periodic = 0};
}

rc_status rc_subset_check(const rc_subset_opts *o, rc_diag *diag) {
  if (o->n_level < 10 || o->n_level > (UINT64_C(1) << 24))
    return rc_diag_fail(diag, RC_ERR_RANGE, "--n-level: %llu states per level, expected 10 .. %llu",
                        (unsigned long long)o->n_level, (unsigned long long)(UINT64_C(1) << 24));
  if (!(o->p0 > 0 && o->p0 <= 0.5) || o->p0 * (double)o->n_level < 1)
    return rc_diag_fail(diag, RC_ERR_RANGE, "--p0: %g, expected (0, 0.5] with p0 N >= 1", o->p0);
  if (!(o->proposal > 0 && o->proposal <= 10))
    return rc_diag_fail(diag, RC_ERR_RANGE, "--proposal: %g, expected (0, 10]", o->proposal);
  if (o->max_levels < 1 || o->max_levels > RC_SUBSET_MAX_LEVELS)
    return rc_diag_fail(diag, RC_ERR_RANGE, "--max-levels: %d, expected 1 .. %d", o->max_levels,
                        RC_SUBSET_MAX_LEVELS);
  if (!(o->target_cov >= 0 && o->target_cov < 10))
    return rc_diag_fail(diag, RC_ERR_RANGE, "--target-cov: %g, expected 0 (off) .. 10",
                        o->target_cov);
  if (o->d < 1 || o->d > RC_SUBSET_MAX_DIMS)
    return rc_diag_fail(diag, RC_ERR_RANGE, "%d inputs: subset simulation needs 1 .. %d", o->d,
                        RC_SUBSET_MAX_DIMS);
  return RC_OK;
}

rc_subset *rc_subset_new(const rc_subset_opts *o) {
  rc_subset *s = calloc(1, sizeof *s);
  if (!s) return NULL;
  s->o = *o;
  s->run = 0;
  s->level = -1;
  const size_t n = (size_t)o->n_level, nd = n * (size_t)o->d;
  s->x = malloc(nd * sizeof *s->x);
  s->xn = malloc(nd * sizeof *s->xn);
  s->xc = malloc(nd * sizeof *s->xc);
  s->g = malloc(n * sizeof *s->g);
  s->gn = malloc(n * sizeof *s->gn);
  s->gc = malloc(n * sizeof *s->gc);
  s->id = malloc(n * sizeof *s->id);
  s->idn = malloc(n * sizeof *s->idn);
  s->idc = malloc(n * sizeof *s->idc);
  s->who = malloc(n * sizeof *s->who);
  s->seed_pos = malloc(n * sizeof *s->seed_pos);
  s->chain = malloc(n * sizeof *s->chain);
  s->chn = malloc(n * sizeof *s->chn);
  s->step = malloc(n * sizeof *s->step);
  s->stn = malloc(n * sizeof *s->stn);
  s->aux = malloc(n * sizeof *s->aux);
  s->auxn = malloc(n * sizeof *s->auxn);
  s->auxc = malloc(n * sizeof *s->auxc);
  s->fresh = malloc(n);
  s->frn = malloc(n);
  s->lineage = malloc(n * sizeof *s->lineage);
  s->linn = malloc(n * sizeof *s->linn);
  s->lin_sum = calloc(n, sizeof *s->lin_sum);
  if (!s->x || !s->xn || !s->xc || !s->g || !s->gn || !s->gc || !s->id || !s->idn || !s->idc ||
      !s->who || !s->seed_pos || !s->chain || !s->chn || !s->step || !s->stn || !s->fresh || !s->aux || !s->auxn || !s->auxc ||
      !s->frn || !s->lineage || !s->linn || !s->lin_sum) {
    rc_subset_free(s);
    return NULL;
  }
  return s;
}

void rc_subset_free(rc_subset *s) {
  if (!s) return;
  void *p[] = {s->x,  s->xn,       s->xc,    s->g,   s->gn,   s->gc,  s->id,    s->idn, s->idc,
               s->who, s->seed_pos, s->chain, s->chn, s->step, s->stn, s->fresh, s->frn,
               s->aux, s->auxn, s->auxc, s->lineage, s->linn, s->lin_sum};
  for (size_t k = 0; k < sizeof p / sizeof p[0]; k++) free(p[k]);
  free(s);
}

uint64_t rc_subset_eval_id(const rc_subset_opts *o, int run, int level, uint64_t k) {
  return ((uint64_t)run * RC_SUBSET_MAX_LEVELS + (uint64_t)level) * o->n_level + k;
}

/* the four draws of (run, level, chain, step, component) */
static philox4x64_ctr_t rc_draw(const rc_subset_opts *o, int run, int level, uint64_t chain,
                                uint64_t step, int j) {
  philox4x64_ctr_t c = {{(uint64_t)run << 32 | (uint64_t)level, chain, step, (uint64_t)j}};
  philox4x64_key_t k = {{o->seed, RC_SUBSET_TAG}};
  return philox4x64(c, k);
}

double rc_subset_u(double x) {
  double u = x < 0 ? gsl_cdf_ugaussian_P(x) : 1.0 - gsl_cdf_ugaussian_Q(x);
  return u <= 0 ? 0x1.0p-1000 : u >= 1 ? 1 - 0x1.0p-53 : u;
}

/* standard normal quantile of (0, 1), from the tail it is precise in */
static double rc_phi_inv(double u) {
  return u < 0.5 ? gsl_cdf_ugaussian_Pinv(u) : -gsl_cdf_ugaussian_Pinv(1.0 - u);
}

/* the indicator correlation factor gamma of a level grown as chains (Au & Beck
 * 2001, eq. 29): chains of the level's layout, indicator g <= b */
static double rc_chain_gamma(const rc_subset *s, uint64_t chains, double b, double P) {
  const uint64_t N = s->o.n_level;
  if (chains == 0 || P <= 0 || P >= 1) return 0;
  uint64_t lmax = 0;
  for (uint64_t c = 0; c < chains; c++) {
    uint64_t len = (c + 1) * N / chains - c * N / chains;
    if (len > lmax) lmax = len;
  }
  const double R0 = P - P * P, Ns = (double)N / (double)chains;
  double gamma = 0;
  for (uint64_t k = 1; k < lmax; k++) {
    double sum = 0, count = 0;
    for (uint64_t c = 0; c < chains; c++) {
      uint64_t start = c * N / chains, len = (c + 1) * N / chains - start;
      for (uint64_t t = 0; t + k < len; t++) {
        sum += (s->g[start + t] <= b) && (s->g[start + t + k] <= b);
        count += 1;
      }
    }
    if (count <= 0) break;
    double w = 1 - (double)k / Ns;
    if (w > 0) gamma += 2 * w * (sum / count - P * P) / R0;
  }
  return gamma;
}

/* the level's terms of the lineage sums T_a (reset at level 0), the run's CoV
 * of p_r so far from them and its degrees of freedom, the lineages present;
 * scratch: n_level doubles */
static void rc_lineage_level(const rc_subset_opts *o, double *lin_sum, rc_subset_level *L,
                             const double *g, const uint32_t *lineage, double *scratch) {
  const uint64_t N = o->n_level;
  const double cut = L->end == RC_SUBSET_GOING ? L->threshold : 0.0, P = L->p_cond;
  if (L->level == 0) memset(lin_sum, 0, (size_t)N * sizeof *lin_sum);
  memset(scratch, 0, (size_t)N * sizeof *scratch);
  L->lineages = 0;
  for (uint64_t k = 0; k < N; k++) {
    if (P > 0) lin_sum[lineage[k]] += ((double)(g[k] <= cut) - P) / ((double)N * P);
    L->lineages += scratch[lineage[k]] == 0;
    scratch[lineage[k]] = 1;
  }
  double s2 = 0, s4 = 0;
  for (uint64_t a = 0; a < N; a++) {
    double t2 = lin_sum[a] * lin_sum[a];
    s2 += t2;
    s4 += t2 * t2;
  }
  L->cov_lineage = P > 0 ? sqrt(s2) : INFINITY;
  double nu = s4 > 0 ? 3 * s2 * s2 / s4 : 1, cap = L->lineages > 2 ? (double)L->lineages - 1 : 1;
  L->dof = nu < 1 ? 1 : nu > cap ? cap : nu;
}

void rc_subset_replay_lineage(rc_subset *s, const rc_subset_level *L, const double *g,
                              const uint32_t *lineage) {
  rc_subset_level copy = *L;
  rc_lineage_level(&s->o, s->lin_sum, &copy, g, lineage, s->gc);
}

/* the level's statistics, threshold and end, from the arrays */
static void rc_finish_level(rc_subset *s, rc_subset_level *L) {
  const uint64_t N = s->o.n_level;
  uint64_t nc = (uint64_t)floor(s->o.p0 * (double)N + 0.5);
  if (nc < 1) nc = 1;
  L->n = N;
  L->failures = 0;
  L->g_min = INFINITY;
  L->g_max = -INFINITY;
  for (uint64_t k = 0; k < N; k++) {
    double g = s->g[k];
    L->failures += g <= 0;
    if (g < L->g_min) L->g_min = g;
    if (g > L->g_max) L->g_max = g;
    s->gc[k] = isnan(g) ? INFINITY : g; /* a NaN (not simulated) never seeds */
  }
  qsort(s->gc, N, sizeof *s->gc, rc_cmp_double);
  double b = s->gc[nc - 1];
  const rc_subset_level *prev = L->level > 0 ? L - 1 : NULL;
  L->end = RC_SUBSET_GOING;
  if (L->failures >= nc) L->end = RC_SUBSET_REACHED;
  else if (prev && !(b < prev->threshold)) L->end = RC_SUBSET_STALLED;
  else if (L->level + 1 >= s->o.max_levels) L->end = RC_SUBSET_MAXED;
  L->threshold = L->end == RC_SUBSET_REACHED ? 0.0 : b;
  uint64_t below = 0;
  double cut = L->end == RC_SUBSET_GOING ? b : 0.0;
  for (uint64_t k = 0; k < N; k++) below += s->g[k] <= cut;
  L->p_cond = (double)below / (double)N;
  L->gamma = rc_chain_gamma(s, L->chains, cut, L->p_cond);
  L->delta = L->p_cond > 0 ? sqrt((1 - L->p_cond) / ((double)N * L->p_cond) * (1 + L->gamma))
                           : INFINITY;
  L->accept = L->proposed ? (double)L->moved / (double)L->proposed : NAN;
  rc_lineage_level(&s->o, s->lin_sum, L, s->g, s->lineage, s->gc);
}

/* level 0 of run r: N independent states */
static void rc_level0(rc_subset *s, int run, rc_subset_g_fn g, void *user) {
  const rc_subset_opts *o = &s->o;
  const int d = o->d;
  for (uint64_t k = 0; k < o->n_level; k++) {
    for (int j = 0; j < d; j++)
      s->x[k * (uint64_t)d + (uint64_t)j] = rc_phi_inv(rc_u01(rc_draw(o, run, 0, k, 0, j).v[0]));
    s->id[k] = rc_subset_eval_id(o, run, 0, k);
    s->chain[k] = (uint32_t)k;
    s->lineage[k] = (uint32_t)k;
    s->step[k] = 0;
    s->fresh[k] = 1;
  }
  g(user, s->x, s->id, o->n_level, s->g, s->aux);
}

/* the candidate of chain c's step t from state x into cand; false when no
 * component moved */
static bool rc_propose(const rc_subset *s, int level, uint64_t c, uint64_t t, const double *x,
                       const double *step_sd, double *cand) {
  const rc_subset_opts *o = &s->o;
  bool moved = false;
  for (int j = 0; j < o->d; j++) {
    philox4x64_ctr_t r = rc_draw(o, s->run, level, c, t, j);
    double e = rc_phi_inv(rc_u01(r.v[0])), a = rc_u01(r.v[1]);
    if (o->periodic >> j & 1) {
      /* a step on the circle: the uniform's density is flat, always accepted */
      double u = rc_subset_u(x[j]) + step_sd[j] * e;
      u -= floor(u);
      cand[j] = rc_phi_inv(u <= 0 ? 0x1.0p-53 : u);
    } else {
      double xi = x[j] + step_sd[j] * e;
      cand[j] = a < exp(-0.5 * (xi * xi - x[j] * x[j])) ? xi : x[j];
    }
    moved |= cand[j] != x[j];
  }
  return moved;
}

/* the proposal's step of each component for a level. A standard normal
 * component keeps Au & Beck's spread, --proposal itself: its component-wise
 * acceptance min(1, phi(cand)/phi(x)) already shapes the moves to the prior
 * near the state, in the tail too. The circle's uniform has no such acceptance
 * (every step is accepted), so z's step is --proposal times the seeds'
 * circular standard deviation (their deviations from the circular mean), at
 * most the uniform's own 1/sqrt(12): it follows a thin band of z as the levels
 * close in on it. (The seeds' spread for every component shrank the normal
 * steps to a tail's 0.3: the chains hardly moved, see docs/rare.md.) */
static void rc_step_sd(const rc_subset *s, uint64_t nc, double *step_sd) {
  const int d = s->o.d;
  const double top = 0.28867513459481287; /* 1/sqrt(12) */
  for (int j = 0; j < d; j++) {
    step_sd[j] = s->o.proposal;
    if (!(s->o.periodic >> j & 1)) continue;
    double sc = 0, ss = 0, v = 0;
    for (uint64_t c = 0; c < nc; c++) {
      double a = 6.283185307179586 * rc_subset_u(s->x[s->seed_pos[c] * (uint64_t)d + (uint64_t)j]);
      sc += cos(a), ss += sin(a);
    }
    double m = atan2(ss, sc) / 6.283185307179586;
    for (uint64_t c = 0; c < nc; c++) {
      double dev = rc_subset_u(s->x[s->seed_pos[c] * (uint64_t)d + (uint64_t)j]) - m;
      dev -= floor(dev + 0.5);
      v += dev * dev;
    }
    double sd = nc > 1 ? sqrt(v / (double)(nc - 1)) : top;
    if (!(sd > 1e-3 * top)) sd = 1e-3 * top;
    step_sd[j] *= sd < top ? sd : top;
  }
}

/* copy state `from` of the growing level to position k */
static void rc_repeat(rc_subset *s, uint64_t k, uint64_t from) {
  const size_t d = (size_t)s->o.d;
  memcpy(s->xn + k * d, s->xn + from * d, d * sizeof *s->xn);
  s->gn[k] = s->gn[from];
  s->auxn[k] = s->auxn[from];
  s->idn[k] = s->idn[from];
  s->fresh[k] = 0;
}

/* level l >= 1: chains from the seeds of the level in the arrays */
static void rc_level_chains(rc_subset *s, int level, double b, rc_subset_level *L,
                            rc_subset_g_fn g, void *user) {
  const rc_subset_opts *o = &s->o;
  const uint64_t N = o->n_level, d = (uint64_t)o->d;
  uint64_t nc = 0;
  for (uint64_t k = 0; k < N; k++)
    if (s->g[k] <= b) s->seed_pos[nc++] = k;
  uint64_t lmax = 0;
  /* step 0 of chain c is its seed */
  for (uint64_t c = 0; c < nc; c++) {
    uint64_t start = c * N / nc, len = (c + 1) * N / nc - start, from = s->seed_pos[c];
    if (len > lmax) lmax = len;
    memcpy(s->xn + start * d, s->x + from * d, d * sizeof *s->x);
    s->gn[start] = s->g[from];
    s->auxn[start] = s->aux[from];
    s->idn[start] = s->id[from];
    for (uint64_t t = 0; t < len; t++) {
      s->linn[start + t] = s->lineage[from];
      s->chn[start + t] = (uint32_t)c;
      s->stn[start + t] = (uint32_t)t;
    }
    s->frn[start] = 0;
  }
  L->chains = nc;
  double step_sd[RC_SUBSET_MAX_DIMS];
  rc_step_sd(s, nc, step_sd);
  /* steps 1 ..: every chain's candidate of this step, evaluated together */
  uint8_t *fresh = s->fresh;
  s->fresh = s->frn;
  for (uint64_t t = 1; t < lmax; t++) {
    uint64_t q = 0;
    for (uint64_t c = 0; c < nc; c++) {
      uint64_t start = c * N / nc, len = (c + 1) * N / nc - start, k = start + t;
      if (t >= len) continue;
      L->proposed++;
      if (!rc_propose(s, level, c, t, s->xn + (k - 1) * d, step_sd, s->xc + q * d)) {
        rc_repeat(s, k, k - 1);
        continue;
      }
      s->idc[q] = rc_subset_eval_id(o, s->run, level, k);
      s->who[q++] = k;
    }
    if (q) g(user, s->xc, s->idc, q, s->gc, s->auxc);
    L->runs += q;
    for (uint64_t i = 0; i < q; i++) {
      uint64_t k = s->who[i];
      if (!(s->gc[i] <= b)) {
        rc_repeat(s, k, k - 1);
        continue;
      }
      memcpy(s->xn + k * d, s->xc + i * d, d * sizeof *s->xc);
      s->gn[k] = s->gc[i];
      s->auxn[k] = s->auxc[i];
      s->idn[k] = s->idc[i];
      s->fresh[k] = 1;
      L->moved++;
    }
  }
  s->frn = fresh;
  /* the grown level becomes the current one */
  double *tx = s->x, *tg = s->g;
  int32_t *ta = s->aux;
  uint64_t *ti = s->id;
  uint32_t *tc = s->chain, *ts = s->step, *tl = s->lineage;
  s->lineage = s->linn, s->linn = tl;
  s->x = s->xn, s->xn = tx;
  s->g = s->gn, s->gn = tg;
  s->aux = s->auxn, s->auxn = ta;
  s->id = s->idn, s->idn = ti;
  s->chain = s->chn, s->chn = tc;
  s->step = s->stn, s->stn = ts;
}

/* whether the estimate needs no further level */
static bool rc_subset_complete(const rc_subset *s) {
  if (s->n_levels == 0) return false;
  const rc_subset_level *last = &s->lv[s->n_levels - 1];
  if (last->end == RC_SUBSET_GOING) return false;
  if (last->end != RC_SUBSET_REACHED || s->o.target_cov <= 0) return true;
  if (last->run + 1 >= RC_SUBSET_MAX_RUNS) return true;
  rc_subset_result r;
  rc_subset_estimate(s, &r);
  return r.cov_lineage <= s->o.target_cov;
}

bool rc_subset_step(rc_subset *s, rc_subset_g_fn g, void *user) {
  if (rc_subset_complete(s) || s->n_levels >= RC_SUBSET_MAX_RUNS * RC_SUBSET_MAX_LEVELS)
    return false;
  const rc_subset_level *last = s->n_levels ? &s->lv[s->n_levels - 1] : NULL;
  rc_subset_level *L = &s->lv[s->n_levels];
  memset(L, 0, sizeof *L);
  if (!last || last->end != RC_SUBSET_GOING) {
    s->run = last ? last->run + 1 : 0;
    s->level = 0;
    L->run = s->run;
    rc_level0(s, s->run, g, user);
    L->runs = s->o.n_level;
  } else {
    s->level = last->level + 1;
    L->run = s->run;
    L->level = s->level;
    rc_level_chains(s, s->level, last->threshold, L, g, user);
  }
  L->run = s->run;
  L->level = s->level;
  rc_finish_level(s, L);
  s->n_levels++;
  return true;
}

void rc_subset_restore(rc_subset *s, int n_levels) {
  s->n_levels = n_levels;
  if (n_levels > 0) {
    s->run = s->lv[n_levels - 1].run;
    s->level = s->lv[n_levels - 1].level;
  }
}

/* the 95 % interval of a mean-p log-normal estimate with lineage CoV c and nu
 * degrees of freedom: ln p in ln p-hat + s^2/2 -+ t_nu s, s^2 = ln(1 + c^2) */
static void rc_lognormal_ci(double p, double c, double nu, double *lo, double *hi) {
  double sl = sqrt(log1p(c * c));
  double t = gsl_cdf_tdist_Pinv(0.975, nu), mid = p * exp(0.5 * sl * sl);
  *lo = mid * exp(-t * sl);
  *hi = mid * exp(t * sl);
}

void rc_subset_estimate(const rc_subset *s, rc_subset_result *r) {
  memset(r, 0, sizeof *r);
  r->reached = true;
  /* per run: the product of the levels' P_l, sum delta_l^2 and sum delta_l */
  double sum_p = 0, sum_var = 0, sum_var_max = 0, prod = 1, var_rel = 0, sum_delta = 0;
  double last_prefix = 1, sum_var_lin = 0, sum_var_dof = 0;
  /* the last level a run went below (its threshold > 0), of the last run */
  const rc_subset_level *below = NULL, *below_last = NULL;
  for (int k = 0; k < s->n_levels; k++) {
    const rc_subset_level *L = &s->lv[k];
    if (L->level == 0) prod = 1, var_rel = 0, sum_delta = 0, below = NULL;
    r->model_runs += L->runs;
    r->levels++;
    last_prefix = prod;
    prod *= L->p_cond;
    double dl = L->p_cond > 0 ? L->delta : 0;
    var_rel += dl * dl;
    sum_delta += dl;
    if (L->end == RC_SUBSET_GOING) {
      below = L;
      continue;
    }
    below_last = below;
    r->p_run[r->runs] = prod;
    r->cov_run[r->runs] = prod > 0 ? sqrt(var_rel) : INFINITY;
    r->cov_max_run[r->runs] = prod > 0 ? sum_delta : INFINITY;
    sum_p += prod;
    sum_var += prod * prod * var_rel;
    sum_var_max += prod * prod * sum_delta * sum_delta;
    r->cov_lineage_run[r->runs] = prod > 0 ? L->cov_lineage : INFINITY;
    if (prod > 0) {
      double v = prod * prod * L->cov_lineage * L->cov_lineage;
      sum_var_lin += v;
      sum_var_dof += v * v / L->dof;
    }
    r->reached &= L->end == RC_SUBSET_REACHED;
    r->end = L->end;
    r->runs++;
  }
  r->bound = r->bound_threshold = r->bound_cov = r->bound_dof = r->bound_lo = r->bound_hi = NAN;
  if (r->runs == 0) {
    r->p = r->cov = r->cov_max = r->cov_lineage = r->dof = r->lo = r->hi = NAN;
    r->reached = false;
    return;
  }
  /* independent runs: the mean, its variance the sum over runs / R^2 */
  r->p = sum_p / r->runs;
  r->cov = r->p > 0 ? sqrt(sum_var) / r->runs / r->p : INFINITY;
  r->cov_max = r->p > 0 ? sqrt(sum_var_max) / r->runs / r->p : INFINITY;
  r->cov_lineage = r->p > 0 ? sqrt(sum_var_lin) / r->runs / r->p : INFINITY;
  /* Satterthwaite over the runs: (sum v_r)^2 / sum v_r^2/nu_r */
  r->dof = sum_var_dof > 0 ? sum_var_lin * sum_var_lin / sum_var_dof : 1;
  r->estimated = r->p > 0;
  if (r->estimated) {
    rc_lognormal_ci(r->p, r->cov_lineage, r->dof, &r->lo, &r->hi);
    return;
  }
  /* no state reached g <= 0 (then there is one run: a run that reaches it
   * has p_r > 0 and only such a run is followed by another): no estimate
   * from the chains, whose last states may be copies of a lineage or two.
   * g <= 0 lies inside g <= b of the last level the run went below, so
   * p <= P(g <= b) = the product of the levels before the last, itself an
   * estimate with its lineage CoV; its upper end bounds p */
  r->bound = last_prefix;
  if (below_last) {
    r->bound_threshold = below_last->threshold;
    r->bound_cov = below_last->cov_lineage;
    r->bound_dof = below_last->dof;
    rc_lognormal_ci(r->bound, r->bound_cov, r->bound_dof, &r->bound_lo, &r->bound_hi);
    if (r->bound_hi > 1) r->bound_hi = 1;
  } else {
    /* the first level already ended: nothing below g <= +inf */
    r->bound_threshold = INFINITY;
    r->bound_cov = 0;
    r->bound_dof = NAN;
    r->bound_lo = r->bound_hi = 1;
  }
  r->lo = 0;
  r->hi = r->bound_hi;
}

bool rc_subset_run(rc_subset *s, rc_subset_g_fn g, void *g_user,
                   bool (*commit)(void *user, const rc_subset *s), void *commit_user) {
  /* a commit that says stop after the level that completed the estimate:
   * complete all the same (nothing is left for a resume to do) */
  while (rc_subset_step(s, g, g_user))
    if (commit && !commit(commit_user, s)) return rc_subset_complete(s);
  return true;
}

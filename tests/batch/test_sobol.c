/* test_sobol.c - Sobol indices on functions whose indices are known in closed
 * form (batch/rc_sobol.c), over the Saltelli design of the sampler
 * (batch/rc_sampler.c, plans saltelli and saltelli_mc): the same code path as
 * a sweep, with the model replaced by the function. */
#include <stdlib.h>
#include <string.h>

#include "batch/rc_sampler.h"
#include "batch/rc_sobol.h"
#include "util/rc_test.h"

#define MAXD 8

static const double RC_PI = 3.14159265358979323846;

typedef double (*fn_t)(const double *u, const double *par);

/* Ishigami on [-pi, pi]^3: sin x1 + a sin^2 x2 + b x3^4 sin x1 */
static double ishigami(const double *u, const double *par) {
  double x[3];
  for (int j = 0; j < 3; j++) x[j] = -RC_PI + 2 * RC_PI * u[j];
  return sin(x[0]) + par[0] * sin(x[1]) * sin(x[1]) + par[1] * pow(x[2], 4) * sin(x[0]);
}

/* Sobol's G-function on [0, 1]^8: prod (|4 u_i - 2| + a_i) / (1 + a_i) */
static double gfun(const double *u, const double *a) {
  double y = 1;
  for (int j = 0; j < 8; j++) y *= (fabs(4 * u[j] - 2) + a[j]) / (1 + a[j]);
  return y;
}

/* a failure indicator: 1{U1 < a} 1{U2 < b} */
static double indicator(const double *u, const double *p) {
  return (u[0] < p[0] && u[1] < p[1]) ? 1.0 : 0.0;
}

static const double ish_par[2] = {7.0, 0.1};
static const double g_a[8] = {0, 1, 4.5, 9, 99, 99, 99, 99};

/* the closed forms: S and ST of each input */
static void ishigami_true(double *S, double *ST) {
  double a = ish_par[0], b = ish_par[1], p4 = pow(RC_PI, 4), p8 = p4 * p4;
  double V1 = 0.5 * pow(1 + b * p4 / 5, 2), V2 = a * a / 8, V13 = 8 * b * b * p8 / 225;
  double V = V1 + V2 + V13;
  S[0] = V1 / V;
  S[1] = V2 / V;
  S[2] = 0;
  ST[0] = (V1 + V13) / V;
  ST[1] = V2 / V;
  ST[2] = V13 / V;
}

static void gfun_true(double *S, double *ST) {
  double Vi[8], prod = 1;
  for (int j = 0; j < 8; j++) {
    Vi[j] = 1 / (3 * (1 + g_a[j]) * (1 + g_a[j]));
    prod *= 1 + Vi[j];
  }
  for (int j = 0; j < 8; j++) {
    S[j] = Vi[j] / (prod - 1);
    ST[j] = Vi[j] * prod / (1 + Vi[j]) / (prod - 1);
  }
}

/* the design of plan over (seed, n, d), f on every row, and the estimate */
static void estimate(rc_plan plan, uint64_t seed, uint64_t n, int d, fn_t f, const double *par,
                     int resamples, int threads, rc_sobol_result *r) {
  rc_sampler p;
  rc_diag diag = {""};
  assert_int_equal(rc_sampler_init(&p, plan, seed, n * (uint64_t)(d + 2), d, &diag), RC_OK);
  double *y = malloc(n * (uint64_t)(d + 2) * sizeof *y);
  assert_non_null(y);
  double u[RC_PLAN_MAX_DIMS];
  for (uint64_t i = 0; i < n * (uint64_t)(d + 2); i++) {
    rc_sampler_point(&p, i, u);
    y[i] = f(u, par);
  }
  rc_sobol_opts o = {.seed = seed, .resamples = resamples, .threads = threads};
  const double *ys[1] = {y};
  assert_int_equal(rc_sobol_estimate(ys, 1, n, d, &o, r, &diag), RC_OK);
  free(y);
}

/* every index's interval holds its true value */
static void check_covered(const rc_sobol_result *r, const double *S, const double *ST) {
  for (int i = 0; i < r->d; i++) {
    const rc_sobol_index *x = &r->in[i];
    if (!(x->S_lo <= S[i] && S[i] <= x->S_hi && x->ST_lo <= ST[i] && ST[i] <= x->ST_hi)) {
      print_error("input %d: S %.5f [%.5f, %.5f] true %.5f; ST %.5f [%.5f, %.5f] true %.5f\n",
                  i, x->S, x->S_lo, x->S_hi, S[i], x->ST, x->ST_lo, x->ST_hi, ST[i]);
      fail();
    }
  }
}

/* the closed forms agree with the published values */
static void test_closed_forms(void **state) {
  (void)state;
  double S[8], ST[8];
  ishigami_true(S, ST);
  const double ishS[3] = {0.3139, 0.4424, 0}, ishST[3] = {0.5576, 0.4424, 0.2437};
  for (int i = 0; i < 3; i++) {
    assert_close(S[i], ishS[i], 1e-4);
    assert_close(ST[i], ishST[i], 1e-4);
  }
  gfun_true(S, ST);
  const double gS[5] = {0.7162, 0.1790, 0.0237, 0.0072, 1e-4};
  const double gST[5] = {0.7871, 0.2422, 0.0343, 0.0105, 1e-4};
  for (int i = 0; i < 4; i++) {
    assert_close(S[i], gS[i], 1e-4);
    assert_close(ST[i], gST[i], 1e-4);
  }
  for (int i = 4; i < 8; i++) {
    assert_close(S[i], gS[4], 0.5e-4);
    assert_close(ST[i], gST[4], 0.5e-4);
  }
}

/* Ishigami at N = 2^13 (scrambled Sobol): every index within its interval */
static void test_ishigami(void **state) {
  (void)state;
  double S[3], ST[3];
  ishigami_true(S, ST);
  rc_sobol_result r;
  estimate(RC_PLAN_SALTELLI, 1, 8192, 3, ishigami, ish_par, 500, 2, &r);
  check_covered(&r, S, ST);
  assert_int_equal(r.used, 8192);
  /* V = a^2/8 + b pi^4/5 + b^2 pi^8/18 + 1/2 */
  double V = 49.0 / 8 + 0.1 * pow(RC_PI, 4) / 5 + 0.01 * pow(RC_PI, 8) / 18 + 0.5;
  assert_rel(r.var, V, 0.03);
  assert_close(r.sum_S, S[0] + S[1], 0.03);
  assert_true(r.sum_lo <= S[0] + S[1] && S[0] + S[1] <= r.sum_hi);
  /* S_3 = 0: its interval is wider than the estimate but wholly below 0.05:
   * negligible, resolved, no warning */
  assert_true(r.in[2].S_hi - r.in[2].S_lo > fabs(r.in[2].S));
  assert_true(r.in[2].S_hi < RC_SOBOL_NEGLIGIBLE);
  assert_false(r.in[2].warn & RC_SOBOL_WIDE_S);
  assert_false(r.in[0].warn);
  /* at N = 64 the same zero index is not resolved: its interval reaches 0.05 */
  estimate(RC_PLAN_SALTELLI, 1, 64, 3, ishigami, ish_par, 500, 2, &r);
  assert_true(r.in[2].S_hi >= RC_SOBOL_NEGLIGIBLE);
  assert_true(r.in[2].warn & RC_SOBOL_WIDE_S);
}

/* the G-function at N = 2^13 (scrambled Sobol and Monte-Carlo points) */
static void test_gfunction(void **state) {
  (void)state;
  double S[8], ST[8];
  gfun_true(S, ST);
  const rc_plan plans[2] = {RC_PLAN_SALTELLI, RC_PLAN_SALTELLI_MC};
  for (int q = 0; q < 2; q++) {
    rc_sobol_result r;
    estimate(plans[q], 3, 8192, 8, gfun, g_a, 500, 2, &r);
    check_covered(&r, S, ST);
    /* the four a = 99 inputs hardly matter: their ST intervals stay near 0 */
    for (int i = 4; i < 8; i++) assert_true(r.in[i].ST_hi < 0.002);
  }
}

/* a failure indicator: S1 = b(1-a)/(1-ab), ST1 = (1-a)/(1-ab); most of the
 * variance is in the interaction, so sum S_i is far below 1 */
static void test_indicator(void **state) {
  (void)state;
  const double p[2] = {0.2, 0.2};
  double S1 = p[1] * (1 - p[0]) / (1 - p[0] * p[1]), ST1 = (1 - p[0]) / (1 - p[0] * p[1]);
  double S[2] = {S1, S1}, ST[2] = {ST1, ST1};
  rc_sobol_result r;
  estimate(RC_PLAN_SALTELLI, 5, 8192, 2, indicator, p, 500, 2, &r);
  check_covered(&r, S, ST);
  assert_rel(r.var, 0.04 * 0.96, 0.05);
  assert_true(r.sum_hi < 0.5); /* 1 - sum S_i: two thirds are interaction */
  assert_true(r.sum_lo <= 2 * S1 && 2 * S1 <= r.sum_hi);
}

/* coverage of the 95 % intervals over 100 seeds of independent (Monte-Carlo)
 * designs, pooled over the indices of each function. N = 512, not 2^13: the
 * 200 bootstraps of 500 resamples cost O(500 N (d + 2)) each, about 10 s of
 * CPU under ASan at N = 512 (20 s at N = 1024, minutes at 2^13); the coverage
 * measured at N = 1024 (94.5 %, 94.6 %) is in docs/sensitivity.md */
static void test_coverage(void **state) {
  (void)state;
  const int seeds = 100;
  const uint64_t n = 512;
  struct {
    fn_t f;
    const double *par;
    int d;
  } cases[2] = {{ishigami, ish_par, 3}, {gfun, g_a, 8}};
  for (int c = 0; c < 2; c++) {
    double S[8], ST[8];
    if (c == 0) ishigami_true(S, ST);
    else gfun_true(S, ST);
    long hit = 0, total = 0, hit_s[8] = {0}, hit_st[8] = {0};
    for (int s = 0; s < seeds; s++) {
      rc_sobol_result r;
      estimate(RC_PLAN_SALTELLI_MC, 1000 + (uint64_t)s, n, cases[c].d, cases[c].f, cases[c].par,
               500, 2, &r);
      for (int i = 0; i < cases[c].d; i++) {
        bool a = r.in[i].S_lo <= S[i] && S[i] <= r.in[i].S_hi;
        bool b = r.in[i].ST_lo <= ST[i] && ST[i] <= r.in[i].ST_hi;
        hit_s[i] += a;
        hit_st[i] += b;
        hit += a + b;
        total += 2;
      }
    }
    double cov = (double)hit / (double)total;
    print_message("coverage %s: %.3f pooled; S", c ? "G-function" : "Ishigami", cov);
    for (int i = 0; i < cases[c].d; i++) print_message(" %ld", hit_s[i]);
    print_message("; ST");
    for (int i = 0; i < cases[c].d; i++) print_message(" %ld", hit_st[i]);
    print_message(" of %d\n", seeds);
    assert_true(cov >= 0.88 && cov <= 0.99);
    /* and no single index far off (binomial(100, 0.95): below 85 has p < 1e-3) */
    for (int i = 0; i < cases[c].d; i++) {
      assert_true(hit_s[i] >= 85);
      assert_true(hit_st[i] >= 85);
    }
  }
}

/* a metric that varies in few tuples gets no indices: k tuples of 64 vary
 * (block A's value 1, the rest 0); below RC_SOBOL_MIN_VARYING it is sparse,
 * with NaN indices and no intervals, from there on it has them; one that does
 * not vary at all is constant, not sparse */
static void test_sparse(void **state) {
  (void)state;
  const uint64_t n = 64;
  const int d = 2;
  double y[64 * 4];
  const uint64_t ks[4] = {0, 1, RC_SOBOL_MIN_VARYING - 1, RC_SOBOL_MIN_VARYING};
  for (int c = 0; c < 4; c++) {
    memset(y, 0, sizeof y);
    for (uint64_t r = 0; r < ks[c]; r++) y[r] = 1.0;
    const double *ys[1] = {y};
    rc_sobol_opts o = rc_sobol_default_opts();
    o.resamples = 50;
    rc_sobol_result res;
    assert_int_equal(rc_sobol_estimate(ys, 1, n, d, &o, &res, NULL), RC_OK);
    assert_int_equal(res.varying, ks[c]);
    assert_int_equal(res.constant, ks[c] == 0);
    assert_int_equal(res.sparse, ks[c] > 0 && ks[c] < RC_SOBOL_MIN_VARYING);
    const bool none = ks[c] < RC_SOBOL_MIN_VARYING;
    for (int i = 0; i < d; i++) {
      assert_int_equal(isnan(res.in[i].ST), none);
      assert_int_equal(isnan(res.in[i].ST_lo), none);
    }
    assert_int_equal(isnan(res.sum_S), none);
    /* with 20 varying tuples the indices come with the S warning (below 100) */
    if (!none) assert_true(res.in[0].warn & RC_SOBOL_FEW_S);
    /* the rule off: a varying metric always gets indices */
    o.min_varying = 0;
    assert_int_equal(rc_sobol_estimate(ys, 1, n, d, &o, &res, NULL), RC_OK);
    assert_false(res.sparse);
    assert_int_equal(isnan(res.in[0].ST), ks[c] == 0);
  }
}

/* why RC_SOBOL_MIN_VARYING: the indicator 1{U1 < 0.1} 1{U2 < 0.1} (ST_1 =
 * 0.9 / 0.99) over 100 seeds of independent designs. At N = 128 about 5 tuples
 * vary: with the rule off the ST_1 intervals cover far less than 95 % of the
 * seeds, and the rule leaves nearly every seed without indices. At N = 1024
 * about 37 vary: the rule keeps nearly every seed and the intervals cover */
static void test_sparse_coverage(void **state) {
  (void)state;
  const double p[2] = {0.1, 0.1}, ST1 = (1 - p[0]) / (1 - p[0] * p[1]);
  const uint64_t ns[2] = {128, 1024};
  for (int c = 0; c < 2; c++) {
    long hit = 0, estimated = 0, sparse = 0;
    for (int s = 0; s < 100; s++) {
      const uint64_t n = ns[c], rows = n * 4;
      rc_sampler sm;
      rc_diag diag = {""};
      assert_int_equal(rc_sampler_init(&sm, RC_PLAN_SALTELLI_MC, 500 + (uint64_t)s, rows, 2, &diag),
                       RC_OK);
      double *y = malloc(rows * sizeof *y), u[RC_PLAN_MAX_DIMS];
      assert_non_null(y);
      for (uint64_t i = 0; i < rows; i++) {
        rc_sampler_point(&sm, i, u);
        y[i] = indicator(u, p);
      }
      const double *ys[1] = {y};
      rc_sobol_opts o = {.seed = 7 + (uint64_t)s, .resamples = 300, .threads = 2};
      rc_sobol_result off, on;
      assert_int_equal(rc_sobol_estimate(ys, 1, n, 2, &o, &off, &diag), RC_OK);
      o.min_varying = RC_SOBOL_MIN_VARYING;
      assert_int_equal(rc_sobol_estimate(ys, 1, n, 2, &o, &on, &diag), RC_OK);
      free(y);
      sparse += on.sparse || on.constant;
      /* coverage: below the rule's count (rule off) at N = 128, with it at 1024 */
      const rc_sobol_result *r = c == 0 ? &off : &on;
      if (r->constant || r->sparse) continue;
      estimated++;
      hit += r->in[0].ST_lo <= ST1 && ST1 <= r->in[0].ST_hi;
    }
    const double cov = estimated ? (double)hit / (double)estimated : 0.0;
    print_message("N = %llu: ST_1 covered in %ld of %ld estimated seeds (%.2f); %ld of 100 "
                  "without indices under the rule\n",
                  (unsigned long long)ns[c], hit, estimated, cov, sparse);
    if (c == 0) {
      assert_true(cov < 0.85);
      assert_true(sparse >= 95);
    } else {
      assert_true(cov >= 0.88);
      assert_true(sparse <= 5);
    }
  }
}

/* the same numbers, bit for bit, for 1, 2 and 3 threads */
static void test_threads(void **state) {
  (void)state;
  rc_sobol_result r1, r2, r3;
  estimate(RC_PLAN_SALTELLI_MC, 9, 777, 8, gfun, g_a, 100, 1, &r1);
  estimate(RC_PLAN_SALTELLI_MC, 9, 777, 8, gfun, g_a, 100, 2, &r2);
  estimate(RC_PLAN_SALTELLI_MC, 9, 777, 8, gfun, g_a, 100, 3, &r3);
  assert_memory_equal(&r1, &r2, sizeof r1);
  assert_memory_equal(&r1, &r3, sizeof r1);
}

/* a constant added to Y moves no index (Y is centred), a factor neither; two
 * metrics in one call equal two calls (the same resamples) */
static void test_invariance(void **state) {
  (void)state;
  const uint64_t n = 256;
  const int d = 3;
  rc_sampler p;
  assert_int_equal(rc_sampler_init(&p, RC_PLAN_SALTELLI_MC, 4, n * (d + 2), d, NULL), RC_OK);
  double *y = malloc(n * (d + 2) * sizeof *y), *z = malloc(n * (d + 2) * sizeof *z);
  assert_non_null(y);
  assert_non_null(z);
  double u[RC_PLAN_MAX_DIMS];
  for (uint64_t i = 0; i < n * (d + 2); i++) {
    rc_sampler_point(&p, i, u);
    y[i] = ishigami(u, ish_par);
    z[i] = 1000 + 3 * y[i];
  }
  rc_sobol_opts o = {.seed = 2, .resamples = 200, .threads = 1};
  rc_sobol_result both[2], a, b;
  const double *yz[2] = {y, z};
  assert_int_equal(rc_sobol_estimate(yz, 2, n, d, &o, both, NULL), RC_OK);
  assert_int_equal(rc_sobol_estimate(yz, 1, n, d, &o, &a, NULL), RC_OK);
  assert_int_equal(rc_sobol_estimate(yz + 1, 1, n, d, &o, &b, NULL), RC_OK);
  assert_memory_equal(&both[0], &a, sizeof a);
  assert_memory_equal(&both[1], &b, sizeof b);
  for (int i = 0; i < d; i++) {
    assert_close(b.in[i].S, a.in[i].S, 1e-9);
    assert_close(b.in[i].ST, a.in[i].ST, 1e-9);
    assert_close(b.in[i].S_lo, a.in[i].S_lo, 1e-9);
    assert_close(b.in[i].ST_hi, a.in[i].ST_hi, 1e-9);
  }
  assert_rel(b.var, 9 * a.var, 1e-9);
  assert_close(b.mean, 1000 + 3 * a.mean, 1e-9);
  free(y);
  free(z);
}

/* the estimator by hand on a design of two tuples and one input */
static void test_by_hand(void **state) {
  (void)state;
  /* blocks A, B, E_1 of N = 2 tuples */
  const double y[6] = {1, 3, 2, 6, 1.5, 4};
  /* centred on the mean 17.5/6 of all rows: S = mean(yB (yE - yA)) / V */
  double c = 17.5 / 6, m = (1 + 3 + 2 + 6) / 4.0;
  double V = ((1 - m) * (1 - m) + (3 - m) * (3 - m) + (2 - m) * (2 - m) + (6 - m) * (6 - m)) / 4;
  double S = ((2 - c) * (1.5 - 1) + (6 - c) * (4 - 3)) / 2 / V;
  double ST = ((1 - 1.5) * (1 - 1.5) + (3 - 4) * (3 - 4)) / 2 / (2 * V);
  const double *ys[1] = {y};
  rc_sobol_opts o = {.seed = 1, .resamples = 0, .threads = 1};
  rc_sobol_result r;
  assert_int_equal(rc_sobol_estimate(ys, 1, 2, 1, &o, &r, NULL), RC_OK);
  assert_close(r.var, V, 1e-14);
  assert_close(r.mean, m, 1e-14);
  assert_close(r.in[0].S, S, 1e-14);
  assert_close(r.in[0].ST, ST, 1e-14);
  assert_true(isnan(r.in[0].S_lo));
}

/* a tuple with an undefined value is left out; a constant metric has no indices */
static void test_undefined(void **state) {
  (void)state;
  double y[5 * 4], k[5 * 4];
  for (int i = 0; i < 20; i++) {
    y[i] = (double)((i * 7) % 5);
    k[i] = 2.5;
  }
  y[1 * 4 + 2] = NAN; /* block B, tuple 2 */
  const double *ys[2] = {y, k};
  rc_sobol_result r[2];
  rc_sobol_opts o = {.seed = 1, .resamples = 50, .threads = 1};
  assert_int_equal(rc_sobol_estimate(ys, 2, 4, 3, &o, r, NULL), RC_OK);
  assert_int_equal(r[0].used, 3);
  assert_int_equal(r[1].used, 4);
  assert_true(r[1].constant);
  assert_true(isnan(r[1].in[0].S) && isnan(r[1].sum_S));
  /* bad shapes */
  rc_diag diag = {""};
  assert_int_equal(rc_sobol_estimate(ys, 1, 4, 0, &o, r, &diag), RC_ERR_RANGE);
  assert_non_null(strstr(diag.msg, "inputs"));
  assert_int_equal(rc_sobol_estimate(ys, 1, 0, 3, &o, r, &diag), RC_ERR_RANGE);
}

/* the bootstrap draws: in [0, n), uniform (chi-square over 16 cells) */
static void test_draws(void **state) {
  (void)state;
  long cell[16] = {0};
  const uint64_t n = 16;
  for (int b = 0; b < 50; b++)
    for (uint64_t k = 0; k < 1000; k++) {
      uint64_t r = rc_sobol_draw(7, b, k, n);
      assert_true(r < n);
      cell[r]++;
    }
  double chi = 0, e = 50000.0 / 16;
  for (int i = 0; i < 16; i++) chi += (cell[i] - e) * (cell[i] - e) / e;
  assert_true(chi < 37.7); /* chi-square(15) at 0.999 */
  assert_true(rc_sobol_draw(7, 0, 0, 1000) != rc_sobol_draw(8, 0, 0, 1000) ||
              rc_sobol_draw(7, 0, 1, 1000) != rc_sobol_draw(8, 0, 1, 1000));
}

/* the design: E_k is A with column k from B; A and B of a scrambled Sobol
 * design of N = 2^m rows put one point in each of N equal intervals of every
 * coordinate (a scrambled net); another seed scrambles differently */
static void test_design(void **state) {
  (void)state;
  const uint64_t n = 1024;
  const int d = 5;
  const rc_plan plans[2] = {RC_PLAN_SALTELLI, RC_PLAN_SALTELLI_MC};
  for (int q = 0; q < 2; q++) {
    rc_sampler p, p2;
    assert_int_equal(rc_sampler_init(&p, plans[q], 11, n * (d + 2), d, NULL), RC_OK);
    assert_int_equal(rc_sampler_init(&p2, plans[q], 12, n * (d + 2), d, NULL), RC_OK);
    unsigned char *seen = calloc(2 * d * n, 1);
    assert_non_null(seen);
    int same = 0;
    for (uint64_t r = 0; r < n; r++) {
      double a[MAXD], b[MAXD], e[MAXD], o[MAXD];
      int blk;
      uint64_t row;
      rc_sampler_point(&p, r, a);
      rc_sampler_point(&p, n + r, b);
      rc_sampler_point(&p2, r, o);
      rc_sampler_saltelli_row(&p, 2 * n + r, &blk, &row);
      assert_int_equal(blk, 2);
      assert_int_equal(row, r);
      same += a[0] == o[0];
      for (int k = 0; k < d; k++) {
        rc_sampler_point(&p, (uint64_t)(2 + k) * n + r, e);
        for (int j = 0; j < d; j++) assert_true(e[j] == (j == k ? b[j] : a[j]));
      }
      for (int j = 0; j < d; j++) {
        assert_true(a[j] > 0 && a[j] < 1 && b[j] > 0 && b[j] < 1);
        seen[(uint64_t)j * n + (uint64_t)(a[j] * (double)n)]++;
        seen[(uint64_t)(d + j) * n + (uint64_t)(b[j] * (double)n)]++;
      }
    }
    assert_true(same < 5);
    if (plans[q] == RC_PLAN_SALTELLI)
      for (uint64_t c = 0; c < 2 * (uint64_t)d * n; c++) assert_int_equal(seen[c], 1);
    free(seen);
  }
  /* N (d + 2) runs, at most 20 inputs */
  rc_sampler p;
  rc_diag diag = {""};
  assert_int_equal(rc_sampler_init(&p, RC_PLAN_SALTELLI, 1, 1001, 3, &diag), RC_ERR_RANGE);
  assert_non_null(strstr(diag.msg, "multiple of 5"));
  assert_int_equal(rc_sampler_init(&p, RC_PLAN_SALTELLI, 1, 23 * 10, 21, &diag), RC_ERR_RANGE);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_closed_forms), cmocka_unit_test(test_ishigami),
      cmocka_unit_test(test_gfunction),    cmocka_unit_test(test_indicator),
      cmocka_unit_test(test_sparse),       cmocka_unit_test(test_sparse_coverage),
      cmocka_unit_test(test_coverage),     cmocka_unit_test(test_threads),
      cmocka_unit_test(test_invariance),   cmocka_unit_test(test_by_hand),
      cmocka_unit_test(test_undefined),    cmocka_unit_test(test_draws),
      cmocka_unit_test(test_design),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

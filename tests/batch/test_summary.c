/* test_summary.c - sweep statistics on a hand-made results database. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "batch/rc_sampler.h"
#include "batch/rc_summary.h"
#include "util/rc_fixture.h"

typedef struct fixture {
  char dir[128];
  char db[256];
  rc_spread_set spread;
} fixture;

/* 20 samples: z = -4.75, -4.25, ... 4.75 mm (two per 1 mm bin), mu_cd alternating;
 * samples 3, 7 and 15 block out, sample 9 fails to sync, the others engage
 * with t_engage = 0.2 + 0.001 i */
#define N_ROWS 20

static int setup(void **state) {
  fixture *f = calloc(1, sizeof *f);
  snprintf(f->dir, sizeof f->dir, "/tmp/rc_test_summary_XXXXXX");
  if (!mkdtemp(f->dir)) return -1;
  snprintf(f->db, sizeof f->db, "%s/s.db", f->dir);
  rc_spread *z = &f->spread.s[0], *mu = &f->spread.s[1];
  *z = (rc_spread){.id = RC_P_z, .kind = RC_DIST_UNIFORM, .lo = -5, .hi = 5};
  snprintf(z->path, sizeof z->path, "scenario.z");
  snprintf(z->text, sizeof z->text, "uniform(-pitch/2, pitch/2)");
  *mu = (rc_spread){.id = RC_P_mu_cd, .kind = RC_DIST_UNIFORM, .lo = 0.03, .hi = 0.04};
  snprintf(mu->path, sizeof mu->path, "clutch_drag.mu_cd");
  snprintf(mu->text, sizeof mu->text, "uniform(0.03, 0.04)");
  f->spread.n = 2;

  rc_run_meta meta = {.version = "t", .build_flags = "", .param_file = "p.yaml", .param_text = "",
                      .params_dump = "", .overrides = "", .seed = 1, .plan = "mc",
                      .n_samples = N_ROWS, .shard_k = 1, .shard_n = 1, .first = 0,
                      .end = N_ROWS, .n_inputs = 2};
  meta.input_key[0] = "scenario.z";
  meta.input_key[1] = "clutch_drag.mu_cd";
  meta.input_dist[0] = meta.input_dist[1] = "";
  meta.input_unit[0] = "mm";
  meta.input_unit[1] = "Pa s";
  rc_store *st = NULL;
  rc_diag diag = {{0}};
  if (rc_store_create(f->db, &meta, &st, &diag) != RC_OK) {
    fprintf(stderr, "%s\n", diag.msg);
    return -1;
  }
  rc_sample_row rows[N_ROWS];
  memset(rows, 0, sizeof rows);
  for (int i = 0; i < N_ROWS; i++) {
    rc_sample_row *r = &rows[i];
    r->index = (uint64_t)i;
    r->input[0] = -4.75 + 0.5 * i;
    r->input[1] = i % 2 ? 0.035 : 0.032;
    r->res.outcome = RC_OUTCOME_ENGAGED;
    r->res.t_engage = 0.2 + 0.001 * i;
    r->res.v_ring = NAN;
    if (i == 3 || i == 7 || i == 15) {
      r->res.outcome = RC_OUTCOME_BLOCKOUT;
      r->res.t_engage = NAN;
    }
    if (i == 9) {
      r->res.outcome = RC_OUTCOME_SYNC_FAIL;
      r->res.t_engage = NAN;
    }
  }
  rc_status s1 = rc_store_append(st, rows, N_ROWS, &diag);
  rc_store_close(st);
  if (s1 != RC_OK) return -1;
  *state = f;
  return 0;
}

static int teardown(void **state) {
  fixture *f = *state;
  char cmd[256];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", f->dir);
  int rc = system(cmd);
  free(f);
  return rc == 0 ? 0 : -1;
}

static rc_summary *summarize(fixture *f) {
  rc_store *st = NULL;
  rc_diag diag = {{0}};
  rc_run_meta meta = {.params_dump = "", .seed = 1, .plan = "mc", .n_samples = N_ROWS,
                      .shard_k = 1, .shard_n = 1, .first = 0, .end = N_ROWS, .n_inputs = 2};
  meta.input_key[0] = "scenario.z";
  meta.input_key[1] = "clutch_drag.mu_cd";
  uint64_t done = 0;
  assert_int_equal(rc_store_resume(f->db, &meta, &st, &done, &diag), RC_OK);
  assert_int_equal(done, N_ROWS);
  const char *sets[] = {"scenario.t_cmd=0.01 s"};
  rc_repro repro = {.exe = "railcal", .param_file = "p.yaml", .sets = sets, .n_sets = 1};
  rc_summary *s = calloc(1, sizeof *s);
  assert_int_equal(rc_summary_build(st, &f->spread, &repro, s, &diag), RC_OK);
  assert_int_equal(rc_summary_store(st, s, &diag), RC_OK);
  rc_store_close(st);
  return s;
}

/* counts, the block-out rate and its Wilson interval */
static void test_counts_and_rate(void **state) {
  fixture *f = *state;
  rc_summary *s = summarize(f);
  assert_int_equal(s->n, 20);
  assert_int_equal(s->count[RC_OUTCOME_ENGAGED], 16);
  assert_int_equal(s->count[RC_OUTCOME_BLOCKOUT], 3);
  assert_int_equal(s->count[RC_OUTCOME_SYNC_FAIL], 1);
  assert_close(s->blockout_rate, 0.15, 1e-15);
  /* Wilson, k = 3, n = 20, z = 1.96: (0.15 + z^2/40 -+ z sqrt(0.15*0.85/20 + z^2/1600))
   * / (1 + z^2/20) = [0.0523687, 0.3604189] */
  assert_close(s->blockout_lo, 0.052368745896216595, 1e-12);
  assert_close(s->blockout_hi, 0.36041886474075696, 1e-12);
  /* the failure rate: 3 block-outs and 1 sync failure of 20, Wilson k = 4, n = 20 */
  assert_int_equal(s->simulated, 20);
  assert_int_equal(s->failures, 4);
  assert_close(s->failure_rate, 0.2, 1e-15);
  assert_close(s->failure_lo, 0.08065766257979806, 1e-12);
  assert_close(s->failure_hi, 0.41601743225189364, 1e-12);
  assert_close(s->rate[RC_OUTCOME_SYNC_FAIL], 0.05, 1e-15);
  assert_close(s->rate[RC_OUTCOME_BLOCKOUT], s->blockout_rate, 0.0);
  /* t_engage over the 16 engaged samples: 0.2 + 0.001 i */
  const rc_describe *t = &s->metric[0];
  assert_int_equal(t->n, 16);
  double sum = 0;
  int idx[] = {0, 1, 2, 4, 5, 6, 8, 10, 11, 12, 13, 14, 16, 17, 18, 19};
  for (int k = 0; k < 16; k++) sum += 0.2 + 0.001 * idx[k];
  assert_close(t->mean, sum / 16, 1e-15);
  assert_close(t->max, 0.219, 1e-15);
  /* v_ring was NaN everywhere */
  assert_int_equal(s->metric[9].n, 0);
  free(s);
}

/* block-out rate by z-bin: samples 3, 7, 15 sit at z = -3.25, -1.25, 2.75 */
static void test_bins_and_worst(void **state) {
  fixture *f = *state;
  rc_summary *s = summarize(f);
  assert_int_equal(s->z_input, 0);
  const rc_bin *b = s->input[0].bin;
  for (int k = 0; k < RC_SUMMARY_BINS; k++) {
    assert_int_equal(b[k].n, 2);
    assert_close(b[k].lo, -5.0 + k, 1e-12);
  }
  assert_int_equal(b[1].blockouts, 1); /* [-4, -3): z = -3.25 */
  assert_int_equal(b[3].blockouts, 1); /* [-2, -1): z = -1.25 */
  assert_int_equal(b[7].blockouts, 1); /* [2, 3): z = 2.75 */
  assert_close(b[1].rate, 0.5, 0.0);
  assert_int_equal(b[0].blockouts, 0);
  /* the failure rate by bin counts the sync failure too (z = -0.25 in [-1, 0)) */
  assert_int_equal(b[4].failures, 1);
  assert_int_equal(b[4].count[RC_OUTCOME_SYNC_FAIL], 1);
  assert_int_equal(b[4].blockouts, 0);
  assert_close(b[4].rate, 0.5, 0.0);
  assert_int_equal(b[1].count[RC_OUTCOME_BLOCKOUT], 1);
  assert_int_equal(b[1].count[RC_OUTCOME_ENGAGED], 1);
  /* where the classes sit in z: the block-outs have ranks 4, 8, 16 of 20, mean
   * percentile (3.5 + 7.5 + 15.5) / 60, z = (p - 1/2) sqrt(36); the sync failure
   * rank 10: (9.5 / 20 - 1/2) sqrt(12) */
  assert_close(s->input[0].pos[RC_OUTCOME_BLOCKOUT].pct, 26.5 / 60, 1e-15);
  assert_close(s->input[0].pos[RC_OUTCOME_BLOCKOUT].z, -0.35, 1e-12);
  assert_close(s->input[0].pos[RC_OUTCOME_SYNC_FAIL].pct, 0.475, 1e-15);
  assert_close(s->input[0].pos[RC_OUTCOME_SYNC_FAIL].z, -0.025 * sqrt(12.0), 1e-12);
  assert_true(isnan(s->input[0].pos[RC_OUTCOME_TIMEOUT].pct));
  /* worst: the first of each failure class (block-out 3, sync failure 9), then
   * the further block-outs, then the longest engagements */
  assert_int_equal(s->n_worst, RC_SUMMARY_WORST);
  assert_int_equal(s->worst[0].index, 3);
  assert_int_equal(s->worst[1].index, 9);
  assert_int_equal(s->worst[2].index, 7);
  assert_int_equal(s->worst[3].index, 15);
  assert_int_equal(s->worst[4].index, 19);
  assert_int_equal(s->worst[5].index, 18);
  /* the reproduction command: file, the sweep's overrides, the sampled inputs
   * with their documented units */
  assert_string_equal(s->worst[0].command,
                      "railcal sim p.yaml --set 'scenario.t_cmd=0.01 s' --set 'scenario.z=-3.25 "
                      "mm' --set 'clutch_drag.mu_cd=0.035000000000000003 Pa s'");
  /* z and t_engage rise together in the engaged samples */
  assert_close(s->input[0].rho, 1.0, 1e-12);
  free(s);
}

/* the one failure set: the six outcomes of a simulated sample that did not engage */
static void test_failure_set(void **state) {
  (void)state;
  int n = 0;
  for (int o = 0; o < RC_OUTCOME_COUNT_; o++) n += rc_outcome_is_failure((rc_outcome)o);
  assert_int_equal(n, 6);
  assert_false(rc_outcome_is_failure(RC_OUTCOME_ENGAGED));
  assert_false(rc_outcome_is_failure(RC_OUTCOME_NEUTRAL));
  assert_false(rc_outcome_is_failure(RC_OUTCOME_NONE));
  assert_true(rc_outcome_is_failure(RC_OUTCOME_SYNC_FAIL));
  assert_true(rc_outcome_is_failure(RC_OUTCOME_NUMERIC));
  assert_false(rc_outcome_is_simulated(RC_OUTCOME_NONE));
}

/* the printed summary and the JSON start with the failure rate */
static void test_failure_first(void **state) {
  fixture *f = *state;
  rc_summary *s = summarize(f);
  char *buf = NULL;
  size_t len = 0;
  FILE *m = open_memstream(&buf, &len);
  rc_summary_print(s, m);
  fclose(m);
  /* 20 % and 5 %: 3 significant digits (docs/batch.md "How rates are printed") */
  assert_true(strncmp(buf, "failure rate    20.0 %", 22) == 0);
  assert_non_null(strstr(buf, "SYNC_FAIL               1  5.00 %"));
  free(buf);
  m = open_memstream(&buf, &len);
  rc_summary_json(s, m);
  fclose(m);
  assert_true(strncmp(buf, "{\"failure_rate\": 0.20000000000000001, ", 38) == 0);
  assert_non_null(strstr(buf, "\"failure_by_outcome\": {\"BLOCKOUT\": {\"count\": 3"));
  free(buf);
  free(s);
}

/* the same 20 samples kept with --keep failures (in three batches): only the 4
 * failures are rows, yet counts, rates, intervals, bins and n / mean / max are
 * the --keep all summary's; quantiles within the bound; the rest marked */
static void test_keep_failures(void **state) {
  fixture *f = *state;
  rc_summary *all = summarize(f);
  char db[300];
  snprintf(db, sizeof db, "%s/fail.db", f->dir);
  rc_run_meta meta = {.version = "t", .build_flags = "", .param_file = "p.yaml", .param_text = "",
                      .params_dump = "", .overrides = "", .seed = 1, .plan = "mc",
                      .n_samples = N_ROWS, .shard_k = 1, .shard_n = 1, .first = 0,
                      .end = N_ROWS, .n_inputs = 2, .keep = RC_KEEP_FAILURES,
                      .bin_lo = {-5, 0.03}, .bin_hi = {5, 0.04}};
  meta.input_key[0] = "scenario.z";
  meta.input_key[1] = "clutch_drag.mu_cd";
  meta.input_dist[0] = meta.input_dist[1] = "";
  meta.input_unit[0] = "mm";
  meta.input_unit[1] = "Pa s";
  rc_store *st = NULL;
  rc_diag diag = {{0}};
  assert_int_equal(rc_store_create(db, &meta, &st, &diag), RC_OK);
  rc_store *src = NULL;
  assert_int_equal(rc_store_open_read(f->db, false, &src, &diag), RC_OK);
  /* the rows of the --keep all database, read back column by column */
  rc_sample_row rows[N_ROWS];
  memset(rows, 0, sizeof rows);
  double *v = NULL;
  size_t n = 0;
  rc_outcome *oc = NULL;
  assert_int_equal(rc_store_read_outcomes(src, &oc, &n, &diag), RC_OK);
  for (size_t i = 0; i < n; i++) {
    rows[i].index = i;
    rows[i].res.outcome = oc[i];
  }
  free(oc);
  const char *cols[] = {"scenario.z", "clutch_drag.mu_cd"};
  for (int j = 0; j < 2; j++) {
    assert_int_equal(rc_store_read_column(src, cols[j], &v, &n, &diag), RC_OK);
    for (size_t i = 0; i < n; i++) rows[i].input[j] = v[i];
    free(v);
  }
  int k = 0;
#define RC_T_READ_(field, unit, text)                                                \
  assert_int_equal(rc_store_read_column(src, rc_metric_names[k], &v, &n, &diag), RC_OK); \
  for (size_t i = 0; i < n; i++) rows[i].res.field = v[i];                           \
  free(v);                                                                           \
  k++;
  RC_RESULT_METRICS(RC_T_READ_)
#undef RC_T_READ_
  rc_store_close(src);
  assert_int_equal(rc_store_append(st, rows, 7, &diag), RC_OK);
  assert_int_equal(rc_store_append(st, rows + 7, 6, &diag), RC_OK);
  assert_int_equal(rc_store_append(st, rows + 13, 7, &diag), RC_OK);
  const char *sets[] = {"scenario.t_cmd=0.01 s"};
  rc_repro repro = {.exe = "railcal", .param_file = "p.yaml", .sets = sets, .n_sets = 1};
  rc_summary *s = calloc(1, sizeof *s);
  assert_int_equal(rc_summary_build(st, &f->spread, &repro, s, &diag), RC_OK);
  uint64_t stored = 0;
  assert_int_equal(rc_store_count(st, &stored, &diag), RC_OK);
  assert_int_equal(stored, N_ROWS);
  rc_store_close(st);

  assert_int_equal(s->keep, RC_KEEP_FAILURES);
  assert_true(s->quantile_rel_err == 1.0 / 256);
  assert_int_equal(s->n, all->n);
  assert_memory_equal(s->count, all->count, sizeof s->count);
  assert_true(s->failure_rate == all->failure_rate && s->failure_lo == all->failure_lo &&
              s->failure_hi == all->failure_hi);
  assert_true(s->blockout_lo == all->blockout_lo && s->blockout_hi == all->blockout_hi);
  for (int j = 0; j < 2; j++)
    for (int b = 0; b < RC_SUMMARY_BINS; b++) {
      const rc_bin *x = &s->input[j].bin[b], *y = &all->input[j].bin[b];
      assert_true(x->lo == y->lo && x->hi == y->hi);
      assert_int_equal(x->n, y->n);
      assert_int_equal(x->failures, y->failures);
      assert_memory_equal(x->count, y->count, sizeof x->count);
      assert_true((isnan(x->ci_lo) && isnan(y->ci_lo)) || x->ci_lo == y->ci_lo);
    }
  const rc_describe *t = &s->metric[0], *ta = &all->metric[0];
  assert_int_equal(t->n, ta->n);
  assert_close(t->mean, ta->mean, 1e-15);
  assert_close(t->sd, ta->sd, 1e-15);
  assert_true(t->max == ta->max);
  /* p50 of 0.2 + 0.001 i lies near 0.2105: within 1/256 of it */
  assert_true(fabs(t->p50 - ta->p50) <= ta->p50 / 256);
  assert_true(fabs(t->p99 - ta->p99) <= ta->p99 / 256);
  /* Spearman needs every row; a failure class's position is the mean of its
   * samples' points u of the plan (mc, seed 1, N 20): samples 3, 7, 15 block out */
  assert_true(isnan(s->input[0].rho));
  rc_sampler smp;
  assert_int_equal(rc_sampler_init(&smp, RC_PLAN_MC, 1, N_ROWS, 2, &diag), RC_OK);
  double u[RC_PLAN_MAX_DIMS], pct[2] = {0, 0};
  const int bo[3] = {3, 7, 15};
  for (int i = 0; i < 3; i++) {
    rc_sampler_point(&smp, (uint64_t)bo[i], u);
    pct[0] += u[0] / 3;
    pct[1] += u[1] / 3;
  }
  for (int j = 0; j < 2; j++) {
    assert_close(s->input[j].pos[RC_OUTCOME_BLOCKOUT].pct, pct[j], 1e-15);
    assert_close(s->input[j].pos[RC_OUTCOME_BLOCKOUT].z, (pct[j] - 0.5) * sqrt(36.0), 1e-14);
  }
  rc_sampler_point(&smp, 9, u);
  assert_close(s->input[1].pos[RC_OUTCOME_SYNC_FAIL].pct, u[1], 1e-15);
  /* the worst samples: the four failures, as --keep all lists them first */
  assert_int_equal(s->n_worst, 4);
  for (int w = 0; w < 4; w++) assert_int_equal(s->worst[w].index, all->worst[w].index);
  /* the outputs say what is approximate */
  char *buf = NULL;
  size_t len = 0;
  FILE *o = open_memstream(&buf, &len);
  rc_summary_print(s, o);
  rc_summary_json(s, o);
  fclose(o);
  assert_non_null(strstr(buf, "\u2248p99"));
  assert_non_null(strstr(buf, "within 0.39 %"));
  assert_non_null(strstr(buf, "rank correlation with t_engage: not available"));
  assert_non_null(strstr(buf, "\"keep\": \"failures\""));
  assert_non_null(strstr(buf, "\"approximate\": true"));
  assert_non_null(strstr(buf, "\"failure_position_approximate\": true, \"worst\""));
  assert_non_null(strstr(buf, "percentiles from each sample's point of the plan"));
  assert_non_null(strstr(buf, "\"quantile_rel_err\": 0.00390625"));
  free(buf);
  /* and --keep all's do not */
  buf = NULL;
  o = open_memstream(&buf, &len);
  rc_summary_print(all, o);
  rc_summary_json(all, o);
  fclose(o);
  assert_null(strstr(buf, "\u2248"));
  assert_null(strstr(buf, "approximate"));
  assert_null(strstr(buf, "keep"));
  free(buf);
  free(s);
  free(all);
}

/* the summary's text whatever the thread count (t_engage's ranks are computed
 * beside the metrics' statistics, the inputs' after them): the same bytes on
 * 1 to 4 threads, and Spearman as by hand */
static void test_threads(void **state) {
  fixture *f = *state;
  rc_store *st = NULL;
  rc_diag diag = {{0}};
  assert_int_equal(rc_store_open_read(f->db, false, &st, &diag), RC_OK);
  rc_repro repro = {.exe = "railcal", .param_file = "p.yaml"};
  rc_summary *s = calloc(1, sizeof *s);
  char *text[4] = {NULL};
  size_t len[4] = {0};
  for (int t = 1; t <= 4; t++) {
    assert_int_equal(rc_summary_build_on(st, &f->spread, &repro, t, s, &diag), RC_OK);
    FILE *out = open_memstream(&text[t - 1], &len[t - 1]);
    assert_non_null(out);
    rc_summary_print(s, out);
    rc_summary_json(s, out);
    fclose(out);
    /* z and t_engage rise together; mu_cd's ranks (ties averaged: 5.5 for the
     * 10 even engaged samples, 13.5 for the 6 odd ones, whose t_engage ranks
     * are 2, 5, 9, 11, 14, 16) against t_engage's 1 .. 16: cov 48, var 240 and
     * 340 */
    assert_close(s->input[0].rho, 1.0, 1e-12);
    assert_close(s->input[1].rho, 48.0 / sqrt(240.0 * 340.0), 1e-12);
    if (t > 1) {
      assert_int_equal(len[t - 1], len[0]);
      assert_memory_equal(text[t - 1], text[0], len[0]);
    }
  }
  rc_store_close(st);
  for (int t = 0; t < 4; t++) free(text[t]);
  free(s);
}

/* a Neyman-allocated sweep of two strata of z by hand ("strata: 2 neyman 4,12"):
 * stratum 0 (z < 0) 4 samples of weight 1/2/4 = 1/8, one BLOCKOUT (z = -4.5)
 * and t_engage 0.1, 0.2, 0.3; stratum 1 (z >= 0) 12 samples z = 0.2 + 0.4 j of
 * weight 1/2/12 = 1/24, six BLOCKOUT (j >= 6) and t_engage 0.5 (j < 6).
 *  - failure rate 1/2 (1/4 + 6/12) = 0.375 (plain 7/16), BLOCKOUT the same;
 *  - t_engage: mean (1/8 0.6 + 6/24 0.5)/(5/8) = 0.32 (plain 0.4), sum w (x -
 *    0.32)^2 = 0.016 over 5/8, n_eff = (5/8)^2/(3/64 + 6/576) = 75/11, sd =
 *    sqrt(0.0256 * (75/11)/(64/11)) = sqrt(0.03); midpoints 1/16, 3/16, 5/16,
 *    19/48 .. 29/48 over 5/8: positions 0.1, 0.3, 0.5, 19/30 .. 29/30, so p50 =
 *    0.3 (the weighted median: 0.1, 0.2, 0.3 hold 0.2 of the mass each), p90 =
 *    0.5, p5 = 0.1 (below the first position; the plain p50 is 0.5);
 *  - mu_cd bin 0 holds z = -4.5 (fail), -3.5 and j = 0, 1, 6 (j = 6 fails):
 *    rate (1/8 + 1/24)/(2/8 + 3/24) = 4/9 (plain 2/5), Kish n_eff 54/14;
 *  - BLOCKOUT in z: weighted percentiles 1/16 (z = -4.5) and 1/2 + (j + 1/2)/24,
 *    mean (1/128 + 5.25/24)/(3/8) = 0.6041666..., k_eff = (3/8)^2/(1/64 + 6/576)
 *    = 5.4, z = (mean - 1/2) sqrt(12 * 5.4) */
static void test_weighted_by_hand(void **state) {
  fixture *f = *state;
  char db[300];
  snprintf(db, sizeof db, "%s/strat.db", f->dir);
  rc_run_meta meta = {.version = "t", .build_flags = "", .param_file = "p.yaml", .param_text = "",
                      .params_dump = "x: 1\nstrata: 2 neyman 4,12\n", .overrides = "",
                      .seed = 1, .plan = "stratified", .n_samples = 16, .shard_k = 1,
                      .shard_n = 1, .first = 0, .end = 16, .n_inputs = 2};
  meta.input_key[0] = "scenario.z";
  meta.input_key[1] = "clutch_drag.mu_cd";
  meta.input_dist[0] = meta.input_dist[1] = "";
  meta.input_unit[0] = "mm";
  meta.input_unit[1] = "Pa s";
  rc_store *st = NULL;
  rc_diag diag = {{0}};
  assert_int_equal(rc_store_create(db, &meta, &st, &diag), RC_OK);
  rc_sample_row rows[16];
  memset(rows, 0, sizeof rows);
  for (int i = 0; i < 16; i++) {
    rc_sample_row *r = &rows[i];
    const int j = i - 4;
    r->index = (uint64_t)i;
    r->input[0] = i < 4 ? -4.5 + i : 0.2 + 0.4 * j;
    r->input[1] = i < 2 || j == 0 || j == 1 || j == 6 ? 0.0305 : 0.0395;
    r->res.outcome = RC_OUTCOME_ENGAGED;
    r->res.t_engage = i < 4 ? 0.1 * i : 0.5;
    r->res.v_ring = NAN;
    if (i == 0 || j >= 6) {
      r->res.outcome = RC_OUTCOME_BLOCKOUT;
      r->res.t_engage = NAN;
    }
  }
  assert_int_equal(rc_store_append(st, rows, 16, &diag), RC_OK);
  rc_repro repro = {.exe = "railcal", .param_file = "p.yaml"};
  rc_summary *s = calloc(1, sizeof *s);
  assert_int_equal(rc_summary_build(st, &f->spread, &repro, s, &diag), RC_OK);
  assert_true(s->stratified && s->weighted && s->strata.neyman);
  assert_close(s->strata.failure.p, 0.375, 1e-15);
  assert_close(s->strata.outcome[RC_OUTCOME_BLOCKOUT].p, 0.375, 1e-15);
  assert_close(s->failure_rate, 7.0 / 16, 1e-15);
  const rc_describe *te = &s->metric[0];
  assert_int_equal(te->n, 9);
  assert_close(te->mean, 0.32, 1e-15);
  assert_close(te->sd, sqrt(0.03), 1e-14);
  assert_close(te->p50, 0.3, 1e-14);
  assert_close(te->p90, 0.5, 1e-15);
  assert_close(te->p5, 0.1, 0.0);
  const rc_bin *b0 = &s->input[1].bin[0];
  assert_int_equal(b0->n, 5);
  assert_int_equal(b0->failures, 2);
  assert_close(b0->rate, 4.0 / 9, 1e-15);
  double lo, hi;
  rc_wilson_share(4.0 / 9, 54.0 / 14, 1.959963984540054, &lo, &hi);
  assert_close(b0->ci_lo, lo, 1e-12);
  assert_close(b0->ci_hi, hi, 1e-12);
  const double mean = (1.0 / 128 + 5.25 / 24) / 0.375;
  assert_close(s->input[0].pos[RC_OUTCOME_BLOCKOUT].pct, mean, 1e-14);
  assert_close(s->input[0].pos[RC_OUTCOME_BLOCKOUT].z, (mean - 0.5) * sqrt(12 * 5.4), 1e-12);
  /* what the outputs say: weighted, the stratified per-outcome rate with the
   * plain beside it */
  char *buf = NULL;
  size_t len = 0;
  FILE *m = open_memstream(&buf, &len);
  rc_summary_json(s, m);
  fclose(m);
  assert_non_null(strstr(buf, "\"weighted\": true"));
  assert_non_null(strstr(buf, "\"failure_by_outcome\": {\"BLOCKOUT\": {\"count\": 7, \"rate\": 0.375, "));
  assert_non_null(strstr(buf, "\"rate_plain\": 0.4375"));
  free(buf);
  m = open_memstream(&buf, &len);
  rc_summary_print(s, m);
  fclose(m);
  assert_non_null(strstr(buf, "(weighted by the strata: each sample"));
  assert_non_null(strstr(buf, "failure rate by clutch_drag.mu_cd (rates weighted by the strata"));
  assert_non_null(strstr(buf, "Mann-Whitney, weighted by the strata"));
  assert_non_null(strstr(buf, "  BLOCKOUT                7  37.5 %"));
  free(buf);
  /* the summary table says so */
  assert_int_equal(rc_summary_store(st, s, &diag), RC_OK);
  rc_store_close(st);
  /* an interrupted sweep whose stratum 1 has no sample yet: no weights, the
   * plain statistics (mean of 0.1, 0.2, 0.3), and JSON says weighted: false */
  snprintf(db, sizeof db, "%s/strat_part.db", f->dir);
  meta.end = 4;
  assert_int_equal(rc_store_create(db, &meta, &st, &diag), RC_OK);
  assert_int_equal(rc_store_append(st, rows, 4, &diag), RC_OK);
  assert_int_equal(rc_summary_build(st, &f->spread, &repro, s, &diag), RC_OK);
  rc_store_close(st);
  assert_true(s->stratified && !s->strata.complete && !s->weighted);
  assert_close(s->metric[0].mean, 0.2, 1e-15);
  m = open_memstream(&buf, &len);
  rc_summary_json(s, m);
  fclose(m);
  assert_non_null(strstr(buf, "\"weighted\": false"));
  free(buf);
  free(s);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_counts_and_rate, setup, teardown),
      cmocka_unit_test_setup_teardown(test_bins_and_worst, setup, teardown),
      cmocka_unit_test_setup_teardown(test_failure_first, setup, teardown),
      cmocka_unit_test_setup_teardown(test_keep_failures, setup, teardown),
      cmocka_unit_test(test_failure_set),
      cmocka_unit_test_setup_teardown(test_weighted_by_hand, setup, teardown),
      cmocka_unit_test_setup_teardown(test_threads, setup, teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

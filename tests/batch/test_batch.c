/* test_batch.c - the sweep engine on one process: rows identical whatever the
 * thread count, shard or resume point (compared as exact CSV exports), the pure
 * per-sample function, the map over samples and over job lists. */
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "batch/rc_batch.h"
#include "util/rc_fixture.h"

#define RC_SWEEP_FIXTURE_DIR "/tmp/rc_test_batch_XXXXXX"
#include "util/rc_sweep_fixture.h"

/* the batches and the ring of sweep() (37 rows, the default ring) */
static size_t g_batch = 37;
static int g_ring = 0;
static rc_engine g_engine = RC_ENGINE_LANES;

/* run a sweep (or shard, or part of one) into dir/name */
static rc_batch_report sweep(fixture *f, const char *name, rc_plan plan, uint64_t n, int threads,
                             int k, int K, bool resume, uint64_t stop_after) {
  char path[512];
  snprintf(path, sizeof path, "%s/%s", f->dir, name);
  rc_batch_config cfg = {
      .set = f->set, .spread = f->spread, .plan = plan, .seed = 11, .n = n,
      .shard_k = k, .shard_n = K, .threads = threads, .batch_size = g_batch,
      .ring = g_ring, .engine = g_engine, .out_path = path, .resume = resume,
  };
  cfg.meta = (rc_run_meta){.version = "test", .build_flags = "", .param_file = RC_SWEEP,
                           .param_text = "", .params_dump = "dump", .overrides = "",
                           .n_inputs = f->spread->n};
  for (int j = 0; j < f->spread->n; j++) {
    cfg.meta.input_key[j] = f->spread->s[j].path;
    cfg.meta.input_dist[j] = f->spread->s[j].text;
    cfg.meta.input_unit[j] = rc_param_infos[f->spread->s[j].id].unit;
  }
  rc_store *store = NULL;
  rc_batch_report rep;
  rc_diag diag = {{0}};
  rc_status st = rc_batch_run_part(&cfg, stop_after, &store, &rep, &diag);
  if (st != RC_OK) print_error("%s: %s\n", name, diag.msg);
  assert_int_equal(st, RC_OK);
  rc_store_close(store);
  return rep;
}

/* the exact CSV export of a database (malloc'ed text) */
static char *export_text(fixture *f, const char *name, bool header) {
  char path[512];
  snprintf(path, sizeof path, "%s/%s", f->dir, name);
  char *buf = NULL;
  size_t len = 0;
  FILE *out = open_memstream(&buf, &len);
  rc_diag diag = {{0}};
  assert_int_equal(rc_store_export_csv(path, "samples", header, out, &diag), RC_OK);
  fclose(out);
  return buf;
}

/* 1, 2 and 7 threads give byte-identical rows, for every plan */
static void test_thread_count_invariance(void **state) {
  fixture *f = *state;
  const rc_plan plans[] = {RC_PLAN_MC, RC_PLAN_LHS, RC_PLAN_SOBOL};
  for (int p = 0; p < 3; p++) {
    char a[64], b[64], c[64];
    snprintf(a, sizeof a, "t1_%d.db", p);
    snprintf(b, sizeof b, "t2_%d.db", p);
    snprintf(c, sizeof c, "t7_%d.db", p);
    rc_batch_report r = sweep(f, a, plans[p], 150, 1, 1, 1, false, 0);
    assert_int_equal(r.done, 150);
    sweep(f, b, plans[p], 150, 2, 1, 1, false, 0);
    sweep(f, c, plans[p], 150, 7, 1, 1, false, 0);
    char *ea = export_text(f, a, true), *eb = export_text(f, b, true), *ec = export_text(f, c, true);
    assert_string_equal(ea, eb);
    assert_string_equal(ea, ec);
    /* 150 rows plus the header */
    int lines = 0;
    for (char *q = ea; *q; q++) lines += *q == '\n';
    assert_int_equal(lines, 151);
    free(ea);
    free(eb);
    free(ec);
  }
}

/* three shards concatenated equal the one-process sweep */
static void test_shards(void **state) {
  fixture *f = *state;
  sweep(f, "all.db", RC_PLAN_LHS, 100, 2, 1, 1, false, 0);
  rc_batch_report r1 = sweep(f, "s1.db", RC_PLAN_LHS, 100, 2, 1, 3, false, 0);
  rc_batch_report r2 = sweep(f, "s2.db", RC_PLAN_LHS, 100, 1, 2, 3, false, 0);
  rc_batch_report r3 = sweep(f, "s3.db", RC_PLAN_LHS, 100, 2, 3, 3, false, 0);
  assert_int_equal(r1.first, 0);
  assert_int_equal(r1.end, 33);
  assert_int_equal(r2.first, 33);
  assert_int_equal(r2.end, 66);
  assert_int_equal(r3.first, 66);
  assert_int_equal(r3.end, 100);
  char *all = export_text(f, "all.db", true);
  char *s1 = export_text(f, "s1.db", true), *s2 = export_text(f, "s2.db", false),
       *s3 = export_text(f, "s3.db", false);
  size_t n = strlen(s1) + strlen(s2) + strlen(s3) + 1;
  char *cat = malloc(n);
  snprintf(cat, n, "%s%s%s", s1, s2, s3);
  assert_string_equal(cat, all);
  free(all);
  free(s1);
  free(s2);
  free(s3);
  free(cat);
}

/* a sweep stopped part way and resumed equals the uninterrupted one */
static void test_resume(void **state) {
  fixture *f = *state;
  sweep(f, "full.db", RC_PLAN_MC, 120, 2, 1, 1, false, 0);
  rc_batch_report a = sweep(f, "part.db", RC_PLAN_MC, 120, 2, 1, 1, false, 40);
  assert_true(a.interrupted);
  assert_int_equal(a.done, 74); /* two batches of 37 */
  rc_batch_report b = sweep(f, "part.db", RC_PLAN_MC, 120, 1, 1, 1, true, 0);
  assert_int_equal(b.done_before, 74);
  assert_int_equal(b.done, 120);
  assert_false(b.interrupted);
  char *full = export_text(f, "full.db", true), *part = export_text(f, "part.db", true);
  assert_string_equal(full, part);
  free(full);
  free(part);
}

/* a ring of two batches of 3 rows under 3 threads of 32 lanes: the threads'
 * lanes drain and wait for the writer again and again (their jobs run far
 * ahead of the oldest uncommitted batch), on both engines; the rows equal the
 * one-thread sweep's, and a sweep stopped part way commits whole batches and
 * resumes to the same rows */
static void test_small_ring(void **state) {
  fixture *f = *state;
  sweep(f, "one.db", RC_PLAN_MC, 130, 1, 1, 1, false, 0);
  g_batch = 3, g_ring = 2;
  sweep(f, "ring.db", RC_PLAN_MC, 130, 3, 1, 1, false, 0);
  rc_batch_report a = sweep(f, "cut.db", RC_PLAN_MC, 130, 3, 1, 1, false, 50);
  assert_true(a.interrupted);
  assert_int_equal(a.done, 51); /* the batch that starts at 51 is not begun */
  rc_batch_report b = sweep(f, "cut.db", RC_PLAN_MC, 130, 2, 1, 1, true, 0);
  assert_int_equal(b.done, 130);
  g_engine = RC_ENGINE_SCALAR;
  sweep(f, "scalar.db", RC_PLAN_MC, 130, 3, 1, 1, false, 0);
  g_batch = 37, g_ring = 0, g_engine = RC_ENGINE_LANES;
  char *sc = export_text(f, "scalar.db", true);
  char *one = export_text(f, "one.db", true), *ring = export_text(f, "ring.db", true),
       *cut = export_text(f, "cut.db", true);
  assert_string_equal(one, ring);
  assert_string_equal(one, cut);
  assert_string_equal(one, sc);
  free(sc);
  free(one);
  free(ring);
  free(cut);
}

/* sample i is a pure function of (seed, plan, N, i): any order, any worker */
static void test_sample_is_pure(void **state) {
  fixture *f = *state;
  rc_batch_ctx ctx;
  rc_diag diag = {{0}};
  assert_int_equal(rc_batch_ctx_init(&ctx, f->set, f->spread, RC_PLAN_MC, 5, 1000, &diag),
                   RC_OK);
  rc_worker *w1 = rc_worker_new(&ctx), *w2 = rc_worker_new(&ctx);
  rc_sample_row a, b, c;
  memset(&a, 0, sizeof a);
  memset(&b, 0, sizeof b);
  memset(&c, 0, sizeof c);
  rc_batch_sample(&ctx, w1, 17, &a);
  rc_batch_sample(&ctx, w1, 900, &c); /* a dirty worker */
  rc_batch_sample(&ctx, w1, 17, &b);
  assert_memory_equal(&a, &b, sizeof a);
  rc_batch_sample(&ctx, w2, 17, &b);
  assert_memory_equal(&a, &b, sizeof a);
  /* z is the first input and lies in one pitch */
  assert_string_equal(f->spread->s[0].path, "scenario.z");
  assert_true(a.input[0] >= -5.0 && a.input[0] < 5.0);
  assert_true(a.input[0] != c.input[0]);
  rc_worker_free(w1);
  rc_worker_free(w2);
}

/* a spread file in the fixture's directory, loaded as rc_batch_run would */
static void load_spread(fixture *f, const char *name, const char *text, rc_param_set *set,
                        rc_spread_set *spread) {
  char path[512];
  snprintf(path, sizeof path, "%s/%s", f->dir, name);
  FILE *out = fopen(path, "w");
  assert_non_null(out);
  fputs(text, out);
  fclose(out);
  rc_diag diag = {{0}};
  rc_status st = rc_params_load(path, NULL, 0, set, &diag);
  if (st == RC_OK) st = rc_spread_load(path, NULL, 0, set, spread, &diag);
  if (st != RC_OK) print_error("%s: %s\n", path, diag.msg);
  assert_int_equal(st, RC_OK);
}

/* sensor noise: with the only spread key one that the liu_simplified drag never
 * reads (clutch_drag.r_e), the samples of a sweep differ through their noise
 * stream (seed, sample) alone: pairwise different with sigma_x = 20 um, all
 * the same with sigma_x = 0 */
static void check_noise_samples(fixture *f, const char *sigma, bool differ) {
  char text[1024];
  snprintf(text, sizeof text,
           "base: " RC_SOURCE_DIR "/params/scenarios/downshift_3_2_supervisor.yaml\n"
           "controller: {sigma_x: %s}\n"
           "spread:\n  scenario.z: none\n  clutch_drag.r_e: uniform(0.1, 0.106)\n",
           sigma);
  rc_param_set *set = calloc(1, sizeof *set);
  rc_spread_set *spread = calloc(1, sizeof *spread);
  assert_non_null(set);
  assert_non_null(spread);
  load_spread(f, "noise.yaml", text, set, spread);
  assert_int_equal(spread->n, 1);
  rc_batch_ctx ctx;
  rc_diag diag = {{0}};
  assert_int_equal(rc_batch_ctx_init(&ctx, set, spread, RC_PLAN_MC, 5, 8, &diag), RC_OK);
  rc_worker *w = rc_worker_new(&ctx);
  enum { N = 6 };
  rc_sample_row row[N];
  for (int i = 0; i < N; i++) {
    memset(&row[i], 0, sizeof row[i]);
    rc_batch_sample(&ctx, w, (uint64_t)i, &row[i]);
    assert_int_equal(row[i].res.outcome, RC_OUTCOME_ENGAGED);
  }
  for (int i = 0; i < N; i++) {
    for (int j = i + 1; j < N; j++) {
      assert_true(row[i].input[0] != row[j].input[0]);
      if (differ) {
        assert_true(row[i].res.t_engage != row[j].res.t_engage);
        assert_true(row[i].res.v_ring != row[j].res.v_ring);
      } else {
        assert_true(row[i].res.t_engage == row[j].res.t_engage);
      }
    }
  }
  rc_worker_free(w);
  free(set);
  free(spread);
}

static void test_noise_samples_differ(void **state) {
  check_noise_samples(*state, "2.0e-5", true);
  check_noise_samples(*state, "0", false);
}

/* two spread keys that cross (x_ring past x_ring_free) in some samples: those
 * are not simulated (no step run) and carry no engagement time; every other
 * sample is run */
static void test_invalid_samples(void **state) {
  fixture *f = *state;
  rc_param_set *set = calloc(1, sizeof *set);
  rc_spread_set *spread = calloc(1, sizeof *spread);
  assert_non_null(set);
  assert_non_null(spread);
  load_spread(f, "cross.yaml",
              "base: " RC_SOURCE_DIR "/params/scenarios/downshift_3_2_supervisor.yaml\n"
              "spread:\n  scenario.z: none\n"
              "  synchronizer.x_ring: uniform(2.5 mm, 3.4 mm)\n"
              "  synchronizer.x_ring_free: uniform(2.6 mm, 3.5 mm)\n",
              set, spread);
  assert_int_equal(spread->n, 2);
  assert_string_equal(spread->s[0].path, "synchronizer.x_ring");
  rc_batch_ctx ctx;
  rc_diag diag = {{0}};
  assert_int_equal(rc_batch_ctx_init(&ctx, set, spread, RC_PLAN_MC, 3, 40, &diag), RC_OK);
  rc_worker *w = rc_worker_new(&ctx);
  int n_bad = 0, n_ok = 0;
  for (uint64_t i = 0; i < 40; i++) {
    rc_sample_row row;
    memset(&row, 0, sizeof row);
    rc_batch_sample(&ctx, w, i, &row);
    /* inputs in the documented unit, mm */
    bool crossed = row.input[0] >= row.input[1];
    const char *name = rc_outcome_name(row.res.outcome);
    if (crossed) {
      n_bad++;
      /* SPEC 8: INVALID, not simulated */
      assert_string_equal(name, "INVALID");
      assert_int_equal(row.res.outcome, RC_OUTCOME_INVALID);
      assert_int_equal(row.res.steps, 0);
      /* no metric at all: a 0 (F_peak 0 N) would count in the statistics */
#define T_NAN_(field, unit, text) assert_true(isnan(row.res.field));
      RC_RESULT_METRICS(T_NAN_)
#undef T_NAN_
    } else {
      n_ok++;
      assert_true(row.res.steps > 0);
      assert_string_equal(name, "ENGAGED");
    }
  }
  /* P(x_ring >= x_ring_free) = (0.8^2/2)/0.9^2 = 0.395: about 16 of 40 */
  assert_true(n_bad >= 5 && n_ok >= 5);
  rc_worker_free(w);
  free(set);
  free(spread);
}

/* a nominal that did not pass the full check (a key outside the spreads out of
 * range, as a caller that fills a set by hand may hand over): each sample of
 * two spreads is checked in full, so every one is INVALID, not simulated */
static void test_invalid_nominal(void **state) {
  fixture *f = *state;
  rc_param_set *set = calloc(1, sizeof *set);
  rc_spread_set *spread = calloc(1, sizeof *spread);
  assert_non_null(set);
  assert_non_null(spread);
  load_spread(f, "nominal.yaml",
              "base: " RC_SOURCE_DIR "/params/scenarios/downshift_3_2_supervisor.yaml\n"
              "spread:\n  clutch_drag.mu_cd: ±20%\n  clutch_drag.h_cd: ±10%\n",
              set, spread);
  assert_int_equal(spread->n, 3); /* z, mu_cd, h_cd */
  set->p.mu_solid = -0.5;         /* below its range [0, ...] */
  rc_diag diag = {{0}};
  assert_int_equal(rc_params_validate(set, &diag), RC_ERR_RANGE);
  rc_batch_ctx ctx;
  assert_int_equal(rc_batch_ctx_init(&ctx, set, spread, RC_PLAN_MC, 3, 8, &diag), RC_OK);
  rc_worker *w = rc_worker_new(&ctx);
  assert_non_null(w);
  for (uint64_t i = 0; i < 8; i++) {
    rc_sample_row row;
    memset(&row, 0, sizeof row);
    rc_batch_sample(&ctx, w, i, &row);
    assert_int_equal(row.res.outcome, RC_OUTCOME_INVALID);
    assert_int_equal(row.res.steps, 0);
  }
  rc_worker_free(w);
  free(set);
  free(spread);
}

/* the one map: every sample's row equals rc_batch_sample's alone, at its index,
 * with 1 and 3 threads, from a first sample other than 0 */
typedef struct rc_rows {
  rc_sample_row row[40];
  int calls[40];
} rc_rows;

static void keep(void *user, uint64_t j, const rc_sample_row *row) {
  rc_rows *r = user;
  r->row[j] = *row;
#pragma omp atomic
  r->calls[j]++;
}

static void test_map(void **state) {
  fixture *f = *state;
  rc_batch_ctx ctx;
  rc_diag diag = {{0}};
  assert_int_equal(rc_batch_ctx_init(&ctx, f->set, f->spread, RC_PLAN_MC, 11, 100, &diag), RC_OK);
  rc_worker *w[3];
  for (int t = 0; t < 3; t++) assert_non_null(w[t] = rc_worker_new(&ctx));
  rc_rows *r1 = calloc(1, sizeof *r1), *r3 = calloc(1, sizeof *r3);
  assert_non_null(r1);
  assert_non_null(r3);
  rc_batch_map(&ctx, w, 1, 50, 40, keep, r1);
  rc_batch_map(&ctx, w, 3, 50, 40, keep, r3);
  for (int j = 0; j < 40; j++) {
    assert_int_equal(r1->calls[j], 1);
    assert_int_equal(r3->calls[j], 1);
    rc_sample_row alone;
    rc_batch_sample(&ctx, w[0], 50 + (uint64_t)j, &alone);
    assert_int_equal(r1->row[j].index, 50 + (uint64_t)j);
    assert_int_equal(r3->row[j].index, 50 + (uint64_t)j);
    assert_int_equal(r3->row[j].res.outcome, alone.res.outcome);
    assert_memory_equal(&r1->row[j].res, &alone.res, sizeof alone.res);
    assert_memory_equal(&r3->row[j].res, &alone.res, sizeof alone.res);
    assert_memory_equal(r3->row[j].input, alone.input, sizeof(double) * (size_t)f->spread->n);
  }
  free(r1);
  free(r3);
  for (int t = 0; t < 3; t++) rc_worker_free(w[t]);
}

/* a job list (rc_batch_eval) whose job j is the plan's sample j: every row is
 * rc_batch_sample's, on the lane engine with 1 and 3 threads and on the scalar
 * engine, from a first job other than 0; each job reported once */
typedef struct rc_sample_jobs {
  const rc_batch_ctx *ctx;
} rc_sample_jobs;

static bool sample_job(void *user, uint64_t j, rc_params *p, uint64_t *sample,
                       rc_sample_row *row) {
  const rc_batch_ctx *ctx = ((rc_sample_jobs *)user)->ctx;
  double u[RC_PLAN_MAX_DIMS];
  rc_sampler_point(&ctx->sampler, j, u);
  for (int k = 0; k < ctx->spread->n; k++) {
    row->input[k] = rc_spread_quantile(&ctx->spread->s[k], u[k]);
    rc_spread_apply(&ctx->spread->s[k], p, row->input[k]);
  }
  assert_true(*sample == j); /* preset to the job's index */
  return true;
}

static void test_eval(void **state) {
  fixture *f = *state;
  rc_batch_ctx ctx;
  rc_diag diag = {{0}};
  assert_int_equal(rc_batch_ctx_init(&ctx, f->set, f->spread, RC_PLAN_LHS, 11, 100, &diag),
                   RC_OK);
  rc_worker *w[3];
  for (int t = 0; t < 3; t++) assert_non_null(w[t] = rc_worker_new(&ctx));
  rc_sample_jobs jobs = {&ctx};
  rc_rows *got = calloc(1, sizeof *got);
  assert_non_null(got);
  const rc_engine engines[] = {RC_ENGINE_LANES, RC_ENGINE_LANES, RC_ENGINE_SCALAR};
  const int threads[] = {1, 3, 2};
  int engaged = 0;
  for (int k = 0; k < 3; k++) {
    memset(got, 0, sizeof *got);
    ctx.engine = engines[k];
    rc_batch_eval(&ctx, w, threads[k], 50, 40, sample_job, &jobs, keep, got);
    for (int j = 0; j < 40; j++) {
      assert_int_equal(got->calls[j], 1);
      rc_sample_row alone;
      rc_batch_sample(&ctx, w[0], 50 + (uint64_t)j, &alone);
      assert_int_equal(got->row[j].index, 50 + (uint64_t)j);
      assert_int_equal(got->row[j].res.outcome, alone.res.outcome);
      assert_memory_equal(got->row[j].input, alone.input, sizeof(double) * (size_t)f->spread->n);
      assert_memory_equal(&got->row[j].res, &alone.res, sizeof alone.res);
      engaged += alone.res.outcome == RC_OUTCOME_ENGAGED;
    }
  }
  assert_true(engaged > 0);
  free(got);
  for (int t = 0; t < 3; t++) rc_worker_free(w[t]);
}

/* the engines: lanes (any W, 1 to 3 threads) give the scalar engine's rows, bit
 * for bit, on both shipped sweeps; every sample reported once */
#define RC_ENGINE_N 300
typedef struct rc_erows {
  rc_sample_row row[RC_ENGINE_N];
  int calls[RC_ENGINE_N];
} rc_erows;

static void ekeep(void *user, uint64_t j, const rc_sample_row *row) {
  rc_erows *r = user;
  r->row[j] = *row;
#pragma omp atomic
  r->calls[j]++;
}

static void check_engines(const char *file, int n_inputs_min) {
  rc_param_set *set = calloc(1, sizeof *set);
  rc_spread_set *spread = calloc(1, sizeof *spread);
  rc_diag diag = {{0}};
  assert_non_null(set);
  assert_non_null(spread);
  assert_int_equal(rc_params_load(file, NULL, 0, set, &diag), RC_OK);
  assert_int_equal(rc_spread_load(file, NULL, 0, set, spread, &diag), RC_OK);
  assert_true(spread->n >= n_inputs_min);
  rc_batch_ctx ctx;
  assert_int_equal(rc_batch_ctx_init(&ctx, set, spread, set->p.plan, 3, 4000, &diag), RC_OK);
  assert_int_equal(ctx.engine, RC_ENGINE_LANES); /* the default */
  rc_worker *w[3];
  for (int t = 0; t < 3; t++) assert_non_null(w[t] = rc_worker_new(&ctx));
  rc_erows *ref = calloc(1, sizeof *ref), *got = calloc(1, sizeof *got);
  assert_non_null(ref);
  assert_non_null(got);
  ctx.engine = RC_ENGINE_SCALAR;
  rc_batch_map(&ctx, w, 1, 1000, RC_ENGINE_N, ekeep, ref);
  const int lanes[] = {1, 3, 4, 8}, threads[] = {1, 2, 3, 2};
  ctx.engine = RC_ENGINE_LANES;
  for (int k = 0; k < 4; k++) {
    memset(got, 0, sizeof *got);
    ctx.lanes = lanes[k];
    rc_batch_map(&ctx, w, threads[k], 1000, RC_ENGINE_N, ekeep, got);
    for (int j = 0; j < RC_ENGINE_N; j++) {
      assert_int_equal(got->calls[j], 1);
      assert_int_equal(got->row[j].index, 1000 + (uint64_t)j);
      assert_int_equal(got->row[j].res.outcome, ref->row[j].res.outcome);
      assert_memory_equal(&got->row[j].res, &ref->row[j].res, sizeof ref->row[j].res);
      assert_memory_equal(got->row[j].input, ref->row[j].input,
                          sizeof(double) * (size_t)spread->n);
    }
  }
  free(ref);
  free(got);
  for (int t = 0; t < 3; t++) rc_worker_free(w[t]);
  free(spread);
  free(set);
}

static void test_engines_equal(void **state) {
  (void)state;
  check_engines(RC_SWEEP, 2);
  check_engines(RC_SOURCE_DIR "/params/scenarios/upshift_2_3_sweep.yaml", 2);
}

/* ---- --keep failures ---- */

/* a --keep failures sweep into dir/name (threads, batch size, stop after) */
static void keep_sweep(fixture *f, const char *name, int threads, size_t batch, bool resume,
                       uint64_t stop_after) {
  char path[512];
  snprintf(path, sizeof path, "%s/%s", f->dir, name);
  rc_batch_config cfg = {
      .set = f->set, .spread = f->spread, .plan = RC_PLAN_LHS, .seed = 3, .n = 160,
      .shard_k = 1, .shard_n = 1, .threads = threads, .batch_size = batch,
      .out_path = path, .resume = resume, .keep = RC_KEEP_FAILURES,
  };
  cfg.meta = (rc_run_meta){.version = "test", .build_flags = "", .param_file = RC_SWEEP,
                           .param_text = "", .params_dump = "dump", .overrides = "",
                           .n_inputs = f->spread->n};
  for (int j = 0; j < f->spread->n; j++) {
    cfg.meta.input_key[j] = f->spread->s[j].path;
    cfg.meta.input_dist[j] = f->spread->s[j].text;
    cfg.meta.input_unit[j] = rc_param_infos[f->spread->s[j].id].unit;
  }
  rc_store *store = NULL;
  rc_batch_report rep;
  rc_diag diag = {{0}};
  rc_status st = rc_batch_run_part(&cfg, stop_after, &store, &rep, &diag);
  if (st != RC_OK) print_error("%s: %s\n", name, diag.msg);
  assert_int_equal(st, RC_OK);
  assert_int_equal(rc_store_keep(store), RC_KEEP_FAILURES);
  rc_store_close(store);
}

/* the tally of dir/name (a copy, free it) */
static rc_tally *keep_tally(fixture *f, const char *name) {
  char path[512];
  snprintf(path, sizeof path, "%s/%s", f->dir, name);
  rc_store *s = NULL;
  rc_diag diag = {{0}};
  assert_int_equal(rc_store_open_read(path, false, &s, &diag), RC_OK);
  const rc_tally *t = NULL;
  assert_int_equal(rc_store_tally(s, &t, &diag), RC_OK);
  rc_tally *c = rc_tally_new(t->n_inputs, t->lo, t->hi);
  rc_tally_copy(c, t);
  rc_store_close(s);
  return c;
}

/* one thread or two, one batch size or another, stopped and resumed: the same
 * tally, bit for bit, and the same stored rows */
static void test_keep_invariance(void **state) {
  fixture *f = *state;
  keep_sweep(f, "k1.db", 1, 160, false, 0);
  keep_sweep(f, "k2.db", 2, 37, false, 60);
  keep_sweep(f, "k2.db", 2, 50, true, 0);
  rc_tally *a = keep_tally(f, "k1.db"), *b = keep_tally(f, "k2.db");
  assert_memory_equal(a, b, sizeof *a);
  long total = 0;
  for (int o = 0; o < RC_OUTCOME_COUNT_; o++) total += (long)a->outcome[o];
  assert_int_equal(total, 160);
  assert_int_equal(a->metric[0].n, a->outcome[RC_OUTCOME_ENGAGED]);
  rc_tally_free(a);
  rc_tally_free(b);
  char *x = export_text(f, "k1.db", true), *y = export_text(f, "k2.db", true);
  assert_string_equal(x, y);
  free(x);
  free(y);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_thread_count_invariance, setup, teardown),
      cmocka_unit_test_setup_teardown(test_shards, setup, teardown),
      cmocka_unit_test_setup_teardown(test_resume, setup, teardown),
      cmocka_unit_test_setup_teardown(test_small_ring, setup, teardown),
      cmocka_unit_test_setup_teardown(test_sample_is_pure, setup, teardown),
      cmocka_unit_test_setup_teardown(test_noise_samples_differ, setup, teardown),
      cmocka_unit_test_setup_teardown(test_invalid_samples, setup, teardown),
      cmocka_unit_test_setup_teardown(test_invalid_nominal, setup, teardown),
      cmocka_unit_test(test_engines_equal),
      cmocka_unit_test_setup_teardown(test_map, setup, teardown),
      cmocka_unit_test_setup_teardown(test_eval, setup, teardown),
      cmocka_unit_test_setup_teardown(test_keep_invariance, setup, teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

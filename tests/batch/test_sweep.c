/* test_sweep.c - the sweep driver: rows fed in any chunking commit the same
 * database, a stop and a resume continue it, and the run's metadata (shard
 * ranges, provenance, the tally's bin edges) and progress helpers. */
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <math.h>

#include "batch/rc_batch.h"
#include "batch/rc_summary.h"
#include "batch/rc_sweep.h"
#include "util/rc_fixture.h"

#define RC_SWEEP_FIXTURE_DIR "/tmp/rc_test_sweep_XXXXXX"
#include "util/rc_sweep_fixture.h"

/* a sweep's config of n samples (plan mc, seed 11) into dir/name */
static rc_batch_config config(fixture *f, const char *name, uint64_t n, size_t batch,
                              bool resume, char *path, size_t size) {
  snprintf(path, size, "%s/%s", f->dir, name);
  rc_batch_config cfg = {
      .set = f->set, .spread = f->spread, .plan = RC_PLAN_MC, .seed = 11, .n = n,
      .shard_k = 1, .shard_n = 1, .threads = 2, .batch_size = batch,
      .out_path = path, .resume = resume,
  };
  cfg.meta = (rc_run_meta){.version = "test", .build_flags = "", .param_file = RC_SWEEP,
                           .param_text = "", .params_dump = "dump", .overrides = "",
                           .n_inputs = f->spread->n};
  for (int j = 0; j < f->spread->n; j++) {
    cfg.meta.input_key[j] = f->spread->s[j].path;
    cfg.meta.input_dist[j] = f->spread->s[j].text;
    cfg.meta.input_unit[j] = rc_param_infos[f->spread->s[j].id].unit;
  }
  return cfg;
}

/* the exact CSV export of dir/name (malloc'ed text) */
static char *export_text(fixture *f, const char *name) {
  char path[512];
  snprintf(path, sizeof path, "%s/%s", f->dir, name);
  char *buf = NULL;
  size_t len = 0;
  FILE *out = open_memstream(&buf, &len);
  rc_diag diag = {{0}};
  assert_int_equal(rc_store_export_csv(path, "samples", true, out, &diag), RC_OK);
  fclose(out);
  return buf;
}

/* feed the driver rows [next, until) computed one by one, in chunks of 1, 2, 3,
 * ... rows (crossing the batch boundaries anywhere) */
static void feed(rc_sweep *sw, const rc_batch_ctx *ctx, rc_worker *w, uint64_t until) {
  rc_diag diag = {{0}};
  for (size_t chunk = 1; rc_sweep_next(sw) < until; chunk++) {
    size_t room;
    rc_sample_row *rows = rc_sweep_rows(sw, &room);
    size_t n = chunk < room ? chunk : room;
    if (n > until - rc_sweep_next(sw)) n = (size_t)(until - rc_sweep_next(sw));
    for (size_t j = 0; j < n; j++) rc_batch_sample(ctx, w, rc_sweep_next(sw) + j, &rows[j]);
    assert_int_equal(rc_sweep_add(sw, n, &diag), RC_OK);
  }
}

/* rows handed over in uneven chunks, the sweep closed part way (interrupted) and
 * resumed: the database equals the OpenMP feeder's, row for row */
static void test_driver_chunks_resume(void **state) {
  fixture *f = *state;
  char path[512];
  rc_diag diag = {{0}};
  rc_batch_config ref = config(f, "ref.db", 90, 37, false, path, sizeof path);
  rc_store *store = NULL;
  rc_batch_report rep;
  assert_int_equal(rc_batch_run(&ref, &store, &rep, &diag), RC_OK);
  assert_int_equal(rep.done, 90);
  rc_store_close(store);

  rc_batch_ctx ctx;
  assert_int_equal(rc_batch_ctx_init(&ctx, f->set, f->spread, RC_PLAN_MC, 11, 90, &diag), RC_OK);
  rc_worker *w = rc_worker_new(&ctx);
  assert_non_null(w);
  char path2[512];
  rc_batch_config cfg = config(f, "fed.db", 90, 16, false, path2, sizeof path2);
  rc_sweep *sw = NULL;
  assert_int_equal(rc_sweep_open(&cfg, 1, &sw, &rep, &diag), RC_OK);
  assert_int_equal(rc_sweep_batch(sw), 16);
  assert_int_equal(rc_sweep_next(sw), 0);
  assert_false(rc_sweep_stopping(sw));
  feed(sw, &ctx, w, 41);
  store = NULL;
  assert_int_equal(rc_sweep_close(sw, RC_OK, 0.0, &store, &diag), RC_OK);
  /* the partial last batch is committed too */
  assert_int_equal(rep.done, 41);
  assert_true(rep.interrupted);
  rc_store_close(store);

  cfg.resume = true;
  assert_int_equal(rc_sweep_open(&cfg, 1, &sw, &rep, &diag), RC_OK);
  assert_int_equal(rep.done_before, 41);
  assert_int_equal(rc_sweep_next(sw), 41);
  feed(sw, &ctx, w, 90);
  store = NULL;
  assert_int_equal(rc_sweep_close(sw, RC_OK, 0.0, &store, &diag), RC_OK);
  assert_int_equal(rep.done, 90);
  assert_false(rep.interrupted);
  rc_store_close(store);
  rc_worker_free(w);

  char *a = export_text(f, "ref.db"), *b = export_text(f, "fed.db");
  assert_string_equal(a, b);
  free(a);
  free(b);
}

/* rows put out of order (each batch's rows backwards, a later batch before an
 * earlier one) commit the same database as rows in order; a stop asked for
 * part way starts no new batch, the batches begun finish, a batch left
 * incomplete is not committed, and the resume continues to the same rows */
static void test_driver_out_of_order(void **state) {
  fixture *f = *state;
  char path[512], path2[512];
  rc_diag diag = {{0}};
  rc_batch_config ref = config(f, "ref.db", 50, 8, false, path, sizeof path);
  rc_store *store = NULL;
  rc_batch_report rep;
  assert_int_equal(rc_batch_run(&ref, &store, &rep, &diag), RC_OK);
  rc_store_close(store);

  rc_batch_ctx ctx;
  assert_int_equal(rc_batch_ctx_init(&ctx, f->set, f->spread, RC_PLAN_MC, 11, 50, &diag), RC_OK);
  rc_worker *w = rc_worker_new(&ctx);
  assert_non_null(w);
  volatile sig_atomic_t stop = 0;
  rc_batch_config cfg = config(f, "ooo.db", 50, 8, false, path2, sizeof path2);
  cfg.ring = 3;
  cfg.stop = &stop;
  rc_sweep *sw = NULL;
  assert_int_equal(rc_sweep_open(&cfg, 1, &sw, &rep, &diag), RC_OK);
  /* batch 1 (jobs 8-15) backwards, then batch 0 backwards, then batch 2 */
  const uint64_t order[] = {15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0,
                            16, 17, 18, 19, 20, 21, 22, 23};
  for (size_t q = 0; q < sizeof order / sizeof order[0]; q++) {
    uint64_t i = order[q];
    assert_int_equal(rc_sweep_claim(sw, i), RC_SWEEP_GO);
    rc_batch_sample(&ctx, w, i, rc_sweep_slot(sw, i));
    rc_sweep_put(sw, i);
  }
  /* the ring holds batches 0-2: job 24 (batch 3) waits for batch 0's commit */
  assert_true(rc_sweep_wait(sw, 24));
  assert_int_equal(rc_sweep_claim(sw, 24), RC_SWEEP_GO);
  rc_batch_sample(&ctx, w, 24, rc_sweep_slot(sw, 24));
  rc_sweep_put(sw, 24);
  /* a stop: batch 3 is begun and its other rows still go, batch 4 is not started */
  stop = 1;
  for (uint64_t i = 25; i < 29; i++) {
    assert_int_equal(rc_sweep_claim(sw, i), RC_SWEEP_GO);
    rc_batch_sample(&ctx, w, i, rc_sweep_slot(sw, i));
    rc_sweep_put(sw, i);
  }
  assert_int_equal(rc_sweep_claim(sw, 32), RC_SWEEP_STOP);
  assert_int_equal(rc_sweep_claim(sw, 33), RC_SWEEP_STOP);
  assert_false(rc_sweep_wait(sw, 40));
  /* batch 3 has 5 of its 8 rows: dropped */
  store = NULL;
  assert_int_equal(rc_sweep_close(sw, RC_OK, 0.0, &store, &diag), RC_OK);
  assert_int_equal(rep.done, 24);
  assert_true(rep.interrupted);
  uint64_t n_db = 0;
  assert_int_equal(rc_store_count(store, &n_db, &diag), RC_OK);
  assert_int_equal(n_db, 24);
  rc_store_close(store);

  /* the resume: its batches start at 24 */
  stop = 0;
  cfg.resume = true;
  assert_int_equal(rc_sweep_open(&cfg, 1, &sw, &rep, &diag), RC_OK);
  assert_int_equal(rc_sweep_next(sw), 24);
  /* batches 0-2 of the resume (jobs 24-47) backwards, then 48 and 49, whose
   * place is free once batch 0 (jobs 24-31) is committed */
  for (uint64_t i = 47; i >= 24; i--) {
    assert_int_equal(rc_sweep_claim(sw, i), RC_SWEEP_GO);
    rc_batch_sample(&ctx, w, i, rc_sweep_slot(sw, i));
    rc_sweep_put(sw, i);
  }
  for (uint64_t i = 48; i < 50; i++) {
    rc_sweep_claim_result c = rc_sweep_claim(sw, i);
    if (c == RC_SWEEP_WAIT) {
      assert_true(rc_sweep_wait(sw, i));
      c = rc_sweep_claim(sw, i);
    }
    assert_int_equal(c, RC_SWEEP_GO);
    rc_batch_sample(&ctx, w, i, rc_sweep_slot(sw, i));
    rc_sweep_put(sw, i);
  }
  store = NULL;
  assert_int_equal(rc_sweep_close(sw, RC_OK, 0.0, &store, &diag), RC_OK);
  assert_int_equal(rep.done, 50);
  assert_false(rep.interrupted);
  rc_store_close(store);
  rc_worker_free(w);
  char *a = export_text(f, "ref.db"), *b = export_text(f, "ooo.db");
  assert_string_equal(a, b);
  free(a);
  free(b);
}


/* a stop while a batch's first job waits for its place (the ring full: the
 * writer behind, as under load) lets that batch finish: its start was claimed
 * before the stop, so it is begun; the next batch is not started. (It was
 * claimed again after the wait and then taken for a new batch: the stop came a
 * batch early, 896 instead of 1024 committed in app/cli_batch's Ctrl-C test.) */
static void test_stop_while_waiting(void **state) {
  fixture *f = *state;
  char path[512];
  rc_diag diag = {{0}};
  rc_batch_report rep;
  rc_batch_ctx ctx;
  assert_int_equal(rc_batch_ctx_init(&ctx, f->set, f->spread, RC_PLAN_MC, 11, 50, &diag), RC_OK);
  rc_worker *w = rc_worker_new(&ctx);
  assert_non_null(w);
  volatile sig_atomic_t stop = 0;
  rc_batch_config cfg = config(f, "wait.db", 50, 8, false, path, sizeof path);
  cfg.ring = 3;
  cfg.stop = &stop;
  rc_sweep *sw = NULL;
  assert_int_equal(rc_sweep_open(&cfg, 1, &sw, &rep, &diag), RC_OK);
  /* batches 0-2 claimed; the rows of 1 and 2 put, batch 0's not yet */
  for (uint64_t i = 0; i < 24; i++) assert_int_equal(rc_sweep_claim(sw, i), RC_SWEEP_GO);
  for (uint64_t i = 8; i < 24; i++) {
    rc_batch_sample(&ctx, w, i, rc_sweep_slot(sw, i));
    rc_sweep_put(sw, i);
  }
  /* batch 3's first job: its place holds batch 0, uncommitted */
  assert_int_equal(rc_sweep_claim(sw, 24), RC_SWEEP_WAIT);
  stop = 1;
  for (uint64_t i = 0; i < 8; i++) {
    rc_batch_sample(&ctx, w, i, rc_sweep_slot(sw, i));
    rc_sweep_put(sw, i);
  }
  /* batch 0 committed, the place free: job 24 goes, and the rest of batch 3 */
  assert_true(rc_sweep_wait(sw, 24));
  for (uint64_t i = 24; i < 32; i++) {
    assert_int_equal(rc_sweep_claim(sw, i), RC_SWEEP_GO);
    rc_batch_sample(&ctx, w, i, rc_sweep_slot(sw, i));
    rc_sweep_put(sw, i);
  }
  /* batch 4 is not started */
  assert_int_equal(rc_sweep_claim(sw, 32), RC_SWEEP_STOP);
  rc_store *store = NULL;
  assert_int_equal(rc_sweep_close(sw, RC_OK, 0.0, &store, &diag), RC_OK);
  assert_int_equal(rep.done, 32);
  assert_true(rep.interrupted);
  uint64_t n_db = 0;
  assert_int_equal(rc_store_count(store, &n_db, &diag), RC_OK);
  assert_int_equal(n_db, 32);
  rc_store_close(store);
  rc_worker_free(w);
}

/* the kept columns equal, bit for bit, what the store reads back of each column */
static void assert_columns_are_the_store(rc_store *store, const rc_sweep_columns *c,
                                         const rc_spread_set *spread) {
  rc_diag diag = {{0}};
  const char *names[2 + RC_SPREAD_MAX + RC_SWEEP_METRICS] = {"idx"};
  const double *kept[2 + RC_SPREAD_MAX + RC_SWEEP_METRICS] = {c->idx};
  int k = 1;
  for (int j = 0; j < spread->n; j++) {
    assert_string_equal(c->input_key[j], spread->s[j].path);
    names[k] = spread->s[j].path;
    kept[k++] = c->input[j];
  }
  for (int m = 0; m < RC_SWEEP_METRICS; m++) {
    names[k] = rc_metric_names[m];
    kept[k++] = c->metric[m];
  }
  double *read[2 + RC_SPREAD_MAX + RC_SWEEP_METRICS];
  rc_outcome *oc = NULL;
  size_t n = 0;
  assert_int_equal(rc_store_read_columns(store, names, k, read, &oc, &n, &diag), RC_OK);
  assert_int_equal(n, c->n);
  assert_memory_equal(oc, c->outcome, n * sizeof *oc);
  for (int q = 0; q < k; q++) {
    assert_memory_equal(read[q], kept[q], n * sizeof(double));
    free(read[q]);
  }
  free(oc);
}

/* the summary of store (from kept when not NULL) on `threads`, printed and as
 * JSON (malloc'ed text) */
static char *summary_text(rc_store *store, rc_sweep_columns *kept, const rc_spread_set *spread,
                          const rc_repro *repro, int threads) {
  rc_diag diag = {{0}};
  rc_summary *s = calloc(1, sizeof *s);
  assert_int_equal(rc_summary_build_from(store, kept, spread, repro, threads, s, &diag), RC_OK);
  char *buf = NULL;
  size_t len = 0;
  FILE *out = open_memstream(&buf, &len);
  rc_summary_print(s, out);
  rc_summary_json(s, out);
  fclose(out);
  free(s);
  return buf;
}

/* a sweep keeps its committed rows as columns: the values the store reads back
 * (also for rows fed by hand with -0, a negative NaN, infinities), so that the
 * summary from them is the summary from the store, byte for byte, on 1 and 2
 * threads */
static void test_columns_kept(void **state) {
  fixture *f = *state;
  char path[512];
  rc_diag diag = {{0}};
  rc_batch_config cfg = config(f, "cols.db", 90, 16, false, path, sizeof path);
  cfg.keep_columns = true;
  rc_store *store = NULL;
  rc_batch_report rep;
  assert_int_equal(rc_batch_run(&cfg, &store, &rep, &diag), RC_OK);
  assert_non_null(rep.columns);
  assert_int_equal(rep.columns->n, 90);
  assert_columns_are_the_store(store, rep.columns, f->spread);

  /* the summary from the kept columns is the one from the store, on 1 and 2
   * threads */
  rc_repro repro = {.exe = "railcal", .param_file = RC_SWEEP};
  char *ref = summary_text(store, NULL, f->spread, &repro, 1);
  char *two = summary_text(store, NULL, f->spread, &repro, 2);
  char *kept = summary_text(store, rep.columns, f->spread, &repro, 2);
  assert_true(strlen(ref) > 1000);
  assert_string_equal(ref, two);
  assert_string_equal(ref, kept);
  assert_null(rep.columns->metric[0]); /* moved into the summary */
  free(ref);
  free(two);
  free(kept);
  rc_sweep_columns_free(rep.columns);
  rc_store_close(store);

  /* rows by hand: the special values as SQLite gives them back */
  rc_batch_ctx ctx;
  assert_int_equal(rc_batch_ctx_init(&ctx, f->set, f->spread, RC_PLAN_MC, 11, 40, &diag), RC_OK);
  rc_worker *w = rc_worker_new(&ctx);
  char path2[512];
  rc_batch_config hand = config(f, "hand.db", 40, 16, false, path2, sizeof path2);
  hand.keep_columns = true;
  rc_sweep *sw = NULL;
  assert_int_equal(rc_sweep_open(&hand, 1, &sw, &rep, &diag), RC_OK);
  const double odd[] = {-0.0, -NAN, NAN, INFINITY, -INFINITY, 3.0, -2.0, 1e300};
  while (rc_sweep_next(sw) < 40) {
    size_t room;
    rc_sample_row *rows = rc_sweep_rows(sw, &room);
    uint64_t i = rc_sweep_next(sw);
    rc_batch_sample(&ctx, w, i, &rows[0]);
    rows[0].input[1] = odd[i % 8];
    rows[0].res.t_p3 = odd[(i + 3) % 8];
    rows[0].res.margin = odd[(i + 5) % 8];
    assert_int_equal(rc_sweep_add(sw, 1, &diag), RC_OK);
  }
  store = NULL;
  assert_int_equal(rc_sweep_close(sw, RC_OK, 0.0, &store, &diag), RC_OK);
  assert_non_null(rep.columns);
  assert_false(signbit(rep.columns->input[1][0])); /* -0 is read back as +0 */
  assert_false(signbit(rep.columns->input[1][1])); /* a NaN as NAN */
  assert_true(isnan(rep.columns->input[1][1]));
  assert_columns_are_the_store(store, rep.columns, f->spread);
  rc_sweep_columns_free(rep.columns);
  rc_store_close(store);
  rc_worker_free(w);
}

/* no columns kept when not asked for, on a resume (the rows before are not in
 * memory), with --keep failures; a sweep stopped part way keeps the committed
 * rows only, and a summary from columns that are not the store's rows reads
 * the store */
static void test_columns_not_kept(void **state) {
  fixture *f = *state;
  char path[512];
  rc_diag diag = {{0}};
  rc_batch_config cfg = config(f, "part.db", 60, 16, false, path, sizeof path);
  cfg.keep_columns = true;
  rc_store *store = NULL;
  rc_batch_report rep;
  assert_int_equal(rc_batch_run_part(&cfg, 20, &store, &rep, &diag), RC_OK);
  assert_true(rep.interrupted);
  assert_int_equal(rep.done, 32); /* two batches begun before the limit */
  assert_non_null(rep.columns);
  assert_int_equal(rep.columns->n, 32);
  assert_columns_are_the_store(store, rep.columns, f->spread);
  rc_sweep_columns *stale = rep.columns;
  rc_store_close(store);

  cfg.resume = true;
  assert_int_equal(rc_batch_run(&cfg, &store, &rep, &diag), RC_OK);
  assert_int_equal(rep.done, 60);
  assert_null(rep.columns);
  /* the 32 rows kept before are not the 60 of the store: the store is read */
  rc_repro repro = {.exe = "railcal", .param_file = RC_SWEEP};
  rc_summary *s = calloc(1, sizeof *s);
  assert_int_equal(rc_summary_build_from(store, stale, f->spread, &repro, 2, s, &diag), RC_OK);
  assert_int_equal(s->n, 60);
  long counted = 0;
  for (int o = 0; o < RC_OUTCOME_COUNT_; o++) counted += s->count[o];
  assert_int_equal(counted, 60);
  assert_non_null(stale->idx); /* nothing moved out of them */
  rc_sweep_columns_free(stale);
  free(s);
  rc_store_close(store);

  char path2[512];
  rc_batch_config fl = config(f, "fail.db", 20, 8, false, path2, sizeof path2);
  fl.keep_columns = true;
  fl.keep = RC_KEEP_FAILURES;
  assert_int_equal(rc_batch_run(&fl, &store, &rep, &diag), RC_OK);
  assert_null(rep.columns);
  rc_store_close(store);
  char path3[512];
  rc_batch_config off = config(f, "off.db", 20, 8, false, path3, sizeof path3);
  assert_int_equal(rc_batch_run(&off, &store, &rep, &diag), RC_OK);
  assert_null(rep.columns);
  rc_store_close(store);
}

/* an existing database is never overwritten: the driver refuses to open and
 * leaves nothing open */
static void test_driver_refuses(void **state) {
  fixture *f = *state;
  char path[512];
  rc_diag diag = {{0}};
  rc_batch_config cfg = config(f, "once.db", 10, 0, false, path, sizeof path);
  rc_store *store = NULL;
  rc_batch_report rep;
  assert_int_equal(rc_batch_run(&cfg, &store, &rep, &diag), RC_OK);
  rc_store_close(store);
  static char mark;
  rc_sweep *sw = (rc_sweep *)(void *)&mark; /* overwritten with NULL on failure */
  assert_int_not_equal(rc_sweep_open(&cfg, 1, &sw, &rep, &diag), RC_OK);
  assert_null(sw);
  assert_true(diag.msg[0] != '\0');
}

/* the provenance of a sweep: the file's text, the effective parameters as
 * `params dump` prints them, the overrides one per line, the inputs, the noise */
static void test_provenance(void **state) {
  fixture *f = *state;
  rc_batch_config cfg = {.set = f->set, .spread = f->spread};
  rc_batch_prov prov;
  rc_diag diag = {{0}};
  const char *sets[] = {"controller.index.Kp=0", "spread.clutch_drag.mu_cd=±10%"};
  assert_int_equal(rc_batch_provenance(&cfg, "9.9", "-O2", RC_SWEEP, sets, 2, &prov, &diag), RC_OK);
  assert_string_equal(cfg.meta.version, "9.9");
  assert_string_equal(cfg.meta.build_flags, "-O2");
  assert_string_equal(cfg.meta.param_file, RC_SWEEP);
  assert_string_equal(cfg.meta.overrides, "controller.index.Kp=0\nspread.clutch_drag.mu_cd=±10%\n");
  FILE *src = fopen(RC_SWEEP, "rb");
  assert_non_null(src);
  char text[1 << 16];
  size_t n = fread(text, 1, sizeof text - 1, src);
  fclose(src);
  text[n] = '\0';
  assert_string_equal(cfg.meta.param_text, text);
  char *dump = NULL;
  size_t len = 0;
  FILE *d = open_memstream(&dump, &len);
  rc_params_dump_stored(&f->set->p, d);
  fclose(d);
  assert_string_equal(cfg.meta.params_dump, dump);
  free(dump);
  assert_int_equal(cfg.meta.n_inputs, f->spread->n);
  for (int j = 0; j < f->spread->n; j++)
    assert_string_equal(cfg.meta.input_key[j], f->spread->s[j].path);
  assert_true(cfg.meta.sigma_x == f->set->p.sigma_x);
  rc_batch_prov_free(&prov);
  assert_null(prov.param_text);
  /* a file that is gone */
  assert_int_equal(rc_batch_provenance(&cfg, "9.9", "", "/nonexistent/x.yaml", NULL, 0, &prov,
                                       &diag),
                   RC_ERR_IO);
  assert_non_null(strstr(diag.msg, "/nonexistent/x.yaml"));
}

/* the clock runs forward; durations read as a progress line shows them */
static void test_clock_duration(void **state) {
  (void)state;
  double a = rc_clock(), b = rc_clock();
  assert_true(b >= a);
  char buf[32];
  rc_duration(42.4, buf, sizeof buf);
  assert_string_equal(buf, "42s");
  rc_duration(187, buf, sizeof buf);
  assert_string_equal(buf, "3m07s");
  rc_duration(7500, buf, sizeof buf);
  assert_string_equal(buf, "2h05m");
  rc_duration(-1, buf, sizeof buf);
  assert_string_equal(buf, "?");
  rc_duration(NAN, buf, sizeof buf);
  assert_string_equal(buf, "?");
}

/* shard ranges partition [0, n) */
static void test_shard_range(void **state) {
  (void)state;
  uint64_t first, end, prev = 0;
  for (int k = 1; k <= 7; k++) {
    rc_shard_range(1000003, k, 7, &first, &end);
    assert_int_equal(first, prev);
    prev = end;
  }
  assert_int_equal(prev, 1000003);
  /* no overflow at the largest N: 2 * 2^62 / 3 = 3074457345618258602.67 */
  rc_shard_range(RC_BATCH_MAX_SAMPLES, 3, 3, &first, &end);
  assert_true(first == UINT64_C(3074457345618258602));
  assert_true(end == RC_BATCH_MAX_SAMPLES);
  rc_shard_range(UINT64_C(9223372036854775807), 3, 3, &first, &end);
  assert_true(first == UINT64_C(6148914691236517204));
  assert_true(end == UINT64_C(9223372036854775807));
}

/* the tally's input edges: a bounded input's bounds, a normal one's mean -+ 4 sd */
static void test_keep_edges(void **state) {
  fixture *f = *state;
  rc_batch_config cfg = {.spread = f->spread, .keep = RC_KEEP_FAILURES};
  rc_run_meta m = {0};
  rc_sweep_meta(&cfg, 0, 0, &m);
  assert_int_equal(m.keep, RC_KEEP_FAILURES);
  int seen = 0;
  for (int j = 0; j < f->spread->n; j++) {
    const rc_spread *sp = &f->spread->s[j];
    if (sp->kind == RC_DIST_UNIFORM || sp->kind == RC_DIST_TRUNCNORMAL) {
      assert_true(m.bin_lo[j] == sp->lo && m.bin_hi[j] == sp->hi);
    } else if (sp->kind == RC_DIST_NORMAL) {
      assert_close(m.bin_lo[j], sp->mean - 4 * sp->sd, 1e-9 * sp->sd);
      assert_close(m.bin_hi[j], sp->mean + 4 * sp->sd, 1e-9 * sp->sd);
      seen++;
    }
  }
  assert_true(seen >= 1); /* the shipped sweep has normal inputs */
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_driver_chunks_resume, setup, teardown),
      cmocka_unit_test_setup_teardown(test_driver_out_of_order, setup, teardown),
      cmocka_unit_test_setup_teardown(test_stop_while_waiting, setup, teardown),
      cmocka_unit_test_setup_teardown(test_driver_refuses, setup, teardown),
      cmocka_unit_test_setup_teardown(test_columns_kept, setup, teardown),
      cmocka_unit_test_setup_teardown(test_columns_not_kept, setup, teardown),
      cmocka_unit_test_setup_teardown(test_provenance, setup, teardown),
      cmocka_unit_test(test_clock_duration),
      cmocka_unit_test(test_shard_range),
      cmocka_unit_test_setup_teardown(test_keep_edges, setup, teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

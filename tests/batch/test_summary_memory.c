/* test_summary_memory.c - the summary's peak heap for n samples against its stated bound. */
#include <malloc.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "batch/rc_summary.h"
#include "util/rc_fixture.h"

/* every malloc/calloc/realloc/free of railcal's own code in this binary
 * (linked with -Wl,--wrap=...; SQLite and OpenMP are shared libraries and not
 * counted): the live bytes and their peak */
void *__real_malloc(size_t n);
void *__real_calloc(size_t k, size_t n);
void *__real_realloc(void *p, size_t n);
void __real_free(void *p);
void *__wrap_malloc(size_t n);
void *__wrap_calloc(size_t k, size_t n);
void *__wrap_realloc(void *p, size_t n);
void __wrap_free(void *p);

static size_t rc_live, rc_peak;

static void rc_count(void *p, int sign) {
  if (!p) return;
  size_t b = malloc_usable_size(p);
  size_t now = sign > 0 ? __atomic_add_fetch(&rc_live, b, __ATOMIC_RELAXED)
                        : __atomic_sub_fetch(&rc_live, b, __ATOMIC_RELAXED);
  size_t pk = __atomic_load_n(&rc_peak, __ATOMIC_RELAXED);
  while (now > pk && !__atomic_compare_exchange_n(&rc_peak, &pk, now, true, __ATOMIC_RELAXED,
                                                  __ATOMIC_RELAXED)) {
  }
}

void *__wrap_malloc(size_t n) {
  void *p = __real_malloc(n);
  rc_count(p, +1);
  return p;
}

void *__wrap_calloc(size_t k, size_t n) {
  void *p = __real_calloc(k, n);
  rc_count(p, +1);
  return p;
}

void *__wrap_realloc(void *p, size_t n) {
  size_t old = p ? malloc_usable_size(p) : 0;
  void *q = __real_realloc(p, n);
  if (!q && n) return NULL; /* p untouched */
  __atomic_sub_fetch(&rc_live, old, __ATOMIC_RELAXED);
  rc_count(q, +1);
  return q;
}

void __wrap_free(void *p) {
  rc_count(p, -1);
  __real_free(p);
}

/* N = 2^20 samples (above RC_SPEARMAN_MAX, so that Spearman and the ranks use
 * their capped subset; below the radix sort's 2^21): z evenly spread over a
 * pitch of 10 mm (a golden-ratio sequence), every 1000th a SYNC_FAIL, the rest
 * ENGAGED with t_engage = 0.2 s + 10 ms frac(i sqrt 2) */
#define N_ROWS ((size_t)1 << 20)
#define CHUNK 4096

static void fill(rc_sample_row *rows, size_t first, size_t k) {
  memset(rows, 0, k * sizeof *rows);
  for (size_t r = 0; r < k; r++) {
    size_t i = first + r;
    rc_sample_row *row = &rows[r];
    double g = fmod(0.6180339887498949 * (double)i, 1.0);
    row->index = (uint64_t)i;
    row->input[0] = -5.0 + 10.0 * g;
    row->res.outcome = i % 1000 == 999 ? RC_OUTCOME_SYNC_FAIL : RC_OUTCOME_ENGAGED;
    row->res.t_engage = i % 1000 == 999 ? NAN : 0.2 + 0.01 * fmod(1.4142135623730951 * (double)i, 1.0);
  }
}

/* the bound, one thread: the columns of one scan (RC_SUMMARY_SCAN_BYTES; the
 * first scan's idx among them, and the outcomes then 4 bytes a sample, idx's
 * 8 freed before the rest is taken), the outcomes a byte a sample after it,
 * per ranked sample (ns = min(n, RC_SPEARMAN_MAX)) t_engage's first rows and
 * ranks (8 + 8), the Spearman scratch (32), an input's ranks (8) and class
 * marks (1), and the larger of a metric's radix sort (16 bytes a value, up to
 * 2^21 values; in place above) and a ranking's (24 bytes a ranked sample);
 * 1 MB for everything of fixed size */
static double bound(size_t n) {
  double ns = (double)(n < RC_SPEARMAN_MAX ? n : RC_SPEARMAN_MAX);
  double sort = n <= ((size_t)1 << 21) && 16.0 * (double)n > 24.0 * ns ? 16.0 * (double)n : 24.0 * ns;
  return (double)((size_t)64 << 20) + (double)n + 57.0 * ns + sort + (double)(1 << 20);
}

static void test_peak_within_bound(void **state) {
  (void)state;
  char dir[] = "/tmp/rc_test_summary_memory_XXXXXX";
  assert_non_null(mkdtemp(dir));
  char db[96];
  snprintf(db, sizeof db, "%s/m.db", dir);
  rc_spread_set spread = {.n = 1};
  spread.s[0] = (rc_spread){.id = RC_P_z, .kind = RC_DIST_UNIFORM, .lo = -5, .hi = 5};
  snprintf(spread.s[0].path, sizeof spread.s[0].path, "scenario.z");
  rc_run_meta meta = {.version = "t", .build_flags = "", .param_file = "p.yaml",
                      .param_text = "", .params_dump = "", .overrides = "", .seed = 1,
                      .plan = "mc", .n_samples = N_ROWS, .shard_k = 1, .shard_n = 1,
                      .first = 0, .end = N_ROWS, .n_inputs = 1};
  meta.input_key[0] = "scenario.z";
  meta.input_dist[0] = "";
  meta.input_unit[0] = "mm";
  rc_store *st = NULL;
  rc_diag diag = {{0}};
  assert_int_equal(rc_store_create(db, &meta, &st, &diag), RC_OK);
  rc_sample_row *rows = malloc(CHUNK * sizeof *rows);
  assert_non_null(rows);
  for (size_t first = 0; first < N_ROWS; first += CHUNK) {
    fill(rows, first, CHUNK);
    assert_int_equal(rc_store_append(st, rows, CHUNK, &diag), RC_OK);
  }
  free(rows);
  rc_store_close(st);

  assert_int_equal(rc_store_open_read(db, false, &st, &diag), RC_OK);
  rc_repro repro = {.exe = "railcal", .param_file = "p.yaml"};
  rc_summary *s = calloc(1, sizeof *s);
  assert_non_null(s);
  size_t before = __atomic_load_n(&rc_live, __ATOMIC_RELAXED);
  __atomic_store_n(&rc_peak, before, __ATOMIC_RELAXED);
  assert_int_equal(rc_summary_build_on(st, &spread, &repro, 1, s, &diag), RC_OK);
  double peak = (double)(__atomic_load_n(&rc_peak, __ATOMIC_RELAXED) - before);
  rc_store_close(st);

  /* the numbers are the data's: 1048 SYNC_FAILs (i = 999, 1999, ...), the
   * median t_engage near 205 ms, z spread evenly over its bins */
  assert_int_equal(s->n, (long)N_ROWS);
  assert_int_equal(s->count[RC_OUTCOME_SYNC_FAIL], (long)(N_ROWS / 1000));
  assert_int_equal(s->metric[0].n, (long)(N_ROWS - N_ROWS / 1000));
  assert_close(s->metric[0].p50, 0.205, 1e-4);
  assert_true(labs(s->input[0].bin[3].n - (long)(N_ROWS / 10)) < 10);
  printf("summary of %zu samples, one thread: peak %.1f MB of heap, bound %.1f MB\n",
         (size_t)N_ROWS, peak / 1e6, bound(N_ROWS) / 1e6);
  assert_true(peak <= bound(N_ROWS));
  free(s);
  char cmd[128];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
  assert_int_equal(system(cmd), 0);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_peak_within_bound),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

/* test_sobol_study.c - the Sobol indices of a saltelli sweep
 * (batch/rc_sobol_study.c) through `railcal batch`, `merge` and `export`: the
 * same indices bit for bit for 1 and 2 threads and for two shards merged; a
 * metric that does not depend on an input has ST_i = 0 exactly. The rates of
 * a saltelli sweep are of its 2N base rows (A and B) alone; a design the docs
 * advise against is warned about; the headline says whether the seed is used. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "results/rc_percent.h"
#include "batch/rc_sampler.h"
#include "batch/rc_sobol_study.h"
#include "batch/rc_summary.h"

#include "util/rc_test.h"
#include "util/rc_shell.h"
#include "util/rc_tmpdir.h"

#define SWEEP RC_SOURCE_DIR "/params/scenarios/downshift_3_2_sweep.yaml"

static char dir[64];

static int setup(void **state) {
  (void)state;
  snprintf(dir, sizeof dir, "/tmp/rc_sobol_study_XXXXXX");
  return mkdtemp(dir) ? 0 : -1;
}

static int teardown(void **state) {
  (void)state;
  rc_rm_tree(dir);
  return 0;
}

#define sh(...) rc_sh(dir, __VA_ARGS__)
#define slurp(name) rc_slurp(dir, name)

static void assert_same_file(const char *a, const char *b) {
  char *x = slurp(a), *y = slurp(b);
  assert_non_null(x);
  assert_non_null(y);
  assert_true(strlen(x) > 100);
  assert_string_equal(x, y);
  free(x);
  free(y);
}

/* N = 32 row tuples of the 9 inputs: 352 runs (a metric varying in fewer than 20
 * tuples gets no indices) */
#define RUN_N(n) RC_RAILCAL_EXE " batch " SWEEP " --plan saltelli --samples " #n " --seed 3 --quiet"
#define RUN RUN_N(32)

/* the characters (UTF-8) of the first n bytes of t */
static int chars_of(const char *t, size_t n) {
  int c = 0;
  for (size_t i = 0; i < n && t[i]; i++) c += ((unsigned char)t[i] & 0xC0) != 0x80;
  return c;
}

/* in every table of the text, each row's S_i and ST_i end in the character
 * column where the header's do, whatever the UTF-8 ("±20%") or the length of
 * the spread entries; the number of rows checked */
static int want_aligned_table(const char *text) {
  int rows = 0;
  for (const char *h = strstr(text, "\n  input "); h; h = strstr(h + 1, "\n  input ")) {
    h++;
    const char *eol = strchr(h, '\n');
    assert_non_null(eol);
    const char *si = strstr(h, " S_i "), *st = strstr(h, " ST_i ");
    assert_true(si && st && si < eol && st < eol);
    int end[2] = {chars_of(h, (size_t)(si - h)) + 4, chars_of(h, (size_t)(st - h)) + 5};
    for (const char *r = eol + 1; *r == ' ' && r[2] != ' ' && r[2] != '!' && r[2] != '('; ) {
      const char *re = strchr(r, '\n');
      assert_non_null(re);
      for (int k = 0; k < 2; k++) {
        /* the byte at character column end[k] - 1: a digit, then a space */
        size_t b = 0;
        for (int c = 0; r + b < re; b++) {
          if (((unsigned char)r[b] & 0xC0) == 0x80) continue;
          if (c++ == end[k] - 1) break;
        }
        if (!(r[b] >= '0' && r[b] <= '9' && r[b + 1] == ' ')) {
          print_error("not aligned with the header (column %d): %.*s\n", end[k], (int)(re - r), r);
          fail();
        }
      }
      rows++;
      r = re + 1;
    }
  }
  return rows;
}

static void test_threads_and_shards(void **state) {
  (void)state;
  assert_int_equal(sh(RUN " --threads 1 --out t1.db > t1.txt"), 0);
  assert_int_equal(sh(RUN " --threads 2 --out t2.db --json > t2.json"), 0);
  assert_int_equal(sh(RUN " --threads 2 --shard 1/2 --out s1.db > s1.txt"), 0);
  assert_int_equal(sh(RUN " --threads 1 --shard 2/2 --out s2.db > /dev/null"), 0);
  assert_int_equal(sh(RC_RAILCAL_EXE " merge s1.db s2.db --out m.db > m.txt"), 0);
  const char *dbs[3] = {"t1", "t2", "m"};
  for (int k = 0; k < 3; k++) {
    assert_int_equal(sh(RC_RAILCAL_EXE " export %s.db --csv --table sobol_indices > %s.csv",
                        dbs[k], dbs[k]),
                     0);
    assert_int_equal(sh(RC_RAILCAL_EXE " export %s.db --csv > %s.samples.csv", dbs[k], dbs[k]),
                     0);
  }
  assert_same_file("t1.csv", "t2.csv");
  assert_same_file("t1.csv", "m.csv");
  assert_same_file("t1.samples.csv", "m.samples.csv");
  /* the indices in the text and in JSON; a shard alone has none */
  char *t1 = slurp("t1.txt"), *t2 = slurp("t2.json"), *s1 = slurp("s1.txt"), *m = slurp("m.txt");
  assert_non_null(strstr(t1, "Sobol indices (saltelli design: N = 32 row tuples x 11 blocks"));
  assert_non_null(strstr(m, "Sobol indices (saltelli design"));
  /* the variance in the square of the printed unit */
  assert_non_null(strstr(t1, "t_engage [ms]: mean "));
  /* the shipped sweep's spreads hold "±20%" and entries of 36 characters */
  assert_non_null(strstr(t1, "clutch_drag.mu_cd"));
  assert_non_null(strstr(t1, "±20%"));
  assert_true(want_aligned_table(t1) >= 9);
  assert_non_null(strstr(t1, " ms^2 over 32 of 32 tuples"));
  assert_non_null(strstr(t1, " (mm/s)^2 over "));
  assert_null(strstr(t1, " m/s^2 over "));
  assert_non_null(strstr(t2, "\"sobol\": {\"design\": \"saltelli\", \"N\": 32, \"d\": 9"));
  assert_non_null(strstr(s1, "none: 176 of the design's 352 runs are committed"));
  free(t1);
  free(t2);
  free(s1);
  free(m);
  /* the design's rows by block and row: 352, A first, then B, E1 .. E9 */
  assert_int_equal(sh(RC_RAILCAL_EXE " export t1.db --csv --table sobol_design > d.csv"), 0);
  assert_int_equal(sh("test $(wc -l < d.csv) -eq 353"), 0);
  assert_int_equal(sh("head -2 d.csv | tail -1 | cut -d, -f1-4 | grep -qx '0,A,0,0'"), 0);
  assert_int_equal(sh("sed -n 353p d.csv | cut -d, -f1-4 | grep -qx '10,E9,31,351'"), 0);
  assert_int_equal(sh(RC_RAILCAL_EXE " export t1.db --csv --table sobol_salib > l.csv"), 0);
  assert_int_equal(sh("sed -n 2,12p l.csv | cut -d, -f2 | tr '\\n' ' ' | "
                      "grep -qx 'A E1 E2 E3 E4 E5 E6 E7 E8 E9 B '"),
                   0);
}

/* v_ring (the sleeve speed at the ring) is made in pre-sync, before the cone
 * and the gear act: of the spread inputs only the detent spring moves it, so
 * every other input's ST_i is 0 exactly (Y_A = Y_Ei bit for bit) */
static void test_unused_input(void **state) {
  (void)state;
  assert_int_equal(sh(RUN " --out u.db > /dev/null"), 0);
  assert_int_equal(sh(RC_RAILCAL_EXE " export u.db --csv --table sobol_indices | grep "
                                     "'^v_ring,m/s,index' > v.csv"),
                   0);
  assert_int_equal(sh("test $(wc -l < v.csv) -eq 9"), 0);
  /* column 13 is ST */
  assert_int_equal(sh("grep -v synchronizer.k_spring v.csv | cut -d, -f13 | sort -u | grep -qx 0"),
                   0);
  assert_int_equal(sh("test $(grep -v synchronizer.k_spring v.csv | cut -d, -f13 | sort -u | "
                      "wc -l) -eq 1"),
                   0);
  /* and the spring's ST_i is not (at N = 32 its value means little: the first
   * 32 points of two coordinates of a Sobol sequence can be far from
   * independent, see docs/sensitivity.md) */
  assert_int_equal(sh("grep synchronizer.k_spring v.csv | awk -F, '$13 > 0 {ok=1} END {exit !ok}'"),
                   0);
}

/* refusals: --keep failures, an unknown plan */
static void test_refusals(void **state) {
  (void)state;
  assert_int_equal(sh(RUN " --keep failures --out k.db 2> k.err"), 2);
  char *e = slurp("k.err");
  assert_non_null(strstr(e, "a saltelli design of Sobol indices: it needs every run"));
  free(e);
  assert_int_equal(sh(RUN " --plan saltel --out k.db 2> /dev/null"), 2);
}

/* a design of N = 100 tuples, d = 2 (400 runs, rows in reverse idx order):
 * A holds 3 block-outs, B 2 timeouts, E_1 and E_2 25 block-outs each. The
 * rates are those of 5 of the 200 base rows, not of 55 of the 400 runs:
 * Wilson (z = 1.959964) by hand: 5 of 200 -> 0.025 (0.010725 .. 0.057178),
 * 3 of 200 -> 0.015 (0.005114 .. 0.043166); 55 of 400 would be 0.1375 */
static void test_base_rates(void **state) {
  (void)state;
  enum { N = 100, RUNS = 400 };
  rc_outcome oc[RUNS];
  double idx[RUNS];
  rc_summary sum;
  memset(&sum, 0, sizeof sum);
  for (int i = 0; i < RUNS; i++) {
    int r = RUNS - 1 - i; /* row i holds sample r */
    idx[i] = r;
    oc[i] = RC_OUTCOME_ENGAGED;
    if (r < 3) oc[i] = RC_OUTCOME_BLOCKOUT;                          /* A */
    if (r >= N && r < N + 2) oc[i] = RC_OUTCOME_TIMEOUT;             /* B */
    if (r >= 2 * N && r % N < 25) oc[i] = RC_OUTCOME_BLOCKOUT;       /* E_1, E_2 */
    sum.count[oc[i]]++;
  }
  rc_sobol_study s;
  memset(&s, 0, sizeof s);
  s.saltelli = true;
  s.n = N;
  s.d = 2;
  assert_int_equal(rc_sobol_base_counts(oc, idx, RUNS, N, s.base_count), 200);
  assert_int_equal(s.base_count[RC_OUTCOME_BLOCKOUT], 3);
  assert_int_equal(s.base_count[RC_OUTCOME_TIMEOUT], 2);
  assert_int_equal(s.base_count[RC_OUTCOME_ENGAGED], 195);
  snprintf(s.rate_of, sizeof s.rate_of, "base samples");
  rc_sobol_study_rates(&s, &sum);
  assert_string_equal(sum.rate_of, "base samples");
  assert_int_equal(sum.failures, 5);
  assert_int_equal(sum.simulated, 200);
  assert_close(sum.failure_rate, 0.025, 1e-15);
  assert_close(sum.failure_lo, 0.0107247196518, 1e-11);
  assert_close(sum.failure_hi, 0.0571783404066, 1e-11);
  assert_close(sum.blockout_rate, 0.015, 1e-15);
  assert_close(sum.blockout_lo, 0.00511423779326, 1e-11);
  assert_close(sum.blockout_hi, 0.0431657287927, 1e-11);
  assert_int_equal(sum.rate_count[RC_OUTCOME_TIMEOUT], 2);
  /* the outcome counts stay those of every run */
  assert_int_equal(sum.count[RC_OUTCOME_BLOCKOUT], 53);
  /* another plan: nothing changes */
  rc_summary other = {.failures = 55, .simulated = 400, .failure_rate = 0.1375};
  s.saltelli = false;
  rc_sobol_study_rates(&s, &other);
  assert_null(other.rate_of);
  assert_int_equal(other.failures, 55);
  assert_close(other.failure_rate, 0.1375, 0);
}

/* the Wilson interval of the 2N base rows of the scrambled Sobol design
 * (rows, not independent, of a randomized net) over 400 seeds, on
 * Y = 1{u_0 < a} 1{u_1 < b} of d = 4 inputs (p = ab exactly): each row is
 * uniform, so k / 2N is unbiased, and the interval holds p at least as often
 * as for independent rows (95 %); the same of saltelli_mc's independent rows */
static void test_base_interval_coverage(void **state) {
  (void)state;
  enum { N = 256, D = 4, SEEDS = 400 };
  const double a[2] = {0.2, 0.05}, b[2] = {0.2, 0.1};
  const rc_plan plans[2] = {RC_PLAN_SALTELLI, RC_PLAN_SALTELLI_MC};
  for (int pl = 0; pl < 2; pl++)
    for (int c = 0; c < 2; c++) {
      const double p = a[c] * b[c];
      int hit = 0;
      double sq = 0;
      for (uint64_t seed = 1; seed <= SEEDS; seed++) {
        rc_sampler sp;
        rc_diag diag = {{0}};
        assert_int_equal(rc_sampler_init(&sp, plans[pl], seed, (uint64_t)N * (D + 2), D, &diag),
                         RC_OK);
        long k = 0;
        for (uint64_t i = 0; i < 2 * N; i++) {
          double u[D];
          rc_sampler_point(&sp, i, u);
          k += u[0] < a[c] && u[1] < b[c];
        }
        double rate, lo, hi;
        rc_rate_ci(k, 2 * N, &rate, &lo, &hi);
        hit += lo <= p && p <= hi;
        sq += (rate - p) * (rate - p);
      }
      double cover = (double)hit / SEEDS, ratio = sq / SEEDS / (p * (1 - p) / (2 * N));
      print_message("%s p = %.3f: Wilson of the 2N base rows holds p in %.1f %% of %d seeds; "
                    "variance / binomial %.2f\n",
                    rc_plan_names[plans[pl]], p, 100 * cover, SEEDS, ratio);
      /* independent rows: about 95 %; the net: at least that (here: its variance is
       * far below the binomial one, the interval conservative) */
      assert_true(cover >= 0.92);
      if (plans[pl] == RC_PLAN_SALTELLI_MC) assert_true(cover <= 0.985);
      else assert_true(ratio < 1.0);
    }
}

/* N below 256 or not a power of two over Sobol points: a warning (stderr, the
 * summary, JSON); none at 256 or 1024 or for the independent saltelli_mc */
static void test_design_warning(void **state) {
  (void)state;
  char w[320];
  assert_true(rc_sobol_design_warning(RC_PLAN_SALTELLI, 100, w, sizeof w));
  assert_non_null(strstr(w, "N = 100 row tuples is below 256 and not a power of two"));
  assert_non_null(strstr(w, "use --samples 256"));
  assert_true(rc_sobol_design_warning(RC_PLAN_SALTELLI, 64, w, sizeof w));
  assert_non_null(strstr(w, "N = 64 row tuples is below 256: "));
  assert_true(rc_sobol_design_warning(RC_PLAN_SALTELLI, 300, w, sizeof w));
  assert_non_null(strstr(w, "N = 300 row tuples is not a power of two: "));
  assert_non_null(strstr(w, "use --samples 512"));
  assert_false(rc_sobol_design_warning(RC_PLAN_SALTELLI, 256, w, sizeof w));
  assert_string_equal(w, "");
  assert_false(rc_sobol_design_warning(RC_PLAN_SALTELLI, 1024, w, sizeof w));
  assert_false(rc_sobol_design_warning(RC_PLAN_SALTELLI_MC, 64, w, sizeof w));
  assert_false(rc_sobol_design_warning(RC_PLAN_SOBOL, 64, w, sizeof w));
  /* through the command: stderr, the text summary and JSON */
  assert_int_equal(sh(RUN_N(64) " --out w.db > w.txt 2> w.err"), 0);
  assert_int_equal(sh(RUN_N(64) " --out wj.db --json > w.json 2> /dev/null"), 0);
  char *e = slurp("w.err"), *t = slurp("w.txt"), *j = slurp("w.json");
  assert_non_null(strstr(e, "railcal batch: warning: N = 64 row tuples is below 256"));
  assert_non_null(strstr(t, "  ! warning: N = 64 row tuples is below 256"));
  assert_non_null(strstr(j, "\"warnings\": [\"N = 64 row tuples is below 256"));
  free(e);
  free(t);
  free(j);
  assert_int_equal(sh(RC_RAILCAL_EXE " batch " SWEEP " --plan saltelli_mc --samples 64 --quiet "
                      "--out wm.db > wm.txt 2> wm.err"),
                   0);
  /* no design warning (the blocking-assumption line of the summary is another's) */
  assert_int_equal(sh("test ! -s wm.err && ! grep -v blocking_safety wm.txt | grep -q warning:"), 0);
  assert_int_equal(sh(RC_RAILCAL_EXE " batch " SWEEP " --plan saltelli_mc --samples 64 --quiet "
                      "--json --out wmj.db | grep -q '\"warnings\": \\[\\], '"),
                   0);
}

/* the failure rate of a sweep with failures (solver.t_max = 0.2 s: slow syncs
 * time out) is k of the 2N base rows, k counted in the exported design's
 * blocks A and B; the printed interval is Wilson's of k of 2N (by hand below) */
static void test_base_rate_command(void **state) {
  (void)state;
  assert_int_equal(sh(RUN_N(16) " --set solver.t_max=0.2 --out f.db > f.txt 2> /dev/null"), 0);
  assert_int_equal(sh(RUN_N(16) " --set solver.t_max=0.2 --out fj.db --json > f.json 2> /dev/null"), 0);
  assert_int_equal(sh(RC_RAILCAL_EXE " export f.db --csv --table sobol_design | awk -F, "
                      "'NR > 1 && ($2 == \"A\" || $2 == \"B\") && $14 != \"ENGAGED\" && "
                      "$14 != \"NEUTRAL\" && $14 != \"INVALID\" {k++} "
                      "NR > 1 && $14 != \"ENGAGED\" && $14 != \"NEUTRAL\" && $14 != \"INVALID\" "
                      "{all++} END {print k + 0, all + 0}' > k.txt"),
                   0);
  char *kt = slurp("k.txt");
  long k = -1, all = -1;
  assert_int_equal(sscanf(kt, "%ld %ld", &k, &all), 2);
  free(kt);
  /* the case must tell the two apart: failures in A or B, more in E_i */
  assert_true(k > 0 && k < 32 && all > k);
  const double z = 1.959963984540054, n = 32, ph = (double)k / n, den = 1 + z * z / n;
  const double mid = (ph + z * z / (2 * n)) / den;
  const double half = z * sqrt(ph * (1 - ph) / n + z * z / (4 * n * n)) / den;
  char want[200];
  /* the hand-computed rate and interval as every command prints a rate */
  rc_pct_text pt = rc_pct_interval(ph, mid - half, mid + half);
  snprintf(want, sizeof want,
           "failure rate    %s %%  (%ld of the 32 base samples (rows of A and B) did not "
           "engage; 95 %% Wilson interval %s %% .. %s %%)",
           pt.est, k, pt.lo, pt.hi);
  char *t = slurp("f.txt"), *j = slurp("f.json");
  if (!strstr(t, want)) print_error("want: %s\n", want);
  assert_non_null(strstr(t, want));
  snprintf(want, sizeof want, "(of all 176 runs %ld did not engage; the 144 rows of E_1 .. E_9 "
           "(%ld failures) repeat A's inputs but one", all, all - k);
  assert_non_null(strstr(t, want));
  snprintf(want, sizeof want, "\"failures\": %ld, \"simulated\": 32, \"rate_of\": "
           "\"base samples (rows of A and B)\"", k);
  assert_non_null(strstr(j, want));
  free(t);
  free(j);
  /* the summary table says which rows its rates are of */
  assert_int_equal(sh(RC_RAILCAL_EXE " export f.db --csv --table summary | "
                      "grep -q '^failure_rate,,of,,base samples (rows of A and B)'"),
                   0);
}

/* the headline names the plan and the seed only where the seed is used: a
 * Sobol sequence (unscrambled) uses it for the sensor noise alone */
static void test_headline_seed(void **state) {
  (void)state;
  char b[96];
  rc_plan_seed_text(RC_PLAN_SOBOL, 7, false, b, sizeof b);
  assert_string_equal(b, "sobol, seed unused");
  rc_plan_seed_text(RC_PLAN_SOBOL, 7, true, b, sizeof b);
  assert_string_equal(b, "sobol, seed 7: sensor noise only");
  rc_plan_seed_text(RC_PLAN_SALTELLI, 7, false, b, sizeof b);
  assert_string_equal(b, "saltelli, seed 7");
  rc_plan_seed_text(RC_PLAN_MC, 1, false, b, sizeof b);
  assert_string_equal(b, "mc, seed 1");
  assert_int_equal(sh(RC_RAILCAL_EXE " batch " SWEEP " --plan sobol --samples 8 --quiet "
                      "--out h1.db > h1.txt"),
                   0);
  assert_int_equal(sh(RC_RAILCAL_EXE " batch " SWEEP " --plan sobol --samples 8 --quiet "
                      "--set controller.sigma_x=1e-6 --seed 5 --out h2.db > h2.txt"),
                   0);
  assert_int_equal(sh("grep -q 'samples \\[0, 8) of 8 (sobol, seed unused), ' h1.txt"), 0);
  assert_int_equal(sh("grep -q 'of 8 (sobol, seed 5: sensor noise only), ' h2.txt"), 0);
  /* the seed does not move a noise-free Sobol sweep: another seed, the same samples */
  assert_int_equal(sh(RC_RAILCAL_EXE " batch " SWEEP " --plan sobol --samples 8 --quiet "
                      "--seed 99 --out h3.db > /dev/null"),
                   0);
  assert_int_equal(sh(RC_RAILCAL_EXE " export h1.db --csv > h1.csv && " RC_RAILCAL_EXE
                      " export h3.db --csv > h3.csv && cmp -s h1.csv h3.csv"),
                   0);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_threads_and_shards),
      cmocka_unit_test(test_unused_input),
      cmocka_unit_test(test_refusals),
      cmocka_unit_test(test_base_rates),
      cmocka_unit_test(test_base_interval_coverage),
      cmocka_unit_test(test_design_warning),
      cmocka_unit_test(test_base_rate_command),
      cmocka_unit_test(test_headline_seed),
  };
  return cmocka_run_group_tests(tests, setup, teardown);
}

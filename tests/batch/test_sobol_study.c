/* test_sobol_study.c - the Sobol indices of a saltelli sweep
 * (batch/rc_sobol_study.c) through `railcal batch`, `merge` and `export`: the
 * same indices bit for bit for 1 and 2 threads and for two shards merged; a
 * metric that does not depend on an input has ST_i = 0 exactly. */
#include <stdlib.h>
#include <string.h>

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

/* N = 16 row tuples of the 9 inputs: 176 runs */
#define RUN RC_RAILCAL_EXE " batch " SWEEP " --plan saltelli --samples 16 --seed 3 --quiet"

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
  assert_non_null(strstr(t1, "Sobol indices (saltelli design: N = 16 row tuples x 11 blocks"));
  assert_non_null(strstr(m, "Sobol indices (saltelli design"));
  /* the variance in the square of the printed unit */
  assert_non_null(strstr(t1, "t_engage [ms]: mean "));
  /* the shipped sweep's spreads hold "±20%" and entries of 36 characters */
  assert_non_null(strstr(t1, "clutch_drag.mu_cd"));
  assert_non_null(strstr(t1, "±20%"));
  assert_true(want_aligned_table(t1) >= 9);
  assert_non_null(strstr(t1, " ms^2 over 16 of 16 tuples"));
  assert_non_null(strstr(t1, " (mm/s)^2 over "));
  assert_null(strstr(t1, " m/s^2 over "));
  assert_non_null(strstr(t2, "\"sobol\": {\"design\": \"saltelli\", \"N\": 16, \"d\": 9"));
  assert_non_null(strstr(s1, "none: 88 of the design's 176 runs are committed"));
  free(t1);
  free(t2);
  free(s1);
  free(m);
  /* the design's rows by block and row: 176, A first, then B, E1 .. E9 */
  assert_int_equal(sh(RC_RAILCAL_EXE " export t1.db --csv --table sobol_design > d.csv"), 0);
  assert_int_equal(sh("test $(wc -l < d.csv) -eq 177"), 0);
  assert_int_equal(sh("head -2 d.csv | tail -1 | cut -d, -f1-4 | grep -qx '0,A,0,0'"), 0);
  assert_int_equal(sh("sed -n 177p d.csv | cut -d, -f1-4 | grep -qx '10,E9,15,175'"), 0);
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
  /* and the spring's ST_i is not (at N = 16 its value means little: the first
   * 16 points of two coordinates of a Sobol sequence can be far from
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

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_threads_and_shards),
      cmocka_unit_test(test_unused_input),
      cmocka_unit_test(test_refusals),
  };
  return cmocka_run_group_tests(tests, setup, teardown);
}

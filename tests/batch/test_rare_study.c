/* test_rare_study.c - subset simulation of railcal's model: the same estimate
 * for 1 and 2 threads and the scalar engine; stopped after a level and resumed,
 * the same estimate; each stored state's margin is the scalar core's run of its
 * inputs and noise stream (what the reproduce command runs), its inputs the
 * spreads' quantiles at Phi(x); a failure outside the study's set has g = 1;
 * the database holds the estimate's provenance. */
#include <gsl/gsl_cdf.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "batch/rc_rare_study.h"
#include "batch/rc_stats.h"
#include "core/rc_metrics.h"
#include "core/rc_model.h"
#include "params/rc_compile.h"
#include "core/rc_sim.h"
#include "params/rc_check.h"
#include "results/rc_rare_store.h"
#include "util/rc_test.h"
#include "util/rc_tmpdir.h"

#define RC_RARE_FILE RC_SOURCE_DIR "/params/scenarios/rare/downshift_3_2_rare.yaml"

typedef struct rc_fx {
  char dir[64];
  rc_param_set *set;
  rc_spread_set *spread;
} rc_fx;

static int rc_setup(void **state) {
  rc_fx *fx = calloc(1, sizeof *fx);
  snprintf(fx->dir, sizeof fx->dir, "/tmp/rc_rare_study_XXXXXX");
  if (!mkdtemp(fx->dir)) return -1;
  fx->set = malloc(sizeof *fx->set);
  fx->spread = malloc(sizeof *fx->spread);
  rc_diag d;
  if (rc_file_load_run(RC_RARE_FILE, NULL, 0, fx->set, fx->spread, &d) != RC_OK) {
    fprintf(stderr, "%s\n", d.msg);
    return -1;
  }
  *state = fx;
  return 0;
}

static int rc_teardown(void **state) {
  rc_fx *fx = *state;
  rc_rm_tree(fx->dir);
  free(fx->set);
  free(fx->spread);
  free(fx);
  return 0;
}

static rc_rare_config rc_cfg(rc_fx *fx, const char *db, char *path, size_t size) {
  snprintf(path, size, "%s/%s", fx->dir, db);
  rc_rare_config c = {.set = fx->set, .spread = fx->spread, .opts = rc_subset_default_opts(),
                      .failure_set = RC_OUTCOME_BIT(RC_OUTCOME_SYNC_FAIL), .threads = 1,
                      .engine = RC_ENGINE_LANES, .out_path = path, .param_file = RC_RARE_FILE,
                      .exe = "railcal", .version = "test"};
  c.opts.n_level = 100;
  c.opts.max_levels = 3;
  return c;
}

static void rc_run_ok(const rc_rare_config *c, rc_rare_study *s) {
  rc_diag d;
  rc_status st = rc_rare_run(c, s, &d);
  if (st != RC_OK) print_error("%s\n", d.msg);
  assert_int_equal(st, RC_OK);
}

static void rc_same(const rc_rare_study *a, const rc_rare_study *b) {
  assert_int_equal(a->ss->n_levels, b->ss->n_levels);
  for (int k = 0; k < a->ss->n_levels; k++) {
    assert_true(a->ss->lv[k].threshold == b->ss->lv[k].threshold);
    assert_int_equal(a->ss->lv[k].runs, b->ss->lv[k].runs);
  }
  assert_memory_equal(a->ss->g, b->ss->g, a->ss->o.n_level * sizeof(double));
  assert_true(a->r.p == b->r.p || (isnan(a->r.p) && isnan(b->r.p)));
  /* the lineages and the interval from them (a resume replays the run's sums) */
  assert_memory_equal(a->ss->lineage, b->ss->lineage, a->ss->o.n_level * sizeof(uint32_t));
  assert_true(a->r.cov_lineage == b->r.cov_lineage || (isnan(a->r.cov_lineage) && isnan(b->r.cov_lineage)));
  assert_true(a->r.lo == b->r.lo && a->r.hi == b->r.hi);
  /* the blocking_safety range of every run (a resume reads its levels' back) */
  assert_int_equal(a->blocking.n, b->blocking.n);
  assert_true(a->blocking.min == b->blocking.min && a->blocking.max == b->blocking.max);
}

/* threads and engines change nothing */
static void test_threads(void **state) {
  rc_fx *fx = *state;
  char p1[128], p2[128], p3[128];
  rc_rare_config c1 = rc_cfg(fx, "t1.db", p1, sizeof p1), c2 = rc_cfg(fx, "t2.db", p2, sizeof p2),
                 c3 = rc_cfg(fx, "t3.db", p3, sizeof p3);
  c2.threads = 2;
  c3.engine = RC_ENGINE_SCALAR;
  rc_rare_study a, b, c;
  rc_run_ok(&c1, &a);
  rc_run_ok(&c2, &b);
  rc_run_ok(&c3, &c);
  assert_true(a.complete && a.ss->n_levels >= 2);
  rc_same(&a, &b);
  rc_same(&a, &c);
  rc_rare_study_free(&a);
  rc_rare_study_free(&b);
  rc_rare_study_free(&c);
}

/* a stop after level 0, then --resume: the estimate of one go */
static void test_resume(void **state) {
  rc_fx *fx = *state;
  char p1[128], p2[128];
  rc_rare_config full = rc_cfg(fx, "full.db", p1, sizeof p1), part = rc_cfg(fx, "part.db", p2, sizeof p2);
  volatile sig_atomic_t stop = 1;
  part.stop = &stop;
  rc_rare_study a, b, c;
  rc_run_ok(&full, &a);
  rc_run_ok(&part, &b);
  assert_false(b.complete);
  assert_int_equal(b.ss->n_levels, 1);
  rc_rare_study_free(&b);
  /* the same file, or a resume with another seed, is refused */
  rc_diag d;
  assert_int_equal(rc_rare_run(&part, &b, &d), RC_ERR_IO);
  rc_rare_study_free(&b);
  part.resume = true;
  part.opts.seed = 2;
  assert_int_equal(rc_rare_run(&part, &b, &d), RC_ERR_USAGE);
  rc_rare_study_free(&b);
  part.opts.seed = 1;
  part.stop = NULL;
  rc_run_ok(&part, &c);
  assert_int_equal(c.levels_resumed, 1);
  assert_true(c.complete);
  rc_same(&a, &c);
  rc_rare_study_free(&a);
  rc_rare_study_free(&c);
}

/* review10 A6: with Table 2's ring (blocking_safety about 0.62, docs/model.md
 * "The blocking assumption": T_c/T_I = mu_c R_c/sin(alpha_c) over R_sl (cos beta -
 * mu_ch sin beta)/(sin beta + mu_ch cos beta), F cancels) every run of the levels
 * is below 1: the text and the JSON say so, worded for p; every run has a P2
 * step with F > 0 here, so the range counts all model runs; with
 * enforce_blocking: false nothing is said */
static void test_blocking_warning(void **state) {
  rc_fx *fx = *state;
  char path[128];
  rc_rare_config c = rc_cfg(fx, "bw.db", path, sizeof path);
  rc_rare_study s;
  rc_run_ok(&c, &s);
  const double pi = 3.14159265358979323846, mu = 0.09, alpha = 8 * pi / 180, beta = pi / 4,
               mu_ch = 0.08;
  const double ratio = mu * 0.041 / sin(alpha) /
                       (0.05 * (cos(beta) - mu_ch * sin(beta)) / (sin(beta) + mu_ch * cos(beta)));
  assert_true(ratio > 0.61 && ratio < 0.63);
  assert_true(s.blocking.n > 0 && (uint64_t)s.blocking.n == s.r.model_runs);
  assert_true(s.blocking.min < ratio && ratio < s.blocking.max && s.blocking.max < 1.0);
  static char text[1 << 16];
  FILE *m = fmemopen(text, sizeof text, "w");
  assert_non_null(m);
  rc_rare_print(&s, &c, m);
  rc_rare_json(&s, &c, m);
  assert_int_equal(fclose(m), 0);
  char want[160];
  snprintf(want, sizeof want, "\nwarning: blocking_safety T_c/T_I < 1 in all %ld runs of the levels (",
           s.blocking.n);
  assert_non_null(strstr(text, want));
  assert_non_null(strstr(text, "p above is the failure probability of a ring that holds"));
  assert_non_null(strstr(text, "\"warnings\": [{\"kind\": \"blocking_assumption\", \"samples\": \"all\""));
  rc_rare_study_free(&s);
  /* the range is in the database beside the levels */
  rc_rare_store *st;
  rc_diag d;
  assert_int_equal(rc_rare_store_open(path, NULL, &st, &d), RC_OK);
  char *n = rc_rare_store_get(st, "blocking_n"), *hi = rc_rare_store_get(st, "blocking_max");
  assert_non_null(n);
  assert_non_null(hi);
  assert_true(atol(n) > 0 && strtod(hi, NULL) < 1.0);
  free(n), free(hi);
  rc_rare_store_close(st);

  /* the ring not assumed to block: no warning (EARLY_UNBLOCK ends those runs) */
  rc_param_set *off = malloc(sizeof *off);
  *off = *fx->set;
  off->p.enforce_blocking = false;
  char p2[128];
  rc_rare_config c2 = rc_cfg(fx, "bw_off.db", p2, sizeof p2);
  c2.set = off;
  c2.opts.max_levels = 1;
  rc_run_ok(&c2, &s);
  m = fmemopen(text, sizeof text, "w");
  assert_non_null(m);
  rc_rare_print(&s, &c2, m);
  rc_rare_json(&s, &c2, m);
  assert_int_equal(fclose(m), 0);
  assert_null(strstr(text, "warning: blocking_safety"));
  assert_non_null(strstr(text, "\"warnings\": []"));
  rc_rare_study_free(&s);
  free(off);
}

/* the stored states against the scalar core: inputs, outcome, margin */
static void test_states_reproduce(void **state) {
  rc_fx *fx = *state;
  char path[128];
  rc_rare_config c = rc_cfg(fx, "rep.db", path, sizeof path);
  c.opts.max_levels = 2;
  rc_rare_study s;
  rc_run_ok(&c, &s);
  rc_rare_study_free(&s);
  rc_rare_store *st = NULL;
  rc_diag d;
  assert_int_equal(rc_rare_store_open(path, NULL, &st, &d), RC_OK);
  rc_rare_states S;
  assert_int_equal(rc_rare_store_states(st, 0, 1, true, &S, &d), RC_OK);
  rc_rare_level_row *rows;
  int nl;
  assert_int_equal(rc_rare_store_levels(st, &rows, &nl, &d), RC_OK);
  assert_int_equal(nl, 2);
  const double b0 = rows[0].threshold;
  free(rows);
  rc_rare_store_close(st);
  assert_int_equal(S.n, 100);
  rc_param_set *set = malloc(sizeof *set);
  rc_model *m = malloc(sizeof *m);
  rc_data *dd = malloc(sizeof *dd);
  const int n = fx->spread->n;
  for (uint64_t k = 0; k < S.n; k += 9) {
    *set = *fx->set;
    for (int j = 0; j < n; j++) {
      double x = S.x[k * (uint64_t)n + (uint64_t)j];
      double u = x < 0 ? gsl_cdf_ugaussian_P(x) : 1 - gsl_cdf_ugaussian_Q(x);
      double v = rc_spread_quantile(&fx->spread->s[j], u);
      assert_true(v == S.input[k * (uint64_t)n + (uint64_t)j]);
      rc_spread_apply(&fx->spread->s[j], &set->p, v);
    }
    assert_int_equal(rc_model_build(&set->p, m, &d), RC_OK);
    m->failure_set = c.failure_set;
    rc_inputs in = {.z = m->z, .seed = c.opts.seed, .sample = S.eval_id[k]};
    rc_run(m, &in, dd, NULL);
    assert_int_equal(dd->res.outcome, S.outcome[k]);
    assert_true(dd->res.margin == S.g[k]);
    assert_true(S.g[k] <= b0); /* every state of level 1 lies below b(0) */
  }
  free(set);
  free(m);
  free(dd);
  rc_rare_states_free(&S);
}

/* --failures SYNC_FAIL on the cold scenario that blocks out a third of the
 * time: the block-outs count as successes with g = 1 */
static void test_failure_set(void **state) {
  rc_fx *fx = *state;
  rc_diag d;
  assert_int_equal(rc_file_load_run(RC_SOURCE_DIR "/params/scenarios/downshift_3_2_blockout_cold.yaml",
                                    NULL, 0, fx->set, fx->spread, &d), RC_OK);
  char path[128];
  rc_rare_config c = rc_cfg(fx, "fs.db", path, sizeof path);
  c.opts.max_levels = 1;
  rc_rare_study s;
  rc_run_ok(&c, &s);
  int blockouts = 0;
  for (uint64_t k = 0; k < s.ss->o.n_level; k++) {
    if (s.ss->aux[k] == RC_OUTCOME_BLOCKOUT) {
      blockouts++;
      assert_true(s.ss->g[k] == 1.0);
    }
    assert_true(s.ss->aux[k] == RC_OUTCOME_SYNC_FAIL || s.ss->g[k] > 0);
  }
  assert_true(blockouts > 10);
  assert_string_equal(s.failures, "SYNC_FAIL");
  rc_rare_study_free(&s);
}

/* block-outs, which this scenario's 2 levels of 100 never reach: the text and
 * JSON say "not estimated" with the bound P(g <= b) of the levels reached, not
 * "p = 0 %" with a rule of three over the last level's copies; p null in JSON */
static void test_not_reached(void **state) {
  rc_fx *fx = *state;
  char path[128];
  rc_rare_config c = rc_cfg(fx, "nr.db", path, sizeof path);
  c.failure_set = RC_OUTCOME_BIT(RC_OUTCOME_BLOCKOUT);
  c.opts.max_levels = 2;
  rc_rare_study s;
  rc_run_ok(&c, &s);
  assert_false(s.r.estimated);
  assert_true(s.r.p == 0 && s.r.hi == s.r.bound_hi);
  /* one level below: P(g <= b of level 0) = its share, p0 (more with ties) */
  assert_true(s.r.bound >= 0.1 && s.r.bound < 0.2);
  assert_true(s.r.bound_threshold == s.ss->lv[0].threshold);
  static char text[1 << 16];
  FILE *m = fmemopen(text, sizeof text, "w");
  assert_non_null(m);
  rc_rare_print(&s, &c, m);
  rc_rare_json(&s, &c, m);
  assert_int_equal(fclose(m), 0);
  assert_non_null(strstr(text, "failure probability p not estimated (g <= 0 not reached)\n"));
  char want[128];
  snprintf(want, sizeof want, "  p <= P(g <= %.4g) = ", s.r.bound_threshold);
  assert_non_null(strstr(text, want));
  assert_non_null(strstr(text, "the run supports p <= "));
  assert_null(strstr(text, "p = 0"));
  assert_null(strstr(text, "CoV inf"));
  assert_non_null(strstr(text, "\"p\": null, \"cov\": null"));
  assert_non_null(strstr(text, "\"ci\": null, \"upper_bound\": {\"threshold\": "));
  const double b_threshold = s.r.bound_threshold;
  rc_rare_study_free(&s);
  /* the database keeps p = 0 and the interval 0 .. the bound's upper end */
  rc_rare_store *st;
  rc_diag d;
  assert_int_equal(rc_rare_store_open(path, NULL, &st, &d), RC_OK);
  char *p = rc_rare_store_get(st, "p"), *lo = rc_rare_store_get(st, "lo95");
  assert_string_equal(p, "0");
  assert_string_equal(lo, "0");
  free(p), free(lo);
  /* and the threshold of the bound (what tells a reader hi95 is that bound) */
  char *bt = rc_rare_store_get(st, "bound_threshold");
  assert_non_null(bt);
  assert_true(strtod(bt, NULL) == b_threshold);
  free(bt);
  rc_rare_store_close(st);
}

/* the estimate's provenance in rare_meta: the parameter file's text as it is on
 * disk (byte for byte, as a sweep's run table), the seed, N, failure set,
 * overrides and build flags the run was given */
static void test_provenance(void **state) {
  rc_fx *fx = *state;
  char path[128];
  rc_rare_config c = rc_cfg(fx, "prov.db", path, sizeof path);
  c.opts.max_levels = 1;
  c.opts.seed = 977;
  const char *sets[] = {"clutch_drag.mu_cd=0.03"};
  c.sets = sets;
  c.n_sets = 1;
  c.build_flags = "Release -O2";
  rc_rare_study s;
  rc_run_ok(&c, &s);
  rc_rare_study_free(&s);
  FILE *f = fopen(RC_RARE_FILE, "rb");
  assert_non_null(f);
  static char want[1 << 16];
  size_t n = fread(want, 1, sizeof want - 1, f);
  fclose(f);
  want[n] = '\0';
  assert_true(n > 100);
  rc_rare_store *st;
  rc_diag d;
  assert_int_equal(rc_rare_store_open(path, NULL, &st, &d), RC_OK);
  static const char *const kv[][2] = {{"param_file", RC_RARE_FILE}, {"seed", "977"},
                                      {"n_level", "100"},           {"failures", "SYNC_FAIL"},
                                      {"overrides", "clutch_drag.mu_cd=0.03\n"},
                                      {"build_flags", "Release -O2"}, {"version", "test"}};
  for (size_t k = 0; k < sizeof kv / sizeof kv[0]; k++) {
    char *v = rc_rare_store_get(st, kv[k][0]);
    assert_non_null(v);
    assert_string_equal(v, kv[k][1]);
    free(v);
  }
  char *text = rc_rare_store_get(st, "param_text");
  assert_non_null(text);
  assert_string_equal(text, want);
  free(text);
  char *opts = rc_rare_store_get(st, "options");
  assert_non_null(opts);
  assert_non_null(strstr(opts, "n_level 100 "));
  assert_non_null(strstr(opts, "seed 977 failures SYNC_FAIL --set clutch_drag.mu_cd=0.03"));
  free(opts);
  rc_rare_store_close(st);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_threads, rc_setup, rc_teardown),
      cmocka_unit_test_setup_teardown(test_resume, rc_setup, rc_teardown),
      cmocka_unit_test_setup_teardown(test_blocking_warning, rc_setup, rc_teardown),
      cmocka_unit_test_setup_teardown(test_states_reproduce, rc_setup, rc_teardown),
      cmocka_unit_test_setup_teardown(test_failure_set, rc_setup, rc_teardown),
      cmocka_unit_test_setup_teardown(test_not_reached, rc_setup, rc_teardown),
      cmocka_unit_test_setup_teardown(test_provenance, rc_setup, rc_teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

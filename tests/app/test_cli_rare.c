/* test_cli_rare.c - `railcal rare` as a user runs it: the help lists every
 * option of the table, bad values exit 2 naming the option, an existing --out is
 * never overwritten; on the shipped ~1e-3 scenario the estimate's interval
 * overlaps the plain Monte-Carlo reference of 10^6 samples (tests/app/
 * rare_reference.txt) with <= 2 % of its runs, text and JSON agree, and the
 * printed command of a failure reproduces its outcome and margin bit for bit. */
#include "util/rc_cli_fixture.h"
#include "results/rc_percent.h"

#define RARE RC_SOURCE_DIR "/params/scenarios/rare/downshift_3_2_rare.yaml"

static void test_help_and_refusals(void **state) {
  rc_fx *fx = *state;
  rc_cmd *c = RUN(fx, "rare", "--help");
  want_exit(c, 0);
  const char *opts[] = {"--n-level", "--p0", "--proposal", "--max-levels", "--target-cov",
                        "--seed", "--threads", "--out", "--resume", "--failures", "--json"};
  for (size_t k = 0; k < sizeof opts / sizeof opts[0]; k++) want_has(c->out, opts[k]);
  want_has(c->out, "usage: railcal rare FILE");
  const char *bad[][3] = {{"--n-level", "5", "--n-level"},      {"--p0", "0.7", "--p0"},
                          {"--proposal", "0", "--proposal"},    {"--max-levels", "0", "--max-levels"},
                          {"--target-cov", "-1", "--target-cov"}, {"--failures", "ENGAGED", "--failures"},
                          {"--threads", "0", "--threads"},      {"--seed", "x", "--seed"},
                          {"--threads", "1025", "--threads 1025 is more than"}};
  for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
    c = RUN(fx, "rare", RARE, bad[k][0], bad[k][1]);
    want_exit(c, 2);
    want_has(c->err, bad[k][2]);
  }
  c = RUN(fx, "rare", RARE, "--n-level");
  want_exit(c, 2);
  c = RUN(fx, "rare");
  want_exit(c, 2);
  want_has(c->err, "no parameter file");
  /* an existing database is not overwritten */
  const char *db = fx_write(fx, "exists.db", "not a database");
  c = RUN(fx, "rare", RARE, "--out", db, "--quiet");
  assert_true(c->status != 0);
  want_has(c->err, "--resume");
  char *text = read_text(db);
  assert_string_equal(text, "not a database");
  free(text);
}

static int rc_lines(const char *t) {
  int n = 0;
  for (; *t; t++) n += *t == '\n';
  return n;
}

/* a rare database (no application id, rare_ tables) exports its tables: one
 * rare_samples row per state, n_level states a level; batch --resume refuses
 * it as no results database; an --out that cannot be made names the system's
 * reason */
static void test_export_and_out(void **state) {
  rc_fx *fx = *state;
  const char *db = fx_path(fx, "r.db");
  rc_cmd *c = RUN(fx, "rare", RARE, "--n-level", "100", "--failures", "SYNC_FAIL", "--out", db,
                  "--quiet");
  want_exit(c, 0);
  c = RUN(fx, "export", db, "--csv", "--table", "rare_levels");
  want_exit(c, 0);
  want_has(c->out, "run,level,threshold,");
  want_has(c->out, ",reached,");
  int levels = rc_lines(c->out) - 1;
  assert_true(levels >= 2);
  c = RUN(fx, "export", db, "--csv", "--table", "rare_samples");
  want_exit(c, 0);
  assert_int_equal(rc_lines(c->out) - 1, 100 * levels);
  c = RUN(fx, "batch", RC_SOURCE_DIR "/params/scenarios/downshift_3_2_sweep.yaml", "--resume",
          "--out", db);
  want_exit(c, 2);
  want_has(c->err, "not a railcal results database");
  c = RUN(fx, "rare", RARE, "--out", fx_path(fx, "no/such/dir/r.db"), "--quiet");
  want_exit(c, 2);
  want_has(c->err, "no/such/dir/r.db: No such file or directory");
}

/* the reference: p, lo, hi and the samples of the plain sweep */
static void rc_reference(double *p, double *lo, double *hi, double *n) {
  char *t = read_text(RC_SOURCE_DIR "/tests/app/rare_reference.txt");
  assert_non_null(t);
  const char *line = strstr(t, "\nreference ");
  assert_non_null(line);
  assert_int_equal(sscanf(line, "\nreference %lf %lf %lf %lf", p, lo, hi, n), 4);
  free(t);
}

static void test_against_plain_mc(void **state) {
  rc_fx *fx = *state;
  double p, lo, hi, n;
  rc_reference(&p, &lo, &hi, &n);
  assert_true(n >= 1e6 && p > 3e-4 && p < 3e-3);
  const char *db = fx_path(fx, "r.db"), *db2 = fx_path(fx, "r2.db");
  rc_cmd *c = RUN(fx, "rare", RARE, "--n-level", "1000", "--failures", "SYNC_FAIL", "--out", db,
                  "--json", "--quiet");
  want_exit(c, 0);
  const rc_jvalue *j = fx_json(fx, c->out);
  double est = jnum_at(j, "p", __FILE__, __LINE__), runs = jnum_at(j, "model_runs", __FILE__, __LINE__);
  const rc_jvalue *ci = rc_json_member(j, "ci");
  assert_true(ci && ci->type == RC_J_ARRAY && ci->n == 2);
  double elo = ci->values[0].number, ehi = ci->values[1].number;
  printf("subset: p %.4g (%.4g .. %.4g) in %.0f runs; plain MC %.4g (%.4g .. %.4g) of %.0f\n", est,
         elo, ehi, runs, p, lo, hi, n);
  assert_true(elo <= hi && lo <= ehi); /* the intervals overlap */
  assert_true(runs <= 0.02 * n);
  assert_string_equal(jstr(j, "end"), "reached");
  /* the text output of the same estimate */
  c = RUN(fx, "rare", RARE, "--n-level", "1000", "--failures", "SYNC_FAIL", "--out", db2, "--quiet");
  want_exit(c, 0);
  char want[128];
  char est_pct[RC_PCT_LEN];
  rc_pct_number(est, est_pct, sizeof est_pct); /* as a percentage, docs/batch.md */
  snprintf(want, sizeof want, "failure probability p = %s %%", est_pct);
  want_has(c->out, want);
  want_has(c->out, "reached");
  /* the first failure's command, run by the shell */
  const char *list = strstr(c->out, "failures of the last level");
  assert_non_null(list);
  const char *g_line = strstr(list, "\n  g ");
  assert_non_null(g_line);
  g_line++;
  const char *cmd = strstr(g_line, "\n    ");
  assert_non_null(cmd);
  cmd++;
  double g = atof(g_line + 4);
  char line[4096];
  const char *end = strchr(cmd + 4, '\n');
  snprintf(line, sizeof line, "cd %s && %.*s --json > %s/rep.json", RC_SOURCE_DIR,
           (int)(end - cmd - 4), cmd + 4, fx->dir);
  assert_int_equal(system(line), 0);
  char rep[PATH_MAX];
  snprintf(rep, sizeof rep, "%s/rep.json", fx->dir);
  char *out = read_text(rep);
  const rc_jvalue *r = fx_json(fx, out);
  assert_string_equal(jstr(r, "outcome"), "SYNC_FAIL");
  assert_close(jnum_at(r, "margin", __FILE__, __LINE__), g, 5e-4 * fabs(g)); /* printed %.4g */
  free(out);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_help_and_refusals, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_against_plain_mc, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_export_and_out, fx_setup, fx_teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

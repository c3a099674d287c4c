/* test_tune_rare.c - validation.rare (optimize/rc_tune_rare.c) through the railcal
 * command: the keys and their errors (file:line:key, exit 2), a small tune whose
 * rare-event estimate equals `railcal rare` of the tuned overlay bit for bit (same
 * seed and N), the text and JSON fields, the report's section, and a tune without
 * validation.rare that has none of it. */
#include <stdlib.h>
#include <string.h>

#include "util/rc_cli_fixture.h"

#define RC_RARE_FILE RC_SOURCE_DIR "/params/scenarios/rare/downshift_3_2_rare.yaml"

/* a tune of one gain, 4 evaluations, with the tune: lines rare (after validation:) */
static const char *tune_file(rc_fx *fx, const char *name, const char *rare) {
  char text[4096];
  snprintf(text, sizeof text,
           "base: %s\n"
           "tune:\n"
           "  algorithm: COBYLA\n"
           "  maxeval: 4\n"
           "  samples: 16\n"
           "  validation:\n"
           "    samples: 32\n"
           "%s"
           "  tunables:\n"
           "    controller.presync.Kp: {lower: 40, upper: 60}\n",
           RC_RARE_FILE, rare);
  return fx_write(fx, name, text);
}

/* params check of a file with a bad rare key: exit 2 naming file, line and key */
static void want_refused(rc_fx *fx, const char *rare, int line, const char *key,
                         const char *what) {
  const char *f = tune_file(fx, "bad.yaml", rare);
  rc_cmd *c = RUN(fx, "params", "check", f);
  want_exit(c, 2);
  assert_true(has_location(c->err, f, line));
  want_has(c->err, key);
  want_has(c->err, what);
}

static void test_keys(void **state) {
  rc_fx *fx = *state;
  rc_cmd *c = RUN(fx, "params", "keys", "tune");
  want_exit(c, 0);
  static const char *const keys[] = {"`validation.rare`", "`validation.rare.n_level`",
                                     "`validation.rare.p0`", "`validation.rare.proposal`",
                                     "`validation.rare.max_levels`", "`validation.rare.target_cov`",
                                     "`validation.rare.seed`", "`validation.rare.failures`"};
  for (size_t k = 0; k < sizeof keys / sizeof keys[0]; k++) want_has(c->out, keys[k]);
  /* good: the defaults, a mapping of keys, none */
  const char *ok[] = {"    rare: {}\n", "    rare: {n_level: 100, p0: 0.2, failures: SYNC_FAIL}\n",
                      "    rare: none\n"};
  for (int k = 0; k < 3; k++) want_exit(RUN(fx, "params", "check", tune_file(fx, "ok.yaml", ok[k])), 0);
  /* bad values, each at its line (the rare: line is line 8) */
  want_refused(fx, "    rare: {p0: 0.7}\n", 8, "tune.validation.rare.p0", "outside its range");
  want_refused(fx, "    rare: {n_level: 5}\n", 8, "tune.validation.rare.n_level", "10 .. 16777216");
  want_refused(fx, "    rare: {max_levels: 41}\n", 8, "tune.validation.rare.max_levels", "1 .. 40");
  want_refused(fx, "    rare: {failures: ENGAGED}\n", 8, "tune.validation.rare.failures",
               "is no failure outcome");
  want_refused(fx, "    rare: {seed: -1}\n", 8, "tune.validation.rare.seed", "outside its range");
  want_refused(fx, "    rare: 3\n", 8, "tune.validation.rare", "is not a mapping");
  want_refused(fx, "    rare:\n      bogus: 1\n", 9, "tune.validation.rare.bogus", "unknown key");
}

/* the JSON member key of o as a number, bit for bit equal in a and b */
static void want_same_number(const rc_jvalue *a, const rc_jvalue *b, const char *key) {
  double x = jnum_at(a, key, __FILE__, __LINE__), y = jnum_at(b, key, __FILE__, __LINE__);
  if (memcmp(&x, &y, sizeof x) != 0) {
    print_error("%s: %.17g (tune) vs %.17g (railcal rare)\n", key, x, y);
    fail();
  }
}

static void test_estimate(void **state) {
  rc_fx *fx = *state;
  const char *f = tune_file(fx, "tune.yaml",
                            "    rare: {n_level: 100, failures: SYNC_FAIL, seed: 3}\n");
  const char *out = fx_path(fx, "tuned.yaml"), *db = fx_path(fx, "tune.db");
  rc_cmd *c = RUN(fx, "tune", f, "--out", out, "--db", db, "--json", "--quiet", "--threads", "2");
  want_exit(c, 0);
  const rc_jvalue *j = fx_json(fx, c->out);
  const rc_jvalue *t = rc_json_member(j, "validation_rare");
  assert_non_null(t);
  assert_int_equal(t->type, RC_J_OBJECT);
  assert_true(jnum_at(t, "p", __FILE__, __LINE__) > 0);
  assert_int_equal((int)jnum_at(t, "n_level", __FILE__, __LINE__), 100);
  assert_int_equal((int)jnum_at(t, "seed", __FILE__, __LINE__), 3);
  const rc_jvalue *cmd = rc_json_member(t, "command");
  assert_non_null(cmd);
  want_has(cmd->string, " rare ");
  want_has(cmd->string, "--n-level 100 --p0 0.1 --proposal 1 --max-levels 20 --target-cov 0 --seed 3 "
                   "--failures SYNC_FAIL");
  /* railcal rare of the overlay with the same options, one thread: the same estimate */
  const char *check = fx_path(fx, "check.db");
  c = RUN(fx, "rare", out, "--n-level", "100", "--p0", "0.1", "--proposal", "1", "--max-levels",
          "20", "--target-cov", "0", "--seed", "3", "--failures", "SYNC_FAIL", "--out", check,
          "--json", "--quiet", "--threads", "1");
  want_exit(c, 0);
  const rc_jvalue *r = fx_json(fx, c->out);
  static const char *const same[] = {"p", "cov", "cov_max", "cov_lineage", "dof", "model_runs",
                                     "runs"};
  for (size_t k = 0; k < sizeof same / sizeof same[0]; k++) want_same_number(t, r, same[k]);
  const rc_jvalue *ci_t = rc_json_member(t, "ci"), *ci_r = rc_json_member(r, "ci");
  assert_non_null(ci_t);
  assert_non_null(ci_r);
  assert_int_equal(ci_t->n, 2);
  for (int k = 0; k < 2; k++)
    assert_memory_equal(&ci_t->values[k].number, &ci_r->values[k].number, sizeof(double));
  assert_true(ci_t->values[0].number <= jnum_at(t, "p", __FILE__, __LINE__));
  assert_true(ci_t->values[1].number >= jnum_at(t, "p", __FILE__, __LINE__));
  /* every level as railcal rare's, counted in the levels of the tune's estimate */
  const rc_jvalue *lv = rc_json_member(r, "levels");
  assert_non_null(lv);
  assert_int_equal((int)jnum_at(t, "levels", __FILE__, __LINE__), lv->n);
  /* the blocking assumption over the runs of the levels, as railcal rare says it
   * (Table 2's cone and chamfer: blocking_safety < 1, docs/model.md) */
  const rc_jvalue *wt = rc_json_member(t, "warnings"), *wr = rc_json_member(r, "warnings");
  assert_non_null(wt);
  assert_non_null(wr);
  assert_int_equal(wr->n, 1);
  assert_int_equal(wt->n, 1);
  assert_string_equal(jstr(&wt->values[0], "kind"), "blocking_assumption");
  static const char *const bkeys[] = {"n", "min", "max"};
  for (size_t k = 0; k < 3; k++) want_same_number(&wt->values[0], &wr->values[0], bkeys[k]);
  assert_string_equal(jstr(&wt->values[0], "message"), jstr(&wr->values[0], "message"));

  /* the text: the estimate next to the validation sweep, with its command */
  const char *out2 = fx_path(fx, "tuned2.yaml");
  c = RUN(fx, "tune", f, "--out", out2, "--quiet");
  want_exit(c, 0);
  want_has(c->out, "rare-event validation (validation.rare): subset simulation of ");
  want_has(c->out, "failure probability p = ");
  want_has(c->out, "(95 % interval ");
  want_has(c->out, "reproduce: ");
  want_has(c->out, "\nwarning: blocking_safety T_c/T_I < 1 in ");
  want_has(c->out, " runs of the levels (");
  /* without --db: its own database beside the overlay, refused when it exists */
  want_has(c->out, "tuned2_rare.db");
  c = RUN(fx, "tune", f, "--out", out2, "--quiet", "--force");
  want_exit(c, 2);
  want_has(c->err, "tuned2_rare.db");
  want_has(c->err, "exists");

  /* the report of the tune database: the tune's rare section and the levels */
  const char *rep = fx_path(fx, "rep");
  c = RUN(fx, "report", db, "--out", rep);
  want_exit(c, 0);
  char html[PATH_MAX];
  snprintf(html, sizeof html, "%s/report.html", rep);
  char *page = read_text(html);
  assert_non_null(page);
  want_has(page, "Rare-event validation of the tuned gains");
  want_has(page, "<section id=\"rare\"");
  want_has(page, "--n-level 100 --p0 0.1");
  assert_true(strstr(page, "Before and after") < strstr(page, "Rare-event validation"));
  free(page);
}

/* without validation.rare: no estimate, no member, no section */
static void test_off(void **state) {
  rc_fx *fx = *state;
  const char *f = tune_file(fx, "off.yaml", "");
  const char *db = fx_path(fx, "off.db");
  rc_cmd *c = RUN(fx, "tune", f, "--out", fx_path(fx, "off_t.yaml"), "--db", db, "--json",
                  "--quiet");
  want_exit(c, 0);
  assert_null(strstr(c->out, "validation_rare"));
  const char *rep = fx_path(fx, "off_rep");
  want_exit(RUN(fx, "report", db, "--out", rep), 0);
  char html[PATH_MAX];
  snprintf(html, sizeof html, "%s/report.html", rep);
  char *page = read_text(html);
  assert_non_null(page);
  assert_null(strstr(page, "Rare-event validation"));
  assert_null(strstr(page, "<section id=\"rare\""));
  free(page);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_keys, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_estimate, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_off, fx_setup, fx_teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

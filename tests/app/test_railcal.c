/* test_railcal.c - the railcal command line (app/), run as a separate process.
 *
 * Every test runs the built executable (RC_RAILCAL_EXE) with fork/exec, stdout and
 * stderr captured in mkstemp files of a per-test mkdtemp directory, stdin from
 * /dev/null and the source dir as working directory, and checks the exit status,
 * the messages and the output (SPEC sections 6, 7 and Appendix A). */
#include <ctype.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include "util/rc_cli_fixture.h"

#define RC_PI 3.14159265358979323846

#define SCENARIOS RC_SOURCE_DIR "/params/scenarios/"
#define DOWNSHIFT SCENARIOS "downshift_3_2_supervisor.yaml"

/* the shipped scenarios */
static const char *const scenario_files[] = {
    SCENARIOS "downshift_3_2_supervisor.yaml", SCENARIOS "downshift_3_2_single_pi.yaml",
    SCENARIOS "upshift_2_3_supervisor.yaml",   SCENARIOS "upshift_2_3_single_pi.yaml",
    SCENARIOS "upshift_2_3_sync_free.yaml",
};
#define N_SCENARIOS ((int)(sizeof scenario_files / sizeof scenario_files[0]))

/* the keys of `railcal sim --json` (SPEC section 6, README) */
static const char *const json_keys[] = {
    "outcome",    "t_engage",         "t_p1",     "t_p2",       "t_p3",
    "t_fly",      "t_p4",             "t_stall",  "t_override", "F_peak",
    "v_ring",     "v_gear",           "w_lockin", "dw_peak_p4", "E_f",
    "P_f_peak",   "blocking_safety",  "index_margin", "index_margin_min", "t_wait",
    "margin",
};
#define N_JSON_KEYS ((int)(sizeof json_keys / sizeof json_keys[0]))

/* ---- the JSON reader itself ---- */

/* the reader accepts JSON and refuses everything else, trailing garbage included */
static void test_json_reader_is_strict(void **state) {
  (void)state;
  rc_jvalue v;
  char err[256];
  assert_int_equal(rc_json_parse(" {\"a\": -1.5e+2, \"b\": {\"c\": null, \"d\": true},"
                                 " \"e\": \"x\\\"\\u00e9\\ud83d\\ude00\", \"f\": false,"
                                 " \"g\": 0} \n",
                                 &v, err, sizeof err),
                   0);
  assert_int_equal(v.type, RC_J_OBJECT);
  assert_int_equal(v.n, 5);
  assert_true(rc_json_member(&v, "a")->number == -150.0);
  assert_int_equal(rc_json_member(rc_json_member(&v, "b"), "c")->type, RC_J_NULL);
  assert_int_equal(rc_json_member(rc_json_member(&v, "b"), "d")->type, RC_J_TRUE);
  assert_string_equal(rc_json_member(&v, "e")->string, "x\"\xc3\xa9\xf0\x9f\x98\x80");
  assert_int_equal(rc_json_member(&v, "f")->type, RC_J_FALSE);
  assert_null(rc_json_member(&v, "h"));
  rc_json_free(&v);

  static const char *const bad[] = {
      "",           "{",              "{\"a\": 1} x",     "{\"a\": 1}{}",   "{\"a\": 1,}",
      "{\"a\": 01}", "{\"a\": 1.}",    "{\"a\": .5}",      "{\"a\": +1}",    "{\"a\": -}",
      "{\"a\": NaN}", "{\"a\": 1e}",   "{'a': 1}",         "{\"a\" 1}",      "{a: 1}",
      "{\"a\": nul}", "{\"a\": \"\x01\"}", "{\"a\": \"\\x\"}", "{\"a\": \"b}", "{\"a\": 1, \"a\": 2}",
      "{\"a\": \"\\ud800\"}", "{\"a\": 1}}", "{\"a\": [1,]}", "{\"a\": 1} //",
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    if (rc_json_parse(bad[i], &v, err, sizeof err) == 0) {
      print_error("accepted invalid JSON \"%s\"\n", bad[i]);
      fail();
    }
    assert_true(err[0] != '\0');
  }
}

/* ---- 1. the summary ---- */

/* the default downshift engages; the summary has the outcome and every phase
 * time in ms, and agrees with the JSON to the 4 digits it prints */
static void test_sim_summary(void **state) {
  rc_fx *fx = *state;
  rc_cmd *c = RUN(fx, "sim", DOWNSHIFT);
  want_exit(c, 0);
  want_empty(c->err);
  want_has(c->out, "railcal sim " DOWNSHIFT "\n");
  want_has(c->out, "gears 3 -> 2, z = 2 mm");
  want_has(c->out, " ms     command -> engaged\n");

  /* a neutral run's time ends at x = 0, and its label says so (model.md 9.2) */
  rc_cmd *nc = RUN(fx, "sim", DOWNSHIFT, "--set", "scenario.command=neutral");
  want_exit(nc, 0);
  want_has(nc->out, "NEUTRAL\n");
  want_has(nc->out, " ms     command -> neutral (x = 0)\n");
  assert_null(strstr(nc->out, "command -> engaged"));

  char unit[32], outcome[32] = "";
  const char *at = line_starting(c->out, "  outcome ");
  assert_non_null(at);
  assert_int_equal(sscanf(at, "%*s %31s", outcome), 1);
  assert_string_equal(outcome, "ENGAGED");

  const char *phases = line_starting(c->out, "phases\n");
  const char *metrics = line_starting(c->out, "metrics\n");
  assert_non_null(phases);
  assert_non_null(metrics);
  assert_true(phases < metrics);

  const rc_jvalue *j = fx_json(fx, SIM_JSON(fx, "sim", DOWNSHIFT, "--json")->out);
  static const char *const times[] = {"t_engage", "t_p1",    "t_p2",      "t_p3",
                                      "t_fly",    "t_p4",    "t_stall",   "t_override"};
  for (size_t i = 0; i < sizeof times / sizeof times[0]; i++) {
    double ms = summary_value(c->out, times[i], unit, sizeof unit);
    assert_string_equal(unit, "ms");
    double want = 1e3 * jnum(j, times[i]);
    assert_close(ms, want, 5e-4 * fabs(want));
    /* every phase of an engagement takes time */
    if (i < 6) assert_true(ms > 0);
  }
  /* the phase lines sit under "phases", the metrics under "metrics" */
  assert_true(line_starting(phases, "  t_p1 ") < metrics);
  assert_true(line_starting(phases, "  t_p4 ") < metrics);

  static const struct {
    const char *name, *unit;
  } units[] = {{"F_peak", "N"},        {"v_ring", "mm/s"},       {"v_gear", "mm/s"},
               {"w_lockin", "rad/s"},  {"dw_peak_p4", "rad/s"},  {"E_f", "J"},
               {"P_f_peak", "W"},      {"blocking_safety", "-"}, {"index_margin", "-"},
               {"index_margin_min", "-"}};
  for (size_t i = 0; i < sizeof units / sizeof units[0]; i++) {
    double v = summary_value(metrics, units[i].name, unit, sizeof unit);
    assert_string_equal(unit, units[i].unit);
    assert_true(isfinite(v));
  }
}

/* ---- 2. JSON ---- */

/* one object with exactly the SPEC keys; phase times add up to t_engage; sync of
 * the order of 100 ms; the blocking safety of Table 2 */
static void test_sim_json(void **state) {
  rc_fx *fx = *state;
  const rc_jvalue *j = fx_json(fx, SIM_JSON(fx, "sim", DOWNSHIFT, "--json")->out);

  /* exactly the keys (the reader refuses duplicates) */
  for (int i = 0; i < N_JSON_KEYS; i++)
    if (!rc_json_member(j, json_keys[i])) {
      print_error("JSON key \"%s\" is missing\n", json_keys[i]);
      fail();
    }
  assert_int_equal(j->n, N_JSON_KEYS);
  for (int i = 0; i < j->n; i++) {
    rc_jtype want = strcmp(j->keys[i], "outcome") == 0 ? RC_J_STRING : RC_J_NUMBER;
    if (j->values[i].type != want && j->values[i].type != RC_J_NULL) {
      print_error("JSON key \"%s\" has the wrong type\n", j->keys[i]);
      fail();
    }
  }
  assert_string_equal(jstr(j, "outcome"), "ENGAGED");

  double sum = jnum(j, "t_p1") + jnum(j, "t_p2") + jnum(j, "t_p3") + jnum(j, "t_fly") +
               jnum(j, "t_p4");
  assert_close(sum, jnum(j, "t_engage"), 1e-9);
  assert_true(jnum(j, "t_p2") >= 0.03 && jnum(j, "t_p2") <= 0.3);

  /* Table 2: T_c/T_I = (mu_solid R_c / sin alpha_c) / (R_sl (1 - mu_ch tan beta) /
   * (mu_ch + tan beta)) with mu_solid 0.09, R_c 0.041 m, alpha_c 8 deg, R_sl
   * 0.05 m, mu_ch 0.08, beta 45 deg */
  double tb = tan(45.0 * RC_PI / 180.0);
  double tc = 0.09 * 0.041 / sin(8.0 * RC_PI / 180.0);
  double ti = 0.05 * (1.0 - 0.08 * tb) / (0.08 + tb);
  assert_rel(jnum(j, "blocking_safety"), tc / ti, 1e-9);
  assert_close(jnum(j, "blocking_safety"), 0.6225, 1e-4);

  /* z = 2 mm meets the chamfers: a margin; z = 0 passes without contact: null */
  assert_true(jnum(j, "index_margin") > 0);
  const rc_jvalue *z0 =
      fx_json(fx, SIM_JSON(fx, "sim", DOWNSHIFT, "--set", "scenario.z=0", "--json")->out);
  assert_string_equal(jstr(z0, "outcome"), "ENGAGED");
  want_jnull(z0, "index_margin");
  want_jnull(z0, "index_margin_min");
  assert_true(jnum(z0, "t_p4") < jnum(j, "t_p4"));
}

/* the blocking-assumption warning of the batch summary and the report, in sim's
 * summary: the default downshift's T_c/T_I is 0.6225 < 1 (Table 2, above) with
 * enforce_blocking true, so the line is there, once, after the metrics; not with
 * enforce_blocking false, nor where the cone holds the ring (mu_solid 0.2:
 * T_c/T_I = 0.6225 * 0.2 / 0.09 = 1.383 > 1); never in the JSON nor the trace */
static void test_sim_blocking_warning(void **state) {
  rc_fx *fx = *state;
  double tb = tan(45.0 * RC_PI / 180.0);
  double ratio = (0.09 * 0.041 / sin(8.0 * RC_PI / 180.0)) / (0.05 * (1.0 - 0.08 * tb) / (0.08 + tb));
  char want[400];
  snprintf(want, sizeof want,
           "\nwarning: blocking_safety T_c/T_I = %.4g < 1 in this run: there the "
           "ring cannot block, only synchronizer.enforce_blocking: true assumes it does "
           "(false: EARLY_UNBLOCK, a clash); see docs/model.md \"The blocking assumption\"\n",
           ratio);
  assert_non_null(strstr(want, "= 0.6225 < 1 in this run"));
  const char *trace = fx_path(fx, "w.csv");
  rc_cmd *c = RUN(fx, "sim", DOWNSHIFT, "--trace", trace);
  want_exit(c, 0);
  want_has(c->out, want);
  const char *at = strstr(c->out, want);
  assert_null(strstr(at + strlen(want), "warning:"));
  assert_true(at > strstr(c->out, "  blocking_safety "));
  char *t = read_text(trace);
  assert_non_null(t);
  assert_null(strstr(t, "warning"));
  free(t);
  /* no assumption, or a ring that blocks by itself: no warning */
  c = RUN(fx, "sim", DOWNSHIFT, "--set", "synchronizer.enforce_blocking=false");
  want_exit(c, 0);
  assert_null(strstr(c->out, "warning"));
  /* a steeper blocking chamfer (beta 60 deg): T_I = F 0.05 (1 - 0.08 tan 60)/(0.08 +
   * tan 60) = F 0.02377 m against T_c = F 0.02651 m, factor 1.115 (a higher
   * mu_solid cannot: above tan(alpha_c) = 0.1405 the cone self-locks and is refused) */
  c = RUN(fx, "sim", DOWNSHIFT, "--set", "synchronizer.beta=60");
  want_exit(c, 0);
  assert_null(strstr(c->out, "warning"));
  want_has(c->out, "1.115");
  /* the JSON stays one object of the metrics */
  c = RUN(fx, "sim", DOWNSHIFT, "--json");
  want_exit(c, 0);
  assert_null(strstr(c->out, "warning"));
  assert_int_equal(fx_json(fx, c->out)->n, N_JSON_KEYS);
}

/* --sample / --seed pick only the sensor noise: without noise (sigma_x = 0) a
 * note on stderr says they change nothing, and the result is the nominal run's;
 * with noise they are used, and no note */
static void test_sim_sample_without_noise(void **state) {
  rc_fx *fx = *state;
  rc_cmd *nominal = RUN(fx, "sim", DOWNSHIFT, "--json");
  want_exit(nominal, 0);
  want_empty(nominal->err);
  rc_cmd *c = RUN(fx, "sim", DOWNSHIFT, "--sample", "5", "--json");
  want_exit(c, 0);
  want_has(c->err, "note: --sample 5 has no effect here");
  want_has(c->err, "controller.sigma_x = 0");
  want_same(c->out, nominal->out, "sim --sample 5 without noise");
  c = RUN(fx, "sim", DOWNSHIFT, "--seed", "7", "--json");
  want_has(c->err, "note: --seed 7 has no effect here");
  /* noise: the option is used (the stream of sample 5 is not sample 0's) */
  rc_cmd *n0 = RUN(fx, "sim", DOWNSHIFT, "--set", "controller.sigma_x=2e-5", "--json");
  rc_cmd *n5 = RUN(fx, "sim", DOWNSHIFT, "--set", "controller.sigma_x=2e-5", "--sample", "5",
                   "--json");
  want_exit(n5, 0);
  want_empty(n5->err);
  if (strcmp(n0->out, n5->out) == 0) fail_msg("--sample 5 with noise ran sample 0's noise");
}

/* ---- 3. a block-out is a result ---- */

/* no indexing force and a weak override: the sleeve stalls on the chamfer; the
 * command still ran, so the exit code is 0 */
static void test_sim_blockout(void **state) {
  rc_fx *fx = *state;
  rc_cmd *c = SIM_JSON(fx, "sim", DOWNSHIFT, "--set", "controller.index.Kp=0", "--set",
                       "controller.index.Ki=0", "--set", "controller.override.I_override=0.3",
                       "--set", "scenario.z=3", "--json");
  const rc_jvalue *j = fx_json(fx, c->out);
  assert_string_equal(jstr(j, "outcome"), "BLOCKOUT");
  want_jnull(j, "t_engage");
  assert_true(jnum(j, "t_stall") > 0.1); /* outcome.t_block */
  assert_true(jnum(j, "t_p4") >= jnum(j, "t_stall"));

  c = RUN(fx, "sim", DOWNSHIFT, "--set", "controller.index.Kp=0", "--set",
          "controller.index.Ki=0", "--set", "controller.override.I_override=0.3", "--set",
          "scenario.z=3");
  want_exit(c, 0);
  char outcome[32] = "";
  const char *at = line_starting(c->out, "  outcome ");
  assert_non_null(at);
  assert_int_equal(sscanf(at, "%*s %31s", outcome), 1);
  assert_string_equal(outcome, "BLOCKOUT");
}

/* ---- 4. --set ---- */

/* a value with a unit is converted; the same length in mm, "mm" or "cm" is the
 * same run bit for bit */
static void test_set_units(void **state) {
  rc_fx *fx = *state;
  rc_cmd *def = SIM_JSON(fx, "sim", DOWNSHIFT, "--json");
  rc_cmd *fast = SIM_JSON(fx, "sim", DOWNSHIFT, "--set", "scenario.w_cc=2500 rpm", "--json");
  assert_true(strcmp(def->out, fast->out) != 0);
  /* a faster sleeve leaves more speed difference to synchronize */
  assert_true(jnum(fx_json(fx, fast->out), "t_p2") > jnum(fx_json(fx, def->out), "t_p2"));

  rc_cmd *dump = RUN(fx, "params", "dump", DOWNSHIFT, "--set", "scenario.w_cc=2500 rpm");
  want_exit(dump, 0);
  assert_rel(value_after(dump->out, "  w_cc: "), 2500.0 * 2.0 * RC_PI / 60.0, 1e-15);

  want_same(SIM_JSON(fx, "sim", DOWNSHIFT, "--set", "synchronizer.pitch=10mm", "--json")->out,
            def->out, "pitch=10mm vs default");
  want_same(SIM_JSON(fx, "sim", DOWNSHIFT, "--set", "synchronizer.pitch=10 mm", "--json")->out,
            def->out, "pitch=10 mm vs default");
  want_same(SIM_JSON(fx, "sim", DOWNSHIFT, "--set", "synchronizer.pitch=1 cm", "--json")->out,
            def->out, "pitch=1 cm vs default");
  want_same(SIM_JSON(fx, "sim", DOWNSHIFT, "--set", "synchronizer.pitch=10", "--json")->out,
            def->out, "pitch=10 vs default");
  /* and a pitch of 0.01 mm (10 mm read as metres) is a different run */
  assert_true(strcmp(SIM_JSON(fx, "sim", DOWNSHIFT, "--set", "synchronizer.pitch=0.01",
                              "--set", "synchronizer.clearance=0", "--json")->out,
                     def->out) != 0);
}

/* gearbox.ratio.2 sets one element of the map: the target gear's ratio changes
 * the run, reverse's does not */
static void test_set_map_element(void **state) {
  rc_fx *fx = *state;
  rc_cmd *def = SIM_JSON(fx, "sim", DOWNSHIFT, "--json");
  rc_cmd *two = SIM_JSON(fx, "sim", DOWNSHIFT, "--set", "gearbox.ratio.2=2.3", "--json");
  assert_true(strcmp(def->out, two->out) != 0);
  want_same(SIM_JSON(fx, "sim", DOWNSHIFT, "--set", "gearbox.ratio.R=4.5", "--json")->out,
            def->out, "ratio.R=4.5 vs default");

  rc_cmd *dump = RUN(fx, "params", "dump", DOWNSHIFT, "--set", "gearbox.ratio.2=2.3");
  want_exit(dump, 0);
  const char *ratio = line_starting(dump->out, "  ratio: ");
  assert_non_null(ratio);
  want_has(ratio, "{1: 3.14, 2: 2.3, 3: 1.41,");
  want_has(ratio, "R: 4.04}");
}

/* --set=k=v is --set k=v; a later --set wins */
static void test_set_forms(void **state) {
  rc_fx *fx = *state;
  rc_cmd *def = SIM_JSON(fx, "sim", DOWNSHIFT, "--json");
  rc_cmd *sep = SIM_JSON(fx, "sim", DOWNSHIFT, "--set", "scenario.z=0", "--json");
  rc_cmd *eq = SIM_JSON(fx, "sim", DOWNSHIFT, "--set=scenario.z=0", "--json");
  rc_cmd *last = SIM_JSON(fx, "sim", DOWNSHIFT, "--set", "scenario.z=4", "--set=scenario.z=0",
                          "--json");
  assert_true(strcmp(def->out, sep->out) != 0);
  want_same(eq->out, sep->out, "--set=k=v vs --set k=v");
  want_same(last->out, sep->out, "two --set of one key vs the last one");
  /* --set before the file works as well */
  want_same(SIM_JSON(fx, "sim", "--set", "scenario.z=0", DOWNSHIFT, "--json")->out, sep->out,
            "--set before the file");
}

/* a --set without '=' is a usage error that names what was given */
static void test_set_without_equals(void **state) {
  rc_fx *fx = *state;
  static const char *const forms[][2] = {{"--set", "scenario.z"}, {"--set=scenario.z", NULL}};
  for (int i = 0; i < 2; i++) {
    rc_cmd *c = forms[i][1] ? RUN(fx, "sim", DOWNSHIFT, forms[i][0], forms[i][1], "--json")
                            : RUN(fx, "sim", DOWNSHIFT, forms[i][0], "--json");
    want_exit(c, 2);
    want_empty(c->out);
    want_has(c->err, "--set");
    want_has(c->err, "scenario.z");
  }
  /* --set as the last argument */
  rc_cmd *c = RUN(fx, "sim", DOWNSHIFT, "--set");
  want_exit(c, 2);
  want_has(c->err, "--set");
}

/* an unknown key or a bad value in --set exits 2 naming the key */
static void test_set_bad_key_or_value(void **state) {
  rc_fx *fx = *state;
  static const struct {
    const char *assignment, *key;
  } bad[] = {
      {"scenario.nokey=1", "scenario.nokey"},
      {"nosuch.key=1", "nosuch.key"},
      {"gearbox.ratio.9=2", "gearbox.ratio.9"},
      {"synchronizer.m_fork=3 mm", "synchronizer.m_fork"},
      {"synchronizer.m_fork=-1", "synchronizer.m_fork"},
      {"synchronizer.pitch=abc", "synchronizer.pitch"},
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    rc_cmd *c = RUN(fx, "sim", DOWNSHIFT, "--set", bad[i].assignment, "--json");
    want_exit(c, 2);
    want_empty(c->out);
    want_has(c->err, bad[i].key);
  }
  rc_cmd *c = RUN(fx, "params", "check", DOWNSHIFT, "--set", "scenario.nokey=1");
  want_exit(c, 2);
  want_has(c->err, "scenario.nokey");
  c = RUN(fx, "params", "dump", DOWNSHIFT, "--set=scenario.nokey=1");
  want_exit(c, 2);
  want_empty(c->out);
  want_has(c->err, "scenario.nokey");
}

/* ---- 5. parameter errors: exit 2, "FILE:LINE: KEY: ..." on stderr ---- */

/* write name = base: thesis.yaml + body, run `railcal params check` or `railcal
 * sim ... --json` on it, expect exit 2, nothing on stdout and a message that
 * names the file, the line of the first line of body holding mark, and key (only
 * file and line when key is NULL), and also the text also (when not NULL) */
static void want_param_error_at(rc_fx *fx, const char *cmd, const char *name, const char *body,
                                const char *mark, const char *key, const char *also,
                                const char *file, int line) {
  const char *path = fx_write_thesis(fx, name, body);
  char *text = read_text(path);
  assert_non_null(text);
  int bad_line = line_of(text, mark);
  free(text);
  assert_true(bad_line > 1);

  rc_cmd *c = strcmp(cmd, "sim") == 0 ? RUN(fx, "sim", path, "--json")
                                      : RUN(fx, "params", "check", path);
  want_exit_at(c, 2, file, line);
  want_empty_at("stdout", c->out, file, line);
  char where[PATH_MAX + 128];
  if (key)
    snprintf(where, sizeof where, "%s:%d: %s: ", path, bad_line, key);
  else
    snprintf(where, sizeof where, "%s:%d:", path, bad_line);
  want_has_at("stderr", c->err, where, file, line);
  if (also) want_has_at("stderr", c->err, also, file, line);
}
#define want_param_error(fx, cmd, name, body, mark, key, also) \
  want_param_error_at((fx), (cmd), (name), (body), (mark), (key), (also), __FILE__, __LINE__)

/* the shipped files are valid (so the errors below come from the changes) */
static void test_params_check_ok(void **state) {
  rc_fx *fx = *state;
  rc_cmd *c = RUN(fx, "params", "check", RC_SOURCE_DIR "/params/thesis.yaml");
  want_exit(c, 0);
  want_has(c->out, "ok");
  want_empty(c->err);
  for (int i = 0; i < N_SCENARIOS; i++) want_exit(RUN(fx, "params", "check", scenario_files[i]), 0);
  want_exit(RUN(fx, "params", "check", fx_write_thesis(fx, "plain.yaml", "")), 0);
}

static void test_err_unknown_key(void **state) {
  rc_fx *fx = *state;
  const char *body = "synchronizer:\n  m_fork: 0.3\n  m_frok: 0.3\n";
  want_param_error(fx, "check", "unknown_key.yaml", body, "m_frok", "synchronizer.m_frok",
                   "unknown key");
  want_param_error(fx, "sim", "unknown_key_sim.yaml", body, "m_frok", "synchronizer.m_frok",
                   "unknown key");
}

static void test_err_unknown_section(void **state) {
  rc_fx *fx = *state;
  want_param_error(fx, "check", "unknown_section.yaml",
                   "solver: {dt: 1.0e-5}\nsynchroniser:\n  m_fork: 0.3\n", "synchroniser",
                   "synchroniser", "unknown");
  want_param_error(fx, "check", "unknown_subsection.yaml",
                   "controller:\n  presynk:\n    Kp: 40\n", "presynk", "controller.presynk",
                   "unknown");
}

static void test_err_bad_unit(void **state) {
  rc_fx *fx = *state;
  want_param_error(fx, "check", "bad_unit.yaml", "synchronizer:\n  m_fork: \"0.3 furlongs\"\n",
                   "m_fork", "synchronizer.m_fork", "furlongs");
}

static void test_err_wrong_dimension(void **state) {
  rc_fx *fx = *state;
  want_param_error(fx, "check", "wrong_dimension.yaml", "synchronizer:\n  m_fork: \"3 mm\"\n",
                   "m_fork", "synchronizer.m_fork", "mm");
}

static void test_err_malformed_number(void **state) {
  rc_fx *fx = *state;
  want_param_error(fx, "check", "malformed.yaml", "synchronizer:\n  m_fork: abc\n", "m_fork",
                   "synchronizer.m_fork", "not a number");
  want_param_error(fx, "check", "malformed2.yaml", "synchronizer:\n  x_in: 8.0e-3\n  m_fork: 0.3.4\n",
                   "m_fork", "synchronizer.m_fork", NULL);
  want_param_error(fx, "check", "malformed3.yaml", "synchronizer:\n  n_struts: 2.5\n", "n_struts",
                   "synchronizer.n_struts", "whole number");
}

static void test_err_out_of_range(void **state) {
  rc_fx *fx = *state;
  want_param_error(fx, "check", "range.yaml", "synchronizer:\n  m_fork: -0.3\n", "m_fork",
                   "synchronizer.m_fork", "range");
  want_param_error(fx, "sim", "range_sim.yaml", "solver:\n  dt: 0\n", "dt", "solver.dt",
                   "range");
}

/* x_ring >= x_ring_free: the message names both places, the changed one included */
static void test_err_ring_order(void **state) {
  rc_fx *fx = *state;
  /* x_ring_free set too small here: this file's line is the primary location */
  want_param_error(fx, "check", "ring_free.yaml", "synchronizer:\n  x_ring_free: 2.0e-3\n",
                   "x_ring_free", "synchronizer.x_ring_free", "x_ring");

  /* x_ring set up to x_ring_free: the message names this file and line too */
  const char *path = fx_write_thesis(fx, "ring.yaml", "synchronizer:\n  x_ring: 3.5e-3\n");
  rc_cmd *c = RUN(fx, "params", "check", path);
  want_exit(c, 2);
  want_empty(c->out);
  if (!has_location(c->err, path, 3)) {
    print_error("the message does not name %s:3:\n%s", path, c->err);
    fail();
  }
  want_has(c->err, "x_ring");
  want_has(c->err, "x_ring_free");
}

/* (pitch/2 - clearance)/tan(beta) > x_in - x_gear */
static void test_err_geometry(void **state) {
  rc_fx *fx = *state;
  const char *body = "synchronizer:\n  clearance: 0\n";
  want_param_error(fx, "check", "geometry.yaml", body, "clearance", "synchronizer.clearance",
                   "pitch");
  want_param_error(fx, "sim", "geometry_sim.yaml", body, "clearance", "synchronizer.clearance",
                   "x_in");
}

/* the target gear must be on the other shaft */
static void test_err_same_shaft(void **state) {
  rc_fx *fx = *state;
  want_param_error(fx, "check", "same_shaft.yaml",
                   "scenario:\n  current_gear: 3\n  target_gear: 5\n", "target_gear",
                   "scenario.target_gear", "5");
  want_param_error(fx, "sim", "same_shaft_sim.yaml",
                   "scenario:\n  current_gear: 2\n  target_gear: 4\n", "target_gear",
                   "scenario.target_gear", "4");
}

/* a bare off is YAML 1.1's false: the message says to write none */
static void test_err_drag_off(void **state) {
  rc_fx *fx = *state;
  want_param_error(fx, "check", "drag_off.yaml", "clutch_drag: {model: off}\n", "clutch_drag",
                   "clutch_drag.model", "none");
  want_param_error(fx, "sim", "drag_off_block.yaml", "clutch_drag:\n  model: off\n", "model:",
                   "clutch_drag.model", "none");
  /* and none itself is accepted */
  want_exit(RUN(fx, "params", "check",
                fx_write_thesis(fx, "drag_none.yaml", "clutch_drag: {model: none}\n")),
            0);
}

static void test_err_yaml_syntax(void **state) {
  rc_fx *fx = *state;
  want_param_error(fx, "check", "syntax.yaml", "synchronizer:\n m_fork: 0.3\n  x_in: 8e-3\n",
                   "x_in", NULL, "YAML");
  want_param_error(fx, "sim", "syntax_sim.yaml", "synchronizer:\n  m_fork: 0.3\n\tx_in: 8e-3\n",
                   "\tx_in", NULL, "YAML");
}

/* a complete file without base: that lacks one required key */
static void test_err_missing_required(void **state) {
  rc_fx *fx = *state;
  rc_cmd *dump = RUN(fx, "params", "dump", RC_SOURCE_DIR "/params/thesis.yaml");
  want_exit(dump, 0);
  const char *at = line_starting(dump->out, "  m_fork: ");
  assert_non_null(at);
  const char *end = strchr(at, '\n');
  assert_non_null(end);
  size_t len = strlen(dump->out);
  char *text = malloc(len + 1);
  assert_non_null(text);
  memcpy(text, dump->out, (size_t)(at - dump->out));
  strcpy(text + (at - dump->out), end + 1);
  const char *path = fx_write(fx, "missing.yaml", text);
  char where[PATH_MAX + 64];
  snprintf(where, sizeof where, "%s:%d: synchronizer.m_fork: ", path,
           line_of(text, "synchronizer:"));
  free(text);

  /* the complete dump itself is valid */
  want_exit(RUN(fx, "params", "check", fx_write(fx, "complete.yaml", dump->out)), 0);

  rc_cmd *c = RUN(fx, "params", "check", path);
  want_exit(c, 2);
  want_has(c->err, where);
  want_has(c->err, "missing");
  c = RUN(fx, "sim", path, "--json");
  want_exit(c, 2);
  want_empty(c->out);
  want_has(c->err, where);
}

/* a file that does not exist, directly or as a base */
static void test_err_missing_file(void **state) {
  rc_fx *fx = *state;
  const char *path = fx_path(fx, "nothere.yaml");
  rc_cmd *c = RUN(fx, "params", "check", path);
  want_exit(c, 2);
  want_has(c->err, path);
  c = RUN(fx, "sim", path, "--json");
  want_exit(c, 2);
  want_empty(c->out);
  want_has(c->err, path);

  const char *based = fx_write(fx, "based.yaml", "base: nothere.yaml\n");
  c = RUN(fx, "params", "check", based);
  want_exit(c, 2);
  char where[PATH_MAX + 64];
  snprintf(where, sizeof where, "%s:1: base", based);
  want_has(c->err, where);
  want_has(c->err, "nothere.yaml");
}

/* ---- 6. dump round trip ---- */

/* a dump is a parameter file that reproduces the run bit for bit, and dumping
 * it again gives the same text */
static void test_dump_round_trip(void **state) {
  rc_fx *fx = *state;
  static const char z_set[] = "scenario.z=-3.3";
  static const char w_set[] = "scenario.w_oc={t: [0, 0.1, 0.3], v: [150, 140, 120]}";
  for (int i = 0; i < N_SCENARIOS; i++) {
    const char *file = scenario_files[i];
    rc_cmd *dump = RUN(fx, "params", "dump", file, "--set", z_set, "--set", w_set);
    want_exit(dump, 0);
    want_empty(dump->err);
    char name[32];
    snprintf(name, sizeof name, "dump_%d.yaml", i);
    const char *dump_path = fx_write(fx, name, dump->out);
    /* the overrides are in the dump */
    assert_close(value_after(dump->out, "  z: "), -3.3, 1e-15);
    want_has(dump->out, "w_oc: {t: [0, 0.1");

    rc_cmd *from_dump = SIM_JSON(fx, "sim", dump_path, "--json");
    rc_cmd *direct = SIM_JSON(fx, "sim", file, "--set", z_set, "--set", w_set, "--json");
    want_same(from_dump->out, direct->out, file);

    rc_cmd *again = RUN(fx, "params", "dump", dump_path);
    want_exit(again, 0);
    want_same(again->out, dump->out, file);
  }
}

/* a dump of a sweep file holds its spread: section (through the base: chain and
 * a --set spread.* override), so a batch of the dump samples the same inputs and
 * gives the same rows; a held z (scenario.z: none) stays held; a file that
 * spreads nothing gets no section */
static void test_dump_sweep(void **state) {
  rc_fx *fx = *state;
  const char *sweep = RC_SOURCE_DIR "/params/scenarios/downshift_3_2_sweep.yaml";
  static const char wider[] = "spread.clutch_drag.mu_cd=±30%";
  rc_cmd *dump = RUN(fx, "params", "dump", sweep, "--set", wider);
  want_exit(dump, 0);
  want_has(dump->out, "\nspread:");
  want_has(dump->out, "  clutch_drag.mu_cd: \"±30%\"\n");
  want_has(dump->out, "  synchronizer.k_spring: \"±15%\"\n");
  const char *dump_path = fx_write(fx, "sweep_dump.yaml", dump->out);
  const char *a = fx_path(fx, "a.db"), *b = fx_path(fx, "b.db");
  want_exit(RUN(fx, "batch", dump_path, "--samples", "64", "--out", a, "--quiet"), 0);
  want_exit(RUN(fx, "batch", sweep, "--set", wider, "--samples", "64", "--out", b, "--quiet"), 0);
  rc_cmd *ea = RUN(fx, "export", a, "--csv"), *eb = RUN(fx, "export", b, "--csv");
  want_exit(ea, 0);
  want_exit(eb, 0);
  want_has(ea->out, "synchronizer.k_spring"); /* nine inputs, not z alone */
  want_same(ea->out, eb->out, "batch of the dump vs of the file");
  want_same(RUN(fx, "params", "dump", dump_path)->out, dump->out, "dump of the dump");
  /* z held */
  char held[1024];
  snprintf(held, sizeof held, "base: %s\nspread:\n  scenario.z: none\n  clutch_drag.h_cd: ±10%%\n",
           sweep);
  rc_cmd *hd = RUN(fx, "params", "dump", fx_write(fx, "held.yaml", held));
  want_exit(hd, 0);
  want_has(hd->out, "spread:   #");
  want_has(hd->out, "\n  scenario.z: none\n");
  assert_null(strstr(hd->out, "scenario.z: \"uniform"));
  /* nothing spread: no section */
  rc_cmd *plain = RUN(fx, "params", "dump", DOWNSHIFT);
  want_exit(plain, 0);
  assert_null(strstr(plain->out, "\nspread:"));
}

/* values that need all 17 digits (a sum that is not a short decimal, a unit
 * conversion) survive the dump exactly */
static void test_dump_full_precision(void **state) {
  rc_fx *fx = *state;
  const char *sets[] = {"synchronizer.m_fork=0.30000000000000004", "synchronizer.alpha_c=0.14 rad",
                        "scenario.w_oc=1399 rpm"};
  rc_cmd *dump = RUN(fx, "params", "dump", DOWNSHIFT, "--set", sets[0], "--set", sets[1],
                     "--set", sets[2]);
  want_exit(dump, 0);
  assert_true(value_after(dump->out, "  m_fork: ") == 0.1 + 0.2);
  assert_rel(value_after(dump->out, "  alpha_c: "), 0.14 * 180.0 / RC_PI, 1e-15);
  const char *dump_path = fx_write(fx, "precise.yaml", dump->out);
  rc_cmd *from_dump = SIM_JSON(fx, "sim", dump_path, "--json");
  rc_cmd *direct = SIM_JSON(fx, "sim", DOWNSHIFT, "--set", sets[0], "--set", sets[1], "--set",
                            sets[2], "--json");
  want_same(from_dump->out, direct->out, "precise dump vs direct");
  want_same(RUN(fx, "params", "dump", dump_path)->out, dump->out, "dump of the dump");
  /* the test can see a lost digit: alpha_c rounded to 15 digits is another run */
  char rounded[64];
  snprintf(rounded, sizeof rounded, "synchronizer.alpha_c=%.15g",
           value_after(dump->out, "  alpha_c: "));
  assert_true(strcmp(SIM_JSON(fx, "sim", DOWNSHIFT, "--set", sets[0], "--set", rounded, "--set",
                              sets[2], "--json")->out,
                     direct->out) != 0);
}

/* ---- 7. help and usage errors ---- */

/* help goes to stdout, exits 0 and names every option of the command */
static void want_help(rc_fx *fx, const char *const *args, const char *const *options) {
  rc_cmd *c = fx_run(fx, args);
  want_exit(c, 0);
  want_empty(c->err);
  if (strncmp(c->out, "usage: railcal", 14) != 0) {
    print_error("%s: help does not start with usage:\n%s", c->line, c->out);
    fail();
  }
  for (int i = 0; options[i]; i++) want_has(c->out, options[i]);
}

static void test_help_main(void **state) {
  rc_fx *fx = *state;
  static const char *const options[] = {"sim", "params", "check", "dump", "keys", "bench",
                                        "--help", "--version", "exit codes", NULL};
  want_help(fx, (const char *const[]){"--help", NULL}, options);
  want_help(fx, (const char *const[]){"-h", NULL}, options);
  rc_cmd *c = RUN(fx, "--version");
  want_exit(c, 0);
  assert_true(strncmp(c->out, "railcal ", 8) == 0);
}

static void test_help_sim(void **state) {
  rc_fx *fx = *state;
  want_help(fx, (const char *const[]){"sim", "--help", NULL},
            (const char *const[]){"FILE", "--set", "--trace", "--json", "exit codes", NULL});
  /* --help wins over a file and other options */
  want_help(fx, (const char *const[]){"sim", DOWNSHIFT, "--json", "-h", NULL},
            (const char *const[]){"--set", NULL});
}

static void test_help_params(void **state) {
  rc_fx *fx = *state;
  want_help(fx, (const char *const[]){"params", "--help", NULL},
            (const char *const[]){"check", "dump", "keys", "FILE", "--set", NULL});
  want_help(fx, (const char *const[]){"params", "check", "--help", NULL},
            (const char *const[]){"check", NULL});
  want_help(fx, (const char *const[]){"params", "keys", "--help", NULL},
            (const char *const[]){"keys", NULL});
}

/* run railcal args with stdout on /dev/full (a disk that is always full): the
 * exit status, stderr in err */
static int run_to_full(rc_fx *fx, const char *const *args, char *err, size_t size) {
  const char *argv[FX_MAX_ARGS + 2] = {RC_RAILCAL_EXE};
  int argc = 1;
  for (; args[argc - 1]; argc++) argv[argc] = args[argc - 1];
  argv[argc] = NULL;
  char err_path[PATH_MAX];
  snprintf(err_path, sizeof err_path, "%s/full_err_XXXXXX", fx->dir);
  int err_fd = mkstemp(err_path);
  assert_true(err_fd >= 0);
  fflush(NULL);
  pid_t pid = fork();
  assert_true(pid >= 0);
  if (pid == 0) {
    int full = open("/dev/full", O_WRONLY);
    if (full < 0 || dup2(full, 1) < 0 || dup2(err_fd, 2) < 0 || chdir(RC_SOURCE_DIR) != 0)
      _exit(126);
    execv(RC_RAILCAL_EXE, (char *const *)argv);
    _exit(127);
  }
  close(err_fd);
  int ws = 0;
  while (waitpid(pid, &ws, 0) < 0) assert_int_equal(errno, EINTR);
  FILE *f = fopen(err_path, "r");
  assert_non_null(f);
  size_t n = fread(err, 1, size - 1, f);
  err[n] = '\0';
  fclose(f);
  unlink(err_path);
  return WIFEXITED(ws) ? WEXITSTATUS(ws) : 128;
}

/* a long run shows its progress on stderr (here at once: RAILCAL_PROGRESS_AFTER=0
 * instead of 2 s, so that the test stays short); the result is rc_run's, the
 * JSON of the same run without progress; --quiet shows none */
static void test_sim_progress(void **state) {
  rc_fx *fx = *state;
  setenv("RAILCAL_PROGRESS_AFTER", "0", 1);
  rc_cmd *c = RUN(fx, "sim", DOWNSHIFT, "--set", "solver.dt=1e-7", "--json");
  rc_cmd *q = RUN(fx, "sim", DOWNSHIFT, "--set", "solver.dt=1e-7", "--json", "--quiet");
  unsetenv("RAILCAL_PROGRESS_AFTER");
  want_exit(c, 0);
  want_exit(q, 0);
  want_empty(q->err);
  want_has(c->err, "sim: 65536 steps, t = ");
  assert_string_equal(c->out, q->out);
  const rc_jvalue *j = fx_json(fx, c->out);
  assert_string_equal(rc_json_member(j, "outcome")->string, "ENGAGED");
}

/* output lost on a full disk is an exit 1 with a message, for every command */
static void test_stdout_full(void **state) {
  rc_fx *fx = *state;
  if (access("/dev/full", W_OK) != 0) skip();
  const char *db = fx_path(fx, "full.db");
  const char *const *cmds[] = {
      (const char *const[]){"params", "dump", DOWNSHIFT, NULL},
      (const char *const[]){"params", "keys", NULL},
      (const char *const[]){"sim", DOWNSHIFT, "--json", NULL},
      (const char *const[]){"sim", DOWNSHIFT, NULL},
      (const char *const[]){"--help", NULL},
      (const char *const[]){"batch", SCENARIOS "downshift_3_2_sweep.yaml", "--samples", "20",
                            "--threads", "1", "--out", db, "--json", "--quiet", NULL},
  };
  for (size_t i = 0; i < sizeof cmds / sizeof cmds[0]; i++) {
    char err[4096];
    int code = run_to_full(fx, cmds[i], err, sizeof err);
    if (code != 1 || !strstr(err, "cannot write the output to stdout")) {
      print_error("railcal %s %s > /dev/full: exit %d, stderr: %s\n", cmds[i][0],
                  cmds[i][1] ? cmds[i][1] : "", code, err);
      fail();
    }
  }
}

static void test_help_bench(void **state) {
  rc_fx *fx = *state;
  want_help(fx, (const char *const[]){"bench", "--help", NULL},
            (const char *const[]){"FILE", "--runs", "--rounds", "--set", "sample-steps per second",
                                  "scalar", "lanes", NULL});
}

/* every option a command's help names is one the command knows: run alone
 * (no file, no value) it may be refused for that, never as an unknown option */
static void test_help_options_known(void **state) {
  rc_fx *fx = *state;
  static const char *const cmds[][2] = {{"sim", NULL},    {"params", "check"}, {"bench", NULL},
                                        {"batch", NULL},  {"export", NULL},    {"tune", NULL},
                                        {"report", NULL}, {"plot", NULL}};
  for (size_t i = 0; i < sizeof cmds / sizeof cmds[0]; i++) {
    const char *a0 = cmds[i][0], *a1 = cmds[i][1];
    rc_cmd *h = a1 ? RUN(fx, a0, a1, "--help") : RUN(fx, a0, "--help");
    want_exit(h, 0);
    char *text = strdup(h->out);
    assert_non_null(text);
    int n_opts = 0;
    /* option lines: indented, starting with '-'; the names end at the
     * two spaces before the description */
    for (char *line = strtok(text, "\n"); line; line = strtok(NULL, "\n")) {
      char *p = line;
      while (*p == ' ') p++;
      if (p == line || *p != '-') continue;
      char *end = strstr(p, "  ");
      if (end) *end = '\0';
      for (char *o = strstr(p, "--"); o; o = strstr(o + 2, "--")) {
        size_t n = 2;
        while (isalnum((unsigned char)o[n]) || o[n] == '-') n++;
        char opt[64];
        assert_true(n > 2 && n < sizeof opt);
        memcpy(opt, o, n);
        opt[n] = '\0';
        if (strcmp(opt, "--help") == 0) continue;
        rc_cmd *c = a1 ? RUN(fx, a0, a1, opt) : RUN(fx, a0, opt);
        if (strstr(c->err, "unknown option")) {
          print_error("railcal %s%s%s: help names %s, the command refuses it: %s", a0,
                      a1 ? " " : "", a1 ? a1 : "", opt, c->err);
          fail();
        }
        n_opts++;
      }
    }
    assert_true(n_opts >= 1);
    free(text);
    /* the fixture keeps a bounded number of commands: release this command's */
    for (int k = 0; k < fx->n_cmds; k++) {
      free(fx->cmds[k].out);
      free(fx->cmds[k].err);
    }
    fx->n_cmds = 0;
  }
}

/* every command's help lists the help option itself */
static void test_help_lists_help_option(void **state) {
  rc_fx *fx = *state;
  static const char *const cmds[][3] = {{"--help"}, {"sim", "--help"}, {"params", "--help"},
                                        {"bench", "--help"}};
  for (int i = 0; i < 4; i++) {
    rc_cmd *c = cmds[i][1] ? RUN(fx, cmds[i][0], cmds[i][1]) : RUN(fx, cmds[i][0]);
    want_exit(c, 0);
    want_has(c->out, "--help");
  }
}

/* unknown commands, subcommands and options exit 2 and name what was wrong */
static void test_usage_errors(void **state) {
  rc_fx *fx = *state;
  rc_cmd *c = RUN(fx, "bogus");
  want_exit(c, 2);
  want_has(c->err, "bogus");
  want_empty(c->out);
  c = RUN(fx, "--bogus");
  want_exit(c, 2);
  want_has(c->err, "--bogus");
  c = fx_run(fx, (const char *const[]){NULL});
  want_exit(c, 2);
  want_has(c->err, "usage");

  static const char *const cases[][5] = {
      {"sim", DOWNSHIFT, "--bogus", NULL, "--bogus"},
      {"sim", DOWNSHIFT, "--json", "-x", "-x"},
      {"sim", NULL, NULL, NULL, "no parameter file"},
      {"sim", DOWNSHIFT, DOWNSHIFT, NULL, "one parameter file"},
      {"sim", DOWNSHIFT, "--trace", NULL, "--trace"},
      /* the sensor-noise stream: a whole number from 0 to 2^64 - 1, nothing else */
      {"sim", DOWNSHIFT, "--seed", "-3", "--seed needs a whole number from 0 to 18446744073709551615 (2^64 - 1)"},
      {"sim", DOWNSHIFT, "--sample", "", "--sample needs a whole number from 0 to 18446744073709551615 (2^64 - 1)"},
      {"sim", DOWNSHIFT, "--seed", "18446744073709551616", "--seed needs a whole number from 0 to 18446744073709551615 (2^64 - 1)"},
      {"sim", DOWNSHIFT, "--sample", "+5", "--sample needs a whole number from 0 to 18446744073709551615 (2^64 - 1)"},
      {"params", NULL, NULL, NULL, "check"},
      {"params", "bogus", NULL, NULL, "bogus"},
      {"params", "check", NULL, NULL, "no parameter file"},
      {"params", "check", DOWNSHIFT, "--bogus", "--bogus"},
      {"params", "dump", DOWNSHIFT, "--bogus", "--bogus"},
      {"bench", "--bogus", NULL, NULL, "--bogus"},
      {"bench", "--runs", "0", NULL, "--runs"},
      {"bench", "--runs", "five", NULL, "--runs"},
      {"bench", "--lanes", "65", NULL, "--lanes"},
      {"bench", "--lanes", "0", NULL, "--lanes"},
  };
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    const char *args[5] = {cases[i][0], cases[i][1], cases[i][2], cases[i][3], NULL};
    c = fx_run(fx, args);
    want_exit(c, 2);
    want_empty(c->out);
    want_has(c->err, cases[i][4]);
  }
}

/* `params keys` takes no arguments: an unknown option exits 2 like elsewhere */
static void test_params_keys_rejects_unknown_option(void **state) {
  rc_fx *fx = *state;
  rc_cmd *c = RUN(fx, "params", "keys", "--bogus");
  want_exit(c, 2);
  want_has(c->err, "--bogus");
  /* what it takes is named: tune, cycle or nothing */
  c = RUN(fx, "params", "keys", "cycl");
  want_exit(c, 2);
  want_has(c->err, "keys takes tune, cycle or nothing ('cycl')");
  c = RUN(fx, "params", "keys", "tune", "extra");
  want_exit(c, 2);
  want_has(c->err, "('tune' ...)");
}

/* ---- 8. the trace ---- */

/* phase ranks in the order of one engagement */
static int phase_rank(const char *phase) {
  static const char *const order[] = {"NEUTRAL", "P1", "P2", "P3", "FLY", "P4", "ENGAGED"};
  for (int i = 0; i < 7; i++)
    if (strcmp(phase, order[i]) == 0) return i;
  return -1;
}

/* header, increasing t, phases in order and never back, x on the stroke, last
 * row ENGAGED at t_engage, a row every trace_every steps */
static void test_trace_csv(void **state) {
  rc_fx *fx = *state;
  const char *path = fx_path(fx, "out.csv");
  rc_cmd *c = SIM_JSON(fx, "sim", DOWNSHIFT, "--trace", path, "--json");
  const rc_jvalue *j = fx_json(fx, c->out);
  char *csv = read_text(path);
  assert_non_null(csv);

  static const char header[] = "t,phase,ctrl,I,p,F,x,v,w_sl,w_tg,T_cone,T_cd,N\n";
  if (strncmp(csv, header, strlen(header)) != 0) {
    print_error("bad header:\n%.200s\n", csv);
    free(csv);
    fail();
  }
  double t_prev = -1, t_last = 0;
  int rank = -1, rows = 0, seen = 0;
  char last_phase[32] = "";
  bool ok = true;
  for (char *row = csv + strlen(header); ok && *row; rows++) {
    char *end = strchr(row, '\n');
    if (!end) {
      print_error("row %d has no newline\n", rows + 1);
      ok = false;
      break;
    }
    *end = '\0';
    /* exactly 13 columns */
    char *fields[13];
    int n = 0;
    for (char *f = row;; f++) {
      if (n < 13) fields[n] = f;
      n++;
      f = strchr(f, ',');
      if (!f) break;
      *f = '\0';
    }
    if (n != 13) {
      print_error("row %d has %d columns, expected 13\n", rows + 1, n);
      ok = false;
      break;
    }
    char *num_end;
    double t = strtod(fields[0], &num_end), x = strtod(fields[6], NULL);
    int r = phase_rank(fields[1]);
    if (*num_end || !(t > t_prev)) {
      print_error("row %d: t = %s after %.9g\n", rows + 1, fields[0], t_prev);
      ok = false;
    } else if (r < 0 || r < rank) {
      print_error("row %d: phase %s after %s\n", rows + 1, fields[1], last_phase);
      ok = false;
    } else if (!(x >= 0 && x <= 8e-3 * (1 + 1e-12))) {
      print_error("row %d: x = %s off the stroke\n", rows + 1, fields[6]);
      ok = false;
    } else if (fields[2][0] == '\0') {
      print_error("row %d: no controller state\n", rows + 1);
      ok = false;
    }
    if (r > rank) seen++;
    rank = r;
    snprintf(last_phase, sizeof last_phase, "%s", fields[1]);
    t_prev = t_last = t;
    row = end + 1;
  }
  free(csv);
  assert_true(ok);
  assert_int_equal(seen, 7); /* every phase, in order */
  assert_string_equal(last_phase, "ENGAGED");
  /* t_cmd = 0: the last row is the engagement */
  assert_close(t_last, jnum(j, "t_engage"), 1e-8);
  /* a row every 10 steps of 1e-5 s, plus the first and the last */
  double want_rows = jnum(j, "t_engage") / 1e-4 + 2;
  assert_true(fabs(rows - want_rows) <= 2);
}

/* a trace that cannot be written is bad input */
static void test_trace_bad_directory(void **state) {
  rc_fx *fx = *state;
  char path[PATH_MAX];
  snprintf(path, sizeof path, "%s/no_such_dir/out.csv", fx->dir);
  rc_cmd *c = RUN(fx, "sim", DOWNSHIFT, "--trace", path);
  want_exit(c, 2);
  want_empty(c->out);
  want_has(c->err, path);
}

/* ---- 9. the key reference ---- */

/* every key path of SPEC Appendix A */
static const char *const appendix_a_keys[] = {
    "solver.dt", "solver.t_max", "solver.trace_every",
    "actuator.A_piston", "actuator.p_max", "actuator.I_max", "actuator.table_I",
    "actuator.table_p", "actuator.tau_p", "actuator.t_dead",
    "synchronizer.x_ring", "synchronizer.x_ring_free", "synchronizer.x_gear",
    "synchronizer.x_in", "synchronizer.m_fork", "synchronizer.m_sleeve",
    "synchronizer.alpha_c", "synchronizer.beta", "synchronizer.theta", "synchronizer.R_c",
    "synchronizer.R_sl", "synchronizer.b", "synchronizer.a", "synchronizer.n_grooves",
    "synchronizer.n_struts", "synchronizer.k_spring", "synchronizer.L_spring",
    "synchronizer.L_spring0", "synchronizer.y_max", "synchronizer.mu_sl", "synchronizer.mu_ch",
    "synchronizer.mu_solid", "synchronizer.mu_v", "synchronizer.S1", "synchronizer.S2",
    "synchronizer.mu_oil", "synchronizer.h0", "synchronizer.h_min", "synchronizer.pitch",
    "synchronizer.clearance", "synchronizer.J_ring", "synchronizer.F_fric_c",
    "synchronizer.c_visc", "synchronizer.F_slr", "synchronizer.F_res",
    "synchronizer.delta_sync", "synchronizer.enforce_blocking", "synchronizer.ring_turns_gear",
    "synchronizer.fly_desync",
    "clutch_drag.model", "clutch_drag.N_plates", "clutch_drag.mu_cd", "clutch_drag.r1",
    "clutch_drag.r2", "clutch_drag.r_m", "clutch_drag.h_cd", "clutch_drag.r_e",
    "clutch_drag.T_d0", "clutch_drag.c_d",
    "gearbox.ratio", "gearbox.J_gear", "gearbox.J_red", "gearbox.inertia_reflection",
    "scenario.current_gear", "scenario.target_gear", "scenario.w_cc", "scenario.w_oc",
    "scenario.t_cmd", "scenario.z", "scenario.command",
    "controller.mode", "controller.start", "controller.t_slope", "controller.t_lead",
    "controller.t_wait_max", "controller.delta_cross", "controller.ctrl_dt",
    "controller.sigma_x", "controller.q_x", "controller.tau_v",
    "controller.single_pi.Kp", "controller.single_pi.Ki", "controller.single_pi.dx_ref",
    "controller.presync.Kp", "controller.presync.Ki", "controller.presync.dx1",
    "controller.sync.I_sync0", "controller.sync.I_sync", "controller.sync.t_ramp",
    "controller.unblock.Kp", "controller.unblock.Ki", "controller.unblock.dx3",
    "controller.index.Kp", "controller.index.Ki", "controller.index.dx4",
    "controller.override.I_override", "controller.override.v_trig",
    "controller.override.t_trig", "controller.hold.I_hold", "controller.ret.Kp",
    "controller.ret.Ki", "controller.delta_abort",
    "outcome.t_block",
};

/* `params keys` has a table row for every key of Appendix A, and every key it
 * lists is one `params dump` prints */
static void test_params_keys(void **state) {
  rc_fx *fx = *state;
  rc_cmd *c = RUN(fx, "params", "keys");
  want_exit(c, 0);
  want_empty(c->err);
  rc_cmd *dump = RUN(fx, "params", "dump", DOWNSHIFT);
  want_exit(dump, 0);
  int n = (int)(sizeof appendix_a_keys / sizeof appendix_a_keys[0]);
  assert_int_equal(n, 103);
  for (int i = 0; i < n; i++) {
    char row[128];
    snprintf(row, sizeof row, "| `%s` |", appendix_a_keys[i]);
    want_has(c->out, row);
    /* the key's last name is a line of the dump */
    const char *leaf = strrchr(appendix_a_keys[i], '.') + 1;
    char dump_key[64];
    snprintf(dump_key, sizeof dump_key, " %s: ", leaf);
    want_has(dump->out, dump_key);
  }
}

/* ---- 10. bench ---- */

/* the numbers of a bench table row: samples/s, M sample-steps/s, ns/step and
 * the ratio to the one-chain floor ("-" for no samples/s: NAN) */
static void bench_row(const char *out, const char *name, double v[4]) {
  const char *at = strstr(out, name);
  if (!at) {
    print_error("no row \"%s\" in:\n%s", name, out);
    fail();
  }
  at += strlen(name);
  for (int k = 0; k < 4; k++) {
    while (*at == ' ') at++;
    char *end;
    v[k] = strtod(at, &end);
    if (end == at && *at == '-') v[k] = NAN, end = (char *)at + 1;
    assert_true(end != at);
    at = end;
  }
  assert_true(*at == 'x');
}

/* `bench --runs 5` reports both engines and the floor: rates that agree with
 * each other (ns/step x M sample-steps/s = 1000, samples/s x steps = rate) */
static void test_bench(void **state) {
  rc_fx *fx = *state;
  rc_cmd *c = RUN(fx, "bench", "--runs", "5", "--rounds", "1");
  want_exit(c, 0);
  want_empty(c->err);
  want_has(c->out, "5 runs");
  want_has(c->out, "M sample-steps/s");
  const char *st = strstr(c->out, "engaged, ");
  assert_non_null(st);
  double steps = strtod(st + 9, NULL);
  assert_true(steps > 5 * 1000);
  const char *rows[] = {"scalar", "lanes (W=64)", "floor, 1 chain", "floor, 64 chains"};
  for (int r = 0; r < 4; r++) {
    double v[4];
    bench_row(c->out, rows[r], v);
    assert_true(isfinite(v[1]) && v[1] > 0);
    assert_close(v[2] * v[1], 1000.0, 0.05 * v[2] + 0.005 * v[1] + 1e-9);
    /* to the printed rounding: %.1f samples/s, %.2f M sample-steps/s */
    if (r < 2) assert_close(v[0] * steps / 5 / 1e6, v[1], 0.001 * v[1] + 0.0051 + 0.05 * steps / 5 / 1e6);
    if (r == 2) assert_close(v[3], 1.0, 0.0);
  }
  want_has(c->out, "lanes/scalar ");
  /* the vector kernels take nearly every step of the downshift */
  const char *share = strstr(c->out, "lanes: ");
  assert_non_null(share);
  assert_true(strtod(share + 7, NULL) > 90.0);
  want_has(c->out, "% of the steps in the vector kernels");
  /* 5 runs on 64 lanes: each kernel's vector steps carry 1 to 4 lanes */
  const char *per = strstr(c->out, "lanes per vector step (of 4): P1 ");
  assert_non_null(per);
  per += strlen("lanes per vector step (of 4): P1 ");
  for (int k = 0; k < 4; k++) {
    char *end;
    double v = strtod(per, &end);
    assert_true(end > per && v >= 1.0 && v <= 4.0);
    per = strchr(end, ' ');
    if (k < 3) assert_non_null(per), per = strchr(per + 1, ' ') + 1;
  }
  /* the downshift engages at every alignment */
  want_has(c->out, "5 runs, 5 engaged");
  /* the engaged count is counted: with an indexing too weak for the drag
   * (T_I(0.3 A) = 5.2 N m < 10 N m), the 2 runs at z = -2.5 mm (drag helps) and
   * z = +2.5 mm (drag opposes) give one engagement */
  c = RUN(fx, "bench", "--runs", "2", "--set", "controller.index.Kp=0", "--set",
          "controller.index.Ki=0", "--set", "controller.override.I_override=0.3");
  want_exit(c, 0);
  want_has(c->out, "2 runs, 1 engaged");
  /* W lanes: the row names W, the engines still agree (bench checks it) */
  c = RUN(fx, "bench", "--runs", "6", "--rounds", "1", "--lanes", "16");
  want_exit(c, 0);
  want_has(c->out, "lanes (W=16)");
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_json_reader_is_strict),
#define T(f) cmocka_unit_test_setup_teardown(f, fx_setup, fx_teardown)
      T(test_stdout_full),
      T(test_sim_progress),
      T(test_sim_summary),
      T(test_sim_json),
      T(test_sim_blocking_warning),
      T(test_sim_sample_without_noise),
      T(test_sim_blockout),
      T(test_set_units),
      T(test_set_map_element),
      T(test_set_forms),
      T(test_set_without_equals),
      T(test_set_bad_key_or_value),
      T(test_params_check_ok),
      T(test_err_unknown_key),
      T(test_err_unknown_section),
      T(test_err_bad_unit),
      T(test_err_wrong_dimension),
      T(test_err_malformed_number),
      T(test_err_out_of_range),
      T(test_err_ring_order),
      T(test_err_geometry),
      T(test_err_same_shaft),
      T(test_err_drag_off),
      T(test_err_yaml_syntax),
      T(test_err_missing_required),
      T(test_err_missing_file),
      T(test_dump_round_trip),
      T(test_dump_sweep),
      T(test_dump_full_precision),
      T(test_help_main),
      T(test_help_sim),
      T(test_help_params),
      T(test_help_bench),
      T(test_help_options_known),
      T(test_help_lists_help_option),
      T(test_usage_errors),
      T(test_params_keys_rejects_unknown_option),
      T(test_trace_csv),
      T(test_trace_bad_directory),
      T(test_params_keys),
      T(test_bench),
#undef T
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

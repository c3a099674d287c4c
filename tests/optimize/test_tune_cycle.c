/* test_tune_cycle.c - `railcal tune` over a drive cycle (optimize/rc_tune_cycle.c):
 * the sample set is the events `railcal cycle --events` lists, for every vehicle;
 * a `railcal cycle` study of the tuned overlay with the same seed gives the
 * objective, the per-event and the per-cycle failure rates the tune reports, bit
 * for bit (on both sets); the per-cycle constraint by hand on a tiny fleet; 1 and
 * 2 threads the same; bad input (file:line: tune.KEY, exit 2). */
#include "util/rc_cli_fixture.h"

/* launch to 20, then 30 km/h, back to 20 km/h: 2 -> 3, 3 -> 4, 3 -> 2, 2 -> 1 */
static const char kTrace[] = "t_s,v_kmh\n0,0\n1,20\n2,30\n3,30\n4,30\n5,20\n6,20\n";

/* the tune of the cold (24 degC) cycle over kTrace: the thesis' 3-2 rail, parts
 * spread per vehicle, z per event; extra: more tune: keys (indented by 2) */
static const char *cycle_tune(rc_fx *fx, const char *name, const char *extra) {
  char body[4096];
  fx_write(fx, "trace.csv", kTrace);
  snprintf(body, sizeof body,
           "base: %s/params/scenarios/downshift_3_2_supervisor.yaml\n"
           "cycle:\n"
           "  speed: trace.csv\n"
           "  oil: {T_start: 24 degC, T_end: 24 degC, tau: 10 s}\n"
           "spread:\n"
           "  scenario.z: uniform(-pitch/2, pitch/2)\n"
           "  clutch_drag.h_cd: ±10%%\n"
           "  synchronizer.mu_solid: truncnormal(0.09, 0.005, 0.08, 0.10)\n"
           "tune:\n"
           "  vehicles: 6\n"
           "  seed: 3\n"
           "  algorithm: COBYLA\n"
           "  maxeval: 4\n"
           "  constraints:\n"
           "    cycle_failure_rate: {rate: 0.5}\n"
           "  tunables:\n"
           "    controller.sync.I_sync0: {lower: 0.4, upper: 0.8}\n"
           "    controller.index.Kp: {lower: 100, upper: 600}\n"
           "%s",
           RC_SOURCE_DIR, extra);
  return fx_write(fx, name, body);
}

/* column index of name in a CSV header line */
static int col_of(const char *csv, const char *name) {
  int k = 0;
  size_t n = strlen(name);
  for (const char *p = csv; *p && *p != '\n'; k++) {
    if (!strncmp(p, name, n) && (p[n] == ',' || p[n] == '\n')) return k;
    while (*p && *p != ',' && *p != '\n') p++;
    if (*p == ',') p++;
  }
  fail_msg("no column %s", name);
  return -1;
}

/* field k of a CSV line into buf */
static void field(const char *row, int k, char *buf, size_t size) {
  for (int i = 0; i < k; i++) row = strchr(row, ',') + 1;
  size_t n = strcspn(row, ",\n");
  snprintf(buf, size, "%.*s", (int)(n < size ? n : size - 1), row);
}

/* what a study's rows give by hand: the objective (mean t, t_penalty 1 s for an
 * event that did not engage, + 1 s x block-out rate, summed in event order as
 * the tune sums), failures, and the vehicles with a failed event */
typedef struct by_hand {
  long n, failures, blockouts, vehicles_failed, vehicles;
  double objective;
} by_hand;

static by_hand rows_by_hand(const char *csv) {
  by_hand h = {0};
  int co = col_of(csv, "outcome"), ct = col_of(csv, "t_engage"), cv = col_of(csv, "cycle.vehicle");
  double sum = 0;
  long last_vehicle = -1;
  bool vehicle_failed = false;
  char buf[64];
  for (const char *row = strchr(csv, '\n') + 1; *row; row = strchr(row, '\n') + 1) {
    field(row, cv, buf, sizeof buf);
    long v = strtol(buf, NULL, 10);
    if (v != last_vehicle) {
      h.vehicles_failed += vehicle_failed;
      h.vehicles++;
      vehicle_failed = false;
      last_vehicle = v;
    }
    field(row, co, buf, sizeof buf);
    bool engaged = !strcmp(buf, "ENGAGED");
    h.blockouts += !strcmp(buf, "BLOCKOUT");
    h.failures += !engaged;
    vehicle_failed |= !engaged;
    field(row, ct, buf, sizeof buf);
    sum += engaged ? strtod(buf, NULL) : 1.0;
    h.n++;
  }
  h.vehicles_failed += vehicle_failed;
  h.objective = sum / (double)h.n + 1.0 * ((double)h.blockouts / (double)h.n);
  return h;
}

/* the figures object of a set ("in_sample" / "validation", "before" / "after") */
/* the text of file path into buf (the read copy freed) */
static void text_into(char *buf, size_t size, const char *path) {
  char *t = read_text(path);
  assert_non_null(t);
  snprintf(buf, size, "%s", t);
  free(t);
}

static const rc_jvalue *figures(const rc_jvalue *j, const char *set, const char *gains) {
  const rc_jvalue *s = rc_json_member(j, set);
  assert_non_null(s);
  const rc_jvalue *f = rc_json_member(s, gains);
  assert_non_null(f);
  return f;
}

/* equal to the bit */
#define assert_bits(a, b)                                                              \
  do {                                                                                 \
    double a_ = (a), b_ = (b);                                                         \
    if (memcmp(&a_, &b_, sizeof a_) != 0) fail_msg("%.17g != %.17g (%s)", a_, b_, #a); \
  } while (0)

/* the constraint value k of a figures object */
static double con_value(const rc_jvalue *f, int k) {
  const rc_jvalue *c = rc_json_member(f, "constraints");
  assert_non_null(c);
  return jnum(&c->values[k], "value");
}

/* the tune's sample sets are the listed events of 6 (8) vehicles, and a
 * `railcal cycle` study of the tuned overlay with each set's seed gives the
 * figures the tune reports, to the bit */
static void test_tune_equals_cycle_study(void **state) {
  rc_fx *fx = *state;
  const char *file = cycle_tune(fx, "t.yaml", "  validation: {vehicles: 8, seed: 4}\n");
  rc_cmd *ev = RUN(fx, "cycle", file, "--events", "--json");
  want_exit(ev, 0);
  const rc_jvalue *evj = fx_json(fx, ev->out);
  const double E = jnum(evj, "events");
  /* the hand-built trace's four preselections */
  assert_close(E, 4, 0);
  const rc_jvalue *list = rc_json_member(evj, "list");
  const char *gears[4][2] = {{"2", "3"}, {"3", "4"}, {"3", "2"}, {"2", "1"}};
  for (int k = 0; k < 4; k++) {
    assert_string_equal(jstr(&list->values[k], "current_gear"), gears[k][0]);
    assert_string_equal(jstr(&list->values[k], "target_gear"), gears[k][1]);
  }
  const char *tuned = fx_path(fx, "tuned.yaml");
  fx_path(fx, "tuned.dcm");
  fx_path(fx, "tuned_history.csv");
  const char *db = fx_path(fx, "t.db");
  rc_cmd *c = RUN(fx, "tune", file, "--out", tuned, "--db", db, "--json", "--quiet",
                  "--threads", "2");
  want_exit(c, 0);
  const rc_jvalue *j = fx_json(fx, c->out);
  const rc_jvalue *cyc = rc_json_member(j, "cycle");
  assert_non_null(cyc);
  assert_close(jnum(cyc, "events_per_vehicle"), E, 0);
  assert_close(jnum(figures(j, "in_sample", "after"), "n"), 6 * E, 0);
  assert_close(jnum(figures(j, "validation", "after"), "n"), 8 * E, 0);
  static const char *const sets[2] = {"in_sample", "validation"};
  static const char *const vehicles[2] = {"6", "8"}, *const seeds[2] = {"3", "4"};
  for (int s = 0; s < 2; s++) {
    char name[32];
    snprintf(name, sizeof name, "study%d.db", s);
    const char *sdb = fx_path(fx, name);
    rc_cmd *st = RUN(fx, "cycle", tuned, "--vehicles", vehicles[s], "--seed", seeds[s], "--out",
                     sdb, "--json", "--quiet");
    want_exit(st, 0);
    const rc_jvalue *a = fx_json(fx, st->out);
    rc_cmd *x = RUN(fx, "export", sdb, "--csv");
    want_exit(x, 0);
    by_hand h = rows_by_hand(x->out);
    const rc_jvalue *f = figures(j, sets[s], "after");
    assert_close(h.n, jnum(f, "n"), 0);
    assert_bits(jnum(f, "objective"), h.objective);
    assert_close(jnum(f, "failures"), h.failures, 0);
    assert_bits(jnum(f, "failure_rate"), jnum(rc_json_member(a, "per_event"), "rate"));
    assert_bits(jnum(f, "cycle_failure_rate"), jnum(rc_json_member(a, "cycle_failed"), "rate"));
    assert_bits(jnum(f, "cycle_failure_rate"), (double)h.vehicles_failed / (double)h.vehicles);
    assert_bits(con_value(f, 0), jnum(f, "cycle_failure_rate"));
    const rc_jvalue *ci = rc_json_member(f, "cycle_failure_ci");
    assert_bits(ci->values[1].number, jnum(rc_json_member(a, "cycle_failed"), "hi95"));
  }
  /* a report of the tune's database */
  c = RUN(fx, "report", db, "--out", fx_path(fx, "rep"));
  want_exit(c, 0);
  char cmd[PATH_MAX + 16];
  snprintf(cmd, sizeof cmd, "rm -rf %s/rep", fx->dir);
  assert_int_equal(system(cmd), 0);
}

/* the per-cycle constraint of the start by hand: the vehicles of a tiny fleet
 * with a failed event / the vehicles; one thread or two give the same bits */
static void test_cycle_constraint_by_hand(void **state) {
  rc_fx *fx = *state;
  const char *file = cycle_tune(fx, "h.yaml", "");
  const char *sdb = fx_path(fx, "h.db");
  rc_cmd *st = RUN(fx, "cycle", file, "--vehicles", "6", "--seed", "3", "--out", sdb, "--quiet");
  want_exit(st, 0);
  rc_cmd *x = RUN(fx, "export", sdb, "--csv");
  want_exit(x, 0);
  by_hand h = rows_by_hand(x->out);
  /* the cold oil fails some downshifts: more vehicles fail than a per-event
   * share of them would say */
  assert_true(h.vehicles_failed > 0 && h.vehicles_failed < 6);
  assert_true((double)h.vehicles_failed / 6 > (double)h.failures / (double)h.n);
  double by1 = 0;
  for (int t = 1; t <= 2; t++) {
    char out[32];
    snprintf(out, sizeof out, "h%d.yaml", t);
    const char *o = fx_path(fx, out);
    snprintf(out, sizeof out, "h%d.dcm", t);
    fx_path(fx, out);
    snprintf(out, sizeof out, "h%d_history.csv", t);
    fx_path(fx, out);
    rc_cmd *c = RUN(fx, "tune", file, "--out", o, "--json", "--quiet", "--threads",
                    t == 1 ? "1" : "2");
    want_exit(c, 0);
    const rc_jvalue *f = figures(fx_json(fx, c->out), "in_sample", "before");
    assert_close(jnum(f, "cycles"), 6, 0);
    assert_close(jnum(f, "cycles_failed"), h.vehicles_failed, 0);
    assert_bits(con_value(f, 0), (double)h.vehicles_failed / 6.0);
    assert_bits(jnum(f, "objective"), h.objective);
    /* the bound 0.5 against the start's share */
    const rc_jvalue *cs = rc_json_member(f, "constraints");
    assert_int_equal(rc_json_member(&cs->values[0], "ok")->type == RC_J_TRUE,
                     h.vehicles_failed <= 3);
    if (t == 1) by1 = jnum(figures(fx_json(fx, c->out), "in_sample", "after"), "objective");
    else assert_bits(jnum(figures(fx_json(fx, c->out), "in_sample", "after"), "objective"), by1);
  }
}

/* the occurrences of "sample" in text that are not "in-sample" or "sample set":
 * a drive-cycle tune's unit is the event */
static int stray_samples(const char *text) {
  int n = 0;
  for (const char *p = strstr(text, "sample"); p; p = strstr(p + 1, "sample")) {
    bool in = p - text >= 3 && !strncmp(p - 3, "in-", 3);
    bool set = !strncmp(p, "sample set", 10);
    if (!in && !set) {
      print_error("\"sample\" at: %.80s\n", p);
      n++;
    }
  }
  return n;
}

/* a drive-cycle tune names its unit: the events of its vehicles (6 vehicles x
 * the trace's 4 events = 24), in the banner, the text, the overlay's header and
 * command (which runs those events again), and the report */
/* the blocking assumption in a drive-cycle tune's validation: the range over the
 * validation fleet's events with the tuned gains is railcal cycle's of the tuned
 * overlay over the same fleet (6 vehicles, seed 4), to the bit; the message in
 * events */
static void test_cycle_blocking(void **state) {
  rc_fx *fx = *state;
  const char *file = cycle_tune(fx, "b.yaml", "");
  const char *tuned = fx_path(fx, "b_tuned.yaml");
  fx_path(fx, "b_tuned.dcm");
  fx_path(fx, "b_tuned_history.csv");
  rc_cmd *c = RUN(fx, "tune", file, "--out", tuned, "--maxeval", "2", "--json", "--quiet");
  want_exit(c, 0);
  const rc_jvalue *w = rc_json_member(fx_json(fx, c->out), "warnings");
  assert_non_null(w);
  assert_int_equal(w->n, 1);
  rc_cmd *cy = RUN(fx, "cycle", tuned, "--vehicles", "6", "--seed", "4", "--out",
                   fx_path(fx, "b_val.db"), "--quiet", "--json");
  want_exit(cy, 0);
  const rc_jvalue *cw = rc_json_member(fx_json(fx, cy->out), "warnings");
  assert_non_null(cw);
  assert_int_equal(cw->n, 1);
  static const char *const keys[] = {"n", "min", "max"};
  for (int k = 0; k < 3; k++) {
    double a = jnum(&w->values[0], keys[k]), b = jnum(&cw->values[0], keys[k]);
    assert_memory_equal(&a, &b, sizeof a);
  }
  assert_true(jnum(&w->values[0], "max") < 1.0);
  assert_string_equal(jstr(&w->values[0], "samples"), "all");
  want_has(jstr(&w->values[0], "message"), "< 1 in all 24 events (");
}

static void test_cycle_wording(void **state) {
  rc_fx *fx = *state;
  const char *file = cycle_tune(fx, "w.yaml", "");
  const char *tuned = fx_path(fx, "w_tuned.yaml"), *db = fx_path(fx, "w.db");
  fx_path(fx, "w_tuned.dcm");
  fx_path(fx, "w_tuned_history.csv");
  rc_cmd *c = RUN(fx, "tune", file, "--out", tuned, "--db", db, "--maxeval", "2");
  want_exit(c, 0);
  want_has(c->err, " of t_engage over 24 events of 6 vehicles (drive cycle, seed 3), ");
  want_has(c->out, "  in-sample: 24 events of 6 vehicles (drive cycle, seed 3); validation: 24 "
                   "events of 6 vehicles (drive cycle, seed 4), ");
  char again[PATH_MAX + 64];
  snprintf(again, sizeof again, "wrote %s (railcal cycle %s --vehicles 6 --seed 3), ", tuned,
           tuned);
  want_has(c->out, again);
  assert_int_equal(stray_samples(c->out), 0);
  want_has(c->out, "/w.yaml's own scenario (not a cycle event): ");
  /* the cold (24 degC) 3 -> 2 and 2 -> 1 of every vehicle: drag above the cone */
  want_has(c->out, "\n  synchronization of the cycle's events: 12 of 24 infeasible (2 of the "
                   "cycle's 4 in each of 6 vehicles) at nominal parts (");
  want_has(c->out, "): 3->2 (all 1, drag, T_oil 24.0 degC), 2->1 (all 1, drag, T_oil 24.0 "
                   "degC); least drag margin: event 3, ");
  /* the validation's blocking warning counts events too */
  want_has(c->out, "\nwarning: blocking_safety T_c/T_I < 1 in all 24 events (");
  char *ov = read_text(tuned);
  assert_non_null(ov);
  want_has(ov, "# sample set: 24 events of 6 vehicles (drive cycle, seed 3); validation: 24 "
               "events of 6 vehicles (drive cycle, seed 4)\n");
  snprintf(again, sizeof again, "# run its in-sample events again with `railcal cycle %s "
           "--vehicles 6 --seed 3`;", tuned);
  want_has(ov, again);
  assert_int_equal(stray_samples(ov), 0);
  free(ov);
  /* the overlay's command runs the 24 events */
  rc_cmd *cy = RUN(fx, "cycle", tuned, "--vehicles", "6", "--seed", "3", "--out",
                   fx_path(fx, "w_again.db"), "--quiet", "--json");
  want_exit(cy, 0);
  assert_close(jnum(rc_json_member(fx_json(fx, cy->out), "per_event"), "events"), 24, 0);
  /* the report: events, not samples */
  const char *rep = fx_path(fx, "w_rep");
  want_exit(RUN(fx, "report", db, "--out", rep), 0);
  char path[PATH_MAX];
  snprintf(path, sizeof path, "%s/report.html", rep);
  char *html = read_text(path);
  assert_non_null(html);
  want_has(html, "<th>events</th><td>24 (of 6 vehicles, drive cycle)</td>");
  want_has(html, "<th>events in state</th>");
  /* the synchronization check: the file's scenario named as no cycle event, then the events */
  want_has(html, "w.yaml&#39;s own scenario (not a cycle event)</td>");
  want_has(html, "<td>the cycle&#39;s events (worst at nominal parts)</td>");
  want_has(html, "the cycle&#39;s events: 12 of 24 infeasible (2 of the cycle&#39;s 4 in each "
                 "of 6 vehicles) at nominal parts");
  want_has(html, "on the validation set (24 events)");
  want_has(html, "on the events of the tuning fleet and of a fresh validation fleet");
  assert_null(strstr(html, "samples in state"));
  assert_null(strstr(html, "<th>samples</th>"));
  free(html);
  snprintf(path, sizeof path, "%s/tune_before_after.gp", rep);
  char *gp = read_text(path);
  assert_non_null(gp);
  want_has(gp, "Before and after tuning: the events of the tuning fleet (tuning set) and of a "
               "fresh, independent one (validation set)");
  assert_null(strstr(gp, "in_sample"));
  free(gp);
  char cmd[PATH_MAX + 16];
  snprintf(cmd, sizeof cmd, "rm -rf %s", rep);
  assert_int_equal(system(cmd), 0);
}

/* a bad tune file: exit 2 naming the file, the line and the key */
static void want_refused(rc_fx *fx, const char *file, int line, const char *key,
                         const char *what) {
  rc_cmd *c = RUN(fx, "tune", file, "--out", fx_path(fx, "bad_out.yaml"), "--quiet");
  want_exit(c, 2);
  assert_true(has_location(c->err, file, line));
  want_has(c->err, key);
  want_has(c->err, what);
  /* params check refuses it the same way */
  c = RUN(fx, "params", "check", file);
  want_exit(c, 2);
  want_has(c->err, what);
}

static void test_bad_input(void **state) {
  rc_fx *fx = *state;
  /* line numbers: cycle_tune's body has vehicles: on line 10, the constraint on 15,
   * the extra keys from line 19 */
  const char *f = cycle_tune(fx, "p.yaml",
                             "  points:\n    warm: {file: p.yaml}\n");
  want_refused(fx, f, 10, "tune.vehicles", "operating points");
  f = cycle_tune(fx, "s.yaml", "  samples: 100\n");
  want_refused(fx, f, 19, "tune.samples", "events of its vehicles");
  /* vehicles < 1 */
  char body[4096];
  text_into(body, sizeof body, cycle_tune(fx, "z.yaml", ""));
  char *v = strstr(body, "vehicles: 6");
  v[10] = '0';
  f = fx_write(fx, "z0.yaml", body);
  want_refused(fx, f, 10, "tune.vehicles", "0");
  /* an unknown per-cycle statistic */
  text_into(body, sizeof body, cycle_tune(fx, "u.yaml", ""));
  char *r = strstr(body, "{rate: 0.5}");
  memcpy(r, "{p99: 0.50}", 11);
  f = fx_write(fx, "u2.yaml", body);
  want_refused(fx, f, 15, "tune.constraints.cycle_failure_rate.p99",
               "unknown statistic \"p99\" of cycle_failure_rate; expected rate or upper95");
  /* a per-cycle constraint without a cycle tune */
  text_into(body, sizeof body, cycle_tune(fx, "n.yaml", ""));
  v = strstr(body, "  vehicles: 6\n");
  memcpy(v, "# vehicles: 6\n", 14);
  f = fx_write(fx, "n2.yaml", body);
  want_refused(fx, f, 15, "tune.constraints.cycle_failure_rate.rate", "without a drive cycle");
  /* a cycle tune of a file without a cycle: section */
  f = fx_write_thesis(fx, "nc.yaml",
                      "tune:\n  vehicles: 3\n  tunables:\n    controller.index.Kp: {lower: 100, "
                      "upper: 600}\n");
  want_refused(fx, f, 3, "tune.vehicles", "no cycle: section");
}

#define T(f) cmocka_unit_test_setup_teardown(f, fx_setup, fx_teardown)

int main(void) {
  const struct CMUnitTest tests[] = {T(test_tune_equals_cycle_study),
                                     T(test_cycle_constraint_by_hand), T(test_cycle_blocking),
                                     T(test_cycle_wording),
                                     T(test_bad_input)};
  return cmocka_run_group_tests(tests, NULL, NULL);
}

/* test_tune_sync.c - the synchronization check of an operating point
 * (optimize/rc_tune_sync.c) against hand-computed torques of Table 2, and the
 * workflow's answer to an infeasible point: left out of the tuning and
 * reported, or the run refused when no point is left. */
#include <limits.h>
#include <math.h>
#include <sqlite3.h>
#include <string.h>

#include "optimize/rc_tune_db.h"
#include "optimize/rc_tune_run.h"
#include "params/rc_cycle.h"
#include "util/rc_cli_fixture.h"

#define RC_DOWNSHIFT_FILE RC_SOURCE_DIR "/params/scenarios/downshift_3_2_supervisor.yaml"

static const double pi = 3.14159265358979323846;

/* Table 2 by hand: k_cd = N pi mu_cd (r2^2 - r1^2) r_m^2 / h_cd; the 3-2
 * downshift at 2000 rpm syncs at w_sl = w_cc/1.41, where the drag against the
 * gear's speed-up is k_cd (2.23 w_sl - w_cc) 2.23 (10.34 N m); the cone at F
 * gives 0.09 F R_c/sin(8 deg) (14.85 N m at 8 bar on 7 cm^2, 560 N) */
static double hand_drag(double mu_cd_factor) {
  double k_cd = 8 * pi * 0.0315 * mu_cd_factor * (0.106 * 0.106 - 0.0965 * 0.0965) * 0.10125 *
                0.10125 / 4.1e-4;
  double w_cc = 2000 * 2 * pi / 60, w_sl = w_cc / 1.41;
  return k_cd * (2.23 * w_sl - w_cc) * 2.23;
}
static double hand_cone(double F) { return 0.09 * F * 0.041 / sin(8 * pi / 180); }

/* a tuning file on the downshift: extra top-level text, the tunables */
static const char *tune_file(rc_fx *fx, const char *name, const char *extra,
                             const char *tunables) {
  char text[4096];
  snprintf(text, sizeof text,
           "base: %s\n%s"
           "spread:\n"
           "  scenario.z: uniform(-pitch/2, pitch/2)\n"
           "tune:\n"
           "  samples: 3\n"
           "  maxeval: 3\n"
           "  validation: {samples: 4}\n"
           "  tunables:\n%s",
           RC_DOWNSHIFT_FILE, extra, tunables);
  return fx_write(fx, name, text);
}

#define KP_ONLY "    controller.presync.Kp: {lower: 40, upper: 60}\n"

static rc_status prepare(const char *path, rc_tune_job **job, rc_diag *diag) {
  rc_status st = rc_tune_job_load(job, path, diag);
  if (st == RC_OK) st = rc_tune_job_prepare(*job, diag);
  return st;
}

/* warm oil: 10.34 N m of drag at sync against 14.85 N m at I_sync = I_max = 1 A */
static void test_warm(void **state) {
  rc_fx *fx = *state;
  rc_tune_job *job = NULL;
  rc_diag diag = {{0}};
  rc_status st = prepare(tune_file(fx, "warm.yaml", "", KP_ONLY), &job, &diag);
  if (st != RC_OK) print_error("%s\n", diag.msg);
  assert_int_equal(st, RC_OK);
  assert_int_equal(job->n_sync, 1);
  assert_int_equal(job->n_infeasible, 0);
  const rc_tune_sync *c = &job->sync[0];
  assert_true(c->feasible);
  assert_close(c->I_most, 1.0, 0.0);
  assert_string_equal(c->I_from, "actuator.I_max");
  assert_close(c->p, 8.0e5, 1e-9);
  assert_close(c->F, 560.0, 1e-9);
  assert_close(c->mu_c, 0.09, 1e-15);
  assert_close(c->T_cone, hand_cone(560.0), 1e-9);
  assert_close(c->T_cone, 14.85, 5e-3);
  assert_close(c->T_drag, hand_drag(1.0), 1e-9);
  assert_close(c->T_drag, 10.34, 5e-3);
  assert_close(c->T_other, 0.0, 0.0);
  assert_close(c->w_sync, 2000 * 2 * pi / 60 / 1.41, 1e-9);
  assert_non_null(strstr(c->reason, "below the most cone torque"));
  rc_tune_job_free(job);
}

/* cold oil at 30 degC: mu_cd times s(30) = 1.4977 (docs/model.md 5.1) makes
 * 15.49 N m of drag at sync: more than the 14.85 N m the cone can give, with
 * any gains. The file alone is refused (exit 2) with both torques. */
static void test_cold_refused(void **state) {
  rc_fx *fx = *state;
  rc_tune_job *job = NULL;
  rc_diag diag = {{0}};
  const char *path = tune_file(fx, "cold.yaml", "scenario: {T_oil: 30}\n", KP_ONLY);
  rc_status st = prepare(path, &job, &diag);
  assert_int_equal(st, RC_ERR_RANGE);
  assert_int_equal(rc_status_exit_code(st), 2);
  assert_int_equal(job->n_infeasible, 1);
  const rc_tune_sync *c = &job->sync[0];
  assert_false(c->feasible);
  assert_close(c->T_drag, hand_drag(1.4977), 1e-3);
  assert_close(c->T_drag, 15.49, 5e-3);
  assert_close(c->T_cone, hand_cone(560.0), 1e-9);
  assert_true(strncmp(diag.msg, path, strlen(path)) == 0);
  assert_true(strncmp(diag.msg + strlen(path), " infeasible: ", 13) == 0);
  assert_non_null(strstr(diag.msg, "infeasible: clutch drag 15.5 N m at sync exceeds the most "
                                    "cone torque the actuator can give, 14.85 N m"));
  assert_non_null(strstr(diag.msg, "I 1 A from actuator.I_max, 8 bar, F_max 560 N"));
  rc_tune_job_free(job);
  /* points, every one infeasible: refused at the points: entry, each one named */
  char text[2048];
  snprintf(text, sizeof text,
           "base: %s\ntune:\n  points:\n    a: {file: cold.yaml}\n    b: {file: cold.yaml}\n",
           path);
  const char *both = fx_write(fx, "cold2.yaml", text);
  st = prepare(both, &job, &diag);
  assert_int_equal(st, RC_ERR_RANGE);
  char where[PATH_MAX + 64];
  snprintf(where, sizeof where, "%s:4: tune.points: point a infeasible: ", both);
  assert_true(strncmp(diag.msg, where, strlen(where)) == 0);
  assert_non_null(strstr(diag.msg, "; point b infeasible: "));
  assert_non_null(strstr(diag.msg, "expected at least one operating point the actuator can"));
  rc_tune_job_free(job);
}

/* the bound is the limit: I_sync tuned within [0.4, 0.8] A gives at most 6.75
 * bar, 472.5 N, 12.53 N m; the drag of mu_cd x 1.25 (12.93 N m) beats it,
 * that of mu_cd x 1.15 (11.89 N m) does not */
static void test_bound_limits(void **state) {
  rc_fx *fx = *state;
  static const struct {
    const char *mu;
    double factor;
    bool feasible;
  } cases[] = {{"0.0315*1.15", 1.15, true}, {"0.0315*1.25", 1.25, false}};
  for (int i = 0; i < 2; i++) {
    char extra[128], name[32];
    snprintf(extra, sizeof extra, "clutch_drag: {mu_cd: %.17g}\n", 0.0315 * cases[i].factor);
    snprintf(name, sizeof name, "bound%d.yaml", i);
    rc_tune_job *job = NULL;
    rc_diag diag = {{0}};
    rc_status st = prepare(tune_file(fx, name, extra,
                                     KP_ONLY "    controller.sync.I_sync: {lower: 0.4, upper: "
                                             "0.8, start: 0.6}\n"),
                           &job, &diag);
    assert_int_equal(st, cases[i].feasible ? RC_OK : RC_ERR_RANGE);
    const rc_tune_sync *c = &job->sync[0];
    assert_int_equal(c->feasible, cases[i].feasible);
    assert_close(c->I_most, 0.8, 0.0);
    assert_string_equal(c->I_from, "controller.sync.I_sync");
    assert_close(c->F, 6.75e5 * 7.0e-4, 1e-9);
    assert_close(c->T_cone, hand_cone(472.5), 1e-9);
    assert_close(c->T_drag, hand_drag(cases[i].factor), 1e-9);
    if (!cases[i].feasible) assert_non_null(strstr(diag.msg, "from controller.sync.I_sync"));
    rc_tune_job_free(job);
  }
}

/* single_pi: the PI may command up to I_max whatever its gains */
static void test_single_pi(void **state) {
  rc_fx *fx = *state;
  rc_tune_job *job = NULL;
  rc_diag diag = {{0}};
  rc_status st = prepare(tune_file(fx, "single.yaml", "controller: {mode: single_pi}\n",
                                   "    controller.single_pi.Kp: {lower: 100, upper: 900}\n"),
                         &job, &diag);
  if (st != RC_OK) print_error("%s\n", diag.msg);
  assert_int_equal(st, RC_OK);
  assert_string_equal(job->sync[0].I_from, "actuator.I_max");
  assert_close(job->sync[0].T_cone, hand_cone(560.0), 1e-9);
  rc_tune_job_free(job);
}

/* other drag adds to the clutch drag when the gear must speed up */
static void test_other_drag(void **state) {
  rc_fx *fx = *state;
  rc_tune_job *job = NULL;
  rc_diag diag = {{0}};
  const char *path = tune_file(fx, "other.yaml", "clutch_drag: {T_d0: 3.5, c_d: 0.01}\n",
                               KP_ONLY);
  rc_status st = prepare(path, &job, &diag);
  assert_int_equal(st, RC_ERR_RANGE);
  const rc_tune_sync *c = &job->sync[0];
  double w_sl = 2000 * 2 * pi / 60 / 1.41;
  assert_close(c->T_clutch, hand_drag(1.0), 1e-9);
  assert_close(c->T_other, 3.5 + 0.01 * w_sl, 1e-12);
  assert_close(c->T_drag, c->T_clutch + c->T_other, 1e-12);
  assert_non_null(strstr(diag.msg, "infeasible: drag 15.3 N m at sync (clutch 10.3 N m, other "
                                   "4.99 N m)"));
  rc_tune_job_free(job);
}

/* two points, the cold one infeasible: it is left out of the tuning (the
 * objective is the warm point's alone, as a run of the warm point by itself),
 * its figures are evaluated for the record (every sample a SYNC_FAIL), and the
 * database holds both checks */
static void test_points(void **state) {
  rc_fx *fx = *state;
  const char *warm = tune_file(fx, "pwarm.yaml", "", KP_ONLY);
  char text[2048];
  snprintf(text, sizeof text, "base: %s\nscenario: {T_oil: 30}\n", warm);
  fx_write(fx, "pcold.yaml", text);
  snprintf(text, sizeof text,
           "base: %s\ntune:\n  points:\n    warm: {file: pwarm.yaml}\n"
           "    cold: {file: pcold.yaml, weight: 2}\n",
           warm);
  const char *both = fx_write(fx, "pboth.yaml", text);
  rc_tune_job *job = NULL, *alone = NULL;
  rc_diag diag = {{0}};
  rc_status st = prepare(both, &job, &diag);
  if (st != RC_OK) print_error("%s\n", diag.msg);
  assert_int_equal(st, RC_OK);
  assert_int_equal(job->n_sync, 2);
  assert_int_equal(job->n_infeasible, 1);
  assert_true(job->sync[0].feasible);
  assert_false(job->sync[1].feasible);
  assert_non_null(strstr(job->sync[1].reason, "point cold infeasible: clutch drag 15.5 N m"));
  job->out = fx_path(fx, "t.yaml");
  job->dcm = fx_path(fx, "t.dcm");
  job->history = fx_path(fx, "t.csv");
  job->db = fx_path(fx, "t.db");
  rc_tune_outcome r;
  st = rc_tune_job_run(job, &r, &diag);
  if (st != RC_OK) print_error("%s\n", diag.msg);
  assert_int_equal(st, RC_OK);
  /* the cold point's record: nothing engages, no sample is a block-out */
  for (int s = 0; s < 4; s++) {
    assert_int_equal(r.pt[s][1].n, s < 2 ? 3 : 4);
    assert_int_equal(r.pt[s][1].engaged, 0);
    assert_int_equal(r.pt[s][1].blockouts, 0);
  }
  /* the objective: the warm point's, as the warm file tuned alone */
  st = prepare(warm, &alone, &diag);
  assert_int_equal(st, RC_OK);
  alone->out = fx_path(fx, "a.yaml");
  alone->dcm = fx_path(fx, "a.dcm");
  alone->history = fx_path(fx, "a.csv");
  rc_tune_outcome ra;
  st = rc_tune_job_run(alone, &ra, &diag);
  assert_int_equal(st, RC_OK);
  assert_memory_equal(&r.sum.in_after.objective, &ra.sum.in_after.objective, sizeof(double));
  assert_memory_equal(&r.sum.val_before.objective, &ra.sum.val_before.objective, sizeof(double));
  assert_int_equal(r.sum.in_after.n, 3);
  rc_tune_job_free(alone);
  rc_tune_job_free(job);
  /* the database: one row per point, the cold one infeasible with both torques */
  sqlite3 *db = NULL;
  sqlite3_stmt *q = NULL;
  assert_int_equal(sqlite3_open_v2(fx_path(fx, "t.db"), &db, SQLITE_OPEN_READONLY, NULL),
                   SQLITE_OK);
  assert_int_equal(sqlite3_prepare_v2(db,
                                      "SELECT point, feasible, drag, cone_max, reason FROM "
                                      "tune_sync ORDER BY rowid",
                                      -1, &q, NULL),
                   SQLITE_OK);
  static const char *const names[2] = {"warm", "cold"};
  for (int k = 0; k < 2; k++) {
    assert_int_equal(sqlite3_step(q), SQLITE_ROW);
    assert_string_equal((const char *)sqlite3_column_text(q, 0), names[k]);
    assert_int_equal(sqlite3_column_int(q, 1), k == 0);
    assert_close(sqlite3_column_double(q, 2), hand_drag(k ? 1.4977 : 1.0), 1e-3);
    assert_close(sqlite3_column_double(q, 3), hand_cone(560.0), 1e-9);
  }
  assert_int_equal(sqlite3_step(q), SQLITE_DONE);
  sqlite3_finalize(q);
  sqlite3_close(db);
}

/* a drive-cycle tune checks its events, not the file's scenario: each event's
 * drag at sync by hand, -d k_cd (w_cc - i_tg w_sl) i_tg with w_sl = w_cc/i_cg
 * and d the way the gear must turn (sgn(w_sl - w_oc/i_tg)), Table 2's ratios,
 * oil at T_ref = 40 degC (mu_cd as given), against the cone's 14.85 N m; the
 * count of those above it, per vehicle and over the fleet, and the worst */
static const double ratio[] = {0, 3.14, 2.23, 1.41, 1.00, 0.92, 0.76, 0.6};
static void test_cycle_events(void **state) {
  rc_fx *fx = *state;
  fx_write(fx, "trace.csv",
           "t_s,v_kmh\n0,0\n2,20\n4,40\n6,60\n8,80\n10,100\n12,80\n14,60\n16,40\n18,20\n"
           "20,10\n");
  char text[4096];
  snprintf(text, sizeof text,
           "base: %s\n"
           "clutch_drag: {mu_cd: %s}\n"
           "solver: {t_max: 5 s}\n"
           "cycle:\n"
           "  speed: trace.csv\n"
           "  oil: {T_start: 40 degC, T_end: 40 degC, tau: 10 s}\n"
           "spread:\n"
           "  scenario.z: uniform(-pitch/2, pitch/2)\n"
           "tune:\n"
           "  vehicles: 3\n"
           "  maxeval: 2\n"
           "  tunables:\n" KP_ONLY,
           RC_DOWNSHIFT_FILE, "0.3465");
  const char *path = fx_write(fx, "cyc.yaml", text);
  rc_tune_job *job = NULL;
  rc_diag diag = {{0}};
  rc_status st = prepare(path, &job, &diag);
  if (st != RC_OK) print_error("%s\n", diag.msg);
  assert_int_equal(st, RC_OK);
  assert_true(job->has_cycle_sync);
  /* the events as the cycle makes them, each checked by hand */
  rc_cycle_spec *cs = malloc(sizeof *cs);
  assert_non_null(cs);
  rc_cycle_trace tr = {0};
  rc_cycle_events ev = {0};
  assert_int_equal(rc_cycle_read(path, cs, &diag), RC_OK);
  assert_int_equal(rc_cycle_trace_read(cs->speed, &tr, &diag), RC_OK);
  assert_int_equal(rc_cycle_events_make(cs, &job->set->p, &tr, &ev, &diag), RC_OK);
  double k_cd = 8 * pi * 0.3465 * (0.106 * 0.106 - 0.0965 * 0.0965) * 0.10125 * 0.10125 /
                4.1e-4;
  int infeasible = 0, worst = -1;
  double worst_margin = INFINITY, worst_drag = NAN;
  for (int e = 0; e < ev.n; e++) {
    const rc_cycle_event *x = &ev.e[e];
    double i_cg = ratio[x->gear], i_tg = ratio[x->target];
    double w_sl = x->w_cc / i_cg;
    int d = w_sl > x->w_oc / i_tg ? 1 : -1;
    double T = -d * k_cd * (x->w_cc - i_tg * w_sl) * i_tg;
    double margin = hand_cone(560.0) - T;
    infeasible += margin <= 0;
    if (margin < worst_margin) {
      worst_margin = margin;
      worst = e;
      worst_drag = T;
    }
  }
  const rc_tune_sync_events *s = &job->cycle_sync;
  assert_int_equal(s->events, ev.n);
  assert_int_equal(s->infeasible, infeasible);
  assert_int_equal(s->by_time, 0);
  assert_int_equal(s->vehicles, 3);
  assert_int_equal(s->worst, worst);
  assert_close(s->check.T_drag, worst_drag, 1e-9);
  assert_close(s->check.T_cone, hand_cone(560.0), 1e-9);
  /* 2->3 (35.6 N m) and 7->6 (14.97 N m) of the 9 events are above 14.85 N m */
  assert_int_equal(infeasible, 2);
  assert_non_null(strstr(s->check.reason, "the cycle's events: 6 of 27 infeasible (2 of the "
                                          "cycle's 9 in each of 3 vehicles) at nominal parts"));
  assert_non_null(strstr(s->check.reason, ": 2->3 (all 1, drag, T_oil 40.0 degC), 7->6 (all 1, "
                                          "drag, T_oil 40.0 degC); least drag margin: event 0"));
  assert_non_null(strstr(s->check.reason, "kept in the objective"));
  /* the file's own scenario is named as not a cycle event, and refuses nothing */
  assert_non_null(strstr(job->sync[0].reason, "cyc.yaml's own scenario (not a cycle event)"));
  assert_int_equal(job->n_infeasible, 0);
  rc_tune_job_free(job);
  /* Table 2's mu_cd and t_max 1 s: no drag beats the cone, but the 7->6 (J_eq of
   * 6th, its slip against the drag) cannot synchronize within t_max (the WLTC's
   * 7->6 ends SYNC_FAIL at t_max, docs/cycle.md) */
  snprintf(text, sizeof text,
           "base: cyc.yaml\nclutch_drag: {mu_cd: 0.0567}\nsolver: {t_max: 1 s}\n");
  path = fx_write(fx, "cyc_time.yaml", text);
  st = prepare(path, &job, &diag);
  if (st != RC_OK) print_error("%s\n", diag.msg);
  assert_int_equal(st, RC_OK);
  s = &job->cycle_sync;
  assert_int_equal(s->infeasible, 1);
  assert_int_equal(s->by_time, 1);
  assert_non_null(strstr(s->check.reason, ": 7->6 (all 1, time, T_oil 40.0 degC)"));
  rc_cycle_events_free(&ev);
  rc_cycle_trace_free(&tr);
  free(cs);
  rc_tune_job_free(job);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_warm, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_cold_refused, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_bound_limits, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_single_pi, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_other_drag, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_points, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_cycle_events, fx_setup, fx_teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

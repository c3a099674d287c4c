/* test_tune_store.c - the SQL of the tune_ tables (results/rc_tune_store.c),
 * driven with hand-made rows: the run and gains rows of a new file, a history
 * row with an undefined figure stored as NULL, the end (tuned values bit for bit,
 * at_bound, samples_in_state, four validation rows, status), the status of a
 * failed run, a second tuning run in the same file refused, the replay rows
 * of a resume bit for bit (-0.0, NaN) with the reopen's refusals, and one
 * writer at a time (the writer's lock of batch, kept while the validation's
 * rare-event tables come and go in the same file); two tunes creating the same
 * new file at once (one gets it whole, the other is refused and removes only
 * its own private file) and one killed while it creates it (no file at path);
 * a new file over a leftover -wal or -shm refused. */
#define _DEFAULT_SOURCE /* setgroups (util/rc_lock_child.h) */
#include <math.h>
#include <sqlite3.h>
#include <unistd.h>

#include "results/rc_rare_store.h"
#include "results/rc_tune_store.h"
#include "util/rc_cli_fixture.h"
#include "util/rc_lock_child.h"
#include "util/rc_tune_problem.h"

/* the rows of sql as "a|b|..;" text ("NULL" for NULL), into buf */
static const char *rc_t_rows(const char *path, const char *sql, char *buf, size_t size) {
  sqlite3 *db = NULL;
  sqlite3_stmt *q = NULL;
  size_t n = 0;
  buf[0] = '\0';
  assert_int_equal(sqlite3_open_v2(path, &db, SQLITE_OPEN_READONLY, NULL), SQLITE_OK);
  assert_int_equal(sqlite3_prepare_v2(db, sql, -1, &q, NULL), SQLITE_OK);
  while (sqlite3_step(q) == SQLITE_ROW && n < size)
    for (int c = 0; c < sqlite3_column_count(q) && n < size; c++) {
      const char *t = (const char *)sqlite3_column_text(q, c);
      n += (size_t)snprintf(buf + n, size - n, "%s%s", t ? t : "NULL",
                            c + 1 < sqlite3_column_count(q) ? "|" : ";");
    }
  sqlite3_finalize(q);
  sqlite3_close(db);
  return buf;
}

static const char *const rc_t_states[4] = {"presync", "index", "sync", "presync"};

/* a new file: run and gains rows, a history row, the end */
static void test_tune_store_rows(void **state) {
  rc_fx *fx = *state;
  rc_problem *pb = rc_problem_load(fx);
  const char *path = fx_path(fx, "tune.db");
  rc_tune_store *t = NULL;
  char buf[2048];
  assert_int_equal(rc_tune_store_create(path, "tune.yaml", "BOBYQA", &pb->spec, rc_t_states, NULL, &t,
                                        &pb->diag),
                   RC_OK);
  assert_string_equal(rc_t_rows(path, "SELECT id, param_file, algorithm, seed, samples, "
                                      "objective_kind, finished, status FROM tune_run", buf,
                                sizeof buf),
                      "1|tune.yaml|BOBYQA|1|6|mean|NULL|running;");
  assert_string_equal(rc_t_rows(path, "SELECT key, state, tuned FROM tune_gains ORDER BY rowid",
                                buf, sizeof buf),
                      "controller.presync.Kp|presync|NULL;controller.index.Ki|index|NULL;"
                      "controller.sync.t_ramp|sync|NULL;controller.presync.dx1|presync|NULL;");
  /* an evaluation without engaged samples: mean and p95 NULL, no violation */
  const double aux[3] = {NAN, INFINITY, 0.25}, x[4] = {50, 1000, 0.01, 1e-3};
  assert_int_equal(rc_tune_store_history(t, 1, "start", 0.5, aux, NAN, x, NULL, 0, &pb->diag), RC_OK);
  assert_string_equal(rc_t_rows(path, "SELECT * FROM tune_history", buf, sizeof buf),
                      "1|start|0.5|NULL|NULL|0.25|NULL|50.0|1000.0|0.01|0.001;");
  /* the end: at the upper bound, at the lower one, inside */
  const double tuned[4] = {300, 0, 0.0123456789, 1e-3};
  const int64_t in_state[4] = {6, 5, 4, 6};
  const int at_bound[4] = {1, -1, 0, 0};
  rc_tune_store_figs f[4] = {{.n = 6, .objective = 1.0}, {.n = 6, .objective = 0.75},
                             {.n = 8, .objective = 1.25}, {.n = 8, .objective = NAN}};
  assert_int_equal(rc_tune_store_finish(t, tuned, in_state, at_bound, f, "done", &pb->diag),
                   RC_OK);
  assert_string_equal(rc_t_rows(path, "SELECT tuned = 0.0123456789, samples_in_state, at_bound "
                                      "FROM tune_gains ORDER BY rowid",
                                buf, sizeof buf),
                      "0|6|upper;0|5|lower;1|4|NULL;0|6|NULL;");
  assert_string_equal(rc_t_rows(path, "SELECT sample_set, gains, n, objective FROM tune_validation "
                                      "ORDER BY rowid",
                                buf, sizeof buf),
                      "in_sample|before|6|1.0;in_sample|after|6|0.75;validation|before|8|1.25;"
                      "validation|after|8|NULL;");
  assert_string_equal(rc_t_rows(path, "SELECT status, finished IS NOT NULL FROM tune_run", buf,
                                sizeof buf),
                      "done|1;");
  assert_int_equal(rc_tune_store_set_status(t, "failed", &pb->diag), RC_OK);
  assert_string_equal(rc_t_rows(path, "SELECT status FROM tune_run", buf, sizeof buf), "failed;");
  rc_tune_store_close(t);
  rc_problem_free(pb);
}

/* a second tuning run into the same file is refused and the first one stays */
static void test_tune_store_second_run(void **state) {
  rc_fx *fx = *state;
  rc_problem *pb = rc_problem_load(fx);
  const char *path = fx_path(fx, "tune.db");
  rc_tune_store *t = NULL;
  char buf[256];
  assert_int_equal(rc_tune_store_create(path, "tune.yaml", "SBPLX", &pb->spec, rc_t_states, NULL, &t,
                                        &pb->diag),
                   RC_OK);
  rc_tune_store_close(t);
  t = NULL;
  assert_int_equal(rc_tune_store_create(path, "tune.yaml", "SBPLX", &pb->spec, rc_t_states, NULL, &t,
                                        &pb->diag),
                   RC_ERR_IO);
  assert_null(t);
  assert_non_null(strstr(pb->diag.msg, "already holds a tuning run (table tune_run)"));
  assert_string_equal(rc_t_rows(path, "SELECT algorithm, status FROM tune_run", buf, sizeof buf),
                      "SBPLX|running;");
  rc_problem_free(pb);
}

/* the replay rows keep every double bit for bit (-0.0, NaN, inf: REAL would not),
 * a reopen reads them back and compares the inputs text */
static void test_tune_store_replay(void **state) {
  rc_fx *fx = *state;
  rc_problem *pb = rc_problem_load(fx);
  const char *path = fx_path(fx, "tune.db");
  rc_tune_store *t = NULL;
  assert_int_equal(rc_tune_store_create(path, "tune.yaml", "BOBYQA", &pb->spec, rc_t_states,
                                        "inputs a\nb 1\n", &t, &pb->diag),
                   RC_OK);
  const double aux[3] = {0.2, 0.3, 0}, x[4] = {-0.0, 1000, 0.01, 1e-3};
  const double f[6] = {-0.0, NAN, INFINITY, -INFINITY, 5e-324, 0.1};
  assert_int_equal(rc_tune_store_history(t, 1, "start", 0.5, aux, NAN, x, f, 6, &pb->diag), RC_OK);
  rc_tune_store_close(t);
  /* another inputs text: refused with the line that differs */
  rc_tune_store_replay rep;
  t = NULL;
  assert_int_equal(rc_tune_store_reopen(path, &pb->spec, "BOBYQA", "inputs a\nb 2\n", 6, &t, &rep,
                                        &pb->diag),
                   RC_ERR_VALUE);
  assert_null(t);
  assert_non_null(strstr(pb->diag.msg, "line 2 of the inputs is \"b 1\" in the database, \"b 2\""));
  assert_int_equal(rc_tune_store_reopen(path, &pb->spec, "SBPLX", "inputs a\nb 1\n", 6, &t, &rep,
                                        &pb->diag),
                   RC_ERR_VALUE);
  assert_non_null(strstr(pb->diag.msg, "the algorithm differs (the database has BOBYQA, this run SBPLX"));
  assert_int_equal(rc_tune_store_reopen(path, &pb->spec, "BOBYQA", "inputs a\nb 1\n", 6, &t, &rep,
                                        &pb->diag),
                   RC_OK);
  assert_int_equal(rep.n, 1);
  assert_int_equal(rep.n_x, 4);
  assert_memory_equal(rep.x, x, sizeof x);
  assert_memory_equal(rep.f, f, sizeof f);
  assert_true(signbit(rep.f[0]) && isnan(rep.f[1]));
  rc_tune_store_replay_free(&rep);
  rc_tune_store_close(t);
  rc_problem_free(pb);
}

/* a second `tune --db path` (create) or `tune --db path --resume` (reopen),
 * for another process while this one writes path */
typedef struct rc_t_tune {
  const char *path;
  rc_problem *pb;
  bool reopen;
} rc_t_tune;

static rc_status rc_t_open_tune(void *arg, rc_diag *d) {
  const rc_t_tune *o = arg;
  rc_tune_store_replay rep;
  rc_tune_store *t = NULL;
  rc_status st = o->reopen ? rc_tune_store_reopen(o->path, &o->pb->spec, "BOBYQA", "inputs a\n",
                                                  6, &t, &rep, d)
                           : rc_tune_store_create(o->path, "tune.yaml", "BOBYQA", &o->pb->spec,
                                                  rc_t_states, "inputs a\n", &t, d);
  if (st == RC_OK && o->reopen) rc_tune_store_replay_free(&rep);
  rc_tune_store_close(t);
  return st;
}

/* while a tune writes its --db, a second tune on it (resume or new) is refused
 * naming this process, as batch refuses (both ran, the loser failing with
 * "UNIQUE constraint failed"); the validation's rare-event tables, added to the
 * same file and closed, leave the tune's lock in place (one lock per process:
 * closing a second descriptor of the file would drop it) */
static void test_tune_store_one_writer(void **state) {
  rc_fx *fx = *state;
  rc_problem *pb = rc_problem_load(fx);
  const char *path = fx_path(fx, "tune.db");
  rc_tune_store *t = NULL;
  rc_t_tune resume = {path, pb, true}, create = {path, pb, false};
  assert_int_equal(rc_tune_store_create(path, "tune.yaml", "BOBYQA", &pb->spec, rc_t_states,
                                        "inputs a\n", &t, &pb->diag),
                   RC_OK);
  rc_tried o = rc_child_try(rc_t_open_tune, &resume);
  rc_assert_refused(o.st, o.diag.msg, RC_WRITTEN_BY, getpid());
  o = rc_child_try(rc_t_open_tune, &create);
  rc_assert_refused(o.st, o.diag.msg, RC_WRITTEN_BY, getpid());
  /* validation.rare: its tables in the tune's file, then closed */
  rc_rare_meta m = {.version = "test", .param_file = "t.yaml", .param_text = "x: 1",
                    .fingerprint = "n_level 3", .d = 1};
  m.key[0] = "scenario.z";
  rc_rare_store *r = NULL;
  assert_int_equal(rc_rare_store_add(path, &m, &r, &pb->diag), RC_OK);
  rc_rare_store_close(r);
  o = rc_child_try(rc_t_open_tune, &resume);
  rc_assert_refused(o.st, o.diag.msg, RC_WRITTEN_BY, getpid());
  /* the tune closed, its resume works */
  rc_tune_store_close(t);
  t = NULL;
  o = rc_child_try(rc_t_open_tune, &resume);
  assert_int_equal(o.st, RC_OK);
  rc_problem_free(pb);
}

/* ---- two tunes creating the same new --db at once ----
 *
 * A tune runs in a child that pauses inside rc_tune_store_create at a point of
 * the test seam (rc_tune_store_create_seam) while this process, the other
 * tune, creates the same path; then it goes on and tells what it got. */

static const char *rc_t_pause_at; /* the racer's pause point */
static rc_child *rc_t_racer;      /* the child that holds there */

static void rc_t_pause(const char *point) {
  if (strcmp(point, rc_t_pause_at) == 0) rc_child_holding(rc_t_racer);
}

/* the racer: a BOBYQA tune of a.yaml creating path, paused at pause_at */
typedef struct rc_t_race {
  const char *path;
  rc_problem *pb;
  const char *pause_at;
} rc_t_race;

static const double rc_t_aux[3] = {0.2, 0.3, 0}, rc_t_x[4] = {50, 1000, 0.01, 1e-3};

/* in the child: the racer's create and, when it got the file, one history row
 * (objective 0.5) */
static int rc_t_race_child(rc_child *c, void *arg) {
  const rc_t_race *r = arg;
  rc_t_racer = c;
  rc_t_pause_at = r->pause_at;
  rc_tune_store_create_seam = rc_t_pause;
  rc_tried t = {0};
  rc_tune_store *s = NULL;
  t.st = rc_tune_store_create(r->path, "a.yaml", "BOBYQA", &r->pb->spec, rc_t_states,
                              "inputs a\n", &s, &t.diag);
  if (t.st == RC_OK)
    t.st = rc_tune_store_history(s, 1, "start", 0.5, rc_t_aux, NAN, rc_t_x, NULL, 0, &t.diag);
  rc_tune_store_close(s);
  return rc_child_tell(c, &t, sizeof t) ? 0 : 5;
}

/* the other tune, here: SBPLX of b.yaml */
static rc_status rc_t_create_here(const char *path, rc_problem *pb, rc_tune_store **t) {
  return rc_tune_store_create(path, "b.yaml", "SBPLX", &pb->spec, rc_t_states, "inputs b\n", t,
                              &pb->diag);
}

/* the listing of the fixture directory is want */
static void rc_t_listing_is(rc_fx *fx, const char *want) {
  char *names = fx_listing(fx->dir);
  assert_non_null(names);
  assert_string_equal(names, want);
  free(names);
}

/* the one tune at path, closed, nothing beside it: its run row (algorithm,
 * param_file, status) and history (eval, objective) are run and history. The
 * listing first: the read-only open of rc_t_rows leaves a -wal and -shm */
static void rc_t_one_tune(rc_fx *fx, const char *path, const char *run, const char *history) {
  char buf[256];
  rc_t_listing_is(fx, "tune.db\ntune.yaml\n");
  assert_string_equal(rc_t_rows(path, "SELECT algorithm, param_file, status FROM tune_run", buf,
                                sizeof buf),
                      run);
  assert_string_equal(rc_t_rows(path, "SELECT eval, objective FROM tune_history", buf, sizeof buf),
                      history);
}

/* two tunes that both found no file: those that come to the link second, their
 * files complete under their private names, find path taken. While the winner
 * runs they are refused naming it, once it closed as holding a tuning run; they
 * leave nothing, and the winner's file is whole (the loser used to take the
 * winner's file away: it had made path empty first, lost the lock to the
 * winner, and its cleanup unlinked path) */
static void test_tune_store_create_race_lost(void **state) {
  rc_fx *fx = *state;
  rc_problem *pb = rc_problem_load(fx);
  const char *path = fx_path(fx, "tune.db");
  rc_t_race race = {path, pb, "built"};
  rc_child first, second;
  rc_child_hold(&first, rc_t_race_child, &race);
  rc_child_hold(&second, rc_t_race_child, &race);
  rc_tune_store *t = NULL;
  assert_int_equal(rc_t_create_here(path, pb, &t), RC_OK);
  rc_tried lost = rc_child_go_tried(&first);
  rc_assert_refused(lost.st, lost.diag.msg, RC_WRITTEN_BY, getpid());
  /* the winner's file is in place and takes its history */
  assert_int_equal(rc_tune_store_history(t, 1, "start", 0.25, rc_t_aux, NAN, rc_t_x, NULL, 0,
                                         &pb->diag),
                   RC_OK);
  rc_tune_store_close(t);
  lost = rc_child_go_tried(&second);
  assert_int_equal(lost.st, RC_ERR_IO);
  assert_non_null(strstr(lost.diag.msg, "already holds a tuning run (table tune_run)"));
  rc_t_one_tune(fx, path, "SBPLX|b.yaml|running;", "1|0.25;");
  rc_problem_free(pb);
}

/* the tune that linked its file holds it locked from the moment it is at path:
 * a second create meanwhile is refused naming it and removes nothing, and the
 * first goes on */
static void test_tune_store_create_race_won(void **state) {
  rc_fx *fx = *state;
  rc_problem *pb = rc_problem_load(fx);
  const char *path = fx_path(fx, "tune.db");
  rc_t_race race = {path, pb, "linked"};
  rc_child c;
  rc_child_hold(&c, rc_t_race_child, &race);
  rc_tune_store *t = NULL;
  rc_status st = rc_t_create_here(path, pb, &t);
  rc_tune_store_close(t);
  bool there = access(path, F_OK) == 0;
  rc_tried won = rc_child_go_tried(&c);
  rc_assert_refused(st, pb->diag.msg, RC_WRITTEN_BY, c.pid);
  assert_true(there);
  assert_int_equal(won.st, RC_OK);
  rc_t_one_tune(fx, path, "BOBYQA|a.yaml|running;", "1|0.5;");
  rc_problem_free(pb);
}

/* a tune killed while it makes its new --db leaves no file at path (its private
 * file at most, hidden): the same command again creates it */
static void test_tune_store_create_killed(void **state) {
  rc_fx *fx = *state;
  rc_problem *pb = rc_problem_load(fx);
  const char *path = fx_path(fx, "tune.db");
  rc_t_race race = {path, pb, "built"};
  rc_child c;
  char want[128];
  rc_child_hold(&c, rc_t_race_child, &race);
  assert_int_equal(kill(c.pid, SIGKILL), 0);
  assert_int_equal(rc_child_end(&c), 128 + SIGKILL);
  assert_int_equal(access(path, F_OK), -1);
  snprintf(want, sizeof want, ".tune.db.tune-%ld\ntune.yaml\n", (long)c.pid);
  rc_t_listing_is(fx, want);
  rc_tune_store *t = NULL;
  assert_int_equal(rc_t_create_here(path, pb, &t), RC_OK);
  rc_tune_store_close(t);
  rc_problem_free(pb);
}

/* a -wal or -shm left beside a new --db by a deleted database: refused as
 * batch refuses it (SQLite replayed the old log into the new file), nothing
 * made, the leftover untouched; once it is removed, the tune creates it */
static void test_tune_store_create_leftover_log(void **state) {
  rc_fx *fx = *state;
  rc_problem *pb = rc_problem_load(fx);
  const char *suffix[2] = {"-wal", "-shm"};
  for (int k = 0; k < 2; k++) {
    const char *path = fx_path(fx, k == 0 ? "w.db" : "s.db");
    char side[4200];
    snprintf(side, sizeof side, "%s%s", path, suffix[k]);
    FILE *f = fopen(side, "w");
    assert_non_null(f);
    fputs("old log", f);
    fclose(f);
    rc_tune_store *t = NULL;
    assert_int_equal(rc_t_create_here(path, pb, &t), RC_ERR_IO);
    assert_null(t);
    assert_non_null(strstr(pb->diag.msg, side));
    assert_non_null(strstr(pb->diag.msg, "exists without its database"));
    assert_non_null(strstr(pb->diag.msg, "another --db"));
    assert_int_equal(access(path, F_OK), -1);
    struct stat sb;
    assert_int_equal(stat(side, &sb), 0);
    assert_int_equal((int)sb.st_size, 7);
    assert_int_equal(unlink(side), 0);
    assert_int_equal(rc_t_create_here(path, pb, &t), RC_OK);
    rc_tune_store_close(t);
  }
  rc_problem_free(pb);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_tune_store_rows, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_tune_store_second_run, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_tune_store_replay, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_tune_store_one_writer, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_tune_store_create_race_lost, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_tune_store_create_race_won, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_tune_store_create_killed, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_tune_store_create_leftover_log, fx_setup, fx_teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

/* test_rare_store.c - the subset simulation's database: create refuses an
 * existing file, a level's row and states read back exactly (x, g, ids,
 * chain/step/fresh, outcome, the input columns by key), resume refuses another
 * fingerprint, the meta values, NaN thresholds stored as NULL; reading with
 * read permission only (nothing left beside the file), SQLite's own word for a
 * file it cannot read, and one writer at a time (the writer's lock of batch);
 * a new file over a leftover -wal or -shm refused, two estimates creating the
 * same new file at once (one gets it whole, the other is refused and removes
 * only its own private file) and one killed while it creates it (no file at
 * path). */
#define _DEFAULT_SOURCE /* setgroups (util/rc_lock_child.h) */
#include <dirent.h>
#include <sqlite3.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/rc_enums.h"
#include "results/rc_rare_store.h"
#include "results/rc_store.h"
#include "util/rc_lock_child.h"
#include "util/rc_test.h"
#include "util/rc_tmpdir.h"

static char rc_dir[64];

static int rc_setup(void **state) {
  (void)state;
  snprintf(rc_dir, sizeof rc_dir, "/tmp/rc_rare_store_XXXXXX");
  return mkdtemp(rc_dir) ? 0 : -1;
}

static int rc_teardown(void **state) {
  (void)state;
  rc_rm_tree(rc_dir);
  return 0;
}

static rc_rare_meta rc_meta(const char *fp) {
  rc_rare_meta m = {.version = "test", .param_file = "f.yaml", .param_text = "x: 1",
                    .fingerprint = fp, .d = 2};
  m.key[0] = "scenario.z";
  m.key[1] = "clutch_drag.mu_cd";
  m.unit[0] = "m";
  m.unit[1] = "Pa s";
  m.dist[0] = "uniform(-pitch/2, pitch/2)";
  m.dist[1] = "±20%";
  return m;
}

/* three states of a level */
static void rc_fill(rc_rare_states *st) {
  assert_true(rc_rare_states_alloc(st, 3, 2));
  for (uint64_t k = 0; k < 3; k++) {
    st->x[2 * k] = -1.5 + (double)k / 3;
    st->x[2 * k + 1] = 0.1 * (double)k + 1e-17;
    st->input[2 * k] = 1e-3 * (double)k;
    st->input[2 * k + 1] = 0.0315 + 1e-5 * (double)k;
    st->g[k] = k == 2 ? -0.25 : 0.5 / (double)(k + 1);
    st->outcome[k] = k == 2 ? RC_OUTCOME_SYNC_FAIL : RC_OUTCOME_ENGAGED;
    st->eval_id[k] = 1000 + k;
    st->chain[k] = (uint32_t)k / 2;
    st->step[k] = (uint32_t)k % 2;
    st->fresh[k] = k != 0;
  }
}

static void test_roundtrip(void **state) {
  (void)state;
  char path[128];
  snprintf(path, sizeof path, "%s/a.db", rc_dir);
  rc_rare_meta m = rc_meta("n_level 3 seed 1");
  rc_rare_store *s = NULL;
  rc_diag d;
  assert_int_equal(rc_rare_store_create(path, &m, &s, &d), RC_OK);
  rc_rare_states st;
  rc_fill(&st);
  rc_rare_level_row row = {.run = 0, .level = 1, .threshold = 0.125, .p_cond = 1.0 / 3,
                           .n = 3, .chains = 2, .runs = 1, .proposed = 1, .moved = 1,
                           .failures = 1, .accept = 1.0, .gamma = 0.5, .delta = NAN,
                           .g_min = -0.25, .g_max = 0.5, .end = "reached"};
  assert_int_equal(rc_rare_store_put_level(s, &row, &st, &d), RC_OK);
  assert_int_equal(rc_rare_store_set(s, "p", "1e-3", &d), RC_OK);
  rc_rare_store_close(s);
  /* read back */
  assert_int_equal(rc_rare_store_open(path, NULL, &s, &d), RC_OK);
  const char *const *key;
  assert_int_equal(rc_rare_store_inputs(s, &key), 2);
  assert_string_equal(key[1], "clutch_drag.mu_cd");
  char *p = rc_rare_store_get(s, "p"), *status = rc_rare_store_get(s, "status");
  assert_string_equal(p, "1e-3");
  assert_string_equal(status, "running");
  assert_null(rc_rare_store_get(s, "nothing"));
  free(p);
  free(status);
  rc_rare_level_row *rows;
  int n;
  assert_int_equal(rc_rare_store_levels(s, &rows, &n, &d), RC_OK);
  assert_int_equal(n, 1);
  assert_true(rows[0].threshold == 0.125 && rows[0].p_cond == 1.0 / 3 && rows[0].chains == 2);
  assert_true(isnan(rows[0].delta)); /* NULL */
  assert_string_equal(rows[0].end, "reached");
  free(rows);
  rc_rare_states back;
  assert_int_equal(rc_rare_store_states(s, 0, 1, true, &back, &d), RC_OK);
  assert_int_equal(back.n, 3);
  assert_memory_equal(back.x, st.x, 6 * sizeof(double)); /* bit for bit: resume needs it */
  assert_memory_equal(back.input, st.input, 6 * sizeof(double));
  assert_memory_equal(back.g, st.g, 3 * sizeof(double));
  assert_memory_equal(back.eval_id, st.eval_id, 3 * sizeof(uint64_t));
  assert_memory_equal(back.outcome, st.outcome, 3 * sizeof(int32_t));
  assert_memory_equal(back.chain, st.chain, 3 * sizeof(uint32_t));
  assert_memory_equal(back.step, st.step, 3 * sizeof(uint32_t));
  assert_memory_equal(back.fresh, st.fresh, 3);
  rc_rare_states_free(&back);
  /* another level is empty */
  assert_int_equal(rc_rare_store_states(s, 0, 2, false, &back, &d), RC_OK);
  assert_int_equal(back.n, 0);
  rc_rare_states_free(&back);
  rc_rare_store_close(s);
  rc_rare_states_free(&st);
}

static void test_refusals(void **state) {
  (void)state;
  char path[128];
  snprintf(path, sizeof path, "%s/b.db", rc_dir);
  rc_rare_meta m = rc_meta("n_level 3 seed 1");
  rc_rare_store *s = NULL;
  rc_diag d;
  assert_int_equal(rc_rare_store_create(path, &m, &s, &d), RC_OK);
  rc_rare_store_close(s);
  /* never overwritten */
  assert_int_equal(rc_rare_store_create(path, &m, &s, &d), RC_ERR_IO);
  assert_non_null(strstr(d.msg, "--resume"));
  /* resume: the same estimate only */
  assert_int_equal(rc_rare_store_open(path, &m, &s, &d), RC_OK);
  rc_rare_store_close(s);
  rc_rare_meta other = rc_meta("n_level 3 seed 2");
  assert_int_equal(rc_rare_store_open(path, &other, &s, &d), RC_ERR_USAGE);
  assert_non_null(strstr(d.msg, "seed 2"));
  other = rc_meta("n_level 3 seed 1");
  other.key[1] = "clutch_drag.h_cd";
  assert_int_equal(rc_rare_store_open(path, &other, &s, &d), RC_ERR_USAGE);
  snprintf(path, sizeof path, "%s/none.db", rc_dir);
  assert_int_equal(rc_rare_store_open(path, NULL, &s, &d), RC_ERR_IO);
  /* a sweep's database (samples, no rare_inputs): its name, and what it is */
  snprintf(path, sizeof path, "%s/sweep.db", rc_dir);
  sqlite3 *db = NULL;
  assert_int_equal(sqlite3_open(path, &db), SQLITE_OK);
  assert_int_equal(sqlite3_exec(db, "CREATE TABLE samples (idx INTEGER PRIMARY KEY)", NULL, NULL,
                                NULL),
                   SQLITE_OK);
  sqlite3_close(db);
  assert_int_equal(rc_rare_store_open(path, NULL, &s, &d), RC_ERR_IO);
  assert_non_null(strstr(d.msg, path));
  assert_non_null(strstr(d.msg, "is not a railcal rare database"));
  assert_non_null(strstr(d.msg, "it is a sweep's (railcal batch)"));
}

/* a finished estimate of one level (3 states) at dir/name; its path into path */
static void rc_one_level(const char *name, char *path, size_t size) {
  snprintf(path, size, "%s/%s", rc_dir, name);
  rc_rare_meta m = rc_meta("n_level 3 seed 1");
  rc_rare_store *s = NULL;
  rc_diag d;
  assert_int_equal(rc_rare_store_create(path, &m, &s, &d), RC_OK);
  rc_rare_states st;
  rc_fill(&st);
  rc_rare_level_row row = {.run = 0, .level = 0, .threshold = 0.125, .p_cond = 1.0 / 3, .n = 3,
                           .end = "reached"};
  assert_int_equal(rc_rare_store_put_level(s, &row, &st, &d), RC_OK);
  rc_rare_store_close(s);
  rc_rare_states_free(&st);
}

/* ---- other processes (util/rc_lock_child.h) ----
 *
 * A reader without write access runs in a child: under root, where permissions
 * do not bite, it becomes user nobody, for whom the directory and file (root's,
 * 0644) are read-only; it tells the parent what it saw. */

typedef struct rc_t_saw {
  int dropped;        /* 1: arranged, -1: root that cannot become nobody */
  rc_status st;       /* the read-only open */
  int levels, d;      /* what it read */
  int left_wal, left_shm; /* files beside the database after it closed */
  char msg[1024];
} rc_t_saw;

/* the reader's file; hold: it keeps the report's store open until the parent
 * says go */
typedef struct rc_t_reader {
  const char *path;
  bool hold;
} rc_t_reader;

/* the child's read of the file, as railcal report reads it: the report's open
 * store first (hold only), then the rare store; with hold it tells the parent
 * after the rare store is closed, else once it looked beside the file */
static int rc_t_read_child(rc_child *c, void *arg) {
  const rc_t_reader *r = arg;
  rc_t_saw saw = {.dropped = rc_child_drop_root() ? 1 : -1};
  rc_diag d = {{0}};
  rc_store *report = NULL;
  rc_rare_store *s = NULL;
  char name[256];
  if (saw.dropped == 1 && r->hold) saw.st = rc_store_open_read(r->path, true, &report, &d);
  if (saw.dropped == 1 && saw.st == RC_OK) saw.st = rc_rare_store_open(r->path, NULL, &s, &d);
  rc_rare_level_row *rows = NULL;
  if (saw.st == RC_OK && s) {
    const char *const *key;
    saw.d = rc_rare_store_inputs(s, &key);
    saw.st = rc_rare_store_levels(s, &rows, &saw.levels, &d);
  }
  free(rows);
  rc_rare_store_close(s);
  snprintf(saw.msg, sizeof saw.msg, "%s", d.msg);
  if (r->hold) {
    if (!rc_child_tell(c, &saw, sizeof saw)) return 5;
    rc_child_wait(c);
    rc_store_close(report);
    return 0;
  }
  snprintf(name, sizeof name, "%s-wal", r->path);
  saw.left_wal = access(name, F_OK) == 0;
  snprintf(name, sizeof name, "%s-shm", r->path);
  saw.left_shm = access(name, F_OK) == 0;
  return rc_child_tell(c, &saw, sizeof saw) ? 0 : 5;
}

/* the child's read of path with the directory in dir_mode and the file in file_mode */
static rc_t_saw rc_t_read_as_other(const char *path, mode_t dir_mode, mode_t file_mode) {
  rc_t_saw saw = {0};
  rc_t_reader r = {path, false};
  rc_child c;
  assert_int_equal(chmod(path, file_mode), 0);
  assert_int_equal(chmod(rc_dir, dir_mode), 0);
  rc_child_start(&c, rc_t_read_child, &r);
  bool heard = rc_child_hear(&c, &saw, sizeof saw);
  int status = rc_child_end(&c);
  chmod(rc_dir, 0700);
  chmod(path, 0644);
  assert_true(heard);
  assert_int_equal(status, 0);
  if (saw.dropped < 0) skip(); /* root without CAP_SETUID: no other user to read as */
  return saw;
}

/* the report of a rare database needs read permission only (docs/batch.md): in
 * a directory the reader may not write (SQLite cannot make the -shm there: the
 * second, plain read-only open said "not a railcal rare database") and in one
 * it may write, where nothing of the reader's is left beside the file */
static void test_read_permission_only(void **state) {
  (void)state;
  char path[128];
  rc_one_level("ro.db", path, sizeof path);
  rc_t_saw saw = rc_t_read_as_other(path, 0555, 0644);
  assert_int_equal(saw.st, RC_OK);
  assert_int_equal(saw.levels, 1);
  assert_int_equal(saw.d, 2);
  assert_false(saw.left_wal);
  assert_false(saw.left_shm);
  saw = rc_t_read_as_other(path, 0777, 0444);
  assert_int_equal(saw.st, RC_OK);
  assert_int_equal(saw.levels, 1);
  assert_false(saw.left_wal);
  assert_false(saw.left_shm);
}

/* a file SQLite cannot read (its schema damaged) is not "not a rare database":
 * what SQLite said, for reading and for resume */
static void test_unreadable_says_why(void **state) {
  (void)state;
  char path[128];
  rc_one_level("bad.db", path, sizeof path);
  sqlite3 *db = NULL;
  assert_int_equal(sqlite3_open(path, &db), SQLITE_OK);
  assert_int_equal(sqlite3_exec(db, "PRAGMA writable_schema = ON; UPDATE sqlite_master SET sql = "
                                    "'CREATE TABLE rare_inputs(' WHERE name = 'rare_inputs'",
                                NULL, NULL, NULL),
                   SQLITE_OK);
  sqlite3_close(db);
  rc_rare_store *s = NULL;
  rc_diag d;
  rc_rare_meta m = rc_meta("n_level 3 seed 1");
  assert_int_equal(rc_rare_store_open(path, NULL, &s, &d), RC_ERR_IO);
  assert_null(s);
  assert_non_null(strstr(d.msg, path));
  assert_non_null(strstr(d.msg, "malformed database schema"));
  assert_null(strstr(d.msg, "not a railcal rare database"));
  assert_int_equal(rc_rare_store_open(path, &m, &s, &d), RC_ERR_IO);
  assert_non_null(strstr(d.msg, "malformed database schema"));
  assert_null(strstr(d.msg, "not a railcal rare database"));
}

/* the resume of the estimate at path (a char *), closed again */
static rc_status rc_t_resume(void *path, rc_diag *d) {
  rc_rare_store *w = NULL;
  rc_rare_meta m = rc_meta("n_level 3 seed 1");
  rc_status st = rc_rare_store_open(path, &m, &w, d);
  rc_rare_store_close(w);
  return st;
}

/* a child that holds the estimate at path open for resume until go */
static int rc_t_hold_child(rc_child *c, void *path) {
  rc_diag d;
  rc_rare_store *w = NULL;
  rc_rare_meta m = rc_meta("n_level 3 seed 1");
  if (rc_rare_store_open(path, &m, &w, &d) != RC_OK) return 2;
  bool held = rc_child_holding(c);
  rc_rare_store_close(w);
  return held ? 0 : 3;
}

/* two writers of one rare database: the second (resume, or tables added) is
 * refused at once naming the first's pid, as batch refuses (it ran, and failed
 * later with "UNIQUE constraint failed"); the first gone, resume works */
static void test_second_writer_refused(void **state) {
  (void)state;
  char path[128];
  rc_one_level("two.db", path, sizeof path);
  rc_child c;
  rc_child_hold(&c, rc_t_hold_child, path);
  rc_rare_meta m = rc_meta("n_level 3 seed 1");
  rc_rare_store *s = NULL;
  rc_diag resumed, added, d;
  rc_status st_resumed = rc_t_resume(path, &resumed);
  rc_status st_added = rc_rare_store_add(path, &m, &s, &added);
  rc_rare_store_close(s);
  s = NULL;
  /* a reader still reads */
  rc_status st_read = rc_rare_store_open(path, NULL, &s, &d);
  rc_rare_store_close(s);
  s = NULL;
  assert_int_equal(rc_child_end(&c), 0);
  rc_assert_refused(st_resumed, resumed.msg, RC_WRITTEN_BY, c.pid);
  rc_assert_refused(st_added, added.msg, RC_WRITTEN_BY, c.pid);
  assert_int_equal(st_read, RC_OK);
  assert_int_equal(rc_t_resume(path, &d), RC_OK);
}

/* a new estimate holds its lock from the start: SQLite unlocks the whole file
 * (which drops it) until the new file is in WAL mode, so it is taken again
 * then; a resume from another process is refused naming this one */
static void test_new_estimate_holds_lock(void **state) {
  (void)state;
  char path[128];
  snprintf(path, sizeof path, "%s/new.db", rc_dir);
  rc_rare_meta m = rc_meta("n_level 3 seed 1");
  rc_rare_store *s = NULL;
  rc_diag d;
  assert_int_equal(rc_rare_store_create(path, &m, &s, &d), RC_OK);
  rc_tried other = rc_child_try(rc_t_resume, path);
  rc_rare_store_close(s);
  rc_assert_refused(other.st, other.diag.msg, RC_WRITTEN_BY, getpid());
}

/* a report without write access reads the file as immutable under its reader
 * lock: a resume meanwhile is refused naming the reader (it took no lock), and
 * the rare store's close inside the report keeps the report's lock (a second
 * connection's close dropped it: POSIX locks are per process) */
static void test_resume_while_report_reads(void **state) {
  (void)state;
  char path[128];
  rc_one_level("read.db", path, sizeof path);
  rc_t_reader r = {path, true};
  rc_t_saw saw = {0};
  rc_child c;
  assert_int_equal(chmod(rc_dir, 0555), 0);
  rc_child_start(&c, rc_t_read_child, &r);
  bool heard = rc_child_hear(&c, &saw, sizeof saw);
  chmod(rc_dir, 0700); /* the writer may write the directory */
  rc_diag d = {{0}};
  rc_status st = heard && saw.dropped == 1 && saw.st == RC_OK ? rc_t_resume(path, &d)
                                                              : RC_ERR_INTERNAL;
  int status = rc_child_end(&c);
  assert_true(heard);
  assert_int_equal(status, 0);
  if (saw.dropped < 0) skip();
  assert_int_equal(saw.st, RC_OK);
  assert_int_equal(saw.levels, 1);
  rc_assert_refused(st, d.msg, RC_READ_BY, c.pid);
  /* the reader gone, the estimate resumes */
  assert_int_equal(rc_t_resume(path, &d), RC_OK);
}

/* a -wal or -shm left beside the path by a deleted database: a new estimate
 * refuses it (SQLite would replay the old log into the new file; it did, and
 * the tables' creation then failed or mixed two files), makes nothing and
 * leaves the leftover as it was; once it is removed, create works */
static void test_create_leftover_log(void **state) {
  (void)state;
  const char *suffix[2] = {"-wal", "-shm"};
  for (int k = 0; k < 2; k++) {
    char path[128], side[140];
    snprintf(path, sizeof path, "%s/%s", rc_dir, k == 0 ? "w.db" : "s.db");
    snprintf(side, sizeof side, "%s%s", path, suffix[k]);
    FILE *f = fopen(side, "w");
    assert_non_null(f);
    fputs("old log", f);
    fclose(f);
    rc_rare_meta m = rc_meta("n_level 3 seed 1");
    rc_rare_store *s = NULL;
    rc_diag d;
    assert_int_equal(rc_rare_store_create(path, &m, &s, &d), RC_ERR_IO);
    assert_null(s);
    assert_non_null(strstr(d.msg, side));
    assert_non_null(strstr(d.msg, "exists without its database"));
    assert_non_null(strstr(d.msg, "another --out"));
    struct stat sb;
    assert_int_equal(stat(path, &sb), -1);
    assert_int_equal(stat(side, &sb), 0);
    assert_int_equal((int)sb.st_size, 7);
    assert_int_equal(unlink(side), 0);
    assert_int_equal(rc_rare_store_create(path, &m, &s, &d), RC_OK);
    rc_rare_store_close(s);
  }
}

/* ---- two estimates creating the same new --out at once ----
 *
 * An estimate runs in a child that pauses inside rc_rare_store_create at a
 * point of the test seam (rc_rare_store_create_seam) while this process, the
 * other estimate, creates the same path; then it goes on and tells what it
 * got. Each marks the file it got with rare_meta's "who". */

static const char *rc_t_pause_at; /* the racer's pause point */
static rc_child *rc_t_racer;      /* the child that holds there */

static void rc_t_pause(const char *point) {
  if (strcmp(point, rc_t_pause_at) == 0) rc_child_holding(rc_t_racer);
}

/* the racer: creates path (seed 7), paused at pause_at */
typedef struct rc_t_race {
  const char *path;
  const char *pause_at;
} rc_t_race;

/* in the child: the racer's create and, when it got the file, its mark */
static int rc_t_race_child(rc_child *c, void *arg) {
  const rc_t_race *r = arg;
  rc_t_racer = c;
  rc_t_pause_at = r->pause_at;
  rc_rare_store_create_seam = rc_t_pause;
  rc_tried t = {0};
  rc_rare_store *s = NULL;
  rc_rare_meta m = rc_meta("n_level 3 seed 7");
  t.st = rc_rare_store_create(r->path, &m, &s, &t.diag);
  if (t.st == RC_OK) t.st = rc_rare_store_set(s, "who", "child", &t.diag);
  rc_rare_store_close(s);
  return rc_child_tell(c, &t, sizeof t) ? 0 : 5;
}

/* the other estimate, here (seed 1) */
static rc_status rc_t_create_here(const char *path, rc_rare_store **s, rc_diag *d) {
  rc_rare_meta m = rc_meta("n_level 3 seed 1");
  return rc_rare_store_create(path, &m, s, d);
}

/* the names in rc_dir, sorted, one a line, are want */
static void rc_t_listing_is(const char *want) {
  struct dirent **e = NULL;
  int n = scandir(rc_dir, &e, NULL, alphasort);
  assert_true(n >= 0);
  char names[1024] = "";
  size_t o = 0;
  for (int i = 0; i < n; i++) {
    if (e[i]->d_name[0] != '.' || (strcmp(e[i]->d_name, ".") && strcmp(e[i]->d_name, "..")))
      o += (size_t)snprintf(names + o, o < sizeof names ? sizeof names - o : 0, "%s\n",
                            e[i]->d_name);
    free(e[i]);
  }
  free(e);
  assert_string_equal(names, want);
}

/* the one estimate at path, nothing beside it: its fingerprint and mark. The
 * listing first: a read can leave a -wal and -shm */
static void rc_t_one_estimate(const char *path, const char *name, const char *fp,
                              const char *who) {
  char want[64];
  snprintf(want, sizeof want, "%s\n", name);
  rc_t_listing_is(want);
  rc_rare_store *s = NULL;
  rc_diag d;
  assert_int_equal(rc_rare_store_open(path, NULL, &s, &d), RC_OK);
  char *f = rc_rare_store_get(s, "fingerprint"), *w = rc_rare_store_get(s, "who");
  rc_rare_store_close(s);
  assert_non_null(f);
  assert_non_null(w);
  assert_string_equal(f, fp);
  assert_string_equal(w, who);
  free(f);
  free(w);
}

/* two estimates that both found no file: those that come to the link second,
 * their files complete under their private names, find path taken. While the
 * winner writes they are refused naming it, once it closed as existing; they
 * leave nothing, and the winner's file is whole (the loser used to make path
 * empty first and remove it again when it could not lock it: the winner's) */
static void test_create_race_lost(void **state) {
  (void)state;
  char path[128];
  snprintf(path, sizeof path, "%s/race.db", rc_dir);
  rc_t_race race = {path, "built"};
  rc_child first, second;
  rc_child_hold(&first, rc_t_race_child, &race);
  rc_child_hold(&second, rc_t_race_child, &race);
  rc_rare_store *s = NULL;
  rc_diag d;
  assert_int_equal(rc_t_create_here(path, &s, &d), RC_OK);
  rc_tried lost = rc_child_go_tried(&first);
  rc_assert_refused(lost.st, lost.diag.msg, RC_WRITTEN_BY, getpid());
  /* the winner's file is in place and takes its mark */
  assert_int_equal(rc_rare_store_set(s, "who", "parent", &d), RC_OK);
  rc_rare_store_close(s);
  lost = rc_child_go_tried(&second);
  assert_int_equal(lost.st, RC_ERR_IO);
  assert_non_null(strstr(lost.diag.msg, "exists: give --resume to continue its estimate"));
  rc_t_one_estimate(path, "race.db", "n_level 3 seed 1", "parent");
}

/* the estimate that linked its file holds it locked from the moment it is at
 * path: a second create meanwhile is refused naming it and removes nothing,
 * and the first goes on */
static void test_create_race_won(void **state) {
  (void)state;
  char path[128];
  snprintf(path, sizeof path, "%s/won.db", rc_dir);
  rc_t_race race = {path, "linked"};
  rc_child c;
  rc_child_hold(&c, rc_t_race_child, &race);
  rc_rare_store *s = NULL;
  rc_diag d = {{0}};
  rc_status st = rc_t_create_here(path, &s, &d);
  rc_rare_store_close(s);
  bool there = access(path, F_OK) == 0;
  rc_tried won = rc_child_go_tried(&c);
  rc_assert_refused(st, d.msg, RC_WRITTEN_BY, c.pid);
  assert_true(there);
  assert_int_equal(won.st, RC_OK);
  rc_t_one_estimate(path, "won.db", "n_level 3 seed 7", "child");
}

/* an estimate killed while it makes its new --out leaves no file at path (its
 * private file at most, hidden; it left an empty or half-made file, which
 * --resume then refused as no rare database): the same command again creates
 * it */
static void test_create_killed(void **state) {
  (void)state;
  char path[128], want[128];
  snprintf(path, sizeof path, "%s/killed.db", rc_dir);
  rc_t_race race = {path, "built"};
  rc_child c;
  rc_child_hold(&c, rc_t_race_child, &race);
  assert_int_equal(kill(c.pid, SIGKILL), 0);
  assert_int_equal(rc_child_end(&c), 128 + SIGKILL);
  assert_int_equal(access(path, F_OK), -1);
  snprintf(want, sizeof want, ".killed.db.rare-%ld\n", (long)c.pid);
  rc_t_listing_is(want);
  rc_rare_store *s = NULL;
  rc_diag d;
  assert_int_equal(rc_t_create_here(path, &s, &d), RC_OK);
  rc_rare_store_close(s);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_roundtrip, rc_setup, rc_teardown),
      cmocka_unit_test_setup_teardown(test_refusals, rc_setup, rc_teardown),
      cmocka_unit_test_setup_teardown(test_read_permission_only, rc_setup, rc_teardown),
      cmocka_unit_test_setup_teardown(test_unreadable_says_why, rc_setup, rc_teardown),
      cmocka_unit_test_setup_teardown(test_second_writer_refused, rc_setup, rc_teardown),
      cmocka_unit_test_setup_teardown(test_new_estimate_holds_lock, rc_setup, rc_teardown),
      cmocka_unit_test_setup_teardown(test_resume_while_report_reads, rc_setup, rc_teardown),
      cmocka_unit_test_setup_teardown(test_create_leftover_log, rc_setup, rc_teardown),
      cmocka_unit_test_setup_teardown(test_create_race_lost, rc_setup, rc_teardown),
      cmocka_unit_test_setup_teardown(test_create_race_won, rc_setup, rc_teardown),
      cmocka_unit_test_setup_teardown(test_create_killed, rc_setup, rc_teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

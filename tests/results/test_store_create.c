/* test_store_create.c - a new results database (results/rc_store_create.c): an
 * existing --out, a leftover log, a path that is no file, and a kill during create
 * that leaves no file or a complete one; the private name and the link that
 * every new database file shares (rc_tmp_name, rc_tmp_make, rc_tmp_link). */
#include "results/rc_store_fixture.h"
#include "results/rc_store_impl.h"

/* create never overwrites: not a database, not a file */
static void test_create_existing(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH], notes[RC_PATH];
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  uint64_t done = 0;

  assert_int_equal(rc_store_create(rc_tpath(t, "a.db", path), &m, &s, &t->diag), RC_OK);
  rc_t_put(s, 0, 2, &t->diag);
  rc_store_close(s);
  assert_int_equal(rc_store_create(path, &m, &s, &t->diag), RC_ERR_IO);
  assert_null(s);
  assert_has(t->diag.msg, path);
  assert_has(t->diag.msg, "already exists");
  assert_has(t->diag.msg, "--resume");
  assert_has(t->diag.msg, "--out");
  assert_int_equal(rc_store_resume(path, &m, &s, &done, &t->diag), RC_OK);
  assert_int_equal(done, 2);
  rc_store_close(s);

  /* some other file stays as it was */
  FILE *f = fopen(rc_tpath(t, "notes.txt", notes), "w");
  assert_non_null(f);
  fputs("keep me\n", f);
  fclose(f);
  assert_int_equal(rc_store_create(notes, &m, &s, &t->diag), RC_ERR_IO);
  assert_has(t->diag.msg, "already exists: ");
  /* why it is none, said once: "X already exists: X is not a railcal results
   * database (not an SQLite file); it is never overwritten ..." (not "remove
   * it": the file may be the user's input) */
  assert_has(t->diag.msg, "; it is never overwritten: write to another --out");
  assert_null(strstr(t->diag.msg, "remove"));
  const char *first = strstr(t->diag.msg, "results database");
  assert_non_null(first);
  assert_null(strstr(first + 1, "results database"));
  char buf[32] = "";
  f = fopen(notes, "r");
  assert_non_null(f);
  assert_non_null(fgets(buf, sizeof buf, f));
  fclose(f);
  assert_string_equal(buf, "keep me\n");

  /* a directory that does not exist */
  assert_int_equal(rc_store_create(rc_tpath(t, "no/such.db", path), &m, &s, &t->diag),
                   RC_ERR_IO);
  assert_has(t->diag.msg, "cannot create results database");
}

/* a -wal (or -shm) left by a killed run whose database was deleted: create
 * refuses it (SQLite would replay the old log into the new database) and leaves
 * the leftover as it was; once it is removed, create works */
static void test_create_leftover_wal(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH], side[RC_PATH + 8];
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  const char *suffix[2] = {"-wal", "-shm"};
  for (int k = 0; k < 2; k++) {
    rc_tpath(t, k == 0 ? "w.db" : "s.db", path);
    snprintf(side, sizeof side, "%s%s", path, suffix[k]);
    FILE *f = fopen(side, "w");
    assert_non_null(f);
    fputs("old log", f);
    fclose(f);
    assert_int_equal(rc_store_create(path, &m, &s, &t->diag), RC_ERR_IO);
    assert_null(s);
    assert_has(t->diag.msg, side);
    assert_has(t->diag.msg, "exists without its database");
    struct stat sb;
    assert_int_equal(stat(path, &sb), -1); /* no database made */
    assert_int_equal(stat(side, &sb), 0);
    assert_int_equal((int)sb.st_size, 7); /* the leftover untouched */
    assert_int_equal(unlink(side), 0);
    assert_int_equal(rc_store_create(path, &m, &s, &t->diag), RC_OK);
    rc_store_close(s);
  }
}

/* a directory or a device as the database: say what is wrong */
static void test_out_not_a_file(void **state) {
  rc_tdb *t = *state;
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  uint64_t done = 0;
  assert_int_equal(rc_store_create(t->dir, &m, &s, &t->diag), RC_ERR_IO);
  assert_has(t->diag.msg, "is a directory");
  assert_false(strstr(t->diag.msg, "--resume"));
  if (access("/dev/full", F_OK) == 0) {
    assert_int_equal(rc_store_create("/dev/full", &m, &s, &t->diag), RC_ERR_IO);
    assert_has(t->diag.msg, "not a regular file");
    assert_false(strstr(t->diag.msg, "--resume"));
    assert_int_equal(rc_store_resume("/dev/full", &m, &s, &done, &t->diag), RC_ERR_IO);
    assert_has(t->diag.msg, "not a regular file");
  }
}

/* a process killed at any moment of rc_store_create leaves no file at the path
 * or a complete one that resumes with no samples */
static void test_killed_start(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH];
  rc_run_meta m = rc_t_meta();
  int seen_none = 0, seen_db = 0;
  rc_tpath(t, "start.db", path);
  for (int k = 0; k < 40; k++) {
    fflush(NULL);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
      rc_diag d = {{0}};
      rc_store *c = NULL;
      if (rc_store_create(path, &m, &c, &d) != RC_OK) _exit(2);
      pause();
      _exit(0);
    }
    /* 0 .. 100 ms into the start */
    struct timespec wait = {0, (long)k * 2500000L};
    nanosleep(&wait, NULL);
    assert_int_equal(kill(pid, SIGKILL), 0);
    int status = 0;
    assert_int_equal(waitpid(pid, &status, 0), pid);
    struct stat sb;
    if (stat(path, &sb) != 0) {
      assert_int_equal(errno, ENOENT);
      seen_none++;
    } else {
      rc_store *s = NULL;
      uint64_t done = 99;
      if (rc_store_resume(path, &m, &s, &done, &t->diag) != RC_OK) fail_msg("%s", t->diag.msg);
      assert_int_equal(done, 0);
      rc_store_close(s);
      seen_db++;
    }
    unlink(path);
  }
  print_message("killed starts: %d left nothing, %d a resumable database\n", seen_none, seen_db);
  assert_int_equal(seen_none + seen_db, 40);
}

/* a new database is one whole file in WAL mode (its header says so: bytes 18
 * and 19 are 2), its temporary name gone, and it resumes with no samples */
static void test_created_whole(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH];
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  uint64_t done = 99;
  assert_int_equal(rc_store_create(rc_tpath(t, "w.db", path), &m, &s, &t->diag), RC_OK);
  rc_store_close(s);
  unsigned char head[100];
  FILE *f = fopen(path, "rb");
  assert_non_null(f);
  assert_int_equal(fread(head, 1, sizeof head, f), sizeof head);
  fclose(f);
  assert_memory_equal(head, "SQLite format 3", 16);
  assert_int_equal(head[18], 2);
  assert_int_equal(head[19], 2);
  DIR *d = opendir(t->dir);
  assert_non_null(d);
  for (struct dirent *e; (e = readdir(d));) assert_null(strstr(e->d_name, ".tmp-"));
  closedir(d);
  assert_int_equal(rc_store_resume(path, &m, &s, &done, &t->diag), RC_OK);
  assert_int_equal(done, 0);
  rc_t_put(s, 0, 3, &t->diag);
  rc_store_close(s);
  assert_int_equal(rc_store_resume(path, &m, &s, &done, &t->diag), RC_OK);
  assert_int_equal(done, 3);
  rc_store_close(s);
}

/* the private name is hidden beside path with the tag and this pid; the link
 * into place never replaces a file at path (lost, no lock held, the file as it
 * was) and otherwise leaves path the private file, locked */
static void test_tmp_link(void **state) {
  rc_tdb *t = *state;
  char path[RC_PATH], want[RC_PATH + 64], other[RC_PATH];
  char *name = rc_tmp_name("/srv/runs/a.db", "rare");
  snprintf(want, sizeof want, "/srv/runs/.a.db.rare-%ld", (long)getpid());
  assert_string_equal(name, want);
  free(name);
  name = rc_tmp_name("a.db", "tmp");
  snprintf(want, sizeof want, ".a.db.tmp-%ld", (long)getpid());
  assert_string_equal(name, want);
  free(name);
  /* a file at path: lost, kept */
  rc_tpath(t, "taken.db", other);
  FILE *f = fopen(other, "w");
  assert_non_null(f);
  fputs("keep me\n", f);
  fclose(f);
  char *tmp = NULL;
  int fd = 7;
  bool lost = false;
  assert_int_equal(rc_tmp_make(other, "tmp", "", &tmp, &t->diag), RC_OK);
  struct stat sb, sp;
  assert_int_equal(stat(tmp, &sb), 0);
  assert_int_equal((int)sb.st_size, 0);
  assert_int_equal(rc_tmp_link(tmp, other, "", &fd, &lost, &t->diag), RC_OK);
  assert_true(lost);
  assert_int_equal(fd, -1);
  assert_int_equal(stat(other, &sp), 0);
  assert_int_equal((int)sp.st_size, 8);
  rc_unlink_db(tmp);
  free(tmp);
  /* nothing at path: path is the private file, locked by this process */
  rc_tpath(t, "new.db", path);
  assert_int_equal(rc_tmp_make(path, "tmp", "", &tmp, &t->diag), RC_OK);
  assert_int_equal(rc_tmp_link(tmp, path, "", &fd, &lost, &t->diag), RC_OK);
  assert_false(lost);
  assert_true(fd >= 0);
  assert_int_equal(stat(tmp, &sb), 0);
  assert_int_equal(stat(path, &sp), 0);
  assert_true(sb.st_ino == sp.st_ino && sb.st_dev == sp.st_dev);
  rc_unlink_db(tmp);
  free(tmp);
  rc_lock_drop(fd);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_create_existing, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_create_leftover_wal, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_out_not_a_file, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_killed_start, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_created_whole, rc_tdb_setup, rc_tdb_teardown),
      cmocka_unit_test_setup_teardown(test_tmp_link, rc_tdb_setup, rc_tdb_teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

/* test_merge.c - the study fingerprint: 16 hex digits, changed by every field of
 * the study and only by those (not by the shard, range, version or times), and
 * fields that cannot run into each other; the merged file under the writer's
 * lock from its creation to the end of the summary pass. The merge itself is
 * tested end to end in tests/app/test_cli_merge.c. */
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "results/rc_merge.h"
#include "util/rc_test.h"
#include "rc_store_fixture.h"

static rc_run_meta base_meta(void) {
  static const char *keys[] = {"scenario.z", "clutch_drag.mu_cd"};
  static const char *dists[] = {"uniform(-pitch/2, pitch/2)", "±20%"};
  rc_run_meta m = {.version = "0.1.0", .params_dump = "a: 1\nb: 2\n", .seed = 1, .plan = "mc",
                   .n_samples = 300, .shard_k = 1, .shard_n = 1, .first = 0, .end = 300,
                   .n_inputs = 2};
  for (int j = 0; j < 2; j++) {
    m.input_key[j] = keys[j];
    m.input_dist[j] = dists[j];
  }
  return m;
}

static void test_fingerprint_fields(void **state) {
  (void)state;
  rc_run_meta m = base_meta();
  char fp0[RC_FINGERPRINT_SIZE], fp[RC_FINGERPRINT_SIZE];
  rc_run_fingerprint(&m, fp0);
  assert_int_equal(strlen(fp0), 16);
  assert_int_equal(strspn(fp0, "0123456789abcdef"), 16);
  /* not part of the study: shard, range, version */
  m.shard_k = 2;
  m.shard_n = 3;
  m.first = 100;
  m.end = 200;
  m.version = "9.9";
  rc_run_fingerprint(&m, fp);
  assert_string_equal(fp, fp0);
  /* each field of the study changes it */
  rc_run_meta v[6];
  for (int k = 0; k < 6; k++) v[k] = base_meta();
  v[0].params_dump = "a: 1\nb: 3\n";
  v[1].seed = 2;
  v[2].plan = "lhs";
  v[3].n_samples = 301;
  v[4].input_dist[1] = "±10%";
  v[5].n_inputs = 1;
  for (int k = 0; k < 6; k++) {
    rc_run_fingerprint(&v[k], fp);
    if (strcmp(fp, fp0) == 0) fail_msg("field %d does not change the fingerprint", k);
  }
  /* the seed is all 64 bits, and equals the text form */
  m = base_meta();
  m.seed = UINT64_MAX;
  rc_run_fingerprint(&m, fp);
  char fp2[RC_FINGERPRINT_SIZE];
  rc_fingerprint(m.params_dump, "18446744073709551615", "mc", 300, 2, m.input_key, m.input_dist, fp2);
  assert_string_equal(fp, fp2);
  /* the keep mode: all leaves the fingerprint as it was, failures changes it */
  m = base_meta();
  m.keep = RC_KEEP_FAILURES;
  rc_run_fingerprint(&m, fp);
  assert_string_not_equal(fp, fp0);
  memcpy(fp2, fp0, sizeof fp2);
  rc_fingerprint_keep(fp2, RC_KEEP_ALL);
  assert_string_equal(fp2, fp0);
  rc_fingerprint_keep(fp2, RC_KEEP_FAILURES);
  assert_string_equal(fp2, fp);
}

/* "ab" + "c" is not "a" + "bc": every field ends with its NUL */
static void test_fingerprint_boundaries(void **state) {
  (void)state;
  char a[RC_FINGERPRINT_SIZE], b[RC_FINGERPRINT_SIZE], e[RC_FINGERPRINT_SIZE];
  rc_fingerprint("ab", "c", "mc", 1, 0, NULL, NULL, a);
  rc_fingerprint("a", "bc", "mc", 1, 0, NULL, NULL, b);
  assert_string_not_equal(a, b);
  rc_fingerprint("a", "bc", "mc", 1, 0, NULL, NULL, e);
  assert_string_equal(b, e);
}

/* another process's writer on path: 0 refused naming this process's pid (as a
 * second batch --resume is), 1 let in, 2 refused otherwise; the refusal's
 * advice fits every command ("run this command again", no --resume) */
static int other_writer(const char *path) {
  fflush(NULL);
  pid_t parent = getpid(), pid = fork();
  assert_true(pid >= 0);
  if (pid == 0) {
    rc_diag d = {{0}};
    rc_store *w = NULL;
    rc_status st = rc_store_open_write(path, &w, &d);
    rc_store_close(w);
    char want[128];
    snprintf(want, sizeof want, "is being written by another railcal process (pid %ld): wait "
             "for it to finish or stop it, then run this command again", (long)parent);
    if (st == RC_OK) _exit(1);
    _exit(strstr(d.msg, want) && !strstr(d.msg, "--resume") ? 0 : 2);
  }
  int status = 0;
  assert_int_equal(waitpid(pid, &status, 0), pid);
  assert_true(WIFEXITED(status));
  return WEXITSTATUS(status);
}

typedef struct lock_seen {
  const char *out;
  int calls, refused; /* progress calls, and those in which another writer was refused */
} lock_seen;

static void seen_progress(void *user, uint64_t done, uint64_t total) {
  (void)done, (void)total;
  lock_seen *s = user;
  s->calls++;
  s->refused += other_writer(s->out) == 0;
}

/* the merged file is locked while its rows are copied, between the rows and
 * the summary pass, and after the summary pass's store is closed; given back
 * by rc_merge_free */
static void test_write_under_lock(void **state) {
  rc_tdb *t = *state;
  char a[RC_PATH], b[RC_PATH], out[RC_PATH];
  rc_run_meta m = rc_t_meta();
  rc_store *s = NULL;
  m.shard_n = 2;
  m.end = 5;
  assert_int_equal(rc_store_create(rc_tpath(t, "a.db", a), &m, &s, &t->diag), RC_OK);
  rc_t_put(s, 0, 5, &t->diag);
  rc_store_close(s);
  m.shard_k = 2;
  m.first = 5;
  m.end = 10;
  assert_int_equal(rc_store_create(rc_tpath(t, "b.db", b), &m, &s, &t->diag), RC_OK);
  rc_t_put(s, 5, 10, &t->diag);
  rc_store_close(s);

  const char *in[] = {a, b};
  rc_merge *mg = NULL;
  assert_int_equal(rc_merge_open(in, 2, false, &mg, &t->diag), RC_OK);
  lock_seen seen = {.out = rc_tpath(t, "all.db", out)};
  rc_merge_set_progress(mg, seen_progress, &seen);
  assert_int_equal(rc_merge_write(mg, out, &t->diag), RC_OK);
  assert_true(seen.calls > 0);
  assert_int_equal(seen.refused, seen.calls);
  /* between the rows and the summary */
  assert_int_equal(other_writer(out), 0);
  /* the summary pass shares the lock, and closing its store keeps it */
  rc_store *w = NULL;
  assert_int_equal(rc_store_open_write(out, &w, &t->diag), RC_OK);
  uint64_t n = 0;
  assert_int_equal(rc_store_count(w, &n, &t->diag), RC_OK);
  assert_int_equal(n, 10);
  rc_store_close(w);
  assert_int_equal(other_writer(out), 0);
  rc_merge_free(mg);
  assert_int_equal(other_writer(out), 1);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_fingerprint_fields),
      cmocka_unit_test(test_fingerprint_boundaries),
      cmocka_unit_test_setup_teardown(test_write_under_lock, rc_tdb_setup, rc_tdb_teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

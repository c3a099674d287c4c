/* test_cli_rare.c - `railcal rare` as a user runs it: the help lists every
 * option of the table, bad values exit 2 naming the option, an existing --out is
 * never overwritten; on the shipped ~1e-3 scenario the estimate's interval
 * overlaps the plain Monte-Carlo reference of 10^6 samples (tests/app/
 * rare_reference.txt) with <= 2 % of its runs, text and JSON agree, and the
 * printed command of a failure reproduces its outcome and margin bit for bit; a
 * full disk exits 1 (not 2) naming the file and what is committed, and --resume
 * with room again ends at the uninterrupted estimate; --out is never the
 * parameter file or a base: file of it; a second rare on a database being
 * written is refused naming the writer; report of a rare database needs read
 * permission only. */
#define _DEFAULT_SOURCE /* setgroups */
#include <grp.h>
#include <sys/mount.h>
#include <sys/stat.h>

#include "util/rc_cli_fixture.h"
#include "util/rc_lock_probe.h"
#include "util/rc_tmpdir.h"
#include "util/rc_small_fs.h"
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
                          {"--threads", "0", "--threads"},      {"--seed", "18446744073709551616", "--seed needs a whole number from 0 to 18446744073709551615 (2^64 - 1)"},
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

/* a small file system of its own: 200 kB, the database's tables and its first
 * level fit, a second does not (200 states of 9 inputs a level, with the WAL and
 * shared-memory files) */
static int small_setup(void **state) { return rc_small_fs_setup(state, "200k"); }

/* the "p" of an estimate's JSON, as printed (the same estimate: the same text) */
static void json_p(const char *json, char *p, size_t size) {
  const char *at = strstr(json, "\"p\": ");
  assert_non_null(at);
  at += 5;
  size_t n = strcspn(at, ",}");
  snprintf(p, size, "%.*s", (int)n, at);
}

/* the disk fills during the estimate: exit 1 (output that could not be written,
 * not bad input), the file and the system's error named, then what is committed
 * and how to continue; with room again --resume ends at the estimate of the
 * uninterrupted run, bit for bit. A disk too full for the new database's
 * tables: exit 1 too, and no file (nor -wal, -shm) left */
static void test_full_disk(void **state) {
  rc_small_fs *w = *state;
  rc_fx *fx = w->fx;
  if (!w->mounted) skip();
  const char *room = fx_path(fx, "room.db");
  fx_path(fx, "room.db-wal"), fx_path(fx, "room.db-shm");
  rc_cmd *c = RUN(fx, "rare", RARE, "--n-level", "200", "--out", room, "--json", "--quiet");
  want_exit(c, 0);
  char p_room[64], p_resumed[64];
  json_p(c->out, p_room, sizeof p_room);

  char db[PATH_MAX], note[PATH_MAX + 64];
  snprintf(db, sizeof db, "%s/r.db", w->mnt);
  c = RUN(fx, "rare", RARE, "--n-level", "200", "--out", db, "--quiet");
  want_exit(c, 1);
  want_has(c->err, "railcal rare: cannot write level ");
  want_has(c->err, db);
  want_has(c->err, "No space left on device");
  assert_null(strstr(c->err, "rare database: disk I/O error"));
  /* what is safe: the levels committed, and the command that continues */
  unsigned levels = 99;
  const char *at = strstr(c->err, "\nrailcal rare: ");
  assert_non_null(at);
  assert_int_equal(sscanf(at + 1, "railcal rare: %u level", &levels), 1);
  snprintf(note, sizeof note, " committed in %s and safe", db);
  want_has(at, note);
  want_has(at, "continue with the same command and --resume");
  /* the database holds those levels, the table says which are */
  rc_cmd *e = RUN(fx, "export", db, "--csv", "--table", "rare_levels");
  want_exit(e, 0);
  unsigned rows = 0;
  for (const char *q = e->out; *q; q++) rows += *q == '\n';
  assert_int_equal(rows, levels + 1); /* the header, a line a level */
  char said[128];
  snprintf(said, sizeof said, "interrupted: %u of the %u levels above %s committed", levels,
           levels + 1, levels == 1 ? "is" : "are");
  want_has(c->out, said);
  /* room again: the resumed estimate is the uninterrupted one */
  assert_int_equal(mount("tmpfs", w->mnt, "tmpfs", MS_REMOUNT, "size=8m"), 0);
  c = RUN(fx, "rare", RARE, "--n-level", "200", "--out", db, "--resume", "--json", "--quiet");
  want_exit(c, 0);
  json_p(c->out, p_resumed, sizeof p_resumed);
  assert_string_equal(p_resumed, p_room);

  /* no room for a new database's tables: exit 1, nothing left */
  char db2[PATH_MAX], side[PATH_MAX + 8];
  snprintf(db2, sizeof db2, "%s/r2.db", w->mnt);
  struct stat sb;
  for (int k = 0; k < 2; k++) {
    unlink(db);
    snprintf(side, sizeof side, "%s%s", db, k ? "-shm" : "-wal");
    unlink(side);
  }
  assert_int_equal(mount("tmpfs", w->mnt, "tmpfs", MS_REMOUNT, "size=40k"), 0);
  c = RUN(fx, "rare", RARE, "--n-level", "200", "--out", db2, "--quiet");
  want_exit(c, 1);
  want_has(c->err, db2);
  want_has(c->err, "No space left on device");
  assert_int_not_equal(stat(db2, &sb), 0);
  snprintf(side, sizeof side, "%s-wal", db2);
  assert_int_not_equal(stat(side, &sb), 0);
  snprintf(side, sizeof side, "%s-shm", db2);
  assert_int_not_equal(stat(side, &sb), 0);
}

/* --out that is the parameter file or a base: file of it, under any name:
 * refused as an input (exit 2), not as "exists: give --resume", the file kept */
static void test_out_spares_inputs(void **state) {
  rc_fx *fx = *state;
  char body[PATH_MAX + 16], other[PATH_MAX];
  snprintf(body, sizeof body, "base: %s\n", RARE);
  const char *mine = fx_write(fx, "mine.yaml", body);
  rc_cmd *c = RUN(fx, "rare", mine, "--out", mine, "--quiet");
  want_exit(c, 2);
  want_has(c->err, "--out ");
  want_has(c->err, "is the parameter file, an input of this command");
  assert_null(strstr(c->err, "--resume"));
  snprintf(other, sizeof other, "%s/./mine.yaml", fx->dir);
  c = RUN(fx, "rare", mine, "--out", other, "--resume", "--quiet");
  want_exit(c, 2);
  want_has(c->err, "(the same file)");
  c = RUN(fx, "rare", mine, "--out", RARE, "--quiet");
  want_exit(c, 2);
  want_has(c->err, "is a base: file of the parameter file");
  char *text = read_text(mine);
  assert_string_equal(text, body);
  free(text);
}

/* an old -wal beside a new --out is refused as bad input (exit 2, the store's
 * message), not called a failed write with full-disk advice; it stays */
static void test_leftover_log(void **state) {
  rc_fx *fx = *state;
  const char *db = fx_path(fx, "left.db");
  const char *wal = fx_write(fx, "left.db-wal", "not a log\n");
  rc_cmd *c = RUN(fx, "rare", RARE, "--out", db, "--quiet");
  want_exit(c, 2);
  want_has(c->err, "-wal");
  assert_null(strstr(c->err, "cannot write the tables of a new database"));
  assert_null(strstr(c->err, "once there is room"));
  assert_int_equal(access(wal, F_OK), 0);
  assert_int_equal(access(db, F_OK), -1);
}

/* `rare --resume` started while `rare` writes the same file: refused at once
 * (exit 2) naming the writer's pid, as batch refuses; it ran, recomputed the
 * levels and failed with "UNIQUE constraint failed" and full-disk advice */
static void test_second_writer(void **state) {
  rc_fx *fx = *state;
  const char *db = fx_path(fx, "w.db");
  fx_path(fx, "w.db-wal"), fx_path(fx, "w.db-shm");
  rc_probe_second second = {
      .fx = fx, .db = db,
      .args = (const char *const[]){"rare", RARE, "--n-level", "8000", "--failures", "SYNC_FAIL",
                                    "--out", db, "--resume", "--quiet", NULL}};
  rc_cmd *first = fx_run_signal(fx,
                                (const char *const[]){"rare", RARE, "--n-level", "8000",
                                                      "--failures", "SYNC_FAIL", "--out", db,
                                                      "--quiet", NULL},
                                rc_probe_then_second, &second, SIGKILL);
  assert_non_null(second.cmd); /* the first held the lock */
  want_exit(second.cmd, 2);
  char want[96];
  snprintf(want, sizeof want, "is being written by another railcal process (pid %ld)",
           second.holder);
  want_has(second.cmd->err, want);
  want_has(second.cmd->err, db);
  assert_null(strstr(second.cmd->err, "UNIQUE"));
  assert_true(first->status == 128 + SIGKILL || first->status == 0);
}

/* teardown that also removes the report directory */
static int fx_teardown_tree(void **state) {
  rc_fx *fx = *state;
  char dir[sizeof fx->dir];
  snprintf(dir, sizeof dir, "%s", fx->dir);
  int r = fx_teardown(state);
  rc_rm_tree(dir);
  return r;
}

/* railcal run as user nobody (65534) from root: its exit status, its stderr
 * into *err; -1 when not root (no other user to run as) */
static int rc_run_as_nobody(rc_fx *fx, const char *const *args, char **err) {
  *err = NULL;
  if (geteuid() != 0) return -1;
  const char *argv[FX_MAX_ARGS + 2] = {RC_RAILCAL_EXE};
  for (int k = 0; args[k] && k < FX_MAX_ARGS; k++) argv[k + 1] = args[k];
  char err_path[PATH_MAX];
  snprintf(err_path, sizeof err_path, "%s/nobody_err_XXXXXX", fx->dir);
  int err_fd = mkstemp(err_path);
  assert_true(err_fd >= 0);
  fflush(NULL);
  pid_t pid = fork();
  assert_true(pid >= 0);
  if (pid == 0) {
    int null_fd = open("/dev/null", O_RDWR);
    if (null_fd < 0 || dup2(null_fd, 0) < 0 || dup2(null_fd, 1) < 0 || dup2(err_fd, 2) < 0 ||
        chdir(RC_SOURCE_DIR) != 0 || setgroups(0, NULL) != 0 || setgid(65534) != 0 ||
        setuid(65534) != 0)
      _exit(126);
    execv(RC_RAILCAL_EXE, (char *const *)argv);
    _exit(127);
  }
  close(err_fd);
  int ws = 0;
  while (waitpid(pid, &ws, 0) < 0) assert_int_equal(errno, EINTR);
  *err = read_text(err_path);
  unlink(err_path);
  return WIFEXITED(ws) ? WEXITSTATUS(ws) : 128;
}

/* `railcal report rare.db` as someone without write access: in a directory
 * they may not write (it said "not a railcal rare database (no rare_inputs
 * table)", exit 2), and in one they may write with the file read-only (it left
 * rare.db-shm and -wal of theirs beside it): the report, nothing beside */
static void test_report_read_only(void **state) {
  rc_fx *fx = *state;
  char dir[PATH_MAX], db[PATH_MAX + 16], out[PATH_MAX], side[PATH_MAX + 32];
  snprintf(dir, sizeof dir, "%s/ro", fx->dir);
  snprintf(out, sizeof out, "%s/rep", fx->dir);
  snprintf(db, sizeof db, "%s/r.db", dir);
  assert_int_equal(mkdir(dir, 0755), 0);
  assert_int_equal(mkdir(out, 0777), 0);
  assert_int_equal(chmod(out, 0777), 0);
  assert_int_equal(chmod(fx->dir, 0755), 0);
  want_exit(RUN(fx, "rare", RARE, "--n-level", "100", "--failures", "SYNC_FAIL", "--out", db,
                "--quiet"),
            0);
  const mode_t dir_mode[2] = {0755, 0777}, db_mode[2] = {0644, 0444};
  for (int k = 0; k < 2; k++) {
    assert_int_equal(chmod(dir, dir_mode[k]), 0);
    assert_int_equal(chmod(db, db_mode[k]), 0);
    char *err = NULL;
    int code = rc_run_as_nobody(fx, (const char *const[]){"report", db, "--out", out, NULL},
                                &err);
    chmod(dir, 0755);
    chmod(db, 0644);
    chmod(fx->dir, 0700);
    if (code < 0) skip();
    if (code != 0) print_error("report as nobody exited %d:\n%s\n", code, err ? err : "");
    assert_int_equal(code, 0);
    free(err);
    chmod(fx->dir, 0755);
    for (int j = 0; j < 2; j++) {
      snprintf(side, sizeof side, "%s%s", db, j ? "-shm" : "-wal");
      assert_int_not_equal(access(side, F_OK), 0);
    }
    snprintf(side, sizeof side, "%s/report.html", out);
    char *html = read_text(side);
    assert_non_null(html);
    want_has(html, "id=\"rare\"");
    free(html);
  }
  chmod(fx->dir, 0700);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_help_and_refusals, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_against_plain_mc, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_export_and_out, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_full_disk, small_setup, rc_small_fs_teardown),
      cmocka_unit_test_setup_teardown(test_out_spares_inputs, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_leftover_log, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_second_writer, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_report_read_only, fx_setup, fx_teardown_tree),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

/* test_cli_batch.c - `railcal batch` and `railcal export` run as a user would:
 * the summary, Ctrl-C and kill -9 followed by --resume, refusals, and the worst
 * samples reproduced one by one with the printed `railcal sim` commands. */
#include <signal.h>
#include <sqlite3.h>
#include <sys/resource.h>

#include "util/rc_cli_fixture.h"

#define SWEEP RC_SOURCE_DIR "/params/scenarios/downshift_3_2_sweep.yaml"

/* the exact samples export of a database */
static char *export_samples(rc_fx *fx, const char *db) {
  rc_cmd *c = RUN(fx, "export", db, "--csv");
  want_exit_at(c, 0, __FILE__, __LINE__);
  return c->out;
}

/* the CSV row of sample idx (a pointer into text, up to the newline) */
static const char *csv_row(const char *text, long idx, char *buf, size_t size) {
  char prefix[32];
  snprintf(prefix, sizeof prefix, "\n%ld,", idx);
  const char *p = strstr(text, prefix);
  assert_non_null(p);
  p++;
  size_t n = strcspn(p, "\n");
  assert_true(n < size);
  memcpy(buf, p, n);
  buf[n] = '\0';
  return buf;
}

/* field k (0-based) of a CSV row without quotes */
static void csv_field(const char *row, int k, char *out, size_t size) {
  for (int i = 0; i < k; i++) {
    row = strchr(row, ',');
    assert_non_null(row);
    row++;
  }
  size_t n = strcspn(row, ",");
  assert_true(n < size);
  memcpy(out, row, n);
  out[n] = '\0';
}

/* column index of name in the CSV header */
static int csv_column(const char *text, const char *name) {
  int k = 0;
  const char *p = text;
  size_t len = strlen(name);
  while (*p && *p != '\n') {
    size_t n = strcspn(p, ",\n");
    if (n == len && strncmp(p, name, n) == 0) return k;
    p += n;
    if (*p == ',') p++;
    k++;
  }
  fail_msg("no column %s", name);
  return -1;
}

/* a sweep's summary: outcome counts add up, the rate is the database's */
static void test_batch_summary(void **state) {
  rc_fx *fx = *state;
  const char *db = fx_path(fx, "a.db");
  rc_cmd *c = RUN(fx, "batch", SWEEP, "--samples", "240", "--seed", "3", "--out", db, "--quiet",
                  "--json");
  want_exit_at(c, 0, __FILE__, __LINE__);
  const rc_jvalue *j = fx_json_at(fx, c->out, __FILE__, __LINE__);
  assert_close(jnum_at(j, "n", __FILE__, __LINE__), 240, 0);
  const rc_jvalue *oc = rc_json_member(j, "outcomes");
  assert_non_null(oc);
  double total = 0;
  for (int i = 0; i < oc->n; i++) total += oc->values[i].number;
  assert_close(total, 240, 0);
  /* the block-out rate printed equals the database's count */
  char *csv = export_samples(fx, db);
  int col = csv_column(csv, "outcome");
  long blockouts = 0, lines = 0;
  for (const char *p = strchr(csv, '\n'); p && p[1]; p = strchr(p + 1, '\n')) {
    char row[8192], field[64];
    size_t n = strcspn(p + 1, "\n");
    memcpy(row, p + 1, n);
    row[n] = '\0';
    csv_field(row, col, field, sizeof field);
    blockouts += strcmp(field, "BLOCKOUT") == 0;
    lines++;
  }
  assert_int_equal(lines, 240);
  assert_close(jnum_at(j, "blockout_rate", __FILE__, __LINE__), blockouts / 240.0, 1e-15);
  /* the table form names the sweep's parts */
  rc_cmd *t = RUN(fx, "batch", SWEEP, "--samples", "60", "--out", fx_path(fx, "t.db"), "--quiet");
  want_exit_at(t, 0, __FILE__, __LINE__);
  want_has_at("stdout", t->out, "block-out rate", __FILE__, __LINE__);
  want_has_at("stdout", t->out, "Wilson", __FILE__, __LINE__);
  want_has_at("stdout", t->out, "failure rate by scenario.z", __FILE__, __LINE__);
  want_has_at("stdout", t->out, "worst samples", __FILE__, __LINE__);
  want_has_at("stdout", t->out, "railcal sim ", __FILE__, __LINE__);
  /* the failure rate is the first line of the summary */
  const char *res = strstr(t->out, "\n\n");
  assert_non_null(res);
  assert_true(strncmp(res + 2, "failure rate ", 13) == 0);
  /* the summary table export */
  rc_cmd *s = RUN(fx, "export", db, "--csv", "--table", "summary");
  want_exit_at(s, 0, __FILE__, __LINE__);
  want_has_at("summary", s->out, "section,name,stat,value,text\n", __FILE__, __LINE__);
  want_has_at("summary", s->out, "blockout_rate,,rate,", __FILE__, __LINE__);
}

/* an existing database is never overwritten; resume must match the run */
static void test_batch_refusals(void **state) {
  rc_fx *fx = *state;
  const char *db = fx_path(fx, "r.db");
  want_exit_at(RUN(fx, "batch", SWEEP, "--samples", "20", "--out", db, "--quiet"), 0, __FILE__,
               __LINE__);
  rc_cmd *c = RUN(fx, "batch", SWEEP, "--samples", "20", "--out", db, "--quiet");
  want_exit_at(c, 2, __FILE__, __LINE__);
  want_has_at("stderr", c->err, "--resume", __FILE__, __LINE__);
  c = RUN(fx, "batch", SWEEP, "--samples", "20", "--seed", "99", "--out", db, "--resume", "--quiet");
  want_exit_at(c, 2, __FILE__, __LINE__);
  want_has_at("stderr", c->err, "seed", __FILE__, __LINE__);
  c = RUN(fx, "batch", SWEEP, "--samples", "20", "--out", db, "--resume", "--quiet",
          "--set", "synchronizer.mu_solid=0.08");
  want_exit_at(c, 2, __FILE__, __LINE__);
  /* a bad spread names file, line and key */
  const char *bad = fx_write(fx, "bad.yaml", "base: " RC_SOURCE_DIR
                             "/params/scenarios/downshift_3_2_supervisor.yaml\n"
                             "spread:\n  synchronizer.mu_solid: normal(0.09, -1)\n");
  c = RUN(fx, "batch", bad, "--samples", "20", "--out", fx_path(fx, "bad.db"), "--quiet");
  want_exit_at(c, 2, __FILE__, __LINE__);
  assert_true(has_location(c->err, bad, 3));
  want_has_at("stderr", c->err, "synchronizer.mu_solid", __FILE__, __LINE__);
}

/* --resume takes N, seed, plan and shard from the database when not given; a
 * directory as --out is named as such */
static void test_batch_resume_defaults(void **state) {
  rc_fx *fx = *state;
  const char *db = fx_path(fx, "d.db");
  want_exit_at(RUN(fx, "batch", SWEEP, "--samples", "30", "--seed", "7", "--plan", "lhs",
                   "--shard", "2/3", "--out", db, "--quiet"),
               0, __FILE__, __LINE__);
  rc_cmd *c = RUN(fx, "batch", SWEEP, "--out", db, "--resume", "--quiet");
  want_exit_at(c, 0, __FILE__, __LINE__);
  want_has_at("stdout", c->out, "shard 2/3, samples [10, 20) of 30 (lhs, seed 7)", __FILE__,
              __LINE__);
  /* a given value that differs is still refused */
  c = RUN(fx, "batch", SWEEP, "--out", db, "--resume", "--samples", "31", "--quiet");
  want_exit_at(c, 2, __FILE__, __LINE__);
  c = RUN(fx, "batch", SWEEP, "--samples", "5", "--out", fx->dir, "--quiet");
  want_exit_at(c, 2, __FILE__, __LINE__);
  want_has_at("stderr", c->err, "is a directory", __FILE__, __LINE__);
  assert_null(strstr(c->err, "--resume"));
}

/* run railcal args in a child whose files may not grow past limit bytes (a full
 * disk: writes fail with EFBIG); returns the exit status, stderr in err */
static int run_fsize(rc_fx *fx, const char *const *args, rlim_t limit, char *err, size_t size) {
  const char *argv[FX_MAX_ARGS + 2] = {RC_RAILCAL_EXE};
  int argc = 1;
  for (; args[argc - 1]; argc++) argv[argc] = args[argc - 1];
  argv[argc] = NULL;
  char err_path[PATH_MAX];
  snprintf(err_path, sizeof err_path, "%s/fsize_err_XXXXXX", fx->dir);
  int err_fd = mkstemp(err_path);
  assert_true(err_fd >= 0);
  fflush(NULL);
  pid_t pid = fork();
  assert_true(pid >= 0);
  if (pid == 0) {
    struct rlimit rl = {limit, limit};
    int null_fd = open("/dev/null", O_RDWR);
    signal(SIGXFSZ, SIG_IGN);
    if (null_fd < 0 || dup2(null_fd, 0) < 0 || dup2(null_fd, 1) < 0 || dup2(err_fd, 2) < 0 ||
        setrlimit(RLIMIT_FSIZE, &rl) != 0)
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

/* a disk that fills during the sweep: exit 1 with a message, the committed
 * samples kept, and --resume (with room again) ends with the rows of the
 * uninterrupted sweep */
static void test_batch_disk_full(void **state) {
  rc_fx *fx = *state;
  const char *full = fx_path(fx, "room.db"), *part = fx_path(fx, "tight.db");
  fx_path(fx, "tight.db-wal");
  fx_path(fx, "tight.db-shm");
  want_exit_at(RUN(fx, "batch", SWEEP, "--samples", "3000", "--batch-size", "128", "--out",
                   full, "--quiet"),
               0, __FILE__, __LINE__);
  char err[8192];
  int code = run_fsize(fx,
                       (const char *const[]){"batch", SWEEP, "--samples", "3000", "--batch-size",
                                             "128", "--out", part, "--quiet", NULL},
                       300 * 1024, err, sizeof err);
  if (code != 1 || !strstr(err, part)) {
    print_error("batch with a 300 KB file limit: exit %d, stderr: %s\n", code, err);
    fail();
  }
  want_exit_at(RUN(fx, "batch", SWEEP, "--out", part, "--resume", "--quiet"), 0, __FILE__,
               __LINE__);
  want_same_at(export_samples(fx, full), export_samples(fx, part), "export after a full disk",
               __FILE__, __LINE__);
  /* export to a file that cannot grow: exit 1, and no partial file left */
  const char *csv = fx_path(fx, "x.csv");
  code = run_fsize(fx, (const char *const[]){"export", full, "--csv", "--out", csv, NULL},
                   64 * 1024, err, sizeof err);
  assert_int_equal(code, 1);
  assert_int_equal(access(csv, F_OK), -1);
}

/* the sweep in the database has committed its first batches */
static bool has_rows(void *arg) {
  sqlite3 *db = NULL;
  sqlite3_stmt *q = NULL;
  long n = 0;
  if (sqlite3_open_v2(arg, &db, SQLITE_OPEN_READONLY, NULL) == SQLITE_OK &&
      sqlite3_prepare_v2(db, "SELECT count(*) FROM samples", -1, &q, NULL) == SQLITE_OK &&
      sqlite3_step(q) == SQLITE_ROW)
    n = sqlite3_column_int64(q, 0);
  sqlite3_finalize(q);
  sqlite3_close(db);
  return n >= 256;
}

/* interrupted by a signal, then resumed: the rows of the uninterrupted sweep */
static void check_interrupt(rc_fx *fx, int sig, int want_status) {
  const char *full = fx_path(fx, sig == SIGINT ? "full_int.db" : "full_kill.db");
  const char *part = fx_path(fx, sig == SIGINT ? "part_int.db" : "part_kill.db");
  fx_path(fx, sig == SIGINT ? "part_int.db-wal" : "part_kill.db-wal");
  fx_path(fx, sig == SIGINT ? "part_int.db-shm" : "part_kill.db-shm");
  const char *common[] = {"batch", SWEEP, "--samples", "3000", "--threads", "2",
                          "--batch-size", "128", "--quiet", "--out"};
  const char *a_full[14], *a_part[14], *a_res[14];
  int n = 0;
  for (; n < 10; n++) a_full[n] = a_part[n] = a_res[n] = common[n];
  a_full[n] = full;
  a_part[n] = a_res[n] = part;
  a_full[n + 1] = a_part[n + 1] = NULL;
  a_res[n + 1] = "--resume";
  a_res[n + 2] = NULL;
  want_exit_at(fx_run(fx, a_full), 0, __FILE__, __LINE__);
  rc_cmd *c = fx_run_signal(fx, a_part, has_rows, (void *)part, sig);
  want_exit_at(c, want_status, __FILE__, __LINE__);
  if (sig == SIGINT) want_has_at("stderr", c->err, "--resume", __FILE__, __LINE__);
  /* part of the work is committed and kept */
  char *partial = export_samples(fx, part);
  long lines = 0;
  for (const char *p = partial; *p; p++) lines += *p == '\n';
  assert_true(lines > 1 && lines < 3001);
  want_exit_at(fx_run(fx, a_res), 0, __FILE__, __LINE__);
  want_same_at(export_samples(fx, full), export_samples(fx, part), "resumed export", __FILE__,
               __LINE__);
}

static void test_batch_ctrl_c_resume(void **state) { check_interrupt(*state, SIGINT, 130); }
static void test_batch_kill9_resume(void **state) { check_interrupt(*state, SIGKILL, 128 + 9); }

/* split a printed command (words, '...' quoting) into argv after "railcal" */
static int split_command(char *cmd, const char **argv, int max) {
  int n = 0;
  char *p = cmd, *w = cmd;
  while (*p) {
    while (*p == ' ') p++;
    if (!*p) break;
    char *start = w;
    while (*p && *p != ' ') {
      if (*p == '\'') {
        p++;
        while (*p && *p != '\'') *w++ = *p++;
        if (*p) p++;
      } else {
        *w++ = *p++;
      }
    }
    if (*p) p++;
    *w++ = '\0';
    if (n < max) argv[n++] = start;
  }
  return n;
}

/* each worst sample's printed command reproduces its row exactly */
static void test_worst_reproduce(void **state) {
  rc_fx *fx = *state;
  const char *db = fx_path(fx, "w.db");
  rc_cmd *c = RUN(fx, "batch", SWEEP, "--samples", "120", "--seed", "5", "--out", db, "--quiet",
                  "--json");
  want_exit_at(c, 0, __FILE__, __LINE__);
  const rc_jvalue *j = fx_json_at(fx, c->out, __FILE__, __LINE__);
  const rc_jvalue *worst = rc_json_member(j, "worst");
  assert_non_null(worst);
  assert_true(worst->n >= 3);
  char *csv = export_samples(fx, db);
  int col_out = csv_column(csv, "outcome"), col_t = csv_column(csv, "t_engage");
  for (int w = 0; w < 3; w++) {
    const rc_jvalue *one = &worst->values[w];
    long idx = (long)jnum_at(one, "index", __FILE__, __LINE__);
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "%s", jstr(one, "command"));
    const char *argv[FX_MAX_ARGS + 1];
    int argc = split_command(cmd, argv, FX_MAX_ARGS - 1);
    /* the program as invoked: the test runs it by its build path */
    assert_string_equal(argv[0], RC_RAILCAL_EXE);
    argv[argc++] = "--json";
    argv[argc] = NULL;
    rc_cmd *sim = fx_run(fx, argv + 1);
    want_exit_at(sim, 0, __FILE__, __LINE__);
    const rc_jvalue *r = fx_json_at(fx, sim->out, __FILE__, __LINE__);
    char row[8192], f_out[64], f_t[64];
    csv_row(csv, idx, row, sizeof row);
    csv_field(row, col_out, f_out, sizeof f_out);
    csv_field(row, col_t, f_t, sizeof f_t);
    assert_string_equal(jstr(r, "outcome"), f_out);
    const rc_jvalue *te = rc_json_member(r, "t_engage");
    if (f_t[0]) {
      char mine[64];
      snprintf(mine, sizeof mine, "%.17g", te->number);
      assert_string_equal(mine, f_t);
    } else {
      assert_int_equal(te->type, RC_J_NULL);
    }
  }
}

/* with sensor noise the printed commands carry the noise stream
 * (--seed S --sample I), and each gives its row back bit for bit: every
 * metric of the export, not just t_engage */
static void test_worst_reproduce_noise(void **state) {
  rc_fx *fx = *state;
  const char *file = fx_write(fx, "noise.yaml",
                              "base: " RC_SOURCE_DIR
                              "/params/scenarios/downshift_3_2_supervisor.yaml\n"
                              "controller: {sigma_x: 2.0e-5}\n"
                              "spread:\n  scenario.z: uniform(-pitch/2, pitch/2)\n");
  const char *db = fx_path(fx, "n.db");
  rc_cmd *c = RUN(fx, "batch", file, "--samples", "24", "--seed", "9", "--out", db, "--quiet",
                  "--json");
  want_exit_at(c, 0, __FILE__, __LINE__);
  const rc_jvalue *j = fx_json_at(fx, c->out, __FILE__, __LINE__);
  const rc_jvalue *worst = rc_json_member(j, "worst");
  assert_non_null(worst);
  assert_true(worst->n >= 3);
  char *csv = export_samples(fx, db);
  int col_first = csv_column(csv, "t_engage"), col_last = csv_column(csv, "t_wait");
  int col_out = csv_column(csv, "outcome");
  for (int w = 0; w < 3; w++) {
    const rc_jvalue *one = &worst->values[w];
    long idx = (long)jnum_at(one, "index", __FILE__, __LINE__);
    char cmd[4096], tail[64];
    snprintf(cmd, sizeof cmd, "%s", jstr(one, "command"));
    snprintf(tail, sizeof tail, " --seed 9 --sample %ld", idx);
    size_t lc = strlen(cmd), lt = strlen(tail);
    assert_true(lc > lt && strcmp(cmd + lc - lt, tail) == 0);
    const char *argv[FX_MAX_ARGS + 1];
    int argc = split_command(cmd, argv, FX_MAX_ARGS - 1);
    argv[argc++] = "--json";
    argv[argc] = NULL;
    rc_cmd *sim = fx_run(fx, argv + 1);
    want_exit_at(sim, 0, __FILE__, __LINE__);
    const rc_jvalue *r = fx_json_at(fx, sim->out, __FILE__, __LINE__);
    char row[8192], field[64], name[64], mine[64];
    csv_row(csv, idx, row, sizeof row);
    csv_field(row, col_out, field, sizeof field);
    assert_string_equal(jstr(r, "outcome"), field);
    for (int k = col_first; k <= col_last; k++) {
      char header[4096];
      size_t hn = strcspn(csv, "\n");
      assert_true(hn < sizeof header);
      memcpy(header, csv, hn);
      header[hn] = '\0';
      csv_field(header, k, name, sizeof name);
      csv_field(row, k, field, sizeof field);
      const rc_jvalue *v = rc_json_member(r, name);
      assert_non_null(v);
      if (!field[0]) {
        assert_int_equal(v->type, RC_J_NULL);
        continue;
      }
      snprintf(mine, sizeof mine, "%.17g", v->number);
      if (strcmp(mine, field) != 0) print_error("sample %ld %s: %s vs %s\n", idx, name, mine, field);
      assert_string_equal(mine, field);
    }
    /* without the noise suffix the run is another one */
    argv[argc - 5] = "--json";
    argv[argc - 4] = NULL;
    rc_cmd *plain = fx_run(fx, argv + 1);
    want_exit_at(plain, 0, __FILE__, __LINE__);
    const rc_jvalue *p = fx_json_at(fx, plain->out, __FILE__, __LINE__);
    assert_true(jnum_at(p, "v_ring", __FILE__, __LINE__) != jnum_at(r, "v_ring", __FILE__, __LINE__));
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_batch_summary, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_batch_refusals, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_batch_ctrl_c_resume, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_batch_resume_defaults, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_batch_disk_full, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_batch_kill9_resume, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_worst_reproduce, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_worst_reproduce_noise, fx_setup, fx_teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

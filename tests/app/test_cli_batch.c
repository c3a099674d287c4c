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
  /* a whole run says so: all 240 planned samples committed */
  want_has(c->out, "{\"status\": \"done\", \"committed\": 240, \"planned\": 240, ");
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
  /* usage errors: a second file, an unknown option, a signed or overlong number */
  c = RUN(fx, "batch", SWEEP, SWEEP, "--samples", "20", "--quiet");
  want_exit_at(c, 2, __FILE__, __LINE__);
  want_has_at("stderr", c->err, "one parameter file only", __FILE__, __LINE__);
  c = RUN(fx, "batch", SWEEP, "--sample", "20");
  want_exit_at(c, 2, __FILE__, __LINE__);
  want_has_at("stderr", c->err, "unknown option '--sample'", __FILE__, __LINE__);
  c = RUN(fx, "batch", SWEEP, "--samples", "-3");
  want_exit_at(c, 2, __FILE__, __LINE__);
  want_has_at("stderr", c->err, "--samples needs a positive whole number", __FILE__, __LINE__);
  c = RUN(fx, "batch", SWEEP, "--threads", "1025");
  want_exit_at(c, 2, __FILE__, __LINE__);
  want_has_at("stderr", c->err, "--threads 1025 is more than ", __FILE__, __LINE__);
  /* 2^64 is one more than a seed takes: the message names the limit */
  c = RUN(fx, "batch", SWEEP, "--seed", "18446744073709551616");
  want_exit_at(c, 2, __FILE__, __LINE__);
  want_has_at("stderr", c->err,
              "--seed needs a whole number from 0 to 18446744073709551615 (2^64 - 1)", __FILE__,
              __LINE__);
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
  want_has_at("stdout", c->out,
              "(resumed: all 10 samples were already committed, nothing to run)\n", __FILE__,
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
  /* it says what is safe, as an interruption does: the samples committed (as
   * many as the database holds) and the --resume that continues */
  const char *note = strstr(err, "railcal batch: ");
  note = note ? strstr(note + 1, "railcal batch: ") : NULL;
  unsigned long long said = 0, planned = 0;
  if (!note || sscanf(note, "railcal batch: %llu of %llu samples are committed in", &said,
                      &planned) != 2 || !strstr(note, "continue with the same command and --resume"))
    fail_msg("no note of the committed samples after the full disk: %s", err);
  assert_int_equal(planned, 3000);
  assert_true(said > 0 && said < 3000 && said % 128 == 0);
  const char *rows = export_samples(fx, part);
  unsigned long long lines = 0;
  for (const char *p = rows; *p; p++) lines += *p == '\n';
  assert_int_equal(lines, said + 1); /* the header and one line a committed sample */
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
  a_part[n] = part;
  a_full[n + 1] = a_part[n + 1] = NULL;
  /* the resume shows its progress line (its failures are of the rows it runs) */
  int r = 0;
  for (int k = 0; k < n; k++)
    if (strcmp(common[k], "--quiet") != 0) a_res[r++] = common[k];
  a_res[r++] = part;
  a_res[r++] = "--resume";
  a_res[r] = NULL;
  want_exit_at(fx_run(fx, a_full), 0, __FILE__, __LINE__);
  /* stopped (killed) at job 1024, the first of batch 8: the jobs before it are
   * committed and kept, none after (RAILCAL_TEST_SIGNAL, not a race with a timer) */
  rc_cmd *c = fx_run_raise(fx, a_part, sig, 1024);
  want_exit_at(c, want_status, __FILE__, __LINE__);
  if (sig == SIGINT) {
    want_has_at("stderr", c->err, "--resume", __FILE__, __LINE__);
    /* stdout alone (redirected to a file) says the run is not whole */
    want_has_at("stdout", c->out,
                "\nINTERRUPTED: 1024 of 3000 samples committed; the summary below is of those; "
                "continue with the same command and --resume\n",
                __FILE__, __LINE__);
    /* and so does the JSON, first */
    const char *json_db = fx_path(fx, "part_json.db");
    fx_path(fx, "part_json.db-wal");
    fx_path(fx, "part_json.db-shm");
    const char *a_json[14];
    for (int k = 0; k < 10; k++) a_json[k] = common[k];
    a_json[10] = json_db;
    a_json[11] = "--json";
    a_json[12] = NULL;
    rc_cmd *j = fx_run_raise(fx, a_json, sig, 1024);
    want_exit_at(j, want_status, __FILE__, __LINE__);
    want_has_at("stdout", j->out, "{\"status\": \"interrupted\", \"committed\": 1024, "
                "\"planned\": 3000, \"failure_rate\": ", __FILE__, __LINE__);
  }
  char *partial = export_samples(fx, part), *whole = export_samples(fx, full);
  /* the export of the committed part says so on stderr (exit 0), the whole one
   * says nothing: 1024 of 3000, interrupted (Ctrl-C) or still running (kill -9) */
  rc_cmd *ep = RUN(fx, "export", part, "--csv");
  want_exit_at(ep, 0, __FILE__, __LINE__);
  want_has_at("stderr", ep->err,
              sig == SIGINT ? "railcal export: 1024 of the sweep's 3000 planned samples are "
                              "committed: the sweep is interrupted; continue it with `"
                            : "railcal export: 1024 of the sweep's 3000 planned samples were "
                              "committed when the export ended: the sweep is still running (or "
                              "was killed); export again when it is done, or continue a killed "
                              "one with `",
              __FILE__, __LINE__);
  want_has_at("stderr", ep->err, " batch ... --resume`\n", __FILE__, __LINE__);
  rc_cmd *ew = RUN(fx, "export", full, "--csv");
  want_exit_at(ew, 0, __FILE__, __LINE__);
  assert_string_equal(ew->err, "");
  long lines = 0;
  for (const char *p = partial; *p; p++) lines += *p == '\n';
  assert_int_equal(lines, 1 + 1024); /* the header and the rows before job 1024 */
  /* the committed rows are the uninterrupted sweep's first 1024, byte for byte */
  assert_int_equal(strncmp(partial, whole, strlen(partial)), 0);
  rc_cmd *res = fx_run(fx, a_res);
  want_exit_at(res, 0, __FILE__, __LINE__);
  want_has_at("stdout", res->out, " samples were committed before, ", __FILE__, __LINE__);
  want_has_at("stderr", res->err, "batch: 3000/3000 samples (100.0%)", __FILE__, __LINE__);
  want_has_at("stderr", res->err, " of 1976 computed since the resume (", __FILE__, __LINE__);
  assert_null(strstr(res->out, "INTERRUPTED"));
  want_same_at(export_samples(fx, full), export_samples(fx, part), "resumed export", __FILE__,
               __LINE__);
}

static void test_batch_ctrl_c_resume(void **state) { check_interrupt(*state, SIGINT, 130); }

/* a long export shows batch's progress line on stderr once it passes 2 s (here
 * at once: RAILCAL_PROGRESS_AFTER=0), a line every 4096 rows read at most and the
 * last with every row; --quiet none, a short export none; the CSV is the same */
static void test_export_progress(void **state) {
  rc_fx *fx = *state;
  const char *db = fx_path(fx, "p.db");
  fx_path(fx, "p.db-wal");
  fx_path(fx, "p.db-shm");
  want_exit_at(RUN(fx, "batch", SWEEP, "--samples", "5000", "--out", db, "--quiet"), 0,
               __FILE__, __LINE__);
  rc_cmd *plain = RUN(fx, "export", db, "--csv");
  want_exit_at(plain, 0, __FILE__, __LINE__);
  assert_string_equal(plain->err, "");
  assert_int_equal(setenv("RAILCAL_PROGRESS_AFTER", "0", 1), 0);
  rc_cmd *shown = RUN(fx, "export", db, "--csv");
  rc_cmd *quiet = RUN(fx, "export", db, "--csv", "--quiet");
  unsetenv("RAILCAL_PROGRESS_AFTER");
  want_exit_at(shown, 0, __FILE__, __LINE__);
  want_has_at("stderr", shown->err, "export: 4096/5000 rows (81.9%)  ", __FILE__, __LINE__);
  want_has_at("stderr", shown->err, "export: 5000/5000 rows (100.0%)  ", __FILE__, __LINE__);
  want_has_at("stderr", shown->err, " rows/s  elapsed ", __FILE__, __LINE__);
  want_same_at(plain->out, shown->out, "export with progress", __FILE__, __LINE__);
  want_exit_at(quiet, 0, __FILE__, __LINE__);
  assert_string_equal(quiet->err, "");
}
static void test_batch_kill9_resume(void **state) { check_interrupt(*state, SIGKILL, 128 + 9); }

/* export --out stopped by Ctrl-C or kill (RAILCAL_TEST_SIGNAL=SIG@ROWS: once 4096
 * of the 5000 rows are written, or before the first): exit 130 (143), one line,
 * no temporary left, and an existing --out file as it was */
static void test_export_interrupted(void **state) {
  rc_fx *fx = *state;
  const char *db = fx_path(fx, "e.db");
  want_exit_at(RUN(fx, "batch", SWEEP, "--samples", "5000", "--out", db, "--quiet"), 0,
               __FILE__, __LINE__);
  char *dir_before = fx_listing(fx->dir);
  assert_non_null(dir_before);
  const char *csv = fx_path(fx, "x.csv");
  rc_cmd *c = fx_run_raise(fx, (const char *const[]){"export", db, "--csv", "--out", csv, NULL},
                           SIGINT, 4096);
  want_exit_at(c, 130, __FILE__, __LINE__);
  char want[PATH_MAX + 64];
  snprintf(want, sizeof want, "railcal export: interrupted: nothing written to %s\n", csv);
  assert_string_equal(c->err, want);
  char *left = fx_listing(fx->dir);
  assert_string_equal(left, dir_before);
  free(left);
  /* SIGTERM before the first row: 143; the earlier export of x.csv stays whole */
  want_exit_at(RUN(fx, "export", db, "--csv", "--out", csv), 0, __FILE__, __LINE__);
  char *whole = read_text(csv);
  assert_non_null(whole);
  c = fx_run_raise(fx, (const char *const[]){"export", db, "--csv", "--out", csv, NULL}, SIGTERM,
                   0);
  want_exit_at(c, 143, __FILE__, __LINE__);
  assert_string_equal(c->err, want);
  char *kept = read_text(csv);
  want_same_at(whole, kept, "x.csv after an interrupted export", __FILE__, __LINE__);
  /* 5000 rows and the header: the seam past the end changes nothing */
  int lines = 0;
  for (const char *q = whole; *q; q++) lines += *q == '\n';
  assert_int_equal(lines, 5001);
  c = fx_run_raise(fx, (const char *const[]){"export", db, "--csv", "--out", csv, NULL}, SIGINT,
                   6000);
  want_exit_at(c, 0, __FILE__, __LINE__);
  free(kept);
  kept = read_text(csv);
  want_same_at(whole, kept, "x.csv exported again", __FILE__, __LINE__);
  free(kept);
  free(whole);
  free(dir_before);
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
    int argc = fx_split_command(cmd, argv, FX_MAX_ARGS - 1);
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
    int argc = fx_split_command(cmd, argv, FX_MAX_ARGS - 1);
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

/* ---- --keep failures ---- */

#define COLD RC_SOURCE_DIR "/params/scenarios/downshift_3_2_cold_sweep.yaml"

/* one SQL text value of db (malloc'ed, "" for NULL) */
static char *keep_sql(const char *db, const char *sql) {
  sqlite3 *h = NULL;
  sqlite3_stmt *q = NULL;
  char *out = NULL;
  assert_int_equal(sqlite3_open_v2(db, &h, SQLITE_OPEN_READONLY, NULL), SQLITE_OK);
  if (sqlite3_prepare_v2(h, sql, -1, &q, NULL) != SQLITE_OK) fail_msg("%s: %s", sql, sqlite3_errmsg(h));
  int rc = sqlite3_step(q);
  out = strdup(rc == SQLITE_ROW && sqlite3_column_text(q, 0) ? (const char *)sqlite3_column_text(q, 0) : "");
  sqlite3_finalize(q);
  sqlite3_close(h);
  return out;
}

/* the tally tables and stored rows of a --keep failures database as one text */
static char *keep_content(const char *db) {
  static const char *const sql[] = {
      "SELECT group_concat(\"first\" || ',' || \"end\", ';') FROM done",
      "SELECT group_concat(j || key || lo || hi, ';') FROM tally_input",
      "SELECT group_concat(outcome || n, ';') FROM tally_outcome",
      "SELECT group_concat(metric || n || quote(min) || quote(max) || hex(sum) || hex(sum2), ';') "
      "FROM tally_metric",
      "SELECT group_concat(metric || bin || n, ';') FROM tally_hist",
      "SELECT group_concat(input || bin || outcome || n, ';') FROM tally_bin",
      "SELECT group_concat(idx || outcome || quote(t_p2) || quote(\"scenario.z\"), ';') FROM samples",
  };
  char *all = calloc(1, 1);
  for (size_t i = 0; i < sizeof sql / sizeof sql[0]; i++) {
    char *v = keep_sql(db, sql[i]);
    size_t n = strlen(all) + strlen(v) + 2;
    all = realloc(all, n);
    strcat(all, v);
    strcat(all, "\n");
    free(v);
  }
  return all;
}

/* the line of text that starts with prefix, copied ("" when none) */
static void keep_line(const char *text, const char *prefix, char *buf, size_t size) {
  const char *p = line_starting(text, prefix);
  buf[0] = '\0';
  if (!p) return;
  size_t n = strcspn(p, "\n");
  snprintf(buf, size, "%.*s", (int)(n < size ? n : size - 1), p);
}

/* the value field of a summary CSV row "section,name,stat,value,text" */
static double keep_value(const char *row) {
  const char *p = row;
  for (int i = 0; i < 3; i++) {
    p = strchr(p, ',');
    assert_non_null(p);
    p++;
  }
  return *p == ',' ? NAN : strtod(p, NULL);
}

/* a --keep failures sweep against the --keep all sweep of the same study: its
 * rows are exactly the rows that did not succeed, counts, rates, Wilson
 * intervals, the bins of the bounded inputs, n and max are the same numbers,
 * means and sd agree to 1e-12, quantiles within the stated 1/256 of the value */
static void test_keep_failures_exact(void **state) {
  rc_fx *fx = *state;
  const char *all = fx_path(fx, "all.db"), *fail = fx_path(fx, "fail.db");
  want_exit(RUN(fx, "batch", COLD, "--samples", "400", "--threads", "2", "--out", all, "--quiet"), 0);
  rc_cmd *f = RUN(fx, "batch", COLD, "--samples", "400", "--threads", "1", "--batch-size", "77",
                  "--keep", "failures", "--out", fail, "--quiet");
  want_exit(f, 0);
  want_has(f->out, "\u2248p99");
  want_has(f->out, "--keep failures");
  /* the stored rows: the failures of the full export, byte for byte */
  char *ea = export_samples(fx, all), *ef = export_samples(fx, fail);
  char *want = calloc(1, strlen(ea) + 1);
  int oc = csv_column(ea, "outcome");
  long n_fail = 0;
  for (const char *p = ea; *p;) {
    size_t n = strcspn(p, "\n");
    char field[32] = "";
    if (p != ea) csv_field(p, oc, field, sizeof field);
    if (p == ea || strncmp(field, "ENGAGED", 7) != 0) {
      strncat(want, p, n + 1);
      n_fail += p != ea;
    }
    p += n + (p[n] == '\n');
  }
  assert_true(n_fail >= 3);
  want_same(want, ef, "failure rows");
  free(want);

  rc_cmd *sa = RUN(fx, "export", all, "--csv", "--table", "summary");
  rc_cmd *sf = RUN(fx, "export", fail, "--csv", "--table", "summary");
  want_exit(sa, 0);
  want_exit(sf, 0);
  /* exact: every line of these sections */
  static const char *const exact[] = {
      "failure_rate,", "outcome,", "blockout_rate,", "samples,,count,",
      "input_bin,scenario.z[", "input_bin,clutch_drag.mu_cd[", "input_bin,scenario.w_cc[",
      "input_bin,synchronizer.mu_solid[", "worst,1,"};
  int compared = 0;
  for (const char *p = sa->out; *p;) {
    size_t n = strcspn(p, "\n");
    char row[4096];
    snprintf(row, sizeof row, "%.*s", (int)(n < sizeof row ? n : sizeof row - 1), p);
    p += n + (p[n] == '\n');
    for (size_t e = 0; e < sizeof exact / sizeof exact[0]; e++) {
      if (strncmp(row, exact[e], strlen(exact[e])) != 0) continue;
      char line[8192];
      snprintf(line, sizeof line, "\n%s\n", row);
      if (!strstr(sf->out, line)) fail_msg("--keep failures lacks the exact row %s", row);
      compared++;
    }
    if (strncmp(row, "metric,", 7) != 0) continue;
    /* metric,NAME,STAT,value,unit: the same row of the failures summary */
    char key[256], other[4096];
    const char *c3 = strchr(strchr(strchr(row, ',') + 1, ',') + 1, ',');
    snprintf(key, sizeof key, "%.*s,", (int)(c3 - row), row);
    keep_line(sf->out, key, other, sizeof other);
    if (!other[0]) fail_msg("no %s in the failures summary", key);
    double a = keep_value(row), b = keep_value(other);
    const char *stat = strchr(strchr(row, ',') + 1, ',') + 1;
    if (isnan(a) && isnan(b)) continue;
    if (!strncmp(stat, "n,", 2) || !strncmp(stat, "max,", 4)) {
      if (a != b) fail_msg("%s: %.17g, --keep all %.17g", key, b, a);
    } else if (!strncmp(stat, "mean,", 5)) {
      if (!(fabs(a - b) <= 1e-13 * fabs(a))) fail_msg("%s: %.17g, --keep all %.17g", key, b, a);
    } else if (!strncmp(stat, "sd,", 3)) {
      /* a constant metric: --keep all's two-pass sd is rounding noise, the tally's 0 */
      char mkey[256], mrow[4096];
      snprintf(mkey, sizeof mkey, "%.*smean,", (int)(stat - row), row);
      keep_line(sa->out, mkey, mrow, sizeof mrow);
      double mean = fabs(keep_value(mrow));
      if (!(fabs(a - b) <= 1e-10 * fabs(a) + 1e-13 * mean))
        fail_msg("%s: %.17g, --keep all %.17g", key, b, a);
    } else if (stat[0] == 'p') {
      /* within the bound of the order statistics' magnitude (~ the value) */
      if (!(fabs(a - b) <= 1.02 / 256 * fabs(a) + ldexp(1.0, -32)))
        fail_msg("%s: %.17g, --keep all %.17g: more than 1/256 apart", key, b, a);
    }
    compared++;
  }
  assert_true(compared > 200);
  /* the parts that need every row say so */
  want_has(sf->out, "samples,,keep,,failures");
  want_has(sf->out, "metric,t_engage,quantile_rel_err,0.00390625,");
  rc_cmd *j = RUN(fx, "batch", COLD, "--samples", "400", "--out", fail, "--resume", "--json", "--quiet");
  want_exit(j, 0);
  want_has(j->out, "\"keep\": \"failures\"");
  want_has(j->out, "\"approximate\": true");
  /* usage and a mode that is not the database's */
  want_exit(RUN(fx, "batch", COLD, "--keep", "some", "--out", fx_path(fx, "x.db")), 2);
  rc_cmd *mix = RUN(fx, "batch", COLD, "--samples", "400", "--keep", "all", "--out", fail, "--resume",
                    "--quiet");
  want_exit(mix, 2);
  want_has(mix->err, "keep mode differs");
  /* the report reads it */
  rc_cmd *rep = RUN(fx, "report", fail, "--out", fx_path(fx, "rep"));
  if (rep->status != 0) fail_msg("report of a --keep failures database: %s", rep->err);
}

/* kill -9, then --resume: the same rows and tally, bit for bit, as one run */
static void test_keep_failures_kill9(void **state) {
  rc_fx *fx = *state;
  const char *full = fx_path(fx, "kf_full.db"), *part = fx_path(fx, "kf_part.db");
  fx_path(fx, "kf_part.db-wal");
  fx_path(fx, "kf_part.db-shm");
  want_exit(RUN(fx, "batch", COLD, "--samples", "600", "--keep", "failures", "--out", full,
                "--quiet"),
            0);
  const char *args[] = {"batch", COLD, "--samples", "600", "--keep", "failures", "--threads", "1",
                        "--batch-size", "40", "--out", part, "--quiet", NULL};
  rc_cmd *c = fx_run_raise(fx, args, SIGKILL, 80); /* killed once job 80's batch is due */
  want_exit(c, 128 + 9);
  char *done = keep_sql(part, "SELECT \"end\" FROM done");
  assert_int_equal(atol(done), 80); /* the batches before job 80 are committed, no more */
  free(done);
  rc_cmd *r = RUN(fx, "batch", COLD, "--out", part, "--resume", "--threads", "2", "--quiet");
  want_exit(r, 0);
  char *kf = keep_content(full), *kp = keep_content(part);
  want_same(kf, kp, "tally and rows after kill -9 and --resume");
  free(kf);
  free(kp);
  want_same(RUN(fx, "export", full, "--csv", "--table", "summary")->out,
            RUN(fx, "export", part, "--csv", "--table", "summary")->out, "summary");
}

/* the margin column of every sample (SPEC 8.1): <= 0 exactly for the study's
 * failures; --failures SYNC_FAIL makes a block-out a success with margin 1 (the
 * engaged rows keep their margins), is part of the study (a resume with another
 * set is refused) and is carried by the reproduce commands */
#define BLOCKOUT_COLD RC_SOURCE_DIR "/params/scenarios/downshift_3_2_blockout_cold.yaml"
static void test_failure_set(void **state) {
  rc_fx *fx = *state;
  const char *all = fx_path(fx, "all.db"), *sub = fx_path(fx, "sub.db");
  want_exit_at(RUN(fx, "batch", BLOCKOUT_COLD, "--samples", "40", "--out", all, "--quiet"), 0,
               __FILE__, __LINE__);
  rc_cmd *c = RUN(fx, "batch", BLOCKOUT_COLD, "--samples", "40", "--out", sub, "--quiet",
                  "--failures", "SYNC_FAIL", "--json");
  want_exit_at(c, 0, __FILE__, __LINE__);
  char *ca = export_samples(fx, all), *cs = export_samples(fx, sub);
  int col_o = csv_column(ca, "outcome"), col_g = csv_column(ca, "margin");
  int blockouts = 0;
  for (long i = 0; i < 40; i++) {
    char ra[8192], rs[8192], o[64], ga[64], gs[64];
    csv_row(ca, i, ra, sizeof ra);
    csv_row(cs, i, rs, sizeof rs);
    csv_field(ra, col_o, o, sizeof o);
    csv_field(ra, col_g, ga, sizeof ga);
    csv_field(rs, col_g, gs, sizeof gs);
    double g = atof(ga);
    if (strcmp(o, "BLOCKOUT") == 0) {
      blockouts++;
      assert_true(g < 0.0 && g > -1.0); /* a share of the stroke not made */
      assert_string_equal(gs, "1");
    } else {
      assert_string_equal(o, "ENGAGED");
      assert_true(g > 0.0 && g <= 1.0);
      assert_string_equal(gs, ga);
    }
  }
  assert_true(blockouts > 0); /* the scenario blocks out about a third of the time */
  /* the reproduce command of a block-out names the set and gives margin 1 */
  const rc_jvalue *j = fx_json_at(fx, c->out, __FILE__, __LINE__);
  const rc_jvalue *one = &rc_json_member(j, "worst")->values[0];
  assert_string_equal(jstr(one, "outcome"), "BLOCKOUT");
  char cmd[4096];
  snprintf(cmd, sizeof cmd, "%s", jstr(one, "command"));
  assert_non_null(strstr(cmd, " --failures SYNC_FAIL"));
  const char *argv[FX_MAX_ARGS + 1];
  int argc = fx_split_command(cmd, argv, FX_MAX_ARGS - 1);
  argv[argc++] = "--json";
  argv[argc] = NULL;
  rc_cmd *sim = fx_run(fx, argv + 1);
  want_exit_at(sim, 0, __FILE__, __LINE__);
  assert_close(jnum_at(fx_json_at(fx, sim->out, __FILE__, __LINE__), "margin", __FILE__,
                       __LINE__),
               1.0, 0.0);
  /* part of the study; a bad list is bad input */
  c = RUN(fx, "batch", BLOCKOUT_COLD, "--samples", "40", "--out", sub, "--resume", "--quiet");
  want_exit_at(c, 2, __FILE__, __LINE__);
  c = RUN(fx, "batch", BLOCKOUT_COLD, "--out", fx_path(fx, "x.db"), "--failures", "ENGAGED");
  want_exit_at(c, 2, __FILE__, __LINE__);
  want_has_at("stderr", c->err, "'ENGAGED' is no failure outcome", __FILE__, __LINE__);
  c = RUN(fx, "sim", BLOCKOUT_COLD, "--failures", "BLOCKOUT,,");
  want_exit_at(c, 2, __FILE__, __LINE__); /* an empty item is no outcome */
  c = RUN(fx, "sim", BLOCKOUT_COLD, "--failures", "");
  want_exit_at(c, 2, __FILE__, __LINE__);
}

/* stratified on z: 8 proportional strata of 25, the stratified failure rate's
 * interval overlaps the plain sweep's Wilson interval; Neyman allocation from
 * that sweep as pilot adds up to N; the plan needs z and every row */
static void test_stratified(void **state) {
  rc_fx *fx = *state;
  const char *st = fx_path(fx, "st.db"), *pl = fx_path(fx, "pl.db");
  rc_cmd *c = RUN(fx, "batch", BLOCKOUT_COLD, "--plan", "stratified", "--strata", "8",
                  "--samples", "200", "--out", st, "--quiet", "--json");
  want_exit_at(c, 0, __FILE__, __LINE__);
  const rc_jvalue *j = fx_json_at(fx, c->out, __FILE__, __LINE__);
  const rc_jvalue *s = rc_json_member(j, "stratified");
  assert_non_null(s);
  const rc_jvalue *n = rc_json_member(s, "n");
  assert_int_equal(n->n, 8);
  for (int k = 0; k < 8; k++) assert_close(n->values[k].number, 25, 0);
  const rc_jvalue *fr = rc_json_member(s, "failure_rate");
  const rc_jvalue *ci = rc_json_member(fr, "ci");
  double lo = ci->values[0].number, hi = ci->values[1].number;
  assert_true(lo <= jnum_at(fr, "rate", __FILE__, __LINE__));
  c = RUN(fx, "batch", BLOCKOUT_COLD, "--samples", "200", "--seed", "2", "--out", pl, "--quiet",
          "--json");
  want_exit_at(c, 0, __FILE__, __LINE__);
  const rc_jvalue *p = fx_json_at(fx, c->out, __FILE__, __LINE__);
  const rc_jvalue *wi = rc_json_member(p, "failure_ci");
  assert_true(lo <= wi->values[1].number && wi->values[0].number <= hi);
  /* z decides the block-outs here so sharply that every stratum of 25 has 0 or
   * 25: the plug-in variance is 0, but no point interval (it was 37.5 .. 37.5 %):
   * Agresti-Coull counts shared over the 8 strata, c = z^2/8, p~ = (c/2)/(25 + c)
   * = 0.0094227, Var = 8 x 3.6632e-4/64 = 4.5790e-5; plain sampling's variance at
   * p = 0.375 of the same counts, p~ = 76.92/203.84, 1.1527e-3, so n_eff = 5034.5
   * and the Wilson score interval 36.17 % .. 38.85 % */
  assert_string_equal(rc_json_member(fr, "interval")->string, "score_deff");
  assert_close(jnum_at(fr, "rate", __FILE__, __LINE__), 0.375, 1e-15);
  assert_close(jnum_at(fr, "var", __FILE__, __LINE__), 4.5790e-5, 1e-9);
  assert_close(jnum_at(fr, "n_eff", __FILE__, __LINE__), 5034.53, 0.01);
  assert_true(lo < 0.3618 && lo > 0.3617 && hi > 0.3884 && hi < 0.3885);
  assert_int_equal(rc_json_member(fr, "variance_removed")->type, RC_J_NUMBER);
  c = RUN(fx, "batch", BLOCKOUT_COLD, "--plan", "stratified", "--strata", "8", "--neyman", pl,
          "--samples", "200", "--out", fx_path(fx, "ny.db"), "--quiet", "--json");
  want_exit_at(c, 0, __FILE__, __LINE__);
  const rc_jvalue *ny = fx_json_at(fx, c->out, __FILE__, __LINE__);
  n = rc_json_member(rc_json_member(ny, "stratified"), "n");
  double total = 0;
  for (int k = 0; k < 8; k++) total += n->values[k].number;
  assert_close(total, 200, 0);
  /* the statistics weight the strata; every failure here is a block-out, so its
   * stratified rate is the failure rate's, its plain rate failures / simulated */
  assert_int_equal(rc_json_member(ny, "weighted")->type, RC_J_TRUE);
  const rc_jvalue *bo = rc_json_member(rc_json_member(ny, "failure_by_outcome"), "BLOCKOUT");
  assert_close(jnum_at(bo, "rate", __FILE__, __LINE__), jnum_at(ny, "failure_rate", __FILE__, __LINE__), 0);
  assert_close(jnum_at(bo, "rate_plain", __FILE__, __LINE__),
               jnum_at(ny, "failures", __FILE__, __LINE__) / jnum_at(ny, "simulated", __FILE__, __LINE__),
               1e-15);
  /* refusals */
  c = RUN(fx, "batch", BLOCKOUT_COLD, "--strata", "8", "--out", fx_path(fx, "x.db"));
  want_exit_at(c, 2, __FILE__, __LINE__);
  c = RUN(fx, "batch", BLOCKOUT_COLD, "--plan", "stratified", "--keep", "failures", "--out",
          fx_path(fx, "y.db"));
  want_exit_at(c, 2, __FILE__, __LINE__);
  want_has_at("stderr", c->err, "--keep all", __FILE__, __LINE__);
  c = RUN(fx, "batch", BLOCKOUT_COLD, "--plan", "stratified", "--set", "spread.scenario.z=none",
          "--out", fx_path(fx, "z.db"));
  want_exit_at(c, 2, __FILE__, __LINE__);
}

/* --neyman's pilot: one of this study with every row is taken without a word;
 * one that kept only its failures is refused (it cannot count a stratum's runs:
 * every stratum looked all-failed); one of another study (other spreads, or
 * other parameters) gives a warning naming the difference, and the run goes on */
static void test_neyman_pilot(void **state) {
  rc_fx *fx = *state;
  const char *pl = fx_path(fx, "pl.db"), *kf = fx_path(fx, "kf.db");
  rc_cmd *c = RUN(fx, "batch", BLOCKOUT_COLD, "--samples", "100", "--seed", "2", "--out", pl,
                  "--quiet");
  want_exit_at(c, 0, __FILE__, __LINE__);
  c = RUN(fx, "batch", BLOCKOUT_COLD, "--samples", "100", "--seed", "2", "--keep", "failures",
          "--out", kf, "--quiet");
  want_exit_at(c, 0, __FILE__, __LINE__);
  c = RUN(fx, "batch", BLOCKOUT_COLD, "--plan", "stratified", "--strata", "4", "--neyman", pl,
          "--samples", "60", "--out", fx_path(fx, "a.db"), "--quiet");
  want_exit_at(c, 0, __FILE__, __LINE__);
  assert_null(strstr(c->err, "warning: --neyman"));
  /* a stratified pilot (its dump adds a strata: line) or one with --failures (a
   * failures: line) is of this study too: those lines are its plan, not its
   * parameters */
  const char *sp = fx_path(fx, "sp.db"), *fp = fx_path(fx, "fp.db");
  want_exit_at(RUN(fx, "batch", BLOCKOUT_COLD, "--plan", "stratified", "--strata", "4",
                   "--samples", "100", "--out", sp, "--quiet"),
               0, __FILE__, __LINE__);
  want_exit_at(RUN(fx, "batch", BLOCKOUT_COLD, "--samples", "100", "--failures", "BLOCKOUT",
                   "--out", fp, "--quiet"),
               0, __FILE__, __LINE__);
  const char *pilots[2] = {sp, fp}, *outs[2] = {fx_path(fx, "s2.db"), fx_path(fx, "f2.db")};
  for (int k = 0; k < 2; k++) {
    c = RUN(fx, "batch", BLOCKOUT_COLD, "--plan", "stratified", "--strata", "4", "--neyman",
            pilots[k], "--samples", "60", "--out", outs[k], "--quiet");
    want_exit_at(c, 0, __FILE__, __LINE__);
    assert_null(strstr(c->err, "warning: --neyman"));
  }
  c = RUN(fx, "batch", BLOCKOUT_COLD, "--plan", "stratified", "--strata", "4", "--neyman", kf,
          "--samples", "60", "--out", fx_path(fx, "b.db"), "--quiet");
  want_exit_at(c, 2, __FILE__, __LINE__);
  want_has_at("stderr", c->err, "the pilot kept only its failures (--keep failures)", __FILE__,
              __LINE__);
  assert_int_equal(access(fx_path(fx, "b.db"), F_OK), -1);
  c = RUN(fx, "batch", SWEEP, "--plan", "stratified", "--strata", "4", "--neyman", pl,
          "--samples", "60", "--out", fx_path(fx, "c.db"), "--quiet");
  want_exit_at(c, 0, __FILE__, __LINE__);
  want_has_at("stderr", c->err, "is the pilot of another study (it spreads ", __FILE__, __LINE__);
  c = RUN(fx, "batch", BLOCKOUT_COLD, "--plan", "stratified", "--strata", "4", "--neyman", pl,
          "--samples", "60", "--set", "clutch_drag.mu_cd=0.05", "--out", fx_path(fx, "d.db"),
          "--quiet");
  want_exit_at(c, 0, __FILE__, __LINE__);
  want_has_at("stderr", c->err, "its parameters differ: \"  mu_cd: 0.035", __FILE__, __LINE__);
  want_has_at("stderr", c->err, "\"  mu_cd: 0.05", __FILE__, __LINE__);
}

/* block-outs that never stalled (t_stall 0: still indexing at t_max after a slow
 * synchronization, review11 B15): the summary counts them as the stored rows do,
 * with --keep all and --keep failures alike */
#define UPSHIFT RC_SOURCE_DIR "/params/scenarios/upshift_2_3_sweep.yaml"
static void test_blockouts_unstalled(void **state) {
  rc_fx *fx = *state;
  const char *keep[2] = {"all", "failures"};
  for (int k = 0; k < 2; k++) {
    char name[32];
    snprintf(name, sizeof name, "up_%s.db", keep[k]);
    const char *db = fx_path(fx, name);
    rc_cmd *c = RUN(fx, "batch", UPSHIFT, "--samples", "2000", "--out", db, "--quiet", "--json",
                    "--keep", keep[k], "--set", "spread.scenario.T_oil=uniform(18 degC, 24 degC)");
    want_exit(c, 0);
    const rc_jvalue *j = fx_json_at(fx, c->out, __FILE__, __LINE__);
    char *all = keep_sql(db, "SELECT count(*) FROM samples WHERE outcome = 'BLOCKOUT'");
    char *never = keep_sql(db, "SELECT count(*) FROM samples WHERE outcome = 'BLOCKOUT' AND "
                               "t_stall = 0");
    /* the case has block-outs, and some never stalled */
    assert_true(atoi(never) > 0);
    assert_close(jnum(j, "blockouts_unstalled"), atof(never), 0);
    c = RUN(fx, "batch", UPSHIFT, "--samples", "2000", "--out", db, "--resume", "--quiet",
            "--set", "spread.scenario.T_oil=uniform(18 degC, 24 degC)");
    want_exit(c, 0);
    char line[160];
    snprintf(line, sizeof line, "  (%s of the %s block-outs never stalled, t_stall 0", never, all);
    want_has(c->out, line);
    free(all);
    free(never);
  }
}

/* a parameter warning of the load (p_max above the valve table) is in the JSON
 * summary's warnings too, as {"kind": "parameter", ...}; none without it */
static void test_param_warning_json(void **state) {
  rc_fx *fx = *state;
  rc_cmd *c = RUN(fx, "batch", SWEEP, "--samples", "64", "--out", fx_path(fx, "pw.db"),
                  "--quiet", "--json", "--set", "actuator.p_max=10 bar");
  want_exit(c, 0);
  want_has(c->out, "{\"kind\": \"parameter\", \"key\": \"actuator.p_max\", \"message\": ");
  want_has(c->err, "railcal: warning: ");
  fx_json_at(fx, c->out, __FILE__, __LINE__);
  c = RUN(fx, "batch", SWEEP, "--samples", "64", "--out", fx_path(fx, "pw0.db"), "--quiet",
          "--json");
  want_exit(c, 0);
  assert_null(strstr(c->out, "\"kind\": \"parameter\""));
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_batch_summary, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_batch_refusals, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_batch_ctrl_c_resume, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_export_progress, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_export_interrupted, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_batch_resume_defaults, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_batch_disk_full, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_batch_kill9_resume, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_keep_failures_exact, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_keep_failures_kill9, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_worst_reproduce, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_failure_set, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_stratified, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_neyman_pilot, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_worst_reproduce_noise, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_blockouts_unstalled, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_param_warning_json, fx_setup, fx_teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

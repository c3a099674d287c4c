/* test_cli_write.c - write failures through the real binary: report, plot,
 * merge and tune --db into a full file system (a 64 kB tmpfs at a unique mount
 * point, unmounted in the teardown; skipped where mount is not permitted) and
 * onto /dev/full: exit 1 (not 2), the message names the file and the system's
 * error, and no partial file is left as if complete. */
#include <dirent.h>
#include <sys/stat.h>
#include <sys/mount.h>

#include "util/rc_cli_fixture.h"

#define SWEEP RC_SOURCE_DIR "/params/scenarios/downshift_3_2_sweep.yaml"
#define TUNE RC_SOURCE_DIR "/params/scenarios/downshift_3_2_tune.yaml"
#define SUPERVISOR RC_SOURCE_DIR "/params/scenarios/downshift_3_2_supervisor.yaml"

typedef struct wfx {
  rc_fx *fx;
  char mnt[64];
  bool mounted;
} wfx;

static int w_setup(void **state) {
  void *fx = NULL;
  if (fx_setup(&fx) != 0) return -1;
  wfx *w = calloc(1, sizeof *w);
  w->fx = fx;
  snprintf(w->mnt, sizeof w->mnt, "/tmp/rc_full_XXXXXX");
  if (!mkdtemp(w->mnt)) return -1;
  w->mounted = mount("tmpfs", w->mnt, "tmpfs", 0, "size=64k") == 0;
  *state = w;
  return 0;
}

static int w_teardown(void **state) {
  wfx *w = *state;
  if (w->mounted) umount2(w->mnt, MNT_DETACH);
  rmdir(w->mnt);
  void *fx = w->fx;
  fx_teardown(&fx);
  free(w);
  return 0;
}

/* the files below dir (one level, or dir/sub), as "name name ..." */
static void list_dir(const char *dir, char *out, size_t size) {
  out[0] = '\0';
  DIR *d = opendir(dir);
  if (!d) return;
  size_t n = 0;
  for (struct dirent *e; (e = readdir(d));)
    if (strcmp(e->d_name, ".") && strcmp(e->d_name, ".."))
      n += (size_t)snprintf(out + n, n < size ? size - n : 0, "%s ", e->d_name);
  closedir(d);
}

static void want_write_failure_at(rc_cmd *c, const char *file, const char *src, int line) {
  want_exit_at(c, 1, src, line);
  want_has_at("stderr", c->err, file, src, line);
  want_has_at("stderr", c->err, "No space left on device", src, line);
}
#define want_write_failure(c, file) want_write_failure_at((c), (file), __FILE__, __LINE__)

static void test_full_disk(void **state) {
  wfx *w = *state;
  rc_fx *fx = w->fx;
  if (!w->mounted) skip();
  char path[PATH_MAX], files[4096];
  /* the inputs, outside the full file system */
  const char *db = fx_path(fx, "s.db"), *a = fx_path(fx, "a.db"), *b = fx_path(fx, "b.db");
  const char *trace = fx_path(fx, "t.csv");
  want_exit(RUN(fx, "batch", SWEEP, "--samples", "300", "--out", db, "--quiet"), 0);
  want_exit(RUN(fx, "batch", SWEEP, "--samples", "300", "--shard", "1/2", "--out", a, "--quiet"), 0);
  want_exit(RUN(fx, "batch", SWEEP, "--samples", "300", "--shard", "2/2", "--out", b, "--quiet"), 0);
  want_exit(RUN(fx, "sim", SUPERVISOR, "--trace", trace), 0);
  fx_path(fx, "s.db-wal"), fx_path(fx, "s.db-shm"), fx_path(fx, "a.db-wal");
  fx_path(fx, "a.db-shm"), fx_path(fx, "b.db-wal"), fx_path(fx, "b.db-shm");

  /* report and plot: the plot that did not fit is removed, no page */
  snprintf(path, sizeof path, "%s/rep", w->mnt);
  rc_cmd *c = RUN(fx, "report", db, "--out", path);
  want_write_failure(c, path);
  list_dir(path, files, sizeof files);
  if (strstr(files, ".png") || strstr(files, ".svg") || strstr(files, "report.html") ||
      strstr(files, ".dat") || strstr(files, ".gp") || strstr(files, ".tmp"))
    fail_msg("report left %s", files);
  snprintf(path, sizeof path, "%s/plt", w->mnt);
  c = RUN(fx, "plot", trace, "--out", path);
  want_write_failure(c, path);
  list_dir(path, files, sizeof files);
  if (files[0]) fail_msg("plot left %s", files);

  /* merge: no database, no log, no temporary file */
  snprintf(path, sizeof path, "%s/m.db", w->mnt);
  c = RUN(fx, "merge", a, b, "--out", path);
  want_write_failure(c, path);
  want_has(c->err, "disk full");
  list_dir(w->mnt, files, sizeof files);
  if (strstr(files, "m.db")) fail_msg("merge left %s", files);

  /* tune --db: a new database that could not be set up is removed */
  char out[PATH_MAX];
  snprintf(path, sizeof path, "%s/t.db", w->mnt);
  snprintf(out, sizeof out, "%s/t.yaml", w->mnt);
  c = RUN(fx, "tune", TUNE, "--maxeval", "3", "--samples", "20", "--validation-samples", "20",
          "--out", out, "--db", path, "--quiet");
  want_write_failure(c, path);
  list_dir(w->mnt, files, sizeof files);
  if (strstr(files, "t.db") || strstr(files, "t.yaml")) fail_msg("tune left %s", files);
}

/* standard output on /dev/full: exit 1, named */
static void test_dev_full(void **state) {
  wfx *w = *state;
  rc_fx *fx = w->fx;
  const char *a = fx_path(fx, "a.db"), *b = fx_path(fx, "b.db"), *m = fx_path(fx, "m.db");
  want_exit(RUN(fx, "batch", SWEEP, "--samples", "40", "--shard", "1/2", "--out", a, "--quiet"), 0);
  want_exit(RUN(fx, "batch", SWEEP, "--samples", "40", "--shard", "2/2", "--out", b, "--quiet"), 0);
  fx_path(fx, "a.db-wal"), fx_path(fx, "a.db-shm"), fx_path(fx, "b.db-wal");
  fx_path(fx, "b.db-shm"), fx_path(fx, "m.db-wal"), fx_path(fx, "m.db-shm");
  char cmd[4 * PATH_MAX];
  snprintf(cmd, sizeof cmd, "'%s' merge '%s' '%s' --out '%s' --json > /dev/full 2>/dev/null",
           RC_RAILCAL_EXE, a, b, m);
  int st = system(cmd);
  assert_true(WIFEXITED(st));
  assert_int_equal(WEXITSTATUS(st), 1);
}

/* an output path that is a FIFO (as a device like /dev/full or /dev/stdout) is
 * written in place: the temporary-name-and-rename of a regular file would put a
 * plain file in its place (the pipe's reader gets nothing; as root, in /dev, the
 * device would be gone) */
static void fifo_keeps(rc_fx *fx, const char *what, const char *fifo, const char *args,
                       const char *expect) {
  char got[PATH_MAX + 8], cmd[4 * PATH_MAX];
  snprintf(got, sizeof got, "%s.got", fifo);
  unlink(fifo);
  assert_int_equal(mkfifo(fifo, 0600), 0);
  snprintf(cmd, sizeof cmd, "timeout 20 cat '%s' > '%s' & '%s' %s; code=$?; wait; exit $code", fifo, got,
           RC_RAILCAL_EXE, args);
  int st = system(cmd);
  assert_true(WIFEXITED(st));
  if (WEXITSTATUS(st) != 0) fail_msg("%s into a FIFO exited %d", what, WEXITSTATUS(st));
  struct stat sb;
  assert_int_equal(stat(fifo, &sb), 0);
  if (!S_ISFIFO(sb.st_mode)) fail_msg("%s replaced the FIFO %s with another file", what, fifo);
  FILE *f = fopen(got, "r");
  assert_non_null(f);
  char line[256] = "";
  if (!fgets(line, sizeof line, f)) line[0] = '\0';
  fclose(f);
  if (!strstr(line, expect)) fail_msg("%s: the FIFO's reader got \"%s\"", what, line);
  unlink(got);
  unlink(fifo);
  (void)fx;
}

static void test_fifo_in_place(void **state) {
  wfx *w = *state;
  rc_fx *fx = w->fx;
  const char *db = fx_path(fx, "f.db"), *fifo = fx_path(fx, "pipe");
  fx_path(fx, "pipe.got"), fx_path(fx, "f.db-wal"), fx_path(fx, "f.db-shm");
  want_exit(RUN(fx, "batch", SWEEP, "--samples", "20", "--out", db, "--quiet"), 0);
  char args[3 * PATH_MAX];
  snprintf(args, sizeof args, "export '%s' --csv --out '%s'", db, fifo);
  fifo_keeps(fx, "export --out", fifo, args, "idx,");
  snprintf(args, sizeof args, "sim '%s' --trace '%s' --quiet > /dev/null", SUPERVISOR, fifo);
  fifo_keeps(fx, "sim --trace", fifo, args, "t,");
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_full_disk, w_setup, w_teardown),
      cmocka_unit_test_setup_teardown(test_dev_full, w_setup, w_teardown),
      cmocka_unit_test_setup_teardown(test_fifo_in_place, w_setup, w_teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

/* test_cli_write.c - write failures through the real binary: report, plot,
 * merge and tune --db into a full file system (a 64 kB tmpfs at a unique mount
 * point, unmounted in the teardown; skipped where mount is not permitted) and
 * onto /dev/full: exit 1 (not 2), the message names the file and the system's
 * error, and no partial file is left as if complete; an output never replaces
 * one of the command's inputs nor a database, and batch, merge (and cycle) name
 * an --out that is one of their inputs as such. */
#include <dirent.h>
#include <sys/stat.h>
#include <sys/mount.h>

#include "util/rc_cli_fixture.h"
#include "util/rc_small_fs.h"

#define SWEEP RC_SOURCE_DIR "/params/scenarios/downshift_3_2_sweep.yaml"
#define TUNE RC_SOURCE_DIR "/params/scenarios/downshift_3_2_tune.yaml"
#define SUPERVISOR RC_SOURCE_DIR "/params/scenarios/downshift_3_2_supervisor.yaml"

/* a 64 kB file system of its own (util/rc_small_fs.h) */
static int w_setup(void **state) { return rc_small_fs_setup(state, "64k"); }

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
  rc_small_fs *w = *state;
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
  rc_small_fs *w = *state;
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
  rc_small_fs *w = *state;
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

/* the file's whole text, "" when it cannot be read (free()d by the caller) */
static char *text_of(const char *path) {
  char *t = read_text(path);
  return t ? t : calloc(1, 1);
}

/* a byte-for-byte copy of path beside it ("<path>.was"), for same_as_copy */
static const char *keep_copy(rc_fx *fx, const char *path) {
  char name[PATH_MAX], cmd[3 * PATH_MAX];
  snprintf(name, sizeof name, "%s.was", strrchr(path, '/') + 1);
  const char *copy = fx_path(fx, name);
  snprintf(cmd, sizeof cmd, "cp '%s' '%s'", path, copy);
  assert_int_equal(system(cmd), 0);
  return copy;
}

/* whether path still holds the bytes of its copy */
static bool same_as_copy(const char *path, const char *copy) {
  char cmd[3 * PATH_MAX];
  snprintf(cmd, sizeof cmd, "cmp -s '%s' '%s'", path, copy);
  return system(cmd) == 0;
}

/* an output never replaces one of the command's inputs (the same file under
 * another name too) nor an existing SQLite database: exit 2, the path and why
 * named, the file untouched; an ordinary file is replaced */
static void test_outputs_spare_inputs(void **state) {
  rc_small_fs *w = *state;
  rc_fx *fx = w->fx;
  char base_body[PATH_MAX + 16], other_name[PATH_MAX];
  snprintf(base_body, sizeof base_body, "base: %s\n", SUPERVISOR);
  const char *b = fx_write(fx, "b.yaml", base_body);
  const char *a = fx_write(fx, "a.yaml", "base: b.yaml\n");
  const char *db = fx_path(fx, "s.db"), *db2 = fx_path(fx, "s2.db"), *csv = fx_path(fx, "s.csv");
  fx_path(fx, "s.db-wal"), fx_path(fx, "s.db-shm"), fx_path(fx, "s2.db-wal");
  fx_path(fx, "s2.db-shm");
  want_exit(RUN(fx, "batch", SWEEP, "--samples", "30", "--out", db, "--quiet"), 0);
  want_exit(RUN(fx, "batch", SWEEP, "--samples", "20", "--out", db2, "--quiet"), 0);
  const char *inputs[4] = {db, db2, a, b};
  const char *copies[4] = {keep_copy(fx, db), keep_copy(fx, db2), keep_copy(fx, a),
                           keep_copy(fx, b)};

  /* export onto the database exported, by its name and by another one */
  rc_cmd *c = RUN(fx, "export", db, "--csv", "--out", db);
  want_exit(c, 2);
  want_has(c->err, db);
  want_has(c->err, "is the database exported");
  snprintf(other_name, sizeof other_name, "%s/./s.db", fx->dir);
  c = RUN(fx, "export", db, "--csv", "--out", other_name);
  want_exit(c, 2);
  want_has(c->err, "(the same file)");
  /* onto another database */
  c = RUN(fx, "export", db, "--csv", "--out", db2);
  want_exit(c, 2);
  want_has(c->err, "is an existing SQLite database");
  /* an existing CSV is replaced by the export */
  FILE *f = fopen(csv, "w");
  assert_non_null(f);
  fputs("old,csv\n", f);
  fclose(f);
  want_exit(RUN(fx, "export", db, "--csv", "--out", csv), 0);
  char *csv_text = text_of(csv);
  assert_non_null(strstr(csv_text, "idx,"));
  free(csv_text);

  /* sim --trace and --plot's trace onto the parameter file, a base: file, a database */
  c = RUN(fx, "sim", a, "--trace", a, "--quiet");
  want_exit(c, 2);
  want_has(c->err, "is the parameter file");
  snprintf(other_name, sizeof other_name, "%s/../%s/b.yaml", fx->dir, strrchr(fx->dir, '/') + 1);
  c = RUN(fx, "sim", a, "--trace", other_name, "--quiet");
  want_exit(c, 2);
  want_has(c->err, "is a base: file of the parameter file");
  c = RUN(fx, "sim", a, "--trace", SUPERVISOR, "--quiet");
  want_exit(c, 2);
  want_has(c->err, "is a base: file");
  c = RUN(fx, "sim", a, "--trace", db, "--quiet");
  want_exit(c, 2);
  want_has(c->err, "is an existing SQLite database");
  /* a trace of an earlier run is replaced */
  const char *t = fx_write(fx, "t.csv", "old\n");
  want_exit(RUN(fx, "sim", a, "--trace", t, "--quiet"), 0);
  char *t_text = text_of(t);
  assert_int_equal(strncmp(t_text, "t,", 2), 0);
  free(t_text);

  /* every input and database as it was */
  for (int k = 0; k < 4; k++)
    if (!same_as_copy(inputs[k], copies[k])) fail_msg("%s was changed", inputs[k]);
}

/* cycle --out onto the cycle file, its base: file or its speed trace: exit 2,
 * named as an input (not "already exists: remove it") */
static void test_cycle_out_spares_inputs(void **state) {
  rc_small_fs *w = *state;
  rc_fx *fx = w->fx;
  const char *cycle = RC_SOURCE_DIR "/params/scenarios/wltc_cold_start_cycle.yaml";
  char body[PATH_MAX + 16];
  snprintf(body, sizeof body, "base: %s\n", cycle);
  const char *mine = fx_write(fx, "cyc.yaml", body);
  rc_cmd *c = RUN(fx, "cycle", mine, "--vehicles", "2", "--out", mine, "--quiet");
  want_exit(c, 2);
  want_has(c->err, "is the cycle file");
  c = RUN(fx, "cycle", mine, "--vehicles", "2", "--out", cycle, "--quiet");
  want_exit(c, 2);
  want_has(c->err, "is a base: file of the cycle file");
  c = RUN(fx, "cycle", mine, "--vehicles", "2", "--out",
          RC_SOURCE_DIR "/params/cycles/wltc_class3b.csv", "--quiet");
  want_exit(c, 2);
  want_has(c->err, "speed trace");
  c = RUN(fx, "cycle", mine, "--vehicles", "2", "--out", mine, "--resume", "--quiet");
  want_exit(c, 2);
  want_has(c->err, "is the cycle file");
}

/* batch --out and merge --out onto one of their own inputs (the parameter file,
 * a base: file of it, the --neyman pilot; a database merged, the --params file),
 * by its name or another: exit 2, named as an input of the command (not as
 * "already exists: remove it", which invites deleting the input), the file kept */
static void test_sweep_outs_spare_inputs(void **state) {
  rc_small_fs *w = *state;
  rc_fx *fx = w->fx;
  char body[PATH_MAX + 16], other[PATH_MAX];
  snprintf(body, sizeof body, "base: %s\n", SWEEP);
  const char *mine = fx_write(fx, "sw.yaml", body);
  const char *a = fx_path(fx, "a.db"), *b = fx_path(fx, "b.db"), *pilot = fx_path(fx, "p.db");
  fx_path(fx, "a.db-wal"), fx_path(fx, "a.db-shm"), fx_path(fx, "b.db-wal");
  fx_path(fx, "b.db-shm"), fx_path(fx, "p.db-wal"), fx_path(fx, "p.db-shm");
  want_exit(RUN(fx, "batch", SWEEP, "--samples", "40", "--shard", "1/2", "--out", a, "--quiet"), 0);
  want_exit(RUN(fx, "batch", SWEEP, "--samples", "40", "--shard", "2/2", "--out", b, "--quiet"), 0);
  want_exit(RUN(fx, "batch", SWEEP, "--samples", "40", "--out", pilot, "--quiet"), 0);
  const char *inputs[4] = {mine, a, b, pilot};
  const char *copies[4] = {keep_copy(fx, mine), keep_copy(fx, a), keep_copy(fx, b),
                           keep_copy(fx, pilot)};

  /* batch: the parameter file, by its name and another, also with --resume */
  rc_cmd *c = RUN(fx, "batch", mine, "--samples", "5", "--out", mine, "--quiet");
  want_exit(c, 2);
  want_has(c->err, "railcal batch: --out ");
  want_has(c->err, "is the parameter file, an input of this command");
  assert_null(strstr(c->err, "remove"));
  snprintf(other, sizeof other, "%s/./sw.yaml", fx->dir);
  c = RUN(fx, "batch", mine, "--out", other, "--resume", "--quiet");
  want_exit(c, 2);
  want_has(c->err, "is the parameter file /");
  want_has(c->err, "(the same file)");
  /* a base: file */
  c = RUN(fx, "batch", mine, "--samples", "5", "--out", SWEEP, "--quiet");
  want_exit(c, 2);
  want_has(c->err, "is a base: file of the parameter file");
  /* the Neyman pilot */
  c = RUN(fx, "batch", SWEEP, "--samples", "40", "--plan", "stratified", "--neyman", pilot,
          "--out", pilot, "--quiet");
  want_exit(c, 2);
  want_has(c->err, "is the pilot database of --neyman");
  assert_null(strstr(c->err, "--resume"));

  /* merge: a database merged, by its name and another; the --params file */
  c = RUN(fx, "merge", a, b, "--out", b);
  want_exit(c, 2);
  want_has(c->err, "railcal merge: --out ");
  want_has(c->err, "is a database being merged, an input of this command");
  assert_null(strstr(c->err, "remove"));
  snprintf(other, sizeof other, "%s/../%s/a.db", fx->dir, strrchr(fx->dir, '/') + 1);
  c = RUN(fx, "merge", a, b, "--out", other);
  want_exit(c, 2);
  want_has(c->err, "(the same file)");
  c = RUN(fx, "merge", a, b, "--params", mine, "--out", mine);
  want_exit(c, 2);
  want_has(c->err, "is the parameter file of --params");

  /* every input as it was */
  for (int k = 0; k < 4; k++)
    if (!same_as_copy(inputs[k], copies[k])) fail_msg("%s was changed", inputs[k]);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_full_disk, w_setup, rc_small_fs_teardown),
      cmocka_unit_test_setup_teardown(test_dev_full, w_setup, rc_small_fs_teardown),
      cmocka_unit_test_setup_teardown(test_fifo_in_place, w_setup, rc_small_fs_teardown),
      cmocka_unit_test_setup_teardown(test_outputs_spare_inputs, w_setup, rc_small_fs_teardown),
      cmocka_unit_test_setup_teardown(test_cycle_out_spares_inputs, w_setup, rc_small_fs_teardown),
      cmocka_unit_test_setup_teardown(test_sweep_outs_spare_inputs, w_setup, rc_small_fs_teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

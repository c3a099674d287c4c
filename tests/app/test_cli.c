/* test_cli.c - the helpers every command shares (app/rc_cli.c): --set in both
 * spellings and its errors, the usage error's text and exit code 2, and
 * loading a file with overrides into a model (exit code of a bad value), the
 * output check (an input or a database is never written over). */
#include <errno.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <omp.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "app/rc_cli.h"
#include "util/rc_fixture.h"

/* stderr of fn into a string (malloc'ed), and fn's return */
static char *err_of(int (*fn)(void *), void *user, int *ret) {
  char path[] = "/tmp/rc_test_cli_XXXXXX";
  int fd = mkstemp(path);
  assert_true(fd >= 0);
  fflush(stderr);
  int saved = dup(STDERR_FILENO);
  dup2(fd, STDERR_FILENO);
  *ret = fn(user);
  fflush(stderr);
  dup2(saved, STDERR_FILENO);
  close(saved);
  lseek(fd, 0, SEEK_SET);
  char *buf = calloc(1, 4096);
  assert_non_null(buf);
  ssize_t n = read(fd, buf, 4095);
  assert_true(n >= 0);
  close(fd);
  unlink(path);
  return buf;
}

static int usage(void *user) {
  (void)user;
  return rc_cli_usage_error("sim", "--dt needs %d numbers", 2);
}

static void test_usage_error(void **state) {
  (void)state;
  int ret = 0;
  char *err = err_of(usage, NULL, &ret);
  assert_int_equal(ret, 2);
  assert_string_equal(err, "railcal sim: --dt needs 2 numbers; see `railcal sim --help`\n");
  free(err);
  /* the hint names the program as invoked; an empty or missing argv[0] is "railcal" */
  rc_cli_set_exe("build/railcal");
  assert_string_equal(rc_cli_exe_name(), "build/railcal");
  assert_string_equal(rc_cli_exe, rc_cli_exe_name()); /* the older spelling */
  err = err_of(usage, NULL, &ret);
  assert_string_equal(err, "railcal sim: --dt needs 2 numbers; see `build/railcal sim --help`\n");
  free(err);
  rc_cli_set_exe("");
  assert_string_equal(rc_cli_exe_name(), "railcal");
  rc_cli_set_exe(NULL);
  assert_string_equal(rc_cli_exe_name(), "railcal");
}

/* help: only -h and --help ask for it; it prints the synopsis, then the text */
typedef struct help_args {
  const char *a;
  bool asked;
} help_args;

static const rc_cli_opt help_opts[] = {RC_CLI_VALUE("--seed", "S"), RC_CLI_FLAG("--json")};
static const rc_cli_spec help_spec = RC_CLI_SPEC("sim", "FILE", help_opts);

static int help(void *user) {
  help_args *h = user;
  h->asked = rc_cli_help(&help_spec, "\nthe text\n", h->a);
  return 0;
}

static void test_help(void **state) {
  (void)state;
  const char *asks[] = {"-h", "--help"}, *not[] = {"-help", "--he", "help", "-hh", "--json"};
  for (int k = 0; k < 2; k++) {
    help_args h = {asks[k], false};
    char path[] = "/tmp/rc_test_cli_XXXXXX";
    int fd = mkstemp(path), ret = 0;
    assert_true(fd >= 0);
    fflush(stdout);
    int saved = dup(STDOUT_FILENO);
    dup2(fd, STDOUT_FILENO);
    ret = help(&h);
    fflush(stdout);
    dup2(saved, STDOUT_FILENO);
    close(saved);
    char buf[256] = {0};
    assert_true(pread(fd, buf, sizeof buf - 1, 0) > 0);
    close(fd);
    unlink(path);
    assert_int_equal(ret, 0);
    assert_true(h.asked && rc_cli_is_help(asks[k]));
    assert_string_equal(buf, "usage: railcal sim FILE [--seed S] [--json]\n\nthe text\n");
  }
  for (size_t k = 0; k < sizeof not / sizeof not[0]; k++) {
    help_args h = {not[k], true};
    int ret = 0;
    char *err = err_of(help, &h, &ret); /* nothing on stderr either */
    assert_false(h.asked || rc_cli_is_help(not[k]));
    assert_string_equal(err, "");
    free(err);
  }
}

typedef struct take_args {
  rc_cli_common c;
  int argc;
  char **argv;
  int i;
} take_args;

static int take(void *user) {
  take_args *a = user;
  return rc_cli_take_set("sim", &a->c, a->argc, a->argv, &a->i);
}

static void test_take_set(void **state) {
  (void)state;
  char *argv[] = {"sim", "--set", "a.b=1", "--set=c.d=2", "--json", "--set", "nothing", "--set"};
  take_args a = {.argc = 8, .argv = argv, .i = 1};
  int ret = 0;
  char *err = err_of(take, &a, &ret);
  assert_int_equal(ret, 1);
  assert_int_equal(a.i, 2); /* the value consumed */
  free(err);
  a.i = 3;
  err = err_of(take, &a, &ret);
  assert_int_equal(ret, 1);
  assert_int_equal(a.i, 3);
  free(err);
  assert_int_equal(a.c.n_sets, 2);
  assert_string_equal(a.c.sets[0], "a.b=1");
  assert_string_equal(a.c.sets[1], "c.d=2");
  /* not an override: left alone */
  a.i = 4;
  err = err_of(take, &a, &ret);
  assert_int_equal(ret, 0);
  assert_string_equal(err, "");
  free(err);
  /* no '=': an error naming the value */
  a.i = 5;
  err = err_of(take, &a, &ret);
  assert_int_equal(ret, -1);
  assert_non_null(strstr(err, "--set 'nothing' has no '='"));
  free(err);
  /* no value at the end */
  a.i = 7;
  err = err_of(take, &a, &ret);
  assert_int_equal(ret, -1);
  assert_non_null(strstr(err, "--set needs key.path=value"));
  free(err);
  assert_int_equal(a.c.n_sets, 2);
}

typedef struct load_args {
  rc_cli_common c;
  rc_param_set set;
  rc_model m;
} load_args;

static int load(void *user) {
  load_args *a = user;
  return rc_cli_load(&a->c, &a->set, &a->m);
}

static void test_load(void **state) {
  (void)state;
  load_args *a = calloc(1, sizeof *a);
  assert_non_null(a);
  a->c.file = RC_THESIS;
  a->c.sets[a->c.n_sets++] = "controller.index.Kp=123";
  int ret = -1;
  char *err = err_of(load, a, &ret);
  assert_int_equal(ret, 0);
  assert_string_equal(err, "");
  free(err);
  assert_true(a->set.p.index_Kp == 123.0);
  /* a value out of its range: exit code 2 and the loader's message */
  a->c.sets[0] = "solver.dt=-1";
  err = err_of(load, a, &ret);
  assert_int_equal(ret, 2);
  assert_true(strncmp(err, "railcal: ", 9) == 0);
  assert_non_null(strstr(err, "dt"));
  free(err);
  /* a malformed spread: section is refused (as batch and params check do), with
   * file:line:key; a valid --set spread.* is taken */
  char path[] = "/tmp/rc_test_cli_spread_XXXXXX";
  int fd = mkstemp(path);
  assert_true(fd >= 0);
  const char text[] = "base: " RC_THESIS "\nspread:\n  clutch_drag.mu_cd: banana\n";
  assert_int_equal(write(fd, text, sizeof text - 1), (ssize_t)(sizeof text - 1));
  close(fd);
  a->c.file = path;
  a->c.n_sets = 0;
  err = err_of(load, a, &ret);
  assert_int_equal(ret, 2);
  assert_non_null(strstr(err, ":3: spread.clutch_drag.mu_cd: \"banana\" is not a distribution"));
  free(err);
  unlink(path);
  a->c.file = RC_THESIS;
  a->c.sets[a->c.n_sets++] = "spread.clutch_drag.mu_cd=±10%";
  err = err_of(load, a, &ret);
  assert_int_equal(ret, 0);
  free(err);
  a->c.sets[0] = "spread.clutch_drag.mu_cd=banana";
  err = err_of(load, a, &ret);
  assert_int_equal(ret, 2);
  assert_non_null(strstr(err, "spread.clutch_drag.mu_cd"));
  free(err);
  free(a);
}

/* --threads of one command: its text and what came back */
typedef struct {
  const char *text;
  int threads;
} threads_case;

static int parse_threads(void *user) {
  threads_case *c = user;
  return rc_cli_parse_threads("rare", c->text, &c->threads);
}

/* --threads: 1 .. 4x the CPUs (at most 1024) taken; above, exit 2 naming
 * --threads, the bound and why; 0, text and a missing value refused too */
static void test_parse_threads(void **state) {
  (void)state;
  const int cpus = omp_get_num_procs();
  const int bound = 4 * cpus < RC_CLI_THREADS_MAX ? 4 * cpus : RC_CLI_THREADS_MAX;
  assert_int_equal(rc_cli_threads_bound(), bound);
  char text[32], want[160];
  int ret;
  snprintf(text, sizeof text, "%d", bound);
  threads_case c = {text, -1};
  char *err = err_of(parse_threads, &c, &ret);
  assert_int_equal(ret, 0);
  assert_int_equal(c.threads, bound);
  assert_string_equal(err, "");
  free(err);
  c = (threads_case){"1", -1};
  free(err_of(parse_threads, &c, &ret));
  assert_int_equal(ret, 0);
  assert_int_equal(c.threads, 1);
  /* one above the bound, and 1000 on a machine of fewer than 250 CPUs */
  const char *over[] = {text, "1000", "1025", "99999999999"};
  snprintf(text, sizeof text, "%d", bound + 1);
  for (size_t k = 0; k < sizeof over / sizeof *over; k++) {
    if (k == 1 && bound >= 1000) continue;
    c = (threads_case){over[k], -1};
    err = err_of(parse_threads, &c, &ret);
    assert_int_equal(ret, 2);
    assert_int_equal(c.threads, -1);
    snprintf(want, sizeof want, "railcal rare: --threads %s is more than %d, 4x the %d CPUs",
             over[k], bound, cpus);
    assert_non_null(strstr(err, want));
    free(err);
  }
  const char *bad[] = {"0", "-3", "two", "", NULL};
  for (size_t k = 0; k < sizeof bad / sizeof *bad; k++) {
    c = (threads_case){bad[k], -1};
    err = err_of(parse_threads, &c, &ret);
    assert_int_equal(ret, 2);
    assert_int_equal(c.threads, -1);
    snprintf(want, sizeof want, "--threads needs a whole number from 1 to %d", bound);
    assert_non_null(strstr(err, want));
    free(err);
  }
}

/* a Sobol plan's N, from --samples or the file's key */
typedef struct {
  rc_plan plan;
  uint64_t n;
  const char *file;
} sobol_case;

static int sobol_check(void *user) {
  const sobol_case *c = user;
  return rc_cli_sobol_samples_check("batch", c->plan, c->n, c->file);
}

/* 2^30 - 1 is the largest N over Sobol points; 2^30 is refused naming --samples
 * or sampling.samples of the file, and the largest value; other plans pass */
static void test_sobol_samples(void **state) {
  (void)state;
  const uint64_t max = (UINT64_C(1) << 30) - 1;
  int ret;
  sobol_case ok[] = {{RC_PLAN_SOBOL, max, NULL},       {RC_PLAN_SALTELLI, max, "f.yaml"},
                     {RC_PLAN_MC, max + 1, NULL},      {RC_PLAN_LHS, UINT64_MAX, NULL},
                     {RC_PLAN_SALTELLI_MC, max + 1, NULL}};
  for (size_t k = 0; k < sizeof ok / sizeof *ok; k++) {
    char *err = err_of(sobol_check, &ok[k], &ret);
    assert_int_equal(ret, 0);
    assert_string_equal(err, "");
    free(err);
  }
  sobol_case c = {RC_PLAN_SOBOL, max + 1, NULL};
  char *err = err_of(sobol_check, &c, &ret);
  assert_int_equal(ret, 2);
  assert_non_null(strstr(err, "railcal batch: --samples 1073741824 with plan sobol: at most "
                              "1073741823 (2^30 - 1"));
  free(err);
  c = (sobol_case){RC_PLAN_SALTELLI, UINT64_C(5000000000), "sweep.yaml"};
  err = err_of(sobol_check, &c, &ret);
  assert_int_equal(ret, 2);
  assert_non_null(strstr(err, "sampling.samples 5000000000 of sweep.yaml with plan saltelli"));
  assert_non_null(strstr(err, "at most 1073741823"));
  free(err);
}

/* the shared number parsers: bounds inclusive, signs, trailing text, overflow and
 * non-finite values refused with *out untouched */
static void test_parse_numbers(void **state) {
  (void)state;
  uint64_t u = 7;
  assert_true(rc_cli_parse_u64("0", 0, 10, &u) && u == 0);
  assert_true(rc_cli_parse_u64("10", 0, 10, &u) && u == 10);
  assert_true(rc_cli_parse_u64("18446744073709551615", 0, UINT64_MAX, &u) &&
              u == UINT64_MAX);
  u = 7;
  const char *bad_u[] = {"", "-1", "+1", " 1", "1x", "11", "18446744073709551616", "1.0"};
  for (size_t k = 0; k < sizeof bad_u / sizeof *bad_u; k++) {
    assert_false(rc_cli_parse_u64(bad_u[k], 0, 10, &u));
    assert_int_equal(u, 7);
  }
  assert_false(rc_cli_parse_u64("0", 1, 10, &u));
  assert_false(rc_cli_parse_u64(NULL, 0, 10, &u));
  double d = 3.5;
  assert_true(rc_cli_parse_double("2.5e-1", 0, 1, &d) && d == 0.25);
  assert_true(rc_cli_parse_double("-1", -1, 1, &d) && d == -1.0);
  d = 3.5;
  const char *bad_d[] = {"", "x", "1e999", "nan", "inf", "0.5s", "1.0001"};
  for (size_t k = 0; k < sizeof bad_d / sizeof *bad_d; k++) {
    assert_false(rc_cli_parse_double(bad_d[k], -1, 1, &d));
    assert_true(d == 3.5);
  }
}

/* the stop flag: a caught SIGTERM sets it and gives exit code 143, SIGINT 130; a
 * new catch clears it (a second signal 0.5 s later would end the process:
 * test_stop_repeat) */
static void test_stop_signal(void **state) {
  (void)state;
  volatile sig_atomic_t *stop = rc_cli_stop_catch();
  assert_int_equal(*stop, 0);
  raise(SIGTERM);
  assert_int_equal(*stop, SIGTERM);
  assert_int_equal(rc_cli_stop_code(), 143);
  rc_cli_stop_catch();
  raise(SIGINT);
  assert_int_equal(*stop, SIGINT);
  assert_int_equal(rc_cli_stop_code(), 130);
  rc_cli_stop_release();
}

/* a child process's end: its exit code, or 128 + the signal that ended it */
static int child_end(pid_t pid) {
  int ws = 0;
  while (waitpid(pid, &ws, 0) < 0) assert_int_equal(errno, EINTR);
  return WIFEXITED(ws) ? WEXITSTATUS(ws) : 128 + (WIFSIGNALED(ws) ? WTERMSIG(ws) : 0);
}

/* a repeat of the stop at once is the same stop (timeout(1) signals the process
 * and then its process group: railcal gets SIGINT twice), with the first signal
 * kept; a second one 0.6 s later ends the process by that signal. In children:
 * the end would be the test's */
static void test_stop_repeat(void **state) {
  (void)state;
  fflush(NULL);
  pid_t pid = fork();
  assert_true(pid >= 0);
  if (pid == 0) {
    volatile sig_atomic_t *stop = rc_cli_stop_catch();
    raise(SIGINT);
    raise(SIGINT);
    raise(SIGTERM);
    _exit(*stop == SIGINT && rc_cli_stop_code() == 130 ? 7 : 8);
  }
  assert_int_equal(child_end(pid), 7);
  pid = fork();
  assert_true(pid >= 0);
  if (pid == 0) {
    rc_cli_stop_catch();
    raise(SIGTERM);
    struct timespec ts = {0, 600 * 1000000L};
    while (nanosleep(&ts, &ts) != 0) {
    }
    raise(SIGTERM);
    _exit(9);
  }
  assert_int_equal(child_end(pid), 128 + SIGTERM);
}

/* a file of n bytes of text in a new temporary file; its path into path */
static void write_bytes(char *path, const char *text, size_t n) {
  int fd = mkstemp(path);
  assert_true(fd >= 0);
  assert_int_equal(write(fd, text, n), (ssize_t)n);
  close(fd);
}

/* the one output check: the same file under another name or a hard link is an
 * input; a database is its 16 header bytes, not its name; another file passes */
static void test_output_refused(void **state) {
  (void)state;
  char db[] = "/tmp/rc_test_out_XXXXXX", near[] = "/tmp/rc_test_out_XXXXXX",
       txt[] = "/tmp/rc_test_out_XXXXXX", link_path[64], other[64], why[8192];
  write_bytes(db, "SQLite format 3\0\x10\x00", 18);
  write_bytes(near, "SQLite format 3", 15); /* no NUL: 15 bytes, not a database */
  write_bytes(txt, "a,b\n", 4);
  snprintf(link_path, sizeof link_path, "%s.link", txt);
  assert_int_equal(link(txt, link_path), 0);
  snprintf(other, sizeof other, "/tmp/./%s", txt + 5);
  assert_true(rc_cli_is_sqlite(db));
  assert_false(rc_cli_is_sqlite(near));
  assert_false(rc_cli_is_sqlite(txt));
  assert_false(rc_cli_is_sqlite("/nonexistent/x.db"));
  assert_true(rc_cli_same_file(txt, link_path));
  assert_true(rc_cli_same_file(txt, other));
  assert_false(rc_cli_same_file(txt, near));
  assert_false(rc_cli_same_file(txt, "/nonexistent/x"));
  const rc_cli_input in[] = {{"/nonexistent/y", "a missing input"}, {txt, "the input"}};
  /* an input, by a hard link: named, with the input's own name */
  assert_true(rc_cli_output_refused("--out", link_path, in, 2, false, why, sizeof why));
  assert_non_null(strstr(why, "--out "));
  assert_non_null(strstr(why, link_path));
  assert_non_null(strstr(why, "is the input"));
  assert_non_null(strstr(why, "(the same file)"));
  /* a database only with refuse_db; another file or a new one passes */
  assert_true(rc_cli_output_refused("--trace", db, in, 2, true, why, sizeof why));
  assert_non_null(strstr(why, "is an existing SQLite database"));
  assert_false(rc_cli_output_refused("--out", db, in, 2, false, why, sizeof why));
  assert_false(rc_cli_output_refused("--out", near, in, 2, true, why, sizeof why));
  assert_false(rc_cli_output_refused("--out", "/nonexistent/z", in, 2, true, why, sizeof why));
  unlink(link_path);
  unlink(txt);
  unlink(near);
  unlink(db);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_usage_error),
      cmocka_unit_test(test_help),
      cmocka_unit_test(test_take_set),
      cmocka_unit_test(test_load),
      cmocka_unit_test(test_parse_numbers),
      cmocka_unit_test(test_parse_threads),
      cmocka_unit_test(test_sobol_samples),
      cmocka_unit_test(test_stop_signal),
      cmocka_unit_test(test_stop_repeat),
      cmocka_unit_test(test_output_refused),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

/* rc_cli_fixture.h - run the built railcal executable in tests: a temporary
 * directory, commands with captured stdout/stderr and exit status, JSON parsing
 * and assertions that report the command line and its output. */
#ifndef RC_CLI_FIXTURE_H
#define RC_CLI_FIXTURE_H

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <signal.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "util/rc_json_reader.h"
#include "util/rc_test.h"
#include "util/rc_tmpdir.h"

#ifndef RC_SOURCE_DIR
#define RC_SOURCE_DIR "."
#endif
#ifndef RC_RAILCAL_EXE
#define RC_RAILCAL_EXE "railcal"
#endif

/* ---- the fixture: a temporary directory, commands run, JSON parsed ---- */

#define FX_MAX_CMDS 128
#define FX_MAX_JSON 48
#define FX_MAX_FILES 48
#define FX_MAX_ARGS 32

/* one finished command */
typedef struct rc_cmd {
  char line[2048]; /* the command line, for failure messages */
  int status;      /* exit status, or 128 + signal when killed */
  char *out;       /* captured stdout */
  char *err;       /* captured stderr */
} rc_cmd;

typedef struct rc_fx {
  char dir[64];                       /* mkdtemp directory */
  char thesis[PATH_MAX];              /* absolute path of params/thesis.yaml */
  rc_cmd cmds[FX_MAX_CMDS];
  int n_cmds;
  rc_jvalue json[FX_MAX_JSON];
  int n_json;
  char files[FX_MAX_FILES][PATH_MAX]; /* paths inside dir (teardown removes all of dir) */
  int n_files;
} rc_fx;

static inline int fx_setup(void **state) {
  rc_fx *fx = calloc(1, sizeof *fx);
  if (!fx) return -1;
  snprintf(fx->dir, sizeof fx->dir, "/tmp/rc_app_XXXXXX");
  /* RC_SOURCE_DIR is CMake's absolute source dir; make it absolute anyway */
  char cwd[PATH_MAX / 2] = "";
  if (RC_SOURCE_DIR[0] != '/' && !getcwd(cwd, sizeof cwd)) cwd[0] = '\0';
  snprintf(fx->thesis, sizeof fx->thesis, "%s%s%s/params/thesis.yaml", cwd, cwd[0] ? "/" : "",
           RC_SOURCE_DIR);
  if (!mkdtemp(fx->dir) || access(fx->thesis, R_OK) != 0) {
    free(fx);
    return -1;
  }
  *state = fx;
  return 0;
}

static inline int fx_teardown(void **state) {
  rc_fx *fx = *state;
  for (int i = 0; i < fx->n_cmds; i++) {
    free(fx->cmds[i].out);
    free(fx->cmds[i].err);
  }
  for (int i = 0; i < fx->n_json; i++) rc_json_free(&fx->json[i]);
  /* the whole directory: besides the registered files, what the commands named
   * themselves (report directories, -wal/-shm, X_history.csv); a test whose
   * directory cannot be removed fails */
  int rc = rc_rm_tree(fx->dir);
  free(fx);
  return rc;
}

/* the whole contents of a file (malloc'd), NULL when it cannot be read */
static inline char *read_text(const char *path) {
  FILE *f = fopen(path, "rb");
  if (!f) return NULL;
  size_t cap = 4096, n = 0;
  char *buf = malloc(cap);
  while (buf) {
    n += fread(buf + n, 1, cap - 1 - n, f);
    if (n < cap - 1) break;
    char *bigger = realloc(buf, cap *= 2);
    if (!bigger) free(buf);
    buf = bigger;
  }
  bool bad = ferror(f);
  fclose(f);
  if (!buf || bad) {
    free(buf);
    return NULL;
  }
  buf[n] = '\0';
  return buf;
}

/* a path name inside the fixture directory (removed with it in teardown) */
static inline const char *fx_path(rc_fx *fx, const char *name) {
  assert_true(fx->n_files < FX_MAX_FILES);
  char *path = fx->files[fx->n_files++];
  char dir[sizeof fx->dir]; /* a copy: gcc cannot tell path from fx->dir apart */
  memcpy(dir, fx->dir, sizeof dir);
  snprintf(path, PATH_MAX, "%s/%s", dir, name);
  return path;
}

/* write text to a new file name in the fixture directory; returns its path */
static inline const char *fx_write(rc_fx *fx, const char *name, const char *text) {
  const char *path = fx_path(fx, name);
  FILE *f = fopen(path, "wb");
  assert_non_null(f);
  assert_int_equal(fputs(text, f) >= 0, 1);
  assert_int_equal(fclose(f), 0);
  return path;
}

/* a parameter file "base: <absolute thesis.yaml>" followed by body */
static inline const char *fx_write_thesis(rc_fx *fx, const char *name, const char *body) {
  char text[8192];
  int w = snprintf(text, sizeof text, "base: %s\n%s", fx->thesis, body);
  assert_true(w > 0 && (size_t)w < sizeof text);
  return fx_write(fx, name, text);
}

/* a condition polled while a command runs */
typedef bool (*fx_ready_fn)(void *arg);

/* run railcal with args (NULL-terminated), capture everything, wait for it;
 * with ready set, poll it every 20 ms (for up to 120 s) while the command runs
 * and send it signal sig once it holds */
static inline rc_cmd *fx_run_signal(rc_fx *fx, const char *const *args, fx_ready_fn ready,
                                    void *ready_arg, int sig) {
  assert_true(fx->n_cmds < FX_MAX_CMDS);
  rc_cmd *c = &fx->cmds[fx->n_cmds++];
  const char *argv[FX_MAX_ARGS + 2] = {RC_RAILCAL_EXE};
  size_t used = (size_t)snprintf(c->line, sizeof c->line, "railcal");
  int argc = 1;
  for (; args[argc - 1]; argc++) {
    assert_true(argc <= FX_MAX_ARGS);
    argv[argc] = args[argc - 1];
    if (used < sizeof c->line)
      used += (size_t)snprintf(c->line + used, sizeof c->line - used, " '%s'", argv[argc]);
  }
  argv[argc] = NULL;

  char out_path[PATH_MAX], err_path[PATH_MAX];
  snprintf(out_path, sizeof out_path, "%s/stdout_XXXXXX", fx->dir);
  snprintf(err_path, sizeof err_path, "%s/stderr_XXXXXX", fx->dir);
  int out_fd = mkstemp(out_path);
  assert_true(out_fd >= 0);
  int err_fd = mkstemp(err_path);
  assert_true(err_fd >= 0);

  fflush(NULL);
  pid_t pid = fork();
  assert_true(pid >= 0);
  if (pid == 0) {
    int null_fd = open("/dev/null", O_RDONLY);
    if (null_fd < 0 || dup2(null_fd, 0) < 0 || dup2(out_fd, 1) < 0 || dup2(err_fd, 2) < 0 ||
        chdir(RC_SOURCE_DIR) != 0)
      _exit(126);
    execv(RC_RAILCAL_EXE, (char *const *)argv);
    _exit(127);
  }
  close(out_fd);
  close(err_fd);
  int ws = 0;
  if (ready) {
    bool exited = false;
    for (int tick = 0; tick < 6000 && !exited; tick++) {
      if (ready(ready_arg)) break;
      struct timespec ts = {0, 20 * 1000000L};
      while (nanosleep(&ts, &ts) != 0 && errno == EINTR) {
      }
      exited = waitpid(pid, &ws, WNOHANG) == pid;
    }
    if (exited) {
      c->status = WIFEXITED(ws) ? WEXITSTATUS(ws) : 128 + (WIFSIGNALED(ws) ? WTERMSIG(ws) : 0);
      goto collect;
    }
    kill(pid, sig);
  }
  while (waitpid(pid, &ws, 0) < 0) assert_int_equal(errno, EINTR);
  c->status = WIFEXITED(ws) ? WEXITSTATUS(ws) : 128 + (WIFSIGNALED(ws) ? WTERMSIG(ws) : 0);
collect:
  c->out = read_text(out_path);
  c->err = read_text(err_path);
  unlink(out_path);
  unlink(err_path);
  assert_non_null(c->out);
  assert_non_null(c->err);
  return c;
}

static inline rc_cmd *fx_run(rc_fx *fx, const char *const *args) {
  return fx_run_signal(fx, args, NULL, NULL, 0);
}

/* the command run with RAILCAL_TEST_SIGNAL=sig@job: its sweep raises sig on itself
 * as it claims job (the first of a batch), a stop or kill at a known point */
static inline rc_cmd *fx_run_raise(rc_fx *fx, const char *const *args, int sig, long job) {
  char v[48];
  snprintf(v, sizeof v, "%d@%ld", sig, job);
  assert_int_equal(setenv("RAILCAL_TEST_SIGNAL", v, 1), 0);
  rc_cmd *c = fx_run(fx, args);
  unsetenv("RAILCAL_TEST_SIGNAL");
  return c;
}

/* the names in a directory, sorted, one per line ("" when empty; NULL when it
 * cannot be read): a check that a command left no file behind */
static inline int fx_name_cmp(const void *a, const void *b) {
  return strcmp(*(const char *const *)a, *(const char *const *)b);
}
static inline char *fx_listing(const char *dir) {
  DIR *d = opendir(dir);
  if (!d) return NULL;
  char *names[256];
  int n = 0;
  for (struct dirent *e; (e = readdir(d)) && n < 256;)
    if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) names[n++] = strdup(e->d_name);
  closedir(d);
  qsort(names, (size_t)n, sizeof names[0], fx_name_cmp);
  size_t len = 1;
  for (int i = 0; i < n; i++) len += strlen(names[i]) + 1;
  char *text = malloc(len);
  assert_non_null(text);
  text[0] = '\0';
  for (int i = 0; i < n; i++) {
    strcat(strcat(text, names[i]), "\n");
    free(names[i]);
  }
  return text;
}

/* RUN(fx, "sim", file, "--json") */
#define RUN(fx, ...) fx_run((fx), (const char *const[]){__VA_ARGS__, NULL})

/* ---- assertions that report the command and its output ---- */

static inline void want_exit_at(const rc_cmd *c, int code, const char *file, int line) {
  if (c->status != code) {
    print_error("%s\n  exited %d, expected %d\n--- stdout:\n%.1500s\n--- stderr:\n%.1500s\n---\n",
                c->line, c->status, code, c->out, c->err);
    _fail(file, line);
  }
}
#define want_exit(c, code) want_exit_at((c), (code), __FILE__, __LINE__)

static inline void want_has_at(const char *what, const char *text, const char *needle,
                        const char *file, int line) {
  if (!strstr(text, needle)) {
    print_error("%s does not contain \"%s\":\n%.3000s\n", what, needle, text);
    _fail(file, line);
  }
}
#define want_has(text, needle) want_has_at(#text, (text), (needle), __FILE__, __LINE__)

static inline void want_empty_at(const char *what, const char *text, const char *file, int line) {
  if (text[0]) {
    print_error("%s is not empty:\n%s\n", what, text);
    _fail(file, line);
  }
}
#define want_empty(text) want_empty_at(#text, (text), __FILE__, __LINE__)

static inline void want_same_at(const char *a, const char *b, const char *what, const char *file,
                         int line) {
  if (strcmp(a, b) != 0) {
    size_t i = 0;
    while (a[i] && a[i] == b[i]) i++;
    print_error("%s: texts differ at byte %zu:\n  \"%.80s\"\nvs\n  \"%.80s\"\n", what, i, a + i,
                b + i);
    _fail(file, line);
  }
}
#define want_same(a, b, what) want_same_at((a), (b), (what), __FILE__, __LINE__)

/* text names "<path>:<line>" followed by a non-digit */
static inline bool has_location(const char *text, const char *path, int line) {
  char loc[PATH_MAX + 32];
  snprintf(loc, sizeof loc, "%s:%d", path, line);
  for (const char *at = strstr(text, loc); at; at = strstr(at + 1, loc))
    if (at[strlen(loc)] < '0' || at[strlen(loc)] > '9') return true;
  return false;
}

/* 1-based number of the first line of text that contains needle, 0 if none */
static inline int line_of(const char *text, const char *needle) {
  int line = 1;
  const char *hit = strstr(text, needle);
  if (!hit) return 0;
  for (const char *p = text; p < hit; p++) line += *p == '\n';
  return line;
}

/* ---- JSON results ---- */

/* parse text as one JSON object (owned by the fixture) */
static inline const rc_jvalue *fx_json_at(rc_fx *fx, const char *text, const char *file, int line) {
  assert_true(fx->n_json < FX_MAX_JSON);
  rc_jvalue *v = &fx->json[fx->n_json];
  char err[256];
  if (rc_json_parse(text, v, err, sizeof err) != 0) {
    print_error("not valid JSON (%s):\n%s\n", err, text);
    _fail(file, line);
  }
  fx->n_json++;
  if (v->type != RC_J_OBJECT) {
    print_error("JSON is not an object:\n%s\n", text);
    _fail(file, line);
  }
  return v;
}
#define fx_json(fx, text) fx_json_at((fx), (text), __FILE__, __LINE__)

/* `railcal sim ... --json` must exit 0 with nothing on stderr; returns the run */
#define SIM_JSON(fx, ...) sim_json_at((fx), (const char *const[]){__VA_ARGS__, NULL}, \
                                      __FILE__, __LINE__)
static inline rc_cmd *sim_json_at(rc_fx *fx, const char *const *args, const char *file, int line) {
  rc_cmd *c = fx_run(fx, args);
  want_exit_at(c, 0, file, line);
  want_empty_at("stderr", c->err, file, line);
  fx_json_at(fx, c->out, file, line);
  return c;
}

/* member key of object o: must be present and a number */
static inline double jnum_at(const rc_jvalue *o, const char *key, const char *file, int line) {
  const rc_jvalue *v = rc_json_member(o, key);
  if (!v || v->type != RC_J_NUMBER) {
    print_error("JSON key \"%s\" is %s, expected a number\n", key,
                !v ? "missing" : v->type == RC_J_NULL ? "null" : "not a number");
    _fail(file, line);
  }
  return v->number;
}
#define jnum(o, key) jnum_at((o), (key), __FILE__, __LINE__)

/* member key of object o: must be present and null */
#define want_jnull(o, key)                                                 \
  do {                                                                     \
    const rc_jvalue *v_ = rc_json_member((o), (key));                      \
    if (!v_ || v_->type != RC_J_NULL) {                                    \
      print_error("JSON key \"%s\" is %s, expected null\n", (key),         \
                  !v_ ? "missing" : "not null");                           \
      fail();                                                              \
    }                                                                      \
  } while (0)

/* member key of object o: must be present and a string */
static inline const char *jstr(const rc_jvalue *o, const char *key) {
  const rc_jvalue *v = rc_json_member(o, key);
  assert_non_null(v);
  assert_int_equal(v->type, RC_J_STRING);
  return v->string;
}

/* ---- text helpers ---- */

/* the line of text that starts with prefix (after no other text), or NULL */
static inline const char *line_starting(const char *text, const char *prefix) {
  size_t n = strlen(prefix);
  for (const char *at = text; at && *at; at = strchr(at, '\n'), at = at ? at + 1 : NULL)
    if (strncmp(at, prefix, n) == 0) return at;
  return NULL;
}

/* the number after "prefix" on the line that starts with it */
static inline double value_after(const char *text, const char *prefix) {
  const char *at = line_starting(text, prefix);
  if (!at) {
    print_error("no line starts with \"%s\" in:\n%s\n", prefix, text);
    fail();
  }
  char *end;
  double v = strtod(at + strlen(prefix), &end);
  assert_true(end != at + strlen(prefix));
  return v;
}

/* the summary line "  name   value unit  note": value and unit */
static inline double summary_value(const char *out, const char *name, char *unit, size_t unit_size) {
  char prefix[64];
  snprintf(prefix, sizeof prefix, "  %s ", name);
  const char *at = line_starting(out, prefix);
  if (!at) {
    print_error("the summary has no line for %s:\n%s\n", name, out);
    fail();
  }
  char got_name[64], value[64], got_unit[32];
  assert_int_equal(sscanf(at, "%63s %63s %31s", got_name, value, got_unit), 3);
  assert_string_equal(got_name, name);
  snprintf(unit, unit_size, "%s", got_unit);
  if (strcmp(value, "-") == 0) return NAN;
  char *end;
  double v = strtod(value, &end);
  assert_true(*end == '\0');
  return v;
}


/* split a printed command (words, '...' quoting) in place into argv; the
 * number of words (at most max kept) */
static inline int fx_split_command(char *cmd, const char **argv, int max) {
  int n = 0;
  char *p = cmd, *w = cmd;
  while (*p) {
    while (*p == ' ' || *p == '\n') p++;
    if (!*p) break;
    char *start = w;
    while (*p && *p != ' ' && *p != '\n') {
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

#endif

/* rc_test_files.h - temporary parameter files for the params tests.
 *
 * A fixture holds a fresh directory from mkdtemp, the files written into it
 * (removed again in teardown) and a heap-allocated rc_param_set to load into. */
#ifndef RC_TEST_FILES_H
#define RC_TEST_FILES_H

#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "params/rc_params.h"
#include "util/rc_test.h"

#ifndef RC_SOURCE_DIR
#define RC_SOURCE_DIR "."
#endif

#define RC_TMP_FILES 48

/* a list of --set overrides and its length, for rc_params_load */
#define RC_OVERRIDES(...)               \
  ((const char *const[]){__VA_ARGS__}), \
      (int)(sizeof((const char *const[]){__VA_ARGS__}) / sizeof(const char *))

typedef struct rc_tmp {
  char dir[64];                       /* the temporary directory */
  char paths[RC_TMP_FILES][PATH_MAX]; /* files and subdirectories, in creation order */
  bool is_dir[RC_TMP_FILES];
  int n;
  char thesis[PATH_MAX]; /* absolute path of params/thesis.yaml */
  char *thesis_text;     /* its contents */
  rc_param_set *set;     /* where rc_tmp_load loads */
  rc_diag diag;
} rc_tmp;

/* the contents of a file (malloc'd), NULL when it cannot be read */
static inline char *rc_read_text(const char *path) {
  FILE *f = fopen(path, "rb");
  char *text = NULL;
  long n = 0;
  if (!f) return NULL;
  if (fseek(f, 0, SEEK_END) == 0 && (n = ftell(f)) >= 0 && fseek(f, 0, SEEK_SET) == 0) {
    text = malloc((size_t)n + 1);
    if (text && fread(text, 1, (size_t)n, f) != (size_t)n) {
      free(text);
      text = NULL;
    }
    if (text) text[n] = '\0';
  }
  fclose(f);
  return text;
}

static inline int rc_tmp_setup(void **state) {
  rc_tmp *t = calloc(1, sizeof *t);
  if (!t) return -1;
  snprintf(t->dir, sizeof t->dir, "/tmp/rc_params_XXXXXX");
  t->set = calloc(1, sizeof *t->set);
  /* an absolute path, so that files in the temporary directory can name it as base */
  char cwd[PATH_MAX / 2] = "";
  if (RC_SOURCE_DIR[0] != '/' && !getcwd(cwd, sizeof cwd)) cwd[0] = '\0';
  snprintf(t->thesis, sizeof t->thesis, "%s%s%s/params/thesis.yaml", cwd, cwd[0] ? "/" : "",
           RC_SOURCE_DIR);
  if (!t->set || !mkdtemp(t->dir) || !(t->thesis_text = rc_read_text(t->thesis))) {
    free(t->set);
    free(t);
    return -1;
  }
  *state = t;
  return 0;
}

static inline int rc_tmp_teardown(void **state) {
  rc_tmp *t = *state;
  for (int i = t->n - 1; i >= 0; i--) {
    if (t->is_dir[i])
      rmdir(t->paths[i]);
    else
      unlink(t->paths[i]);
  }
  rmdir(t->dir);
  free(t->thesis_text);
  free(t->set);
  free(t);
  return 0;
}

/* write text to name (may hold one subdirectory: "sub/x.yaml"); returns the path */
static inline const char *rc_tmp_write(rc_tmp *t, const char *name, const char *text) {
  const char *slash = strchr(name, '/');
  assert_true(t->n + 2 <= RC_TMP_FILES);
  if (slash) {
    char sub[PATH_MAX];
    snprintf(sub, sizeof sub, "%s/%.*s", t->dir, (int)(slash - name), name);
    if (mkdir(sub, 0700) == 0) {
      memcpy(t->paths[t->n], sub, sizeof sub);
      t->is_dir[t->n++] = true;
    }
  }
  char full[PATH_MAX];
  char *path = t->paths[t->n];
  snprintf(full, sizeof full, "%s/%s", t->dir, name);
  memcpy(path, full, sizeof full);
  t->is_dir[t->n++] = false;
  FILE *f = fopen(path, "wb");
  assert_non_null(f);
  fputs(text, f);
  assert_int_equal(fclose(f), 0);
  return path;
}

/* write name and load it into t->set with the overrides */
static inline rc_status rc_tmp_load(rc_tmp *t, const char *name, const char *text,
                                    const char *const *overrides, int n_overrides) {
  const char *path = rc_tmp_write(t, name, text);
  return rc_params_load(path, overrides, n_overrides, t->set, &t->diag);
}

/* a file based on thesis.yaml with more text after the base line */
static inline rc_status rc_tmp_load_thesis(rc_tmp *t, const char *name, const char *more,
                                           const char *const *overrides, int n_overrides) {
  char text[8192];
  snprintf(text, sizeof text, "base: %s\n%s", t->thesis, more);
  return rc_tmp_load(t, name, text, overrides, n_overrides);
}

/* a copy of text (malloc'd) with the first line that starts with prefix replaced
 * by line (a whole line with its newline), or removed when line is NULL */
static inline char *rc_replace_line(const char *text, const char *prefix, const char *line) {
  size_t plen = strlen(prefix), llen = line ? strlen(line) : 0;
  const char *at = text;
  while (at && strncmp(at, prefix, plen) != 0) {
    at = strchr(at, '\n');
    if (at) at++;
  }
  assert_non_null(at);
  const char *end = strchr(at, '\n');
  end = end ? end + 1 : at + strlen(at);
  char *out = malloc(strlen(text) + llen + 1);
  assert_non_null(out);
  memcpy(out, text, (size_t)(at - text));
  memcpy(out + (at - text), line ? line : "", llen);
  strcpy(out + (at - text) + llen, end);
  return out;
}

/* 1-based line of the first line of text that starts with prefix, 0 if none */
static inline int rc_line_of(const char *text, const char *prefix) {
  int line = 1;
  for (const char *at = text; at; line++) {
    if (strncmp(at, prefix, strlen(prefix)) == 0) return line;
    at = strchr(at, '\n');
    if (at) at++;
  }
  return 0;
}

/* the message contains needle */
#define assert_has(msg, needle)                                           \
  do {                                                                    \
    const char *m_ = (msg), *n_ = (needle);                               \
    if (!strstr(m_, n_)) {                                                \
      print_error("message \"%s\"\n  does not contain \"%s\"\n", m_, n_); \
      fail();                                                             \
    }                                                                     \
  } while (0)

/* the message starts with prefix */
#define assert_starts(msg, prefix)                                           \
  do {                                                                       \
    const char *m_ = (msg), *p_ = (prefix);                                  \
    if (strncmp(m_, p_, strlen(p_)) != 0) {                                  \
      print_error("message \"%s\"\n  does not start with \"%s\"\n", m_, p_); \
      fail();                                                                \
    }                                                                        \
  } while (0)

/* "<path>:<line>: <key>: " of a file in the fixture */
static inline const char *rc_where(rc_tmp *t, const char *name, int line, const char *key,
                                   char *buf, size_t size) {
  snprintf(buf, size, "%s/%s:%d: %s: ", t->dir, name, line, key);
  return buf;
}

/* load a file and expect status, with the file, line and key in the message */
static inline void load_fails(rc_tmp *t, const char *text, rc_status want, int line, const char *key,
                              const char *needle) {
  char where[PATH_MAX + 300];
  rc_status st = rc_tmp_load(t, "bad.yaml", text, NULL, 0);
  if (st != want) print_error("status %d (%s), wanted %d\n", st, t->diag.msg, want);
  assert_int_equal(st, want);
  assert_starts(t->diag.msg, rc_where(t, "bad.yaml", line, key, where, sizeof where));
  assert_has(t->diag.msg, needle);
}

/* as load_fails, for a file based on thesis.yaml (the base line is line 1) */
static inline void thesis_fails(rc_tmp *t, const char *more, rc_status want, int line, const char *key,
                                const char *needle) {
  char text[8192];
  snprintf(text, sizeof text, "base: %s\n%s", t->thesis, more);
  load_fails(t, text, want, line, key, needle);
}

#endif

/* rc_tune_fixture.h - the fixture of the tune: section tests: a temporary
 * directory, files written into it (once registered for teardown), the section
 * read from a file based on thesis.yaml, and errors checked at FILE:LINE: tune.KEY. */
#ifndef RC_TUNE_FIXTURE_H
#define RC_TUNE_FIXTURE_H

#include <string.h>

#include "params/rc_params.h"
#include "params/rc_spread.h"
#include "params/rc_tune_spec.h"
#include "rc_test_files.h"

typedef struct fx {
  rc_tmp *t;
  rc_spread_set sp;
  rc_tune_spec spec;
  char path[PATH_MAX];
} fx;

static inline int setup(void **state) {
  fx *f = calloc(1, sizeof *f);
  void *t = NULL;
  if (!f || rc_tmp_setup(&t) != 0) {
    free(f);
    return -1;
  }
  f->t = t;
  *state = f;
  return 0;
}

static inline int teardown(void **state) {
  fx *f = *state;
  void *t = f->t;
  rc_tmp_teardown(&t);
  free(f);
  return 0;
}

/* write name in the fixture directory (registered once for teardown); returns its path */
static inline const char *wfile(fx *f, const char *name, const char *text) {
  char full[PATH_MAX];
  snprintf(full, sizeof full, "%s/%s", f->t->dir, name);
  bool known = false;
  for (int i = 0; i < f->t->n; i++) known |= !strcmp(f->t->paths[i], full);
  if (!known) return rc_tmp_write(f->t, name, text);
  FILE *out = fopen(full, "wb");
  assert_non_null(out);
  fputs(text, out);
  assert_int_equal(fclose(out), 0);
  snprintf(f->path, sizeof f->path, "%s", full);
  return f->path;
}

/* "base: thesis.yaml\ntune:\n<more>" (the section's keys from line 3), read */
static inline rc_status read_tune(fx *f, const char *name, const char *more) {
  char text[PATH_MAX + 4096];
  snprintf(text, sizeof text, "base: %s\ntune:\n%s", f->t->thesis, more);
  const char *path = wfile(f, name, text);
  return rc_tune_spec_read(path, &f->spec, &f->t->diag);
}

/* as read_tune, expecting status with "<file>:<line>: tune.<key>: " and needle */
static inline void tune_fails(fx *f, const char *more, rc_status want, int line, const char *key,
                       const char *needle) {
  char where[PATH_MAX + 300], label[200];
  rc_status st = read_tune(f, "bad.yaml", more);
  if (st != want) print_error("status %d (%s), wanted %d\n", st, f->t->diag.msg, want);
  assert_int_equal(st, want);
  snprintf(label, sizeof label, "tune.%s", key);
  assert_starts(f->t->diag.msg, rc_where(f->t, "bad.yaml", line, label, where, sizeof where));
  assert_has(f->t->diag.msg, needle);
  assert_int_equal(f->spec.n, 0);
}

/* load the parameters and spreads of path and resolve the spec read from it */
static inline rc_status resolve(fx *f, const char *path) {
  rc_status st = rc_params_load(path, NULL, 0, f->t->set, &f->t->diag);
  if (st != RC_OK) print_error("params: %s\n", f->t->diag.msg);
  assert_int_equal(st, RC_OK);
  st = rc_spread_load(path, NULL, 0, f->t->set, &f->sp, &f->t->diag);
  if (st != RC_OK) print_error("spread: %s\n", f->t->diag.msg);
  assert_int_equal(st, RC_OK);
  st = rc_tune_spec_read(path, &f->spec, &f->t->diag);
  if (st != RC_OK) print_error("tune: %s\n", f->t->diag.msg);
  assert_int_equal(st, RC_OK);
  return rc_tune_spec_resolve(&f->spec, f->t->set, &f->sp, &f->t->diag);
}

/* a file based on thesis.yaml with body, expected to fail to resolve with needle */
static inline void resolve_fails(fx *f, const char *body, rc_status want, const char *needle) {
  char text[PATH_MAX + 4096];
  snprintf(text, sizeof text, "base: %s\n%s", f->t->thesis, body);
  const char *path = wfile(f, "rb.yaml", text);
  rc_status st = resolve(f, path);
  if (st != want) print_error("status %d (%s), wanted %d\n", st, f->t->diag.msg, want);
  assert_int_equal(st, want);
  assert_has(f->t->diag.msg, needle);
}

#endif

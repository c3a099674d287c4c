/* rc_report_fixture.h - what the tests of report/ share: a temporary
 * directory per test (mkdtemp), whole files read back, and checks of the
 * plots written (PNG and SVG checked here independently of the library). */
#ifndef RC_REPORT_FIXTURE_H
#define RC_REPORT_FIXTURE_H

#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "report/rc_plot.h"
#include "util/rc_test.h"
#include "util/rc_tmpdir.h"

#define RC_P 1024

/* the message contains needle */
#define assert_has(msg, needle)                                             \
  do {                                                                      \
    const char *m_ = (msg), *n_ = (needle);                                 \
    if (!strstr(m_, n_)) {                                                  \
      print_error("text \"%.2000s\"\n  does not contain \"%s\"\n", m_, n_); \
      fail();                                                               \
    }                                                                       \
  } while (0)

typedef struct fixture {
  char dir[64];
} fixture;

static inline int setup(void **state) {
  fixture *f = calloc(1, sizeof *f);
  if (!f) return -1;
  snprintf(f->dir, sizeof f->dir, "/tmp/rc_test_report_XXXXXX");
  if (!mkdtemp(f->dir)) return -1;
  *state = f;
  return 0;
}

static inline int teardown(void **state) {
  fixture *f = *state;
  int rc = rc_rm_tree(f->dir);
  free(f);
  return rc;
}

static inline const char *fpath(const fixture *f, const char *name, char *buf) {
  snprintf(buf, RC_P, "%s/%s", f->dir, name);
  return buf;
}

/* ---- checks of the written files ---- */

static inline char *read_all(const char *path) {
  FILE *f = fopen(path, "rb");
  if (!f) return NULL;
  fseek(f, 0, SEEK_END);
  long n = ftell(f);
  fseek(f, 0, SEEK_SET);
  char *buf = malloc((size_t)n + 1);
  assert_non_null(buf);
  size_t got = fread(buf, 1, (size_t)n, f);
  fclose(f);
  buf[got] = '\0';
  return buf;
}

static inline long file_size(const char *path) {
  struct stat sb;
  return stat(path, &sb) == 0 ? (long)sb.st_size : -1;
}

/* a valid PNG, checked here independently of the library: signature, IHDR, size */
static inline void want_png(const char *path) {
  static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  unsigned char b[24];
  FILE *f = fopen(path, "rb");
  if (!f) {
    print_error("no PNG %s\n", path);
    fail();
  }
  size_t got = fread(b, 1, sizeof b, f);
  fclose(f);
  assert_int_equal(got, sizeof b);
  assert_memory_equal(b, sig, 8);
  assert_memory_equal(b + 12, "IHDR", 4);
  unsigned w = (unsigned)b[16] << 24 | (unsigned)b[17] << 16 | (unsigned)b[18] << 8 | b[19];
  unsigned h = (unsigned)b[20] << 24 | (unsigned)b[21] << 16 | (unsigned)b[22] << 8 | b[23];
  assert_true(w >= 300 && w <= 4000);
  assert_true(h >= 200 && h <= 4000);
  assert_true(file_size(path) > 2000);
}

/* an SVG document: XML-ish, an <svg> element closed at the end, something drawn */
static inline void want_svg(const char *path) {
  char *t = read_all(path);
  if (!t) {
    print_error("no SVG %s\n", path);
    fail();
  }
  assert_true(strlen(t) > 1000);
  const char *open = strstr(t, "<svg");
  assert_non_null(open);
  assert_true(strncmp(t, "<?xml", 5) == 0 || t + strspn(t, " \r\n\t") == open);
  const char *close = strstr(t, "</svg>");
  assert_non_null(close);
  assert_true(close > open);
  assert_true(strstr(t, "<path") || strstr(t, "<polyline") || strstr(t, "<rect"));
  /* every element opened is closed: as many '<' as tag ends ('>' may also be text) */
  long lt = 0, gt = 0;
  for (const char *c = t; *c; c++) {
    lt += *c == '<';
    gt += *c == '>';
  }
  assert_true(lt > 10 && gt >= lt);
  free(t);
}

/* NAME.png, .svg, .dat and .gp exist and are valid, the script names its outputs */
static inline void want_plot(const char *dir, const char *name) {
  char p[RC_P + 64];
  snprintf(p, sizeof p, "%s/%s.png", dir, name);
  want_png(p);
  snprintf(p, sizeof p, "%s/%s.svg", dir, name);
  want_svg(p);
  snprintf(p, sizeof p, "%s/%s.dat", dir, name);
  assert_true(file_size(p) > 20);
  snprintf(p, sizeof p, "%s/%s.gp", dir, name);
  char *gp = read_all(p);
  assert_non_null(gp);
  char want[160];
  snprintf(want, sizeof want, "set output \"%s.png\"", name);
  assert_has(gp, want);
  snprintf(want, sizeof want, "set output \"%s.svg\"", name);
  assert_has(gp, want);
  snprintf(want, sizeof want, "\"%s.dat\"", name);
  assert_has(gp, want);
  free(gp);
}

static inline bool made(const rc_plot_list *l, const char *name) {
  for (int i = 0; i < l->n; i++)
    if (strcmp(l->name[i], name) == 0) return true;
  return false;
}

#endif

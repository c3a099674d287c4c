/* rc_fuzz_sandbox.c - the file sandbox and the shared invariants of the harnesses */
/* realpath is XSI */
#define _XOPEN_SOURCE 700

#include "fuzz/rc_fuzz_sandbox.h"

#include <dirent.h>
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "params/rc_params.h"
#include "params/rc_spread.h"

/* rc_model_build moves from core/rc_model.h to params/rc_compile.h */
#include "core/rc_model.h"
#if defined(__has_include)
#if __has_include("params/rc_compile.h")
#include "params/rc_compile.h"
#endif
#endif

#ifndef RC_SOURCE_DIR
#error "RC_SOURCE_DIR (the repository root) must be defined"
#endif

static char rc_dir[PATH_MAX];  /* the sandbox, a real path without a trailing / */
static size_t rc_dir_len;
static int rc_guard_on;

FILE *__real_fopen(const char *path, const char *mode);
FILE *__wrap_fopen(const char *path, const char *mode);

static void rc_die(const char *what, const char *name) {
  fprintf(stderr, "fuzz sandbox: %s %s: %s\n", what, name, strerror(errno));
  abort();
}

/* fopen of the loader: read-only, regular files, inside the sandbox */
FILE *__wrap_fopen(const char *path, const char *mode) {
  char real[PATH_MAX];
  struct stat sb;
  if (!rc_guard_on) return __real_fopen(path, mode);
  if (strcmp(mode, "r") && strcmp(mode, "rb")) {
    errno = EACCES;
    return NULL;
  }
  if (!realpath(path, real)) return NULL;
  if (strncmp(real, rc_dir, rc_dir_len) || real[rc_dir_len] != '/' || stat(real, &sb) ||
      !S_ISREG(sb.st_mode)) {
    errno = EACCES;
    return NULL;
  }
  return __real_fopen(real, mode);
}

void rc_fuzz_guard(int on) { rc_guard_on = on; }

const char *rc_fuzz_path(const char *name) {
  static char buf[4][PATH_MAX + 64];
  static int next;
  char *p = buf[next++ % 4];
  snprintf(p, sizeof buf[0], "%s/%s", rc_dir, name);
  return p;
}

void rc_fuzz_write(const char *name, const uint8_t *data, size_t size) {
  const char *path = rc_fuzz_path(name);
  FILE *f = __real_fopen(path, "wb");
  if (!f) rc_die("cannot write", path);
  if (size && fwrite(data, 1, size, f) != size) rc_die("cannot write", path);
  if (fclose(f)) rc_die("cannot write", path);
}

/* copy a shipped file into the sandbox */
static void rc_copy(const char *from, const char *to) {
  FILE *in = __real_fopen(from, "rb");
  if (!in) rc_die("cannot read", from);
  static uint8_t buf[1 << 20];
  size_t n = fread(buf, 1, sizeof buf, in);
  if (ferror(in) || !feof(in)) rc_die("cannot read (or larger than 1 MiB)", from);
  fclose(in);
  rc_fuzz_write(to, buf, n);
}

/* remove a sandbox this process made (at a normal exit) */
static void rc_cleanup(void) {
  const char *sub[] = {"scenarios", ""};
  for (int i = 0; i < 2; i++) {
    DIR *d = opendir(rc_fuzz_path(sub[i]));
    if (!d) continue;
    for (struct dirent *e; (e = readdir(d));) {
      char name[PATH_MAX];
      snprintf(name, sizeof name, "%s%s%s", sub[i], *sub[i] ? "/" : "", e->d_name);
      if (e->d_name[0] != '.') remove(rc_fuzz_path(name));
    }
    closedir(d);
  }
  remove(rc_dir);
}

void rc_fuzz_sandbox_init(void) {
  char tmpl[] = "/dev/shm/railcal-fuzz-XXXXXX";
  char tmpl_tmp[] = "/tmp/railcal-fuzz-XXXXXX";
  const char *dir = getenv("RAILCAL_FUZZ_DIR");
  if (rc_dir_len) return;
  if (!dir || !*dir) {
    dir = mkdtemp(tmpl);
    if (!dir) dir = mkdtemp(tmpl_tmp);
    if (!dir) rc_die("cannot make", "a temporary directory");
    atexit(rc_cleanup);
  }
  if (!realpath(dir, rc_dir)) rc_die("no directory", dir);
  rc_dir_len = strlen(rc_dir);
  if (mkdir(rc_fuzz_path("scenarios"), 0700) && errno != EEXIST)
    rc_die("cannot make", rc_fuzz_path("scenarios"));
  rc_copy(RC_SOURCE_DIR "/params/thesis.yaml", "thesis.yaml");
  DIR *d = opendir(RC_SOURCE_DIR "/params/scenarios");
  if (!d) rc_die("cannot list", RC_SOURCE_DIR "/params/scenarios");
  for (struct dirent *e; (e = readdir(d));) {
    size_t n = strlen(e->d_name);
    char from[PATH_MAX], to[PATH_MAX];
    if (n < 6 || strcmp(e->d_name + n - 5, ".yaml")) continue;
    snprintf(from, sizeof from, "%s/params/scenarios/%s", RC_SOURCE_DIR, e->d_name);
    snprintf(to, sizeof to, "scenarios/%s", e->d_name);
    rc_copy(from, to);
  }
  closedir(d);
}

void rc_fuzz_say(const char *what, int status, const char *msg) {
  static int verbose = -1;
  if (verbose < 0) verbose = getenv("RAILCAL_FUZZ_VERBOSE") != NULL;
  if (verbose)
    fprintf(stderr, "fuzz: %s: %s%s%s\n", what, rc_status_name((rc_status)status),
            status == RC_OK ? "" : ": ", status == RC_OK ? "" : msg);
}

void rc_fuzz_check_diag(int status, const char *msg, size_t size, const char *what) {
  if (status == RC_OK || !memchr(msg, '\0', size)) rc_fuzz_say(what, status, "");
  else rc_fuzz_say(what, status, msg);
  if (status == RC_OK) return;
  if (!memchr(msg, '\0', size)) {
    fprintf(stderr, "fuzz: %s failed (%d) with an unterminated message\n", what, status);
    abort();
  }
  if (!msg[0]) {
    fprintf(stderr, "fuzz: %s failed (%s) without a message\n", what,
            rc_status_name((rc_status)status));
    abort();
  }
}

/* the dump of p as text (malloc'ed) */
static char *rc_dump_text(const rc_params *p, size_t *len) {
  char *text = NULL;
  FILE *f = open_memstream(&text, len);
  if (!f) rc_die("cannot open", "a memory stream");
  rc_params_dump(p, f);
  if (fclose(f)) rc_die("cannot write", "a memory stream");
  return text;
}

void rc_fuzz_harness_init(rc_param_set **set, rc_spread_set **spreads) {
  rc_fuzz_sandbox_init();
  *set = malloc(sizeof **set);
  *spreads = malloc(sizeof **spreads);
  if (!*set || !*spreads) rc_die("out of memory", "allocating the sets");
}

void rc_fuzz_check_set(const rc_param_set *set) {
  static rc_model model;
  static rc_param_set again;
  rc_diag diag;
  rc_status st = rc_model_build(&set->p, &model, &diag);
  rc_fuzz_check_diag(st, diag.msg, sizeof diag.msg, "rc_model_build");

  /* params dump | params load reproduces the set */
  size_t len = 0, len2 = 0;
  char *text = rc_dump_text(&set->p, &len);
  rc_fuzz_write("dump.yaml", (const uint8_t *)text, len);
  st = rc_params_load(rc_fuzz_path("dump.yaml"), NULL, 0, &again, &diag);
  if (st != RC_OK) {
    fprintf(stderr, "fuzz: the dump of a valid set does not load: %s\n--- dump\n%s", diag.msg,
            text);
    abort();
  }
  char *text2 = rc_dump_text(&again.p, &len2);
  if (len != len2 || memcmp(text, text2, len)) {
    fprintf(stderr, "fuzz: the dump read back dumps differently\n--- first\n%s--- again\n%s",
            text, text2);
    abort();
  }
  free(text);
  free(text2);
}

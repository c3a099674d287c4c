/* rc_shell.h - run shell commands in a test's directory and read its files
 * (tests that drive the railcal executable). */
#ifndef RC_SHELL_H
#define RC_SHELL_H

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/wait.h>

/* run a shell command (printf format) in dir; its exit code, -1 when killed */
static inline int rc_sh(const char *dir, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static inline int rc_sh(const char *dir, const char *fmt, ...) {
  char cmd[4096], full[4400];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(cmd, sizeof cmd, fmt, ap);
  va_end(ap);
  snprintf(full, sizeof full, "cd %s && %s", dir, cmd);
  int rc = system(full);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

/* the first 4 MB of dir/name as a string (malloc'ed), or NULL */
static inline char *rc_slurp(const char *dir, const char *name) {
  char path[512];
  snprintf(path, sizeof path, "%s/%s", dir, name);
  FILE *f = fopen(path, "rb");
  if (!f) return NULL;
  char *buf = malloc(1 << 22);
  size_t n = buf ? fread(buf, 1, (1 << 22) - 1, f) : 0;
  if (buf) buf[n] = '\0';
  fclose(f);
  return buf;
}

#endif

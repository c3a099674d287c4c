/* rc_path.c - file names relative to the file that names them, lexically normalized. */
#include "params/rc_path.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* path normalized into out (rc_path.h) */
static bool rc_path_normalize(const char *path, char *out, size_t size) {
  if (size == 0) return false;
  const bool abs = path[0] == '/';
  const size_t root = abs ? 1 : 0;
  size_t n = 0;
  int depth = 0; /* components in out that a ".." can remove */
  bool fits = true;
  if (abs && size > 1) out[n++] = '/';
  for (const char *c = path; *c;) {
    while (*c == '/') c++;
    size_t len = strcspn(c, "/");
    if (len == 0) break;
    bool dot = len == 1 && c[0] == '.', dotdot = len == 2 && c[0] == '.' && c[1] == '.';
    if (dotdot && depth > 0) {
      /* drop the last component and its separator */
      while (n > root && out[n - 1] != '/') n--;
      if (n > root) n--;
      depth--;
    } else if (!dot && !(dotdot && abs)) {
      size_t sep = n > root ? 1 : 0;
      if (n + sep + len >= size) {
        fits = false;
        break;
      }
      if (sep) out[n++] = '/';
      memcpy(out + n, c, len);
      n += len;
      if (!dotdot) depth++;
    }
    c += len;
  }
  if (n == 0 && fits) {
    if (size < 2) return false;
    out[n++] = '.';
  }
  out[n < size ? n : size - 1] = '\0';
  return fits;
}

bool rc_path_relative(const char *from, const char *name, char *out, size_t size) {
  const char *slash = strrchr(from, '/');
  int dir = name[0] == '/' || !slash ? 0 : (int)(slash - from) + 1;
  size_t len = (size_t)dir + strlen(name) + 1;
  char *joined = malloc(len);
  if (!joined) {
    if (size) out[0] = '\0';
    return false;
  }
  snprintf(joined, len, "%.*s%s", dir, from, name);
  bool ok = rc_path_normalize(joined, out, size);
  free(joined);
  return ok;
}

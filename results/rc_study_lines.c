/* rc_study_lines.c - the study lines (failures:, strata:) of a stored parameter dump. */
#include "results/rc_study_lines.h"

#include <stdio.h>
#include <string.h>

const char *const rc_study_prefix[RC_STUDY_KEYS] = {"failures: ", "strata: "};

int rc_study_line_key(const char *line, size_t len) {
  for (int k = 0; k < RC_STUDY_KEYS; k++) {
    size_t p = strlen(rc_study_prefix[k]);
    if (len > p && strncmp(line, rc_study_prefix[k], p) == 0) return k;
  }
  return -1;
}

bool rc_study_line(const char *dump, rc_study_key k, char *out, size_t size) {
  const size_t p = strlen(rc_study_prefix[k]);
  if (size > 0) out[0] = '\0';
  for (const char *l = dump; l && *l;) {
    size_t n = strcspn(l, "\n");
    if (rc_study_line_key(l, n) == (int)k) {
      if (size > 0) snprintf(out, size, "%.*s", (int)(n - p), l + p);
      return true;
    }
    l += n + (l[n] == '\n');
  }
  return false;
}

size_t rc_study_params_len(const char *dump) {
  if (!dump) return 0;
  /* line by line: a value that merely contains a prefix is no study line */
  const char *l = dump;
  while (*l) {
    size_t n = strcspn(l, "\n");
    if (rc_study_line_key(l, n) >= 0) break;
    l += n + (l[n] == '\n');
  }
  return (size_t)(l - dump);
}

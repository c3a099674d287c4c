/* rc_status.c - status names and exit codes from RC_STATUS_LIST. */
#include "core/rc_status.h"

#include <stdarg.h>
#include <stdbool.h>
#include <stdio.h>
#include <string.h>

const char *rc_status_name(rc_status s) {
  switch (s) {
#define RC_STATUS_CASE_(name, value, text) \
  case RC_##name:                          \
    return text;
    RC_STATUS_LIST(RC_STATUS_CASE_)
#undef RC_STATUS_CASE_
  }
  return "unknown status";
}

int rc_status_exit_code(rc_status s) {
  if (s == RC_OK) return 0;
  if (s == RC_ERR_NOMEM || s == RC_ERR_INTERNAL || s == RC_ERR_WRITE) return 1;
  return 2;
}

/* the chars saved by cutting every word of text longer than cap to cap
 * ("head...tail"); with cut, does it (from the end, so offsets stay valid) */
static size_t rc_diag_cut(char *text, size_t len, size_t cap, bool cut) {
  size_t saved = 0;
  for (size_t j = len; j > 0;) {
    while (j > 0 && text[j - 1] == ' ') j--;
    size_t i = j;
    while (i > 0 && text[i - 1] != ' ') i--;
    size_t n = j - i;
    if (n > cap) {
      saved += n - cap;
      if (cut) {
        size_t head = (cap - 3) / 2, tail = cap - 3 - head;
        memcpy(text + i + head, "...", 3);
        memmove(text + i + head + 3, text + j - tail, len - saved + (n - cap) - (j - tail) + 1);
      }
    }
    j = i;
  }
  return saved;
}

/* text (len chars) shortened to below size by cutting its longest words (paths)
 * in the middle to one length, at least 19 chars; returns the new length */
static size_t rc_diag_shorten(char *text, size_t len, size_t size) {
  size_t excess = len - (size - 1), lo = 19, hi = len;
  if (rc_diag_cut(text, len, lo, false) >= excess)
    while (lo < hi) { /* the longest cap that saves enough (else 19, then truncated) */
      size_t mid = lo + (hi - lo + 1) / 2;
      if (rc_diag_cut(text, len, mid, false) >= excess)
        lo = mid;
      else
        hi = mid - 1;
    }
  return len - rc_diag_cut(text, len, lo, true);
}

rc_status rc_diag_fail(rc_diag *diag, rc_status st, const char *fmt, ...) {
  if (!diag) return st;
  char text[16384];
  va_list ap;
  va_start(ap, fmt);
  int n = vsnprintf(text, sizeof text, fmt, ap);
  va_end(ap);
  size_t len = n < 0 ? 0 : (size_t)n < sizeof text ? (size_t)n : sizeof text - 1;
  if (n < 0) text[0] = '\0';
  if (len >= sizeof diag->msg) len = rc_diag_shorten(text, len, sizeof diag->msg);
  if (len >= sizeof diag->msg) len = sizeof diag->msg - 1; /* no word long enough to cut */
  memcpy(diag->msg, text, len);
  diag->msg[len] = '\0';
  return st;
}

/* rc_status.c - status names and exit codes from RC_STATUS_LIST. */
#include "core/rc_status.h"

#include <stdarg.h>
#include <stdio.h>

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
  if (s == RC_ERR_NOMEM || s == RC_ERR_INTERNAL) return 1;
  return 2;
}

rc_status rc_diag_fail(rc_diag *diag, rc_status st, const char *fmt, ...) {
  if (!diag) return st;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(diag->msg, sizeof diag->msg, fmt, ap);
  va_end(ap);
  return st;
}

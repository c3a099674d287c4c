/* rc_status.h - the one result-code type of railcal.
 *
 * 0 is success, negative values are failures. Every function that can fail
 * returns an rc_status, and rc_status_name() names each code; the message for
 * the user goes into an rc_diag. */
#ifndef RC_STATUS_H
#define RC_STATUS_H

#define RC_STATUS_LIST(X)                                         \
  X(OK, 0, "ok")                                                  \
  X(ERR_IO, -1, "cannot read or write a file")                    \
  X(ERR_SYNTAX, -2, "YAML syntax error")                          \
  X(ERR_KEY, -3, "unknown key")                                   \
  X(ERR_MISSING, -4, "missing required key")                      \
  X(ERR_VALUE, -5, "malformed value")                             \
  X(ERR_UNIT, -6, "unknown or incompatible unit")                 \
  X(ERR_RANGE, -7, "value out of its physical range")             \
  X(ERR_GEOMETRY, -8, "inconsistent geometry")                    \
  X(ERR_GEAR, -9, "invalid gear pair")                            \
  X(ERR_USAGE, -10, "bad command line")                           \
  X(ERR_NOMEM, -11, "out of memory")                              \
  X(ERR_INTERNAL, -12, "internal error")                          \
  X(ERR_WRITE, -13, "cannot write an output (a full disk, say)")

#define RC_STATUS_ENUM_(name, value, text) RC_##name = value,
typedef enum rc_status { RC_STATUS_LIST(RC_STATUS_ENUM_) } rc_status;
#undef RC_STATUS_ENUM_

/* a short description of a status code */
const char *rc_status_name(rc_status s);

/* process exit code for a status: 0 ok, 2 bad input, 1 internal failure */
int rc_status_exit_code(rc_status s);

/* a diagnostic for the user: "file:line: key: what was wrong, what was expected" */
typedef struct rc_diag {
  char msg[1024];
} rc_diag;

/* write a printf-style message into diag (when not NULL) and return st: the one
 * way every layer reports a failure. A message longer than the diagnostic keeps
 * its end (the cause, an errno text) whole: its longest words (paths) are
 * shortened in the middle ("/srv/a...b/night.db") until it fits */
rc_status rc_diag_fail(rc_diag *diag, rc_status st, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

#endif

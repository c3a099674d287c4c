/* rc_cli.c - what the commands share: usage errors, --set overrides, loading
 * a parameter file into a model. */
#include "app/rc_cli.h"

#include "params/rc_compile.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

int rc_cli_usage_error(const char *cmd, const char *fmt, ...) {
  va_list ap;
  fprintf(stderr, "railcal %s: ", cmd);
  va_start(ap, fmt);
  vfprintf(stderr, fmt, ap);
  va_end(ap);
  fprintf(stderr, "; see `railcal %s --help`\n", cmd);
  return 2;
}

int rc_cli_take_set(const char *cmd, rc_cli_common *c, int argc, char **argv, int *i) {
  const char *a = argv[*i], *value = NULL;
  if (strcmp(a, "--set") == 0) {
    if (*i + 1 >= argc) {
      rc_cli_usage_error(cmd, "--set needs key.path=value");
      return -1;
    }
    value = argv[++*i];
  } else if (strncmp(a, "--set=", 6) == 0) {
    value = a + 6;
  } else {
    return 0;
  }
  if (!strchr(value, '=')) {
    rc_cli_usage_error(cmd, "--set '%s' has no '='; expected key.path=value", value);
    return -1;
  }
  if (c->n_sets >= RC_CLI_MAX_SETS) {
    rc_cli_usage_error(cmd, "more than %d --set overrides ('%s')", RC_CLI_MAX_SETS, value);
    return -1;
  }
  c->sets[c->n_sets++] = value;
  return 1;
}

int rc_cli_load(const rc_cli_common *c, rc_param_set *set, rc_model *m) {
  rc_diag diag = {{0}};
  rc_status st = rc_params_load(c->file, c->sets, c->n_sets, set, &diag);
  if (st == RC_OK) st = rc_model_build(&set->p, m, &diag);
  if (st != RC_OK) {
    fprintf(stderr, "railcal: %s\n", diag.msg[0] ? diag.msg : rc_status_name(st));
    return rc_status_exit_code(st);
  }
  return 0;
}

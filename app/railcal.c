/* railcal.c - entry point: dispatch to the commands. */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "app/rc_cli.h"
#include "params/rc_compile.h"

static const char rc_usage[] =
    "usage: railcal COMMAND [options]\n"
    "\n"
    "Simulates the gear preselection of a wet dual-clutch transmission: shift rail,\n"
    "fork and baulk-ring synchronizer under the transmission controller.\n"
    "\n"
    "commands:\n"
    "  sim FILE      simulate one preselection and print its outcome and metrics\n"
    "  params check  validate a parameter file\n"
    "  params dump   print the complete effective parameter set\n"
    "  params keys   print the reference of every parameter key (Markdown)\n"
    "  bench         measure plant steps per second on one thread\n"
    "  batch FILE    Monte-Carlo sweep over the spreads of FILE into a results database\n"
    "  export DB     write a results database table as CSV\n"
    "  tune FILE     calibrate the TCU gains with NLopt over a fixed sample set\n"
    "  report DB     write an HTML report with plots of a sweep or tuning run\n"
    "  plot CSV...   plot traces of `railcal sim --trace` (force, position, speeds)\n"
    "\n"
    "options:\n"
    "  -h, --help     this text; `railcal COMMAND --help` explains a command\n"
    "  --version      print the version and build flags\n"
    "\n"
    "exit codes: 0 the command ran (whatever the simulated outcome), 2 bad input,\n"
    "1 an internal failure.\n";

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

int main(int argc, char **argv) {
  if (argc < 2) {
    fputs(rc_usage, stderr);
    return 2;
  }
  const char *cmd = argv[1];
  if (strcmp(cmd, "-h") == 0 || strcmp(cmd, "--help") == 0 || strcmp(cmd, "help") == 0) {
    fputs(rc_usage, stdout);
    return 0;
  }
  if (strcmp(cmd, "--version") == 0) {
    printf("railcal %s (%s)\n", RAILCAL_VERSION, RAILCAL_BUILD_FLAGS);
    return 0;
  }
  if (strcmp(cmd, "sim") == 0) return rc_cmd_sim(argc - 1, argv + 1);
  if (strcmp(cmd, "params") == 0) return rc_cmd_params(argc - 1, argv + 1);
  if (strcmp(cmd, "bench") == 0) return rc_cmd_bench(argc - 1, argv + 1);
  if (strcmp(cmd, "batch") == 0) return rc_cmd_batch(argc - 1, argv + 1);
  if (strcmp(cmd, "export") == 0) return rc_cmd_export(argc - 1, argv + 1);
  if (strcmp(cmd, "tune") == 0) return rc_cmd_tune(argc - 1, argv + 1);
  if (strcmp(cmd, "report") == 0) return rc_cmd_report(argc - 1, argv + 1);
  if (strcmp(cmd, "plot") == 0) return rc_cmd_plot(argc - 1, argv + 1);
  fprintf(stderr, "railcal: unknown command '%s'\n\n%s", cmd, rc_usage);
  return 2;
}

/* railcal.c - entry point: the command table and the dispatch. */
#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "app/rc_cli.h"
#include "batch/rc_pages.h"
#include "params/rc_compile.h"

/* the commands: name, the lines of the usage text, the function */
typedef struct rc_cli_command {
  const char *name;
  const char *help;  /* its lines of the command list */
  int (*run)(int argc, char **argv);
} rc_cli_command;

static const rc_cli_command rc_commands[] = {
    {"sim", "  sim FILE      simulate one preselection and print its outcome and metrics\n",
     rc_cmd_sim},
    {"params",
     "  params check  validate a parameter file\n"
     "  params dump   print the complete effective parameter set\n"
     "  params keys   print the reference of every parameter key (Markdown)\n",
     rc_cmd_params},
    {"bench", "  bench         measure plant steps per second on one thread\n", rc_cmd_bench},
    {"batch", "  batch FILE    Monte-Carlo sweep over the spreads of FILE into a results database\n",
     rc_cmd_batch},
    {"rare", "  rare FILE     the failure probability by subset simulation (rates down to 1e-7)\n",
     rc_cmd_rare},
    {"export", "  export DB     write a results database table as CSV\n", rc_cmd_export},
    {"merge", "  merge DB...   merge the shard databases of one sweep into one\n", rc_cmd_merge},
    {"tune", "  tune FILE     calibrate the TCU gains with NLopt over a fixed sample set\n",
     rc_cmd_tune},
    {"report", "  report DB     write an HTML report with plots of a sweep or tuning run\n",
     rc_cmd_report},
    {"plot", "  plot CSV...   plot traces of `railcal sim --trace` (force, position, speeds)\n",
     rc_cmd_plot},
    {"cycle", "  cycle FILE    the preselections of a drive cycle, and a fleet driving it\n",
     rc_cmd_cycle},
};
#define RC_N_COMMANDS ((int)(sizeof rc_commands / sizeof rc_commands[0]))

static void rc_usage(FILE *out) {
  fputs("usage: railcal COMMAND [options]\n"
        "\n"
        "Simulates the gear preselection of a wet dual-clutch transmission: shift rail,\n"
        "fork and baulk-ring synchronizer under the transmission controller.\n"
        "\n"
        "commands:\n",
        out);
  for (int k = 0; k < RC_N_COMMANDS; k++) fputs(rc_commands[k].help, out);
  fputs("\n"
        "options:\n"
        "  -h, --help     this text; `railcal COMMAND --help` explains a command\n"
        "  --version      print the version and build flags\n"
        "\n"
        "exit codes: 0 the command ran (whatever the simulated outcome), 2 bad input,\n"
        "1 an internal failure.\n"
        "\n"
        "The model (equations, phases, units, the choices made) is described in\n"
        "docs/model.md; every parameter key in docs/parameters.md.\n",
        out);
}

/* the one check of standard output for every command: a write that failed
 * (a full disk, /dev/full, a closed pipe) is an exit 1 with a message, never a
 * silent 0 */
static int rc_finish_stdout(int code) {
  errno = 0;
  bool bad = fflush(stdout) != 0 || ferror(stdout);
  int err = errno;
  if (fclose(stdout) != 0 && !bad) {
    bad = true;
    err = errno;
  }
  if (bad) {
    fprintf(stderr, "railcal: cannot write the output to stdout: %s\n",
            err ? strerror(err) : "write error");
    return code == 0 ? 1 : code;
  }
  return code;
}

static int rc_main(int argc, char **argv);

int main(int argc, char **argv) {
  /* malloc set up for the sweeps before any thread starts (batch/rc_pages.h) */
  rc_pages_heap_prepare();
  rc_cli_set_exe(argc > 0 ? argv[0] : NULL);
  return rc_finish_stdout(rc_main(argc, argv));
}

static int rc_main(int argc, char **argv) {
  if (argc < 2) {
    rc_usage(stderr);
    return 2;
  }
  const char *cmd = argv[1];
  if (rc_cli_is_help(cmd) || strcmp(cmd, "help") == 0) {
    rc_usage(stdout);
    return 0;
  }
  if (strcmp(cmd, "--version") == 0) {
    printf("railcal %s (%s)\n", RAILCAL_VERSION, RAILCAL_BUILD_FLAGS);
    return 0;
  }
  for (int k = 0; k < RC_N_COMMANDS; k++)
    if (strcmp(cmd, rc_commands[k].name) == 0) return rc_commands[k].run(argc - 1, argv + 1);
  fprintf(stderr, "railcal: unknown command '%s'\n\n", cmd);
  rc_usage(stderr);
  return 2;
}

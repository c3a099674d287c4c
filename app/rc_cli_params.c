/* rc_cli_params.c - `railcal params check|dump|keys`. */
#include <stdlib.h>
#include <string.h>

#include "app/rc_cli.h"
#include "params/rc_check.h"
#include "params/rc_spread.h"
#include "params/rc_tune_spec.h"
#include "optimize/rc_tune_front.h"
#include "optimize/rc_tune_run.h"

static const rc_cli_opt rc_params_cli_opts[] = {
    RC_CLI_MANY("--set", "k=v"),
};
static const rc_cli_spec rc_params_cli_specs[] = {
    RC_CLI_SPEC("params check", "FILE", rc_params_cli_opts),
    RC_CLI_SPEC("params dump", "FILE", rc_params_cli_opts),
    {"params keys", "[tune|cycle]", NULL, 0},
};

static const char rc_params_usage[] =
    "\n"
    "check  load and validate FILE (with its base: chain and the overrides) and its\n"
    "       spread:, sampling:, tune: and cycle: sections as batch, tune and cycle\n"
    "       read them (a cycle's speed trace and events too); prints\n"
    "       'ok' or the first error as FILE:LINE: KEY: what is wrong; expected what\n"
    "dump   print the complete effective parameter set in the SPEC Appendix A\n"
    "       layout, each value in its key's documented unit with full precision,\n"
    "       and the spread: section (sampling: is a parameter section): the output\n"
    "       is a parameter file that reproduces a sim or batch run bit for bit;\n"
    "       a tune: or cycle: section is not part of it\n"
    "keys   print the reference of every key (unit, default, range, meaning) as\n"
    "       Markdown; docs/parameters.md is this output (tune: the table of the\n"
    "       tune: section's options in docs/tune.md; cycle: the cycle: section's\n"
    "       keys in docs/cycle.md)\n"
    "\n"
    "options:\n"
    "  --set key.path=value  override one parameter (repeatable)\n"
    "  -h, --help            this text\n"
    "\n"
    "exit codes: 0 valid, 2 bad input, 1 internal failure.\n";

/* the checks of `railcal tune FILE` without options, up to its first evaluation:
 * the files, the section resolved, every operating point, the synchronization
 * check, the optimizer's configuration and the section's front: */
static rc_status rc_check_tune(const char *file, rc_diag *diag) {
  rc_tune_job *job = NULL;
  rc_status st = rc_tune_job_load(&job, file, diag);
  if (st == RC_OK) st = rc_tune_job_prepare(job, diag);
  /* the section's front: (--front is an option of tune, not of the file) */
  rc_tune_front *f = st == RC_OK ? malloc(sizeof *f) : NULL;
  if (st == RC_OK && !f) st = rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory");
  if (st == RC_OK) st = rc_tune_front_resolve(job->spec, job->file, NULL, 0, f, diag);
  free(f);
  rc_tune_job_free(job);
  return st;
}

/* a YAML double-quoted scalar */
static void rc_dump_quoted(FILE *out, const char *text) {
  fputc('"', out);
  for (; *text; text++) {
    if (*text == '"' || *text == '\\') fputc('\\', out);
    fputc(*text, out);
  }
  fputc('"', out);
}

/* the spread: section of the run as it was written (through the base: chain and
 * the --set spread.* overrides), so that a dump of a sweep sweeps the same inputs;
 * a file that spreads nothing but the default z gets none, one that holds z
 * (scenario.z: none) says so */
static int rc_dump_spread(const rc_cli_common *c, const rc_param_set *set) {
  rc_spread_set *sp = malloc(sizeof *sp);
  if (!sp) return 1;
  rc_diag diag = {{0}};
  rc_status st = rc_spread_load(c->file, c->sets, c->n_sets, set, sp, &diag);
  if (st != RC_OK) {
    fprintf(stderr, "railcal: %s\n", diag.msg[0] ? diag.msg : rc_status_name(st));
    free(sp);
    return rc_status_exit_code(st);
  }
  bool z = false, written = false;
  for (int i = 0; i < sp->n; i++) z |= strcmp(sp->s[i].path, "scenario.z") == 0;
  for (int i = 0; i < sp->n; i++) written |= strcmp(sp->s[i].file, "(default)") != 0;
  if (written || !z) {
    fputs("spread:   # the sampled inputs, as written (relative forms resolve against the "
          "values above)\n",
          stdout);
    if (!z) fputs("  scenario.z: none\n", stdout);
    for (int i = 0; i < sp->n; i++) {
      printf("  %s: ", sp->s[i].path);
      rc_dump_quoted(stdout, sp->s[i].text);
      fputc('\n', stdout);
    }
  }
  free(sp);
  return 0;
}

static int rc_params_help(void) {
  for (int k = 0; k < 3; k++) rc_cli_synopsis(&rc_params_cli_specs[k], k ? "       " : "usage: ", stdout);
  fputs(rc_params_usage, stdout);
  return 0;
}

int rc_cmd_params(int argc, char **argv) {
  if (argc < 2) return rc_cli_usage_error("params", "expected check, dump or keys");
  const char *sub = argv[1];
  if (rc_cli_is_help(sub)) return rc_params_help();
  if (strcmp(sub, "keys") == 0) {
    if (argc > 2 && rc_cli_is_help(argv[2])) return rc_params_help();
    if (argc == 3 && strcmp(argv[2], "tune") == 0) {
      rc_tune_spec_write_reference(stdout);
      return 0;
    }
    if (argc == 3 && strcmp(argv[2], "cycle") == 0) {
      rc_cycle_write_reference(stdout);
      return 0;
    }
    if (argc > 2)
      return rc_cli_usage_error("params",
                                "keys takes tune, cycle or nothing ('%s'%s); expected `params keys`, "
                                "`params keys tune` or `params keys cycle`",
                                argv[2], argc > 3 ? " ..." : "");
    rc_params_write_reference(stdout);
    rc_check_write_reference(stdout);
    return 0;
  }
  if (strcmp(sub, "check") != 0 && strcmp(sub, "dump") != 0)
    return rc_cli_usage_error("params", "unknown subcommand '%s'", sub);

  rc_cli_common c = {0};
  if (rc_cli_check(&rc_params_cli_specs[sub[0] == 'c' ? 0 : 1], argc, argv, 2)) return 2;
  for (int i = 2; i < argc; i++) {
    int taken = rc_cli_take_set("params", &c, argc, argv, &i);
    if (taken < 0) return 2;
    if (taken) continue;
    if (rc_cli_is_help(argv[i])) return rc_params_help();
    if (argv[i][0] == '-') return rc_cli_usage_error("params", "unknown option '%s'", argv[i]);
    if (c.file) return rc_cli_usage_error("params", "one parameter file only");
    c.file = argv[i];
  }
  if (!c.file) return rc_cli_usage_error("params", "no parameter file given");

  if (strcmp(sub, "check") == 0) { /* everything the file holds, as sim, batch, tune read it */
    rc_file_check *fc = malloc(sizeof *fc);
    rc_diag diag = {{0}};
    rc_status st = fc ? rc_params_check_file(c.file, c.sets, c.n_sets, fc, &diag) : RC_ERR_NOMEM;
    /* a tune: section: exactly what tune runs before its first evaluation (tune
     * takes no --set, so with overrides the section is checked as read above) */
    if (st == RC_OK && fc->has_tune && c.n_sets == 0) st = rc_check_tune(c.file, &diag);
    if (st != RC_OK) fprintf(stderr, "railcal: %s\n", diag.msg[0] ? diag.msg : rc_status_name(st));
    if (st == RC_OK && fc->has_cycle)
      printf("ok: %s is a valid parameter set and drive cycle (%d events)\n", c.file,
             fc->cycle_events);
    else if (st == RC_OK)
      printf("ok: %s is a valid parameter set\n", c.file);
    free(fc);
    return rc_status_exit_code(st);
  }
  rc_param_set *set = malloc(sizeof *set);
  rc_model *m = malloc(sizeof *m);
  int code = 1;
  if (!set || !m) goto cleanup;
  code = rc_cli_load(&c, set, m);
  if (code) goto cleanup;
  rc_params_dump(&set->p, stdout);
  code = rc_dump_spread(&c, set);
cleanup:
  free(m);
  free(set);
  return code;
}

/* rc_cli.h - the railcal command-line front end: the commands (app/rc_cli_*.c,
 * dispatched by app/railcal.c) and the helpers they share (app/rc_cli.c). */
#ifndef RC_CLI_H
#define RC_CLI_H

#include <signal.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "core/rc_enums.h"
#include "core/rc_model.h"
#include "core/rc_sim.h"
#include "batch/rc_sweep.h"
#include "params/rc_params.h"
#include "results/rc_json.h"

/* the program as the user invoked it (argv[0]; "railcal" when it is empty or
 * until main sets it): the reproduction commands and the usage hints print it,
 * so that they run as they are (from a clone: build/railcal). main sets it once
 * with rc_cli_set_exe, before any command runs and so before any thread starts:
 * from then on it is only read. rc_cli_exe, the older spelling, reads it too and
 * cannot be assigned (as errno, it expands to a call) */
const char *rc_cli_exe_name(void);
void rc_cli_set_exe(const char *argv0);
#define rc_cli_exe (rc_cli_exe_name())

/* what a 64-bit seed (or sample index) takes, for its usage errors */
#define RC_CLI_U64_RANGE "a whole number from 0 to 18446744073709551615 (2^64 - 1)"

/* the progress line of a long read (export, merge) on stderr, batch's line
 * (redrawn on a terminal, else every 10 s) once the read has taken 2 s
 * (RAILCAL_PROGRESS_AFTER=S in the environment: S s, for tests); off (quiet)
 * with --quiet */
typedef struct rc_cli_read_progress {
  rc_progress pg;
  double after;     /* no line before this much of the read [s] */
  bool shown;       /* a line was drawn: the last one is drawn too */
  uint64_t done;    /* the rows of the last call */
} rc_cli_read_progress;
void rc_cli_read_progress_start(rc_cli_read_progress *p, const char *cmd, bool quiet);
/* an rc_rows_fn (results/rc_store.h) over an rc_cli_read_progress */
void rc_cli_read_rows(void *user, uint64_t done, uint64_t total);
/* the last line ("elapsed") when a line was drawn and the read succeeded (ok);
 * a failed one's live line is cleared */
void rc_cli_read_progress_end(rc_cli_read_progress *p, bool ok);

/* the most --set overrides on one command line */
#define RC_CLI_MAX_SETS 256

/* options every simulation command shares: the file and its overrides */
typedef struct rc_cli_common {
  const char *file;
  const char *sets[RC_CLI_MAX_SETS];
  int n_sets;
} rc_cli_common;

/* take "--set k=v" / "--set=k=v" at argv[*i]; returns 1 taken, 0 not, -1 error
 * (the error, naming what was given, is printed for command cmd) */
int rc_cli_take_set(const char *cmd, rc_cli_common *c, int argc, char **argv, int *i);

/* load, validate (the parameters and the spread: section, as batch) and build:
 * prints the diagnostic and returns the exit code (0 ok) */
int rc_cli_load(const rc_cli_common *c, rc_param_set *set, rc_model *m);

/* one option of a command: the one table that its usage synopsis is printed
 * from, that README's command table is checked against (tests/app/test_cli_docs)
 * and that the shared rule below checks every command line with */
typedef struct rc_cli_opt {
  const char *name;  /* "--samples" */
  const char *arg;   /* placeholder of its value ("N", "mc|lhs|sobol"); NULL: a flag */
  bool many;         /* may be given more than once (--set, --label) */
  bool required;     /* the command needs it (merge --out): shown without brackets */
} rc_cli_opt;

#define RC_CLI_FLAG(name) {(name), NULL, false, false}
#define RC_CLI_VALUE(name, arg) {(name), (arg), false, false}
#define RC_CLI_MANY(name, arg) {(name), (arg), true, false}

/* a command's command line: "railcal CMD OPERANDS [options]" */
typedef struct rc_cli_spec {
  const char *cmd;      /* "batch", "params check" */
  const char *operands; /* "FILE", "SHARD.db...", "[FILE]" (before the options) */
  const rc_cli_opt *opts;
  int n_opts;
} rc_cli_spec;

#define RC_CLI_SPEC(cmd, operands, opts) \
  {(cmd), (operands), (opts), (int)(sizeof(opts) / sizeof(opts)[0])}

/* the one rule of every command line: an option given twice (unless it may
 * repeat) is a usage error naming the option; values of the options are skipped, unknown options are left to the
 * command. With -h/--help anywhere nothing is checked (help wins). Returns 0
 * or 2 (the error printed) */
int rc_cli_check(const rc_cli_spec *s, int argc, char **argv, int first);

/* whether a is -h or --help */
bool rc_cli_is_help(const char *a);

/* a command's help, when a is -h or --help: the synopsis of s, then text, on
 * stdout. Returns whether a asked for it (the command then exits 0) */
bool rc_cli_help(const rc_cli_spec *s, const char *text, const char *a);

/* the synopsis "usage: railcal CMD OPERANDS [--opt ARG]..." wrapped at
 * 92 columns; lead is "usage: " or the indent of a further synopsis */
void rc_cli_synopsis(const rc_cli_spec *s, const char *lead, FILE *out);

/* whether an output path is written in place rather than under a temporary
 * name renamed over it: a path that exists and is not a regular file (a device
 * such as /dev/full or /dev/stdout, a FIFO). Renaming a finished temporary file
 * over such a path would replace the device or pipe with a plain file (as root,
 * even in /dev). */
bool rc_cli_write_in_place(const char *path);

/* an input file of a command (for rc_cli_output_refused): its path as given and
 * what it is ("the parameter file", "the database exported") */
typedef struct rc_cli_input {
  const char *path;
  const char *what;
} rc_cli_input;

/* whether paths a and b name one file (the same device and inode, whatever the
 * names, links or "./" say); false when either does not exist */
bool rc_cli_same_file(const char *a, const char *b);

/* whether path begins with the 16 bytes of an SQLite database ("SQLite format 3\0") */
bool rc_cli_is_sqlite(const char *path);

/* the one check of every file output (option, path) before a command writes it:
 * refused when it is one of the command's n inputs (the same file) or, with
 * refuse_db, an existing SQLite database (a results database is never
 * overwritten). Another existing file is replaced. Returns whether it is refused,
 * the reason (naming the option, the path and why; no command prefix) in why */
bool rc_cli_output_refused(const char *option, const char *path, const rc_cli_input *inputs,
                           int n, bool refuse_db, char *why, size_t size);

/* the files a parameter set came from as inputs of rc_cli_output_refused: the
 * file (what: "the parameter file") and its base: chain (base_what: "a base: file
 * of the parameter file") into in, at most cap; returns how many */
int rc_cli_param_inputs(const rc_param_set *set, const char *what, const char *base_what,
                        rc_cli_input *in, int cap);

/* rc_cli_output_refused for command cmd: 0, or 2 with the reason printed */
int rc_cli_output_check(const char *cmd, const char *option, const char *path,
                        const rc_cli_input *inputs, int n, bool refuse_db);

/* after a sweep (batch, cycle) failed while running (exit 1: a full disk, a write
 * error), what is safe, on stderr, as the interruption says it: "railcal CMD:
 * DONE of PLANNED WHAT are committed in OUT and safe (the batch that failed was
 * rolled back); once there is room, continue with the same command and
 * --resume". Nothing when OUT is no database (it failed before one was made) */
void rc_cli_failure_note(const char *cmd, const char *out, uint64_t done, uint64_t planned,
                         const char *what);

/* a whole decimal number from lo to hi: "", a sign, trailing text and overflow are
 * refused (false, *out untouched) */
bool rc_cli_parse_u64(const char *s, uint64_t lo, uint64_t hi, uint64_t *out);

/* a finite real number from lo to hi (false, *out untouched, otherwise) */
bool rc_cli_parse_double(const char *s, double lo, double hi, double *out);

/* the long commands' Ctrl-C and kill: rc_cli_stop_catch() clears the flag it
 * returns and makes SIGINT and SIGTERM set it, so the sweep or tune stops at its
 * next commit, an export at its next row, a traced sim at its next step; a second
 * signal half a second or more after the first ends the process at once (one
 * sooner is the same stop: timeout(1) signals the process and then its group);
 * rc_cli_stop_release() restores the defaults.
 * rc_cli_stop_code() is the exit code after a stop: 130 (SIGINT), 143 (SIGTERM) */
volatile sig_atomic_t *rc_cli_stop_catch(void);
void rc_cli_stop_release(void);
int rc_cli_stop_code(void);

/* the one line of a trace plot (plot, sim --plot) stopped by Ctrl-C or kill
 * while rc_cli_stop_catch() held: the plots finished (made) are whole, the one
 * being drawn is whole or, gnuplot stopped with it, removed as a failed plot is;
 * returns rc_cli_stop_code() (app/rc_cli_report.c) */
struct rc_plot_list;
int rc_cli_plots_interrupted(const char *cmd, const char *dir, const struct rc_plot_list *made);

/* the test seam RAILCAL_TEST_SIGNAL=SIG@J (docs/testing.md): a sweep (batch,
 * cycle) raises signal SIG on itself once, as it claims job J (the first of a
 * batch; SIGKILL: once the jobs before J are committed), a tune once evaluation
 * J is in its history, so a test stops or kills a run at a known point, not at
 * a time. Unset: 0. Returns 0, or 2
 * (printed, naming the variable) when it is not SIG@J */
int rc_cli_test_signal(const char *cmd, int *sig, uint64_t *job);

/* a command's operand a ("FILE"): an option it does not know, or a second operand
 * ("one `what` only"), is a usage error. Returns 0 (*file set) or 2 (printed) */
int rc_cli_take_operand(const char *cmd, const char *what, const char **file, const char *a);

/* the most worker threads a command takes: 4x the CPUs railcal may use here
 * (omp_get_num_procs: the cores, or what the affinity mask or a Slurm
 * allocation leaves), and never more than RC_CLI_THREADS_MAX */
#define RC_CLI_THREADS_MAX 1024
int rc_cli_threads_bound(void);

/* --threads T of command cmd (text: the value, NULL when missing): a whole
 * number from 1 to rc_cli_threads_bound(). Returns 0 (*threads set) or 2 (a
 * usage error printed naming --threads, the bound and why) */
int rc_cli_parse_threads(const char *cmd, const char *text, int *threads);

/* a plan over Sobol points and its N (plan sobol: the samples; saltelli: the base
 * rows N of the N (d + 2) runs): fewer than 2^30 (GSL's Sobol sequence has 30
 * bits). N came from --samples (file NULL) or from the key sampling.samples of
 * file. Returns 0 (any other plan too), or 2 (printed, naming the option or
 * the key and the largest value allowed) */
int rc_cli_sobol_samples_check(const char *cmd, rc_plan plan, uint64_t n, const char *file);

/* print a usage error ("railcal CMD: what; see railcal CMD --help"), return 2 */
int rc_cli_usage_error(const char *cmd, const char *fmt, ...);

/* the commands; each returns the process exit code */
int rc_cmd_sim(int argc, char **argv);
int rc_cmd_params(int argc, char **argv);
int rc_cmd_bench(int argc, char **argv);
int rc_cmd_batch(int argc, char **argv);
int rc_cmd_export(int argc, char **argv);
int rc_cmd_merge(int argc, char **argv);
int rc_cmd_tune(int argc, char **argv);
int rc_cmd_report(int argc, char **argv);
int rc_cmd_plot(int argc, char **argv);
int rc_cmd_cycle(int argc, char **argv);
int rc_cmd_rare(int argc, char **argv);

#endif

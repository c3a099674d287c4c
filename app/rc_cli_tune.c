/* rc_cli_tune.c - `railcal tune` (docs/tune.md): its options, the outputs it
 * refuses to replace, the stop signals and the exit codes; the calibration, its
 * front and its report are optimize/ (rc_tune_run, rc_tune_front, rc_tune_print). */
#include <float.h>
#include <limits.h>
#include <math.h>
#include <omp.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "app/rc_cli.h"
#include "batch/rc_mpi.h"
#include "batch/rc_summary.h"
#include "optimize/rc_tune_front.h"
#include "optimize/rc_tune_out.h"
#include "optimize/rc_tune_print.h"
#include "optimize/rc_tune_run.h"
#include "results/rc_tune_store.h"

static const rc_cli_opt rc_tune_cli_opts[] = {
    RC_CLI_VALUE("--samples", "N"),
    RC_CLI_VALUE("--algorithm", "NAME"),
    RC_CLI_VALUE("--maxeval", "N"),
    RC_CLI_VALUE("--maxtime", "S"),
    RC_CLI_VALUE("--seed", "S"),
    RC_CLI_VALUE("--validation-samples", "N"),
    RC_CLI_VALUE("--validation-seed", "S"),
    RC_CLI_VALUE("--out", "tuned.yaml"),
    RC_CLI_VALUE("--dcm", "tuned.dcm"),
    RC_CLI_VALUE("--history", "FILE"),
    RC_CLI_VALUE("--db", "results.db"),
    RC_CLI_FLAG("--force"),
    RC_CLI_FLAG("--resume"), /* with --db */
    RC_CLI_VALUE("--threads", "T"),
    RC_CLI_VALUE("--front", "METRIC:STAT"),
    RC_CLI_VALUE("--front-size", "K"), /* with --front or the section's front: */
    RC_CLI_FLAG("--json"),
    RC_CLI_FLAG("--quiet"),
};
static const rc_cli_spec rc_tune_cli_spec = RC_CLI_SPEC("tune", "FILE", rc_tune_cli_opts);

static const char rc_tune_usage[] =
    "\n"
    "Calibrates the controller gains of FILE named in its tune: section (any real\n"
    "controller key of SPEC 5, each within its lower and upper bound) with NLopt:\n"
    "every evaluation of the objective is a batch run of one fixed sample set of the\n"
    "spread: section (common random numbers: the same samples every time, so the\n"
    "objective is deterministic), on all threads; the optimizer is seeded, so a run\n"
    "is reproducible. The objective is the mean, p95 or cvar95 of t_engage (a sample\n"
    "that does not engage counts t_penalty) plus w_blockout times the block-out rate,\n"
    "optionally with the constraint blockout_rate <= max_blockout_rate. The starting\n"
    "and the tuned gains are then both evaluated on a fresh, independent validation\n"
    "set. In the tune: section, constraints: bounds statistics of any metric\n"
    "(constraints: {v_ring: {p99: 0.5 m/s}, E_f: {mean: 90 J}, blockout_rate: {rate: 0}};\n"
    "a bound none removes the base file's) and points: lists further operating points,\n"
    "each a parameter file with its spreads, tuned together under the constraints at\n"
    "every point (points: {cold: {file: cold.yaml, weight: 1}}). See docs/tune.md\n"
    "for every key of the tune: section (`railcal params keys tune`).\n"
    "\n"
    "options (each overrides the tune: section):\n"
    "  --samples N             size of the fixed sample set (tune.samples)\n"
    "  --algorithm NAME        GLOBAL+LOCAL or one NLopt algorithm (tune.algorithm):\n"
    "                          CRS2_LM, ISRES, DIRECT_L (global); BOBYQA, SBPLX,\n"
    "                          NELDERMEAD, NEWUOA_BOUND, COBYLA, AUGLAG(<local>);\n"
    "                          default CRS2_LM+BOBYQA, with max_blockout_rate ISRES+COBYLA\n"
    "  --maxeval N             most evaluations, the start included (tune.maxeval; 0: none)\n"
    "  --maxtime S             most seconds of optimization (tune.maxtime; 0: none)\n"
    "  --seed S                seed of the sample set and of the optimizer (tune.seed,\n"
    "                          tune.optimizer_seed)\n"
    "  --validation-samples N  size of the validation set (tune.validation.samples;\n"
    "                          at least --samples)\n"
    "  --validation-seed S     its seed (tune.validation.seed; not the sample seed)\n"
    "\n"
    "output options:\n"
    "  --out FILE              the tuned overlay (default tuned.yaml): base: FILE and the\n"
    "                          tuned values; `railcal sim/batch/tune` load it\n"
    "  --dcm FILE              ASAM DCM 2.0 file of the tuned values for INCA or CANape\n"
    "                          (default: --out with .dcm)\n"
    "  --history FILE          convergence history CSV, one row per evaluation (default:\n"
    "                          --out without .yaml, plus _history.csv)\n"
    "  --db FILE               also write the run, gains, history and validation into the\n"
    "                          SQLite file (new, or a results database without tune tables)\n"
    "  --force                 replace existing --out, --dcm and --history files: tune's\n"
    "                          own outputs, never an SQLite database, the tuned file\n"
    "                          or its base: files, nor the --db file\n"
    "  --resume                continue the stopped or killed tune in --db (same file,\n"
    "                          options): the uninterrupted run's result\n"
    "  --threads T             worker threads (default: all cores)\n"
    "  --json                  print the result as one JSON object\n"
    "  --front METRIC:STAT     also tune a trade-off front: the objective against that\n"
    "                          constraint, tightened step by step (docs/tune.md)\n"
    "  --front-size K          calibrations on the front (default 5, 2 .. 32)\n"
    "  --quiet                 no progress line\n"
    "  -h, --help              this text\n"
    "\n"
    "Under mpirun / srun every rank evaluates its share of each sample set and rank 0\n"
    "writes and prints: the same results as one process (docs/cluster.md).\n"
    "Progress (stderr): evaluations, best objective, its block-out rate, elapsed time.\n"
    "Ctrl-C (or SIGTERM) stops the optimizer (nlopt_force_stop), validates and writes\n"
    "the best gains so far, and exits with 130 (143); a second Ctrl-C ends at once.\n"

    "exit codes: 0 done, 2 bad input (the message names file, line and key, or the\n"
    "option), 1 a failure while running, 130/143 interrupted.\n";

/* ---- the options ---- */

/* the numeric options: each one's range and usage error */
enum {
  RC_TN_FRONT_SIZE,
  RC_TN_SAMPLES,
  RC_TN_SEED,
  RC_TN_VAL_SAMPLES,
  RC_TN_VAL_SEED,
  RC_TN_MAXEVAL,
  RC_TN_MAXTIME,
  RC_TN_THREADS,
  RC_TN_COUNT
};

typedef struct rc_tune_num_opt {
  const char *name;
  double lo, hi;
  bool whole;        /* a whole number (written as any real: 1e3, 4.0), else seconds */
  const char *error;
} rc_tune_num_opt;

static const rc_tune_num_opt rc_tune_num_opts[RC_TN_COUNT] = {
    [RC_TN_FRONT_SIZE] = {"--front-size", 2, RC_TUNE_FRONT_MAX, true,
                          "--front-size needs a whole number from 2 to 32"},
    [RC_TN_SAMPLES] = {"--samples", 1, 1e9, true,
                       "--samples needs a whole number from 1 to 1000000000"},
    [RC_TN_SEED] = {"--seed", 0, 9007199254740991.0, true,
                    "--seed needs a whole number from 0 to 2^53 - 1"},
    [RC_TN_VAL_SAMPLES] = {"--validation-samples", 1, 1e9, true,
                           "--validation-samples needs a whole number from 1 to 1000000000"},
    [RC_TN_VAL_SEED] = {"--validation-seed", 0, 9007199254740991.0, true,
                        "--validation-seed needs a whole number from 0 to 2^53 - 1"},
    [RC_TN_MAXEVAL] = {"--maxeval", 0, 1e9, true,
                       "--maxeval needs a whole number >= 0 (0: no limit)"},
    [RC_TN_MAXTIME] = {"--maxtime", 0, DBL_MAX, false,
                       "--maxtime needs seconds >= 0 (0: no limit)"},
    [RC_TN_THREADS] = {"--threads", 1, 1024, true, "--threads needs a number from 1 to 1024"},
};

typedef struct rc_tune_opts {
  const char *file, *out, *dcm, *db, *history, *algorithm;
  double num[RC_TN_COUNT];      /* the numeric options (rc_tune_num_opts) */
  bool have[RC_TN_COUNT];       /* ... given */
  bool force, json, quiet, resume;
  const char *front;            /* METRIC:STAT of a constraint, or NULL */
} rc_tune_opts;

/* the numeric option a names, or -1 */
static int rc_tune_num_find(const char *a) {
  for (int k = 0; k < RC_TN_COUNT; k++)
    if (!strcmp(a, rc_tune_num_opts[k].name)) return k;
  return -1;
}

/* the value s of numeric option k into *out */
static bool rc_tune_num_parse(int k, const char *s, double *out) {
  const rc_tune_num_opt *n = &rc_tune_num_opts[k];
  double v;
  if (!rc_cli_parse_double(s, n->lo, n->hi, &v) || (n->whole && v != floor(v))) return false;
  *out = v;
  return true;
}

/* option a with its value (argv[*i + 1]) into o: 1 taken, 0 not an option of
 * this kind, 2 a usage error (printed) */
static int rc_tune_take_value(int argc, char **argv, int *i, rc_tune_opts *o) {
  const char *a = argv[*i];
  bool has_arg = *i + 1 < argc;
  int k = rc_tune_num_find(a);
  if (k == RC_TN_THREADS) {
    int t = 0;
    if (rc_cli_parse_threads("tune", has_arg ? argv[++*i] : NULL, &t)) return 2;
    o->num[k] = t;
    o->have[k] = true;
  } else if (k >= 0) {
    if (!has_arg || !rc_tune_num_parse(k, argv[++*i], &o->num[k]))
      return rc_cli_usage_error("tune", "%s", rc_tune_num_opts[k].error);
    o->have[k] = true;
  } else if (!strcmp(a, "--front")) {
    if (!has_arg || !strchr(argv[*i + 1], ':'))
      return rc_cli_usage_error("tune", "--front needs METRIC:STAT of a constraint of the "
                                "tune: section (E_f:mean, v_ring:p99)");
    o->front = argv[++*i];
  } else if (!strcmp(a, "--algorithm")) {
    if (!has_arg || !argv[*i + 1][0])
      return rc_cli_usage_error("tune", "--algorithm needs a name like CRS2_LM+BOBYQA");
    o->algorithm = argv[++*i];
  } else if (!strcmp(a, "--out") || !strcmp(a, "--dcm") || !strcmp(a, "--db") ||
             !strcmp(a, "--history")) {
    if (!has_arg || !argv[*i + 1][0]) return rc_cli_usage_error("tune", "%s needs a file name", a);
    const char *v = argv[++*i];
    if (!strcmp(a, "--out")) o->out = v;
    if (!strcmp(a, "--dcm")) o->dcm = v;
    if (!strcmp(a, "--db")) o->db = v;
    if (!strcmp(a, "--history")) o->history = v;
  } else {
    return 0;
  }
  return 1;
}

/* the command line into o: -1 to run, else the exit code (0 after --help) */
static int rc_parse_args(int argc, char **argv, rc_tune_opts *o) {
  memset(o, 0, sizeof *o);
  o->out = "tuned.yaml";
  if (rc_cli_check(&rc_tune_cli_spec, argc, argv, 1)) return 2;
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    int taken = 0;
    if (rc_cli_help(&rc_tune_cli_spec, rc_tune_usage, a)) {
      return 0;
    } else if ((taken = rc_tune_take_value(argc, argv, &i, o)) != 0) {
      if (taken == 2) return 2;
    } else if (!strcmp(a, "--force")) {
      o->force = true;
    } else if (!strcmp(a, "--json")) {
      o->json = true;
    } else if (!strcmp(a, "--quiet")) {
      o->quiet = true;
    } else if (!strcmp(a, "--resume")) {
      o->resume = true;
    } else if (!strcmp(a, "--set") || !strncmp(a, "--set=", 6)) {
      return rc_cli_usage_error("tune",
                                "--set is not taken by tune (the tuned overlay must reproduce "
                                "the run from files alone): write the overrides into a file "
                                "with base: %s",
                                o->file ? o->file : "FILE");
    } else if (a[0] == '-') {
      return rc_cli_usage_error("tune", "unknown option '%s'", a);
    } else if (!o->file) {
      o->file = a;
    } else {
      return rc_cli_usage_error("tune", "one parameter file only ('%s' and '%s')", o->file, a);
    }
  }
  if (!o->file) return rc_cli_usage_error("tune", "no parameter file given");
  if (o->resume && !o->db)
    return rc_cli_usage_error("tune", "--resume needs --db FILE: the database of the tune to "
                              "continue");
  return -1;
}

/* the command-line options into the spec, each recorded as the origin */
static void rc_apply_opts(const rc_tune_opts *o, rc_tune_spec *s) {
  if (o->have[RC_TN_SAMPLES]) {
    s->samples = (int64_t)o->num[RC_TN_SAMPLES];
    rc_tune_spec_set_origin(s, RC_TK_SAMPLES, "--samples");
  }
  if (o->have[RC_TN_SEED]) {
    s->seed = (int64_t)o->num[RC_TN_SEED];
    s->optimizer_seed = (int64_t)o->num[RC_TN_SEED];
    rc_tune_spec_set_origin(s, RC_TK_SEED, "--seed");
    rc_tune_spec_set_origin(s, RC_TK_OPTIMIZER_SEED, "--seed");
    /* a validation seed derived from the old seed follows the new one */
    if (!s->where[RC_TK_VAL_SEED][0]) s->val_seed = -1;
  }
  if (o->have[RC_TN_MAXEVAL]) {
    s->maxeval = (int)o->num[RC_TN_MAXEVAL];
    rc_tune_spec_set_origin(s, RC_TK_MAXEVAL, "--maxeval");
  }
  if (o->have[RC_TN_MAXTIME]) {
    s->maxtime = o->num[RC_TN_MAXTIME];
    rc_tune_spec_set_origin(s, RC_TK_MAXTIME, "--maxtime");
  }
  if (o->algorithm) {
    snprintf(s->algorithm, sizeof s->algorithm, "%s", o->algorithm);
    rc_tune_spec_set_origin(s, RC_TK_ALGORITHM, "--algorithm");
  }
  if (o->have[RC_TN_VAL_SAMPLES]) {
    s->val_samples = (int64_t)o->num[RC_TN_VAL_SAMPLES];
    rc_tune_spec_set_origin(s, RC_TK_VAL_SAMPLES, "--validation-samples");
  }
  if (o->have[RC_TN_VAL_SEED]) {
    s->val_seed = (int64_t)o->num[RC_TN_VAL_SEED];
    rc_tune_spec_set_origin(s, RC_TK_VAL_SEED, "--validation-seed");
  }
}

/* ---- the outputs ---- */

/* path with a trailing .yaml/.yml replaced by suffix */
static void rc_derived(const char *path, const char *suffix, char *buf, size_t size) {
  size_t n = strlen(path);
  if (n > 5 && !strcmp(path + n - 5, ".yaml"))
    n -= 5;
  else if (n > 4 && !strcmp(path + n - 4, ".yml"))
    n -= 4;
  snprintf(buf, size, "%.*s%s", (int)n, path, suffix);
}

/* the directory an output is written into (under a temporary name, renamed
 * into place): it must exist and be writable, else refused before any work */
static int rc_check_output_dir(const char *path, const char *option) {
  char dir[PATH_MAX];
  struct stat sb;
  rc_tune_dirname(path, dir, sizeof dir);
  const char *why = NULL;
  if (stat(dir, &sb) != 0)
    why = "no such directory";
  else if (!S_ISDIR(sb.st_mode))
    why = "not a directory";
  else if (access(dir, W_OK | X_OK) != 0)
    why = "the directory is not writable";
  if (!why) return 0;
  fprintf(stderr, "railcal tune: %s %s: %s: %s; expected a file in an existing, writable "
          "directory\n", option, path, dir, why);
  return 2;
}

/* an output that may not be replaced: refuse it before any work is done. Never
 * the tuned file or one of its base: files; never an existing SQLite database
 * (tune's own outputs, overlay, DCM and history, are text: --force replaces
 * those, never a sweep's or another tune's database given by a slip); --db,
 * which tune adds its tables to (or resumes), only never an input */
static int rc_check_output(const char *path, const char *option, bool force,
                           const rc_param_set *set) {
  struct stat a;
  if (rc_check_output_dir(path, option)) return 2;
  rc_cli_input in[sizeof set->files / sizeof set->files[0]];
  int n = rc_cli_param_inputs(set, "the tuned parameter file",
                              "a base: file of the tuned parameter file", in,
                              (int)(sizeof in / sizeof in[0]));
  if (rc_cli_output_check("tune", option, path, in, n, strcmp(option, "--db") != 0)) return 2;
  if (stat(path, &a) != 0) return 0;
  if (force) return 0;
  fprintf(stderr, "railcal tune: %s %s exists; expected a new file name (or --force to replace "
          "it)\n", option, path);
  return 2;
}

/* the outputs, the front's files included: refused before any work when they exist */
static int rc_check_outputs(const rc_tune_opts *o, const rc_tune_front *f, const char *dcm_path,
                            const char *history_path, const rc_param_set *set) {
  int code;
  if (!strcmp(o->out, dcm_path) || !strcmp(o->out, history_path) ||
      !strcmp(dcm_path, history_path))
    return rc_cli_usage_error("tune", "--out, --dcm and --history must be three different files");
  if ((code = rc_check_output(o->out, "--out", o->force, set)) ||
      (code = rc_check_output(dcm_path, "--dcm", o->force, set)) ||
      (code = rc_check_output(history_path, "--history", o->force, set)))
    return code;
  if (o->db && (code = rc_check_output(o->db, "--db", true, set))) return code;
  for (int i = 1; f->name && i <= f->k; i++) {
    char fp[4200];
    rc_tune_front_path(o->out, i, fp, sizeof fp);
    if ((code = rc_check_output(fp, "--out", o->force, set))) return code;
    rc_tune_front_path(dcm_path, i, fp, sizeof fp);
    if ((code = rc_check_output(fp, "--dcm", o->force, set))) return code;
  }
  return 0;
}

/* a --db this run created and could not even set up: removed again (no
 * database left as if it held a run) */
static void rc_discard_db(const char *db) {
  static const char *const side[] = {"", "-wal", "-shm", "-journal"};
  char name[PATH_MAX + 16];
  for (int k = 0; k < 4; k++) {
    snprintf(name, sizeof name, "%s%s", db, side[k]);
    unlink(name);
  }
}

/* ---- the ranks ---- */

/* rank 0's exit code on every rank (under MPI; rank 0 decided alone) */
static int rc_rank0_code(int code) {
  double v = rc_mpi_rank() == 0 ? (double)code : -INFINITY;
  rc_mpi_max(&v, 1);
  return (int)v;
}

/* "rank 0 (host): " under MPI, else "": who failed while running (rank 0 writes) */
static const char *rc_rank0_text(char *buf, size_t size) {
  char host[64] = "";
  buf[0] = '\0';
  if (rc_mpi_size() > 1 && gethostname(host, sizeof host - 1) == 0)
    snprintf(buf, size, "rank 0 (%s): ", host);
  return buf;
}

/* ---- the command ---- */

/* the parameters, the spreads and the tune: section with the options, the same
 * on every rank; 0 or the exit code (the error printed by rank 0) */
static int rc_tune_setup(const rc_tune_opts *o, bool talk, rc_tune_job **job) {
  rc_diag diag = {{0}};
  rc_status st = rc_tune_job_load(job, o->file, &diag);
  if (st == RC_OK) {
    rc_apply_opts(o, (*job)->spec);
    st = rc_tune_job_prepare(*job, &diag);
  }
  if (rc_mpi_size() > 1) {
    /* every rank loaded the same job (a different file on a node stops it) */
    char fp[32] = "";
    if (st == RC_OK) rc_tune_job_fingerprint(*job, fp, sizeof fp);
    rc_diag all = {{0}};
    st = rc_mpi_agree(st, &diag, fp, &all);
    diag = all;
  }
  if (st == RC_OK) return 0;
  if (talk) fprintf(stderr, "railcal: %s\n", diag.msg[0] ? diag.msg : rc_status_name(st));
  return rc_status_exit_code(st);
}

/* a write that failed (a full disk): what is safe, and the way on. The history
 * and the outputs are moved into place only once complete, so none is left to
 * refuse the same command run again */
static void rc_tune_write_note(const rc_tune_opts *o, const rc_tune_outcome *r) {
  /* the tune's tables exist once its setup is done (a resume's: before) */
  bool kept = o->db && rc_cli_is_sqlite(o->db) && (o->resume || r->failed_at != RC_TUNE_AT_SETUP);
  if (kept)
    fprintf(stderr,
            "railcal tune: %d evaluation%s committed in %s and safe (no history or output "
            "file was left); once there is room (or the error is mended), continue with the "
            "same command and --resume\n",
            r->committed, r->committed == 1 ? " is" : "s are", o->db);
  else
    fprintf(stderr,
            "railcal tune: %s (no history or output file was left); once there is room (or "
            "the error is mended), run the same command again\n",
            o->db ? "no evaluation was done yet"
                  : "without --db nothing was kept to resume from (give --db FILE to make a "
                    "tune resumable)");
}

/* the exit code of a failed run (the error printed by rank 0) */
static int rc_tune_failed(rc_status st, const rc_tune_outcome *r, const rc_diag *diag,
                          const rc_tune_opts *o, bool talk, volatile sig_atomic_t *stop) {
  char who[96];
  if (talk)
    fprintf(stderr, "railcal tune: %s%s\n",
            r->failed_at == RC_TUNE_AT_SETUP ? "" : rc_rank0_text(who, sizeof who), diag->msg);
  if (talk && st == RC_ERR_WRITE) rc_tune_write_note(o, r);
  if (r->failed_at == RC_TUNE_AT_SETUP) return rc_status_exit_code(st);
  if (r->failed_at == RC_TUNE_AT_OPTIMIZER)
    return !strcmp(r->status, "interrupted") ? (*stop ? rc_cli_stop_code() : 1)
                                             : rc_status_exit_code(st);
  return 1;
}

/* the run and, with the stop signals caught, its exit code when it failed
 * (0: it ran) */
static int rc_tune_run(rc_tune_job *job, const rc_tune_opts *o, bool talk, rc_tune_outcome *r) {
  rc_diag diag = {{0}};
  volatile sig_atomic_t *stop = rc_cli_stop_catch();
  job->stop = stop;
  /* a --db this run creates and cannot even set up is removed again; one with
   * committed evaluations stays */
  struct stat db_sb;
  bool db_new = o->db && talk && lstat(o->db, &db_sb) != 0;
  rc_status st = rc_tune_job_run(job, r, &diag);
  /* only the file this run made: a second tune that lost the race for a new
   * --db, or was refused over an old -wal, removes nothing (the winner's file
   * stays) */
  if (st != RC_OK && db_new && r->failed_at != RC_TUNE_AT_RUN && rc_tune_store_made(o->db))
    rc_discard_db(o->db);
  rc_cli_stop_release();
  return st == RC_OK ? 0 : rc_tune_failed(st, r, &diag, o, talk, stop);
}

/* the trade-off front after the first calibration: 0 or the exit code */
static int rc_tune_run_front(rc_tune_job *job, const rc_tune_outcome *r, bool talk,
                             rc_tune_front *f) {
  rc_diag diag = {{0}};
  /* a constraint that does not bind at the first calibration gives a flat front */
  if (!rc_tune_front_judge(job->spec, &r->sum, f) && talk)
    fprintf(stderr, "railcal tune: warning: %s\n", f->warning);
  if (rc_tune_job_front(job, r, f, &diag) == RC_OK) return 0;
  char who[96];
  if (talk)
    fprintf(stderr, "railcal tune: %sthe front: %s\n", rc_rank0_text(who, sizeof who), diag.msg);
  return 1;
}

/* the headline of a stopped tune: what was written and how to resume */
static void rc_tune_stopped(const rc_tune_opts *o, const rc_tune_outcome *r, int argc,
                            char **argv) {
  fprintf(stderr, "railcal tune: interrupted after %d evaluation%s: wrote the best gains so far "
          "(evaluation %d)\n", r->res.evaluations, r->res.evaluations == 1 ? "" : "s",
          r->best_eval);
  if (!o->db) {
    fputs("railcal tune: without --db nothing was kept to resume from (give --db FILE to make "
          "a tune resumable)\n", stderr);
    return;
  }
  /* the same command line with --resume */
  char cmd[8192] = "";
  rc_shell_word(cmd, sizeof cmd, rc_cli_exe);
  for (int i = 0; i < argc; i++) {
    size_t n = strlen(cmd);
    snprintf(cmd + n, sizeof cmd - n, " ");
    rc_shell_word(cmd, sizeof cmd, argv[i]);
  }
  size_t n = strlen(cmd);
  if (!o->resume) snprintf(cmd + n, sizeof cmd - n, " --resume");
  fprintf(stderr, "railcal tune: its %d evaluation%s are committed in %s; resume: %s\n",
          r->res.evaluations, r->res.evaluations == 1 ? "" : "s", o->db, cmd);
}

static int rc_cmd_tune_ranks(int argc, char **argv);

int rc_cmd_tune(int argc, char **argv) {
  /* under mpirun / srun: every rank evaluates its share; otherwise one process */
  rc_mpi_init(NULL, NULL);
  int code = rc_cmd_tune_ranks(argc, argv);
  rc_mpi_finalize();
  return code;
}

static int rc_cmd_tune_ranks(int argc, char **argv) {
  bool talk = rc_mpi_rank() == 0;   /* rank 0 prints, the others stay silent */
  rc_tune_opts o;
  int code = rc_parse_args(argc, argv, &o);
  if (code >= 0) return code;
  rc_tune_job *job = NULL;
  rc_tune_front *front = malloc(sizeof *front);
  rc_diag diag = {{0}};
  char dcm_path[4096], history_path[4096];
  if (!front) {
    fputs("railcal tune: out of memory\n", stderr);
    return 1;
  }
  if ((code = rc_tune_setup(&o, talk, &job))) goto cleanup;

  /* --front (or the section's front:): one of the constraints */
  int k = o.have[RC_TN_FRONT_SIZE] ? (int)o.num[RC_TN_FRONT_SIZE] : 0;
  if (rc_tune_front_resolve(job->spec, job->file, o.front, k, front, &diag) != RC_OK) {
    if (talk) fprintf(stderr, "railcal tune: %s\n", diag.msg);
    code = 2;
    goto cleanup;
  }

  /* the outputs: refused before any work when they exist */
  if (o.dcm)
    snprintf(dcm_path, sizeof dcm_path, "%s", o.dcm);
  else
    rc_derived(o.out, ".dcm", dcm_path, sizeof dcm_path);
  if (o.history)
    snprintf(history_path, sizeof history_path, "%s", o.history);
  else
    rc_derived(o.out, "_history.csv", history_path, sizeof history_path);
  /* a resume writes this tune's outputs again from the start */
  if (o.resume) o.force = true;
  code = rc_rank0_code(talk ? rc_check_outputs(&o, front, dcm_path, history_path, job->set) : 0);
  if (code) goto cleanup;

  job->out = o.out;
  job->dcm = dcm_path;
  job->history = history_path;
  job->db = o.db;
  job->force = o.force;
  job->resume = o.resume;
  job->threads = o.have[RC_TN_THREADS] ? (int)o.num[RC_TN_THREADS] : omp_get_num_procs();
  job->progress = o.quiet || !talk ? NULL : stderr;
  job->progress_tty = isatty(STDERR_FILENO);
  job->on_start = !o.quiet && !o.json && talk ? rc_tune_print_banner : NULL;
  job->user = stderr;
  job->exe = rc_cli_exe;
  job->version = RAILCAL_VERSION;
  if ((code = rc_cli_test_signal("tune", &job->raise_signal, &job->raise_at))) goto cleanup;

  rc_tune_outcome r;
  if ((code = rc_tune_run(job, &o, talk, &r))) goto cleanup;
  bool with_front = front->name && !r.stopped;
  if (with_front && (code = rc_tune_run_front(job, &r, talk, front))) goto cleanup;
  if (talk && o.json)
    rc_tune_print_json(stdout, job, &r, with_front ? front : NULL);
  else if (talk)
    rc_tune_print_text(stdout, job, &r, with_front ? front : NULL);
  fflush(stdout);
  code = 0;
  if (r.stopped) {
    if (talk) rc_tune_stopped(&o, &r, argc, argv);
    code = rc_cli_stop_code();
  }

cleanup:
  rc_tune_job_free(job);
  free(front);
  return code;
}

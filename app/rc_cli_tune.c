/* rc_cli_tune.c - `railcal tune`: NLopt calibration of the TCU gains over a
 * fixed sample set, validated on an independent one (docs/tune.md). */
#include <errno.h>
#include <math.h>
#include <omp.h>
#include <signal.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <limits.h>
#include <unistd.h>

#include "app/rc_cli.h"
#include "batch/rc_mpi.h"
#include "optimize/rc_tune_run.h"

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
    RC_CLI_VALUE("--threads", "T"),
    RC_CLI_VALUE("--front", "METRIC:STAT"),
    {"--front-size", "K", false, "--front", false},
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
    "  --force                 replace existing --out, --dcm and --history files (never\n"
    "                          the --db file)\n"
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

static volatile sig_atomic_t rc_tune_signal = 0;

static void rc_on_signal(int sig) {
  rc_tune_signal = sig;
  /* a second signal ends the process at once */
  signal(sig, SIG_DFL);
}

static bool rc_parse_whole(const char *s, double lo, double hi, double *out) {
  char *end;
  errno = 0;
  double v = strtod(s, &end);
  if (errno || *end || end == s || v != floor(v) || !(v >= lo && v <= hi)) return false;
  *out = v;
  return true;
}

static bool rc_parse_seconds(const char *s, double *out) {
  char *end;
  errno = 0;
  double v = strtod(s, &end);
  if (errno || *end || end == s || !(v >= 0) || !isfinite(v)) return false;
  *out = v;
  return true;
}

/* path with a trailing .yaml/.yml replaced by suffix */
static void rc_derived(const char *path, const char *suffix, char *buf, size_t size) {
  size_t n = strlen(path);
  if (n > 5 && !strcmp(path + n - 5, ".yaml"))
    n -= 5;
  else if (n > 4 && !strcmp(path + n - 4, ".yml"))
    n -= 4;
  snprintf(buf, size, "%.*s%s", (int)n, path, suffix);
}

/* ---- printing ---- */

static void rc_print_figures(const char *set, const char *gains, const rc_tune_figures *f) {
  char obj[32] = "-", mean[32] = "-", p95[32] = "-", rate[96] = "-";
  if (isfinite(f->objective)) snprintf(obj, sizeof obj, "%.6g s", f->objective);
  if (isfinite(f->mean_t_engage)) snprintf(mean, sizeof mean, "%.5g ms", 1e3 * f->mean_t_engage);
  if (isfinite(f->p95_t_engage)) snprintf(p95, sizeof p95, "%.5g ms", 1e3 * f->p95_t_engage);
  if (isfinite(f->blockout_rate))
    snprintf(rate, sizeof rate, "%.3f %% (%.3f .. %.3f %%)", 100 * f->blockout_rate,
             100 * f->blockout_lo, 100 * f->blockout_hi);
  printf("  %-11s %-7s %7lld %7lld %13s %13s %13s   %s%s\n", set, gains, (long long)f->n,
         (long long)f->engaged, obj, mean, p95, rate, f->infeasible ? "  (infeasible)" : "");
}

static void rc_json_figures(FILE *out, const rc_tune_figures *f, const char *plan, int64_t seed) {
  fprintf(out, "{\"n\": %lld, \"seed\": %lld, \"plan\": ", (long long)f->n, (long long)seed);
  rc_json_string(out, plan);
  fprintf(out, ", \"engaged\": %lld, \"blockouts\": %lld, \"objective\": ",
          (long long)f->engaged, (long long)f->blockouts);
  rc_json_number(out, f->objective);
  fputs(", \"mean_t_engage\": ", out);
  rc_json_number(out, f->mean_t_engage);
  fputs(", \"p95_t_engage\": ", out);
  rc_json_number(out, f->p95_t_engage);
  fputs(", \"blockout_rate\": ", out);
  rc_json_number(out, f->blockout_rate);
  fputs(", \"blockout_ci\": [", out);
  rc_json_number(out, f->blockout_lo);
  fputs(", ", out);
  rc_json_number(out, f->blockout_hi);
  fputs("]", out);
  if (f->n_con > 0) {
    fputs(", \"constraints\": [", out);
    for (int k = 0; k < f->n_con; k++) {
      fputs(k ? ", {\"value\": " : "{\"value\": ", out);
      rc_json_number(out, f->con_value[k]);
      fputs(", \"margin\": ", out);
      rc_json_number(out, f->con_margin[k]);
      fprintf(out, ", \"ok\": %s}", f->con_ok[k] ? "true" : "false");
    }
    fprintf(out, "], \"constraints_ok\": %s", f->con_all_ok ? "true" : "false");
  }
  fputs("}", out);
}

/* the synchronization check's figures (SI) as JSON members, after a '{' */
static void rc_json_sync(FILE *out, const rc_tune_sync *c) {
  fprintf(out, "\"feasible\": %s, \"reason\": ", c->feasible ? "true" : "false");
  rc_json_string(out, c->reason);
  fputs(", \"drag\": ", out);
  rc_json_number(out, c->T_drag);
  fputs(", \"cone_max\": ", out);
  rc_json_number(out, c->T_cone);
  fputs(", \"clutch_drag\": ", out);
  rc_json_number(out, c->T_clutch);
  fputs(", \"other_drag\": ", out);
  rc_json_number(out, c->T_other);
  fputs(", \"current\": ", out);
  rc_json_number(out, c->I_most);
  fputs(", \"current_from\": ", out);
  rc_json_string(out, c->I_from ? c->I_from : "");
  fputs(", \"pressure\": ", out);
  rc_json_number(out, c->p);
  fputs(", \"force\": ", out);
  rc_json_number(out, c->F);
  fputs(", \"mu_c\": ", out);
  rc_json_number(out, c->mu_c);
  fputs(", \"w_sync\": ", out);
  rc_json_number(out, c->w_sync);
}

/* "v_ring p99 <= 0.5 m/s" */
static void rc_con_label(const rc_tune_constraint *c, char *buf, size_t size) {
  snprintf(buf, size, "%s %s <= %s", rc_tune_metric_names[c->metric],
           rc_tune_cstat_names[c->stat], c->text);
}

/* the constraints the tuned gains meet on the sample set and break on the
 * validation set: true when there is none */
static bool rc_validated(const rc_tune_summary *s) {
  for (int k = 0; k < s->in_after.n_con; k++)
    if (s->in_after.con_ok[k] && !s->val_after.con_ok[k]) return false;
  return true;
}

/* ---- the command ---- */

typedef struct rc_tune_opts {
  const char *file, *out, *dcm, *db, *history, *algorithm;
  double samples, seed, maxeval, maxtime, val_samples, val_seed;
  bool have_samples, have_seed, have_maxeval, have_maxtime, have_val_samples, have_val_seed;
  int threads;
  bool force, json, quiet;
  const char *front;            /* METRIC:STAT of a constraint, or NULL */
  double front_size;
  bool have_front_size;
} rc_tune_opts;

/* the front of this run, for the printers (NULL: none) */
static const rc_tune_front_point *rc_front_pts;
static int rc_front_k, rc_front_con;
/* the front's constraint does not bind at its first calibration: the warning */
static char rc_front_warning[640];

static int rc_parse_args(int argc, char **argv, rc_tune_opts *o) {
  memset(o, 0, sizeof *o);
  o->out = "tuned.yaml";
  o->front_size = 5;
  o->threads = omp_get_num_procs();
  if (rc_cli_check(&rc_tune_cli_spec, argc, argv, 1)) return 2;
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    bool has_arg = i + 1 < argc;
    double v = 0;
    if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
      rc_cli_synopsis(&rc_tune_cli_spec, "usage: ", stdout);
      fputs(rc_tune_usage, stdout);
      return 0;
    } else if (!strcmp(a, "--front")) {
      if (!has_arg || !strchr(argv[i + 1], ':'))
        return rc_cli_usage_error("tune", "--front needs METRIC:STAT of a constraint of the "
                                  "tune: section (E_f:mean, v_ring:p99)");
      o->front = argv[++i];
    } else if (!strcmp(a, "--front-size")) {
      if (!has_arg || !rc_parse_whole(argv[++i], 2, RC_TUNE_FRONT_MAX, &o->front_size))
        return rc_cli_usage_error("tune", "--front-size needs a whole number from 2 to 32");
      o->have_front_size = true;
    } else if (!strcmp(a, "--samples")) {
      if (!has_arg || !rc_parse_whole(argv[++i], 1, 1e9, &o->samples))
        return rc_cli_usage_error("tune", "--samples needs a whole number from 1 to 1000000000");
      o->have_samples = true;
    } else if (!strcmp(a, "--seed")) {
      if (!has_arg || !rc_parse_whole(argv[++i], 0, 9007199254740991.0, &o->seed))
        return rc_cli_usage_error("tune", "--seed needs a whole number from 0 to 2^53 - 1");
      o->have_seed = true;
    } else if (!strcmp(a, "--validation-samples")) {
      if (!has_arg || !rc_parse_whole(argv[++i], 1, 1e9, &o->val_samples))
        return rc_cli_usage_error("tune", "--validation-samples needs a whole number from 1 to "
                                  "1000000000");
      o->have_val_samples = true;
    } else if (!strcmp(a, "--validation-seed")) {
      if (!has_arg || !rc_parse_whole(argv[++i], 0, 9007199254740991.0, &o->val_seed))
        return rc_cli_usage_error("tune",
                                  "--validation-seed needs a whole number from 0 to 2^53 - 1");
      o->have_val_seed = true;
    } else if (!strcmp(a, "--maxeval")) {
      if (!has_arg || !rc_parse_whole(argv[++i], 0, 1e9, &o->maxeval))
        return rc_cli_usage_error("tune", "--maxeval needs a whole number >= 0 (0: no limit)");
      o->have_maxeval = true;
    } else if (!strcmp(a, "--maxtime")) {
      if (!has_arg || !rc_parse_seconds(argv[++i], &o->maxtime))
        return rc_cli_usage_error("tune", "--maxtime needs seconds >= 0 (0: no limit)");
      o->have_maxtime = true;
    } else if (!strcmp(a, "--threads")) {
      if (!has_arg || !rc_parse_whole(argv[++i], 1, 1024, &v))
        return rc_cli_usage_error("tune", "--threads needs a number from 1 to 1024");
      o->threads = (int)v;
    } else if (!strcmp(a, "--algorithm")) {
      if (!has_arg || !argv[i + 1][0])
        return rc_cli_usage_error("tune", "--algorithm needs a name like CRS2_LM+BOBYQA");
      o->algorithm = argv[++i];
    } else if (!strcmp(a, "--out") || !strcmp(a, "--dcm") || !strcmp(a, "--db") ||
               !strcmp(a, "--history")) {
      if (!has_arg || !argv[i + 1][0]) return rc_cli_usage_error("tune", "%s needs a file name", a);
      const char *v2 = argv[++i];
      if (!strcmp(a, "--out")) o->out = v2;
      if (!strcmp(a, "--dcm")) o->dcm = v2;
      if (!strcmp(a, "--db")) o->db = v2;
      if (!strcmp(a, "--history")) o->history = v2;
    } else if (!strcmp(a, "--force")) {
      o->force = true;
    } else if (!strcmp(a, "--json")) {
      o->json = true;
    } else if (!strcmp(a, "--quiet")) {
      o->quiet = true;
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
  return -1;
}

/* the command-line options into the spec, each recorded as the origin */
static void rc_apply_opts(const rc_tune_opts *o, rc_tune_spec *s) {
  if (o->have_samples) {
    s->samples = (int64_t)o->samples;
    rc_tune_spec_set_origin(s, RC_TK_SAMPLES, "--samples");
  }
  if (o->have_seed) {
    s->seed = (int64_t)o->seed;
    s->optimizer_seed = (int64_t)o->seed;
    rc_tune_spec_set_origin(s, RC_TK_SEED, "--seed");
    rc_tune_spec_set_origin(s, RC_TK_OPTIMIZER_SEED, "--seed");
    /* a validation seed derived from the old seed follows the new one */
    if (!s->where[RC_TK_VAL_SEED][0]) s->val_seed = -1;
  }
  if (o->have_maxeval) {
    s->maxeval = (int)o->maxeval;
    rc_tune_spec_set_origin(s, RC_TK_MAXEVAL, "--maxeval");
  }
  if (o->have_maxtime) {
    s->maxtime = o->maxtime;
    rc_tune_spec_set_origin(s, RC_TK_MAXTIME, "--maxtime");
  }
  if (o->algorithm) {
    snprintf(s->algorithm, sizeof s->algorithm, "%s", o->algorithm);
    rc_tune_spec_set_origin(s, RC_TK_ALGORITHM, "--algorithm");
  }
  if (o->have_val_samples) {
    s->val_samples = (int64_t)o->val_samples;
    rc_tune_spec_set_origin(s, RC_TK_VAL_SAMPLES, "--validation-samples");
  }
  if (o->have_val_seed) {
    s->val_seed = (int64_t)o->val_seed;
    rc_tune_spec_set_origin(s, RC_TK_VAL_SEED, "--validation-seed");
  }
}

/* an output that may not be replaced: refuse it before any work is done */
static int rc_check_output(const char *path, const char *option, bool force, const char *input) {
  struct stat a, b;
  if (stat(path, &a) != 0) return 0;
  if (stat(input, &b) == 0 && a.st_dev == b.st_dev && a.st_ino == b.st_ino) {
    fprintf(stderr, "railcal tune: %s %s is the tuned parameter file itself; expected another "
            "file name\n", option, path);
    return 2;
  }
  if (force) return 0;
  fprintf(stderr, "railcal tune: %s %s exists; expected a new file name (or --force to replace "
          "it)\n", option, path);
  return 2;
}

/* "3 ranks x " under MPI, else "" */
static const char *rc_ranks_text(void) {
  static char buf[32];
  buf[0] = '\0';
  if (rc_mpi_size() > 1) snprintf(buf, sizeof buf, "%d ranks x ", rc_mpi_size());
  return buf;
}

/* "rank 0 (host): " under MPI, else "": who failed while running (rank 0 writes) */
static const char *rc_rank0_text(void) {
  static char buf[96];
  char host[64] = "";
  buf[0] = '\0';
  if (rc_mpi_size() > 1 && gethostname(host, sizeof host - 1) == 0)
    snprintf(buf, sizeof buf, "rank 0 (%s): ", host);
  return buf;
}

/* the banner, once the sample sets are built */
static void rc_on_start(void *user, const rc_tune_job *job) {
  (void)user;
  const rc_tune_spec *spec = job->spec;
  fprintf(stderr,
          "railcal tune %s: %d tunables, %s, %s of t_engage over %lld samples (%s, seed %lld), "
          "%s%d threads\n",
          job->file, spec->n, rc_tune_job_algorithm(job), rc_tune_stat_names[spec->objective],
          (long long)spec->samples, rc_plan_names[spec->plan], (long long)spec->seed,
          rc_ranks_text(), job->threads);
}

static void rc_print_json(const rc_tune_job *job, const rc_tune_outcome *r) {
  const rc_tune_spec *spec = job->spec;
  FILE *out = stdout;
  fputs("{\"file\": ", out);
  rc_json_string(out, job->file);
  fputs(", \"algorithm\": ", out);
  rc_json_string(out, rc_tune_job_algorithm(job));
  fputs(", \"objective_kind\": ", out);
  rc_json_string(out, rc_tune_stat_names[spec->objective]);
  fputs(", \"t_penalty\": ", out);
  rc_json_number(out, spec->t_penalty);
  fputs(", \"w_blockout\": ", out);
  rc_json_number(out, spec->w_blockout);
  fputs(", \"max_blockout_rate\": ", out);
  rc_json_number(out, spec->has_max_blockout ? spec->max_blockout_rate : NAN);
  fputs(", \"status\": ", out);
  rc_json_string(out, r->status);
  fputs(", \"reason\": ", out);
  rc_json_string(out, r->res.reason);
  fprintf(out, ", \"evaluations\": %d, \"wall_time\": ", r->res.evaluations);
  rc_json_number(out, r->res.wall);
  fputs(", \"validation_time\": ", out);
  rc_json_number(out, r->t_val);
  fprintf(out, ", \"threads\": %d, \"best_eval\": %d", job->threads, r->best_eval);
  if (rc_mpi_size() > 1) fprintf(out, ", \"ranks\": %d", rc_mpi_size());
  fputs(", \"tunables\": [", out);
  for (int i = 0; i < spec->n; i++) {
    const rc_param_info *info = &rc_param_infos[spec->t[i].id];
    fputs(i ? ", {\"key\": " : "{\"key\": ", out);
    rc_json_string(out, info->path);
    fputs(", \"unit\": ", out);
    rc_json_string(out, info->unit);
    fputs(", \"lower\": ", out);
    rc_json_number(out, spec->t[i].lower);
    fputs(", \"upper\": ", out);
    rc_json_number(out, spec->t[i].upper);
    fputs(", \"start\": ", out);
    rc_json_number(out, r->start[i]);
    fputs(", \"tuned\": ", out);
    rc_json_number(out, r->tuned[i]);
    int ab = rc_tune_at_bound(r->tuned[i], spec->t[i].lower, spec->t[i].upper);
    rc_tune_state ts = rc_tune_state_of(spec->t[i].id);
    int64_t ran = r->sum.in_after.visits[ts];
    fprintf(out, ", \"at_bound\": %s, \"state\": \"%s\", \"samples_in_state\": %lld, "
            "\"identified\": %s}",
            ab < 0 ? "\"lower\"" : ab > 0 ? "\"upper\"" : "null", rc_tune_state_names[ts],
            (long long)ran, ran > 0 ? "true" : "false");
  }
  for (int pass = 0; pass < 2; pass++) {
    fputs(pass ? "}, \"tuned\": {" : "], \"start\": {", out);
    for (int i = 0; i < spec->n; i++) {
      if (i) fputs(", ", out);
      rc_json_string(out, rc_param_infos[spec->t[i].id].path);
      fputs(": ", out);
      rc_json_number(out, pass ? r->tuned[i] : r->start[i]);
    }
  }
  const char *tp = rc_plan_names[spec->plan], *vp = rc_plan_names[spec->val_plan];
  if (spec->n_con > 0) {
    fputs("}, \"constraints\": [", out);
    for (int k = 0; k < spec->n_con; k++) {
      const rc_tune_constraint *c = &spec->con[k];
      char label[160];
      rc_con_label(c, label, sizeof label);
      fputs(k ? ", {\"metric\": " : "{\"metric\": ", out);
      rc_json_string(out, rc_tune_metric_names[c->metric]);
      fputs(", \"stat\": ", out);
      rc_json_string(out, rc_tune_cstat_names[c->stat]);
      fputs(", \"unit\": ", out);
      rc_json_string(out, rc_tune_metric_units[c->metric]);
      fputs(", \"bound\": ", out);
      rc_json_number(out, c->bound);
      fputs(", \"label\": ", out);
      rc_json_string(out, label);
      fputs("}", out);
    }
    fprintf(out, "], \"validated\": %s", rc_validated(&r->sum) ? "true" : "false");
    fputs(", \"in_sample\": {\"before\": ", out);
  } else {
    fputs("}, \"in_sample\": {\"before\": ", out);
  }
  rc_json_figures(out, &r->sum.in_before, tp, spec->seed);
  fputs(", \"after\": ", out);
  rc_json_figures(out, &r->sum.in_after, tp, spec->seed);
  fputs("}, \"validation\": {\"before\": ", out);
  rc_json_figures(out, &r->sum.val_before, vp, spec->val_seed);
  fputs(", \"after\": ", out);
  rc_json_figures(out, &r->sum.val_after, vp, spec->val_seed);
  if (job->n_pts > 0) {
    fputs("}, \"points\": [", out);
    for (int k = 0; k < job->n_pts; k++) {
      const rc_tune_point *p = &spec->pts[k];
      fputs(k ? ", {\"name\": " : "{\"name\": ", out);
      rc_json_string(out, p->name);
      fputs(", \"file\": ", out);
      rc_json_string(out, p->path);
      fputs(", \"weight\": ", out);
      rc_json_number(out, p->weight);
      fputs(", ", out);
      rc_json_sync(out, &job->sync[k]);
      fputs(", \"in_sample\": {\"before\": ", out);
      rc_json_figures(out, &r->pt[0][k], tp, spec->seed);
      fputs(", \"after\": ", out);
      rc_json_figures(out, &r->pt[1][k], tp, spec->seed);
      fputs("}, \"validation\": {\"before\": ", out);
      rc_json_figures(out, &r->pt[2][k], vp, spec->val_seed);
      fputs(", \"after\": ", out);
      rc_json_figures(out, &r->pt[3][k], vp, spec->val_seed);
      fputs("}}", out);
    }
    fputs("]", out);
  } else {
    fputs("}", out);
  }
  if (rc_front_pts) {
    const rc_tune_constraint *c = &spec->con[rc_front_con];
    fputs(", \"front\": {\"metric\": ", out);
    rc_json_string(out, rc_tune_metric_names[c->metric]);
    fputs(", \"stat\": ", out);
    rc_json_string(out, rc_tune_cstat_names[c->stat]);
    fputs(", \"unit\": ", out);
    rc_json_string(out, rc_tune_metric_units[c->metric]);
    fputs(", \"start\": {\"objective\": ", out);
    rc_json_number(out, r->sum.in_before.objective);
    fputs(", \"value\": ", out);
    rc_json_number(out, r->sum.in_before.con_value[rc_front_con]);
    fputs(", \"val_objective\": ", out);
    rc_json_number(out, r->sum.val_before.objective);
    fputs(", \"val_value\": ", out);
    rc_json_number(out, r->sum.val_before.con_value[rc_front_con]);
    fprintf(out, "}, \"binds\": %s, \"warning\": ", rc_front_warning[0] ? "false" : "true");
    if (rc_front_warning[0])
      rc_json_string(out, rc_front_warning);
    else
      fputs("null", out);
    fputs(", \"points\": [", out);
    for (int i = 0; i < rc_front_k; i++) {
      const rc_tune_front_point *p = &rc_front_pts[i];
      fputs(i ? ", {\"bound\": " : "{\"bound\": ", out);
      rc_json_number(out, p->bound);
      fputs(", \"objective\": ", out);
      rc_json_number(out, p->in.objective);
      fputs(", \"value\": ", out);
      rc_json_number(out, p->in.con_value[rc_front_con]);
      fputs(", \"val_objective\": ", out);
      rc_json_number(out, p->val.objective);
      fputs(", \"val_value\": ", out);
      rc_json_number(out, p->val.con_value[rc_front_con]);
      fprintf(out, ", \"feasible\": %s, \"evaluations\": %d, \"overlay\": ",
              p->in.con_all_ok ? "true" : "false", p->evaluations);
      rc_json_string(out, p->overlay);
      fputs(", \"dcm\": ", out);
      rc_json_string(out, p->dcm);
      fputs(", \"tuned\": {", out);
      for (int t = 0; t < spec->n; t++) {
        if (t) fputs(", ", out);
        rc_json_string(out, rc_param_infos[spec->t[t].id].path);
        fputs(": ", out);
        rc_json_number(out, p->x[t]);
      }
      fputs("}}", out);
    }
    fputs("]}", out);
  }
  fprintf(out, ", \"all_points_feasible\": %s, \"sync_check\": [",
          job->n_infeasible ? "false" : "true");
  for (int k = 0; k < job->n_sync; k++) {
    fputs(k ? ", {\"point\": " : "{\"point\": ", out);
    if (job->n_pts > 0)
      rc_json_string(out, spec->pts[k].name);
    else
      fputs("null", out);
    fputs(", \"file\": ", out);
    rc_json_string(out, job->n_pts > 0 ? spec->pts[k].path : job->file);
    fputs(", ", out);
    rc_json_sync(out, &job->sync[k]);
    fputs("}", out);
  }
  fputs("]", out);
  fputs(", \"outputs\": {\"overlay\": ", out);
  rc_json_string(out, job->out);
  fputs(", \"dcm\": ", out);
  rc_json_string(out, job->dcm);
  fputs(", \"history\": ", out);
  rc_json_string(out, job->history);
  fputs(", \"db\": ", out);
  if (job->db)
    rc_json_string(out, job->db);
  else
    fputs("null", out);
  fputs("}}\n", out);
}

static void rc_print_text(const rc_tune_job *job, const rc_tune_outcome *r) {
  const rc_tune_spec *spec = job->spec;
  printf("railcal tune %s: %s, %d evaluations in %.1f s (%s%d threads), %s\n", job->file,
         rc_tune_job_algorithm(job), r->res.evaluations, r->res.wall, rc_ranks_text(),
         job->threads, r->status);
  printf("  %s\n", r->res.reason);
  printf("objective: %s of t_engage (t_penalty %.6g s) + %.6g s * blockout_rate",
         rc_tune_stat_names[spec->objective], spec->t_penalty, spec->w_blockout);
  if (spec->has_max_blockout) printf(", subject to blockout_rate <= %.6g", spec->max_blockout_rate);
  for (int k = 0; k < spec->n_con; k++) {
    char label[160];
    rc_con_label(&spec->con[k], label, sizeof label);
    printf("%s%s", k || spec->has_max_blockout ? ", " : ", subject to ", label);
  }
  /* can each point synchronize at all (the most cone torque within the bounds) */
  printf("\n");
  for (int k = 0; k < job->n_sync; k++)
    printf("  %s%s%s\n", job->sync[k].feasible ? "synchronization: " : "INFEASIBLE: ",
           job->sync[k].reason,
           job->sync[k].feasible ? "" : "; not tuned (its figures below are for the record), the "
                                        "objective and the constraints are the other points'");
  printf("\n  %-32s %-8s %12s %12s %12s %12s\n", "tunable", "unit", "lower", "upper", "start",
         "tuned");
  for (int i = 0; i < spec->n; i++) {
    const rc_param_info *info = &rc_param_infos[spec->t[i].id];
    printf("  %-32s %-8s %12.6g %12.6g %12.6g %12.6g\n", info->path, info->unit, spec->t[i].lower,
           spec->t[i].upper, r->start[i], r->tuned[i]);
  }
  /* where each gain ended and whether the set exercised it */
  bool any = false;
  for (int i = 0; i < spec->n; i++) {
    const rc_param_info *info = &rc_param_infos[spec->t[i].id];
    int ab = rc_tune_at_bound(r->tuned[i], spec->t[i].lower, spec->t[i].upper);
    rc_tune_state ts = rc_tune_state_of(spec->t[i].id);
    int64_t ran = r->sum.in_after.visits[ts];
    if (ran == 0) {
      printf("%s  NOT IDENTIFIED: %s: no sample of the tuning set ran %s (0 of %lld); its "
             "tuned value is arbitrary, leave it out or spread what makes %s happen\n",
             any ? "" : "\n", info->path, rc_tune_state_names[ts], (long long)r->sum.in_after.n,
             rc_tune_state_names[ts]);
      any = true;
    } else if (ab != 0) {
      printf("%s  at %s bound: %s = %.6g %s (%lld of %lld samples ran %s); widen the bound if "
             "the limit it stands for allows\n",
             any ? "" : "\n", ab < 0 ? "its lower" : "its upper", info->path, r->tuned[i],
             info->unit, (long long)ran, (long long)r->sum.in_after.n, rc_tune_state_names[ts]);
      any = true;
    }
  }
  printf("\n  %-11s %-7s %7s %7s %13s %13s %13s   %s\n", "sample set", "gains", "n", "engaged",
         "objective", "mean t_engage", "p95 t_engage", "block-out rate (95 % interval)");
  rc_print_figures("in-sample", "before", &r->sum.in_before);
  rc_print_figures("in-sample", "after", &r->sum.in_after);
  rc_print_figures("validation", "before", &r->sum.val_before);
  rc_print_figures("validation", "after", &r->sum.val_after);
  for (int k = 0; k < job->n_pts; k++) {
    printf("  point %s (weight %g, %s)%s:\n", spec->pts[k].name, spec->pts[k].weight,
           spec->pts[k].path, job->sync[k].feasible ? "" : ", INFEASIBLE, not tuned");
    static const char *const sets[4][2] = {
        {"in-sample", "before"}, {"in-sample", "after"}, {"validation", "before"},
        {"validation", "after"}};
    for (int i = 0; i < 4; i++) rc_print_figures(sets[i][0], sets[i][1], &r->pt[i][k]);
  }
  printf("  in-sample: %lld samples (%s, seed %lld); validation: %lld samples (%s, seed %lld), "
         "%.1f s\n",
         (long long)spec->samples, rc_plan_names[spec->plan], (long long)spec->seed,
         (long long)spec->val_samples, rc_plan_names[spec->val_plan], (long long)spec->val_seed,
         r->t_val);
  if (spec->n_con > 0) {
    const rc_tune_figures *f[4] = {&r->sum.in_before, &r->sum.in_after, &r->sum.val_before,
                                   &r->sum.val_after};
    printf("\n  %-34s %-5s %23s %23s %23s %23s\n", "constraint (value, margin)", "unit",
           "in-sample before", "in-sample after", "validation before", "validation after");
    for (int k = 0; k < spec->n_con; k++) {
      char label[160];
      rc_con_label(&spec->con[k], label, sizeof label);
      printf("  %-34s %-5s", label, rc_tune_metric_units[spec->con[k].metric]);
      for (int j = 0; j < 4; j++) {
        char cell[64];
        snprintf(cell, sizeof cell, "%.5g (%+.3g)%s", f[j]->con_value[k], f[j]->con_margin[k],
                 f[j]->con_ok[k] ? "" : " !");
        printf(" %23s", cell);
      }
      printf("\n");
    }
    for (int k = 0; k < spec->n_con; k++) {
      if (!(r->sum.in_after.con_ok[k] && !r->sum.val_after.con_ok[k])) continue;
      char label[160];
      rc_con_label(&spec->con[k], label, sizeof label);
      printf("  NOT VALIDATED: the tuned gains meet %s on the sample set (%.5g) but break it on "
             "the validation set (%.5g)\n",
             label, r->sum.in_after.con_value[k], r->sum.val_after.con_value[k]);
    }
    if (!r->sum.in_after.con_all_ok)
      printf("  the tuned gains break a constraint on the sample set: no gains within the bounds "
             "met them all (marked !)\n");
  }
  if (rc_front_pts) {
    const rc_tune_constraint *c = &spec->con[rc_front_con];
    printf("\n  trade-off front: objective against %s %s [%s]\n", rc_tune_metric_names[c->metric],
           rc_tune_cstat_names[c->stat], rc_tune_metric_units[c->metric]);
    if (rc_front_warning[0]) printf("  WARNING: %s\n", rc_front_warning);
    printf("  %-6s %12s %14s %12s %14s %12s  %s\n", "point", "bound", "objective", "value",
           "val objective", "val value", "overlay");
    printf("  %-6s %12s %14.6g %12.6g %14.6g %12.6g  %s\n", "start", "-",
           r->sum.in_before.objective, r->sum.in_before.con_value[rc_front_con],
           r->sum.val_before.objective, r->sum.val_before.con_value[rc_front_con], "-");
    for (int i = 0; i < rc_front_k; i++) {
      const rc_tune_front_point *p = &rc_front_pts[i];
      printf("  %-6d %12.6g %14.6g %12.6g %14.6g %12.6g  %s%s\n", i + 1, p->bound,
             p->in.objective, p->in.con_value[rc_front_con], p->val.objective,
             p->val.con_value[rc_front_con], p->overlay,
             p->in.con_all_ok ? "" : "  (infeasible)");
    }
  }
  printf("\nwrote %s (railcal sim %s), %s, %s%s%s\n", job->out, job->out, job->dcm, job->history,
         job->db ? ", " : "", job->db ? job->db : "");
}

/* rank 0's exit code on every rank (under MPI; rank 0 decided alone) */
static int rc_rank0_code(int code) {
  double v = rc_mpi_rank() == 0 ? (double)code : -INFINITY;
  rc_mpi_max(&v, 1);
  return (int)v;
}

/* the outputs: refused before any work when they exist (rank 0's files) */
static int rc_check_outputs(const rc_tune_opts *o, const char *dcm_path,
                            const char *history_path) {
  int code;
  if (!strcmp(o->out, dcm_path) || !strcmp(o->out, history_path) ||
      !strcmp(dcm_path, history_path))
    return rc_cli_usage_error("tune", "--out, --dcm and --history must be three different files");
  if ((code = rc_check_output(o->out, "--out", o->force, o->file)) ||
      (code = rc_check_output(dcm_path, "--dcm", o->force, o->file)) ||
      (code = rc_check_output(history_path, "--history", o->force, o->file)))
    return code;
  if (o->db && (code = rc_check_output(o->db, "--db", true, o->file))) return code;
  for (int i = 1; o->front && i <= (int)o->front_size; i++) {
    char fp[4200];
    const char *paths[2] = {o->out, dcm_path};
    for (int w = 0; w < 2; w++) {
      const char *dot = strrchr(paths[w], '.'), *slash = strrchr(paths[w], '/');
      if (!dot || (slash && dot < slash)) dot = paths[w] + strlen(paths[w]);
      snprintf(fp, sizeof fp, "%.*s_front%d%s", (int)(dot - paths[w]), paths[w], i, dot);
      if ((code = rc_check_output(fp, w ? "--dcm" : "--out", o->force, o->file))) return code;
    }
  }
  return 0;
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
  rc_diag diag = {{0}};
  char dcm_path[4096], history_path[4096];

  /* the parameters, the spreads and the tune: section with the options */
  rc_status st = rc_tune_job_load(&job, o.file, &diag);
  if (st == RC_OK) {
    rc_apply_opts(&o, job->spec);
    st = rc_tune_job_prepare(job, &diag);
  }
  if (rc_mpi_size() > 1) {
    /* every rank loaded the same job (a different file on a node stops it) */
    char fp[32] = "";
    if (st == RC_OK) rc_tune_job_fingerprint(job, fp, sizeof fp);
    rc_diag all = {{0}};
    st = rc_mpi_agree(st, &diag, fp, &all);
    diag = all;
  }
  if (st != RC_OK) {
    if (talk) fprintf(stderr, "railcal: %s\n", diag.msg[0] ? diag.msg : rc_status_name(st));
    code = rc_status_exit_code(st);
    goto cleanup;
  }

  /* --front (or the section's front:): one of the constraints */
  int front_con = -1;
  char front_src[700] = "--front";
  if (!o.front && job->spec->front[0]) {
    o.front = job->spec->front;
    snprintf(front_src, sizeof front_src, "%s: tune.front", job->spec->where[RC_TK_FRONT]);
  }
  if (!o.have_front_size) {
    o.front_size = job->spec->front_size;
  }
  if (o.front && rc_tune_front_constraint(job, o.front, front_src, &front_con, &diag) != RC_OK) {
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
  code = rc_rank0_code(talk ? rc_check_outputs(&o, dcm_path, history_path) : 0);
  if (code) goto cleanup;

  job->out = o.out;
  job->dcm = dcm_path;
  job->history = history_path;
  job->db = o.db;
  job->force = o.force;
  job->threads = o.threads;
  job->stop = &rc_tune_signal;
  job->progress = o.quiet || !talk ? NULL : stderr;
  job->progress_tty = isatty(STDERR_FILENO);
  job->on_start = !o.quiet && !o.json && talk ? rc_on_start : NULL;

  struct sigaction sa = {0};
  sa.sa_handler = rc_on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);

  /* a --db this run creates and cannot even set up is removed again (no
   * database left as if it held a run); one with committed evaluations stays */
  struct stat db_sb;
  bool db_new = o.db && talk && lstat(o.db, &db_sb) != 0;
  rc_tune_outcome r;
  st = rc_tune_job_run(job, &r, &diag);
  if (st != RC_OK && db_new && r.failed_at != RC_TUNE_AT_RUN) {
    static const char *const side[] = {"", "-wal", "-shm", "-journal"};
    char name[PATH_MAX + 16];
    for (int k = 0; k < 4; k++) {
      snprintf(name, sizeof name, "%s%s", o.db, side[k]);
      unlink(name);
    }
  }
  signal(SIGINT, SIG_DFL);
  signal(SIGTERM, SIG_DFL);
  if (st != RC_OK) {
    if (talk)
      fprintf(stderr, "railcal tune: %s%s\n",
              r.failed_at == RC_TUNE_AT_SETUP ? "" : rc_rank0_text(), diag.msg);
    if (r.failed_at == RC_TUNE_AT_SETUP)
      code = rc_status_exit_code(st);
    else if (r.failed_at == RC_TUNE_AT_OPTIMIZER)
      code = !strcmp(r.status, "interrupted")
                 ? (rc_tune_signal ? 128 + (int)rc_tune_signal : 1)
                 : rc_status_exit_code(st);
    else
      code = 1;
    goto cleanup;
  }
  static rc_tune_front_point front[RC_TUNE_FRONT_MAX];
  if (o.front && !r.stopped) {
    /* a constraint that does not bind at the first calibration gives a flat front */
    double next = NAN;
    if (!rc_tune_front_binds(job->spec, &r, front_con, (int)o.front_size, &next)) {
      const rc_tune_constraint *c = &job->spec->con[front_con];
      snprintf(rc_front_warning, sizeof rc_front_warning,
               "%s %s: the constraint does not bind: the tuned gains give %.6g %s, below its "
               "bound %.6g %s and below the next bound of the front %.6g %s, so the front is "
               "flat until the bound passes the value; expected a constraint that binds (its "
               "margin near 0 in the constraint table)",
               front_src, o.front, r.sum.in_after.con_value[front_con],
               rc_tune_metric_units[c->metric], c->bound, rc_tune_metric_units[c->metric], next,
               rc_tune_metric_units[c->metric]);
      if (talk) fprintf(stderr, "railcal tune: warning: %s\n", rc_front_warning);
    }
    st = rc_tune_job_front(job, &r, front_con, (int)o.front_size, front, &diag);
    if (st != RC_OK) {
      if (talk) fprintf(stderr, "railcal tune: %sthe front: %s\n", rc_rank0_text(), diag.msg);
      code = 1;
      goto cleanup;
    }
    rc_front_pts = front;
    rc_front_k = (int)o.front_size;
    rc_front_con = front_con;
  }
  if (talk && o.json)
    rc_print_json(job, &r);
  else if (talk)
    rc_print_text(job, &r);
  fflush(stdout);
  if (r.stopped) {
    if (talk)
      fprintf(stderr, "railcal tune: interrupted after %d evaluations: wrote the best gains so far "
              "(evaluation %d)\n", r.res.evaluations, r.best_eval);
    code = rc_tune_signal == SIGTERM ? 143 : 130;
  } else {
    code = 0;
  }

cleanup:
  rc_tune_job_free(job);
  return code;
}

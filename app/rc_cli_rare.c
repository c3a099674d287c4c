/* rc_cli_rare.c - `railcal rare`: the failure probability by subset simulation. */
#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "app/rc_cli.h"
#include "batch/rc_mpi.h"
#include "batch/rc_rare_study.h"
#include "batch/rc_stats.h"
#include "params/rc_check.h"

static const rc_cli_opt rc_rare_cli_opts[] = {
    RC_CLI_VALUE("--n-level", "N"),
    RC_CLI_VALUE("--p0", "P"),
    RC_CLI_VALUE("--proposal", "S"),
    RC_CLI_VALUE("--max-levels", "L"),
    RC_CLI_VALUE("--target-cov", "C"),
    RC_CLI_VALUE("--seed", "S"),
    RC_CLI_VALUE("--threads", "T"),
    RC_CLI_VALUE("--engine", "lanes|scalar"),
    RC_CLI_VALUE("--out", "rare.db"),
    RC_CLI_FLAG("--resume"),
    RC_CLI_VALUE("--failures", "LIST"),
    RC_CLI_MANY("--set", "k=v"),
    RC_CLI_FLAG("--json"),
    RC_CLI_FLAG("--quiet"),
};
static const rc_cli_spec rc_rare_cli_spec = RC_CLI_SPEC("rare", "FILE", rc_rare_cli_opts);

static const char rc_rare_usage[] =
    "\n"
    "Estimates the failure probability p = P(margin <= 0) of the preselection in FILE\n"
    "over the distributions of its spread: section by subset simulation (SPEC 8.2,\n"
    "Au & Beck 2001), for rates far below what a sweep affords (10^-3 .. 10^-7):\n"
    "levels of N states step towards failure, each grown by component-wise Metropolis\n"
    "chains from the p0 N states of the previous one with the lowest margin. Prints\n"
    "p-hat, its CoV and 95 % interval, the model runs, and per level the threshold,\n"
    "acceptance rate and counts, and the `railcal sim` command of each failure found;\n"
    "every state of every level goes into the database --out (docs/rare.md). The\n"
    "estimate is the same for any thread count, and under `mpirun -n R` (each level's\n"
    "model runs split over the ranks, rank 0 writes) the same for any rank count.\n"
    "\n"
    "options:\n"
    "  --n-level N           states per level (default 1000, 10 .. 16777216)\n"
    "  --p0 P                conditional probability of a level (default 0.1, (0, 0.5])\n"
    "  --proposal S          the chains' step in standard normal units, z's S times\n"
    "                        the seeds' spread in z (default 1, (0, 10])\n"
    "  --max-levels L        levels of one run at most (default 20, 1 .. 40)\n"
    "  --target-cov C        repeat independent runs until the CoV of their mean is\n"
    "                        at most C (default 0: one run; at most 64 runs)\n"
    "  --seed S              seed of the chains and the sensor noise (default\n"
    "                        sampling.seed)\n"
    "  --threads T           worker threads (default: all cores)\n"
    "  --engine E            lanes (default) or scalar: the same estimate\n"
    "  --out FILE            the database (default rare.db); never overwritten\n"
    "  --resume              continue the estimate in --out after its last committed\n"
    "                        level; refused if the file, options or overrides differ\n"
    "  --failures LIST       the failure set of the margin (SPEC 8.1), e.g. SYNC_FAIL\n"
    "                        (default: every failure outcome)\n"
    "  --set key.path=value  override a parameter or a spread, as for batch\n"
    "  --json                print the result as one JSON object\n"
    "  --quiet               no progress lines\n"
    "  -h, --help            this text\n"
    "\n"
    "Ctrl-C or SIGTERM stops after the level in flight (exit 130 / 143); --resume\n"
    "continues to the same estimate (when that level completed the estimate, it is\n"
    "done: exit 0). exit codes: 0 done, 2 bad input, 1 a failure (a full disk, say:\n"
    "the committed levels stay, and --resume continues once there is room).\n";

/* the options of the command line */
typedef struct rc_rare_args {
  rc_cli_common c;
  rc_subset_opts o;
  bool have_seed, resume, json, quiet;
  int threads;
  rc_engine engine;
  unsigned failure_set;
  const char *out;
} rc_rare_args;

/* one option with its value at argv[*i]; 0 taken, 2 a usage error, 1 not an option */
static int rc_rare_take(rc_rare_args *a, int argc, char **argv, int *i) {
  const char *k = argv[*i], *v = *i + 1 < argc ? argv[*i + 1] : NULL;
  uint64_t n;
  double x;
  char err[160];
#define RC_NEED(cond, ...) \
  if (!v || !(cond)) return rc_cli_usage_error("rare", __VA_ARGS__)
  if (strcmp(k, "--n-level") == 0) {
    RC_NEED(rc_cli_parse_u64(v, 10, UINT64_C(1) << 24, &n), "--n-level needs a whole number from 10 to 16777216");
    a->o.n_level = n;
  } else if (strcmp(k, "--p0") == 0) {
    RC_NEED(rc_cli_parse_double(v, 1e-9, 0.5, &x), "--p0 needs a number in (0, 0.5]");
    a->o.p0 = x;
  } else if (strcmp(k, "--proposal") == 0) {
    RC_NEED(rc_cli_parse_double(v, 1e-9, 10, &x), "--proposal needs a number in (0, 10]");
    a->o.proposal = x;
  } else if (strcmp(k, "--max-levels") == 0) {
    RC_NEED(rc_cli_parse_u64(v, 1, RC_SUBSET_MAX_LEVELS, &n), "--max-levels needs a whole number from 1 to %d", RC_SUBSET_MAX_LEVELS);
    a->o.max_levels = (int)n;
  } else if (strcmp(k, "--target-cov") == 0) {
    RC_NEED(rc_cli_parse_double(v, 0, 9.99, &x), "--target-cov needs a number from 0 (off) to 9.99");
    a->o.target_cov = x;
  } else if (strcmp(k, "--seed") == 0) {
    RC_NEED(rc_cli_parse_u64(v, 0, UINT64_MAX, &n), "--seed needs " RC_CLI_U64_RANGE);
    a->o.seed = n;
    a->have_seed = true;
  } else if (strcmp(k, "--threads") == 0) {
    if (rc_cli_parse_threads("rare", v, &a->threads)) return 2;
  } else if (strcmp(k, "--engine") == 0) {
    RC_NEED(strcmp(v, "lanes") == 0 || strcmp(v, "scalar") == 0, "--engine needs lanes or scalar");
    a->engine = strcmp(v, "lanes") == 0 ? RC_ENGINE_LANES : RC_ENGINE_SCALAR;
  } else if (strcmp(k, "--out") == 0) {
    RC_NEED(v[0] != '\0', "--out needs a file name");
    a->out = v;
  } else if (strcmp(k, "--failures") == 0) {
    RC_NEED(true, "--failures needs a list of outcomes");
    if (!rc_failure_set_parse(v, &a->failure_set, err, sizeof err))
      return rc_cli_usage_error("rare", "--failures: %s", err);
  } else {
    return 1;
  }
#undef RC_NEED
  (*i)++;
  return 0;
}

/* the command line into a; -1 help printed, 0 ok, 2 a usage error */
static int rc_rare_parse(int argc, char **argv, rc_rare_args *a) {
  if (rc_cli_check(&rc_rare_cli_spec, argc, argv, 1)) return 2;
  for (int i = 1; i < argc; i++) {
    const char *k = argv[i];
    int taken = rc_cli_take_set("rare", &a->c, argc, argv, &i);
    if (taken < 0) return 2;
    if (taken) continue;
    if (strcmp(k, "-h") == 0 || strcmp(k, "--help") == 0) {
      rc_cli_synopsis(&rc_rare_cli_spec, "usage: ", stdout);
      fputs(rc_rare_usage, stdout);
      return -1;
    }
    int r = rc_rare_take(a, argc, argv, &i);
    if (r == 0) continue;
    if (r == 2) return 2;
    if (strcmp(k, "--resume") == 0) a->resume = true;
    else if (strcmp(k, "--json") == 0) a->json = true;
    else if (strcmp(k, "--quiet") == 0) a->quiet = true;
    else if (k[0] == '-') return rc_cli_usage_error("rare", "unknown option '%s'", k);
    else if (!a->c.file) a->c.file = k;
    else return rc_cli_usage_error("rare", "one parameter file only ('%s' and '%s')", a->c.file, k);
  }
  if (!a->c.file) return rc_cli_usage_error("rare", "no parameter file given");
  return 0;
}

/* under MPI: every rank loaded the same study (else rank 0 names the ranks);
 * 0 or the exit code */
static int rc_rare_agree(rc_status st, const rc_diag *diag, const rc_rare_config *cfg) {
  if (rc_mpi_size() <= 1) return 0;
  char fp[17] = "";
  if (st == RC_OK) rc_rare_study_fingerprint(cfg, fp);
  rc_diag all = {{0}};
  st = rc_mpi_agree(st, diag, fp, &all);
  if (st == RC_OK) return 0;
  if (rc_mpi_rank() == 0) fprintf(stderr, "railcal rare: %s\n", all.msg);
  return rc_status_exit_code(st);
}

static int rc_cmd_rare_ranks(int argc, char **argv);

int rc_cmd_rare(int argc, char **argv) {
  /* under mpirun / srun: one estimate over all ranks */
  rc_mpi_init(NULL, NULL);
  int code = rc_cmd_rare_ranks(argc, argv);
  /* rank 0's exit code on every rank */
  double v = rc_mpi_rank() == 0 ? (double)code : -INFINITY;
  rc_mpi_max(&v, 1);
  rc_mpi_finalize();
  return (int)v;
}

static int rc_cmd_rare_ranks(int argc, char **argv) {
  rc_rare_args a = {.o = rc_subset_default_opts(), .threads = omp_get_num_procs(),
                    .engine = RC_ENGINE_LANES, .out = "rare.db"};
  int code = rc_rare_parse(argc, argv, &a);
  if (code) return code < 0 ? 0 : code;
  rc_param_set *set = malloc(sizeof *set);
  rc_spread_set *spread = malloc(sizeof *spread);
  rc_rare_study *study = calloc(1, sizeof *study);
  rc_diag diag = {{0}};
  code = 1;
  if (!set || !spread || !study) goto cleanup;
  rc_status st = rc_file_load_run(a.c.file, a.c.sets, a.c.n_sets, set, spread, &diag);
  if (st == RC_OK && spread->n < 1)
    st = rc_diag_fail(&diag, RC_ERR_VALUE, "%s: no spread inputs: nothing to estimate", a.c.file);
  /* --out is never the parameter file or a base: file of it, under any name */
  char why[8448]; /* two paths of up to 4 kB and the words */
  rc_cli_input in[sizeof set->files / sizeof set->files[0]];
  int n_in = st == RC_OK ? rc_cli_param_inputs(set, "the parameter file",
                                               "a base: file of the parameter file", in,
                                               (int)(sizeof in / sizeof in[0]))
                         : 0;
  if (st == RC_OK && rc_cli_output_refused("--out", a.out, in, n_in, false, why, sizeof why))
    st = rc_diag_fail(&diag, RC_ERR_VALUE, "%s", why);
  bool talk = rc_mpi_rank() == 0;
  if (st == RC_OK && !a.have_seed) a.o.seed = (uint64_t)set->p.seed;
  rc_rare_config cfg = {.set = set, .spread = spread, .opts = a.o, .failure_set = a.failure_set,
                        .threads = a.threads, .engine = a.engine, .out_path = a.out,
                        .resume = a.resume, .param_file = a.c.file, .sets = a.c.sets,
                        .n_sets = a.c.n_sets, .exe = rc_cli_exe, .version = RAILCAL_VERSION,
                        .build_flags = RAILCAL_BUILD_FLAGS,
                        .progress = a.quiet || !talk ? NULL : stderr};
  if (rc_mpi_size() > 1 && (code = rc_rare_agree(st, &diag, &cfg))) goto cleanup;
  code = 1;
  if (st != RC_OK) {
    fprintf(stderr, "railcal rare: %s\n", diag.msg);
    code = rc_status_exit_code(st);
    goto cleanup;
  }
  cfg.stop = rc_cli_stop_catch();
  st = rc_rare_run(&cfg, study, &diag);
  rc_cli_stop_release();
  if (st != RC_OK) {
    if (talk) fprintf(stderr, "railcal rare: %s\n", diag.msg);
    code = rc_status_exit_code(st);
    /* a failure while running (a full disk): what is committed is safe, and resumes */
    if (talk && code == 1 && rc_cli_is_sqlite(a.out))
      fprintf(stderr,
              "railcal rare: %d level%s committed in %s and safe (the write that failed was "
              "rolled back); once there is room (or the error is mended), continue with the "
              "same command and --resume\n",
              study->levels_committed, study->levels_committed == 1 ? " is" : "s are", a.out);
    if (!study->ss || study->ss->n_levels == 0) goto cleanup;
  }
  if (talk && a.json) rc_rare_json(study, &cfg, stdout);
  else if (talk) rc_rare_print(study, &cfg, stdout);
  if (st == RC_OK) code = study->complete ? 0 : rc_cli_stop_code();
cleanup:
  if (!set || !spread || !study) fprintf(stderr, "railcal rare: out of memory\n");
  if (study) rc_rare_study_free(study);
  free(study);
  free(set);
  free(spread);
  return code;
}

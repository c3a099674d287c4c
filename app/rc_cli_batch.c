/* rc_cli_batch.c - `railcal batch` (a Monte-Carlo sweep) and `railcal export`. */
#include <errno.h>
#include <inttypes.h>
#include <omp.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "app/rc_cli.h"
#include "params/rc_check.h"
#include "batch/rc_batch.h"
#include "batch/rc_mpi.h"
#include "batch/rc_sobol_study.h"
#include "batch/rc_summary.h"
#include "params/rc_spread.h"
#include "results/rc_merge.h"
#include "results/rc_store.h"
#include "results/rc_study_lines.h"

static const rc_cli_opt rc_batch_cli_opts[] = {
    RC_CLI_VALUE("--samples", "N"),
    RC_CLI_VALUE("--seed", "S"),
    RC_CLI_VALUE("--threads", "T"),
    RC_CLI_VALUE("--plan", "mc|lhs|sobol|saltelli|saltelli_mc|stratified"),
    RC_CLI_VALUE("--strata", "K"),
    RC_CLI_VALUE("--neyman", "PILOT.db"),
    RC_CLI_VALUE("--out", "results.db"),
    RC_CLI_FLAG("--resume"),
    RC_CLI_VALUE("--shard", "k/K"),
    RC_CLI_VALUE("--batch-size", "B"),
    RC_CLI_VALUE("--engine", "lanes|scalar"),
    RC_CLI_VALUE("--keep", "all|failures"),
    RC_CLI_VALUE("--failures", "LIST"),
    RC_CLI_MANY("--set", "k=v"),
    RC_CLI_FLAG("--json"),
    RC_CLI_FLAG("--quiet"),
};
static const rc_cli_spec rc_batch_cli_spec = RC_CLI_SPEC("batch", "FILE", rc_batch_cli_opts);

static const char rc_batch_usage[] =
    "\n"
    "Runs a Monte-Carlo sweep of the preselection in FILE over the distributions of its\n"
    "spread: section (scenario.z is always sampled over one pitch unless the section\n"
    "says `scenario.z: none`), writes every sample into an SQLite database and prints\n"
    "the summary: outcomes, block-out rate with its 95 % Wilson interval, statistics\n"
    "of every metric, failure rate by z and by each input, rank correlations, and\n"
    "the worst samples with the `railcal sim` command that reproduces each alone.\n"
    "Sample i depends only on (seed, plan, N, i): the rows are identical whatever the\n"
    "thread count, shard or resume point.\n"
    "\n"
    "options:\n"
    "  --samples N           samples of the sweep (default sampling.samples)\n"
    "  --seed S              seed of the sampling and sensor-noise streams\n"
    "                        (default sampling.seed)\n"
    "  --threads T           worker threads (default: all cores)\n"
    "  --plan P              mc (Philox Monte-Carlo), lhs (Latin hypercube) or sobol\n"
    "                        (default sampling.plan); saltelli: the design of Sobol\n"
    "                        indices over a scrambled Sobol point set (saltelli_mc: over\n"
    "                        Monte-Carlo points), N = --samples row tuples, N (d + 2)\n"
    "                        runs for d spread inputs, and the indices S_i, ST_i of\n"
    "                        t_engage, E_f, v_ring and the failure indicator with 95 %\n"
    "                        intervals (docs/sensitivity.md)\n"
    "  --out FILE            results database (default results.db); an existing file\n"
    "                        is never overwritten: use --resume or another name\n"
    "  --resume              continue the interrupted sweep in --out; refused if the\n"
    "                        parameters, seed, plan, N or shard differ\n"
    "  --shard k/K           run shard k of K (1-based) of the same N samples: the\n"
    "                        contiguous range [(k-1)N/K, kN/K)\n"
    "  --set key.path=value  override a parameter, or a spread: --set 'spread.clutch_drag.mu_cd=±10%'\n"
    "  --batch-size B        samples per database transaction (default "
    RC_BATCH_SIZE_DEFAULT_TEXT ")\n"
    "  --engine E            lanes (default: 64 samples in flight per thread, 4 or 8\n"
    "                        to a vector step) or scalar (one at a time, the\n"
    "                        reference);\n"
    "                        same results\n"
    "  --keep K              all (default: a row per sample) or failures (rows of the\n"
    "                        samples that did not succeed, and exact counts, moments\n"
    "                        and histograms of all: quantiles within 0.39 %; see\n"
    "                        docs/batch.md); a resumed run keeps its mode\n"
    "  --failures LIST       the study's failure set for the margin (SPEC 8.1), e.g.\n"
    "                        BLOCKOUT,SYNC_FAIL (default: every failure outcome);\n"
    "                        another failure has margin 1. Part of the study: a\n"
    "                        resume must name the same set\n"
    "  --strata K            with --plan stratified: K strata of equal probability in\n"
    "                        z (default 10), proportional allocation; the summary adds\n"
    "                        the stratified failure and block-out rates\n"
    "  --neyman PILOT.db     with --plan stratified: Neyman allocation from the\n"
    "                        failures per z stratum of a pilot sweep's database\n"
    "                        (a resume repeats --strata and --neyman)\n"
    "  --json                print the summary as one JSON object\n"
    "  --quiet               no progress line\n"
    "  -h, --help            this text\n"
    "\n"
    "Ctrl-C or SIGTERM commits the samples done so far and stops (exit 130 / 143);\n"
    "`--resume` then continues. After a kill -9 at most the last batch is recomputed.\n"
    "exit codes: 0 the sweep completed, 2 bad input, 1 a failure while running (a full\n"
    "disk, say: the database keeps every committed sample).\n";

static const rc_cli_opt rc_export_cli_opts[] = {
    {"--csv", NULL, false, true},
    RC_CLI_VALUE("--table", "samples|summary|tune_...|tally_..."),
    RC_CLI_FLAG("--no-header"),
    RC_CLI_VALUE("--out", "FILE"),
    RC_CLI_FLAG("--quiet"),
};
static const rc_cli_spec rc_export_cli_spec = RC_CLI_SPEC("export", "DB", rc_export_cli_opts);

static const char rc_export_usage[] =
    "\n"
    "Writes a table of a results database as CSV (for pandas or Excel) to stdout or\n"
    "FILE. samples: idx, the sampled inputs (documented units), outcome and every\n"
    "metric (SI), one row per sample in sample order, numbers exact (%.17g), no run\n"
    "ids or times: exports of two sweeps compare with diff, and shard exports\n"
    "concatenated (the later ones --no-header) equal the one-process export.\n"
    "summary: section,name,stat,value,text rows of the sweep's statistics.\n"
    "A tuning database (`railcal tune --db`) exports its tables the same way:\n"
    "tune_run, tune_gains, tune_history, tune_validation (as stored, row order).\n"
    "\n"
    "options:\n"
    "  --csv                 CSV output (the only format)\n"
    "  --table T             samples (default), summary, or any other table of the\n"
    "                        file (tune_history, ...); a tuning or rare-event database\n"
    "                        has no samples: name one of its tables (the error lists them)\n"
    "  --no-header           leave out the header line\n"
    "  --out FILE            write to FILE instead of stdout (written whole under a\n"
    "                        temporary name, then renamed): an existing file is\n"
    "                        replaced, but never DB itself nor any SQLite database\n"
    "                        (refused, exit 2)\n"
    "  --quiet               no progress line (shown on stderr once an export takes\n"
    "                        2 s: a live line on a terminal, else a line every 10 s)\n"
    "  -h, --help            this text\n"
    "\n"
    "The samples of a sweep that did not finish are its committed part: a line on\n"
    "stderr says so (exit 0).\n";

/* what the command line asks */
typedef struct rc_batch_cli {
  rc_cli_common c;
  const char *out_path, *plan_name, *failures, *neyman;
  uint64_t samples, seed, batch_size, strata;
  bool have_samples, have_seed, have_shard, have_keep, resume, json, quiet;
  rc_keep_mode keep;
  unsigned failure_set;
  int threads, shard_k, shard_n;
  rc_engine engine;
} rc_batch_cli;

/* a failure of this rank before the sweep: under MPI every rank reports to rank 0,
 * which prints them all (naming each rank); returns the exit code */
static int rc_batch_early_fail(rc_status st, const rc_diag *diag) {
  rc_diag all = {{0}};
  if (rc_mpi_size() > 1) {
    rc_mpi_agree(st, diag, NULL, &all);
    if (rc_mpi_rank() == 0) fprintf(stderr, "railcal batch: %s\n", all.msg);
  } else {
    fprintf(stderr, "railcal batch: %s\n", diag->msg);
  }
  return rc_status_exit_code(st);
}

static int rc_cmd_batch_ranks(int argc, char **argv);

/* the strata of a stratified sweep: K over z (which must be sampled, every row
 * stored), proportional or Neyman from the pilot database's failures per z
 * stratum (z uniform: its stratum from its stored value) */
/* the pilot of --neyman: every sample kept (else RC_ERR_VALUE: a failures-only
 * pilot cannot count a stratum's runs); of another study (other spreads or
 * effective parameters, the text a database stores: the first line that
 * differs is named) a warning: the estimate stays unbiased, the allocation is
 * that study's */
static rc_status rc_batch_pilot_check(rc_store *db, const char *pilot, const rc_param_set *set,
                                      const rc_spread_set *spread, rc_diag *diag) {
  if (rc_store_keep(db) != RC_KEEP_ALL)
    return rc_diag_fail(diag, RC_ERR_VALUE,
                        "--neyman %s: the pilot kept only its failures (--keep %s); a pilot "
                        "needs every sample's row (--keep all) to count each stratum's runs",
                        pilot, rc_keep_name(rc_store_keep(db)));
  rc_run_info run = {0};
  rc_status st = rc_store_read_run(db, &run, diag);
  char *mine = NULL;
  size_t len = 0;
  FILE *ds = st == RC_OK ? open_memstream(&mine, &len) : NULL;
  if (st == RC_OK && !ds) st = rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory");
  if (ds) {
    rc_params_dump_stored(&set->p, ds);
    fclose(ds);
  }
  char why[400] = "";
  /* the spreads: the same keys in order */
  for (int j = 0; st == RC_OK && !why[0] && j < spread->n; j++)
    if (j >= run.n_inputs || strcmp(run.input_key[j], spread->s[j].path) != 0)
      snprintf(why, sizeof why, "it spreads %s where this study spreads %s",
               j < run.n_inputs ? run.input_key[j] : "nothing", spread->s[j].path);
  if (st == RC_OK && !why[0] && run.n_inputs != spread->n)
    snprintf(why, sizeof why, "it spreads %d inputs, this study %d", run.n_inputs, spread->n);
  /* the parameters alone: the stored dump's study lines (failures:, strata:), which
   * follow them, are the pilot's own plan, not its parameters */
  const size_t plen = rc_study_params_len(run.params_dump);
  if (st == RC_OK && !why[0] && run.params_dump && mine &&
      (strlen(mine) != plen || strncmp(run.params_dump, mine, plen) != 0)) {
    /* the first line of the parameters that differs */
    const char *a = run.params_dump, *b = mine;
    while (*a && (size_t)(a - run.params_dump) < plen && *a == *b) a++, b++;
    while (a > run.params_dump && a[-1] != '\n') a--, b--;
    int la = (int)strcspn(a, "\n"), lb = (int)strcspn(b, "\n");
    snprintf(why, sizeof why, "its parameters differ: \"%.*s\" there, \"%.*s\" here",
             la > 100 ? 100 : la, a, lb > 100 ? 100 : lb, b);
  }
  if (why[0] && rc_mpi_rank() == 0)
    fprintf(stderr,
            "railcal batch: warning: --neyman %s is the pilot of another study (%s): the "
            "estimate stays unbiased, but the allocation follows that study's failures and may "
            "be far from this one's best\n",
            pilot, why);
  free(mine);
  rc_run_info_free(&run);
  return st;
}

static rc_status rc_batch_strata(const rc_param_set *set, const rc_spread_set *spread,
                                 rc_keep_mode keep, int K, uint64_t samples, const char *pilot,
                                 uint64_t *n_k, rc_diag *diag) {
  if (spread->n == 0 || strcmp(spread->s[0].path, "scenario.z") != 0) {
    snprintf(diag->msg, sizeof diag->msg, "--plan stratified stratifies scenario.z, which this "
             "study does not sample");
    return RC_ERR_VALUE;
  }
  if (keep != RC_KEEP_ALL) {
    snprintf(diag->msg, sizeof diag->msg, "--plan stratified needs every row: --keep all");
    return RC_ERR_VALUE;
  }
  if ((uint64_t)K > samples) {
    snprintf(diag->msg, sizeof diag->msg, "--strata %d exceeds the %llu samples", K,
             (unsigned long long)samples);
    return RC_ERR_RANGE;
  }
  if (!pilot) return RC_OK;
  const rc_spread *z = &spread->s[0];
  if (z->kind != RC_DIST_UNIFORM) {
    snprintf(diag->msg, sizeof diag->msg, "--neyman needs a uniform scenario.z");
    return RC_ERR_VALUE;
  }
  rc_store *db = NULL;
  double *zv = NULL;
  rc_outcome *o = NULL;
  size_t nz = 0, no = 0;
  rc_status st = rc_store_open_read(pilot, false, &db, diag);
  if (st == RC_OK) st = rc_batch_pilot_check(db, pilot, set, spread, diag);
  if (st == RC_OK) st = rc_store_read_column(db, "scenario.z", &zv, &nz, diag);
  if (st == RC_OK) st = rc_store_read_outcomes(db, &o, &no, diag);
  if (st == RC_OK && nz != no) {
    snprintf(diag->msg, sizeof diag->msg, "pilot %s: not every sample is stored (--keep all)",
             pilot);
    st = RC_ERR_VALUE;
  }
  if (st == RC_OK) {
    long n_p[RC_STRATA_MAX], f_p[RC_STRATA_MAX];
    for (size_t i = 0; i < nz; i++) zv[i] = (zv[i] - z->lo) / (z->hi - z->lo);
    rc_strata_pilot(K, zv, o, nz, n_p, f_p);
    st = rc_strata_neyman(K, n_p, f_p, samples, n_k, diag);
  }
  free(zv);
  free(o);
  rc_store_close(db);
  return st;
}

int rc_cmd_batch(int argc, char **argv) {
  /* under mpirun / srun: one sweep over all ranks; otherwise one process as ever */
  rc_mpi_init(NULL, NULL);
  int code = rc_cmd_batch_ranks(argc, argv);
  rc_mpi_finalize();
  return code;
}

/* ---- the command line ---- */

/* an option with a whole-number value at argv[*i] (0 not one of them, 1 taken, 2
 * a usage error printed) */
static int rc_batch_number_option(rc_batch_cli *o, int argc, char **argv, int *i) {
  const char *a = argv[*i], *v = *i + 1 < argc ? argv[*i + 1] : NULL;
  if (strcmp(a, "--samples") == 0) {
    if (!rc_cli_parse_u64(v, 1, UINT64_MAX, &o->samples))
      return rc_cli_usage_error("batch", "--samples needs a positive whole number");
    if (o->samples > RC_BATCH_MAX_SAMPLES)
      return rc_cli_usage_error("batch",
                                "--samples %s is more than a sweep can index: at most "
                                "%" PRIu64 " (2^62)",
                                v, RC_BATCH_MAX_SAMPLES);
    o->have_samples = true;
  } else if (strcmp(a, "--seed") == 0) {
    if (!rc_cli_parse_u64(v, 0, UINT64_MAX, &o->seed))
      return rc_cli_usage_error("batch", "--seed needs " RC_CLI_U64_RANGE);
    o->have_seed = true;
  } else if (strcmp(a, "--threads") == 0) {
    if (rc_cli_parse_threads("batch", v, &o->threads)) return 2;
  } else if (strcmp(a, "--batch-size") == 0) {
    if (!rc_cli_parse_u64(v, 1, 1000000, &o->batch_size))
      return rc_cli_usage_error("batch", "--batch-size needs a number from 1 to 1000000");
  } else if (strcmp(a, "--strata") == 0) {
    if (!rc_cli_parse_u64(v, 1, RC_STRATA_MAX, &o->strata))
      return rc_cli_usage_error("batch", "--strata needs a number from 1 to %d", RC_STRATA_MAX);
  } else if (strcmp(a, "--shard") == 0) {
    char tail;
    if (!v || sscanf(v, "%d/%d%c", &o->shard_k, &o->shard_n, &tail) != 2 || o->shard_n < 1 ||
        o->shard_k < 1 || o->shard_k > o->shard_n)
      return rc_cli_usage_error("batch", "--shard needs k/K with 1 <= k <= K (e.g. 2/3)");
    o->have_shard = true;
  } else {
    return 0;
  }
  ++*i;
  return 1;
}

/* an option that names something at argv[*i] (0 not one of them, 1 taken, 2 a
 * usage error printed) */
static int rc_batch_name_option(rc_batch_cli *o, int argc, char **argv, int *i) {
  const char *a = argv[*i], *v = *i + 1 < argc ? argv[*i + 1] : NULL;
  if (strcmp(a, "--engine") == 0) {
    int e = v ? rc_engine_parse(v) : -1;
    if (e < 0) return rc_cli_usage_error("batch", "--engine needs lanes or scalar");
    o->engine = (rc_engine)e;
  } else if (strcmp(a, "--plan") == 0) {
    if (!v)
      return rc_cli_usage_error("batch", "--plan needs mc, lhs, sobol, saltelli, saltelli_mc or stratified");
    o->plan_name = v;
    if (rc_enum_lookup(rc_plan_names, v) < 0)
      return rc_cli_usage_error(
          "batch", "unknown plan '%s'; expected mc, lhs, sobol, saltelli, saltelli_mc or stratified",
          v);
  } else if (strcmp(a, "--out") == 0) {
    if (!v) return rc_cli_usage_error("batch", "--out needs a file name");
    o->out_path = v;
  } else if (strcmp(a, "--keep") == 0) {
    int k = v ? rc_keep_lookup(v) : -1;
    if (k < 0) return rc_cli_usage_error("batch", "--keep needs all or failures");
    o->keep = (rc_keep_mode)k;
    o->have_keep = true;
  } else if (strcmp(a, "--failures") == 0) {
    char err[256];
    if (!v) return rc_cli_usage_error("batch", "--failures needs a list of outcomes");
    o->failures = v;
    if (!rc_failure_set_parse(v, &o->failure_set, err, sizeof err))
      return rc_cli_usage_error("batch", "--failures: %s", err);
  } else if (strcmp(a, "--neyman") == 0) {
    if (!v) return rc_cli_usage_error("batch", "--neyman needs a pilot database");
    o->neyman = v;
  } else {
    return 0;
  }
  ++*i;
  return 1;
}

/* the command line into o: 0, 2 (a usage error printed) or -1 (help printed) */
static int rc_batch_args(int argc, char **argv, rc_batch_cli *o) {
  if (rc_cli_check(&rc_batch_cli_spec, argc, argv, 1)) return 2;
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    int taken = rc_cli_take_set("batch", &o->c, argc, argv, &i);
    if (taken < 0) return 2;
    if (taken) continue;
    if (rc_cli_help(&rc_batch_cli_spec, rc_batch_usage, a)) return -1;
    if ((taken = rc_batch_number_option(o, argc, argv, &i)) == 0)
      taken = rc_batch_name_option(o, argc, argv, &i);
    if (taken == 2) return 2;
    if (taken) continue;
    if (strcmp(a, "--resume") == 0) {
      o->resume = true;
    } else if (strcmp(a, "--json") == 0) {
      o->json = true;
    } else if (strcmp(a, "--quiet") == 0) {
      o->quiet = true;
    } else if (rc_cli_take_operand("batch", "parameter file", &o->c.file, a)) {
      return 2;
    }
  }
  if (!o->c.file) return rc_cli_usage_error("batch", "no parameter file given");
  return 0;
}

/* ---- the study ---- */

/* the sweep the command runs, once its defaults are resolved */
typedef struct rc_batch_study {
  rc_plan plan;
  uint64_t runs;                    /* jobs: samples, or N (d + 2) for a Saltelli design */
  uint64_t strata_n[RC_STRATA_MAX]; /* --neyman's allocation */
} rc_batch_study;

/* --resume: N, seed, plan, shard and keep mode not given come from the database
 * (*samples_are_runs: the stored N counts a Saltelli design's runs). Returns the
 * exit code (0: go on) */
static int rc_batch_resume_defaults(rc_batch_cli *o, rc_plan *plan, bool *samples_are_runs) {
  rc_store *old = NULL;
  rc_run_info run = {0};
  rc_diag rd = {{0}};
  rc_status st = rc_store_resume_exists(o->out_path, &rd);
  if (st != RC_OK) {
    fprintf(stderr, "railcal batch: %s\n", rd.msg);
    return 2;
  }
  st = rc_store_open_read(o->out_path, false, &old, &rd);
  if (st == RC_OK) st = rc_store_read_run(old, &run, &rd);
  if (st == RC_OK && !o->have_keep) o->keep = rc_store_keep(old);
  rc_store_close(old);
  if (st != RC_OK) {
    fprintf(stderr, "railcal batch: cannot resume: %s\n", rd.msg);
    rc_run_info_free(&run);
    return rc_status_exit_code(st);
  }
  if (!o->have_samples && run.n_samples > 0) {
    o->samples = (uint64_t)run.n_samples;
    *samples_are_runs = true; /* a saltelli run stores its N (d + 2) runs */
  }
  if (!o->have_seed && run.seed && !rc_cli_parse_u64(run.seed, 0, UINT64_MAX, &o->seed))
    fprintf(stderr, "railcal batch: %s: stored seed '%s' is not a number\n", o->out_path,
            run.seed);
  if (!o->plan_name && run.plan && rc_enum_lookup(rc_plan_names, run.plan) >= 0)
    *plan = (rc_plan)rc_enum_lookup(rc_plan_names, run.plan);
  if (!o->have_shard && run.shard_n >= 1 && run.shard_k >= 1 && run.shard_k <= run.shard_n) {
    o->shard_k = run.shard_k;
    o->shard_n = run.shard_n;
  }
  rc_run_info_free(&run);
  return 0;
}

/* plan, N and seed from the command line, the database (--resume) or the file;
 * a Saltelli design's runs; the strata. Returns the exit code (0: go on) */
static int rc_batch_resolve(rc_batch_cli *o, const rc_param_set *set, const rc_spread_set *spread,
                            rc_batch_study *s) {
  s->plan = o->plan_name ? (rc_plan)rc_enum_lookup(rc_plan_names, o->plan_name) : set->p.plan;
  if (!o->have_samples) o->samples = (uint64_t)set->p.samples;
  if (!o->have_seed) o->seed = (uint64_t)set->p.seed;
  bool samples_are_runs = false;
  if (o->resume && (!o->have_samples || !o->have_seed || !o->plan_name || !o->have_shard ||
                    !o->have_keep)) {
    int code = rc_batch_resume_defaults(o, &s->plan, &samples_are_runs);
    if (code) return code;
  }
  if (!samples_are_runs && rc_cli_sobol_samples_check("batch", s->plan, o->samples,
                                                      o->have_samples ? NULL : o->c.file))
    return 2;
  /* a Saltelli design: N row tuples, N (d + 2) runs */
  s->runs = o->samples;
  rc_diag diag = {{0}};
  if (rc_plan_is_saltelli(s->plan)) {
    const int d = spread->n;
    const char *why = d < 1 || d > RC_SOBOL_MAX_INPUTS ? "it needs 1 to 20 spread inputs"
                      : o->keep == RC_KEEP_FAILURES ? "it needs every run: --keep all"
                      : NULL;
    if (!why && !samples_are_runs && o->samples > UINT64_MAX / (uint64_t)(d + 2))
      why = "N is too large";
    if (why)
      return rc_batch_early_fail(rc_diag_fail(&diag, RC_ERR_VALUE,
                                              "%s: a %s design of Sobol indices: %s", o->c.file,
                                              rc_plan_names[s->plan], why),
                                 &diag);
    if (!samples_are_runs) s->runs = o->samples * (uint64_t)(d + 2);
    char warn[320];
    if (rc_sobol_design_warning(s->plan, s->runs / (uint64_t)(d + 2), warn, sizeof warn) &&
        rc_mpi_rank() == 0)
      fprintf(stderr, "railcal batch: warning: %s\n", warn);
  }
  /* stratified on z: the strata and their allocation */
  if (s->plan != RC_PLAN_STRATIFIED && (o->strata || o->neyman))
    return rc_cli_usage_error("batch", "--strata and --neyman need --plan stratified");
  if (s->plan == RC_PLAN_STRATIFIED) {
    if (!o->strata) o->strata = o->samples < 10 ? o->samples : 10;
    rc_status st = rc_batch_strata(set, spread, o->keep, (int)o->strata, o->samples, o->neyman,
                                   s->strata_n, &diag);
    if (st != RC_OK) {
      fprintf(stderr, "railcal batch: %s\n", diag.msg);
      return rc_status_exit_code(st);
    }
  }
  return 0;
}

/* the sweep's config (its provenance still to fill in) */
static rc_batch_config rc_batch_cfg(const rc_batch_cli *o, const rc_param_set *set,
                                    const rc_spread_set *spread, const rc_batch_study *s) {
  return (rc_batch_config){
      .set = set,
      .spread = spread,
      .plan = s->plan,
      .seed = o->seed,
      .n = s->runs,
      .shard_k = o->shard_k,
      .shard_n = o->shard_n,
      .threads = o->threads,
      .engine = o->engine,
      .batch_size = (size_t)o->batch_size,
      .out_path = o->out_path,
      .resume = o->resume,
      .keep = o->keep,
      .failure_set = o->failure_set,
      .strata = (int)o->strata,
      .strata_n = o->neyman ? s->strata_n : NULL,
      .progress = o->quiet || rc_mpi_rank() != 0 ? NULL : stderr,
      .progress_tty = isatty(STDERR_FILENO),
  };
}

/* under MPI every rank has the same study (a different file on one node stops
 * the job); 0 or the exit code */
static int rc_batch_agree(const rc_batch_config *cfg) {
  if (rc_mpi_size() <= 1) return 0;
  char fp[RC_FINGERPRINT_SIZE];
  rc_run_meta m;
  rc_sweep_meta(cfg, 0, 0, &m);
  rc_run_fingerprint(&m, fp);
  rc_diag none = {{0}}, all = {{0}};
  if (rc_mpi_agree(RC_OK, &none, fp, &all) == RC_OK) return 0;
  if (rc_mpi_rank() == 0) fprintf(stderr, "railcal batch: %s\n", all.msg);
  return 2;
}

/* ---- the summary ---- */

/* the statistics of what is committed into sum (and its table): the summary, the
 * stratified rates, the Sobol indices */
static rc_status rc_batch_summarize(rc_store *store, const rc_batch_cli *o,
                                    const rc_param_set *set, const rc_spread_set *spread,
                                    const rc_batch_config *cfg, rc_batch_report *rep,
                                    rc_summary *sum, rc_sobol_study *study, rc_diag *diag) {
  rc_repro repro = {.exe = rc_cli_exe_name(), .param_file = o->c.file, .sets = NULL, .n_sets = 0,
                    .noise = set->p.sigma_x > 0.0, .seed = o->seed, .failures = o->failures};
  const char *plain_sets[RC_CLI_MAX_SETS];
  int n_plain = 0;
  for (int i = 0; i < o->c.n_sets; i++)
    if (strncmp(o->c.sets[i], "spread.", 7) != 0) plain_sets[n_plain++] = o->c.sets[i];
  repro.sets = plain_sets;
  repro.n_sets = n_plain;
  /* from the sweep's own columns when it kept them: no scan of the database */
  rc_status st = rc_summary_build_from(store, rep->columns, spread, &repro, o->threads, sum, diag);
  rc_sweep_columns_free(rep->columns);
  rep->columns = NULL;
  rc_timing_mark("summary: built");
  if (st == RC_OK && cfg->plan == RC_PLAN_STRATIFIED) {
    rc_sampler sp;
    st = rc_sampler_init(&sp, cfg->plan, o->seed, o->samples, spread->n, diag);
    if (st == RC_OK) st = rc_sampler_stratify(&sp, (int)o->strata, cfg->strata_n, diag);
    if (st == RC_OK) st = rc_strata_from_store(store, &sp, &sum->strata, diag);
    sum->stratified = st == RC_OK;
    sum->strata.neyman = o->neyman != NULL;
  }
  /* a saltelli sweep's rates are of its base rows: the study first */
  if (st == RC_OK) st = rc_sobol_study_build(store, spread, o->threads, study, diag);
  if (st == RC_OK) rc_sobol_study_rates(study, sum);
  rc_timing_mark("summary: Sobol study");
  if (st == RC_OK) st = rc_summary_store(store, sum, diag);
  rc_timing_mark("summary: stored");
  if (st == RC_OK) st = rc_sobol_study_store(store, study, diag);
  if (st == RC_OK) sum->sobol = study;
  return st;
}

/* the summary on stdout, then the interruption's note; the exit code */
static int rc_batch_print(const rc_batch_cli *o, const rc_batch_config *cfg,
                          const rc_batch_report *rep, rc_summary *sum) {
  sum->run_status = rep->interrupted ? "interrupted" : "done";
  sum->run_planned = (long)(rep->end - rep->first);
  sum->enforce_blocking = cfg->set->p.enforce_blocking;
  static rc_param_warnings warned;
  rc_params_warnings(cfg->set, cfg->spread, &warned);
  sum->param_warnings = &warned;
  if (o->json) {
    rc_summary_json(sum, stdout);
  } else {
    char ranks[32] = "";
    if (rc_mpi_size() > 1) snprintf(ranks, sizeof ranks, "%d ranks x ", rc_mpi_size());
    char plan[96];
    rc_plan_seed_text(cfg->plan, o->seed, cfg->set->p.sigma_x > 0.0, plan, sizeof plan);
    printf("railcal batch %s: shard %d/%d, samples [%llu, %llu) of %llu (%s), %s%d "
           "thread%s, %.1f s, %.0f samples/s",
           o->c.file, o->shard_k, o->shard_n, (unsigned long long)rep->first,
           (unsigned long long)rep->end, (unsigned long long)cfg->n, plan,
           ranks, o->threads, o->threads == 1 ? "" : "s", rep->wall,
           rep->wall > 0 ? (double)(rep->done - rep->done_before) / rep->wall : 0.0);
    /* a resume says what it found: the rate above is of the samples run now */
    if (rep->done_before > 0 && rep->done == rep->done_before)
      printf(" (resumed: all %llu samples were already committed, nothing to run)",
             (unsigned long long)rep->done);
    else if (rep->done_before > 0)
      printf(" (resumed: %llu samples were committed before, %llu run now)",
             (unsigned long long)rep->done_before,
             (unsigned long long)(rep->done - rep->done_before));
    putchar('\n');
    /* stdout alone (a file, a pipe) must not look like the whole run */
    if (rep->interrupted)
      printf("INTERRUPTED: %llu of %llu samples committed; the summary below is of those; "
             "continue with the same command and --resume\n",
             (unsigned long long)rep->done, (unsigned long long)(rep->end - rep->first));
    printf("results in %s\n\n", o->out_path);
    rc_summary_print(sum, stdout);
  }
  if (!rep->interrupted) return 0;
  fprintf(stderr,
          "railcal batch: interrupted: %llu of %llu samples committed in %s; continue with "
          "the same command and --resume\n",
          (unsigned long long)rep->done, (unsigned long long)(rep->end - rep->first),
          o->out_path);
  return rc_cli_stop_code();
}

/* ---- the command ---- */

/* --out is never one of the sweep's inputs (the parameter file, its base: chain,
 * the --neyman pilot), under any name: refused as such before the store is made
 * (not as "already exists: remove it", which invites deleting the input);
 * 0 or the exit code */
static int rc_batch_out_check(const rc_batch_cli *o, const rc_param_set *set) {
  rc_cli_input in[sizeof set->files / sizeof set->files[0] + 1];
  int n = rc_cli_param_inputs(set, "the parameter file", "a base: file of the parameter file",
                              in, (int)(sizeof in / sizeof in[0]) - 1);
  if (o->neyman) in[n++] = (rc_cli_input){o->neyman, "the pilot database of --neyman"};
  char why[8448]; /* two paths of up to 4 kB and the words */
  if (!rc_cli_output_refused("--out", o->out_path, in, n, false, why, sizeof why)) return 0;
  rc_diag diag = {{0}};
  return rc_batch_early_fail(rc_diag_fail(&diag, RC_ERR_VALUE, "%s", why), &diag);
}

/* load, resolve and agree on the study, fill in its provenance; 0 or the exit code */
static int rc_batch_prepare(rc_batch_cli *o, rc_param_set *set, rc_spread_set *spread,
                            rc_batch_study *s, rc_batch_config *cfg, rc_batch_prov *prov) {
  rc_diag diag = {{0}};
  /* parameters and spreads, every error with file:line:key */
  rc_status st = rc_file_load_run(o->c.file, o->c.sets, o->c.n_sets, set, spread, &diag);
  if (st != RC_OK && rc_mpi_size() > 1) return rc_batch_early_fail(st, &diag);
  if (st != RC_OK) {
    fprintf(stderr, "railcal: %s\n", diag.msg);
    return rc_status_exit_code(st);
  }
  int code = rc_batch_out_check(o, set);
  if (code) return code;
  code = rc_batch_resolve(o, set, spread, s);
  if (code) return code;
  *cfg = rc_batch_cfg(o, set, spread, s);
  /* provenance: the file, the effective parameters, the overrides */
  st = rc_batch_provenance(cfg, RAILCAL_VERSION, RAILCAL_BUILD_FLAGS, o->c.file, o->c.sets,
                           o->c.n_sets, prov, &diag);
  if (st != RC_OK) {
    code = rc_batch_early_fail(st, &diag);
    return code == 2 ? 1 : code;
  }
  return rc_batch_agree(cfg);
}

static int rc_cmd_batch_ranks(int argc, char **argv) {
  rc_batch_cli o = {.out_path = "results.db", .batch_size = RC_BATCH_SIZE_DEFAULT,
                    .keep = RC_KEEP_ALL, .threads = omp_get_num_procs(), .shard_k = 1,
                    .shard_n = 1, .engine = RC_ENGINE_LANES};
  if (rc_timing_on()) {
    struct timespec cpu;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &cpu);
    rc_timing_mark("batch: in main, %.1f ms CPU since the process began",
                   1e3 * ((double)cpu.tv_sec + 1e-9 * (double)cpu.tv_nsec));
  }
  int code = rc_batch_args(argc, argv, &o);
  if (code) return code < 0 ? 0 : code;
  code = 1;
  rc_param_set *set = malloc(sizeof *set);
  rc_spread_set *spread = malloc(sizeof *spread);
  rc_summary *sum = malloc(sizeof *sum);
  rc_sobol_study *study = malloc(sizeof *study);
  rc_batch_study *s = malloc(sizeof *s);
  rc_batch_prov prov = {0};
  rc_store *store = NULL;
  rc_diag diag = {{0}};
  rc_batch_config cfg;
  rc_batch_report rep = {0};
  if (!set || !spread || !sum || !study || !s) goto cleanup;
  if ((code = rc_batch_prepare(&o, set, spread, s, &cfg, &prov)) != 0) goto cleanup;
  rc_timing_mark("batch: loaded, resolved, provenance");
  if ((code = rc_cli_test_signal("batch", &cfg.raise_signal, &cfg.raise_at)) != 0) goto cleanup;

  cfg.stop = rc_cli_stop_catch();
  cfg.keep_columns = true; /* the summary reads them instead of the database */
  rc_status st = rc_mpi_batch_run(&cfg, &store, &rep, &diag);
  rc_cli_stop_release();
  rc_timing_mark("batch: sweep returned");
  if (rc_mpi_rank() != 0) {
    /* a worker: rank 0 writes, summarizes and names any failure */
    code = st == RC_OK ? 0 : 1;
    goto cleanup;
  }
  if (st != RC_OK) {
    fprintf(stderr, "railcal batch: %s\n", diag.msg);
    /* refusing to start (existing file, resume mismatch) is bad input */
    code = store ? 1 : rc_status_exit_code(st);
    /* a failure while running (a full disk): what is committed is safe, and resumes */
    if (code == 1)
      rc_cli_failure_note("batch", o.out_path, rep.done, rep.end - rep.first, "samples");
    goto cleanup;
  }
  /* the summary of what is committed */
  st = rc_batch_summarize(store, &o, set, spread, &cfg, &rep, sum, study, &diag);
  if (st != RC_OK) {
    fprintf(stderr, "railcal batch: summary: %s\n", diag.msg);
    code = 1;
    goto cleanup;
  }
  code = rc_batch_print(&o, &cfg, &rep, sum);
  if (rc_timing_on()) fflush(stdout); /* the mark after the output */
  rc_timing_mark("batch: summary printed");

cleanup:
  rc_sweep_columns_free(rep.columns);
  rc_store_close(store);
  rc_timing_mark("batch: store closed");
  rc_batch_prov_free(&prov);
  free(s);
  free(study);
  free(sum);
  free(spread);
  free(set);
  return code;
}

/* a sweep (or drive-cycle study) that did not finish: one line on stderr, as
 * report's, saying the export is of its committed part (exit code unchanged) */
static void rc_export_notice(const char *db) {
  rc_diag diag = {{0}};
  rc_store *s = NULL;
  rc_run_info run = {0};
  uint64_t n = 0;
  if (rc_store_open_read(db, true, &s, &diag) == RC_OK && rc_store_has_table(s, "run") &&
      rc_store_read_run(s, &run, &diag) == RC_OK && run.status &&
      strcmp(run.status, "done") != 0 && rc_store_count(s, &n, &diag) == RC_OK) {
    const bool cycle = run.n_inputs > 0 && run.input_key[0] &&
                       !strcmp(run.input_key[0], RC_MERGE_CYCLE_KEY);
    const char *cmd = cycle ? "cycle" : "batch";
    const unsigned long long planned = (unsigned long long)(run.end - run.first);
    bool prefix = true;
    rc_store_is_prefix(s, run.first, &prefix, &diag);
    /* the database's count when the export ended (a running sweep commits on;
     * with --keep failures only the failures are rows) */
    if (!prefix)
      fprintf(stderr,
              "railcal export: %llu of the sweep's %llu planned samples are committed, not a "
              "prefix of its range (a --partial merge with shards missing; it is %s): run the "
              "missing shards, then merge every shard's own database again (a --partial "
              "merge is no merge input)\n",
              (unsigned long long)n, planned, run.status);
    else if (!strcmp(run.status, "running"))
      fprintf(stderr,
              "railcal export: %llu of the sweep's %llu planned samples were committed when "
              "the export ended: the sweep is still running (or was killed); export again "
              "when it is done, or continue a killed one with `%s %s ... --resume`\n",
              (unsigned long long)n, planned, rc_cli_exe_name(), cmd);
    else
      fprintf(stderr,
              "railcal export: %llu of the sweep's %llu planned samples are committed: the "
              "sweep is %s; continue it with `%s %s ... --resume`\n",
              (unsigned long long)n, planned, run.status, rc_cli_exe_name(), cmd);
  }
  rc_run_info_free(&run);
  rc_store_close(s);
}

/* export's progress line and its RAILCAL_TEST_SIGNAL=SIG@ROWS seam: the signal
 * raised once ROWS rows are written (seen every few thousand rows; 0: before the
 * first row) */
typedef struct rc_export_tick {
  rc_cli_read_progress pr;
  int raise_signal;  /* 0: none */
  uint64_t raise_at; /* rows */
} rc_export_tick;

static void rc_export_raise(rc_export_tick *t) {
  const int sig = t->raise_signal;
  t->raise_signal = 0;
  raise(sig);
}

/* an rc_rows_fn: the progress line, and the test signal when its row is reached */
static void rc_export_rows_tick(void *user, uint64_t done, uint64_t total) {
  rc_export_tick *t = user;
  if (t->raise_signal && done >= t->raise_at) rc_export_raise(t);
  rc_cli_read_rows(&t->pr, done, total);
}

int rc_cmd_export(int argc, char **argv) {
  const char *db = NULL, *table = NULL, *out_path = NULL; /* NULL: samples */
  bool csv = false, header = true, quiet = false;
  if (rc_cli_check(&rc_export_cli_spec, argc, argv, 1)) return 2;
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    if (rc_cli_help(&rc_export_cli_spec, rc_export_usage, a)) {
      return 0;
    } else if (strcmp(a, "--csv") == 0) {
      csv = true;
    } else if (strcmp(a, "--no-header") == 0) {
      header = false;
    } else if (strcmp(a, "--quiet") == 0) {
      quiet = true;
    } else if (strcmp(a, "--table") == 0) {
      if (i + 1 >= argc)
        return rc_cli_usage_error("export", "--table needs a table name (samples, summary, ...)");
      table = argv[++i];
    } else if (strcmp(a, "--out") == 0) {
      if (i + 1 >= argc) return rc_cli_usage_error("export", "--out needs a file name");
      out_path = argv[++i];
    } else if (a[0] == '-') {
      return rc_cli_usage_error("export", "unknown option '%s'", a);
    } else if (!db) {
      db = a;
    } else {
      return rc_cli_usage_error("export", "one database only");
    }
  }
  if (!db) return rc_cli_usage_error("export", "no results database given");
  if (!csv) return rc_cli_usage_error("export", "say --csv (the only output format)");
  /* never onto the database read, nor onto another database */
  const rc_cli_input in[] = {{db, "the database exported"}};
  if (out_path && rc_cli_output_check("export", "--out", out_path, in, 1, true)) return 2;
  /* --out is written under a temporary name and renamed once complete: a
   * failed or interrupted export leaves no partial file (a device or FIFO is
   * written in place) */
  rc_export_tick tick = {0};
  if (rc_cli_test_signal("export", &tick.raise_signal, &tick.raise_at)) return 2;
  char tmp[4096] = "";
  if (out_path && !rc_cli_write_in_place(out_path))
    snprintf(tmp, sizeof tmp, "%s.tmp-%ld", out_path, (long)getpid());
  FILE *out = out_path ? fopen(tmp[0] ? tmp : out_path, "w") : stdout;
  if (!out) {
    fprintf(stderr, "railcal export: cannot write '%s': %s\n", out_path, strerror(errno));
    return 2;
  }
  /* Ctrl-C and kill of an export into --out: the export stops at its next row and
   * the temporary is removed (onto stdout they end the process, as always) */
  volatile sig_atomic_t *stop = out_path ? rc_cli_stop_catch() : NULL;
  rc_diag diag = {{0}};
  rc_cli_read_progress_start(&tick.pr, "export", quiet);
  if (tick.raise_signal && tick.raise_at == 0) rc_export_raise(&tick);
  rc_status st = rc_store_export_csv_each(db, table, header, out, rc_export_rows_tick, &tick,
                                          stop, &diag);
  const bool stopped = stop && *stop;
  rc_cli_read_progress_end(&tick.pr, st == RC_OK && !stopped);
  int code = stopped ? rc_cli_stop_code() : rc_status_exit_code(st);
  if (st != RC_OK && !stopped) fprintf(stderr, "railcal export: %s\n", diag.msg);
  /* a write that failed is a failure while running (exit 1), not bad input */
  if (st != RC_OK && !stopped && ferror(out)) code = 1;
  if (out_path) {
    errno = 0;
    bool bad = fflush(out) != 0 || ferror(out);
    bad |= fclose(out) != 0;
    /* a signal up to here still stops the export: nothing is renamed */
    if (*stop && code == 0) code = rc_cli_stop_code();
    if (!bad && code == 0 && tmp[0] && rename(tmp, out_path) != 0) bad = true;
    if (*stop) {
      if (tmp[0])
        fprintf(stderr, "railcal export: interrupted: nothing written to %s\n", out_path);
      else
        fprintf(stderr, "railcal export: interrupted: %s (written in place) holds part of the "
                "export only\n", out_path);
    } else if (bad && code == 0) {
      fprintf(stderr, "railcal export: cannot write '%s': %s\n", out_path,
              errno ? strerror(errno) : "write error");
      code = 1;
    }
    if (code != 0 && tmp[0]) unlink(tmp);
    rc_cli_stop_release();
  }
  if (code == 0 && (!table || !strcmp(table, "samples"))) rc_export_notice(db);
  return code;
}

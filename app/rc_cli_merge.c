/* rc_cli_merge.c - `railcal merge`: the shard databases of one sweep, or of one
 * drive-cycle study (`railcal cycle --shard k/K`), into one. */
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "app/rc_cli.h"
#include "batch/rc_cycle_study.h"
#include "batch/rc_summary.h"
#include "batch/rc_sobol_study.h"
#include "params/rc_check.h"
#include "params/rc_spread.h"
#include "results/rc_merge.h"
#include "results/rc_store.h"

static const rc_cli_opt rc_merge_cli_opts[] = {
    {"--out", "MERGED.db", false, true},
    RC_CLI_FLAG("--partial"),
    RC_CLI_VALUE("--params", "FILE"),
    RC_CLI_FLAG("--json"),
    RC_CLI_FLAG("--quiet"),
};
static const rc_cli_spec rc_merge_cli_spec = RC_CLI_SPEC("merge", "SHARD.db...", rc_merge_cli_opts);

static const char rc_merge_usage[] =
    "\n"
    "Merges the databases of the shards of one sweep (`railcal batch --shard k/K`, a\n"
    "Slurm job array, say) into one database that export, report and --resume cannot\n"
    "tell from a sweep run in one process, and prints its summary. The shards of a\n"
    "drive-cycle study (`railcal cycle FILE --vehicles N --shard k/K`, --keep all or\n"
    "failures) merge the same way: the merged database holds every event (or every\n"
    "failed one, and the tallies added) and the answers, which are printed as\n"
    "`railcal cycle` prints them, the same bits as the study run in one process.\n"
    "\n"
    "Checked before anything is written: every input is an intact railcal results\n"
    "database; all are of the same study (effective parameters, spreads, plan, seed\n"
    "and N: the fingerprint of the run table); no shard is given twice and no sample\n"
    "is in two inputs; together they hold every sample of [0, N), else the missing\n"
    "ranges are listed. A drive-cycle study's shards and a sweep's do not mix, and\n"
    "a drive-cycle study merges whole (no --partial).\n"
    "\n"
    "options:\n"
    "  --out FILE     the merged database (never overwritten)\n"
    "  --partial      merge what is there when ranges are missing; the merged run is\n"
    "                 marked interrupted (sweeps only)\n"
    "  --params FILE  the sweep's parameter file, when it is no longer at the path\n"
    "                 the shards recorded (for the summary; it must give the same\n"
    "                 effective parameters and spreads)\n"
    "  --json         print the summary as one JSON object\n"
    "  --quiet        no progress line (shown on stderr once the copy of the samples\n"
    "                 takes 2 s: a live line on a terminal, else a line every 10 s)\n"
    "  -h, --help     this text\n"
    "\n"
    "The summary is rebuilt from the recorded parameter file; when it is gone, or was\n"
    "edited after the run (and no --params is given), from the effective parameters\n"
    "and spreads the shards store (one line on stderr says so). Ctrl-C or SIGTERM\n"
    "stops the merge and removes --out (exit 130 / 143).\n"
    "exit codes: 0 merged, 2 refused (different studies, a shard twice, overlapping or\n"
    "missing samples, a file that is not a railcal results database or is damaged:\n"
    "the message names the file and what differs; nothing is written), 1 a failure\n"
    "while writing, 130 / 143 stopped (nothing written).\n";

#define RC_MERGE_MAX_FILES 4096

/* what the command line asks for */
typedef struct rc_merge_args {
  const char *out_path, *params;
  const char **files;   /* RC_MERGE_MAX_FILES of them at most */
  int n_files;
  bool partial, json, quiet;
  /* Ctrl-C and kill (rc_cli_stop_catch): the merge stops, --out is removed */
  volatile sig_atomic_t *stop;
  /* the test seam RAILCAL_TEST_SIGNAL=SIG@ROWS: SIG raised once ROWS rows are
   * copied (the progress granularity: every 4096 rows and the last; 0: before
   * the copy) */
  int raise_signal;
  uint64_t raise_at;
} rc_merge_args;

/* the options and files; -1 to go on, else the exit code */
static int rc_merge_parse(int argc, char **argv, rc_merge_args *a) {
  if (rc_cli_check(&rc_merge_cli_spec, argc, argv, 1)) return 2;
  for (int i = 1; i < argc; i++) {
    const char *arg = argv[i];
    bool has_arg = i + 1 < argc;
    if (rc_cli_help(&rc_merge_cli_spec, rc_merge_usage, arg)) {
      return 0;
    } else if (strcmp(arg, "--out") == 0) {
      if (!has_arg) return rc_cli_usage_error("merge", "--out needs a file name");
      a->out_path = argv[++i];
    } else if (strcmp(arg, "--params") == 0) {
      if (!has_arg) return rc_cli_usage_error("merge", "--params needs a parameter file");
      a->params = argv[++i];
    } else if (strcmp(arg, "--partial") == 0) {
      a->partial = true;
    } else if (strcmp(arg, "--json") == 0) {
      a->json = true;
    } else if (strcmp(arg, "--quiet") == 0) {
      a->quiet = true;
    } else if (arg[0] == '-') {
      return rc_cli_usage_error("merge", "unknown option '%s'", arg);
    } else if (a->n_files < RC_MERGE_MAX_FILES) {
      a->files[a->n_files++] = arg;
    } else {
      return rc_cli_usage_error("merge", "more than %d databases", RC_MERGE_MAX_FILES);
    }
  }
  if (!a->n_files) return rc_cli_usage_error("merge", "no shard databases given");
  if (!a->out_path)
    return rc_cli_usage_error("merge", "say where to write the merged database with --out");
  return -1;
}

/* the summary of the whole sweep, as `railcal batch` builds it, stored in the
 * merged database and printed; an exit code */
static int rc_merge_summary(const rc_merge *m, const rc_merge_study *study,
                            const rc_merge_args *a, rc_summary *sum, rc_sobol_study *sobol) {
  rc_merge_info info;
  rc_merge_get_info(m, &info);
  rc_diag diag = {{0}};
  rc_store *store = NULL;
  const char *plain[RC_MERGE_MAX_SETS];
  int n_plain = 0;
  for (int i = 0; i < study->n_sets; i++)
    if (strncmp(study->sets[i], "spread.", 7) != 0) plain[n_plain++] = study->sets[i];
  uint64_t seed = strtoull(info.seed, NULL, 10);
  rc_repro repro = {.exe = rc_cli_exe_name(),
                    .param_file = info.param_file ? info.param_file : study->file,
                    .sets = plain, .n_sets = n_plain, .noise = study->set.p.sigma_x > 0.0,
                    .seed = seed, .failures = study->failures[0] ? study->failures : NULL};
  rc_status st = rc_store_open_write(a->out_path, &store, &diag);
  if (st == RC_OK) st = rc_summary_build(store, &study->spread, &repro, sum, &diag);
  /* a stratified study: its estimate from the strata line, as `railcal batch` */
  if (st == RC_OK && study->strata[0]) {
    st = rc_strata_from_line(store, study->strata, seed, info.n_samples, study->spread.n,
                             &sum->strata, &diag);
    sum->stratified = st == RC_OK;
  }
  if (st == RC_OK)
    st = rc_sobol_study_build(store, &study->spread, omp_get_num_procs(), sobol, &diag);
  if (st == RC_OK) rc_sobol_study_rates(sobol, sum);
  if (st == RC_OK) st = rc_summary_store(store, sum, &diag);
  if (st == RC_OK) st = rc_sobol_study_store(store, sobol, &diag);
  /* stopped meanwhile: nothing printed (the caller removes the file) */
  if (*a->stop) {
    rc_store_close(store);
    return -1;
  }
  if (st != RC_OK) {
    fprintf(stderr, "railcal merge: summary of %s: %s\n", a->out_path, diag.msg);
    rc_store_close(store);
    return 1;
  }
  sum->sobol = sobol;
  /* as batch's: a merge of a part of the sweep (--partial) is marked interrupted */
  sum->run_status = info.n_present < info.n_samples ? "interrupted" : "done";
  sum->run_planned = (long)info.n_samples;
  sum->enforce_blocking = study->set.p.enforce_blocking;
  if (a->json) {
    rc_summary_json(sum, stdout);
  } else {
    char plan[96];
    int pk = info.plan ? rc_enum_lookup(rc_plan_names, info.plan) : -1;
    if (pk >= 0) rc_plan_seed_text((rc_plan)pk, seed, study->set.p.sigma_x > 0.0, plan, sizeof plan);
    else snprintf(plan, sizeof plan, "%s, seed %s", info.plan, info.seed);
    printf("railcal merge: %d databases of %s (%s), %llu of %llu samples, study %s\n",
           a->n_files, info.param_file ? info.param_file : study->file, plan,
           (unsigned long long)info.n_present, (unsigned long long)info.n_samples,
           info.fingerprint);
    printf("results in %s\n\n", a->out_path);
    rc_summary_print(sum, stdout);
  }
  if (info.n_missing) {
    char missing[768];
    rc_merge_missing_text(m, missing, sizeof missing);
    bool prefix = true;
    rc_diag pd;
    rc_store_is_prefix(store, 0, &prefix, &pd); /* a merge holds the study [0, N) */
    fprintf(stderr,
            "railcal merge: partial: %llu of %llu samples merged into %s, marked interrupted; "
            "missing %s; %s\n",
            (unsigned long long)info.n_present, (unsigned long long)info.n_samples, a->out_path,
            missing,
            prefix ? "the missing samples are at the end: --resume of the sweep on this "
                     "database continues it"
                   : "run the missing shards, then merge every shard's own database again "
                     "(this one is no merge input; --resume cannot fill a gap)");
  }
  rc_store_close(store);
  return 0;
}

/* the copy's progress line and the test seam */
typedef struct rc_merge_tick {
  rc_cli_read_progress pr;
  int raise_signal;
  uint64_t raise_at;
} rc_merge_tick;

/* an rc_rows_fn: the test signal once its row is copied, the progress line */
static void rc_merge_rows_tick(void *user, uint64_t done, uint64_t total) {
  rc_merge_tick *t = user;
  if (t->raise_signal && done >= t->raise_at) {
    const int sig = t->raise_signal;
    t->raise_signal = 0;
    raise(sig);
  }
  rc_cli_read_rows(&t->pr, done, total);
}

/* rc_merge_write with the progress line of its copy (--quiet: none); it stops
 * at the next row once a->stop is set */
static rc_status rc_merge_write_shown(rc_merge *m, const rc_merge_args *a, rc_diag *diag) {
  rc_merge_tick t = {.raise_signal = a->raise_signal, .raise_at = a->raise_at};
  rc_cli_read_progress_start(&t.pr, "merge", a->quiet);
  rc_merge_set_progress(m, rc_merge_rows_tick, &t);
  rc_merge_set_stop(m, a->stop);
  if (t.raise_signal && t.raise_at == 0) rc_merge_rows_tick(&t, 0, 0);
  rc_status st = rc_merge_write(m, a->out_path, diag);
  rc_merge_set_progress(m, NULL, NULL);
  rc_cli_read_progress_end(&t.pr, st == RC_OK && !*a->stop);
  return st;
}

/* the one line of a merge stopped by Ctrl-C or kill (its new --out removed, or
 * never made: merge writes over no file); 130 (SIGINT) or 143 (SIGTERM) */
static int rc_merge_interrupted(const rc_merge_args *a) {
  fprintf(stderr, "railcal merge: interrupted: nothing written to %s\n", a->out_path);
  return rc_cli_stop_code();
}

/* ---- the shards of a drive-cycle study ---- */

/* what a drive-cycle merge loads: the cycle file again, the study's jobs */
typedef struct rc_merge_cycle {
  rc_file_check fc;
  rc_cycle_trace tr;
  rc_cycle_events ev;
  rc_cycle_jobs jobs;
  rc_cycle_tally tally;   /* --keep failures: the shards' tallies added */
} rc_merge_cycle;

/* the inputs are of a drive-cycle study */
static bool rc_merge_is_cycle(const rc_merge *m) {
  rc_merge_info info;
  rc_merge_get_info(m, &info);
  return info.n_inputs > 0 && info.input_key[0] && !strcmp(info.input_key[0], RC_MERGE_CYCLE_KEY);
}

/* the study's cycle file (with its recorded overrides) gives its events, spreads
 * and effective parameters again: the jobs; RC_ERR_VALUE saying what differs */
static rc_status rc_merge_cycle_load(const rc_merge *m, const rc_merge_study *study,
                                     rc_merge_cycle *c, rc_diag *diag) {
  rc_merge_info info;
  rc_merge_get_info(m, &info);
  rc_status st = rc_params_check_file(study->file, study->sets, study->n_sets, &c->fc, diag);
  if (st == RC_OK && !c->fc.has_cycle)
    st = rc_diag_fail(diag, RC_ERR_VALUE, "%s has no cycle: section", study->file);
  if (st == RC_OK) st = rc_cycle_trace_read(c->fc.cycle.speed, &c->tr, diag);
  if (st == RC_OK) st = rc_cycle_events_make(&c->fc.cycle, &c->fc.set.p, &c->tr, &c->ev, diag);
  const uint64_t E = st == RC_OK ? (uint64_t)c->ev.n : 1;
  if (st == RC_OK)
    st = rc_cycle_jobs_init(&c->jobs, &c->fc.set, &c->fc.spread, &c->fc.cycle, &c->ev,
                            strtoull(info.seed, NULL, 10), info.n_samples / E, diag);
  char why[sizeof diag->msg];
  memcpy(why, diag->msg, sizeof why);
  if (st != RC_OK)
    return rc_diag_fail(diag, RC_ERR_VALUE, "%s; the study's cycle file is needed for its "
                        "answers (give it with --params if it moved); nothing was written", why);
  const bool same = info.n_samples % E == 0 && info.input_dist[1] &&
                    !strcmp(info.input_dist[1], c->jobs.fingerprint) &&
                    rc_merge_same_set(&info, &c->fc.set.p, &c->fc.spread, RC_CYCLE_INPUTS);
  if (same) return RC_OK;
  return rc_diag_fail(diag, RC_ERR_VALUE,
                      "%s (with the study's overrides) no longer gives the events, effective "
                      "parameters and spreads of the shards, so their answers cannot be "
                      "computed; give the study's cycle file with --params; nothing was written",
                      study->file);
}

/* --keep failures: every shard's saved tallies, each over all its vehicles, added */
static rc_status rc_merge_cycle_tallies(const rc_merge_args *a, rc_merge_cycle *c,
                                        rc_diag *diag) {
  rc_cycle_tally *t = malloc(sizeof *t);
  if (!t) return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory");
  rc_cycle_tally_init(&c->tally, &c->jobs);
  rc_status st = RC_OK;
  const uint64_t E = (uint64_t)c->ev.n;
  for (int i = 0; i < a->n_files && st == RC_OK; i++) {
    rc_store *db = NULL;
    rc_run_info run = {0};
    bool found = false;
    rc_cycle_tally_init(t, &c->jobs);
    st = rc_store_open_read(a->files[i], false, &db, diag);
    if (st == RC_OK) st = rc_store_read_run(db, &run, diag);
    if (st == RC_OK) st = rc_cycle_tally_get(db, t, &found, diag);
    if (st == RC_OK && (!found || t->next != (uint64_t)run.end ||
                        t->closed != (uint64_t)(run.end - run.first) / E))
      st = rc_diag_fail(diag, RC_ERR_VALUE,
                        "%s (shard %d/%d) holds no running tallies of all its vehicles (it "
                        "did not finish: resume it with its command and --resume); nothing "
                        "was written",
                        a->files[i], run.shard_k, run.shard_n);
    if (st == RC_OK) rc_cycle_tally_add(&c->tally, t);
    rc_run_info_free(&run);
    rc_store_close(db);
  }
  c->tally.vehicles = c->jobs.vehicles;
  free(t);
  return st;
}

/* the answers of the merged study, printed and stored as `railcal cycle` does;
 * an exit code */
static int rc_merge_cycle_answer(const rc_merge *m, const rc_merge_study *study,
                                 const rc_merge_args *a, rc_merge_cycle *c) {
  rc_merge_info info;
  rc_merge_get_info(m, &info);
  rc_diag diag = {{0}};
  rc_store *store = NULL;
  rc_cycle_answers *ans = malloc(sizeof *ans);
  const bool failures = info.keep == RC_KEEP_FAILURES;
  rc_status st = ans ? rc_store_open_write(a->out_path, &store, &diag)
                     : rc_diag_fail(&diag, RC_ERR_NOMEM, "out of memory");
  if (st == RC_OK && failures)
    rc_cycle_tally_answers(&c->tally, ans);
  else if (st == RC_OK)
    st = rc_cycle_answers_read(store, &c->fc.cycle, &c->ev, c->jobs.vehicles, ans, &diag);
  if (st == RC_OK && a->json) {
    rc_cycle_answers_json(stdout, ans);
  } else if (st == RC_OK) {
    printf("railcal merge: %d shards of the drive-cycle study %s (%llu vehicles, seed %s), "
           "study %s\nresults in %s\n\n",
           a->n_files, study->file, (unsigned long long)c->jobs.vehicles, info.seed,
           info.fingerprint, a->out_path);
    rc_cycle_answers_text(stdout, ans);
  }
  const rc_cycle_repro r = {rc_cli_exe, study->file, study->sets, study->n_sets};
  if (st == RC_OK)
    st = rc_cycle_summary_write(store, &c->jobs, &r, ans, failures ? &c->tally : NULL,
                                a->json ? NULL : stdout, &diag);
  if (st != RC_OK) fprintf(stderr, "railcal merge: answers of %s: %s\n", a->out_path, diag.msg);
  rc_store_close(store);
  free(ans);
  return st == RC_OK ? 0 : 1;
}

/* check, load the cycle file, write, answer; an exit code */
static int rc_merge_cycle_run(const rc_merge_args *a, rc_merge *m, rc_merge_study *study) {
  rc_diag diag = {{0}};
  rc_merge_info info;
  rc_merge_get_info(m, &info);
  rc_merge_cycle *c = calloc(1, sizeof *c);
  rc_status st = c ? RC_OK : rc_diag_fail(&diag, RC_ERR_NOMEM, "out of memory");
  if (st == RC_OK && info.n_missing)
    st = rc_diag_fail(&diag, RC_ERR_VALUE,
                      "--partial: a drive-cycle study merges whole (its answers are over "
                      "every vehicle); run or resume the missing shards; nothing was written");
  if (st == RC_OK) st = rc_merge_study_sets(m, a->params, study, &diag);
  if (st == RC_OK) st = rc_merge_cycle_load(m, study, c, &diag);
  if (st == RC_OK && info.keep == RC_KEEP_FAILURES) st = rc_merge_cycle_tallies(a, c, &diag);
  bool written = false;
  if (st == RC_OK && !*a->stop) {
    st = rc_merge_write_shown(m, a, &diag);
    written = st == RC_OK;
  }
  int code = rc_status_exit_code(st);
  if (*a->stop) {
    /* stopped before the answers are printed: no file (a failed copy removed its own) */
    if (written) rc_merge_remove(m, a->out_path);
    code = rc_merge_interrupted(a);
  } else if (st != RC_OK) {
    fprintf(stderr, "railcal merge: %s\n", diag.msg);
  } else {
    code = rc_merge_cycle_answer(m, study, a, c);
    if (code != 0) rc_merge_remove(m, a->out_path);
  }
  if (c) {
    rc_cycle_events_free(&c->ev);
    rc_cycle_trace_free(&c->tr);
  }
  free(c);
  return code;
}

/* check, load the study, write, summarize; an exit code */
static int rc_merge_run(const rc_merge_args *a, rc_merge_study *study, rc_summary *sum,
                        rc_sobol_study *sobol) {
  rc_diag diag = {{0}};
  rc_merge *m = NULL;
  /* every check before anything is written */
  rc_status st = rc_merge_open(a->files, a->n_files, a->partial, &m, &diag);
  if (st == RC_OK && rc_merge_is_cycle(m)) {
    int code = rc_merge_cycle_run(a, m, study);
    rc_merge_free(m);
    return code;
  }
  if (st == RC_OK) st = rc_merge_load_study(m, a->params, study, &diag);
  rc_merge_info mi;
  if (m) rc_merge_get_info(m, &mi);
  const char *info_file = m ? mi.param_file : NULL;
  if (st == RC_OK && study->from_dump)
    fprintf(stderr,
            "railcal merge: %s%s: the summary is rebuilt from the effective parameters and "
            "spreads the shards store\n",
            info_file ? info_file : "the shards record no parameter file",
            info_file ? " cannot be loaded (moved, or not copied with the shards)" : "");
  else if (st == RC_OK && study->edited)
    fprintf(stderr,
            "railcal merge: %s was edited after the run (it no longer gives the shards' "
            "effective parameters and spreads): the summary is rebuilt from those the shards "
            "store\n",
            study->file);
  bool written = false;
  if (st == RC_OK && !*a->stop) {
    st = rc_merge_write_shown(m, a, &diag);
    written = st == RC_OK;
  }
  int code = rc_status_exit_code(st);
  if (*a->stop) {
    /* stopped in the checks or the copy: no file (a failed copy removed its own) */
    if (written) rc_merge_remove(m, a->out_path);
    code = rc_merge_interrupted(a);
  } else if (st != RC_OK) {
    /* an existing --out is refused like bad input */
    fprintf(stderr, "railcal merge: %s\n", diag.msg);
  } else {
    code = rc_merge_summary(m, study, a, sum, sobol);
    /* stopped while the summary was built: no file, nothing printed */
    if (code < 0) code = rc_merge_interrupted(a);
    /* a merged file without its summary is not one a single run makes */
    if (code != 0) rc_merge_remove(m, a->out_path);
  }
  rc_merge_free(m);
  return code;
}

/* --out is never one of the databases merged nor the --params file, under any
 * name: refused as an input before anything is opened (not as "already exists:
 * remove it", which invites deleting a shard); 0, 1 (out of memory) or 2 */
static int rc_merge_out_check(const rc_merge_args *a) {
  rc_cli_input *in = malloc(((size_t)a->n_files + 1) * sizeof *in);
  if (!in) {
    fputs("railcal merge: out of memory\n", stderr);
    return 1;
  }
  int n = 0;
  for (; n < a->n_files; n++) in[n] = (rc_cli_input){a->files[n], "a database being merged"};
  if (a->params) in[n++] = (rc_cli_input){a->params, "the parameter file of --params"};
  int code = rc_cli_output_check("merge", "--out", a->out_path, in, n, false);
  free(in);
  return code;
}

int rc_cmd_merge(int argc, char **argv) {
  rc_merge_args a = {.files = calloc(RC_MERGE_MAX_FILES, sizeof *a.files)};
  if (!a.files) return 1;
  int code = rc_merge_parse(argc, argv, &a);
  if (code >= 0) {
    free(a.files);
    return code;
  }
  if ((code = rc_merge_out_check(&a)) != 0) {
    free(a.files);
    return code;
  }
  if (rc_cli_test_signal("merge", &a.raise_signal, &a.raise_at)) {
    free(a.files);
    return 2;
  }
  code = 1;
  rc_merge_study *study = calloc(1, sizeof *study);
  rc_summary *sum = malloc(sizeof *sum);
  rc_sobol_study *sobol = malloc(sizeof *sobol);
  /* Ctrl-C and kill from the checks to the printed summary: no --out left */
  a.stop = rc_cli_stop_catch();
  if (study && sum && sobol) code = rc_merge_run(&a, study, sum, sobol);
  rc_cli_stop_release();
  rc_merge_study_free(study);
  free(sobol);
  free(sum);
  free(study);
  free(a.files);
  return code;
}

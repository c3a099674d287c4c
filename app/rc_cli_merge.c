/* rc_cli_merge.c - `railcal merge`: the shard databases of one sweep into one. */
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "app/rc_cli.h"
#include "batch/rc_summary.h"
#include "batch/rc_sobol_study.h"
#include "params/rc_spread.h"
#include "results/rc_merge.h"
#include "results/rc_store.h"

static const rc_cli_opt rc_merge_cli_opts[] = {
    {"--out", "MERGED.db", false, NULL, true},
    RC_CLI_FLAG("--partial"),
    RC_CLI_VALUE("--params", "FILE"),
    RC_CLI_FLAG("--json"),
};
static const rc_cli_spec rc_merge_cli_spec = RC_CLI_SPEC("merge", "SHARD.db...", rc_merge_cli_opts);

static const char rc_merge_usage[] =
    "\n"
    "Merges the databases of the shards of one sweep (`railcal batch --shard k/K`, a\n"
    "Slurm job array, say) into one database that export, report and --resume cannot\n"
    "tell from a sweep run in one process, and prints its summary.\n"
    "\n"
    "Checked before anything is written: every input is an intact railcal results\n"
    "database; all are of the same study (effective parameters, spreads, plan, seed\n"
    "and N: the fingerprint of the run table); no shard is given twice and no sample\n"
    "is in two inputs; together they hold every sample of [0, N), else the missing\n"
    "ranges are listed.\n"
    "\n"
    "options:\n"
    "  --out FILE     the merged database (never overwritten)\n"
    "  --partial      merge what is there when ranges are missing; the merged run is\n"
    "                 marked interrupted\n"
    "  --params FILE  the sweep's parameter file, when it is no longer at the path\n"
    "                 the shards recorded (for the summary; it must give the same\n"
    "                 effective parameters and spreads)\n"
    "  --json         print the summary as one JSON object\n"
    "  -h, --help     this text\n"
    "\n"
    "exit codes: 0 merged, 2 refused (different studies, a shard twice, overlapping or\n"
    "missing samples, a file that is not a railcal results database or is damaged:\n"
    "the message names the file and what differs; nothing is written), 1 a failure\n"
    "while writing.\n";

#define RC_MERGE_MAX_FILES 4096

/* the --set overrides of the run row, one per line, as an argv (in place) */
static int rc_split_lines(char *text, const char **sets, int max) {
  int n = 0;
  for (char *p = text; p && *p && n < max;) {
    char *nl = strchr(p, '\n');
    if (nl) *nl = '\0';
    if (*p) sets[n++] = p;
    p = nl ? nl + 1 : NULL;
  }
  return n;
}

/* the parameter file still gives the study's effective parameters and spreads */
static int rc_check_params(const char *file, const rc_merge_info *info, const rc_param_set *set,
                           const rc_spread_set *spread) {
  char *dump = NULL;
  size_t len = 0;
  FILE *ds = open_memstream(&dump, &len);
  if (!ds) return 1;
  rc_params_dump(&set->p, ds);
  fclose(ds);
  bool same = strcmp(dump, info->params_dump) == 0 && spread->n == info->n_inputs;
  free(dump);
  for (int j = 0; same && j < spread->n; j++)
    same = strcmp(spread->s[j].path, info->input_key[j]) == 0 &&
           strcmp(spread->s[j].text, info->input_dist[j] ? info->input_dist[j] : "") == 0;
  if (same) return 0;
  fprintf(stderr,
          "railcal merge: %s (with the sweep's overrides) no longer gives the effective "
          "parameters and spreads of the shards, so the summary cannot be rebuilt; give the "
          "sweep's parameter file with --params; nothing was written\n",
          file);
  return 2;
}

int rc_cmd_merge(int argc, char **argv) {
  const char *out_path = NULL, *params = NULL;
  const char **files = calloc(RC_MERGE_MAX_FILES, sizeof *files);
  int n_files = 0;
  bool partial = false, json = false;
  if (!files) return 1;
  if (rc_cli_check(&rc_merge_cli_spec, argc, argv, 1)) {
    free(files);
    return 2;
  }
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    bool has_arg = i + 1 < argc;
    if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
      rc_cli_synopsis(&rc_merge_cli_spec, "usage: ", stdout);
      fputs(rc_merge_usage, stdout);
      free(files);
      return 0;
    } else if (strcmp(a, "--out") == 0) {
      if (!has_arg) {
        free(files);
        return rc_cli_usage_error("merge", "--out needs a file name");
      }
      out_path = argv[++i];
    } else if (strcmp(a, "--params") == 0) {
      if (!has_arg) {
        free(files);
        return rc_cli_usage_error("merge", "--params needs a parameter file");
      }
      params = argv[++i];
    } else if (strcmp(a, "--partial") == 0) {
      partial = true;
    } else if (strcmp(a, "--json") == 0) {
      json = true;
    } else if (a[0] == '-') {
      free(files);
      return rc_cli_usage_error("merge", "unknown option '%s'", a);
    } else if (n_files < RC_MERGE_MAX_FILES) {
      files[n_files++] = a;
    } else {
      free(files);
      return rc_cli_usage_error("merge", "more than %d databases", RC_MERGE_MAX_FILES);
    }
  }
  if (!n_files) {
    free(files);
    return rc_cli_usage_error("merge", "no shard databases given");
  }
  if (!out_path) {
    free(files);
    return rc_cli_usage_error("merge", "say where to write the merged database with --out");
  }

  int code = 1;
  rc_diag diag = {{0}};
  rc_merge *m = NULL;
  rc_store *store = NULL;
  char *overrides = NULL;
  rc_param_set *set = malloc(sizeof *set);
  rc_spread_set *spread = malloc(sizeof *spread);
  rc_summary *sum = malloc(sizeof *sum);
  rc_sobol_study *study = malloc(sizeof *study);
  bool written = false;
  if (!set || !spread || !sum || !study) goto cleanup;

  /* every check before anything is written */
  rc_status st = rc_merge_open(files, n_files, partial, &m, &diag);
  if (st != RC_OK) {
    fprintf(stderr, "railcal merge: %s\n", diag.msg);
    code = rc_status_exit_code(st);
    goto cleanup;
  }
  rc_merge_info info;
  rc_merge_get_info(m, &info);

  /* the study's parameters and spreads, for the summary */
  const char *file = params ? params : info.param_file;
  const char *sets[RC_CLI_MAX_SETS];
  overrides = strdup(info.overrides ? info.overrides : "");
  if (!overrides || !file) {
    fprintf(stderr, "railcal merge: %s records no parameter file: give it with --params\n",
            files[0]);
    code = 2;
    goto cleanup;
  }
  int n_sets = rc_split_lines(overrides, sets, RC_CLI_MAX_SETS);
  st = rc_params_load(file, sets, n_sets, set, &diag);
  if (st == RC_OK) st = rc_spread_load(file, sets, n_sets, set, spread, &diag);
  if (st != RC_OK) {
    fprintf(stderr,
            "railcal merge: the sweep's parameter file is needed for the summary (give it with "
            "--params if it moved): %s; nothing was written\n",
            diag.msg);
    code = 2;
    goto cleanup;
  }
  code = rc_check_params(file, &info, set, spread);
  if (code) goto cleanup;
  code = 1;

  st = rc_merge_write(m, out_path, &diag);
  if (st != RC_OK) {
    fprintf(stderr, "railcal merge: %s\n", diag.msg);
    /* an existing --out is refused like bad input */
    code = rc_status_exit_code(st);
    goto cleanup;
  }
  written = true;

  /* the summary of the whole sweep, as `railcal batch` builds it */
  const char *plain[RC_CLI_MAX_SETS];
  int n_plain = 0;
  for (int i = 0; i < n_sets; i++)
    if (strncmp(sets[i], "spread.", 7) != 0) plain[n_plain++] = sets[i];
  uint64_t seed = strtoull(info.seed, NULL, 10);
  rc_repro repro = {.exe = rc_cli_exe, .param_file = info.param_file ? info.param_file : file,
                    .sets = plain, .n_sets = n_plain, .noise = set->p.sigma_x > 0.0,
                    .seed = seed};
  st = rc_store_open_write(out_path, &store, &diag);
  if (st == RC_OK) st = rc_summary_build(store, spread, &repro, sum, &diag);
  if (st == RC_OK) st = rc_summary_store(store, sum, &diag);
  if (st == RC_OK) st = rc_sobol_study_build(store, spread, omp_get_num_procs(), study, &diag);
  if (st == RC_OK) st = rc_sobol_study_store(store, study, &diag);
  if (st != RC_OK) {
    fprintf(stderr, "railcal merge: summary of %s: %s\n", out_path, diag.msg);
    goto cleanup;
  }
  sum->sobol = study;
  if (json) {
    rc_summary_json(sum, stdout);
  } else {
    printf("railcal merge: %d databases of %s (%s, seed %s), %llu of %llu samples, study %s\n",
           n_files, info.param_file ? info.param_file : file, info.plan, info.seed,
           (unsigned long long)info.n_present, (unsigned long long)info.n_samples,
           info.fingerprint);
    printf("results in %s\n\n", out_path);
    rc_summary_print(sum, stdout);
  }
  if (info.n_missing) {
    char missing[768];
    rc_merge_missing_text(m, missing, sizeof missing);
    fprintf(stderr,
            "railcal merge: partial: %llu of %llu samples merged into %s, marked interrupted; "
            "missing %s\n",
            (unsigned long long)info.n_present, (unsigned long long)info.n_samples, out_path,
            missing);
  }
  code = 0;

cleanup:
  rc_store_close(store);
  if (code != 0 && written) {
    /* a merged file without its summary is not one a single run makes */
    static const char *const suffix[] = {"", "-wal", "-shm"};
    char name[4096];
    for (int k = 0; k < 3; k++) {
      snprintf(name, sizeof name, "%s%s", out_path, suffix[k]);
      remove(name);
    }
  }
  rc_merge_free(m);
  free(overrides);
  free(study);
  free(sum);
  free(spread);
  free(set);
  free(files);
  return code;
}

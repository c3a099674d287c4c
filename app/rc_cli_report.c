/* rc_cli_report.c - `railcal report` (the HTML report of a sweep or tuning run)
 * and `railcal plot` (trace plots of `railcal sim --trace` files). */
#include <errno.h>
#include <limits.h>
#include <stdlib.h>
#include <string.h>

#include "app/rc_cli.h"
#include "report/rc_report.h"
#include "report/rc_trace_plot.h"

static const rc_cli_opt rc_report_cli_opts[] = {
    RC_CLI_VALUE("--out", "DIR"),
    RC_CLI_VALUE("--title", "T"),
    RC_CLI_VALUE("--z-bins", "N"),
    RC_CLI_VALUE("--input-bins", "N"),
    RC_CLI_VALUE("--max-points", "N"),
};
static const rc_cli_spec rc_report_cli_spec = RC_CLI_SPEC("report", "results.db", rc_report_cli_opts);

static const char rc_report_usage[] =
    "\n"
    "Writes DIR/report.html: one self-contained page (no scripts, no network; the\n"
    "plots are embedded in it, so it can be mailed alone, and are also written beside\n"
    "it as PNG, SVG, data and gnuplot script) that a calibration engineer can hand on.\n"
    "It shows\n"
    "the failure rate (every sample that did not engage) with its 95 % Wilson interval\n"
    "and by outcome, the block-out rate beside it (and how many block-outs never\n"
    "stalled: t_stall 0, still indexing at t_max), N and the outcome counts, mean\n"
    "and p95 t_engage, where in z and in which spread input the preselection fails\n"
    "(each failure outcome too), the statistics of every metric with units, the worst samples with the\n"
    "`railcal sim` command that reproduces each, and the run's provenance. Plots:\n"
    "  blockout_vs_z       failure rate vs z with its 95 % interval band (a line per\n"
    "                      failure outcome when several occur)\n"
    "  blockout_by_input   failure rate vs each other spread input\n"
    "  t_engage_hist       histogram of t_engage, the non-engaged outcomes beside it\n"
    "  phase_times         mean time per phase (P1, sync, unblock, fly, indexing,\n"
    "                      stall, override) per outcome\n"
    "  t_engage_vs_input   t_engage vs the input most correlated with it\n"
    "  tune_convergence, tune_before_after, tune_gains   for a tuning run's database\n"
    "Every plot is NAME.png and NAME.svg with its data NAME.dat and gnuplot script\n"
    "NAME.gp: `gnuplot NAME.gp` in DIR remakes both images after restyling.\n"
    "\n"
    "options:\n"
    "  --out DIR          output directory, created when missing (its parent must\n"
    "                     exist), its report files replaced (default: the database's\n"
    "                     name without .db plus _report, e.g. results_report/)\n"
    "  --title TEXT       the page's title (default: from the parameter file)\n"
    "  --z-bins N         bins over z (default: N/50 samples, from 5 to 48; at most 64)\n"
    "  --input-bins N     bins over every other spread input (default: 10, the bins\n"
    "                     of the terminal summary; from 2 to 64)\n"
    "  --max-points N     points at most in the scatter plot (default 20000: a larger\n"
    "                     sweep is thinned to every k-th engaged sample)\n"
    "  -h, --help         this text\n"
    "\n"
    "Plots are drawn by gnuplot (Debian package gnuplot-nox); RAILCAL_GNUPLOT names\n"
    "another executable. The database is only read, also while a sweep still writes it.\n"
    "Once reading the samples has taken 2 s, a progress line with rate and ETA goes to\n"
    "stderr (redrawn on a terminal, else a line every 10 s), as export and merge do.\n"
    "The page and plots are written into DIR/.report-XXXXXX and moved into DIR once\n"
    "all are whole: a failed report, or one stopped by Ctrl-C or SIGTERM (exit 130 /\n"
    "143), leaves DIR as it was, an earlier report in it untouched.\n"
    "exit codes: 0 the report was written; 2 bad input (a missing or unreadable file,\n"
    "not a railcal database, an unknown option, an unwritable DIR); 1 an internal\n"
    "failure (gnuplot missing or failing: the message says which); 130 / 143 stopped.\n";

static const rc_cli_opt rc_plot_cli_opts[] = {
    RC_CLI_VALUE("--out", "DIR"),
    RC_CLI_MANY("--label", "L"),
    RC_CLI_VALUE("--title", "T"),
};
static const rc_cli_spec rc_plot_cli_spec = RC_CLI_SPEC("plot", "trace.csv...", rc_plot_cli_opts);

static const char rc_plot_usage[] =
    "\n"
    "Plots traces written by `railcal sim FILE --trace TRACE.csv` (columns\n"
    "t,phase,ctrl,I,p,F,x,v,w_sl,w_tg,T_cone,T_cd,N, SI units) as the thesis does:\n"
    "  trace_force      shift force F [N] over t [ms] (OVERRIDE shaded for one trace)\n"
    "  trace_position   rail position x [mm] with the phase boundaries marked\n"
    "  trace_speed      sleeve speed w_sl and gear speed w_tg [rpm]\n"
    "  trace_overview   the three stacked on one time axis\n"
    "Several files (up to 8) are overlaid in each figure, e.g. one trace per z value:\n"
    "  railcal sim S.yaml --set scenario.z=-3 --trace zm3.csv\n"
    "  railcal sim S.yaml --set scenario.z=2 --trace z2.csv\n"
    "  railcal plot zm3.csv z2.csv --label 'z = -3 mm' --label 'z = 2 mm' --out cmp\n"
    "Every plot is NAME.png and NAME.svg with its data NAME.dat and gnuplot script\n"
    "NAME.gp: `gnuplot NAME.gp` in DIR remakes both images after restyling.\n"
    "\n"
    "options:\n"
    "  --out DIR          output directory, created when missing (its parent must\n"
    "                     exist; default: the first file's name without .csv plus\n"
    "                     _plots, e.g. zm3_plots/)\n"
    "  --label TEXT       legend name of the next file in order (repeatable; default\n"
    "                     the file name without .csv)\n"
    "  --title TEXT       the plots' title (default: the labels)\n"
    "  -h, --help         this text\n"
    "\n"
    "Plots are drawn by gnuplot (Debian package gnuplot-nox); RAILCAL_GNUPLOT names\n"
    "another executable.\n"
    "exit codes: 0 the plots were written; 2 bad input (a missing file or one that is\n"
    "not a trace, an unknown option, an unwritable DIR); 1 an internal failure\n"
    "(gnuplot missing or failing).\n";

/* a whole number from min to max */
static bool rc_take_int(const char *s, long min, long max, long *out) {
  char *end;
  errno = 0;
  long v = strtol(s, &end, 10);
  if (errno || end == s || *end || v < min || v > max) return false;
  *out = v;
  return true;
}

/* name without its extension ext (if it has it) plus suffix */
static void rc_default_dir(char *buf, size_t size, const char *name, const char *ext,
                           const char *suffix) {
  size_t n = strlen(name), e = strlen(ext);
  if (n > e && strcmp(name + n - e, ext) == 0) n -= e;
  snprintf(buf, size, "%.*s%s", (int)n, name, suffix);
}

/* what the report holds, on stdout: the page, the sweep's rates and state,
 * the sections beside it */
static void rc_report_print(const rc_report_result *res) {
  printf("railcal report: wrote %s with %d plots\n", res->html, res->plots.n);
  if (res->has_sweep) {
    char r[48], lo[48], hi[48];
    rc_report_format_rate(res->failure_rate, r, sizeof r);
    rc_report_format_ci(res->failure_rate, res->failure_lo, res->failure_hi, lo, hi, sizeof lo);
    const char *of = res->rate_of ? res->rate_of : "samples";
    if (res->neyman) {
      /* Neyman-allocated strata: the stratified estimates; the counts are no estimate */
      const long count[2] = {res->failures, res->blockouts};
      const char *what[2] = {"failure rate", "block-out rate"};
      for (int k = 0; k < 2; k++) {
        rc_report_format_rate(res->strat_rate[k], r, sizeof r);
        rc_report_format_ci(res->strat_rate[k], res->strat_lo[k], res->strat_hi[k], lo, hi,
                            sizeof lo);
        printf("  %s %s (stratified estimate over %d strata of z, Neyman allocation; 95 %% "
               "interval %s .. %s; the plain %ld of %ld weight the strata by their sample counts "
               "and are no estimate)\n",
               what[k], r, res->strata, lo, hi, count[k], res->n);
      }
    } else {
      printf("  failure rate %s (%ld of %s%ld %s did not engage; 95 %% interval %s .. %s)\n",
             r, res->failures, res->rate_of ? "the " : "", res->n, of, lo, hi);
      rc_report_format_rate(res->blockout_rate, r, sizeof r);
      rc_report_format_ci(res->blockout_rate, res->blockout_lo, res->blockout_hi, lo, hi,
                          sizeof lo);
      printf("  block-out rate %s (%ld of %s%ld %s; 95 %% interval %s .. %s)\n", r,
             res->blockouts, res->rate_of ? "the " : "", res->n, of, lo, hi);
      if (res->strata > 0) {
        rc_report_format_rate(res->strat_rate[0], r, sizeof r);
        rc_report_format_ci(res->strat_rate[0], res->strat_lo[0], res->strat_hi[0], lo, hi,
                            sizeof lo);
        printf("  stratified on z over %d strata: failure rate %s (95 %% interval %s .. %s)\n",
               res->strata, r, lo, hi);
      }
    }
    /* the block-outs that never stalled, as batch says them under its block-out rate */
    if (res->unstalled > 0)
      printf("  %ld of the %ld block-outs%s never stalled (t_stall 0): still indexing when t_max "
             "struck after a long synchronization, a block-out by the t_max rule, not a stall "
             "on the chamfers (docs/model.md)\n",
             res->unstalled, res->unstalled_of, res->rate_of ? " of all the rows" : "");
    /* a sweep that did not finish says so, as the page does */
    if (res->status[0] && strcmp(res->status, "done") != 0 && !res->prefix)
      printf("  the sweep is %s: %ld of its %ld samples are reported, not a prefix of its "
             "range (a --partial merge with shards missing): run the missing shards, then merge "
             "every shard's own database again\n", res->status, res->committed, res->planned);
    else if (!strcmp(res->status, "running"))
      printf("  the sweep is still running (or was killed): %ld of its %ld samples are "
             "committed and reported; report again when it is done, or continue a killed one "
             "with `%s batch ... --resume`\n", res->committed, res->planned, rc_cli_exe_name());
    else if (res->status[0] && strcmp(res->status, "done") != 0)
      printf("  the sweep is %s: %ld of its %ld samples are committed and reported (continue "
             "it with `%s batch ... --resume`)\n", res->status, res->committed, res->planned,
             rc_cli_exe_name());
    if (res->has_cycle)
      printf("  the report covers the drive-cycle study\n");
    else if (res->summary_fresh)
      printf(
          "  the summary table does not match the committed samples (an unfinished or "
          "interrupted sweep): the statistics are of a summary built afresh over them\n");
    else if (!res->summary_used)
      printf(
          "  the summary table does not match the committed samples and the study cannot "
          "be rebuilt from its run row: counts and rates only, no statistics\n");
  }
  if (res->has_tune) printf("  the report covers the tuning run\n");
  if (res->has_rare) printf("  the report covers the subset simulation (railcal rare)\n");
}

/* the reads' progress line and the test seam RAILCAL_TEST_SIGNAL=SIG@ROWS:
 * SIG raised once ROWS row reads are done (every few thousand and the last;
 * 0: before the first) */
typedef struct rc_report_tick {
  rc_cli_read_progress pr;
  int raise_signal;
  uint64_t raise_at;
} rc_report_tick;

/* the reads' progress; their last line as soon as both passes are done (the
 * plots and the page follow, not counted in its rate) */
static void rc_report_rows(void *user, uint64_t done, uint64_t total) {
  rc_report_tick *t = user;
  if (t->raise_signal && done >= t->raise_at) {
    const int sig = t->raise_signal;
    t->raise_signal = 0;
    raise(sig);
  }
  rc_cli_read_progress *p = &t->pr;
  rc_cli_read_rows(p, done, total);
  if (total > 0 && done >= total && p->pg.out) {
    /* one last line (rows a live sweep commits meanwhile draw no second one) */
    rc_cli_read_progress_end(p, true);
    p->pg.out = NULL;
    p->shown = false;
  }
}

int rc_cmd_report(int argc, char **argv) {
  const char *db = NULL, *out = NULL;
  rc_report_opts o = {.exe = rc_cli_exe_name()};
  if (rc_cli_check(&rc_report_cli_spec, argc, argv, 1)) return 2;
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    bool has_arg = i + 1 < argc;
    long v;
    if (rc_cli_help(&rc_report_cli_spec, rc_report_usage, a)) {
      return 0;
    } else if (strcmp(a, "--out") == 0) {
      if (!has_arg) return rc_cli_usage_error("report", "--out needs a directory");
      out = argv[++i];
    } else if (strcmp(a, "--title") == 0) {
      if (!has_arg) return rc_cli_usage_error("report", "--title needs a text");
      o.title = argv[++i];
    } else if (strcmp(a, "--z-bins") == 0) {
      if (!has_arg || !rc_take_int(argv[++i], 1, 64, &v))
        return rc_cli_usage_error("report", "--z-bins needs a number from 1 to 64");
      o.z_bins = (int)v;
    } else if (strcmp(a, "--input-bins") == 0) {
      /* one bin tests nothing (its chi-square has no alternative): from 2 */
      if (!has_arg || !rc_take_int(argv[++i], 2, 64, &v))
        return rc_cli_usage_error("report", "--input-bins needs a number from 2 to 64 (one bin "
                                  "cannot show whether an input changes the failure rate)");
      o.input_bins = (int)v;
    } else if (strcmp(a, "--max-points") == 0) {
      if (!has_arg || !rc_take_int(argv[++i], 1, 10000000, &v))
        return rc_cli_usage_error("report", "--max-points needs a number from 1 to 10000000");
      o.max_points = v;
    } else if (a[0] == '-') {
      return rc_cli_usage_error("report", "unknown option '%s'", a);
    } else if (!db) {
      db = a;
    } else {
      return rc_cli_usage_error("report", "one database only ('%s' and '%s')", db, a);
    }
  }
  if (!db) return rc_cli_usage_error("report", "no results database given");
  char dir[PATH_MAX];
  if (out)
    snprintf(dir, sizeof dir, "%s", out);
  else
    rc_default_dir(dir, sizeof dir, db, ".db", "_report");

  rc_report_result *res = malloc(sizeof *res);
  if (!res) {
    fputs("railcal report: out of memory\n", stderr);
    return 1;
  }
  /* the line of the reads of the samples (both passes: the aggregate and the
   * streaming one), as export's and merge's */
  rc_report_tick tick = {0};
  if (rc_cli_test_signal("report", &tick.raise_signal, &tick.raise_at)) {
    free(res);
    return 2;
  }
  rc_cli_read_progress_start(&tick.pr, "report", false);
  tick.pr.pg.what = "row reads";
  o.progress = rc_report_rows;
  o.progress_user = &tick;
  /* Ctrl-C and kill: the report stops at its next stage, DIR as it was (the
   * page and plots are moved in only once all are whole) */
  volatile sig_atomic_t *stop = rc_cli_stop_catch();
  o.stop = stop;
  if (tick.raise_signal && tick.raise_at == 0) rc_report_rows(&tick, 0, 0);
  rc_diag diag = {{0}};
  rc_status st = rc_report_write(db, dir, &o, res, &diag);
  rc_cli_stop_release();
  rc_cli_read_progress_end(&tick.pr, st == RC_OK);
  int code = rc_status_exit_code(st);
  if (st != RC_OK && *stop) {
    /* stopped before the files moved in: a gnuplot stopped with it failed too */
    fprintf(stderr, "railcal report: interrupted: nothing written to %s (a report there "
                    "before is as it was)\n", dir);
    code = rc_cli_stop_code();
  } else if (st != RC_OK) {
    fprintf(stderr, "railcal report: %s\n", diag.msg[0] ? diag.msg : rc_status_name(st));
  } else {
    rc_report_print(res);
  }
  free(res);
  return code;
}

int rc_cli_plots_interrupted(const char *cmd, const char *dir, const rc_plot_list *made) {
  if (made->n == 0) {
    fprintf(stderr, "railcal %s: interrupted: no plot written to %s\n", cmd, dir);
    return rc_cli_stop_code();
  }
  fprintf(stderr, "railcal %s: interrupted: written whole to %s:", cmd, dir);
  for (int i = 0; i < made->n; i++) fprintf(stderr, "%s %s", i ? "," : "", made->name[i]);
  fprintf(stderr, " (.png .svg .dat .gp); no plot is partial\n");
  return rc_cli_stop_code();
}

int rc_cmd_plot(int argc, char **argv) {
  const char *files[RC_TRACE_MAX_FILES], *labels[RC_TRACE_MAX_FILES] = {NULL};
  const char *out = NULL, *title = NULL;
  int n = 0, n_labels = 0;
  if (rc_cli_check(&rc_plot_cli_spec, argc, argv, 1)) return 2;
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    bool has_arg = i + 1 < argc;
    if (rc_cli_help(&rc_plot_cli_spec, rc_plot_usage, a)) {
      return 0;
    } else if (strcmp(a, "--out") == 0) {
      if (!has_arg) return rc_cli_usage_error("plot", "--out needs a directory");
      out = argv[++i];
    } else if (strcmp(a, "--title") == 0) {
      if (!has_arg) return rc_cli_usage_error("plot", "--title needs a text");
      title = argv[++i];
    } else if (strcmp(a, "--label") == 0) {
      if (!has_arg) return rc_cli_usage_error("plot", "--label needs a text");
      if (n_labels >= RC_TRACE_MAX_FILES)
        return rc_cli_usage_error("plot", "more than %d --label options", RC_TRACE_MAX_FILES);
      labels[n_labels++] = argv[++i];
    } else if (a[0] == '-' && a[1] != '\0') {
      return rc_cli_usage_error("plot", "unknown option '%s'", a);
    } else {
      if (n >= RC_TRACE_MAX_FILES)
        return rc_cli_usage_error("plot", "more than %d trace files", RC_TRACE_MAX_FILES);
      files[n++] = a;
    }
  }
  if (n == 0) return rc_cli_usage_error("plot", "no trace file given");
  if (n_labels > n)
    return rc_cli_usage_error("plot", "%d --label options for %d trace files", n_labels, n);
  char dir[PATH_MAX];
  if (out)
    snprintf(dir, sizeof dir, "%s", out);
  else
    rc_default_dir(dir, sizeof dir, files[0], ".csv", "_plots");

  /* Ctrl-C and kill: the plot being drawn is finished (or, its gnuplot stopped
   * too, removed by the failure path) rather than left half written */
  rc_plot_list made = {0};
  rc_diag diag = {{0}};
  volatile sig_atomic_t *stop = rc_cli_stop_catch();
  rc_status st = rc_trace_plot(files, n, labels, title, dir, &made, &diag);
  rc_cli_stop_release();
  if (*stop) return rc_cli_plots_interrupted("plot", dir, &made);
  if (st != RC_OK) {
    fprintf(stderr, "railcal plot: %s\n", diag.msg[0] ? diag.msg : rc_status_name(st));
    return rc_status_exit_code(st);
  }
  printf("railcal plot: %d trace%s into %s:", n, n == 1 ? "" : "s", dir);
  for (int i = 0; i < made.n; i++) printf(" %s.png", made.name[i]);
  printf(" (and .svg, .dat, .gp)\n");
  return 0;
}

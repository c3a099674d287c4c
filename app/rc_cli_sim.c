/* rc_cli_sim.c - `railcal sim`: one preselection, summary or JSON. */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "app/rc_cli.h"
#include <limits.h>

#include <unistd.h>

#include "batch/rc_batch.h"
#include "batch/rc_stats.h"
#include "report/rc_report.h"
#include "report/rc_trace_plot.h"

static const rc_cli_opt rc_sim_cli_opts[] = {
    RC_CLI_MANY("--set", "k=v"),
    RC_CLI_VALUE("--trace", "out.csv"),
    RC_CLI_VALUE("--plot", "DIR"),
    RC_CLI_VALUE("--seed", "S"),
    RC_CLI_VALUE("--sample", "I"),
    RC_CLI_VALUE("--failures", "LIST"),
    RC_CLI_FLAG("--json"),
    RC_CLI_FLAG("--quiet"),
};
static const rc_cli_spec rc_sim_cli_spec = RC_CLI_SPEC("sim", "FILE", rc_sim_cli_opts);

static const char rc_sim_usage[] =
    "\n"
    "Simulates one gear preselection with the parameter file FILE and prints its\n"
    "outcome, the time spent in each phase and the metrics, with units.\n"
    "\n"
    "options:\n"
    "  --set key.path=value  override one parameter (repeatable), e.g.\n"
    "                        --set scenario.z=-3.5  --set \"scenario.w_cc=2500 rpm\"\n"
    "                        --set gearbox.ratio.2=2.3\n"
    "  --trace out.csv       write the trace (every solver.trace_every steps):\n"
    "                        " RC_TRACE_CSV_NAMES " (SI)\n"
    "  --plot DIR            write the trace to DIR/trace.csv (or to --trace's file)\n"
    "                        and plot it into DIR with gnuplot, as `railcal plot`\n"
    "                        does: trace_force, trace_position (phase boundaries\n"
    "                        marked), trace_speed and trace_overview, each as .png,\n"
    "                        .svg, .dat and .gp (gnuplot: Debian package gnuplot-nox)\n"
    "  --json                print one JSON object instead of the summary: outcome,\n"
    "                        t_engage, t_p1, t_p2, t_p3, t_fly, t_p4, t_stall,\n"
    "                        t_override, F_peak, v_ring, v_gear, w_lockin,\n"
    "                        dw_peak_p4, E_f, P_f_peak, blocking_safety,\n"
    "                        index_margin, index_margin_min, t_wait, margin (SI\n"
    "                        units; null where a metric is undefined)\n"
    "  --seed S, --sample I  sensor-noise stream of the run (controller.sigma_x > 0):\n"
    "                        sample I of a sweep with seed S (default 0, 0); the\n"
    "                        worst-case commands of `railcal batch` use them\n"
    "  --failures LIST       the failure outcomes the margin counts (default all:\n"
    "                        BLOCKOUT,SYNC_FAIL,EARLY_UNBLOCK,DESYNC_ABORT,TIMEOUT,\n"
    "                        NUMERIC); another failure has margin 1 (SPEC 8.1)\n"
    "  --quiet               no progress line (shown on stderr when a run takes\n"
    "                        longer than 2 s)\n"
    "  -h, --help            this text\n"
    "\n"
    "exit codes: 0 the simulation ran, whatever its outcome (a block-out is a\n"
    "result, not an error); 2 bad input; 1 internal failure (with --plot: also a\n"
    "missing or failing gnuplot).\n";

/* one CSV row, every column of RC_TRACE_COLUMNS */
static void rc_trace_csv(void *user, const rc_trace_row *rc_trace_r_) {
  fprintf((FILE *)user, RC_TRACE_CSV_FORMAT "\n", RC_TRACE_CSV_ARGS);
}

/* a value with its unit, or "-" when undefined */
static void rc_line(const char *name, double v, double scale, const char *unit, const char *note) {
  if (isfinite(v))
    printf("  %-18s %10.4g %-6s %s\n", name, v * scale, unit, note);
  else
    printf("  %-18s %10s %-6s %s\n", name, "-", unit, note);
}

static void rc_summary(const rc_model *m, const rc_result *r, const char *file) {
  printf("railcal sim %s\n", file);
  printf("  gears %s -> %s, z = %.4g mm\n", rc_gear_names[m->current_gear],
         rc_gear_names[m->target_gear], r->z * 1e3);
  printf("  %-18s %10s\n", "outcome", rc_outcome_name(r->outcome));
  rc_line("t_engage", r->t_engage, 1e3, "ms", "command -> engaged");
  if (m->start == RC_START_SPEED_CROSSING)
    rc_line("t_wait", r->t_wait, 1e3, "ms", "request -> command (speed crossing)");
  printf("phases\n");
  rc_line("t_p1", r->t_p1, 1e3, "ms", "pre-synchronization");
  rc_line("t_p2", r->t_p2, 1e3, "ms", "speed synchronization");
  rc_line("t_p3", r->t_p3, 1e3, "ms", "ring unblocking");
  rc_line("t_fly", r->t_fly, 1e3, "ms", "free fly");
  rc_line("t_p4", r->t_p4, 1e3, "ms", "indexing and engagement");
  rc_line("t_stall", r->t_stall, 1e3, "ms", "stalled on a chamfer");
  rc_line("t_override", r->t_override, 1e3, "ms", "in OVERRIDE");
  printf("metrics\n");
  rc_line("F_peak", r->F_peak, 1, "N", "peak shift force");
  rc_line("v_ring", r->v_ring, 1e3, "mm/s", "ring impact speed");
  rc_line("v_gear", r->v_gear, 1e3, "mm/s", "speed at the gear splines");
  rc_line("w_lockin", r->w_lockin, 1, "rad/s", "relative speed at lock-in");
  rc_line("dw_peak_p4", r->dw_peak_p4, 1, "rad/s", "peak |w_sl - w_tg| in P4");
  rc_line("E_f", r->E_f, 1, "J", "cone friction work");
  rc_line("P_f_peak", r->P_f_peak, 1, "W", "peak friction power");
  rc_line("blocking_safety", r->blocking_safety, 1, "-", "T_c/T_I (> 1: ring blocks)");
  rc_line("index_margin", r->index_margin, 1, "-", "T_I/|T_ext| at contact");
  rc_line("index_margin_min", r->index_margin_min, 1, "-", "its minimum while moving");
  rc_line("margin", r->margin, 1, "-", "failure margin (> 0 success, <= 0 failure)");
}

/* rc_run, stepped in chunks so that a long run shows its progress on out (after
 * 2 s, then every second; RAILCAL_PROGRESS_AFTER=S in the environment says after
 * S seconds and then every min(S, 1) s, for tests); the steps and so the result
 * are those of rc_run */
static void rc_sim_progress(const rc_model *m, const rc_inputs *in, rc_data *d,
                            const rc_trace *trace, FILE *out) {
  const long chunk = 1L << 16;
  double after = 2.0, every = 1.0;
  const char *env = getenv("RAILCAL_PROGRESS_AFTER");
  if (env && *env) {
    char *end;
    double v = strtod(env, &end);
    if (!*end && v >= 0.0) {
      after = v;
      every = v < 1.0 ? v : 1.0;
    }
  }
  double t0 = rc_clock(), shown = -1.0;
  bool tty = out && isatty(fileno(out));
  rc_sim_reset(m, in, d);
  rc_outcome o = RC_OUTCOME_NONE;
  while (o == RC_OUTCOME_NONE) {
    for (long k = 0; k < chunk && o == RC_OUTCOME_NONE; k++) o = rc_sim_step(m, d, trace);
    double el = rc_clock() - t0;
    if (out && o == RC_OUTCOME_NONE && el >= after && (shown < 0.0 || el - shown >= every)) {
      shown = el;
      fprintf(out, "%ssim: %ld steps, t = %.4g s of at most %.4g s, %.0f s%s", tty ? "\r" : "",
              d->step, (double)d->step * m->dt, m->t_max, el, tty ? "" : "\n");
      fflush(out);
    }
  }
  if (out && shown >= 0.0 && tty) fputc('\n', out);
}

int rc_cmd_sim(int argc, char **argv) {
  rc_cli_common c = {0};
  const char *trace_path = NULL, *plot_dir = NULL;
  bool quiet = false;
  bool json = false;
  unsigned long long seed = 0, sample = 0;
  unsigned failure_set = 0;
  if (rc_cli_check(&rc_sim_cli_spec, argc, argv, 1)) return 2;
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    int taken = rc_cli_take_set("sim", &c, argc, argv, &i);
    if (taken < 0) return 2;
    if (taken) continue;
    if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
      rc_cli_synopsis(&rc_sim_cli_spec, "usage: ", stdout);
      fputs(rc_sim_usage, stdout);
      return 0;
    } else if (strcmp(a, "--json") == 0) {
      json = true;
    } else if (strcmp(a, "--quiet") == 0) {
      quiet = true;
    } else if (strcmp(a, "--seed") == 0 || strcmp(a, "--sample") == 0) {
      char *end;
      if (i + 1 >= argc || argv[i + 1][0] == '-')
        return rc_cli_usage_error("sim", "%s needs a whole number >= 0", a);
      unsigned long long v = strtoull(argv[++i], &end, 10);
      if (*end) return rc_cli_usage_error("sim", "%s needs a whole number >= 0", a);
      if (a[2] == 's' && a[3] == 'e' && a[4] == 'e')
        seed = v;
      else
        sample = v;
    } else if (strcmp(a, "--failures") == 0) {
      char err[256];
      if (i + 1 >= argc) return rc_cli_usage_error("sim", "--failures needs a list of outcomes");
      if (!rc_failure_set_parse(argv[++i], &failure_set, err, sizeof err))
        return rc_cli_usage_error("sim", "--failures: %s", err);
    } else if (strcmp(a, "--plot") == 0) {
      if (i + 1 >= argc) return rc_cli_usage_error("sim", "--plot needs a directory");
      plot_dir = argv[++i];
    } else if (strcmp(a, "--trace") == 0) {
      if (i + 1 >= argc) return rc_cli_usage_error("sim", "--trace needs a file name");
      trace_path = argv[++i];
    } else if (a[0] == '-') {
      return rc_cli_usage_error("sim", "unknown option '%s'", a);
    } else if (!c.file) {
      c.file = a;
    } else {
      return rc_cli_usage_error("sim", "one parameter file only ('%s' and '%s')", c.file, a);
    }
  }
  if (!c.file) return rc_cli_usage_error("sim", "no parameter file given");

  rc_param_set *set = malloc(sizeof *set);
  rc_model *m = malloc(sizeof *m);
  rc_data *d = malloc(sizeof *d);
  FILE *tf = NULL;
  char trace_tmp[PATH_MAX + 32] = "";
  int code = 1;
  if (!set || !m || !d) {
    fputs("railcal sim: out of memory\n", stderr);
    goto cleanup;
  }
  code = rc_cli_load(&c, set, m);
  if (code) goto cleanup;
  m->failure_set = failure_set;

  /* --plot: gnuplot and the directory first, the trace into it unless --trace says */
  char plot_trace[PATH_MAX + 16];
  if (plot_dir) {
    char gnuplot[PATH_MAX];
    rc_diag pd = {{0}};
    if (!rc_gnuplot_find(gnuplot, sizeof gnuplot)) {
      fprintf(stderr, "railcal sim: %s\n", RC_GNUPLOT_MISSING);
      code = 1;
      goto cleanup;
    }
    rc_status pst = rc_mkdir_p(plot_dir, &pd);
    if (pst != RC_OK) {
      fprintf(stderr, "railcal sim: %s\n", pd.msg);
      code = rc_status_exit_code(pst);
      goto cleanup;
    }
    if (!trace_path) {
      snprintf(plot_trace, sizeof plot_trace, "%s/trace.csv", plot_dir);
      trace_path = plot_trace;
    }
  }

  rc_trace trace = {0};
  if (trace_path) {
    /* written under a temporary name, renamed once complete (a device or FIFO
     * in place) */
    if (!rc_cli_write_in_place(trace_path))
      snprintf(trace_tmp, sizeof trace_tmp, "%s.tmp%ld", trace_path, (long)getpid());
    tf = fopen(trace_tmp[0] ? trace_tmp : trace_path, "w");
    if (!tf) {
      fprintf(stderr, "railcal sim: cannot write trace '%s': %s\n", trace_path, strerror(errno));
      code = 2;
      goto cleanup;
    }
    fputs(RC_TRACE_CSV_NAMES "\n", tf);
    trace = (rc_trace){rc_trace_csv, tf};
  }
  rc_inputs in = rc_inputs_nominal(m);
  in.seed = seed;
  in.sample = sample;
  rc_sim_progress(m, &in, d, trace_path ? &trace : NULL, quiet ? NULL : stderr);
  if (json)
    rc_json_result(stdout, &d->res);
  else
    rc_summary(m, &d->res, c.file);
  code = 0;
  if (tf) {
    bool bad = fflush(tf) != 0 || ferror(tf);
    bad |= fclose(tf) != 0;
    tf = NULL;
    if (bad || (trace_tmp[0] && rename(trace_tmp, trace_path) != 0)) {
      fprintf(stderr, "railcal sim: cannot write trace '%s': %s\n", trace_path,
              errno ? strerror(errno) : "write error");
      if (trace_tmp[0]) unlink(trace_tmp);
      code = 1;
    }
  }
  if (plot_dir && code == 0) {
    char label[64], title[PATH_MAX + 128];
    const rc_result *r = &d->res;
    snprintf(label, sizeof label, "z = %.4g mm", r->z * 1e3);
    if (isfinite(r->t_engage))
      snprintf(title, sizeof title, "railcal sim %s: %s in %.4g ms, z = %.4g mm", c.file,
               rc_outcome_name(r->outcome), r->t_engage * 1e3, r->z * 1e3);
    else
      snprintf(title, sizeof title, "railcal sim %s: %s, z = %.4g mm", c.file,
               rc_outcome_name(r->outcome), r->z * 1e3);
    const char *files[1] = {trace_path}, *labels[1] = {label};
    rc_plot_list made;
    rc_diag pd = {{0}};
    rc_status pst = rc_trace_plot(files, 1, labels, title, plot_dir, &made, &pd);
    if (pst != RC_OK) {
      fprintf(stderr, "railcal sim: %s\n", pd.msg);
      code = rc_status_exit_code(pst);
    } else if (!json) {
      printf("plots\n  %s/trace_overview.png (and trace_force, trace_position, trace_speed; "
             ".png .svg .dat .gp)\n",
             plot_dir);
    }
  }
cleanup:
  if (tf) {
    fclose(tf);
    if (trace_tmp[0]) unlink(trace_tmp);
  }
  free(d);
  free(m);
  free(set);
  return code;
}

/* rc_cli_sim.c - `railcal sim`: one preselection, summary or JSON. */
#include <errno.h>
#include <float.h>
#include <limits.h>
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "app/rc_cli.h"

#include "batch/rc_batch.h"
#include "batch/rc_blocking.h"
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
    "outcome, the time spent in each phase and the metrics, with units; below them\n"
    "the warning of the batch summary when blocking_safety < 1 and\n"
    "synchronizer.enforce_blocking is true (the ring assumed to block where it could\n"
    "not: docs/model.md, \"The blocking assumption\").\n"
    "\n"
    "options:\n"
    "  --set key.path=value  override one parameter (repeatable), e.g.\n"
    "                        --set scenario.z=-3.5  --set \"scenario.w_cc=2500 rpm\"\n"
    "                        --set gearbox.ratio.2=2.3\n"
    "  --trace out.csv       write the trace (every solver.trace_every steps):\n"
    "                        " RC_TRACE_CSV_NAMES " (SI);\n"
    "                        an existing file is replaced (a re-run's trace), but\n"
    "                        never FILE or its base: files nor an SQLite database\n"
    "                        (refused, exit 2)\n"
    "  --plot DIR            write the trace to DIR/trace.csv (or to --trace's file)\n"
    "                        and plot it into DIR (created when missing; its parent\n"
    "                        must exist) with gnuplot, as `railcal plot`\n"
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
    "                        worst-case commands of `railcal batch` use them;\n"
    "                        with sigma_x = 0 they change nothing (a note on\n"
    "                        stderr says so)\n"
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

/* one line of the summary below the outcome: a metric of rc_result scaled into
 * its unit, or (field RC_SIM_HEADING) a heading */
typedef struct rc_sim_line {
  const char *name;
  size_t field;      /* offset of the double in rc_result */
  double scale;      /* SI -> the unit shown */
  const char *unit, *note;
} rc_sim_line;

#define RC_SIM_HEADING ((size_t)-1)
#define RC_SIM_LINE(f, scale, unit, note) {#f, offsetof(rc_result, f), (scale), (unit), (note)}
#define RC_SIM_HEAD(text) {(text), RC_SIM_HEADING, 0, NULL, NULL}

/* the summary in print order; t_wait only for a start at a speed crossing */
static const rc_sim_line rc_sim_lines[] = {
    RC_SIM_LINE(t_engage, 1e3, "ms", "command -> engaged"),
    RC_SIM_LINE(t_wait, 1e3, "ms", "request -> command (speed crossing)"),
    RC_SIM_HEAD("phases"),
    RC_SIM_LINE(t_p1, 1e3, "ms", "pre-synchronization"),
    RC_SIM_LINE(t_p2, 1e3, "ms", "speed synchronization"),
    RC_SIM_LINE(t_p3, 1e3, "ms", "ring unblocking"),
    RC_SIM_LINE(t_fly, 1e3, "ms", "free fly"),
    RC_SIM_LINE(t_p4, 1e3, "ms", "indexing and engagement"),
    RC_SIM_LINE(t_stall, 1e3, "ms", "stalled on a chamfer"),
    RC_SIM_LINE(t_override, 1e3, "ms", "in OVERRIDE"),
    RC_SIM_HEAD("metrics"),
    RC_SIM_LINE(F_peak, 1, "N", "peak shift force"),
    RC_SIM_LINE(v_ring, 1e3, "mm/s", "ring impact speed"),
    RC_SIM_LINE(v_gear, 1e3, "mm/s", "speed at the gear splines"),
    RC_SIM_LINE(w_lockin, 1, "rad/s", "relative speed at lock-in"),
    RC_SIM_LINE(dw_peak_p4, 1, "rad/s", "peak |w_sl - w_tg| in P4"),
    RC_SIM_LINE(E_f, 1, "J", "cone friction work"),
    RC_SIM_LINE(P_f_peak, 1, "W", "peak friction power"),
    RC_SIM_LINE(blocking_safety, 1, "-", "T_c/T_I (> 1: ring blocks)"),
    RC_SIM_LINE(index_margin, 1, "-", "T_I/|T_ext| at contact"),
    RC_SIM_LINE(index_margin_min, 1, "-", "its minimum while moving"),
    RC_SIM_LINE(margin, 1, "-", "failure margin (> 0 success, <= 0 failure)"),
};

static void rc_summary(const rc_model *m, const rc_result *r, const char *file) {
  printf("railcal sim %s\n", file);
  printf("  gears %s -> %s, z = %.4g mm\n", rc_gear_names[m->current_gear],
         rc_gear_names[m->target_gear], r->z * 1e3);
  printf("  %-18s %10s\n", "outcome", rc_outcome_name(r->outcome));
  for (size_t k = 0; k < sizeof rc_sim_lines / sizeof rc_sim_lines[0]; k++) {
    const rc_sim_line *l = &rc_sim_lines[k];
    if (l->field == RC_SIM_HEADING) {
      printf("%s\n", l->name);
      continue;
    }
    if (l->field == offsetof(rc_result, t_wait) && m->start != RC_START_SPEED_CROSSING) continue;
    double v;
    memcpy(&v, (const char *)r + l->field, sizeof v);
    /* the label follows the command (docs/model.md 9.2): a neutral run ends at x = 0 */
    const char *note = l->note;
    if (l->field == offsetof(rc_result, t_engage) && m->command == RC_CMD_NEUTRAL)
      note = "command -> neutral (x = 0)";
    /* 4 significant digits; from 10 000 on the whole number (not 1e+05) */
    if (isfinite(v) && fabs(v * l->scale) >= 1e4 && fabs(v * l->scale) < 1e15)
      printf("  %-18s %10.0f %-6s %s\n", l->name, v * l->scale, l->unit, note);
    else if (isfinite(v))
      printf("  %-18s %10.4g %-6s %s\n", l->name, v * l->scale, l->unit, note);
    else
      printf("  %-18s %10s %-6s %s\n", l->name, "-", l->unit, note);
  }
  /* the ring assumed to block where it could not: the line of the batch summary
   * and the report, for this one run */
  char warn[400];
  if (rc_blocking_warning(m->enforce_blocking, 1, r->blocking_safety, r->blocking_safety, warn,
                          sizeof warn))
    printf("%s\n", warn);
}

/* the stop of a traced run (Ctrl-C, kill) and its RAILCAL_TEST_SIGNAL=SIG@STEP seam */
typedef struct rc_sim_stop {
  volatile sig_atomic_t *flag; /* NULL: not caught */
  int raise_signal;            /* raised once as step raise_at begins (0: none) */
  uint64_t raise_at;           /* plant steps */
} rc_sim_stop;

/* rc_run, stepped in chunks so that a long run shows its progress on out (after
 * 2 s, then every second; RAILCAL_PROGRESS_AFTER=S in the environment says after
 * S seconds and then every min(S, 1) s, for tests); the steps and so the result
 * are those of rc_run */
static void rc_sim_progress(const rc_model *m, const rc_inputs *in, rc_data *d,
                            const rc_trace *trace, FILE *out, rc_sim_stop *stop) {
  const long chunk = 1L << 16;
  double after = 2.0, every = 1.0;
  const char *env = getenv("RAILCAL_PROGRESS_AFTER");
  double v;
  if (env && rc_cli_parse_double(env, 0.0, DBL_MAX, &v)) {
    after = v;
    every = v < 1.0 ? v : 1.0;
  }
  double t0 = rc_clock(), shown = -1.0;
  bool tty = out && isatty(fileno(out));
  rc_sim_reset(m, in, d);
  rc_outcome o = RC_OUTCOME_NONE;
  while (o == RC_OUTCOME_NONE) {
    for (long k = 0; k < chunk && o == RC_OUTCOME_NONE; k++) {
      if (stop->raise_signal && (uint64_t)d->step == stop->raise_at) {
        const int sig = stop->raise_signal;
        stop->raise_signal = 0;
        raise(sig);
      }
      /* a stop ends the run between two steps (the caller removes the trace) */
      if (stop->flag && *stop->flag) {
        if (out && shown >= 0.0 && tty) fputc('\n', out);
        return;
      }
      o = rc_sim_step(m, d, trace);
    }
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

/* the command line of sim */
typedef struct rc_sim_opts {
  rc_cli_common c;
  const char *trace_path, *plot_dir;
  bool quiet, json;
  const char *noise_opt, *noise_val; /* the last of --seed, --sample given (NULL: none) */
  uint64_t seed, sample;       /* the sensor-noise stream */
  unsigned failure_set;        /* the failures the margin counts (0: all) */
  char plot_trace[PATH_MAX + 16];  /* --plot without --trace: DIR/trace.csv */
  bool plot_made;              /* the --plot directory did not exist before sim */
} rc_sim_opts;

/* the command line into o: -1 to run, else the exit code (0 after --help) */
static int rc_sim_parse(int argc, char **argv, rc_sim_opts *o) {
  if (rc_cli_check(&rc_sim_cli_spec, argc, argv, 1)) return 2;
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    int taken = rc_cli_take_set("sim", &o->c, argc, argv, &i);
    if (taken < 0) return 2;
    if (taken) continue;
    if (rc_cli_help(&rc_sim_cli_spec, rc_sim_usage, a)) {
      return 0;
    } else if (strcmp(a, "--json") == 0) {
      o->json = true;
    } else if (strcmp(a, "--quiet") == 0) {
      o->quiet = true;
    } else if (strcmp(a, "--seed") == 0 || strcmp(a, "--sample") == 0) {
      uint64_t *v = strcmp(a, "--seed") == 0 ? &o->seed : &o->sample;
      if (i + 1 >= argc || !rc_cli_parse_u64(argv[++i], 0, UINT64_MAX, v))
        return rc_cli_usage_error("sim", "%s needs " RC_CLI_U64_RANGE, a);
      o->noise_opt = a;
      o->noise_val = argv[i];
    } else if (strcmp(a, "--failures") == 0) {
      char err[256];
      if (i + 1 >= argc) return rc_cli_usage_error("sim", "--failures needs a list of outcomes");
      if (!rc_failure_set_parse(argv[++i], &o->failure_set, err, sizeof err))
        return rc_cli_usage_error("sim", "--failures: %s", err);
    } else if (strcmp(a, "--plot") == 0) {
      if (i + 1 >= argc) return rc_cli_usage_error("sim", "--plot needs a directory");
      o->plot_dir = argv[++i];
    } else if (strcmp(a, "--trace") == 0) {
      if (i + 1 >= argc) return rc_cli_usage_error("sim", "--trace needs a file name");
      o->trace_path = argv[++i];
    } else if (a[0] == '-') {
      return rc_cli_usage_error("sim", "unknown option '%s'", a);
    } else if (!o->c.file) {
      o->c.file = a;
    } else {
      return rc_cli_usage_error("sim", "one parameter file only ('%s' and '%s')", o->c.file, a);
    }
  }
  if (!o->c.file) return rc_cli_usage_error("sim", "no parameter file given");
  return -1;
}

/* --plot: gnuplot and the directory first, the trace into it unless --trace
 * says; 0 or the exit code */
static int rc_sim_plot_prepare(rc_sim_opts *o) {
  char gnuplot[PATH_MAX];
  rc_diag pd = {{0}};
  if (!rc_gnuplot_find(gnuplot, sizeof gnuplot)) {
    fprintf(stderr, "railcal sim: %s\n", RC_GNUPLOT_MISSING);
    return 1;
  }
  struct stat sb;
  o->plot_made = stat(o->plot_dir, &sb) != 0;
  rc_status pst = rc_mkdir_p(o->plot_dir, &pd);
  if (pst != RC_OK) {
    fprintf(stderr, "railcal sim: %s\n", pd.msg);
    return rc_status_exit_code(pst);
  }
  return 0;
}

/* the trace file (--trace, or --plot's DIR/trace.csv) is never one of the
 * files the parameters came from (the file, its base: chain) nor a database;
 * 0 or 2 (printed) */
static int rc_sim_output_check(rc_sim_opts *o, const rc_param_set *set) {
  if (o->plot_dir && !o->trace_path) {
    snprintf(o->plot_trace, sizeof o->plot_trace, "%s/trace.csv", o->plot_dir);
    o->trace_path = o->plot_trace;
  }
  if (!o->trace_path) return 0;
  rc_cli_input in[sizeof set->files / sizeof set->files[0]];
  int n = rc_cli_param_inputs(set, "the parameter file", "a base: file of the parameter file",
                              in, (int)(sizeof in / sizeof in[0]));
  return rc_cli_output_check("sim", o->plot_trace[0] ? "--plot's trace" : "--trace",
                             o->trace_path, in, n, true);
}

/* the trace file with its header, written under a temporary name (into tmp,
 * "" for a device or FIFO written in place) renamed once complete; 0 or 2 */
static int rc_sim_trace_open(const char *path, char *tmp, size_t size, FILE **tf) {
  if (!rc_cli_write_in_place(path)) snprintf(tmp, size, "%s.tmp%ld", path, (long)getpid());
  *tf = fopen(tmp[0] ? tmp : path, "w");
  if (!*tf) {
    fprintf(stderr, "railcal sim: cannot write trace '%s': %s\n", path, strerror(errno));
    return 2;
  }
  fputs(RC_TRACE_CSV_NAMES "\n", *tf);
  return 0;
}

/* the trace of a stopped run: its temporary removed (a device or FIFO keeps
 * what it was given), the plot directory removed when sim made it and it is
 * empty; one line on stderr, and the exit code of the stop (130 or 143) */
static int rc_sim_interrupted(const rc_sim_opts *o, const rc_model *m, const rc_data *d,
                              FILE *tf, const char *tmp) {
  fclose(tf);
  if (tmp[0]) unlink(tmp);
  if (o->plot_made) rmdir(o->plot_dir);
  fprintf(stderr, "railcal sim: interrupted at t = %.4g s of at most %.4g s: ",
          (double)d->step * m->dt, m->t_max);
  if (tmp[0])
    fprintf(stderr, "nothing written to %s\n", o->trace_path);
  else
    fprintf(stderr, "%s (written in place) holds part of the trace only\n", o->trace_path);
  return rc_cli_stop_code();
}

/* the trace file completed and renamed into place: 0, or 1 (the temporary removed);
 * a stop (stop set: Ctrl-C, kill) until the rename is the stop's exit code, the
 * temporary removed */
static int rc_sim_trace_close(FILE *tf, const char *path, const char *tmp,
                              volatile sig_atomic_t *stop) {
  bool bad = fflush(tf) != 0 || ferror(tf);
  bad |= fclose(tf) != 0;
  if (stop && *stop) {
    if (tmp[0]) unlink(tmp);
    fprintf(stderr, "railcal sim: interrupted: %s %s\n",
            tmp[0] ? "nothing written to" : "the whole trace written in place to", path);
    return rc_cli_stop_code();
  }
  if (!bad && !(tmp[0] && rename(tmp, path) != 0)) return 0;
  fprintf(stderr, "railcal sim: cannot write trace '%s': %s\n", path,
          errno ? strerror(errno) : "write error");
  if (tmp[0]) unlink(tmp);
  return 1;
}

/* the plots of the trace into the --plot directory: 0 or the exit code */
static int rc_sim_plot(const rc_sim_opts *o, const rc_result *r) {
  char label[64], title[PATH_MAX + 128];
  snprintf(label, sizeof label, "z = %.4g mm", r->z * 1e3);
  if (isfinite(r->t_engage))
    snprintf(title, sizeof title, "railcal sim %s: %s in %.4g ms, z = %.4g mm", o->c.file,
             rc_outcome_name(r->outcome), r->t_engage * 1e3, r->z * 1e3);
  else
    snprintf(title, sizeof title, "railcal sim %s: %s, z = %.4g mm", o->c.file,
             rc_outcome_name(r->outcome), r->z * 1e3);
  const char *files[1] = {o->trace_path}, *labels[1] = {label};
  rc_plot_list made = {0};
  rc_diag pd = {{0}};
  volatile sig_atomic_t *stop = rc_cli_stop_catch();
  rc_status pst = rc_trace_plot(files, 1, labels, title, o->plot_dir, &made, &pd);
  rc_cli_stop_release();
  if (*stop) return rc_cli_plots_interrupted("sim", o->plot_dir, &made);
  if (pst != RC_OK) {
    fprintf(stderr, "railcal sim: %s\n", pd.msg);
    return rc_status_exit_code(pst);
  }
  if (!o->json)
    printf("plots\n  %s/trace_overview.png (and trace_force, trace_position, trace_speed; "
           ".png .svg .dat .gp)\n",
           o->plot_dir);
  return 0;
}

int rc_cmd_sim(int argc, char **argv) {
  rc_sim_opts o = {0};
  int code = rc_sim_parse(argc, argv, &o);
  if (code >= 0) return code;

  rc_param_set *set = malloc(sizeof *set);
  rc_model *m = malloc(sizeof *m);
  rc_data *d = malloc(sizeof *d);
  FILE *tf = NULL;
  char trace_tmp[PATH_MAX + 32] = "";
  code = 1;
  if (!set || !m || !d) {
    fputs("railcal sim: out of memory\n", stderr);
    goto cleanup;
  }
  code = rc_cli_load(&o.c, set, m);
  if (code) goto cleanup;
  m->failure_set = o.failure_set;
  /* --seed / --sample pick the sensor noise only: without noise they change nothing */
  if (o.noise_opt && !(set->p.sigma_x > 0.0))
    fprintf(stderr, "railcal sim: note: %s %s has no effect here: it picks only the sensor-noise "
            "stream, and controller.sigma_x = 0 (no noise); the run is the file's nominal "
            "point (a sweep's sample is its --set values, as the commands `railcal batch` "
            "prints)\n", o.noise_opt, o.noise_val);
  if ((code = rc_sim_output_check(&o, set))) goto cleanup;
  if (o.plot_dir && (code = rc_sim_plot_prepare(&o))) goto cleanup;
  rc_trace trace = {0};
  if (o.trace_path) {
    if ((code = rc_sim_trace_open(o.trace_path, trace_tmp, sizeof trace_tmp, &tf))) goto cleanup;
    trace = (rc_trace){rc_trace_csv, tf};
  }

  /* the run, its result, then the trace completed and plotted */
  rc_inputs in = rc_inputs_nominal(m);
  in.seed = o.seed;
  in.sample = o.sample;
  /* Ctrl-C and kill of a traced run: the run stops, the trace's temporary is
   * removed (an untraced run writes nothing: the signals end it, as always) */
  rc_sim_stop stop = {0};
  if (tf) {
    if ((code = rc_cli_test_signal("sim", &stop.raise_signal, &stop.raise_at))) goto cleanup;
    stop.flag = rc_cli_stop_catch();
  }
  rc_sim_progress(m, &in, d, o.trace_path ? &trace : NULL, o.quiet ? NULL : stderr, &stop);
  if (stop.flag && *stop.flag) {
    code = rc_sim_interrupted(&o, m, d, tf, trace_tmp);
    tf = NULL;
    goto cleanup;
  }
  if (o.json)
    rc_json_result(stdout, &d->res);
  else
    rc_summary(m, &d->res, o.c.file);
  code = 0;
  if (tf) {
    code = rc_sim_trace_close(tf, o.trace_path, trace_tmp, stop.flag);
    tf = NULL;
  }
  if (stop.flag) rc_cli_stop_release();
  if (o.plot_dir && code == 0) code = rc_sim_plot(&o, &d->res);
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

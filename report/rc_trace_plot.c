/* rc_trace_plot.c - plots of `railcal sim --trace` files: shift force, rail
 * position with the phase boundaries, sleeve and gear speed (thesis Figures
 * 53-69), several traces overlaid in each figure. */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "core/rc_enums.h"
#include "core/rc_sim.h"
#include "report/rc_plot.h"
#include "report/rc_trace_plot.h"

/* traces longer than this many rows are thinned (min/max per time bucket) */
#define RC_TR_KEEP_ALL 8000
#define RC_TR_BUCKETS 2500
#define RC_TR_MAX_FIELDS 64
/* phase labels are drawn for the first this many traces (the others: lines only) */
#define RC_TR_LABELLED 1

static const double rc_tr_rpm = 30.0 / 3.14159265358979323846;

typedef struct rc_tr {
  const char *path;
  char label[256];
  long n, cap;
  double *t, *F, *x, *wsl, *wtg; /* SI */
  signed char *phase, *ctrl;
  unsigned char *keep; /* rows written to the data files */
} rc_tr;

static void rc_tr_free(rc_tr *tr) {
  free(tr->t);
  free(tr->F);
  free(tr->x);
  free(tr->wsl);
  free(tr->wtg);
  free(tr->phase);
  free(tr->ctrl);
  free(tr->keep);
  memset(tr, 0, sizeof *tr);
}

static bool rc_tr_grow(rc_tr *tr) {
  long cap = tr->cap ? 2 * tr->cap : 4096;
  double **d[] = {&tr->t, &tr->F, &tr->x, &tr->wsl, &tr->wtg};
  for (size_t i = 0; i < sizeof d / sizeof d[0]; i++) {
    double *p = realloc(*d[i], (size_t)cap * sizeof(double));
    if (!p) return false;
    *d[i] = p;
  }
  signed char *ph = realloc(tr->phase, (size_t)cap);
  if (!ph) return false;
  tr->phase = ph;
  signed char *ct = realloc(tr->ctrl, (size_t)cap);
  if (!ct) return false;
  tr->ctrl = ct;
  tr->cap = cap;
  return true;
}

/* split line in place at commas; returns the field count */
static int rc_tr_split(char *line, char **field) {
  int n = 0;
  line[strcspn(line, "\r\n")] = '\0';
  for (char *at = line;;) {
    if (n == RC_TR_MAX_FIELDS) return n + 1;
    field[n++] = at;
    char *comma = strchr(at, ',');
    if (!comma) break;
    *comma = '\0';
    at = comma + 1;
  }
  return n;
}

static bool rc_tr_number(const char *s, double *v) {
  char *end;
  errno = 0;
  *v = strtod(s, &end);
  return end != s && *end == '\0';
}

/* the default label: the file name without its folder and .csv */
static void rc_tr_stem(const char *path, char *buf, size_t size) {
  const char *b = strrchr(path, '/');
  b = b ? b + 1 : path;
  size_t n = strlen(b);
  if (n > 4 && strcmp(b + n - 4, ".csv") == 0) n -= 4;
  snprintf(buf, size, "%.*s", (int)n, b);
}

static rc_status rc_tr_read(const char *path, rc_tr *tr, rc_diag *diag) {
  enum { C_T, C_PHASE, C_CTRL, C_F, C_X, C_WSL, C_WTG, C_N };
  const char *const want[C_N] = {
      rc_trace_column_names[RC_TRACE_COL_t],    rc_trace_column_names[RC_TRACE_COL_phase],
      rc_trace_column_names[RC_TRACE_COL_ctrl], rc_trace_column_names[RC_TRACE_COL_F],
      rc_trace_column_names[RC_TRACE_COL_x],    rc_trace_column_names[RC_TRACE_COL_w_sl],
      rc_trace_column_names[RC_TRACE_COL_w_tg]};
  int col[C_N];
  char *line = NULL, *field[RC_TR_MAX_FIELDS + 1];
  size_t cap = 0;
  long lineno = 0;
  rc_status st = RC_OK;
  FILE *f = fopen(path, "r");
  if (!f) return rc_diag_fail(diag, RC_ERR_IO, "cannot read trace %s: %s", path, strerror(errno));
  tr->path = path;

  if (getline(&line, &cap, f) < 0) {
    st = rc_diag_fail(diag, RC_ERR_VALUE,
                    "%s:1: empty file, expected a trace of railcal sim "
                    "--trace (header " RC_TRACE_CSV_NAMES ")",
                    path);
    goto cleanup;
  }
  lineno = 1;
  int nh = rc_tr_split(line, field);
  for (int k = 0; k < C_N; k++) {
    col[k] = -1;
    for (int c = 0; c < nh && c < RC_TR_MAX_FIELDS; c++)
      if (strcmp(field[c], want[k]) == 0) col[k] = c;
    if (col[k] < 0 && k != C_CTRL) {
      st = rc_diag_fail(diag, RC_ERR_VALUE,
                      "%s:1: no column \"%s\": not a trace of railcal sim --trace (expected the "
                      "header " RC_TRACE_CSV_NAMES ")",
                      path, want[k]);
      goto cleanup;
    }
  }
  while (getline(&line, &cap, f) >= 0) {
    lineno++;
    if (line[strspn(line, " \t\r\n")] == '\0') continue;
    int n = rc_tr_split(line, field);
    if (n != nh) {
      st = rc_diag_fail(diag, RC_ERR_VALUE, "%s:%ld: %d fields, the header has %d", path, lineno, n,
                      nh);
      goto cleanup;
    }
    if (tr->n == tr->cap && !rc_tr_grow(tr)) {
      st = rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory reading trace %s", path);
      goto cleanup;
    }
    long i = tr->n;
    double *dst[C_N] = {&tr->t[i], NULL, NULL, &tr->F[i], &tr->x[i], &tr->wsl[i], &tr->wtg[i]};
    for (int k = 0; k < C_N; k++) {
      if (!dst[k]) continue;
      if (!rc_tr_number(field[col[k]], dst[k])) {
        st = rc_diag_fail(diag, RC_ERR_VALUE, "%s:%ld: column %s is \"%.40s\", expected a number",
                        path, lineno, want[k], field[col[k]]);
        goto cleanup;
      }
    }
    int ph = rc_enum_lookup(rc_phase_names, field[col[C_PHASE]]);
    if (ph < 0) {
      st = rc_diag_fail(diag, RC_ERR_VALUE,
                      "%s:%ld: unknown phase \"%.40s\" (expected NEUTRAL, P1, P2, P3, FLY, P4, "
                      "ENGAGED or RETURN)",
                      path, lineno, field[col[C_PHASE]]);
      goto cleanup;
    }
    tr->phase[i] = (signed char)ph;
    tr->ctrl[i] =
        (signed char)(col[C_CTRL] >= 0 ? rc_enum_lookup(rc_ctrl_state_names, field[col[C_CTRL]])
                                       : -1);
    if (i > 0 && !(tr->t[i] >= tr->t[i - 1])) {
      st = rc_diag_fail(diag, RC_ERR_VALUE, "%s:%ld: time %g goes back (previous row %g)", path,
                      lineno, tr->t[i], tr->t[i - 1]);
      goto cleanup;
    }
    tr->n++;
  }
  if (ferror(f)) {
    st = rc_diag_fail(diag, RC_ERR_IO, "cannot read trace %s: %s", path, strerror(errno));
    goto cleanup;
  }
  if (tr->n == 0) {
    st = rc_diag_fail(diag, RC_ERR_VALUE, "%s: the trace has a header but no rows", path);
    goto cleanup;
  }
cleanup:
  free(line);
  fclose(f);
  return st;
}

/* which rows go into the data files: all of a short trace; of a long one the
 * first and last row of each time bucket, the extremes of every plotted column in
 * it, and every phase change */
static rc_status rc_tr_thin(rc_tr *tr, rc_diag *diag) {
  tr->keep = calloc((size_t)tr->n, 1);
  if (!tr->keep) return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory for trace %s", tr->path);
  if (tr->n <= RC_TR_KEEP_ALL) {
    memset(tr->keep, 1, (size_t)tr->n);
    return RC_OK;
  }
  double t0 = tr->t[0], span = tr->t[tr->n - 1] - t0;
  const double *cols[4] = {tr->F, tr->x, tr->wsl, tr->wtg};
  long start = 0;
  while (start < tr->n) {
    int b = span > 0 ? (int)((tr->t[start] - t0) / span * RC_TR_BUCKETS) : 0;
    long end = start + 1;
    while (end < tr->n && (span > 0 ? (int)((tr->t[end] - t0) / span * RC_TR_BUCKETS) : 0) == b)
      end++;
    tr->keep[start] = tr->keep[end - 1] = 1;
    for (int c = 0; c < 4; c++) {
      long lo = start, hi = start;
      for (long i = start; i < end; i++) {
        if (cols[c][i] < cols[c][lo]) lo = i;
        if (cols[c][i] > cols[c][hi]) hi = i;
      }
      tr->keep[lo] = tr->keep[hi] = 1;
    }
    start = end;
  }
  for (long i = 1; i < tr->n; i++)
    if (tr->phase[i] != tr->phase[i - 1]) tr->keep[i - 1] = tr->keep[i] = 1;
  return RC_OK;
}

/* the trace's rows of one plot: t [ms] and the columns in display units */
static void rc_tr_write(FILE *dat, const rc_tr *tr, int k, const char *what, int which) {
  fprintf(dat, "%s# trace %d: %s (%s): t [ms], %s\n", k ? "\n\n" : "", k + 1, tr->label, tr->path,
          what);
  for (long i = 0; i < tr->n; i++) {
    if (!tr->keep[i]) continue;
    switch (which) {
      case 0:
        fprintf(dat, "%.9g %.7g\n", tr->t[i] * 1e3, tr->F[i]);
        break;
      case 1:
        fprintf(dat, "%.9g %.7g\n", tr->t[i] * 1e3, tr->x[i] * 1e3);
        break;
      case 2:
        fprintf(dat, "%.9g %.7g %.7g\n", tr->t[i] * 1e3, tr->wsl[i] * rc_tr_rpm,
                tr->wtg[i] * rc_tr_rpm);
        break;
      default:
        fprintf(dat, "%.9g %.7g %.7g %.7g %.7g\n", tr->t[i] * 1e3, tr->F[i], tr->x[i] * 1e3,
                tr->wsl[i] * rc_tr_rpm, tr->wtg[i] * rc_tr_rpm);
        break;
    }
  }
}

/* the phase boundaries of every trace as dashed lines, with phase names over
 * the segments (labels only for the first traces) */
static void rc_tr_gp_phases(FILE *g, const rc_tr *tr, int n, bool labels) {
  for (int k = 0; k < n; k++) {
    const char *color = n == 1 ? "#777777" : rc_plot_colors[k % 8];
    long seg_start = 0;
    int seg = 0;
    for (long i = 1; i <= tr[k].n; i++) {
      bool end = i == tr[k].n || tr[k].phase[i] != tr[k].phase[i - 1];
      if (!end) continue;
      double a = tr[k].t[seg_start] * 1e3, b = tr[k].t[i == tr[k].n ? i - 1 : i] * 1e3;
      if (i < tr[k].n)
        fprintf(g,
                "  set arrow from %.9g, graph 0 to %.9g, graph 1 nohead dt 2 lw 1 lc rgb \"%s\"\n",
                b, b, color);
      /* a first NEUTRAL row at the command has no duration worth a label */
      double span = (tr[k].t[tr[k].n - 1] - tr[k].t[0]) * 1e3;
      bool idle = seg == 0 && tr[k].phase[seg_start] == RC_PHASE_NEUTRAL && b - a < 0.01 * span;
      if (labels && k < RC_TR_LABELLED && b > a && !idle) {
        /* three heights in turn: short phases side by side (P3, FLY, P4) do not overlap */
        double y = 0.965 - 0.135 * k - 0.045 * (seg % 3);
        fprintf(g, "  set label \"%s\" at %.9g, graph %.3f center tc rgb \"%s\" font \",9\"\n",
                rc_phase_name((rc_phase)tr[k].phase[seg_start]), 0.5 * (a + b), y,
                n == 1 ? "#333333" : color);
      }
      seg_start = i;
      seg++;
    }
  }
}

/* the OVERRIDE intervals of a single trace, shaded */
static void rc_tr_gp_override(FILE *g, const rc_tr *tr) {
  long start = -1;
  for (long i = 0; i <= tr->n; i++) {
    bool in = i < tr->n && tr->ctrl[i] == RC_CTRL_OVERRIDE;
    if (in && start < 0) start = i;
    if (!in && start >= 0) {
      double a = tr->t[start] * 1e3, b = tr->t[i - 1] * 1e3;
      fprintf(g,
              "  set object rect from %.9g, graph 0 to %.9g, graph 1 fc rgb \"#fbe3e3\" fs solid "
              "1.0 noborder behind\n"
              "  set label \"OVERRIDE\" at %.9g, graph 0.93 left offset 0.5,0 tc rgb \"#b31b1b\" "
              "font \",9\"\n",
              a, b, a);
      start = -1;
    }
  }
}

/* the overview's plot command of one column of every trace, a line each */
static void rc_tr_gp_overview_lines(FILE *g, const rc_tr *tr, int n, int col) {
  fputs("  plot ", g);
  for (int k = 0; k < n; k++) {
    fprintf(g, "%s\"trace_overview.dat\" index %d using 1:%d with lines lw 2 lc rgb \"%s\" title ",
            k ? ", \\\n       " : "", k, col, rc_plot_colors[k % 8]);
    rc_gp_str(g, tr[k].label);
  }
}

static bool rc_tr_has_override(const rc_tr *tr) {
  for (long i = 0; i < tr->n; i++)
    if (tr->ctrl[i] == RC_CTRL_OVERRIDE) return true;
  return false;
}

/* plot commands of one quantity for every trace (block k of file) */
static void rc_tr_gp_plot(FILE *g, const char *file, const rc_tr *tr, int n, int which) {
  fputs("  plot ", g);
  for (int k = 0; k < n; k++) {
    const char *color = rc_plot_colors[k % 8];
    char t[300];
    if (which == 2) {
      snprintf(t, sizeof t, "%s%sw_sl sleeve", n > 1 ? tr[k].label : "", n > 1 ? ": " : "");
      fprintf(g, "%s\"%s\" index %d using 1:2 with lines lw 2 lc rgb \"%s\" title ",
              k ? ", \\\n       " : "", file, k, color);
      rc_gp_str(g, t);
      snprintf(t, sizeof t, "%s%sw_tg gear", n > 1 ? tr[k].label : "", n > 1 ? ": " : "");
      fprintf(g, ", \\\n       \"%s\" index %d using 1:3 with lines lw 2 dt 2 lc rgb \"%s\" title ",
              file, k, n > 1 ? color : rc_plot_colors[3]);
      rc_gp_str(g, t);
    } else {
      fprintf(g, "%s\"%s\" index %d using 1:2 with lines lw 2 lc rgb \"%s\" title ",
              k ? ", \\\n       " : "", file, k, color);
      rc_gp_str(g, tr[k].label);
    }
  }
  fputs("\n", g);
}

static const char *const rc_tr_ylabel[3] = {"shift force F [N]", "rail position x [mm]",
                                            "speed [rpm]"};
static const char *const rc_tr_name[3] = {"trace_force", "trace_position", "trace_speed"};
static const char *const rc_tr_what[3] = {"shift force over time",
                                          "rail position over time with the phase boundaries",
                                          "sleeve and gear speed over time"};

static rc_status rc_tr_plot_one(const rc_tr *tr, int n, const char *title, int which,
                                const char *dir, const char *gnuplot, rc_plot_list *made,
                                rc_diag *diag) {
  rc_plot p;
  char file[RC_PLOT_NAME_MAX + 8], t[600];
  rc_status st = rc_plot_begin(&p, dir, rc_tr_name[which], 900, 500, rc_tr_what[which], diag);
  if (st != RC_OK) return st;
  for (int k = 0; k < n; k++) rc_tr_write(p.dat, &tr[k], k, rc_tr_what[which], which);
  snprintf(file, sizeof file, "%s.dat", rc_tr_name[which]);
  FILE *g = p.gp;
  static const char *const head[3] = {"Shift force", "Rail position and phases",
                                      "Sleeve speed (solid) and gear speed (dashed)"};
  snprintf(t, sizeof t, "%s: %.500s", head[which], title);
  fputs("  set title ", g);
  rc_gp_str(g, t);
  fputs("\n  set xlabel \"t [ms]\"\n  set autoscale xfix\n  set ylabel ", g);
  rc_gp_str(g, rc_tr_ylabel[which]);
  /* the legend below the plot: inside, it sat over the contact phases at the right
   * (where the traces differ and the speeds meet) */
  fputs("\n" RC_GP_KEY_BELOW, g);
  if (which == 1) fputs("  set offsets 0, 0, graph 0.22, 0\n", g);
  if (n == 1 && rc_tr_has_override(tr)) rc_tr_gp_override(g, tr);
  rc_tr_gp_phases(g, tr, n, which == 1);
  rc_tr_gp_plot(g, file, tr, n, which);
  st = rc_plot_finish(&p, gnuplot, diag);
  if (st == RC_OK && made && made->n < RC_PLOT_LIST_MAX)
    snprintf(made->name[made->n++], sizeof made->name[0], "%s", rc_tr_name[which]);
  return st;
}

/* one panel of the overview: its settings, the phases (labelled or not) and,
 * for data column col > 0, the traces' lines */
static void rc_tr_gp_panel(FILE *g, const rc_tr *tr, int n, const char *settings, bool labels,
                           int col) {
  fputs(settings, g);
  rc_tr_gp_phases(g, tr, n, labels);
  if (col > 0) rc_tr_gp_overview_lines(g, tr, n, col);
}

static rc_status rc_tr_plot_overview(const rc_tr *tr, int n, const char *title, const char *dir,
                                     const char *gnuplot, rc_plot_list *made, rc_diag *diag) {
  /* the keys beside the panels, where no line can be (inside, the force panel's
   * sat over P4, where the traces differ): one right margin for all three, as wide
   * as the longest entry ("LABEL: w_tg") at font 9 needs, the canvas wider by it */
  size_t longest = 4;
  for (int k = 0; k < n; k++)
    if (strlen(tr[k].label) + (n > 1 ? 6 : 0) > longest) longest = strlen(tr[k].label) + (n > 1 ? 6 : 0);
  if (longest > 40) longest = 40;
  int rmargin = 7 + (int)(0.85 * (double)longest + 0.999);
  rc_plot p;
  rc_status st = rc_plot_begin(&p, dir, "trace_overview", 900 + 8 * (rmargin - 3), 1000,
                               "shift force, rail position and speeds over time", diag);
  if (st != RC_OK) return st;
  for (int k = 0; k < n; k++)
    rc_tr_write(p.dat, &tr[k], k, "F [N], x [mm], w_sl [rpm], w_tg [rpm]", 3);
  FILE *g = p.gp;
  fputs("  set multiplot layout 3,1 title ", g);
  rc_gp_str(g, title);
  fprintf(g,
          "\n  set lmargin 11\n  set rmargin %d\n  set autoscale xfix\n"
          "  set key outside right top font \",9\" noopaque nobox\n",
          rmargin);
  /* force */
  fputs("  set title \"shift force\"\n  set ylabel \"F [N]\"\n  set format x \"\"\n", g);
  if (n == 1 && rc_tr_has_override(tr)) rc_tr_gp_override(g, tr);
  rc_tr_gp_phases(g, tr, n, false);
  rc_tr_gp_overview_lines(g, tr, n, 2);
  /* position with the phases */
  rc_tr_gp_panel(g, tr, n,
                 "\n  unset object\n  unset arrow\n  unset label\n"
                 "  set title \"rail position and phases\"\n  set ylabel \"x [mm]\"\n"
                 "  set offsets 0, 0, graph 0.25, 0\n",
                 true, 3);
  /* speeds */
  rc_tr_gp_panel(g, tr, n,
                 "\n  unset arrow\n  unset label\n  set offsets 0, 0, 0, 0\n"
                 "  set title \"sleeve speed w_sl (solid) and gear speed w_tg (dashed)\"\n"
                 "  set ylabel \"speed [rpm]\"\n  set format x \"%g\"\n  set xlabel \"t [ms]\"\n",
                 false, 0);
  fputs("  plot ", g);
  for (int k = 0; k < n; k++) {
    char t[300];
    snprintf(t, sizeof t, "%s%sw_sl", n > 1 ? tr[k].label : "", n > 1 ? ": " : "");
    fprintf(g, "%s\"trace_overview.dat\" index %d using 1:4 with lines lw 2 lc rgb \"%s\" title ",
            k ? ", \\\n       " : "", k, rc_plot_colors[k % 8]);
    rc_gp_str(g, t);
    snprintf(t, sizeof t, "%s%sw_tg", n > 1 ? tr[k].label : "", n > 1 ? ": " : "");
    fprintf(g,
            ", \\\n       \"trace_overview.dat\" index %d using 1:5 with lines lw 2 dt 2 lc rgb "
            "\"%s\" title ",
            k, n > 1 ? rc_plot_colors[k % 8] : rc_plot_colors[3]);
    rc_gp_str(g, t);
  }
  fputs("\n  unset multiplot\n", g);
  st = rc_plot_finish(&p, gnuplot, diag);
  if (st == RC_OK && made && made->n < RC_PLOT_LIST_MAX)
    snprintf(made->name[made->n++], sizeof made->name[0], "trace_overview");
  return st;
}

rc_status rc_trace_plot(const char *const *csv, int n, const char *const *labels, const char *title,
                        const char *dir, rc_plot_list *made, rc_diag *diag) {
  rc_tr tr[RC_TRACE_MAX_FILES];
  char gnuplot[PATH_MAX], ttl[1024];
  rc_status st = RC_OK;
  memset(tr, 0, sizeof tr);
  if (made) made->n = 0;
  diag->msg[0] = '\0';
  if (n < 1 || n > RC_TRACE_MAX_FILES)
    return rc_diag_fail(diag, RC_ERR_USAGE, "%d trace files: give 1 to %d", n, RC_TRACE_MAX_FILES);

  for (int k = 0; k < n; k++) {
    st = rc_tr_read(csv[k], &tr[k], diag);
    if (st == RC_OK) st = rc_tr_thin(&tr[k], diag);
    if (st != RC_OK) goto cleanup;
    if (labels && labels[k] && labels[k][0])
      snprintf(tr[k].label, sizeof tr[k].label, "%s", labels[k]);
    else
      rc_tr_stem(csv[k], tr[k].label, sizeof tr[k].label);
  }
  if (!rc_gnuplot_find(gnuplot, sizeof gnuplot)) {
    st = rc_diag_fail(diag, RC_ERR_INTERNAL, "%s", RC_GNUPLOT_MISSING);
    goto cleanup;
  }
  st = rc_mkdir_p(dir, diag);
  if (st != RC_OK) goto cleanup;
  if (title && title[0]) {
    snprintf(ttl, sizeof ttl, "%s", title);
  } else {
    size_t used = (size_t)snprintf(ttl, sizeof ttl, "trace%s ", n > 1 ? "s" : "");
    for (int k = 0; k < n && used < sizeof ttl; k++)
      used += (size_t)snprintf(ttl + used, sizeof ttl - used, "%s%s", k ? " vs " : "", tr[k].label);
  }
  rc_plot_run_begin();
  for (int which = 0; which < 3 && st == RC_OK; which++)
    st = rc_tr_plot_one(tr, n, ttl, which, dir, gnuplot, made, diag);
  if (st == RC_OK) st = rc_tr_plot_overview(tr, n, ttl, dir, gnuplot, made, diag);
  /* DIR holds these plots only: an earlier run's others go, a changed script stays */
  if (st == RC_OK) rc_plot_dir_tidy(dir, "railcal", stderr);
cleanup:
  for (int k = 0; k < n; k++) rc_tr_free(&tr[k]);
  return st;
}

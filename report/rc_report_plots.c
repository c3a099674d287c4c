/* rc_report_plots.c - the gnuplot figures of a sweep's report: the failure rate
 * over z and over every other input, the t_engage histogram, the phase times
 * and the t_engage scatter against the input that drives it. */
#include "report/rc_report_data.h"

#include <math.h>
#include <string.h>

#include "batch/rc_stats.h"
#include "report/rc_html.h"
#include "report/rc_plot.h"

/* bins with fewer samples do not set the y range of the rate plots */
#define RC_REP_YRANGE_MIN 30
#define RC_REP_YRANGE_SHARE 0.02 /* of the samples: a bin whose band sets the y range */

/* a round tick step that gives about `ticks` ticks over range */
static double rc_rep_nice_step(double range, int ticks) {
  if (!(range > 0.0) || ticks < 1) return 1.0;
  double raw = range / ticks, mag = pow(10.0, floor(log10(raw))), f = raw / mag;
  return (f < 1.5 ? 1.0 : f < 3.0 ? 2.0 : f < 7.0 ? 5.0 : 10.0) * mag;
}

/* "set xtics START, STEP, END" over [lo, hi] */
static void rc_rep_gp_xtics_step(FILE *g, double lo, double hi, double step) {
  double start = ceil(lo / step - 1e-9) * step;
  fprintf(g, "  set xtics %.10g, %.10g, %.10g\n", start, step, hi + 1e-9 * step);
}

/* the same with about `ticks` ticks */
static void rc_rep_gp_xtics(FILE *g, double lo, double hi, int ticks) {
  rc_rep_gp_xtics_step(g, lo, hi, rc_rep_nice_step(hi - lo, ticks));
}

/* the failure rate per bin: x (display), samples, rate, lo, hi [%], failures,
 * bin edges, then the rate [%] of each failure outcome that occurs */
static double rc_rep_write_bins(FILE *dat, const rc_rep_sweep *w, const rc_rep_input *in) {
  const rc_rep_bins *b = &in->bins;
  int fl[RC_OUTCOME_COUNT_], nf = rc_rep_failing(w, fl);
  double ymax = 0.0, ymax_thin = 0.0;
  long total = 0;
  for (int k = 0; k < b->nb; k++) total += b->n[k];
  fprintf(dat,
          "# %s: bin centre [%s], samples, failure rate [%%], 95 %% Wilson lo [%%], "
          "hi [%%], failures, bin from, bin to [%s]",
          in->key, in->shown, in->shown);
  for (int f = 0; f < nf; f++) fprintf(dat, ", %s rate [%%]", rc_outcome_names[fl[f]]);
  fputc('\n', dat);
  for (int k = 0; k < b->nb; k++) {
    if (b->n[k] == 0) continue;
    double lo, hi, x0 = b->lo + k * b->w, x1 = k + 1 == b->nb ? b->hi : x0 + b->w;
    double r;
    rc_rate_ci(b->bo[k], b->n[k], &r, &lo, &hi);
    fprintf(dat, "%.7g %ld %.7g %.7g %.7g %ld %.7g %.7g", 0.5 * (x0 + x1) * in->scale, b->n[k],
            100 * r, 100 * lo, 100 * hi, b->bo[k], x0 * in->scale, x1 * in->scale);
    for (int f = 0; f < nf; f++)
      fprintf(dat, " %.7g", 100.0 * (double)b->oc[fl[f]][k] / (double)b->n[k]);
    fputc('\n', dat);
    /* the y range follows the rates of the bins with enough samples (a quarter
     * above the highest) and the bands of the bins that hold a share of the
     * samples: the wide band of a normal spread's tail bin (0.5 % of the samples,
     * no failure: an upper end of 8 %) or the rate of one failure among few
     * samples would flatten every trend (they are clipped at the top instead);
     * only when every bin is thin do their rates set it */
    if (b->n[k] >= RC_REP_YRANGE_MIN && 125 * r > ymax) ymax = 125 * r;
    if (b->n[k] >= RC_REP_YRANGE_MIN && (double)b->n[k] >= RC_REP_YRANGE_SHARE * (double)total &&
        100 * hi > ymax)
      ymax = 100 * hi;
    if (b->n[k] < RC_REP_YRANGE_MIN && 100 * r > ymax_thin) ymax_thin = 100 * r;
  }
  return ymax > 0.0 ? ymax : ymax_thin;
}

/* a y range that shows the band: [0, a bit above the highest interval end] */
static double rc_rep_ymax(double ymax) {
  if (!(ymax > 0.0)) return 1.0;
  double y = ymax * 1.08;
  return y > 100.0 ? 104.0 : y;
}

/* the histogram's count labels over the not-engaged blocks and its plot command */
static void rc_rep_hist_plot(FILE *g, const rc_rep_sweep *w, bool has_e, int blocks, double xpen) {
  /* the count of each not-engaged outcome written above the stacked bar (a few
   * failures among many engagements are a block too thin to see), the first
   * outcome lowest, as the blocks stack */
  if (has_e && blocks) {
    long top = 0;
    for (int o = 1; o < RC_OUTCOME_COUNT_; o++)
      if (o != RC_OUTCOME_ENGAGED) top += w->oc[o].count;
    int li = 0;
    for (int o = 1; o < RC_OUTCOME_COUNT_; o++) {
      if (o == RC_OUTCOME_ENGAGED || w->oc[o].count == 0) continue;
      char lab[64];
      snprintf(lab, sizeof lab, "%s %ld", rc_outcome_names[o], w->oc[o].count);
      fprintf(g, "  set label %d ", 10 + li);
      rc_gp_str(g, lab);
      fprintf(g,
              " at %.7g, first %ld center offset 0, char %.2f front tc rgb \"%s\" "
              "font \",9\"\n",
              xpen, top, 0.9 + 1.1 * li, rc_plot_outcome_color(rc_outcome_names[o]));
      li++;
    }
  }
  fputs("  set style fill solid 0.85 border lc rgb \"#ffffff\"\n", g);
  fputs("  plot ", g);
  if (has_e)
    fprintf(g,
            "\"t_engage_hist.dat\" index 0 using 1:2:3 with boxes lc rgb \"%s\" title "
            "\"ENGAGED (%ld)\"",
            rc_plot_outcome_color("ENGAGED"), w->oc[RC_OUTCOME_ENGAGED].count);
  int bi = 1;
  for (int o = 1; o < RC_OUTCOME_COUNT_; o++) {
    if (o == RC_OUTCOME_ENGAGED || w->oc[o].count == 0) continue;
    fprintf(g,
            "%s\"t_engage_hist.dat\" index %d using 1:2:3:4:5:6 with boxxyerror lc rgb \"%s\" "
            "title \"%s (%ld)\"",
            has_e || bi > 1 ? ", \\\n       " : "", bi, rc_plot_outcome_color(rc_outcome_names[o]),
            rc_outcome_names[o], w->oc[o].count);
    bi++;
  }
  fputs("\n", g);
}

static rc_status rc_rep_plot_hist(rc_rep_ctx *c, const rc_rep_sweep *w) {
  rc_plot p;
  rc_diag *diag = c->diag;
  rc_status st = rc_plot_begin(&p, c->dir, "t_engage_hist", 900, 500,
                               "histogram of t_engage by outcome", diag);
  if (st != RC_OK) return st;
  const rc_rep_outcome *e = &w->oc[RC_OUTCOME_ENGAGED];
  bool has_e = w->h_nb > 0;
  double wms = has_e ? w->h_w * 1e3 : 1.0;
  double x0 = has_e ? w->h_lo * 1e3 : 0.0, x1 = has_e ? x0 + w->h_nb * wms : 0.0;
  /* the not-engaged bar stands apart at the right, whatever the bin width */
  double span = x1 - x0 > 4.0 * wms ? x1 - x0 : 4.0 * wms;
  double xpen = has_e ? x1 + 0.16 * span : 0.0, xsep = has_e ? x1 + 0.07 * span : 0.0;
  double pw = has_e ? 0.08 * span : 1.0;
  long ymax = 0;
  fprintf(p.dat, "# engaged samples: bin centre [ms], samples, bin width [ms]\n");
  for (int b = 0; b < w->h_nb; b++) {
    fprintf(p.dat, "%.7g %ld %.7g\n", x0 + (b + 0.5) * wms, w->h_n[b], wms);
    if (w->h_n[b] > ymax) ymax = w->h_n[b];
  }
  if (!has_e) fprintf(p.dat, "NaN 0 1\n");
  /* not engaged: one stacked bar at the right, one block per outcome */
  int blocks = 0;
  long stack = 0;
  char legend[512] = "";
  for (int o = 1; o < RC_OUTCOME_COUNT_; o++) {
    if (o == RC_OUTCOME_ENGAGED || w->oc[o].count == 0) continue;
    long k = w->oc[o].count;
    fprintf(p.dat, "\n\n# not engaged, %s: x [ms], y, x from, x to, y from, y to (stacked)\n",
            rc_outcome_names[o]);
    fprintf(p.dat, "%.7g %.7g %.7g %.7g %ld %ld\n", xpen, stack + 0.5 * k, xpen - 0.5 * pw,
            xpen + 0.5 * pw, stack, stack + k);
    stack += k;
    blocks++;
    size_t l = strlen(legend);
    snprintf(legend + l, sizeof legend - l, "%s%s %ld", l ? ", " : "", rc_outcome_names[o], k);
  }
  if (stack > ymax) ymax = stack;

  FILE *g = p.gp;
  char mean[32], p95[32], title[800];
  rc_fmt_num(mean, sizeof mean, w->metric[0].mean * 1e3);
  rc_fmt_num(p95, sizeof p95, w->metric[0].p95 * 1e3);
  if (has_e)
    snprintf(title, sizeof title,
             "t_engage of %ld samples: %ld engaged (mean %s ms, p95 %s ms)%s%s", w->n, e->count,
             mean, p95, blocks ? "\nnot engaged (no t_engage): " : "", legend);
  else
    snprintf(title, sizeof title, "t_engage of %ld samples: none engaged\nnot engaged: %s", w->n,
             legend);
  fputs("  set title ", g);
  rc_gp_str(g, title);
  fputs("\n  set ylabel \"samples\"\n", g);
  fprintf(g, "  set yrange [0:%ld]\n", ymax + ymax / 3 + 1);
  fputs("  set key inside top center horizontal\n", g);
  if (has_e) {
    fputs("  set xlabel \"t_engage [ms] (command -> engaged)\"\n", g);
    fprintf(g, "  set xrange [%.7g:%.7g]\n", x0 - wms, blocks ? xpen + 0.08 * span : x1 + wms);
    /* numeric tics over the engaged range only, clear of the not-engaged label */
    double step = rc_rep_nice_step(x1 - x0 + wms, 7);
    rc_rep_gp_xtics_step(g, x0 - wms, blocks ? x1 - 0.45 * step : x1 + wms, step);
    if (blocks) {
      fprintf(g, "  set xtics add (\"not engaged\" %.7g)\n", xpen);
      fprintf(g, "  set arrow from %.7g, graph 0 to %.7g, graph 1 nohead dt 2 lc rgb \"#888888\"\n",
              xsep, xsep);
    }
    if (isfinite(w->metric[0].mean))
      fprintf(
          g,
          "  set arrow from %.7g, graph 0 to %.7g, graph 0.78 nohead lw 1.5 lc rgb \"#222222\"\n"
          "  set label \"mean\" at %.7g, graph 0.81 center\n",
          w->metric[0].mean * 1e3, w->metric[0].mean * 1e3, w->metric[0].mean * 1e3);
    if (isfinite(w->metric[0].p95))
      fprintf(g,
              "  set arrow from %.7g, graph 0 to %.7g, graph 0.71 nohead lw 1.5 dt 2 lc rgb "
              "\"#222222\"\n"
              "  set label \"p95\" at %.7g, graph 0.74 center\n",
              w->metric[0].p95 * 1e3, w->metric[0].p95 * 1e3, w->metric[0].p95 * 1e3);
  } else {
    fputs("  set xlabel \"no sample engaged: no t_engage\"\n", g);
    fputs("  set xrange [-1.5:1.5]\n  set xtics (\"not engaged\" 0)\n", g);
  }
  rc_rep_hist_plot(g, w, has_e, blocks, xpen);
  return rc_rep_plot_end(c, &p, "t_engage_hist");
}

/* the band, the points and the overall rate of one input's bins (inside a plot) */
static void rc_rep_gp_rate(FILE *g, const rc_rep_sweep *w, const char *dat, int index,
                           double rate, bool legend, const char *bin_text) {
  /* the rate of all failures in red; when the failure outcomes get lines of their
   * own (BLOCKOUT is red too) it is drawn dark, its band grey */
  int fl[RC_OUTCOME_COUNT_], nf = rc_rep_failing(w, fl);
  fprintf(g,
          "  plot \"%s\" index %d using 1:4:5 with filledcurves fc rgb \"%s\" fs transparent "
          "solid 0.45 %s, \\\n"
          "       \"\" index %d using 1:3 with linespoints lw 2 pt 7 ps 0.8 lc rgb \"%s\" %s",
          dat, index, nf > 1 ? "#c8c8c8" : "#f3a5a5", legend ? "title \"95 % interval\"" : "notitle",
          index, nf > 1 ? "#222222" : "#d62728", legend ? "" : "notitle");
  if (legend) {
    fputs("title ", g);
    rc_gp_str(g, bin_text);
  }
  /* one series per failure outcome, when more than one occurs */
  for (int f = 0; nf > 1 && f < nf; f++) {
    fprintf(g, ", \\\n       \"\" index %d using 1:%d with linespoints lw 1.5 pt 5 ps 0.6 lc rgb \"%s\" ",
            index, 9 + f, rc_plot_outcome_color(rc_outcome_names[fl[f]]));
    if (legend) {
      fputs("title ", g);
      rc_gp_str(g, rc_outcome_names[fl[f]]);
    } else {
      fputs("notitle", g);
    }
  }
  if (isfinite(rate)) {
    char r[48], t[96];
    rc_report_format_rate(rate, r, sizeof r);
    snprintf(t, sizeof t, "overall %s", r);
    fprintf(g, ", \\\n       %.7g with lines dt 2 lw 1.5 lc rgb \"#444444\" ", 100 * rate);
    if (legend) {
      fputs("title ", g);
      rc_gp_str(g, t);
    } else {
      fputs("notitle", g);
    }
  }
  fputs("\n", g);
}

static rc_status rc_rep_plot_z(rc_rep_ctx *c, const rc_rep_sweep *w) {
  if (w->z < 0) return RC_OK;
  const rc_rep_input *in = &w->in[w->z];
  rc_plot p;
  rc_status st =
      rc_plot_begin(&p, c->dir, "blockout_vs_z", 900, 500,
                    "failure rate (every outcome but ENGAGED) vs the spline alignment z with its "
                    "95 % interval, one line per failure outcome", c->diag);
  if (st != RC_OK) return st;
  double ymax = rc_rep_write_bins(p.dat, w, in);
  FILE *g = p.gp;
  char r[48], title[600], bins[160], wd[32], classes[300] = "";
  int fl[RC_OUTCOME_COUNT_], nf = rc_rep_failing(w, fl);
  for (int f = 0; f < nf; f++) {
    size_t l = strlen(classes);
    snprintf(classes + l, sizeof classes - l, "%s%s %ld", f ? ", " : ": ", rc_outcome_names[fl[f]],
             w->oc[fl[f]].count);
  }
  rc_report_format_rate(w->frate, r, sizeof r);
  snprintf(title, sizeof title,
           "Failure rate vs spline alignment z: %ld of %ld samples fail (%s)%s%s", w->failures,
           w->n, r, classes,
           w->failures ? "" : "\nno failure: the band is the 95 % upper bound");
  rc_fmt_num(wd, sizeof wd, in->bins.w * in->scale);
  snprintf(bins, sizeof bins, "rate per bin (%d bins of %s %s)", in->bins.nb, wd, in->shown);
  fputs("  set title ", g);
  rc_gp_str(g, title);
  fprintf(g, "\n  set xlabel \"z [%s] (spline alignment at x_gear)\"\n", in->shown);
  fputs("  set ylabel \"failure rate [%]\"\n", g);
  fprintf(g, "  set yrange [0:%.5g]\n", rc_rep_ymax(ymax));
  fprintf(g, "  set xrange [%.7g:%.7g]\n", in->bins.lo * in->scale, in->bins.hi * in->scale);
  fputs(RC_GP_KEY_BELOW, g);
  rc_rep_gp_rate(g, w, "blockout_vs_z.dat", 0, w->frate, true, bins);
  return rc_rep_plot_end(c, &p, "blockout_vs_z");
}

static rc_status rc_rep_plot_inputs(rc_rep_ctx *c, const rc_rep_sweep *w) {
  int list[RC_SPREAD_MAX], n = 0;
  for (int j = 0; j < w->n_in; j++)
    if (j != w->z && !w->in[j].cycle) list[n++] = j;
  if (n == 0) return RC_OK;
  /* the legend of the outcome lines (more than one failure outcome) in a panel of
   * its own, the cell after the last input (a row more when they fill the grid):
   * inside an input's panel it covered that input's band and lines */
  int fl[RC_OUTCOME_COUNT_];
  bool key = rc_rep_failing(w, fl) > 1;
  int cols = n >= 3 ? 3 : n + key, rows = (n + key + cols - 1) / cols;
  rc_plot p;
  rc_status st =
      rc_plot_begin(&p, c->dir, "blockout_by_input", 420 * cols < 840 ? 840 : 420 * cols,
                    320 * rows + 50, /* at least 840 px: the title wraps below three panels */
                    "failure rate vs each spread input with its 95 % interval, one line per "
                    "failure outcome", c->diag);
  if (st != RC_OK) return st;
  double ymax = 0.0;
  for (int i = 0; i < n; i++) {
    if (i) fputs("\n\n", p.dat);
    double y = rc_rep_write_bins(p.dat, w, &w->in[list[i]]);
    if (y > ymax) ymax = y;
  }
  FILE *g = p.gp;
  char r[48], title[300];
  rc_report_format_rate(w->frate, r, sizeof r);
  /* one line over three panels; two over one or two, whose 840 px do not hold it */
  snprintf(title, sizeof title,
           "Failure rate vs each spread input (overall %s, dashed;%sred band: 95 %% Wilson "
           "interval per bin; a line per failure outcome)",
           r, cols >= 3 ? " " : "\n");
  fprintf(g, "  set multiplot layout %d,%d title ", rows, cols);
  rc_gp_str(g, title);
  fputs("\n  set ylabel \"failure rate [%]\"\n", g);
  fprintf(g, "  set yrange [0:%.5g]\n  unset key\n  set xtics font \",9\"\n", rc_rep_ymax(ymax));
  for (int i = 0; i < n; i++) {
    const rc_rep_input *in = &w->in[list[i]];
    char t[300], xl[96];
    snprintf(t, sizeof t, "%s\n%s", in->key, in->dist);
    snprintf(xl, sizeof xl, "[%s]", in->shown);
    fputs("  set title ", g);
    rc_gp_str(g, t);
    fputs("\n  set xlabel ", g);
    rc_gp_str(g, xl);
    double xa = in->bins.lo * in->scale, xb = in->bins.hi * in->scale;
    if (!(xb > xa)) xb = xa + (xa != 0.0 ? 1e-6 * fabs(xa) : 1e-9);
    fprintf(g, "\n  set xrange [%.10g:%.10g]\n", xa, xb);
    rc_rep_gp_xtics(g, xa, xb, 4);
    rc_rep_gp_rate(g, w, "blockout_by_input.dat", i, w->frate, false, "all failures");
  }
  if (key) {
    /* the same plot command with every point out of range: only the key is drawn */
    fputs("  unset title\n  unset xlabel\n  unset ylabel\n  unset border\n  unset tics\n"
          "  unset grid\n  set xrange [0:1]\n  set yrange [-2:-1]\n"
          "  set key center center vertical font \",11\" noopaque nobox\n", g);
    rc_rep_gp_rate(g, w, "blockout_by_input.dat", 0, w->frate, true, "all failures");
  }
  fputs("  unset multiplot\n", g);
  return rc_rep_plot_end(c, &p, "blockout_by_input");
}

static rc_status rc_rep_plot_phases(rc_rep_ctx *c, const rc_rep_sweep *w) {
  int rows[RC_OUTCOME_COUNT_], n = 0;
  if (w->oc[RC_OUTCOME_ENGAGED].count) rows[n++] = RC_OUTCOME_ENGAGED;
  for (int o = 1; o < RC_OUTCOME_COUNT_; o++)
    if (o != RC_OUTCOME_ENGAGED && w->oc[o].count) rows[n++] = o;
  if (n == 0) return RC_OK;
  rc_plot p;
  rc_status st = rc_plot_begin(&p, c->dir, "phase_times", 900, 250 + 80 * n,
                               "mean time per phase (phase-time breakdown) per outcome", c->diag);
  if (st != RC_OK) return st;
  double xmax = 0.0;
  for (int r = 0; r < n; r++) {
    const double *ph = w->oc[rows[r]].phase;
    double total = 0.0;
    for (int k = 0; k < 5; k++) total += ph[k] * 1e3;
    if (total > xmax) xmax = total;
  }
  if (!(xmax > 0.0)) xmax = 1.0;
  /* blocks 0..6: one per phase; rectangles x, y, x from, x to, y from, y to [ms] */
  for (int k = 0; k < RC_REP_PHASES; k++) {
    fprintf(p.dat, "%s# %s: x centre, row, x from, x to [ms], y from, y to\n", k ? "\n\n" : "",
            rc_rep_phase_name[k]);
    bool any = false;
    for (int r = 0; r < n; r++) {
      const double *ph = w->oc[rows[r]].phase;
      double start = 0.0;
      int upto = k < 5 ? k : 4;
      for (int q = 0; q < upto; q++) start += ph[q] * 1e3;
      double len = ph[k] * 1e3;
      double y0 = r - 0.25, y1 = r + 0.25;
      if (k == 5) y0 = r + 0.30, y1 = r + 0.38;
      if (k == 6) y0 = r + 0.41, y1 = r + 0.49;
      if (!(len > 0.0)) continue;
      fprintf(p.dat, "%.7g %.7g %.7g %.7g %.7g %.7g\n", start + 0.5 * len, 0.5 * (y0 + y1), start,
              start + len, y0, y1);
      any = true;
    }
    if (!any) fprintf(p.dat, "NaN NaN NaN NaN NaN NaN\n");
  }
  /* block 7: the values inside the segments wide enough; block 8: the totals */
  fputs("\n\n# labels: x [ms], row, text\n", p.dat);
  for (int r = 0; r < n; r++) {
    const double *ph = w->oc[rows[r]].phase;
    double start = 0.0;
    for (int k = 0; k < 5; k++) {
      double len = ph[k] * 1e3;
      if (len > 0.075 * xmax) fprintf(p.dat, "%.7g %d \"%.3g\"\n", start + 0.5 * len, r, len);
      start += len;
    }
  }
  fputs("\n\n# totals: x [ms], row, text\n", p.dat);
  for (int r = 0; r < n; r++) {
    const double *ph = w->oc[rows[r]].phase;
    double total = 0.0;
    for (int k = 0; k < 5; k++) total += ph[k] * 1e3;
    fprintf(p.dat, "%.7g %d \"%.4g ms\"\n", total, r, total);
  }
  FILE *g = p.gp;
  fputs(
      "  set title \"Where the time goes: mean time per phase, per outcome [ms]\\n"
      "(thin bars: time stalled on a chamfer and in OVERRIDE, both within P4)\"\n",
      g);
  fputs("  set xlabel \"mean time per sample from the command [ms]\"\n", g);
  fprintf(g, "  set xrange [0:%.5g]\n", xmax * 1.16);
  fprintf(g, "  set yrange [%.2f:-0.7]\n", n - 0.4);
  fputs("  set ytics (", g);
  for (int r = 0; r < n; r++) {
    char t[64];
    snprintf(t, sizeof t, "%s (%ld)", rc_outcome_names[rows[r]], w->oc[rows[r]].count);
    fprintf(g, "%s", r ? ", " : "");
    rc_gp_str(g, t);
    fprintf(g, " %d", r);
  }
  /* the key's columns narrower than gnuplot's estimate: centred under the plot
   * (right of the outcome names), the second one would reach past the canvas */
  fputs(")\n  set grid noytics\n" RC_GP_KEY_BELOW "  set key width -3\n", g);
  fputs("  set style fill solid 1.0 noborder\n", g);
  fputs("  plot ", g);
  for (int k = 0; k < RC_REP_PHASES; k++) {
    fprintf(g,
            "%s\"phase_times.dat\" index %d using 1:2:3:4:5:6 with boxxyerror lc rgb \"%s\" title ",
            k ? ", \\\n       " : "", k, rc_rep_phase_color[k]);
    rc_gp_str(g, rc_rep_phase_name[k]);
  }
  fputs(
      ", \\\n       \"\" index 7 using 1:2:3 with labels font \",9\" notitle"
      ", \\\n       \"\" index 8 using 1:2:3 with labels left offset 0.6,0 notitle\n",
      g);
  return rc_rep_plot_end(c, &p, "phase_times");
}

/* open the scatter plot before the streaming pass writes its points */
rc_status rc_rep_scatter_open(rc_rep_ctx *c, rc_rep_sweep *w, const rc_report_opts *o) {
  if (w->top < 0 || w->oc[RC_OUTCOME_ENGAGED].n_t < 3) return RC_OK;
  long maxp = o->max_points > 0 ? o->max_points : RC_REP_MAX_POINTS;
  long e = w->in[w->top].np > 0 ? w->in[w->top].np : w->oc[RC_OUTCOME_ENGAGED].n_t;
  w->stride = (e + maxp - 1) / maxp;
  if (w->stride < 1) w->stride = 1;
  rc_status st = rc_plot_begin(&w->scatter, c->dir, "t_engage_vs_input", 900, 500,
                               "t_engage vs the input most correlated with it", c->diag);
  if (st != RC_OK) return st;
  w->scatter_open = true;
  for (int k = 0; k < RC_REP_MAX_BINS; k++) w->ext_i[0][k] = w->ext_i[1][k] = -1;
  fprintf(w->scatter.dat, "# engaged samples (one in %ld, every failed one, then each bin's lowest and "
          "highest t_engage not already drawn): %s [%s], t_engage [ms]\n", w->stride,
          w->in[w->top].key, w->in[w->top].shown);
  return RC_OK;
}

rc_status rc_rep_scatter_finish(rc_rep_ctx *c, rc_rep_sweep *w) {
  if (!w->scatter_open) return RC_OK;
  const rc_rep_input *in = &w->in[w->top];
  rc_plot *p = &w->scatter;
  rc_rep_scatter_extremes(w);
  if (w->shown == 0) fputs("NaN NaN\n", p->dat);
  fprintf(p->dat, "\n\n# mean t_engage per bin: %s bin centre [%s], t_engage [ms], samples\n",
          in->key, in->shown);
  bool any = false;
  for (int b = 0; b < in->bins.nb; b++) {
    if (in->bins.tn[b] == 0) continue;
    double x0 = in->bins.lo + b * in->bins.w,
           x1 = b + 1 == in->bins.nb ? in->bins.hi : x0 + in->bins.w;
    fprintf(p->dat, "%.7g %.7g %ld\n", 0.5 * (x0 + x1) * in->scale,
            in->bins.tsum[b] / (double)in->bins.tn[b] * 1e3, in->bins.tn[b]);
    any = true;
  }
  if (!any) fputs("NaN NaN 0\n", p->dat);
  FILE *g = p->gp;
  char title[400], rho[32];
  snprintf(rho, sizeof rho, "%+.3f", in->rho);
  if (w->stride > 1)
    snprintf(title, sizeof title,
             "t_engage vs %s: Spearman rho = %s, the strongest of %d inputs\n%ld engaged "
             "samples, one in %ld shown and each bin's min and max (%ld points)",
             in->key, rho, w->n_in, w->seen,
             w->stride, w->shown);
  else
    snprintf(title, sizeof title,
             "t_engage vs %s: Spearman rho = %s, the strongest of %d inputs\n%ld engaged samples",
             in->key, rho, w->n_in, w->seen);
  fputs("  set title ", g);
  rc_gp_str(g, title);
  char xl[256];
  snprintf(xl, sizeof xl, "%s [%s] (%s)", in->key, in->shown, in->dist);
  fputs("\n  set xlabel ", g);
  rc_gp_str(g, xl);
  fputs("\n  set ylabel \"t_engage [ms]\"\n" RC_GP_KEY_BELOW, g);
  fprintf(g,
          "  plot \"t_engage_vs_input.dat\" index 0 using 1:2 with points pt 7 ps 0.45 lc rgb "
          "\"#601f77b4\" title \"engaged sample\", \\\n"
          "       \"\" index 1 using 1:2 with linespoints lw 2.5 pt 5 ps 0.8 lc rgb \"#d62728\" "
          "title \"mean per bin\"\n");
  w->scatter_open = false;
  return rc_rep_plot_end(c, p, "t_engage_vs_input");
}

rc_status rc_rep_sweep_plots(rc_rep_ctx *c, const rc_rep_sweep *w) {
  rc_status st = rc_rep_plot_z(c, w);
  if (st == RC_OK) st = rc_rep_plot_hist(c, w);
  if (st == RC_OK) st = rc_rep_plot_phases(c, w);
  if (st == RC_OK) st = rc_rep_plot_inputs(c, w);
  return st;
}

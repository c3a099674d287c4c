/* rc_report_tune_plots.c - the plots of a tuning run: convergence, the
 * trade-off front, before/after and the gains' path (gnuplot, report/rc_plot.h).
 * Times and the objective in seconds are drawn in ms, rates in %. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "report/rc_report_tune_data.h"

#include "batch/rc_stats.h"
#include "report/rc_html.h"
#include "report/rc_plot.h"

/* the top of the convergence plot's y range [ms]: 1.1 x the larger of the first
 * evaluation's objective and the 90th percentile of the finite ones (NAN: none) */
static double rc_tune_plot_ytop(const rc_rep_tune *t) {
  double *v = malloc((size_t)(t->n_hist > 0 ? t->n_hist : 1) * sizeof *v);
  if (!v) return NAN;
  long n = 0;
  for (long i = 0; i < t->n_hist; i++)
    if (isfinite(t->obj[i])) v[n++] = t->obj[i] * 1e3;
  double top = NAN;
  if (n > 0) {
    qsort(v, (size_t)n, sizeof *v, rc_cmp_double);
    top = v[(long)(0.9 * (double)(n - 1))];
    if (isfinite(t->obj[0]) && t->obj[0] * 1e3 > top) top = t->obj[0] * 1e3;
    top *= 1.1;
  }
  free(v);
  return top;
}

/* the convergence plot's title: algorithm, objective, the best (feasible)
 * evaluation, the infeasible ones and those above ytop; their number */
static long rc_tune_conv_title(const rc_rep_tune *t, long n_bad, double ytop, char *title,
                               size_t size) {
  const char *alg = rc_tune_run(t, "algorithm"), *kind = rc_tune_run(t, "objective_kind");
  char b[32], head[200];
  long bi = rc_tune_best_feasible(t);
  rc_fmt_num(b, sizeof b, bi >= 0 ? t->obj[bi] * 1e3 : NAN);
  if (bi >= 0)
    snprintf(head, sizeof head, "best %s%s ms at evaluation %.0f of %ld", n_bad ? "feasible " : "",
             b, t->eval[bi], t->n_hist);
  else
    snprintf(head, sizeof head, "no feasible evaluation among %ld", t->n_hist);
  if (n_bad)
    snprintf(title, size, "Tuning convergence: %s, objective %s\n%s; %ld infeasible",
             alg ? alg : "?", kind ? kind : "?", head, n_bad);
  else
    snprintf(title, size, "Tuning convergence: %s, objective %s\n%s", alg ? alg : "?",
             kind ? kind : "?", head);
  /* the y range: up to the start's objective or the 90th percentile, whichever
   * is higher (and a margin): a few far evaluations would flatten the
   * convergence to a line; the title says how many lie above */
  long above = 0;
  for (long i = 0; i < t->n_hist; i++) above += isfinite(ytop) && t->obj[i] * 1e3 > ytop;
  if (above) {
    size_t l = strlen(title);
    snprintf(title + l, size - l, "; %ld above the plotted range", above);
  }
  return above;
}

static rc_status rc_tune_plot_convergence(rc_rep_ctx *c, const rc_rep_tune *t) {
  if (t->n_hist == 0) return RC_OK;
  rc_plot p;
  rc_status st =
      rc_plot_begin(&p, c->dir, "tune_convergence", 900, 500,
                    "tuning convergence: objective and block-out rate per evaluation", c->diag);
  if (st != RC_OK) return st;
  /* best so far: over the feasible evaluations only; the infeasible ones apart */
  double best = INFINITY;
  long n_bad = 0;
  fputs(
      "# every evaluation: eval, objective [ms], best feasible so far [ms], block-out rate [%], "
      "mean t_engage [ms], p95 t_engage [ms], largest normalized constraint violation (> 0: "
      "infeasible)\n",
      p.dat);
  for (long i = 0; i < t->n_hist; i++) {
    if (rc_tune_feasible(t, i) && isfinite(t->obj[i]) && t->obj[i] < best) best = t->obj[i];
    n_bad += !rc_tune_feasible(t, i);
    fprintf(p.dat, "%.17g %.7g %.7g %.7g %.7g %.7g %.7g\n", t->eval[i], t->obj[i] * 1e3,
            isfinite(best) ? best * 1e3 : NAN, t->bo[i] * 100, t->mean[i] * 1e3, t->p95[i] * 1e3,
            t->viol[i]);
  }
  /* one block per stage with feasible points, then the infeasible ones (data index of each) */
  int idx[RC_TUNE_MAX_STAGES], n_idx = 1, bad_idx = -1;
  for (int s = 0; s < t->n_stages; s++) {
    long k = 0;
    for (long i = 0; i < t->n_hist; i++) k += t->stage[i] == s && rc_tune_feasible(t, i);
    idx[s] = -1;
    if (!k) continue;
    idx[s] = n_idx++;
    fprintf(p.dat, "\n\n# stage %s, feasible evaluations: eval, objective [ms]\n",
            t->stage_name[s]);
    for (long i = 0; i < t->n_hist; i++)
      if (t->stage[i] == s && rc_tune_feasible(t, i))
        fprintf(p.dat, "%.17g %.7g\n", t->eval[i], t->obj[i] * 1e3);
  }
  if (n_bad) {
    bad_idx = n_idx++;
    fputs("\n\n# infeasible evaluations (a constraint broken): eval, objective [ms], violation\n",
          p.dat);
    for (long i = 0; i < t->n_hist; i++)
      if (!rc_tune_feasible(t, i))
        fprintf(p.dat, "%.17g %.7g %.7g\n", t->eval[i], t->obj[i] * 1e3, t->viol[i]);
  }
  FILE *g = p.gp;
  char title[400];
  const double ytop = rc_tune_plot_ytop(t);
  const long above = rc_tune_conv_title(t, n_bad, ytop, title, sizeof title);
  fputs("  set title ", g);
  rc_gp_str(g, title);
  fputs(
      "\n  set xlabel \"evaluation\"\n  set ylabel \"objective [ms]\"\n"
      "  set y2label \"block-out rate [%]\"\n  set y2tics\n  set ytics nomirror\n"
      "  set y2range [0:*]\n" RC_GP_KEY_BELOW,
      g);
  if (above) fprintf(g, "  set yrange [*:%.7g]\n", ytop);
  fputs("  plot ", g);
  bool first = true;
  for (int s = 0; s < t->n_stages; s++) {
    if (idx[s] < 0) continue;
    char ttl[64];
    snprintf(ttl, sizeof ttl, "objective (%s)", t->stage_name[s][0] ? t->stage_name[s] : "eval");
    fprintf(g,
            "%s\"tune_convergence.dat\" index %d using 1:2 with points pt 7 ps 0.6 lc rgb \"%s\" "
            "title ",
            first ? "" : ", \\\n       ", idx[s], rc_plot_colors[(s == 0 ? 0 : s + 1) % 8]);
    rc_gp_str(g, ttl);
    first = false;
  }
  if (bad_idx >= 0) {
    fprintf(g,
            "%s\"tune_convergence.dat\" index %d using 1:2 with points pt 2 ps 0.7 lc rgb "
            "\"#9e9e9e\" title \"infeasible (a constraint broken)\"",
            first ? "" : ", \\\n       ", bad_idx);
    first = false;
  }
  fprintf(g,
          "%s\"tune_convergence.dat\" index 0 using 1:3 with steps lw 2.5 lc rgb \"#111111\" "
          "title \"best feasible so far\", \\\n"
          "       \"\" index 0 using 1:4 axes x1y2 with lines lw 1.2 lc rgb \"#d62728\" "
          "title \"block-out rate (right axis)\"\n",
          first ? "" : ", \\\n       ");
  return rc_rep_plot_end(c, &p, "tune_convergence");
}

static rc_status rc_tune_plot_before_after(rc_rep_ctx *c, const rc_rep_tune *t) {
  static const char *const sets[2] = {"in_sample", "validation"};
  static const char *const gains[2] = {"before", "after"};
  static const char *const colors[2] = {"#9e9e9e", "#1f77b4"};
  if (t->n_val == 0) return RC_OK;
  /* no engaged sample in any set (gnuplot refuses a plot of nothing) */
  bool any = false;
  for (int i = 0; i < t->n_val; i++) any |= isfinite(t->val[i].mean);
  if (!any) return RC_OK;
  rc_plot p;
  rc_status st = rc_plot_begin(&p, c->dir, "tune_before_after", 1000, 520,
                               "before/after comparison of the tuned gains", c->diag);
  if (st != RC_OK) return st;
  /* blocks 0, 1: t_engage bars (before, after): x, value [ms]; blocks 2, 3: block-out
   * rate: x, rate, lo, hi [%] */
  for (int gi = 0; gi < 2; gi++) {
    fprintf(p.dat, "%s# %s gains: x, t_engage [ms] (mean and p95 of in_sample, validation)\n",
            gi ? "\n\n" : "", gains[gi]);
    for (int si = 0; si < 2; si++) {
      const rc_tune_val *v = rc_tune_val_of(t, sets[si], gains[gi]);
      double off = gi ? 0.19 : -0.19;
      fprintf(p.dat, "%.2f %.7g\n%.2f %.7g\n", 2 * si + off, v ? v->mean * 1e3 : NAN,
              2 * si + 1 + off, v ? v->p95 * 1e3 : NAN);
    }
  }
  for (int gi = 0; gi < 2; gi++) {
    fprintf(p.dat, "\n\n# %s gains: x, block-out rate, 95 %% lo, hi [%%]\n", gains[gi]);
    for (int si = 0; si < 2; si++) {
      const rc_tune_val *v = rc_tune_val_of(t, sets[si], gains[gi]);
      double off = gi ? 0.19 : -0.19;
      fprintf(p.dat, "%.2f %.7g %.7g %.7g\n", si + off, v ? v->bo * 100 : NAN,
              v ? v->lo * 100 : NAN, v ? v->hi * 100 : NAN);
    }
  }
  FILE *g = p.gp;
  fputs(rc_tune_vehicles(t) > 0
            ? "  set multiplot layout 1,2 title \"Before and after tuning: the events of the "
              "tuning fleet (tuning set) and of a fresh, independent one (validation set)\"\n"
            : "  set multiplot layout 1,2 title \"Before and after tuning: the tuning sample set "
              "(tuning set) and a fresh, independent one (validation set)\"\n",
        g);
  fputs(
      "  set style fill solid 0.9 noborder\n  set boxwidth 0.36\n"
      "  set key outside top center horizontal noopaque nobox\n  set bmargin 4\n",
      g);
  fputs(
      "  set title \"t_engage\"\n  set ylabel \"t_engage [ms]\"\n  set yrange [0:*]\n"
      "  set xrange [-0.6:3.6]\n"
      "  set xtics (\"mean\\ntuning set\" 0, \"p95\\ntuning set\" 1, \"mean\\nvalidation set\" 2, "
      "\"p95\\nvalidation set\" 3)\n",
      g);
  fprintf(g,
          "  plot \"tune_before_after.dat\" index 0 using 1:2 with boxes lc rgb \"%s\" title "
          "\"before\", \\\n"
          "       \"\" index 1 using 1:2 with boxes lc rgb \"%s\" title \"after\", \\\n"
          "       \"\" index 0 using 1:2:(sprintf(\"%%.4g\", $2)) with labels offset 0,0.7 "
          "font \",9\" notitle, \\\n"
          "       \"\" index 1 using 1:2:(sprintf(\"%%.4g\", $2)) with labels offset 0,0.7 "
          "font \",9\" notitle\n",
          colors[0], colors[1]);
  fputs(
      "  set title \"block-out rate (95 % Wilson interval)\"\n  set ylabel \"block-out rate "
      "[%]\"\n  set xrange [-0.6:1.6]\n  set yrange [0:*]\n"
      "  set xtics (\"tuning set\" 0, \"validation set\" 1)\n",
      g);
  fprintf(g,
          "  plot \"tune_before_after.dat\" index 2 using 1:2 with boxes lc rgb \"%s\" title "
          "\"before\", \\\n"
          "       \"\" index 3 using 1:2 with boxes lc rgb \"%s\" title \"after\", \\\n"
          "       for [b = 2:3] \"\" index b using 1:3:(0):($4 - $3) with vectors nohead lw 1.5 "
          "lc rgb \"#222222\" notitle, \\\n"
          "       for [b = 2:3] \"\" index b using ($1 - 0.06):3:(0.12):(0) with vectors nohead "
          "lw 1.5 lc rgb \"#222222\" notitle, \\\n"
          "       for [b = 2:3] \"\" index b using ($1 - 0.06):4:(0.12):(0) with vectors nohead "
          "lw 1.5 lc rgb \"#222222\" notitle\n",
          colors[0], colors[1]);
  fputs("  unset multiplot\n", g);
  return rc_rep_plot_end(c, &p, "tune_before_after");
}

static rc_status rc_tune_plot_gains(rc_rep_ctx *c, const rc_rep_tune *t) {
  int cols[RC_TUNE_MAX_GAINS], n = 0;
  for (int k = 0; k < t->n_gains; k++)
    if (t->gain[k].hist_col >= 0) cols[n++] = k;
  if (t->n_hist == 0 || n == 0) return RC_OK;
  rc_plot p;
  rc_status st = rc_plot_begin(&p, c->dir, "tune_gains", 1150, 500,
                               "the tunable gains per evaluation, within their bounds", c->diag);
  if (st != RC_OK) return st;
  for (int i = 0; i < n; i++) {
    const rc_tune_gain *gn = &t->gain[cols[i]];
    double span = gn->upper - gn->lower;
    fprintf(p.dat,
            "%s# %s [%s] in [%.7g, %.7g]: eval, position in the bounds (0 lower, 1 upper), "
            "value\n",
            i ? "\n\n" : "", gn->key, gn->unit, gn->lower, gn->upper);
    for (long e = 0; e < t->n_hist; e++) {
      double v = t->g[e * t->n_gains + cols[i]];
      fprintf(p.dat, "%.17g %.7g %.9g\n", t->eval[e], span > 0 ? (v - gn->lower) / span : NAN, v);
    }
  }
  FILE *g = p.gp;
  /* the key beside the plot: the gains converge at any height, a key inside hides some */
  fputs(
      "  set title \"The tunable gains per evaluation, as a position within their bounds\"\n"
      "  set xlabel \"evaluation\"\n  set ylabel \"(value - lower) / (upper - lower)\"\n"
      "  set yrange [-0.05:1.05]\n  set key outside right top\n",
      g);
  fputs("  plot ", g);
  for (int i = 0; i < n; i++) {
    fprintf(g, "%s\"tune_gains.dat\" index %d using 1:2 with lines lw 1.8 lc rgb \"%s\" title ",
            i ? ", \\\n       " : "", i, rc_plot_colors[i % 8]);
    rc_gp_str(g, t->gain[cols[i]].key);
  }
  fputs("\n", g);
  return rc_rep_plot_end(c, &p, "tune_gains");
}

/* the trade-off front: objective against the front's metric, tuning and
 * validation set, the start gains marked */
static rc_status rc_tune_plot_front(rc_rep_ctx *c, const rc_rep_tune *t) {
  if (t->n_fr < 2) return RC_OK;
  rc_plot p;
  rc_status st = rc_plot_begin(&p, c->dir, "tune_front", 900, 500,
                               "tuning trade-off front: objective against a constraint", c->diag);
  if (st != RC_OK) return st;
  double sc;
  const char *unit = rc_unit_shown(t->fr[0].unit, 0, &sc);
  fprintf(p.dat, "# front: value [%s], objective [ms], validation value [%s], validation "
          "objective [ms]\n", unit, unit);
  for (int i = 0; i < t->n_fr; i++)
    if (t->fr[i].i > 0)
      fprintf(p.dat, "%.9g %.9g %.9g %.9g\n", sc * t->fr[i].value, t->fr[i].objective * 1e3,
              sc * t->fr[i].val_value, t->fr[i].val_objective * 1e3);
  fputs("\n\n# start gains\n", p.dat);
  for (int i = 0; i < t->n_fr; i++)
    if (t->fr[i].i == 0)
      fprintf(p.dat, "%.9g %.9g %.9g %.9g\n", sc * t->fr[i].value, t->fr[i].objective * 1e3,
              sc * t->fr[i].val_value, t->fr[i].val_objective * 1e3);
  FILE *g = p.gp;
  char title[200], xl[120];
  snprintf(title, sizeof title, "Trade-off front: objective against %s %s", t->fr[0].metric,
           t->fr[0].stat);
  snprintf(xl, sizeof xl, "%s %s [%s]", t->fr[0].metric, t->fr[0].stat, unit);
  fputs("  set title ", g);
  rc_gp_str(g, title);
  fputs("\n  set xlabel ", g);
  rc_gp_str(g, xl);
  fputs("\n  set ylabel \"objective [ms]\"\n" RC_GP_KEY_BELOW
        "  plot \"tune_front.dat\" index 0 using 1:2 with linespoints pt 7 lw 2 lc rgb "
        "\"#1f77b4\" title \"front (tuning set)\", \\\n"
        "       \"\" index 0 using 3:4 with linespoints pt 6 lw 1 dt 2 lc rgb \"#ff7f0e\" "
        "title \"front (validation set)\", \\\n"
        "       \"\" index 1 using 1:2 with points pt 5 ps 2 lc rgb \"#d62728\" "
        "title \"start calibration\"\n",
        g);
  return rc_rep_plot_end(c, &p, "tune_front");
}

rc_status rc_rep_tune_plots(rc_rep_ctx *c, const rc_rep_tune *t) {
  /* in the page's order; the first that fails stops */
  static rc_status (*const plot[])(rc_rep_ctx *, const rc_rep_tune *) = {
      rc_tune_plot_convergence, rc_tune_plot_front, rc_tune_plot_before_after,
      rc_tune_plot_gains};
  rc_status st = RC_OK;
  for (size_t i = 0; st == RC_OK && i < sizeof plot / sizeof plot[0]; i++) st = plot[i](c, t);
  return st;
}

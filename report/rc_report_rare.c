/* rc_report_rare.c - the subset simulation's section of the report: estimate, levels, plots. */
#include "report/rc_report_rare.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "params/rc_params.h"
#include "params/rc_units.h"
#include "batch/rc_blocking.h"
#include "report/rc_html.h"
#include "results/rc_percent.h"
#include "results/rc_rare_store.h"

#define RC_RR_BINS 40
#define RC_RR_PANELS 12

/* the database read once: levels and the states of every level */
typedef struct rc_rr {
  rc_rare_store *store;
  rc_rare_level_row *lv;
  int n;
  rc_rare_states *st; /* per level */
  int d;
  const char *const *key;
} rc_rr;

static void rc_rr_free(rc_rr *r) {
  for (int k = 0; r->st && k < r->n; k++) rc_rare_states_free(&r->st[k]);
  free(r->st);
  free(r->lv);
  rc_rare_store_close(r->store);
}

static rc_status rc_rr_load(rc_rr *r, const char *db, rc_diag *diag) {
  memset(r, 0, sizeof *r);
  rc_status st = rc_rare_store_open(db, NULL, &r->store, diag);
  if (st == RC_OK) st = rc_rare_store_levels(r->store, &r->lv, &r->n, diag);
  if (st != RC_OK || r->n == 0) return st;
  r->d = rc_rare_store_inputs(r->store, &r->key);
  r->st = calloc((size_t)r->n, sizeof *r->st);
  if (!r->st) return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory");
  for (int k = 0; k < r->n && st == RC_OK; k++)
    st = rc_rare_store_states(r->store, r->lv[k].run, r->lv[k].level, true, &r->st[k], diag);
  return st;
}

/* threshold against level, one line per run */
static rc_status rc_rr_threshold(const rc_rr *r, const char *dir, const char *gnuplot,
                                 rc_diag *diag) {
  rc_plot p;
  rc_status st = rc_plot_begin(&p, dir, "rare_threshold", 800, 420,
                               "subset simulation: the threshold of g per level", diag);
  if (st != RC_OK) return st;
  int runs = 0;
  for (int k = 0; k < r->n; k++) {
    if (r->lv[k].level == 0) fprintf(p.dat, "%s# run %d: level, threshold, g_min\n", runs++ ? "\n\n" : "", r->lv[k].run);
    fprintf(p.dat, "%d %.9g %.9g\n", r->lv[k].level, r->lv[k].threshold, r->lv[k].g_min);
  }
  fputs("  set title \"Subset simulation: the threshold of the margin g per level (each run; "
        "failure at g <= 0)\"\n",
        p.gp);
  fputs("  set xlabel \"level\"\n  set ylabel \"margin g [-]\"\n  set grid\n" RC_GP_KEY_BELOW
        "  set xtics 1\n", p.gp);
  /* the first and the last level's points clear of the border */
  int top = 0;
  for (int k = 0; k < r->n; k++) top = r->lv[k].level > top ? r->lv[k].level : top;
  fprintf(p.gp, "  set xrange [-0.15:%.2f]\n", top + 0.15);
  fprintf(p.gp, "  plot for [i=0:%d] \"rare_threshold.dat\" index i using 1:2 with linespoints lw 2 "
                "title sprintf(\"threshold, run %%d\", i), \\\n"
                "       \"rare_threshold.dat\" index 0 using 1:3 with points pt 6 lc rgb \"#888888\" "
                "title \"lowest g of the level (run 0)\", 0 with lines lc rgb \"#cc3311\" dt 2 "
                "title \"g = 0: failure\"\n",
          runs - 1);
  st = rc_plot_finish(&p, gnuplot, diag);
  return st;
}

/* histograms of g per level of run 0 over one common range */
static rc_status rc_rr_hist(const rc_rr *r, const char *dir, const char *gnuplot, rc_diag *diag) {
  double lo = INFINITY, hi = -INFINITY;
  int levels = 0;
  for (int k = 0; k < r->n && r->lv[k].run == 0; k++, levels++)
    for (uint64_t i = 0; i < r->st[k].n; i++)
      if (isfinite(r->st[k].g[i])) lo = fmin(lo, r->st[k].g[i]), hi = fmax(hi, r->st[k].g[i]);
  if (!(hi > lo)) hi = lo + 1;
  rc_plot p;
  rc_status st = rc_plot_begin(&p, dir, "rare_g_hist", 800, 420,
                               "subset simulation: histogram of the margin g per level (run 0)",
                               diag);
  if (st != RC_OK) return st;
  const double w = (hi - lo) / RC_RR_BINS;
  for (int k = 0; k < levels; k++) {
    long count[RC_RR_BINS] = {0};
    for (uint64_t i = 0; i < r->st[k].n; i++) {
      double g = r->st[k].g[i];
      if (!isfinite(g)) continue;
      int b = (int)floor((g - lo) / w);
      count[b < 0 ? 0 : b >= RC_RR_BINS ? RC_RR_BINS - 1 : b]++;
    }
    fprintf(p.dat, "%s# level %d: bin centre of g, states\n", k ? "\n\n" : "", k);
    for (int b = 0; b < RC_RR_BINS; b++) fprintf(p.dat, "%.9g %ld\n", lo + (b + 0.5) * w, count[b]);
  }
  fputs("  set title \"Subset simulation: the margin g of each level's states (run 0; "
        "failure at g <= 0, dashed)\"\n",
        p.gp);
  fputs("  set xlabel \"margin g [-]\"\n  set ylabel \"states\"\n  set grid\n" RC_GP_KEY_BELOW,
        p.gp);
  fprintf(p.gp, "  set arrow from 0, graph 0 to 0, graph 1 nohead lc rgb \"#cc3311\" dt 2\n"
                "  plot for [i=0:%d] \"rare_g_hist.dat\" index i using 1:2 with steps lw 2 "
                "title sprintf(\"level %%d\", i)\n",
          levels - 1);
  return rc_plot_finish(&p, gnuplot, diag);
}

/* the documented unit of a spread input's key ("gearbox.J_red.even": its map's) */
static const char *rc_rr_unit(const char *key) {
  int id = rc_param_find(key);
  const char *dot = strrchr(key, '.');
  if (id < 0 && dot) {
    char map[160];
    snprintf(map, sizeof map, "%.*s", (int)(dot - key), key);
    id = rc_param_find(map);
  }
  return id >= 0 ? rc_param_infos[id].unit : "-";
}

/* per input: every state against g, the failures in red */
static rc_status rc_rr_failures(const rc_rr *r, const char *dir, const char *gnuplot,
                                rc_diag *diag) {
  int panels = r->d < RC_RR_PANELS ? r->d : RC_RR_PANELS, cols = panels < 3 ? panels : 3;
  int rows = (panels + cols - 1) / cols;
  rc_plot p;
  rc_status st = rc_plot_begin(&p, dir, "rare_failures", 330 * cols, 260 * rows + 30,
                               "subset simulation: the states by input, failures (g <= 0) red",
                               diag);
  if (st != RC_OK) return st;
  /* block 0: every state; block 1: the failures; columns g, then the inputs */
  for (int b = 0; b < 2; b++) {
    fprintf(p.dat, "%s# %s: g, then the inputs in their documented units\n", b ? "\n\n" : "",
            b ? "failures" : "states of every level");
    for (int k = 0; k < r->n; k++)
      for (uint64_t i = 0; i < r->st[k].n; i++) {
        double g = r->st[k].g[i];
        if (!isfinite(g) || (b == 1 && g > 0)) continue;
        fprintf(p.dat, "%.9g", g);
        for (int j = 0; j < r->d; j++) fprintf(p.dat, " %.9g", r->st[k].input[i * (uint64_t)r->d + (uint64_t)j]);
        fputc('\n', p.dat);
      }
  }
  long n_fail = 0;
  for (int k = 0; k < r->n; k++)
    for (uint64_t i = 0; i < r->st[k].n; i++) n_fail += r->st[k].g[i] <= 0;
  char title[200];
  snprintf(title, sizeof title,
           "every state of every level by input (grey), the %ld failures g <= 0 (red)", n_fail);
  fprintf(p.gp, "  set multiplot layout %d,%d title ", rows, cols);
  rc_gp_str(p.gp, title);
  fputs("\n  unset key\n  set grid\n  set ylabel \"margin g [-]\"\n"
        "  set format x \"%.3g\"\n  set xtics rotate by 30 right font \",8\"\n",
        p.gp);
  for (int j = 0; j < panels; j++) {
    char xl[200];
    snprintf(xl, sizeof xl, "%s [%s]", r->key[j], rc_rr_unit(r->key[j]));
    fputs("  set xlabel ", p.gp);
    rc_gp_str(p.gp, xl);
    fprintf(p.gp, "\n  plot \"rare_failures.dat\" index 0 using %d:1 with dots lc rgb \"#999999\" "
                  "notitle, \"\" index 1 using %d:1 with points pt 7 ps 0.5 lc rgb \"#cc3311\" "
                  "notitle\n",
            j + 2, j + 2);
  }
  fputs("  unset multiplot\n", p.gp);
  return rc_plot_finish(&p, gnuplot, diag);
}

/* the stored options with the numbers the user wrote (p0, proposal, target_cov,
 * stored with %.17g) as the shortest text that reads back exactly, as `params
 * dump` prints them: "p0 0.1", not "p0 0.10000000000000001" (never longer than
 * the stored text); NULL without memory */
static char *rc_rr_options(const char *opts) {
  static const char *const num_key[] = {"p0", "proposal", "target_cov"};
  char *out = malloc(strlen(opts) + 1);
  if (!out) return NULL;
  char *o = out;
  bool num_next = false;
  for (const char *t = opts; *t;) {
    if (*t == ' ') {
      *o++ = *t++;
      continue;
    }
    size_t len = strcspn(t, " ");
    char word[64], exact[RC_EXACT_TEXT_MAX] = "";
    if (num_next && len < sizeof word) {
      memcpy(word, t, len);
      word[len] = '\0';
      char *end;
      double v = strtod(word, &end);
      if (*end == '\0' && isfinite(v)) rc_units_exact(exact, sizeof exact, v);
    }
    size_t el = strlen(exact);
    if (el > 0 && el <= len) memcpy(o, exact, el), o += el;
    else memcpy(o, t, len), o += len;
    num_next = false;
    for (size_t k = 0; k < sizeof num_key / sizeof num_key[0]; k++)
      num_next |= len == strlen(num_key[k]) && strncmp(t, num_key[k], len) == 0;
    t += len;
  }
  *o = '\0';
  return out;
}

/* the estimate's provenance, as a sweep's: what was estimated, how, by which
 * railcal; the parameter file's text folded below */
static void rc_rr_provenance(FILE *f, rc_rr *r, const char *db) {
  static const char *const label[][2] = {
      {"parameter file", "param_file"},   {"overrides (--set)", "overrides"},
      {"failure set (--failures)", "failures"}, {"seed", "seed"},
      {"N per level (--n-level)", "n_level"},   {"options", "options"},
      {"status", "status"},               {"railcal version", "version"},
      {"build flags", "build_flags"}};
  fputs("<h3 id=\"rare-provenance\">Estimate provenance</h3>\n<table>\n<tr><th>rare "
        "database</th><td>",
        f);
  rc_html_text(f, db);
  fputs("</td></tr>\n", f);
  for (size_t k = 0; k < sizeof label / sizeof label[0]; k++) {
    char *v = rc_rare_store_get(r->store, label[k][1]);
    char *shown = v && strcmp(label[k][1], "options") == 0 ? rc_rr_options(v) : NULL;
    if (shown) free(v), v = shown;
    fputs("<tr><th>", f);
    rc_html_text(f, label[k][0]);
    fputs("</th><td style=\"white-space:pre-line\">", f);
    rc_html_text(f, !v ? "– (not stored: an estimate of an older railcal)" : v[0] ? v : "–");
    fputs("</td></tr>\n", f);
    free(v);
  }
  fputs("</table>\n", f);
  char *text = rc_rare_store_get(r->store, "param_text");
  if (text && text[0]) {
    fputs("<details><summary>the parameter file as it was</summary><pre>", f);
    rc_html_text(f, text);
    fputs("</pre></details>\n", f);
  }
  free(text);
}

/* the estimate and the table of levels */
static void rc_rr_html(FILE *f, rc_rr *r) {
  char *p = rc_rare_store_get(r->store, "p"), *lo = rc_rare_store_get(r->store, "lo95"),
       *hi = rc_rare_store_get(r->store, "hi95"), *cov = rc_rare_store_get(r->store, "cov"),
       *cmax = rc_rare_store_get(r->store, "cov_max"),
       *clin = rc_rare_store_get(r->store, "cov_lineage"),
       *runs = rc_rare_store_get(r->store, "model_runs"),
       *status = rc_rare_store_get(r->store, "status"), *end = rc_rare_store_get(r->store, "end");
  fputs("<section id=\"rare\">\n<h2>Rare failures: subset simulation</h2>\n", f);
  const bool reached = end && strcmp(end, "reached") == 0;
  char *bth = rc_rare_store_get(r->store, "bound_threshold");
  if (p && hi && !reached && atof(p) == 0.0) {
    /* no state reached g <= 0: no estimate; hi95 holds the bound the run supports,
     * or, without bound_threshold, an older railcal's rule of three */
    rc_pct_text t = rc_pct_interval(0.0, 0.0, atof(hi));
    fputs("<p>Failure probability <b>p not estimated</b> ", f);
    if (bth)
      rc_html_printf(f, "(g <= 0 not reached, %s model runs): the run supports p <= %s %%, the "
                        "upper end of P(g <= %.4g) for the last level it went below; no "
                        "interval of p (docs/rare.md, when g <= 0 is not reached).",
                     runs ? runs : "?", t.hi, atof(bth));
    else
      rc_html_printf(f, "(g <= 0 not reached, %s model runs; written by an older railcal): "
                        "its stored upper end %s %% is the rule of three over the last "
                        "level's states, which may be copies of one lineage, not a bound the "
                        "run supports; run the estimate again with this railcal for that "
                        "bound (docs/rare.md, when g <= 0 is not reached).",
                     runs ? runs : "?", t.hi);
    fputs("</p>\n", f);
  } else if (p && lo && hi) {
    rc_pct_text t = rc_pct_interval(atof(p), atof(lo), atof(hi));
    fputs("<p>Failure probability <b>", f);
    rc_html_printf(f, "p = %s %%", t.est);
    fputs("</b> ", f);
    rc_html_printf(f, "(95 %% interval %s %% .. %s %%), CoV %.3f (from the level-0 lineages, the "
                      "interval's), Au & Beck delta %.3f (levels uncorrelated), %.3f (levels "
                      "fully correlated), %s model runs; the estimate %s.", t.lo, t.hi,
                   clin ? atof(clin) : NAN, cov ? atof(cov) : NAN, cmax ? atof(cmax) : NAN,
                   runs ? runs : "?",
                   reached ? "reached g <= 0" : "did not reach g <= 0: do not trust it");
    fputs("</p>\n", f);
  } else {
    fputs("<p>", f);
    rc_html_printf(f, "No estimate yet (status %s): the committed levels are shown.",
                   status ? status : "?");
    fputs("</p>\n", f);
  }
  /* the ring assumed to block where it could not, as the terminal says it (a
   * database of an older railcal stores no range: no line) */
  char *eb = rc_rare_store_get(r->store, "enforce_blocking"),
       *bn = rc_rare_store_get(r->store, "blocking_n"),
       *bmin = rc_rare_store_get(r->store, "blocking_min"),
       *bmax = rc_rare_store_get(r->store, "blocking_max");
  char warn[600];
  if (eb && bn && bmin && bmax &&
      rc_blocking_warning_of(RC_BLOCKING_RARE, strcmp(eb, "true") == 0, atol(bn), atof(bmin),
                             atof(bmax), warn, sizeof warn)) {
    fputs("<p class=\"note\">", f);
    rc_html_text(f, warn);
    fputs("</p>\n", f);
  }
  free(eb), free(bn), free(bmin), free(bmax);
  fputs("<table><tr><th>run</th><th>level</th><th>threshold</th><th>P(level)</th><th>accept</th>"
        "<th>chains</th><th>runs</th><th>g &lt;= 0</th><th>delta</th></tr>\n", f);
  for (int k = 0; k < r->n; k++) {
    const rc_rare_level_row *L = &r->lv[k];
    char b1[32], b2[32], b3[32] = "inf";
    rc_fmt_num(b1, sizeof b1, L->threshold);
    rc_fmt_num(b2, sizeof b2, L->accept);
    /* the level that ended has no delta: stored NaN, "inf" as the terminal prints it */
    if (isfinite(L->delta)) snprintf(b3, sizeof b3, "%.3f", L->delta);
    fprintf(f, "<tr><td>%d</td><td>%d</td><td>%s</td><td>%.4f</td><td>%s</td><td>%lld</td>"
               "<td>%lld</td><td>%lld</td><td>%s</td></tr>\n", L->run, L->level, b1, L->p_cond,
            b2, (long long)L->chains, (long long)L->runs, (long long)L->failures, b3);
  }
  fputs("</table>\n", f);
  free(p), free(lo), free(hi), free(cov), free(cmax), free(clin), free(runs), free(status), free(end);
  free(bth);
}

rc_status rc_report_rare(FILE *html, const char *dir, const char *gnuplot, const char *rare_db,
                         rc_plot_list *plots, rc_diag *diag) {
  rc_rr r;
  rc_status st = rc_rr_load(&r, rare_db, diag);
  if (st == RC_OK && r.n == 0) {
    /* stopped before its first level was committed (a kill, or a tune's estimate
     * cut short): the rest of the page stands, this section says so */
    fputs("<section id=\"rare\">\n<h2>Rare failures: subset simulation</h2>\n<p class=\"note\">"
          "The subset simulation has no committed level yet (it was stopped before its "
          "first level was complete): run its command again with <code>--resume</code>.</p>\n"
          "</section>\n",
          html);
    if (ferror(html)) st = rc_diag_fail(diag, RC_ERR_IO, "cannot write the rare section");
    rc_rr_free(&r);
    return st;
  }
  if (st == RC_OK) st = rc_rr_threshold(&r, dir, gnuplot, diag);
  if (st == RC_OK) st = rc_rr_hist(&r, dir, gnuplot, diag);
  if (st == RC_OK) st = rc_rr_failures(&r, dir, gnuplot, diag);
  if (st == RC_OK) {
    static const char *const names[3] = {"rare_threshold", "rare_g_hist", "rare_failures"};
    for (int k = 0; plots && k < 3 && plots->n < RC_PLOT_LIST_MAX; k++)
      snprintf(plots->name[plots->n++], sizeof plots->name[0], "%s", names[k]);
    rc_rr_html(html, &r);
    rc_html_figure(html, "rare_threshold", "The threshold of each level: the levels step down to "
                 "g = 0; a threshold that stops above 0 is a flat margin");
    rc_html_figure(html, "rare_g_hist", "The margin g of each level's states (run 0): each level "
                 "holds the lowest p0 share of the one before");
    rc_html_figure(html, "rare_failures", "Every state against g per input, the failures red: "
                 "where in the inputs the failure region lies");
    rc_rr_provenance(html, &r, rare_db);
    fputs("</section>\n", html);
    if (ferror(html)) st = rc_diag_fail(diag, RC_ERR_IO, "cannot write the rare section");
  }
  rc_rr_free(&r);
  return st;
}

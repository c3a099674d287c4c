/* rc_report_sobol.c - the Sobol indices of a saltelli sweep in the report. */
#include "report/rc_report_sobol.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "batch/rc_sampler.h"
#include "batch/rc_sobol_study.h"
#include "batch/rc_stats.h"
#include "report/rc_html.h"
#include "report/rc_plot.h"
#include "report/rc_report.h"

#define RC_RS_METRICS 8
#define RC_RS_INPUTS 20

typedef struct rc_rs_index {
  char input[96], spread[96], warning[128];
  double S, S_lo, S_hi, ST, ST_lo, ST_hi;
} rc_rs_index;

typedef struct rc_rs_metric {
  char name[32], unit[16];
  long n, used;
  double mean, var, sum, sum_lo, sum_hi;
  char why[256];            /* why it has no indices (the metric row's warning; "" none) */
  int d;
  rc_rs_index in[RC_RS_INPUTS];
} rc_rs_metric;

struct rc_rep_sobol {
  int m;
  rc_rs_metric metric[RC_RS_METRICS];
  rc_plan plan;             /* RC_PLAN_SALTELLI or _MC; RC_PLAN_COUNT_ unknown */
  uint64_t n;               /* row tuples N */
  char warning[320];        /* the design's (rc_sobol_design_warning), "" none */
  rc_rep_sweep *rates;      /* the rate figures of the base rows (NULL: none) */
};

/* what the rates are of (static: rc_report_result outlives the report) */
static const char rc_rs_rate_of[] = "base samples (rows of A and B)";

static void rc_rs_copy(char *dst, size_t size, const rc_store_value *v) {
  snprintf(dst, size, "%s", !v->null && v->text ? v->text : "");
}

static double rc_rs_num(const rc_store_value *v) { return v->null ? NAN : v->num; }

/* an estimate and its interval from three columns from c on */
static void rc_rs_ci(const rc_store_value *const *col, int c, double *v, double *lo, double *hi) {
  *v = rc_rs_num(col[c]);
  *lo = rc_rs_num(col[c + 1]);
  *hi = rc_rs_num(col[c + 2]);
}

/* a row of sobol_indices: columns by name */
static int rc_rs_on_row(void *user, int n, const char *const *names, const rc_store_value *v) {
  rc_rep_sobol *t = user;
  const rc_store_value *col[16] = {NULL};
  static const char *const want[16] = {"metric", "unit", "kind", "input", "spread", "n",
                                       "used", "mean", "variance", "S", "S_lo", "S_hi",
                                       "ST", "ST_lo", "ST_hi", "warning"};
  for (int c = 0; c < n; c++)
    for (int k = 0; k < 16; k++)
      if (strcmp(names[c], want[k]) == 0) col[k] = &v[c];
  for (int k = 0; k < 16; k++)
    if (!col[k]) return 0; /* another layout: ignored */
  const char *metric = col[0]->text ? col[0]->text : "";
  rc_rs_metric *m = NULL;
  for (int q = 0; q < t->m; q++)
    if (strcmp(t->metric[q].name, metric) == 0) m = &t->metric[q];
  if (!m) {
    if (t->m >= RC_RS_METRICS) return 0;
    m = &t->metric[t->m++];
    rc_rs_copy(m->name, sizeof m->name, col[0]);
    rc_rs_copy(m->unit, sizeof m->unit, col[1]);
  }
  bool is_metric = col[2]->text && strcmp(col[2]->text, "metric") == 0;
  if (is_metric) {
    m->n = (long)rc_rs_num(col[5]);
    m->used = (long)rc_rs_num(col[6]);
    m->mean = rc_rs_num(col[7]);
    m->var = rc_rs_num(col[8]);
    rc_rs_ci(col, 9, &m->sum, &m->sum_lo, &m->sum_hi);
    rc_rs_copy(m->why, sizeof m->why, col[15]);
    return 0;
  }
  if (m->d >= RC_RS_INPUTS) return 0;
  rc_rs_index *x = &m->in[m->d++];
  rc_rs_copy(x->input, sizeof x->input, col[3]);
  rc_rs_copy(x->spread, sizeof x->spread, col[4]);
  rc_rs_copy(x->warning, sizeof x->warning, col[15]);
  rc_rs_ci(col, 9, &x->S, &x->S_lo, &x->S_hi);
  rc_rs_ci(col, 12, &x->ST, &x->ST_lo, &x->ST_hi);
  return 0;
}

/* inputs sorted by ST_i, largest first (NaN last) */
static int rc_rs_cmp(const void *a, const void *b) {
  double x = ((const rc_rs_index *)a)->ST, y = ((const rc_rs_index *)b)->ST;
  if (isnan(x) != isnan(y)) return isnan(x) ? 1 : -1;
  return (y > x) - (y < x);
}

rc_status rc_rep_sobol_load(rc_store *s, rc_rep_sobol **out, rc_diag *diag) {
  *out = NULL;
  if (!rc_store_has_table(s, "sobol_indices")) return RC_OK;
  rc_rep_sobol *t = calloc(1, sizeof *t);
  if (!t) return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory for the Sobol indices");
  rc_status st = rc_store_query(s, "SELECT * FROM sobol_indices ORDER BY rowid", NULL, 0,
                                rc_rs_on_row, t, diag);
  if (st != RC_OK) {
    free(t);
    return st;
  }
  for (int q = 0; q < t->m; q++)
    qsort(t->metric[q].in, (size_t)t->metric[q].d, sizeof t->metric[q].in[0], rc_rs_cmp);
  /* the design: its plan and N, and its warning */
  rc_run_info run = {0};
  t->plan = RC_PLAN_COUNT_;
  if (rc_store_read_run(s, &run, diag) == RC_OK && run.plan) {
    int k = rc_enum_lookup(rc_plan_names, run.plan);
    if (k >= 0 && rc_plan_is_saltelli((rc_plan)k) && run.n_inputs > 0) {
      t->plan = (rc_plan)k;
      t->n = (uint64_t)run.n_samples / (uint64_t)(run.n_inputs + 2);
      rc_sobol_design_warning(t->plan, t->n, t->warning, sizeof t->warning);
    }
  }
  rc_run_info_free(&run);
  diag->msg[0] = '\0';
  *out = t;
  return RC_OK;
}

void rc_rep_sobol_free(rc_rep_sobol *t) {
  if (t) free(t->rates);
  free(t);
}

rc_status rc_rep_sobol_rates(rc_store *s, rc_rep_sobol *t, rc_rep_sweep *w, rc_diag *diag) {
  if (t->plan == RC_PLAN_COUNT_ || t->n == 0 || w->tally) return RC_OK;
  static const char *const idx_col[1] = {"idx"};
  double *idx = NULL;
  rc_outcome *oc = NULL;
  size_t nv = 0;
  rc_status st = rc_store_read_columns(s, idx_col, 1, &idx, &oc, &nv, diag);
  long count[RC_OUTCOME_COUNT_];
  uint64_t base = st == RC_OK ? rc_sobol_base_counts(oc, idx, nv, t->n, count) : 0;
  free(idx);
  free(oc);
  if (st != RC_OK) return st;
  rc_rep_sweep *r = malloc(sizeof *r);
  if (!r) return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory for the Sobol design's rates");
  /* a copy for the rate cards alone: the base rows' counts and rates */
  *r = *w;
  r->n = (long)base;
  r->simulated = r->failures = 0;
  for (int o = 0; o < RC_OUTCOME_COUNT_; o++) {
    r->oc[o].count = count[o];
    if (rc_outcome_is_simulated((rc_outcome)o)) r->simulated += count[o];
    if (rc_outcome_is_failure((rc_outcome)o)) r->failures += count[o];
  }
  r->blockouts = count[RC_OUTCOME_BLOCKOUT];
  rc_rate_ci(r->blockouts, r->simulated, &r->rate, &r->lo, &r->hi);
  rc_rate_ci(r->failures, r->simulated, &r->frate, &r->flo, &r->fhi);
  r->rate_of = rc_rs_rate_of;
  r->rates = NULL;
  free(t->rates);
  t->rates = r;
  w->rates = r;
  return RC_OK;
}

/* the metrics that have indices */
static bool rc_rs_has(const rc_rs_metric *m) { return m->d > 0 && isfinite(m->in[0].ST); }

rc_status rc_rep_sobol_plots(rc_rep_ctx *c, const rc_rep_sobol *t) {
  int shown = 0;
  for (int q = 0; q < t->m; q++) shown += rc_rs_has(&t->metric[q]);
  if (shown == 0) return RC_OK;
  rc_plot p;
  rc_status st = rc_plot_begin(&p, c->dir, "sobol_indices", 1000, 330 * shown + 40,
                               "Sobol indices S_i and ST_i with 95 % intervals, per metric",
                               c->diag);
  if (st != RC_OK) return st;
  /* one block per metric: position, S, S_lo, S_hi, ST, ST_lo, ST_hi, input, spread;
   * the ticks name the input only (its spread is in the table beside the figure), so
   * the rotated labels stay short; the margins fit them: the first one reaches left of
   * its tick, the longest one down */
  int block = 0;
  size_t first_len = 0, longest = 0;
  for (int q = 0; q < t->m; q++) {
    const rc_rs_metric *m = &t->metric[q];
    if (!rc_rs_has(m)) continue;
    fprintf(p.dat, "%s# %s: input position, S, S_lo, S_hi, ST, ST_lo, ST_hi, input, spread\n",
            block++ ? "\n\n" : "", m->name);
    for (int i = 0; i < m->d; i++) {
      const rc_rs_index *x = &m->in[i];
      const size_t len = strlen(x->input);
      if (i == 0 && len > first_len) first_len = len;
      if (len > longest) longest = len;
      fprintf(p.dat, "%d %.6g %.6g %.6g %.6g %.6g %.6g ", i, x->S, x->S_lo, x->S_hi, x->ST,
              x->ST_lo, x->ST_hi);
      rc_gp_str(p.dat, x->input);
      fputc(' ', p.dat);
      rc_gp_str(p.dat, x->spread);
      fputc('\n', p.dat);
    }
  }
  FILE *g = p.gp;
  fprintf(g, "  set multiplot layout %d,1\n", shown);
  fputs("  set style fill solid 0.8 noborder\n  set boxwidth 0.36\n  set grid ytics\n", g);
  /* the key beside the panel, where no bar or interval can be */
  fputs("  set ylabel \"index [-]\"\n  set yrange [-0.1:1.15]\n  set key outside right top\n", g);
  fputs("  set xtics rotate by 20 right font \",10\" nomirror\n", g);
  /* at 20 degrees a label of n characters of font 10 reaches about 0.5 n default
   * character widths to the left and 0.18 n default line heights down */
  fprintf(g, "  set bmargin %d\n  set lmargin %d\n", 2 + (int)(0.18 * (double)longest + 0.999),
          first_len / 2 + 4 > 12 ? (int)(first_len / 2 + 4) : 12);
  block = 0;
  for (int q = 0; q < t->m; q++) {
    const rc_rs_metric *m = &t->metric[q];
    if (!rc_rs_has(m)) continue;
    char title[200];
    snprintf(title, sizeof title, "%s%s: sum S_i = %.2f (%.2f .. %.2f), N = %ld",
             strcmp(m->name, "failure") == 0 ? "failure indicator" : m->name, "", m->sum,
             m->sum_lo, m->sum_hi, m->n);
    fputs("  set title ", g);
    rc_gp_str(g, title);
    fprintf(g, "\n  set xrange [-0.6:%d.6]\n", m->d - 1);
    fprintf(g,
            "  plot \"sobol_indices.dat\" index %d using ($1-0.19):2:xtic(8) with boxes lc rgb "
            "\"#4477aa\" title \"S_i (first order)\", \\\n"
            "       \"\" index %d using ($1-0.19):2:3:4 with yerrorbars lc rgb \"#222222\" pt 0 "
            "notitle, \\\n"
            "       \"\" index %d using ($1+0.19):5 with boxes lc rgb \"#ee6677\" title \"ST_i "
            "(total)\", \\\n"
            "       \"\" index %d using ($1+0.19):5:6:7 with yerrorbars lc rgb \"#222222\" pt 0 "
            "notitle\n",
            block, block, block, block);
    block++;
  }
  fputs("  unset multiplot\n", g);
  return rc_rep_plot_end(c, &p, "sobol_indices");
}

static void rc_rs_cell(FILE *f, double v, double lo, double hi) {
  if (!isfinite(v)) {
    fputs("<td>\xe2\x80\x93</td><td></td>", f);
    return;
  }
  fprintf(f, "<td>%.3f</td><td>%.3f .. %.3f</td>", v, lo, hi);
}

void rc_rep_sobol_html(FILE *f, const rc_rep_ctx *c, const rc_rep_sobol *t) {
  fputs("<h2 id=\"sobol\">Which tolerance drives it: Sobol indices</h2>\n", f);
  fputs("<p>S<sub>i</sub>: the share of the metric's variance that input i causes alone "
        "(Saltelli 2010); ST<sub>i</sub>: its share with every interaction it takes part in "
        "(Jansen). Bars with their 95 % bootstrap intervals; inputs sorted by ST<sub>i</sub>. "
        "1 &minus; &Sigma;S<sub>i</sub> is the share of interactions. See "
        "docs/sensitivity.md.</p>\n",
        f);
  if (t->warning[0]) {
    fputs("<p class=\"note\">Warning: ", f);
    rc_html_text(f, t->warning);
    fputs(".</p>\n", f);
  }
  if (t->rates) {
    const rc_rep_sweep *r = t->rates;
    char est[40], lo[40], hi[40];
    rc_report_format_rate(r->frate, est, sizeof est);
    rc_report_format_ci(r->frate, r->flo, r->fhi, lo, hi, sizeof lo);
    fputs("<p>", f);
    rc_html_printf(f,
                   "Failure rate of the design: %ld of the %ld base samples (the rows of A and "
                   "B, %s) did not engage: %s, 95 %% Wilson interval %s .. %s "
                   "(the rate cards above show these). The N d rows of ",
                   r->failures, r->simulated,
                   t->plan == RC_PLAN_SALTELLI_MC ? "independent Monte-Carlo draws"
                                                  : "a randomized Sobol net",
                   est, lo, hi);
    fputs("E<sub>i</sub> repeat A&#39;s inputs but one, so they are no independent samples "
          "and are left out of the rate; see docs/sensitivity.md.</p>\n",
          f);
  }
  rc_rep_figure(f, c, "sobol_indices",
                "S_i (blue) and ST_i (red) of each spread input with their 95 % intervals, per "
                "metric, sorted by ST_i.",
                true);
  for (int q = 0; q < t->m; q++) {
    const rc_rs_metric *m = &t->metric[q];
    fputs("<h3>", f);
    rc_html_text(f, strcmp(m->name, "failure") == 0 ? "failure indicator" : m->name);
    fputs("</h3>\n", f);
    if (!rc_rs_has(m)) {
      /* why: stored with the indices (a database of an older railcal: "does not vary") */
      fputs("<p class=\"note\">No indices: ", f);
      rc_html_text(f, m->why[0] ? m->why : "the metric does not vary over the design");
      fputs(".</p>\n", f);
      continue;
    }
    /* markup by fputs and fprintf, the unit's text escaped */
    fprintf(f, "<p>mean %.6g ", m->mean);
    rc_html_text(f, m->unit);
    fprintf(f, ", variance %.6g ", m->var);
    rc_html_text(f, m->unit);
    fprintf(f,
            "&sup2; over %ld of %ld row tuples; &Sigma;S<sub>i</sub> = %.3f (%.3f .. %.3f)</p>\n",
            m->used, m->n, m->sum, m->sum_lo, m->sum_hi);
    fputs("<table><tr><th>input</th><th>spread</th><th>S<sub>i</sub></th><th>95 %</th>"
          "<th>ST<sub>i</sub></th><th>95 %</th><th>warning</th></tr>\n",
          f);
    for (int i = 0; i < m->d; i++) {
      const rc_rs_index *x = &m->in[i];
      fputs("<tr><td>", f);
      rc_html_text(f, x->input);
      fputs("</td><td>", f);
      rc_html_text(f, x->spread);
      fputs("</td>", f);
      rc_rs_cell(f, x->S, x->S_lo, x->S_hi);
      rc_rs_cell(f, x->ST, x->ST_lo, x->ST_hi);
      fputs("<td>", f);
      rc_html_text(f, x->warning);
      fputs("</td></tr>\n", f);
    }
    fputs("</table>\n", f);
  }
}

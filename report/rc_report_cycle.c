/* rc_report_cycle.c - the drive-cycle section of the report: figures, plots, tables. */
#include "report/rc_report_cycle.h"

#include "batch/rc_blocking.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "batch/rc_blocking.h"
#include "batch/rc_cycle_study.h"
#include "batch/rc_stats.h"
#include "params/rc_check.h"
#include "params/rc_tune_spec.h"
#include "report/rc_html.h"
#include "results/rc_percent.h"

/* what the section shows, read once */
typedef struct rc_rc {
  rc_cycle_answers a;
  rc_cycle_failed_list failed;
  rc_run_info run;
  rc_file_check *fc;     /* the cycle file again (NULL when it cannot be read) */
  rc_cycle_trace tr;
  rc_cycle_events ev;
  bool have_cycle;       /* the trace and the events are there and match the study */
  char why[1700];        /* else why not */
  long *fail_at;         /* failures of event e over the fleet */
  long n_fail_at;
} rc_rc;

bool rc_report_is_cycle(rc_store *s) {
  rc_run_info r;
  rc_diag d = {{0}};
  if (rc_store_read_run(s, &r, &d) != RC_OK) return false;
  bool yes = r.n_inputs > 0 && r.input_key[0] && !strcmp(r.input_key[0], "cycle.vehicle");
  rc_run_info_free(&r);
  return yes;
}

static void rc_rc_free(rc_rc *c) {
  rc_cycle_events_free(&c->ev);
  rc_cycle_trace_free(&c->tr);
  free(c->fc);
  free(c->fail_at);
  rc_run_info_free(&c->run);
}

/* the cycle file the run recorded, with its overrides: the trace and the events */
static void rc_rc_cycle_file(rc_rc *c) {
  enum { SETS = 256 };
  const char *sets[SETS];
  int n = 0;
  char *ov = c->run.overrides ? c->run.overrides : (char *)"";
  for (char *p = ov; *p && n < SETS;) {
    char *nl = strchr(p, '\n');
    if (nl) *nl = 0;
    if (*p) sets[n++] = p;
    if (!nl) break;
    p = nl + 1;
  }
  rc_diag d = {{0}};
  c->fc = malloc(sizeof *c->fc);
  rc_status st = c->fc && c->run.param_file
                     ? rc_params_check_file(c->run.param_file, sets, n, c->fc, &d)
                     : RC_ERR_NOMEM;
  if (st == RC_OK && !c->fc->has_cycle) st = rc_diag_fail(&d, RC_ERR_VALUE, "no cycle: section");
  if (st == RC_OK) st = rc_cycle_trace_read(c->fc->cycle.speed, &c->tr, &d);
  if (st == RC_OK) st = rc_cycle_events_make(&c->fc->cycle, &c->fc->set.p, &c->tr, &c->ev, &d);
  if (st == RC_OK && c->ev.n != c->a.events)
    st = rc_diag_fail(&d, RC_ERR_VALUE, "it gives %d events now, the study has %ld", c->ev.n,
                      c->a.events);
  c->have_cycle = st == RC_OK;
  if (!c->have_cycle)
    snprintf(c->why, sizeof c->why, "the cycle file %s cannot be read again (%s)",
             c->run.param_file ? c->run.param_file : "?", d.msg[0] ? d.msg : rc_status_name(st));
}

/* one stored row: event index, outcome */
static int rc_rc_on_row(void *user, int n, const char *const *names, const rc_store_value *v) {
  (void)names;
  rc_rc *c = user;
  if (n < 2 || v[0].null || !v[1].text) return 0;
  int o = rc_enum_lookup(rc_outcome_names, v[1].text);
  long e = (long)v[0].num;
  if (o >= 0 && rc_outcome_is_failure((rc_outcome)o) && e >= 0 && e < c->n_fail_at)
    c->fail_at[e]++;
  return 0;
}

static rc_status rc_rc_load(rc_rc *c, rc_store *s, rc_diag *diag) {
  bool found = false;
  rc_status st = rc_store_read_run(s, &c->run, diag);
  if (st == RC_OK) st = rc_cycle_answers_from_summary(s, &c->a, &c->failed, &found, diag);
  if (st == RC_OK && !found)
    st = rc_diag_fail(diag, RC_ERR_VALUE, "the drive-cycle study holds no answers yet (it was "
                      "interrupted, or is a shard: `railcal merge` the shards first)");
  if (st != RC_OK) return st;
  c->n_fail_at = c->a.events > 0 ? c->a.events : 1;
  c->fail_at = calloc((size_t)c->n_fail_at, sizeof *c->fail_at);
  if (!c->fail_at) return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory");
  st = rc_store_query(s, "SELECT \"cycle.event\", outcome FROM samples", NULL, 0, rc_rc_on_row,
                      c, diag);
  if (st == RC_OK) rc_rc_cycle_file(c);
  return st;
}

/* the canvas of cycle_trace [px], its two panels (fractions of it) and the labels' font */
#define RC_RC_W 1100
#define RC_RC_H 520
#define RC_RC_L 0.07
#define RC_RC_R 0.93
#define RC_RC_B 0.11
#define RC_RC_T 0.85
#define RC_RC_GAP 0.02
#define RC_RC_LABEL_FONT 8

int rc_cycle_label_place(const double *t, const double *v, const char *const *text, int n,
                         const rc_cycle_label_frame *fr, double *h) {
  double *box = malloc((size_t)(n > 0 ? n : 1) * 4 * sizeof *box); /* x0, x1, y0, y1 [px] */
  if (!box) return -1;
  const double sx = fr->w_px / (fr->t1 - fr->t0), sy = fr->h_px / fr->v_top;
  const double hh = RC_CYCLE_LABEL_LINE * fr->font_px, lift = 0.4 * fr->font_px;
  int placed = 0;
  for (int i = 0; i < n; i++) {
    double w = (double)strlen(text[i]) * RC_CYCLE_LABEL_EM * fr->font_px;
    double x0 = (t[i] - fr->t0) * sx - 0.5 * w, x1 = x0 + w;
    /* inside the panel: a label at the edge moves in */
    if (x0 < 0) x1 -= x0, x0 = 0;
    if (x1 > fr->w_px) x0 -= x1 - fr->w_px, x1 = fr->w_px;
    h[i] = NAN;
    /* the lowest free row above the point's marker, under the top of the panel */
    for (int k = 0;; k++) {
      double y0 = v[i] * sy + lift + k * hh, y1 = y0 + hh;
      if (y1 > fr->h_px) break;
      bool free_row = true;
      for (int q = 0; q < placed && free_row; q++) {
        const double *b = box + 4 * q;
        free_row = !(x0 < b[1] && b[0] < x1 && y0 < b[3] && b[2] < y1);
      }
      if (!free_row) continue;
      double *b = box + 4 * placed++;
      b[0] = x0, b[1] = x1, b[2] = y0, b[3] = y1;
      h[i] = 0.5 * (y0 + y1) / sy; /* the label's centre [km/h] */
      break;
    }
  }
  free(box);
  return placed;
}

/* block 2 of cycle_trace.dat: the failed events with their labels placed where they
 * do not overlap (rc_cycle_label_place); how many labels are left out, -1 when out
 * of memory */
static int rc_rc_trace_labels(const rc_rc *c, FILE *dat, const rc_cycle_label_frame *fr) {
  int n = 0;
  for (int e = 0; e < c->ev.n; e++) n += c->fail_at[e] > 0;
  double *t = malloc((size_t)(n + 1) * 4 * sizeof *t);
  char (*lab)[48] = malloc((size_t)(n + 1) * sizeof *lab);
  const char **text = malloc((size_t)(n + 1) * sizeof *text);
  long *fails = malloc((size_t)(n + 1) * sizeof *fails);
  int left_out = -1;
  if (t && lab && text && fails) {
    double *v = t + n + 1, *h = v + n + 1, *vp = h + n + 1;
    for (int e = 0, k = 0; e < c->ev.n; e++) {
      if (c->fail_at[e] <= 0) continue;
      const rc_cycle_event *x = &c->ev.e[e];
      t[k] = x->t;
      snprintf(lab[k], sizeof lab[k], "%s->%s %ld/%llu", rc_gear_names[x->gear],
               rc_gear_names[x->target], c->fail_at[e], (unsigned long long)c->a.vehicles);
      text[k] = lab[k];
      /* the label stands above the speed line: the highest speed under its span */
      double half = 0.5 * (double)strlen(lab[k]) * RC_CYCLE_LABEL_EM * fr->font_px /
                    fr->w_px * (fr->t1 - fr->t0);
      v[k] = vp[k] = x->v * 3.6;
      for (int r = 0; r < c->fc->cycle.repeat; r++)
        for (int q = 0; q < c->tr.n; q++) {
          double tq = c->tr.t[q] + r * c->ev.period;
          if (fabs(tq - x->t) <= half) v[k] = fmax(v[k], c->tr.v[q] * 3.6);
        }
      fails[k++] = c->fail_at[e];
    }
    int placed = rc_cycle_label_place(t, v, text, n, fr, h);
    if (placed >= 0) {
      left_out = n - placed;
      for (int k = 0; k < n; k++)
        if (isnan(h[k]))
          fprintf(dat, "%.9g %.9g %ld \"\" NaN\n", t[k], vp[k], fails[k]);
        else
          fprintf(dat, "%.9g %.9g %ld \"%s\" %.6g\n", t[k], vp[k], fails[k], text[k], h[k]);
      if (!n) fputs("NaN NaN 0 \"\" NaN\n", dat);
    }
  }
  free(t);
  free(lab);
  free(text);
  free(fails);
  return left_out;
}

/* speed, gear, events (failed ones red with their counts), oil temperature */
static rc_status rc_rc_trace(const rc_rc *c, const char *dir, const char *gnuplot,
                             rc_diag *diag) {
  rc_plot p;
  rc_status st = rc_plot_begin(&p, dir, "cycle_trace", RC_RC_W, RC_RC_H,
                               "drive cycle: speed, gear, preselections (failed red), oil "
                               "temperature", diag);
  if (st != RC_OK) return st;
  const rc_cycle_spec *sp = &c->fc->cycle;
  int reps = sp->repeat;
  double t_end = 0.0, v_max = 0.0;
  fputs("# block 0: the trace: t [s], v [km/h], T_oil [degC] (empty: oil none)\n", p.dat);
  for (int r = 0; r < reps; r++)
    for (int k = 0; k < c->tr.n; k++) {
      double t = c->tr.t[k] + r * c->ev.period;
      fprintf(p.dat, "%.9g %.9g ", t, c->tr.v[k] * 3.6);
      t_end = fmax(t_end, t), v_max = fmax(v_max, c->tr.v[k] * 3.6);
      if (sp->has_oil)
        fprintf(p.dat, "%.9g\n", sp->T_end - (sp->T_end - sp->T_start) * exp(-t / sp->tau));
      else
        fputs("NaN\n", p.dat);
    }
  fputs("\n\n# block 1: every event: t [s], v [km/h], current gear, target gear, failures "
        "over the fleet\n", p.dat);
  for (int e = 0; e < c->ev.n; e++) {
    const rc_cycle_event *x = &c->ev.e[e];
    fprintf(p.dat, "%.9g %.9g %d %d %ld\n", x->t, x->v * 3.6, (int)x->gear, (int)x->target,
            c->fail_at[e]);
  }
  /* the speed axis a third above the fastest point: room for the labels' rows */
  double t0 = c->tr.n ? fmin(0.0, c->tr.t[0]) : 0.0;
  if (!(t_end > t0)) t_end = t0 + 1.0;
  double v_top = 10.0 * ceil(fmax(v_max, 10.0) * 1.3 / 10.0);
  const rc_cycle_label_frame fr = {t0, t_end, v_top, (RC_RC_R - RC_RC_L) * RC_RC_W,
                                   0.5 * (RC_RC_T - RC_RC_B - RC_RC_GAP) * RC_RC_H,
                                   RC_RC_LABEL_FONT};
  fputs("\n\n# block 2: the failed events: t [s], v [km/h], failures, label, the label's "
        "centre [km/h] (each label at the lowest height above the speed line where it "
        "overlaps no other; NaN and no label: no room left)\n", p.dat);
  int left_out = rc_rc_trace_labels(c, p.dat, &fr);
  if (left_out < 0) {
    rc_plot_abort(&p);
    return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory");
  }
  char failed[160] = "failed (count over the fleet)";
  if (left_out > 0)
    snprintf(failed, sizeof failed, "failed (count over the fleet; %d unlabelled: no room)",
             left_out);
  /* the keys above the panels, one row each: inside, they covered the cold start's
   * events at the left */
  fprintf(p.gp,
          "  set multiplot layout 2,1 margins %.2f,%.2f,%.2f,%.2f spacing 0,%.2f\n"
          "  set grid\n  set format x \"\"\n  set xrange [%.9g:%.9g]\n  set yrange [0:%.9g]\n"
          "  set ylabel \"v [km/h]\"\n"
          "  set key at screen %.2f, screen 0.99 left top vertical maxrows 4 font \",9\" "
          "noopaque nobox\n",
          RC_RC_L, RC_RC_R, RC_RC_B, RC_RC_T, RC_RC_GAP, t0, t_end, v_top, RC_RC_L);
  if (sp->has_oil) fputs("  set y2label \"T_oil [degC]\"\n  set y2tics\n  set ytics nomirror\n", p.gp);
  fputs("  plot \"cycle_trace.dat\" index 0 using 1:2 with lines lc rgb \"#4477aa\" "
        "title \"speed\", \\\n"
        "       \"\" index 1 using 1:2 with points pt 7 ps 0.5 lc rgb \"#222222\" "
        "title \"preselection\", \\\n"
        "       \"\" index 2 using 1:2 with points pt 7 ps 1.2 lc rgb \"#cc3311\" "
        "title ", p.gp);
  rc_gp_str(p.gp, failed);
  fprintf(p.gp, ", \\\n"
          "       \"\" index 2 using 1:5:4 with labels font \",%d\" tc rgb "
          "\"#cc3311\" notitle", RC_RC_LABEL_FONT);
  if (sp->has_oil)
    fputs(", \\\n       \"\" index 0 using 1:3 axes x1y2 with lines dt 2 lc rgb \"#ee7733\" "
          "title \"oil temperature\"", p.gp);
  fprintf(p.gp,
          "\n  unset y2tics\n  unset y2label\n  set ytics mirror\n  set format x \"%%g\"\n"
          "  set key at screen 0.5, screen 0.99 left top vertical maxrows 4 font \",9\" "
          "noopaque nobox\n");
  fputs("  set xlabel \"t [s]\"\n  set ylabel \"gear\"\n  set yrange [0.5:7.5]\n  set ytics 1\n"
        "  plot \"cycle_trace.dat\" index 1 using 1:3 with steps lc rgb \"#4477aa\" "
        "title \"current gear (at the events)\", \\\n"
        "       \"\" index 1 using 1:4 with points pt 1 ps 0.6 lc rgb \"#222222\" "
        "title \"preselected gear\", \\\n"
        "       \"\" index 1 using 1:($5 > 0 ? $4 : NaN) with points pt 7 ps 0.9 lc rgb "
        "\"#cc3311\" title \"failed preselection\"\n"
        "  unset multiplot\n", p.gp);
  return rc_plot_finish(&p, gnuplot, diag);
}

/* failure rate per gear pair with the Wilson interval */
static rc_status rc_rc_pairs(const rc_rc *c, const char *dir, const char *gnuplot,
                             rc_diag *diag) {
  rc_plot p;
  rc_status st = rc_plot_begin(&p, dir, "cycle_pairs", 800, 380,
                               "drive cycle: failure rate per gear pair (95 % Wilson)", diag);
  if (st != RC_OK) return st;
  fputs("# pair, rate [%], lo95 [%], hi95 [%], failed, events\n", p.dat);
  int n = 0;
  for (int g = 1; g < RC_GEAR_COUNT_; g++)
    for (int t = 1; t < RC_GEAR_COUNT_; t++) {
      const rc_cycle_rate *r = &c->a.pair[g][t];
      if (!r->n) continue;
      fprintf(p.dat, "%d \"%s->%s\" %.9g %.9g %.9g %ld %ld\n", n++, rc_gear_names[g],
              rc_gear_names[t], 100 * r->rate, 100 * r->lo, 100 * r->hi, r->k, r->n);
    }
  fputs("  set grid ytics\n  set style fill solid 0.6 border -1\n  set boxwidth 0.6\n"
        "  set ylabel \"failed preselections [%]\"\n  set xlabel \"gear pair (current -> "
        "target)\"\n  set yrange [0:*]\n  set offsets 0.5,0.5,0,0\n" RC_GP_KEY_BELOW
        "  plot \"cycle_pairs.dat\" using 1:3:xtic(2) with boxes lc rgb \"#cc3311\" "
        "title \"failure rate\", \\\n"
        "       \"\" using 1:3:4:5 with yerrorbars lc rgb \"#222222\" pt 0 "
        "title \"95 % Wilson interval\"\n", p.gp);
  return rc_plot_finish(&p, gnuplot, diag);
}

/* friction work per cycle per target gear: mean (95 %) and p99 over vehicles */
static rc_status rc_rc_work(const rc_rc *c, const char *dir, const char *gnuplot,
                            rc_diag *diag) {
  rc_plot p;
  rc_status st = rc_plot_begin(&p, dir, "cycle_work", 800, 380,
                               "drive cycle: friction work per cycle per target gear", diag);
  if (st != RC_OK) return st;
  fputs("# target gear, E_f per cycle mean, lo95, hi95, p99 [J] (NaN: not known)\n", p.dat);
  for (int g = RC_GEAR_1; g <= RC_GEAR_7; g++) {
    const rc_cycle_gear *x = &c->a.gear[g];
    if (!x->events) continue;
    fprintf(p.dat, "%d %.9g %.9g %.9g %.9g\n", g, x->E_cycle_mean, x->E_cycle_lo, x->E_cycle_hi,
            x->E_cycle_p99);
  }
  fputs("  set grid ytics\n  set style fill solid 0.6 border -1\n  set boxwidth 0.35\n"
        "  set ylabel \"cone friction work per cycle [J]\"\n  set xlabel \"target gear\"\n"
        "  set xtics 1\n  set xrange [0.4:7.6]\n  set yrange [0:*]\n" RC_GP_KEY_BELOW
        "  plot \"cycle_work.dat\" using ($1-0.18):2 with boxes lc rgb \"#4477aa\" "
        "title \"mean over the vehicles\", \\\n"
        "       \"\" using ($1-0.18):2:3:4 with yerrorbars lc rgb \"#222222\" pt 0 "
        "title \"95 % interval of the mean\", \\\n"
        "       \"\" using ($1+0.18):5 with boxes lc rgb \"#ee7733\" title \"p99 over the "
        "vehicles\"\n", p.gp);
  return rc_plot_finish(&p, gnuplot, diag);
}

/* a table row of a rate: label, failed, events, rate and interval in % */
static void rc_rc_rate_row(FILE *f, const char *label, const rc_cycle_rate *r) {
  fputs("<tr><td>", f);
  rc_html_text(f, label);
  rc_pct_text t = rc_pct_interval(r->rate, r->lo, r->hi);
  fprintf(f, "</td><td>%ld</td><td>%ld</td><td>%s %%</td><td>[%s, %s] %%</td></tr>\n", r->k,
          r->n, t.est, t.lo, t.hi);
}

#define RC_RC_RATE_HEAD "<tr><th>%s</th><th>failed</th><th>events</th><th>rate</th>" \
                        "<th>95 %% Wilson</th></tr>\n"

/* the tables of the text output */
static void rc_rc_tables(FILE *f, const rc_rc *c) {
  const rc_cycle_answers *a = &c->a;
  char label[64], b[8][32];
  fputs("<h3>Failures</h3>\n<table>\n", f);
  fprintf(f, RC_RC_RATE_HEAD, "figure");
  rc_rc_rate_row(f, "per event", &a->per_event);
  rc_rc_rate_row(f, "cycles failed", &a->cycle_fail);
  rc_fmt_sig(b[0], sizeof b[0], a->per_1000km, 0.0);
  rc_fmt_sig(b[1], sizeof b[1], a->per_1000km_lo, 0.0);
  rc_fmt_sig(b[2], sizeof b[2], a->per_1000km_hi, 0.0);
  fprintf(f, "<tr><td>failures per 1000 km</td><td colspan=\"3\">%s</td><td>[%s, %s]"
             "</td></tr>\n</table>\n", b[0], b[1], b[2]);
  fputs("<h3>Outcomes</h3>\n<table><tr><th>outcome</th><th>events</th></tr>\n", f);
  for (int o = 0; o < RC_OUTCOME_COUNT_; o++)
    if (a->outcome[o])
      fprintf(f, "<tr><td>%s</td><td>%ld</td></tr>\n", rc_outcome_name((rc_outcome)o),
              a->outcome[o]);
  fputs("</table>\n<h3>Per gear pair (current &rarr; target)</h3>\n<table>\n", f);
  fprintf(f, RC_RC_RATE_HEAD, "gear pair");
  for (int g = 1; g < RC_GEAR_COUNT_; g++)
    for (int t = 1; t < RC_GEAR_COUNT_; t++)
      if (a->pair[g][t].n) {
        snprintf(label, sizeof label, "%s -> %s", rc_gear_names[g], rc_gear_names[t]);
        rc_rc_rate_row(f, label, &a->pair[g][t]);
      }
  fputs("</table>\n", f);
  if (a->n_oil) {
    fputs("<h3>Per oil temperature</h3>\n<table>\n", f);
    fprintf(f, RC_RC_RATE_HEAD, "T_oil [degC]");
    for (int k = 0; k < a->n_oil; k++)
      if (a->oil[k].n) {
        snprintf(label, sizeof label, "%g..%g", a->oil_lo[k], a->oil_lo[k] + RC_CYCLE_OIL_BIN);
        rc_rc_rate_row(f, label, &a->oil[k]);
      }
    fputs("</table>\n", f);
  }
  /* the metrics' units as `railcal sim` and the batch summary print them */
  double kp, kt;
  const char *up = rc_unit_shown(rc_tune_metric_units[RC_TUNE_M_P_f_peak], 0, &kp);
  const char *ut = rc_unit_shown(rc_tune_metric_units[RC_TUNE_M_t_engage], 0, &kt);
  /* four significant digits in every number column, the life's work in MJ (in kJ
   * it reached 10^4 and the printing switched to an exponent) */
  fprintf(f, "<h3>Per target gear</h3>\n<table><tr><th>gear</th><th>events</th><th>E_f per cycle "
             "mean [J] (95 %%)</th><th>E_f per cycle p99 [J]</th><th>life mean [MJ]</th>"
             "<th>life p99 [MJ]</th><th>P_f_peak max [%s]</th><th>t_engage mean [%s]</th></tr>\n",
          up, ut);
  for (int g = RC_GEAR_1; g <= RC_GEAR_7; g++) {
    const rc_cycle_gear *x = &a->gear[g];
    if (!x->events) continue;
    const double v[8] = {x->E_cycle_mean, x->E_cycle_p99, x->E_life_mean / 1e6,
                         x->E_life_p99 / 1e6, x->P_f_peak * kp, x->t_engage_mean * kt,
                         x->E_cycle_lo, x->E_cycle_hi};
    for (int k = 0; k < 8; k++) rc_fmt_sig(b[k], sizeof b[k], v[k], 0.0);
    fprintf(f, "<tr><td>%s</td><td>%ld</td><td>%s [%s, %s]</td><td>%s</td><td>%s</td>"
               "<td>%s</td><td>%s</td><td>%s</td></tr>\n", rc_gear_names[g], x->events, b[0],
            b[6], b[7], b[1], b[2], b[3], b[4], b[5]);
  }
  fprintf(f, "</table>\n<p class=\"note\">life: &times; %.6g km / %.5g km per cycle; "
             "&ndash; where a figure is not known (p99 needs --keep all).</p>\n",
          a->life_km, a->cycle_km);
}

/* the events synchronized against their shift's direction (rc_cycle_direction):
 * a line, and with any a table per gear pair and what it means for the figures */
static void rc_rc_direction(FILE *f, const rc_rc *c) {
  rc_cycle_direction d;
  rc_cycle_direction_of(&c->fc->cycle, &c->ev, &d);
  fputs("<h3>Synchronization direction</h3>\n<p>", f);
  if (isnan(d.w_oc_ratio_up))
    rc_html_printf(f, "%ld of %ld events per vehicle are synchronized against their shift's "
                      "direction with SPEC 10's open shaft w_oc = %.6g w_cc for every event.",
                   d.reversed, d.events, d.w_oc_ratio);
  else
    rc_html_printf(f, "%ld of %ld events per vehicle are synchronized against their shift's "
                      "direction with w_oc = %.6g w_cc, upshifts %.6g w_cc "
                      "(cycle.w_oc_ratio_up, beyond SPEC 10).",
                   d.reversed, d.events, d.w_oc_ratio, d.w_oc_ratio_up);
  fputs("</p>\n", f);
  if (!d.reversed) return;
  fputs("<table><tr><th>gear pair</th><th>events per vehicle</th><th>ratio step "
        "i_target/i_current</th><th>w_oc/w_cc</th><th>gear &minus; sleeve speed at the "
        "command</th></tr>\n", f);
  bool up = false, down = false;
  for (int g = 1; g < RC_GEAR_COUNT_; g++)
    for (int t = 1; t < RC_GEAR_COUNT_; t++) {
      if (!d.pair_reversed[g][t]) continue;
      fprintf(f, "<tr><td>%s &rarr; %s</td><td>%ld</td><td>%.4g</td><td>%.4g</td>"
                 "<td>%+.1f %%</td></tr>\n", rc_gear_names[g], rc_gear_names[t],
              d.pair_reversed[g][t], d.step[g][t], d.ratio[g][t],
              100.0 * (d.ratio[g][t] / d.step[g][t] - 1.0));
      up |= t > g;
      down |= t < g;
    }
  fputs("</table>\n", f);
  if (up)
    fputs("<p class=\"note\">In these upshifts the open shaft turns slower than the ratio step, "
          "so the cone speeds the gear up, as in a downshift, or hardly at all near the step: "
          "the friction work, life and t_engage of their target gears above are this "
          "assumption's, not a real upshift's, whose open shaft turns faster. "
          "<code>cycle.w_oc_ratio_up</code> sets the open shaft of upshifts (about 1 under the "
          "model's drag; docs/cycle.md, Limits).</p>\n", f);
  if (down)
    fputs("<p class=\"note\">In these downshifts the open shaft turns faster than the ratio "
          "step (<code>cycle.w_oc_ratio</code> above it), so the cone slows the gear down, as in "
          "an upshift.</p>\n", f);
}

/* headline, figures, tables, the failed events' commands */
static void rc_rc_html(FILE *f, const rc_rc *c) {
  const rc_cycle_answers *a = &c->a;
  fputs("<section id=\"cycle\">\n<h2>Drive cycle</h2>\n<p>", f);
  rc_pct_text t = rc_pct_interval(a->per_event.rate, a->per_event.lo, a->per_event.hi);
  rc_html_printf(f, "%llu vehicles x %ld events (%.3f km each, %ld simulated, %ld invalid): "
                    "%s %% of the preselections failed [%s, %s] %%, %ld of %ld cycles "
                    "had a failed event, %.4g failures per 1000 km.",
                 (unsigned long long)a->vehicles, a->events, a->km, a->simulated, a->invalid,
                 t.est, t.lo, t.hi, a->cycle_fail.k, a->cycle_fail.n, a->per_1000km);
  fputs("</p>\n", f);
  /* the ring assumed to block where it could not: as the terminal says it */
  char warn[600];
  if (rc_blocking_warning_of(RC_BLOCKING_CYCLE, a->enforce_blocking, a->blocking.n,
                             a->blocking.min, a->blocking.max, warn, sizeof warn)) {
    fputs("<p class=\"note\">", f);
    rc_html_text(f, warn);
    fputs("</p>\n", f);
  }
  if (c->have_cycle)
    rc_html_figure(f, "cycle_trace", "The cycle: speed and oil temperature over time (top), the "
                 "gear (bottom); every preselection a dot, the failed ones red with their count "
                 "over the fleet");
  else {
    fputs("<p class=\"note\">No plot of the cycle: ", f);
    rc_html_text(f, c->why);
    fputs(".</p>\n", f);
  }
  rc_html_figure(f, "cycle_pairs", "Failure rate per gear pair with its 95 % Wilson interval");
  rc_html_figure(f, "cycle_work", "Cone friction work per cycle per target gear: the mean over "
               "the vehicles (95 % interval) and the p99");
  rc_rc_tables(f, c);
  if (c->have_cycle) rc_rc_direction(f, c);
  if (c->failed.n) {
    fputs("<h3>First failed events (each reproduced by its command)</h3>\n<table><tr><th>"
          "vehicle:event</th><th>command</th></tr>\n", f);
    for (int k = 0; k < c->failed.n; k++) {
      fputs("<tr><td>", f);
      rc_html_text(f, c->failed.id[k]);
      fputs("</td><td><code>", f);
      rc_html_text(f, c->failed.command[k]);
      fputs("</code></td></tr>\n", f);
    }
    fputs("</table>\n", f);
  }
  fputs("</section>\n", f);
}

rc_status rc_report_cycle(FILE *html, const char *dir, const char *gnuplot, rc_store *s,
                          rc_plot_list *plots, rc_diag *diag) {
  rc_rc *c = calloc(1, sizeof *c);
  if (!c) return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory");
  rc_status st = rc_rc_load(c, s, diag);
  if (st == RC_OK && c->have_cycle) st = rc_rc_trace(c, dir, gnuplot, diag);
  if (st == RC_OK) st = rc_rc_pairs(c, dir, gnuplot, diag);
  if (st == RC_OK) st = rc_rc_work(c, dir, gnuplot, diag);
  if (st == RC_OK) {
    const char *names[3] = {"cycle_trace", "cycle_pairs", "cycle_work"};
    for (int k = c->have_cycle ? 0 : 1; plots && k < 3 && plots->n < RC_PLOT_LIST_MAX; k++)
      snprintf(plots->name[plots->n++], sizeof plots->name[0], "%s", names[k]);
    rc_rc_html(html, c);
    if (ferror(html)) st = rc_diag_fail(diag, RC_ERR_IO, "cannot write the drive-cycle section");
  }
  rc_rc_free(c);
  free(c);
  return st;
}

/* rc_report_tune_html.c - a tuning run's part of the page: its headline cards,
 * the validation, front, synchronization, points, constraints and gains tables,
 * and the tuned gains as --set options. Times and the objective in seconds are
 * shown in ms, rates in %. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "report/rc_report_tune_data.h"

#include "batch/rc_summary.h"
#include "report/rc_html.h"
#include "report/rc_report.h"
#include "optimize/rc_tune.h"
#include "optimize/rc_tune_out.h"
#include "results/rc_tune_store.h"

/* the words of a sample set of the tables ("in_sample", "validation") */
static const char *rc_tune_set_label(const char *set) {
  return strcmp(set, "in_sample") == 0 ? "tuning set"
         : strcmp(set, "validation") == 0 ? "validation set"
                                          : set;
}

static void rc_tune_pct(char *buf, size_t size, double v) { rc_report_format_rate(v, buf, size); }

/* the verdict of the constraints from the tune_constraints rows: the terminal's
 * own NOT VALIDATED lines (optimize/rc_tune_out.c's rc_tune_print_not_validated,
 * fed with the rows as the spec's constraints and the tuned gains' figures, so
 * the page cannot say otherwise than the terminal did) into text, one line
 * each; how many, -1 when out of memory. *broken: constraints the tuned gains
 * break on the tuning set itself (not feasible) */
static int rc_tune_verdict(const rc_rep_tune *t, char **text, int *broken) {
  *text = NULL;
  *broken = 0;
  if (t->n_con_rows <= 0) return 0;
  rc_tune_spec *spec = calloc(1, sizeof *spec);
  rc_tune_summary *sum = calloc(1, sizeof *sum);
  rc_tune_figures *in = calloc(1, sizeof *in), *val = calloc(1, sizeof *val);
  size_t len = 0;
  FILE *ms = spec && sum && in && val ? open_memstream(text, &len) : NULL;
  if (!ms) {
    free(spec), free(sum), free(in), free(val);
    return -1;
  }
  for (int k = 0; k < RC_TUNE_CON_MAX; k++) in->con_ok[k] = val->con_ok[k] = true;
  for (int i = 0; i < t->n_con_rows; i++) {
    const rc_tune_con *k = &t->con[i];
    int metric = rc_enum_lookup(rc_tune_metric_names, k->metric),
        stat = rc_enum_lookup(rc_tune_cstat_names, k->stat);
    if (k->idx < 0 || k->idx >= RC_TUNE_CON_MAX || metric < 0 || stat < 0) continue;
    if (rc_tune_con_of(t, k->idx, "in_sample", "after") != k) continue;
    rc_tune_constraint *c = &spec->con[k->idx];
    c->metric = (rc_tune_metric)metric;
    c->stat = (rc_tune_cstat)stat;
    c->bound = k->bound;
    if (k->idx >= spec->n_con) spec->n_con = k->idx + 1;
    in->con_ok[k->idx] = k->ok != 0;
    in->con_value[k->idx] = k->value;
    *broken += !k->ok;
    const rc_tune_con *v = rc_tune_con_of(t, k->idx, "validation", "after");
    if (v) {
      val->con_ok[k->idx] = v->ok != 0;
      val->con_value[k->idx] = v->value;
    }
  }
  sum->in_after = *in;
  sum->val_after = *val;
  int lines = rc_tune_print_not_validated(ms, "", spec, sum);
  bool bad = fclose(ms) != 0;
  free(spec), free(sum), free(in), free(val);
  return bad ? -1 : lines;
}

/* the verdict as the first card, red, when the tuned gains are NOT VALIDATED
 * or break a constraint on the tuning set: the headline a forwarded page is
 * read by; true when it is such a failure */
static bool rc_tune_verdict_card(FILE *f, const rc_rep_tune *t) {
  char *text = NULL;
  int broken = 0, lines = rc_tune_verdict(t, &text, &broken);
  bool failed = lines > 0 || broken > 0;
  if (lines > 0) {
    /* the terminal's lines, one after the other (each begins " NOT VALIDATED: ") */
    size_t n = strlen(text);
    while (n > 0 && text[n - 1] == '\n') text[--n] = '\0';
    for (char *c = text; *c; c++)
      if (*c == '\n') *c = ';';
    char *d = text;
    while (*d == ' ') d++;
    rc_html_card(f, "main bad", "Validation", "NOT VALIDATED", d);
  } else if (broken > 0) {
    char d[200];
    snprintf(d, sizeof d, "the tuned gains break %d constraint%s on the tuning set itself "
             "(the Constraints table marks it ✗)", broken, broken > 1 ? "s" : "");
    rc_html_card(f, "main bad", "Validation", "NOT FEASIBLE", d);
  }
  free(text);
  return failed;
}

void rc_rep_tune_cards(FILE *f, const rc_rep_tune *t) {
  const char *set = rc_tune_val_of(t, "validation", "after") ? "validation" : "in_sample";
  const rc_tune_val *b = rc_tune_val_of(t, set, "before"), *a = rc_tune_val_of(t, set, "after");
  char x[48], y[48], v[160], d[300];
  /* green only when the constraints hold on both sets */
  bool failed = rc_tune_verdict_card(f, t);
  if (a) {
    rc_fmt_num(x, sizeof x, b ? b->objective * 1e3 : NAN);
    rc_fmt_num(y, sizeof y, a->objective * 1e3);
    snprintf(v, sizeof v, "%s → %s ms", x, y);
    if (rc_tune_vehicles(t) > 0) /* a drive-cycle tune: the set is a fleet's events */
      snprintf(d, sizeof d, "objective before → after tuning, on the %s (%ld events)",
               rc_tune_set_label(set), a->n);
    else
      snprintf(d, sizeof d, "objective before → after tuning, on the %s (n = %ld)",
               rc_tune_set_label(set), a->n);
    rc_html_card(f, failed ? NULL : "good", "Tuning: objective", v, d);
    rc_tune_pct(x, sizeof x, b ? b->bo : NAN);
    rc_tune_pct(y, sizeof y, a->bo);
    snprintf(v, sizeof v, "%s → %s", x, y);
    char lo[48], hi[48];
    rc_report_format_ci(a->bo, a->lo, a->hi, lo, hi, sizeof lo);
    snprintf(d, sizeof d,
             "block-out rate before → after on the %s; after: 95 %% interval %s – %s",
             rc_tune_set_label(set), lo, hi);
    fputs("<div class=\"card\"><div class=\"k\">Tuning: block-out rate</div><div class=\"v\">", f);
    rc_html_text(f, v);
    fputs("</div><div class=\"d\">", f);
    rc_html_text(f, d);
    fputs("</div></div>\n", f);
  } else {
    const char *status = rc_tune_run(t, "status");
    fputs("<div class=\"card\"><div class=\"k\">Tuning run</div><div class=\"v\">", f);
    rc_html_text(f, status ? status : "?");
    fputs("</div><div class=\"d\">", f);
    rc_html_printf(f, "%ld evaluation%s, no before/after validation yet", t->n_hist,
                   t->n_hist == 1 ? "" : "s");
    fputs("</div></div>\n", f);
  }
}

/* the head of one of the section's tables: its heading, an optional
 * paragraph and the header row (title, intro and column titles are HTML; the
 * columns NULL-terminated) */
static void rc_tune_table(FILE *f, const char *title, const char *intro,
                          const char *const *cols) {
  fprintf(f, "<h3>%s</h3>\n", title);
  if (intro) fprintf(f, "<p>%s</p>\n", intro);
  fputs("<table><tr>", f);
  for (int i = 0; cols[i]; i++) fprintf(f, "<th>%s</th>", cols[i]);
  fputs("</tr>\n", f);
}

/* a text cell (escaped), and one with a key in code */
static void rc_tune_td(FILE *f, const char *text) {
  fputs("<td>", f);
  rc_html_text(f, text);
  fputs("</td>", f);
}

static void rc_tune_td_key(FILE *f, const char *key) {
  fputs("<td><code class=\"k\">", f);
  rc_html_text(f, key);
  fputs("</code></td>", f);
}

/* the start and tuned gains on the tuning and validation sets */
static void rc_tune_html_validation(FILE *f, const rc_rep_tune *t) {
  if (t->n_val <= 0) return;
  static const char *const cols[] = {"sample set", "gains", "n", "objective [ms]",
                                     "mean t_engage [ms]", "p95 t_engage [ms]",
                                     "block-out rate", "95 % Wilson interval", NULL};
  rc_tune_table(f, "Before and after", NULL, cols);
  for (int i = 0; i < t->n_val; i++) {
    const rc_tune_val *v = &t->val[i];
    char r[48], lo[48], hi[48];
    fputs(strcmp(v->gains, "after") == 0 ? "<tr style=\"font-weight:bold\">" : "<tr>", f);
    rc_tune_td(f, rc_tune_set_label(v->set));
    rc_tune_td(f, v->gains);
    fprintf(f, "<td class=\"n\">%ld</td>", v->n);
    rc_rep_cell(f, v->objective * 1e3);
    rc_rep_cell(f, v->mean * 1e3);
    rc_rep_cell(f, v->p95 * 1e3);
    rc_tune_pct(r, sizeof r, v->bo);
    rc_report_format_ci(v->bo, v->lo, v->hi, lo, hi, sizeof lo);
    fprintf(f, "<td class=\"n\">%s</td><td class=\"n\">%s – %s</td></tr>\n", r, lo, hi);
  }
  fputs("</table>\n", f);
  /* the stored warnings of the validation (the blocking assumption), as the terminal's */
  for (int i = 0; i < t->n_warn; i++) {
    fputs("<p class=\"note\">warning: ", f);
    rc_html_text(f, t->warn[i]);
    fputs("</p>\n", f);
  }
}

/* validation.rare: the subset simulation of the tuned gains, its interval, and
 * the command that reproduces it; the levels are the section #rare below */
static void rc_tune_html_rare(FILE *f, const rc_rep_tune *t) {
  if (!t->n_ra) return;
  const rc_tune_ra *r = &t->ra;
  static const char *const cols[] = {"failures", "p", "95 % interval", "CoV (lineage)", "dof",
                                     "Au &amp; Beck δ", "model runs", "levels", "end", NULL};
  rc_tune_table(f, "Rare-event validation of the tuned gains",
                "Subset simulation (<code>railcal rare</code>, SPEC 8.2) of the failure "
                "probability P(margin ≤ 0) of the tuned file with the tuned gains, over its "
                "spreads: the rates the validation sweep above is too small to see. Its levels, "
                "thresholds and failure samples are in the section "
                "<a href=\"#rare\">Rare failures: subset simulation</a> below.",
                cols);
  fputs("<tr style=\"font-weight:bold\">", f);
  rc_tune_td(f, r->failures[0] ? r->failures : "every failure outcome");
  /* g <= 0 not reached: no estimate, the bound the run supports (stored as hi) */
  if (r->complete && !r->reached)
    fprintf(f, "<td>not estimated</td><td class=\"n\">p ≤ %.4g</td>", r->hi);
  else
    fprintf(f, "<td class=\"n\">%.4g</td><td class=\"n\">%.4g – %.4g</td>", r->p, r->lo, r->hi);
  fprintf(f, "<td class=\"n\">%.3f</td><td class=\"n\">%.1f</td><td class=\"n\">%.3f</td>",
          r->cov_lineage, r->dof, r->cov);
  fprintf(f, "<td class=\"n\">%ld</td><td class=\"n\">%ld</td>", r->model_runs, r->levels);
  rc_tune_td(f, r->end);
  fputs("</tr>\n</table>\n", f);
  if (!r->complete)
    fputs("<p><b>INTERRUPTED</b>: the estimate did not finish; the command below with "
          "<code>--resume --out</code> this database instead of its <code>--out</code> "
          "continues it (the tuned gains are written: no optimization again).</p>\n", f);
  else if (!r->reached)
    fputs("<p><b>The estimate did not reach g ≤ 0</b>: p is not estimated; the run supports "
          "only the bound shown, the upper end of P(g ≤ b) for the last level it went below "
          "(docs/rare.md, when g ≤ 0 is not reached).</p>\n", f);
  fprintf(f, "<p>N = %ld states per level, p0 %g, seed %ld, on <code>", r->n_level, r->p0,
          r->seed);
  rc_html_text(f, r->file);
  fputs("</code>. The same estimate, bit for bit, into a new database:</p>\n<pre>", f);
  rc_html_text(f, r->command);
  fputs("</pre>\n", f);
}

/* the calibrations of the trade-off front */
static void rc_tune_html_front(FILE *f, const rc_rep_tune *t) {
  if (t->n_fr <= 0) return;
  static const char *const cols[] = {"point", "bound", "value", "objective [ms]",
                                     "validation value", "validation objective [ms]",
                                     "feasible", NULL};
  rc_tune_table(f, "Trade-off front", NULL, cols);
  double sc;
  const char *unit = rc_unit_shown(t->fr[0].unit, 0, &sc);
  for (int i = 0; i < t->n_fr; i++) {
    const rc_tune_fr *r = &t->fr[i];
    if (r->i == 0)
      fputs("<tr><td>start</td>", f);
    else
      fprintf(f, "<tr><td>%d</td>", r->i);
    rc_rep_cell(f, sc * r->bound);
    rc_rep_cell(f, sc * r->value);
    rc_rep_cell(f, r->objective * 1e3);
    rc_rep_cell(f, sc * r->val_value);
    rc_rep_cell(f, r->val_objective * 1e3);
    fprintf(f, "<td>%s</td></tr>\n", r->feasible ? "yes" : "<b>no</b>");
  }
  fprintf(f, "</table>\n<p>The front's metric: <code>%s %s</code> [%s].</p>\n",
          t->fr[0].metric, t->fr[0].stat, unit);
}

/* can each operating point synchronize with the tuned gains */
static void rc_tune_html_sync(FILE *f, const rc_rep_tune *t) {
  if (t->n_sy <= 0) return;
  static const char *const cols[] = {"point", "drag at sync [N m]", "most cone torque [N m]",
                                     "current [A]", "limited by", "force [N]", "", NULL};
  rc_tune_table(f, "Can each point synchronize?",
                "The most cone torque the actuator can give within the bounds (the most "
                "current while synchronizing, the valve's pressure, the piston force, mu_c at "
                "sync) against the drag on the gear at the sync speed. A point where the drag "
                "is the larger cannot engage with any gains: it is not tuned.",
                cols);
  /* a drive-cycle tune: the file's own scenario (not a cycle event), then its events */
  const bool cycle = rc_tune_vehicles(t) > 0;
  for (int i = 0; i < t->n_sy; i++) {
    const rc_tune_sy *y = &t->sy[i];
    fputs("<tr>", f);
    if (cycle) {
      char label[320];
      snprintf(label, sizeof label, i == 0 ? "%s's own scenario (not a cycle event)"
                                           : "the cycle's events (worst at nominal parts)",
               y->file);
      rc_tune_td(f, label);
    } else {
      rc_tune_td(f, y->point[0] ? y->point : y->file);
    }
    rc_rep_cell(f, y->drag);
    rc_rep_cell(f, y->cone);
    rc_rep_cell(f, y->current);
    rc_tune_td_key(f, y->from);
    rc_rep_cell(f, y->force);
    if (cycle && i > 0) {
      fprintf(f, "<td%s>", y->feasible ? "" : " class=\"bad\"");
      rc_html_text(f, y->reason);
      fputs("</td></tr>\n", f);
    } else if (y->feasible) {
      fputs("<td>feasible</td></tr>\n", f);
    } else {
      fputs("<td class=\"bad\"><b>infeasible</b>: ", f);
      rc_html_text(f, y->reason);
      fputs("</td></tr>\n", f);
    }
  }
  fputs("</table>\n", f);
}

/* the operating points of the tuning set and their results */
static void rc_tune_html_points(FILE *f, const rc_rep_tune *t) {
  if (t->n_pt_rows <= 0) return;
  static const char *const cols[] = {"point", "weight", "sample set", "gains", "n",
                                     "objective [ms]", "mean t_engage [ms]",
                                     "p95 t_engage [ms]", "block-out rate",
                                     "Wilson upper 95 %", "constraints", NULL};
  rc_tune_table(f, "Operating points",
                "One calibration over every point; the objective is the weighted sum of the "
                "points' objectives.",
                cols);
  for (int i = 0; i < t->n_pt_rows; i++) {
    const rc_tune_pt *p = &t->pt[i];
    char r[48], lo[48], hi[48];
    fputs("<tr>", f);
    rc_tune_td(f, p->point);
    rc_rep_cell(f, p->weight);
    rc_tune_td(f, rc_tune_set_label(p->set));
    rc_tune_td(f, p->gains);
    fprintf(f, "<td class=\"n\">%ld</td>", p->n);
    rc_rep_cell(f, p->objective * 1e3);
    rc_rep_cell(f, p->mean * 1e3);
    rc_rep_cell(f, p->p95 * 1e3);
    rc_tune_pct(r, sizeof r, p->bo);
    rc_report_format_ci(p->bo, NAN, p->hi, lo, hi, sizeof hi); /* the upper bound alone */
    fprintf(f, "<td class=\"n\">%s</td><td class=\"n\">%s</td><td>%s</td></tr>\n", r, hi,
            t->n_con_rows > 0 ? (p->ok ? "hold" : "<b>broken</b>") : "–");
  }
  fputs("</table>\n", f);
}

/* the constraints and how far each evaluation is from them */
static void rc_tune_html_constraints(FILE *f, const rc_rep_tune *t) {
  if (t->n_con_rows <= 0) return;
  static const char *const cols[4][2] = {
      {"in_sample", "before"}, {"in_sample", "after"}, {"validation", "before"},
      {"validation", "after"}};
  static const char *const head[] = {"constraint", "unit", "in-sample before",
                                     "in-sample after", "validation before",
                                     "validation after", NULL};
  rc_tune_table(f, "Constraints",
                "The statistic of each metric over the set and its margin, bound − value "
                "(negative: broken, marked ✗), in the metric's unit as <code>railcal sim</code> "
                "prints it.",
                head);
  int not_validated = 0;
  for (int i = 0; i < t->n_con_rows; i++) {
    const rc_tune_con *k = &t->con[i];
    if (rc_tune_con_of(t, k->idx, "in_sample", "before") != k) continue;
    double sc;
    const char *unit = rc_unit_shown(k->unit, 0, &sc);
    char b[48];
    rc_fmt_num(b, sizeof b, sc * k->bound);
    fputs("<tr><td><code class=\"k\">", f);
    rc_html_printf(f, "%s %s %s %s%s%s", k->metric, k->stat,
                   rc_tune_cstat_lower(rc_enum_lookup(rc_tune_cstat_names, k->stat)) ? "≥" : "≤",
                   b, strcmp(unit, "-") ? " " : "", strcmp(unit, "-") ? unit : "");
    fputs("</code></td>", f);
    rc_tune_td(f, unit);
    for (int j = 0; j < 4; j++) {
      const rc_tune_con *r = rc_tune_con_of(t, k->idx, cols[j][0], cols[j][1]);
      char v[48], m[48];
      rc_fmt_num(v, sizeof v, r ? sc * r->value : NAN);
      rc_fmt_num(m, sizeof m, r ? sc * r->margin : NAN);
      fputs("<td class=\"n\">", f);
      rc_html_printf(f, "%s (%s%s)%s", v, r && r->margin >= 0 ? "+" : "", m,
                     r && !r->ok ? " ✗" : "");
      fputs("</td>", f);
    }
    fputs("</tr>\n", f);
    const rc_tune_con *ia = rc_tune_con_of(t, k->idx, "in_sample", "after");
    const rc_tune_con *va = rc_tune_con_of(t, k->idx, "validation", "after");
    if (ia && va && ia->ok && !va->ok) not_validated++;
  }
  fputs("</table>\n", f);
  if (not_validated > 0)
    fprintf(f,
            "<p class=\"bad\"><b>Not validated:</b> the tuned gains meet %d "
            "constraint%s on the tuning set that the validation set breaks.</p>\n",
            not_validated, not_validated > 1 ? "s" : "");
}

/* the gains, their bounds and the tuned gains as --set options */
static void rc_tune_html_gains(FILE *f, const rc_rep_ctx *c, const rc_rep_tune *t) {
  if (t->n_gains <= 0) return;
  /* a drive-cycle tune's set is events, any other's samples */
  const bool ev = rc_tune_vehicles(t) > 0;
  const char *const cols[] = {"key",    "unit",  "lower",
                              "upper",  "start", "tuned",
                              "change", "state", ev ? "events in state" : "samples in state",
                              "bounds", NULL};
  rc_tune_table(f, "Gains",
                ev ? "Events in state: how many events of the tuning fleet ran the controller "
                     "state that uses the gain, with the tuned gains; a gain of a state no event "
                     "ran is not identified by the set."
                   : "Samples in state: how many samples of the tuning set ran the controller "
                     "state that uses the gain, with the tuned gains; a gain of a state no sample "
                     "ran is not identified by the set.",
                cols);
  for (int k = 0; k < t->n_gains; k++) {
    const rc_tune_gain *g = &t->gain[k];
    fputs("<tr>", f);
    rc_tune_td_key(f, g->key);
    rc_tune_td(f, g->unit);
    rc_rep_cell(f, g->lower);
    rc_rep_cell(f, g->upper);
    rc_rep_cell(f, g->start);
    rc_rep_cell(f, g->tuned);
    if (isfinite(g->start) && isfinite(g->tuned) && g->start != 0.0)
      fprintf(f, "<td class=\"n\">%+.1f %%</td>", 100.0 * (g->tuned - g->start) / fabs(g->start));
    else
      fputs("<td class=\"n\">–</td>", f);
    rc_tune_td(f, g->state[0] ? g->state : "–");
    if (!isfinite(g->samples))
      fputs("<td class=\"n\">–</td>", f);
    else if (g->samples == 0)
      fputs("<td class=\"n bad\"><b>0: not identified</b></td>", f);
    else
      fprintf(f, "<td class=\"n\">%.0f</td>", g->samples);
    double tol = 1e-6 * (g->upper - g->lower);
    if (g->samples == 0)
      /* no sample ran its state: the tuned value is arbitrary, a bound tells
       * nothing (the terminal gives no bound advice either, tune leaves it out of
       * the overlay and the DCM) */
      fputs("<td>no advice: not identified (left out of the overlay and the DCM)</td>", f);
    else if (isfinite(g->tuned) && g->tuned <= g->lower + tol)
      fputs("<td><b>at lower bound</b>: widen it if the limit it stands for allows</td>", f);
    else if (isfinite(g->tuned) && g->tuned >= g->upper - tol)
      fputs("<td><b>at upper bound</b>: widen it if the limit it stands for allows</td>", f);
    else if (isfinite(g->tuned) && rc_tune_near_bound(g->tuned, g->lower, g->upper) != 0)
      /* a note, as the terminal's: within 1 % of the range, the optimum may lie past it */
      fprintf(f, "<td>near its %s bound (%.2g %% of the range): the optimum may lie past it, "
              "widen it if the limit it stands for allows</td>",
              rc_tune_near_bound(g->tuned, g->lower, g->upper) < 0 ? "lower" : "upper",
              100.0 * fmin(g->tuned - g->lower, g->upper - g->tuned) / (g->upper - g->lower));
    else
      fputs("<td></td>", f);
    fputs("</tr>\n", f);
  }
  fputs("</table>\n", f);
  /* the tuned gains as --set options, to try them */
  const char *pf = rc_tune_run(t, "param_file");
  fputs("<p>Try the tuned gains in a sweep:</p>\n<table><tr><td><code>", f);
  char cmd[8192] = ""; /* shell words (a path with a space stays one), as the summary's */
  rc_shell_word(cmd, sizeof cmd, c->exe ? c->exe : "railcal");
  snprintf(cmd + strlen(cmd), sizeof cmd - strlen(cmd), " batch ");
  rc_shell_word(cmd, sizeof cmd, pf && pf[0] ? pf : "FILE");
  rc_html_text(f, cmd);
  /* a gain no sample ran is left out, as tune leaves it out of the overlay and the DCM */
  for (int k = 0; k < t->n_gains; k++)
    if (isfinite(t->gain[k].tuned) && t->gain[k].samples != 0) {
      char v[40];
      rc_rep_exact(v, sizeof v, t->gain[k].tuned);
      rc_html_printf(f, " --set %s=%s", t->gain[k].key, v);
    }
  fputs("</code></td></tr></table>\n", f);
  /* the tune's constraints hold over the spreads it sampled, not over others */
  fputs("<p>This sweeps the tuning file's own spread. The constraints were checked only over "
        "the inputs that spread varies: put the same <code class=\"k\">--set</code> options "
        "on the production sweep's file (its full spread of parts and conditions) before "
        "releasing the gains; a metric driven by an input the tune did not spread can break its "
        "bound there (docs/tune.md, \"Check the tuned gains on the production sweep\").</p>\n",
        f);
}

void rc_rep_tune_html(FILE *f, const rc_rep_ctx *c, const rc_rep_tune *t) {
  fputs("<h2 id=\"tuning\">Tuning run</h2>\n<table>\n", f);
  /* tune_run's columns, each with its words */
  static const char *const keys[][2] = {
      {"param_file", "parameter file"}, {"algorithm", "algorithm"}, {"seed", "seed"},
      {"samples", "samples"},           {"objective_kind", "objective"},
      {"started", "started"},           {"finished", "finished"},   {"status", "status"}};
  const long vehicles = rc_tune_vehicles(t);
  for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++) {
    const char *v = rc_tune_run(t, keys[i][0]);
    /* a drive-cycle tune's sample set: the events of its vehicles */
    const bool events = vehicles > 0 && strcmp(keys[i][0], "samples") == 0;
    fputs("<tr><th>", f);
    rc_html_text(f, events ? "events" : keys[i][1]);
    fputs("</th><td>", f);
    rc_html_text(f, v && v[0] ? v : "–");
    if (events) rc_html_printf(f, " (of %ld vehicles, drive cycle)", vehicles);
    fputs("</td></tr>\n", f);
  }
  fputs("</table>\n", f);

  rc_tune_html_validation(f, t);
  rc_tune_html_rare(f, t);
  rc_tune_html_front(f, t);
  rc_tune_html_sync(f, t);
  rc_tune_html_points(f, t);
  rc_tune_html_constraints(f, t);
  rc_tune_html_gains(f, c, t);
  fputs("<div class=\"figs\">\n", f);
  rc_rep_figure(f, c, "tune_convergence",
                "Convergence: the objective of every evaluation (points; grey crosses: "
                "infeasible, a constraint broken), the best feasible so far (black steps) and "
                "the block-out rate of each evaluation (red, right axis).",
                false);
  rc_rep_figure(f, c, "tune_before_after",
                vehicles > 0 ? "Before and after: t_engage and block-out rate with the start "
                               "and the tuned gains, on the events of the tuning fleet and of "
                               "a fresh validation fleet."
                             : "Before and after: t_engage and block-out rate with the start "
                               "and the tuned gains, on the tuning sample set and on a fresh "
                               "validation set.",
                false);
  rc_rep_figure(f, c, "tune_front",
                "The trade-off front: the objective of each calibration against the front's "
                "constraint, on the tuning and the validation set, with the start calibration.",
                false);
  rc_rep_figure(f, c, "tune_gains",
                "The path of every tunable gain through its bounds over the evaluations.", false);
  fputs("</div>\n", f);
}

/* rc_report_html.c - a sweep's part of the report page: the headline cards, the
 * figures, the outcome, statistics, inputs and worst-samples tables and the
 * run's provenance. */
#include "report/rc_report_data.h"

#include <inttypes.h>
#include <math.h>
#include <string.h>
#include <time.h>

#include "batch/rc_blocking.h"
#include "batch/rc_stats.h"
#include "report/rc_html.h"

/* a percentage for text, like the rate */
static const char *rc_rep_pct(double rate, char *buf, size_t size) {
  rc_report_format_rate(rate, buf, size);
  return buf;
}

/* a p-value: two significant digits, "< 0.0001" below (with_op: "= 0.03", "< 0.0001") */
static const char *rc_rep_pvalue(double p, bool with_op, char *buf, size_t size) {
  if (!isfinite(p))
    snprintf(buf, size, "\xe2\x80\x93");
  else if (p < 1e-4)
    snprintf(buf, size, "< 0.0001");
  else
    snprintf(buf, size, "%s%.2g", with_op ? "= " : "", p);
  return buf;
}

/* v in its display unit */
static const char *rc_rep_num(double v, double scale, char *buf, size_t size) {
  rc_fmt_num(buf, size, isfinite(v) ? v * scale : NAN);
  return buf;
}

/* "[a, b) unit" of a bin in display units */
static void rc_rep_bin_range(const rc_rep_input *in, int b, char *buf, size_t size) {
  char lo[32], hi[32];
  const rc_rep_bins *bn = &in->bins;
  rc_rep_num(bn->lo + b * bn->w, in->scale, lo, sizeof lo);
  rc_rep_num(b + 1 == bn->nb ? bn->hi : bn->lo + (b + 1) * bn->w, in->scale, hi, sizeof hi);
  /* a dimensionless input ("-") gets no unit: a lone dash reads as punctuation */
  const bool unit = in->shown[0] && strcmp(in->shown, "-") != 0;
  snprintf(buf, size, "[%s, %s%s%s%s", lo, hi, b + 1 == bn->nb ? "]" : ")", unit ? " " : "",
           unit ? in->shown : "");
}

/* ---- the page ---- */

/* the head of a rate card up to its description: the rate as the page formats
 * it, its exact value in data-value */
static void rc_rep_rate_card(FILE *f, bool good, const char *k, const char *id, double rate) {
  char r[48];
  rc_report_format_rate(rate, r, sizeof r);
  fprintf(f,
          "<div class=\"card main%s\"><div class=\"k\">%s</div>"
          "<div class=\"v\" id=\"%s\" data-value=\"%.17g\">",
          good ? " good" : "", k, id, rate);
  rc_html_text(f, r);
  fprintf(f, "</div><div class=\"d\">");
}

/* a stratified sweep's estimate k (0 failure, 1 block-out) after a card's counts:
 * with a Neyman allocation it is the card's value and the counts are no estimate */
static void rc_rep_strata_detail(FILE *f, const rc_rep_sweep *w, int k) {
  if (!w->strat || !isfinite(w->s_rate[k])) return;
  char r[48], lo[48], hi[48];
  rc_report_format_rate(w->s_rate[k], r, sizeof r);
  rc_report_format_ci(w->s_rate[k], w->s_lo[k], w->s_hi[k], lo, hi, sizeof lo);
  if (w->neyman)
    rc_html_printf(f,
                   " (Neyman allocation over %d strata of z: these counts weight the strata by "
                   "their sample counts and are no estimate); the stratified estimate %s, 95 %% "
                   "interval %s – %s",
                   w->strata, r, lo, hi);
  else
    rc_html_printf(f, "; stratified on z over %d strata: %s, 95 %% interval %s – %s", w->strata,
                   r, lo, hi);
}

/* a failure outcome o after the failure card's counts: its count and share, or
 * with a Neyman allocation (ney) its stratified rate and interval with the count
 * beside as allocated (the terminal's per-outcome lines): that share weights the
 * strata by their sample counts and is no estimate */
static void rc_rep_outcome_detail(FILE *f, const rc_rep_sweep *w, bool ney, int o, bool first) {
  char rr[48], lo[48], hi[48];
  const char *sep = first ? ": " : ", ";
  if (!ney) {
    rc_report_format_rate(w->n ? (double)w->oc[o].count / (double)w->n : NAN, rr, sizeof rr);
    rc_html_printf(f, "%s%s %ld (%s)", sep, rc_outcome_names[o], w->oc[o].count, rr);
  } else if (isfinite(w->s_oc_rate[o])) {
    rc_report_format_rate(w->s_oc_rate[o], rr, sizeof rr);
    rc_report_format_ci(w->s_oc_rate[o], w->s_oc_lo[o], w->s_oc_hi[o], lo, hi, sizeof lo);
    rc_html_printf(f, "%s%s %s (stratified, 95 %% interval %s – %s; %ld %s as allocated)", sep,
                   rc_outcome_names[o], rr, lo, hi, w->oc[o].count,
                   w->oc[o].count == 1 ? "sample" : "samples");
  } else {
    /* a summary table of an older railcal holds no stratified rate per outcome */
    rc_html_printf(f, "%s%s %ld %s as allocated (no stratified rate of its own in the summary "
                      "table)", sep, rc_outcome_names[o], w->oc[o].count,
                   w->oc[o].count == 1 ? "sample" : "samples");
  }
}

/* how often: every sample that did not engage, by outcome; of them the block-outs
 * (a Neyman-allocated stratified sweep: its stratified estimates) */
static void rc_rep_cards_rates(FILE *f, const rc_rep_sweep *w) {
  char lo[48], hi[48];
  const bool ney = w->strat && w->neyman && isfinite(w->s_rate[0]);
  /* how often: every sample that did not engage, by outcome */
  rc_rep_rate_card(f, !w->failures, "How often: failure rate", "failure-rate",
                   ney ? w->s_rate[0] : w->frate);
  rc_report_format_ci(w->frate, w->flo, w->fhi, lo, hi, sizeof lo);
  if (ney)
    rc_html_printf(f, "%ld of %s%ld %s did not engage", w->failures, w->rate_of ? "the " : "",
                   w->n, w->rate_of ? w->rate_of : "samples");
  else
    rc_html_printf(f, "%ld of %s%ld %s did not engage; 95 %% Wilson interval %s – %s",
                   w->failures, w->rate_of ? "the " : "", w->n,
                   w->rate_of ? w->rate_of : "samples", lo, hi);
  rc_rep_strata_detail(f, w, 0);
  int fl[RC_OUTCOME_COUNT_], nf = rc_rep_failing(w, fl);
  for (int q = 0; q < nf; q++) rc_rep_outcome_detail(f, w, ney, fl[q], q == 0);
  fputs("</div></div>\n", f);

  rc_rep_rate_card(f, !w->blockouts, "Of them: block-out rate", "blockout-rate",
                   ney ? w->s_rate[1] : w->rate);
  rc_report_format_ci(w->rate, w->lo, w->hi, lo, hi, sizeof lo);
  if (ney)
    rc_html_printf(f, "%ld of %s%ld simulated %s block out", w->blockouts,
                   w->rate_of ? "the " : "", w->simulated, w->rate_of ? w->rate_of : "samples");
  else
    rc_html_printf(f, "%ld of %s%ld simulated %s block out; 95 %% Wilson interval %s – %s",
                   w->blockouts, w->rate_of ? "the " : "", w->simulated,
                   w->rate_of ? w->rate_of : "samples", lo, hi);
  rc_rep_strata_detail(f, w, 1);
  fputs("</div></div>\n", f);
}

/* the samples by outcome and how long the engagement takes */
static void rc_rep_cards_counts(FILE *f, const rc_rep_sweep *w) {
  char d[600], v[160];
  /* outcomes */
  size_t used = 0;
  d[0] = '\0';
  for (int o = 1; o < RC_OUTCOME_COUNT_; o++) {
    if (!w->oc[o].count) continue;
    used += (size_t)snprintf(d + used, used < sizeof d ? sizeof d - used : 0, "%s%s %ld",
                             used ? ", " : "", rc_outcome_names[o], w->oc[o].count);
    if (used >= sizeof d) break;
  }
  snprintf(v, sizeof v, "%ld", w->n);
  rc_html_card(f, NULL, "Samples (N)", v, d);

  /* how long */
  char mean[32], p95[32];
  rc_fmt_num(mean, sizeof mean, w->metric[0].mean * 1e3);
  rc_fmt_num(p95, sizeof p95, w->metric[0].p95 * 1e3);
  if (w->metric[0].n > 0) {
    snprintf(v, sizeof v, "%s ms", mean);
    /* --keep failures: the quantile is the tally histogram's, approximate (the
     * terminal's "≈p95") */
    if (w->tally)
      snprintf(d, sizeof d,
               "mean t_engage over %ld engaged samples; \xe2\x89\x88p95 %s ms (approximate: from "
               "the --keep failures tally, within %.2f %%)",
               w->metric[0].n, p95, 100.0 * RC_TALLY_REL_ERR);
    else
      snprintf(d, sizeof d, "mean t_engage over %ld engaged samples; p95 %s ms", w->metric[0].n,
               p95);
    rc_html_card(f, NULL, "How long: t_engage", v, d);
  } else if (w->sum_cycle && w->engaged > 0) {
    /* a drive cycle's events differ by gear and speed: its section gives t_engage
     * per target gear, one distribution over all of them would mix them */
    rc_html_card(f, NULL, "How long: t_engage", "per target gear",
                "a drive-cycle study: the mean t_engage of each target gear is in the "
                "drive-cycle section below");
  } else {
    rc_html_card(f, NULL, "How long: t_engage", "never engaged",
                "no sample engaged, so there is no t_engage");
  }

}

/* where in z: a window only when the test says z matters, its p beside it */
static void rc_rep_card_z(FILE *f, const rc_rep_sweep *w) {
  char d[600], v[160];
  if (w->z >= 0) {
    const rc_rep_input *z = &w->in[w->z];
    const rc_rep_bins *b = &w->zt;
    char pv[32], test[200];
    snprintf(test, sizeof test, "chi-square test of one failure rate over %d z bins: p %s", b->nb,
             rc_rep_pvalue(w->z_p, true, pv, sizeof pv));
    if (w->failures == 0) {
      rc_html_card(f, "good", "Where in z", "nowhere", "no failure at any z");
    } else if (w->z_window) {
      char zlo[32], zhi[32], top[48];
      long n = 0, k = 0;
      for (int q = w->zr_lo; q <= w->zr_hi; q++) {
        n += b->n[q];
        k += b->bo[q];
      }
      rc_rep_num(b->lo + w->zr_lo * b->w, z->scale, zlo, sizeof zlo);
      rc_rep_num(w->zr_hi + 1 == b->nb ? b->hi : b->lo + (w->zr_hi + 1) * b->w, z->scale, zhi,
                 sizeof zhi);
      snprintf(v, sizeof v, "%s … %s %s", zlo, zhi, z->shown);
      rc_report_format_rate(n ? (double)k / (double)n : NAN, top, sizeof top);
      snprintf(d, sizeof d,
               "%ld of the %ld samples in this z range fail (%s): the bins around the worst one "
               "with at least half its rate%s; z matters: %s, below 0.01",
               k, n, top, w->zr_more ? "; more failures at other z, see the plot" : "", test);
      rc_html_card(f, NULL, "Where in z", v, d);
    } else {
      snprintf(d, sizeof d,
               "the failures are spread over z: no z window stands out beyond chance (%s, not "
               "below 0.01)",
               test);
      rc_html_card(f, NULL, "Where in z", "not in z", d);
    }
  }
}

/* the inputs that are spreads (a drive cycle's conditions are not) */
static int rc_rep_spreads(const rc_rep_sweep *w) {
  int n = 0;
  for (int j = 0; j < w->n_in; j++) n += !w->in[j].cycle;
  return n;
}

/* which spread moves the failure rate, what drives t_engage, the worst case */
static void rc_rep_cards_inputs(FILE *f, const rc_rep_sweep *w) {
  char d[1600], v[160];
  if (w->which >= 0 && w->failures > 0) {
    const rc_rep_input *in = &w->in[w->which];
    char a[48], b[48], ra[96], rb[96];
    rc_rep_bin_range(in, in->bo_min_bin, ra, sizeof ra);
    rc_rep_bin_range(in, in->bo_max_bin, rb, sizeof rb);
    /* the test named as the one run; the floor of the permutation test is a bound */
    char pv[48];
    const char *test = in->perm ? "permutation test" : "chi-square test";
    if (in->chi2_p <= RC_REP_P_TIE)
      snprintf(pv, sizeof pv, "p \xe2\x89\xa4 0.0001");
    else
      snprintf(pv, sizeof pv, "p = %.2g", in->chi2_p);
    int at = snprintf(d, sizeof d, "failure rate from %s in %s to %s in %s (%s %s)",
                      rc_rep_pct(in->bo_min, a, sizeof a), ra,
                      rc_rep_pct(in->bo_max, b, sizeof b), rb, test, pv);
    /* inputs tied at the test's floor: named, the first by the terminal's measure */
    if (w->n_tied > 0 && at > 0 && (size_t)at < sizeof d) {
      at += snprintf(d + at, sizeof d - (size_t)at, "; tied at p \xe2\x89\xa4 0.0001 with");
      for (int t = 0; t < w->n_tied && at > 0 && (size_t)at < sizeof d; t++)
        at += snprintf(d + at, sizeof d - (size_t)at, "%s %s", t ? "," : "",
                       w->in[w->tied[t]].key);
      if (at > 0 && (size_t)at < sizeof d && isfinite(in->mw_z))
        snprintf(d + at, sizeof d - (size_t)at,
                 ", first by its Mann-Whitney |z| %.1f (the terminal's \"points at\")",
                 in->mw_z);
    }
    rc_html_card(f, "key", "Which spread moves it most", in->key, d);
  } else if (w->failures > 0 && w->failures < w->n && rc_rep_spreads(w) > (w->z >= 0)) {
    rc_html_card(f, "key", "Which spread moves it most", "none beyond chance",
                "no spread input other than z changes the failure rate significantly "
                "(chi-square test over its bins: every p >= 0.01)");
  }
  if (w->top >= 0) {
    const rc_rep_input *in = &w->in[w->top];
    snprintf(d, sizeof d, "Spearman rho %+.3f with t_engage (the strongest of %d inputs)",
             in->rho, w->n_in);
    rc_html_card(f, "key", "What drives t_engage", in->key, d);
  }
  if (w->n_worst > 0) {
    const rc_rep_worst *ws = &w->worst[0];
    char t[32];
    rc_fmt_num(t, sizeof t, ws->t_engage * 1e3);
    snprintf(v, sizeof v, "sample %lld", ws->idx);
    if (isfinite(ws->t_engage))
      snprintf(d, sizeof d,
               "%s, t_engage %s ms: reproduce it with the command in the "
               "worst-samples table",
               ws->outcome, t);
    else
      snprintf(d, sizeof d, "%s: reproduce it with the command in the worst-samples table",
               ws->outcome);
    fputs("<a href=\"#worst\" style=\"text-decoration:none;color:inherit;flex:1;display:flex\">",
          f);
    rc_html_card(f, NULL, "Worst case", v, d);
    fputs("</a>\n", f);
  }
}

/* the ring assumed to block where blocking_safety says it could not: one line */
static void rc_rep_blocking_note(FILE *f, const rc_rep_sweep *w) {
  for (int k = 0; k < RC_REP_N_METRICS; k++) {
    const rc_rep_stat *m = &w->metric[k];
    char warn[400];
    if (strcmp(rc_rep_metric[k].name, "blocking_safety") == 0 &&
        rc_blocking_warning(w->enforce_blocking, m->n, m->min, m->max, warn, sizeof warn)) {
      fputs("<p class=\"note\">", f);
      rc_html_text(f, warn);
      fputs("</p>\n", f);
    }
  }
}

/* beside the block-out rate: the block-outs that never stalled (t_stall 0), runs
 * still indexing when t_max struck after a long synchronization, a block-out by
 * the t_max rule and not a stall on the chamfers (the terminal's line under its
 * block-out rate); over every stored row, so of a saltelli design's every row */
static void rc_rep_card_unstalled(FILE *f, const rc_rep_sweep *w) {
  if (w->blockouts_unstalled <= 0) return;
  char v[64];
  snprintf(v, sizeof v, "%ld of %ld", w->blockouts_unstalled, w->blockouts);
  fprintf(f,
          "<div class=\"card bad\"><div class=\"k\">Of the block-outs: never stalled</div>"
          "<div class=\"v\" id=\"blockouts-unstalled\" data-value=\"%ld\">",
          w->blockouts_unstalled);
  rc_html_text(f, v);
  fputs("</div><div class=\"d\">", f);
  rc_html_printf(f,
                 "%ld of the %ld block-outs%s have t_stall 0: still indexing when t_max struck "
                 "after a long synchronization, a block-out by the t_max rule (docs/model.md), "
                 "not a stall on the chamfers; their cause is the synchronization time, not "
                 "the indexing",
                 w->blockouts_unstalled, w->blockouts,
                 w->rates ? " among all the design's rows" : "");
  fputs("</div></div>\n", f);
}

void rc_rep_cards(FILE *f, const rc_rep_sweep *w) {
  rc_rep_cards_rates(f, w->rates ? w->rates : w);
  rc_rep_card_unstalled(f, w);
  rc_rep_cards_counts(f, w);
  rc_rep_card_z(f, w);
  rc_rep_cards_inputs(f, w);
}

static void rc_rep_html_outcomes(FILE *f, const rc_rep_sweep *w) {
  fputs(
      "<h2 id=\"outcomes\">Outcomes</h2>\n<table><tr><th>outcome</th><th>samples</th>"
      "<th>share</th><th>95 % Wilson interval</th><th>mean time to the end [ms]</th></tr>\n",
      f);
  for (int o = 1; o < RC_OUTCOME_COUNT_; o++) {
    const rc_rep_outcome *oc = &w->oc[o];
    if (!oc->count) continue;
    double share, lo, hi, sum = 0.0;
    char a[48], b[48], c[48];
    rc_rate_ci(oc->count, w->n, &share, &lo, &hi);
    rc_report_format_ci(share, lo, hi, b, c, sizeof b);
    for (int k = 0; k < 5; k++) sum += oc->phase[k];
    fprintf(f,
            "<tr%s><td>%s</td><td class=\"n\">%ld</td><td class=\"n\">%s</td>"
            "<td class=\"n\">%s – %s</td>",
            o == RC_OUTCOME_ENGAGED ? "" : " class=\"bad\"", rc_outcome_names[o], oc->count,
            rc_rep_pct(share, a, sizeof a), b, c);
    char t[48];
    rc_fmt_sig(t, sizeof t, sum * 1e3, 0.0);
    fprintf(f, "<td class=\"n\">%s</td></tr>\n", t);
  }
  fprintf(
      f,
      "<tr><th>all</th><td class=\"n\"><b>%ld</b></td><td></td><td></td><td></td></tr>\n</table>\n",
      w->n);
}

/* where the statistics come from (when not from the summary table of a complete
 * --keep all sweep), then the header of their table */
/* the statistics' notes and the table's head; false when there are no statistics
 * to show (a drive-cycle study's: its summary holds the cycle's answers): then no
 * table, not a column of zero counts */
static bool rc_rep_stats_head(FILE *f, const rc_rep_sweep *w) {
  if (w->tally) {
    fputs("<p class=\"note\">", f);
    rc_html_printf(f,
                   "This sweep was run with --keep failures: only the samples "
                   "that did not succeed are stored. Counts, rates, means, sd and max are exact "
                   "(from the stored tally); the quantiles p50 .. p99 and the t_engage histogram "
                   "are approximate, within %.2f %% of the value; the scatter plot and the mean "
                   "t_engage per bin need every sample's row and stay empty.",
                   100.0 * RC_TALLY_REL_ERR);
    fputs("</p>\n", f);
  }
  if (w->sum_fresh)
    fputs("<p class=\"note\">The summary table does not match the committed samples (an "
          "unfinished, interrupted or killed sweep): every statistic on this page is of a "
          "summary built afresh over the committed samples, the one <code>railcal batch</code> "
          "would print for them.</p>\n",
          f);
  else if (w->sum_cycle)
    fputs("<p class=\"note\">A drive-cycle study: its summary table holds the cycle's answers "
          "(the drive-cycle section below: rates per event, per gear pair and per oil "
          "temperature, friction work per gear). Counts and rates over all events are shown "
          "here; the statistics of the metrics over the events are not.</p>\n",
          f);
  else if (!w->sum_ok) {
    fputs("<p class=\"note\">The summary table does not match the committed samples, and "
          "the sweep's study cannot be rebuilt from its run row to compute one: ",
          f);
    rc_html_text(f, w->sum_why);
    fputs(". Counts and rates are shown; the statistics are not.</p>\n", f);
  }
  if (!w->sum_fresh && w->sum_cycle) return false;
  if (w->sum_weighted)
    fputs("<p class=\"note\">A stratified sweep: the mean, sd and quantiles weight each "
          "sample by its stratum's probability over the samples drawn in it (weighted "
          "quantiles, docs/batch.md); samples are counts.</p>\n",
          f);
  /* the tally's quantiles are approximate: marked as the terminal marks them */
  const char *q = w->tally ? "\xe2\x89\x88" : "";
  fprintf(f,
          "<table><tr><th>metric</th><th>unit</th><th>samples</th><th>mean</th><th>sd</th>"
          "<th>%sp50</th><th>%sp90</th><th>%sp95</th><th>%sp99</th><th>max</th><th>what</th>"
          "</tr>\n",
          q, q, q, q);
  return true;
}

/* the phase of a phase-time metric (rc_rep_phase_col), or -1 */
static int rc_rep_phase_of(const char *metric) {
  for (int p = 0; p < RC_REP_PHASES; p++)
    if (strcmp(rc_rep_phase_col[p], metric) == 0) return p;
  return -1;
}

/* which samples a phase time's statistics are over: all of them, a sample with
 * no time in the phase counting 0 (as railcal batch stores and sums them);
 * with every row stored, how many had time in it and their mean */
static void rc_rep_phase_note(FILE *f, const rc_rep_sweep *w, int p, const rc_rep_stat *m,
                              double sc, const char *unit) {
  if (m->n <= 0) return;
  fputs(" <span class=\"note\">", f);
  rc_html_printf(f, "Over all %ld samples, one with no time in this phase counting 0 %s.", m->n,
                 unit);
  long k = 0;
  double sum = 0.0;
  for (int o = 1; o < RC_OUTCOME_COUNT_; o++) {
    k += w->oc[o].reached[p];
    sum += w->oc[o].phase[p] * (double)w->oc[o].count;
  }
  /* the rows are every sample (not a --keep failures sweep): how many had time in it */
  if (!w->tally && w->rows == m->n) {
    char mean[32];
    rc_fmt_num(mean, sizeof mean, k > 0 ? sum / (double)k * sc : NAN);
    if (k == m->n)
      rc_html_printf(f, " Every one had time in it.");
    else if (k > 0)
      rc_html_printf(f, " %ld of them had time in it, their mean %s %s; the mean and quantiles "
                        "here mix in the other %ld zeros.", k, mean, unit, m->n - k);
    else
      rc_html_printf(f, " None had time in it.");
  }
  fputs("</span>", f);
}

static void rc_rep_html_stats(FILE *f, const rc_rep_sweep *w) {
  fputs("<h2 id=\"statistics\">Statistics of every metric</h2>\n", f);
  if (!rc_rep_stats_head(f, w)) return;
  for (int k = 0; k < RC_REP_N_METRICS; k++) {
    const rc_rep_stat *m = &w->metric[k];
    double sc;
    const char *u = rc_unit_shown(rc_rep_metric[k].unit, 0, &sc);
    fprintf(f, "<tr><td><code class=\"k\">%s</code></td><td>", rc_rep_metric[k].name);
    rc_html_text(f, u);
    fprintf(f, "</td><td class=\"n\">%ld</td>", m->n);
    double vals[7] = {m->mean, m->sd, m->p50, m->p90, m->p95, m->p99, m->max};
    /* four significant digits each; what is below 1e-9 of the row's largest
     * value is rounding noise (the sd of equal samples): 0 */
    double top = 0.0;
    for (int q = 0; q < 7; q++)
      if (isfinite(vals[q]) && fabs(vals[q]) > top) top = fabs(vals[q]);
    for (int q = 0; q < 7; q++) {
      char b[48];
      rc_fmt_sig(b, sizeof b, m->n ? vals[q] * sc : NAN, 1e-9 * top * sc);
      fprintf(f, "<td class=\"n\">%s</td>", b);
    }
    fputs("<td>", f);
    rc_html_text(f, rc_rep_metric[k].help);
    int p = rc_rep_phase_of(rc_rep_metric[k].name);
    if (p >= 0) rc_rep_phase_note(f, w, p, m, sc, u);
    fputs("</td></tr>\n", f);
  }
  fputs("</table>\n", f);
}

static void rc_rep_html_inputs(FILE *f, const rc_rep_sweep *w) {
  if (rc_rep_spreads(w) == 0) return;
  fputs(
      "<h2 id=\"inputs\">Spread inputs</h2>\n<p>The failure rate (every sample that did "
      "not engage) per bin of each input (the lowest and highest of the bins with at least 5 "
      "samples; the bins are the terminal summary's 10 equal bins unless <code "
      "class=\"k\">--input-bins</code> chose others), the p-value of the test that all its "
      "bins share one failure rate, and the same test for each failure outcome alone (below "
      "0.01, in red: the input matters for it), and the correlation of each input with "
      "t_engage over the engaged samples. The p-value is the chi-square distribution's when "
      "every bin expects at least 5 failures and 5 successes, else a Monte-Carlo permutation "
      "p-value of 9999 draws (standard error about 0.001 near 0.01); see docs/report.md.</p>\n",
      f);
  if (w->sum_weighted)
    fputs("<p class=\"note\">A stratified sweep: the bin rates and tests of this table "
          "count the samples as drawn, not weighted by the strata (with a Neyman allocation "
          "they follow the allocation); the terminal summary's input bins are weighted.</p>\n",
          f);
  if (rc_rep_spreads(w) < w->n_in)
    fputs("<p>A drive-cycle study: the conditions its cycle sets (gear pair, speeds, oil "
          "temperature, time, vehicle, event) are not spreads and are not listed here; the "
          "drive-cycle section below gives the failure rate per gear pair and per oil "
          "temperature.</p>\n",
          f);
  int fl[RC_OUTCOME_COUNT_], nf = rc_rep_failing(w, fl);
  fprintf(f,
          "<table><tr><th>input</th><th>distribution</th><th>unit</th><th>sampled range</th>"
          "<th>bins</th><th>lowest bin rate</th><th>highest bin rate</th><th>bins differ: "
          "p</th>");
  for (int q = 0; nf > 1 && q < nf; q++) {
    fputs("<th>", f);
    rc_html_printf(f, "%s alone: p", rc_outcome_names[fl[q]]);
    fputs("</th>", f);
  }
  fputs("<th>Spearman rho with t_engage</th></tr>\n", f);
  for (int j = 0; j < w->n_in; j++) {
    const rc_rep_input *in = &w->in[j];
    if (in->cycle) continue;
    char a[40], b[40], lo[48], hi[48];
    fprintf(f, "<tr><td><code class=\"k\">");
    rc_html_text(f, in->key);
    fputs("</code></td><td>", f);
    rc_html_text(f, in->dist);
    fputs("</td><td>", f);
    rc_html_text(f, in->shown);
    fputs("</td><td class=\"n\">", f);
    rc_html_printf(f, "%s – %s", rc_rep_num(in->min, in->scale, a, sizeof a),
                   rc_rep_num(in->max, in->scale, b, sizeof b));
    const rc_rep_bins *bins = j == w->z ? &w->zt : &in->bins;
    fprintf(f, "</td><td class=\"n\">%d</td>", bins->nb);
    if (in->bo_max_bin >= 0)
      fprintf(f, "<td class=\"n\">%s</td><td class=\"n\">%s</td>",
              rc_rep_pct(in->bo_min, lo, sizeof lo), rc_rep_pct(in->bo_max, hi, sizeof hi));
    else
      fputs("<td class=\"n\">–</td><td class=\"n\">–</td>", f);
    char pv[32];
    fprintf(f, "<td class=\"n\"%s>",
            in->chi2_p < RC_REP_ALPHA ? " style=\"font-weight:bold;color:#b31b1b\"" : "");
    rc_html_text(f, rc_rep_pvalue(in->chi2_p, false, pv, sizeof pv));
    fputs("</td>", f);
    for (int q = 0; nf > 1 && q < nf; q++) {
      double pq = rc_rep_chi2_counts(bins, bins->oc[fl[q]]);
      fprintf(f, "<td class=\"n\"%s>",
              pq < RC_REP_ALPHA ? " style=\"font-weight:bold;color:#b31b1b\"" : "");
      rc_html_text(f, rc_rep_pvalue(pq, false, pv, sizeof pv));
      fputs("</td>", f);
    }
    double r = in->has_rho ? in->rho : NAN;
    if (isfinite(r))
      fprintf(f, "<td class=\"n\">%+.3f <span class=\"bar%s\" style=\"width:%dpx\"></span></td>", r,
              r < 0 ? " neg" : "", (int)(fabs(r) * 80.0 + 0.5));
    else
      fputs("<td class=\"n\">–</td>", f);
    fputs("</tr>\n", f);
  }
  fputs("</table>\n", f);
}

static void rc_rep_html_worst(FILE *f, const rc_rep_sweep *w) {
  fputs(
      "<h2 id=\"worst\">Worst samples</h2>\n<p>Failures first, the first of every failure "
      "outcome before the second of any, then the longest t_engage. Each command reproduces its sample alone with <code "
      "style=\"display:inline\">railcal sim</code> (run it where the sweep was run: the "
      "parameter file is named as it was given; add <code class=\"k\">--trace "
      "t.csv</code> or <code class=\"k\">--plot DIR</code> to see it).</p>\n",
      f);
  if (w->n_worst == 0 && w->sum_cycle && w->failures > 0)
    fputs("<p>A drive-cycle study: its first failed events, each with the command that "
          "reproduces it, are listed in the drive-cycle section below.</p>\n",
          f);
  else if (w->n_worst == 0)
    fputs("<p>No samples.</p>\n", f);
}

static void rc_rep_html_worst_table(FILE *f, const rc_rep_sweep *w) {
  if (w->n_worst == 0) return;
  bool z = w->z >= 0, top = w->top >= 0 && w->top != w->z;
  int cols = 4 + z + top;
  fputs("<table><tr><th>#</th><th>sample</th><th>outcome</th><th>t_engage [ms]</th>", f);
  if (z) fprintf(f, "<th>z [%s]</th>", w->in[w->z].shown);
  if (top) {
    fputs("<th>", f);
    rc_html_printf(f, "%s [%s]", w->in[w->top].key, w->in[w->top].shown);
    fputs("</th>", f);
  }
  fputs("</tr>\n", f);
  for (int i = 0; i < w->n_worst; i++) {
    const rc_rep_worst *ws = &w->worst[i];
    fprintf(f, "<tr%s><td class=\"n\">%d</td><td class=\"n\">%lld</td><td>",
            strcmp(ws->outcome, "ENGAGED") ? " class=\"bad\"" : "", i + 1, ws->idx);
    rc_html_text(f, ws->outcome);
    fputs("</td>", f);
    rc_rep_cell(f, ws->t_engage * 1e3);
    if (z) rc_rep_cell(f, ws->input[w->z] * w->in[w->z].scale);
    if (top) rc_rep_cell(f, ws->input[w->top] * w->in[w->top].scale);
    fprintf(f, "</tr>\n<tr><td></td><td colspan=\"%d\"><code>", cols - 1);
    rc_html_text(f, ws->command ? ws->command : "(no command stored)");
    fputs("</code></td></tr>\n", f);
  }
  fputs("</table>\n", f);
}

static void rc_rep_prov_row(FILE *f, const char *k, const char *v) {
  fputs("<tr><th>", f);
  rc_html_text(f, k);
  fputs("</th><td style=\"white-space:pre-line\">", f);
  rc_html_text(f, v && v[0] ? v : "–");
  fputs("</td></tr>\n", f);
}

void rc_rep_html_run(FILE *f, const rc_rep_sweep *w) {
  const rc_run_info *r = &w->run;
  char b[256];
  fputs("<h2 id=\"provenance\">Run provenance</h2>\n<table>\n", f);
  rc_rep_prov_row(f, "results database", w->db);
  rc_rep_prov_row(f, "parameter file", r->param_file);
  rc_rep_prov_row(f, "overrides (--set)", r->overrides);
  rc_rep_prov_row(f, "seed", r->seed);
  rc_rep_prov_row(f, "sampling plan", r->plan);
  snprintf(b, sizeof b, "%" PRId64, r->n_samples);
  rc_rep_prov_row(f, "N of the sweep", b);
  snprintf(b, sizeof b, "%d of %d: samples [%" PRId64 ", %" PRId64 "), %ld committed", r->shard_k,
           r->shard_n, r->first, r->end, w->n);
  rc_rep_prov_row(f, "shard", b);
  rc_rep_prov_row(f, "status", r->status);
  rc_rep_prov_row(f, "started (UTC)", r->start_time);
  rc_rep_prov_row(f, "finished (UTC)", r->end_time);
  rc_rep_prov_row(f, "railcal version", r->version);
  rc_rep_prov_row(f, "build flags", r->build_flags);
  fputs("</table>\n", f);
  if (r->param_text && r->param_text[0]) {
    fputs("<details><summary>the parameter file as it was</summary><pre>", f);
    rc_html_text(f, r->param_text);
    fputs("</pre></details>\n", f);
  }
  if (r->params_dump && r->params_dump[0]) {
    fputs(
        "<details><summary>the effective parameters (railcal params dump: a parameter "
        "file that reproduces the nominal run)</summary><pre>",
        f);
    rc_html_text(f, r->params_dump);
    fputs("</pre></details>\n", f);
  }
}

void rc_rep_html_sweep(FILE *f, const rc_rep_ctx *c, const rc_rep_sweep *w) {
  char cap[600], r[48];
  rc_report_format_rate(w->frate, r, sizeof r);
  rc_rep_blocking_note(f, w);
  fputs("<h2 id=\"plots\">Plots</h2>\n<div class=\"figs\">\n", f);
  snprintf(cap, sizeof cap,
           "Failure rate (every sample that did not engage) over the spline alignment z "
           "(points per bin, band: 95 %% Wilson interval, dashed: the overall %s; one line "
           "per failure outcome when there are several).",
           r);
  rc_rep_figure(f, c, "blockout_vs_z", cap, false);
  rc_rep_figure(f, c, "t_engage_hist",
                w->engaged == w->n ? "How long the engagement takes: t_engage of every sample "
                                     "(all engaged), with its mean and p95."
                : w->engaged ? "How long the engagement takes: t_engage of the engaged samples "
                               "with its mean and p95; the samples that did not engage as one "
                               "stacked bar at the right."
                             : "No sample engaged: the bar counts the outcomes instead.",
                false);
  rc_rep_figure(f, c, "phase_times",
                "Where the time goes: mean time per phase for each outcome (phases that a "
                "sample never reached count as zero).",
                false);
  if (w->top >= 0) {
    snprintf(cap, sizeof cap,
             "t_engage against %s, the input with the strongest rank correlation, with the "
             "mean per bin.",
             w->in[w->top].key);
    rc_rep_figure(f, c, "t_engage_vs_input", cap, false);
  }
  rc_rep_figure(f, c, "blockout_by_input",
                "Failure rate against each spread input (one line per failure outcome when "
                "there are several): a trend says the spread matters, a flat line inside the "
                "band says it does not.",
                true);
  fputs("</div>\n", f);
  rc_rep_html_outcomes(f, w);
  rc_rep_html_stats(f, w);
  rc_rep_html_inputs(f, w);
  rc_rep_html_worst(f, w);
  rc_rep_html_worst_table(f, w);
}

/* the default title: the parameter file's name */
void rc_rep_title(char *buf, size_t size, const rc_report_opts *o, const rc_rep_sweep *w,
                         const rc_rep_tune *t, const char *db) {
  if (o->title && o->title[0]) {
    snprintf(buf, size, "%s", o->title);
    return;
  }
  const char *pf = w && w->run.param_file ? w->run.param_file : NULL;
  const char *tf = t ? rc_rep_tune_param_file(t) : NULL;
  if (pf) {
    const char *slash = strrchr(pf, '/');
    snprintf(buf, size, "Preselection report: %s", slash ? slash + 1 : pf);
  } else if (tf && tf[0]) {
    const char *slash = strrchr(tf, '/');
    snprintf(buf, size, "Tuning report: %s", slash ? slash + 1 : tf);
  } else {
    const char *slash = strrchr(db, '/');
    snprintf(buf, size, "railcal report: %s", slash ? slash + 1 : db);
  }
}

/* the title, the line under it with the links to the sections, and the note of
 * a sweep that is not done (w: the sweep, NULL without one) */
void rc_rep_page_head(FILE *f, const char *title, const char *db, const rc_rep_sweep *w,
                      bool sobol, bool tune, const char *exe) {
  char now[32];
  time_t t = time(NULL);
  struct tm tm;
  gmtime_r(&t, &tm);
  strftime(now, sizeof now, "%Y-%m-%d %H:%M UTC", &tm);
  rc_html_begin(f, title);
  fputs("<h1>", f);
  rc_html_text(f, title);
  fputs("</h1>\n<p class=\"sub\">", f);
  rc_html_printf(f, "%s · report made %s by railcal", db, now);
  if (w && w->run.version) rc_html_printf(f, " · sweep by railcal %s", w->run.version);
  if (w && w->n > 0)
    fputs(
        " · <a href=\"#plots\">plots</a> · <a href=\"#outcomes\">outcomes</a> · <a "
        "href=\"#statistics\">statistics</a> · <a href=\"#inputs\">inputs</a> · <a "
        "href=\"#worst\">worst samples</a>",
        f);
  if (w && w->n > 0 && sobol) fputs(" · <a href=\"#sobol\">Sobol indices</a>", f);
  if (tune) fputs(" · <a href=\"#tuning\">tuning</a>", f);
  if (w) fputs(" · <a href=\"#provenance\">provenance</a>", f);
  fputs("</p>\n", f);
  if (w && w->run.status && strcmp(w->run.status, "done") != 0) {
    fputs("<p class=\"note\">", f);
    bool running = strcmp(w->run.status, "running") == 0;
    if (!w->prefix)
      /* a --partial merge with a hole: resume cannot fill it, the missing shards can */
      rc_html_printf(f, "The sweep is %s: %ld of its %" PRId64 " samples are reported here, "
                        "not a prefix of its range (a --partial merge with shards missing): "
                        "run the missing shards, then merge every shard's own database "
                        "again (`%s merge ... --out NEW.db`).",
                     w->run.status, w->n, w->run.end - w->run.first, exe);
    else
      rc_html_printf(
          f, "The sweep is %s: %ld of its %" PRId64 " samples are committed and reported here%s%s",
          running ? "still running (or was killed)" : w->run.status, w->n,
          w->run.end - w->run.first,
          running ? "; report again when it is done, or continue a killed one with `"
                  : " (continue it with `",
          exe);
    if (w->prefix)
      rc_html_printf(f, "%s", running ? " batch ... --resume`." : " batch ... --resume`).");
    fputs("</p>\n", f);
  }
}

/* the footer and the end of the page */
void rc_rep_page_foot(FILE *f, bool rates) {
  fputs(
      "<footer><p>Every plot is NAME.png and NAME.svg with its data NAME.dat and its gnuplot "
      "script NAME.gp beside this page: edit the script and run <code "
      "style=\"display:inline\">gnuplot NAME.gp</code> in this directory to restyle it. ",
      f);
  fputs(rates ? "Rate intervals are 95 % Wilson score intervals.</p></footer>\n"
              : "The estimate's 95 % interval is the subset simulation's own (its section "
                "says how it is made).</p></footer>\n",
        f);
  rc_html_end(f);
}

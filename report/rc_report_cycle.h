/* rc_report_cycle.h - the drive-cycle section of the report: a `railcal cycle
 * --vehicles N` database (batch/rc_cycle_study.h) as its headline figures, three
 * plots (each NAME.png/.svg/.dat/.gp, report/rc_plot.h) and the tables of the
 * text output:
 *   cycle_trace  speed over time, the gear, every preselection marked, the
 *                failed ones red with their count over the fleet, the oil
 *                temperature on a second axis
 *   cycle_pairs  the failure rate per gear pair with its 95 % Wilson interval
 *   cycle_work   per target gear the friction work per cycle, mean (95 %
 *                interval) and p99 over the vehicles
 * The numbers are the ones the study stored in its summary table (the same as
 * its text and JSON output); the speed trace is read again from the cycle file
 * the run recorded (when it is gone, the section says so and leaves out the
 * first plot). */
#ifndef RC_REPORT_CYCLE_H
#define RC_REPORT_CYCLE_H

#include <stdbool.h>
#include <stdio.h>

#include "core/rc_status.h"
#include "report/rc_plot.h"
#include "results/rc_store.h"

/* the plot area the failed events' labels of cycle_trace go into: time and speed
 * ranges, its size in pixels, the labels' font size */
typedef struct rc_cycle_label_frame {
  double t0, t1;          /* the time axis [s] */
  double v_top;           /* the speed axis from 0 [km/h] */
  double w_px, h_px;      /* the plot area [px] */
  double font_px;         /* the labels' font [px] */
} rc_cycle_label_frame;

/* a label's box: RC_CYCLE_LABEL_EM x font per character wide, RC_CYCLE_LABEL_LINE
 * x font high, centred on its point's time, at h above its speed */
#define RC_CYCLE_LABEL_EM 0.7
#define RC_CYCLE_LABEL_LINE 1.5

/* place the labels text[i] of the failed events at t[i] [s] above v[i] [km/h] (the
 * highest speed under the label), in time order: each at the lowest height (in
 * steps of a label's height) where its box meets no label placed before, inside
 * the plot area (one at its edge moves in); h[i] the label's centre [km/h], NAN
 * for a label with no free place (the point is drawn, its label left out).
 * Returns how many are placed, -1 when out of memory. */
int rc_cycle_label_place(const double *t, const double *v, const char *const *text, int n,
                         const rc_cycle_label_frame *fr, double *h);

/* the database is a drive-cycle study's (its first input is cycle.vehicle) */
bool rc_report_is_cycle(rc_store *s);

/* the section (<section id="cycle">) of the cycle study in s on html, its plots
 * into dir (gnuplot: the executable), their names appended to plots (may be
 * NULL); the images are referenced by file name, so the page goes into dir */
rc_status rc_report_cycle(FILE *html, const char *dir, const char *gnuplot, rc_store *s,
                          rc_plot_list *plots, rc_diag *diag);

#endif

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

/* the database is a drive-cycle study's (its first input is cycle.vehicle) */
bool rc_report_is_cycle(rc_store *s);

/* the section (<section id="cycle">) of the cycle study in s on html, its plots
 * into dir (gnuplot: the executable), their names appended to plots (may be
 * NULL); the images are referenced by file name, so the page goes into dir */
rc_status rc_report_cycle(FILE *html, const char *dir, const char *gnuplot, rc_store *s,
                          rc_plot_list *plots, rc_diag *diag);

#endif

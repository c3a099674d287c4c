/* rc_report_rare.h - the rare-event section of the report: a subset simulation's
 * database (railcal rare, results/rc_rare_store.h) as the estimate with its
 * interval, the table of levels and three plots, each written by gnuplot as
 * NAME.png/.svg/.dat/.gp (report/rc_plot.h):
 *   rare_threshold  the threshold of each level, per run, down to g = 0
 *   rare_g_hist     the histogram of g per level of run 0
 *   rare_failures   per input: the states of every level (grey) and the
 *                   failures (g <= 0, red) against g
 * One entry function, for report/rc_report.c to call. */
#ifndef RC_REPORT_RARE_H
#define RC_REPORT_RARE_H

#include <stdio.h>

#include "core/rc_status.h"
#include "report/rc_plot.h"

/* the section (<section id="rare">) of the rare database rare_db on html, its
 * plots into dir (gnuplot: the executable, rc_gnuplot_find), their names
 * appended to plots (may be NULL). The images are referenced by file name, so
 * the page goes into dir too */
rc_status rc_report_rare(FILE *html, const char *dir, const char *gnuplot, const char *rare_db,
                         rc_plot_list *plots, rc_diag *diag);

#endif

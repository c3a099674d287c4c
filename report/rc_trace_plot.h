/* rc_trace_plot.h - the trace plots of single engagements (thesis Figures
 * 53-69) from `railcal sim --trace` CSV files, drawn with gnuplot
 * (report/rc_plot.h). */
#ifndef RC_TRACE_PLOT_H
#define RC_TRACE_PLOT_H

#include "core/rc_status.h"
#include "params/rc_params.h"
#include "report/rc_plot.h"

/* plots of `railcal sim --trace` CSV files (header t,phase,ctrl,I,p,F,x,v,w_sl,
 * w_tg,T_cone,T_cd,N, SI units) into dir: trace_force, trace_position (phase
 * boundaries marked), trace_speed (sleeve and gear) and trace_overview (the three
 * stacked); several files are overlaid in each figure. labels (NULL, or one per
 * file, NULL entries allowed) name the traces in the legends, default the file
 * name; title NULL gives one from the file names. Errors: RC_ERR_IO for a file
 * that cannot be read, RC_ERR_VALUE (file:line) for one that is not a trace,
 * RC_ERR_INTERNAL for gnuplot as in rc_report_write. */
#define RC_TRACE_MAX_FILES 8
rc_status rc_trace_plot(const char *const *csv, int n, const char *const *labels, const char *title,
                        const char *dir, rc_plot_list *made, rc_diag *diag);

#endif

/* rc_report_page.h - what the sections of the report page share: where the
 * plots go, figures, number cells (report/rc_report.c, the sweep and the page;
 * report/rc_report_tune.c, the tuning run). Not a public interface. */
#ifndef RC_REPORT_PAGE_H
#define RC_REPORT_PAGE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

#include "report/rc_report.h"
#include "results/rc_store.h"

/* where the plots of one report go */
typedef struct rc_rep_ctx {
  rc_store *store;
  const char *dir;
  const char *gnuplot;
  rc_plot_list *plots;
  rc_diag *diag;
  const char *exe; /* the program in printed commands, as invoked ("build/railcal") */
} rc_rep_ctx;

/* record a finished plot's name */
void rc_rep_add_plot(rc_rep_ctx *c, const char *name);

/* finish plot p (gnuplot run, files checked) and list it as name on success */
rc_status rc_rep_plot_end(rc_rep_ctx *c, rc_plot *p, const char *name);

/* the plot was made by this report */
bool rc_rep_has_plot(const rc_rep_ctx *c, const char *name);

/* a <figure> with the plot's PNG, a caption (escaped) and links to its SVG,
 * data and script; nothing when the plot was not made. The PNG is embedded as
 * a data URI (data-file names the file beside the page) when c->dir holds it,
 * else referenced by name */
void rc_rep_figure(FILE *f, const rc_rep_ctx *c, const char *name, const char *caption, bool wide);

/* a number with four significant digits and its unit into an HTML table cell */
void rc_rep_cell(FILE *f, double v);

/* the shortest of %.15g, %.16g, %.17g that reads back as v exactly */
void rc_rep_exact(char *buf, size_t size, double v);

#endif

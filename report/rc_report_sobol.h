/* rc_report_sobol.h - the Sobol section of the report: the sobol_indices table
 * that a saltelli sweep writes (batch/rc_sobol_study.h), a bar chart of S_i and
 * ST_i with their 95 % intervals per metric (inputs sorted by ST_i, named with
 * their spreads) and a table; the design's warning (N below 256 or not a power
 * of two) and the rates of its 2N base rows, which the page's rate cards show
 * (the rows of E_i are no independent samples). rc_report_write calls it. */
#ifndef RC_REPORT_SOBOL_H
#define RC_REPORT_SOBOL_H

#include <stdio.h>

#include "report/rc_report_data.h"
#include "report/rc_report_page.h"
#include "results/rc_store.h"

typedef struct rc_rep_sobol rc_rep_sobol;

/* read the sobol_indices table (NULL *out when the database has none) */
rc_status rc_rep_sobol_load(rc_store *s, rc_rep_sobol **out, rc_diag *diag);
void rc_rep_sobol_free(rc_rep_sobol *t);

/* the rates of the design's base rows (A and B) into a copy of w's rate
 * figures, owned by t, that w->rates points to (w unchanged but for rates and
 * rate_of when the run is no saltelli design) */
rc_status rc_rep_sobol_rates(rc_store *s, rc_rep_sobol *t, rc_rep_sweep *w, rc_diag *diag);

/* the plot sobol_indices */
rc_status rc_rep_sobol_plots(rc_rep_ctx *c, const rc_rep_sobol *t);

/* the section of the page (id "sobol") */
void rc_rep_sobol_html(FILE *f, const rc_rep_ctx *c, const rc_rep_sobol *t);

#endif

/* rc_report_sobol.h - the Sobol section of the report: the sobol_indices table
 * that a saltelli sweep writes (batch/rc_sobol_study.h), a bar chart of S_i and
 * ST_i with their 95 % intervals per metric (inputs sorted by ST_i, named with
 * their spreads) and a table. rc_report_write calls it. */
#ifndef RC_REPORT_SOBOL_H
#define RC_REPORT_SOBOL_H

#include <stdio.h>

#include "report/rc_report_page.h"
#include "results/rc_store.h"

typedef struct rc_rep_sobol rc_rep_sobol;

/* read the sobol_indices table (NULL *out when the database has none) */
rc_status rc_rep_sobol_load(rc_store *s, rc_rep_sobol **out, rc_diag *diag);
void rc_rep_sobol_free(rc_rep_sobol *t);

/* the plot sobol_indices */
rc_status rc_rep_sobol_plots(rc_rep_ctx *c, const rc_rep_sobol *t);

/* the section of the page (id "sobol") */
void rc_rep_sobol_html(FILE *f, const rc_rep_ctx *c, const rc_rep_sobol *t);

#endif

/* rc_report_tune.h - the tuning-run section of the report: the tune_* tables
 * that `railcal tune --db` writes (results/rc_tune_store.h), its plots, cards
 * and part of the page. rc_report_write calls it; it knows nothing of the sweep. */
#ifndef RC_REPORT_TUNE_H
#define RC_REPORT_TUNE_H

#include <stdio.h>

#include "report/rc_report_page.h"
#include "results/rc_store.h"

/* the tuning run of a database */
typedef struct rc_rep_tune rc_rep_tune;

/* read the tune_* tables (NULL *out when the database holds no tuning run) */
rc_status rc_rep_tune_load(rc_store *s, rc_rep_tune **out, rc_diag *diag);
void rc_rep_tune_free(rc_rep_tune *t);

/* the tuning run's parameter file (NULL when unknown) */
const char *rc_rep_tune_param_file(const rc_rep_tune *t);

/* its plots: tune_convergence, tune_before_after, tune_gains */
rc_status rc_rep_tune_plots(rc_rep_ctx *c, const rc_rep_tune *t);

/* its headline cards, and its section of the page */
void rc_rep_tune_cards(FILE *f, const rc_rep_tune *t);
void rc_rep_tune_html(FILE *f, const rc_rep_ctx *c, const rc_rep_tune *t);

#endif

/* rc_tune_print.h - a tune's result as the user reads it (docs/tune.md): the
 * banner once the sample sets are built, the text report and the one JSON object
 * of `railcal tune [--json]`. Under MPI rank 0 prints; the rank count shows in
 * the banner, the report's first line and the JSON's "ranks". */
#ifndef RC_TUNE_PRINT_H
#define RC_TUNE_PRINT_H

#include <stdio.h>

#include "optimize/rc_tune_front.h"
#include "optimize/rc_tune_run.h"

/* the banner "railcal tune FILE: N tunables, ALGORITHM, ..." on out (a FILE *):
 * an rc_tune_start_fn with the stream as its user pointer */
void rc_tune_print_banner(void *out, const rc_tune_job *job);

/* the report of a successful run r of job: the gains, where each ended, the
 * figures before and after on both sample sets (and per operating point), the
 * constraints, the front (f: its points, NULL when none ran) and the files written */
void rc_tune_print_text(FILE *out, const rc_tune_job *job, const rc_tune_outcome *r,
                        const rc_tune_front *f);

/* the same as one JSON object and a newline (docs/tune.md, "Outputs") */
void rc_tune_print_json(FILE *out, const rc_tune_job *job, const rc_tune_outcome *r,
                        const rc_tune_front *f);

#endif

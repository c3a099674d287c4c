/* rc_tune_front.h - the trade-off front of a tune (docs/tune.md, "The
 * trade-off front"): which constraint it runs along (--front or the section's front:),
 * how many calibrations, their bounds, the files of each point, and whether the
 * constraint binds at the first calibration. Running the front is
 * rc_tune_job_front (optimize/rc_tune_run.h); printing it is rc_tune_print.h.
 *
 *   bound_i   b + (end - b) i / k for i = 0 .. k - 1, b the bound as given;
 *   end       the start gains' value of the constraint on the sample set when
 *             that is below b (above, for a lower bound), else b / 2 (b + |b| / 2)
 *   files     the overlay and the DCM file with _front<i> (i = 1 .. k) before
 *             the extension: tuned.yaml -> tuned_front1.yaml */
#ifndef RC_TUNE_FRONT_H
#define RC_TUNE_FRONT_H

#include <stdbool.h>
#include <stddef.h>

#include "optimize/rc_tune.h"
#include "optimize/rc_tune_out.h"
#include "params/rc_tune_spec.h"

/* most points of a trade-off front */
#define RC_TUNE_FRONT_MAX 32

/* one calibration of the front */
typedef struct rc_tune_front_point {
  double bound;                 /* the front constraint's bound (SI) */
  double x[RC_TUNE_MAX];        /* the tuned gains */
  int evaluations;
  rc_tune_figures in, val;      /* on the sample set and the validation set */
  char overlay[1100], dcm[1100];
} rc_tune_front_point;

/* the front of one run: chosen by rc_tune_front_resolve, judged by
 * rc_tune_front_judge, its points filled by rc_tune_job_front */
typedef struct rc_tune_front {
  const char *name;             /* "METRIC:STAT" of its constraint (NULL: no front) */
  char src[700];                /* where it was given: "--front" or "FILE:LINE: tune.front" */
  int con;                      /* its constraint, an index into spec->con */
  int k;                        /* calibrations on the front (2 .. RC_TUNE_FRONT_MAX) */
  char warning[1100];           /* "" or why the front is flat (the constraint does not bind) */
  rc_tune_front_point pts[RC_TUNE_FRONT_MAX];
} rc_tune_front;

/* the front of a run of file's spec (resolved): opt, the METRIC:STAT of
 * --front, or else the section's front: (none: f->name NULL, RC_OK); opt_k the
 * --front-size (0: not given, the section's front_size). Its constraint must be
 * one of the section's with a bound other than 0, else RC_ERR_VALUE naming
 * where it was given and the constraints there are */
rc_status rc_tune_front_resolve(const rc_tune_spec *spec, const char *file, const char *opt,
                                int opt_k, rc_tune_front *f, rc_diag *diag);

/* bound i of the front (i = 0 .. f->k - 1) after the first calibration (first:
 * its summary, the start gains in in_before) */
double rc_tune_front_bound(const rc_tune_spec *spec, const rc_tune_summary *first,
                           const rc_tune_front *f, int i);

/* whether the front's constraint binds at its first calibration: the tuned
 * gains' value on the sample set reaches the front's second bound, so that
 * tightening the bound one step moves the calibration. When it does not, the
 * constraint is inactive and the first points of the front are the same
 * calibration (a flat front): f->warning says so, and false */
bool rc_tune_front_judge(const rc_tune_spec *spec, const rc_tune_summary *first,
                         rc_tune_front *f);

/* the file of front point i (1-based) for path: "_front<i>" before its extension */
void rc_tune_front_path(const char *path, int i, char *buf, size_t size);

#endif

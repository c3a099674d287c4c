/* rc_tune_out.h - what `railcal tune` writes besides its database: the tuned
 * overlay (a parameter file), the ASAM DCM 2.0 file for calibration tools, and
 * the convergence history as CSV.
 *
 * The overlay is `base: <the tuned file>` (relative to the overlay's directory,
 * absolute when they share nothing but the root) followed by the tuned controller values in
 * the SPEC Appendix A layout, each in its documented unit with %.17g and a
 * comment with its unit, bounds and start; the header comments give the
 * algorithm, the evaluations and the before/after figures. `railcal sim`,
 * `batch` and `tune` load it like any parameter file, and the values read back
 * are the tuned doubles bit for bit.
 *
 * The DCM file: `KONSERVIERUNG_FORMAT 2.0`, comment lines (`*`), then one block
 * per tuned value:
 *   FESTWERT controller_presync_Kp
 *     LANGNAME "controller.presync.Kp"
 *     EINHEIT_W "A/m"
 *     WERT 123.45678901234567
 *   END
 * the name is the key with dots as underscores, the value %.17g in the key's
 * documented unit (SI for every tunable). */
#ifndef RC_TUNE_OUT_H
#define RC_TUNE_OUT_H

#include <stdbool.h>
#include <stdio.h>

#include "optimize/rc_optim.h"
#include "optimize/rc_tune.h"
#include "params/rc_tune_spec.h"

/* what a tuning run found, for the headers of its outputs */
typedef struct rc_tune_summary {
  const char *param_file;       /* the tuned file as given */
  const char *algorithm;        /* normalized ("CRS2_LM+BOBYQA") */
  const char *status;           /* done | interrupted */
  const char *reason;           /* how the optimizer stopped */
  int evaluations;
  double wall;                  /* s, the optimization */
  const double *start;          /* spec->n values */
  const double *tuned;
  rc_tune_figures in_before, in_after;    /* on the fixed sample set */
  rc_tune_figures val_before, val_after;  /* on the validation set */
} rc_tune_summary;

/* the display unit of a constraint's metric (as `railcal sim` prints it: ms,
 * mm/s) and the factor from SI to it */
const char *rc_tune_con_unit(const rc_tune_constraint *c, double *scale);
/* "v_ring p99 <= 500 mm/s": the bound in the metric's display unit, whatever
 * unit the file gave it in; a rate metric's one statistic is not said twice
 * ("blockout_rate <= 0", not "blockout_rate rate <= 0") */
void rc_tune_con_label(const rc_tune_constraint *c, char *buf, size_t size);
/* a "NOT VALIDATED: ..." line (after prefix and a space) for each constraint the
 * tuned gains meet on the sample set and break on the validation set; how many */
int rc_tune_print_not_validated(FILE *f, const char *prefix, const rc_tune_spec *spec,
                                const rc_tune_summary *s);

/* the blocking-assumption warning of the tuned gains' validation (s->val_after:
 * batch/rc_blocking.h's line, no line break) into buf, NULL when there is none
 * (enforce_blocking false, or every validated sample has blocking_safety >= 1) */
const char *rc_tune_blocking_warning(const rc_tune_summary *s, char *buf, size_t size);

/* the same as the JSON object of batch's "warnings" ({"kind": "blocking_assumption",
 * ...}) on f; false (nothing written) when there is none */
bool rc_tune_blocking_json(const rc_tune_summary *s, FILE *f);

/* the DCM name of a key: "controller.presync.Kp" -> "controller_presync_Kp" */
void rc_tune_dcm_name(const char *path, char *buf, size_t size);
/* the directory part of path ("." when there is none, "/" for the root) */
void rc_tune_dirname(const char *path, char *buf, size_t size);

/* the path of target relative to the directory dir ("../scenarios/x.yaml"),
 * both resolved with realpath; the absolute path of target when dir does not
 * resolve or the two share nothing but the root (/tmp/x and /work/y); false
 * when target does not resolve */
bool rc_tune_relative_path(const char *dir, const char *target, char *buf, size_t size);

/* write the overlay for spec's tunables at the summary's tuned values; base is
 * the tuned file (sum->param_file) as seen from the overlay's directory. With
 * overwrite false an existing path is refused (RC_ERR_IO); an existing SQLite
 * database always (as by the DCM and history writers below) */
rc_status rc_tune_write_overlay(const char *path, const rc_tune_spec *spec,
                                const rc_tune_summary *sum, bool overwrite, rc_diag *diag);

/* write the DCM file of the tuned values */
rc_status rc_tune_write_dcm(const char *path, const rc_tune_spec *spec,
                            const rc_tune_summary *sum, bool overwrite, rc_diag *diag);

/* the temporaries path.tmp<pid> a killed tune left beside path (the overlay,
 * DCM and history writers call it before they open their own): each regular
 * file so named whose pid is not a live process (kill(pid, 0) fails with ESRCH)
 * is removed; a live one's, one we may not signal (EPERM), our own and any other
 * name are kept. How many went */
int rc_tune_remove_stale_tmp(const char *path);

/* the convergence history as CSV: eval,stage,objective,mean_t_engage,
 * p95_t_engage,blockout_rate, then one column per tunable named by its key;
 * numbers %.17g, NaN as an empty field; one row per evaluation, flushed as it
 * comes to a temporary file beside path (path.tmpPID), which rc_tune_csv_close
 * moves to path. A write that fails (a full disk) is RC_ERR_WRITE naming path
 * ("disk full while writing the history ...") */
typedef struct rc_tune_csv rc_tune_csv;
rc_status rc_tune_csv_open(const char *path, const rc_tune_spec *spec, bool overwrite,
                           rc_tune_csv **out, rc_diag *diag);
rc_status rc_tune_csv_row(rc_tune_csv *c, const rc_optim_point *p, const char *stage,
                          rc_diag *diag);
/* close and move it to path (an existing path refused unless overwrite, a
 * database always); RC_ERR_WRITE when a write failed, and then nothing is left */
rc_status rc_tune_csv_close(rc_tune_csv *c, rc_diag *diag);
/* close and remove the temporary file: a tune that did not finish its outputs */
void rc_tune_csv_discard(rc_tune_csv *c);

#endif

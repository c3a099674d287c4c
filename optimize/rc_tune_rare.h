/* rc_tune_rare.h - validation.rare: after a tune, the subset-simulation estimate
 * (batch/rc_rare_study.h, the estimator of `railcal rare`) of the failure
 * probability of the tuned file with the tuned gains, next to the validation sweep.
 *
 * The estimate runs on the tuned file's own parameters with the tuned gains put
 * in (what the overlay --out loads: `railcal rare OVERLAY` with the same options
 * gives it bit for bit) and over the file's spread: section, whatever the
 * operating points; N per level, p0, the proposal, the maximum levels, the target
 * CoV, the seed and the failure set are the section's validation.rare keys. The
 * levels and states go into the rare_ tables of the tune's database (--db; without
 * one, into OVERLAY-stem_rare.db), its figures into tune_rare; a stop ends it after
 * the level in flight, and `railcal rare OVERLAY <the same options> --resume --out
 * DB` (resume_command) continues it in that database without optimizing again. */
#ifndef RC_TUNE_RARE_H
#define RC_TUNE_RARE_H

#include <signal.h>
#include <stdbool.h>
#include <stdio.h>

#include "batch/rc_rare_study.h"
#include "params/rc_tune_spec.h"
#include "results/rc_tune_store.h"

/* what the estimate needs besides the spec */
typedef struct rc_tune_rare_in {
  const rc_param_set *set;       /* the tuned file's nominal parameters (start gains) */
  const rc_spread_set *spread;   /* its spreads */
  const double *tuned;           /* the tuned gains (spec->n) */
  const char *overlay;           /* the tuned overlay file: what the commands name */
  const char *db;                /* the database for the rare_ tables */
  bool resume;                   /* continue the estimate in db */
  int threads;
  const char *exe, *version;     /* the program name of the commands; railcal's version */
  volatile sig_atomic_t *stop;
  FILE *progress;
} rc_tune_rare_in;

/* the estimate after a tune */
typedef struct rc_tune_rare {
  rc_param_set *set;             /* the tuned parameter set (owned) */
  rc_rare_config cfg;            /* as run */
  rc_rare_study study;           /* the levels and the estimate (study.ss NULL: none) */
  char db[4096];                 /* where its levels are */
  char command[8192];            /* `railcal rare OVERLAY ...` that reproduces it */
  char resume_command[8192];     /* the same with --resume --out DB: continues it in db */
} rc_tune_rare;

/* the database of the estimate: db when given, else the overlay's stem + "_rare.db" */
void rc_tune_rare_db_path(const char *db, const char *overlay, char *buf, size_t size);

/* run (or resume) the estimate into out (free with rc_tune_rare_free, also on
 * failure); out->study.complete false when a stop ended it */
rc_status rc_tune_rare_run(const rc_tune_spec *spec, const rc_tune_rare_in *in, rc_tune_rare *out,
                           rc_diag *diag);
void rc_tune_rare_free(rc_tune_rare *r);

/* its row of tune_rare */
void rc_tune_rare_row(const rc_tune_rare *r, rc_tune_store_rare_row *row);

#endif

/* rc_rare_study.h - subset simulation of railcal's model (railcal rare, SPEC 8.2):
 * the estimator of batch/rc_subset.h with g = the failure margin of a run.
 *
 * State component j is spread input j (scenario.z first, then file order) in
 * standard normal space: its value is rc_spread_quantile(input, Phi(x_j)), so
 * every distribution (uniform, normal, truncated normal, lognormal, truncated to
 * the key's range) maps through its own CDF; z is periodic (its proposal wraps
 * around the pitch). Evaluation k of the estimate is a job of rc_batch_eval
 * (the lane engine on all threads) with the sensor-noise stream (seed, its
 * evaluation id): a rejected candidate keeps its chain's state with that
 * state's noise, which is a Metropolis step in (spread inputs, noise) with
 * the noise proposed from its own distribution (always accepted), so noise does
 * not bias the estimate either. g is the run's margin (SPEC 8.1) with the
 * study's failure set (another failure counts as a success with g = 1); a set
 * that fails the parameter checks is not simulated (g NaN: never a seed).
 *
 * Levels are committed to the database (results/rc_rare_store.h) as they end;
 * --resume continues after the last committed level to the same estimate. */
#ifndef RC_RARE_STUDY_H
#define RC_RARE_STUDY_H

#include <signal.h>
#include <stdbool.h>
#include <stdio.h>

#include "batch/rc_blocking.h"
#include "batch/rc_subset.h"
#include "core/rc_lanes.h"
#include "params/rc_spread.h"
#include "results/rc_rare_store.h"

/* the failures a study lists, each with its reproduce command */
#define RC_RARE_SHOWN 5

typedef struct rc_rare_config {
  const rc_param_set *set;     /* nominal parameters */
  const rc_spread_set *spread; /* the inputs (1 .. RC_SUBSET_MAX_DIMS) */
  rc_subset_opts opts;         /* d and periodic are set from the spread */
  unsigned failure_set;        /* the margin's failure outcomes (0: every one) */
  int threads;
  rc_engine engine;
  const char *out_path;        /* the database (required) */
  bool resume;
  bool add_tables;             /* not resume: out_path may exist (a tune's database): the
                                  rare tables are added to it (rc_rare_store_add) */
  const char *param_file;      /* as given: the reproduce commands name it */
  const char *const *sets;     /* the --set overrides */
  int n_sets;
  const char *exe;             /* the program name the commands start with */
  const char *version;
  const char *build_flags;     /* the build's compiler flags (provenance; NULL: none) */
  volatile sig_atomic_t *stop; /* set: stop after the level in flight */
  FILE *progress;              /* a line per level (NULL: none) */
} rc_rare_config;

/* a failure state of a run's last level */
typedef struct rc_rare_failure {
  int run, level;
  uint64_t eval_id;
  double g;
  int outcome;
  char command[4096];          /* `railcal sim ...` that reproduces it */
} rc_rare_failure;

typedef struct rc_rare_study {
  rc_subset *ss;               /* the levels */
  rc_subset_result r;
  bool complete;               /* the estimate is complete (else interrupted) */
  int levels_resumed;          /* levels read back from the database */
  int levels_committed;        /* levels in the database at the end (resumed ones too);
                                  fewer than ss->n_levels when a level's commit failed */
  int n_fail;
  rc_rare_failure fail[RC_RARE_SHOWN];
  double wall;                 /* seconds of this call */
  char failures[128];          /* the failure set's names ("" for all) */
  rc_blocking_range blocking;  /* blocking_safety over every run of the levels (resumed
                                  ones from the database's meta blocking_n, _min, _max) */
  bool enforce_blocking;       /* synchronizer.enforce_blocking of the nominal set */
} rc_rare_study;

/* the study's fingerprint (16 hex digits: the effective parameters, the inputs,
 * the options and overrides): every rank of `mpirun -n P railcal rare` compares
 * it (batch/rc_mpi.h rc_mpi_agree) */
void rc_rare_study_fingerprint(const rc_rare_config *cfg, char out[17]);

/* run (or resume) the estimate; under MPI every rank calls it with the same
 * study: each level's model runs are split over the ranks (rc_mpi_eval), every
 * rank holds the same levels, rank 0 alone opens and writes the database, so
 * the estimate and the database are those of one process; out is filled (free with rc_rare_study_free)
 * also when it was interrupted (out->complete false) */
rc_status rc_rare_run(const rc_rare_config *cfg, rc_rare_study *out, rc_diag *diag);
void rc_rare_study_free(rc_rare_study *s);

/* the readable result: the levels, p-hat, CoV, interval, runs, the blocking
 * warning (batch/rc_blocking.h) when it applies, the failures */
void rc_rare_print(const rc_rare_study *s, const rc_rare_config *cfg, FILE *out);

/* the estimate's lines of rc_rare_print (p and its interval; when g <= 0 was not
 * reached, "not estimated" and the bound the run supports), each after indent */
void rc_rare_print_p(const rc_subset_result *r, const char *indent, FILE *out);

/* one JSON object ("warnings": [] or the blocking_assumption object) */
void rc_rare_json(const rc_rare_study *s, const rc_rare_config *cfg, FILE *out);

#endif

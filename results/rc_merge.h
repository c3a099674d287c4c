/* rc_merge.h - a study's fingerprint and `railcal merge`: shard databases of one
 * sweep into one database that export, report and --resume cannot tell from a
 * one-process run.
 *
 * A study is what makes sample i what it is: the effective parameters (`params
 * dump`), the sampled inputs with their distributions, the plan, the seed and N.
 * Its fingerprint (16 hex digits, FNV-1a 64 of those fields) is kept in the run
 * table; the shard, the range, times and status are not part of it.
 *
 * Merging checks before writing anything: every input is an intact railcal
 * results database (quick_check), its run row matches its fingerprint, all are
 * of the same study (else: which file and what differs), each holds a prefix of
 * its shard's range, no sample is in two inputs, and the inputs together cover
 * [0, N) (else the missing ranges, unless partial). */
#ifndef RC_MERGE_H
#define RC_MERGE_H

#include <stdbool.h>
#include <stdint.h>

#include "core/rc_status.h"
#include "params/rc_params.h"
#include "params/rc_spread.h"
#include "results/rc_store.h"

/* the inputs of a merge, checked (opaque) */
typedef struct rc_merge rc_merge;

/* what a checked merge holds */
typedef struct rc_merge_info {
  int n_files;
  uint64_t n_samples;       /* N of the study */
  uint64_t n_present;       /* samples in the inputs together */
  int n_missing;            /* ranges of [0, N) that no input holds */
  const char *param_file;   /* the study's parameter file and overrides (first input) */
  const char *overrides;    /* one per line */
  const char *params_dump;
  const char *seed;
  const char *plan;
  int n_inputs;
  const char *input_key[RC_SPREAD_MAX];
  const char *input_dist[RC_SPREAD_MAX];
  char fingerprint[RC_FINGERPRINT_SIZE];
  rc_keep_mode keep;        /* the inputs' keep mode */
} rc_merge_info;

/* the first input key of a drive-cycle study's database (batch/rc_cycle_study.h):
 * its shards and a sweep's are refused together */
#define RC_MERGE_CYCLE_KEY "cycle.vehicle"

/* open and check paths[0 .. n); nothing is written. Refusals are RC_ERR_VALUE
 * (different studies, a shard twice, overlapping samples, missing ranges when not
 * partial: the message lists them) or RC_ERR_IO (not a railcal database, damaged,
 * unreadable), each naming the file. *out is freed with rc_merge_free */
rc_status rc_merge_open(const char *const *paths, int n, bool partial, rc_merge **out,
                        rc_diag *diag);
void rc_merge_get_info(const rc_merge *m, rc_merge_info *info);

/* the missing ranges as text ("[0, 100), [250, 300)", with which shard stopped
 * short), clipped to size */
void rc_merge_missing_text(const rc_merge *m, char *buf, size_t size);

/* write the merged database to out_path (never overwritten): the first input's run
 * row as shard 1/1 over [0, N), status done (interrupted when ranges are missing),
 * every sample in index order. On failure the new file is removed. The file
 * stays open under the writer's lock (as batch's: a second writer, or a reader
 * without write access, is refused) until rc_merge_free or rc_merge_remove: the
 * summary pass's rc_store_open_write in this process shares the lock. */
rc_status rc_merge_write(rc_merge *m, const char *out_path, rc_diag *diag);

/* have rc_merge_write call fn (NULL: none) as it copies the inputs' samples: the
 * rows copied of all the inputs' stored rows */
void rc_merge_set_progress(rc_merge *m, rc_rows_fn fn, void *user);

/* have rc_merge_write stop at the next row once *stop is set (NULL: never), as
 * Ctrl-C or kill of the command sets it: the new file is removed and the call
 * fails saying "interrupted: nothing written to OUT" */
void rc_merge_set_stop(rc_merge *m, const volatile sig_atomic_t *stop);

void rc_merge_free(rc_merge *m);

/* the --set overrides a run row may record */
#define RC_MERGE_MAX_SETS 256

/* what the summary of the merged sweep is rebuilt from */
typedef struct rc_merge_study {
  const char *file;                      /* the parameter file: --params, else the recorded one */
  char *overrides;                       /* the recorded --set lines, split in place (owned) */
  const char *sets[RC_MERGE_MAX_SETS];   /* into overrides */
  int n_sets;
  rc_param_set set;                      /* the file with the overrides */
  rc_spread_set spread;                  /* its spreads */
  char failures[256];                    /* the study's failure set (--failures), "" the default */
  char strata[8192];                     /* its strata line ("K" or "K neyman n_1,...,n_K"), "" none */
  bool from_dump;                        /* the recorded file could not be loaded (no --params):
                                          * the study is the shards' stored effective
                                          * parameters and inputs (results/rc_run_study.h) */
  bool edited;                           /* the recorded file loaded but no longer gives the
                                          * study (edited since the run; no --params): the
                                          * study is the stored one, as with from_dump */
} rc_merge_study;

/* p (its params dump) and the spread sp are the study's effective parameters and
 * its sampled inputs first, first + 1, ... (a drive-cycle study's come after its
 * RC_CYCLE_INPUTS own) */
bool rc_merge_same_set(const rc_merge_info *info, const rc_params *p, const rc_spread_set *sp,
                       int first);

/* the study's parameter file (params, or the one the first input recorded) and
 * its recorded overrides into s, nothing loaded (a drive-cycle study's merge
 * loads its cycle file itself) */
rc_status rc_merge_study_sets(const rc_merge *m, const char *params, rc_merge_study *s,
                              rc_diag *diag);

/* load the study's parameter file (params, or the one the first input recorded)
 * with its recorded overrides; a file given as params must still give the
 * study's effective parameters and spreads, else RC_ERR_VALUE saying so (nothing
 * was written). The recorded file gone (from_dump) or edited since the run
 * (edited): the study the shards store.
 * Free with rc_merge_study_free */
rc_status rc_merge_load_study(const rc_merge *m, const char *params, rc_merge_study *s,
                              rc_diag *diag);
void rc_merge_study_free(rc_merge_study *s);

/* remove a merged database (with its -wal, -shm) that must not stay: its summary
 * could not be written; the writer's lock rc_merge_write kept is given back */
void rc_merge_remove(rc_merge *m, const char *out_path);

#endif

/* rc_rare_store.h - the database of a subset simulation (railcal rare, SPEC 8.2).
 *
 * One SQLite file (WAL) per estimate, with the tables
 *   rare_meta     key, value: version, build_flags, param_file and param_text
 *                 (the file's text, as a sweep's run table), fingerprint (the
 *                 options', compared on resume), options (them as one line), seed,
 *                 n_level, failures (the failure set: "all" or names), overrides,
 *                 status (running | interrupted | done), the estimate when done
 *   rare_inputs   j, key, unit, dist: the spread inputs in their order
 *   rare_levels   one row per level of every run: run, level, threshold, p_cond,
 *                 n, chains, runs, proposed, moved, accept, failures, gamma,
 *                 delta, g_min, g_max, end, cov_lineage (the run's CoV so far from
 *                 the level-0 lineages), dof, lineages
 *   rare_samples  every state of every level: run, level, k (its place in the
 *                 level), chain, step, fresh (1: this level's new model run, 0: a
 *                 seed or a repeated state), eval_id (the model run it came from:
 *                 the `railcal sim --sample` of its sensor noise), g (the
 *                 margin), outcome, x (its d standard normal coordinates, a blob
 *                 of little-endian doubles, for resume), one REAL column per
 *                 input named by its key (documented unit) and lineage (the
 *                 level-0 state k it descends from)
 * A level's samples and its row are written in one transaction: a kill loses at
 * most the level being computed, and resume continues after the last level. */
#ifndef RC_RARE_STORE_H
#define RC_RARE_STORE_H

#include <stdbool.h>
#include <stdint.h>

#include "core/rc_status.h"

typedef struct rc_rare_store rc_rare_store;

#define RC_RARE_MAX_INPUTS 64

/* what an estimate is: stored at create, compared on resume */
typedef struct rc_rare_meta {
  const char *version;     /* railcal version (build flags appended by the caller) */
  const char *param_file;  /* the parameter file as given */
  const char *param_text;  /* its text */
  const char *fingerprint; /* the options and overrides that fix the estimate, one line */
  /* provenance for the report (NULL: stored empty): the build flags, the options
   * as one line (n_level, p0, proposal, max_levels, target_cov, seed, failures,
   * --set overrides), the seed, N per level, the failure set and the overrides
   * (one a line) */
  const char *build_flags, *options, *seed, *n_level, *failures, *overrides;
  int d;
  const char *key[RC_RARE_MAX_INPUTS];  /* input keys */
  const char *unit[RC_RARE_MAX_INPUTS]; /* their documented units */
  const char *dist[RC_RARE_MAX_INPUTS]; /* their distributions as written */
} rc_rare_meta;

/* one level (batch/rc_subset.h's rc_subset_level as stored) */
typedef struct rc_rare_level_row {
  int run, level;
  double threshold, p_cond;
  int64_t n, chains, runs, proposed, moved, failures;
  double accept, gamma, delta, g_min, g_max;
  const char *end;  /* "going" | "reached" | "max_levels" | "stalled" (read: owned by the
                       store until the next read) */
  double cov_lineage, dof;
  int64_t lineages;
} rc_rare_level_row;

/* a level's states, column-wise (n of them, d inputs) */
typedef struct rc_rare_states {
  uint64_t n;
  int d;
  double *x;          /* n x d standard normal coordinates */
  double *input;      /* n x d inputs (documented unit); may be NULL when reading */
  double *g;
  int32_t *outcome;   /* rc_outcome */
  uint64_t *eval_id;
  uint32_t *chain, *step, *lineage;
  uint8_t *fresh;
} rc_rare_states;

/* a new database at path (an existing file is refused: --resume or another
 * --out; so is a -wal or -shm beside path, the log of a deleted database). It
 * is built whole (tables, meta and inputs rows) under a private name beside
 * path (".NAME.rare-PID"), locked, and linked into place only if nothing is
 * there yet: of two estimates creating the same new file at once one gets it,
 * the other finds it existing (refused naming the first's pid while that one
 * writes, else as existing) and removes only its private file; a kill leaves
 * no file at path (the hidden private file at most) or a complete one that
 * --resume continues */
rc_status rc_rare_store_create(const char *path, const rc_rare_meta *meta, rc_rare_store **out,
                               rc_diag *diag);

/* test seam: NULL, or called while rc_rare_store_create (or add) makes a new
 * file, at "built" (the private file complete and closed, nothing linked to
 * path yet) and "linked" (the file at path, locked, its connection not yet
 * open): a test pauses a process there while another creates the same path */
extern void (*rc_rare_store_create_seam)(const char *point);

/* the tables added to an existing SQLite file (a tune's --db: validation.rare),
 * which may hold no rare tables yet; a missing file is created as by
 * rc_rare_store_create (one another process made meanwhile is an existing
 * file) */
rc_status rc_rare_store_add(const char *path, const rc_rare_meta *meta, rc_rare_store **out,
                            rc_diag *diag);

/* an existing database; writable for resume (its fingerprint must equal
 * meta->fingerprint and its inputs meta's), read-only when meta is NULL: read
 * permission is enough and nothing is made beside the file (the opener of
 * results/rc_store_open.c), and a file this process has open already through
 * rc_store_open_read (a report) is read through that store's connection, which
 * must stay open until this store is closed. Create, add and resume take the
 * writer's lock of batch (shared with a store of this process that holds it: a
 * tune's --db): a file another railcal process writes, or reads without write
 * access, is refused (RC_ERR_IO, its pid named). A file SQLite cannot read is
 * refused with SQLite's message; only one without rare_inputs is "not a railcal
 * rare database" */
rc_status rc_rare_store_open(const char *path, const rc_rare_meta *meta, rc_rare_store **out,
                             rc_diag *diag);

void rc_rare_store_close(rc_rare_store *s);

/* a level's row and states in one transaction */
rc_status rc_rare_store_put_level(rc_rare_store *s, const rc_rare_level_row *row,
                                  const rc_rare_states *st, rc_diag *diag);

/* set a meta value (status, the estimate's figures) */
rc_status rc_rare_store_set(rc_rare_store *s, const char *key, const char *value, rc_diag *diag);

/* a meta value, malloc'ed (NULL: none) */
char *rc_rare_store_get(rc_rare_store *s, const char *key);

/* the inputs: d and the keys (valid while the store is open) */
int rc_rare_store_inputs(const rc_rare_store *s, const char *const **key);

/* every level in (run, level) order: *rows malloc'ed (free with free()); the end
 * names point into the store's static names */
rc_status rc_rare_store_levels(rc_rare_store *s, rc_rare_level_row **rows, int *n,
                               rc_diag *diag);

/* the states of one level (st->n from the store; arrays malloc'ed, free with
 * rc_rare_states_free); with_inputs also reads the input columns */
rc_status rc_rare_store_states(rc_rare_store *s, int run, int level, bool with_inputs,
                               rc_rare_states *st, rc_diag *diag);

/* arrays for n states of d inputs (false: out of memory) */
bool rc_rare_states_alloc(rc_rare_states *st, uint64_t n, int d);
void rc_rare_states_free(rc_rare_states *st);

#endif

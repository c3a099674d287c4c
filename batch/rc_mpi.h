/* rc_mpi.h - one sweep over the ranks of an MPI job (`mpirun -n P railcal batch`).
 *
 * Rank 0 is the dispenser and the one writer: it opens (or resumes) the results
 * database through the sweep driver (batch/rc_sweep.h), hands out chunks of job
 * indices to the workers on request (a rank that finishes early asks again:
 * dynamic, since samples differ in cost), puts the rows that come back in index
 * order and gives them to the driver, which commits them in batches exactly as
 * for the single-process sweep. Every rank computes its chunks of the sweep's
 * list (rc_batch_pool_rows: the plan's samples or cfg->job's) on its OpenMP
 * threads, rank 0 on a thread of its own beside its MPI loop (which alone calls
 * MPI). Sample i depends only on (seed, i), so the database is
 * bit-identical to the single-process one for any P and thread count.
 *
 * A rank that fails (its parameter file does not load, or gives other effective
 * parameters than rank 0's) stops the job before anything is computed; a failure
 * while running (a full disk on rank 0) stops the handing out, keeps every
 * committed batch and makes every rank exit non-zero with a message naming the
 * rank. A rank killed outright aborts the job (MPI's default); the database keeps
 * its committed batches and --resume continues it.
 *
 * A tuning run (optimize/rc_tune_run.c) runs its optimizer on every rank and
 * splits each evaluation's fixed sample set over the ranks with rc_mpi_map.
 *
 * Without RAILCAL_MPI (or without mpirun) every function is the single-process
 * one: rank 0 of 1. */
#ifndef RC_MPI_H
#define RC_MPI_H

#include <stdbool.h>

#include "batch/rc_batch.h"

/* initialize MPI when launched (threads: funneled); returns the number of ranks
 * (1 without MPI or without a launcher) */
int rc_mpi_init(int *argc, char ***argv);
int rc_mpi_rank(void);
int rc_mpi_size(void);
void rc_mpi_finalize(void);

/* every rank's readiness: ok, and its fingerprint of the study; rank 0 learns
 * whether every rank loaded the same study. Returns RC_OK on every rank when all
 * agree; otherwise rank 0's diag names the ranks that differ or failed (with
 * their host and message) and every rank returns an error status */
rc_status rc_mpi_agree(rc_status mine, const rc_diag *my_diag, const char *fingerprint,
                       rc_diag *diag);

/* run the sweep over all ranks: on rank 0 like rc_batch_run (store left open for
 * the summary, rep filled); on the others it computes what rank 0 hands out and
 * returns with *store NULL. threads: this rank's OpenMP threads */
rc_status rc_mpi_batch_run(const rc_batch_config *cfg, rc_store **store, rc_batch_report *rep,
                           rc_diag *diag);

/* ---- the tuning objective on every rank (`mpirun -n P railcal tune`) ----
 * Every rank runs the same optimizer and calls these at the same points, with
 * the same arguments: collective, each a no-op copy on one rank. */

/* the samples [first, first + count) of ctx over all ranks: rank r computes the
 * contiguous block [first + count r / P, first + count (r + 1) / P) with
 * rc_batch_map on its threads, every block goes to every rank (MPI_Allgatherv),
 * and fn(user, j, row) is called for every sample on every rank, in index order,
 * on the calling thread: each rank then holds the same rows as a single process.
 * Out of memory for the rows ends the job (MPI_Abort) naming the rank. */
void rc_mpi_map(const rc_batch_ctx *ctx, rc_worker *const *workers, int threads, uint64_t first,
                uint64_t count, rc_batch_fn fn, void *user);

/* v[k] becomes the largest of the ranks' v[k], k < n (n <= 16): a flag any rank
 * raises, or rank 0's value when the others give -inf */
void rc_mpi_max(double *v, int n);

/* ---- an estimator's job lists on every rank (`mpirun -n P railcal rare`) ----
 * Collective like rc_mpi_map: every rank runs the same estimator, and holds the
 * same rows after each call. */

/* the jobs [0, count) of a list (rc_batch_eval) over all ranks: rank r
 * evaluates the block [count r / P, count (r + 1) / P) on its threads, every
 * block goes to every rank, fn(user, j, row) is called for every job in index
 * order on every rank */
void rc_mpi_eval(const rc_batch_ctx *ctx, rc_worker *const *workers, int threads, uint64_t count,
                 rc_batch_job_fn job, void *job_user, rc_batch_fn fn, void *user);

/* bytes [buf, buf + size) of rank 0 to every rank */
void rc_mpi_bcast(void *buf, size_t size);

#endif

/* rc_mpi.c - the sweep over MPI ranks: rank 0 dispenses chunks and writes, every
 * rank computes (rank 0 on a thread of its own beside its MPI loop; see rc_mpi.h). Without RAILCAL_MPI: one rank. */
#include "batch/rc_mpi.h"

#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#ifdef RAILCAL_MPI
#include <mpi.h>
#include <pthread.h>
#endif

bool rc_mpi_launched(void) {
  static const char *const vars[] = {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE",
                                     "PMI_RANK", "MPI_LOCALNRANKS"};
  for (size_t i = 0; i < sizeof vars / sizeof vars[0]; i++)
    if (getenv(vars[i])) return true;
  return false;
}

#ifndef RAILCAL_MPI

int rc_mpi_init(int *argc, char ***argv) {
  (void)argc;
  (void)argv;
  return 1;
}
int rc_mpi_rank(void) { return 0; }
int rc_mpi_size(void) { return 1; }
void rc_mpi_finalize(void) {}

rc_status rc_mpi_agree(rc_status mine, const rc_diag *my_diag, const char *fingerprint,
                       rc_diag *diag) {
  (void)fingerprint;
  if (mine != RC_OK) *diag = *my_diag;
  return mine;
}

rc_status rc_mpi_batch_run(const rc_batch_config *cfg, rc_store **store, rc_batch_report *rep,
                           rc_diag *diag) {
  return rc_batch_run(cfg, store, rep, diag);
}

void rc_mpi_map(const rc_batch_ctx *ctx, rc_worker *const *workers, int threads, uint64_t first,
                uint64_t count, rc_batch_fn fn, void *user) {
  rc_batch_map(ctx, workers, threads, first, count, fn, user);
}

void rc_mpi_max(double *v, int n) {
  (void)v;
  (void)n;
}

#else

static bool rc_mpi_on = false;
static int rc_rank = 0, rc_size = 1;

enum { RC_TAG_RESULT = 1, RC_TAG_WORK = 2 };

/* samples a chunk holds per thread of the worker that asks (at most the batch
 * size): 64 samples of ~0.4 ms are ~25 ms of work, fine enough to balance samples
 * that differ 5x in cost, coarse enough that rank 0's cost per message is small */
#define RC_MPI_CHUNK_PER_THREAD 64

/* what a worker sends (followed by rows, or a message when status < 0) and what
 * rank 0 answers (count 0: stop, with the job's exit status in status) */
typedef struct rc_mpi_hdr {
  int64_t first, count;
  int32_t threads;
  int32_t status;
} rc_mpi_hdr;

int rc_mpi_init(int *argc, char ***argv) {
  if (!rc_mpi_launched()) return 1;
  int provided = 0;
  if (MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS) return 1;
  rc_mpi_on = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rc_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &rc_size);
  return rc_size;
}

int rc_mpi_rank(void) { return rc_rank; }
int rc_mpi_size(void) { return rc_size; }

/* sleep a little between polls: a waiting rank leaves its core to the computing ones */
static void rc_nap(long us) {
  struct timespec ts = {0, us * 1000L};
  nanosleep(&ts, NULL);
}

/* wait for a request without spinning a core */
static void rc_mpi_wait(MPI_Request *req) {
  int done = 0;
  long us = 20;
  for (;;) {
    MPI_Test(req, &done, MPI_STATUS_IGNORE);
    if (done) return;
    rc_nap(us);
    if (us < 2000) us *= 2;
  }
}

void rc_mpi_finalize(void) {
  if (!rc_mpi_on) return;
  /* rank 0 may still be writing the summary: wait for it asleep */
  MPI_Request req;
  MPI_Ibarrier(MPI_COMM_WORLD, &req);
  rc_mpi_wait(&req);
  MPI_Finalize();
  rc_mpi_on = false;
}

/* one rank's word for rc_mpi_agree */
typedef struct rc_mpi_word {
  int32_t status;
  char fingerprint[24];
  char host[64];
  char msg[sizeof(((rc_diag *)0)->msg)];
} rc_mpi_word;

rc_status rc_mpi_agree(rc_status mine, const rc_diag *my_diag, const char *fingerprint,
                       rc_diag *diag) {
  if (!rc_mpi_on || rc_size == 1) {
    if (mine != RC_OK) *diag = *my_diag;
    return mine;
  }
  rc_mpi_word w;
  memset(&w, 0, sizeof w);
  w.status = mine;
  snprintf(w.fingerprint, sizeof w.fingerprint, "%s", fingerprint ? fingerprint : "");
  gethostname(w.host, sizeof w.host - 1);
  if (mine != RC_OK) snprintf(w.msg, sizeof w.msg, "%s", my_diag->msg);
  rc_mpi_word *all = rc_rank == 0 ? calloc((size_t)rc_size, sizeof *all) : NULL;
  int32_t verdict = RC_OK;
  if (rc_rank == 0 && !all) verdict = RC_ERR_NOMEM;
  MPI_Gather(&w, (int)sizeof w, MPI_BYTE, all, (int)sizeof w, MPI_BYTE, 0, MPI_COMM_WORLD);
  if (rc_rank == 0 && all) {
    size_t used = 0;
    int bad = 0;
    diag->msg[0] = '\0';
    for (int r = 0; r < rc_size; r++) {
      const rc_mpi_word *x = &all[r];
      char line[sizeof diag->msg];
      if (x->status != RC_OK)
        snprintf(line, sizeof line, "rank %d (%.60s): %.900s", r, x->host, x->msg);
      else if (all[0].status == RC_OK && strcmp(x->fingerprint, all[0].fingerprint) != 0)
        snprintf(line, sizeof line,
                 "rank %d (%.60s): its parameter file gives another study than rank 0's (fingerprint "
                 "%s, rank 0 %s): is the file different on that node?",
                 r, x->host, x->fingerprint, all[0].fingerprint);
      else
        continue;
      if (!bad) verdict = x->status != RC_OK ? x->status : RC_ERR_VALUE;
      bad++;
      if (used < sizeof diag->msg - 1)
        used += (size_t)snprintf(diag->msg + used, sizeof diag->msg - used, "%s%s",
                                 bad > 1 ? "\n" : "", line);
    }
    free(all);
  }
  MPI_Bcast(&verdict, 1, MPI_INT32_T, 0, MPI_COMM_WORLD);
  if (verdict != RC_OK && rc_rank != 0)
    snprintf(diag->msg, sizeof diag->msg, "stopped: another rank failed (rank 0 names it)");
  return (rc_status)verdict;
}

/* ---- a worker ---- */

static void rc_keep(void *user, uint64_t j, const rc_sample_row *row) {
  rc_sample_row *buf = user;
  buf[j] = *row;
}

static rc_status rc_mpi_worker(const rc_batch_config *cfg, rc_diag *diag) {
  rc_batch_ctx ctx;
  int threads = cfg->threads > 0 ? cfg->threads : 1;
  size_t B = cfg->batch_size > 0 ? cfg->batch_size : 2048;
  rc_status st = rc_batch_ctx_init(&ctx, cfg->set, cfg->spread, cfg->plan, cfg->seed, cfg->n, diag);
  if (st == RC_OK) st = rc_batch_ctx_config(&ctx, cfg, diag);
  rc_worker **workers = calloc((size_t)threads, sizeof *workers);
  char *buf = malloc(sizeof(rc_mpi_hdr) + B * sizeof(rc_sample_row));
  if (st == RC_OK && (!workers || !buf)) {
    st = RC_ERR_NOMEM;
    snprintf(diag->msg, sizeof diag->msg, "out of memory for %d threads", threads);
  }
  for (int t = 0; st == RC_OK && t < threads; t++)
    if (!(workers[t] = rc_worker_new(&ctx))) {
      st = RC_ERR_NOMEM;
      snprintf(diag->msg, sizeof diag->msg, "out of memory for %d threads", threads);
    }
  char host[64] = "";
  gethostname(host, sizeof host - 1);
  rc_mpi_hdr *h = (rc_mpi_hdr *)(void *)buf, err_hdr;
  rc_mpi_hdr first_req = {.first = 0, .count = 0, .threads = threads, .status = 0};
  int exit_status = 0;
  if (st != RC_OK) {
    /* tell rank 0 why, then wait for its stop */
    char msg[sizeof(rc_mpi_hdr) + sizeof diag->msg + 80];
    err_hdr = (rc_mpi_hdr){.threads = threads, .status = (int32_t)st};
    memcpy(msg, &err_hdr, sizeof err_hdr);
    int n = snprintf(msg + sizeof err_hdr, sizeof msg - sizeof err_hdr, "%s (on %s)", diag->msg, host);
    MPI_Send(msg, (int)sizeof err_hdr + n + 1, MPI_BYTE, 0, RC_TAG_RESULT, MPI_COMM_WORLD);
  } else {
    MPI_Send(&first_req, (int)sizeof first_req, MPI_BYTE, 0, RC_TAG_RESULT, MPI_COMM_WORLD);
  }
  for (;;) {
    rc_mpi_hdr work;
    MPI_Request req;
    MPI_Irecv(&work, (int)sizeof work, MPI_BYTE, 0, RC_TAG_WORK, MPI_COMM_WORLD, &req);
    rc_mpi_wait(&req);
    if (work.count <= 0) {
      exit_status = work.status;
      break;
    }
    size_t cnt = (size_t)work.count;
    rc_sample_row *rows = (rc_sample_row *)(void *)(buf + sizeof(rc_mpi_hdr));
    rc_batch_map(&ctx, workers, threads, (uint64_t)work.first, cnt, rc_keep, rows);
    *h = (rc_mpi_hdr){.first = work.first, .count = work.count, .threads = threads, .status = 0};
    MPI_Send(buf, (int)(sizeof(rc_mpi_hdr) + cnt * sizeof(rc_sample_row)), MPI_BYTE, 0,
             RC_TAG_RESULT, MPI_COMM_WORLD);
  }
  if (workers)
    for (int t = 0; t < threads; t++) rc_worker_free(workers[t]);
  free(workers);
  free(buf);
  if (st == RC_OK && exit_status != 0) {
    st = RC_ERR_IO;
    snprintf(diag->msg, sizeof diag->msg, "stopped by rank 0 (exit %d)", exit_status);
  }
  return st;
}

/* ---- rank 0 ---- */

typedef struct rc_slot {
  char *buf;              /* header + rows as received */
  size_t cap;
} rc_slot;

/* rows received that wait for their turn to be committed */
typedef struct rc_pending {
  int64_t first, count;
  char *buf;              /* header + rows (owned) */
} rc_pending;

/* this thread's CPU time [s]: rank 0's busy time, whatever else runs on its core */
static double rc_cpu(void) {
  struct timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void rc_send_work(int to, int64_t first, int64_t count, int32_t status) {
  rc_mpi_hdr w = {.first = first, .count = count, .threads = 0, .status = status};
  MPI_Send(&w, (int)sizeof w, MPI_BYTE, to, RC_TAG_WORK, MPI_COMM_WORLD);
}

/* rank 0's own worker: a thread that computes the chunks rank 0 gives itself,
 * so that P ranks are P workers (the MPI loop, which only waits, receives and
 * commits, runs beside it). It makes no MPI call; rank 0's loop hands it a chunk
 * and a buffer, and takes the buffer back (header + rows) once it is done. */
enum { RC_LOCAL_IDLE, RC_LOCAL_WORK, RC_LOCAL_DONE, RC_LOCAL_STOP };

typedef struct rc_local {
  pthread_mutex_t mu;
  pthread_cond_t cv;
  int state;                /* RC_LOCAL_* */
  int64_t first, count;     /* the chunk */
  char *buf;                /* header + rows of the chunk */
  int threads;
  rc_batch_ctx ctx;
  rc_worker **workers;
  pthread_t thread;
  bool running;             /* the thread was started */
} rc_local;

static void *rc_local_main(void *arg) {
  rc_local *l = arg;
  for (;;) {
    pthread_mutex_lock(&l->mu);
    while (l->state != RC_LOCAL_WORK && l->state != RC_LOCAL_STOP)
      pthread_cond_wait(&l->cv, &l->mu);
    bool stop = l->state == RC_LOCAL_STOP;
    int64_t first = l->first, count = l->count;
    char *buf = l->buf;
    pthread_mutex_unlock(&l->mu);
    if (stop) return NULL;
    rc_sample_row *rows = (rc_sample_row *)(void *)(buf + sizeof(rc_mpi_hdr));
    rc_batch_map(&l->ctx, l->workers, l->threads, (uint64_t)first, (size_t)count, rc_keep, rows);
    rc_mpi_hdr h = {.first = first, .count = count, .threads = l->threads, .status = 0};
    memcpy(buf, &h, sizeof h);
    pthread_mutex_lock(&l->mu);
    l->state = RC_LOCAL_DONE;
    pthread_mutex_unlock(&l->mu);
  }
}

/* start rank 0's worker; false (and nothing running) when there is no memory */
static bool rc_local_start(rc_local *l, const rc_batch_config *cfg, rc_diag *diag) {
  memset(l, 0, sizeof *l);
  l->threads = cfg->threads > 0 ? cfg->threads : 1;
  if (rc_batch_ctx_init(&l->ctx, cfg->set, cfg->spread, cfg->plan, cfg->seed, cfg->n, diag) !=
      RC_OK)
    return false;
  if (rc_batch_ctx_config(&l->ctx, cfg, diag) != RC_OK) return false;
  l->workers = calloc((size_t)l->threads, sizeof *l->workers);
  bool ok = l->workers != NULL;
  for (int t = 0; ok && t < l->threads; t++) ok = (l->workers[t] = rc_worker_new(&l->ctx)) != NULL;
  if (ok) {
    pthread_mutex_init(&l->mu, NULL);
    pthread_cond_init(&l->cv, NULL);
    l->state = RC_LOCAL_IDLE;
    ok = pthread_create(&l->thread, NULL, rc_local_main, l) == 0;
    if (!ok) {
      pthread_mutex_destroy(&l->mu);
      pthread_cond_destroy(&l->cv);
    }
  }
  if (!ok) {
    if (l->workers)
      for (int t = 0; t < l->threads; t++) rc_worker_free(l->workers[t]);
    free(l->workers);
    l->workers = NULL;
    snprintf(diag->msg, sizeof diag->msg, "out of memory for rank 0's %d threads", l->threads);
    return false;
  }
  l->running = true;
  return true;
}

/* rank 0's worker is done with its chunk: take its buffer (NULL when not) */
static char *rc_local_take(rc_local *l) {
  if (!l->running) return NULL;
  char *buf = NULL;
  pthread_mutex_lock(&l->mu);
  if (l->state == RC_LOCAL_DONE) {
    buf = l->buf;
    l->buf = NULL;
    l->state = RC_LOCAL_IDLE;
  }
  pthread_mutex_unlock(&l->mu);
  return buf;
}

/* give rank 0's worker a chunk (buf: room for the header and count rows), or
 * stop it (count 0) */
static void rc_local_give(rc_local *l, int64_t first, int64_t count, char *buf) {
  pthread_mutex_lock(&l->mu);
  l->first = first;
  l->count = count;
  l->buf = buf;
  l->state = count > 0 ? RC_LOCAL_WORK : RC_LOCAL_STOP;
  pthread_cond_signal(&l->cv);
  pthread_mutex_unlock(&l->mu);
}

/* rows that wait for their turn (the buffer goes with them); false when there is
 * no memory to hold one more entry */
static bool rc_pend_push(rc_pending **pend, int *n_pend, size_t *cap_pend, int64_t first,
                         int64_t count, char *buf) {
  if ((size_t)*n_pend == *cap_pend) {
    rc_pending *grown = realloc(*pend, 2 * *cap_pend * sizeof **pend);
    if (!grown) return false;
    *pend = grown;
    *cap_pend *= 2;
  }
  (*pend)[(*n_pend)++] = (rc_pending){.first = first, .count = count, .buf = buf};
  return true;
}

static rc_status rc_mpi_master(const rc_batch_config *cfg, rc_store **store_out,
                               rc_batch_report *rep, rc_diag *diag) {
  rc_status st = RC_OK;
  rc_store *store = NULL;
  size_t B = cfg->batch_size > 0 ? cfg->batch_size : 2048;
  int P = rc_size;
  rc_slot *slots = calloc((size_t)P, sizeof *slots);
  rc_sample_row *commit = malloc(B * sizeof *commit);
  /* rows handed out may run this far ahead of the committed prefix (bounds the
   * memory of rows that wait for a slow chunk before them) */
  const int64_t window = 8 * (int64_t)B + 2 * (int64_t)P * RC_MPI_CHUNK_PER_THREAD * 8;
  size_t cap_pend = (size_t)P + 16;
  rc_pending *pend = calloc(cap_pend, sizeof *pend);
  int n_pend = 0;
  int *waiting = calloc((size_t)P, sizeof *waiting);   /* workers waiting for an answer */
  int n_waiting = 0;
  int32_t *thr = calloc((size_t)P, sizeof *thr);        /* each worker's threads */
  size_t n_commit = 0;
  char fail_msg[sizeof diag->msg] = "";
  int failed_rank = -1;

  memset(rep, 0, sizeof *rep);
  *store_out = NULL;
  double t0 = rc_clock(), t_last = t0;
  rc_shard_range(cfg->n, cfg->shard_k, cfg->shard_n, &rep->first, &rep->end);
  rc_run_meta meta = cfg->meta;
  meta.seed = cfg->seed;
  meta.plan = rc_plan_names[cfg->plan];
  meta.n_samples = cfg->n;
  meta.shard_k = cfg->shard_k;
  meta.shard_n = cfg->shard_n;
  meta.first = rep->first;
  meta.end = rep->end;
  rc_batch_keep_meta(cfg, &meta);
  if (!slots || !commit || !pend || !thr || !waiting) {
    st = RC_ERR_NOMEM;
    snprintf(diag->msg, sizeof diag->msg, "out of memory for %d ranks", P);
  } else if (cfg->resume) {
    st = rc_store_resume(cfg->out_path, &meta, &store, &rep->done_before, diag);
  } else {
    st = rc_store_create(cfg->out_path, &meta, &store, diag);
  }
  bool opened = st == RC_OK;
  rep->done = rep->done_before;
  int64_t next = (int64_t)(rep->first + rep->done_before);   /* next to hand out */
  int64_t commit_next = next;                                /* next to commit */
  int64_t end = (int64_t)rep->end;
  bool dispatch = opened;
  /* rank 0 computes too, on its own thread */
  rc_local local = {.running = false};
  if (opened && !rc_local_start(&local, cfg, diag)) {
    st = RC_ERR_NOMEM;
    dispatch = false;
  }
  bool local_asks = local.running; /* its first request */
  int active = P - 1 + (local.running ? 1 : 0);
  uint64_t computed = 0;
  /* rank 0's busy time (receiving, ordering, committing): its limit */
  double busy = 0.0, t_busy = rc_cpu();

  while (active > 0) {
    /* the next message from any worker, polled without spinning a core */
    MPI_Status ms;
    int flag = 0;
    long us = 20;
    busy += rc_cpu() - t_busy;
    char *local_buf = NULL;
    bool from_local = false;
    for (;;) {
      if (local_asks || (local_buf = rc_local_take(&local)) != NULL) {
        local_asks = false;
        from_local = true;
        break;
      }
      MPI_Iprobe(MPI_ANY_SOURCE, RC_TAG_RESULT, MPI_COMM_WORLD, &flag, &ms);
      if (flag) break;
      rc_nap(us);
      if (us < 1000) us *= 2;
    }
    t_busy = rc_cpu();
    int src = from_local ? 0 : ms.MPI_SOURCE;
    if (from_local) {
      thr[0] = local.threads;
      if (local_buf) {
        rc_mpi_hdr h;
        memcpy(&h, local_buf, sizeof h);
        if (!rc_pend_push(&pend, &n_pend, &cap_pend, h.first, h.count, local_buf)) {
          st = RC_ERR_NOMEM;
          snprintf(diag->msg, sizeof diag->msg, "out of memory for the rows of %d ranks", P);
          dispatch = false;
          free(local_buf);
        } else {
          computed += (uint64_t)h.count;
        }
      }
    } else {
      int bytes = 0;
      MPI_Get_count(&ms, MPI_BYTE, &bytes);
      rc_slot *sl = &slots[src];
      if ((size_t)bytes > sl->cap) {
        char *nb = realloc(sl->buf, (size_t)bytes);
        if (nb) {
          sl->buf = nb;
          sl->cap = (size_t)bytes;
        }
      }
      if ((size_t)bytes > sl->cap) {
        /* no room: take the message anyway and fail the run */
        char *tmp = malloc((size_t)bytes);
        MPI_Recv(tmp, bytes, MPI_BYTE, src, RC_TAG_RESULT, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        free(tmp);
        if (failed_rank < 0) {
          failed_rank = 0;
          snprintf(fail_msg, sizeof fail_msg, "out of memory for the rows of rank %d", src);
        }
        dispatch = false;
      } else {
        MPI_Recv(sl->buf, bytes, MPI_BYTE, src, RC_TAG_RESULT, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        rc_mpi_hdr h;
        memcpy(&h, sl->buf, sizeof h);
        thr[src] = h.threads;
        if (h.status < 0) {
          if (failed_rank < 0) {
            failed_rank = src;
            snprintf(fail_msg, sizeof fail_msg, "rank %d failed: %.900s", src,
                     sl->buf + sizeof h);
          }
          dispatch = false;
        } else if (h.count > 0) {
          /* the rows wait in the pending list; the buffer goes with them */
          if (!rc_pend_push(&pend, &n_pend, &cap_pend, h.first, h.count, sl->buf)) {
            st = RC_ERR_NOMEM;
            snprintf(diag->msg, sizeof diag->msg, "out of memory for the rows of %d ranks", P);
            dispatch = false;
            free(sl->buf);
          } else {
            computed += (uint64_t)h.count;
          }
          sl->buf = NULL;
          sl->cap = 0;
        }
      }
    }
    /* commit what now continues the prefix, in index order */
    for (bool moved = true; moved && st == RC_OK;) {
      moved = false;
      for (int k = 0; k < n_pend && st == RC_OK; k++) {
        rc_pending *pd = &pend[k];
        if (pd->first != commit_next) continue;
        const rc_sample_row *rows = (const rc_sample_row *)(const void *)(pd->buf + sizeof(rc_mpi_hdr));
        for (int64_t j = 0; j < pd->count; j++) {
          if (n_commit == B) {
            st = rc_store_append(store, commit, n_commit, diag);
            if (st != RC_OK) break;
            rep->done += n_commit;
            n_commit = 0;
          }
          commit[n_commit++] = rows[j];
          rep->blockouts += rows[j].res.outcome == RC_OUTCOME_BLOCKOUT;
        }
        commit_next += pd->count;
        free(pd->buf);
        pend[k] = pend[--n_pend];
        moved = true;
        break;
      }
    }
    if (st != RC_OK) dispatch = false;
    if (cfg->stop && *cfg->stop) dispatch = false;
    /* the next chunk of every waiting worker, or its stop; a worker waits while the
     * rows handed out run more than the window ahead of the committed prefix */
    waiting[n_waiting++] = src;
    for (int k = 0; k < n_waiting;) {
      int w = waiting[k];
      int64_t chunk = RC_MPI_CHUNK_PER_THREAD * (int64_t)(thr[w] > 0 ? thr[w] : 1);
      if (chunk > (int64_t)B) chunk = (int64_t)B;
      if (dispatch && next < end && next - commit_next >= window) {
        k++;
        continue;
      }
      char *lbuf = NULL;
      if (dispatch && next < end && w == 0) {
        if (chunk > end - next) chunk = end - next;
        lbuf = malloc(sizeof(rc_mpi_hdr) + (size_t)chunk * sizeof(rc_sample_row));
        if (!lbuf) {
          st = RC_ERR_NOMEM;
          snprintf(diag->msg, sizeof diag->msg, "out of memory for the rows of rank 0");
          dispatch = false;
        }
      }
      if (dispatch && next < end) {
        if (chunk > end - next) chunk = end - next;
        if (w == 0)
          rc_local_give(&local, next, chunk, lbuf);
        else
          rc_send_work(w, next, chunk, 0);
        next += chunk;
      } else {
        int32_t code = (st != RC_OK || failed_rank >= 0) ? 1 : (next < end ? 130 : 0);
        if (w == 0)
          rc_local_give(&local, 0, 0, NULL);
        else
          rc_send_work(w, 0, 0, code);
        active--;
      }
      waiting[k] = waiting[--n_waiting];
    }
    /* progress */
    double now = rc_clock();
    if (cfg->progress && now - t_last >= (cfg->progress_tty ? 0.25 : 10.0)) {
      t_last = now;
      uint64_t have = (uint64_t)(commit_next - (int64_t)rep->first);
      fprintf(cfg->progress, "%sbatch: %llu/%llu samples (%.1f%%) on %d ranks  %.0f samples/s%s",
              cfg->progress_tty ? "\r\033[K" : "", (unsigned long long)have,
              (unsigned long long)(rep->end - rep->first),
              rep->end > rep->first ? 100.0 * (double)have / (double)(rep->end - rep->first) : 100.0,
              P, (double)computed / (now - t0 > 1e-9 ? now - t0 : 1e-9),
              cfg->progress_tty ? "" : "\n");
      fflush(cfg->progress);
    }
  }
  if (local.running) {
    pthread_join(local.thread, NULL);
    pthread_mutex_destroy(&local.mu);
    pthread_cond_destroy(&local.cv);
    for (int t = 0; t < local.threads; t++) rc_worker_free(local.workers[t]);
    free(local.workers);
  }
  if (st == RC_OK && opened && n_commit > 0) {
    st = rc_store_append(store, commit, n_commit, diag);
    if (st == RC_OK) rep->done += n_commit;
  }
  if (opened && st != RC_OK) {
    uint64_t n_db = 0;
    rc_diag d2;
    if (rc_store_count(store, &n_db, &d2) == RC_OK) rep->done = n_db;
  }
  if (st != RC_OK) {
    /* rank 0's own failure (a full disk): named like a worker's */
    char host[64] = "", msg[sizeof diag->msg];
    gethostname(host, sizeof host - 1);
    snprintf(msg, sizeof msg, "%s", diag->msg);
    snprintf(diag->msg, sizeof diag->msg, "rank 0 (%.60s) failed: %.900s", host, msg);
  }
  if (st == RC_OK && failed_rank >= 0) {
    st = RC_ERR_IO;
    snprintf(diag->msg, sizeof diag->msg, "%s", fail_msg);
  }
  rep->interrupted = opened && rep->first + rep->done < rep->end;
  rep->wall = rc_clock() - t0;
  if (cfg->progress && opened) {
    if (cfg->progress_tty) fputs("\r\033[K", cfg->progress);
    busy += rc_cpu() - t_busy;
    uint64_t rows = rep->done - rep->done_before;
    fprintf(cfg->progress,
            "batch: %llu/%llu samples on %d ranks, %.1f s; rank 0 busy %.3f s CPU, %.2f us a row "
            "(saturates near %.0f rows/s)\n",
            (unsigned long long)rep->done, (unsigned long long)(rep->end - rep->first), P,
            rep->wall, busy, rows ? 1e6 * busy / (double)rows : 0.0,
            busy > 0 ? (double)rows / busy : 0.0);
  }
  if (opened) {
    rc_diag d2;
    const char *status = st != RC_OK ? "failed" : rep->interrupted ? "interrupted" : "done";
    rc_status s2 = rc_store_set_status(store, status, &d2);
    if (st == RC_OK && s2 != RC_OK) {
      st = s2;
      *diag = d2;
    }
  }
  if (slots)
    for (int r = 0; r < P; r++) free(slots[r].buf);
  free(slots);
  free(commit);
  for (int k = 0; k < n_pend; k++) free(pend[k].buf);
  free(pend);
  free(thr);
  free(waiting);
  if (opened && (st == RC_OK || st == RC_ERR_IO)) {
    *store_out = store;
  } else {
    rc_store_close(store);
  }
  return st;
}

rc_status rc_mpi_batch_run(const rc_batch_config *cfg, rc_store **store, rc_batch_report *rep,
                           rc_diag *diag) {
  if (!rc_mpi_on || rc_size == 1) return rc_batch_run(cfg, store, rep, diag);
  *store = NULL;
  memset(rep, 0, sizeof *rep);
  if (rc_rank == 0) return rc_mpi_master(cfg, store, rep, diag);
  return rc_mpi_worker(cfg, diag);
}

/* ---- the tuning objective ---- */

/* block r of count samples over P ranks: [count r / P, count (r + 1) / P) */
static uint64_t rc_block_start(uint64_t count, int r, int P) {
  uint64_t q = count / (uint64_t)P, m = count % (uint64_t)P;
  return q * (uint64_t)r + m * (uint64_t)r / (uint64_t)P;
}

void rc_mpi_map(const rc_batch_ctx *ctx, rc_worker *const *workers, int threads, uint64_t first,
                uint64_t count, rc_batch_fn fn, void *user) {
  if (!rc_mpi_on || rc_size == 1) {
    rc_batch_map(ctx, workers, threads, first, count, fn, user);
    return;
  }
  int P = rc_size;
  rc_sample_row *rows = count > 0 ? malloc(count * sizeof *rows) : NULL;
  int *counts = malloc((size_t)P * sizeof *counts), *displs = malloc((size_t)P * sizeof *displs);
  if ((count > 0 && !rows) || !counts || !displs || count > (uint64_t)INT_MAX) {
    char host[64] = "";
    gethostname(host, sizeof host - 1);
    fprintf(stderr, "railcal: rank %d (%s): out of memory for the %llu rows of an evaluation\n",
            rc_rank, host, (unsigned long long)count);
    fflush(stderr);
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
  for (int r = 0; r < P; r++) {
    uint64_t a = rc_block_start(count, r, P), b = rc_block_start(count, r + 1, P);
    displs[r] = (int)a;
    counts[r] = (int)(b - a);
  }
  uint64_t mine = (uint64_t)displs[rc_rank];
  rc_batch_map(ctx, workers, threads, first + mine, (uint64_t)counts[rc_rank], rc_keep,
               rows + mine);
  /* one row as an MPI type: the counts stay in rows */
  MPI_Datatype row_type;
  MPI_Type_contiguous((int)sizeof(rc_sample_row), MPI_BYTE, &row_type);
  MPI_Type_commit(&row_type);
  MPI_Request req;
  MPI_Iallgatherv(MPI_IN_PLACE, 0, MPI_DATATYPE_NULL, rows, counts, displs, row_type,
                  MPI_COMM_WORLD, &req);
  rc_mpi_wait(&req);
  MPI_Type_free(&row_type);
  for (uint64_t j = 0; j < count; j++) fn(user, j, &rows[j]);
  free(rows);
  free(counts);
  free(displs);
}

void rc_mpi_max(double *v, int n) {
  if (!rc_mpi_on || rc_size == 1 || n <= 0 || n > 16) return;
  double in[16];
  memcpy(in, v, sizeof(double) * (size_t)n);
  MPI_Request req;
  MPI_Iallreduce(in, v, n, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD, &req);
  rc_mpi_wait(&req);
}

#endif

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

void rc_mpi_eval(const rc_batch_ctx *ctx, rc_worker *const *workers, int threads, uint64_t count,
                 rc_batch_job_fn job, void *job_user, rc_batch_fn fn, void *user) {
  rc_batch_eval(ctx, workers, threads, 0, count, job, job_user, fn, user);
}

void rc_mpi_bcast(void *buf, size_t size) {
  (void)buf;
  (void)size;
}

#else

/* started by mpirun / srun (an MPI launcher's environment variables are set) */
static bool rc_mpi_launched(void) {
  static const char *const vars[] = {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE",
                                     "PMI_RANK", "MPI_LOCALNRANKS"};
  for (size_t i = 0; i < sizeof vars / sizeof vars[0]; i++)
    if (getenv(vars[i])) return true;
  return false;
}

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

/* tell rank 0 why this rank cannot take part (it then waits for its stop) */
static void rc_mpi_refuse(rc_status st, int threads, const rc_diag *diag) {
  char host[64] = "";
  gethostname(host, sizeof host - 1);
  char msg[sizeof(rc_mpi_hdr) + sizeof diag->msg + 80];
  rc_mpi_hdr h = {.threads = threads, .status = (int32_t)st};
  memcpy(msg, &h, sizeof h);
  int n = snprintf(msg + sizeof h, sizeof msg - sizeof h, "%s (on %s)", diag->msg, host);
  MPI_Send(msg, (int)sizeof h + n + 1, MPI_BYTE, 0, RC_TAG_RESULT, MPI_COMM_WORLD);
}

static rc_status rc_mpi_worker(const rc_batch_config *cfg, rc_diag *diag) {
  rc_batch_pool pool;
  size_t B = cfg->batch_size > 0 ? cfg->batch_size : RC_BATCH_SIZE_DEFAULT;
  rc_status st = rc_batch_pool_init(&pool, cfg, diag);
  char *buf = malloc(sizeof(rc_mpi_hdr) + B * sizeof(rc_sample_row));
  if (st == RC_OK && !buf)
    st = rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory for %d threads", pool.threads);
  const int threads = pool.threads;
  if (st != RC_OK) {
    rc_mpi_refuse(st, threads, diag);
  } else {
    rc_mpi_hdr first_req = {.first = 0, .count = 0, .threads = threads, .status = 0};
    MPI_Send(&first_req, (int)sizeof first_req, MPI_BYTE, 0, RC_TAG_RESULT, MPI_COMM_WORLD);
  }
  /* compute what rank 0 hands out until it says stop */
  int exit_status = 0;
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
    rc_batch_pool_rows(&pool, (uint64_t)work.first, cnt,
                       (rc_sample_row *)(void *)(buf + sizeof(rc_mpi_hdr)));
    rc_mpi_hdr h = {.first = work.first, .count = work.count, .threads = threads, .status = 0};
    memcpy(buf, &h, sizeof h);
    MPI_Send(buf, (int)(sizeof(rc_mpi_hdr) + cnt * sizeof(rc_sample_row)), MPI_BYTE, 0,
             RC_TAG_RESULT, MPI_COMM_WORLD);
  }
  rc_batch_pool_free(&pool);
  free(buf);
  if (st == RC_OK && exit_status != 0)
    st = rc_diag_fail(diag, RC_ERR_IO, "stopped by rank 0 (exit %d)", exit_status);
  return st;
}

/* ---- rank 0's own worker ---- */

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
 * orders, runs beside it). It makes no MPI call; rank 0's loop hands it a chunk
 * and a buffer, and takes the buffer back (header + rows) once it is done. */
enum { RC_LOCAL_IDLE, RC_LOCAL_WORK, RC_LOCAL_DONE, RC_LOCAL_STOP };

typedef struct rc_local {
  pthread_mutex_t mu;
  pthread_cond_t cv;
  int state;                /* RC_LOCAL_* */
  int64_t first, count;     /* the chunk */
  char *buf;                /* header + rows of the chunk */
  rc_batch_pool pool;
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
    rc_batch_pool_rows(&l->pool, (uint64_t)first, (uint64_t)count,
                       (rc_sample_row *)(void *)(buf + sizeof(rc_mpi_hdr)));
    rc_mpi_hdr h = {.first = first, .count = count, .threads = l->pool.threads, .status = 0};
    memcpy(buf, &h, sizeof h);
    pthread_mutex_lock(&l->mu);
    l->state = RC_LOCAL_DONE;
    pthread_mutex_unlock(&l->mu);
  }
}

/* start rank 0's worker; false (and nothing running) when there is no memory */
static bool rc_local_start(rc_local *l, const rc_batch_config *cfg, rc_diag *diag) {
  memset(l, 0, sizeof *l);
  if (rc_batch_pool_init(&l->pool, cfg, diag) != RC_OK) return false;
  pthread_mutex_init(&l->mu, NULL);
  pthread_cond_init(&l->cv, NULL);
  l->state = RC_LOCAL_IDLE;
  if (pthread_create(&l->thread, NULL, rc_local_main, l) != 0) {
    pthread_mutex_destroy(&l->mu);
    pthread_cond_destroy(&l->cv);
    rc_batch_pool_free(&l->pool);
    snprintf(diag->msg, sizeof diag->msg, "out of memory for rank 0's %d threads",
             l->pool.threads);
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

/* end rank 0's worker (told to stop already) */
static void rc_local_join(rc_local *l) {
  if (!l->running) return;
  pthread_join(l->thread, NULL);
  pthread_mutex_destroy(&l->mu);
  pthread_cond_destroy(&l->cv);
  rc_batch_pool_free(&l->pool);
  l->running = false;
}

/* ---- rank 0: dispense, receive, order ---- */

typedef struct rc_slot {
  char *buf;              /* header + rows as received */
  size_t cap;
} rc_slot;

/* rows received that wait for their turn to be committed */
typedef struct rc_pending {
  int64_t first, count;
  char *buf;              /* header + rows (owned) */
} rc_pending;

/* rank 0's state over one sweep */
typedef struct rc_master {
  const rc_batch_config *cfg;
  rc_batch_report *rep;
  rc_sweep *sw;             /* the driver (NULL: the database did not open) */
  int P;
  int64_t B, window;        /* rows per batch; how far hand-out may run ahead */
  rc_slot *slots;           /* a receive buffer per rank */
  rc_pending *pend;         /* rows waiting for their turn */
  int n_pend;
  size_t cap_pend;
  int *waiting;             /* workers waiting for an answer */
  int n_waiting;
  int32_t *thr;             /* each worker's threads */
  int64_t next, commit_next, end; /* next to hand out, next to commit, the end */
  bool dispatch;            /* still handing out */
  rc_local local;           /* rank 0's own worker */
  bool local_asks;          /* its first request */
  int active;               /* workers not yet told to stop */
  uint64_t computed;        /* rows received */
  double busy, t_busy;      /* rank 0's busy CPU time (receiving, ordering) */
  rc_status st;             /* rank 0's own failure */
  rc_diag *diag;
  char fail_msg[sizeof(((rc_diag *)0)->msg)];
  int failed_rank;          /* the first worker that failed (-1: none) */
} rc_master;

/* rank 0's own failure: handing out stops */
static void rc_master_fail(rc_master *m, rc_status st, const char *what) {
  if (m->st == RC_OK) {
    m->st = st;
    snprintf(m->diag->msg, sizeof m->diag->msg, "%s", what);
  }
  m->dispatch = false;
}

/* a worker's failure (the first is named): handing out stops */
static void rc_master_blame(rc_master *m, int rank, const char *msg) {
  if (m->failed_rank < 0) {
    m->failed_rank = rank;
    snprintf(m->fail_msg, sizeof m->fail_msg, "%s", msg);
  }
  m->dispatch = false;
}

/* the database, the buffers and rank 0's worker */
static void rc_master_init(rc_master *m, const rc_batch_config *cfg, rc_batch_report *rep,
                           rc_diag *diag) {
  const int P = rc_size;
  *m = (rc_master){.cfg = cfg, .rep = rep, .P = P, .diag = diag, .failed_rank = -1};
  m->B = (int64_t)(cfg->batch_size > 0 ? cfg->batch_size : RC_BATCH_SIZE_DEFAULT);
  /* rows handed out may run this far ahead of the committed prefix (bounds the
   * memory of rows that wait for a slow chunk before them) */
  m->window = 8 * m->B + 2 * (int64_t)P * RC_MPI_CHUNK_PER_THREAD * 8;
  m->cap_pend = (size_t)P + 16;
  m->slots = calloc((size_t)P, sizeof *m->slots);
  m->pend = calloc(m->cap_pend, sizeof *m->pend);
  m->waiting = calloc((size_t)P, sizeof *m->waiting);
  m->thr = calloc((size_t)P, sizeof *m->thr);
  memset(rep, 0, sizeof *rep);
  rc_sweep_range(cfg, &rep->first, &rep->end);
  if (!m->slots || !m->pend || !m->thr || !m->waiting)
    m->st = rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory for %d ranks", P);
  else
    m->st = rc_sweep_open(cfg, P, &m->sw, rep, diag);
  m->next = m->commit_next = (int64_t)(rep->first + rep->done_before);
  m->end = (int64_t)rep->end;
  m->dispatch = m->sw != NULL;
  /* rank 0 computes too, on its own thread */
  if (m->sw && !rc_local_start(&m->local, cfg, diag)) {
    m->st = RC_ERR_NOMEM;
    m->dispatch = false;
  }
  m->local_asks = m->local.running;
  m->active = P - 1 + (m->local.running ? 1 : 0);
  m->t_busy = rc_cpu();
}

/* rows that wait for their turn (the buffer goes with them) */
static void rc_master_pend(rc_master *m, char *buf) {
  rc_mpi_hdr h;
  memcpy(&h, buf, sizeof h);
  if ((size_t)m->n_pend == m->cap_pend) {
    rc_pending *grown = realloc(m->pend, 2 * m->cap_pend * sizeof *m->pend);
    if (!grown) {
      free(buf);
      char msg[64];
      snprintf(msg, sizeof msg, "out of memory for the rows of %d ranks", m->P);
      rc_master_fail(m, RC_ERR_NOMEM, msg);
      return;
    }
    m->pend = grown;
    m->cap_pend *= 2;
  }
  m->pend[m->n_pend++] = (rc_pending){.first = h.first, .count = h.count, .buf = buf};
  m->computed += (uint64_t)h.count;
}

/* the next message from any worker, polled without spinning a core: rank 0's
 * own (true, *local_buf its rows or NULL for its first request) or an MPI one */
static bool rc_master_poll(rc_master *m, MPI_Status *ms, char **local_buf) {
  long us = 20;
  m->busy += rc_cpu() - m->t_busy;
  for (;;) {
    if (m->local_asks || (*local_buf = rc_local_take(&m->local)) != NULL) {
      m->local_asks = false;
      m->t_busy = rc_cpu();
      return true;
    }
    int flag = 0;
    MPI_Iprobe(MPI_ANY_SOURCE, RC_TAG_RESULT, MPI_COMM_WORLD, &flag, ms);
    if (flag) break;
    rc_nap(us);
    if (us < 1000) us *= 2;
  }
  m->t_busy = rc_cpu();
  return false;
}

/* receive the message of ms: rows (to the pending list), a first request or a
 * worker's failure */
static void rc_master_recv(rc_master *m, const MPI_Status *ms) {
  const int src = ms->MPI_SOURCE;
  int bytes = 0;
  MPI_Get_count(ms, MPI_BYTE, &bytes);
  rc_slot *sl = &m->slots[src];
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
    char msg[64];
    snprintf(msg, sizeof msg, "out of memory for the rows of rank %d", src);
    rc_master_blame(m, 0, msg);
    return;
  }
  MPI_Recv(sl->buf, bytes, MPI_BYTE, src, RC_TAG_RESULT, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  rc_mpi_hdr h;
  memcpy(&h, sl->buf, sizeof h);
  m->thr[src] = h.threads;
  if (h.status < 0) {
    char msg[sizeof m->fail_msg];
    snprintf(msg, sizeof msg, "rank %d failed: %.900s", src, sl->buf + sizeof h);
    rc_master_blame(m, src, msg);
  } else if (h.count > 0) {
    /* the rows wait in the pending list; the buffer goes with them */
    rc_master_pend(m, sl->buf);
    sl->buf = NULL;
    sl->cap = 0;
  }
}

/* the rows of a chunk into the driver, batch by batch */
static rc_status rc_master_put(rc_master *m, const rc_sample_row *rows, int64_t count) {
  for (int64_t j = 0; j < count;) {
    size_t room;
    rc_sample_row *dst = rc_sweep_rows(m->sw, &room);
    size_t n = (uint64_t)(count - j) < room ? (size_t)(count - j) : room;
    memcpy(dst, rows + j, n * sizeof *rows);
    rc_status st = rc_sweep_add(m->sw, n, m->diag);
    if (st != RC_OK) return st;
    j += (int64_t)n;
  }
  return RC_OK;
}

/* commit what now continues the prefix, in index order */
static void rc_master_commit(rc_master *m) {
  for (bool moved = true; moved && m->st == RC_OK;) {
    moved = false;
    for (int k = 0; k < m->n_pend; k++) {
      rc_pending *pd = &m->pend[k];
      if (pd->first != m->commit_next) continue;
      m->st = rc_master_put(m, (const rc_sample_row *)(const void *)(pd->buf + sizeof(rc_mpi_hdr)),
                            pd->count);
      m->commit_next += pd->count;
      free(pd->buf);
      m->pend[k] = m->pend[--m->n_pend];
      moved = true;
      break;
    }
  }
  if (m->st != RC_OK) m->dispatch = false;
}

/* worker w's next chunk; false when it must wait (the rows handed out run more
 * than the window ahead of the committed prefix) */
static bool rc_master_give(rc_master *m, int w) {
  int64_t chunk = RC_MPI_CHUNK_PER_THREAD * (int64_t)(m->thr[w] > 0 ? m->thr[w] : 1);
  if (chunk > m->B) chunk = m->B;
  if (m->next - m->commit_next >= m->window) return false;
  if (chunk > m->end - m->next) chunk = m->end - m->next;
  if (w == 0) {
    char *lbuf = malloc(sizeof(rc_mpi_hdr) + (size_t)chunk * sizeof(rc_sample_row));
    if (!lbuf) {
      rc_master_fail(m, RC_ERR_NOMEM, "out of memory for the rows of rank 0");
      return true; /* answered below with its stop */
    }
    rc_local_give(&m->local, m->next, chunk, lbuf);
  } else {
    rc_send_work(w, m->next, chunk, 0);
  }
  m->next += chunk;
  return true;
}

/* answer every waiting worker: its next chunk, or its stop with the job's exit */
static void rc_master_answer(rc_master *m) {
  for (int k = 0; k < m->n_waiting;) {
    int w = m->waiting[k];
    if (m->dispatch && m->next < m->end) {
      if (!rc_master_give(m, w)) {
        k++;
        continue;
      }
      if (m->dispatch) {
        m->waiting[k] = m->waiting[--m->n_waiting];
        continue;
      }
    }
    int32_t code = (m->st != RC_OK || m->failed_rank >= 0) ? 1 : (m->next < m->end ? 130 : 0);
    if (w == 0)
      rc_local_give(&m->local, 0, 0, NULL);
    else
      rc_send_work(w, 0, 0, code);
    m->active--;
    m->waiting[k] = m->waiting[--m->n_waiting];
  }
}

/* the end: rank 0's worker joined, the driver closed, failures named */
static rc_status rc_master_finish(rc_master *m, rc_store **store_out) {
  rc_local_join(&m->local);
  m->busy += rc_cpu() - m->t_busy;
  /* a worker's failure, when rank 0 itself did not fail, is the job's */
  bool blamed = m->st == RC_OK && m->failed_rank >= 0;
  if (blamed) snprintf(m->diag->msg, sizeof m->diag->msg, "%s", m->fail_msg);
  rc_status st = blamed ? RC_ERR_IO : m->st;
  if (m->sw) st = rc_sweep_close(m->sw, st, m->busy, store_out, m->diag);
  if (st != RC_OK && !blamed) {
    /* rank 0's own failure (a full disk): named like a worker's */
    char host[64] = "", msg[sizeof m->diag->msg];
    gethostname(host, sizeof host - 1);
    snprintf(msg, sizeof msg, "%s", m->diag->msg);
    snprintf(m->diag->msg, sizeof m->diag->msg, "rank 0 (%.60s) failed: %.900s", host, msg);
  }
  if (m->slots)
    for (int r = 0; r < m->P; r++) free(m->slots[r].buf);
  free(m->slots);
  for (int k = 0; k < m->n_pend; k++) free(m->pend[k].buf);
  free(m->pend);
  free(m->thr);
  free(m->waiting);
  return st;
}

static rc_status rc_mpi_master(const rc_batch_config *cfg, rc_store **store_out,
                               rc_batch_report *rep, rc_diag *diag) {
  rc_master m;
  *store_out = NULL;
  rc_master_init(&m, cfg, rep, diag);
  while (m.active > 0) {
    MPI_Status ms;
    char *local_buf = NULL;
    int src = 0;
    if (rc_master_poll(&m, &ms, &local_buf)) {
      m.thr[0] = m.local.pool.threads;
      if (local_buf) rc_master_pend(&m, local_buf);
    } else {
      src = ms.MPI_SOURCE;
      rc_master_recv(&m, &ms);
    }
    if (m.sw) rc_master_commit(&m);
    if (cfg->stop && *cfg->stop) m.dispatch = false;
    m.waiting[m.n_waiting++] = src;
    rc_master_answer(&m);
    if (m.sw) rc_sweep_show_ranks(m.sw, m.computed);
  }
  return rc_master_finish(&m, store_out);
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

/* rc_mpi_map (job NULL: the plan's samples) and rc_mpi_eval (a job list) */
static void rc_mpi_blocks(const rc_batch_ctx *ctx, rc_worker *const *workers, int threads,
                          uint64_t first, uint64_t count, rc_batch_job_fn job, void *job_user,
                          rc_batch_fn fn, void *user) {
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
  if (job)
    rc_batch_eval(ctx, workers, threads, first + mine, (uint64_t)counts[rc_rank], job, job_user,
                  rc_keep, rows + mine);
  else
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

void rc_mpi_map(const rc_batch_ctx *ctx, rc_worker *const *workers, int threads, uint64_t first,
                uint64_t count, rc_batch_fn fn, void *user) {
  if (!rc_mpi_on || rc_size == 1) rc_batch_map(ctx, workers, threads, first, count, fn, user);
  else rc_mpi_blocks(ctx, workers, threads, first, count, NULL, NULL, fn, user);
}

void rc_mpi_eval(const rc_batch_ctx *ctx, rc_worker *const *workers, int threads, uint64_t count,
                 rc_batch_job_fn job, void *job_user, rc_batch_fn fn, void *user) {
  if (!rc_mpi_on || rc_size == 1) rc_batch_eval(ctx, workers, threads, 0, count, job, job_user, fn, user);
  else rc_mpi_blocks(ctx, workers, threads, 0, count, job, job_user, fn, user);
}

void rc_mpi_bcast(void *buf, size_t size) {
  if (!rc_mpi_on || rc_size == 1) return;
  /* in pieces below INT_MAX bytes */
  for (size_t at = 0; at < size;) {
    size_t n = size - at < (size_t)1 << 30 ? size - at : (size_t)1 << 30;
    MPI_Request req;
    MPI_Ibcast((char *)buf + at, (int)n, MPI_BYTE, 0, MPI_COMM_WORLD, &req);
    rc_mpi_wait(&req);
    at += n;
  }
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

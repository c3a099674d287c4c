/* rc_lock_child.h - the other process of the tests of railcal's writer lock
 * (results/rc_store_open.c) on its stores: sweeps (test_store_open), rare
 * estimates (test_rare_store) and tunes (test_tune_store). A child is forked
 * to hold a database (it takes the lock, says so and keeps it until the parent
 * says go: rc_child_hold) or to try one once (its status and message come
 * back: rc_child_try); the parent checks the refusal that names the holder's
 * pid (rc_assert_refused). The child never returns into cmocka (a failed
 * assert there would run the parent's tests in it): it _exits with what its
 * function returns. Under root the child can become user nobody, for whom the
 * parent's files are read-only (rc_child_drop_root).
 *
 * Define _DEFAULT_SOURCE before any include (setgroups). */
#ifndef RC_LOCK_CHILD_H
#define RC_LOCK_CHILD_H

#ifndef _DEFAULT_SOURCE
#error "define _DEFAULT_SOURCE before any include (rc_lock_child.h needs setgroups)"
#endif

#include <errno.h>
#include <grp.h>
#include <signal.h>
#include <stdbool.h>
#include <stdio.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "core/rc_status.h"
#include "util/rc_test.h"

/* the lock's refusals (rc_lock_refused): another writer, a reader without write access */
#define RC_WRITTEN_BY "is being written by another railcal process"
#define RC_READ_BY "is being read by a railcal process"

/* a child process and its two pipes */
typedef struct rc_child {
  pid_t pid;
  int up[2];   /* child -> parent: what it saw */
  int down[2]; /* parent -> child: a byte for go (-1 once said) */
} rc_child;

/* what a child runs: its exit status (0: it did what it should) */
typedef int (*rc_child_fn)(rc_child *c, void *arg);

/* ---- in the child ---- */

/* size bytes of what to the parent */
static inline bool rc_child_tell(rc_child *c, const void *what, size_t size) {
  return write(c->up[1], what, size) == (ssize_t)size;
}

/* until the parent says go (or is gone) */
static inline void rc_child_wait(rc_child *c) {
  char x;
  while (read(c->down[0], &x, 1) < 0 && errno == EINTR) {
  }
}

/* tell the parent the lock is held, and keep it until go */
static inline bool rc_child_holding(rc_child *c) {
  if (!rc_child_tell(c, "x", 1)) return false;
  rc_child_wait(c);
  return true;
}

/* become user nobody (65534) when root, for whom root's 0644 files and 0555
 * directories are read-only; false: root that cannot (no CAP_SETUID) */
#define RC_NOBODY 65534
static inline bool rc_child_drop_root(void) {
  return geteuid() != 0 || (setgroups(0, NULL) == 0 && setgid(RC_NOBODY) == 0 &&
                            setuid(RC_NOBODY) == 0 && geteuid() != 0);
}

/* ---- in the parent ---- */

/* fork a child that runs fn(c, arg) and _exits with what it returns */
static inline void rc_child_start(rc_child *c, rc_child_fn fn, void *arg) {
  assert_int_equal(pipe(c->up), 0);
  assert_int_equal(pipe(c->down), 0);
  fflush(NULL);
  c->pid = fork();
  assert_true(c->pid >= 0);
  if (c->pid == 0) {
    close(c->up[0]);
    close(c->down[1]);
    _exit(fn(c, arg));
  }
  /* the child's end of up closed here: a child that ends says so (end of
   * file). Go is a byte, not the end of down: a child forked later holds a
   * copy of this one's down[1]; the parent keeps down[0] (a write to a child
   * that ended raises no SIGPIPE) */
  close(c->up[1]);
}

/* size bytes of what the child told into what (false: it ended first) */
static inline bool rc_child_hear(rc_child *c, void *what, size_t size) {
  size_t got = 0;
  while (got < size) {
    ssize_t n = read(c->up[0], (char *)what + got, size - got);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    got += (size_t)n;
  }
  return true;
}

/* say go (the child's rc_child_wait returns) */
static inline void rc_child_go(rc_child *c) {
  if (c->down[1] < 0) return;
  if (write(c->down[1], "x", 1) != 1) {
    /* the child waits for no one then: it ended, or rc_child_end finds out */
  }
  close(c->down[1]);
  c->down[1] = -1;
}

/* say go, wait for the child to end; its exit status, 128 + the signal that
 * killed it (as a shell says), or -1 */
static inline int rc_child_end(rc_child *c) {
  int status = 0;
  rc_child_go(c);
  pid_t w;
  while ((w = waitpid(c->pid, &status, 0)) < 0 && errno == EINTR) {
  }
  close(c->up[0]);
  close(c->down[0]);
  if (w != c->pid) return -1;
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/* a child that runs fn(c, arg) and holds the lock (fn calls rc_child_holding
 * once it took it); back once it holds it, until rc_child_end */
static inline void rc_child_hold(rc_child *c, rc_child_fn fn, void *arg) {
  char x = 0;
  rc_child_start(c, fn, arg);
  bool heard = rc_child_hear(c, &x, 1);
  if (heard && x == 'x') return;
  int st = rc_child_end(c);
  print_error("the child that should hold the lock %s (exit status %d)\n",
              heard ? "told something else: it never held it" : "ended first", st);
  fail();
}

/* what a tried open gave in the child */
typedef struct rc_tried {
  rc_status st;
  rc_diag diag;
} rc_tried;

/* the open to try: its status, its message into diag */
typedef rc_status (*rc_try_fn)(void *arg, rc_diag *diag);

typedef struct rc_try_job {
  rc_try_fn fn;
  void *arg;
} rc_try_job;

static inline int rc_child_try_body(rc_child *c, void *arg) {
  rc_try_job *job = arg;
  rc_tried t = {0};
  t.st = job->fn(job->arg, &t.diag);
  return rc_child_tell(c, &t, sizeof t) ? 0 : 5;
}

/* fn(arg) run once in another process: what it gave */
static inline rc_tried rc_child_try(rc_try_fn fn, void *arg) {
  rc_child c;
  rc_try_job job = {fn, arg};
  rc_tried t = {.st = RC_ERR_INTERNAL};
  rc_child_start(&c, rc_child_try_body, &job);
  bool heard = rc_child_hear(&c, &t, sizeof t);
  assert_int_equal(rc_child_end(&c), 0);
  assert_true(heard);
  return t;
}

/* say go to a child of rc_child_hold that tells an rc_tried once it went on
 * (it held at a pause point of the open it tries): what it told */
static inline rc_tried rc_child_go_tried(rc_child *c) {
  rc_tried t = {.st = RC_ERR_INTERNAL};
  rc_child_go(c);
  bool heard = rc_child_hear(c, &t, sizeof t);
  assert_int_equal(rc_child_end(c), 0);
  assert_true(heard);
  return t;
}

/* st and msg are the lock's refusal `why` (RC_WRITTEN_BY, RC_READ_BY) naming pid */
#define rc_assert_refused(st, msg, why, pid) \
  rc_assert_refused_at((st), (msg), (why), (long)(pid), __FILE__, __LINE__)

static inline void rc_assert_refused_at(rc_status st, const char *msg, const char *why, long pid,
                                        const char *file, int line) {
  char want[40];
  snprintf(want, sizeof want, "(pid %ld", pid);
  const char *at = strstr(msg, want);
  /* "(pid 12)" or "(pid 12, ...": not the start of pid 123 */
  char next = at ? at[strlen(want)] : '\0';
  if (st == RC_ERR_IO && strstr(msg, why) && (next == ')' || next == ',')) return;
  print_error("status %d, message \"%s\"\n  expected %d (RC_ERR_IO) with \"%s\" and \"%s)\"\n",
              (int)st, msg, (int)RC_ERR_IO, why, want);
  _fail(file, line); /* cmocka's fail() at the caller's line */
}

#endif

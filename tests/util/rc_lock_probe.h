/* rc_lock_probe.h - for the CLI tests of railcal's writer lock
 * (results/rc_store_open.c): who holds a database's writer byte, and a
 * fx_run_signal ready function that runs a second command once the first
 * holds it (a second writer started while the first runs). */
#ifndef RC_LOCK_PROBE_H
#define RC_LOCK_PROBE_H

#include "util/rc_cli_fixture.h"

/* the byte the writer locks (RC_STORE_LOCK_BYTE) */
#define RC_PROBE_LOCK_BYTE ((off_t)1 << 40)

/* the pid of the process that holds path's writer lock (0: none). This
 * process holds no lock on path, so opening and closing it drops none */
static inline long rc_lock_holder(const char *path) {
  int fd = open(path, O_RDONLY | O_CLOEXEC);
  if (fd < 0) return 0;
  struct flock q = {.l_type = F_WRLCK, .l_whence = SEEK_SET, .l_start = RC_PROBE_LOCK_BYTE,
                    .l_len = 1};
  long pid = fcntl(fd, F_GETLK, &q) == 0 && q.l_type == F_WRLCK ? (long)q.l_pid : 0;
  close(fd);
  return pid;
}

/* the second command, run once the first holds db's lock */
typedef struct rc_probe_second {
  rc_fx *fx;
  const char *db;
  const char *const *args; /* NULL-terminated, as fx_run */
  rc_cmd *cmd;             /* its result (NULL: the first never held the lock) */
  long holder;             /* the first's pid, as seen */
} rc_probe_second;

static inline bool rc_probe_then_second(void *arg) {
  rc_probe_second *s = arg;
  if (!(s->holder = rc_lock_holder(s->db))) return false;
  s->cmd = fx_run(s->fx, s->args);
  return true;
}

#endif

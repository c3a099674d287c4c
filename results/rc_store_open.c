/* rc_store_open.c - opening railcal's database files: the one opener (busy
 * timeout, WAL, the layout check), the writer's lock, the store object, SQLite
 * failures as messages, and the small SQLite helpers the store's files share. */
#define _DEFAULT_SOURCE /* realpath */
#include "results/rc_store.h"
#include "results/rc_store_impl.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>
#include <sqlite3.h>

/* how long a statement waits for another connection's lock [ms] */
#define RC_STORE_BUSY_MS 10000

/* the metric columns, in output order, from the one list */
#define RC_METRIC_NAME_(field, unit, text) #field,
const char *const rc_store_metric_names[RC_N_METRICS] = {RC_RESULT_METRICS(RC_METRIC_NAME_)};
#undef RC_METRIC_NAME_

const char *rc_keep_name(rc_keep_mode k) { return k == RC_KEEP_FAILURES ? "failures" : "all"; }

int rc_keep_lookup(const char *name) {
  if (name && strcmp(name, "all") == 0) return RC_KEEP_ALL;
  if (name && strcmp(name, "failures") == 0) return RC_KEEP_FAILURES;
  return -1;
}

bool rc_keep_stored(rc_outcome o) { return o != RC_OUTCOME_ENGAGED && o != RC_OUTCOME_NEUTRAL; }

/* an SQLite failure while `doing` something to path; a full disk says so */
const char *rc_store_write_cause(sqlite3 *db, const char *path) {
  int os = db ? sqlite3_system_errno(db) : 0;
  if (os) return strerror(os);
  char dir[4096];
  const char *slash = strrchr(path, '/');
  snprintf(dir, sizeof dir, "%.*s", slash ? (int)(slash - path) + 1 : 1, slash ? path : ".");
  struct statvfs fs;
  if (statvfs(dir, &fs) == 0 && (unsigned long long)fs.f_bavail * fs.f_frsize < 65536)
    return strerror(ENOSPC);
  return "";
}

bool rc_sql_write_fail(rc_diag *diag, sqlite3 *db, int rc, const char *doing, const char *path,
                       rc_status *st) {
  int code = rc & 0xff;
  if (code != SQLITE_FULL && code != SQLITE_IOERR) return false;
  const char *msg = db ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
  const char *os = rc_store_write_cause(db, path);
  *st = rc_diag_fail(diag, RC_ERR_WRITE, "%s while %s %s: %s%s%s%s",
                     code == SQLITE_FULL ? "disk full" : "write error", doing, path, msg,
                     os[0] ? " (" : "", os, os[0] ? ")" : "");
  return true;
}

rc_status rc_sql_fail(rc_diag *diag, sqlite3 *db, int rc, const char *doing, const char *path) {
  const char *msg = db ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
  rc_status st;
  /* a write that failed: exit 1, with the system's error */
  if (rc_sql_write_fail(diag, db, rc, doing, path, &st)) return st;
  switch (rc & 0xff) {
    case SQLITE_NOMEM:
      return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory while %s %s", doing, path);
    case SQLITE_NOTADB:
      return rc_diag_fail(diag, RC_ERR_IO, "%s is not a railcal results database (not an SQLite file)",
                     path);
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      return rc_diag_fail(diag, RC_ERR_IO, "%s is locked by another process while %s it: %s", path,
                     doing, msg);
    default:
      return rc_diag_fail(diag, RC_ERR_IO, "error while %s %s: %s", doing, path, msg);
  }
}

/* roll back the open transaction, if any */
void rc_rollback(sqlite3 *db) {
  if (db && !sqlite3_get_autocommit(db)) sqlite3_exec(db, "ROLLBACK", NULL, NULL, NULL);
}

/* NaN is stored as NULL */
int rc_bind_real(sqlite3_stmt *q, int col, double v) {
  return isnan(v) ? sqlite3_bind_null(q, col) : sqlite3_bind_double(q, col, v);
}

/* NULL is read as NaN */
double rc_column_real(sqlite3_stmt *q, int col) {
  return sqlite3_column_type(q, col) == SQLITE_NULL ? NAN : sqlite3_column_double(q, col);
}

/* the first column of the first row of sql; *is_null when it is NULL */
int rc_query_int(sqlite3 *db, const char *sql, sqlite3_int64 *v, bool *is_null) {
  sqlite3_stmt *q = NULL;
  int rc = sqlite3_prepare_v2(db, sql, -1, &q, NULL);
  if (rc != SQLITE_OK) goto cleanup;
  rc = sqlite3_step(q);
  if (rc != SQLITE_ROW) goto cleanup;
  *v = sqlite3_column_int64(q, 0);
  if (is_null) *is_null = sqlite3_column_type(q, 0) == SQLITE_NULL;
  rc = SQLITE_OK;
cleanup:
  sqlite3_finalize(q);
  return rc;
}

/* text or "" for NULL, for comparisons */
const char *rc_or_empty(const char *t) {
  return t ? t : "";
}

/* a store object holding path and the run's range and keys, no connection yet */
rc_status rc_store_new(const char *path, const rc_run_meta *m, rc_store **out,
                              rc_diag *diag) {
  rc_status st = RC_OK;
  rc_store *s = calloc(1, sizeof *s);
  if (s) s->lock_fd = -1;
  if (!s || !(s->path = strdup(path))) goto nomem;
  s->first = m->first;
  s->end = m->end;
  s->keep = m->keep;
  if (m->keep == RC_KEEP_FAILURES &&
      (!(s->tally = rc_tally_new(m->n_inputs, m->bin_lo, m->bin_hi)) ||
       !(s->next = rc_tally_new(m->n_inputs, m->bin_lo, m->bin_hi))))
    goto nomem;
  for (int j = 0; j < m->n_inputs; j++) {
    if (!(s->input_key[j] = strdup(m->input_key[j]))) goto nomem;
    s->n_inputs = j + 1;
  }
  goto cleanup;
nomem:
  st = rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory opening %s", path);
  rc_store_close(s);
  s = NULL;
cleanup:
  *out = s;
  return st;
}

/* ---- the writer's lock ----
 *
 * One process writes a database at a time: the writer holds a POSIX write lock
 * on one byte far beyond the bytes SQLite locks (so it never meets SQLite's own
 * locking), for as long as its store is open. The kernel drops it when the
 * process dies, so a killed sweep never blocks its --resume, and F_GETLK names
 * the holder's pid. POSIX locks belong to the process: the descriptor stays open
 * until after the SQLite connection is closed (closing any descriptor of the file
 * would drop it), and a process holds one descriptor per file, counted, so that
 * a second store of the same file in the same process (a tune's --db and its
 * rare-event tables) shares the first's lock instead of dropping it when it
 * closes its own. SQLite drops it too whenever it unlocks the whole file,
 * which a connection does between transactions until the file is in WAL mode
 * (a WAL connection keeps a shared lock for as long as it is open): the
 * opener of a new file renews the lock once it is in WAL mode
 * (rc_lock_renew). */
#define RC_STORE_LOCK_BYTE ((off_t)1 << 40)
#define RC_LOCKS_MAX 64

/* the locks this process holds: one descriptor per file. A child of fork()
 * inherits the table but not the locks: an entry counts for its pid only */
typedef struct rc_lock_held {
  pid_t pid; /* the process that holds it */
  dev_t dev;
  ino_t ino;
  int fd;    /* holds the lock */
  int refs;  /* rc_lock_take / rc_reader_lock calls not yet dropped */
  bool write;
} rc_lock_held;

static rc_lock_held rc_locks[RC_LOCKS_MAX];
static int rc_n_locks;
static pthread_mutex_t rc_locks_mutex = PTHREAD_MUTEX_INITIALIZER;

/* the entry of the file fd is open on (or of dev/ino), or NULL; under the mutex */
static rc_lock_held *rc_lock_find(dev_t dev, ino_t ino) {
  pid_t me = getpid();
  for (int k = 0; k < rc_n_locks; k++)
    if (rc_locks[k].pid == me && rc_locks[k].dev == dev && rc_locks[k].ino == ino)
      return &rc_locks[k];
  return NULL;
}

/* a new entry for fd's lock (false: the table is full); under the mutex */
static bool rc_lock_add(int fd, const struct stat *sb, bool write) {
  if (rc_n_locks == RC_LOCKS_MAX) return false;
  rc_locks[rc_n_locks++] = (rc_lock_held){getpid(), sb->st_dev, sb->st_ino, fd, 1, write};
  return true;
}

void rc_lock_drop(int fd) {
  if (fd < 0) return;
  pthread_mutex_lock(&rc_locks_mutex);
  int k = 0;
  pid_t me = getpid();
  while (k < rc_n_locks && (rc_locks[k].fd != fd || rc_locks[k].pid != me)) k++;
  bool last = k == rc_n_locks || --rc_locks[k].refs == 0;
  if (k < rc_n_locks && last) rc_locks[k] = rc_locks[--rc_n_locks];
  pthread_mutex_unlock(&rc_locks_mutex);
  if (last) close(fd);
}

/* the write lock on fd's byte (0, else -1 with errno) */
static int rc_lock_set(int fd) {
  struct flock fl = {.l_type = F_WRLCK, .l_whence = SEEK_SET, .l_start = RC_STORE_LOCK_BYTE,
                     .l_len = 1};
  return fcntl(fd, F_SETLK, &fl);
}

/* the lock on fd refused with errno err: who holds it. The advice fits every
 * command that takes the lock (batch, cycle, rare, tune --db, merge): run it
 * again once the other is done, which then says what it finds (a resume
 * continues, a new file is refused as existing) */
static rc_status rc_lock_refused(int fd, int err, const char *path, rc_diag *diag) {
  struct flock q = {.l_type = F_WRLCK, .l_whence = SEEK_SET, .l_start = RC_STORE_LOCK_BYTE,
                    .l_len = 1};
  long pid = fcntl(fd, F_GETLK, &q) == 0 && q.l_type != F_UNLCK ? (long)q.l_pid : 0;
  if (err == EACCES || err == EAGAIN) {
    if (pid > 0 && q.l_type == F_RDLCK)
      return rc_diag_fail(diag, RC_ERR_IO,
                     "%s is being read by a railcal process without write access to it (pid %ld, "
                     "an export, report or merge): wait for it to finish, then run this "
                     "command again",
                     path, pid);
    if (pid > 0)
      return rc_diag_fail(diag, RC_ERR_IO,
                     "%s is being written by another railcal process (pid %ld): wait for it "
                     "to finish or stop it, then run this command again",
                     path, pid);
    return rc_diag_fail(diag, RC_ERR_IO,
                        "%s is being written by another railcal process: wait for it to finish "
                        "or stop it, then run this command again",
                        path);
  }
  return rc_diag_fail(diag, RC_ERR_IO, "cannot lock results database %s: %s", path, strerror(err));
}

rc_status rc_lock_take(const char *path, int *fd_out, rc_diag *diag) {
  *fd_out = -1;
  struct stat sb;
  /* this process holds it already: the same lock, counted (no descriptor is
   * opened: closing it would drop the lock) */
  if (stat(path, &sb) == 0) {
    pthread_mutex_lock(&rc_locks_mutex);
    rc_lock_held *h = rc_lock_find(sb.st_dev, sb.st_ino);
    if (h && h->write) {
      h->refs++;
      *fd_out = h->fd;
    }
    bool reading = h && !h->write;
    pthread_mutex_unlock(&rc_locks_mutex);
    if (reading)
      return rc_diag_fail(diag, RC_ERR_IO,
                          "%s is being read by this railcal process without write access to "
                          "it, and cannot be written meanwhile",
                          path);
    if (*fd_out >= 0) return RC_OK;
  }
  int fd = open(path, O_RDWR | O_CLOEXEC);
  if (fd < 0 || fstat(fd, &sb) != 0) {
    int err = errno;
    if (fd >= 0) close(fd);
    return rc_diag_fail(diag, RC_ERR_IO, "cannot open results database %s: %s", path,
                   strerror(err));
  }
  if (rc_lock_set(fd) == 0) {
    pthread_mutex_lock(&rc_locks_mutex);
    bool added = rc_lock_add(fd, &sb, true);
    pthread_mutex_unlock(&rc_locks_mutex);
    if (!added) {
      close(fd);
      return rc_diag_fail(diag, RC_ERR_IO, "cannot lock results database %s: this process "
                          "holds %d locks already", path, RC_LOCKS_MAX);
    }
    *fd_out = fd;
    return RC_OK;
  }
  rc_status st = rc_lock_refused(fd, errno, path, diag);
  close(fd);
  return st;
}

rc_status rc_lock_renew(int fd, const char *path, rc_diag *diag) {
  if (fd < 0 || rc_lock_set(fd) == 0) return RC_OK;
  return rc_lock_refused(fd, errno, path, diag);
}

/* ---- reading with read permission only ----
 *
 * SQLite reads a WAL database only with its -shm beside it, which it creates if
 * it can (and a read-only connection then leaves -shm and -wal behind, owned by
 * the reader). A reader that may not write the file or its directory therefore
 * opens it as immutable (no -shm, no locks) when that is safe: the file is in
 * WAL mode, no -wal or -shm is beside it (no connection is open, a finished
 * sweep's checkpoint removed them) and no railcal writer holds its lock. For as
 * long as it reads it holds a read lock on the writer's byte, so a sweep that
 * resumes the file meanwhile is refused instead of changing pages under it.
 * With a -wal beside it (a sweep running, or one that was killed) it opens the
 * file read-only as before: SQLite then reads through the existing -shm. */

/* dir is the directory of path */
static void rc_dir_of(const char *path, char *dir, size_t n) {
  const char *slash = strrchr(path, '/');
  if (!slash) snprintf(dir, n, ".");
  else if (slash == path) snprintf(dir, n, "/");
  else snprintf(dir, n, "%.*s", (int)(slash - path), path);
}

/* path + suffix exists (as anything) */
static bool rc_beside_exists(const char *path, const char *suffix) {
  char name[4200];
  struct stat sb;
  snprintf(name, sizeof name, "%s%s", path, suffix);
  return lstat(name, &sb) == 0;
}

/* the file's header says SQLite, WAL mode (read and write versions 2) */
static bool rc_header_wal(int fd) {
  unsigned char h[20];
  if (pread(fd, h, sizeof h, 0) != (ssize_t)sizeof h) return false;
  return memcmp(h, "SQLite format 3", 16) == 0 && h[18] == 2 && h[19] == 2;
}

/* the reader's lock lives as long as the connection: SQLite calls this when it
 * closes the connection (after closing the database file) */
static void rc_reader_lock_drop(void *fd) { rc_lock_drop((int)(intptr_t)fd); }

static void rc_reader_lock_fn(sqlite3_context *c, int n, sqlite3_value **v) {
  (void)n;
  (void)v;
  sqlite3_result_null(c);
}

/* a read lock on the writer's byte when an immutable open is safe, else -1;
 * a second reader of the file in this process shares the first's (counted) */
static int rc_reader_lock(const char *path) {
  /* a -wal beside it: a connection is open (perhaps this process's writer,
   * whose lock a read lock of ours would replace) */
  if (rc_beside_exists(path, "-wal") || rc_beside_exists(path, "-shm")) return -1;
  struct stat sb;
  int shared = -1;
  if (stat(path, &sb) != 0) return -1;
  pthread_mutex_lock(&rc_locks_mutex);
  rc_lock_held *h = rc_lock_find(sb.st_dev, sb.st_ino);
  if (h && !h->write) {
    h->refs++;
    shared = h->fd;
  }
  pthread_mutex_unlock(&rc_locks_mutex);
  if (shared >= 0 || h) return shared;
  int fd = open(path, O_RDONLY | O_CLOEXEC);
  if (fd < 0) return -1;
  struct flock fl = {.l_type = F_RDLCK, .l_whence = SEEK_SET, .l_start = RC_STORE_LOCK_BYTE,
                     .l_len = 1};
  /* the lock, then the files beside it again: a writer that opens after this
   * check finds the lock taken */
  bool added = false;
  if (fstat(fd, &sb) == 0 && rc_header_wal(fd) && fcntl(fd, F_SETLK, &fl) == 0 &&
      !rc_beside_exists(path, "-wal") && !rc_beside_exists(path, "-shm")) {
    pthread_mutex_lock(&rc_locks_mutex);
    added = rc_lock_add(fd, &sb, false);
    pthread_mutex_unlock(&rc_locks_mutex);
  }
  if (added) return fd;
  close(fd);
  return -1;
}

/* "file:" URI of path with immutable=1, or NULL without memory */
static char *rc_immutable_uri(const char *path) {
  static const char hex[] = "0123456789ABCDEF";
  size_t n = strlen(path);
  char *uri = malloc(3 * n + 32);
  if (!uri) return NULL;
  /* an absolute path gets an empty authority, so that "//x" stays a path */
  char *o = uri + sprintf(uri, path[0] == '/' ? "file://" : "file:");
  for (const unsigned char *c = (const unsigned char *)path; *c; c++) {
    if ((*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') || (*c >= '0' && *c <= '9') ||
        strchr("/._-~", *c)) {
      *o++ = (char)*c;
    } else {
      *o++ = '%';
      *o++ = hex[*c >> 4];
      *o++ = hex[*c & 15];
    }
  }
  strcpy(o, "?immutable=1");
  return uri;
}

/* open path for reading only: immutable when safe (above), else read-only */
static int rc_open_reader(const char *path, sqlite3 **db) {
  int fd = rc_reader_lock(path);
  if (fd < 0)
    return sqlite3_open_v2(path, db, SQLITE_OPEN_READONLY | SQLITE_OPEN_NOMUTEX, NULL);
  char *uri = rc_immutable_uri(path);
  int rc = uri ? sqlite3_open_v2(uri, db, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI |
                                              SQLITE_OPEN_NOMUTEX, NULL)
               : SQLITE_NOMEM;
  free(uri);
  /* the lock's descriptor goes with the connection (or now, if none) */
  if (rc == SQLITE_OK)
    rc = sqlite3_create_function_v2(*db, "railcal_reader_lock", 0, SQLITE_UTF8,
                                    (void *)(intptr_t)fd, rc_reader_lock_fn, NULL, NULL,
                                    rc_reader_lock_drop);
  else
    rc_lock_drop(fd);
  return rc;
}

/* a read refused for want of write access: what SQLite needs, and what to do */
static rc_status rc_read_refused(sqlite3 *db, int rc, const char *path, rc_diag *diag) {
  char dir[4096];
  rc_dir_of(path, dir, sizeof dir);
  bool wal = rc_beside_exists(path, "-wal");
  return rc_diag_fail(
      diag, RC_ERR_IO,
      "cannot read results database %s with read permission only: %s (%s): %s; %s", path,
      wal ? "a -wal file is beside it (a sweep is writing it, or one was stopped), and SQLite "
            "must then create or use its -shm"
          : "SQLite must create its -shm beside it",
      db ? sqlite3_errmsg(db) : sqlite3_errstr(rc),
      access(dir, W_OK) != 0 ? "its directory is not writable" : "the -shm is not readable",
      wal ? "once the sweep has finished (its owner can --resume a stopped one to the end) "
            "the file reads without them, or copy the file with its -wal to a writable "
            "directory"
          : "copy the file to a writable directory");
}

/* an SQLite file is railcal's, of this layout; with foreign_ok also an SQLite
 * file without any application id (a database another tool wrote) */
static rc_status rc_check_railcal(sqlite3 *db, const char *path, bool foreign_ok,
                                  rc_diag *diag) {
  sqlite3_int64 app_id = 0, schema = 0;
  int rc = rc_query_int(db, "PRAGMA application_id", &app_id, NULL);
  if (rc != SQLITE_OK) goto cleanup;
  rc = rc_query_int(db, "PRAGMA user_version", &schema, NULL);
cleanup:
  /* the first read is where a read-only open finds it cannot make the -shm */
  if (rc != SQLITE_OK && sqlite3_db_readonly(db, "main") == 1 &&
      ((rc & 0xff) == SQLITE_READONLY || (rc & 0xff) == SQLITE_CANTOPEN))
    return rc_read_refused(db, rc, path, diag);
  if (rc != SQLITE_OK) return rc_sql_fail(diag, db, rc, "reading", path);
  if (foreign_ok && app_id == 0) return RC_OK;
  /* railcal's own tune database (tune --db) has tune_run and no application id */
  sqlite3_int64 tune = 0;
  if (app_id != RC_STORE_APP_ID &&
      rc_query_int(db, "SELECT count(*) FROM sqlite_master WHERE name = 'tune_run'", &tune,
                   NULL) == SQLITE_OK &&
      tune > 0)
    return rc_diag_fail(diag, RC_ERR_IO,
                        "%s is a railcal tune database (tune --db), not a sweep's results: "
                        "continue it with railcal tune ... --db %s --resume, read it with "
                        "railcal report",
                        path, path);
  if (app_id != RC_STORE_APP_ID)
    return rc_diag_fail(diag, RC_ERR_IO,
                   "%s is not a railcal results database (an SQLite file without railcal's "
                   "application id)",
                   path);
  if (schema != RC_STORE_SCHEMA)
    return rc_diag_fail(diag, RC_ERR_IO,
                   "%s has results layout %lld, this railcal reads layout %d: use the railcal "
                   "version that wrote it",
                   path, (long long)schema, RC_STORE_SCHEMA);
  return RC_OK;
}

/* open path with railcal's settings: a busy timeout, and for writing WAL mode and
 * synchronous=NORMAL. A file that existed before must be a railcal database. */
rc_status rc_store_open_db(const char *path, bool fresh, bool writable, bool foreign_ok,
                           sqlite3 **out, rc_diag *diag) {
  rc_status st = RC_OK;
  sqlite3 *db = NULL;
  sqlite3_stmt *q = NULL;
  struct stat sb;
  int rc = SQLITE_OK;

  /* a clear word for a missing file or a directory */
  if (!fresh && stat(path, &sb) != 0) {
    st = rc_diag_fail(diag, RC_ERR_IO, "cannot open results database %s: %s", path, strerror(errno));
    goto cleanup;
  }
  if (!fresh && S_ISDIR(sb.st_mode)) {
    st = rc_diag_fail(diag, RC_ERR_IO, "cannot open results database %s: it is a directory", path);
    goto cleanup;
  }
  if (!fresh && !S_ISREG(sb.st_mode)) {
    st = rc_diag_fail(diag, RC_ERR_IO,
                 "cannot open results database %s: it is not a regular file (a device or a "
                 "pipe)",
                 path);
    goto cleanup;
  }
  /* a reader opens read-write when it may write the file and its directory
   * (query_only), so that it cleans up the WAL files when it closes last;
   * otherwise it reads with read permission only (rc_open_reader) */
  /* the real file behind any symlink: SQLite keeps its -wal and -shm beside it,
   * so that is where a reader looks for them and whose directory counts */
  char real[PATH_MAX];
  const char *file = !fresh && realpath(path, real) ? real : path;
  char dir[4096];
  rc_dir_of(file, dir, sizeof dir);
  bool rw = writable || fresh || (access(file, W_OK) == 0 && access(dir, W_OK) == 0);
  /* no mutex of its own: a store is used by one thread at a time (a sweep's
   * writer while the workers run, the caller after it joined), and each of
   * the ~30 binds of a row would otherwise lock and unlock one (a fifth of
   * the writer's instructions) */
  if (rw)
    rc = sqlite3_open_v2(path, &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOMUTEX, NULL);
  else
    rc = rc_open_reader(file, &db);
  if (rc != SQLITE_OK) goto cleanup;
  rc = sqlite3_busy_timeout(db, RC_STORE_BUSY_MS);
  if (rc != SQLITE_OK) goto cleanup;
  if (!writable) {
    rc = sqlite3_exec(db, "PRAGMA query_only = 1", NULL, NULL, NULL);
    if (rc != SQLITE_OK) goto cleanup;
  }
  if (!fresh) {
    st = rc_check_railcal(db, path, foreign_ok, diag);
    if (st != RC_OK) goto cleanup;
  }
  if (writable) {
    /* WAL: a crash loses at most the open transaction */
    rc = sqlite3_prepare_v2(db, "PRAGMA journal_mode=WAL", -1, &q, NULL);
    if (rc != SQLITE_OK) goto cleanup;
    rc = sqlite3_step(q);
    if (rc != SQLITE_ROW) goto cleanup;
    const char *mode = (const char *)sqlite3_column_text(q, 0);
    if (!mode || sqlite3_stricmp(mode, "wal") != 0) {
      st = rc_diag_fail(diag, RC_ERR_IO, "cannot put %s into WAL mode (journal mode is %s)", path,
                   mode ? mode : "unknown");
      goto cleanup;
    }
    sqlite3_finalize(q);
    q = NULL;
    rc = sqlite3_exec(db, "PRAGMA synchronous=NORMAL", NULL, NULL, NULL);
    if (rc != SQLITE_OK) goto cleanup;
    /* checkpoints every RC_STORE_WAL_BYTES of log, whatever the page size */
    sqlite3_int64 page = 0;
    rc = rc_query_int(db, "PRAGMA page_size", &page, NULL);
    if (rc != SQLITE_OK) goto cleanup;
    if (page > 0) sqlite3_wal_autocheckpoint(db, (int)(RC_STORE_WAL_BYTES / page));
  }
  rc = SQLITE_OK;
cleanup:
  if (rc != SQLITE_OK && st == RC_OK && !rw &&
      ((rc & 0xff) == SQLITE_READONLY || (rc & 0xff) == SQLITE_CANTOPEN))
    st = rc_read_refused(db, rc, path, diag);
  if (rc != SQLITE_OK && st == RC_OK) st = rc_sql_fail(diag, db, rc, "opening", path);
  sqlite3_finalize(q);
  if (st != RC_OK) {
    sqlite3_close(db);
    db = NULL;
  }
  *out = db;
  return st;
}

/* remove a database file that create made, with its WAL and shared memory */
void rc_unlink_db(const char *path) {
  static const char *const suffix[] = {"", "-wal", "-shm", "-journal"};
  size_t n = strlen(path) + 16;
  char *name = malloc(n);
  if (!name) {
    unlink(path);
    return;
  }
  for (size_t i = 0; i < sizeof suffix / sizeof suffix[0]; i++) {
    snprintf(name, n, "%s%s", path, suffix[i]);
    unlink(name);
  }
  free(name);
}

rc_keep_mode rc_store_db_keep(sqlite3 *db) {
  sqlite3_stmt *q = NULL;
  rc_keep_mode k = RC_KEEP_ALL;
  if (sqlite3_prepare_v2(db, "SELECT keep FROM run WHERE id = 1", -1, &q, NULL) == SQLITE_OK &&
      sqlite3_step(q) == SQLITE_ROW && rc_keep_lookup((const char *)sqlite3_column_text(q, 0)) ==
                                           RC_KEEP_FAILURES)
    k = RC_KEEP_FAILURES;
  sqlite3_finalize(q);
  return k;
}

/* ---- the readers open in this process ----
 *
 * A second connection to a file read as immutable would drop the first's
 * reader lock when it closes (SQLite closes its descriptor at once, holding no
 * lock of its own on an immutable file, and POSIX locks are per process). So a
 * second reader of the same file in this process (the rare-event section of a
 * report) borrows the open store's connection: rc_store_reader_db. */
#define RC_READERS_MAX 16

typedef struct rc_reader_open {
  pid_t pid; /* the process that opened it (a child of fork() must not share it) */
  dev_t dev;
  ino_t ino;
  rc_store *store;
} rc_reader_open;

static rc_reader_open rc_readers[RC_READERS_MAX];
static int rc_n_readers;

static void rc_reader_forget(const rc_store *s) {
  pthread_mutex_lock(&rc_locks_mutex);
  for (int k = 0; k < rc_n_readers; k++)
    if (rc_readers[k].store == s) rc_readers[k--] = rc_readers[--rc_n_readers];
  pthread_mutex_unlock(&rc_locks_mutex);
}

static void rc_reader_remember(rc_store *s) {
  struct stat sb;
  if (stat(s->path, &sb) != 0) return;
  pthread_mutex_lock(&rc_locks_mutex);
  if (rc_n_readers < RC_READERS_MAX)
    rc_readers[rc_n_readers++] = (rc_reader_open){getpid(), sb.st_dev, sb.st_ino, s};
  pthread_mutex_unlock(&rc_locks_mutex);
}

sqlite3 *rc_store_reader_db(const char *path) {
  struct stat sb;
  sqlite3 *db = NULL;
  if (stat(path, &sb) != 0) return NULL;
  pthread_mutex_lock(&rc_locks_mutex);
  pid_t me = getpid();
  for (int k = 0; k < rc_n_readers && !db; k++)
    if (rc_readers[k].pid == me && rc_readers[k].dev == sb.st_dev && rc_readers[k].ino == sb.st_ino)
      db = rc_readers[k].store->db;
  pthread_mutex_unlock(&rc_locks_mutex);
  return db;
}

rc_status rc_store_open_read(const char *path, bool foreign_ok, rc_store **out, rc_diag *diag) {
  rc_status st = RC_OK;
  sqlite3_stmt *q = NULL;
  rc_store *s = NULL;
  int rc = SQLITE_OK;

  *out = NULL;
  s = calloc(1, sizeof *s);
  if (s) s->lock_fd = -1;
  if (!s || !(s->path = strdup(path))) {
    free(s);
    return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory opening %s", path);
  }
  s->reader = true;
  st = rc_store_open_db(path, false, false, foreign_ok, &s->db, diag);
  if (st != RC_OK) goto cleanup;

  /* the inputs name the samples table's input columns */
  if (rc_store_has_table(s, "inputs")) {
    rc = sqlite3_prepare_v2(s->db, "SELECT key FROM inputs ORDER BY j", -1, &q, NULL);
    if (rc != SQLITE_OK) goto cleanup;
    while ((rc = sqlite3_step(q)) == SQLITE_ROW) {
      if (s->n_inputs >= RC_SPREAD_MAX) {
        st = rc_diag_fail(diag, RC_ERR_VALUE, "%s has more than %d sampled inputs", path,
                     RC_SPREAD_MAX);
        rc = SQLITE_OK;
        goto cleanup;
      }
      const char *key = (const char *)sqlite3_column_text(q, 0);
      if (!(s->input_key[s->n_inputs] = strdup(rc_or_empty(key)))) {
        rc = SQLITE_NOMEM;
        goto cleanup;
      }
      s->n_inputs++;
    }
    if (rc != SQLITE_DONE) goto cleanup;
    rc = SQLITE_OK;
  }
  if (rc_store_has_table(s, "run")) s->keep = rc_store_db_keep(s->db);
  if (rc_store_has_table(s, "samples")) {
    sqlite3_int64 count = 0;
    rc = rc_query_int(s->db,
                      s->keep == RC_KEEP_FAILURES
                          ? "SELECT coalesce(sum(\"end\" - \"first\"), 0) FROM done"
                          : "SELECT count(*) FROM samples",
                      &count, NULL);
    if (rc != SQLITE_OK) goto cleanup;
    s->n_done = (uint64_t)count;
  }
cleanup:
  if (rc != SQLITE_OK && st == RC_OK) st = rc_sql_fail(diag, s->db, rc, "reading", path);
  sqlite3_finalize(q);
  if (st != RC_OK) {
    rc_store_close(s);
    s = NULL;
  }
  if (s) rc_reader_remember(s);
  *out = s;
  return st;
}

rc_status rc_store_open_write(const char *path, rc_store **out, rc_diag *diag) {
  rc_status st = rc_store_open_read(path, false, out, diag);
  if (st != RC_OK) return st;
  /* writing needs the file and its directory (SQLite's -wal and -shm) */
  char dir[4096];
  rc_dir_of(path, dir, sizeof dir);
  const char *why = NULL;
  if (access(path, W_OK) != 0) why = strerror(errno);
  else if (access(dir, W_OK) != 0)
    why = "its directory is not writable (SQLite keeps its -wal and -shm beside it)";
  if (why || sqlite3_db_readonly((*out)->db, "main") != 0 ||
      sqlite3_exec((*out)->db, "PRAGMA query_only = 0", NULL, NULL, NULL) != SQLITE_OK) {
    rc_store_close(*out);
    *out = NULL;
    return rc_diag_fail(diag, RC_ERR_IO, "cannot write to results database %s%s%s", path,
                        why ? ": " : "", why ? why : "");
  }
  /* a writer: no reader borrows its connection, and one writer at a time */
  rc_reader_forget(*out);
  (*out)->reader = false;
  st = rc_lock_take(path, &(*out)->lock_fd, diag);
  if (st != RC_OK) {
    (*out)->reader = true; /* nothing written: closed without a checkpoint */
    rc_store_close(*out);
    *out = NULL;
  }
  return st;
}

bool rc_db_has_table(sqlite3 *db, const char *table) {
  sqlite3_stmt *q = NULL;
  bool found = false;
  if (!db || !table) return false;
  if (sqlite3_prepare_v2(db, "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = ?1", -1,
                         &q, NULL) == SQLITE_OK &&
      sqlite3_bind_text(q, 1, table, -1, SQLITE_STATIC) == SQLITE_OK)
    found = sqlite3_step(q) == SQLITE_ROW;
  sqlite3_finalize(q);
  return found;
}

bool rc_store_has_table(rc_store *s, const char *table) {
  return s && rc_db_has_table(s->db, table);
}

rc_keep_mode rc_store_keep(const rc_store *s) { return s ? s->keep : RC_KEEP_ALL; }

rc_status rc_store_set_max_pages(rc_store *s, int max_pages) {
  char sql[64];
  if (!s || !s->db || max_pages < 1) return RC_ERR_INTERNAL;
  snprintf(sql, sizeof sql, "PRAGMA max_page_count = %d", max_pages);
  return sqlite3_exec(s->db, sql, NULL, NULL, NULL) == SQLITE_OK ? RC_OK : RC_ERR_IO;
}

void rc_store_close(rc_store *s) {
  if (!s) return;
  rc_reader_forget(s);
  sqlite3_finalize(s->insert);
  sqlite3_finalize(s->insert_batch);
  sqlite3_finalize(s->last);
  if (s->db && s->reader) {
    /* a reader leaves the WAL to the writer (it may still be running) */
    sqlite3_close(s->db);
  } else if (s->db) {
    /* fold the WAL into the database file, then close */
    rc_rollback(s->db);
    sqlite3_wal_checkpoint_v2(s->db, NULL, SQLITE_CHECKPOINT_TRUNCATE, NULL, NULL);
    sqlite3_close(s->db);
  }
  /* the lock goes last: closing its descriptor drops every lock of this process
   * on the file, SQLite's too */
  rc_lock_drop(s->lock_fd);
  for (int j = 0; j < s->n_inputs; j++) free(s->input_key[j]);
  rc_tally_free(s->tally);
  rc_tally_free(s->next);
  free(s->path);
  free(s);
}

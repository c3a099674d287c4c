/* rc_store_impl.h - private to results/: the store object and the SQLite helpers
 * that the store's files (rc_store_*.c), the merge and the tune tables share. No
 * file outside results/ includes it: the public face is results/rc_store.h. */
#ifndef RC_STORE_IMPL_H
#define RC_STORE_IMPL_H

#include <sqlite3.h>
#include <stdbool.h>
#include <stdint.h>

#include "results/rc_store.h"

#if defined(__GNUC__)
#define RC_PRINTF_(f, a) __attribute__((format(printf, f, a)))
#else
#define RC_PRINTF_(f, a)
#endif

/* "rcal" in the SQLite header: the file is a railcal results database */
#define RC_STORE_APP_ID 0x7263616c
/* layout of the tables (user_version); change it whenever a table changes */
#define RC_STORE_SCHEMA 1
/* the page size of a new sweep database [bytes]: a 2048-row batch of the
 * shipped sweep is 32 pages of 16 KiB instead of 128 of 4 KiB, and the WAL
 * writes and the checkpoints' copies are a system call per page (half the
 * writer's CPU at 4 KiB). The file format does not change: SQLite reads any
 * page size, and a database made before keeps its 4 KiB */
#define RC_STORE_PAGE_SIZE 16384
/* the WAL is folded into the database once it holds this many bytes (SQLite's
 * default, 1000 pages of 4 KiB, whatever the page size) */
#define RC_STORE_WAL_BYTES 4096000
/* the current time as ISO 8601 UTC, in SQL */
#define RC_STORE_NOW "strftime('%Y-%m-%dT%H:%M:%SZ', 'now')"

/* the metric columns of the samples table, in output order, from the one list */
#define RC_METRIC_ONE_(field, unit, text) +1
#define RC_N_METRICS (0 RC_RESULT_METRICS(RC_METRIC_ONE_))
extern const char *const rc_store_metric_names[RC_N_METRICS];

struct rc_store {
  sqlite3 *db;
  char *path;
  sqlite3_stmt *insert;  /* one sample row, prepared once */
  sqlite3_stmt *insert_batch; /* the pending batch from RC_BATCH_TABLE, prepared once */
  const rc_sample_row *pending; /* the rows insert_batch writes (rc_store_batch.c) */
  size_t n_pending;
  rc_store_put_fn each;  /* called for each pending row as it is read, or NULL */
  void *each_user;
  sqlite3_stmt *last;    /* the highest committed index, prepared once */
  uint64_t first, end;   /* the run's samples [first, end) */
  uint64_t n_done;       /* committed samples: [first, first + n_done) */
  int n_inputs;
  char *input_key[RC_SPREAD_MAX];
  bool reader;           /* opened by rc_store_open_read: query_only, no checkpoint */
  int lock_fd;           /* holds the writer's lock (rc_lock_take), -1 for none */
  rc_keep_mode keep;
  rc_tally *tally;       /* --keep failures: the committed tally */
  rc_tally *next;        /* and the one being written */
};

/* ---- opening (rc_store_open.c) ---- */

/* the one opener of railcal's database files: the sweep tables and the tune
 * tables (results/rc_tune_store.h). Opens path with a busy timeout, and for
 * writing in WAL mode with synchronous=NORMAL. fresh: a file just made (empty);
 * otherwise it must exist and be a railcal results database or, with foreign_ok,
 * any SQLite file without an application id. Errors name the file (RC_ERR_IO;
 * "not an SQLite file", a directory, a missing file, a foreign layout). */
rc_status rc_store_open_db(const char *path, bool fresh, bool writable, bool foreign_ok,
                           sqlite3 **out, rc_diag *diag);

/* a store object holding path and the run's range and keys, no connection yet */
rc_status rc_store_new(const char *path, const rc_run_meta *m, rc_store **out, rc_diag *diag);

/* take the writer's lock on path: *fd_out holds it until rc_lock_drop. A
 * second take of a file this process holds already shares that lock (the same
 * descriptor, counted); a file another process writes or reads as immutable is
 * refused (RC_ERR_IO) naming its pid */
rc_status rc_lock_take(const char *path, int *fd_out, rc_diag *diag);

/* take fd's lock again (a new file's SQLite connection unlocked the whole file
 * before it was in WAL mode, which drops it): refused like rc_lock_take when
 * another process took it meanwhile; fd -1: nothing */
rc_status rc_lock_renew(int fd, const char *path, rc_diag *diag);

/* give back a lock of rc_lock_take (-1: none); the last one closes it. Close
 * the SQLite connections of the file first */
void rc_lock_drop(int fd);

/* the connection of a store open for reading in this process (rc_store_open_read)
 * on the file path names, or NULL: a second reader of that file uses it rather
 * than a second connection (whose close would drop the reader's lock) */
sqlite3 *rc_store_reader_db(const char *path);

/* remove a database file with its WAL, shared memory and journal */
void rc_unlink_db(const char *path);

/* the keep mode of an open database's run (all when it does not say) */
rc_keep_mode rc_store_db_keep(sqlite3 *db);

/* the system's error text of SQLite's last failed write on db: its errno, or for
 * a full disk SQLite does not attribute (tmpfs) ENOSPC's when the file system of
 * path has no room left; "" when neither */
const char *rc_store_write_cause(sqlite3 *db, const char *path);

/* an SQLite failure while `doing` something to path as a message: a full disk or
 * an I/O error is RC_ERR_WRITE (exit 1) with the system's error text */
rc_status rc_sql_fail(rc_diag *diag, sqlite3 *db, int rc, const char *doing, const char *path);

/* *st = the RC_ERR_WRITE of a full disk or an I/O error (rc) while `doing`
 * something to path, true; false for any other failure */
bool rc_sql_write_fail(rc_diag *diag, sqlite3 *db, int rc, const char *doing, const char *path,
                       rc_status *st);

/* roll back the open transaction, if any */
void rc_rollback(sqlite3 *db);
/* NaN is stored as NULL */
int rc_bind_real(sqlite3_stmt *q, int col, double v);
/* NULL is read as NaN */
double rc_column_real(sqlite3_stmt *q, int col);
/* the first column of the first row of sql; *is_null when it is NULL */
int rc_query_int(sqlite3 *db, const char *sql, sqlite3_int64 *v, bool *is_null);
/* text or "" for NULL, for comparisons */
const char *rc_or_empty(const char *t);
/* the database has a table (not a view) of this name */
bool rc_db_has_table(sqlite3 *db, const char *table);

/* ---- create (rc_store_create.c) ---- */

/* what create and resume need of a run's metadata */
rc_status rc_meta_check(const rc_run_meta *m, rc_diag *diag);
/* the statements an appending store reuses */
rc_status rc_prepare(rc_store *s, rc_diag *diag);

/* a new database file of any kind (a sweep's, a tune's --db, a rare estimate's)
 * is made all or nothing: refused when an old -wal or -shm is beside path,
 * built whole under a private name beside it (rc_tmp_make), locked and linked
 * into place only if nothing is there (rc_tmp_link), the private name removed
 * (rc_unlink_db) in any case. A kill leaves no file at path (the hidden private
 * file at most), and of two processes creating the same path one gets it */

/* the private name beside path that a new database is built under:
 * "<dir>/.<name>.<tag>-<pid>" (malloc'ed; NULL: out of memory) */
char *rc_tmp_name(const char *path, const char *tag);

/* refused (RC_ERR_IO) when a -wal or -shm is beside path, which does not exist:
 * the log of a deleted database that SQLite would replay into the new one. The
 * message names the files and how to go on (remove them, or another option:
 * "--out", "--db") */
rc_status rc_check_leftover_log(const char *path, const char *option, rc_diag *diag);

/* *tmp (malloc'ed) = rc_tmp_name(path, tag), made new and empty (a leftover of
 * a killed process with this pid removed first). Errors name path, after what:
 * the kind of file with a space ("results database "), or "" */
rc_status rc_tmp_make(const char *path, const char *tag, const char *what, char **tmp,
                      rc_diag *diag);

/* the complete private file tmp, locked (*lock_fd, rc_lock_take), linked to
 * path: a link never replaces. *lost: something is at path already (RC_OK, no
 * lock held, *lock_fd -1); else path is the new file, locked. Errors as
 * rc_tmp_make's */
rc_status rc_tmp_link(const char *tmp, const char *path, const char *what, int *lock_fd,
                      bool *lost, rc_diag *diag);

/* ---- the pending batch as a table (rc_store_batch.c) ---- */

/* the virtual table of s->pending[0, n_pending): idx, the inputs, outcome and
 * the metrics in the samples table's order, values as rc_bind_row binds them */
#define RC_BATCH_TABLE "railcal_pending_rows"
/* the rows a batch has, for SQLite's plan */
#define RC_BATCH_ROWS_HINT 2048
/* register it on s's connection (an SQLite code) */
int rc_store_batch_register(rc_store *s);

/* ---- the tally tables (rc_store_append.c) ---- */

/* read the tally tables of an open database into a new tally (*out, free with
 * rc_tally_free) */
rc_status rc_store_load_tally(sqlite3 *db, const char *path, rc_tally **out, rc_diag *diag);
/* write now's rows that differ from before (NULL: all nonzero rows) inside the
 * caller's transaction (an SQLite code) */
int rc_store_write_tally(sqlite3 *db, const char *const *keys, const rc_tally *now,
                         const rc_tally *before);

#endif

/* rc_store_export.c - a table of a railcal database as CSV (RFC 4180), streamed
 * in sample order or as written. */
#include "results/rc_store.h"
#include "results/rc_store_impl.h"

#include <errno.h>
#include <signal.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sqlite3.h>

/* one text field (RFC 4180): quoted when it holds a comma, a quote or a line break */
static void rc_csv_text(FILE *out, const char *t) {
  if (!t) return;
  if (!strpbrk(t, ",\"\r\n")) {
    fputs(t, out);
    return;
  }
  fputc('"', out);
  for (; *t; t++) {
    if (*t == '"') fputc('"', out);
    fputc(*t, out);
  }
  fputc('"', out);
}

/* one field of a result row: integers as such, reals with %.17g, NULL empty */
static void rc_csv_value(FILE *out, sqlite3_stmt *q, int col) {
  switch (sqlite3_column_type(q, col)) {
    case SQLITE_NULL:
      break;
    case SQLITE_INTEGER:
      fprintf(out, "%lld", (long long)sqlite3_column_int64(q, col));
      break;
    case SQLITE_FLOAT: {
      double v = sqlite3_column_double(q, col);
      if (!isnan(v)) fprintf(out, "%.17g", v);
      break;
    }
    case SQLITE_BLOB: { /* the tally's exact sums: hex, as SQL's hex() */
      const unsigned char *b = sqlite3_column_blob(q, col);
      int n = sqlite3_column_bytes(q, col);
      for (int i = 0; i < n && b; i++) fprintf(out, "%02X", b[i]);
      break;
    }
    default:
      rc_csv_text(out, (const char *)sqlite3_column_text(q, col));
      break;
  }
}

/* "SELECT * FROM table ORDER BY <its primary key columns>" (sqlite3_mprintf'ed) */
static int rc_pk_order_sql(sqlite3 *db, const char *table, char **sql) {
  sqlite3_stmt *q = NULL;
  *sql = NULL;
  int rc = sqlite3_prepare_v2(db, "SELECT name FROM pragma_table_info(?1) WHERE pk > 0 ORDER BY pk",
                              -1, &q, NULL);
  if (rc == SQLITE_OK) rc = sqlite3_bind_text(q, 1, table, -1, SQLITE_STATIC);
  char *s = rc == SQLITE_OK ? sqlite3_mprintf("SELECT * FROM \"%w\"", table) : NULL;
  int k = 0;
  while (rc == SQLITE_OK && s && (rc = sqlite3_step(q)) == SQLITE_ROW) {
    char *t = sqlite3_mprintf("%s%s\"%w\"", s, k++ ? ", " : " ORDER BY ",
                              (const char *)sqlite3_column_text(q, 0));
    sqlite3_free(s);
    s = t;
    rc = SQLITE_OK;
  }
  if (rc == SQLITE_DONE) rc = SQLITE_OK;
  sqlite3_finalize(q);
  if (rc == SQLITE_OK && !s) rc = SQLITE_NOMEM;
  if (rc != SQLITE_OK) sqlite3_free(s);
  else *sql = s;
  return rc;
}

/* open a sweep's database, or a tuning's or a rare-event estimate's (no
 * application id; tune_ tables, see results/rc_tune_store.h, or rare_ tables,
 * see results/rc_rare_store.h), read-only; else the sweep opener's refusal */
static rc_status rc_export_open(const char *path, sqlite3 **db, rc_diag *diag) {
  rc_status st = rc_store_open_db(path, false, false, false, db, diag);
  if (st != RC_ERR_IO || *db != NULL) return st;
  rc_diag first = *diag;
  st = rc_store_open_db(path, false, false, true, db, diag);
  sqlite3_int64 tune = 0;
  if (st == RC_OK &&
      (rc_query_int(*db, "SELECT count(*) FROM sqlite_master WHERE type = 'table' AND (name "
                         "LIKE 'tune\\_%' ESCAPE '\\' OR name LIKE 'rare\\_%' ESCAPE '\\')",
                    &tune, NULL) != SQLITE_OK ||
       tune == 0)) {
    *diag = first;
    st = RC_ERR_IO;
  } else if (st != RC_OK) {
    *diag = first;
  }
  return st;
}

/* the table is in the file (*view: it is a view); else RC_ERR_VALUE naming the
 * tables it has (defaulted: no table was asked for, samples was assumed) */
static rc_status rc_export_find(sqlite3 *db, const char *path, const char *table, bool defaulted,
                                bool *view, rc_diag *diag) {
  sqlite3_stmt *q = NULL;
  char names[1024] = "";
  bool found = false;
  int rc = sqlite3_prepare_v2(db, "SELECT name, type FROM sqlite_master WHERE type IN ('table', "
                              "'view') AND name NOT LIKE 'sqlite_%' ORDER BY name", -1, &q, NULL);
  while (rc == SQLITE_OK && (rc = sqlite3_step(q)) == SQLITE_ROW) {
    const char *nm = (const char *)sqlite3_column_text(q, 0);
    const char *ty = (const char *)sqlite3_column_text(q, 1);
    rc = SQLITE_OK;
    if (!nm) continue;
    if (strcmp(nm, table) == 0) {
      found = true;
      *view = ty && strcmp(ty, "view") == 0; /* in its own order */
    }
    size_t len = strlen(names);
    snprintf(names + len, sizeof names - len, "%s%s", len ? ", " : "", nm);
  }
  sqlite3_finalize(q);
  if (rc != SQLITE_DONE) return rc_sql_fail(diag, db, rc, "exporting", path);
  if (found) return RC_OK;
  if (defaulted)
    return rc_diag_fail(diag, RC_ERR_VALUE, "%s has no samples table (the default: it holds no "
                        "sweep); name the table to export with --table, one of: %s", path,
                        names[0] ? names : "none");
  return rc_diag_fail(diag, RC_ERR_VALUE, "%s has no table \"%s\" to export; its tables: %s", path,
                      table, names[0] ? names : "none");
}

/* the table's columns as stored, in their order (the samples table holds only
 * what a sample is: idx, inputs, outcome, metrics); rows in sample order or as
 * written (an SQLite code) */
static int rc_export_prepare(sqlite3 *db, const char *table, bool view, sqlite3_stmt **q) {
  char *own = NULL;
  const char *sql;
  bool known = strcmp(table, "samples") == 0 || strcmp(table, "summary") == 0;
  if (strcmp(table, "samples") == 0)
    sql = "SELECT * FROM samples ORDER BY idx";
  else if (strcmp(table, "summary") == 0)
    sql = "SELECT section, name, stat, value, text FROM summary ORDER BY rowid";
  else if (view)
    sql = own = sqlite3_mprintf("SELECT * FROM \"%w\"", table);
  else
    sql = own = sqlite3_mprintf("SELECT * FROM \"%w\" ORDER BY rowid", table);
  if (!sql) return SQLITE_NOMEM;
  int rc = sqlite3_prepare_v2(db, sql, -1, q, NULL);
  sqlite3_free(own);
  own = NULL;
  if (rc != SQLITE_OK && !known) {
    /* a WITHOUT ROWID table (the tally_* of --keep failures): its primary key order */
    rc = rc_pk_order_sql(db, table, &own);
    if (rc == SQLITE_OK) rc = sqlite3_prepare_v2(db, own, -1, q, NULL);
    sqlite3_free(own);
  }
  return rc;
}

/* the header and every row of q as CSV; a failed write is RC_ERR_IO */
/* the rows between two calls of a progress callback */
#define RC_EXPORT_TICK_ROWS 4096

/* the table's row count for a progress line (0 when it cannot be counted) */
static uint64_t rc_export_count(sqlite3 *db, const char *table) {
  char *sql = sqlite3_mprintf("SELECT count(*) FROM \"%w\"", table);
  sqlite3_stmt *q = NULL;
  uint64_t n = 0;
  if (sql && sqlite3_prepare_v2(db, sql, -1, &q, NULL) == SQLITE_OK &&
      sqlite3_step(q) == SQLITE_ROW)
    n = (uint64_t)sqlite3_column_int64(q, 0);
  sqlite3_finalize(q);
  sqlite3_free(sql);
  return n;
}

static rc_status rc_export_rows(sqlite3 *db, sqlite3_stmt *q, const char *path, bool header,
                                FILE *out, rc_rows_fn fn, void *user, uint64_t total,
                                const volatile sig_atomic_t *stop, rc_diag *diag) {
  int n = sqlite3_column_count(q), rc;
  if (header) {
    for (int c = 0; c < n; c++) {
      if (c) fputc(',', out);
      rc_csv_text(out, sqlite3_column_name(q, c));
    }
    fputc('\n', out);
  }
  /* stream the rows: a sweep's table does not fit in memory */
  errno = 0;
  uint64_t rows = 0;
  while ((rc = sqlite3_step(q)) == SQLITE_ROW) {
    /* a stop asked for (Ctrl-C): the rows written so far, no more */
    if (stop && *stop) return RC_OK;
    for (int c = 0; c < n; c++) {
      if (c) fputc(',', out);
      rc_csv_value(out, q, c);
    }
    if (fputc('\n', out) == EOF || ferror(out)) break;
    if (fn && ++rows % RC_EXPORT_TICK_ROWS == 0) fn(user, rows, total > rows ? total : rows);
  }
  if (fn && rc == SQLITE_DONE && !ferror(out)) fn(user, rows, total > rows ? total : rows);
  if (ferror(out))
    return rc_diag_fail(diag, RC_ERR_IO, "cannot write the CSV export of %s: %s", path,
                        errno ? strerror(errno) : "write error");
  if (rc != SQLITE_DONE) return rc_sql_fail(diag, db, rc, "exporting", path);
  return RC_OK;
}

rc_status rc_store_export_csv(const char *path, const char *table, bool header, FILE *out,
                              rc_diag *diag) {
  return rc_store_export_csv_each(path, table, header, out, NULL, NULL, NULL, diag);
}

rc_status rc_store_export_csv_each(const char *path, const char *table, bool header, FILE *out,
                                   rc_rows_fn fn, void *user,
                                   const volatile sig_atomic_t *stop, rc_diag *diag) {
  sqlite3 *db = NULL;
  sqlite3_stmt *q = NULL;
  bool view = false;
  rc_status st = rc_export_open(path, &db, diag);
  bool defaulted = !table;
  if (!table) table = "samples";
  if (st == RC_OK) st = rc_export_find(db, path, table, defaulted, &view, diag);
  if (st == RC_OK) {
    int rc = rc_export_prepare(db, table, view, &q);
    if (rc != SQLITE_OK) st = rc_sql_fail(diag, db, rc, "exporting", path);
  }
  const uint64_t total = st == RC_OK && fn ? rc_export_count(db, table) : 0;
  if (st == RC_OK) st = rc_export_rows(db, q, path, header, out, fn, user, total, stop, diag);
  sqlite3_finalize(q);
  sqlite3_close(db);
  return st;
}

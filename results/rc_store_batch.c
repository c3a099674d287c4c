/* rc_store_batch.c - a batch of sample rows as an SQLite virtual table, so that
 * one INSERT ... SELECT writes the whole batch: no statement step, reset and
 * halt a row, no bind a value (the writer spent 60 % of its instructions there) */
#include "results/rc_store_impl.h"

#include <math.h>
#include <stddef.h>
#include <stdlib.h>

/* where each metric is in a result, in the columns' order */
static const size_t rc_metric_offset[RC_N_METRICS] = {
#define RC_BATCH_OFFSET_(field, unit, text) offsetof(rc_result, field),
    RC_RESULT_METRICS(RC_BATCH_OFFSET_)
#undef RC_BATCH_OFFSET_
};

/* the table: the store it reads the pending batch of */
typedef struct rc_batch_vtab {
  sqlite3_vtab base;
  const rc_store *store;
} rc_batch_vtab;

/* a scan of the pending batch: the row it is at */
typedef struct rc_batch_cursor {
  sqlite3_vtab_cursor base;
  size_t row;
} rc_batch_cursor;

/* columns: idx, the inputs, outcome, the metrics (the samples table's order) */
static int rc_batch_connect(sqlite3 *db, void *aux, int argc, const char *const *argv,
                            sqlite3_vtab **out, char **err) {
  (void)argc, (void)argv, (void)err;
  const rc_store *s = aux;
  sqlite3_str *b = sqlite3_str_new(db);
  sqlite3_str_appendall(b, "CREATE TABLE x(idx");
  for (int j = 0; j < s->n_inputs; j++) sqlite3_str_appendf(b, ", in%d", j);
  sqlite3_str_appendall(b, ", outcome");
  for (int k = 0; k < RC_N_METRICS; k++) sqlite3_str_appendf(b, ", m%d", k);
  sqlite3_str_appendall(b, ")");
  int rc = sqlite3_str_errcode(b);
  char *sql = sqlite3_str_finish(b);
  if (rc == SQLITE_OK) rc = sqlite3_declare_vtab(db, sql);
  sqlite3_free(sql);
  if (rc != SQLITE_OK) return rc;
  rc_batch_vtab *t = sqlite3_malloc(sizeof *t);
  if (!t) return SQLITE_NOMEM;
  *t = (rc_batch_vtab){.store = s};
  *out = &t->base;
  return SQLITE_OK;
}

static int rc_batch_disconnect(sqlite3_vtab *t) {
  sqlite3_free(t);
  return SQLITE_OK;
}

/* one full scan: the only plan */
static int rc_batch_best_index(sqlite3_vtab *t, sqlite3_index_info *info) {
  (void)t;
  info->estimatedCost = 1e6;
  info->estimatedRows = RC_BATCH_ROWS_HINT;
  return SQLITE_OK;
}

static int rc_batch_open(sqlite3_vtab *t, sqlite3_vtab_cursor **out) {
  (void)t;
  rc_batch_cursor *c = sqlite3_malloc(sizeof *c);
  if (!c) return SQLITE_NOMEM;
  *c = (rc_batch_cursor){.row = 0};
  *out = &c->base;
  return SQLITE_OK;
}

static int rc_batch_close(sqlite3_vtab_cursor *c) {
  sqlite3_free(c);
  return SQLITE_OK;
}

static int rc_batch_filter(sqlite3_vtab_cursor *c, int plan, const char *plan_text, int argc,
                           sqlite3_value **argv) {
  (void)plan, (void)plan_text, (void)argc, (void)argv;
  ((rc_batch_cursor *)c)->row = 0;
  return SQLITE_OK;
}

/* the row read: to the caller's each, then the next */
static int rc_batch_next(sqlite3_vtab_cursor *c) {
  const rc_store *s = ((rc_batch_vtab *)c->pVtab)->store;
  rc_batch_cursor *at = (rc_batch_cursor *)c;
  if (s->each && at->row < s->n_pending) s->each(s->each_user, &s->pending[at->row], at->row);
  at->row++;
  return SQLITE_OK;
}

static int rc_batch_eof(sqlite3_vtab_cursor *c) {
  const rc_store *s = ((rc_batch_vtab *)c->pVtab)->store;
  return ((rc_batch_cursor *)c)->row >= s->n_pending;
}

/* a value as rc_bind_row binds it: NaN as NULL */
static void rc_batch_real(sqlite3_context *ctx, double v) {
  if (isnan(v))
    sqlite3_result_null(ctx);
  else
    sqlite3_result_double(ctx, v);
}

static int rc_batch_column(sqlite3_vtab_cursor *c, sqlite3_context *ctx, int col) {
  const rc_store *s = ((rc_batch_vtab *)c->pVtab)->store;
  const rc_sample_row *row = &s->pending[((rc_batch_cursor *)c)->row];
  const int ni = s->n_inputs;
  if (col == 0)
    sqlite3_result_int64(ctx, (sqlite3_int64)row->index);
  else if (col <= ni)
    rc_batch_real(ctx, row->input[col - 1]);
  else if (col == ni + 1)
    sqlite3_result_text(ctx, rc_outcome_name(row->res.outcome), -1, SQLITE_STATIC);
  else if (col - ni - 2 < RC_N_METRICS)
    rc_batch_real(ctx, *(const double *)((const char *)&row->res +
                                         rc_metric_offset[col - ni - 2]));
  else
    sqlite3_result_null(ctx);
  return SQLITE_OK;
}

static int rc_batch_rowid(sqlite3_vtab_cursor *c, sqlite3_int64 *rowid) {
  *rowid = (sqlite3_int64)((rc_batch_cursor *)c)->row;
  return SQLITE_OK;
}

/* eponymous-only (no xCreate), read-only */
static const sqlite3_module rc_batch_module = {
    .iVersion = 0,
    .xCreate = NULL,
    .xConnect = rc_batch_connect,
    .xBestIndex = rc_batch_best_index,
    .xDisconnect = rc_batch_disconnect,
    .xDestroy = rc_batch_disconnect,
    .xOpen = rc_batch_open,
    .xClose = rc_batch_close,
    .xFilter = rc_batch_filter,
    .xNext = rc_batch_next,
    .xEof = rc_batch_eof,
    .xColumn = rc_batch_column,
    .xRowid = rc_batch_rowid,
};

int rc_store_batch_register(rc_store *s) {
  return sqlite3_create_module_v2(s->db, RC_BATCH_TABLE, &rc_batch_module, s, NULL);
}

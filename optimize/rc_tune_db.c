/* rc_tune_db.c - the tuner's side of the tune_ tables: which controller state
 * uses each gain, whether a tuned gain sits at a bound, and the figures of the
 * runs as rows for results/rc_tune_store.c, which holds all the SQL. */
#include "optimize/rc_tune_db.h"
#include "optimize/rc_tune_run.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

struct rc_tune_db {
  rc_tune_store *store;
  int n;                     /* tunables */
  bool has_con;              /* constraints: the history's violation column is filled */
  double lower[RC_TUNE_MAX], upper[RC_TUNE_MAX];
  rc_tune_state state[RC_TUNE_MAX];  /* the controller state of each tunable */
};

/* the figures of a run as the tables hold them */
static rc_tune_store_figs rc_figs_row(const rc_tune_figures *f) {
  rc_tune_store_figs r = {
      .n = f->n,
      .objective = f->objective,
      .mean_t_engage = f->mean_t_engage,
      .p95_t_engage = f->p95_t_engage,
      .blockout_rate = f->blockout_rate,
      .blockout_lo = f->blockout_lo,
      .blockout_hi = f->blockout_hi,
      .con_all_ok = f->con_all_ok,
  };
  memcpy(r.con_value, f->con_value, sizeof r.con_value);
  memcpy(r.con_margin, f->con_margin, sizeof r.con_margin);
  memcpy(r.con_ok, f->con_ok, sizeof r.con_ok);
  return r;
}

rc_status rc_tune_db_open(const char *path, const char *param_file, const char *algorithm,
                          const rc_tune_spec *spec, const char *inputs, bool resume,
                          rc_tune_db **out, rc_tune_store_replay *rep, rc_diag *diag) {
  const char *state[RC_TUNE_MAX];
  *out = NULL;
  rc_tune_db *t = calloc(1, sizeof *t);
  if (!t) {
    snprintf(diag->msg, sizeof diag->msg, "out of memory");
    return RC_ERR_NOMEM;
  }
  t->n = spec->n;
  t->has_con = spec->has_max_blockout || spec->n_con > 0;
  for (int i = 0; i < spec->n; i++) {
    t->lower[i] = spec->t[i].lower;
    t->upper[i] = spec->t[i].upper;
    t->state[i] = rc_tune_state_of(spec->t[i].id);
    state[i] = rc_tune_state_names[t->state[i]];
  }
  rc_status st = resume ? rc_tune_store_reopen(path, spec, algorithm, inputs ? inputs : "",
                                               RC_TUNE_DB_REPLAY_F, &t->store, rep, diag)
                        : rc_tune_store_create(path, param_file, algorithm, spec, state, inputs,
                                               &t->store, diag);
  if (st != RC_OK) {
    free(t);
    return st;
  }
  *out = t;
  return RC_OK;
}

rc_status rc_tune_db_create(const char *path, const char *param_file, const char *algorithm,
                            const rc_tune_spec *spec, rc_tune_db **out, rc_diag *diag) {
  return rc_tune_db_open(path, param_file, algorithm, spec, NULL, false, out, NULL, diag);
}

rc_status rc_tune_db_history(rc_tune_db *t, const rc_optim_point *p, const char *stage,
                             rc_diag *diag) {
  if (!t) return RC_OK;
  double violation = t->has_con ? p->f.constraint : NAN;
  double f[RC_TUNE_DB_REPLAY_F] = {p->f.objective, p->f.constraint};
  memcpy(f + 2, p->f.aux, sizeof p->f.aux);
  return rc_tune_store_history(t->store, p->eval, stage, p->f.objective, p->f.aux, violation,
                               p->x, f, RC_TUNE_DB_REPLAY_F, diag);
}

rc_status rc_tune_db_finish(rc_tune_db *t, const double *tuned, const rc_tune_figures *in_before,
                            const rc_tune_figures *in_after, const rc_tune_figures *val_before,
                            const rc_tune_figures *val_after, const char *status,
                            rc_diag *diag) {
  if (!t) return RC_OK;
  int64_t in_state[RC_TUNE_MAX];
  int at_bound[RC_TUNE_MAX];
  for (int i = 0; i < t->n; i++) {
    in_state[i] = in_after->visits[t->state[i]];
    at_bound[i] = rc_tune_at_bound(tuned[i], t->lower[i], t->upper[i]);
  }
  const rc_tune_store_figs f[4] = {rc_figs_row(in_before), rc_figs_row(in_after),
                                   rc_figs_row(val_before), rc_figs_row(val_after)};
  return rc_tune_store_finish(t->store, tuned, in_state, at_bound, f, status, diag);
}

rc_status rc_tune_db_points(rc_tune_db *t, const rc_tune_spec *spec,
                            rc_tune_figures (*f)[RC_TUNE_PTS_MAX], rc_diag *diag) {
  if (!t) return RC_OK;
  rc_tune_store_figs g[4][RC_TUNE_PTS_MAX];
  for (int i = 0; i < 4; i++)
    for (int k = 0; k < spec->n_pts; k++) g[i][k] = rc_figs_row(&f[i][k]);
  return rc_tune_store_points(t->store, spec, (const rc_tune_store_figs(*)[RC_TUNE_PTS_MAX])g,
                              diag);
}

rc_status rc_tune_db_sync(rc_tune_db *t, const rc_tune_spec *spec, const char *file, int n,
                          const rc_tune_sync *sync, const rc_tune_sync *events,
                          rc_diag *diag) {
  if (!t) return RC_OK;
  rc_tune_store_sync_row *rows = calloc((size_t)(n > 0 ? n : 0) + 1, sizeof *rows);
  if (!rows) return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory");
  /* a drive cycle's events: one more row after the file's */
  int rows_n = n + (events != NULL);
  for (int k = 0; k < rows_n; k++) {
    const rc_tune_sync *c = k < n ? &sync[k] : events;
    rows[k] = (rc_tune_store_sync_row){
        .feasible = c->feasible, .drag = c->T_drag, .clutch_drag = c->T_clutch,
        .other_drag = c->T_other, .cone_max = c->T_cone, .current = c->I_most,
        .current_from = c->I_from, .pressure = c->p, .force = c->F, .mu_c = c->mu_c,
        .w_sync = c->w_sync, .reason = c->reason};
  }
  rc_status st = rc_tune_store_sync(t->store, spec, file, rows_n, rows, diag);
  free(rows);
  return st;
}

rc_status rc_tune_db_front(rc_tune_db *t, const rc_tune_spec *spec, int con,
                           const rc_tune_figures *start_in, const rc_tune_figures *start_val,
                           const struct rc_tune_front_point *pts, int k, rc_diag *diag) {
  if (!t) return RC_OK;
  rc_tune_store_front_row *rows = calloc((size_t)k + 1, sizeof *rows);
  if (!rows) return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory");
  /* the start gains as row 0, then the front's points */
  for (int i = 0; i <= k; i++) {
    const rc_tune_figures *in = i ? &pts[i - 1].in : start_in;
    const rc_tune_figures *val = i ? &pts[i - 1].val : start_val;
    rows[i] = (rc_tune_store_front_row){
        .bound = i ? pts[i - 1].bound : NAN, .objective = in->objective,
        .value = in->con_value[con], .val_objective = val->objective,
        .val_value = val->con_value[con], .feasible = in->con_all_ok,
        .overlay = i ? pts[i - 1].overlay : NULL};
  }
  rc_status st = rc_tune_store_front(t->store, spec, con, rows, k + 1, diag);
  free(rows);
  return st;
}

rc_status rc_tune_db_set_status(rc_tune_db *t, const char *status, rc_diag *diag) {
  if (!t) return RC_OK;
  return rc_tune_store_set_status(t->store, status, diag);
}

void rc_tune_db_close(rc_tune_db *t) {
  if (!t) return;
  rc_tune_store_close(t->store);
  free(t);
}

rc_status rc_tune_db_rare(rc_tune_db *t, const rc_tune_store_rare_row *row, rc_diag *diag) {
  return t ? rc_tune_store_rare(t->store, row, diag) : RC_OK;
}

rc_status rc_tune_db_warning(rc_tune_db *t, const char *sample_set, const char *gains,
                             const char *kind, const rc_blocking_range *r, const char *message,
                             rc_diag *diag) {
  return t ? rc_tune_store_warning(t->store, sample_set, gains, kind, r->n, r->min, r->max,
                                   message, diag)
           : RC_OK;
}

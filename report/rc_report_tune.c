/* rc_report_tune.c - the tuning-run part of the report, its data: the rows of
 * the tune_* tables that `railcal tune --db` writes (defined in
 * results/rc_tune_store.h), read by column name so extra columns do no harm.
 * The plots are in report/rc_report_tune_plots.c, the page in
 * report/rc_report_tune_html.c.
 *
 * Times and the objective are in seconds, rates in 0..1. */
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "report/rc_report_tune_data.h"

#include "results/rc_tune_store.h"

static char *rc_tune_dup(const char *s) { return s ? strdup(s) : NULL; }

const char *rc_tune_run(const rc_rep_tune *t, const char *name) {
  for (int i = 0; i < t->n_run; i++)
    if (strcmp(t->run_name[i], name) == 0) return t->run_text[i];
  return NULL;
}

const char *rc_rep_tune_param_file(const rc_rep_tune *t) { return rc_tune_run(t, "param_file"); }

long rc_tune_vehicles(const rc_rep_tune *t) {
  const char *v = rc_tune_run(t, "vehicles");
  long n = v && v[0] ? strtol(v, NULL, 10) : 0;
  return n > 0 ? n : 0;
}

static int rc_tune_col(int n, const char *const *names, const char *name) {
  for (int c = 0; c < n; c++)
    if (names[c] && strcmp(names[c], name) == 0) return c;
  return -1;
}

static double rc_tune_num(const rc_store_value *v, int c) {
  return c >= 0 && !v[c].null ? v[c].num : NAN;
}

static int rc_tune_on_run(void *user, int n, const char *const *names, const rc_store_value *v) {
  rc_rep_tune *t = user;
  for (int c = 0; c < n && t->n_run < 16; c++) {
    t->run_name[t->n_run] = rc_tune_dup(names[c]);
    t->run_text[t->n_run] = rc_tune_dup(v[c].text);
    if (!t->run_name[t->n_run]) t->oom = true;
    t->n_run++;
  }
  return 1; /* the latest run only */
}

static int rc_tune_on_gain(void *user, int n, const char *const *names, const rc_store_value *v) {
  rc_rep_tune *t = user;
  if (t->n_gains >= RC_TUNE_MAX_GAINS) return 1;
  int ck = rc_tune_col(n, names, "key");
  if (ck < 0 || !v[ck].text) return 0;
  rc_tune_gain *g = &t->gain[t->n_gains++];
  int cu = rc_tune_col(n, names, "unit");
  g->key = rc_tune_dup(v[ck].text);
  g->unit = rc_tune_dup(cu >= 0 && v[cu].text ? v[cu].text : "");
  if (!g->key || !g->unit) t->oom = true;
  g->lower = rc_tune_num(v, rc_tune_col(n, names, "lower"));
  g->upper = rc_tune_num(v, rc_tune_col(n, names, "upper"));
  g->start = rc_tune_num(v, rc_tune_col(n, names, "start"));
  g->tuned = rc_tune_num(v, rc_tune_col(n, names, "tuned"));
  g->samples = rc_tune_num(v, rc_tune_col(n, names, "samples_in_state"));
  int cst = rc_tune_col(n, names, "state");
  snprintf(g->state, sizeof g->state, "%s", cst >= 0 && v[cst].text ? v[cst].text : "");
  g->hist_col = -1;
  return 0;
}

static bool rc_tune_grow(rc_rep_tune *t) {
  long cap = t->cap_hist ? 2 * t->cap_hist : 256;
  double **arrs[] = {&t->eval, &t->obj, &t->mean, &t->p95, &t->bo, &t->viol};
  for (size_t i = 0; i < sizeof arrs / sizeof arrs[0]; i++) {
    double *a = realloc(*arrs[i], (size_t)cap * sizeof(double));
    if (!a) return false;
    *arrs[i] = a;
  }
  int *st = realloc(t->stage, (size_t)cap * sizeof(int));
  if (!st) return false;
  t->stage = st;
  size_t ng = t->n_gains ? (size_t)t->n_gains : 1;
  double *g = realloc(t->g, (size_t)cap * ng * sizeof(double));
  if (!g) return false;
  t->g = g;
  t->cap_hist = cap;
  return true;
}

static int rc_tune_on_hist(void *user, int n, const char *const *names, const rc_store_value *v) {
  rc_rep_tune *t = user;
  if (t->n_hist == t->cap_hist && !rc_tune_grow(t)) {
    t->oom = true;
    return 1;
  }
  long i = t->n_hist++;
  int ce = rc_tune_col(n, names, "eval");
  t->eval[i] = ce >= 0 ? rc_tune_num(v, ce) : (double)i;
  t->obj[i] = rc_tune_num(v, rc_tune_col(n, names, "objective"));
  t->mean[i] = rc_tune_num(v, rc_tune_col(n, names, "mean_t_engage"));
  t->p95[i] = rc_tune_num(v, rc_tune_col(n, names, "p95_t_engage"));
  t->bo[i] = rc_tune_num(v, rc_tune_col(n, names, "blockout_rate"));
  t->viol[i] = rc_tune_num(v, rc_tune_col(n, names, "violation"));
  int cs = rc_tune_col(n, names, "stage");
  const char *stage = cs >= 0 && v[cs].text ? v[cs].text : "";
  int s = 0;
  while (s < t->n_stages && strcmp(t->stage_name[s], stage) != 0) s++;
  if (s == t->n_stages) {
    if (t->n_stages < RC_TUNE_MAX_STAGES) {
      snprintf(t->stage_name[s], sizeof t->stage_name[s], "%s", stage);
      t->n_stages++;
    } else {
      s = RC_TUNE_MAX_STAGES - 1;
    }
  }
  t->stage[i] = s;
  for (int k = 0; k < t->n_gains; k++) {
    if (i == 0) t->gain[k].hist_col = rc_tune_col(n, names, t->gain[k].key);
    t->g[i * t->n_gains + k] = rc_tune_num(v, t->gain[k].hist_col);
  }
  return 0;
}

/* text columns of a row into the fixed-size fields of a struct */
typedef struct rc_tune_text {
  const char *col;   /* the column */
  size_t off, size;  /* its field in the struct */
} rc_tune_text;

/* each text column into its field (missing when the column or value is absent) */
static void rc_tune_texts(int n, const char *const *names, const rc_store_value *v, void *row,
                          const rc_tune_text *texts, size_t nt, const char *missing) {
  for (size_t k = 0; k < nt; k++) {
    int c = rc_tune_col(n, names, texts[k].col);
    snprintf((char *)row + texts[k].off, texts[k].size, "%s",
             c >= 0 && v[c].text ? v[c].text : missing);
  }
}

/* real columns of a row into the double fields of a struct (NaN when absent) */
typedef struct rc_tune_real {
  const char *col;
  size_t off;
} rc_tune_real;

static void rc_tune_reals(int n, const char *const *names, const rc_store_value *v, void *row,
                          const rc_tune_real *reals, size_t nr) {
  for (size_t k = 0; k < nr; k++)
    *(double *)((char *)row + reals[k].off) = rc_tune_num(v, rc_tune_col(n, names, reals[k].col));
}

/* an integer column, dflt when absent */
static long rc_tune_int(int n, const char *const *names, const rc_store_value *v, const char *col,
                        long dflt) {
  double x = rc_tune_num(v, rc_tune_col(n, names, col));
  return isfinite(x) ? (long)x : dflt;
}

#define RC_TUNE_TEXTS(row, texts, missing) \
  rc_tune_texts(n, names, v, row, texts, sizeof texts / sizeof texts[0], missing)
#define RC_TUNE_REALS(row, reals) rc_tune_reals(n, names, v, row, reals, sizeof reals / sizeof reals[0])

static int rc_tune_on_val(void *user, int n, const char *const *names, const rc_store_value *v) {
  rc_rep_tune *t = user;
  if (t->n_val >= RC_TUNE_MAX_VAL) return 1;
  rc_tune_val *r = &t->val[t->n_val++];
  static const rc_tune_text texts[] = {{"sample_set", offsetof(rc_tune_val, set), sizeof r->set},
                                       {"gains", offsetof(rc_tune_val, gains), sizeof r->gains}};
  static const rc_tune_real reals[] = {{"objective", offsetof(rc_tune_val, objective)},
                                       {"mean_t_engage", offsetof(rc_tune_val, mean)},
                                       {"p95_t_engage", offsetof(rc_tune_val, p95)},
                                       {"blockout_rate", offsetof(rc_tune_val, bo)},
                                       {"blockout_lo", offsetof(rc_tune_val, lo)},
                                       {"blockout_hi", offsetof(rc_tune_val, hi)}};
  RC_TUNE_TEXTS(r, texts, "?");
  RC_TUNE_REALS(r, reals);
  r->n = rc_tune_int(n, names, v, "n", 0);
  return 0;
}

static int rc_tune_on_con(void *user, int n, const char *const *names, const rc_store_value *v) {
  rc_rep_tune *t = user;
  if (t->n_con_rows >= RC_TUNE_MAX_CON) return 1;
  rc_tune_con *r = &t->con[t->n_con_rows++];
  static const rc_tune_text texts[] = {{"metric", offsetof(rc_tune_con, metric), sizeof r->metric},
               {"stat", offsetof(rc_tune_con, stat), sizeof r->stat},
               {"unit", offsetof(rc_tune_con, unit), sizeof r->unit},
               {"bound_text", offsetof(rc_tune_con, bound_text), sizeof r->bound_text},
               {"sample_set", offsetof(rc_tune_con, set), sizeof r->set},
               {"gains", offsetof(rc_tune_con, gains), sizeof r->gains}};
  static const rc_tune_real reals[] = {{"bound", offsetof(rc_tune_con, bound)},
                                       {"value", offsetof(rc_tune_con, value)},
                                       {"margin", offsetof(rc_tune_con, margin)}};
  RC_TUNE_TEXTS(r, texts, "?");
  RC_TUNE_REALS(r, reals);
  r->idx = (int)rc_tune_int(n, names, v, "idx", -1);
  r->ok = (int)rc_tune_int(n, names, v, "ok", 0);
  return 0;
}

static int rc_tune_on_pt(void *user, int n, const char *const *names, const rc_store_value *v) {
  rc_rep_tune *t = user;
  if (t->n_pt_rows >= RC_TUNE_MAX_PT_ROWS) return 1;
  rc_tune_pt *r = &t->pt[t->n_pt_rows++];
  static const rc_tune_text texts[] = {{"point", offsetof(rc_tune_pt, point), sizeof r->point},
                                       {"sample_set", offsetof(rc_tune_pt, set), sizeof r->set},
                                       {"gains", offsetof(rc_tune_pt, gains), sizeof r->gains}};
  static const rc_tune_real reals[] = {{"weight", offsetof(rc_tune_pt, weight)},
                                       {"objective", offsetof(rc_tune_pt, objective)},
                                       {"mean_t_engage", offsetof(rc_tune_pt, mean)},
                                       {"p95_t_engage", offsetof(rc_tune_pt, p95)},
                                       {"blockout_rate", offsetof(rc_tune_pt, bo)},
                                       {"blockout_hi", offsetof(rc_tune_pt, hi)}};
  RC_TUNE_TEXTS(r, texts, "?");
  RC_TUNE_REALS(r, reals);
  r->n = rc_tune_int(n, names, v, "n", 0);
  r->ok = (int)rc_tune_int(n, names, v, "constraints_ok", 0);
  return 0;
}

static int rc_tune_on_fr(void *user, int n, const char *const *names, const rc_store_value *v) {
  rc_rep_tune *t = user;
  if (t->n_fr >= RC_TUNE_MAX_FRONT) return 1;
  rc_tune_fr *r = &t->fr[t->n_fr++];
  static const rc_tune_text texts[] = {{"metric", offsetof(rc_tune_fr, metric), sizeof r->metric},
                                       {"stat", offsetof(rc_tune_fr, stat), sizeof r->stat},
                                       {"unit", offsetof(rc_tune_fr, unit), sizeof r->unit}};
  static const rc_tune_real reals[] = {{"bound", offsetof(rc_tune_fr, bound)},
                                       {"objective", offsetof(rc_tune_fr, objective)},
                                       {"value", offsetof(rc_tune_fr, value)},
                                       {"val_objective", offsetof(rc_tune_fr, val_objective)},
                                       {"val_value", offsetof(rc_tune_fr, val_value)}};
  RC_TUNE_TEXTS(r, texts, "?");
  RC_TUNE_REALS(r, reals);
  r->i = (int)rc_tune_int(n, names, v, "i", -1);
  r->feasible = (int)rc_tune_int(n, names, v, "feasible", 0);
  return 0;
}

static int rc_tune_on_sy(void *user, int n, const char *const *names, const rc_store_value *v) {
  rc_rep_tune *t = user;
  if (t->n_sy >= RC_TUNE_MAX_VAL) return 1;
  rc_tune_sy *r = &t->sy[t->n_sy++];
  static const rc_tune_text texts[] = {{"point", offsetof(rc_tune_sy, point), sizeof r->point},
               {"file", offsetof(rc_tune_sy, file), sizeof r->file},
               {"current_from", offsetof(rc_tune_sy, from), sizeof r->from},
               {"reason", offsetof(rc_tune_sy, reason), sizeof r->reason}};
  static const rc_tune_real reals[] = {{"drag", offsetof(rc_tune_sy, drag)},
                                       {"cone_max", offsetof(rc_tune_sy, cone)},
                                       {"current", offsetof(rc_tune_sy, current)},
                                       {"pressure", offsetof(rc_tune_sy, pressure)},
                                       {"force", offsetof(rc_tune_sy, force)}};
  RC_TUNE_TEXTS(r, texts, "");
  RC_TUNE_REALS(r, reals);
  r->feasible = (int)rc_tune_int(n, names, v, "feasible", 1);
  return 0;
}

static int rc_tune_on_ra(void *user, int n, const char *const *names, const rc_store_value *v) {
  rc_rep_tune *t = user;
  rc_tune_ra *r = &t->ra;
  t->n_ra = 1;
  static const rc_tune_text texts[] = {{"file", offsetof(rc_tune_ra, file), sizeof r->file},
               {"failures", offsetof(rc_tune_ra, failures), sizeof r->failures},
               {"end_", offsetof(rc_tune_ra, end), sizeof r->end},
               {"command", offsetof(rc_tune_ra, command), sizeof r->command}};
  static const rc_tune_real reals[] = {{"p0", offsetof(rc_tune_ra, p0)},
                                       {"p", offsetof(rc_tune_ra, p)},
                                       {"lo", offsetof(rc_tune_ra, lo)},
                                       {"hi", offsetof(rc_tune_ra, hi)},
                                       {"cov", offsetof(rc_tune_ra, cov)},
                                       {"cov_lineage", offsetof(rc_tune_ra, cov_lineage)},
                                       {"dof", offsetof(rc_tune_ra, dof)},
                                       {"wall", offsetof(rc_tune_ra, wall)}};
  RC_TUNE_TEXTS(r, texts, "");
  RC_TUNE_REALS(r, reals);
  r->n_level = rc_tune_int(n, names, v, "n_level", 0);
  r->seed = rc_tune_int(n, names, v, "seed", 0);
  r->model_runs = rc_tune_int(n, names, v, "model_runs", 0);
  r->levels = rc_tune_int(n, names, v, "levels", 0);
  r->complete = rc_tune_int(n, names, v, "complete", 0);
  r->reached = rc_tune_int(n, names, v, "reached", 0);
  return 0;
}

/* the constraint row of idx, set and gains, or NULL */
const rc_tune_con *rc_tune_con_of(const rc_rep_tune *t, int idx, const char *set,
                                         const char *gains) {
  for (int i = 0; i < t->n_con_rows; i++)
    if (t->con[i].idx == idx && !strcmp(t->con[i].set, set) && !strcmp(t->con[i].gains, gains))
      return &t->con[i];
  return NULL;
}

void rc_rep_tune_free(rc_rep_tune *t) {
  if (!t) return;
  for (int i = 0; i < t->n_run; i++) {
    free(t->run_name[i]);
    free(t->run_text[i]);
  }
  for (int k = 0; k < t->n_gains; k++) {
    free(t->gain[k].key);
    free(t->gain[k].unit);
  }
  free(t->eval);
  free(t->obj);
  free(t->mean);
  free(t->p95);
  free(t->bo);
  free(t->viol);
  free(t->g);
  free(t->stage);
  free(t);
}

/* a row of tune_warnings: its message */
static int rc_tune_on_warn(void *user, int n, const char *const *names, const rc_store_value *v) {
  rc_rep_tune *t = user;
  for (int i = 0; i < n && t->n_warn < RC_TUNE_MAX_VAL; i++)
    if (strcmp(names[i], "message") == 0 && !v[i].null)
      snprintf(t->warn[t->n_warn++], sizeof t->warn[0], "%s", v[i].text);
  return 0;
}

rc_status rc_rep_tune_load(rc_store *s, rc_rep_tune **out, rc_diag *diag) {
  *out = NULL;
  if (!rc_store_has_table(s, RC_TUNE_RUN_TABLE)) return RC_OK;
  rc_rep_tune *t = calloc(1, sizeof *t);
  if (!t) {
    snprintf(diag->msg, sizeof diag->msg, "out of memory for the tuning report");
    return RC_ERR_NOMEM;
  }
  rc_status st = rc_store_query(s, "SELECT * FROM " RC_TUNE_RUN_TABLE " ORDER BY rowid DESC LIMIT 1", NULL, 0,
                                rc_tune_on_run, t, diag);
  if (st == RC_OK && rc_store_has_table(s, RC_TUNE_GAINS_TABLE))
    st = rc_store_query(s, "SELECT * FROM " RC_TUNE_GAINS_TABLE " ORDER BY rowid", NULL, 0, rc_tune_on_gain, t,
                        diag);
  if (st == RC_OK && rc_store_has_table(s, RC_TUNE_HISTORY_TABLE))
    st = rc_store_query(s, "SELECT * FROM " RC_TUNE_HISTORY_TABLE " ORDER BY eval", NULL, 0, rc_tune_on_hist, t,
                        diag);
  if (st == RC_OK && rc_store_has_table(s, RC_TUNE_VALIDATION_TABLE))
    st = rc_store_query(s,
                        "SELECT * FROM " RC_TUNE_VALIDATION_TABLE " ORDER BY sample_set = 'validation', "
                        "gains = 'after', rowid",
                        NULL, 0, rc_tune_on_val, t, diag);
  if (st == RC_OK && rc_store_has_table(s, RC_TUNE_CONSTRAINTS_TABLE))
    st = rc_store_query(s, "SELECT * FROM " RC_TUNE_CONSTRAINTS_TABLE " ORDER BY idx, rowid", NULL,
                        0, rc_tune_on_con, t, diag);
  if (st == RC_OK && rc_store_has_table(s, RC_TUNE_FRONT_TABLE))
    st = rc_store_query(s, "SELECT * FROM " RC_TUNE_FRONT_TABLE " ORDER BY i", NULL, 0,
                        rc_tune_on_fr, t, diag);
  if (st == RC_OK && rc_store_has_table(s, RC_TUNE_SYNC_TABLE))
    st = rc_store_query(s, "SELECT * FROM " RC_TUNE_SYNC_TABLE " ORDER BY rowid", NULL, 0,
                        rc_tune_on_sy, t, diag);
  if (st == RC_OK && rc_store_has_table(s, RC_TUNE_POINTS_TABLE))
    st = rc_store_query(s, "SELECT * FROM " RC_TUNE_POINTS_TABLE " ORDER BY rowid", NULL, 0,
                        rc_tune_on_pt, t, diag);
  if (st == RC_OK && rc_store_has_table(s, RC_TUNE_RARE_TABLE))
    st = rc_store_query(s, "SELECT * FROM " RC_TUNE_RARE_TABLE " LIMIT 1", NULL, 0,
                        rc_tune_on_ra, t, diag);
  if (st == RC_OK && rc_store_has_table(s, RC_TUNE_WARNINGS_TABLE))
    st = rc_store_query(s, "SELECT * FROM " RC_TUNE_WARNINGS_TABLE " ORDER BY rowid", NULL, 0,
                        rc_tune_on_warn, t, diag);
  if (st == RC_OK && t->oom) {
    snprintf(diag->msg, sizeof diag->msg, "out of memory for the tuning report");
    st = RC_ERR_NOMEM;
  }
  if (st != RC_OK) {
    rc_rep_tune_free(t);
    return st;
  }
  *out = t;
  return RC_OK;
}

/* the validation row of a sample set and gains, or NULL */
const rc_tune_val *rc_tune_val_of(const rc_rep_tune *t, const char *set, const char *gains) {
  for (int i = 0; i < t->n_val; i++)
    if (strcmp(t->val[i].set, set) == 0 && strcmp(t->val[i].gains, gains) == 0) return &t->val[i];
  return NULL;
}

/* an evaluation that met every constraint (an older history without the
 * violation column, or a run without constraints: every one) */
bool rc_tune_feasible(const rc_rep_tune *t, long i) { return !(t->viol[i] > 0.0); }

/* the best feasible evaluation (the optimizer's choice), -1 when none is */
long rc_tune_best_feasible(const rc_rep_tune *t) {
  long best = -1;
  for (long i = 0; i < t->n_hist; i++)
    if (rc_tune_feasible(t, i) && isfinite(t->obj[i]) && (best < 0 || t->obj[i] < t->obj[best]))
      best = i;
  return best;
}

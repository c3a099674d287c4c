/* rc_report_tune.c - the tuning-run part of the report: the tune_* tables that
 * `railcal tune --db` writes (defined in results/rc_tune_store.h), the convergence
 * plot, the before/after comparison and the gains' path.
 *
 * Times and the objective are in seconds (shown in ms), rates in 0..1 (shown in
 * %). Columns are found by name, so extra columns do no harm. */
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "report/rc_report_tune.h"
#include "batch/rc_summary.h"
#include "results/rc_tune_store.h"
#include "report/rc_html.h"

#define RC_TUNE_MAX_GAINS 64
#define RC_TUNE_MAX_STAGES 8
#define RC_TUNE_MAX_VAL 8
#define RC_TUNE_MAX_CON 64

typedef struct rc_tune_gain {
  char *key, *unit;
  char state[16];  /* the controller state that uses it ("" in an older database) */
  double lower, upper, start, tuned;
  double samples;  /* samples of the tuning set that ran its state (NaN: not recorded) */
  int hist_col; /* its column in tune_history, or -1 */
} rc_tune_gain;

typedef struct rc_tune_val {
  char set[24], gains[16];
  long n;
  double objective, mean, p95, bo, lo, hi;
} rc_tune_val;

/* a row of tune_constraints */
typedef struct rc_tune_con {
  int idx;
  char metric[32], stat[16], unit[16], bound_text[64], set[24], gains[16];
  double bound, value, margin;
  int ok;
} rc_tune_con;

/* a row of tune_points */
typedef struct rc_tune_pt {
  char point[64], set[24], gains[16];
  double weight, objective, mean, p95, bo, hi;
  long n;
  int ok;
} rc_tune_pt;
#define RC_TUNE_MAX_PT_ROWS 64

/* a row of tune_sync: can the point synchronize at all */
typedef struct rc_tune_sy {
  char point[64], file[256], from[48], reason[512];
  int feasible;
  double drag, cone, current, pressure, force;
} rc_tune_sy;

/* a row of tune_front (i 0: the start gains) */
typedef struct rc_tune_fr {
  int i, feasible;
  char metric[32], stat[16], unit[16];
  double bound, objective, value, val_objective, val_value;
} rc_tune_fr;

struct rc_rep_tune {
  /* tune_run's columns by name: text */
  int n_run;
  char *run_name[16], *run_text[16];
  int n_gains;
  rc_tune_gain gain[RC_TUNE_MAX_GAINS];
  long n_hist, cap_hist;
  double *eval, *obj, *mean, *p95, *bo, *g; /* g: n_hist x n_gains */
  double *viol; /* the largest normalized constraint violation (> 0: infeasible; NaN: none) */
  int *stage;
  int n_stages;
  char stage_name[RC_TUNE_MAX_STAGES][32];
  int n_val;
  rc_tune_val val[RC_TUNE_MAX_VAL];
  int n_con_rows;
  rc_tune_con con[RC_TUNE_MAX_CON];
  int n_pt_rows;
  rc_tune_pt pt[RC_TUNE_MAX_PT_ROWS];
  int n_fr;
  rc_tune_fr fr[40];
  int n_sy;
  rc_tune_sy sy[RC_TUNE_MAX_VAL];
  bool oom;
};

static char *rc_tune_dup(const char *s) { return s ? strdup(s) : NULL; }

static const char *rc_tune_run(const rc_rep_tune *t, const char *name) {
  for (int i = 0; i < t->n_run; i++)
    if (strcmp(t->run_name[i], name) == 0) return t->run_text[i];
  return NULL;
}

const char *rc_rep_tune_param_file(const rc_rep_tune *t) { return rc_tune_run(t, "param_file"); }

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

static int rc_tune_on_val(void *user, int n, const char *const *names, const rc_store_value *v) {
  rc_rep_tune *t = user;
  if (t->n_val >= RC_TUNE_MAX_VAL) return 1;
  rc_tune_val *r = &t->val[t->n_val++];
  int cs = rc_tune_col(n, names, "sample_set"), cg = rc_tune_col(n, names, "gains");
  snprintf(r->set, sizeof r->set, "%s", cs >= 0 && v[cs].text ? v[cs].text : "?");
  snprintf(r->gains, sizeof r->gains, "%s", cg >= 0 && v[cg].text ? v[cg].text : "?");
  double nn = rc_tune_num(v, rc_tune_col(n, names, "n"));
  r->n = isfinite(nn) ? (long)nn : 0;
  r->objective = rc_tune_num(v, rc_tune_col(n, names, "objective"));
  r->mean = rc_tune_num(v, rc_tune_col(n, names, "mean_t_engage"));
  r->p95 = rc_tune_num(v, rc_tune_col(n, names, "p95_t_engage"));
  r->bo = rc_tune_num(v, rc_tune_col(n, names, "blockout_rate"));
  r->lo = rc_tune_num(v, rc_tune_col(n, names, "blockout_lo"));
  r->hi = rc_tune_num(v, rc_tune_col(n, names, "blockout_hi"));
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
  rc_tune_texts(n, names, v, r, texts, sizeof texts / sizeof texts[0], "?");
  double idx = rc_tune_num(v, rc_tune_col(n, names, "idx"));
  double ok = rc_tune_num(v, rc_tune_col(n, names, "ok"));
  r->idx = isfinite(idx) ? (int)idx : -1;
  r->ok = isfinite(ok) ? (int)ok : 0;
  r->bound = rc_tune_num(v, rc_tune_col(n, names, "bound"));
  r->value = rc_tune_num(v, rc_tune_col(n, names, "value"));
  r->margin = rc_tune_num(v, rc_tune_col(n, names, "margin"));
  return 0;
}

static int rc_tune_on_pt(void *user, int n, const char *const *names, const rc_store_value *v) {
  rc_rep_tune *t = user;
  if (t->n_pt_rows >= RC_TUNE_MAX_PT_ROWS) return 1;
  rc_tune_pt *r = &t->pt[t->n_pt_rows++];
  int cp = rc_tune_col(n, names, "point"), cs = rc_tune_col(n, names, "sample_set"),
      cg = rc_tune_col(n, names, "gains");
  snprintf(r->point, sizeof r->point, "%s", cp >= 0 && v[cp].text ? v[cp].text : "?");
  snprintf(r->set, sizeof r->set, "%s", cs >= 0 && v[cs].text ? v[cs].text : "?");
  snprintf(r->gains, sizeof r->gains, "%s", cg >= 0 && v[cg].text ? v[cg].text : "?");
  double nn = rc_tune_num(v, rc_tune_col(n, names, "n"));
  double ok = rc_tune_num(v, rc_tune_col(n, names, "constraints_ok"));
  r->n = isfinite(nn) ? (long)nn : 0;
  r->ok = isfinite(ok) ? (int)ok : 0;
  r->weight = rc_tune_num(v, rc_tune_col(n, names, "weight"));
  r->objective = rc_tune_num(v, rc_tune_col(n, names, "objective"));
  r->mean = rc_tune_num(v, rc_tune_col(n, names, "mean_t_engage"));
  r->p95 = rc_tune_num(v, rc_tune_col(n, names, "p95_t_engage"));
  r->bo = rc_tune_num(v, rc_tune_col(n, names, "blockout_rate"));
  r->hi = rc_tune_num(v, rc_tune_col(n, names, "blockout_hi"));
  return 0;
}

static int rc_tune_on_fr(void *user, int n, const char *const *names, const rc_store_value *v) {
  rc_rep_tune *t = user;
  if (t->n_fr >= 40) return 1;
  rc_tune_fr *r = &t->fr[t->n_fr++];
  int cm = rc_tune_col(n, names, "metric"), cs = rc_tune_col(n, names, "stat"),
      cu = rc_tune_col(n, names, "unit");
  snprintf(r->metric, sizeof r->metric, "%s", cm >= 0 && v[cm].text ? v[cm].text : "?");
  snprintf(r->stat, sizeof r->stat, "%s", cs >= 0 && v[cs].text ? v[cs].text : "?");
  snprintf(r->unit, sizeof r->unit, "%s", cu >= 0 && v[cu].text ? v[cu].text : "?");
  double i = rc_tune_num(v, rc_tune_col(n, names, "i"));
  double fe = rc_tune_num(v, rc_tune_col(n, names, "feasible"));
  r->i = isfinite(i) ? (int)i : -1;
  r->feasible = isfinite(fe) ? (int)fe : 0;
  r->bound = rc_tune_num(v, rc_tune_col(n, names, "bound"));
  r->objective = rc_tune_num(v, rc_tune_col(n, names, "objective"));
  r->value = rc_tune_num(v, rc_tune_col(n, names, "value"));
  r->val_objective = rc_tune_num(v, rc_tune_col(n, names, "val_objective"));
  r->val_value = rc_tune_num(v, rc_tune_col(n, names, "val_value"));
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
  rc_tune_texts(n, names, v, r, texts, sizeof texts / sizeof texts[0], "");
  double fe = rc_tune_num(v, rc_tune_col(n, names, "feasible"));
  r->feasible = isfinite(fe) ? (int)fe : 1;
  r->drag = rc_tune_num(v, rc_tune_col(n, names, "drag"));
  r->cone = rc_tune_num(v, rc_tune_col(n, names, "cone_max"));
  r->current = rc_tune_num(v, rc_tune_col(n, names, "current"));
  r->pressure = rc_tune_num(v, rc_tune_col(n, names, "pressure"));
  r->force = rc_tune_num(v, rc_tune_col(n, names, "force"));
  return 0;
}

/* the constraint row of idx, set and gains, or NULL */
static const rc_tune_con *rc_tune_con_of(const rc_rep_tune *t, int idx, const char *set,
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
static const rc_tune_val *rc_tune_val_of(const rc_rep_tune *t, const char *set, const char *gains) {
  for (int i = 0; i < t->n_val; i++)
    if (strcmp(t->val[i].set, set) == 0 && strcmp(t->val[i].gains, gains) == 0) return &t->val[i];
  return NULL;
}

/* ---- plots ---- */

/* an evaluation that met every constraint (an older history without the
 * violation column, or a run without constraints: every one) */
static bool rc_tune_feasible(const rc_rep_tune *t, long i) { return !(t->viol[i] > 0.0); }

/* the best feasible evaluation (the optimizer's choice), -1 when none is */
static long rc_tune_best_feasible(const rc_rep_tune *t) {
  long best = -1;
  for (long i = 0; i < t->n_hist; i++)
    if (rc_tune_feasible(t, i) && isfinite(t->obj[i]) && (best < 0 || t->obj[i] < t->obj[best]))
      best = i;
  return best;
}

static rc_status rc_tune_plot_convergence(rc_rep_ctx *c, const rc_rep_tune *t) {
  if (t->n_hist == 0) return RC_OK;
  rc_plot p;
  rc_status st =
      rc_plot_begin(&p, c->dir, "tune_convergence", 900, 500,
                    "tuning convergence: objective and block-out rate per evaluation", c->diag);
  if (st != RC_OK) return st;
  /* best so far: over the feasible evaluations only; the infeasible ones apart */
  double best = INFINITY;
  long n_bad = 0;
  fputs(
      "# every evaluation: eval, objective [ms], best feasible so far [ms], block-out rate [%], "
      "mean t_engage [ms], p95 t_engage [ms], largest normalized constraint violation (> 0: "
      "infeasible)\n",
      p.dat);
  for (long i = 0; i < t->n_hist; i++) {
    if (rc_tune_feasible(t, i) && isfinite(t->obj[i]) && t->obj[i] < best) best = t->obj[i];
    n_bad += !rc_tune_feasible(t, i);
    fprintf(p.dat, "%.17g %.7g %.7g %.7g %.7g %.7g %.7g\n", t->eval[i], t->obj[i] * 1e3,
            isfinite(best) ? best * 1e3 : NAN, t->bo[i] * 100, t->mean[i] * 1e3, t->p95[i] * 1e3,
            t->viol[i]);
  }
  /* one block per stage with feasible points, then the infeasible ones (data index of each) */
  int idx[RC_TUNE_MAX_STAGES], n_idx = 1, bad_idx = -1;
  for (int s = 0; s < t->n_stages; s++) {
    long k = 0;
    for (long i = 0; i < t->n_hist; i++) k += t->stage[i] == s && rc_tune_feasible(t, i);
    idx[s] = -1;
    if (!k) continue;
    idx[s] = n_idx++;
    fprintf(p.dat, "\n\n# stage %s, feasible evaluations: eval, objective [ms]\n",
            t->stage_name[s]);
    for (long i = 0; i < t->n_hist; i++)
      if (t->stage[i] == s && rc_tune_feasible(t, i))
        fprintf(p.dat, "%.17g %.7g\n", t->eval[i], t->obj[i] * 1e3);
  }
  if (n_bad) {
    bad_idx = n_idx++;
    fputs("\n\n# infeasible evaluations (a constraint broken): eval, objective [ms], violation\n",
          p.dat);
    for (long i = 0; i < t->n_hist; i++)
      if (!rc_tune_feasible(t, i))
        fprintf(p.dat, "%.17g %.7g %.7g\n", t->eval[i], t->obj[i] * 1e3, t->viol[i]);
  }
  FILE *g = p.gp;
  const char *alg = rc_tune_run(t, "algorithm"), *kind = rc_tune_run(t, "objective_kind");
  char title[400], b[32], head[200];
  long bi = rc_tune_best_feasible(t);
  rc_fmt_num(b, sizeof b, bi >= 0 ? t->obj[bi] * 1e3 : NAN);
  if (bi >= 0)
    snprintf(head, sizeof head, "best %s%s ms at evaluation %.0f of %ld", n_bad ? "feasible " : "",
             b, t->eval[bi], t->n_hist);
  else
    snprintf(head, sizeof head, "no feasible evaluation among %ld", t->n_hist);
  if (n_bad)
    snprintf(title + 0, sizeof title, "Tuning convergence: %s, objective %s\n%s; %ld infeasible",
             alg ? alg : "?", kind ? kind : "?", head, n_bad);
  else
    snprintf(title, sizeof title, "Tuning convergence: %s, objective %s\n%s", alg ? alg : "?",
             kind ? kind : "?", head);
  fputs("  set title ", g);
  rc_gp_str(g, title);
  fputs(
      "\n  set xlabel \"evaluation\"\n  set ylabel \"objective [ms]\"\n"
      "  set y2label \"block-out rate [%]\"\n  set y2tics\n  set ytics nomirror\n"
      "  set y2range [0:*]\n  set key top right\n",
      g);
  fputs("  plot ", g);
  bool first = true;
  for (int s = 0; s < t->n_stages; s++) {
    if (idx[s] < 0) continue;
    char ttl[64];
    snprintf(ttl, sizeof ttl, "objective (%s)", t->stage_name[s][0] ? t->stage_name[s] : "eval");
    fprintf(g,
            "%s\"tune_convergence.dat\" index %d using 1:2 with points pt 7 ps 0.6 lc rgb \"%s\" "
            "title ",
            first ? "" : ", \\\n       ", idx[s], rc_plot_colors[(s == 1 ? 2 : s) % 8]);
    rc_gp_str(g, ttl);
    first = false;
  }
  if (bad_idx >= 0) {
    fprintf(g,
            "%s\"tune_convergence.dat\" index %d using 1:2 with points pt 2 ps 0.7 lc rgb "
            "\"#9e9e9e\" title \"infeasible (a constraint broken)\"",
            first ? "" : ", \\\n       ", bad_idx);
    first = false;
  }
  fprintf(g,
          "%s\"tune_convergence.dat\" index 0 using 1:3 with steps lw 2.5 lc rgb \"#111111\" "
          "title \"best feasible so far\", \\\n"
          "       \"\" index 0 using 1:4 axes x1y2 with lines lw 1.2 lc rgb \"#d62728\" "
          "title \"block-out rate (right axis)\"\n",
          first ? "" : ", \\\n       ");
  st = rc_plot_finish(&p, c->gnuplot, c->diag);
  if (st == RC_OK) rc_rep_add_plot(c, "tune_convergence");
  return st;
}

static rc_status rc_tune_plot_before_after(rc_rep_ctx *c, const rc_rep_tune *t) {
  static const char *const sets[2] = {"in_sample", "validation"};
  static const char *const gains[2] = {"before", "after"};
  static const char *const colors[2] = {"#9e9e9e", "#1f77b4"};
  if (t->n_val == 0) return RC_OK;
  /* no engaged sample in any set (gnuplot refuses a plot of nothing) */
  bool any = false;
  for (int i = 0; i < t->n_val; i++) any |= isfinite(t->val[i].mean);
  if (!any) return RC_OK;
  rc_plot p;
  rc_status st = rc_plot_begin(&p, c->dir, "tune_before_after", 1000, 520,
                               "before/after comparison of the tuned gains", c->diag);
  if (st != RC_OK) return st;
  /* blocks 0, 1: t_engage bars (before, after): x, value [ms]; blocks 2, 3: block-out
   * rate: x, rate, lo, hi [%] */
  for (int gi = 0; gi < 2; gi++) {
    fprintf(p.dat, "%s# %s gains: x, t_engage [ms] (mean and p95 of in_sample, validation)\n",
            gi ? "\n\n" : "", gains[gi]);
    for (int si = 0; si < 2; si++) {
      const rc_tune_val *v = rc_tune_val_of(t, sets[si], gains[gi]);
      double off = gi ? 0.19 : -0.19;
      fprintf(p.dat, "%.2f %.7g\n%.2f %.7g\n", 2 * si + off, v ? v->mean * 1e3 : NAN,
              2 * si + 1 + off, v ? v->p95 * 1e3 : NAN);
    }
  }
  for (int gi = 0; gi < 2; gi++) {
    fprintf(p.dat, "\n\n# %s gains: x, block-out rate, 95 %% lo, hi [%%]\n", gains[gi]);
    for (int si = 0; si < 2; si++) {
      const rc_tune_val *v = rc_tune_val_of(t, sets[si], gains[gi]);
      double off = gi ? 0.19 : -0.19;
      fprintf(p.dat, "%.2f %.7g %.7g %.7g\n", si + off, v ? v->bo * 100 : NAN,
              v ? v->lo * 100 : NAN, v ? v->hi * 100 : NAN);
    }
  }
  FILE *g = p.gp;
  fputs(
      "  set multiplot layout 1,2 title \"Before and after tuning: the tuning sample set "
      "(in_sample) and a fresh, independent one (validation)\"\n",
      g);
  fputs(
      "  set style fill solid 0.9 noborder\n  set boxwidth 0.36\n"
      "  set key outside top center horizontal noopaque nobox\n  set bmargin 4\n",
      g);
  fputs(
      "  set title \"t_engage\"\n  set ylabel \"t_engage [ms]\"\n  set yrange [0:*]\n"
      "  set xrange [-0.6:3.6]\n"
      "  set xtics (\"mean\\nin_sample\" 0, \"p95\\nin_sample\" 1, \"mean\\nvalidation\" 2, "
      "\"p95\\nvalidation\" 3)\n",
      g);
  fprintf(g,
          "  plot \"tune_before_after.dat\" index 0 using 1:2 with boxes lc rgb \"%s\" title "
          "\"before\", \\\n"
          "       \"\" index 1 using 1:2 with boxes lc rgb \"%s\" title \"after\", \\\n"
          "       \"\" index 0 using 1:2:(sprintf(\"%%.4g\", $2)) with labels offset 0,0.7 "
          "font \",9\" notitle, \\\n"
          "       \"\" index 1 using 1:2:(sprintf(\"%%.4g\", $2)) with labels offset 0,0.7 "
          "font \",9\" notitle\n",
          colors[0], colors[1]);
  fputs(
      "  set title \"block-out rate (95 % Wilson interval)\"\n  set ylabel \"block-out rate "
      "[%]\"\n  set xrange [-0.6:1.6]\n  set yrange [0:*]\n"
      "  set xtics (\"in_sample\" 0, \"validation\" 1)\n",
      g);
  fprintf(g,
          "  plot \"tune_before_after.dat\" index 2 using 1:2 with boxes lc rgb \"%s\" title "
          "\"before\", \\\n"
          "       \"\" index 3 using 1:2 with boxes lc rgb \"%s\" title \"after\", \\\n"
          "       for [b = 2:3] \"\" index b using 1:3:(0):($4 - $3) with vectors nohead lw 1.5 "
          "lc rgb \"#222222\" notitle, \\\n"
          "       for [b = 2:3] \"\" index b using ($1 - 0.06):3:(0.12):(0) with vectors nohead "
          "lw 1.5 lc rgb \"#222222\" notitle, \\\n"
          "       for [b = 2:3] \"\" index b using ($1 - 0.06):4:(0.12):(0) with vectors nohead "
          "lw 1.5 lc rgb \"#222222\" notitle\n",
          colors[0], colors[1]);
  fputs("  unset multiplot\n", g);
  st = rc_plot_finish(&p, c->gnuplot, c->diag);
  if (st == RC_OK) rc_rep_add_plot(c, "tune_before_after");
  return st;
}

static rc_status rc_tune_plot_gains(rc_rep_ctx *c, const rc_rep_tune *t) {
  int cols[RC_TUNE_MAX_GAINS], n = 0;
  for (int k = 0; k < t->n_gains; k++)
    if (t->gain[k].hist_col >= 0) cols[n++] = k;
  if (t->n_hist == 0 || n == 0) return RC_OK;
  rc_plot p;
  rc_status st = rc_plot_begin(&p, c->dir, "tune_gains", 900, 500,
                               "the tunable gains per evaluation, within their bounds", c->diag);
  if (st != RC_OK) return st;
  for (int i = 0; i < n; i++) {
    const rc_tune_gain *gn = &t->gain[cols[i]];
    double span = gn->upper - gn->lower;
    fprintf(p.dat,
            "%s# %s [%s] in [%.7g, %.7g]: eval, position in the bounds (0 lower, 1 upper), "
            "value\n",
            i ? "\n\n" : "", gn->key, gn->unit, gn->lower, gn->upper);
    for (long e = 0; e < t->n_hist; e++) {
      double v = t->g[e * t->n_gains + cols[i]];
      fprintf(p.dat, "%.17g %.7g %.9g\n", t->eval[e], span > 0 ? (v - gn->lower) / span : NAN, v);
    }
  }
  FILE *g = p.gp;
  fputs(
      "  set title \"The tunable gains per evaluation, as a position within their bounds\"\n"
      "  set xlabel \"evaluation\"\n  set ylabel \"(value - lower) / (upper - lower)\"\n"
      "  set yrange [-0.05:1.05]\n  set key bottom right\n",
      g);
  fputs("  plot ", g);
  for (int i = 0; i < n; i++) {
    fprintf(g, "%s\"tune_gains.dat\" index %d using 1:2 with lines lw 1.8 lc rgb \"%s\" title ",
            i ? ", \\\n       " : "", i, rc_plot_colors[i % 8]);
    rc_gp_str(g, t->gain[cols[i]].key);
  }
  fputs("\n", g);
  st = rc_plot_finish(&p, c->gnuplot, c->diag);
  if (st == RC_OK) rc_rep_add_plot(c, "tune_gains");
  return st;
}

/* the trade-off front: objective against the front's metric, tuning and
 * validation set, the start gains marked */
static rc_status rc_tune_plot_front(rc_rep_ctx *c, const rc_rep_tune *t) {
  if (t->n_fr < 2) return RC_OK;
  rc_plot p;
  rc_status st = rc_plot_begin(&p, c->dir, "tune_front", 900, 500,
                               "tuning trade-off front: objective against a constraint", c->diag);
  if (st != RC_OK) return st;
  fputs("# front: value, objective [ms], validation value, validation objective [ms]\n", p.dat);
  for (int i = 0; i < t->n_fr; i++)
    if (t->fr[i].i > 0)
      fprintf(p.dat, "%.9g %.9g %.9g %.9g\n", t->fr[i].value, t->fr[i].objective * 1e3,
              t->fr[i].val_value, t->fr[i].val_objective * 1e3);
  fputs("\n\n# start gains\n", p.dat);
  for (int i = 0; i < t->n_fr; i++)
    if (t->fr[i].i == 0)
      fprintf(p.dat, "%.9g %.9g %.9g %.9g\n", t->fr[i].value, t->fr[i].objective * 1e3,
              t->fr[i].val_value, t->fr[i].val_objective * 1e3);
  FILE *g = p.gp;
  char title[200], xl[120];
  snprintf(title, sizeof title, "Trade-off front: objective against %s %s", t->fr[0].metric,
           t->fr[0].stat);
  snprintf(xl, sizeof xl, "%s %s [%s]", t->fr[0].metric, t->fr[0].stat, t->fr[0].unit);
  fputs("  set title ", g);
  rc_gp_str(g, title);
  fputs("\n  set xlabel ", g);
  rc_gp_str(g, xl);
  fputs("\n  set ylabel \"objective [ms]\"\n  set key top right\n"
        "  plot \"tune_front.dat\" index 0 using 1:2 with linespoints pt 7 lw 2 lc rgb "
        "\"#1f77b4\" title \"front (tuning set)\", \\\n"
        "       \"\" index 0 using 3:4 with linespoints pt 6 lw 1 dt 2 lc rgb \"#ff7f0e\" "
        "title \"front (validation set)\", \\\n"
        "       \"\" index 1 using 1:2 with points pt 5 ps 2 lc rgb \"#d62728\" "
        "title \"start calibration\"\n",
        g);
  st = rc_plot_finish(&p, c->gnuplot, c->diag);
  if (st == RC_OK) rc_rep_add_plot(c, "tune_front");
  return st;
}

rc_status rc_rep_tune_plots(rc_rep_ctx *c, const rc_rep_tune *t) {
  rc_status st = rc_tune_plot_convergence(c, t);
  if (st == RC_OK) st = rc_tune_plot_front(c, t);
  if (st == RC_OK) st = rc_tune_plot_before_after(c, t);
  if (st == RC_OK) st = rc_tune_plot_gains(c, t);
  return st;
}

/* ---- the page ---- */

static void rc_tune_pct(char *buf, size_t size, double v) { rc_report_format_rate(v, buf, size); }

void rc_rep_tune_cards(FILE *f, const rc_rep_tune *t) {
  const char *set = rc_tune_val_of(t, "validation", "after") ? "validation" : "in_sample";
  const rc_tune_val *b = rc_tune_val_of(t, set, "before"), *a = rc_tune_val_of(t, set, "after");
  char x[48], y[48], v[160], d[300];
  if (a) {
    rc_fmt_num(x, sizeof x, b ? b->objective * 1e3 : NAN);
    rc_fmt_num(y, sizeof y, a->objective * 1e3);
    snprintf(v, sizeof v, "%s → %s ms", x, y);
    snprintf(d, sizeof d, "objective before → after tuning, on the %s sample set (n = %ld)", set,
             a->n);
    fputs("<div class=\"card good\"><div class=\"k\">Tuning: objective</div><div class=\"v\">", f);
    rc_html_text(f, v);
    fputs("</div><div class=\"d\">", f);
    rc_html_text(f, d);
    fputs("</div></div>\n", f);
    rc_tune_pct(x, sizeof x, b ? b->bo : NAN);
    rc_tune_pct(y, sizeof y, a->bo);
    snprintf(v, sizeof v, "%s → %s", x, y);
    char lo[48], hi[48];
    rc_tune_pct(lo, sizeof lo, a->lo);
    rc_tune_pct(hi, sizeof hi, a->hi);
    snprintf(d, sizeof d,
             "block-out rate before → after on the %s set; after: 95 %% interval %s – %s", set, lo,
             hi);
    fputs("<div class=\"card\"><div class=\"k\">Tuning: block-out rate</div><div class=\"v\">", f);
    rc_html_text(f, v);
    fputs("</div><div class=\"d\">", f);
    rc_html_text(f, d);
    fputs("</div></div>\n", f);
  } else {
    const char *status = rc_tune_run(t, "status");
    fputs("<div class=\"card\"><div class=\"k\">Tuning run</div><div class=\"v\">", f);
    rc_html_text(f, status ? status : "?");
    fputs("</div><div class=\"d\">", f);
    rc_html_printf(f, "%ld evaluations, no before/after validation yet", t->n_hist);
    fputs("</div></div>\n", f);
  }
}

/* the head of one of the section's tables: its heading, an optional
 * paragraph and the header row (title, intro and column titles are HTML; the
 * columns NULL-terminated) */
static void rc_tune_table(FILE *f, const char *title, const char *intro,
                          const char *const *cols) {
  fprintf(f, "<h3>%s</h3>\n", title);
  if (intro) fprintf(f, "<p>%s</p>\n", intro);
  fputs("<table><tr>", f);
  for (int i = 0; cols[i]; i++) fprintf(f, "<th>%s</th>", cols[i]);
  fputs("</tr>\n", f);
}

/* a text cell (escaped), and one with a key in code */
static void rc_tune_td(FILE *f, const char *text) {
  fputs("<td>", f);
  rc_html_text(f, text);
  fputs("</td>", f);
}

static void rc_tune_td_key(FILE *f, const char *key) {
  fputs("<td><code class=\"k\">", f);
  rc_html_text(f, key);
  fputs("</code></td>", f);
}

/* the start and tuned gains on the tuning and validation sets */
static void rc_tune_html_validation(FILE *f, const rc_rep_ctx *c, const rc_rep_tune *t) {
  if (t->n_val <= 0) return;
  (void)c;
  static const char *const cols[] = {"sample set", "gains", "n", "objective [ms]",
                                     "mean t_engage [ms]", "p95 t_engage [ms]",
                                     "block-out rate", "95 % Wilson interval", NULL};
  rc_tune_table(f, "Before and after", NULL, cols);
  for (int i = 0; i < t->n_val; i++) {
    const rc_tune_val *v = &t->val[i];
    char r[48], lo[48], hi[48];
    fputs(strcmp(v->gains, "after") == 0 ? "<tr style=\"font-weight:bold\">" : "<tr>", f);
    rc_tune_td(f, v->set);
    rc_tune_td(f, v->gains);
    fprintf(f, "<td class=\"n\">%ld</td>", v->n);
    rc_rep_cell(f, v->objective * 1e3);
    rc_rep_cell(f, v->mean * 1e3);
    rc_rep_cell(f, v->p95 * 1e3);
    rc_tune_pct(r, sizeof r, v->bo);
    rc_tune_pct(lo, sizeof lo, v->lo);
    rc_tune_pct(hi, sizeof hi, v->hi);
    fprintf(f, "<td class=\"n\">%s</td><td class=\"n\">%s – %s</td></tr>\n", r, lo, hi);
  }
  fputs("</table>\n", f);
}

/* the calibrations of the trade-off front */
static void rc_tune_html_front(FILE *f, const rc_rep_ctx *c, const rc_rep_tune *t) {
  if (t->n_fr <= 0) return;
  (void)c;
  static const char *const cols[] = {"point", "bound", "value", "objective [ms]",
                                     "validation value", "validation objective [ms]",
                                     "feasible", NULL};
  rc_tune_table(f, "Trade-off front", NULL, cols);
  for (int i = 0; i < t->n_fr; i++) {
    const rc_tune_fr *r = &t->fr[i];
    if (r->i == 0)
      fputs("<tr><td>start</td>", f);
    else
      fprintf(f, "<tr><td>%d</td>", r->i);
    rc_rep_cell(f, r->bound);
    rc_rep_cell(f, r->value);
    rc_rep_cell(f, r->objective * 1e3);
    rc_rep_cell(f, r->val_value);
    rc_rep_cell(f, r->val_objective * 1e3);
    fprintf(f, "<td>%s</td></tr>\n", r->feasible ? "yes" : "<b>no</b>");
  }
  fprintf(f, "</table>\n<p>The front's metric: <code>%s %s</code> [%s].</p>\n",
          t->fr[0].metric, t->fr[0].stat, t->fr[0].unit);
}

/* can each operating point synchronize with the tuned gains */
static void rc_tune_html_sync(FILE *f, const rc_rep_ctx *c, const rc_rep_tune *t) {
  if (t->n_sy <= 0) return;
  (void)c;
  static const char *const cols[] = {"point", "drag at sync [N m]", "most cone torque [N m]",
                                     "current [A]", "limited by", "force [N]", "", NULL};
  rc_tune_table(f, "Can each point synchronize?",
                "The most cone torque the actuator can give within the bounds (the most "
                "current while synchronizing, the valve's pressure, the piston force, mu_c at "
                "sync) against the drag on the gear at the sync speed. A point where the drag "
                "is the larger cannot engage with any gains: it is not tuned.",
                cols);
  for (int i = 0; i < t->n_sy; i++) {
    const rc_tune_sy *y = &t->sy[i];
    fputs("<tr>", f);
    rc_tune_td(f, y->point[0] ? y->point : y->file);
    rc_rep_cell(f, y->drag);
    rc_rep_cell(f, y->cone);
    rc_rep_cell(f, y->current);
    rc_tune_td_key(f, y->from);
    rc_rep_cell(f, y->force);
    if (y->feasible) {
      fputs("<td>feasible</td></tr>\n", f);
    } else {
      fputs("<td class=\"bad\"><b>infeasible</b>: ", f);
      rc_html_text(f, y->reason);
      fputs("</td></tr>\n", f);
    }
  }
  fputs("</table>\n", f);
}

/* the operating points of the tuning set and their results */
static void rc_tune_html_points(FILE *f, const rc_rep_ctx *c, const rc_rep_tune *t) {
  if (t->n_pt_rows <= 0) return;
  (void)c;
  static const char *const cols[] = {"point", "weight", "sample set", "gains", "n",
                                     "objective [ms]", "mean t_engage [ms]",
                                     "p95 t_engage [ms]", "block-out rate",
                                     "Wilson upper 95 %", "constraints", NULL};
  rc_tune_table(f, "Operating points",
                "One calibration over every point; the objective is the weighted sum of the "
                "points' objectives.",
                cols);
  for (int i = 0; i < t->n_pt_rows; i++) {
    const rc_tune_pt *p = &t->pt[i];
    char r[48], hi[48];
    fputs("<tr>", f);
    rc_tune_td(f, p->point);
    rc_rep_cell(f, p->weight);
    rc_tune_td(f, p->set);
    rc_tune_td(f, p->gains);
    fprintf(f, "<td class=\"n\">%ld</td>", p->n);
    rc_rep_cell(f, p->objective * 1e3);
    rc_rep_cell(f, p->mean * 1e3);
    rc_rep_cell(f, p->p95 * 1e3);
    rc_tune_pct(r, sizeof r, p->bo);
    rc_tune_pct(hi, sizeof hi, p->hi);
    fprintf(f, "<td class=\"n\">%s</td><td class=\"n\">%s</td><td>%s</td></tr>\n", r, hi,
            t->n_con_rows > 0 ? (p->ok ? "hold" : "<b>broken</b>") : "–");
  }
  fputs("</table>\n", f);
}

/* the constraints and how far each evaluation is from them */
static void rc_tune_html_constraints(FILE *f, const rc_rep_ctx *c, const rc_rep_tune *t) {
  if (t->n_con_rows <= 0) return;
  (void)c;
  static const char *const cols[4][2] = {
      {"in_sample", "before"}, {"in_sample", "after"}, {"validation", "before"},
      {"validation", "after"}};
  static const char *const head[] = {"constraint", "unit", "in-sample before",
                                     "in-sample after", "validation before",
                                     "validation after", NULL};
  rc_tune_table(f, "Constraints",
                "The statistic of each metric over the set (SI) and its margin, bound − value "
                "(negative: broken, marked ✗).",
                head);
  int not_validated = 0;
  for (int i = 0; i < t->n_con_rows; i++) {
    const rc_tune_con *k = &t->con[i];
    if (rc_tune_con_of(t, k->idx, "in_sample", "before") != k) continue;
    fputs("<tr><td><code class=\"k\">", f);
    rc_html_printf(f, "%s %s %s %s", k->metric, k->stat,
                   rc_tune_cstat_lower(rc_enum_lookup(rc_tune_cstat_names, k->stat)) ? "≥" : "≤",
                   k->bound_text);
    fputs("</code></td>", f);
    rc_tune_td(f, k->unit);
    for (int j = 0; j < 4; j++) {
      const rc_tune_con *r = rc_tune_con_of(t, k->idx, cols[j][0], cols[j][1]);
      char v[48], m[48];
      rc_fmt_num(v, sizeof v, r ? r->value : NAN);
      rc_fmt_num(m, sizeof m, r ? r->margin : NAN);
      fputs("<td class=\"n\">", f);
      rc_html_printf(f, "%s (%s%s)%s", v, r && r->margin >= 0 ? "+" : "", m,
                     r && !r->ok ? " ✗" : "");
      fputs("</td>", f);
    }
    fputs("</tr>\n", f);
    const rc_tune_con *ia = rc_tune_con_of(t, k->idx, "in_sample", "after");
    const rc_tune_con *va = rc_tune_con_of(t, k->idx, "validation", "after");
    if (ia && va && ia->ok && !va->ok) not_validated++;
  }
  fputs("</table>\n", f);
  if (not_validated > 0)
    fprintf(f,
            "<p class=\"bad\"><b>Not validated:</b> the tuned gains meet %d "
            "constraint%s on the tuning set that the validation set breaks.</p>\n",
            not_validated, not_validated > 1 ? "s" : "");
}

/* the gains, their bounds and the tuned gains as --set options */
static void rc_tune_html_gains(FILE *f, const rc_rep_ctx *c, const rc_rep_tune *t) {
  if (t->n_gains <= 0) return;
  static const char *const cols[] = {"key", "unit", "lower", "upper", "start", "tuned",
                                     "change", "state", "samples in state", "bounds", NULL};
  rc_tune_table(f, "Gains",
                "Samples in state: how many samples of the tuning set ran the controller state "
                "that uses the gain, with the tuned gains; a gain of a state no sample ran is "
                "not identified by the set.",
                cols);
  for (int k = 0; k < t->n_gains; k++) {
    const rc_tune_gain *g = &t->gain[k];
    fputs("<tr>", f);
    rc_tune_td_key(f, g->key);
    rc_tune_td(f, g->unit);
    rc_rep_cell(f, g->lower);
    rc_rep_cell(f, g->upper);
    rc_rep_cell(f, g->start);
    rc_rep_cell(f, g->tuned);
    if (isfinite(g->start) && isfinite(g->tuned) && g->start != 0.0)
      fprintf(f, "<td class=\"n\">%+.1f %%</td>", 100.0 * (g->tuned - g->start) / fabs(g->start));
    else
      fputs("<td class=\"n\">–</td>", f);
    rc_tune_td(f, g->state[0] ? g->state : "–");
    if (!isfinite(g->samples))
      fputs("<td class=\"n\">–</td>", f);
    else if (g->samples == 0)
      fputs("<td class=\"n bad\"><b>0: not identified</b></td>", f);
    else
      fprintf(f, "<td class=\"n\">%.0f</td>", g->samples);
    double tol = 1e-6 * (g->upper - g->lower);
    if (isfinite(g->tuned) && g->tuned <= g->lower + tol)
      fputs("<td><b>at lower bound</b>: widen it if the limit it stands for allows</td>", f);
    else if (isfinite(g->tuned) && g->tuned >= g->upper - tol)
      fputs("<td><b>at upper bound</b>: widen it if the limit it stands for allows</td>", f);
    else
      fputs("<td></td>", f);
    fputs("</tr>\n", f);
  }
  fputs("</table>\n", f);
  /* the tuned gains as --set options, to try them */
  const char *pf = rc_tune_run(t, "param_file");
  fputs("<p>Try the tuned gains in a sweep:</p>\n<table><tr><td><code>", f);
  char cmd[8192] = ""; /* shell words (a path with a space stays one), as the summary's */
  rc_shell_word(cmd, sizeof cmd, c->exe ? c->exe : "railcal");
  snprintf(cmd + strlen(cmd), sizeof cmd - strlen(cmd), " batch ");
  rc_shell_word(cmd, sizeof cmd, pf && pf[0] ? pf : "FILE");
  rc_html_text(f, cmd);
  for (int k = 0; k < t->n_gains; k++)
    if (isfinite(t->gain[k].tuned)) {
      char v[40];
      rc_rep_exact(v, sizeof v, t->gain[k].tuned);
      rc_html_printf(f, " --set %s=%s", t->gain[k].key, v);
    }
  fputs("</code></td></tr></table>\n", f);
}

void rc_rep_tune_html(FILE *f, const rc_rep_ctx *c, const rc_rep_tune *t) {
  fputs("<h2 id=\"tuning\">Tuning run</h2>\n<table>\n", f);
  static const char *const keys[] = {"param_file",     "algorithm", "seed",     "samples",
                                     "objective_kind", "started",   "finished", "status"};
  for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++) {
    const char *v = rc_tune_run(t, keys[i]);
    fputs("<tr><th>", f);
    rc_html_text(f, keys[i]);
    fputs("</th><td>", f);
    rc_html_text(f, v && v[0] ? v : "–");
    fputs("</td></tr>\n", f);
  }
  fputs("</table>\n", f);

  rc_tune_html_validation(f, c, t);
  rc_tune_html_front(f, c, t);
  rc_tune_html_sync(f, c, t);
  rc_tune_html_points(f, c, t);
  rc_tune_html_constraints(f, c, t);
  rc_tune_html_gains(f, c, t);
  fputs("<div class=\"figs\">\n", f);
  rc_rep_figure(f, c, "tune_convergence",
                "Convergence: the objective of every evaluation (points; grey crosses: "
                "infeasible, a constraint broken), the best feasible so far (black steps) and "
                "the block-out rate of each evaluation (red, right axis).",
                false);
  rc_rep_figure(f, c, "tune_before_after",
                "Before and after: t_engage and block-out rate with the start and the tuned "
                "gains, on the tuning sample set and on a fresh validation set.",
                false);
  rc_rep_figure(f, c, "tune_front",
                "The trade-off front: the objective of each calibration against the front's "
                "constraint, on the tuning and the validation set, with the start calibration.",
                false);
  rc_rep_figure(f, c, "tune_gains",
                "The path of every tunable gain through its bounds over the evaluations.", false);
  fputs("</div>\n", f);
}

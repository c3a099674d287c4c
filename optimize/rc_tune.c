/* rc_tune.c - the tuning objective: gains into a copy of the nominal set, the
 * fixed sample set on all threads (and all MPI ranks), figures reduced in sample
 * order. */
#include "optimize/rc_tune.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "batch/rc_batch.h"
#include "batch/rc_mpi.h"
#include "batch/rc_stats.h"
#include "core/rc_limits.h"

struct rc_tune_eval {
  const rc_param_set *nominal;
  const rc_spread_set *spread;
  rc_tune_spec spec;
  rc_param_set *cand;       /* the nominal set with the candidate gains */
  rc_batch_ctx ctx;
  int threads;
  rc_worker **workers;      /* one per thread */
  int64_t n;
  double *t_engage;         /* per sample: t_engage (NaN unless engaged) */
  rc_outcome *outcome;
  double *scratch;
  double *col[RC_TUNE_CON_MAX];  /* per constraint: its metric per sample */
  unsigned char *visit;          /* per sample: bit s set when it ran state s */
  double *bsafe;                 /* per sample: blocking_safety (NaN: none, not simulated) */
  /* a multi-point evaluator: the points' own evaluators (n_pts > 0) */
  int n_pts;
  rc_tune_eval *pt[RC_TUNE_PTS_MAX];
  double weight[RC_TUNE_PTS_MAX];
  rc_tune_figures pt_fig[RC_TUNE_PTS_MAX];
  double *all_scratch;
  /* a job list (rc_tune_eval_set_jobs; NULL: the plan's samples) */
  rc_sweep_job_fn job;
  void *job_user;
  rc_tune_reduce_fn reduce;
};

rc_status rc_tune_eval_new(const rc_param_set *nominal, const rc_spread_set *spread,
                           const rc_tune_spec *spec, rc_plan plan, uint64_t seed, int64_t n,
                           int threads, rc_tune_eval **out, rc_diag *diag) {
  *out = NULL;
  if (n < 1 || threads < 1) {
    snprintf(diag->msg, sizeof diag->msg, "%lld samples, %d threads; expected at least one each",
             (long long)n, threads);
    return RC_ERR_VALUE;
  }
  rc_tune_eval *e = calloc(1, sizeof *e);
  if (!e) goto nomem;
  e->nominal = nominal;
  e->spread = spread;
  e->spec = *spec;
  e->threads = threads;
  e->n = n;
  e->cand = malloc(sizeof *e->cand);
  e->workers = calloc((size_t)threads, sizeof *e->workers);
  e->t_engage = malloc(sizeof *e->t_engage * (size_t)n);
  e->outcome = malloc(sizeof *e->outcome * (size_t)n);
  e->scratch = malloc(sizeof *e->scratch * (size_t)n);
  if (!e->cand || !e->workers || !e->t_engage || !e->outcome || !e->scratch) goto nomem;
  for (int k = 0; k < spec->n_con; k++)
    if (!(e->col[k] = malloc(sizeof *e->col[k] * (size_t)n))) goto nomem;
  if (!(e->visit = calloc((size_t)n, 1))) goto nomem;
  if (!(e->bsafe = malloc(sizeof *e->bsafe * (size_t)n))) goto nomem;
  *e->cand = *nominal;
  rc_status st = rc_batch_ctx_init(&e->ctx, e->cand, spread, plan, seed, (uint64_t)n, diag);
  if (st != RC_OK) {
    rc_tune_eval_free(e);
    return st;
  }
  for (int k = 0; k < threads; k++)
    if (!(e->workers[k] = rc_worker_new(&e->ctx))) goto nomem;
  *out = e;
  return RC_OK;
nomem:
  rc_tune_eval_free(e);
  snprintf(diag->msg, sizeof diag->msg, "out of memory for %lld samples", (long long)n);
  return RC_ERR_NOMEM;
}

rc_status rc_tune_eval_new_points(int n_pts, const rc_param_set *const *nominal,
                                  const rc_spread_set *const *spread, const double *weight,
                                  const rc_tune_spec *spec, rc_plan plan, uint64_t seed,
                                  int64_t n, int threads, rc_tune_eval **out, rc_diag *diag) {
  *out = NULL;
  if (n_pts < 1 || n_pts > RC_TUNE_PTS_MAX || n < 1) {
    snprintf(diag->msg, sizeof diag->msg, "%d operating points, %lld samples; expected 1 .. %d, "
             "at least one", n_pts, (long long)n, RC_TUNE_PTS_MAX);
    return RC_ERR_VALUE;
  }
  rc_tune_eval *e = calloc(1, sizeof *e);
  if (!e) goto nomem;
  e->spec = *spec;
  e->n_pts = n_pts;
  e->n = n * n_pts;
  e->threads = threads;
  e->all_scratch = malloc(sizeof *e->all_scratch * (size_t)e->n);
  if (!e->all_scratch) goto nomem;
  for (int k = 0; k < n_pts; k++) {
    e->weight[k] = weight[k];
    rc_status st =
        rc_tune_eval_new(nominal[k], spread[k], spec, plan, seed, n, threads, &e->pt[k], diag);
    if (st != RC_OK) {
      rc_tune_eval_free(e);
      return st;
    }
  }
  *out = e;
  return RC_OK;
nomem:
  rc_tune_eval_free(e);
  snprintf(diag->msg, sizeof diag->msg, "out of memory for %d points", n_pts);
  return RC_ERR_NOMEM;
}

int rc_tune_eval_points(const rc_tune_eval *e) { return e->n_pts; }

void rc_tune_eval_set_jobs(rc_tune_eval *e, rc_sweep_job_fn job, void *job_user,
                           rc_tune_reduce_fn reduce) {
  e->job = job;
  e->job_user = job_user;
  e->reduce = reduce;
}

const rc_param_set *rc_tune_eval_candidate(const rc_tune_eval *e) { return e->cand; }

void rc_tune_eval_set_spec(rc_tune_eval *e, const rc_tune_spec *spec) {
  e->spec = *spec;
  for (int k = 0; k < e->n_pts; k++) rc_tune_eval_set_spec(e->pt[k], spec);
}

const rc_tune_figures *rc_tune_eval_point(const rc_tune_eval *e, int k) {
  return k >= 0 && k < e->n_pts ? &e->pt_fig[k] : NULL;
}

/* combine per-point figures f[0 .. n_pts) with weights into out (what a
 * multi-point run reduces to); t_engage[k] holds point k's f[k].n per-sample
 * t_engage (NaN unless engaged), scratch their total */
static void rc_tune_combine(const rc_tune_spec *spec, int n_pts, const rc_tune_figures *f,
                            const double *weight, const double *const *t_engage,
                            double *scratch, rc_tune_figures *out) {
  memset(out, 0, sizeof *out);
  double sum_t = 0;
  int64_t m = 0;
  out->constraint = -INFINITY;
  out->blocking = rc_blocking_range_empty();
  out->n_con = spec->n_con;
  out->con_all_ok = true;
  for (int c = 0; c < spec->n_con; c++) {
    out->con_value[c] = -INFINITY;
    out->con_ok[c] = true;
  }
  for (int k = 0; k < n_pts; k++) {
    const rc_tune_figures *p = &f[k];
    out->n += p->n;
    out->engaged += p->engaged;
    out->blockouts += p->blockouts;
    out->objective += weight[k] * p->objective;
    out->statistic += weight[k] * p->statistic;
    if (p->constraint > out->constraint) out->constraint = p->constraint;
    if (p->infeasible && !out->infeasible) {
      out->infeasible = true;
      snprintf(out->why, sizeof out->why, "%s", p->why);
    }
    out->con_all_ok &= p->con_all_ok;
    for (int s = 0; s < RC_TS_COUNT; s++) out->visits[s] += p->visits[s];
    out->simulated += p->simulated;
    out->failures += p->failures;
    /* the blocking range of the points that assume the ring blocks */
    if (p->enforce_blocking) {
      out->enforce_blocking = true;
      rc_blocking_range_join(&out->blocking, &p->blocking);
    }
    for (int c = 0; c < spec->n_con; c++) {
      double v = p->con_value[c];
      if (isnan(v) || isnan(out->con_value[c]))
        out->con_value[c] = NAN;
      else if (v > out->con_value[c])
        out->con_value[c] = v;
      out->con_ok[c] &= p->con_ok[c];
    }
    for (int64_t i = 0; i < p->n; i++)
      if (isfinite(t_engage[k][i])) {
        sum_t += t_engage[k][i];
        scratch[m++] = t_engage[k][i];
      }
  }
  for (int c = 0; c < spec->n_con; c++)
    out->con_margin[c] = rc_tune_cstat_lower(spec->con[c].stat)
                             ? out->con_value[c] - spec->con[c].bound
                             : spec->con[c].bound - out->con_value[c];
  if (!(spec->has_max_blockout || spec->n_con > 0)) out->constraint = 0;
  out->blockout_rate = out->n > 0 ? (double)out->blockouts / (double)out->n : NAN;
  rc_wilson((long)out->blockouts, (long)out->n, RC_Z95, &out->blockout_lo, &out->blockout_hi);
  out->failure_rate = out->simulated > 0 ? (double)out->failures / (double)out->simulated : NAN;
  rc_wilson((long)out->failures, (long)out->simulated, RC_Z95, &out->failure_lo, &out->failure_hi);
  out->mean_t_engage = out->engaged > 0 ? sum_t / (double)m : NAN;
  out->p95_t_engage = m > 0 ? rc_tune_statistic(RC_TUNE_P95, scratch, (size_t)m) : NAN;
  if (out->infeasible) {
    out->mean_t_engage = out->p95_t_engage = out->blockout_rate = NAN;
    out->blockout_lo = out->blockout_hi = NAN;
  }
}

void rc_tune_eval_free(rc_tune_eval *e) {
  if (!e) return;
  for (int k = 0; k < e->n_pts; k++) rc_tune_eval_free(e->pt[k]);
  free(e->all_scratch);
  for (int k = 0; e->workers && k < e->threads; k++) rc_worker_free(e->workers[k]);
  free(e->workers);
  free(e->cand);
  free(e->t_engage);
  free(e->outcome);
  free(e->scratch);
  for (int k = 0; k < RC_TUNE_CON_MAX; k++) free(e->col[k]);
  free(e->visit);
  free(e->bsafe);
  free(e);
}

double rc_tune_statistic(rc_tune_stat stat, double *t, size_t n) {
  rc_describe d;
  if (n == 0) return NAN;
  if (stat == RC_TUNE_MEAN) {
    double sum = 0;
    for (size_t i = 0; i < n; i++) sum += t[i];
    return sum / (double)n;
  }
  rc_describe_values(t, n, &d);
  if (stat == RC_TUNE_P95) return d.p95;
  /* cvar95: the mean of the k = ceil(n/20) largest */
  size_t k = (n + 19) / 20, m = (size_t)d.n;
  if (m == 0) return NAN;
  if (k > m) k = m;
  double sum = 0;
  for (size_t i = m - k; i < m; i++) sum += t[i];
  return sum / (double)k;
}

void rc_tune_reduce(const rc_tune_spec *spec, const double *t_engage, const rc_outcome *outcome,
                    int64_t n, double *scratch, rc_tune_figures *out) {
  memset(out, 0, sizeof *out);
  out->n = n;
  double sum = 0;
  for (int64_t i = 0; i < n; i++) {
    bool engaged = outcome[i] == RC_OUTCOME_ENGAGED && isfinite(t_engage[i]);
    out->engaged += engaged;
    out->blockouts += outcome[i] == RC_OUTCOME_BLOCKOUT;
    out->simulated += rc_outcome_is_simulated(outcome[i]);
    out->failures += rc_outcome_is_simulated(outcome[i]) && rc_outcome_is_failure(outcome[i]);
    if (engaged) sum += t_engage[i];
    scratch[i] = engaged ? t_engage[i] : spec->t_penalty;
  }
  out->statistic = rc_tune_statistic(spec->objective, scratch, (size_t)n);
  out->blockout_rate = n > 0 ? (double)out->blockouts / (double)n : NAN;
  rc_wilson((long)out->blockouts, (long)n, RC_Z95, &out->blockout_lo, &out->blockout_hi);
  out->failure_rate = out->simulated > 0 ? (double)out->failures / (double)out->simulated : NAN;
  rc_wilson((long)out->failures, (long)out->simulated, RC_Z95, &out->failure_lo, &out->failure_hi);
  out->objective = out->statistic + spec->w_blockout * out->blockout_rate;
  out->constraint = spec->has_max_blockout ? out->blockout_rate - spec->max_blockout_rate : 0.0;
  out->mean_t_engage = out->engaged > 0 ? sum / (double)out->engaged : NAN;
  /* p95 over the engaged samples */
  int64_t m = 0;
  for (int64_t i = 0; i < n; i++)
    if (outcome[i] == RC_OUTCOME_ENGAGED && isfinite(t_engage[i])) scratch[m++] = t_engage[i];
  out->p95_t_engage = m > 0 ? rc_tune_statistic(RC_TUNE_P95, scratch, (size_t)m) : NAN;
}

/* metric m of a result (SI; NaN for blockout_rate, a property of a set) */
static double rc_tune_metric_value(const rc_result *r, rc_tune_metric m) {
  switch (m) {
#define RC_TUNE_METRIC_CASE_(field, unit, text) \
  case RC_TUNE_M_##field:                       \
    return r->field;
    RC_RESULT_METRICS(RC_TUNE_METRIC_CASE_)
#undef RC_TUNE_METRIC_CASE_
  default:
    return NAN;
  }
}

double rc_tune_con_statistic(rc_tune_cstat stat, double *v, size_t n) {
  rc_describe d;
  rc_describe_values(v, n, &d);
  size_t m = (size_t)d.n;
  if (m == 0) return NAN;
  switch (stat) {
  case RC_TUNE_CS_MEAN: {
    /* summed in sorted order (deterministic: the order of the values only) */
    double sum = 0;
    for (size_t i = 0; i < m; i++) sum += v[i];
    return sum / (double)m;
  }
  case RC_TUNE_CS_P50: return d.p50;
  case RC_TUNE_CS_P90: return d.p90;
  case RC_TUNE_CS_P95: return d.p95;
  case RC_TUNE_CS_P99: return d.p99;
  case RC_TUNE_CS_MAX: return d.max;
  case RC_TUNE_CS_MIN: return d.min;
  case RC_TUNE_CS_P0_1: return d.p0_1;
  case RC_TUNE_CS_P1: return d.p1;
  case RC_TUNE_CS_P5: return d.p5;
  case RC_TUNE_CS_CVAR95: {
    size_t k = (m + 19) / 20;
    double sum = 0;
    for (size_t i = m - k; i < m; i++) sum += v[i];
    return sum / (double)k;
  }
  default: return NAN;
  }
}

void rc_tune_reduce_constraints(const rc_tune_spec *spec, const double *const *cols, int64_t n,
                                double *scratch, rc_tune_figures *out) {
  out->n_con = spec->n_con;
  double g = spec->has_max_blockout ? out->constraint : -INFINITY;
  bool all = !spec->has_max_blockout || out->constraint <= 0;
  for (int k = 0; k < spec->n_con; k++) {
    const rc_tune_constraint *c = &spec->con[k];
    double v = NAN;
    if (out->infeasible)
      v = NAN;
    else if (c->metric == RC_TUNE_M_FAILURE_RATE)
      v = c->stat == RC_TUNE_CS_RATE ? out->failure_rate : out->failure_hi;
    else if (c->metric == RC_TUNE_M_CYCLE_FAILURE_RATE)
      v = !out->cycle ? NAN : c->stat == RC_TUNE_CS_RATE ? out->cycle_failure_rate : out->cycle_hi;
    else if (c->stat == RC_TUNE_CS_RATE)
      v = out->blockout_rate;
    else if (c->stat == RC_TUNE_CS_UPPER95)
      v = out->blockout_hi;
    else {
      memcpy(scratch, cols[k], sizeof *scratch * (size_t)n);
      v = rc_tune_con_statistic(c->stat, scratch, (size_t)n);
    }
    double scale = c->bound != 0 ? fabs(c->bound) : 1.0;
    /* a lower bound (min, p0.1, p1, p5) holds when v >= bound */
    bool lower = rc_tune_cstat_lower(c->stat);
    double gk = isnan(v) ? 1.0 : (lower ? c->bound - v : v - c->bound) / scale;
    out->con_value[k] = v;
    out->con_margin[k] = lower ? v - c->bound : c->bound - v;
    out->con_ok[k] = lower ? v >= c->bound : v <= c->bound;
    all &= out->con_ok[k];
    if (gk > g) g = gk;
  }
  if (spec->n_con > 0) out->constraint = g;
  out->con_all_ok = all && !out->infeasible;
}

/* a sample's outcome, t_engage and constraint metrics, by its index */
static void rc_keep_sample(void *user, uint64_t i, const rc_sample_row *row) {
  rc_tune_eval *e = user;
  e->outcome[i] = row->res.outcome;
  e->t_engage[i] = row->res.outcome == RC_OUTCOME_ENGAGED ? row->res.t_engage : NAN;
  e->bsafe[i] = rc_outcome_is_simulated(row->res.outcome) ? row->res.blocking_safety : NAN;
  for (int k = 0; k < e->spec.n_con; k++)
    e->col[k][i] = rc_tune_metric_value(&row->res, e->spec.con[k].metric);
  const rc_result *r = &row->res;
  unsigned v = 0;
  if (r->t_p1 > 0) v |= 1u << RC_TS_PRESYNC;
  if (r->t_p2 > 0) v |= 1u << RC_TS_SYNC;
  if (r->t_p3 > 0) v |= 1u << RC_TS_UNBLOCK;
  if (r->t_p4 > 0) v |= 1u << RC_TS_INDEX;
  if (r->t_override > 0) v |= 1u << RC_TS_OVERRIDE;
  if (e->cand->p.mode == RC_MODE_SINGLE_PI) v |= 1u << RC_TS_SINGLE;
  if (e->cand->p.command == RC_CMD_NEUTRAL) v |= 1u << RC_TS_RETURN;
  e->visit[i] = (unsigned char)v;
}

const char *const rc_tune_state_names[RC_TS_COUNT] = {"PRESYNC", "SYNC",   "UNBLOCK", "INDEX",
                                                      "OVERRIDE", "RETURN", "SINGLE"};

rc_tune_state rc_tune_state_of(rc_param_id id) {
  const char *path = rc_param_infos[id].path;
  static const struct {
    const char *prefix;
    rc_tune_state s;
  } map[] = {{"controller.presync.", RC_TS_PRESYNC},   {"controller.sync.", RC_TS_SYNC},
             {"controller.unblock.", RC_TS_UNBLOCK},   {"controller.index.", RC_TS_INDEX},
             {"controller.override.", RC_TS_OVERRIDE}, {"controller.ret.", RC_TS_RETURN},
             {"controller.single_pi.", RC_TS_SINGLE}};
  for (size_t k = 0; k < sizeof map / sizeof map[0]; k++)
    if (!strncmp(path, map[k].prefix, strlen(map[k].prefix))) return map[k].s;
  return RC_TS_SINGLE;
}

bool rc_tune_identified(const rc_tune_figures *in, rc_param_id id) {
  return in->visits[rc_tune_state_of(id)] > 0;
}

int rc_tune_at_bound(double value, double lower, double upper) {
  double tol = 1e-6 * (upper - lower);
  if (value <= lower + tol) return -1;
  if (value >= upper - tol) return 1;
  return 0;
}

int rc_tune_near_bound(double value, double lower, double upper) {
  if (rc_tune_at_bound(value, lower, upper) != 0) return 0;
  double near = 0.01 * (upper - lower);
  if (value <= lower + near) return -1;
  if (value >= upper - near) return 1;
  return 0;
}

void rc_tune_eval_run(rc_tune_eval *e, const double *x, rc_tune_figures *out) {
  rc_diag vd;
  if (e->n_pts > 0) {
    const double *t[RC_TUNE_PTS_MAX];
    for (int k = 0; k < e->n_pts; k++) {
      rc_tune_eval_run(e->pt[k], x, &e->pt_fig[k]);
      t[k] = e->pt[k]->t_engage;
    }
    rc_tune_combine(&e->spec, e->n_pts, e->pt_fig, e->weight, t, e->all_scratch, out);
    return;
  }
  *e->cand = *e->nominal;
  rc_tune_apply(&e->spec, x, &e->cand->p);
  if (rc_params_validate(e->cand, &vd) != RC_OK) {
    memset(out, 0, sizeof *out);
    out->n = e->n;
    out->infeasible = true;
    out->statistic = NAN;
    out->objective = 2 * e->spec.t_penalty + e->spec.w_blockout;
    out->constraint = e->spec.has_max_blockout ? 1.0 : 0.0;
    out->mean_t_engage = out->p95_t_engage = out->blockout_rate = NAN;
    out->blockout_lo = out->blockout_hi = NAN;
    snprintf(out->why, sizeof out->why, "%s", vd.msg);
    out->blocking = rc_blocking_range_empty();
    out->enforce_blocking = e->cand->p.enforce_blocking;
    /* not simulated, as batch's samples that fail the checks: INVALID */
    for (int64_t i = 0; i < e->n; i++) {
      e->t_engage[i] = NAN;
      e->outcome[i] = RC_OUTCOME_INVALID;
    }
    out->failure_rate = out->failure_lo = out->failure_hi = NAN;
    if (e->reduce) e->reduce(e->job_user, e->outcome, e->n, out);
    rc_tune_reduce_constraints(&e->spec, (const double *const *)e->col, e->n, e->scratch, out);
    if (e->spec.n_con > 0) out->constraint = 1.0;
    return;
  }
  for (int k = 0; k < e->threads; k++) e->workers[k]->set = *e->cand;
  if (e->job)
    rc_mpi_eval(&e->ctx, e->workers, e->threads, (uint64_t)e->n, e->job, e->job_user,
                rc_keep_sample, e);
  else
    rc_mpi_map(&e->ctx, e->workers, e->threads, 0, (uint64_t)e->n, rc_keep_sample, e);
  rc_tune_reduce(&e->spec, e->t_engage, e->outcome, e->n, e->scratch, out);
  if (e->reduce) e->reduce(e->job_user, e->outcome, e->n, out);
  rc_tune_reduce_constraints(&e->spec, (const double *const *)e->col, e->n, e->scratch, out);
  for (int64_t i = 0; i < e->n; i++)
    for (int s = 0; s < RC_TS_COUNT; s++) out->visits[s] += (e->visit[i] >> s) & 1u;
  /* blocking_safety's range in sample order (the same for any thread count) */
  out->blocking = rc_blocking_range_empty();
  for (int64_t i = 0; i < e->n; i++) rc_blocking_range_add(&out->blocking, e->bsafe[i]);
  out->enforce_blocking = e->cand->p.enforce_blocking;
}

double rc_tune_eval_t_engage(const rc_tune_eval *e, int64_t i) {
  if (e->n_pts > 0) return NAN;
  return i >= 0 && i < e->n ? e->t_engage[i] : NAN;
}

rc_outcome rc_tune_eval_outcome(const rc_tune_eval *e, int64_t i) {
  if (e->n_pts > 0) return RC_OUTCOME_NUMERIC;
  return i >= 0 && i < e->n ? e->outcome[i] : RC_OUTCOME_NUMERIC;
}

void rc_tune_objective(void *user, const double *x, rc_optim_eval *out) {
  rc_tune_figures f;
  rc_tune_eval_run(user, x, &f);
  out->objective = f.objective;
  out->constraint = f.constraint;
  out->aux[RC_TUNE_AUX_MEAN] = f.mean_t_engage;
  out->aux[RC_TUNE_AUX_P95] = f.p95_t_engage;
  out->aux[RC_TUNE_AUX_BLOCKOUT] = f.blockout_rate;
}

/* where option k was given (the section for a default) */
static const char *rc_where(const rc_tune_spec *spec, rc_tune_key k) {
  return spec->where[k][0] ? spec->where[k] : spec->section_where;
}

rc_status rc_tune_optimizer_new(const rc_tune_spec *spec, rc_optim **out, rc_diag *diag) {
  double lo[RC_TUNE_MAX], hi[RC_TUNE_MAX], x0[RC_TUNE_MAX];
  *out = NULL;
  diag->msg[0] = '\0';
  if (spec->population > 0 && spec->population < spec->n + 1) {
    snprintf(diag->msg, sizeof diag->msg,
             "%s: tune.population: %d is below the number of tunables + 1 = %d; expected 0 "
             "(NLopt's default) or at least %d",
             rc_where(spec, RC_TK_POPULATION), spec->population, spec->n + 1, spec->n + 1);
    return RC_ERR_VALUE;
  }
  for (int i = 0; i < spec->n; i++) {
    lo[i] = spec->t[i].lower;
    hi[i] = spec->t[i].upper;
    x0[i] = spec->t[i].start;
  }
  rc_optim *o = NULL;
  rc_status st = rc_optim_new(spec->n, lo, hi, &o, diag);
  if (st != RC_OK) return st;
  st = rc_optim_set_constraint(o, spec->has_max_blockout || spec->n_con > 0);
  if (st == RC_OK) st = rc_optim_set_algorithm(o, spec->algorithm, diag);
  if (st == RC_OK) st = rc_optim_set_maxeval(o, spec->maxeval);
  if (st == RC_OK) st = rc_optim_set_maxtime(o, spec->maxtime);
  if (st == RC_OK) st = rc_optim_set_xtol(o, spec->xtol);
  if (st == RC_OK) st = rc_optim_set_ftol_abs(o, spec->ftol_abs);
  if (st == RC_OK) st = rc_optim_set_global_share(o, spec->global_share);
  if (st == RC_OK) st = rc_optim_set_population(o, spec->population);
  if (st == RC_OK) st = rc_optim_set_seed(o, (uint64_t)spec->optimizer_seed);
  if (st == RC_OK) st = rc_optim_set_start(o, x0);
  if (st == RC_OK) st = rc_optim_check(o, diag);
  if (st != RC_OK) {
    char msg[sizeof diag->msg];
    snprintf(msg, sizeof msg, "%s", diag->msg[0] ? diag->msg : rc_status_name(st));
    /* a global search without a limit is the limits' fault, not the algorithm's */
    const bool limits = rc_optim_unlimited(o);
    const rc_tune_key key = !limits                               ? RC_TK_ALGORITHM
                            : spec->where[RC_TK_MAXEVAL][0] || !spec->where[RC_TK_MAXTIME][0]
                                ? RC_TK_MAXEVAL
                                : RC_TK_MAXTIME;
    snprintf(diag->msg, sizeof diag->msg, "%.500s: tune.%s: %.480s", rc_where(spec, key),
             key == RC_TK_ALGORITHM ? "algorithm" : key == RC_TK_MAXEVAL ? "maxeval" : "maxtime",
             msg);
    rc_optim_free(o);
    return st;
  }
  *out = o;
  return RC_OK;
}

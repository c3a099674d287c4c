/* rc_optim.c - the NLopt wrapper: algorithms, scaling, stages, history, stop. */
#include "optimize/rc_optim.h"

#include <ctype.h>
#include <math.h>
#include <nlopt.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <time.h>

#ifdef __GNUC__
#define RC_PRINTF_(f, a) __attribute__((format(printf, f, a)))
#else
#define RC_PRINTF_(f, a)
#endif

/* initial step (in u) of a local stage that starts the run, and of a polish
 * after a global stage */
#define RC_STEP_FIRST 0.2
#define RC_STEP_POLISH 0.1
/* xtol of AUGLAG's subsidiary run when xtol is off */
#define RC_SUB_XTOL 1e-6

/* ---- the algorithms offered ---- */

typedef struct rc_algo {
  const char *name;
  nlopt_algorithm alg;
  bool global;      /* a global search (needs maxeval or maxtime to stop) */
  bool constraint;  /* takes inequality constraints */
  int min_dim;
} rc_algo;

static const rc_algo rc_algos[] = {
    {"CRS2_LM", NLOPT_GN_CRS2_LM, true, false, 1},
    {"ISRES", NLOPT_GN_ISRES, true, true, 1},
    {"DIRECT_L", NLOPT_GN_DIRECT_L, true, false, 1},
    {"BOBYQA", NLOPT_LN_BOBYQA, false, false, 1},
    {"SBPLX", NLOPT_LN_SBPLX, false, false, 1},
    {"NELDERMEAD", NLOPT_LN_NELDERMEAD, false, false, 1},
    {"NEWUOA_BOUND", NLOPT_LN_NEWUOA_BOUND, false, false, 2},
    {"COBYLA", NLOPT_LN_COBYLA, false, true, 1},
};
#define RC_ALGO_COUNT ((int)(sizeof rc_algos / sizeof rc_algos[0]))

static const char rc_default_plain[] = "CRS2_LM+BOBYQA";
static const char rc_default_constrained[] = "ISRES+COBYLA";

/* one NLopt stage: an algorithm, or AUGLAG around a subsidiary one */
typedef struct rc_stage {
  const rc_algo *a;    /* NULL for AUGLAG */
  const rc_algo *sub;  /* AUGLAG's subsidiary */
  char name[48];
} rc_stage;

struct rc_optim {
  int n;
  double lower[RC_OPTIM_MAX_DIM], upper[RC_OPTIM_MAX_DIM];
  double x0[RC_OPTIM_MAX_DIM];
  /* configuration */
  char text[128];          /* the algorithm as given ("" default) */
  bool constraint;
  int maxeval;
  double maxtime, xtol, ftol, share;
  int population;
  uint64_t seed;
  volatile sig_atomic_t *stop;
  rc_optim_observer observer;
  void *observer_user;
  rc_optim_clock clock;    /* the clock the processes of a job agree on (NULL: own) */
  void *clock_user;
  /* the parsed algorithm */
  rc_stage stage[RC_OPTIM_STAGES - 1];
  int n_stages;
  char algo_name[100];
  /* a run */
  rc_optim_fn fn;
  void *user;
  nlopt_opt cur;           /* the NLopt object of the running stage */
  int cur_stage;
  double t0;
  bool stopped, limit_eval, limit_time;
  int stage_end;           /* the running stage evaluates while count < this (0: no limit) */
  bool stage_full;         /* ... and reached it */
  double stage_tend;       /* with a clock: s, the running stage's time limit (0: none) */
  bool stage_late;         /* ... and reached it */
  double cache_u[RC_OPTIM_MAX_DIM];
  rc_optim_eval cache_f;
  bool cache_ok;
  int repeats;             /* NLopt's calls at the point just evaluated: answered from
                              the cache, no evaluation (NLopt's maxeval counts them) */
  /* the history */
  int count, cap;
  double *hx;              /* count * n values */
  rc_optim_eval *hf;
  int *hstage;
  double *helapsed;
  int best;
};

static double rc_now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* the run's time: the agreed clock when set, else the monotonic one */
static double rc_time(const rc_optim *o) { return o->clock ? o->clock(o->clock_user) : rc_now(); }

const char *rc_optim_algorithm_list(void) {
  return "CRS2_LM, ISRES, DIRECT_L (global); BOBYQA, SBPLX, NELDERMEAD, NEWUOA_BOUND, "
         "COBYLA, AUGLAG(<local>) (local); one name or GLOBAL+LOCAL";
}

/* ---- parsing ---- */

/* [s, e) trimmed, upper-cased, without NLOPT_ and GN_/LN_/GD_ prefixes, into buf */
static void rc_norm_name(const char *s, const char *e, char *buf, size_t size) {
  while (s < e && isspace((unsigned char)*s)) s++;
  while (e > s && isspace((unsigned char)e[-1])) e--;
  size_t n = 0;
  for (; s < e && n + 1 < size; s++) buf[n++] = (char)toupper((unsigned char)*s);
  buf[n] = '\0';
  if (!strncmp(buf, "NLOPT_", 6)) memmove(buf, buf + 6, strlen(buf + 6) + 1);
  if ((buf[0] == 'G' || buf[0] == 'L') && buf[1] == 'N' && buf[2] == '_')
    memmove(buf, buf + 3, strlen(buf + 3) + 1);
}

static const rc_algo *rc_algo_find(const char *name) {
  for (int i = 0; i < RC_ALGO_COUNT; i++)
    if (!strcmp(rc_algos[i].name, name)) return &rc_algos[i];
  return NULL;
}

/* one stage from [s, e): NAME or AUGLAG(NAME) */
static rc_status rc_parse_stage(const char *s, const char *e, rc_stage *st, rc_diag *d) {
  char name[64];
  memset(st, 0, sizeof *st);
  rc_norm_name(s, e, name, sizeof name);
  if (!strncmp(name, "AUGLAG(", 7) && name[strlen(name) - 1] == ')') {
    char inner[64];
    snprintf(inner, sizeof inner, "%.*s", (int)strlen(name) - 8, name + 7);
    char norm[64];
    rc_norm_name(inner, inner + strlen(inner), norm, sizeof norm);
    st->sub = rc_algo_find(norm);
    if (!st->sub)
      return rc_diag_fail(d, RC_ERR_VALUE,
                     "unknown algorithm \"%s\" inside AUGLAG(...); expected one of %s", inner,
                     rc_optim_algorithm_list());
    snprintf(st->name, sizeof st->name, "AUGLAG(%s)", st->sub->name);
    return RC_OK;
  }
  if (!strcmp(name, "AUGLAG"))
    return rc_diag_fail(d, RC_ERR_VALUE,
                   "AUGLAG needs its subsidiary algorithm; expected AUGLAG(BOBYQA), say");
  st->a = rc_algo_find(name);
  if (!st->a)
    return rc_diag_fail(d, RC_ERR_VALUE, "unknown algorithm \"%.*s\"; expected one of %s",
                   (int)(e - s), s, rc_optim_algorithm_list());
  snprintf(st->name, sizeof st->name, "%s", st->a->name);
  return RC_OK;
}

static bool rc_stage_global(const rc_stage *s) { return s->a ? s->a->global : s->sub->global; }
static bool rc_stage_constraint(const rc_stage *s) { return s->a ? s->a->constraint : true; }
static int rc_stage_min_dim(const rc_stage *s) { return s->a ? s->a->min_dim : s->sub->min_dim; }

/* parse text (or the default for the constraint setting) into the stages */
static rc_status rc_parse_algorithm(rc_optim *o, const char *text, rc_diag *d) {
  const char *t = text && *text ? text : o->constraint ? rc_default_constrained : rc_default_plain;
  const char *plus = strchr(t, '+');
  rc_status st;
  o->n_stages = 0;
  if (plus && strchr(plus + 1, '+'))
    return rc_diag_fail(d, RC_ERR_VALUE,
                   "\"%s\" has more than two stages; expected one algorithm or GLOBAL+LOCAL", t);
  st = rc_parse_stage(t, plus ? plus : t + strlen(t), &o->stage[0], d);
  if (st == RC_OK && plus) st = rc_parse_stage(plus + 1, t + strlen(t), &o->stage[1], d);
  if (st != RC_OK) return st;
  o->n_stages = plus ? 2 : 1;
  if (plus && (!rc_stage_global(&o->stage[0]) || rc_stage_global(&o->stage[1])))
    return rc_diag_fail(d, RC_ERR_VALUE,
                   "\"%s\": %s is %s and %s is %s; expected GLOBAL+LOCAL, a global search (%s) "
                   "followed by a local polish",
                   t, o->stage[0].name, rc_stage_global(&o->stage[0]) ? "global" : "local",
                   o->stage[1].name, rc_stage_global(&o->stage[1]) ? "global" : "local",
                   "CRS2_LM, ISRES or DIRECT_L");
  snprintf(o->algo_name, sizeof o->algo_name, "%s%s%s", o->stage[0].name, plus ? "+" : "",
           plus ? o->stage[1].name : "");
  return RC_OK;
}

/* ---- the object ---- */

rc_status rc_optim_new(int n, const double *lower, const double *upper, rc_optim **out,
                       rc_diag *diag) {
  *out = NULL;
  if (n < 1 || n > RC_OPTIM_MAX_DIM)
    return rc_diag_fail(diag, RC_ERR_VALUE, "%d dimensions; expected 1 to %d", n, RC_OPTIM_MAX_DIM);
  for (int i = 0; i < n; i++)
    if (!(isfinite(lower[i]) && isfinite(upper[i]) && lower[i] < upper[i]))
      return rc_diag_fail(diag, RC_ERR_VALUE,
                     "bounds of dimension %d are [%.17g, %.17g]; expected finite lower < upper", i,
                     lower[i], upper[i]);
  rc_optim *o = calloc(1, sizeof *o);
  if (!o) return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory");
  o->n = n;
  for (int i = 0; i < n; i++) {
    o->lower[i] = lower[i];
    o->upper[i] = upper[i];
    o->x0[i] = lower[i] + 0.5 * (upper[i] - lower[i]);
  }
  o->maxeval = 200;
  o->xtol = 1e-4;
  o->share = 0.6;
  o->seed = 1;
  o->best = -1;
  *out = o;
  return RC_OK;
}

void rc_optim_free(rc_optim *o) {
  if (!o) return;
  free(o->hx);
  free(o->hf);
  free(o->hstage);
  free(o->helapsed);
  free(o);
}

rc_status rc_optim_set_algorithm(rc_optim *o, const char *text, rc_diag *diag) {
  const char *t = text ? text : "";
  if (strlen(t) >= sizeof o->text)
    return rc_diag_fail(diag, RC_ERR_VALUE, "the algorithm \"%.40s...\" is too long", t);
  rc_optim probe = {.constraint = false};
  rc_status st = rc_parse_algorithm(&probe, t, diag);
  if (st != RC_OK) return st;
  snprintf(o->text, sizeof o->text, "%s", t);
  return rc_parse_algorithm(o, o->text, diag);
}

rc_status rc_optim_set_constraint(rc_optim *o, bool on) {
  o->constraint = on;
  return rc_parse_algorithm(o, o->text, NULL);
}

/* a setting: taken when ok, else refused (RC_ERR_VALUE) and left as it was */
static rc_status rc_take_real(double *to, double v, bool ok) {
  if (!ok) return RC_ERR_VALUE;
  *to = v;
  return RC_OK;
}

static rc_status rc_take_int(int *to, int v, bool ok) {
  if (!ok) return RC_ERR_VALUE;
  *to = v;
  return RC_OK;
}

rc_status rc_optim_set_maxeval(rc_optim *o, int maxeval) {
  return rc_take_int(&o->maxeval, maxeval, maxeval >= 0);
}

rc_status rc_optim_set_maxtime(rc_optim *o, double maxtime) {
  return rc_take_real(&o->maxtime, maxtime, maxtime >= 0 && isfinite(maxtime));
}

rc_status rc_optim_set_xtol(rc_optim *o, double xtol) {
  return rc_take_real(&o->xtol, xtol, xtol >= 0 && xtol < 1);
}

rc_status rc_optim_set_ftol_abs(rc_optim *o, double ftol) {
  return rc_take_real(&o->ftol, ftol, ftol >= 0 && isfinite(ftol));
}

rc_status rc_optim_set_global_share(rc_optim *o, double share) {
  return rc_take_real(&o->share, share, share > 0 && share < 1);
}

rc_status rc_optim_set_population(rc_optim *o, int population) {
  return rc_take_int(&o->population, population, population >= 0);
}

rc_status rc_optim_set_seed(rc_optim *o, uint64_t seed) {
  o->seed = seed;
  return RC_OK;
}

rc_status rc_optim_set_start(rc_optim *o, const double *x0) {
  for (int i = 0; i < o->n; i++)
    if (!(x0[i] >= o->lower[i] && x0[i] <= o->upper[i])) return RC_ERR_RANGE;
  memcpy(o->x0, x0, sizeof(double) * (size_t)o->n);
  return RC_OK;
}

void rc_optim_set_stop_flag(rc_optim *o, volatile sig_atomic_t *flag) { o->stop = flag; }

void rc_optim_set_observer(rc_optim *o, rc_optim_observer fn, void *user) {
  o->observer = fn;
  o->observer_user = user;
}

void rc_optim_set_clock(rc_optim *o, rc_optim_clock fn, void *user) {
  o->clock = fn;
  o->clock_user = user;
}

const char *rc_optim_algorithm(const rc_optim *o) { return o->algo_name; }
int rc_optim_stage_count(const rc_optim *o) { return o->n_stages; }

const char *rc_optim_stage_name(const rc_optim *o, int stage) {
  if (stage <= 0 || stage > o->n_stages) return "start";
  return o->stage[stage - 1].name;
}

bool rc_optim_unlimited(const rc_optim *o) {
  if (o->maxeval > 0 || o->maxtime > 0) return false;
  rc_optim copy = *o;
  if (rc_parse_algorithm(&copy, o->text, NULL) != RC_OK) return false;
  for (int k = 0; k < copy.n_stages; k++)
    if (rc_stage_global(&copy.stage[k])) return true;
  return false;
}

rc_status rc_optim_check(const rc_optim *o, rc_diag *diag) {
  rc_optim copy = *o;
  rc_status st = rc_parse_algorithm(&copy, o->text, diag);
  if (st != RC_OK) return st;
  for (int k = 0; k < copy.n_stages; k++) {
    const rc_stage *s = &copy.stage[k];
    if (o->constraint && !rc_stage_constraint(s))
      return rc_diag_fail(diag, RC_ERR_VALUE,
                     "%s does not take the inequality constraint; expected ISRES, COBYLA or "
                     "AUGLAG(%s) for a stage of a constrained problem (e.g. ISRES+COBYLA)",
                     s->name, s->a && !s->a->global ? s->a->name : "BOBYQA");
    if (o->n < rc_stage_min_dim(s))
      return rc_diag_fail(diag, RC_ERR_VALUE, "%s needs at least %d dimensions, this problem has %d",
                     s->name, rc_stage_min_dim(s), o->n);
    if (rc_stage_global(s) && o->maxeval == 0 && o->maxtime == 0)
      return rc_diag_fail(diag, RC_ERR_VALUE,
                     "%s is a global search and stops only on maxeval or maxtime; expected one "
                     "of them > 0",
                     s->name);
  }
  if (o->population > 0 && o->population < o->n + 1)
    return rc_diag_fail(diag, RC_ERR_VALUE, "population %d is below n + 1 = %d; expected 0 (NLopt's "
                   "default) or at least %d", o->population, o->n + 1, o->n + 1);
  return RC_OK;
}

/* ---- the history ---- */

int rc_optim_history_count(const rc_optim *o) { return o->count; }

rc_optim_point rc_optim_history(const rc_optim *o, int i) {
  rc_optim_point p = {0};
  if (i < 0 || i >= o->count) return p;
  p.eval = i + 1;
  p.stage = o->hstage[i];
  p.x = &o->hx[(size_t)i * (size_t)o->n];
  p.f = o->hf[i];
  p.elapsed = o->helapsed[i];
  return p;
}

/* objective or constraint as a number to compare (NaN: the worst) */
static double rc_key(double v) { return isnan(v) ? INFINITY : v; }

/* a is strictly better than b */
static bool rc_better(const rc_optim *o, const rc_optim_eval *a, const rc_optim_eval *b) {
  double fa = rc_key(a->objective), fb = rc_key(b->objective);
  if (!o->constraint) return fa < fb;
  double ca = rc_key(a->constraint), cb = rc_key(b->constraint);
  bool ok_a = ca <= 0, ok_b = cb <= 0;
  if (ok_a != ok_b) return ok_a;
  if (ok_a) return fa < fb;
  return ca < cb || (ca == cb && fa < fb);
}

static bool rc_history_grow(rc_optim *o) {
  if (o->count < o->cap) return true;
  int cap = o->cap ? 2 * o->cap : 256;
  double *hx = realloc(o->hx, sizeof(double) * (size_t)cap * (size_t)o->n);
  if (hx) o->hx = hx;
  rc_optim_eval *hf = realloc(o->hf, sizeof *hf * (size_t)cap);
  if (hf) o->hf = hf;
  int *hs = realloc(o->hstage, sizeof *hs * (size_t)cap);
  if (hs) o->hstage = hs;
  double *he = realloc(o->helapsed, sizeof *he * (size_t)cap);
  if (he) o->helapsed = he;
  if (!hx || !hf || !hs || !he) return false;
  o->cap = cap;
  return true;
}

/* ---- evaluation ---- */

/* x of u: clamped into the bounds */
static void rc_unscale(const rc_optim *o, const double *u, double *x) {
  for (int i = 0; i < o->n; i++) {
    double v = u[i];
    if (!(v >= 0)) v = 0; /* NaN too */
    if (v > 1) v = 1;
    double xi = o->lower[i] + v * (o->upper[i] - o->lower[i]);
    if (xi < o->lower[i]) xi = o->lower[i];
    if (xi > o->upper[i]) xi = o->upper[i];
    x[i] = xi;
  }
}

static void rc_scale(const rc_optim *o, const double *x, double *u) {
  for (int i = 0; i < o->n; i++) {
    double v = (x[i] - o->lower[i]) / (o->upper[i] - o->lower[i]);
    u[i] = v < 0 ? 0 : v > 1 ? 1 : v;
  }
}

/* stop the running stage (nothing more is evaluated) */
static void rc_halt(rc_optim *o) {
  if (o->cur) nlopt_force_stop(o->cur);
}

/* evaluate at u unless a limit or the stop flag says no; false when nothing was
 * evaluated (then *f is the last evaluation, or +inf) */
static bool rc_evaluate(rc_optim *o, const double *u, rc_optim_eval *f) {
  double x[RC_OPTIM_MAX_DIM];
  double now = rc_time(o) - o->t0;
  if (o->stop && *o->stop) o->stopped = true;
  if (o->maxeval > 0 && o->count >= o->maxeval) o->limit_eval = true;
  /* a stage's share is a limit of its own (CRS2 and ISRES evaluate their whole
   * first population whatever NLopt's maxeval says) */
  bool stage_full = o->stage_end > 0 && o->count >= o->stage_end;
  if (o->maxtime > 0 && now >= o->maxtime) o->limit_time = true;
  /* with a clock, a stage's share of maxtime is kept here (not by NLopt's clock) */
  if (o->stage_tend > 0 && now >= o->stage_tend) o->stage_late = true;
  bool room = rc_history_grow(o);
  if (!room) o->stopped = true;
  if (o->stopped || o->limit_eval || o->limit_time || stage_full || o->stage_late) {
    if (stage_full) o->stage_full = true;
    rc_halt(o);
    if (o->cache_ok) {
      *f = o->cache_f;
    } else {
      memset(f, 0, sizeof *f);
      f->objective = f->constraint = HUGE_VAL;
    }
    return false;
  }
  rc_unscale(o, u, x);
  memset(f, 0, sizeof *f);
  o->fn(o->user, x, f);
  int i = o->count++;
  memcpy(&o->hx[(size_t)i * (size_t)o->n], x, sizeof(double) * (size_t)o->n);
  o->hf[i] = *f;
  o->hstage[i] = o->cur_stage;
  o->helapsed[i] = rc_time(o) - o->t0;
  if (o->best < 0 || rc_better(o, f, &o->hf[o->best])) o->best = i;
  /* the cache holds the point as NLopt gave it */
  memcpy(o->cache_u, u, sizeof(double) * (size_t)o->n);
  o->cache_f = *f;
  o->cache_ok = true;
  if (o->observer) {
    rc_optim_point p = rc_optim_history(o, i);
    if (!o->observer(o->observer_user, o, &p, o->best)) {
      o->stopped = true;
      rc_halt(o);
    }
  }
  return true;
}

/* the objective or the constraint at u for NLopt. The point just evaluated
 * again (CRS2 and ISRES take the start into their first population, a polish
 * starts at the best point): the cached value, deterministic and free. NaN is
 * kept in the history; NLopt sees the worst value */
static double rc_nl_value(rc_optim *o, unsigned n, const double *u, bool constraint) {
  rc_optim_eval f;
  const rc_optim_eval *e = &o->cache_f;
  if (!(o->cache_ok && !memcmp(o->cache_u, u, sizeof(double) * n))) {
    rc_evaluate(o, u, &f);
    e = &f;
  } else if (!constraint) {
    o->repeats++; /* the constraint at the point just evaluated is no repeat */
  }
  double v = constraint ? e->constraint : e->objective;
  return isnan(v) ? HUGE_VAL : v;
}

static double rc_nl_objective(unsigned n, const double *u, double *grad, void *data) {
  (void)grad;
  return rc_nl_value(data, n, u, false);
}

static double rc_nl_constraint(unsigned n, const double *u, double *grad, void *data) {
  (void)grad;
  return rc_nl_value(data, n, u, true);
}

/* ---- stages ---- */

static const char *rc_code_text(const rc_optim *o, nlopt_result r) {
  switch (r) {
    case NLOPT_SUCCESS:
      return "converged";
    case NLOPT_STOPVAL_REACHED:
      return "stopval reached";
    case NLOPT_FTOL_REACHED:
      return "ftol reached";
    case NLOPT_XTOL_REACHED:
      return "xtol reached";
    case NLOPT_MAXEVAL_REACHED:
      return "maxeval reached";
    case NLOPT_MAXTIME_REACHED:
      return "maxtime reached";
    case NLOPT_FORCED_STOP:
      return o->stopped                          ? "stopped"
             : o->limit_eval || o->stage_full ? "maxeval reached"
                                              : "maxtime reached";
    case NLOPT_ROUNDOFF_LIMITED:
      return "roundoff limited";
    case NLOPT_FAILURE:
      return "NLopt failure";
    case NLOPT_INVALID_ARGS:
      return "invalid arguments";
    case NLOPT_OUT_OF_MEMORY:
      return "out of memory";
    default:
      return "unknown result";
  }
}

/* an NLopt object for a stage with its tolerances, bounds and step */
static nlopt_opt rc_stage_opt(const rc_optim *o, nlopt_algorithm alg, double step) {
  unsigned n = (unsigned)o->n;
  nlopt_opt opt = nlopt_create(alg, n);
  if (!opt) return NULL;
  int bad = 0;
  bad |= nlopt_set_lower_bounds1(opt, 0.0) < 0;
  bad |= nlopt_set_upper_bounds1(opt, 1.0) < 0;
  if (o->xtol > 0) bad |= nlopt_set_xtol_abs1(opt, o->xtol) < 0;
  if (o->ftol > 0) bad |= nlopt_set_ftol_abs(opt, o->ftol) < 0;
  if (step > 0) bad |= nlopt_set_initial_step1(opt, step) < 0;
  if (bad) {
    nlopt_destroy(opt);
    return NULL;
  }
  return opt;
}

/* run stage k (1-based) from u with at most budget evaluations (0: no limit)
 * and time limit seconds (0: none) */
static rc_status rc_run_stage(rc_optim *o, int k, double *u, int budget, double limit,
                              nlopt_result *code, rc_diag *d) {
  const rc_stage *s = &o->stage[k - 1];
  double step = k == 1 ? RC_STEP_FIRST : RC_STEP_POLISH;
  nlopt_opt opt = rc_stage_opt(o, s->a ? s->a->alg : NLOPT_AUGLAG, step);
  nlopt_opt sub = NULL;
  rc_status st = RC_OK;
  if (!opt) return rc_diag_fail(d, RC_ERR_NOMEM, "cannot set up NLopt for %s", s->name);
  int bad = 0;
  if (!s->a) {
    sub = rc_stage_opt(o, s->sub->alg, step);
    if (!sub) {
      nlopt_destroy(opt);
      return rc_diag_fail(d, RC_ERR_NOMEM, "cannot set up NLopt for %s", s->name);
    }
    if (o->xtol <= 0) bad |= nlopt_set_xtol_abs1(sub, RC_SUB_XTOL) < 0;
    if (s->sub->global && o->population > 0)
      bad |= nlopt_set_population(sub, (unsigned)o->population) < 0;
    bad |= nlopt_set_local_optimizer(opt, sub) < 0;
  }
  if (s->a && s->a->global && o->population > 0)
    bad |= nlopt_set_population(opt, (unsigned)o->population) < 0;
  bad |= nlopt_set_min_objective(opt, rc_nl_objective, o) < 0;
  if (o->constraint) bad |= nlopt_add_inequality_constraint(opt, rc_nl_constraint, o, 0.0) < 0;
  if (budget > 0) bad |= nlopt_set_maxeval(opt, budget) < 0;
  if (limit > 0 && !o->clock) bad |= nlopt_set_maxtime(opt, limit) < 0;
  if (bad) {
    st = rc_diag_fail(d, RC_ERR_INTERNAL, "NLopt refused the settings of %s: %s", s->name,
                 nlopt_get_errmsg(opt) ? nlopt_get_errmsg(opt) : "no message");
    goto cleanup;
  }
  nlopt_srand((unsigned long)(o->seed + (uint64_t)k));
  o->cur = opt;
  o->cur_stage = k;
  o->stage_end = budget > 0 ? o->count + budget : 0;
  o->stage_full = o->stage_late = false;
  double fmin = 0;
  *code = nlopt_optimize(opt, u, &fmin);
  o->cur = NULL;
  o->stage_end = 0;
  o->stage_tend = 0;
  if (*code == NLOPT_INVALID_ARGS || *code == NLOPT_OUT_OF_MEMORY)
    st = rc_diag_fail(d, *code == NLOPT_OUT_OF_MEMORY ? RC_ERR_NOMEM : RC_ERR_VALUE,
                 "NLopt refused %s: %s", s->name,
                 nlopt_get_errmsg(opt) ? nlopt_get_errmsg(opt) : rc_code_text(o, *code));
cleanup:
  nlopt_destroy(sub);
  nlopt_destroy(opt);
  return st;
}

/* append to res->reason how stage `name` ended: its new evaluations (the
 * history rows it added) and, when NLopt asked again for the point just
 * evaluated, those repeats (free, but within NLopt's maxeval of the stage) */
static void rc_stage_reason(rc_optim_result *res, size_t *used, const char *name,
                            const char *code, int fresh, int repeats) {
  char rep[80] = "";
  if (repeats > 0)
    snprintf(rep, sizeof rep, "; NLopt also counted %d repeat%s of the point just evaluated",
             repeats, repeats == 1 ? "" : "s");
  int w = snprintf(res->reason + *used, sizeof res->reason - *used,
                   "%s%s: %s (%d new evaluation%s%s)", *used ? "; " : "", name, code, fresh,
                   fresh == 1 ? "" : "s", rep);
  if (w > 0 && (size_t)w < sizeof res->reason - *used) *used += (size_t)w;
}

rc_status rc_optim_run(rc_optim *o, rc_optim_fn fn, void *user, rc_optim_result *res,
                       rc_diag *diag) {
  double u[RC_OPTIM_MAX_DIM];
  memset(res, 0, sizeof *res);
  res->best = -1;
  rc_status st = rc_optim_check(o, diag);
  if (st != RC_OK) return st;
  st = rc_parse_algorithm(o, o->text, diag);
  if (st != RC_OK) return st;
  o->fn = fn;
  o->user = user;
  o->count = 0;
  o->best = -1;
  o->stopped = o->limit_eval = o->limit_time = o->stage_full = false;
  o->stage_end = 0;
  o->stage_tend = 0;
  o->cache_ok = false;
  o->repeats = 0;
  o->cur = NULL;
  o->t0 = rc_time(o);
  /* stage 0: the start */
  o->cur_stage = 0;
  rc_scale(o, o->x0, u);
  rc_optim_eval f;
  rc_evaluate(o, u, &f);
  size_t used = 0;
  res->reason[0] = '\0';
  for (int k = 1; st == RC_OK && k <= o->n_stages; k++) {
    if (o->stopped || o->limit_eval || o->limit_time) break;
    bool last = k == o->n_stages;
    int budget = 0;
    double limit = 0, elapsed = rc_time(o) - o->t0;
    if (o->maxeval > 0) {
      int left = o->maxeval - o->count;
      budget = last ? left : (int)floor(o->share * (double)(o->maxeval - 1));
      if (budget > left) budget = left;
      if (budget <= 0) continue;
    }
    if (o->maxtime > 0) {
      limit = (last ? o->maxtime : o->share * o->maxtime) - elapsed;
      if (limit <= 0 && last) break;
      if (limit <= 0) continue;
      if (o->clock) o->stage_tend = elapsed + limit;
    }
    /* a stage after the first starts from the best point so far (the u
     * NLopt gave for it when it is the cached one) */
    if (o->best >= 0 && o->best == o->count - 1 && o->cache_ok)
      memcpy(u, o->cache_u, sizeof(double) * (size_t)o->n);
    else if (o->best >= 0)
      rc_scale(o, &o->hx[(size_t)o->best * (size_t)o->n], u);
    nlopt_result code = NLOPT_SUCCESS;
    int before = o->count, repeats = o->repeats;
    st = rc_run_stage(o, k, u, budget, limit, &code, diag);
    res->last_code = code;
    rc_stage_reason(res, &used, o->stage[k - 1].name, rc_code_text(o, code), o->count - before,
                    o->repeats - repeats);
  }
  if (!used)
    snprintf(res->reason, sizeof res->reason, "%s",
             o->stopped      ? "stopped"
             : o->limit_eval ? "maxeval reached"
             : o->limit_time ? "maxtime reached"
                             : "the start only");
  res->evaluations = o->count;
  res->best = o->best;
  res->stopped = o->stopped;
  res->wall = rc_time(o) - o->t0;
  return st;
}

/* rc_tune_run.c - the tuning workflow: sample sets, the optimizer with its
 * history and progress, validation, the outputs. */
#include "optimize/rc_tune_run.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "batch/rc_batch.h"
#include "batch/rc_mpi.h"
#include "optimize/rc_tune_cycle.h"
#include "optimize/rc_tune_db.h"
#include "optimize/rc_tune_rare.h"
#include "params/rc_check.h"
#include "params/rc_tune_table.h"
#include "params/rc_units.h"
#include "results/rc_store.h"
#include "results/rc_percent.h"

struct rc_tune_job_own {
  rc_tune_job job;              /* first: the public part */
  rc_tune_eval *train, *val;
  rc_tune_db *tdb;
  rc_tune_csv *csv;
  double *start, *tuned;
  rc_tune_rare *rare;           /* validation.rare's estimate (NULL: none) */
  struct rc_replay {            /* a resume: the stored evaluations answered again */
    rc_tune_eval *train;
    rc_tune_store_replay rows;  /* every rank has them (rank 0 read them) */
    int calls;                  /* evaluations asked for so far */
    int replayed;               /* ... answered from rows */
    int bad;                    /* the first one asked at other gains than stored (0: none) */
    double bad_x[RC_TUNE_MAX];  /* its gains */
  } replay;
  /* under MPI: the stop every rank agrees on (set by rc_rank_clock) */
  volatile sig_atomic_t agreed_stop;
};

/* ---- the ranks of an MPI job (`mpirun -n P railcal tune`) ----
 * Every rank runs the same optimizer over the same objective (rc_mpi_map splits
 * each evaluation's samples and gives every rank all rows), so every rank takes
 * the same steps as long as what is not deterministic is agreed: the clock
 * (rank 0's), a stop request (any rank's) and a failed write (rank 0 writes). */

/* this rank writes the outputs, the history and the database */
static bool rc_writer(void) { return rc_mpi_rank() == 0; }

/* rank 0's clock and any rank's stop request, on every rank (rc_optim_clock) */
static double rc_rank_clock(void *user) {
  struct rc_tune_job_own *o = user;
  double v[2] = {rc_writer() ? rc_clock() : -INFINITY, o->job.stop && *o->job.stop ? 1.0 : 0.0};
  rc_mpi_max(v, 2);
  if (v[1] > 0) o->agreed_stop = 1;
  return v[0];
}

/* the optimizer's stop flag, and under MPI the agreed clock */
static void rc_arm(struct rc_tune_job_own *o, rc_optim *opt) {
  if (rc_mpi_size() > 1) {
    rc_optim_set_clock(opt, rc_rank_clock, o);
    rc_optim_set_stop_flag(opt, &o->agreed_stop);
  } else if (o->job.stop) {
    rc_optim_set_stop_flag(opt, o->job.stop);
  }
}

/* a stop was requested (under MPI: as agreed at the last evaluation) */
static bool rc_stop_asked(const struct rc_tune_job_own *o) {
  if (rc_mpi_size() > 1) return o->agreed_stop != 0;
  return o->job.stop && *o->job.stop;
}

/* st of this rank, failed on every rank when it failed on one (rank 0's write);
 * on the others diag says so */
static rc_status rc_all_ok(rc_status st, const char *what, rc_diag *diag) {
  double v = st != RC_OK;
  rc_mpi_max(&v, 1);
  if (v > 0 && st == RC_OK) {
    snprintf(diag->msg, sizeof diag->msg, "stopped: rank 0 failed %s (rank 0 names the cause)",
             what);
    st = RC_ERR_IO;
  }
  return st;
}

rc_status rc_tune_job_load(rc_tune_job **out, const char *file, rc_diag *diag) {
  struct rc_tune_job_own *o = calloc(1, sizeof *o);
  *out = NULL;
  if (o) {
    o->job.set = malloc(sizeof *o->job.set);
    o->job.spread = malloc(sizeof *o->job.spread);
    o->job.spec = malloc(sizeof *o->job.spec);
  }
  if (!o || !o->job.set || !o->job.spread || !o->job.spec) {
    rc_tune_job_free(o ? &o->job : NULL);
    snprintf(diag->msg, sizeof diag->msg, "out of memory");
    return RC_ERR_NOMEM;
  }
  rc_tune_job *j = &o->job;
  j->file = file;
  j->threads = 1;
  /* the parameters, the spreads and the tune: section, every error file:line:key */
  rc_status st = rc_file_load_run(file, NULL, 0, j->set, j->spread, diag);
  if (st == RC_OK) st = rc_tune_spec_read(file, j->spec, diag);
  *out = j;
  return st;
}

/* the synchronization check of every point: an infeasible one is left out of
 * the tuning, all of them infeasible is an error (the bounds, the actuator or
 * the oil must change, not the gains) */
static rc_status rc_tune_job_check_sync(rc_tune_job *j, rc_diag *diag) {
  const rc_tune_spec *spec = j->spec;
  j->n_sync = j->n_pts > 0 ? j->n_pts : 1;
  j->n_infeasible = 0;
  for (int k = 0; k < j->n_sync; k++) {
    char name[128];
    snprintf(name, sizeof name, "point %s", j->n_pts > 0 ? spec->pts[k].name : j->file);
    if (j->n_pts == 0)
      snprintf(name, sizeof name, j->cycle ? "%s's own scenario (not a cycle event)" : "%s",
               j->file);
    rc_status st = rc_tune_sync_check(spec, j->n_pts > 0 ? j->pt_set[k] : j->set, name,
                                      &j->sync[k], diag);
    if (st != RC_OK) return st;
    j->n_infeasible += !j->sync[k].feasible;
  }
  /* a drive cycle: its events are the tuning set, not the file's scenario */
  j->has_cycle_sync = j->cycle != NULL;
  if (j->cycle) {
    j->n_infeasible = 0;
    rc_status st = rc_tune_cycle_sync(j->cycle, spec, j->set, &j->cycle_sync, diag);
    if (st != RC_OK) return st;
    if (j->cycle_sync.infeasible < j->cycle_sync.events) return RC_OK;
    return rc_diag_fail(diag, RC_ERR_RANGE,
                        "%s: %s; expected a cycle with events the actuator can synchronize "
                        "(warmer oil, less drag, a higher upper bound of controller.sync.I_sync, "
                        "or a stronger actuator)",
                        j->file, j->cycle_sync.check.reason);
  }
  if (j->n_infeasible < j->n_sync) return RC_OK;
  int w = j->n_pts > 0 ? snprintf(diag->msg, sizeof diag->msg, "%s:%d: tune.points: ",
                                  spec->pts[0].file, spec->pts[0].line)
                       : 0;
  diag->msg[w] = '\0';
  for (int k = 0; k < j->n_sync && w >= 0 && (size_t)w < sizeof diag->msg; k++)
    w += snprintf(diag->msg + w, sizeof diag->msg - (size_t)w, "%s%s", k ? "; " : "",
                  j->sync[k].reason);
  if (w >= 0 && (size_t)w < sizeof diag->msg)
    snprintf(diag->msg + w, sizeof diag->msg - (size_t)w,
             "; expected %s the actuator can synchronize (warmer oil, less drag, a higher "
             "upper bound of controller.sync.I_sync, or a stronger actuator)",
             j->n_pts > 0 ? "at least one operating point" : "an operating point");
  return RC_ERR_RANGE;
}

rc_status rc_tune_job_prepare(rc_tune_job *j, rc_diag *diag) {
  /* a drive cycle's events as the sample sets (tune.vehicles): their sizes first */
  rc_tune_cycle_free(j->cycle);
  rc_status st = rc_tune_cycle_prepare(j->file, j->spec, j->set, j->spread, &j->cycle, diag);
  if (st == RC_OK) st = rc_tune_spec_resolve(j->spec, j->set, j->spread, diag);
  /* the operating points: parameters and spreads of each, the same mode and tunables */
  for (int k = 0; st == RC_OK && k < j->spec->n_pts; k++) {
    j->pt_set[k] = malloc(sizeof *j->pt_set[k]);
    j->pt_spread[k] = malloc(sizeof *j->pt_spread[k]);
    j->n_pts = k + 1;
    if (!j->pt_set[k] || !j->pt_spread[k]) {
      snprintf(diag->msg, sizeof diag->msg, "out of memory");
      return RC_ERR_NOMEM;
    }
    st = rc_tune_point_load(j->spec, k, j->set, j->pt_set[k], j->pt_spread[k], diag);
  }
  if (st == RC_OK && j->spec->rare && j->spread->n < 1)
    st = rc_diag_fail(diag, RC_ERR_VALUE, "%s: tune.validation.rare: %s has no spread inputs: "
                      "nothing to estimate; expected a spread: section", j->spec->rare_where,
                      j->file);
  if (st == RC_OK) st = rc_tune_job_check_sync(j, diag);
  if (st == RC_OK) st = rc_tune_optimizer_new(j->spec, &j->opt, diag);
  return st;
}

/* one parameter set and its spreads, as text */
static void rc_fp_set(FILE *m, const rc_param_set *set, const rc_spread_set *spread) {
  rc_params_dump_stored(&set->p, m);
  for (int i = 0; i < spread->n; i++) {
    const rc_spread *x = &spread->s[i];
    fprintf(m, "spread %d %d %d %.17g %.17g %.17g %.17g\n", (int)x->id, x->element, (int)x->kind,
            x->mean, x->sd, x->lo, x->hi);
  }
}

/* the inputs of a prepared job as text, one "name value" a line (malloc'ed; NULL
 * when out of memory): the format line, the effective parameters and spreads of
 * the file and of every point, every option of the tune: section by its key,
 * the tunables, constraints and weights; what rc_tune_job_fingerprint hashes and
 * a resume compares line by line (tune_resume.inputs) */
static char *rc_tune_job_inputs(const rc_tune_job *j) {
  char *text = NULL;
  size_t len = 0;
  FILE *m = open_memstream(&text, &len);
  if (!m) return NULL;
  const rc_tune_spec *s = j->spec;
  fprintf(m, "railcal tune inputs %s\n", RC_TUNE_STORE_FORMAT);
  rc_fp_set(m, j->set, j->spread);
  for (int k = 0; k < j->n_pts; k++) rc_fp_set(m, j->pt_set[k], j->pt_spread[k]);
  /* every option of the tune table by its key, then the lists */
#define RC_FP_STAT(f, has) fprintf(m, "%d\n", (int)s->f);
#define RC_FP_REAL(f, has) fprintf(m, "%.17g\n", s->f);
#define RC_FP_OPTREAL(f, has) fprintf(m, "%d %.17g\n", (int)s->has, s->f);
#define RC_FP_TEXT(f, has) fprintf(m, "%s\n", s->f);
#define RC_FP_INT(f, has) fprintf(m, "%d\n", s->f);
#define RC_FP_I64(f, has) fprintf(m, "%lld\n", (long long)s->f);
#define RC_FP_PLAN(f, has) fprintf(m, "%d\n", (int)s->f);
#define RC_FP_VALPLAN(f, has) fprintf(m, "%d\n", (int)s->f);
#define RC_FP_FRONT(f, has) fprintf(m, "%s\n", s->f);
#define RC_FP_FAILS(f, has) fprintf(m, "%s\n", s->f);
#define RC_FP_(id, key, field, type, has, unit, def, lo, hi, flags, doc_default, help) \
  fprintf(m, "tune.%s ", key);                                                          \
  RC_FP_##type(field, has)
  RC_TUNE_TABLE(RC_FP_)
#undef RC_FP_
  for (int i = 0; i < s->n; i++)
    fprintf(m, "tunable %s %.17g %.17g %.17g\n", rc_param_infos[s->t[i].id].path, s->t[i].lower,
            s->t[i].upper, s->t[i].start);
  for (int k = 0; k < s->n_con; k++)
    fprintf(m, "constraint %d %d %.17g\n", (int)s->con[k].metric, (int)s->con[k].stat,
            s->con[k].bound);
  for (int k = 0; k < s->n_pts; k++) fprintf(m, "point %s weight %.17g\n", s->pts[k].name,
                                             s->pts[k].weight);
  if (fclose(m) != 0) {
    free(text);
    return NULL;
  }
  return text;
}

void rc_tune_job_fingerprint(const rc_tune_job *j, char *out, size_t size) {
  char fp[RC_FINGERPRINT_SIZE] = "";
  char *text = rc_tune_job_inputs(j);
  if (text) rc_fingerprint(text, "tune", "", 0, 0, NULL, NULL, fp);
  free(text);
  /* no memory for the text: "" (then every rank that ran out agrees with no one) */
  snprintf(out, size, "%s", fp);
}

const char *rc_tune_job_algorithm(const rc_tune_job *j) {
  return j->opt ? rc_optim_algorithm(j->opt) : "";
}

void rc_tune_job_free(rc_tune_job *j) {
  if (!j) return;
  struct rc_tune_job_own *o = (struct rc_tune_job_own *)j;
  rc_tune_db_close(o->tdb);
  /* a history still open: the run did not write its outputs, so none is left */
  rc_tune_csv_discard(o->csv);
  rc_tune_eval_free(o->train);
  rc_tune_eval_free(o->val);
  rc_tune_rare_free(o->rare);
  free(o->rare);
  rc_tune_store_replay_free(&o->replay.rows);
  rc_optim_free(j->opt);
  rc_tune_cycle_free(j->cycle);
  for (int k = 0; k < j->n_pts; k++) {
    free(j->pt_set[k]);
    free(j->pt_spread[k]);
  }
  free(o->start);
  free(o->tuned);
  free(j->spec);
  free(j->spread);
  free(j->set);
  free(o);
}

/* ---- progress and history, after every evaluation ---- */

typedef struct rc_watch {
  rc_tune_db *db;
  rc_tune_csv *csv;
  FILE *progress;
  bool tty;
  double t0, t_last;
  int maxeval;
  int *raise_signal;   /* the test seam's signal (the job's, cleared once raised) */
  uint64_t raise_at;   /* after this evaluation is written */
  struct rc_replay *replay;  /* the stored evaluations of a resume (rows.n 0: none) */
  int committed;       /* evaluations in the database (--db), the stored ones included */
  rc_status failed;
  rc_diag diag;
} rc_watch;

static void rc_progress_line(rc_watch *w, const rc_optim *o, int count, int best, bool final) {
  if (!w->progress) return;
  double now = rc_clock();
  if (!final && now - w->t_last < (w->tty ? 0.25 : 5.0)) return;
  w->t_last = now;
  char el[32], total[32] = "", again[64] = "";
  rc_duration(now - w->t0, el, sizeof el);
  if (w->maxeval > 0) snprintf(total, sizeof total, "/%d", w->maxeval);
  if (w->replay->rows.n > 0)
    snprintf(again, sizeof again, " (replayed %d of %d stored)", w->replay->replayed,
             w->replay->rows.n);
  rc_optim_point b = rc_optim_history(o, best);
  char bo[RC_PCT_LEN + 4];
  rc_pct_format(b.f.aux[RC_TUNE_AUX_BLOCKOUT], bo, sizeof bo);
  double k;
  const char *ms = rc_units_display("s", &k); /* the objective is a time, as t_engage */
  fprintf(w->progress, "%stune: %d%s evaluation%s%s  best %.6g %s  block-outs %s  elapsed %s%s",
          w->tty ? "\r" : "", count, total, count == 1 && !total[0] ? "" : "s", again,
          k * b.f.objective, ms, bo, el, w->tty ? "\033[K" : "\n");
  if (final && w->tty) fputc('\n', w->progress);
  fflush(w->progress);
}

/* the objective of a resume: evaluation k answered from the database when k is
 * stored at the same gains (bit for bit), else simulated; a point other than the
 * stored one is not evaluated (rc_observe stops the run) */
static void rc_replay_objective(void *user, const double *x, rc_optim_eval *out) {
  struct rc_replay *r = user;
  const rc_tune_store_replay *rows = &r->rows;
  int k = r->calls++;
  size_t nx = (size_t)rows->n_x;
  if (!r->bad && k < rows->n && memcmp(rows->x + (size_t)k * nx, x, nx * sizeof *x) == 0) {
    const double *f = rows->f + (size_t)k * (size_t)rows->n_f;
    out->objective = f[0];
    out->constraint = f[1];
    memcpy(out->aux, f + 2, sizeof out->aux);
    r->replayed++;
    return;
  }
  if (!r->bad && k < rows->n) {
    r->bad = k + 1;
    memcpy(r->bad_x, x, nx * sizeof *x);
  }
  if (r->bad) {
    out->objective = out->constraint = HUGE_VAL;
    return;
  }
  rc_tune_objective(r->train, x, out);
}

/* the message of a stored point the optimizer did not ask for again */
static rc_status rc_replay_refuse(const struct rc_replay *r, const rc_tune_spec *spec,
                                  rc_diag *diag) {
  const double *sx = r->rows.x + (size_t)(r->bad - 1) * (size_t)r->rows.n_x;
  int i = 0;
  while (i + 1 < spec->n && memcmp(&sx[i], &r->bad_x[i], sizeof *sx) == 0) i++;
  return rc_diag_fail(diag, RC_ERR_VALUE,
                      "cannot resume: evaluation %d of the database was at %s = %.17g, this run "
                      "asks for %.17g: the optimizer does not repeat the stored run (another "
                      "railcal or NLopt build?); expected the railcal that ran it (nothing was "
                      "mixed: the database is as it was)",
                      r->bad, rc_param_infos[spec->t[i].id].path, sx[i], r->bad_x[i]);
}

static bool rc_observe(void *user, const rc_optim *o, const rc_optim_point *p, int best) {
  rc_watch *w = user;
  const char *stage = rc_optim_stage_name(o, p->stage);
  if (w->replay->bad) {
    w->failed = RC_ERR_VALUE;
    return false;
  }
  /* a replayed evaluation is in the database already; the CSV is written anew */
  bool stored = p->eval <= w->replay->rows.n;
  rc_status st = w->db && !stored ? rc_tune_db_history(w->db, p, stage, &w->diag) : RC_OK;
  if (st == RC_OK && w->db) w->committed = p->eval;
  if (st == RC_OK) st = rc_tune_csv_row(w->csv, p, stage, &w->diag);
  st = rc_all_ok(st, "to write the history", &w->diag);
  if (st != RC_OK) {
    w->failed = st;
    return false;
  }
  rc_progress_line(w, o, p->eval, best, false);
  /* the test seam: a stop or kill once this evaluation is in the history */
  if (*w->raise_signal && (uint64_t)p->eval == w->raise_at) {
    int sig = *w->raise_signal;
    *w->raise_signal = 0;
    raise(sig); /* a SIGINT's handler has set the stop on return */
  }
  return true;
}

/* ---- the run ---- */

/* point k's figures with the start and the tuned gains on both sets, outside
 * the tuned objective (an infeasible point) */
static rc_status rc_tune_eval_aside(rc_tune_job *j, int k, rc_tune_outcome *r, rc_diag *diag) {
  const rc_tune_spec *spec = j->spec;
  for (int set = 0; set < 2; set++) {
    rc_tune_eval *e = NULL;
    rc_status st = rc_tune_eval_new(j->pt_set[k], j->pt_spread[k], spec,
                                    set ? spec->val_plan : spec->plan,
                                    (uint64_t)(set ? spec->val_seed : spec->seed),
                                    set ? spec->val_samples : spec->samples, j->threads, &e, diag);
    if (st != RC_OK) return st;
    rc_tune_eval_run(e, r->start, &r->pt[2 * set][k]);
    rc_tune_eval_run(e, r->tuned, &r->pt[2 * set + 1][k]);
    rc_tune_eval_free(e);
  }
  return RC_OK;
}

/* the points tuned: the feasible ones (rc_tune_job_check_sync), their indices
 * into act; returns how many */
static int rc_active_points(const rc_tune_job *j, int *act) {
  int n_act = 0;
  for (int k = 0; k < j->n_pts; k++)
    if (j->sync[k].feasible) act[n_act++] = k;
  return n_act;
}

/* the fixed sample set and the validation set: over the points tuned, or over
 * the file itself without points */
static rc_status rc_open_sets(rc_tune_job *j, const int *act, int n_act, rc_diag *diag) {
  struct rc_tune_job_own *o = (struct rc_tune_job_own *)j;
  const rc_tune_spec *spec = j->spec;
  rc_status st;
  if (j->n_pts > 0) {
    double w[RC_TUNE_PTS_MAX];
    const rc_param_set *ps[RC_TUNE_PTS_MAX];
    const rc_spread_set *ss[RC_TUNE_PTS_MAX];
    for (int a = 0; a < n_act; a++) {
      w[a] = spec->pts[act[a]].weight;
      ps[a] = j->pt_set[act[a]];
      ss[a] = j->pt_spread[act[a]];
    }
    st = rc_tune_eval_new_points(n_act, ps, ss, w, spec, spec->plan, (uint64_t)spec->seed,
                                 spec->samples, j->threads, &o->train, diag);
    if (st == RC_OK)
      st = rc_tune_eval_new_points(n_act, ps, ss, w, spec, spec->val_plan,
                                   (uint64_t)spec->val_seed, spec->val_samples, j->threads,
                                   &o->val, diag);
  } else if (j->cycle) {
    st = rc_tune_cycle_eval_new(j->cycle, false, j->set, j->spread, spec, j->threads, &o->train,
                                diag);
    if (st == RC_OK)
      st = rc_tune_cycle_eval_new(j->cycle, true, j->set, j->spread, spec, j->threads, &o->val,
                                  diag);
  } else {
    st = rc_tune_eval_new(j->set, j->spread, spec, spec->plan, (uint64_t)spec->seed,
                          spec->samples, j->threads, &o->train, diag);
    if (st == RC_OK)
      st = rc_tune_eval_new(j->set, j->spread, spec, spec->val_plan, (uint64_t)spec->val_seed,
                            spec->val_samples, j->threads, &o->val, diag);
  }
  return st;
}

/* a resume under MPI: rank 0's stored evaluations on every rank */
static rc_status rc_share_replay(rc_tune_store_replay *rows, rc_diag *diag) {
  int head[3] = {rows->n, rows->n_x, rows->n_f};
  rc_mpi_bcast(head, sizeof head);
  if (head[0] == 0) return RC_OK;
  size_t nx = (size_t)head[0] * (size_t)head[1], nf = (size_t)head[0] * (size_t)head[2];
  rc_status st = RC_OK;
  if (!rc_writer()) {
    rows->n = head[0];
    rows->n_x = head[1];
    rows->n_f = head[2];
    rows->x = malloc(sizeof *rows->x * nx);
    rows->f = malloc(sizeof *rows->f * nf);
    if (!rows->x || !rows->f) st = rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory");
  }
  st = rc_all_ok(st, "to read the stored evaluations", diag);
  if (st != RC_OK) return st;
  rc_mpi_bcast(rows->x, sizeof *rows->x * nx);
  rc_mpi_bcast(rows->f, sizeof *rows->f * nf);
  return RC_OK;
}

/* the sample sets and the outputs (rank 0's: the database, the history), on
 * every rank or, naming the ranks that are not ready, on none */
static rc_status rc_run_setup(rc_tune_job *j, const int *act, int n_act, rc_diag *diag) {
  struct rc_tune_job_own *o = (struct rc_tune_job_own *)j;
  const rc_tune_spec *spec = j->spec;
  rc_status st = rc_open_sets(j, act, n_act, diag);
  char *inputs = st == RC_OK && j->db && rc_writer() ? rc_tune_job_inputs(j) : NULL;
  if (st == RC_OK && j->db && rc_writer() && !inputs)
    st = rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory");
  if (st == RC_OK && j->db && rc_writer())
    st = rc_tune_db_open(j->db, j->file, rc_optim_algorithm(j->opt), spec, inputs, j->resume,
                         &o->tdb, &o->replay.rows, diag);
  free(inputs);
  if (st == RC_OK && o->tdb)
    st = rc_tune_db_sync(o->tdb, spec, j->file, j->n_sync, j->sync,
                         j->has_cycle_sync ? &j->cycle_sync.check : NULL, diag);
  if (st == RC_OK && rc_writer()) st = rc_tune_csv_open(j->history, spec, j->force, &o->csv, diag);
  /* validation.rare without --db: its own database, a new file */
  char rdb[4096];
  struct stat sb;
  if (st == RC_OK && spec->rare && !j->db && rc_writer()) {
    rc_tune_rare_db_path(NULL, j->out, rdb, sizeof rdb);
    if (stat(rdb, &sb) == 0)
      st = rc_diag_fail(diag, RC_ERR_IO, "%s (the database of validation.rare, %s) exists; "
                        "expected a new file: remove it, or give --db", rdb, spec->rare_where);
  }
  if (rc_mpi_size() > 1) {
    /* every rank ready, or rank 0 names the ones that are not */
    rc_diag all = {{0}};
    st = rc_mpi_agree(st, diag, NULL, &all);
    if (st != RC_OK) *diag = all;
  }
  if (st == RC_OK && rc_mpi_size() > 1) st = rc_share_replay(&o->replay.rows, diag);
  return st;
}

/* the optimizer over the sample set, the history and the progress line after
 * every evaluation; on success the best gains in r->tuned */
static rc_status rc_run_optimizer(rc_tune_job *j, rc_tune_outcome *r, rc_diag *diag) {
  struct rc_tune_job_own *o = (struct rc_tune_job_own *)j;
  if (j->on_start) j->on_start(j->user, j);
  rc_watch watch = {.db = o->tdb,
                    .csv = o->csv,
                    .progress = j->progress,
                    .tty = j->progress_tty,
                    .t0 = rc_clock(),
                    .maxeval = j->spec->maxeval,
                    .raise_signal = &j->raise_signal,
                    .raise_at = j->raise_at,
                    .replay = &o->replay,
                    .committed = o->replay.rows.n};
  rc_optim_set_observer(j->opt, rc_observe, &watch);
  rc_arm(o, j->opt);

  r->failed_at = RC_TUNE_AT_OPTIMIZER;
  o->replay.train = o->train;
  rc_status st = rc_optim_run(j->opt, rc_replay_objective, &o->replay, &r->res, diag);
  bool signalled = rc_stop_asked(o);
  r->replayed = o->replay.replayed;
  r->committed = watch.committed;
  if (o->replay.bad) {
    /* refused as bad input: the database keeps its status */
    r->failed_at = RC_TUNE_AT_SETUP;
    r->status = "interrupted";
    return rc_replay_refuse(&o->replay, j->spec, diag);
  }
  if (r->res.evaluations > 0) rc_progress_line(&watch, j->opt, r->res.evaluations, r->res.best, true);
  if (watch.failed != RC_OK) {
    r->failed_at = RC_TUNE_AT_RUN;
    *diag = watch.diag;
    return watch.failed;
  }
  if (st != RC_OK || r->res.best < 0) {
    if (!diag->msg[0]) snprintf(diag->msg, sizeof diag->msg, "no evaluation was done");
    if (st == RC_OK) {
      r->status = "interrupted";
      st = RC_ERR_INTERNAL;
    }
    return st;
  }
  r->failed_at = RC_TUNE_AT_RUN;
  rc_optim_point best = rc_optim_history(j->opt, r->res.best);
  r->best_eval = best.eval;
  memcpy(o->tuned, best.x, sizeof *o->tuned * (size_t)j->spec->n);
  r->stopped = r->res.stopped || signalled;
  return RC_OK;
}

/* gains x on one sample set: its figures into *all, each point tuned's into
 * pt[act[a]] */
static void rc_eval_points(rc_tune_eval *e, const double *x, rc_tune_figures *all,
                           rc_tune_figures *pt, const int *act, int n_act) {
  rc_tune_eval_run(e, x, all);
  for (int a = 0; a < n_act; a++) pt[act[a]] = *rc_tune_eval_point(e, a);
}

/* a gain the sample set does not identify (rc_tune_identified by the figures
 * in) back at the tuned file's value, which the overlay and the DCM then leave
 * in place; true when one moved */
static bool rc_keep_unidentified(const rc_tune_job *j, const rc_tune_figures *in, double *x) {
  bool moved = false;
  for (int i = 0; i < j->spec->n; i++) {
    rc_param_id id = j->spec->t[i].id;
    if (rc_tune_identified(in, id)) continue;
    double v = rc_param_get(&j->set->p, id, 0);
    moved = moved || memcmp(&v, &x[i], sizeof v) != 0;
    x[i] = v;
  }
  return moved;
}

/* before and after on the sample set (deterministic: the numbers of the
 * history again) and on the validation set; the gains the sample set does not
 * identify at the file's values before the validation, as the overlay has them */
static rc_status rc_run_validate(rc_tune_job *j, const int *act, int n_act, rc_tune_outcome *r,
                                 rc_diag *diag) {
  struct rc_tune_job_own *o = (struct rc_tune_job_own *)j;
  rc_optim_point best = rc_optim_history(j->opt, r->res.best);
  r->sum = (rc_tune_summary){.param_file = j->file,
                             .algorithm = rc_optim_algorithm(j->opt),
                             .status = r->stopped ? "interrupted" : "done",
                             .reason = r->res.reason,
                             .evaluations = r->res.evaluations,
                             .wall = r->res.wall,
                             .start = o->start,
                             .tuned = o->tuned};
  rc_tune_summary *sum = &r->sum;
  double t_val = rc_clock();
  rc_eval_points(o->train, o->start, &sum->in_before, r->pt[0], act, n_act);
  rc_eval_points(o->train, o->tuned, &sum->in_after, r->pt[1], act, n_act);
  /* no sample ran their state: the same figures with the file's values */
  if (rc_keep_unidentified(j, &sum->in_after, o->tuned))
    rc_eval_points(o->train, o->tuned, &sum->in_after, r->pt[1], act, n_act);
  rc_optim_point first = rc_optim_history(j->opt, 0);
  if (!(memcmp(&sum->in_after.objective, &best.f.objective, sizeof(double)) == 0 &&
        memcmp(&sum->in_before.objective, &first.f.objective, sizeof(double)) == 0)) {
    snprintf(diag->msg, sizeof diag->msg,
             "internal error: the objective is not reproducible (%.17g vs %.17g)",
             sum->in_after.objective, best.f.objective);
    return RC_ERR_INTERNAL;
  }
  rc_eval_points(o->val, o->start, &sum->val_before, r->pt[2], act, n_act);
  rc_eval_points(o->val, o->tuned, &sum->val_after, r->pt[3], act, n_act);
  /* an infeasible point, not tuned: its figures for the record */
  rc_status st = RC_OK;
  for (int k = 0; k < j->n_pts && st == RC_OK; k++)
    if (!j->sync[k].feasible) st = rc_tune_eval_aside(j, k, r, diag);
  if (st != RC_OK) return st;
  r->t_val = rc_clock() - t_val;
  r->status = sum->status;
  return RC_OK;
}

/* the outputs (rank 0's): overlay, DCM file, the history closed, the database's
 * figures; failed on every rank when they failed on rank 0 */
static rc_status rc_run_write(rc_tune_job *j, rc_tune_outcome *r, rc_diag *diag) {
  struct rc_tune_job_own *o = (struct rc_tune_job_own *)j;
  const rc_tune_spec *spec = j->spec;
  const rc_tune_summary *sum = &r->sum;
  rc_status st = RC_OK;
  if (rc_writer()) st = rc_tune_write_overlay(j->out, spec, sum, j->force, diag);
  if (st == RC_OK && rc_writer()) st = rc_tune_write_dcm(j->dcm, spec, sum, j->force, diag);
  if (st == RC_OK) {
    rc_tune_csv *c = o->csv;
    o->csv = NULL;
    st = rc_tune_csv_close(c, diag);
  }
  if (st == RC_OK && o->tdb)
    st = rc_tune_db_finish(o->tdb, o->tuned, &sum->in_before, &sum->in_after, &sum->val_before,
                           &sum->val_after, r->status, diag);
  if (st == RC_OK && o->tdb && j->n_pts > 0)
    st = rc_tune_db_points(o->tdb, spec, r->pt, diag);
  /* the validation's blocking warning, for the report */
  char warn[512];
  if (st == RC_OK && o->tdb && rc_tune_blocking_warning(sum, warn, sizeof warn))
    st = rc_tune_db_warning(o->tdb, "validation", "after", "blocking_assumption",
                            &sum->val_after.blocking,
                            strncmp(warn, "warning: ", 9) == 0 ? warn + 9 : warn, diag);
  st = rc_all_ok(st, "to write the outputs", diag);
  if (st != RC_OK) r->status = "failed";
  return st;
}

/* validation.rare: the subset simulation of the tuned gains after the outputs
 * are written, its row of tune_rare; a stop ends it after the level in flight */
static rc_status rc_run_rare(rc_tune_job *j, rc_tune_outcome *r, rc_diag *diag) {
  struct rc_tune_job_own *o = (struct rc_tune_job_own *)j;
  o->rare = calloc(1, sizeof *o->rare);
  if (!o->rare) return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory");
  rc_tune_rare_in in = {.set = j->set, .spread = j->spread, .tuned = o->tuned,
                        .overlay = j->out, .db = j->db, .resume = false,
                        .threads = j->threads, .exe = j->exe, .version = j->version,
                        .stop = j->stop, .progress = j->progress};
  rc_status st = rc_tune_rare_run(j->spec, &in, o->rare, diag);
  if (o->rare->study.ss) r->rare = o->rare;
  if (st == RC_OK && !o->rare->study.complete) r->stopped = true;
  rc_tune_store_rare_row row;
  if (st == RC_OK && rc_writer() && o->tdb) {
    rc_tune_rare_row(o->rare, &row);
    st = rc_tune_db_rare(o->tdb, &row, diag);
  }
  st = rc_all_ok(st, "the rare-event estimate", diag);
  if (st != RC_OK) r->status = "failed";
  return st;
}

rc_status rc_tune_job_run(rc_tune_job *j, rc_tune_outcome *r, rc_diag *diag) {
  struct rc_tune_job_own *o = (struct rc_tune_job_own *)j;
  const rc_tune_spec *spec = j->spec;
  memset(r, 0, sizeof *r);
  r->failed_at = RC_TUNE_AT_SETUP;
  r->status = "failed";

  o->start = malloc(sizeof *o->start * (size_t)spec->n);
  o->tuned = malloc(sizeof *o->tuned * (size_t)spec->n);
  if (!o->start || !o->tuned) {
    snprintf(diag->msg, sizeof diag->msg, "out of memory");
    return RC_ERR_NOMEM;
  }
  r->start = o->start;
  r->tuned = o->tuned;
  for (int i = 0; i < spec->n; i++) o->start[i] = spec->t[i].start;

  /* the sample sets and the outputs, then optimize, validate, write */
  int act[RC_TUNE_PTS_MAX];
  int n_act = rc_active_points(j, act);
  rc_status st = rc_run_setup(j, act, n_act, diag);
  r->committed = o->tdb ? o->replay.rows.n : 0;
  if (st != RC_OK) return st;
  st = rc_run_optimizer(j, r, diag);
  if (st == RC_OK) st = rc_run_validate(j, act, n_act, r, diag);
  if (st == RC_OK) st = rc_run_write(j, r, diag);
  if (st == RC_OK && spec->rare && !r->stopped) st = rc_run_rare(j, r, diag);
  /* a run that did not finish: its status in the database */
  if (st != RC_OK && o->tdb) {
    rc_diag d2;
    rc_tune_db_set_status(o->tdb, r->status, &d2);
  }
  return st;
}

/* one more calibration of the front at spec's bound, warm-started from prev's
 * gains, into p->x */
static rc_status rc_front_calibrate(struct rc_tune_job_own *o, rc_tune_spec *spec,
                                    const rc_tune_front_point *prev, rc_tune_front_point *p,
                                    rc_diag *diag) {
  for (int t = 0; t < spec->n; t++) spec->t[t].start = prev->x[t];
  rc_optim *opt = NULL;
  rc_status st = rc_tune_optimizer_new(spec, &opt, diag);
  if (st != RC_OK) return st;
  rc_arm(o, opt);
  rc_tune_eval_set_spec(o->train, spec);
  rc_optim_result res;
  st = rc_optim_run(opt, rc_tune_objective, o->train, &res, diag);
  if (st == RC_OK && res.best >= 0) {
    rc_optim_point best = rc_optim_history(opt, res.best);
    memcpy(p->x, best.x, sizeof *p->x * (size_t)spec->n);
    p->evaluations = res.evaluations;
  }
  rc_optim_free(opt);
  return st;
}

/* point p's figures on both sets and its overlay and DCM file (i: 1-based) */
static rc_status rc_front_write(struct rc_tune_job_own *o, const rc_tune_spec *spec,
                                const rc_tune_outcome *first, int i, rc_tune_front_point *p,
                                rc_diag *diag) {
  rc_tune_job *j = &o->job;
  rc_tune_eval_set_spec(o->train, spec);
  rc_tune_eval_set_spec(o->val, spec);
  rc_tune_eval_run(o->train, p->x, &p->in);
  if (rc_keep_unidentified(j, &p->in, p->x)) rc_tune_eval_run(o->train, p->x, &p->in);
  rc_tune_eval_run(o->val, p->x, &p->val);
  rc_tune_front_path(j->out, i, p->overlay, sizeof p->overlay);
  rc_tune_front_path(j->dcm, i, p->dcm, sizeof p->dcm);
  rc_tune_summary sum = first->sum;
  sum.tuned = p->x;
  sum.in_after = p->in;
  sum.val_after = p->val;
  sum.evaluations = p->evaluations;
  rc_status st = RC_OK;
  if (rc_writer()) st = rc_tune_write_overlay(p->overlay, spec, &sum, j->force, diag);
  if (st == RC_OK && rc_writer()) st = rc_tune_write_dcm(p->dcm, spec, &sum, j->force, diag);
  return rc_all_ok(st, "to write the front", diag);
}

rc_status rc_tune_job_front(rc_tune_job *j, const rc_tune_outcome *first, rc_tune_front *f,
                            rc_diag *diag) {
  struct rc_tune_job_own *o = (struct rc_tune_job_own *)j;
  rc_tune_spec *spec = malloc(sizeof *spec);
  if (!spec) {
    snprintf(diag->msg, sizeof diag->msg, "out of memory");
    return RC_ERR_NOMEM;
  }
  *spec = *j->spec;
  /* k bounds from the given one toward the start's value, the last one step above it */
  rc_status st = RC_OK;
  for (int i = 0; i < f->k && st == RC_OK; i++) {
    rc_tune_front_point *p = &f->pts[i];
    memset(p, 0, sizeof *p);
    p->bound = rc_tune_front_bound(j->spec, &first->sum, f, i);
    spec->con[f->con].bound = p->bound;
    if (i == 0) {
      memcpy(p->x, first->tuned, sizeof *p->x * (size_t)spec->n);
      p->evaluations = first->res.evaluations;
    } else {
      st = rc_front_calibrate(o, spec, &f->pts[i - 1], p, diag);
      if (st != RC_OK) break;
    }
    st = rc_front_write(o, spec, first, i + 1, p, diag);
    if (rc_stop_asked(o)) break;
  }
  rc_tune_eval_set_spec(o->train, j->spec);
  rc_tune_eval_set_spec(o->val, j->spec);
  if (st == RC_OK && o->tdb) st = rc_tune_db_front(o->tdb, j->spec, f->con, &first->sum.in_before,
                                                  &first->sum.val_before, f->pts, f->k, diag);
  st = rc_all_ok(st, "to write the front", diag);
  free(spec);
  return st;
}

/* rc_rare_study.c - subset simulation on the lane engine, its levels in the database. */
#include "batch/rc_rare_study.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include "batch/rc_batch.h"
#include "batch/rc_mpi.h"
#include "batch/rc_stats.h"
#include "core/rc_metrics.h"
#include "params/rc_params.h"
#include "results/rc_json.h"
#include "results/rc_percent.h"
#include "results/rc_store.h"

/* the evaluation context: the model, the workers, the states of one call */
typedef struct rc_rare_eval {
  const rc_rare_config *cfg;
  rc_batch_ctx ctx;
  rc_worker *workers[1024];
  int threads;
  const double *x;       /* the call's states (n x d) */
  const uint64_t *id;
  double *g;
  int32_t *aux;
  double *bs;            /* the call's blocking_safety per state (bs_cap of them) */
  uint64_t bs_cap;
  rc_blocking_range *blocking; /* the study's, every evaluated run joins it */
  rc_blocking_range level;     /* the runs since the last committed level */
  double t0;             /* the estimate's start, for the progress lines */
} rc_rare_eval;

/* the input values of state x (documented units) */
static void rc_rare_inputs(const rc_spread_set *sp, const double *x, double *value) {
  for (int j = 0; j < sp->n; j++) value[j] = rc_spread_quantile(&sp->s[j], rc_subset_u(x[j]));
}

/* job j: the spread inputs of state j and its noise stream */
static bool rc_rare_job(void *user, uint64_t j, rc_params *p, uint64_t *sample,
                        rc_sample_row *row) {
  const rc_rare_eval *e = user;
  const rc_spread_set *sp = e->cfg->spread;
  rc_rare_inputs(sp, e->x + j * (uint64_t)sp->n, row->input);
  for (int k = 0; k < sp->n; k++) rc_spread_apply(&sp->s[k], p, row->input[k]);
  *sample = e->id[j];
  return true;
}

/* the margin of the study's failure set */
static double rc_rare_margin(unsigned failure_set, const rc_result *res) {
  if (!rc_outcome_is_simulated(res->outcome)) return NAN;
  if (failure_set && rc_outcome_is_failure(res->outcome) &&
      !(failure_set & RC_OUTCOME_BIT(res->outcome)))
    return 1.0; /* a failure outside the set: a success */
  return res->margin;
}

static void rc_rare_done(void *user, uint64_t j, const rc_sample_row *row) {
  rc_rare_eval *e = user;
  e->g[j] = rc_rare_margin(e->cfg->failure_set, &row->res);
  e->aux[j] = (int32_t)row->res.outcome;
  if (e->bs) e->bs[j] = row->res.blocking_safety;
}

/* the estimator's callback: n states on the lane engine, all threads */
static void rc_rare_g(void *user, const double *x, const uint64_t *id, uint64_t n, double *g,
                      int32_t *aux) {
  rc_rare_eval *e = user;
  e->x = x;
  e->id = id;
  e->g = g;
  e->aux = aux;
  /* blocking_safety per state, joined in index order after the threads */
  if (n > e->bs_cap) {
    double *b = realloc(e->bs, (size_t)n * sizeof *b);
    if (b) e->bs = b, e->bs_cap = n;
  }
  double *bs = n <= e->bs_cap ? e->bs : NULL, *keep = e->bs;
  e->bs = bs;
  rc_mpi_eval(&e->ctx, e->workers, e->threads, n, rc_rare_job, e, rc_rare_done, e);
  for (uint64_t j = 0; bs && j < n; j++) {
    rc_blocking_range_add(e->blocking, bs[j]);
    rc_blocking_range_add(&e->level, bs[j]);
  }
  e->bs = keep;
}

/* the options' fingerprint of an estimate, compared on resume */
static void rc_rare_fingerprint(const rc_rare_config *cfg, char *buf, size_t size) {
  const rc_subset_opts *o = &cfg->opts;
  char fs[128] = "all";
  if (cfg->failure_set) rc_failure_set_format(cfg->failure_set, fs, sizeof fs);
  int n = snprintf(buf, size, "n_level %llu p0 %.17g proposal %.17g max_levels %d target_cov %.17g "
                   "seed %llu failures %s",
                   (unsigned long long)o->n_level, o->p0, o->proposal, o->max_levels,
                   o->target_cov, (unsigned long long)o->seed, fs);
  for (int i = 0; i < cfg->n_sets && n > 0 && (size_t)n < size; i++)
    n += snprintf(buf + n, size - (size_t)n, " --set %s", cfg->sets[i]);
}

void rc_rare_study_fingerprint(const rc_rare_config *cfg, char out[17]) {
  char opts[2048], *dump = NULL, seed[32];
  size_t len = 0;
  rc_rare_fingerprint(cfg, opts, sizeof opts);
  FILE *f = open_memstream(&dump, &len);
  if (f) {
    rc_params_dump_stored(&cfg->set->p, f);
    fclose(f);
  }
  const char *key[RC_SUBSET_MAX_DIMS], *dist[RC_SUBSET_MAX_DIMS];
  int d = cfg->spread->n < RC_SUBSET_MAX_DIMS ? cfg->spread->n : RC_SUBSET_MAX_DIMS;
  for (int j = 0; j < d; j++) key[j] = cfg->spread->s[j].path, dist[j] = cfg->spread->s[j].text;
  snprintf(seed, sizeof seed, "%llu", (unsigned long long)cfg->opts.seed);
  rc_fingerprint(dump ? dump : "", seed, opts, cfg->opts.n_level, d, key, dist, out);
  free(dump);
}

/* ---- the database ---- */

typedef struct rc_rare_commit {
  const rc_rare_config *cfg;
  rc_rare_store *store;
  rc_rare_states st;
  rc_diag *diag;
  rc_status status;
  int committed;       /* levels in the database */
  double t0;
  const rc_blocking_range *blocking; /* the study's (out->blocking) */
  rc_blocking_range *level;          /* the runs of the level being committed */
} rc_rare_commit;

/* the blocking_safety range of level k's own runs (meta blocking_level_k: "n min
 * max"), then of all runs so far (blocking_n, blocking_min, blocking_max; NaN
 * bounds while no run defines it) into the meta table */
static rc_status rc_rare_put_blocking(rc_rare_store *store, int k, const rc_blocking_range *level,
                                      const rc_blocking_range *b, bool enforce_blocking,
                                      rc_diag *diag) {
  char key[48], v[96];
  /* the assumption the range qualifies (the report warns as the terminal does) */
  rc_status st0 = rc_rare_store_set(store, "enforce_blocking", enforce_blocking ? "true" : "false",
                                    diag);
  if (st0 != RC_OK) return st0;
  snprintf(key, sizeof key, "blocking_level_%d", k);
  snprintf(v, sizeof v, "%ld %.17g %.17g", level->n, level->min, level->max);
  rc_status st = rc_rare_store_set(store, key, v, diag);
  snprintf(v, sizeof v, "%ld", b->n);
  if (st == RC_OK) st = rc_rare_store_set(store, "blocking_n", v, diag);
  snprintf(v, sizeof v, "%.17g", b->min);
  if (st == RC_OK) st = rc_rare_store_set(store, "blocking_min", v, diag);
  snprintf(v, sizeof v, "%.17g", b->max);
  if (st == RC_OK) st = rc_rare_store_set(store, "blocking_max", v, diag);
  return st;
}

/* the range of a resumed study's first `levels` levels, from their own ranges
 * (a level without one, of an older railcal, adds nothing) */
static rc_blocking_range rc_rare_get_blocking(rc_rare_store *store, int levels) {
  rc_blocking_range b = rc_blocking_range_empty();
  for (int k = 0; k < levels; k++) {
    char key[48];
    snprintf(key, sizeof key, "blocking_level_%d", k);
    char *v = rc_rare_store_get(store, key);
    rc_blocking_range l = rc_blocking_range_empty();
    if (v && sscanf(v, "%ld %lf %lf", &l.n, &l.min, &l.max) == 3 && l.n > 0)
      rc_blocking_range_join(&b, &l);
    free(v);
  }
  return b;
}

static void rc_rare_level_to_row(const rc_subset_level *L, rc_rare_level_row *r) {
  *r = (rc_rare_level_row){L->run,   L->level, L->threshold, L->p_cond,      (int64_t)L->n,
                           (int64_t)L->chains, (int64_t)L->runs, (int64_t)L->proposed,
                           (int64_t)L->moved, (int64_t)L->failures, L->accept, L->gamma,
                           L->delta, L->g_min, L->g_max, rc_subset_end_names[L->end],
                           L->cov_lineage, L->dof, (int64_t)L->lineages};
}

static void rc_rare_row_to_level(const rc_rare_level_row *r, rc_subset_level *L) {
  *L = (rc_subset_level){.run = r->run, .level = r->level, .threshold = r->threshold,
                         .p_cond = r->p_cond, .n = (uint64_t)r->n, .chains = (uint64_t)r->chains,
                         .runs = (uint64_t)r->runs, .proposed = (uint64_t)r->proposed,
                         .moved = (uint64_t)r->moved, .accept = r->accept,
                         .failures = (uint64_t)r->failures, .gamma = r->gamma,
                         .delta = isnan(r->delta) ? INFINITY : r->delta, .g_min = r->g_min,
                         .g_max = r->g_max, .end = 0,
                         .cov_lineage = isnan(r->cov_lineage) ? INFINITY : r->cov_lineage,
                         .dof = r->dof, .lineages = (uint64_t)r->lineages};
  for (int k = 0; k < 4; k++)
    if (strcmp(r->end, rc_subset_end_names[k]) == 0) L->end = k;
}

/* the directory part of path, with its slash ("." when there is none) */
static void rc_rare_dir(const char *path, char *dir, size_t size) {
  const char *slash = strrchr(path, '/');
  snprintf(dir, size, "%.*s", slash ? (int)(slash - path) + 1 : 1, slash ? path : ".");
}

/* a write to the database that failed (a full disk, a write error, a lock): an
 * output that failed, exit 1, not bad input. The message names the file, what
 * was being written and the cause, with the system's word when the file
 * system is full; what was committed before stays. Returns the status */
static rc_status rc_rare_write_failed(const rc_rare_config *cfg, rc_status st, const char *what,
                                      rc_diag *diag) {
  const char *out = cfg->out_path;
  char cause[sizeof diag->msg];
  const char *msg = diag->msg;
  if (strncmp(msg, "rare database: ", 15) == 0) msg += 15;
  snprintf(cause, sizeof cause, "%s", msg);
  /* the file system's free space: less than 64 kB says why */
  char dir[4096];
  rc_rare_dir(out, dir, sizeof dir);
  struct statvfs fs;
  bool full = statvfs(dir, &fs) == 0 && (unsigned long long)fs.f_bavail * fs.f_frsize < 65536;
  return rc_diag_fail(diag, st == RC_ERR_NOMEM ? RC_ERR_NOMEM : RC_ERR_WRITE,
                      "cannot write %s to %s: %s%s%s%s", what, out, cause, full ? " (" : "",
                      full ? strerror(ENOSPC) : "", full ? ")" : "");
}

/* a level's states and row into the database (rank 0), a progress line; false:
 * stop (a write failed, or a stop was asked) */
static bool rc_rare_write_level(rc_rare_commit *c, const rc_subset *s) {
  const rc_subset_level *L = &s->lv[s->n_levels - 1];
  const int d = s->o.d;
  rc_rare_states *st = &c->st;
  for (uint64_t k = 0; k < s->o.n_level; k++) {
    rc_rare_inputs(c->cfg->spread, s->x + k * (uint64_t)d, st->input + k * (uint64_t)d);
    st->outcome[k] = s->aux[k];
  }
  memcpy(st->x, s->x, (size_t)s->o.n_level * (size_t)d * sizeof *st->x);
  memcpy(st->g, s->g, (size_t)s->o.n_level * sizeof *st->g);
  memcpy(st->eval_id, s->id, (size_t)s->o.n_level * sizeof *st->eval_id);
  memcpy(st->chain, s->chain, (size_t)s->o.n_level * sizeof *st->chain);
  memcpy(st->step, s->step, (size_t)s->o.n_level * sizeof *st->step);
  memcpy(st->lineage, s->lineage, (size_t)s->o.n_level * sizeof *st->lineage);
  memcpy(st->fresh, s->fresh, (size_t)s->o.n_level);
  rc_rare_level_row row;
  rc_rare_level_to_row(L, &row);
  c->status = rc_rare_store_put_level(c->store, &row, st, c->diag);
  if (c->status != RC_OK) {
    /* rolled back: the levels before it stay */
    char what[64];
    snprintf(what, sizeof what, "level %d of run %d", L->level, L->run);
    c->status = rc_rare_write_failed(c->cfg, c->status, what, c->diag);
    return false;
  }
  /* the blocking_safety range of the level's runs and of all so far, beside the
   * level (should this write fail, a resume misses this level's runs in it) */
  c->status = rc_rare_put_blocking(c->store, c->committed, c->level, c->blocking,
                                   c->cfg->set->p.enforce_blocking, c->diag);
  c->committed++;
  *c->level = rc_blocking_range_empty();
  if (c->status != RC_OK) {
    c->status = rc_rare_write_failed(c->cfg, c->status, "the blocking_safety range", c->diag);
    return false;
  }
  if (c->cfg->progress) {
    fprintf(c->cfg->progress,
            "rare: run %d level %d: threshold %.4g, P %.3f, accept %.2f, %llu runs, %.1f s%s\n",
            L->run, L->level, L->threshold, L->p_cond, isnan(L->accept) ? 1.0 : L->accept,
            (unsigned long long)L->runs, rc_clock() - c->t0,
            L->end == RC_SUBSET_GOING ? "" : L->end == RC_SUBSET_REACHED ? " (reached g <= 0)"
                                                                          : " (ended)");
    fflush(c->cfg->progress);
  }
  return !(c->cfg->stop && *c->cfg->stop);
}

/* after each level on rank 0: its states and row in one transaction, a
 * progress line; whether to go on (rank 0's word on every rank) */
static bool rc_rare_commit_level(void *user, const rc_subset *s) {
  rc_rare_commit *c = user;
  int32_t go = 0;
  if (rc_mpi_rank() == 0) go = rc_rare_write_level(c, s);
  rc_mpi_bcast(&go, sizeof go);
  return go;
}

/* resume: the levels and the last level's states back into the estimator */
static rc_status rc_rare_restore(rc_rare_store *store, rc_subset *ss, int *levels, rc_diag *diag) {
  rc_rare_level_row *rows = NULL;
  int n = 0;
  rc_status st = rc_rare_store_levels(store, &rows, &n, diag);
  if (st != RC_OK || n == 0) {
    free(rows);
    *levels = 0;
    return st;
  }
  if (n > RC_SUBSET_MAX_RUNS * RC_SUBSET_MAX_LEVELS) n = RC_SUBSET_MAX_RUNS * RC_SUBSET_MAX_LEVELS;
  for (int k = 0; k < n; k++) rc_rare_row_to_level(&rows[k], &ss->lv[k]);
  free(rows);
  /* the last run's levels in order: its lineage sums; the last one's states stay */
  int first = n - 1;
  while (first > 0 && ss->lv[first].level > 0) first--;
  rc_rare_states S = {0};
  for (int k = first; k < n && st == RC_OK; k++) {
    rc_rare_states_free(&S);
    st = rc_rare_store_states(store, ss->lv[k].run, ss->lv[k].level, false, &S, diag);
    if (st == RC_OK && S.n != ss->o.n_level) break;
    if (st == RC_OK) rc_subset_replay_lineage(ss, &ss->lv[k], S.g, S.lineage);
  }
  if (st != RC_OK) return st;
  if (S.n != ss->o.n_level || S.d != ss->o.d) {
    rc_rare_states_free(&S);
    return rc_diag_fail(diag, RC_ERR_IO, "the last level holds %llu states of %d inputs, not %llu of %d",
                        (unsigned long long)S.n, S.d, (unsigned long long)ss->o.n_level, ss->o.d);
  }
  const size_t N = (size_t)S.n;
  memcpy(ss->x, S.x, N * (size_t)S.d * sizeof *ss->x);
  memcpy(ss->g, S.g, N * sizeof *ss->g);
  memcpy(ss->id, S.eval_id, N * sizeof *ss->id);
  memcpy(ss->chain, S.chain, N * sizeof *ss->chain);
  memcpy(ss->step, S.step, N * sizeof *ss->step);
  memcpy(ss->lineage, S.lineage, N * sizeof *ss->lineage);
  memcpy(ss->fresh, S.fresh, N);
  memcpy(ss->aux, S.outcome, N * sizeof *ss->aux);
  rc_rare_states_free(&S);
  rc_subset_restore(ss, n);
  *levels = n;
  return RC_OK;
}

/* ---- the failures and their commands ---- */

/* a word for sh: bare when safe, else in single quotes */
static int rc_rare_word(char *buf, size_t size, const char *w) {
  bool bare = *w != '\0';
  for (const char *p = w; *p; p++)
    if (!strchr("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789._/=:,+-", *p))
      bare = false;
  if (bare) return snprintf(buf, size, "%s", w);
  size_t o = 0;
  if (o + 1 < size) buf[o++] = '\'';
  for (const char *p = w; *p && o + 5 < size; p++) {
    if (*p == '\'') {
      memcpy(buf + o, "'\\''", 4);
      o += 4;
    } else {
      buf[o++] = *p;
    }
  }
  if (o + 1 < size) buf[o++] = '\'';
  buf[o] = '\0';
  return (int)o;
}

static void rc_rare_command(const rc_rare_config *cfg, const double *input, uint64_t eval_id,
                            char *buf, size_t size) {
  size_t o = (size_t)snprintf(buf, size, "%s sim ", cfg->exe ? cfg->exe : "railcal");
  o += (size_t)rc_rare_word(buf + o, size - o, cfg->param_file);
  for (int i = 0; i < cfg->n_sets && o + 16 < size; i++) {
    if (strncmp(cfg->sets[i], "spread.", 7) == 0) continue;
    o += (size_t)snprintf(buf + o, size - o, " --set ");
    o += (size_t)rc_rare_word(buf + o, size - o, cfg->sets[i]);
  }
  const rc_spread_set *sp = cfg->spread;
  for (int j = 0; j < sp->n && o + 16 < size; j++) {
    const char *u = rc_param_infos[sp->s[j].id].unit;
    bool bare = strcmp(u, "-") == 0 || strcmp(u, "steps") == 0;
    char set[256];
    snprintf(set, sizeof set, "%s=%.17g%s%s", sp->s[j].path, input[j], bare ? "" : " ",
             bare ? "" : u);
    o += (size_t)snprintf(buf + o, size - o, " --set ");
    o += (size_t)rc_rare_word(buf + o, size - o, set);
  }
  if (cfg->failure_set && o + 16 < size) {
    char fs[128];
    rc_failure_set_format(cfg->failure_set, fs, sizeof fs);
    o += (size_t)snprintf(buf + o, size - o, " --failures %s", fs);
  }
  if (o + 8 < size)
    snprintf(buf + o, size - o, " --seed %llu --sample %llu", (unsigned long long)cfg->opts.seed,
             (unsigned long long)eval_id);
}

/* the lowest-g failure states of the last run's last level, one per model run */
static void rc_rare_failures(const rc_rare_config *cfg, rc_rare_study *out) {
  const rc_subset *s = out->ss;
  out->n_fail = 0;
  if (s->n_levels == 0) return;
  const int d = s->o.d;
  for (uint64_t k = 0; k < s->o.n_level; k++) {
    if (!(s->g[k] <= 0)) continue;
    bool seen = false;
    for (int i = 0; i < out->n_fail; i++) seen |= out->fail[i].eval_id == s->id[k];
    if (seen) continue;
    if (out->n_fail == RC_RARE_SHOWN && s->g[k] >= out->fail[RC_RARE_SHOWN - 1].g) continue;
    int at = out->n_fail < RC_RARE_SHOWN ? out->n_fail++ : RC_RARE_SHOWN - 1;
    /* insert by g */
    while (at > 0 && out->fail[at - 1].g > s->g[k]) {
      out->fail[at] = out->fail[at - 1];
      at--;
    }
    rc_rare_failure *f = &out->fail[at];
    f->run = s->run;
    f->level = s->level;
    f->eval_id = s->id[k];
    f->g = s->g[k];
    f->outcome = s->aux[k];
    double input[RC_SPREAD_MAX];
    rc_rare_inputs(cfg->spread, s->x + k * (uint64_t)d, input);
    rc_rare_command(cfg, input, f->eval_id, f->command, sizeof f->command);
  }
}

/* ---- the estimate ---- */

/* the parameter file's text (malloc'ed; "" when it cannot be read again), as a
 * sweep's run table stores it */
static char *rc_rare_param_text(const char *path) {
  FILE *f = path ? fopen(path, "rb") : NULL;
  long len = -1;
  if (f && fseek(f, 0, SEEK_END) == 0) len = ftell(f);
  char *text = malloc(len > 0 ? (size_t)len + 1 : 1);
  size_t got = 0;
  if (text && f && len > 0 && fseek(f, 0, SEEK_SET) == 0) got = fread(text, 1, (size_t)len, f);
  if (text) text[got] = '\0';
  if (f) fclose(f);
  return text;
}

/* whether the directory of path exists and may be written */
static bool rc_rare_dir_writable(const char *path) {
  char dir[4096];
  rc_rare_dir(path, dir, sizeof dir);
  return access(dir, W_OK | X_OK) == 0;
}

static rc_status rc_rare_open(const rc_rare_config *cfg, const char *fp, rc_rare_store **store,
                              rc_diag *diag) {
  char options[2048], seed[32], n_level[32], fs[128] = "all", *sets = NULL;
  size_t sets_len = 0;
  rc_rare_fingerprint(cfg, options, sizeof options);
  snprintf(seed, sizeof seed, "%llu", (unsigned long long)cfg->opts.seed);
  snprintf(n_level, sizeof n_level, "%llu", (unsigned long long)cfg->opts.n_level);
  if (cfg->failure_set) rc_failure_set_format(cfg->failure_set, fs, sizeof fs);
  FILE *ov = open_memstream(&sets, &sets_len);
  for (int i = 0; ov && i < cfg->n_sets; i++) fprintf(ov, "%s\n", cfg->sets[i]);
  if (ov) fclose(ov);
  char *text = rc_rare_param_text(cfg->param_file);
  if (!text || !sets) {
    free(text);
    free(sets);
    return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory for the estimate's provenance");
  }
  rc_rare_meta meta = {.version = cfg->version, .param_file = cfg->param_file,
                       .param_text = text, .fingerprint = fp, .d = cfg->spread->n,
                       .build_flags = cfg->build_flags, .options = options, .seed = seed,
                       .n_level = n_level, .failures = fs, .overrides = sets};
  for (int j = 0; j < cfg->spread->n; j++) {
    meta.key[j] = cfg->spread->s[j].path;
    meta.unit[j] = rc_param_infos[cfg->spread->s[j].id].unit;
    meta.dist[j] = cfg->spread->s[j].text;
  }
  rc_status st;
  struct stat sb;
  bool fresh = !cfg->resume && !cfg->add_tables && stat(cfg->out_path, &sb) != 0;
  /* SQLite's side files that this call would make (not a leftover of before) */
  static const char *const side[] = {"-wal", "-shm", "-journal"};
  char side_path[3][4200];
  bool side_new[3];
  for (int k = 0; k < 3; k++) {
    snprintf(side_path[k], sizeof side_path[k], "%s%s", cfg->out_path, side[k]);
    side_new[k] = stat(side_path[k], &sb) != 0;
  }
  if (cfg->resume) st = rc_rare_store_open(cfg->out_path, &meta, store, diag);
  else if (cfg->add_tables) st = rc_rare_store_add(cfg->out_path, &meta, store, diag);
  else st = rc_rare_store_create(cfg->out_path, &meta, store, diag);
  /* a new database in a writable directory that could not be set up (it is
   * removed again): a write that failed, a full disk say, not bad input */
  /* (not a refusal: an old -wal/-shm beside the path, or a file another rare
   * linked there meanwhile, are bad input, exit 2, said as the store says them) */
  const bool leftover = !side_new[0] || !side_new[1];
  if (st == RC_ERR_IO && fresh && !leftover && stat(cfg->out_path, &sb) != 0 &&
      rc_rare_dir_writable(cfg->out_path))
    st = rc_rare_write_failed(cfg, st, "the tables of a new database", diag);
  /* a new database that was removed again leaves no side file of its own either
   * (a -wal without its database would be replayed into the next one) */
  for (int k = 0; k < 3 && st != RC_OK && fresh && stat(cfg->out_path, &sb) != 0; k++)
    if (side_new[k]) unlink(side_path[k]);
  free(text);
  free(sets);
  return st;
}

/* the estimate's figures into the database's meta table */
static rc_status rc_rare_store_estimate(rc_rare_store *store, const rc_rare_study *s,
                                        rc_diag *diag) {
  char v[64];
  const struct {
    const char *key;
    double value;
  } kv[] = {{"p", s->r.p},   {"cov", s->r.cov},   {"cov_max", s->r.cov_max},
            {"lo95", s->r.lo}, {"hi95", s->r.hi}, {"model_runs", (double)s->r.model_runs},
            {"cov_lineage", s->r.cov_lineage}, {"dof", s->r.dof}};
  rc_status st = RC_OK;
  for (size_t k = 0; k < sizeof kv / sizeof kv[0] && st == RC_OK; k++) {
    snprintf(v, sizeof v, "%.17g", kv[k].value);
    st = rc_rare_store_set(store, kv[k].key, v, diag);
  }
  if (st == RC_OK) st = rc_rare_store_set(store, "end", rc_subset_end_names[s->r.end], diag);
  /* not estimated: the bound the run supports, P(g <= b) of the last level it went
   * below (hi95 is its upper end; a database without these keys is an older
   * railcal's, whose hi95 was the rule of three) */
  if (st == RC_OK && !s->r.estimated && isfinite(s->r.bound_threshold)) {
    const struct {
      const char *key;
      double value;
    } bk[] = {{"bound", s->r.bound}, {"bound_threshold", s->r.bound_threshold}};
    for (size_t k = 0; k < sizeof bk / sizeof bk[0] && st == RC_OK; k++) {
      snprintf(v, sizeof v, "%.17g", bk[k].value);
      st = rc_rare_store_set(store, bk[k].key, v, diag);
    }
  }
  return st;
}

/* under MPI: rank 0's status after opening (and resuming) on every rank, and
 * the resumed levels and states: every rank then runs the same estimator */
static rc_status rc_rare_share(rc_rare_study *out, rc_status st, rc_diag *diag) {
  if (rc_mpi_size() <= 1) return st;
  int32_t w[2] = {(int32_t)st, out->levels_resumed};
  rc_mpi_bcast(w, sizeof w);
  if (w[0] != RC_OK) {
    if (rc_mpi_rank() != 0)
      return rc_diag_fail(diag, (rc_status)w[0], "stopped: rank 0 failed (it names the cause)");
    return st;
  }
  rc_subset *s = out->ss;
  out->levels_resumed = w[1];
  if (w[1] == 0) return RC_OK;
  const size_t N = (size_t)s->o.n_level, d = (size_t)s->o.d;
  rc_mpi_bcast(s->lv, sizeof s->lv);
  rc_mpi_bcast(s->x, N * d * sizeof *s->x);
  rc_mpi_bcast(s->g, N * sizeof *s->g);
  rc_mpi_bcast(s->id, N * sizeof *s->id);
  rc_mpi_bcast(s->aux, N * sizeof *s->aux);
  rc_mpi_bcast(s->chain, N * sizeof *s->chain);
  rc_mpi_bcast(s->step, N * sizeof *s->step);
  rc_mpi_bcast(s->fresh, N);
  rc_mpi_bcast(s->lineage, N * sizeof *s->lineage);
  rc_mpi_bcast(s->lin_sum, N * sizeof *s->lin_sum);
  rc_subset_restore(s, w[1]);
  return RC_OK;
}

rc_status rc_rare_run(const rc_rare_config *cfg, rc_rare_study *out, rc_diag *diag) {
  memset(out, 0, sizeof *out);
  double t0 = rc_clock();
  if (cfg->failure_set) rc_failure_set_format(cfg->failure_set, out->failures, sizeof out->failures);
  rc_subset_opts o = cfg->opts;
  o.d = cfg->spread->n;
  o.periodic = 0;
  for (int j = 0; j < cfg->spread->n; j++)
    if (cfg->spread->s[j].id == RC_P_z && cfg->spread->s[j].kind == RC_DIST_UNIFORM)
      o.periodic |= UINT64_C(1) << j;
  rc_status st = rc_subset_check(&o, diag);
  if (st != RC_OK) return st;
  rc_rare_eval *e = calloc(1, sizeof *e);
  out->ss = rc_subset_new(&o);
  out->blocking = rc_blocking_range_empty();
  out->enforce_blocking = cfg->set->p.enforce_blocking;
  rc_rare_commit c = {.cfg = cfg, .diag = diag, .status = RC_OK, .t0 = t0,
                      .blocking = &out->blocking};
  if (!e || !out->ss || !rc_rare_states_alloc(&c.st, o.n_level, o.d)) {
    free(e);
    return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory for %llu states per level",
                        (unsigned long long)o.n_level);
  }
  e->cfg = cfg;
  e->blocking = &out->blocking;
  e->level = rc_blocking_range_empty();
  c.level = &e->level;
  e->threads = cfg->threads < 1 ? 1 : cfg->threads > 1024 ? 1024 : cfg->threads;
  st = rc_batch_ctx_init(&e->ctx, cfg->set, cfg->spread, RC_PLAN_MC, o.seed, 1, diag);
  e->ctx.engine = cfg->engine;
  for (int t = 0; t < e->threads && st == RC_OK; t++)
    if (!(e->workers[t] = rc_worker_new(&e->ctx))) st = rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory");
  char fp[2048];
  rc_rare_fingerprint(cfg, fp, sizeof fp);
  /* rank 0 alone holds the database */
  bool writer = rc_mpi_rank() == 0;
  if (st == RC_OK && writer) st = rc_rare_open(cfg, fp, &c.store, diag);
  if (st == RC_OK && writer && cfg->resume)
    st = rc_rare_restore(c.store, out->ss, &out->levels_resumed, diag);
  if (st == RC_OK && writer && cfg->resume) out->blocking = rc_rare_get_blocking(c.store, out->levels_resumed);
  st = rc_rare_share(out, st, diag);
  c.committed = out->levels_resumed;
  if (st == RC_OK) {
    if (c.store) rc_rare_store_set(c.store, "status", "running", diag);
    out->complete = rc_subset_run(out->ss, rc_rare_g, e, rc_rare_commit_level, &c);
    st = c.status;
    /* rank 0 counted its commits; every rank holds the levels run */
    out->levels_committed = c.store ? c.committed : out->ss->n_levels;
  }
  if (st == RC_OK || c.store) {
    rc_subset_estimate(out->ss, &out->r);
    rc_rare_failures(cfg, out);
  }
  if (c.store) {
    if (st == RC_OK && out->complete) {
      st = rc_rare_store_estimate(c.store, out, diag);
      if (st != RC_OK) st = rc_rare_write_failed(cfg, st, "the estimate", diag);
    }
    /* after a failure its message stays (a full disk fails this write too) */
    rc_diag after = {{0}};
    rc_status s2 = rc_rare_store_set(c.store, "status", out->complete && st == RC_OK ? "done"
                                                        : "interrupted",
                                     st == RC_OK ? diag : &after);
    if (st == RC_OK && s2 != RC_OK) st = rc_rare_write_failed(cfg, s2, "the status", diag);
    rc_rare_store_close(c.store);
  }
  for (int t = 0; t < e->threads; t++) rc_worker_free(e->workers[t]);
  free(e->bs);
  free(e);
  rc_rare_states_free(&c.st);
  out->wall = rc_clock() - t0;
  return st;
}

void rc_rare_study_free(rc_rare_study *s) {
  rc_subset_free(s->ss);
  s->ss = NULL;
}

/* ---- output ---- */

/* the estimate's lines (p and its interval, or the bound when g <= 0 was not
 * reached), each after indent: rare's text and the tune's rare validation */
void rc_rare_print_p(const rc_subset_result *r, const char *indent, FILE *out) {
  if (r->estimated) {
    rc_pct_text t = rc_pct_interval(r->p, r->lo, r->hi);
    fprintf(out, "%sfailure probability p = %s %%  (95 %% interval %s %% .. %s %%)\n", indent,
            t.est, t.lo, t.hi);
    fprintf(out, "%s  CoV %.3f from the level-0 lineages (the interval's: log-normal, t with %.1f "
                 "dof); Au & Beck delta %.3f (levels uncorrelated), %.3f (fully correlated)\n",
            indent, r->cov_lineage, r->dof, r->cov, r->cov_max);
  } else if (isfinite(r->bound_threshold)) {
    /* no state reached g <= 0: no estimate, the bound the levels reached */
    rc_pct_text b = rc_pct_interval(r->bound, r->bound_lo, r->bound_hi);
    fprintf(out, "%sfailure probability p not estimated (g <= 0 not reached)\n"
                 "%s  p <= P(g <= %.4g) = %s %%, the product of the levels reached (95 %% "
                 "interval %s %% .. %s %%, its own error: CoV %.3f from the lineages, t with "
                 "%.1f dof): the run supports p <= %s %%, no interval of p\n",
            indent, indent, r->bound_threshold, b.est, b.lo, b.hi, r->bound_cov, r->bound_dof, b.hi);
  } else {
    fprintf(out, "%sfailure probability p not estimated (g <= 0 not reached, and no level below "
                 "the first: no bound below 1)\n", indent);
  }
}

void rc_rare_print(const rc_rare_study *s, const rc_rare_config *cfg, FILE *out) {
  const rc_subset_opts *o = &s->ss->o;
  fprintf(out, "subset simulation of %s (failures: %s)\n", cfg->param_file,
          s->failures[0] ? s->failures : "every failure outcome");
  fprintf(out, "  N = %llu states per level, p0 = %g, proposal %g, seed %llu, %d inputs%s\n",
          (unsigned long long)o->n_level, o->p0, o->proposal, (unsigned long long)o->seed, o->d,
          o->periodic ? " (scenario.z periodic)" : "");
  if (s->levels_resumed) fprintf(out, "  resumed after %d committed levels\n", s->levels_resumed);
  fprintf(out, "\n%4s %5s %11s %8s %7s %7s %7s %8s %7s %7s\n", "run", "level", "threshold",
          "P_level", "accept", "chains", "runs", "g <= 0", "gamma", "delta");
  for (int k = 0; k < s->ss->n_levels; k++) {
    const rc_subset_level *L = &s->ss->lv[k];
    char acc[16] = "-";
    if (!isnan(L->accept)) snprintf(acc, sizeof acc, "%.3f", L->accept);
    fprintf(out, "%4d %5d %11.4g %8.4f %7s %7llu %7llu %8llu %7.2f %7.3f%s\n", L->run, L->level,
            L->threshold, L->p_cond, acc, (unsigned long long)L->chains,
            (unsigned long long)L->runs, (unsigned long long)L->failures, L->gamma, L->delta,
            L->end == RC_SUBSET_GOING ? "" : L->end == RC_SUBSET_REACHED ? "  reached" : "  ended");
  }
  const rc_subset_result *r = &s->r;
  fputc('\n', out);
  if (!s->complete && s->levels_committed < s->ss->n_levels)
    fprintf(out, "interrupted: %d of the %d levels above %s committed (the last could not be "
            "written); --resume continues\n", s->levels_committed, s->ss->n_levels,
            s->levels_committed == 1 ? "is" : "are");
  else if (!s->complete)
    fprintf(out, "interrupted: the levels above are committed; --resume continues\n");
  if (r->runs == 0) return;
  if (!r->reached)
    fprintf(out, "! the last run ended without reaching g <= 0 (%s): %s\n",
            rc_subset_end_names[r->end],
            r->end == RC_SUBSET_STALLED
                ? "the margin is flat at the threshold (docs/rare.md: when to trust it)"
                : "raise --max-levels or --n-level");
  rc_rare_print_p(r, "", out);
  fprintf(out, "  %llu model runs in %d run%s of %d levels, %.1f s", (unsigned long long)r->model_runs,
          r->runs, r->runs == 1 ? "" : "s", r->levels, s->wall);
  if (r->p > 0 && r->cov_lineage > 0 && isfinite(r->cov_lineage))
    fprintf(out, "; plain Monte-Carlo needs ~%.3g runs for the same CoV",
            (1 - r->p) / (r->p * r->cov_lineage * r->cov_lineage));
  fputc('\n', out);
  char warn[512];
  if (rc_blocking_warning_of(RC_BLOCKING_RARE, s->enforce_blocking, s->blocking.n, s->blocking.min,
                             s->blocking.max, warn, sizeof warn))
    fprintf(out, "%s\n", warn);
  if (s->n_fail) fprintf(out, "\nfailures of the last level (lowest margin first):\n");
  for (int i = 0; i < s->n_fail; i++)
    fprintf(out, "  g %.4g %s\n    %s\n", s->fail[i].g, rc_outcome_name((rc_outcome)s->fail[i].outcome),
            s->fail[i].command);
}

static void rc_jnum(FILE *out, const char *key, double v, bool comma) {
  fprintf(out, "%s\"%s\": ", comma ? ", " : "", key);
  rc_json_number(out, v);
}

void rc_rare_json(const rc_rare_study *s, const rc_rare_config *cfg, FILE *out) {
  const rc_subset_result *r = &s->r;
  const rc_subset_opts *o = &s->ss->o;
  fputs("{\"file\": ", out);
  rc_json_string(out, cfg->param_file);
  fputs(", \"failures\": ", out);
  rc_json_string(out, s->failures[0] ? s->failures : "all");
  fprintf(out, ", \"n_level\": %llu", (unsigned long long)o->n_level);
  rc_jnum(out, "p0", o->p0, true);
  rc_jnum(out, "proposal", o->proposal, true);
  fprintf(out, ", \"seed\": %llu, \"complete\": %s, \"reached\": %s, \"end\": \"%s\"",
          (unsigned long long)o->seed, s->complete ? "true" : "false",
          r->reached ? "true" : "false", rc_subset_end_names[r->end]);
  /* not estimated (g <= 0 not reached): p and its interval null, the bound beside */
  bool est = r->estimated;
  rc_jnum(out, "p", est ? r->p : NAN, true);
  rc_jnum(out, "cov", est ? r->cov : NAN, true);
  rc_jnum(out, "cov_max", est ? r->cov_max : NAN, true);
  rc_jnum(out, "cov_lineage", est ? r->cov_lineage : NAN, true);
  rc_jnum(out, "dof", est ? r->dof : NAN, true);
  if (est) {
    fputs(", \"ci\": [", out);
    rc_json_number(out, r->lo);
    fputs(", ", out);
    rc_json_number(out, r->hi);
    fputc(']', out);
  } else {
    fputs(", \"ci\": null", out);
  }
  if (!est && r->runs > 0) {
    fputs(", \"upper_bound\": {", out);
    rc_jnum(out, "threshold", r->bound_threshold, false);
    rc_jnum(out, "p", r->bound, true);
    fputs(", \"ci\": [", out);
    rc_json_number(out, r->bound_lo);
    fputs(", ", out);
    rc_json_number(out, r->bound_hi);
    fputc(']', out);
    rc_jnum(out, "cov_lineage", r->bound_cov, true);
    rc_jnum(out, "dof", r->bound_dof, true);
    fputc('}', out);
  }
  fprintf(out, ", \"model_runs\": %llu, \"runs\": %d, \"levels\": [", (unsigned long long)r->model_runs,
          r->runs);
  for (int k = 0; k < s->ss->n_levels; k++) {
    const rc_subset_level *L = &s->ss->lv[k];
    fprintf(out, "%s{\"run\": %d, \"level\": %d", k ? ", " : "", L->run, L->level);
    rc_jnum(out, "threshold", L->threshold, true);
    rc_jnum(out, "p_cond", L->p_cond, true);
    rc_jnum(out, "accept", L->accept, true);
    fprintf(out, ", \"n\": %llu, \"chains\": %llu, \"runs\": %llu, \"failures\": %llu",
            (unsigned long long)L->n, (unsigned long long)L->chains, (unsigned long long)L->runs,
            (unsigned long long)L->failures);
    rc_jnum(out, "gamma", L->gamma, true);
    rc_jnum(out, "delta", L->delta, true);
    rc_jnum(out, "cov_lineage", L->cov_lineage, true);
    fprintf(out, ", \"lineages\": %llu", (unsigned long long)L->lineages);
    fprintf(out, ", \"end\": \"%s\"}", rc_subset_end_names[L->end]);
  }
  fputs("], \"warnings\": [", out);
  rc_blocking_json_of(RC_BLOCKING_RARE, s->enforce_blocking, s->blocking.n, s->blocking.min,
                      s->blocking.max, out);
  fputs("], \"failure_samples\": [", out);
  for (int i = 0; i < s->n_fail; i++) {
    fprintf(out, "%s{\"eval_id\": %llu", i ? ", " : "", (unsigned long long)s->fail[i].eval_id);
    rc_jnum(out, "g", s->fail[i].g, true);
    fprintf(out, ", \"outcome\": \"%s\", \"command\": ",
            rc_outcome_name((rc_outcome)s->fail[i].outcome));
    rc_json_string(out, s->fail[i].command);
    fputc('}', out);
  }
  fputs("]}\n", out);
}

/* rc_tune_rare.c - validation.rare: the subset simulation of the tuned gains after a tune. */
#include "optimize/rc_tune_rare.h"

#include <stdlib.h>
#include <string.h>

#include "batch/rc_stats.h"

void rc_tune_rare_db_path(const char *db, const char *overlay, char *buf, size_t size) {
  if (db) {
    snprintf(buf, size, "%s", db);
    return;
  }
  size_t n = strlen(overlay);
  if (n > 5 && !strcmp(overlay + n - 5, ".yaml"))
    n -= 5;
  else if (n > 4 && !strcmp(overlay + n - 4, ".yml"))
    n -= 4;
  snprintf(buf, size, "%.*s_rare.db", (int)n, overlay);
}

/* the shortest of %.15g .. %.17g that reads back as v */
static void rc_num(char *buf, size_t size, double v) {
  for (int p = 15; p <= 17; p++) {
    snprintf(buf, size, "%.*g", p, v);
    if (strtod(buf, NULL) == v) return;
  }
}

/* `railcal rare OVERLAY` with every option of the estimate: the same estimate
 * into a new database */
static void rc_tune_rare_command(rc_tune_rare *r, const char *exe, const char *overlay) {
  const rc_subset_opts *o = &r->cfg.opts;
  char p0[32], prop[32], cov[32], out[4096];
  rc_num(p0, sizeof p0, o->p0);
  rc_num(prop, sizeof prop, o->proposal);
  rc_num(cov, sizeof cov, o->target_cov);
  rc_tune_rare_db_path(NULL, overlay, out, sizeof out);
  size_t n = strlen(out);
  if (n > 3) out[n - 3] = '\0'; /* "_rare.db" -> "_rare" */
  int w = snprintf(r->command, sizeof r->command,
                   "%s rare %s --n-level %llu --p0 %s --proposal %s --max-levels %d "
                   "--target-cov %s --seed %llu",
                   exe, overlay, (unsigned long long)o->n_level, p0, prop, o->max_levels, cov,
                   (unsigned long long)o->seed);
  if (w > 0 && (size_t)w < sizeof r->command && r->study.failures[0])
    w += snprintf(r->command + w, sizeof r->command - (size_t)w, " --failures %s",
                  r->study.failures);
  /* a command that does not fit is not printed cut: none instead */
  int wr = snprintf(r->resume_command, sizeof r->resume_command, "%s --resume --out %s",
                    r->command, r->db);
  if (wr < 0 || (size_t)wr >= sizeof r->resume_command) r->resume_command[0] = '\0';
  if (w > 0 && (size_t)w < sizeof r->command)
    snprintf(r->command + w, sizeof r->command - (size_t)w, " --out %s_check.db", out);
}

rc_status rc_tune_rare_run(const rc_tune_spec *spec, const rc_tune_rare_in *in, rc_tune_rare *out,
                           rc_diag *diag) {
  memset(out, 0, sizeof *out);
  out->set = malloc(sizeof *out->set);
  if (!out->set) return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory");
  /* the tuned file's parameters with the tuned gains: what the overlay loads */
  *out->set = *in->set;
  rc_tune_apply(spec, in->tuned, &out->set->p);
  unsigned failure_set = 0;
  char err[256];
  if (spec->rare_failures[0] && !rc_failure_set_parse(spec->rare_failures, &failure_set, err,
                                                      sizeof err))
    return rc_diag_fail(diag, RC_ERR_VALUE, "tune.validation.rare.failures: %s", err);
  rc_subset_opts o = rc_subset_default_opts();
  o.n_level = (uint64_t)spec->rare_n_level;
  o.p0 = spec->rare_p0;
  o.proposal = spec->rare_proposal;
  o.max_levels = spec->rare_max_levels;
  o.target_cov = spec->rare_target_cov;
  o.seed = (uint64_t)spec->rare_seed;
  rc_tune_rare_db_path(in->db, in->overlay, out->db, sizeof out->db);
  out->cfg = (rc_rare_config){.set = out->set, .spread = in->spread, .opts = o,
                              .failure_set = failure_set, .threads = in->threads,
                              .engine = RC_ENGINE_LANES, .out_path = out->db,
                              .resume = in->resume, .add_tables = !in->resume,
                              .param_file = in->overlay, .exe = in->exe ? in->exe : "railcal",
                              .version = in->version ? in->version : "", .stop = in->stop,
                              .progress = in->progress};
  rc_status st = rc_rare_run(&out->cfg, &out->study, diag);
  if (out->study.ss) rc_tune_rare_command(out, out->cfg.exe, in->overlay);
  return st;
}

void rc_tune_rare_free(rc_tune_rare *r) {
  if (!r) return;
  rc_rare_study_free(&r->study);
  free(r->set);
  r->set = NULL;
}

void rc_tune_rare_row(const rc_tune_rare *r, rc_tune_store_rare_row *row) {
  const rc_subset_opts *o = &r->cfg.opts;
  const rc_subset_result *e = &r->study.r;
  *row = (rc_tune_store_rare_row){
      .file = r->cfg.param_file, .failures = r->study.failures,
      .n_level = (int64_t)o->n_level, .seed = (int64_t)o->seed, .p0 = o->p0,
      .proposal = o->proposal, .target_cov = o->target_cov, .max_levels = o->max_levels,
      .complete = r->study.complete, .reached = e->reached, .end = rc_subset_end_names[e->end],
      .p = e->p, .lo = e->lo, .hi = e->hi, .cov = e->cov, .cov_max = e->cov_max,
      .cov_lineage = e->cov_lineage, .dof = e->dof, .model_runs = (int64_t)e->model_runs,
      .runs = e->runs, .levels = e->levels, .wall = r->study.wall, .command = r->command};
}

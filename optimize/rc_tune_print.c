/* rc_tune_print.c - a tune's banner, text report and JSON object. */
#include "optimize/rc_tune_print.h"
#include "optimize/rc_tune_cycle.h"
#include "optimize/rc_tune_rare.h"

#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "batch/rc_mpi.h"
#include "params/rc_units.h"
#include "results/rc_json.h"
#include "results/rc_percent.h"

/* "3 ranks x " under MPI, else "" */
static const char *rc_ranks_text(char *buf, size_t size) {
  buf[0] = '\0';
  if (rc_mpi_size() > 1) snprintf(buf, size, "%d ranks x ", rc_mpi_size());
  return buf;
}

/* the constraints the tuned gains meet on the sample set and break on the
 * validation set: true when there is none */
static bool rc_validated(const rc_tune_summary *s) {
  for (int k = 0; k < s->in_after.n_con; k++)
    if (s->in_after.con_ok[k] && !s->val_after.con_ok[k]) return false;
  return true;
}

void rc_tune_print_banner(void *out, const rc_tune_job *job) {
  const rc_tune_spec *spec = job->spec;
  char ranks[32], set[160];
  /* a drive-cycle tune's sample set is the events of its vehicles */
  rc_tune_set_words(spec, false, set, sizeof set);
  fprintf((FILE *)out, "railcal tune %s: %d tunables, %s, %s of t_engage over %s, %s%d thread%s\n",
          job->file, spec->n, rc_tune_job_algorithm(job), rc_tune_stat_names[spec->objective], set,
          rc_ranks_text(ranks, sizeof ranks), job->threads, job->threads == 1 ? "" : "s");
}

/* ---- the text report ---- */

/* one row of the figures table */
static void rc_text_figures(FILE *out, const char *set, const char *gains,
                            const rc_tune_figures *f) {
  char obj[32] = "-", mean[32] = "-", p95[32] = "-", rate[3 * RC_PCT_LEN + 16] = "-";
  double k;
  const char *ms = rc_units_display("s", &k); /* the objective is a time, as t_engage */
  if (isfinite(f->objective)) snprintf(obj, sizeof obj, "%.6g %s", k * f->objective, ms);
  if (isfinite(f->mean_t_engage)) snprintf(mean, sizeof mean, "%.5g %s", k * f->mean_t_engage, ms);
  if (isfinite(f->p95_t_engage)) snprintf(p95, sizeof p95, "%.5g %s", k * f->p95_t_engage, ms);
  if (isfinite(f->blockout_rate)) {
    rc_pct_text t = rc_pct_interval(f->blockout_rate, f->blockout_lo, f->blockout_hi);
    snprintf(rate, sizeof rate, "%s %% (%s .. %s %%)", t.est, t.lo, t.hi);
  }
  fprintf(out, "  %-11s %-7s %7lld %7lld %13s %13s %13s   %s%s\n", set, gains, (long long)f->n,
          (long long)f->engaged, obj, mean, p95, rate, f->infeasible ? "  (infeasible)" : "");
}

/* the first lines: algorithm, evaluations, the objective and the synchronization check */
static void rc_text_head(FILE *out, const rc_tune_job *job, const rc_tune_outcome *r) {
  const rc_tune_spec *spec = job->spec;
  char ranks[32];
  fprintf(out,
          "railcal tune %s: %s, %d evaluation%s in %.1f s (the start included; %s%d thread%s), "
          "%s\n",
          job->file, rc_tune_job_algorithm(job), r->res.evaluations,
          r->res.evaluations == 1 ? "" : "s", r->res.wall, rc_ranks_text(ranks, sizeof ranks),
          job->threads, job->threads == 1 ? "" : "s", r->status);
  fprintf(out, "  %s\n", r->res.reason);
  fprintf(out, "objective: %s of t_engage (t_penalty %.6g s) + %.6g s * blockout_rate",
          rc_tune_stat_names[spec->objective], spec->t_penalty, spec->w_blockout);
  if (spec->has_max_blockout)
    fprintf(out, ", subject to blockout_rate <= %.6g", spec->max_blockout_rate);
  for (int k = 0; k < spec->n_con; k++) {
    char label[160];
    rc_tune_con_label(&spec->con[k], label, sizeof label);
    fprintf(out, "%s%s", k || spec->has_max_blockout ? ", " : ", subject to ", label);
  }
  /* can each point synchronize at all (the most cone torque within the bounds) */
  fprintf(out, "\n");
  if (job->has_cycle_sync) {
    /* a drive cycle: the file's scenario for the record, then the cycle's events */
    fprintf(out, "  synchronization of %s\n", job->sync[0].reason);
    fprintf(out, "  synchronization of %s\n", job->cycle_sync.check.reason);
    return;
  }
  for (int k = 0; k < job->n_sync; k++)
    fprintf(out, "  %s%s%s\n", job->sync[k].feasible ? "synchronization: " : "INFEASIBLE: ",
            job->sync[k].reason,
            job->sync[k].feasible ? "" : "; not tuned (its figures below are for the record), "
                                         "the objective and the constraints are the other points'");
}

/* the tunables table, then where each gain ended and whether the set exercised it */
static void rc_text_tunables(FILE *out, const rc_tune_spec *spec, const rc_tune_outcome *r) {
  fprintf(out, "\n  %-32s %-8s %12s %12s %12s %12s\n", "tunable", "unit", "lower", "upper",
          "start", "tuned");
  for (int i = 0; i < spec->n; i++) {
    const rc_param_info *info = &rc_param_infos[spec->t[i].id];
    fprintf(out, "  %-32s %-8s %12.6g %12.6g %12.6g %12.6g\n", info->path, info->unit,
            spec->t[i].lower, spec->t[i].upper, r->start[i], r->tuned[i]);
  }
  bool any = false;
  for (int i = 0; i < spec->n; i++) {
    const rc_param_info *info = &rc_param_infos[spec->t[i].id];
    int ab = rc_tune_at_bound(r->tuned[i], spec->t[i].lower, spec->t[i].upper);
    int near = rc_tune_near_bound(r->tuned[i], spec->t[i].lower, spec->t[i].upper);
    rc_tune_state ts = rc_tune_state_of(spec->t[i].id);
    int64_t ran = r->sum.in_after.visits[ts];
    const char *unit = rc_tune_set_unit(spec); /* "sample", or "event" of a drive cycle */
    if (ran == 0) {
      fprintf(out,
              "%s  NOT IDENTIFIED: %s: no %s of the tuning set ran %s (0 of %lld), so any "
              "value gives the same figures: left out of the overlay and the DCM, the file's "
              "%.6g %s stays (the figures after are with it); spread what makes %s happen to "
              "tune it\n",
              any ? "" : "\n", info->path, unit, rc_tune_state_names[ts],
              (long long)r->sum.in_after.n, r->tuned[i], info->unit, rc_tune_state_names[ts]);
      any = true;
    } else if (ab != 0) {
      fprintf(out,
              "%s  at %s bound: %s = %.6g %s (%lld of %lld %ss ran %s); widen the bound if "
              "the limit it stands for allows\n",
              any ? "" : "\n", ab < 0 ? "its lower" : "its upper", info->path, r->tuned[i],
              info->unit, (long long)ran, (long long)r->sum.in_after.n, unit,
              rc_tune_state_names[ts]);
      any = true;
    } else if (near != 0) {
      /* a note, not a verdict: the optimum may lie just past the bound */
      double range = spec->t[i].upper - spec->t[i].lower;
      double off = near < 0 ? r->tuned[i] - spec->t[i].lower : spec->t[i].upper - r->tuned[i];
      fprintf(out,
              "%s  near its %s bound: %s = %.6g %s, %.2g %% of its range %s it (%lld of %lld "
              "%ss ran %s); the optimum may lie past it: widen the bound if the limit it "
              "stands for allows\n",
              any ? "" : "\n", near < 0 ? "lower" : "upper", info->path, r->tuned[i], info->unit,
              100.0 * off / range, near < 0 ? "above" : "below", (long long)ran,
              (long long)r->sum.in_after.n, unit, rc_tune_state_names[ts]);
      any = true;
    }
  }
}

/* a drive-cycle tune: the vehicles of both sets, the failure rate per event and
 * the share of cycles with a failed event, before and after */
static void rc_text_cycle(FILE *out, const rc_tune_job *job, const rc_tune_outcome *r) {
  const rc_tune_spec *spec = job->spec;
  const rc_tune_figures *f[4] = {&r->sum.in_before, &r->sum.in_after, &r->sum.val_before,
                                 &r->sum.val_after};
  static const char *const names[4] = {"in-sample before", "in-sample after",
                                       "validation before", "validation after"};
  fprintf(out,
          "  drive cycle: %lld events a vehicle; in-sample %lld vehicles (seed %lld), "
          "validation %lld vehicles (seed %lld)\n",
          (long long)(spec->samples / spec->vehicles), (long long)spec->vehicles,
          (long long)spec->seed, (long long)spec->val_vehicles, (long long)spec->val_seed);
  fprintf(out, "  %-18s %22s %26s\n", "", "failure rate per event", "cycles with a failed event");
  for (int i = 0; i < 4; i++) {
    char ev[RC_PCT_LEN];
    rc_pct_number(f[i]->failure_rate, ev, sizeof ev);
    rc_pct_text t = rc_pct_interval(f[i]->cycle_failure_rate, f[i]->cycle_lo, f[i]->cycle_hi);
    fprintf(out, "  %-18s %6lld / %-7lld %6s %%  %6lld / %-6lld %7s %% (%s .. %s %%)\n", names[i],
            (long long)f[i]->failures, (long long)f[i]->simulated, ev,
            (long long)f[i]->cycles_failed, (long long)f[i]->cycles, t.est, t.lo, t.hi);
  }
}

/* the figures table: both gains on both sets, then per operating point */
static void rc_text_sets(FILE *out, const rc_tune_job *job, const rc_tune_outcome *r) {
  const rc_tune_spec *spec = job->spec;
  static const char *const sets[4][2] = {
      {"in-sample", "before"}, {"in-sample", "after"}, {"validation", "before"},
      {"validation", "after"}};
  fprintf(out, "\n  %-11s %-7s %7s %7s %13s %13s %13s   %s\n", "sample set", "gains", "n",
          "engaged", "objective", "mean t_engage", "p95 t_engage",
          "block-out rate (95 % interval)");
  rc_text_figures(out, "in-sample", "before", &r->sum.in_before);
  rc_text_figures(out, "in-sample", "after", &r->sum.in_after);
  rc_text_figures(out, "validation", "before", &r->sum.val_before);
  rc_text_figures(out, "validation", "after", &r->sum.val_after);
  for (int k = 0; k < job->n_pts; k++) {
    fprintf(out, "  point %s (weight %g, %s)%s:\n", spec->pts[k].name, spec->pts[k].weight,
            spec->pts[k].path, job->sync[k].feasible ? "" : ", INFEASIBLE, not tuned");
    for (int i = 0; i < 4; i++) rc_text_figures(out, sets[i][0], sets[i][1], &r->pt[i][k]);
  }
  char in[160], val[160];
  rc_tune_set_words(spec, false, in, sizeof in);
  rc_tune_set_words(spec, true, val, sizeof val);
  fprintf(out, "  in-sample: %s; validation: %s, %.1f s\n", in, val, r->t_val);
  if (job->cycle) rc_text_cycle(out, job, r);
  /* the tuned gains' validation where the ring is assumed to block and could not */
  char warn[512];
  if (rc_tune_blocking_warning(&r->sum, warn, sizeof warn)) fprintf(out, "%s\n", warn);
}

/* the constraints table (value and margin before and after on both sets) and
 * the ones the tuned gains break */
static void rc_text_constraints(FILE *out, const rc_tune_spec *spec, const rc_tune_summary *s) {
  const rc_tune_figures *f[4] = {&s->in_before, &s->in_after, &s->val_before, &s->val_after};
  fprintf(out, "\n  %-34s %-5s %23s %23s %23s %23s\n", "constraint (value, margin)", "unit",
          "in-sample before", "in-sample after", "validation before", "validation after");
  for (int k = 0; k < spec->n_con; k++) {
    char label[160];
    rc_tune_con_label(&spec->con[k], label, sizeof label);
    double sc;
    fprintf(out, "  %-34s %-5s", label, rc_tune_con_unit(&spec->con[k], &sc));
    for (int j = 0; j < 4; j++) {
      char cell[64];
      snprintf(cell, sizeof cell, "%.5g (%+.3g)%s", sc * f[j]->con_value[k],
               sc * f[j]->con_margin[k], f[j]->con_ok[k] ? "" : " !");
      fprintf(out, " %23s", cell);
    }
    fprintf(out, "\n");
  }
  rc_tune_print_not_validated(out, " ", spec, s);
  /* the best point is a feasible one when any was: none of the evaluated gains was */
  if (!s->in_after.con_all_ok)
    fprintf(out,
            "  the tuned gains break a constraint on the sample set (marked !): none of the %d "
            "evaluated gains met them all (the optimizer: %s); more evaluations (--maxeval, "
            "--maxtime) or other bounds may find gains that do\n",
            s->evaluations, s->reason ? s->reason : "?");
}

/* the front table: the start, then each calibration with its overlay */
static void rc_text_front(FILE *out, const rc_tune_spec *spec, const rc_tune_summary *s,
                          const rc_tune_front *f) {
  const rc_tune_constraint *c = &spec->con[f->con];
  double sc, st;
  const char *u = rc_tune_con_unit(c, &sc), *ms = rc_units_display("s", &st);
  fprintf(out, "\n  trade-off front: objective [%s] against %s %s [%s]\n", ms,
          rc_tune_metric_names[c->metric], rc_tune_cstat_names[c->stat], u);
  if (f->warning[0]) fprintf(out, "  WARNING: %s\n", f->warning);
  fprintf(out, "  %-6s %12s %14s %12s %14s %12s  %s\n", "point", "bound", "objective", "value",
          "val objective", "val value", "overlay");
  fprintf(out, "  %-6s %12s %14.6g %12.6g %14.6g %12.6g  %s\n", "start", "-",
          st * s->in_before.objective, sc * s->in_before.con_value[f->con],
          st * s->val_before.objective, sc * s->val_before.con_value[f->con], "-");
  for (int i = 0; i < f->k; i++) {
    const rc_tune_front_point *p = &f->pts[i];
    fprintf(out, "  %-6d %12.6g %14.6g %12.6g %14.6g %12.6g  %s%s\n", i + 1, sc * p->bound,
            st * p->in.objective, sc * p->in.con_value[f->con], st * p->val.objective,
            sc * p->val.con_value[f->con], p->overlay, p->in.con_all_ok ? "" : "  (infeasible)");
  }
}

/* validation.rare: the subset simulation of the tuned gains, next to the
 * validation sweep */
static void rc_text_rare(FILE *out, const rc_tune_outcome *r) {
  const rc_tune_rare *t = r->rare;
  if (!t) {
    fprintf(out, "\n  rare-event validation (validation.rare): not run, the tune was stopped\n");
    return;
  }
  const rc_subset_result *e = &t->study.r;
  const rc_subset_opts *o = &t->cfg.opts;
  fprintf(out, "\n  rare-event validation (validation.rare): subset simulation of %s, failures: %s\n",
          t->cfg.param_file, t->study.failures[0] ? t->study.failures : "every failure outcome");
  if (!t->study.complete)
    fprintf(out, "    INTERRUPTED after %d committed levels; continue it (the tuned gains are "
                 "written, no optimization again):\n      %s\n",
            t->study.ss->n_levels,
            t->resume_command[0] ? t->resume_command
                                 : "(the command is longer than 8 KB: run railcal rare on the "
                                   "tuned overlay with the same options and --resume --out DB)");
  if (t->study.complete && !e->reached)
    fprintf(out, "    ! ended without reaching g <= 0 (%s)\n", rc_subset_end_names[e->end]);
  if (e->runs > 0) {
    rc_rare_print_p(e, "    ", out);
    fprintf(out, "      %llu model runs, %d levels, %.1f s\n", (unsigned long long)e->model_runs,
            e->levels, t->study.wall);
  }
  char warn[512];
  const rc_blocking_range *b = &t->study.blocking;
  if (rc_blocking_warning_of(RC_BLOCKING_RARE, t->study.enforce_blocking, b->n, b->min, b->max,
                             warn, sizeof warn))
    fprintf(out, "%s\n", warn);
  fprintf(out, "    N = %llu per level, p0 %g, proposal %g, seed %llu; every level in %s\n",
          (unsigned long long)o->n_level, o->p0, o->proposal, (unsigned long long)o->seed, t->db);
  fprintf(out, "    reproduce: %s\n", t->command);
}

void rc_tune_print_text(FILE *out, const rc_tune_job *job, const rc_tune_outcome *r,
                        const rc_tune_front *f) {
  const rc_tune_spec *spec = job->spec;
  rc_text_head(out, job, r);
  rc_text_tunables(out, spec, r);
  rc_text_sets(out, job, r);
  if (spec->rare) rc_text_rare(out, r);
  if (spec->n_con > 0) rc_text_constraints(out, spec, &r->sum);
  if (f) rc_text_front(out, spec, &r->sum, f);
  /* what runs the overlay again: a drive-cycle tune's in-sample events, or one sim */
  char again[PATH_MAX + 64];
  if (job->cycle)
    snprintf(again, sizeof again, "railcal cycle %s --vehicles %lld --seed %lld", job->out,
             (long long)spec->vehicles, (long long)spec->seed);
  else
    snprintf(again, sizeof again, "railcal sim %s", job->out);
  fprintf(out, "\nwrote %s (%s), %s, %s%s%s\n", job->out, again, job->dcm, job->history,
          job->db ? ", " : "", job->db ? job->db : "");
}

/* ---- the JSON object ---- */

/* ", \"NAME\": rate, \"CI\": [lo, hi]" of a rate with its interval */
static void rc_json_rate(FILE *out, const char *name, const char *ci, double rate, double lo,
                         double hi) {
  fprintf(out, ", \"%s\": ", name);
  rc_json_number(out, rate);
  fprintf(out, ", \"%s\": [", ci);
  rc_json_number(out, lo);
  fputs(", ", out);
  rc_json_number(out, hi);
  fputs("]", out);
}

/* a figures object {n, seed, plan, engaged, ...} */
static void rc_json_figures(FILE *out, const rc_tune_figures *f, const char *plan, int64_t seed) {
  fprintf(out, "{\"n\": %lld, \"seed\": %lld, \"plan\": ", (long long)f->n, (long long)seed);
  rc_json_string(out, plan);
  fprintf(out, ", \"engaged\": %lld, \"blockouts\": %lld, \"objective\": ",
          (long long)f->engaged, (long long)f->blockouts);
  rc_json_number(out, f->objective);
  fputs(", \"mean_t_engage\": ", out);
  rc_json_number(out, f->mean_t_engage);
  fputs(", \"p95_t_engage\": ", out);
  rc_json_number(out, f->p95_t_engage);
  fputs(", \"blockout_rate\": ", out);
  rc_json_number(out, f->blockout_rate);
  fputs(", \"blockout_ci\": [", out);
  rc_json_number(out, f->blockout_lo);
  fputs(", ", out);
  rc_json_number(out, f->blockout_hi);
  fputs("]", out);
  if (f->cycle) {
    /* a drive-cycle tune: per event and per cycle */
    fprintf(out, ", \"simulated\": %lld, \"failures\": %lld", (long long)f->simulated,
            (long long)f->failures);
    rc_json_rate(out, "failure_rate", "failure_ci", f->failure_rate, f->failure_lo, f->failure_hi);
    fprintf(out, ", \"cycles\": %lld, \"cycles_failed\": %lld", (long long)f->cycles,
            (long long)f->cycles_failed);
    rc_json_rate(out, "cycle_failure_rate", "cycle_failure_ci", f->cycle_failure_rate, f->cycle_lo,
                 f->cycle_hi);
  }
  if (f->n_con > 0) {
    fputs(", \"constraints\": [", out);
    for (int k = 0; k < f->n_con; k++) {
      fputs(k ? ", {\"value\": " : "{\"value\": ", out);
      rc_json_number(out, f->con_value[k]);
      fputs(", \"margin\": ", out);
      rc_json_number(out, f->con_margin[k]);
      fprintf(out, ", \"ok\": %s}", f->con_ok[k] ? "true" : "false");
    }
    fprintf(out, "], \"constraints_ok\": %s", f->con_all_ok ? "true" : "false");
  }
  fputs("}", out);
}

/* the synchronization check's figures (SI) as JSON members, after a '{' */
static void rc_json_sync(FILE *out, const rc_tune_sync *c) {
  fprintf(out, "\"feasible\": %s, \"reason\": ", c->feasible ? "true" : "false");
  rc_json_string(out, c->reason);
  fputs(", \"drag\": ", out);
  rc_json_number(out, c->T_drag);
  fputs(", \"cone_max\": ", out);
  rc_json_number(out, c->T_cone);
  fputs(", \"clutch_drag\": ", out);
  rc_json_number(out, c->T_clutch);
  fputs(", \"other_drag\": ", out);
  rc_json_number(out, c->T_other);
  fputs(", \"current\": ", out);
  rc_json_number(out, c->I_most);
  fputs(", \"current_from\": ", out);
  rc_json_string(out, c->I_from ? c->I_from : "");
  fputs(", \"pressure\": ", out);
  rc_json_number(out, c->p);
  fputs(", \"force\": ", out);
  rc_json_number(out, c->F);
  fputs(", \"mu_c\": ", out);
  rc_json_number(out, c->mu_c);
  fputs(", \"w_sync\": ", out);
  rc_json_number(out, c->w_sync);
  fputs(", \"t_sync_min\": ", out);
  rc_json_number(out, c->t_sync_min);
  fputs(", \"t_max\": ", out);
  rc_json_number(out, c->t_max);
  fprintf(out, ", \"by_time\": %s", c->by_time ? "true" : "false");
}

/* ", "sync_events": {...}": a drive-cycle tune's check of its events */
static void rc_json_cycle_sync(FILE *out, const rc_tune_sync_events *s) {
  fprintf(out,
          ", \"sync_events\": {\"events\": %lld, \"infeasible\": %lld, "
          "\"cycle_events\": %d, \"cycle_infeasible\": %d, \"vehicles\": %lld, "
          "\"in_objective\": true, \"pairs\": [",
          s->vehicles * s->events, s->vehicles * s->infeasible, s->events, s->infeasible,
          s->vehicles);
  for (int k = 0; k < s->n_pairs; k++) {
    const rc_tune_sync_pair *p = &s->pair[k];
    fprintf(out, "%s{\"current_gear\": ", k ? ", " : "");
    rc_json_string(out, rc_gear_names[p->gear]);
    fputs(", \"target_gear\": ", out);
    rc_json_string(out, rc_gear_names[p->target]);
    fprintf(out, ", \"events\": %d, \"infeasible\": %d, \"by_time\": %d, \"T_oil_lo\": ",
            p->events, p->infeasible, p->by_time);
    rc_json_number(out, p->T_oil_lo);
    fputs(", \"T_oil_hi\": ", out);
    rc_json_number(out, p->T_oil_hi);
    fputs("}", out);
  }
  fprintf(out, "], \"worst_event\": %d, \"worst\": {", s->worst);
  rc_json_sync(out, &s->check);
  fputs("}}", out);
}

/* {"key": value, ...} of the tunables' paths (after the '{') */
static void rc_json_gains(FILE *out, const rc_tune_spec *spec, const double *x) {
  for (int i = 0; i < spec->n; i++) {
    if (i) fputs(", ", out);
    rc_json_string(out, rc_param_infos[spec->t[i].id].path);
    fputs(": ", out);
    rc_json_number(out, x[i]);
  }
}

/* the object's first members: the run, the objective, the optimizer's end */
static void rc_json_head(FILE *out, const rc_tune_job *job, const rc_tune_outcome *r) {
  const rc_tune_spec *spec = job->spec;
  fputs("{\"file\": ", out);
  rc_json_string(out, job->file);
  fputs(", \"algorithm\": ", out);
  rc_json_string(out, rc_tune_job_algorithm(job));
  fputs(", \"objective_kind\": ", out);
  rc_json_string(out, rc_tune_stat_names[spec->objective]);
  fputs(", \"t_penalty\": ", out);
  rc_json_number(out, spec->t_penalty);
  fputs(", \"w_blockout\": ", out);
  rc_json_number(out, spec->w_blockout);
  fputs(", \"max_blockout_rate\": ", out);
  rc_json_number(out, spec->has_max_blockout ? spec->max_blockout_rate : NAN);
  fputs(", \"status\": ", out);
  rc_json_string(out, r->status);
  fputs(", \"reason\": ", out);
  rc_json_string(out, r->res.reason);
  fprintf(out, ", \"evaluations\": %d, \"wall_time\": ", r->res.evaluations);
  rc_json_number(out, r->res.wall);
  fputs(", \"validation_time\": ", out);
  rc_json_number(out, r->t_val);
  fprintf(out, ", \"threads\": %d, \"best_eval\": %d", job->threads, r->best_eval);
  if (job->cycle)
    fprintf(out, ", \"cycle\": {\"vehicles\": %lld, \"validation_vehicles\": %lld, "
                 "\"events_per_vehicle\": %lld}",
            (long long)spec->vehicles, (long long)spec->val_vehicles,
            (long long)(spec->samples / spec->vehicles));
  if (rc_mpi_size() > 1) fprintf(out, ", \"ranks\": %d", rc_mpi_size());
}

/* "metric": ..., "stat": ..., "unit": ... of a constraint (after a '{') */
static void rc_json_metric(FILE *out, const rc_tune_constraint *c) {
  fputs("\"metric\": ", out);
  rc_json_string(out, rc_tune_metric_names[c->metric]);
  fputs(", \"stat\": ", out);
  rc_json_string(out, rc_tune_cstat_names[c->stat]);
  fputs(", \"unit\": ", out);
  rc_json_string(out, rc_tune_metric_units[c->metric]);
}

/* "tunables": [...], each with its bounds, start, tuned and whether it was exercised,
 * then "start": {...} and "tuned": {...} (left open) */
static void rc_json_tunables(FILE *out, const rc_tune_spec *spec, const rc_tune_outcome *r) {
  fputs(", \"tunables\": [", out);
  for (int i = 0; i < spec->n; i++) {
    const rc_param_info *info = &rc_param_infos[spec->t[i].id];
    fputs(i ? ", {\"key\": " : "{\"key\": ", out);
    rc_json_string(out, info->path);
    fputs(", \"unit\": ", out);
    rc_json_string(out, info->unit);
    fputs(", \"lower\": ", out);
    rc_json_number(out, spec->t[i].lower);
    fputs(", \"upper\": ", out);
    rc_json_number(out, spec->t[i].upper);
    fputs(", \"start\": ", out);
    rc_json_number(out, r->start[i]);
    fputs(", \"tuned\": ", out);
    rc_json_number(out, r->tuned[i]);
    int ab = rc_tune_at_bound(r->tuned[i], spec->t[i].lower, spec->t[i].upper);
    int near = rc_tune_near_bound(r->tuned[i], spec->t[i].lower, spec->t[i].upper);
    rc_tune_state ts = rc_tune_state_of(spec->t[i].id);
    int64_t ran = r->sum.in_after.visits[ts];
    fprintf(out, ", \"at_bound\": %s, \"near_bound\": %s, \"state\": \"%s\", "
            "\"samples_in_state\": %lld, \"identified\": %s}",
            ab < 0 ? "\"lower\"" : ab > 0 ? "\"upper\"" : "null",
            near < 0 ? "\"lower\"" : near > 0 ? "\"upper\"" : "null", rc_tune_state_names[ts],
            (long long)ran, ran > 0 ? "true" : "false");
  }
  fputs("], \"start\": {", out);
  rc_json_gains(out, spec, r->start);
  fputs("}, \"tuned\": {", out);
  rc_json_gains(out, spec, r->tuned);
}

/* closes "tuned", then the constraints (when there are) and "validated" */
static void rc_json_constraints(FILE *out, const rc_tune_spec *spec, const rc_tune_summary *s) {
  fputs("}", out);
  if (spec->n_con == 0) return;
  fputs(", \"constraints\": [", out);
  for (int k = 0; k < spec->n_con; k++) {
    const rc_tune_constraint *c = &spec->con[k];
    char label[160];
    rc_tune_con_label(c, label, sizeof label);
    fputs(k ? ", {" : "{", out);
    rc_json_metric(out, c);
    fputs(", \"bound\": ", out);
    rc_json_number(out, c->bound);
    fputs(", \"label\": ", out);
    rc_json_string(out, label);
    fputs("}", out);
  }
  fprintf(out, "], \"validated\": %s", rc_validated(s) ? "true" : "false");
}

/* "in_sample": {"before", "after"}, "validation": {...} of four figures (the
 * last object left open) */
static void rc_json_sets(FILE *out, const rc_tune_spec *spec, const rc_tune_figures *in_before,
                         const rc_tune_figures *in_after, const rc_tune_figures *val_before,
                         const rc_tune_figures *val_after) {
  const char *tp = rc_plan_names[spec->plan], *vp = rc_plan_names[spec->val_plan];
  fputs("\"in_sample\": {\"before\": ", out);
  rc_json_figures(out, in_before, tp, spec->seed);
  fputs(", \"after\": ", out);
  rc_json_figures(out, in_after, tp, spec->seed);
  fputs("}, \"validation\": {\"before\": ", out);
  rc_json_figures(out, val_before, vp, spec->val_seed);
  fputs(", \"after\": ", out);
  rc_json_figures(out, val_after, vp, spec->val_seed);
}

/* closes "validation", then "points": [...] of the operating points (when there are) */
static void rc_json_points(FILE *out, const rc_tune_job *job, const rc_tune_outcome *r) {
  const rc_tune_spec *spec = job->spec;
  if (job->n_pts == 0) {
    fputs("}", out);
    return;
  }
  fputs("}, \"points\": [", out);
  for (int k = 0; k < job->n_pts; k++) {
    const rc_tune_point *p = &spec->pts[k];
    fputs(k ? ", {\"name\": " : "{\"name\": ", out);
    rc_json_string(out, p->name);
    fputs(", \"file\": ", out);
    rc_json_string(out, p->path);
    fputs(", \"weight\": ", out);
    rc_json_number(out, p->weight);
    fputs(", ", out);
    rc_json_sync(out, &job->sync[k]);
    fputs(", ", out);
    rc_json_sets(out, spec, &r->pt[0][k], &r->pt[1][k], &r->pt[2][k], &r->pt[3][k]);
    fputs("}}", out);
  }
  fputs("]", out);
}

/* one calibration of the front */
static void rc_json_front_point(FILE *out, const rc_tune_spec *spec, int con,
                                const rc_tune_front_point *p) {
  fputs("{\"bound\": ", out);
  rc_json_number(out, p->bound);
  fputs(", \"objective\": ", out);
  rc_json_number(out, p->in.objective);
  fputs(", \"value\": ", out);
  rc_json_number(out, p->in.con_value[con]);
  fputs(", \"val_objective\": ", out);
  rc_json_number(out, p->val.objective);
  fputs(", \"val_value\": ", out);
  rc_json_number(out, p->val.con_value[con]);
  fprintf(out, ", \"feasible\": %s, \"evaluations\": %d, \"overlay\": ",
          p->in.con_all_ok ? "true" : "false", p->evaluations);
  rc_json_string(out, p->overlay);
  fputs(", \"dcm\": ", out);
  rc_json_string(out, p->dcm);
  fputs(", \"tuned\": {", out);
  rc_json_gains(out, spec, p->x);
  fputs("}}", out);
}

/* "front": {metric, stat, unit, start, binds, warning, points} */
static void rc_json_front(FILE *out, const rc_tune_spec *spec, const rc_tune_summary *s,
                          const rc_tune_front *f) {
  const rc_tune_constraint *c = &spec->con[f->con];
  fputs(", \"front\": {", out);
  rc_json_metric(out, c);
  fputs(", \"start\": {\"objective\": ", out);
  rc_json_number(out, s->in_before.objective);
  fputs(", \"value\": ", out);
  rc_json_number(out, s->in_before.con_value[f->con]);
  fputs(", \"val_objective\": ", out);
  rc_json_number(out, s->val_before.objective);
  fputs(", \"val_value\": ", out);
  rc_json_number(out, s->val_before.con_value[f->con]);
  fprintf(out, "}, \"binds\": %s, \"warning\": ", f->warning[0] ? "false" : "true");
  if (f->warning[0])
    rc_json_string(out, f->warning);
  else
    fputs("null", out);
  fputs(", \"points\": [", out);
  for (int i = 0; i < f->k; i++) {
    if (i) fputs(", ", out);
    rc_json_front_point(out, spec, f->con, &f->pts[i]);
  }
  fputs("]}", out);
}

/* "all_points_feasible", "sync_check": [...] and "outputs": {...}, closing the object */
static void rc_json_tail(FILE *out, const rc_tune_job *job) {
  const rc_tune_spec *spec = job->spec;
  fprintf(out, ", \"all_points_feasible\": %s, \"sync_check\": [",
          job->n_infeasible ? "false" : "true");
  for (int k = 0; k < job->n_sync; k++) {
    fputs(k ? ", {\"point\": " : "{\"point\": ", out);
    if (job->n_pts > 0)
      rc_json_string(out, spec->pts[k].name);
    else
      fputs("null", out);
    fputs(", \"file\": ", out);
    rc_json_string(out, job->n_pts > 0 ? spec->pts[k].path : job->file);
    fputs(", ", out);
    rc_json_sync(out, &job->sync[k]);
    fputs("}", out);
  }
  fputs("]", out);
  if (job->has_cycle_sync) rc_json_cycle_sync(out, &job->cycle_sync);
  fputs(", \"outputs\": {\"overlay\": ", out);
  rc_json_string(out, job->out);
  fputs(", \"dcm\": ", out);
  rc_json_string(out, job->dcm);
  fputs(", \"history\": ", out);
  rc_json_string(out, job->history);
  fputs(", \"db\": ", out);
  if (job->db)
    rc_json_string(out, job->db);
  else
    fputs("null", out);
  fputs("}}\n", out);
}

/* ", "validation_rare": {...}" (null when a stop ended the tune before it) */
static void rc_json_rare(FILE *out, const rc_tune_outcome *r) {
  const rc_tune_rare *t = r->rare;
  fputs(", \"validation_rare\": ", out);
  if (!t) {
    fputs("null", out);
    return;
  }
  const rc_subset_result *e = &t->study.r;
  const rc_subset_opts *o = &t->cfg.opts;
  fputs("{\"file\": ", out);
  rc_json_string(out, t->cfg.param_file);
  fputs(", \"failures\": ", out);
  rc_json_string(out, t->study.failures[0] ? t->study.failures : "all");
  fprintf(out, ", \"n_level\": %llu, \"p0\": ", (unsigned long long)o->n_level);
  rc_json_number(out, o->p0);
  fputs(", \"proposal\": ", out);
  rc_json_number(out, o->proposal);
  fprintf(out, ", \"max_levels\": %d, \"target_cov\": ", o->max_levels);
  rc_json_number(out, o->target_cov);
  fprintf(out, ", \"seed\": %llu, \"complete\": %s, \"reached\": %s, \"end\": \"%s\"",
          (unsigned long long)o->seed, t->study.complete ? "true" : "false",
          e->reached ? "true" : "false", rc_subset_end_names[e->end]);
  const struct {
    const char *key;
    double v;
  } num[] = {{"p", e->p}, {"cov", e->cov}, {"cov_max", e->cov_max},
             {"cov_lineage", e->cov_lineage}, {"dof", e->dof}};
  for (size_t k = 0; k < sizeof num / sizeof num[0]; k++) {
    fprintf(out, ", \"%s\": ", num[k].key);
    rc_json_number(out, num[k].v);
  }
  fputs(", \"ci\": [", out);
  rc_json_number(out, e->lo);
  fputs(", ", out);
  rc_json_number(out, e->hi);
  fprintf(out, "], \"model_runs\": %llu, \"runs\": %d, \"levels\": %d, \"wall_time\": ",
          (unsigned long long)e->model_runs, e->runs, e->levels);
  rc_json_number(out, t->study.wall);
  fputs(", \"db\": ", out);
  rc_json_string(out, t->db);
  /* as railcal rare's JSON: the blocking assumption over the runs of the levels */
  const rc_blocking_range *b = &t->study.blocking;
  fputs(", \"warnings\": [", out);
  rc_blocking_json_of(RC_BLOCKING_RARE, t->study.enforce_blocking, b->n, b->min, b->max, out);
  fputs("]", out);
  fputs(", \"command\": ", out);
  rc_json_string(out, t->command);
  fputs(", \"resume_command\": ", out);
  rc_json_string(out, t->resume_command);
  fputs("}", out);
}

void rc_tune_print_json(FILE *out, const rc_tune_job *job, const rc_tune_outcome *r,
                        const rc_tune_front *f) {
  rc_json_head(out, job, r);
  rc_json_tunables(out, job->spec, r);
  rc_json_constraints(out, job->spec, &r->sum);
  fputs(", ", out);
  rc_json_sets(out, job->spec, &r->sum.in_before, &r->sum.in_after, &r->sum.val_before,
               &r->sum.val_after);
  rc_json_points(out, job, r);
  /* as batch's JSON summary: the tuned gains' validation */
  fputs(", \"warnings\": [", out);
  rc_tune_blocking_json(&r->sum, out);
  fputs("]", out);
  if (job->spec->rare) rc_json_rare(out, r);
  if (f) rc_json_front(out, job->spec, &r->sum, f);
  rc_json_tail(out, job);
}

/* rc_tune_out.c - the tuned overlay, the DCM file and the history CSV. */
/* realpath is XSI */
#ifndef _XOPEN_SOURCE
#define _XOPEN_SOURCE 700
#endif
#include "optimize/rc_tune_out.h"
#include "optimize/rc_tune.h"
#include "optimize/rc_tune_cycle.h"

#include "params/rc_units.h"
#include "results/rc_json.h"
#include "results/rc_percent.h"

#include <dirent.h>
#include <errno.h>
#include <limits.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* ---- helpers ---- */

void rc_tune_dcm_name(const char *path, char *buf, size_t size) {
  size_t n = 0;
  for (; path[n] && n + 1 < size; n++) {
    char c = path[n];
    buf[n] = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ? c : '_';
  }
  buf[n] = '\0';
}

void rc_tune_dirname(const char *path, char *buf, size_t size) {
  const char *slash = strrchr(path, '/');
  if (!slash)
    snprintf(buf, size, ".");
  else if (slash == path)
    snprintf(buf, size, "/");
  else
    snprintf(buf, size, "%.*s", (int)(slash - path), path);
}

/* split an absolute path into its components (in place); returns the count */
static int rc_components(char *path, char **comp, int max) {
  int n = 0;
  char *save = NULL;
  for (char *tok = strtok_r(path, "/", &save); tok && n < max; tok = strtok_r(NULL, "/", &save))
    comp[n++] = tok;
  return n;
}

bool rc_tune_relative_path(const char *dir, const char *target, char *buf, size_t size) {
  char d[PATH_MAX], t[PATH_MAX];
  char *dc[256], *tc[256];
  if (!realpath(target, t)) return false;
  if (!realpath(dir, d)) {
    snprintf(buf, size, "%s", t);
    return true;
  }
  int nd = rc_components(d, dc, 256), nt = rc_components(t, tc, 256);
  int common = 0;
  while (common < nd && common < nt - 1 && strcmp(dc[common], tc[common]) == 0) common++;
  /* nothing in common but the root: the absolute path reads better */
  if (common == 0) {
    if (!realpath(target, t)) return false;
    snprintf(buf, size, "%s", t);
    return true;
  }
  size_t n = 0;
  buf[0] = '\0';
  for (int i = common; i < nd && n + 4 < size; i++) n += (size_t)snprintf(buf + n, size - n, "../");
  for (int i = common; i < nt && n < size; i++)
    n += (size_t)snprintf(buf + n, size - n, "%s%s", tc[i], i + 1 < nt ? "/" : "");
  return n < size;
}

/* " unit" of a documented unit, empty for dimensionless */
static const char *rc_unit_text(const char *unit) { return strcmp(unit, "-") ? unit : ""; }

int rc_tune_remove_stale_tmp(const char *path) {
  char dir[PATH_MAX];
  rc_tune_dirname(path, dir, sizeof dir);
  const char *slash = strrchr(path, '/'), *base = slash ? slash + 1 : path;
  const size_t bn = strlen(base);
  DIR *d = bn ? opendir(dir) : NULL;
  if (!d) return 0;
  int removed = 0;
  for (struct dirent *e = readdir(d); e; e = readdir(d)) {
    /* NAME.tmp<digits> exactly: another file that starts so is not ours */
    const char *n = e->d_name;
    if (strncmp(n, base, bn) != 0 || strncmp(n + bn, ".tmp", 4) != 0) continue;
    const char *digits = n + bn + 4;
    size_t nd = strlen(digits);
    if (nd == 0 || nd > 9 || strspn(digits, "0123456789") != nd) continue;
    long pid = strtol(digits, NULL, 10);
    /* ours, or a process that lives (or that we may not signal): kept */
    if (pid <= 0 || pid == (long)getpid()) continue;
    errno = 0;
    if (kill((pid_t)pid, 0) == 0 || errno != ESRCH) continue;
    char full[PATH_MAX + 512];
    struct stat sb;
    snprintf(full, sizeof full, "%s/%s", dir, n);
    if (lstat(full, &sb) != 0 || !S_ISREG(sb.st_mode)) continue;
    removed += unlink(full) == 0;
  }
  closedir(d);
  return removed;
}

/* a temporary file next to path, for an all-or-nothing write; the ones a killed
 * tune left beside it go first */
static FILE *rc_open_tmp(const char *path, char *tmp, size_t size, rc_diag *diag) {
  rc_tune_remove_stale_tmp(path);
  snprintf(tmp, size, "%s.tmp%ld", path, (long)getpid());
  FILE *f = fopen(tmp, "w");
  if (!f)
    snprintf(diag->msg, sizeof diag->msg, "cannot write %.900s: %s", tmp, strerror(errno));
  return f;
}

/* whether path is an existing SQLite database ("SQLite format 3\0"): tune's own
 * outputs are text, so such a file is a results database that --force never
 * replaces (it may have appeared while the tune ran) */
static bool rc_is_database(const char *path) {
  static const char magic[16] = "SQLite format 3";
  char head[16];
  FILE *f = fopen(path, "rb");
  if (!f) return false;
  size_t n = fread(head, 1, sizeof head, f);
  fclose(f);
  return n == sizeof head && memcmp(head, magic, sizeof head) == 0;
}

static rc_status rc_database_refused(const char *path, rc_diag *diag) {
  snprintf(diag->msg, sizeof diag->msg,
           "%.900s is an SQLite database, which is never overwritten (--force replaces "
           "tune's own outputs only); expected a new file name", path);
  return RC_ERR_IO;
}

/* close the temporary file and move it to path (refusing an existing path
 * unless overwrite, and a database always) */
static rc_status rc_commit_tmp(FILE *f, const char *tmp, const char *path, bool overwrite,
                               rc_diag *diag) {
  bool bad = ferror(f) != 0;
  if (fclose(f) != 0) bad = true;
  if (bad) {
    snprintf(diag->msg, sizeof diag->msg, "cannot write %.900s: %s", path, strerror(errno));
    unlink(tmp);
    return RC_ERR_IO;
  }
  if (overwrite && rc_is_database(path)) {
    unlink(tmp);
    return rc_database_refused(path, diag);
  }
  int rc = overwrite ? rename(tmp, path) : link(tmp, path);
  int err = errno;
  if (!overwrite || rc != 0) unlink(tmp);
  if (rc == 0) return RC_OK;
  if (err == EEXIST)
    snprintf(diag->msg, sizeof diag->msg,
             "%.900s exists; expected a new file name (or --force to replace it)", path);
  else
    snprintf(diag->msg, sizeof diag->msg, "cannot write %.900s: %s", path, strerror(err));
  return RC_ERR_IO;
}

/* a number for a comment: %.6g, "-" for NaN */
static void rc_num(char *buf, size_t size, double v, double scale) {
  if (isnan(v))
    snprintf(buf, size, "-");
  else
    snprintf(buf, size, "%.6g", v * scale);
}

/* the before/after table as comment lines starting with prefix */
static void rc_figures_comment(FILE *f, const char *prefix, const rc_tune_summary *s) {
  const struct {
    const char *set, *gains;
    const rc_tune_figures *fig;
  } rows[4] = {{"in-sample", "before", &s->in_before},
               {"in-sample", "after", &s->in_after},
               {"validation", "before", &s->val_before},
               {"validation", "after", &s->val_after}};
  /* the objective is a time, as t_engage: both in its display unit */
  double k;
  const char *ms = rc_units_display("s", &k);
  char h_obj[32], h_mean[32], h_p95[32];
  snprintf(h_obj, sizeof h_obj, "objective %s", ms);
  snprintf(h_mean, sizeof h_mean, "mean t_eng %s", ms);
  snprintf(h_p95, sizeof h_p95, "p95 t_eng %s", ms);
  fprintf(f, "%s %-11s %-7s %8s %12s %14s %13s  %s\n", prefix, "sample set", "gains", "n", h_obj,
          h_mean, h_p95, "block-out rate (95 % interval)");
  for (int i = 0; i < 4; i++) {
    const rc_tune_figures *g = rows[i].fig;
    char obj[32], mean[32], p95[32];
    rc_num(obj, sizeof obj, g->objective, k);
    rc_num(mean, sizeof mean, g->mean_t_engage, k);
    rc_num(p95, sizeof p95, g->p95_t_engage, k);
    rc_pct_text t = rc_pct_interval(g->blockout_rate, g->blockout_lo, g->blockout_hi);
    fprintf(f, "%s %-11s %-7s %8lld %12s %14s %13s  %s %% (%s .. %s %%)\n", prefix, rows[i].set,
            rows[i].gains, (long long)g->n, obj, mean, p95, t.est, t.lo, t.hi);
  }
}

/* ---- constraints and the verdict, as the terminal prints them ---- */

const char *rc_tune_con_unit(const rc_tune_constraint *c, double *scale) {
  return rc_units_display(rc_tune_metric_units[c->metric], scale);
}

void rc_tune_con_label(const rc_tune_constraint *c, char *buf, size_t size) {
  const char *metric = rc_tune_metric_names[c->metric], *stat = rc_tune_cstat_names[c->stat];
  const size_t lm = strlen(metric), ls = strlen(stat);
  const bool said = lm > ls && metric[lm - ls - 1] == '_' && strcmp(metric + lm - ls, stat) == 0;
  double k;
  const char *unit = rc_tune_con_unit(c, &k);
  snprintf(buf, size, "%s%s%s %s %.6g%s%s", metric, said ? "" : " ", said ? "" : stat,
           rc_tune_cstat_lower(c->stat) ? ">=" : "<=", c->bound * k, strcmp(unit, "-") ? " " : "",
           strcmp(unit, "-") ? unit : "");
}

/* the verdict as comment lines (after prefix), so that a file that failed does
 * not look like one that passed: NOT VALIDATED for each constraint the tuned
 * gains meet on the sample set and break on the validation set, the sample
 * set's own breach, each written gain at a bound; "validated" when none */
int rc_tune_print_not_validated(FILE *f, const char *prefix, const rc_tune_spec *spec,
                                const rc_tune_summary *s) {
  int lines = 0;
  for (int k = 0; k < spec->n_con; k++) {
    if (!(s->in_after.con_ok[k] && !s->val_after.con_ok[k])) continue;
    char label[160];
    rc_tune_con_label(&spec->con[k], label, sizeof label);
    double sc;
    const char *u = rc_tune_con_unit(&spec->con[k], &sc);
    fprintf(f, "%s NOT VALIDATED: the tuned gains meet %s on the sample set (%.5g %s) but break "
               "it on the validation set (%.5g %s)\n",
            prefix, label, sc * s->in_after.con_value[k], u, sc * s->val_after.con_value[k], u);
    lines++;
  }
  return lines;
}

/* a drive-cycle tune's sets are events: batch's wording of a sweep counts
 * samples ("in all 24 samples ("), which becomes "in all 24 events (" (shorter:
 * it fits in place) */
static void rc_events_wording(const rc_tune_figures *v, char *text) {
  static const char from[] = " samples (", to[] = " events (";
  char *at = v->cycle ? strstr(text, from) : NULL;
  if (!at) return;
  memcpy(at, to, sizeof to - 1);
  memmove(at + sizeof to - 1, at + sizeof from - 1, strlen(at + sizeof from - 1) + 1);
}

const char *rc_tune_blocking_warning(const rc_tune_summary *s, char *buf, size_t size) {
  const rc_tune_figures *v = &s->val_after;
  const char *w = rc_blocking_warning(v->enforce_blocking, v->blocking.n, v->blocking.min,
                                      v->blocking.max, buf, size);
  if (w) rc_events_wording(v, buf);
  return w;
}

bool rc_tune_blocking_json(const rc_tune_summary *s, FILE *f) {
  const rc_tune_figures *v = &s->val_after;
  if (!v->cycle)
    return rc_blocking_json(v->enforce_blocking, v->blocking.n, v->blocking.min, v->blocking.max,
                            f);
  /* through memory, for the events' wording of its message */
  char *text = NULL;
  size_t len = 0;
  FILE *m = open_memstream(&text, &len);
  bool any = m && rc_blocking_json(v->enforce_blocking, v->blocking.n, v->blocking.min,
                                   v->blocking.max, m);
  if (m && fclose(m) != 0) any = false;
  if (any) {
    rc_events_wording(v, text);
    fputs(text, f);
  }
  free(text);
  return any;
}

/* the blocking-assumption warning of the validation as a comment line (after
 * prefix); none when there is none. Beside the verdict, not part of it */
static void rc_blocking_comment(FILE *f, const char *prefix, const rc_tune_summary *s) {
  char warn[512];
  if (rc_tune_blocking_warning(s, warn, sizeof warn))
    fprintf(f, "%s validation of the tuned gains: %s\n", prefix, warn);
}

static void rc_verdict_comment(FILE *f, const char *prefix, const rc_tune_spec *spec,
                               const rc_tune_summary *s) {
  bool any = rc_tune_print_not_validated(f, prefix, spec, s) > 0;
  if ((spec->n_con > 0 || spec->has_max_blockout) && !s->in_after.con_all_ok) {
    fprintf(f, "%s NOT FEASIBLE: the tuned gains break a constraint on the sample set: none of "
               "the %d evaluated gains met them all\n",
            prefix, s->evaluations);
    any = true;
  }
  for (int i = 0; i < spec->n; i++) {
    if (!rc_tune_identified(&s->in_after, spec->t[i].id)) continue;
    const int ab = rc_tune_at_bound(s->tuned[i], spec->t[i].lower, spec->t[i].upper);
    if (ab == 0) continue;
    const rc_param_info *info = &rc_param_infos[spec->t[i].id];
    fprintf(f, "%s at %s bound: %s = %.6g %s; widen the bound if the limit it stands for "
               "allows\n",
            prefix, ab < 0 ? "its lower" : "its upper", info->path, s->tuned[i], info->unit);
    any = true;
  }
  if (!any)
    fprintf(f, "%s validated: every constraint met on the sample set and the validation set, no "
               "gain at a bound\n",
            prefix);
}

/* a comment line (after prefix) for each tunable the sample set does not
 * identify, which the outputs leave out; marks them done */
static void rc_left_out(FILE *f, const char *prefix, const rc_tune_spec *spec,
                        const rc_tune_summary *sum, bool *done) {
  for (int i = 0; i < spec->n; i++) {
    const rc_param_info *info = &rc_param_infos[spec->t[i].id];
    if (rc_tune_identified(&sum->in_after, spec->t[i].id)) continue;
    const char *state = rc_tune_state_names[rc_tune_state_of(spec->t[i].id)];
    fprintf(f, "%s left out: %s, NOT IDENTIFIED: no sample of the tuning set ran %s, so any "
               "value gives the same figures; the base's value stays\n",
            prefix, info->path, state);
    if (done) done[i] = true;
  }
}

/* ---- the overlay ---- */

/* the first component of a section ("controller" of "controller.presync") and
 * the rest ("presync", or "") */
static void rc_split_section(const char *sec, char *top, size_t tsize, const char **rest) {
  const char *dot = strchr(sec, '.');
  size_t n = dot ? (size_t)(dot - sec) : strlen(sec);
  snprintf(top, tsize, "%.*s", (int)n, sec);
  *rest = dot ? dot + 1 : "";
}

rc_status rc_tune_write_overlay(const char *path, const rc_tune_spec *spec,
                                const rc_tune_summary *sum, bool overwrite, rc_diag *diag) {
  char dir[PATH_MAX], base[PATH_MAX], tmp[PATH_MAX + 32];
  rc_tune_dirname(path, dir, sizeof dir);
  if (!rc_tune_relative_path(dir, sum->param_file, base, sizeof base)) {
    snprintf(diag->msg, sizeof diag->msg, "%.900s: cannot resolve the path: %s", sum->param_file,
             strerror(errno));
    return RC_ERR_IO;
  }
  FILE *f = rc_open_tmp(path, tmp, sizeof tmp, diag);
  if (!f) return RC_ERR_IO;
  fprintf(f, "# railcal tune: the tuned controller of %s\n", sum->param_file);
  fprintf(f, "# algorithm %s, %d evaluation%s in %.1f s, the start included (%s: %s)\n",
          sum->algorithm, sum->evaluations, sum->evaluations == 1 ? "" : "s", sum->wall,
          sum->status, sum->reason);
  fprintf(f, "# objective: %s of t_engage (t_penalty %.6g s) + %.6g s * blockout_rate%s",
          rc_tune_stat_names[spec->objective], spec->t_penalty, spec->w_blockout,
          spec->has_max_blockout ? "" : "\n");
  if (spec->has_max_blockout)
    fprintf(f, ", subject to blockout_rate <= %.6g\n", spec->max_blockout_rate);
  char in[160], val[160];
  rc_tune_set_words(spec, false, in, sizeof in);
  rc_tune_set_words(spec, true, val, sizeof val);
  fprintf(f, "# sample set: %s; validation: %s\n", in, val);
  rc_verdict_comment(f, "#", spec, sum);
  rc_blocking_comment(f, "#", sum);
  rc_figures_comment(f, "#", sum);
  if (spec->vehicles > 0)
    /* a drive-cycle tune's overlay is a cycle file: its in-sample events again */
    fprintf(f,
            "# run its in-sample events again with `railcal cycle %s --vehicles %lld --seed "
            "%lld`; `railcal sim`, `railcal batch` and `railcal tune` take it too\n",
            path, (long long)spec->vehicles, (long long)spec->seed);
  else
    fprintf(f, "# run it with `railcal sim %s`; `railcal batch` and `railcal tune` take it too\n",
            path);
  /* an unidentified gain is not written: the base's value stays */
  bool done[RC_TUNE_MAX] = {false};
  rc_left_out(f, "#", spec, sum, done);
  fprintf(f, "base: %s\n", base);
  /* the values grouped by section: each top-level section once, each
   * subsection once below it, in the order the tunables first name them */
  for (int i = 0; i < spec->n; i++) {
    if (done[i]) continue;
    char top[64], top_j[64];
    const char *rest = NULL, *rest_j = NULL;
    rc_split_section(rc_param_infos[spec->t[i].id].section, top, sizeof top, &rest);
    fprintf(f, "%s:\n", top);
    /* every subsection of this top, in order */
    for (int j = i; j < spec->n; j++) {
      if (done[j]) continue;
      rc_split_section(rc_param_infos[spec->t[j].id].section, top_j, sizeof top_j, &rest_j);
      if (strcmp(top, top_j) != 0) continue;
      const char *indent = rest_j[0] ? "    " : "  ";
      if (rest_j[0]) fprintf(f, "  %s:\n", rest_j);
      for (int k = j; k < spec->n; k++) {
        const char *rest_k = NULL;
        char top_k[64];
        if (done[k]) continue;
        rc_split_section(rc_param_infos[spec->t[k].id].section, top_k, sizeof top_k, &rest_k);
        if (strcmp(top, top_k) != 0 || strcmp(rest_j, rest_k) != 0) continue;
        const rc_tunable *t = &spec->t[k];
        const rc_param_info *info = &rc_param_infos[t->id];
        const char *u = rc_unit_text(info->unit);
        /* the shortest text that reads back as the tuned double (as params dump
         * and the DCM write it; with its unit where a bare number would not be) */
        char v[RC_EXACT_TEXT_MAX + 64];
        rc_units_exact_value(v, sizeof v, sum->tuned[k], info->unit);
        fprintf(f, "%s%s: %s   # %s%sbounds [%.6g, %.6g], start %.10g\n", indent, info->key, v,
                u, u[0] ? ", " : "", t->lower, t->upper, sum->start[k]);
        done[k] = true;
      }
    }
  }
  return rc_commit_tmp(f, tmp, path, overwrite, diag);
}

/* ---- DCM ---- */

rc_status rc_tune_write_dcm(const char *path, const rc_tune_spec *spec,
                            const rc_tune_summary *sum, bool overwrite, rc_diag *diag) {
  char tmp[PATH_MAX + 32], name[128];
  FILE *f = rc_open_tmp(path, tmp, sizeof tmp, diag);
  if (!f) return RC_ERR_IO;
  fprintf(f, "KONSERVIERUNG_FORMAT 2.0\n\n");
  fprintf(f, "* railcal tune: the tuned controller of %s\n", sum->param_file);
  fprintf(f, "* algorithm %s, %d evaluation%s, the start included (%s)\n", sum->algorithm,
          sum->evaluations, sum->evaluations == 1 ? "" : "s", sum->status);
  rc_verdict_comment(f, "*", spec, sum);
  rc_blocking_comment(f, "*", sum);
  rc_figures_comment(f, "*", sum);
  rc_left_out(f, "*", spec, sum, NULL);
  for (int i = 0; i < spec->n; i++) {
    const rc_param_info *info = &rc_param_infos[spec->t[i].id];
    if (!rc_tune_identified(&sum->in_after, spec->t[i].id)) continue;
    rc_tune_dcm_name(info->path, name, sizeof name);
    fprintf(f, "\nFESTWERT %s\n", name);
    fprintf(f, "   LANGNAME \"%s\"\n", info->path);
    fprintf(f, "   EINHEIT_W \"%s\"\n", strcmp(info->unit, "-") ? info->unit : "");
    /* the shortest decimal of the same double: what a calibration tool reads */
    char wert[40];
    rc_fmt_shortest(wert, sizeof wert, sum->tuned[i]);
    fprintf(f, "   WERT %s\n", wert);
    fprintf(f, "END\n");
  }
  return rc_commit_tmp(f, tmp, path, overwrite, diag);
}

/* ---- the history CSV ----
 *
 * Written under a temporary name beside it (flushed row by row, so a look at
 * it shows the run so far) and moved into place when the tune closes it: a
 * tune that fails (a full disk) leaves no history as if complete, and no file
 * that refuses the same command run again. */

struct rc_tune_csv {
  FILE *f;
  char path[PATH_MAX];
  char tmp[PATH_MAX + 32];
  bool overwrite;
  int n;
  bool has_con;  /* constraints: the violation column is filled */
  bool failed;
};

static void rc_csv_num(FILE *f, double v) {
  if (!isnan(v)) fprintf(f, "%.17g", v);
}

/* a write of the history that failed with err: a full disk says so; RC_ERR_WRITE */
static rc_status rc_csv_fail(rc_tune_csv *c, int err, rc_diag *diag) {
  c->failed = true;
  snprintf(diag->msg, sizeof diag->msg, "%s while writing the history %.900s: %s",
           err == ENOSPC || err == EDQUOT ? "disk full" : "error", c->path,
           strerror(err ? err : EIO));
  return RC_ERR_WRITE;
}

/* the buffered rows out to the file; RC_OK or rc_csv_fail */
static rc_status rc_csv_flush(rc_tune_csv *c, rc_diag *diag) {
  errno = 0;
  if (fflush(c->f) == 0 && !ferror(c->f)) return RC_OK;
  return rc_csv_fail(c, errno, diag);
}

rc_status rc_tune_csv_open(const char *path, const rc_tune_spec *spec, bool overwrite,
                           rc_tune_csv **out, rc_diag *diag) {
  *out = NULL;
  struct stat sb;
  if (overwrite && rc_is_database(path)) return rc_database_refused(path, diag);
  if (!overwrite && lstat(path, &sb) == 0) {
    snprintf(diag->msg, sizeof diag->msg,
             "%.900s exists; expected a new file name (or --force to replace it)", path);
    return RC_ERR_IO;
  }
  rc_tune_csv *c = calloc(1, sizeof *c);
  if (!c) {
    snprintf(diag->msg, sizeof diag->msg, "out of memory");
    return RC_ERR_NOMEM;
  }
  snprintf(c->path, sizeof c->path, "%s", path);
  c->f = rc_open_tmp(path, c->tmp, sizeof c->tmp, diag);
  if (!c->f) {
    free(c);
    return RC_ERR_IO;
  }
  c->overwrite = overwrite;
  c->n = spec->n;
  c->has_con = spec->has_max_blockout || spec->n_con > 0;
  fprintf(c->f, "eval,stage,objective,mean_t_engage,p95_t_engage,blockout_rate,violation");
  for (int i = 0; i < spec->n; i++) fprintf(c->f, ",%s", rc_param_infos[spec->t[i].id].path);
  fprintf(c->f, "\n");
  rc_status st = rc_csv_flush(c, diag);
  if (st != RC_OK) {
    rc_tune_csv_discard(c);
    return st;
  }
  *out = c;
  return RC_OK;
}

rc_status rc_tune_csv_row(rc_tune_csv *c, const rc_optim_point *p, const char *stage,
                          rc_diag *diag) {
  if (!c) return RC_OK;
  fprintf(c->f, "%d,%s,", p->eval, stage);
  rc_csv_num(c->f, p->f.objective);
  for (int k = 0; k < 3; k++) {
    fputc(',', c->f);
    rc_csv_num(c->f, p->f.aux[k]);
  }
  fputc(',', c->f);
  if (c->has_con) rc_csv_num(c->f, p->f.constraint);
  for (int i = 0; i < c->n; i++) {
    fputc(',', c->f);
    rc_csv_num(c->f, p->x[i]);
  }
  fputc('\n', c->f);
  return rc_csv_flush(c, diag);
}

rc_status rc_tune_csv_close(rc_tune_csv *c, rc_diag *diag) {
  if (!c) return RC_OK;
  rc_status st = c->failed ? rc_csv_fail(c, 0, diag) : rc_csv_flush(c, diag);
  if (st != RC_OK) {
    rc_tune_csv_discard(c);
    return st;
  }
  /* on disk before its name says it is complete */
  errno = 0;
  if (fsync(fileno(c->f)) != 0 && errno != EINVAL) {
    st = rc_csv_fail(c, errno, diag);
    rc_tune_csv_discard(c);
    return st;
  }
  FILE *f = c->f;
  c->f = NULL;
  st = rc_commit_tmp(f, c->tmp, c->path, c->overwrite, diag);
  free(c);
  return st;
}

void rc_tune_csv_discard(rc_tune_csv *c) {
  if (!c) return;
  if (c->f) fclose(c->f);
  unlink(c->tmp);
  free(c);
}

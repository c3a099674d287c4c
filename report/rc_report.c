/* rc_report.c - rc_report_write: the report of a results database put together
 * from its parts: the sweep's numbers (report/rc_report_data.c), its plots
 * (report/rc_report_plots.c) and page (report/rc_report_html.c), the tuning
 * run (report/rc_report_tune.c), the Sobol indices (report/rc_report_sobol.c) and
 * a subset simulation (report/rc_report_rare.c). */
#define _DEFAULT_SOURCE /* mkdtemp */
#include "report/rc_report.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "report/rc_plot.h"
#include "report/rc_report_cycle.h"
#include "report/rc_report_data.h"
#include "report/rc_report_page.h"
#include "report/rc_report_rare.h"
#include "report/rc_report_sobol.h"
#include "report/rc_report_tune.h"
#include "results/rc_store.h"

/* what one report holds while it is written */
typedef struct rc_rep_parts {
  rc_store *store;
  bool sweep;         /* the page shows the sweep */
  rc_rep_sweep *w;    /* the sweep (NULL without one) */
  rc_rep_tune *tune;  /* the tuning run (NULL without one) */
  rc_rep_sobol *sobol;
  bool rare;          /* a subset simulation's database (railcal rare) */
} rc_rep_parts;

/* open the database and load what it holds: a sweep, a tuning run or both */
static rc_status rc_rep_open(const char *db, const rc_report_opts *o, rc_rep_parts *p,
                             rc_diag *diag) {
  rc_status st = rc_store_open_read(db, true, &p->store, diag);
  if (st != RC_OK) return st;
  p->sweep = rc_store_has_table(p->store, "run") && rc_store_has_table(p->store, "samples");
  st = rc_rep_tune_load(p->store, &p->tune, diag);
  if (st == RC_OK) st = rc_rep_sobol_load(p->store, &p->sobol, diag);
  if (st != RC_OK) return st;
  p->rare = rc_store_has_table(p->store, "rare_levels");
  if (!p->sweep && !p->tune && !p->rare)
    return rc_diag_fail(diag, RC_ERR_VALUE,
                        "%s holds neither a sweep (tables run and samples), a tuning run "
                        "(table tune_run) nor a subset simulation (table rare_levels): is it a "
                        "railcal results database?",
                        db);
  if (!p->sweep) return RC_OK;
  p->w = calloc(1, sizeof *p->w);
  if (!p->w) return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory for the report of %s", db);
  p->w->db = db;
  st = rc_rep_sweep_load(p->store, p->w, o, diag);
  if (st == RC_OK && p->sobol) st = rc_rep_sobol_rates(p->store, p->sobol, p->w, diag);
  if (st == RC_OK && p->w->n == 0 && p->tune) p->sweep = false;
  return st;
}

/* a stop asked for (Ctrl-C, kill): the report ends at the next stage */
static rc_status rc_rep_stop_check(const rc_report_opts *o, const char *dir, rc_diag *diag) {
  if (!o->stop || !*o->stop) return RC_OK;
  return rc_diag_fail(diag, RC_ERR_IO, "interrupted: nothing written to %s", dir);
}

/* the streaming pass (it fills the scatter plot) and every plot, a stop checked
 * between the groups; dir is DIR the user named (for the stop's message) */
static rc_status rc_rep_plots(rc_rep_ctx *c, const rc_rep_parts *p, const rc_report_opts *o,
                              const char *dir) {
  rc_status st = RC_OK;
  rc_rep_sweep *w = p->w;
  if (p->sweep && w->n > 0) {
    st = rc_rep_scatter_open(c, w, o);
    if (st == RC_OK) st = rc_rep_stream(p->store, w, c->diag);
    if (st == RC_OK && w->tally) rc_rep_tally_bins(w);
    if (st == RC_OK) st = rc_rep_scatter_finish(c, w);
    if (st == RC_OK) st = rc_rep_stop_check(o, dir, c->diag);
    if (st != RC_OK) return st;
    rc_rep_where(w);
    st = rc_rep_sweep_plots(c, w);
    if (st == RC_OK) st = rc_rep_stop_check(o, dir, c->diag);
    if (st == RC_OK && p->sobol) st = rc_rep_sobol_plots(c, p->sobol);
    if (st == RC_OK) st = rc_rep_stop_check(o, dir, c->diag);
    if (st != RC_OK) return st;
  }
  if (p->tune) st = rc_rep_tune_plots(c, p->tune);
  if (st == RC_OK) st = rc_rep_stop_check(o, dir, c->diag);
  return st;
}

/* ---- the stage: DIR/.report-XXXXXX, moved into DIR once whole ---- */

/* the stage, with an empty stand-in for every script in dir someone changed
 * (rc_plot_script_ours 0), so that a plot picks the same script name in the
 * stage as it would in dir (NAME.new.gp beside a kept NAME.gp) */
static rc_status rc_rep_stage_make(const char *dir, char *stage, size_t size, rc_diag *diag) {
  snprintf(stage, size, "%s/.report-XXXXXX", dir);
  if (!mkdtemp(stage)) {
    stage[0] = '\0'; /* none made: nothing to remove */
    return rc_diag_fail(diag, RC_ERR_IO, "cannot write into directory %s: %s", dir,
                        strerror(errno));
  }
  DIR *d = opendir(dir);
  if (!d) return rc_diag_fail(diag, RC_ERR_IO, "cannot read directory %s: %s", dir, strerror(errno));
  rc_status st = RC_OK;
  for (struct dirent *e; st == RC_OK && (e = readdir(d)) != NULL;) {
    size_t len = strlen(e->d_name);
    if (e->d_name[0] == '.' || len < 4 || strcmp(e->d_name + len - 3, ".gp") != 0) continue;
    char path[PATH_MAX + 300], in[PATH_MAX + 300];
    snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
    if (rc_plot_script_ours(path) != 0) continue;
    snprintf(in, sizeof in, "%s/%s", stage, e->d_name);
    FILE *f = fopen(in, "w");
    if (!f || fclose(f) != 0)
      st = rc_diag_fail(diag, RC_ERR_IO, "cannot write %s: %s", in, strerror(errno));
  }
  closedir(d);
  return st;
}

/* an empty script of the stage: a stand-in for one of dir someone changed (the
 * scripts railcal writes are never empty: they end with its mark) */
static bool rc_rep_stand_in(const char *stage, const char *name) {
  size_t len = strlen(name);
  if (len < 4 || strcmp(name + len - 3, ".gp") != 0) return false;
  char path[PATH_MAX + 300];
  snprintf(path, sizeof path, "%s/%s", stage, name);
  struct stat sb;
  return stat(path, &sb) == 0 && S_ISREG(sb.st_mode) && sb.st_size == 0;
}

/* remove the stage and everything in it */
static void rc_rep_stage_remove(const char *stage) {
  DIR *d = opendir(stage);
  if (d) {
    for (struct dirent *e; (e = readdir(d)) != NULL;) {
      if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
      char path[PATH_MAX + 300];
      snprintf(path, sizeof path, "%s/%s", stage, e->d_name);
      unlink(path);
    }
    closedir(d);
  }
  rmdir(stage);
}

/* ---- a report never replaces a file railcal did not write ---- */

/* path is a report page of railcal's: its heading line "DB · report made TIME by
 * railcal" (rc_rep_page_head) within the page's first 16 KiB */
static bool rc_rep_page_ours(const char *path) {
  FILE *f = fopen(path, "rb");
  if (!f) return false;
  char buf[16384];
  size_t n = fread(buf, 1, sizeof buf - 1, f);
  fclose(f);
  buf[n] = '\0';
  const char *sub = strstr(buf, "<p class=\"sub\">");
  const char *made = sub ? strstr(sub, " report made ") : NULL;
  return made && strstr(made, " by railcal") != NULL;
}

/* dir/name, a file this report would replace, is railcal's: a page with its
 * heading, or a file of a plot whose script (dir/STEM.gp, changed or not) is in
 * dir; a name not in dir replaces nothing */
static bool rc_rep_replaces_ours(const char *dir, const char *name) {
  char path[PATH_MAX + 300];
  snprintf(path, sizeof path, "%s/%s", dir, name);
  struct stat sb;
  if (lstat(path, &sb) != 0) return true;
  if (!strcmp(name, "report.html")) return S_ISREG(sb.st_mode) && rc_rep_page_ours(path);
  const char *dot = strrchr(name, '.');
  if (!dot || !S_ISREG(sb.st_mode)) return false;
  if (!strcmp(dot, ".gp")) return true; /* a changed one has its stand-in: never staged */
  snprintf(path, sizeof path, "%s/%.*s.gp", dir, (int)(dot - name), name);
  return lstat(path, &sb) == 0 && S_ISREG(sb.st_mode);
}

/* the first (up to 3) of names[0 .. n) and the page that would replace a file
 * of dir railcal did not write: refused, naming them, before anything moves */
static rc_status rc_rep_replace_check(const char *dir, char (*names)[256], size_t n,
                                      rc_diag *diag) {
  char list[3 * 300] = "";
  int found = 0;
  size_t len = 0;
  for (size_t i = 0; i <= n && found < 3; i++) {
    const char *name = i < n ? names[i] : "report.html";
    if (rc_rep_replaces_ours(dir, name)) continue;
    int w = snprintf(list + len, sizeof list - len, "%s%s/%s", found ? ", " : "", dir, name);
    if (w > 0 && (size_t)w < sizeof list - len) len += (size_t)w;
    found++;
  }
  if (!found) return RC_OK;
  return rc_diag_fail(diag, RC_ERR_USAGE,
                      "the report directory %s holds %s, which railcal did not write (not a railcal report "
                      "page, or no railcal plot script beside it): a report never replaces "
                      "such files; expected a new or empty directory, or one holding an "
                      "earlier railcal report (nothing was written)",
                      dir, list);
}

/* move the stage's files into dir, the page last; the stand-ins go. The names
 * are read first: no entry is renamed away while the directory is read; one
 * that would replace a file railcal did not write stops it before any move */
static rc_status rc_rep_stage_commit(const char *stage, const char *dir, rc_diag *diag) {
  DIR *d = opendir(stage);
  if (!d) return rc_diag_fail(diag, RC_ERR_IO, "cannot read directory %s: %s", stage, strerror(errno));
  char (*names)[256] = NULL;
  size_t n = 0, cap = 0;
  rc_status st = RC_OK;
  for (struct dirent *e; st == RC_OK && (e = readdir(d)) != NULL;) {
    if (e->d_name[0] == '.' || !strcmp(e->d_name, "report.html")) continue;
    if (n == cap) {
      cap = cap ? 2 * cap : 64;
      void *more = realloc(names, cap * sizeof *names);
      if (!more) st = rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory moving the report into %s", dir);
      else names = more;
    }
    if (st == RC_OK) snprintf(names[n++], sizeof names[0], "%s", e->d_name);
  }
  closedir(d);
  if (st == RC_OK) st = rc_rep_replace_check(dir, names, n, diag);
  char from[PATH_MAX + 300], to[PATH_MAX + 300];
  for (size_t i = 0; st == RC_OK && i < n; i++) {
    snprintf(from, sizeof from, "%s/%s", stage, names[i]);
    if (rc_rep_stand_in(stage, names[i])) {
      unlink(from);
      continue;
    }
    snprintf(to, sizeof to, "%s/%s", dir, names[i]);
    if (rename(from, to) != 0)
      st = rc_diag_fail(diag, RC_ERR_WRITE, "cannot move %s to %s: %s", from, to, strerror(errno));
  }
  free(names);
  snprintf(from, sizeof from, "%s/report.html", stage);
  snprintf(to, sizeof to, "%s/report.html", dir);
  if (st == RC_OK && rename(from, to) != 0)
    st = rc_diag_fail(diag, RC_ERR_WRITE, "cannot move %s to %s: %s", from, to, strerror(errno));
  return st;
}

/* the page's sections in order; a failed plot of the rare section is returned */
static rc_status rc_rep_page(FILE *f, const rc_rep_ctx *c, const rc_rep_parts *p, const char *db,
                             const rc_report_opts *o) {
  rc_status st = RC_OK;
  const rc_rep_sweep *w = p->sweep ? p->w : NULL;
  char title[512];
  rc_rep_title(title, sizeof title, o, w, p->tune, db);
  rc_rep_page_head(f, title, db, w, p->sobol != NULL, p->tune != NULL, c->exe);
  if (w && w->n > 0) {
    fputs("<div class=\"cards\">\n", f);
    rc_rep_cards(f, w);
    fputs("</div>\n", f);
  }
  if (p->tune) {
    fputs("<div class=\"cards\">\n", f);
    rc_rep_tune_cards(f, p->tune);
    fputs("</div>\n", f);
  }
  if (w && w->n > 0) {
    rc_rep_html_sweep(f, c, w);
    if (p->sobol) rc_rep_sobol_html(f, c, p->sobol);
  } else if (w) {
    fputs("<p class=\"note\">The sweep has no committed samples yet.</p>\n", f);
  }
  if (p->tune) rc_rep_tune_html(f, c, p->tune);
  if (p->rare) st = rc_report_rare(f, c->dir, c->gnuplot, db, c->plots, c->diag);
  if (w && rc_report_is_cycle(p->store)) st = rc_report_cycle(f, c->dir, c->gnuplot, p->store, c->plots, c->diag);
  if (w) rc_rep_html_run(f, w);
  rc_rep_page_foot(f, w != NULL || p->tune != NULL);
  return st;
}

/* the page, written beside and renamed into place: a write that fails (a full
 * disk) exits 1 and leaves nothing as if complete */
static rc_status rc_rep_write_page(const rc_rep_ctx *c, const rc_rep_parts *p, const char *db,
                                   const rc_report_opts *o, rc_report_result *res) {
  char tmp[PATH_MAX + 32];
  snprintf(res->html, sizeof res->html, "%s/report.html", c->dir);
  snprintf(tmp, sizeof tmp, "%s/.report.html.tmp", c->dir);
  FILE *f = fopen(tmp, "w");
  if (!f) return rc_diag_fail(c->diag, RC_ERR_IO, "cannot write %s: %s", tmp, strerror(errno));
  rc_status st = rc_rep_page(f, c, p, db, o);
  if (st != RC_OK) {
    fclose(f);
    unlink(tmp);
    return st;
  }
  errno = 0;
  bool bad = fflush(f) != 0 || ferror(f) != 0;
  bad |= fclose(f) != 0;
  if (bad || rename(tmp, res->html) != 0) {
    st = rc_diag_fail(c->diag, RC_ERR_WRITE, "cannot write %s: %s", res->html,
                      errno ? strerror(errno) : "write error");
    unlink(tmp);
    return st;
  }
  return RC_OK;
}

/* what the report found, for the caller */
static void rc_rep_result(const rc_rep_parts *p, rc_report_result *res) {
  const rc_rep_sweep *w = p->w;
  res->has_sweep = p->sweep && w->n > 0;
  res->has_tune = p->tune != NULL;
  res->has_rare = p->rare;
  if (!w) return;
  res->summary_used = w->sum_ok && !w->sum_fresh;
  res->summary_fresh = w->sum_fresh;
  res->has_cycle = w->sum_cycle;
  snprintf(res->status, sizeof res->status, "%s", w->run.status ? w->run.status : "");
  res->planned = (long)(w->run.end - w->run.first);
  res->committed = w->n;
  res->prefix = w->prefix;
  /* the rates: of a saltelli design's base rows (w->rates) */
  const rc_rep_sweep *r = w->rates ? w->rates : w;
  res->rate_of = r->rate_of;
  res->n = r->n;
  res->failures = r->failures;
  res->failure_rate = r->frate;
  res->failure_lo = r->flo;
  res->failure_hi = r->fhi;
  res->blockouts = r->blockouts;
  res->blockout_rate = r->rate;
  res->blockout_lo = r->lo;
  res->blockout_hi = r->hi;
  res->unstalled = w->blockouts_unstalled;
  res->unstalled_of = w->blockouts;
  res->strata = w->strat ? w->strata : 0;
  res->neyman = w->strat && w->neyman && isfinite(w->s_rate[0]);
  for (int k = 0; k < 2; k++) {
    res->strat_rate[k] = w->s_rate[k];
    res->strat_lo[k] = w->s_lo[k];
    res->strat_hi[k] = w->s_hi[k];
  }
  if (w->z >= 0 && w->failures > 0) res->z_p = w->z_p;
  if (w->z >= 0 && w->failures > 0 && w->z_window) {
    const rc_rep_bins *b = &w->zt;
    res->z_lo = b->lo + w->zr_lo * b->w;
    res->z_hi = w->zr_hi + 1 == b->nb ? b->hi : b->lo + (w->zr_hi + 1) * b->w;
  }
}

rc_status rc_report_write(const char *db, const char *dir, const rc_report_opts *opts,
                          rc_report_result *res, rc_diag *diag) {
  rc_report_opts defaults = {0};
  const rc_report_opts *o = opts ? opts : &defaults;
  rc_rep_parts p = {0};
  char gnuplot[PATH_MAX];

  memset(res, 0, sizeof *res);
  res->blockout_rate = res->blockout_lo = res->blockout_hi = NAN;
  res->failure_rate = res->failure_lo = res->failure_hi = NAN;
  res->z_p = res->z_lo = res->z_hi = NAN;
  diag->msg[0] = '\0';

  /* the database, then gnuplot, then the directory */
  rc_status st = rc_rep_open(db, o, &p, diag);
  if (st == RC_OK && !rc_gnuplot_find(gnuplot, sizeof gnuplot))
    st = rc_diag_fail(diag, RC_ERR_INTERNAL, "%s", RC_GNUPLOT_MISSING);
  if (st == RC_OK) st = rc_rep_stop_check(o, dir, diag);
  /* a directory this report made goes again when the report does not come */
  struct stat sb;
  const bool made_dir = st == RC_OK && stat(dir, &sb) != 0;
  if (st == RC_OK) st = rc_mkdir_p(dir, diag);
  /* a page railcal did not write: refused at once, before the plots' work */
  if (st == RC_OK) st = rc_rep_replace_check(dir, NULL, 0, diag);
  char stage[PATH_MAX];
  stage[0] = '\0';
  if (st == RC_OK) st = rc_rep_stage_make(dir, stage, sizeof stage, diag);
  if (st == RC_OK) {
    /* every plot and the page into the stage, a stop checked between them */
    rc_rep_ctx c = {p.store, stage, gnuplot, &res->plots, diag, o->exe ? o->exe : "railcal"};
    rc_plot_run_begin();
    st = rc_rep_plots(&c, &p, o, dir);
    if (st == RC_OK) st = rc_rep_write_page(&c, &p, db, o, res);
    /* the last moment a stop leaves dir as it was; then the files move in */
    if (st == RC_OK) st = rc_rep_stop_check(o, dir, diag);
    if (st == RC_OK) st = rc_rep_stage_commit(stage, dir, diag);
    snprintf(res->html, sizeof res->html, "%s/report.html", dir);
    /* DIR holds this page's plots only: an earlier report's others go, a
     * script someone changed stays (each named on stderr) */
    if (st == RC_OK) rc_plot_dir_tidy(dir, "railcal report", stderr);
  }
  if (stage[0]) rc_rep_stage_remove(stage);
  if (st != RC_OK && made_dir) rmdir(dir);
  if (st == RC_OK) rc_rep_result(&p, res);
  rc_rep_sweep_free(p.w);
  rc_rep_tune_free(p.tune);
  rc_rep_sobol_free(p.sobol);
  rc_store_close(p.store);
  return st;
}

/* test_report.c - the preselection report (failure rate, block-outs among the
 * failure kinds) and the trace plots.
 *
 * Small sweeps are run through the batch library into temporary databases (from
 * mkdtemp; seeds fixed, no unseeded randomness): one with some block-outs, one
 * with none, one with only block-outs. For each report: every plot is a valid
 * non-empty PNG (signature + IHDR) and SVG with its data and script beside it,
 * the page references only files that exist (and nothing on a network), and the
 * block-out rate it prints equals the database's (BLOCKOUT rows / N, formatted
 * the same way). Also: a tuning-run database (tune_* tables made here with
 * sqlite3), a sweep without its summary table, the errors (missing file, not a
 * database, no gnuplot) and the read-only store queries. */
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <sqlite3.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "batch/rc_batch.h"
#include "batch/rc_summary.h"
#include "core/rc_sim.h"
#include "report/rc_report.h"
#include "results/rc_store.h"
#include "util/rc_fixture.h"
#include "util/rc_report_fixture.h"

#include "report_sweep.h"
#include "svg_layout.h"

/* the first worst command of the summary table (malloc'ed) */
static char *sql_worst_command(const char *db) {
  sqlite3 *h = NULL;
  sqlite3_stmt *q = NULL;
  char *cmd = NULL;
  assert_int_equal(sqlite3_open_v2(db, &h, SQLITE_OPEN_READONLY, NULL), SQLITE_OK);
  assert_int_equal(sqlite3_prepare_v2(h,
                                      "SELECT text FROM summary WHERE section = 'worst' AND "
                                      "name = '1' AND stat = 'command'",
                                      -1, &q, NULL),
                   SQLITE_OK);
  if (sqlite3_step(q) == SQLITE_ROW) cmd = strdup((const char *)sqlite3_column_text(q, 0));
  sqlite3_finalize(q);
  sqlite3_close(h);
  assert_non_null(cmd);
  return cmd;
}

/* every src= and href= of the page names a file in dir (or an anchor), none is a URL,
 * and the page has no scripts */
static void want_local_refs(const char *dir, const char *html) {
  static const char *const attrs[] = {"src=\"", "href=\""};
  int refs = 0;
  for (int a = 0; a < 2; a++) {
    for (const char *at = strstr(html, attrs[a]); at; at = strstr(at + 1, attrs[a])) {
      const char *v = at + strlen(attrs[a]);
      size_t n = strcspn(v, "\"");
      char ref[512];
      snprintf(ref, sizeof ref, "%.*s", (int)(n < 511 ? n : 511), v);
      if (ref[0] == '#') continue;
      /* an embedded PNG: its data URI */
      if (strncmp(ref, "data:image/png;base64,", 22) == 0) {
        refs++;
        continue;
      }
      if (strstr(ref, ":") || ref[0] == '/' || strstr(ref, "..")) {
        print_error("the page references \"%s\": not a file beside it\n", ref);
        fail();
      }
      char p[RC_P + 64];
      snprintf(p, sizeof p, "%s/%s", dir, ref);
      if (file_size(p) <= 0) {
        print_error("the page references \"%s\", which does not exist in %s\n", ref, dir);
        fail();
      }
      refs++;
    }
  }
  assert_true(refs > 0);
  assert_null(strstr(html, "<script"));
  assert_null(strstr(html, "http://"));
  assert_null(strstr(html, "https://"));
}

/* the page's block-out rate: the text and data-value of id="blockout-rate" */
static void page_rate(const char *html, char *text, size_t size, double *value) {
  const char *at = strstr(html, "id=\"blockout-rate\"");
  assert_non_null(at);
  const char *dv = strstr(at, "data-value=\"");
  assert_non_null(dv);
  *value = strtod(dv + 12, NULL);
  const char *gt = strchr(at, '>');
  assert_non_null(gt);
  size_t n = strcspn(gt + 1, "<");
  snprintf(text, size, "%.*s", (int)n, gt + 1);
}

/* the text as the page escapes it */
static void html_escaped(const char *s, char *out, size_t size) {
  size_t o = 0;
  for (; *s && o + 8 < size; s++) {
    const char *rep = *s == '&'    ? "&amp;"
                      : *s == '<'  ? "&lt;"
                      : *s == '>'  ? "&gt;"
                      : *s == '"'  ? "&quot;"
                      : *s == '\'' ? "&#39;"
                                   : NULL;
    if (rep) {
      memcpy(out + o, rep, strlen(rep));
      o += strlen(rep);
    } else {
      out[o++] = *s;
    }
  }
  out[o] = '\0';
}

/* write the report of db into dir and check what every report must hold */
static char *report_checked(const char *db, const char *dir, rc_report_result *res) {
  rc_diag diag = {{0}};
  rc_report_opts o = {.exe = "railcal"};
  rc_status st = rc_report_write(db, dir, &o, res, &diag);
  if (st != RC_OK) print_error("report %s: %s\n", db, diag.msg);
  assert_int_equal(st, RC_OK);
  char p[RC_P + 64];
  snprintf(p, sizeof p, "%s/report.html", dir);
  assert_string_equal(res->html, p);
  char *html = read_all(p);
  assert_non_null(html);
  assert_true(strncmp(html, "<!DOCTYPE html>", 15) == 0);
  assert_has(html, "</html>");
  assert_true(res->plots.n > 0);
  for (int i = 0; i < res->plots.n; i++) {
    want_plot(dir, res->plots.name[i]);
    /* every plot is shown on the page */
    char img[160];
    snprintf(img, sizeof img, "src=\"data:image/png;base64,iVBORw0KGgo");
    assert_has(html, img);
    snprintf(img, sizeof img, "data-file=\"%s.png\"", res->plots.name[i]);
    assert_has(html, img);
  }
  want_local_refs(dir, html);
  return html;
}

/* the page's block-out rate equals BLOCKOUT rows / N of the database */
static void want_db_rate(const char *db, const char *html, const rc_report_result *res) {
  long n = sql_long(db, "SELECT count(*) FROM samples");
  long k = sql_long(db, "SELECT count(*) FROM samples WHERE outcome = 'BLOCKOUT'");
  char want[64], got[64], nn[64];
  double value;
  rc_report_format_rate((double)k / (double)n, want, sizeof want);
  page_rate(html, got, sizeof got, &value);
  assert_string_equal(got, want);
  assert_true(value == (double)k / (double)n);
  assert_int_equal(res->n, n);
  assert_int_equal(res->blockouts, k);
  snprintf(nn, sizeof nn, "%ld of %ld simulated samples block out", k, n);
  assert_has(html, nn);
}

/* 95 % Wilson score interval of k of n, by hand: z = Phi^-1(0.975) = 1.95996...,
 * centre (p + z^2/2n)/(1 + z^2/n), half-width z sqrt(p(1-p)/n + z^2/4n^2)/(1 + z^2/n).
 * (z = 1.645, a 90 % interval, narrows the band by 16 %.) */
static void wilson95(long k, long n, double *lo, double *hi) {
  const double z = 1.959963984540054, nn = (double)n, p = (double)k / nn;
  double den = 1.0 + z * z / nn, c = (p + z * z / (2.0 * nn)) / den;
  double h = z * sqrt(p * (1.0 - p) / nn + z * z / (4.0 * nn * nn)) / den;
  *lo = k == 0 ? 0.0 : c - h;
  *hi = k == n ? 1.0 : c + h;
}

/* ---- tests ---- */

/* a sweep with some block-outs: every plot, the rate, the worst command, the numbers */
static void test_report_sweep(void **state) {
  fixture *f = *state;
  char db[RC_P], dir[RC_P];
  sweep(f, "mixed.db", rc_weak_index, 3, 240);
  fpath(f, "mixed.db", db);
  fpath(f, "mixed_report", dir);
  long k = sql_long(db, "SELECT count(*) FROM samples WHERE outcome = 'BLOCKOUT'");
  assert_true(k > 0 && k < 240);

  rc_report_result res;
  char *html = report_checked(db, dir, &res);
  assert_true(res.has_sweep);
  assert_false(res.has_tune);
  assert_true(res.summary_used);
  static const char *const want[] = {"blockout_vs_z", "t_engage_hist", "phase_times",
                                     "t_engage_vs_input", "blockout_by_input"};
  for (size_t i = 0; i < sizeof want / sizeof want[0]; i++) assert_true(made(&res.plots, want[i]));
  want_db_rate(db, html, &res);
  /* the page's interval is the 95 % Wilson interval of k of 240 */
  double w_lo, w_hi;
  wilson95(k, 240, &w_lo, &w_hi);
  assert_close(res.blockout_lo, w_lo, 1e-12);
  assert_close(res.blockout_hi, w_hi, 1e-12);
  assert_close(res.blockout_rate, k / 240.0, 1e-15);

  /* the worst sample's reproduction command, in <code> */
  char *cmd = sql_worst_command(db), esc[4096], code[4200];
  html_escaped(cmd, esc, sizeof esc);
  snprintf(code, sizeof code, "<code>%s</code>", esc);
  assert_has(html, code);
  free(cmd);
  /* titled for what it leads with, the failure rate of every kind: not a
   * block-out report */
  assert_has(html, "<title>Preselection report: downshift_3_2_sweep.yaml</title>");
  assert_null(strstr(html, "Block-out report"));
  /* provenance, outcomes and units */
  assert_has(html, "downshift_3_2_sweep.yaml");
  assert_has(html, "controller.index.Kp=0");
  assert_has(html, "BLOCKOUT");
  assert_has(html, "ms</div>");
  assert_has(html, "mm/s");
  assert_has(html, "<td class=\"n\">240</td>");

  /* the block-out bins over z hold every sample, and the block-outs */
  char p[RC_P + 64];
  snprintf(p, sizeof p, "%s/blockout_vs_z.dat", dir);
  char *dat = read_all(p);
  long n_sum = 0, k_sum = 0;
  for (char *line = strtok(dat, "\n"); line; line = strtok(NULL, "\n")) {
    if (line[0] == '#') continue;
    double x, rate, lo, hi;
    long n, bo;
    assert_int_equal(sscanf(line, "%lf %ld %lf %lf %lf %ld", &x, &n, &rate, &lo, &hi, &bo), 6);
    assert_true(lo <= rate && rate <= hi);
    assert_true(x >= -5.0 && x <= 5.0);
    /* each bin's band is its own 95 % Wilson interval (printed in %) */
    if (n > 0) {
      double b_lo, b_hi;
      wilson95(bo, n, &b_lo, &b_hi);
      assert_close(lo, 100.0 * b_lo, 1e-4);
      assert_close(hi, 100.0 * b_hi, 1e-4);
    }
    n_sum += n;
    k_sum += bo;
  }
  free(dat);
  assert_int_equal(n_sum, 240);
  assert_int_equal(k_sum, k);

  /* the script remakes its images when run alone in the directory */
  snprintf(p, sizeof p, "%s/phase_times.png", dir);
  assert_int_equal(unlink(p), 0);
  pid_t pid = fork();
  assert_true(pid >= 0);
  if (pid == 0) {
    if (chdir(dir) != 0) _exit(126);
    execlp("gnuplot", "gnuplot", "phase_times.gp", (char *)NULL);
    _exit(127);
  }
  int ws = 0;
  assert_int_equal(waitpid(pid, &ws, 0), pid);
  assert_true(WIFEXITED(ws) && WEXITSTATUS(ws) == 0);
  want_png(p);

  /* the keys below the plots with room under the x label (they printed into it),
   * no text over another in any plot */
  static const char *const z_key[] = {"95 % interval", "BLOCKOUT"};
  static const char *const scatter_key[] = {"engaged sample", "mean per bin"};
  static const char *const phase_key[] = {"P1 pre-sync", "P4 indexing"};
  snprintf(p, sizeof p, "%s/blockout_vs_z.svg", dir);
  want_key_outside(p, z_key, 1);
  snprintf(p, sizeof p, "%s/t_engage_vs_input.svg", dir);
  want_key_outside(p, scatter_key, 2);
  snprintf(p, sizeof p, "%s/phase_times.svg", dir);
  want_key_outside(p, phase_key, 2);
  for (int i = 0; i < res.plots.n; i++) {
    snprintf(p, sizeof p, "%s/%s.svg", dir, res.plots.name[i]);
    want_no_text_overlap(p);
  }

  /* a second report into the same directory replaces the first */
  free(html);
  html = report_checked(db, dir, &res);
  free(html);
}

/* a sweep without block-outs: rate 0, the band is an upper bound, no non-engaged bar */
static void test_report_no_blockouts(void **state) {
  fixture *f = *state;
  char db[RC_P], dir[RC_P], p[RC_P + 64];
  sweep(f, "none.db", NULL, 0, 150);
  fpath(f, "none.db", db);
  fpath(f, "none_report", dir);
  assert_int_equal(sql_long(db, "SELECT count(*) FROM samples WHERE outcome = 'BLOCKOUT'"), 0);
  rc_report_result res;
  char *html = report_checked(db, dir, &res);
  want_db_rate(db, html, &res);
  assert_true(made(&res.plots, "blockout_vs_z"));
  assert_true(made(&res.plots, "t_engage_hist"));
  assert_true(made(&res.plots, "t_engage_vs_input"));
  assert_has(html, ">0 %<");
  assert_true(res.blockout_hi > 0.0 && res.blockout_hi < 0.05);
  /* the shipped ring cannot block (T_c/T_I ~ 0.62 in every sample), blocking is
   * assumed (enforce_blocking: true by default): the page says so, once */
  assert_has(html, "<p class=\"note\">warning: blocking_safety T_c/T_I &lt; 1 in all 150 samples");
  assert_null(strstr(strstr(html, "warning: blocking_safety") + 1, "warning: blocking_safety"));
  snprintf(p, sizeof p, "%s/t_engage_hist.dat", dir);
  char *dat = read_all(p);
  assert_null(strstr(dat, "not engaged"));
  free(dat);
  free(html);
}

/* blocking not assumed (enforce_blocking: false): the samples whose ring cannot
 * block end EARLY_UNBLOCK, and the page has no blocking warning */
static void test_report_blocking_not_assumed(void **state) {
  fixture *f = *state;
  char db[RC_P], dir[RC_P];
  static const char *const sets[] = {"synchronizer.enforce_blocking=false"};
  sweep(f, "free.db", sets, 1, 30);
  fpath(f, "free.db", db);
  fpath(f, "free_report", dir);
  assert_int_equal(sql_long(db, "SELECT count(*) FROM samples WHERE outcome = 'EARLY_UNBLOCK'"), 30);
  rc_report_result res;
  char *html = report_checked(db, dir, &res);
  assert_null(strstr(html, "warning: blocking_safety"));
  free(html);
}

/* a sweep of only block-outs: rate 100 %, no t_engage to correlate */
static void test_report_only_blockouts(void **state) {
  fixture *f = *state;
  char db[RC_P], dir[RC_P];
  const char *sets[] = {rc_weak_index[0], rc_weak_index[1], rc_weak_index[2],
                        "spread.scenario.z=uniform(2.5, 4.5)"};
  sweep(f, "only.db", sets, 4, 100);
  fpath(f, "only.db", db);
  fpath(f, "only_report", dir);
  assert_int_equal(sql_long(db, "SELECT count(*) FROM samples WHERE outcome = 'BLOCKOUT'"), 100);
  rc_report_result res;
  char *html = report_checked(db, dir, &res);
  want_db_rate(db, html, &res);
  assert_has(html, ">100 %<");
  assert_true(made(&res.plots, "blockout_vs_z"));
  assert_true(made(&res.plots, "t_engage_hist"));
  assert_true(made(&res.plots, "phase_times"));
  assert_false(made(&res.plots, "t_engage_vs_input"));
  free(html);
}

/* one number of a query on db */
static double sql_double(const char *db, const char *sql) {
  sqlite3 *h = NULL;
  sqlite3_stmt *q = NULL;
  assert_int_equal(sqlite3_open_v2(db, &h, SQLITE_OPEN_READONLY, NULL), SQLITE_OK);
  assert_int_equal(sqlite3_prepare_v2(h, sql, -1, &q, NULL), SQLITE_OK);
  assert_int_equal(sqlite3_step(q), SQLITE_ROW);
  double v = sqlite3_column_double(q, 0);
  sqlite3_finalize(q);
  sqlite3_close(h);
  return v;
}

/* whether the scatter's samples (index 0 of its data) hold the point t [ms]
 * (written %.7g); their count into *n */
static bool scatter_has(const char *dir, double t_ms, long *n) {
  char p[RC_P + 64], want[64], line[256];
  snprintf(p, sizeof p, "%s/t_engage_vs_input.dat", dir);
  snprintf(want, sizeof want, "%.7g", t_ms);
  FILE *d = fopen(p, "r");
  assert_non_null(d);
  bool has = false;
  *n = 0;
  while (fgets(line, sizeof line, d)) {
    if (line[0] == '\n') break; /* the end of index 0 */
    double x;
    char ts[64];
    if (line[0] == '#' || sscanf(line, "%lf %63s", &x, ts) != 2) continue;
    (*n)++;
    if (strcmp(ts, want) == 0) has = true;
  }
  fclose(d);
  return has;
}

/* a thinned scatter plot keeps the lowest and the highest t_engage even when
 * neither is on the one-in-k grid (the quick start's 789.8 ms was left out) */
static void test_report_scatter_extremes(void **state) {
  fixture *f = *state;
  char db[RC_P], dir[RC_P];
  sweep(f, "thin.db", NULL, 0, 300);
  fpath(f, "thin.db", db);
  fpath(f, "thin_report", dir);
  long e = sql_long(db, "SELECT count(t_engage) FROM samples");
  assert_true(e > 200);
  double t_max = sql_double(db, "SELECT max(t_engage) FROM samples");
  double t_min = sql_double(db, "SELECT min(t_engage) FROM samples");
  /* their places in the streaming pass (by idx, among the samples with t_engage) */
  long r_max = sql_long(db, "SELECT count(*) FROM samples WHERE t_engage IS NOT NULL AND idx < "
                            "(SELECT idx FROM samples ORDER BY t_engage DESC LIMIT 1)");
  long r_min = sql_long(db, "SELECT count(*) FROM samples WHERE t_engage IS NOT NULL AND idx < "
                            "(SELECT idx FROM samples WHERE t_engage IS NOT NULL "
                            "ORDER BY t_engage LIMIT 1)");
  /* a stride k (one in k drawn: k = ceil(e / max_points)) that draws neither */
  long k = 0;
  for (long s = 3; s < 12 && !k; s++)
    if (r_max % s != 0 && r_min % s != 0) k = s;
  assert_true(k > 0);
  rc_report_opts o = {.exe = "railcal", .max_points = e / k};
  while ((e + o.max_points - 1) / o.max_points != k) o.max_points++;
  rc_report_result res;
  rc_diag diag = {{0}};
  assert_int_equal(rc_report_write(db, dir, &o, &res, &diag), RC_OK);
  long n = 0;
  assert_true(scatter_has(dir, t_max * 1e3, &n));
  assert_true(scatter_has(dir, t_min * 1e3, &n));
  /* one in k, plus at most each bin's two extremes */
  assert_true(n >= (e + k - 1) / k && n <= (e + k - 1) / k + 2 * 64); /* RC_REP_MAX_BINS */
  char p[RC_P + 64];
  snprintf(p, sizeof p, "%s/t_engage_vs_input.gp", dir);
  char *gp = read_all(p);
  char one[64];
  snprintf(one, sizeof one, "one in %ld shown and each bin's min and max", k);
  assert_has(gp, one);
  free(gp);
}

/* the y range of the by-input plot, recomputed from its data file: 1.25 x the
 * highest rate over the bins of at least 30 samples and the highest 95 % upper end
 * over those that also hold 2 % of their input's samples (a thin tail bin's one
 * failure or wide band must not flatten the others), or the highest rate when
 * every bin is thin, times 1.08; every rate of a bin of 30 samples is inside it */
static int want_input_yrange(const char *dir) {
  char path[RC_P + 40], line[1024];
  snprintf(path, sizeof path, "%s/blockout_by_input.dat", dir);
  FILE *d = fopen(path, "r");
  assert_non_null(d);
  enum { MAXB = 4096 };
  static double bn[MAXB], br[MAXB], bh[MAXB];
  static int bblock[MAXB];
  double total[64] = {0}, thick = 0, thin = 0, rate_max = 0;
  int nb = 0, block = 0, n_thin = 0, blank = 0;
  while (fgets(line, sizeof line, d)) {
    double x, n, r, lo, hi;
    if (line[0] == '\n') {
      if (++blank == 2) block++;
      continue;
    }
    blank = 0;
    if (line[0] == '#' || sscanf(line, "%lf %lf %lf %lf %lf", &x, &n, &r, &lo, &hi) != 5) continue;
    assert_true(nb < MAXB && block < 64);
    bn[nb] = n, br[nb] = r, bh[nb] = hi, bblock[nb++] = block;
    total[block] += n;
  }
  fclose(d);
  assert_true(block >= 2);
  for (int k = 0; k < nb; k++) {
    if (bn[k] >= 30 && 1.25 * br[k] > thick) thick = 1.25 * br[k];
    if (bn[k] >= 30 && bn[k] >= 0.02 * total[bblock[k]] && bh[k] > thick) thick = bh[k];
    if (bn[k] >= 30 && br[k] > rate_max) rate_max = br[k];
    if (bn[k] < 30) n_thin++;
    if (bn[k] < 30 && br[k] > thin) thin = br[k];
  }
  assert_true(n_thin > 0); /* the normal spreads' tails: the case the rule is for */
  double want = 1.08 * (thick > 0 ? thick : thin), got = -1;
  snprintf(path, sizeof path, "%s/blockout_by_input.gp", dir);
  FILE *g = fopen(path, "r");
  assert_non_null(g);
  while (fgets(line, sizeof line, g))
    if (sscanf(line, " set yrange [0:%lf]", &got) == 1) break;
  fclose(g);
  if (!(fabs(got - want) <= 1e-4 * want))
    fail_msg("by-input y range %.6g, expected %.6g (thick bins' max %.6g, thin %.6g)", got, want,
             thick, thin);
  assert_true(rate_max < got);
  /* the bands the rule clips: bins of 30 samples or more but under 2 % */
  int clipped = 0;
  for (int k = 0; k < nb; k++)
    clipped += bn[k] >= 30 && bn[k] < 0.02 * total[bblock[k]] && bh[k] > got;
  return clipped;
}

/* 3000 samples of the shipped sweep: the normal spreads' tail bins hold 30 samples or more, but under
 * 2 % of them; their wide bands are clipped, the rates of the others set the range */
static void test_report_input_yrange(void **state) {
  fixture *f = *state;
  char db[RC_P], dir[RC_P];
  sweep(f, "yr.db", NULL, 0, 3000); /* the shipped sweep: few failures */
  fpath(f, "yr.db", db);
  fpath(f, "yr_report", dir);
  rc_report_result res;
  char *html = report_checked(db, dir, &res);
  assert_true(want_input_yrange(dir) > 0);
  /* a dimensionless input's bin range carries no lone "-" as its unit */
  assert_null(strstr(html, ") - to "));
  assert_null(strstr(html, ") - (chi"));
  assert_null(strstr(html, "] - to "));
  assert_null(strstr(html, "] - (chi"));
  free(html);
}

/* a sweep of one input besides z: the plots' titles fit their canvas (the one
 * panel of blockout_by_input is 840 px wide, narrower than its one-line title) */
static void test_report_one_input_titles(void **state) {
  fixture *f = *state;
  static const char *const one[] = {
      "spread.clutch_drag.h_cd=none",      "spread.gearbox.J_red.even=none",
      "spread.gearbox.J_gear.2=none",      "spread.synchronizer.k_spring=none",
      "spread.synchronizer.mu_solid=none", "spread.scenario.w_cc=none",
      "spread.scenario.w_oc=none",         "spread.clutch_drag.mu_cd=±60%"};
  char db[RC_P], dir[RC_P];
  sweep(f, "one.db", one, 8, 600);
  fpath(f, "one.db", db);
  fpath(f, "one_report", dir);
  rc_report_result res;
  char *html = report_checked(db, dir, &res);
  /* t_p1 depends on no input of this sweep: its sd is 0 on the page, not the
   * rounding noise of the summary's sum of squares; the mean with 4 digits */
  double t1 = sql_double(db, "SELECT avg(t_p1) FROM samples") * 1e3;
  assert_true(sql_double(db, "SELECT max(t_p1) - min(t_p1) FROM samples") < 1e-12);
  char want[160], e[32];
  snprintf(e, sizeof e, "%.3e", t1);
  int x = atoi(strchr(e, 'e') + 1);
  snprintf(want, sizeof want, "<code class=\"k\">t_p1</code></td><td>ms</td><td class=\"n\">600</td>"
           "<td class=\"n\">%.*f</td><td class=\"n\">0</td>", x >= 3 ? 0 : 3 - x, t1);
  assert_has(html, want);
  free(html);
  static const char *const plots[] = {"blockout_vs_z", "t_engage_hist", "phase_times",
                                      "t_engage_vs_input", "blockout_by_input"};
  for (size_t k = 0; k < sizeof plots / sizeof plots[0]; k++) {
    char svg[RC_P + 32];
    snprintf(svg, sizeof svg, "%s/%s.svg", dir, plots[k]);
    want_texts_inside(svg);
    want_no_text_overlap(svg);
  }
}

/* the phase times' statistics are over every sample, a phase not reached
 * counting 0 ms: the table says so and, from the rows, how many had time in it
 * and their mean (SYNC_FAIL samples never reach P3) */
static void test_report_phase_note(void **state) {
  fixture *f = *state;
  static const char *const sets[] = {"spread.clutch_drag.mu_cd=±60%"};
  char db[RC_P], dir[RC_P];
  sweep(f, "ph.db", sets, 1, 600);
  fpath(f, "ph.db", db);
  fpath(f, "ph_report", dir);
  long n = sql_long(db, "SELECT count(*) FROM samples");
  long k = sql_long(db, "SELECT count(*) FROM samples WHERE t_p3 > 0");
  assert_true(k > 0 && k < n);
  double mean = sql_double(db, "SELECT avg(t_p3) FROM samples WHERE t_p3 > 0");
  rc_report_result res;
  char *html = report_checked(db, dir, &res);
  char want[512], m[32];
  snprintf(m, sizeof m, "%.4g", mean * 1e3);
  snprintf(want, sizeof want,
           "ring unblocking <span class=\"note\">Over all %ld samples, one with no time in this "
           "phase counting 0 ms. %ld of them had time in it, their mean %s ms; the mean and "
           "quantiles here mix in the other %ld zeros.</span>",
           n, k, m, n - k);
  assert_has(html, want);
  /* every sample ran P1; none OVERRIDE */
  assert_has(html, "x_ring <span class=\"note\">Over all ");
  assert_has(html, "counting 0 ms. Every one had time in it.</span>");
  assert_has(html, "counting 0 ms. None had time in it.</span>");
  free(html);
}

/* the p95 [ms] the "How long: t_engage" card prints after mark */
static double card_p95(const char *html, const char *mark) {
  const char *card = strstr(html, "How long: t_engage");
  assert_non_null(card);
  const char *at = strstr(card, mark);
  const char *end = strstr(card, "</div></div>");
  assert_true(at && end && at < end);
  return strtod(at + strlen(mark), NULL);
}

/* a stale summary: the report computes from the samples and says so */
/* a --keep failures sweep: the report's counts, rates and intervals are those of
 * the --keep all sweep of the same study, its plots are made, and it says what is
 * approximate or empty */
static void test_report_keep_failures(void **state) {
  fixture *f = *state;
  char db_a[RC_P], db_f[RC_P], dir_a[RC_P], dir_f[RC_P];
  sweep(f, "ka.db", rc_weak_index, 3, 240);
  rc_t_keep = RC_KEEP_FAILURES;
  sweep(f, "kf.db", rc_weak_index, 3, 240);
  rc_t_keep = RC_KEEP_ALL;
  fpath(f, "ka.db", db_a);
  fpath(f, "kf.db", db_f);
  fpath(f, "ka_report", dir_a);
  fpath(f, "kf_report", dir_f);
  /* only the failures are rows */
  long k = sql_long(db_a, "SELECT count(*) FROM samples WHERE outcome NOT IN ('ENGAGED', 'NEUTRAL')");
  assert_true(k > 0 && k < 240);
  assert_int_equal(sql_long(db_f, "SELECT count(*) FROM samples"), k);
  rc_report_result ra, rf;
  char *ha = report_checked(db_a, dir_a, &ra);
  char *hf = report_checked(db_f, dir_f, &rf);
  assert_true(rf.has_sweep && rf.summary_used);
  assert_int_equal(rf.n, 240);
  assert_int_equal(rf.n, ra.n);
  assert_int_equal(rf.failures, ra.failures);
  assert_int_equal(rf.blockouts, ra.blockouts);
  assert_true(rf.failure_rate == ra.failure_rate && rf.failure_lo == ra.failure_lo &&
              rf.failure_hi == ra.failure_hi);
  assert_true(rf.blockout_rate == ra.blockout_rate && rf.blockout_lo == ra.blockout_lo &&
              rf.blockout_hi == ra.blockout_hi);
  static const char *const want[] = {"blockout_vs_z", "t_engage_hist", "blockout_by_input"};
  for (size_t i = 0; i < sizeof want / sizeof want[0]; i++) assert_true(made(&rf.plots, want[i]));
  assert_non_null(strstr(hf, "--keep failures"));
  assert_null(strstr(ha, "--keep failures"));
  /* the t_engage card's p95: exact with every row, the tally's approximate one
   * marked as the terminal marks it (review11 B12), within the tally's error */
  double p95_a = card_p95(ha, "; p95 "), p95_f = card_p95(hf, "; \xe2\x89\x88p95 ");
  assert_null(strstr(ha, "\xe2\x89\x88p95"));
  assert_non_null(strstr(hf, "(approximate: from the --keep failures tally, within 0.39 %)"));
  assert_true(fabs(p95_f - p95_a) <= (RC_TALLY_REL_ERR + 5e-4) * p95_a);
  /* the statistics table's quantile columns too */
  assert_non_null(strstr(hf, "<th>\xe2\x89\x88p50</th><th>\xe2\x89\x88p90</th>"));
  assert_non_null(strstr(ha, "<th>p50</th><th>p90</th>"));
  (void)want_input_yrange(dir_a);
  /* the z plot's data: the tally's 10 bins, their samples add up to all 240 */
  char datp[RC_P + 32];
  snprintf(datp, sizeof datp, "%s/blockout_vs_z.dat", dir_f);
  FILE *d = fopen(datp, "r");
  assert_non_null(d);
  char line[512];
  long total = 0, rows = 0;
  while (fgets(line, sizeof line, d)) {
    if (line[0] == '#' || line[0] == '\n') continue;
    double x, nn;
    if (sscanf(line, "%lf %lf", &x, &nn) == 2) {
      total += (long)nn;
      rows++;
    }
  }
  fclose(d);
  assert_int_equal(rows, 10);
  assert_int_equal(total, 240);
  free(ha);
  free(hf);
}

/* the "Where in z" card of a page (malloc'd), from its title to the end of the card */
static char *z_card(const char *html) {
  const char *at = strstr(html, "Where in z");
  assert_non_null(at);
  const char *end = strstr(at, "</div></div>");
  assert_non_null(end);
  char *card = strndup(at, (size_t)(end - at));
  assert_non_null(card);
  return card;
}

/* "Where in z" (issue 18 item 1): one computation from the rows (--keep all)
 * and from the tally (--keep failures) of the same study, so both pages give
 * the same card; a window only when the chi-square test over the z bins
 * rejects one failure rate (p < 0.01), and the test with its p beside it */
static void test_report_where_in_z(void **state) {
  fixture *f = *state;
  char db_a[RC_P], db_f[RC_P], dir_a[RC_P], dir_f[RC_P];
  /* the weak indexing controller blocks out at most z above about 1 mm */
  sweep(f, "za.db", rc_weak_index, 3, 240);
  rc_t_keep = RC_KEEP_FAILURES;
  sweep(f, "zf.db", rc_weak_index, 3, 240);
  rc_t_keep = RC_KEEP_ALL;
  rc_report_result ra, rf;
  char *ha = report_checked(fpath(f, "za.db", db_a), fpath(f, "za_report", dir_a), &ra);
  char *hf = report_checked(fpath(f, "zf.db", db_f), fpath(f, "zf_report", dir_f), &rf);
  assert_true(ra.z_p < 0.01);
  assert_true(ra.z_p == rf.z_p && ra.z_lo == rf.z_lo && ra.z_hi == rf.z_hi);
  /* the window is where z blocks out: above about 1 mm, up to the end of the pitch (5 mm) */
  assert_true(ra.z_lo > 0.5 && ra.z_lo <= 1.5);
  assert_true(fabs(ra.z_hi - 5.0) < 1e-9);
  char *ca = z_card(ha), *cf = z_card(hf);
  assert_string_equal(ca, cf);
  assert_has(ca, "chi-square test of one failure rate over 10 z bins: p ");
  assert_has(ca, "z matters");
  free(ca);
  free(cf);
  free(ha);
  free(hf);

  /* too little sync current: the failures follow the clutch-oil viscosity, not z */
  static const char *const weak_sync[] = {"controller.sync.I_sync=0.75",
                                          "controller.sync.I_sync0=0.75"};
  sweep(f, "zs.db", weak_sync, 2, 240);
  rc_t_keep = RC_KEEP_FAILURES;
  sweep(f, "zsf.db", weak_sync, 2, 240);
  rc_t_keep = RC_KEEP_ALL;
  char *hs = report_checked(fpath(f, "zs.db", db_a), fpath(f, "zs_report", dir_a), &ra);
  char *hsf = report_checked(fpath(f, "zsf.db", db_f), fpath(f, "zsf_report", dir_f), &rf);
  assert_true(ra.failures > 10 && ra.failures < 200);
  assert_true(ra.z_p >= 0.01 && ra.z_p == rf.z_p);
  assert_true(isnan(ra.z_lo) && isnan(rf.z_lo));
  ca = z_card(hs);
  cf = z_card(hsf);
  assert_string_equal(ca, cf);
  assert_has(ca, "not in z");
  assert_has(ca, "not below 0.01");
  /* and the spread that does move it is named */
  assert_has(hs, "Which spread moves it most</div><div class=\"v\">clutch_drag.mu_cd");
  free(ca);
  free(cf);
  free(hs);
  free(hsf);
}

static void test_report_without_summary(void **state) {
  fixture *f = *state;
  char db[RC_P], dir[RC_P];
  sweep(f, "stale.db", rc_weak_index, 3, 120);
  fpath(f, "stale.db", db);
  fpath(f, "stale_report", dir);
  char *cmd = sql_worst_command(db);
  sql_exec(db, "DELETE FROM summary");
  rc_report_result res;
  char *html = report_checked(db, dir, &res);
  assert_false(res.summary_used);
  want_db_rate(db, html, &res);
  assert_has(html, "does not match the committed samples");
  /* the worst sample's command is rebuilt from the run row and the sample */
  char esc[4096];
  html_escaped(cmd, esc, sizeof esc);
  assert_has(html, esc);
  free(cmd);
  free(html);
}

/* the tune_* tables of a tuning run, as railcal tune --db writes them */
static void make_tune_tables(const char *db) {
  sql_exec(db,
           "CREATE TABLE tune_run(id INTEGER PRIMARY KEY, param_file TEXT, algorithm TEXT, "
           "seed TEXT, samples INTEGER, objective_kind TEXT, started TEXT, finished TEXT, status "
           "TEXT);"
           "CREATE TABLE tune_gains(key TEXT, unit TEXT, lower REAL, upper REAL, start REAL, "
           "tuned REAL);"
           "CREATE TABLE tune_history(eval INTEGER PRIMARY KEY, stage TEXT, objective REAL, "
           "mean_t_engage REAL, p95_t_engage REAL, blockout_rate REAL, \"controller.index.Kp\" "
           "REAL, \"controller.override.I_override\" REAL);"
           "CREATE TABLE tune_validation(sample_set TEXT, gains TEXT, n INTEGER, objective REAL, "
           "mean_t_engage REAL, p95_t_engage REAL, blockout_rate REAL, blockout_lo REAL, "
           "blockout_hi REAL);"
           "INSERT INTO tune_run VALUES(1, 'params/scenarios/downshift_3_2_sweep.yaml', "
           "'GN_DIRECT_L', '7', 200, 'mean_t_engage', '2026-01-01T10:00:00Z', "
           "'2026-01-01T10:05:00Z', 'done');"
           "INSERT INTO tune_gains VALUES('controller.index.Kp', 'A/m', 0, 40, 10, 23.5),"
           "('controller.override.I_override', 'A', 0.1, 1.0, 0.3, 0.8125);"
           "INSERT INTO tune_validation VALUES"
           "('in_sample', 'before', 200, 0.3, 0.25, 0.36, 0.2, 0.15, 0.26),"
           "('in_sample', 'after', 200, 0.21, 0.2, 0.25, 0.01, 0.003, 0.036),"
           "('validation', 'before', 1000, 0.31, 0.251, 0.37, 0.21, 0.186, 0.236),"
           "('validation', 'after', 1000, 0.215, 0.202, 0.26, 0.012, 0.007, 0.021);");
  /* 30 evaluations, a function of the index */
  char sql[512];
  for (int e = 0; e < 30; e++) {
    snprintf(sql, sizeof sql,
             "INSERT INTO tune_history VALUES(%d, '%s', %.6f, %.6f, %.6f, %.6f, %.4f, %.4f)", e,
             e < 20 ? "global" : "local", 0.3 - 0.003 * e + 0.01 * (e % 3), 0.25 - 0.002 * e,
             0.36 - 0.003 * e, 0.2 / (1 + e), 10 + 0.45 * e, 0.3 + 0.017 * e);
    sql_exec(db, sql);
  }
}

/* a database of a tuning run only (a plain SQLite file): its section and plots */
static void test_report_tune_only(void **state) {
  fixture *f = *state;
  char db[RC_P], dir[RC_P];
  fpath(f, "tune.db", db);
  fpath(f, "tune_report", dir);
  make_tune_tables(db);
  rc_report_result res;
  char *html = report_checked(db, dir, &res);
  assert_true(res.has_tune);
  assert_false(res.has_sweep);
  assert_true(made(&res.plots, "tune_convergence"));
  assert_true(made(&res.plots, "tune_before_after"));
  assert_true(made(&res.plots, "tune_gains"));
  assert_has(html, "id=\"tuning\"");
  assert_has(html, "GN_DIRECT_L");
  assert_has(html, "controller.override.I_override");
  assert_has(html, "23.5");
  /* the validated block-out rates, before -> after */
  char b[64], a[64], want[160];
  rc_report_format_rate(0.21, b, sizeof b);
  rc_report_format_rate(0.012, a, sizeof a);
  snprintf(want, sizeof want, "%s → %s", b, a);
  assert_has(html, want);
  assert_has(html, "--set controller.index.Kp=23.5");
  /* the convergence data hold every evaluation and the best so far never rises */
  char p[RC_P + 64];
  snprintf(p, sizeof p, "%s/tune_convergence.dat", dir);
  char *dat = read_all(p);
  int rows = 0;
  double prev = 1e300;
  for (char *line = strtok(dat, "\n"); line; line = strtok(NULL, "\n")) {
    if (line[0] == '#') {
      if (rows) break; /* the next block */
      continue;
    }
    double e, obj, best;
    assert_int_equal(sscanf(line, "%lf %lf %lf", &e, &obj, &best), 3);
    assert_true(best <= prev && best <= obj + 1e-9);
    prev = best;
    rows++;
  }
  free(dat);
  assert_int_equal(rows, 30);
  free(html);
}

/* a sweep and a tuning run in one database: both parts */
static void test_report_sweep_and_tune(void **state) {
  fixture *f = *state;
  char db[RC_P], dir[RC_P];
  sweep(f, "both.db", rc_weak_index, 3, 100);
  fpath(f, "both.db", db);
  fpath(f, "both_report", dir);
  make_tune_tables(db);
  rc_report_result res;
  char *html = report_checked(db, dir, &res);
  assert_true(res.has_tune);
  assert_true(res.has_sweep);
  assert_true(made(&res.plots, "blockout_vs_z"));
  assert_true(made(&res.plots, "tune_convergence"));
  want_db_rate(db, html, &res);
  free(html);
}

/* missing, foreign and empty databases; no gnuplot */
static void test_report_errors(void **state) {
  fixture *f = *state;
  char db[RC_P], dir[RC_P];
  rc_report_result res;
  rc_diag diag = {{0}};
  fpath(f, "err_report", dir);

  fpath(f, "missing.db", db);
  assert_int_equal(rc_report_write(db, dir, NULL, &res, &diag), RC_ERR_IO);
  assert_has(diag.msg, "missing.db");

  fpath(f, "text.db", db);
  FILE *t = fopen(db, "w");
  assert_non_null(t);
  fputs("this is not a database, it is a text file long enough to have a header\n", t);
  fclose(t);
  assert_int_equal(rc_report_write(db, dir, NULL, &res, &diag), RC_ERR_IO);
  assert_has(diag.msg, "not");

  fpath(f, "other.db", db);
  sql_exec(db, "CREATE TABLE customers(name TEXT)");
  assert_int_equal(rc_report_write(db, dir, NULL, &res, &diag), RC_ERR_VALUE);
  assert_has(diag.msg, "neither a sweep");
  assert_int_equal(rc_status_exit_code(RC_ERR_VALUE), 2);

  /* no gnuplot: by the override, and by PATH */
  sweep(f, "g.db", NULL, 0, 20);
  fpath(f, "g.db", db);
  setenv(RC_GNUPLOT_ENV, "/nonexistent/gnuplot", 1);
  assert_int_equal(rc_report_write(db, dir, NULL, &res, &diag), RC_ERR_INTERNAL);
  assert_string_equal(diag.msg, RC_GNUPLOT_MISSING);
  assert_has(diag.msg, "gnuplot-nox");
  unsetenv(RC_GNUPLOT_ENV);
  char *path = strdup(getenv("PATH") ? getenv("PATH") : "/usr/bin:/bin");
  setenv("PATH", "/nonexistent", 1);
  char exe[RC_P];
  assert_false(rc_gnuplot_find(exe, sizeof exe));
  assert_int_equal(rc_report_write(db, dir, NULL, &res, &diag), RC_ERR_INTERNAL);
  assert_has(diag.msg, "gnuplot not found");
  assert_int_equal(rc_status_exit_code(RC_ERR_INTERNAL), 1);
  setenv("PATH", path, 1);
  free(path);
  assert_true(rc_gnuplot_find(exe, sizeof exe));

  /* an output "directory" that is a file */
  char file[RC_P];
  fpath(f, "a_file", file);
  t = fopen(file, "w");
  assert_non_null(t);
  fclose(t);
  assert_int_equal(rc_report_write(db, file, NULL, &res, &diag), RC_ERR_IO);
}

/* the read-only store functions the report uses */
static int count_rows(void *user, int n, const char *const *names, const rc_store_value *v) {
  (void)n;
  (void)names;
  (void)v;
  (*(long *)user)++;
  return 0;
}

static int count_summary(void *user, const rc_summary_row *r) {
  (void)r;
  (*(long *)user)++;
  return 0;
}

static void test_store_read(void **state) {
  fixture *f = *state;
  char db[RC_P];
  sweep(f, "read.db", rc_weak_index, 3, 50);
  fpath(f, "read.db", db);
  rc_store *s = NULL;
  rc_diag diag = {{0}};
  assert_int_equal(rc_store_open_read(db, false, &s, &diag), RC_OK);
  assert_true(rc_store_has_table(s, "samples"));
  assert_false(rc_store_has_table(s, "tune_run"));
  uint64_t n = 0;
  assert_int_equal(rc_store_count(s, &n, &diag), RC_OK);
  assert_int_equal(n, 50);
  double *v = NULL;
  size_t nv = 0;
  assert_int_equal(rc_store_read_column(s, "scenario.z", &v, &nv, &diag), RC_OK);
  assert_int_equal(nv, 50);
  free(v);

  rc_run_info run;
  assert_int_equal(rc_store_read_run(s, &run, &diag), RC_OK);
  assert_string_equal(run.param_file, RC_SWEEP);
  assert_string_equal(run.seed, "11");
  assert_string_equal(run.plan, "mc");
  assert_int_equal(run.n_samples, 50);
  assert_string_equal(run.status, "done");
  assert_string_equal(run.input_key[0], "scenario.z");
  assert_string_equal(run.input_unit[0], "mm");
  assert_true(run.n_inputs >= 2);
  rc_run_info_free(&run);

  long rows = 0;
  double args[1] = {2.0};
  assert_int_equal(rc_store_query(s, "SELECT idx FROM samples WHERE idx < ?1", args, 1, count_rows,
                                  &rows, &diag),
                   RC_OK);
  assert_int_equal(rows, 2);
  /* nothing that writes */
  assert_int_equal(rc_store_query(s, "DELETE FROM samples", NULL, 0, count_rows, &rows, &diag),
                   RC_ERR_INTERNAL);
  rows = 0;
  assert_int_equal(rc_store_read_summary(s, count_summary, &rows, &diag), RC_OK);
  assert_true(rows > 100);
  rc_store_close(s);
  assert_int_equal(sql_long(db, "SELECT count(*) FROM samples"), 50);

  /* a plain SQLite file only with foreign_ok */
  char other[RC_P];
  fpath(f, "plain.db", other);
  sql_exec(other, "CREATE TABLE tune_run(id INTEGER)");
  assert_int_equal(rc_store_open_read(other, false, &s, &diag), RC_ERR_IO);
  assert_int_equal(rc_store_open_read(other, true, &s, &diag), RC_OK);
  assert_true(rc_store_has_table(s, "tune_run"));
  assert_int_equal(rc_store_read_run(s, &run, &diag), RC_ERR_IO);
  rc_store_close(s);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_report_sweep, setup, teardown),
      cmocka_unit_test_setup_teardown(test_report_blocking_not_assumed, setup, teardown),
      cmocka_unit_test_setup_teardown(test_report_no_blockouts, setup, teardown),
      cmocka_unit_test_setup_teardown(test_report_only_blockouts, setup, teardown),
      cmocka_unit_test_setup_teardown(test_report_scatter_extremes, setup, teardown),
      cmocka_unit_test_setup_teardown(test_report_keep_failures, setup, teardown),
      cmocka_unit_test_setup_teardown(test_report_one_input_titles, setup, teardown),
      cmocka_unit_test_setup_teardown(test_report_phase_note, setup, teardown),
      cmocka_unit_test_setup_teardown(test_report_input_yrange, setup, teardown),
      cmocka_unit_test_setup_teardown(test_report_where_in_z, setup, teardown),
      cmocka_unit_test_setup_teardown(test_report_without_summary, setup, teardown),
      cmocka_unit_test_setup_teardown(test_report_tune_only, setup, teardown),
      cmocka_unit_test_setup_teardown(test_report_sweep_and_tune, setup, teardown),
      cmocka_unit_test_setup_teardown(test_report_errors, setup, teardown),
      cmocka_unit_test_setup_teardown(test_store_read, setup, teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

/* test_cli_report.c - `railcal report`, `railcal plot` and `railcal sim --plot`
 * run as a user would: a sweep and its report (and of its summary gone stale),
 * the exit codes of bad input and of a missing gnuplot, two overlaid traces of
 * different z, and the help texts. */
#include <dirent.h>
#include <sqlite3.h>

#include "util/rc_cli_fixture.h"
#include "util/rc_tmpdir.h"

#define SWEEP RC_SOURCE_DIR "/params/scenarios/downshift_3_2_sweep.yaml"
#define DOWNSHIFT RC_SOURCE_DIR "/params/scenarios/downshift_3_2_supervisor.yaml"
#define GNUPLOT_MISSING \
  "gnuplot not found: install the Debian package gnuplot-nox (scripts/setup.sh does)"

static int teardown(void **state) {
  rc_fx *fx = *state;
  char dir[sizeof fx->dir];
  snprintf(dir, sizeof dir, "%s", fx->dir);
  int r = fx_teardown(state);
  rc_rm_tree(dir);
  return r;
}

/* path inside the fixture directory (not registered: teardown removes the tree) */
static const char *in_dir(rc_fx *fx, const char *name, char *buf) {
  snprintf(buf, PATH_MAX, "%s/%s", fx->dir, name);
  return buf;
}

static bool exists_nonempty(const char *path) {
  struct stat sb;
  return stat(path, &sb) == 0 && sb.st_size > 0;
}

static void want_file(const char *dir, const char *name) {
  char p[PATH_MAX + 64];
  assert_true(snprintf(p, sizeof p, "%s/%s", dir, name) < (int)sizeof p);
  if (!exists_nonempty(p)) {
    print_error("%s is missing or empty\n", p);
    fail();
  }
}

/* a sweep, its report (default and given --out), the printed rate */
static void test_report_of_sweep(void **state) {
  rc_fx *fx = *state;
  char db[PATH_MAX], dir[PATH_MAX];
  in_dir(fx, "s.db", db);
  rc_cmd *c = RUN(fx, "batch", SWEEP, "--samples", "160", "--seed", "5", "--out", db, "--quiet",
                  "--set", "controller.index.Kp=0", "--set", "controller.index.Ki=0", "--set",
                  "controller.override.I_override=0.3");
  want_exit(c, 0);
  const char *line = line_starting(c->out, "block-out rate  ");
  assert_non_null(line);
  /* batch and report print the rate the same way, character for character */
  char batch_pct[32] = "", pct[32] = "";
  assert_int_equal(sscanf(line + strlen("block-out rate  "), "%31s", batch_pct), 1);

  c = RUN(fx, "report", db, "--out", in_dir(fx, "rep", dir), "--title", "3-2 <downshift> & co");
  want_exit(c, 0);
  want_empty(c->err);
  want_has(c->out, "report.html");
  want_has(c->out, "block-out rate ");
  const char *at = strstr(c->out, "block-out rate ");
  assert_int_equal(sscanf(at + strlen("block-out rate "), "%31s", pct), 1);
  assert_string_equal(pct, batch_pct);
  static const char *const files[] = {
      "report.html",       "blockout_vs_z.png",     "blockout_vs_z.svg",
      "blockout_vs_z.dat", "blockout_vs_z.gp",      "t_engage_hist.png",
      "phase_times.png",   "blockout_by_input.png", "t_engage_vs_input.png"};
  for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) want_file(dir, files[i]);
  char p[PATH_MAX + 64];
  snprintf(p, sizeof p, "%s/report.html", dir);
  char *html = read_text(p);
  assert_non_null(html);
  /* the title is escaped */
  want_has(html, "<h1>3-2 &lt;downshift&gt; &amp; co</h1>");
  want_has(html, "controller.override.I_override=0.3");
  free(html);

  /* the default directory: the database's name with _report */
  c = RUN(fx, "report", db);
  want_exit(c, 0);
  char def[PATH_MAX];
  in_dir(fx, "s_report", def);
  want_file(def, "report.html");
  want_file(def, "t_engage_hist.svg");

  /* a summary that does not match the samples (as after a kill): the report
   * says it built one afresh, and the rate is still the samples' */
  sqlite3 *h = NULL;
  assert_int_equal(sqlite3_open(db, &h), SQLITE_OK);
  assert_int_equal(sqlite3_exec(h, "DELETE FROM summary", NULL, NULL, NULL), SQLITE_OK);
  sqlite3_close(h);
  c = RUN(fx, "report", db, "--out", in_dir(fx, "stale", dir));
  want_exit(c, 0);
  want_has(c->out, "does not match the committed samples (an unfinished or interrupted sweep): "
                   "the statistics are of a summary built afresh");
  at = strstr(c->out, "block-out rate ");
  assert_non_null(at);
  assert_int_equal(sscanf(at + strlen("block-out rate "), "%31s", pct), 1);
  assert_string_equal(pct, batch_pct);
}

/* a report into a directory with files railcal did not write (a page of one's
 * own, a .dat with no railcal script beside it) refuses before anything moves,
 * naming them, and leaves every file as it was; an earlier report's directory
 * takes a new report (review11 B13: --out params replaced a user's files) */
static void test_report_keeps_others_files(void **state) {
  rc_fx *fx = *state;
  char db[PATH_MAX], dir[PATH_MAX], p[PATH_MAX + 64];
  in_dir(fx, "own.db", db);
  want_exit(RUN(fx, "batch", SWEEP, "--samples", "64", "--out", db, "--quiet"), 0);
  in_dir(fx, "mine", dir);
  assert_int_equal(mkdir(dir, 0755), 0);
  static const char *const own[][2] = {
      {"report.html", "my notes\n"}, {"phase_times.dat", "my data\n"}, {"other.txt", "keep\n"}};
  for (size_t i = 0; i < 3; i++) {
    snprintf(p, sizeof p, "%s/%s", dir, own[i][0]);
    FILE *f = fopen(p, "w");
    assert_non_null(f);
    fputs(own[i][1], f);
    assert_int_equal(fclose(f), 0);
  }
  char *before = fx_listing(dir);
  assert_non_null(before);
  /* the page of one's own: refused at once */
  rc_cmd *c = RUN(fx, "report", db, "--out", dir);
  want_exit(c, 2);
  snprintf(p, sizeof p, "%s/report.html, which railcal did not write", dir);
  want_has(c->err, p);
  char *after = fx_listing(dir);
  assert_non_null(after);
  assert_string_equal(after, before);
  free(after);
  /* without it: the .dat of no railcal plot, found once the plots are made */
  snprintf(p, sizeof p, "%s/report.html", dir);
  assert_int_equal(unlink(p), 0);
  free(before);
  before = fx_listing(dir);
  c = RUN(fx, "report", db, "--out", dir);
  want_exit(c, 2);
  snprintf(p, sizeof p, "%s/phase_times.dat, which railcal did not write", dir);
  want_has(c->err, p);
  after = fx_listing(dir);
  assert_string_equal(after, before);
  free(after);
  free(before);
  for (size_t i = 1; i < 3; i++) {
    snprintf(p, sizeof p, "%s/%s", dir, own[i][0]);
    char *text = read_text(p);
    assert_non_null(text);
    assert_string_equal(text, own[i][1]);
    free(text);
  }
  /* an earlier railcal report there: a new one replaces it */
  snprintf(p, sizeof p, "%s/phase_times.dat", dir);
  assert_int_equal(unlink(p), 0);
  want_exit(RUN(fx, "report", db, "--out", dir), 0);
  c = RUN(fx, "report", db, "--out", dir, "--title", "again");
  want_exit(c, 0);
  snprintf(p, sizeof p, "%s/report.html", dir);
  char *page = read_text(p);
  assert_non_null(page);
  want_has(page, "<h1>again</h1>");
  free(page);
}

/* bad input exits 2, a missing gnuplot 1 with the message naming the package */
static void test_report_exit_codes(void **state) {
  rc_fx *fx = *state;
  char db[PATH_MAX], dir[PATH_MAX];
  in_dir(fx, "out", dir);
  rc_cmd *c = RUN(fx, "report", in_dir(fx, "missing.db", db), "--out", dir);
  want_exit(c, 2);
  want_has(c->err, "missing.db");
  const char *text = fx_write(fx, "text.db", "not a database at all, just some text\n");
  c = RUN(fx, "report", text, "--out", dir);
  want_exit(c, 2);
  c = RUN(fx, "report");
  want_exit(c, 2);
  want_has(c->err, "no results database");
  c = RUN(fx, "report", text, "--frobnicate");
  want_exit(c, 2);
  want_has(c->err, "unknown option '--frobnicate'");
  c = RUN(fx, "report", text, "--z-bins", "0");
  want_exit(c, 2);
  /* one input bin would make every input's test "p 1" (review11 B14) */
  c = RUN(fx, "report", text, "--input-bins", "1");
  want_exit(c, 2);
  want_has(c->err, "--input-bins needs a number from 2 to 64");

  /* no gnuplot */
  in_dir(fx, "g.db", db);
  c = RUN(fx, "batch", SWEEP, "--samples", "20", "--out", db, "--quiet");
  want_exit(c, 0);
  setenv("RAILCAL_GNUPLOT", "/nonexistent/gnuplot", 1);
  c = RUN(fx, "report", db, "--out", dir);
  rc_cmd *s = RUN(fx, "sim", DOWNSHIFT, "--plot", dir);
  unsetenv("RAILCAL_GNUPLOT");
  want_exit(c, 1);
  want_has(c->err, GNUPLOT_MISSING);
  want_exit(s, 1);
  want_has(s->err, GNUPLOT_MISSING);
}

/* two traces of different z overlaid in every figure */
static void test_plot_overlaid(void **state) {
  rc_fx *fx = *state;
  char a[PATH_MAX], b[PATH_MAX], dir[PATH_MAX];
  rc_cmd *c =
      RUN(fx, "sim", DOWNSHIFT, "--set", "scenario.z=-3", "--trace", in_dir(fx, "zm3.csv", a));
  want_exit(c, 0);
  c = RUN(fx, "sim", DOWNSHIFT, "--set", "scenario.z=2", "--trace", in_dir(fx, "z2.csv", b));
  want_exit(c, 0);
  c = RUN(fx, "plot", a, b, "--label", "z = -3 mm", "--label", "z = 2 mm", "--out",
          in_dir(fx, "cmp", dir));
  want_exit(c, 0);
  want_empty(c->err);
  want_has(c->out, "2 traces");
  static const char *const names[] = {"trace_force", "trace_position", "trace_speed",
                                      "trace_overview"};
  static const char *const ext[] = {"png", "svg", "dat", "gp"};
  for (int i = 0; i < 4; i++)
    for (int e = 0; e < 4; e++) {
      char f[128];
      snprintf(f, sizeof f, "%s.%s", names[i], ext[e]);
      want_file(dir, f);
    }
  char p[PATH_MAX + 64];
  snprintf(p, sizeof p, "%s/trace_overview.dat", dir);
  char *dat = read_text(p);
  want_has(dat, "# trace 1: z = -3 mm");
  want_has(dat, "# trace 2: z = 2 mm");
  free(dat);
  /* --out under a missing directory: refused (exit 2) naming the parent */
  char nodir[PATH_MAX];
  c = RUN(fx, "plot", a, "--out", in_dir(fx, "nodir/cmp", nodir));
  want_exit(c, 2);
  want_has(c->err, "/nodir/cmp: its parent ");
  want_has(c->err, "/nodir does not exist");
  assert_int_not_equal(access(in_dir(fx, "nodir", nodir), F_OK), 0);

  /* the default directory, and bad input */
  c = RUN(fx, "plot", a);
  want_exit(c, 0);
  char def[PATH_MAX];
  want_file(in_dir(fx, "zm3_plots", def), "trace_speed.png");
  c = RUN(fx, "plot", in_dir(fx, "nope.csv", p), "--out", dir);
  want_exit(c, 2);
  const char *bad = fx_write(fx, "bad.csv", "x,y\n1,2\n");
  c = RUN(fx, "plot", bad, "--out", dir);
  want_exit(c, 2);
  want_has(c->err, "bad.csv:1");
  c = RUN(fx, "plot");
  want_exit(c, 2);
  c = RUN(fx, "plot", a, "--label", "one", "--label", "two");
  want_exit(c, 2);
}

/* railcal sim --plot DIR: the trace and its plots, the summary unchanged */
static void test_sim_plot(void **state) {
  rc_fx *fx = *state;
  char dir[PATH_MAX];
  char parent[PATH_MAX], want[2 * PATH_MAX + 160];
  /* a missing parent is refused, naming it, and not created (only the last
   * component of the directory is) */
  in_dir(fx, "one", parent);
  rc_cmd *c = RUN(fx, "sim", DOWNSHIFT, "--plot", in_dir(fx, "one/plots", dir));
  want_exit(c, 2);
  snprintf(want, sizeof want, "railcal sim: cannot create directory %s: its parent %s does not "
           "exist; expected a directory in an existing one (create the parent first)\n", dir,
           parent);
  assert_string_equal(c->err, want);
  assert_int_not_equal(access(parent, F_OK), 0);
  assert_int_equal(mkdir(parent, 0700), 0);
  c = RUN(fx, "sim", DOWNSHIFT, "--plot", dir);
  want_exit(c, 0);
  want_has(c->out, "outcome               ENGAGED");
  want_has(c->out, "trace_overview.png");
  want_file(dir, "trace.csv");
  want_file(dir, "trace_overview.png");
  want_file(dir, "trace_position.svg");
  char p[PATH_MAX + 64];
  snprintf(p, sizeof p, "%s/trace.csv", dir);
  char *csv = read_text(p);
  assert_true(strncmp(csv, "t,phase,ctrl,I,p,F,x,v,w_sl,w_tg,T_cone,T_cd,N\n", 46) == 0);
  free(csv);
  /* with --json stdout stays one JSON object */
  c = RUN(fx, "sim", DOWNSHIFT, "--json", "--plot", dir);
  want_exit(c, 0);
  fx_json(fx, c->out);
}

/* an interrupted sweep: the terminal lines say so, with the counts, as the
 * page does; a finished one says nothing of the kind */
static void test_report_interrupted(void **state) {
  rc_fx *fx = *state;
  char db[PATH_MAX], dir[PATH_MAX];
  in_dir(fx, "i.db", db);
  /* SIGINT as job 80 is claimed: the batches [0, 40) and [40, 80) commit */
  assert_int_equal(setenv("RAILCAL_TEST_SIGNAL", "2@80", 1), 0);
  rc_cmd *c = RUN(fx, "batch", SWEEP, "--samples", "160", "--batch-size", "40", "--out", db,
                  "--quiet");
  unsetenv("RAILCAL_TEST_SIGNAL");
  want_exit(c, 130);
  c = RUN(fx, "report", db, "--out", in_dir(fx, "irep", dir));
  want_exit(c, 0);
  want_has(c->out, "  failure rate ");
  want_has(c->out, " of 80 samples did not engage;");
  want_has(c->out, "\n  the sweep is interrupted: 80 of its 160 samples are committed and "
                   "reported (continue it with `");
  want_has(c->out, " batch ... --resume`)\n");
  /* --out under a missing directory: refused, naming the parent, nothing made */
  char parent[PATH_MAX], deep[PATH_MAX];
  in_dir(fx, "no/such", parent);
  c = RUN(fx, "report", db, "--out", in_dir(fx, "no/such/rep", deep));
  want_exit(c, 2);
  want_has(c->err, "railcal report: cannot create directory ");
  want_has(c->err, "/no/such/rep: its parent ");
  want_has(c->err, "/no/such does not exist; expected a directory in an existing one");
  assert_int_not_equal(access(in_dir(fx, "no", parent), F_OK), 0);
  /* the same sweep finished: no such line */
  c = RUN(fx, "batch", SWEEP, "--samples", "160", "--batch-size", "40", "--out", db, "--quiet",
          "--resume");
  want_exit(c, 0);
  c = RUN(fx, "report", db, "--out", dir);
  want_exit(c, 0);
  want_has(c->out, " of 160 samples did not engage;");
  assert_null(strstr(c->out, "the sweep is"));
}

#define BLOCKOUT_COLD RC_SOURCE_DIR "/params/scenarios/downshift_3_2_blockout_cold.yaml"

/* the value of data-value="..." after id="ID" on the page */
static double card_value(const char *html, const char *id) {
  char key[64];
  snprintf(key, sizeof key, "id=\"%s\" data-value=\"", id);
  const char *p = strstr(html, key);
  assert_non_null(p);
  return strtod(p + strlen(key), NULL);
}

/* a stratified sweep's report: with a Neyman allocation the headline (stdout and
 * the page's cards) is the stratified estimate batch printed, not the plain
 * count, which weights the strata by their sample counts (here 174 of 400 =
 * 43.5 % against the estimate 37.3 %); with proportional strata the plain rate
 * stays the headline and the stratified one is shown beside it */
static void test_report_stratified(void **state) {
  rc_fx *fx = *state;
  char pl[PATH_MAX], ny[PATH_MAX], pr[PATH_MAX], dir[PATH_MAX];
  rc_cmd *c = RUN(fx, "batch", BLOCKOUT_COLD, "--samples", "200", "--seed", "2", "--out",
                  in_dir(fx, "pl.db", pl), "--quiet");
  want_exit(c, 0);
  c = RUN(fx, "batch", BLOCKOUT_COLD, "--plan", "stratified", "--strata", "8", "--neyman", pl,
          "--samples", "400", "--out", in_dir(fx, "ny.db", ny), "--quiet", "--json");
  want_exit(c, 0);
  const rc_jvalue *j = fx_json_at(fx, c->out, __FILE__, __LINE__);
  const rc_jvalue *fr = rc_json_member(rc_json_member(j, "stratified"), "failure_rate");
  const double est = jnum_at(fr, "rate", __FILE__, __LINE__);
  const double plain = jnum_at(j, "failure_rate_plain", __FILE__, __LINE__);
  assert_true(fabs(est - plain) > 0.02); /* the case tells the two apart */
  /* batch's JSON headline is the estimate too, the plain rate named as such */
  assert_true(jnum_at(j, "failure_rate", __FILE__, __LINE__) == est);
  assert_true(plain == jnum_at(j, "failures", __FILE__, __LINE__) /
                           jnum_at(j, "simulated", __FILE__, __LINE__));
  assert_non_null(strstr(c->out, "\"rates_are\": \"stratified (Neyman allocation"));
  c = RUN(fx, "report", ny, "--out", in_dir(fx, "nyrep", dir));
  want_exit(c, 0);
  want_has(c->out, "  failure rate ");
  want_has(c->out, " (stratified estimate over 8 strata of z, Neyman allocation; 95 % interval ");
  want_has(c->out, "; the plain ");
  char page[PATH_MAX + 32];
  snprintf(page, sizeof page, "%s/report.html", dir);
  char *html = read_text(page);
  assert_non_null(html);
  assert_true(card_value(html, "failure-rate") == est);
  assert_non_null(strstr(html, "are no estimate); the stratified estimate "));
  free(html);
  /* proportional strata */
  c = RUN(fx, "batch", BLOCKOUT_COLD, "--plan", "stratified", "--strata", "8", "--samples",
          "400", "--out", in_dir(fx, "pr.db", pr), "--quiet", "--json");
  want_exit(c, 0);
  j = fx_json_at(fx, c->out, __FILE__, __LINE__);
  const double pplain = jnum_at(j, "failure_rate", __FILE__, __LINE__);
  assert_null(strstr(c->out, "failure_rate_plain"));
  c = RUN(fx, "report", pr, "--out", in_dir(fx, "prrep", dir));
  want_exit(c, 0);
  want_has(c->out, " did not engage; 95 % interval ");
  want_has(c->out, "\n  stratified on z over 8 strata: failure rate ");
  snprintf(page, sizeof page, "%s/report.html", dir);
  html = read_text(page);
  assert_non_null(html);
  assert_true(card_value(html, "failure-rate") == pplain);
  assert_non_null(strstr(html, "; stratified on z over 8 strata: "));
  free(html);
}

/* one number an SQL query over db gives */
static double sql_number(const char *db, const char *sql) {
  sqlite3 *h = NULL;
  sqlite3_stmt *q = NULL;
  assert_int_equal(sqlite3_open_v2(db, &h, SQLITE_OPEN_READONLY, NULL), SQLITE_OK);
  if (sqlite3_prepare_v2(h, sql, -1, &q, NULL) != SQLITE_OK)
    fail_msg("%s: %s", sql, sqlite3_errmsg(h));
  assert_int_equal(sqlite3_step(q), SQLITE_ROW);
  const double v = sqlite3_column_type(q, 0) == SQLITE_NULL ? NAN : sqlite3_column_double(q, 0);
  sqlite3_finalize(q);
  sqlite3_close(h);
  return v;
}

/* the page of a report directory (malloc'ed) */
static char *page_of(const char *dir) {
  char page[PATH_MAX + 32];
  snprintf(page, sizeof page, "%s/report.html", dir);
  char *html = read_text(page);
  assert_non_null(html);
  return html;
}

/* the card whose value has id="ID", from its value to the card's end (malloc'ed) */
static char *card_text(const char *html, const char *id) {
  char key[64];
  snprintf(key, sizeof key, "id=\"%s\"", id);
  const char *at = strstr(html, key);
  assert_non_null(at);
  const char *end = strstr(at, "</div></div>");
  assert_non_null(end);
  char *card = strndup(at, (size_t)(end - at));
  assert_non_null(card);
  return card;
}

#define UPSHIFT RC_SOURCE_DIR "/params/scenarios/upshift_2_3_sweep.yaml"
#define UPSHIFT_COLD "spread.scenario.T_oil=uniform(18 degC, 24 degC)"

/* the block-outs that never stalled (review11 B15): in the cold upshift sweep
 * (18-24 degC, 2000 samples) the 3 block-outs are all slow synchronizations still
 * indexing when t_max struck (t_stall 0). The page's card beside the block-out
 * rate and the report's stdout count them as the rows do (an SQL count), with
 * --keep all and --keep failures alike; a sweep whose block-outs all stalled has
 * no such card */
static void test_report_unstalled(void **state) {
  rc_fx *fx = *state;
  const char *keep[2] = {"all", "failures"};
  for (int k = 0; k < 2; k++) {
    char db[PATH_MAX], dir[PATH_MAX], name[32];
    snprintf(name, sizeof name, "up_%s.db", keep[k]);
    in_dir(fx, name, db);
    rc_cmd *c = RUN(fx, "batch", UPSHIFT, "--samples", "2000", "--set", UPSHIFT_COLD, "--keep",
                    keep[k], "--out", db, "--quiet");
    want_exit(c, 0);
    const long all = (long)sql_number(db, "SELECT count(*) FROM samples WHERE outcome = "
                                          "'BLOCKOUT'");
    const long never = (long)sql_number(db, "SELECT count(*) FROM samples WHERE outcome = "
                                            "'BLOCKOUT' AND t_stall = 0");
    /* the case of B15: 3 block-outs, none stalled */
    assert_int_equal(all, 3);
    assert_int_equal(never, 3);
    snprintf(name, sizeof name, "up_%s_report", keep[k]);
    c = RUN(fx, "report", db, "--out", in_dir(fx, name, dir));
    want_exit(c, 0);
    char line[128];
    snprintf(line, sizeof line, "\n  %ld of the %ld block-outs never stalled (t_stall 0): ", never,
             all);
    want_has(c->out, line);
    char *html = page_of(dir);
    assert_true(card_value(html, "blockouts-unstalled") == (double)never);
    char *card = card_text(html, "blockouts-unstalled");
    snprintf(line, sizeof line, ">%ld of %ld</div>", never, all);
    want_has(card, line);
    want_has(card, "block-outs have t_stall 0: still indexing when t_max struck");
    /* beside the block-out rate: the card after it */
    assert_true(strstr(html, "id=\"blockout-rate\"") < strstr(html, "id=\"blockouts-unstalled\""));
    free(card);
    free(html);
  }
  /* block-outs that all stalled on a chamfer (a weak indexing controller): no card, no line */
  char db[PATH_MAX], dir[PATH_MAX];
  in_dir(fx, "weak.db", db);
  rc_cmd *c = RUN(fx, "batch", SWEEP, "--samples", "160", "--seed", "5", "--out", db, "--quiet",
                  "--set", "controller.index.Kp=0", "--set", "controller.index.Ki=0", "--set",
                  "controller.override.I_override=0.3");
  want_exit(c, 0);
  assert_true(sql_number(db, "SELECT count(*) FROM samples WHERE outcome = 'BLOCKOUT'") > 0);
  assert_true(sql_number(db, "SELECT count(*) FROM samples WHERE outcome = 'BLOCKOUT' AND "
                             "t_stall = 0") == 0);
  c = RUN(fx, "report", db, "--out", in_dir(fx, "weak_report", dir));
  want_exit(c, 0);
  assert_null(strstr(c->out, "never stalled"));
  char *html = page_of(dir);
  assert_null(strstr(html, "blockouts-unstalled"));
  free(html);
}

/* the rate of outcome o in a Neyman-stratified database, by hand from its rows:
 * stratum k holds the n_k samples after those of the strata before it (the
 * dump's "strata: K neyman n_1,...,n_K"), each of weight 1/K, so
 * p = sum_k f_k / (K n_k) */
static double neyman_rate_by_hand(const char *db, const char *outcome) {
  sqlite3 *h = NULL;
  sqlite3_stmt *q = NULL;
  assert_int_equal(sqlite3_open_v2(db, &h, SQLITE_OPEN_READONLY, NULL), SQLITE_OK);
  assert_int_equal(sqlite3_prepare_v2(h, "SELECT params_dump FROM run", -1, &q, NULL), SQLITE_OK);
  assert_int_equal(sqlite3_step(q), SQLITE_ROW);
  const char *dump = (const char *)sqlite3_column_text(q, 0);
  const char *sl = strstr(dump, "\nstrata: ");
  assert_non_null(sl);
  int K = 0, used = 0;
  assert_int_equal(sscanf(sl + 9, "%d neyman %n", &K, &used), 1);
  assert_true(used > 0 && K > 0 && K <= 64);
  long n[64];
  const char *at = sl + 9 + used;
  for (int k = 0; k < K; k++) {
    char *end;
    n[k] = strtol(at, &end, 10);
    assert_true(end > at && n[k] > 0);
    at = end + (*end == ',');
  }
  sqlite3_finalize(q);
  sqlite3_close(h);
  double p = 0.0;
  long first = 0;
  for (int k = 0; k < K; k++) {
    char sql[256];
    snprintf(sql, sizeof sql,
             "SELECT count(*) FROM samples WHERE outcome = '%s' AND idx >= %ld AND idx < %ld",
             outcome, first, first + n[k]);
    p += sql_number(db, sql) / ((double)K * (double)n[k]);
    first += n[k];
  }
  assert_true(sql_number(db, "SELECT count(*) FROM samples") == (double)first);
  return p;
}

/* a Neyman sweep's failure card gives each failure outcome's stratified rate and
 * interval, the count beside as allocated (as the terminal does), not the plain
 * share count / N, which weights the strata by their sample counts: the cold
 * upshift (BLOCKOUT and SYNC_FAIL) over 4 strata, each rate checked by hand
 * against the rows and printed as batch prints it */
static void test_report_neyman_outcomes(void **state) {
  rc_fx *fx = *state;
  char pl[PATH_MAX], ny[PATH_MAX], dir[PATH_MAX];
  rc_cmd *c = RUN(fx, "batch", UPSHIFT, "--samples", "200", "--set", UPSHIFT_COLD, "--out",
                  in_dir(fx, "upl.db", pl), "--quiet");
  want_exit(c, 0);
  c = RUN(fx, "batch", UPSHIFT, "--plan", "stratified", "--strata", "4", "--neyman", pl,
          "--samples", "400", "--set", UPSHIFT_COLD, "--out", in_dir(fx, "upn.db", ny));
  want_exit(c, 0);
  char *batch_out = strdup(c->out);
  assert_non_null(batch_out);
  c = RUN(fx, "report", ny, "--out", in_dir(fx, "upn_report", dir));
  want_exit(c, 0);
  char *html = page_of(dir);
  char *card = card_text(html, "failure-rate");
  static const char *const outcome[2] = {"BLOCKOUT", "SYNC_FAIL"};
  for (int k = 0; k < 2; k++) {
    char sql[160];
    const double by_hand = neyman_rate_by_hand(ny, outcome[k]);
    snprintf(sql, sizeof sql, "SELECT value FROM summary WHERE section = 'stratified' AND name = "
                              "'%s' AND stat = 'rate'", outcome[k]);
    assert_true(fabs(sql_number(ny, sql) - by_hand) <= 1e-12);
    snprintf(sql, sizeof sql, "SELECT count(*) FROM samples WHERE outcome = '%s'", outcome[k]);
    const long count = (long)sql_number(ny, sql);
    assert_true(count > 0);
    /* the plain share differs from the estimate: the case tells the two apart */
    assert_true(fabs((double)count / 400.0 - by_hand) > 1e-5);
    /* batch's line "  OUTCOME  count  r %  (lo % .. hi %; stratified; ...)" */
    char head[64], r[32], lo[32], hi[32];
    snprintf(head, sizeof head, "  %-14s %10ld  ", outcome[k], count);
    const char *line = strstr(batch_out, head);
    assert_non_null(line);
    assert_int_equal(sscanf(line + strlen(head), "%31s %% (%31s %% .. %31s %%", r, lo, hi), 3);
    char want[256];
    snprintf(want, sizeof want,
             "%s %s %% (stratified, 95 %% interval %s %% – %s %%; %ld sample%s as allocated)",
             outcome[k], r, lo, hi, count, count == 1 ? "" : "s");
    want_has(card, want);
    /* not the plain share as before */
    snprintf(want, sizeof want, "%s %ld (", outcome[k], count);
    assert_null(strstr(card, want));
  }
  free(card);
  free(html);
  free(batch_out);
}

/* every option is in the help texts */
static void test_help(void **state) {
  rc_fx *fx = *state;
  rc_cmd *c = RUN(fx, "report", "--help");
  want_exit(c, 0);
  static const char *const ro[] = {"--out",        "--title", "--z-bins",   "--input-bins",
                                   "--max-points", "--help",  "exit codes", "gnuplot-nox"};
  for (size_t i = 0; i < sizeof ro / sizeof ro[0]; i++) want_has(c->out, ro[i]);
  c = RUN(fx, "plot", "--help");
  want_exit(c, 0);
  static const char *const po[] = {"--out", "--label", "--title", "--help", "exit codes"};
  for (size_t i = 0; i < sizeof po / sizeof po[0]; i++) want_has(c->out, po[i]);
  c = RUN(fx, "sim", "--help");
  want_exit(c, 0);
  want_has(c->out, "--plot DIR");
  c = RUN(fx, "--help");
  want_has(c->out, "report DB");
  want_has(c->out, "plot CSV");
}

/* the first plot's data file is there: plot is drawing */
static bool plot_started(void *arg) {
  char p[PATH_MAX + 32];
  snprintf(p, sizeof p, "%s/trace_force.dat", (const char *)arg);
  return access(p, F_OK) == 0;
}

/* railcal plot sent SIGINT while it draws (its gnuplot not signalled, as by
 * `kill -INT PID`): the plot being drawn is finished, not left half written, the
 * rest are drawn too, then exit 130 with one line naming them: each of the four
 * plots whole (.png .svg .dat .gp), nothing else in the directory */
static void test_plot_interrupted(void **state) {
  rc_fx *fx = *state;
  char a[PATH_MAX], dir[PATH_MAX];
  want_exit(RUN(fx, "sim", DOWNSHIFT, "--trace", in_dir(fx, "t.csv", a)), 0);
  in_dir(fx, "pl", dir);
  rc_cmd *c = fx_run_signal(fx, (const char *const[]){"plot", a, "--out", dir, NULL},
                            plot_started, dir, SIGINT);
  want_exit(c, 130);
  char want[PATH_MAX + 256];
  snprintf(want, sizeof want,
           "railcal plot: interrupted: written whole to %s: trace_force, trace_position, "
           "trace_speed, trace_overview (.png .svg .dat .gp); no plot is partial\n",
           dir);
  assert_string_equal(c->err, want);
  want_empty(c->out);
  char *left = fx_listing(dir);
  assert_string_equal(left,
                      "trace_force.dat\ntrace_force.gp\ntrace_force.png\ntrace_force.svg\n"
                      "trace_overview.dat\ntrace_overview.gp\ntrace_overview.png\n"
                      "trace_overview.svg\ntrace_position.dat\ntrace_position.gp\n"
                      "trace_position.png\ntrace_position.svg\ntrace_speed.dat\n"
                      "trace_speed.gp\ntrace_speed.png\ntrace_speed.svg\n");
  free(left);
  /* each image whole: a PNG's last chunk is IEND */
  static const char *const names[] = {"trace_force", "trace_position", "trace_speed",
                                      "trace_overview"};
  for (int i = 0; i < 4; i++) {
    char p[PATH_MAX + 64];
    snprintf(p, sizeof p, "%s/%s.png", dir, names[i]);
    FILE *f = fopen(p, "rb");
    assert_non_null(f);
    unsigned char end[8];
    assert_int_equal(fseek(f, -8, SEEK_END), 0);
    assert_int_equal(fread(end, 1, 8, f), 8);
    fclose(f);
    assert_memory_equal(end, "IEND\xae\x42\x60\x82", 8);
  }
}

/* a file's bytes equal the text kept of it */
static void want_same_file(const char *path, const char *kept, const char *what) {
  char *now = read_text(path);
  assert_non_null(now);
  want_same_at(kept, now, what, __FILE__, __LINE__);
  free(now);
}

/* report stopped by Ctrl-C or kill: exit 130 (143), one line, DIR as it was (the
 * earlier report's names, page and plots byte for byte; no stage left), or no
 * DIR when the report would have made it. Stopped once the row reads are done
 * (RAILCAL_TEST_SIGNAL=SIG@ROWS: the scatter plot is then drawn), and by a
 * gnuplot that signals railcal as it starts (RAILCAL_GNUPLOT: a real signal from
 * another process while the report runs) */
static void test_report_stopped(void **state) {
  rc_fx *fx = *state;
  char db[PATH_MAX], dir[PATH_MAX], p[PATH_MAX + 64];
  in_dir(fx, "st.db", db);
  want_exit(RUN(fx, "batch", SWEEP, "--samples", "300", "--out", db, "--quiet"), 0);
  in_dir(fx, "strep", dir);
  want_exit(RUN(fx, "report", db, "--out", dir), 0);
  char *names = fx_listing(dir);
  snprintf(p, sizeof p, "%s/report.html", dir);
  char *page = read_text(p);
  char png[PATH_MAX + 64];
  snprintf(png, sizeof png, "%s/t_engage_vs_input.dat", dir);
  char *dat = read_text(png);
  assert_non_null(names);
  assert_non_null(page);
  assert_non_null(dat);
  char want[PATH_MAX + 128];
  snprintf(want, sizeof want,
           "railcal report: interrupted: nothing written to %s (a report there before is as "
           "it was)\n",
           dir);
  /* both passes read (2 x 300 row reads): SIGINT, a new title and fewer points */
  rc_cmd *c = fx_run_raise(fx, (const char *const[]){"report", db, "--out", dir, "--title", "new",
                                                     "--max-points", "10", NULL},
                           SIGINT, 600);
  want_exit(c, 130);
  assert_string_equal(c->err, want);
  want_empty(c->out);
  char *left = fx_listing(dir);
  assert_string_equal(left, names);
  free(left);
  want_same_file(p, page, "report.html after a stopped report");
  want_same_file(png, dat, "t_engage_vs_input.dat after a stopped report");
  /* SIGTERM from gnuplot's start: 143, the same */
  char gp[PATH_MAX + 64], script[PATH_MAX + 128];
  const char *real = getenv("RAILCAL_GNUPLOT");
  snprintf(script, sizeof script, "#!/bin/sh\nkill -TERM $PPID\nexec %s \"$@\"\n",
           real && real[0] ? real : "gnuplot");
  snprintf(gp, sizeof gp, "%s", fx_write(fx, "gnuplot-term.sh", script));
  assert_int_equal(chmod(gp, 0755), 0);
  assert_int_equal(setenv("RAILCAL_GNUPLOT", gp, 1), 0);
  c = RUN(fx, "report", db, "--out", dir, "--title", "new");
  want_exit(c, 143);
  assert_string_equal(c->err, want);
  left = fx_listing(dir);
  assert_string_equal(left, names);
  free(left);
  want_same_file(p, page, "report.html after a killed report");
  /* a new directory: not left behind */
  char fresh[PATH_MAX];
  in_dir(fx, "fresh", fresh);
  c = RUN(fx, "report", db, "--out", fresh);
  if (real) setenv("RAILCAL_GNUPLOT", real, 1);
  else unsetenv("RAILCAL_GNUPLOT");
  want_exit(c, 143);
  assert_int_not_equal(access(fresh, F_OK), 0);
  /* the seam before the first read, and past the last (the report is written) */
  c = fx_run_raise(fx, (const char *const[]){"report", db, "--out", fresh, NULL}, SIGTERM, 0);
  want_exit(c, 143);
  assert_int_not_equal(access(fresh, F_OK), 0);
  c = fx_run_raise(fx, (const char *const[]){"report", db, "--out", dir, NULL}, SIGINT, 601);
  want_exit(c, 0);
  left = fx_listing(dir);
  assert_string_equal(left, names);
  free(left);
  want_same_file(p, page, "report.html written again");
  free(dat);
  free(page);
  free(names);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_report_of_sweep, fx_setup, teardown),
      cmocka_unit_test_setup_teardown(test_report_exit_codes, fx_setup, teardown),
      cmocka_unit_test_setup_teardown(test_plot_overlaid, fx_setup, teardown),
      cmocka_unit_test_setup_teardown(test_sim_plot, fx_setup, teardown),
      cmocka_unit_test_setup_teardown(test_help, fx_setup, teardown),
      cmocka_unit_test_setup_teardown(test_report_interrupted, fx_setup, teardown),
      cmocka_unit_test_setup_teardown(test_report_stratified, fx_setup, teardown),
      cmocka_unit_test_setup_teardown(test_plot_interrupted, fx_setup, teardown),
      cmocka_unit_test_setup_teardown(test_report_stopped, fx_setup, teardown),
      cmocka_unit_test_setup_teardown(test_report_keeps_others_files, fx_setup, teardown),
      cmocka_unit_test_setup_teardown(test_report_unstalled, fx_setup, teardown),
      cmocka_unit_test_setup_teardown(test_report_neyman_outcomes, fx_setup, teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

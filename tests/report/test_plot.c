/* test_plot.c - plots drawn by gnuplot (report/rc_plot.c): gnuplot strings
 * escaped, the outcome colours, the PNG check on hand-made files, one plot
 * begun and finished into its four valid files, a missing gnuplot named, and an
 * image cut short by the file system blamed on the file system, not on gnuplot,
 * and a directory shared by runs: a changed script kept, stale plots removed. */
#include <stdlib.h>
#include <string.h>

#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include "report/rc_plot.h"
#include "util/rc_report_fixture.h"

static void test_gp_str(void **state) {
  (void)state;
  char *buf = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&buf, &len);
  assert_non_null(f);
  rc_gp_str(f, "a \"b\" c\\d\ne\x01");
  fclose(f);
  assert_string_equal(buf, "\"a \\\"b\\\" c\\\\d\\ne\"");
  free(buf);
}

static void test_colors(void **state) {
  (void)state;
  assert_string_equal(rc_plot_outcome_color("ENGAGED"), "#1f77b4");
  assert_string_equal(rc_plot_outcome_color("BLOCKOUT"), "#d62728");
  /* every outcome its own colour, an unknown name the fallback */
  const char *seen[8];
  const char *names[] = {"ENGAGED", "BLOCKOUT", "SYNC_FAIL", "EARLY_UNBLOCK",
                         "DESYNC_ABORT", "TIMEOUT", "NUMERIC", "NEUTRAL"};
  for (int i = 0; i < 8; i++) {
    seen[i] = rc_plot_outcome_color(names[i]);
    assert_int_equal(strlen(seen[i]), 7);
    for (int j = 0; j < i; j++) assert_string_not_equal(seen[i], seen[j]);
  }
  assert_string_equal(rc_plot_outcome_color("nope"), "#bcbd22");
  assert_string_equal(rc_plot_outcome_color(NULL), "#bcbd22");
}

/* a PNG header of w x h written by hand */
static void write_png_header(const char *path, unsigned w, unsigned h, bool good) {
  unsigned char b[33] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n', 0, 0, 0, 13,
                         'I', 'H', 'D', 'R'};
  for (int i = 0; i < 4; i++) {
    b[16 + i] = (unsigned char)(w >> (24 - 8 * i));
    b[20 + i] = (unsigned char)(h >> (24 - 8 * i));
  }
  if (!good) b[1] = 'X';
  /* the end of a complete PNG: the IEND chunk */
  static const unsigned char iend[12] = {0, 0, 0, 0, 'I', 'E', 'N', 'D', 0xae, 0x42, 0x60, 0x82};
  FILE *f = fopen(path, "wb");
  assert_non_null(f);
  assert_int_equal(fwrite(b, 1, sizeof b, f), sizeof b);
  assert_int_equal(fwrite(iend, 1, sizeof iend, f), sizeof iend);
  fclose(f);
}

static void test_png_valid(void **state) {
  fixture *f = *state;
  char p[RC_P];
  int w = 0, h = 0;
  write_png_header(fpath(f, "a.png", p), 640, 480, true);
  assert_true(rc_png_valid(p, &w, &h));
  assert_int_equal(w, 640);
  assert_int_equal(h, 480);
  /* cut short (a full disk): the header alone is no PNG */
  assert_int_equal(truncate(p, 33), 0);
  assert_false(rc_png_valid(p, &w, &h));
  write_png_header(p, 640, 480, false);
  assert_false(rc_png_valid(p, NULL, NULL));
  write_png_header(p, 0, 480, true);
  assert_false(rc_png_valid(p, NULL, NULL));
  assert_false(rc_png_valid(fpath(f, "none.png", p), NULL, NULL));
}

/* one line plot: four files, the data as written, the images valid */
static void test_plot_finish(void **state) {
  fixture *f = *state;
  char gnuplot[RC_P];
  if (!rc_gnuplot_find(gnuplot, sizeof gnuplot)) skip();
  rc_plot p;
  rc_diag diag = {{0}};
  assert_int_equal(rc_plot_begin(&p, f->dir, "line", 640, 480, "a line", &diag), RC_OK);
  fputs("# x y\n0 0\n1 1\n2 4\n", p.dat);
  fputs("plot \"line.dat\" using 1:2 with lines title \"y = x^2\"\n", p.gp);
  rc_status st = rc_plot_finish(&p, gnuplot, &diag);
  if (st != RC_OK) print_error("%s\n", diag.msg);
  assert_int_equal(st, RC_OK);
  want_plot(f->dir, "line");
  char path[RC_P + 16];
  int w = 0, h = 0;
  snprintf(path, sizeof path, "%s/line.png", f->dir);
  assert_true(rc_png_valid(path, &w, &h));
  assert_int_equal(w, 640);
  assert_int_equal(h, 480);
  snprintf(path, sizeof path, "%s/line.dat", f->dir);
  char *dat = read_all(path);
  /* a header naming the plot and what it shows, then the data as written */
  assert_true(strncmp(dat, "# line.dat - a line", 19) == 0);
  const char *data = strstr(dat, "# x y\n");
  assert_non_null(data);
  assert_string_equal(data, "# x y\n0 0\n1 1\n2 4\n");
  free(dat);
}

/* gnuplot's image cut short by a file-size limit (`ulimit -f`, as a full disk
 * would): the message names the file and the system's error, not gnuplot, the
 * status is a write failure (exit 1) and none of the plot's files is left */
static void test_plot_write_fails(void **state) {
  fixture *f = *state;
  char gnuplot[RC_P];
  if (!rc_gnuplot_find(gnuplot, sizeof gnuplot)) skip();
  rc_plot p;
  rc_diag diag = {{0}};
  assert_int_equal(rc_plot_begin(&p, f->dir, "line", 640, 480, "a line", &diag), RC_OK);
  fputs("# x y\n0 0\n1 1\n2 4\n", p.dat);
  fputs("plot \"line.dat\" using 1:2 with lines title \"y = x^2\"\n", p.gp);
  /* 3 kB a file: the data and script fit, no 640 x 480 PNG does */
  struct rlimit old, lim;
  assert_int_equal(getrlimit(RLIMIT_FSIZE, &old), 0);
  lim = old;
  lim.rlim_cur = 3072;
  void (*was)(int) = signal(SIGXFSZ, SIG_IGN);
  assert_int_equal(setrlimit(RLIMIT_FSIZE, &lim), 0);
  rc_status st = rc_plot_finish(&p, gnuplot, &diag);
  assert_int_equal(setrlimit(RLIMIT_FSIZE, &old), 0);
  signal(SIGXFSZ, was);
  assert_int_equal(st, RC_ERR_WRITE);
  char want[RC_P + 64];
  snprintf(want, sizeof want, "cannot write %s/line.png: File too large", f->dir);
  assert_has(diag.msg, want);
  assert_null(strstr(diag.msg, "gnuplot ran"));
  static const char *const ext[] = {"line.dat", "line.gp", "line.png", "line.svg"};
  for (int k = 0; k < 4; k++) {
    char path[RC_P];
    assert_int_equal(access(fpath(f, ext[k], path), F_OK), -1);
  }
}

/* a line plot NAME into f->dir, finished; its status */
static rc_status t_line(fixture *f, const char *gnuplot, const char *name, rc_plot *p) {
  rc_diag diag = {{0}};
  assert_int_equal(rc_plot_begin(p, f->dir, name, 320, 240, "a line", &diag), RC_OK);
  fprintf(p->dat, "# x y\n0 0\n1 1\n");
  fprintf(p->gp, "plot \"%s.dat\" using 1:2 with lines title \"y\"\n", name);
  rc_status st = rc_plot_finish(p, gnuplot, &diag);
  if (st != RC_OK) print_error("%s\n", diag.msg);
  return st;
}

/* a script someone changed is kept, byte for byte: the next run writes its
 * script as NAME.new.gp (and draws the images from that), and says so */
static void test_plot_keeps_edited(void **state) {
  fixture *f = *state;
  char gnuplot[RC_P], gp[RC_P], gp_new[RC_P];
  if (!rc_gnuplot_find(gnuplot, sizeof gnuplot)) skip();
  rc_plot p;
  rc_plot_run_begin();
  assert_int_equal(t_line(f, gnuplot, "line", &p), RC_OK);
  assert_string_equal(p.script, "line.gp");
  assert_false(p.kept);
  fpath(f, "line.gp", gp);
  assert_int_equal(rc_plot_script_ours(gp), 1);
  /* railcal's, unchanged: the next run replaces it */
  rc_plot_run_begin();
  assert_int_equal(t_line(f, gnuplot, "line", &p), RC_OK);
  assert_string_equal(p.script, "line.gp");
  /* restyled by its user: no longer railcal's */
  FILE *e = fopen(gp, "a");
  assert_non_null(e);
  fputs("# my colours\n", e);
  fclose(e);
  char *edited = read_all(gp);
  assert_int_equal(rc_plot_script_ours(gp), 0);
  rc_plot_run_begin();
  assert_int_equal(t_line(f, gnuplot, "line", &p), RC_OK);
  assert_true(p.kept);
  assert_string_equal(p.script, "line.new.gp");
  char *now = read_all(gp);
  assert_string_equal(now, edited);
  assert_int_equal(rc_plot_script_ours(fpath(f, "line.new.gp", gp_new)), 1);
  char png[RC_P];
  assert_true(rc_png_valid(fpath(f, "line.png", png), NULL, NULL));
  /* the tidy names the kept script and its stand-in, and removes neither */
  char *note = NULL;
  size_t len = 0;
  FILE *err = open_memstream(&note, &len);
  assert_int_equal(rc_plot_dir_tidy(f->dir, "railcal test", err), 0);
  fclose(err);
  assert_has(note, "railcal test: kept ");
  assert_has(note, "/line.gp: it was changed since railcal wrote it");
  assert_has(note, "/line.new.gp");
  assert_int_equal(access(gp, F_OK), 0);
  assert_int_equal(access(gp_new, F_OK), 0);
  free(note);
  free(now);
  free(edited);
}

/* plots an earlier run wrote that this run does not draw are removed (all
 * four files), unless their script was changed; a file that is not a plot of
 * railcal (someone's own script) is left alone */
static void test_plot_dir_tidy(void **state) {
  fixture *f = *state;
  char gnuplot[RC_P], path[RC_P];
  if (!rc_gnuplot_find(gnuplot, sizeof gnuplot)) skip();
  rc_plot p;
  rc_plot_run_begin();
  assert_int_equal(t_line(f, gnuplot, "old", &p), RC_OK);
  assert_int_equal(t_line(f, gnuplot, "restyled", &p), RC_OK);
  FILE *e = fopen(fpath(f, "restyled.gp", path), "a");
  assert_non_null(e);
  fputs("set title \"mine\"\n", e);
  fclose(e);
  e = fopen(fpath(f, "mine.gp", path), "w");
  assert_non_null(e);
  fputs("plot sin(x)\n", e);
  fclose(e);
  rc_plot_run_begin();
  assert_int_equal(t_line(f, gnuplot, "new", &p), RC_OK);
  char *note = NULL;
  size_t len = 0;
  FILE *err = open_memstream(&note, &len);
  assert_int_equal(rc_plot_dir_tidy(f->dir, "railcal test", err), 1);
  fclose(err);
  static const char *const ext[] = {"dat", "gp", "png", "svg"};
  for (int k = 0; k < 4; k++) {
    char name[64];
    snprintf(name, sizeof name, "old.%s", ext[k]);
    assert_int_equal(access(fpath(f, name, path), F_OK), -1);
    snprintf(name, sizeof name, "restyled.%s", ext[k]);
    assert_int_equal(access(fpath(f, name, path), F_OK), 0);
    snprintf(name, sizeof name, "new.%s", ext[k]);
    assert_int_equal(access(fpath(f, name, path), F_OK), 0);
  }
  assert_int_equal(access(fpath(f, "mine.gp", path), F_OK), 0);
  assert_has(note, "removed the files (.gp, .dat, .png, .svg) of 1 plot an earlier run");
  assert_has(note, "does not draw: old\n");
  assert_has(note, "/restyled.gp and its plot (.dat, .png, .svg) of an earlier run");
  assert_null(strstr(note, "mine"));
  free(note);
}

/* a gnuplot that does not exist: the message says which package to install */
static void test_gnuplot_missing(void **state) {
  fixture *f = *state;
  char path[RC_P];
  setenv(RC_GNUPLOT_ENV, "/nonexistent/gnuplot", 1);
  assert_false(rc_gnuplot_find(path, sizeof path));
  unsetenv(RC_GNUPLOT_ENV);
  rc_plot p;
  rc_diag diag = {{0}};
  assert_int_equal(rc_plot_begin(&p, f->dir, "x", 640, 480, "x", &diag), RC_OK);
  fputs("plot x\n", p.gp);
  rc_status st = rc_plot_finish(&p, NULL, &diag);
  assert_int_equal(st, RC_ERR_INTERNAL);
  assert_has(diag.msg, "gnuplot-nox");
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_gp_str),
      cmocka_unit_test(test_colors),
      cmocka_unit_test_setup_teardown(test_png_valid, setup, teardown),
      cmocka_unit_test_setup_teardown(test_plot_finish, setup, teardown),
      cmocka_unit_test_setup_teardown(test_plot_write_fails, setup, teardown),
      cmocka_unit_test_setup_teardown(test_plot_keeps_edited, setup, teardown),
      cmocka_unit_test_setup_teardown(test_plot_dir_tidy, setup, teardown),
      cmocka_unit_test_setup_teardown(test_gnuplot_missing, setup, teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

/* test_cli_sim.c - `railcal sim --trace` and `--plot` stopped by Ctrl-C or kill
 * (RAILCAL_TEST_SIGNAL=SIG@STEP: the signal at a known plant step), and the CLI
 * fixture's teardown that every command test relies on. */
#include <signal.h>

#include "util/rc_cli_fixture.h"
#include "util/rc_tmpdir.h"

#define DOWNSHIFT RC_SOURCE_DIR "/params/scenarios/downshift_3_2_supervisor.yaml"

/* SIGINT at step 1000 of the traced downshift (dt = 1e-5 s: t = 0.01 s, 100 trace
 * rows written by then at trace_every 10): exit 130, no summary, one line, and the
 * directory as before: no trace, no temporary; an existing trace is kept as it was */
static void test_trace_interrupted(void **state) {
  rc_fx *fx = *state;
  const char *trace = fx_path(fx, "t.csv");
  const char *before = "an earlier trace\n";
  rc_cmd *c = fx_run_raise(fx, (const char *const[]){"sim", DOWNSHIFT, "--trace", trace, NULL},
                           SIGINT, 1000);
  want_exit(c, 130);
  want_empty_at("stdout", c->out, __FILE__, __LINE__);
  char want[PATH_MAX + 128];
  snprintf(want, sizeof want,
           "railcal sim: interrupted at t = 0.01 s of at most 1 s: nothing written to %s\n",
           trace);
  assert_string_equal(c->err, want);
  char *left = fx_listing(fx->dir);
  assert_string_equal(left, "");
  free(left);

  /* SIGTERM: 143; the trace of an earlier run stays whole */
  fx_write(fx, "t.csv", before);
  c = fx_run_raise(fx, (const char *const[]){"sim", DOWNSHIFT, "--trace", trace, NULL}, SIGTERM,
                   0);
  want_exit(c, 143);
  want_has(c->err, "railcal sim: interrupted at t = 0 s of at most 1 s: nothing written to ");
  left = fx_listing(fx->dir);
  assert_string_equal(left, "t.csv\n");
  free(left);
  char *kept = read_text(trace);
  assert_string_equal(kept, before);
  free(kept);

  /* a signal past the run's end changes nothing: the whole trace, exit 0 */
  c = fx_run_raise(fx, (const char *const[]){"sim", DOWNSHIFT, "--trace", trace, "--quiet", NULL},
                   SIGINT, 100000000);
  want_exit(c, 0);
  char *whole = read_text(trace);
  assert_non_null(whole);
  assert_true(strncmp(whole, "t,phase,", 8) == 0);
  free(whole);

  /* the seam is checked as batch's is */
  setenv("RAILCAL_TEST_SIGNAL", "2", 1);
  c = RUN(fx, "sim", DOWNSHIFT, "--trace", trace);
  unsetenv("RAILCAL_TEST_SIGNAL");
  want_exit(c, 2);
  want_has(c->err, "railcal sim: RAILCAL_TEST_SIGNAL=2: expected SIG@JOB");
}

/* sim --plot DIR stopped in the run: no DIR/trace.csv, and DIR, which sim made, gone */
static void test_plot_dir_interrupted(void **state) {
  rc_fx *fx = *state;
  char dir[PATH_MAX];
  snprintf(dir, sizeof dir, "%s/plots", fx->dir);
  rc_cmd *c =
      fx_run_raise(fx, (const char *const[]){"sim", DOWNSHIFT, "--plot", dir, NULL}, SIGINT, 1000);
  if (c->status == 1 && strstr(c->err, "gnuplot not found")) skip();
  want_exit(c, 130);
  want_has(c->err, "interrupted at t = 0.01 s of at most 1 s: nothing written to ");
  want_has(c->err, "/plots/trace.csv\n");
  char *left = fx_listing(fx->dir);
  assert_string_equal(left, "");
  free(left);
  /* an existing DIR stays (empty, as it was) */
  assert_int_equal(mkdir(dir, 0755), 0);
  c = fx_run_raise(fx, (const char *const[]){"sim", DOWNSHIFT, "--plot", dir, NULL}, SIGINT, 1000);
  want_exit(c, 130);
  left = fx_listing(dir);
  assert_string_equal(left, "");
  free(left);
}

/* the teardown removes the whole fixture directory: nested directories, a
 * database's -wal and -shm, files no test registered; a symbolic link inside is
 * removed, never followed out of it */
static void test_teardown_removes_all(void **state) {
  (void)state;
  void *fx = NULL;
  assert_int_equal(fx_setup(&fx), 0);
  rc_fx *f = fx;
  assert_non_null(f);
  char dir[sizeof f->dir], p[PATH_MAX];
  memcpy(dir, f->dir, sizeof dir); /* a copy: f is freed by the teardown */
  char outside[] = "/tmp/rc_app_outside_XXXXXX";
  assert_non_null(mkdtemp(outside));
  snprintf(p, sizeof p, "%s/keep.txt", outside);
  FILE *k = fopen(p, "w");
  assert_non_null(k);
  assert_int_equal(fclose(k), 0);

  fx_write(f, "registered.yaml", "x: 1\n");
  const char *names[] = {"s.db-wal", "s.db-shm", "d_tuned_history.csv", "rep/plots/a.png",
                         "rep/report.html"};
  snprintf(p, sizeof p, "%s/rep", dir);
  assert_int_equal(mkdir(p, 0755), 0);
  snprintf(p, sizeof p, "%s/rep/plots", dir);
  assert_int_equal(mkdir(p, 0755), 0);
  for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
    snprintf(p, sizeof p, "%s/%s", dir, names[i]);
    FILE *w = fopen(p, "w");
    assert_non_null(w);
    assert_int_equal(fclose(w), 0);
  }
  snprintf(p, sizeof p, "%s/link_out", dir);
  assert_int_equal(symlink(outside, p), 0);

  assert_int_equal(fx_teardown(&fx), 0);
  struct stat sb;
  assert_int_equal(lstat(dir, &sb), -1);
  snprintf(p, sizeof p, "%s/keep.txt", outside);
  assert_int_equal(access(p, F_OK), 0);
  assert_int_equal(rc_rm_tree(outside), 0);
  assert_int_equal(access(outside, F_OK), -1);
  /* a tree that is gone already is removed */
  assert_int_equal(rc_rm_tree(outside), 0);
}

/* a phase of 20 s (no pre-synchronization force until t_max = 20 s) prints as
 * 20000 ms, not 2e+04: the 4 significant digits of the other lines, whole from 10 000 */
static void test_long_phase_whole_ms(void **state) {
  rc_fx *fx = *state;
  rc_cmd *c = RUN(fx, "sim", DOWNSHIFT, "--set", "solver.t_max=20", "--set",
                  "controller.presync.Kp=0", "--set", "controller.presync.Ki=0");
  want_exit(c, 0);
  want_has(c->out, "t_p1                    20000 ms");
  assert_null(strstr(c->out, "e+0"));
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_trace_interrupted, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_plot_dir_interrupted, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_long_phase_whole_ms, fx_setup, fx_teardown),
      cmocka_unit_test(test_teardown_removes_all),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

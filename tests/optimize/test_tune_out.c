/* test_tune_out.c - what a tuning run writes (optimize/rc_tune_out.c): the DCM
 * file parsed back to the same doubles, the overlay loaded back to the same
 * doubles and run by `railcal sim` to the objective's per-sample t_engage bit
 * for bit, the history CSV and the relative base path. The database tables:
 * test_tune_db.c. */
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "batch/rc_batch.h"
#include "optimize/rc_tune.h"
#include "optimize/rc_tune_out.h"
#include "params/rc_spread.h"
#include "params/rc_tune_spec.h"
#include "util/rc_cli_fixture.h"
#include "util/rc_tune_problem.h"

static rc_tune_summary rc_summary(const rc_problem *pb, const double *start) {
  rc_tune_summary s = {.param_file = pb->path,
                       .algorithm = "CRS2_LM+BOBYQA",
                       .status = "done",
                       .reason = "CRS2_LM: maxeval reached (10 evaluations)",
                       .evaluations = 11,
                       .wall = 1.5,
                       .start = start,
                       .tuned = rc_tuned};
  rc_tune_figures f = {.n = 6, .engaged = 6, .objective = 0.2, .mean_t_engage = 0.2,
                       .p95_t_engage = 0.25, .blockout_rate = 0, .blockout_lo = 0,
                       .blockout_hi = 0.39};
  /* every sample ran every state: each tunable identified */
  for (int k = 0; k < RC_TS_COUNT; k++) f.visits[k] = 6;
  s.in_before = s.in_after = s.val_before = s.val_after = f;
  return s;
}

/* ---- a small DCM reader ---- */

typedef struct rc_dcm_value {
  char name[128], langname[128], unit[64];
  double value;
} rc_dcm_value;

/* parse a DCM 2.0 file of FESTWERT blocks; returns the number of values, -1
 * when the file breaks the format */
static int rc_dcm_read(const char *path, rc_dcm_value *out, int max) {
  char *text = read_text(path);
  assert_non_null(text);
  int n = -1;
  bool header = false, in_block = false;
  char *save = NULL;
  for (char *line = strtok_r(text, "\n", &save); line; line = strtok_r(NULL, "\n", &save)) {
    while (*line == ' ' || *line == '\t') line++;
    if (!*line || *line == '*') continue;
    if (!header) {
      if (strcmp(line, "KONSERVIERUNG_FORMAT 2.0") != 0) goto done;
      header = true;
      n = 0;
      continue;
    }
    if (!in_block) {
      if (strncmp(line, "FESTWERT ", 9) != 0 || n == max) {
        n = -1;
        goto done;
      }
      memset(&out[n], 0, sizeof out[n]);
      snprintf(out[n].name, sizeof out[n].name, "%s", line + 9);
      out[n].value = NAN;
      in_block = true;
    } else if (!strncmp(line, "LANGNAME \"", 10)) {
      snprintf(out[n].langname, sizeof out[n].langname, "%.*s", (int)strlen(line + 10) - 1,
               line + 10);
    } else if (!strncmp(line, "EINHEIT_W \"", 11)) {
      snprintf(out[n].unit, sizeof out[n].unit, "%.*s", (int)strlen(line + 11) - 1, line + 11);
    } else if (!strncmp(line, "WERT ", 5)) {
      char *end;
      out[n].value = strtod(line + 5, &end);
      if (*end) {
        n = -1;
        goto done;
      }
    } else if (!strcmp(line, "END")) {
      in_block = false;
      n++;
    } else {
      n = -1;
      goto done;
    }
  }
  if (in_block) n = -1;
done:
  free(text);
  return n;
}

static void test_dcm(void **state) {
  rc_fx *fx = *state;
  rc_problem *pb = rc_problem_load(fx);
  double start[4];
  for (int i = 0; i < 4; i++) start[i] = pb->spec.t[i].start;
  rc_tune_summary sum = rc_summary(pb, start);
  const char *path = fx_path(fx, "tuned.dcm");
  assert_int_equal(rc_tune_write_dcm(path, &pb->spec, &sum, false, &pb->diag), RC_OK);
  char *text = read_text(path);
  assert_int_equal(strncmp(text, "KONSERVIERUNG_FORMAT 2.0\n", 25), 0);
  /* the shortest decimal of each double, as a calibration tool expects */
  assert_non_null(strstr(text, "   WERT 0.0123456789\n"));
  assert_non_null(strstr(text, "   WERT 12345.678901234567\n"));
  free(text);
  rc_dcm_value v[8];
  assert_int_equal(rc_dcm_read(path, v, 8), 4);
  static const char *const names[] = {"controller_presync_Kp", "controller_index_Ki",
                                      "controller_sync_t_ramp", "controller_presync_dx1"};
  static const char *const units[] = {"A/m", "A/(m s)", "s", "m"};
  for (int i = 0; i < 4; i++) {
    assert_string_equal(v[i].name, names[i]);
    assert_string_equal(v[i].langname, rc_param_infos[pb->spec.t[i].id].path);
    assert_string_equal(v[i].unit, units[i]);
    /* the same double */
    assert_memory_equal(&v[i].value, &rc_tuned[i], sizeof(double));
  }
  /* an existing file is replaced only when asked */
  assert_int_equal(rc_tune_write_dcm(path, &pb->spec, &sum, false, &pb->diag), RC_ERR_IO);
  assert_non_null(strstr(pb->diag.msg, "exists"));
  assert_int_equal(rc_tune_write_dcm(path, &pb->spec, &sum, true, &pb->diag), RC_OK);
  char name[64];
  rc_tune_dcm_name("controller.override.I_override", name, sizeof name);
  assert_string_equal(name, "controller_override_I_override");
  rc_problem_free(pb);
}

/* ---- the overlay ---- */

static void test_overlay_loads_back(void **state) {
  rc_fx *fx = *state;
  rc_problem *pb = rc_problem_load(fx);
  double start[4];
  for (int i = 0; i < 4; i++) start[i] = pb->spec.t[i].start;
  rc_tune_summary sum = rc_summary(pb, start);
  /* next to the tuned file, and in a directory of its own */
  char sub[PATH_MAX];
  snprintf(sub, sizeof sub, "%s/out", fx->dir);
  assert_int_equal(mkdir(sub, 0700), 0);
  const char *paths[2] = {fx_path(fx, "tuned.yaml"), fx_path(fx, "out/tuned.yaml")};
  const char *bases[2] = {"base: tune.yaml\n", "base: ../tune.yaml\n"};
  for (int k = 0; k < 2; k++) {
    assert_int_equal(rc_tune_write_overlay(paths[k], &pb->spec, &sum, false, &pb->diag), RC_OK);
    char *text = read_text(paths[k]);
    want_has(text, bases[k]);
    want_has(text, "    Kp: 106.66666666666667   # A/m, bounds [10, 300], start 40\n");
    free(text);
    rc_param_set *got = malloc(sizeof *got);
    assert_non_null(got);
    rc_status st = rc_params_load(paths[k], NULL, 0, got, &pb->diag);
    if (st != RC_OK) print_error("%s\n", pb->diag.msg);
    assert_int_equal(st, RC_OK);
    /* the tuned values bit for bit, everything else as in the tuned file */
    rc_params want = pb->set->p;
    rc_tune_apply(&pb->spec, rc_tuned, &want);
    for (int i = 0; i < RC_PARAM_COUNT; i++) {
      const rc_param_info *info = &rc_param_infos[i];
      if (info->type != RC_PT_REAL) continue;
      double a = rc_param_get(&got->p, (rc_param_id)i, 0);
      double b = rc_param_get(&want, (rc_param_id)i, 0);
      if (memcmp(&a, &b, sizeof a) != 0) {
        print_error("%s: %.17g, expected %.17g\n", info->path, a, b);
        fail();
      }
    }
    free(got);
  }
  assert_int_equal(rc_tune_write_overlay(paths[0], &pb->spec, &sum, false, &pb->diag), RC_ERR_IO);
  unlink(paths[1]);
  fx->n_files--;
  rmdir(sub);
  rc_problem_free(pb);
}

/* a gain no sample of the tuning set exercised (its state never ran): the
 * overlay and the DCM leave it out with a comment, so the base's value stays
 * when the overlay is loaded, as tune's NOT IDENTIFIED line says */
static void test_unidentified_left_out(void **state) {
  rc_fx *fx = *state;
  rc_problem *pb = rc_problem_load(fx);
  double start[4];
  for (int i = 0; i < 4; i++) start[i] = pb->spec.t[i].start;
  rc_tune_summary sum = rc_summary(pb, start);
  /* controller.index.Ki (the second tunable): no sample ran INDEX */
  assert_int_equal(rc_tune_state_of(pb->spec.t[1].id), RC_TS_INDEX);
  sum.in_after.visits[RC_TS_INDEX] = 0;
  const char *yaml = fx_path(fx, "unid.yaml"), *dcm = fx_path(fx, "unid.dcm");
  assert_int_equal(rc_tune_write_overlay(yaml, &pb->spec, &sum, false, &pb->diag), RC_OK);
  assert_int_equal(rc_tune_write_dcm(dcm, &pb->spec, &sum, false, &pb->diag), RC_OK);
  char *text = read_text(yaml);
  want_has(text, "# left out: controller.index.Ki, NOT IDENTIFIED: no sample of the tuning set "
                 "ran INDEX");
  assert_null(strstr(text, "Ki:"));
  assert_null(strstr(text, "index:"));
  want_has(text, "    Kp: 106.66666666666667   # A/m");
  free(text);
  rc_param_set *got = malloc(sizeof *got);
  assert_non_null(got);
  assert_int_equal(rc_params_load(yaml, NULL, 0, got, &pb->diag), RC_OK);
  /* the base's value, not the tuned one; the identified ones tuned */
  double ki = rc_param_get(&got->p, pb->spec.t[1].id, 0);
  double base = rc_param_get(&pb->set->p, pb->spec.t[1].id, 0);
  assert_memory_equal(&ki, &base, sizeof ki);
  assert_true(ki != rc_tuned[1]);
  double kp = rc_param_get(&got->p, pb->spec.t[0].id, 0);
  assert_memory_equal(&kp, &rc_tuned[0], sizeof kp);
  free(got);
  /* the DCM: three values, the comment names the fourth */
  rc_dcm_value v[8];
  assert_int_equal(rc_dcm_read(dcm, v, 8), 3);
  for (int i = 0; i < 3; i++) assert_string_not_equal(v[i].name, "controller_index_Ki");
  text = read_text(dcm);
  want_has(text, "\n* left out: controller.index.Ki, NOT IDENTIFIED");
  free(text);
  rc_problem_free(pb);
}

/* the verdict is in the files: a calibration that failed its validation, or a
 * gain at its bound, does not look like one that passed */
static void test_verdict_in_files(void **state) {
  rc_fx *fx = *state;
  rc_problem *pb = rc_problem_load(fx);
  double start[4], tuned[4];
  for (int i = 0; i < 4; i++) start[i] = pb->spec.t[i].start, tuned[i] = rc_tuned[i];
  rc_tune_summary sum = rc_summary(pb, start);
  const char *yaml = fx_path(fx, "ok.yaml"), *dcm = fx_path(fx, "ok.dcm");
  assert_int_equal(rc_tune_write_overlay(yaml, &pb->spec, &sum, false, &pb->diag), RC_OK);
  assert_int_equal(rc_tune_write_dcm(dcm, &pb->spec, &sum, false, &pb->diag), RC_OK);
  char *y = read_text(yaml), *d = read_text(dcm);
  want_has(y, "\n# validated: every constraint met");
  want_has(d, "\n* validated: every constraint met");
  assert_null(strstr(y, "NOT VALIDATED"));
  free(y), free(d);

  /* v_ring p99 <= 0.3 m/s met on the sample set (0.25), broken on validation
   * (0.31); Kp at its upper bound 300 A/m */
  pb->spec.n_con = 1;
  pb->spec.con[0] = (rc_tune_constraint){.metric = RC_TUNE_M_v_ring, .stat = RC_TUNE_CS_P99,
                                         .bound = 0.3};
  sum.in_after.n_con = sum.val_after.n_con = 1;
  sum.in_after.con_value[0] = 0.25, sum.in_after.con_ok[0] = true;
  sum.val_after.con_value[0] = 0.31, sum.val_after.con_ok[0] = false;
  sum.in_after.con_all_ok = true;
  tuned[0] = 300;
  sum.tuned = tuned;
  yaml = fx_path(fx, "bad.yaml"), dcm = fx_path(fx, "bad.dcm");
  assert_int_equal(rc_tune_write_overlay(yaml, &pb->spec, &sum, false, &pb->diag), RC_OK);
  assert_int_equal(rc_tune_write_dcm(dcm, &pb->spec, &sum, false, &pb->diag), RC_OK);
  y = read_text(yaml), d = read_text(dcm);
  const char *nv = " NOT VALIDATED: the tuned gains meet v_ring p99 <= 300 mm/s on the sample "
                   "set (250 mm/s) but break it on the validation set (310 mm/s)\n";
  char want[256];
  snprintf(want, sizeof want, "\n#%s", nv);
  want_has(y, want);
  snprintf(want, sizeof want, "\n*%s", nv);
  want_has(d, want);
  want_has(y, "\n# at its upper bound: controller.presync.Kp = 300 A/m;");
  want_has(d, "\n* at its upper bound: controller.presync.Kp = 300 A/m;");
  assert_null(strstr(y, "validated: every"));
  free(y), free(d);

  /* none of the gains met the sample set's constraints */
  sum.in_after.con_all_ok = false;
  yaml = fx_path(fx, "infeasible.yaml");
  assert_int_equal(rc_tune_write_overlay(yaml, &pb->spec, &sum, false, &pb->diag), RC_OK);
  y = read_text(yaml);
  want_has(y, "\n# NOT FEASIBLE: the tuned gains break a constraint on the sample set: none of "
              "the 11 evaluated gains met them all\n");
  free(y);
  rc_problem_free(pb);
}

/* tune run in one directory (w1, the tuned file and the overlay named relative
 * to it) writing the overlay into another (out/deep): its base: is relative to
 * the overlay's own directory (../../tune.yaml, not w1's ../tune.yaml), so the
 * overlay loads from a third working directory (w3), as params/ reads base:
 * relative to the including file */
static void test_overlay_from_elsewhere(void **state) {
  rc_fx *fx = *state;
  rc_problem *pb = rc_problem_load(fx);
  double start[4];
  for (int i = 0; i < 4; i++) start[i] = pb->spec.t[i].start;
  rc_tune_summary sum = rc_summary(pb, start);
  sum.param_file = "../tune.yaml"; /* as given in w1 */
  static const char *const dirs[] = {"w1", "w3", "out", "out/deep"};
  char d[4][PATH_MAX], home[PATH_MAX];
  for (int k = 0; k < 4; k++) {
    snprintf(d[k], sizeof d[k], "%s/%s", fx->dir, dirs[k]);
    assert_int_equal(mkdir(d[k], 0700), 0);
  }
  assert_non_null(getcwd(home, sizeof home));
  assert_int_equal(chdir(d[0]), 0);
  rc_status st = rc_tune_write_overlay("../out/deep/t.yaml", &pb->spec, &sum, false, &pb->diag);
  assert_int_equal(chdir(d[1]), 0);
  rc_param_set *got = malloc(sizeof *got);
  assert_non_null(got);
  rc_status ld = st == RC_OK ? rc_params_load("../out/deep/t.yaml", NULL, 0, got, &pb->diag) : st;
  assert_int_equal(chdir(home), 0);
  if (ld != RC_OK) print_error("%s\n", pb->diag.msg);
  assert_int_equal(st, RC_OK);
  assert_int_equal(ld, RC_OK);
  char p[PATH_MAX];
  snprintf(p, sizeof p, "%s/t.yaml", d[3]);
  char *text = read_text(p);
  want_has(text, "\nbase: ../../tune.yaml\n");
  free(text);
  /* the tuned value, and the base's everywhere else */
  double kp = rc_param_get(&got->p, pb->spec.t[0].id, 0);
  assert_memory_equal(&kp, &rc_tuned[0], sizeof kp);
  double m = rc_param_get(&got->p, RC_P_m_sleeve, 0);
  double mb = rc_param_get(&pb->set->p, RC_P_m_sleeve, 0);
  assert_memory_equal(&m, &mb, sizeof m);
  free(got);
  unlink(p);
  for (int k = 3; k >= 0; k--) rmdir(d[k]);
  rc_problem_free(pb);
}

/* `railcal sim tuned.yaml` with sample i's inputs gives the objective's t_engage */
static void test_overlay_sim_reproduces(void **state) {
  rc_fx *fx = *state;
  rc_problem *pb = rc_problem_load(fx);
  double start[4];
  for (int i = 0; i < 4; i++) start[i] = pb->spec.t[i].start;
  double x[4] = {150.25, 30000.5, 0.0125, 0.75e-3};
  rc_tune_summary sum = rc_summary(pb, start);
  sum.tuned = x;
  const char *overlay = fx_path(fx, "tuned.yaml");
  assert_int_equal(rc_tune_write_overlay(overlay, &pb->spec, &sum, false, &pb->diag), RC_OK);
  /* the objective's samples */
  rc_tune_eval *e = NULL;
  assert_int_equal(rc_tune_eval_new(pb->set, &pb->sp, &pb->spec, pb->spec.plan,
                                    (uint64_t)pb->spec.seed, pb->spec.samples, 2, &e, &pb->diag),
                   RC_OK);
  rc_tune_figures fig;
  rc_tune_eval_run(e, x, &fig);
  assert_false(fig.infeasible);
  /* the inputs of each sample, from the overlay as a sweep would draw them */
  rc_param_set *oset = malloc(sizeof *oset);
  rc_spread_set *osp = malloc(sizeof *osp);
  assert_non_null(oset);
  assert_non_null(osp);
  assert_int_equal(rc_params_load(overlay, NULL, 0, oset, &pb->diag), RC_OK);
  assert_int_equal(rc_spread_load(overlay, NULL, 0, oset, osp, &pb->diag), RC_OK);
  assert_int_equal(osp->n, 3);
  rc_batch_ctx ctx;
  assert_int_equal(rc_batch_ctx_init(&ctx, oset, osp, pb->spec.plan, (uint64_t)pb->spec.seed,
                                     (uint64_t)pb->spec.samples, &pb->diag),
                   RC_OK);
  rc_worker *w = rc_worker_new(&ctx);
  assert_non_null(w);
  for (int64_t i = 0; i < pb->spec.samples; i++) {
    rc_sample_row row;
    rc_batch_sample(&ctx, w, (uint64_t)i, &row);
    char sets[3][160];
    const char *argv[12] = {"sim", overlay};
    int argc = 2;
    for (int j = 0; j < osp->n; j++) {
      snprintf(sets[j], sizeof sets[j], "%s=%.17g", osp->s[j].path, row.input[j]);
      argv[argc++] = "--set";
      argv[argc++] = sets[j];
    }
    argv[argc++] = "--json";
    argv[argc] = NULL;
    rc_cmd *c = fx_run(fx, argv);
    want_exit(c, 0);
    const rc_jvalue *r = fx_json(fx, c->out);
    assert_string_equal(jstr(r, "outcome"), rc_outcome_name(rc_tune_eval_outcome(e, i)));
    double t = jnum(r, "t_engage"), want = rc_tune_eval_t_engage(e, i);
    if (memcmp(&t, &want, sizeof t) != 0) {
      print_error("sample %lld: sim gives t_engage %.17g, the objective %.17g\n", (long long)i,
                  t, want);
      fail();
    }
  }
  rc_worker_free(w);
  free(oset);
  free(osp);
  rc_tune_eval_free(e);
  rc_problem_free(pb);
}

static void test_relative_path(void **state) {
  rc_fx *fx = *state;
  char a[PATH_MAX], ab[PATH_MAX], c[PATH_MAX], buf[PATH_MAX];
  snprintf(a, sizeof a, "%s/a", fx->dir);
  snprintf(ab, sizeof ab, "%s/a/b", fx->dir);
  snprintf(c, sizeof c, "%s/c", fx->dir);
  assert_int_equal(mkdir(a, 0700), 0);
  assert_int_equal(mkdir(ab, 0700), 0);
  assert_int_equal(mkdir(c, 0700), 0);
  const char *target = fx_write(fx, "c/x.yaml", "{}\n");
  assert_true(rc_tune_relative_path(ab, target, buf, sizeof buf));
  assert_string_equal(buf, "../../c/x.yaml");
  assert_true(rc_tune_relative_path(fx->dir, target, buf, sizeof buf));
  assert_string_equal(buf, "c/x.yaml");
  assert_true(rc_tune_relative_path(c, target, buf, sizeof buf));
  assert_string_equal(buf, "x.yaml");
  /* the dir does not exist: the absolute path */
  snprintf(a + strlen(a), sizeof a - strlen(a), "/nothing");
  assert_true(rc_tune_relative_path(a, target, buf, sizeof buf));
  assert_true(buf[0] == '/');
  assert_false(rc_tune_relative_path(fx->dir, "/nonexistent/x.yaml", buf, sizeof buf));
  /* only the root in common: absolute */
  assert_true(rc_tune_relative_path("/", target, buf, sizeof buf));
  assert_true(buf[0] == '/');
  assert_true(rc_tune_relative_path(RC_SOURCE_DIR, target, buf, sizeof buf));
  assert_true(buf[0] == '/' || strncmp(buf, "../", 3) == 0);
  unlink(target);
  fx->n_files--;
  rmdir(c);
  rmdir(ab);
  a[strlen(a) - strlen("/nothing")] = '\0';
  rmdir(a);
}

/* ---- the history CSV ---- */

static void test_csv(void **state) {
  rc_fx *fx = *state;
  rc_problem *pb = rc_problem_load(fx);
  const char *path = fx_path(fx, "h.csv");
  rc_tune_csv *c = NULL;
  assert_int_equal(rc_tune_csv_open(path, &pb->spec, false, &c, &pb->diag), RC_OK);
  double x[4] = {0.1, 2, 3, 4};
  rc_optim_point p = {.eval = 1, .stage = 0, .x = x};
  p.f.objective = 0.25;
  p.f.aux[0] = 0.2;
  p.f.aux[1] = NAN;
  p.f.aux[2] = 0;
  assert_int_equal(rc_tune_csv_row(c, &p, "start", &pb->diag), RC_OK);
  p.eval = 2;
  assert_int_equal(rc_tune_csv_row(c, &p, "CRS2_LM", &pb->diag), RC_OK);
  assert_int_equal(rc_tune_csv_close(c, &pb->diag), RC_OK);
  char *text = read_text(path);
  want_same(text,
            "eval,stage,objective,mean_t_engage,p95_t_engage,blockout_rate,violation,"
            "controller.presync.Kp,controller.index.Ki,controller.sync.t_ramp,"
            "controller.presync.dx1\n"
            "1,start,0.25,0.20000000000000001,,0,,0.10000000000000001,2,3,4\n"
            "2,CRS2_LM,0.25,0.20000000000000001,,0,,0.10000000000000001,2,3,4\n",
            "history CSV");
  free(text);
  assert_int_equal(rc_tune_csv_open(path, &pb->spec, false, &c, &pb->diag), RC_ERR_IO);
  assert_null(c);
  assert_int_equal(rc_tune_csv_open(path, &pb->spec, true, &c, &pb->diag), RC_OK);
  assert_int_equal(rc_tune_csv_close(c, &pb->diag), RC_OK);
  rc_problem_free(pb);
}

/* a database where an output goes (a sweep's results.db given as --out by a
 * slip, or one made there while the tune ran): overwrite (--force) does not
 * replace it, the message names it, the file keeps every byte */
static void test_never_a_database(void **state) {
  rc_fx *fx = *state;
  rc_problem *pb = rc_problem_load(fx);
  double start[4];
  for (int i = 0; i < 4; i++) start[i] = pb->spec.t[i].start;
  rc_tune_summary sum = rc_summary(pb, start);
  /* the 16 bytes of the SQLite header and a body */
  static const char db_bytes[] = "SQLite format 3\0the user's sweep";
  const char *path = fx_path(fx, "results.db");
  for (int k = 0; k < 3; k++) {
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(db_bytes, 1, sizeof db_bytes, f), sizeof db_bytes);
    assert_int_equal(fclose(f), 0);
    rc_tune_csv *c = NULL;
    rc_status st = k == 0   ? rc_tune_write_overlay(path, &pb->spec, &sum, true, &pb->diag)
                   : k == 1 ? rc_tune_write_dcm(path, &pb->spec, &sum, true, &pb->diag)
                            : rc_tune_csv_open(path, &pb->spec, true, &c, &pb->diag);
    assert_int_equal(st, RC_ERR_IO);
    assert_null(c);
    want_has(pb->diag.msg, path);
    want_has(pb->diag.msg, "is an SQLite database, which is never overwritten");
    f = fopen(path, "rb");
    assert_non_null(f);
    char got[sizeof db_bytes + 8];
    size_t n = fread(got, 1, sizeof got, f);
    fclose(f);
    assert_int_equal(n, sizeof db_bytes);
    assert_memory_equal(got, db_bytes, sizeof db_bytes);
  }
  /* no temporary file left beside it */
  char tmp[PATH_MAX];
  snprintf(tmp, sizeof tmp, "%s.tmp%ld", path, (long)getpid());
  assert_int_equal(access(tmp, F_OK), -1);
  rc_problem_free(pb);
}

/* the validation's blocking warning as a comment line of both files, beside the
 * verdict (which stays "validated"); none with enforce_blocking false or every
 * sample at blocking_safety >= 1 */
static void test_blocking_in_files(void **state) {
  rc_fx *fx = *state;
  rc_problem *pb = rc_problem_load(fx);
  double start[4];
  for (int i = 0; i < 4; i++) start[i] = pb->spec.t[i].start;
  rc_tune_summary sum = rc_summary(pb, start);
  /* 6 validation samples at 0.5534 .. 1.25: some below 1 */
  sum.val_after.enforce_blocking = true;
  sum.val_after.blocking = rc_blocking_range_empty();
  const double bs[6] = {0.9, 0.5534, 1.25, NAN, 0.7, 1.0};
  for (int i = 0; i < 6; i++) rc_blocking_range_add(&sum.val_after.blocking, bs[i]);
  const char *yaml = fx_path(fx, "b.yaml"), *dcm = fx_path(fx, "b.dcm");
  assert_int_equal(rc_tune_write_overlay(yaml, &pb->spec, &sum, false, &pb->diag), RC_OK);
  assert_int_equal(rc_tune_write_dcm(dcm, &pb->spec, &sum, false, &pb->diag), RC_OK);
  char *y = read_text(yaml), *d = read_text(dcm);
  const char *w = " validation of the tuned gains: warning: blocking_safety T_c/T_I < 1 in "
                  "some of 5 samples (0.5534 .. 1.25): there the ring cannot block";
  char want[256];
  snprintf(want, sizeof want, "\n#%s", w);
  want_has(y, want);
  snprintf(want, sizeof want, "\n*%s", w);
  want_has(d, want);
  want_has(y, "\n# validated: every constraint met");
  free(y), free(d);
  /* enforce_blocking false: no line */
  sum.val_after.enforce_blocking = false;
  yaml = fx_path(fx, "f.yaml"), dcm = fx_path(fx, "f.dcm");
  assert_int_equal(rc_tune_write_overlay(yaml, &pb->spec, &sum, false, &pb->diag), RC_OK);
  assert_int_equal(rc_tune_write_dcm(dcm, &pb->spec, &sum, false, &pb->diag), RC_OK);
  y = read_text(yaml), d = read_text(dcm);
  assert_null(strstr(y, "blocking_safety"));
  assert_null(strstr(d, "blocking_safety"));
  free(y), free(d);
  rc_problem_free(pb);
}

/* a file of a few bytes at path */
static void touch(const char *path) {
  FILE *f = fopen(path, "w");
  assert_non_null(f);
  fputs("eval,stage\n", f);
  assert_int_equal(fclose(f), 0);
}

static bool exists(const char *path) {
  struct stat sb;
  return lstat(path, &sb) == 0;
}

/* the temporaries of a killed tune go, a live one's stay: a forked child
 * stands for the tune, its pid in the name; while it lives its file is kept,
 * once it is killed and reaped (kill(pid, 0): ESRCH) the next writer of the
 * same name removes it. Our own, another name's and a non-number are kept */
static void test_stale_temporaries(void **state) {
  rc_fx *fx = *state;
  const char *hist = fx_path(fx, "h.csv");
  pid_t child = fork();
  assert_true(child >= 0);
  if (child == 0) {
    pause();
    _exit(0);
  }
  char theirs[PATH_MAX], mine[PATH_MAX], other[PATH_MAX], odd[PATH_MAX];
  snprintf(theirs, sizeof theirs, "%s.tmp%ld", hist, (long)child);
  snprintf(mine, sizeof mine, "%s.tmp%ld", hist, (long)getpid());
  snprintf(other, sizeof other, "%s.tmp%ld", fx_path(fx, "g.csv"), (long)child);
  snprintf(odd, sizeof odd, "%s.tmp%ldx", hist, (long)child);
  const char *all[4] = {theirs, mine, other, odd};
  for (int k = 0; k < 4; k++) touch(all[k]);
  /* alive: kept */
  assert_int_equal(rc_tune_remove_stale_tmp(hist), 0);
  assert_true(exists(theirs));
  /* killed and reaped: the history writer of h.csv removes it first */
  assert_int_equal(kill(child, SIGKILL), 0);
  int status = 0;
  assert_int_equal(waitpid(child, &status, 0), child);
  assert_true(WIFSIGNALED(status));
  rc_problem *pb = rc_problem_load(fx);
  rc_tune_csv *c = NULL;
  assert_int_equal(rc_tune_csv_open(hist, &pb->spec, false, &c, &pb->diag), RC_OK);
  assert_false(exists(theirs));
  assert_true(exists(other));
  assert_true(exists(odd));
  rc_tune_csv_discard(c);
  /* the discard removed our own temporary (the one the writer opened) */
  assert_false(exists(mine));
  /* and an explicit sweep finds nothing more */
  assert_int_equal(rc_tune_remove_stale_tmp(hist), 0);
  rc_problem_free(pb);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_dcm, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_overlay_loads_back, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_overlay_sim_reproduces, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_verdict_in_files, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_unidentified_left_out, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_overlay_from_elsewhere, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_relative_path, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_csv, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_never_a_database, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_blocking_in_files, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_stale_temporaries, fx_setup, fx_teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

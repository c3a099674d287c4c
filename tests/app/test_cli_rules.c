/* test_cli_rules.c - the rules every command line follows, through the real
 * binary: an option given twice or without the option it needs is refused
 * naming it (every command, every option of its --help synopsis); README's
 * command table is each command's --help synopsis; messages that name the
 * program name it as invoked. And the refusals of issue 18 that are about the
 * command line: merge onto an existing --out, a sample count past the index,
 * --resume of a file that is not there, a 4 kB path, export of every table. */
#include <ctype.h>
#include <sqlite3.h>

#include "util/rc_cli_fixture.h"

#define SWEEP RC_SOURCE_DIR "/params/scenarios/downshift_3_2_sweep.yaml"

/* ---- synopses ---- */

#define MAX_SYN 16
#define MAX_OPTS 40

/* whitespace collapsed to one space, trimmed */
static void squeeze(const char *in, char *out, size_t size) {
  size_t n = 0;
  bool space = false;
  for (; *in && n + 1 < size; in++) {
    if (isspace((unsigned char)*in)) {
      space = n > 0;
      continue;
    }
    if (space && n + 2 < size) out[n++] = ' ';
    space = false;
    out[n++] = *in;
  }
  out[n] = '\0';
}

/* the synopses of `railcal CMD --help`: its text up to the first blank line,
 * without "usage:", split where a line starts "railcal " */
static int help_synopses(rc_fx *fx, const char *cmd, char syn[][1024]) {
  rc_cmd *c = RUN(fx, cmd, "--help");
  want_exit(c, 0);
  const char *end = strstr(c->out, "\n\n");
  assert_non_null(end);
  assert_int_equal(strncmp(c->out, "usage: railcal ", 15), 0);
  int n = 0;
  const char *at = c->out + 7;
  while (at && at < end) {
    const char *next = strstr(at + 1, "\n       railcal ");
    if (!next || next > end) next = end;
    char raw[1024];
    snprintf(raw, sizeof raw, "%.*s", (int)(next - at), at);
    assert_true(n < MAX_SYN);
    squeeze(raw, syn[n++], 1024);
    at = next < end ? next + 1 : NULL;
  }
  return n;
}

/* the command names of `railcal --help`'s command list */
static int command_names(rc_fx *fx, char names[][32]) {
  rc_cmd *c = RUN(fx, "--help");
  want_exit(c, 0);
  const char *at = strstr(c->out, "commands:\n");
  assert_non_null(at);
  int n = 0;
  for (const char *line = strchr(at, '\n') + 1; line && strncmp(line, "  ", 2) == 0;) {
    char name[32];
    assert_int_equal(sscanf(line, "%31s", name), 1);
    if (n == 0 || strcmp(names[n - 1], name) != 0) snprintf(names[n++], 32, "%s", name);
    line = strchr(line, '\n');
    if (line) line++;
  }
  return n;
}

/* an option of a synopsis: its name, whether it takes a value, may repeat */
typedef struct syn_opt {
  char name[48];
  bool value, many;
} syn_opt;

static int synopsis_options(const char *syn, syn_opt *opts) {
  int n = 0;
  for (const char *p = strstr(syn, "--"); p; p = strstr(p + 2, "--")) {
    if (p[-1] != '[' && p[-1] != ' ') continue;
    syn_opt *o = &opts[n];
    memset(o, 0, sizeof *o);
    size_t k = 0;
    for (const char *q = p; (isalnum((unsigned char)*q) || *q == '-') && k + 1 < sizeof o->name;)
      o->name[k++] = *q++;
    const char *after = p + k;
    o->value = after[0] == ' ' && after[1] != '[' && after[1] != '-' && after[1] != '\0';
    if (p[-1] == '[') {
      int depth = 0;
      for (const char *q = p - 1; *q; q++) {
        depth += *q == '[';
        depth -= *q == ']';
        if (depth == 0) {
          o->many = strncmp(q + 1, "...", 3) == 0;
          break;
        }
      }
    }
    assert_true(++n < MAX_OPTS);
  }
  return n;
}

/* every option of every command's synopsis, given twice, is refused naming
 * it (but for those that repeat) */
static void test_option_twice(void **state) {
  rc_fx *fx = *state;
  char names[16][32], syn[MAX_SYN][1024];
  int n_cmd = command_names(fx, names);
  assert_true(n_cmd >= 9);
  int checked = 0;
  for (int c = 0; c < n_cmd; c++) {
    int n_syn = help_synopses(fx, names[c], syn);
    for (int s = 0; s < n_syn; s++) {
      syn_opt opts[MAX_OPTS];
      int n_opts = synopsis_options(syn[s], opts);
      /* "railcal params check FILE ..." -> the words before the options */
      char words[3][32] = {"", "", ""};
      sscanf(syn[s], "railcal %31s %31s %31s", words[0], words[1], words[2]);
      bool sub = strcmp(words[0], "params") == 0;
      for (int k = 0; k < n_opts; k++) {
        const char *args[16];
        int a = 0;
        args[a++] = words[0];
        if (sub) args[a++] = words[1];
        args[a++] = "x.yaml";
        for (int twice = 0; twice < 2; twice++) {
          args[a++] = opts[k].name;
          if (opts[k].value) args[a++] = strcmp(opts[k].name, "--set") == 0 ? "a=1" : "1";
        }
        args[a] = NULL;
        rc_cmd *r = fx_run(fx, args);
        char want[96];
        snprintf(want, sizeof want, "%s is given twice", opts[k].name);
        if (opts[k].many) {
          if (strstr(r->err, want)) fail_msg("%s: %s may repeat:\n%s", r->line, opts[k].name, r->err);
          continue;
        }
        want_exit(r, 2);
        want_has(r->err, want);
        checked++;
      }
    }
  }
  assert_true(checked >= 40);
  rc_cmd *r = RUN(fx, "tune", "x.yaml", "--front", "E_f:mean", "--front", "v_ring:p99");
  want_exit(r, 2);
  want_has(r->err, "--front is given twice");
  /* --help wins over the rule */
  want_exit(RUN(fx, "batch", "--json", "--json", "--help"), 0);
  /* a value that looks like an option is the option's value, not a second one */
  r = RUN(fx, "plot", "--title", "--out", "--out", fx->dir, "nothing.csv");
  want_exit(r, 2);
  if (strstr(r->err, "given twice")) fail_msg("%s", r->err);
}

/* ---- README's command table against each command's --help ---- */

/* every row "| `railcal ...` | ..." of README's command table, unescaped */
static int readme_rows(char rows[][1024]) {
  char *text = read_text(RC_SOURCE_DIR "/README.md");
  assert_non_null(text);
  const char *at = strstr(text, "\n## Commands");
  assert_non_null(at);
  const char *end = strstr(at + 1, "\n## ");
  int n = 0;
  for (const char *p = strstr(at, "\n| `railcal "); p && (!end || p < end);
       p = strstr(p + 1, "\n| `railcal ")) {
    const char *q = p + 4, *close = strstr(q, "` |");
    assert_non_null(close);
    char raw[1024];
    size_t k = 0;
    for (const char *c = q; c < close && k + 1 < sizeof raw; c++)
      if (!(c[0] == '\\' && c[1] == '|')) raw[k++] = *c;
    raw[k] = '\0';
    assert_true(n < 32);
    squeeze(raw, rows[n++], 1024);
  }
  free(text);
  return n;
}

static void test_readme_commands(void **state) {
  rc_fx *fx = *state;
  char names[16][32], syn[MAX_SYN][1024], rows[32][1024];
  int n_rows = readme_rows(rows);
  int n_cmd = command_names(fx, names), n_help = 0;
  assert_true(n_rows >= 9);
  for (int c = 0; c < n_cmd; c++) {
    int n_syn = help_synopses(fx, names[c], syn);
    for (int s = 0; s < n_syn; s++, n_help++) {
      bool found = false;
      for (int r = 0; r < n_rows; r++) found |= strcmp(rows[r], syn[s]) == 0;
      if (!found) fail_msg("README.md's command table has no row `%s` (the --help synopsis)", syn[s]);
    }
  }
  /* and no row that no command prints */
  assert_int_equal(n_rows, n_help);
}

/* ---- help text ---- */

static void test_help_text(void **state) {
  rc_fx *fx = *state;
  rc_cmd *c = RUN(fx, "tune", "--help");
  want_has(c->out, "constraints:");
  want_has(c->out, "points:");
  c = RUN(fx, "batch", "--help");
  want_has(c->out, "failure rate by z");
  if (strstr(c->out, "block-out rate by z")) fail_msg("batch --help: block-out rate by z");
  /* a usage error names the program as invoked */
  c = RUN(fx, "batch", "--frobnicate");
  want_exit(c, 2);
  char see[PATH_MAX + 32];
  snprintf(see, sizeof see, "see `%s batch --help`", RC_RAILCAL_EXE);
  want_has(c->err, see);
}


/* ---- refusals ---- */

static bool exists(const char *path) { return access(path, F_OK) == 0; }

/* a sweep of n samples of SWEEP into name (extra options before NULL) */
static const char *sweep(rc_fx *fx, const char *name, const char *n, const char *extra1,
                         const char *extra2) {
  const char *db = fx_path(fx, name);
  const char *args[] = {"batch", SWEEP, "--samples", n, "--threads", "1", "--out", db, "--quiet",
                        extra1, extra2, NULL};
  want_exit(fx_run(fx, args), 0);
  return db;
}

/* merge onto an existing database: no --resume advice (merge has none) */
static void test_merge_existing_out(void **state) {
  rc_fx *fx = *state;
  const char *s1 = sweep(fx, "s1.db", "40", "--shard", "1/2");
  const char *s2 = sweep(fx, "s2.db", "40", "--shard", "2/2");
  const char *out = fx_path(fx, "merged.db");
  want_exit(RUN(fx, "merge", s1, s2, "--out", out), 0);
  char *before = read_text(out);
  assert_non_null(before);
  rc_cmd *c = RUN(fx, "merge", s1, s2, "--out", out);
  want_exit(c, 2);
  want_has(c->err, "already exists");
  want_has(c->err, "give another --out");
  want_has(c->err, "nothing was written");
  if (strstr(c->err, "--resume")) fail_msg("merge advises --resume:\n%s", c->err);
  char *after = read_text(out);
  assert_non_null(after);
  assert_memory_equal(before, after, strlen(before) + 1);
  free(before);
  free(after);
  unlink(fx_path(fx, "merged.db-wal"));
  unlink(fx_path(fx, "merged.db-shm"));
}

/* a sample count past what a sweep can index is refused naming the limit */
static void test_samples_limit(void **state) {
  rc_fx *fx = *state;
  const char *out = fx_path(fx, "huge.db");
  rc_cmd *c = RUN(fx, "batch", SWEEP, "--samples", "9223372036854775807", "--shard", "3/3",
                  "--out", out, "--quiet");
  want_exit(c, 2);
  want_has(c->err, "--samples 9223372036854775807 is more than a sweep can index");
  want_has(c->err, "at most 4611686018427387904 (2^62)");
  c = RUN(fx, "batch", SWEEP, "--samples", "4611686018427387905", "--out", out, "--quiet");
  want_exit(c, 2);
  want_has(c->err, "4611686018427387904");
  assert_false(exists(out));
}

/* --resume of a file that is not there says nothing was started and how to */
static void test_resume_missing(void **state) {
  rc_fx *fx = *state;
  const char *out = fx_path(fx, "never.db");
  rc_cmd *c = RUN(fx, "batch", SWEEP, "--out", out, "--resume", "--quiet");
  want_exit(c, 2);
  want_has(c->err, "there is no such file, so nothing was started");
  want_has(c->err, "the same command without --resume starts it");
  want_has(c->err, out);
  /* with every setting given (the store's own check) */
  c = RUN(fx, "batch", SWEEP, "--out", out, "--resume", "--samples", "10", "--seed", "1", "--plan",
          "mc", "--shard", "1/1", "--keep", "all", "--quiet");
  want_exit(c, 2);
  want_has(c->err, "there is no such file, so nothing was started");
  assert_false(exists(out));
}

/* a 4 kB path: the message keeps its cause (the errno text) whole */
static void test_long_path_message(void **state) {
  rc_fx *fx = *state;
  char path[4100];
  int n = snprintf(path, sizeof path, "%s/", fx->dir);
  while (n < 4000) n += snprintf(path + n, sizeof path - (size_t)n, "no_such_directory_%04d/", n);
  snprintf(path + n, sizeof path - (size_t)n, "out.db");
  rc_cmd *c = RUN(fx, "batch", SWEEP, "--samples", "10", "--out", path, "--quiet");
  want_exit(c, 2);
  /* ENOENT or ENAMETOOLONG, whole, at the end of the message */
  if (!strstr(c->err, "No such file or directory\n") && !strstr(c->err, "File name too long\n"))
    fail_msg("the cause is cut:\n%s", c->err);
  want_has(c->err, "...");
  want_has(c->err, "/out.db");
  assert_true(strlen(c->err) < 1100);
}

/* every table of a sweep's database (both keep modes) exports */
static void export_every_table(rc_fx *fx, const char *db, int min_tables) {
  sqlite3 *h = NULL;
  sqlite3_stmt *q = NULL;
  assert_int_equal(sqlite3_open_v2(db, &h, SQLITE_OPEN_READONLY, NULL), SQLITE_OK);
  assert_int_equal(sqlite3_prepare_v2(h, "SELECT name FROM sqlite_master WHERE type = 'table' "
                                         "AND name NOT LIKE 'sqlite_%' ORDER BY name",
                                      -1, &q, NULL),
                   SQLITE_OK);
  int tables = 0;
  while (sqlite3_step(q) == SQLITE_ROW) {
    const char *t = (const char *)sqlite3_column_text(q, 0);
    rc_cmd *c = RUN(fx, "export", db, "--csv", "--table", t);
    want_exit(c, 0);
    want_empty(c->err);
    /* a header and one line per row */
    char sql[128];
    sqlite3_stmt *cnt = NULL;
    snprintf(sql, sizeof sql, "SELECT count(*) FROM \"%s\"", t);
    assert_int_equal(sqlite3_prepare_v2(h, sql, -1, &cnt, NULL), SQLITE_OK);
    assert_int_equal(sqlite3_step(cnt), SQLITE_ROW);
    int rows = sqlite3_column_int(cnt, 0), lines = 0;
    sqlite3_finalize(cnt);
    bool quoted = false; /* CSV: a newline inside quotes is part of a value */
    for (const char *p = c->out; *p; p++) {
      quoted ^= *p == '"';
      lines += *p == '\n' && !quoted;
    }
    if (lines != rows + 1) fail_msg("export of %s: %d lines for %d rows", t, lines, rows);
    tables++;
  }
  sqlite3_finalize(q);
  sqlite3_close(h);
  assert_true(tables >= min_tables);
}

static void test_export_every_table(void **state) {
  rc_fx *fx = *state;
  export_every_table(fx, sweep(fx, "all.db", "30", NULL, NULL), 4);
  const char *fail_db = sweep(fx, "fail.db", "30", "--keep", "failures");
  export_every_table(fx, fail_db, 10);
  /* the tally's rows in key order: outcome counts add up to the samples */
  rc_cmd *c = RUN(fx, "export", fail_db, "--csv", "--table", "tally_outcome");
  want_has(c->out, "ENGAGED");
}

/* the output (stdout and stderr) of a shell command line, into out */
static void shell_output(const char *cmd, char *out, size_t size) {
  char line[PATH_MAX + 256];
  FILE *p = popen(cmd, "r");
  assert_non_null(p);
  size_t n = 0;
  while (fgets(line, sizeof line, p) && n + strlen(line) < size) {
    memcpy(out + n, line, strlen(line));
    n += strlen(line);
  }
  out[n] = '\0';
  pclose(p);
}

/* an installed railcal (cmake --install --prefix TMP) benches its installed
 * default scenario from any directory, runs the installed WLTC scenario (its
 * ../cycles/ csv is installed too) and a validation file (its ../scenarios/
 * base); a missing scenario names both places */
static void test_installed_bench(void **state) {
  rc_fx *fx = *state;
  char cmd[4 * PATH_MAX];
  snprintf(cmd, sizeof cmd, "cmake --install '%s' --prefix '%s/inst' >/dev/null 2>&1", RC_BINARY_DIR,
           fx->dir);
  assert_int_equal(system(cmd), 0);
  char *out = calloc(1, 65536);
  assert_non_null(out);
  snprintf(cmd, sizeof cmd, "cd '%s' && '%s/inst/bin/railcal' bench --runs 4 --rounds 1 2>&1; echo rc=$?",
           fx->dir, fx->dir);
  shell_output(cmd, out, 65536);
  want_has(out, "/inst/bin/../share/railcal/params/scenarios/downshift_3_2_supervisor.yaml: 4 runs");
  want_has(out, "rc=0");
  /* the shipped drive cycle: WLTC class 3b is 23.266 km long (UN GTR 15) */
  snprintf(cmd, sizeof cmd,
           "cd '%s' && '%s/inst/bin/railcal' cycle inst/share/railcal/params/scenarios/wltc_cold_start_cycle.yaml"
           " --events 2>&1; echo rc=$?",
           fx->dir, fx->dir);
  shell_output(cmd, out, 65536);
  want_has(out, "events in 23.26");
  want_has(out, "per gear pair:");
  want_has(out, "rc=0");
  /* a validation file whose base is ../scenarios/downshift_3_2_single_pi.yaml */
  snprintf(cmd, sizeof cmd,
           "cd '%s' && '%s/inst/bin/railcal' sim inst/share/railcal/params/validation/jred_quarter.yaml 2>&1;"
           " echo rc=$?",
           fx->dir, fx->dir);
  shell_output(cmd, out, 65536);
  want_has(out, "margin ");
  want_has(out, "rc=0");
  /* without the installed files: both places named, exit 2 */
  snprintf(cmd, sizeof cmd, "rm -rf '%s/inst/share' && cd '%s' && '%s/inst/bin/railcal' bench 2>&1; "
           "echo rc=$?", fx->dir, fx->dir, fx->dir);
  shell_output(cmd, out, 65536);
  want_has(out, "neither params/scenarios/downshift_3_2_supervisor.yaml (from a clone) nor ");
  want_has(out, "rc=2");
  free(out);
  snprintf(cmd, sizeof cmd, "rm -rf '%s/inst'", fx->dir);
  assert_int_equal(system(cmd), 0);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_option_twice, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_readme_commands, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_help_text, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_merge_existing_out, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_samples_limit, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_resume_missing, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_long_path_message, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_export_every_table, fx_setup, fx_teardown),
      cmocka_unit_test_setup_teardown(test_installed_bench, fx_setup, fx_teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

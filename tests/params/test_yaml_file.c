/* test_yaml_file.c - parameter files and the base chain (params/rc_yaml_file.c):
 * YAML syntax errors, the order of a base chain and its errors, the input
 * limits. */
#include <string.h>

#include "params/rc_params.h"
#include "params/rc_units.h"
#include "rc_test_files.h"

static void test_syntax_error(void **state) {
  rc_tmp *t = *state;
  char where[PATH_MAX + 64];
  assert_int_equal(rc_tmp_load(t, "bad.yaml", "solver:\n  dt: [1, 2\n  t_max: 1\n", NULL, 0),
                   RC_ERR_SYNTAX);
  snprintf(where, sizeof where, "%s/bad.yaml:3:", t->dir);
  assert_starts(t->diag.msg, where);
  assert_has(t->diag.msg, "YAML syntax error");
  assert_int_equal(rc_tmp_load(t, "bad2.yaml", "solver:\n  dt: 1\n   t_max: 2\n", NULL, 0),
                   RC_ERR_SYNTAX);
  snprintf(where, sizeof where, "%s/bad2.yaml:3:", t->dir);
  assert_starts(t->diag.msg, where);
  assert_int_equal(rc_tmp_load(t, "two.yaml", "solver: {}\n---\nsolver: {}\n", NULL, 0),
                   RC_ERR_SYNTAX);
  assert_has(t->diag.msg, "more than one YAML document");
  assert_int_equal(rc_tmp_load(t, "list.yaml", "- 1\n- 2\n", NULL, 0), RC_ERR_VALUE);
  snprintf(where, sizeof where, "%s/list.yaml:1: the file is not a mapping", t->dir);
  assert_starts(t->diag.msg, where);
  /* an empty file (or one of comments only, or a bare null) is said to be empty,
   * not blamed for its first missing required key */
  const char *empty[] = {"", "# nothing\n\n", "~\n"};
  for (int k = 0; k < 3; k++) {
    assert_int_equal(rc_tmp_load(t, "empty.yaml", empty[k], NULL, 0), RC_ERR_MISSING);
    snprintf(where, sizeof where, "%s/empty.yaml:1: the file is empty; expected a parameter file",
             t->dir);
    assert_starts(t->diag.msg, where);
    assert_null(strstr(t->diag.msg, "missing required"));
  }
}

static void test_base_chain_order(void **state) {
  rc_tmp *t = *state;
  char text[PATH_MAX + 200];
  snprintf(text, sizeof text, "base: %s\nsynchronizer:\n  m_fork: 0.4\n  m_sleeve: 0.25\n",
           t->thesis);
  const char *grand = rc_tmp_write(t, "grand.yaml", text);
  rc_tmp_write(t, "sub/parent.yaml",
               "base: ../grand.yaml\nsynchronizer:\n  m_sleeve: 0.26\n  J_ring: 6e-5\n");
  const char *child = rc_tmp_write(t, "sub/child.yaml",
                                   "# the child\nbase: parent.yaml\nsynchronizer:\n  J_ring: 7e-5\n"
                                   "gearbox:\n  ratio: {2: 2.5}\n");
  rc_status st = rc_params_load(
      child, RC_OVERRIDES("synchronizer.k_spring=90", "synchronizer.k_spring=95 N/m"), t->set,
      &t->diag);
  if (st != RC_OK) print_error("%s\n", t->diag.msg);
  assert_int_equal(st, RC_OK);
  const rc_param_set *s = t->set;
  assert_int_equal(s->n_files, 4);
  assert_string_equal(s->files[0], child);
  assert_has(s->files[1], "sub/parent.yaml");
  /* "sub/" + "../grand.yaml", normalized (lexically) */
  assert_string_equal(s->files[2], grand);
  assert_string_equal(s->files[3], t->thesis);
  assert_true(s->p.m_fork == 0.4 && s->p.m_sleeve == 0.26 && s->p.J_ring == 7e-5);
  assert_true(s->p.k_spring == 95 && s->p.x_ring == 2.5e-3);
  /* a partial map on top of the base */
  assert_true(s->p.ratio[RC_GEAR_2] == 2.5 && s->p.ratio[RC_GEAR_3] == 1.41);
  assert_string_equal(s->origin.file[RC_P_J_ring], child);
  assert_int_equal(s->origin.line[RC_P_J_ring], 4);
  assert_string_equal(s->origin.file[RC_P_m_sleeve], s->files[1]);
  assert_string_equal(s->origin.file[RC_P_m_fork], s->files[2]);
  assert_string_equal(s->origin.file[RC_P_x_ring], t->thesis);
  assert_string_equal(s->origin.file[RC_P_k_spring], "--set");
  assert_int_equal(s->origin.line[RC_P_k_spring], 0);
  (void)grand;
}

static void test_base_errors(void **state) {
  rc_tmp *t = *state;
  char where[PATH_MAX + 100];
  /* a cycle */
  rc_tmp_write(t, "a.yaml", "base: b.yaml\n");
  rc_tmp_write(t, "b.yaml", "solver: {}\nbase: a.yaml\n");
  assert_int_equal(rc_params_load(t->paths[t->n - 2], NULL, 0, t->set, &t->diag), RC_ERR_VALUE);
  assert_starts(t->diag.msg, rc_where(t, "b.yaml", 2, "base", where, sizeof where));
  assert_has(t->diag.msg, "a cycle");
  /* a missing base */
  load_fails(t, "solver: {}\nbase: nowhere.yaml\n", RC_ERR_IO, 2, "base", "nowhere.yaml");
  /* the base's path as joined and normalized (lexically): DIR/nowhere.yaml, no "sub/.." */
  char want[PATH_MAX + 32];
  snprintf(want, sizeof want, "cannot open \"%s/nowhere.yaml\"", t->dir);
  load_fails(t, "base: ./sub/../nowhere.yaml\n", RC_ERR_IO, 1, "base", want);
  /* a chain longer than 8 files */
  for (int i = 0; i < 9; i++) {
    char name[32], text[64];
    snprintf(name, sizeof name, "c%d.yaml", i);
    snprintf(text, sizeof text, "base: c%d.yaml\n", i + 1);
    rc_tmp_write(t, name, text);
  }
  rc_tmp_write(t, "c9.yaml", "solver: {}\n");
  char first[PATH_MAX];
  snprintf(first, sizeof first, "%s/c0.yaml", t->dir);
  assert_int_equal(rc_params_load(first, NULL, 0, t->set, &t->diag), RC_ERR_VALUE);
  assert_starts(t->diag.msg, rc_where(t, "c7.yaml", 1, "base", where, sizeof where));
  assert_has(t->diag.msg, "longer than 8 files");
  /* a chain of exactly 8 files is fine as far as the chain goes */
  snprintf(first, sizeof first, "%s/c2.yaml", t->dir);
  assert_int_equal(rc_params_load(first, NULL, 0, t->set, &t->diag), RC_ERR_MISSING);
  assert_int_equal(t->set->n_files, 8);
  /* a file that does not exist */
  assert_int_equal(rc_params_load("/nonexistent/x.yaml", NULL, 0, t->set, &t->diag), RC_ERR_IO);
  assert_starts(t->diag.msg, "/nonexistent/x.yaml: cannot open");
  /* base must name a file */
  load_fails(t, "base: [a, b]\n", RC_ERR_VALUE, 1, "base", "not a file name");
}

/* the limits checked before libyaml: nesting, file size, keys per mapping; a
 * directory as the file or as base: */
static void test_input_limits(void **state) {
  rc_tmp *t = *state;
  char text[8192], where[PATH_MAX + 100];
  size_t n = 0;
  /* 65 open flow collections below solver: (one block level) at line 2 */
  n = (size_t)snprintf(text, sizeof text, "# deep\nsolver: ");
  for (int i = 0; i < RC_NEST_MAX; i++) text[n++] = '[';
  text[n] = '\0';
  assert_int_equal(rc_tmp_load(t, "deep.yaml", text, NULL, 0), RC_ERR_SYNTAX);
  snprintf(where, sizeof where, "%s/deep.yaml:2: nested deeper than 64 levels; expected", t->dir);
  assert_starts(t->diag.msg, where);
  /* 64 levels in all are not refused for their depth (but are no solver values) */
  text[n - 1] = '\0';
  assert_int_not_equal(rc_tmp_load(t, "deep63.yaml", text, NULL, 0), RC_OK);
  assert_true(strstr(t->diag.msg, "nested deeper") == NULL);
  /* 65 block levels: a: under a: under a: ..., the 65th at line 65 */
  n = 0;
  for (int i = 0; i < RC_NEST_MAX + 1; i++)
    n += (size_t)snprintf(text + n, sizeof text - n, "%*sa:\n", i, "");
  assert_int_equal(rc_tmp_load(t, "block.yaml", text, NULL, 0), RC_ERR_SYNTAX);
  snprintf(where, sizeof where, "%s/block.yaml:65: nested deeper than 64", t->dir);
  assert_starts(t->diag.msg, where);
  /* "- " entries nest too: 65 of them on one line */
  n = (size_t)snprintf(text, sizeof text, "solver:\n  ");
  for (int i = 0; i < RC_NEST_MAX; i++) n += (size_t)snprintf(text + n, sizeof text - n, "- ");
  snprintf(text + n, sizeof text - n, "x\n");
  assert_int_equal(rc_tmp_load(t, "dash.yaml", text, NULL, 0), RC_ERR_SYNTAX);
  snprintf(where, sizeof where, "%s/dash.yaml:2: nested deeper", t->dir);
  assert_starts(t->diag.msg, where);
  /* brackets in comments, quoted strings and plain scalars do not count */
  n = (size_t)snprintf(text, sizeof text, "base: %s\n# ", t->thesis);
  for (int i = 0; i < 100; i++) text[n++] = '[';
  n += (size_t)snprintf(text + n, sizeof text - n, "\nsolver:\n  dt: 1.0e-5 # {{{{{{{{{{{{\n  \"");
  for (int i = 0; i < 100; i++) text[n++] = '{';
  snprintf(text + n, sizeof text - n, "\": 1\n");
  assert_int_equal(rc_tmp_load(t, "quoted.yaml", text, NULL, 0), RC_ERR_KEY);
  assert_has(t->diag.msg, "unknown key");
  assert_true(strstr(t->diag.msg, "nested deeper") == NULL);
  /* a file larger than 1 MiB: comments */
  char *big = malloc(RC_FILE_BYTES_MAX + 64);
  assert_non_null(big);
  n = (size_t)snprintf(big, 64, "solver: {}\n");
  while (n <= RC_FILE_BYTES_MAX) n += (size_t)snprintf(big + n, 64, "# padding padding\n");
  assert_int_equal(rc_tmp_load(t, "big.yaml", big, NULL, 0), RC_ERR_VALUE);
  snprintf(where, sizeof where, "%s/big.yaml: the file is larger than 1048576 bytes", t->dir);
  assert_starts(t->diag.msg, where);
  /* 1001 keys in one mapping, named at the mapping's first line */
  n = (size_t)snprintf(big, 64, "# wide\nsolver:\n");
  for (int i = 0; i <= RC_MAPPING_KEYS_MAX; i++)
    n += (size_t)snprintf(big + n, 64, "  k%d: 1\n", i);
  load_fails(t, big, RC_ERR_KEY, 3, "solver", "1001 keys in one mapping; expected at most 1000");
  /* a --set value: the same depth and size limits */
  n = (size_t)snprintf(big, 64, "solver.dt=");
  for (int i = 0; i < RC_NEST_MAX + 1; i++) big[n++] = '[';
  big[n] = '\0';
  assert_int_equal(rc_params_load(t->thesis, RC_OVERRIDES(big), t->set, &t->diag), RC_ERR_SYNTAX);
  assert_starts(t->diag.msg, "--set solver.dt=[[[");
  assert_has(t->diag.msg, ": solver.dt: nested deeper than 64 levels");
  n = (size_t)snprintf(big, 64, "solver.dt=");
  memset(big + n, ' ', RC_FILE_BYTES_MAX);
  snprintf(big + n + RC_FILE_BYTES_MAX, 8, "1e-5");
  assert_int_equal(rc_params_load(t->thesis, RC_OVERRIDES(big), t->set, &t->diag), RC_ERR_VALUE);
  assert_has(t->diag.msg, "solver.dt: the value is 1048580 bytes long; expected at most 1048576");
  free(big);
  /* a directory as the file, and as base: */
  assert_int_equal(rc_params_load(t->dir, NULL, 0, t->set, &t->diag), RC_ERR_IO);
  snprintf(where, sizeof where, "%s: is a directory; expected a parameter file", t->dir);
  assert_starts(t->diag.msg, where);
  load_fails(t, "solver: {}\nbase: .\n", RC_ERR_IO, 2, "base", "is a directory; expected a parameter file");
}

static int setup(void **state) { return rc_tmp_setup(state); }
static int teardown(void **state) { return rc_tmp_teardown(state); }

#define T(f) cmocka_unit_test_setup_teardown(f, setup, teardown)

int main(void) {
  const struct CMUnitTest tests[] = {
      T(test_syntax_error),
      T(test_base_chain_order),
      T(test_base_errors),
      T(test_input_limits),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

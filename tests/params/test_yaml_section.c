/* test_yaml_section.c - the sections later layers read (params/rc_yaml_section.c):
 * a tune: section over a base chain (dotted keys, "{}" for an empty mapping, the
 * outer file's entry in the base's place and the base's kept, shadowed), a
 * spread: section (replaced without a shadow), and the errors at file:line: key. */
#include <string.h>

#include "params/rc_params.h"
#include "params/rc_yaml_internal.h"
#include "rc_test_files.h"

/* one section: too large for the stack of a test */
static rc_section rc_sec;

/* the entry of key (not shadowed unless shadowed is asked for), or NULL */
static const rc_section_entry *entry(const rc_section *s, const char *key, bool shadowed) {
  for (int i = 0; i < s->n; i++)
    if (!strcmp(s->e[i].key, key) && s->e[i].shadowed == shadowed) return &s->e[i];
  return NULL;
}

/* ---- tune: style ---- */

static void test_section_over_base_chain(void **state) {
  rc_tmp *t = *state;
  rc_tmp_write(t, "base.yaml",
               "tune:\n"              /* 1 */
               "  a: 1\n"             /* 2 */
               "  validation:\n"      /* 3 */
               "    seed: 8\n");      /* 4 */
  const char *path = rc_tmp_write(t, "outer.yaml",
                                  "base: base.yaml\n" /* 1 */
                                  "solver: {}\n"      /* 2: other sections are not read */
                                  "tune:\n"           /* 3 */
                                  "  b: {}\n"         /* 4 */
                                  "  a: 2\n");        /* 5 */
  assert_int_equal(rc_yaml_read_section(path, "tune", &rc_sec, &t->diag), RC_OK);
  assert_int_equal(rc_sec.n_files, 2);
  assert_string_equal(rc_sec.files[0], path);
  /* the base's keys first, in their order; the outer file's new key after them;
   * the replaced entry moved to the end when the outer a (after b) is read */
  assert_int_equal(rc_sec.n, 4);
  assert_string_equal(rc_sec.e[0].key, "a");
  assert_false(rc_sec.e[0].shadowed);
  assert_string_equal(rc_sec.e[1].key, "validation.seed");
  assert_string_equal(rc_sec.e[2].key, "b");
  assert_string_equal(rc_sec.e[3].key, "a");
  assert_true(rc_sec.e[3].shadowed);
  const rc_section_entry *a = entry(&rc_sec, "a", false);
  assert_string_equal(a->text, "2");
  assert_int_equal(a->file, 0);
  assert_int_equal(a->line, 5);
  const rc_section_entry *old = entry(&rc_sec, "a", true);
  assert_non_null(old);
  assert_string_equal(old->text, "1");
  assert_int_equal(old->file, 1);
  assert_int_equal(old->line, 2);
  const rc_section_entry *seed = entry(&rc_sec, "validation.seed", false);
  assert_string_equal(seed->text, "8");
  assert_int_equal(seed->file, 1);
  assert_int_equal(seed->line, 4);
  assert_string_equal(entry(&rc_sec, "b", false)->text, "{}");
}

static void test_section_null_or_absent(void **state) {
  rc_tmp *t = *state;
  const char *path = rc_tmp_write(t, "null.yaml", "tune:\nsolver: {}\n");
  assert_int_equal(rc_yaml_read_section(path, "tune", &rc_sec, &t->diag), RC_OK);
  assert_int_equal(rc_sec.n, 0);
  assert_int_equal(rc_yaml_read_section(path, "cycle", &rc_sec, &t->diag), RC_OK);
  assert_int_equal(rc_sec.n, 0);
  assert_int_equal(rc_sec.n_files, 1);
}

static void test_section_errors(void **state) {
  rc_tmp *t = *state;
  char where[PATH_MAX + 300];
  /* one key written twice in one file, once dotted and once nested */
  const char *path = rc_tmp_write(t, "dup.yaml", "tune:\n  a.b: 1\n  a:\n    b: 2\n");
  assert_int_equal(rc_yaml_read_section(path, "tune", &rc_sec, &t->diag), RC_ERR_KEY);
  assert_starts(t->diag.msg, rc_where(t, "dup.yaml", 4, "tune.a.b", where, sizeof where));
  assert_has(t->diag.msg, "first given at line 2); expected each key once per section");
  /* a list is not a value */
  path = rc_tmp_write(t, "list.yaml", "tune:\n  a: [1, 2]\n");
  assert_int_equal(rc_yaml_read_section(path, "tune", &rc_sec, &t->diag), RC_ERR_VALUE);
  assert_starts(t->diag.msg, rc_where(t, "list.yaml", 2, "tune.a", where, sizeof where));
  assert_has(t->diag.msg, "a list; expected a single value or a mapping");
  /* the section itself is not a mapping */
  path = rc_tmp_write(t, "scalar.yaml", "tune: 3\n");
  assert_int_equal(rc_yaml_read_section(path, "tune", &rc_sec, &t->diag), RC_ERR_VALUE);
  assert_starts(t->diag.msg, rc_where(t, "scalar.yaml", 1, "tune", where, sizeof where));
  assert_has(t->diag.msg, "not a mapping; expected key: value pairs, one per line");
}

/* ---- spread: style ---- */

static void test_spread_replaced_in_place(void **state) {
  rc_tmp *t = *state;
  rc_tmp_write(t, "base.yaml", "spread:\n  clutch_drag.mu_cd: 10%\n  fork.k: 5%\n");
  const char *path = rc_tmp_write(t, "outer.yaml",
                                  "base: base.yaml\nspread:\n  clutch_drag:\n    mu_cd: 20%\n");
  assert_int_equal(rc_yaml_read_spread(path, &rc_sec, &t->diag), RC_OK);
  /* no shadow: the outer distribution replaces the base's in its place */
  assert_int_equal(rc_sec.n, 2);
  assert_string_equal(rc_sec.e[0].key, "clutch_drag.mu_cd");
  assert_string_equal(rc_sec.e[0].text, "20%");
  assert_int_equal(rc_sec.e[0].file, 0);
  assert_int_equal(rc_sec.e[0].line, 4);
  assert_false(rc_sec.e[0].shadowed);
  assert_string_equal(rc_sec.e[1].key, "fork.k");
  assert_int_equal(rc_sec.e[1].file, 1);
}

static void test_spread_errors(void **state) {
  rc_tmp *t = *state;
  char where[PATH_MAX + 300];
  const char *path = rc_tmp_write(t, "null.yaml", "spread:\n  fork.k:\n");
  assert_int_equal(rc_yaml_read_spread(path, &rc_sec, &t->diag), RC_ERR_VALUE);
  assert_starts(t->diag.msg, rc_where(t, "null.yaml", 2, "spread.fork.k", where, sizeof where));
  assert_has(t->diag.msg, "missing distribution; expected a distribution: uniform(lo, hi)");
  path = rc_tmp_write(t, "list.yaml", "spread:\n  fork.k: [1, 2]\n");
  assert_int_equal(rc_yaml_read_spread(path, &rc_sec, &t->diag), RC_ERR_VALUE);
  assert_has(t->diag.msg, "not a distribution (a list)");
  /* a null spread: section is no section */
  path = rc_tmp_write(t, "empty.yaml", "spread:\n");
  assert_int_equal(rc_yaml_read_spread(path, &rc_sec, &t->diag), RC_OK);
  assert_int_equal(rc_sec.n, 0);
}

static int setup(void **state) { return rc_tmp_setup(state); }
static int teardown(void **state) { return rc_tmp_teardown(state); }

#define T(f) cmocka_unit_test_setup_teardown(f, setup, teardown)

int main(void) {
  const struct CMUnitTest tests[] = {
      T(test_section_over_base_chain), T(test_section_null_or_absent),
      T(test_section_errors),          T(test_spread_replaced_in_place),
      T(test_spread_errors),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

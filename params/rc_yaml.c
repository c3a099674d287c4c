/* rc_yaml.c - reading parameter files with libyaml: the base chain, sections and
 * values, --set overrides and defaults. Every value parser is driven by the
 * parameter's row in rc_param_infos[]; every error names file, line and key.
 *
 * The loader keeps all of its state in an rc_loader on the caller's stack, so
 * several threads may load at once. */
#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <yaml.h>

#include "params/rc_params.h"
#include "params/rc_params_internal.h"
#include "params/rc_units.h"
#include "params/rc_yaml_internal.h"

_Static_assert(sizeof(((rc_param_set *)0)->files) / sizeof(((rc_param_set *)0)->files[0]) ==
                   RC_CHAIN_MAX,
               "rc_param_set.files holds the base chain");

/* origin of --set values */
static const char rc_set_origin[] = "--set";

/* top-level keys that belong to later layers: the batch layer reads spread (with
 * rc_yaml_read_spread), the tuning layer reads tune (rc_yaml_read_section, and
 * rc_tune_spec.c checks every key of it), rc_cycle.c reads cycle the same way;
 * the parameter loader skips them */
static const char *const rc_skipped_sections[] = {"spread", "tune", "cycle", NULL};

/* state of one load */
typedef struct rc_loader {
  rc_param_set *set;
  rc_diag *diag;
  const char *file;                     /* file being read; NULL while parsing defaults */
  const char *assign;                   /* the --set assignment being applied, or NULL */
  unsigned given[RC_PARAM_COUNT];       /* elements given by a file or --set, one bit each */
  const char *sec_file[RC_PARAM_COUNT]; /* file and line of each key's section, for */
  int sec_line[RC_PARAM_COUNT];         /* messages about missing keys */
} rc_loader;

/* a name as pointer and length (a component of a dotted path) */
typedef struct rc_name {
  const char *s;
  size_t n;
} rc_name;

static void rc_loader_init(rc_loader *L, rc_param_set *set, rc_diag *diag) {
  memset(L, 0, sizeof *L);
  L->set = set;
  L->diag = diag;
}

/* ---- diagnostics ---- */

/* where a message of the loader starts: file:line, "--set <assignment>" or
 * "(default)" */
static const char *rc_loader_where(const rc_loader *L, int line, char *buf, size_t size) {
  if (L->assign && strlen(L->assign) > 120) /* a long one shortened: the message follows */
    snprintf(buf, size, "--set %.100s...", L->assign);
  else if (L->assign)
    snprintf(buf, size, "--set %s", L->assign);
  else if (!L->file)
    snprintf(buf, size, "(default)");
  else
    snprintf(buf, size, "%s:%d", L->file, line);
  return buf;
}

/* diag = "<where>: <key>: <what>" (rc_fail at the loader's place); returns status */
#define rc_err(L, line, key, status, ...)                                                          \
  rc_fail((L)->diag, (status),                                                                     \
          rc_loader_where((L), (line), (char[sizeof(rc_diag)]){""}, sizeof(rc_diag)), NULL, (key), \
          __VA_ARGS__)

/* the text of errno errnum for messages */
static const char *rc_errno_text(int errnum, char *buf, size_t size) {
  snprintf(buf, size, "unknown error");
  if (errnum) strerror_r(errnum, buf, size);
  return buf;
}

/* "a, b, c" from a NULL-terminated list, from index first */
static void rc_join(const char *const *names, int first, const char *last_sep, char *buf,
                    size_t size) {
  size_t n = 0;
  int count = 0;
  while (names[first + count]) count++;
  buf[0] = '\0';
  for (int i = 0; i < count && n < size; i++) {
    const char *sep = i == 0 ? "" : i == count - 1 ? last_sep : ", ";
    int w = snprintf(buf + n, size - n, "%s%s", sep, names[first + i]);
    if (w > 0) n += (size_t)w;
  }
}

/* ---- nodes ---- */

static int rc_line(const yaml_node_t *node) { return (int)node->start_mark.line + 1; }

static const char *rc_scalar(const yaml_node_t *node) {
  return node && node->type == YAML_SCALAR_NODE ? (const char *)node->data.scalar.value : NULL;
}

/* a YAML null: an empty plain scalar, ~ or null */
static bool rc_is_null(const yaml_node_t *node) {
  const char *s = rc_scalar(node);
  if (!s || node->data.scalar.style != YAML_PLAIN_SCALAR_STYLE) return false;
  return !*s || !strcmp(s, "~") || !strcmp(s, "null") || !strcmp(s, "Null") || !strcmp(s, "NULL");
}

static int rc_pair_count(const yaml_node_t *map) {
  return (int)(map->data.mapping.pairs.top - map->data.mapping.pairs.start);
}

static yaml_node_t *rc_pair_key(yaml_document_t *doc, const yaml_node_t *map, int i) {
  return yaml_document_get_node(doc, map->data.mapping.pairs.start[i].key);
}

static yaml_node_t *rc_pair_value(yaml_document_t *doc, const yaml_node_t *map, int i) {
  return yaml_document_get_node(doc, map->data.mapping.pairs.start[i].value);
}

static int rc_item_count(const yaml_node_t *seq) {
  return (int)(seq->data.sequence.items.top - seq->data.sequence.items.start);
}

static yaml_node_t *rc_item(yaml_document_t *doc, const yaml_node_t *seq, int i) {
  return yaml_document_get_node(doc, seq->data.sequence.items.start[i]);
}

/* "path.key" (or key at the top) into buf */
static void rc_join_path(const char *path, const char *key, char *buf, size_t size) {
  snprintf(buf, size, "%s%s%s", path, *path ? "." : "", key);
}

/* every key of a mapping is a plain scalar, and none appears twice */
static rc_status rc_check_mapping(rc_loader *L, yaml_document_t *doc, const yaml_node_t *map,
                                  const char *path) {
  char label[256];
  int n = rc_pair_count(map);
  if (n > RC_MAPPING_KEYS_MAX)
    return rc_err(L, rc_line(map), *path ? path : "(top level)", RC_ERR_KEY,
                  "%d keys in one mapping; expected at most %d", n, RC_MAPPING_KEYS_MAX);
  for (int i = 0; i < n; i++) {
    const yaml_node_t *key = rc_pair_key(doc, map, i);
    const char *name = rc_scalar(key);
    if (!name)
      return rc_err(L, rc_line(key), *path ? path : "(top level)", RC_ERR_KEY,
                    "a key is not a plain name; expected name: value pairs");
    for (int j = 0; j < i; j++) {
      const yaml_node_t *prev = rc_pair_key(doc, map, j);
      if (strcmp(rc_scalar(prev), name) != 0) continue;
      rc_join_path(path, name, label, sizeof label);
      return rc_err(L, rc_line(key), label, RC_ERR_KEY,
                    "duplicate key (first given at line %d); expected each key once per mapping",
                    rc_line(prev));
    }
  }
  return RC_OK;
}

/* ---- values ---- */

/* a real with an optional unit, into doc_unit */
static rc_status rc_parse_real(rc_loader *L, const yaml_node_t *node, const char *unit,
                               const char *label, double *out) {
  char err[900];
  const char *s = rc_scalar(node);
  if (!s || rc_is_null(node)) {
    char expected[800];
    rc_units_expected(unit, expected, sizeof expected);
    return rc_err(L, rc_line(node), label, RC_ERR_VALUE, "%s; %s",
                  s ? "missing value" : "not a number", expected);
  }
  rc_status st = rc_units_parse(s, unit, out, err, sizeof err);
  if (st != RC_OK) return rc_err(L, rc_line(node), label, st, "%s", err);
  return RC_OK;
}

/* a whole number without unit */
static rc_status rc_parse_int(rc_loader *L, const yaml_node_t *node, const char *label, int *out) {
  const char *s = rc_scalar(node);
  double v = 0;
  if (!s || !rc_units_number(s, &v) || !(v >= INT_MIN && v <= INT_MAX) || v != floor(v))
    return rc_err(L, rc_line(node), label, RC_ERR_VALUE,
                  "\"%s\" is not a whole number; expected a whole number without unit",
                  s ? s : "(a collection)");
  *out = (int)v;
  return RC_OK;
}

/* true/false, also yes/no and on/off in any case */
static rc_status rc_parse_bool(rc_loader *L, const yaml_node_t *node, const char *label,
                               bool *out) {
  static const char *const yes[] = {"true", "yes", "on", NULL};
  static const char *const no[] = {"false", "no", "off", NULL};
  const char *s = rc_scalar(node);
  for (int i = 0; s && yes[i]; i++) {
    if (strcasecmp(s, yes[i]) == 0) return *out = true, RC_OK;
    if (strcasecmp(s, no[i]) == 0) return *out = false, RC_OK;
  }
  return rc_err(L, rc_line(node), label, RC_ERR_VALUE,
                "\"%s\" is not a boolean; expected true or false", s ? s : "(a collection)");
}

/* one of names (from index first); a YAML 1.1 boolean word for a list that has
 * "none" gets the hint to write none */
static rc_status rc_parse_name(rc_loader *L, const yaml_node_t *node, const char *const *names,
                               int first, const char *label, int *out) {
  const char *s = rc_scalar(node);
  char list[256];
  int i = s ? rc_enum_lookup(names, s) : -1;
  if (i >= first) return *out = i, RC_OK;
  rc_join(names, first, " or ", list, sizeof list);
  bool hint = s && rc_enum_lookup(names, "none") >= 0 &&
              (!strcasecmp(s, "off") || !strcasecmp(s, "no") || !strcasecmp(s, "false"));
  return rc_err(
      L, rc_line(node), label, RC_ERR_VALUE, "\"%s\" is not a valid value%s; expected %s",
      s ? s : "(a collection)",
      hint ? " (YAML 1.1 reads a bare off as a boolean: write none to switch it off)" : "", list);
}

/* a mapping from names (from index first) to reals: gear or shaft maps; only the
 * names given are set (on top of what the base or default gave) */
static rc_status rc_parse_map(rc_loader *L, yaml_document_t *doc, const yaml_node_t *node,
                              const rc_param_info *info, const char *label, double *v,
                              const char *const *names, int first, unsigned *mask) {
  char list[128], elem[256];
  rc_join(names, first, ", ", list, sizeof list);
  if (node->type != YAML_MAPPING_NODE)
    return rc_err(L, rc_line(node), label, RC_ERR_VALUE,
                  "not a mapping; expected a mapping with keys from %s, like {%s: 1.0}", list,
                  names[first]);
  rc_status st = rc_check_mapping(L, doc, node, label);
  for (int i = 0; st == RC_OK && i < rc_pair_count(node); i++) {
    const yaml_node_t *key = rc_pair_key(doc, node, i);
    int k = rc_enum_lookup(names, rc_scalar(key));
    rc_join_path(label, rc_scalar(key), elem, sizeof elem);
    if (k < first)
      return rc_err(L, rc_line(key), elem, RC_ERR_KEY, "unknown key; expected one of %s", list);
    st = rc_parse_real(L, rc_pair_value(doc, node, i), info->unit, elem, &v[k]);
    *mask |= 1u << k;
  }
  return st;
}

/* a sequence of reals with optional units: n_min..n_max items into v */
static rc_status rc_parse_reals(rc_loader *L, yaml_document_t *doc, const yaml_node_t *node,
                                const char *unit, const char *label, int n_min, int n_max,
                                double *v, int *n) {
  char elem[256];
  if (node->type != YAML_SEQUENCE_NODE || rc_item_count(node) < n_min ||
      rc_item_count(node) > n_max)
    return rc_err(L, rc_line(node), label, RC_ERR_VALUE,
                  "%s; expected a list of %d to %d numbers, like [0, 0.5, 1]",
                  node->type != YAML_SEQUENCE_NODE ? "not a list" : "wrong number of values", n_min,
                  n_max);
  *n = rc_item_count(node);
  for (int i = 0; i < *n; i++) {
    snprintf(elem, sizeof elem, "%s[%d]", label, i);
    rc_status st = rc_parse_real(L, rc_item(doc, node, i), unit, elem, &v[i]);
    if (st != RC_OK) return st;
  }
  return RC_OK;
}

/* a signal: a number (constant) or {t: [...], v: [...]} */
static rc_status rc_parse_signal(rc_loader *L, yaml_document_t *doc, const yaml_node_t *node,
                                 const rc_param_info *info, const char *label, rc_signal *sg) {
  const yaml_node_t *t = NULL, *v = NULL;
  char elem[256];
  memset(sg, 0, sizeof *sg);
  if (node->type == YAML_SCALAR_NODE) {
    sg->n = 1;
    return rc_parse_real(L, node, info->unit, label, &sg->v[0]);
  }
  if (node->type != YAML_MAPPING_NODE)
    return rc_err(L, rc_line(node), label, RC_ERR_VALUE,
                  "not a signal; expected a number or {t: [...], v: [...]}");
  rc_status st = rc_check_mapping(L, doc, node, label);
  for (int i = 0; st == RC_OK && i < rc_pair_count(node); i++) {
    const char *k = rc_scalar(rc_pair_key(doc, node, i));
    if (!strcmp(k, "t"))
      t = rc_pair_value(doc, node, i);
    else if (!strcmp(k, "v"))
      v = rc_pair_value(doc, node, i);
    else {
      rc_join_path(label, k, elem, sizeof elem);
      return rc_err(L, rc_line(rc_pair_key(doc, node, i)), elem, RC_ERR_KEY,
                    "unknown key; expected t (times in s) and v (values in %s)", info->unit);
    }
  }
  if (st == RC_OK && (!t || !v))
    return rc_err(L, rc_line(node), label, RC_ERR_VALUE,
                  "%s is missing; expected {t: [...], v: [...]}", t ? "v" : "t");
  int nt = 0, nv = 0;
  snprintf(elem, sizeof elem, "%s.t", label);
  if (st == RC_OK) st = rc_parse_reals(L, doc, t, "s", elem, 2, RC_SIGNAL_MAX, sg->t, &nt);
  snprintf(elem, sizeof elem, "%s.v", label);
  if (st == RC_OK) st = rc_parse_reals(L, doc, v, info->unit, elem, 2, RC_SIGNAL_MAX, sg->v, &nv);
  if (st == RC_OK && nt != nv)
    return rc_err(L, rc_line(node), label, RC_ERR_VALUE,
                  "t has %d points but v has %d; expected one value for each time", nt, nv);
  sg->n = nt;
  return st;
}

/* the parsers of the type interface (rc_param_types[].parse) */

rc_status rc_yaml_parse_real(rc_loader *L, yaml_document_t *doc, const yaml_node_t *node,
                             const rc_param_info *info, const char *label, void *f,
                             unsigned *mask) {
  (void)doc, (void)mask;
  return rc_parse_real(L, node, info->unit, label, (double *)f);
}

rc_status rc_yaml_parse_int(rc_loader *L, yaml_document_t *doc, const yaml_node_t *node,
                            const rc_param_info *info, const char *label, void *f, unsigned *mask) {
  (void)doc, (void)info, (void)mask;
  return rc_parse_int(L, node, label, (int *)f);
}

rc_status rc_yaml_parse_bool(rc_loader *L, yaml_document_t *doc, const yaml_node_t *node,
                             const rc_param_info *info, const char *label, void *f,
                             unsigned *mask) {
  bool b = false;
  (void)doc, (void)info, (void)mask;
  rc_status st = rc_parse_bool(L, node, label, &b);
  if (st == RC_OK) *(bool *)f = b;
  return st;
}

/* enum and gear types: a name */
rc_status rc_yaml_parse_enum(rc_loader *L, yaml_document_t *doc, const yaml_node_t *node,
                             const rc_param_info *info, const char *label, void *f,
                             unsigned *mask) {
  const rc_param_type_ops *t = &rc_param_types[info->type];
  int i = 0;
  (void)doc, (void)mask;
  rc_status st = rc_parse_name(L, node, info->names, t->first, label, &i);
  if (st == RC_OK) t->set(f, 0, i);
  return st;
}

rc_status rc_yaml_parse_map(rc_loader *L, yaml_document_t *doc, const yaml_node_t *node,
                            const rc_param_info *info, const char *label, void *f, unsigned *mask) {
  const rc_param_type_ops *t = &rc_param_types[info->type];
  *mask = 0;
  return rc_parse_map(L, doc, node, info, label, (double *)f, t->elements, t->first, mask);
}

rc_status rc_yaml_parse_list(rc_loader *L, yaml_document_t *doc, const yaml_node_t *node,
                             const rc_param_info *info, const char *label, void *f,
                             unsigned *mask) {
  rc_list *list = (rc_list *)f;
  (void)mask;
  memset(list, 0, sizeof *list);
  return rc_parse_reals(L, doc, node, info->unit, label, 2, RC_LIST_MAX, list->v, &list->n);
}

rc_status rc_yaml_parse_signal(rc_loader *L, yaml_document_t *doc, const yaml_node_t *node,
                               const rc_param_info *info, const char *label, void *f,
                               unsigned *mask) {
  (void)mask;
  return rc_parse_signal(L, doc, node, info, label, (rc_signal *)f);
}

/* a real with an optional unit, or none (any case) for no value */
rc_status rc_yaml_parse_optreal(rc_loader *L, yaml_document_t *doc, const yaml_node_t *node,
                                const rc_param_info *info, const char *label, void *f,
                                unsigned *mask) {
  rc_opt_real *o = (rc_opt_real *)f;
  const char *s = rc_scalar(node);
  double v = 0;
  (void)doc, (void)mask;
  if (s && node->data.scalar.style == YAML_PLAIN_SCALAR_STYLE && !strcasecmp(s, "none")) {
    o->has = false;
    o->v = 0;
    return RC_OK;
  }
  rc_status st = rc_parse_real(L, node, info->unit, label, &v);
  if (st != RC_OK) {
    /* say that none is allowed too */
    size_t n = strlen(L->diag->msg);
    if (n + 40 < sizeof L->diag->msg)
      snprintf(L->diag->msg + n, sizeof L->diag->msg - n, ", or none");
    return st;
  }
  o->has = true;
  o->v = v;
  return RC_OK;
}

/* the value node of parameter id, into the set; *mask gets the elements given */
static rc_status rc_parse_value(rc_loader *L, yaml_document_t *doc, const yaml_node_t *node,
                                rc_param_id id, const char *label, unsigned *mask) {
  *mask = 1u;
  return RC_TYPE_OF(id)->parse(L, doc, node, &rc_param_infos[id], label, RC_FIELD(&L->set->p, id),
                               mask);
}

/* the value of parameter id as given by the current file (or --set) at line */
static rc_status rc_give(rc_loader *L, yaml_document_t *doc, const yaml_node_t *node,
                         rc_param_id id, int line) {
  unsigned mask = 0;
  rc_status st = rc_parse_value(L, doc, node, id, rc_param_infos[id].path, &mask);
  if (st != RC_OK) return st;
  L->given[id] |= mask;
  L->set->origin.file[id] = L->file;
  L->set->origin.line[id] = line;
  return RC_OK;
}

/* ---- keys ---- */

/* true when section is path or lies below it */
static bool rc_in_section(const char *section, const char *path) {
  size_t n = strlen(path);
  return !strncmp(section, path, n) && (section[n] == '\0' || section[n] == '.');
}

/* add a name to a list unless it is there */
static int rc_add_name(rc_name *names, int n, const char *s, size_t len) {
  for (int i = 0; i < n; i++)
    if (names[i].n == len && !strncmp(names[i].s, s, len)) return n;
  names[n].s = s;
  names[n].n = len;
  return n + 1;
}

/* the valid keys of a mapping at path ("" for the top level) */
static int rc_level_names(const char *path, rc_name *names) {
  static const char *const extra[] = {"base", "spread", "tune", "cycle", NULL};
  size_t plen = strlen(path);
  int n = 0;
  for (int i = 0; i < RC_PARAM_COUNT; i++) {
    const rc_param_info *info = &rc_param_infos[i];
    if (!strcmp(info->section, path)) {
      n = rc_add_name(names, n, info->key, strlen(info->key));
      continue;
    }
    if (plen && !rc_in_section(info->section, path)) continue;
    const char *start = info->section + (plen ? plen + 1 : 0);
    const char *dot = strchr(start, '.');
    n = rc_add_name(names, n, start, dot ? (size_t)(dot - start) : strlen(start));
  }
  for (int i = 0; !plen && extra[i]; i++) n = rc_add_name(names, n, extra[i], strlen(extra[i]));
  return n;
}

/* edit distance of two short names, ignoring case (large for long names) */
static int rc_distance(const char *a, size_t na, const char *b, size_t nb) {
  int prev[64], cur[64];
  if (na >= 64 || nb >= 64) return 1000;
  for (size_t j = 0; j <= nb; j++) prev[j] = (int)j;
  for (size_t i = 1; i <= na; i++) {
    cur[0] = (int)i;
    for (size_t j = 1; j <= nb; j++) {
      int sub =
          prev[j - 1] + (tolower((unsigned char)a[i - 1]) != tolower((unsigned char)b[j - 1]));
      int del = prev[j] + 1, ins = cur[j - 1] + 1;
      cur[j] = sub < del ? (sub < ins ? sub : ins) : (del < ins ? del : ins);
    }
    memcpy(prev, cur, sizeof(int) * (nb + 1));
  }
  return prev[nb];
}

/* how far a name is from a word: the edit distance, but at most 1 when one of
 * them (3 characters or more) starts the other ("synchro", "synchronizer") */
static int rc_closeness(const char *word, size_t len, const rc_name *name) {
  int d = rc_distance(word, len, name->s, name->n);
  size_t common = len < name->n ? len : name->n;
  if (d > 1 && common >= 3 && strncasecmp(word, name->s, common) == 0) d = 1;
  return d;
}

/* "a, b or c" of the names closest to word (at most 3), empty when none is close */
static void rc_suggest(const rc_name *names, int n, const char *word, char *buf, size_t size) {
  size_t len = strlen(word), used = 0;
  int limit = 1 + (int)len / 4, shown = 0;
  buf[0] = '\0';
  for (int d = 0; d <= limit && shown < 3; d++) {
    for (int i = 0; i < n && shown < 3; i++) {
      if (rc_closeness(word, len, &names[i]) != d) continue;
      int w = snprintf(buf + used, size - used, "%s%.*s", shown ? ", " : "", (int)names[i].n,
                       names[i].s);
      if (w > 0 && (size_t)w < size - used) used += (size_t)w;
      shown++;
    }
  }
}

/* an unknown key at path: close names, or every valid name of the mapping */
static rc_status rc_unknown_key(rc_loader *L, int line, const char *path, const char *key) {
  rc_name names[RC_PARAM_COUNT + 8];
  char label[256], close[256], all[900] = "", elsewhere[300] = "";
  size_t used = 0;
  int n = rc_level_names(path, names);
  rc_join_path(path, key, label, sizeof label);
  rc_suggest(names, n, key, close, sizeof close);
  for (int i = 0; i < n; i++) {
    int w = snprintf(all + used, sizeof all - used, "%s%.*s", i ? ", " : "", (int)names[i].n,
                     names[i].s);
    if (w > 0 && (size_t)w < sizeof all - used) used += (size_t)w;
  }
  for (int i = 0; i < RC_PARAM_COUNT; i++)
    if (!strcmp(rc_param_infos[i].key, key) && strcmp(rc_param_infos[i].section, path)) {
      snprintf(elsewhere, sizeof elsewhere, " (%s is a key of %s)", key, rc_param_infos[i].section);
      break;
    }
  const char *what = *path ? "a key of" : "a section";
  if (close[0])
    return rc_err(L, line, label, RC_ERR_KEY, "unknown key%s; expected %s%s%s (did you mean %s?)",
                  elsewhere, what, *path ? " " : "", path, close);
  return rc_err(L, line, label, RC_ERR_KEY, "unknown key%s; expected one of %s", elsewhere, all);
}

/* remember file and line of the mapping at path for the keys below it */
static void rc_mark_section(rc_loader *L, const char *path, int line) {
  for (int i = 0; i < RC_PARAM_COUNT; i++) {
    if (!rc_in_section(rc_param_infos[i].section, path)) continue;
    L->sec_file[i] = L->file;
    L->sec_line[i] = line;
  }
}

/* true when some row lies below path (path is a section or subsection) */
static bool rc_is_section(const char *path) {
  for (int i = 0; i < RC_PARAM_COUNT; i++)
    if (rc_in_section(rc_param_infos[i].section, path)) return true;
  return false;
}

/* the keys of the mapping at path (a section or subsection) */
static rc_status rc_walk_section(rc_loader *L, yaml_document_t *doc, const yaml_node_t *map,
                                 const char *path, int line) {
  char sub[256];
  if (rc_is_null(map)) return RC_OK;
  if (map->type != YAML_MAPPING_NODE)
    return rc_err(L, rc_line(map), path, RC_ERR_VALUE,
                  "not a mapping; expected the keys of %s, one per line as key: value", path);
  rc_status st = rc_check_mapping(L, doc, map, path);
  rc_mark_section(L, path, line);
  for (int i = 0; st == RC_OK && i < rc_pair_count(map); i++) {
    const yaml_node_t *key = rc_pair_key(doc, map, i);
    const yaml_node_t *value = rc_pair_value(doc, map, i);
    rc_join_path(path, rc_scalar(key), sub, sizeof sub);
    int id = rc_param_find(sub);
    if (id >= 0)
      st = rc_give(L, doc, value, (rc_param_id)id, rc_line(key));
    else if (rc_is_section(sub))
      st = rc_walk_section(L, doc, value, sub, rc_line(key));
    else
      st = rc_unknown_key(L, rc_line(key), path, rc_scalar(key));
  }
  return st;
}

/* the top-level mapping of one file */
static rc_status rc_walk_file(rc_loader *L, yaml_document_t *doc) {
  const yaml_node_t *root = yaml_document_get_root_node(doc);
  if (!root || rc_is_null(root)) return RC_OK;
  rc_status st = RC_OK;
  for (int i = 0; st == RC_OK && i < rc_pair_count(root); i++) {
    const yaml_node_t *key = rc_pair_key(doc, root, i);
    const char *name = rc_scalar(key);
    if (!strcmp(name, "base") || rc_enum_lookup(rc_skipped_sections, name) >= 0) continue;
    if (rc_is_section(name))
      st = rc_walk_section(L, doc, rc_pair_value(doc, root, i), name, rc_line(key));
    else
      st = rc_unknown_key(L, rc_line(key), "", name);
  }
  return st;
}

/* ---- input limits ---- */

/* the 1-based line at which text[0, n) nests collections deeper than
 * RC_NEST_MAX, 0 when it does not. A cheap scan of the raw bytes, before libyaml
 * (whose scanner is quadratic in the flow depth): the depth is the number of
 * open [ and { plus the block indentation levels (each "- " entry one more);
 * quoted strings and comments are skipped. It may over-count (a bracket in a
 * block scalar), never under-count by more than a level. */
static int rc_nesting_line(const char *text, size_t n) {
  int indent[RC_NEST_MAX + 2], levels = 0, flow = 0, line = 1;
  bool line_start = true;
  char prev = '\n'; /* the previous byte; '\n' at the start of a line */
  char last = '\0'; /* the previous non-blank byte of the line, '\0' for none */
  for (size_t i = 0; i < n; i++) {
    if (line_start && flow == 0) {
      /* block indentation: pop deeper levels, push a deeper one */
      size_t j = i;
      while (j < n && text[j] == ' ') j++;
      while (j < n) {
        int col = (int)(j - i);
        bool blank = text[j] == '\n' || text[j] == '\r' || text[j] == '#';
        if (blank) break;
        while (levels > 0 && indent[levels - 1] > col) levels--;
        if (levels == 0 || indent[levels - 1] < col) indent[levels++] = col;
        if (levels + flow > RC_NEST_MAX) return line;
        /* "- " opens a sequence entry whose content sits deeper */
        if (text[j] != '-' || j + 1 >= n || (text[j + 1] != ' ' && text[j + 1] != '\t')) break;
        j++;
        while (j < n && (text[j] == ' ' || text[j] == '\t')) j++;
        last = '-';
      }
      line_start = false;
    }
    char c = text[i];
    bool token_start = prev == ' ' || prev == '\t' || prev == '\n' || prev == '\r' ||
                       (flow > 0 && (prev == '[' || prev == '{' || prev == ',' || prev == ':'));
    if (c == '\n') {
      line++;
      line_start = true;
      last = '\0';
    } else if (c == '#' && (prev == ' ' || prev == '\t' || prev == '\n')) {
      while (i + 1 < n && text[i + 1] != '\n') i++;
    } else if ((c == '"' || c == '\'') && token_start) {
      /* a quoted scalar, maybe over several lines */
      for (i++; i < n; i++) {
        if (text[i] == '\n') line++;
        if (c == '"' && text[i] == '\\') {
          if (i + 1 < n && text[i + 1] == '\n') line++;
          i++;
        } else if (text[i] == c) {
          if (c == '\'' && i + 1 < n && text[i + 1] == '\'') {
            i++;
            continue;
          }
          break;
        }
      }
      last = c;
      prev = c;
      continue;
    } else if ((c == '[' || c == '{') &&
               (flow > 0 || (token_start && (last == '\0' || last == ':' || last == '-' ||
                                             last == '?')))) {
      if (++flow + levels > RC_NEST_MAX) return line;
    } else if ((c == ']' || c == '}') && flow > 0) {
      flow--;
    }
    if (c != ' ' && c != '\t' && c != '\n' && c != '\r') last = c;
    prev = c;
  }
  return 0;
}

/* the text of a file, read whole (at most RC_FILE_BYTES_MAX bytes) and checked
 * for its nesting depth; *out is malloc'ed and NUL-terminated */
static rc_status rc_slurp(rc_loader *L, FILE *f, const char *file, char **out, size_t *len) {
  size_t cap = 0, n = 0;
  char *buf = NULL;
  *out = NULL;
  for (;;) {
    if (n == cap) {
      size_t next = cap ? 2 * cap : 16384;
      if (next > RC_FILE_BYTES_MAX + 1) next = RC_FILE_BYTES_MAX + 1;
      char *grown = next > cap ? realloc(buf, next + 1) : NULL;
      if (!grown) {
        free(buf);
        return rc_fail(L->diag, RC_ERR_NOMEM, file, NULL, NULL, "out of memory");
      }
      buf = grown;
      cap = next;
    }
    size_t got = fread(buf + n, 1, cap - n, f);
    n += got;
    if (n > RC_FILE_BYTES_MAX) {
      free(buf);
      return rc_fail(L->diag, RC_ERR_VALUE, file, NULL, NULL,
                     "the file is larger than %d bytes (1 MiB); expected a parameter file of "
                     "at most 1 MiB",
                     RC_FILE_BYTES_MAX);
    }
    if (got == 0) break;
  }
  if (ferror(f)) {
    int errnum = errno;
    free(buf);
    return rc_fail(L->diag, RC_ERR_IO, file, NULL, NULL, "cannot read the parameter file: %s",
                   rc_errno_text(errnum, (char[256]){""}, 256));
  }
  buf[n] = '\0';
  int line = rc_nesting_line(buf, n);
  if (line > 0) {
    free(buf);
    return rc_fail(L->diag, RC_ERR_SYNTAX, rc_loader_where(L, line, (char[600]){""}, 600), NULL,
                   NULL,
                   "nested deeper than %d levels; expected at most %d nested mappings and lists",
                   RC_NEST_MAX, RC_NEST_MAX);
  }
  *out = buf;
  *len = n;
  return RC_OK;
}

/* ---- files and the base chain ---- */

/* a libyaml parser failure as RC_ERR_SYNTAX */
static rc_status rc_syntax_error(rc_loader *L, const yaml_parser_t *parser, const char *file) {
  char ctx[200] = "";
  const char *problem = parser->problem ? parser->problem : "cannot parse";
  if (parser->error == YAML_READER_ERROR) {
    snprintf(L->diag->msg, sizeof L->diag->msg,
             "%s: YAML syntax error: %s at byte %zu; expected UTF-8 text", file, problem,
             parser->problem_offset);
    return RC_ERR_SYNTAX;
  }
  if (parser->context)
    snprintf(ctx, sizeof ctx, " (%s at line %zu)", parser->context, parser->context_mark.line + 1);
  snprintf(L->diag->msg, sizeof L->diag->msg,
           "%s:%zu:%zu: YAML syntax error: %s%s; expected valid YAML", file,
           parser->problem_mark.line + 1, parser->problem_mark.column + 1, problem, ctx);
  return RC_ERR_SYNTAX;
}

/* load the one document of a parser; a second document is an error */
static rc_status rc_load_doc(rc_loader *L, yaml_parser_t *parser, const char *file,
                             yaml_document_t *doc) {
  yaml_document_t extra;
  if (!yaml_parser_load(parser, doc)) return rc_syntax_error(L, parser, file);
  if (!yaml_parser_load(parser, &extra)) {
    yaml_document_delete(doc);
    return rc_syntax_error(L, parser, file);
  }
  bool more = yaml_document_get_root_node(&extra) != NULL;
  yaml_document_delete(&extra);
  if (!more) return RC_OK;
  yaml_document_delete(doc);
  snprintf(L->diag->msg, sizeof L->diag->msg,
           "%s: more than one YAML document; expected one parameter set per file", file);
  return RC_ERR_SYNTAX;
}

/* read and parse the open file f; on success *doc must be deleted by the caller */
static rc_status rc_read_file(rc_loader *L, FILE *f, const char *file, yaml_document_t *doc) {
  yaml_parser_t parser;
  char *text = NULL;
  size_t len = 0;
  rc_status st = rc_slurp(L, f, file, &text, &len);
  if (st != RC_OK) return st;
  if (!yaml_parser_initialize(&parser)) {
    free(text);
    return rc_fail(L->diag, RC_ERR_NOMEM, file, NULL, NULL, "out of memory");
  }
  yaml_parser_set_input_string(&parser, (const unsigned char *)text, len);
  st = rc_load_doc(L, &parser, file, doc);
  yaml_parser_delete(&parser);
  free(text);
  return st;
}

/* the top-level base key of a document, or NULL */
static const yaml_node_t *rc_find_base(yaml_document_t *doc, const yaml_node_t **key) {
  const yaml_node_t *root = yaml_document_get_root_node(doc);
  if (!root || root->type != YAML_MAPPING_NODE) return NULL;
  for (int i = 0; i < rc_pair_count(root); i++) {
    *key = rc_pair_key(doc, root, i);
    if (!strcmp(rc_scalar(*key), "base")) return rc_pair_value(doc, root, i);
  }
  return NULL;
}

/* the path of a base file: relative to the directory of the including file */
static rc_status rc_base_path(rc_loader *L, const char *from, const yaml_node_t *value, char *out,
                              size_t size) {
  const char *base = rc_scalar(value);
  const char *slash = strrchr(from, '/');
  if (!base || !*base || rc_is_null(value))
    return rc_err(L, rc_line(value), "base", RC_ERR_VALUE,
                  "not a file name; expected base: other.yaml (relative to this file)");
  int dir = base[0] == '/' || !slash ? 0 : (int)(slash - from) + 1;
  int n = snprintf(out, size, "%.*s%s", dir, from, base);
  if (n < 0 || (size_t)n >= size)
    return rc_err(L, rc_line(value), "base", RC_ERR_IO, "path too long; expected at most %zu bytes",
                  size - 1);
  return RC_OK;
}

/* the root of a file must be a mapping of sections (or empty); its keys once */
static rc_status rc_check_root(rc_loader *L, yaml_document_t *doc) {
  const yaml_node_t *root = yaml_document_get_root_node(doc);
  if (!root || rc_is_null(root)) return RC_OK;
  if (root->type != YAML_MAPPING_NODE)
    return rc_err(L, rc_line(root), NULL, RC_ERR_VALUE,
                  "the file is not a mapping; expected sections like solver:, synchronizer:");
  return rc_check_mapping(L, doc, root, "");
}

/* identity of a file, for cycles in the base chain */
typedef struct rc_file_id {
  dev_t dev;
  ino_t ino;
} rc_file_id;

/* read the file at path and its base chain into docs[], outermost first; the
 * file names go to files[] (*n_files of them) */
static rc_status rc_read_chain(rc_loader *L, const char *path, rc_chain_files files, int *n_files,
                               yaml_document_t *docs, int *n_docs) {
  rc_file_id ids[RC_CHAIN_MAX];
  char next[sizeof files[0]];
  int base_line = 0;
  if (strlen(path) >= sizeof files[0])
    return rc_fail(L->diag, RC_ERR_IO, path, NULL, NULL, "path too long");
  snprintf(next, sizeof next, "%s", path);
  for (int k = 0;; k++) {
    struct stat sb;
    L->file = k ? files[k - 1] : NULL;
    if (k == RC_CHAIN_MAX)
      return rc_err(L, base_line, "base", RC_ERR_VALUE,
                    "the base chain is longer than %d files; expected at most %d", RC_CHAIN_MAX,
                    RC_CHAIN_MAX);
    if (stat(next, &sb) != 0) {
      char why[256] = "error";
      if (k == 0)
        return rc_fail(L->diag, RC_ERR_IO, next, NULL, NULL, "cannot open the parameter file: %s",
                       rc_errno_text(errno, (char[256]){""}, 256));
      strerror_r(errno, why, sizeof why);
      return rc_err(L, base_line, "base", RC_ERR_IO,
                    "cannot open \"%s\": %s; expected a readable parameter file", next, why);
    }
    for (int j = 0; j < k; j++)
      if (ids[j].dev == sb.st_dev && ids[j].ino == sb.st_ino)
        return rc_err(L, base_line, "base", RC_ERR_VALUE,
                      "\"%s\" is already in the base chain (a cycle); expected a chain of "
                      "different files",
                      next);
    if (S_ISDIR(sb.st_mode)) {
      if (k == 0)
        return rc_fail(L->diag, RC_ERR_IO, next, NULL, NULL,
                       "is a directory; expected a parameter file (YAML)");
      return rc_err(L, base_line, "base", RC_ERR_IO,
                    "\"%s\" is a directory; expected a parameter file (YAML)", next);
    }
    /* it exists: a file that cannot be opened is named at the base: key */
    FILE *f = fopen(next, "rb");
    if (!f) {
      char why[256];
      rc_errno_text(errno, why, sizeof why);
      if (k == 0)
        return rc_fail(L->diag, RC_ERR_IO, next, NULL, NULL, "cannot open the parameter file: %s",
                       why);
      return rc_err(L, base_line, "base", RC_ERR_IO,
                    "cannot open \"%s\": %s; expected a readable parameter file", next, why);
    }
    ids[k].dev = sb.st_dev;
    ids[k].ino = sb.st_ino;
    memcpy(files[k], next, sizeof next);
    *n_files = k + 1;
    L->file = files[k];
    rc_status st = rc_read_file(L, f, files[k], &docs[k]);
    fclose(f);
    if (st != RC_OK) return st;
    *n_docs = k + 1;
    st = rc_check_root(L, &docs[k]);
    if (st != RC_OK) return st;
    const yaml_node_t *key = NULL, *base = rc_find_base(&docs[k], &key);
    if (!base) return RC_OK;
    base_line = rc_line(key);
    st = rc_base_path(L, files[k], base, next, sizeof next);
    if (st != RC_OK) return st;
  }
}

/* ---- defaults, overrides, required keys ---- */

/* parse text (YAML) into a document; an empty text is an error */
static rc_status rc_parse_text(rc_loader *L, const char *text, const char *label,
                               yaml_document_t *doc) {
  yaml_parser_t parser;
  size_t len = strlen(text);
  if (len > RC_FILE_BYTES_MAX)
    return rc_err(L, 0, label, RC_ERR_VALUE, "the value is %zu bytes long; expected at most %d",
                  len, RC_FILE_BYTES_MAX);
  if (rc_nesting_line(text, len) > 0)
    return rc_err(L, 0, label, RC_ERR_SYNTAX,
                  "nested deeper than %d levels; expected at most %d nested mappings and lists",
                  RC_NEST_MAX, RC_NEST_MAX);
  if (!yaml_parser_initialize(&parser)) return rc_err(L, 0, label, RC_ERR_NOMEM, "out of memory");
  yaml_parser_set_input_string(&parser, (const unsigned char *)text, len);
  rc_status st = RC_OK;
  if (!yaml_parser_load(&parser, doc)) {
    st = rc_err(L, 0, label, RC_ERR_SYNTAX,
                "YAML syntax error in the value at column %zu: %s; expected a YAML value",
                parser.problem_mark.column + 1, parser.problem ? parser.problem : "cannot parse");
    goto cleanup;
  }
  if (!yaml_document_get_root_node(doc)) {
    yaml_document_delete(doc);
    st = rc_err(L, 0, label, RC_ERR_VALUE, "missing value; expected %s=<value>", label);
  }
cleanup:
  yaml_parser_delete(&parser);
  return st;
}

/* parse YAML text as the value of id (with *mask the elements given) */
static rc_status rc_give_text(rc_loader *L, rc_param_id id, const char *text, unsigned *mask) {
  yaml_document_t doc;
  const char *label = rc_param_infos[id].path;
  rc_status st = rc_parse_text(L, text, label, &doc);
  if (st != RC_OK) return st;
  st = rc_parse_value(L, &doc, yaml_document_get_root_node(&doc), id, label, mask);
  yaml_document_delete(&doc);
  return st;
}

/* every optional row gets its default before the files are read, so that a file
 * may give part of a map on top of it ("=a.b" copies come after the files) */
static rc_status rc_apply_defaults(rc_loader *L) {
  L->file = NULL;
  for (int i = 0; i < RC_PARAM_COUNT; i++) {
    const rc_param_info *info = &rc_param_infos[i];
    unsigned mask = 0;
    if ((info->flags & RC_REQ) || info->def[0] == '=') continue;
    rc_status st = rc_give_text(L, (rc_param_id)i, info->def, &mask);
    if (st != RC_OK) return RC_ERR_INTERNAL;
  }
  return RC_OK;
}

/* a default "=a.b": the effective value of key a.b (resolved first if it is
 * itself such a default) */
static rc_status rc_copy_default(rc_loader *L, int id, int depth) {
  const rc_param_info *info = &rc_param_infos[id];
  int src = rc_param_find(info->def + 1);
  if (src < 0 || depth > RC_PARAM_COUNT || rc_param_infos[src].type != info->type ||
      strcmp(rc_param_infos[src].unit, info->unit) != 0)
    return rc_err(L, 0, info->path, RC_ERR_INTERNAL,
                  "bad default \"%s\" in the parameter table; expected =<key of the same type "
                  "and unit>",
                  info->def);
  if (rc_param_infos[src].def[0] == '=' && !L->given[src]) {
    rc_status st = rc_copy_default(L, src, depth + 1);
    if (st != RC_OK) return st;
  }
  memcpy((char *)&L->set->p + info->offset, (const char *)&L->set->p + rc_param_infos[src].offset,
         RC_TYPE_OF(id)->size);
  return RC_OK;
}

static rc_status rc_copy_defaults(rc_loader *L) {
  L->file = NULL;
  for (int i = 0; i < RC_PARAM_COUNT; i++) {
    if (rc_param_infos[i].def[0] != '=' || L->given[i]) continue;
    rc_status st = rc_copy_default(L, i, 0);
    if (st != RC_OK) return st;
  }
  return RC_OK;
}

/* the first missing element of a map ("R") or NULL */
static const char *rc_missing_element(const rc_param_info *info, unsigned given) {
  const rc_param_type_ops *t = &rc_param_types[info->type];
  for (int e = 0; t->elements && t->elements[e]; e++)
    if ((t->full_mask >> e & 1u) && !(given >> e & 1u)) return t->elements[e];
  return NULL;
}

/* the names of a map's elements ("1, 2, 3, 4, 5, 6, 7 and R"), empty for others */
static void rc_element_names(const rc_param_info *info, char *buf, size_t size) {
  const rc_param_type_ops *t = &rc_param_types[info->type];
  buf[0] = '\0';
  if (t->elements) rc_join(t->elements, t->first, " and ", buf, size);
}

/* every required key must have been given, all of its elements */
static rc_status rc_check_required(rc_loader *L) {
  int first = -1, more = 0;
  char others[300] = "";
  size_t used = 0;
  for (int i = 0; i < RC_PARAM_COUNT; i++) {
    const rc_param_info *info = &rc_param_infos[i];
    unsigned full = rc_param_types[info->type].full_mask;
    if (!(info->flags & RC_REQ) || (L->given[i] & full) == full) continue;
    if (first < 0) {
      first = i;
      continue;
    }
    /* list the others while they fit, then "..." */
    size_t len = strlen(info->path);
    if (used + len + 8 < sizeof others)
      used += (size_t)snprintf(others + used, sizeof others - used, "%s%s", more ? ", " : "",
                               info->path);
    else if (!strstr(others, "..."))
      used += (size_t)snprintf(others + used, sizeof others - used, ", ...");
    more++;
  }
  if (first < 0) return RC_OK;
  const rc_param_info *info = &rc_param_infos[first];
  char label[256], tail[400] = "", expected[300], elems[64];
  const char *elem = rc_missing_element(info, L->given[first]);
  bool unit = strcmp(info->unit, "-") != 0;
  rc_element_names(info, elems, sizeof elems);
  if (elem && L->given[first]) {
    rc_join_path(info->path, elem, label, sizeof label);
    snprintf(expected, sizeof expected, "a value for each of %s", elems);
  } else {
    snprintf(label, sizeof label, "%s", info->path);
    snprintf(expected, sizeof expected, "%s: under %s:", info->key, info->section);
  }
  if (more) snprintf(tail, sizeof tail, " (and %d more: %s)", more, others);
  L->file = L->sec_file[first] ? L->sec_file[first] : L->set->files[0];
  L->assign = NULL;
  return rc_err(L, L->sec_file[first] ? L->sec_line[first] : 1, info->path, RC_ERR_MISSING,
                "missing required key %s (thesis value %s%s%s); expected %s%s", label, info->def,
                unit ? " " : "", unit ? info->unit : "", expected, tail);
}

/* the row and element of an override path: a key, or "map.key.<gear or shaft>" */
static int rc_override_target(const char *path, int *element) {
  int id = rc_param_find(path);
  const char *dot = strrchr(path, '.');
  char parent[256];
  *element = -1;
  if (id >= 0 || !dot || (size_t)(dot - path) >= sizeof parent) return id;
  snprintf(parent, sizeof parent, "%.*s", (int)(dot - path), path);
  id = rc_param_find(parent);
  if (id < 0) return -1;
  const rc_param_type_ops *t = RC_TYPE_OF(id);
  if (t->elements) *element = rc_enum_lookup(t->elements, dot + 1);
  if (*element < t->first) return -1;
  return id;
}

void rc_yaml_suggest_path(const char *path, char *buf, size_t size) {
  rc_name names[RC_PARAM_COUNT];
  const char *last = strrchr(path, '.');
  last = last ? last + 1 : path;
  int n = 0;
  for (int i = 0; i < RC_PARAM_COUNT; i++)
    names[n++] = (rc_name){rc_param_infos[i].path, strlen(rc_param_infos[i].path)};
  rc_suggest(names, n, path, buf, size);
  for (int i = 0; !buf[0] && i < RC_PARAM_COUNT; i++)
    if (!strcmp(rc_param_infos[i].key, last)) snprintf(buf, size, "%s", rc_param_infos[i].path);
}

/* an unknown override path: suggest close paths and keys of that name */
static rc_status rc_unknown_path(rc_loader *L, const char *path) {
  char close[256];
  rc_yaml_suggest_path(path, close, sizeof close);
  if (close[0])
    return rc_err(L, 0, path, RC_ERR_KEY,
                  "unknown key; expected a parameter path (did you mean %s?)", close);
  return rc_err(L, 0, path, RC_ERR_KEY,
                "unknown key; expected a parameter path like synchronizer.x_ring or "
                "gearbox.ratio.2 (see railcal params keys)");
}

/* trim white space at both ends of [s, e) into buf */
static void rc_trim(const char *s, const char *e, char *buf, size_t size) {
  while (s < e && isspace((unsigned char)*s)) s++;
  while (e > s && isspace((unsigned char)e[-1])) e--;
  snprintf(buf, size, "%.*s", (int)(e - s), s);
}

/* the value text of an override for parameter id (element >= 0: one map element) */
static rc_status rc_override_value(rc_loader *L, int id, int element, const char *path,
                                   const char *text, unsigned *mask) {
  yaml_document_t doc;
  double v = 0;
  if (element < 0) return rc_give_text(L, (rc_param_id)id, text, mask);
  /* one element of a map: a real with unit */
  rc_status st = rc_parse_text(L, text, path, &doc);
  if (st != RC_OK) return st;
  st = rc_parse_real(L, yaml_document_get_root_node(&doc), rc_param_infos[id].unit, path, &v);
  yaml_document_delete(&doc);
  if (st == RC_OK) rc_param_set_value(&L->set->p, (rc_param_id)id, element, v);
  *mask = 1u << element;
  return st;
}

/* apply one "key.path=value"; on failure the parameter keeps its old value */
static rc_status rc_apply_override(rc_loader *L, const char *assign) {
  char path[256];
  const char *eq = strchr(assign, '=');
  void *saved = NULL;
  unsigned mask = 0;
  int element = -1, id = -1;
  rc_status st = RC_OK;
  L->file = rc_set_origin;
  L->assign = assign;
  if (!eq) {
    st = rc_err(L, 0, NULL, RC_ERR_USAGE, "not an assignment; expected key.path=value");
    goto cleanup;
  }
  rc_trim(assign, eq, path, sizeof path);
  if (rc_yaml_is_spread_override(assign)) {
    st = rc_err(L, 0, path, RC_ERR_USAGE,
                "a spread override sets no parameter; expected a parameter path (spread.* "
                "overrides are read by rc_spread_load)");
    goto cleanup;
  }
  id = rc_override_target(path, &element);
  if (id < 0) {
    st = rc_unknown_path(L, path);
    goto cleanup;
  }
  char *field = (char *)&L->set->p + rc_param_infos[id].offset;
  saved = malloc(RC_TYPE_OF(id)->size);
  if (!saved) {
    st = rc_err(L, 0, path, RC_ERR_NOMEM, "out of memory");
    goto cleanup;
  }
  memcpy(saved, field, RC_TYPE_OF(id)->size);
  st = rc_override_value(L, id, element, path, eq + 1, &mask);
  if (st != RC_OK) {
    memcpy(field, saved, RC_TYPE_OF(id)->size);
    goto cleanup;
  }
  L->given[id] |= mask;
  L->set->origin.file[id] = rc_set_origin;
  L->set->origin.line[id] = 0;
cleanup:
  free(saved);
  L->assign = NULL;
  return st;
}

/* ---- public ---- */

rc_status rc_params_override(rc_param_set *set, const char *assignment, rc_diag *diag) {
  rc_loader L;
  rc_loader_init(&L, set, diag);
  diag->msg[0] = '\0';
  return rc_apply_override(&L, assignment);
}

rc_status rc_params_load(const char *path, const char *const *overrides, int n_overrides,
                         rc_param_set *set, rc_diag *diag) {
  rc_loader L;
  yaml_document_t docs[RC_CHAIN_MAX];
  int n_docs = 0;
  memset(set, 0, sizeof *set);
  diag->msg[0] = '\0';
  rc_loader_init(&L, set, diag);
  rc_status st = rc_apply_defaults(&L);
  if (st == RC_OK) st = rc_read_chain(&L, path, set->files, &set->n_files, docs, &n_docs);
  /* the base first: each file overrides the ones it is based on */
  for (int k = n_docs - 1; st == RC_OK && k >= 0; k--) {
    L.file = set->files[k];
    st = rc_walk_file(&L, &docs[k]);
  }
  /* spread.* overrides belong to the spread: section (rc_spread_load) */
  for (int i = 0; st == RC_OK && i < n_overrides; i++)
    if (!rc_yaml_is_spread_override(overrides[i])) st = rc_apply_override(&L, overrides[i]);
  if (st == RC_OK) st = rc_copy_defaults(&L);
  if (st == RC_OK) st = rc_check_required(&L);
  if (st == RC_OK) st = rc_params_validate(set, diag);
  for (int k = 0; k < n_docs; k++) yaml_document_delete(&docs[k]);
  return st;
}

/* ---- the spread: section (resolved by rc_spread.c) ---- */

bool rc_yaml_is_spread_override(const char *assignment) {
  char path[256];
  const char *eq = strchr(assignment, '=');
  if (!eq) return false;
  rc_trim(assignment, eq, path, sizeof path);
  return !strncmp(path, "spread.", 7) && path[7] != '\0';
}

/* how the entries of a section are read: spread: holds distributions, any other
 * section (tune:) values */
typedef struct rc_section_style {
  const char *name;             /* the section's top-level key */
  bool values;                  /* tune: style: an empty mapping is an entry "{}", a list
                                 * is refused at its key, a null is a value, and an entry
                                 * an outer file replaces is kept, shadowed; spread: style:
                                 * a null or a list is refused as no distribution */
  const char *mapping_expected; /* after "not a mapping; expected " */
  const char *key_expected;     /* a key too long: "expected <this> of at most N" */
  const char *text_name;        /* a text too long: "<this> is N characters long" */
} rc_section_style;

static const char rc_dist_expected[] =
    "expected a distribution: uniform(lo, hi), normal(mean, sd), truncnormal(mean, sd, lo, "
    "hi), lognormal(median, gsd), \xc2\xb1r% or none";

/* the text of key (value, or "{}" for an empty mapping) given by file k at line:
 * a new entry, or the replacement of a base file's entry in its place */
static rc_status rc_section_entry_put(rc_loader *L, rc_section *out, const rc_section_style *st,
                                      int k, const char *key, const yaml_node_t *value, int line) {
  char label[300], words[64];
  const char *text = value->type == YAML_MAPPING_NODE ? "{}" : rc_scalar(value);
  rc_section_entry *e = NULL;
  snprintf(label, sizeof label, "%s.%s", st->name, key);
  if (st->values && !text)
    return rc_err(L, line, label, RC_ERR_VALUE, "a list; expected a single value or a mapping");
  for (int i = 0; i < out->n && !e; i++)
    if (!out->e[i].shadowed && !strcmp(out->e[i].key, key)) e = &out->e[i];
  if (e && e->file == k)
    return rc_err(L, line, label, RC_ERR_KEY,
                  "duplicate key (first given at line %d); expected each key once per section",
                  e->line);
  if (!st->values && (!text || rc_is_null(value)))
    return rc_err(L, line, label, RC_ERR_VALUE, "%s; %s",
                  text ? "missing distribution" : "not a distribution (a list)", rc_dist_expected);
  if (strlen(text) >= sizeof e->text)
    return rc_err(L, line, label, RC_ERR_VALUE, "%s is %zu characters long; expected at most %zu",
                  st->text_name, strlen(text), sizeof e->text - 1);
  if (st->values)
    snprintf(words, sizeof words, "keys in %s:", st->name);
  else
    snprintf(words, sizeof words, "%s keys", st->name);
  /* a replacement needs room only for the shadowed entry it keeps */
  if ((!e || st->values) && out->n == RC_SECTION_MAX)
    return rc_err(L, line, label, RC_ERR_VALUE, "more than %d %s; expected at most %d",
                  RC_SECTION_MAX, words, RC_SECTION_MAX);
  if (e && st->values) {
    /* the base's entry moves to the end, shadowed; the outer one takes its place */
    out->e[out->n] = *e;
    out->e[out->n++].shadowed = true;
  } else if (!e) {
    e = &out->e[out->n++];
    snprintf(e->key, sizeof e->key, "%s", key);
  }
  snprintf(e->text, sizeof e->text, "%s", text);
  e->file = k;
  e->line = line;
  return RC_OK;
}

/* the pairs of a mapping of the section at prefix ("" for the section itself) in
 * file k; a mapping value is a group of keys below its name, joined with dots */
static rc_status rc_section_walk(rc_loader *L, yaml_document_t *doc, const yaml_node_t *map,
                                 const rc_section_style *style, const char *prefix, int k,
                                 rc_section *out) {
  char label[300], key[sizeof out->e[0].key];
  snprintf(label, sizeof label, "%s%s%s", style->name, *prefix ? "." : "", prefix);
  if (map->type != YAML_MAPPING_NODE)
    return rc_err(L, rc_line(map), label, RC_ERR_VALUE, "not a mapping; expected %s",
                  style->mapping_expected);
  rc_status st = rc_check_mapping(L, doc, map, label);
  for (int i = 0; st == RC_OK && i < rc_pair_count(map); i++) {
    const yaml_node_t *name = rc_pair_key(doc, map, i), *value = rc_pair_value(doc, map, i);
    int n = snprintf(key, sizeof key, "%s%s%s", prefix, *prefix ? "." : "", rc_scalar(name));
    if (n < 0 || (size_t)n >= sizeof key)
      return rc_err(L, rc_line(name), label, RC_ERR_KEY,
                    "a key of %d characters; expected %s of at most %zu", n, style->key_expected,
                    sizeof key - 1);
    if (value->type == YAML_MAPPING_NODE && (!style->values || rc_pair_count(value) > 0))
      st = rc_section_walk(L, doc, value, style, key, k, out);
    else
      st = rc_section_entry_put(L, out, style, k, key, value, rc_line(name));
  }
  return st;
}

/* read section style->name of the file at path and of its base chain, base
 * first (so that an outer file's entries replace the base's) */
static rc_status rc_read_section_chain(const char *path, const rc_section_style *style,
                                       rc_section *out, rc_diag *diag) {
  rc_loader L;
  yaml_document_t docs[RC_CHAIN_MAX];
  int n_docs = 0;
  memset(out, 0, sizeof *out);
  diag->msg[0] = '\0';
  rc_loader_init(&L, NULL, diag);
  rc_status st = rc_read_chain(&L, path, out->files, &out->n_files, docs, &n_docs);
  for (int k = n_docs - 1; st == RC_OK && k >= 0; k--) {
    const yaml_node_t *root = yaml_document_get_root_node(&docs[k]);
    L.file = out->files[k];
    for (int i = 0; st == RC_OK && root && root->type == YAML_MAPPING_NODE &&
                    i < rc_pair_count(root);
         i++) {
      const yaml_node_t *value = rc_pair_value(&docs[k], root, i);
      if (strcmp(rc_scalar(rc_pair_key(&docs[k], root, i)), style->name) || rc_is_null(value))
        continue;
      st = rc_section_walk(&L, &docs[k], value, style, "", k, out);
    }
  }
  for (int k = 0; k < n_docs; k++) yaml_document_delete(&docs[k]);
  return st;
}

rc_status rc_yaml_read_spread(const char *path, rc_section *out, rc_diag *diag) {
  static const rc_section_style spread = {
      "spread", false,
      "key.path: distribution pairs, like clutch_drag.mu_cd: \xc2\xb1"
      "20%",
      "a parameter path", "the distribution"};
  return rc_read_section_chain(path, &spread, out, diag);
}

rc_status rc_yaml_read_section(const char *path, const char *name, rc_section *out,
                               rc_diag *diag) {
  const rc_section_style style = {name, true, "key: value pairs, one per line", "a key",
                                  "the value"};
  return rc_read_section_chain(path, &style, out, diag);
}

/* rc_yaml_values.c - the loader's values: where a message starts, the mapping
 * check, and the value parsers of the type interface (rc_param_types[].parse),
 * each driven by the parameter's row in rc_param_infos[]. */
#include <limits.h>
#include <math.h>
#include <string.h>
#include <strings.h>
#include <yaml.h>

#include "params/rc_params.h"
#include "params/rc_params_internal.h"
#include "params/rc_yaml_loader.h"
#include "params/rc_units.h"

/* ---- diagnostics ---- */

/* where a message of the loader starts: file:line, "--set <assignment>" or
 * "(default)" */
const char *rc_yaml_where(const rc_loader *L, int line, char *buf, size_t size) {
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


/* "a, b, c" from a NULL-terminated list, from index first */
void rc_yaml_join(const char *const *names, int first, const char *last_sep, char *buf,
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

/* every key of a mapping is a plain scalar, and none appears twice */
rc_status rc_yaml_check_mapping(rc_loader *L, yaml_document_t *doc, const yaml_node_t *map,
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
rc_status rc_yaml_real(rc_loader *L, const yaml_node_t *node, const char *unit,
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
  rc_yaml_join(names, first, " or ", list, sizeof list);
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
  rc_yaml_join(names, first, ", ", list, sizeof list);
  if (node->type != YAML_MAPPING_NODE)
    return rc_err(L, rc_line(node), label, RC_ERR_VALUE,
                  "not a mapping; expected a mapping with keys from %s, like {%s: 1.0}", list,
                  names[first]);
  rc_status st = rc_yaml_check_mapping(L, doc, node, label);
  for (int i = 0; st == RC_OK && i < rc_pair_count(node); i++) {
    const yaml_node_t *key = rc_pair_key(doc, node, i);
    int k = rc_enum_lookup(names, rc_scalar(key));
    rc_join_path(label, rc_scalar(key), elem, sizeof elem);
    if (k < first)
      return rc_err(L, rc_line(key), elem, RC_ERR_KEY, "unknown key; expected one of %s", list);
    st = rc_yaml_real(L, rc_pair_value(doc, node, i), info->unit, elem, &v[k]);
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
    rc_status st = rc_yaml_real(L, rc_item(doc, node, i), unit, elem, &v[i]);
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
    return rc_yaml_real(L, node, info->unit, label, &sg->v[0]);
  }
  if (node->type != YAML_MAPPING_NODE)
    return rc_err(L, rc_line(node), label, RC_ERR_VALUE,
                  "not a signal; expected a number or {t: [...], v: [...]}");
  rc_status st = rc_yaml_check_mapping(L, doc, node, label);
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
  return rc_yaml_real(L, node, info->unit, label, (double *)f);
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
  rc_status st = rc_yaml_real(L, node, info->unit, label, &v);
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
rc_status rc_yaml_parse_value(rc_loader *L, yaml_document_t *doc, const yaml_node_t *node,
                                rc_param_id id, const char *label, unsigned *mask) {
  *mask = 1u;
  return RC_TYPE_OF(id)->parse(L, doc, node, &rc_param_infos[id], label, RC_FIELD(&L->set->p, id),
                               mask);
}

/* the value of parameter id as given by the current file (or --set) at line */
rc_status rc_yaml_give(rc_loader *L, yaml_document_t *doc, const yaml_node_t *node,
                         rc_param_id id, int line) {
  unsigned mask = 0;
  rc_status st = rc_yaml_parse_value(L, doc, node, id, rc_param_infos[id].path, &mask);
  if (st != RC_OK) return st;
  L->given[id] |= mask;
  L->set->origin.file[id] = L->file;
  L->set->origin.line[id] = line;
  return RC_OK;
}

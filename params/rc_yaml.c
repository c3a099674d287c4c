/* rc_yaml.c - loading a parameter set: defaults, the files of the base chain
 * (rc_yaml_file.c) walked key by key (rc_yaml_keys.c), --set overrides, the
 * "=a.b" default copies and the required keys, then validation. Every error
 * names file, line and key.
 *
 * The loader keeps all of its state in an rc_loader on the caller's stack, so
 * several threads may load at once. */
#include <ctype.h>
#include <stdlib.h>
#include <string.h>
#include <yaml.h>

#include "params/rc_params.h"
#include "params/rc_params_internal.h"
#include "params/rc_yaml_internal.h"
#include "params/rc_yaml_loader.h"

_Static_assert(sizeof(((rc_param_set *)0)->files) / sizeof(((rc_param_set *)0)->files[0]) ==
                   RC_CHAIN_MAX,
               "rc_param_set.files holds the base chain");

/* origin of --set values */
static const char rc_set_origin[] = "--set";

/* ---- defaults, overrides, required keys ---- */

/* parse YAML text as the value of id (with *mask the elements given) */
static rc_status rc_give_text(rc_loader *L, rc_param_id id, const char *text, unsigned *mask) {
  yaml_document_t doc;
  const char *label = rc_param_infos[id].path;
  rc_status st = rc_yaml_parse_text(L, text, label, &doc);
  if (st != RC_OK) return st;
  st = rc_yaml_parse_value(L, &doc, yaml_document_get_root_node(&doc), id, label, mask);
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
  if (t->elements) rc_yaml_join(t->elements, t->first, " and ", buf, size);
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
  if (L->empty_file) {
    L->file = L->set->files[0];
    L->assign = NULL;
    return rc_err(L, 1, NULL, RC_ERR_MISSING,
                  "the file is empty; expected a parameter file (sections like actuator:, "
                  "synchronizer:, or base: other.yaml)");
  }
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
  rc_status st = rc_yaml_parse_text(L, text, path, &doc);
  if (st != RC_OK) return st;
  st = rc_yaml_real(L, yaml_document_get_root_node(&doc), rc_param_infos[id].unit, path, &v);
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
  rc_yaml_read r;
  memset(set, 0, sizeof *set);
  rc_yaml_read_begin(&r, set, diag);
  rc_loader *L = &r.L;
  rc_status st = rc_apply_defaults(L);
  if (st == RC_OK)
    st = rc_yaml_read_chain(L, path, set->files, &set->n_files, r.docs, &r.n_docs);
  /* the base first: each file overrides the ones it is based on */
  for (int k = r.n_docs - 1; st == RC_OK && k >= 0; k--) {
    L->file = set->files[k];
    st = rc_yaml_walk_file(L, &r.docs[k]);
  }
  /* spread.* overrides belong to the spread: section (rc_spread_load) */
  for (int i = 0; st == RC_OK && i < n_overrides; i++)
    if (!rc_yaml_is_spread_override(overrides[i])) st = rc_apply_override(L, overrides[i]);
  if (st == RC_OK) st = rc_copy_defaults(L);
  if (st == RC_OK) st = rc_check_required(L);
  if (st == RC_OK) st = rc_params_validate(set, diag);
  rc_yaml_read_end(&r);
  return st;
}

/* ---- --set assignments of the spread: section (read by rc_spread.c) ---- */

bool rc_yaml_is_spread_override(const char *assignment) {
  char path[256];
  const char *eq = strchr(assignment, '=');
  if (!eq) return false;
  rc_trim(assignment, eq, path, sizeof path);
  return !strncmp(path, "spread.", 7) && path[7] != '\0';
}

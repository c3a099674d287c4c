/* rc_yaml_keys.c - the keys of a parameter file: the walk of its sections onto
 * rows of the parameter table, and the suggestions for an unknown key or path. */
#include <ctype.h>
#include <string.h>
#include <strings.h>
#include <yaml.h>

#include "params/rc_params.h"
#include "params/rc_params_internal.h"
#include "params/rc_yaml_loader.h"
#include "params/rc_yaml_internal.h"

/* top-level keys that belong to later layers: the batch layer reads spread (with
 * rc_yaml_read_spread), the tuning layer reads tune (rc_yaml_read_section, and
 * rc_tune_spec.c checks every key of it), rc_cycle.c reads cycle the same way;
 * the parameter loader skips them */
static const char *const rc_skipped_sections[] = {"spread", "tune", "cycle", NULL};

/* a name as pointer and length (a component of a dotted path) */
typedef struct rc_name {
  const char *s;
  size_t n;
} rc_name;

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
  rc_status st = rc_yaml_check_mapping(L, doc, map, path);
  rc_mark_section(L, path, line);
  for (int i = 0; st == RC_OK && i < rc_pair_count(map); i++) {
    const yaml_node_t *key = rc_pair_key(doc, map, i);
    const yaml_node_t *value = rc_pair_value(doc, map, i);
    rc_join_path(path, rc_scalar(key), sub, sizeof sub);
    int id = rc_param_find(sub);
    if (id >= 0)
      st = rc_yaml_give(L, doc, value, (rc_param_id)id, rc_line(key));
    else if (rc_is_section(sub))
      st = rc_walk_section(L, doc, value, sub, rc_line(key));
    else
      st = rc_unknown_key(L, rc_line(key), path, rc_scalar(key));
  }
  return st;
}

/* the top-level mapping of one file */
rc_status rc_yaml_walk_file(rc_loader *L, yaml_document_t *doc) {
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


/* rc_yaml_section.c - the sections later layers read (spread:, tune:, cycle:):
 * collected as key: text entries with the file and line of each, over the base
 * chain, for rc_spread.c, rc_tune_spec.c and rc_cycle.c to check and resolve. */
#include <string.h>
#include <yaml.h>

#include "params/rc_params.h"
#include "params/rc_params_internal.h"
#include "params/rc_yaml_loader.h"
#include "params/rc_yaml_internal.h"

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
  rc_status st = rc_yaml_check_mapping(L, doc, map, label);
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
  rc_yaml_read r;
  yaml_document_t *docs = r.docs;
  memset(out, 0, sizeof *out);
  rc_yaml_read_begin(&r, NULL, diag);
  rc_status st = rc_yaml_read_chain(&r.L, path, out->files, &out->n_files, docs, &r.n_docs);
  for (int k = r.n_docs - 1; st == RC_OK && k >= 0; k--) {
    const yaml_node_t *root = yaml_document_get_root_node(&docs[k]);
    r.L.file = out->files[k];
    for (int i = 0; st == RC_OK && root && root->type == YAML_MAPPING_NODE &&
                    i < rc_pair_count(root);
         i++) {
      const yaml_node_t *value = rc_pair_value(&docs[k], root, i);
      if (strcmp(rc_scalar(rc_pair_key(&docs[k], root, i)), style->name) || rc_is_null(value))
        continue;
      st = rc_section_walk(&r.L, &docs[k], value, style, "", k, out);
    }
  }
  rc_yaml_read_end(&r);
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

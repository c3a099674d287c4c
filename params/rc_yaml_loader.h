/* rc_yaml_loader.h - the state of one load and the node helpers shared by the
 * rc_yaml*.c files (values, keys, files, sections, the load itself); private to
 * them. The loader keeps all of its state in an rc_loader on the caller's stack,
 * so several threads may load at once. */
#ifndef RC_YAML_LOADER_H
#define RC_YAML_LOADER_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>
#include <yaml.h>

#include "params/rc_params.h"
#include "params/rc_params_internal.h"
#include "params/rc_yaml_internal.h"

/* state of one load */
typedef struct rc_loader {
  rc_param_set *set;
  rc_diag *diag;
  const char *file;                     /* file being read; NULL while parsing defaults */
  const char *assign;                   /* the --set assignment being applied, or NULL */
  unsigned given[RC_PARAM_COUNT];       /* elements given by a file or --set, one bit each */
  const char *sec_file[RC_PARAM_COUNT]; /* file and line of each key's section, for */
  int sec_line[RC_PARAM_COUNT];         /* messages about missing keys */
  bool empty_file;                      /* the first file of the chain holds nothing */
} rc_loader;

/* diag = "<where>: <key>: <what>" (rc_fail at the loader's place); returns status */
#define rc_err(L, line, key, status, ...)                                                          \
  rc_fail((L)->diag, (status),                                                                     \
          rc_yaml_where((L), (line), (char[sizeof(rc_diag)]){""}, sizeof(rc_diag)), NULL, (key), \
          __VA_ARGS__)

/* a loader over set (NULL when a section is read) that reports into diag */
static inline void rc_loader_init(rc_loader *L, rc_param_set *set, rc_diag *diag) {
  memset(L, 0, sizeof *L);
  L->set = set;
  L->diag = diag;
}

/* ---- nodes ---- */

static inline int rc_line(const yaml_node_t *node) { return (int)node->start_mark.line + 1; }

static inline const char *rc_scalar(const yaml_node_t *node) {
  return node && node->type == YAML_SCALAR_NODE ? (const char *)node->data.scalar.value : NULL;
}

/* a YAML null: an empty plain scalar, ~ or null */
static inline bool rc_is_null(const yaml_node_t *node) {
  const char *s = rc_scalar(node);
  if (!s || node->data.scalar.style != YAML_PLAIN_SCALAR_STYLE) return false;
  return !*s || !strcmp(s, "~") || !strcmp(s, "null") || !strcmp(s, "Null") || !strcmp(s, "NULL");
}

static inline int rc_pair_count(const yaml_node_t *map) {
  return (int)(map->data.mapping.pairs.top - map->data.mapping.pairs.start);
}

static inline yaml_node_t *rc_pair_key(yaml_document_t *doc, const yaml_node_t *map, int i) {
  return yaml_document_get_node(doc, map->data.mapping.pairs.start[i].key);
}

static inline yaml_node_t *rc_pair_value(yaml_document_t *doc, const yaml_node_t *map, int i) {
  return yaml_document_get_node(doc, map->data.mapping.pairs.start[i].value);
}

static inline int rc_item_count(const yaml_node_t *seq) {
  return (int)(seq->data.sequence.items.top - seq->data.sequence.items.start);
}

static inline yaml_node_t *rc_item(yaml_document_t *doc, const yaml_node_t *seq, int i) {
  return yaml_document_get_node(doc, seq->data.sequence.items.start[i]);
}

/* "path.key" (or key at the top) into buf */
static inline void rc_join_path(const char *path, const char *key, char *buf, size_t size) {
  snprintf(buf, size, "%s%s%s", path, *path ? "." : "", key);
}

/* ---- diagnostics and values (rc_yaml_values.c) ---- */

/* where a message of the loader starts: file:line, "--set <assignment>" or
 * "(default)" */
const char *rc_yaml_where(const rc_loader *L, int line, char *buf, size_t size);

/* "a, b, c" from a NULL-terminated list, from index first */
void rc_yaml_join(const char *const *names, int first, const char *last_sep, char *buf,
                  size_t size);

/* every key of a mapping is a plain scalar, and none appears twice */
rc_status rc_yaml_check_mapping(rc_loader *L, yaml_document_t *doc, const yaml_node_t *map,
                                const char *path);

/* a real with an optional unit, into doc_unit */
rc_status rc_yaml_real(rc_loader *L, const yaml_node_t *node, const char *unit,
                       const char *label, double *out);

/* the value node of parameter id, into the set; *mask gets the elements given */
rc_status rc_yaml_parse_value(rc_loader *L, yaml_document_t *doc, const yaml_node_t *node,
                              rc_param_id id, const char *label, unsigned *mask);

/* the value of parameter id as given by the current file (or --set) at line */
rc_status rc_yaml_give(rc_loader *L, yaml_document_t *doc, const yaml_node_t *node,
                       rc_param_id id, int line);

/* ---- keys (rc_yaml_keys.c) ---- */

/* the top-level mapping of one file onto the set: every section and key */
rc_status rc_yaml_walk_file(rc_loader *L, yaml_document_t *doc);

/* ---- files and YAML text (rc_yaml_file.c) ---- */

/* read the file at path and its base chain into docs[], outermost first; the
 * file names go to files[] (*n_files of them) */
rc_status rc_yaml_read_chain(rc_loader *L, const char *path, rc_chain_files files,
                             int *n_files, yaml_document_t *docs, int *n_docs);

/* parse text (YAML) into a document; an empty text is an error */
rc_status rc_yaml_parse_text(rc_loader *L, const char *text, const char *label,
                             yaml_document_t *doc);

/* one read of a file and its base chain: the loader and the chain's documents */
typedef struct rc_yaml_read {
  rc_loader L;
  yaml_document_t docs[RC_CHAIN_MAX]; /* outermost first */
  int n_docs;
} rc_yaml_read;

/* a read over set (NULL for a section) into diag, its message cleared */
void rc_yaml_read_begin(rc_yaml_read *r, rc_param_set *set, rc_diag *diag);

/* the documents of the chain deleted */
void rc_yaml_read_end(rc_yaml_read *r);

#endif

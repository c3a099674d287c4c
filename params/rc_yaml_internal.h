/* rc_yaml_internal.h - what the YAML reader (rc_yaml*.c) shares with the other
 * readers of the params layer (rc_spread.c, rc_tune_spec.c, rc_cycle.c); not
 * part of the public API.
 *
 * The spread: and tune: sections are not read by rc_params_load (it skips them):
 * their entries are collected here as text, with the file and line of each, for
 * rc_spread.c and rc_tune_spec.c to check and resolve against a loaded parameter
 * set. */
#ifndef RC_YAML_INTERNAL_H
#define RC_YAML_INTERNAL_H

#include <stdbool.h>
#include <stddef.h>

#include "params/rc_params.h"

/* longest base chain: the files of rc_param_set */
#define RC_CHAIN_MAX 8
/* most keys one file's section can need: the tune: section at every limit of
 * rc_tune_spec.h (20 options and 4 mappings; 19 tunables, each with 3
 * attributes, its mapping or `none`; 16 constraints with their metric's
 * mapping; 8 points of 2 keys and a mapping) is 24 + 76 + 32 + 24 = 156 */
#define RC_SECTION_FILE_MAX 160
/* most entries of a section over its whole base chain, the ones an outer file
 * replaced included: every file of the longest chain with a full section, so
 * that the limits of the section's contents (8 points, 19 tunables, 16
 * constraints, RC_SPREAD_MAX spreads) are the ones a user meets */
#define RC_SECTION_MAX (RC_CHAIN_MAX * RC_SECTION_FILE_MAX)

/* the file names of a base chain, outermost first (rc_param_set.files) */
typedef char (*rc_chain_files)[512];

/* one key: text pair of a spread: section */
typedef struct rc_section_entry {
  char key[128];  /* dotted path below spread: ("clutch_drag.mu_cd") */
  char text[256]; /* the value as written (a scalar) */
  int file;       /* index into rc_section.files (0: the outermost file) */
  int line;       /* 1-based line of the key */
  bool shadowed;  /* rc_yaml_read_section: replaced by an outer file's entry, kept
                   * so that its value is still checked */
} rc_section_entry;

/* the merged spread: section of a file and its base chain */
typedef struct rc_section {
  char files[RC_CHAIN_MAX][512]; /* the chain, outermost first */
  int n_files;
  int n;                         /* entries, in the order keys first appear, base first */
  rc_section_entry e[RC_SECTION_MAX];
} rc_section;

/* read the spread: section of the file at path and of its base chain. Keys are
 * dotted paths; a nested mapping (clutch_drag: {mu_cd: ...}) is joined with
 * dots. An entry of an outer file replaces the base's entry of the same key, in
 * its place. Errors (not a mapping, a value that is not a scalar, a key given
 * twice in one file, a key or text too long, a file that cannot be read) name
 * file, line and key. */
rc_status rc_yaml_read_spread(const char *path, rc_section *out, rc_diag *diag);

/* read the top-level section `name` (tune, say) of the file at path and of its
 * base chain into out, flattened like rc_yaml_read_spread: nested mappings are
 * joined with dots (tune: {validation: {seed: 8}} gives "validation.seed"), an
 * empty mapping is an entry of its own with the text "{}", and an entry of an
 * outer file replaces the base's entry of the same key in its place; the
 * replaced entry is kept at the end, marked shadowed, so that a reader can
 * still check what every file says. A section that is null in a file is
 * skipped. Errors (the section or a value that is a list, a key given twice in
 * one mapping, a key or text too long, more than RC_SECTION_MAX keys, a file
 * that cannot be read) name file, line and the key as name.key. */
rc_status rc_yaml_read_section(const char *path, const char *name, rc_section *out,
                               rc_diag *diag);

/* true when a --set assignment is a spread override: "spread.<key.path>=<text>" */
bool rc_yaml_is_spread_override(const char *assignment);

/* the parameter paths close to an unknown path ("a, b or c"), or the path of a
 * key with the same last name; empty when nothing is close */
void rc_yaml_suggest_path(const char *path, char *buf, size_t size);

#endif

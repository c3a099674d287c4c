/* rc_tune_spec_internal.h - what the readers of the tune: section share
 * (rc_tune_spec.c reads and resolves; rc_tune_options.c, rc_tune_tunables.c,
 * rc_tune_points.c and rc_tune_constraints.c read their keys); not part of the
 * public API. */
#ifndef RC_TUNE_SPEC_INTERNAL_H
#define RC_TUNE_SPEC_INTERNAL_H

#include <stdbool.h>
#include <stdio.h>
#include <string.h>

#include "params/rc_params.h"
#include "params/rc_tune_spec.h"
#include "params/rc_units.h"
#include "params/rc_yaml_internal.h"

/* ---- diagnostics ---- */

/* a unit for "%.15g%s%s": " s", or nothing for a dimensionless one */
#define RC_UNIT_(unit) rc_unit_space(unit), rc_unit_text(unit)

/* rc_fail for the section: diag = "<where>: tune.<key>: <what>" (where "file:line"
 * or "--option"; "tune: " for an empty key) */
#define rc_tune_fail(d, where, key, st, ...) \
  rc_fail((d), (st), (where), (key)[0] ? "tune." : "tune", (key), __VA_ARGS__)

/* "file:line" of an entry */
static inline void rc_tune_entry_where(const rc_section *sec, const rc_section_entry *e,
                                       char *buf, size_t size) {
  snprintf(buf, size, "%s:%d", sec->files[e->file], e->line);
}

/* text is `none` */
static inline bool rc_tune_is_none(const char *text) { return strcmp(text, "none") == 0; }

/* ---- options (rc_tune_options.c) ---- */

/* the table's defaults into s (the OPTREAL flags false: no value) */
void rc_tune_spec_defaults(rc_tune_spec *s);

/* the option key of a section key, or -1 */
int rc_tune_option_find(const char *key);

/* the value text of option k, given at where */
rc_status rc_tune_read_option(rc_tune_spec *s, int k, const char *text, const char *where,
                              rc_diag *d);

/* a real with an optional unit within [lo, hi] (open ends by flags) */
rc_status rc_tune_read_real(rc_diag *d, const char *where, const char *key, const char *text,
                            const char *unit, double lo, double hi, bool lo_open, bool hi_open,
                            double *out);

/* ---- tunables (rc_tune_tunables.c) ---- */

/* the attributes of a tunable */
enum { RC_TA_LOWER, RC_TA_UPPER, RC_TA_START, RC_TA_COUNT };

/* what the entries of one tunable say */
typedef struct rc_tunable_entries {
  rc_param_id id;
  const rc_section_entry *attr[RC_TA_COUNT]; /* NULL: not given */
  const rc_section_entry *whole;             /* `none` (or a bad scalar) for the whole key */
  const rc_section_entry *first;             /* first entry seen, for its place and line */
} rc_tunable_entries;

/* an entry below tunables: into the list of tunables (by first appearance) */
rc_status rc_tune_take_tunable(const rc_section *sec, const rc_section_entry *e,
                               rc_tunable_entries *list, int *n, rc_diag *d);

/* one tunable from its entries into the spec (or nothing when `none` removed it) */
rc_status rc_tune_build_tunable(const rc_section *sec, const rc_tunable_entries *te,
                                rc_tune_spec *s, rc_diag *d);

/* ---- points and constraints (rc_tune_points.c, rc_tune_constraints.c) ---- */

/* a points.NAME.file / points.NAME.weight entry; into s unless check_only */
rc_status rc_tune_take_point(const rc_section *sec, const rc_section_entry *e, rc_tune_spec *s,
                             bool check_only, rc_diag *d);

/* a constraints.METRIC.STAT entry (or constraints / constraints.METRIC as a
 * mapping); into s unless check_only */
rc_status rc_tune_take_constraint(const rc_section *sec, const rc_section_entry *e,
                                  rc_tune_spec *s, bool check_only, rc_diag *d);

#endif

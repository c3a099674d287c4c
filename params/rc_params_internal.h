/* rc_params_internal.h - what the files of the params layer share and nobody
 * else uses: the one diagnostic helper, the unit suffix of messages, and the
 * type interface of the parameter types (one row per rc_param_type, the way
 * Redis keeps one typeInterface per config type): every operation that depends
 * on a parameter's type goes through rc_param_types[info->type]. */
#ifndef RC_PARAMS_INTERNAL_H
#define RC_PARAMS_INTERNAL_H

#include <stddef.h>
#include <stdio.h>

#include "params/rc_params.h"

#ifdef __GNUC__
#define RC_PRINTF_(f, a) __attribute__((format(printf, f, a)))
#else
#define RC_PRINTF_(f, a)
#endif

/* the one diagnostic helper of the layer: diag = "<where>: <prefix><key>: <what>"
 * ("file:12: spread.scenario.z: ..."), "<where>: <what>" when key is NULL; a NULL
 * prefix is empty; returns status */
rc_status rc_fail(rc_diag *d, rc_status status, const char *where, const char *prefix,
                  const char *key, const char *fmt, ...) RC_PRINTF_(6, 7);

/* the unit of a message value: " " and the unit, or "" and "" for a
 * dimensionless ("-") or step-counted ("steps") unit, for "%.15g%s%s" */
/* "file:line", "--set key.path=..." or "(default)": where parameter id of set s
 * came from, the start of a message about it */
const char *rc_param_where(const rc_param_set *s, rc_param_id id, char *buf, size_t size);

const char *rc_unit_space(const char *unit);
const char *rc_unit_text(const char *unit);

/* ---- the type interface ---- */

struct rc_loader;        /* rc_yaml_loader.h: the state of one load */
struct yaml_document_s;  /* libyaml */
struct yaml_node_s;

/* read a YAML value node into field f of a parameter (label names it in
 * messages); *mask gets the elements given (1 for a whole value) */
typedef rc_status (*rc_param_parse_fn)(struct rc_loader *L, struct yaml_document_s *doc,
                                       const struct yaml_node_s *node, const rc_param_info *info,
                                       const char *label, void *f, unsigned *mask);

/* what a parameter type does; f is the parameter's field in rc_params */
typedef struct rc_param_type_ops {
  const char *doc_name;             /* the reference's type column */
  const char *noun;                 /* "a boolean", for messages about the kind of key */
  size_t size;                      /* size of the field */
  const char *const *elements;      /* element names of a map type, else NULL */
  int first;                        /* first valid index of elements or of info->names */
  unsigned full_mask;               /* the elements a complete value has, one bit each */
  /* a numeric element as a double (NAN out of range); set it (ignored out of range) */
  double (*get)(const void *f, int element);
  void (*set)(void *f, int element, double value);
  /* the numeric elements [*first, end) that are range-checked; returns end */
  int (*range)(const void *f, int *first);
  /* "gearbox.ratio.R", "actuator.table_I[2]": the label of element e */
  void (*label)(const rc_param_info *info, const void *f, int e, char *buf, size_t size);
  /* the range check of a value (enum names, numeric ranges); NULL: none */
  rc_status (*check)(const rc_param_set *s, rc_param_id id, rc_diag *d);
  /* the value in YAML, and the comment after it (with the newline) */
  void (*dump)(FILE *out, const rc_param_info *info, const void *f, rc_dump_form form);
  void (*comment)(FILE *out, const rc_param_info *info, const void *f);
  /* the reference's range column */
  void (*doc_range)(FILE *out, const rc_param_info *info);
  rc_param_parse_fn parse;          /* rc_yaml_values.c */
  /* RC_OK when a spread may sample the key, else why not in err (rc_spread.c) */
  rc_status (*spreadable)(const rc_param_info *info, const void *f, char *err, size_t size);
} rc_param_type_ops;

extern const rc_param_type_ops rc_param_types[RC_PT_COUNT];

/* the type interface of a parameter, and its field in p */
#define RC_TYPE_OF(id) (&rc_param_types[rc_param_infos[id].type])
#define RC_FIELD(p, id) ((char *)(p) + rc_param_infos[id].offset)
#define RC_CFIELD(p, id) ((const char *)(p) + rc_param_infos[id].offset)

/* the function type of a parser (rc_param_parse_fn points to one) */
typedef rc_status rc_param_parse(struct rc_loader *L, struct yaml_document_s *doc,
                                 const struct yaml_node_s *node, const rc_param_info *info,
                                 const char *label, void *f, unsigned *mask);

/* the parsers of rc_yaml_values.c, one per shape of value */
rc_param_parse rc_yaml_parse_real, rc_yaml_parse_int, rc_yaml_parse_bool, rc_yaml_parse_enum,
    rc_yaml_parse_map, rc_yaml_parse_list, rc_yaml_parse_signal, rc_yaml_parse_optreal;

/* the spread checks of rc_spread.c */
rc_status rc_spread_ok(const rc_param_info *info, const void *f, char *err, size_t size);
rc_status rc_spread_no(const rc_param_info *info, const void *f, char *err, size_t size);
rc_status rc_spread_int(const rc_param_info *info, const void *f, char *err, size_t size);
rc_status rc_spread_signal(const rc_param_info *info, const void *f, char *err, size_t size);

/* (rc_check.c) the physics the ranges of single keys cannot say, which
 * rc_file_load_run checks (rc_check.h): the cone releases, the clutch oil gap is
 * a thin film, the cone film is a gap the ring closes, the grooves leave the film
 * its torque; on the nominal set (sp NULL) or
 * at the worst reach of the spreads of sp together (rc_spread_reach: a normal's
 * mean +- 6 sd). rc_cycle_check runs it on each cycle.per_gear model too */
struct rc_spread_set;
rc_status rc_check_physics(const rc_param_set *set, const struct rc_spread_set *sp, rc_diag *d);

#endif

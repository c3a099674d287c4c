/* rc_params.h - the parameter set of one railcal run, as read from YAML.
 *
 * struct rc_params is generated from the table in rc_param_table.h. Values are
 * stored in each key's documented unit (SPEC section 7: angles in degrees, pitch,
 * clearance and z in mm, everything else SI), so that `params dump` prints them
 * as the shortest text that reads back to the same double (rc_units_exact) and a
 * dump read back reproduces them bit for bit. The compile step
 * (params/rc_compile.h) converts to SI once when it builds the model.
 *
 * rc_params is plain data: it can be copied with = and holds no pointers. */
#ifndef RC_PARAMS_H
#define RC_PARAMS_H

#include <stdbool.h>
#include <stdio.h>

#include "core/rc_enums.h"
#include "core/rc_limits.h"
#include "core/rc_status.h"
#include "params/rc_param_table.h"


/* a list of reals in the key's unit */
typedef struct rc_list {
  int n;                  /* number of values */
  double v[RC_LIST_MAX];  /* values [key unit] */
} rc_list;

/* a driving signal: a constant (n == 1, value v[0]) or a piecewise-linear table
 * (n >= 2, strictly increasing t, held constant outside [t[0], t[n-1]]) */
typedef struct rc_signal {
  int n;                    /* 1: constant; >= 2: table points */
  double t[RC_SIGNAL_MAX];  /* time of each point [s] */
  double v[RC_SIGNAL_MAX];  /* value at each point [key unit] */
} rc_signal;

/* a real that may be absent: `none` in a file */
typedef struct rc_opt_real {
  bool has;  /* a value is given */
  double v;  /* the value [key unit]; 0 when none */
} rc_opt_real;

/* C type of each parameter type of the table */
#define RC_DECL_REAL(f) double f;
#define RC_DECL_INT(f) int f;
#define RC_DECL_BOOL(f) bool f;
#define RC_DECL_ENUM_DRAG(f) rc_drag_model f;
#define RC_DECL_ENUM_REFLECT(f) rc_reflection f;
#define RC_DECL_ENUM_COMMAND(f) rc_command f;
#define RC_DECL_ENUM_MODE(f) rc_mode f;
#define RC_DECL_ENUM_START(f) rc_start f;
#define RC_DECL_ENUM_PLAN(f) rc_plan f;
#define RC_DECL_GEAR(f) rc_gear f;
#define RC_DECL_GEARMAP(f) double f[RC_GEAR_COUNT_]; /* indexed by rc_gear, [0] unused */
#define RC_DECL_SHAFTMAP(f) double f[RC_SHAFT_COUNT_];
#define RC_DECL_LIST(f) rc_list f;
#define RC_DECL_SIGNAL(f) rc_signal f;
#define RC_DECL_OPTREAL(f) rc_opt_real f;

/* the complete parameter set, one field per table row (see rc_param_table.h for
 * each field's key, unit and meaning) */
typedef struct rc_params {
#define RC_PARAM_FIELD_(type, sec, key, field, unit, def, lo, hi, flags, help, model) \
  RC_DECL_##type(field)
  RC_PARAM_TABLE(RC_PARAM_FIELD_)
#undef RC_PARAM_FIELD_
} rc_params;

/* parameter types of the table */
typedef enum rc_param_type {
  RC_PT_REAL,
  RC_PT_INT,
  RC_PT_BOOL,
  RC_PT_ENUM_DRAG,
  RC_PT_ENUM_REFLECT,
  RC_PT_ENUM_COMMAND,
  RC_PT_ENUM_MODE,
  RC_PT_ENUM_START,
  RC_PT_ENUM_PLAN,
  RC_PT_GEAR,
  RC_PT_GEARMAP,
  RC_PT_SHAFTMAP,
  RC_PT_LIST,
  RC_PT_SIGNAL,
  RC_PT_OPTREAL,
  RC_PT_COUNT
} rc_param_type;

/* index of each parameter in the table: RC_P_<field> */
typedef enum rc_param_id {
#define RC_PARAM_ID_(type, sec, key, field, unit, def, lo, hi, flags, help, model) RC_P_##field,
  RC_PARAM_TABLE(RC_PARAM_ID_)
#undef RC_PARAM_ID_
  RC_PARAM_COUNT
} rc_param_id;

/* one row of the table, for code that walks all parameters */
typedef struct rc_param_info {
  rc_param_type type;
  const char *section;      /* "controller.presync" */
  const char *key;          /* "Kp" */
  const char *path;         /* "controller.presync.Kp" */
  const char *unit;         /* documented unit, "-" dimensionless */
  const char *def;          /* YAML text of the default ("=a.b": copy of key a.b) */
  double lo, hi;            /* range, in the documented unit */
  unsigned flags;           /* RC_REQ, RC_LO_OPEN, RC_HI_OPEN */
  const char *help;
  const char *const *names; /* allowed names for enum and gear types, else NULL */
  size_t offset;            /* offsetof(rc_params, field) */
} rc_param_info;

extern const rc_param_info rc_param_infos[RC_PARAM_COUNT];

/* where each value came from: file and line, for error messages */
typedef struct rc_param_origin {
  const char *file[RC_PARAM_COUNT]; /* NULL: the default; "--set" for overrides */
  int line[RC_PARAM_COUNT];         /* 1-based line, 0 when not from a file */
  bool first[RC_PARAM_COUNT];       /* blamed before any other origin: a value a check
                                       put there (a cycle.per_gear entry's) */
} rc_param_origin;

/* a loaded parameter set: the values, their origins and the files they came from
 * (the file names the origins point to are owned here) */
typedef struct rc_param_set {
  rc_params p;
  rc_param_origin origin;
  char files[8][512];  /* the file and its base: chain, outermost first */
  int n_files;
} rc_param_set;

/* limits of the input the loader reads, checked before libyaml sees the text (its
 * scanner is quadratic in the nesting depth) and before keys are compared */
#define RC_FILE_BYTES_MAX (1 << 20) /* a parameter file or a --set value [bytes] */
#define RC_NEST_MAX 64              /* nested mappings and lists (flow and block) */
#define RC_MAPPING_KEYS_MAX 1000    /* keys of one mapping */

/* index of a parameter by its dotted path ("synchronizer.x_ring"), or -1 */
int rc_param_find(const char *path);

/* load a parameter file (following its `base:` chain), apply the "key.path=value"
 * overrides in order, fill optional defaults, then validate: every missing
 * required key, unknown key, bad unit, malformed value, value out of range,
 * inconsistent geometry or invalid gear pair is an error whose diag->msg names
 * the file, line and key. On error the set is left in an unspecified state. */
rc_status rc_params_load(const char *path, const char *const *overrides, int n_overrides,
                         rc_param_set *set, rc_diag *diag);

/* apply one "key.path=value" override (value is YAML, units allowed) */
rc_status rc_params_override(rc_param_set *set, const char *assignment, rc_diag *diag);

/* range and consistency checks of a complete set (rc_params_load calls it) */
rc_status rc_params_validate(const rc_param_set *set, rc_diag *diag);

/* most changed parameters rc_params_validate_changed checks one by one (more:
 * every range check) */
#define RC_CHANGED_MAX 64

/* rc_params_validate of a set that differs from one that passed it only in the
 * parameters changed[0 .. n) (any order, repeats allowed), such as a sweep's
 * sample: the range checks of those and every cross-field check, the same
 * status and message as rc_params_validate gives the set */
rc_status rc_params_validate_changed(const rc_param_set *set, const rc_param_id *changed, int n,
                                     rc_diag *diag);

/* print the complete effective set in the SPEC Appendix A layout, every value in
 * its documented unit as the shortest of %.15g, %.16g, %.17g that reads back to
 * the same double (rc_units_exact_value: 1e-05, not 1.0000000000000001e-05; an
 * angular speed above RC_BARE_ANGVEL_MAX_RPM with its unit written out, as a
 * bare one is refused): the output is a valid parameter file that reproduces
 * the set bit for bit */
void rc_params_dump(const rc_params *p, FILE *out);

/* how a dump writes its numbers: shortest exact (rc_params_dump), or as results
 * databases store them (rc_params_dump_stored) */
typedef enum rc_dump_form { RC_DUMP_SHORTEST, RC_DUMP_STORED } rc_dump_form;

/* the same set as a results database stores it and fingerprints it (its
 * run.params_dump): every number with %.17g, bare, as every version before
 * the shortest form stored it, so a database made before resumes and merges
 * with runs of this one (resume compares the texts) */
void rc_params_dump_stored(const rc_params *p, FILE *out);

/* real value of a numeric parameter, in its documented unit; element selects
 * the gear (GEARMAP), shaft (SHAFTMAP) or index (LIST), else 0. An OPTREAL that
 * is none reads as NAN; setting it gives it a value. */
double rc_param_get(const rc_params *p, rc_param_id id, int element);
void rc_param_set_value(rc_params *p, rc_param_id id, int element, double value);

/* print a Markdown reference of every key (path, type, unit, default or
 * "required (thesis: X)", range, help) and of the accepted unit strings: the
 * text of docs/parameters.md */
void rc_params_write_reference(FILE *out);

#endif

/* rc_params.c - the parameter table as data: lookup, access, validation, dump and
 * the Markdown reference. Everything here walks rc_param_infos[]; the only
 * per-key code is the list of cross-field checks. */
#include "params/rc_params.h"

#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>

#include "params/rc_compile.h"
#include "params/rc_params_internal.h"
#include "params/rc_units.h"

/* name list of each parameter type (enum and gear types only) */
#define RC_NAMES_REAL NULL
#define RC_NAMES_INT NULL
#define RC_NAMES_BOOL NULL
#define RC_NAMES_ENUM_DRAG rc_drag_model_names
#define RC_NAMES_ENUM_REFLECT rc_reflection_names
#define RC_NAMES_ENUM_COMMAND rc_command_names
#define RC_NAMES_ENUM_MODE rc_mode_names
#define RC_NAMES_ENUM_START rc_start_names
#define RC_NAMES_ENUM_PLAN rc_plan_names
#define RC_NAMES_GEAR rc_gear_names
#define RC_NAMES_GEARMAP NULL
#define RC_NAMES_SHAFTMAP NULL
#define RC_NAMES_LIST NULL
#define RC_NAMES_SIGNAL NULL
#define RC_NAMES_OPTREAL NULL

const rc_param_info rc_param_infos[RC_PARAM_COUNT] = {
/* clang-format off */
#define RC_PARAM_INFO_(type, sec, key, field, unit, def, lo, hi, flags, help, model)  \
  {RC_PT_##type, sec, key, sec "." key, unit, def, lo, hi, flags, help, RC_NAMES_##type, \
   offsetof(rc_params, field)},
    RC_PARAM_TABLE(RC_PARAM_INFO_)
/* clang-format on */
#undef RC_PARAM_INFO_
};

/* relative tolerance of the chamfer geometry check (tan 45 deg != 1 in doubles) */
#define RC_GEOMETRY_RTOL 1e-9

int rc_param_find(const char *path) {
  if (!path) return -1;
  for (int i = 0; i < RC_PARAM_COUNT; i++)
    if (strcmp(rc_param_infos[i].path, path) == 0) return i;
  return -1;
}

/* ---- diagnostics ---- */

rc_status rc_fail(rc_diag *d, rc_status status, const char *where, const char *prefix,
                  const char *key, const char *fmt, ...) {
  int n;
  if (key)
    n = snprintf(d->msg, sizeof d->msg, "%s: %s%s: ", where, prefix ? prefix : "", key);
  else
    n = snprintf(d->msg, sizeof d->msg, "%s: ", where);
  if (n < 0 || (size_t)n >= sizeof d->msg) return status;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(d->msg + n, sizeof d->msg - (size_t)n, fmt, ap);
  va_end(ap);
  return status;
}

static bool rc_from_set(const char *file) { return file && strcmp(file, "--set") == 0; }

/* "file:line", "--set key=..." or "default" for the origin of a parameter */
static void rc_origin_text(const rc_param_set *s, rc_param_id id, char *buf, size_t size) {
  const char *file = s->origin.file[id];
  if (!file)
    snprintf(buf, size, "default");
  else if (rc_from_set(file))
    snprintf(buf, size, "--set %s=...", rc_param_infos[id].path);
  else
    snprintf(buf, size, "%s:%d", file, s->origin.line[id]);
}

/* the start of a message about parameter id: its origin, "(default)" for a default */
const char *rc_param_where(const rc_param_set *s, rc_param_id id, char *buf, size_t size) {
  char loc[600];
  rc_origin_text(s, id, loc, sizeof loc);
  snprintf(buf, size, s->origin.file[id] ? "%s" : "(%s)", loc);
  return buf;
}

/* the key of a message about parameter id: key, or the parameter's path */
static const char *rc_key_or_path(const char *key, rc_param_id id) {
  return key ? key : rc_param_infos[id].path;
}

/* rc_fail for parameter id of set s: "<origin of id>: <key or its path>: <what>" */
#define rc_param_fail(d, s, id, key, status, ...)                               \
  rc_fail((d), (status), rc_param_where((s), (id), (char[604]){""}, 604), NULL, \
          rc_key_or_path((key), (id)), __VA_ARGS__)

/* " unit" for messages, empty for dimensionless keys */
static const char *rc_unit_sfx(const rc_param_info *info, char *buf, size_t size) {
  snprintf(buf, size, "%s%s", rc_unit_space(info->unit), rc_unit_text(info->unit));
  return buf;
}

/* ---- the type interface ---- */

/* number of names in a NULL-terminated list */
static int rc_names_count(const char *const *names) {
  int n = 0;
  while (names && names[n]) n++;
  return n;
}

/* a double as an int: rounded to nearest, out of range and NaN to INT_MIN */
static int rc_to_int(double value) {
  if (!(value > (double)INT_MIN - 0.5 && value < (double)INT_MAX + 0.5)) return INT_MIN;
  return (int)lround(value);
}

/* get and set */
static double rc_get_real(const void *f, int e) { return (void)e, *(const double *)f; }
static void rc_set_real(void *f, int e, double v) { (void)e, *(double *)f = v; }
static double rc_get_int(const void *f, int e) { return (void)e, *(const int *)f; }
static void rc_set_int(void *f, int e, double v) { (void)e, *(int *)f = rc_to_int(v); }
static double rc_get_bool(const void *f, int e) { return (void)e, *(const bool *)f ? 1.0 : 0.0; }
static void rc_set_bool(void *f, int e, double v) { (void)e, *(bool *)f = v != 0; }
static double rc_get_gears(const void *f, int e) {
  return (e >= 0 && e < RC_GEAR_COUNT_) ? ((const double *)f)[e] : NAN;
}
static void rc_set_gears(void *f, int e, double v) {
  if (e >= 0 && e < RC_GEAR_COUNT_) ((double *)f)[e] = v;
}
static double rc_get_shafts(const void *f, int e) {
  return (e >= 0 && e < RC_SHAFT_COUNT_) ? ((const double *)f)[e] : NAN;
}
static void rc_set_shafts(void *f, int e, double v) {
  if (e >= 0 && e < RC_SHAFT_COUNT_) ((double *)f)[e] = v;
}
static double rc_get_list(const void *f, int e) {
  return (e >= 0 && e < RC_LIST_MAX) ? ((const rc_list *)f)->v[e] : NAN;
}
static void rc_set_list(void *f, int e, double v) {
  if (e >= 0 && e < ((rc_list *)f)->n) ((rc_list *)f)->v[e] = v;
}
static double rc_get_signal(const void *f, int e) {
  return (e >= 0 && e < RC_SIGNAL_MAX) ? ((const rc_signal *)f)->v[e] : NAN;
}
static void rc_set_signal(void *f, int e, double v) {
  if (e >= 0 && e < ((rc_signal *)f)->n) ((rc_signal *)f)->v[e] = v;
}

static double rc_get_opt(const void *f, int e) {
  const rc_opt_real *o = (const rc_opt_real *)f;
  return (void)e, o->has ? o->v : NAN;
}
static void rc_set_opt(void *f, int e, double v) {
  rc_opt_real *o = (rc_opt_real *)f;
  (void)e;
  o->has = true;
  o->v = v;
}

/* the C type behind each enum-like parameter type */
#define RC_ENUM_TYPES(X)         \
  X(ENUM_DRAG, rc_drag_model)    \
  X(ENUM_REFLECT, rc_reflection) \
  X(ENUM_COMMAND, rc_command)    \
  X(ENUM_MODE, rc_mode)          \
  X(ENUM_START, rc_start)        \
  X(ENUM_PLAN, rc_plan)          \
  X(GEAR, rc_gear)

#define RC_ENUM_ACCESS_(T, ctype)                   \
  static double rc_get_##T(const void *f, int e) {  \
    return (void)e, (double)(int)*(const ctype *)f; \
  }                                                 \
  static void rc_set_##T(void *f, int e, double v) { (void)e, *(ctype *)f = (ctype)rc_to_int(v); }
RC_ENUM_TYPES(RC_ENUM_ACCESS_)
#undef RC_ENUM_ACCESS_

/* the numeric elements that are range-checked */
static int rc_range_none(const void *f, int *first) { return (void)f, *first = 0, 0; }
static int rc_range_one(const void *f, int *first) { return (void)f, *first = 0, 1; }
static int rc_range_gears(const void *f, int *first) { return (void)f, *first = 1, RC_GEAR_COUNT_; }
static int rc_range_shafts(const void *f, int *first) {
  return (void)f, *first = 0, RC_SHAFT_COUNT_;
}
static int rc_range_list(const void *f, int *first) { return *first = 0, ((const rc_list *)f)->n; }
static int rc_range_signal(const void *f, int *first) {
  return *first = 0, ((const rc_signal *)f)->n;
}
static int rc_range_opt(const void *f, int *first) {
  return *first = 0, ((const rc_opt_real *)f)->has ? 1 : 0;
}

/* element labels ("gearbox.ratio.R", "actuator.table_I[2]") */
static void rc_label_plain(const rc_param_info *info, const void *f, int e, char *buf,
                           size_t size) {
  (void)f, (void)e;
  snprintf(buf, size, "%s", info->path);
}
static void rc_label_gears(const rc_param_info *info, const void *f, int e, char *buf,
                           size_t size) {
  (void)f;
  snprintf(buf, size, "%s.%s", info->path, rc_gear_names[e]);
}
static void rc_label_shafts(const rc_param_info *info, const void *f, int e, char *buf,
                            size_t size) {
  (void)f;
  snprintf(buf, size, "%s.%s", info->path, rc_shaft_names[e]);
}
static void rc_label_list(const rc_param_info *info, const void *f, int e, char *buf, size_t size) {
  (void)f;
  snprintf(buf, size, "%s[%d]", info->path, e);
}
static void rc_label_signal(const rc_param_info *info, const void *f, int e, char *buf,
                            size_t size) {
  if (((const rc_signal *)f)->n == 1)
    snprintf(buf, size, "%s", info->path);
  else
    snprintf(buf, size, "%s.v[%d]", info->path, e);
}

/* range check of one numeric parameter, every element */
static rc_status rc_check_range(const rc_param_set *s, rc_param_id id, rc_diag *d) {
  const rc_param_info *info = &rc_param_infos[id];
  const rc_param_type_ops *t = RC_TYPE_OF(id);
  const void *f = RC_CFIELD(&s->p, id);
  char label[160], u[32];
  int first = 0, end = t->range(f, &first);
  for (int e = first; e < end; e++) {
    double v = t->get(f, e);
    bool lo_open = info->flags & RC_LO_OPEN, hi_open = info->flags & RC_HI_OPEN;
    bool lo_ok = lo_open ? v > info->lo : v >= info->lo;
    bool hi_ok = hi_open ? v < info->hi : v <= info->hi;
    if (lo_ok && hi_ok) continue;
    /* the message only for a value out of range: a sweep checks every sample */
    rc_unit_sfx(info, u, sizeof u);
    t->label(info, f, e, label, sizeof label);
    if (!lo_ok)
      return rc_param_fail(d, s, id, label, RC_ERR_RANGE,
                           "%.15g%s is out of range; expected %s %.15g%s", v, u,
                           lo_open ? ">" : ">=", info->lo, u);
    return rc_param_fail(d, s, id, label, RC_ERR_RANGE,
                         "%.15g%s is out of range; expected %s %.15g%s", v, u,
                         hi_open ? "<" : "<=", info->hi, u);
  }
  return RC_OK;
}

/* an enum or gear value must be one of its names (a gear not "0") */
static rc_status rc_check_name(const rc_param_set *s, rc_param_id id, rc_diag *d) {
  const rc_param_info *info = &rc_param_infos[id];
  int lo = RC_TYPE_OF(id)->first;
  int v = (int)RC_TYPE_OF(id)->get(RC_CFIELD(&s->p, id), 0);
  if (v >= lo && v < rc_names_count(info->names)) return RC_OK;
  char list[256] = "";
  size_t n = 0;
  for (int i = lo; info->names[i] && n < sizeof list; i++) {
    int w = snprintf(list + n, sizeof list - n, "%s%s", i > lo ? ", " : "", info->names[i]);
    if (w > 0) n += (size_t)w;
  }
  return rc_param_fail(d, s, id, NULL, RC_ERR_RANGE, "%d is not a valid value; expected one of %s",
                       v, list);
}

/* one value in unit, exact and readable back (rc_units_exact_value) */
static void rc_dump_number(FILE *out, double v, const char *unit, rc_dump_form form) {
  char text[RC_EXACT_TEXT_MAX + 32];
  if (form == RC_DUMP_STORED) /* as every earlier version stored it: 17 digits, bare */
    snprintf(text, sizeof text, "%.17g", v);
  else
    rc_units_exact_value(text, sizeof text, v, unit);
  fputs(text, out);
}

/* a flow sequence of reals in unit */
static void rc_dump_reals(FILE *out, const double *v, int n, const char *unit,
                          rc_dump_form form) {
  fputc('[', out);
  for (int i = 0; i < n; i++) {
    if (i) fputs(", ", out);
    rc_dump_number(out, v[i], unit, form);
  }
  fputc(']', out);
}

/* a flow mapping of names to reals in unit; names[first..] label v[first..] */
static void rc_dump_names(FILE *out, const double *v, const char *const *names, int first,
                          const char *unit, rc_dump_form form) {
  fputc('{', out);
  for (int i = first; names[i]; i++) {
    fprintf(out, "%s%s: ", i > first ? ", " : "", names[i]);
    rc_dump_number(out, v[i], unit, form);
  }
  fputc('}', out);
}

/* the values in YAML */
static void rc_dump_real(FILE *out, const rc_param_info *info, const void *f, rc_dump_form form) {
  rc_dump_number(out, *(const double *)f, info->unit, form);
}
static void rc_dump_int(FILE *out, const rc_param_info *info, const void *f, rc_dump_form form) {
  (void)info, (void)form;
  fprintf(out, "%d", *(const int *)f);
}
static void rc_dump_bool(FILE *out, const rc_param_info *info, const void *f, rc_dump_form form) {
  (void)info, (void)form;
  fputs(*(const bool *)f ? "true" : "false", out);
}
static void rc_dump_enum(FILE *out, const rc_param_info *info, const void *f, rc_dump_form form) {
  (void)form;
  int v = (int)rc_param_types[info->type].get(f, 0);
  fputs(v >= 0 && v < rc_names_count(info->names) ? info->names[v] : "?", out);
}
static void rc_dump_map(FILE *out, const rc_param_info *info, const void *f, rc_dump_form form) {
  const rc_param_type_ops *t = &rc_param_types[info->type];
  rc_dump_names(out, (const double *)f, t->elements, t->first, info->unit, form);
}
static void rc_dump_list(FILE *out, const rc_param_info *info, const void *f, rc_dump_form form) {
  rc_dump_reals(out, ((const rc_list *)f)->v, ((const rc_list *)f)->n, info->unit, form);
}
static void rc_dump_signal(FILE *out, const rc_param_info *info, const void *f, rc_dump_form form) {
  const rc_signal *sg = (const rc_signal *)f;
  if (sg->n == 1) {
    rc_dump_number(out, sg->v[0], info->unit, form);
    return;
  }
  fputs("{t: ", out);
  rc_dump_reals(out, sg->t, sg->n, "s", form);
  fputs(", v: ", out);
  rc_dump_reals(out, sg->v, sg->n, info->unit, form);
  fputc('}', out);
}

static void rc_dump_opt(FILE *out, const rc_param_info *info, const void *f, rc_dump_form form) {
  const rc_opt_real *o = (const rc_opt_real *)f;
  if (o->has)
    rc_dump_number(out, o->v, info->unit, form);
  else
    fputs("none", out);
}

/* the trailing comment of a dumped row: its unit, or the names of an enum */
static void rc_comment_unit(FILE *out, const rc_param_info *info, const void *f) {
  (void)f;
  if (strcmp(info->unit, "-") != 0) fprintf(out, "  # %s", info->unit);
  fputc('\n', out);
}
static void rc_comment_names(FILE *out, const rc_param_info *info, const void *f) {
  (void)f;
  fputs("  #", out);
  for (int i = 0; info->names[i]; i++) fprintf(out, "%s %s", i ? " |" : "", info->names[i]);
  fputc('\n', out);
}
static void rc_comment_signal(FILE *out, const rc_param_info *info, const void *f) {
  if (((const rc_signal *)f)->n <= 1) {
    rc_comment_unit(out, info, f);
    return;
  }
  fprintf(out, "  # %s (t in s)\n", info->unit);
}

/* the reference's range column: an interval, or the allowed values */
static void rc_doc_interval(FILE *out, const rc_param_info *info) {
  fprintf(out, "%s%g, %g%s", info->flags & RC_LO_OPEN ? "(" : "[", info->lo, info->hi,
          info->flags & RC_HI_OPEN ? ")" : "]");
}
static void rc_doc_bool(FILE *out, const rc_param_info *info) {
  (void)info;
  fputs("true, false", out);
}
static void rc_doc_gear(FILE *out, const rc_param_info *info) {
  (void)info;
  fputs("1–7, R", out);
}
static void rc_doc_names(FILE *out, const rc_param_info *info) {
  for (int i = 0; info->names[i]; i++) fprintf(out, "%s`%s`", i ? ", " : "", info->names[i]);
}

#define RC_FULL_GEARS (((1u << RC_GEAR_COUNT_) - 1) & ~1u)
#define RC_FULL_SHAFTS ((1u << RC_SHAFT_COUNT_) - 1)

/* clang-format off */
/* one enum-like type: a name from info->names (from index first) */
#define RC_ENUM_OPS_(T, ctype, doc, noun, first, comment, doc_range)                     \
  [RC_PT_##T] = {doc, noun, sizeof(ctype), NULL, first, 1u, rc_get_##T, rc_set_##T,      \
                 rc_range_none, rc_label_plain, rc_check_name, rc_dump_enum, comment,    \
                 doc_range, rc_yaml_parse_enum, rc_spread_no}
#define RC_ENUM_NAME_OPS_(T, ctype) \
  RC_ENUM_OPS_(T, ctype, "name", "a name", 0, rc_comment_names, rc_doc_names),

const rc_param_type_ops rc_param_types[RC_PT_COUNT] = {
  [RC_PT_REAL] = {"real", "a real", sizeof(double), NULL, 0, 1u, rc_get_real, rc_set_real,
                  rc_range_one, rc_label_plain, rc_check_range, rc_dump_real, rc_comment_unit,
                  rc_doc_interval, rc_yaml_parse_real, rc_spread_ok},
  [RC_PT_INT] = {"integer", "an integer", sizeof(int), NULL, 0, 1u, rc_get_int, rc_set_int,
                 rc_range_one, rc_label_plain, rc_check_range, rc_dump_int, rc_comment_unit,
                 rc_doc_interval, rc_yaml_parse_int, rc_spread_int},
  [RC_PT_BOOL] = {"bool", "a boolean", sizeof(bool), NULL, 0, 1u, rc_get_bool, rc_set_bool,
                  rc_range_none, rc_label_plain, NULL, rc_dump_bool, rc_comment_unit,
                  rc_doc_bool, rc_yaml_parse_bool, rc_spread_no},
  RC_ENUM_NAME_OPS_(ENUM_DRAG, rc_drag_model)
  RC_ENUM_NAME_OPS_(ENUM_REFLECT, rc_reflection)
  RC_ENUM_NAME_OPS_(ENUM_COMMAND, rc_command)
  RC_ENUM_NAME_OPS_(ENUM_MODE, rc_mode)
  RC_ENUM_NAME_OPS_(ENUM_START, rc_start)
  RC_ENUM_NAME_OPS_(ENUM_PLAN, rc_plan)
  RC_ENUM_OPS_(GEAR, rc_gear, "gear", "a gear", 1, rc_comment_unit, rc_doc_gear),
  [RC_PT_GEARMAP] = {"map gear → real", "a gear map", sizeof(double[RC_GEAR_COUNT_]),
                     rc_gear_names, 1, RC_FULL_GEARS, rc_get_gears, rc_set_gears,
                     rc_range_gears, rc_label_gears, rc_check_range, rc_dump_map,
                     rc_comment_unit, rc_doc_interval, rc_yaml_parse_map, rc_spread_ok},
  [RC_PT_SHAFTMAP] = {"map shaft → real", "a shaft map", sizeof(double[RC_SHAFT_COUNT_]),
                      rc_shaft_names, 0, RC_FULL_SHAFTS, rc_get_shafts, rc_set_shafts,
                      rc_range_shafts, rc_label_shafts, rc_check_range, rc_dump_map,
                      rc_comment_unit, rc_doc_interval, rc_yaml_parse_map, rc_spread_ok},
  [RC_PT_LIST] = {"list of reals", "a list", sizeof(rc_list), NULL, 0, 1u, rc_get_list,
                  rc_set_list, rc_range_list, rc_label_list, rc_check_range, rc_dump_list,
                  rc_comment_unit, rc_doc_interval, rc_yaml_parse_list, rc_spread_no},
  [RC_PT_SIGNAL] = {"signal", "a signal", sizeof(rc_signal), NULL, 0, 1u, rc_get_signal,
                    rc_set_signal, rc_range_signal, rc_label_signal, rc_check_range,
                    rc_dump_signal, rc_comment_signal, rc_doc_interval, rc_yaml_parse_signal,
                    rc_spread_signal},
  [RC_PT_OPTREAL] = {"real or none", "a real or none", sizeof(rc_opt_real), NULL, 0, 1u,
                     rc_get_opt, rc_set_opt, rc_range_opt, rc_label_plain, rc_check_range,
                     rc_dump_opt, rc_comment_unit, rc_doc_interval, rc_yaml_parse_optreal,
                     rc_spread_ok},
};
/* clang-format on */
#undef RC_ENUM_NAME_OPS_
#undef RC_ENUM_OPS_

/* ---- access ---- */

double rc_param_get(const rc_params *p, rc_param_id id, int element) {
  if ((int)id < 0 || id >= RC_PARAM_COUNT) return NAN;
  return RC_TYPE_OF(id)->get(RC_CFIELD(p, id), element);
}

void rc_param_set_value(rc_params *p, rc_param_id id, int element, double value) {
  if ((int)id < 0 || id >= RC_PARAM_COUNT) return;
  RC_TYPE_OF(id)->set(RC_FIELD(p, id), element, value);
}

/* how directly the user gave a parameter: -1 for a cycle.per_gear value, 0 for
 * --set, 1 + k for files[k] (the outermost file first), large for a default */
static int rc_origin_rank(const rc_param_set *s, rc_param_id id) {
  const char *file = s->origin.file[id];
  if (s->origin.first[id]) return -1;
  if (!file) return 1000;
  if (rc_from_set(file)) return 0;
  for (int k = 0; k < s->n_files; k++)
    if (file == s->files[k]) return 1 + k;
  return 999;
}

/* of the parameters named in a message, the one to blame: the one given most
 * directly (--set, then the outermost file), ties in order of preference */
static rc_param_id rc_blame(const rc_param_set *s, const rc_param_id *ids, int n) {
  rc_param_id best = ids[0];
  for (int i = 1; i < n; i++)
    if (rc_origin_rank(s, ids[i]) < rc_origin_rank(s, best)) best = ids[i];
  return best;
}

/* name of b in a message about a: the short key in the same section, else the path */
static const char *rc_name_near(rc_param_id a, rc_param_id b) {
  const rc_param_info *ia = &rc_param_infos[a], *ib = &rc_param_infos[b];
  return strcmp(ia->section, ib->section) == 0 ? ib->key : ib->path;
}

/* ---- range validation ---- */

static rc_status rc_check_ranges(const rc_param_set *s, rc_diag *d) {
  for (int i = 0; i < RC_PARAM_COUNT; i++) {
    const rc_param_type_ops *t = RC_TYPE_OF(i);
    rc_status st = t->check ? t->check(s, (rc_param_id)i, d) : RC_OK;
    if (st != RC_OK) return st;
  }
  return RC_OK;
}

/* ---- cross-field checks ---- */

/* a < b (strict) or a <= b, both in the same unit; rule is the "expected" text;
 * mm_a: a blamed value of a that a/1000 (mm written bare) fixes gets a hint */
static rc_status rc_check_order(const rc_param_set *s, rc_diag *d, rc_status status, rc_param_id a,
                                rc_param_id b, bool strict, const char *rule, bool mm_a) {
  double va = rc_param_get(&s->p, a, 0), vb = rc_param_get(&s->p, b, 0);
  if (strict ? va < vb : va <= vb) return RC_OK;
  rc_param_id pref[2] = {b, a};
  rc_param_id who = rc_blame(s, pref, 2), other = who == a ? b : a;
  char u[32], where[600], hint[300];
  rc_units_mm_hint(hint, sizeof hint, va,
                   mm_a && who == a && (strict ? va / 1000 < vb : va / 1000 <= vb));
  rc_unit_sfx(&rc_param_infos[a], u, sizeof u);
  rc_origin_text(s, other, where, sizeof where);
  const char *rel = who == b ? (strict ? "greater than" : "greater than or equal to")
                             : (strict ? "less than" : "less than or equal to");
  return rc_param_fail(d, s, who, NULL, status,
                       "%s = %.15g%s is not %s %s = %.15g%s (%s); expected %s%s",
                       rc_param_infos[who].key, rc_param_get(&s->p, who, 0), u, rel,
                       rc_name_near(who, other), rc_param_get(&s->p, other, 0), u, where, rule,
                       hint);
}

/* one order between two parameters: a < b (strict) or a <= b, the status and
 * the rule (a whole chain's, when the order is a link of one) of its breach */
typedef struct rc_order {
  rc_param_id a, b;
  bool strict;
  rc_status status;
  const char *rule;
  bool mm_a; /* a in m: a bare value in mm breaks the order (rc_check_order) */
} rc_order;

static const char rc_rule_travel[] = "x_ring < x_ring_free < x_gear < x_in";
static const char rc_rule_radii[] = "r1 < r2, r1 <= r_m <= r2 and r_e > r1";

/* the orders of the geometry in turn: travel, cone, radii, spring */
static const rc_order rc_orders[] = {
    {RC_P_x_ring, RC_P_x_ring_free, true, RC_ERR_GEOMETRY, rc_rule_travel, false},
    {RC_P_x_ring_free, RC_P_x_gear, true, RC_ERR_GEOMETRY, rc_rule_travel, false},
    {RC_P_x_gear, RC_P_x_in, true, RC_ERR_GEOMETRY, rc_rule_travel, false},
    {RC_P_h_min, RC_P_h0, false, RC_ERR_GEOMETRY, "h_min <= h0 (the film thins over P1)", true},
    {RC_P_S1, RC_P_S2, true, RC_ERR_RANGE, "S1 < S2 (mixed lubrication between them)", false},
    {RC_P_r1, RC_P_r2, true, RC_ERR_GEOMETRY, rc_rule_radii, false},
    {RC_P_r1, RC_P_r_m, false, RC_ERR_GEOMETRY, rc_rule_radii, false},
    {RC_P_r_m, RC_P_r2, false, RC_ERR_GEOMETRY, rc_rule_radii, false},
    {RC_P_r1, RC_P_r_e, true, RC_ERR_GEOMETRY, rc_rule_radii, false},
    {RC_P_y_max, RC_P_L_spring, true, RC_ERR_GEOMETRY,
     "y_max < L_spring (the spring cannot be compressed to zero)", true},
    {RC_P_L_spring, RC_P_L_spring0, false, RC_ERR_GEOMETRY,
     "L_spring <= L_spring0 (the detent spring pushes, never pulls)", false},
};

/* the first broken order reported */
static rc_status rc_check_orders(const rc_param_set *s, rc_diag *d) {
  for (size_t i = 0; i < sizeof rc_orders / sizeof rc_orders[0]; i++) {
    const rc_order *o = &rc_orders[i];
    rc_status st = rc_check_order(s, d, o->status, o->a, o->b, o->strict, o->rule, o->mm_a);
    if (st != RC_OK) return st;
  }
  return RC_OK;
}

/* the grooves leave a cone: b_i = b - n_grooves*a/2 > 0 in (4.9), (4.10), or a is mm */
static rc_status rc_check_grooves(const rc_param_set *s, rc_diag *d) {
  const rc_params *p = &s->p;
  double b_i = p->b - p->n_grooves * p->a / 2;
  if (b_i > 0.0) return RC_OK;
  rc_param_id pref[3] = {RC_P_a, RC_P_n_grooves, RC_P_b};
  rc_param_id who = rc_blame(s, pref, 3);
  char hint[300];
  rc_units_mm_hint(hint, sizeof hint, p->a, who == RC_P_a && p->b - p->n_grooves * p->a / 2000 > 0);
  return rc_param_fail(
      d, s, who, NULL, RC_ERR_GEOMETRY,
      "the grooves are wider than the cone: b - n_grooves*a/2 = %.15g m - %d*%.15g "
      "m/2 = %.6g m; expected b > n_grooves*a/2%s",
      p->b, p->n_grooves, p->a, b_i, hint);
}

/* the valve table: equal lengths, currents from >= 0 strictly increasing */
static rc_status rc_check_valve(const rc_param_set *s, rc_diag *d) {
  const rc_list *ti = &s->p.table_I, *tp = &s->p.table_p;
  if (ti->n != tp->n) {
    char where[600];
    rc_param_id pref[2] = {RC_P_table_p, RC_P_table_I};
    rc_param_id who = rc_blame(s, pref, 2);
    bool by_i = who == RC_P_table_I;
    rc_origin_text(s, by_i ? RC_P_table_p : RC_P_table_I, where, sizeof where);
    return rc_param_fail(d, s, who, NULL, RC_ERR_VALUE,
                         "%s has %d points but %s (%s) has %d; expected one pressure for each "
                         "current point",
                         by_i ? "table_I" : "table_p", by_i ? ti->n : tp->n,
                         by_i ? "table_p" : "table_I", where, by_i ? tp->n : ti->n);
  }
  if (ti->n > 0 && !(ti->v[0] >= 0))
    return rc_param_fail(d, s, RC_P_table_I, "actuator.table_I[0]", RC_ERR_RANGE,
                         "%.15g A is negative; expected table_I[0] >= 0 A", ti->v[0]);
  for (int i = 1; i < ti->n; i++) {
    if (ti->v[i] > ti->v[i - 1]) continue;
    char label[64];
    snprintf(label, sizeof label, "actuator.table_I[%d]", i);
    return rc_param_fail(d, s, RC_P_table_I, label, RC_ERR_VALUE,
                         "%.15g A is not above table_I[%d] = %.15g A; expected strictly "
                         "increasing currents",
                         ti->v[i], i - 1, ti->v[i - 1]);
  }
  return RC_OK;
}

/* controller currents within the actuator's range */
static rc_status rc_check_currents(const rc_param_set *s, rc_diag *d) {
  static const char rule[] = "controller currents within [-I_max, I_max]";
  static const rc_param_id ids[] = {RC_P_I_sync0, RC_P_I_sync, RC_P_I_override};
  for (size_t i = 0; i < sizeof ids / sizeof ids[0]; i++) {
    rc_status st = rc_check_order(s, d, RC_ERR_RANGE, ids[i], RC_P_I_max, false, rule, false);
    if (st != RC_OK) return st;
  }
  double hold = s->p.I_hold;
  if (fabs(hold) <= s->p.I_max) return RC_OK;
  rc_param_id pref[2] = {RC_P_I_hold, RC_P_I_max};
  rc_param_id who = rc_blame(s, pref, 2);
  char where[600];
  rc_origin_text(s, who == RC_P_I_hold ? RC_P_I_max : RC_P_I_hold, where, sizeof where);
  return rc_param_fail(d, s, who, NULL, RC_ERR_RANGE,
                       "|I_hold| = %.15g A is above I_max = %.15g A (%s); expected %s", fabs(hold),
                       s->p.I_max, where, rule);
}

/* spline clearance below half a pitch, and the chamfer geometry of SPEC 3.4 */
static rc_status rc_check_splines(const rc_param_set *s, rc_diag *d) {
  const rc_params *p = &s->p;
  if (!(p->clearance < p->pitch / 2)) {
    rc_param_id pref[2] = {RC_P_clearance, RC_P_pitch};
    return rc_param_fail(d, s, rc_blame(s, pref, 2), NULL, RC_ERR_GEOMETRY,
                         "clearance = %.15g mm is not less than pitch/2 = %.15g mm; expected "
                         "clearance < pitch/2",
                         p->clearance, p->pitch / 2);
  }
  /* in SI: pitch and clearance are stored in mm, beta in deg */
  double pitch = rc_units_to_si(p->pitch, rc_param_infos[RC_P_pitch].unit);
  double clr = rc_units_to_si(p->clearance, rc_param_infos[RC_P_clearance].unit);
  double tb = tan(rc_units_to_si(p->beta, rc_param_infos[RC_P_beta].unit));
  double depth = (pitch / 2 - clr) / tb, stroke = p->x_in - p->x_gear;
  if (depth <= stroke + RC_GEOMETRY_RTOL * fabs(stroke)) return RC_OK;
  double clr_min = pitch / 2 - stroke * tb;
  rc_param_id pref[5] = {RC_P_clearance, RC_P_pitch, RC_P_beta, RC_P_x_in, RC_P_x_gear};
  return rc_param_fail(d, s, rc_blame(s, pref, 5), NULL, RC_ERR_GEOMETRY,
                       "the chamfers are deeper than the stroke: (pitch/2 - clearance)/tan(beta) "
                       "= (%.15g/2 - %.15g) mm / tan(%.15g deg) = %.6g mm > x_in - x_gear = "
                       "(%.6g - %.6g) mm = %.6g mm, %.3g mm too deep; expected (pitch/2 - "
                       "clearance)/tan(beta) <= x_in - x_gear (e.g. clearance >= %.6g mm, or a "
                       "larger beta, a smaller pitch or a longer stroke)",
                       p->pitch, p->clearance, p->beta, depth * 1e3, p->x_in * 1e3, p->x_gear * 1e3,
                       stroke * 1e3, (depth - stroke) * 1e3, clr_min * 1e3);
}

/* times that are rounded to whole plant steps */
static rc_status rc_check_steps(const rc_param_set *s, rc_diag *d) {
  const rc_params *p = &s->p;
  double n_ctrl = round(p->ctrl_dt / p->dt), n_dead = round(p->t_dead / p->dt);
  if (!(n_ctrl >= 1)) {
    rc_param_id pref[2] = {RC_P_ctrl_dt, RC_P_dt};
    return rc_param_fail(d, s, rc_blame(s, pref, 2), NULL, RC_ERR_RANGE,
                         "ctrl_dt = %.15g s rounds to %.0f plant steps of dt = %.15g s; expected "
                         "ctrl_dt >= dt/2 (at least one whole plant step)",
                         p->ctrl_dt, n_ctrl, p->dt);
  }
  double n_slope = round(p->t_slope / (n_ctrl * p->dt));
  if (p->start == RC_START_SPEED_CROSSING && !(n_slope < RC_SLOPE_WINDOW_MAX)) {
    rc_param_id pref[2] = {RC_P_t_slope, RC_P_ctrl_dt};
    return rc_param_fail(d, s, rc_blame(s, pref, 2), NULL, RC_ERR_RANGE,
                         "t_slope = %.15g s is %.0f controller samples of %.15g s; expected fewer "
                         "than %d samples",
                         p->t_slope, n_slope, n_ctrl * p->dt, RC_SLOPE_WINDOW_MAX);
  }
  if (!(n_dead <= RC_DEAD_MAX)) {
    rc_param_id pref[2] = {RC_P_t_dead, RC_P_dt};
    return rc_param_fail(
        d, s, rc_blame(s, pref, 2), NULL, RC_ERR_RANGE,
        "t_dead = %.15g s is %.0f plant steps of dt = %.15g s; expected at most %d "
        "steps (t_dead <= %.6g s at this dt)",
        p->t_dead, n_dead, p->dt, RC_DEAD_MAX, RC_DEAD_MAX * p->dt);
  }
  return RC_OK;
}

/* a bound on the work of one run: the command comes at t_cmd (speed_crossing: at
 * the latest t_wait_max later), the run ends t_max after it */
static rc_status rc_check_work(const rc_param_set *s, rc_diag *d) {
  const rc_params *p = &s->p;
  bool crossing = p->start == RC_START_SPEED_CROSSING;
  double wait = crossing ? p->t_wait_max : 0.0;
  double n_steps = (p->t_cmd + wait + p->t_max) / p->dt;
  if (n_steps <= p->max_steps) return RC_OK;
  rc_param_id pref[5] = {RC_P_dt, RC_P_t_max, RC_P_t_cmd, RC_P_max_steps, RC_P_t_wait_max};
  char sum[200];
  if (crossing)
    snprintf(sum, sizeof sum,
             "(scenario.t_cmd + controller.t_wait_max + solver.t_max)/solver.dt = (%.6g + %.6g + "
             "%.6g) s / %.6g s",
             p->t_cmd, wait, p->t_max, p->dt);
  else
    snprintf(sum, sizeof sum,
             "(scenario.t_cmd + solver.t_max)/solver.dt = (%.6g + %.6g) s / %.6g s", p->t_cmd,
             p->t_max, p->dt);
  return rc_param_fail(d, s, rc_blame(s, pref, crossing ? 5 : 4), NULL, RC_ERR_RANGE,
                       "a run of up to %s = %.6g plant steps is more than solver.max_steps = %d; "
                       "expected at most max_steps steps (a larger dt, a shorter t_max or t_cmd, "
                       "or a larger solver.max_steps)",
                       sum, n_steps, p->max_steps);
}

/* every signal table: strictly increasing times */
static rc_status rc_check_signals(const rc_param_set *s, rc_diag *d) {
  for (int i = 0; i < RC_PARAM_COUNT; i++) {
    const rc_param_info *info = &rc_param_infos[i];
    if (info->type != RC_PT_SIGNAL) continue;
    const rc_signal *sg = (const rc_signal *)((const char *)&s->p + info->offset);
    for (int k = 1; k < sg->n; k++) {
      if (sg->t[k] > sg->t[k - 1]) continue;
      char label[160];
      snprintf(label, sizeof label, "%s.t[%d]", info->path, k);
      return rc_param_fail(d, s, (rc_param_id)i, label, RC_ERR_VALUE,
                           "t = %.15g s is not after t[%d] = %.15g s; expected strictly increasing "
                           "times",
                           sg->t[k], k - 1, sg->t[k - 1]);
    }
  }
  return RC_OK;
}

/* the target gear must be on the other clutch's shaft */
static rc_status rc_check_gears(const rc_param_set *s, rc_diag *d) {
  rc_gear cur = s->p.current_gear, tg = s->p.target_gear;
  rc_shaft shaft = rc_gear_shaft(cur);
  if (tg != cur && rc_gear_shaft(tg) != shaft) return RC_OK;
  char others[64] = "";
  size_t n = 0;
  int count = 0, total = 0;
  for (int g = 1; g < RC_GEAR_COUNT_; g++) total += rc_gear_shaft((rc_gear)g) != shaft;
  for (int g = 1; g < RC_GEAR_COUNT_ && n < sizeof others; g++) {
    if (rc_gear_shaft((rc_gear)g) == shaft) continue;
    count++;
    const char *sep = count == 1 ? "" : count == total ? " or " : ", ";
    int w = snprintf(others + n, sizeof others - n, "%s%s", sep, rc_gear_names[g]);
    if (w > 0) n += (size_t)w;
  }
  rc_param_id pref[2] = {RC_P_target_gear, RC_P_current_gear};
  rc_param_id who = rc_blame(s, pref, 2);
  if (tg == cur)
    return rc_param_fail(
        d, s, who, NULL, RC_ERR_GEAR,
        "target gear %s is the current gear; preselection needs a gear on the other "
        "shaft: %s",
        rc_gear_names[tg], others);
  return rc_param_fail(
      d, s, who, NULL, RC_ERR_GEAR,
      "target gear %s is on the same clutch (K%d) as current gear %s; preselection "
      "needs a gear on the other shaft: %s",
      rc_gear_names[tg], shaft == RC_SHAFT_ODD ? 1 : 2, rc_gear_names[cur], others);
}

/* the oil law (SPEC 3.8): nu40 > nu100 (> 2 by their ranges); with T_oil set,
 * Walther's equation inside its validity, nu >= 2 mm^2/s, at T_oil and T_ref */
static rc_status rc_check_oil(const rc_param_set *s, rc_diag *d) {
  const rc_params *p = &s->p;
  rc_status st = rc_check_order(s, d, RC_ERR_RANGE, RC_P_nu100, RC_P_nu40, true,
                                "oil.nu40 > oil.nu100 > 2 mm^2/s (the oil thins as it warms)",
                                false);
  if (st != RC_OK || !p->T_oil.has) return st;
  for (int k = 0; k < 2; k++) {
    double T = k ? p->T_ref : p->T_oil.v, nu = rc_oil_nu(p, T);
    if (nu >= 2.0) continue;
    char what[700] = "T_oil";
    if (k) {
      char where[600];
      rc_origin_text(s, RC_P_T_ref, where, sizeof where);
      snprintf(what, sizeof what, "oil.T_ref (%s)", where);
    }
    return rc_param_fail(d, s, RC_P_T_oil, NULL, RC_ERR_RANGE,
                         "Walther's equation gives nu = %.6g mm^2/s at %s = %.15g degC with "
                         "oil.nu40 = %.15g and oil.nu100 = %.15g mm^2/s, below its validity; "
                         "expected nu(T_oil) and nu(T_ref) >= 2 mm^2/s (a cooler T_oil or T_ref, "
                         "or a thicker oil)",
                         nu, what, T, p->nu40, p->nu100);
  }
  return RC_OK;
}

typedef rc_status (*rc_check_fn)(const rc_param_set *s, rc_diag *d);

/* the cross-field checks, in the order they report, after the range checks */
static const rc_check_fn rc_cross_checks[] = {
    rc_check_orders, rc_check_grooves, rc_check_valve,   rc_check_currents, rc_check_splines,
    rc_check_steps,  rc_check_work,    rc_check_signals, rc_check_gears,    rc_check_oil,
};

/* every cross-field check after a range check that gave st */
static rc_status rc_check_cross(const rc_param_set *set, rc_status st, rc_diag *diag) {
  for (size_t i = 0; st == RC_OK && i < sizeof rc_cross_checks / sizeof rc_cross_checks[0]; i++)
    st = rc_cross_checks[i](set, diag);
  if (st == RC_OK) diag->msg[0] = '\0';
  return st;
}

rc_status rc_params_validate(const rc_param_set *set, rc_diag *diag) {
  return rc_check_cross(set, rc_check_ranges(set, diag), diag);
}

/* the range checks of the parameters ids[0 .. n) in table order, each once:
 * the breach rc_check_ranges reports first when only they can be out of range */
static rc_status rc_check_ranges_of(const rc_param_set *s, const rc_param_id *ids, int n,
                                    rc_diag *d) {
  rc_param_id order[RC_CHANGED_MAX];
  int m = 0;
  if (n > RC_CHANGED_MAX) return rc_check_ranges(s, d);
  for (int i = 0; i < n; i++) {
    if ((int)ids[i] < 0 || ids[i] >= RC_PARAM_COUNT) continue;
    int k = m++;
    for (; k > 0 && order[k - 1] > ids[i]; k--) order[k] = order[k - 1];
    order[k] = ids[i];
  }
  for (int i = 0; i < m; i++) {
    if (i > 0 && order[i] == order[i - 1]) continue;
    const rc_param_type_ops *t = RC_TYPE_OF(order[i]);
    rc_status st = t->check ? t->check(s, order[i], d) : RC_OK;
    if (st != RC_OK) return st;
  }
  return RC_OK;
}

rc_status rc_params_validate_changed(const rc_param_set *set, const rc_param_id *changed, int n,
                                     rc_diag *diag) {
  return rc_check_cross(set, rc_check_ranges_of(set, changed, n, diag), diag);
}

/* ---- dump ---- */

/* the value of one parameter, in YAML */
static void rc_dump_value(FILE *out, const rc_params *p, rc_param_id id, rc_dump_form form) {
  RC_TYPE_OF(id)->dump(out, &rc_param_infos[id], RC_CFIELD(p, id), form);
}

/* the trailing comment of a dumped row: its unit, or the names of an enum */
static void rc_dump_comment(FILE *out, const rc_params *p, rc_param_id id) {
  RC_TYPE_OF(id)->comment(out, &rc_param_infos[id], RC_CFIELD(p, id));
}

/* true when section is path or lies below it; *child gets the length of the next
 * component's path when it lies strictly below */
static bool rc_below(const char *section, const char *path, size_t *child) {
  size_t n = strlen(path);
  *child = 0;
  if (strncmp(section, path, n) != 0) return false;
  if (section[n] == '\0') return true;
  if (section[n] != '.') return false;
  const char *dot = strchr(section + n + 1, '.');
  *child = dot ? (size_t)(dot - section) : strlen(section);
  return true;
}

/* one mapping (a section or subsection) and everything below it, in table order,
 * each subsection where its first row appears */
static void rc_dump_section(FILE *out, const rc_params *p, const char *path, int depth,
                            bool *done, rc_dump_form form) {
  const char *name = strrchr(path, '.');
  fprintf(out, "%*s%s:\n", 2 * depth, "", name ? name + 1 : path);
  for (int i = 0; i < RC_PARAM_COUNT; i++) {
    const rc_param_info *info = &rc_param_infos[i];
    size_t child = 0;
    if (done[i] || !rc_below(info->section, path, &child)) continue;
    if (child > 0) {
      char sub[128];
      snprintf(sub, sizeof sub, "%.*s", (int)child, info->section);
      rc_dump_section(out, p, sub, depth + 1, done, form);
      continue;
    }
    fprintf(out, "%*s%s: ", 2 * depth + 2, "", info->key);
    rc_dump_value(out, p, (rc_param_id)i, form);
    rc_dump_comment(out, p, (rc_param_id)i);
    done[i] = true;
  }
}

/* the top-level section of a row ("controller" of "controller.presync") */
static void rc_top_section(const rc_param_info *info, char *buf, size_t size) {
  const char *dot = strchr(info->section, '.');
  int n = dot ? (int)(dot - info->section) : (int)strlen(info->section);
  snprintf(buf, size, "%.*s", n, info->section);
}

static void rc_params_dump_as(const rc_params *p, FILE *out, rc_dump_form form) {
  bool done[RC_PARAM_COUNT] = {false};
  fputs("# railcal parameter set: every key, each value in its documented unit\n", out);
  for (int i = 0; i < RC_PARAM_COUNT; i++) {
    char top[64];
    if (done[i]) continue;
    rc_top_section(&rc_param_infos[i], top, sizeof top);
    rc_dump_section(out, p, top, 0, done, form);
  }
}

void rc_params_dump(const rc_params *p, FILE *out) {
  rc_params_dump_as(p, out, RC_DUMP_SHORTEST);
}

void rc_params_dump_stored(const rc_params *p, FILE *out) {
  rc_params_dump_as(p, out, RC_DUMP_STORED);
}

/* ---- reference ---- */

/* Markdown table cell text: '|' escaped */
static void rc_md_cell(FILE *out, const char *text) {
  for (; *text; text++) {
    if (*text == '|') fputc('\\', out);
    fputc(*text, out);
  }
}

static void rc_md_row(FILE *out, const rc_param_info *info) {
  fprintf(out, "| `%s` | %s | %s | ", info->path, rc_param_types[info->type].doc_name, info->unit);
  if (info->flags & RC_REQ) {
    fputs("required (thesis: `", out);
    rc_md_cell(out, info->def);
    fputs("`)", out);
  } else if (info->def[0] == '=') {
    fprintf(out, "same as `%s`", info->def + 1);
  } else {
    fputc('`', out);
    rc_md_cell(out, info->def);
    fputc('`', out);
  }
  fputs(" | ", out);
  rc_param_types[info->type].doc_range(out, info); /* an interval, or the allowed names */
  fputs(" | ", out);
  rc_md_cell(out, info->help);
  fputs(" |\n", out);
}

/* the table of accepted unit strings, one row per documented unit */
static void rc_md_units(FILE *out) {
  bool seen[RC_PARAM_COUNT] = {false};
  fputs(
      "\n## Units\n\nA value may be a bare number in the key's unit or a string "
      "`\"<number> <unit>\"`\nin any unit of the same dimension. `*` and a middle dot "
      "may stand for the space\nbetween factors (`N*m`, `kg*m^2`). A temperature "
      "converts with the zero of its scale\n(`\"313.15 K\"` is 40 degC); a spread's "
      "standard deviation is a difference (`10 K` is 10 degC).\n\n"
      "The decimal separator is a point and a number has no thousands separator:\n"
      "`0,5` is refused as a decimal comma (`0.5`).\n\n"
      "A bare angular speed is in rad/s. One above 10 000 rpm (1047.2 rad/s), such as\n"
      "`w_cc: 2000` (2000 rad/s = 19 099 rpm), is refused as a likely rpm value written\n"
      "without its unit: the message names the key and its file:line, gives both readings\n"
      "and asks for `\"2000 rpm\"`, or `\"2000 rad/s\"` when rad/s is meant (exit 2).\n"
      "10 000 rpm is above the redline of any passenger-car engine (about 9 000 rpm),\n"
      "so above any input shaft of a dual-clutch transmission. With its unit written,\n"
      "any value in the key's range loads: the ranges of `scenario.w_cc` and\n"
      "`scenario.w_oc` stay ±100 000 rad/s, because no physical limit separates a fast\n"
      "shaft (a test rig, an e-machine) from a unit mistake, and a bare 1000 (9549 rpm)\n"
      "is as legal a speed as 1000 rpm. The same holds in `spread:` arguments and in the\n"
      "`cycle:` section.\n\n"
      "`railcal params dump` prints every value as the shortest of 15, 16 or 17\n"
      "significant digits that reads back to the same double (`1e-05`, not\n"
      "`1.0000000000000001e-05`), and an angular speed above the bare limit with\n"
      "`rad/s` written out, so that the dump loads back bit for bit.\n\n"
      "| unit | quantity | accepted unit strings |\n|---|---|---|\n",
      out);
  for (int i = 0; i < RC_PARAM_COUNT; i++) {
    const char *unit = rc_param_infos[i].unit;
    char list[512];
    bool dup = false;
    for (int j = 0; j < i && !dup; j++) dup = seen[j] && strcmp(rc_param_infos[j].unit, unit) == 0;
    if (dup) continue;
    seen[i] = true;
    rc_units_accepted(unit, list, sizeof list);
    fprintf(out, "| %s | %s | %s |\n", unit, rc_units_dimension(unit),
            list[0] ? list : "no unit string");
  }
}

void rc_params_write_reference(FILE *out) {
  bool done[RC_PARAM_COUNT] = {false};
  fputs(
      "# Parameter reference\n\n"
      "Generated from the parameter table (`params/rc_param_table.h`); do not edit.\n"
      "Keys are grouped in YAML mappings by their dotted path (`controller.presync.Kp` is\n"
      "`Kp:` under `presync:` under `controller:`). A key marked *required* must be given\n"
      "by the file, its `base:` chain or `--set`; the thesis value is shown for it.\n"
      "Ranges: `(` `)` exclusive, `[` `]` inclusive; for lists and maps every element,\n"
      "for signals every value.\n",
      out);
  for (int i = 0; i < RC_PARAM_COUNT; i++) {
    char top[64], other[64];
    if (done[i]) continue;
    rc_top_section(&rc_param_infos[i], top, sizeof top);
    fprintf(out,
            "\n## %s\n\n| key | type | unit | default | range | description |\n"
            "|---|---|---|---|---|---|\n",
            top);
    for (int j = i; j < RC_PARAM_COUNT; j++) {
      rc_top_section(&rc_param_infos[j], other, sizeof other);
      if (done[j] || strcmp(top, other) != 0) continue;
      rc_md_row(out, &rc_param_infos[j]);
      done[j] = true;
    }
  }
  rc_md_units(out);
}

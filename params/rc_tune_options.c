/* rc_tune_options.c - the options of the tune: section (rc_tune_table.h): their
 * defaults, the readers of the option types (a statistic, a number with a unit
 * and a range, an NLopt name, whole numbers, plans, the front) and the
 * reference table of docs/tune.md. */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "core/rc_enums.h"
#include "params/rc_params_internal.h"
#include "params/rc_tune_spec.h"
#include "params/rc_tune_spec_internal.h"
#include "params/rc_units.h"
#include "params/rc_yaml_internal.h"

typedef enum rc_tune_type {
  RC_TT_STAT,
  RC_TT_REAL,
  RC_TT_OPTREAL,
  RC_TT_TEXT,
  RC_TT_INT,
  RC_TT_I64,
  RC_TT_PLAN,
  RC_TT_VALPLAN,
  RC_TT_FRONT,
  RC_TT_FAILS,
  RC_TT_COUNT
} rc_tune_type;

/* one row of the tune table, for the reader and the reference */
typedef struct rc_tune_option {
  rc_tune_type type;
  size_t offset; /* offsetof(rc_tune_spec, field) */
  size_t has;    /* OPTREAL: offsetof(rc_tune_spec, has), else 0 */
  const char *unit;
  double lo, hi;  /* range of a number */
  unsigned flags; /* RC_LO_OPEN, RC_HI_OPEN */
  const char *doc_default, *help;
} rc_tune_option;

#define RC_TUNE_HAS_STAT(has) 0
#define RC_TUNE_HAS_REAL(has) 0
#define RC_TUNE_HAS_OPTREAL(has) offsetof(rc_tune_spec, has)
#define RC_TUNE_HAS_TEXT(has) 0
#define RC_TUNE_HAS_INT(has) 0
#define RC_TUNE_HAS_I64(has) 0
#define RC_TUNE_HAS_PLAN(has) 0
#define RC_TUNE_HAS_VALPLAN(has) 0
#define RC_TUNE_HAS_FRONT(has) 0
#define RC_TUNE_HAS_FAILS(has) 0

/* clang-format off */
static const rc_tune_option rc_tune_options[RC_TK_COUNT] = {
#define RC_TUNE_OPTION_(id, key, field, type, has, unit, def, lo, hi, flags, doc_default, help) \
  [RC_TK_##id] = {RC_TT_##type, offsetof(rc_tune_spec, field), RC_TUNE_HAS_##type(has),         \
                  unit, lo, hi, flags, doc_default, help},
    RC_TUNE_TABLE(RC_TUNE_OPTION_)
#undef RC_TUNE_OPTION_
};
/* clang-format on */


/* ---- values ---- */

/* a real with an optional unit within [lo, hi] (open ends by flags) */
rc_status rc_tune_read_real(rc_diag *d, const char *where, const char *key, const char *text,
                              const char *unit, double lo, double hi, bool lo_open, bool hi_open,
                              double *out) {
  char err[900];
  rc_status st = rc_units_parse(text, unit, out, err, sizeof err);
  if (st != RC_OK) return rc_tune_fail(d, where, key, st, "%s", err);
  bool ok_lo = lo_open ? *out > lo : *out >= lo, ok_hi = hi_open ? *out < hi : *out <= hi;
  if (ok_lo && ok_hi) return RC_OK;
  return rc_tune_fail(d, where, key, RC_ERR_RANGE,
                      "%.15g%s%s is outside its range; expected %s%.15g%s%s .. %.15g%s%s%s", *out,
                      RC_UNIT_(unit), lo_open ? "> " : "", lo, RC_UNIT_(unit), hi, RC_UNIT_(unit),
                      hi_open ? " (exclusive)" : "");
}

/* a whole number without unit in [lo, hi] */
static rc_status rc_read_whole(rc_diag *d, const char *where, const char *key, const char *text,
                               double lo, double hi, double *out) {
  double v = 0;
  if (!rc_units_number(text, &v) || v != floor(v))
    return rc_tune_fail(d, where, key, RC_ERR_VALUE,
                        "\"%s\" is not a whole number; expected a whole number from %.0f to %.0f",
                        text, lo, hi);
  if (!(v >= lo && v <= hi))
    return rc_tune_fail(d, where, key, RC_ERR_RANGE,
                        "%.0f is outside its range; expected %.0f .. %.0f", v, lo, hi);
  *out = v;
  return RC_OK;
}

/* one of names (from a NULL-terminated list) */
static rc_status rc_read_name(rc_diag *d, const char *where, const char *key, const char *text,
                              const char *const *names, int *out) {
  int i = rc_enum_lookup(names, text);
  if (i >= 0) return *out = i, RC_OK;
  char list[128] = "";
  for (int k = 0; names[k]; k++)
    snprintf(list + strlen(list), sizeof list - strlen(list), "%s%s",
             k ? (names[k + 1] ? ", " : " or ") : "", names[k]);
  return rc_tune_fail(d, where, key, RC_ERR_VALUE, "\"%s\" is not a valid value; expected %s", text,
                      list);
}

/* ---- the options ---- */

/* the option key of a section key, or -1 */
int rc_tune_option_find(const char *key) {
  for (int k = 0; k < RC_TK_COUNT; k++)
    if (!strcmp(rc_tune_key_names[k], key)) return k;
  return -1;
}

/* the defaults of the table (the OPTREAL flags false: no value) */
#define RC_TUNE_SET_STAT(f, def) f = def
#define RC_TUNE_SET_REAL(f, def) f = def
#define RC_TUNE_SET_OPTREAL(f, def) f = def
#define RC_TUNE_SET_TEXT(f, def) snprintf(f, sizeof f, "%s", def)
#define RC_TUNE_SET_INT(f, def) f = def
#define RC_TUNE_SET_I64(f, def) f = def
#define RC_TUNE_SET_PLAN(f, def) f = def
#define RC_TUNE_SET_VALPLAN(f, def) f = def
#define RC_TUNE_SET_FRONT(f, def) snprintf(f, sizeof f, "%s", def)
#define RC_TUNE_SET_FAILS(f, def) snprintf(f, sizeof f, "%s", def)

void rc_tune_spec_defaults(rc_tune_spec *s) {
  memset(s, 0, sizeof *s);
#define RC_TUNE_DEFAULT_(id, key, field, type, has, unit, def, lo, hi, flags, doc_default, help) \
  RC_TUNE_SET_##type(s->field, def);
  RC_TUNE_TABLE(RC_TUNE_DEFAULT_)
#undef RC_TUNE_DEFAULT_
}

/* the readers of the option types: the value text of option o at where into
 * its field f of s (key names it in messages) */
typedef rc_status (*rc_tune_read_fn)(const rc_tune_option *o, rc_tune_spec *s, void *f,
                                     const char *key, const char *text, const char *where,
                                     rc_diag *d);

static rc_status rc_read_stat(const rc_tune_option *o, rc_tune_spec *s, void *f, const char *key,
                              const char *text, const char *where, rc_diag *d) {
  int i = 0;
  (void)o, (void)s;
  rc_status st = rc_read_name(d, where, key, text, rc_tune_stat_names, &i);
  *(rc_tune_stat *)f = (rc_tune_stat)i;
  return st;
}

static rc_status rc_read_number(const rc_tune_option *o, rc_tune_spec *s, void *f, const char *key,
                                const char *text, const char *where, rc_diag *d) {
  (void)s;
  return rc_tune_read_real(d, where, key, text, o->unit, o->lo, o->hi, o->flags & RC_LO_OPEN,
                      o->flags & RC_HI_OPEN, (double *)f);
}

/* a number, or none for no value */
static rc_status rc_read_optional(const rc_tune_option *o, rc_tune_spec *s, void *f,
                                  const char *key, const char *text, const char *where,
                                  rc_diag *d) {
  bool *has = (bool *)((char *)s + o->has);
  *has = !rc_tune_is_none(text);
  if (!*has) return RC_OK;
  return rc_read_number(o, s, f, key, text, where, d);
}

static rc_status rc_read_text(const rc_tune_option *o, rc_tune_spec *s, void *f, const char *key,
                              const char *text, const char *where, rc_diag *d) {
  (void)o, (void)s;
  if (!text[0] || strlen(text) >= RC_TUNE_TEXT_MAX)
    return rc_tune_fail(d, where, key, RC_ERR_VALUE,
                        "\"%s\" is %s; expected an NLopt algorithm name like CRS2_LM+BOBYQA", text,
                        text[0] ? "too long" : "empty");
  snprintf((char *)f, RC_TUNE_TEXT_MAX, "%s", text);
  return RC_OK;
}

/* a whole number into an int (INT) or an int64_t (I64) field */
static rc_status rc_read_count(const rc_tune_option *o, rc_tune_spec *s, void *f,
                               const char *key, const char *text, const char *where, rc_diag *d) {
  double v = 0;
  (void)s;
  rc_status st = rc_read_whole(d, where, key, text, o->lo, o->hi, &v);
  if (o->type == RC_TT_I64)
    *(int64_t *)f = (int64_t)v;
  else
    *(int *)f = (int)v;
  return st;
}

static rc_status rc_read_plan(const rc_tune_option *o, rc_tune_spec *s, void *f, const char *key,
                              const char *text, const char *where, rc_diag *d) {
  /* the plans of a sample set (not the Saltelli designs of Sobol indices),
   * mapped to rc_plan by name */
  static const char *const tune_plans[] = {"mc", "lhs", "sobol", "stratified", NULL};
  int i = 0;
  (void)o, (void)s;
  rc_status st = rc_read_name(d, where, key, text, tune_plans, &i);
  *(rc_plan *)f = (rc_plan)rc_enum_lookup(rc_plan_names, tune_plans[i]);
  return st;
}

/* METRIC:STAT of the front (that it is one of the constraints is checked by
 * the command, which knows them all), or none */
static rc_status rc_read_front(const rc_tune_option *o, rc_tune_spec *s, void *f, const char *key,
                               const char *text, const char *where, rc_diag *d) {
  char metric[RC_TUNE_TEXT_MAX];
  (void)o, (void)s;
  if (!strcmp(text, "none")) {
    *(char *)f = '\0';
    return RC_OK;
  }
  const char *colon = strchr(text, ':');
  size_t ml = colon ? (size_t)(colon - text) : 0;
  if (colon && ml < sizeof metric) {
    memcpy(metric, text, ml);
    metric[ml] = '\0';
  }
  if (!colon || ml >= sizeof metric || strlen(text) >= RC_TUNE_TEXT_MAX ||
      rc_enum_lookup(rc_tune_metric_names, metric) < 0 ||
      rc_enum_lookup(rc_tune_cstat_names, colon + 1) < 0)
    return rc_tune_fail(d, where, key, RC_ERR_VALUE,
                        "\"%s\" is not METRIC:STAT of a metric and a statistic; expected a "
                        "constraint of the section like v_ring:p99 or E_f:mean, or none",
                        text);
  snprintf((char *)f, RC_TUNE_TEXT_MAX, "%s", text);
  return RC_OK;
}

/* a failure set: comma-separated failure outcomes (the names of `--failures`,
 * core's one parse), stored in the outcomes' order; "" is never written (the
 * default) */
static rc_status rc_read_fails(const rc_tune_option *o, rc_tune_spec *s, void *f, const char *key,
                               const char *text, const char *where, rc_diag *d) {
  unsigned set = 0;
  char err[256];
  (void)o, (void)s;
  if (!rc_outcome_set_parse(text, &set, err, sizeof err))
    return rc_tune_fail(d, where, key, RC_ERR_VALUE, "%s", err);
  rc_outcome_set_format(set, f, RC_TUNE_TEXT_MAX);
  return RC_OK;
}

/* a plan of an independent set: not sobol */
static rc_status rc_read_valplan(const rc_tune_option *o, rc_tune_spec *s, void *f, const char *key,
                                 const char *text, const char *where, rc_diag *d) {
  static const char *const val_plans[] = {"mc", "lhs", NULL};
  int i = 0;
  (void)o, (void)s;
  rc_status st = rc_read_name(d, where, key, text, val_plans, &i);
  if (st == RC_ERR_VALUE && strncmp(text, "saltelli", 8) == 0 &&
      rc_enum_lookup(rc_plan_names, text) >= 0)
    return rc_tune_fail(d, where, key, RC_ERR_VALUE,
                        "a Saltelli design (Sobol indices) is not a set of independent samples; "
                        "expected mc or lhs");
  if (st == RC_ERR_VALUE && rc_enum_lookup(rc_plan_names, text) == RC_PLAN_STRATIFIED)
    return rc_tune_fail(d, where, key, RC_ERR_VALUE,
                        "a validation set is plain: expected mc or lhs");
  if (st == RC_ERR_VALUE && rc_enum_lookup(rc_plan_names, text) >= 0)
    return rc_tune_fail(d, where, key, RC_ERR_VALUE,
                        "sobol gives the same points whatever the seed: not an independent "
                        "validation set; expected mc or lhs");
  *(rc_plan *)f = i == 0 ? RC_PLAN_MC : RC_PLAN_LHS;
  return st;
}

static const rc_tune_read_fn rc_tune_readers[RC_TT_COUNT] = {
    [RC_TT_STAT] = rc_read_stat,        [RC_TT_REAL] = rc_read_number,
    [RC_TT_OPTREAL] = rc_read_optional, [RC_TT_TEXT] = rc_read_text,
    [RC_TT_INT] = rc_read_count,        [RC_TT_I64] = rc_read_count,
    [RC_TT_PLAN] = rc_read_plan,        [RC_TT_VALPLAN] = rc_read_valplan,
    [RC_TT_FRONT] = rc_read_front,
    [RC_TT_FAILS] = rc_read_fails,
};

/* the value text of option k, given at where */
rc_status rc_tune_read_option(rc_tune_spec *s, int k, const char *text, const char *where,
                                rc_diag *d) {
  const rc_tune_option *o = &rc_tune_options[k];
  const char *key = rc_tune_key_names[k];
  snprintf(s->where[k], sizeof s->where[k], "%s", where);
  if (!strcmp(text, "{}"))
    return rc_tune_fail(d, where, key, RC_ERR_VALUE, "an empty mapping; expected a single value");
  return rc_tune_readers[o->type](o, s, (char *)s + o->offset, key, text, where, d);
}

void rc_tune_spec_write_reference(FILE *out) {
  fputs("| key | unit | default | meaning |\n|---|---|---|---|\n", out);
  for (int k = 0; k < RC_TK_COUNT; k++) {
    const rc_tune_option *o = &rc_tune_options[k];
    fprintf(out, "| `%s` | %s | %s | %s |\n", rc_tune_key_names[k], o->unit, o->doc_default,
            o->help);
  }
#define RC_TUNE_GROUP_ROW_(key, unit, doc_default, help) \
  fprintf(out, "| `%s` | %s | %s | %s |\n", key, unit, doc_default, help);
  RC_TUNE_GROUP_TABLE(RC_TUNE_GROUP_ROW_)
#undef RC_TUNE_GROUP_ROW_
}

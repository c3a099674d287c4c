/* rc_tune_spec.c - the tune: section (SPEC 5, 8): read through the base chain
 * with rc_yaml_read_section, every key checked, tunables resolved against a
 * loaded parameter set.
 *
 * Choices where the header leaves room:
 * - integers (maxeval, samples, seeds, population) are plain whole numbers; the
 *   seeds go up to 2^53 - 1 (exact in the double a YAML number is read into);
 * - `none` is accepted for max_blockout_rate (no constraint) and for a tunable
 *   (removed), so that an outer file can undo what its base gave; the same for
 *   every list-like key (constraints, constraints.METRIC, points, points.NAME,
 *   tunables): `none` removes every entry below it that the base files gave,
 *   and an entry below it in the same file is refused (rc_none_removes);
 * - the default validation set is max(2000, samples) samples of plan mc with
 *   seed + 1; the default optimizer seed is the sample seed. */
#include "params/rc_tune_spec.h"

#include <ctype.h>
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "params/rc_params_internal.h"
#include "params/rc_units.h"
#include "params/rc_yaml_internal.h"

/* the default validation set size (at least the sample set's) */
#define RC_TUNE_VAL_DEFAULT 2000

const char *const rc_tune_stat_names[] = {"mean", "p95", "cvar95", NULL};

const char *const rc_tune_metric_names[RC_TUNE_M_COUNT + 1] = {
#define RC_TUNE_METRIC_NAME_(field, unit, text) #field,
    RC_RESULT_METRICS(RC_TUNE_METRIC_NAME_)
#undef RC_TUNE_METRIC_NAME_
    "blockout_rate", NULL};

const char *const rc_tune_metric_units[RC_TUNE_M_COUNT] = {
#define RC_TUNE_METRIC_UNIT_(field, unit, text) unit,
    RC_RESULT_METRICS(RC_TUNE_METRIC_UNIT_)
#undef RC_TUNE_METRIC_UNIT_
    "-"};

const char *const rc_tune_cstat_names[RC_TUNE_CS_COUNT + 1] = {
#define RC_TUNE_CSTAT_NAME_(id, name) name,
    RC_TUNE_CSTAT_LIST(RC_TUNE_CSTAT_NAME_)
#undef RC_TUNE_CSTAT_NAME_
    NULL};

const char *const rc_tune_key_names[RC_TK_COUNT] = {
#define RC_TUNE_NAME_(id, key, field, type, has, unit, def, lo, hi, flags, doc_default, help) \
  [RC_TK_##id] = key,
    RC_TUNE_TABLE(RC_TUNE_NAME_)
#undef RC_TUNE_NAME_
};

/* the option types of the tune table */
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

/* clang-format off */
static const rc_tune_option rc_tune_options[RC_TK_COUNT] = {
#define RC_TUNE_OPTION_(id, key, field, type, has, unit, def, lo, hi, flags, doc_default, help) \
  [RC_TK_##id] = {RC_TT_##type, offsetof(rc_tune_spec, field), RC_TUNE_HAS_##type(has),         \
                  unit, lo, hi, flags, doc_default, help},
    RC_TUNE_TABLE(RC_TUNE_OPTION_)
#undef RC_TUNE_OPTION_
};
/* clang-format on */

/* the SPEC 5 tunables */
static const rc_param_id rc_tunables[] = {
    RC_P_presync_Kp, RC_P_presync_Ki, RC_P_unblock_Kp, RC_P_unblock_Ki, RC_P_index_Kp,
    RC_P_index_Ki,   RC_P_ret_Kp,     RC_P_ret_Ki,     RC_P_single_Kp,  RC_P_single_Ki,
    RC_P_I_sync0,    RC_P_I_sync,     RC_P_t_ramp,     RC_P_I_override, RC_P_v_trig,
    RC_P_t_trig,     RC_P_dx1,        RC_P_dx3,        RC_P_dx4,
};
#define RC_TUNABLE_COUNT ((int)(sizeof rc_tunables / sizeof rc_tunables[0]))

/* the attributes of a tunable */
enum { RC_TA_LOWER, RC_TA_UPPER, RC_TA_START, RC_TA_COUNT };
static const char *const rc_attr_names[RC_TA_COUNT + 1] = {"lower", "upper", "start", NULL};

_Static_assert(RC_TUNE_MAX == sizeof rc_tunables / sizeof rc_tunables[0],
               "every SPEC 5 tunable fits in rc_tune_spec");

bool rc_tune_is_tunable(rc_param_id id) {
  for (int i = 0; i < RC_TUNABLE_COUNT; i++)
    if (rc_tunables[i] == id) return true;
  return false;
}

void rc_tune_apply(const rc_tune_spec *spec, const double *x, rc_params *p) {
  for (int i = 0; i < spec->n; i++) rc_param_set_value(p, spec->t[i].id, 0, x[i]);
}

/* ---- diagnostics ---- */

/* a unit for "%.15g%s%s": " s", or nothing for a dimensionless one */
#define RC_UNIT_(unit) rc_unit_space(unit), rc_unit_text(unit)

/* rc_fail for the section: diag = "<where>: tune.<key>: <what>" (where "file:line"
 * or "--option"; "tune: " for an empty key) */
#define rc_tune_fail(d, where, key, st, ...) \
  rc_fail((d), (st), (where), (key)[0] ? "tune." : "tune", (key), __VA_ARGS__)

/* "file:line" of an entry */
static void rc_entry_where(const rc_section *sec, const rc_section_entry *e, char *buf,
                           size_t size) {
  snprintf(buf, size, "%s:%d", sec->files[e->file], e->line);
}

/* the "expected one of" list of the tunables */
static void rc_tunable_list(char *buf, size_t size) {
  size_t n = 0;
  buf[0] = '\0';
  for (int i = 0; i < RC_TUNABLE_COUNT && n < size; i++) {
    int w = snprintf(buf + n, size - n, "%s%s", i ? ", " : "", rc_param_infos[rc_tunables[i]].path);
    if (w > 0) n += (size_t)w;
  }
}

/* ---- values ---- */

/* text is `none` */
static bool rc_is_none(const char *text) { return strcmp(text, "none") == 0; }

/* a real with an optional unit within [lo, hi] (open ends by flags) */
static rc_status rc_read_real(rc_diag *d, const char *where, const char *key, const char *text,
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

/* a bound or start of a tunable: a real in the key's unit within its range */
static rc_status rc_read_bound(rc_diag *d, const char *where, const char *akey, const char *text,
                               const rc_param_info *info, double *out) {
  bool lo_open = info->flags & RC_LO_OPEN, hi_open = info->flags & RC_HI_OPEN;
  rc_status st = rc_read_real(d, where, akey, text, info->unit, info->lo, info->hi, lo_open,
                              hi_open, out);
  if (st != RC_ERR_RANGE) return st;
  /* name the key's range rather than "its range" */
  return rc_tune_fail(d, where, akey, RC_ERR_RANGE,
                      "%.15g%s%s is outside the range of %s; expected %.15g%s%s .. %.15g%s%s", *out,
                      RC_UNIT_(info->unit), info->path, info->lo, RC_UNIT_(info->unit), info->hi,
                      RC_UNIT_(info->unit));
}

/* ---- the options ---- */

/* the option key of a section key, or -1 */
static int rc_option_find(const char *key) {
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

static void rc_spec_defaults(rc_tune_spec *s) {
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
  return rc_read_real(d, where, key, text, o->unit, o->lo, o->hi, o->flags & RC_LO_OPEN,
                      o->flags & RC_HI_OPEN, (double *)f);
}

/* a number, or none for no value */
static rc_status rc_read_optional(const rc_tune_option *o, rc_tune_spec *s, void *f,
                                  const char *key, const char *text, const char *where,
                                  rc_diag *d) {
  bool *has = (bool *)((char *)s + o->has);
  *has = !rc_is_none(text);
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

static rc_status rc_read_int(const rc_tune_option *o, rc_tune_spec *s, void *f, const char *key,
                             const char *text, const char *where, rc_diag *d) {
  double v = 0;
  (void)s;
  rc_status st = rc_read_whole(d, where, key, text, o->lo, o->hi, &v);
  *(int *)f = (int)v;
  return st;
}

static rc_status rc_read_i64(const rc_tune_option *o, rc_tune_spec *s, void *f, const char *key,
                             const char *text, const char *where, rc_diag *d) {
  double v = 0;
  (void)s;
  rc_status st = rc_read_whole(d, where, key, text, o->lo, o->hi, &v);
  *(int64_t *)f = (int64_t)v;
  return st;
}

static rc_status rc_read_plan(const rc_tune_option *o, rc_tune_spec *s, void *f, const char *key,
                              const char *text, const char *where, rc_diag *d) {
  /* the plans of a sample set (not the Saltelli designs of Sobol indices), in
   * rc_plan order */
  static const char *const tune_plans[] = {"mc", "lhs", "sobol", NULL};
  int i = 0;
  (void)o, (void)s;
  rc_status st = rc_read_name(d, where, key, text, tune_plans, &i);
  *(rc_plan *)f = (rc_plan)i;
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
    [RC_TT_INT] = rc_read_int,          [RC_TT_I64] = rc_read_i64,
    [RC_TT_PLAN] = rc_read_plan,        [RC_TT_VALPLAN] = rc_read_valplan,
    [RC_TT_FRONT] = rc_read_front,
};

/* the value text of option k, given at where */
static rc_status rc_read_option(rc_tune_spec *s, int k, const char *text, const char *where,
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

/* ---- the tunables ---- */

/* what the entries of one tunable say */
typedef struct rc_tunable_entries {
  rc_param_id id;
  const rc_section_entry *attr[RC_TA_COUNT];  /* NULL: not given */
  const rc_section_entry *whole;              /* `none` (or a bad scalar) for the whole key */
  const rc_section_entry *first;              /* first entry seen, for its place and line */
} rc_tunable_entries;

/* split "tunables.<path>[.<attr>]" into the parameter and the attribute
 * (RC_TA_COUNT for the whole key); false when the path names no parameter */
static bool rc_tunable_key(const char *rest, int *id, int *attr) {
  *attr = RC_TA_COUNT;
  *id = rc_param_find(rest);
  if (*id >= 0) return true;
  const char *dot = strrchr(rest, '.');
  if (!dot) return false;
  char path[128];
  snprintf(path, sizeof path, "%.*s", (int)(dot - rest), rest);
  *id = rc_param_find(path);
  if (*id < 0) return false;
  *attr = rc_enum_lookup(rc_attr_names, dot + 1);
  return true;
}

/* an entry below tunables: into the list of tunables (by first appearance) */
static rc_status rc_take_tunable(const rc_section *sec, const rc_section_entry *e,
                                 rc_tunable_entries *list, int *n, rc_diag *d) {
  char where[600], close[256], all[900];
  const char *rest = e->key + strlen("tunables.");
  int id = -1, attr = 0;
  rc_entry_where(sec, e, where, sizeof where);
  if (!rc_tunable_key(rest, &id, &attr)) {
    rc_yaml_suggest_path(rest, close, sizeof close);
    rc_tunable_list(all, sizeof all);
    if (close[0])
      return rc_tune_fail(d, where, e->key, RC_ERR_KEY,
                          "unknown parameter; expected a tunable controller key (did you mean %s?)",
                          close);
    return rc_tune_fail(d, where, e->key, RC_ERR_KEY, "unknown parameter; expected one of %s", all);
  }
  if (attr < 0) {
    const char *dot = strrchr(rest, '.');
    return rc_tune_fail(d, where, e->key, RC_ERR_KEY,
                        "unknown key \"%s\"; expected lower, upper or start", dot + 1);
  }
  if (!rc_tune_is_tunable((rc_param_id)id)) {
    rc_tunable_list(all, sizeof all);
    char key[160];
    snprintf(key, sizeof key, "tunables.%s", rc_param_infos[id].path);
    return rc_tune_fail(d, where, key, RC_ERR_KEY,
                        "not a tunable (tune may change only the controller keys of SPEC 5); "
                        "expected one of %s",
                        all);
  }
  if (attr == RC_TA_COUNT && !rc_is_none(e->text))
    return rc_tune_fail(d, where, e->key, RC_ERR_VALUE,
                        "\"%s\" is not a tunable's bounds; expected {lower: .., upper: ..} with an "
                        "optional start, or none",
                        strcmp(e->text, "{}") ? e->text : "an empty mapping");
  if (attr < RC_TA_COUNT) {
    double v = 0;
    rc_status st = rc_read_bound(d, where, e->key, e->text, &rc_param_infos[id], &v);
    if (st != RC_OK) return st;
  }
  int k = 0;
  while (k < *n && list[k].id != (rc_param_id)id) k++;
  if (k == *n) {
    if (*n == RC_TUNE_MAX)
      return rc_tune_fail(d, where, e->key, RC_ERR_VALUE, "more than %d tunables", RC_TUNE_MAX);
    memset(&list[k], 0, sizeof list[k]);
    list[k].id = (rc_param_id)id;
    list[k].first = e;
    (*n)++;
  }
  if (attr == RC_TA_COUNT)
    list[k].whole = e;
  else
    list[k].attr[attr] = e;
  return RC_OK;
}

/* one tunable from its entries into the spec (or nothing when `none` removed it) */
static rc_status rc_build_tunable(const rc_section *sec, const rc_tunable_entries *te,
                                  rc_tune_spec *s, rc_diag *d) {
  const rc_param_info *info = &rc_param_infos[te->id];
  const rc_section_entry *attr[RC_TA_COUNT];
  char where[600], key[160];
  bool any = false;
  for (int a = 0; a < RC_TA_COUNT; a++) {
    attr[a] = te->attr[a];
    /* `none` in a file removes what the files it is based on gave */
    if (attr[a] && te->whole) {
      if (attr[a]->file == te->whole->file) {
        rc_entry_where(sec, te->whole, where, sizeof where);
        snprintf(key, sizeof key, "tunables.%s", info->path);
        return rc_tune_fail(d, where, key, RC_ERR_VALUE,
                            "none and %s in the same file; expected one of them", rc_attr_names[a]);
      }
      if (attr[a]->file > te->whole->file) attr[a] = NULL;
    }
    any |= attr[a] != NULL;
  }
  if (!any) return RC_OK;
  rc_tunable *t = &s->t[s->n];
  memset(t, 0, sizeof *t);
  t->id = te->id;
  const rc_section_entry *first = attr[RC_TA_LOWER]   ? attr[RC_TA_LOWER]
                                  : attr[RC_TA_UPPER] ? attr[RC_TA_UPPER]
                                                      : attr[RC_TA_START];
  snprintf(t->file, sizeof t->file, "%s", sec->files[first->file]);
  t->line = first->line;
  snprintf(key, sizeof key, "tunables.%s", info->path);
  for (int a = 0; a < RC_TA_COUNT - 1; a++) {
    if (attr[a]) continue;
    snprintf(where, sizeof where, "%s:%d", t->file, t->line);
    return rc_tune_fail(
        d, where, key, RC_ERR_MISSING,
        "no %s bound; expected {lower: .., upper: ..} (in %s) with an optional start",
        rc_attr_names[a], info->unit);
  }
  double *dst[RC_TA_COUNT] = {&t->lower, &t->upper, &t->start};
  for (int a = 0; a < RC_TA_COUNT; a++) {
    if (!attr[a]) continue;
    char akey[180];
    snprintf(akey, sizeof akey, "%s.%s", key, rc_attr_names[a]);
    rc_entry_where(sec, attr[a], where, sizeof where);
    rc_status st = rc_read_bound(d, where, akey, attr[a]->text, info, dst[a]);
    if (st != RC_OK) return st;
  }
  if (!(t->lower < t->upper)) {
    rc_entry_where(sec, attr[RC_TA_UPPER], where, sizeof where);
    return rc_tune_fail(d, where, key, RC_ERR_VALUE,
                        "lower = %.15g%s%s is not below upper = %.15g%s%s; expected lower < upper",
                        t->lower, RC_UNIT_(info->unit), t->upper, RC_UNIT_(info->unit));
  }
  t->has_start = attr[RC_TA_START] != NULL;
  if (t->has_start && !(t->start >= t->lower && t->start <= t->upper)) {
    rc_entry_where(sec, attr[RC_TA_START], where, sizeof where);
    return rc_tune_fail(d, where, key, RC_ERR_RANGE,
                        "start = %.15g%s%s is outside [%.15g, %.15g]%s%s; expected lower <= start "
                        "<= upper",
                        t->start, RC_UNIT_(info->unit), t->lower, t->upper, RC_UNIT_(info->unit));
  }
  if (!t->has_start) t->start = NAN;
  s->n++;
  return RC_OK;
}

/* ---- operating points ---- */

/* a points.NAME.file / points.NAME.weight entry; into s unless check_only */
static rc_status rc_take_point(const rc_section *sec, const rc_section_entry *e, rc_tune_spec *s,
                               bool check_only, rc_diag *d) {
  char where[600], name[64];
  rc_entry_where(sec, e, where, sizeof where);
  if (!strcmp(e->key, "points")) {
    if (!strcmp(e->text, "{}") || rc_is_none(e->text)) return RC_OK; /* none: rc_none_removes */
    return rc_tune_fail(d, where, e->key, RC_ERR_VALUE,
                        "\"%s\" is not a mapping; expected points: {NAME: {file: FILE, weight: "
                        "W}, ...} or none",
                        e->text);
  }
  const char *rest = e->key + strlen("points.");
  const char *dot = strchr(rest, '.');
  if (!dot && rc_is_none(e->text)) return RC_OK; /* points.NAME: none (rc_none_removes) */
  if (!dot)
    return rc_tune_fail(d, where, e->key, RC_ERR_VALUE,
                        "\"%s\" is not a point; expected {file: FILE, weight: W} or none",
                        e->text);
  size_t nl = (size_t)(dot - rest);
  if (nl >= sizeof name)
    return rc_tune_fail(d, where, e->key, RC_ERR_VALUE, "point name too long");
  memcpy(name, rest, nl);
  name[nl] = '\0';
  const char *attr = dot + 1;
  bool is_file = !strcmp(attr, "file"), is_weight = !strcmp(attr, "weight");
  if (!is_file && !is_weight)
    return rc_tune_fail(d, where, e->key, RC_ERR_KEY, "unknown key \"%s\"; expected file or weight",
                        attr);
  double w = 1;
  char path[1024];
  if (is_weight) {
    if (!rc_units_number(e->text, &w))
      return rc_tune_fail(d, where, e->key, RC_ERR_VALUE, "\"%s\" is not a number; expected a "
                          "weight > 0", e->text);
    if (!(w > 0 && isfinite(w)))
      return rc_tune_fail(d, where, e->key, RC_ERR_RANGE, "%.15g is not positive; expected a "
                          "weight > 0", w);
  } else {
    if (!e->text[0] || !strcmp(e->text, "{}"))
      return rc_tune_fail(d, where, e->key, RC_ERR_VALUE, "empty; expected a parameter file");
    const char *from = sec->files[e->file];
    const char *slash = strrchr(from, '/');
    if (e->text[0] == '/' || !slash)
      snprintf(path, sizeof path, "%s", e->text);
    else
      snprintf(path, sizeof path, "%.*s/%s", (int)(slash - from), from, e->text);
    struct stat sb;
    if (stat(path, &sb) == 0 && !S_ISREG(sb.st_mode))
      return rc_tune_fail(d, where, e->key, RC_ERR_IO, "%s is %s; expected a parameter file",
                          path, S_ISDIR(sb.st_mode) ? "a directory" : "not a regular file");
    FILE *probe = fopen(path, "rb");
    if (!probe)
      return rc_tune_fail(d, where, e->key, RC_ERR_IO, "cannot read %s; expected a parameter file",
                          path);
    fclose(probe);
  }
  if (check_only) return RC_OK;
  int k = 0;
  while (k < s->n_pts && strcmp(s->pts[k].name, name)) k++;
  if (k == s->n_pts) {
    if (s->n_pts == RC_TUNE_PTS_MAX)
      return rc_tune_fail(d, where, e->key, RC_ERR_VALUE,
                          "more than %d points; expected at most %d operating points in one "
                          "tune (split the operating range into several tunes)",
                          RC_TUNE_PTS_MAX, RC_TUNE_PTS_MAX);
    rc_tune_point *p = &s->pts[s->n_pts++];
    memset(p, 0, sizeof *p);
    snprintf(p->name, sizeof p->name, "%s", name);
    p->weight = 1;
    snprintf(p->file, sizeof p->file, "%s", sec->files[e->file]);
    p->line = e->line;
  }
  if (is_weight)
    s->pts[k].weight = w;
  else
    snprintf(s->pts[k].path, sizeof s->pts[k].path, "%s", path);
  return RC_OK;
}

/* ---- constraints ---- */

/* units of the metrics that the parameter table has none of (J, W): name, SI
 * factor */
static const struct {
  const char *unit, *name;
  double factor;
} rc_con_units[] = {{"J", "J", 1}, {"J", "kJ", 1e3}, {"J", "mJ", 1e-3},
                    {"W", "W", 1}, {"W", "kW", 1e3}, {"W", "mW", 1e-3}};

/* a constraint's bound: "<number> <unit>" in a unit of the metric's dimension
 * (a bare number only for a dimensionless metric), into SI */
static rc_status rc_read_con_bound(rc_diag *d, const char *where, const char *key,
                                   const char *text, const char *unit, double *out) {
  char num[128], u[64] = "", err[900];
  const char *sp = strchr(text, ' ');
  size_t nl = sp ? (size_t)(sp - text) : strlen(text);
  if (nl >= sizeof num) nl = sizeof num - 1;
  memcpy(num, text, nl);
  num[nl] = '\0';
  if (sp) {
    while (*sp == ' ') sp++;
    snprintf(u, sizeof u, "%s", sp);
  }
  bool dimless = !strcmp(unit, "-");
  if (!u[0] && !dimless) {
    char acc[200] = "";
    rc_units_accepted(unit, acc, sizeof acc);
    for (size_t k = 0; k < sizeof rc_con_units / sizeof rc_con_units[0]; k++)
      if (!strcmp(rc_con_units[k].unit, unit))
        snprintf(acc + strlen(acc), sizeof acc - strlen(acc), "%s%s", acc[0] ? ", " : "",
                 rc_con_units[k].name);
    return rc_tune_fail(d, where, key, RC_ERR_UNIT,
                        "\"%s\" has no unit; expected a number with a unit of %s (%s)", text, unit,
                        acc);
  }
  for (size_t k = 0; k < sizeof rc_con_units / sizeof rc_con_units[0]; k++) {
    if (strcmp(rc_con_units[k].unit, unit)) continue;
    double v = 0;
    if (!rc_units_number(num, &v))
      return rc_tune_fail(d, where, key, RC_ERR_VALUE, "\"%s\" is not a number; expected e.g. 90 %s",
                          text, unit);
    for (size_t j = 0; j < sizeof rc_con_units / sizeof rc_con_units[0]; j++)
      if (!strcmp(rc_con_units[j].unit, unit) && !strcmp(rc_con_units[j].name, u))
        return *out = v * rc_con_units[j].factor, RC_OK;
    return rc_tune_fail(d, where, key, RC_ERR_UNIT,
                        "\"%s\" is not a unit of %s; expected %s, k%s or m%s", u, unit, unit, unit,
                        unit);
  }
  rc_status st = rc_units_parse(text, unit, out, err, sizeof err);
  if (st != RC_OK) return rc_tune_fail(d, where, key, st, "%s", err);
  if (!isfinite(*out))
    return rc_tune_fail(d, where, key, RC_ERR_VALUE, "\"%s\" is not finite; expected a number",
                        text);
  return RC_OK;
}

/* true for a metric that is never negative (SPEC 6): the times, the peak |F|,
 * |dw| and friction power, the friction work and the torque ratios; a bound
 * below 0 on one can never hold. The speeds v_ring, v_gear and w_lockin are
 * signed. */
static bool rc_metric_nonnegative(rc_tune_metric m) {
  switch (m) {
  case RC_TUNE_M_v_ring:
  case RC_TUNE_M_v_gear:
  case RC_TUNE_M_w_lockin:
    return false;
  default:
    return true;
  }
}

/* a constraints.METRIC.STAT entry (or constraints / constraints.METRIC as a
 * mapping); into s unless check_only */
static rc_status rc_take_constraint(const rc_section *sec, const rc_section_entry *e,
                                    rc_tune_spec *s, bool check_only, rc_diag *d) {
  char where[600], metric[128], list[600] = "";
  rc_entry_where(sec, e, where, sizeof where);
  if (!strcmp(e->key, "constraints")) {
    if (!strcmp(e->text, "{}") || rc_is_none(e->text)) return RC_OK;
    return rc_tune_fail(d, where, e->key, RC_ERR_VALUE,
                        "\"%s\" is not a mapping; expected constraints: {v_ring: {p99: 0.5 m/s}}",
                        e->text);
  }
  const char *rest = e->key + strlen("constraints.");
  const char *dot = strchr(rest, '.');
  size_t ml = dot ? (size_t)(dot - rest) : strlen(rest);
  if (ml >= sizeof metric) ml = sizeof metric - 1;
  memcpy(metric, rest, ml);
  metric[ml] = '\0';
  int m = rc_enum_lookup(rc_tune_metric_names, metric);
  if (m < 0) {
    for (int k = 0; rc_tune_metric_names[k]; k++)
      snprintf(list + strlen(list), sizeof list - strlen(list), "%s%s", k ? ", " : "",
               rc_tune_metric_names[k]);
    return rc_tune_fail(d, where, e->key, RC_ERR_KEY,
                        "unknown metric \"%s\"; expected one of %s", metric, list);
  }
  bool bo = m == RC_TUNE_M_BLOCKOUT_RATE;
  const char *expect_stats = bo ? "rate or upper95" : "mean, p50, p90, p95, p99, max or cvar95";
  if (!dot && rc_is_none(e->text)) return RC_OK; /* constraints.METRIC: none (rc_none_removes) */
  if (!dot)
    return rc_tune_fail(d, where, e->key, RC_ERR_VALUE,
                        "\"%s\" is not a statistic with its bound; expected {%s: BOUND} with a "
                        "statistic %s",
                        e->text, bo ? "upper95" : "p99", expect_stats);
  int c = rc_enum_lookup(rc_tune_cstat_names, dot + 1);
  bool ok = c >= 0 && (bo ? (c == RC_TUNE_CS_RATE || c == RC_TUNE_CS_UPPER95)
                          : (c != RC_TUNE_CS_RATE && c != RC_TUNE_CS_UPPER95));
  if (!ok)
    return rc_tune_fail(d, where, e->key, RC_ERR_KEY,
                        "unknown statistic \"%s\" of %s; expected %s", dot + 1, metric,
                        expect_stats);
  if (rc_is_none(e->text)) return RC_OK;
  double b = 0;
  rc_status st = rc_read_con_bound(d, where, e->key, e->text, rc_tune_metric_units[m], &b);
  if (st != RC_OK) return st;
  if (bo && !(b >= 0 && b <= 1))
    return rc_tune_fail(d, where, e->key, RC_ERR_RANGE,
                        "%.15g is outside [0, 1]; expected a rate", b);
  if (!bo && b < 0 && rc_metric_nonnegative((rc_tune_metric)m))
    return rc_tune_fail(d, where, e->key, RC_ERR_RANGE,
                        "%s can never hold: %s is never negative; expected a bound >= 0%s%s",
                        e->text, metric, RC_UNIT_(rc_tune_metric_units[m]));
  if (check_only) return RC_OK;
  if (s->n_con == RC_TUNE_CON_MAX)
    return rc_tune_fail(d, where, e->key, RC_ERR_VALUE,
                        "more than %d constraints; expected at most %d", RC_TUNE_CON_MAX,
                        RC_TUNE_CON_MAX);
  rc_tune_constraint *k = &s->con[s->n_con++];
  memset(k, 0, sizeof *k);
  k->metric = (rc_tune_metric)m;
  k->stat = (rc_tune_cstat)c;
  k->bound = b;
  snprintf(k->text, sizeof k->text, "%s", e->text);
  snprintf(k->file, sizeof k->file, "%s", sec->files[e->file]);
  k->line = e->line;
  return RC_OK;
}

/* ---- `none` for a list-like key ---- */

/* the keys that hold a list of entries below them: constraints, constraints.METRIC,
 * points, points.NAME, tunables (tunables.KEY merges attribute by attribute) */
static bool rc_list_key(const char *key) {
  if (!strcmp(key, "constraints") || !strcmp(key, "points") || !strcmp(key, "tunables"))
    return true;
  const char *rest = !strncmp(key, "constraints.", 12) ? key + 12
                     : !strncmp(key, "points.", 7)      ? key + 7
                                                        : NULL;
  return rest && rest[0] && !strchr(rest, '.');
}

/* `KEY: none` of a list-like key in a file removes every entry below KEY that
 * the files it is based on (deeper in the chain) gave: removed[i] marks them,
 * to be checked as the entries an outer file replaced are. An entry below KEY
 * in the same file as the `none` is refused; one of an outer file stays. */
static rc_status rc_none_removes(const rc_section *sec, bool *removed, rc_diag *d) {
  for (int i = 0; i < sec->n; i++) {
    const rc_section_entry *e = &sec->e[i];
    if (e->shadowed || !rc_is_none(e->text) || !rc_list_key(e->key)) continue;
    size_t kl = strlen(e->key);
    for (int j = 0; j < sec->n; j++) {
      const rc_section_entry *x = &sec->e[j];
      if (x->shadowed || strncmp(x->key, e->key, kl) != 0 || x->key[kl] != '.') continue;
      if (x->file > e->file) {
        removed[j] = true;
      } else if (x->file == e->file) {
        char where[600];
        rc_entry_where(sec, x, where, sizeof where);
        return rc_tune_fail(d, where, x->key, RC_ERR_VALUE,
                            "%s: none (line %d) and %s in the same file; expected one of them "
                            "(none removes what the base files give)",
                            e->key, e->line, x->key);
      }
    }
  }
  return RC_OK;
}

/* "objective, t_penalty, ..." for unknown keys */
static void rc_option_list(char *buf, size_t size) {
  size_t n = 0;
  buf[0] = '\0';
  for (int k = 0; k < RC_TK_COUNT && n < size; k++) {
    if (strchr(rc_tune_key_names[k], '.')) continue;
    int w = snprintf(buf + n, size - n, "%s, ", rc_tune_key_names[k]);
    if (w > 0) n += (size_t)w;
  }
  if (n < size) snprintf(buf + n, size - n, "validation, constraints, points or tunables");
}

rc_status rc_tune_spec_read(const char *path, rc_tune_spec *out, rc_diag *diag) {
  rc_section *sec = calloc(1, sizeof *sec);
  rc_tunable_entries *list = calloc(RC_TUNE_MAX, sizeof *list);
  rc_status st = RC_OK;
  int n_list = 0;
  char where[600];
  rc_spec_defaults(out);
  diag->msg[0] = '\0';
  if (!sec || !list) {
    snprintf(diag->msg, sizeof diag->msg, "%s: out of memory reading the tune section", path);
    st = RC_ERR_NOMEM;
    goto cleanup;
  }
  st = rc_yaml_read_section(path, "tune", sec, diag);
  if (st != RC_OK) goto cleanup;
  if (sec->n == 0) {
    st = RC_ERR_MISSING;
    snprintf(diag->msg, sizeof diag->msg,
             "%s: no tune: section (in the file or its base chain); expected tune: with at "
             "least tunables: {controller.presync.Kp: {lower: .., upper: ..}} (see docs/tune.md)",
             path);
    goto cleanup;
  }
  snprintf(out->section_where, sizeof out->section_where, "%s:%d",
           sec->files[sec->e[0].file], sec->e[0].line);
  /* the effective entries first, then the ones an outer file replaced: what
   * every file says is checked, also where it no longer counts */
  rc_tune_spec *scratch = malloc(sizeof *scratch);
  rc_tunable_entries *scratch_list = calloc(RC_TUNE_MAX, sizeof *scratch_list);
  int n_scratch = 0;
  if (!scratch || !scratch_list) {
    free(scratch);
    free(scratch_list);
    snprintf(diag->msg, sizeof diag->msg, "%s: out of memory reading the tune section", path);
    st = RC_ERR_NOMEM;
    goto cleanup;
  }
  /* `none` of a list-like key: the base files' entries below it no longer count */
  bool *removed = calloc((size_t)sec->n + 1, sizeof *removed);
  if (!removed) {
    free(scratch);
    free(scratch_list);
    snprintf(diag->msg, sizeof diag->msg, "%s: out of memory reading the tune section", path);
    st = RC_ERR_NOMEM;
    goto cleanup;
  }
  st = rc_none_removes(sec, removed, diag);
  for (int i = 0; st == RC_OK && i < 2 * sec->n; i++) {
    const rc_section_entry *e = &sec->e[i % sec->n];
    bool shadow_pass = i >= sec->n;
    if ((e->shadowed || removed[i % sec->n]) != shadow_pass) continue;
    rc_tune_spec *dst = shadow_pass ? scratch : out;
    rc_tunable_entries *dlist = shadow_pass ? scratch_list : list;
    int *dn = shadow_pass ? &n_scratch : &n_list;
    if (shadow_pass && *dn == RC_TUNE_MAX) *dn = 0;
    rc_entry_where(sec, e, where, sizeof where);
    int k = rc_option_find(e->key);
    if (k >= 0) {
      st = rc_read_option(dst, k, e->text, where, diag);
    } else if (!strncmp(e->key, "tunables.", 9)) {
      st = rc_take_tunable(sec, e, dlist, dn, diag);
    } else if (!strcmp(e->key, "points") || !strncmp(e->key, "points.", 7)) {
      st = rc_take_point(sec, e, dst, shadow_pass, diag);
    } else if (!strcmp(e->key, "constraints") || !strncmp(e->key, "constraints.", 12)) {
      st = rc_take_constraint(sec, e, dst, shadow_pass, diag);
    } else if (!strcmp(e->key, "tunables") || !strcmp(e->key, "validation")) {
      if (strcmp(e->text, "{}") != 0 && !(e->key[0] == 't' && rc_is_none(e->text)))
        st = rc_tune_fail(
            diag, where, e->key, RC_ERR_VALUE, "\"%s\" is not a mapping; expected %s", e->text,
            e->key[0] == 't' ? "tunables: {controller.presync.Kp: {lower: .., upper: ..}}"
                             : "validation: {samples: N, seed: S, plan: mc}");
    } else if (!strncmp(e->key, "validation.", 11)) {
      st = rc_tune_fail(diag, where, e->key, RC_ERR_KEY,
                        "unknown key; expected validation.samples, validation.seed or "
                        "validation.plan");
    } else {
      char all[400];
      rc_option_list(all, sizeof all);
      st = rc_tune_fail(diag, where, e->key, RC_ERR_KEY, "unknown key; expected one of %s", all);
    }
  }
  free(removed);
  free(scratch);
  free(scratch_list);
  for (int i = 0; st == RC_OK && i < n_list; i++) st = rc_build_tunable(sec, &list[i], out, diag);
  for (int k = 0; st == RC_OK && k < out->n_pts; k++)
    if (!out->pts[k].path[0]) {
      snprintf(where, sizeof where, "%s:%d", out->pts[k].file, out->pts[k].line);
      char key[120];
      snprintf(key, sizeof key, "points.%s", out->pts[k].name);
      st = rc_tune_fail(diag, where, key, RC_ERR_MISSING, "no file; expected {file: FILE, weight: W}");
    }
  if (st == RC_OK && out->n == 0)
    st = rc_tune_fail(diag, out->section_where, "tunables", RC_ERR_MISSING,
                      "no tunables; expected tunables: {controller.presync.Kp: {lower: .., upper: "
                      "..}} with at least one key");
cleanup:
  if (st != RC_OK) out->n = 0;
  free(list);
  free(sec);
  return st;
}

void rc_tune_spec_set_origin(rc_tune_spec *spec, rc_tune_key key, const char *option) {
  snprintf(spec->where[key], sizeof spec->where[key], "%s", option);
}

/* where option k was given, or the section for a default */
static const char *rc_option_where(const rc_tune_spec *s, rc_tune_key k) {
  return s->where[k][0] ? s->where[k] : s->section_where;
}

rc_status rc_tune_spec_resolve(rc_tune_spec *s, const rc_param_set *set,
                               const rc_spread_set *spread, rc_diag *diag) {
  char where[600], key[160], origin[600];
  rc_diag vd;
  diag->msg[0] = '\0';
  if (isnan(s->t_penalty)) s->t_penalty = set->p.t_max;
  if (s->optimizer_seed < 0) s->optimizer_seed = s->seed;
  if (s->val_samples == 0)
    s->val_samples = s->samples > RC_TUNE_VAL_DEFAULT ? s->samples : RC_TUNE_VAL_DEFAULT;
  if (s->val_seed < 0) s->val_seed = s->seed + 1;
  if (s->val_samples < s->samples)
    return rc_tune_fail(
        diag, rc_option_where(s, RC_TK_VAL_SAMPLES), "validation.samples", RC_ERR_VALUE,
        "%lld validation samples are fewer than the %lld of the sample set (%s); "
        "expected at least as many",
        (long long)s->val_samples, (long long)s->samples, rc_option_where(s, RC_TK_SAMPLES));
  if (s->val_seed == s->seed && s->plan != RC_PLAN_SOBOL)
    return rc_tune_fail(diag, rc_option_where(s, RC_TK_VAL_SEED), "validation.seed", RC_ERR_VALUE,
                        "%lld is also the seed of the sample set (%s): not an independent set; "
                        "expected another seed",
                        (long long)s->val_seed, rc_option_where(s, RC_TK_SEED));
  /* an upper95 bound that even no block-out in the set cannot meet */
  for (int k = 0; k < s->n_con; k++) {
    const rc_tune_constraint *c = &s->con[k];
    if (c->stat != RC_TUNE_CS_UPPER95) continue;
    const double z2 = 1.959963984540054 * 1.959963984540054;
    double hi0 = z2 / ((double)s->samples + z2);
    if (hi0 <= c->bound) continue;
    double need = ceil(z2 / c->bound - z2);
    snprintf(where, sizeof where, "%s:%d", c->file, c->line);
    return rc_tune_fail(diag, where, "constraints.blockout_rate.upper95", RC_ERR_VALUE,
                        "%.6g cannot hold with %lld samples (%s): even no block-out has a 95 %% "
                        "Wilson upper bound of %.6g; expected at least %.0f samples or a bound of "
                        "at least %.6g",
                        c->bound, (long long)s->samples, rc_option_where(s, RC_TK_SAMPLES), hi0,
                        need, hi0);
  }
  for (int i = 0; i < s->n; i++) {
    rc_tunable *t = &s->t[i];
    const rc_param_info *info = &rc_param_infos[t->id];
    snprintf(where, sizeof where, "%s:%d", t->file, t->line);
    snprintf(key, sizeof key, "tunables.%s", info->path);
    for (int j = 0; j < spread->n; j++)
      if (spread->s[j].id == t->id)
        return rc_tune_fail(diag, where, key, RC_ERR_VALUE,
                            "also spread (spread.%s at %s:%d); expected a key that is either tuned "
                            "or spread",
                            spread->s[j].path, spread->s[j].file, spread->s[j].line);
    /* a gain the controller's mode never uses would come back arbitrary */
    bool single = t->id == RC_P_single_Kp || t->id == RC_P_single_Ki;
    bool both = t->id == RC_P_ret_Kp || t->id == RC_P_ret_Ki;
    bool is_single = set->p.mode == RC_MODE_SINGLE_PI;
    if (!both && single != is_single) {
      const char *mf = set->origin.file[RC_P_mode];
      snprintf(origin, sizeof origin, "%s:%d", mf ? mf : "the default", set->origin.line[RC_P_mode]);
      return rc_tune_fail(diag, where, key, RC_ERR_VALUE,
                          "has no effect with controller.mode: %s (%s); expected a gain of the %s",
                          rc_mode_names[set->p.mode], mf ? origin : "the default",
                          is_single
                              ? "single PI (controller.single_pi) or of RETURN"
                              : "supervisor's states (presync, sync, unblock, index, override, "
                                "ret)");
    }
    if (t->has_start) continue;
    t->start = rc_param_get(&set->p, t->id, 0);
    if (t->start >= t->lower && t->start <= t->upper) continue;
    if (set->origin.file[t->id])
      snprintf(origin, sizeof origin, "%s:%d", set->origin.file[t->id], set->origin.line[t->id]);
    else
      snprintf(origin, sizeof origin, "the default");
    return rc_tune_fail(
        diag, where, key, RC_ERR_RANGE,
        "the start, the file's value %.15g%s%s (%s), is outside [%.15g, %.15g]%s%s; "
        "expected bounds around it or a start: within them",
        t->start, RC_UNIT_(info->unit), origin, t->lower, t->upper, RC_UNIT_(info->unit));
  }
  /* each tunable at each bound, the others at their starts */
  rc_param_set *work = malloc(sizeof *work);
  if (!work) {
    snprintf(diag->msg, sizeof diag->msg, "out of memory checking the tunables");
    return RC_ERR_NOMEM;
  }
  /* every tunable at its start */
  *work = *set;
  for (int j = 0; j < s->n; j++) {
    rc_param_set_value(&work->p, s->t[j].id, 0, s->t[j].start);
    if (!s->t[j].has_start) continue;
    work->origin.file[s->t[j].id] = s->t[j].file;
    work->origin.line[s->t[j].id] = s->t[j].line;
  }
  rc_status st = rc_params_validate(work, &vd);
  if (st != RC_OK)
    st = rc_tune_fail(diag, s->section_where, "tunables", st,
                      "with every tunable at its start the parameter set is invalid: %s", vd.msg);
  for (int i = 0; st == RC_OK && i < s->n; i++) {
    for (int end = 0; st == RC_OK && end < 2; end++) {
      const rc_tunable *t = &s->t[i];
      const rc_param_info *info = &rc_param_infos[t->id];
      *work = *set;
      for (int j = 0; j < s->n; j++) rc_param_set_value(&work->p, s->t[j].id, 0, s->t[j].start);
      double v = end ? t->upper : t->lower;
      rc_param_set_value(&work->p, t->id, 0, v);
      /* the bound comes from the tunable's line */
      work->origin.file[t->id] = t->file;
      work->origin.line[t->id] = t->line;
      st = rc_params_validate(work, &vd);
      if (st == RC_OK) continue;
      snprintf(where, sizeof where, "%s:%d", t->file, t->line);
      snprintf(key, sizeof key, "tunables.%s", info->path);
      st = rc_tune_fail(diag, where, key, st,
                        "at its %s bound (%.15g%s%s, the other tunables at their starts) the "
                        "parameter set is invalid: %s",
                        end ? "upper" : "lower", v, RC_UNIT_(info->unit), vd.msg);
    }
  }
  free(work);
  return st;
}

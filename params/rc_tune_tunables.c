/* rc_tune_tunables.c - the tunables of the tune: section: the SPEC 5 controller
 * keys that may be tuned, their entries (tunables.KEY.lower/upper/start or
 * none) gathered over the base chain and built into bounds and starts. */
#include <math.h>
#include <string.h>

#include "params/rc_params_internal.h"
#include "params/rc_tune_spec.h"
#include "params/rc_tune_spec_internal.h"
#include "params/rc_units.h"
#include "params/rc_yaml_internal.h"

/* the SPEC 5 tunables */
static const rc_param_id rc_tunables[] = {
    RC_P_presync_Kp, RC_P_presync_Ki, RC_P_unblock_Kp, RC_P_unblock_Ki, RC_P_index_Kp,
    RC_P_index_Ki,   RC_P_ret_Kp,     RC_P_ret_Ki,     RC_P_single_Kp,  RC_P_single_Ki,
    RC_P_I_sync0,    RC_P_I_sync,     RC_P_t_ramp,     RC_P_I_override, RC_P_v_trig,
    RC_P_t_trig,     RC_P_dx1,        RC_P_dx3,        RC_P_dx4,
};
#define RC_TUNABLE_COUNT ((int)(sizeof rc_tunables / sizeof rc_tunables[0]))

/* the attributes of a tunable, by name */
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

/* the "expected one of" list of the tunables */
static void rc_tunable_list(char *buf, size_t size) {
  size_t n = 0;
  buf[0] = '\0';
  for (int i = 0; i < RC_TUNABLE_COUNT && n < size; i++) {
    int w = snprintf(buf + n, size - n, "%s%s", i ? ", " : "", rc_param_infos[rc_tunables[i]].path);
    if (w > 0) n += (size_t)w;
  }
}


/* a bound or start of a tunable: a real in the key's unit within its range */
static rc_status rc_read_bound(rc_diag *d, const char *where, const char *akey, const char *text,
                               const rc_param_info *info, double *out) {
  bool lo_open = info->flags & RC_LO_OPEN, hi_open = info->flags & RC_HI_OPEN;
  rc_status st = rc_tune_read_real(d, where, akey, text, info->unit, info->lo, info->hi, lo_open,
                              hi_open, out);
  if (st != RC_ERR_RANGE) return st;
  /* name the key's range rather than "its range" */
  return rc_tune_fail(d, where, akey, RC_ERR_RANGE,
                      "%.15g%s%s is outside the range of %s; expected %.15g%s%s .. %.15g%s%s", *out,
                      RC_UNIT_(info->unit), info->path, info->lo, RC_UNIT_(info->unit), info->hi,
                      RC_UNIT_(info->unit));
}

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
rc_status rc_tune_take_tunable(const rc_section *sec, const rc_section_entry *e,
                                 rc_tunable_entries *list, int *n, rc_diag *d) {
  char where[600], close[256], all[900];
  const char *rest = e->key + strlen("tunables.");
  int id = -1, attr = 0;
  rc_tune_entry_where(sec, e, where, sizeof where);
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
  if (attr == RC_TA_COUNT && !rc_tune_is_none(e->text))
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
rc_status rc_tune_build_tunable(const rc_section *sec, const rc_tunable_entries *te,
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
        rc_tune_entry_where(sec, te->whole, where, sizeof where);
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
    rc_tune_entry_where(sec, attr[a], where, sizeof where);
    rc_status st = rc_read_bound(d, where, akey, attr[a]->text, info, dst[a]);
    if (st != RC_OK) return st;
  }
  if (!(t->lower < t->upper)) {
    rc_tune_entry_where(sec, attr[RC_TA_UPPER], where, sizeof where);
    return rc_tune_fail(d, where, key, RC_ERR_VALUE,
                        "lower = %.15g%s%s is not below upper = %.15g%s%s; expected lower < upper",
                        t->lower, RC_UNIT_(info->unit), t->upper, RC_UNIT_(info->unit));
  }
  t->has_start = attr[RC_TA_START] != NULL;
  if (t->has_start && !(t->start >= t->lower && t->start <= t->upper)) {
    rc_tune_entry_where(sec, attr[RC_TA_START], where, sizeof where);
    return rc_tune_fail(d, where, key, RC_ERR_RANGE,
                        "start = %.15g%s%s is outside [%.15g, %.15g]%s%s; expected lower <= start "
                        "<= upper",
                        t->start, RC_UNIT_(info->unit), t->lower, t->upper, RC_UNIT_(info->unit));
  }
  if (!t->has_start) t->start = NAN;
  s->n++;
  return RC_OK;
}

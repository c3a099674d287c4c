/* rc_spread.c - the spread: section (SPEC 7): distributions parsed from text,
 * keys and relative forms resolved against a loaded parameter set, the checks
 * of SPEC 3.4 over the whole range of the spreads, and the truncated inverse
 * CDFs the batch layer samples with.
 *
 * Choices where the header leaves room:
 * - the extremes of a normal or lognormal (for the single-key validation) are
 *   mean -/+ 6 sd and median*gsd^-/+6, the reach the 6-sd rule guarantees; its
 *   samples are truncated to the key's range, as the header says;
 * - the truncated normal quantile works in the lower half of the normal with
 *   the CDF P and in the upper half with its complement Q, so neither tail loses
 *   digits to cancellation (1 - P near 1); when the interval has no mass left in
 *   doubles (both bounds beyond ~37 sd in one tail) it falls back to uniform;
 * - `none` only needs an existing key (removing a spread from a key that is now
 *   a trace is legitimate); ±r% of a zero nominal is refused (no spread);
 * - the z default is left out only when the spread: section or a spread.*
 *   override names scenario.z (every scenario file sets scenario.z itself);
 *   its text, uniform(-pitch/2, pitch/2), may also be written out for z;
 * - a nested mapping in spread: (clutch_drag: {mu_cd: ...}) is the same as the
 *   dotted key; a spread.* override may quote its text ('...' or "...");
 * - for uniform (and ±r%) mean and sd are 0: unused;
 * - a temperature (scenario.T_oil, oil.T_ref: a unit with another zero) takes
 *   uniform, normal and truncnormal only: ±r% and lognormal would depend on
 *   the scale's zero; an sd is a difference, so 10 K is 10 degC;
 * - a key that is none (scenario.T_oil) takes absolute distributions; ±r% of it
 *   is refused. */
#include "params/rc_spread.h"

#include <ctype.h>
#include <gsl/gsl_cdf.h>
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "params/rc_params_internal.h"
#include "params/rc_units.h"
#include "params/rc_yaml_internal.h"

/* relative tolerance of the chamfer geometry check, as in rc_params.c */
#define RC_GEOMETRY_RTOL 1e-9

/* the z default and where it comes from */
static const char rc_z_default[] = "uniform(-pitch/2, pitch/2)";
static const char rc_default_origin[] = "(default)";
static const char rc_set_origin[] = "--set";

/* one distribution: its name, its arguments and the field each one fills */
typedef struct rc_dist_row {
  const char *name;
  rc_dist_kind kind;
  int n_args;
  const char *arg[4];  /* argument names, for messages */
  size_t field[4];     /* offsetof(rc_spread, <field of argument j>) */
  unsigned unitless;   /* bit j: argument j is a plain factor, not in the key's unit */
  unsigned difference; /* bit j: argument j is a difference of values (an sd): in
                          the key's unit without a scale's zero (10 K is 10 degC) */
} rc_dist_row;

#define RC_F_(m) offsetof(rc_spread, m)
static const rc_dist_row rc_dists[] = {
    {"uniform", RC_DIST_UNIFORM, 2, {"lo", "hi"}, {RC_F_(lo), RC_F_(hi)}, 0u, 0u},
    {"normal", RC_DIST_NORMAL, 2, {"mean", "sd"}, {RC_F_(mean), RC_F_(sd)}, 0u, 2u},
    {"truncnormal",
     RC_DIST_TRUNCNORMAL,
     4,
     {"mean", "sd", "lo", "hi"},
     {RC_F_(mean), RC_F_(sd), RC_F_(lo), RC_F_(hi)},
     0u,
     2u},
    {"lognormal", RC_DIST_LOGNORMAL, 2, {"median", "gsd"}, {RC_F_(mean), RC_F_(sd)}, 2u, 0u},
};
#undef RC_F_
#define RC_DIST_COUNT ((int)(sizeof rc_dists / sizeof rc_dists[0]))

/* the prefixes of the relative form ±r% */
static const char *const rc_relative_prefixes[] = {"\xc2\xb1", "+/-", "+-", NULL};

/* the SPEC 3.4 geometry keys, and the end of a spread on each that makes the
 * chamfers deepest or the stroke shortest */
typedef struct rc_geometry_row {
  rc_param_id id;
  bool worst_hi;
} rc_geometry_row;

enum { RC_G_PITCH, RC_G_CLEARANCE, RC_G_BETA, RC_G_X_IN, RC_G_X_GEAR, RC_GEOMETRY_COUNT };

static const rc_geometry_row rc_geometry[RC_GEOMETRY_COUNT] = {
    [RC_G_PITCH] = {RC_P_pitch, true},   [RC_G_CLEARANCE] = {RC_P_clearance, false},
    [RC_G_BETA] = {RC_P_beta, false},    [RC_G_X_IN] = {RC_P_x_in, false},
    [RC_G_X_GEAR] = {RC_P_x_gear, true},
};

/* ---- text helpers ---- */

/* [s, e) without white space at both ends into buf; false when it does not fit */
static bool rc_trim_copy(const char *s, const char *e, char *buf, size_t size) {
  while (s < e && isspace((unsigned char)*s)) s++;
  while (e > s && isspace((unsigned char)e[-1])) e--;
  if ((size_t)(e - s) >= size) return false;
  memcpy(buf, s, (size_t)(e - s));
  buf[e - s] = '\0';
  return true;
}

/* text equals word, ignoring white space anywhere */
static bool rc_same_words(const char *text, const char *word) {
  for (;; text++, word++) {
    while (isspace((unsigned char)*text)) text++;
    while (isspace((unsigned char)*word)) word++;
    if (*text != *word) return false;
    if (!*text) return true;
  }
}

/* the text `none` (any case, white space around it) */
static bool rc_is_none(const char *text) {
  char buf[16];
  return rc_trim_copy(text, text + strlen(text), buf, sizeof buf) && !strcasecmp(buf, "none");
}

/* " unit" for messages, empty for dimensionless keys */
#define RC_SP_(info) rc_unit_space((info)->unit), rc_unit_text((info)->unit)

/* "expected uniform(lo, hi), ..., ±r% or none" */
static void rc_expected_dists(char *buf, size_t size) {
  size_t n = (size_t)snprintf(buf, size, "expected ");
  for (int i = 0; i < RC_DIST_COUNT && n < size; i++) {
    n += (size_t)snprintf(buf + n, size - n, "%s(", rc_dists[i].name);
    for (int j = 0; j < rc_dists[i].n_args && n < size; j++)
      n += (size_t)snprintf(buf + n, size - n, "%s%s", j ? ", " : "", rc_dists[i].arg[j]);
    if (n < size) n += (size_t)snprintf(buf + n, size - n, "), ");
  }
  if (n < size) snprintf(buf + n, size - n, "\xc2\xb1r%% or none");
}

/* ---- diagnostics ---- */

/* where an entry was written: "file:line", "--set spread.key=text" or "(default)" */
static const char *rc_where(const char *file, int line, const char *key, const char *text,
                            char *buf, size_t size) {
  if (!strcmp(file, rc_set_origin))
    snprintf(buf, size, "--set spread.%s=%s", key, text);
  else if (line <= 0)
    snprintf(buf, size, "%s", file);
  else
    snprintf(buf, size, "%s:%d", file, line);
  return buf;
}

/* rc_fail for an entry: diag = "<where>: spread.<key>: <what>"; returns status */
#define rc_fail_at(d, file, line, key, text, status, ...)                                          \
  rc_fail((d), (status), rc_where((file), (line), (key), (text), (char[900]){""}, 900), "spread.", \
          (key), __VA_ARGS__)

/* ... for spread s */
#define rc_spread_fail(d, s, status, ...) \
  rc_fail_at((d), (s)->file, (s)->line, (s)->path, (s)->text, (status), __VA_ARGS__)

/* ---- parsing ---- */

/* v lies in the key's range (open ends respected) */
static bool rc_above_lo(const rc_param_info *info, double v) {
  return info->flags & RC_LO_OPEN ? v > info->lo : v >= info->lo;
}
static bool rc_below_hi(const rc_param_info *info, double v) {
  return info->flags & RC_HI_OPEN ? v < info->hi : v <= info->hi;
}

static void rc_reach_advice(const rc_spread *s, const rc_param_info *info, const char *text,
                            double limit, bool up, char *buf, size_t size);

/* a value of the distribution (what names it: "lo", "mean - 6 sd") in range */
static rc_status rc_check_in_range(const rc_param_info *info, const char *what, double v,
                                   const char *hint, char *err, size_t size) {
  bool lo_ok = rc_above_lo(info, v), hi_ok = rc_below_hi(info, v);
  if (lo_ok && hi_ok) return RC_OK;
  bool open = lo_ok ? info->flags & RC_HI_OPEN : info->flags & RC_LO_OPEN;
  const char *op = lo_ok ? (open ? "<" : "<=") : (open ? ">" : ">=");
  snprintf(err, size, "%s = %.15g%s%s is outside the range of %s; expected %s %s %.15g%s%s%s",
           what, v, RC_SP_(info), info->path, what, op, lo_ok ? info->hi : info->lo, RC_SP_(info),
           hint);
  return RC_ERR_RANGE;
}

/* an unbounded distribution's reach at one end of the key's range: in range, or
 * refused with the rule, the probability beyond that end before the truncation
 * and what to write instead */
static rc_status rc_check_reach_end(const rc_spread *s, const rc_param_info *info,
                                    const char *text, bool up, char *err, size_t size) {
  double lo, hi;
  rc_spread_reach(s, &lo, &hi);
  bool normal = s->kind == RC_DIST_NORMAL;
  double g6 = pow(s->sd, RC_SPREAD_SIGMAS);
  double v = normal ? s->mean + (up ? 1 : -1) * RC_SPREAD_SIGMAS * s->sd
                    : (up ? s->mean * g6 : s->mean / g6);
  const char *what = normal ? (up ? "mean + 6 sd" : "mean - 6 sd")
                            : (up ? "median*gsd^6" : "median/gsd^6");
  if (up ? rc_below_hi(info, v) : rc_above_lo(info, v)) return RC_OK;
  /* the probability beyond the key's end before batch truncates to the range */
  rc_spread u = *s;
  u.lo = normal ? -INFINITY : 0;
  u.hi = INFINITY;
  char advice[900];
  rc_reach_advice(&u, info, text, up ? info->hi : info->lo, up, advice, sizeof advice);
  return rc_check_in_range(info, what, v, advice, err, size);
}

/* the intrinsic checks of a parsed distribution (written as text) and its fit in
 * the key's range */
static rc_status rc_check_dist(const rc_spread *s, const rc_param_info *info, const char *text,
                               char *err, size_t size) {
  rc_status st = RC_OK;
  bool bounded = s->kind == RC_DIST_UNIFORM || s->kind == RC_DIST_TRUNCNORMAL;
  if (s->kind != RC_DIST_UNIFORM && s->kind != RC_DIST_LOGNORMAL && !(s->sd >= 0)) {
    snprintf(err, size, "sd = %.15g%s%s is negative; expected sd >= 0", s->sd, RC_SP_(info));
    return RC_ERR_VALUE;
  }
  if (bounded && !(s->lo <= s->hi)) {
    /* the distribution as written first (its numbers may be in another unit than
     * the key's: uniform(2100 rpm, 1900 rpm)) */
    snprintf(err, size, "%s: lo = %.6g%s%s is above hi = %.6g%s%s; expected lo <= hi",
             text ? text : "the distribution", s->lo, RC_SP_(info), s->hi, RC_SP_(info));
    return RC_ERR_VALUE;
  }
  if (s->kind == RC_DIST_LOGNORMAL && !(s->mean > 0)) {
    snprintf(err, size, "median = %.15g%s%s; expected median > 0", s->mean, RC_SP_(info));
    return RC_ERR_VALUE;
  }
  if (s->kind == RC_DIST_LOGNORMAL && !(s->sd >= 1)) {
    snprintf(err, size, "gsd = %.15g is below 1; expected a geometric sd gsd >= 1", s->sd);
    return RC_ERR_VALUE;
  }
  if (bounded) {
    st = rc_check_in_range(info, "lo", s->lo, "", err, size);
    if (st == RC_OK) st = rc_check_in_range(info, "hi", s->hi, "", err, size);
  } else {
    st = rc_check_reach_end(s, info, text, false, err, size);
    if (st == RC_OK) st = rc_check_reach_end(s, info, text, true, err, size);
  }
  return st;
}

/* the length of a relative prefix at the start of text, 0 if none */
static size_t rc_relative_prefix(const char *text) {
  for (int i = 0; rc_relative_prefixes[i]; i++) {
    size_t n = strlen(rc_relative_prefixes[i]);
    if (!strncmp(text, rc_relative_prefixes[i], n)) return n;
  }
  return 0;
}

/* "r%" after a ± prefix: uniform within ±r % of the nominal */
static rc_status rc_parse_relative(const char *text, const char *rest, const rc_param_info *info,
                                   double nominal, rc_spread *out, char *err, size_t size) {
  char num[64];
  double r = 0;
  const char *pct = strrchr(rest, '%');
  if (!pct || pct[1] != '\0' || !rc_trim_copy(rest, pct, num, sizeof num) ||
      !rc_units_number(num, &r)) {
    snprintf(err, size,
             "\"%s\" is not a relative spread; expected \xc2\xb1r%% with r a plain number, "
             "like \xc2\xb1"
             "20%%",
             text);
    return RC_ERR_VALUE;
  }
  if (r < 0) {
    snprintf(err, size, "r = %.15g %% is negative; expected \xc2\xb1r%% with r >= 0", r);
    return RC_ERR_VALUE;
  }
  if (isnan(nominal)) {
    snprintf(err, size,
             "\xc2\xb1%.15g%% of none: the key has no value to spread around; expected an "
             "absolute distribution like uniform(lo, hi)",
             r);
    return RC_ERR_VALUE;
  }
  if (nominal == 0 || !isfinite(nominal)) {
    snprintf(err, size,
             "\xc2\xb1%.15g%% of a nominal value of %.15g%s%s is no spread; expected "
             "uniform(lo, hi) for a key whose nominal value is 0",
             r, nominal, RC_SP_(info));
    return RC_ERR_VALUE;
  }
  out->kind = RC_DIST_UNIFORM;
  out->lo = nominal * (1 - r / 100);
  out->hi = nominal * (1 + r / 100);
  /* a negative nominal: (1 + r) gives the lower end */
  if (out->lo > out->hi) {
    double t = out->lo;
    out->lo = out->hi;
    out->hi = t;
  }
  return RC_OK;
}

/* the row of a distribution name (n characters), or NULL */
static const rc_dist_row *rc_dist_find(const char *name, size_t n) {
  for (int i = 0; i < RC_DIST_COUNT; i++)
    if (strlen(rc_dists[i].name) == n && !strncmp(rc_dists[i].name, name, n)) return &rc_dists[i];
  return NULL;
}

/* name(arg, ...) with each argument a number, with an optional unit */
static rc_status rc_parse_call(const char *text, const rc_param_info *info, rc_spread *out,
                               char *err, size_t size) {
  char expected[300], arg[128], why[900];
  const char *args[5];
  size_t n = 0, len = strlen(text);
  int count = 0;
  double x = 0;
  rc_expected_dists(expected, sizeof expected);
  while (isalnum((unsigned char)text[n]) || text[n] == '_') n++;
  const char *open = text + n;
  while (isspace((unsigned char)*open)) open++;
  if (n == 0 || *open != '(') {
    bool number = rc_units_number(text, &x) || rc_units_parse(text, info->unit, &x, why,
                                                              sizeof why) == RC_OK;
    snprintf(err, size, "\"%s\" is %s; %s%s", text,
             number ? "a value, not a distribution" : "not a distribution", expected,
             number ? " (a fixed value belongs to the key itself, outside spread:)" : "");
    return RC_ERR_VALUE;
  }
  const rc_dist_row *row = rc_dist_find(text, n);
  if (!row) {
    snprintf(err, size, "unknown distribution \"%.*s\"; %s", (int)n, text, expected);
    return RC_ERR_VALUE;
  }
  if (text[len - 1] != ')') {
    snprintf(err, size, "\"%s\" does not end with \")\"; expected %s(...) and nothing after it",
             text, row->name);
    return RC_ERR_VALUE;
  }
  /* split the arguments at commas (no unit contains one) */
  const char *a = open + 1, *end = text + len - 1;
  for (const char *c = a; c <= end && count < 5; c++)
    if (c == end || *c == ',') args[count++] = c;
  if (count == 1 && rc_trim_copy(a, end, arg, sizeof arg) && !arg[0]) count = 0;
  if (count != row->n_args) {
    char list[64] = "";
    for (int j = 0; j < row->n_args; j++)
      snprintf(list + strlen(list), sizeof list - strlen(list), "%s%s", j ? ", " : "",
               row->arg[j]);
    /* a comma between two digits may be a decimal comma ("uniform(0,03, 0.04)") */
    bool comma = false;
    for (const char *c = a + 1; c < end && !comma; c++)
      comma = *c == ',' && isdigit((unsigned char)c[-1]) && isdigit((unsigned char)c[1]);
    snprintf(err, size, "%s takes %d arguments (%s) but %s%d %s given; expected %s(%s)%s",
             row->name, row->n_args, list, count >= 5 ? "more than " : "", count >= 5 ? 4 : count,
             count == 1 ? "is" : "are", row->name, list,
             comma ? " (a comma between digits: the decimal separator is a point, 0.5 not 0,5)"
                   : "");
    return RC_ERR_VALUE;
  }
  for (int j = 0; j < count; j++) {
    const char *unit = row->unitless >> j & 1u ? "-" : info->unit;
    rc_status st = RC_OK;
    if (!rc_trim_copy(a, args[j], arg, sizeof arg)) {
      snprintf(err, size, "argument %d (%s) of %s is too long; expected a number", j + 1,
               row->arg[j], row->name);
      return RC_ERR_VALUE;
    }
    double *field = (double *)((char *)out + row->field[j]);
    if (row->difference >> j & 1u)
      st = rc_units_parse_difference(arg, unit, field, why, sizeof why);
    else
      st = rc_units_parse(arg, unit, field, why, sizeof why);
    if (st != RC_OK) {
      snprintf(err, size, "argument %d (%s) of %s: %s", j + 1, row->arg[j], row->name, why);
      return st;
    }
    a = args[j] + 1;
  }
  out->kind = row->kind;
  /* unbounded distributions are truncated to the key's range */
  if (row->kind == RC_DIST_NORMAL || row->kind == RC_DIST_LOGNORMAL) {
    out->lo = info->lo;
    out->hi = info->hi;
  }
  return RC_OK;
}

rc_status rc_spread_parse(const char *text, const rc_param_info *info, double nominal,
                          rc_spread *out, char *err, size_t err_size) {
  char buf[256], expected[300];
  rc_status st = RC_OK;
  out->mean = out->sd = out->lo = out->hi = 0;
  out->kind = RC_DIST_UNIFORM;
  err[0] = '\0';
  if (!rc_trim_copy(text, text + strlen(text), buf, sizeof buf)) {
    snprintf(err, err_size, "the distribution is too long; expected at most %zu characters",
             sizeof buf - 1);
    return RC_ERR_VALUE;
  }
  if (!buf[0]) {
    rc_expected_dists(expected, sizeof expected);
    snprintf(err, err_size, "missing distribution; %s", expected);
    return RC_ERR_VALUE;
  }
  size_t prefix = rc_relative_prefix(buf);
  /* a ratio of temperatures depends on the scale's zero (10 % of 40 degC is not
   * 10 % of 313.15 K): only absolute distributions */
  if (rc_units_affine(info->unit) &&
      (prefix || !strncmp(buf, "lognormal", strlen("lognormal")))) {
    snprintf(err, err_size,
             "%s of %s depends on the zero of its scale (degC or K); expected uniform, "
             "normal or truncnormal, like uniform(30 degC, 110 degC)",
             prefix ? "a relative spread" : "a lognormal", rc_units_dimension(info->unit));
    return RC_ERR_VALUE;
  }
  if (prefix)
    st = rc_parse_relative(buf, buf + prefix, info, nominal, out, err, err_size);
  else
    st = rc_parse_call(buf, info, out, err, err_size);
  if (st == RC_OK) st = rc_check_dist(out, info, buf, err, err_size);
  return st;
}

/* ---- keys ---- */

/* the names of a map's elements ("1, 2, 3, 4, 5, 6, 7, R"), first index of them */
static const char *const *rc_map_names(const rc_param_info *info, int *first) {
  *first = rc_param_types[info->type].first;
  return rc_param_types[info->type].elements;
}

static void rc_join_names(const char *const *names, int first, char *buf, size_t size) {
  size_t n = 0;
  buf[0] = '\0';
  for (int i = first; names[i] && n < size; i++)
    n += (size_t)snprintf(buf + n, size - n, "%s%s", i > first ? ", " : "", names[i]);
}

/* the parameter and element of a spread key ("gearbox.J_gear.2") */
static rc_status rc_spread_target(const char *key, rc_spread *s, char *err, size_t size) {
  char parent[128], list[64], close[256];
  int first = 0, id = rc_param_find(key);
  const char *dot = strrchr(key, '.');
  s->element = 0;
  if (id >= 0) {
    const char *const *names = rc_map_names(&rc_param_infos[id], &first);
    if (names) {
      rc_join_names(names, first, list, sizeof list);
      snprintf(err, size, "a map of one value per element (%s); expected one element, like %s.%s",
               list, key, names[first]);
      return RC_ERR_KEY;
    }
    s->id = (rc_param_id)id;
    return RC_OK;
  }
  if (dot && (size_t)(dot - key) < sizeof parent) {
    snprintf(parent, sizeof parent, "%.*s", (int)(dot - key), key);
    id = rc_param_find(parent);
    const char *const *names = id >= 0 ? rc_map_names(&rc_param_infos[id], &first) : NULL;
    if (names) {
      int e = rc_enum_lookup(names, dot + 1);
      if (e >= first) {
        s->id = (rc_param_id)id;
        s->element = e;
        return RC_OK;
      }
      rc_join_names(names, first, list, sizeof list);
      snprintf(err, size, "unknown element \"%s\" of %s; expected one of %s", dot + 1, parent,
               list);
      return RC_ERR_KEY;
    }
  }
  rc_yaml_suggest_path(key, close, sizeof close);
  if (close[0])
    snprintf(err, size, "unknown key; expected a parameter path (did you mean %s?)", close);
  else
    snprintf(err, size,
             "unknown key; expected a numeric parameter path like clutch_drag.mu_cd or "
             "gearbox.J_gear.2 (see railcal params keys)");
  return RC_ERR_KEY;
}

/* the spread checks of the type interface (rc_param_types[].spreadable): a
 * spread takes a real, a map element or a constant signal */
rc_status rc_spread_ok(const rc_param_info *info, const void *f, char *err, size_t size) {
  (void)info, (void)f, (void)err, (void)size;
  return RC_OK;
}

rc_status rc_spread_signal(const rc_param_info *info, const void *f, char *err, size_t size) {
  const rc_signal *sg = (const rc_signal *)f;
  if (sg->n == 1) return RC_OK;
  snprintf(err, size,
           "a trace signal ({t, v} table of %d points); expected a key with a constant "
           "value (a trace is not sampled: give %s a constant to spread it)",
           sg->n, info->path);
  return RC_ERR_KEY;
}

rc_status rc_spread_int(const rc_param_info *info, const void *f, char *err, size_t size) {
  (void)info;
  snprintf(err, size, "an integer count (%d); expected a real-valued key (counts are not sampled)",
           *(const int *)f);
  return RC_ERR_KEY;
}

rc_status rc_spread_no(const rc_param_info *info, const void *f, char *err, size_t size) {
  (void)f;
  snprintf(err, size,
           "not a numeric key (%s); expected a real-valued key, a gear or shaft map element "
           "or a constant signal",
           rc_param_types[info->type].noun);
  return RC_ERR_KEY;
}

/* the key takes a spread */
static rc_status rc_check_numeric(const rc_param_set *set, const rc_spread *s, char *err,
                                  size_t size) {
  return RC_TYPE_OF(s->id)->spreadable(&rc_param_infos[s->id], RC_CFIELD(&set->p, s->id), err,
                                       size);
}

static bool rc_is_geometry(rc_param_id id) {
  for (int i = 0; i < RC_GEOMETRY_COUNT; i++)
    if (rc_geometry[i].id == id) return true;
  return false;
}

/* one entry of the section into s: key, numeric type, distribution */
static rc_status rc_spread_resolve(const char *key, const char *text, const char *file, int line,
                                   const rc_param_set *set, rc_spread *s, rc_diag *diag) {
  char err[900];
  memset(s, 0, sizeof *s);
  /* too long is refused below: copy at most what fits */
  snprintf(s->path, sizeof s->path, "%.*s", (int)sizeof s->path - 1, key);
  snprintf(s->text, sizeof s->text, "%.*s", (int)sizeof s->text - 1, text);
  snprintf(s->file, sizeof s->file, "%s", file);
  s->line = line;
  if (strlen(key) >= sizeof s->path)
    return rc_fail_at(diag, file, line, key, text, RC_ERR_KEY,
                      "a key of %zu characters; expected a parameter path of at most %zu",
                      strlen(key), sizeof s->path - 1);
  if (strlen(text) >= sizeof s->text)
    return rc_spread_fail(diag, s, RC_ERR_VALUE,
                          "the distribution is %zu characters long; expected at most %zu",
                          strlen(text), sizeof s->text - 1);
  rc_status st = rc_spread_target(key, s, err, sizeof err);
  if (st == RC_OK) st = rc_check_numeric(set, s, err, sizeof err);
  if (st != RC_OK) return rc_spread_fail(diag, s, st, "%s", err);
  const rc_param_info *info = &rc_param_infos[s->id];
  if (s->id == RC_P_z && rc_same_words(text, rc_z_default)) {
    /* z over one pitch: pitch and z are both documented in mm */
    s->kind = RC_DIST_UNIFORM;
    s->lo = -set->p.pitch / 2;
    s->hi = set->p.pitch / 2;
    st = rc_check_dist(s, info, s->text, err, sizeof err);
  } else {
    st = rc_spread_parse(text, info, rc_param_get(&set->p, s->id, s->element), s, err, sizeof err);
  }
  if (st != RC_OK) return rc_spread_fail(diag, s, st, "%s", err);
  if (rc_is_geometry(s->id) && (s->kind == RC_DIST_NORMAL || s->kind == RC_DIST_LOGNORMAL))
    return rc_spread_fail(
        diag, s, RC_ERR_GEOMETRY,
        "an unbounded distribution on a geometry key; expected uniform, truncnormal "
        "or \xc2\xb1r%% (SPEC 3.4 checks the chamfer geometry over the whole range of "
        "a spread on pitch, clearance, beta, x_in or x_gear)");
  return RC_OK;
}

/* ---- the section ---- */

/* the entry of key in the section, or NULL */
static rc_section_entry *rc_entry_find(rc_section *sec, const char *key) {
  for (int i = 0; i < sec->n; i++)
    if (!strcmp(sec->e[i].key, key)) return &sec->e[i];
  return NULL;
}

/* one "spread.key=text" override into the section: replaces an entry of the same
 * key in its place, or adds one at the end (file index -1: --set) */
static rc_status rc_take_override(rc_section *sec, const char *assign, rc_diag *diag) {
  char key[sizeof sec->e[0].key], text[sizeof sec->e[0].text];
  const char *eq = strchr(assign, '=');
  const char *k = assign;
  while (isspace((unsigned char)*k)) k++;
  k += strlen("spread.");
  bool fits = rc_trim_copy(k, eq, key, sizeof key);
  if (!fits) {
    snprintf(diag->msg, sizeof diag->msg,
             "--set %s: the key is too long; expected a parameter path of at most %zu "
             "characters",
             assign, sizeof key - 1);
    return RC_ERR_USAGE;
  }
  if (!rc_trim_copy(eq + 1, eq + strlen(eq), text, sizeof text))
    return rc_fail_at(diag, rc_set_origin, 0, key, eq + 1, RC_ERR_VALUE,
                      "the distribution is too long; expected at most %zu characters",
                      sizeof text - 1);
  /* one pair of quotes around the text, as a shell may leave them */
  size_t n = strlen(text);
  if (n >= 2 && (text[0] == '"' || text[0] == '\'') && text[n - 1] == text[0]) {
    memmove(text, text + 1, n - 2);
    text[n - 2] = '\0';
  }
  rc_section_entry *e = rc_entry_find(sec, key);
  if (!e && sec->n == RC_SECTION_MAX)
    return rc_fail_at(diag, rc_set_origin, 0, key, text, RC_ERR_VALUE,
                      "more than %d spread keys; expected at most %d", RC_SECTION_MAX,
                      RC_SECTION_MAX);
  if (!e) {
    e = &sec->e[sec->n++];
    snprintf(e->key, sizeof e->key, "%s", key);
  }
  snprintf(e->text, sizeof e->text, "%s", text);
  e->file = -1;
  e->line = 0;
  return RC_OK;
}

/* one entry (NULL: the z default) as the next spread of out */
static rc_status rc_add_spread(const rc_section *sec, const rc_section_entry *e,
                               const rc_param_set *set, rc_spread_set *out, rc_diag *diag) {
  const char *key = e ? e->key : "scenario.z", *text = e ? e->text : rc_z_default;
  const char *file = !e ? rc_default_origin : e->file < 0 ? rc_set_origin : sec->files[e->file];
  int line = e ? e->line : 0;
  if (out->n == RC_SPREAD_MAX)
    return rc_fail_at(diag, file, line, key, text, RC_ERR_VALUE,
                      "more than %d spread inputs; expected at most %d (RC_SPREAD_MAX)",
                      RC_SPREAD_MAX, RC_SPREAD_MAX);
  rc_spread *s = &out->s[out->n];
  rc_status st = rc_spread_resolve(key, text, file, line, set, s, diag);
  if (st != RC_OK) return st;
  for (int j = 0; j < out->n; j++) {
    const rc_spread *o = &out->s[j];
    if (o->id != s->id || o->element != s->element) continue;
    char where[900];
    rc_where(o->file, o->line, o->path, o->text, where, sizeof where);
    return rc_spread_fail(diag, s, RC_ERR_KEY,
                          "the same parameter as spread.%s (%s); expected each parameter once",
                          o->path, where);
  }
  out->n++;
  return RC_OK;
}

/* the spreads in order: z first (the default unless the section names z),
 * then the entries as they first appear; `none` removes an entry */
static rc_status rc_collect(const rc_section *sec, const rc_param_set *set, rc_spread_set *out,
                            rc_diag *diag) {
  const rc_section_entry *z = NULL;
  rc_spread probe;
  char err[900];
  rc_status st = RC_OK;
  for (int i = 0; i < sec->n; i++)
    if (!strcmp(sec->e[i].key, "scenario.z")) z = &sec->e[i];
  if (!z || !rc_is_none(z->text)) st = rc_add_spread(sec, z, set, out, diag);
  for (int i = 0; st == RC_OK && i < sec->n; i++) {
    const rc_section_entry *e = &sec->e[i];
    if (e == z) continue;
    if (!rc_is_none(e->text)) {
      st = rc_add_spread(sec, e, set, out, diag);
      continue;
    }
    /* none: the key must still exist */
    st = rc_spread_target(e->key, &probe, err, sizeof err);
    if (st != RC_OK)
      st = rc_fail_at(diag, e->file < 0 ? rc_set_origin : sec->files[e->file], e->line, e->key,
                      e->text, st, "%s", err);
  }
  return st;
}

/* ---- checks over the whole range ---- */

bool rc_spread_unbounded(const rc_spread *s) {
  return s->kind == RC_DIST_NORMAL || s->kind == RC_DIST_LOGNORMAL;
}

void rc_spread_reach(const rc_spread *s, double *lo, double *hi) {
  *lo = s->lo;
  *hi = s->hi;
  if (s->kind == RC_DIST_NORMAL) {
    *lo = fmax(s->lo, s->mean - RC_SPREAD_SIGMAS * s->sd);
    *hi = fmin(s->hi, s->mean + RC_SPREAD_SIGMAS * s->sd);
  } else if (s->kind == RC_DIST_LOGNORMAL) {
    double g6 = pow(s->sd, RC_SPREAD_SIGMAS);
    *lo = fmax(s->lo, s->mean / g6);
    *hi = fmin(s->hi, s->mean * g6);
  }
}

/* (rc_spread.h) */
double rc_spread_beyond(const rc_spread *s, double limit, bool up) {
  if (!rc_spread_unbounded(s)) {
    /* a bounded spread: the share of its interval beyond the limit (uniform), or
     * the truncated normal's mass there */
    if (s->kind == RC_DIST_UNIFORM) {
      double w = s->hi - s->lo;
      if (!(w > 0)) return up ? s->lo > limit : s->lo < limit;
      double f = ((up ? s->hi - limit : limit - s->lo)) / w;
      return fmin(1, fmax(0, f));
    }
  }
  /* in standard units: the normal (of ln x for a lognormal) truncated to [a, b] */
  double m = s->mean, sd = s->sd, a, b, z;
  if (s->kind == RC_DIST_LOGNORMAL) {
    m = log(s->mean);
    sd = log(s->sd);
    if (!(sd > 0)) return up ? s->mean > limit : s->mean < limit;
    a = s->lo > 0 ? (log(s->lo) - m) / sd : -INFINITY;
    b = (log(s->hi) - m) / sd;
    z = limit > 0 ? (log(limit) - m) / sd : -INFINITY;
  } else {
    if (!(sd > 0)) return up ? m > limit : m < limit;
    a = (s->lo - m) / sd;
    b = (s->hi - m) / sd;
    z = (limit - m) / sd;
  }
  z = fmin(b, fmax(a, z));
  double mass = gsl_cdf_ugaussian_P(b) - gsl_cdf_ugaussian_P(a);
  if (!(mass > 0)) return 0;
  /* the upper tail with Q, the lower with P: neither loses digits */
  double p = up ? gsl_cdf_ugaussian_Q(z) - gsl_cdf_ugaussian_Q(b)
                : gsl_cdf_ugaussian_P(z) - gsl_cdf_ugaussian_P(a);
  return fmin(1, fmax(0, p / mass));
}

/* a round number a user would write as a bound: between m and limit, below the
 * limit (up) or above it, within 5 % of their distance from the limit */
static double rc_round_inside(double limit, double m, bool up) {
  double span = fabs(m - limit), mag = fabs(limit) > 0 ? fabs(limit) : span;
  if (!(span > 0) || !(mag > 0)) return limit;
  for (int digits = 1; digits <= 15; digits++) {
    double step = pow(10, floor(log10(mag)) - digits + 1);
    double c = up ? floor(limit / step) * step : ceil(limit / step) * step;
    if (up ? c >= limit : c <= limit) c += up ? -step : step;
    if ((up ? c > m : c < m) && fabs(limit - c) <= 0.05 * span) return c;
  }
  return limit;
}

/* rc_spread_reach_advice for a spread of key info written as text */
static void rc_reach_advice(const rc_spread *s, const rc_param_info *info, const char *text,
                            double limit, bool up, char *buf, size_t size) {
  buf[0] = '\0';
  if (!rc_spread_unbounded(s)) return;
  bool normal = s->kind == RC_DIST_NORMAL;
  const char *side = up ? "above" : "below", *inside = up ? "below" : "above";
  double p = rc_spread_beyond(s, limit, up);
  int n = snprintf(buf, size,
                   "; the load checks a %s at its reach, %s (one sample in 1e9 lies beyond "
                   "it): %s lies %s %.6g with probability %.2g",
                   normal ? "normal" : "lognormal",
                   normal ? "mean \xc2\xb1 6 sd" : "median/gsd^6 .. median*gsd^6", text, side,
                   limit, p);
  if (n < 0 || (size_t)n >= size) return;
  /* its centre itself beyond the limit: no reshaping keeps it inside */
  if (up ? !(s->mean < limit) : !(s->mean > limit)) {
    snprintf(buf + n, size - (size_t)n, ". Its %s is itself %s it: expected a %s %s %.6g",
             normal ? "mean" : "median", side, normal ? "mean" : "median", inside, limit);
    return;
  }
  double c = rc_round_inside(limit, s->mean, up);
  if (normal) {
    /* the other end: its reach, or a round number inside the key's range */
    double lo, hi;
    rc_spread_reach(s, &lo, &hi);
    double other = up ? s->mean - RC_SPREAD_SIGMAS * s->sd : s->mean + RC_SPREAD_SIGMAS * s->sd;
    if (up ? !rc_above_lo(info, other) : !rc_below_hi(info, other))
      other = rc_round_inside(up ? info->lo : info->hi, s->mean, !up);
    snprintf(buf + n, size - (size_t)n,
             ". To stay %s %.6g write truncnormal(%.15g, %.15g, %.15g, %.15g), a normal with "
             "sd < %.6g, or uniform(lo, hi) with %s %s %.15g",
             inside, limit, s->mean, s->sd, up ? other : c, up ? c : other,
             fabs(limit - s->mean) / RC_SPREAD_SIGMAS, up ? "hi" : "lo", up ? "<=" : ">=", c);
  } else {
    double g = pow(fmax(limit / s->mean, s->mean / limit), 1.0 / RC_SPREAD_SIGMAS);
    snprintf(buf + n, size - (size_t)n,
             ". To stay %s %.6g write a lognormal with gsd < %.6g, or truncnormal(mean, sd, "
             "lo, hi) or uniform(lo, hi) with %s %s %.15g",
             inside, limit, g, up ? "hi" : "lo", up ? "<=" : ">=", c);
  }
}

void rc_spread_reach_advice(const rc_spread *s, double limit, bool up, char *buf, size_t size) {
  rc_reach_advice(s, &rc_param_infos[s->id], s->text, limit, up, buf, size);
}

/* SPEC 3.4 at the worst corner of all geometry spreads together: the chamfers
 * at (max pitch, min clearance, min beta) within (min x_in - max x_gear), and
 * clearance < pitch/2 at (max clearance, min pitch) */
static rc_status rc_check_corner(const rc_param_set *set, const rc_spread_set *sp,
                                 rc_diag *diag) {
  double worst[RC_GEOMETRY_COUNT], other[RC_GEOMETRY_COUNT];
  const rc_spread *blame = NULL;
  char names[200] = "";
  for (int g = 0; g < RC_GEOMETRY_COUNT; g++) {
    worst[g] = other[g] = rc_param_get(&set->p, rc_geometry[g].id, 0);
    for (int j = 0; j < sp->n; j++) {
      const rc_spread *s = &sp->s[j];
      if (s->id != rc_geometry[g].id) continue;
      worst[g] = rc_geometry[g].worst_hi ? s->hi : s->lo;
      other[g] = rc_geometry[g].worst_hi ? s->lo : s->hi;
      if (!blame || s < blame) blame = s;
      snprintf(names + strlen(names), sizeof names - strlen(names), "%s%s", names[0] ? ", " : "",
               rc_param_infos[s->id].key);
    }
  }
  if (!blame) return RC_OK;
  /* clearance < pitch/2 at the largest clearance and the smallest pitch */
  if (!(other[RC_G_CLEARANCE] < other[RC_G_PITCH] / 2))
    return rc_spread_fail(
        diag, blame, RC_ERR_GEOMETRY,
        "over the spreads of %s, clearance reaches %.15g mm with pitch %.15g mm: not "
        "less than pitch/2 = %.15g mm; expected clearance < pitch/2 over the whole "
        "range of the spreads",
        names, other[RC_G_CLEARANCE], other[RC_G_PITCH], other[RC_G_PITCH] / 2);
  /* in SI, as rc_check_splines: pitch and clearance in mm, beta in deg, x in m */
  double pitch = rc_units_to_si(worst[RC_G_PITCH], rc_param_infos[RC_P_pitch].unit);
  double clr = rc_units_to_si(worst[RC_G_CLEARANCE], rc_param_infos[RC_P_clearance].unit);
  double tb = tan(rc_units_to_si(worst[RC_G_BETA], rc_param_infos[RC_P_beta].unit));
  double stroke = rc_units_to_si(worst[RC_G_X_IN], rc_param_infos[RC_P_x_in].unit) -
                  rc_units_to_si(worst[RC_G_X_GEAR], rc_param_infos[RC_P_x_gear].unit);
  double depth = (pitch / 2 - clr) / tb;
  if (depth <= stroke + RC_GEOMETRY_RTOL * fabs(stroke)) return RC_OK;
  return rc_spread_fail(
      diag, blame, RC_ERR_GEOMETRY,
      "at the worst corner of the spreads of %s (pitch %.15g mm, clearance %.15g mm, "
      "beta %.15g deg, x_in %.6g mm, x_gear %.6g mm) the chamfers are deeper than the "
      "stroke: (pitch/2 - clearance)/tan(beta) = %.6g mm > x_in - x_gear = %.6g mm; "
      "expected (pitch/2 - clearance)/tan(beta) <= x_in - x_gear over the whole range "
      "of the spreads (SPEC 3.4)",
      names, worst[RC_G_PITCH], worst[RC_G_CLEARANCE], worst[RC_G_BETA], worst[RC_G_X_IN] * 1e3,
      worst[RC_G_X_GEAR] * 1e3, depth * 1e3, stroke * 1e3);
}

/* "mean + 6 sd" or "median/gsd^6": the upper (up) or lower end of an unbounded
 * spread's reach */
static const char *rc_reach_end_name(const rc_spread *s, bool up) {
  if (s->kind == RC_DIST_NORMAL) return up ? "mean + 6 sd" : "mean - 6 sd";
  return up ? "median*gsd^6" : "median/gsd^6";
}

/* the last value between spread s's centre (valid) and its end (invalid) at
 * which the set work (with s's value at the end) is still valid, by bisection to
 * a relative 1e-12; false when the centre itself is invalid */
static bool rc_validity_limit(const rc_spread *s, rc_param_set *work, double end,
                              double *limit) {
  rc_diag vd;
  double ok = s->mean, bad = end;
  rc_spread_apply(s, &work->p, ok);
  bool valid = rc_params_validate(work, &vd) == RC_OK;
  for (int i = 0; valid && i < 200 && fabs(bad - ok) > 1e-12 * fmax(fabs(ok), fabs(bad)); i++) {
    double mid = ok + (bad - ok) / 2;
    rc_spread_apply(s, &work->p, mid);
    if (rc_params_validate(work, &vd) == RC_OK)
      ok = mid;
    else
      bad = mid;
  }
  rc_spread_apply(s, &work->p, end);
  /* the last valid value: a bound at it or inside it keeps the set valid */
  *limit = ok;
  return valid;
}

/* each spread alone at each of its ends (the others nominal) must pass
 * rc_params_validate; work is scratch for the modified set */
static rc_status rc_check_extremes(const rc_param_set *set, const rc_spread_set *sp,
                                   rc_param_set *work, rc_diag *diag) {
  static const char *const end_name[2] = {"lo", "hi"};
  rc_diag vd;
  for (int j = 0; j < sp->n; j++) {
    const rc_spread *s = &sp->s[j];
    const rc_param_info *info = &rc_param_infos[s->id];
    double ends[2];
    rc_spread_reach(s, &ends[0], &ends[1]);
    for (int e = 0; e < 2; e++) {
      *work = *set;
      /* origins point into the set's own file names: into the copy's */
      for (int i = 0; i < RC_PARAM_COUNT; i++)
        for (int k = 0; k < set->n_files; k++)
          if (set->origin.file[i] == set->files[k]) work->origin.file[i] = work->files[k];
      /* the value now comes from the spread's line (a --set or the default keeps
       * the nominal's origin: their texts would name another assignment) */
      if (s->line > 0) {
        work->origin.file[s->id] = s->file;
        work->origin.line[s->id] = s->line;
      }
      rc_spread_apply(s, &work->p, ends[e]);
      rc_status st = rc_params_validate(work, &vd);
      if (st == RC_OK) continue;
      /* a 6-sd reach is no value the user wrote: no unit hint for it */
      char *hint = rc_spread_unbounded(s) ? strstr(vd.msg, RC_UNITS_MM_HINT_START) : NULL;
      if (hint) *hint = '\0';
      char advice[1000] = "";
      double limit;
      if (rc_spread_unbounded(s) && rc_validity_limit(s, work, ends[e], &limit))
        rc_spread_reach_advice(s, limit, e == 1, advice, sizeof advice);
      /* whole, then shortened in its paths (rc_diag_fail): the advice is its end */
      char where[900];
      if (rc_spread_unbounded(s))
        return rc_diag_fail(diag, st,
                            "%s: spread.%s: at its %s end, %s (%s = %.15g%s%s, the rest nominal), "
                            "the parameter set is invalid: %s%s",
                            rc_where(s->file, s->line, s->path, s->text, where, sizeof where),
                            s->path, end_name[e], rc_reach_end_name(s, e == 1), s->path, ends[e],
                            RC_SP_(info), vd.msg, advice);
      return rc_spread_fail(diag, s, st,
                            "at its %s end (%s = %.15g%s%s, the rest nominal) the parameter set "
                            "is invalid: %s",
                            end_name[e], s->path, ends[e], RC_SP_(info), vd.msg);
    }
  }
  return RC_OK;
}

rc_status rc_spread_load(const char *path, const char *const *overrides, int n_overrides,
                         const rc_param_set *set, rc_spread_set *out, rc_diag *diag) {
  rc_section *sec = calloc(1, sizeof *sec);
  rc_param_set *work = malloc(sizeof *work);
  rc_status st = RC_OK;
  memset(out, 0, sizeof *out);
  diag->msg[0] = '\0';
  if (!sec || !work) {
    st = RC_ERR_NOMEM;
    snprintf(diag->msg, sizeof diag->msg, "%s: out of memory reading the spread section", path);
    goto cleanup;
  }
  st = rc_yaml_read_spread(path, sec, diag);
  for (int i = 0; st == RC_OK && i < n_overrides; i++)
    if (rc_yaml_is_spread_override(overrides[i])) st = rc_take_override(sec, overrides[i], diag);
  if (st == RC_OK) st = rc_collect(sec, set, out, diag);
  if (st == RC_OK) st = rc_check_corner(set, out, diag);
  if (st == RC_OK) st = rc_check_extremes(set, out, work, diag);
  if (st == RC_OK) diag->msg[0] = '\0';
cleanup:
  if (st != RC_OK) out->n = 0;
  free(sec);
  free(work);
  return st;
}

/* ---- sampling ---- */

/* the standard normal truncated to [a, b] at quantile u: the lower half of the
 * normal with P, the upper half with its complement Q (P(x) = 1 - Q(x) is only
 * ever formed implicitly), so both tails keep their digits */
static double rc_trunc_std_quantile(double a, double b, double u) {
  double pa = gsl_cdf_ugaussian_P(a), pb = gsl_cdf_ugaussian_P(b);
  double p = pa + u * (pb - pa);
  if (p <= 0.5) {
    if (pb > pa) return gsl_cdf_ugaussian_Pinv(p);
  } else {
    double qa = gsl_cdf_ugaussian_Q(a), qb = gsl_cdf_ugaussian_Q(b);
    if (qa > qb) return gsl_cdf_ugaussian_Qinv(qb + (1 - u) * (qa - qb));
  }
  /* no mass left in doubles: both bounds far out in one tail */
  return a + u * (b - a);
}

double rc_spread_quantile(const rc_spread *s, double u) {
  const rc_param_info *info = &rc_param_infos[s->id];
  double x = s->lo;
  switch (s->kind) {
    case RC_DIST_UNIFORM:
      x = s->lo + u * (s->hi - s->lo);
      break;
    case RC_DIST_NORMAL:
    case RC_DIST_TRUNCNORMAL:
      if (s->sd > 0)
        x = s->mean +
            s->sd * rc_trunc_std_quantile((s->lo - s->mean) / s->sd, (s->hi - s->mean) / s->sd, u);
      else
        x = s->mean;
      break;
    case RC_DIST_LOGNORMAL: {
      double m = log(s->mean), g = log(s->sd);
      if (g > 0) {
        double a = s->lo > 0 ? (log(s->lo) - m) / g : -INFINITY;
        x = exp(m + g * rc_trunc_std_quantile(a, (log(s->hi) - m) / g, u));
      } else {
        x = s->mean;
      }
      break;
    }
  }
  /* inside [lo, hi] and the key's range (NaN to the lower end), off an open end */
  double lo = fmax(s->lo, info->lo), hi = fmin(s->hi, info->hi);
  if (!(x >= lo)) x = lo;
  if (!(x <= hi)) x = hi;
  if (!rc_above_lo(info, x) && x < hi) x = nextafter(x, hi);
  if (!rc_below_hi(info, x) && x > lo) x = nextafter(x, lo);
  return x;
}

void rc_spread_apply(const rc_spread *s, rc_params *p, double value) {
  /* a constant signal holds its value in v[0]: element 0, as for reals */
  rc_param_set_value(p, s->id, s->element, value);
}

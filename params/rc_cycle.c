/* rc_cycle.c - the cycle: section (SPEC 10): read through the base chain with
 * rc_yaml_read_section, every key checked against rc_cycle_table.h; the speed
 * trace; the events of a cycle.
 *
 * Choices where SPEC 10 leaves room:
 * - the trace's km/h are divided by 3.6; the cycle's distance is the trapezoidal
 *   integral of v over t;
 * - T_oil is counted from the first row's time (t - t_first + r period);
 * - beyond the SPEC, cycle.w_oc_ratio_up (absent: w_oc_ratio) sets w_oc of the
 *   upshift events (target above the current gear) only;
 * - a per_gear key must be numeric and neither a key the cycle sets nor spread
 *   (a spread around a per_gear value would be ambiguous);
 * - each target gear's model with its per_gear values passes every check the same
 *   keys get at top level: rc_check_cycle_models (params/rc_check.h) runs them
 *   after rc_cycle_check. */
#include "params/rc_cycle.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "params/rc_params_internal.h"
#include "params/rc_path.h"
#include "params/rc_units.h"
#include "params/rc_yaml_internal.h"

/* the key types of the table */
typedef enum rc_cycle_type { RC_CT_PATH, RC_CT_REAL, RC_CT_INT } rc_cycle_type;

/* one row of the table, for the reader and the reference */
typedef struct rc_cycle_option {
  const char *key;
  rc_cycle_type type;
  size_t offset;
  const char *unit;
  double lo, hi;
  unsigned flags;
  const char *doc_default, *help;
} rc_cycle_option;

static const rc_cycle_option rc_cycle_options[RC_CK_COUNT] = {
#define RC_CYCLE_OPTION_(id, key, field, type, unit, def, lo, hi, flags, doc_default, help) \
  [RC_CK_##id] = {key, RC_CT_##type, offsetof(rc_cycle_spec, field), unit, lo, hi, flags,    \
                  doc_default, help},
    RC_CYCLE_TABLE(RC_CYCLE_OPTION_)
#undef RC_CYCLE_OPTION_
};

/* the defaults of the table */
#define RC_CYCLE_SET_PATH(f, def) snprintf(f, sizeof f, "%s", def)
#define RC_CYCLE_SET_REAL(f, def) f = def
#define RC_CYCLE_SET_INT(f, def) f = def

static void rc_cycle_defaults(rc_cycle_spec *s) {
  memset(s, 0, sizeof *s);
#define RC_CYCLE_DEFAULT_(id, key, field, type, unit, def, lo, hi, flags, doc_default, help) \
  RC_CYCLE_SET_##type(s->field, def);
  RC_CYCLE_TABLE(RC_CYCLE_DEFAULT_)
#undef RC_CYCLE_DEFAULT_
  s->has_oil = true;
}

/* rc_fail for the section: "<where>: cycle.<key>: <what>" */
#define rc_cycle_fail(d, where, key, st, ...) rc_fail((d), (st), (where), "cycle.", (key), __VA_ARGS__)

/* the keys the cycle sets in every event's scenario */
static const rc_param_id rc_cycle_set_keys[] = {RC_P_current_gear, RC_P_target_gear, RC_P_w_cc,
                                                RC_P_w_oc,         RC_P_t_cmd,       RC_P_command,
                                                RC_P_T_oil};
#define RC_CYCLE_SET_COUNT ((int)(sizeof rc_cycle_set_keys / sizeof rc_cycle_set_keys[0]))

/* id is set by the cycle (T_oil only with a warm-up) */
static bool rc_cycle_sets(const rc_cycle_spec *spec, rc_param_id id) {
  for (int i = 0; i < RC_CYCLE_SET_COUNT; i++)
    if (rc_cycle_set_keys[i] == id) return id != RC_P_T_oil || spec->has_oil;
  return false;
}

/* ---- reading the section ---- */

/* the value of one table key */
static rc_status rc_cycle_read_key(rc_cycle_spec *s, int k, const char *text, const char *file,
                                   const char *where, rc_diag *d) {
  const rc_cycle_option *o = &rc_cycle_options[k];
  char *f = (char *)s + o->offset, err[900];
  if (o->type == RC_CT_PATH) {
    if (!text[0] || !strcmp(text, "{}"))
      return rc_cycle_fail(d, where, o->key, RC_ERR_VALUE,
                           "no file name; expected the speed trace CSV (t_s, v_kmh)");
    if (!rc_path_relative(file, text, f, sizeof s->speed))
      return rc_cycle_fail(d, where, o->key, RC_ERR_VALUE,
                           "the path of the speed trace is too long; expected at most %zu bytes",
                           sizeof s->speed - 1);
    /* a trace that cannot be opened is named here, where the key is */
    FILE *tf = fopen(f, "r");
    if (!tf)
      return rc_cycle_fail(d, where, o->key, RC_ERR_VALUE,
                           "cannot read the speed trace %s: %s; expected a CSV file (t_s, v_kmh), "
                           "its path relative to the cycle file",
                           f, strerror(errno));
    fclose(tf);
    return RC_OK;
  }
  double v = 0;
  if (o->type == RC_CT_INT) {
    if (!rc_units_number(text, &v) || v != floor(v))
      return rc_cycle_fail(d, where, o->key, RC_ERR_VALUE,
                           "\"%s\" is not a whole number; expected a whole number from %.0f to "
                           "%.0f",
                           text, o->lo, o->hi);
  } else {
    rc_status st = rc_units_parse(text, o->unit, &v, err, sizeof err);
    if (st != RC_OK) return rc_cycle_fail(d, where, o->key, st, "%s", err);
  }
  bool lo_ok = (o->flags & RC_LO_OPEN) ? v > o->lo : v >= o->lo;
  bool hi_ok = (o->flags & RC_HI_OPEN) ? v < o->hi : v <= o->hi;
  if (!lo_ok || !hi_ok)
    return rc_cycle_fail(d, where, o->key, RC_ERR_RANGE,
                         "%.15g%s%s is outside its range; expected %s%.15g .. %.15g%s%s", v,
                         rc_unit_space(o->unit), rc_unit_text(o->unit),
                         (o->flags & RC_LO_OPEN) ? "> " : "", o->lo, o->hi,
                         rc_unit_space(o->unit), rc_unit_text(o->unit));
  if (o->type == RC_CT_INT)
    *(int *)f = (int)v;
  else
    *(double *)f = v;
  return RC_OK;
}

/* the parameter (and map element) of a per_gear path, or -1 */
static int rc_cycle_param(const char *path, int *element) {
  int id = rc_param_find(path);
  *element = 0;
  if (id >= 0) return RC_TYPE_OF(id)->get && !RC_TYPE_OF(id)->elements ? id : -2;
  const char *dot = strrchr(path, '.');
  if (!dot) return -1;
  char parent[128];
  snprintf(parent, sizeof parent, "%.*s", (int)(dot - path), path);
  id = rc_param_find(parent);
  if (id < 0 || !RC_TYPE_OF(id)->elements) return -1;
  int e = rc_enum_lookup(RC_TYPE_OF(id)->elements, dot + 1);
  if (e < RC_TYPE_OF(id)->first) return -1;
  *element = e;
  return id;
}

/* one per_gear.G.KEY entry */
static rc_status rc_cycle_read_gear(rc_cycle_spec *s, const char *key, const char *text,
                                    const char *where, rc_diag *d) {
  const char *rest = key + strlen("per_gear.");
  const char *dot = strchr(rest, '.');
  char gear[8] = "", err[900];
  if (dot && dot - rest < (long)sizeof gear) snprintf(gear, sizeof gear, "%.*s", (int)(dot - rest), rest);
  int g = rc_enum_lookup(rc_gear_names, gear);
  if (!dot || g < RC_GEAR_1 || g > RC_GEAR_7)
    return rc_cycle_fail(d, where, key, RC_ERR_KEY,
                         "not a target gear; expected per_gear: {G: {key.path: value}} with G "
                         "from 1 to 7");
  int element = 0, id = rc_cycle_param(dot + 1, &element);
  if (id < 0)
    return rc_cycle_fail(d, where, key, RC_ERR_KEY,
                         "%s is %s; expected a numeric parameter path like synchronizer.R_c or "
                         "gearbox.J_red.even (see railcal params keys)",
                         dot + 1, id == -2 ? "not numeric (or a whole map)" : "not a parameter");
  const rc_param_info *info = &rc_param_infos[id];
  for (int i = 0; i < RC_CYCLE_SET_COUNT; i++)
    if ((int)rc_cycle_set_keys[i] == id)
      return rc_cycle_fail(d, where, key, RC_ERR_KEY,
                           "%s is set by the cycle for every event; expected another key",
                           info->path);
  if (s->n_per_gear == RC_CYCLE_PER_GEAR_MAX)
    return rc_cycle_fail(d, where, key, RC_ERR_VALUE, "more than %d per_gear entries",
                         RC_CYCLE_PER_GEAR_MAX);
  rc_cycle_override *o = &s->per_gear[s->n_per_gear];
  double v = 0;
  rc_status st = rc_units_parse(text, info->unit, &v, err, sizeof err);
  if (st != RC_OK) return rc_cycle_fail(d, where, key, st, "%s", err);
  bool lo_ok = (info->flags & RC_LO_OPEN) ? v > info->lo : v >= info->lo;
  bool hi_ok = (info->flags & RC_HI_OPEN) ? v < info->hi : v <= info->hi;
  if (!lo_ok || !hi_ok)
    return rc_cycle_fail(d, where, key, RC_ERR_RANGE,
                         "%.15g%s%s is outside the range of %s; expected %.15g .. %.15g%s%s", v,
                         rc_unit_space(info->unit), rc_unit_text(info->unit), info->path,
                         info->lo, info->hi, rc_unit_space(info->unit), rc_unit_text(info->unit));
  *o = (rc_cycle_override){.gear = (rc_gear)g, .id = (rc_param_id)id, .element = element,
                           .value = v};
  snprintf(o->path, sizeof o->path, "%s", dot + 1);
  snprintf(o->where, sizeof o->where, "%s", where);
  s->n_per_gear++;
  return RC_OK;
}

/* the "expected one of" list of the section's keys */
static void rc_cycle_key_list(char *buf, size_t size) {
  size_t n = 0;
  for (int k = 0; k < RC_CK_COUNT && n < size; k++) {
    int w = snprintf(buf + n, size - n, "%s, ", rc_cycle_options[k].key);
    if (w > 0) n += (size_t)w;
  }
  if (n < size) snprintf(buf + n, size - n, "oil (none) or per_gear.G.KEY");
}

/* one entry of the section into s */
static rc_status rc_cycle_entry(rc_cycle_spec *s, const rc_section *sec,
                                const rc_section_entry *e, rc_diag *d) {
  char where[600], list[600];
  snprintf(where, sizeof where, "%s:%d", sec->files[e->file], e->line);
  for (int k = 0; k < RC_CK_COUNT; k++) {
    if (strcmp(e->key, rc_cycle_options[k].key)) continue;
    rc_status st = rc_cycle_read_key(s, k, e->text, sec->files[e->file], where, d);
    if (st == RC_OK) snprintf(s->where[k], sizeof s->where[k], "%s", where);
    return st;
  }
  if (!strcmp(e->key, "oil")) {
    if (strcmp(e->text, "none"))
      return rc_cycle_fail(d, where, e->key, RC_ERR_VALUE,
                           "\"%s\" is not a warm-up; expected none or {T_start: .., T_end: .., "
                           "tau: ..}",
                           e->text);
    snprintf(s->oil_where, sizeof s->oil_where, "%s", where);
    return RC_OK;
  }
  if (!strcmp(e->key, "per_gear") && !strcmp(e->text, "{}")) return RC_OK;
  if (!strncmp(e->key, "per_gear.", 9)) return rc_cycle_read_gear(s, e->key, e->text, where, d);
  rc_cycle_key_list(list, sizeof list);
  return rc_cycle_fail(d, where, e->key, RC_ERR_KEY, "unknown key; expected one of %s", list);
}

rc_status rc_cycle_has(const char *path, bool *has, rc_diag *diag) {
  rc_section *sec = calloc(1, sizeof *sec);
  *has = false;
  if (!sec) return rc_diag_fail(diag, RC_ERR_NOMEM, "%s: out of memory", path);
  rc_status st = rc_yaml_read_section(path, "cycle", sec, diag);
  *has = st == RC_OK && sec->n > 0;
  free(sec);
  return st;
}

/* the outermost file (smallest index) of the unshadowed entries starting with prefix */
static int rc_cycle_outermost(const rc_section *sec, const char *prefix, bool exact) {
  int best = -1;
  size_t n = strlen(prefix);
  for (int i = 0; i < sec->n; i++) {
    const rc_section_entry *e = &sec->e[i];
    if (e->shadowed || strncmp(e->key, prefix, n) || (exact && e->key[n])) continue;
    if (best < 0 || e->file < best) best = e->file;
  }
  return best;
}

rc_status rc_cycle_read(const char *path, rc_cycle_spec *out, rc_diag *diag) {
  rc_section *sec = calloc(1, sizeof *sec);
  rc_cycle_spec *scratch = malloc(sizeof *scratch);
  rc_status st = sec && scratch ? RC_OK : RC_ERR_NOMEM;
  rc_cycle_defaults(out);
  diag->msg[0] = '\0';
  if (st != RC_OK) snprintf(diag->msg, sizeof diag->msg, "%s: out of memory", path);
  if (st == RC_OK) st = rc_yaml_read_section(path, "cycle", sec, diag);
  if (st == RC_OK && sec->n == 0)
    st = rc_fail(diag, RC_ERR_MISSING, path, NULL, "cycle",
                 "no cycle: section; expected cycle: {speed: trace.csv, ...} (SPEC 10)");
  if (st == RC_OK) {
    snprintf(out->section_where, sizeof out->section_where, "%s:%d", sec->files[sec->e[0].file],
             sec->e[0].line);
    rc_cycle_defaults(scratch);
  }
  /* every entry is checked; a shadowed one (replaced by an outer file) into scratch */
  for (int i = 0; st == RC_OK && i < sec->n; i++)
    st = rc_cycle_entry(sec->e[i].shadowed ? scratch : out, sec, &sec->e[i], diag);
  if (st == RC_OK) {
    /* oil: none against oil.*: the outermost file that says either wins */
    int none = rc_cycle_outermost(sec, "oil", true), vals = rc_cycle_outermost(sec, "oil.", false);
    out->has_oil = none < 0 || (vals >= 0 && vals < none);
    if (none >= 0 && none == vals)
      st = rc_cycle_fail(diag, out->oil_where, "oil", RC_ERR_VALUE,
                         "both none and oil.* values in one file; expected one of them");
  }
  if (st == RC_OK && !out->speed[0])
    st = rc_fail(diag, RC_ERR_MISSING, out->section_where, "cycle.", "speed",
                 "missing required key; expected speed: trace.csv (t_s, v_kmh), relative to "
                 "the cycle file");
  if (st == RC_OK && !(out->n_down < out->n_up))
    st = rc_cycle_fail(diag, out->where[RC_CK_N_DOWN][0] ? out->where[RC_CK_N_DOWN] : path,
                       "shift.n_down", RC_ERR_RANGE,
                       "%.6g rpm is not below shift.n_up = %.6g rpm; expected n_down < n_up",
                       out->n_down / RC_CYCLE_RPM, out->n_up / RC_CYCLE_RPM);
  free(sec);
  free(scratch);
  return st;
}

/* ---- against the parameters ---- */

rc_status rc_cycle_check(const rc_cycle_spec *spec, const rc_spread_set *spread,
                         rc_diag *diag) {
  char names[700] = "", where[600] = "";
  size_t n = 0;
  for (int j = 0; j < spread->n; j++) {
    const rc_spread *s = &spread->s[j];
    if (!rc_cycle_sets(spec, s->id)) continue;
    if (!where[0]) snprintf(where, sizeof where, "%s:%d", s->file, s->line);
    int w = snprintf(names + n, sizeof names - n, "%s%s", n ? ", " : "", s->path);
    if (w > 0 && (size_t)w < sizeof names - n) n += (size_t)w;
  }
  if (names[0])
    return rc_fail(diag, RC_ERR_KEY, where, "spread ", names,
                   "the cycle sets %s for every event; expected no spread on the gears, "
                   "w_cc, w_oc, t_cmd%s",
                   strchr(names, ',') ? "these keys" : "this key",
                   spec->has_oil ? " or T_oil (with oil: none T_oil may be spread)" : "");
  for (int k = 0; k < spec->n_per_gear; k++) {
    const rc_cycle_override *o = &spec->per_gear[k];
    char label[160];
    snprintf(label, sizeof label, "%s.%s", rc_gear_names[o->gear], o->path);
    for (int j = 0; j < spread->n; j++)
      if ((int)spread->s[j].id == (int)o->id && spread->s[j].element == o->element)
        return rc_fail(diag, RC_ERR_KEY, o->where, "cycle.per_gear.", label,
                             "is also spread (%s:%d); expected a per_gear key or a spread, not "
                             "both",
                             spread->s[j].file, spread->s[j].line);
  }
  return RC_OK;
}

/* ---- the speed trace ---- */

void rc_cycle_trace_free(rc_cycle_trace *t) {
  free(t->t);
  free(t->v);
  t->t = t->v = NULL;
  t->n = 0;
}

/* the column of name in a header line, or -1 */
static int rc_csv_column(const char *line, const char *name) {
  size_t len = strlen(name);
  int k = 0;
  for (const char *p = line;; k++) {
    while (*p == ' ') p++;
    size_t n = strcspn(p, ",\r\n");
    size_t m = n;
    while (m > 0 && p[m - 1] == ' ') m--;
    if (m == len && !strncmp(p, name, len)) return k;
    if (p[n] != ',') return -1;
    p += n + 1;
  }
}

/* field k of a CSV line as a number; false when missing or not a number */
static bool rc_csv_number(const char *line, int k, double *out) {
  const char *p = line;
  for (int i = 0; i < k; i++) {
    p = strchr(p, ',');
    if (!p) return false;
    p++;
  }
  char buf[128];
  size_t n = strcspn(p, ",\r\n");
  if (n >= sizeof buf) return false;
  memcpy(buf, p, n);
  buf[n] = '\0';
  char *s = buf, *e = buf + n;
  while (*s == ' ') s++;
  while (e > s && e[-1] == ' ') *--e = '\0';
  return rc_units_number(s, out);
}

/* one data row into the trace; errors name file:line */
static rc_status rc_trace_row(rc_cycle_trace *tr, const char *line, int lineno, int ct, int cv,
                              int *cap, rc_diag *d) {
  char where[1100];
  snprintf(where, sizeof where, "%s:%d", tr->path, lineno);
  double t = 0, v = 0;
  if (!rc_csv_number(line, ct, &t) || !rc_csv_number(line, cv, &v))
    return rc_fail(d, RC_ERR_VALUE, where, NULL, NULL,
                   "not a row of two numbers; expected t_s,v_kmh values like 12,35.6");
  if (tr->n > 0 && !(t > tr->t[tr->n - 1]))
    return rc_fail(d, RC_ERR_VALUE, where, NULL, "t_s",
                   "%.15g s is not after the previous row's %.15g s; expected strictly "
                   "increasing times",
                   t, tr->t[tr->n - 1]);
  if (!(v >= 0))
    return rc_fail(d, RC_ERR_RANGE, where, NULL, "v_kmh",
                   "%.15g km/h is negative; expected a vehicle speed >= 0", v);
  if (tr->n == RC_CYCLE_ROWS_MAX)
    return rc_fail(d, RC_ERR_VALUE, where, NULL, NULL, "more than %d rows; expected at most %d",
                   RC_CYCLE_ROWS_MAX, RC_CYCLE_ROWS_MAX);
  if (tr->n == *cap) {
    int nc = *cap ? 2 * *cap : 4096;
    double *nt = realloc(tr->t, (size_t)nc * sizeof *nt);
    if (nt) tr->t = nt;
    double *nv = nt ? realloc(tr->v, (size_t)nc * sizeof *nv) : NULL;
    if (!nv) return rc_fail(d, RC_ERR_NOMEM, where, NULL, NULL, "out of memory");
    tr->v = nv;
    *cap = nc;
  }
  tr->t[tr->n] = t;
  tr->v[tr->n] = v / 3.6;
  tr->n++;
  return RC_OK;
}

rc_status rc_cycle_trace_read(const char *path, rc_cycle_trace *tr, rc_diag *diag) {
  memset(tr, 0, sizeof *tr);
  snprintf(tr->path, sizeof tr->path, "%s", path);
  FILE *f = fopen(path, "r");
  if (!f)
    return rc_fail(diag, RC_ERR_IO, path, NULL, NULL, "cannot read the speed trace: %s",
                   strerror(errno));
  char line[4096], where[1100];
  int lineno = 0, ct = -1, cv = -1, cap = 0;
  bool header = false;
  rc_status st = RC_OK;
  while (st == RC_OK && fgets(line, sizeof line, f)) {
    lineno++;
    size_t n = strspn(line, " \t");
    if (line[n] == '#' || line[n] == '\n' || line[n] == '\r' || line[n] == '\0') continue;
    if (header) {
      st = rc_trace_row(tr, line, lineno, ct, cv, &cap, diag);
      continue;
    }
    header = true;
    ct = rc_csv_column(line, "t_s");
    cv = rc_csv_column(line, "v_kmh");
    snprintf(where, sizeof where, "%s:%d", path, lineno);
    if (ct < 0 || cv < 0)
      st = rc_fail(diag, RC_ERR_VALUE, where, NULL, NULL,
                   "the header has no column %s; expected a header line naming t_s (time in s) "
                   "and v_kmh (speed in km/h)",
                   ct < 0 ? "t_s" : "v_kmh");
  }
  if (st == RC_OK && ferror(f))
    st = rc_fail(diag, RC_ERR_IO, path, NULL, NULL, "cannot read the speed trace");
  fclose(f);
  if (st == RC_OK && tr->n < 2)
    st = rc_fail(diag, RC_ERR_VALUE, path, NULL, NULL,
                 "%d data rows; expected a header t_s,v_kmh and at least 2 rows", tr->n);
  if (st != RC_OK) rc_cycle_trace_free(tr);
  return st;
}

/* ---- events ---- */

void rc_cycle_events_free(rc_cycle_events *ev) {
  free(ev->e);
  ev->e = NULL;
  ev->n = 0;
}

/* the acceleration at row k: central difference, one-sided at the ends */
static double rc_trace_accel(const rc_cycle_trace *tr, int k) {
  int a = k > 0 ? k - 1 : 0, b = k + 1 < tr->n ? k + 1 : tr->n - 1;
  return (tr->v[b] - tr->v[a]) / (tr->t[b] - tr->t[a]);
}

/* the events of cycle r into out (growing it) */
static rc_status rc_cycle_one(const rc_cycle_spec *s, const rc_params *p,
                              const rc_cycle_trace *tr, int r, double period, rc_cycle_events *out,
                              int *cap, rc_diag *d) {
  int g = 1, prev_g = 1, prev_p = 2;
  bool up = true;
  for (int k = 0; k < tr->n; k++) {
    const double v = tr->v[k], scale = v / s->r_dyn * s->i_final;
    if (v < s->v_min)
      g = 1;
    else if (scale * p->ratio[g] > s->n_up && g < 7)
      g++;
    else if (scale * p->ratio[g] < s->n_down && g > 1)
      g--;
    double a = rc_trace_accel(tr, k);
    if (a > s->a_pre)
      up = true;
    else if (a < -s->a_pre)
      up = false;
    int pre = g == 1 ? 2 : g == 7 ? 6 : up ? g + 1 : g - 1;
    bool event = (pre != prev_p || g != prev_g) && v >= s->v_min;
    prev_p = pre;
    prev_g = g;
    if (!event) continue;
    if (out->n == *cap) {
      int nc = *cap ? 2 * *cap : 256;
      rc_cycle_event *ne = realloc(out->e, (size_t)nc * sizeof *ne);
      if (!ne) return rc_diag_fail(d, RC_ERR_NOMEM, "out of memory for the cycle's events");
      out->e = ne;
      *cap = nc;
    }
    rc_cycle_event *e = &out->e[out->n++];
    const double t = tr->t[k] + r * period, w_cc = scale * p->ratio[g];
    /* the open shaft: w_oc_ratio (SPEC 10), or w_oc_ratio_up for an upshift */
    const bool upshift = pre > g;
    const double ratio = upshift && !isnan(s->w_oc_ratio_up) ? s->w_oc_ratio_up : s->w_oc_ratio;
    *e = (rc_cycle_event){.t = t, .row = k, .rep = r, .gear = (rc_gear)g, .target = (rc_gear)pre,
                          .w_cc = w_cc, .w_oc = ratio * w_cc, .v = v, .T_oil = NAN,
                          .w_oc_ratio = ratio, .ratio_step = p->ratio[pre] / p->ratio[g]};
    /* sleeve w_cc / i_current against gear w_oc / i_target (SPEC 1): an upshift's
     * gear must turn faster than the sleeve (the cone slows it), a downshift's slower */
    const double w_sl = w_cc / p->ratio[g], w_tg = e->w_oc / p->ratio[pre];
    e->reversed = upshift ? w_tg < w_sl : w_tg > w_sl;
    if (s->has_oil)
      e->T_oil = s->T_end - (s->T_end - s->T_start) * exp(-(t - tr->t[0]) / s->tau);
  }
  return RC_OK;
}

rc_status rc_cycle_events_make(const rc_cycle_spec *spec, const rc_params *p,
                               const rc_cycle_trace *tr, rc_cycle_events *out, rc_diag *diag) {
  memset(out, 0, sizeof *out);
  int cap = 0;
  out->period = tr->t[tr->n - 1] - tr->t[0] + (tr->t[1] - tr->t[0]);
  double m = 0;
  for (int k = 0; k + 1 < tr->n; k++) m += 0.5 * (tr->v[k] + tr->v[k + 1]) * (tr->t[k + 1] - tr->t[k]);
  out->cycle_km = m / 1000.0;
  out->km = out->cycle_km * spec->repeat;
  rc_status st = RC_OK;
  for (int r = 0; st == RC_OK && r < spec->repeat; r++)
    st = rc_cycle_one(spec, p, tr, r, out->period, out, &cap, diag);
  if (st != RC_OK) rc_cycle_events_free(out);
  return st;
}

void rc_cycle_apply(const rc_cycle_spec *spec, const rc_cycle_event *ev, rc_params *p) {
  for (int k = 0; k < spec->n_per_gear; k++)
    if (spec->per_gear[k].gear == ev->target)
      rc_param_set_value(p, spec->per_gear[k].id, spec->per_gear[k].element,
                         spec->per_gear[k].value);
  p->current_gear = ev->gear;
  p->target_gear = ev->target;
  p->w_cc = (rc_signal){.n = 1, .v = {ev->w_cc}};
  p->w_oc = (rc_signal){.n = 1, .v = {ev->w_oc}};
  if (spec->has_oil) p->T_oil = (rc_opt_real){.has = true, .v = ev->T_oil};
  p->t_cmd = 0.0;
  p->command = RC_CMD_ENGAGE;
}

void rc_cycle_print_set(FILE *out, const char *path, rc_param_id id, double value) {
  const char *u = rc_param_infos[id].unit;
  char text[RC_EXACT_TEXT_MAX];
  rc_units_exact(text, sizeof text, value);
  if (strcmp(u, "-") == 0 || strcmp(u, "steps") == 0)
    fprintf(out, " --set %s=%s", path, text);
  else
    fprintf(out, " --set '%s=%s %s'", path, text, u);
}

void rc_cycle_print_sets(FILE *out, const rc_cycle_spec *spec, const rc_cycle_event *ev) {
  for (int k = 0; k < spec->n_per_gear; k++) {
    const rc_cycle_override *o = &spec->per_gear[k];
    if (o->gear == ev->target) rc_cycle_print_set(out, o->path, o->id, o->value);
  }
  fprintf(out, " --set scenario.current_gear=%s --set scenario.target_gear=%s",
          rc_gear_names[ev->gear], rc_gear_names[ev->target]);
  rc_cycle_print_set(out, "scenario.w_cc", RC_P_w_cc, ev->w_cc);
  rc_cycle_print_set(out, "scenario.w_oc", RC_P_w_oc, ev->w_oc);
  if (spec->has_oil) rc_cycle_print_set(out, "scenario.T_oil", RC_P_T_oil, ev->T_oil);
  fprintf(out, " --set scenario.t_cmd=0 --set scenario.command=engage");
}

void rc_cycle_write_reference(FILE *out) {
  fprintf(out, "| key | unit | default | meaning |\n|---|---|---|---|\n");
  for (int k = 0; k < RC_CK_COUNT; k++) {
    const rc_cycle_option *o = &rc_cycle_options[k];
    fprintf(out, "| `cycle.%s` | %s | %s | %s |\n", o->key, o->unit, o->doc_default, o->help);
  }
#define RC_CYCLE_GROUP_ROW_(key, unit, doc_default, help) \
  fprintf(out, "| `cycle.%s` | %s | %s | %s |\n", key, unit, doc_default, help);
  RC_CYCLE_GROUP_TABLE(RC_CYCLE_GROUP_ROW_)
#undef RC_CYCLE_GROUP_ROW_
}

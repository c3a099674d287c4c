/* rc_tune_spec.c - the tune: section (SPEC 5, 8): read through the base chain
 * with rc_yaml_read_section, every key checked (options: rc_tune_options.c,
 * tunables, points, constraints: rc_tune_tunables.c, rc_tune_points.c,
 * rc_tune_constraints.c), then resolved against a loaded parameter set.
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

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/rc_limits.h"
#include "params/rc_params_internal.h"
#include "params/rc_tune_spec_internal.h"
#include "params/rc_units.h"
#include "params/rc_yaml_internal.h"

/* the default validation set size (at least the sample set's) */
#define RC_TUNE_VAL_DEFAULT 2000

const char *const rc_tune_stat_names[] = {"mean", "p95", "cvar95", NULL};

const char *const rc_tune_metric_names[RC_TUNE_M_COUNT + 1] = {
#define RC_TUNE_METRIC_NAME_(field, unit, text) #field,
    RC_RESULT_METRICS(RC_TUNE_METRIC_NAME_)
#undef RC_TUNE_METRIC_NAME_
    "blockout_rate", "failure_rate", "cycle_failure_rate", NULL};

const char *const rc_tune_metric_units[RC_TUNE_M_COUNT] = {
#define RC_TUNE_METRIC_UNIT_(field, unit, text) unit,
    RC_RESULT_METRICS(RC_TUNE_METRIC_UNIT_)
#undef RC_TUNE_METRIC_UNIT_
    "-", "-", "-"};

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


/* ---- `none` for a list-like key ---- */

/* the keys that hold a list of entries below them: constraints, constraints.METRIC,
 * points, points.NAME, tunables (tunables.KEY merges attribute by attribute) */
static bool rc_list_key(const char *key) {
  if (!strcmp(key, "constraints") || !strcmp(key, "points") || !strcmp(key, "tunables") ||
      !strcmp(key, "validation.rare"))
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
    if (e->shadowed || !rc_tune_is_none(e->text) || !rc_list_key(e->key)) continue;
    size_t kl = strlen(e->key);
    for (int j = 0; j < sec->n; j++) {
      const rc_section_entry *x = &sec->e[j];
      if (x->shadowed || strncmp(x->key, e->key, kl) != 0 || x->key[kl] != '.') continue;
      if (x->file > e->file) {
        removed[j] = true;
      } else if (x->file == e->file) {
        char where[600];
        rc_tune_entry_where(sec, x, where, sizeof where);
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

/* validation.rare given at where: the estimate after the tune is on */
static void rc_tune_take_rare(rc_tune_spec *s, const char *where) {
  if (!s->rare) snprintf(s->rare_where, sizeof s->rare_where, "%s", where);
  s->rare = true;
}

/* the scratch of one read: the section, the tunables' entries of the effective
 * entries and of the ones an outer file replaced (those read into scratch, to
 * be checked only), and the entries a `none` removed */
typedef struct rc_tune_read {
  rc_section sec;
  rc_tunable_entries list[RC_TUNE_MAX], scratch_list[RC_TUNE_MAX];
  int n_list, n_scratch;
  rc_tune_spec scratch;
  bool removed[RC_SECTION_MAX + 1];
} rc_tune_read;

/* one entry of the section, by its key; shadow_pass: an entry that no longer
 * counts (an outer file replaced it, or a `none` removed it), checked only */
static rc_status rc_take_entry(rc_tune_read *r, const rc_section_entry *e, bool shadow_pass,
                               rc_tune_spec *out, rc_diag *diag) {
  char where[600];
  rc_tune_spec *dst = shadow_pass ? &r->scratch : out;
  rc_tunable_entries *dlist = shadow_pass ? r->scratch_list : r->list;
  int *dn = shadow_pass ? &r->n_scratch : &r->n_list;
  if (shadow_pass && *dn == RC_TUNE_MAX) *dn = 0;
  rc_tune_entry_where(&r->sec, e, where, sizeof where);
  int k = rc_tune_option_find(e->key);
  if (k >= 0 && !strncmp(e->key, "validation.rare.", 16)) rc_tune_take_rare(dst, where);
  if (k >= 0) return rc_tune_read_option(dst, k, e->text, where, diag);
  if (!strcmp(e->key, "validation.rare")) {
    if (rc_tune_is_none(e->text)) return RC_OK; /* the base files' keys below it: removed */
    if (strcmp(e->text, "{}") != 0)
      return rc_tune_fail(diag, where, e->key, RC_ERR_VALUE,
                          "\"%s\" is not a mapping; expected validation: {rare: {n_level: N, "
                          "p0: P, seed: S, failures: LIST}} ({} for the defaults) or none",
                          e->text);
    rc_tune_take_rare(dst, where);
    return RC_OK;
  }
  if (!strncmp(e->key, "tunables.", 9)) return rc_tune_take_tunable(&r->sec, e, dlist, dn, diag);
  if (!strcmp(e->key, "points") || !strncmp(e->key, "points.", 7))
    return rc_tune_take_point(&r->sec, e, dst, shadow_pass, diag);
  if (!strcmp(e->key, "constraints") || !strncmp(e->key, "constraints.", 12))
    return rc_tune_take_constraint(&r->sec, e, dst, shadow_pass, diag);
  if (!strcmp(e->key, "tunables") || !strcmp(e->key, "validation")) {
    if (strcmp(e->text, "{}") != 0 && !(e->key[0] == 't' && rc_tune_is_none(e->text)))
      return rc_tune_fail(
          diag, where, e->key, RC_ERR_VALUE, "\"%s\" is not a mapping; expected %s", e->text,
          e->key[0] == 't' ? "tunables: {controller.presync.Kp: {lower: .., upper: ..}}"
                           : "validation: {samples: N, seed: S, plan: mc}");
    return RC_OK;
  }
  if (!strncmp(e->key, "validation.", 11))
    return rc_tune_fail(diag, where, e->key, RC_ERR_KEY,
                        "unknown key; expected validation.samples, validation.seed, "
                        "validation.plan or validation.rare.{n_level, p0, proposal, "
                        "max_levels, target_cov, seed, failures}");
  char all[400];
  rc_option_list(all, sizeof all);
  return rc_tune_fail(diag, where, e->key, RC_ERR_KEY, "unknown key; expected one of %s", all);
}

/* the tunables built from their entries; every point has a file; a tunable */
static rc_status rc_tune_finish(rc_tune_read *r, rc_tune_spec *out, rc_diag *diag) {
  char where[600];
  rc_status st = RC_OK;
  for (int i = 0; st == RC_OK && i < r->n_list; i++)
    st = rc_tune_build_tunable(&r->sec, &r->list[i], out, diag);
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
  return st;
}

rc_status rc_tune_spec_read(const char *path, rc_tune_spec *out, rc_diag *diag) {
  rc_tune_read *r = calloc(1, sizeof *r);
  rc_status st = RC_OK;
  rc_tune_spec_defaults(out);
  diag->msg[0] = '\0';
  if (!r) {
    snprintf(diag->msg, sizeof diag->msg, "%s: out of memory reading the tune section", path);
    st = RC_ERR_NOMEM;
    goto cleanup;
  }
  const rc_section *sec = &r->sec;
  st = rc_yaml_read_section(path, "tune", &r->sec, diag);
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
  /* `none` of a list-like key: the base files' entries below it no longer count */
  st = rc_none_removes(sec, r->removed, diag);
  /* the effective entries first, then the ones an outer file replaced: what
   * every file says is checked, also where it no longer counts */
  for (int i = 0; st == RC_OK && i < 2 * sec->n; i++) {
    const rc_section_entry *e = &sec->e[i % sec->n];
    bool shadow_pass = i >= sec->n;
    if ((e->shadowed || r->removed[i % sec->n]) != shadow_pass) continue;
    st = rc_take_entry(r, e, shadow_pass, out, diag);
  }
  if (st == RC_OK) st = rc_tune_finish(r, out, diag);
cleanup:
  if (st != RC_OK) out->n = 0;
  free(r);
  return st;
}

void rc_tune_spec_set_origin(rc_tune_spec *spec, rc_tune_key key, const char *option) {
  snprintf(spec->where[key], sizeof spec->where[key], "%s", option);
}

/* where option k was given, or the section for a default */
static const char *rc_option_where(const rc_tune_spec *s, rc_tune_key k) {
  return s->where[k][0] ? s->where[k] : s->section_where;
}

/* the defaults that depend on other options or on the parameter set, and the
 * independence of the validation set */
static rc_status rc_resolve_defaults(rc_tune_spec *s, const rc_param_set *set, rc_diag *diag) {
  if (isnan(s->t_penalty)) s->t_penalty = set->p.t_max;
  if (s->optimizer_seed < 0) s->optimizer_seed = s->seed;
  if (s->val_samples == 0)
    s->val_samples = s->samples > RC_TUNE_VAL_DEFAULT ? s->samples : RC_TUNE_VAL_DEFAULT;
  if (s->val_seed < 0) s->val_seed = s->seed + 1;
  if (s->rare_seed < 0) s->rare_seed = s->val_seed;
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
  return RC_OK;
}

/* an upper95 bound that even no block-out in the set cannot meet */
static rc_status rc_resolve_upper95(const rc_tune_spec *s, rc_diag *diag) {
  char where[600];
  for (int k = 0; k < s->n_con; k++) {
    const rc_tune_constraint *c = &s->con[k];
    /* a per-cycle rate counts cycles, not samples: optimize/rc_tune_cycle.c */
    if (c->stat != RC_TUNE_CS_UPPER95 || c->metric == RC_TUNE_M_CYCLE_FAILURE_RATE) continue;
    const double z2 = RC_Z95 * RC_Z95;
    double hi0 = z2 / ((double)s->samples + z2);
    if (hi0 <= c->bound) continue;
    double need = ceil(z2 / c->bound - z2);
    snprintf(where, sizeof where, "%s:%d", c->file, c->line);
    char key[96];
    snprintf(key, sizeof key, "constraints.%s.upper95", rc_tune_metric_names[c->metric]);
    return rc_tune_fail(diag, where, key, RC_ERR_VALUE,
                        "%.6g cannot hold with %lld samples (%s): even no %s has a 95 %% "
                        "Wilson upper bound of %.6g; expected at least %.0f samples or a bound of "
                        "at least %.6g",
                        c->bound, (long long)s->samples, rc_option_where(s, RC_TK_SAMPLES),
                        c->metric == RC_TUNE_M_BLOCKOUT_RATE ? "block-out" : "failure", hi0,
                        need, hi0);
  }
  return RC_OK;
}

/* tunable t: not spread, a gain of the controller's mode, and without a start
 * its value in the file (which must lie within its bounds) */
static rc_status rc_resolve_tunable(rc_tunable *t, const rc_param_set *set,
                                    const rc_spread_set *spread, rc_diag *diag) {
  char where[600], key[160], origin[600];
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
                        is_single ? "single PI (controller.single_pi) or of RETURN"
                                  : "supervisor's states (presync, sync, unblock, index, override, "
                                    "ret)");
  }
  if (t->has_start) return RC_OK;
  t->start = rc_param_get(&set->p, t->id, 0);
  if (t->start >= t->lower && t->start <= t->upper) return RC_OK;
  if (set->origin.file[t->id])
    snprintf(origin, sizeof origin, "%s:%d", set->origin.file[t->id], set->origin.line[t->id]);
  else
    snprintf(origin, sizeof origin, "the default");
  return rc_tune_fail(diag, where, key, RC_ERR_RANGE,
                      "the start, the file's value %.15g%s%s (%s), is outside [%.15g, %.15g]%s%s; "
                      "expected bounds around it or a start: within them",
                      t->start, RC_UNIT_(info->unit), origin, t->lower, t->upper,
                      RC_UNIT_(info->unit));
}

/* the parameter set valid with every tunable at its start, and with each
 * tunable at each bound, the others at their starts (work: scratch) */
static rc_status rc_resolve_validity(const rc_tune_spec *s, const rc_param_set *set,
                                     rc_param_set *work, rc_diag *diag) {
  char where[600], key[160];
  rc_diag vd;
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
  return st;
}

rc_status rc_tune_spec_resolve(rc_tune_spec *s, const rc_param_set *set,
                               const rc_spread_set *spread, rc_diag *diag) {
  diag->msg[0] = '\0';
  rc_status st = rc_resolve_defaults(s, set, diag);
  if (st == RC_OK) st = rc_resolve_upper95(s, diag);
  for (int i = 0; st == RC_OK && i < s->n; i++) st = rc_resolve_tunable(&s->t[i], set, spread, diag);
  if (st != RC_OK) return st;
  rc_param_set *work = malloc(sizeof *work);
  if (!work) {
    snprintf(diag->msg, sizeof diag->msg, "out of memory checking the tunables");
    return RC_ERR_NOMEM;
  }
  st = rc_resolve_validity(s, set, work, diag);
  free(work);
  return st;
}

/* rc_tune_constraints.c - the constraints of the tune: section: each
 * constraints.METRIC.STAT with its bound in a unit of the metric's dimension,
 * checked against what the metric and the statistic can be. */
#include <math.h>
#include <string.h>

#include "params/rc_params_internal.h"
#include "params/rc_tune_spec.h"
#include "params/rc_tune_spec_internal.h"
#include "params/rc_units.h"
#include "params/rc_yaml_internal.h"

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
  /* the units a bound may carry, for every message of a bound with a unit: a
   * bound always says its unit (never the bare number the parameters take) */
  char acc[200] = "";
  if (!dimless) {
    rc_units_accepted(unit, acc, sizeof acc);
    for (size_t k = 0; k < sizeof rc_con_units / sizeof rc_con_units[0]; k++)
      if (!strcmp(rc_con_units[k].unit, unit))
        snprintf(acc + strlen(acc), sizeof acc - strlen(acc), "%s%s", acc[0] ? ", " : "",
                 rc_con_units[k].name);
  }
  if (!u[0] && !dimless)
    return rc_tune_fail(d, where, key, RC_ERR_UNIT,
                        "\"%s\" has no unit; expected a number with a unit of %s (%s)", text, unit,
                        acc);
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
                        "\"%s\" is not a unit of %s; expected a number with a unit of %s (%s)", u,
                        unit, unit, acc);
  }
  rc_status st = rc_units_parse(text, unit, out, err, sizeof err);
  /* the parser's "expected" is the parameters' (a bare number allowed): a
   * bound's is the one above */
  char *exp = dimless ? NULL : strstr(err, "; expected ");
  if (st != RC_OK && exp) *exp = '\0';
  if (st != RC_OK && exp)
    return rc_tune_fail(d, where, key, st, "%s; expected a number with a unit of %s (%s)", err,
                        unit, acc);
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
rc_status rc_tune_take_constraint(const rc_section *sec, const rc_section_entry *e,
                                    rc_tune_spec *s, bool check_only, rc_diag *d) {
  char where[600], metric[128], list[600] = "";
  rc_tune_entry_where(sec, e, where, sizeof where);
  if (!strcmp(e->key, "constraints")) {
    if (!strcmp(e->text, "{}") || rc_tune_is_none(e->text)) return RC_OK;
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
  /* blockout_rate, failure_rate, cycle_failure_rate: rates of the set */
  bool bo = m >= RC_TUNE_M_BLOCKOUT_RATE;
  const char *expect_stats =
      bo ? "rate or upper95"
         : "mean, p50, p90, p95, p99, max or cvar95 (at most), min, p0.1, p1 or p5 (at least)";
  if (!dot && rc_tune_is_none(e->text)) return RC_OK; /* constraints.METRIC: none (rc_none_removes) */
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
  if (rc_tune_is_none(e->text)) return RC_OK;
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

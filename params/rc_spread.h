/* rc_spread.h - the `spread:` section of a parameter file (SPEC 7): which numeric
 * keys a Monte-Carlo sweep samples, and from which distribution.
 *
 *   spread:
 *     scenario.z: uniform(-5, 5)             # mm, the key's documented unit
 *     clutch_drag.mu_cd: ±20%                # uniform within ±20 % of the nominal
 *     gearbox.J_red.even: normal(0.105, 0.005)
 *     scenario.w_cc: uniform(1800 rpm, 2200 rpm)
 *     synchronizer.mu_solid: truncnormal(0.09, 0.01, 0.06, 0.1)
 *     synchronizer.k_spring: lognormal(80, 1.1)
 *
 * Keys are dotted parameter paths; map elements are addressed by their key
 * (gearbox.J_gear.2, gearbox.J_red.odd). Numbers in a distribution are in the
 * key's documented unit unless they carry a unit of their own. `none` removes a
 * spread (scenario.z: none keeps z at scenario.z). scenario.z is sampled from
 * uniform(-pitch/2, pitch/2) unless the section says otherwise.
 *
 * Every distribution is sampled truncated to the key's physical range (its
 * lo/hi in the parameter table). The loader checks each spread: lo <= hi,
 * sd >= 0, gsd >= 1, a normal or lognormal must reach no closer than 6 sd (or
 * gsd^6) to an end of the key's range, the geometry keys (pitch, clearance,
 * beta, x_in, x_gear) take only bounded distributions, and the SPEC 3.4 chamfer
 * check must hold over the whole range of all of them together. */
#ifndef RC_SPREAD_H
#define RC_SPREAD_H

#include <stdbool.h>
#include <stddef.h>

#include "params/rc_params.h"

/* most spread inputs of one sweep */
#define RC_SPREAD_MAX 32

typedef enum rc_dist_kind {
  RC_DIST_UNIFORM,     /* uniform(lo, hi) and ±r% */
  RC_DIST_NORMAL,      /* normal(mean, sd) */
  RC_DIST_TRUNCNORMAL, /* truncnormal(mean, sd, lo, hi) */
  RC_DIST_LOGNORMAL    /* lognormal(median, gsd): ln x ~ normal(ln median, ln gsd) */
} rc_dist_kind;

/* one sampled input; all numbers in the key's documented unit */
typedef struct rc_spread {
  rc_param_id id;     /* the parameter */
  int element;        /* gear (GEARMAP), shaft (SHAFTMAP), else 0 */
  char path[96];      /* "gearbox.J_red.odd" */
  rc_dist_kind kind;
  double mean;        /* normal, truncnormal: mean; lognormal: median */
  double sd;          /* normal, truncnormal: standard deviation; lognormal: gsd */
  double lo, hi;      /* uniform, truncnormal: bounds; normal, lognormal: the key's range */
  char text[128];     /* the distribution as written (or "uniform(-pitch/2, pitch/2)") */
  char file[512];     /* where it was written ("(default)" for the z default) */
  int line;
} rc_spread;

/* the spreads of a parameter set, z (when spread) always first, then file order */
typedef struct rc_spread_set {
  int n;
  rc_spread s[RC_SPREAD_MAX];
} rc_spread_set;

/* read the spread: section of a parameter file (following its base: chain, the
 * outer file's entries replacing the base's), apply "spread.key.path=dist"
 * overrides, resolve relative forms against the set's effective values, add the
 * z default and check everything; errors name file, line and key */
rc_status rc_spread_load(const char *path, const char *const *overrides, int n_overrides,
                         const rc_param_set *set, rc_spread_set *out, rc_diag *diag);

/* parse one distribution text for a key whose nominal value (documented unit)
 * is `nominal` (used by ±r%); fills kind, mean, sd, lo, hi; message in err */
rc_status rc_spread_parse(const char *text, const rc_param_info *info, double nominal,
                          rc_spread *out, char *err, size_t err_size);

/* the value of spread s at quantile u in (0, 1): inverse CDF of the
 * distribution truncated to [lo, hi] and to the key's range */
double rc_spread_quantile(const rc_spread *s, double u);

/* the probability that spread s, sampled as batch samples it (truncated to its
 * lo, hi), lies above limit (up) or below it: exact for uniform, from the
 * normal cdf for normal, truncnormal and lognormal */
double rc_spread_beyond(const rc_spread *s, double limit, bool up);

/* put value (documented unit) into the set's key of spread s */
void rc_spread_apply(const rc_spread *s, rc_params *p, double value);

/* how many sd (powers of gsd) of a normal (lognormal) the load checks: its reach */
#define RC_SPREAD_SIGMAS 6.0

/* the ends every check of the model takes spread s to reach (documented unit): a
 * uniform's or truncnormal's bounds, a normal's mean -/+ 6 sd and a lognormal's
 * median/gsd^6 and median*gsd^6, within the key's range. About one sample in
 * 1e9 lies beyond one end of an unbounded spread's reach, which the load treats
 * as never: a check that holds at the reach holds for the samples of a sweep */
void rc_spread_reach(const rc_spread *s, double *lo, double *hi);

/* true for a normal or lognormal: its reach is the 6-sd rule, not a bound it samples */
bool rc_spread_unbounded(const rc_spread *s);

/* for a message about an unbounded spread s whose reach crosses limit (above it:
 * up): the rule named, the probability that s, sampled as batch samples it
 * (truncated to its lo, hi), actually crosses the limit, and what
 * to write instead (a truncnormal with a bound inside the limit, a narrower
 * spread, a uniform), as "; <text>"; empty for a bounded spread */
void rc_spread_reach_advice(const rc_spread *s, double limit, bool up, char *buf, size_t size);

#endif

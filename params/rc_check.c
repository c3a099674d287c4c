/* rc_check.c - load and check everything a parameter file holds (rc_check.h). */
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "params/rc_check.h"
#include "params/rc_compile.h"
#include "params/rc_params_internal.h"
#include "params/rc_units.h"
#include "params/rc_yaml_internal.h"

/* the sampling: section as batch reads it without command-line options */
static rc_status rc_check_sampling(const rc_param_set *s, rc_diag *d) {
  if (s->p.plan != RC_PLAN_SOBOL || (unsigned)s->p.samples < RC_SOBOL_SAMPLES_MAX) return RC_OK;
  char where[604];
  return rc_fail(d, RC_ERR_RANGE, rc_param_where(s, RC_P_samples, where, sizeof where), NULL,
                 rc_param_infos[RC_P_samples].path,
                 "%d samples with plan sobol; expected fewer than 2^30 = %u (GSL's Sobol "
                 "sequence has 30 bits), or plan mc or lhs",
                 s->p.samples, RC_SOBOL_SAMPLES_MAX);
}

/* true when the file or its base chain has a non-empty tune: section */
static rc_status rc_has_tune(const char *path, bool *has, rc_diag *diag) {
  rc_section *sec = calloc(1, sizeof *sec);
  *has = false;
  if (!sec) {
    snprintf(diag->msg, sizeof diag->msg, "%s: out of memory reading the tune section", path);
    return RC_ERR_NOMEM;
  }
  rc_status st = rc_yaml_read_section(path, "tune", sec, diag);
  *has = st == RC_OK && sec->n > 0;
  free(sec);
  return st;
}

/* the cycle: section, its trace and its events, as railcal cycle reads them */
static rc_status rc_check_cycle(const char *path, rc_file_check *out, rc_diag *diag) {
  rc_status st = rc_cycle_read(path, &out->cycle, diag);
  if (st == RC_OK) st = rc_check_cycle_models(&out->cycle, &out->set, &out->spread, diag);
  rc_cycle_trace tr = {0};
  rc_cycle_events ev = {0};
  if (st == RC_OK) st = rc_cycle_trace_read(out->cycle.speed, &tr, diag);
  if (st == RC_OK) st = rc_cycle_events_make(&out->cycle, &out->set.p, &tr, &ev, diag);
  out->cycle_events = ev.n;
  rc_cycle_events_free(&ev);
  rc_cycle_trace_free(&tr);
  return st;
}

/* ---- physics the ranges of single keys cannot say (model.md 4.5, 3.2) ---- */

/* the values a check reads, in the documented units, and where each came from:
 * the nominal's origin, or the spread that reaches the value (NULL: nominal) */
typedef struct rc_corner {
  double v[RC_PARAM_COUNT];
  const rc_spread *by[RC_PARAM_COUNT];
} rc_corner;

/* the lower or upper end a spread of key id reaches (rc_spread_reach: a normal's
 * mean +- 6 sd), else the nominal value */
static double rc_reach(const rc_param_set *set, const rc_spread_set *sp, rc_param_id id, bool up,
                       const rc_spread **by) {
  double v = rc_param_get(&set->p, id, 0);
  *by = NULL;
  for (int j = 0; sp && j < sp->n; j++) {
    const rc_spread *s = &sp->s[j];
    if (s->id != id) continue;
    double lo, hi;
    rc_spread_reach(s, &lo, &hi);
    if (up ? hi > v : lo < v) {
      v = up ? hi : lo;
      *by = s;
    }
  }
  return v;
}

/* true when value id of the corner is an unbounded spread's 6-sd reach, not a
 * value the user wrote (no unit hint for it) */
static bool rc_at_reach(const rc_corner *c, rc_param_id id) {
  return c->by[id] && rc_spread_unbounded(c->by[id]);
}

/* where spread s was written: "file:line" or "--set spread.key=dist" */
static const char *rc_spread_where(const rc_spread *s, char *buf, size_t size) {
  if (!strcmp(s->file, "--set"))
    snprintf(buf, size, "--set spread.%s=%s", s->path, s->text);
  else if (s->line > 0)
    snprintf(buf, size, "%s:%d", s->file, s->line);
  else
    snprintf(buf, size, "%s", s->file);
  return buf;
}

/* "file:line", "--set key=..." or "default": where value id of the corner came from */
static const char *rc_corner_from(const rc_param_set *set, const rc_corner *c, rc_param_id id,
                                  char *buf, size_t size) {
  const rc_spread *s = c->by[id];
  char at[600];
  if (!s) return rc_param_where(set, id, buf, size);
  snprintf(buf, size, "the spread at %s", rc_spread_where(s, at, sizeof at));
  return buf;
}

/* rank of an origin: a cycle.per_gear value first, then a --set, then the files
 * outermost first, the default last */
static int rc_origin_rank_of(const rc_param_set *set, rc_param_id id) {
  const char *file = set->origin.file[id];
  if (set->origin.first[id]) return -1;
  if (!file) return 1000;
  if (!strcmp(file, "--set")) return 0;
  for (int k = 0; k < set->n_files; k++)
    if (file == set->files[k]) return 1 + k;
  return 999;
}

/* the corner's key to blame: a spread that reaches the bad value before the
 * nominal's, then the key given most directly (rc_params.c's rule), then a */
static rc_param_id rc_corner_blame(const rc_param_set *set, const rc_corner *c, rc_param_id a,
                                   rc_param_id b) {
  if (!c->by[a] != !c->by[b]) return c->by[a] ? a : b;
  if (c->by[a]) return a;
  return rc_origin_rank_of(set, b) < rc_origin_rank_of(set, a) ? b : a;
}

/* the start of a message about key id of the corner: "file:line: key: " of the
 * nominal, or "file:line: spread.key: at its reach (...)" of the spread; limit is
 * the value the key must stay below (up) or above, for the advice on a normal or
 * lognormal spread */
static rc_status rc_corner_fail(rc_diag *d, const rc_param_set *set, const rc_corner *c,
                                rc_param_id id, rc_status status, const char *what, double limit,
                                bool up) {
  char where[604], advice[1000];
  const rc_spread *s = c->by[id];
  if (!s)
    return rc_fail(d, status, rc_param_where(set, id, where, sizeof where), NULL,
                   rc_param_infos[id].path, "%s", what);
  rc_spread_where(s, where, sizeof where);
  const char *u = rc_unit_text(rc_param_infos[id].unit);
  const char *sp = rc_unit_space(rc_param_infos[id].unit);
  rc_spread_reach_advice(s, limit, up, advice, sizeof advice);
  if (!rc_spread_unbounded(s))
    return rc_fail(d, status, where, "spread.", s->path, "%s reaches %.15g%s%s: %s", s->text,
                   c->v[id], sp, u, what);
  const char *end = s->kind == RC_DIST_NORMAL ? (up ? "mean + 6 sd" : "mean - 6 sd")
                                              : (up ? "median*gsd^6" : "median/gsd^6");
  /* whole, then shortened in its paths (rc_diag_fail): the advice is its end */
  return rc_diag_fail(d, status, "%s: spread.%s: %s, taken at %s = %.6g%s%s: %s%s", where,
                      s->path, s->text, end, c->v[id], sp, u, what, advice);
}

/* the cone must release (model.md 4.5): the ring is pressed onto the cone with
 * a normal force N; once the push ends, N's axial part N sin(alpha_c) must
 * overcome static friction mu_solid N cos(alpha_c), i.e. tan(alpha_c) >
 * mu_solid, or the ring stays wedged on the cone (self-locking) and can be
 * neither turned back in P3 nor released, which the model does not represent */
static rc_status rc_check_cone_release(const rc_param_set *set, const rc_spread_set *sp,
                                       rc_diag *d) {
  rc_corner c;
  c.v[RC_P_alpha_c] = rc_reach(set, sp, RC_P_alpha_c, false, &c.by[RC_P_alpha_c]);
  c.v[RC_P_mu_solid] = rc_reach(set, sp, RC_P_mu_solid, true, &c.by[RC_P_mu_solid]);
  double alpha = c.v[RC_P_alpha_c], mu = c.v[RC_P_mu_solid];
  double t = tan(rc_units_to_si(alpha, rc_param_infos[RC_P_alpha_c].unit));
  if (t > mu) return RC_OK;
  rc_param_id who = rc_corner_blame(set, &c, RC_P_alpha_c, RC_P_mu_solid);
  rc_param_id other = who == RC_P_alpha_c ? RC_P_mu_solid : RC_P_alpha_c;
  char from[700], what[1600], rad[200] = "";
  rc_corner_from(set, &c, other, from, sizeof from);
  /* a bare angle written in radians (0.14 for 8 deg) releases when read as rad */
  if (alpha < RC_PI / 2 && tan(alpha) > mu && !rc_at_reach(&c, RC_P_alpha_c))
    snprintf(rad, sizeof rad, "; %.15g rad is %.4g deg: if you meant rad, write \"%.15g rad\"",
             alpha, alpha * 180.0 / RC_PI, alpha);
  if (who == RC_P_alpha_c)
    snprintf(what, sizeof what,
             "cone angle %.15g deg with mu_solid = %.15g (%s): tan(alpha_c) = %.4g is not above "
             "mu_solid, so the cone self-locks (the ring stays wedged on the cone after sync and "
             "can be neither turned back in P3 nor released, which the model does not "
             "represent); expected tan(alpha_c) > mu_solid, alpha_c > %.4g deg (Table 2: 8 deg)%s",
             alpha, mu, from, t, atan(mu) * 180.0 / RC_PI, rad);
  else
    snprintf(what, sizeof what,
             "cone friction %.15g with alpha_c = %.15g deg (%s): mu_solid is not below "
             "tan(alpha_c) = %.4g, so the cone self-locks (the ring stays wedged on the cone "
             "after sync and can be neither turned back in P3 nor released, which the model "
             "does not represent); expected mu_solid < tan(alpha_c) = %.4g (Table 2: 0.09 at "
             "8 deg)%s",
             mu, alpha, from, t, t, rad);
  if (who == RC_P_alpha_c)
    return rc_corner_fail(d, set, &c, who, RC_ERR_RANGE, what, atan(mu) * 180.0 / RC_PI, false);
  return rc_corner_fail(d, set, &c, who, RC_ERR_RANGE, what, t, true);
}

/* the clutch oil gap is a thin film (model.md 3.2): Liu's drag shears oil
 * across a gap h_cd much thinner than the plates' friction ring is wide
 * (Table 2: 0.41 mm against r2 - r1 = 9.5 mm); a gap as wide as the ring is
 * no film, and a gap in mm written bare (0.41 read as m) is caught here */
static rc_status rc_check_film(const rc_param_set *set, const rc_spread_set *sp, rc_diag *d) {
  const rc_params *p = &set->p;
  if (p->drag_model == RC_DRAG_NONE) return RC_OK;
  rc_param_id outer = p->drag_model == RC_DRAG_FULL ? RC_P_r_e : RC_P_r2;
  rc_corner c;
  c.v[RC_P_h_cd] = rc_reach(set, sp, RC_P_h_cd, true, &c.by[RC_P_h_cd]);
  c.v[outer] = rc_reach(set, sp, outer, false, &c.by[outer]);
  c.v[RC_P_r1] = rc_reach(set, sp, RC_P_r1, true, &c.by[RC_P_r1]);
  double h = c.v[RC_P_h_cd], width = c.v[outer] - c.v[RC_P_r1];
  if (h < width) return RC_OK;
  char f_out[700], f_r1[700], what[2000], mm[200] = "";
  rc_corner_from(set, &c, outer, f_out, sizeof f_out);
  rc_corner_from(set, &c, RC_P_r1, f_r1, sizeof f_r1);
  /* a gap in mm written bare: h_cd/1000 is a thin film */
  rc_units_mm_hint(mm, sizeof mm, h, h / 1000.0 < width && !rc_at_reach(&c, RC_P_h_cd));
  snprintf(what, sizeof what,
           "oil gap %.15g m is not thinner than the plates' friction ring is wide, %s - r1 = "
           "%.6g m (%s %.15g m from %s, r1 %.15g m from %s); expected h_cd < %s - r1: Liu's "
           "drag shears a thin oil film between the plates (Table 2: 0.41 mm against 9.5 mm)%s",
           h, rc_param_infos[outer].key, width, rc_param_infos[outer].key, c.v[outer], f_out,
           c.v[RC_P_r1], f_r1, rc_param_infos[outer].key, mm);
  return rc_corner_fail(d, set, &c, RC_P_h_cd, RC_ERR_RANGE, what, width, true);
}

/* the cone's oil film is the gap the ring closes (model.md 3.2): over P1 the film
 * thins from h0 at neutral to h_min at x_ring while the ring, pushed by the
 * struts, moves at most x_ring towards the cone; an axial step d of a cone of
 * angle alpha_c closes its normal gap by d sin(alpha_c), so h0 - h_min <= x_ring
 * sin(alpha_c) (Table 2: 9 um against 0.35 mm). A film in mm written bare (0.01
 * for 10 um read as 10 mm) is caught here */
static rc_status rc_check_cone_gap(const rc_param_set *set, const rc_spread_set *sp, rc_diag *d) {
  rc_corner c;
  c.v[RC_P_h0] = rc_reach(set, sp, RC_P_h0, true, &c.by[RC_P_h0]);
  c.v[RC_P_h_min] = rc_reach(set, sp, RC_P_h_min, false, &c.by[RC_P_h_min]);
  c.v[RC_P_x_ring] = rc_reach(set, sp, RC_P_x_ring, false, &c.by[RC_P_x_ring]);
  c.v[RC_P_alpha_c] = rc_reach(set, sp, RC_P_alpha_c, false, &c.by[RC_P_alpha_c]);
  double h0 = c.v[RC_P_h0], hm = c.v[RC_P_h_min], x = c.v[RC_P_x_ring], alpha = c.v[RC_P_alpha_c];
  double sa = sin(rc_units_to_si(alpha, rc_param_infos[RC_P_alpha_c].unit));
  double closed = x * sa;
  if (h0 - hm <= closed) return RC_OK;
  rc_param_id who = rc_corner_blame(set, &c, RC_P_h0, RC_P_x_ring);
  who = rc_corner_blame(set, &c, who, RC_P_alpha_c);
  char f_h0[700], f_hm[700], f_x[700], f_a[700], what[4000], hint[300];
  rc_corner_from(set, &c, RC_P_h0, f_h0, sizeof f_h0);
  rc_corner_from(set, &c, RC_P_h_min, f_hm, sizeof f_hm);
  rc_corner_from(set, &c, RC_P_x_ring, f_x, sizeof f_x);
  rc_corner_from(set, &c, RC_P_alpha_c, f_a, sizeof f_a);
  /* a film in mm written bare: h0/1000 is a gap the ring closes */
  rc_units_mm_hint(hint, sizeof hint, h0,
                   who == RC_P_h0 && !rc_at_reach(&c, RC_P_h0) && h0 / 1000.0 - hm <= closed &&
                       h0 / 1000.0 >= hm);
  snprintf(what, sizeof what,
           "cone oil film h0 - h_min = %.6g m (h0 %.15g m from %s, h_min %.15g m from %s) is "
           "more than the ring's approach over P1 closes, x_ring sin(alpha_c) = %.6g m (x_ring "
           "%.15g m from %s, alpha_c %.15g deg from %s); expected h0 - h_min <= x_ring "
           "sin(alpha_c): the film at neutral is the gap the ring closes on its way to the cone "
           "(Table 2: 10 um - 1 um against 0.35 mm)%s",
           h0 - hm, h0, f_h0, hm, f_hm, closed, x, f_x, alpha, f_a, hint);
  /* the limit of the blamed key, the others as they are */
  if (who == RC_P_h0)
    return rc_corner_fail(d, set, &c, who, RC_ERR_GEOMETRY, what, hm + closed, true);
  if (who == RC_P_x_ring)
    return rc_corner_fail(d, set, &c, who, RC_ERR_GEOMETRY, what, sa > 0 ? (h0 - hm) / sa : x,
                          false);
  double ratio = x > 0 ? (h0 - hm) / x : 1;
  return rc_corner_fail(d, set, &c, who, RC_ERR_GEOMETRY, what,
                        ratio < 1 ? asin(ratio) * 180.0 / RC_PI : alpha, false);
}

/* the oil grooves (model.md 3.2) take part of the cone's film: K_CC = 1 + (1 -
 * n_grooves)*a/b_i, b_i = b - n_grooves*a/2 > 0 (rc_params.c), must stay
 * positive, or the grooves would cancel or reverse the film's torque in P1; a
 * groove width in mm written bare (0.03 read as m) is caught here */
static rc_status rc_check_grooves_film(const rc_param_set *set, const rc_spread_set *sp,
                                       rc_diag *d) {
  rc_corner c;
  c.v[RC_P_a] = rc_reach(set, sp, RC_P_a, true, &c.by[RC_P_a]);
  c.v[RC_P_b] = rc_reach(set, sp, RC_P_b, false, &c.by[RC_P_b]);
  double a = c.v[RC_P_a], b = c.v[RC_P_b];
  int n = set->p.n_grooves;
  double b_i = b - n * a / 2;
  if (!(b_i > 0)) return RC_OK; /* rc_params_validate's, and each spread end's */
  double K_CC = 1.0 + (1.0 - n) * a / b_i;
  if (K_CC > 0) return RC_OK;
  /* (n_grooves >= 2 here) a below this keeps K_CC > 0 */
  double a_max = b / (n / 2.0 + n - 1.0);
  rc_param_id who = rc_corner_blame(set, &c, RC_P_a, RC_P_b);
  char hint[300], what[2000], f_other[700];
  rc_corner_from(set, &c, who == RC_P_a ? RC_P_b : RC_P_a, f_other, sizeof f_other);
  rc_units_mm_hint(hint, sizeof hint, a,
                   who == RC_P_a && !rc_at_reach(&c, RC_P_a) && a / 1000.0 < a_max);
  snprintf(what, sizeof what,
           "groove width a = %.15g m with cone width b = %.15g m and %d grooves (%s %s): K_CC "
           "= 1 + (1 - n_grooves)*a/b_i = %.6g is not positive, so the grooves would cancel "
           "the oil film's torque in P1; expected K_CC > 0, a < b/(1.5 n_grooves - 1) = %.6g m "
           "(Table 2: a = 0.15 mm, b = 69.5 mm, K_CC = 0.9957)%s",
           a, b, n, who == RC_P_a ? "b" : "a", f_other, K_CC, a_max, hint);
  if (who == RC_P_a) return rc_corner_fail(d, set, &c, who, RC_ERR_GEOMETRY, what, a_max, true);
  return rc_corner_fail(d, set, &c, who, RC_ERR_GEOMETRY, what, a * (1.5 * n - 1), false);
}

/* the actuator must be able to push the sleeve to the ring (model.md 3.1, 4.2):
 * its largest force p_max A_piston must exceed the detent's break-through load,
 * which grows over P1 to n_struts k_spring (L_spring0 - L_spring + y_max) (mu_sl
 * + tan theta)/(1 + mu_sl tan theta) at x_ring, and the fork's self-locking
 * resistance F_slr; below that the sleeve stops short of the ring in every run
 * (TIMEOUT). A line pressure in bar written bare (8 read as Pa: 0.0056 N of
 * force) is caught here */
static rc_status rc_check_actuator_force(const rc_param_set *set, const rc_spread_set *sp,
                                         rc_diag *d) {
  const rc_params *p = &set->p;
  rc_corner c;
  static const struct {
    rc_param_id id;
    bool up;
  } keys[] = {{RC_P_p_max, false},    {RC_P_A_piston, false}, {RC_P_k_spring, true},
              {RC_P_L_spring0, true}, {RC_P_L_spring, false}, {RC_P_theta, true},
              {RC_P_mu_sl, true},     {RC_P_F_slr, true},     {RC_P_y_max, true}};
  for (size_t k = 0; k < sizeof keys / sizeof keys[0]; k++)
    c.v[keys[k].id] = rc_reach(set, sp, keys[k].id, keys[k].up, &c.by[keys[k].id]);
  const double t = tan(rc_units_to_si(c.v[RC_P_theta], rc_param_infos[RC_P_theta].unit));
  const double mu = c.v[RC_P_mu_sl], dL0 = c.v[RC_P_L_spring0] - c.v[RC_P_L_spring];
  const double F_btl = p->n_struts * c.v[RC_P_k_spring] * (mu + t) / (1.0 + mu * t) *
                       (dL0 + c.v[RC_P_y_max]);
  const double F_need = (F_btl > 0 ? F_btl : 0.0) + c.v[RC_P_F_slr];
  const double F_max = c.v[RC_P_p_max] * c.v[RC_P_A_piston];
  if (F_max > F_need) return RC_OK;
  rc_param_id who = rc_corner_blame(set, &c, RC_P_p_max, RC_P_A_piston);
  char f_a[700], what[2400], bar[200] = "";
  rc_corner_from(set, &c, who == RC_P_p_max ? RC_P_A_piston : RC_P_p_max, f_a, sizeof f_a);
  /* a pressure in bar written bare: p_max 1e5 times as large moves the sleeve */
  const double pm = c.v[RC_P_p_max];
  if (who == RC_P_p_max && !rc_at_reach(&c, RC_P_p_max) && pm * 1e5 * c.v[RC_P_A_piston] > F_need &&
      pm * 1e5 <= rc_param_infos[RC_P_p_max].hi)
    snprintf(bar, sizeof bar, "; %.15g Pa is %.6g bar: if you meant bar, write \"%.15g bar\"", pm,
             pm / 1e5, pm);
  snprintf(what, sizeof what,
           "line pressure p_max %.15g Pa on A_piston %.15g m^2 (%s %s) gives at most %.6g N of "
           "shift force, not above the detent's break-through load at the ring plus the fork's "
           "self-locking resistance, %.6g N (n_struts k_spring (L_spring0 - L_spring + y_max) "
           "(mu_sl + tan theta)/(1 + mu_sl tan theta) + F_slr): the sleeve cannot reach the "
           "ring %s; expected p_max A_piston > %.6g N, p_max > %.6g Pa (Table 2: 8 bar on 7 cm^2, "
           "560 N)%s",
           pm, c.v[RC_P_A_piston], who == RC_P_p_max ? "A_piston" : "p_max", f_a, F_max, F_need,
           rc_at_reach(&c, who) ? "at that end of the spread" : "in any run", F_need,
           F_need / c.v[RC_P_A_piston], bar);
  if (who == RC_P_p_max)
    return rc_corner_fail(d, set, &c, who, RC_ERR_RANGE, what, F_need / c.v[RC_P_A_piston],
                          false);
  return rc_corner_fail(d, set, &c, who, RC_ERR_RANGE, what, F_need / pm, false);
}

/* true when the unit hint fits value id of the corner: the nominal's, or a
 * bounded spread's written without a unit of length or speed (a "mm" in it says
 * the unit was meant) */
static bool rc_hint_fits(const rc_corner *c, rc_param_id id) {
  const rc_spread *s = c->by[id];
  return !s || (!rc_spread_unbounded(s) && !strchr(s->text, 'm'));
}

/* a length in m that may be mm written bare: a number of 0.01 or more (10 um
 * or more as mm; 8 mm written "8 mm" is 0.008 m and gets no hint) */
#define RC_BARE_MM_MIN 0.01

/* the position sensor against the stroke (model.md 8.1): a noise sd or a
 * resolution as large as the whole stroke x_in leaves the controller unable to
 * tell neutral from engaged, so sigma_x, q_x < x_in (the smallest x_in a spread
 * reaches); a length in mm written bare (0.05 read as 50 mm) is caught here */
static rc_status rc_check_sensor(const rc_param_set *set, const rc_spread_set *sp, rc_diag *d) {
  static const struct {
    rc_param_id id;
    const char *what;
  } keys[] = {{RC_P_sigma_x, "position sensor noise sd"}, {RC_P_q_x, "position sensor resolution"}};
  for (size_t k = 0; k < sizeof keys / sizeof keys[0]; k++) {
    rc_param_id id = keys[k].id;
    rc_corner c;
    c.v[id] = rc_reach(set, sp, id, true, &c.by[id]);
    c.v[RC_P_x_in] = rc_reach(set, sp, RC_P_x_in, false, &c.by[RC_P_x_in]);
    double v = c.v[id], x_in = c.v[RC_P_x_in];
    if (v < x_in) continue;
    char f_x[700], what[2000], hint[300];
    rc_corner_from(set, &c, RC_P_x_in, f_x, sizeof f_x);
    rc_units_mm_hint(hint, sizeof hint, v,
                     rc_hint_fits(&c, id) && v >= RC_BARE_MM_MIN && v / 1000.0 < x_in);
    snprintf(what, sizeof what,
             "%s %.15g m is not below the whole stroke x_in = %.15g m (%s): the controller "
             "could not tell neutral from engaged; expected %s < x_in (Table 2: x_in 8 mm; a "
             "real rail sensor resolves some 10 um)%s",
             keys[k].what, v, x_in, f_x, rc_param_infos[id].key, hint);
    return rc_corner_fail(d, set, &c, id, RC_ERR_RANGE, what, x_in, true);
  }
  return RC_OK;
}

/* the OVERRIDE trigger against the fastest sleeve (model.md 3.1, 7, 8.2): the
 * valve gives at most p = min(p_max, max table_p), the force F_max = p A_piston;
 * pushed by it from rest over the whole stroke x_in the moved mass M = m_fork +
 * m_sleeve gains at most F_max x_in, so |v| <= v_max = sqrt(2 F_max x_in / M)
 * (Table 2: 560 N, 8 mm, 0.5 kg: 4.23 m/s); a trigger |v_trig| >= v_max fires on
 * every sample (or, negative, never): expected |v_trig| < v_max (the spreads at
 * their reach). A speed in mm/s written bare (5 read as 5 m/s) is caught here */
static rc_status rc_check_override_trigger(const rc_param_set *set, const rc_spread_set *sp,
                                           rc_diag *d) {
  const rc_params *p = &set->p;
  double p_table = 0;
  for (int k = 0; k < p->table_p.n; k++) p_table = fmax(p_table, p->table_p.v[k]);
  for (int up = 1; up >= 0; up--) {
    rc_corner c;
    c.v[RC_P_v_trig] = rc_reach(set, sp, RC_P_v_trig, up, &c.by[RC_P_v_trig]);
    c.v[RC_P_p_max] = rc_reach(set, sp, RC_P_p_max, true, &c.by[RC_P_p_max]);
    c.v[RC_P_A_piston] = rc_reach(set, sp, RC_P_A_piston, true, &c.by[RC_P_A_piston]);
    c.v[RC_P_x_in] = rc_reach(set, sp, RC_P_x_in, true, &c.by[RC_P_x_in]);
    c.v[RC_P_m_fork] = rc_reach(set, sp, RC_P_m_fork, false, &c.by[RC_P_m_fork]);
    c.v[RC_P_m_sleeve] = rc_reach(set, sp, RC_P_m_sleeve, false, &c.by[RC_P_m_sleeve]);
    const double F_max = fmin(c.v[RC_P_p_max], p_table) * c.v[RC_P_A_piston];
    const double M = c.v[RC_P_m_fork] + c.v[RC_P_m_sleeve];
    const double v_max = sqrt(2.0 * F_max * c.v[RC_P_x_in] / M), v = c.v[RC_P_v_trig];
    if (fabs(v) < v_max) continue;
    char what[2000], hint[300] = "";
    if (rc_hint_fits(&c, RC_P_v_trig) && fabs(v) / 1000.0 < v_max)
      snprintf(hint, sizeof hint,
               RC_UNITS_MM_HINT_START "%.15g mm/s, write \"%.15g mm/s\" (%.15g m/s)", v, v,
               v / 1000.0);
    snprintf(what, sizeof what,
             "OVERRIDE trigger speed %.15g m/s is not within +-v_max, the fastest the sleeve can "
             "move, "
             "v_max = sqrt(2 F_max x_in / M) = %.6g m/s (the largest force F_max = min(p_max, "
             "max table_p) A_piston = %.6g N pushing the moved mass M = m_fork + m_sleeve = "
             "%.6g kg from rest over the whole stroke x_in = %.6g m): the trigger would %s; "
             "expected |v_trig| < %.6g m/s (shipped: 5 mm/s)%s",
             v, v_max, F_max, M, c.v[RC_P_x_in],
             v > 0 ? "fire on every sample of INDEX" : "never fire", v_max, hint);
    return rc_corner_fail(d, set, &c, RC_P_v_trig, RC_ERR_RANGE, what, up ? v_max : -v_max,
                          up);
  }
  return RC_OK;
}

rc_status rc_check_physics(const rc_param_set *set, const rc_spread_set *sp, rc_diag *d) {
  rc_status st = rc_check_actuator_force(set, sp, d);
  if (st == RC_OK) st = rc_check_cone_release(set, sp, d);
  if (st == RC_OK) st = rc_check_film(set, sp, d);
  if (st == RC_OK) st = rc_check_cone_gap(set, sp, d);
  if (st == RC_OK) st = rc_check_grooves_film(set, sp, d);
  if (st == RC_OK) st = rc_check_sensor(set, sp, d);
  if (st == RC_OK) st = rc_check_override_trigger(set, sp, d);
  return st;
}

/* scratch of one target gear's check: its set, and the files its per_gear
 * values' origins point to */
typedef struct rc_gear_check {
  rc_param_set set;
  char file[RC_CYCLE_PER_GEAR_MAX][600];
} rc_gear_check;

/* the set of target gear `gear` with its per_gear values (none: nothing to check)
 * through every model check; a failure blamed on a per_gear value names its
 * entry: "FILE:LINE: cycle.per_gear.G.KEY: what (the model of target gear G)" */
static rc_status rc_cycle_check_gear(const rc_cycle_spec *spec, const rc_param_set *set,
                                     const rc_spread_set *spread, rc_gear gear, rc_gear_check *g,
                                     rc_diag *diag) {
  rc_param_set *gs = &g->set;
  *gs = *set;
  /* origins point into the set's own file names: into the copy's */
  for (int i = 0; i < RC_PARAM_COUNT; i++)
    for (int k = 0; k < set->n_files; k++)
      if (set->origin.file[i] == set->files[k]) gs->origin.file[i] = gs->files[k];
  const char *last = NULL;
  for (int k = 0; k < spec->n_per_gear; k++) {
    const rc_cycle_override *o = &spec->per_gear[k];
    if (o->gear != gear) continue;
    rc_param_set_value(&gs->p, o->id, o->element, o->value);
    /* "file:line" of the entry: the value's origin, blamed before the others */
    snprintf(g->file[k], sizeof g->file[k], "%s", o->where);
    char *colon = strrchr(g->file[k], ':');
    int line = colon ? atoi(colon + 1) : 0;
    if (colon) *colon = '\0';
    gs->origin.file[o->id] = g->file[k];
    gs->origin.line[o->id] = line;
    gs->origin.first[o->id] = true;
    last = o->where;
  }
  if (!last) return RC_OK;
  rc_diag d2 = {{0}};
  rc_status st = rc_params_validate(gs, &d2);
  if (st == RC_OK) st = rc_check_physics(gs, NULL, &d2);
  if (st == RC_OK) st = rc_check_physics(gs, spread, &d2);
  if (st == RC_OK) return RC_OK;
  /* blamed on a per_gear value: its entry's line and key */
  for (int k = 0; k < spec->n_per_gear; k++) {
    const rc_cycle_override *o = &spec->per_gear[k];
    if (o->gear != gear) continue;
    size_t n = strlen(o->where);
    const char *path = rc_param_infos[o->id].path;
    if (strncmp(d2.msg, o->where, n) || strncmp(d2.msg + n, ": ", 2) ||
        strncmp(d2.msg + n + 2, path, strlen(path)))
      continue;
    return rc_diag_fail(diag, st, "%s: cycle.per_gear.%s.%s (the model of target gear %s)",
                        o->where, rc_gear_names[gear], d2.msg + n + 2, rc_gear_names[gear]);
  }
  return rc_fail(diag, st, last, "cycle.per_gear.", rc_gear_names[gear],
                 "the model of target gear %s with its per_gear values is not valid: %s",
                 rc_gear_names[gear], d2.msg);
}

rc_status rc_check_cycle_models(const rc_cycle_spec *spec, const rc_param_set *set,
                                const rc_spread_set *spread, rc_diag *diag) {
  rc_status st = rc_cycle_check(spec, spread, diag);
  if (st != RC_OK) return st;
  /* each gear's model with its per_gear values, checked as at top level */
  rc_gear_check *g = malloc(sizeof *g);
  if (!g) return rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory checking per_gear");
  for (int gear = RC_GEAR_1; st == RC_OK && gear <= RC_GEAR_7; gear++)
    st = rc_cycle_check_gear(spec, set, spread, (rc_gear)gear, g, diag);
  free(g);
  return st;
}

/* the warnings of a loaded set to rc_params_warn_to's file (below) */
static void rc_warn_write(const rc_param_set *set, const rc_spread_set *sp);

rc_status rc_file_load_run(const char *path, const char *const *overrides, int n_overrides,
                           rc_param_set *set, rc_spread_set *spread, rc_diag *diag) {
  rc_status st = rc_params_load(path, overrides, n_overrides, set, diag);
  if (st == RC_OK) st = rc_check_physics(set, NULL, diag);
  if (st == RC_OK) st = rc_spread_load(path, overrides, n_overrides, set, spread, diag);
  if (st == RC_OK) st = rc_check_physics(set, spread, diag);
  if (st == RC_OK) rc_warn_write(set, spread);
  return st;
}

/* (rc_tune_spec.h) the point's mode, and its own tune: section valid with the
 * tuned file's tunables and bounds; what is wrong in it names its own line */
rc_status rc_tune_spec_check_point(const rc_tune_spec *spec, int k, const rc_param_set *set,
                                   const rc_param_set *pset, rc_diag *diag) {
  const rc_tune_point *p = &spec->pts[k];
  char where[600], key[160];
  snprintf(where, sizeof where, "%s:%d", p->file, p->line);
  snprintf(key, sizeof key, "points.%s.file", p->name);
  if (pset->p.mode != set->p.mode)
    return rc_fail(diag, RC_ERR_VALUE, where, "tune.", key,
                   "%s has controller.mode: %s, the tuned file %s; expected one controller mode "
                   "for one calibration",
                   p->path, rc_mode_names[pset->p.mode], rc_mode_names[set->p.mode]);
  /* its own tune: section, if any, must be valid and tune the same keys within
   * the same bounds; what is wrong in it is blamed on its own line */
  rc_tune_spec *other = malloc(sizeof *other);
  if (!other) return RC_ERR_NOMEM;
  rc_diag od = {{0}};
  rc_status st = rc_tune_spec_read(p->path, other, &od);
  if (st == RC_ERR_MISSING && other->section_where[0] == '\0') {
    st = RC_OK; /* no tune: section: nothing to compare */
  } else if (st != RC_OK) {
    /* the one diagnostic writer: a message too long for diag keeps its end,
     * its longest words (paths) shortened in the middle */
    rc_diag_fail(diag, st, "%s (operating point %s, named at %s)", od.msg, p->name, where);
  } else {
    int i = 0;
    while (i < spec->n && i < other->n && other->t[i].id == spec->t[i].id &&
           other->t[i].lower == spec->t[i].lower && other->t[i].upper == spec->t[i].upper)
      i++;
    if (i < spec->n || i < other->n) {
      char at[600], okey[200];
      const rc_tunable *t = i < other->n ? &other->t[i] : NULL;
      if (t) {
        snprintf(at, sizeof at, "%s:%d", t->file, t->line);
        snprintf(okey, sizeof okey, "tunables.%s", rc_param_infos[t->id].path);
      } else {
        snprintf(at, sizeof at, "%s", other->section_where);
        snprintf(okey, sizeof okey, "tunables");
      }
      const rc_tunable *u = i < spec->n ? &spec->t[i] : NULL;
      char want[700] = "no more tunables";
      if (u)
        snprintf(want, sizeof want, "%s in [%.15g, %.15g] as %s:%d", rc_param_infos[u->id].path,
                 u->lower, u->upper, u->file, u->line);
      if (t)
        st = rc_fail(diag, RC_ERR_VALUE, at, "tune.", okey,
                     "[%.15g, %.15g] in operating point %s (named at %s), another tunable or "
                     "bound than the tuned file's; expected %s (one shared calibration) or no "
                     "tune: section",
                     t->lower, t->upper, p->name, where, want);
      else
        st = rc_fail(diag, RC_ERR_VALUE, at, "tune.", okey,
                     "operating point %s (named at %s) tunes fewer keys than the tuned file; "
                     "expected %s (one shared calibration) or no tune: section",
                     p->name, where, want);
    }
  }
  free(other);
  return st;
}

/* true when a message starts with a location "FILE:LINE: " */
static bool rc_has_location(const char *msg) {
  const char *c = strchr(msg, ':');
  while (c && c[1] >= '0' && c[1] <= '9') {
    const char *d = c + 1;
    while (*d >= '0' && *d <= '9') d++;
    if (d[0] == ':' && d[1] == ' ') return c > msg;
    c = strchr(c + 1, ':');
  }
  return false;
}

/* diag's message about a point's files with the point named after it: "<msg>
 * (operating point NAME, named at FILE:LINE: tune.points.NAME.file)", blamed on
 * the line in the point's files it names; a message without a location (a read
 * error) gets the including file's location in front */
static void rc_point_blame(const rc_tune_point *p, rc_diag *diag) {
  char msg[sizeof diag->msg];
  memcpy(msg, diag->msg, sizeof msg);
  msg[sizeof msg - 1] = '\0';
  /* rc_diag_fail: what does not fit is shortened in its longest words (paths),
   * never cut off at the end */
  if (rc_has_location(msg))
    rc_diag_fail(diag, RC_OK, "%s (operating point %s, named at %s:%d: tune.points.%s.file)", msg,
                 p->name, p->file, p->line, p->name);
  else
    rc_diag_fail(diag, RC_OK, "%s:%d: tune.points.%s.file: %s: %s", p->file, p->line, p->name,
                 p->path, msg);
}

rc_status rc_tune_point_load(const rc_tune_spec *spec, int k, const rc_param_set *set,
                             rc_param_set *pset, rc_spread_set *pspread, rc_diag *diag) {
  const rc_tune_point *p = &spec->pts[k];
  rc_status st = rc_file_load_run(p->path, NULL, 0, pset, pspread, diag);
  if (st != RC_OK) {
    rc_point_blame(p, diag);
    return st;
  }
  if (st == RC_OK) st = rc_tune_spec_check_point(spec, k, set, pset, diag);
  if (st != RC_OK) return st;
  /* a tunable also spread at a point would not be the shared calibration */
  for (int i = 0; i < spec->n; i++)
    for (int s = 0; s < pspread->n; s++)
      if (pspread->s[s].id == spec->t[i].id) {
        int w = snprintf(diag->msg, sizeof diag->msg,
                         "%s:%d: tune.points.%s.file: %s spreads the tunable %s (%s:%d); "
                         "expected a key that is either tuned or spread",
                         p->file, p->line, p->name, p->path, rc_param_infos[spec->t[i].id].path,
                         pspread->s[s].file, pspread->s[s].line);
        (void)w;
        return RC_ERR_VALUE;
      }
  return RC_OK;
}

rc_status rc_params_check_file(const char *path, const char *const *overrides, int n_overrides,
                               rc_file_check *out, rc_diag *diag) {
  memset(out, 0, sizeof *out);
  diag->msg[0] = '\0';
  rc_status st = rc_file_load_run(path, overrides, n_overrides, &out->set, &out->spread, diag);
  if (st == RC_OK) st = rc_model_build(&out->set.p, &out->model, diag);
  if (st == RC_OK) st = rc_check_sampling(&out->set, diag);
  if (st == RC_OK) st = rc_has_tune(path, &out->has_tune, diag);
  if (st == RC_OK && out->has_tune) st = rc_tune_spec_read(path, &out->tune, diag);
  if (st == RC_OK && out->has_tune)
    st = rc_tune_spec_resolve(&out->tune, &out->set, &out->spread, diag);
  if (st == RC_OK) st = rc_cycle_has(path, &out->has_cycle, diag);
  if (st == RC_OK && out->has_cycle) st = rc_check_cycle(path, out, diag);
  if (st == RC_OK) diag->msg[0] = '\0';
  return st;
}

/* ---- warnings (rc_check.h) ---- */

/* add a warning about key: "WHERE: KEY: what" */
static void rc_warn_add(rc_param_warnings *out, const char *where, const char *key,
                        const char *fmt, ...) RC_PRINTF_(4, 5);
static void rc_warn_add(rc_param_warnings *out, const char *where, const char *key,
                        const char *fmt, ...) {
  if (out->n >= RC_PARAM_WARNINGS_MAX) return;
  rc_param_warning *w = &out->w[out->n++];
  char what[1200];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(what, sizeof what, fmt, ap);
  va_end(ap);
  snprintf(w->key, sizeof w->key, "%s", key);
  snprintf(w->text, sizeof w->text, "%s: %s: %s", where, key, what);
}

/* a share in percent as a reader takes it: 3 digits ("50 %", "2.28 %") */
static const char *rc_share_text(double share, char *buf, size_t size) {
  snprintf(buf, size, "%.3g %%", 100.0 * share);
  return buf;
}

/* p_max above the valve table's top (model.md 7: p_valve from the table, capped
 * at p_max): the value and each spread of it reaching above the top */
static void rc_warn_line_pressure(const rc_param_set *set, const rc_spread_set *sp,
                                  rc_param_warnings *out) {
  const rc_params *p = &set->p;
  if (p->table_p.n < 1) return;
  double top = p->table_p.v[0];
  for (int k = 1; k < p->table_p.n; k++) top = fmax(top, p->table_p.v[k]);
  char where[604], t_at[604], share[32];
  rc_param_where(set, RC_P_table_p, t_at, sizeof t_at);
  const double F = top * p->A_piston;
  if (p->p_max > top)
    rc_warn_add(out, rc_param_where(set, RC_P_p_max, where, sizeof where),
                rc_param_infos[RC_P_p_max].path,
                "%.6g bar is above the valve table's largest pressure, %.6g bar (max of "
                "actuator.table_p, %s): the pressure is the table's, capped at p_max (model.md "
                "7), so the force stays at %.6g N (%.6g bar on A_piston %.6g cm^2); to raise it "
                "scale actuator.table_p",
                p->p_max / 1e5, top / 1e5, t_at, F, top / 1e5, p->A_piston * 1e4);
  for (int j = 0; sp && j < sp->n; j++) {
    const rc_spread *s = &sp->s[j];
    if (s->id != RC_P_p_max) continue;
    double lo, hi;
    rc_spread_reach(s, &lo, &hi);
    if (!(hi > top)) continue;
    double above = rc_spread_beyond(s, top, true);
    char key[128];
    snprintf(key, sizeof key, "spread.%s", s->path);
    rc_warn_add(out, rc_spread_where(s, where, sizeof where), key,
                "%s: %s of its samples lie above the valve table's largest pressure, %.6g bar "
                "(max of actuator.table_p, %s): there the force stays at %.6g N (the pressure "
                "is the table's, capped at p_max, model.md 7), so p_max's sensitivity is "
                "understated; to raise it scale actuator.table_p",
                s->text, rc_share_text(above, share, sizeof share), top / 1e5, t_at, F);
  }
}

/* the speeds' sign (model.md 1: positive in the running direction): a negative
 * w_cc or w_oc, or a trace that goes below 0, and a spread reaching below 0 */
static void rc_warn_speed_signs(const rc_param_set *set, const rc_spread_set *sp,
                                rc_param_warnings *out) {
  static const rc_param_id keys[] = {RC_P_w_cc, RC_P_w_oc};
  const rc_signal *sig[] = {&set->p.w_cc, &set->p.w_oc};
  const double rpm = 60.0 / (2.0 * RC_PI);
  const char *mirror =
      "the model's speeds are positive in the running direction (model.md 1): a negative one "
      "mirrors the shift, with plausible numbers (a data logger's sign convention or a typo?)";
  for (int k = 0; k < 2; k++) {
    const rc_signal *g = sig[k];
    const rc_signal *other = sig[1 - k];
    int first = -1;
    for (int i = 0; i < g->n && first < 0; i++)
      if (g->v[i] < 0) first = i;
    if (first < 0) continue;
    char where[604], opp[400] = "";
    rc_param_where(set, keys[k], where, sizeof where);
    /* opposite signs at t = 0: the open shaft turning against the closed one */
    double v0 = g->v[0], o0 = other->v[0];
    if (v0 * o0 < 0)
      snprintf(opp, sizeof opp, "; at t = 0 it is of the opposite sign of %s = %.6g rad/s (%.6g "
               "rpm)", rc_param_infos[keys[1 - k]].path, o0, o0 * rpm);
    if (g->n == 1)
      rc_warn_add(out, where, rc_param_infos[keys[k]].path, "%.6g rad/s (%.6g rpm) is negative%s: %s",
                  g->v[0], g->v[0] * rpm, opp, mirror);
    else
      rc_warn_add(out, where, rc_param_infos[keys[k]].path,
                  "the trace %s at t = %.6g s (%.6g rad/s, %.6g rpm)%s: %s",
                  first > 0 ? "crosses 0: it is negative" : "is negative from its first point",
                  g->t[first], g->v[first], g->v[first] * rpm, opp, mirror);
  }
  for (int j = 0; sp && j < sp->n; j++) {
    const rc_spread *s = &sp->s[j];
    if (s->id != RC_P_w_cc && s->id != RC_P_w_oc) continue;
    double lo, hi;
    rc_spread_reach(s, &lo, &hi);
    if (!(lo < 0)) continue;
    char where[604], key[128], share[32];
    snprintf(key, sizeof key, "spread.%s", s->path);
    rc_warn_add(out, rc_spread_where(s, where, sizeof where), key,
                "%s: %s of its samples are negative: %s", s->text,
                rc_share_text(rc_spread_beyond(s, 0.0, false), share, sizeof share), mirror);
  }
}

/* the set point offsets against the stroke (model.md 8.2): each controller
 * state steers towards a point of the sleeve's travel (x_ring, x_gear or x_in)
 * plus its offset; an offset as long as the whole stroke x_in or longer puts
 * the set point at or beyond an end of the travel [0, x_in], where the state's
 * PI only saturates: a warning, not a refusal (the tunables' range is the
 * SPEC's, +-0.1 m, and a tune may go there: review11b C3), with the mm hint of
 * an offset in mm written bare (0.05 read as 50 mm) */
static void rc_warn_set_points(const rc_param_set *set, const rc_spread_set *sp,
                               rc_param_warnings *out) {
  static const rc_param_id keys[] = {RC_P_dx1, RC_P_dx3, RC_P_dx4, RC_P_dx_ref};
  for (size_t k = 0; k < sizeof keys / sizeof keys[0]; k++) {
    const rc_param_id id = keys[k];
    for (int up = 1; up >= 0; up--) {
      const rc_spread *by = NULL, *by_x = NULL;
      const double v = rc_reach(set, sp, id, up, &by);
      const double x_in = rc_reach(set, sp, RC_P_x_in, false, &by_x);
      if (fabs(v) < x_in) continue;
      char where[700], hint[300], key[128];
      rc_units_mm_hint(hint, sizeof hint, v,
                       !by && fabs(v) >= RC_BARE_MM_MIN && fabs(v) / 1000.0 < x_in);
      if (by)
        rc_spread_where(by, where, sizeof where);
      else
        rc_param_where(set, id, where, sizeof where);
      snprintf(key, sizeof key, "%s%s", by ? "spread." : "", by ? by->path : rc_param_infos[id].path);
      rc_warn_add(out, where, key,
                  "set point offset %.6g mm %sis not shorter than the whole stroke x_in = "
                  "%.6g mm: the set point lies at or beyond an end of the sleeve's travel "
                  "[0, x_in], where the state's PI only saturates (shipped: 0.5 to 1 mm)%s",
                  v * 1e3, by ? "(the spread's reach) " : "", x_in * 1e3, hint);
      break;
    }
  }
}

void rc_params_warnings(const rc_param_set *set, const rc_spread_set *sp, rc_param_warnings *out) {
  out->n = 0;
  rc_warn_line_pressure(set, sp, out);
  rc_warn_speed_signs(set, sp, out);
  rc_warn_set_points(set, sp, out);
}

/* s as a JSON string */
static void rc_warn_json_string(FILE *out, const char *s) {
  fputc('"', out);
  for (const unsigned char *c = (const unsigned char *)s; *c; c++) {
    if (*c == '"' || *c == '\\')
      fprintf(out, "\\%c", *c);
    else if (*c < 0x20)
      fprintf(out, "\\u%04x", *c);
    else
      fputc(*c, out);
  }
  fputc('"', out);
}

void rc_params_warnings_json(FILE *out, const rc_param_warnings *w) {
  for (int k = 0; k < w->n; k++) {
    fputs(k ? ", {\"kind\": \"parameter\", \"key\": " : "{\"kind\": \"parameter\", \"key\": ", out);
    rc_warn_json_string(out, w->w[k].key);
    fputs(", \"message\": ", out);
    rc_warn_json_string(out, w->w[k].text);
    fputc('}', out);
  }
}

/* where rc_file_load_run writes: stderr unless told (rc_params_warn_to) */
static FILE *rc_warn_file;
static bool rc_warn_file_set;

void rc_params_warn_to(FILE *f) {
  rc_warn_file = f;
  rc_warn_file_set = true;
}

/* the warnings of a loaded set, one line each, to rc_params_warn_to's file */
static void rc_warn_write(const rc_param_set *set, const rc_spread_set *sp) {
  FILE *f = rc_warn_file_set ? rc_warn_file : stderr;
  if (!f) return;
  rc_param_warnings *w = malloc(sizeof *w);
  if (!w) return;
  rc_params_warnings(set, sp, w);
  for (int k = 0; k < w->n; k++) fprintf(f, "railcal: warning: %s\n", w->w[k].text);
  fflush(f);
  free(w);
}

/* the checks across keys that the ranges of single keys cannot say, and the
 * warnings: the end of docs/parameters.md (rc_params_internal.h) */
void rc_check_write_reference(FILE *out) {
  fputs(
      "\n## Checks across keys, and warnings\n\n"
      "Besides its range, every load (sim, batch, tune, cycle, `params check`) checks what\n"
      "the model needs of several keys together, for the value and for each spread at its\n"
      "reach (a normal's mean ± 6 sd, a lognormal's median·gsd^±6, a bounded one's ends),\n"
      "and refuses a set that fails with file:line: key, the limit and exit 2. The\n"
      "actuator force, the cone release, the clutch and cone oil films and the grooves\n"
      "are in docs/model.md (3.1, 3.2, 4.5). The controller's lengths and speed:\n\n"
      "- `controller.sigma_x`, `controller.q_x` < `synchronizer.x_in`: a position noise sd\n"
      "  or a resolution as large as the whole stroke leaves the controller unable to tell\n"
      "  neutral from engaged (x_in at its shortest spread).\n"

      "- |`controller.override.v_trig`| < v_max = sqrt(2 F_max x_in / M): the largest force\n"
      "  F_max = min(p_max, max table_p)·A_piston pushing the moved mass M = m_fork +\n"
      "  m_sleeve from rest over the whole stroke gives it at most F_max·x_in of kinetic\n"
      "  energy (Table 2: 560 N, 8 mm, 0.5 kg: 4.23 m/s; the spreads at their largest force\n"
      "  and stroke and lightest mass); a trigger at or above v_max fires on every sample\n"
      "  of INDEX (or, negative, never).\n\n"
      "A length from 0.01 m up (a number that reads as 10 um or more in mm), or a speed,\n"
      "written bare and refused here gets the hint\n"
      "`if you meant 0.05 mm, write \"0.05 mm\"` (`\"5 mm/s\"` for v_trig).\n\n"
      "Values the model accepts but that do not do what they seem to load with a warning\n"
      "line on stderr, `railcal: warning: FILE:LINE: KEY: ...` (the run goes on, exit 0):\n\n"
      "- `actuator.p_max` above the valve table's largest pressure, max of\n"
      "  `actuator.table_p` (8 bar shipped): the pressure is the table's, capped at p_max\n"
      "  (docs/model.md 7), so p_max can only lower the force; above the top the force\n"
      "  stays at max(table_p)·A_piston (560 N). To raise it, scale `actuator.table_p`. A\n"
      "  spread of p_max reaching above the top: the share of its samples there (exact for\n"
      "  uniform, from the normal cdf for normal, truncnormal and lognormal), whose\n"
      "  sensitivity indices are understated.\n"
      "- `scenario.w_cc` or `scenario.w_oc` negative (a constant, a point of a {t, v} trace,\n"
      "  or a spread's reach, with its share of negative samples); opposite signs at t = 0\n"
      "  are said in the negative one's line. The model's speeds are positive in the running\n"
      "  direction (docs/model.md 1): a negative one mirrors the shift and gives plausible\n"
      "  numbers. The ranges stay ±100 000 rad/s.\n"
      "- |`controller.presync.dx1`|, |`controller.unblock.dx3`|, |`controller.index.dx4`|,\n"
      "  |`controller.single_pi.dx_ref`| not shorter than `synchronizer.x_in` (a value or a\n"
      "  spread's reach): each state steers to a point of the travel (x_ring, x_gear or\n"
      "  x_in) plus its offset; an offset as long as the stroke puts the set point at or\n"
      "  beyond an end of the travel [0, x_in], where the state's PI only saturates. A\n"
      "  warning, not a refusal: these are tunables and their range is ±0.1 m; a bare\n"
      "  value from 0.01 gets the hint `if you meant 0.05 mm, write \"0.05 mm\"`.\n",
      out);
}

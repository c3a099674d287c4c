/* rc_model.c - what the engine needs of the constant model: alignment wrap and
 * piecewise-linear signals. The model is built in params/rc_compile.c. */
#include "core/rc_model.h"

#include <math.h>

#include "core/rc_phys.h"

double rc_wrap_z(const rc_model *m, double z) {
  return z - m->pitch * floor((z + m->pitch / 2.0) / m->pitch);
}

int rc_pwl_segment(const rc_pwl *s, double t) {
  int lo = 0, hi = s->n - 1;
  while (hi - lo > 1) {
    int mid = (lo + hi) / 2;
    if (s->t[mid] <= t)
      lo = mid;
    else
      hi = mid;
  }
  return lo;
}

double rc_pwl_value(const rc_pwl *s, double t) {
  if (s->n == 1 || t <= s->t[0]) return s->v[0];
  if (t >= s->t[s->n - 1]) return s->v[s->n - 1];
  int i = rc_pwl_segment(s, t);
  return rc_phys_pwl_lerp(t, s->t[i], s->t[i + 1] - s->t[i], s->v[i], s->v[i + 1] - s->v[i]);
}

double rc_pwl_slope(const rc_pwl *s, double t) {
  if (s->n == 1 || t < s->t[0] || t >= s->t[s->n - 1]) return 0.0;
  int i = rc_pwl_segment(s, t);
  return (s->v[i + 1] - s->v[i]) / (s->t[i + 1] - s->t[i]);
}

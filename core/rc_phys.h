/* rc_phys.h - the per-sample physics of core/rc_phys_expr.h for the scalar
 * `double` (names rc_phys_*): what rc_plant, rc_actuator, rc_controller and
 * rc_metrics compute, and the lane kernels compute on vectors (rc_vphys_* of
 * core/rc_vec.h) from the same text. */
#ifndef RC_PHYS_H
#define RC_PHYS_H

#include <math.h>

#define RC_T double
#define RC_M int
#define RC_F(name) rc_phys_##name
#define RC_K(c) ((double)(c))
#define RC_SEL(m, a, b) ((m) ? (a) : (b))
#define RC_AND(a, b) ((a) && (b))
#define RC_OR(a, b) ((a) || (b))
#define RC_NOT(a) (!(a))
#define RC_ABS(a) fabs(a)
#define RC_COPYSIGN(a, b) copysign((a), (b))
#include "core/rc_phys_expr.h"

#endif

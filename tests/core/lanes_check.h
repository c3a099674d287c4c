/* lanes_check.h - the lane tests' comparison of a lanes result with the scalar one, bit for bit. */
#ifndef RC_TEST_LANES_CHECK_H
#define RC_TEST_LANES_CHECK_H

#include <stdbool.h>
#include <string.h>

#include "core/rc_sim.h"

/* every field of rc_result the same, the doubles bit for bit (memcmp: -0 and
 * +0 differ, NaNs with the same bits agree) */
static inline bool rc_lanes_same_bits(const rc_result *a, const rc_result *b) {
  bool same = a->outcome == b->outcome && a->steps == b->steps &&
              a->n_stall_max == b->n_stall_max;
#define RC_SAME_(field, unit, text) same = same && !memcmp(&a->field, &b->field, sizeof(double));
  RC_RESULT_METRICS(RC_SAME_)
#undef RC_SAME_
  same = same && !memcmp(&a->t_command, &b->t_command, sizeof(double));
  same = same && !memcmp(&a->t_end, &b->t_end, sizeof(double));
  return same && !memcmp(&a->z, &b->z, sizeof(double));
}

/* the same double, bit for bit */
static inline bool rc_lanes_same_double(double a, double b) { return !memcmp(&a, &b, sizeof a); }

/* the run state the lane kernels carry, bit for bit (the plant's, actuator's
 * and controller's fields a kernel step reads or writes, the step count, the
 * held current and force); NULL or the name of the first field that differs */
static inline const char *rc_lanes_state_diff(const rc_data *a, const rc_data *b) {
  const rc_plant *p = &a->plant, *q = &b->plant;
  if (a->step != b->step) return "step";
  if (p->phase != q->phase) return "plant.phase";
  if (a->ctrl.state != b->ctrl.state) return "ctrl.state";
  if (a->ctrl.n_samples != b->ctrl.n_samples) return "ctrl.n_samples";
  if (a->ctrl_due != b->ctrl_due) return "ctrl_due";
#define RC_SAME_D_(x) \
  if (!rc_lanes_same_double(a->x, b->x)) return #x;
  RC_SAME_D_(plant.x) RC_SAME_D_(plant.v) RC_SAME_D_(plant.w_tg) RC_SAME_D_(plant.T_cone)
  RC_SAME_D_(plant.T_cd) RC_SAME_D_(act.p) RC_SAME_D_(act.I_last) RC_SAME_D_(act.p_last)
  RC_SAME_D_(I) RC_SAME_D_(F) RC_SAME_D_(ctrl.x_m) RC_SAME_D_(ctrl.x_m_prev)
  RC_SAME_D_(ctrl.v_est) RC_SAME_D_(ctrl.dw_m)
#undef RC_SAME_D_
  return NULL;
}

#endif

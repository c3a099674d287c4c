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

#endif

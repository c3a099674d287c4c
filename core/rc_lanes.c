/* rc_lanes.c - W runs in lock step, refilled as they end. */
#include "core/rc_lanes.h"

#include <stddef.h>

#define RC_ENGINE_NAME_(id, name) name,
static const char *const rc_engine_names[RC_ENGINE_COUNT_] = {RC_ENGINES(RC_ENGINE_NAME_)};
#undef RC_ENGINE_NAME_

const char *rc_engine_name(rc_engine e) {
  return (unsigned)e < RC_ENGINE_COUNT_ ? rc_engine_names[e] : "?";
}

int rc_engine_parse(const char *name) {
  for (int e = 0; e < RC_ENGINE_COUNT_; e++) {
    const char *a = rc_engine_names[e], *b = name;
    while (*a && *a == *b) a++, b++;
    if (!*a && !*b) return e;
  }
  return -1;
}

long rc_lanes_run(int w, rc_data *const *d, rc_lanes_next_fn next, rc_lanes_done_fn done,
                  void *user) {
  const rc_model *m[RC_LANES_MAX];
  uint64_t tag[RC_LANES_MAX];
  int live[RC_LANES_MAX]; /* the busy lanes, packed */
  int n = 0;
  long steps = 0;
  if (w > RC_LANES_MAX) w = RC_LANES_MAX;
  for (int l = 0; l < w; l++) {
    rc_inputs in;
    if (!next(user, l, &m[l], &in, &tag[l])) break;
    rc_sim_reset(m[l], &in, d[l]);
    live[n++] = l;
  }
  while (n > 0) {
    /* one round: every busy lane one step; their dependency chains overlap */
    for (int k = 0; k < n; k++) {
      int l = live[k];
      if (rc_sim_step(m[l], d[l], NULL) == RC_OUTCOME_NONE) continue;
      steps += d[l]->res.steps;
      done(user, l, tag[l], d[l]);
      rc_inputs in;
      if (next(user, l, &m[l], &in, &tag[l])) {
        rc_sim_reset(m[l], &in, d[l]);
      } else {
        live[k--] = live[--n]; /* the lane goes idle: close the gap */
      }
    }
  }
  return steps;
}

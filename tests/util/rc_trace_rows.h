/* rc_trace_rows.h - run a model through the public API (rc_run) with every
 * trace row kept, for tests that check the plant step by step or compare a
 * phase time with a closed form. One place to follow renames of the run API. */
#ifndef RC_TRACE_ROWS_H
#define RC_TRACE_ROWS_H

#include <stdlib.h>

#include "core/rc_sim.h"
#include "util/rc_test.h"

/* the kept rows (malloc'ed; free(rows.r)) */
typedef struct rc_rows {
  rc_trace_row *r;
  long n, cap;
} rc_rows;

static inline void rc_rows_keep(void *user, const rc_trace_row *row) {
  rc_rows *t = user;
  if (t->n == t->cap) {
    t->cap = t->cap ? 2 * t->cap : 4096;
    t->r = realloc(t->r, (size_t)t->cap * sizeof *t->r);
    assert_non_null(t->r);
  }
  t->r[t->n++] = *row;
}

/* run m at alignment z [m] (noise stream seed/sample), keeping the trace rows
 * (every solver.trace_every steps: set it to 1 for every step) */
static inline rc_result rc_rows_run(const rc_model *m, double z, uint64_t seed, uint64_t sample,
                                    rc_rows *t) {
  rc_data *d = calloc(1, sizeof *d);
  assert_non_null(d);
  *t = (rc_rows){0};
  rc_trace tr = {rc_rows_keep, t};
  rc_inputs in = {.z = z, .seed = seed, .sample = sample};
  rc_run(m, &in, d, &tr);
  rc_result r = d->res;
  free(d);
  return r;
}

/* index of the first row in phase ph (-1: none) */
static inline long rc_rows_first(const rc_rows *t, rc_phase ph) {
  for (long k = 0; k < t->n; k++)
    if (t->r[k].phase == ph) return k;
  return -1;
}

#endif

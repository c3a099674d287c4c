/* rc_blocking.h - the warning a sweep's results carry when the ring is assumed to
 * block (synchronizer.enforce_blocking: true) where blocking_safety says it could
 * not: one line for the terminal summary and the report, one object of the JSON
 * summary's "warnings" (docs/model.md, "The blocking assumption"). */
#ifndef RC_BLOCKING_H
#define RC_BLOCKING_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

/* how many of a sweep's samples have blocking_safety = T_c/T_I < 1 */
typedef enum { RC_BLOCKING_OK, RC_BLOCKING_SOME, RC_BLOCKING_ALL } rc_blocking_case;

/* from blocking_safety's statistics over the n samples that define it (min, max):
 * ALL when max < 1, SOME when min < 1 <= max, else (or n = 0) OK */
rc_blocking_case rc_blocking_classify(long n, double min, double max);

/* what the warning qualifies: a sweep's (or one run's) rates, a rare study's
 * failure probability over the runs of its levels, a drive cycle's failures per
 * event and per 1000 km over its events */
typedef enum { RC_BLOCKING_SWEEP, RC_BLOCKING_RARE, RC_BLOCKING_CYCLE } rc_blocking_of;

/* the warning (no line break) into buf when enforce_blocking is true and some or
 * all samples have blocking_safety < 1; NULL (buf untouched) when there is none */
const char *rc_blocking_warning(bool enforce_blocking, long n, double min, double max,
                                char *buf, size_t size);

/* the same warning worded for what `of` reports: the one builder of its text
 * (rc_blocking_warning is RC_BLOCKING_SWEEP); n counts runs (rare) or events
 * (cycle) there */
const char *rc_blocking_warning_of(rc_blocking_of of, bool enforce_blocking, long n, double min,
                                   double max, char *buf, size_t size);

/* the same warning as one JSON object, {"kind": "blocking_assumption",
 * "samples": "all" | "some", "n": n, "samples_below_1": n (only for "all": for
 * "some" the count is not known from min and max), "min", "max", "message": the
 * line without "warning: "}, written to out when rc_blocking_warning gives one;
 * false (nothing written) otherwise */
bool rc_blocking_json(bool enforce_blocking, long n, double min, double max, FILE *out);
/* the same for what `of` reports (its message rc_blocking_warning_of's) */
bool rc_blocking_json_of(rc_blocking_of of, bool enforce_blocking, long n, double min, double max,
                         FILE *out);

/* blocking_safety over a study's runs: how many define it, their min and max
 * (n = 0: none; min, max NaN) */
typedef struct rc_blocking_range {
  long n;
  double min, max; /* [-] */
} rc_blocking_range;

/* an empty range, and one value into it (NaN is skipped: the run never had a P2
 * step with F > 0) */
rc_blocking_range rc_blocking_range_empty(void);
void rc_blocking_range_add(rc_blocking_range *r, double blocking_safety);
/* r += u */
void rc_blocking_range_join(rc_blocking_range *r, const rc_blocking_range *u);

/* enforce_blocking: true in a stored parameter dump (a store's params_dump);
 * false when the key is missing or false */
bool rc_blocking_enforced(const char *params_dump);

#endif

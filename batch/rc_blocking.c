/* rc_blocking.c - the blocking-assumption warning of a study's results */
#include "batch/rc_blocking.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "results/rc_json.h"

rc_blocking_case rc_blocking_classify(long n, double min, double max) {
  if (n <= 0 || !(min < 1.0)) return RC_BLOCKING_OK;
  return max < 1.0 ? RC_BLOCKING_ALL : RC_BLOCKING_SOME;
}

const char *rc_blocking_warning_of(rc_blocking_of of, bool enforce_blocking, long n, double min,
                                   double max, char *buf, size_t size) {
  rc_blocking_case c = rc_blocking_classify(n, min, max);
  if (!enforce_blocking || c == RC_BLOCKING_OK || size == 0) return NULL;
  /* what was counted, and what the warning qualifies */
  const char *unit = of == RC_BLOCKING_RARE ? "runs of the levels"
                     : of == RC_BLOCKING_CYCLE ? "events"
                                               : "samples";
  const char *what = of == RC_BLOCKING_RARE
                         ? "; p above is the failure probability of a ring that holds and "
                           "counts no such clash"
                     : of == RC_BLOCKING_CYCLE
                         ? "; the failures per event and per 1000 km above are those of a ring "
                           "that holds and count no such clash"
                         : "";
  /* one run (sim): its value; a study: how many and the range */
  char who[96];
  if (n == 1 && of == RC_BLOCKING_SWEEP)
    snprintf(who, sizeof who, "= %.4g < 1 in this run", min);
  else if (n == 1)
    snprintf(who, sizeof who, "= %.4g < 1 in the one %s", min,
             of == RC_BLOCKING_RARE ? "run of the levels" : "event");
  else if (c == RC_BLOCKING_ALL)
    snprintf(who, sizeof who, "< 1 in all %ld %s (%.4g .. %.4g)", n, unit, min, max);
  else
    snprintf(who, sizeof who, "< 1 in some of %ld %s (%.4g .. %.4g)", n, unit, min, max);
  snprintf(buf, size,
           "warning: blocking_safety T_c/T_I %s: there the ring "
           "cannot block, only synchronizer.enforce_blocking: true assumes it does (false: "
           "EARLY_UNBLOCK, a clash)%s; see docs/model.md \"The blocking assumption\"",
           who, what);
  return buf;
}

const char *rc_blocking_warning(bool enforce_blocking, long n, double min, double max,
                                char *buf, size_t size) {
  return rc_blocking_warning_of(RC_BLOCKING_SWEEP, enforce_blocking, n, min, max, buf, size);
}

bool rc_blocking_json_of(rc_blocking_of of, bool enforce_blocking, long n, double min, double max,
                         FILE *out) {
  char text[512];
  const char *w = rc_blocking_warning_of(of, enforce_blocking, n, min, max, text, sizeof text);
  if (!w) return false;
  bool all = rc_blocking_classify(n, min, max) == RC_BLOCKING_ALL;
  fprintf(out, "{\"kind\": \"blocking_assumption\", \"samples\": \"%s\", \"n\": %ld",
          all ? "all" : "some", n);
  if (all) fprintf(out, ", \"samples_below_1\": %ld", n);
  fputs(", \"min\": ", out);
  rc_json_number(out, min);
  fputs(", \"max\": ", out);
  rc_json_number(out, max);
  fputs(", \"message\": ", out);
  /* the line without its "warning: " */
  rc_json_string(out, strncmp(w, "warning: ", 9) == 0 ? w + 9 : w);
  fputc('}', out);
  return true;
}

bool rc_blocking_json(bool enforce_blocking, long n, double min, double max, FILE *out) {
  return rc_blocking_json_of(RC_BLOCKING_SWEEP, enforce_blocking, n, min, max, out);
}

rc_blocking_range rc_blocking_range_empty(void) {
  return (rc_blocking_range){0, NAN, NAN};
}

void rc_blocking_range_add(rc_blocking_range *r, double blocking_safety) {
  if (isnan(blocking_safety)) return;
  if (r->n == 0 || blocking_safety < r->min) r->min = blocking_safety;
  if (r->n == 0 || blocking_safety > r->max) r->max = blocking_safety;
  r->n++;
}

void rc_blocking_range_join(rc_blocking_range *r, const rc_blocking_range *u) {
  if (u->n == 0) return;
  if (r->n == 0 || u->min < r->min) r->min = u->min;
  if (r->n == 0 || u->max > r->max) r->max = u->max;
  r->n += u->n;
}

bool rc_blocking_enforced(const char *dump) {
  static const char key[] = "enforce_blocking";
  const size_t kn = sizeof key - 1;
  for (const char *l = dump; l && *l;) {
    size_t n = strcspn(l, "\n"), i = strspn(l, " ");
    if (i < n && n - i > kn && strncmp(l + i, key, kn) == 0 && l[i + kn] == ':')
      return strncmp(l + i + kn + 1, " true", 5) == 0;
    l += n + (l[n] == '\n');
  }
  return false;
}

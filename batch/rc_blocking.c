/* rc_blocking.c - the blocking-assumption warning of a sweep's results */
#include "batch/rc_blocking.h"

#include <stdio.h>
#include <string.h>

#include "results/rc_json.h"

rc_blocking_case rc_blocking_classify(long n, double min, double max) {
  if (n <= 0 || !(min < 1.0)) return RC_BLOCKING_OK;
  return max < 1.0 ? RC_BLOCKING_ALL : RC_BLOCKING_SOME;
}

const char *rc_blocking_warning(bool enforce_blocking, long n, double min, double max,
                                char *buf, size_t size) {
  rc_blocking_case c = rc_blocking_classify(n, min, max);
  if (!enforce_blocking || c == RC_BLOCKING_OK || size == 0) return NULL;
  /* one run (sim): its value; a sweep: how many and the range */
  char who[96];
  if (n == 1)
    snprintf(who, sizeof who, "= %.4g < 1 in this run", min);
  else if (c == RC_BLOCKING_ALL)
    snprintf(who, sizeof who, "< 1 in all %ld samples (%.4g .. %.4g)", n, min, max);
  else
    snprintf(who, sizeof who, "< 1 in some of %ld samples (%.4g .. %.4g)", n, min, max);
  snprintf(buf, size,
           "warning: blocking_safety T_c/T_I %s: there the ring "
           "cannot block, only synchronizer.enforce_blocking: true assumes it does (false: "
           "EARLY_UNBLOCK, a clash); see docs/model.md \"The blocking assumption\"",
           who);
  return buf;
}

bool rc_blocking_json(bool enforce_blocking, long n, double min, double max, FILE *out) {
  char text[400];
  const char *w = rc_blocking_warning(enforce_blocking, n, min, max, text, sizeof text);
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

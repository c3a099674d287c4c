/* rc_json.h - JSON output: numbers exact (%.17g), NaN and infinities as null,
 * strings escaped. Used by every --json output and the summaries. */
#ifndef RC_JSON_H
#define RC_JSON_H

#include <stddef.h>
#include <stdio.h>

#include "core/rc_sim.h"

/* a number with %.17g, or null when it is not finite */
void rc_json_number(FILE *out, double v);

/* the shortest decimal that reads back (strtod) to the same double v: "0.8",
 * not "0.80000000000000004" (%.1g .. %.17g, the first that round-trips); "nan",
 * "inf" or "-inf" when v is not finite. buf holds at least 32 bytes */
void rc_fmt_shortest(char *buf, size_t size, double v);

/* a string in quotes, with " \\ and control characters escaped */
void rc_json_string(FILE *out, const char *s);

/* one run's result as a JSON object with the SPEC keys (outcome, then every
 * metric of RC_RESULT_METRICS), and a line break */
void rc_json_result(FILE *out, const rc_result *r);

#endif

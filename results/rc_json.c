/* rc_json.c - JSON numbers, strings and one run's result. */
#include "results/rc_json.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void rc_json_number(FILE *out, double v) {
  if (isfinite(v))
    fprintf(out, "%.17g", v);
  else
    fputs("null", out);
}

void rc_fmt_shortest(char *buf, size_t size, double v) {
  if (!buf || size == 0) return; /* no room: nothing to write (snprintf(NULL, n > 0) is undefined) */
  if (!isfinite(v)) {
    snprintf(buf, size, "%s", isnan(v) ? "nan" : v > 0 ? "inf" : "-inf");
    return;
  }
  int p = 1;
  for (; p < 17; p++) {
    snprintf(buf, size, "%.*g", p, v);
    if (strtod(buf, NULL) == v) break;
  }
  snprintf(buf, size, "%.*g", p, v);
  /* plain notation for everyday magnitudes: 250, not 2.5e+02 */
  const char *e = strchr(buf, 'e');
  if (e) {
    int ex = atoi(e + 1);
    if (ex >= -5 && ex < 17) {
      char fixed[64];
      snprintf(fixed, sizeof fixed, "%.*f", p - 1 - ex > 0 ? p - 1 - ex : 0, v);
      if (strtod(fixed, NULL) == v) snprintf(buf, size, "%s", fixed);
    }
  }
}

void rc_json_string(FILE *out, const char *s) {
  fputc('"', out);
  for (; *s; s++) {
    unsigned char ch = (unsigned char)*s;
    if (ch == '"' || ch == '\\')
      fprintf(out, "\\%c", ch);
    else if (ch < 0x20)
      fprintf(out, "\\u%04x", ch);
    else
      fputc(ch, out);
  }
  fputc('"', out);
}


void rc_json_result(FILE *out, const rc_result *r) {
  fputs("{\"outcome\": ", out);
  rc_json_string(out, rc_outcome_name(r->outcome));
#define RC_JSON_METRIC_(name, unit, help) \
  fputs(", \"" #name "\": ", out);        \
  rc_json_number(out, r->name);
  RC_RESULT_METRICS(RC_JSON_METRIC_)
#undef RC_JSON_METRIC_
  fputs("}\n", out);
}

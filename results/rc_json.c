/* rc_json.c - JSON numbers, strings and one run's result. */
#include "results/rc_json.h"

#include <math.h>

void rc_json_number(FILE *out, double v) {
  if (isfinite(v))
    fprintf(out, "%.17g", v);
  else
    fputs("null", out);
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

/* rc_percent.h - the one way railcal prints a rate as a percentage, with its interval. */
#ifndef RC_PERCENT_H
#define RC_PERCENT_H

#include <stddef.h>

/* room for one number of a percentage ("0.00250", "3.00e-7", "100") */
#define RC_PCT_LEN 32

/* a rate and its interval as text: the numbers of the percentages, no unit */
typedef struct {
  char est[RC_PCT_LEN]; /* the estimate, 3 significant digits */
  char lo[RC_PCT_LEN];  /* the lower bound, at the estimate's decimal place */
  char hi[RC_PCT_LEN];  /* the upper bound, at the estimate's decimal place */
} rc_pct_text;

/* the rule (docs/batch.md "How rates are printed"): 100 * rate to 3 significant
 * digits (12.5, 0.0700, 0.00250, 100); below 0.001 % after rounding, exponent form
 * (3.00e-7); exactly 0 prints 0; not finite prints an en dash */
void rc_pct_number(double rate, char *buf, size_t size);

/* the same followed by " %": "0.0700 %" */
void rc_pct_format(double rate, char *buf, size_t size);

/* rate with its interval [lo, hi]: the bounds at the estimate's decimal place
 * (more places only where a bound would read as the estimate or as 0 without
 * being either); an estimate of 0 or in exponent form: each bound by itself */
rc_pct_text rc_pct_interval(double rate, double lo, double hi);

#endif

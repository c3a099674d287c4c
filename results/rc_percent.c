/* rc_percent.c - the one way railcal prints a rate as a percentage, with its interval. */
#include "results/rc_percent.h"

#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* the smallest percentage printed in decimals is 10^RC_PCT_MIN_EXP %; the most
 * decimals a bound gets */
#define RC_PCT_MIN_EXP (-3)
#define RC_PCT_MAX_PLACES 9

static const char rc_pct_dash[] = "\xe2\x80\x93";

/* the decimal exponent of |v| after rounding to 3 significant digits (0.099951
 * gives -1: it rounds to 0.100) */
static int rc_pct_exp10(double v) {
  char e[32];
  snprintf(e, sizeof e, "%.2e", fabs(v));
  const char *x = strchr(e, 'e');
  return x ? atoi(x + 1) : 0;
}

/* the decimal places of a percentage: those of 3 significant digits of pct, or
 * above 50 % of its complement 100 - pct (99.975 % -> 99.9750, as 0.0250 %);
 * -1: exponent form (below 10^RC_PCT_MIN_EXP %) */
static int rc_pct_places(double pct) {
  if (pct > 50.0) {
    double q = 100.0 - pct;
    int dec = q > 0.0 ? 2 - rc_pct_exp10(q) : 0;
    return dec < 0 ? 0 : dec > RC_PCT_MAX_PLACES ? RC_PCT_MAX_PLACES : dec;
  }
  int ex = rc_pct_exp10(pct);
  if (ex < RC_PCT_MIN_EXP) return -1;
  return ex >= 2 ? 0 : 2 - ex;
}

/* 3.00e-07 -> 3.00e-7: no plus sign, no leading zeros in the exponent. "%.2e"
 * of a double prints at most 10 characters ("-1.80e+308"), so e holds it and
 * the result ("-1.80e308") fits in 11 bytes, a third of RC_PCT_LEN */
static void rc_pct_exponent(double pct, char *buf, size_t size) {
  char e[16];
  snprintf(e, sizeof e, "%.2e", pct);
  char *x = strchr(e, 'e');
  const long ex = x ? strtol(x + 1, NULL, 10) : 0;
  /* a double's decimal exponent is within +-324: anything else is not %.2e's */
  if (!x || ex < -999 || ex > 999) {
    snprintf(buf, size, "%s", e);
    return;
  }
  *x = '\0';
  snprintf(buf, size, "%se%d", e, (int)ex);
}

void rc_pct_number(double rate, char *buf, size_t size) {
  if (!isfinite(rate)) {
    snprintf(buf, size, "%s", rc_pct_dash);
    return;
  }
  if (rate == 0.0) {
    snprintf(buf, size, "0");
    return;
  }
  double pct = 100.0 * rate;
  int dec = rc_pct_places(pct);
  if (dec < 0)
    rc_pct_exponent(pct, buf, size);
  else
    snprintf(buf, size, "%.*f", dec, pct);
}

void rc_pct_format(double rate, char *buf, size_t size) {
  char n[RC_PCT_LEN];
  rc_pct_number(rate, n, sizeof n);
  if (isfinite(rate))
    snprintf(buf, size, "%s %%", n);
  else
    snprintf(buf, size, "%s", n);
}

/* true when a decimal string has no digit but 0 */
static bool rc_pct_reads_zero(const char *s) {
  for (; *s; s++)
    if (*s >= '1' && *s <= '9') return false;
  return true;
}

/* one bound at the estimate's decimal place dec, with more places where it
 * would read as the estimate or as 0 without being either */
static void rc_pct_bound(double b, double rate, int dec, char *buf, size_t size) {
  if (!isfinite(b) || b == 0.0 || dec < 0 || rate == 0.0 || !isfinite(rate)) {
    rc_pct_number(b, buf, size);
    return;
  }
  for (int d = dec; d <= RC_PCT_MAX_PLACES; d++) {
    char e[RC_PCT_LEN];
    snprintf(buf, size, "%.*f", d, 100.0 * b);
    snprintf(e, sizeof e, "%.*f", d, 100.0 * rate);
    bool as_est = b != rate && strcmp(buf, e) == 0;
    if (!as_est && !rc_pct_reads_zero(buf)) return;
  }
}

rc_pct_text rc_pct_interval(double rate, double lo, double hi) {
  rc_pct_text t;
  rc_pct_number(rate, t.est, sizeof t.est);
  int dec = isfinite(rate) && rate != 0.0 ? rc_pct_places(100.0 * rate) : -1;
  rc_pct_bound(lo, rate, dec, t.lo, sizeof t.lo);
  rc_pct_bound(hi, rate, dec, t.hi, sizeof t.hi);
  return t;
}

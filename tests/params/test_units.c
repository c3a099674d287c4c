/* test_units.c - unit parsing and conversion (params/rc_units.c). */
#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "params/rc_units.h"
#include "util/rc_test.h"

/* one relative tolerance for conversions that are not exact by construction */
#define RC_UNIT_RTOL 1e-15

/* parse text for a key documented in unit, expecting success */
static double parse_ok(const char *text, const char *unit) {
  char err[1024] = "";
  double v = -12345;
  rc_status st = rc_units_parse(text, unit, &v, err, sizeof err);
  if (st != RC_OK) print_error("\"%s\" in %s: %s\n", text, unit, err);
  assert_int_equal(st, RC_OK);
  return v;
}

/* parse text expecting status, with needle in the message */
static void parse_fails(const char *text, const char *unit, rc_status want, const char *needle) {
  char err[1024] = "";
  double v = 0;
  rc_status st = rc_units_parse(text, unit, &v, err, sizeof err);
  if (st != want || !strstr(err, needle))
    print_error("\"%s\" in %s: status %d, message \"%s\"; wanted %d with \"%s\"\n", text, unit, st,
                err, want, needle);
  assert_int_equal(st, want);
  assert_non_null(strstr(err, needle));
}

/* the documented unit itself, and bare numbers, are taken bit for bit */
static void test_exact_same_unit(void **state) {
  (void)state;
  assert_true(parse_ok("10 mm", "mm") == 10.0);
  assert_true(parse_ok("10", "mm") == 10.0);
  assert_true(parse_ok("4 deg", "deg") == 4.0);
  assert_true(parse_ok("0.07221 Pa s", "Pa s") == 0.07221);
  assert_true(parse_ok("0.07221 Pa*s", "Pa s") == 0.07221);
  assert_true(parse_ok("1.0e-5 s", "s") == 1.0e-5);
  assert_true(parse_ok("0.0023 kg m^2", "kg m^2") == 0.0023);
  assert_true(parse_ok("0.0023 kg m2", "kg m^2") == 0.0023);
  assert_true(parse_ok("0.0023 kg*m^2", "kg m^2") == 0.0023);
  assert_true(parse_ok("0.0023 kg m\xc2\xb2", "kg m^2") == 0.0023);
  assert_true(parse_ok("0.5 N m", "N m") == 0.5);
  assert_true(parse_ok("0.5 Nm", "N m") == 0.5);
  assert_true(parse_ok("0.5 N*m", "N m") == 0.5);
  assert_true(parse_ok("0.5 N m s", "N m s") == 0.5);
  assert_true(parse_ok("3 N s/m", "N s/m") == 3.0);
  assert_true(parse_ok("2000 A/(m s)", "A/(m s)") == 2000.0);
  assert_true(parse_ok("2000 A / (m*s)", "A/(m s)") == 2000.0);
  assert_true(parse_ok("-2.5e-3", "m") == -2.5e-3);
  assert_true(parse_ok("  +7.0e-4  ", "m^2") == 7.0e-4);
  assert_true(parse_ok(".5", "-") == 0.5);
  assert_true(parse_ok("3", "steps") == 3.0);
}

/* a factor that is a whole number or its inverse rounds once, like the literal */
static void test_exact_decimal_factors(void **state) {
  (void)state;
  assert_true(parse_ok("2.5 mm", "m") == 2.5e-3);
  assert_true(parse_ok("2.5mm", "m") == 2.5e-3);
  assert_true(parse_ok("1 cm", "mm") == 10.0);
  assert_true(parse_ok("0.01 m", "mm") == 10.0);
  assert_true(parse_ok("0.5e-3 m", "mm") == 0.5);
  assert_true(parse_ok("1000 um", "mm") == 1.0);
  assert_true(parse_ok("1 \xc2\xb5m", "m") == 1e-6);
  assert_true(parse_ok("1 \xce\xbcm", "m") == 1e-6);
  assert_true(parse_ok("8 bar", "Pa") == 8e5);
  assert_true(parse_ok("800 mbar", "Pa") == 8e4);
  assert_true(parse_ok("800 kPa", "Pa") == 8e5);
  assert_true(parse_ok("0.8 MPa", "Pa") == 0.8e6);
  assert_true(parse_ok("3 ms", "s") == 3e-3);
  assert_true(parse_ok("10 us", "s") == 1e-5);
  assert_true(parse_ok("500 g", "kg") == 0.5);
  assert_true(parse_ok("2 kN", "N") == 2000.0);
  assert_true(parse_ok("500 mA", "A") == 0.5);
  assert_true(parse_ok("700 mm^2", "m^2") == 7e-4);
  assert_true(parse_ok("700 mm2", "m^2") == 7e-4);
  assert_true(parse_ok("7 cm^2", "m^2") == 7e-4);
  assert_true(parse_ok("31.5 mPa s", "Pa s") == 0.0315);
  assert_true(parse_ok("31.5 cP", "Pa s") == 0.0315);
  assert_true(parse_ok("5 mm/s", "m/s") == 5e-3);
  assert_true(parse_ok("2 N/mm", "N/m") == 2000.0);
  assert_true(parse_ok("0.15 A/mm", "A/m") == 0.15 * 1000);
  assert_true(parse_ok("2 A/(mm s)", "A/(m s)") == 2000.0);
}

/* angular conversions: one multiplication and one division, computed once */
static void test_angular_factors(void **state) {
  (void)state;
  assert_true(parse_ok("2000 rpm", "rad/s") == 2000 * 2 * RC_PI / 60);
  assert_true(parse_ok("2000 1/min", "rad/s") == 2000 * 2 * RC_PI / 60);
  assert_true(parse_ok("1400 rpm", "rad/s") == 1400 * 2 * RC_PI / 60);
  assert_true(parse_ok("180 deg/s", "rad/s") == 180 * RC_PI / 180);
  assert_rel(parse_ok("1 rad", "deg"), 57.295779513082323, RC_UNIT_RTOL);
  assert_rel(parse_ok("0.1396263401595464 rad", "deg"), 8.0, 1e-14);
  assert_true(parse_ok("45 \xc2\xb0", "deg") == 45.0);
}

/* documented values to SI for the model */
static void test_to_si(void **state) {
  (void)state;
  assert_true(rc_units_to_si(10.0, "mm") == 0.01);
  assert_true(rc_units_to_si(1.2, "mm") == 1.2e-3);
  assert_rel(rc_units_to_si(45.0, "deg"), RC_PI / 4, RC_UNIT_RTOL);
  assert_true(rc_units_to_si(0.3, "kg") == 0.3);
  assert_true(rc_units_to_si(7.0, "-") == 7.0);
}

/* temperature is affine: K = degC + 273.15, applied once; a difference has no
 * offset. 313.15 and 273.15 share one binade (ulp 2^-44) and differ by 40, a
 * multiple of it, so 313.15 - 273.15 is exactly 40 in doubles. */
static void test_temperature(void **state) {
  (void)state;
  char err[1024] = "";
  double v = 0;
  assert_true(parse_ok("40", "degC") == 40.0);
  assert_true(parse_ok("40 degC", "degC") == 40.0);
  assert_true(parse_ok("40 \xc2\xb0" "C", "degC") == 40.0);
  assert_true(parse_ok("313.15 K", "degC") == 40.0);
  assert_true(parse_ok("0 K", "degC") == -273.15);
  /* 233.15 lies in the binade below: one rounding of the shift */
  assert_rel(parse_ok("233.15 K", "degC"), -40.0, RC_UNIT_RTOL);
  assert_rel(parse_ok("-40 degC", "K"), 233.15, RC_UNIT_RTOL);
  assert_true(parse_ok("100 degC", "K") == 373.15);
  assert_true(rc_units_to_si(40.0, "degC") == 313.15);
  assert_true(rc_units_to_si(-273.15, "degC") == 0.0);
  assert_true(rc_units_to_si(300.0, "K") == 300.0);
  /* -0 stays -0 in a unit without offset (no "+ 0" in the conversion) */
  assert_true(signbit(rc_units_to_si(-0.0, "m")));
  /* differences: 10 K is 10 degC */
  assert_int_equal(rc_units_parse_difference("10 K", "degC", &v, err, sizeof err), RC_OK);
  assert_true(v == 10.0);
  assert_int_equal(rc_units_parse_difference("10 degC", "K", &v, err, sizeof err), RC_OK);
  assert_true(v == 10.0);
  assert_int_equal(rc_units_parse_difference("2 mm", "m", &v, err, sizeof err), RC_OK);
  assert_true(v == 2e-3);
  assert_int_equal(rc_units_convert(0.0, "degC", "K", &v, err, sizeof err), RC_OK);
  assert_true(v == 273.15);
  assert_true(rc_units_affine("degC") && rc_units_affine("K"));
  assert_false(rc_units_affine("m") || rc_units_affine("-") || rc_units_affine("1/K"));
  parse_fails("40 C", "degC", RC_ERR_UNIT, "degC, \xc2\xb0" "C, K");
  parse_fails("40 deg", "degC", RC_ERR_UNIT, "\"deg\" is an angle, not a temperature");
  parse_fails("K", "degC", RC_ERR_VALUE, "is not a number; expected a temperature");
}

/* kinematic viscosity and the expansion coefficient of the oil law */
static void test_oil_units(void **state) {
  (void)state;
  assert_true(parse_ok("35 mm^2/s", "mm^2/s") == 35.0);
  assert_true(parse_ok("35 cSt", "mm^2/s") == 35.0);
  assert_true(parse_ok("35 mm2/s", "mm^2/s") == 35.0);
  assert_true(parse_ok("35 mm\xc2\xb2/s", "mm^2/s") == 35.0);
  assert_true(parse_ok("3.5e-5 m^2/s", "mm^2/s") == 35.0);
  assert_true(rc_units_to_si(35.0, "mm^2/s") == 3.5e-5);
  assert_true(parse_ok("6.5e-4 1/K", "1/K") == 6.5e-4);
  parse_fails("35 mm^2", "mm^2/s", RC_ERR_UNIT, "an area, not a kinematic viscosity");
  parse_fails("0.03 Pa s", "mm^2/s", RC_ERR_UNIT, "a dynamic viscosity, not a kinematic");
  assert_string_equal(rc_units_dimension("1/K"), "a thermal expansion coefficient");
}

/* an unknown unit says which units the key accepts */
static void test_unknown_unit(void **state) {
  (void)state;
  parse_fails("10 furlong", "m", RC_ERR_UNIT, "unknown unit \"furlong\"");
  parse_fails("10 furlong", "m", RC_ERR_UNIT, "m, mm, um");
  parse_fails("2000 rmp", "rad/s", RC_ERR_UNIT, "rpm");
  parse_fails("3 MM", "m", RC_ERR_UNIT, "unknown unit");
  parse_fails("0x10", "m", RC_ERR_UNIT, "unknown unit \"x10\"");
}

/* a unit of the wrong dimension names both dimensions */
static void test_wrong_dimension(void **state) {
  (void)state;
  parse_fails("8 bar", "m", RC_ERR_UNIT, "\"bar\" is a pressure, not a length");
  parse_fails("2000 rpm", "s", RC_ERR_UNIT, "is an angular speed, not a time");
  parse_fails("4 deg", "mm", RC_ERR_UNIT, "an angle, not a length");
  parse_fails("1 N m", "N", RC_ERR_UNIT, "a torque, not a force");
  parse_fails("1 A/m", "A/(m s)", RC_ERR_UNIT, "a proportional gain, not an integral gain");
  parse_fails("1 m", "m^2", RC_ERR_UNIT, "m^2, m2, mm^2");
}

/* dimensionless keys and step counts take no unit string */
static void test_dimensionless(void **state) {
  (void)state;
  parse_fails("0.08 mm", "-", RC_ERR_UNIT, "without unit");
  parse_fails("10 steps", "steps", RC_ERR_UNIT, "without unit");
  parse_fails("3 -", "-", RC_ERR_UNIT, "without unit");
}

/* text that is not a number */
static void test_not_a_number(void **state) {
  (void)state;
  parse_fails("abc", "m", RC_ERR_VALUE, "\"abc\" is not a number");
  parse_fails("", "m", RC_ERR_VALUE, "is not a number");
  parse_fails("mm", "m", RC_ERR_VALUE, "is not a number; expected a length");
  parse_fails(".inf", "m", RC_ERR_VALUE, "is not a number");
  parse_fails("nan", "m", RC_ERR_VALUE, "is not a number");
  parse_fails("1e999 mm", "m", RC_ERR_VALUE, "not a finite number");
  parse_fails("1e999", "m", RC_ERR_VALUE, "not a finite number");
}

/* the conversion API and plain number parsing */
static void test_convert_and_number(void **state) {
  (void)state;
  char err[512];
  double v = 0;
  assert_int_equal(rc_units_convert(2.0, "ms", "s", &v, err, sizeof err), RC_OK);
  assert_true(v == 2e-3);
  assert_int_equal(rc_units_convert(2.0, "kg", "s", &v, err, sizeof err), RC_ERR_UNIT);
  assert_int_equal(rc_units_convert(2.0, "s", "parsec", &v, err, sizeof err), RC_ERR_INTERNAL);
  assert_true(rc_units_number(" -2e-3 ", &v) && v == -2e-3);
  assert_true(rc_units_number("5", &v) && v == 5.0);
  assert_false(rc_units_number("1.5 mm", &v));
  assert_false(rc_units_number("1_000", &v));
  assert_false(rc_units_number("", &v));
  assert_false(rc_units_number("1e", &v));
}

/* every documented unit and its accepted strings */
static void test_known_and_accepted(void **state) {
  (void)state;
  static const char *const documented[] = {
      "s",  "steps",  "m^2", "Pa",    "A",     "m",   "kg",    "deg", "N/m",     "-",   "Pa s",
      "mm", "kg m^2", "N",   "N s/m", "rad/s", "N m", "N m s", "A/m", "A/(m s)", "m/s",
      "degC", "mm^2/s", "1/K", NULL};
  char list[512];
  for (int i = 0; documented[i]; i++) assert_true(rc_units_known(documented[i]));
  assert_false(rc_units_known("furlong"));
  rc_units_accepted("rad/s", list, sizeof list);
  assert_string_equal(list, "rad/s, rpm, 1/min, rev/min, deg/s");
  rc_units_accepted("-", list, sizeof list);
  assert_string_equal(list, "");
  assert_string_equal(rc_units_dimension("N m"), "a torque");
  rc_units_accepted("degC", list, sizeof list);
  assert_string_equal(list, "degC, \xc2\xb0" "C, K");
  rc_units_accepted("mm^2/s", list, sizeof list);
  assert_string_equal(list, "m^2/s, mm^2/s, mm2/s, cSt");
}

/* the display convention of printed metrics: times in ms and speeds in mm/s,
 * exactly 1000 x SI; every other unit of the metric list shown as it is */
static void test_display(void **state) {
  (void)state;
  double k = 0;
  assert_string_equal(rc_units_display("s", &k), "ms");
  assert_true(k == 1000.0);
  assert_string_equal(rc_units_display("m/s", &k), "mm/s");
  assert_true(k == 1000.0);
  /* 0.1643 m/s is 164.3 mm/s as railcal sim prints it (%.4g) */
  char buf[32];
  snprintf(buf, sizeof buf, "%.4g", 0.1643 * k);
  assert_string_equal(buf, "164.3");
  static const char *const same[] = {"N", "rad/s", "J", "W", "-"};
  for (size_t i = 0; i < sizeof same / sizeof same[0]; i++) {
    k = 0;
    assert_string_equal(rc_units_display(same[i], &k), same[i]);
    assert_true(k == 1.0);
  }
  assert_string_equal(rc_units_display(NULL, &k), "");
  assert_true(k == 1.0);
  /* a shown unit is one the files accept: a bound can be written in it */
  assert_true(rc_units_known(rc_units_display("s", &k)));
  assert_true(rc_units_known(rc_units_display("m/s", &k)));
}

/* ---- exact text of a value (rc_units_exact) ---- */

/* splitmix64: a seeded stream of 64-bit words */
static uint64_t next_word(uint64_t *state) {
  uint64_t z = (*state += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

/* the same double, bit for bit (-0 is not 0) */
static bool same_bits(double a, double b) { return memcmp(&a, &b, sizeof a) == 0; }

/* text of v reads back to v bit for bit, and it is %.15g when that reads back,
 * else %.16g when that does (fewest significant digits first) */
static void check_exact(double v) {
  char text[RC_EXACT_TEXT_MAX], fewer[64];
  rc_units_exact(text, sizeof text, v);
  double back = strtod(text, NULL);
  if (!same_bits(back, v))
    print_error("%.17g printed as \"%s\" reads back %.17g\n", v, text, back);
  assert_true(same_bits(back, v));
  for (int prec = 15; prec <= 16; prec++) {
    snprintf(fewer, sizeof fewer, "%.*g", prec, v);
    if (!same_bits(strtod(fewer, NULL), v)) continue;
    if (strcmp(fewer, text) != 0)
      print_error("%.17g: \"%s\", but %%.%dg reads back: \"%s\"\n", v, text, prec, fewer);
    assert_string_equal(text, fewer);
    break;
  }
}

/* the forms users read: 1e-05, not 1.0000000000000001e-05 */
static void test_exact_forms(void **state) {
  (void)state;
  static const struct {
    double v;
    const char *text;
  } forms[] = {
      {1e-5, "1e-05"},
      {2.5e-3, "0.0025"},
      {3.14, "3.14"},
      {1.41, "1.41"},
      {0.1, "0.1"},
      {8e5, "800000"},
      {100000000, "100000000"},
      {-0.0, "-0"},
      {0.1 + 0.2, "0.30000000000000004"},  /* 17 digits: the only exact one */
      {1.0 / 3.0, "0.3333333333333333"},   /* 16 digits */
      {209.43951023931956, "209.43951023931956"}, /* 2000 rpm */
      {5e-324, "4.94065645841247e-324"}, /* the smallest subnormal */
  };
  char text[RC_EXACT_TEXT_MAX];
  for (size_t i = 0; i < sizeof forms / sizeof forms[0]; i++) {
    rc_units_exact(text, sizeof text, forms[i].v);
    assert_string_equal(text, forms[i].text);
    check_exact(forms[i].v);
  }
}

/* seeded: random bit patterns (every exponent), decimals as a user writes them
 * (d.ddd e+-k) and quotients that need 16 or 17 digits */
static void test_exact_round_trip(void **state) {
  (void)state;
  uint64_t seed = 20261224;
  int checked = 0;
  for (int i = 0; i < 100000; i++) {
    uint64_t w = next_word(&seed);
    double v;
    memcpy(&v, &w, sizeof v);
    if (!isfinite(v)) continue;
    check_exact(v);
    checked++;
  }
  for (int i = 0; i < 50000; i++) {
    char text[64];
    uint64_t w = next_word(&seed);
    int digits = 1 + (int)(w % 17), exponent = (int)((w >> 8) % 41) - 20;
    snprintf(text, sizeof text, "%.*e", digits - 1,
             (double)(w >> 12) / 4503599627370496.0 * 9 + 1); /* [1, 10) */
    double v = strtod(text, NULL) * pow(10, exponent);
    check_exact(v);
    check_exact(strtod(text, NULL));
    check_exact(-v);
    checked += 3;
  }
  for (int k = 1; k < 20000; k++) {
    check_exact(k / 7.0);
    check_exact(k * 1.0e-4);
    check_exact(150.0 + k / 7.0);
    checked += 3;
  }
  assert_true(checked > 250000);
}

/* a value as a file holds it: the unit written out where a bare number would be
 * refused, and the text parses back to the same double */
static void test_exact_value(void **state) {
  (void)state;
  char text[RC_EXACT_TEXT_MAX];
  rc_units_exact_value(text, sizeof text, 1e-5, "s");
  assert_string_equal(text, "1e-05");
  rc_units_exact_value(text, sizeof text, 209.43951023931956, "rad/s");
  assert_string_equal(text, "209.43951023931956");
  rc_units_exact_value(text, sizeof text, 2000.0, "rad/s");
  assert_string_equal(text, "2000 rad/s");
  rc_units_exact_value(text, sizeof text, -1500.0, "rad/s");
  assert_string_equal(text, "-1500 rad/s");
  uint64_t seed = 7;
  for (int i = 0; i < 20000; i++) {
    /* [-5000, 5000] rad/s, across the bare limit */
    double v = ((double)(next_word(&seed) >> 11) / 9007199254740992.0 - 0.5) * 1e4;
    rc_units_exact_value(text, sizeof text, v, "rad/s");
    assert_true(same_bits(parse_ok(text, "rad/s"), v));
  }
}

/* ---- unit mistakes ---- */

/* a bare angular speed above 10 000 rpm is far likelier rpm than rad/s: refused
 * with the value in both units and both ways to write it */
static void test_bare_angular_speed(void **state) {
  (void)state;
  double limit = 10000 * 2 * RC_PI / 60; /* 1047.1975511965977 rad/s */
  parse_fails("2000", "rad/s", RC_ERR_UNIT,
              "2000 without a unit is 2000 rad/s = 19098.6 rpm, faster than the 10000 rpm "
              "(1047.2 rad/s) a transmission shaft plausibly turns; write the unit: \"2000 rpm\" "
              "if rpm is meant, or \"2000 rad/s\" to keep rad/s");
  parse_fails(" -1.5e3 ", "rad/s", RC_ERR_UNIT,
              "-1.5e3 without a unit is -1.5e3 rad/s = -14323.9 rpm");
  parse_fails("1048", "rad/s", RC_ERR_UNIT, "\"1048 rpm\" if rpm is meant");
  /* the limit itself and below, and any value with its unit, as written */
  assert_true(rc_units_bare_plausible(limit, "rad/s"));
  assert_false(rc_units_bare_plausible(nextafter(limit, 2 * limit), "rad/s"));
  assert_true(rc_units_bare_plausible(-limit, "rad/s"));
  assert_true(parse_ok("1047", "rad/s") == 1047.0);
  assert_true(parse_ok("-1047", "rad/s") == -1047.0);
  assert_true(parse_ok("2000 rad/s", "rad/s") == 2000.0);
  assert_true(parse_ok("2000 rpm", "rad/s") == 2000 * (2 * RC_PI) / 60);
  assert_true(parse_ok("12000 deg/s", "rad/s") == 12000 * RC_PI / 180);
  /* a spread's sd is an angular speed too */
  char err[1024];
  double v = 0;
  assert_int_equal(rc_units_parse_difference("2000", "rad/s", &v, err, sizeof err), RC_ERR_UNIT);
  assert_non_null(strstr(err, "\"2000 rpm\""));
  /* other dimensions have no such limit */
  assert_true(parse_ok("2000", "Pa") == 2000.0);
  assert_true(parse_ok("1e6", "N") == 1e6);
  assert_true(rc_units_bare_plausible(1e300, "m"));
  /* deg/s is an angular speed in another unit: 10 000 rpm is 60 000 deg/s */
  assert_true(rc_units_bare_plausible(60000, "deg/s"));
  assert_false(rc_units_bare_plausible(60001, "deg/s"));
  /* a key documented in rpm takes a bare rpm value as written */
  assert_true(rc_units_bare_plausible(20000, "rpm"));
}

/* "0,5": the decimal separator is a point, not a unit ",5" */
static void test_decimal_comma(void **state) {
  (void)state;
  parse_fails("0,5", "-", RC_ERR_VALUE,
              "\"0,5\" has a decimal comma; expected a point as the decimal separator, like 0.5 "
              "(and no thousands separator)");
  parse_fails("2,5 mm", "m", RC_ERR_VALUE, "like 2.5 mm");
  parse_fails(" 1,0e-5 ", "s", RC_ERR_VALUE, "like 1.0e-5 (");
  parse_fails("-0,08", "-", RC_ERR_VALUE, "like -0.08 (");
  parse_fails("2000,5 rpm", "rad/s", RC_ERR_VALUE, "like 2000.5 rpm (");
  char err[1024] = "";
  double v = 0;
  rc_units_parse("0,5", "-", &v, err, sizeof err);
  assert_null(strstr(err, "unit"));
  /* a comma that is not between digits stays a unit error */
  parse_fails("5, mm", "m", RC_ERR_UNIT, "unknown unit");
}

/* the mm hint: the value as written, its unit, what it is in m; empty when the
 * mm reading would not fix the check; and the text it reads back as is the
 * value in m (0.41 mm = 0.00041 m) */
static void test_mm_hint(void **state) {
  (void)state;
  char buf[300] = "x", err[300];
  assert_false(rc_units_mm_hint(buf, sizeof buf, 0.41, false));
  assert_string_equal(buf, "");
  assert_true(rc_units_mm_hint(buf, sizeof buf, 0.41, true));
  assert_string_equal(buf, "; if you meant 0.41 mm, write \"0.41 mm\" (0.00041 m)");
  assert_int_equal(strncmp(buf, RC_UNITS_MM_HINT_START, strlen(RC_UNITS_MM_HINT_START)), 0);
  double v = 0;
  assert_int_equal(rc_units_parse("0.41 mm", "m", &v, err, sizeof err), RC_OK);
  assert_true(fabs(v - 0.00041) < 1e-18);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_display),
      cmocka_unit_test(test_exact_same_unit),    cmocka_unit_test(test_exact_decimal_factors),
      cmocka_unit_test(test_angular_factors),    cmocka_unit_test(test_to_si),
      cmocka_unit_test(test_unknown_unit),       cmocka_unit_test(test_wrong_dimension),
      cmocka_unit_test(test_dimensionless),      cmocka_unit_test(test_not_a_number),
      cmocka_unit_test(test_convert_and_number), cmocka_unit_test(test_known_and_accepted),
      cmocka_unit_test(test_temperature),        cmocka_unit_test(test_oil_units),
      cmocka_unit_test(test_exact_forms),        cmocka_unit_test(test_exact_round_trip),
      cmocka_unit_test(test_exact_value),        cmocka_unit_test(test_bare_angular_speed),
      cmocka_unit_test(test_decimal_comma),      cmocka_unit_test(test_mm_hint),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

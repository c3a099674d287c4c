/* rc_units.c - unit table and conversion of "<number> <unit>" values. */
#include "params/rc_units.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "params/rc_params_internal.h"

/* physical dimensions of the documented units, with a phrase for messages */
#define RC_DIM_LIST(X)                            \
  X(NONE, "a dimensionless number")               \
  X(STEPS, "a number of steps")                   \
  X(TIME, "a time")                               \
  X(AREA, "an area")                              \
  X(PRESSURE, "a pressure")                       \
  X(CURRENT, "a current")                         \
  X(LENGTH, "a length")                           \
  X(MASS, "a mass")                               \
  X(ANGLE, "an angle")                            \
  X(STIFFNESS, "a stiffness")                     \
  X(VISCOSITY, "a dynamic viscosity")             \
  X(INERTIA, "a moment of inertia")               \
  X(FORCE, "a force")                             \
  X(DAMPING, "a damping coefficient")             \
  X(ANGVEL, "an angular speed")                   \
  X(TORQUE, "a torque")                           \
  X(ROTDAMP, "a rotational damping coefficient")  \
  X(GAIN_P, "a proportional gain")                \
  X(GAIN_I, "an integral gain")                   \
  X(SPEED, "a speed")                             \
  X(TEMPERATURE, "a temperature")                 \
  X(KINVISC, "a kinematic viscosity")             \
  X(EXPANSION, "a thermal expansion coefficient") \
  X(ACCEL, "an acceleration")

typedef enum rc_dim {
#define RC_DIM_ENUM_(name, phrase) RC_DIM_##name,
  RC_DIM_LIST(RC_DIM_ENUM_)
#undef RC_DIM_ENUM_
  RC_DIM_COUNT_
} rc_dim;

static const char *const rc_dim_phrases[] = {
#define RC_DIM_PHRASE_(name, phrase) phrase,
    RC_DIM_LIST(RC_DIM_PHRASE_)
#undef RC_DIM_PHRASE_
};

/* one unit: value [unit] = value * num / den + offset [SI]. num and den are whole
 * numbers (or a multiple of pi for angles) so that conversions between units whose
 * ratio is a whole number or its inverse round only once. offset is 0 but for
 * temperatures on a scale with another zero (degC: K = degC + 273.15); a
 * difference of two values (a standard deviation) drops it. Names are in the
 * normalized form of rc_unit_normalize(). */
typedef struct rc_unit {
  const char *name;
  rc_dim dim;
  double num, den;
  double offset; /* [SI] */
} rc_unit;

/* 0 degC in K */
#define RC_ZERO_CELSIUS 273.15

static const rc_unit rc_unit_table[] = {
    /* no unit strings: documented only */
    {"-", RC_DIM_NONE, 1, 1, 0},
    {"steps", RC_DIM_STEPS, 1, 1, 0},
    /* length */
    {"m", RC_DIM_LENGTH, 1, 1, 0},
    {"mm", RC_DIM_LENGTH, 1, 1000, 0},
    {"um", RC_DIM_LENGTH, 1, 1e6, 0},
    {"\xc2\xb5m", RC_DIM_LENGTH, 1, 1e6, 0}, /* micro sign */
    {"\xce\xbcm", RC_DIM_LENGTH, 1, 1e6, 0}, /* greek mu */
    {"cm", RC_DIM_LENGTH, 1, 100, 0},
    {"km", RC_DIM_LENGTH, 1000, 1, 0},
    /* angle */
    {"deg", RC_DIM_ANGLE, RC_PI, 180, 0},
    {"\xc2\xb0", RC_DIM_ANGLE, RC_PI, 180, 0}, /* degree sign */
    {"rad", RC_DIM_ANGLE, 1, 1, 0},
    /* pressure */
    {"Pa", RC_DIM_PRESSURE, 1, 1, 0},
    {"kPa", RC_DIM_PRESSURE, 1000, 1, 0},
    {"MPa", RC_DIM_PRESSURE, 1e6, 1, 0},
    {"bar", RC_DIM_PRESSURE, 1e5, 1, 0},
    {"mbar", RC_DIM_PRESSURE, 100, 1, 0},
    /* angular speed */
    {"rad/s", RC_DIM_ANGVEL, 1, 1, 0},
    {"rpm", RC_DIM_ANGVEL, 2 * RC_PI, 60, 0},
    {"1/min", RC_DIM_ANGVEL, 2 * RC_PI, 60, 0},
    {"rev/min", RC_DIM_ANGVEL, 2 * RC_PI, 60, 0},
    {"deg/s", RC_DIM_ANGVEL, RC_PI, 180, 0},
    /* time */
    {"s", RC_DIM_TIME, 1, 1, 0},
    {"ms", RC_DIM_TIME, 1, 1000, 0},
    {"us", RC_DIM_TIME, 1, 1e6, 0},
    {"\xc2\xb5s", RC_DIM_TIME, 1, 1e6, 0},
    {"\xce\xbcs", RC_DIM_TIME, 1, 1e6, 0},
    /* mass */
    {"kg", RC_DIM_MASS, 1, 1, 0},
    {"g", RC_DIM_MASS, 1, 1000, 0},
    /* force */
    {"N", RC_DIM_FORCE, 1, 1, 0},
    {"kN", RC_DIM_FORCE, 1000, 1, 0},
    /* torque */
    {"N m", RC_DIM_TORQUE, 1, 1, 0},
    {"Nm", RC_DIM_TORQUE, 1, 1, 0},
    /* moment of inertia */
    {"kg m^2", RC_DIM_INERTIA, 1, 1, 0},
    {"kg m2", RC_DIM_INERTIA, 1, 1, 0},
    /* dynamic viscosity */
    {"Pa s", RC_DIM_VISCOSITY, 1, 1, 0},
    {"mPa s", RC_DIM_VISCOSITY, 1, 1000, 0},
    {"cP", RC_DIM_VISCOSITY, 1, 1000, 0},
    /* current */
    {"A", RC_DIM_CURRENT, 1, 1, 0},
    {"mA", RC_DIM_CURRENT, 1, 1000, 0},
    /* area */
    {"m^2", RC_DIM_AREA, 1, 1, 0},
    {"m2", RC_DIM_AREA, 1, 1, 0},
    {"mm^2", RC_DIM_AREA, 1, 1e6, 0},
    {"mm2", RC_DIM_AREA, 1, 1e6, 0},
    {"cm^2", RC_DIM_AREA, 1, 1e4, 0},
    {"cm2", RC_DIM_AREA, 1, 1e4, 0},
    /* stiffness */
    {"N/m", RC_DIM_STIFFNESS, 1, 1, 0},
    {"N/mm", RC_DIM_STIFFNESS, 1000, 1, 0},
    /* linear damping */
    {"N s/m", RC_DIM_DAMPING, 1, 1, 0},
    {"Ns/m", RC_DIM_DAMPING, 1, 1, 0},
    /* rotational damping */
    {"N m s", RC_DIM_ROTDAMP, 1, 1, 0},
    {"Nms", RC_DIM_ROTDAMP, 1, 1, 0},
    {"N m s/rad", RC_DIM_ROTDAMP, 1, 1, 0},
    /* controller gains */
    {"A/m", RC_DIM_GAIN_P, 1, 1, 0},
    {"A/mm", RC_DIM_GAIN_P, 1000, 1, 0},
    {"A/(m s)", RC_DIM_GAIN_I, 1, 1, 0},
    {"A/(mm s)", RC_DIM_GAIN_I, 1000, 1, 0},
    /* speed */
    {"m/s", RC_DIM_SPEED, 1, 1, 0},
    {"mm/s", RC_DIM_SPEED, 1, 1000, 0},
    {"km/h", RC_DIM_SPEED, 1000, 3600, 0},
    /* acceleration (drive cycles) */
    {"m/s^2", RC_DIM_ACCEL, 1, 1, 0},
    {"m/s2", RC_DIM_ACCEL, 1, 1, 0},
    /* temperature: an affine scale */
    {"degC", RC_DIM_TEMPERATURE, 1, 1, RC_ZERO_CELSIUS},
    {"\xc2\xb0" "C", RC_DIM_TEMPERATURE, 1, 1, RC_ZERO_CELSIUS}, /* degree sign, C */
    {"K", RC_DIM_TEMPERATURE, 1, 1, 0},
    /* kinematic viscosity */
    {"m^2/s", RC_DIM_KINVISC, 1, 1, 0},
    {"mm^2/s", RC_DIM_KINVISC, 1, 1e6, 0},
    {"mm2/s", RC_DIM_KINVISC, 1, 1e6, 0},
    {"cSt", RC_DIM_KINVISC, 1, 1e6, 0},
    /* thermal expansion coefficient */
    {"1/K", RC_DIM_EXPANSION, 1, 1, 0},
};

#define RC_UNIT_COUNT (sizeof rc_unit_table / sizeof rc_unit_table[0])

/* the longest unit string and number accepted */
#define RC_UNIT_TEXT_MAX 64
#define RC_NUMBER_TEXT_MAX 128

/* normalize a unit string: '*' and the middle dot are spaces, a superscript two
 * is "^2", runs of white space become one space, and no space is kept at the
 * ends or next to '/', '(', ')' and '^' ("N * m" -> "N m", "A / (m s)" ->
 * "A/(m s)"). False when the result does not fit. */
static bool rc_unit_normalize(const char *in, char *out, size_t size) {
  size_t n = 0;
  bool space = false;
  for (const unsigned char *s = (const unsigned char *)in; *s; s++) {
    const char *piece = NULL;
    char one[2] = {0, 0};
    if (*s == '*' || *s == ' ' || *s == '\t') {
      space = true;
      continue;
    }
    if (s[0] == 0xc2 && s[1] == 0xb7) { /* middle dot */
      space = true;
      s++;
      continue;
    }
    if (s[0] == 0xc2 && s[1] == 0xb2) { /* superscript two */
      piece = "^2";
      s++;
    } else {
      one[0] = (char)*s;
      piece = one;
    }
    bool tight = strchr("/()^", piece[0]) != NULL || (n > 0 && strchr("/(^", out[n - 1]) != NULL);
    if (space && n > 0 && !tight) {
      if (n + 1 >= size) return false;
      out[n++] = ' ';
    }
    space = false;
    size_t len = strlen(piece);
    if (n + len >= size) return false;
    memcpy(out + n, piece, len);
    n += len;
  }
  out[n] = '\0';
  return true;
}

/* the unit row of a normalized name, or NULL */
static const rc_unit *rc_unit_find(const char *name) {
  /* the first letter before the whole name: a sweep converts every key of
   * every sample */
  for (size_t i = 0; i < RC_UNIT_COUNT; i++)
    if (rc_unit_table[i].name[0] == name[0] && strcmp(rc_unit_table[i].name, name) == 0)
      return &rc_unit_table[i];
  return NULL;
}

bool rc_units_known(const char *unit) { return rc_unit_find(unit) != NULL; }

const char *rc_units_dimension(const char *doc_unit) {
  const rc_unit *u = rc_unit_find(doc_unit);
  return u ? rc_dim_phrases[u->dim] : "an unknown quantity";
}

void rc_units_accepted(const char *doc_unit, char *buf, size_t size) {
  const rc_unit *doc = rc_unit_find(doc_unit);
  size_t n = 0;
  if (size == 0) return;
  buf[0] = '\0';
  if (!doc || doc->dim == RC_DIM_NONE || doc->dim == RC_DIM_STEPS) return;
  for (size_t i = 0; i < RC_UNIT_COUNT; i++) {
    if (rc_unit_table[i].dim != doc->dim) continue;
    int w = snprintf(buf + n, size - n, "%s%s", n ? ", " : "", rc_unit_table[i].name);
    if (w < 0 || (size_t)w >= size - n) return;
    n += (size_t)w;
  }
}

/* length of the number at the start of s (optional sign, digits with an optional
 * fraction, optional exponent), 0 when there is none */
static size_t rc_number_span(const char *s) {
  size_t i = 0, digits = 0;
  if (s[i] == '+' || s[i] == '-') i++;
  while (s[i] >= '0' && s[i] <= '9') i++, digits++;
  if (s[i] == '.') {
    i++;
    while (s[i] >= '0' && s[i] <= '9') i++, digits++;
  }
  if (digits == 0) return 0;
  if (s[i] == 'e' || s[i] == 'E') {
    size_t j = i + 1, exp_digits = 0;
    if (s[j] == '+' || s[j] == '-') j++;
    while (s[j] >= '0' && s[j] <= '9') j++, exp_digits++;
    if (exp_digits > 0) i = j;
  }
  return i;
}

/* read the number at the start of s; *len gets its length (0: none or too long) */
static bool rc_number_read(const char *s, double *out, size_t *len) {
  char buf[RC_NUMBER_TEXT_MAX];
  size_t n = rc_number_span(s);
  *len = n;
  if (n == 0 || n >= sizeof buf) return false;
  memcpy(buf, s, n);
  buf[n] = '\0';
  *out = strtod(buf, NULL);
  return isfinite(*out);
}

bool rc_units_number(const char *text, double *out) {
  size_t len = 0;
  while (*text == ' ' || *text == '\t') text++;
  if (!rc_number_read(text, out, &len)) return false;
  text += len;
  while (*text == ' ' || *text == '\t') text++;
  return *text == '\0';
}

/* gcd of two whole numbers held in doubles */
static double rc_gcd(double a, double b) {
  while (b != 0) {
    double t = fmod(a, b);
    a = b;
    b = t;
  }
  return a;
}

static bool rc_is_whole(double x) { return x == floor(x) && fabs(x) < 9007199254740992.0; }

/* value * num / den with the fewest roundings: nothing for 1/1, one operation
 * when num or den is 1 after cancelling their common factor */
static double rc_scale(double value, double num, double den) {
  if (num == den) return value;
  if (rc_is_whole(num) && rc_is_whole(den)) {
    double g = rc_gcd(num, den);
    num /= g;
    den /= g;
  }
  if (den == 1) return value * num;
  if (num == 1) return value / den;
  return value * num / den;
}

/* "expected ..." text for a key documented in doc */
static void rc_expected(const rc_unit *doc, char *buf, size_t size) {
  char list[512];
  if (!doc) {
    snprintf(buf, size, "expected a number");
    return;
  }
  if (doc->dim == RC_DIM_NONE || doc->dim == RC_DIM_STEPS) {
    snprintf(buf, size, "expected a plain number without unit");
    return;
  }
  rc_units_accepted(doc->name, list, sizeof list);
  snprintf(buf, size,
           "expected %s: a bare number in %s, or \"<number> <unit>\" with unit one of %s",
           rc_dim_phrases[doc->dim], doc->name, list);
}

/* value in unit into doc_unit; a difference (difference: true) drops the zero
 * offsets of the scales, so that 10 K is 10 degC as a difference */
static rc_status rc_convert(double value, const char *unit, const char *doc_unit, bool difference,
                            double *out, char *err, size_t err_size) {
  char norm[RC_UNIT_TEXT_MAX], expected[768];
  const rc_unit *doc = rc_unit_find(doc_unit);
  if (!doc) {
    snprintf(err, err_size, "internal: unknown documented unit \"%s\"", doc_unit);
    return RC_ERR_INTERNAL;
  }
  rc_expected(doc, expected, sizeof expected);
  if (doc->dim == RC_DIM_NONE || doc->dim == RC_DIM_STEPS) {
    snprintf(err, err_size, "a unit (\"%s\") on %s; %s", unit, rc_dim_phrases[doc->dim], expected);
    return RC_ERR_UNIT;
  }
  const rc_unit *u = rc_unit_normalize(unit, norm, sizeof norm) ? rc_unit_find(norm) : NULL;
  if (!u || u->dim == RC_DIM_NONE || u->dim == RC_DIM_STEPS) {
    snprintf(err, err_size, "unknown unit \"%s\"; %s", unit, expected);
    return RC_ERR_UNIT;
  }
  if (u->dim != doc->dim) {
    snprintf(err, err_size, "\"%s\" is %s, not %s; %s", unit, rc_dim_phrases[u->dim],
             rc_dim_phrases[doc->dim], expected);
    return RC_ERR_UNIT;
  }
  /* the documented unit or an alias of it: the number as written */
  if (u->num == doc->num && u->den == doc->den)
    *out = value;
  else
    *out = rc_scale(value, u->num * doc->den, u->den * doc->num);
  /* another zero ("313.15 K" for a key in degC): shift by the difference of the
   * zeros, once (313.15 K is exactly 40 degC) */
  if (!difference && u->offset != doc->offset)
    *out += rc_scale(u->offset - doc->offset, doc->den, doc->num);
  if (!isfinite(*out)) {
    snprintf(err, err_size, "%g %s overflows in %s; expected a finite value", value, unit,
             doc->name);
    return RC_ERR_VALUE;
  }
  return RC_OK;
}

rc_status rc_units_convert(double value, const char *unit, const char *doc_unit, double *out,
                           char *err, size_t err_size) {
  return rc_convert(value, unit, doc_unit, false, out, err, err_size);
}

/* value * from / to: a number in unit from into unit to (same dimension, no offset) */
static double rc_rescale(double value, const rc_unit *from, const rc_unit *to) {
  return rc_scale(value, from->num * to->den, from->den * to->num);
}

/* the largest plausible magnitude of a bare number of doc's dimension, in doc
 * (infinity: no limit; none either for a key documented in rpm itself) */
static double rc_bare_limit(const rc_unit *doc) {
  const rc_unit *rpm = rc_unit_find("rpm");
  if (!doc || doc->dim != RC_DIM_ANGVEL || (doc->num == rpm->num && doc->den == rpm->den))
    return INFINITY;
  return rc_rescale(RC_BARE_ANGVEL_MAX_RPM, rpm, doc);
}

/* (rc_params_internal.h) messages print no unit for "-" and "steps" */
static bool rc_unitless(const char *unit) { return !strcmp(unit, "-") || !strcmp(unit, "steps"); }
const char *rc_unit_space(const char *unit) { return rc_unitless(unit) ? "" : " "; }
const char *rc_unit_text(const char *unit) { return rc_unitless(unit) ? "" : unit; }

bool rc_units_mm_hint(char *buf, size_t size, double v, bool fits) {
  buf[0] = '\0';
  if (fits)
    snprintf(buf, size, RC_UNITS_MM_HINT_START "%.15g mm, write \"%.15g mm\" (%.15g m)", v, v,
             v / 1000.0);
  return fits;
}

bool rc_units_bare_plausible(double v, const char *doc_unit) {
  /* NaN is no unit mistake */
  return !(fabs(v) > rc_bare_limit(rc_unit_find(doc_unit)));
}

/* the message of a bare number (written as the len characters at number) that is
 * implausible in doc: the value in both units, and how to write either */
static rc_status rc_bare_implausible(const char *number, size_t len, double value,
                                     const rc_unit *doc, char *err, size_t err_size) {
  const rc_unit *rpm = rc_unit_find("rpm");
  int n = (int)len;
  snprintf(err, err_size,
           "%.*s without a unit is %.*s %s = %.6g rpm, faster than the %.6g rpm (%.6g %s) a "
           "transmission shaft plausibly turns; write the unit: \"%.*s rpm\" if rpm is meant, or "
           "\"%.*s %s\" to keep %s",
           n, number, n, number, doc->name, rc_rescale(value, doc, rpm), RC_BARE_ANGVEL_MAX_RPM,
           rc_bare_limit(doc), doc->name, n, number, n, number, doc->name, doc->name);
  return RC_ERR_UNIT;
}

/* the message of a number written with a decimal comma ("0,5": the number 0 read,
 * then ",5"); text is the whole value, number where its number starts */
static rc_status rc_decimal_comma(const char *text, const char *number, const char *comma,
                                  char *err, size_t err_size) {
  char point[RC_NUMBER_TEXT_MAX];
  snprintf(point, sizeof point, "%s", number);
  size_t n = strlen(point), at = (size_t)(comma - number);
  while (n > 0 && (point[n - 1] == ' ' || point[n - 1] == '\t')) point[--n] = '\0';
  if (at < n) point[at] = '.';
  snprintf(err, err_size,
           "\"%s\" has a decimal comma; expected a point as the decimal separator, like %s "
           "(and no thousands separator)",
           text, point);
  return RC_ERR_VALUE;
}

/* "<number>[ <unit>]" into doc_unit, as a value or as a difference */
static rc_status rc_parse(const char *text, const char *doc_unit, bool difference, double *out,
                          char *err, size_t err_size) {
  char unit[RC_UNIT_TEXT_MAX], expected[768];
  const rc_unit *doc = rc_unit_find(doc_unit);
  double value = 0;
  size_t len = 0;
  const char *s = text;
  if (!doc) {
    snprintf(err, err_size, "internal: unknown documented unit \"%s\"", doc_unit);
    return RC_ERR_INTERNAL;
  }
  while (*s == ' ' || *s == '\t') s++;
  if (!rc_number_read(s, &value, &len)) {
    rc_expected(doc, expected, sizeof expected);
    snprintf(err, err_size, "\"%s\" is not a %snumber; %s", text, len > 0 ? "finite " : "",
             expected);
    return RC_ERR_VALUE;
  }
  const char *number = s;
  s += len;
  /* "0,5": a decimal comma, not a unit ",5" */
  if (s[0] == ',' && s[1] >= '0' && s[1] <= '9')
    return rc_decimal_comma(text, number, s, err, err_size);
  while (*s == ' ' || *s == '\t') s++;
  /* a bare number is in the documented unit, when it is plausible there */
  size_t n = strlen(s);
  while (n > 0 && (s[n - 1] == ' ' || s[n - 1] == '\t')) n--;
  if (n == 0) {
    if (!rc_units_bare_plausible(value, doc_unit))
      return rc_bare_implausible(number, len, value, doc, err, err_size);
    *out = value;
    return RC_OK;
  }
  if (n >= sizeof unit) {
    rc_expected(doc, expected, sizeof expected);
    snprintf(err, err_size, "unknown unit in \"%s\"; %s", text, expected);
    return RC_ERR_UNIT;
  }
  memcpy(unit, s, n);
  unit[n] = '\0';
  return rc_convert(value, unit, doc_unit, difference, out, err, err_size);
}

rc_status rc_units_parse(const char *text, const char *doc_unit, double *out, char *err,
                         size_t err_size) {
  return rc_parse(text, doc_unit, false, out, err, err_size);
}

rc_status rc_units_parse_difference(const char *text, const char *doc_unit, double *out, char *err,
                                    size_t err_size) {
  return rc_parse(text, doc_unit, true, out, err, err_size);
}

bool rc_units_affine(const char *doc_unit) {
  const rc_unit *doc = rc_unit_find(doc_unit);
  for (size_t i = 0; doc && i < RC_UNIT_COUNT; i++)
    if (rc_unit_table[i].dim == doc->dim && rc_unit_table[i].offset != doc->offset) return true;
  return false;
}

void rc_units_expected(const char *doc_unit, char *buf, size_t size) {
  rc_expected(rc_unit_find(doc_unit), buf, size);
}

double rc_units_to_si(double value, const char *doc_unit) {
  const rc_unit *u = rc_unit_find(doc_unit);
  if (!u) return value;
  double si = rc_scale(value, u->num, u->den);
  /* no "+ 0": it would turn -0 into +0 */
  return u->offset != 0 ? si + u->offset : si;
}

void rc_units_exact(char *buf, size_t size, double v) {
  if (!buf || size == 0) return;
  for (int prec = 15; prec <= 17; prec++) {
    snprintf(buf, size, "%.*g", prec, v);
    if (strtod(buf, NULL) == v) return;
  }
}

void rc_units_exact_value(char *buf, size_t size, double v, const char *doc_unit) {
  rc_units_exact(buf, size, v);
  if (rc_units_bare_plausible(v, doc_unit)) return;
  size_t n = strlen(buf);
  if (n < size) snprintf(buf + n, size - n, " %s", doc_unit);
}

const char *rc_units_display(const char *si_unit, double *scale) {
  /* the SI units shown in a smaller one: a preselection takes ~0.2 s, a sleeve
   * moves at ~0.2 m/s */
  static const char *const shown[][2] = {{"s", "ms"}, {"m/s", "mm/s"}};
  *scale = 1.0;
  if (!si_unit) return "";
  for (size_t k = 0; k < sizeof shown / sizeof shown[0]; k++) {
    if (strcmp(si_unit, shown[k][0]) != 0) continue;
    const rc_unit *from = rc_unit_find(shown[k][0]), *to = rc_unit_find(shown[k][1]);
    *scale = from->num * to->den / (from->den * to->num);
    return to->name;
  }
  return si_unit;
}

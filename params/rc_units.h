/* rc_units.h - physical units of parameter values.
 *
 * Every key of the parameter table has a documented unit (its `unit` column). A
 * value in a file is either a bare number in that unit or a string
 * "<number> <unit>" ("8 bar", "2000 rpm", "10 mm") in any unit of the same
 * dimension; these functions convert it into the documented unit. A unit equal
 * (by its factor) to the documented one leaves the number untouched, so
 * "10 mm" for a key documented in mm is exactly 10.0, and a factor that is a
 * ratio of whole numbers divides or multiplies once ("2.5 mm" for a key in m is
 * the same double as 2.5e-3).
 *
 * Temperatures are the one affine quantity: "313.15 K" for a key in degC is
 * 40 (K = degC + 273.15), while a difference of temperatures (a standard
 * deviation, rc_units_parse_difference) has no offset: "10 K" is 10 degC.
 *
 * Dimensionless keys ("-") and step counts ("steps") take no unit string. */
#ifndef RC_UNITS_H
#define RC_UNITS_H

#include <stdbool.h>
#include <stddef.h>

#include "core/rc_status.h"

/* pi to double precision (M_PI is not part of C11) */
#define RC_PI 3.14159265358979323846

/* true when unit is one of the documented units of the parameter table */
bool rc_units_known(const char *unit);

/* parse a plain number (a YAML int or float without unit, e.g. "-2.5e-3") and
 * nothing else; false when text is not exactly one finite number */
bool rc_units_number(const char *text, double *out);

/* parse "<number>[ <unit>]" into a value in doc_unit. A bare number is taken to
 * be in doc_unit. On failure err gets "what is wrong; expected WHAT" and the
 * result is RC_ERR_VALUE (not a number, or a decimal comma: "0,5") or
 * RC_ERR_UNIT (unknown unit, or a unit of another dimension, or a unit on a
 * dimensionless key, or a bare number that is implausible in doc_unit, see
 * rc_units_bare_plausible). */
rc_status rc_units_parse(const char *text, const char *doc_unit, double *out, char *err,
                         size_t err_size);

/* the same for a difference of two values (a spread's sd): scales with another
 * zero are not shifted ("10 K" is 10 for a key in degC) */
rc_status rc_units_parse_difference(const char *text, const char *doc_unit, double *out, char *err,
                                    size_t err_size);

/* true when doc_unit's quantity has scales with different zeros (temperature):
 * a ratio of two of its values, like ±10 %, depends on the scale */
bool rc_units_affine(const char *doc_unit);

/* convert value, given in unit, into doc_unit (same failures as rc_units_parse) */
rc_status rc_units_convert(double value, const char *unit, const char *doc_unit, double *out,
                           char *err, size_t err_size);

/* a value in the documented unit doc_unit converted to SI ("10" mm -> 0.01 m,
 * "45" deg -> pi/4 rad, "40" degC -> 313.15 K); doc_unit must be known */
double rc_units_to_si(double value, const char *doc_unit);

/* name of the dimension of a documented unit ("length", "angular speed") */
const char *rc_units_dimension(const char *doc_unit);

/* the "expected ..." text for a value of a key documented in doc_unit */
void rc_units_expected(const char *doc_unit, char *buf, size_t size);

/* the unit strings a key documented in doc_unit accepts, comma-separated
 * ("m, mm, um, µm, μm, cm"); empty for dimensionless keys */
void rc_units_accepted(const char *doc_unit, char *buf, size_t size);

/* the largest bare number (no unit string) of an angular speed in rad/s that is
 * taken as written: 10 000 rpm, above the redline of any passenger-car engine
 * (about 9 000 rpm) and so above any transmission input shaft. A bare number
 * above it ("w_cc: 2000", 19 099 rpm) is far likelier meant in rpm: rc_units_parse
 * refuses it and asks for the unit ("2000 rpm", or "2000 rad/s" if meant). */
#define RC_BARE_ANGVEL_MAX_RPM 10000.0

/* true when a bare number v is a plausible value of a key documented in
 * doc_unit (only angular speeds have a limit, RC_BARE_ANGVEL_MAX_RPM) */
bool rc_units_bare_plausible(double v, const char *doc_unit);

/* the hint of a message that refuses a length v in m which a value in mm written
 * bare explains, when fits (v/1000 would pass): "; if you meant V mm, write "V
 * mm" (V/1000 m)", else ""; returns fits */
bool rc_units_mm_hint(char *buf, size_t size, double v, bool fits);
#define RC_UNITS_MM_HINT_START "; if you meant "

/* size that holds every text of rc_units_exact (with its terminating zero) */
#define RC_EXACT_TEXT_MAX 32

/* v as the shortest of %.15g, %.16g and %.17g that strtod reads back to the
 * same double ("1e-05" for 1e-5, not 1.0000000000000001e-05): how params prints
 * every value a user or a parameter file reads back */
void rc_units_exact(char *buf, size_t size, double v);

/* v, a value in doc_unit, as a parameter file holds it: rc_units_exact's bare
 * number, followed by " doc_unit" when the bare number would not be plausible
 * (rc_units_bare_plausible): the text reads back as v bit for bit */
void rc_units_exact_value(char *buf, size_t size, double v, const char *doc_unit);

/* the unit a value in the SI unit si_unit is shown in, the one convention of
 * every printed metric (`railcal sim`, the batch summary, tune, the reports):
 * times in ms, speeds in mm/s, every other unit as it is; *scale gets the
 * factor from si_unit to it (1000, or 1), from the unit table. NULL gives "" */
const char *rc_units_display(const char *si_unit, double *scale);

#endif

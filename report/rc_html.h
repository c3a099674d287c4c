/* rc_html.h - small helpers for the report page: escaped text, numbers with
 * their display units, and the page's frame (inline CSS, no scripts, no
 * external resources). */
#ifndef RC_HTML_H
#define RC_HTML_H

#include <stddef.h>
#include <stdio.h>

/* text with &, <, >, " and ' escaped (control characters dropped, line breaks kept) */
void rc_html_text(FILE *f, const char *s);

/* a headline card: its key k, value v and description d (text), of class cls
 * (good, bad, ...; NULL: plain) */
void rc_html_card(FILE *f, const char *cls, const char *k, const char *v, const char *d);

/* printf, then escaped */
void rc_html_printf(FILE *f, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* the display unit and scale of an SI unit (rc_units_display: s -> ms, m/s -> mm/s, as `railcal
 * sim` prints metrics); with inputs also m -> mm, rad/s -> rpm, Pa -> bar, and
 * the superscripts of kg m^2 */
const char *rc_unit_shown(const char *unit, int for_inputs, double *scale);

/* v * scale with four significant digits, "–" for NaN or infinities */
void rc_fmt_num(char *buf, size_t size, double v);

/* v with four significant digits, trailing zeros kept, in fixed notation from
 * 0.001 to 10^6 ("8.000", "284.0", "0.7923", "13800"), else "1.234e-05"; "0"
 * when |v| <= zero (rounding noise of a constant: the sd of 16.37 ms samples
 * all alike, an exact 0, never "-0"), "–" for NaN or infinities: the number
 * columns of the report's tables */
void rc_fmt_sig(char *buf, size_t size, double v, double zero);

/* a section's plot NAME.png with its caption (escaped) and links to NAME.svg, .dat, .gp */
void rc_html_figure(FILE *f, const char *name, const char *caption);

/* the start of the page up to <body> (title escaped), and its end */
void rc_html_begin(FILE *f, const char *title);
void rc_html_end(FILE *f);

#endif

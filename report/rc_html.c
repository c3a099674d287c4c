/* rc_html.c - escaped text, display units and the page frame of the report. */
#include "report/rc_html.h"

#include "params/rc_units.h"

#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

void rc_html_text(FILE *f, const char *s) {
  for (; s && *s; s++) {
    unsigned char c = (unsigned char)*s;
    const char *e = c == '&'    ? "&amp;"
                    : c == '<'  ? "&lt;"
                    : c == '>'  ? "&gt;"
                    : c == '"'  ? "&quot;"
                    : c == '\'' ? "&#39;"
                                : NULL;
    if (e)
      fputs(e, f);
    else if (c >= 0x20 || c == '\n' || c == '\t')
      fputc(c, f);
  }
}

void rc_html_printf(FILE *f, const char *fmt, ...) {
  char buf[4096];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  rc_html_text(f, buf);
}

const char *rc_unit_shown(const char *unit, int for_inputs, double *scale) {
  const char *shown = rc_units_display(unit, scale);
  if (!unit || shown != unit) return shown;
  if (for_inputs) {
    if (strcmp(unit, "m") == 0) {
      *scale = 1e3;
      return "mm";
    }
    if (strcmp(unit, "rad/s") == 0) {
      *scale = 30.0 / 3.14159265358979323846;
      return "rpm";
    }
    if (strcmp(unit, "Pa") == 0) {
      *scale = 1e-5;
      return "bar";
    }
  }
  if (strcmp(unit, "kg m^2") == 0) return "kg m\xc2\xb2";
  if (strcmp(unit, "m^2") == 0) return "m\xc2\xb2";
  return unit;
}

void rc_fmt_num(char *buf, size_t size, double v) {
  if (!isfinite(v)) {
    snprintf(buf, size, "\xe2\x80\x93");
    return;
  }
  if (v == 0.0) v = 0.0; /* no "-0" */
  snprintf(buf, size, "%.4g", v);
}

void rc_fmt_sig(char *buf, size_t size, double v, double zero) {
  if (!isfinite(v)) {
    snprintf(buf, size, "\xe2\x80\x93");
    return;
  }
  double a = fabs(v);
  if (a <= zero || a == 0.0) {
    snprintf(buf, size, "0");
    return;
  }
  if (a < 1e-3 || a >= 1e6) {
    snprintf(buf, size, "%.3e", v);
    return;
  }
  /* the decimals of four significant digits, from v as printed with them (9.9996
   * rounds to 10.00, not 10.000) */
  char e[32];
  snprintf(e, sizeof e, "%.3e", a);
  int exp10 = atoi(strchr(e, 'e') + 1);
  int dec = exp10 >= 3 ? 0 : 3 - exp10;
  snprintf(buf, size, "%.*f", dec, v);
}

static const char rc_css[] =
    "body{font-family:'DejaVu Sans',Arial,sans-serif;margin:0;background:#f4f5f7;color:#1d2330;"
    "font-size:14px;line-height:1.45}\n"
    "main{max-width:1220px;margin:0 auto;padding:18px 22px 40px}\n"
    "h1{font-size:24px;margin:6px 0 2px}h2{font-size:19px;margin:30px 0 10px;border-bottom:2px "
    "solid #d5d9e0;padding-bottom:4px}h3{font-size:15px;margin:18px 0 6px}\n"
    ".sub{color:#5b6475;margin:0 0 14px}\n"
    ".cards{display:flex;flex-wrap:wrap;gap:12px;margin:12px 0}\n"
    ".card{background:#fff;border:1px solid #d5d9e0;border-radius:8px;padding:12px 16px;"
    "min-width:170px;flex:1;overflow-wrap:anywhere}\n"
    ".card.main{border-left:6px solid #d62728;flex:1.6}\n"
    ".card.good{border-left:6px solid #2ca02c}\n"
    ".card.bad{border-left:6px solid #d62728}\n"
    ".card .k{color:#5b6475;font-size:12px;letter-spacing:.03em;font-weight:bold}\n"
    ".card .v{font-size:26px;font-weight:bold;margin:2px 0;overflow-wrap:anywhere}\n"
    ".card.key .v{font-size:18px;font-family:'DejaVu Sans Mono',monospace;padding:5px 0}\n"
    ".card .d{color:#3b4250;font-size:13px}\n"
    ".note{background:#fff8e1;border:1px solid #f0d48a;border-radius:6px;padding:8px 12px;"
    "margin:10px 0}\n"
    ".figs{display:grid;grid-template-columns:repeat(auto-fit,minmax(560px,1fr));gap:14px}\n"
    "figure{background:#fff;border:1px solid #d5d9e0;border-radius:8px;margin:0;padding:8px}\n"
    "figure.wide{grid-column:1/-1}\n"
    "figure img{width:100%;height:auto;display:block}\n"
    "figcaption{font-size:13px;color:#3b4250;padding:6px 4px 2px}\n"
    "figcaption .files{color:#5b6475;font-size:12px}\n"
    "table{border-collapse:collapse;background:#fff;margin:6px 0 12px;font-size:13px}\n"
    "th,td{border:1px solid #d5d9e0;padding:4px 8px;text-align:left;vertical-align:top}\n"
    "th{background:#eceff4}\n"
    "td.n{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}\n"
    "tr.bad td{background:#fdecec}\n"
    "code,pre{font-family:'DejaVu Sans Mono',monospace;font-size:12px}\n"
    "td code{white-space:pre-wrap;word-break:break-all;display:block;background:#f6f8fa;"
    "padding:4px 6px;border-radius:4px;user-select:all}\n"
    "code.k{display:inline;white-space:nowrap;word-break:normal;background:none;padding:0;"
    "user-select:auto}\n"
    "pre{background:#fff;border:1px solid #d5d9e0;padding:8px;overflow:auto;max-height:420px}\n"
    "details{margin:6px 0}summary{cursor:pointer;color:#1f4f99}\n"
    "a{color:#1f4f99}\n"
    ".bar{display:inline-block;height:10px;background:#1f77b4;vertical-align:middle}\n"
    ".bar.neg{background:#d62728}\n"
    "footer{color:#5b6475;font-size:12px;margin-top:30px}\n";

void rc_html_begin(FILE *f, const char *title) {
  fputs(
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>",
      f);
  rc_html_text(f, title);
  fprintf(f, "</title>\n<style>\n%s</style>\n</head>\n<body>\n<main>\n", rc_css);
}

void rc_html_end(FILE *f) { fputs("</main>\n</body>\n</html>\n", f); }

/* a plot of a report section: the PNG, its caption and links to the SVG, data and script */
void rc_html_figure(FILE *f, const char *name, const char *caption) {
  fprintf(f, "<figure><img src=\"%s.png\" alt=\"", name);
  rc_html_text(f, caption);
  fprintf(f, "\"><figcaption>");
  rc_html_text(f, caption);
  fprintf(f, " (<a href=\"%s.svg\">svg</a>, <a href=\"%s.dat\">data</a>, <a href=\"%s.gp\">"
             "script</a>)</figcaption></figure>\n", name, name, name);
}

void rc_html_card(FILE *f, const char *cls, const char *k, const char *v, const char *d) {
  fprintf(f, "<div class=\"card%s%s\"><div class=\"k\">", cls ? " " : "", cls ? cls : "");
  rc_html_text(f, k);
  fputs("</div><div class=\"v\">", f);
  rc_html_text(f, v);
  fputs("</div><div class=\"d\">", f);
  rc_html_text(f, d);
  fputs("</div></div>\n", f);
}

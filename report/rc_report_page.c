/* rc_report_page.c - the parts of the report page that the sweep and the
 * tuning sections share: the plot list, figures, number cells, rates. */
#include "report/rc_report_page.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "report/rc_html.h"
#include "results/rc_percent.h"

/* the page prints rates as every command does (results/rc_percent.h) */
void rc_report_format_rate(double rate, char *buf, size_t size) { rc_pct_format(rate, buf, size); }

/* one bound: its number and " %", a lone dash when not finite */
static void rc_report_bound(const char *num, double v, char *buf, size_t size) {
  snprintf(buf, size, isfinite(v) ? "%s %%" : "%s", num);
}

void rc_report_format_ci(double rate, double lo, double hi, char *lo_buf, char *hi_buf,
                         size_t size) {
  rc_pct_text t = rc_pct_interval(rate, lo, hi);
  rc_report_bound(t.lo, lo, lo_buf, size);
  rc_report_bound(t.hi, hi, hi_buf, size);
}

void rc_rep_add_plot(rc_rep_ctx *c, const char *name) {
  if (c->plots->n >= RC_PLOT_LIST_MAX) return;
  snprintf(c->plots->name[c->plots->n++], sizeof c->plots->name[0], "%s", name);
}

rc_status rc_rep_plot_end(rc_rep_ctx *c, rc_plot *p, const char *name) {
  rc_status st = rc_plot_finish(p, c->gnuplot, c->diag);
  if (st == RC_OK) rc_rep_add_plot(c, name);
  return st;
}

bool rc_rep_has_plot(const rc_rep_ctx *c, const char *name) {
  for (int i = 0; i < c->plots->n; i++)
    if (strcmp(c->plots->name[i], name) == 0) return true;
  return false;
}

/* the bytes of a file as base64 (RFC 4648, with padding) on f; false when it
 * cannot be read */
static bool rc_html_base64_file(FILE *f, const char *path) {
  static const char tab[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  FILE *in = fopen(path, "rb");
  if (!in) return false;
  unsigned char b[3];
  size_t n;
  while ((n = fread(b, 1, 3, in)) > 0) {
    if (n < 3) memset(b + n, 0, 3 - n);
    char o[4] = {tab[b[0] >> 2], tab[((b[0] & 3) << 4) | (b[1] >> 4)],
                 n > 1 ? tab[((b[1] & 15) << 2) | (b[2] >> 6)] : '=', n > 2 ? tab[b[2] & 63] : '='};
    fwrite(o, 1, 4, f);
    if (n < 3) break;
  }
  bool ok = !ferror(in);
  fclose(in);
  return ok;
}

void rc_rep_figure(FILE *f, const rc_rep_ctx *c, const char *name, const char *caption, bool wide) {
  if (!rc_rep_has_plot(c, name)) return;
  fprintf(f, "<figure%s id=\"fig-%s\"><a href=\"%s.svg\"><img ", wide ? " class=\"wide\"" : "",
          name, name);
  /* the PNG inside the page (a data URI), so that the page can be mailed alone;
   * the file stays beside it */
  char path[4096];
  snprintf(path, sizeof path, "%s/%s.png", c->dir ? c->dir : ".", name);
  FILE *probe = c->dir ? fopen(path, "rb") : NULL;
  if (probe) {
    fclose(probe);
    fputs("src=\"data:image/png;base64,", f);
    rc_html_base64_file(f, path);
    fprintf(f, "\" data-file=\"%s.png\" alt=\"", name);
  } else {
    fprintf(f, "src=\"%s.png\" alt=\"", name);
  }
  rc_html_text(f, caption);
  fputs("\"></a>\n<figcaption>", f);
  rc_html_text(f, caption);
  fprintf(f,
          " <span class=\"files\">[<a href=\"%s.svg\">SVG</a> · <a href=\"%s.dat\">data</a> · "
          "<a href=\"%s.gp\">gnuplot script</a>]</span></figcaption></figure>\n",
          name, name, name);
}

void rc_rep_exact(char *buf, size_t size, double v) {
  if (!buf || size == 0) return;
  for (int prec = 15; prec <= 17; prec++) {
    snprintf(buf, size, "%.*g", prec, v);
    if (strtod(buf, NULL) == v) return;
  }
}

void rc_rep_cell(FILE *f, double v) {
  char b[48];
  rc_fmt_num(b, sizeof b, v);
  fprintf(f, "<td class=\"n\">%s</td>", b);
}

/* svg_layout.h - where gnuplot put the texts of an SVG plot and its plot areas:
 * each text's box from its anchor, font size and DejaVu Sans advance widths, each
 * axis border's rectangle, and the checks the report's tests share (no two texts
 * overlap, a key's entries stand outside every plot area). */
#ifndef SVG_LAYOUT_H
#define SVG_LAYOUT_H

#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "util/rc_test.h"

#define SVG_TEXT_MAX 2048
#define SVG_RECT_MAX 64
#define SVG_GAP 2.0 /* the least room between two texts [px] */

typedef struct svg_text {
  char s[160];
  double x0, x1, y0, y1; /* the box [px], y down */
  bool rotated;
  char anchor; /* 's'tart, 'm'iddle or 'e'nd: where x is */
} svg_text;

typedef struct svg_layout {
  int n, nr;
  double width, height; /* the canvas [px] */
  svg_text t[SVG_TEXT_MAX];
  double r[SVG_RECT_MAX][4]; /* plot areas: x0, y0, x1, y1 [px] */
} svg_layout;

/* DejaVu Sans advance widths [em / 1000] of the printable ASCII characters */
static inline double svg_char_em(unsigned char c) {
  static const short w[95] = {
      318, 401, 460, 838, 636, 950, 780, 275, 390, 390, 500, 838, 318, 361, 318, 337,
      636, 636, 636, 636, 636, 636, 636, 636, 636, 636, 337, 337, 838, 838, 838, 531,
      1000, 684, 686, 698, 770, 632, 575, 775, 752, 295, 295, 656, 557, 863, 748, 787,
      603, 787, 695, 635, 611, 732, 684, 989, 685, 611, 685, 390, 337, 390, 838, 500,
      500, 613, 635, 550, 635, 615, 352, 635, 634, 278, 278, 579, 278, 974, 634, 612,
      635, 635, 411, 521, 392, 634, 592, 818, 592, 592, 525, 636, 337, 636, 838};
  if (c >= 32 && c < 127) return w[c - 32] / 1000.0;
  return c >= 0xc0 ? 0.84 : 0.0; /* a UTF-8 lead byte: one wide character; continuation: 0 */
}

/* the number after `key` in [from, to), or def */
static inline double svg_attr(const char *from, const char *to, const char *key, double def) {
  const char *a = strstr(from, key);
  if (!a || a >= to) return def;
  return atof(a + strlen(key));
}

/* every text element and every axis border of the SVG file at path */
static inline void svg_read(const char *path, svg_layout *L) {
  FILE *f = fopen(path, "rb");
  if (!f) fail_msg("no SVG %s", path);
  fseek(f, 0, SEEK_END);
  long size = ftell(f);
  fseek(f, 0, SEEK_SET);
  char *s = malloc((size_t)size + 1);
  assert_non_null(s);
  s[fread(s, 1, (size_t)size, f)] = '\0';
  fclose(f);
  L->n = L->nr = 0;
  const char *svg = strstr(s, "<svg");
  assert_non_null(svg);
  const char *vb = strstr(svg, "viewBox=\"");
  assert_non_null(vb);
  double x0 = 0, y0 = 0;
  assert_int_equal(sscanf(vb + 9, "%lf %lf %lf %lf", &x0, &y0, &L->width, &L->height), 4);
  assert_true(L->width > 0 && L->height > 0);
  /* texts: <g transform="translate(X,Y)[ rotate(A)]" ... font-size="F" text-anchor="A"> <text>S</text> */
  for (const char *g = strstr(s, "<g transform=\"translate("); g;
       g = strstr(g + 1, "<g transform=\"translate(")) {
    const char *end = strchr(g, '>'), *tx = strstr(g, "<text>");
    if (!end || !tx || strstr(g + 1, "<g") < tx) continue;
    const char *te = strstr(tx, "</text>");
    if (!te || L->n == SVG_TEXT_MAX) continue;
    svg_text *t = &L->t[L->n++];
    size_t len = (size_t)(te - tx - 6);
    snprintf(t->s, sizeof t->s, "%.*s", (int)(len < sizeof t->s ? len : sizeof t->s - 1), tx + 6);
    double x = atof(g + 24), y = atof(strchr(g + 24, ',') + 1);
    double fs = svg_attr(g, end, "font-size=\"", 12.0), w = 0.0;
    for (const char *c = t->s; *c; c++) w += svg_char_em((unsigned char)*c) * fs;
    const char *anchor = strstr(g, "text-anchor=\"");
    double left = x;
    if (anchor && anchor < end && !strncmp(anchor + 13, "middle", 6)) left = x - 0.5 * w;
    if (anchor && anchor < end && !strncmp(anchor + 13, "end", 3)) left = x - w;
    t->rotated = strstr(g, "rotate(") && strstr(g, "rotate(") < end;
    t->anchor = left == x ? 's' : left == x - w ? 'e' : 'm';
    t->x0 = left, t->x1 = left + w;
    t->y0 = y - 0.76 * fs, t->y1 = y + 0.24 * fs;
  }
  /* axis borders: a closed path of four corners "M a,b L a,c L d,c L d,b L a,b Z" */
  for (const char *p = strstr(s, "d='M"); p; p = strstr(p + 1, "d='M")) {
    double v[10];
    if (sscanf(p + 4, "%lf,%lf L%lf,%lf L%lf,%lf L%lf,%lf L%lf,%lf Z", &v[0], &v[1], &v[2], &v[3],
               &v[4], &v[5], &v[6], &v[7], &v[8], &v[9]) != 10)
      continue;
    bool rect = v[0] == v[2] && v[3] == v[5] && v[4] == v[6] && v[7] == v[1] && v[8] == v[0] &&
                v[9] == v[1];
    if (!rect || L->nr == SVG_RECT_MAX) continue;
    double r[4] = {v[0] < v[4] ? v[0] : v[4], v[1] < v[3] ? v[1] : v[3],
                   v[0] < v[4] ? v[4] : v[0], v[1] < v[3] ? v[3] : v[1]};
    bool seen = false;
    for (int k = 0; k < L->nr; k++) seen |= !memcmp(L->r[k], r, sizeof r);
    if (!seen && r[2] - r[0] > 60 && r[3] - r[1] > 60) memcpy(L->r[L->nr++], r, sizeof r);
  }
  free(s);
}

/* the first text that is s, or NULL */
static inline const svg_text *svg_find(const svg_layout *L, const char *s) {
  for (int k = 0; k < L->n; k++)
    if (!strcmp(L->t[k].s, s)) return &L->t[k];
  return NULL;
}

static inline bool svg_boxes_meet(double ax0, double ay0, double ax1, double ay1, double bx0,
                                  double by0, double bx1, double by1) {
  /* closer than SVG_GAP pixels is an overlap: lines of text that touch do not read */
  return ax0 < bx1 + SVG_GAP && bx0 < ax1 + SVG_GAP && ay0 < by1 + SVG_GAP && by0 < ay1 + SVG_GAP;
}

/* no two horizontal texts of the plot print over each other */
static inline void want_no_text_overlap(const char *path) {
  static svg_layout L;
  svg_read(path, &L);
  assert_true(L.n > 0);
  for (int a = 0; a < L.n; a++)
    for (int b = a + 1; b < L.n; b++) {
      const svg_text *p = &L.t[a], *q = &L.t[b];
      if (p->rotated || q->rotated || !p->s[strspn(p->s, " ")] || !q->s[strspn(q->s, " ")])
        continue;
      if (svg_boxes_meet(p->x0, p->y0, p->x1, p->y1, q->x0, q->y0, q->x1, q->y1))
        fail_msg("%s: \"%s\" [%.0f..%.0f x %.0f..%.0f] overlaps \"%s\" [%.0f..%.0f x %.0f..%.0f]",
                 path, p->s, p->x0, p->x1, p->y0, p->y1, q->s, q->x0, q->x1, q->y0, q->y1);
    }
}

/* the PNG's text is this much larger than the SVG's on the same canvas: pngcairo
 * sets "DejaVu Sans,12" at 96 dpi (16 px), the SVG at 12 px (a 58-character title
 * is 378 px in the SVG, 503 px in the PNG) */
#define SVG_PNG_TEXT_SCALE (4.0 / 3.0)

/* every horizontal text of the plot lies inside its canvas, in the SVG and at the
 * PNG's larger text size about the same anchor (a title wider than the plot is
 * cut at both edges of the PNG) */
static inline void want_texts_inside(const char *path) {
  static svg_layout L;
  svg_read(path, &L);
  assert_true(L.n > 0);
  for (int k = 0; k < L.n; k++) {
    const svg_text *t = &L.t[k];
    if (t->rotated || !t->s[strspn(t->s, " ")]) continue;
    double w = (t->x1 - t->x0) * SVG_PNG_TEXT_SCALE;
    double x0 = t->anchor == 's' ? t->x0 : t->anchor == 'e' ? t->x1 - w : 0.5 * (t->x0 + t->x1 - w);
    if (x0 < 0 || x0 + w > L.width || t->y0 < 0 || t->y1 > L.height)
      fail_msg("%s: \"%s\" [%.0f..%.0f x %.0f..%.0f at the PNG's text size] leaves the "
               "%.0fx%.0f canvas", path, t->s, x0, x0 + w, t->y0, t->y1, L.width, L.height);
  }
}

/* each of the key's n entries is printed, inside the canvas, outside every plot area */
static inline void want_key_outside(const char *path, const char *const *entry, int n) {
  static svg_layout L;
  svg_read(path, &L);
  assert_true(L.nr > 0);
  for (int i = 0; i < n; i++) {
    const svg_text *t = svg_find(&L, entry[i]);
    if (!t) fail_msg("%s: no key entry \"%s\"", path, entry[i]);
    if (t->x0 < 0 || t->x1 > L.width || t->y0 < 0 || t->y1 > L.height)
      fail_msg("%s: key entry \"%s\" [%.0f..%.0f x %.0f..%.0f] leaves the %.0fx%.0f canvas", path,
               t->s, t->x0, t->x1, t->y0, t->y1, L.width, L.height);
    for (int k = 0; k < L.nr; k++)
      if (svg_boxes_meet(t->x0, t->y0, t->x1, t->y1, L.r[k][0], L.r[k][1], L.r[k][2], L.r[k][3]))
        fail_msg("%s: key entry \"%s\" [%.0f..%.0f x %.0f..%.0f] is inside the plot area "
                 "[%.0f..%.0f x %.0f..%.0f]",
                 path, t->s, t->x0, t->x1, t->y0, t->y1, L.r[k][0], L.r[k][2], L.r[k][1],
                 L.r[k][3]);
  }
}

#endif

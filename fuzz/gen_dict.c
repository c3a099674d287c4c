/* gen_dict.c - print a libFuzzer dictionary of the parameter file: every key,
 * section and dotted path of the parameter table, the names of enum and gear
 * values, the accepted unit strings, and the spread: and tune: words. Generated
 * from the table at build time (like `railcal params keys`), so it never goes
 * stale. Usage: gen_dict > railcal.dict */
#include <stdio.h>
#include <string.h>

#include "params/rc_params.h"
#include "params/rc_units.h"

#define RC_SEEN_MAX 4096

static const char *rc_seen[RC_SEEN_MAX];
static char rc_store[RC_SEEN_MAX][160];
static int rc_n_seen;

/* print one dictionary entry (once), non-printable bytes as \xNN */
static void rc_word(const char *s, size_t len) {
  char w[160];
  if (!len || len >= sizeof w) return;
  memcpy(w, s, len);
  w[len] = '\0';
  for (int i = 0; i < rc_n_seen; i++)
    if (!strcmp(rc_seen[i], w)) return;
  if (rc_n_seen == RC_SEEN_MAX) return;
  memcpy(rc_store[rc_n_seen], w, len + 1);
  rc_seen[rc_n_seen] = rc_store[rc_n_seen];
  rc_n_seen++;
  putchar('"');
  for (size_t i = 0; i < len; i++) {
    unsigned char c = (unsigned char)w[i];
    if (c == '"' || c == '\\' || c < 0x20 || c >= 0x7f)
      printf("\\x%02x", c);
    else
      putchar(c);
  }
  puts("\"");
}

static void rc_words(const char *s) { rc_word(s, strlen(s)); }

/* each dot-separated part of a path, and each prefix */
static void rc_parts(const char *path) {
  for (const char *p = path; *p;) {
    const char *dot = strchr(p, '.');
    size_t n = dot ? (size_t)(dot - p) : strlen(p);
    rc_word(p, n);
    rc_word(path, (size_t)(p - path) + n);
    p += n + (dot != NULL);
  }
}

int main(void) {
  static const char *const extra[] = {
      "base:", "base: ../thesis.yaml", "spread:", "tune:", ": ", "- ", "{}", "[]", "~", "null",
      "true", "false", ".inf", "-.inf", ".nan", "1e308", "-0", "0x10", "uniform(", "normal(",
      "truncnormal(", "lognormal(", "none", "\xc2\xb1", "%", "pitch/2", "-pitch/2", "t:", "v:",
      "&a ", "*a", "!!str ", "<<: ", "---", "...", "\"", "'", "|", ">", "#", "="};
  for (size_t i = 0; i < sizeof extra / sizeof extra[0]; i++) rc_words(extra[i]);
  for (int id = 0; id < RC_PARAM_COUNT; id++) {
    const rc_param_info *info = &rc_param_infos[id];
    char units[512];
    rc_parts(info->path);
    rc_words(info->key);
    if (info->names)
      for (const char *const *n = info->names; *n; n++) rc_words(*n);
    rc_units_accepted(info->unit, units, sizeof units);
    for (const char *p = units; *p;) {
      size_t n = strcspn(p, ",");
      rc_word(p, n);
      p += n;
      while (*p == ',' || *p == ' ') p++;
    }
  }
  return 0;
}

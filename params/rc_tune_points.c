/* rc_tune_points.c - the operating points of the tune: section: each
 * points.NAME.file (a readable parameter file, relative to the naming file) and
 * points.NAME.weight (> 0). */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#include "params/rc_params_internal.h"
#include "params/rc_path.h"
#include "params/rc_tune_spec.h"
#include "params/rc_tune_spec_internal.h"
#include "params/rc_units.h"
#include "params/rc_yaml_internal.h"

/* ---- operating points ---- */

/* a points.NAME.file / points.NAME.weight entry; into s unless check_only */
rc_status rc_tune_take_point(const rc_section *sec, const rc_section_entry *e, rc_tune_spec *s,
                               bool check_only, rc_diag *d) {
  char where[600], name[64];
  rc_tune_entry_where(sec, e, where, sizeof where);
  if (!strcmp(e->key, "points")) {
    if (!strcmp(e->text, "{}") || rc_tune_is_none(e->text)) return RC_OK; /* none: rc_none_removes */
    return rc_tune_fail(d, where, e->key, RC_ERR_VALUE,
                        "\"%s\" is not a mapping; expected points: {NAME: {file: FILE, weight: "
                        "W}, ...} or none",
                        e->text);
  }
  const char *rest = e->key + strlen("points.");
  const char *dot = strchr(rest, '.');
  if (!dot && rc_tune_is_none(e->text)) return RC_OK; /* points.NAME: none (rc_none_removes) */
  if (!dot)
    return rc_tune_fail(d, where, e->key, RC_ERR_VALUE,
                        "\"%s\" is not a point; expected {file: FILE, weight: W} or none",
                        e->text);
  size_t nl = (size_t)(dot - rest);
  if (nl >= sizeof name)
    return rc_tune_fail(d, where, e->key, RC_ERR_VALUE, "point name too long");
  memcpy(name, rest, nl);
  name[nl] = '\0';
  const char *attr = dot + 1;
  bool is_file = !strcmp(attr, "file"), is_weight = !strcmp(attr, "weight");
  if (!is_file && !is_weight)
    return rc_tune_fail(d, where, e->key, RC_ERR_KEY, "unknown key \"%s\"; expected file or weight",
                        attr);
  double w = 1;
  char path[1024];
  if (is_weight) {
    if (!rc_units_number(e->text, &w))
      return rc_tune_fail(d, where, e->key, RC_ERR_VALUE, "\"%s\" is not a number; expected a "
                          "weight > 0", e->text);
    if (!(w > 0 && isfinite(w)))
      return rc_tune_fail(d, where, e->key, RC_ERR_RANGE, "%.15g is not positive; expected a "
                          "weight > 0", w);
  } else {
    if (!e->text[0] || !strcmp(e->text, "{}"))
      return rc_tune_fail(d, where, e->key, RC_ERR_VALUE, "empty; expected a parameter file");
    if (!rc_path_relative(sec->files[e->file], e->text, path, sizeof path))
      return rc_tune_fail(d, where, e->key, RC_ERR_VALUE,
                          "the path is too long; expected at most %zu bytes", sizeof path - 1);
    struct stat sb;
    if (stat(path, &sb) == 0 && !S_ISREG(sb.st_mode))
      return rc_tune_fail(d, where, e->key, RC_ERR_IO, "%s is %s; expected a parameter file",
                          path, S_ISDIR(sb.st_mode) ? "a directory" : "not a regular file");
    FILE *probe = fopen(path, "rb");
    if (!probe)
      return rc_tune_fail(d, where, e->key, RC_ERR_IO, "cannot read %s; expected a parameter file",
                          path);
    fclose(probe);
  }
  if (check_only) return RC_OK;
  int k = 0;
  while (k < s->n_pts && strcmp(s->pts[k].name, name)) k++;
  if (k == s->n_pts) {
    if (s->n_pts == RC_TUNE_PTS_MAX)
      return rc_tune_fail(d, where, e->key, RC_ERR_VALUE,
                          "more than %d points; expected at most %d operating points in one "
                          "tune (split the operating range into several tunes)",
                          RC_TUNE_PTS_MAX, RC_TUNE_PTS_MAX);
    rc_tune_point *p = &s->pts[s->n_pts++];
    memset(p, 0, sizeof *p);
    snprintf(p->name, sizeof p->name, "%s", name);
    p->weight = 1;
    snprintf(p->file, sizeof p->file, "%s", sec->files[e->file]);
    p->line = e->line;
  }
  if (is_weight)
    s->pts[k].weight = w;
  else
    snprintf(s->pts[k].path, sizeof s->pts[k].path, "%s", path);
  return RC_OK;
}

/* rc_run_study.c - a sweep's study from its stored parameters and inputs. */
#define _DEFAULT_SOURCE /* mkstemp */
#include "results/rc_run_study.h"
#include "results/rc_study_lines.h"

#include <errno.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* the dump's parameters (without its study lines, results/rc_study_lines.h) into
 * a temporary file (path); the failure list into failures */
static rc_status rc_dump_file(const char *dump, char *path, size_t size, char *failures,
                              size_t fsize, rc_diag *diag) {
  const char *tmp = getenv("TMPDIR");
  snprintf(path, size, "%s/railcal-study-XXXXXX", tmp && tmp[0] ? tmp : "/tmp");
  int fd = mkstemp(path);
  if (fd < 0)
    return rc_diag_fail(diag, RC_ERR_IO, "cannot write a temporary file %s: %s", path,
                        strerror(errno));
  FILE *f = fdopen(fd, "w");
  if (!f) {
    close(fd);
    unlink(path);
    return rc_diag_fail(diag, RC_ERR_IO, "cannot write %s: %s", path, strerror(errno));
  }
  /* the parameters alone: the study lines follow them */
  rc_study_line(dump, RC_STUDY_FAILURES, failures, fsize);
  const size_t n = rc_study_params_len(dump);
  bool bad = fwrite(dump, 1, n, f) != n;
  if (n > 0 && dump[n - 1] != '\n') bad |= fputc('\n', f) == EOF;
  bad |= ferror(f) != 0;
  bad |= fclose(f) != 0;
  if (bad) {
    unlink(path);
    return rc_diag_fail(diag, RC_ERR_WRITE, "cannot write %s", path);
  }
  return RC_OK;
}

rc_status rc_run_study(const char *params_dump, int n_inputs, const char *const *input_key,
                       const char *const *input_dist, rc_param_set *set, rc_spread_set *spread,
                       char *failures, size_t fsize, rc_diag *diag) {
  if (!params_dump || !params_dump[0])
    return rc_diag_fail(diag, RC_ERR_VALUE, "the run row holds no effective parameters");
  if (n_inputs < 0 || n_inputs > RC_SPREAD_MAX)
    return rc_diag_fail(diag, RC_ERR_VALUE, "the inputs table holds %d inputs", n_inputs);
  char path[4096];
  rc_status st = rc_dump_file(params_dump, path, sizeof path, failures, fsize, diag);
  if (st != RC_OK) return st;
  char sets[RC_SPREAD_MAX + 1][512];
  const char *sp[RC_SPREAD_MAX + 1];
  int n = 0;
  bool has_z = false;
  for (int j = 0; j < n_inputs; j++, n++) {
    const char *key = input_key[j] ? input_key[j] : "?";
    snprintf(sets[n], sizeof sets[n], "spread.%s=%s", key, input_dist[j] ? input_dist[j] : "");
    sp[n] = sets[n];
    has_z |= strcmp(key, "scenario.z") == 0;
  }
  /* the z default is added unless the sweep had none */
  if (!has_z) sp[n++] = "spread.scenario.z=none";
  st = rc_params_load(path, NULL, 0, set, diag);
  if (st == RC_OK) st = rc_spread_load(path, sp, n, set, spread, diag);
  unlink(path);
  if (st != RC_OK) return st;
  bool same = spread->n == n_inputs;
  for (int j = 0; same && j < n_inputs; j++)
    same = input_key[j] && strcmp(spread->s[j].path, input_key[j]) == 0;
  if (!same)
    return rc_diag_fail(diag, RC_ERR_VALUE, "the inputs table does not give the sweep's spreads");
  return RC_OK;
}

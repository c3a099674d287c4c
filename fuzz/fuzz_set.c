/* fuzz_set.c - libFuzzer harness of the --set parser on the thesis set.
 *
 * The input is up to RC_FUZZ_SETS lines, each one `--set key.path=value` of
 * `railcal sim params/thesis.yaml --set ...` (a NUL ends a line: a command line
 * holds none). They go through rc_params_load with the thesis file as the CLI
 * passes them (parameter overrides; spread.* lines are skipped there), then
 * rc_spread_load with the same overrides (the spread.* ones), then the checks
 * of fuzz_params.c: model build and the dump round trip. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz/rc_fuzz_sandbox.h"
#include "params/rc_params.h"
#include "params/rc_spread.h"

#define RC_FUZZ_SETS 8

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static rc_param_set *rc_set;
static rc_spread_set *rc_spreads;

int LLVMFuzzerInitialize(int *argc, char ***argv) {
  (void)argc;
  (void)argv;
  rc_fuzz_harness_init(&rc_set, &rc_spreads);
  return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  const char *sets[RC_FUZZ_SETS];
  char *text = malloc(size + 1);
  int n = 0;
  rc_diag diag;
  if (!text) abort();
  memcpy(text, data, size);
  text[size] = '\0';
  /* one assignment per line; text after a NUL in a line is dropped */
  for (char *s = text; n < RC_FUZZ_SETS;) {
    char *nl = memchr(s, '\n', (size_t)(text + size - s));
    sets[n++] = s;
    if (!nl) break;
    *nl = '\0';
    s = nl + 1;
  }
  const char *path = rc_fuzz_path("thesis.yaml");
  rc_fuzz_guard(1);
  rc_status st = rc_params_load(path, sets, n, rc_set, &diag);
  rc_fuzz_check_diag(st, diag.msg, sizeof diag.msg, "rc_params_load");
  if (st == RC_OK) {
    rc_fuzz_check_set(rc_set);
    st = rc_spread_load(path, sets, n, rc_set, rc_spreads, &diag);
    rc_fuzz_check_diag(st, diag.msg, sizeof diag.msg, "rc_spread_load");
  }
  rc_fuzz_guard(0);
  free(text);
  return 0;
}

/* fuzz_params.c - libFuzzer harness of the parameter-file loader.
 *
 * The input is a parameter file (scenarios/input.yaml in the sandbox, see
 * rc_fuzz_sandbox.h; base: reaches the shipped files beside it). Each input goes
 * through what `railcal sim/batch/tune FILE` does before simulating: load and
 * validate the set, build the model, read the spread: section and the tune:
 * section and resolve them. Findings: any sanitizer report, a crash, a leak, a
 * slow input (-timeout), a failure without a message, a valid set whose model
 * build fails silently or whose dump does not read back to the same dump. */
#include <stdint.h>
#include <stdlib.h>

#include "fuzz/rc_fuzz_sandbox.h"
#include "params/rc_params.h"
#include "params/rc_spread.h"
#include "params/rc_tune_spec.h"

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* the sets are large (signal tables): one of each, reused */
static rc_param_set *rc_set;
static rc_spread_set *rc_spreads;
static rc_tune_spec *rc_spec;

int LLVMFuzzerInitialize(int *argc, char ***argv) {
  (void)argc;
  (void)argv;
  rc_fuzz_harness_init(&rc_set, &rc_spreads);
  rc_spec = malloc(sizeof *rc_spec);
  if (!rc_spec) abort();
  return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  rc_diag diag;
  const char *path = rc_fuzz_path("scenarios/input.yaml");
  rc_fuzz_write("scenarios/input.yaml", data, size);
  rc_fuzz_guard(1);
  rc_status st = rc_params_load(path, NULL, 0, rc_set, &diag);
  rc_fuzz_check_diag(st, diag.msg, sizeof diag.msg, "rc_params_load");
  if (st == RC_OK) {
    rc_fuzz_check_set(rc_set);
    st = rc_spread_load(path, NULL, 0, rc_set, rc_spreads, &diag);
    rc_fuzz_check_diag(st, diag.msg, sizeof diag.msg, "rc_spread_load");
  }
  if (st == RC_OK) {
    st = rc_tune_spec_read(path, rc_spec, &diag);
    rc_fuzz_check_diag(st, diag.msg, sizeof diag.msg, "rc_tune_spec_read");
    if (st == RC_OK) {
      st = rc_tune_spec_resolve(rc_spec, rc_set, rc_spreads, &diag);
      rc_fuzz_check_diag(st, diag.msg, sizeof diag.msg, "rc_tune_spec_resolve");
    }
  }
  rc_fuzz_guard(0);
  return 0;
}

/* rc_fuzz_sandbox.h - the file sandbox of the libFuzzer harnesses.
 *
 * The loader reads files by name (rc_params_load takes a path and follows the
 * base: chain), so each input is written to a file in a private directory that
 * holds copies of the shipped parameter files:
 *
 *   <dir>/thesis.yaml
 *   <dir>/scenarios/<every shipped scenario>.yaml
 *   <dir>/scenarios/input.yaml      the fuzz input
 *
 * so that `base: ../thesis.yaml` and `base: upshift_2_3_supervisor.yaml` resolve
 * as in the repository. The directory is $RAILCAL_FUZZ_DIR when set (scripts/
 * fuzz.sh makes and removes it), else a new one under /dev/shm (or /tmp).
 *
 * The harnesses link with -Wl,--wrap=fopen: while a harness runs the loader,
 * fopen opens only regular files inside the sandbox, for reading, so an input
 * with base: /etc/shadow, /dev/stdin or ../../x reads nothing outside it (the
 * loader reports the file as unreadable). */
#ifndef RC_FUZZ_SANDBOX_H
#define RC_FUZZ_SANDBOX_H

#include <stddef.h>
#include <stdint.h>

/* make the sandbox (once); aborts with a message when it cannot */
void rc_fuzz_sandbox_init(void);

/* the sandbox made and the two sets every harness loads into allocated (they
 * are large: signal tables; one of each, reused); aborts when it cannot */
struct rc_param_set;
struct rc_spread_set;
void rc_fuzz_harness_init(struct rc_param_set **set, struct rc_spread_set **spreads);

/* absolute path of a file in the sandbox ("thesis.yaml", "scenarios/input.yaml") */
const char *rc_fuzz_path(const char *name);

/* write data to the sandbox file name (truncating it); aborts on failure */
void rc_fuzz_write(const char *name, const uint8_t *data, size_t size);

/* confine the loader's fopen to the sandbox (on) or let it pass (off) */
void rc_fuzz_guard(int on);

/* the invariants of a set that loaded: the model builds or fails with a
 * message, and `params dump` read back gives the same dump (the documented bit
 * for bit round trip); aborts on a violation */
struct rc_param_set;
void rc_fuzz_check_set(const struct rc_param_set *set);

/* with RAILCAL_FUZZ_VERBOSE=1, print what a step said (to triage an input) */
void rc_fuzz_say(const char *what, int status, const char *msg);

/* abort when a failed load left no message (every error names what was wrong) */
void rc_fuzz_check_diag(int status, const char *msg, size_t size, const char *what);

#endif

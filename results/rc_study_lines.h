/* rc_study_lines.h - the study lines of a stored parameter dump.
 *
 * A sweep's run row stores its effective parameters (`rc_params_dump_stored`,
 * one "key: value" line each) and, after them, the lines that make the study
 * another one (batch/rc_sweep.c): its failure set ("failures: BLOCKOUT,...",
 * --failures) and its strata ("strata: K" or "strata: K neyman n_1,...,n_K",
 * --strata, --neyman). These are the one reader of those lines: merge compares
 * them, the study rebuilt from a dump leaves them out of the parameters, and the
 * --neyman pilot check compares the parameters alone. */
#ifndef RC_STUDY_LINES_H
#define RC_STUDY_LINES_H

#include <stdbool.h>
#include <stddef.h>

/* the study lines, in the order a dump holds them */
typedef enum rc_study_key {
  RC_STUDY_FAILURES, /* "failures: LIST" */
  RC_STUDY_STRATA,   /* "strata: K[ neyman n_1,...,n_K]" */
  RC_STUDY_KEYS
} rc_study_key;

/* the line prefix of each study line ("failures: ", "strata: ") */
extern const char *const rc_study_prefix[RC_STUDY_KEYS];

/* which study line the line of len characters at line is (a prefix followed by
 * a value), or -1 when it is a parameter's */
int rc_study_line_key(const char *line, size_t len);

/* the value of dump's study line k (the text after its prefix, clipped to size)
 * into out, "" when the dump (NULL: none) has no such line; whether it has one */
bool rc_study_line(const char *dump, rc_study_key k, char *out, size_t size);

/* the length of dump's parameters: its bytes before the first study line (the
 * whole dump when it has none; 0 for NULL) */
size_t rc_study_params_len(const char *dump);

#endif

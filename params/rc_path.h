/* rc_path.h - file names relative to the file that names them, lexically normalized. */
#ifndef RC_PATH_H
#define RC_PATH_H

#include <stdbool.h>
#include <stddef.h>

/* name relative to the directory of the file from ("params/scenarios/x.yaml" and
 * "../cycles/wltc.csv" give "params/cycles/wltc.csv"), name alone when it is
 * absolute or from has no directory; then normalized: "." components, empty ones
 * ("a//b") and "dir/.." collapsed, lexically: the file system is not asked, so
 * "link/.." drops the link's name even when it is a symbolic link to elsewhere.
 * Leading ".." of a relative path stay, "/.." is "/", an empty result is ".";
 * false (out truncated, still terminated) when the result does not fit in size
 * bytes */
bool rc_path_relative(const char *from, const char *name, char *out, size_t size);

#endif

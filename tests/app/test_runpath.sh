#!/bin/sh
# railcal loads its libraries from the system, never from the working directory:
# run from a directory holding a file named like each library it needs (not a
# library: loading it would fail), it still starts. An empty entry in the
# binary's RUNPATH (CMake's padding for its own rewrite at install) is the
# working directory.
# usage: test_runpath.sh RAILCAL
set -eu
railcal=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
needed=$(objdump -p "$railcal" | awk '$1 == "NEEDED" { print $2 }')
[ -n "$needed" ] || { echo "no NEEDED entries read from $railcal"; exit 1; }
for lib in $needed; do echo "not a library" > "$dir/$lib"; done
if ! out=$(cd "$dir" && "$railcal" --version 2>&1); then
  echo "railcal loaded a library from the working directory:"
  echo "$out"
  objdump -p "$railcal" | grep -E 'RPATH|RUNPATH' || true
  exit 1
fi
echo "ok: $(echo "$needed" | wc -l) libraries, none from the working directory ($out)"

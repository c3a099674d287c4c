#!/bin/sh
# test_docs_cycle.sh - every ```sh block of docs/cycle.md runs as written from the
# repo root (a scratch copy of params/ and docs/, build/railcal linked in); a block
# preceded by "<!-- not run: REASON -->" is skipped. Usage: test_docs_cycle.sh SRC EXE
set -eu
src=$1
exe=$2
tmp=$(mktemp -d /tmp/rc_docs_cycle_XXXXXX)
trap 'rm -rf "$tmp"' EXIT
cp -R "$src/params" "$src/docs" "$tmp/"
mkdir -p "$tmp/build"
ln -s "$exe" "$tmp/build/railcal"
awk -v dir="$tmp" '
  /^<!-- not run:/ { skip = 1; next }
  /^```sh$/ { if (!skip) { n++; f = sprintf("%s/block%02d.sh", dir, n); inb = 1 } ; next }
  /^```$/ { if (inb) close(f); inb = 0; skip = 0; next }
  inb { print >> f; next }
  NF { skip = 0 }
' "$src/docs/cycle.md"
count=0
for b in "$tmp"/block*.sh; do
  [ -e "$b" ] || continue
  count=$((count + 1))
  echo "== $b"
  (cd "$tmp" && sh -e "$b" >/dev/null) || { echo "FAILED: $(cat "$b")"; exit 1; }
done
[ "$count" -ge 1 ] || { echo "no sh blocks found"; exit 1; }
echo "$count blocks ran"
# the key table is `railcal params keys cycle`, line for line
"$exe" params keys cycle | while IFS= read -r line; do
  grep -qxF -- "$line" "$src/docs/cycle.md" || { echo "docs/cycle.md lacks: $line"; exit 1; }
done

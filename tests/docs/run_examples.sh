#!/bin/bash
# run_examples.sh SRC RAILCAL [DOC...] - the docs that run (ctest docs/examples):
# every ```sh fenced block of SRC/README.md and SRC/docs/*.md (or of the DOCs
# given, paths relative to SRC) is run with bash -e from a scratch copy of SRC
# (its tracked and new, not git-ignored files: no outputs left by trying the
# docs, no build*/, no .git), with RAILCAL copied to build/railcal. The blocks
# of one doc run in order in one copy (a later block may use an earlier one's
# files); each doc gets its own copy. A block whose previous non-blank line is
# `<!-- not run: REASON -->` is skipped and listed with its reason. A command
# that exits non-zero fails the test, naming the doc, the block's line and the
# command (and the line of the doc it is on); its output is shown. Prints each
# block's time.
set -u
src=$(cd "${1:?source dir}" && pwd)
exe=$(cd "$(dirname "${2:?railcal}")" && pwd)/$(basename "$2")
shift 2
docs=("$@")
if [ ${#docs[@]} -eq 0 ]; then
  docs=(README.md)
  for f in "$src"/docs/*.md; do docs+=("docs/$(basename "$f")"); done
fi
work=$(mktemp -d /tmp/railcal_docs_XXXXXX)
trap 'rm -rf "$work"' EXIT
# one copy of the binary for every doc (a rebuild meanwhile cannot change it)
cp "$exe" "$work/railcal"
exe=$work/railcal
failed=0 ran=0 skipped=0
t_all=$(date +%s.%N)

for doc in "${docs[@]}"; do
  [ -f "$src/$doc" ] || { echo "docs/examples: $doc: no such file" >&2; failed=1; continue; }
  copy="$work/$(echo "$doc" | tr / _)"
  mkdir -p "$copy/build"
  # the tracked and the new (not ignored) files: outputs a user made by trying
  # the docs in the work tree (git-ignored) must not be in the copy
  if git -C "$src" rev-parse --is-inside-work-tree >/dev/null 2>&1; then
    (cd "$src" && git ls-files -z --cached --others --exclude-standard |
      while IFS= read -r -d '' f; do [ -f "$f" ] && printf '%s\0' "$f"; done |
      tar --null -T - -cf -) | tar -C "$copy" -xf -
  else
    tar -C "$src" --exclude='./build*' --exclude='./.git' -cf - . | tar -C "$copy" -xf -
  fi
  cp "$exe" "$copy/build/railcal"
  # the blocks: "START_LINE<TAB>SKIP_REASON" headers, then the block's lines
  n=0
  while IFS= read -r -d '' rec; do
    head=${rec%%$'\n'*}
    body=${rec#*$'\n'}
    line=${head%%$'\t'*}
    reason=${head#*$'\t'}
    n=$((n + 1))
    if [ -n "$reason" ]; then
      echo "SKIP $doc:$line: not run: $reason"
      skipped=$((skipped + 1))
      continue
    fi
    script="$copy/.block_$n.sh"
    # the ERR trap names the command and its line in the doc (LINENO counts from
    # the trap's line: the block starts on line 2 of the script)
    {
      echo "trap 'echo \"docs/examples: $doc:$line: block failed at $doc:\$((LINENO + $line - 1)): \$BASH_COMMAND (exit \$?)\" >&2' ERR"
      printf '%s' "$body"
    } > "$script"
    t0=$(date +%s.%N)
    out=$(cd "$copy" && bash -e -o pipefail "$script" 2>&1 </dev/null)
    rc=$?
    t1=$(date +%s.%N)
    ran=$((ran + 1))
    dt=$(echo "$t1 - $t0" | bc)
    if [ $rc -ne 0 ]; then
      failed=1
      printf 'FAIL %s:%s (%.1f s)\n' "$doc" "$line" "$dt"
      echo "$out" | tail -n 15 | cut -c1-300 | sed 's/^/    /'
      echo "$out" | grep '^docs/examples:' >&2
    else
      printf 'ok   %s:%s (%.1f s)\n' "$doc" "$line" "$dt"
    fi
  done < <(awk -v doc="$doc" '
    function flush() { if (inb) printf "%s", body "\0"; }
    /^```sh[ \t]*$/ && !inb {
      inb = 1; reason = "";
      if (match(prev, /^<!-- not run: .* -->$/)) reason = substr(prev, 15, length(prev) - 18);
      body = NR + 1 "\t" reason "\n"; next }
    /^```/ && inb { flush(); inb = 0; next }
    inb { body = body $0 "\n"; next }
    { if ($0 !~ /^[ \t]*$/) prev = $0 }
    END { if (inb) { print "docs/examples: " doc ": unclosed ```sh block" > "/dev/stderr"; exit 1 } }
  ' "$src/$doc")
done
t_end=$(date +%s.%N)
printf 'docs/examples: %d blocks run, %d skipped, %.0f s\n' "$ran" "$skipped" "$(echo "$t_end - $t_all" | bc)"
exit $failed

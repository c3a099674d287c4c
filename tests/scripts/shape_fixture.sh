#!/usr/bin/env bash
# shape_fixture.sh - scripts/shape.py on small fixture trees: a clean tree passes
# (with the cases that once fooled it: a static-inline macro, a macro call before
# a function, a name used only in another file's comment), and each kind of
# breach (file length, function length, floor, include cycle, export used only
# at home) fails with its message.
set -euo pipefail
cd "$(dirname "$0")/../.."
shape="$PWD/scripts/shape.py"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0

# a clean tree: core/rc_a.{c,h}, params/rc_b.{c,h} that uses core
clean() {
  local d=$1
  rm -rf "$d"
  mkdir -p "$d/core" "$d/params"
  cat >"$d/core/rc_a.h" <<'C'
/* rc_a.h - a header */
#ifndef RC_A_H
#define RC_A_H
int rc_a(int x);
#endif
C
  cat >"$d/core/rc_a.c" <<'C'
/* rc_a.c - an exported function and helpers */
#include "core/rc_a.h"
#define RC_AI_ static inline __attribute__((always_inline))
#define RC_LIST(X) X(one) X(two)
RC_AI_ int rc_twice(int x) { return 2 * x; }
#define RC_NAME_(n) static const char rc_##n[] = #n;
RC_LIST(RC_NAME_)
static int rc_helper(int x) {
  return rc_twice(x) + (int)sizeof rc_one;
}
int rc_a(int x) { return rc_helper(x); }
C
  cat >"$d/params/rc_b.h" <<'C'
/* rc_b.h - a header of the floor above */
#ifndef RC_B_H
#define RC_B_H
#include "core/rc_a.h"
int rc_b(int x);
#endif
C
  cat >"$d/params/rc_b.c" <<'C'
/* rc_b.c - uses core; rc_b is used by main.c */
#include "params/rc_b.h"
int rc_b(int x) { return rc_a(x) + 1; }
C
  mkdir -p "$d/app"
  cat >"$d/app/main.c" <<'C'
/* main.c - the caller */
#include "params/rc_b.h"
int main(void) { return rc_b(1); }
C
}

# expect: shape.py on dir exits with code want and prints needle (if any)
expect() {
  local what=$1 dir=$2 want=$3 needle=${4:-}
  local out rc=0
  out=$(python3 "$shape" --root "$dir" 2>&1) || rc=$?
  if [ "$rc" != "$want" ]; then
    echo "FAIL $what: exit $rc, wanted $want"; echo "$out"; fail=1; return
  fi
  if [ -n "$needle" ] && ! grep -qF -- "$needle" <<<"$out"; then
    echo "FAIL $what: no \"$needle\" in"; echo "$out"; fail=1; return
  fi
  echo "ok   $what"
}

d="$tmp/t"
clean "$d"
expect "clean tree" "$d" 0 "0 export candidates; 0 breaches"

# a file of 1001 lines
clean "$d"
{ echo "/* long.c - long */"; for _ in $(seq 1000); do echo "/* x */"; done; } >"$d/core/rc_long.c"
expect "file length" "$d" 1 "file core/rc_long.c: 1001 lines (> 1000)"

# a function of 101 lines (name line to closing brace)
clean "$d"
{ echo "/* f.c */"; echo "static int rc_long_fn(void) {"; echo "  int x = 0;";
  for _ in $(seq 97); do echo "  x++;"; done; echo "  return x;"; echo "}";
  echo "int rc_f(void) { return rc_long_fn(); }"; } >"$d/params/rc_f.c"
echo "int rc_f(void); /* used by app */" >>"$d/app/main.c"
sed -i 's|return rc_b(1);|return rc_b(1) + rc_f();|' "$d/app/main.c"
expect "function length" "$d" 1 "function rc_long_fn (params/rc_f.c:2): 101 lines (> 100)"

# core includes a higher floor
clean "$d"
sed -i 's|#include "core/rc_a.h"|#include "core/rc_a.h"\n#include "params/rc_b.h"|' "$d/core/rc_a.c"
expect "floor" "$d" 1 "floor core/rc_a.c:3: includes params/rc_b.h (a higher floor)"

# two headers that include each other (one of them without its folder)
clean "$d"
printf '/* rc_c.h */\n#include "rc_d.h"\n' >"$d/params/rc_c.h"
printf '/* rc_d.h */\n#include "params/rc_c.h"\n' >"$d/params/rc_d.h"
expect "include cycle" "$d" 1 "cycle params/rc_c.h includes params/rc_d.h, which includes it back"

# an export used only in its own file (another file names it only in a comment)
clean "$d"
sed -i 's|^static int rc_helper|int rc_helper|' "$d/core/rc_a.c"
echo "/* rc_helper is mentioned here, not used */" >>"$d/app/main.c"
expect "export used only at home" "$d" 1 \
  "export rc_helper (core/rc_a.c:8) is used only in its own file"

# no tree at all is a usage error, not a pass
expect "empty root" "$tmp/none" 2 "no sources"

exit $fail

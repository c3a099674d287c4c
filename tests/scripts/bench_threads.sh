#!/usr/bin/env bash
# bench_threads.sh (scripts/) on a small sweep: each pair's ratio is its 1-thread
# wall over its 2-thread wall, the summary's min/median/max and count are those of
# the pairs' ratios, --timing adds the writer's CPU and the idle core time of the
# 2-thread run (numbers), and bad arguments exit 2 with a message.
#   tests/scripts/bench_threads.sh build/railcal
set -euo pipefail
cd "$(dirname "$0")/../.."
exe=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
bad() { echo "FAIL: $*" >&2; fail=1; }

sh scripts/bench_threads.sh --timing "$exe" 300 3 -- --keep failures > "$tmp/out" || bad "exit $?"
cat "$tmp/out"
grep -q -- "--samples 300 --keep failures: 3 pairs" "$tmp/out" || bad "the command line is not named"
# pair lines: pair w2 w1 ratio u2 u1 writer idle
awk '!/^#/ && !/^ratio/ {
       n++
       if (NF != 8) { print "FAIL: fields " NF ": " $0; bad = 1 }
       if ($1 != n) { print "FAIL: pair number " $1 " at line " n; bad = 1 }
       want = sprintf("%.3f", $3 / $2)
       if ($4 != want) { print "FAIL: ratio " $4 " is not " $3 "/" $2 " = " want; bad = 1 }
       if (!($7 > 0) || !($8 >= 0)) { print "FAIL: writer/idle not numbers: " $0; bad = 1 }
       r[n] = $4
     }
     /^ratio/ { summary = $0 }
     END {
       if (n != 3) { print "FAIL: " n " pair lines, not 3"; bad = 1 }
       # the median of three is the middle one; the count of those >= 1.9
       for (i = 1; i <= 3; i++) for (j = i + 1; j <= 3; j++) if (r[j] < r[i]) { t = r[i]; r[i] = r[j]; r[j] = t }
       ok = (r[1] >= 1.9) + (r[2] >= 1.9) + (r[3] >= 1.9)
       want = sprintf("ratio 2T/1T: min %.3f median %.3f max %.3f; %d of 3 pairs >= 1.9", r[1], r[2], r[3], ok)
       if (summary != want) { print "FAIL: summary \"" summary "\", not \"" want "\""; bad = 1 }
       exit bad
     }' "$tmp/out" || fail=1

# --one-core: the 1-thread run pinned to one CPU, the 2-thread run not (a stand-in
# railcal records the CPUs it may run on with its --threads)
if [ "$(nproc)" -ge 2 ]; then
  cat > "$tmp/fake" <<'FAKE'
#!/bin/sh
t=?
while [ $# -gt 0 ]; do [ "$1" = --threads ] && t=$2; shift; done
echo "$t $(sed -n 's/^Cpus_allowed_list:[[:space:]]*//p' /proc/self/status)" >> "$FAKE_LOG"
FAKE
  chmod +x "$tmp/fake"
  FAKE_LOG="$tmp/cpus" sh scripts/bench_threads.sh --one-core "$tmp/fake" 10 2 > "$tmp/out1" || bad "--one-core exit $?"
  grep -q "2 threads then 1 on one core (taskset -c [0-9]*)" "$tmp/out1" || bad "--one-core is not named"
  all=$(sed -n 's/^Cpus_allowed_list:[[:space:]]*//p' /proc/self/status)
  awk -v all="$all" '
    $1 == 1 { n1++; if ($2 !~ /^[0-9]+$/) { print "FAIL: 1 thread ran on CPUs " $2 ", not one"; bad = 1 } }
    $1 == 2 { n2++; if ($2 != all) { print "FAIL: 2 threads ran on CPUs " $2 ", not " all; bad = 1 } }
    END { if (n1 != 2 || n2 != 2) { print "FAIL: " n1 " 1-thread and " n2 " 2-thread runs, not 2 and 2"; bad = 1 }; exit bad }' \
    "$tmp/cpus" || fail=1
fi

# bad arguments
for args in "$exe 12x 2" "$exe 100 0" "/nonexistent/railcal 100 1"; do
  set +e
  # shellcheck disable=SC2086
  sh scripts/bench_threads.sh $args > /dev/null 2> "$tmp/err"
  rc=$?
  set -e
  [ "$rc" = 2 ] || bad "'$args' exited $rc, not 2"
  grep -q "bench_threads.sh: " "$tmp/err" || bad "'$args' printed no message"
done
exit $fail

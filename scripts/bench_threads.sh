#!/bin/sh
# bench_threads.sh - 2 threads against 1 for a whole batch command (issue 23
# goal 2, docs/performance.md): PAIRS pairs of the same sweep, 2 threads then 1
# one after the other (so a drift of the machine's speed hits both), each timed
# to the millisecond around the whole process, then the ratio of each pair and
# its minimum, median and maximum. With --timing, a third 2-thread run of each
# pair (not timed: RAILCAL_TIMING=1's clock reads slow it by 1-3 %) gives the
# writer thread's CPU and the idle core time that keep the ratio below 2 (its
# marks written to a file: never piped into a program that starts beside the
# command and takes a core from it). With --one-core, the 1-thread run is pinned
# to one CPU (taskset): its writer thread then shares the worker's core, and the
# ratio is 2 cores against 1 instead of 2 worker threads against 1 (whose writer
# has the second core to itself).
#   scripts/bench_threads.sh [--timing] [--one-core] [build/railcal] [SAMPLES] [PAIRS] [-- batch options...]
# A benchmark, not a test: run it on a quiet machine (load average < 1).
# One line per pair:
#   pair wall_2T_ms wall_1T_ms ratio user_2T_s user_1T_s [writer_cpu_ms idle_core_ms]
set -eu
timing=0
one_core=0
while :; do
  case "${1:-}" in
    --timing) timing=1; shift ;;
    --one-core) one_core=1; shift ;;
    *) break ;;
  esac
done
exe=${1:-build/railcal}
samples=${2:-40000}
pairs=${3:-12}
[ $# -ge 3 ] && shift 3 || shift $#
[ "${1:-}" = "--" ] && shift
file=params/scenarios/downshift_3_2_sweep.yaml
case $samples in '' | *[!0-9]*) echo "bench_threads.sh: SAMPLES must be a whole number, not '$samples'" >&2; exit 2 ;; esac
case $pairs in '' | *[!0-9]* | 0) echo "bench_threads.sh: PAIRS must be a whole number >= 1, not '$pairs'" >&2; exit 2 ;; esac
[ -x "$exe" ] || { echo "bench_threads.sh: no railcal at $exe (build it first)" >&2; exit 2; }
[ -r "$file" ] || { echo "bench_threads.sh: run it from the repository's top folder ($file not found)" >&2; exit 2; }
pin=""
if [ "$one_core" = 1 ]; then
  command -v taskset > /dev/null || { echo "bench_threads.sh: --one-core needs taskset (util-linux)" >&2; exit 2; }
  # the first CPU this process may run on
  cpu=$(taskset -cp $$ | sed 's/.*: *//; s/[-,].*//')
  pin="taskset -c $cpu"
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "# $(date -u +%FT%TZ) $(uname -n) $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'); load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "# $exe batch $file --samples $samples $*: $pairs pairs, 2 threads then 1$([ "$one_core" = 1 ] && echo " on one core ($pin)")"
# one run: threads -> "wall_ms user_s" (the 1-thread run pinned with --one-core)
run() {
  t=$1
  shift
  p=""
  [ "$t" = 1 ] && p=$pin
  rm -f "$tmp/s.db" "$tmp/s.db-wal" "$tmp/s.db-shm"
  t0=$(date +%s%N)
  # shellcheck disable=SC2086
  /usr/bin/time -f "%U" -o "$tmp/time" $p "$exe" batch "$file" --samples "$samples" \
    --threads "$t" --out "$tmp/s.db" --quiet "$@" > /dev/null
  t1=$(date +%s%N)
  echo "$(((t1 - t0) / 1000000)) $(tail -1 "$tmp/time")"
}
# with --timing: a third, untimed 2-thread run with RAILCAL_TIMING=1 for the marks
# (its clock reads slow the run: it is not one of the pair)
marked() {
  rm -f "$tmp/s.db" "$tmp/s.db-wal" "$tmp/s.db-shm"
  RAILCAL_TIMING=1 "$exe" batch "$file" --samples "$samples" --threads 2 --out "$tmp/s.db" \
    --quiet "$@" > /dev/null 2> "$tmp/marks"
}
# the writer's CPU and the workers' idle core time of the marked run [ms]
marks() {
  sed -n 's/.*writer done (its CPU in the store.s appends \([0-9.]*\) ms).*/\1/p' "$tmp/marks" | tr '\n' ' '
  sed -n 's/.*idle \([0-9.]*\) ms of core time.*/\1/p' "$tmp/marks"
}
echo "# pair wall_2T_ms wall_1T_ms ratio user_2T_s user_1T_s$([ "$timing" = 1 ] && echo ' writer_cpu_ms idle_core_ms')"
: > "$tmp/ratios"
i=1
while [ "$i" -le "$pairs" ]; do
  r2=$(run 2 "$@")
  r1=$(run 1 "$@")
  extra=""
  if [ "$timing" = 1 ]; then
    marked "$@"
    extra=" $(marks)"
  fi
  w2=${r2% *} w1=${r1% *}
  ratio=$(awk -v a="$w1" -v b="$w2" 'BEGIN { printf "%.3f", a / b }')
  echo "$ratio" >> "$tmp/ratios"
  echo "$i $w2 $w1 $ratio ${r2#* } ${r1#* }$extra"
  i=$((i + 1))
done
sort -n "$tmp/ratios" | awk -v want=1.9 '
  { r[NR] = $1; if ($1 >= want) ok++ }
  END {
    med = NR % 2 ? r[(NR + 1) / 2] : (r[NR / 2] + r[NR / 2 + 1]) / 2
    printf "ratio 2T/1T: min %.3f median %.3f max %.3f; %d of %d pairs >= %.1f\n", r[1], med, r[NR], ok, NR, want
  }'

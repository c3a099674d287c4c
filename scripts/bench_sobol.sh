#!/bin/sh
# bench_sobol.sh - the cost of Sobol indices (issue 21, docs/sensitivity.md):
# the runs of a saltelli sweep against the estimate itself (500 bootstrap
# resamples, 4 metrics + the failure indicator), REPEAT times each.
#   scripts/bench_sobol.sh [build/railcal] [REPEAT]
# A benchmark, not a test: it takes minutes. It prints one line per run:
#   case N d runs sweep_s estimate_s total_wall_s
set -eu
exe=${1:-build/railcal}
repeat=${2:-3}
sweep=params/scenarios/downshift_3_2_sweep.yaml
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "# $(date -u +%FT%TZ) $(uname -n) $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'); load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "# case N d runs sweep_s estimate_s total_wall_s"
one() { # name N extra-set...
  name=$1 n=$2
  shift 2
  for k in $(seq 1 "$repeat"); do
    rm -f "$tmp/b.db"*
    t0=$(date +%s.%N)
    "$exe" batch "$sweep" --plan saltelli --samples "$n" --threads 2 --quiet --out "$tmp/b.db" "$@" > "$tmp/out.txt"
    t1=$(date +%s.%N)
    runs=$(sed -n 's/.*of \([0-9]*\) (saltelli.*/\1/p' "$tmp/out.txt")
    sw=$(sed -n 's/.* threads, \([0-9.]*\) s,.*/\1/p' "$tmp/out.txt")
    es=$(sed -n 's/.*resamples of the row tuples; \([0-9.]*\) s$/\1/p' "$tmp/out.txt")
    d=$(sed -n 's/.* x \([0-9]*\) blocks.*/\1/p' "$tmp/out.txt")
    echo "$name $n $((d - 2)) $runs $sw $es $(echo "$t1 - $t0" | bc)"
  done
}
# d = 8: the shipped sweep without z; N = 2^14: 163 840 runs
one d8_N16384 16384 --set spread.scenario.z=none
# d = 10 (one more input), N = 1024: the estimate against the runs
one d10_N1024 1024 --set 'spread.gearbox.J_gear.3=±5%'

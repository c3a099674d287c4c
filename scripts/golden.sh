#!/usr/bin/env bash
# golden.sh - regenerate railcal's golden output set and compare it with tests/golden/.
#
# Usage: scripts/golden.sh [--check | --update | --out DIR] [RAILCAL]
#   RAILCAL    the binary to run (default build/railcal)
#   --check    regenerate into a scratch folder and compare with tests/golden/ byte for
#              byte; prints which files moved and their diff; exit 1 when any moved
#   --update   regenerate and replace tests/golden/ with the new set
#   --out DIR  regenerate into DIR (a new or empty folder) and stop there
#
# The set (run from the repository root, all paths relative to it):
#   sim/NAME.json, sim/NAME.txt, sim/NAME.trace.csv
#       `railcal sim --json`, the text summary and `--trace` of every file in
#       params/scenarios/ (a sweep or tune file simulates its base scenario with its
#       overrides at its own scenario.z); single runs first, then the others, each in
#       name order; a trace byte-identical to one of an earlier
#       file is stored as the line `same as OTHER.trace.csv`
#   sim/downshift_3_2_blockout_tune.p4_steps.csv
#       the P4 rows of its trace at every step (solver.trace_every=1,
#       outcome.t_block=2e-3): the steps around a stall that the trace skips
#   sweep/NAME.summary.txt, sweep/NAME.samples.csv, sweep/NAME.summary.csv
#       `railcal batch --samples 4000 --threads 2` of the two shipped sweeps: its text
#       summary, `export --csv` of the samples and of the summary table
#   tune/downshift_3_2_tune.{txt,history.csv,dcm,yaml}
#       `railcal tune` of the shipped tune file, cut to --maxeval 30 --samples 200
#       --validation-samples 400 (about 4 s instead of the full 300 x 400-sample run)
#
# Normalized (they differ between checkouts and runs, not between results): the program
# path in printed commands (-> railcal), the scratch folder (-> OUT), the absolute
# repository root (-> ROOT), a tuned overlay's base: path (relative when the checkout and the
# scratch folder are near each other; -> ROOT/params/...), wall-clock times and rates (-> T s, R samples/s).
set -euo pipefail
here=$(pwd -P)
cd "$(dirname "$0")/.."
root=$(pwd -P)

mode=out
dest=
bin=
while [ $# -gt 0 ]; do
  case "$1" in
    --check) mode=check ;;
    --update) mode=update ;;
    --out) mode=out; dest=${2:?--out needs a folder}; shift
           case "$dest" in /*) ;; *) dest=$here/$dest ;; esac ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed -e '$d' -e 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "golden.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
    *) case "$1" in /*) bin=$1 ;; *) bin=$here/$1 ;; esac ;;
  esac
  shift
done
if [ "$mode" = out ] && [ -z "$dest" ]; then
  echo "golden.sh: give --check, --update or --out DIR (see --help)" >&2; exit 2
fi
[ -n "$bin" ] || bin=$root/build/railcal
[ -x "$bin" ] || { echo "golden.sh: $bin: no railcal binary (build first)" >&2; exit 2; }
bin_abs=$(cd "$(dirname "$bin")" && pwd -P)/$(basename "$bin")

work=$(mktemp -d "${TMPDIR:-/tmp}/railcal_golden.XXXXXX")
trap 'rm -rf "$work"' EXIT
set_dir=$work/set
mkdir -p "$set_dir/sim" "$set_dir/sweep" "$set_dir/tune"

run() { "$bin_abs" "$@"; }

# every output through one filter: program path, scratch folder, root, times
normalize() {
  sed -e "s#$bin_abs#railcal#g" -e "s#$bin#railcal#g" -e "s#$root/build/railcal#railcal#g" \
      -e "s#$work#OUT#g" -e "s#$root#ROOT#g" \
      -e 's#^base: .*/params/scenarios/#base: ROOT/params/scenarios/#' \
      -e 's#[0-9][0-9.]* samples/s#R samples/s#g' \
      -e 's#, [0-9][0-9.]* s, #, T s, #g' \
      -e 's#evaluations in [0-9][0-9.]* s#evaluations in T s#g' \
      -e 's#\(validation: .*\), [0-9][0-9.]* s$#\1, T s#' \
      "$1" > "$1.n" && mv "$1.n" "$1"
}

# sim: JSON, text and trace of every shipped scenario, the single runs first
# (a sweep's or tune's trace then reads "same as" its base scenario's)
scenarios=$(grep -L -E '^(spread|tune):' params/scenarios/*.yaml
            grep -l -E '^(spread|tune):' params/scenarios/*.yaml)
for f in $scenarios; do
  name=$(basename "$f" .yaml)
  run sim "$f" --json --quiet > "$set_dir/sim/$name.json"
  run sim "$f" --quiet > "$set_dir/sim/$name.txt"
  run sim "$f" --quiet --trace "$work/trace.csv" > /dev/null
  same=
  for g in "$set_dir"/sim/*.trace.csv; do
    [ -e "$g" ] || continue
    if [ "$(head -c 8 "$g")" != "same as " ] && cmp -s "$g" "$work/trace.csv"; then
      same=$(basename "$g"); break
    fi
  done
  if [ -n "$same" ]; then
    echo "same as $same" > "$set_dir/sim/$name.trace.csv"
  else
    mv "$work/trace.csv" "$set_dir/sim/$name.trace.csv"
  fi
done

# the indexing of a block-out at every step (the stall and the step before it,
# which trace_every would skip): the P4 rows, t_block cut to 2 ms
run sim params/scenarios/downshift_3_2_blockout_tune.yaml --quiet --set solver.trace_every=1 \
  --set outcome.t_block=2e-3 --trace "$work/trace.csv" > /dev/null
awk -F, 'NR == 1 || $2 == "P4"' "$work/trace.csv" > "$set_dir/sim/downshift_3_2_blockout_tune.p4_steps.csv"

# sweeps: summary, samples and summary table of both shipped sweeps
for name in downshift_3_2_sweep upshift_2_3_sweep; do
  db=$work/$name.db
  run batch "params/scenarios/$name.yaml" --samples 4000 --threads 2 --out "$db" \
    --quiet > "$set_dir/sweep/$name.summary.txt"
  run export "$db" --csv > "$set_dir/sweep/$name.samples.csv"
  run export "$db" --csv --table summary > "$set_dir/sweep/$name.summary.csv"
done

# tune: a short run of the shipped tune file (history, DCM, overlay, printout)
t=$set_dir/tune/downshift_3_2_tune
run tune params/scenarios/downshift_3_2_tune.yaml --maxeval 30 --samples 200 \
  --validation-samples 400 --threads 2 --out "$work/tuned.yaml" --quiet > "$t.txt"
mv "$work/tuned_history.csv" "$t.history.csv"
mv "$work/tuned.dcm" "$t.dcm"
mv "$work/tuned.yaml" "$t.yaml"

find "$set_dir" -type f | while read -r f; do normalize "$f"; done

case "$mode" in
  out)
    mkdir -p "$dest"
    cp -r "$set_dir"/. "$dest"/
    echo "golden set written to $dest"
    ;;
  update)
    rm -rf tests/golden
    mkdir -p tests/golden
    cp -r "$set_dir"/. tests/golden/
    echo "tests/golden/ updated ($(find tests/golden -type f | wc -l) files," \
      "$(du -sh tests/golden | cut -f1))"
    ;;
  check)
    [ -d tests/golden ] || { echo "golden.sh: no tests/golden/ (run --update)" >&2; exit 2; }
    if diff -rq tests/golden "$set_dir" > "$work/moved.txt"; then
      echo "golden: all $(find "$set_dir" -type f | wc -l) outputs byte-identical to tests/golden/"
      exit 0
    fi
    echo "golden: outputs moved against tests/golden/ (stored -> now):"
    sed -e "s#$set_dir#now#g" "$work/moved.txt"
    # a bounded unified diff of each moved file (a trace can move on every row)
    diff -rq tests/golden "$set_dir" | sed -n 's#^Files \(.*\) and \(.*\) differ$#\1 \2#p' |
      while read -r old new; do
        echo
        diff -u --label "$old" --label "now/${new#"$set_dir"/}" "$old" "$new" > "$work/d" || true
        n=$(($(wc -l < "$work/d") - 2))
        head -n 42 "$work/d"
        [ "$n" -le 40 ] || echo "... ($n diff lines in all)"
      done
    echo
    echo "golden: if the change is intended, run scripts/golden.sh --update and explain it"
    exit 1
    ;;
esac

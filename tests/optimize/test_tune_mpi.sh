#!/bin/sh
# test_tune_mpi.sh - `mpirun -n P railcal tune` (optimize/rc_tune_run.c,
# batch/rc_mpi.c rc_mpi_map): every rank runs the optimizer, each evaluation's
# samples are split over the ranks and gathered to all. Against one process,
# byte for byte: the evaluation trace (history CSV, the tune tables of --db), the
# tuned overlay and DCM file, the --json result (timings and the rank count
# aside), with operating points, constraints and a trade-off front on 3 ranks of
# 1 thread, and without them on 2 ranks of 2 threads. A --maxtime run ends on
# rank 0's clock on every rank (no hang); a bad or different file on one rank
# stops the job before anything is written, naming the rank.
# RC_TEST_LIGHT=1 (set by ctest in a sanitizer build, ~14x slower): smaller runs.
# usage: test_tune_mpi.sh MPIEXEC RAILCAL SOURCE_DIR
set -eu
MPIEXEC=$1 RC=$2 SRC=$3
# absolute: the runs below work in their own directories
RC=$(cd "$(dirname "$RC")" && pwd)/$(basename "$RC")
SRC=$(cd "$SRC" && pwd)
BLOCKOUT=$SRC/params/scenarios/downshift_3_2_blockout_tune.yaml
PLAIN=$SRC/params/scenarios/downshift_3_2_tune.yaml
T=$(mktemp -d /tmp/rc_tune_mpi_XXXXXX)
trap 'rm -rf "$T"' EXIT
MPI="$MPIEXEC --oversubscribe --allow-run-as-root --mca btl self,vader"
# as test_mpi.sh: Open MPI's own allocations are reported as leaks under ASan
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0"
fail() { echo "FAIL: $*" >&2; exit 1; }
same() { cmp -s "$1" "$2" || { diff "$1" "$2" | head -5 >&2; fail "$3"; }; }
# run "$@" in directory $1 (made fresh), stdout to out.json
run_in() {
  d=$T/$1
  shift
  mkdir "$d"
  (cd "$d" && "$@" > out.json) || fail "$* exited $? (in $d)"
}
# what must not depend on the ranks, of the run in directory $1, into $1.cmp/
digest() {
  d=$T/$1 o=$T/$1.cmp
  mkdir "$o"
  for f in "$d"/*_history.csv "$d"/*.dcm; do cp "$f" "$o/"; done
  # the overlays name the run's wall time in their header
  for f in "$d"/*.yaml; do grep -v ' evaluations in ' "$f" > "$o/$(basename "$f")"; done
  sed -e 's/"wall_time": [^,]*, "validation_time": [^,]*, "threads": [0-9]*, //' \
      -e 's/, "ranks": [0-9]*//' "$d/out.json" > "$o/out.json"
  for t in tune_gains tune_validation tune_history tune_constraints tune_points tune_front; do
    sqlite3 "$d/t.db" ".dump $t" > "$o/$t.sql"
  done
  sqlite3 "$d/t.db" "SELECT param_file, algorithm, seed, samples, objective_kind, status FROM tune_run" \
    > "$o/tune_run.txt"
}
compare() { # dir dir what
  for f in "$T/$1.cmp"/*; do
    same "$f" "$T/$2.cmp/$(basename "$f")" "$3: $(basename "$f") differs"
  done
  [ "$(ls "$T/$1.cmp" | wc -l)" -eq "$(ls "$T/$2.cmp" | wc -l)" ] || fail "$3: other files"
}

# operating points, four constraints (ISRES+COBYLA) and a front of 2, on 3 ranks
NE=16 NS=20
[ "${RC_TEST_LIGHT:-0}" = 1 ] && NE=8 NS=6
OPTS="--maxeval $NE --samples $NS --validation-samples $((2 * NS)) --threads 1 --out tuned.yaml"
OPTS="$OPTS --db t.db --json --quiet"
run_in bo1 "$RC" tune "$BLOCKOUT" $OPTS --front E_f:mean --front-size 2
run_in bo3 $MPI -n 3 "$RC" tune "$BLOCKOUT" $OPTS --front E_f:mean --front-size 2
[ -s "$T/bo1/tuned_front2.yaml" ] || fail "the front was not written"
[ "$(wc -l < "$T/bo1/tuned_history.csv")" -eq $((NE + 1)) ] ||
  fail "expected $NE evaluations in the history"
grep -q '"ranks": 3' "$T/bo3/out.json" || fail "the JSON of 3 ranks does not say so"
digest bo1
digest bo3
compare bo1 bo3 "points, constraints and front on 3 ranks"

# no constraint (CRS2_LM+BOBYQA), 2 ranks of 2 threads against one of 1 thread:
# the downshift example without its constraints: block
sed -e "s|^base: |base: $SRC/params/scenarios/|" -e '/^  constraints:/,/P_f_peak:/d' \
  "$PLAIN" > "$T/plain.yaml"
PLAIN=$T/plain.yaml
grep -q "constraints:" "$PLAIN" && fail "the constraints of the plain example were not removed"
NE=24 NS=30
[ "${RC_TEST_LIGHT:-0}" = 1 ] && NE=12 NS=8
OPTS="--maxeval $NE --samples $NS --validation-samples $((2 * NS)) --out tuned.yaml --db t.db"
OPTS="$OPTS --json --quiet"
run_in pl1 "$RC" tune "$PLAIN" $OPTS --threads 1
run_in pl2 $MPI -n 2 "$RC" tune "$PLAIN" $OPTS --threads 2
grep -q "CRS2_LM" "$T/pl1/out.json" || fail "expected the default CRS2_LM+BOBYQA"
digest pl1
digest pl2
compare pl1 pl2 "2 ranks x 2 threads"

# --maxtime alone: every rank stops on rank 0's clock
mkdir "$T/mt"
(cd "$T/mt" && timeout 120 $MPI -n 3 "$RC" tune "$PLAIN" --maxeval 0 --maxtime 1.5 --samples 10 \
   --validation-samples 20 --threads 1 --out tuned.yaml --json --quiet > out.json) ||
  fail "--maxtime on 3 ranks exited $? (124: hung)"
grep -q '"reason": "[^"]*maxtime reached' "$T/mt/out.json" ||
  { cat "$T/mt/out.json" >&2; fail "--maxtime did not end the run"; }

# a missing file on rank 2: the job stops naming rank 2, nothing is written
mkdir "$T/bad"
set +e
(cd "$T/bad" && $MPI -n 2 "$RC" tune "$PLAIN" --maxeval 4 --samples 10 --threads 1 --quiet : \
   -n 1 "$RC" tune "$T/nowhere.yaml" --maxeval 4 --samples 10 --threads 1 --quiet \
   > /dev/null 2> err.txt)
code=$?
set -e
[ $code -ne 0 ] || fail "a missing file on rank 2 exited 0"
grep -q "rank 2 (.*nowhere.yaml" "$T/bad/err.txt" ||
  { cat "$T/bad/err.txt" >&2; fail "the message does not name rank 2 and the file"; }
[ ! -e "$T/bad/tuned.yaml" ] && [ ! -e "$T/bad/tuned_history.csv" ] || fail "the bad job wrote"

# another tune: section on rank 2 (here its --maxeval): stopped before the run
mkdir "$T/diff"
set +e
(cd "$T/diff" && $MPI -n 2 "$RC" tune "$PLAIN" --maxeval 4 --samples 10 --threads 1 --quiet : \
   -n 1 "$RC" tune "$PLAIN" --maxeval 5 --samples 10 --threads 1 --quiet \
   > /dev/null 2> err.txt)
code=$?
set -e
[ $code -eq 2 ] || fail "another study on rank 2 exited $code; expected 2"
grep -q "rank 2 (.*another study" "$T/diff/err.txt" ||
  { cat "$T/diff/err.txt" >&2; fail "the message does not name rank 2"; }
[ ! -e "$T/diff/tuned_history.csv" ] || fail "the job with another study wrote"
echo "tune mpi: all checks passed"

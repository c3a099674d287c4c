#!/bin/sh
# test_mpi_rare.sh - `mpirun -n R railcal rare` (batch/rc_rare_study.c over
# batch/rc_mpi.c's rc_mpi_eval): on 3 ranks (and 2 ranks of 2 threads) the JSON
# and every table of the database (the samples of every level, the levels, the
# meta with the estimate) equal one process's byte for byte; a database cut
# after a level resumes on 3 ranks to the same; a rank with other parameters
# stops the job before anything is written, naming the rank.
# usage: test_mpi_rare.sh MPIEXEC RAILCAL SOURCE_DIR
set -eu
MPIEXEC=$1 RC=$2 SRC=$3
F=$SRC/params/scenarios/rare/downshift_3_2_rare.yaml
T=$(mktemp -d /tmp/rc_mpi_rare_XXXXXX)
trap 'rm -rf "$T"' EXIT
MPI="$MPIEXEC --oversubscribe --allow-run-as-root --mca btl self,vader"
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0"
fail() { echo "FAIL: $*" >&2; exit 1; }
same() { cmp -s "$1" "$2" || { diff "$1" "$2" | head -5 >&2; fail "$3"; }; }
tables() { # db name: every table as CSV
  for q in "rare_meta ORDER BY key" "rare_inputs ORDER BY j" "rare_levels ORDER BY run, level" \
           "rare_samples ORDER BY run, level, k"; do
    sqlite3 -csv "$1" "SELECT * FROM $q" \
      || fail "the sqlite3 shell is needed (scripts/setup.sh installs it)"
  done > "$T/$2.csv"
}
OPTS="--failures SYNC_FAIL --n-level 200 --quiet --json"

"$RC" rare "$F" $OPTS --threads 1 --out "$T/one.db" > "$T/one.json"
tables "$T/one.db" one
grep -q '"reached": true' "$T/one.json" || fail "one process did not reach g <= 0"

$MPI -n 3 "$RC" rare "$F" $OPTS --threads 1 --out "$T/p3.db" > "$T/p3.json" || fail "mpirun -n 3 exited $?"
tables "$T/p3.db" p3
same "$T/one.json" "$T/p3.json" "the JSON of 3 ranks differs from one process"
same "$T/one.csv" "$T/p3.csv" "the database of 3 ranks differs from one process"

$MPI -n 2 "$RC" rare "$F" $OPTS --threads 2 --out "$T/p2.db" > "$T/p2.json" || fail "mpirun -n 2 exited $?"
tables "$T/p2.db" p2
same "$T/one.json" "$T/p2.json" "the JSON of 2 ranks x 2 threads differs"
same "$T/one.csv" "$T/p2.csv" "the database of 2 ranks x 2 threads differs"

# cut after level 1 (a killed job): resumed on 3 ranks, the same estimate and rows
cp "$T/p3.db" "$T/cut.db"
sqlite3 "$T/cut.db" "DELETE FROM rare_samples WHERE level >= 2; DELETE FROM rare_levels WHERE level >= 2;
  DELETE FROM rare_meta WHERE key IN ('p','cov','cov_max','lo95','hi95','model_runs','cov_lineage','dof','end');
  UPDATE rare_meta SET value = 'interrupted' WHERE key = 'status';"
$MPI -n 3 "$RC" rare "$F" $OPTS --threads 1 --out "$T/cut.db" --resume > "$T/cut.json" || fail "resume on 3 ranks exited $?"
tables "$T/cut.db" cut
same "$T/one.csv" "$T/cut.csv" "the resumed database differs"
python3 - "$T/one.json" "$T/cut.json" <<'PY' || fail "the resumed estimate differs"
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
assert all(a[k] == b[k] for k in ("p", "cov_lineage", "ci", "model_runs", "levels")), (a["p"], b["p"])
PY

# other parameters on rank 1: stopped before anything is written, rank 1 named
set +e
$MPI -n 1 "$RC" rare "$F" $OPTS --threads 1 --out "$T/diff.db" : \
     -n 1 "$RC" rare "$F" $OPTS --threads 1 --out "$T/diff.db" --set synchronizer.mu_solid=0.085 \
     > /dev/null 2> "$T/diff.err"
code=$?
set -e
[ $code -ne 0 ] || fail "different parameters on rank 1 exited 0"
grep -q "rank 1 (.*another study" "$T/diff.err" || { cat "$T/diff.err" >&2; fail "the message does not name rank 1"; }
[ ! -e "$T/diff.db" ] || fail "diff.db was written"
echo "mpi rare: all checks passed"

#!/bin/sh
# test_mpi.sh - `mpirun -n P railcal batch` (batch/rc_mpi.c): the database of a
# sweep over 3 ranks (and over 2 ranks of 2 threads) equals the single-process
# one byte for byte (samples and summary export, printed summary); --resume on 3
# ranks continues a cut database to the same rows; a rank with a bad or different
# parameter file stops the job before anything is written, naming the rank.
# usage: test_mpi.sh MPIEXEC RAILCAL SOURCE_DIR
set -eu
MPIEXEC=$1 RC=$2 SRC=$3
SWEEP=$SRC/params/scenarios/downshift_3_2_sweep.yaml
T=$(mktemp -d /tmp/rc_mpi_XXXXXX)
trap 'rm -rf "$T"' EXIT
MPI="$MPIEXEC --oversubscribe --allow-run-as-root --mca btl self,vader"
# under ASan, Open MPI's own allocations (its dlopen'ed components, hwloc) are
# reported as leaks at exit, none with a railcal frame: leak checks stay on in
# every other test, off for the ranks here
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0"
fail() { echo "FAIL: $*" >&2; exit 1; }
same() { cmp -s "$1" "$2" || { diff "$1" "$2" | head -5 >&2; fail "$3"; }; }
export_both() { # db name
  "$RC" export "$1" --csv > "$T/$2.csv"
  "$RC" export "$1" --csv --table summary > "$T/$2.sum.csv"
}

N=200
"$RC" batch "$SWEEP" --samples $N --threads 1 --out "$T/one.db" --quiet > "$T/one.txt"
export_both "$T/one.db" one

# 3 ranks of 1 thread (rank 0 writes, 2 compute)
$MPI -n 3 "$RC" batch "$SWEEP" --samples $N --threads 1 --batch-size 64 --out "$T/p3.db" --quiet > "$T/p3.txt" \
  || fail "mpirun -n 3 exited $?"
export_both "$T/p3.db" p3
same "$T/one.csv" "$T/p3.csv" "samples of 3 ranks differ from one process"
same "$T/one.sum.csv" "$T/p3.sum.csv" "summary of 3 ranks differs from one process"
tail -n +3 "$T/one.txt" > "$T/a.txt"; tail -n +3 "$T/p3.txt" > "$T/b.txt"
same "$T/a.txt" "$T/b.txt" "printed summary of 3 ranks differs"
grep -q "3 ranks x 1 thread," "$T/p3.txt" || fail "the header does not name the ranks"

# 2 ranks of 2 threads
$MPI -n 2 "$RC" batch "$SWEEP" --samples $N --threads 2 --out "$T/p2.db" --quiet > /dev/null || fail "mpirun -n 2 exited $?"
export_both "$T/p2.db" p2
same "$T/one.csv" "$T/p2.csv" "samples of 2 ranks x 2 threads differ"

# a database cut after sample 89 (a killed job) resumes on 3 ranks to the same rows
cp "$T/p3.db" "$T/cut.db"
sqlite3 "$T/cut.db" "DELETE FROM samples WHERE idx >= 90; UPDATE run SET status = 'running';" \
  || fail "the sqlite3 shell is needed (scripts/setup.sh installs it)"
$MPI -n 3 "$RC" batch "$SWEEP" --samples $N --threads 1 --out "$T/cut.db" --resume --quiet > /dev/null \
  || fail "resume on 3 ranks exited $?"
export_both "$T/cut.db" cut
same "$T/one.csv" "$T/cut.csv" "resumed samples differ"
same "$T/one.sum.csv" "$T/cut.sum.csv" "resumed summary differs"

# a missing file on rank 2: the job stops, naming rank 2, nothing is written
set +e
$MPI -n 2 "$RC" batch "$SWEEP" --samples $N --threads 1 --out "$T/bad.db" --quiet : \
     -n 1 "$RC" batch "$T/nowhere.yaml" --samples $N --threads 1 --out "$T/bad.db" --quiet \
     > /dev/null 2> "$T/bad.err"
code=$?
set -e
[ $code -ne 0 ] || fail "a missing file on rank 2 exited 0"
grep -q "rank 2 (" "$T/bad.err" || { cat "$T/bad.err" >&2; fail "the message does not name rank 2"; }
grep -q "nowhere.yaml" "$T/bad.err" || fail "the message does not name the file"
[ ! -e "$T/bad.db" ] || fail "bad.db was written"

# other effective parameters on rank 1: the job stops, naming rank 1
set +e
$MPI -n 1 "$RC" batch "$SWEEP" --samples $N --threads 1 --out "$T/diff.db" --quiet : \
     -n 2 "$RC" batch "$SWEEP" --samples $N --threads 1 --out "$T/diff.db" --quiet \
          --set synchronizer.mu_solid=0.085 > /dev/null 2> "$T/diff.err"
code=$?
set -e
[ $code -ne 0 ] || fail "different parameters on rank 1 exited 0"
grep -q "rank 1 (.*another study" "$T/diff.err" || { cat "$T/diff.err" >&2; fail "the message does not name rank 1"; }
[ ! -e "$T/diff.db" ] || fail "diff.db was written"
echo "mpi: all checks passed"

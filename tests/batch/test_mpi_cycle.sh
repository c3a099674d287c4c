#!/bin/sh
# test_mpi_cycle.sh - `mpirun -n R railcal cycle` (app/rc_cli_cycle.c over
# batch/rc_mpi.c's rc_mpi_batch_run, the events of the fleet a job list): a
# fleet of 3 WLTC vehicles (591 events, some failed) on 3 ranks and on 2 ranks
# of 2 threads gives one process's database (the events and the summary table
# as exported), --json and printed answers byte for byte, with --keep all and
# with --keep failures (the running tallies fed on rank 0); a database cut
# mid-fleet resumes on 3 ranks to the same; a --keep failures fleet on 3 ranks
# stopped by SIGTERM on rank 0 resumes on 3 ranks to the same; a shard run on 3
# ranks merges with single-process shards to the same; a rank with a missing file
# or other parameters stops the job before anything is written, naming the rank.
# usage: test_mpi_cycle.sh MPIEXEC RAILCAL SOURCE_DIR
set -eu
MPIEXEC=$1 RC=$2 SRC=$3
F=$SRC/params/scenarios/wltc_cold_start_cycle.yaml
T=$(mktemp -d /tmp/rc_mpi_cycle_XXXXXX)
trap 'if [ -n "${MPID:-}" ]; then kill -9 "$MPID" 2>/dev/null || true; fi; rm -rf "$T"' EXIT
MPI="$MPIEXEC --oversubscribe --allow-run-as-root --mca btl self,vader"
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0"
fail() { echo "FAIL: $*" >&2; exit 1; }
same() { cmp -s "$1" "$2" || { diff "$1" "$2" | head -5 >&2; fail "$3"; }; }
export_both() { # db name
  "$RC" export "$1" --csv > "$T/$2.csv"
  "$RC" export "$1" --csv --table summary > "$T/$2.sum.csv"
}
OPTS="--vehicles 3 --quiet"

for keep in all failures; do
  K="--keep $keep"
  "$RC" cycle "$F" $OPTS $K --threads 1 --out "$T/one$keep.db" > "$T/one$keep.txt"
  "$RC" cycle "$F" $OPTS $K --threads 1 --out "$T/one$keep.j.db" --json > "$T/one$keep.json"
  export_both "$T/one$keep.db" one$keep
  # the fleet has failed events (else the tallies and commands are not tested)
  grep -q '^cycle_failure,0:' "$T/one$keep.sum.csv" || fail "no failed event in one process's fleet"
  [ "$(grep -c ENGAGED "$T/one$keep.csv")" -eq 0 ] || [ "$keep" = all ] \
    || fail "--keep failures stored an engaged event"
  tail -n +3 "$T/one$keep.txt" > "$T/a.txt"
  for run in "3 1" "2 2"; do
    set -- $run
    name=p$1x$2$keep
    $MPI -n $1 "$RC" cycle "$F" $OPTS $K --threads $2 --batch-size 64 --out "$T/$name.db" \
      > "$T/$name.txt" || fail "mpirun -n $1 (--keep $keep) exited $?"
    $MPI -n $1 "$RC" cycle "$F" $OPTS $K --threads $2 --out "$T/$name.j.db" --json \
      > "$T/$name.json" || fail "mpirun -n $1 --json (--keep $keep) exited $?"
    export_both "$T/$name.db" $name
    same "$T/one$keep.csv" "$T/$name.csv" "events of $1 ranks x $2 threads (--keep $keep) differ"
    same "$T/one$keep.sum.csv" "$T/$name.sum.csv" "summary of $1 ranks x $2 threads (--keep $keep) differs"
    same "$T/one$keep.json" "$T/$name.json" "JSON of $1 ranks x $2 threads (--keep $keep) differs"
    tail -n +3 "$T/$name.txt" > "$T/b.txt"
    same "$T/a.txt" "$T/b.txt" "printed answers of $1 ranks x $2 threads (--keep $keep) differ"
    if [ "$2" = 1 ]; then threads="1 thread,"; else threads="$2 threads,"; fi
    grep -q "$1 ranks x $threads" "$T/$name.txt" || fail "the header does not name the ranks ($1 ranks x $threads)"
  done
done
# the events of --keep all that failed are the rows of --keep failures
grep -v ENGAGED "$T/oneall.csv" > "$T/failed.csv"
same "$T/failed.csv" "$T/onefailures.csv" "--keep failures rows are not the failed events"

# a database cut after event 299 (a killed job) resumes on 3 ranks to the same rows
cp "$T/p3x1all.db" "$T/cut.db"
sqlite3 "$T/cut.db" "DELETE FROM samples WHERE idx >= 300; DELETE FROM summary; UPDATE run SET status = 'running';" \
  || fail "the sqlite3 shell is needed (scripts/setup.sh installs it)"
$MPI -n 3 "$RC" cycle "$F" $OPTS --threads 1 --out "$T/cut.db" --resume --json > "$T/cut.json" \
  || fail "resume on 3 ranks exited $?"
export_both "$T/cut.db" cut
same "$T/oneall.csv" "$T/cut.csv" "resumed events differ"
same "$T/oneall.sum.csv" "$T/cut.sum.csv" "resumed summary differs"
same "$T/oneall.json" "$T/cut.json" "resumed JSON differs"

# the committed end of a --keep failures database (read only: 0 before it exists)
done_end() {
  [ -e "$1" ] && sqlite3 -readonly -cmd ".timeout 2000" "$1" "SELECT coalesce(max(\"end\"), 0) FROM done" \
    2>/dev/null || echo 0
}

# --keep failures on 3 ranks stopped by SIGTERM part way (every rank, as scancel
# or Ctrl-C does: rank 0 stops handing out, commits and saves the running tallies
# of what is committed), resumed on 3 ranks: one process's answers
V="--vehicles 12 --quiet --keep failures"
"$RC" cycle "$F" $V --threads 2 --out "$T/kf1.db" --json > "$T/kf1.json"
export_both "$T/kf1.db" kf1
$MPI -n 3 "$RC" cycle "$F" $V --threads 1 --batch-size 32 --out "$T/kf.db" --json \
  > /dev/null 2> "$T/kf.err" &
MPID=$!
i=0
while [ "$(done_end "$T/kf.db")" -lt 128 ]; do
  i=$((i + 1))
  [ $i -lt 600 ] || fail "no events committed after 60 s"
  kill -0 $MPID 2>/dev/null || fail "the job ended before the stop"
  sleep 0.05
done
kill -TERM $(pgrep -P $MPID) || fail "no ranks of the job found (pgrep -P)"
set +e
wait $MPID
code=$?
set -e
MPID=
[ $code -ne 0 ] || fail "the stopped job exited 0 (it ended before the stop landed?)"
have=$(done_end "$T/kf.db")
[ "$have" -lt 2364 ] || fail "the stopped job committed every event"
grep -q "continue with the same command and --resume" "$T/kf.err" || { cat "$T/kf.err" >&2; fail "no resume hint"; }
$MPI -n 3 "$RC" cycle "$F" $V --threads 1 --out "$T/kf.db" --resume --json > "$T/kfr.json" \
  || fail "resume of the stopped --keep failures fleet on 3 ranks exited $?"
export_both "$T/kf.db" kfr
same "$T/kf1.json" "$T/kfr.json" "resumed --keep failures JSON differs"
same "$T/kf1.csv" "$T/kfr.csv" "resumed --keep failures events differ"
same "$T/kf1.sum.csv" "$T/kfr.sum.csv" "resumed --keep failures summary differs"

# shard 2/3 on 3 ranks, 1/3 and 3/3 in one process each: merged, one process's study
for k in 1 3; do "$RC" cycle "$F" $V --threads 1 --shard $k/3 --out "$T/sh$k.db" > /dev/null; done
$MPI -n 3 "$RC" cycle "$F" $V --threads 1 --shard 2/3 --out "$T/sh2.db" > /dev/null \
  || fail "shard 2/3 on 3 ranks exited $?"
"$RC" merge "$T/sh1.db" "$T/sh2.db" "$T/sh3.db" --out "$T/shm.db" --json > "$T/shm.json" \
  || fail "merge of the shards exited $?"
export_both "$T/shm.db" shm
same "$T/kf1.json" "$T/shm.json" "merged shards' JSON differs"
same "$T/kf1.csv" "$T/shm.csv" "merged shards' events differ"
same "$T/kf1.sum.csv" "$T/shm.sum.csv" "merged shards' summary differs"

# a missing file on rank 2: the job stops, naming rank 2, nothing is written
set +e
$MPI -n 2 "$RC" cycle "$F" $OPTS --threads 1 --out "$T/bad.db" : \
     -n 1 "$RC" cycle "$T/nowhere.yaml" $OPTS --threads 1 --out "$T/bad.db" > /dev/null 2> "$T/bad.err"
code=$?
set -e
[ $code -ne 0 ] || fail "a missing file on rank 2 exited 0"
grep -q "rank 2 (.*nowhere.yaml" "$T/bad.err" || { cat "$T/bad.err" >&2; fail "the message does not name rank 2 and its file"; }
[ ! -e "$T/bad.db" ] || fail "bad.db was written"

# other parameters on rank 1: stopped before anything is written, rank 1 named
set +e
$MPI -n 1 "$RC" cycle "$F" $OPTS --threads 1 --out "$T/diff.db" : \
     -n 1 "$RC" cycle "$F" $OPTS --threads 1 --out "$T/diff.db" --set synchronizer.mu_solid=0.085 \
     > /dev/null 2> "$T/diff.err"
code=$?
set -e
[ $code -ne 0 ] || fail "different parameters on rank 1 exited 0"
grep -q "rank 1 (.*another study" "$T/diff.err" || { cat "$T/diff.err" >&2; fail "the message does not name rank 1"; }
[ ! -e "$T/diff.db" ] || fail "diff.db was written"
echo "mpi cycle: all checks passed"

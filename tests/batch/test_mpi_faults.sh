#!/bin/sh
# test_mpi_faults.sh - faults of an MPI job (batch/rc_mpi.c, docs/cluster.md):
#   kill      one worker rank of `mpirun -n 3 railcal batch` is killed (SIGKILL)
#             once rows are committed: the job exits non-zero, the database keeps
#             its committed prefix, and `--resume` on 3 ranks completes it to the
#             rows of one process, byte for byte;
#   diskfull  the database of rank 0 (the writer) is on a 200 kB tmpfs: the sweep
#             exits non-zero naming rank 0 and the cause, without hanging, what
#             was committed is readable, and `--resume` once the file system is
#             larger completes to the rows of one process; a tune whose --db
#             fills the disk stops every rank, naming rank 0, its history kept.
#             Needs mount(2) (root, CAP_SYS_ADMIN): skipped (exit 77) without.
# RC_TEST_LIGHT=1 (set by ctest in a sanitizer build, ~14x slower): fewer samples.
# usage: test_mpi_faults.sh kill|diskfull MPIEXEC RAILCAL SOURCE_DIR
set -eu
MODE=$1 MPIEXEC=$2 RC=$3 SRC=$4
# absolute: the tune below runs in the temporary directory
RC=$(cd "$(dirname "$RC")" && pwd)/$(basename "$RC")
SRC=$(cd "$SRC" && pwd)
SWEEP=$SRC/params/scenarios/downshift_3_2_sweep.yaml
T=$(mktemp -d /tmp/rc_mpif_XXXXXX)
MNT=$T/small
cleanup() {
  if [ -n "${MPID:-}" ]; then kill -9 "$MPID" 2>/dev/null || true; fi
  if mountpoint -q "$MNT" 2>/dev/null; then umount "$MNT" || true; fi
  rm -rf "$T"
}
trap cleanup EXIT
trap 'exit 1' INT TERM
MPI="$MPIEXEC --oversubscribe --allow-run-as-root --mca btl self,vader"
# as test_mpi.sh: Open MPI's own allocations are reported as leaks under ASan
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0"
fail() { echo "FAIL: $*" >&2; exit 1; }
same() { cmp -s "$1" "$2" || { diff "$1" "$2" | head -5 >&2; fail "$3"; }; }
# committed rows (read only: the shell must not create the file before railcal does)
rows() {
  [ -e "$1" ] && sqlite3 -readonly -cmd ".timeout 2000" "$1" "SELECT count(*) FROM samples" \
    2>/dev/null || echo 0
}
# the pid of rank $1 of the job tagged $2 (every process whose environment has both)
rank_pid() {
  for d in /proc/[0-9]*; do
    grep -qa "RC_FAULT_TAG=$2" "$d/environ" 2>/dev/null || continue
    if { tr '\0' '\n' < "$d/environ"; } 2>/dev/null | grep -qx "OMPI_COMM_WORLD_RANK=$1"; then
      echo "${d#/proc/}"
      return 0
    fi
  done
  return 1
}

case $MODE in
kill)
  # long enough (2 workers of 1 thread) that the kill lands mid-run, also on a loaded
  # machine (8000 samples could end before the poll below saw 128 committed rows)
  N=30000
  # instrumented builds: 600 samples could all be committed before the kill landed
  # (the job had ended: 600 of 600 rows, a sanitizer run of this round)
  [ "${RC_TEST_LIGHT:-0}" = 1 ] && N=4000
  "$RC" batch "$SWEEP" --samples $N --threads 1 --out "$T/one.db" --quiet > /dev/null
  "$RC" export "$T/one.db" --csv > "$T/one.csv"
  RC_FAULT_TAG=$T $MPI -x RC_FAULT_TAG -n 3 "$RC" batch "$SWEEP" --samples $N --threads 1 \
    --batch-size 64 --out "$T/k.db" --quiet > /dev/null 2> "$T/k.err" &
  MPID=$!
  # rank 2's process, then the first committed rows, then kill rank 2 outright
  i=0
  until pid=$(rank_pid 2 "$T"); do
    i=$((i + 1))
    [ $i -lt 600 ] || fail "rank 2 not found after 60 s"
    kill -0 $MPID 2>/dev/null || { cat "$T/k.err" >&2; fail "the job ended before rank 2 was found"; }
    sleep 0.1
  done
  i=0
  while [ "$(rows "$T/k.db")" -lt 128 ]; do
    i=$((i + 1))
    [ $i -lt 600 ] || fail "no rows committed after 60 s"
    kill -0 $MPID 2>/dev/null || fail "the job ended before rows were committed"
    sleep 0.1
  done
  kill -9 "$pid"
  set +e
  wait $MPID
  code=$?
  set -e
  MPID=
  [ $code -ne 0 ] || fail "the job with a killed rank exited 0"
  grep -q "rank 2" "$T/k.err" || { cat "$T/k.err" >&2; fail "mpirun does not name rank 2"; }
  have=$(rows "$T/k.db")
  [ "$have" -ge 128 ] && [ "$have" -lt $N ] ||
    fail "the killed job's database holds $have rows; expected its committed prefix (128 .. $N)"
  # the committed rows are the first ones of the single process, in order
  "$RC" export "$T/k.db" --csv > "$T/k.csv" || fail "export of the killed job's database failed"
  head -n $((have + 1)) "$T/one.csv" > "$T/one_prefix.csv"
  same "$T/one_prefix.csv" "$T/k.csv" "the committed rows differ from the single process"
  $MPI -n 3 "$RC" batch "$SWEEP" --samples $N --threads 1 --out "$T/k.db" --resume --quiet \
    > /dev/null || fail "--resume after the kill exited $?"
  "$RC" export "$T/k.db" --csv > "$T/k.csv"
  same "$T/one.csv" "$T/k.csv" "the resumed rows differ from the single process"
  echo "mpi kill: rank 2 killed at $have committed rows; resumed to the same $N rows"
  ;;
diskfull)
  mkdir "$MNT"
  if ! mount -t tmpfs -o size=300k tmpfs "$MNT" 2>/dev/null; then
    echo "SKIP: cannot mount a tmpfs here (needs root with CAP_SYS_ADMIN)"
    exit 77
  fi
  # 260 kB left: a new database (16 KiB pages) takes ~200 kB (with its WAL and
  # shared-memory file), the rest fills after a hundred rows or so
  head -c 40k /dev/zero > "$MNT/fill"
  N=1000
  [ "${RC_TEST_LIGHT:-0}" = 1 ] && N=400
  "$RC" batch "$SWEEP" --samples $N --threads 1 --out "$T/one.db" --quiet > /dev/null
  "$RC" export "$T/one.db" --csv > "$T/one.csv"
  set +e
  timeout 120 $MPI -n 3 "$RC" batch "$SWEEP" --samples $N --threads 1 --batch-size 64 \
    --out "$MNT/full.db" --quiet > /dev/null 2> "$T/full.err"
  code=$?
  set -e
  [ $code -ne 124 ] || fail "the job on a full disk hung (killed after 120 s)"
  [ $code -ne 0 ] || fail "the job on a full disk exited 0"
  grep -q "rank 0 (.*) failed: .*database or disk is full" "$T/full.err" ||
    { cat "$T/full.err" >&2; fail "the message does not name rank 0 and the full disk"; }
  have=$(rows "$MNT/full.db")
  [ "$have" -gt 0 ] && [ "$have" -lt $N ] || fail "the full disk kept $have rows"
  "$RC" export "$MNT/full.db" --csv > "$T/full.csv" || fail "export of the full database failed"
  head -n $((have + 1)) "$T/one.csv" > "$T/one_prefix.csv"
  same "$T/one_prefix.csv" "$T/full.csv" "the rows kept on the full disk differ"
  # room again: --resume completes the same rows
  rm "$MNT/fill"
  mount -o remount,size=16m "$MNT"
  $MPI -n 3 "$RC" batch "$SWEEP" --samples $N --threads 1 --out "$MNT/full.db" --resume --quiet \
    > /dev/null || fail "--resume with room again exited $?"
  "$RC" export "$MNT/full.db" --csv > "$T/full.csv"
  same "$T/one.csv" "$T/full.csv" "the resumed rows differ from the single process"

  # tune: the history in a --db on a nearly full disk; every rank stops (140 kB
  # left: a new --db is built whole under a private name before it is linked in,
  # so the disk must hold the new file, and fill during the evaluations)
  rm -f "$MNT"/full.db*
  mount -o remount,size=200k "$MNT"
  head -c 60k /dev/zero > "$MNT/fill"
  TUNE=$SRC/params/scenarios/downshift_3_2_blockout_tune.yaml
  set +e
  (cd "$T" && timeout 120 $MPI -n 3 "$RC" tune "$TUNE" --maxeval 2000 --samples 4 \
     --validation-samples 8 --threads 1 --out tf.yaml --db "$MNT/t.db" --quiet \
     > /dev/null 2> "$T/tune.err")
  code=$?
  set -e
  [ $code -ne 124 ] || fail "the tune on a full disk hung (killed after 120 s)"
  [ $code -ne 0 ] || fail "the tune on a full disk exited 0"
  grep -q "railcal tune: rank 0 (.*): .*database or disk is full" "$T/tune.err" ||
    { cat "$T/tune.err" >&2; fail "the tune's message does not name rank 0 and the full disk"; }
  n=$(sqlite3 "$MNT/t.db" "SELECT count(*) FROM tune_history") || fail "the tune history is unreadable"
  [ "$n" -gt 0 ] && [ "$n" -lt 2000 ] || fail "the tune history kept $n rows"
  [ ! -e "$T/tf.yaml" ] || fail "the tune on a full disk wrote its overlay"
  echo "mpi disk full: rank 0 named, $have rows kept and resumed; tune stopped at $n evaluations"
  ;;
*)
  fail "unknown mode $MODE"
  ;;
esac

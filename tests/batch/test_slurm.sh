#!/bin/bash
# test_slurm.sh - the Slurm scripts of docs/cluster.md under a real Slurm: a private
# single-node slurmctld + slurmd (scripts/slurm-local.sh) on this machine, then
#   sbatch --wait slurm_mpi.sh             (srun --mpi=pmix, rank 0 + workers)
#   the same, cancelled after its first committed batch, resubmitted: it resumes
#   sbatch --parsable --array=1-3 slurm_array.sh, then
#   sbatch --wait --dependency=afterok:$jid slurm_merge.sh
#   task 2 again (SHARDS=3 sbatch --array=2; without SHARDS refused), the merge again
# each `railcal export --csv` against a one-process `railcal batch --threads 1`;
# and that docs/cluster.md shows the slurm.conf slurm-local.sh writes.
# Skips (exit 77) without Slurm or root; RAILCAL_SLURM=require (CI) fails instead,
# RAILCAL_SLURM=skip skips it always (CI's mutants, scripts/mutate.sh).
# usage: test_slurm.sh RAILCAL SOURCE_DIR
set -euo pipefail
RC=$1 SRC=$2
SWEEP=$SRC/params/scenarios/downshift_3_2_sweep.yaml
fail() { echo "FAIL: $*" >&2; exit 1; }
skip() {
  [ "${RAILCAL_SLURM:-}" = require ] && fail "$* (RAILCAL_SLURM=require)"
  echo "SKIP: $*" >&2; exit 77
}
[ "${RAILCAL_SLURM:-}" != skip ] || { echo "SKIP: RAILCAL_SLURM=skip" >&2; exit 77; }
PATH=$PATH:/usr/sbin
for b in munged mungekey slurmctld slurmd sbatch; do
  command -v $b > /dev/null || skip "$b not installed (scripts/setup.sh --slurm installs slurm-wlm and munge)"
done
[ "$(id -u)" -eq 0 ] || skip "a private Slurm with SlurmUser=root needs root"

T=$(mktemp -d /tmp/rc_slurm_XXXXXX)
chmod 755 "$T"   # munged wants every directory above its socket searchable
# always: stop the daemons (and cancel what runs), remove the directory; on a
# failure first show the jobs' output and the daemons' logs
cleanup() {
  local rc=$?
  [ $rc -eq 0 ] || tail -n 30 "$T"/w/*.out "$T"/slurm/*.log >&2 2>/dev/null || true
  "$SRC/scripts/slurm-local.sh" stop "$T/slurm" || true
  rm -rf "$T"
  exit $rc
}
trap cleanup EXIT
"$SRC/scripts/slurm-local.sh" start "$T/slurm"
export SLURM_CONF=$T/slurm/slurm.conf
mkdir "$T/w"
cd "$T/w"
# docs/cluster.md shows the slurm.conf written (with DIR, the host name, the CPUs)
node=$(hostname -s)
sed -e "s#$T/slurm#DIR#g" -e "s/^SlurmctldHost=$node(/SlurmctldHost=\$(hostname -s)(/" \
    -e "s/^NodeName=$node /NodeName=\$(hostname -s) /" -e "s/ Nodes=$node / Nodes=\$(hostname -s) /" \
    -e "s/ CPUs=$(nproc) / CPUs=\$(nproc) /" -e "s/^SlurmctldPort=.*/SlurmctldPort=16817/" \
    -e "s/^SlurmdPort=.*/SlurmdPort=16818/" -e '/^#/d' "$SLURM_CONF" > conf.txt
sed -n '/^ClusterName=railcal$/,/^PartitionName=/p' "$SRC/docs/cluster.md" | cmp -s - conf.txt ||
  fail "the slurm.conf of docs/cluster.md is not the one slurm-local.sh writes: $(sed -n '/^ClusterName=railcal$/,/^PartitionName=/p' "$SRC/docs/cluster.md" | diff - conf.txt)"
export RAILCAL=$RC
# under ASan, Open MPI's own allocations are reported as leaks at exit
# (test_cluster_scripts.sh): leak checks off for the ranks here
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0"
# a job that hangs fails the test instead of the CI run
wait_job() { timeout 240 sbatch --wait "$@" > /dev/null || fail "sbatch --wait $* failed or timed out"; }

N=120
"$RC" batch "$SWEEP" --samples $N --threads 1 --out one.db --quiet > /dev/null
"$RC" export one.db --csv > one.csv

# the MPI script on one node: one task per CPU (rank 0 + nproc-1 workers); the
# script's own --nodes=2 --ntasks-per-node=2 are for a cluster
NP=$(nproc); [ "$NP" -ge 2 ] || NP=2
OUT=mpi.db wait_job --nodes=1 --ntasks-per-node="$NP" -o mpi.out \
  "$SRC/scripts/cluster/slurm_mpi.sh" "$SWEEP" $N
grep -q "$NP ranks x 1 thread," mpi.out || fail "slurm_mpi.sh did not run as one MPI job of $NP ranks: $(head -n 3 mpi.out)"
cmp -s one.csv mpi.csv || fail "slurm_mpi.sh under Slurm differs from one process"

# cancelled (scancel: SIGTERM to every rank, as at a time limit) a second after
# its database appeared: rank 0 commits the rows that came back; the same script
# submitted again resumes (railcal refuses an existing --out without --resume)
# to the rows of one uninterrupted process
NK=1500
"$RC" batch "$SWEEP" --samples $NK --threads 1 --out onek.db --quiet > /dev/null
"$RC" export onek.db --csv > onek.csv
jid=$(OUT=cut.db sbatch --parsable --nodes=1 --ntasks-per-node="$NP" -o cut1.out \
        "$SRC/scripts/cluster/slurm_mpi.sh" "$SWEEP" $NK)
running() { [ -n "$(squeue -h -j "$jid" -o %i 2>/dev/null)" ]; }
for _ in $(seq 1200); do [ -e cut.db ] || ! running && break; sleep 0.1; done
sleep 1
scancel "$jid"
for _ in $(seq 300); do running || break; sleep 0.1; done
! running || fail "job $jid still there 30 s after scancel"
rows=$(sqlite3 -readonly cut.db "select count(*) from samples") || fail "no database after scancel"
echo "cancelled with $rows of $NK rows committed"
[ "$rows" -lt $NK ] || echo "note: the job finished before scancel; the resume has nothing to do"
OUT=cut.db wait_job --nodes=1 --ntasks-per-node="$NP" -o cut2.out \
  "$SRC/scripts/cluster/slurm_mpi.sh" "$SWEEP" $NK
cmp -s onek.csv cut.csv || fail "slurm_mpi.sh resubmitted after scancel differs from one process"

# the job array (3 tasks, one shard each) and the merge step as a dependent job
jid=$(sbatch --parsable --array=1-3 "$SRC/scripts/cluster/slurm_array.sh" "$SWEEP" $N)
OUT=array.db wait_job --dependency=afterok:"${jid%%;*}" "$SRC/scripts/cluster/slurm_merge.sh"
for k in 1 2 3; do
  grep -q "shard $k/3" shard_$k.txt || fail "array task $k did not run shard $k/3: $(head -n 1 shard_$k.txt)"
done
cmp -s one.csv array.csv || fail "job array + merge under Slurm differs from one process"

# one task again (shard 2 lost): alone, --array=2 is an array of 1 task and the
# script refuses; with SHARDS=3 it is shard 2/3 again
rm shard_2.db array.db array.csv
if timeout 240 sbatch --wait --array=2 -o lone.out "$SRC/scripts/cluster/slurm_array.sh" "$SWEEP" $N > /dev/null; then
  fail "slurm_array.sh ran --array=2 without SHARDS"
fi
grep -q "array index 2 is no shard of 1..1" lone.out || fail "slurm_array.sh --array=2: $(cat lone.out)"
[ ! -e shard_2.db ] || fail "slurm_array.sh --array=2 without SHARDS wrote shard_2.db"
SHARDS=3 wait_job --array=2 "$SRC/scripts/cluster/slurm_array.sh" "$SWEEP" $N
OUT=array.db wait_job "$SRC/scripts/cluster/slurm_merge.sh"
cmp -s one.csv array.csv || fail "job array with task 2 resubmitted + merge differs from one process"
echo "slurm: all checks passed"

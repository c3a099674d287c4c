#!/bin/bash
# test_cluster_scripts.sh - the example scripts of docs/cluster.md run here without
# Slurm: slurm_array.sh with the job-array variables Slurm would set, then
# slurm_merge.sh; slurm_mpi.sh with an `srun` that stands in for Slurm's (mpirun
# -n $SLURM_NTASKS); mpirun_hostfile.sh on a localhost hostfile, plain and with
# SHARDS=2. Each result's CSV equals the single-process sweep's. First: each
# script is shown in docs/cluster.md as it is (one ```bash block equals the file).
# The same scripts under a real Slurm: test_slurm.sh.
# usage: test_cluster_scripts.sh MPIEXEC RAILCAL SOURCE_DIR
set -euo pipefail
MPIEXEC=$1 RC=$2 SRC=$3
SWEEP=$SRC/params/scenarios/downshift_3_2_sweep.yaml
T=$(mktemp -d /tmp/rc_cluster_XXXXXX)
trap 'rm -rf "$T"' EXIT
cd "$T"
fail() { echo "FAIL: $*" >&2; exit 1; }
N=120
export RAILCAL=$RC

mkdir blocks
awk -v dir=blocks '/^```bash$/ { n++; f = dir "/" n; printf "" > f; inb = 1; next }
                   /^```$/ && inb { inb = 0; close(f); next }
                   inb { print > f }' "$SRC/docs/cluster.md"
for s in slurm_mpi slurm_array slurm_merge mpirun_hostfile; do
  found=0
  for b in blocks/*; do cmp -s "$b" "$SRC/scripts/cluster/$s.sh" && found=1; done
  [ $found = 1 ] || fail "docs/cluster.md shows no \`\`\`bash block equal to scripts/cluster/$s.sh"
done
# under ASan, Open MPI's own allocations (its dlopen'ed components, hwloc) are
# reported as leaks at exit, none with a railcal frame: leak checks stay on in
# every other test, off for the ranks here
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0"
"$RC" batch "$SWEEP" --samples $N --threads 1 --out one.db --quiet > /dev/null
"$RC" export one.db --csv > one.csv

# the job array: 3 tasks, then the merge step
for k in 1 2 3; do
  SLURM_ARRAY_TASK_ID=$k SLURM_ARRAY_TASK_COUNT=3 SLURM_CPUS_PER_TASK=1 \
    bash "$SRC/scripts/cluster/slurm_array.sh" "$SWEEP" $N
done
OUT=array.db bash "$SRC/scripts/cluster/slurm_merge.sh" > /dev/null
cmp -s one.csv array.csv || fail "job array + merge differs from one process"

# the MPI batch script with a stand-in srun
mkdir bin
cat > bin/srun <<SH
#!/bin/sh
shift   # --mpi=...
exec $MPIEXEC --oversubscribe --allow-run-as-root --mca btl self,vader -n \$SLURM_NTASKS "\$@"
SH
chmod +x bin/srun
PATH=$T/bin:$PATH SLURM_NTASKS=3 SLURM_CPUS_PER_TASK=1 OUT=mpi.db \
  bash "$SRC/scripts/cluster/slurm_mpi.sh" "$SWEEP" $N
cmp -s one.csv mpi.csv || fail "slurm_mpi.sh differs from one process"

# mpirun over a hostfile, plain and as 2 shards merged
echo "localhost slots=3" > hosts.txt
export MPIRUN_FLAGS="--oversubscribe --allow-run-as-root --mca btl self,vader"
OUT=host.db bash "$SRC/scripts/cluster/mpirun_hostfile.sh" hosts.txt 3 "$SWEEP" $N
cmp -s one.csv host.csv || fail "mpirun_hostfile.sh differs from one process"
rm -f shard_*.db
SHARDS=2 OUT=hostsh.db bash "$SRC/scripts/cluster/mpirun_hostfile.sh" hosts.txt 2 "$SWEEP" $N > /dev/null
cmp -s one.csv hostsh.csv || fail "mpirun_hostfile.sh with SHARDS=2 differs from one process"
echo "cluster scripts: all checks passed"

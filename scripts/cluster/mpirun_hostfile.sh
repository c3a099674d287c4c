#!/bin/bash
# mpirun_hostfile.sh - the same sweep without Slurm: Open MPI's mpirun over the
# machines of a hostfile (one line per machine: "node1 slots=2"), then the CSV.
# With SHARDS=K it instead runs K shards one after another on the hostfile (each
# an MPI job with its own writer) and merges them: the layout for ~1000 ranks
# (docs/cluster.md). MPIRUN_FLAGS: e.g. "--oversubscribe --allow-run-as-root".
#   scripts/cluster/mpirun_hostfile.sh hosts.txt 4 params/scenarios/downshift_3_2_sweep.yaml 100000
set -euo pipefail
HOSTS=${1:?hostfile}
NP=${2:?ranks}
FILE=${3:?parameter file}
N=${4:-100000}
RAILCAL=${RAILCAL:-build/railcal}
OUT=${OUT:-night.db}
THREADS=${THREADS:-1}
read -r -a flags <<< "${MPIRUN_FLAGS:-}"
if [ -n "${SHARDS:-}" ]; then
  for k in $(seq 1 "$SHARDS"); do
    resume=(); [ -e "shard_$k.db" ] && resume=(--resume)
    mpirun "${flags[@]}" --hostfile "$HOSTS" -n "$NP" "$RAILCAL" batch "$FILE" --samples "$N" \
           --shard "$k/$SHARDS" --threads "$THREADS" --out "shard_$k.db" "${resume[@]}" --quiet > "shard_$k.txt"
  done
  "$RAILCAL" merge $(seq -f "shard_%g.db" 1 "$SHARDS") --out "$OUT"
else
  resume=(); [ -e "$OUT" ] && resume=(--resume)
  mpirun "${flags[@]}" --hostfile "$HOSTS" -n "$NP" "$RAILCAL" batch "$FILE" --samples "$N" \
         --threads "$THREADS" --out "$OUT" "${resume[@]}" --quiet
fi
"$RAILCAL" export "$OUT" --csv > "${OUT%.db}.csv"

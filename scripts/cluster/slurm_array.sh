#!/bin/bash
# slurm_array.sh - a sweep as a Slurm job array: task k of K runs shard k/K into
# shard_k.db (its own writer: no central writer, no MPI needed); merge afterwards
# with slurm_merge.sh (docs/cluster.md). Indices 1..K. A task that is resubmitted
# resumes its shard: `scontrol requeue JOBID_k`, or `SHARDS=K sbatch --array=k ...`
# (a new array of other indices has another SLURM_ARRAY_TASK_COUNT: SHARDS keeps K).
#   jid=$(sbatch --parsable --array=1-8 scripts/cluster/slurm_array.sh FILE 1000000)
#   sbatch --dependency=afterok:$jid scripts/cluster/slurm_merge.sh
#SBATCH --job-name=railcal-shard
#SBATCH --array=1-3
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=2
#SBATCH --time=01:00:00
#SBATCH --output=railcal-shard-%A_%a.out
set -euo pipefail
FILE=${1:?parameter file}
N=${2:-100000}
RAILCAL=${RAILCAL:-build/railcal}
K=${SHARDS:-${SLURM_ARRAY_TASK_COUNT:?run as a job array}}
k=${SLURM_ARRAY_TASK_ID:?run as a job array}
if [ "$k" -lt 1 ] || [ "$k" -gt "$K" ]; then
  echo "slurm_array.sh: array index $k is no shard of 1..$K: submit --array=1-K," \
       "or SHARDS=K with only some of the indices" >&2
  exit 2
fi
OUT=${SHARD_DIR:-.}/shard_$k.db
resume=()
[ -e "$OUT" ] && resume=(--resume)
"$RAILCAL" batch "$FILE" --samples "$N" --shard "$k/$K" --threads "${SLURM_CPUS_PER_TASK:-1}" \
           --out "$OUT" "${resume[@]}" --quiet > "${OUT%.db}.txt"

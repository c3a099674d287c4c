#!/bin/bash
# slurm_merge.sh - the merge step after slurm_array.sh: shard_*.db into night.db.
# Refuses (exit 2, nothing written) shards of different studies, a shard twice,
# and missing ranges (listed); PARTIAL=1 merges what is there.
#SBATCH --job-name=railcal-merge
#SBATCH --ntasks=1
#SBATCH --time=00:30:00
#SBATCH --output=railcal-merge-%j.out
set -euo pipefail
RAILCAL=${RAILCAL:-build/railcal}
OUT=${OUT:-night.db}
partial=()
[ "${PARTIAL:-0}" = 1 ] && partial=(--partial)
"$RAILCAL" merge "${SHARD_DIR:-.}"/shard_*.db --out "$OUT" "${partial[@]}"
"$RAILCAL" export "$OUT" --csv > "${OUT%.db}.csv"

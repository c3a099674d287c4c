#!/bin/bash
# slurm_mpi.sh - one sweep over all the ranks of a Slurm allocation (docs/cluster.md).
# Rank 0 hands out chunks of samples and writes night.db; every rank (rank 0 too)
# computes on its cpus-per-task OpenMP threads. Resubmitting the same script after a kill or
# a time-out continues the sweep (--resume) to the same rows.
#   sbatch scripts/cluster/slurm_mpi.sh params/scenarios/downshift_3_2_sweep.yaml 1000000
#SBATCH --job-name=railcal-mpi
#SBATCH --nodes=2
#SBATCH --ntasks-per-node=2
#SBATCH --cpus-per-task=1
#SBATCH --time=01:00:00
#SBATCH --output=railcal-mpi-%j.out
set -euo pipefail
FILE=${1:?parameter file}
N=${2:-100000}
OUT=${OUT:-night.db}
RAILCAL=${RAILCAL:-build/railcal}
resume=()
[ -e "$OUT" ] && resume=(--resume)
# srun starts one railcal per task, which find each other through Slurm's PMIx
# (Debian's Open MPI has no PMI2 support: SRUN_MPI=pmi2 for an MPI that needs it)
srun --mpi="${SRUN_MPI:-pmix}" "$RAILCAL" batch "$FILE" --samples "$N" \
     --threads "${SLURM_CPUS_PER_TASK:-1}" --out "$OUT" "${resume[@]}" --quiet
"$RAILCAL" export "$OUT" --csv > "${OUT%.db}.csv"

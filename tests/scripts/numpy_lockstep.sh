#!/bin/bash
# numpy_lockstep.sh - scripts/bench_numpy_lockstep.py's numpy model against railcal on a small sweep holding every outcome it covers (exit 77, SKIP, without numpy).
# usage: tests/scripts/numpy_lockstep.sh RAILCAL (from the repository root)
#
# The shipped downshift sweep with thicker clutch oil (mu_cd 0.042 Pa s, +33 %, its
# +-20 % spread around that) and t_max 0.3 s: of its first 40 samples 22 engage, 15
# fail to synchronize, 2 are cut off by t_max in P3 (TIMEOUT) and 1 in P4 (BLOCKOUT).
# Every outcome and every t_engage must be bit for bit railcal's.
set -u
railcal=${1:?usage: numpy_lockstep.sh RAILCAL}
if ! [ -x /usr/bin/python3 ] || ! /usr/bin/python3 -c 'import numpy' 2>/dev/null; then
  echo "SKIP: /usr/bin/python3 has no numpy (scripts/setup.sh --bench installs python3-numpy)"
  exit 77
fi
exec /usr/bin/python3 scripts/bench_numpy_lockstep.py validate \
  params/scenarios/downshift_3_2_sweep.yaml --railcal "$railcal" --samples 40 --threads 1 \
  --set clutch_drag.mu_cd=0.042 --set solver.t_max=0.3 \
  --require ENGAGED,SYNC_FAIL,TIMEOUT,BLOCKOUT

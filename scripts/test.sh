#!/usr/bin/env bash
# test.sh - set up (packages + build) and run every test through ctest.
# Usage: scripts/test.sh [--sanitize] [--slurm]   (--sanitize: ASan + UBSan build in
# build-asan/; --slurm: also install slurm-wlm + munge so batch/slurm runs, setup.sh)
# Ends with the wall time of each part: "test.sh: setup+build N s, ctest N s".
set -euo pipefail
cd "$(dirname "$0")/.."
build=build
for a in "$@"; do [ "$a" = "--sanitize" ] && build=build-asan; done
t0=$(date +%s)
scripts/setup.sh "$@"
t1=$(date +%s)
ctest --test-dir "$build" --output-on-failure -j "$(nproc)"
echo "test.sh: setup+build $((t1 - t0)) s, ctest $(( $(date +%s) - t1 )) s"

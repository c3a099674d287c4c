#!/usr/bin/env bash
# test.sh - set up (packages + build) and run every test through ctest.
# Usage: scripts/test.sh [--sanitize] [--slurm]   (--sanitize: ASan + UBSan build in
# build-asan/; --slurm: also install slurm-wlm + munge so batch/slurm runs, setup.sh)
set -euo pipefail
cd "$(dirname "$0")/.."
build=build
for a in "$@"; do [ "$a" = "--sanitize" ] && build=build-asan; done
scripts/setup.sh "$@"
ctest --test-dir "$build" --output-on-failure -j "$(nproc)"

#!/bin/sh
# bench_subset_coverage.sh - the known-p checks of subset simulation (issue 20,
# docs/rare.md "Checks") over more seeds than the test's 200: the ctest
# batch/subset binary with RC_SUBSET_SEEDS=SEEDS (seeds 5000 ..), printing per
# limit state the coverage of the 95 % interval, the mean of p-hat against p (in
# standard errors and %), the spread of ln p-hat and the lineage s. A benchmark:
# it asserts nothing (the test asserts the 200-seed figures).
#   scripts/bench_subset_coverage.sh [SEEDS] [BUILD_DIR]     (default 1000, build)
set -eu
cd "$(dirname "$0")/.."
seeds=${1:-1000}
build=${2:-build}
t=$(find "$build" -name test_batch_subset -type f | head -1)
[ -n "$t" ] || { echo "bench_subset_coverage: no test_batch_subset under $build (build first)" >&2; exit 2; }
echo "# $(date -u +%FT%TZ) $(uname -n), N = 1000, p0 = 0.1, $seeds seeds from 5000; load $(cut -d' ' -f1-3 /proc/loadavg)"
RC_SUBSET_SEEDS=$seeds "$t" 2>&1 | grep 'p-hat'

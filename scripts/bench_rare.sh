#!/bin/sh
# bench_rare.sh - subset simulation at full size (issue 20, docs/rare.md): the
# ppm example to CoV <= 20 % (the speed target: p ~ 1e-6 in <= 2e5 model runs),
# the ~1e-3 example against its plain Monte-Carlo reference over several seeds,
# and the analytic coverage checks (200 seeds per limit state).
#   scripts/bench_rare.sh [build/railcal] [SEEDS]
# A benchmark, not a test: it takes minutes. One line per run:
#   case seed p lo95 hi95 cov_lineage dof cov cov_max model_runs wall_s overlaps_reference
set -eu
exe=${1:-build/railcal}
seeds=${2:-3}
dir=params/scenarios/rare
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "# $(date -u +%FT%TZ) $(uname -n) $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'); load $(cut -d' ' -f1-3 /proc/loadavg)"
ref=$(sed -n 's/^reference //p' tests/app/rare_reference.txt)
echo "# reference (plain MC): p lo95 hi95 samples = $ref"
echo "# case seed p lo95 hi95 cov_lineage dof cov cov_max model_runs wall_s overlaps_reference"
one() { # case file seed extra...
  name=$1 file=$2 seed=$3
  shift 3
  rm -f "$tmp/r.db"*
  t0=$(date +%s.%N)
  "$exe" rare "$file" --failures SYNC_FAIL --seed "$seed" --threads 2 --quiet --json \
    --out "$tmp/r.db" "$@" > "$tmp/r.json"
  t1=$(date +%s.%N)
  python3 - "$tmp/r.json" "$name" "$seed" "$(echo "$t1 - $t0" | bc)" $ref <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
lo, hi = r["ci"]
rp, rlo, rhi = float(sys.argv[5]), float(sys.argv[6]), float(sys.argv[7])
ov = "yes" if lo <= rhi and rlo <= hi else "no"
print(sys.argv[2], sys.argv[3], "%.4g %.4g %.4g %.3f %.1f %.3f %.3f %d %s" % (r["p"], lo, hi, r["cov_lineage"], r["dof"], r["cov"], r["cov_max"], r["model_runs"], sys.argv[4]), ov if sys.argv[2] == "1e-3" else "-")
PY
}
for s in $(seq 1 "$seeds"); do one ppm "$dir/downshift_3_2_ppm.yaml" "$s" --target-cov 0.2; done
for s in $(seq 1 "$seeds"); do one 1e-3 "$dir/downshift_3_2_rare.yaml" "$s"; done
# the analytic limit states (the ctest batch/subset binary prints its coverage lines)
t=$(find "$(dirname "$exe")" -name test_batch_subset -type f | head -1)
[ -n "$t" ] && "$t" 2>&1 | grep 'p-hat' || true

#!/usr/bin/env bash
# setup.sh - install the Debian packages railcal needs (only those missing) and
# build it into build/ (Release). Usage: scripts/setup.sh [--sanitize] [--slurm] [--bench] [BUILD_DIR]
# --slurm also installs Debian's slurm-wlm and munge, for the test of the Slurm
# scripts under a real single-node Slurm (scripts/slurm-local.sh, docs/cluster.md);
# without it that test is skipped. CI (.ci/run) passes it.
# --bench also installs the benchmark tools of docs/performance.md: hyperfine, and
# python3-numpy for scripts/bench_numpy_lockstep.py (not railcal dependencies)
set -euo pipefail
cd "$(dirname "$0")/.."

sanitize=OFF
slurm=0
bench=0
build=build
for a in "$@"; do
  case "$a" in
    --sanitize) sanitize=ON; build=build-asan ;;
    --slurm) slurm=1 ;;
    --bench) bench=1 ;;
    -h|--help) sed -n '2,8p' "$0"; exit 0 ;;
    *) build="$a" ;;
  esac
done

# build tools and libraries: libyaml, NLopt, cmocka, SQLite, Random123, OpenMP
# (gcc's libgomp), GSL (Sobol sequences), gnuplot for plots, Open MPI for sweeps
# over many nodes (docs/cluster.md; a build without it works as before); the
# tests also run python3 (scripts/shape.py, the MPI test's checks), bc (the
# docs test's timings), time (/usr/bin/time -v in the docs' measurements) and
# procps (pgrep in tests/batch/test_mpi_cycle.sh, pkill in docs/cluster.md)
packages=(build-essential cmake pkg-config libyaml-dev libnlopt-dev libcmocka-dev
          libsqlite3-dev librandom123-dev libgsl-dev gnuplot-nox libopenmpi-dev openmpi-bin
          sqlite3 python3 bc time procps)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# opt-in: the benchmark tools
if [ "$bench" = 1 ]; then
  for p in hyperfine python3-numpy; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
fi
# opt-in: a laptop needs no Slurm. Without recommends: slurm-wlm's recommended
# plugins (HDF5, InfluxDB, IPMI, ...) are ~30 packages the single-node test
# does not use
slurm_missing=()
if [ "$slurm" = 1 ]; then
  for p in slurm-wlm munge; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || slurm_missing+=("$p")
  done
fi
if [ ${#missing[@]} -gt 0 ] || [ ${#slurm_missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]} ${slurm_missing[*]}" >&2
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo=sudo
  $sudo apt-get update -qq
  [ ${#missing[@]} -eq 0 ] ||
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}" >/dev/null
  # the packages' own slurmctld/slurmd/munge services are not needed (and in a
  # container policy-rc.d keeps them from starting)
  [ ${#slurm_missing[@]} -eq 0 ] ||
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends \
      "${slurm_missing[@]}" >/dev/null
fi

werror=OFF
[ "${CI:-}" = "true" ] && werror=ON
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DRAILCAL_WERROR="$werror" \
      -DRAILCAL_SANITIZE="$sanitize" >/dev/null
cmake --build "$build" -j "$(nproc)"
echo "setup: built $build/railcal" >&2

#!/usr/bin/env bash
# setup.sh - install the Debian packages railcal needs (only those missing) and
# build it into build/ (Release). Usage: scripts/setup.sh [--sanitize] [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."

sanitize=OFF
build=build
for a in "$@"; do
  case "$a" in
    --sanitize) sanitize=ON; build=build-asan ;;
    -h|--help) sed -n '2,3p' "$0"; exit 0 ;;
    *) build="$a" ;;
  esac
done

# build tools and libraries: libyaml, NLopt, cmocka, SQLite, Random123, OpenMP
# (gcc's libgomp), GSL (Sobol sequences), gnuplot for plots, Open MPI for sweeps
# over many nodes (docs/cluster.md; a build without it works as before)
packages=(build-essential cmake pkg-config libyaml-dev libnlopt-dev libcmocka-dev
          libsqlite3-dev librandom123-dev libgsl-dev gnuplot-nox libopenmpi-dev openmpi-bin
          sqlite3)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}" >&2
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo=sudo
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}" >/dev/null
fi

werror=OFF
[ "${CI:-}" = "true" ] && werror=ON
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DRAILCAL_WERROR="$werror" \
      -DRAILCAL_SANITIZE="$sanitize" >/dev/null
cmake --build "$build" -j "$(nproc)"
echo "setup: built $build/railcal" >&2

#!/usr/bin/env bash
# coverage.sh - line and branch coverage of the test suite, per file and per folder
# (gcovr over a separate -O0 --coverage build in build-cov/; tests/ excluded).
# Usage: scripts/coverage.sh [--check] [--html DIR]
#   --check     exit 1 unless core/ has >= 98 % lines and >= 90 % branches, every
#               other folder >= 90 % lines, and every test passed
#   --html DIR  also write gcovr's HTML detail pages (one per source file) to DIR
# Installs gcovr (Debian package) when it is missing.
set -euo pipefail
cd "$(dirname "$0")/.."

check=0
html=""
build=build-cov
while [ $# -gt 0 ]; do
  case "$1" in
    --check) check=1 ;;
    --html) html="${2:?--html needs a directory}"; shift ;;
    -h|--help) sed -n '2,8p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "coverage: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done

if ! command -v gcovr >/dev/null 2>&1; then
  echo "coverage: installing gcovr" >&2
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo=sudo
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq gcovr >/dev/null
fi
py=/usr/bin/python3
[ -x "$py" ] || py=python3

# a build of its own: no optimization (every line and branch where the source has
# it), no LTO, gcov instrumentation with atomic counters (OpenMP workers and
# parallel test processes would otherwise race them into negative counts)
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Debug -DRAILCAL_LTO=OFF -DRAILCAL_SANITIZE=OFF \
      -DRAILCAL_WERROR=OFF -DCMAKE_C_FLAGS="-O0 --coverage -fprofile-update=atomic" \
      -DCMAKE_EXE_LINKER_FLAGS="--coverage" >/dev/null
cmake --build "$build" -j "$(nproc)" >"$build/build.log" 2>&1 || { tail -30 "$build/build.log" >&2; exit 2; }
find "$build" -name '*.gcda' -delete
tests_failed=0
ctest --test-dir "$build" -j "$(nproc)" --output-on-failure >"$build/ctest.log" 2>&1 ||
  { tests_failed=1; grep -E 'Failed|Timeout|Exception' "$build/ctest.log" >&2; echo "coverage: tests fail (figures below still count them)" >&2; }

# source folders only (tests/ and generated files out)
filters=()
for d in core params batch optimize results report app; do
  [ -d "$d" ] && filters+=(--filter "$d/")
done
gcovr -r . --object-directory "$build" "${filters[@]}" --exclude 'tests/' \
      --exclude-unreachable-branches --exclude-directories '.*/CMakeFiles/[0-9.]+' --json-summary "$build/coverage.json" >/dev/null
if [ -n "$html" ]; then
  mkdir -p "$html"
  gcovr -r . --object-directory "$build" "${filters[@]}" --exclude 'tests/' \
        --exclude-unreachable-branches --exclude-directories '.*/CMakeFiles/[0-9.]+' --html-details "$html/index.html" >/dev/null
fi

"$py" - "$build/coverage.json" "$check" "$tests_failed" "$build/ctest.log" <<'EOF'
import json, sys
data = json.load(open(sys.argv[1]))
check = sys.argv[2] == "1"
tests_failed = sys.argv[3] == "1"
def pct(c, t):
    return 100.0 * c / t if t else 100.0
folders = {}
print(f"{'file':<34} {'lines':>6} {'line %':>7} {'branches':>9} {'branch %':>9}")
for f in sorted(data["files"], key=lambda f: f["filename"]):
    name = f["filename"]
    lc, lt, bc, bt = f["line_covered"], f["line_total"], f["branch_covered"], f["branch_total"]
    print(f"{name:<34} {lt:>6} {pct(lc, lt):>6.1f}% {bt:>9} {pct(bc, bt):>8.1f}%")
    d = folders.setdefault(name.split("/")[0], [0, 0, 0, 0])
    for i, v in enumerate((lc, lt, bc, bt)):
        d[i] += v
print()
print(f"{'folder':<34} {'lines':>6} {'line %':>7} {'branches':>9} {'branch %':>9}  threshold")
fail = []
for name, (lc, lt, bc, bt) in sorted(folders.items()):
    lp, bp = pct(lc, lt), pct(bc, bt)
    if name == "core":
        want, ok = ">= 98 % lines, >= 90 % branches", lp >= 98.0 and bp >= 90.0
    else:
        want, ok = ">= 90 % lines", lp >= 90.0
    if not ok:
        fail.append(name)
    print(f"{name + '/':<34} {lt:>6} {lp:>6.1f}% {bt:>9} {bp:>8.1f}%  {want}: {'ok' if ok else 'BELOW'}")
lc, lt, bc, bt = (sum(v[i] for v in folders.values()) for i in range(4))
print(f"{'total':<34} {lt:>6} {pct(lc, lt):>6.1f}% {bt:>9} {pct(bc, bt):>8.1f}%")
if tests_failed:
    print(f"coverage: FAIL: the suite does not pass (see {sys.argv[4]})", file=sys.stderr)
if fail:
    print(f"coverage: FAIL: below the threshold: {', '.join(f + '/' for f in fail)}", file=sys.stderr)
if fail or tests_failed:
    if check:
        sys.exit(1)
else:
    print("coverage: PASS: every folder meets its threshold, every test passed")
EOF

#!/usr/bin/env bash
# fuzz.sh - build the libFuzzer harnesses (fuzz/) with clang into build-fuzz/
# and run each for its share of the time; exit 1 on any finding (crash,
# sanitizer report, leak, timeout, out of memory) or on a failing regression.
# Usage: scripts/fuzz.sh [--time S] [--only NAME] [--no-regressions]
#   --time S          total fuzzing time, split evenly over the harnesses (60)
#   --only NAME       run one harness (params or set)
#   --no-regressions  skip replaying fuzz/regressions/ first
# The corpus grows in build-fuzz/corpus/NAME (kept between runs); findings go to
# build-fuzz/artifacts/NAME/. See docs/fuzzing.md.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD

total=60
only=""
regressions=1
while [ $# -gt 0 ]; do
  case "$1" in
    --time) total="$2"; shift ;;
    --only) only="$2"; shift ;;
    --no-regressions) regressions=0 ;;
    -h|--help) sed -n '2,10p' "$0"; exit 0 ;;
    *) echo "fuzz.sh: unknown argument $1 (see --help)" >&2; exit 2 ;;
  esac
  shift
done
case "$total" in ''|*[!0-9]*) echo "fuzz.sh: --time takes whole seconds" >&2; exit 2 ;; esac
start=$(date +%s)

# clang with its sanitizer and libFuzzer runtimes, llvm (llvm-symbolizer for
# readable stack traces), and the libraries of params/
packages=(clang libclang-rt-dev llvm cmake pkg-config libyaml-dev libgsl-dev librandom123-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "fuzz.sh: installing ${missing[*]}" >&2
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo=sudo
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}" >/dev/null
fi

build=build-fuzz
werror=OFF
[ "${CI:-}" = "true" ] && werror=ON
CC=clang cmake -S fuzz -B "$build" -DCMAKE_BUILD_TYPE=Debug -DRAILCAL_WERROR="$werror" >/dev/null
cmake --build "$build" -j "$(nproc)"
"$build/gen_dict" > "$build/railcal.dict"

harnesses=(params set)
[ -n "$only" ] && harnesses=("$only")
share=$(( total / ${#harnesses[@]} ))
[ "$share" -ge 1 ] || share=1

# the loader reads only inside this directory (fuzz/rc_fuzz_sandbox.h)
sandbox=$(mktemp -d /dev/shm/railcal-fuzz.XXXXXX 2>/dev/null || mktemp -d)
trap 'rm -rf "$sandbox"' EXIT
export RAILCAL_FUZZ_DIR="$sandbox"
export ASAN_OPTIONS="${ASAN_OPTIONS:-halt_on_error=1:detect_leaks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}"

# per-input limits: a slow input (deep nesting) is a finding
common=(-timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=1024)
declare -A max_len=([params]=32768 [set]=1024)

# seed corpus of a harness into $build/seeds/NAME
seeds() {
  local d="$build/seeds/$1"
  rm -rf "$d"; mkdir -p "$d"
  case "$1" in
    params) cp params/thesis.yaml params/scenarios/*.yaml fuzz/seeds/params/* "$d/" ;;
    set) cp fuzz/seeds/set/* "$d/" ;;
  esac
  echo "$d"
}

# print a finding so that it can be recovered from a CI log
show() {
  echo "fuzz.sh: finding $1 ($(stat -c %s "$1") bytes), base64:"
  head -c 8192 "$1" | base64
}

failed=()
for h in "${harnesses[@]}"; do
  exe="$build/fuzz_$h"
  [ -x "$exe" ] || { echo "fuzz.sh: no harness $h" >&2; exit 2; }
  art="$build/artifacts/$h/"
  mkdir -p "$art" "$build/corpus/$h"

  # replay the regressions: each must load (or fail) within the limits
  if [ "$regressions" = 1 ] && [ -d "fuzz/regressions/$h" ]; then
    for f in fuzz/regressions/"$h"/*; do
      [ -f "$f" ] || continue
      case "$f" in *.md|*.txt.md) continue ;; esac
      echo "== fuzz $h: regression $f"
      t0=$(date +%s)
      if ! "$exe" "${common[@]}" -artifact_prefix="$build/artifacts/regression-" "$f" \
           >"$build/regression.log" 2>&1; then
        tail -n 30 "$build/regression.log"
        echo "fuzz.sh: regression $f FAILS ($(( $(date +%s) - t0 )) s)"
        failed+=("$h: regression $f")
      fi
    done
  fi

  echo "== fuzz $h: ${share} s"
  touch "$build/artifacts/.start-$h"
  if ! "$exe" "${common[@]}" -max_len="${max_len[$h]}" -dict="$build/railcal.dict" \
       -max_total_time="$share" -print_final_stats=1 -artifact_prefix="$art" \
       "$build/corpus/$h" "$(seeds "$h")" >"$build/fuzz-$h.log" 2>&1; then
    tail -n 60 "$build/fuzz-$h.log"
    find "$art" -type f -newer "$build/artifacts/.start-$h" | while read -r a; do show "$a"; done
    failed+=("$h: finding (log $build/fuzz-$h.log)")
  else
    grep -E "^Done|stat::number_of_executed_units|stat::peak_rss" "$build/fuzz-$h.log" || true
    echo "fuzz $h: no finding; corpus $(ls "$build/corpus/$h" | wc -l) inputs"
  fi
done

echo "fuzz.sh: $(( $(date +%s) - start )) s including the build"
if [ ${#failed[@]} -gt 0 ]; then
  printf 'fuzz.sh: FAILED: %s\n' "${failed[@]}"
  exit 1
fi
echo "fuzz.sh: no finding"

#!/usr/bin/env bash
# fuzz.sh - build the libFuzzer harnesses (fuzz/) with clang into build-fuzz/
# and run each for its share of the time; exit 1 on any finding (crash,
# sanitizer report, leak, timeout, out of memory) or on a failing regression.
# Usage: scripts/fuzz.sh [--time S] [--only NAME] [--no-regressions] [--jobs N]
#   --time S          total fuzzing time, split evenly over the harnesses (60)
#   --jobs N          harnesses run at the same time (default: nproc; 1: one by one)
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
jobs=$(nproc)
while [ $# -gt 0 ]; do
  case "$1" in
    --time) total="$2"; shift ;;
    --only) only="$2"; shift ;;
    --no-regressions) regressions=0 ;;
    --jobs) jobs="$2"; shift ;;
    -h|--help) sed -n '2,11p' "$0"; exit 0 ;;
    *) echo "fuzz.sh: unknown argument $1 (see --help)" >&2; exit 2 ;;
  esac
  shift
done
case "$total" in ''|*[!0-9]*) echo "fuzz.sh: --time takes whole seconds" >&2; exit 2 ;; esac
case "$jobs" in ''|0|*[!0-9]*) echo "fuzz.sh: --jobs takes a count >= 1" >&2; exit 2 ;; esac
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

# one harness: replay its regressions, then fuzz it for $share s; its output goes
# to $build/out-NAME.txt and each failure to a line of $build/failed-NAME.txt
fuzz_one() {
  local h=$1 exe="$build/fuzz_$1" art="$build/artifacts/$1/" f t0
  : >"$build/failed-$h.txt"
  # a sandbox of its own: the harnesses write their input files into it
  export RAILCAL_FUZZ_DIR="$sandbox/$h"
  mkdir -p "$RAILCAL_FUZZ_DIR"
  mkdir -p "$art" "$build/corpus/$h"

  # replay the regressions: each must load (or fail) within the limits
  if [ "$regressions" = 1 ] && [ -d "fuzz/regressions/$h" ]; then
    for f in fuzz/regressions/"$h"/*; do
      [ -f "$f" ] || continue
      case "$f" in *.md|*.txt.md) continue ;; esac
      echo "== fuzz $h: regression $f"
      t0=$(date +%s)
      if ! "$exe" "${common[@]}" -artifact_prefix="$build/artifacts/regression-" "$f" \
           >"$build/regression-$h.log" 2>&1; then
        tail -n 30 "$build/regression-$h.log"
        echo "fuzz.sh: regression $f FAILS ($(( $(date +%s) - t0 )) s)"
        echo "$h: regression $f" >>"$build/failed-$h.txt"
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
    echo "$h: finding (log $build/fuzz-$h.log)" >>"$build/failed-$h.txt"
  else
    grep -E "^Done|stat::number_of_executed_units|stat::peak_rss" "$build/fuzz-$h.log" || true
    echo "fuzz $h: no finding; corpus $(ls "$build/corpus/$h" | wc -l) inputs"
  fi
}

for h in "${harnesses[@]}"; do
  [ -x "$build/fuzz_$h" ] || { echo "fuzz.sh: no harness $h" >&2; exit 2; }
done
# the harnesses side by side, --jobs at a time (each is one process on one core: as
# many executions in its $share s as alone, in less wall time); outputs in order
failed=()
for ((k = 0; k < ${#harnesses[@]}; k += jobs)); do
  group=("${harnesses[@]:k:jobs}")
  pids=()
  for h in "${group[@]}"; do
    fuzz_one "$h" >"$build/out-$h.txt" 2>&1 &
    pids+=($!)
  done
  for j in "${!group[@]}"; do
    h=${group[$j]}
    wait "${pids[$j]}" || failed+=("$h: fuzz.sh's run of it stopped (see above)")
    cat "$build/out-$h.txt"
    while IFS= read -r line; do failed+=("$line"); done <"$build/failed-$h.txt"
  done
done

echo "fuzz.sh: $(( $(date +%s) - start )) s including the build"
if [ ${#failed[@]} -gt 0 ]; then
  printf 'fuzz.sh: FAILED: %s\n' "${failed[@]}"
  exit 1
fi
echo "fuzz.sh: no finding"

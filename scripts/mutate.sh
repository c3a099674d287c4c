#!/usr/bin/env bash
# mutate.sh - mutation score of the test suite: each mutant of scripts/mutants.tsv
# (one textual change in one source file) is applied alone to a scratch copy of the
# tree, built, and the test suite is run against it; a failing suite kills it.
#
# Usage: scripts/mutate.sh [options]
#   --list              print the mutants with their status in the tree (OK or STALE)
#   --check             only check that every mutant's text occurs exactly once
#   --only ID,ID,...    run these mutants only
#   --pick K --seed S   run K mutants chosen deterministically from S (a commit hash):
#                       the K ids with the smallest sha256("S:id")
#   --file F            mutant list (default scripts/mutants.tsv)
#   --dir D             scratch directory (default build-mutate/; kept between runs,
#                       so later runs rebuild only what changed)
#   --fresh             delete the scratch directory first
#   --no-baseline       do not run the unmutated suite first (it must pass: a broken
#                       suite would "kill" every mutant)
#   --timeout S         per-test timeout in seconds (default: 5x the slowest test of
#                       the baseline, at least 30, or 300 without one; a timeout
#                       kills the mutant)
#   --jobs N            build and ctest parallelism (default: nproc)
# Statuses: KILLED (a test failed or timed out), KILLED-BUILD (did not compile: a poor
# mutant, rewrite it), SURVIVED, STALE (the file is missing or the text does not occur
# exactly once: the list needs refreshing). Exit 1 if a selected mutant survived or is
# stale, 2 on usage errors or a failing baseline.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD

list_file=scripts/mutants.tsv
dir=build-mutate
mode=run
only=""
pick=0
seed=""
fresh=0
baseline=1
timeout=""
jobs=$(nproc)

usage() { awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0"; }
die() { echo "mutate: $*" >&2; exit 2; }

while [ $# -gt 0 ]; do
  case "$1" in
    --list) mode=list ;;
    --check) mode=check ;;
    --only) only="${2:?--only needs ids}"; shift ;;
    --pick) pick="${2:?--pick needs a count}"; shift ;;
    --seed) seed="${2:?--seed needs a value}"; shift ;;
    --file) list_file="${2:?--file needs a path}"; shift ;;
    --dir) dir="${2:?--dir needs a path}"; shift ;;
    --fresh) fresh=1 ;;
    --no-baseline) baseline=0 ;;
    --timeout) timeout="${2:?--timeout needs seconds}"; shift ;;
    --jobs) jobs="${2:?--jobs needs a number}"; shift ;;
    -h|--help) usage; exit 0 ;;
    *) die "unknown option '$1' (see --help)" ;;
  esac
  shift
done
[ -f "$list_file" ] || die "$list_file: no such mutant list"
[[ "$pick" =~ ^[0-9]+$ ]] || die "--pick: '$pick' is not a count"
[ "$pick" -eq 0 ] || [ -n "$seed" ] || die "--pick needs --seed"

# ---- the mutant list ----
ids=() files=() froms=() tos=() descs=()
declare -A index_of=()
lineno=0
while IFS= read -r line || [ -n "$line" ]; do
  lineno=$((lineno + 1))
  case "$line" in ''|'#'*) continue ;; esac
  IFS=$'\t' read -r id file from to desc extra <<<"$line"
  if [ -z "${desc:-}" ] || [ -n "${extra:-}" ] || [ -z "$from" ]; then
    die "$list_file:$lineno: expected 5 tab-separated fields: id file from-text to-text description"
  fi
  [ -z "${index_of[$id]:-}" ] || die "$list_file:$lineno: id '$id' used twice"
  index_of[$id]=${#ids[@]}
  ids+=("$id") files+=("$file") froms+=("$from") tos+=("$to") descs+=("$desc")
done <"$list_file"
[ ${#ids[@]} -gt 0 ] || die "$list_file: no mutants"

# ---- selection ----
sel=()
if [ -n "$only" ]; then
  IFS=',' read -r -a want <<<"$only"
  for id in "${want[@]}"; do
    [ -n "${index_of[$id]:-}" ] || die "--only: no mutant '$id' in $list_file"
    sel+=("${index_of[$id]}")
  done
elif [ "$pick" -gt 0 ]; then
  mapfile -t sel < <(for i in "${!ids[@]}"; do
      printf '%s %s\n' "$(printf '%s:%s' "$seed" "${ids[$i]}" | sha256sum | cut -c1-16)" "$i"
    done | sort | head -n "$pick" | awk '{print $2}' | sort -n)
else
  sel=("${!ids[@]}")
fi

# ---- literal text operations (perl: exact bytes, no regex; texts via the environment) ----
# \n, \t and \\ in the list stand for newline, tab and backslash
unescape() { MU_T="$1" perl -e '$_ = $ENV{MU_T}; s/\\(n|t|\\)/$1 eq "n" ? "\n" : $1 eq "t" ? "\t" : "\\"/ge; print'; }
# occurrences of the text $2 in file $1, and the line of each
occurrences() { MU_F="$2" perl -0777 -ne '$f = $ENV{MU_F}; $n = 0; @l = ();
    while (/\Q$f\E/g) { $n++; push @l, 1 + (substr($_, 0, $-[0]) =~ tr/\n//); }
    print "$n @l\n"' "$1"; }
# replace the one occurrence of $2 in file $1 by $3
replace_once() { MU_F="$2" MU_T="$3" perl -0777 -i -pe '$f = $ENV{MU_F}; $t = $ENV{MU_T};
    s/\Q$f\E/$t/' "$1"; }

# why mutant $2 is stale in tree $1 (empty: it applies)
stale_reason() {
  local tree=$1 i=$2 f from n lines where
  f=${files[$i]}
  from=$(unescape "${froms[$i]}")
  if [ ! -f "$tree/$f" ]; then
    where=$(cd "$tree" && grep -rlF --include='*.[ch]' -- "$(head -n1 <<<"$from")" \
      core params batch optimize results report app 2>/dev/null | paste -sd' ' || true)
    echo "file $f is missing${where:+; its first line occurs in: $where}"
    return
  fi
  read -r n lines <<<"$(occurrences "$tree/$f" "$from")"
  [ "$n" -ne 1 ] || return 0
  if [ "$n" -eq 0 ]; then
    where=$(cd "$tree" && grep -rlF --include='*.[ch]' -- "$(head -n1 <<<"$from")" \
      core params batch optimize results report app 2>/dev/null | grep -vxF "$f" | paste -sd' ' || true)
    echo "text not found in $f${where:+; its first line occurs in: $where}"
  else
    echo "text occurs $n times in $f (lines ${lines// /, }); make it unique"
  fi
}

if [ "$mode" = list ] || [ "$mode" = check ]; then
  bad=0
  for i in "${sel[@]}"; do
    why=$(stale_reason "$root" "$i")
    if [ -n "$why" ]; then
      bad=$((bad + 1))
      printf '%-4s STALE  %-26s %s\n       %s\n' "${ids[$i]}" "${files[$i]}" "${descs[$i]}" "$why"
    elif [ "$mode" = list ]; then
      line=$(occurrences "$root/${files[$i]}" "$(unescape "${froms[$i]}")" | cut -d' ' -f2)
      printf '%-4s OK     %-26s %s\n' "${ids[$i]}" "${files[$i]}:$line" "${descs[$i]}"
    fi
  done
  echo "mutate: ${#sel[@]} mutants, $bad stale"
  [ "$bad" -eq 0 ]
  exit
fi

# ---- the scratch copy ----
[ "$fresh" -eq 0 ] || rm -rf "$dir"
mkdir -p "$dir/src" "$dir/logs"
src=$(cd "$dir/src" && pwd)
bld=$(cd "$dir" && pwd)/build
logs=$(cd "$dir/logs" && pwd)
dirty="$dir/dirty" # sources mutated since their last rebuild: touched after the copy

# the tracked and the new (not ignored) files, mtimes kept so that only what
# changed since the last run is rebuilt
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  git ls-files -z --cached --others --exclude-standard |
    while IFS= read -r -d '' f; do [ -f "$f" ] && printf '%s\0' "$f"; done |
    tar --null -T - -cf - | tar -xf - -C "$src"
else
  tar --exclude='./build*' -cf - . | tar -xf - -C "$src"
fi
if [ -f "$dirty" ]; then
  while IFS= read -r f; do [ -f "$src/$f" ] && touch "$src/$f"; done <"$dirty"
fi
: >"$dirty"

current=""
restore() {
  if [ -n "$current" ] && [ -f "$logs/orig" ]; then
    cp "$logs/orig" "$src/$current" # a new mtime: the next build recompiles it
    current=""
  fi
}
trap restore EXIT
trap 'restore; exit 130' INT TERM

now() { date +%s.%N; }
secs() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.1f", b - a }'; }

echo "mutate: scratch copy in $dir/, building (Release, LTO off)" >&2
t0=$(now)
cmake -S "$src" -B "$bld" -DCMAKE_BUILD_TYPE=Release -DRAILCAL_LTO=OFF -DRAILCAL_WERROR=OFF \
      -DRAILCAL_SANITIZE=OFF >"$logs/configure.log" 2>&1 || { cat "$logs/configure.log" >&2; die "configure failed"; }

# the programs the tests of folder $1 run: the test programs (test_<folder>_<name>
# for the test <folder>/<name>) and railcal (the CLI tests and the scripts run it);
# a mutant is built for these first and for everything only when it survives them
all_targets=$(cmake --build "$bld" --target help | sed -nE 's/^(\.\.\. )?([A-Za-z0-9_]+)(:.*)?$/\2/p')
targets_of() {
  local names=(railcal) t
  while read -r t; do
    t=test_${t//\//_}
    ! grep -qxF "$t" <<<"$all_targets" || names+=("$t")
  done < <(ctest --test-dir "$bld" -N -R "^$1/" | sed -nE 's/^ *Test +#[0-9]+: (.*)$/\1/p')
  echo "${names[*]}"
}
declare -A folder_targets=()
for i in "${sel[@]}"; do
  folder=${files[$i]%%/*}
  [ -n "${folder_targets[$folder]:-}" ] || folder_targets[$folder]=$(targets_of "$folder")
done

# with a baseline: everything; without: only what the selected mutants' folders run
first=()
if [ "$baseline" -eq 0 ]; then
  for folder in "${!folder_targets[@]}"; do
    read -r -a t <<<"${folder_targets[$folder]}"
    first+=("${t[@]}")
  done
fi
[ ${#first[@]} -eq 0 ] || first=(--target "${first[@]}")
cmake --build "$bld" -j "$jobs" "${first[@]}" >"$logs/build.log" 2>&1 || { tail -30 "$logs/build.log" >&2; die "the unmutated tree does not build"; }
t_build0=$(secs "$t0" "$(now)")
echo "mutate: built in ${t_build0} s${first[*]:+ (what the tests of the mutated folders run)}" >&2

if [ "$baseline" -eq 1 ]; then
  t0=$(now)
  if ! ctest --test-dir "$bld" -j "$jobs" >"$logs/baseline.log" 2>&1; then
    grep -E 'Failed|Timeout|Exception' "$logs/baseline.log" >&2 || true
    die "the unmutated suite fails (see $dir/logs/baseline.log); no score without a green baseline"
  fi
  t_base=$(secs "$t0" "$(now)")
  slowest=$(grep -oE 'Passed +[0-9.]+ sec' "$logs/baseline.log" | awk '{ if ($2 > m) m = $2 } END { print m + 0 }')
  echo "mutate: unmutated suite passes in ${t_base} s (slowest test ${slowest} s)" >&2
  [ -n "$timeout" ] || timeout=$(awk -v s="$slowest" 'BEGIN { t = 5 * s; print int(t < 30 ? 30 : t + 1) }')
fi
[ -n "$timeout" ] || timeout=300

# run ctest with extra arguments; echoes the first failed test ("" if none)
run_tests() {
  local log=$1
  shift
  ctest --test-dir "$bld" -j "$jobs" --timeout "$timeout" --stop-on-failure "$@" >>"$log" 2>&1 || true
  # a test that did not run (its program not built) is an error of this script
  if grep -qE '\*\*\*Not Run' "$log"; then
    echo "NOT-RUN $(grep -E '\*\*\*Not Run' "$log" | sed -E 's/.*Test +#[0-9]+: ([^ ]+) .*/\1/' | head -n1)"
    return
  fi
  # a skipped test (batch/slurm without Slurm) kills nothing
  grep -E 'Test +#[0-9]+: ' "$log" | grep -vE ' Passed +[0-9.]+ sec|\*\*\*Skipped ' |
    sed -E 's/.*Test +#[0-9]+: ([^ ]+) .*\*\*\*([A-Za-z]+).*/\1 (\2)/; s/.*Test +#[0-9]+: ([^ ]+) .*/\1/' |
    head -n1 || true
}

# ---- the mutants ----
res_status=() res_by=() res_build=() res_test=() res_where=()
t_all=$(now)
k=0
for i in "${sel[@]}"; do
  k=$((k + 1))
  id=${ids[$i]} f=${files[$i]}
  log="$logs/mutant_$id.log"
  : >"$log"
  why=$(stale_reason "$src" "$i")
  if [ -n "$why" ]; then
    res_status[$i]=STALE res_by[$i]=$why res_build[$i]=- res_test[$i]=- res_where[$i]=$f
    printf 'mutate: [%d/%d] %-4s STALE     %s\n' "$k" "${#sel[@]}" "$id" "$why" >&2
    continue
  fi
  read -r _ mu_line <<<"$(occurrences "$src/$f" "$(unescape "${froms[$i]}")")"
  res_where[$i]="$f:$mu_line"
  cp "$src/$f" "$logs/orig"
  current=$f
  echo "$f" >>"$dirty"
  replace_once "$src/$f" "$(unescape "${froms[$i]}")" "$(unescape "${tos[$i]}")"
  {
    echo "# mutant $id: ${descs[$i]}"
    echo "# $f:$mu_line"
    diff -u "$logs/orig" "$src/$f" || true
  } >>"$log"
  t0=$(now)
  folder=${f%%/*}
  read -r -a targets <<<"${folder_targets[$folder]}"
  if ! cmake --build "$bld" -j "$jobs" --target "${targets[@]}" >>"$log" 2>&1; then
    res_status[$i]=KILLED-BUILD res_by[$i]=compiler
    res_build[$i]=$(secs "$t0" "$(now)") res_test[$i]=-
  else
    echo "$f" >"$dirty" # everything else is rebuilt pristine
    t1=$(now)
    res_build[$i]=$(secs "$t0" "$t1")
    # the tests of the mutated folder first, then (everything built) the rest
    failed=$(run_tests "$log" -R "^$folder/")
    t_rest=0
    if [ -z "$failed" ]; then
      t2=$(now)
      cmake --build "$bld" -j "$jobs" >>"$log" 2>&1 || failed=compiler
      t_rest=$(secs "$t2" "$(now)")
      [ -n "$failed" ] || failed=$(run_tests "$log" -E "^$folder/")
      res_build[$i]=$(awk -v a="${res_build[$i]}" -v t="$t_rest" 'BEGIN { printf "%.1f", a + t }')
    fi
    res_test[$i]=$(awk -v a="$(secs "$t1" "$(now)")" -v t="$t_rest" 'BEGIN { printf "%.1f", a - t }')
    case "$failed" in NOT-RUN*) die "mutant $id: test ${failed#NOT-RUN } did not run (see $log)" ;; esac
    if [ "$failed" = compiler ]; then
      res_status[$i]=KILLED-BUILD res_by[$i]=compiler
    elif [ -n "$failed" ]; then
      res_status[$i]=KILLED res_by[$i]=$failed
    else
      res_status[$i]=SURVIVED res_by[$i]=-
    fi
  fi
  restore
  printf 'mutate: [%d/%d] %-4s %-12s %-34s build %5s s  tests %5s s  %s\n' "$k" "${#sel[@]}" \
    "$id" "${res_status[$i]}" "${res_by[$i]}" "${res_build[$i]}" "${res_test[$i]}" "${res_where[$i]}" >&2
done
t_total=$(secs "$t_all" "$(now)")

# ---- summary ----
killed=0 survived=0 stale=0 bkilled=0
for i in "${sel[@]}"; do
  case ${res_status[$i]} in
    KILLED) killed=$((killed + 1)) ;;
    KILLED-BUILD) bkilled=$((bkilled + 1)) ;;
    SURVIVED) survived=$((survived + 1)) ;;
    STALE) stale=$((stale + 1)) ;;
  esac
done
{
  printf '%-4s %-12s %-34s %7s %7s  %-28s %s\n' id status "killed by" build_s tests_s where description
  for i in "${sel[@]}"; do
    printf '%-4s %-12s %-34s %7s %7s  %-28s %s\n' "${ids[$i]}" "${res_status[$i]}" \
      "${res_by[$i]:0:34}" "${res_build[$i]}" "${res_test[$i]}" "${res_where[$i]}" "${descs[$i]}"
  done
} | tee "$dir/results.txt"
for i in "${sel[@]}"; do
  if [ "${res_status[$i]}" = STALE ]; then printf "STALE %s: %s\n" "${ids[$i]}" "${res_by[$i]}"; fi
done | tee -a "$dir/results.txt"
tested=$((killed + bkilled + survived))
score=$(awk -v k=$((killed + bkilled)) -v n=$tested 'BEGIN { printf "%.1f", n ? 100 * k / n : 0 }')
per=$(awk -v t="$t_total" -v n=${#sel[@]} 'BEGIN { printf "%.1f", n ? t / n : 0 }')
summary="mutate: ${#sel[@]} mutants: $killed killed, $bkilled killed by the compiler, $survived survived, $stale stale; score $score % ($((killed + bkilled))/$tested); ${t_total} s, ${per} s per mutant (+ ${t_build0} s first build${t_base:+, ${t_base} s baseline})"
echo "$summary" | tee -a "$dir/results.txt"
[ "$bkilled" -eq 0 ] || echo "mutate: mutants killed by the compiler test nothing: rewrite them" >&2
[ "$survived" -eq 0 ] && [ "$stale" -eq 0 ]

#!/usr/bin/env bash
# validate.sh - the validation study: the thesis' claims side by side with railcal's
# numbers and plots. Writes docs/validation.md and docs/validation/*.png, *.svg.
#
# Usage: scripts/validate.sh [RAILCAL]          the full study (with no binary given,
#                                               build/railcal is built or brought up to date)
#        scripts/validate.sh --check [RAILCAL]  the CI test (ctest docs/validation): the
#                                               same commands, the Monte-Carlo runs at
#                                               2 000 samples, no plots; every number of
#                                               docs/validation.md must come out within
#                                               the tolerance stated beside it
#
# Every number comes from a railcal command (sim --json / --trace, batch --json); this
# script only runs them, picks fields and formats them. The study's scenario variants
# are the overlays in params/validation/.
set -euo pipefail
cd "$(dirname "$0")/.."

MODE=full
if [ "${1:-}" = "--check" ]; then MODE=check; shift; fi
if [ "${1:-}" = "-h" ] || [ "${1:-}" = "--help" ]; then sed -n '2,16p' "$0"; exit 0; fi
if [ $# -ge 1 ]; then
  R=$1
  if [ ! -x "$R" ]; then echo "validate.sh: $R is not an executable" >&2; exit 2; fi
else
  # no binary given: build/railcal, built (or brought up to date) first
  R=build/railcal
  [ -d build ] || cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build build -j2 --target railcal >/dev/null
fi
if [ "$MODE" = full ]; then MC_N=10000; else MC_N=2000; fi

W=$(mktemp -d "${TMPDIR:-/tmp}/railcal-validate.XXXXXX")
trap 'rm -rf "$W"' EXIT
DOC=$W/validation.md
FIG=docs/validation
S=params/scenarios
V=params/validation
T0=$(date +%s)
[ "$MODE" = full ] && mkdir -p "$FIG"

say() { [ -t 2 ] && printf '\rvalidate: %-60s' "$*" >&2 || true; }
out() { printf '%s\n' "$@" >>"$DOC"; }

# ---- railcal runs and fields ----
# sim FILE [ARGS...]: the --json object of one run
sim() { "$R" sim "$@" --json --quiet; }
# jv JSON KEY: one field of a flat --json object ("null" when undefined)
jv() { local re="\"$2\": \"?([^,\"}]*)"; [[ $1 =~ $re ]] && printf '%s\n' "${BASH_REMATCH[1]}"; }
# fmt VALUE SCALE DECIMALS: VALUE*SCALE with DECIMALS decimals, "–" when undefined;
# written as a placeholder that one awk pass over the page formats at the end
fmt() { printf '@@%s@%s@%s@@' "${1:-null}" "$2" "$3"; }
# col CSV ROW NAME: a trace cell (ROW 1 = first data row, "last" = last row)
col() {
  awk -F, -v r="$2" -v name="$3" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == name) c = i; next }
    { last = $c } r != "last" && NR - 1 == r { print $c; exit } END { if (r == "last") print last }' "$1"
}
# first_move CSV: time of the first trace row with x > 0
first_move() { awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "x") c = i; next } $c > 0 { print $1; exit }' "$1"; }
# rpm W: rad/s -> rpm of a railcal speed
rpm() { awk -v w="$1" 'BEGIN { printf "%.1f\n", w * 30 / 3.14159265358979323846 }'; }
# le A B / in A LO HI: numeric tests for the generated verdicts
le() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a != "" && a != "null" && a + 0 <= b + 0) }'; }
in_range() { awk -v a="$1" -v lo="$2" -v hi="$3" 'BEGIN { exit !(a != "" && a != "null" && a + 0 >= lo + 0 && a + 0 <= hi + 0) }'; }

# ---- plots (full mode only) ----
# tplot NAME TITLE FILE LABEL [FILE LABEL]...: railcal's own trace plot (force, rail
# position with phases, gear and sleeve speed stacked) into docs/validation/NAME.*
tplot() {
  [ "$MODE" = full ] || return 0
  local name=$1 title=$2; shift 2
  local args=()
  while [ $# -ge 2 ]; do args+=("$1" --label "$2"); shift 2; done
  "$R" plot "${args[@]}" --title "$title" --out "$W/plot_$name" >/dev/null
  # restyled as railcal plot invites (its .gp beside the data): a thesis claim marked
  # on the position panel (TP_MARK="t_ms label"); the keys stay where railcal puts
  # them, beside the panels, off the curves
  if true; then
    awk -v mark="${TP_MARK:-}" '
      /^  plot .*using 1:3 / && mark != "" && !done {
        t = mark; sub(/ .*/, "", t); l = mark; sub(/^[^ ]* /, "", l)
        print "  set arrow from " t ", graph 0 to " t ", graph 1 nohead lw 2 dt 4 lc rgb \"#2ca02c\""
        print "  set label \"" l "\" at " t ", graph 0.62 right offset -0.5, 0 tc rgb \"#2ca02c\" font \",9\""
        done = 1 }
      { print }' "$W/plot_$name/trace_overview.gp" >"$W/plot_$name/restyled.gp"
    (cd "$W/plot_$name" && gnuplot restyled.gp)
  fi
  cp "$W/plot_$name/trace_overview.png" "$FIG/$name.png"
  cp "$W/plot_$name/trace_overview.svg" "$FIG/$name.svg"
}
# gplot NAME WIDTH HEIGHT < BODY: a gnuplot figure of railcal's numbers (data files in
# $W) into docs/validation/NAME.png and .svg, in the style of railcal's report plots
gplot() {
  local name=$1 w=$2 h=$3 body
  body=$(cat)
  [ "$MODE" = full ] || return 0
  {
    echo 'set encoding utf8'
    echo 'do for [rc_term = 1:2] {'
    echo "  if (rc_term == 1) { set terminal pngcairo size $w,$h noenhanced font 'DejaVu Sans,12' background rgb 'white'; set output '$PWD/$FIG/$name.png' }"
    echo "  if (rc_term == 2) { set terminal svg size $w,$h dynamic noenhanced font 'DejaVu Sans,12' background rgb 'white'; set output '$PWD/$FIG/$name.svg' }"
    echo "  set border lc rgb '#555555'; set grid lc rgb '#dddddd' lw 1 dt 1"
    echo "  set key opaque box lc rgb '#cccccc'"
    printf '%s\n' "$body"
    echo '  unset output'
    echo '}'
  } >"$W/$name.gp"
  (cd "$W" && gnuplot "$name.gp")
}
img() { out "" "![$2]($(basename "$FIG")/$1.png)" "" "([SVG]($(basename "$FIG")/$1.svg))"; }

# ---- the document's value rows ----
# a value row: | quantity | railcal | ± tolerance | thesis |; the check compares the
# railcal cell with the regenerated one within the tolerance cell beside it
head_rows() { out "" "| quantity | railcal | tolerance | thesis |" "|---|---|---|---|"; }
row() { out "| $1 | $2 | ± $3 | $4 |"; }
sh_block() { out "" '```sh'; printf '%s\n' "$@" >>"$DOC"; out '```'; }
verdict() { local v=$1; shift; out "" "**Verdict: $v.** $1"; shift; [ $# -eq 0 ] || out "$@"; }

# =============================================================================
out "# Validation: the thesis, reproduced" ""
out "This page sets railcal's results beside the claims of the master thesis *Physics based" \
  "transmission rail control modelling and control* it is derived from, one section per" \
  "claim the model can check: the thesis' statement (figure or section), railcal's" \
  "number from the command shown, the plot railcal makes of it, and a verdict," \
  "*reproduces* or *differs*, with the reason from [model.md](model.md)." ""
out "The thesis' figures are images whose values its text does not give; where a claim" \
  "is a number, it is the number of the thesis' text. railcal runs Table 2" \
  "(\`params/thesis.yaml\`) with the assumed values \`params/thesis.yaml\` comments and" \
  "its own hand-tuned controller gains (the thesis gives none); the scenario variants" \
  "of this study are the small overlays in \`params/validation/\`." ""
out "The page, its numbers and its plots (\`docs/validation/\`, PNG and SVG) are written by" \
  "one command, from a fresh build if there is none:" ""
out '<!-- not run: it rewrites this page and its plots (about a minute); the CI test docs/validation runs it with --check -->'
sh_block "scripts/validate.sh"
out "" "The CI test \`docs/validation\` (ctest) runs the same commands with the Monte-Carlo" \
  "studies at 2 000 samples instead of 10 000 and without plots, and compares every" \
  "number on this page with the tolerance stated beside it: one unit of the last digit" \
  "for a deterministic run (railcal's runs are bit-reproducible), about three standard" \
  "errors of the 2 000-sample run for a Monte-Carlo share. A change of the model or of" \
  "a default that moves a number fails that test until this page is regenerated and the" \
  "change explained in its commit." ""
out "Contents: [Downshift](#1-downshift-3--2-supervisor) · [Upshift](#2-upshift-2--3-supervisor) ·" \
  "[Single PI](#3-single-pi-vs-supervisor-downshift) · [J_red/4](#4-j_red--4-synchronization-almost-100-ms-shorter) ·" \
  "[Block-out](#5-block-out-at-z--179-mm) · [Override levels](#6-override-force-levels-upshift) ·" \
  "[Sync-free](#7-sync-free-strategy) · [Clutch drag](#8-clutch-drag-over-the-speed-difference) ·" \
  "[Actuator](#9-actuator-current--pressure) · [Cold oil](#10-cold-oil) ·" \
  "[dt convergence](#11-time-step-convergence) · [Half-force Monte-Carlo](#12-half-force-override-monte-carlo) ·" \
  "[Summary](#summary)"
SUMMARY=()
summ() { SUMMARY+=("| $1 | $2 | $3 |"); }

# shift_rows JSON TRACE F_NOTE V_RING_NOTE [OVERRIDE_NOTE]: the rows of a supervisor
# shift (sections 1 and 2): t_engage and t_p2 against §4.5, the other phase times,
# force and speeds with the thesis' notes, the trace's first speeds and last
# position; the t_override row only when OVERRIDE_NOTE is given
shift_rows() {
  local j=$1 csv=$2
  row "\`t_engage\` command → engaged" "$(fmt "$(jv "$j" t_engage)" 1e3 2) ms" "0.01 ms" "< 200 ms (§4.5)"
  row "\`t_p1\` pre-synchronization" "$(fmt "$(jv "$j" t_p1)" 1e3 2) ms" "0.01 ms" "figure only"
  row "\`t_p2\` speed synchronization" "$(fmt "$(jv "$j" t_p2)" 1e3 2) ms" "0.01 ms" "≈ 100 ms (§4.5)"
  row "\`t_p3\` ring unblocking" "$(fmt "$(jv "$j" t_p3)" 1e3 3) ms" "0.001 ms" "figure only"
  row "\`t_fly\` free fly" "$(fmt "$(jv "$j" t_fly)" 1e3 3) ms" "0.001 ms" "figure only"
  row "\`t_p4\` indexing and engagement" "$(fmt "$(jv "$j" t_p4)" 1e3 3) ms" "0.001 ms" "figure only"
  [ -z "${5:-}" ] || row "\`t_override\` in OVERRIDE" "$(fmt "$(jv "$j" t_override)" 1e3 2) ms" "0.01 ms" "$5"
  row "\`F_peak\` peak shift force" "$(fmt "$(jv "$j" F_peak)" 1 1) N" "0.1 N" "$3"
  row "\`v_ring\` ring impact speed" "$(fmt "$(jv "$j" v_ring)" 1e3 2) mm/s" "0.01 mm/s" "$4"
  row "\`v_gear\` speed at the gear splines" "$(fmt "$(jv "$j" v_gear)" 1e3 1) mm/s" "0.1 mm/s" "figure only"
  row "sleeve speed w_sl (trace)" "$(rpm "$(col "$csv" 1 w_sl)") rpm" "0.1 rpm" "figure only"
  row "gear speed w_tg at the command (trace)" "$(rpm "$(col "$csv" 1 w_tg)") rpm" "0.1 rpm" "figure only"
  row "rail position at the end (trace)" "$(fmt "$(col "$csv" last x)" 1e3 3) mm" "0.001 mm" "8 mm (x_sleeve_in)"
}

# =============================================================================
# 1 downshift with the supervisor
say "downshift"
out "" "## 1 Downshift 3 → 2, supervisor" ""
out "**Thesis** (§6.3.1, Figures 56–58; §4.5): with the adaptive (supervisor) control of a 3-2" \
  "downshift \"it is possible to reduce the synchronization time while controlling every phase as" \
  "separate system\"; after the synchronization at maximum force \"the force drops" \
  "during the ring rotation and causes the sleeve to slow down\"; the delay in indexing" \
  "\"only occurs when the gear has to be turned opposite to the clutch drag torque\"." \
  "§4.5: \"the approximate duration of the gear preselection process is under the 200" \
  "ms\", and (after its reference (23)) the synchronization \"lasts 100 ms\"."
sh_block "build/railcal sim params/scenarios/downshift_3_2_supervisor.yaml --json" \
  "build/railcal sim params/scenarios/downshift_3_2_supervisor.yaml --trace down.csv --quiet"
J=$(sim $S/downshift_3_2_supervisor.yaml --trace "$W/down.csv")
sim $S/downshift_3_2_supervisor.yaml --set scenario.z=-3 --trace "$W/down_zm3.csv" >/dev/null
sim $S/downshift_3_2_supervisor.yaml --set scenario.z=4.5 --trace "$W/down_z45.csv" >/dev/null
DN_TE=$(jv "$J" t_engage); DN_TP2=$(jv "$J" t_p2)
head_rows
shift_rows "$J" "$W/down.csv" "maximum force in sync" "smooth, no bump" "override active (Fig. 56)"
TP_MARK="200 thesis: preselection < 200 ms" tplot downshift "Downshift 3-2, supervisor (thesis Figures 56-58)" \
  "$W/down_zm3.csv" "z = -3 mm" "$W/down.csv" "z = 2 mm (shipped)" "$W/down_z45.csv" "z = 4.5 mm"
img downshift "Downshift 3-2 with the supervisor: force, rail position with phases, gear and sleeve speed"
if le "$DN_TE" 0.2; then V1="reproduces the 200 ms bound"; else V1="differs on the 200 ms bound (a few ms over)"; fi
if in_range "$DN_TP2" 0.07 0.13; then V2="reproduces the 100 ms synchronization"; else V2="differs on the 100 ms synchronization"; fi
verdict "$V1; $V2; reproduces the force drop in ring unblocking" \
  "The preselection is the thesis' sequence (pre-sync at low speed, synchronization at" \
  "the full 8 bar, the force falling while the chamfers turn the ring, a slower sleeve at" \
  "the gear splines), but the synchronization is much longer than 100 ms: the downshift" \
  "is marginal on clutch drag ([model.md §10](model.md#numbers-worth-knowing-table-2):" \
  "at sync Liu's drag on gear 2 is 10.3 N m against at most 14.85 N m of cone torque), so" \
  "the net torque that speeds the gear up falls to a third as the open shaft passes the" \
  "engine speed. The thesis' 100 ms is a figure it quotes from a manual-transmission" \
  "reference, and its own J_red/4 runs (section 4) shorten its synchronization by" \
  "almost 100 ms, which a synchronization of 100 ms would not leave room for. The" \
  "override does not fire with the shipped gains (their INDEX PI pushes the gear round" \
  "without a stall); sections 5 and 6 use a weaker INDEX PI to reach it."
summ "Downshift 3-2: preselection < 200 ms, sync ≈ 100 ms" "$(fmt "$DN_TE" 1e3 1) ms, sync $(fmt "$DN_TP2" 1e3 1) ms" "$V1; $V2"

# =============================================================================
# 2 upshift with the supervisor
say "upshift"
out "" "## 2 Upshift 2 → 3, supervisor" ""
out "**Thesis** (§6.3.1, Figures 61–63): the 2-3 upshift with open-loop control of the" \
  "main synchronization, whose goal is \"to have slower force increase, so that possible early" \
  "ring unlocking can be avoided\"; \"if the shift force increase is delayed, the duration" \
  "of the synchronization time also increased accordingly\"; \"because of the larger" \
  "speed difference between sleeve and gear speed at the start of the main" \
  "synchronization phase, the drag torque is also higher, which further prolongs the time" \
  "of the synchronization\". The bounds of §4.5 (preselection under 200 ms," \
  "synchronization about 100 ms) apply as for the downshift."
sh_block "build/railcal sim params/scenarios/upshift_2_3_supervisor.yaml --json" \
  "build/railcal sim params/scenarios/upshift_2_3_supervisor.yaml --set controller.sync.t_ramp=0.1 --json"
J=$(sim $S/upshift_2_3_supervisor.yaml --trace "$W/up.csv")
UP_TE=$(jv "$J" t_engage); UP_TP2=$(jv "$J" t_p2)
head_rows
shift_rows "$J" "$W/up.csv" "figure only" "figure only"
RAMP_OK=1; prev=0
for tr in 0 0.02 0.06 0.1; do
  J=$(sim $S/upshift_2_3_supervisor.yaml --set controller.sync.t_ramp=$tr --trace "$W/up_ramp$tr.csv")
  tp2=$(jv "$J" t_p2)
  awk -v a="$tp2" -v b="$prev" 'BEGIN { exit !(a > b) }' || RAMP_OK=0
  prev=$tp2
  row "\`t_p2\` with the SYNC ramp \`t_ramp\` = $(fmt $tr 1e3 0) ms" "$(fmt "$tp2" 1e3 2) ms" "0.01 ms" "longer with a slower rise"
done
TP_MARK="200 thesis: preselection < 200 ms" tplot upshift "Upshift 2-3, supervisor (thesis Figures 61-63): SYNC current ramp" \
  "$W/up_ramp0.csv" "t_ramp = 0" "$W/up.csv" "t_ramp = 20 ms (shipped)" "$W/up_ramp0.1.csv" "t_ramp = 100 ms"
img upshift "Upshift 2-3 with the supervisor, three SYNC current ramps"
if le "$UP_TE" 0.2; then V1="reproduces the 200 ms bound"; else V1="differs on the 200 ms bound"; fi
if in_range "$UP_TP2" 0.07 0.13; then V2="reproduces the 100 ms synchronization"; else V2="differs on the 100 ms synchronization (longer)"; fi
if [ $RAMP_OK = 1 ]; then V3="reproduces the longer synchronization with a slower force rise"; else V3="differs on the force rise"; fi
verdict "$V1; $V2; $V3" \
  "The upshift engages within 200 ms and a slower SYNC ramp lengthens the synchronization" \
  "step by step, as the thesis' Figures 62–63 show. The synchronization is again longer" \
  "than 100 ms: Liu's drag works against the cone all through this synchronization" \
  "(the open shaft is pulled up towards the engine speed while the cone slows it down)," \
  "[model.md §3.2](model.md#32-on-the-target-gear). That the upshift's synchronization" \
  "is prolonged by its higher drag holds in the model's terms (the clutch speed" \
  "difference at the start is 800 rpm against 600 rpm in the downshift, and the drag" \
  "opposes the cone from the start), but railcal's upshift still synchronizes faster than" \
  "its downshift: the speed difference at the gear is 22.5 rad/s against 83 rad/s."
summ "Upshift 2-3: < 200 ms; slower force rise → longer sync" "$(fmt "$UP_TE" 1e3 1) ms, sync $(fmt "$UP_TP2" 1e3 1) ms" "$V1; $V2; $V3"

# =============================================================================
# 3 single PI vs supervisor
say "single PI"
out "" "## 3 Single PI vs supervisor, downshift" ""
out "**Thesis** (§6.3.1, Figures 52–55): with one PI on the rail position \"there is some" \
  "delay during the start of the rail movement, because the shift force needed to be" \
  "higher than the break through load\"; with the PI gains raised \"the" \
  "pre-synchronization phase ends almost instantly, while the force during the" \
  "synchronization phase is not significantly higher\"; for a detent spring ten times" \
  "stiffer \"the synchronization phase time is shorter\"; \"for different alignment" \
  "different peaks of the gear speed can be observed\", caused by the chamfers sliding" \
  "the gear round (Figure 52). §6.1: one controller \"could produce different" \
  "unpleasant events like teeth clashing\"; the supervisor's pre-sync is tuned \"so that" \
  "the sleeve can smoothly come into the blocking position\"."
sh_block "build/railcal sim params/scenarios/downshift_3_2_single_pi.yaml --json" \
  "build/railcal sim params/scenarios/downshift_3_2_single_pi.yaml --set solver.trace_every=1 --trace pi.csv --quiet" \
  "awk -F, 'NR > 1 && \$7 > 0 { print \"first motion at t =\", \$1, \"s\"; exit }' pi.csv" \
  "build/railcal sim params/scenarios/downshift_3_2_single_pi.yaml --set synchronizer.k_spring=800 --json"
JP=$(sim $S/downshift_3_2_single_pi.yaml --set solver.trace_every=1 --trace "$W/pi1.csv")
JS=$(sim $S/downshift_3_2_supervisor.yaml --set solver.trace_every=1 --trace "$W/sup1.csv")
JK=$(sim $S/downshift_3_2_single_pi.yaml --set synchronizer.k_spring=800)
sim $S/downshift_3_2_single_pi.yaml --trace "$W/pi.csv" >/dev/null
out "" "| quantity | railcal | tolerance | thesis |" "|---|---|---|---|"
row "single PI: first motion after the command (trace, every step)" "$(fmt "$(first_move "$W/pi1.csv")" 1e3 2) ms" "0.01 ms" "a delay at the break-through load"
row "supervisor: first motion after the command" "$(fmt "$(first_move "$W/sup1.csv")" 1e3 2) ms" "0.01 ms" "–"
row "single PI: \`t_p1\` pre-synchronization" "$(fmt "$(jv "$JP" t_p1)" 1e3 2) ms" "0.01 ms" "ends almost instantly (high gains)"
row "supervisor: \`t_p1\`" "$(fmt "$(jv "$JS" t_p1)" 1e3 2) ms" "0.01 ms" "smooth into the blocking position"
row "single PI: \`v_ring\` ring impact speed" "$(fmt "$(jv "$JP" v_ring)" 1e3 1) mm/s" "0.1 mm/s" "clashing"
row "supervisor: \`v_ring\`" "$(fmt "$(jv "$JS" v_ring)" 1e3 2) mm/s" "0.01 mm/s" "no bumping on the ring"
row "single PI: \`F_peak\` (the force in sync)" "$(fmt "$(jv "$JP" F_peak)" 1 1) N" "0.1 N" "not significantly higher"
row "single PI: \`t_p2\`" "$(fmt "$(jv "$JP" t_p2)" 1e3 2) ms" "0.01 ms" "figure only"
row "single PI, k_spring × 10: \`t_p2\`" "$(fmt "$(jv "$JK" t_p2)" 1e3 2) ms" "0.01 ms" "shorter than with k_spring"
row "single PI: \`t_engage\`" "$(fmt "$(jv "$JP" t_engage)" 1e3 2) ms" "0.01 ms" "figure only"
row "supervisor: \`t_engage\`" "$(fmt "$(jv "$JS" t_engage)" 1e3 2) ms" "0.01 ms" "figure only"
# the speed peaks and the indexing delay over the alignment
: >"$W/zsweep_pi.dat"; : >"$W/zsweep_sup.dat"
PEAK_MIN=1e9; PEAK_MAX=0
for z in -4.9 -4.2 -3.5 -2.8 -2.1 -1.4 -0.7 0 0.7 1.4 2.1 2.8 3.5 4.2 4.9; do
  for c in pi sup; do
    [ $c = pi ] && f=$S/downshift_3_2_single_pi.yaml || f=$S/downshift_3_2_supervisor.yaml
    J=$(sim $f --set scenario.z=$z)
    echo "$z $(jv "$J" dw_peak_p4) $(jv "$J" t_p4) $(jv "$J" t_engage)" >>"$W/zsweep_$c.dat"
  done
done
read -r PEAK_MIN PEAK_MAX < <(awk '{ if (min == "" || $2 < min) min = $2; if ($2 > max) max = $2 } END { print min, max }' "$W/zsweep_pi.dat" "$W/zsweep_sup.dat")
row "\`dw_peak_p4\` gear speed peak over z = −4.9 … 4.9 mm, both controllers: lowest" "$(fmt "$PEAK_MIN" 1 3) rad/s" "0.001 rad/s" "different peaks for different z"
row "\`dw_peak_p4\`: highest" "$(fmt "$PEAK_MAX" 1 3) rad/s" "0.001 rad/s" "(Figure 52)"
zs() { awk -v z="$2" -v c="$3" '$1 == z { print $c }' "$W/zsweep_$1.dat"; }
row "single PI: \`t_p4\` at z = 1.4 mm (nearest the perfect alignment with contact)" "$(fmt "$(zs pi 1.4 3)" 1e3 3) ms" "0.001 ms" "the most delay near the perfect alignment"
row "single PI: \`t_p4\` at z = 4.9 mm (against the drag)" "$(fmt "$(zs pi 4.9 3)" 1e3 3) ms" "0.001 ms" "–"
row "single PI: \`t_p4\` at z = −4.9 mm (with the drag)" "$(fmt "$(zs pi -4.9 3)" 1e3 3) ms" "0.001 ms" "direction not significant"
row "supervisor: \`t_p4\` at z = 4.9 mm (against the drag)" "$(fmt "$(zs sup 4.9 3)" 1e3 3) ms" "0.001 ms" "delay only against the drag"
row "supervisor: \`t_p4\` at z = −4.9 mm (with the drag)" "$(fmt "$(zs sup -4.9 3)" 1e3 3) ms" "0.001 ms" "–"
tplot single_pi "Downshift 3-2: single PI vs supervisor (thesis Figures 53-55)" \
  "$W/pi.csv" "single PI" "$W/down.csv" "supervisor"
img single_pi "Downshift 3-2: single PI and supervisor, z = 2 mm"
gplot speed_peaks 900 700 <<EOF
  set multiplot layout 2,1 title 'Downshift 3-2: indexing over the spline alignment z (thesis Figure 52)'
  set xlabel 'z [mm]  (z > 0: the gear must be turned against the clutch drag)'
  set ylabel 'peak |w_sl - w_tg| in P4 [rad/s]'
  set xrange [-5:5]; set key top center
  set arrow from -1.2, graph 0 to -1.2, graph 1 nohead dt 2 lc rgb '#888888'
  set arrow from 1.2, graph 0 to 1.2, graph 1 nohead dt 2 lc rgb '#888888'
  set label 'no contact (|z| <= clearance 1.2 mm)' at 0, graph 0.92 center font ',9'
  plot '$W/zsweep_pi.dat' u 1:2 w lp pt 7 lw 2 lc rgb '#d62728' t 'single PI', \
       '$W/zsweep_sup.dat' u 1:2 w lp pt 5 lw 2 lc rgb '#1f77b4' t 'supervisor'
  set ylabel 't_p4 indexing + engagement [ms]'
  unset label; set key top center
  plot '$W/zsweep_pi.dat' u 1:(\$3*1e3) w lp pt 7 lw 2 lc rgb '#d62728' t 'single PI', \
       '$W/zsweep_sup.dat' u 1:(\$3*1e3) w lp pt 5 lw 2 lc rgb '#1f77b4' t 'supervisor'
  unset multiplot
EOF
img speed_peaks "Gear speed peak in P4 and indexing time over z, single PI and supervisor"
FM=$(first_move "$W/pi1.csv")
if le "$FM" 0.001; then V1="differs on the start delay (none)"; else V1="reproduces the start delay"; fi
if le "$(jv "$JK" t_p2)" "$(awk -v a="$(jv "$JP" t_p2)" 'BEGIN { print a - 1e-3 }')"; then V2="reproduces the shorter sync with the stiffer spring"; else V2="differs on the stiffer spring (no shorter sync)"; fi
verdict "reproduces the instant pre-sync and hard ring impact of the single PI and the different speed peaks; differs on where the indexing delay is largest; $V1; $V2" \
  "The single PI saturates at once: pre-synchronization in about 2 ms and a ring impact" \
  "more than ten times faster than the supervisor's, with the same 560 N in the" \
  "synchronization, as the thesis says. The speed peaks of Figure 52 are" \
  "\`dw_peak_p4\`, the relative speed the chamfers give the gear while they turn it;" \
  "they grow with |z| and vanish inside the spline clearance. The indexing time grows" \
  "with |z| too, more against the drag (z > 0) than with it, for both controllers:" \
  "railcal does not reproduce the single PI's most delay near the perfect alignment (a" \
  "smaller |z| is a shorter arc to turn, [model.md §4.7](model.md#47-p4-indexing-and-engagement-thesis-436))," \
  "and with the supervisor the delay with the drag is shorter but not absent. Two more" \
  "statements do not reproduce. The start delay: the detent holds the sleeve in neutral with" \
  "F_BTL(0) = 1.2 N (Table 2's 80 N/m spring, [model.md §3.1](model.md#31-on-the-sleeve))" \
  "and the actuator has no lag by default (\`tau_p = 0\`, [§7](model.md#7-actuator)), so" \
  "the rail moves in the first step; the thesis' delay belongs to its actuator and" \
  "gains, which it does not give. The stiffer spring: railcal's break-through load acts" \
  "only in P1 ([§4.2](model.md#42-p1-pre-synchronization-thesis-433)) and the single PI" \
  "pushes with the full 560 N in P2 either way, so the synchronization cannot get" \
  "shorter; the thesis' shorter synchronization with the stiffer spring must come from" \
  "its controller's response, which is not in its text."
summ "Single PI vs supervisor (Figs 52-55)" "t_p1 $(fmt "$(jv "$JP" t_p1)" 1e3 1) vs $(fmt "$(jv "$JS" t_p1)" 1e3 1) ms; v_ring $(fmt "$(jv "$JP" v_ring)" 1e3 0) vs $(fmt "$(jv "$JS" v_ring)" 1e3 0) mm/s" "reproduces the pre-sync and ring impact, and different peaks; differs on where the indexing delay is largest; $V1; $V2"

# =============================================================================
# 4 J_red / 4
say "J_red/4"
out "" "## 4 J_red / 4: synchronization almost 100 ms shorter" ""
out "**Thesis** (§6.3.1, Figures 53–55): the single-PI runs with z = 3.722 and z = 0.871," \
  "\"where the moment of inertia is almost four times lower than it is with z = 2.54" \
  "while other parameters remained unchanged, show that the synchronization time is" \
  "reduced for almost 100 ms for lower moments of inertia\"."
sh_block "build/railcal sim params/scenarios/downshift_3_2_single_pi.yaml --set scenario.z=2.54 --json" \
  "build/railcal sim params/validation/jred_quarter.yaml --set scenario.z=3.722 --json"
JA=$(sim $S/downshift_3_2_single_pi.yaml --set scenario.z=2.54 --trace "$W/j1.csv")
JB=$(sim $V/jred_quarter.yaml --set scenario.z=3.722 --trace "$W/j4a.csv")
JC=$(sim $V/jred_quarter.yaml --set scenario.z=0.871 --trace "$W/j4b.csv")
DJ=$(awk -v a="$(jv "$JA" t_p2)" -v b="$(jv "$JB" t_p2)" 'BEGIN { print a - b }')
head_rows
row "\`t_p2\`, J_red = 0.105 kg m², z = 2.54 mm" "$(fmt "$(jv "$JA" t_p2)" 1e3 2) ms" "0.01 ms" "figure only"
row "\`t_p2\`, J_red / 4, z = 3.722 mm" "$(fmt "$(jv "$JB" t_p2)" 1e3 2) ms" "0.01 ms" "figure only"
row "\`t_p2\`, J_red / 4, z = 0.871 mm" "$(fmt "$(jv "$JC" t_p2)" 1e3 2) ms" "0.01 ms" "figure only"
row "synchronization shortened by" "$(fmt "$DJ" 1e3 2) ms" "0.02 ms" "almost 100 ms"
row "\`t_engage\`, J_red" "$(fmt "$(jv "$JA" t_engage)" 1e3 2) ms" "0.01 ms" "figure only"
row "\`t_engage\`, J_red / 4, z = 3.722 mm" "$(fmt "$(jv "$JB" t_engage)" 1e3 2) ms" "0.01 ms" "figure only"
tplot jred_quarter "Downshift 3-2, single PI: J_red and J_red/4 (thesis Figures 53-55)" \
  "$W/j1.csv" "J_red, z = 2.54 mm" "$W/j4a.csv" "J_red/4, z = 3.722 mm" "$W/j4b.csv" "J_red/4, z = 0.871 mm"
img jred_quarter "Downshift 3-2 with the single PI, full and quarter reduced inertia"
if in_range "$DJ" 0.07 0.13; then V1="reproduces"; else V1="reproduces the direction, differs on the amount"; fi
verdict "$V1" \
  "A quarter of the reduced inertia shortens railcal's synchronization by more than" \
  "100 ms, the order the thesis states (\"almost 100 ms\"). railcal's reduction is" \
  "larger because its synchronization at full inertia is longer (section 1): the" \
  "time scales with J_eq = J_gear + J_red/i_tg², which J_red/4 cuts to 0.28 of itself," \
  "and a shorter synchronization spends less time against the drag."
summ "J_red/4: sync almost 100 ms shorter" "$(fmt "$DJ" 1e3 1) ms shorter" "$V1"

# =============================================================================
# 5 block-out
say "block-out"
out "" "## 5 Block-out at z = 1.79 mm" ""
out "**Thesis** (§6.3.1, Figures 59–60): with the override current profile changed, the" \
  "run with z = 1.79 blocks out, compared with z = 1.057 which engages: \"after the ring" \
  "rotation and sleeve reaching the indexing position, there is not enough shift force" \
  "to create indexing torque that high enough to turn the gear\". The thesis gives" \
  "neither the gains nor the override current of these runs; railcal's overlay" \
  "\`params/validation/blockout.yaml\` is a weak INDEX PI (P only, 60 A/m) with the" \
  "override at 0.25 A (87.5 N)."
sh_block "build/railcal sim params/validation/blockout.yaml --set scenario.z=1.79 --json" \
  "build/railcal sim params/validation/blockout.yaml --set scenario.z=1.057 --json"
J1=$(sim $V/blockout.yaml --set scenario.z=1.79 --trace "$W/bo179.csv")
J2=$(sim $V/blockout.yaml --set scenario.z=1.057 --trace "$W/bo1057.csv")
J3=$(sim $S/downshift_3_2_supervisor.yaml --set scenario.z=1.79 --trace "$W/sh179.csv")
head_rows
row "z = 1.79 mm: outcome" "$(jv "$J1" outcome)" "0" "block-out"
row "z = 1.79 mm: \`t_stall\` stalled on the chamfer" "$(fmt "$(jv "$J1" t_stall)" 1e3 2) ms" "0.01 ms" "–"
row "z = 1.79 mm: \`t_override\`" "$(fmt "$(jv "$J1" t_override)" 1e3 2) ms" "0.01 ms" "override active"
row "z = 1.79 mm: rail position at the end (trace)" "$(fmt "$(col "$W/bo179.csv" last x)" 1e3 3) mm" "0.001 mm" "short of 8 mm"
row "z = 1.057 mm: outcome" "$(jv "$J2" outcome)" "0" "engages"
row "z = 1.057 mm: \`t_engage\`" "$(fmt "$(jv "$J2" t_engage)" 1e3 2) ms" "0.01 ms" "figure only"
row "z = 1.79 mm, the shipped gains: outcome" "$(jv "$J3" outcome)" "0" "–"
row "z = 1.79 mm, the shipped gains: \`t_engage\`" "$(fmt "$(jv "$J3" t_engage)" 1e3 2) ms" "0.01 ms" "–"
tplot blockout "Downshift 3-2, weak INDEX PI and low override (thesis Figures 59-60)" \
  "$W/bo1057.csv" "z = 1.057 mm" "$W/bo179.csv" "z = 1.79 mm" "$W/sh179.csv" "z = 1.79 mm, shipped gains"
img blockout "Block-out at z = 1.79 mm and engagement at z = 1.057 mm"
if [ "$(jv "$J1" outcome)" = BLOCKOUT ] && [ "$(jv "$J2" outcome)" = ENGAGED ]; then V1="reproduces"; else V1="differs"; fi
verdict "$V1 (with a calibration chosen for it)" \
  "At z = 1.79 mm the gear must be turned 0.59 mm against the clutch drag (z > 0 in a" \
  "downshift, [model.md §4.7](model.md#47-p4-indexing-and-engagement-thesis-436)):" \
  "the weak INDEX PI lets the sleeve stall on the chamfer, OVERRIDE fires and its" \
  "87.5 N cannot turn the gear, and after \`t_block\` = 100 ms of stall the run is a" \
  "BLOCKOUT. z = 1.057 mm lies inside railcal's assumed spline clearance of 1.2 mm" \
  "([§4.7](model.md#47-p4-indexing-and-engagement-thesis-436), \`params/thesis.yaml\`):" \
  "the splines pass without contact, so it engages whatever the force. With the shipped" \
  "gains z = 1.79 mm engages: the block-out is a property of the calibration, as the" \
  "thesis says (\"not enough shift force\")."
summ "Block-out at z = 1.79, not at 1.057 (Figs 59-60)" "$(jv "$J1" outcome) / $(jv "$J2" outcome)" "$V1"

# =============================================================================
# 6 override levels of the upshift
say "override levels"
out "" "## 6 Override force levels, upshift" ""
out "**Thesis** (§6.3.1, Figures 61–66): the second set's override allows \"only half of" \
  "the force maximum\"; in the upshift \"for the rotation of the gear in opposite" \
  "direction than the clutch drag torque and with bad alignment, the delay is almost" \
  "200 ms\"; with the override changed \"so that higher force is applied if bad alignment" \
  "conditions occur … the delays in the indexing phase are reduced with higher force" \
  "level\" (Figures 64–66). railcal's overlays: a weak INDEX PI (P only, so that the" \
  "sleeve stalls and OVERRIDE takes over) with the override at half force (0.525 A:" \
  "4 bar, 280 N) and at full force (1 A: 8 bar, 560 N), at z = −4 mm (against the drag" \
  "in an upshift)."
sh_block "build/railcal sim params/validation/upshift_override_half.yaml --json" \
  "build/railcal sim params/validation/upshift_override_full.yaml --json"
JH=$(sim $V/upshift_override_half.yaml --trace "$W/ovh.csv")
JF=$(sim $V/upshift_override_full.yaml --trace "$W/ovf.csv")
head_rows
for c in H F; do
  [ $c = H ] && { J=$JH; n="half force"; tr=$W/ovh.csv; } || { J=$JF; n="full force"; tr=$W/ovf.csv; }
  row "$n: \`t_p4\` indexing + engagement" "$(fmt "$(jv "$J" t_p4)" 1e3 2) ms" "0.01 ms" "shorter with more force"
  row "$n: \`t_override\`" "$(fmt "$(jv "$J" t_override)" 1e3 2) ms" "0.01 ms" "–"
  row "$n: force in OVERRIDE (trace, last row)" "$(fmt "$(col "$tr" last F)" 1 1) N" "0.1 N" "half / higher"
  row "$n: \`t_engage\`" "$(fmt "$(jv "$J" t_engage)" 1e3 2) ms" "0.01 ms" "–"
done
: >"$W/ov_half.dat"; : >"$W/ov_full.dat"
for z in -4.9 -4.5 -4 -3.5 -3 -2.5 -2 -1.5; do
  echo "$z $(jv "$(sim $V/upshift_override_half.yaml --set scenario.z=$z)" t_p4)" >>"$W/ov_half.dat"
  echo "$z $(jv "$(sim $V/upshift_override_full.yaml --set scenario.z=$z)" t_p4)" >>"$W/ov_full.dat"
done
read -r OVMAX < <(awk '$2 > m { m = $2 } END { print m }' "$W/ov_half.dat")
row "half force: longest \`t_p4\` over z = −4.9 … −1.5 mm" "$(fmt "$OVMAX" 1e3 2) ms" "0.01 ms" "almost 200 ms"
tplot override_levels "Upshift 2-3, z = -4 mm: override at half and full force (thesis Figures 64-66)" \
  "$W/ovh.csv" "override 0.525 A (half force)" "$W/ovf.csv" "override 1 A (full force)"
img override_levels "Upshift 2-3 at a bad alignment: half and full override force"
gplot override_z 900 450 <<EOF
  set title 'Upshift 2-3, weak INDEX PI: indexing time over a bad alignment (thesis Figures 64-66)'
  set xlabel 'z [mm]  (z < 0: the gear must be turned against the clutch drag)'
  set ylabel 't_p4 indexing + engagement [ms]'
  set key top right
  plot '$W/ov_half.dat' u 1:(\$2*1e3) w lp pt 7 lw 2 lc rgb '#ff7f0e' t 'override 0.525 A (half force, 280 N)', \
       '$W/ov_full.dat' u 1:(\$2*1e3) w lp pt 5 lw 2 lc rgb '#2ca02c' t 'override 1 A (full force, 560 N)'
EOF
img override_z "Indexing time over z for half and full override force"
if le "$(jv "$JF" t_p4)" "$(jv "$JH" t_p4)"; then V1="reproduces the shorter delay with more force"; else V1="differs"; fi
if in_range "$OVMAX" 0.15 0.25; then V2="reproduces the 200 ms delay"; else V2="differs on the 200 ms delay (much shorter)"; fi
verdict "$V1; $V2" \
  "More override force turns the gear faster, at every bad alignment. railcal's longest" \
  "indexing at half force is a few tens of ms, not almost 200 ms: its sleeve meets the" \
  "gear splines at speed and the plastic contact impact turns the gear part of the way" \
  "([model.md §4.4](model.md#44-chamfer-contact-impact-and-stall-p3-and-p4)), and" \
  "280 N give an indexing torque of 11.9 N m, about twice the 6.2 N m of clutch drag on" \
  "gear 3 at sync. A 200 ms delay needs a force close to the stall limit; the thesis' gains" \
  "and override profile are not in its text."
summ "Override levels (Figs 64-66): more force → shorter delay; ≈ 200 ms delay" "t_p4 $(fmt "$(jv "$JH" t_p4)" 1e3 1) → $(fmt "$(jv "$JF" t_p4)" 1e3 1) ms" "$V1; $V2"

# =============================================================================
# 7 sync-free
say "sync-free"
out "" "## 7 Sync-free strategy" ""
out "**Thesis** (§8.1, Figures 67–69): the TCU engages when the gear and sleeve speeds" \
  "cross; \"the main synchronization time … was reduced to a value below 20 ms\"," \
  "\"the force level needed to complete the engagement remained approximately the" \
  "same, but the time needed to complete the synchronization was reduced to" \
  "approximately 40 ms\"; §8.2: less wear and heat. railcal's" \
  "\`upshift_2_3_sync_free.yaml\` is the 2-3 upshift with a measured open-clutch trace" \
  "running down through the sync speed, and \`start: speed_crossing\`" \
  "([model.md §8.5](model.md#85-start-command-or-speed-crossing))."
sh_block "build/railcal sim params/scenarios/upshift_2_3_sync_free.yaml --json"
JX=$(sim $S/upshift_2_3_sync_free.yaml --trace "$W/sf.csv")
JU=$(sim $S/upshift_2_3_supervisor.yaml)
head_rows
row "\`t_p2\` main synchronization" "$(fmt "$(jv "$JX" t_p2)" 1e3 2) ms" "0.01 ms" "< 20 ms"
row "\`t_engage\` command → engaged" "$(fmt "$(jv "$JX" t_engage)" 1e3 2) ms" "0.01 ms" "≈ 40 ms"
row "\`t_wait\` request → command" "$(fmt "$(jv "$JX" t_wait)" 1e3 2) ms" "0.01 ms" "–"
row "\`F_peak\`" "$(fmt "$(jv "$JX" F_peak)" 1 1) N" "0.1 N" "about the same force"
row "\`E_f\` cone friction work" "$(fmt "$(jv "$JX" E_f)" 1 2) J" "0.01 J" "less wear"
row "command start (section 2): \`E_f\`" "$(fmt "$(jv "$JU" E_f)" 1 2) J" "0.01 J" "–"
row "command start: \`F_peak\`" "$(fmt "$(jv "$JU" F_peak)" 1 1) N" "0.1 N" "–"
tplot sync_free "Upshift 2-3, sync-free start at the speed crossing (thesis Figures 68-69)" \
  "$W/sf.csv" "sync-free (speed_crossing)" "$W/up.csv" "command at t = 0"
img sync_free "Sync-free upshift against the commanded one"
if le "$(jv "$JX" t_p2)" 0.02 && in_range "$(jv "$JX" t_engage)" 0.03 0.05; then V1="reproduces"; else V1="differs"; fi
verdict "$V1" \
  "Commanded when the predicted crossing is 15 ms away (about the P1 duration), the" \
  "ring meets the gear at sync: no main synchronization, no cone friction work, and" \
  "the preselection takes about 40 ms from the command at the same 560 N. This holds for" \
  "a measured, falling open-clutch trace; with a constant open-clutch speed Liu's drag" \
  "pulls the open shaft towards the engine speed and the speeds rarely cross" \
  "([model.md §11](model.md#11-departures-from-the-thesis), §8.1 row)."
summ "Sync-free: sync < 20 ms, engagement ≈ 40 ms (Figs 68-69)" "sync $(fmt "$(jv "$JX" t_p2)" 1e3 1) ms, $(fmt "$(jv "$JX" t_engage)" 1e3 1) ms" "$V1"

# =============================================================================
# 8 clutch drag
say "clutch drag"
out "" "## 8 Clutch drag over the speed difference" ""
out "**Thesis** (§3.3, Figure 19; §4.4–4.5): \"the amount of the drag torque varies with" \
  "the speed difference of the clutches\"; Figure 19 compares two drag models over it," \
  "Liu's being \"the more accurate one, because it calculates the drag torque in high" \
  "speed difference more accurate\"; the Simulink model uses Liu's simplified form (4.33)," \
  "which \"neglected the effect of the oil film shrinking and assumed that full oil film" \
  "is maintained for every operating point\". railcal reads the drag it applies from" \
  "one step of \`params/validation/drag_point.yaml\` (3-2 preselection, engine at" \
  "3000 rpm) for each open-clutch speed: trace column \`T_cd\`, the clutch drag at the" \
  "gear (k_cd·Δw·i_tg), in the first step; the plot divides it by i_tg = 2.23 to show it" \
  "at the clutch, as Figure 19 does."
sh_block "build/railcal sim params/validation/drag_point.yaml --set \"scenario.w_oc=2000 rpm\" --trace drag.csv --quiet" \
  "awk -F, 'NR == 3 { print \"T_cd at the gear:\", \$12, \"N m\" }' drag.csv"
drag_at() { # W_OC_RPM [SET...] -> T_cd at the gear in the first step
  local w=$1; shift
  sim $V/drag_point.yaml --set "scenario.w_oc=$w rpm" "$@" --trace "$W/drag.csv" >/dev/null
  col "$W/drag.csv" 2 T_cd
}
for m in liu full cold hot; do
  : >"$W/drag_$m.dat"
  case $m in liu) a=();; full) a=(--set clutch_drag.model=full);; cold) a=(--set scenario.T_oil=20);; hot) a=(--set scenario.T_oil=80);; esac
  for w in 0 250 500 750 1000 1250 1500 1750 2000 2250 2500 2750 3000 3500 4000 4500 5000 5500 6000; do
    echo "$((3000 - w)) $(drag_at $w "${a[@]+"${a[@]}"}")" >>"$W/drag_$m.dat"
  done
done
dv() { awk -v d="$2" '$1 == d { print $2 }' "$W/drag_$1.dat"; }
head_rows
row "Liu simplified (4.33), Δn = 1000 rpm: T_cd at the gear" "$(fmt "$(dv liu 1000)" 1 4) N m" "0.0001 N m" "figure only"
row "Liu simplified, Δn = 2000 rpm" "$(fmt "$(dv liu 2000)" 1 4) N m" "0.0001 N m" "figure only"
row "Liu simplified, Δn = 3000 rpm" "$(fmt "$(dv liu 3000)" 1 4) N m" "0.0001 N m" "figure only"
row "Liu simplified, Δn = −3000 rpm" "$(fmt "$(dv liu -3000)" 1 4) N m" "0.0001 N m" "opposes the slip"
row "ratio T(3000 rpm) / T(1000 rpm)" "$(awk -v a="$(dv liu 3000)" -v b="$(dv liu 1000)" 'BEGIN { printf "%.4f", a / b }')" "0.0001" "grows with Δn"
row "Liu full (4.32), Δn = 3000 rpm" "$(fmt "$(dv full 3000)" 1 4) N m" "0.0001 N m" "figure only"
row "Liu simplified at 20 °C oil, Δn = 3000 rpm" "$(fmt "$(dv cold 3000)" 1 4) N m" "0.0001 N m" "–"
row "Liu simplified at 80 °C oil, Δn = 3000 rpm" "$(fmt "$(dv hot 3000)" 1 4) N m" "0.0001 N m" "–"
gplot clutch_drag 900 550 <<EOF
  set title "Clutch drag over the clutch speed difference (thesis Figure 19): railcal's T_cd / i_tg"
  set xlabel 'speed difference n_cc - n_oc [rpm]'
  set ylabel 'clutch drag torque at the clutch [N m]'
  set key top left; set xzeroaxis lt -1 lc rgb '#888888'; set yzeroaxis lt -1 lc rgb '#888888'
  it = 2.23
  plot '$W/drag_liu.dat' u 1:(\$2/it) w lp pt 7 lw 2 lc rgb '#1f77b4' t "Liu simplified (4.33), the thesis' model", \
       '$W/drag_full.dat' u 1:(\$2/it) w lp pt 5 lw 2 lc rgb '#9467bd' t 'Liu full (4.32), r_e = r2', \
       '$W/drag_cold.dat' u 1:(\$2/it) w l dt 2 lw 2 lc rgb '#17becf' t '(4.33) at 20 degC oil', \
       '$W/drag_hot.dat' u 1:(\$2/it) w l dt 3 lw 2 lc rgb '#d62728' t '(4.33) at 80 degC oil'
EOF
img clutch_drag "Clutch drag torque over the clutch speed difference, Liu's two forms and two oil temperatures"
verdict "reproduces (4.33); differs from Figure 19's curvature by the thesis' own simplification" \
  "railcal's drag is exactly proportional to the clutch speed difference (the ratio of" \
  "3000 to 1000 rpm is 3) and always opposes the slip, which is Liu's simplified model" \
  "(4.33) the thesis simulates ([model.md §3.2](model.md#32-on-the-target-gear)); the full" \
  "form (4.32) with r_e = r2 is offered (\`clutch_drag.model: full\`). Neither bends at high" \
  "speed difference: the oil-film shrinking that makes Figure 19's curves differ there" \
  "is what the thesis (§4.5) and railcal leave out. Oil temperature scales the whole" \
  "line ([§5.1](model.md#51-oil-temperature))."
summ "Clutch drag over Δn (Fig 19)" "linear, ratio 3000/1000 rpm = $(awk -v a="$(dv liu 3000)" -v b="$(dv liu 1000)" 'BEGIN { printf "%.3f", a / b }')" "reproduces (4.33); no film shrinking"

# =============================================================================
# 9 actuator
say "actuator"
out "" "## 9 Actuator current → pressure" ""
out "**Thesis** (§5.3, Figures 47–48): the valve is a look-up table \"created approximately" \
  "to the diagram from Figure 47\" (a calibrated solenoid current–pressure curve of its" \
  "reference (15)), \"the maximal pressure is divided into the half so that the output of" \
  "the pressure has the maximum of eight bar\"; F = p·A_piston (4.1) with" \
  "A_piston = 7 cm². The curve's values are not in the text: railcal's table" \
  "(\`actuator.table_I\`, \`table_p\` in \`params/thesis.yaml\`) is an assumed shape. railcal" \
  "reads pressure and force from a run held in SYNC at one constant current" \
  "(\`params/validation/valve_point.yaml\`), for each current."
sh_block "build/railcal sim params/validation/valve_point.yaml --set controller.sync.I_sync=0.5 --trace valve.csv --quiet" \
  "tail -n 1 valve.csv | awk -F, '{ print \"I =\", \$4, \"A  p =\", \$5, \"Pa  F =\", \$6, \"N\" }'"
: >"$W/valve.dat"
for i in 0 0.05 0.1 0.15 0.2 0.3 0.4 0.5 0.6 0.7 0.8 0.9 1.0; do
  sim $V/valve_point.yaml --set controller.sync.I_sync=$i --trace "$W/valve.csv" >/dev/null
  echo "$(col "$W/valve.csv" last I) $(col "$W/valve.csv" last p) $(col "$W/valve.csv" last F)" >>"$W/valve.dat"
done
vp() { awk -v i="$1" -v c="$2" '$1 + 0 == i + 0 { print $c }' "$W/valve.dat"; }
head_rows
row "p at 0.1 A (end of the dead band)" "$(fmt "$(vp 0.1 2)" 1e-5 3) bar" "0.001 bar" "figure only"
row "p at 0.5 A" "$(fmt "$(vp 0.5 2)" 1e-5 3) bar" "0.001 bar" "figure only"
row "p at 1 A (I_max)" "$(fmt "$(vp 1.0 2)" 1e-5 3) bar" "0.001 bar" "8 bar (halved)"
row "F at 1 A" "$(fmt "$(vp 1.0 3)" 1 1) N" "0.1 N" "8 bar · 7 cm² = 560 N"
gplot actuator 900 500 <<EOF
  set title "Valve current to piston pressure (thesis Figures 47-48): railcal's actuator"
  set xlabel 'solenoid current I [A]'
  set ylabel 'piston pressure p [bar]'
  set y2label 'shift force F [N]'; set y2tics; set ytics nomirror
  set xrange [0:1.05]; set yrange [0:9]; set y2range [0:9*0.7e-3*1e5]
  set key bottom right
  set arrow from 0, 8 to 1.05, 8 nohead dt 2 lc rgb '#888888'
  set label 'p_max = 8 bar (line limit, halved)' at 0.05, 8.35 font ',9'
  plot '$W/valve.dat' u 1:(\$2*1e-5) w lp pt 7 lw 2 lc rgb '#1f77b4' t 'p from railcal runs held at I', \
       '$W/valve.dat' u 1:3 axes x1y2 w p pt 6 ps 1.5 lc rgb '#d62728' t 'F (right axis)'
EOF
img actuator "Valve pressure and force over the solenoid current"
if in_range "$(vp 1.0 2)" 7.99e5 8.01e5; then V1="reproduces the 8 bar limit and F = p·A_piston"; else V1="differs"; fi
verdict "$V1; the shape is assumed" \
  "The pressure follows the table piecewise linearly, held at its ends, with the dead band" \
  "below 0.1 A of a real proportional valve, and reaches the halved 8 bar (560 N) at the" \
  "largest current ([model.md §7](model.md#7-actuator)). Whether the shape matches" \
  "Figure 47 cannot be checked from the thesis' text: the table is railcal's assumption," \
  "commented as such."
summ "Actuator I → p (Fig 47), 8 bar max" "p(1 A) = $(fmt "$(vp 1.0 2)" 1e-5 2) bar, F = $(fmt "$(vp 1.0 3)" 1 0) N" "$V1; shape assumed"

# =============================================================================
# 10 cold oil
say "cold oil"
out "" "## 10 Cold oil" ""
out "**Thesis** (§3.3, §4.5, §6.1): drag torque varies with \"operating conditions, speed or" \
  "temperature differences\"; synchronization becomes impossible \"if the drag torque is" \
  "higher than the theoretically highest cone torque\"; §6.1 names \"high oil viscosity" \
  "at low temperature\"; the model assumes \"the preselection process takes places under" \
  "the working temperature of the gearbox\" (§4.5). railcal's optional \`scenario.T_oil\`" \
  "scales both oil viscosities by Walther's equation, Table 2's values taken at 40 °C" \
  "([model.md §5.1](model.md#51-oil-temperature)), which states that the 3-2 downshift" \
  "no longer synchronizes at 30 °C."
sh_block "build/railcal sim params/scenarios/downshift_3_2_supervisor.yaml --set scenario.T_oil=30 --json" \
  "build/railcal sim params/scenarios/downshift_3_2_supervisor.yaml --set scenario.T_oil=31 --json"
: >"$W/cold_down.dat"; : >"$W/cold_up.dat"
for T in 20 22 24 26 28 30 31 32 34 36 40 45 50 60 70 80 90 100 110; do
  for s in down up; do
    [ $s = down ] && f=$S/downshift_3_2_supervisor.yaml || f=$S/upshift_2_3_supervisor.yaml
    J=$(sim $f --set scenario.T_oil=$T)
    echo "$T $(jv "$J" outcome) $(jv "$J" t_engage) $(jv "$J" t_p2)" >>"$W/cold_$s.dat"
  done
done
co() { awk -v t="$2" -v c="$3" '$1 == t { print $c }' "$W/cold_$1.dat"; }
COLDEST=$(awk '$2 == "ENGAGED" { print $1; exit }' "$W/cold_down.dat")
COLDUP=$(awk '$2 == "ENGAGED" { print $1; exit }' "$W/cold_up.dat")
head_rows
row "downshift 3-2 at 30 °C: outcome" "$(co down 30 2)" "0" "–"
row "downshift 3-2 at 31 °C: \`t_engage\`" "$(fmt "$(co down 31 3)" 1e3 2) ms" "0.01 ms" "–"
row "downshift 3-2 at 40 °C: \`t_engage\`" "$(fmt "$(co down 40 3)" 1e3 2) ms" "0.01 ms" "Table 2's viscosities (= \`T_oil: none\`)"
row "downshift 3-2 at 80 °C: \`t_engage\`" "$(fmt "$(co down 80 3)" 1e3 2) ms" "0.01 ms" "–"
row "downshift 3-2: coldest oil that engages (of 20, 22, …, 30, 31, 32, 34, 36, 40, 45, 50, 60, …, 110 °C)" "$COLDEST °C" "0 °C" "–"
row "upshift 2-3 at 20 °C: outcome" "$(co up 20 2)" "0" "–"
row "upshift 2-3 at 22 °C: \`t_engage\`" "$(fmt "$(co up 22 3)" 1e3 2) ms" "0.01 ms" "–"
row "upshift 2-3 at 40 °C: \`t_engage\`" "$(fmt "$(co up 40 3)" 1e3 2) ms" "0.01 ms" "–"
awk '$2 == "ENGAGED" { print $1, $3 * 1e3, $4 * 1e3 }' "$W/cold_down.dat" >"$W/cold_down_ok.dat"
awk '$2 == "ENGAGED" { print $1, $3 * 1e3, $4 * 1e3 }' "$W/cold_up.dat" >"$W/cold_up_ok.dat"
awk '$2 != "ENGAGED" { print $1, 1000, $2 }' "$W/cold_down.dat" >"$W/cold_down_fail.dat"
awk '$2 != "ENGAGED" { print $1, 1000, $2 }' "$W/cold_up.dat" >"$W/cold_up_fail.dat"
gplot cold_oil 900 550 <<EOF
  set title 'Preselection time over the oil temperature (supervisor; Table 2 viscosities at 40 degC)'
  set xlabel 'oil temperature T_oil [degC]'
  set ylabel 't_engage command -> engaged [ms]'
  set xrange [18:112]; set yrange [0:1100]; set key top right
  set arrow from graph 0, first 200 to graph 1, first 200 nohead dt 2 lc rgb '#888888'
  set label 'thesis: preselection < 200 ms (at working temperature)' at 60, 230 font ',9'
  set arrow from 30, graph 0 to 30, graph 1 nohead dt 3 lc rgb '#1f77b4'
  set label 'model.md: no downshift sync at 30 degC' at 31, 600 tc rgb '#1f77b4' font ',9'
  set label 'failed (t_max = 1 s): SYNC_FAIL or BLOCKOUT' at 35, 1040 font ',9'
  plot '$W/cold_down_ok.dat' u 1:2 w lp pt 7 lw 2 lc rgb '#1f77b4' t 'downshift 3-2', \
       '$W/cold_up_ok.dat' u 1:2 w lp pt 5 lw 2 lc rgb '#ff7f0e' t 'upshift 2-3', \
       '$W/cold_down_fail.dat' u 1:2 w p pt 2 ps 2 lw 2 lc rgb '#1f77b4' t 'downshift failed', \
       '$W/cold_up_fail.dat' u 1:2 w p pt 2 ps 2 lw 2 lc rgb '#ff7f0e' t 'upshift failed'
EOF
img cold_oil "Preselection time of the downshift and the upshift over the oil temperature"
if [ "$(co down 30 2)" = SYNC_FAIL ] && [ "$(co down 31 2)" = ENGAGED ]; then V1="reproduces"; else V1="differs"; fi
verdict "$V1 (the model's statement; the thesis names the effect, not the temperature)" \
  "Below 31 °C the clutch oil drags the open shaft harder than the cone can hold it" \
  "(the factor on both viscosities is 1.50 at 30 °C): the downshift never reaches sync and" \
  "ends SYNC_FAIL at t_max, the thesis' synchronization failure (4.19). Just above, it" \
  "synchronizes slowly. At 40 °C, Table 2's viscosities as every shipped scenario" \
  "without \`T_oil\` runs them (railcal's reading of the thesis' working temperature)," \
  "it engages in $(fmt "$(co down 40 3)" 1e3 0) ms, and faster in a warm gearbox ($(fmt "$(co down 80 3)" 1e3 0) ms at 80 °C, where" \
  "the clutch drag is 0.30 of it). The upshift, with its smaller speed difference, engages down to $COLDUP °C" \
  "(the coldest of the list that engages) and takes more than twice as long there."
summ "Cold oil: no downshift sync below about 30 °C" "SYNC_FAIL at 30 °C, $(fmt "$(co down 31 3)" 1e3 0) ms at 31 °C" "$V1"

# =============================================================================
# 11 dt convergence
say "dt convergence"
out "" "## 11 Time-step convergence" ""
out "**Thesis** (§6.3): a fixed-step solver with step 0.00001 s. railcal's contract" \
  "([model.md §6.1](model.md#61-one-step)): halving dt changes the engagement time by" \
  "less than 0.1 ms on the default scenarios. Here dt/2 and dt/4, with the controller" \
  "period held at 10 µs (the TCU's rate is not part of the integration), over nine" \
  "alignments z = −4 … 4 mm of both shifts."
sh_block "build/railcal sim params/scenarios/downshift_3_2_supervisor.yaml --set solver.dt=2.5e-6 --set controller.ctrl_dt=1e-5 --json"
for s in down up; do
  [ $s = down ] && f=$S/downshift_3_2_supervisor.yaml || f=$S/upshift_2_3_supervisor.yaml
  : >"$W/dt_$s.dat"
  for z in -4 -3 -2 -1 0 1 2 3 4; do
    a=$(jv "$(sim $f --set scenario.z=$z)" t_engage)
    b=$(jv "$(sim $f --set scenario.z=$z --set solver.dt=5e-6 --set controller.ctrl_dt=1e-5)" t_engage)
    c=$(jv "$(sim $f --set scenario.z=$z --set solver.dt=2.5e-6 --set controller.ctrl_dt=1e-5)" t_engage)
    echo "$z $a $b $c" >>"$W/dt_$s.dat"
  done
done
dtmax() { awk -v k="$2" 'function abs(x) { return x < 0 ? -x : x }
  { d = abs($(k) - $2); if (d > m) m = d } END { printf "%.1f", m * 1e6 }' "$W/dt_$1.dat"; }
head_rows
row "downshift: max \\|t_engage(dt/2) − t_engage(dt)\\| over z" "$(dtmax down 3) µs" "0.1 µs" "< 100 µs (contract)"
row "downshift: max \\|t_engage(dt/4) − t_engage(dt)\\|" "$(dtmax down 4) µs" "0.1 µs" "< 100 µs"
row "upshift: max \\|t_engage(dt/2) − t_engage(dt)\\|" "$(dtmax up 3) µs" "0.1 µs" "< 100 µs"
row "upshift: max \\|t_engage(dt/4) − t_engage(dt)\\|" "$(dtmax up 4) µs" "0.1 µs" "< 100 µs"
gplot dt_convergence 900 500 <<EOF
  set title 'Engagement time against the time step (dt = 10 us, controller at 10 us)'
  set xlabel 'spline alignment z [mm]'
  set ylabel 't_engage(dt/k) - t_engage(dt) [us]'
  set key bottom right; set yrange [-110:110]
  set arrow from graph 0, first 100 to graph 1, first 100 nohead dt 2 lc rgb '#d62728'
  set arrow from graph 0, first -100 to graph 1, first -100 nohead dt 2 lc rgb '#d62728'
  set label 'contract: |change| < 0.1 ms' at -3.9, 90 tc rgb '#d62728' font ',9'
  plot '$W/dt_down.dat' u 1:((\$3-\$2)*1e6) w lp pt 7 lw 2 lc rgb '#1f77b4' t 'downshift, dt/2', \
       '$W/dt_down.dat' u 1:((\$4-\$2)*1e6) w lp pt 6 lw 2 dt 2 lc rgb '#1f77b4' t 'downshift, dt/4', \
       '$W/dt_up.dat' u 1:((\$3-\$2)*1e6) w lp pt 5 lw 2 lc rgb '#ff7f0e' t 'upshift, dt/2', \
       '$W/dt_up.dat' u 1:((\$4-\$2)*1e6) w lp pt 4 lw 2 dt 2 lc rgb '#ff7f0e' t 'upshift, dt/4'
EOF
img dt_convergence "Change of the engagement time with dt/2 and dt/4"
DTW=$(printf '%s\n' "$(dtmax down 3)" "$(dtmax down 4)" "$(dtmax up 3)" "$(dtmax up 4)" | sort -g | tail -n 1)
if le "$DTW" 100; then V1="reproduces"; else V1="differs"; fi
verdict "$V1 (railcal's own contract)" \
  "The engagement time moves by at most a few tens of µs from dt to dt/4, well inside" \
  "0.1 ms, on both shifts and every alignment: the phase boundaries are located inside" \
  "the step by interpolation ([model.md §6.2](model.md#62-phase-boundaries-inside-a-step))," \
  "so the recorded times do not move in whole steps."
summ "dt/2, dt/4: t_engage changes < 0.1 ms" "at most $DTW µs" "$V1"

# =============================================================================
# 12 half-force override Monte-Carlo
say "Monte-Carlo ($MC_N samples)"
out "" "## 12 Half-force override, Monte-Carlo" ""
out "**Thesis** (§6.3.1): the second set's override \"allows only half of the force" \
  "maximum\"; bad alignments against the drag block out when the force is too low" \
  "(Figures 59–60). How often, the thesis does not say: railcal sweeps the everyday" \
  "spread of the downshift (\`downshift_3_2_sweep.yaml\`: z over one pitch, oil," \
  "plate gap, inertias, spring, cone wear, driving speeds) with the weak INDEX PI and" \
  "the override at half force (\`params/validation/halfforce_sweep.yaml\`) and at full" \
  "force (\`fullforce_sweep.yaml\`), 10 000 Monte-Carlo samples each (the CI test reruns them" \
  "with 2 000: the tolerances below are about three of its standard errors)."
sh_block "build/railcal batch params/validation/halfforce_sweep.yaml --samples 10000 --out half.db --json --quiet" \
  "build/railcal batch params/validation/fullforce_sweep.yaml --samples 10000 --out full.db --json --quiet"
"$R" batch $V/halfforce_sweep.yaml --samples $MC_N --out "$W/half.db" --json --quiet >"$W/half.json"
"$R" batch $V/fullforce_sweep.yaml --samples $MC_N --out "$W/full.db" --json --quiet >"$W/full.json"
mcv() { # FILE KEY [INDEX]: a top-level number or an element of a top-level pair
  # the top-level keys come before "metrics" (the bins below repeat their names)
  if [ $# -eq 2 ]; then sed 's/, "metrics".*//' "$1" | sed -n "s/.*\"$2\": \([-0-9.e]*\).*/\1/p"
  else sed 's/, "metrics".*//' "$1" | sed -n "s/.*\"$2\": \[\([-0-9.e]*\), \([-0-9.e]*\)\].*/\\$3/p"; fi
}
zbins() { # FILE -> lines "z_mid blockout_rate"
  sed 's/.*"z_bins": \[//; s/\], "input_bins".*//' "$1" | grep -o '"lo": [-0-9.e]*, "hi": [-0-9.e]*, "n": [0-9]*, "failures": [0-9]*, "failure_rate": [-0-9.e]*, "failure_ci": \[[-0-9.e]*, [-0-9.e]*\], "blockouts": [0-9]*' |
    awk '{ gsub(/[",:\[\]]/, " "); n = split($0, a, " "); for (i = 1; i < n; i++) v[a[i]] = a[i + 1]; print (v["lo"] + v["hi"]) / 2, v["blockouts"] / v["n"] }'
}
zbins "$W/half.json" >"$W/zb_half.dat"; zbins "$W/full.json" >"$W/zb_full.dat"
pct() { fmt "$1" 100 2; }
head_rows
row "half force: block-out share" "$(pct "$(mcv "$W/half.json" blockout_rate)") %" "1.5 %" "block-outs at low force"
row "half force: its 95 % Wilson interval" "[$(pct "$(mcv "$W/half.json" blockout_ci 1)"), $(pct "$(mcv "$W/half.json" blockout_ci 2)")] %" "2 %" "–"
row "half force: failure rate (every outcome but ENGAGED)" "$(pct "$(mcv "$W/half.json" failure_rate)") %" "1.5 %" "–"
row "full force: block-out share" "$(pct "$(mcv "$W/full.json" blockout_rate)") %" "0.3 %" "fewer with more force"
row "full force: its 95 % Wilson interval" "[$(pct "$(mcv "$W/full.json" blockout_ci 1)"), $(pct "$(mcv "$W/full.json" blockout_ci 2)")] %" "0.3 %" "–"
row "full force: failure rate (SYNC_FAIL of the thickest oil)" "$(pct "$(mcv "$W/full.json" failure_rate)") %" "0.3 %" "–"
gplot halfforce_mc 900 500 <<EOF
  set title 'Downshift 3-2, everyday spread, weak INDEX PI: block-out share by spline alignment'
  set xlabel 'spline alignment z [mm]  (z > 0: against the clutch drag)'
  set ylabel 'block-out share in the z bin [%]'
  set key top left; set xrange [-5:5]; set yrange [0:*]
  set style fill solid 0.6 noborder; set boxwidth 0.45
  plot '$W/zb_half.dat' u (\$1-0.22):(\$2*100) w boxes lc rgb '#ff7f0e' t 'override 0.525 A (half force)', \
       '$W/zb_full.dat' u (\$1+0.22):(\$2*100) w boxes lc rgb '#2ca02c' t 'override 1 A (full force)'
EOF
img halfforce_mc "Block-out share by z bin with the half- and full-force override"
HB=$(mcv "$W/half.json" blockout_rate); FB=$(mcv "$W/full.json" blockout_rate)
if awk -v a="$HB" -v b="$FB" 'BEGIN { exit !(a > b) }'; then V1="reproduces (more block-outs at half force)"; else V1="differs"; fi
verdict "$V1" \
  "With the override at half force a few percent of the everyday downshifts block out," \
  "all at alignments z > clearance, where the gear must be turned against the clutch" \
  "drag; the full-force override removes them (the few failures left are the" \
  "SYNC_FAILs of the thickest oil, [model.md §10](model.md#numbers-worth-knowing-table-2))." \
  "The shares depend on the calibration railcal had to choose (the thesis gives no" \
  "gains): the shipped INDEX PI never lets the override act, and then the override level" \
  "does not matter."
summ "Half-force override MC: block-out share" "block-outs at half force, fewer at full force (shares in section 12)" "$V1"

# =============================================================================
out "" "## Summary" "" "The numbers of the sections above, rounded (the check compares these exactly)." \
  "" "| claim (thesis) | railcal | verdict |" "|---|---|---|"
printf '%s\n' "${SUMMARY[@]}" >>"$DOC"
out "" "Choices this study makes where the thesis is silent: the controller gains (railcal's" \
  "hand-tuned defaults, and for sections 5, 6 and 12 a weak INDEX PI so that the" \
  "override acts), the override current of the block-out (0.25 A), half force as" \
  "0.525 A (4 bar), the spline clearance of 1.2 mm and the valve table of" \
  "\`params/thesis.yaml\`, and Table 2's viscosities taken at 40 °C for the oil temperature."

# =============================================================================
say "done"
[ -t 2 ] && echo >&2
awk '{ out = ""
  while (match($0, /@@[^@]*@[^@]*@[^@]*@@/)) {
    split(substr($0, RSTART + 2, RLENGTH - 4), f, "@")
    if (f[1] == "" || f[1] == "null") x = "–"
    else { x = sprintf("%." f[3] "f", f[1] * f[2]); if (x ~ /^-0(\.0*)?$/) x = substr(x, 2) }
    out = out substr($0, 1, RSTART - 1) x; $0 = substr($0, RSTART + RLENGTH) }
  print out $0 }' "$DOC" >"$DOC.fmt" && mv "$DOC.fmt" "$DOC"
if [ "$MODE" = full ]; then
  cp "$DOC" docs/validation.md
  echo "validate.sh: docs/validation.md and $FIG/ written in $(( $(date +%s) - T0 )) s" >&2
  exit 0
fi

# ---- the check: every number of docs/validation.md within its stated tolerance ----
awk -v gen="$DOC" '
  function nums(s, arr,   n) { n = 0
    while (match(s, /-?[0-9]+(\.[0-9]+)?([eE][-+]?[0-9]+)?/)) {
      arr[++n] = substr(s, RSTART, RLENGTH) + 0; s = substr(s, RSTART + RLENGTH) }
    return n }
  function skel(s) { gsub(/-?[0-9]+(\.[0-9]+)?([eE][-+]?[0-9]+)?/, "#", s); return s }
  function abs(x) { return x < 0 ? -x : x }
  function bad(i, msg) { printf "docs/validation.md:%d: %s\n", i, msg; fails++ }
  function cmpline(i, a, b,   na, nb, ca, cb, k, ta, tb, n1, n2, j, tol, t) {
    na = split(a, ca, "|"); nb = split(b, cb, "|")
    if (na != nb || substr(a, 1, 1) != "|") { bad(i, "the study now writes\n    " b "\n  instead of\n    " a); return }
    for (k = 1; k <= na; k++) {
      if (ca[k] == cb[k]) continue
      if (k < na && ca[k + 1] ~ /^ *± *[0-9]/ && skel(ca[k]) == skel(cb[k])) {
        nums(ca[k + 1], t); tol = t[1]
        n1 = nums(ca[k], ta); n2 = nums(cb[k], tb)
        for (j = 1; j <= n1; j++) if (abs(ta[j] - tb[j]) > tol * (1 + 1e-9))
          bad(i, "|" ca[2] "|: the doc says" ca[k] ", the study now gives" cb[k] " (tolerance" ca[k + 1] ")")
      } else bad(i, "|" ca[2] "|: the doc says" ca[k] ", the study now gives" cb[k])
    }
  }
  BEGIN { while ((getline l < gen) > 0) g[++ng] = l }
  { d[++nd] = $0 }
  END {
    for (i = 1; i <= nd || i <= ng; i++) if (d[i] != g[i]) cmpline(i, d[i], g[i])
    if (nd != ng) bad(nd, "the study now writes " ng " lines, the doc has " nd)
    if (fails) { printf "%d difference(s): regenerate with scripts/validate.sh and explain the change in the commit\n", fails; exit 1 }
    printf "docs/validation.md: every line and number reproduced (%d lines)\n", nd
  }' docs/validation.md

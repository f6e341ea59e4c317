#!/usr/bin/env bash
# The resource tables of docs/flight.md §8, measured: the onboard tracker (flight/) on the emulated
# flight processors, Cortex-M7 double (QEMU mps2-an500) and Cortex-M4F float (mps2-an386), through
# flight/target/replay (arm-none-eabi-gcc, QEMU -icount shift=6). For each problem
#   matunaga_four_link, homogeneous_12_link:
#     symdock plan problems/P.yaml --out D; symdock export D --format flight-c --out E;
#     flight/target/replay E D/tracker_log.csv
#   chain_101_link (planning it is slow: a synthetic rest-to-motion trajectory instead):
#     tests/flight/flight_export problems/chain_101_link.yaml E --synthetic;
#     flight/target/replay E E/tracker_log.csv
# with, in E, the tracker sources of the other problems' export folders (what `symdock export` of
# this build ships; replay compiles an export folder's own sources), so that every row measures the
# same library. Measured, per processor: the library's .text/.rodata/.data/.bss and the plan's
# .rodata (arm-none-eabi-size -A of the objects replay builds); sizeof sdf_tracker, sdf_input,
# sdf_output on the target; the static stack of sdf_step, sdf_rate and sdf_init (stack_usage.awk
# over the -fcallgraph-info=su call graphs; sdf_init is a macro over sdf_init_abi, whose graph is
# read from replay's build directory, SDF_REPLAY_WORK) and the measured (painted) stack of sdf_step
# and sdf_rate, the largest over the problems; the instructions of sdf_init, sdf_step (mean, max
# over the log's rows) and sdf_rate (mean, max over one call at the middle of every hold).
# Prints the markdown of both tables of §8 and one line with the tool versions.
#
# Usage: benchmarks/flight_resources.sh [BUILD_DIR] [--out FILE]
#   BUILD_DIR  the CMake build directory (default build): BUILD_DIR/apps/symdock and
#              BUILD_DIR/tests/flight/flight_export.
#   --out FILE write the output to FILE (replaced at the end, never left partial) instead of stdout.
# Exit: 0 done; 1 a command or a replay failed (its output on stderr), or the problems disagree on
# what does not depend on the plan; 2 usage; 77 arm-none-eabi-gcc, arm-none-eabi-size,
# qemu-system-arm, the symdock binary or flight_export missing.
set -euo pipefail

usage() { echo "usage: $0 [BUILD_DIR] [--out FILE]" >&2; exit 2; }
build=build out=""
have_build=0
while [ $# -gt 0 ]; do
  case $1 in
    --out) [ $# -ge 2 ] || usage; out=$2; shift 2 ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    -*) usage ;;
    *) [ $have_build -eq 0 ] || usage; build=$1; have_build=1; shift ;;
  esac
done

root=$(cd "$(dirname "$0")/.." && pwd)
replay=$root/flight/target/replay
skip() { echo "flight_resources: $1: skipped" >&2; exit 77; }
for tool in arm-none-eabi-gcc arm-none-eabi-size qemu-system-arm; do
  command -v "$tool" >/dev/null 2>&1 || skip "$tool not found"
done
[ -d "$build" ] || skip "no build directory $build"
build=$(cd "$build" && pwd)
symdock=$build/apps/symdock
flight_export=$build/tests/flight/flight_export
[ -x "$symdock" ] || skip "no symdock binary $symdock"
[ -x "$flight_export" ] || skip "no $flight_export (build the tests)"

start=$(date +%s)
tmp=$(mktemp -d "${TMPDIR:-/tmp}/flight_resources.XXXXXX")
out_tmp=""
trap 'rm -rf "$tmp"; if [ -n "$out_tmp" ]; then rm -f "$out_tmp"; fi' EXIT

fail() { echo "flight_resources: $*" >&2; exit 1; }
# quiet LOG CMD...: runs CMD with its output in LOG; on failure shows LOG and stops.
quiet() {
  local log=$1; shift
  if ! "$@" >"$log" 2>&1; then cat "$log" >&2; fail "failed: $*"; fi
}

# The tracker's sources in an export folder (replay compiles these when a folder holds them).
tracker_files=(symdock_flight.h sdf_internal.h sdf_host_names.h sdf_tracker.c sdf_kinematics.c sdf_trajectory.c sdf_crc.c)
problems=(matunaga_four_link homogeneous_12_link chain_101_link)
declare -A M   # M[problem.target.key]: the measurements
targets=(m7 m4f)

# parse PROBLEM REPLAY-OUTPUT: replay's lines -> M[PROBLEM.TARGET.KEY].
parse() {
  local p=$1 k v
  while read -r k v; do M[$p.$k]=$v; done < <(awk '
    function grab(re,   s) { if (!match($0, re)) return "?"; s = substr($0, RSTART, RLENGTH); sub(/.* /, "", s); return s }
    function put(k, v) { print t "." k " " v }
    /^== cortex-m7-double/ { t = "m7" } /^== cortex-m4f-float/ { t = "m4f" }
    t == "" { next }
    /^replay: (double|float) build/ {
      put("n", grab("plan n = [0-9]+")); put("N", grab("N = [0-9]+")); put("K", grab("K = [0-9]+"))
      put("tracker", grab("sizeof sdf_tracker [0-9]+")); put("input", grab("sdf_input [0-9]+"))
      put("output", grab("sdf_output [0-9]+")) }
    /^replay: instructions/ {
      put("init", grab("sdf_init [0-9.]+"))
      put("step_mean", grab("sdf_step mean [0-9.]+")); put("step_max", grab("sdf_step mean [0-9.]+ max [0-9.]+"))
      put("rate_mean", grab("sdf_rate mean [0-9.]+")); put("rate_max", grab("sdf_rate mean [0-9.]+ max [0-9.]+"))
      put("stack_step", grab("stack sdf_step [0-9]+")); put("stack_rate", grab("stack sdf_step [0-9]+ B, sdf_rate [0-9]+")) }
    /^resources: library/ {
      put("text", grab("\\.text [0-9]+")); put("rodata", grab("\\.rodata [0-9]+"))
      put("data", grab("\\.data [0-9]+")); put("bss", grab("\\.bss [0-9]+")) }
    /^resources: plan/ { put("plan_rodata", grab("\\.rodata [0-9]+")) }
    /^resources: stack sdf_(step|rate):/ {
      r = grab("stack sdf_[a-z]+"); sub(/^stack /, "", r); sub(/^sdf_/, "", r)
      put("static_" r, grab(": [0-9]+")); c = $0; sub(/^[^(]*\(/, "", c); sub(/\)$/, "", c); put("chain_" r, c) }
  ' "$2")
}

# static_init PROBLEM TARGET DIR: the static stack of sdf_init from replay's call graphs in DIR
# (sdf_init is a macro over sdf_init_abi; a function sdf_init, if there is one, is used instead).
static_init() {
  local p=$1 t=$2 dir=$3 fn=sdf_init line
  if ! grep -q 'title: "sdf_init"' "$dir"/*.ci; then fn=sdf_init_abi; fi
  grep -q "title: \"$fn\"" "$dir"/*.ci || fail "$p $t: no $fn in the call graphs of $dir"
  line=$(awk -v root=$fn -f "$root/flight/target/stack_usage.awk" "$dir"/*.ci)
  M[$p.$t.static_init]=$(sed -n 's/^stack [a-z_]*: \([0-9]*\) bytes.*/\1/p' <<<"$line")
  M[$p.$t.chain_init]=$(sed 's/^[^(]*(//; s/)$//' <<<"$line")
}

lib_dir=""
for p in "${problems[@]}"; do
  d=$tmp/$p
  mkdir -p "$d"
  if [ "$p" = chain_101_link ]; then
    quiet "$d/export.log" "$flight_export" "$root/problems/$p.yaml" "$d/export" --synthetic
    [ -n "$lib_dir" ] || fail "no export folder to take the tracker sources from"
    for f in "${tracker_files[@]}"; do cp "$lib_dir/$f" "$d/export/"; done
    log=$d/export/tracker_log.csv
  else
    quiet "$d/plan.log" "$symdock" plan "$root/problems/$p.yaml" --out "$d/plan"
    quiet "$d/export.log" "$symdock" export "$d/plan" --format flight-c --out "$d/export"
    log=$d/plan/tracker_log.csv
    if [ -z "$lib_dir" ]; then
      lib_dir=$d/export
      for f in "${tracker_files[@]}"; do
        cmp -s "$lib_dir/$f" "$root/flight/$f" ||
          echo "flight_resources: note: $f of $build's export differs from flight/$f (rebuild $build to measure flight/)" >&2
      done
    fi
  fi
  SDF_REPLAY_WORK=$d/work quiet "$d/replay.out" "$replay" "$d/export" "$log"
  parse "$p" "$d/replay.out"
  static_init "$p" m7 "$d/work/cortex-m7-double"
  static_init "$p" m4f "$d/work/cortex-m4f-float"
done

# Every measurement present and a number.
keys=(n N K tracker input output init step_mean step_max rate_mean rate_max stack_step stack_rate text rodata data bss
      plan_rodata static_step static_rate static_init)
for p in "${problems[@]}"; do
  for t in "${targets[@]}"; do
    for k in "${keys[@]}"; do
      v=${M[$p.$t.$k]:-?}
      [[ $v =~ ^[0-9]+(\.[0-9]+)?$ ]] || fail "$p $t: no $k in replay's output ($tmp/$p/replay.out)"
    done
  done
done
# What does not depend on the plan: the same for every problem (the same library).
first=${problems[0]}
for p in "${problems[@]:1}"; do
  for t in "${targets[@]}"; do
    for k in tracker input output text rodata data bss static_step static_rate static_init; do
      [ "${M[$p.$t.$k]}" = "${M[$first.$t.$k]}" ] ||
        fail "$t $k: $first ${M[$first.$t.$k]}, $p ${M[$p.$t.$k]} (not the same library?)"
    done
  done
done
# The measured stacks: the largest over the problems.
for t in "${targets[@]}"; do
  for k in stack_step stack_rate; do
    m=0
    for p in "${problems[@]}"; do
      if [ "${M[$p.$t.$k]}" -gt "$m" ]; then m=${M[$p.$t.$k]}; fi
    done
    M[max.$t.$k]=$m
  done
done

# lib_note CHAIN: what the static count leaves out, from the deepest chain's library leaf: the
# compiler's soft-double or other runtime (libm's functions: nothing, counted 0 as §8 says).
lib_note() {
  local leaf
  leaf=$(grep -o '[A-Za-z_0-9]* +lib' <<<"$1" | head -1 | sed 's/ +lib//') || true
  case $leaf in
    "") ;;
    __aeabi_d*|__*df*) printf ' + soft-double runtime' ;;
    __*) printf ' + runtime' ;;
  esac
}
# frames CHAIN: "f 216 -> g 112 -> sqrt +lib" -> "f 216, g 112".
frames() { sed 's/ -> [A-Za-z_0-9]* +lib//g; s/^ *[A-Za-z_0-9]* +lib$//; s/ -> /, /g' <<<"$1"; }
# kilo N: instructions as 3 significant digits in thousands.
kilo() { awk -v x="$1" 'BEGIN { if (x >= 99950) printf "%.0f k", x / 1000; else if (x >= 9995) printf "%.1f k", x / 1000;
                                 else if (x >= 1000) printf "%.2f k", x / 1000; else printf "%.0f", x }'; }
both() {  # both P KEY: "m7 / m4f" of one key
  printf '%s / %s' "${M[$1.m7.$2]}" "${M[$1.m4f.$2]}"
}

p=$first
max_joints=$(sed -n 's/^#define SDF_MAX_JOINTS \([0-9]*\).*/\1/p' "$lib_dir/symdock_flight.h" | head -1)
[ -n "$max_joints" ] || fail "no SDF_MAX_JOINTS in $lib_dir/symdock_flight.h"
row() { printf '| %s | %s | %s |\n' "$1" "$2" "$3"; }
cell_io() {  # sdf_input, sdf_output of one target
  if [ "${M[$p.$1.input]}" = "${M[$p.$1.output]}" ]; then printf '%s B each' "${M[$p.$1.input]}"
  else printf '%s / %s B' "${M[$p.$1.input]}" "${M[$p.$1.output]}"; fi
}
cell_step() {
  local c=${M[$p.$1.chain_step]} f
  f=$(frames "$c")
  printf '%s B%s%s / %s B' "${M[$p.$1.static_step]}" "${f:+ ($f)}" "$(lib_note "$c")" "${M[max.$1.stack_step]}"
}
{
  echo "| | Cortex-M7 double | Cortex-M4F float |"
  echo "|---|---|---|"
  row "library .text / .rodata / .data / .bss" \
      "${M[$p.m7.text]} / ${M[$p.m7.rodata]} / ${M[$p.m7.data]} / ${M[$p.m7.bss]} B" \
      "${M[$p.m4f.text]} / ${M[$p.m4f.rodata]} / ${M[$p.m4f.data]} / ${M[$p.m4f.bss]} B"
  row "\`sdf_tracker\` (caller's RAM, any N <= $max_joints; the board's \`sizeof\` in the PIL hello, §5.4)" \
      "${M[$p.m7.tracker]} B" "${M[$p.m4f.tracker]} B"
  row "\`sdf_input\`, \`sdf_output\`" "$(cell_io m7)" "$(cell_io m4f)"
  row "stack \`sdf_step\`: static chain / measured" "$(cell_step m7)" "$(cell_step m4f)"
  row "stack \`sdf_rate\`: static / measured" \
      "${M[$p.m7.static_rate]} B$(lib_note "${M[$p.m7.chain_rate]}") / ${M[max.m7.stack_rate]} B" \
      "${M[$p.m4f.static_rate]} B$(lib_note "${M[$p.m4f.chain_rate]}") / ${M[max.m4f.stack_rate]} B"
  row "stack \`sdf_init\`: static" \
      "${M[$p.m7.static_init]} B$(lib_note "${M[$p.m7.chain_init]}")" \
      "${M[$p.m4f.static_init]} B$(lib_note "${M[$p.m4f.chain_init]}")"
  echo
  echo "| N (problem) | plan .rodata (double / float) | \`sdf_init\` M7 / M4F | \`sdf_step\` mean / max, M7 | \`sdf_step\` mean / max, M4F | \`sdf_rate\` mean / max, M7 | \`sdf_rate\` mean / max, M4F |"
  echo "|---|---|---|---|---|---|---|"
  for p in "${problems[@]}"; do
    printf '| %s (%s, n = %s, K = %s) | %s B | %s / %s | %s / %s | %s / %s | %s / %s | %s / %s |\n' \
      "${M[$p.m7.N]}" "$p" "${M[$p.m7.n]}" "${M[$p.m7.K]}" "$(both "$p" plan_rodata)" \
      "$(kilo "${M[$p.m7.init]}")" "$(kilo "${M[$p.m4f.init]}")" \
      "${M[$p.m7.step_mean]}" "${M[$p.m7.step_max]}" "${M[$p.m4f.step_mean]}" "${M[$p.m4f.step_max]}" \
      "${M[$p.m7.rate_mean]}" "${M[$p.m7.rate_max]}" "${M[$p.m4f.rate_mean]}" "${M[$p.m4f.rate_max]}"
  done
  echo
  echo "Tools: \`$(arm-none-eabi-gcc --version | head -1)\`, \`$(qemu-system-arm --version | head -1)\`."
} > "$tmp/out.md"

if [ -n "$out" ]; then
  out_tmp=$(mktemp "$(dirname "$out")/.$(basename "$out").XXXXXX")
  cp "$tmp/out.md" "$out_tmp"
  chmod "$(printf '%o' $(( 0666 & ~$(umask) )))" "$out_tmp"
  mv -f "$out_tmp" "$out"
  out_tmp=""
else
  cat "$tmp/out.md"
fi
echo "flight_resources: $(( $(date +%s) - start )) s" >&2

#!/usr/bin/env bash
# Runs the flight tracker's libFuzzer target (fuzz_flight.cpp). Usage: run_flight.sh BINARY SECONDS [FINDINGS_DIR]
#   1. replays every file in tests/fuzz/regressions_flight/ (inputs once found, kept fixed);
#   2. SECONDS > 0: fuzzes that long on 1 worker from a scratch corpus seeded with those inputs.
# Exit status non-zero on any finding (a contract check abort, ASan, UBSan, a timeout of -timeout s).
set -euo pipefail
bin=$1
seconds=$2
here=$(cd "$(dirname "$0")" && pwd)
findings=${3:-$(mktemp -d /tmp/symdock-fuzz-flight-findings.XXXXXX)}
mkdir -p "$findings"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
opts=(-timeout=10 -rss_limit_mb=2048 -artifact_prefix="$findings/" -print_final_stats=1 -max_len=4096)
shopt -s nullglob
regressions=("$here"/regressions_flight/*)
if [ ${#regressions[@]} -gt 0 ]; then
  echo "fuzz_flight: replaying ${#regressions[@]} regression inputs"
  "$bin" "${opts[@]}" -runs=1 "${regressions[@]}"
fi
[ "$seconds" -gt 0 ] || exit 0
scratch=$(mktemp -d /tmp/symdock-fuzz-flight-corpus.XXXXXX)
trap 'rm -rf "$scratch"' EXIT
[ ${#regressions[@]} -eq 0 ] || cp "${regressions[@]}" "$scratch"/
echo "fuzz_flight: $seconds s, findings into $findings"
"$bin" "${opts[@]}" -max_total_time="$seconds" "$scratch"

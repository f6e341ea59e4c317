#!/usr/bin/env bash
# Runs a libFuzzer target of tests/fuzz. Usage: run.sh BINARY SECONDS [FINDINGS_DIR]
#   1. replays every file in tests/fuzz/regressions/ (inputs the fuzzer once found: crash, hang,
#      sanitizer report; fixed in the code, kept here so that they stay fixed);
#   2. SECONDS > 0: fuzzes that long on 1 worker, on a scratch copy of the seed corpus
#      (problems/*.yaml + tests/fuzz/corpus/ + the regressions: the checked-in files never grow).
# Each input gets -timeout seconds (a slower input is a finding) and -rss_limit_mb of memory. New
# crash/timeout inputs are written to FINDINGS_DIR (default: a fresh temporary directory): copy
# them into tests/fuzz/regressions/ once fixed. Exit status non-zero on any finding.
set -euo pipefail
bin=$1
seconds=$2
here=$(cd "$(dirname "$0")" && pwd)
findings=${3:-$(mktemp -d /tmp/symdock-fuzz-findings.XXXXXX)}
mkdir -p "$findings"
timeout_s=${SYMDOCK_FUZZ_TIMEOUT:-20}
rss_mb=${SYMDOCK_FUZZ_RSS_MB:-4096}
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
opts=(-timeout="$timeout_s" -rss_limit_mb="$rss_mb" -artifact_prefix="$findings/" -print_final_stats=1)

shopt -s nullglob
regressions=()
for f in "$here"/regressions/*; do [ "$(basename "$f")" = README.md ] || regressions+=("$f"); done
if [ ${#regressions[@]} -gt 0 ]; then
  echo "fuzz: replaying ${#regressions[@]} regression inputs"
  "$bin" "${opts[@]}" -runs=1 "${regressions[@]}"
fi
[ "$seconds" -gt 0 ] || exit 0

scratch=$(mktemp -d /tmp/symdock-fuzz-corpus.XXXXXX)
trap 'rm -rf "$scratch"' EXIT
cp "$here"/../../problems/*.yaml "$here"/corpus/* "$scratch"/
[ ${#regressions[@]} -eq 0 ] || cp "${regressions[@]}" "$scratch"/
echo "fuzz: $seconds s on $(ls "$scratch" | wc -l) seed inputs, findings into $findings"
"$bin" "${opts[@]}" -max_total_time="$seconds" -max_len=65536 -dict="$here/problem.dict" "$scratch"  # one process

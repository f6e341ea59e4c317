#!/usr/bin/env bash
# CTest flight_cppcheck, over flight/ (the library and the target start-up) for both real types:
#   1. cppcheck --enable=warning,style,portability,performance --error-exitcode=1: no finding;
#   2. cppcheck's MISRA C:2012 addon: its findings per (rule, file) against the deviation list
#      (misra_count.py): a new finding, or a listed one that is gone, fails with the rule and file.
# Exit 77 (skip) without cppcheck or without its misra addon (or python3, which runs it).
# Usage: cppcheck.sh FLIGHT_DIR [DEVIATIONS]   (DEVIATIONS: default FLIGHT_DIR/misra_deviations.txt)
set -euo pipefail
flight=$1
deviations=${2:-$flight/misra_deviations.txt}
command -v cppcheck >/dev/null 2>&1 || { echo "cppcheck not found: skipped"; exit 77; }
here=$(cd "$(dirname "$0")" && pwd)
sources=("$flight"/sdf_*.c "$flight"/target/startup.c)
for real in double float; do
  cppcheck --enable=warning,style,portability,performance --error-exitcode=1 --std=c99 --language=c -q -D__GNUC__ \
    -DSDF_REAL=$real -I"$flight" "${sources[@]}"
  echo "cppcheck: $real ok"
done

# The MISRA addon. No MISRA rule texts on this machine: the addon then gives every finding the same
# message, and cppcheck keeps only one finding per line, hiding a second rule's. A rule-texts stub
# that names no rule's text gives each rule its own message ("misra violation 1506 with no text..."),
# so that each rule is reported on its own (still at most once per line).
command -v python3 >/dev/null 2>&1 || { echo "python3 not found (the misra addon needs it): skipped"; exit 77; }
work=$(mktemp -d /tmp/sdf-misra.XXXXXX); trap 'rm -rf "$work"' EXIT
printf 'Appendix A Summary of guidelines\nRule 1.1 Required\nPlaceholder: no rule text.\n' >"$work/rule_texts.txt"
printf '{"script": "misra.py", "args": ["--rule-texts=%s"]}\n' "$work/rule_texts.txt" >"$work/misra.json"
# The addon must be there and work: a probe with a known violation (rule 8.4, no prior declaration).
printf 'int sdf_probe(void) { return 0; }\n' >"$work/probe.c"
probe=$(cppcheck --addon="$work/misra.json" -q --template='{id}' "$work/probe.c" 2>&1 || true)
if ! grep -qx 'misra-c2012-8\.4' <<<"$probe"; then
  echo "cppcheck's misra addon (misra.py) not found or not working: skipped"; exit 77
fi
[ -f "$deviations" ] || { echo "misra: FAIL: no deviation list $deviations"; exit 1; }
for real in double float; do
  cppcheck --addon="$work/misra.json" --std=c99 --language=c -q -D__GNUC__ -DSDF_REAL=$real -I"$flight" \
    --template='{file}:{line}:{column}:{id}' "${sources[@]}" >"$work/misra_$real.txt" 2>&1
done
python3 "$here/misra_count.py" "$deviations" "$flight" "$work/misra_double.txt" "$work/misra_float.txt"

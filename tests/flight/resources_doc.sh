#!/usr/bin/env bash
# CTest flight_resources_doc: the tables of docs/flight.md §8 are what benchmarks/flight_resources.sh
# measures now (section sizes, struct sizes, stacks, instruction counts under QEMU -icount: all
# deterministic). A change of the tracker that moves a figure fails here until §8 is re-measured:
#   benchmarks/flight_resources.sh build --out /tmp/sec8.md, then paste its tables into §8.
# Exit 77 (skip) where the script skips (no arm-none-eabi-gcc or qemu-system-arm).
# Usage: resources_doc.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src=$1 build=$2
work=$(mktemp -d /tmp/sdf-resources.XXXXXX); trap 'rm -rf "$work"' EXIT
status=0
"$src/benchmarks/flight_resources.sh" "$build" --out "$work/measured.md" 2>"$work/err" || status=$?
if [ "$status" -eq 77 ]; then cat "$work/err"; exit 77; fi
if [ "$status" -ne 0 ]; then cat "$work/err" >&2; exit 1; fi
sed -n '/^## 8\. Resources/,/^## 9\./p' "$src/docs/flight.md" | grep '^|' > "$work/doc.md"
grep '^|' "$work/measured.md" > "$work/tables.md"
if ! diff -u "$work/doc.md" "$work/tables.md"; then
  echo "docs/flight.md §8 differs from benchmarks/flight_resources.sh's measurement (diff above: - doc, + measured)" >&2
  exit 1
fi
echo "docs/flight.md §8: $(wc -l < "$work/tables.md") table rows as measured"

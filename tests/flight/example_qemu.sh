#!/usr/bin/env bash
# An exported folder's example firmware runs on its own (docs/flight.md §5.4):
#   example_qemu.sh EXPORT_DIR
# on a copy of the folder, `make qemu-m7` and `make qemu-m4f` must print a captured docking and
# exit 0, with no file from outside the folder; `make OPT="-O2 -ffast-math"` must be refused.
# Exit 77 (ctest skip) when arm-none-eabi-gcc or qemu-system-arm is missing.
set -euo pipefail
if [ $# -ne 1 ]; then echo "usage: $0 EXPORT_DIR" >&2; exit 2; fi
for tool in make arm-none-eabi-gcc qemu-system-arm; do
  if ! command -v "$tool" >/dev/null 2>&1; then echo "example_qemu: $tool not found: skipped"; exit 77; fi
done
work=$(mktemp -d /tmp/sdf-example.XXXXXX)
trap 'rm -rf "$work"' EXIT
cp -r "$1" "$work/export"
rm -rf "$work/export/build"
cd "$work/export"
for board in qemu-m7 qemu-m4f; do
  out=$(timeout 300 make -s $board)
  echo "$out"
  grep -q "^example: CAPTURED at t = " <<<"$out" || { echo "example_qemu: $board did not capture" >&2; exit 1; }
done
if make -s OPT="-O2 -ffast-math" cortex-m7 >"$work/fast.log" 2>&1; then
  echo "example_qemu: OPT=-ffast-math was accepted" >&2
  exit 1
fi
grep -q "are refused" "$work/fast.log" || { cat "$work/fast.log" >&2; exit 1; }
echo "example_qemu: PASS"

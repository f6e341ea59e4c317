#!/usr/bin/env bash
# Processor in the loop (docs/flight.md §5.4) on the real CLI's output:
#   pil.sh SYMDOCK EXPORT_DIR PROBLEM TARGET OUT_DIR
# runs `symdock verify EXPORT_DIR --problem PROBLEM --pil TARGET --out OUT_DIR --json` and requires
# exit 0, a board flight captured at T inside the window that computes what the host computes and
# closes the loop as the host does (pil.host_comparison.passed), every sample's instruction count,
# and the board's tracker_log.csv with one row per sample. Exit 77 (ctest skip) when make,
# arm-none-eabi-gcc or qemu-system-arm is missing.
set -euo pipefail
if [ $# -ne 5 ]; then echo "usage: $0 SYMDOCK EXPORT_DIR PROBLEM TARGET OUT_DIR" >&2; exit 2; fi
symdock=$1 export_dir=$2 problem=$3 target=$4 out=$5
for tool in make arm-none-eabi-gcc qemu-system-arm; do
  if ! command -v "$tool" >/dev/null 2>&1; then echo "pil: $tool not found: skipped"; exit 77; fi
done
rm -rf "$out"
"$symdock" verify "$export_dir" --problem "$problem" --pil "$target" --out "$out" --json > "$out.json"
python3 - "$out.json" "$out/tracker_log.csv" "$target" <<'PY'
import csv, json, sys
r = json.load(open(sys.argv[1]))
p = r["pil"]
assert r["status"] == "verified", r["status"]
assert p["target"] == sys.argv[3], p["target"]
assert p["tracked"]["captured_at_T"] and p["tracked"]["inside_window"], p["tracked"]
c = p["host_comparison"]
assert c["passed"] and c["rows"] == c["host_rows"] and c["mode_mismatches"] == 0 and c["status_mismatches"] == 0, c
if p["real"] == "double":
    assert c["max_relative_deviation"] <= 1e-12 and c["closed_loop_deviation"] <= c["closed_loop_allowance"], c
else:
    assert c["max_bound_ratio"] <= 1.0, c
assert p["samples"] == c["rows"] and p["step_instructions"]["max"] > 0 and p["rate_calls"] > 0, p
assert 0.0 < p["cpu_load"] < 1.0, p["cpu_load"]
rows = list(csv.reader(open(sys.argv[2])))
assert len(rows) == 1 + p["samples"], (len(rows), p["samples"])
print("pil: %s: %d samples, sdf_step max %d instructions, CPU load %.3g %%, same %.3g, loop %.3g (allowance %.3g)" % (
    p["target"], p["samples"], p["step_instructions"]["max"], 100 * p["cpu_load"],
    c["max_relative_deviation"] if p["real"] == "double" else c["max_bound_ratio"], c["closed_loop_deviation"],
    c["closed_loop_allowance"]))
PY

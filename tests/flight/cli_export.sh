#!/usr/bin/env bash
# The replays' fixture through the real CLI (docs/flight.md §6):
#   cli_export.sh SYMDOCK PROBLEM.yaml WORK
# symdock plan PROBLEM --out WORK/plan (the validation's tracker_log.csv), symdock export WORK/plan
# --format flight-c --out WORK/export, then symdock verify WORK/export --problem PROBLEM --out
# WORK/verify, whose software-in-the-loop flight of the folder's plan must log exactly the rows of
# the plan's validation flight (cmp). Exit 0 on success, non-zero otherwise.
set -euo pipefail
if [ $# -ne 3 ]; then echo "usage: $0 SYMDOCK PROBLEM.yaml WORK" >&2; exit 2; fi
symdock=$1 problem=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
"$symdock" plan "$problem" --out "$work/plan" >/dev/null
"$symdock" export "$work/plan" --format flight-c --out "$work/export"
"$symdock" verify "$work/export" --problem "$problem" --out "$work/verify"
cmp "$work/plan/tracker_log.csv" "$work/verify/tracker_log.csv"
echo "cli_export: $(basename "$problem"): planned, exported as flight-c, verified; verify's tracker log equals the plan's"

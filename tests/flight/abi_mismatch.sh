#!/usr/bin/env bash
# A caller compiled with another configuration than the library is refused at run time
# (docs/flight.md §2.1): abi_mismatch.sh CC FLIGHT_DIR builds the double library with SDF_MAX_JOINTS
# 50, then three callers of sdf_init (NULL plan: a matching caller gets SDF_ERR_NULL, 1): the same
# configuration (1), -DSDF_REAL=float (SDF_ERR_ABI, 20) and -DSDF_MAX_JOINTS=8 (20).
set -euo pipefail
if [ $# -ne 2 ]; then echo "usage: $0 CC FLIGHT_DIR" >&2; exit 2; fi
cc=$1 flight=$2
work=$(mktemp -d /tmp/sdf-abi.XXXXXX)
trap 'rm -rf "$work"' EXIT
for src in sdf_tracker sdf_kinematics sdf_trajectory sdf_crc; do
  "$cc" -std=c99 -O1 -ffp-contract=off -I"$flight" -c "$flight/$src.c" -o "$work/$src.o"
done
cat > "$work/caller.c" <<'C'
#include <stdio.h>
#include "symdock_flight.h"
int main(void) {
  static sdf_tracker tracker;
  printf("%d\n", (int)sdf_init(&tracker, NULL));
  return 0;
}
C
status=0
for case in "same:1:" "float:20:-DSDF_REAL=float" "joints:20:-DSDF_MAX_JOINTS=8"; do
  IFS=: read -r name want flags <<<"$case"
  "$cc" -std=c99 -I"$flight" $flags "$work/caller.c" "$work"/sdf_*.o -lm -o "$work/caller_$name"
  got=$("$work/caller_$name")
  echo "abi_mismatch: caller $name ($flags): sdf_init -> $got (want $want)"
  [ "$got" = "$want" ] || status=1
done
exit $status

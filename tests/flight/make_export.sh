#!/usr/bin/env bash
# A flight-c folder builds on its own with its Makefile (the strict flags, -Werror):
#   make_export.sh EXPORT_DIR
# on a copy of the folder: `make` (the default build), `make REAL=double`, `make REAL=float`, and
# when arm-none-eabi-gcc is installed `make arm` (Cortex-M7 double, Cortex-M4F float); then links
# a host program against each host library that calls sdf_init on symdock_plan and requires SDF_OK.
# Exit 0 on success, 1 on a failure, 77 (ctest skip) never: the host builds always run.
set -euo pipefail
if [ $# -ne 1 ]; then echo "usage: $0 EXPORT_DIR" >&2; exit 2; fi
work=$(mktemp -d /tmp/sdf-make.XXXXXX)
trap 'rm -rf "$work"' EXIT
cp -r "$1" "$work/export"
rm -rf "$work/export/build"
cd "$work/export"
make
for real in double float; do
  make REAL=$real
  cat > "$work/init_$real.c" <<'PROG'
#include "symdock_flight.h"
#include "sdf_plan_data.h"
#include <stdio.h>
int main(void) {
  static sdf_tracker tracker;
  const sdf_status st = sdf_init(&tracker, &symdock_plan);
  printf("make_export: sdf_init (%s) -> %d\n", SDF_REAL_IS_FLOAT ? "float" : "double", (int)st);
  return st == SDF_OK ? 0 : 1;
}
PROG
  # A caller compiles with the folder's sizes too (the Makefile's SIZES: -DSDF_MAX_JOINTS beyond 50 joints).
  sizes=$(sed -n 's/^SIZES := *//p' Makefile)
  ${CC:-cc} -std=c99 -DSDF_REAL=$real $sizes -I. "$work/init_$real.c" build/host-$real/libsymdock_flight.a -lm -o "$work/init_$real"
  "$work/init_$real"
done
if command -v arm-none-eabi-gcc >/dev/null 2>&1; then
  make arm
  for lib in build/cortex-m7/libsymdock_flight.a build/cortex-m4f/libsymdock_flight.a; do
    [ -s "$lib" ] || { echo "make_export: $lib missing" >&2; exit 1; }
  done
  echo "make_export: host (double, float) and ARM (cortex-m7 double, cortex-m4f float) builds ok"
else
  echo "make_export: host (double, float) builds ok; arm-none-eabi-gcc not installed: ARM builds not run"
fi

#!/usr/bin/env bash
# CTest flight_strict_flags: every flight/ source compiles as C99 with the strict flags of
# docs/flight.md §2.1 and -Werror, for SDF_REAL=double and SDF_REAL=float, with the given compiler
# (and with arm-none-eabi-gcc for the two flight processors when it is installed).
# Usage: strict_flags.sh CC FLIGHT_DIR
set -euo pipefail
cc=$1; flight=$2
work=$(mktemp -d /tmp/sdf-strict.XXXXXX); trap 'rm -rf "$work"' EXIT
flags=(-std=c99 -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Wdouble-promotion -Werror -Wfloat-equal -O2)
compile() {  # compile LABEL COMPILER FLAGS...
  local label=$1 compiler=$2; shift 2
  for src in "$flight"/sdf_*.c; do
    "$compiler" "${flags[@]}" "$@" -I"$flight" -c "$src" -o "$work/$(basename "$src").o"
  done
  echo "strict: $label ok"
}
compile "host double" "$cc" -DSDF_REAL=double
compile "host float" "$cc" -DSDF_REAL=float
if command -v arm-none-eabi-gcc >/dev/null 2>&1; then
  compile "cortex-m7 double" arm-none-eabi-gcc -mthumb -mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard
  compile "cortex-m4f float" arm-none-eabi-gcc -mthumb -mcpu=cortex-m4 -mfpu=fpv4-sp-d16 -mfloat-abi=hard -DSDF_REAL=float
fi

#!/usr/bin/env bash
# CTest flight_fast_math_refused: the flight sources refuse to compile with -ffast-math or
# -ffinite-math-only (they would remove the NaN and infinity checks), in both real types, and compile
# without them. Usage: fast_math.sh CC FLIGHT_DIR
set -euo pipefail
cc=$1; flight=$2
work=$(mktemp -d /tmp/sdf-fastmath.XXXXXX); trap 'rm -rf "$work"' EXIT
for real in double float; do
  "$cc" -std=c99 -O2 -DSDF_REAL=$real -I"$flight" -c "$flight/sdf_tracker.c" -o "$work/ok.o"
  for flag in -ffast-math -ffinite-math-only; do
    if "$cc" -std=c99 -O2 $flag -DSDF_REAL=$real -I"$flight" -c "$flight/sdf_tracker.c" -o "$work/bad.o" 2>"$work/err"; then
      echo "fast-math: $real with $flag compiled: FAIL"; exit 1
    fi
    grep -q "do not build with -ffast-math" "$work/err" || { cat "$work/err"; echo "fast-math: wrong error: FAIL"; exit 1; }
    echo "fast-math: $real with $flag refused"
  done
done

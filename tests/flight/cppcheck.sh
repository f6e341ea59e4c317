#!/usr/bin/env bash
# CTest flight_cppcheck: cppcheck --enable=warning,style,portability,performance --error-exitcode=1
# over flight/ (the library and the target start-up) for both real types. Exit 77 (skip) without cppcheck.
# Usage: cppcheck.sh FLIGHT_DIR
set -euo pipefail
flight=$1
command -v cppcheck >/dev/null 2>&1 || { echo "cppcheck not found: skipped"; exit 77; }
for real in double float; do
  cppcheck --enable=warning,style,portability,performance --error-exitcode=1 --std=c99 --language=c -q \
    -DSDF_REAL=$real -I"$flight" "$flight"/sdf_*.c "$flight"/target/startup.c
  echo "cppcheck: $real ok"
done

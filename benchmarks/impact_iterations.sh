#!/usr/bin/env bash
# Impact-objective iteration table: every shipped problem (problems/*.yaml) and suite problem
# (problems/suite/*.yaml) planned with `symdock plan P --objective impact --seed S` for seeds 1..S_MAX.
# Prints CSV: problem,seed,status,iterations,ipopt_status,normal_speed,impulse,total_time
# Usage: benchmarks/impact_iterations.sh [SYMDOCK] [S_MAX] [PROBLEM...]
#   SYMDOCK  the CLI (default build/apps/symdock); S_MAX default 10;
#   PROBLEM  default: problems/*.yaml problems/suite/*.yaml
set -euo pipefail
SYMDOCK=${1:-build/apps/symdock}
SMAX=${2:-10}
shift $(( $# > 2 ? 2 : $# ))
if [ $# -gt 0 ]; then PROBLEMS=("$@"); else PROBLEMS=(problems/*.yaml problems/suite/*.yaml); fi
echo "problem,seed,status,iterations,ipopt_status,normal_speed,impulse,total_time"
for p in "${PROBLEMS[@]}"; do
  for s in $(seq 1 "$SMAX"); do
    out=$("$SYMDOCK" plan "$p" --objective impact --seed "$s" --json 2>/dev/null || true)
    python3 - "$p" "$s" "$out" <<'PY'
import json, sys
p, s, out = sys.argv[1], sys.argv[2], sys.argv[3]
try:
    d = json.loads(out)
except Exception:
    print(f"{p},{s},no_json,,,,,"); sys.exit()
o = (d.get("stages") or {}).get("optimization") or {}
c = d.get("contact") or {}
print(f"{p},{s},{d.get('status')},{o.get('iterations','')},{o.get('ipopt_status','')},"
      f"{c.get('normal_speed','')},{c.get('impulse','')},{d.get('total_time','')}")
PY
  done
done

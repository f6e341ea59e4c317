#!/usr/bin/env bash
# The robust-plan table of docs/benchmarks.md "Robust plans": for every problem, the nominal time
# plan and the robust one (`symdock plan P --robust 0.997`, certificate seed 1, one core: the time to
# plan), then each flown by an independent Monte Carlo of RUNS runs with seed 2 (`symdock montecarlo
# P` for the nominal plan, `symdock montecarlo --plan DIR` for the robust one; resolved-rate control
# in both). Prints CSV:
#   problem,nominal_T,robust_T,cost_percent,certified,cert_docked,cert_runs,wilson_low,margin_hi_mm_s,
#   margin_clearance_mm,robust_plan_seconds,nominal_docked,robust_docked,robust_wilson_low,rr_docked,runs
# Usage: benchmarks/robust_table.sh [SYMDOCK] [RUNS] [OUT] [--dispersions FILE] [PROBLEM...]
#   SYMDOCK default build/apps/symdock; RUNS default 10000; OUT (plan directories, campaigns) default
#   out/robust_table; PROBLEM default the five shipped problems up to 12 links.
set -euo pipefail
SYMDOCK=${1:-build/apps/symdock}
RUNS=${2:-10000}
OUT=${3:-out/robust_table}
shift $(( $# > 3 ? 3 : $# ))
DISP=()
if [ "${1:-}" = "--dispersions" ]; then DISP=(--dispersions "$2"); shift 2; fi
if [ $# -gt 0 ]; then PROBLEMS=("$@"); else
  PROBLEMS=(problems/matunaga_four_link.yaml problems/five_link_odd.yaml problems/homogeneous_12_link.yaml
            problems/fold_four_link.yaml problems/blocked_four_link.yaml); fi
mkdir -p "$OUT"
echo "problem,nominal_T,robust_T,cost_percent,certified,cert_docked,cert_runs,wilson_low,margin_hi_mm_s,margin_clearance_mm,robust_plan_seconds,nominal_docked,robust_docked,robust_wilson_low,rr_docked,runs"
for p in "${PROBLEMS[@]}"; do
  name=$(basename "$p" .yaml)
  rm -rf "$OUT/$name" && mkdir -p "$OUT/$name"
  start=$(date +%s.%N)
  "$SYMDOCK" plan "$p" --robust 0.997 "${DISP[@]}" --out "$OUT/$name/plan" --json > "$OUT/$name.plan.json" 2>/dev/null || true
  end=$(date +%s.%N)
  "$SYMDOCK" montecarlo "$p" --runs "$RUNS" --seed 2 --jobs 2 "${DISP[@]}" --out "$OUT/$name/mc_nominal" --json \
    > "$OUT/$name.mc_nominal.json" 2>/dev/null || true
  if [ -d "$OUT/$name/plan" ]; then
    "$SYMDOCK" montecarlo --plan "$OUT/$name/plan" --runs "$RUNS" --seed 2 --jobs 2 "${DISP[@]}" \
      --out "$OUT/$name/mc_robust" --json > "$OUT/$name.mc_robust.json" 2>/dev/null || true
  fi
  python3 - "$name" "$OUT" "$start" "$end" "$RUNS" <<'PY'
import json, os, sys
name, out, start, end, runs = sys.argv[1:]
def load(f):
    try:
        return json.load(open(os.path.join(out, f)))
    except Exception:
        return {}
pj, mn, mr = load(name + ".plan.json"), load(name + ".mc_nominal.json"), load(name + ".mc_robust.json")
r = pj.get("robust") or {}
m = r.get("margins") or {}
def rate(j, meth):
    x = ((j.get("methods") or {}).get(meth) or {})
    return x.get("docked_rate", ""), (x.get("docked_rate_wilson95") or ["", ""])[0]
nd, _ = rate(mn, "tracker")
rd, rw = rate(mr, "tracker")
rr, _ = rate(mn, "resolved_rate")
print(f"{name},{r.get('nominal_duration','')},{r.get('duration','')},{r.get('cost_percent','')},{r.get('certified','')},"
      f"{r.get('docked_runs','')},{r.get('runs','')},{r.get('wilson_low','')},{1e3*(m.get('speed_hi') or 0):.4f},"
      f"{1e3*(m.get('clearance') or 0):.4f},{float(end)-float(start):.2f},{nd},{rd},{rw},{rr},{runs}")
PY
done

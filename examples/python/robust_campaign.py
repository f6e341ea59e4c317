#!/usr/bin/env python3
"""Plans the Table 1 docking robustly (its docked rate under the default dispersions proven >= P by a campaign of the
onboard tracker, docs/physics.md §14), flies that plan in an independent Monte Carlo campaign, and draws the docked
rates with their Wilson intervals and the tracker's contact speeds against the capture window into a PNG.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/robust_campaign.py [OUT.png] [--robust P] [--runs N]
        [--seed S] [--jobs J]

The campaign's runs are fresh draws (seed S, runs 0..N-1), independent of the certificate's (its robust seed 1 and
runs after its sizing runs). When the plan cannot be certified (status not_certified), the nominal plan is flown
instead and the figure says so.
"""
import argparse
import os
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import symdock  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
PROBLEM = os.path.join(HERE, "..", "..", "problems", "matunaga_four_link.yaml")
METHODS = [("tracker", "the plan's tracker"), ("resolved_rate", "resolved-rate control (Eq. 43)"),
           ("resolved_rate_limited", "resolved-rate, within the limits")]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", nargs="?", default="robust_campaign.png")
    ap.add_argument("--robust", type=float, default=0.997, help="the docked rate P the plan must prove")
    ap.add_argument("--runs", type=int, default=2000, help="Monte Carlo runs")
    ap.add_argument("--seed", type=int, default=1, help="the campaign's seed")
    ap.add_argument("--jobs", type=int, default=2, help="threads of the certificate and of the campaign")
    args = ap.parse_args()

    problem = symdock.load_problem(PROBLEM)
    plan = symdock.plan(problem, robust=args.robust, jobs=args.jobs)
    cert = plan.json["robust"]
    print(f"robust plan (P = {args.robust:g}): {plan.status}, T = {cert['duration']:.4f} s against the nominal "
          f"{cert['nominal_duration']:.4f} s (+{cert['cost_percent']:.2f} %), docked {cert['docked_runs']} of "
          f"{cert['runs']} certificate runs, Wilson lower end {cert['wilson_low']:.5f}")
    label = f"robust plan, P = {args.robust:g} certified"
    if plan.status != "planned":
        plan = symdock.plan(problem)
        label = f"nominal plan (P = {args.robust:g} not certified)"
        print(f"not certified: flying the nominal plan, T = {plan.duration:.4f} s")

    with tempfile.TemporaryDirectory() as tmp:
        plan.save(os.path.join(tmp, "plan"))
        mc = symdock.montecarlo(None, args.runs, seed=args.seed, jobs=args.jobs, plan=os.path.join(tmp, "plan"))
    methods, runs = mc["methods"], mc["runs"]
    for key, name in METHODS:
        m = methods[key]
        lo, hi = m["docked_rate_wilson95"]
        print(f"{name}: docked {m['docked']} of {mc['runs']['run'].size} ({100 * m['docked_rate']:.2f} %, Wilson 95 % "
              f"[{100 * lo:.2f}, {100 * hi:.2f}] %)")

    v_min, v_max = problem.target.capture_speed
    captured = runs["tracker_captured"] == 1
    v_n = runs["tracker_v_n"][captured]
    inside = np.count_nonzero((v_n >= v_min) & (v_n <= v_max))
    print(f"contact speed of the {v_n.size} captured runs: {1e3 * v_n.min():.3f}..{1e3 * v_n.max():.3f} mm/s, "
          f"{inside} inside the window [{1e3 * v_min:g}, {1e3 * v_max:g}] mm/s")

    fig, (ax_rate, ax_speed) = plt.subplots(1, 2, figsize=(11, 4.2), gridspec_kw={"width_ratios": [1, 1.4]})
    rates = [100 * methods[k]["docked_rate"] for k, _ in METHODS]
    low = [100 * (methods[k]["docked_rate"] - methods[k]["docked_rate_wilson95"][0]) for k, _ in METHODS]
    high = [100 * (methods[k]["docked_rate_wilson95"][1] - methods[k]["docked_rate"]) for k, _ in METHODS]
    x = np.arange(len(METHODS))
    ax_rate.bar(x, rates, yerr=[low, high], capsize=6, color=["#1f5fa8", "#c0392b", "#e67e22"])
    ax_rate.axhline(100 * args.robust, color="#333333", ls="--", lw=1, label=f"P = {args.robust:g}")
    ax_rate.set_xticks(x, [name for _, name in METHODS], rotation=12, ha="right", fontsize=8)
    ax_rate.set_ylabel("docked [%] (Wilson 95 % interval)")
    ax_rate.set_ylim(0, 105)
    ax_rate.set_title(f"{mc['runs']['run'].size} dispersed runs, seed {args.seed}", fontsize=10)
    ax_rate.legend(loc="lower left", fontsize=8)

    # The runs' range, and the window's edges that fall near it (shaded outside the window).
    lo, hi = 1e3 * v_n.min(), 1e3 * v_n.max()
    pad = 0.15 * max(hi - lo, 0.1)
    left, right = lo - pad, hi + pad
    ax_speed.hist(1e3 * v_n, bins=40, color="#1f5fa8", alpha=0.8)
    for v in (1e3 * v_min, 1e3 * v_max):
        if left - pad <= v <= right + pad:
            left, right = min(left, v - pad), max(right, v + pad)
            ax_speed.axvline(v, color="#c0392b", ls="--", lw=1.2)
    ax_speed.axvspan(left, 1e3 * v_min, color="#c0392b", alpha=0.08)
    ax_speed.axvspan(1e3 * v_max, right, color="#c0392b", alpha=0.08)
    ax_speed.set_xlim(left, right)
    ax_speed.set_xlabel(f"contact normal speed v_n [mm/s] (window [{1e3 * v_min:g}, {1e3 * v_max:g}]; shaded: outside)")
    ax_speed.set_ylabel("captured runs")
    ax_speed.set_title(f"the tracker's contact speeds: {inside} of {v_n.size} inside the window", fontsize=10)
    fig.suptitle(f"{problem.name}: {label}, T = {plan.duration:.4f} s")
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()

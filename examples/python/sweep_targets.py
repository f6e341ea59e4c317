#!/usr/bin/env python3
"""Sweeps the Table 1 docking target along an ellipse inside the workspace, plans each point and
plots the planned docking times against the resolved-rate controller's (paper Eq. 43) into a PNG:
the paper's law, which steps its joint rates past max_accel (said per target), and its limited
variant, which honours max_rate and max_accel as the plan does (docs/physics.md §8 "Limits").

    PYTHONPATH=build/python /usr/bin/python3 examples/python/sweep_targets.py [OUT.png] [--points K]
"""
import argparse
import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import symdock  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
PROBLEM = os.path.join(HERE, "..", "..", "problems", "matunaga_four_link.yaml")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", nargs="?", default="sweep_targets.png")
    ap.add_argument("--points", type=int, default=9)
    ap.add_argument("--docking-measure", type=float, default=0.3,
                    help="D of the swept ellipse (0: the inner ellipse itself, 1: its centre)")
    args = ap.parse_args()

    problem = symdock.load_problem(PROBLEM)
    w = symdock.workspace(problem)
    a, b, l_star = w["ellipse"]["a"], w["ellipse"]["b"], w["model"]["l_star"]
    scale = math.sqrt(1.0 - args.docking_measure)  # the level set D = docking_measure of the ellipse
    angles, planned, resolved, limited = [], [], [], []
    for k in range(args.points):
        angle = -60.0 + 120.0 * k / max(1, args.points - 1)  # end A's side of the structure (X > 0)
        target = (l_star + scale * a * math.cos(math.radians(angle)), scale * b * math.sin(math.radians(angle)))
        r = symdock.plan(problem, objective="time", seed=1, target=target)
        rr, rl = r.json["resolved_rate"], r.json["resolved_rate_limited"]
        flown = (f"{rr['status']} at {rr['time']:.1f} s"
                 + ("" if rr["within_accel_limit"] else f" (rate steps {rr['peak_rate_change']:.2f} rad/s^2, past max_accel)")
                 if rr else "not flown")
        flown_limited = f"{rl['status']} at {rl['time']:.1f} s" if rl else "not flown"
        planned_t = f"T = {r.duration:.3f} s" if r.duration is not None else "no plan"
        print(f"target ({target[0]:+.3f}, {target[1]:+.3f}) m: {r.status}, {planned_t}; resolved-rate control {flown}; "
              f"within the limits {flown_limited}")
        angles.append(angle)
        planned.append(r.duration if r.status == "planned" else math.nan)
        resolved.append(rr["time"] if rr and rr["status"] == "captured" else math.nan)
        limited.append(rl["time"] if rl and rl["status"] == "captured" else math.nan)

    fig, ax = plt.subplots(figsize=(7, 4.2))
    ax.plot(angles, planned, "o-", label="planned (time-minimal, validated on the true dynamics)")
    ax.plot(angles, resolved, "s--", label="resolved-rate control (Eq. 43; steps its rates past max_accel)")
    ax.plot(angles, limited, "^:", label="resolved-rate control within max_rate and max_accel")
    ax.set_xlabel(f"target angle on the D = {args.docking_measure:g} ellipse [deg]")
    ax.set_ylabel("docking time [s]")
    ax.set_title(f"{problem.name}: docking time along the ellipse")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()

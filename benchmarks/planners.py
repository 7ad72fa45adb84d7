"""Planner timings for the nonprehensile module: 3R best-first planner + time scaling, one-joint optimiser.

Usage: python benchmarks/planners.py [--json] [--out benchmarks/results/planners.json]
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np

from jaxsim.nonprehensile.planner3r import Robot3R, forward, plan, time_scale_plan
from jaxsim.nonprehensile.trajopt import ThrowTask, optimise, reference_goal


def box(cx, cy, w, h):
    return np.array([[cx - w / 2, cy - h / 2], [cx + w / 2, cy - h / 2], [cx + w / 2, cy + h / 2],
                     [cx - w / 2, cy + h / 2]])


def task_3r():
    rb = Robot3R()
    qi = np.asarray(forward(rb, np.array([-0.7, 1.3, 0.4])), float)
    qg = np.asarray(forward(rb, np.array([0.7, 1.0, -0.6])), float)
    return rb, qi, qg, [box(-0.26, 0.58, 0.08, 0.08), box(-0.20, 0.12, 0.06, 0.08)]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--out", help="also write the JSON object (with the machine's record) to this file")
    args = ap.parse_args()
    from runner import machine_info

    machine = machine_info(("jax", "jaxlib", "numpy", "scipy"))
    rb, qi, qg, obs = task_3r()
    t0 = time.perf_counter()
    res1 = plan(rb, qi, qg, obs, batch=1)  # one node per expansion step (the plain best-first loop)
    t_plan1 = time.perf_counter() - t0
    t0 = time.perf_counter()
    res = plan(rb, qi, qg, obs)  # default: batched expansion + collision checks
    t_plan = time.perf_counter() - t0
    t0 = time.perf_counter()
    scaled = time_scale_plan(rb, res)
    t_scale = time.perf_counter() - t0
    out = {"3r_planner_unbatched": {"success": res1.success, "expanded": res1.expanded,
                                    "segments": len(res1.segments), "plan_time_s": t_plan1,
                                    "ms_per_expansion": 1e3 * t_plan1 / max(res1.expanded, 1)},
           "3r_planner": {"success": res.success, "expanded": res.expanded, "segments": len(res.segments),
                          "plan_time_s": t_plan, "ms_per_expansion": 1e3 * t_plan / max(res.expanded, 1),
                          "time_scaling_wall_s_incl_compile": t_scale,
                          "trajectory_duration_s": float(sum(d["T"] for d in scaled)),
                          "time_scaling_max_torque_ratio": max(d["max_torque_ratio"] for d in scaled)}}
    task = ThrowTask()
    goal = reference_goal(task, np.array([3.0, 4, 5, 6, 7, 8]))
    for exact in (True, False):
        r = optimise(task, goal, np.full(task.n_knots, 6.0), exact=exact)
        r.pop("x")
        r.pop("history")
        out[f"one_joint_{r['method']}"] = r
    out["machine"] = machine
    out["command"] = " ".join(["python benchmarks/planners.py", *sys.argv[1:]])
    if args.out:
        from symsup.io.atomic import write_text_atomic
        write_text_atomic(args.out, json.dumps(out, indent=2) + "\n")
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        for k, v in out.items():
            if k in ("machine", "command"):
                continue
            print(k, ", ".join(f"{a}={b:.4g}" if isinstance(b, float) else f"{a}={b}" for a, b in v.items()))


if __name__ == "__main__":
    main()

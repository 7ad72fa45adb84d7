"""The largest models: one symbolic synthesis each, with its exact count and the seconds of every phase.

    .venv/bin/python benchmarks/scale.py [--cap S] [--only NAME ...]

Each case runs in its own process (``--cap`` seconds, default 300, as the engine's ``time_limit``; the process
is killed at twice that). The count is exact: it is recorded as a decimal string with its number of digits.
Seconds: from the ``Problem`` to the controlled-state count (synthesis), then the guards (derived on first
use) separately. Writes ``benchmarks/results/scale.{json,md}``.
"""
from __future__ import annotations

import argparse
import json
import pathlib
import sys
import time

HERE = pathlib.Path(__file__).resolve().parent
RESULTS = HERE / "results"

CASES = {  # name: (module, function, args)
    "factory_network(10, 25)": ("symsup.examples.large", "factory_network", (10, 25)),
    "factory_network(20, 63)": ("symsup.examples.large", "factory_network", (20, 63)),
    "factory_network(40, 63)": ("symsup.examples.large", "factory_network", (40, 63)),
    "small_factory_chain(64, 3)": ("symsup.examples.textbook", "small_factory_chain", (64, 3)),
}


def child(name: str, cap: float) -> dict:
    import importlib

    import symsup
    module, func, args = CASES[name]
    problem = getattr(importlib.import_module(module), func)(*args)
    t0 = time.perf_counter()
    sup = symsup.synthesize(problem, method="symbolic", time_limit=cap)
    n = sup.controlled_states
    seconds = time.perf_counter() - t0
    row = {"case": name, "events": len(problem.efa.events), "components": len(problem.efa.variables),
           "controlled_states": str(n), "digits": len(str(n)), "seconds": round(seconds, 3),
           "guard_seconds": None, "phase_seconds": {k: round(v, 3) for k, v in sup.stats["phase_seconds"].items()},
           "peak_nodes": sup.stats["peak_nodes"], "kernel": sup.stats["kernel"], "status": "ok"}
    print(json.dumps(row), flush=True)  # the synthesis result survives if the guards outlast the process limit
    t1 = time.perf_counter()
    row["guards"] = len(sup.guards)
    row["guard_seconds"] = round(time.perf_counter() - t1, 3)
    return row


def markdown(data: dict) -> str:
    from runner import machine_line
    from synthesis import _count  # benchmarks/synthesis.py: one number format for all tables
    lines = [f"Largest models (`{data['command']}`): {machine_line(data['machine'])}. *seconds*: problem to "
             "exact controlled-state count; *guards s*: deriving every guard afterwards.", "",
             "| case | events | components | controlled states | seconds | guards s | peak nodes | phases |",
             "|---|---:|---:|---|---:|---:|---:|---|"]
    for r in data["rows"]:
        if r["status"] != "ok":
            lines.append(f"| {r['case']} | | | {r['status']}: {r.get('error', '')} | | | | |")
            continue
        shown = _count(int(r["controlled_states"]))
        phases = ", ".join(f"{k} {v:g}" for k, v in r["phase_seconds"].items() if k != "guards")
        guards = f"{r['guard_seconds']:.1f}" if r.get("guard_seconds") is not None else r.get("guard_status", "–")
        lines.append(f"| {r['case']} | {r['events']:,} | {r['components']:,} | {shown} | {r['seconds']:.1f} | "
                     f"{guards} | {r['peak_nodes']:,} | {phases} |")
    return "\n".join(lines) + "\n"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cap", type=float, default=300.0)
    ap.add_argument("--only", nargs="*")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    ap.add_argument("--render", action="store_true", help="only rewrite scale.md from scale.json")
    args = ap.parse_args()
    if args.render:
        sys.path.insert(0, str(HERE))
        (RESULTS / "scale.md").write_text(markdown(json.loads((RESULTS / "scale.json").read_text())))
        return 0
    if args.child:
        print(json.dumps(child(args.child, args.cap)))
        return 0
    sys.path.insert(0, str(HERE))
    from runner import machine_info, measure
    data = {"machine": machine_info(), "command": "python benchmarks/scale.py " + " ".join(sys.argv[1:]),
            "rows": []}
    limit = 2 * args.cap + 60
    for name in CASES:
        if args.only and not any(s in name for s in args.only):
            continue
        # the child reports the synthesis, then the guards: a cap in between keeps the synthesis row
        row = {"case": name, **measure([__file__, "--child", name, "--cap", str(args.cap)], limit)}
        if row["status"] == "ok" and row.get("guard_seconds") is None:
            row["guard_status"] = f"not finished: killed after {limit:g} s"
        data["rows"].append(row)
        print(json.dumps(row), flush=True)
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "scale.json").write_text(json.dumps(data, indent=1) + "\n")
    (RESULTS / "scale.md").write_text(markdown(data))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""One model under every static variable order: seconds, cluster firings, peak nodes (saturation strategy).

    .venv/bin/python benchmarks/orders.py [--tower FLOORS ANIMALS] [--cap S]

Each order runs in its own process. The default case is the cat-and-mouse tower that the symbolic engine finds
hard (the README's "where it still loses"). Writes ``benchmarks/results/orders.{json,md}``.
"""
from __future__ import annotations

import argparse
import json
import pathlib
import sys
import time

HERE = pathlib.Path(__file__).resolve().parent
RESULTS = HERE / "results"


def child(floors: int, animals: int, order: str, cap: float) -> dict:
    import symsup
    from symsup.examples.towers import cat_mouse_tower
    problem = cat_mouse_tower(floors, animals)
    t = time.perf_counter()
    sup = symsup.synthesize(problem, order=order, time_limit=cap)
    n = sup.controlled_states
    return {"order": order, "controlled_states": n, "seconds": round(time.perf_counter() - t, 3),
            "firings": sup.stats["images"], "peak_nodes": sup.stats["peak_nodes"],
            "phase_seconds": {k: round(v, 3) for k, v in sup.stats["phase_seconds"].items()}, "status": "ok"}


def markdown(data: dict) -> str:
    from runner import machine_line
    lines = [f"{data['case']} under every static order (`{data['command']}`; {machine_line(data['machine'])}). "
             "Firings: cluster firings of all fixpoints.", "",
             "| order | controlled states | seconds | firings | peak nodes |", "|---|---:|---:|---:|---:|"]
    for r in data["rows"]:
        if r["status"] == "ok":
            lines.append(f"| {r['order']} | {r['controlled_states']:,} | {r['seconds']:.2f} | {r['firings']:,} | "
                         f"{r['peak_nodes']:,} |")
        else:
            lines.append(f"| {r['order']} | {r['status']}: {r.get('error', '')} | | | |")
    return "\n".join(lines) + "\n"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tower", type=int, nargs=2, default=(3, 2), metavar=("FLOORS", "ANIMALS"))
    ap.add_argument("--cap", type=float, default=120.0)
    ap.add_argument("--child", help=argparse.SUPPRESS)
    ap.add_argument("--render", action="store_true", help="only rewrite orders.md from orders.json")
    args = ap.parse_args()
    if args.render:
        sys.path.insert(0, str(HERE))
        (RESULTS / "orders.md").write_text(markdown(json.loads((RESULTS / "orders.json").read_text())))
        return 0
    if args.child:
        print(json.dumps(child(*args.tower, args.child, args.cap)))
        return 0
    from symsup.symbolic.ordering import ORDERS
    sys.path.insert(0, str(HERE))
    from runner import machine_info, measure
    rows = []
    for order in ORDERS:
        row = {"order": order, **measure([__file__, "--child", order, "--tower", *map(str, args.tower),
                                          "--cap", str(args.cap)], 2 * args.cap + 60)}
        rows.append(row)
        print(json.dumps(row), flush=True)
    data = {"machine": machine_info(), "command": "python benchmarks/orders.py " + " ".join(sys.argv[1:]),
            "case": f"cat_mouse_tower({args.tower[0]}, {args.tower[1]})", "rows": rows}
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "orders.json").write_text(json.dumps(data, indent=1) + "\n")
    (RESULTS / "orders.md").write_text(markdown(data))
    return 0


if __name__ == "__main__":
    sys.exit(main())

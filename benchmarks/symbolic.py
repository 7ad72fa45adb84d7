"""Benchmark: the symbolic engine against libFAUDES (``faudes.SupCon`` after composing plant and specification,
the specification lifted with ``InvProject``) and the explicit engine, on scalable families.

Sizes: small-factory (N machines, buffers of capacity K = 3 unless a second number is given), transfer-line (N stages), dining-philosophers (N),
cat-mouse-tower (F floors, A cats and A mice), manipulation (N agents), factory-network (L lines of N machines).
Every (tool, family, size) runs in its own subprocess under a wall-clock cap; a tool that hits the cap (or
fails) is not run on the larger sizes of that family.  Prints a table (``--json`` for JSON) and writes
``benchmarks/results/symbolic.json`` and ``.md``.

    python benchmarks/symbolic.py [--cap 60] [--families a,b] [--tools symbolic,explicit,libfaudes] [--json]
"""
from __future__ import annotations

import argparse
import json
import pathlib
import sys
import time
from typing import Any, Callable

from symsup.model.problem import Problem

RESULTS = pathlib.Path(__file__).parent / "results"
TOOLS = ("symbolic", "explicit", "libfaudes")


def _families() -> dict[str, tuple[Callable[..., Problem], list[tuple]]]:
    from symsup.examples.large import factory_network
    from symsup.examples.manipulation import manipulation_problem
    from symsup.examples.textbook import dining_philosophers, small_factory_chain, transfer_line_chain
    from symsup.examples.towers import cat_mouse_tower
    return {
        # finer sizes around where libFAUDES crosses the cap (the ratio is taken at its largest finished size)
        "small-factory": (lambda n, k=3: small_factory_chain(n, k),
                          [(2,), (3,), (4,), (5,), (5, 4), (6, 2), (6,), (6, 4), (8,), (12,), (16,), (20,)]),
        "transfer-line": (transfer_line_chain, [(1,), (2,), (3,), (4,), (6,), (8,), (12,), (16,)]),
        "dining-philosophers": (dining_philosophers, [(4,), (6,), (8,), (9,), (10,), (12,), (16,), (24,), (32,)]),
        "cat-mouse-tower": (cat_mouse_tower, [(1, 1), (2, 1), (3, 1), (4, 1), (1, 2), (8, 1), (2, 2)]),
        "manipulation": (manipulation_problem, [(3,), (4,), (5,), (6,), (8,), (12,), (16,), (25,)]),
        "factory-network": (factory_network, [(1, 4), (1, 6), (1, 10), (2, 10), (4, 10), (10, 25)]),
    }


def _run_tool(tool: str, problem: Problem) -> dict[str, Any]:
    """Synthesize once with ``tool``; the measured seconds exclude building the Problem."""
    from symsup.explicit import synthesize as explicit_synthesize
    from symsup.io.faudes_bridge import supcon
    from symsup.symbolic import synthesize
    import faudes  # noqa: F401 - imported before the clock starts, like the engines
    t = time.perf_counter()
    if tool == "symbolic":
        sup = synthesize(problem)
        out = {"states": sup.controlled_states, "transitions": sup.controlled_transitions,
               "peak_nodes": sup.stats["peak_nodes"], "images": sup.stats["images"],
               "product_states": sup.stats.get("product_states")}
    elif tool == "explicit":
        sup = explicit_synthesize(problem)
        out = {"states": sup.controlled_states, "transitions": sup.controlled_transitions}
    else:
        g = supcon(problem.plants, problem.specs)
        out = {"states": int(g.Size()), "transitions": int(g.TransRelSize())}
    out["seconds"] = time.perf_counter() - t
    out["events"], out["components"] = len(problem.events), len(problem.components)
    return out


def _worker(tool: str, family: str, index: int) -> None:
    make, sizes = _families()[family]
    print(json.dumps(_run_tool(tool, make(*sizes[index]))))


def _measure(tool: str, family: str, index: int, cap: float) -> dict[str, Any]:
    from runner import measure  # benchmarks/runner.py: child process, wall-clock cap, result parsing
    m = measure([__file__, "--worker", tool, family, str(index)], cap)
    if m["status"] == "ok":
        return m
    if m["status"] == "timeout":
        return {"status": "timeout", "seconds": cap}
    return {"status": f"error: {m.get('error', '?')[:120]}", "seconds": m["wall_seconds"]}


def _fmt_count(x: Any) -> str:
    if x is None:
        return "–"
    return f"{x:.2e}" if x >= 1e6 else str(x)


def _table(rows: list[dict[str, Any]]) -> str:
    head = ("| family | size | events | comps | G‖E reachable | supC states | symbolic s | peak nodes | "
            "explicit s | libFAUDES s | libFAUDES / symbolic |")
    out = [head, "|" + "---|" * (head.count("|") - 1)]
    for r in rows:
        s, e, f = r["symbolic"], r["explicit"], r["libfaudes"]

        def sec(m: dict) -> str:
            return f"{m['seconds']:.2f}" if m.get("status") == "ok" else \
                (f">{m['seconds']:.0f}" if m.get("status") == "timeout" else m.get("status", "–")[:20])
        ref = next((m for m in (s, e, f) if m.get("status") == "ok"), {})
        ratio = f"{f['seconds'] / s['seconds']:.1f}×" if s.get("status") == "ok" and f.get("status") == "ok" else "–"
        out.append(f"| {r['family']} | {','.join(map(str, r['size']))} | {ref.get('events', '–')} | "
                   f"{ref.get('components', '–')} | {_fmt_count(s.get('product_states'))} | "
                   f"{_fmt_count(ref.get('states'))} | {sec(s)} | {s.get('peak_nodes', '–')} | {sec(e)} | {sec(f)} | "
                   f"{ratio} |")
    return "\n".join(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cap", type=float, default=60.0, help="seconds per tool and size (default 60)")
    ap.add_argument("--families", default=None, help="comma-separated subset of the families")
    ap.add_argument("--tools", default=",".join(TOOLS))
    ap.add_argument("--json", action="store_true", help="print the results as JSON")
    ap.add_argument("--worker", nargs=3, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        _worker(args.worker[0], args.worker[1], int(args.worker[2]))
        return
    fams = _families()
    chosen = args.families.split(",") if args.families else list(fams)
    tools = args.tools.split(",")
    rows = []
    for family in chosen:
        stopped: set[str] = set()
        for index, size in enumerate(fams[family][1]):
            row: dict[str, Any] = {"family": family, "size": list(size)}
            for tool in TOOLS:
                if tool not in tools or tool in stopped:
                    row[tool] = {"status": "skipped"}
                    continue
                row[tool] = m = _measure(tool, family, index, args.cap)
                if m["status"] != "ok":
                    stopped.add(tool)
            states = {row[t]["states"] for t in TOOLS if row[t].get("status") == "ok"}
            row["agree"] = len(states) <= 1
            rows.append(row)
            print(f"{family} {size}: " + ", ".join(f"{t} {row[t].get('status')} {row[t].get('seconds', 0):.2f}s"
                                                   for t in TOOLS), file=sys.stderr, flush=True)
            if all(t in stopped or t not in tools for t in TOOLS):
                break
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "symbolic.json").write_text(json.dumps({"cap_seconds": args.cap, "rows": rows}, indent=1))
    table = _table(rows)
    (RESULTS / "symbolic.md").write_text(
        f"Command: `python benchmarks/symbolic.py --cap {args.cap:g}`; cap {args.cap:g} s per tool and size; "
        f"'>cap' = cut off.\n\n{table}\n")
    print(json.dumps(rows, indent=1) if args.json else table)


if __name__ == "__main__":
    main()

"""ESCET benchmark models through the CIF front end: controlled states, seconds, peak BDD nodes, and the
explicit engine's count where the controlled system is small.

    .venv/bin/python benchmarks/cif_models.py [--time-limit S] [--explicit-limit N] [--order O] [--reorder]
                                              [--fixpoint-order F] [--name STEM]
                                              [--total-limit S] [--only SUBSTRING ...]

Every ``.cif`` file under ../shared/models/cif/benchmarks is run in its own process (files that are only
parts of a model are listed with the error they give on their own). ``--time-limit`` bounds each engine's
synthesis (the process is killed at twice the limit plus 60 s, which also bounds loading and encoding).
Writes benchmarks/results/cif_models.{json,md}; ``--render`` rewrites the table from the JSON.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path

from symsup.symbolic.fixpoints import DEFAULT_FIXPOINT_ORDER, FIXPOINT_ORDERS
from symsup.symbolic.ordering import DEFAULT_ORDER, ORDERS

ROOT = Path(__file__).resolve().parents[1]
MODELS = ROOT.parent / "shared" / "models" / "cif" / "benchmarks"
RESULTS = ROOT / "benchmarks" / "results"


def run(path: Path, time_limit: float, explicit_limit: int, order: str, reorder: bool,
        fixpoint_order: str = DEFAULT_FIXPOINT_ORDER) -> dict:
    """One model, in this process: a result row."""
    from symsup import synthesize
    from symsup.cif import load
    from symsup.errors import BudgetExceeded, InputError

    row: dict = {"model": str(path.relative_to(MODELS))}
    t = time.perf_counter()
    try:
        model = load(path)
        sup = synthesize(model, method="symbolic", time_limit=time_limit, order=order, reorder=reorder,
                         fixpoint_order=fixpoint_order)
    except InputError as exc:
        row["status"] = f"rejected: {exc.message}"
        return row
    except BudgetExceeded as exc:
        row.update(status=f"limit: {exc}", seconds=round(time.perf_counter() - t, 2))
        return row
    row.update(status="ok", controlled_states=sup.controlled_states, seconds=round(time.perf_counter() - t, 2),
               peak_nodes=sup.stats["peak_nodes"], bdd_vars=sup.stats["bdd_vars"], reachable=sup.stats["reachable"])
    if sup.controlled_states <= explicit_limit and sup.stats["reachable"]:
        try:
            row["explicit_states"] = synthesize(model, method="explicit", time_limit=time_limit,
                                                max_states=4 * explicit_limit).controlled_states
        except BudgetExceeded:
            row["explicit_states"] = None
    return row


def run_isolated(path: Path, args: argparse.Namespace) -> dict:
    """:func:`run` in a child process, killed past twice the time limit plus 60 s."""
    cmd = [sys.executable, __file__, "--one", str(path), "--time-limit", str(args.time_limit),
           "--explicit-limit", str(args.explicit_limit), "--order", args.order,
           "--fixpoint-order", args.fixpoint_order] + ["--reorder"] * args.reorder
    t = time.perf_counter()
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=2 * args.time_limit + 60,
                           env={**os.environ, "PYTHONPATH": str(ROOT)})
    except subprocess.TimeoutExpired:
        return {"model": str(path.relative_to(MODELS)), "status": "killed: process time-out",
                "seconds": round(time.perf_counter() - t, 2)}
    lines = p.stdout.strip().splitlines()
    if p.returncode != 0 or not lines:
        return {"model": str(path.relative_to(MODELS)),
                "status": f"crashed (exit {p.returncode}): {p.stderr.strip().splitlines()[-1:]}"}
    return json.loads(lines[-1])


def imports() -> dict[Path, list[Path]]:
    """The files each benchmark file imports."""
    out: dict[Path, list[Path]] = {}
    for p in sorted(MODELS.rglob("*.cif")):
        names = re.findall(r'^\s*import\s+"([^"]+)"', p.read_text(), flags=re.M)
        out[p] = [(p.parent / n).resolve() for n in names]
    return out


def closure(path: Path, graph: dict[Path, list[Path]]) -> frozenset[Path]:
    """``path`` and every file it imports, transitively."""
    seen, todo = {path.resolve()}, [path.resolve()]
    while todo:
        for q in graph.get(todo.pop(), []):
            if q not in seen:
                seen.add(q)
                todo.append(q)
    return frozenset(seen)


def importers() -> dict[str, list[str]]:
    """For each benchmark file that another one imports, the files importing it (relative paths)."""
    out: dict[str, list[str]] = {}
    for p, targets in imports().items():
        for target in targets:
            if target.is_relative_to(MODELS.resolve()):
                out.setdefault(str(target.relative_to(MODELS.resolve())), []).append(p.name)
    return out


def write_results(rows: list[dict], settings: dict, name: str = "cif_models") -> None:
    parts = importers()
    for r in rows:
        if r["model"] in parts:
            r["imported_by"] = parts[r["model"]]
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / f"{name}.json").write_text(json.dumps({"settings": settings, "models": rows}, indent=1) + "\n")
    (RESULTS / f"{name}.md").write_text(markdown(rows, settings))


def markdown(rows: list[dict], settings: dict) -> str:
    from runner import machine_line
    m = settings["machine"]
    where = m if isinstance(m, str) else machine_line(m)
    fixpoints = settings.get("fixpoint_order", DEFAULT_FIXPOINT_ORDER)
    counted = ("reachable controlled states" if fixpoints.endswith("reach") else
               "every state of the supC fixpoint, reachable or not (no forward reachability, as ESCET's default)")
    lines = [f"ESCET benchmark models (`{settings['command']}`): symbolic engine, static variable order "
             f"`{settings['order']}`{' with dynamic reordering' if settings['reorder'] else ''}, fixpoint order "
             f"`{fixpoints}` (controlled states: {counted}), time limit "
             f"{settings['time_limit']:g} s per model and engine, on {where}. Seconds include "
             "loading; explicit: the explicit engine's count where the controlled system has at most "
             f"{settings['explicit_limit']} states; files that other files import are marked (imported by ...): "
             "parts of a model, not all of them standalone. Files that load the same model as an earlier one "
             "(an import cycle) are not run again.", "",
             "| model | controlled states | seconds | peak nodes | explicit | status |",
             "|---|---:|---:|---:|---:|---|"]
    for r in rows:
        explicit = r.get("explicit_states")
        status = r["status"].replace("|", "\\|") + _imported(r)
        lines.append(f"| {r['model']} | {r.get('controlled_states', '')} | {r.get('seconds', '')} | "
                     f"{r.get('peak_nodes', '')} | {'' if explicit is None else explicit} | {status} |")
    return "\n".join(lines) + "\n"


def _imported(row: dict) -> str:
    return f" (imported by {', '.join(row['imported_by'])})" if row.get("imported_by") else ""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--time-limit", type=float, default=60.0)
    ap.add_argument("--explicit-limit", type=int, default=200_000)
    ap.add_argument("--total-limit", type=float, default=900.0, help="seconds for the whole run")
    ap.add_argument("--order", choices=ORDERS, default=DEFAULT_ORDER)
    ap.add_argument("--reorder", action="store_true")
    ap.add_argument("--fixpoint-order", choices=FIXPOINT_ORDERS, default=DEFAULT_FIXPOINT_ORDER)
    ap.add_argument("--name", default="cif_models", help="results file stem under benchmarks/results")
    ap.add_argument("--only", nargs="*", default=None, help="run only the models whose path contains one of these")
    ap.add_argument("--one", type=Path, help=argparse.SUPPRESS)
    ap.add_argument("--render", action="store_true", help="only rewrite the results from cif_models.json")
    args = ap.parse_args()
    if args.render:
        data = json.loads((RESULTS / f"{args.name}.json").read_text())
        write_results(data["models"], data["settings"], args.name)
        return
    if args.one is not None:
        print(json.dumps(run(args.one, args.time_limit, args.explicit_limit, args.order, args.reorder,
                             args.fixpoint_order)))
        return
    paths = [p for p in sorted(MODELS.rglob("*.cif"))
             if args.only is None or any(s in str(p.relative_to(MODELS)) for s in args.only)]
    graph = {p.resolve(): q for p, q in imports().items()}
    first: dict[frozenset[Path], Path] = {}
    rows = []
    from runner import machine_info
    machine = machine_info()
    t = time.perf_counter()
    for path in paths:
        same = first.setdefault(closure(path, graph), path)
        if same != path:  # files in one import cycle load the same model
            rows.append({"model": str(path.relative_to(MODELS)),
                         "status": f"same model as {same.relative_to(MODELS)} (import cycle)"})
        elif time.perf_counter() - t > args.total_limit:
            rows.append({"model": str(path.relative_to(MODELS)),
                         "status": f"not run: total limit of {args.total_limit:g} s reached"})
        else:
            rows.append(run_isolated(path, args))
        print(json.dumps(rows[-1]), flush=True)
    settings = {"command": "python " + " ".join([Path(sys.argv[0]).as_posix()] + sys.argv[1:]),
                "time_limit": args.time_limit, "total_limit": args.total_limit,
                "explicit_limit": args.explicit_limit, "order": args.order, "fixpoint_order": args.fixpoint_order,
                "reorder": args.reorder, "total_seconds": round(time.perf_counter() - t, 1), "machine": machine}
    if args.only is None:
        write_results(rows, settings, args.name)
    else:
        print(markdown(rows, settings))


if __name__ == "__main__":
    main()

"""ESCET benchmark models through the CIF front end: controlled states, seconds, peak BDD nodes, and the
explicit engine's count where the controlled system is small.

    .venv/bin/python benchmarks/cif_models.py [--time-limit S] [--explicit-limit N] [--json]

Writes benchmarks/results/cif_models.{json,md}. Models live in ../shared/models/cif/benchmarks.
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from symsup.cif import load, synthesize
from symsup.errors import BudgetExceeded, InputError

ROOT = Path(__file__).resolve().parents[1]
MODELS = ROOT.parent / "shared" / "models" / "cif" / "benchmarks"
RESULTS = ROOT / "benchmarks" / "results"


def run(path: Path, time_limit: float, explicit_limit: int) -> dict:
    row: dict = {"model": str(path.relative_to(MODELS))}
    t = time.perf_counter()
    try:
        model = load(path)
        sup = synthesize(model, method="symbolic", time_limit=time_limit)
    except InputError as exc:
        row["status"] = f"rejected: {exc.message}"
        return row
    except BudgetExceeded as exc:
        row["status"] = f"budget: {exc}"
        row["seconds"] = round(time.perf_counter() - t, 2)
        return row
    row.update(status="ok", controlled_states=sup.controlled_states, seconds=round(time.perf_counter() - t, 2),
               peak_nodes=sup.stats["peak_nodes"])
    if sup.controlled_states <= explicit_limit:
        try:
            row["explicit_states"] = synthesize(model, method="explicit", time_limit=time_limit,
                                                max_nodes=4 * explicit_limit).controlled_states
        except BudgetExceeded:
            row["explicit_states"] = None
    return row


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--time-limit", type=float, default=60.0)
    ap.add_argument("--explicit-limit", type=int, default=200_000)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    rows = []
    for path in sorted(MODELS.rglob("*.cif")):
        row = run(path, args.time_limit, args.explicit_limit)
        rows.append(row)
        print(json.dumps(row), flush=True)
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "cif_models.json").write_text(json.dumps(rows, indent=1) + "\n")
    lines = ["| model | controlled states | seconds | peak nodes | explicit | status |", "|---|---:|---:|---:|---:|---|"]
    for r in rows:
        lines.append(f"| {r['model']} | {r.get('controlled_states', '')} | {r.get('seconds', '')} | "
                     f"{r.get('peak_nodes', '')} | {r.get('explicit_states', '') if r.get('explicit_states') is not None else ''} | "
                     f"{r['status']} |")
    (RESULTS / "cif_models.md").write_text("\n".join(lines) + "\n")
    if args.json:
        print(json.dumps(rows))


if __name__ == "__main__":
    main()

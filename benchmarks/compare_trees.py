"""Same-run comparison of the engines of two source trees: this checkout against a baseline checkout.

Each measurement runs in its own child process (``python benchmarks/compare_trees.py --child TREE CASE``) with
``PYTHONPATH=TREE``, so each tree imports its own ``symsup``; the trees take turns (A B A B ...) so that drift in
the machine's speed hits both alike, and the median of ``--repeat`` runs is kept.  Counts must agree (the
script exits non-zero otherwise).  The child calls whichever API its tree has: ``symsup.synthesize`` (one entry
point) or the engines' own ``synthesize`` functions (before the core was unified).

    git worktree add ../baseline <ref>
    .venv/bin/python benchmarks/compare_trees.py --baseline ../baseline --json benchmarks/results/compare_trees.json \
        --markdown benchmarks/results/compare_trees.md
"""
from __future__ import annotations

import argparse
import json
import os
import pathlib
import statistics
import subprocess
import sys
import time

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent
MODELS = ROOT.parent / "shared" / "models" / "cif" / "benchmarks"

# (name, method, source): source is "problem:<family>:<args>" or "cif:<path under MODELS>"
CASES = [
    ("small-factory 8x3", "symbolic", "problem:sf:8,3"),
    ("small-factory 16x3", "symbolic", "problem:sf:16,3"),
    ("small-factory 32x3 (plant 1.9e15)", "symbolic", "problem:sf:32,3"),
    ("cat-mouse tower 3x2", "symbolic", "problem:cm:3,2"),
    ("cat-mouse tower 5x2", "symbolic", "problem:cm:5,2"),
    ("manipulation 4 agents", "symbolic", "problem:mp:4"),
    ("factory network 2x25", "symbolic", "problem:fn:2,25"),
    ("factory network 10x25 (1,000 events)", "symbolic", "problem:fn:10,25"),
    ("dining philosophers 16", "symbolic", "problem:dp:16"),
    ("small-factory 5x5", "explicit", "problem:sf:5,5"),
    ("small-factory 6x3", "explicit", "problem:sf:6,3"),
    ("manipulation 4 agents", "explicit", "problem:mp:4"),
    ("CIF cat_mouse_tower v1_n10_k1", "symbolic", "cif:cat_mouse_tower/cat_mouse_tower_v1_n10_k1.cif"),
    ("CIF cat_mouse_tower v1_n10_k2", "symbolic", "cif:cat_mouse_tower/cat_mouse_tower_v1_n10_k2.cif"),
    ("CIF production_cell", "symbolic", "cif:production_cell/production_cell.cif"),
    ("CIF cluster_tool", "symbolic", "cif:cluster_tool/cluster_tool.cif"),
    ("CIF waterway_lock", "symbolic", "cif:waterway_lock/waterway_lock.cif"),
    ("CIF sudoku", "symbolic", "cif:sudoku/sudoku.cif"),
    ("CIF wafer_scanner n1", "symbolic", "cif:wafer_scanner/wafer_scanner_n1/Resources.cif"),
    ("CIF dining_philosophers", "explicit", "cif:dining_philosophers/dining_philosophers.cif"),
    ("CIF festo station5", "explicit", "cif:festo/station5.cif"),
    ("CIF mri_event", "explicit", "cif:mri_event/mri.cif"),
    ("cat-mouse tower 4x2 (code space 1.5e19)", "explicit", "problem:cm:4,2"),
]


def _problem(family: str, args: list[int]):
    if family == "sf":
        from symsup.examples.textbook import small_factory_chain
        return small_factory_chain(*args)
    if family == "dp":
        from symsup.examples.textbook import dining_philosophers
        return dining_philosophers(*args)
    if family == "cm":
        from symsup.examples.towers import cat_mouse_tower
        return cat_mouse_tower(*args)
    if family == "mp":
        from symsup.examples.manipulation import manipulation_problem
        return manipulation_problem(*args)
    from symsup.examples.large import factory_network
    return factory_network(*args)


def child(method: str, source: str) -> None:
    """Run one case with this process's ``symsup`` and print {seconds, states, transitions}."""
    import symsup
    kind, _, rest = source.partition(":")
    t0 = time.perf_counter()
    if kind == "problem":
        family, _, args = rest.partition(":")
        model = _problem(family, [int(a) for a in args.split(",")])
    else:
        from symsup import cif
        model = cif.load(MODELS / rest)
    if hasattr(symsup, "synthesize"):
        sup = symsup.synthesize(model, method=method)
    elif kind == "cif":
        sup = cif.synthesize(model, method=method)
    elif method == "symbolic":
        from symsup.symbolic import synthesize
        sup = synthesize(model)
    else:
        from symsup.explicit import synthesize
        sup = synthesize(model)
    states, transitions = sup.controlled_states, sup.controlled_transitions
    print(json.dumps({"seconds": time.perf_counter() - t0, "states": int(states),
                      "transitions": int(transitions)}))


def run(tree: pathlib.Path, method: str, source: str, cap: float) -> dict:
    env = {**os.environ, "PYTHONPATH": str(tree)}
    t0 = time.perf_counter()
    try:
        p = subprocess.run([sys.executable, "-W", "ignore", __file__, "--child", method, source], env=env,
                           capture_output=True, text=True, timeout=cap, cwd=tree)
    except subprocess.TimeoutExpired:
        return {"status": "timeout", "wall": cap}
    if p.returncode != 0:
        return {"status": "error", "error": p.stderr.strip().splitlines()[-1:] or [""]}
    return {"status": "ok", "wall": time.perf_counter() - t0, **json.loads(p.stdout.strip().splitlines()[-1])}


def markdown(data: dict) -> str:
    """The rows as a Markdown table with the machine line above it."""
    m = data["machine"]
    lines = [f"Same-run comparison: this tree ({m.get('git')}) against {data['baseline']}, median of "
             f"{data['repeat']} runs each, alternating; {m.get('cpu')}, {m.get('cores')} cores, load average "
             f"{m.get('load_average_at_start')}, dd {m['versions'].get('dd')}, numpy {m['versions'].get('numpy')}.",
             "", "| case | engine | states | new s | old s | new / old |", "|---|---|---:|---:|---:|---:|"]
    for r in data["rows"]:
        new, old = r["new"], r["old"]
        def cell(x: dict) -> str:
            if "seconds" in x:
                return f"{x['seconds']:.2f}"
            st = x["status"]
            return f"> {st['wall']:.0f} (timeout)" if st["status"] == "timeout" else st["status"]
        states = new.get("states", old.get("states", ""))
        ratio = (f"{r['ratio']:.3f}" if "ratio" in r else
                 f"< {new['seconds'] / old['status']['wall']:.3f}" if "seconds" in new and "status" in old
                 and old["status"]["status"] == "timeout" else "")
        count = (f"{states:,}" if states < 10 ** 9 else f"{float(states):.2e}") if isinstance(states, int) else ""
        lines.append(f"| {r['case']} | {r['method']} | {count} | {cell(new)} | {cell(old)} | {ratio} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--child", nargs=2, metavar=("METHOD", "SOURCE"), help=argparse.SUPPRESS)
    ap.add_argument("--baseline", type=pathlib.Path, help="the baseline source tree (a git worktree)")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--cap", type=float, default=300.0, help="seconds per run")
    ap.add_argument("--only", nargs="*", help="substrings of case names to run")
    ap.add_argument("--json", type=pathlib.Path)
    ap.add_argument("--markdown", type=pathlib.Path, help="also write the table as Markdown")
    args = ap.parse_args(argv)
    if args.child:
        child(*args.child)
        return 0
    sys.path.insert(0, str(HERE))
    from runner import machine_info
    cases = [c for c in CASES if not args.only or any(s in f"{c[0]} {c[1]}" for s in args.only)]
    rows, failed = [], False
    base_rev = subprocess.run(["git", "-C", str(args.baseline), "rev-parse", "--short", "HEAD"],
                              capture_output=True, text=True).stdout.strip()
    for name, method, source in cases:
        runs: dict[str, list[dict]] = {"new": [], "old": []}
        for _ in range(args.repeat):
            runs["new"].append(run(ROOT, method, source, args.cap))
            runs["old"].append(run(args.baseline, method, source, args.cap))
        row: dict = {"case": name, "method": method}
        for tree, rs in runs.items():
            ok = [r for r in rs if r["status"] == "ok"]
            row[tree] = ({"seconds": statistics.median(r["seconds"] for r in ok), "states": ok[0]["states"],
                          "transitions": ok[0]["transitions"]} if len(ok) == len(rs) else {"status": rs[-1]})
        if "seconds" in row["new"] and "seconds" in row["old"]:
            row["ratio"] = row["new"]["seconds"] / row["old"]["seconds"]
            if (row["new"]["states"], row["new"]["transitions"]) != (row["old"]["states"], row["old"]["transitions"]):
                row["mismatch"] = True
                failed = True
        rows.append(row)
        print(json.dumps(row), flush=True)
    data = {"machine": machine_info(), "baseline": base_rev, "repeat": args.repeat, "rows": rows}
    if args.json:
        args.json.write_text(json.dumps(data, indent=1) + "\n")
    if args.markdown:
        args.markdown.write_text(markdown(data))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())

"""Partial-observation synthesis against the peers, per family and size, in one run:

    python benchmarks/observation.py --cap 60 --out benchmarks/results/observation.json

``normal``: :func:`symsup.observation.supervise` against libFAUDES' ``SupConNorm`` (both on the trim plant,
:func:`symsup.io.faudes_bridge.trim_plant`); ``relative``: against TCT's ``supconrobs``. Every tool and size
runs in a child process killed after ``--cap`` seconds (it is then "over the cap" and larger sizes of that tool
are not tried). For each size both results are compared by language (closed and marked) where both finished.
Families, each with the events hidden from the supervisor: the small factory chain (every machine
completion ``b``), the transfer line chain (every machine completion ``2``) and the dining philosophers (the
``put`` events); sizes grow until every tool is over the cap or ``--max-size``.
"""
from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import sys
import time
from collections.abc import Callable

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)


def families() -> dict[str, tuple[Callable, Callable[[str], bool]]]:
    from symsup.examples.textbook import dining_philosophers, small_factory_chain, transfer_line_chain
    return {"small-factory-chain": (lambda n: small_factory_chain(n, 1), lambda e: e.startswith("l")),
            "transfer-line-chain": (transfer_line_chain, lambda e: e.startswith("60")),
            "dining-philosophers": (lambda n: dining_philosophers(n + 1), lambda e: e.startswith("put"))}


def _child(conn, family: str, size: int, tool: str) -> None:
    make, hide = families()[family]
    problem = make(size)
    hidden = [e.name for e in problem.events if hide(e.name)]
    if tool.startswith("normal"):
        from symsup.io.faudes_bridge import trim_plant
        problem = trim_plant(problem)
        hidden = [e for e in hidden if e in problem.event_index]
    t0 = time.perf_counter()
    if tool in ("normal", "relative"):
        from symsup.observation import supervise
        sup = supervise(problem, hidden, tool)
        result = sup.closed_loop()
        states = sup.recognizer.num_states
    elif tool == "normal-faudes":
        from symsup.io.faudes_bridge import from_faudes, supconnorm
        g = supconnorm(problem, hidden)
        states = g.Size()
        result = None if states == 0 else from_faudes(g, {e.name: e.controllable for e in problem.events})
    else:
        import tempfile

        from symsup.io.tct_bridge import supconrobs
        with tempfile.TemporaryDirectory() as tmp:
            result = supconrobs(problem, hidden, tmp)
        states = result.num_states
    seconds = time.perf_counter() - t0
    conn.send({"seconds": seconds, "states": states, "result": result, "hidden": len(hidden),
               "events": len(problem.events)})


def run(family: str, size: int, tool: str, cap: float) -> dict | None:
    ctx = multiprocessing.get_context("fork")
    parent, child = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_child, args=(child, family, size, tool), daemon=True)
    proc.start()
    child.close()
    if not parent.poll(cap):
        proc.kill()
        proc.join()
        return None
    out = parent.recv()
    proc.join()
    return out


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cap", type=float, default=60.0)
    ap.add_argument("--max-size", type=int, default=12)
    ap.add_argument("--families", default=",".join(families()))
    ap.add_argument("--out", default=None)
    args = ap.parse_args(argv)
    from runner import machine_info

    from symsup.explicit.language import distinguishing_string
    from symsup.io.atomic import write_text_atomic
    out: dict = {"command": " ".join(["python", "benchmarks/observation.py", *sys.argv[1:]]), "cap": args.cap,
                 "machine": machine_info(("faudes", "pitct", "numpy", "scipy")), "rows": []}
    pairs = {"normal": "normal-faudes", "relative": "relative-tct"}
    for family in args.families.split(","):
        for ours, peer in pairs.items():
            alive = {ours: True, peer: True}
            for size in range(1, args.max_size + 1):
                if not any(alive.values()):
                    break
                res = {t: run(family, size, t, args.cap) if alive[t] else None for t in (ours, peer)}
                for t in res:
                    alive[t] = alive[t] and res[t] is not None
                a, b = res[ours], res[peer]
                equal = None
                if a and b:
                    empty_a = a["states"] == 0
                    empty_b = b["result"] is None or (not b["result"].transitions and not b["result"].marked)
                    equal = empty_a == empty_b and (empty_a or distinguishing_string(a["result"], b["result"]) is None)
                row = {"family": family, "observation": ours, "size": size,
                       "ours_seconds": a and round(a["seconds"], 4), "peer": peer,
                       "peer_seconds": b and round(b["seconds"], 4), "ours_states": a and a["states"],
                       "peer_states": b and b["states"], "equal": equal,
                       "hidden": (a or b or {}).get("hidden"), "events": (a or b or {}).get("events")}
                out["rows"].append(row)
                print(json.dumps(row), flush=True)
                if args.out:
                    write_text_atomic(args.out, json.dumps(out, indent=2) + "\n")


if __name__ == "__main__":
    main()

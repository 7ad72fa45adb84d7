"""Time the explicit engine against libFAUDES on Small-Factory chains (N machines, buffers of capacity K).

Each tool runs in its own subprocess with a time cap, so a slow size is abandoned cleanly; both tools run in
the same invocation on the same machine so their ratio is meaningful.  libFAUDES is timed twice: SupCon alone
(after Parallel and InvProject have built its inputs) and in total.

    python benchmarks/explicit_vs_libfaudes.py [--sizes 4x3 5x3 ...] [--cap 120] [--json OUT]
"""
from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import platform
import sys
import time


def _explicit(n: int, k: int, q: mp.Queue) -> None:
    from symsup.examples.textbook import small_factory_chain
    from symsup.explicit import synthesize
    p = small_factory_chain(n, k)
    t = time.perf_counter()
    s = synthesize(p)
    q.put({"seconds": time.perf_counter() - t, "states": s.controlled_states,
           "transitions": s.controlled_transitions, "product_states": s.stats["product_states"]})


def _libfaudes(n: int, k: int, q: mp.Queue) -> None:
    import faudes
    from symsup.examples.textbook import small_factory_chain
    from symsup.io.faudes_bridge import supcon_inputs, to_faudes
    p = small_factory_chain(n, k)
    plants, specs = [to_faudes(a) for a in p.plants], [to_faudes(a) for a in p.specs]
    t0 = time.perf_counter()
    g, e = supcon_inputs(plants, specs)
    t1 = time.perf_counter()
    r = faudes.System()
    faudes.SupCon(g, e, r)
    t2 = time.perf_counter()
    q.put({"seconds": t2 - t0, "supcon_seconds": t2 - t1, "states": r.Size(), "transitions": r.TransRelSize()})


def timed(target, n: int, k: int, cap: float) -> dict:
    ctx = mp.get_context("spawn")
    q = ctx.Queue()
    proc = ctx.Process(target=target, args=(n, k, q))
    proc.start()
    proc.join(cap)
    if proc.is_alive():
        proc.kill()
        proc.join()
        return {"status": "timeout"}
    return {"status": "ok", **q.get()} if not q.empty() else {"status": f"failed (exit {proc.exitcode})"}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", nargs="+", default=["3x3", "4x3", "5x3", "5x5", "6x3", "6x4"],
                    help="NxK: N machines, buffer capacity K")
    ap.add_argument("--cap", type=float, default=120.0, help="seconds per tool and size")
    ap.add_argument("--json", metavar="OUT", help="write the rows as JSON")
    args = ap.parse_args(argv)
    rows = []
    print(f"{'N':>3} {'K':>3} {'product':>10} {'supC states':>12} {'explicit s':>11} {'libFAUDES s':>12} "
          f"{'SupCon s':>9} {'ratio':>6}")
    for size in args.sizes:
        n, k = map(int, size.split("x"))
        ours = timed(_explicit, n, k, args.cap)
        theirs = timed(_libfaudes, n, k, args.cap)
        if ours["status"] == theirs["status"] == "ok" and \
                (ours["states"], ours["transitions"]) != (theirs["states"], theirs["transitions"]):
            print(f"DISAGREEMENT at N={n} K={k}: {ours} vs {theirs}", file=sys.stderr)
            return 1
        ratio = theirs["seconds"] / ours["seconds"] if "seconds" in ours and "seconds" in theirs else None
        row = {"N": n, "K": k, "explicit": ours, "libfaudes": theirs, "libfaudes_over_explicit": ratio}
        rows.append(row)
        fmt = (lambda r, key="seconds": f"{r[key]:.2f}" if key in r else r["status"])
        print(f"{n:>3} {k:>3} {ours.get('product_states', '-'):>10} {ours.get('states', theirs.get('states', '-')):>12}"
              f" {fmt(ours):>11} {fmt(theirs):>12} {fmt(theirs, 'supcon_seconds'):>9} "
              f"{(f'{ratio:.1f}x' if ratio else '-'):>6}", flush=True)
    if args.json:
        import faudes  # noqa: F401 — only for the version string
        machine = {"platform": platform.platform(), "python": platform.python_version(),
                   "cpus": mp.cpu_count()}
        with open(args.json, "w") as fh:
            json.dump({"machine": machine, "rows": rows}, fh, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())

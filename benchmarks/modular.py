"""Local modular synthesis against monolithic symbolic synthesis on the families, and the module tasks on Dask.

    python benchmarks/modular.py --out benchmarks/results/modular.json

1. **Families.** For each family at growing sizes: monolithic supC (symbolic) and local modular synthesis
   (symbolic modules, run in this process, then the nonconflict check), each in a child process of its own with
   a ``--cap`` second limit and a ``--memory`` GiB address-space limit.  Records per size: the module count,
   the largest module's states, the modules' seconds, the check's seconds, the wall seconds of both, whether
   the modules are nonconflicting, and both controlled-state counts (equal wherever nonconflicting:
   ``controlled_states_match``).  ``--methods … multilevel`` adds multilevel synthesis, recorded alike
   (``multilevel_controlled_states_match``).  A family stops growing once every method is over the cap.
2. **Parallel.** The module tasks of one problem with ``--lines`` independent heavy modules (one per line of a
   factory network, a chain of ``--length`` machines with buffers of ``--capacity``, plus the small repair-crew
   modules between lines): their wall seconds with 1 worker (this process), on a fresh 2-worker
   ``LocalCluster`` (its start included) and twice on a 2-worker cluster started beforehand (start excluded;
   the first run also imports symsup in each worker), the same run.

The record is written after every measurement (atomically), so an interrupted run keeps what it measured.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path[:0] = [HERE, os.path.join(HERE, os.pardir)]

FAMILIES = {
    "small_factory_chain": [4, 8, 16, 32, 64, 128, 256],
    "transfer_line_chain": [1, 2, 4, 8, 16, 32, 64, 128],
    "factory_network": [2, 4, 8, 16, 32, 64],
    "dining_philosophers_forks": [4, 6, 8, 10, 12, 16, 20],
}


def problem_of(family: str, size: int):
    """(problem, module groups or None) of a family at a size."""
    from symsup.examples.large import factory_network
    from symsup.examples.textbook import small_factory_chain, transfer_line_chain
    from symsup.modular.families import forks_as_specs
    if family == "small_factory_chain":
        return small_factory_chain(size, 2), None
    if family == "transfer_line_chain":  # a stage's two buffers conflict as separate modules: one module per stage
        p = transfer_line_chain(size)
        s = "" if size == 1 else "_"
        groups = [[f"B1{s}{k if size > 1 else ''}", f"B2{s}{k if size > 1 else ''}"] for k in range(1, size + 1)]
        return p, groups + [[f"L{k}"] for k in range(2, size + 1)]
    if family == "factory_network":
        return factory_network(size, 5, 1), None
    return forks_as_specs(size), None


def case(family: str, size: int, method: str, cap: float) -> dict:
    """One measurement (run in a child process)."""
    import symsup
    from symsup.errors import BudgetExceeded
    from symsup.modular import synthesize_modular, synthesize_multilevel
    problem, groups = problem_of(family, size)
    t0 = time.perf_counter()
    try:
        if method == "monolithic":
            sup = symsup.synthesize(problem, method="symbolic", time_limit=cap)
            rec = {"controlled_states": int(sup.controlled_states)}
        else:
            r = (synthesize_modular(problem, parallel=False, groups=groups, time_limit=cap) if method == "modular"
                 else synthesize_multilevel(problem, parallel=False, time_limit=cap))
            rec = {"modules": len(r.modules), "max_module_states": r.stats["max_module_states"],
                   "module_seconds": r.stats["module_seconds"], "nonconflict_seconds": r.stats["nonconflict_seconds"],
                   "nonconflicting": r.nonconflicting, "controlled_states": int(r.controlled_states)}
            if r.witness is not None:
                rec["witness_length"] = len(r.witness)
    except BudgetExceeded as exc:
        return {"status": "over the cap", "seconds": time.perf_counter() - t0, "message": str(exc)}
    seconds = time.perf_counter() - t0
    if seconds > cap:
        return {"status": "over the cap", "seconds": seconds, **rec}
    return {"status": "ok", "seconds": seconds, "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
            // 1024, **rec}


def in_child(args: list[str], cap: float, memory_gib: float) -> dict:
    """``python benchmarks/modular.py --case ...`` under the caps; its JSON line, or why there is none."""
    limit = int(memory_gib * (1 << 30))

    def cap_memory() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    t0 = time.perf_counter()
    try:
        done = subprocess.run([sys.executable, __file__, "--cap", str(cap), "--case", *args], capture_output=True,
                              text=True, timeout=cap + 60, preexec_fn=cap_memory)
    except subprocess.TimeoutExpired:
        return {"status": "over the cap", "seconds": time.perf_counter() - t0}
    lines = done.stdout.strip().splitlines()
    if done.returncode != 0 or not lines:
        return {"status": f"failed (exit {done.returncode}; memory cap {memory_gib:g} GiB)",
                "seconds": time.perf_counter() - t0, "stderr": done.stderr[-400:]}
    return json.loads(lines[-1])


def parallel_part(lines: int, length: int, capacity: int) -> dict:
    """Wall seconds of the module tasks with 1 and 2 workers (module docstring)."""
    import distributed
    from symsup.examples.large import factory_network
    from symsup.modular.decompose import modules
    from symsup.modular.local import LocalTask, synthesize_local
    from symsup.modular.parallel import run_tasks
    p = factory_network(lines, length, capacity)
    groups = [[s.name for s in p.specs if not s.name.startswith("CREW") and s.name[1:].lstrip("R").startswith(f"{ln}_")]
              for ln in range(lines)] + [[s.name] for s in p.specs if s.name.startswith("CREW")]
    tasks = [LocalTask(m.name, *map(tuple, m.automata(p)), "symbolic") for m in modules(p, groups)]
    rec: dict = {"lines": lines, "length": length, "capacity": capacity, "modules": len(tasks),
                 "heavy_modules": lines}
    t = time.perf_counter()
    one = run_tasks(synthesize_local, tasks, workers=1)
    rec["one_worker_seconds"] = time.perf_counter() - t
    rec["module_states"] = sorted({r.controlled_states for r in one})
    t = time.perf_counter()
    two = run_tasks(synthesize_local, tasks, workers=2)
    rec["two_workers_fresh_cluster_seconds"] = time.perf_counter() - t
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address="127.0.0.1:0") as cluster:
        for key in ("two_workers_started_cluster_first_seconds", "two_workers_started_cluster_seconds"):
            t = time.perf_counter()  # the first run also imports symsup in each worker
            warm = run_tasks(synthesize_local, tasks, scheduler=cluster.scheduler_address)
            rec[key] = time.perf_counter() - t
    rec["same_results"] = all(a.controlled_states == b.controlled_states == c.controlled_states
                              for a, b, c in zip(one, two, warm))
    rec["speedup_fresh_cluster"] = rec["one_worker_seconds"] / rec["two_workers_fresh_cluster_seconds"]
    rec["speedup_started_cluster"] = rec["one_worker_seconds"] / rec["two_workers_started_cluster_seconds"]
    return rec


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cap", type=float, default=60.0, help="seconds per synthesis (default 60)")
    ap.add_argument("--memory", type=float, default=4.0, help="GiB of address space per child (default 4)")
    ap.add_argument("--families", nargs="*", default=list(FAMILIES))
    ap.add_argument("--sizes", nargs="*", type=int, default=None, help="these sizes instead of each family's")
    ap.add_argument("--methods", nargs="*", default=["monolithic", "modular"],
                    choices=["monolithic", "modular", "multilevel"])
    ap.add_argument("--lines", type=int, default=8)
    ap.add_argument("--length", type=int, default=5)
    ap.add_argument("--capacity", type=int, default=2)
    ap.add_argument("--no-parallel", action="store_true")
    ap.add_argument("--case", nargs=3, metavar=("FAMILY", "SIZE", "METHOD"), help=argparse.SUPPRESS)
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    if args.case:
        print(json.dumps(case(args.case[0], int(args.case[1]), args.case[2], args.cap)))
        return
    from runner import machine_info
    from symsup.io.atomic import write_text_atomic
    out: dict = {"command": "python benchmarks/modular.py " + " ".join(sys.argv[1:]), "cap_seconds": args.cap,
                 "memory_cap_gib": args.memory,
                 "machine": machine_info(("dd", "numpy", "dask", "distributed")), "families": [], "parallel": None}

    def save() -> None:
        if args.out:
            write_text_atomic(args.out, json.dumps(out, indent=2) + "\n")
    for family in args.families:
        for size in args.sizes or FAMILIES[family]:
            rec: dict = {"family": family, "size": size}
            for method in args.methods:
                rec[method] = in_child([family, str(size), method], args.cap, args.memory)
            mono = rec.get("monolithic", {})
            for method in ("modular", "multilevel"):
                mod = rec.get(method)
                if mod and mono.get("status") == mod["status"] == "ok" and mod["nonconflicting"]:
                    key = "controlled_states_match" if method == "modular" else "multilevel_controlled_states_match"
                    rec[key] = mono["controlled_states"] == mod["controlled_states"]
            out["families"].append(rec)
            save()
            print(f"{family} {size}: " + ", ".join(
                f"{m} {rec[m]['status']} {rec[m]['seconds']:.2f} s"
                + (f" (nonconflicting {rec[m].get('nonconflicting')})" if m != "monolithic" else "")
                for m in args.methods), flush=True)
            if all(rec[m]["status"] != "ok" for m in args.methods):
                break
    if not args.no_parallel:
        out["parallel"] = parallel_part(args.lines, args.length, args.capacity)
        save()
        print(json.dumps(out["parallel"]))


if __name__ == "__main__":
    main()

"""Supervisor lookup-table throughput: Ψ evaluated by jaxsim.des with thousands of vmapped environments.

A *lookup* is one value Ψ(σ, x) for a controllable event σ at a state x (Ψ is constant 1 on Σu); an
*evaluation* is the whole vector Ψ(·, x) for one environment. The states are those a supervised random walk
of the same environments visits (so node-table paths have realistic lengths), pre-generated on the device;
the timed function scans over batches of them and reduces the results so nothing is optimised away. Each figure
is the best of ``--repeats`` runs after one warm-up (compilation) run.

    python benchmarks/lut.py --json --out benchmarks/results/lut.json

The headline figures are dense and node table of the same supervisor: the seed's four-agent manipulation
example (explicit engine, Ψ exact on X: ``care="controlled"``). Further rows: the same with ``care="all"`` (Σc
disabled off X, so the dense table spans the whole 3·10^7-state product), the symbolic engine's guards, and
supervisors with 10^9–10^12 controlled states. The last line of ``--json`` output is one JSON object.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from typing import Any

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir))

import jax  # noqa: E402
import jax.numpy as jnp  # noqa: E402
import numpy as np  # noqa: E402

from jaxsim import des as D  # noqa: E402
from symsup import synthesize  # noqa: E402
from symsup.examples.manipulation import manipulation_problem  # noqa: E402
from symsup.examples.textbook import small_factory_chain  # noqa: E402


def visited_states(tables: D.DESTables, envs: int, steps: int, seed: int = 0) -> jax.Array:
    """int32[steps, envs, C]: the states of a supervised uniform random walk (restarted when stuck)."""

    @jax.jit
    def run(tables, key):
        def body(s, k):
            e = jax.vmap(D.sample_event)(jax.random.split(k, envs),
                                         jax.vmap(D.enabled, in_axes=(None, 0))(tables, s))
            s = jax.vmap(D.apply, in_axes=(None, 0, 0))(tables, s, e)
            return s, s.q

        init = jax.vmap(lambda _: D.init(tables))(jnp.arange(envs))
        return jax.lax.scan(body, init, jax.random.split(key, steps))[1]

    return run(tables, jax.random.key(seed))


def time_psi(tables: D.DESTables, states: jax.Array, repeats: int) -> float:
    """Best wall time (s) of Ψ on every state in ``states`` (batches of vmapped environments)."""

    @jax.jit
    def run(tables, states):
        def body(acc, q):
            return acc + jnp.sum(jax.vmap(D.psi, in_axes=(None, 0))(tables, q), dtype=jnp.int32), None

        return jax.lax.scan(body, jnp.int32(0), states)[0]

    run(tables, states).block_until_ready()
    best = float("inf")
    for _ in range(repeats):
        t = time.perf_counter()
        run(tables, states).block_until_ready()
        best = min(best, time.perf_counter() - t)
    return best


def time_closed_loop(tables: D.DESTables, envs: int, steps: int, repeats: int) -> float:
    """Best wall time (s) of ``steps`` closed-loop steps (enabled, uniform choice, apply) of ``envs`` walkers."""

    @jax.jit
    def run(tables, key):
        def body(s, k):
            e = jax.vmap(D.sample_event)(jax.random.split(k, envs),
                                         jax.vmap(D.enabled, in_axes=(None, 0))(tables, s))
            return jax.vmap(D.apply, in_axes=(None, 0, 0))(tables, s, e), None

        init = jax.vmap(lambda _: D.init(tables))(jnp.arange(envs))
        return jax.lax.scan(body, init, jax.random.split(key, steps))[0].violations.sum()

    run(tables, jax.random.key(0)).block_until_ready()
    best = float("inf")
    for _ in range(repeats):
        t = time.perf_counter()
        run(tables, jax.random.key(1)).block_until_ready()
        best = min(best, time.perf_counter() - t)
    return best


def measure(name: str, sup, form: str, care: str, envs: int, batches: int, repeats: int) -> dict[str, Any]:
    t0 = time.perf_counter()
    tables = D.compile_supervisor(sup, form=form, care=care)
    compile_s = time.perf_counter() - t0
    states = visited_states(tables, envs, batches)
    seconds = time_psi(tables, states, repeats)
    controllable = int(np.asarray(tables.controllable).sum())
    evals = batches * envs
    row = {"model": name, "engine": sup.method, "form": form, "care": care,
           "controlled_states": int(sup.controlled_states),
           "events": int(tables.controllable.shape[0]), "controllable_events": controllable,
           "components": int(tables.next.shape[0]), "table_bytes": D.table_bytes(tables.psi),
           "compile_seconds": round(compile_s, 3), "evals_per_s": evals / seconds,
           "lookups_per_s": evals * controllable / seconds}
    if form == "nodes":
        row.update(nodes=tables.psi.num_nodes, vars=tables.psi.num_vars, depth=int(tables.psi.depth))
    else:
        row.update(rows=int(tables.psi.words.shape[0]), components_read=int(np.count_nonzero(tables.psi.strides)))
    row["closed_loop_steps_per_s"] = envs * batches / time_closed_loop(tables, envs, batches, repeats)
    return row


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--envs", type=int, default=4096, help="vmapped environments (default 4096)")
    ap.add_argument("--batches", type=int, default=64, help="batches of states per timed run (default 64)")
    ap.add_argument("--repeats", type=int, default=5, help="timed runs; the best is kept (default 5)")
    ap.add_argument("--json", action="store_true", help="end with one JSON object on the last line")
    ap.add_argument("--out", help="also write the JSON object to this file")
    args = ap.parse_args(argv)

    from runner import machine_info

    machine = machine_info(("jax", "jaxlib", "numpy", "dd"))
    seed = synthesize(manipulation_problem(4), method="explicit")
    agents10 = synthesize(manipulation_problem(10))
    cases = [("manipulation_4", seed, "dense", "controlled"), ("manipulation_4", seed, "nodes", "controlled"),
             ("manipulation_4", seed, "dense", "all"), ("manipulation_4", seed, "nodes", "all"),
             ("manipulation_4", synthesize(manipulation_problem(4)), "nodes", "controlled"),
             ("manipulation_10", agents10, "dense", "controlled"),
             ("manipulation_10", agents10, "nodes", "controlled"),
             ("factory_chain_10_3", synthesize(small_factory_chain(10, 3)), "nodes", "controlled")]
    rows = []
    for name, sup, form, care in cases:
        row = measure(name, sup, form, care, args.envs, args.batches, args.repeats)
        rows.append(row)
        print(f"{name:18s} {row['engine']:8s} {form:5s} {care:10s} |X|={row['controlled_states']:<13d} "
              f"{row['table_bytes']:>10d} B  {row['lookups_per_s']:.3e} lookups/s  {row['evals_per_s']:.3e} "
              f"evals/s  {row['closed_loop_steps_per_s']:.3e} closed-loop steps/s", file=sys.stderr)
    dense, nodes = rows[0], rows[1]
    dev = jax.devices()[0]
    result = {"dense_lookups_per_s": dense["lookups_per_s"], "node_table_lookups_per_s": nodes["lookups_per_s"],
              "dense_evals_per_s": dense["evals_per_s"], "node_table_evals_per_s": nodes["evals_per_s"],
              "dense_bytes": dense["table_bytes"], "node_table_bytes": nodes["table_bytes"],
              "envs": args.envs, "device": f"{dev.platform}:{dev.device_kind}",
              "host": f"{platform.processor() or platform.machine()} ({os.cpu_count()} cpus)",
              "jax": jax.__version__, "cases": rows, "machine": machine,
              "command": " ".join(["python benchmarks/lut.py", *(sys.argv[1:] if argv is None else argv)])}
    if args.out:
        from symsup.io.atomic import write_text_atomic
        write_text_atomic(args.out, json.dumps(result, indent=2) + "\n")
    if args.json:
        print(json.dumps(result))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

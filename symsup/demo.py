"""``symsup demo``: the seed's four-agent manipulation example end to end.

1. read the bundled plant and specifications (``symsup/examples/data/manipulation4``) — or build the N-agent
   version — and synthesize supC with the chosen engine;
2. print the supervisor's summary (states, transitions, what Ψ disables);
3. unless ``--no-sim``, hand the supervisor to the JAX simulator through its documented entry point
   :func:`jaxsim.manipulation.demo.run_demo` (present with the ``sim`` extra; symsup itself never imports
   jaxsim otherwise): unsupervised and supervised rollouts, sharded over one XLA device per CPU core
   (:func:`host_devices`), plots, an animated GIF and a JSON summary (``wall_seconds``: this whole command).
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from collections import Counter
from typing import TYPE_CHECKING, Any

import symsup
from symsup.errors import SymsupError
from symsup.io.atomic import write_text_atomic
from symsup.model.problem import Problem
from symsup.supervisor import Supervisor

if TYPE_CHECKING:
    from rich.console import Console


def load_problem(agents: int) -> Problem:
    if agents == 4:
        from symsup.examples.bundled import load_manipulation4
        return load_manipulation4()
    from symsup.examples.manipulation import manipulation_problem
    return manipulation_problem(agents)


def synthesize(problem: Problem, method: str, console: "Console") -> Supervisor:
    with console.status(f"synthesizing supC ({method})") as status:
        return symsup.synthesize(problem, method=method, progress=status.update)


def disabled_event_counts(sup: Supervisor) -> Counter:
    """How many supervisor states disable each controllable event."""
    return Counter(sup.disabled_counts())


def run(args: argparse.Namespace) -> int:
    try:
        from rich.console import Console
        from rich.table import Table
    except ImportError:
        raise SymsupError("symsup demo needs the 'sim' extra: pip install 'symsup[sim]'") from None
    start = time.perf_counter()
    console = Console(stderr=True)
    out = Console()
    problem = load_problem(args.agents)
    t0 = time.perf_counter()
    sup = synthesize(problem, args.method, console)
    seconds = time.perf_counter() - t0
    summary: dict[str, Any] = {"agents": args.agents, "plant_components": len(problem.plants),
                               "spec_components": len(problem.specs), "events": len(problem.events),
                               "controllable_events": sum(e.controllable for e in problem.events),
                               **sup.summary(), "synthesis_seconds": round(seconds, 3)}
    table = Table(title=f"supC for the {args.agents}-agent manipulation example")
    table.add_column("quantity")
    table.add_column("value", justify="right")
    for k in ("events", "controllable_events", "plant_components", "spec_components", "method",
              "controlled_states", "controlled_transitions", "empty", "synthesis_seconds"):
        table.add_row(k, str(summary[k]))
    out.print(table)
    counts = disabled_event_counts(sup)
    if counts:
        t2 = Table(title="events Ψ disables (number of supervisor states)")
        t2.add_column("event")
        t2.add_column("states", justify="right")
        for ev, n in counts.most_common():
            t2.add_row(ev, str(n))
        out.print(t2)
    if not args.no_sim:
        summary.update(_simulate(sup, args, console))
    summary["wall_seconds"] = time.perf_counter() - start
    if args.json:
        write_text_atomic(args.json, json.dumps(summary, indent=2, default=str) + "\n")
        console.print(f"summary written to {args.json}")
    return 0


def host_devices() -> None:
    """Split the CPU into one XLA device per core (the rollouts shard their batch over them), unless JAX is
    already imported or ``XLA_FLAGS`` already sets a device count."""
    flags = os.environ.get("XLA_FLAGS", "")
    if "jax" not in sys.modules and "xla_force_host_platform_device_count" not in flags:
        os.environ["XLA_FLAGS"] = f"{flags} --xla_force_host_platform_device_count={os.cpu_count() or 1}".strip()


def _simulate(sup: Supervisor, args: argparse.Namespace, console: "Console") -> dict[str, Any]:
    host_devices()
    try:
        from jaxsim.manipulation.demo import run_demo
    except ImportError as exc:
        console.print(f"[yellow]simulation skipped: {exc} (install the 'sim' extra)[/yellow]")
        return {"simulation": "unavailable"}
    if args.agents != 4:
        console.print("[yellow]simulation skipped: the physics scene has four fingers[/yellow]")
        return {"simulation": "four agents only"}
    return run_demo(supervisor=sup, n_envs=args.envs, steps=args.steps, seed=args.seed, plot_dir=args.out_dir)

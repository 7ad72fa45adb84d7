"""``symsup demo``: the seed's four-agent manipulation example end to end.

1. read the bundled plant and specifications (``symsup/examples/data/manipulation4``) — or build the N-agent
   version — and synthesize supC with the chosen engine;
2. print the supervisor's summary (states, transitions, what Ψ disables);
3. unless ``--no-sim``, hand the supervisor to the JAX simulator (:mod:`jaxsim.manipulation.demo`): supervised
   and unsupervised rollouts, plots and a JSON summary.
"""
from __future__ import annotations

import argparse
import json
import time
from collections import Counter
from typing import Any

from rich.console import Console
from rich.table import Table

from symsup.io.atomic import write_text_atomic
from symsup.model.problem import Problem


def load_problem(agents: int) -> Problem:
    if agents == 4:
        from symsup.examples.bundled import load_manipulation4
        return load_manipulation4()
    from symsup.examples.manipulation import manipulation_problem
    return manipulation_problem(agents)


def synthesize(problem: Problem, method: str, console: Console):
    with console.status(f"synthesizing supC ({method})") as status:
        def progress(msg: str) -> None:
            status.update(msg)
        if method == "explicit":
            from symsup.explicit import synthesize as run
            return run(problem, progress=progress)
        from symsup.symbolic import synthesize as run
        return run(problem, progress=progress)


def disabled_event_counts(sup) -> Counter:
    """How many supervisor states disable each controllable event (explicit supervisors)."""
    counts: Counter = Counter()
    if hasattr(sup, "disabled"):
        names = [e.name for e in sup.problem.events]
        for e, n in enumerate(sup.disabled.sum(axis=0).tolist()):
            if n:
                counts[names[e]] = n
    return counts


def run(args: argparse.Namespace) -> int:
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
    if args.json:
        write_text_atomic(args.json, json.dumps(summary, indent=2, default=str) + "\n")
        console.print(f"summary written to {args.json}")
    return 0


def _simulate(sup, args: argparse.Namespace, console: Console) -> dict[str, Any]:
    try:
        from jaxsim.manipulation.demo import run_demo
    except ImportError as exc:
        console.print(f"[yellow]simulation skipped: {exc} (install the 'sim' extra)[/yellow]")
        return {"simulation": "unavailable"}
    if args.agents != 4:
        console.print("[yellow]simulation skipped: the physics scene has four fingers[/yellow]")
        return {"simulation": "four agents only"}
    return run_demo(supervisor=sup, n_envs=args.envs, steps=args.steps, seed=args.seed, plot_dir=args.out_dir)

"""``symsup demo``: the seed's N-agent manipulation example end to end, as the ``fingers`` scenario simulates it
(``--scenario fixture``: the fixture's model for ``--clamps`` clamps, :func:`symsup.examples.fixture.fixture_problem`,
simulated by :func:`jaxsim.fixture.demo.run_demo`, the same steps and summary keys).

1. build the scenario's DES model, :func:`symsup.examples.bundled.load_manipulation` with ``lift_hold=True``
   (the seed's plant and specifications (i)–(iv): the bundled ``.gen`` files for four agents, built for other
   N; and (v) LIFT_HOLD, which the simulated lift needs), and synthesize supC with the chosen engine;
2. print the supervisor's summary (states, transitions, what Ψ disables);
3. unless ``--no-sim``, and for 3 … 8 agents (the fingers scene's range; more: synthesis only, said on stderr),
   hand the supervisor to the JAX simulator through its documented entry point
   :func:`jaxsim.manipulation.demo.run_demo` (present with the ``sim`` extra; symsup itself never imports
   jaxsim otherwise): unsupervised and supervised rollouts of the scenario (``--scenario``: ``fingers``, the one
   this demo drives), sharded over one XLA device per CPU core (:func:`host_devices`), their physical failures
   and the specifications they follow, plots, an animated GIF and a JSON summary (``wall_seconds``: this whole
   command).

Streams: the results (the supervisor's tables, the rollouts' tables and throughput) go to stdout; progress, notes
(a padded batch, a skipped simulation) and the paths written (plots, GIF, JSON) go to stderr. Options are checked
before any work: numbers in the parser (exit status 2, argparse's message), the output paths in :func:`check_outputs`
(:class:`~symsup.errors.InputError`, exit status 2).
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
from symsup.examples.bundled import load_manipulation
from symsup.io.atomic import check_directory, check_writable, write_text_atomic
from symsup.model.problem import Problem
from symsup.supervisor import Supervisor

if TYPE_CHECKING:
    from rich.console import Console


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
    check_outputs(args)
    console = Console(stderr=True)
    out = Console()
    problem = scenario_problem(args)
    t0 = time.perf_counter()
    sup = synthesize(problem, args.method, console)
    seconds = time.perf_counter() - t0
    summary: dict[str, Any] = {"scenario": args.scenario,
                               "agents": args.agents if args.scenario == "fingers" else 3 + args.clamps,
                               "specifications": [a.name for a in problem.specs],
                               "plant_components": len(problem.plants),
                               "spec_components": len(problem.specs), "events": len(problem.events),
                               "controllable_events": sum(e.controllable for e in problem.events),
                               **sup.summary(), "synthesis_seconds": round(seconds, 3)}
    table = Table(title=f"supC for the {args.agents}-agent manipulation example (with LIFT_HOLD)"
                  if args.scenario == "fingers" else f"supC for the fixture with {args.clamps} clamps")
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
        console.print(f"summary written to {args.json}", highlight=False, markup=False, soft_wrap=True)
    return 0


def host_devices() -> None:
    """Split the CPU into one XLA device per core (the rollouts shard their batch over them), unless JAX is
    already imported or ``XLA_FLAGS`` already sets a device count."""
    flags = os.environ.get("XLA_FLAGS", "")
    if "jax" not in sys.modules and "xla_force_host_platform_device_count" not in flags:
        os.environ["XLA_FLAGS"] = f"{flags} --xla_force_host_platform_device_count={os.cpu_count() or 1}".strip()


def scenario_problem(args: argparse.Namespace) -> Problem:
    """The DES model of ``--scenario``: the fingers' (``--agents``, with LIFT_HOLD) or the fixture's
    (``--clamps``)."""
    if args.scenario == "fixture":
        from symsup.examples.fixture import fixture_problem
        return fixture_problem(args.clamps)
    return load_manipulation(args.agents, lift_hold=True)


def _simulate(sup: Supervisor, args: argparse.Namespace, console: "Console") -> dict[str, Any]:
    fixture = args.scenario == "fixture"
    count, least, most, unit = ((args.clamps, MIN_FIXTURE_CLAMPS, MAX_FIXTURE_CLAMPS, "clamps") if fixture
                                else (args.agents, MIN_AGENTS, MAX_SIMULATED_AGENTS, "fingers"))
    if not least <= count <= most:
        bound = f"at most {most}" if count > most else f"at least {least}"
        console.print(f"note: simulation skipped: the {args.scenario} scene has {bound} {unit}, not {count} "
                      "(synthesis only)", highlight=False, markup=False, soft_wrap=True)
        return {"simulation": f"{bound} {unit}"}
    host_devices()
    try:
        if fixture:
            from jaxsim.fixture.demo import run_demo
        else:
            from jaxsim.manipulation.demo import run_demo
    except ImportError as exc:
        console.print(f"[yellow]simulation skipped: {exc} (install the 'sim' extra)[/yellow]")
        return {"simulation": "unavailable"}
    size = {"clamps": args.clamps} if fixture else {"agents": args.agents}
    return run_demo(**size, supervisor=sup, n_envs=args.envs, steps=args.steps, seed=args.seed,
                    plot_dir=args.out_dir)


def simulates(args: argparse.Namespace) -> bool:
    """Whether this invocation runs the rollouts (and so writes to ``--out-dir``)."""
    if args.no_sim:
        return False
    if args.scenario == "fixture":
        return MIN_FIXTURE_CLAMPS <= args.clamps <= MAX_FIXTURE_CLAMPS
    return args.agents <= MAX_SIMULATED_AGENTS


def check_outputs(args: argparse.Namespace) -> None:
    """Check ``--json`` and (when simulating) ``--out-dir`` before any work, so that a bad path costs nothing."""
    if args.json:
        check_writable(args.json)
    if simulates(args) and args.out_dir:
        check_directory(args.out_dir, "--out-dir")


def _int_at_least(low: int, what: str, high: int | None = None) -> Any:
    """An argparse ``type=``: an integer ≥ ``low`` (and < ``high``), else argparse's one-line error (exit 2)."""
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"invalid integer: {text!r}") from None
        if value < low or (high is not None and value >= high):
            raise argparse.ArgumentTypeError(f"{what}, not {value}")
        return value
    parse.__name__ = "int"
    return parse


MIN_FIXTURE_CLAMPS, MAX_FIXTURE_CLAMPS = 2, 4
"""The fixture scene has 2 … 4 clamps: one for each locating face at least, two at most (any C synthesizes)."""
MAX_SIMULATED_AGENTS = 8
"""The fingers scene has 3 … 8 fingers (two per face of the square): larger ``--agents`` are synthesis only."""
SCENARIOS = ("fingers", "fixture")
"""The scenarios ``--scenario`` takes: those of :func:`jaxsim.scenarios.names` that this demo drives (listed
here so that parsing the options imports no jaxsim)."""
MIN_AGENTS = 3
"""Force closure needs three contacts (:func:`symsup.examples.manipulation.manipulation_problem`)."""


def add_arguments(m: argparse.ArgumentParser) -> None:
    """The ``symsup demo`` options (numbers checked here: a bad value exits with status 2)."""
    m.add_argument("--agents", type=_int_at_least(MIN_AGENTS, f"needs at least {MIN_AGENTS} agents (force closure "
                                                  "needs 3 contacts)"), default=4, metavar="N",
                   help=f"manipulating agents, N ≥ {MIN_AGENTS} (4: the bundled .gen files, others built; "
                        f"the model has the scenario's LIFT_HOLD); N = {MIN_AGENTS} … {MAX_SIMULATED_AGENTS} are "
                        f"simulated, larger N are synthesis only (said on stderr)")
    m.add_argument("--scenario", choices=SCENARIOS, default=SCENARIOS[0],
                   help="the simulated scenario (jaxsim.make's name): fingers, N fingers lifting and turning a "
                        "square under gravity; fixture, three locators and --clamps clamps holding a part through "
                        "a machining load sequence")
    m.add_argument("--clamps", type=_int_at_least(1, "the fixture needs at least 1 clamp"), default=2, metavar="C",
                   help=f"the fixture's clamps, C ≥ 1 (C = {MIN_FIXTURE_CLAMPS} … {MAX_FIXTURE_CLAMPS} simulated, "
                        "other C synthesis only; --agents is the fingers')")
    m.add_argument("--method", choices=("explicit", "symbolic"), default="symbolic", help="synthesis engine")
    m.add_argument("--json", metavar="OUT", help="also write the summary as JSON to OUT (atomically; OUT's "
                   "directory must exist and be writable, checked before any work)")
    m.add_argument("--no-sim", action="store_true", help="synthesis only, no simulated rollouts")
    m.add_argument("--envs", type=_int_at_least(1, "needs at least 1 environment"), default=1024, metavar="N",
                   help="simulated environments, N ≥ 1 (the batch is padded up to a multiple of the XLA device "
                        "count, one per core, said on stderr; only the N requested count in the results)")
    m.add_argument("--steps", type=_int_at_least(1, "needs at least 1 step"), default=400, metavar="N",
                   help="physics steps (5 ms each) per rollout, N ≥ 1 (run in up to 8 equal segments: the largest "
                        "divisor of N that is ≤ 8)")
    m.add_argument("--seed", type=_int_at_least(-2 ** 63, "a seed fits in a signed 64-bit integer", 2 ** 63),
                   default=0, help="random seed of the rollouts")
    m.add_argument("--out-dir", default="demo_out", metavar="DIR",
                   help="where the plots and the animated GIF are written (created if missing; checked before "
                        "any work; the paths are listed on stderr)")

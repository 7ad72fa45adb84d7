"""``symsup demo``: a simulated scenario end to end under its synthesized supervisor: by default the seed's N-agent
manipulation example as the ``fingers`` scenario simulates it; ``--scenario`` picks another of :data:`SCENARIOS`
(each with its size option, e.g. ``--clamps`` for the fixture).

1. build the scenario's DES model for its size (the fingers': :func:`symsup.examples.bundled.load_manipulation`
   with ``lift_hold=True``, the seed's plant and specifications (i)–(iv) and (v) LIFT_HOLD, which the simulated
   lift needs) and synthesize supC with the chosen engine;
2. print the supervisor's summary (states, transitions, what Ψ disables);
3. unless ``--no-sim``, and for the sizes the scene simulates (others: synthesis only, said on stderr), hand the
   supervisor to the JAX simulator through the scenario's documented entry point (``run_demo``, present with the
   ``sim`` extra; symsup itself never imports jaxsim otherwise): unsupervised and supervised rollouts with the same
   policy and seeds, sharded over one XLA device per CPU core (:func:`host_devices`), their physical failures and
   the specifications they follow, plots, an animated GIF and a JSON summary with the same keys for every scenario
   (``wall_seconds``: this whole command).

Streams: the results (the supervisor's tables, the rollouts' tables and throughput) go to stdout; progress, notes
(a padded batch, a skipped simulation) and the paths written (plots, GIF, JSON) go to stderr. Options are checked
before any work: numbers in the parser (exit status 2, argparse's message), the output paths in :func:`check_outputs`
(:class:`~symsup.errors.InputError`, exit status 2).
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import os
import sys
import time
from collections import Counter
from typing import TYPE_CHECKING, Any
from collections.abc import Callable

import symsup
from symsup.errors import SymsupError
from symsup.examples.bundled import load_manipulation
from symsup.io.atomic import check_directory, check_writable, write_text_atomic
from symsup.model.problem import Problem
from symsup.supervisor import Supervisor

if TYPE_CHECKING:
    from rich.console import Console


def synthesize(problem: Problem, method: str, console: Console) -> Supervisor:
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
    sc = SCENARIOS[args.scenario]
    summary: dict[str, Any] = {"scenario": args.scenario, "agents": sc.agents(sc.count(args)),
                               "specifications": [a.name for a in problem.specs],
                               "plant_components": len(problem.plants),
                               "spec_components": len(problem.specs), "events": len(problem.events),
                               "controllable_events": sum(e.controllable for e in problem.events),
                               **sup.summary(), "synthesis_seconds": round(seconds, 3)}
    table = Table(title=sc.title.format(n=sc.count(args)))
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


@dataclasses.dataclass(frozen=True)
class DemoScenario:
    """A scenario ``symsup demo`` drives: its size option ``--<size>`` (metavar ``metavar``, ≥ ``least``;
    ``low`` … ``high`` simulated, other sizes synthesis only), the DES model of a size (``problem``,
    ``"module:function"``), the simulation's entry point (``demo``, ``"module:function"`` taking ``<size>=n``), the
    summary's agent count of a size, the supC table's title (``{n}``: the size), the size option's help
    (``what``, then ``note``), the scenario's one-line description (``--scenario``'s help) and its episode length
    (``--steps``' default)."""

    name: str
    size: str
    metavar: str
    unit: str
    least: int
    low: int
    high: int
    default: int
    problem: str
    demo: str
    agents: Callable[[int], int]
    title: str
    what: str
    note: str
    describe: str
    steps: int = 400

    def count(self, args: argparse.Namespace) -> int:
        return getattr(args, self.size)

    def help(self) -> str:
        m = self.metavar
        return (f"{self.what}, {m} ≥ {self.least} ({m} = {self.low} … {self.high} simulated, other {m} synthesis "
                f"only, said on stderr{'; ' + self.note if self.note else ''})")


def _call(path: str, *args: Any) -> Any:
    """``module:function`` called with ``args``."""
    import importlib

    module, name = path.split(":")
    return getattr(importlib.import_module(module), name)(*args)


def _fingers_problem(n: int) -> Problem:
    return load_manipulation(n, lift_hold=True)


SCENARIOS: dict[str, DemoScenario] = {s.name: s for s in (
    DemoScenario("fingers", "agents", "N", "fingers", 3, 3, 8, 4, "symsup.demo:_fingers_problem",
                 "jaxsim.manipulation.demo:run_demo", lambda n: n,
                 "supC for the {n}-agent manipulation example (with LIFT_HOLD)",
                 "manipulating agents", "force closure needs 3 contacts; 4: the bundled .gen files, others built; "
                 "the model has the scenario's LIFT_HOLD; two fingers per face of the square at most",
                 "fingers, N fingers lifting and turning a square under gravity"),
    DemoScenario("fixture", "clamps", "C", "clamps", 1, 2, 4, 2, "symsup.examples.fixture:fixture_problem",
                 "jaxsim.fixture.demo:run_demo", lambda n: 3 + n, "supC for the fixture with {n} clamps",
                 "the fixture's clamps", "one for each locating face at least, two at most",
                 "fixture, three locators and --clamps clamps holding a part through a machining load sequence"),
    DemoScenario("part_feeder", "fences", "N", "fences", 1, 2, 3, 2, "symsup.examples.part_feeder:part_feeder_problem",
                 "jaxsim.part_feeder.demo:run_demo", lambda n: n, "supC for the part feeder with {n} fences",
                 "the part feeder's fences", "one fence cannot turn a part, four need longer episodes",
                 "part_feeder, a belt carrying parts past --fences active fences that orient them", steps=500),
    DemoScenario("transport", "robots", "N", "robots", 1, 3, 6, 4, "symsup.examples.transport:transport_problem",
                 "jaxsim.transport.demo:run_demo", lambda n: n, "supC for the transport with {n} robots",
                 "the transport's robots", "the push needs all of them docked",
                 "transport, --robots mobile robots docking on and pushing a box to its goal"),
)}
"""The scenarios ``--scenario`` takes (those of :func:`jaxsim.scenarios.names` that this demo drives, listed here
so that parsing the options imports no jaxsim)."""


def scenario_problem(args: argparse.Namespace) -> Problem:
    """The DES model of ``--scenario`` for its size option (the fingers': with LIFT_HOLD)."""
    sc = SCENARIOS[args.scenario]
    return _call(sc.problem, sc.count(args))


def _simulate(sup: Supervisor, args: argparse.Namespace, console: Console) -> dict[str, Any]:
    sc = SCENARIOS[args.scenario]
    count = sc.count(args)
    if not sc.low <= count <= sc.high:
        bound = f"at most {sc.high}" if count > sc.high else f"at least {sc.low}"
        console.print(f"note: simulation skipped: the {sc.name} scene has {bound} {sc.unit}, not {count} "
                      "(synthesis only)", highlight=False, markup=False, soft_wrap=True)
        return {"simulation": f"{bound} {sc.unit}"}
    host_devices()
    module, name = sc.demo.split(":")
    try:
        import importlib

        run_demo = getattr(importlib.import_module(module), name)
    except ImportError as exc:
        console.print(f"[yellow]simulation skipped: {exc} (install the 'sim' extra)[/yellow]")
        return {"simulation": "unavailable"}
    steps = sc.steps if args.steps is None else args.steps
    return run_demo(**{sc.size: count}, supervisor=sup, n_envs=args.envs, steps=steps, seed=args.seed,
                    plot_dir=args.out_dir)


def simulates(args: argparse.Namespace) -> bool:
    """Whether this invocation runs the rollouts (and so writes to ``--out-dir``)."""
    sc = SCENARIOS[args.scenario]
    return not args.no_sim and sc.low <= sc.count(args) <= sc.high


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


def add_arguments(m: argparse.ArgumentParser) -> None:
    """The ``symsup demo`` options (numbers checked here: a bad value exits with status 2)."""
    m.add_argument("--scenario", choices=tuple(SCENARIOS), default="fingers",
                   help="the simulated scenario (jaxsim.make's name): "
                        + "; ".join(sc.describe for sc in SCENARIOS.values()))
    for sc in SCENARIOS.values():
        m.add_argument(f"--{sc.size}", type=_int_at_least(sc.least, f"the {sc.name} scenario needs at least "
                                                           f"{sc.least} {sc.unit}"),
                       default=sc.default, metavar=sc.metavar, help=f"--scenario {sc.name}: {sc.help()}")
    m.add_argument("--method", choices=("explicit", "symbolic"), default="symbolic", help="synthesis engine")
    m.add_argument("--json", metavar="OUT", help="also write the summary as JSON to OUT (atomically; OUT's "
                   "directory must exist and be writable, checked before any work)")
    m.add_argument("--no-sim", action="store_true", help="synthesis only, no simulated rollouts")
    m.add_argument("--envs", type=_int_at_least(1, "needs at least 1 environment"), default=1024, metavar="N",
                   help="simulated environments, N ≥ 1 (the batch is padded up to a multiple of the XLA device "
                        "count, one per core, said on stderr; only the N requested count in the results)")
    m.add_argument("--steps", type=_int_at_least(1, "needs at least 1 step"), default=None, metavar="N",
                   help="env-steps (one physics step of the scene each) per rollout, N ≥ 1 (default: the scenario's "
                        "episode, " + ", ".join(f"{sc.name} {sc.steps}" for sc in SCENARIOS.values())
                        + "; run in up to 8 equal segments: the largest divisor of N that is ≤ 8)")
    m.add_argument("--seed", type=_int_at_least(-2 ** 63, "a seed fits in a signed 64-bit integer", 2 ** 63),
                   default=0, help="random seed of the rollouts")
    m.add_argument("--out-dir", default="demo_out", metavar="DIR",
                   help="where the plots and the animated GIF are written (created if missing; checked before "
                        "any work; the paths are listed on stderr)")

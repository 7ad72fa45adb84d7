"""The ``symsup`` command line.

  symsup synth --plant P.gen [...] --spec E.gen [...] [--method explicit|symbolic] [--json] [-o SUP.gen]
  symsup synth MODEL.cif [--json] [-o CONTROLLED.cif]
  symsup dot A.gen [-o A.dot]            symsup dot --plant ... --spec ... [-o S.dot]   (the supervisor, with Ψ)
  symsup demo [--json OUT]               symsup example [NAME [DIR]]   (write an example's files)
  symsup synth ... --minimal A.gen [...]      symsup explain --plant ... --spec ... --state q1.q2... --event e
  symsup synth MODEL.cif --minimal [NAME ...] symsup explain MODEL.cif --state p1=left,... --event e
  symsup synth --plant ... --spec ... --unobservable E1,E2 [--observation normal|relative] [--json] [-o S.gen]
  symsup sensors --plant ... --spec ... [--candidates E1,E2] [--costs E1=2.5,E2=1] [--max-tests N] [--json]

Exit status: 0 success (an empty supervisor is a success), 1 internal failure, 2 bad input
(``file:line: message``), 3 a resource budget ran out.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any
from collections.abc import Callable, Sequence

from symsup.errors import BudgetExceeded, InputError, SymsupError
from symsup.io.atomic import check_writable, write_text_atomic
from symsup.io.gen import read_problem as load_problem
from symsup.io.gen import read_gen, write_gen
from symsup.model.problem import Problem
from symsup.escet import (ESCET_FIXED_POINT_ORDERS, ESCET_STRATEGIES, check_edge_orders, escet_options,
                          escet_statistics)

ESCET_NAMES = ("forward_reach", "fixed_point_order", "exploration_strategy", "edge_granularity",
               "backward_edge_order", "forward_edge_order", "edge_order_duplicate_events", "state_req_invs",
               "bdd_simplify", "sup_name", "sup_namespace", "stats")

if TYPE_CHECKING:
    from symsup.cif.model import CifModel


_clock = time.perf_counter  # the command's own clock (the engines keep theirs)


def _stderr(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def engine_options(args: argparse.Namespace, progress: Callable[[str], None] | None) -> dict[str, Any]:
    """The engine options of ``synth``/``explain`` flags for ``symsup.synthesize`` (validated there);
    subcommands without engine flags use the defaults.  ``--max-nodes`` bounds live BDD nodes (symbolic) or
    enumerated states (explicit)."""
    def given(*names: str) -> dict[str, Any]:
        return {k: getattr(args, k) for k in names if getattr(args, k, None) is not None}
    if args.method == "explicit":
        options = given("time_limit")
        if getattr(args, "max_nodes", None) is not None:
            options["max_states"] = args.max_nodes
    else:
        options = given("backend", "order", "strategy", "fixpoint_order", "reorder", "max_nodes", "time_limit")
    return {**options, "progress": progress}


def _modular(args: argparse.Namespace) -> int:
    """``synth --method modular|multilevel``: :func:`symsup.modular.cli.run` on the ``.gen`` files; ``-o DIR``
    writes each local supervisor there."""
    if args.model:
        raise InputError(f"--method {args.method} takes .gen files (--plant/--spec), not a CIF model")
    if not args.plant:
        raise InputError("no plant given (use --plant P.gen ...)")
    if args.output == DEFAULT_OUTPUT:
        raise InputError(f"-o with --method {args.method} needs a directory for the local supervisors")
    from symsup.modular.cli import run
    return run(args.plant, args.spec or [], args.module_engine, args.scheduler, args.json, workers=args.workers,
               output_dir=args.output, time_limit=args.time_limit, multilevel=args.method == "multilevel")


def cmd_synth(args: argparse.Namespace) -> int:
    import symsup
    progress = None if args.quiet else _stderr
    t0 = _clock()
    if args.observation == "full" and args.unobservable is not None:
        raise InputError("--observation full observes every event: it takes no --unobservable")
    if args.observation not in (None, "full") or args.unobservable is not None:
        return _observed_synth(args, t0, progress, declared=frozenset())
    if args.plant and args.observation is None and not args.model:  # libFAUDES +o+ flags: partial observation
        declared = declared_unobservable(args.plant, args.spec or [])
        if declared:
            return _observed_synth(args, t0, progress, declared)
    escet = escet_options(args)
    if args.output == DEFAULT_OUTPUT:
        if not args.model:
            raise InputError("-o without a path names the default output MODEL.ctrlsys.cif: give a CIF model")
        from symsup.cif.writer import default_output
        args.output = str(default_output(args.model))
    elif args.output is None and args.model and (args.sup_name is not None or args.sup_namespace is not None):
        from symsup.cif.writer import default_output  # a supervisor name asks for the controlled system
        args.output = str(default_output(args.model))
    if args.method in ("modular", "multilevel"):
        return _modular(args)
    check_synth_output(args)
    model: CifModel | Problem
    if args.model:
        if args.plant or args.spec:
            raise InputError("give either a CIF model or --plant/--spec files, not both")
        from symsup.cif.minimal import load_model  # the model less its minimal_* automata (docs/explain.md)
        model, _ = load_model(args.model, args.minimal)
    elif args.plant:
        model = load_problem(args.plant, args.spec or [])
    else:
        raise InputError("no plant given (use --plant P.gen ... or a MODEL.cif)")
    check_edge_orders(args, model)
    options = engine_options(args, progress)
    sup = symsup.synthesize(model, method=args.method, **options)
    budgets = {k: v for k, v in options.items() if k in ("max_nodes", "time_limit")}
    if "time_limit" in budgets:  # the whole command within --time-limit: later work gets what is left
        budgets["time_limit"] = time_left(budgets["time_limit"], t0)
    result: dict[str, Any] = {"plant_states": symsup.synthesis.plant_states(model, **budgets),
                              **sup.summary(), "seconds": round(_clock() - t0, 6)}
    if args.minimal is not None:  # A ⊆ L(S/G)? (symsup.explain)
        from symsup.explain.command import cif_minimal_fields, minimal_fields
        result.update(cif_minimal_fields(args.model, model, sup, args.minimal) if not isinstance(model, Problem)
                      else minimal_fields(model, sup, args.minimal))  # not a Problem: args.model, a CIF model
    reduced = None
    if args.reduce:  # supervisor reduction (symsup.reduction, docs/reduction.md)
        from symsup.reduction import reduce
        from symsup.reduction.supreduce import DEFAULT_MAX_STATES
        if sup.method == "symbolic":  # the symbolic route: reduced guards (symsup.reduction.guards)
            from symsup.reduction.guards import reduced_guards, summary
            result.update(summary(*reduced_guards(sup)[1:]))
        if sup.method == "symbolic" and sup.controlled_states > DEFAULT_MAX_STATES:
            if args.output:
                raise InputError(f"{args.output}: the supervisor has {sup.controlled_states} states, too many to "
                                 f"enumerate for reduction (at most {DEFAULT_MAX_STATES}); the reduced guards are "
                                 "in guard_nodes")
            result.update({"reduced_states": None, "reduced_transitions": None, "reduce_seconds": None})
        else:
            limit = options.get("time_limit")
            reduced = reduce(sup, progress=progress, time_limit=None if limit is None else time_left(limit, t0),
                             name=Path(args.output).stem if args.output else "R")
            result.update(reduced.summary())
    if reduced is not None and args.output:
        write_gen(reduced.automaton, args.output)
    elif args.output:
        if not isinstance(model, Problem):  # args.model: a CIF model
            from symsup.cif import write_controlled
            name = write_controlled(model, sup, args.output, args.sup_name, args.sup_namespace)
            if name != (args.sup_name or "sup") and not args.quiet:
                _stderr(f"symsup: warning: supervisor automaton renamed to {name!r} (the name "
                        f"{args.sup_name or 'sup'!r} is taken)")
            result["output"] = args.output
            result["supervisor_name"] = name
        else:
            write_gen(sup.to_automaton(Path(args.output).stem), args.output)
    if escet:
        result["escet"] = escet
        if escet.get("stats"):
            result["escet_stats"] = escet_statistics(sup, escet["stats"], _clock() - t0)
    _report(result, args.json)
    return 0


DEFAULT_OUTPUT = "\0default"  # ``-o`` given without a path


def event_list(text: str) -> list[str]:
    """argparse type: comma-separated event names (``a,b``; blanks around names ignored; may be empty)."""
    names = [n.strip() for n in text.split(",")]
    if any(not n for n in names) and text.strip():
        raise argparse.ArgumentTypeError(f"expected event names separated by commas, got {text!r}")
    return [n for n in names if n]


def cost_list(text: str) -> dict[str, float]:
    """argparse type: ``E1=2.5,E2=1`` (finite costs >= 0)."""
    costs: dict[str, float] = {}
    for item in (i.strip() for i in text.split(",")):
        name, eq, value = item.partition("=")
        try:
            cost = float(value)
        except ValueError:
            cost = math.nan
        if not eq or not name.strip() or not (math.isfinite(cost) and cost >= 0):
            raise argparse.ArgumentTypeError(f"expected EVENT=COST pairs separated by commas (costs finite and "
                                             f">= 0), got {item!r}")
        if name.strip() in costs:
            raise argparse.ArgumentTypeError(f"event {name.strip()!r} has two costs")
        costs[name.strip()] = cost
    return costs


class _StoreGiven(argparse.Action):
    """``store``, and remember that the option was given (``args.<dest>_given``)."""

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace, values: Any,
                 option_string: str | None = None) -> None:
        setattr(namespace, self.dest, values)
        setattr(namespace, f"{self.dest}_given", True)


def declared_unobservable(plants: Sequence[str], specs: Sequence[str]) -> frozenset[str]:
    """The events the ``.gen`` files declare unobservable (libFAUDES ``+o+``; :func:`symsup.io.gen.read_unobservable`),
    in any of them."""
    from symsup.io.gen import read_unobservable
    return frozenset().union(*(read_unobservable(f) for f in [*plants, *specs]))


def observed_problem(args: argparse.Namespace) -> tuple[Problem, str]:
    """The plain-automata problem of ``--plant/--spec`` or of a CIF model (which must be one, see
    :mod:`symsup.io.plain`), and the files it came from."""
    if args.model:
        if args.plant or args.spec:
            raise InputError("give either a CIF model or --plant/--spec files, not both")
        from symsup.cif.minimal import load_model
        from symsup.io.plain import efa_problem
        model, _ = load_model(args.model, None)
        return efa_problem(model.efa, args.model), args.model
    if not args.plant:
        raise InputError("no plant given (use --plant P.gen ... or a MODEL.cif)")
    return load_problem(args.plant, args.spec or []), ", ".join([*args.plant, *(args.spec or [])])


def _observed_synth(args: argparse.Namespace, t0: float, progress: Callable[[str], None] | None,
                    declared: frozenset[str]) -> int:
    """``synth`` under partial observation (:func:`symsup.observation.supervise`, explicit): Σuo is
    ``--unobservable`` together with the events the ``.gen`` files declare unobservable; ``-o`` writes the
    supervisor over the observations (``.gen``)."""
    from symsup.observation import is_normal, is_observable, supervise
    why = ("--unobservable/--observation" if not declared
           else f"the .gen files declare {', '.join(sorted(declared))} unobservable, libFAUDES +o+")
    hint = "" if not declared else "; --observation full ignores the +o+ flags"
    if getattr(args, "method_given", False) and args.method != "explicit":
        raise InputError(f"partial observation ({why}) is synthesized by the explicit engine only: use --method "
                         f"explicit, not {args.method}{hint}")
    unsupported = [flag for flag, given in (("--reduce", args.reduce), ("--minimal", args.minimal is not None),
                                            ("--reorder", args.reorder))
                   if given]
    unsupported += ["--" + k.replace("_", "-") for k in ESCET_NAMES if getattr(args, k, None) is not None]
    if unsupported:
        raise InputError(f"{unsupported[0]} does not apply to partial observation ({why}){hint}")
    if args.output == DEFAULT_OUTPUT:
        raise InputError("-o without a path names a controlled CIF system; under partial observation -o writes "
                         "the supervisor: give a .gen path")
    if args.output is not None:
        if not args.output:
            raise InputError("-o: the output path is empty")
        check_writable(args.output)
        if not args.output.endswith(".gen"):
            raise InputError(f"{args.output}: under partial observation, -o writes the supervisor as .gen")
    problem, files = observed_problem(args)
    if not args.model and not declared:
        declared = declared_unobservable(args.plant, args.spec or [])
    hidden = sorted(set(args.unobservable or ()) | declared, key=lambda n: problem.event_index.get(n, -1))
    observation = args.observation or "normal"
    limit = args.time_limit
    try:
        sup = supervise(problem, hidden, observation, max_states=args.max_nodes, time_limit=limit,
                        progress=progress)
    except InputError as exc:
        raise exc.located(files) from None
    import symsup
    budgets: dict[str, Any] = {}
    if args.max_nodes is not None:
        budgets["max_states"] = args.max_nodes
    if limit is not None:
        budgets["time_limit"] = time_left(limit, t0)
    summary = sup.summary()
    result: dict[str, Any] = {"plant_states": symsup.synthesis.plant_states(problem, method="explicit", **budgets),
                              "method": "explicit", "controlled_states": summary["controlled_states"],
                              "controlled_transitions": summary["controlled_transitions"],
                              "empty": summary["empty"], "observation": observation,
                              "observable_events": summary["observable_events"],
                              "unobservable_events": summary["unobservable_events"],
                              "supervisor_states": summary["supervisor_states"],
                              "completed_product_states": summary["product_states"],  # G ‖ Ē, not G ‖ E
                              "iterations": {observation: summary["iterations"]}}
    s = sup.to_automaton(Path(args.output).stem if args.output else "S")
    closed = None if sup.empty else Problem(problem.plants, [s])
    result["normal"] = None if closed is None else is_normal(closed, hidden)
    result["observable"] = None if closed is None else is_observable(closed, hidden)
    if args.output:
        write_gen(s, args.output)
        result["output"] = args.output
    result["seconds"] = round(_clock() - t0, 6)
    _report(result, args.json)
    return 0


def cmd_sensors(args: argparse.Namespace) -> int:
    """``sensors``: the minimal sets of events to observe that keep supC (:func:`symsup.observation.sensors.
    select_sensors`)."""
    from symsup.observation.sensors import select_sensors
    problem, files = observed_problem(args)
    costs = args.costs or {}
    candidates = args.candidates
    named = set(costs) - set(problem.event_index)
    if named:
        raise InputError(f"--costs: events that no plant has: {', '.join(sorted(named))}", files)
    pool = set(candidates) if candidates is not None else {e.name for e in problem.events if not e.controllable}
    stray = sorted(set(costs) - pool)
    if stray:
        raise InputError(f"--costs: events that are not sensor candidates: {', '.join(stray)}", files)
    try:
        report = select_sensors(problem, candidates, costs, max_tests=args.max_tests)
    except InputError as exc:
        raise exc.located(files) from None
    result = report.as_json()
    if args.json:
        print(json.dumps(result))
        return 0
    print(f"candidates         {', '.join(report.candidates) or '(none)'}")
    print(f"supervisor_states  {report.supervisor_states}")
    print(f"tests              {report.tests} ({'exhaustive' if report.exhaustive else 'stopped at --max-tests'})")
    rows = [(f"{c.cost:g}", ", ".join(c.observed) or "(none)", ", ".join(c.unobserved) or "(none)")
            for c in report.choices]
    if not rows:
        print("no sensor set found")
        return 0
    head = ("cost", "sensors", "unobserved")
    widths = [max(len(r[i]) for r in [head, *rows]) for i in range(3)]
    for r in [head, *rows]:
        print("  ".join(v.ljust(w) for v, w in zip(r, widths)).rstrip())
    return 0


def check_synth_output(args: argparse.Namespace) -> None:
    """Before any work: ``-o`` names a writable file whose suffix is the format ``synth`` writes there (the
    reduced supervisor and the supervisor of a ``.gen`` problem: ``.gen``; the controlled system of a CIF
    model: ``.cif``)."""
    if args.output is None:
        return
    if not args.output:
        raise InputError("-o: the output path is empty")
    if args.reduce:
        wanted, what = ".gen", "with --reduce, -o writes the reduced supervisor as .gen"
    elif args.model:
        wanted, what = ".cif", "for a CIF model, -o writes the controlled system as CIF (.cif)"
    else:
        wanted, what = ".gen", "for --plant/--spec, -o writes the supervisor as .gen"
    check_writable(args.output)
    if not args.output.endswith(wanted):
        raise InputError(f"{args.output}: {what}")


def time_left(limit: float, t0: float) -> float:
    """Seconds left of ``limit`` since ``t0``; :class:`BudgetExceeded` when none are."""
    left = limit - (_clock() - t0)
    if left <= 0:
        raise BudgetExceeded(f"time limit of {limit:g} s exceeded")
    return left


def positive_int(text: str) -> int:
    """argparse type: an integer > 0."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if value <= 0:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}")
    return value


def positive_seconds(text: str) -> float:
    """argparse type: a finite number of seconds > 0 (not nan, not inf)."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"expected a positive finite number of seconds, got {text!r}")
    return value


def _report(result: dict[str, Any], as_json: bool) -> None:
    if as_json:
        print(json.dumps(result, default=str))
        return
    width = max(len(k) for k in result)
    for k, v in result.items():
        print(f"{k:<{width}}  {v}")


def cmd_dot(args: argparse.Namespace) -> int:
    from symsup.io.dot import automaton_to_dot, supervisor_to_dot
    if args.output is not None:
        check_writable(args.output)  # before the work
    if args.automaton:
        text = automaton_to_dot(read_gen(args.automaton))
    elif args.plant:
        from symsup.explicit import synthesize
        text = supervisor_to_dot(synthesize(load_problem(args.plant, args.spec or [])))
    else:
        raise InputError("give an automaton A.gen or --plant/--spec files")
    if args.output:
        write_text_atomic(args.output, text)
    else:
        sys.stdout.write(text)
    return 0



def cmd_explain(args: argparse.Namespace) -> int:
    from symsup.explain.command import run
    import symsup
    return run(args, load_problem,
               lambda model, a: symsup.synthesize(model, method=a.method,
                                                  **engine_options(a, None if a.quiet else _stderr)))


def cmd_example(args: argparse.Namespace) -> int:
    from symsup.examples.catalogue import EXAMPLES, write_example
    if args.name is None:
        width = max(map(len, EXAMPLES))
        for name, (what, _) in EXAMPLES.items():
            print(f"{name:<{width}}  {what}")
        return 0
    for path in write_example(args.name, args.directory):
        print(path)
    return 0


def cmd_demo(args: argparse.Namespace) -> int:
    from symsup.demo import run
    return run(args)


def build_parser() -> argparse.ArgumentParser:
    """The ``symsup`` parser: every option's default in ``--help``, enumerated options as ``choices``."""
    from symsup import __version__
    from symsup.symbolic.backend import BACKENDS
    from symsup.symbolic.fixpoints import DEFAULT_FIXPOINT_ORDER, DEFAULT_STRATEGY, FIXPOINT_ORDERS, STRATEGIES
    from symsup.symbolic.ordering import DEFAULT_ORDER, ORDERS

    class Formatter(argparse.ArgumentDefaultsHelpFormatter):
        """``(default: ...)`` after each option's help, except where there is none (``None``: not given)."""

        def _get_help_string(self, action: argparse.Action) -> str | None:
            return action.help if action.default is None else super()._get_help_string(action)

    fmt: dict[str, Any] = {"formatter_class": Formatter}
    p = argparse.ArgumentParser(prog="symsup", description="Supervisory control synthesis (Ramadge–Wonham), "
                                "explicit and BDD-based symbolic, with a JAX simulator.", **fmt)
    p.add_argument("--version", action="version", version=f"symsup {__version__}")
    sub = p.add_subparsers(dest="command", required=True)

    s = sub.add_parser("synth", help="synthesize supC(E, G)", **fmt)
    s.add_argument("model", nargs="?", help="a CIF model (instead of --plant/--spec)")
    s.add_argument("--plant", nargs="+", metavar="P.gen", help="plant components (.gen)")
    s.add_argument("--spec", nargs="+", metavar="E.gen", help="specification components (.gen)")
    s.add_argument("--method", choices=("explicit", "symbolic", "modular", "multilevel"), default="symbolic",
                   action=_StoreGiven,
                   help="synthesis engine; modular: one supervisor per specification over its local plant, "
                   "multilevel: one per node of a clustered tree, both with a nonconflict check (.gen "
                   "--plant/--spec input; docs/modular.md)")
    s.add_argument("--module-engine", choices=("symbolic", "explicit"), default="symbolic",
                   help="the engine of each local synthesis (--method modular|multilevel)")
    s.add_argument("--scheduler", metavar="ADDRESS", help="a Dask scheduler for the local syntheses (--method "
                   "modular|multilevel; default: a local cluster, one worker per core)")
    s.add_argument("--workers", type=positive_int, help="local Dask workers (--method modular|multilevel; 1: one "
                   "after the other, no Dask)")
    s.add_argument("--backend", choices=tuple(BACKENDS), default="cudd", help="BDD package (symbolic)")
    s.add_argument("--order", choices=ORDERS, default=DEFAULT_ORDER, help="static BDD variable order (symbolic)")
    s.add_argument("--strategy", choices=STRATEGIES, default=DEFAULT_STRATEGY,
                   help="reachability exploration (symbolic)")
    s.add_argument("--fixpoint-order", choices=FIXPOINT_ORDERS, default=DEFAULT_FIXPOINT_ORDER,
                   help="the supC phases (symbolic; without a trailing 'reach' the count is of every controllable "
                   "nonblocking state, reachable or not, as ESCET's default; docs/options.md)")
    s.add_argument("--reorder", action="store_true", help="enable CUDD's dynamic sifting")
    s.add_argument("--max-nodes", type=positive_int,
                   help="live BDD node budget, none if not given (exit 3 when exceeded)")
    s.add_argument("--time-limit", type=positive_seconds, help="time budget in seconds, none if not given (exit 3 when "
                   "exceeded)")
    s.add_argument("--json", action="store_true", help="print one JSON object")
    s.add_argument("-o", "--output", nargs="?", const=DEFAULT_OUTPUT,
                   help="write the supervisor (.gen, or .cif for a CIF model: the controlled system); -o without "
                   "a path: MODEL.ctrlsys.cif")
    s.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    s.add_argument("--reduce", action="store_true", help="also reduce the supervisor (Su & Wonham): R with "
                   "L(R) ∩ L(G) = L(S/G), Lm(R) ∩ Lm(G) = Lm(S/G); -o then writes R (.gen)")
    s.add_argument("--minimal", nargs="*", metavar="A.gen", help="minimal behaviour A: check A ⊆ L(S/G) "
                   "(CIF: the model's minimal_* automata, or the automata NAME ...)")
    o = s.add_argument_group("partial observation (explicit engine; symsup.observation)")
    o.add_argument("--unobservable", type=event_list, action="extend", metavar="E1,E2,...",
                   help="events the supervisor does not observe (added to those the .gen files declare "
                   "unobservable, libFAUDES +o+); -o then writes the supervisor over the observations")
    o.add_argument("--observation", choices=("normal", "relative", "full"),
                   help="the supervisor under partial observation: supremal controllable normal (normal, the "
                   "default under partial observation) or relatively observable (relative); full: every event "
                   "observed, +o+ flags ignored")
    e = s.add_argument_group("ESCET cifdatasynth options (docs/cif.md)")
    e.add_argument("--forward-reach", metavar="on|off", help="forward reachability (ESCET; off: the count is of "
                   "every controllable nonblocking state); not given: as --fixpoint-order says")
    e.add_argument("--fixed-point-order", choices=ESCET_FIXED_POINT_ORDERS,
                   help="ESCET's order of the fixed-point computations (reach only with --forward-reach on)")
    e.add_argument("--exploration-strategy", choices=tuple(ESCET_STRATEGIES),
                   help="ESCET's exploration strategy (chaining-*: our chaining, saturation: ours)")
    e.add_argument("--edge-granularity", choices=("per-edge", "per-event"),
                   help="accepted; symsup's relations are per event (clustered), the result is the same")
    e.add_argument("--backward-edge-order", metavar="ORDER", help="accepted and checked; no effect (saturation "
                   "orders the clusters by BDD level)")
    e.add_argument("--forward-edge-order", metavar="ORDER", help="accepted and checked; no effect")
    e.add_argument("--edge-order-duplicate-events", choices=("allowed", "disallowed"),
                   help="whether a custom edge order may name an event twice")
    e.add_argument("--state-req-invs", choices=("all-ctrl-beh", "per-edge"),
                   help="accepted; state requirement invariants are enforced on the controlled behaviour")
    e.add_argument("--bdd-simplify", metavar="LIST", help="ESCET's guard simplifications (checked; the written "
                   "guards are simplified on the states where the plant enables the event)")
    e.add_argument("--sup-name", metavar="NAME", help="name of the supervisor automaton (default sup); implies "
                   "an output")
    e.add_argument("--sup-namespace", metavar="NS", help="put the controlled system in groups NS (a.b); implies "
                   "an output")
    e.add_argument("--stats", metavar="LIST", help="ESCET statistics to report (ctrl-sys-states, "
                   "bdd-perf-max-nodes, bdd-perf-cache, timing, max-memory; the others are accepted): JSON key "
                   "escet_stats, else printed")
    s.set_defaults(func=cmd_synth, method_given=False)

    so = sub.add_parser("sensors", help="the minimal sets of events to observe so that supC stays achievable",
                        **fmt)
    so.add_argument("model", nargs="?", help="a CIF model of plain automata (instead of --plant/--spec)")
    so.add_argument("--plant", nargs="+", metavar="P.gen", help="plant components (.gen)")
    so.add_argument("--spec", nargs="+", metavar="E.gen", help="specification components (.gen)")
    so.add_argument("--candidates", type=event_list, metavar="E1,E2,...",
                    help="the events that may go without a sensor (default: the uncontrollable ones); the other "
                    "events are always observed")
    so.add_argument("--costs", type=cost_list, metavar="E1=2.5,E2=1", help="sensor cost per candidate (default 1)")
    so.add_argument("--max-tests", type=positive_int, default=4096,
                    help="observability tests before the search stops (then not exhaustive)")
    so.add_argument("--json", action="store_true", help="print one JSON object")
    so.set_defaults(func=cmd_sensors)

    x = sub.add_parser("explain", help="why an event is disabled, why A ⊄ L(S/G), why G ‖ E blocks", **fmt)
    from symsup.explain.command import add_arguments
    add_arguments(x)
    x.set_defaults(func=cmd_explain)

    d = sub.add_parser("dot", help="Graphviz drawing of an automaton or of a synthesized supervisor", **fmt)
    d.add_argument("automaton", nargs="?", help="an automaton (.gen)")
    d.add_argument("--plant", nargs="+", metavar="P.gen", help="plant components (.gen): draw their supervisor")
    d.add_argument("--spec", nargs="+", metavar="E.gen", help="specification components (.gen)")
    d.add_argument("-o", "--output", help="output .dot file (default: stdout)")
    d.set_defaults(func=cmd_dot)

    from symsup.examples.catalogue import EXAMPLES
    ex = sub.add_parser("example", help="write an example model's files (without NAME: list the examples)", **fmt)
    ex.add_argument("name", nargs="?", choices=tuple(EXAMPLES), metavar="NAME",
                    help=f"the example: {', '.join(EXAMPLES)}")
    ex.add_argument("directory", nargs="?", default=".", help="where to write its files (created if missing)")
    ex.set_defaults(func=cmd_example)

    m = sub.add_parser("demo", help="the seed's manipulation example (N fingers lift and turn an object), end to end",
                      **fmt)
    from symsup.demo import add_arguments as add_demo_arguments
    add_demo_arguments(m)
    m.set_defaults(func=cmd_demo)
    return p

def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except SymsupError as exc:
        _stderr(f"symsup: {exc}" if not isinstance(exc, InputError) else str(exc))
        return exc.exit_status
    except KeyboardInterrupt:
        _stderr("symsup: interrupted")
        return 130
    except MemoryError:
        _stderr("symsup: out of memory")
        return 3
    except Exception as exc:  # an internal failure: one line, no traceback (SYMSUP_DEBUG=1 shows it)
        import os
        if os.environ.get("SYMSUP_DEBUG"):
            raise
        _stderr(f"symsup: internal error: {type(exc).__name__}: {exc}")
        return 1


if __name__ == "__main__":
    sys.exit(main())

"""The command-line side of explanations: ``symsup explain`` and ``symsup synth --minimal``.

  symsup explain --plant P.gen ... --spec E.gen ... --state q1.q2... --event e [--json] [--dot OUT.dot]
  symsup explain --plant ... --spec ... --blocking            (a deadlock / livelock witness of G ‖ E)
  symsup explain --plant ... --spec ...                       (for an empty supervisor: why x0 was removed)
  symsup explain MODEL.cif --state p1=left,p2=neither,... --event p1.take_right   (CIF: see symsup.explain.cif)
  symsup explain MODEL.cif --minimal [NAME ...]               (A: the automata minimal_* or NAME ... of the model)
"""
from __future__ import annotations

import argparse
import json
import sys
from typing import Any
from collections.abc import Callable, Sequence

from symsup.errors import InputError
from symsup.explain import Explainer, why_blocking
from symsup.explain.render import explanation_text, minimal_text, trace_dot
from symsup.explain.result import Trace
from symsup.io.atomic import check_writable, write_text_atomic
from symsup.io.gen import read_gen
from symsup.model.problem import Problem
from symsup.supervisor import Supervisor


def read_minimal(problem: Problem, paths: Sequence[str]) -> list:
    """The automata of A from ``.gen`` files (plain Generators take the plant's controllability)."""
    flags = {e.name: e.controllable for e in problem.events}
    return [read_gen(p, controllability=flags) for p in paths]


def minimal_fields(problem: Problem, supervisor: Supervisor, paths: Sequence[str]) -> dict[str, Any]:
    """``minimal_admitted``, ``counterexample`` and ``reason`` for ``symsup synth --minimal``."""
    automata = read_minimal(problem, paths)
    try:
        res = Explainer(problem, supervisor).check_minimal(automata)
    except InputError as exc:
        raise exc.located(", ".join(paths)) from None
    return {"minimal_admitted": res.admitted,
            "counterexample": None if res.counterexample is None else list(res.counterexample),
            "reason": res.reason}


def cif_minimal_fields(path: str, model, supervisor, names: Sequence[str]) -> dict[str, Any]:
    """``synth MODEL.cif --minimal [NAME ...]``: the fields of :func:`minimal_fields` for a CIF model whose
    minimal-behaviour automata were taken out by :func:`symsup.cif.minimal.load_model`."""
    from symsup.cif.minimal import load_model
    from symsup.explain.cif import CifExplainer
    _, automata = load_model(path, names)
    res = CifExplainer(model, supervisor).check_minimal(automata)
    return {"minimal_admitted": res.admitted,
            "counterexample": None if res.counterexample is None else list(res.counterexample),
            "reason": res.reason}


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("model", nargs="?", help="a CIF model (instead of --plant/--spec)")
    p.add_argument("--plant", nargs="+", metavar="P.gen", help="plant components (.gen)")
    p.add_argument("--spec", nargs="+", metavar="E.gen", help="specification components (.gen)")
    p.add_argument("--method", choices=("explicit", "symbolic"), default="symbolic", help="synthesis engine")
    p.add_argument("--state", help="a state of S/G: q1.q2... (one name per component) or C1=q1,C2=q2,...; "
                   "CIF: name=value,... (automaton=location, variable=value; enough to pick one state)")
    p.add_argument("--event", help="the controllable event to explain")
    p.add_argument("--blocking", action="store_true", help="explain why G ‖ E is blocking")
    p.add_argument("--minimal", nargs="*", metavar="A.gen", help="check A ⊆ L(S/G) and explain the answer "
                   "(CIF: no files; the model's minimal_* automata, or the automata NAME ...)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--dot", metavar="OUT.dot", help="draw the witness run through the components")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")


def _progress(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def run(args: argparse.Namespace, load_problem, synthesize) -> int:
    """``symsup explain``; ``load_problem(plants, specs)`` and ``synthesize(problem, args)`` come from the CLI."""
    if args.dot is not None:
        check_writable(args.dot)  # before the work
    if args.model:
        if args.plant or args.spec:
            raise InputError("give either a CIF model or --plant/--spec files, not both")
        return run_cif(args)
    if args.minimal is not None and not args.minimal:
        raise InputError("--minimal needs A.gen files for --plant/--spec problems")
    if not args.plant:
        raise InputError("no plant given (use --plant P.gen ...)")
    problem = load_problem(args.plant, args.spec or [])
    trace: Trace | None
    if args.blocking:
        ex = why_blocking(problem)
        data, text, trace = ex.to_dict(), explanation_text(ex, problem), ex.trace
    else:
        sup = synthesize(problem, args)
        explainer = Explainer(problem, sup)
        if args.minimal:
            res = explainer.check_minimal(read_minimal(problem, args.minimal))
            data, text, trace = res.to_dict(), minimal_text(res, problem), res.trace
        else:
            if not sup.empty and (args.state is None or args.event is None):
                raise InputError("give --state and --event (or --blocking, or --minimal A.gen)")
            ex = explainer.why_disabled(args.state, args.event)
            data, text, trace = ex.to_dict(), explanation_text(ex, problem), ex.trace
    return _answer(args, data, text, trace, lambda t: trace_dot(t, problem))


def run_cif(args: argparse.Namespace) -> int:
    """``symsup explain MODEL.cif ...``: the same questions on the model's enumerated state graph."""
    import symsup
    from symsup.cif.minimal import load_model
    from symsup.explain.cif import CifExplainer, CifSystem, why_blocking_cif
    from symsup.explain.render import run_dot
    model, automata = load_model(args.model, args.minimal)
    system = CifSystem(model)
    trace: Trace | None
    if args.blocking:
        ex = why_blocking_cif(system)
        data, text, trace = ex.to_dict(), explanation_text(ex, system), ex.trace
    else:
        sup = symsup.synthesize(model, method=args.method, progress=None if args.quiet else _progress)
        explainer = CifExplainer(model, sup, system)
        if args.minimal is not None:
            res = explainer.check_minimal(automata)
            data, text, trace = res.to_dict(), minimal_text(res, system), res.trace
        else:
            if not sup.empty and (args.state is None or args.event is None):
                raise InputError("give --state and --event (or --blocking, or --minimal)")
            ex = explainer.why_disabled(args.state, args.event)
            data, text, trace = ex.to_dict(), explanation_text(ex, system), ex.trace
    return _answer(args, data, text, trace,
                   lambda t: run_dot(t, {e.name: e.controllable for e in system.events}))


def _answer(args: argparse.Namespace, data: dict, text: str, trace: Trace | None,
            draw: Callable[[Trace], str]) -> int:
    """Print the answer (JSON or text) and, with ``--dot``, draw its run."""
    if args.dot:
        if trace is None:
            raise InputError("there is no run to draw")
        write_text_atomic(args.dot, draw(trace))
    sys.stdout.write(json.dumps(data) + "\n" if args.json else text)
    return 0

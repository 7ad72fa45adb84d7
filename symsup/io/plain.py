"""A loaded CIF model as a plain-automata :class:`~symsup.model.problem.Problem`, where it is one.

The engines that work on plain automata only (partial observation, :mod:`symsup.observation`) take a CIF model
whose every automaton is a ``plant`` or a ``requirement`` location automaton without data: no discrete or input
variables, no guards, updates, monitors, channels or invariants, and initial and marked predicates that each
speak of one automaton's location (as ``initial;`` and ``marked;`` in locations give). Plants become the
problem's plants and requirements its specifications, locations its states (a single nameless location is
``*``), each with the events of its alphabet. Anything else is an :class:`InputError` that says what is in the
way. Events that no automaton's alphabet holds are left out (no plant has them).
"""
from __future__ import annotations

from collections.abc import Callable

import numpy as np

from symsup.errors import InputError
from symsup.model.automaton import Automaton, Event
from symsup.model.efa import Const, Efa, Expr, support
from symsup.model.problem import Problem


def efa_problem(efa: Efa, file: str | None = None) -> Problem:
    """``efa`` as a :class:`Problem` (see the module docstring); :class:`InputError` naming ``file`` if it is
    not a plain-automata model."""
    def refuse(why: str) -> InputError:
        return InputError(f"not a plain-automata model ({why}); partial observation takes plain plant and "
                          "requirement automata only", file)

    if efa.plant_invariants or efa.requirement_invariants or efa.plant_needs or efa.requirement_needs:
        raise refuse("it has invariants")
    for v in efa.variables:
        if v.kind != "loc":
            raise refuse(f"{v.kind} variable {v.name!r}")
    owner = {a.loc_var: i for i, a in enumerate(efa.automata) if a.loc_var is not None}
    for a in efa.automata:
        if a.kind not in ("plant", "requirement"):
            raise refuse(f"{a.kind} automaton {a.name!r}")
        if a.monitors:
            raise refuse(f"automaton {a.name!r} monitors events")
        for e in a.edges:
            if e.updates or e.havoc is not None or not (isinstance(e.guard, Const) and e.guard.value):
                raise refuse(f"automaton {a.name!r} has a guarded or updating edge on {efa.events[e.event][0]!r}")
    initial = _per_automaton(efa, efa.initial, owner, "initial", refuse)
    marked = _per_automaton(efa, efa.marked, owner, "marked", refuse)
    plants: list[Automaton] = []
    specs: list[Automaton] = []
    for i, a in enumerate(efa.automata):
        locations = tuple(n if n is not None else "*" for n in a.locations)
        starts = np.flatnonzero(initial[i])
        if len(starts) != 1:
            raise refuse(f"automaton {a.name!r} has {len(starts)} initial locations")
        events = sorted(a.alphabet)
        local = {e: k for k, e in enumerate(events)}
        triples = sorted({(e.source, local[e.event], e.target) for e in a.edges})
        try:
            automaton = Automaton(a.name, tuple(Event(*efa.events[e]) for e in events), locations, int(starts[0]),
                                  frozenset(np.flatnonzero(marked[i]).tolist()), tuple(triples))
        except InputError as exc:
            raise InputError(f"automaton {a.name!r}: {exc.message}", file) from None
        (plants if a.kind == "plant" else specs).append(automaton)
    try:
        return Problem(plants, specs)
    except InputError as exc:
        raise exc.located(file) from None


def _per_automaton(efa: Efa, conjuncts: list[Expr], owner: dict[int, int], what: str,
                   refuse: Callable[[str], InputError]) -> list[np.ndarray]:
    """Per automaton, the locations where every conjunct of ``conjuncts`` that reads its location holds; a
    conjunct that reads no variable and is false clears every location of the first automaton (nothing is
    initial, or marked)."""
    from symsup.explicit.evaluate import evaluate, value_rows  # noqa: PLC0415 — the explicit engine on use
    num_vars = len(efa.variables)
    holds = [np.ones(len(a.locations), dtype=bool) for a in efa.automata]
    for c in conjuncts:
        read = support(c)
        if not read:
            if not evaluate(c, np.zeros((1, max(num_vars, 1)), dtype=np.int64))[0]:
                holds[0][:] = False
            continue
        if len(read) > 1:
            names = ", ".join(sorted(efa.variables[v].name for v in read))
            raise refuse(f"an {what} predicate over several automata: {names}")
        (v,) = read
        a = owner[v]
        var = efa.variables[v]
        rows = value_rows(num_vars, v, np.arange(var.low, var.high + 1))
        holds[a] &= evaluate(c, rows) != 0
    return holds

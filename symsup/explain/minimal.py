"""The other half of the control problem: is A ⊆ L(S/G) for the supremal supervisor S?

A is the closed language of A = A_1 ‖ … ‖ A_k (strings over the union of their alphabets, which must be
plant events; no self loops are added: an event outside Σ_A does not occur in A).  Since L(S/G) is prefix
closed, A ⊆ L(S/G) iff no s ∈ L(A) leaves L(S/G); a shortest such s = tσ is found by breadth-first search over
pairs (state of A, state of S/G) with events in Σ order, so both engines give the same string.  Because supC
contains every controllable nonblocking sublanguage of E, A ⊄ L(S/G) means the problem A ⊆ L(S/G) ⊆ E has
no nonblocking solution.
"""
from __future__ import annotations

from collections import deque
from collections.abc import Sequence

from symsup.errors import InputError
from symsup.explain.disabled import removal
from symsup.explain.paths import Regions
from symsup.explain.result import MinimalResult, Trace
from symsup.explain.system import State, System
from symsup.explicit.product import synchronous_product
from symsup.model.automaton import Automaton


def minimal_product(system: System, minimal: Sequence[Automaton]) -> Automaton:
    """A_1 ‖ … ‖ A_k, checked to use plant events only."""
    if not minimal:
        raise InputError("no automaton of the minimal behaviour A given")
    for a in minimal:
        extra = sorted(e.name for e in a.events if e.name not in system.event_index)
        if extra:
            raise InputError(f"minimal behaviour {a.name!r} uses events that no plant has: {', '.join(extra)}")
    return minimal[0] if len(minimal) == 1 else synchronous_product(minimal, "A")


def check_minimal(system: System, regions: Regions, empty: bool,
                  minimal: Sequence[Automaton]) -> MinimalResult:
    """A ⊆ L(S/G)?  If not, a shortest s ∈ A ∖ L(S/G) and why S/G forbids its last event."""
    a = minimal_product(system, minimal)
    x0 = system.initial
    assert x0 is not None  # the CIF explainer asks for exactly one initial state first
    if empty:
        why = removal(system, regions, x0)
        return MinimalResult(False, (), "supC is empty, so no nonblocking supervisor exists and even ε is not "
                             "admitted: the initial state must be removed because " + why.summary, "empty",
                             system.trace(x0, []), why)
    table = a.table()
    moves = sorted((system.event(ev.name), k) for k, ev in enumerate(a.events))
    start = (a.initial, x0)
    parent: dict[tuple[int, State], tuple[tuple[int, State], int] | None] = {start: None}
    queue = deque([start])
    while queue:
        node = queue.popleft()
        ka, q = node
        for e, k in moves:
            nxt = int(table[ka, k])
            if nxt < 0:
                continue
            plants, specs = system.plant_blockers(q, e), system.spec_blockers(q, e)
            y = None if plants or specs else system.step(q, e)
            if y is not None and regions.in_supervisor(y):
                if (nxt, y) not in parent:
                    parent[(nxt, y)] = (node, e)
                    queue.append((nxt, y))
                continue
            return _counterexample(system, regions, parent, node, e, plants, specs, y, len(parent))
    return MinimalResult(True, None, "A ⊆ L(S/G): the supremal supervisor admits every string of A", None,
                         stats={"pairs": len(parent)})


def _counterexample(system: System, regions: Regions, parent: dict, node: tuple[int, State], e: int,
                    plants: list[str], specs: list[str], y: State | None, explored: int) -> MinimalResult:
    steps: list[tuple[int, State]] = []
    cur = node
    while parent[cur] is not None:
        prev, ev = parent[cur]
        steps.append((ev, cur[1]))
        cur = prev
    steps.reverse()
    q = node[1]
    x0 = system.initial
    assert x0 is not None  # (check_minimal)
    run = system.trace(x0, steps + ([(e, y)] if y is not None else []))
    event = system.events[e].name
    word = tuple(system.events[ev].name for ev, _ in steps) + (event,)
    after = f"after {' '.join(word[:-1])}" if len(word) > 1 else "initially"
    stats = {"pairs": explored}
    if plants:
        return MinimalResult(False, word, f"{after}, A allows {event} but the plant cannot do it at "
                             f"{system.label(q)} ({', '.join(plants)} has no {event} transition): A ⊄ L(G)",
                             "plant", run, stats=stats)
    if specs:
        return MinimalResult(False, word, f"{after}, A allows {event} but {' and '.join(specs)} "
                             f"forbid{'s' if len(specs) == 1 else ''} it at {system.label(q)}: A ⊄ E",
                             "specification", run, stats=stats)
    assert y is not None  # neither the plant nor a specification blocks the event: it has a successor
    why = removal(system, regions, y)
    assert why.trace is not None  # removal always gives its path
    trace = Trace(run.events + why.trace.events, run.states + why.trace.states[1:])
    return MinimalResult(False, word, f"{after}, the supervisor must disable {event} because, after it, "
                         + why.summary, "disabled", trace, why, stats=stats)

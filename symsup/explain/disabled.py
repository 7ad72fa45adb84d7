"""Why Ψ(σ, q) = 0: the shortest uncontrollable continuation from δ(σ, q) that supC must avoid.

For q ∈ X and σ ∈ Σc with δ(σ, q) = y defined in G ‖ E but y ∉ X, y is outside the fixpoint C and (see
:mod:`symsup.explain.explicit`) has an uncontrollable path into D_viol or D_block.  The answer prefers a
violation (shortest path to a state where the plant enables some σ_u ∈ Σu that a specification forbids) and
otherwise gives the shortest path to a state from which no marked state is reachable inside C.  When supC is
empty the same question is asked of x0.
"""
from __future__ import annotations

from collections.abc import Sequence
from functools import partial

from symsup.errors import InputError, SymsupError
from symsup.explain.paths import Regions, descend
from symsup.explain.result import Explanation, Trace
from symsup.explain.system import ProductSystem, State, System


def removal(system: System, regions: Regions, q: State) -> Explanation:
    """Why q ∉ C: a shortest uncontrollable path from q into D_viol, else into D_block."""
    for target in ("violation", "blocking"):
        if regions.depth(target, q) is not None:
            steps = descend(system, q, partial(regions.depth, target))
            break
    else:  # pragma: no cover - every state outside C reaches D_viol or D_block (module docstring)
        raise AssertionError(f"state {system.label(q)} is in supC's fixpoint")
    trace = system.trace(q, steps)
    end = steps[-1][1] if steps else q
    via = (f"the uncontrollable events {' '.join(trace.events)} can follow (no supervisor can stop them), "
           f"reaching {system.label(end)}; there " if steps else "")
    if target == "violation":
        event, specs = system.violations(end)[0]
        if event is None:  # CIF: a requirement state invariant does not hold at ``end``
            summary = (f"from {system.label(q)}, {via or 'at that state '}the requirement invariant "
                       f"{' and '.join(specs)} does not hold")
        else:
            summary = (f"from {system.label(q)}, {via}the plant can do the uncontrollable event {event}, which "
                       f"{' and '.join(specs)} forbid{'s' if len(specs) == 1 else ''}")
        return Explanation("violation", summary, trace, 0, violation={"event": event, "specifications": specs})
    absent = not regions.coreachable(end)
    summary = (f"from {system.label(q)}, {via or 'at that state '}no marked state can be reached "
               + ("at all" if absent else "without passing through states the supervisor must avoid"))
    return Explanation("blocking", summary, trace, 0, unreachable_marking=absent)


def why_removed(system: System, regions: Regions, state: str | Sequence[int]) -> Explanation:
    """Why a product state of G ‖ E is not a state of S/G (``state``: ``q1.q2...`` or an index tuple)."""
    q = parse_state(system, state)
    if regions.in_fixpoint(q):
        return Explanation("unreachable" if not regions.in_supervisor(q) else "enabled",
                           f"{system.label(q)} is " + ("a state of S/G" if regions.in_supervisor(q) else
                                                      "allowed by supC but not reachable under supervision"),
                           system.trace(q, []))
    return removal(system, regions, q)


def why_disabled(system: System, regions: Regions, empty: bool, state: str | Sequence[int] | None,
                 event: str | None) -> Explanation:
    """Why Ψ disables ``event`` at ``state`` (a state of S/G); when supC is ``empty``, why x0 was removed.

    The trace starts at ``state``, takes ``event`` and continues with the uncontrollable path
    (``uncontrollable_from`` = 1).
    """
    if empty:
        assert system.initial is not None  # the CIF explainer answers a model without initial states itself
        why = removal(system, regions, system.initial)
        return Explanation(why.kind, "supC is empty: the initial state must be removed because " + why.summary,
                           why.trace, 0, violation=why.violation, unreachable_marking=why.unreachable_marking)
    if state is None or event is None:
        raise SymsupError("give a state and an event (the supervisor is not empty)")
    q = parse_state(system, state)
    e = system.event(event)
    here = system.trace(q, [])
    if not regions.in_supervisor(q):
        return Explanation("unreachable", f"{system.label(q)} is not a state of S/G (not reachable under "
                                          f"supervision), so Ψ is not defined there", here)
    if not system.events[e].controllable:
        return Explanation("uncontrollable", f"{event} is uncontrollable: Ψ never disables it", here)
    plants = system.plant_blockers(q, e)
    if plants:
        return Explanation("plant", f"the plant cannot do {event} at {system.label(q)} "
                                    f"({', '.join(plants)} has no {event} transition there)", here)
    specs = system.spec_blockers(q, e)
    if specs:
        return Explanation("specification", f"{' and '.join(specs)} forbid{'s' if len(specs) == 1 else ''} "
                                             f"{event} at {system.label(q)}", here)
    y = system.step(q, e)
    assert y is not None
    if regions.in_supervisor(y):
        return Explanation("enabled", f"{event} is enabled at {system.label(q)}", system.trace(q, [(e, y)]))
    why = removal(system, regions, y)
    assert why.trace is not None  # removal always gives its path
    trace = Trace((event,) + why.trace.events, (here.states[0],) + why.trace.states)
    return Explanation(why.kind, f"{event} is disabled at {system.label(q)} because, after it, " + why.summary,
                       trace, 1, violation=why.violation, unreachable_marking=why.unreachable_marking)


def parse_state(system: System, state: str | Sequence[int]) -> State:
    if isinstance(state, str):
        return system.parse_state(state)
    assert isinstance(system, ProductSystem)  # index tuples name the states of a problem's components
    q = tuple(int(s) for s in state)
    if len(q) != len(system.components) or any(not 0 <= s < c.num_states
                                                 for s, c in zip(q, system.components)):
        raise InputError(f"state {q} is not a product state of the {len(system.components)} components")
    return q

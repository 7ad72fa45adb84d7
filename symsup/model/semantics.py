"""The synthesis semantics of an EFA event, shared by both engines (ESCET data-based synthesis).

For event σ, every automaton with σ in its alphabet takes one of its enabled σ-edges. A requirement automaton
acts as a monitor (it stays where it is when no σ-edge is enabled), but then σ is *not allowed* unless the
requirement monitors σ explicitly; a plant stays only for events it monitors. A combination of choices
*exists* in the plant when the plant state/event exclusions hold and the target satisfies the state plant
invariants (or an update leaves a variable's range: a runtime error); it is *allowed* when it also has no
runtime error, no requirement blocks σ, and the requirement state/event exclusions hold. For uncontrollable σ,
every state with an existing but not allowed combination is bad.
"""
from __future__ import annotations

from dataclasses import dataclass

from symsup.model.efa import EfaAutomaton, EfaEdge

STAY = None  # the "no edge enabled, stay" option of a monitoring automaton


@dataclass(frozen=True)
class Option:
    """One automaton's choice for an event: an edge, or ``edge is None`` to stay (when no edge is enabled);
    ``violates`` marks a stay that blocks the event (a requirement that does not monitor it)."""

    automaton: int
    edge: EfaEdge | None
    violates: bool = False


def options(aut_index: int, aut: EfaAutomaton, event: int) -> list[Option]:
    """The choices of automaton ``aut`` for ``event`` (which is in its alphabet)."""
    out = [Option(aut_index, e) for e in aut.edges if e.event == event]
    if event in aut.monitors:
        out.append(Option(aut_index, STAY))
    elif aut.kind == "requirement":
        out.append(Option(aut_index, STAY, violates=True))
    return out

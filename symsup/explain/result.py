"""The answers of :mod:`symsup.explain` as plain data: runs through the components, explanations, A ⊆ L(S/G).

A run is q^0 --σ_1--> q^1 --σ_2--> … of the product G ‖ E; every product state q^k is shown as the state name of
each component (plants first, then specifications), so a person can follow it automaton by automaton.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

StateNames = tuple[tuple[str, str], ...]  # ((component, state name), …) in problem.components order


@dataclass(frozen=True)
class Trace:
    """q^0 --events[0]--> q^1 …: ``states[k]`` is q^k (so ``len(states) == len(events) + 1``)."""

    events: tuple[str, ...]
    states: tuple[StateNames, ...]

    def to_dict(self) -> dict[str, Any]:
        return {"events": list(self.events), "states": [dict(s) for s in self.states]}


@dataclass(frozen=True)
class Explanation:
    """One answer to "why disabled / why removed / why blocking".

    ``kind`` is one of: ``violation`` (an uncontrollable path reaches a state where the plant enables an
    uncontrollable event a specification forbids), ``blocking`` (an uncontrollable path reaches a state from
    which no marked state can be reached inside supC), ``deadlock`` / ``livelock`` (why_blocking), and the
    answers that need no path: ``enabled``, ``uncontrollable``, ``plant``, ``specification``, ``unreachable``,
    ``nonblocking``.  ``trace`` is the witness run; ``uncontrollable_from`` is the index in ``trace.states``
    where the uncontrollable continuation starts; ``loop_from`` (livelock) the state where the cycle starts;
    ``violation`` names the forbidden uncontrollable event and the specifications that forbid it.
    """

    kind: str
    summary: str
    trace: Trace | None = None
    uncontrollable_from: int | None = None
    loop_from: int | None = None
    violation: dict[str, Any] | None = None
    unreachable_marking: bool | None = None  # blocking: no marked state is reachable at all in G ‖ E

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "summary": self.summary,
                "trace": None if self.trace is None else self.trace.to_dict(),
                "uncontrollable_from": self.uncontrollable_from, "loop_from": self.loop_from,
                "violation": self.violation, "unreachable_marking": self.unreachable_marking}


@dataclass(frozen=True)
class MinimalResult:
    """Whether A ⊆ L(S/G) for the supremal S, and if not a shortest s ∈ A ∖ L(S/G).

    Since supC(E, G) contains every controllable, nonblocking sublanguage of E, A ⊄ L(S/G) means that no
    nonblocking supervisor solves A ⊆ L(S/G) ⊆ E.  For s = tσ (t ∈ L(S/G)), ``reason_kind`` says why σ cannot
    follow t: ``plant`` (σ ∉ L(G) after t: A ⊄ L(G)), ``specification`` (A ⊄ E), ``disabled`` (Ψ disables σ;
    ``explanation`` gives the uncontrollable continuation), or ``empty`` (supC is empty: s = ε).  ``trace`` is
    the run of s through G ‖ E as far as G ‖ E defines it, followed (``disabled``) by that continuation.
    """

    admitted: bool
    counterexample: tuple[str, ...] | None
    reason: str
    reason_kind: str | None = None
    trace: Trace | None = None
    explanation: Explanation | None = None
    stats: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return {"minimal_admitted": self.admitted,
                "counterexample": None if self.counterexample is None else list(self.counterexample),
                "reason": self.reason, "reason_kind": self.reason_kind,
                "trace": None if self.trace is None else self.trace.to_dict(),
                "explanation": None if self.explanation is None else self.explanation.to_dict()}

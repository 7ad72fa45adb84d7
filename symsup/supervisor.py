"""The result both engines return: a supervisor (S, Ψ) for plant G and specification E.

S = (X, Σ, ξ, x0, Xm) is the trim, controllable part of G ‖ E that realises supC(E, G); each state x ∈ X is a
product state, a tuple of component states (plants first, then specifications).  The feedback map
Ψ(σ, x) ∈ {0, 1} is 1 for every σ ∈ Σu and, for σ ∈ Σc, 0 exactly where the plant enables σ at x but S does not.
The closed loop S/G = (Σ, Q × X, (δ × ξ)^Ψ, (q0, x0), Qm × Xm) is isomorphic to S, because x determines q.
"""
from __future__ import annotations

import abc
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from symsup.model.automaton import Automaton
from symsup.model.problem import Problem


class Supervisor(abc.ABC):
    """Common interface of :class:`ExplicitSupervisor` and the symbolic engine's supervisor."""

    method: str
    problem: Problem
    stats: dict[str, Any]

    @property
    @abc.abstractmethod
    def controlled_states(self) -> int:
        """|X|: states of S (equivalently of S/G)."""

    @property
    @abc.abstractmethod
    def controlled_transitions(self) -> int:
        """|ξ|: transitions of S (equivalently of S/G)."""

    @property
    def empty(self) -> bool:
        """True when supC(E, G) is empty (no nonblocking controllable behaviour contains ε)."""
        return self.controlled_states == 0

    @abc.abstractmethod
    def to_automaton(self, name: str = "S") -> Automaton:
        """S as an explicit automaton (events keep their controllability flags)."""

    def summary(self) -> dict[str, Any]:
        """The fields of ``symsup synth --json`` that every engine provides."""
        return {"method": self.method, "controlled_states": int(self.controlled_states),
                "controlled_transitions": int(self.controlled_transitions), "empty": bool(self.empty),
                **self.stats}


@dataclass(eq=False)
class ExplicitSupervisor(Supervisor):
    """supC computed by explicit enumeration.

    ``state_tuples[x]`` is the product state of x ∈ X (one column per component of ``problem.components``);
    ``next[x, e]`` is ξ(σ_e, x) or −1 (events indexed as ``problem.events``); ``marked[x]`` says x ∈ Xm;
    ``disabled[x, e]`` is True where Ψ(σ_e, x) = 0, i.e. σ_e ∈ Σc is enabled by the plant at x but not by S.
    State 0 is x0 unless S is empty.
    """

    problem: Problem
    state_tuples: np.ndarray
    next: np.ndarray
    marked: np.ndarray
    disabled: np.ndarray
    stats: dict[str, Any] = field(default_factory=dict)
    method: str = "explicit"

    @property
    def controlled_states(self) -> int:
        return int(self.state_tuples.shape[0])

    @property
    def controlled_transitions(self) -> int:
        return int(np.count_nonzero(self.next >= 0))

    def state_name(self, x: int) -> str:
        """``q1.q2...`` — the component state names of x joined by dots (as libFAUDES' Parallel writes)."""
        comps = self.problem.components
        return ".".join(c.states[q] for c, q in zip(comps, self.state_tuples[x]))

    def psi(self, event: str, x: int) -> bool:
        """Ψ(σ, x): False iff σ is controllable and disabled at x."""
        return not bool(self.disabled[x, self.problem.event_index[event]])

    def disabled_events(self, x: int) -> list[str]:
        """The controllable events Ψ disables at x (those the plant enables there)."""
        return [self.problem.events[e].name for e in np.flatnonzero(self.disabled[x])]

    def to_automaton(self, name: str = "S") -> Automaton:
        events = self.problem.events
        if self.empty:
            return Automaton(name, events, ("empty",), 0, frozenset(), (), True)
        src, ev = np.nonzero(self.next >= 0)
        dst = self.next[src, ev]
        states = tuple(self.state_name(x) for x in range(self.controlled_states))
        if len(set(states)) != len(states):  # names may collide when component names contain dots
            states = tuple(f"x{x}" for x in range(self.controlled_states))
        trans = tuple(zip(src.tolist(), ev.tolist(), dst.tolist()))
        return Automaton(name, events, states, 0, frozenset(np.flatnonzero(self.marked).tolist()), trans, True)

    def closed_loop(self, name: str = "S/G") -> Automaton:
        """S/G, which is isomorphic to S since every x ∈ X determines the plant state q."""
        return self.to_automaton(name)

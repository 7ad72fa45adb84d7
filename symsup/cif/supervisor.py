"""Supervisors of CIF models from either engine, with what the CIF writer needs: for each controllable event
the controlled states where it may occur, and the controlled initial states, as cubes (variable → values)."""
from __future__ import annotations

from typing import Any

import numpy as np

from symsup.model.efa import Efa
from symsup.errors import SymsupError
from symsup.model.automaton import Automaton, Event
from symsup.supervisor import Supervisor

Cube = dict[int, frozenset[int]]  # variable index -> allowed values (variables not mentioned: any)
MAX_CUBES = 200_000


class CifSupervisor(Supervisor):
    efa: Efa
    problem = None  # type: ignore[assignment]  # CIF models have no Problem of explicit components

    def guard_cubes(self, event: int) -> list[Cube]:
        """Controlled states where controllable ``event`` may occur (on the controlled states)."""
        raise NotImplementedError

    def initial_cubes(self) -> list[Cube]:
        """Controlled initial states."""
        raise NotImplementedError

    def initial_restricted(self) -> bool:
        """True when the supervisor admits fewer initial states than the uncontrolled system."""
        raise NotImplementedError


class ExplicitCifSupervisor(CifSupervisor):
    """supC by enumeration: ``states`` (values per variable) of the kept states, edges among them."""

    method = "explicit"

    def __init__(self, efa: Efa, states: np.ndarray, marked: np.ndarray, src: np.ndarray, event: np.ndarray,
                 dst: np.ndarray, initial: np.ndarray, uncontrolled_initial: int, stats: dict[str, Any]) -> None:
        self.efa, self.states, self.marked = efa, states, marked
        self.src, self.event, self.dst = src, event, dst
        self.initial = initial
        self.uncontrolled_initial = uncontrolled_initial
        self.stats = stats

    @property
    def controlled_states(self) -> int:
        return int(self.states.shape[0])

    @property
    def controlled_transitions(self) -> int:
        return int(len(self.src))

    def guard_cubes(self, event: int) -> list[Cube]:
        rows = np.unique(self.src[self.event == event])
        return [self._cube(r) for r in rows]

    def initial_cubes(self) -> list[Cube]:
        return [self._cube(r) for r in self.initial]

    def initial_restricted(self) -> bool:
        return len(self.initial) < self.uncontrolled_initial

    def _cube(self, row: int) -> Cube:
        return {v: frozenset([int(x)]) for v, x in enumerate(self.states[row])}

    def to_automaton(self, name: str = "S") -> Automaton:
        events = tuple(Event(n, c) for n, c in self.efa.events)
        names = tuple(",".join(f"{v.name}={x}" for v, x in zip(self.efa.variables, row)) or "s"
                      for row in self.states.tolist())
        if not names:
            return Automaton(name, events, ("empty",), 0, frozenset(), (), True)
        marked = frozenset(int(i) for i in np.flatnonzero(self.marked))
        trans = tuple(zip(self.src.tolist(), self.event.tolist(), self.dst.tolist()))
        if len(self.initial) != 1:
            raise SymsupError("this supervisor has several initial states; an Automaton has one")
        return Automaton(name, events, names, int(self.initial[0]), marked, trans)

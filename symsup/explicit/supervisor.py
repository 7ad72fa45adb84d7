"""The explicit engine's supervisor: S held as arrays, for plain-automata problems and CIF models alike.

X is a set of rows (one value per model variable), the controlled initial states X0 first; ξ is the edge list
``src[i] --event[i]--> dst[i]`` over rows (nondeterminism allowed: uncontrollable CIF events, input
variables). For σ ∈ Σc and x ∈ X, Ψ(σ, x) = 0 exactly where the plant enables σ at x and x has no σ-edge in S
(``disabled``); off X, Ψ(σ, x) = 0 for σ ∈ Σc; Ψ(σ, ·) = 1 for σ ∈ Σu.
"""
from __future__ import annotations

from functools import cached_property
from typing import Any, Literal

import numpy as np

from symsup.errors import SymsupError
from symsup.explicit.index import SortedIndex, StateCoder
from symsup.explicit.psi import psi_nodes_from_rows
from symsup.explicit.step import Stepper
from symsup.model.efa import Efa
from symsup.model.problem import Problem
from symsup.supervisor import MAX_EXPLICIT_STATES, Cube, PsiNodes, State, Supervisor


class ExplicitSupervisor(Supervisor):
    """supC by enumeration: ``states[x]`` (``int64``) for x ∈ X, rows 0..``initial_count()``−1 being X0;
    transitions ``src``/``event``/``dst``; ``marked[x]`` says x ∈ Xm. ``uncontrolled_initial`` is |X_init| of
    the model; ``stepper`` and ``coder`` step and identify states of the model."""

    method = "explicit"

    def __init__(self, model: Efa, problem: Problem | None, states: np.ndarray, src: np.ndarray, event: np.ndarray,
                 dst: np.ndarray, marked: np.ndarray, num_initial: int, uncontrolled_initial: int,
                 stepper: Stepper, coder: StateCoder, stats: dict[str, Any]) -> None:
        self.model, self.problem = model, problem
        self.states = states.astype(np.int64, copy=False)
        self.src, self.event, self.dst = src, event, dst
        self.marked = marked
        self.num_initial, self.uncontrolled_initial = num_initial, uncontrolled_initial
        self.stepper, self.coder = stepper, coder
        self.stats = stats
        self._controllable = np.array([c for _, c in model.events], dtype=bool)

    # -- sizes -------------------------------------------------------------------------------------------------
    @property
    def controlled_states(self) -> int:
        return int(self.states.shape[0])

    @property
    def controlled_transitions(self) -> int:
        return int(self.src.shape[0])

    def initial_count(self) -> int:
        return self.num_initial

    # -- per state ---------------------------------------------------------------------------------------------
    @cached_property
    def _index(self) -> SortedIndex:
        return SortedIndex.of(self.coder.encode(self.states))

    def rows_of(self, states: np.ndarray) -> np.ndarray:
        """``int64[len(states)]``: the row of each state in X, −1 for states off X."""
        states = np.asarray(states, dtype=np.int64).reshape(-1, len(self.model.variables))
        inside = ((states >= self.coder.low) & (states < self.coder.low + self.coder.size)).all(axis=1)
        out = np.full(len(states), -1, dtype=np.int64)
        out[inside] = self._index.lookup(self.coder.encode(states[inside]))
        return out

    def _row(self, state: State) -> int:
        return int(self.rows_of(np.array([state]))[0])

    def contains(self, state: State) -> bool:
        return self._row(state) >= 0

    def plant_enables(self, event: str, state: State) -> bool:
        e = self.event_index(event)
        row = np.asarray([state], dtype=np.int64)
        if row.shape[1] != len(self.model.variables) or ((row < self.coder.low) |
                                                         (row >= self.coder.low + self.coder.size)).any():
            raise SymsupError(f"{list(state)} is not a state of the model (one value per variable, in its domain)")
        return bool(self.stepper.plant_enabled(row)[0, e])

    def psi(self, event: str, state: State) -> bool:
        e = self.event_index(event)
        if not self._controllable[e]:
            return True
        x = self._row(state)
        return x >= 0 and not self.disabled[x, e]

    def disabled_events(self, state: State) -> list[str]:
        x = self._row(state)
        if x < 0:
            return super().disabled_events(state)
        return [self.model.events[e][0] for e in np.flatnonzero(self.disabled[x])]

    def disabled_counts(self) -> dict[str, int]:
        per_event = self.disabled.sum(axis=0)
        return {self.model.events[e][0]: int(per_event[e]) for e in np.flatnonzero(per_event)}

    # -- whole sets --------------------------------------------------------------------------------------------
    @cached_property
    def disabled(self) -> np.ndarray:
        """``bool[|X|, |Σ|]``: Ψ(σ_e, x) = 0, i.e. σ_e ∈ Σc, the plant enables it at x and S has no σ_e-edge."""
        return self.stepper.plant_enabled(self.states) & ~self._has_edge & self._controllable[None, :]

    @cached_property
    def _has_edge(self) -> np.ndarray:
        out = np.zeros((self.controlled_states, len(self.model.events)), dtype=bool)
        out[self.src, self.event] = True
        return out

    @cached_property
    def guards(self) -> dict[str, np.ndarray]:
        """σ ∈ Σc ↦ ``bool[|X|]``: the rows where σ may occur (S has a σ-edge there)."""
        return {n: self._has_edge[:, e] for e, (n, c) in enumerate(self.model.events) if c}

    def state_tuples(self, max_states: int = MAX_EXPLICIT_STATES) -> np.ndarray:
        """X (the rows are in memory already, so ``max_states`` does not bound them)."""
        return self.states

    def transitions(self, max_states: int = MAX_EXPLICIT_STATES) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return self.src, self.event, self.dst

    def marked_rows(self, max_states: int = MAX_EXPLICIT_STATES) -> np.ndarray:
        return self.marked

    def guard_cubes(self, event: int) -> list[Cube]:
        if not self._controllable[event]:
            raise SymsupError(f"{self.model.events[event][0]!r} is not a controllable event")
        return [self._cube(x) for x in np.flatnonzero(self._has_edge[:, event]).tolist()]

    def initial_cubes(self) -> list[Cube]:
        return [self._cube(x) for x in range(self.num_initial)]

    def initial_restricted(self) -> bool:
        return self.num_initial < self.uncontrolled_initial

    def _cube(self, x: int) -> Cube:
        return {v: frozenset([int(val)]) for v, val in enumerate(self.states[x].tolist())}

    def psi_nodes(self, care: str = "controlled") -> PsiNodes:
        """Ψ by :func:`~symsup.explicit.psi.psi_nodes_from_rows` over the rows of X: ``care="controlled"``
        restricts to X, ``care="all"`` is exact (Ψ(σ, x) = 0 for σ ∈ Σc off X)."""
        modes: dict[str, Literal["listed", "all"]] = {"controlled": "listed", "all": "all"}
        if care not in modes:
            raise ValueError(f"unknown care set {care!r} (choose from controlled, all)")
        return psi_nodes_from_rows(self.coder.size, self.states - self.coder.low, ~self.disabled,
                                   ~self._controllable, care=modes[care])

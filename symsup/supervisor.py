"""The one result both engines return: a supervisor (S, Ψ) for a model G (plants) with requirements E.

The model is an :class:`~symsup.model.efa.Efa`; a state x is one value per EFA variable (for a
:class:`~symsup.model.problem.Problem`: one state index per component, plants first, then specifications).
S = (X, Σ, ξ, X0, Xm) is the controllable, nonblocking, reachable part of G ‖ E that realises supC(E, G).
The feedback map Ψ(σ, x) ∈ {0, 1} is 1 for every σ ∈ Σu and, for σ ∈ Σc, the guard g_σ(x): σ may occur at x
(the plant and the requirements enable it there and a successor is in X).  Ψ is exact on the care set
X ∧ PE_σ (supervisor states where the plant enables σ); elsewhere an engine may simplify it.
The closed loop S/G is isomorphic to S, because x determines the plant state.

Every consumer (CLI, explanations, the CIF writer, ``jaxsim.des.compile_supervisor``) uses this interface
only; none dispatches on the engine's class.
"""
from __future__ import annotations

import abc
from dataclasses import dataclass
from typing import Any
from collections.abc import Sequence

import numpy as np

from symsup.errors import SymsupError
from symsup.model.automaton import Automaton, Event
from symsup.model.efa import Efa
from symsup.model.problem import Problem

MAX_EXPLICIT_STATES = 200_000
"""Default bound on the states :meth:`Supervisor.state_tuples` and :meth:`Supervisor.to_automaton` list."""

Cube = dict[int, frozenset[int]]  # variable index -> allowed values (variables not mentioned: any)
State = Sequence[int]


@dataclass(frozen=True)
class PsiNodes:
    """Ψ as a shared ROBDD in plain numpy arrays, the neutral form that lookup tables are compiled from.

    Node n tests bit ``var_bit[var[n]]`` (0 = least significant) of the code ``x_c − low_c`` of variable
    ``var_comp[var[n]]`` and goes to ``high[n]`` when it is 1, else to ``low[n]``; nodes 0 (⊥) and 1 (⊤)
    have ``var = len(var_comp)`` and point to themselves; ``roots[e]`` is Ψ(σ_e, ·) for σ_e the e-th event
    of the model.  Variables are listed top of the BDD first; children test later variables than parents.
    """

    var: np.ndarray
    low: np.ndarray
    high: np.ndarray
    roots: np.ndarray
    var_comp: np.ndarray
    var_bit: np.ndarray

    def compacted(self) -> PsiNodes:
        """The same table without the BDD variables no node tests, the rest renumbered 0..L−1 in order (so
        children still test later variables than parents); the terminals' variable becomes L."""
        var = np.asarray(self.var, dtype=np.int64)
        tested = np.unique(var[2:])
        renumber = np.full(len(self.var_comp) + 1, tested.shape[0], dtype=np.int64)
        renumber[tested] = np.arange(tested.shape[0])
        i64 = (lambda a: np.asarray(a, dtype=np.int64))
        return PsiNodes(renumber[var], i64(self.low), i64(self.high), i64(self.roots),
                        i64(self.var_comp)[tested], i64(self.var_bit)[tested])


class Supervisor(abc.ABC):
    """The interface of the explicit and the symbolic engine's supervisors, for ``.gen`` and CIF inputs."""

    method: str
    model: Efa
    problem: Problem | None  # the plain-automata problem the model was compiled from, if any
    stats: dict[str, Any]

    # -- sizes -------------------------------------------------------------------------------------------------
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

    # -- per state ---------------------------------------------------------------------------------------------
    @abc.abstractmethod
    def contains(self, state: State) -> bool:
        """x ∈ X (``state``: one value per model variable)."""

    @abc.abstractmethod
    def plant_enables(self, event: str, state: State) -> bool:
        """The plant enables σ at x: every plant automaton with σ in its alphabet has an enabled σ-edge and the
        plant's state/event exclusions hold."""

    @abc.abstractmethod
    def psi(self, event: str, state: State) -> bool:
        """Ψ(σ, x) (exact where x ∈ X and the plant enables σ; 1 for σ ∈ Σu)."""

    def enabled(self, event: str, state: State) -> bool:
        """σ may occur at x ∈ X in S/G: the plant enables it and Ψ(σ, x) = 1."""
        return self.plant_enables(event, state) and self.psi(event, state)

    def disabled_events(self, state: State) -> list[str]:
        """The controllable events the plant enables at x but Ψ disables, in Σ order."""
        return [n for n, c in self.model.events
                if c and self.plant_enables(n, state) and not self.psi(n, state)]

    def disabled_counts(self) -> dict[str, int]:
        """Per σ ∈ Σc, |{x ∈ X : the plant enables σ at x, Ψ(σ, x) = 0}| (events Ψ never disables omitted)."""
        counts: dict[str, int] = {}
        for row in self.state_tuples().tolist():
            for n in self.disabled_events(row):
                counts[n] = counts.get(n, 0) + 1
        return counts

    def event_index(self, event: str) -> int:
        try:
            return self.model.event_index[event]
        except KeyError:
            raise SymsupError(f"{event!r} is not an event of the model") from None

    # -- whole sets ----------------------------------------------------------------------------------------------
    @property
    @abc.abstractmethod
    def guards(self) -> dict[str, Any]:
        """g_σ per σ ∈ Σc in the engine's own form: a BDD (symbolic) or a mask over ``state_tuples()`` rows
        (explicit)."""

    @abc.abstractmethod
    def state_tuples(self, max_states: int = MAX_EXPLICIT_STATES) -> np.ndarray:
        """X as an ``int64[|X|, |variables|]`` array of variable values, the initial state first."""

    @abc.abstractmethod
    def guard_cubes(self, event: int) -> list[Cube]:
        """g_σ of controllable event index ``event`` as cubes over the model variables (where σ may occur)."""

    @abc.abstractmethod
    def initial_cubes(self) -> list[Cube]:
        """The controlled initial states X0 as cubes."""

    @abc.abstractmethod
    def initial_restricted(self) -> bool:
        """True when X0 is smaller than the model's initial states (the supervisor restricts initialisation)."""

    @abc.abstractmethod
    def psi_nodes(self, care: str = "controlled") -> PsiNodes:
        """Ψ as a :class:`PsiNodes` table: ``care="controlled"`` exact on X (free elsewhere),
        ``care="all"`` also 0 for every σ ∈ Σc off X."""

    # -- views -------------------------------------------------------------------------------------------------------
    def summary(self) -> dict[str, Any]:
        """The fields of ``symsup synth --json`` that every engine provides (``docs/cli.md``)."""
        return {"method": self.method, "controlled_states": int(self.controlled_states),
                "controlled_transitions": int(self.controlled_transitions), "empty": bool(self.empty),
                **self.stats}

    def state_name(self, state: State) -> str:
        """``q1.q2...`` for a problem (component state names joined by dots, as libFAUDES' Parallel writes),
        ``var=value,...`` for other models."""
        return state_name(self.model, self.problem, state)

    @abc.abstractmethod
    def transitions(self, max_states: int = MAX_EXPLICIT_STATES) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """ξ as arrays (source row, event index, target row) over the rows of ``state_tuples()``."""

    def to_automaton(self, name: str = "S", max_states: int = MAX_EXPLICIT_STATES) -> Automaton:
        """S as an explicit automaton (events keep their controllability flags); needs one initial state."""
        events = tuple(Event(n, c) for n, c in self.model.events)
        if self.empty:
            return Automaton(name, events, ("empty",), 0, frozenset(), (), True)
        rows = self.state_tuples(max_states)
        src, ev, dst = self.transitions(max_states)
        if self.initial_count() != 1:
            raise SymsupError("this supervisor has several initial states; an Automaton has one")
        names = tuple(self.state_name(r) for r in rows.tolist())
        if len(set(names)) != len(names):  # names may collide when component names contain dots
            names = tuple(f"x{k}" for k in range(len(names)))
        marked = frozenset(np.flatnonzero(self.marked_rows(max_states)).tolist())
        trans = tuple(sorted(zip(src.tolist(), ev.tolist(), dst.tolist())))
        return Automaton(name, events, names, 0, marked, trans)

    def closed_loop(self, name: str = "S/G") -> Automaton:
        """S/G, which is isomorphic to S since every x ∈ X determines the plant state."""
        return self.to_automaton(name)

    @abc.abstractmethod
    def marked_rows(self, max_states: int = MAX_EXPLICIT_STATES) -> np.ndarray:
        """``bool[|X|]``: x ∈ Xm for the rows of ``state_tuples()``."""

    @abc.abstractmethod
    def initial_count(self) -> int:
        """|X0|."""


def state_name(model: Efa, problem: Problem | None, state: State) -> str:
    """The display name of a state (see :meth:`Supervisor.state_name`)."""
    if problem is not None:
        return ".".join(c.states[int(q)] for c, q in zip(problem.components, state))
    parts = []
    for v, x in zip(model.variables, state):
        lits = getattr(v.type, "literals", None)
        parts.append(f"{v.name}={lits[int(x) - v.low] if lits else int(x)}")
    return ",".join(parts) or "s"

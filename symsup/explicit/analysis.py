"""Properties of automata: accessible, coaccessible and trim parts; controllability; nonblocking."""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from symsup.explicit.fixpoint import reach
from symsup.explicit.statespace import StateSpace
from symsup.model.automaton import Automaton
from symsup.model.problem import Problem


def _edges(a: Automaton) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    t = np.asarray(a.transitions, dtype=np.int64).reshape(-1, 3)
    return t[:, 0], t[:, 1], t[:, 2]


def accessible(a: Automaton) -> np.ndarray:
    """Mask of the states reachable from q0."""
    src, _, dst = _edges(a)
    start = np.zeros(a.num_states, dtype=bool)
    start[a.initial] = True
    return reach(a.num_states, src, dst, start)


def coaccessible(a: Automaton) -> np.ndarray:
    """Mask of the states from which some state of Qm is reachable."""
    src, _, dst = _edges(a)
    return reach(a.num_states, dst, src, a.marked_mask())


def restrict(a: Automaton, keep: np.ndarray, name: str | None = None) -> Automaton:
    """The sub-automaton on the states of ``keep`` (which must contain q0, or the result has one state)."""
    if not keep[a.initial]:
        return Automaton(name or a.name, a.events, ("empty",), 0, frozenset(), (), True)
    new = np.cumsum(keep) - 1
    trans = tuple((int(new[s]), e, int(new[d])) for s, e, d in a.transitions if keep[s] and keep[d])
    states = tuple(s for s, k in zip(a.states, keep) if k)
    marked = frozenset(int(new[q]) for q in a.marked if keep[q])
    return Automaton(name or a.name, a.events, states, int(new[a.initial]), marked, trans, True)


def trim(a: Automaton) -> Automaton:
    """The trim part: states both accessible and coaccessible (coaccessibility taken in the accessible part)."""
    acc = restrict(a, accessible(a))
    return restrict(acc, coaccessible(acc))


def is_nonblocking(a: Automaton) -> bool:
    """L(G) = closure of Lm(G): every reachable state can reach a marked state."""
    acc = accessible(a)
    return bool(np.all(coaccessible(a)[acc]))


def is_controllable(plants: Sequence[Automaton], specs: Sequence[Automaton]) -> bool:
    """Is K = L(E) ∩ L(G) controllable w.r.t. L(G) and Σu, i.e. closure(K)·Σu ∩ L(G) ⊆ closure(K)?"""
    return not bool(StateSpace(Problem(plants, specs).efa).bad.any())

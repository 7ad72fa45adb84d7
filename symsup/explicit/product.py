"""Synchronous products of plain automata, G1 ‖ … ‖ Gk: the EFA state space of the problem they form.

A product state is a row of component states; σ is enabled iff every component with σ in its alphabet enables
it (the others stay). The enumeration is :class:`~symsup.explicit.statespace.StateSpace` on
:attr:`Problem.efa <symsup.model.problem.Problem.efa>`, whose table fast path is the classic vectorised product.
"""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from symsup.explicit.graph import ProductGraph
from symsup.explicit.statespace import StateSpace
from symsup.model.automaton import Automaton, Event
from symsup.model.problem import Problem


def global_table(a: Automaton, events: Sequence[Event]) -> np.ndarray:
    """``int32[|Q_a|, |Σ|]``: a's δ over the global alphabet, self loops on events outside Σ_a."""
    local = a.table()
    index = a.event_index
    t = np.empty((a.num_states, len(events)), dtype=np.int32)
    own = np.arange(a.num_states)
    for e, ev in enumerate(events):
        t[:, e] = local[:, index[ev.name]] if ev.name in index else own
    return t


def product_graph(problem: Problem) -> tuple[np.ndarray, ProductGraph]:
    """The reachable G ‖ E of a problem: ``states[x]``, the component-state row of x, and the graph the supC
    fixpoint takes (x0 = 0, no virtual root)."""
    space = StateSpace(problem.efa)
    return space.states, space.graph(root=False)


def synchronous_product(components: Sequence[Automaton], name: str = "product") -> Automaton:
    """G1 ‖ … ‖ Gk as an :class:`Automaton` over the union alphabet (reachable part)."""
    problem = Problem(components)
    space = StateSpace(problem.efa)
    names = tuple(".".join(c.states[q] for c, q in zip(problem.components, row)) for row in space.states.tolist())
    if len(set(names)) != len(names):
        names = tuple(f"x{i}" for i in range(len(names)))
    marked = frozenset(np.flatnonzero(space.marked).tolist())
    trans = tuple(zip(space.src.tolist(), space.event.tolist(), space.dst.tolist()))
    return Automaton(name, problem.events, names, 0, marked, trans, True)

"""Synchronous products of plain automata, G1 ‖ … ‖ Gk: the EFA state space of the problem they form.

A product state is a row of component states; σ is enabled iff every component with σ in its alphabet enables
it (the others stay). The enumeration is :class:`~symsup.explicit.statespace.StateSpace` on
:attr:`Problem.efa <symsup.model.problem.Problem.efa>`, whose table fast path is the classic vectorised product.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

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
    own = np.arange(a.num_states, dtype=np.int32)
    for e, ev in enumerate(events):
        t[:, e] = local[:, index[ev.name]] if ev.name in index else own
    return t


@dataclass(eq=False)
class Product:
    """The reachable product of ``components``: ``states[x]`` is the component-state row of x (x0 = 0); edges
    ``src --event--> dst`` with event indices into ``events``."""

    components: tuple[Automaton, ...]
    events: tuple[Event, ...]
    states: np.ndarray
    src: np.ndarray
    event: np.ndarray
    dst: np.ndarray


def explore(components: Sequence[Automaton], events: Sequence[Event], *, num_plants: int | None = None,
            progress: Callable[[str], None] | None = None) -> tuple[Product, np.ndarray]:
    """The reachable product of ``components`` (the first ``num_plants`` plants, default all, the rest
    specifications) with event indices into ``events``, and ``bad``: the plants enable an uncontrollable event
    that some specification disables."""
    comps = tuple(components)
    k = len(comps) if num_plants is None else num_plants
    problem = Problem(comps[:k], comps[k:])
    space = StateSpace(problem.efa, progress=progress)
    position = {e.name: i for i, e in enumerate(events)}
    remap = np.array([position[e.name] for e in problem.events], dtype=np.int32)
    return Product(comps, tuple(events), space.states, space.src, remap[space.event], space.dst), space.bad


def marked_mask(components: Sequence[Automaton], states: np.ndarray) -> np.ndarray:
    """x ∈ Qm of the product iff every component's state is marked."""
    m = np.ones(len(states), dtype=bool)
    for c, a in enumerate(components):
        m &= a.marked_mask()[states[:, c]]
    return m


def product_graph(problem: Problem, progress: Callable[[str], None] | None = None
                  ) -> tuple[Product, ProductGraph]:
    """The reachable G ‖ E of a problem as the supC fixpoint's input (x0 = 0, no virtual root)."""
    space = StateSpace(problem.efa, progress=progress)
    prod = Product(problem.components, problem.events, space.states, space.src, space.event, space.dst)
    return prod, space.graph(root=False)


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

"""The regions explanations need, for an explicit supervisor, on the reachable product graph of G ‖ E.

C is the supC fixpoint before the final reachability step (X = the part of C reachable from x0).  Every
q ∉ C has an uncontrollable path into one of
  D_viol  = Bad0 (the plant enables some σ ∈ Σu that a specification forbids), or
  D_block = {z ∉ C : z ∉ Bad0, z ∉ Qm, no σ leads from z into C}  (no marked state reachable inside C),
since otherwise C ∪ {states with no such path} would be a larger controllable, nonblocking fixpoint.
``depth(target, q)`` is the length of the shortest uncontrollable path from q into D_target: layers by
breadth-first search backwards over the uncontrollable edges.
"""
from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.sparse import csr_matrix

from symsup.explain.system import State, System
from symsup.explicit.fixpoint import reach, supremal
from symsup.explicit.graph import ProductGraph


def fixpoint_states(graph: ProductGraph) -> np.ndarray:
    """Mask of C: supC's fixpoint, every state of it, reachable from x0 or not.

    Computed by :func:`supremal` on the graph plus a virtual root with a controllable edge to every state:
    the root is never forced out and reaches all of C, so the final reachability step keeps C whole.
    """
    n = graph.num_states
    extra = len(graph.controllable)
    aug = ProductGraph(n + 1, n, np.concatenate([graph.src, np.full(n, n)]),
                       np.concatenate([graph.event, np.full(n, extra)]),
                       np.concatenate([graph.dst, np.arange(n)]),
                       np.append(graph.marked, False), np.append(graph.bad, False),
                       np.append(graph.controllable, True))
    return supremal(aug)[:n]


def backward_layers(graph: ProductGraph, target: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """dist[q]: fewest ``edges`` from q into ``target`` (−1 where none), by breadth-first layers backwards."""
    n = graph.num_states
    back = csr_matrix((np.ones(int(edges.sum()), dtype=np.int8), (graph.dst[edges], graph.src[edges])),
                      shape=(n, n))
    dist = np.full(n, -1, dtype=np.int64)
    frontier = np.flatnonzero(target)
    dist[frontier] = 0
    k = 0
    while len(frontier):
        k += 1
        nxt = np.unique(back[frontier].indices)
        nxt = nxt[dist[nxt] < 0]
        dist[nxt] = k
        frontier = nxt
    return dist


class ExplicitRegions:
    """X, C and the uncontrollable layers towards D_viol / D_block on the enumerated product graph."""

    def __init__(self, system: System, contains: Callable[[State], bool]) -> None:
        """X as the predicate ``contains`` (a supervisor's :meth:`~symsup.supervisor.Supervisor.contains`)."""
        self.system = system
        self._contains = contains
        self._graph: ProductGraph | None = None
        self._dist: dict[str, np.ndarray] = {}

    def _build(self) -> ProductGraph:
        if self._graph is None:
            self._index, g = self.system.product_graph()
            self._c = fixpoint_states(g)
            self._coreach = reach(g.num_states, g.dst, g.src, g.marked)
            self._graph = g
        return self._graph

    def _idx(self, q: State) -> int | None:
        self._build()
        return self._index.get(tuple(q))

    def in_supervisor(self, q: State) -> bool:
        """q ∈ X."""
        return bool(self._contains(tuple(q)))

    def in_fixpoint(self, q: State) -> bool:
        """q ∈ C (q must be reachable in G ‖ E to be in C)."""
        i = self._idx(q)
        return i is not None and bool(self._c[i])

    def coreachable(self, q: State) -> bool:
        """Some marked state is reachable from q in G ‖ E."""
        i = self._idx(q)
        return i is not None and bool(self._coreach[i])

    def depth(self, target: str, q: State) -> int | None:
        """Length of the shortest uncontrollable path from q into D_target (``violation`` or ``blocking``)."""
        g = self._build()
        if target not in self._dist:
            c = self._c
            if target == "violation":
                d = g.bad & ~c
            else:
                into_c = np.zeros(g.num_states, dtype=bool)
                into_c[g.src[c[g.dst]]] = True
                d = ~c & ~g.bad & ~g.marked & ~into_c
            self._dist[target] = backward_layers(g, d, ~g.controllable[g.event])
        i = self._idx(q)
        k = -1 if i is None else int(self._dist[target][i])
        return None if k < 0 else k

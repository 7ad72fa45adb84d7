"""Static BDD variable orders for an EFA, from its variable/edge interaction hypergraph.

Vertices are the EFA's variables (location pointers, discrete and input variables); the bits of one variable
stay together. Hyperedges: per event, the variables its edges read or write in the participating automata
(location pointers, guards, updates, state/event exclusion conditions), and per state invariant conjunct, the
variables it reads. The orders: ``model``, ``cuthill-mckee`` and ``force`` from
:func:`symsup.symbolic.ordering.hypergraph_order`, with the model order (per automaton its location pointer,
then its own variables; input variables last) as the column order; ``sloan``, Sloan's profile-reducing order
(one half of ESCET's DCSH).
"""
from __future__ import annotations

import heapq
from collections import deque

import numpy as np
import scipy.sparse as sp

from symsup.cif.efa import Efa, conjuncts, support
from symsup.symbolic.ordering import ORDERS as SHARED_ORDERS, hypergraph_order

ORDERS = (*SHARED_ORDERS, "sloan")
DEFAULT_ORDER = "force"

__all__ = ["DEFAULT_ORDER", "ORDERS", "conjuncts", "hyperedges", "incidence", "model_order", "sloan", "support",
           "variable_order"]


def model_order(efa: Efa) -> list[int]:
    """Per automaton its location pointer then its own variables; the remaining (input) variables last."""
    order: list[int] = []
    for a in efa.automata:
        if a.loc_var is not None:
            order.append(a.loc_var)
        order.extend(a.variables)
    seen = set(order)
    order.extend(i for i in range(len(efa.variables)) if i not in seen)
    return order


def hyperedges(efa: Efa) -> list[set[int]]:
    """The variable sets that the event relations and state invariants tie together."""
    per_event: list[set[int]] = [set() for _ in efa.events]
    for a in efa.automata:
        for e in a.edges:
            h = per_event[e.event]
            if a.loc_var is not None:
                h.add(a.loc_var)
            h |= support(e.guard)
            for var, val in e.updates:
                h.add(var)
                h |= support(val)
            if e.havoc is not None:
                h.add(e.havoc)
    for needs in (efa.plant_needs, efa.requirement_needs):
        for ev, conds in needs.items():
            for c in conds:
                per_event[ev] |= support(c)
    invariants = [support(c) for c in conjuncts(efa.plant_invariants + efa.requirement_invariants)]
    return [h for h in per_event + invariants if len(h) > 1]


def incidence(efa: Efa, columns: list[int]) -> sp.csr_matrix:
    """The hyperedge × variable incidence matrix, column ``k`` for variable ``columns[k]``."""
    col = {v: k for k, v in enumerate(columns)}
    rows, cols = [], []
    for r, h in enumerate(hyperedges(efa)):
        for v in h:
            rows.append(r)
            cols.append(col[v])
    n = len(rows) and rows[-1] + 1
    return sp.csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(n, len(columns)))


def sloan(inc: sp.csr_matrix, w1: int = 1, w2: int = 2) -> list[int]:
    """Sloan's profile-reducing order (Sloan 1986) of the vertex graph of ``inc`` (vertices adjacent iff they
    share a hyperedge), per connected component from a pseudo-peripheral pair; DCSH's second orderer."""
    adj = (inc.T @ inc).tocsr()
    adj.setdiag(0)
    adj.eliminate_zeros()
    n = adj.shape[0]
    nbrs = [adj.indices[adj.indptr[i]:adj.indptr[i + 1]].tolist() for i in range(n)]
    inactive, preactive, active, postactive = 0, 1, 2, 3
    status = [inactive] * n
    order: list[int] = []
    for root in range(n):
        if status[root] != inactive:
            continue
        start, dist = _pseudo_peripheral(nbrs, root)
        prio = {v: w1 * d - w2 * (len(nbrs[v]) + 1) for v, d in dist.items()}
        status[start] = preactive
        heap = [(-prio[start], start)]
        while heap:
            p, i = heapq.heappop(heap)
            if status[i] == postactive or -p != prio[i]:
                continue
            if status[i] == preactive:
                for j in nbrs[i]:
                    prio[j] += w2
                    if status[j] == inactive:
                        status[j] = preactive
                    if status[j] != postactive:
                        heapq.heappush(heap, (-prio[j], j))
            status[i] = postactive
            order.append(i)
            for j in nbrs[i]:
                if status[j] != preactive:
                    continue
                status[j] = active
                prio[j] += w2
                for k in nbrs[j]:
                    if status[k] == postactive:
                        continue
                    prio[k] += w2
                    if status[k] == inactive:
                        status[k] = preactive
                    heapq.heappush(heap, (-prio[k], k))
                heapq.heappush(heap, (-prio[j], j))
    return order


def _bfs(nbrs: list[list[int]], root: int) -> dict[int, int]:
    dist = {root: 0}
    queue = deque([root])
    while queue:
        v = queue.popleft()
        for w in nbrs[v]:
            if w not in dist:
                dist[w] = dist[v] + 1
                queue.append(w)
    return dist


def _pseudo_peripheral(nbrs: list[list[int]], root: int) -> tuple[int, dict[int, int]]:
    """(start, distances to the end vertex) of a pseudo-diameter of ``root``'s component."""
    start, dist = root, _bfs(nbrs, root)
    while True:
        ecc = max(dist.values())
        end = min((v for v, d in dist.items() if d == ecc), key=lambda v: len(nbrs[v]))
        back = _bfs(nbrs, end)
        if max(back.values()) <= ecc:
            return start, back
        start, dist = end, back


def variable_order(efa: Efa, method: str) -> list[int]:
    """A permutation of the EFA's variable indices, top of the BDD first (see :data:`ORDERS`)."""
    if method not in ORDERS:
        raise ValueError(f"unknown variable order {method!r} (choose from {', '.join(ORDERS)})")
    model = model_order(efa)
    inc = incidence(efa, model)
    if method == "sloan":
        perm = sloan(inc) if len(model) > 2 else list(range(len(model)))
    else:
        perm = hypergraph_order(inc, method)
    return [model[k] for k in perm]

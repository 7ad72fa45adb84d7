"""Static variable orders over the model's variable/event interaction hypergraph.

Vertices are the EFA's variables (location variables, discrete and input variables; for a
:class:`~symsup.model.problem.Problem` the components); the bits of one variable stay together (see
:mod:`symsup.symbolic.encoding`).  Hyperedges: per event σ, the variables its edges read or write in the
participating automata (location variables, guards, updates, state/event exclusion conditions) — for a
problem P(σ), the components whose alphabet contains σ —, and per state invariant conjunct, the variables it
reads.  An order is a permutation of the variables (top of the BDD first).  Quality measure: the total span
Σ_h (max pos − min pos over h), which bounds how far an event's relation stretches in the BDD.

* ``model``: per automaton its location variable then its own variables, input variables last (for a
  problem: plants then specifications).
* ``cuthill-mckee``: reverse Cuthill–McKee on the variable graph (adjacent iff they share a hyperedge), a
  bandwidth-reducing order.
* ``clustered``: the plants' variables in model order, every other variable placed at the mean position of
  the placed variables it shares hyperedges with, so loosely coupled groups of the model (a production line
  and its buffers) stay contiguous.
* ``sloan``: Sloan's profile-reducing order (one half of ESCET's DCSH).
* ``force``: FORCE (Aloul, Markov, Sakallah 2003): repeatedly move each vertex to the mean of the centres of
  gravity of its hyperedges and re-sort, keeping the order of least span; started from the best (least span)
  of ``model``, ``clustered`` and ``cuthill-mckee``.  Cuthill–McKee alone interleaves independent groups
  (its BFS levels cut across them), which multiplies BDD widths: on ``factory_network(10, 25)`` it gives span
  11,184 and cut width 20, ``clustered`` span 2,688 and cut width 5.
"""
from __future__ import annotations

import heapq
from collections import deque

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import reverse_cuthill_mckee

from symsup.model.efa import Efa, conjuncts, support

ORDERS = ("model", "force", "cuthill-mckee", "clustered", "sloan")
DEFAULT_ORDER = "force"


def span(inc: sp.csr_matrix, order: list[int]) -> int:
    """Σ over hyperedges of (max − min) position under ``order``."""
    pos = np.empty(inc.shape[1], dtype=np.int64)
    pos[np.asarray(order)] = np.arange(len(order))
    coo = inc.tocoo()
    p = pos[coo.col]
    hi = np.full(inc.shape[0], -1, dtype=np.int64)
    lo = np.full(inc.shape[0], np.iinfo(np.int64).max, dtype=np.int64)
    np.maximum.at(hi, coo.row, p)
    np.minimum.at(lo, coo.row, p)
    used = hi >= 0
    return int((hi[used] - lo[used]).sum())


def _cuthill_mckee(inc: sp.csr_matrix) -> list[int]:
    adj = (inc.T @ inc).tocsr()
    adj.setdiag(0)
    adj.eliminate_zeros()
    return [int(i) for i in reverse_cuthill_mckee(adj, symmetric_mode=True)]


def _clustered(inc: sp.csr_matrix, anchored: np.ndarray) -> list[int]:
    """``anchored``: mask of the columns (plant variables) that keep their rank among themselves."""
    n = inc.shape[1]
    adj = (inc.T @ inc).tocsr()
    anchor = np.full(n, np.nan)
    anchor[anchored] = np.arange(int(anchored.sum()))
    todo = [int(i) for i in np.flatnonzero(~anchored)]
    while todo:
        rest = []
        for i in todo:
            nb = [anchor[j] for j in adj[i].indices if j != i and not np.isnan(anchor[j])]
            if nb:
                anchor[i] = float(np.mean(nb))
            else:
                rest.append(i)
        if len(rest) == len(todo):  # not connected to anything placed: at the end, in model order
            anchor[rest] = n
            break
        todo = rest
    return [int(i) for i in np.lexsort((np.arange(n), anchor))]


def _force(inc: sp.csr_matrix, start: list[int], rounds: int = 100) -> list[int]:
    n = inc.shape[1]
    size = np.asarray(inc.sum(axis=1)).ravel()
    deg = np.asarray(inc.sum(axis=0)).ravel()
    size[size == 0] = 1
    order = list(start)
    best, best_span = order, span(inc, order)
    for _ in range(rounds):
        pos = np.empty(n)
        pos[np.asarray(order)] = np.arange(n)
        cog = (inc @ pos) / size
        new = np.where(deg > 0, (inc.T @ cog) / np.maximum(deg, 1), pos)
        order = [int(i) for i in np.lexsort((pos, new))]  # ties keep the previous order
        s = span(inc, order)
        if s >= best_span:
            break
        best, best_span = order, s
    return best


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
    for a in efa.automata:  # events an automaton takes part in without an edge (a requirement blocking them)
        if a.loc_var is not None:
            for ev in a.alphabet:
                per_event[ev].add(a.loc_var)
    invariants = [support(c) for c in conjuncts(efa.plant_invariants + efa.requirement_invariants)]
    return [h for h in per_event + invariants if h]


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
    n = len(model)
    if method == "model" or n <= 2:
        return model
    inc = incidence(efa, model)
    if method == "sloan":
        perm = sloan(inc)
    elif method == "cuthill-mckee":
        perm = _cuthill_mckee(inc)
    else:
        plant_vars = {v for a in efa.automata if a.kind == "plant"
                      for v in ([a.loc_var] if a.loc_var is not None else []) + list(a.variables)}
        clustered = _clustered(inc, np.array([v in plant_vars for v in model], dtype=bool))
        if method == "clustered":
            perm = clustered
        else:
            ident = list(range(n))
            perm = _force(inc, min((ident, clustered, _cuthill_mckee(inc)), key=lambda o: span(inc, o)))
    return [model[k] for k in perm]

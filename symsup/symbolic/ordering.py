"""Static variable orders over the component/event interaction hypergraph.

Vertices are the components of ``problem.components``; each event σ is a hyperedge P(σ) (the components
whose alphabet contains σ).  An order is a permutation of the components (top of the BDD first); the bits of
one component stay together (see :mod:`symsup.symbolic.encoding`).  Quality measure: the total span
Σ_σ (max pos − min pos over P(σ)), which bounds how far an event's relation stretches in the BDD.

* ``model``: the problem's order, plants then specifications.
* ``cuthill-mckee``: reverse Cuthill–McKee on the component graph (components adjacent iff they share an
  event), a bandwidth-reducing order.
* ``clustered``: the plants in model order, each specification placed at the mean position of the plants it
  shares events with (specifications touching only specifications: at the mean of those already placed), so
  loosely coupled groups of the model (a production line and its buffers) stay contiguous.
* ``force``: FORCE (Aloul, Markov, Sakallah 2003): repeatedly move each vertex to the mean of the centres of
  gravity of its hyperedges and re-sort, keeping the order of least span; started from the best (least span)
  of ``model``, ``clustered`` and ``cuthill-mckee``.  Cuthill–McKee alone interleaves independent groups
  (its BFS levels cut across them), which multiplies BDD widths: on ``factory_network(10, 25)`` it gives span
  11,184 and cut width 20, ``clustered`` span 2,688 and cut width 5.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import reverse_cuthill_mckee

from symsup.model.problem import Problem

ORDERS = ("model", "force", "cuthill-mckee")
EXTRA_ORDERS = ("clustered",)  # accepted too; kept out of ORDERS, which other engines' option lists share


def incidence(problem: Problem) -> sp.csr_matrix:
    """The event × component incidence matrix (1 where the component's alphabet has the event)."""
    idx = problem.event_index
    rows, cols = [], []
    for i, a in enumerate(problem.components):
        for e in a.events:
            rows.append(idx[e.name])
            cols.append(i)
    return sp.csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(len(problem.events), len(problem.components)))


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


def _clustered(inc: sp.csr_matrix, n_plants: int) -> list[int]:
    n = inc.shape[1]
    adj = (inc.T @ inc).tocsr()
    anchor = np.full(n, np.nan)
    anchor[:n_plants] = np.arange(n_plants)
    todo = list(range(n_plants, n))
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


def hypergraph_order(inc: sp.csr_matrix, method: str, n_plants: int | None = None) -> list[int]:
    """A permutation of the vertices (columns) of the hyperedge × vertex incidence ``inc``, top of the BDD
    first; ``model`` is the column order; the first ``n_plants`` columns (all when None) are the plants."""
    if method not in ORDERS + EXTRA_ORDERS:
        raise ValueError(f"unknown variable order {method!r} (choose from {', '.join(ORDERS + EXTRA_ORDERS)})")
    n = inc.shape[1]
    model = list(range(n))
    if method == "model" or n <= 2:
        return model
    if method == "cuthill-mckee":
        return _cuthill_mckee(inc)
    clustered = _clustered(inc, n if n_plants is None else n_plants)
    if method == "clustered":
        return clustered
    start = min((model, clustered, _cuthill_mckee(inc)), key=lambda o: span(inc, o))
    return _force(inc, start)


def component_order(problem: Problem, method: str) -> list[int]:
    """A permutation of ``range(len(problem.components))``, top of the BDD first."""
    return hypergraph_order(incidence(problem), method, len(problem.plants))

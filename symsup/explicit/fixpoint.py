"""supC on an explicit product graph: the greatest fixpoint of nonblocking and controllability, then reachability.

With K the candidate set (initially all states but the bad ones), repeat until nothing changes:
  (a) nonblocking: keep only states of K from which a marked state of K is reachable inside K;
  (b) controllability: remove every state of K from which an uncontrollable path leaves K (backward closure of
      the removed states over uncontrollable edges).
Finally (c) keep the states reachable from x0 inside K.  Each pass is one linear-time breadth-first search over
a CSR adjacency (``scipy.sparse.csgraph``), not a Python loop over states.
"""
from __future__ import annotations

from typing import Callable

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import breadth_first_order

from symsup.explicit.budget import Budget
from symsup.explicit.graph import ProductGraph


def reach(num_states: int, src: np.ndarray, dst: np.ndarray, sources: np.ndarray) -> np.ndarray:
    """Boolean mask of the states reachable from the set ``sources`` along edges ``src → dst``."""
    seeds = np.flatnonzero(sources)
    out = np.zeros(num_states, dtype=bool)
    if not len(seeds):
        return out
    hub = num_states  # a virtual source with an edge to every seed
    rows = np.concatenate([src, np.full(len(seeds), hub)])
    cols = np.concatenate([dst, seeds])
    g = csr_matrix((np.ones(len(rows), dtype=np.int8), (rows, cols)), shape=(num_states + 1, num_states + 1))
    order = breadth_first_order(g, hub, directed=True, return_predecessors=False)
    out[order[order < num_states]] = True
    return out


def supremal(graph: ProductGraph, progress: Callable[[str], None] | None = None,
             stats: dict | None = None, budget: Budget | None = None) -> np.ndarray:
    """Mask of the states of supC(E, G): controllable, nonblocking, reachable; all False if supC is empty.
    ``budget``: its time limit is checked once per iteration."""
    n = graph.num_states
    keep = ~graph.bad
    uncontrollable_edge = ~graph.controllable[graph.event]
    u_src, u_dst = graph.src[uncontrollable_edge], graph.dst[uncontrollable_edge]
    iterations = 0
    while True:
        if budget is not None:
            budget.check_time("the supC fixpoint")
        iterations += 1
        inside = keep[graph.src] & keep[graph.dst]
        coreach = reach(n, graph.dst[inside], graph.src[inside], keep & graph.marked)  # backward
        keep &= coreach
        # states with an uncontrollable edge into a removed state are removed too (backward closure)
        live = keep[u_src]
        forced = reach(n, u_dst[live], u_src[live], ~keep) & keep
        keep &= ~forced
        if progress:
            progress(f"explicit fixpoint: iteration {iterations}, {int(keep.sum())} states left")
        if not forced.any():  # (b) changed nothing, so (a) is stable too
            break
    if keep[graph.initial]:
        inside = keep[graph.src] & keep[graph.dst]
        start = np.zeros(n, dtype=bool)
        start[graph.initial] = True
        keep = reach(n, graph.src[inside], graph.dst[inside], start)
    else:
        keep = np.zeros(n, dtype=bool)
    if stats is not None:
        stats["iterations"] = iterations
    return keep

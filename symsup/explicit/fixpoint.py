"""supC on an explicit product graph: the greatest fixpoint of nonblocking and controllability, then reachability.

With K the candidate set (initially all states but the bad ones), repeat until nothing changes:
  (a) nonblocking: keep only states of K from which a marked state of K is reachable inside K;
  (b) controllability: remove every state of K from which an uncontrollable path leaves K (backward closure of
      the removed states over uncontrollable edges).
Finally (c) keep the states reachable from x0 inside K.  Each pass is one linear-time breadth-first search over
a CSR adjacency (``scipy.sparse.csgraph``), not a Python loop over states.
"""
from __future__ import annotations

from functools import partial
from collections.abc import Callable

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import breadth_first_order

from symsup.explicit.budget import Budget
from symsup.explicit.graph import ProductGraph


def reach(num_states: int, src: np.ndarray, dst: np.ndarray, sources: np.ndarray, within: np.ndarray | None = None,
          check: Callable[[], None] = lambda: None) -> np.ndarray:
    """Boolean mask of the states reachable from the set ``sources`` along the edges ``src → dst`` that end in
    ``within`` (any state if None); ``check`` (the time limit) is called before each linear-time step."""
    seeds = np.flatnonzero(sources)
    out = np.zeros(num_states, dtype=bool)
    if not len(seeds):
        return out
    if within is not None:
        check()
        into = within[dst]
        src, dst = src[into], dst[into]
    hub = num_states  # a virtual source with an edge to every seed
    check()
    index = np.int32 if hub < 2 ** 31 - 1 else np.int64  # the index type scipy's CSR would convert to
    rows = np.concatenate([src, np.full(len(seeds), hub)], dtype=index)
    cols = np.concatenate([dst, seeds], dtype=index)
    check()
    # float64 weights, the type breadth_first_order works on: no converted copy
    g = csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(num_states + 1, num_states + 1))
    check()
    order = breadth_first_order(g, hub, directed=True, return_predecessors=False)
    out[order[order < num_states]] = True
    return out


def supremal(graph: ProductGraph, progress: Callable[[str], None] | None = None,
             stats: dict | None = None, budget: Budget | None = None) -> np.ndarray:
    """Mask of the states of supC(E, G): controllable, nonblocking, reachable; all False if supC is empty.
    ``budget``: its time limit is checked once per iteration and before each linear-time step of a pass."""
    check = (budget or Budget()).check_time
    n = graph.num_states
    keep = ~graph.bad
    uncontrollable_edge = ~graph.controllable[graph.event]
    u_src, u_dst = graph.src[uncontrollable_edge], graph.dst[uncontrollable_edge]
    iterations = 0
    while True:
        check("the supC fixpoint")
        iterations += 1
        # backward from the marked states, inside K (a search that starts in K and enters only K stays in K)
        keep &= reach(n, graph.dst, graph.src, keep & graph.marked, keep,
                      partial(check, "the supC fixpoint (nonblocking)"))
        # states with an uncontrollable edge into a removed state are removed too (backward closure)
        forced = reach(n, u_dst, u_src, ~keep, keep, partial(check, "the supC fixpoint (controllability)")) & keep
        keep &= ~forced
        if progress:
            progress(f"explicit fixpoint: iteration {iterations}, {int(keep.sum())} states left")
        if not forced.any():  # (b) changed nothing, so (a) is stable too
            break
    if keep[graph.initial]:
        start = np.zeros(n, dtype=bool)
        start[graph.initial] = True
        keep = reach(n, graph.src, graph.dst, start, keep, partial(check, "the final reachability"))
    else:
        keep = np.zeros(n, dtype=bool)
    if stats is not None:
        stats["iterations"] = iterations
    return keep

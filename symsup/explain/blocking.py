"""Why G ‖ E is blocking: a reachable state from which no marked state is reachable, and what happens there.

With N = {q reachable : no marked state reachable from q} (forward closed), the witness is a shortest run
x0 → z into N, continued inside N either to a *deadlock* (a state where no event is defined) or, when N holds
none reachable from z, around a cycle (a *livelock*: events keep occurring but never reach Qm).
"""
from __future__ import annotations

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import breadth_first_order

from symsup.explain.result import Explanation
from symsup.explain.system import ProductSystem
from symsup.explicit.fixpoint import reach
from symsup.explicit.product import product_graph
from symsup.model.problem import Problem


def why_blocking(problem: Problem) -> Explanation:
    """A deadlock or livelock witness of G ‖ E (``nonblocking`` when every reachable state is coreachable)."""
    system = ProductSystem(problem)
    states, g = product_graph(problem)
    return blocking_witness(system, [tuple(r) for r in states.tolist()], g.src, g.event, g.dst, g.marked, 0)


def blocking_witness(system, rows: list, src: np.ndarray, event: np.ndarray, dst: np.ndarray,
                     marked: np.ndarray, start: int, root: bool = False) -> Explanation:
    """The witness on an explicit graph (states ``rows``, edges ``src --event--> dst``) from state ``start``.

    ``root``: ``start`` is a virtual root (CIF: an edge to each initial state) that is left out of the run.
    """
    n = len(rows)
    stuck = ~reach(n, dst, src, marked)
    if root:
        stuck[start] = False
    if not stuck.any():
        return Explanation("nonblocking", "G ‖ E is nonblocking: a marked state is reachable from every "
                                          "reachable state")
    adj = _adjacency(n, src, event, dst)
    found_z = _shortest(adj, start, stuck)
    assert found_z is not None  # every state of the graph is reachable from start, so is some stuck one
    z, prefix = found_z
    first = rows[start]
    if root:
        first, prefix = rows[prefix[0][1]], prefix[1:]
    deadlocks = stuck & (np.bincount(src, minlength=n) == 0)
    found = _shortest(adj, z, deadlocks, within=stuck)
    if found is not None:
        _, tail = found
        steps = [(e, rows[d]) for e, d in prefix + tail]
        trace = system.trace(first, steps)
        end = steps[-1][1] if steps else first
        return Explanation("deadlock", f"G ‖ E is blocking: after {_word(trace.events)} it reaches "
                                       f"{system.label(end)}, where no event is possible and not every "
                                       f"component is marked", trace)
    seen = {z: 0}
    loop = []
    cur = z
    while True:  # every state of N has a successor in N here (no deadlock is reachable from z)
        lo, hi = adj.indptr[cur], adj.indptr[cur + 1]
        e, d = int(adj.data[lo] - 1), int(adj.indices[lo])
        assert hi > lo
        loop.append((e, d))
        if d in seen:
            break
        seen[d] = len(loop)
        cur = d
    steps = [(e, rows[d]) for e, d in prefix + loop]
    trace = system.trace(first, steps)
    start_loop = len(prefix) + seen[loop[-1][1]]
    cycle = trace.events[start_loop:]
    return Explanation("livelock", f"G ‖ E is blocking: after {_word(trace.events[:len(prefix)])} it reaches "
                                   f"{system.label(rows[z])}, from which no marked state is reachable; the events "
                                   f"can go on forever, e.g. around the cycle {' '.join(cycle)}", trace,
                       loop_from=start_loop)


def _word(events: tuple[str, ...]) -> str:
    return " ".join(events) if events else "ε"


def _adjacency(n: int, src: np.ndarray, event: np.ndarray, dst: np.ndarray) -> csr_matrix:
    """CSR over (src, dst) pairs, data = 1 + the smallest event of the pair, each row ordered by that event."""
    order = np.lexsort((event, src))
    s, e, d = src[order], event[order], dst[order]
    keep = np.sort(np.unique(s * n + d, return_index=True)[1])  # first (= smallest-event) edge of each pair
    s, e, d = s[keep], e[keep], d[keep]
    indptr = np.concatenate([[0], np.cumsum(np.bincount(s, minlength=n))])
    return csr_matrix((e + 1, d, indptr), shape=(n, n))


def _shortest(adj: csr_matrix, start: int, goal: np.ndarray, within: np.ndarray | None = None
              ) -> tuple[int, list[tuple[int, int]]] | None:
    """(nearest goal state, run to it as [(event, state)]) by breadth-first search from ``start``."""
    g = adj
    if within is not None:
        coo = adj.tocoo()
        inside = within[coo.row] & within[coo.col]
        g = csr_matrix((coo.data[inside], (coo.row[inside], coo.col[inside])), shape=adj.shape)
    order, pred = breadth_first_order(g, start, directed=True, return_predecessors=True)
    hits = order[goal[order]]
    if not len(hits):
        return None
    target = int(hits[0])
    run = []
    d = target
    while d != start:
        p = int(pred[d])
        run.append((int(adj[p, d]) - 1, d))
        d = p
    return target, run[::-1]

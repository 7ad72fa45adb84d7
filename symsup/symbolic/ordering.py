"""Static variable orders over the model's variable/event interaction hypergraph.

Vertices are the EFA's variables (location variables, discrete and input variables; for a
:class:`~symsup.model.problem.Problem` the components); the bits of one variable stay together (see
:mod:`symsup.symbolic.encoding`).  Hyperedges: per event σ, the variables its edges read or write in the
participating automata (location variables, guards, updates, state/event exclusion conditions) — for a
problem P(σ), the components whose alphabet contains σ —, and per state invariant conjunct, the variables it
reads.  An order is a permutation of the n variables (top of the BDD first, positions 0 … n−1).
Quality measures, with t_h ≤ b_h the least and greatest position in hyperedge h:

* total span (Aloul, Markov, Sakallah 2003) Σ_h (b_h − t_h), which bounds how far an event's relation
  stretches in the BDD; reversal-invariant;
* WES, the weighted event span (Lousberg, Thuijsman, Reniers 2020), with 1-based positions and E the
  hyperedges: Σ_h (2·b_h / n)·(b_h − t_h + 1) / (n·|E|), which also weighs where in the order a hyperedge
  lies (it tells an order from its reverse).

Orders:

* ``model``: per automaton its location variable then its own variables, input variables last (for a
  problem: plants then specifications).
* ``sorted``: ESCET's default initial order: the variables by absolute name (a location variable by its
  automaton's name).
* ``cuthill-mckee``: reverse Cuthill–McKee on the variable graph (adjacent iff they share a hyperedge), a
  bandwidth-reducing order.
* ``clustered``: the plants' variables in model order, every other variable placed at the mean position of
  the placed variables it shares hyperedges with, so loosely coupled groups of the model (a production line
  and its buffers) stay contiguous.
* ``sloan``: Sloan's profile-reducing order (one half of DCSH).
* ``dcsh``: DCSH (Lousberg et al. 2020) on the model order: of Sloan, weighted Cuthill–McKee (edge weights:
  shared hyperedges) and their reverses, the one of least WES.
* ``force``: FORCE (Aloul et al. 2003): repeatedly move each vertex to the mean of the centres of gravity of
  its hyperedges and re-sort, as ESCET runs it (at most 10·⌈ln n⌉ iterations, stopping only at a fixed point,
  keeping the least-span order seen); started from the least-span of ``model``, ``clustered`` and
  ``cuthill-mckee``.  Cuthill–McKee alone interleaves independent groups (its BFS levels cut across them),
  which multiplies BDD widths: on ``factory_network(10, 25)`` it gives span 10,584 and cut width 20,
  ``clustered`` span 2,918 and cut width 5.
* ``slidwin``: ESCET's sliding window on the model order: each window of min(4, n) consecutive positions,
  left to right, is replaced by its least-span permutation (never increases the span).
* ``escet``: ESCET's default chain sorted → DCSH → FORCE → sliding window.  Unlike ESCET, one hypergraph
  serves all steps (ESCET gives DCSH its "legacy" relations and FORCE/sliding window "linearized" ones).
"""
from __future__ import annotations

import heapq
import itertools
import math
from collections import deque
from collections.abc import Sequence

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import reverse_cuthill_mckee

from symsup.model.efa import Efa, conjuncts, support

ORDERS = ("model", "force", "cuthill-mckee", "clustered", "sloan", "sorted", "dcsh", "slidwin", "escet")
DEFAULT_ORDER = "force"


def span(inc: sp.csr_matrix, order: Sequence[int] | np.ndarray) -> int:
    """Σ over hyperedges of (max − min) position under ``order``."""
    lo, hi = _edge_bounds(inc, order)
    return int((hi - lo).sum())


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


# -- ESCET's automatic ordering chain: sorted → DCSH → FORCE → sliding window -----------------------------
def _positions(order) -> np.ndarray:
    order = np.asarray(order, dtype=np.int64)
    pos = np.empty(len(order), dtype=np.int64)
    pos[order] = np.arange(len(order))
    return pos


def _edge_bounds(inc: sp.csr_matrix, order) -> tuple[np.ndarray, np.ndarray]:
    """Per non-empty hyperedge, its (min, max) position under ``order``."""
    inc = inc.tocsr()
    p = _positions(order)[inc.indices]
    starts = inc.indptr[:-1][np.diff(inc.indptr) > 0]
    if not len(starts):
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    return np.minimum.reduceat(p, starts), np.maximum.reduceat(p, starts)


def wes(inc: sp.csr_matrix, order) -> float:
    """Weighted Event Span (Lousberg, Thuijsman, Reniers 2020) of ``order``, with 1-based positions
    t_h ≤ b_h of the top- and bottom-most variable of hyperedge h, n variables and |E| hyperedges:
    WES = Σ_h (2·b_h / n) · (b_h − t_h + 1) / (n·|E|).  Unlike the span it is not invariant under reversal:
    a hyperedge low in the order (large b_h) weighs more."""
    lo, hi = _edge_bounds(inc, order)
    n = inc.shape[1]
    if not len(lo) or n == 0:
        return 0.0
    t, b = lo + 1.0, hi + 1.0
    return float(np.sum((2.0 * b / n) * (b - t + 1.0)) / (n * len(lo)))


def _neighbours(inc: sp.csr_matrix) -> tuple[list[list[int]], sp.csr_matrix]:
    adj = (inc.T @ inc).tocsr()
    adj.setdiag(0)
    adj.eliminate_zeros()
    return [adj.indices[adj.indptr[i]:adj.indptr[i + 1]].tolist() for i in range(adj.shape[0])], adj


def weighted_cuthill_mckee(inc: sp.csr_matrix) -> list[int]:
    """Weighted Cuthill–McKee (DCSH's first orderer, not reversed): per connected component of the variable
    graph (edge weight: the number of hyperedges two variables share, the DSM entries), a breadth-first order
    from a George–Liu pseudo-peripheral vertex, each vertex's unvisited neighbours appended by increasing
    weighted degree (ties: column order)."""
    nbrs, adj = _neighbours(inc)
    n = len(nbrs)
    wdeg = np.asarray(adj.sum(axis=1)).ravel()
    seen = np.zeros(n, dtype=bool)
    order: list[int] = []
    for root in range(n):
        if seen[root]:
            continue
        start, _ = _pseudo_peripheral(nbrs, root)
        seen[start] = True
        head = len(order)
        order.append(start)
        while head < len(order):
            v = order[head]
            head += 1
            new = [u for u in nbrs[v] if not seen[u]]
            new.sort(key=lambda u: (wdeg[u], u))
            for u in new:
                seen[u] = True
            order.extend(new)
    return order


def dcsh(inc: sp.csr_matrix, start: list[int]) -> list[int]:
    """DCSH (Lousberg et al. 2020): of Sloan, weighted Cuthill–McKee and their reverses, computed on the
    columns in ``start`` order (which breaks their ties), the one of least :func:`wes` (first on ties)."""
    start = list(start)
    sub = inc.tocsc()[:, start].tocsr()
    cands = [sloan(sub), weighted_cuthill_mckee(sub)]
    cands += [c[::-1] for c in cands]
    best = min(cands, key=lambda o: wes(sub, o))
    return [start[k] for k in best]


def force_converged(inc: sp.csr_matrix, start: list[int], max_iter: int | None = None) -> list[int]:
    """FORCE as ESCET runs it: at most 10·⌈ln n⌉ iterations (n variables), stopping early only at a fixed
    point; an iteration may increase the span, the least-span order seen is returned."""
    inc = inc.tocsr()
    n = inc.shape[1]
    if max_iter is None:
        max_iter = 10 * math.ceil(math.log(n)) if n > 1 else 0
    size = np.asarray(inc.sum(axis=1)).ravel()
    deg = np.asarray(inc.sum(axis=0)).ravel()
    size[size == 0] = 1
    order = np.asarray(start, dtype=np.int64)
    best, best_span = order, span(inc, order)
    for _ in range(max_iter):
        pos = _positions(order).astype(float)
        cog = (inc @ pos) / size
        new = np.where(deg > 0, (inc.T @ cog) / np.maximum(deg, 1), pos)
        nxt = np.lexsort((pos, new))  # ties keep the previous order
        if np.array_equal(nxt, order):
            break
        order = nxt
        s = span(inc, order)
        if s < best_span:
            best, best_span = order, s
    return [int(i) for i in best]


SLIDWIN_SIZE = 4  # ESCET's default maximum window length; it allows 1 … 12


def sliding_window(inc: sp.csr_matrix, start: list[int], size: int = SLIDWIN_SIZE) -> list[int]:
    """ESCET's sliding window: for each window of w = min(size, n) consecutive positions, left to right, every
    permutation of its variables is tried and the one of least total span replaces the window if it is
    strictly better.  Only the hyperedges touching the window change span, so each window costs the size of
    those hyperedges times w!; the span never increases."""
    if not 1 <= size <= 12:
        raise ValueError(f"sliding window size must be in 1 .. 12, not {size}")
    csr, csc = inc.tocsr(), inc.tocsc()
    n = inc.shape[1]
    w = min(size, n)
    order = np.asarray(start, dtype=np.int64).copy()
    if w <= 1 or csr.nnz == 0:
        return [int(i) for i in order]
    pos = _positions(order)
    big = np.iinfo(np.int64).max // 4
    small = w <= 8  # up to 8! arrangements at once, larger windows in chunks
    perms = [_with_offsets(np.array(list(itertools.permutations(range(w))), dtype=np.int64))] if small else None
    for s in range(n - w + 1):
        verts = order[s:s + w]
        rows = np.unique(np.concatenate([csc.indices[csc.indptr[v]:csc.indptr[v + 1]] for v in verts]))
        if not len(rows):
            continue
        sub = csr[rows]
        p = pos[sub.indices]
        inwin = (p >= s) & (p < s + w)
        starts = sub.indptr[:-1]
        lo_out = np.minimum.reduceat(np.where(inwin, big, p), starts)
        hi_out = np.maximum.reduceat(np.where(inwin, -big, p), starts)
        member = np.zeros((len(rows), w), dtype=bool)  # member[r, k]: window vertex k (now at s + k) in row r
        r_of = np.repeat(np.arange(len(rows)), np.diff(sub.indptr))
        member[r_of[inwin], p[inwin] - s] = True
        cur: int | None = None
        best = 0
        best_perm = None
        for chunk, off in perms if perms is not None else _perm_chunks(w):
            wmin = np.where(member[None], off, big).min(axis=2)
            wmax = np.where(member[None], off, -big).max(axis=2)
            tot = (np.maximum(hi_out, s + wmax) - np.minimum(lo_out, s + wmin)).sum(axis=1)
            if cur is None:
                cur = best = int(tot[0])  # the first permutation is the identity
                best_perm = chunk[0]
            k = int(np.argmin(tot))
            if tot[k] < best:
                best, best_perm = int(tot[k]), chunk[k]
        assert cur is not None  # w ≥ 2: at least the identity was scored
        if best < cur:
            new = verts[best_perm]
            order[s:s + w] = new
            pos[new] = np.arange(s, s + w)
    return [int(i) for i in order]


def _with_offsets(arr: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(arr, off): arr[π, i] the window vertex that arrangement π puts at offset i (lexicographic, identity
    first); off[π, 0, k] the offset π gives window vertex k."""
    return arr, np.argsort(arr, axis=1)[:, None, :]


def _perm_chunks(w: int, chunk: int = 5040):
    it = itertools.permutations(range(w))
    while True:
        block = list(itertools.islice(it, chunk))
        if not block:
            return
        yield _with_offsets(np.array(block, dtype=np.int64))


def sorted_order(efa: Efa) -> list[int]:
    """ESCET's ``sorted`` initial order: the variables by absolute name (location pointers by their
    automaton's name), ties by index."""
    return sorted(range(len(efa.variables)), key=lambda i: (efa.variables[i].name, i))


def variable_order(efa: Efa, method: str) -> list[int]:
    """A permutation of the EFA's variable indices, top of the BDD first (see :data:`ORDERS`)."""
    if method not in ORDERS:
        raise ValueError(f"unknown variable order {method!r} (choose from {', '.join(ORDERS)})")
    model = model_order(efa)
    n = len(model)
    if method == "model":
        return model
    if method in ("sorted", "dcsh", "slidwin", "escet"):
        col = {v: k for k, v in enumerate(model)}
        sort = [col[v] for v in sorted_order(efa)]
        if method == "sorted" or n <= 1:
            return [model[k] for k in sort]
        inc = incidence(efa, model)
        if method == "slidwin":  # alone, as ESCET's advanced ``slidwin``: applied to the model order
            perm = sliding_window(inc, list(range(n)))
        elif method == "dcsh":
            perm = dcsh(inc, list(range(n)))
        else:
            perm = sliding_window(inc, force_converged(inc, dcsh(inc, sort)))
        return [model[k] for k in perm]
    if n <= 2:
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
            perm = force_converged(inc, min((ident, clustered, _cuthill_mckee(inc)), key=lambda o: span(inc, o)))
    return [model[k] for k in perm]

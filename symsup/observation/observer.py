"""The observer of a deterministic automaton under the natural projection P: Σ* → Σo*, and its product with it.

P erases the unobservable events Σuo = Σ − Σo. The observer's state after an observation t ∈ Σo* is
Y_t = {δ(s, x0) : s ∈ L, P(s) = t}, the subset construction: Y_ε = UR(x0), Y_tσ = UR(δ(σ, Y_t)), UR being the
closure under Σuo. In the product H'' = H × Obs(H) a state is a pair (x, Y) with x ∈ Y, and every string with
observation t reaches a pair (·, Y_t): the pairs with the same Y form a *class*, and two strings are lookalikes
(the same observation) only if they end in the same class. Each class is a set of the states of H; the
algorithms of :mod:`symsup.observation.synthesis` decide per class.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.sparse import csr_matrix

from symsup.explicit.budget import Budget
from symsup.observation.graph import LabeledGraph


@dataclass(eq=False)
class Observer:
    """The classes Y_0 (the initial one), Y_1, …: ``members[c]`` (sorted states of H) and
    ``next[c, e]`` (−1 where no member has σ_e, or σ_e is unobservable)."""

    members: list[np.ndarray]
    next: np.ndarray

    @property
    def num_classes(self) -> int:
        return len(self.members)


LEVEL_CELLS = 1 << 24  # classes × states expanded per matrix product, at most


def closure_matrix(h: LabeledGraph) -> csr_matrix:
    """UR as a sparse boolean matrix: row x = the states reachable from x by unobservable events (x included),
    by repeated squaring of I + A_uo."""
    n = h.num_states
    hidden = ~h.observable[h.event]
    step = csr_matrix((np.ones(int(hidden.sum()), dtype=np.int8), (h.src[hidden], h.dst[hidden])), shape=(n, n))
    ur = (step + csr_matrix((np.ones(n, dtype=np.int8), (np.arange(n), np.arange(n))), shape=(n, n))) > 0
    while True:
        wider = (ur.astype(np.int32) @ ur.astype(np.int32)) > 0
        if wider.nnz == ur.nnz:
            return ur
        ur = wider


def observer(h: LabeledGraph, budget: Budget | None = None,
             expand: Callable[[np.ndarray], bool] = lambda members: True) -> Observer:
    """Obs(H) by the subset construction, level by level (class 0 is Y_ε): a level's classes are the rows of
    a boolean matrix F, and F · P_σ, with P_σ[x, y] = [y ∈ UR(δ(σ, x))], gives all their σ-successors at once.
    A class for which ``expand(members)`` is False gets no successors (its row stays −1)."""
    budget = budget or Budget()
    n, num_events = h.num_states, len(h.controllable)
    ur = closure_matrix(h).astype(np.float32)
    shown = [int(e) for e in np.flatnonzero(h.observable)]
    post = {}
    for e in shown:
        m = h.event == e
        post[e] = csr_matrix((np.ones(int(m.sum()), dtype=np.float32), (h.src[m], h.dst[m])), shape=(n, n)) @ ur
    first = np.asarray(ur[h.initial].todense()).ravel() > 0
    key = {np.packbits(first).tobytes(): 0}
    members = [np.flatnonzero(first)]
    rows: dict[int, np.ndarray] = {}
    level = [0] if expand(members[0]) else []
    held = len(members[0])
    while level:
        budget.check_time("the observer")
        nxt: list[int] = []
        chunk = max(1, LEVEL_CELLS // max(n, 1))
        for lo in range(0, len(level), chunk):
            part = level[lo:lo + chunk]
            f = np.zeros((len(part), n), dtype=np.float32)
            for i, c in enumerate(part):
                f[i, members[c]] = 1.0
            table = np.full((len(part), num_events), -1, dtype=np.int64)
            for e in shown:
                z = np.asarray(f @ post[e]) > 0
                packed = np.packbits(z, axis=1)
                for row in np.flatnonzero(z.any(axis=1)).tolist():
                    bits = packed[row].tobytes()
                    found = key.get(bits)
                    if found is None:
                        found = key[bits] = len(members)
                        members.append(np.flatnonzero(z[row]))
                        held += len(members[-1])
                        if expand(members[-1]):
                            nxt.append(found)
                    table[row, e] = found
                budget.check_size(held, 0, 8)
            for i, c in enumerate(part):
                rows[c] = table[i]
        level = nxt
    return Observer(members, np.stack([rows.get(c, np.full(num_events, -1, dtype=np.int64))
                                       for c in range(len(members))]))


def observer_product(h: LabeledGraph, budget: Budget | None = None,
                     expand: Callable[[np.ndarray], bool] = lambda members: True
                     ) -> tuple[LabeledGraph, np.ndarray, Observer]:
    """H'' = H × Obs(H) and ``klass[p]``, the class of each pair p. The pairs are the classes' members in class
    order (pair p stands for the H-state ``np.concatenate(obs.members)[p]``, with its flags and ``base``)."""
    obs = observer(h, budget, expand)
    n = h.num_states
    sizes = np.array([len(m) for m in obs.members], dtype=np.int64)
    klass = np.repeat(np.arange(obs.num_classes), sizes)
    state = np.concatenate(obs.members) if obs.members else np.zeros(0, dtype=np.int64)
    order = np.argsort(h.src, kind="stable")
    src_sorted = h.src[order]
    starts = np.searchsorted(src_sorted, state, side="left")
    ends = np.searchsorted(src_sorted, state, side="right")
    degree = ends - starts
    pair_src = np.repeat(np.arange(len(state)), degree)
    edge = order[ranges(starts, degree)].astype(np.int64)
    ev, target = h.event[edge], h.dst[edge]
    c = klass[pair_src]
    c_next = np.where(h.observable[ev], obs.next[c, ev], c)
    known = c_next >= 0  # an observable edge out of a class that was not expanded goes nowhere
    pair_src, ev, target, c_next = pair_src[known], ev[known], target[known], c_next[known]
    # the target pair: (target, c_next); target ∈ Y_{c_next} by construction of the observer
    code = klass * n + state  # sorted: classes in order, members sorted within each
    pos = np.searchsorted(code, c_next * n + target)
    product = LabeledGraph(len(state), int(np.searchsorted(obs.members[0], h.initial)), pair_src,
                           ev, pos, h.inside[state], h.marked[state], h.plant_marked[state], h.ambient[state],
                           h.base[state], h.controllable, h.observable, h.event_names)
    return product, klass, obs


def ranges(starts: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """The concatenation of ``arange(s, s + l)`` over the pairs, without a Python loop."""
    total = int(lengths.sum())
    if total == 0:
        return np.zeros(0, dtype=np.int64)
    first = np.cumsum(lengths) - lengths
    return np.repeat(starts - first, lengths) + np.arange(total)

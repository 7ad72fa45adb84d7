"""Supervisor reduction (Su & Wonham, "Supervisor reduction for discrete-event systems", DEDS 14, 2004).

The supervisor S = (X, Σ, ξ, x0, Xm) of a plant G = (Q, Σ, δ, q0, Qm), Σ = Σc ∪ Σu, realises
L(S/G) = L(S) and Lm(S/G) = Lm(S) (every x ∈ X determines the plant state P(x)). Its *control data* per x:

- E(x) = {σ ∈ Σc : ξ(x, σ)!}                              (enabled controllable events; only Σc matters below),
- D(x) = {σ ∈ Σc : δ(P(x), σ)! ∧ ¬ξ(x, σ)!}                (disabled: Ψ(σ, x) = 0 where the plant enables σ),
- M(x) = [x ∈ Xm],  T(x) = [P(x) ∈ Qm]                      (marked in S, marked in the plant).

x and x' are *control consistent* iff E(x) ∩ D(x') = ∅ = E(x') ∩ D(x) and T(x) = T(x') ⇒ M(x) = M(x').
A partition {X_i} of X is a *control congruence* iff every cell is pairwise control consistent and, for every
cell X_i and σ ∈ Σ, the σ-successors of the states of X_i lie in one cell X_j. The reduced supervisor is the
quotient R = ({X_i}, Σ, κ, [x0], {X_i : X_i ∩ Xm ≠ ∅}), κ(X_i, σ) = X_j, defined where some x ∈ X_i has
ξ(x, σ)!; Su & Wonham's theorem: L(R) ∩ L(G) = L(S/G) and Lm(R) ∩ Lm(G) = Lm(S/G) (control equivalence).

Cell-wise, consistency needs no pairs: a set C of states is pairwise consistent iff E(C) ∩ D(C) = ∅ (unions
over C) and C does not hold both an x with T = M = 1 and an x' with T = 1, M = 0.

The congruence is found in two stages:

1. **A coarse congruence to start from**: the coarsest congruence refining the partition by the values of a
   subset K of the model variables (Moore refinement, an undefined σ-successor being its own class), with K
   made greedily small while the refined partition stays consistent. For plain automata (every ``.gen``
   problem) projection onto K is already a congruence (each component moves on its own state and σ), so this
   keeps exactly the components the control decisions need.
2. **Greedy merging** (Su & Wonham's procedure): for cells a < b in an order, merge a and b together with the
   closure that merging implies (when two cells merge, their σ-successor cells must merge too), as in
   union-find language equivalence; if any merged cell becomes inconsistent the whole attempt is undone. A
   failed attempt stays failed later (cells only grow), so one pass over the pairs gives a partition in which
   no two cells can be merged. Several orders are tried (the supervisor's own order first) and the smallest
   result kept.

Every result is re-checked (congruence and consistency of the final partition, by arrays) before R is built.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any
from collections.abc import Callable

import numpy as np

from symsup.errors import BudgetExceeded, SymsupError
from symsup.model.automaton import Automaton, Event
from symsup.model.efa import Efa, conjuncts, support
from symsup.supervisor import Supervisor

DEFAULT_MAX_STATES = 5_000_000
"""The largest supervisor :func:`reduce` enumerates."""
DEFAULT_TRIES = 32
"""Orders of the greedy merging tried by default per start (the supervisor's order, its reverse, then random)."""
GREEDY_PAIR_LIMIT = 8_000_000
"""Orders per start are also bounded by this many cell pairs: ⌊limit / k²⌋ orders (at least one) for k cells;
the discrete start is used only where |X|² is within it."""


@dataclass(frozen=True)
class ControlData:
    """The supervisor's graph and control data, one row per x ∈ X (row 0 = x0).

    ``src``/``event``/``dst``: ξ; ``enabled[x, c]`` = σ_c ∈ E(x) and ``disabled[x, c]`` = σ_c ∈ D(x) over
    the controllable events ``controllable_events`` (indices into Σ); ``marked`` = M, ``plant_marked`` = T.
    """

    rows: np.ndarray
    src: np.ndarray
    event: np.ndarray
    dst: np.ndarray
    enabled: np.ndarray
    disabled: np.ndarray
    marked: np.ndarray
    plant_marked: np.ndarray
    controllable_events: np.ndarray
    events: tuple[Event, ...]

    @property
    def num_states(self) -> int:
        return int(self.rows.shape[0])


@dataclass(frozen=True)
class Reduced:
    """A reduced supervisor R = (Y, Σ, κ, y0, Ym) of S: ``automaton`` is R (state 0 = y0); ``rows`` lists X
    (row 0 = x0, one value per model variable) and ``cells[x]`` is the state of R (the cell of the control
    congruence) of row x."""

    automaton: Automaton
    rows: np.ndarray
    cells: np.ndarray
    supervisor_states: int
    seconds: float
    stats: dict[str, Any] = field(default_factory=dict)

    @property
    def num_states(self) -> int:
        """|Y| (0 for an empty supervisor)."""
        return 0 if self.supervisor_states == 0 else self.automaton.num_states

    @property
    def num_transitions(self) -> int:
        return self.automaton.num_transitions

    def summary(self) -> dict[str, Any]:
        """The ``--reduce`` JSON keys (``docs/cli.md``)."""
        return {"reduced_states": self.num_states, "reduced_transitions": self.num_transitions,
                "reduce_seconds": round(self.seconds, 6)}


# -- control data -------------------------------------------------------------------------------------------------
def plant_marked_rows(model: Efa, rows: np.ndarray) -> np.ndarray:
    """T(x) = [P(x) ∈ Qm]: the conjuncts of the model's marking that read plant variables only (no variable a
    requirement owns) hold at x."""
    from symsup.explicit.evaluate import Evaluator
    owned = set(model.requirement_variables())
    plant_terms = [c for c in conjuncts(model.marked) if not support(c) & owned]
    return Evaluator(model.variables).holds_all(plant_terms, np.asarray(rows, dtype=np.int64))


def plant_enabled_rows(model: Efa, rows: np.ndarray) -> np.ndarray:
    """``bool[len(rows), |Σ|]``: the plant enables σ at P(x) (:meth:`Supervisor.plant_enables`, vectorised)."""
    from symsup.explicit.evaluate import Evaluator
    from symsup.explicit.index import StateCoder
    from symsup.explicit.step import Stepper
    low = np.array([v.low for v in model.variables], dtype=np.int64)
    size = np.array([v.size for v in model.variables], dtype=np.int64)
    return Stepper(model, Evaluator(model.variables), StateCoder(low, size)).plant_enabled(
        np.asarray(rows, dtype=np.int64))


def explicit_graph(sup: Supervisor) -> Supervisor:
    """``sup`` itself when it is explicit; else the explicit engine's supervisor of the same model (supC is
    unique, so it is the same S, reachable part, enumerated by arrays instead of BDD picks)."""
    if sup.method == "explicit":
        return sup
    from symsup.explicit.synthesis import synthesize as explicit
    return explicit(sup.problem if sup.problem is not None else sup.model)


def control_data(sup: Supervisor, max_states: int = DEFAULT_MAX_STATES) -> ControlData:
    """E, D, M, T of every x ∈ X (``sup`` explicit, or enumerable within ``max_states``)."""
    if sup.controlled_states > max_states:
        raise BudgetExceeded(f"reduce: the supervisor has {sup.controlled_states} states, more than max_states = "
                             f"{max_states} (the symbolic route: reduced guards)")
    if sup.initial_count() != 1:
        raise SymsupError(f"reduce: the supervisor has {sup.initial_count()} initial states; supervisor reduction "
                          "needs one")
    model = sup.model
    rows = np.asarray(sup.state_tuples(max_states), dtype=np.int64)
    src, event, dst = (np.asarray(a, dtype=np.int64) for a in sup.transitions(max_states))
    ctrl = np.flatnonzero(np.array([c for _, c in model.events], dtype=bool))
    has = np.zeros((rows.shape[0], len(model.events)), dtype=bool)
    has[src, event] = True
    plant = plant_enabled_rows(model, rows)
    return ControlData(rows=rows, src=src, event=event, dst=dst, enabled=has[:, ctrl],
                       disabled=(plant & ~has)[:, ctrl], marked=np.asarray(sup.marked_rows(max_states), dtype=bool),
                       plant_marked=plant_marked_rows(model, rows), controllable_events=ctrl,
                       events=tuple(Event(n, c) for n, c in model.events))


# -- partitions by arrays -----------------------------------------------------------------------------------------
def _codes(rows: np.ndarray) -> np.ndarray | None:
    """Distinct int64 codes of distinct rows (mixed radix over each column's range), None if they overflow."""
    if rows.shape[1] == 0:
        return np.zeros(rows.shape[0], dtype=np.int64)
    low, high = rows.min(axis=0), rows.max(axis=0)
    span = (high - low + 1).tolist()
    total = 1
    for w in span:
        total *= int(w)
    if total >= 2 ** 62:
        return None
    code = np.zeros(rows.shape[0], dtype=np.int64)
    for c, w in enumerate(span):
        code = code * int(w) + (rows[:, c] - low[c])
    return code


def _relabel(keys: np.ndarray) -> np.ndarray:
    """Labels 0..k−1 of ``keys`` (rows or scalars), numbered by first occurrence (row 0 gets label 0)."""
    if keys.ndim > 1:
        code = _codes(keys)
        keys = keys if code is None else code
    _, first, inverse = np.unique(keys, axis=0 if keys.ndim > 1 else None, return_index=True, return_inverse=True)
    inverse = inverse.reshape(-1)
    rank = np.empty(first.shape[0], dtype=np.int64)
    rank[np.argsort(first, kind="stable")] = np.arange(first.shape[0])
    return rank[inverse]


def successor_matrix(data: ControlData) -> np.ndarray:
    """``int64[|X|, |Σ|]``: ξ(x, σ) as a row index, −1 where undefined."""
    succ = np.full((data.num_states, len(data.events)), -1, dtype=np.int64)
    succ[data.src, data.event] = data.dst
    return succ


def refine(labels: np.ndarray, succ: np.ndarray) -> np.ndarray:
    """The coarsest congruence finer than ``labels``, an undefined successor counting as its own class:
    x ~ x' iff labels agree and, for every σ, ξ(x, σ) ~ ξ(x', σ) or both are undefined (Moore's refinement)."""
    labels = _relabel(np.asarray(labels, dtype=np.int64))
    count = int(labels.max(initial=-1)) + 1
    while True:
        new = labels
        for e in range(succ.shape[1]):
            s = succ[:, e]
            k = int(new.max(initial=-1)) + 1
            new = _relabel(new * (count + 1) + np.where(s >= 0, labels[np.maximum(s, 0)] + 1, 0)) \
                if k * (count + 1) < 2 ** 62 else _relabel(np.stack([new, np.where(s >= 0, labels[s], -1)], 1))
        n = int(new.max(initial=-1)) + 1
        if n == count:
            return new
        labels, count = new, n


def consistent(data: ControlData, labels: np.ndarray) -> bool:
    """Every cell of ``labels`` is pairwise control consistent: E(C) ∩ D(C) = ∅ and not both T = M = 1 and
    T = 1, M = 0 in C."""
    order = np.argsort(labels, kind="stable")
    lab = labels[order]
    starts = np.flatnonzero(np.r_[True, lab[1:] != lab[:-1]])
    if data.enabled.shape[1]:
        e = np.logical_or.reduceat(data.enabled[order], starts, axis=0)
        d = np.logical_or.reduceat(data.disabled[order], starts, axis=0)
        if (e & d).any():
            return False
    t = data.plant_marked[order]
    m = data.marked[order]
    both = np.logical_or.reduceat(t & m, starts) & np.logical_or.reduceat(t & ~m, starts)
    return not both.any()


def congruent(data: ControlData, labels: np.ndarray) -> bool:
    """For every cell and σ, the σ-successors of the cell's states lie in one cell."""
    key = labels[data.src] * len(data.events) + data.event
    t = labels[data.dst]
    cells = int(labels.max(initial=-1)) + 1
    if cells * len(data.events) <= 1 << 26:  # dense: least and greatest target per (cell, σ)
        low = np.full(cells * len(data.events), np.iinfo(np.int64).max, dtype=np.int64)
        high = np.full(cells * len(data.events), -1, dtype=np.int64)
        np.minimum.at(low, key, t)
        np.maximum.at(high, key, t)
        return bool((low[key] == high[key]).all())
    order = np.argsort(key, kind="stable")
    k, t = key[order], t[order]
    same = k[1:] == k[:-1]
    return not (same & (t[1:] != t[:-1])).any()


def projection_start(data: ControlData, succ: np.ndarray, deadline: float) -> tuple[np.ndarray, list[int]]:
    """Stage 1: the refined projection onto a greedily small variable set K (module docstring); returns the
    labels and K."""
    rows = data.rows
    nv = rows.shape[1]
    keep = list(range(nv))
    if nv == 0:
        return np.zeros(data.num_states, dtype=np.int64), keep
    labels = _relabel(rows)  # X itself: the discrete partition
    spread = [len(np.unique(rows[:, v])) for v in range(nv)]
    for v in sorted(range(nv), key=lambda v: -spread[v]):  # the widest variables first: they split most
        if time.perf_counter() > deadline:
            break
        trial = [u for u in keep if u != v]
        cand = _relabel(rows[:, trial]) if trial else np.zeros(data.num_states, dtype=np.int64)
        if not congruent(data, cand):  # data or updates: the projection alone is no congruence
            cand = refine(cand, succ)
        if consistent(data, cand):
            keep, labels = trial, cand
    return labels, keep


# -- stage 2: greedy merging on the quotient ------------------------------------------------------------------------
def _masks(matrix: np.ndarray, labels: np.ndarray, k: int) -> list[int]:
    """Per cell, the union of the rows of ``matrix`` over its states, as a Python int bitset."""
    if matrix.shape[1] == 0:
        return [0] * k
    agg = np.zeros((k, matrix.shape[1]), dtype=bool)
    _or_rows(agg, labels, matrix)
    packed = np.packbits(agg, axis=1, bitorder="little")
    return [int.from_bytes(r.tobytes(), "little") for r in packed]


def _or_rows(agg: np.ndarray, labels: np.ndarray, matrix: np.ndarray) -> None:
    order = np.argsort(labels, kind="stable")
    lab = labels[order]
    starts = np.flatnonzero(np.r_[True, lab[1:] != lab[:-1]])
    agg[lab[starts]] = np.logical_or.reduceat(matrix[order], starts, axis=0)


class _Merger:
    """Union-find over the cells of a congruence with undo: per root the union of E and D (bitsets), the
    marking flags (1: some T = M = 1, 2: some T = 1, M = 0) and one successor per event."""

    def __init__(self, enabled: list[int], disabled: list[int], flags: list[int], succ: list[dict[int, int]]):
        k = len(enabled)
        self.parent = list(range(k))
        self.size = [1] * k
        self.E, self.D, self.F = list(enabled), list(disabled), list(flags)
        self.succ = [dict(s) for s in succ]

    def find(self, x: int) -> int:
        p = self.parent
        while p[x] != x:
            x = p[x]
        return x

    def compatible(self, a: int, b: int) -> bool:
        return not (self.E[a] & self.D[b] or self.E[b] & self.D[a] or (self.F[a] | self.F[b]) == 3)

    def merge(self, a: int, b: int) -> bool:
        """Merge the cells of a and b and everything the congruence then forces; undo all and return False
        when some merged cell would be inconsistent."""
        log: list[tuple[int, int, int, int, int, int, list[int]]] = []
        stack = [(a, b)]
        find, E, D, F, succ, parent, size = self.find, self.E, self.D, self.F, self.succ, self.parent, self.size
        while stack:
            x, y = stack.pop()
            rx, ry = find(x), find(y)
            if rx == ry:
                continue
            if E[rx] & D[ry] or E[ry] & D[rx] or (F[rx] | F[ry]) == 3:
                for ry_, rx_, e, d, f, s, added in reversed(log):
                    parent[ry_] = ry_
                    E[rx_], D[rx_], F[rx_], size[rx_] = e, d, f, s
                    sx = succ[rx_]
                    for ev in added:
                        del sx[ev]
                return False
            if size[rx] < size[ry]:
                rx, ry = ry, rx
            added = []
            sx = succ[rx]
            for ev, t in succ[ry].items():
                u = sx.get(ev)
                if u is None:
                    sx[ev] = t
                    added.append(ev)
                else:
                    stack.append((u, t))
            log.append((ry, rx, E[rx], D[rx], F[rx], size[rx], added))
            parent[ry] = rx
            E[rx] |= E[ry]
            D[rx] |= D[ry]
            F[rx] |= F[ry]
            size[rx] += size[ry]
        return True


def greedy(enabled: list[int], disabled: list[int], flags: list[int], succ: list[dict[int, int]],
           order: list[int], deadline: float) -> list[int]:
    """Stage 2 in the given order of cells: the root of every cell after one pass of merge attempts."""
    m = _Merger(enabled, disabled, flags, succ)
    leaders = list(order)  # cells that are still the first (in order) of their class
    position = {c: i for i, c in enumerate(order)}
    i = 0
    while i < len(leaders):
        a = leaders[i]
        merged = False
        for b in leaders[i + 1:]:
            ra, rb = m.find(a), m.find(b)
            if ra == rb or not m.compatible(ra, rb):
                continue
            if m.merge(ra, rb):
                merged = True
        if merged:  # drop the cells that are no longer first of their class
            first: dict[int, int] = {}
            for c in leaders:
                r = m.find(c)
                if r not in first or position[c] < position[first[r]]:
                    first[r] = c
            keep = set(first.values())
            leaders = [c for c in leaders if c in keep]
            i = leaders.index(a)
        i += 1
        if time.perf_counter() > deadline:
            raise BudgetExceeded("reduce: time limit exceeded")
    return [m.find(c) for c in range(len(enabled))]


# -- the whole reduction ----------------------------------------------------------------------------------------------
def _depth_first(succ: list[dict[int, int]]) -> list[int]:
    """The cells in depth-first preorder from cell 0 (events in index order), unreached cells after."""
    seen = [False] * len(succ)
    order: list[int] = []
    stack = [0]
    while stack:
        c = stack.pop()
        if seen[c]:
            continue
        seen[c] = True
        order.append(c)
        stack.extend(t for _, t in sorted(succ[c].items(), reverse=True) if not seen[t])
    return order + [c for c in range(len(succ)) if not seen[c]]


def merge_from(data: ControlData, start: np.ndarray, orders: int, rng: np.random.Generator, deadline: float
               ) -> list[np.ndarray]:
    """Stage 2 from the congruence ``start`` (labels 0..k−1), in up to ``orders`` orders of its cells (natural,
    x0 then the rest reversed, random; at most GREEDY_PAIR_LIMIT / k²): the cells of X per order."""
    k = int(start.max(initial=-1)) + 1
    enabled = _masks(data.enabled, start, k)
    disabled = _masks(data.disabled, start, k)
    t, m = data.plant_marked, data.marked
    flags = [0] * k
    for c in np.unique(start[t & m]).tolist():
        flags[c] |= 1
    for c in np.unique(start[t & ~m]).tolist():
        flags[c] |= 2
    csucc: list[dict[int, int]] = [{} for _ in range(k)]
    for a, e, b in zip(start[data.src].tolist(), data.event.tolist(), start[data.dst].tolist()):
        csucc[a][e] = b
    orders = max(1, min(orders, GREEDY_PAIR_LIMIT // max(k * k, 1)))
    sequences = [list(range(k))]
    if orders > 1 and k > 2:
        sequences.append([0] + list(range(k - 1, 0, -1)))
        sequences.append(_depth_first(csucc))
        while len(sequences) < orders:
            sequences.append([0] + (1 + rng.permutation(k - 1)).tolist())
    return [_relabel(np.asarray(greedy(enabled, disabled, flags, csucc, order, deadline), dtype=np.int64)[start])
            for order in sequences[:orders]]


def reduce_data(data: ControlData, *, tries: int = DEFAULT_TRIES, seed: int = 0, time_limit: float | None = None,
                progress: Callable[[str], None] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
    """The cells (labels 0..k−1, x0's cell 0, numbered by first row) of a control congruence of ``data``: the
    smallest of stage 2 run from the projected start congruence and, where |X|² ≤ GREEDY_PAIR_LIMIT, from the
    discrete partition (Su & Wonham's own start), each in ``tries`` orders."""
    t0 = time.perf_counter()
    deadline = t0 + time_limit if time_limit is not None else float("inf")
    n = data.num_states
    succ = successor_matrix(data)
    start, keep = projection_start(data, succ, deadline)
    k = int(start.max(initial=-1)) + 1
    if progress:
        progress(f"reduce: {n} states; start congruence of {k} cells (variables kept: {len(keep)})")
    rng = np.random.default_rng(seed)
    starts = [start] + ([np.arange(n, dtype=np.int64)] if n * n <= GREEDY_PAIR_LIMIT and k < n else [])
    results = [cells for s in starts for cells in merge_from(data, s, tries, rng, deadline)]
    sizes = [int(c.max(initial=-1)) + 1 for c in results]
    best = results[int(np.argmin(sizes))]
    if progress:
        progress(f"reduce: {min(sizes)} cells (tries: {sizes})")
    if not (consistent(data, best) and congruent(data, best)):  # the theorem's premises, re-checked
        raise SymsupError("reduce: internal error: the partition found is not a control congruence")
    return best, {"reduce_start_cells": k, "reduce_kept_variables": len(keep), "reduce_tries": sizes}


def quotient(data: ControlData, cells: np.ndarray, name: str = "R") -> Automaton:
    """R = S / cells: state i = cell i (y0 = the cell of x0), κ(i, σ) = the cell of ξ(x, σ) for x in cell i,
    Ym = the cells holding a state of Xm."""
    k = int(cells.max(initial=-1)) + 1
    ne = len(data.events)
    key = np.unique((cells[data.src] * ne + data.event) * k + cells[data.dst])
    trans = np.stack([key // k // ne, key // k % ne, key % k], axis=1)
    marked = frozenset(np.unique(cells[data.marked]).tolist())
    return Automaton(name, data.events, tuple(f"r{i}" for i in range(k)), 0, marked,
                     tuple(map(tuple, trans.tolist())))


def reduce(sup: Supervisor, *, tries: int = DEFAULT_TRIES, seed: int = 0, max_states: int = DEFAULT_MAX_STATES,
           time_limit: float | None = None, progress: Callable[[str], None] | None = None,
           name: str = "R") -> Reduced:
    """A reduced supervisor R of ``sup`` (module docstring), control-equivalent to S with respect to the plant:
    L(R) ∩ L(G) = L(S/G), Lm(R) ∩ Lm(G) = Lm(S/G).

    ``tries``: orders of the greedy merging (the smallest result is kept); ``seed``: of the random orders;
    ``max_states``: the largest S enumerated (a symbolic supervisor is enumerated by the explicit engine);
    ``time_limit`` (seconds): :class:`BudgetExceeded` past it.
    """
    for key, value in (("tries", tries), ("max_states", max_states)):
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise SymsupError(f"reduce: {key} must be a positive integer, got {value!r}")
    t0 = time.perf_counter()
    events = tuple(Event(n, c) for n, c in sup.model.events)
    if sup.empty:
        empty = Automaton(name, events, ("empty",), 0, frozenset(), (), True)
        return Reduced(empty, np.zeros((0, len(sup.model.variables)), dtype=np.int64), np.zeros(0, dtype=np.int64), 0,
                       time.perf_counter() - t0)
    if sup.controlled_states > max_states:  # before any enumeration
        raise BudgetExceeded(f"reduce: the supervisor has {sup.controlled_states} states, more than max_states = "
                             f"{max_states} (the symbolic route: reduced guards)")
    graph = explicit_graph(sup)
    data = control_data(graph, max_states)
    left = None if time_limit is None else max(time_limit - (time.perf_counter() - t0), 0.0)
    cells, stats = reduce_data(data, tries=tries, seed=seed, time_limit=left, progress=progress)
    return Reduced(quotient(data, cells, name), data.rows, cells, data.num_states, time.perf_counter() - t0, stats)

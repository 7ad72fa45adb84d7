"""Synchronous product G1 ‖ … ‖ Gk built on the fly: reachable part only, integer arrays throughout.

Every component gets a table over the *global* alphabet Σ: ``next_c[q, e]`` is δ_c(σ_e, q), −1 where undefined,
and q itself (a self loop) where σ_e is not in the component's alphabet.  A product state is a row of component
states; an event is enabled there iff every component enables it.  Exploration is breadth first, one frontier at
a time, vectorised over (frontier state × event); product states are identified by their mixed-radix code,
through a dense index array when the full product is small enough and a sorted code table otherwise.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from symsup.errors import SymsupError
from symsup.explicit.graph import ProductGraph
from symsup.model.automaton import Automaton, Event
from symsup.model.problem import Problem

DENSE_INDEX_LIMIT = 1 << 27  # codes below this use a dense code → index array (≤ 512 MiB of int32)
CHUNK = 1 << 16              # frontier states expanded per vectorised step


def global_table(a: Automaton, events: Sequence[Event]) -> np.ndarray:
    """``int32[|Q_a|, |Σ|]``: a's δ over the global alphabet, self loops on events outside Σ_a."""
    local = a.table()
    index = a.event_index
    t = np.empty((a.num_states, len(events)), dtype=np.int32)
    own = np.arange(a.num_states, dtype=np.int32)
    for e, ev in enumerate(events):
        t[:, e] = local[:, index[ev.name]] if ev.name in index else own
    return t


def local_tables(components: Sequence[Automaton], events: Sequence[Event]) -> list[tuple[np.ndarray, np.ndarray]]:
    """Per component: (global indices of its events, its δ table ``next[q, local event]``)."""
    position = {e.name: i for i, e in enumerate(events)}
    return [(np.array([position[n] for n in a.event_names], dtype=np.int64), a.table()) for a in components]


def enabled(local: Sequence[tuple[np.ndarray, np.ndarray]], rows: np.ndarray, num_events: int) -> np.ndarray:
    """``bool[len(rows), |Σ|]``: σ is enabled at a row iff every component whose alphabet has σ enables it."""
    ok = np.ones((len(rows), num_events), dtype=bool)
    for c, (glob, tab) in enumerate(local):
        ok[:, glob] &= tab[rows[:, c]] >= 0
    return ok


class _CodeIndex:
    """Map mixed-radix product codes to dense state indices 0, 1, 2, … in order of discovery."""

    def __init__(self, size: int) -> None:
        self.dense = np.full(size, -1, dtype=np.int32) if size <= DENSE_INDEX_LIMIT else None
        self.sorted_codes = np.empty(0, dtype=np.int64)
        self.sorted_index = np.empty(0, dtype=np.int64)
        self.count = 0

    def lookup(self, codes: np.ndarray) -> np.ndarray:
        """Indices of ``codes``, −1 for codes not seen yet."""
        if self.dense is not None:
            return self.dense[codes].astype(np.int64)
        n = len(self.sorted_codes)
        if n == 0:
            return np.full(len(codes), -1, dtype=np.int64)
        pos = np.minimum(np.searchsorted(self.sorted_codes, codes), n - 1)
        return np.where(self.sorted_codes[pos] == codes, self.sorted_index[pos], -1)

    def add(self, new_codes: np.ndarray) -> None:
        """Give the (unique, unseen) ``new_codes`` the next indices."""
        idx = np.arange(self.count, self.count + len(new_codes), dtype=np.int64)
        self.count += len(new_codes)
        if self.dense is not None:
            self.dense[new_codes] = idx
            return
        order = np.argsort(new_codes)
        pos = np.searchsorted(self.sorted_codes, new_codes[order])
        self.sorted_codes = np.insert(self.sorted_codes, pos, new_codes[order])
        self.sorted_index = np.insert(self.sorted_index, pos, idx[order])


@dataclass(eq=False)
class Product:
    """The reachable product of ``components``: ``states[x]`` is the component-state row of x (x0 = 0)."""

    components: tuple[Automaton, ...]
    events: tuple[Event, ...]
    states: np.ndarray
    src: np.ndarray
    event: np.ndarray
    dst: np.ndarray


def explore(components: Sequence[Automaton], events: Sequence[Event], *, num_plants: int | None = None,
            progress: Callable[[str], None] | None = None) -> tuple[Product, np.ndarray]:
    """Breadth-first reachable product of ``components`` over ``events``.

    The first ``num_plants`` components are plants, the rest specifications (default: all plants).  Returns
    the product (edges = events every component enables) and the boolean array ``bad`` of product states where
    the plants enable an uncontrollable event that some specification disables.
    """
    comps = tuple(components)
    k = len(comps)
    num_plants = k if num_plants is None else num_plants
    local = local_tables(comps, events)
    radix = np.array([c.num_states for c in comps], dtype=np.int64)
    total = 1
    for r in radix.tolist():
        total *= r
    if total >= 1 << 62:
        raise SymsupError(f"the explicit engine cannot index a product of {total:.3e} states; "
                          "use --method symbolic")
    weights = np.ones(k, dtype=np.int64)
    for c in range(k - 2, -1, -1):
        weights[c] = weights[c + 1] * radix[c + 1]
    uncontrollable = np.array([not e.controllable for e in events], dtype=bool)

    index = _CodeIndex(total)
    init_row = np.array([[c.initial for c in comps]], dtype=np.int32)
    index.add(init_row.astype(np.int64) @ weights)
    rows = [init_row]
    srcs, evs, dsts, bads = [], [], [], []
    frontier, frontier_start, level = init_row, 0, 0
    while len(frontier):
        new_rows = []
        for lo in range(0, len(frontier), CHUNK):
            f = frontier[lo:lo + CHUNK]
            plant_ok = enabled(local[:num_plants], f[:, :num_plants], len(events))
            spec_ok = enabled(local[num_plants:], f[:, num_plants:], len(events))
            ok = plant_ok & spec_ok
            bads.append(np.any(plant_ok & ~spec_ok & uncontrollable, axis=1))
            s_loc, e = np.nonzero(ok)
            if not len(s_loc):
                continue
            # successor code = own code + Σ over the components that take part in σ of (q'_c − q_c)·w_c
            dcode = np.zeros(ok.shape, dtype=np.int64)
            for c, (glob, tab) in enumerate(local):
                dcode[:, glob] += (tab[f[:, c]] - f[:, c, None]).astype(np.int64) * weights[c]
            codes = (f.astype(np.int64) @ weights)[s_loc] + dcode[s_loc, e]
            d = index.lookup(codes)
            unseen = d < 0
            if unseen.any():
                fresh, inverse = np.unique(codes[unseen], return_inverse=True)
                base = index.count
                index.add(fresh)
                d[unseen] = base + inverse
                new_rows.append(_decode(fresh, weights, radix))
            srcs.append(frontier_start + lo + s_loc)
            evs.append(e)
            dsts.append(d)
        frontier_start += len(frontier)
        frontier = np.concatenate(new_rows) if new_rows else np.empty((0, k), dtype=np.int32)
        rows.append(frontier)
        level += 1
        if progress and level % 50 == 0:
            progress(f"product: level {level}, {index.count} states")
    cat = (lambda xs, dt: np.concatenate(xs).astype(dt) if xs else np.empty(0, dt))
    product = Product(comps, tuple(events), np.concatenate(rows), cat(srcs, np.int64), cat(evs, np.int32),
                      cat(dsts, np.int64))
    return product, cat(bads, bool)


def _decode(codes: np.ndarray, weights: np.ndarray, radix: np.ndarray) -> np.ndarray:
    return ((codes[:, None] // weights[None, :]) % radix[None, :]).astype(np.int32)


def marked_mask(components: Sequence[Automaton], states: np.ndarray) -> np.ndarray:
    """x ∈ Qm of the product iff every component's state is marked."""
    m = np.ones(len(states), dtype=bool)
    for c, a in enumerate(components):
        m &= a.marked_mask()[states[:, c]]
    return m


def product_graph(problem: Problem, progress: Callable[[str], None] | None = None
                  ) -> tuple[Product, ProductGraph]:
    """The reachable G ‖ E of a problem as the supC fixpoint's input."""
    prod, bad = explore(problem.components, problem.events, num_plants=len(problem.plants),
                        progress=progress)
    graph = ProductGraph(len(prod.states), 0, prod.src, prod.event, prod.dst,
                         marked_mask(problem.components, prod.states), bad,
                         np.array([e.controllable for e in problem.events], dtype=bool))
    return prod, graph


def synchronous_product(components: Sequence[Automaton], name: str = "product") -> Automaton:
    """G1 ‖ … ‖ Gk as an :class:`Automaton` over the union alphabet (reachable part)."""
    seen: dict[str, Event] = {}
    for c in components:
        for e in c.events:
            seen.setdefault(e.name, e)
    events = tuple(seen.values())
    prod, _ = explore(components, events)
    names = tuple(".".join(c.states[q] for c, q in zip(prod.components, row)) for row in prod.states.tolist())
    if len(set(names)) != len(names):
        names = tuple(f"x{i}" for i in range(len(names)))
    marked = frozenset(np.flatnonzero(marked_mask(prod.components, prod.states)).tolist())
    trans = tuple(zip(prod.src.tolist(), prod.event.tolist(), prod.dst.tolist()))
    return Automaton(name, events, names, 0, marked, trans, True)

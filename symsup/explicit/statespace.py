"""The reachable state space of an EFA, enumerated breadth first: the one product explorer of the explicit engine.

A state is one value per EFA variable. X_init = the states satisfying the initial predicate and the plant
invariants (conjuncts over one variable prune its values before the rest are combined); from them, level by
level and block by block, :class:`~symsup.explicit.step.Stepper` gives the allowed transitions and the bad
states, and an index (:mod:`symsup.explicit.index`) numbers the targets 0, 1, 2, … in order of discovery, the
initial states first. Bad also covers the states violating a requirement invariant. A plain-automata problem
(:attr:`Problem.efa <symsup.model.problem.Problem.efa>`) is its synchronous product G ‖ E, stepped through
the components' tables only.
"""
from __future__ import annotations

import time
from typing import Callable

import numpy as np

from symsup.errors import BudgetExceeded
from symsup.explicit.budget import Budget
from symsup.explicit.evaluate import Evaluator, value_rows
from symsup.explicit.graph import ProductGraph
from symsup.explicit.index import WORD_BITS, StateCoder, make_index
from symsup.explicit.step import Stepper
from symsup.model.efa import Efa, conjuncts, support
from symsup.model.semantics import Option

CHUNK = 1 << 16  # states expanded per vectorised step, at most
BLOCK_CELLS = 1 << 23  # ... and at most this many (table event, state) cells per step
PROGRESS_SECONDS = 1.0  # at most one progress message per this many seconds


class StateSpace:
    """The reachable part of ``efa``: ``states[x]`` (a row of variable values), the transitions
    ``src[i] --event[i]--> dst[i]`` (each distinct), ``bad``, ``marked`` and the indices ``initial_index`` of
    the initial states (0..|X_init|−1)."""

    def __init__(self, efa: Efa, budget: Budget | None = None, progress: Callable[[str], None] | None = None,
                 word_bits: int = WORD_BITS) -> None:
        self.efa = efa
        self.budget = budget or Budget()
        self.low = np.array([v.low for v in efa.variables], dtype=np.int64)
        self.size = np.array([v.size for v in efa.variables], dtype=np.int64)
        wide = any(v.low < -2 ** 31 or v.high >= 2 ** 31 for v in efa.variables)
        self.dtype = np.dtype(np.int64 if wide else np.int32)
        self.coder = StateCoder(self.low, self.size, word_bits)
        self.evaluator = Evaluator(efa.variables)
        self.stepper = Stepper(efa, self.evaluator, self.coder)
        self._explore(progress)
        self.marked = self.evaluator.holds_all(efa.marked, self.states)
        self.bad |= ~self.evaluator.holds_all(efa.requirement_invariants, self.states)

    @property
    def event_options(self) -> list[list[list[Option]]]:
        """Per event, per participating automaton, its options (:func:`symsup.model.semantics.options`)."""
        return self.stepper.event_options

    @property
    def num_states(self) -> int:
        return int(self.states.shape[0])

    @property
    def num_edges(self) -> int:
        return int(self.src.shape[0])

    def initial_states(self) -> np.ndarray:
        """X_init as rows."""
        efa, ev, nv = self.efa, self.evaluator, len(self.efa.variables)
        candidates = [np.arange(v.low, v.high + 1, dtype=np.int64) for v in efa.variables]
        rest = []
        for c in conjuncts(efa.initial + efa.plant_invariants):
            sup = support(c)
            if len(sup) == 1:
                (v,) = sup
                candidates[v] = candidates[v][ev.holds(c, value_rows(nv, v, candidates[v]))]
            elif not sup:
                if not ev.holds(c, np.zeros((1, nv), dtype=np.int64))[0]:
                    return np.zeros((0, nv), dtype=self.dtype)
            else:
                rest.append(c)
        combinations = 1
        for c in candidates:
            combinations *= len(c)
        if combinations * max(nv, 1) * 8 > self.budget.max_bytes:
            raise BudgetExceeded(f"explicit: {combinations:.3e} candidate initial states, more than the memory "
                                 "budget holds (use --method symbolic)")
        grid = np.empty((combinations, nv), dtype=np.int64)  # every combination, the last variable fastest
        inner = combinations
        for v, c in enumerate(candidates):
            inner //= max(len(c), 1)
            grid[:, v] = np.tile(np.repeat(c, inner), combinations // max(inner * len(c), 1))
        return grid[ev.holds_all(rest, grid)].astype(self.dtype)

    def _explore(self, progress: Callable[[str], None] | None) -> None:
        coder, stepper, budget = self.coder, self.stepper, self.budget
        index = make_index(coder, budget.max_bytes)
        fixed = 4 * coder.space if index.bytes_per_state == 0 else 0  # the dense index
        per_state = self.dtype.itemsize * len(self.low) + index.bytes_per_state
        init = self.initial_states()
        self.initial_index, fresh = index.insert(coder.encode(init))
        init = init[fresh]  # rows in index order
        budget.check_size(index.count, 0, per_state, fixed)
        levels = [init]
        srcs, evs, dsts, bads = [], [], [], []
        chunk = max(1, min(CHUNK, BLOCK_CELLS // max(1, len(stepper.table_events))))
        frontier, start, edges, level, last = init, 0, 0, 0, time.monotonic()
        while len(frontier):
            found = []
            for lo in range(0, len(frontier), chunk):
                budget.check_time("the enumeration")
                block = frontier[lo:lo + chunk]
                s, e, codes, bad = stepper.expand(block, coder.encode(block))
                d, fresh = index.insert(codes)
                if len(fresh):
                    found.append(coder.decode(codes[fresh], self.dtype))
                srcs.append(start + lo + s)
                evs.append(e.astype(np.int32))
                dsts.append(d)
                bads.append(bad)
                edges += len(s)
                budget.check_size(index.count, edges, per_state, fixed)
            start += len(frontier)
            frontier = np.concatenate(found) if found else np.zeros((0, len(self.low)), dtype=self.dtype)
            levels.append(frontier)
            level += 1
            if progress and time.monotonic() - last >= PROGRESS_SECONDS:
                progress(f"explicit enumeration: level {level}, {index.count} states, {edges} transitions")
                last = time.monotonic()
        self.states = np.concatenate(levels)
        cat = (lambda xs, dt: np.concatenate(xs).astype(dt, copy=False) if xs else np.zeros(0, dtype=dt))
        self.src, self.event, self.dst = cat(srcs, np.int64), cat(evs, np.int32), cat(dsts, np.int64)
        self.bad = cat(bads, bool)
        if stepper.may_repeat and len(self.src):
            order = np.lexsort((self.dst, self.event, self.src))
            s, e, d = self.src[order], self.event[order], self.dst[order]
            first = np.ones(len(s), dtype=bool)
            first[1:] = (s[1:] != s[:-1]) | (e[1:] != e[:-1]) | (d[1:] != d[:-1])
            self.src, self.event, self.dst = s[first], e[first], d[first]

    def graph(self, root: bool = True) -> ProductGraph:
        """The supC fixpoint's input. ``root``: plus a virtual root, state ``num_states``, with a controllable
        edge (event ``|Σ|``) to every initial state, so that supC may restrict initialisation; else the single
        initial state is x0."""
        n = self.num_states
        controllable = np.array([c for _, c in self.efa.events], dtype=bool)
        if not root:
            if len(self.initial_index) != 1:
                raise ValueError("a graph without a root needs exactly one initial state")
            return ProductGraph(n, int(self.initial_index[0]), self.src, self.event, self.dst, self.marked,
                                self.bad, controllable)
        k = len(self.initial_index)
        return ProductGraph(n + 1, n, np.concatenate([self.src, np.full(k, n)]),
                            np.concatenate([self.event, np.full(k, len(self.efa.events), dtype=np.int32)]),
                            np.concatenate([self.dst, self.initial_index]), np.append(self.marked, False),
                            np.append(self.bad, False), np.append(controllable, True))


def explore(efa: Efa, *, max_states: int | None = None, max_bytes: int | None = None,
            time_limit: float | None = None, progress: Callable[[str], None] | None = None,
            word_bits: int = WORD_BITS) -> tuple[StateSpace, ProductGraph]:
    """The state space of ``efa`` and its graph with the virtual root (:meth:`StateSpace.graph`)."""
    space = StateSpace(efa, Budget(max_states, max_bytes, time_limit), progress, word_bits)
    return space, space.graph()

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
from functools import partial
from collections.abc import Callable

import numpy as np
import numpy.typing as npt

from symsup.errors import BudgetExceeded
from symsup.explicit.budget import Budget
from symsup.explicit.evaluate import Evaluator, value_rows
from symsup.explicit.graph import ProductGraph
from symsup.explicit.index import WORD_BITS, StateCoder, make_index
from symsup.explicit.step import Stepper
from symsup.model.efa import Efa, conjuncts, support
from symsup.model.semantics import Option

CHUNK = 1 << 16  # states expanded per vectorised step, at most
BLOCK_CELLS = 1 << 24  # ... and about this many cells of work per step (see block_size)
MIN_BLOCK = 1 << 10  # the first step's states
PROGRESS_SECONDS = 1.0  # at most one progress message per this many seconds


def block_size(table_events: int, width: int, done: int, edges: int) -> int:
    """States to expand in the next step, after ``done`` states gave ``edges`` transitions: about
    :data:`BLOCK_CELLS` cells, a state costing a cell per table event and ``width`` (its row) per transition it
    gave so far on average (at least one); at most :data:`CHUNK` and at most ``max(MIN_BLOCK, done)``, so that
    one step is never much larger than what the estimate was measured on. Deterministic: the state numbering
    does not depend on the machine."""
    per_state = table_events + width * max(1.0, edges / max(done, 1))
    return int(max(1, min(CHUNK, max(MIN_BLOCK, done), BLOCK_CELLS // per_state)))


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
        for cand in candidates:
            combinations *= len(cand)
        if combinations * max(nv, 1) * 8 > self.budget.max_bytes:
            raise BudgetExceeded(f"explicit: {combinations:.3e} candidate initial states, more than the memory "
                                 "budget holds (use --method symbolic)")
        found = [np.zeros((0, nv), dtype=self.dtype)]
        for lo in range(0, combinations, CHUNK):  # every combination, the last variable fastest
            self.budget.check_time("the initial states")
            code = np.arange(lo, min(lo + CHUNK, combinations), dtype=np.int64)
            grid = np.empty((len(code), nv), dtype=np.int64)
            for v in reversed(range(nv)):
                code, digit = np.divmod(code, len(candidates[v]))
                grid[:, v] = candidates[v][digit]
            found.append(grid[ev.holds_all(rest, grid)].astype(self.dtype))
        return np.concatenate(found)

    def _explore(self, progress: Callable[[str], None] | None) -> None:
        efa, coder, stepper, budget, evaluator = self.efa, self.coder, self.stepper, self.budget, self.evaluator
        index = make_index(coder, budget.max_bytes)
        fixed = 4 * coder.space if index.bytes_per_state == 0 else 0  # the dense index
        per_state = self.dtype.itemsize * len(self.low) + index.bytes_per_state
        init = self.initial_states()
        self.initial_index, fresh = index.insert(coder.encode(init))
        init = init[fresh]  # rows in index order
        budget.check_size(index.count, 0, per_state, fixed)
        levels = [init]
        srcs, evs, dsts, bads, marks = [], [], [], [], []
        frontier, start, edges, level, last = init, 0, 0, 0, time.monotonic()
        check = partial(budget.check_time, "the enumeration")
        while len(frontier):
            found = []
            lo = 0
            while lo < len(frontier):
                check()
                block = frontier[lo:lo + block_size(len(stepper.table_events), len(self.low), start + lo, edges)]
                s, e, codes, bad = stepper.expand(block, coder.encode(block), check)
                d, fresh = index.insert(codes)
                if len(fresh):
                    found.append(coder.decode(codes[fresh], self.dtype))
                if stepper.may_repeat and len(s):  # distinct transitions; sorted as (source, event, target)
                    order = np.lexsort((d, e, s))
                    s, e, d = s[order], e[order], d[order]
                    first = np.ones(len(s), dtype=bool)
                    first[1:] = (s[1:] != s[:-1]) | (e[1:] != e[:-1]) | (d[1:] != d[:-1])
                    s, e, d = s[first], e[first], d[first]
                srcs.append(start + lo + s)
                evs.append(e.astype(np.int32))
                dsts.append(d)
                bads.append(bad | ~evaluator.holds_all(efa.requirement_invariants, block))
                marks.append(evaluator.holds_all(efa.marked, block))
                edges += len(s)
                lo += len(block)
                budget.check_size(index.count, edges, per_state, fixed)
            start += len(frontier)
            frontier = np.concatenate(found) if found else np.zeros((0, len(self.low)), dtype=self.dtype)
            levels.append(frontier)
            level += 1
            if progress and time.monotonic() - last >= PROGRESS_SECONDS:
                progress(f"explicit enumeration: level {level}, {index.count} states, {edges} transitions")
                last = time.monotonic()

        def joined(parts: list[np.ndarray], dtype: npt.DTypeLike) -> np.ndarray:
            check()
            return np.concatenate(parts).astype(dtype, copy=False) if parts else np.zeros(0, dtype=dtype)
        self.states = joined(levels, self.dtype)
        self.src, self.event, self.dst = joined(srcs, np.int64), joined(evs, np.int32), joined(dsts, np.int64)
        self.bad, self.marked = joined(bads, bool), joined(marks, bool)

    def graph(self, root: bool = True) -> ProductGraph:
        """The supC fixpoint's input. ``root``: plus a virtual root, state ``num_states``, with a controllable
        edge (event ``|Σ|``) to every initial state, so that supC may restrict initialisation; else the single
        initial state is x0."""
        self.budget.check_time("the product graph")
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

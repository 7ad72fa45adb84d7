"""Explicit enumeration of an EFA into a :class:`ProductGraph` (vectorised over the frontier with numpy), then
supC by the explicit engine. A virtual root with a controllable edge to every initial state lets the
supervisor restrict initialisation, as data-based synthesis does; it is not counted."""
from __future__ import annotations

import itertools
import time
from typing import Any, Callable

import numpy as np

from symsup.model.efa import Const, Efa, Expr, Op, VarRef, conjuncts, support
from symsup.model.efa import trunc_div, trunc_mod
from symsup.model.semantics import options
from symsup.errors import BudgetExceeded
from symsup.explicit.graph import ProductGraph

DEFAULT_MAX_STATES = 2_000_000


def evaluate(e: Expr, states: np.ndarray) -> np.ndarray:
    """The value of ``e`` in every row of ``states`` (variable values, one column per variable)."""
    n = states.shape[0]
    if isinstance(e, Const):
        return np.full(n, int(e.value), dtype=np.int64)  # type: ignore[arg-type]
    if isinstance(e, VarRef):
        return states[:, e.var]
    a = [evaluate(x, states) for x in e.args]
    op = e.op
    if op == "not":
        return 1 - a[0]
    if op == "and":
        return a[0] & a[1]
    if op == "or":
        return a[0] | a[1]
    if op == "=>":
        return (1 - a[0]) | a[1]
    if op == "<=>":
        return (a[0] == a[1]).astype(np.int64)
    if op in _CMP:
        return _CMP[op](a[0], a[1]).astype(np.int64)
    if op == "add":
        return a[0] + a[1]
    if op == "sub":
        return a[0] - a[1]
    if op == "mul":
        return a[0] * a[1]
    if op == "div":
        return np.vectorize(trunc_div, otypes=[np.int64])(a[0], a[1]) if n else a[0]
    if op == "mod":
        return np.vectorize(trunc_mod, otypes=[np.int64])(a[0], a[1]) if n else a[0]
    if op == "neg":
        return -a[0]
    if op == "abs":
        return np.abs(a[0])
    if op == "min":
        return np.minimum(a[0], a[1])
    if op == "max":
        return np.maximum(a[0], a[1])
    if op == "ite":
        return np.where(a[0] != 0, a[1], a[2])
    raise AssertionError(op)


_CMP = {"eq": np.equal, "ne": np.not_equal, "lt": np.less, "le": np.less_equal, "gt": np.greater,
        "ge": np.greater_equal}


def move(efa: Efa, combo, src: np.ndarray) -> tuple[np.ndarray, int | None]:
    """Targets of the joint move ``combo`` (one option per automaton) from the rows ``src``: locations and
    updates applied; the second value is the input variable that then takes any other value, if any."""
    tgt = src.copy()
    havoc = None
    for o in combo:
        if o.edge is None:
            continue
        aut = efa.automata[o.automaton]
        if aut.loc_var is not None:
            tgt[:, aut.loc_var] = o.edge.target
        for var, val in o.edge.updates:
            tgt[:, var] = evaluate(val, src)
        if o.edge.havoc is not None:
            havoc = o.edge.havoc
    return tgt, havoc


def _all(exprs: list[Expr], states: np.ndarray) -> np.ndarray:
    m = np.ones(states.shape[0], dtype=bool)
    for e in exprs:
        m &= evaluate(e, states) != 0
    return m


class Enumeration:
    """The reachable part of the EFA (plant and requirement moves that are allowed), with bad states."""

    def __init__(self, efa: Efa, max_states: int = DEFAULT_MAX_STATES,
                 deadline: float | None = None, progress: Callable[[str], None] | None = None) -> None:
        self.efa = efa
        self.low = np.array([v.low for v in efa.variables], dtype=np.int64)
        self.size = np.array([v.size for v in efa.variables], dtype=np.int64)
        if float(np.prod(self.size.astype(float))) >= 2.0 ** 62:
            raise BudgetExceeded("explicit: the state space is too large to enumerate (use --method symbolic)")
        self.radix = np.concatenate([[1], np.cumprod(self.size)[:-1]]).astype(np.int64) if len(self.size) \
            else np.zeros(0, dtype=np.int64)
        self.max_states = max_states
        self.deadline = deadline
        self.progress = progress
        self.index: dict[int, int] = {}
        self.rows: list[np.ndarray] = []
        self.src: list[np.ndarray] = []
        self.ev: list[np.ndarray] = []
        self.dst: list[np.ndarray] = []
        self.bad_src: list[np.ndarray] = []
        self.event_options = [
            [options(i, efa.automata[i], e) for i in efa.participants(e)] for e in range(len(efa.events))]

    def keys(self, states: np.ndarray) -> np.ndarray:
        return (states - self.low) @ self.radix if states.shape[1] else np.zeros(len(states), dtype=np.int64)

    def add(self, states: np.ndarray) -> np.ndarray:
        """Indices of ``states``, adding the new ones; returns (indices, mask of rows that were new)."""
        out = np.empty(len(states), dtype=np.int64)
        new = []
        for i, k in enumerate(self.keys(states).tolist()):
            j = self.index.get(k)
            if j is None:
                j = len(self.index)
                self.index[k] = j
                new.append(i)
            out[i] = j
        if new:
            self.rows.append(states[new])
            if len(self.index) > self.max_states:
                raise BudgetExceeded(f"explicit: more than {self.max_states} states (use --method symbolic)")
        return out, np.array(new, dtype=np.int64)

    def initial_states(self) -> np.ndarray:
        """Initial states satisfying the plant invariants; conjuncts over one variable prune its values first."""
        efa = self.efa
        parts = [c for c in conjuncts(efa.initial + efa.plant_invariants)]
        candidates = [np.arange(v.low, v.high + 1, dtype=np.int64) for v in efa.variables]
        rest = []
        for c in parts:
            sup = support(c)
            if len(sup) == 1:
                (v,) = sup
                probe = np.zeros((len(candidates[v]), len(efa.variables)), dtype=np.int64)
                probe[:, v] = candidates[v]
                candidates[v] = candidates[v][evaluate(c, probe) != 0]
            elif len(sup) == 0:
                if not evaluate(c, np.zeros((1, len(efa.variables)), dtype=np.int64))[0]:
                    return np.zeros((0, len(efa.variables)), dtype=np.int64)
            else:
                rest.append(c)
        total = float(np.prod([float(len(c)) for c in candidates]))
        if total > self.max_states * 4:
            raise BudgetExceeded("explicit: too many candidate initial states to enumerate")
        grids = np.array(list(itertools.product(*candidates)), dtype=np.int64).reshape(-1, len(candidates))
        return grids[_all(rest, grids)]

    def run(self) -> None:
        init = self.initial_states()
        self.initial_index, fresh = self.add(init)
        frontier = np.arange(len(self.index), dtype=np.int64)
        all_rows = np.concatenate(self.rows) if self.rows else np.zeros((0, len(self.size)), dtype=np.int64)
        while len(frontier):
            if self.deadline is not None and time.monotonic() > self.deadline:
                raise BudgetExceeded("explicit: time limit reached")
            states = all_rows[frontier]
            before = len(self.index)
            for e in range(len(self.efa.events)):
                self._expand(e, frontier, states)
            if self.progress:
                self.progress(f"explicit enumeration: {len(self.index)} states")
            all_rows = np.concatenate(self.rows)
            frontier = np.arange(before, len(self.index), dtype=np.int64)
        self.states = all_rows

    def _expand(self, e: int, idx: np.ndarray, states: np.ndarray) -> None:
        efa = self.efa
        opts = self.event_options[e]
        if not opts:
            return
        controllable = efa.events[e][1]
        plant_se = _all(efa.plant_needs.get(e, []), states)
        req_se = _all(efa.requirement_needs.get(e, []), states)
        enabled = {}
        for per_aut in opts:
            a = per_aut[0].automaton
            aut = efa.automata[a]
            any_en = np.zeros(len(states), dtype=bool)
            for o in per_aut:
                if o.edge is not None:
                    m = evaluate(aut.at(o.edge.source), states) != 0
                    m &= evaluate(o.edge.guard, states) != 0
                    enabled[id(o)] = m
                    any_en |= m
            for o in per_aut:
                if o.edge is None:
                    enabled[id(o)] = ~any_en
        bad = np.zeros(len(states), dtype=bool)
        for combo in itertools.product(*opts):
            m = plant_se.copy()
            for o in combo:
                m &= enabled[id(o)]
            if not m.any():
                continue
            rows = np.flatnonzero(m)
            src = states[rows]
            violates = any(o.violates for o in combo)
            tgt, havoc = move(efa, combo, src)
            if havoc is not None:  # an input variable takes any other value of its domain
                v = efa.variables[havoc]
                reps = []
                owner = []
                for val in range(v.low, v.high + 1):
                    sel = src[:, havoc] != val
                    t = tgt[sel].copy()
                    t[:, havoc] = val
                    reps.append(t)
                    owner.append(rows[sel])
                tgt = np.concatenate(reps)
                rows = np.concatenate(owner)
            error = ((tgt < self.low) | (tgt >= self.low + self.size)).any(axis=1)
            exists = error | _all(efa.plant_invariants, tgt)
            allowed = exists & ~error & req_se[rows] & (not violates)
            if not controllable:
                bad[rows[exists & ~allowed]] = True
            if allowed.any():
                target_idx, _ = self.add(tgt[allowed])
                self.src.append(idx[rows[allowed]])
                self.ev.append(np.full(int(allowed.sum()), e, dtype=np.int64))
                self.dst.append(target_idx)
        if bad.any():
            self.bad_src.append(idx[bad])

    def graph(self) -> ProductGraph:
        """The product graph with the virtual root as state ``n`` (its edges use event ``len(events)``)."""
        n = len(self.index)
        efa = self.efa
        root = n
        cat = (lambda xs: np.concatenate(xs) if xs else np.zeros(0, dtype=np.int64))
        src = np.concatenate([cat(self.src), np.full(len(self.initial_index), root)])
        ev = np.concatenate([cat(self.ev), np.full(len(self.initial_index), len(efa.events))])
        dst = np.concatenate([cat(self.dst), self.initial_index])
        bad = np.zeros(n + 1, dtype=bool)
        bad[cat(self.bad_src)] = True
        bad[:n] |= ~_all(efa.requirement_invariants, self.states)
        marked = np.zeros(n + 1, dtype=bool)
        marked[:n] = _all(efa.marked, self.states)
        controllable = np.array([c for _, c in efa.events] + [True], dtype=bool)
        return ProductGraph(n + 1, root, src.astype(np.int64), ev.astype(np.int64), dst.astype(np.int64), marked,
                            bad, controllable)


def explore(efa: Efa, **kwargs: Any) -> tuple[Enumeration, ProductGraph]:
    en = Enumeration(efa, **kwargs)
    en.run()
    return en, en.graph()

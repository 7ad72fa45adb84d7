"""Normality and (relative) observability of a closed loop, decided on the twin plant, with a counterexample.

The twin of G' (:mod:`symsup.observation.graph`) runs two copies on lookalike strings s, s' (P(s) = P(s')): an
unobservable event moves one copy, an observable one moves both. With K̄ = L(G) ∩ L(E) the closed and
K = Lm(G) ∩ Lm(E) the marked language (E: the problem's specifications, e.g. a supervisor), s ∈ K̄ and
s' ∈ R (R = K̄, or C̄ for relative observability):

* K̄ is **normal** (K̄ = P⁻¹P(K̄) ∩ L(G)) iff no reachable pair lets s' leave K̄ while s stays in it: by an
  unobservable event of s' alone, or by an observable σ with sσ ∈ K̄, s'σ ∈ L(G) − K̄.
* K is **R-observable** iff at no reachable pair (i) sσ ∈ K̄, s'σ ∈ L(G) − K̄ for some σ ∈ Σ, or
  (ii) s ∈ K, s' ∈ Lm(G) − K.

The search is breadth first over pairs of states, so the counterexample's strings are shortest.
"""
from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from symsup.errors import InputError
from symsup.model.automaton import Automaton
from symsup.model.problem import Problem
from symsup.observation.graph import LabeledGraph, completed_product


@dataclass(frozen=True)
class Lookalikes:
    """Two strings with the same observation that a supervisor acting on observations cannot tell apart,
    though K requires different actions: after ``s`` the event ``event`` stays in K̄ (or ``s`` is in K),
    after ``s_prime`` it leaves (or ``s_prime`` is not in K)."""

    s: tuple[str, ...]
    s_prime: tuple[str, ...]
    event: str | None
    reason: str

    def as_json(self) -> dict:
        return {"s": list(self.s), "s_prime": list(self.s_prime), "event": self.event, "reason": self.reason}


def normality_counterexample(problem: Problem, unobservable: Iterable[str]) -> Lookalikes | None:
    """A shortest pair of lookalikes showing that K̄ = L(G) ∩ L(E) is not normal, else ``None``."""
    g = observed_product(problem, unobservable)
    return twin_search(g, g.inside, "normal")


def observability_counterexample(problem: Problem, unobservable: Iterable[str],
                                 relative_to: Sequence[Automaton] | None = None) -> Lookalikes | None:
    """A shortest pair of lookalikes showing that K = Lm(G) ∩ Lm(E) is not observable, else ``None``; with
    ``relative_to`` (specifications C1 … Ck), not C-observable for C = Lm(G) ∩ Lm(C1 ‖ … ‖ Ck)."""
    g = observed_product(problem, unobservable, relative_to or ())
    return twin_search(g, g.ambient if relative_to else g.inside, "observable")


def is_normal(problem: Problem, unobservable: Iterable[str]) -> bool:
    return normality_counterexample(problem, unobservable) is None


def is_observable(problem: Problem, unobservable: Iterable[str],
                  relative_to: Sequence[Automaton] | None = None) -> bool:
    return observability_counterexample(problem, unobservable, relative_to) is None


def observed_product(problem: Problem, unobservable: Iterable[str],
                     ambient: Sequence[Automaton] = ()) -> LabeledGraph:
    """G' of ``problem`` with Σo set from ``unobservable``."""
    g = completed_product(problem, ambient)
    g.observable = observable_mask(problem, unobservable)
    return g


def observable_mask(problem: Problem, unobservable: Iterable[str]) -> np.ndarray:
    """Σo as a mask over ``problem.events``; an unknown event name is an :class:`InputError`."""
    names = list(unobservable)
    unknown = sorted(set(names) - set(problem.event_index))
    if unknown:
        raise InputError(f"unobservable events that no plant has: {', '.join(unknown)}")
    mask = np.ones(len(problem.events), dtype=bool)
    mask[[problem.event_index[n] for n in names]] = False
    return mask


def twin_search(h: LabeledGraph, right: np.ndarray, kind: str) -> Lookalikes | None:
    """The shortest violation of ``kind`` (``"normal"`` or ``"observable"``) over lookalikes s ∈ K̄ and
    s' ∈ ``right``, breadth first over the twin's pairs (x, x'), coded x·n + x', one level at a time."""
    n = h.num_states
    if not (h.inside[h.initial] and right[h.initial]):
        return None
    table = h.successor_table()
    hidden, shown = np.flatnonzero(~h.observable).tolist(), np.flatnonzero(h.observable).tolist()
    seen = _Visited(n * n)
    start = np.array([h.initial * n + h.initial], dtype=np.int64)
    seen.add(start)
    levels = [(start, start, np.zeros(1, dtype=np.int8), np.zeros(1, dtype=np.int64))]  # code, parent, who, σ
    while len(levels[-1][0]):
        code = levels[-1][0]
        a, b = code // n, code % n
        ta, tb = table[a], table[b]  # successors of both copies, −1 where undefined
        a_stays = (ta >= 0) & h.inside[np.maximum(ta, 0)]
        b_leaves = (tb >= 0) & ~h.inside[np.maximum(tb, 0)]
        b_moves = (tb >= 0) & right[np.maximum(tb, 0)]
        bad = b_leaves & (~h.observable | a_stays) if kind == "normal" else a_stays & b_leaves
        hit = np.argwhere(bad)
        if len(hit):
            i, e = (int(v) for v in hit[0])
            return _lookalikes(h, levels, int(code[i]), e, "event")
        if kind == "observable":
            lost = np.flatnonzero(h.marked[a] & h.plant_marked[b] & ~h.marked[b])
            if len(lost):
                return _lookalikes(h, levels, int(code[lost[0]]), None, "marking")
        moves = []  # (new pair, parent pair, which copy moved: 0 s, 1 s', 2 both, σ)
        for e in hidden:
            ok = a_stays[:, e]
            moves.append((ta[ok, e] * n + b[ok], code[ok], 0, e))
            ok = b_moves[:, e]
            moves.append((a[ok] * n + tb[ok, e], code[ok], 1, e))
        for e in shown:
            ok = a_stays[:, e] & b_moves[:, e]
            moves.append((ta[ok, e] * n + tb[ok, e], code[ok], 2, e))
        new = np.concatenate([m[0] for m in moves]) if moves else np.zeros(0, dtype=np.int64)
        parent = np.concatenate([m[1] for m in moves]) if moves else np.zeros(0, dtype=np.int64)
        who = np.concatenate([np.full(len(m[0]), m[2], dtype=np.int8) for m in moves]) if moves \
            else np.zeros(0, dtype=np.int8)
        event = np.concatenate([np.full(len(m[0]), m[3], dtype=np.int64) for m in moves]) if moves \
            else np.zeros(0, dtype=np.int64)
        new, first = np.unique(new, return_index=True)  # sorted: the level is searched by code later
        fresh = ~seen.contains(new)
        new, first = new[fresh], first[fresh]
        seen.add(new)
        levels.append((new, parent[first], who[first], event[first]))
    return None


class _Visited:
    """A set of pair codes in [0, size): a bitmap while it fits in 256 MiB, else a Python set."""

    def __init__(self, size: int) -> None:
        self.bits = np.zeros((size + 7) // 8, dtype=np.uint8) if size <= 8 * 2 ** 28 else None
        self.codes: set[int] = set()

    def contains(self, codes: np.ndarray) -> np.ndarray:
        if self.bits is not None:
            return ((self.bits[codes >> 3] >> (codes & 7).astype(np.uint8)) & 1).astype(bool)
        return np.fromiter((c in self.codes for c in codes.tolist()), dtype=bool, count=len(codes))

    def add(self, codes: np.ndarray) -> None:
        if self.bits is not None:
            np.bitwise_or.at(self.bits, codes >> 3, (1 << (codes & 7)).astype(np.uint8))
        else:
            self.codes.update(codes.tolist())


def _lookalikes(h: LabeledGraph, levels: list, code: int, event: int | None, reason: str) -> Lookalikes:
    """Walk the parents back from ``code`` (in the last level) to the start pair."""
    names = h.event_names
    s: list[int] = []
    t: list[int] = []
    for new, parent, who, ev in reversed(levels[1:]):
        i = int(np.searchsorted(new, code))
        code, w, e = int(parent[i]), int(who[i]), int(ev[i])
        if w != 1:
            s.append(e)
        if w != 0:
            t.append(e)
    return Lookalikes(tuple(names[e] for e in reversed(s)), tuple(names[e] for e in reversed(t)),
                      None if event is None else names[event], reason)

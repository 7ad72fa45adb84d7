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
    s' ∈ ``right``, breadth first over the twin's pairs."""
    n = h.num_states
    if not (h.inside[h.initial] and right[h.initial]):
        return None
    table = h.successor_table()
    hidden, shown = np.flatnonzero(~h.observable), np.flatnonzero(h.observable)
    parent: dict[int, tuple[int, int, int] | None] = {h.initial * n + h.initial: None}
    a = b = np.array([h.initial], dtype=np.int64)
    while len(a):
        ta, tb = table[a], table[b]  # successors of both copies, −1 where undefined
        a_stays = (ta >= 0) & h.inside[np.maximum(ta, 0)]
        b_leaves = (tb >= 0) & ~h.inside[np.maximum(tb, 0)]
        b_moves = (tb >= 0) & right[np.maximum(tb, 0)]
        if kind == "normal":
            bad = b_leaves & (~h.observable | a_stays)
        else:
            bad = a_stays & b_leaves
        hit = np.argwhere(bad)
        if len(hit):
            i, e = (int(v) for v in hit[0])
            return _lookalikes(h, parent, int(a[i] * n + b[i]), e, "event")
        if kind == "observable":
            lost = np.flatnonzero(h.marked[a] & h.plant_marked[b] & ~h.marked[b])
            if len(lost):
                i = int(lost[0])
                return _lookalikes(h, parent, int(a[i] * n + b[i]), None, "marking")
        moves = []  # (new a, new b, parent pair, which copy moved: 0 s, 1 s', 2 both, event)
        for e in hidden:
            ok = a_stays[:, e]
            moves.append((ta[ok, e], b[ok], a[ok] * n + b[ok], 0, e))
            ok = b_moves[:, e]
            moves.append((a[ok], tb[ok, e], a[ok] * n + b[ok], 1, e))
        for e in shown:
            ok = a_stays[:, e] & b_moves[:, e]
            moves.append((ta[ok, e], tb[ok, e], a[ok] * n + b[ok], 2, e))
        new_a: list[int] = []
        new_b: list[int] = []
        for x, y, from_pair, who, e in moves:
            for xi, yi, pi in zip(x.tolist(), y.tolist(), from_pair.tolist()):
                code = xi * n + yi
                if code not in parent:
                    parent[code] = (pi, who, int(e))
                    new_a.append(xi)
                    new_b.append(yi)
        a, b = np.array(new_a, dtype=np.int64), np.array(new_b, dtype=np.int64)
    return None


def _lookalikes(h: LabeledGraph, parent: dict, code: int, event: int | None, reason: str) -> Lookalikes:
    names = h.event_names
    s: list[int] = []
    t: list[int] = []
    while (step := parent[code]) is not None:
        code, who, e = step
        if who != 1:
            s.append(e)
        if who != 0:
            t.append(e)
    return Lookalikes(tuple(names[e] for e in reversed(s)), tuple(names[e] for e in reversed(t)),
                      None if event is None else names[event], reason)

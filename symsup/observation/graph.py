"""The plant with its specification completed: G' = G ‖ Ē, whose closed language is all of L(G).

Ē_j is E_j with one more, unmarked state ⊥ (the *dump*) that every event of Σ_{E_j} undefined at a state leads
to, and that self-loops every event of Σ_{E_j}. So L(G') = L(G), and a string s ∈ L(G) lies in
K̄ = L(G) ∩ L(E) iff its state in G' has no component at ⊥. Partial observation needs this graph because a
lookalike of a string of K̄ may leave K̄ by a controllable event: normality and observability speak of all of
L(G), not only of the edges a specification allows.

A :class:`LabeledGraph` is the common carrier of the partial-observation algorithms: a deterministic automaton
as parallel edge arrays, with three state flags: ``inside`` (in K̄, resp. in the current candidate),
``marked`` (in K) and ``plant_marked`` (in Lm(G)), and ``ambient`` (in C̄, the closed language relative
observability is taken against: the prefixes of Lm(G) ∩ Lm(E) for the problem itself).
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from symsup.explicit.budget import Budget
from symsup.explicit.fixpoint import reach
from symsup.explicit.statespace import StateSpace
from symsup.model.automaton import Automaton
from symsup.model.problem import Problem

DUMP = "⊥"


@dataclass(eq=False)
class LabeledGraph:
    """States 0..n−1, x0 = ``initial``; edges ``src[i] --event[i]--> dst[i]``, deterministic; events are the
    problem's Σ in order, ``controllable[e]`` and ``observable[e]`` per event; ``base[x]`` the state of G'
    that x stands for (the identity on G' itself)."""

    num_states: int
    initial: int
    src: np.ndarray
    event: np.ndarray
    dst: np.ndarray
    inside: np.ndarray
    marked: np.ndarray
    plant_marked: np.ndarray
    ambient: np.ndarray
    base: np.ndarray
    controllable: np.ndarray
    observable: np.ndarray
    event_names: tuple[str, ...] = ()

    @property
    def num_edges(self) -> int:
        return int(self.src.shape[0])

    def successor_table(self) -> np.ndarray:
        """δ as ``int64[n, |Σ|]``, −1 where undefined."""
        t = np.full((self.num_states, len(self.controllable)), -1, dtype=np.int64)
        t[self.src, self.event] = self.dst
        return t


def complete(spec: Automaton, absorbing: bool = True) -> Automaton:
    """Ē: ``spec`` with the dump state ⊥ taking every event of its alphabet it leaves undefined; ⊥ self-loops
    them if ``absorbing``, else it is a dead end (enough where nothing after leaving the language matters)."""
    table = spec.table()
    dump = spec.num_states
    extra = [(int(q), int(e), dump) for q, e in zip(*np.nonzero(table < 0))]
    if absorbing:
        extra += [(dump, e, dump) for e in range(len(spec.events))]
    return Automaton(spec.name, spec.events, spec.states + (DUMP,), spec.initial, spec.marked,
                     spec.transitions + tuple(extra))


def completed_product(problem: Problem, ambient: Sequence[Automaton] = (),
                      budget: Budget | None = None) -> LabeledGraph:
    """G' = G ‖ Ē1 ‖ … ‖ Ēm (‖ the completed ``ambient`` automata C1 … Ck), enumerated: K̄ = the states with no
    specification component at ⊥, K = those of K̄ marked in every plant and specification, Lm(G) = those
    marked in every plant. C̄ = the prefixes of Lm(G) ∩ Lm(C) (of K, without ``ambient``). Every event is
    observable here (set ``observable`` afterwards).

    Only strings of K̄ or C̄ are ever continued: every state outside both is merged into one dead state, the
    last, ``OUT``, so the product is no larger than K̄ ∪ C̄ and its one-step exits."""
    extra = tuple(ambient)
    parts = problem.plants + tuple(complete(s, bool(extra)) for s in problem.specs) + \
        tuple(complete(s, False) for s in extra)
    space = StateSpace(Problem(parts).efa, budget)
    rows = space.states
    n, k, m = space.num_states, len(problem.plants), len(problem.specs)

    def inside(automata: Sequence[Automaton], first: int) -> np.ndarray:
        out = np.ones(n, dtype=bool)
        for j, a in enumerate(automata):
            out &= rows[:, first + j] < a.num_states
        return out

    def marked(automata: Sequence[Automaton], first: int) -> np.ndarray:
        out = np.ones(n, dtype=bool)
        for j, a in enumerate(automata):
            out &= np.append(a.marked_mask(), False)[rows[:, first + j]]
        return out

    plant_marked = marked(problem.plants, 0)
    in_k = inside(problem.specs, k)
    in_k_marked = in_k & plant_marked & marked(problem.specs, k)
    within = inside(extra, k + m) if extra else in_k
    goal = plant_marked & marked(extra, k + m) & within if extra else in_k_marked
    ambient = within & reach(n, space.dst, space.src, goal, within)
    # merge what is outside K̄ ∪ C̄ into OUT
    keep = in_k | ambient
    rows_kept = np.flatnonzero(keep)
    new = np.full(n, len(rows_kept), dtype=np.int64)
    new[rows_kept] = np.arange(len(rows_kept))
    live = keep[space.src]
    src, event, dst = new[space.src[live]], space.event[live].astype(np.int64), new[space.dst[live]]
    triples = np.unique(np.stack([src, event, dst], axis=1), axis=0) if len(src) else np.zeros((0, 3), np.int64)

    def flag(x: np.ndarray) -> np.ndarray:
        return np.append(x[rows_kept], False)

    controllable = np.array([e.controllable for e in problem.events], dtype=bool)
    initial = int(space.initial_index[0])
    return LabeledGraph(len(rows_kept) + 1, int(new[initial]), triples[:, 0], triples[:, 1], triples[:, 2],
                        flag(in_k), flag(in_k_marked), flag(plant_marked), flag(ambient),
                        np.arange(len(rows_kept) + 1), controllable, np.ones(len(controllable), dtype=bool),
                        tuple(e.name for e in problem.events))

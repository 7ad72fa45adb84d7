"""Supervisors under partial observation, explicitly: supC with normality or with relative observability.

Both work on G' = G ‖ Ē (:func:`~symsup.observation.graph.completed_product`), whose states carry K̄ and K.

* **Normal** (libFAUDES' ``SupConNorm``): the supremal K ⊆ Lm(G) ∩ Lm(E) with K̄ controllable and normal,
  K̄ = P⁻¹P(K̄) ∩ L(G). On H'' = G' × Obs(G') (:func:`~symsup.observation.observer.observer_product`) a
  candidate is a set S of pairs. Repeat: S ← supC on H'' with the pairs outside S bad (nonblocking,
  controllable, reachable); then remove every class that holds a pair outside S, because a string ending
  there has a lookalike in L(G) − K̄, so P⁻¹P(L(G) − K̄) contains every string of the class. Stop when no
  class is removed.
* **Relatively observable** (Cai, Zhang & Wonham 2015, TCT's ``supconrobs``): the supremal controllable
  nonblocking K ⊆ C that is C-observable, with the ambient C = supC(E, G) (TCT's choice, checked against it):
  for lookalikes s, s' (P(s) = P(s')) and σ ∈ Σ, (i) sσ ∈ K̄, s' ∈ C̄, s'σ ∈ L(G) ⇒ s'σ ∈ K̄ and
  (ii) s ∈ K, s' ∈ C̄ ∩ Lm(G) ⇒ s' ∈ K. Start from K = C; then repeat: T = the recognizer of K completed to
  L(G) (:func:`candidate`), H'' = T × Obs(T); in every class where (i) fails for σ, remove σ from every pair of
  K̄ in the class, where (ii) fails, unmark the class; K ← supC of what is left; stop when nothing fails. Each
  removal is necessary: a violation depends only on the end states of the lookalikes, and every string with
  the class's observation ends in the class.

The result is a :class:`~symsup.observation.supervisor.ObservedSupervisor`: the recognizer of K (minimised,
each state tied to its state of G') and the supervisor over the observations.
"""
from __future__ import annotations

import time
from functools import partial
from collections.abc import Callable, Iterable

import numpy as np

from symsup.errors import InputError
from symsup.explicit.budget import Budget
from symsup.explicit.fixpoint import supremal
from symsup.explicit.graph import ProductGraph
from symsup.model.problem import Problem
from symsup.observation.checks import observable_mask
from symsup.observation.graph import LabeledGraph, completed_product
from symsup.observation.observer import observer_product
from symsup.observation.supervisor import ObservedSupervisor
from symsup.reduction.supreduce import refine

OBSERVATIONS = ("normal", "relative")


def supervise(problem: Problem, unobservable: Iterable[str], observation: str = "normal", *,
              max_states: int | None = None, time_limit: float | None = None,
              progress: Callable[[str], None] | None = None) -> ObservedSupervisor:
    """The partial-observation supervisor of ``problem`` with Σuo = ``unobservable``; ``observation`` is
    ``"normal"`` (supremal controllable normal) or ``"relative"`` (supremal controllable relatively
    observable)."""
    if observation not in OBSERVATIONS:
        raise InputError(f"unknown observation {observation!r} (choose from {', '.join(OBSERVATIONS)})")
    budget = Budget(max_states, None, time_limit)
    t0 = time.perf_counter()
    g = completed_product(problem, budget=budget)
    g.observable = observable_mask(problem, unobservable)
    if g.observable.all():  # every language is normal and observable under P = id: K = supC(E, G)
        k, iterations = minimize(_supc_of_spec(g, budget)[1]), 0
    else:
        run = _normal if observation == "normal" else _relative
        k, iterations = run(g, budget, progress or (lambda _: None))
    stats = {"iterations": iterations, "product_states": g.num_states, "seconds": round(time.perf_counter() - t0, 6)}
    return ObservedSupervisor(problem, g, k, observation, stats)


def _supc(h: LabeledGraph, allowed: np.ndarray, bad: np.ndarray, marked: np.ndarray,
          budget: Budget) -> np.ndarray:
    """supC on ``h`` using only the edges in ``allowed``, with ``bad`` states forbidden."""
    graph = ProductGraph(h.num_states, h.initial, h.src[allowed], h.event[allowed], h.dst[allowed], marked, bad,
                         h.controllable)
    return supremal(graph, budget=budget)


def _supc_of_spec(g: LabeledGraph, budget: Budget) -> tuple[np.ndarray, LabeledGraph]:
    """supC(E, G) on G': its states (a mask) and its recognizer."""
    every = np.ones(g.num_edges, dtype=bool)
    keep = _supc(g, every, ~g.inside, g.marked, budget)
    return keep, restrict(g, keep, every)


def _normal(g: LabeledGraph, budget: Budget, progress: Callable[[str], None]) -> tuple[LabeledGraph, int]:
    inside = g.inside
    h, klass, obs = observer_product(g, budget, lambda members: bool(inside[members].all()))
    progress(f"normal: G' has {g.num_states} states, G' × Obs(G') {h.num_states} pairs in {obs.num_classes} "
             "classes")
    keep = h.inside.copy()
    every = np.ones(h.num_edges, dtype=bool)
    iterations = 0
    while True:
        iterations += 1
        keep = _supc(h, every, ~keep, h.marked, budget)
        touched = np.zeros(obs.num_classes, dtype=bool)
        touched[klass[~keep]] = True
        fewer = keep & ~touched[klass]
        progress(f"normal: iteration {iterations}, {int(fewer.sum())} pairs left")
        if (fewer == keep).all():
            return minimize(restrict(h, keep, every)), iterations
        keep = fewer


def _relative(g: LabeledGraph, budget: Budget, progress: Callable[[str], None]) -> tuple[LabeledGraph, int]:
    ambient, k = _supc_of_spec(g, budget)  # C = supC(E, G), a set of states of G'
    iterations = 0
    while True:
        iterations += 1
        budget.check_time("the relative-observability fixpoint")
        if k.num_states == 0:
            return k, iterations
        t = candidate(g, k, ambient)
        h, klass, obs = observer_product(t, budget, partial(_any_inside, t.inside))
        cut, unmark = violations(h, klass, obs.num_classes)
        progress(f"relative: iteration {iterations}, K has {k.num_states} states, {int(cut.sum())} transitions "
                 f"and {int(unmark.sum())} markings removed")
        if not cut.any() and not unmark.any():
            return k, iterations
        allowed = ~cut
        bad = ~h.inside
        bad[h.src[cut & ~h.controllable[h.event]]] = True  # a plant's uncontrollable event may not be cut
        h.marked = h.marked & ~unmark
        keep = _supc(h, allowed, bad, h.marked, budget)
        k = minimize(restrict(h, keep, allowed))


def _any_inside(inside: np.ndarray, members: np.ndarray) -> bool:
    return bool(inside[members].any())


def violations(h: LabeledGraph, klass: np.ndarray, num_classes: int) -> tuple[np.ndarray, np.ndarray]:
    """C-observability on H'' = T × Obs(T): the edges of K̄ to cut (every σ-edge of K̄ in a class where (i)
    fails for σ) and the pairs to unmark (those of K in a class where (ii) fails)."""
    num_events = len(h.controllable)
    c, e = klass[h.src], h.event
    stays = h.inside[h.src] & h.inside[h.dst]
    cell = c * num_events + e
    enabled = np.zeros(num_classes * num_events, dtype=bool)  # some sσ ∈ K̄ in the class
    enabled[cell[stays]] = True
    refused = np.zeros(num_classes * num_events, dtype=bool)  # some s' ∈ C̄ with s'σ ∈ L(G) − K̄
    refused[cell[h.ambient[h.src] & ~stays]] = True
    failed = enabled & refused
    cut = stays & failed[cell]
    in_k = h.inside & h.marked
    has_k = np.zeros(num_classes, dtype=bool)
    has_k[klass[in_k]] = True
    missed = np.zeros(num_classes, dtype=bool)
    missed[klass[h.ambient & h.plant_marked & ~in_k]] = True
    unmark = in_k & (has_k & missed)[klass]
    return cut, unmark


def restrict(h: LabeledGraph, keep: np.ndarray, allowed: np.ndarray) -> LabeledGraph:
    """The sub-automaton of the states in ``keep`` and the ``allowed`` edges between them, renumbered."""
    rows = np.flatnonzero(keep)
    new = np.full(h.num_states, -1, dtype=np.int64)
    new[rows] = np.arange(len(rows))
    e = allowed & keep[h.src] & keep[h.dst]
    initial = int(new[h.initial]) if len(rows) and keep[h.initial] else 0
    return LabeledGraph(len(rows), initial, new[h.src[e]], h.event[e], new[h.dst[e]], h.inside[rows],
                        h.marked[rows], h.plant_marked[rows], h.ambient[rows], h.base[rows], h.controllable,
                        h.observable, h.event_names)


def candidate(g: LabeledGraph, k: LabeledGraph, ambient: np.ndarray) -> LabeledGraph:
    """T: the recognizer ``k`` of K̄ (its states tied to G' by ``base``) completed to L(G): every event G'
    allows at a state of K̄ that K̄ does not lead to a copy of G' (the strings of L(G) − K̄). C̄ is the set of
    strings whose path in G' stays in the states ``ambient``: the copy keeps only the edges among them, so a
    string that leaves C̄ stops (nothing after it matters). ``inside`` marks K̄, ``marked`` K, ``ambient`` C̄."""
    n = k.num_states
    table = k.successor_table()
    gs = g.successor_table()
    rows, evs = np.nonzero((gs[k.base] >= 0) & (table < 0))  # G' allows σ at base(r), K̄ does not
    within = ambient[g.src] & ambient[g.dst]
    src = np.concatenate([k.src, rows, n + g.src[within]])
    event = np.concatenate([k.event, evs, g.event[within]])
    dst = np.concatenate([k.dst, n + gs[k.base[rows], evs], n + g.dst[within]])
    inside = np.concatenate([np.ones(n, dtype=bool), np.zeros(g.num_states, dtype=bool)])
    marked = np.concatenate([k.marked, np.zeros(g.num_states, dtype=bool)])
    base = np.concatenate([k.base, g.base])
    return LabeledGraph(n + g.num_states, k.initial, src, event, dst, inside, marked,
                        g.plant_marked[base], np.concatenate([np.ones(n, dtype=bool), ambient]), base, g.controllable,
                        g.observable, g.event_names)


def minimize(k: LabeledGraph) -> LabeledGraph:
    """The coarsest quotient of ``k`` that keeps its languages and each state's ``base``: Moore's partition
    refinement (:func:`symsup.reduction.supreduce.refine`) from the blocks of equal (base, marked)."""
    if k.num_states == 0:
        return k
    block = refine(k.base * 2 + k.marked, k.successor_table())
    count = int(block.max()) + 1
    first = np.unique(block, return_index=True)[1]
    triples = np.unique(np.stack([block[k.src], k.event, block[k.dst]], axis=1), axis=0) if k.num_edges \
        else np.zeros((0, 3), dtype=np.int64)
    return LabeledGraph(count, int(block[k.initial]), triples[:, 0], triples[:, 1], triples[:, 2],
                        k.inside[first], k.marked[first], k.plant_marked[first], k.ambient[first], k.base[first],
                        k.controllable, k.observable, k.event_names)

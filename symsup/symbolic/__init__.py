"""The symbolic supC engine: BDDs over a binary encoding of the product G ‖ E.

``synthesize(problem)`` encodes each component's state in ⌈log2 n⌉ variables (current and next interleaved,
see :mod:`.encoding`), builds the per-event partitioned relation (:mod:`.relations`), runs the supC fixpoints
(:mod:`.fixpoints`) and returns a :class:`SymbolicSupervisor` holding X, the guards g_σ (σ ∈ Σc) and the
layout.
"""
from __future__ import annotations

import time
from typing import Callable

from symsup.errors import BudgetExceeded
from symsup.model.problem import Problem
from symsup.symbolic.backend import BACKENDS, make_backend
from symsup.symbolic.encoding import Encoding
from symsup.symbolic.fixpoints import FIXPOINT_ORDERS, STRATEGIES, Budget, Explorer, parse_order, supc
from symsup.symbolic.guards import compute_guards
from symsup.symbolic.ordering import ORDERS, component_order
from symsup.symbolic.relations import Relations
from symsup.symbolic.supervisor import SymbolicSupervisor

__all__ = ["synthesize", "plant_states", "SymbolicSupervisor", "Encoding", "BACKENDS", "ORDERS", "STRATEGIES",
           "FIXPOINT_ORDERS"]


def synthesize(problem: Problem, *, backend: str = "cudd", order: str = "force", strategy: str = "saturation",
               fixpoint_order: str = "reach-ctrl-nb-reach", reorder: bool = False,
               max_nodes: int | None = None, time_limit: float | None = None,
               progress: Callable[[str], None] | None = None) -> SymbolicSupervisor:
    """supC(E, G) of ``problem`` with BDDs.

    ``backend``: ``cudd`` or ``autoref``; ``order``: a static component order (``model``, ``force``,
    ``cuthill-mckee``); ``reorder``: also let the BDD package sift variables dynamically; ``strategy``:
    ``chaining`` or ``saturation``; ``fixpoint_order``: one of :data:`FIXPOINT_ORDERS`.  ``max_nodes`` (live
    BDD nodes) and ``time_limit`` (seconds) raise :class:`symsup.errors.BudgetExceeded` when passed;
    ``progress`` receives one-line status messages.
    """
    try:
        return _synthesize(problem, backend, order, strategy, fixpoint_order, reorder, max_nodes, time_limit,
                           progress)
    except BudgetExceeded as exc:
        failure = BudgetExceeded(str(exc))
    raise failure  # outside the handler, so the engine's frames (and BDDs) are freed before the manager


def _synthesize(problem: Problem, backend: str, order: str, strategy: str, fixpoint_order: str, reorder: bool,
                max_nodes: int | None, time_limit: float | None,
                progress: Callable[[str], None] | None) -> SymbolicSupervisor:
    if strategy not in STRATEGIES:
        raise ValueError(f"unknown strategy {strategy!r} (choose from {', '.join(STRATEGIES)})")
    parse_order(fixpoint_order)
    t0 = time.perf_counter()
    enc = Encoding(problem, component_order(problem, order))
    b = make_backend(backend, enc.variables)
    enc.bind(b)
    budget = Budget(b, max_nodes, time_limit, progress)
    if reorder:
        b.configure_reordering(True)
    rels = Relations(problem, enc, b)
    seconds = {"encode": time.perf_counter() - t0}
    budget.tick("encoding", 0, force=True, image=False)
    explorer = Explorer(b, strategy, budget)
    reach, _, space, rounds = supc(b, explorer, rels.clusters, enc.valid(), rels.initial, rels.marked, rels.bad,
                            fixpoint_order, seconds)
    t = time.perf_counter()
    guards = compute_guards(b, rels, reach)
    seconds["guards"] = time.perf_counter() - t
    if reorder:
        b.configure_reordering(False)
    stats = {"peak_nodes": max(budget.peak, b.peak_nodes()), "images": budget.images,
             "iterations": {"supc": rounds, **explorer.iterations}, "phase_seconds": seconds,
             "bdd_vars": len(enc.variables), "clusters": len(rels.clusters), "backend": b.name,
             "order": order, "strategy": strategy, "fixpoint_order": fixpoint_order}
    if parse_order(fixpoint_order)[0]:
        stats["product_states"] = b.count(space, list(enc.current_vars))
    return SymbolicSupervisor(problem, b, enc, rels, reach, guards, stats,
                              reachable=parse_order(fixpoint_order)[2])


def plant_states(problem: Problem, *, backend: str = "cudd", order: str = "force", strategy: str = "saturation",
                 reorder: bool = False, max_nodes: int | None = None, time_limit: float | None = None,
                 progress: Callable[[str], None] | None = None, **_ignored) -> int:
    """Exact number of reachable states of the plant product G = G1 ‖ … ‖ Gn, by symbolic forward
    reachability over the plants alone (the specifications play no part).  Options as for
    :func:`synthesize` (``fixpoint_order`` and other synthesis-only options are accepted and ignored)."""
    try:
        return _plant_states(Problem(problem.plants), backend, order, strategy, reorder, max_nodes, time_limit,
                             progress)
    except BudgetExceeded as exc:
        failure = BudgetExceeded(str(exc))
    raise failure


def _plant_states(plant: Problem, backend: str, order: str, strategy: str, reorder: bool,
                  max_nodes: int | None, time_limit: float | None,
                  progress: Callable[[str], None] | None) -> int:
    if strategy not in STRATEGIES:
        raise ValueError(f"unknown strategy {strategy!r} (choose from {', '.join(STRATEGIES)})")
    enc = Encoding(plant, component_order(plant, order))
    b = make_backend(backend, enc.variables)
    enc.bind(b)
    budget = Budget(b, max_nodes, time_limit, progress)
    if reorder:
        b.configure_reordering(True)
    rels = Relations(plant, enc, b)
    reach = Explorer(b, strategy, budget).forward(rels.initial, None, rels.clusters, "reach(G)")
    return b.count(reach, list(enc.current_vars))

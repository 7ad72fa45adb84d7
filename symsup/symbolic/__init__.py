"""The symbolic supC engine: BDDs over a binary encoding of the model's states, for problems and CIF alike.

``synthesize(model)`` compiles a :class:`~symsup.model.problem.Problem` to its EFA (``problem.efa``), encodes
each variable in ⌈log2 n⌉ BDD variables (current and next interleaved, :mod:`.encoding`), builds the per-event
partitioned relation (:mod:`.relations`), runs the supC fixpoints (:mod:`.fixpoints`) and returns a
:class:`SymbolicSupervisor`, which derives the guards (:mod:`.guards`) on first use.
"""
from __future__ import annotations

import time
import traceback
from typing import TypeVar
from collections.abc import Callable

from symsup.model.efa import Efa
from symsup.model.problem import Problem
from symsup.symbolic.backend import BACKENDS, make_backend
from symsup.symbolic.encoding import Encoding
from symsup.symbolic.fixpoints import (DEFAULT_FIXPOINT_ORDER, DEFAULT_STRATEGY, FIXPOINT_ORDERS, STRATEGIES, Budget,
                                       Explorer, parse_order, supc)
from symsup.symbolic.ordering import DEFAULT_ORDER, ORDERS, variable_order
from symsup.symbolic.relations import Relations
from symsup.symbolic.saturation import native_enabled
from symsup.symbolic.supervisor import SymbolicSupervisor

__all__ = ["synthesize", "plant_states", "SymbolicSupervisor", "Encoding", "BACKENDS", "ORDERS", "STRATEGIES",
           "FIXPOINT_ORDERS", "DEFAULT_ORDER", "DEFAULT_STRATEGY"]

T = TypeVar("T")
Progress = Callable[[str], None]


def freeing(run: Callable[[], T]) -> T:
    """``run()``; on failure its frames' locals (BDD nodes) are cleared before the exception travels on.

    Left to the cycle collector (when a caller keeps the exception, as pytest.raises does), the manager may be
    freed before its nodes: dd then reports "Still N nodes referenced upon shutdown" and leaks it."""
    try:
        return run()
    except BaseException as exc:
        traceback.clear_frames(exc.__traceback__)
        raise


def setup(model: Efa, backend: str, order: str, reorder: bool, max_nodes: int | None,
           time_limit: float | None, progress: Progress | None) -> tuple[Encoding, Relations, Budget]:
    """Manager, encoding, relations and budget of one run; the budget's time counts from the variable order on
    and is checked while the relations are built."""
    start = time.perf_counter()
    enc = Encoding(model, variable_order(model, order))
    b = make_backend(backend, enc.variables)
    budget = Budget(b, max_nodes, time_limit, progress, start)

    def check() -> None:
        budget.tick("encoding", 0, image=False)
    enc.bind(b, check)
    if reorder:
        b.keep_adjacent(zip(enc.current_vars, enc.next_vars))  # saturation walks each bit with its next copy
        b.configure_reordering(True)
    return enc, Relations(model, enc, b, check), budget


def synthesize(model: Problem | Efa, *, backend: str = "cudd", order: str = DEFAULT_ORDER,
               strategy: str = DEFAULT_STRATEGY, fixpoint_order: str = DEFAULT_FIXPOINT_ORDER,
               reorder: bool = False, max_nodes: int | None = None, time_limit: float | None = None,
               progress: Progress | None = None) -> SymbolicSupervisor:
    """supC(E, G) of ``model`` with BDDs.

    ``backend``: ``cudd`` or ``autoref``; ``order``: a static variable order (:data:`ORDERS`); ``reorder``: also
    let the BDD package sift variables dynamically; ``strategy``: ``chaining`` or ``saturation``;
    ``fixpoint_order``: one of :data:`FIXPOINT_ORDERS`.  ``max_nodes`` (live BDD nodes) and ``time_limit``
    (seconds) raise :class:`symsup.errors.BudgetExceeded` when passed; ``progress`` receives one-line status
    messages.  Options are validated by :func:`symsup.synthesis.synthesize`, the public entry point.
    """
    problem = model if isinstance(model, Problem) else None
    efa = model.efa if isinstance(model, Problem) else model
    return freeing(lambda: _synthesize(efa, problem, backend, order, strategy, fixpoint_order, reorder,
                                        max_nodes, time_limit, progress))


def _synthesize(model: Efa, problem: Problem | None, backend: str, order: str, strategy: str,
                fixpoint_order: str, reorder: bool, max_nodes: int | None, time_limit: float | None,
                progress: Progress | None) -> SymbolicSupervisor:
    t0 = time.perf_counter()
    enc, rels, budget = setup(model, backend, order, reorder, max_nodes, time_limit, progress)
    b = rels.b
    seconds = {"encode": time.perf_counter() - t0}
    budget.tick("encoding", 0, force=True, image=False)
    explorer = Explorer(b, strategy, budget)
    try:
        reach, _, space, rounds = supc(b, explorer, rels.clusters, rels.valid, rels.initial, rels.marked,
                                       rels.bad, fixpoint_order, seconds)
    finally:
        if reorder:
            b.configure_reordering(False)
    first, _, last = parse_order(fixpoint_order)
    stats = {"peak_nodes": max(budget.peak, b.peak_nodes()), "images": budget.images,
             "iterations": {"supc": rounds, **explorer.iterations}, "phase_seconds": seconds,
             "bdd_vars": len(enc.variables), "clusters": len(rels.clusters), "backend": b.name,
             "order": order, "strategy": strategy, "fixpoint_order": fixpoint_order, "reorder": reorder,
             "reachable": last, "kernel": "native" if strategy == "saturation" and native_enabled(b) else "python"}
    if first:
        stats["product_states"] = b.count(space, list(enc.current_vars))
    return SymbolicSupervisor(model, problem, b, enc, rels, reach, None, stats, reachable=last)


def plant_states(model: Problem | Efa, *, backend: str = "cudd", order: str = DEFAULT_ORDER,
                 strategy: str = DEFAULT_STRATEGY, reorder: bool = False, max_nodes: int | None = None,
                 time_limit: float | None = None, progress: Progress | None = None, **_ignored) -> int:
    """Exact number of reachable states of the plant G alone (requirements play no part), by symbolic forward
    reachability; the requirements' own variables are projected away.  Options as for :func:`synthesize`
    (synthesis-only options such as ``fixpoint_order`` are accepted and ignored)."""
    efa = Problem(model.plants).efa if isinstance(model, Problem) else model.plant_part()
    hidden = [] if isinstance(model, Problem) else model.requirement_variables()

    def run() -> int:
        enc, rels, budget = setup(efa, backend, order, reorder, max_nodes, time_limit, progress)
        b = rels.b
        reach = Explorer(b, strategy, budget).forward(rels.initial, None, rels.clusters, "reach(G)")
        drop = [n for i in hidden for n in enc.components[i].current]
        keep = [n for n in enc.current_vars if n not in set(drop)]
        return b.count(b.exist(drop, reach), keep)
    return freeing(run)

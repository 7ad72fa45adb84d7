"""Explicit supC(E, G): product, fixpoint, and the supervisor (S, Ψ) as arrays."""
from __future__ import annotations

import time
from typing import Callable

import numpy as np

from symsup.explicit.fixpoint import supremal
from symsup.explicit.product import enabled, explore, local_tables, product_graph
from symsup.model.problem import Problem
from symsup.supervisor import ExplicitSupervisor


def synthesize(problem: Problem, progress: Callable[[str], None] | None = None) -> ExplicitSupervisor:
    """The supervisor realising supC(E, G) for ``problem`` (plants G, specifications E), explicitly.

    S's states are the kept product states renumbered in breadth-first order from x0 (so x0 = 0);
    Ψ(σ, x) = 0 exactly for σ ∈ Σc enabled by every plant at x but not by S.
    """
    t0 = time.perf_counter()
    prod, graph = product_graph(problem, progress)
    t1 = time.perf_counter()
    stats: dict = {}
    keep = supremal(graph, progress, stats)
    t2 = time.perf_counter()

    old = np.flatnonzero(keep)
    new_of_old = np.full(graph.num_states, -1, dtype=np.int64)
    new_of_old[old] = np.arange(len(old))  # kept states in discovery (BFS) order: x0 stays 0
    inside = keep[graph.src] & keep[graph.dst]
    num_events = len(problem.events)
    nxt = np.full((len(old), num_events), -1, dtype=np.int32)
    nxt[new_of_old[graph.src[inside]], graph.event[inside]] = new_of_old[graph.dst[inside]]
    states = prod.states[old]
    plant_enabled = enabled(local_tables(problem.plants, problem.events), states, num_events)
    controllable = np.array([e.controllable for e in problem.events], dtype=bool)
    disabled = plant_enabled & (nxt < 0) & controllable[None, :]
    stats.update(product_states=int(graph.num_states), product_transitions=int(graph.num_edges),
                 seconds_product=round(t1 - t0, 6), seconds_fixpoint=round(t2 - t1, 6))
    return ExplicitSupervisor(problem, states, nxt, graph.marked[old], disabled, stats)


def plant_states(problem: Problem) -> int:
    """Number of reachable states of the plant product G = G1 ‖ … ‖ Gn."""
    prod, _ = explore(problem.plants, problem.events)
    return int(len(prod.states))

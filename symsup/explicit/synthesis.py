"""Explicit supC: enumerate the model's reachable state space, run the supC fixpoint, keep S as arrays.

X is the set of kept states (those of supC(E, G) reachable from the kept initial states) in enumeration order,
so X0 comes first; ξ is the enumerated transitions between kept states.
"""
from __future__ import annotations

import time
from typing import Callable

import numpy as np

from symsup.explicit.budget import Budget
from symsup.explicit.fixpoint import supremal
from symsup.explicit.index import WORD_BITS
from symsup.explicit.statespace import StateSpace
from symsup.explicit.supervisor import ExplicitSupervisor
from symsup.model.efa import Efa
from symsup.model.problem import Problem


def synthesize(model: Problem | Efa, *, max_states: int | None = None, time_limit: float | None = None,
               progress: Callable[[str], None] | None = None, max_bytes: int | None = None,
               word_bits: int = WORD_BITS) -> ExplicitSupervisor:
    """The supervisor realising supC(E, G) for ``model`` (a problem is compiled with ``problem.efa``).

    Budget (:class:`~symsup.explicit.budget.Budget`): ``max_states`` states, ``max_bytes`` of estimated memory
    (default half the physical memory), ``time_limit`` seconds; ``word_bits`` bounds the bits of one code word
    (:class:`~symsup.explicit.index.StateCoder`; smaller values force multi-word codes).
    """
    problem = model if isinstance(model, Problem) else None
    efa = model.efa if isinstance(model, Problem) else model
    budget = Budget(max_states, max_bytes, time_limit)
    t0 = time.perf_counter()
    space = StateSpace(efa, budget, progress, word_bits)
    graph = space.graph(root=len(space.initial_index) != 1)  # a root only to choose among initial states
    t1 = time.perf_counter()
    stats: dict = {}
    keep = supremal(graph, progress, stats, budget)[:space.num_states]
    t2 = time.perf_counter()
    rows = np.flatnonzero(keep)
    row_of = np.full(space.num_states, -1, dtype=np.int64)
    row_of[rows] = np.arange(len(rows))
    inside = keep[space.src] & keep[space.dst]
    num_init = len(space.initial_index)  # the initial states are the first ones enumerated
    stats.update(iterations={"supc": stats["iterations"]}, product_states=space.num_states,
                 product_transitions=space.num_edges, phase_seconds={"product": t1 - t0, "fixpoint": t2 - t1},
                 seconds_product=round(t1 - t0, 6), seconds_fixpoint=round(t2 - t1, 6))
    return ExplicitSupervisor(efa, problem, space.states[rows], row_of[space.src[inside]], space.event[inside],
                              row_of[space.dst[inside]], space.marked[rows], int(keep[:num_init].sum()), num_init,
                              space.stepper, space.coder, stats)


def plant_states(model: Problem | Efa, *, max_states: int | None = None, time_limit: float | None = None,
                 progress: Callable[[str], None] | None = None) -> int:
    """The number of reachable states of the plant alone (for a problem: G = G1 ‖ … ‖ Gn), counted over the
    variables that requirement automata do not own."""
    efa = model.efa if isinstance(model, Problem) else model
    space = StateSpace(efa.plant_part(), Budget(max_states, None, time_limit), progress)
    owned = efa.requirement_variables()
    rows = space.states
    if not owned or not (rows[:, owned] != rows[:1, owned]).any():
        return space.num_states
    plant_vars = [v for v in range(len(efa.variables)) if v not in set(owned)]
    return int(len(np.unique(rows[:, plant_vars], axis=0)))

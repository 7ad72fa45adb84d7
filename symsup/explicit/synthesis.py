"""Explicit supC: enumerate the model's reachable state space, run the supC fixpoint, keep S as arrays.

X is the set of kept states (those of supC(E, G) reachable from the kept initial states) in enumeration order,
so X0 comes first; ξ is the enumerated transitions between kept states.
"""
from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from symsup.explicit.budget import Budget
from symsup.explicit.fixpoint import supremal
from symsup.explicit.index import WORD_BITS, StateCoder, make_index
from symsup.explicit.statespace import CHUNK, StateSpace
from symsup.explicit.supervisor import ExplicitSupervisor
from symsup.model.efa import Efa
from symsup.model.problem import Problem

EDGE_BLOCK = 1 << 20  # transitions renumbered per time check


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
    src, event, dst = [], [], []
    for lo in range(0, space.num_edges, EDGE_BLOCK):  # ξ: the transitions between kept states, renumbered
        budget.check_time("the supervisor")
        s, e, d = (a[lo:lo + EDGE_BLOCK] for a in (space.src, space.event, space.dst))
        inside = keep[s] & keep[d]
        src.append(row_of[s[inside]])
        event.append(e[inside])
        dst.append(row_of[d[inside]])
    num_init = len(space.initial_index)  # the initial states are the first ones enumerated
    stats.update(iterations={"supc": stats["iterations"]}, product_states=space.num_states,
                 product_transitions=space.num_edges, phase_seconds={"product": t1 - t0, "fixpoint": t2 - t1},
                 seconds_product=round(t1 - t0, 6), seconds_fixpoint=round(t2 - t1, 6))
    joined = (lambda parts, dt: np.concatenate(parts) if parts else np.zeros(0, dtype=dt))
    return ExplicitSupervisor(efa, problem, space.states[rows], joined(src, np.int64), joined(event, np.int32),
                              joined(dst, np.int64), space.marked[rows], int(keep[:num_init].sum()), num_init,
                              space.stepper, space.coder, stats)


def plant_states(model: Problem | Efa, *, max_states: int | None = None, time_limit: float | None = None,
                 progress: Callable[[str], None] | None = None) -> int:
    """The number of reachable states of the plant alone (for a problem: G = G1 ‖ … ‖ Gn), counted over the
    variables that requirement automata do not own."""
    efa = model.efa if isinstance(model, Problem) else model
    budget = Budget(max_states, None, time_limit)
    space = StateSpace(efa.plant_part(), budget, progress)
    owned = efa.requirement_variables()
    rows = space.states
    if not owned or not (rows[:, owned] != rows[:1, owned]).any():
        return space.num_states
    plant_vars = [v for v in range(len(efa.variables)) if v not in set(owned)]
    coder = StateCoder(space.low[plant_vars], space.size[plant_vars])
    index = make_index(coder, budget.max_bytes)
    for lo in range(0, len(rows), CHUNK):  # the distinct projections, counted by an index
        budget.check_time("the plant count")
        index.insert(coder.encode(rows[lo:lo + CHUNK, plant_vars]))
    return index.count

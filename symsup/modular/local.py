"""One module's synthesis, as a task that a worker process runs: S_M = supC(E_M, G_M) in a fresh engine.

The task takes and returns plain data only (automata, arrays), so that it can travel to a Dask worker and back;
each call builds its own BDD manager (symbolic) or state index (explicit).
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from symsup.model.automaton import Automaton
from symsup.model.problem import Problem


@dataclass(frozen=True)
class LocalTask:
    """What a worker needs: the module's name, its local plant and specification automata, the engine."""

    name: str
    plants: tuple[Automaton, ...]
    specs: tuple[Automaton, ...]
    method: str
    options: tuple[tuple[str, Any], ...] = ()


@dataclass(frozen=True)
class LocalResult:
    """S_M as an automaton over Σ(G_M) (state k is row k of ``rows``: one state per local plant automaton, then
    per specification of the module), with its size and the task's wall seconds."""

    name: str
    automaton: Automaton
    rows: np.ndarray
    controlled_states: int
    controlled_transitions: int
    seconds: float
    stats: dict[str, Any]


def synthesize_local(task: LocalTask) -> LocalResult:
    """supC(E_M, G_M) by ``task.method`` (``symsup.synthesize``), returned as :class:`LocalResult`."""
    from symsup.synthesis import synthesize
    t0 = time.perf_counter()
    sup = synthesize(Problem(task.plants, task.specs), method=task.method, **dict(task.options))
    rows = sup.state_tuples() if not sup.empty else np.zeros((0, len(task.plants) + len(task.specs)), np.int64)
    automaton = sup.to_automaton(f"S_{task.name}")
    return LocalResult(task.name, automaton, np.asarray(rows, dtype=np.int64), int(sup.controlled_states),
                       int(sup.controlled_transitions), time.perf_counter() - t0,
                       {k: v for k, v in sup.stats.items() if isinstance(v, (int, float, str))})

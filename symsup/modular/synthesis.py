"""Local modular synthesis (de Queiroz & Cury 2000) with a nonconflict check of the local supervisors.

For a problem with plant G = G_1 ‖ … ‖ G_n and specifications E_1 … E_m: the modules M_j and their local plants
G_{M_j} (:mod:`.decompose`); S_j = supC(E_{M_j}, G_{M_j}) per module, each a task in a fresh engine, run in
this process or on Dask (:mod:`.parallel`); then the closed loop C = G ‖ S_1 ‖ … ‖ S_k checked symbolically
(:mod:`.nonconflict`).  When the S_j are nonconflicting, L(C) = L(supC(E, G)/G) and Lm(C) = Lm(supC(E, G)/G).
"""
from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

from symsup.errors import InputError
from symsup.modular.decompose import Module, modules as find_modules
from symsup.modular.local import LocalTask, synthesize_local
from symsup.modular.nonconflict import ClosedLoop
from symsup.modular.parallel import run_tasks
from symsup.modular.result import ModularResult
from symsup.model.problem import Problem

ENGINES = ("symbolic", "explicit")


def synthesize_modular(problem: Problem, method: str = "symbolic", scheduler: str | None = None,
                       workers: int | None = None, parallel: bool = True,
                       groups: Sequence[Sequence[str]] | None = None, time_limit: float | None = None,
                       **options: Any) -> ModularResult:
    """Local supervisors of ``problem`` by ``method`` (``symsup.synthesize``'s engine, with ``options``) and
    their nonconflict check.

    ``groups``: the modules as lists of specification names (default: one module per specification).
    ``scheduler`` (a Dask scheduler address), ``workers`` (LocalCluster size, default one per core) and
    ``parallel`` choose where the module tasks run (:func:`symsup.modular.parallel.run_tasks`).
    ``time_limit`` (seconds) bounds each local synthesis and the check, each on its own
    (:class:`symsup.errors.BudgetExceeded`).  ``stats``: ``module_seconds`` (the modules' seconds summed),
    ``max_module_states``, ``nonconflict_seconds`` and ``seconds`` (wall time of the call).
    """
    check_problem(problem, method)
    return run_modules(problem, find_modules(problem, groups), method, scheduler, workers, parallel, time_limit,
                       options)


def check_problem(problem: Problem, method: str) -> None:
    if method not in ENGINES:
        raise InputError(f"method: {method!r} is not one of {', '.join(ENGINES)}")
    if not isinstance(problem, Problem):
        raise InputError(f"modular synthesis takes a Problem (plants and specifications), not a "
                         f"{type(problem).__name__}")


def run_modules(problem: Problem, mods: list[Module], method: str, scheduler: str | None, workers: int | None,
                parallel: bool, time_limit: float | None, options: dict[str, Any]) -> ModularResult:
    """S_j = supC(E_{M_j}, G_{M_j}) for the given modules, as tasks, then the check of their conjunction."""
    t0 = time.perf_counter()
    opts = dict(options, **({} if time_limit is None else {"time_limit": time_limit}))
    tasks = []
    for m in mods:
        plants, specs = m.automata(problem)
        tasks.append(LocalTask(m.name, tuple(plants), tuple(specs), method, tuple(sorted(opts.items()))))
    local = run_tasks(synthesize_local, tasks, scheduler, workers, parallel)
    t1 = time.perf_counter()
    check = None
    if not any(r.controlled_states == 0 for r in local):
        check = ClosedLoop(list(problem.plants) + [r.automaton for r in local], time_limit=time_limit)
    t2 = time.perf_counter()
    stats = {"module_seconds": round(sum(r.seconds for r in local), 6),
             "max_module_states": max((r.controlled_states for r in local), default=0),
             "modules_wall_seconds": round(t1 - t0, 6), "nonconflict_seconds": round(t2 - t1, 6)}
    result = ModularResult(problem, method, mods, local, check, stats)
    result.stats["seconds"] = round(time.perf_counter() - t0, 6)
    return result
